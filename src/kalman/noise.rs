//! The measurement-noise variance R: given, the paper's eq. (27), or by maximum likelihood.
//!
//! The model is `z(k) = x(k) + v(k)`, `x ~ ARMA(p, q)` with innovation variance σ²,
//! `v ~ N(0, R)` white and independent of x: the model statsmodels fits as
//! `SARIMAX(order=(p, 0, q), measurement_error=True)` (no trend). Its exact Gaussian
//! log-likelihood is that of the exact filter ([`super::Method::Exact`]):
//! `logL = -½ Σ_k (ln 2π + ln S_k + e_k²/S_k)`. With `R = λσ²` the recursion run at σ² = 1
//! (innovations `e_k`, variances `f_k`) gives σ² in closed form, `σ̂² = (1/N) Σ e_k²/f_k`, and
//! `logL = -N/2 (ln 2π + ln σ̂² + 1) - ½ Σ ln f_k`: σ² is concentrated out and the search is
//! over `ln λ` (and, jointly, the ARMA coefficients).
//!
//! - [`estimate_r`] with `joint = false`: φ and θ held at the given model, σ² and R estimated
//!   (a one-dimensional search over `ln λ`: a grid over λ ∈ [e⁻²⁰, e⁸], then BFGS). When the
//!   model was itself fitted to z without measurement noise, the likelihood often rises all the
//!   way to R = 0 (the ARMA fit has absorbed the noise already): that is reported, not hidden.
//! - `joint = true`: φ, θ, σ² and R estimated together (BFGS of [`crate::arma::mle`] on the
//!   partial-autocorrelation reparametrisation of φ and θ and on `ln λ`), started from the given
//!   model and the held fit. ARMA(p, q) plus white noise is an ARMA(p, max(p, q)); for p ≤ q
//!   that is again an ARMA(p, q), so R is not identified (the likelihood has a ridge) and the
//!   joint fit is refused with that reason.

use serde::{Deserialize, Serialize};

use crate::arma::mle::{bfgs, constrain, unconstrain};
use crate::arma::ArmaModel;
use crate::error::{Error, Result};

/// Where R comes from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MeasurementNoise {
    /// This value.
    Given(f64),
    /// Eq. (27): `R = (1/N) Σ (fraction · z(k))²` (the paper: fraction = 0.1).
    Paper {
        /// r of eq. (27).
        fraction: f64,
    },
    /// Maximum likelihood ([`estimate_r`]).
    Mle {
        /// Re-estimate φ, θ and σ² with R (else φ and θ are held).
        joint: bool,
    },
}

/// Where the R a filter used came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RSource {
    /// Given by the caller.
    Given,
    /// The paper's eq. (27).
    Paper,
    /// Maximum likelihood, φ and θ held.
    Mle,
    /// Maximum likelihood, jointly with φ, θ and σ².
    MleJoint,
}

/// A maximum-likelihood estimate of R.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct RFit {
    /// R̂.
    pub r: f64,
    /// The model at the optimum: the given φ, θ with σ̂² (held), or all re-estimated (joint).
    pub model: ArmaModel,
    /// The exact log-likelihood of z at (model, R̂).
    pub log_likelihood: f64,
    /// Whether φ, θ were re-estimated.
    pub joint: bool,
    /// Whether the search converged to an interior optimum.
    pub converged: bool,
    /// Why not, when `converged` is false.
    pub message: Option<String>,
}

/// λ = R/σ² below this counts as the boundary R = 0.
const LAMBDA_FLOOR: f64 = 1e-8;
/// λ at which the likelihood stands for its limit as R → 0 (the exact filter runs with R > 0).
const LAMBDA_NULL: f64 = 1e-14;
/// The 5 % critical value of the likelihood-ratio test of R = 0, a parameter on the boundary of
/// its range: the statistic is ½χ²₀ + ½χ²₁ under the null, so the one-sided 5 % point is the
/// χ²₁'s 10 % point, 2.706.
const LR_CRITICAL: f64 = 2.705543454095404;
/// The grid of ln λ the held search starts from.
const GRID: (f64, f64, f64) = (-20.0, 8.0, 0.5);

/// R (and σ², and with `joint` φ and θ) by maximum likelihood for z = ARMA + white noise.
///
/// # Errors
/// [`Error::InvalidInput`] for fewer than 20 or non-finite values, a non-stationary model, or
/// `joint` with p ≤ q (not identified).
pub fn estimate_r(z: &[f64], model: &ArmaModel, joint: bool) -> Result<RFit> {
    crate::series::check_series("kalman::estimate_r", "z", z, 20)?;
    crate::arma::state_space::ArmaStateSpace::new(model)?;
    let (p, q) = (model.ar.len(), model.ma.len());
    if joint && p <= q {
        return Err(Error::InvalidInput {
            what: "kalman::estimate_r",
            message: format!(
                "R and the ARMA({p}, {q}) coefficients are not identified together: for p ≤ q \
                 an ARMA(p, q) plus white noise is again an ARMA(p, q); hold the model \
                 (joint = false)"
            ),
        });
    }
    let held = held(z, model);
    if !joint {
        return Ok(held);
    }
    let objective = |w: &[f64]| -> f64 {
        let (ar, ma) = constrain(&w[..p + q], p);
        concentrated(z, &ar, &ma, w[p + q].exp()).map_or(f64::INFINITY, |(ll, _)| -ll)
    };
    let n = z.len() as f64;
    let scaled = |w: &[f64]| objective(w) / n;
    let mut starts = Vec::new();
    if let Some(u) = unconstrain(&model.ar, &model.ma) {
        for v in [held.r / held.model.sigma2, 0.1, 1.0] {
            let mut w = u.clone();
            w.push(v.max(LAMBDA_FLOOR).ln());
            starts.push(w);
        }
    }
    let best = starts
        .into_iter()
        .map(|w| bfgs(&scaled, w))
        .min_by(|a, b| scaled(&a.u).total_cmp(&scaled(&b.u)))
        .ok_or_else(|| Error::InvalidInput {
            what: "kalman::estimate_r",
            message: "the model's coefficients are on the boundary (a unit root)".into(),
        })?;
    let (ar, ma) = constrain(&best.u[..p + q], p);
    let lambda = best.u[p + q].exp();
    // The null's likelihood: the larger at R → 0 of the optimum's φ, θ and the given ones (the
    // fit without R, as a rule), a lower bound on the R = 0 profile, so the ratio is at least
    // the profile's: a ratio below the critical value proves the boundary; one above it may
    // still overstate the evidence against R = 0 by as much as that bound falls short.
    let null = [(model.ar.as_slice(), model.ma.as_slice())];
    let fit = Fitted {
        lambda,
        joint: true,
        converged: best.converged,
        message: best.message,
    };
    finish(z, ar, ma, fit, &null)
}

/// The held fit: a grid over ln λ, then BFGS from its best point.
fn held(z: &[f64], model: &ArmaModel) -> RFit {
    let n = z.len() as f64;
    let objective = |w: &[f64]| -> f64 {
        concentrated(z, &model.ar, &model.ma, w[0].exp()).map_or(f64::INFINITY, |(ll, _)| -ll / n)
    };
    let (lo, hi, step) = GRID;
    let steps = ((hi - lo) / step) as usize;
    let start = (0..=steps)
        .map(|i| lo + i as f64 * step)
        .min_by(|a, b| objective(&[*a]).total_cmp(&objective(&[*b])))
        .unwrap_or(0.0);
    let search = bfgs(&objective, vec![start]);
    let lambda = search.u.first().copied().unwrap_or(start).exp();
    let fit = Fitted {
        lambda,
        joint: false,
        converged: search.converged,
        message: search.message,
    };
    let done = finish(z, model.ar.clone(), model.ma.clone(), fit, &[]);
    done.unwrap_or_else(|e| RFit {
        r: f64::NAN,
        model: model.clone(),
        log_likelihood: f64::NAN,
        joint: false,
        converged: false,
        message: Some(e.to_string()),
    })
}

/// Where a search for λ ended.
struct Fitted {
    lambda: f64,
    joint: bool,
    converged: bool,
    message: Option<String>,
}

/// The fit at λ: σ̂², R̂ = λσ̂², logL, and the boundary check: R = 0 when λ is below
/// [`LAMBDA_FLOOR`], or when the likelihood-ratio test against R → 0 (φ, θ the fit's and those of
/// `null`, the larger likelihood taken) does not reject R = 0 at 5 % ([`LR_CRITICAL`]): an R the
/// data cannot tell from 0 is not reported as an estimate (MTi-G X, 5000 values, ARMA(2, 1)
/// jointly: R/σ² = 7.6e-8 with 2ΔlogL = 0.0045).
fn finish(
    z: &[f64],
    ar: Vec<f64>,
    ma: Vec<f64>,
    fit: Fitted,
    null: &[(&[f64], &[f64])],
) -> Result<RFit> {
    let Fitted {
        lambda,
        joint,
        converged,
        message,
    } = fit;
    let (log_likelihood, sigma2) =
        concentrated(z, &ar, &ma, lambda).ok_or_else(|| Error::InvalidInput {
            what: "kalman::estimate_r",
            message: format!("the likelihood is not finite at R/σ² = {lambda:e}"),
        })?;
    let at_zero = std::iter::once((ar.as_slice(), ma.as_slice()))
        .chain(null.iter().copied())
        .filter_map(|(a, m)| concentrated(z, a, m, LAMBDA_NULL).map(|(ll, _)| ll))
        .fold(f64::NEG_INFINITY, f64::max);
    let ratio = 2.0 * (log_likelihood - at_zero);
    let boundary = lambda < LAMBDA_FLOOR || ratio < LR_CRITICAL;
    let message = if lambda < LAMBDA_FLOOR {
        Some(format!(
            "the likelihood rises towards R = 0 (R/σ² = {lambda:.1e} at the end of the \
             search, below 1e-8): the data show no white measurement noise beyond the model's \
             own"
        ))
    } else if boundary {
        Some(format!(
            "the likelihood cannot tell R from 0 (R/σ² = {lambda:.1e}, but the likelihood-ratio \
             test against R = 0 does not reject it: 2ΔlogL = {ratio:.2e} < {LR_CRITICAL:.2}, 5 % \
             one-sided): the data show no white measurement noise beyond the model's own"
        ))
    } else {
        message
    };
    Ok(RFit {
        r: lambda * sigma2,
        model: ArmaModel { ar, ma, sigma2 },
        log_likelihood,
        joint,
        converged: converged && !boundary,
        message,
    })
}

/// The log-likelihood with σ² concentrated out at R = λσ², and σ̂²; `None` where the model is
/// not proper or the value not finite.
fn concentrated(z: &[f64], ar: &[f64], ma: &[f64], lambda: f64) -> Option<(f64, f64)> {
    if !(lambda.is_finite() && lambda > 0.0) {
        return None;
    }
    let unit = ArmaModel {
        ar: ar.to_vec(),
        ma: ma.to_vec(),
        sigma2: 1.0,
    };
    let out = super::exact(z, &unit, lambda, super::Path::Fast).ok()?;
    let n = z.len() as f64;
    let weighted: f64 = out
        .innovations
        .iter()
        .zip(&out.innovation_variance)
        .map(|(e, f)| e * e / f)
        .sum();
    let log_f: f64 = out.innovation_variance.iter().map(|f| f.ln()).sum();
    let sigma2 = weighted / n;
    let ll = -0.5 * n * ((2.0 * std::f64::consts::PI).ln() + sigma2.ln() + 1.0) - 0.5 * log_f;
    (ll.is_finite() && sigma2 > 0.0).then_some((ll, sigma2))
}

/// R, its source, and the model to filter with, as `choice` says.
///
/// # Errors
/// Those of [`estimate_r`] for [`MeasurementNoise::Mle`].
pub fn resolve(
    z: &[f64],
    model: &ArmaModel,
    choice: &MeasurementNoise,
) -> Result<(f64, RSource, ArmaModel)> {
    let (r, source, model) = resolve_unchecked(z, model, choice)?;
    check_resolved(z, r, source, choice)?;
    Ok((r, source, model))
}

/// A positive, finite R, or an error that names where the R came from: option `r` when it was
/// given, the data's scale when eq. (27) gave it, the estimate when it was maximum likelihood.
fn check_resolved(z: &[f64], r: f64, source: RSource, choice: &MeasurementNoise) -> Result<()> {
    if r > 0.0 && r.is_finite() {
        return Ok(());
    }
    let r = short(r);
    match (source, *choice) {
        (RSource::Paper, MeasurementNoise::Paper { fraction }) => {
            let largest = z.iter().map(|v| v.abs()).fold(0.0, f64::max);
            Err(Error::InvalidInput {
                what: "kalman::filter",
                message: format!(
                    "R of eq. (27), the mean of ({fraction}·z)², is {r}, not a positive finite \
                     variance: z's values (largest |z| = {largest:e}) are too large or too \
                     small for it; rescale z, or give `r`"
                ),
            })
        }
        (RSource::Mle | RSource::MleJoint, _) => Err(Error::InvalidInput {
            what: "kalman::estimate_r",
            message: format!(
                "R by maximum likelihood is {r}, not a positive finite variance; give `r`, \
                 or take eq. (27)'s"
            ),
        }),
        _ => Err(Error::InvalidOption {
            name: "r".into(),
            message: format!("the measurement-noise variance must be positive, found {r}"),
        }),
    }
}

/// A number for a message: plain where that is short (0, 0.1, 250), else in e notation.
pub(crate) fn short(v: f64) -> String {
    if v == 0.0 || !v.is_finite() || (1e-4..1e6).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

fn resolve_unchecked(
    z: &[f64],
    model: &ArmaModel,
    choice: &MeasurementNoise,
) -> Result<(f64, RSource, ArmaModel)> {
    match *choice {
        MeasurementNoise::Given(r) => Ok((r, RSource::Given, model.clone())),
        MeasurementNoise::Paper { fraction } => {
            if !(fraction > 0.0 && fraction.is_finite()) {
                return Err(Error::InvalidOption {
                    name: "fraction".into(),
                    message: format!("r of eq. (27) must be positive, found {fraction}"),
                });
            }
            let r = super::paper_measurement_noise(z, fraction);
            Ok((r, RSource::Paper, model.clone()))
        }
        MeasurementNoise::Mle { joint } => {
            let fit = estimate_r(z, model, joint)?;
            if !fit.converged {
                return Err(Error::InvalidInput {
                    what: "kalman::estimate_r",
                    message: format!(
                        "R by maximum likelihood did not converge: {}; give r, or take eq. \
                         (27)'s",
                        fit.message.as_deref().unwrap_or("no reason given")
                    ),
                });
            }
            let source = if joint {
                RSource::MleJoint
            } else {
                RSource::Mle
            };
            Ok((fit.r, source, fit.model))
        }
    }
}
