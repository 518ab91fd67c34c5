//! Robust outlier detection in a rate record, with the option to remove or winsorise.
//!
//! The scale is the MAD: `σ̂ = 1.4826 · median|v − median v|` (consistent for Gaussian v).
//!
//! - `difference` (default): v are the first differences `d_k = y_k − y_{k−1}`, which a slow
//!   level (random walk, Gauss–Markov, drift) does not disturb. An outlier run is a step
//!   `|d_k − med| > t σ̂` followed within [`MAX_RUN`] samples by a step beyond the same bound
//!   that brings the record back to within `t σ̂` of its level before the step: samples
//!   `k … j−1` are flagged (an isolated spike is the run of one; two adjacent spikes of
//!   opposite signs are one run of two).
//!   A lone step without its return (a level shift) is not an outlier. The first and last sample
//!   cannot be judged and are never flagged.
//! - `rate`: v are the samples; `|y_k − med| > t σ̂` is flagged. For records whose level wanders
//!   (a strong random walk) this flags the wanderings: prefer `difference`.
//!
//! Actions: `report` (nothing changed), `remove` (the flagged samples are dropped and the rest
//! are treated as contiguous: the time base shifts by one sample per removal), `winsorise`
//! (flagged samples are clipped: to `med ± t σ̂` for `rate`, and to within `± t σ̂` of the
//! previous kept sample for `difference`), `interpolate` (each run is replaced by the straight
//! line between its kept neighbours: what the robust wavelet variance does first). The threshold t is 5 by default: for Gaussian white
//! noise a run needs two opposite steps beyond 5σ̂ (a chance well under 1e-9 per sample).

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::series::check_series;

/// The longest outlier run the `difference` method looks for, samples.
pub const MAX_RUN: usize = 8;

/// What the scale is taken of.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum OutlierMethod {
    /// The first differences.
    Difference,
    /// The samples.
    Rate,
}

/// What to do with the outliers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum OutlierAction {
    /// Report only.
    Report,
    /// Drop them.
    Remove,
    /// Clip them.
    Winsorise,
    /// Replace each run by the straight line between its kept neighbours.
    Interpolate,
}

/// Options of [`detect_outliers`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", default, deny_unknown_fields)]
pub struct OutlierOptions {
    /// The statistic.
    pub method: OutlierMethod,
    /// Robust standard deviations beyond which a value is an outlier.
    pub threshold: f64,
    /// What to do.
    pub action: OutlierAction,
    /// How many positions to report.
    pub positions: usize,
}

impl Default for OutlierOptions {
    fn default() -> Self {
        OutlierOptions {
            method: OutlierMethod::Difference,
            threshold: 5.0,
            action: OutlierAction::Report,
            positions: 20,
        }
    }
}

/// The outliers found.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Outliers {
    /// How many samples are flagged.
    pub count: usize,
    /// The first flagged indices (0-based), at most `positions` of them.
    pub positions: Vec<usize>,
    /// The robust scale σ̂ of the statistic.
    pub scale: f64,
    /// The method used.
    pub method: OutlierMethod,
    /// The cleaned record (absent for `report`).
    #[serde(skip)]
    pub cleaned: Option<Vec<f64>>,
}

/// The median of `v` (reordered).
fn median(v: &mut [f64]) -> f64 {
    let n = v.len();
    let (_, mid, _) = v.select_nth_unstable_by(n / 2, f64::total_cmp);
    let upper = *mid;
    if n % 2 == 1 {
        return upper;
    }
    let lower = v[..n / 2].iter().copied().fold(f64::NEG_INFINITY, f64::max);
    0.5 * (lower + upper)
}

/// `(median, 1.4826 · MAD)` of `v`.
pub(crate) fn robust_location_scale(v: &[f64]) -> (f64, f64) {
    let mut copy = v.to_vec();
    let centre = median(&mut copy);
    copy.iter_mut().for_each(|x| *x = (*x - centre).abs());
    (centre, 1.482_602_218_505_602 * median(&mut copy))
}

/// Flags outliers in `y` (see the module notes).
///
/// # Errors
/// [`Error::InvalidInput`] for fewer than 3 samples or a non-finite one; [`Error::InvalidOption`]
/// for a threshold that is not positive.
pub fn detect_outliers(y: &[f64], options: &OutlierOptions) -> Result<Outliers> {
    check_series("noise::detect_outliers", "y", y, 3)?;
    let t = options.threshold;
    if !(t > 0.0 && t.is_finite()) {
        return Err(Error::InvalidOption {
            name: "threshold".into(),
            message: format!("expected a positive number of robust standard deviations, found {t}"),
        });
    }
    let (flags, centre, scale) = match options.method {
        OutlierMethod::Rate => {
            let (c, s) = robust_location_scale(y);
            (
                y.iter()
                    .map(|v| (v - c).abs() > t * s)
                    .collect::<Vec<bool>>(),
                c,
                s,
            )
        }
        OutlierMethod::Difference => {
            let d: Vec<f64> = y.windows(2).map(|w| w[1] - w[0]).collect();
            let (c, s) = robust_location_scale(&d);
            (runs(&d, c, t * s), c, s)
        }
    };
    let count = flags.iter().filter(|&&f| f).count();
    let positions = flags
        .iter()
        .enumerate()
        .filter(|(_, &f)| f)
        .map(|(i, _)| i)
        .take(options.positions)
        .collect();
    let cleaned = match options.action {
        OutlierAction::Report => None,
        OutlierAction::Remove => Some(
            y.iter()
                .zip(&flags)
                .filter(|(_, &f)| !f)
                .map(|(v, _)| *v)
                .collect(),
        ),
        OutlierAction::Winsorise => Some(winsorise(y, &flags, options.method, centre, t * scale)),
        OutlierAction::Interpolate => Some(interpolate(y, &flags)),
    };
    Ok(Outliers {
        count,
        positions,
        scale,
        method: options.method,
        cleaned,
    })
}

/// The flags of the `difference` method for differences d (d_k = y_{k+1} − y_k here).
///
/// A run leaves at a step `|d_k − c| > bound` and ends at the first later step that is beyond
/// the bound too and brings the record back to within the bound of its level before the run
/// (`|y_{j+1} − y_k − c (j + 1 − k)| ≤ bound`). Asking only for a step of the opposite sign
/// cut runs short: for a +50σ spike followed by a −50σ one the step between them is the
/// "return", and the second spike stayed (143 of 10 130 spikes left in 1e6 samples, which
/// biased the robust wavelet variance of white noise 27 % high at m = 4096).
fn runs(d: &[f64], centre: f64, bound: f64) -> Vec<bool> {
    let n = d.len() + 1;
    let mut flags = vec![false; n];
    let mut k = 0;
    while k < d.len() {
        if (d[k] - centre).abs() > bound {
            let end = (k + 1 + MAX_RUN).min(d.len());
            let mut offset = d[k] - centre; // y_{j+1} − y_k − c (j + 1 − k)
            let mut back = None;
            for (j, &dj) in d.iter().enumerate().take(end).skip(k + 1) {
                offset += dj - centre;
                if (dj - centre).abs() > bound && offset.abs() <= bound {
                    back = Some(j);
                    break;
                }
            }
            if let Some(j) = back {
                // d_k = y_{k+1} − y_k leaves, d_j = y_{j+1} − y_j returns: y_{k+1} … y_j.
                flags[k + 1..=j].iter_mut().for_each(|f| *f = true);
                k = j + 1;
                continue;
            }
        }
        k += 1;
    }
    flags
}

/// Each flagged run replaced by the line between its kept neighbours (the nearest kept value
/// at an end).
fn interpolate(y: &[f64], flags: &[bool]) -> Vec<f64> {
    let mut out = y.to_vec();
    let mut k = 0;
    while k < y.len() {
        if !flags[k] {
            k += 1;
            continue;
        }
        let start = k;
        while k < y.len() && flags[k] {
            k += 1;
        }
        let before = start.checked_sub(1).map(|i| y[i]);
        let after = y.get(k).copied();
        let (a, b) = match (before, after) {
            (Some(a), Some(b)) => (a, b),
            (Some(a), None) => (a, a),
            (None, Some(b)) => (b, b),
            (None, None) => (0.0, 0.0),
        };
        let span = (k - start + 1) as f64;
        for (i, v) in out[start..k].iter_mut().enumerate() {
            *v = a + (b - a) * (i + 1) as f64 / span;
        }
    }
    out
}

/// The clipped record.
fn winsorise(
    y: &[f64],
    flags: &[bool],
    method: OutlierMethod,
    centre: f64,
    bound: f64,
) -> Vec<f64> {
    let mut out = y.to_vec();
    let mut previous = y[0];
    for (k, v) in out.iter_mut().enumerate() {
        if flags[k] {
            *v = match method {
                OutlierMethod::Rate => v.clamp(centre - bound, centre + bound),
                OutlierMethod::Difference => {
                    v.clamp(previous + centre - bound, previous + centre + bound)
                }
            };
        }
        previous = *v;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spikes_and_runs_are_found_not_level_shifts() {
        let mut rng = crate::random::Rng::new(2);
        let mut walk = 0.0;
        let mut y: Vec<f64> = (0..10_000)
            .map(|_| {
                walk += 0.3 * rng.normal();
                walk + rng.normal()
            })
            .collect();
        y[100] += 40.0;
        for v in &mut y[500..503] {
            *v -= 30.0;
        }
        // Two adjacent spikes of opposite signs, and of the same sign: one run each.
        y[800] += 45.0;
        y[801] -= 45.0;
        y[900] -= 45.0;
        y[901] -= 45.0;
        for v in &mut y[2000..] {
            *v += 50.0; // a level shift: not an outlier
        }
        let found = detect_outliers(&y, &OutlierOptions::default()).unwrap();
        assert_eq!(found.positions, [100, 500, 501, 502, 800, 801, 900, 901]);
        assert_eq!(found.count, 8);
        let white: Vec<f64> = (0..1000)
            .map(|k| rng.normal() + if k == 7 { 20.0 } else { 0.0 })
            .collect();
        let rate = OutlierOptions {
            method: OutlierMethod::Rate,
            ..OutlierOptions::default()
        };
        assert_eq!(detect_outliers(&white, &rate).unwrap().positions, [7]);
        let removed = detect_outliers(
            &y,
            &OutlierOptions {
                action: OutlierAction::Remove,
                ..OutlierOptions::default()
            },
        )
        .unwrap();
        assert_eq!(removed.cleaned.map(|c| c.len()), Some(y.len() - 8));
        let clipped = detect_outliers(
            &y,
            &OutlierOptions {
                action: OutlierAction::Winsorise,
                ..OutlierOptions::default()
            },
        )
        .unwrap()
        .cleaned
        .unwrap_or_default();
        assert!((clipped[100] - y[99]).abs() <= 5.5 * found.scale);
        assert_eq!(clipped[99], y[99]);
        let line = detect_outliers(
            &y,
            &OutlierOptions {
                action: OutlierAction::Interpolate,
                ..OutlierOptions::default()
            },
        )
        .unwrap()
        .cleaned
        .unwrap_or_default();
        assert!((line[501] - (y[499] + 0.5 * (y[503] - y[499]))).abs() < 1e-12);
    }
}
