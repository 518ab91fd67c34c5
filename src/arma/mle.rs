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
//! - Mean (`include_mean`): profiled out for each (φ, θ) as the GLS mean, which is the exact
//!   maximum-likelihood mean ([`state_space::profile_mean_log_likelihood`]; statsmodels'
//!   `ARIMA(trend='c')`), not the sample mean: with an MA root near the unit circle the two
//!   differ much (ADIS16405 differenced, ARMA(1, 1): logL 21.7 apart).
//! - Starts: from Hannan–Rissanen, and from a given start (a grid's neighbour) too when that
//!   differs; the higher likelihood is kept.
//! - Standard errors: the inverse of the numerical Hessian of the full log-likelihood in
//!   (φ, θ, σ², μ) at the optimum (statsmodels' `cov_params_approx`; note that statsmodels' `bse`
//!   default to the outer product of gradients, which differs in finite samples, by 14 % for θ
//!   near −1 on the paper's model), taken in the unconstrained coordinates and carried to (φ, θ)
//!   by the delta method, so that no probe leaves the stationary, invertible region. When there
//!   are none, `std_errors_note` says why.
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
        match profile(&ar, &ma, x, spec.include_mean) {
            Ok((ll, _, _)) if ll.is_finite() => -ll / n,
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
    // From both starts when they differ, keeping the higher likelihood: near an MA root at the
    // unit circle the two often end in different local optima (ADIS16405 differenced, ARMA(3, 2):
    // logL 1.04 apart, either way round on other records), and the grid's cell and the fit of
    // the same order must not disagree.
    let hr = start_values(x, spec);
    let mut search = bfgs(&objective, hr.clone());
    if let Some(w) = warm.filter(|w| *w != hr) {
        let other = bfgs(&objective, w);
        // A converged search before one that stopped, then the higher likelihood.
        let better = match (other.converged, search.converged) {
            (true, false) => true,
            (false, true) => false,
            _ => objective(&other.u) < objective(&search.u),
        };
        if better {
            search = other;
        }
    }
    let (ar, ma) = constrain(&search.u, p);
    let (_, sigma2, mean) = profile(&ar, &ma, x, spec.include_mean)?;
    let model = ArmaModel { ar, ma, sigma2 };
    let mut fit = ArmaFit {
        ar: Vec::new(),
        ma: Vec::new(),
        sigma2,
        log_likelihood: f64::NAN,
        aic: f64::NAN,
        bic: f64::NAN,
        std_errors: None,
        std_errors_note: None,
        mean: spec.include_mean.then_some(mean),
        mean_std_error: None,
        residuals: Vec::new(),
        converged: search.converged,
        message: search.message,
        method: Method::Mle,
    };
    if with_std_errors {
        add_standard_errors(&mut fit, &model, x);
    }
    fit.ar = model.ar;
    fit.ma = model.ma;
    Ok(fit)
}

/// The concentrated log-likelihood, σ̂² and μ̂ (0 without a mean) at (φ, θ).
fn profile(ar: &[f64], ma: &[f64], x: &[f64], with_mean: bool) -> Result<(f64, f64, f64)> {
    if with_mean {
        state_space::profile_mean_log_likelihood(ar, ma, x)
    } else {
        concentrated_log_likelihood(ar, ma, x).map(|(ll, sigma2)| (ll, sigma2, 0.0))
    }
}

/// Fills `fit.std_errors` (and `mean_std_error` with a mean), or `std_errors_note` with why
/// none, at `model` and `fit.mean` on `x`.
pub(crate) fn add_standard_errors(fit: &mut ArmaFit, model: &ArmaModel, x: &[f64]) {
    match standard_errors(model, fit.mean, x) {
        Ok((se, mean_se)) => {
            fit.std_errors = Some(se);
            fit.mean_std_error = mean_se;
        }
        Err(why) => fit.std_errors_note = Some(why),
    }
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

/// The standard errors of (φ, θ, σ²) and of the mean (when `mean` is given), or why there are
/// none: √diag of the inverse of minus the numerical Hessian of the full log-likelihood.
///
/// The Hessian is taken in the search's unconstrained coordinates `u` (with σ² and μ as they
/// are) and carried to (φ, θ) by the delta method, `Cov(φ, θ) = J Cov(u) Jᵀ`, `J = ∂(φ, θ)/∂u`:
/// at the optimum this is the Hessian in (φ, θ) itself, but every probe stays stationary and
/// invertible, where steps in (φ, θ) cross the boundary near it (an AR(1) at φ = 0.99996 with a
/// step of 1e-4 gave NaN). The likelihood is a quadratic in μ, so its step is σ-sized.
fn standard_errors(
    model: &ArmaModel,
    mean: Option<f64>,
    x: &[f64],
) -> std::result::Result<(Vec<f64>, Option<f64>), String> {
    let (p, q) = (model.ar.len(), model.ma.len());
    let k = p + q;
    let Some(u) = unconstrain_unclamped(&model.ar, &model.ma) else {
        return Err(
            "the estimate lies on the boundary of the stationary and invertible region \
                    (a partial autocorrelation of ±1 to rounding): the likelihood has no \
                    curvature there to invert"
                .into(),
        );
    };
    let mut w = u.clone();
    w.push(model.sigma2);
    w.extend(mean);
    let shifted = |mu: f64| -> Vec<f64> { x.iter().map(|v| v - mu).collect() };
    let ll = |t: &[f64]| -> f64 {
        let (ar, ma) = constrain(&t[..k], p);
        let m = ArmaModel {
            ar,
            ma,
            sigma2: t[k],
        };
        let value = match t.get(k + 1) {
            Some(&mu) => state_space::log_likelihood(&m, &shifted(mu)),
            None => state_space::log_likelihood(&m, x),
        };
        value.unwrap_or(f64::NAN)
    };
    let sigma = model.sigma2.sqrt();
    let pilot: Vec<f64> = w
        .iter()
        .enumerate()
        .map(|(i, v)| match i {
            i if i < k => 1e-4 * v.abs().max(1.0),
            i if i == k => 1e-4 * v.abs(),
            _ => 1e-4 * v.abs().max(sigma),
        })
        .collect();
    let value = ll(&w);
    let h = curvature_steps(&ll, &w, value, &pilot, k);
    let hessian = central_hessian(&ll, &w, value, &h);
    if hessian.iter().any(|v| !v.is_finite()) {
        return Err("the likelihood is not finite next to the estimate".into());
    }
    let Some(cholesky) = (-hessian).cholesky() else {
        return Err(
            "the information matrix (minus the Hessian of the log-likelihood) is not \
                    positive definite at the estimate: the likelihood is flat or curves up in \
                    some direction, as when AR and MA roots nearly cancel (a smaller order \
                    fits as well)"
                .into(),
        );
    };
    let covariance = cholesky.inverse();
    // J = ∂(φ, θ)/∂u by central differences of the map (no likelihood involved).
    let mut jacobian = DMatrix::<f64>::zeros(k, k);
    let mut probe = u.clone();
    for j in 0..k {
        let step = 1e-6 * u[j].abs().max(1.0);
        probe[j] = u[j] + step;
        let (ar_up, ma_up) = constrain(&probe, p);
        probe[j] = u[j] - step;
        let (ar_down, ma_down) = constrain(&probe, p);
        probe[j] = u[j];
        let up = ar_up.iter().chain(&ma_up);
        let down = ar_down.iter().chain(&ma_down);
        for (i, (a, b)) in up.zip(down).enumerate() {
            jacobian[(i, j)] = (a - b) / (2.0 * step);
        }
    }
    let coefficients = &jacobian * covariance.view((0, 0), (k, k)) * jacobian.transpose();
    let mut se: Vec<f64> = (0..k).map(|i| coefficients[(i, i)].sqrt()).collect();
    se.push(covariance[(k, k)].sqrt());
    let mean_se = mean.map(|_| covariance[(k + 1, k + 1)].sqrt());
    if se.iter().chain(&mean_se).all(|v| v.is_finite()) {
        Ok((se, mean_se))
    } else {
        Err("the inverse of the information matrix has non-finite entries".into())
    }
}

/// The steps of the Hessian of `ll` at `w` (where it is `value`): the `pilot` steps, each rescaled
/// so that the second difference along it is [`CURVATURE_STEP_CHANGE`], about 0.03 standard
/// errors. The likelihood is a sum of N terms with rounding of about √N·ε·|logL| (1e-10 at
/// N = 3·10⁴), and a relative step of 1e-4 can move it by far less than that: in u near the unit
/// root (φ = 0.99997, u = 145) by 3e-8, which put 1 % of noise on the standard error. Kept within
/// 10³ of the pilot either way, and σ²'s (index `k`) below a tenth of σ².
fn curvature_steps(
    ll: &dyn Fn(&[f64]) -> f64,
    w: &[f64],
    value: f64,
    pilot: &[f64],
    k: usize,
) -> Vec<f64> {
    let mut probe = w.to_vec();
    (0..w.len())
        .map(|i| {
            let h = pilot[i];
            probe[i] = w[i] + h;
            let up = ll(&probe);
            probe[i] = w[i] - h;
            let down = ll(&probe);
            probe[i] = w[i];
            let change = value - 0.5 * (up + down);
            if !(change.is_finite() && change > 0.0) {
                return h;
            }
            let step = h * (CURVATURE_STEP_CHANGE / change).sqrt();
            let step = step.clamp(1e-3 * h, 1e3 * h);
            if i == k {
                step.min(0.1 * w[k])
            } else {
                step
            }
        })
        .collect()
}

/// The fall of the log-likelihood one Hessian step away from the optimum.
const CURVATURE_STEP_CHANGE: f64 = 5e-4;

/// The inverse of [`constrain`] without [`unconstrain`]'s clamping (which is for start values),
/// or `None` on or beyond the boundary (a partial autocorrelation of ±1, to rounding).
fn unconstrain_unclamped(ar: &[f64], ma: &[f64]) -> Option<Vec<f64>> {
    let negated: Vec<f64> = ma.iter().map(|t| -t).collect();
    let mut r = ar_to_partial(ar)?;
    r.extend(ar_to_partial(&negated)?);
    let u: Vec<f64> = r.iter().map(|r| r / (1.0 - r * r).sqrt()).collect();
    u.iter().all(|v| v.is_finite()).then_some(u)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arma::simulate::simulate_arma;

    fn model(ar: &[f64], ma: &[f64], sigma2: f64) -> ArmaModel {
        ArmaModel {
            ar: ar.to_vec(),
            ma: ma.to_vec(),
            sigma2,
        }
    }

    #[test]
    fn standard_errors_say_why_when_there_are_none() {
        let x = simulate_arma(&model(&[0.5], &[], 1.0), 2000, 3).unwrap();
        // On the boundary: no curvature to invert.
        let why = standard_errors(&model(&[1.0], &[], 1.0), None, &x).unwrap_err();
        assert!(why.contains("boundary"), "{why}");
        // σ² three times its optimum: the likelihood curves up in σ² there.
        let fit = fit(&x, &ArmaSpec::new(1, 0)).unwrap();
        let why = standard_errors(&model(&fit.ar, &[], 3.0 * fit.sigma2), None, &x).unwrap_err();
        assert!(why.contains("not positive definite"), "{why}");
        // At the optimum they are there, and the fit says nothing.
        let mut done = fit.clone();
        add_standard_errors(&mut done, &fit.model(), &x);
        assert!(done.std_errors.is_some() && done.std_errors_note.is_none());
    }

    #[test]
    fn a_neighbours_start_and_hannan_rissanens_give_the_better_optimum() {
        // From a start in the worse of two optima the search also runs from Hannan–Rissanen
        // and keeps the higher likelihood: never below the fit from Hannan–Rissanen alone.
        let x = simulate_arma(&model(&[0.5, -0.3], &[0.4], 1.0), 3000, 11).unwrap();
        let spec = ArmaSpec::new(2, 1);
        let plain = fit(&x, &spec).unwrap();
        let far = model(&[-0.9], &[0.9], 1.0);
        let warm = fit_from(&x, &spec, Some(&far), false).unwrap();
        let ll = |f: &ArmaFit| concentrated_log_likelihood(&f.ar, &f.ma, &x).unwrap().0;
        assert!(ll(&warm) >= ll(&plain) - 1e-9 * ll(&plain).abs());
    }
}
