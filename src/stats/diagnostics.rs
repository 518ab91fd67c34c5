//! Whiteness and normality tests of a series (or of a model's residuals).
//!
//! - **Ljung–Box**, statsmodels `acorr_ljungbox(x, lags, model_df)`: with the ACF `r(k)`,
//!   `Q(h) = N (N + 2) Σ_{k=1}^{h} r(k)² / (N - k)`, p-value `P(χ²_{h - model_df} > Q(h))`
//!   (undefined where `h ≤ model_df`: NaN in Rust, `null` in the JSON, with a note). The null: no
//!   autocorrelation up to lag h. `model_df ≥ lags` is refused.
//! - **Jarque–Bera**, statsmodels `jarque_bera(x)`: with the biased skewness S and (non-excess)
//!   kurtosis K, `JB = N/6 (S² + (K - 3)²/4)`, p-value `P(χ²_2 > JB)`. The null: normal.

use serde::{Deserialize, Serialize};
use statrs::distribution::{ChiSquared, Continuous, ContinuousCDF};

use crate::error::{Error, Result};
use crate::series::{check_series, describe, try_collect, Scale};
use crate::stats::correlation::acf;

/// Result of [`ljung_box`]: the statistic at every lag 1..=lags, and at the last one.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct LjungBox {
    /// `Q(lags)`.
    pub statistic: f64,
    /// Its p-value.
    pub p_value: f64,
    /// `Q(h)` for h = 1..=lags.
    pub statistics: Vec<f64>,
    /// p-values for h = 1..=lags; NaN (serialised as `null`) where h ≤ `model_df`, which leaves
    /// no degree of freedom.
    #[serde(serialize_with = "crate::series::nan_as_null")]
    pub p_values: Vec<f64>,
}

/// Options of [`ljung_box`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(default, rename_all = "camelCase", deny_unknown_fields)]
pub struct LjungBoxOptions {
    /// Parameters fitted to the series (e.g. p + q of an ARMA whose residuals are tested),
    /// subtracted from the degrees of freedom.
    pub model_df: usize,
}

/// The Ljung–Box portmanteau test up to `lags`, with `model_df` fitted parameters subtracted
/// from the degrees of freedom.
///
/// # Errors
/// [`Error::InvalidInput`] when `lags` is 0 or not below N, a value is not finite, or the series
/// is constant; [`Error::InvalidOption`] (`model_df`) when `model_df ≥ lags` (no degree of
/// freedom left at the last lag: the p-value would be undefined).
pub fn ljung_box(x: &[f64], lags: usize, model_df: usize) -> Result<LjungBox> {
    if lags == 0 {
        return Err(Error::InvalidOption {
            name: "lags".into(),
            message: "must be at least 1".into(),
        });
    }
    if model_df >= lags {
        return Err(Error::InvalidOption {
            name: "model_df".into(),
            message: format!(
                "{model_df} fitted parameters leave no degree of freedom at lag {lags}: \
                 model_df must be below lags"
            ),
        });
    }
    let r = acf(x, lags)?.values;
    let n = x.len() as f64;
    let mut q = 0.0;
    let mut statistics = Vec::with_capacity(lags);
    let mut p_values = Vec::with_capacity(lags);
    for (h, rh) in r.iter().enumerate().skip(1) {
        q += rh * rh / (n - h as f64);
        let statistic = n * (n + 2.0) * q;
        statistics.push(statistic);
        p_values.push(chi2_sf(statistic, h as f64 - model_df as f64));
    }
    Ok(LjungBox {
        statistic: statistics[lags - 1],
        p_value: p_values[lags - 1],
        statistics,
        p_values,
    })
}

/// Result of [`jarque_bera`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct JarqueBera {
    /// `JB`.
    pub statistic: f64,
    /// `P(χ²_2 > JB)`.
    pub p_value: f64,
    /// Biased skewness.
    pub skewness: f64,
    /// Kurtosis, not excess (3 for a normal), as statsmodels returns it.
    pub kurtosis: f64,
}

/// The Jarque–Bera normality test.
///
/// # Errors
/// [`Error::InvalidInput`] for fewer than 2 values, a non-finite value or a constant series.
pub fn jarque_bera(x: &[f64]) -> Result<JarqueBera> {
    const WHAT: &str = "stats::jarque_bera";
    check_series(WHAT, "x", x, 2)?;
    // Skewness and kurtosis are scale-free: taken on the unit-scale copy, so that values whose
    // variance overflows (1e200) are tested too.
    let f = Scale::of(x).down();
    let scaled = try_collect(x.len(), x.iter().map(|v| v * f), WHAT, "a copy of x")?;
    let d = describe(&scaled)?;
    let (Some(skewness), Some(kurtosis)) = (d.skewness, d.kurtosis) else {
        return Err(Error::InvalidInput {
            what: WHAT,
            message: "x is constant: its skewness and kurtosis are undefined".into(),
        });
    };
    let n = d.n as f64;
    let statistic = n / 6.0 * (skewness.powi(2) + kurtosis.powi(2) / 4.0);
    Ok(JarqueBera {
        statistic,
        p_value: chi2_sf(statistic, 2.0),
        skewness,
        kurtosis: kurtosis + 3.0,
    })
}

/// `P(χ²_df > x)`; NaN for `df ≤ 0`.
pub(crate) fn chi2_sf(x: f64, df: f64) -> f64 {
    match ChiSquared::new(df) {
        Ok(chi2) if df > 0.0 => chi2.sf(x),
        _ => f64::NAN,
    }
}

/// The χ² quantile: x with `P(χ²_df ≤ x) = p`, for 0 < p < 1 and df > 0 (NaN otherwise).
///
/// statrs' own `inverse_cdf` stops its bisection early (at ν = 300, p = 0.1587 it returns
/// 275.4629 for 275.5324), while its CDF, the regularised incomplete gamma, is accurate to about
/// 1e-13. So: a Wilson–Hilferty start, then Newton steps on whichever tail is smaller (the
/// complement keeps its digits), each kept inside a bracket that halves when a step leaves it.
pub(crate) fn chi2_quantile(p: f64, df: f64) -> f64 {
    let Ok(chi2) = ChiSquared::new(df) else {
        return f64::NAN;
    };
    if !(p > 0.0 && p < 1.0) {
        return f64::NAN;
    }
    let upper = p > 0.5;
    // g(x) increases in x and is zero at the quantile.
    let g = |x: f64| {
        if upper {
            (1.0 - p) - chi2.sf(x)
        } else {
            chi2.cdf(x) - p
        }
    };
    let z = statrs::distribution::Normal::standard().inverse_cdf(p);
    let h = 2.0 / (9.0 * df);
    let mut x = (df * (1.0 - h + z * h.sqrt()).powi(3)).max(df * 1e-3);
    let (mut lo, mut hi) = (0.0, f64::INFINITY);
    for _ in 0..200 {
        let gx = g(x);
        if gx == 0.0 {
            return x;
        }
        if gx < 0.0 {
            lo = x;
        } else {
            hi = x;
        }
        let density = chi2.pdf(x);
        let mut next = x - gx / density;
        if !(next > lo && next < hi && next.is_finite()) {
            next = if hi.is_finite() {
                0.5 * (lo + hi)
            } else {
                2.0 * x
            };
        }
        if (next - x).abs() <= 4.0 * f64::EPSILON * x {
            return next;
        }
        x = next;
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chi2_survival_known_values() {
        // P(χ²_2 > x) = exp(-x/2).
        for x in [0.1, 1.0, 5.0, 30.0] {
            assert!((chi2_sf(x, 2.0) - (-x / 2.0f64).exp()).abs() < 1e-15);
        }
        assert!(chi2_sf(1.0, 0.0).is_nan());
    }

    #[test]
    fn chi2_quantiles_equal_scipy() {
        // scipy.stats.chi2.ppf(p, df), printed with repr.
        let cases = [
            (0.158_655_253_931_457_07, 300.0, 275.532_422_703_778_14),
            (0.841_344_746_068_542_9, 300.0, 324.467_775_102_452_7),
            (0.025, 1.5, 0.013_113_021_163_018_94),
            (0.975, 1.5, 6.275_807_973_333_609),
            (0.5, 4.0, 3.356_693_980_033_322_4),
            (0.001, 37.2, 16.094_098_020_68),
            (0.999_999, 2.0, 27.631_021_115_871_036),
            (0.158_655_253_931_457_07, 1e5, 99_552.787_895_509_1),
        ];
        for (p, df, want) in cases {
            let got = chi2_quantile(p, df);
            assert!(
                (got - want).abs() <= 1e-12 * want,
                "p={p} df={df}: {got} vs {want}"
            );
        }
        assert!(chi2_quantile(0.0, 3.0).is_nan());
        assert!(chi2_quantile(0.5, -1.0).is_nan());
    }

    #[test]
    fn ljung_box_accumulates() {
        let x: Vec<f64> = (0..300).map(|k| ((k * 7919) % 97) as f64).collect();
        let lb = ljung_box(&x, 5, 0).unwrap();
        assert_eq!(lb.statistics.len(), 5);
        assert!(lb.statistics.windows(2).all(|w| w[1] >= w[0]));
        assert_eq!(lb.statistic, lb.statistics[4]);
        // Report cases 523-524: model_df ≥ lags is refused, naming the option.
        for df in [2, 3] {
            let e = ljung_box(&x, 2, df).unwrap_err();
            assert!(e.to_string().starts_with("option `model_df`"), "{e}");
        }
        // Below: the p-values without a degree of freedom are undefined, written as null.
        let lb = ljung_box(&x, 3, 2).unwrap();
        assert!(lb.p_values[..2].iter().all(|p| p.is_nan()) && lb.p_value.is_finite());
        let json = serde_json::to_string(&lb).unwrap();
        assert!(json.contains("\"pValues\":[null,null,"), "{json}");
    }
}
