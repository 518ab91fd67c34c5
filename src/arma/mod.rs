//! ARMA(p, q) models: what the user asks for, what a fit produces, and the estimators.
//!
//! Convention (statsmodels and R): `x(k) = Σ φ_i x(k-i) + ε(k) + Σ θ_j ε(k-j)`, `ε ~ N(0, σ²)`;
//! `ar` holds φ, `ma` holds θ. In this convention the paper's eq. (4) is
//! `φ = (-0.5671, -0.2613, -0.0697)`, `θ₁ = -0.9963` (the worked example of `docs/api.md`).
//!
//! An [`ArmaSpec`] is checked against the data before anything is fitted ([`ArmaSpec::check`]);
//! [`fit`] returns an [`ArmaFit`]. The estimators:
//! - [`hannan_rissanen`]: the paper's long-AR residual method (eqs. 2–4), second stage by batch
//!   least squares, or by recursive least squares ([`Method::Rls`]), which gives the same answer
//!   at the end of the record;
//! - [`mle`]: exact Gaussian maximum likelihood, stationary and invertible by reparametrisation,
//!   started from Hannan–Rissanen;
//! - the exact likelihood of any (φ, θ, σ²) by the Kalman filter of the exact state space
//!   ([`state_space`]) is reported for every fit, so that AIC and BIC compare across methods.
//!
//! [`select::select_order`] scores the AIC/BIC grid; [`simulate`] draws seeded series,
//! identical on every platform.

pub mod hannan_rissanen;
pub mod mle;
pub mod select;
pub mod simulate;
pub mod state_space;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::series::check_series;

/// An ARMA model: coefficients and innovation variance (absent: no AR or MA terms, σ² = 1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmaModel {
    /// φ₁…φ_p.
    #[serde(default)]
    pub ar: Vec<f64>,
    /// θ₁…θ_q.
    #[serde(default)]
    pub ma: Vec<f64>,
    /// σ², the variance of ε.
    #[serde(default = "unit_variance")]
    pub sigma2: f64,
}

fn unit_variance() -> f64 {
    1.0
}

/// How the model is estimated: `'mle'`, `'hannan-rissanen'` or `'rls'`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// Exact Gaussian maximum likelihood.
    #[default]
    Mle,
    /// Long-AR residuals, then least squares (the paper's eqs. 2–4).
    HannanRissanen,
    /// As `HannanRissanen`, the second stage by recursive least squares (the paper's wording).
    Rls,
}

impl Method {
    /// The method's name, as serde writes it.
    pub fn name(self) -> &'static str {
        match self {
            Method::Mle => "mle",
            Method::HannanRissanen => "hannan-rissanen",
            Method::Rls => "rls",
        }
    }
}

/// How the long autoregression of the residual methods is fitted: `'yule-walker'` or `'ols'`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LongArMethod {
    /// Yule–Walker on the demeaned series (statsmodels' `hannan_rissanen`; always stationary).
    #[default]
    YuleWalker,
    /// Least squares (the paper's wording).
    Ols,
}

/// The largest AR or MA order accepted: one MLE of ARMA(12, 12) on 10⁴ values takes seconds,
/// ARMA(20, 10) minutes.
pub const MAX_ORDER: usize = 12;

/// The largest long-AR order accepted (the default `⌊ln² N⌋` is 282 at N = 2·10⁷).
pub const MAX_LONG_AR_ORDER: usize = 1000;

/// What the user asks for: `p` and `q` are required, the rest has defaults.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct ArmaSpec {
    /// AR order, at most [`MAX_ORDER`].
    pub p: usize,
    /// MA order, at most [`MAX_ORDER`].
    pub q: usize,
    /// Estimator.
    #[serde(default)]
    pub method: Method,
    /// Order of the long AR (residual methods); default `max(⌊ln² N⌋, 2 max(p, q))` as
    /// statsmodels; the paper uses 6. At most [`MAX_LONG_AR_ORDER`].
    #[serde(default)]
    pub long_ar_order: Option<usize>,
    /// How the long AR is fitted.
    #[serde(default)]
    pub long_ar_method: LongArMethod,
    /// Estimate a mean (and fit the model to `x - mean`): by MLE jointly with the model (the
    /// GLS mean, profiled out; statsmodels' `trend='c'`), by the residual methods the sample mean.
    #[serde(default)]
    pub include_mean: bool,
}

impl ArmaSpec {
    /// ARMA(p, q) with the defaults: MLE, Yule–Walker long AR of the default order, no mean.
    pub fn new(p: usize, q: usize) -> Self {
        ArmaSpec {
            p,
            q,
            method: Method::Mle,
            long_ar_order: None,
            long_ar_method: LongArMethod::YuleWalker,
            include_mean: false,
        }
    }

    /// The long-AR order used on `n` values.
    pub fn long_ar_order_for(&self, n: usize) -> usize {
        self.long_ar_order.unwrap_or_else(|| {
            let ln = (n as f64).ln();
            ((ln * ln).floor() as usize).max(2 * self.p.max(self.q))
        })
    }

    /// Checks the spec against the data: orders within [`MAX_ORDER`] and the long AR within
    /// [`MAX_LONG_AR_ORDER`], finite values, not constant, enough of them.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] or [`Error::InvalidOption`] saying what does not fit.
    pub fn check(&self, x: &[f64]) -> Result<()> {
        const WHAT: &str = "arma::fit";
        for (name, value) in [("p", self.p), ("q", self.q)] {
            if value > MAX_ORDER {
                return Err(Error::InvalidOption {
                    name: name.into(),
                    message: format!("{name} = {value} is above the limit {MAX_ORDER}"),
                });
            }
        }
        if let Some(m) = self.long_ar_order.filter(|&m| m > MAX_LONG_AR_ORDER) {
            return Err(Error::InvalidOption {
                name: "long_ar_order".into(),
                message: format!("{m} is above the limit {MAX_LONG_AR_ORDER}"),
            });
        }
        let k = self.p + self.q + 1 + usize::from(self.include_mean);
        check_series(WHAT, "x", x, 2)?;
        if x.iter().all(|&v| v == x[0]) {
            return Err(Error::InvalidInput {
                what: WHAT,
                message: "x is constant: there is nothing to model".into(),
            });
        }
        let needed = match self.method {
            Method::Mle => 3 * k + 10,
            Method::HannanRissanen | Method::Rls => {
                let m = self.long_ar_order_for(x.len());
                if self.q > 0 && m < self.p.max(self.q) {
                    return Err(Error::InvalidOption {
                        name: "long_ar_order".into(),
                        message: format!("{m} is below max(p, q) = {}", self.p.max(self.q)),
                    });
                }
                m + self.q + k + 10
            }
        };
        if x.len() < needed {
            return Err(Error::InvalidInput {
                what: WHAT,
                message: format!(
                    "x has {} values, at least {needed} needed for ARMA({}, {}) by '{}'",
                    x.len(),
                    self.p,
                    self.q,
                    self.method.name(),
                ),
            });
        }
        Ok(())
    }
}

/// What a fit produced.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct ArmaFit {
    /// φ̂.
    pub ar: Vec<f64>,
    /// θ̂.
    pub ma: Vec<f64>,
    /// σ̂².
    pub sigma2: f64,
    /// Exact Gaussian log-likelihood at the estimate (NaN when the estimate is not stationary).
    pub log_likelihood: f64,
    /// `-2 logL + 2k`, k = p + q + 1 (+1 with a mean), as statsmodels counts.
    pub aic: f64,
    /// `-2 logL + k ln N`.
    pub bic: f64,
    /// Standard errors of (φ, θ, σ²) where the method gives them.
    pub std_errors: Option<Vec<f64>>,
    /// Why `std_errors` is absent (a residual method; the MLE's information matrix not positive
    /// definite or not finite at the estimate), when it is.
    pub std_errors_note: Option<String>,
    /// The estimated mean, with `include_mean`: by MLE the maximum-likelihood (GLS) mean, by the
    /// residual methods the sample mean.
    pub mean: Option<f64>,
    /// The standard error of `mean` (MLE only).
    pub mean_std_error: Option<f64>,
    /// The residuals the method defines (for the residual methods: those of the second stage);
    /// a bulk series (a `Float64Array` in JS), left out when empty.
    #[serde(
        serialize_with = "crate::series::bulk",
        skip_serializing_if = "Vec::is_empty"
    )]
    pub residuals: Vec<f64>,
    /// Whether the estimate is a proper one (converged; stationary and invertible).
    pub converged: bool,
    /// Why not, when `converged` is false.
    pub message: Option<String>,
    /// The method used.
    pub method: Method,
}

impl ArmaFit {
    /// The fitted model.
    pub fn model(&self) -> ArmaModel {
        ArmaModel {
            ar: self.ar.clone(),
            ma: self.ma.clone(),
            sigma2: self.sigma2,
        }
    }
}

/// Fits `spec` to `x`.
///
/// ```
/// use gyrokit::arma::{fit, simulate::simulate_arma, ArmaModel, ArmaSpec, Method};
/// let model = ArmaModel { ar: vec![0.6], ma: vec![0.3], sigma2: 2.0 };
/// let x = simulate_arma(&model, 5000, 1)?;
/// let exact = fit(&x, &ArmaSpec::new(1, 1))?; // exact maximum likelihood
/// assert!((exact.ar[0] - 0.6).abs() < 0.05 && (exact.ma[0] - 0.3).abs() < 0.05);
/// assert!(exact.converged && exact.log_likelihood.is_finite());
/// // The paper's long-AR residual method with its AR(6).
/// let spec = ArmaSpec { method: Method::HannanRissanen, long_ar_order: Some(6), ..ArmaSpec::new(1, 1) };
/// let hr = fit(&x, &spec)?;
/// assert!(hr.log_likelihood <= exact.log_likelihood);
/// # Ok::<(), gyrokit::Error>(())
/// ```
///
/// # Errors
/// As [`ArmaSpec::check`].
pub fn fit(x: &[f64], spec: &ArmaSpec) -> Result<ArmaFit> {
    spec.check(x)?;
    fit_prepared(x, spec, |data| match spec.method {
        Method::HannanRissanen | Method::Rls => hannan_rissanen::fit(data, spec),
        Method::Mle => mle::fit(data, spec),
    })
}

/// The MLE of `spec` on `x` completed at `found`, an MLE of the same spec on the same `x` made
/// without standard errors (the order grid's cell): the standard errors and the residuals at
/// that estimate, with no new search, so that the grid's cell and the fit agree exactly.
///
/// # Errors
/// As [`ArmaSpec::check`].
pub fn complete_fit(x: &[f64], spec: &ArmaSpec, found: &ArmaFit) -> Result<ArmaFit> {
    spec.check(x)?;
    let scale = crate::series::Scale::of(x);
    let centre = if spec.include_mean {
        crate::series::scaled_mean(x, scale.down())
    } else {
        0.0
    };
    fit_prepared(x, spec, |data| {
        let model = ArmaModel {
            ar: found.ar.clone(),
            ma: found.ma.clone(),
            sigma2: scale.up_unchecked(found.sigma2, -2),
        };
        let mut fit = ArmaFit {
            sigma2: model.sigma2,
            std_errors: None,
            std_errors_note: None,
            mean: found.mean.map(|m| scale.up_unchecked(m, -1) - centre),
            mean_std_error: None,
            residuals: Vec::new(),
            ..found.clone()
        };
        if spec.method == Method::Mle {
            mle::add_standard_errors(&mut fit, &model, data);
        }
        Ok(fit)
    })
}

/// Brings `x` to unit scale (`x · 2^-e`, exact; see [`crate::series::Scale`]) and centres it when
/// the spec asks for a mean, runs `estimate` on it, scores the result, and takes it back to the
/// units of `x`: φ and θ are scale-free, σ² (and its standard error) scale by `2^2e`, the mean
/// and the residuals by `2^e`, and the log-likelihood loses `N·e·ln 2` (the Jacobian). So a
/// record of 1e-150 or 1e150 gives the fit of the unit record, to rounding; one whose σ² leaves
/// f64 (1e200) is refused.
pub(crate) fn fit_prepared(
    x: &[f64],
    spec: &ArmaSpec,
    estimate: impl FnOnce(&[f64]) -> Result<ArmaFit>,
) -> Result<ArmaFit> {
    const WHAT: &str = "arma::fit";
    let scale = crate::series::Scale::of(x);
    let f = scale.down();
    let mean = spec.include_mean.then(|| crate::series::scaled_mean(x, f));
    let centre = mean.unwrap_or(0.0);
    let data = crate::series::try_collect(x.len(), x.iter().map(|v| v * f - centre), WHAT, "x")?;
    let mut fitted = estimate(&data)?;
    // The MLE's mean is the GLS one, found on the centred data: the model is scored on the data
    // less it.
    match fitted.mean.filter(|&d| d != 0.0) {
        Some(d) => {
            let residual =
                crate::series::try_collect(data.len(), data.iter().map(|v| v - d), WHAT, "x")?;
            score(&mut fitted, &residual, spec);
        }
        None => score(&mut fitted, &data, spec),
    }
    fitted.mean = mean.map(|m| scale.up_unchecked(m + fitted.mean.unwrap_or(0.0), 1));
    fitted.mean_std_error = fitted.mean_std_error.map(|se| scale.up_unchecked(se, 1));
    fitted.sigma2 = scale.up(fitted.sigma2, 2, WHAT, "the innovation variance sigma2")?;
    let k = spec.p + spec.q;
    if let Some(se) = fitted.std_errors.as_mut().and_then(|se| se.get_mut(k)) {
        *se = scale.up(*se, 2, WHAT, "the standard error of sigma2")?;
    }
    scale.up_all(&mut fitted.residuals, 1, WHAT, "the residuals")?;
    let jacobian = x.len() as f64 * f64::from(scale.exponent()) * std::f64::consts::LN_2;
    fitted.log_likelihood -= jacobian;
    fitted.aic += 2.0 * jacobian;
    fitted.bic += 2.0 * jacobian;
    Ok(fitted)
}

/// Fills the exact log-likelihood, AIC and BIC of a fit, and marks improper estimates.
fn score(fit: &mut ArmaFit, x: &[f64], spec: &ArmaSpec) {
    let k = (spec.p + spec.q + 1 + usize::from(spec.include_mean)) as f64;
    let stationary = state_space::is_stationary(&fit.ar);
    let invertible = state_space::is_invertible(&fit.ma);
    fit.log_likelihood = match state_space::innovations(&fit.model(), x) {
        Ok(inn) if stationary => {
            if fit.method == Method::Mle {
                // The one-step prediction errors, as statsmodels' `resid`.
                fit.residuals = inn.innovations;
            }
            inn.log_likelihood
        }
        _ => f64::NAN,
    };
    fit.aic = -2.0 * fit.log_likelihood + 2.0 * k;
    fit.bic = -2.0 * fit.log_likelihood + k * (x.len() as f64).ln();
    if !stationary || !invertible {
        fit.converged = false;
        fit.message = Some(format!(
            "the estimate is {}",
            match (stationary, invertible) {
                (false, false) => "neither stationary nor invertible",
                (false, true) => "not stationary",
                _ => "not invertible",
            }
        ));
    }
}
