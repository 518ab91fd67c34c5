//! Noise identification and confidence intervals for Allan-type deviations (allantools' `ci`).
//!
//! - [`noise_id`]: the lag-1 autocorrelation method (Riley & Greenhall 2004), as allantools'
//!   `autocorr_noise_id`. At averaging factor m, rate data are averaged in blocks of m and
//!   linearly detrended (phase data are decimated by m and quadratically detrended); then, with
//!   `r₁` the lag-1 autocorrelation and `δ = r₁/(1 + r₁)`, the series is differenced until
//!   `δ < 0.25` (d times, within dmin…dmax). The power-law exponent of the rate noise is
//!   `α = -2(δ + d)` (+2 for phase data), rounded `α_int = -round(2δ) - 2d` (+2): 2 white phase,
//!   1 flicker phase, 0 white rate (angle random walk), −1 flicker rate (bias instability),
//!   −2 random-walk rate (rate random walk).
//! - [`confidence_interval`]: with ν equivalent degrees of freedom, `σ²_low = ν σ² / χ²(1-p/2; ν)`,
//!   `σ²_high = ν σ² / χ²(p/2; ν)` (NIST SP 1065 eq. 45), p = 1 - confidence.

use crate::allan::edf::edf_greenhall;
use crate::allan::{AllanCurve, DataType, Kind};
use crate::error::{Error, Result};
use crate::stats::diagnostics::chi2_quantile;

/// `erf(1/√2)`: the confidence of ±1σ, allantools' default.
pub const ONE_SIGMA: f64 = 0.682_689_492_137_085_9;

/// The interval `(low, high)` for a deviation `dev` with `edf` degrees of freedom at
/// `confidence` (e.g. [`ONE_SIGMA`]).
///
/// The χ² quantiles are this crate's own refinement on statrs' incomplete gamma
/// (`stats::diagnostics::chi2_quantile`), equal to scipy's to 1e-12.
///
/// # Errors
/// [`Error::InvalidOption`] for a confidence outside (0, 1) or `edf ≤ 0`.
pub fn confidence_interval(dev: f64, edf: f64, confidence: f64) -> Result<(f64, f64)> {
    if !(confidence > 0.0 && confidence < 1.0) {
        return Err(Error::InvalidOption {
            name: "confidence".into(),
            message: format!("expected a probability in (0, 1), found {confidence}"),
        });
    }
    if !(edf > 0.0 && edf.is_finite()) {
        return Err(Error::InvalidOption {
            name: "edf".into(),
            message: format!("degrees of freedom must be positive, found {edf}"),
        });
    }
    let tail = confidence.min(1.0 - confidence) / 2.0;
    let variance = dev * dev;
    let low = (edf * variance / chi2_quantile(1.0 - tail, edf)).sqrt();
    let high = (edf * variance / chi2_quantile(tail, edf)).sqrt();
    Ok((low, high))
}

/// Fills `alpha`, `alpha_identified`, `alpha_range`, `edf`, `low` and `high` of `curve`, whose
/// τ are the averaging factors `ms` of `data` (`phase_points` phase points), by [`Rule::DEFAULT`].
///
/// While at least 30 averaged values remain at m, the lag-1 autocorrelation (as allantools)
/// estimates α, and every power-law class within two of its sampling standard deviations at
/// that many values is kept (clamped to where the variance converges and Greenhall's algorithm
/// applies, 2 - 2d ≤ α ≤ 2, d the difference order of the kind): the rounded class alone is a
/// coin toss between neighbours at 30–60 values (white rate noise read as flicker phase at some
/// τ, and 68 % intervals that covered the truth 17–36 % of the time there). With fewer values,
/// or where the series at m is constant, every class of α = 2 … −2 is kept (white and flicker
/// phase, angle random walk, bias instability, rate random walk). The interval takes the kept α
/// with the fewest degrees of freedom, the widest (the first of 2, 1, 0, … on a tie);
/// `alpha_identified` says where the data left a single class. Where Greenhall's algorithm
/// refuses every α, edf, low and high are NaN.
pub(crate) fn fill_intervals(
    curve: &mut AllanCurve,
    ms: &[usize],
    data: &[f64],
    phase_points: usize,
    data_type: DataType,
    confidence: f64,
) {
    fill_intervals_by(
        curve,
        ms,
        data,
        phase_points,
        data_type,
        confidence,
        Rule::DEFAULT,
    );
}

/// How the α classes an interval may assume are chosen at each τ (the interval then takes the
/// widest of them). The coverage study (`allan::coverage`) measures each.
#[derive(Debug, Clone, Copy, PartialEq)]
// The rules other than the default live for the coverage study (tests) alone.
#[cfg_attr(not(test), allow(dead_code))]
pub(crate) enum Rule {
    /// The rounded lag-1 class alone where at least `min_values` values remain, every class
    /// below (the rule until 2026-12-17, with 30).
    Rounded {
        /// The fewest values the lag-1 method is trusted with.
        min_values: usize,
    },
    /// Every class within `z` sampling standard deviations of the lag-1 estimate where at least
    /// `min_values` values remain (Bartlett's variance of r₁, by the delta method), every class
    /// below.
    Spread {
        /// The fewest values the lag-1 method is used with.
        min_values: usize,
        /// How many standard deviations.
        z: f64,
    },
    /// [`Rule::Spread`] where at least `min_values` remain; from 4 to `min_values` block means,
    /// the B1 ratio's rounded class (NIST SP 1065 §5.6, as Stable32: standard over Allan
    /// variance of the block means; it cannot tell α = 1 from 2, so both are kept), every class
    /// below.
    SpreadThenB1 {
        /// As [`Rule::Spread`].
        min_values: usize,
        /// As [`Rule::Spread`].
        z: f64,
    },
}

impl Rule {
    /// What [`fill_intervals`] uses: chosen by the coverage study (`allan::coverage`).
    pub(crate) const DEFAULT: Rule = Rule::Spread {
        min_values: MIN_VALUES,
        z: 2.0,
    };
}

/// [`fill_intervals`] by `rule`.
pub(crate) fn fill_intervals_by(
    curve: &mut AllanCurve,
    ms: &[usize],
    data: &[f64],
    phase_points: usize,
    data_type: DataType,
    confidence: f64,
    rule: Rule,
) {
    let (d, overlapping, modified) = match curve.kind {
        Kind::Adev => (2, false, false),
        Kind::Oadev => (2, true, false),
        Kind::Mdev | Kind::Tdev => (2, true, true),
        Kind::Hdev => (3, false, false),
        Kind::Ohdev => (3, true, false),
    };
    let supported = (2 - 2 * d as i32, 2);
    let edf_of = |alpha: i32, m: usize| {
        edf_greenhall(
            alpha,
            d,
            m as f64,
            phase_points as f64,
            overlapping,
            modified,
        )
        .ok()
        .filter(|e| e.is_finite() && *e > 0.0)
    };
    let min_values = match rule {
        Rule::Rounded { min_values }
        | Rule::Spread { min_values, .. }
        | Rule::SpreadThenB1 { min_values, .. } => min_values.max(MIN_VALUES),
    };
    let mut sweep = NoiseIdSweep::new(data, data_type);
    for (&m, &dev) in ms.iter().zip(&curve.dev) {
        let values = sweep.values_at(m);
        // The factors rise, so once too few values remain none will follow (no more passes).
        let identified = if values >= min_values {
            sweep.at(m, 0, 2).ok()
        } else {
            None
        };
        let clamp = |(low, high): (i32, i32)| {
            (
                low.clamp(supported.0, supported.1),
                high.clamp(supported.0, supported.1),
            )
        };
        let range = match (identified, rule) {
            (Some(id), Rule::Rounded { .. }) => clamp((id.alpha_int, id.alpha_int)),
            (Some(id), Rule::Spread { z, .. } | Rule::SpreadThenB1 { z, .. }) => {
                clamp(id.plausible(values - id.d, z))
            }
            (None, Rule::SpreadThenB1 { .. }) if values >= 4 => {
                b1_class(&sweep.rate_block_means(m)).unwrap_or(EVERY_CLASS)
            }
            (None, _) => EVERY_CLASS,
        };
        let (alpha, edf) = (range.0..=range.1)
            .rev()
            .filter_map(|alpha| edf_of(alpha, m).map(|edf| (alpha, edf)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map_or((range.1, None), |(alpha, edf)| (alpha, Some(edf)));
        let edf = edf.unwrap_or(f64::NAN);
        let (low, high) = confidence_interval(dev, edf, confidence).unwrap_or((f64::NAN, f64::NAN));
        curve.alpha.push(alpha);
        curve
            .alpha_identified
            .push(identified.is_some() && range.0 == range.1);
        curve.alpha_range.push([range.0, range.1]);
        curve.edf.push(edf);
        curve.low.push(low);
        curve.high.push(high);
    }
}

/// The classes an interval may assume where the data tell nothing: α = −2 … 2.
const EVERY_CLASS: (i32, i32) = (-2, 2);

/// The B1 ratio's class range of the block `means`: the sample variance over the Allan
/// variance of the means, against Barnes' `B1(N, μ) = N(1 − N^μ) / (2(N − 1)(1 − 2^μ))` for
/// μ = −α − 1 (α ≤ 0; μ = −2 for α = 1 and 2 alike), the nearest on a log scale. `None` for a
/// constant series.
fn b1_class(means: &[f64]) -> Option<(i32, i32)> {
    let n = means.len() as f64;
    let mean = means.iter().sum::<f64>() / n;
    let variance = means.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
    let allan = means.windows(2).map(|w| (w[1] - w[0]).powi(2)).sum::<f64>() / (2.0 * (n - 1.0));
    let ratio = variance / allan;
    if !(ratio.is_finite() && ratio > 0.0) {
        return None;
    }
    let b1 = |mu: f64| {
        if mu == 0.0 {
            n * n.ln() / (2.0 * (n - 1.0) * std::f64::consts::LN_2)
        } else {
            n * (1.0 - n.powf(mu)) / (2.0 * (n - 1.0) * (1.0 - 2f64.powf(mu)))
        }
    };
    // μ = −2 (α 1 or 2), −1 (α 0), 0 (α −1), 1 (α −2).
    let (best, _) = [-2.0, -1.0, 0.0, 1.0]
        .iter()
        .map(|&mu| (mu, (ratio.ln() - b1(mu).ln()).abs()))
        .min_by(|a, b| a.1.total_cmp(&b.1))?;
    Some(match best as i32 {
        -2 => (1, 2),
        mu => (-mu - 1, -mu - 1),
    })
}

/// The fewest averaged values the lag-1 method identifies the noise from.
const MIN_VALUES: usize = 30;

/// The noise identified at one averaging factor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NoiseId {
    /// The rounded power-law exponent α of the rate noise.
    pub alpha_int: i32,
    /// The estimated α before rounding.
    pub alpha: f64,
    /// Differences taken.
    pub d: usize,
    /// `δ = r₁/(1 + r₁)` of the last series.
    pub rho: f64,
}

impl NoiseId {
    /// The α classes within `z` sampling standard deviations of the estimate, from `values`
    /// values (after the differences): `(lowest, highest)`. The spread of r₁ is Bartlett's for
    /// a first-order autoregression, `√((1 − r₁²)/values)`, carried to `α = −2(δ + d)` by
    /// `dδ/dr₁ = 1/(1 + r₁)²`.
    pub fn plausible(&self, values: usize, z: f64) -> (i32, i32) {
        let r1 = self.rho / (1.0 - self.rho);
        let spread_r1 = ((1.0 - r1 * r1).max(0.0) / values.max(1) as f64).sqrt();
        let spread = 2.0 * z * spread_r1 / (1.0 + r1).powi(2);
        let (low, high) = (self.alpha - spread, self.alpha + spread);
        // The rounded class is always kept (NaN spreads, if any, keep it alone).
        let low = (low.round() as i32).min(self.alpha_int);
        let high = (high.round() as i32).max(self.alpha_int);
        (low, high)
    }
}

/// The lag-1 autocorrelation `Σ (x_n - x̄)(x_{n+1} - x̄) / Σ (x_n - x̄)²`.
pub fn lag1_acf(x: &[f64]) -> f64 {
    let m = x.iter().sum::<f64>() / x.len() as f64;
    let a: f64 = x.windows(2).map(|w| (w[0] - m) * (w[1] - m)).sum();
    let b: f64 = x.iter().map(|v| (v - m) * (v - m)).sum();
    a / b
}

/// Lag-1 autocorrelation noise identification at averaging factor `m`, differencing between
/// `dmin` and `dmax` times (allantools uses 0 and 2).
///
/// # Errors
/// [`Error::InvalidInput`] when fewer than 30 values remain after averaging (too few to tell),
/// or when the averaged, detrended series is constant (its autocorrelation is 0/0).
pub fn noise_id(
    x: &[f64],
    m: usize,
    data_type: DataType,
    dmin: usize,
    dmax: usize,
) -> Result<NoiseId> {
    NoiseIdSweep::new(x, data_type).at(m, dmin, dmax)
}

/// [`noise_id`] at several averaging factors of one record, sharing the work: the record's
/// scale is found once, and the block means of rate data at m are the means of the block means
/// kept from an earlier factor m' that divides m (equal up to rounding). On an octave grid each
/// factor then reads half as many values as the one before, not the whole record again.
pub(crate) struct NoiseIdSweep<'a> {
    x: &'a [f64],
    data_type: DataType,
    /// 2^-e, so that the lag-1 correlations, which are scale-free, overflow no sum.
    f: f64,
    /// The factor and the (scaled) block means last computed, for rate data.
    means: Option<(usize, Vec<f64>)>,
}

impl<'a> NoiseIdSweep<'a> {
    pub(crate) fn new(x: &'a [f64], data_type: DataType) -> Self {
        NoiseIdSweep {
            x,
            data_type,
            f: crate::series::Scale::of(x).down(),
            means: None,
        }
    }

    /// How many values the identification at averaging factor `m` works on: the complete
    /// blocks of rate data, the decimated points of phase data.
    pub(crate) fn values_at(&self, m: usize) -> usize {
        let m = m.max(1);
        match self.data_type {
            DataType::Rate => self.x.len() / m,
            DataType::Phase => self.x.len().div_ceil(m),
        }
    }

    /// The noise identified at averaging factor `m` (as [`noise_id`]).
    pub(crate) fn at(&mut self, m: usize, dmin: usize, dmax: usize) -> Result<NoiseId> {
        let m = m.max(1);
        let f = self.f;
        let series: Vec<f64> = match self.data_type {
            DataType::Phase => {
                let decimated: Vec<f64> = self.x.iter().step_by(m).map(|v| v * f).collect();
                polynomial_residuals(&decimated, 2)
            }
            DataType::Rate => {
                let averaged = self.block_means(m);
                let residuals = polynomial_residuals(&averaged, 1);
                self.means = Some((m, averaged));
                residuals
            }
        };
        identify(series, m, self.data_type, dmin, dmax)
    }

    /// The rate block means at m (scaled), from phase data the differences of every m-th
    /// point over m.
    pub(crate) fn rate_block_means(&mut self, m: usize) -> Vec<f64> {
        let m = m.max(1);
        match self.data_type {
            DataType::Rate => {
                let means = self.block_means(m);
                self.means = Some((m, means.clone()));
                means
            }
            DataType::Phase => {
                let f = self.f;
                let points: Vec<f64> = self.x.iter().step_by(m).map(|v| v * f).collect();
                points
                    .windows(2)
                    .map(|w| (w[1] - w[0]) / m as f64)
                    .collect()
            }
        }
    }

    /// The means of the blocks of m scaled values (the last, incomplete block left out).
    fn block_means(&mut self, m: usize) -> Vec<f64> {
        match self.means.take() {
            Some((earlier, means)) if earlier < m && m % earlier == 0 => {
                let k = m / earlier;
                means
                    .chunks_exact(k)
                    .map(|block| block.iter().sum::<f64>() / k as f64)
                    .collect()
            }
            _ => {
                let f = self.f;
                self.x
                    .chunks_exact(m)
                    .map(|block| block.iter().map(|v| v * f).sum::<f64>() / m as f64)
                    .collect()
            }
        }
    }
}

/// The lag-1 method on the averaged, detrended `series` of factor `m`.
fn identify(
    mut series: Vec<f64>,
    m: usize,
    data_type: DataType,
    dmin: usize,
    dmax: usize,
) -> Result<NoiseId> {
    if series.len() < MIN_VALUES {
        return Err(Error::InvalidInput {
            what: "allan::noise_id",
            message: format!(
                "needs at least 30 values at averaging factor {m}, has {}",
                series.len()
            ),
        });
    }
    let phase_offset = if data_type == DataType::Phase { 2 } else { 0 };
    let mut d = 0;
    loop {
        let r1 = lag1_acf(&series);
        if !r1.is_finite() {
            // 0/0: a constant series (after detrending and d differences) has no noise to type.
            return Err(Error::InvalidInput {
                what: "allan::noise_id",
                message: format!(
                    "the series at averaging factor {m} is constant after {d} differences: \
                     no noise to identify"
                ),
            });
        }
        let rho = r1 / (1.0 + r1);
        if d >= dmin && (rho < 0.25 || d >= dmax) {
            let alpha = -2.0 * (rho + d as f64) + phase_offset as f64;
            let alpha_int = -((2.0 * rho).round() as i32) - 2 * d as i32 + phase_offset;
            return Ok(NoiseId {
                alpha_int,
                alpha,
                d,
                rho,
            });
        }
        // In place: the first differences, one shorter.
        for k in 1..series.len() {
            series[k - 1] = series[k] - series[k - 1];
        }
        series.pop();
        d += 1;
    }
}

/// `x` minus its least-squares polynomial of degree `degree` (1 or 2) in the sample index, by
/// the discrete orthogonal (Gram) polynomials of the centred index t = k - (n-1)/2:
/// `p₀ = 1`, `p₁ = t`, `p₂ = t² - (n²-1)/12`, whose coefficients are `Σ x pⱼ / Σ pⱼ²` with
/// `Σ p₁² = n(n²-1)/12`, `Σ p₂² = n(n²-1)(n²-4)/180`: two passes, no matrix.
fn polynomial_residuals(x: &[f64], degree: usize) -> Vec<f64> {
    let n = x.len() as f64;
    if x.len() <= degree + 1 {
        return vec![0.0; x.len()];
    }
    let centre = (n - 1.0) / 2.0;
    let shift = (n * n - 1.0) / 12.0;
    let quadratic = degree >= 2;
    let (mut s0, mut s1, mut s2) = (0.0, 0.0, 0.0);
    for (k, v) in x.iter().enumerate() {
        let t = k as f64 - centre;
        s0 += v;
        s1 += v * t;
        if quadratic {
            s2 += v * (t * t - shift);
        }
    }
    let c0 = s0 / n;
    let c1 = s1 / (n * (n * n - 1.0) / 12.0);
    let c2 = if quadratic {
        s2 / (n * (n * n - 1.0) * (n * n - 4.0) / 180.0)
    } else {
        0.0
    };
    x.iter()
        .enumerate()
        .map(|(k, v)| {
            let t = k as f64 - centre;
            v - c0 - c1 * t - c2 * (t * t - shift)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn white_and_random_walk_rate_noise_are_told_apart() {
        let mut rng = crate::random::Rng::new(2);
        let white: Vec<f64> = (0..5000).map(|_| rng.normal()).collect();
        let id = noise_id(&white, 1, DataType::Rate, 0, 2).unwrap();
        assert_eq!(id.alpha_int, 0, "{id:?}");
        let mut walk = white.clone();
        for k in 1..walk.len() {
            walk[k] += walk[k - 1];
        }
        let id = noise_id(&walk, 1, DataType::Rate, 0, 2).unwrap();
        assert_eq!(id.alpha_int, -2, "{id:?}");
        assert!(noise_id(&white, 200, DataType::Rate, 0, 2).is_err());
    }

    #[test]
    fn the_sweep_identifies_as_each_factor_alone() {
        // White plus random-walk rate noise, so that α moves from 0 towards −2 along τ.
        let mut rng = crate::random::Rng::new(5);
        let mut walk = 0.0;
        let x: Vec<f64> = (0..200_000)
            .map(|_| {
                walk += 0.01 * rng.normal();
                1e6 + walk + rng.normal()
            })
            .collect();
        for data_type in [DataType::Rate, DataType::Phase] {
            let mut sweep = NoiseIdSweep::new(&x, data_type);
            let mut seen = std::collections::BTreeSet::new();
            for m in [1, 2, 3, 4, 8, 12, 16, 64, 256, 1024, 5000, 8192] {
                let (alone, shared) = (noise_id(&x, m, data_type, 0, 2), sweep.at(m, 0, 2));
                match (alone, shared) {
                    (Ok(a), Ok(b)) => {
                        assert_eq!((a.alpha_int, a.d), (b.alpha_int, b.d), "m {m}");
                        assert!((a.rho - b.rho).abs() < 1e-9, "m {m}: {} {}", a.rho, b.rho);
                        seen.insert(a.alpha_int);
                    }
                    (Err(_), Err(_)) => {}
                    (a, b) => panic!("m {m}: {a:?} vs {b:?}"),
                }
            }
            if data_type == DataType::Rate {
                assert!(seen.len() >= 2, "{seen:?}");
            }
        }
    }

    #[test]
    fn gram_polynomial_detrending_leaves_what_no_polynomial_explains() {
        // A quadratic plus a wiggle orthogonal to nothing in particular.
        let x: Vec<f64> = (0..1001)
            .map(|k| {
                let t = f64::from(k);
                3.0 - 0.5 * t + 2e-3 * t * t + (0.7 * t).sin()
            })
            .collect();
        let r = polynomial_residuals(&x, 2);
        for power in 0..3 {
            let dot: f64 = r
                .iter()
                .enumerate()
                .map(|(k, v)| v * (k as f64).powi(power))
                .sum();
            let scale: f64 = (0..1001).map(|k| (k as f64).powi(power)).sum();
            assert!(dot.abs() < 1e-10 * scale, "power {power}: {dot}");
        }
        let line: Vec<f64> = (0..50).map(|k| 1.0 + 2.0 * f64::from(k)).collect();
        assert!(polynomial_residuals(&line, 1)
            .iter()
            .all(|v| v.abs() < 1e-12));
    }

    #[test]
    fn a_constant_series_has_no_noise_type() {
        // Period 4: the block means of 4 are all equal, and their lag-1 correlation is 0/0.
        let x: Vec<f64> = (0..400).map(|k| f64::from(k % 4)).collect();
        let e = noise_id(&x, 4, DataType::Rate, 0, 2).unwrap_err();
        assert!(e.to_string().contains("constant"), "{e}");
        assert!(noise_id(&x, 3, DataType::Rate, 0, 2).is_ok());
        // allan_deviation takes that τ as unidentified: the widest interval, not an α of 0/0.
        let curve = crate::allan::allan_deviation(
            &x,
            &crate::allan::AllanOptions {
                taus: crate::allan::Taus::Explicit(vec![3.0, 4.0]),
                ..crate::allan::AllanOptions::new(1.0)
            },
        )
        .unwrap();
        assert!(!curve.alpha_identified[1]);
        assert_eq!(curve.alpha_range[1], [-2, 2]);
    }

    /// Coverage of the intervals at one sigma on `seeds` simulated records of `n` samples of
    /// white (`walk` false) or random-walk rate noise, counted by τ, whether α was identified
    /// and the α the interval assumes: `(m, identified, alpha) → (records, covered)`.
    fn coverage(
        seeds: u64,
        n: usize,
        walk: bool,
    ) -> std::collections::BTreeMap<(usize, bool, i32), (usize, usize)> {
        let mut counts = std::collections::BTreeMap::new();
        for seed in 1..=seeds {
            let mut rng = crate::random::Rng::new(seed);
            let mut level = 0.0;
            let y: Vec<f64> = (0..n)
                .map(|_| {
                    if walk {
                        level += rng.normal();
                        level
                    } else {
                        rng.normal()
                    }
                })
                .collect();
            let curve =
                crate::allan::allan_deviation(&y, &crate::allan::AllanOptions::new(1.0)).unwrap();
            for (i, &tau) in curve.tau.iter().enumerate() {
                let m = tau.round();
                // The Allan deviation of unit white noise, or of the walk of unit steps
                // (Σ of the (2m - 1) triangle weights squared: m(2m² + 1)/3).
                let truth = if walk {
                    ((2.0 * m * m + 1.0) / (6.0 * m)).sqrt()
                } else {
                    1.0 / m.sqrt()
                };
                let key = (m as usize, curve.alpha_identified[i], curve.alpha[i]);
                let entry = counts.entry(key).or_insert((0, 0));
                entry.0 += 1;
                if curve.low[i] <= truth && truth <= curve.high[i] {
                    entry.1 += 1;
                }
            }
        }
        counts
    }

    /// Prints the coverage table and checks the intervals where α was not identified: covering
    /// nominally in all (within three standard errors) and at least 60 % in every group (τ, α)
    /// of 10 records or more (a carried flicker phase α covered 10–50 % of the time).
    fn check_coverage(seeds: u64, n: usize) {
        for walk in [false, true] {
            let counts = coverage(seeds, n, walk);
            let (mut records, mut covered) = (0, 0);
            for (&(m, identified, alpha), &(k, c)) in &counts {
                let share = c as f64 / k as f64;
                println!(
                    "{} m {m:>6} {} α {alpha:>2}: {k:>4} records, covered {:>5.1} %",
                    if walk { "walk " } else { "white" },
                    if identified {
                        "identified"
                    } else {
                        "assumed   "
                    },
                    100.0 * share
                );
                if !identified {
                    records += k;
                    covered += c;
                    assert!(
                        k < 10 || share >= 0.6,
                        "m {m} α {alpha} assumed: {c} of {k} covered"
                    );
                }
            }
            let share = covered as f64 / records as f64;
            println!("assumed α: {covered} of {records} covered");
            // Three standard errors below nominal (the τ of one record are not independent,
            // so this is loose; the per-group check is the sharp one).
            let floor = ONE_SIGMA - 3.0 * (ONE_SIGMA * (1.0 - ONE_SIGMA) / records as f64).sqrt();
            assert!(records > 0 && share >= floor, "{covered} of {records}");
        }
    }

    #[test]
    fn intervals_where_alpha_is_assumed_cover_the_truth() {
        check_coverage(150, 20_000);
    }

    /// The long version: `cargo test --release --lib coverage_over_300 -- --ignored --nocapture`.
    #[test]
    #[ignore]
    fn coverage_over_300_records_of_1e5() {
        check_coverage(300, 100_000);
    }

    #[test]
    fn nbs14_1000_points_at_1_10_100() {
        // The set tests/web.rs reads through the wasm binding (SP 1065's NBS14), natively.
        let mut n: u64 = 1_234_567_890;
        let y: Vec<f64> = (0..1000)
            .map(|_| {
                let v = n as f64 / 2_147_483_647.0;
                n = 16807 * n % 2_147_483_647;
                v
            })
            .collect();
        let curve = crate::allan::allan_deviation(
            &y,
            &crate::allan::AllanOptions {
                taus: crate::allan::Taus::Explicit(vec![1.0, 10.0, 100.0]),
                ..crate::allan::AllanOptions::new(1.0)
            },
        )
        .unwrap();
        println!(
            "{:?} {:?} {:?}",
            curve.alpha, curve.alpha_identified, curve.alpha_range
        );
        assert_eq!(curve.alpha, [0, 0, -2]);
        assert_eq!(curve.alpha_identified, [true, false, false]);
        assert_eq!(curve.alpha_range, [[0, 0], [0, 1], [-2, 2]]);
    }

    #[test]
    fn one_sigma_interval_brackets_the_deviation() {
        let (low, high) = confidence_interval(1.0, 50.0, ONE_SIGMA).unwrap();
        assert!(low < 1.0 && 1.0 < high);
        assert!(confidence_interval(1.0, 0.0, 0.5).is_err());
        assert!(confidence_interval(1.0, 5.0, 1.0).is_err());
    }
}
