//! # gyrokit
//!
//! Modelling and filtering the random error of gyroscopes, after Yang, Wang & Li, "An Adaptive
//! Filtering Method for HRG Random Error in case of Colored Noise", whose garbled equations are
//! corrected as `docs/filters.md` writes them out (the JS API: `docs/api.md`; the layout:
//! `docs/architecture.md`).
//!
//! The pipeline: a gyro record is read from CSV ([`io::csv`]), prepared by a first difference and
//! checked ([`series`]); an ARMA(p, q) model is identified from its ACF/PACF and AIC/BIC and
//! estimated by the long-AR residual (Hannan–Rissanen) method or exact maximum likelihood; Kalman
//! filters (classic, the paper's coloured-noise filter, its adaptive variant, and the exact
//! optimal filter) turn the model and the measurements into estimates; Allan-variance noise
//! coefficients compare signal and outputs. [`pipeline::analyze`] runs all of it on one series,
//! as the page does; [`plot`] draws its charts. The core is plain Rust and builds and tests on the
//! host; `wasm.rs` (wasm32 only) is the one file that knows about JavaScript.
//!
//! ```
//! use gyrokit::io::csv::{parse_csv, CsvOptions};
//! use gyrokit::series::{describe, difference};
//!
//! let table = parse_csv(b"time,gyro_z\n0.00,0.5\n0.01,0.7\n0.02,0.4\n0.03,0.6\n",
//!                       CsvOptions::default())?;
//! assert_eq!(table.sample_rate.map(f64::round), Some(100.0));
//! let rate = &table.data[1];
//! let d = describe(&difference(rate, 1)?)?;
//! assert_eq!(d.n, 3);
//! # Ok::<(), gyrokit::Error>(())
//! ```
//!
//! References: IEEE Std 952-1997 (gyro noise terms), NIST SP 1065 (Allan variance),
//! Hannan & Rissanen (1982), Durbin (1960).

#![forbid(unsafe_code)]

pub mod allan;
pub mod arma;
pub mod error;
pub mod io;
pub mod kalman;
pub mod noise;
pub mod pipeline;
pub mod plot;
pub mod random;
pub mod series;
pub mod stats;

#[cfg(target_arch = "wasm32")]
pub mod wasm;

pub use error::{Error, Result};
