//! Bytes in: readers that turn a user's file into numeric columns.

pub mod columns;
pub mod csv;
pub mod log;
