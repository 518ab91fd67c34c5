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

/// Fills `alpha`, `edf`, `low` and `high` of `curve`, whose τ are the averaging factors `ms` of
/// `data` (`phase_points` phase points), as Stable32 does: the noise is identified on `data` at
/// each m while at least 30 averaged values remain, and the last identification is carried on to
/// the longer τ (white rate noise when even m = 1 has too few). α is clamped to where the variance
/// converges and Greenhall's algorithm applies (2 - 2d ≤ α ≤ 2, d the difference order of the
/// kind); where it still refuses, edf, low and high are NaN.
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
    let mut alpha = 0;
    for (&m, &dev) in ms.iter().zip(&curve.dev) {
        if let Ok(id) = noise_id(data, m, data_type, 0, 2) {
            alpha = id.alpha_int.clamp(2 - 2 * d as i32, 2);
        }
        let edf = edf_greenhall(
            alpha,
            d,
            m as f64,
            phase_points as f64,
            overlapping,
            modified,
        )
        .ok()
        .filter(|e| e.is_finite() && *e > 0.0)
        .unwrap_or(f64::NAN);
        let (low, high) = confidence_interval(dev, edf, confidence).unwrap_or((f64::NAN, f64::NAN));
        curve.alpha.push(alpha);
        curve.edf.push(edf);
        curve.low.push(low);
        curve.high.push(high);
    }
}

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
/// [`Error::InvalidInput`] when fewer than 30 values remain after averaging (too few to tell).
pub fn noise_id(
    x: &[f64],
    m: usize,
    data_type: DataType,
    dmin: usize,
    dmax: usize,
) -> Result<NoiseId> {
    let m = m.max(1);
    // The lag-1 correlations are scale-free: taken on x · 2^-e, so that no sum overflows.
    let f = crate::series::Scale::of(x).down();
    let mut series: Vec<f64> = match data_type {
        DataType::Phase => {
            let decimated: Vec<f64> = x.iter().step_by(m).map(|v| v * f).collect();
            polynomial_residuals(&decimated, 2)
        }
        DataType::Rate => {
            let averaged: Vec<f64> = x
                .chunks_exact(m)
                .map(|block| block.iter().map(|v| v * f).sum::<f64>() / m as f64)
                .collect();
            polynomial_residuals(&averaged, 1)
        }
    };
    if series.len() < 30 {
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
        series = series.windows(2).map(|w| w[1] - w[0]).collect();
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
    fn one_sigma_interval_brackets_the_deviation() {
        let (low, high) = confidence_interval(1.0, 50.0, ONE_SIGMA).unwrap();
        assert!(low < 1.0 && 1.0 < high);
        assert!(confidence_interval(1.0, 0.0, 0.5).is_err());
        assert!(confidence_interval(1.0, 5.0, 1.0).is_err());
    }
}
