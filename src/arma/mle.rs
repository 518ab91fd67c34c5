//! Exact Gaussian maximum likelihood for ARMA(p, q).
//!
//! - Objective: the exact log-likelihood of the state-space Kalman filter with σ² concentrated
//!   out ([`state_space::concentrated_log_likelihood`]), so the search is over (φ, θ) only; the
//!   MLE of σ² is then `σ̂² = (1/N) Σ v_t²/f_t`.
//! - Constraints by reparametrisation (Monahan 1984; Jones 1980): each unconstrained `u` maps to
//!   a partial autocorrelation `r = u/√(1+u²)` in (-1, 1), and Durbin–Levinson's step-up turns
//!   those into a stationary φ, or, negated, an invertible θ. Every point of the search is a
//!   proper model.
//! - Optimiser: BFGS with finite-difference gradients (forward far from the optimum, central
//!   near it) and an Armijo backtracking line search that also extends too short steps,
//!   its inverse Hessian started from the numerical one at the start values; written here (a
//!   smooth objective in a handful of dimensions; statsmodels uses L-BFGS on the same
//!   likelihood). Start: the Hannan–Rissanen estimate when it is proper, else zero.
//! - Standard errors: the inverse of the numerical Hessian of the full log-likelihood in
//!   (φ, θ, σ²) at the optimum (statsmodels' `cov_params_approx`; note that statsmodels' `bse`
//!   default to the outer product of gradients, which differs in finite samples, by 14 % for θ
//!   near −1 on the paper's model).
//!
//! Non-convergence is reported (`converged: false` and why), never hidden.

use nalgebra::DMatrix;

use crate::arma::state_space::{self, ar_to_partial, concentrated_log_likelihood, partial_to_ar};
use crate::arma::{hannan_rissanen, ArmaFit, ArmaModel, ArmaSpec, Method};
use crate::error::Result;

/// Iterations of BFGS before giving up.
const MAX_ITERATIONS: usize = 500;
/// Converged when the objective (mean negative log-likelihood) changes by less than this and the
/// gradient is below [`GRADIENT_TOL`].
const OBJECTIVE_TOL: f64 = 1e-11;
const GRADIENT_TOL: f64 = 1e-7;
/// Above this gradient (max norm), forward differences are accurate enough.
const FORWARD_ABOVE: f64 = 1e-4;

/// Fits ARMA(`spec.p`, `spec.q`) to `x` (checked and centred) by exact maximum likelihood.
///
/// # Errors
/// Only for inputs [`ArmaSpec::check`] lets through but the filter cannot use.
pub fn fit(x: &[f64], spec: &ArmaSpec) -> Result<ArmaFit> {
    fit_from(x, spec, None, true)
}

/// As [`fit`], the search started from `start` (a model of lower or equal orders, padded with
/// zero coefficients: the same model, one order up) when its likelihood is not below
/// Hannan–Rissanen's (for a pure AR, Hannan–Rissanen is least squares, near the optimum), and the
/// standard errors (a numerical Hessian: a third of the time) left out unless `with_std_errors`.
///
/// # Errors
/// As [`fit`].
pub fn fit_from(
    x: &[f64],
    spec: &ArmaSpec,
    start: Option<&ArmaModel>,
    with_std_errors: bool,
) -> Result<ArmaFit> {
    let p = spec.p;
    let n = x.len() as f64;
    let objective = |u: &[f64]| -> f64 {
        let (ar, ma) = constrain(u, p);
        match concentrated_log_likelihood(&ar, &ma, x) {
            Ok((ll, _)) if ll.is_finite() => -ll / n,
            _ => f64::INFINITY,
        }
    };
    let warm = start.and_then(|m| {
        let mut ar = m.ar.clone();
        let mut ma = m.ma.clone();
        (ar.len() <= spec.p && ma.len() <= spec.q).then(|| {
            ar.resize(spec.p, 0.0);
            ma.resize(spec.q, 0.0);
            unconstrain(&ar, &ma)
        })?
    });
    let hr = start_values(x, spec);
    let start = match warm {
        Some(w) if objective(&w) <= objective(&hr) => w,
        _ => hr,
    };
    let search = bfgs(&objective, start);
    let (ar, ma) = constrain(&search.u, p);
    let (_, sigma2) = concentrated_log_likelihood(&ar, &ma, x)?;
    let model = ArmaModel { ar, ma, sigma2 };
    let std_errors = with_std_errors
        .then(|| standard_errors(&model, x))
        .flatten();
    Ok(ArmaFit {
        ar: model.ar,
        ma: model.ma,
        sigma2,
        log_likelihood: f64::NAN,
        aic: f64::NAN,
        bic: f64::NAN,
        std_errors,
        mean: None,
        residuals: Vec::new(),
        converged: search.converged,
        message: search.message,
        method: Method::Mle,
    })
}

/// `u ↦ (φ, θ)`: stationary and invertible by construction.
pub(crate) fn constrain(u: &[f64], p: usize) -> (Vec<f64>, Vec<f64>) {
    let r: Vec<f64> = u.iter().map(|v| v / (1.0 + v * v).sqrt()).collect();
    let ar = partial_to_ar(&r[..p]);
    let ma = partial_to_ar(&r[p..]).iter().map(|t| -t).collect();
    (ar, ma)
}

/// The inverse of [`constrain`], with partial autocorrelations kept within ±0.999.
pub(crate) fn unconstrain(ar: &[f64], ma: &[f64]) -> Option<Vec<f64>> {
    let negated: Vec<f64> = ma.iter().map(|t| -t).collect();
    let mut r = ar_to_partial(ar)?;
    r.extend(ar_to_partial(&negated)?);
    Some(
        r.iter()
            .map(|r| {
                let r = r.clamp(-0.999, 0.999);
                r / (1.0 - r * r).sqrt()
            })
            .collect(),
    )
}

/// Hannan–Rissanen (default long AR) when its estimate is proper, else zeros.
fn start_values(x: &[f64], spec: &ArmaSpec) -> Vec<f64> {
    let zeros = vec![0.0; spec.p + spec.q];
    if spec.p + spec.q == 0 {
        return zeros;
    }
    let mut hr_spec = spec.clone();
    hr_spec.method = Method::HannanRissanen;
    hannan_rissanen::fit(x, &hr_spec)
        .ok()
        .and_then(|hr| unconstrain(&hr.ar, &hr.ma))
        .unwrap_or(zeros)
}

/// Where BFGS stopped.
pub(crate) struct Search {
    /// The point.
    pub u: Vec<f64>,
    /// Whether it converged.
    pub converged: bool,
    /// Why not.
    pub message: Option<String>,
}

/// The gradient of `f` at `u` (where `f` is `value`): by forward differences (k evaluations)
/// while the last gradient was large, where their O(h) error, about 1e-6, is far below it; by
/// central differences (2k) near the optimum, where the convergence test needs their accuracy.
fn gradient(f: &dyn Fn(&[f64]) -> f64, u: &[f64], value: f64, last_norm: f64) -> Vec<f64> {
    let forward = last_norm > FORWARD_ABOVE;
    let mut probe = u.to_vec();
    (0..u.len())
        .map(|i| {
            let h = 1e-6 * u[i].abs().max(1.0);
            probe[i] = u[i] + h;
            let up = f(&probe);
            let slope = if forward {
                (up - value) / h
            } else {
                probe[i] = u[i] - h;
                (up - f(&probe)) / (2.0 * h)
            };
            probe[i] = u[i];
            slope
        })
        .collect()
}

/// The inverse of the central-difference Hessian of `f` at `u`, or `None` when it is not
/// positive definite. BFGS started from the identity creeps along the narrow valley of an MA
/// root near the unit circle (the paper's θ ≈ -0.996: 17 iterations); started from this, it
/// takes a few Newton-like steps, for 2k² more evaluations.
fn inverse_hessian(f: &dyn Fn(&[f64]) -> f64, u: &[f64], value: f64) -> Option<DMatrix<f64>> {
    let steps: Vec<f64> = u.iter().map(|v| 1e-4 * v.abs().max(1.0)).collect();
    let inverse = central_hessian(f, u, value, &steps).cholesky()?.inverse();
    inverse.iter().all(|v| v.is_finite()).then_some(inverse)
}

/// `∂²f/∂u_i∂u_j` by central differences with steps `h` (f at `u` is `value`): 2k² evaluations.
fn central_hessian(f: &dyn Fn(&[f64]) -> f64, u: &[f64], value: f64, h: &[f64]) -> DMatrix<f64> {
    let k = u.len();
    let mut probe = u.to_vec();
    // f at u moved by s·h along each listed coordinate.
    let mut at = |moves: &[(usize, f64)]| {
        for &(i, s) in moves {
            probe[i] = u[i] + s * h[i];
        }
        let v = f(&probe);
        for &(i, _) in moves {
            probe[i] = u[i];
        }
        v
    };
    let mut hessian = DMatrix::<f64>::zeros(k, k);
    for i in 0..k {
        hessian[(i, i)] = (at(&[(i, 1.0)]) - 2.0 * value + at(&[(i, -1.0)])) / (h[i] * h[i]);
        for j in 0..i {
            let cross = (at(&[(i, 1.0), (j, 1.0)])
                - at(&[(i, 1.0), (j, -1.0)])
                - at(&[(i, -1.0), (j, 1.0)])
                + at(&[(i, -1.0), (j, -1.0)]))
                / (4.0 * h[i] * h[j]);
            hessian[(i, j)] = cross;
            hessian[(j, i)] = cross;
        }
    }
    hessian
}

/// BFGS on the inverse Hessian with Armijo backtracking.
pub(crate) fn bfgs(f: &dyn Fn(&[f64]) -> f64, start: Vec<f64>) -> Search {
    let k = start.len();
    let mut u = start;
    if k == 0 {
        return Search {
            u,
            converged: true,
            message: None,
        };
    }
    let mut value = f(&u);
    if !value.is_finite() {
        return Search {
            u,
            converged: false,
            message: Some("the likelihood is not finite at the start values".into()),
        };
    }
    let mut g = gradient(f, &u, value, 0.0);
    let mut h = inverse_hessian(f, &u, value).unwrap_or_else(|| DMatrix::identity(k, k));
    for _ in 0..MAX_ITERATIONS {
        let g_norm = max_norm(&g);
        let (d, slope) = descent_direction(&mut h, &g);
        let Some((trial, trial_value)) = line_search(f, &u, value, &d, slope) else {
            // No descent along the direction: at the optimum to rounding, if the gradient is small.
            return Search {
                u,
                converged: g_norm < 1e-4,
                message: (g_norm >= 1e-4)
                    .then(|| format!("the line search failed with gradient {g_norm:.2e}")),
            };
        };
        let new_g = gradient(f, &trial, trial_value, g_norm);
        update_inverse_hessian(&mut h, &trial, &u, &new_g, &g);
        let change = (value - trial_value).abs();
        u = trial;
        value = trial_value;
        g = new_g;
        if change <= OBJECTIVE_TOL * value.abs().max(1.0) && max_norm(&g) < GRADIENT_TOL {
            return Search {
                u,
                converged: true,
                message: None,
            };
        }
    }
    let g_norm = max_norm(&g);
    Search {
        u,
        converged: g_norm < 1e-5,
        message: (g_norm >= 1e-5).then(|| {
            format!("no convergence in {MAX_ITERATIONS} iterations (gradient {g_norm:.2e})")
        }),
    }
}

/// `max |g_i|`.
fn max_norm(g: &[f64]) -> f64 {
    g.iter().fold(0.0f64, |m, v| m.max(v.abs()))
}

/// The quasi-Newton direction `d = -H g` and the slope `dᵀg` along it; when that is not a
/// descent (slope ≥ 0), `h` is reset to the identity and the direction is steepest descent.
fn descent_direction(h: &mut DMatrix<f64>, g: &[f64]) -> (Vec<f64>, f64) {
    let k = g.len();
    let d: Vec<f64> = (0..k)
        .map(|i| -(0..k).map(|j| h[(i, j)] * g[j]).sum::<f64>())
        .collect();
    let slope: f64 = d.iter().zip(g).map(|(a, b)| a * b).sum();
    if slope >= 0.0 {
        *h = DMatrix::identity(k, k);
        return (
            g.iter().map(|v| -v).collect(),
            -g.iter().map(|v| v * v).sum::<f64>(),
        );
    }
    (d, slope)
}

/// The point along `d` from `u` (where `f` is `value`, and falls at `slope`) that the line
/// search accepts, with its value: the first of the steps 1, 1/2, 1/4, … (down to 1e-12) with
/// Armijo's sufficient decrease, then a full step extended by doubling while it pays.
/// `None` when no step decreases `f` enough.
fn line_search(
    f: &dyn Fn(&[f64]) -> f64,
    u: &[f64],
    value: f64,
    d: &[f64],
    slope: f64,
) -> Option<(Vec<f64>, f64)> {
    let mut step = 1.0;
    let (mut trial, mut trial_value) = loop {
        let trial: Vec<f64> = u.iter().zip(d).map(|(a, b)| a + step * b).collect();
        let trial_value = f(&trial);
        if trial_value <= value + 1e-4 * step * slope {
            break (trial, trial_value);
        }
        step *= 0.5;
        if step < 1e-12 {
            return None;
        }
    };
    // A full step that still fell about as fast as the slope promised was too short (the
    // inverse Hessian is stale, e.g. after a step with no curvature): go on doubling while
    // the value keeps falling (at most 2^20 times the step).
    let mut doublings = 0;
    while step >= 1.0 && doublings < 20 && value - trial_value > -0.9 * step * slope {
        doublings += 1;
        let further: Vec<f64> = u.iter().zip(d).map(|(a, b)| a + 2.0 * step * b).collect();
        let further_value = f(&further);
        if further_value.is_nan() || further_value >= trial_value {
            break;
        }
        step *= 2.0;
        trial = further;
        trial_value = further_value;
    }
    Some((trial, trial_value))
}

/// The BFGS update of the inverse Hessian `h` for the step from `u` to `trial`, where the
/// gradient went from `g` to `new_g`: `H ← (I - ρ s yᵀ) H (I - ρ y sᵀ) + ρ s sᵀ`, `s` the step,
/// `y` the change of gradient, `ρ = 1/(sᵀy)`; skipped unless `sᵀy > 1e-16` (the curvature
/// condition, which keeps `h` positive definite).
fn update_inverse_hessian(
    h: &mut DMatrix<f64>,
    trial: &[f64],
    u: &[f64],
    new_g: &[f64],
    g: &[f64],
) {
    let k = u.len();
    let s: Vec<f64> = trial.iter().zip(u).map(|(a, b)| a - b).collect();
    let y: Vec<f64> = new_g.iter().zip(g).map(|(a, b)| a - b).collect();
    let sy: f64 = s.iter().zip(&y).map(|(a, b)| a * b).sum();
    if sy > 1e-16 {
        let rho = 1.0 / sy;
        let sv = DMatrix::from_column_slice(k, 1, &s);
        let yv = DMatrix::from_column_slice(k, 1, &y);
        let left = DMatrix::identity(k, k) - &sv * yv.transpose() * rho;
        *h = &left * &*h * left.transpose() + &sv * sv.transpose() * rho;
    }
}

/// √diag of the inverse of minus the numerical Hessian of logL in (φ, θ, σ²); `None` when it is
/// not positive definite.
fn standard_errors(model: &ArmaModel, x: &[f64]) -> Option<Vec<f64>> {
    let (p, q) = (model.ar.len(), model.ma.len());
    let k = p + q + 1;
    let theta: Vec<f64> = [model.ar.clone(), model.ma.clone(), vec![model.sigma2]].concat();
    let ll = |t: &[f64]| -> f64 {
        let m = ArmaModel {
            ar: t[..p].to_vec(),
            ma: t[p..p + q].to_vec(),
            sigma2: t[p + q],
        };
        state_space::log_likelihood(&m, x).unwrap_or(f64::NAN)
    };
    // Steps of 1e-4 relative: the Hessian is the same to 4 digits from 1e-3 to 1e-5.
    let h: Vec<f64> = theta.iter().map(|v| 1e-4 * v.abs().max(1e-2)).collect();
    let hessian = central_hessian(&ll, &theta, ll(&theta), &h);
    let information = -hessian;
    let covariance = information.cholesky()?.inverse();
    let se: Vec<f64> = (0..k).map(|i| covariance[(i, i)].sqrt()).collect();
    se.iter().all(|v| v.is_finite()).then_some(se)
}
