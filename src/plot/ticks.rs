//! Tick labels: the shortest decimal that states a tick's value exactly, as a reader writes it.
//!
//! plotters computes its ticks in floating point (a log axis' decade as `10f64.powf(-5)`, a
//! linear axis' ticks as multiples of a step), so a tick's value carries rounding noise
//! (`9.999999999999999e-6`, `0.30000000000000004`, `-0.0`, `1.2e-17` for zero). A label is the
//! shortest decimal within a tolerance of the value (relative on a log axis, a billionth of the
//! span on a linear one): `1e-5`, `0.3`, `0`. On a log axis decades from 0.001 to 1000 are
//! written out and others as `1e-5` or `1e4`; on a linear axis whose values are all below
//! 0.001 or reach 1e6, every label is written with an exponent (`2.5e-5`), otherwise none is.

/// How the labels of one axis are written.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct TickFormat {
    /// A log axis (tolerance relative to each value).
    log: bool,
    /// A linear axis' absolute tolerance.
    tolerance: f64,
    /// Every label of a linear axis with an exponent.
    exponent: bool,
}

/// The most digits after the point (or in a mantissa) a label gets.
const MAX_DIGITS: usize = 12;

/// Relative tolerance of a log axis' labels.
const LOG_TOLERANCE: f64 = 1e-6;

impl TickFormat {
    /// The labels of a log axis.
    pub(super) fn log() -> Self {
        Self {
            log: true,
            tolerance: 0.0,
            exponent: false,
        }
    }

    /// The labels of a linear axis over `lo..hi`.
    pub(super) fn linear(lo: f64, hi: f64) -> Self {
        let span = (hi - lo).abs();
        let size = lo.abs().max(hi.abs());
        let span = if span.is_finite() && span > 0.0 {
            span
        } else {
            size.max(1.0)
        };
        Self {
            log: false,
            tolerance: span * 1e-9,
            exponent: size.is_finite() && !(1e-3..1e6).contains(&size),
        }
    }

    /// The label of the tick at `v`.
    pub(super) fn label(&self, v: f64) -> String {
        if !v.is_finite() {
            return format!("{v}");
        }
        let tolerance = if self.log {
            v.abs() * LOG_TOLERANCE
        } else {
            self.tolerance
        };
        if v.abs() <= tolerance {
            return "0".into();
        }
        let exponent = if self.log {
            let k = (v.abs().log10() + 1e-9).floor();
            !(-3.0..=3.0).contains(&k)
        } else {
            self.exponent
        };
        if exponent {
            scientific(v, tolerance)
        } else {
            decimal(v, tolerance)
        }
    }
}

/// `v` with the fewest digits after the point that keep it within `tolerance`.
fn decimal(v: f64, tolerance: f64) -> String {
    let within = |s: &String| s.parse::<f64>().is_ok_and(|p| (p - v).abs() <= tolerance);
    let text = (0..=MAX_DIGITS)
        .map(|d| format!("{v:.d$}"))
        .find(within)
        .unwrap_or_else(|| format!("{v}"));
    without_negative_zero(text)
}

/// `v` as `m e k` (1 ≤ |m| < 10) with the fewest mantissa digits that keep it within
/// `tolerance`: `1e-5`, `2.5e-5`, `1e4`.
fn scientific(v: f64, tolerance: f64) -> String {
    let within = |s: &String| s.parse::<f64>().is_ok_and(|p| (p - v).abs() <= tolerance);
    // Rust's `{:.d$e}` writes the shortest form of that precision, the mantissa already
    // renormalised (9.99…e-6 at 0 digits is `1e-5`), with no `+` in the exponent.
    let text = (0..=MAX_DIGITS)
        .map(|d| format!("{v:.d$e}"))
        .find(within)
        .unwrap_or_else(|| format!("{v:e}"));
    without_negative_zero(text)
}

fn without_negative_zero(text: String) -> String {
    match text.strip_prefix('-') {
        Some(rest) if rest.parse::<f64>() == Ok(0.0) => rest.to_string(),
        _ => text,
    }
}

/// An estimate of the width (px) of `text` in sans-serif at `size` px: 0.6 em a character,
/// wider than digits and most letters are.
pub(super) fn text_width(text: &str, size: f64) -> f64 {
    0.6 * size * text.chars().count() as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `v` moved by `ulps` units in its last place (the rounding noise of a computed tick).
    fn off(v: f64, ulps: i64) -> f64 {
        f64::from_bits((v.to_bits() as i64 + ulps) as u64)
    }

    #[test]
    fn log_labels_are_short_decades() {
        let f = TickFormat::log();
        let cases = [
            (10f64.powf(-5.0), "1e-5"),
            (off(1e-4, -1), "1e-4"),
            (10f64.powf(-3.0), "0.001"),
            (0.01, "0.01"),
            (1.0, "1"),
            (10f64.powf(1.0), "10"),
            (100.0000000001, "100"),
            (1000.0, "1000"),
            (10f64.powf(4.0), "1e4"),
            (off(3e-5, 1), "3e-5"),
            (2.0 * 10f64.powf(-3.0), "0.002"),
            (5e7, "5e7"),
        ];
        for (v, want) in cases {
            assert_eq!(f.label(v), want, "{v:e}");
        }
    }

    #[test]
    fn linear_labels_are_exact_and_short() {
        let f = TickFormat::linear(-0.2, 1.0);
        let cases = [
            (-0.0, "0"),
            (1.2e-17, "0"),
            (-1.2e-17, "0"),
            (0.1 + 0.2, "0.3"),
            (-0.2, "-0.2"),
            (1.0, "1"),
            (0.25, "0.25"),
        ];
        for (v, want) in cases {
            assert_eq!(f.label(v), want, "{v:e}");
        }
        let f = TickFormat::linear(0.0, 200.0);
        assert_eq!(
            [0.0, 50.0, 100.0, 150.0].map(|v| f.label(v)),
            ["0", "50", "100", "150"]
        );
        let f = TickFormat::linear(-3e-5, 3e-5);
        assert_eq!(
            [off(-2e-5, 1), 0.0, 1e-5, 2.5e-5].map(|v| f.label(v)),
            ["-2e-5", "0", "1e-5", "2.5e-5"]
        );
        let f = TickFormat::linear(0.0, 4e6);
        assert_eq!([0.0, 2e6, 3.5e6].map(|v| f.label(v)), ["0", "2e6", "3.5e6"]);
        // A constant axis of one value.
        assert_eq!(TickFormat::linear(5.0, 5.0).label(5.0), "5");
    }
}
