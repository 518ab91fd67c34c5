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
        /// `"ROS 1 bag"`, `"MCAP"`, `"ULog"` or `"ROS 2 bag (SQLite)"`.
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

/// The words of the error for a key an options object does not have: its name is the JS key as
/// the caller wrote it, shown unchanged ([`option_name`]).
#[cfg_attr(not(target_arch = "wasm32"), allow(dead_code))] // used by the binding only
pub(crate) const NO_SUCH_OPTION: &str = "has no such option";

/// An option's name as a JS user reads it: a Rust field (`long_ar_order`) in camelCase
/// (`longArOrder`), but a key the caller wrote that no options type has, verbatim (`__proto__`
/// read `Proto`, `rate_unit` would have read as the valid `rateUnit`: the report's case #902).
#[cfg_attr(not(target_arch = "wasm32"), allow(dead_code))] // used by the binding only
pub(crate) fn option_name(name: &str, message: &str) -> String {
    if message.contains(NO_SUCH_OPTION) {
        name.to_string()
    } else {
        camel_case(name)
    }
}

/// `long_ar_order` → `longArOrder`; what is not a Rust snake_case name (`__proto__`, `a__b`,
/// `x_`) is left as it is.
#[cfg_attr(not(target_arch = "wasm32"), allow(dead_code))] // used by the binding only
pub(crate) fn camel_case(name: &str) -> String {
    let snake = name.split('_').all(|w| {
        !w.is_empty()
            && w.chars()
                .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit())
    }) && name.starts_with(|c: char| c.is_ascii_lowercase());
    if !snake {
        return name.to_string();
    }
    let mut out = String::with_capacity(name.len());
    let mut upper = false;
    for c in name.chars() {
        match c {
            '_' => upper = true,
            c if upper => {
                out.extend(c.to_uppercase());
                upper = false;
            }
            c => out.push(c),
        }
    }
    out
}

/// Every `` `snake_case` `` in a message in camelCase.
#[cfg_attr(not(target_arch = "wasm32"), allow(dead_code))] // used by the binding only
pub(crate) fn camel_backticks(message: &str) -> String {
    message
        .split('`')
        .enumerate()
        .map(|(i, part)| {
            if i % 2 == 1 {
                camel_case(part)
            } else {
                part.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("`")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_become_camel_case_and_foreign_keys_stay_as_written() {
        assert_eq!(camel_case("long_ar_order"), "longArOrder");
        assert_eq!(camel_case("rate"), "rate");
        assert_eq!(camel_case("terms[2]"), "terms[2]");
        for foreign in [
            "__proto__",
            "_x",
            "x_",
            "a__b",
            "Rate_unit",
            "analyze options",
        ] {
            assert_eq!(camel_case(foreign), foreign);
        }
        let unknown = format!("analyze {NO_SUCH_OPTION} (known: rate, rateUnit)");
        assert_eq!(option_name("__proto__", &unknown), "__proto__");
        assert_eq!(option_name("rate_unit", &unknown), "rate_unit");
        assert_eq!(
            option_name("r_fraction", "expected a positive fraction"),
            "rFraction"
        );
        assert_eq!(
            camel_backticks("give `r`, or `long_ar_order` for `__proto__`"),
            "give `r`, or `longArOrder` for `__proto__`"
        );
    }
}
