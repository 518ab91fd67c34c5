//! The crate's one error type.
//!
//! Every variant carries the data needed to say what is wrong and where: the CSV line and column,
//! the option name, the offending value. The core speaks Rust: an option is named by its Rust
//! field (`long_ar_order`), a function by its Rust path (`arma::fit`), an argument by its Rust
//! name (`x`). `wasm.rs` converts an error to a JS `Error` once, at the boundary, and maps those
//! names to the JavaScript ones there (`longArOrder`, `fitArma`); nothing else formats errors.

/// Everything that can go wrong in gyrokit.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A cell that is not a finite number.
    #[error("CSV line {line}, column {column} ({name}): expected a number, found {text:?}")]
    BadCell {
        /// 1-based line of the file.
        line: u64,
        /// 1-based column.
        column: usize,
        /// The column's name (from the header, or `colN`).
        name: String,
        /// The text found in the cell (cut to 40 characters).
        text: String,
    },
    /// A row with a different number of fields than the first row.
    #[error("CSV line {line}: {found} fields, but the {first} has {expected}")]
    RaggedRow {
        /// 1-based line of the file.
        line: u64,
        /// Fields found on this row.
        found: usize,
        /// Fields of the first row.
        expected: usize,
        /// "header" or "first row".
        first: &'static str,
    },
    /// Bytes that are not UTF-8 text.
    #[error("CSV line {line}: the bytes are not UTF-8 text")]
    NotUtf8 {
        /// 1-based line of the file.
        line: u64,
    },
    /// Nothing but whitespace, comments or a BOM.
    #[error("CSV: the input is empty")]
    EmptyInput,
    /// A header line and no data rows.
    #[error("CSV: the header ({columns} columns) is followed by no data rows")]
    NoDataRows {
        /// Number of columns in the header.
        columns: usize,
    },
    /// An option with a wrong value, or an unknown option.
    #[error("option `{name}`: {message}")]
    InvalidOption {
        /// The option: its Rust field name (`long_ar_order`), or a path of them (`terms[2]`).
        name: String,
        /// What is wrong with it.
        message: String,
    },
    /// An argument that cannot be used (a series too short, not finite, a model not stationary).
    #[error("{what}: {message}")]
    InvalidInput {
        /// The Rust function that refused it, e.g. `arma::fit`.
        what: &'static str,
        /// What is wrong, naming the argument and the quantity: `x has 12 values, at least 30
        /// needed`, `x[7] is NaN, not a finite number`.
        message: String,
    },
    /// A push after `finish`, or another misuse of a stateful object.
    #[error("{0}")]
    State(&'static str),
    /// A robotics log (ROS 1 bag, MCAP, ULog) whose bytes are not what its format says.
    #[error("{format} file, byte {offset}: {message}")]
    BadLog {
        /// `"ROS 1 bag"`, `"MCAP"` or `"ULog"`.
        format: &'static str,
        /// Offset in the file of the record or field that is wrong.
        offset: u64,
        /// What is wrong, with the values found.
        message: String,
    },
}

/// The crate's result type.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// The message without the function that raised it: what a result shows beside the thing it
    /// concerns (a grid cell, a filter, a fit), where the function is known.
    pub fn detail(&self) -> String {
        match self {
            Error::InvalidInput { message, .. } => message.clone(),
            other => other.to_string(),
        }
    }
}
