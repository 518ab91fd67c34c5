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

/// Fills `alpha`, `alpha_identified`, `edf`, `low` and `high` of `curve`, whose τ are the
/// averaging factors `ms` of `data` (`phase_points` phase points).
///
/// While at least 30 averaged values remain at m, the noise is identified there (lag-1
/// autocorrelation, as allantools), α clamped to where the variance converges and Greenhall's
/// algorithm applies (2 - 2d ≤ α ≤ 2, d the difference order of the kind). Beyond, or where
/// the series at m is constant, it cannot be: no α is carried from a shorter τ (30–60 block
/// means tell α from α ± 1 poorly, and a carried white or flicker phase α gave 68 % intervals
/// that covered the truth 13–15 % of the time). There α is the one of the five power-law
/// noises α = 2 … −2 (white and flicker phase, angle random walk, bias instability, rate random
/// walk) giving the fewest degrees of freedom, so the interval is the widest any of them gives
/// (the first of 2, 1, 0, … on a tie). Where Greenhall's algorithm refuses every α, edf, low
/// and high are NaN.
pub(crate) fn fill_intervals(
    curve: &mut AllanCurve,
    ms: &[usize],
    data: &[f64],
    phase_points: usize,
    data_type: DataType,
    confidence: f64,
) {
    let (d, overlapping, modified) = match curve.kind {
        Kind::Adev => (2, false, false),
        Kind::Oadev => (2, true, false),
        Kind::Mdev | Kind::Tdev => (2, true, true),
        Kind::Hdev => (3, false, false),
        Kind::Ohdev => (3, true, false),
    };
    let supported = 2 - 2 * d as i32..=2;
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
    let mut sweep = NoiseIdSweep::new(data, data_type);
    for (&m, &dev) in ms.iter().zip(&curve.dev) {
        // The factors rise, so once too few values remain none will follow (no more passes).
        let identified = if sweep.values_at(m) >= MIN_VALUES {
            sweep.at(m, 0, 2).ok()
        } else {
            None
        };
        let (alpha, edf) = match identified {
            Some(id) => {
                let alpha = id.alpha_int.clamp(*supported.start(), *supported.end());
                (alpha, edf_of(alpha, m))
            }
            None => (-2..=2)
                .rev()
                .filter_map(|alpha| edf_of(alpha, m).map(|edf| (alpha, edf)))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map_or((0, None), |(alpha, edf)| (alpha, Some(edf))),
        };
        let edf = edf.unwrap_or(f64::NAN);
        let (low, high) = confidence_interval(dev, edf, confidence).unwrap_or((f64::NAN, f64::NAN));
        curve.alpha.push(alpha);
        curve.alpha_identified.push(identified.is_some());
        curve.edf.push(edf);
        curve.low.push(low);
        curve.high.push(high);
    }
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
        assert_eq!(curve.alpha_identified, [true, false]);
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
    fn one_sigma_interval_brackets_the_deviation() {
        let (low, high) = confidence_interval(1.0, 50.0, ONE_SIGMA).unwrap();
        assert!(low < 1.0 && 1.0 < high);
        assert!(confidence_interval(1.0, 0.0, 0.5).is_err());
        assert!(confidence_interval(1.0, 5.0, 1.0).is_err());
    }
}
