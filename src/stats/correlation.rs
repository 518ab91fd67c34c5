//! Sample autocovariance, autocorrelation (ACF) and partial autocorrelation (PACF).
//!
//! With `d_t = x_t - x̄` and `N` values, the biased autocovariance is
//! `γ(k) = (1/N) Σ_{t=0}^{N-1-k} d_t d_{t+k}`, computed by a real FFT of `d` zero-padded to at
//! least `N + nlags` (so the circular correlation has no wrap-around), `|D|²`, and the inverse.
//! - ACF: `r(k) = γ(k)/γ(0)`, statsmodels `acf(x, nlags, fft=True, adjusted=False)`. Its 95 %
//!   Bartlett band: `band(0) = 0`, `band(k) = z·√((1 + 2 Σ_{j=1}^{k-1} r(j)²)/N)` with
//!   `z = Φ⁻¹(0.975) = 1.95996…` (statsmodels' `alpha=0.05` interval half-width).
//! - PACF: Durbin–Levinson on `γ`, so `pacf(k)` is the last coefficient of the Yule–Walker
//!   AR(k) fit with biased autocovariances, statsmodels `pacf(x, nlags, method='ywm')`.
//!   Its band: `z/√N` (0 at lag 0).
//!
//! Reference: Box, Jenkins & Reinsel, *Time Series Analysis*, §2.1, §3.2; Durbin (1960).

use realfft::num_complex::Complex;
use realfft::RealFftPlanner;
use serde::Serialize;
use statrs::distribution::{ContinuousCDF, Normal};

use crate::error::{Error, Result};
use crate::series::{check_series, scaled_mean, try_with_capacity, Scale};

/// Values per lag `0..=nlags` and the half-width of the 95 % band around zero.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Correlogram {
    /// `values[k]` at lag k; `values[0] = 1`.
    pub values: Vec<f64>,
    /// `band[k]`: a value outside ±band[k] is significant at 5 %.
    pub band: Vec<f64>,
}

/// `Φ⁻¹(1 - α/2)`, the two-sided normal quantile.
pub(crate) fn normal_quantile_two_sided(alpha: f64) -> f64 {
    let normal = Normal::standard();
    normal.inverse_cdf(1.0 - alpha / 2.0)
}

/// Biased autocovariance `γ(0..=nlags)` of the demeaned series, by FFT.
///
/// # Errors
/// [`Error::InvalidInput`] for fewer than `nlags + 1` values or a value that is not finite, or
/// when `γ(0)` lies beyond f64's range ("values too large for the autocovariance").
pub fn autocovariance(x: &[f64], nlags: usize) -> Result<Vec<f64>> {
    const WHAT: &str = "stats::autocovariance";
    check_series(WHAT, "x", x, nlags.saturating_add(1))?;
    let (mut gamma, scale) = unit_autocovariance(WHAT, x, nlags)?;
    scale.up(gamma[0], 2, WHAT, "the autocovariance")?;
    scale.up_all(&mut gamma, 2, WHAT, "the autocovariance")?;
    Ok(gamma)
}

/// The autocovariance of `x · 2^-e` (unit scale, see [`Scale`]) and the scale: every ratio of
/// it (ACF, PACF, Yule–Walker's φ) is that of `x`, whatever the scale of `x`. `x` is checked.
fn unit_autocovariance(what: &'static str, x: &[f64], nlags: usize) -> Result<(Vec<f64>, Scale)> {
    let n = x.len();
    let m = x.len() + nlags;
    let size = fast_fft_len(m.max(2));
    let scale = Scale::of(x);
    let f = scale.down();
    let centre = scaled_mean(x, f);
    let mut buffer = try_with_capacity(size, what, "the FFT buffer")?;
    buffer.extend(x.iter().map(|v| v * f - centre));
    buffer.resize(size, 0.0);

    let mut planner = RealFftPlanner::<f64>::new();
    let forward = planner.plan_fft_forward(size);
    let inverse = planner.plan_fft_inverse(size);
    let mut spectrum = forward.make_output_vec();
    // The lengths match by construction: `buffer` has `size` values, `spectrum` size/2 + 1.
    forward
        .process(&mut buffer, &mut spectrum)
        .map_err(|e| internal(e.to_string()))?;
    for c in &mut spectrum {
        *c = Complex::new(c.norm_sqr(), 0.0);
    }
    inverse
        .process(&mut spectrum, &mut buffer)
        .map_err(|e| internal(e.to_string()))?;
    // realfft does not normalise: the round trip multiplies by `size`.
    let norm = 1.0 / (size as f64 * n as f64);
    buffer.truncate(nlags + 1);
    buffer.iter_mut().for_each(|v| *v *= norm);
    Ok((buffer, scale))
}

/// ACF up to `nlags` with Bartlett's 95 % band.
///
/// ```
/// let x: Vec<f64> = (0..200).map(|k| ((k * 7919) % 101) as f64).collect();
/// let acf = gyrokit::stats::acf(&x, 10).unwrap();
/// assert_eq!(acf.values[0], 1.0);
/// assert_eq!(acf.band[0], 0.0);
/// assert!((acf.band[1] - 1.959963984540054 / 200f64.sqrt()).abs() < 1e-15);
/// ```
///
/// # Errors
/// [`Error::InvalidInput`] when `nlags >= x.len()`, a value is not finite, or `x` is constant.
pub fn acf(x: &[f64], nlags: usize) -> Result<Correlogram> {
    let (gamma, _) = correlation_input("stats::acf", x, nlags, x.len().saturating_sub(1))?;
    let values: Vec<f64> = gamma.iter().map(|g| g / gamma[0]).collect();
    let z = normal_quantile_two_sided(0.05);
    let n = x.len() as f64;
    // band(k) uses r(1..k-1): the running sum lags one behind.
    let mut band = Vec::with_capacity(values.len());
    let mut sum_sq = 0.0;
    for (k, r) in values.iter().enumerate() {
        band.push(if k == 0 {
            0.0
        } else {
            z * ((1.0 + 2.0 * sum_sq) / n).sqrt()
        });
        if k >= 1 {
            sum_sq += r * r;
        }
    }
    Ok(Correlogram { values, band })
}

/// PACF up to `nlags` by Durbin–Levinson on the biased autocovariance, with the `z/√N` band.
///
/// # Errors
/// [`Error::InvalidInput`] when `nlags >= x.len() / 2` (statsmodels' limit), a value is not
/// finite, or `x` is constant.
pub fn pacf(x: &[f64], nlags: usize) -> Result<Correlogram> {
    let (gamma, _) = correlation_input("stats::pacf", x, nlags, (x.len() / 2).saturating_sub(1))?;
    let mut values = vec![1.0];
    values.extend(durbin_levinson(&gamma, nlags).partial);
    let z = normal_quantile_two_sided(0.05);
    let half_width = z / (x.len() as f64).sqrt();
    let band = (0..=nlags)
        .map(|k| if k == 0 { 0.0 } else { half_width })
        .collect();
    Ok(Correlogram { values, band })
}

/// What Durbin–Levinson gives for order k from `γ(0..=k)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Levinson {
    /// The Yule–Walker AR(k) coefficients φ₁…φ_k.
    pub phi: Vec<f64>,
    /// The partial autocorrelations at lags 1…k (the last coefficient of each order).
    pub partial: Vec<f64>,
    /// The innovation variance of the AR(k) fit, `γ(0) Π (1 - a_j²)`.
    pub variance: f64,
}

/// Durbin–Levinson: solves the Yule–Walker equations `Σ_j φ_j γ(|i-j|) = γ(i)` for orders
/// 1…k in O(k²), `a_k = (γ(k) - Σ_{j<k} φ_j γ(k-j)) / v_{k-1}`, `φ_j ← φ_j - a_k φ_{k-j}`,
/// `v_k = v_{k-1}(1 - a_k²)`.
pub fn durbin_levinson(gamma: &[f64], order: usize) -> Levinson {
    let mut phi: Vec<f64> = Vec::with_capacity(order);
    let mut partial = Vec::with_capacity(order);
    let mut variance = gamma[0];
    for k in 1..=order {
        let num = gamma[k] - (1..k).map(|j| phi[j - 1] * gamma[k - j]).sum::<f64>();
        let a = num / variance;
        let previous = phi.clone();
        for j in 1..k {
            phi[j - 1] = previous[j - 1] - a * previous[k - j - 1];
        }
        phi.push(a);
        partial.push(a);
        variance *= 1.0 - a * a;
    }
    Levinson {
        phi,
        partial,
        variance,
    }
}

/// Yule–Walker AR(`order`) coefficients of the demeaned series from its biased autocovariance
/// (statsmodels `yule_walker(x, order, method='mle')`), and the innovation variance.
///
/// # Errors
/// [`Error::InvalidInput`] for a series too short for the order, non-finite or constant.
pub fn yule_walker(x: &[f64], order: usize) -> Result<Levinson> {
    const WHAT: &str = "stats::yule_walker";
    let (gamma, scale) = correlation_input(WHAT, x, order, x.len().saturating_sub(1))?;
    let mut fit = durbin_levinson(&gamma, order);
    fit.variance = scale.up(fit.variance, 2, WHAT, "the innovation variance")?;
    Ok(fit)
}

/// Checks `nlags <= max_lag` and that `x` is not constant; returns `γ(0..=nlags)` at unit
/// scale and the scale (see [`unit_autocovariance`]).
fn correlation_input(
    what: &'static str,
    x: &[f64],
    nlags: usize,
    max_lag: usize,
) -> Result<(Vec<f64>, Scale)> {
    check_series(what, "x", x, 2)?;
    if nlags > max_lag {
        return Err(Error::InvalidInput {
            what,
            message: format!(
                "nlags = {nlags} is too large for {} values (at most {max_lag})",
                x.len()
            ),
        });
    }
    let (gamma, scale) = unit_autocovariance(what, x, nlags)?;
    if gamma[0] <= 0.0 {
        return Err(Error::InvalidInput {
            what,
            message: "x is constant: its autocorrelation is undefined".into(),
        });
    }
    Ok((gamma, scale))
}

/// The smallest even length ≥ `n` whose prime factors are 2, 3, 5, 7 (fast for RustFFT).
fn fast_fft_len(n: usize) -> usize {
    let mut m = n + (n % 2);
    loop {
        let mut r = m;
        for p in [2, 3, 5, 7] {
            while r % p == 0 {
                r /= p;
            }
        }
        if r == 1 {
            return m;
        }
        m += 2;
    }
}

fn internal(message: String) -> Error {
    Error::InvalidInput {
        what: "stats::autocovariance",
        message: format!("FFT failed: {message}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The O(N·nlags) definition, as the oracle for the FFT path.
    fn naive_autocovariance(x: &[f64], nlags: usize) -> Vec<f64> {
        let n = x.len();
        let m = x.iter().sum::<f64>() / n as f64;
        (0..=nlags)
            .map(|k| (0..n - k).map(|t| (x[t] - m) * (x[t + k] - m)).sum::<f64>() / n as f64)
            .collect()
    }

    fn lcg_series(n: usize) -> Vec<f64> {
        let mut s = 1u64;
        let mut prev = 0.0;
        (0..n)
            .map(|_| {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let e = (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
                prev = 0.6 * prev + e;
                prev
            })
            .collect()
    }

    #[test]
    fn fft_autocovariance_equals_the_definition() {
        for n in [2, 3, 17, 100, 1001] {
            let x = lcg_series(n);
            let nlags = (n - 1).min(40);
            let fast = autocovariance(&x, nlags).unwrap();
            let slow = naive_autocovariance(&x, nlags);
            for (a, b) in fast.iter().zip(&slow) {
                assert!((a - b).abs() <= 1e-13 * slow[0], "n={n}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn pacf_of_ar1_is_phi_then_small() {
        let x = lcg_series(20000);
        let p = pacf(&x, 5).unwrap();
        assert!((p.values[1] - 0.6).abs() < 0.03, "{:?}", p.values);
        assert!(p.values[2..].iter().all(|v| v.abs() < 0.03));
        // Lag 1 of the PACF is the lag-1 autocorrelation.
        let a = acf(&x, 1).unwrap();
        assert!((p.values[1] - a.values[1]).abs() < 1e-15);
    }

    #[test]
    fn limits_and_constant_series() {
        assert!(acf(&[1.0, 2.0, 3.0], 3).is_err());
        assert!(pacf(&[1.0, 2.0, 3.0, 4.0], 2).is_err());
        let e = acf(&[2.0; 10], 2).unwrap_err();
        assert!(e.to_string().contains("constant"), "{e}");
    }

    #[test]
    fn fast_lengths() {
        assert_eq!(fast_fft_len(2), 2);
        assert_eq!(fast_fft_len(11), 12);
        assert_eq!(fast_fft_len(23), 24);
        assert_eq!(fast_fft_len(2 * 11 * 13 + 1), 288);
    }
}
