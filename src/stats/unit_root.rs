//! Stationarity tests: augmented Dickey–Fuller (null: a unit root) and KPSS (null: stationary).
//!
//! **ADF**, regression with a constant, as statsmodels `adfuller(x, regression='c')`:
//! `Δx_t = α + γ x_{t-1} + Σ_{i=1}^{p} δ_i Δx_{t-i} + e_t`, statistic = t-value of γ.
//! The lag p is chosen by AIC (default), BIC or the last significant t (|t| ≥ 1.645), from
//! 0..=maxlag with `maxlag = min(⌈12 (N/100)^{1/4}⌉, N/2 - 2)`, all fits on the common sample
//! that maxlag leaves; the chosen p is then refitted on its own, longer sample.
//! OLS information criteria: `llf = -n/2 (ln 2π + ln(SSR/n) + 1)`, `AIC = -2 llf + 2k`,
//! `BIC = -2 llf + k ln n`. p-value: MacKinnon (1994) response surface `Φ(Σ c_i τ^i)`;
//! critical values: MacKinnon (2010) `b0 + b1/n + b2/n² + b3/n³`.
//!
//! **KPSS**, level stationarity, as statsmodels `kpss(x, regression='c', nlags='auto')`:
//! with `e_t = x_t - x̄` and `S_t = Σ_{s≤t} e_s`, `η = Σ S_t² / N²`,
//! `σ̂² = (1/N)[Σ e_t² + 2 Σ_{i=1}^{l} (1 - i/(l+1)) Σ_t e_t e_{t-i}]` (Newey–West), statistic
//! `η/σ̂²`. `l` by Hobijn, Franses & Ooms (1998) (`'auto'`), `⌈12 (N/100)^{1/4}⌉` (`'legacy'`) or
//! given. p-value interpolated in the KPSS (1992) table, so it lies in [0.01, 0.10].

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::series::{check_series, scaled_mean, try_collect, Scale};
use crate::stats::ols::LeastSquares;

/// How the ADF lag is chosen: `'AIC'`, `'BIC'`, `'t-stat'` or `'none'` (statsmodels' names;
/// lower case accepted too).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
pub enum AutoLag {
    /// Minimum Akaike criterion (statsmodels' default).
    #[serde(rename = "AIC", alias = "aic")]
    Aic,
    /// Minimum Bayesian criterion.
    #[serde(rename = "BIC", alias = "bic")]
    Bic,
    /// From maxlag down, the first lag whose t-value is significant at 5 % (|t| ≥ 1.645).
    #[serde(rename = "t-stat")]
    TStat,
    /// No search: use maxlag.
    #[serde(rename = "none")]
    Fixed,
}

/// The deterministic terms of the test regression: only the constant is implemented.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
pub enum Regression {
    /// A constant (statsmodels' `'c'`).
    #[default]
    #[serde(rename = "c")]
    Constant,
}

/// Options of [`adf_test`].
#[derive(Debug, Clone, PartialEq, Eq, Deserialize)]
#[serde(default, rename_all = "camelCase", deny_unknown_fields)]
pub struct AdfOptions {
    /// Largest lag tried; default `min(⌈12 (N/100)^{1/4}⌉, N/2 - 2)`.
    pub max_lag: Option<usize>,
    /// Lag selection; default AIC.
    pub autolag: AutoLag,
    /// The regression's deterministic terms (the constant only).
    pub regression: Regression,
}

impl Default for AdfOptions {
    fn default() -> Self {
        AdfOptions {
            max_lag: None,
            autolag: AutoLag::Aic,
            regression: Regression::Constant,
        }
    }
}

/// ADF critical values of the statistic at 1 %, 5 % and 10 %.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AdfCriticalValues {
    /// Reject a unit root at 1 % below this.
    #[serde(rename = "1%")]
    pub one: f64,
    /// At 5 %.
    #[serde(rename = "5%")]
    pub five: f64,
    /// At 10 %.
    #[serde(rename = "10%")]
    pub ten: f64,
}

/// Result of [`adf_test`].
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct AdfResult {
    /// t-value of γ.
    pub statistic: f64,
    /// MacKinnon's approximate p-value.
    pub p_value: f64,
    /// Lagged differences in the final regression.
    pub used_lag: usize,
    /// Observations in the final regression.
    pub nobs: usize,
    /// Critical values for `nobs`.
    pub critical_values: AdfCriticalValues,
    /// Best information criterion (or |t| for `TStat`); `None` for `Fixed`.
    pub ic_best: Option<f64>,
    /// The largest lag considered.
    pub max_lag: usize,
}

/// The augmented Dickey–Fuller test with a constant.
///
/// # Errors
/// [`Error::InvalidInput`] for a constant or too short series or a non-finite value;
/// [`Error::InvalidOption`] for a `max_lag` the series cannot support.
pub fn adf_test(x: &[f64], options: &AdfOptions) -> Result<AdfResult> {
    const WHAT: &str = "stats::adf_test";
    check_series(WHAT, "x", x, 6)?;
    if x.iter().all(|&v| v == x[0]) {
        return Err(Error::InvalidInput {
            what: WHAT,
            message: "x is constant".into(),
        });
    }
    let n = x.len();
    // One deterministic term (the constant).
    let limit = (n / 2).saturating_sub(2);
    let max_lag = match options.max_lag {
        None => ((12.0 * (n as f64 / 100.0).powf(0.25)).ceil() as usize).min(limit),
        Some(m) if m <= limit => m,
        Some(m) => {
            return Err(Error::InvalidOption {
                name: "max_lag".into(),
                message: format!("{m} is too large for {n} values (at most {limit})"),
            })
        }
    };
    // The statistic is free of the level and the scale of x: the regression runs on
    // `x · 2^-e - mean` (unit scale, centred), so that neither a record of 1e300 values overflows
    // nor an offset of 1e12 over unit noise makes the level column collinear with the constant.
    let (x, scale) = &unit_centred(WHAT, x)?;
    let dx: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();

    let (used_lag, ic_best) = match options.autolag {
        AutoLag::Fixed => (max_lag, None),
        criterion => {
            // Columns: constant, level, lag 1..=max_lag; fits on the first 2 + p columns.
            let tri = adf_regression(x, &dx, max_lag, max_lag)?;
            let nobs = tri.nobs() as f64;
            let mut best = (f64::INFINITY, 0usize);
            if criterion == AutoLag::TStat {
                best = (0.0, 0);
                for p in (0..=max_lag).rev() {
                    let t = tri.nested_last_t(2 + p).abs();
                    best = (t, p);
                    if t >= 1.644_853_626_951_472_2 {
                        break;
                    }
                }
            } else {
                for p in 0..=max_lag {
                    let k = (2 + p) as f64;
                    let ssr = tri.nested_ssr(2 + p);
                    let llf =
                        -nobs / 2.0 * ((2.0 * std::f64::consts::PI).ln() + (ssr / nobs).ln() + 1.0);
                    let penalty = if criterion == AutoLag::Aic {
                        2.0 * k
                    } else {
                        k * nobs.ln()
                    };
                    let ic = -2.0 * llf + penalty;
                    // Strictly smaller: ties go to the shorter lag, as statsmodels' min().
                    if ic < best.0 {
                        best = (ic, p);
                    }
                }
            }
            // The criterion in the units of x: ln(SSR/n) gains 2e·ln 2 at scale 2^e.
            let units = if criterion == AutoLag::TStat {
                0.0
            } else {
                nobs * 2.0 * f64::from(scale.exponent()) * std::f64::consts::LN_2
            };
            (best.1, Some(best.0 + units))
        }
    };

    let sample_lag = if options.autolag == AutoLag::Fixed {
        max_lag
    } else {
        used_lag
    };
    let tri = adf_regression(x, &dx, used_lag, sample_lag)?;
    let statistic = tri.fit().t_value(1);
    let nobs = tri.nobs();
    Ok(AdfResult {
        statistic,
        p_value: mackinnon_p(statistic),
        used_lag,
        nobs,
        critical_values: mackinnon_critical(nobs as f64),
        ic_best,
        max_lag,
    })
}

/// `x · 2^-e - mean`: `x` at unit scale (see [`crate::series::Scale`]), centred; and the scale.
fn unit_centred(what: &'static str, x: &[f64]) -> Result<(Vec<f64>, Scale)> {
    let scale = Scale::of(x);
    let f = scale.down();
    let m = scaled_mean(x, f);
    let centred = try_collect(x.len(), x.iter().map(|v| v * f - m), what, "a copy of x")?;
    Ok((centred, scale))
}

/// The ADF regression with `lags` lagged differences on the sample that `sample_lag` leaves:
/// rows t = sample_lag..N-2 of `Δx_t ~ [1, x_t, Δx_{t-1}, …, Δx_{t-lags}]`.
fn adf_regression(
    x: &[f64],
    dx: &[f64],
    lags: usize,
    sample_lag: usize,
) -> Result<crate::stats::ols::Triangle> {
    let mut ls = LeastSquares::new(2 + lags);
    let mut row = vec![0.0; 2 + lags];
    for t in sample_lag..dx.len() {
        row[0] = 1.0;
        row[1] = x[t];
        for i in 1..=lags {
            row[1 + i] = dx[t - i];
        }
        ls.push(&row, dx[t]);
    }
    ls.finish()
}

/// MacKinnon (1994) p-value for the ADF t with a constant, N = 1 (statsmodels' tables).
fn mackinnon_p(tau: f64) -> f64 {
    const TAU_MAX: f64 = 2.74;
    const TAU_MIN: f64 = -18.83;
    const TAU_STAR: f64 = -1.61;
    const SMALL_P: [f64; 3] = [2.1659, 1.4412, 3.8269e-2];
    const LARGE_P: [f64; 4] = [1.7339, 9.3202e-1, -1.2745e-1, -1.0368e-2];
    if tau > TAU_MAX {
        return 1.0;
    }
    if tau < TAU_MIN {
        return 0.0;
    }
    let coefficients: &[f64] = if tau <= TAU_STAR { &SMALL_P } else { &LARGE_P };
    let z = coefficients.iter().rev().fold(0.0, |acc, c| acc * tau + c);
    standard_normal_cdf(z)
}

/// MacKinnon (2010) critical values for the ADF t with a constant, N = 1.
fn mackinnon_critical(nobs: f64) -> AdfCriticalValues {
    const TAU_C: [[f64; 4]; 3] = [
        [-3.43035, -6.5393, -16.786, -79.433],
        [-2.86154, -2.8903, -4.234, -40.040],
        [-2.56677, -1.5384, -2.809, 0.0],
    ];
    let at = |b: &[f64; 4]| b[0] + b[1] / nobs + b[2] / nobs.powi(2) + b[3] / nobs.powi(3);
    AdfCriticalValues {
        one: at(&TAU_C[0]),
        five: at(&TAU_C[1]),
        ten: at(&TAU_C[2]),
    }
}

fn standard_normal_cdf(z: f64) -> f64 {
    use statrs::distribution::{ContinuousCDF, Normal};
    Normal::standard().cdf(z)
}

/// How many lags the KPSS long-run variance uses: `'auto'`, `'legacy'` or a number.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum KpssLags {
    /// Hobijn, Franses & Ooms (1998), statsmodels' `'auto'`.
    #[default]
    Auto,
    /// `⌈12 (N/100)^{1/4}⌉`, statsmodels' `'legacy'`.
    Legacy,
    /// This many.
    Fixed(usize),
}

impl<'de> Deserialize<'de> for KpssLags {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct Lags;
        impl serde::de::Visitor<'_> for Lags {
            type Value = KpssLags;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("'auto', 'legacy' or a whole number of lags")
            }
            fn visit_str<E: serde::de::Error>(self, s: &str) -> std::result::Result<KpssLags, E> {
                match s {
                    "auto" => Ok(KpssLags::Auto),
                    "legacy" => Ok(KpssLags::Legacy),
                    _ => Err(E::invalid_value(serde::de::Unexpected::Str(s), &self)),
                }
            }
            fn visit_i64<E: serde::de::Error>(self, n: i64) -> std::result::Result<KpssLags, E> {
                u64::try_from(n)
                    .map_err(|_| E::invalid_value(serde::de::Unexpected::Signed(n), &self))
                    .and_then(|n| self.visit_u64(n))
            }
            fn visit_u64<E: serde::de::Error>(self, n: u64) -> std::result::Result<KpssLags, E> {
                usize::try_from(n)
                    .map(KpssLags::Fixed)
                    .map_err(|_| E::invalid_value(serde::de::Unexpected::Unsigned(n), &self))
            }
        }
        d.deserialize_any(Lags)
    }
}

/// Options of [`kpss_test`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct KpssOptions {
    /// The lags of the long-run variance; default `'auto'`.
    pub nlags: KpssLags,
    /// The regression's deterministic terms (the constant only).
    pub regression: Regression,
}

/// KPSS critical values of the statistic at 10 %, 5 %, 2.5 % and 1 %.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct KpssCriticalValues {
    /// Reject stationarity at 10 % above this.
    #[serde(rename = "10%")]
    pub ten: f64,
    /// At 5 %.
    #[serde(rename = "5%")]
    pub five: f64,
    /// At 2.5 %.
    #[serde(rename = "2.5%")]
    pub two_and_half: f64,
    /// At 1 %.
    #[serde(rename = "1%")]
    pub one: f64,
}

/// Result of [`kpss_test`].
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct KpssResult {
    /// `η / σ̂²`.
    pub statistic: f64,
    /// Interpolated in the table; clipped to [0.01, 0.10].
    pub p_value: f64,
    /// Lags of the long-run variance.
    pub lags: usize,
    /// The table.
    pub critical_values: KpssCriticalValues,
    /// `"smaller"` or `"greater"` when the true p-value lies beyond the table's end.
    pub p_value_beyond_table: Option<&'static str>,
}

/// The KPSS test of level stationarity.
///
/// # Errors
/// [`Error::InvalidInput`] for fewer than 3 values, a non-finite value or a constant series;
/// [`Error::InvalidOption`] for lags ≥ N.
pub fn kpss_test(x: &[f64], lags: KpssLags) -> Result<KpssResult> {
    const WHAT: &str = "stats::kpss_test";
    check_series(WHAT, "x", x, 3)?;
    let n = x.len();
    // The statistic is scale-free: the residuals at unit scale.
    let (e, _) = unit_centred(WHAT, x)?;
    let lagged = |i: usize| -> f64 { e[i..].iter().zip(&e[..n - i]).map(|(a, b)| a * b).sum() };
    let sum_sq: f64 = e.iter().map(|v| v * v).sum();
    if sum_sq == 0.0 {
        return Err(Error::InvalidInput {
            what: WHAT,
            message: "x is constant".into(),
        });
    }
    let lags = match lags {
        KpssLags::Auto => {
            let cov_lags = (n as f64).powf(2.0 / 9.0) as usize;
            let (mut s0, mut s1) = (sum_sq / n as f64, 0.0);
            for i in 1..=cov_lags.min(n - 1) {
                let p = lagged(i) / (n as f64 / 2.0);
                s0 += p;
                s1 += i as f64 * p;
            }
            let s_hat = s1 / s0;
            let gamma = 1.1447 * (s_hat * s_hat).powf(1.0 / 3.0);
            ((gamma * (n as f64).powf(1.0 / 3.0)) as usize).min(n - 1)
        }
        KpssLags::Legacy => ((12.0 * (n as f64 / 100.0).powf(0.25)).ceil() as usize).min(n - 1),
        KpssLags::Fixed(l) if l < n => l,
        KpssLags::Fixed(l) => {
            return Err(Error::InvalidOption {
                name: "nlags".into(),
                message: format!("{l} lags need more than {n} values"),
            })
        }
    };
    let mut partial = 0.0;
    let eta = e
        .iter()
        .map(|v| {
            partial += v;
            partial * partial
        })
        .sum::<f64>()
        / (n as f64 * n as f64);
    let mut s_hat = sum_sq;
    for i in 1..=lags {
        s_hat += 2.0 * lagged(i) * (1.0 - i as f64 / (lags as f64 + 1.0));
    }
    let statistic = eta / (s_hat / n as f64);

    const CRIT: [f64; 4] = [0.347, 0.463, 0.574, 0.739];
    const PVALS: [f64; 4] = [0.10, 0.05, 0.025, 0.01];
    let (p_value, beyond) = if statistic <= CRIT[0] {
        (PVALS[0], Some("greater"))
    } else if statistic >= CRIT[3] {
        (PVALS[3], Some("smaller"))
    } else {
        let i = (0..3).find(|&i| statistic <= CRIT[i + 1]).unwrap_or(2);
        let w = (statistic - CRIT[i]) / (CRIT[i + 1] - CRIT[i]);
        (PVALS[i] + w * (PVALS[i + 1] - PVALS[i]), None)
    };
    Ok(KpssResult {
        statistic,
        p_value,
        lags,
        critical_values: KpssCriticalValues {
            ten: CRIT[0],
            five: CRIT[1],
            two_and_half: CRIT[2],
            one: CRIT[3],
        },
        p_value_beyond_table: beyond,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn noise(n: usize, seed: u64) -> Vec<f64> {
        let mut rng = crate::random::Rng::new(seed);
        (0..n).map(|_| rng.normal()).collect()
    }

    #[test]
    fn white_noise_rejects_a_unit_root_and_a_random_walk_does_not() {
        let e = noise(2000, 3);
        let adf = adf_test(&e, &AdfOptions::default()).unwrap();
        assert!(adf.p_value < 0.01, "{adf:?}");
        let mut walk = e.clone();
        for i in 1..walk.len() {
            walk[i] += walk[i - 1];
        }
        let adf = adf_test(&walk, &AdfOptions::default()).unwrap();
        assert!(adf.p_value > 0.05, "{adf:?}");
        let kpss = kpss_test(&walk, KpssLags::Auto).unwrap();
        assert_eq!(kpss.p_value, 0.01);
        assert_eq!(kpss.p_value_beyond_table, Some("smaller"));
    }

    #[test]
    fn mackinnon_tables() {
        // Critical values at large n tend to MacKinnon's asymptotic ones.
        let c = mackinnon_critical(1e12);
        assert!((c.five + 2.86154).abs() < 1e-9);
        assert_eq!(mackinnon_p(3.0), 1.0);
        assert_eq!(mackinnon_p(-20.0), 0.0);
        // The 5 % critical value has p close to 0.05.
        assert!((mackinnon_p(-2.86154) - 0.05).abs() < 0.002);
    }

    #[test]
    fn bad_inputs() {
        assert!(adf_test(&[1.0; 50], &AdfOptions::default()).is_err());
        let opts = AdfOptions {
            max_lag: Some(40),
            ..AdfOptions::default()
        };
        assert!(adf_test(&noise(50, 1), &opts).is_err());
        assert!(kpss_test(&noise(10, 1), KpssLags::Fixed(10)).is_err());
        assert!(serde_json::from_str::<AutoLag>("\"aicc\"").is_err());
        assert_eq!(
            serde_json::from_str::<AutoLag>("\"aic\"").unwrap(),
            AutoLag::Aic
        );
    }
}
