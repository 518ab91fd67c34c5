//! The exact state space of an ARMA(p, q) process and its Gaussian likelihood.
//!
//! Harvey's form (the one statsmodels' SARIMAX uses), with `r = max(p, q + 1)`:
//! `α_{t+1} = T α_t + R ε_{t+1}`, `x_t = Z α_t`, `ε ~ N(0, σ²)`, where `T` has φ₁…φ_r (zero past
//! p) in its first column and ones on its superdiagonal, `R = [1, θ₁, …, θ_{r-1}]ᵀ` (zero past q)
//! and `Z = [1, 0, …, 0]`. The state starts from its stationary distribution `N(0, P₀)`, `P₀` the
//! solution of the discrete Lyapunov equation `P₀ = T P₀ Tᵀ + σ² R Rᵀ`.
//!
//! The Kalman filter on this form gives the innovations `v_t = x_t - x̂_{t|t-1}`, their variances
//! `F_t`, and the exact log-likelihood `-½ Σ_t (ln 2π + ln F_t + v_t²/F_t)`. Once `F_t` has
//! settled (relative change below 1e-13 for a few steps) the covariance recursion (Chandrasekhar
//! form, O(r) per step) is frozen at its steady state, which is exact to that tolerance and leaves
//! only the state update for the rest of the record. This is the likelihood the ARMA MLE
//! maximises, and the filter that `kalman`'s `exact` method extends with measurement noise.

use nalgebra::{DMatrix, DVector};

use crate::arma::ArmaModel;
use crate::error::{Error, Result};
use crate::series::try_with_capacity;

/// `|F_t - F_{t-1}| ≤ STEADY · F_t` for [`STEADY_RUN`] steps in a row counts as converged.
const STEADY: f64 = 1e-13;
const STEADY_RUN: usize = 5;

/// The Harvey-form system matrices of an ARMA model.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmaStateSpace {
    /// State dimension `max(p, q + 1)`.
    pub dim: usize,
    /// First column of `T`: φ padded with zeros.
    pub phi: Vec<f64>,
    /// `R`: `[1, θ₁, …]` padded with zeros.
    pub r: Vec<f64>,
    /// Innovation variance σ².
    pub sigma2: f64,
}

impl ArmaStateSpace {
    /// The state space of `model`.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] when the model is not stationary or σ² is not positive.
    pub fn new(model: &ArmaModel) -> Result<Self> {
        if !(model.sigma2 > 0.0 && model.sigma2.is_finite()) {
            return Err(Error::InvalidInput {
                what: "arma::state_space",
                message: format!(
                    "the model's sigma2 must be positive, found {}",
                    model.sigma2
                ),
            });
        }
        for (name, coefficients) in [("ar", &model.ar), ("ma", &model.ma)] {
            if let Some((i, v)) = coefficients
                .iter()
                .enumerate()
                .find(|(_, v)| !v.is_finite())
            {
                return Err(Error::InvalidInput {
                    what: "arma::state_space",
                    message: format!("the model's {name}[{i}] is {v}, not a finite number"),
                });
            }
        }
        let dim = model.ar.len().max(model.ma.len().saturating_add(1));
        if dim > MAX_STATES {
            return Err(Error::InvalidInput {
                what: "arma::state_space",
                message: format!(
                    "the model has {} AR and {} MA coefficients, a state of {dim}; \
                     at most {MAX_STATES} states",
                    model.ar.len(),
                    model.ma.len()
                ),
            });
        }
        if !is_stationary(&model.ar) {
            return Err(Error::InvalidInput {
                what: "arma::state_space",
                message: format!("the model's AR part {:?} is not stationary", model.ar),
            });
        }
        let mut phi = model.ar.clone();
        phi.resize(dim, 0.0);
        let mut r = vec![1.0];
        r.extend_from_slice(&model.ma);
        r.resize(dim, 0.0);
        Ok(ArmaStateSpace {
            dim,
            phi,
            r,
            sigma2: model.sigma2,
        })
    }

    /// T as a dense matrix: φ in the first column, ones on the superdiagonal.
    pub fn transition(&self) -> DMatrix<f64> {
        DMatrix::from_fn(self.dim, self.dim, |i, j| {
            if j == 0 {
                self.phi[i]
            } else if j == i + 1 {
                1.0
            } else {
                0.0
            }
        })
    }

    /// The stationary covariance `P₀` (row-major), the solution of `P₀ = T P₀ Tᵀ + σ² R Rᵀ`:
    /// up to [`KRONECKER_DIM`] states from `(I - T⊗T) vec P₀ = σ² vec(R Rᵀ)` (an LU of
    /// dim² × dim²), above by the doubling iteration (Smith 1968) `P ← P + A P Aᵀ`, `A ← A²`
    /// from `P = σ² R Rᵀ`, `A = T`, which needs O(dim³) per step where the Kronecker system
    /// would need O(dim⁶) (a 200-term MA: 10¹⁴ operations and 13 GB).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] when the system is singular (a unit root), or the doubling does
    /// not converge.
    pub fn stationary_covariance(&self) -> Result<Vec<f64>> {
        if self.dim > KRONECKER_DIM {
            return self.stationary_covariance_by_doubling();
        }
        let n = self.dim;
        let t = self.transition();
        let kron = t.kronecker(&t);
        let system = DMatrix::identity(n * n, n * n) - kron;
        let rhs = DVector::from_fn(n * n, |k, _| self.sigma2 * self.r[k / n] * self.r[k % n]);
        let solution = system
            .lu()
            .solve(&rhs)
            .ok_or_else(no_stationary_covariance)?;
        if solution.iter().any(|v| !v.is_finite()) {
            return Err(variance_overflows());
        }
        // vec is column-major in nalgebra's Kronecker convention; P₀ is symmetric either way.
        let mut p = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                p[i * n + j] = 0.5 * (solution[j * n + i] + solution[i * n + j]);
            }
        }
        Ok(p)
    }

    /// [`ArmaStateSpace::stationary_covariance`] by doubling: after k steps `P` holds
    /// `Σ_{j<2^k} T^j Q T^jᵀ`; it stops when a step changes no entry beyond rounding.
    fn stationary_covariance_by_doubling(&self) -> Result<Vec<f64>> {
        let n = self.dim;
        let r = DVector::from_column_slice(&self.r);
        let mut p = &r * r.transpose() * self.sigma2;
        let mut a = self.transition();
        for _ in 0..DOUBLING_STEPS {
            let step = &a * &p * a.transpose();
            let largest = p.amax();
            p += &step;
            if !p.iter().all(|v| v.is_finite()) {
                return Err(variance_overflows());
            }
            if step.amax() <= 1e-17 * largest {
                let p = (&p + p.transpose()) * 0.5;
                // Row-major (symmetric: the same).
                return Ok((0..n * n).map(|k| p[(k / n, k % n)]).collect());
            }
            a = &a * &a;
        }
        Err(no_stationary_covariance())
    }
}

/// The largest state `max(p, q + 1)` a model may have: its covariance costs O(dim³) per
/// doubling step (about 0.3 s at 256 in wasm) and a filter O(dim²) per sample.
pub const MAX_STATES: usize = 256;

/// Up to this many states, [`ArmaStateSpace::stationary_covariance`] solves the Kronecker system
/// directly (as before; the fitted orders are at most 12, so 13 states); above it doubles.
pub const KRONECKER_DIM: usize = 13;

/// Doubling steps tried: 2^64 terms of the series, enough for a spectral radius up to
/// 1 - 1e-17 · ln(1e17)…; a model closer to a unit root is refused.
const DOUBLING_STEPS: usize = 64;

fn variance_overflows() -> Error {
    Error::InvalidInput {
        what: "arma::state_space",
        message: "values too large for the model's stationary covariance: it overflows f64 \
                  (beyond 1.8e308)"
            .into(),
    }
}

fn no_stationary_covariance() -> Error {
    Error::InvalidInput {
        what: "arma::state_space",
        message: "the model has no stationary covariance (a root on the unit circle)".into(),
    }
}

/// The autocovariances `γ(0..=lags)` of the process: `γ(h) = Z Tʰ P₀ Zᵀ`.
///
/// # Errors
/// As [`ArmaStateSpace::new`].
pub fn autocovariances(model: &ArmaModel, lags: usize) -> Result<Vec<f64>> {
    let ss = ArmaStateSpace::new(model)?;
    let n = ss.dim;
    let p0 = ss.stationary_covariance()?;
    // c = P₀ Zᵀ (the first column), then c ← T c for each lag; γ(h) is c's first entry.
    let mut c: Vec<f64> = (0..n).map(|i| p0[i * n]).collect();
    let mut gamma = Vec::with_capacity(lags + 1);
    for _ in 0..=lags {
        gamma.push(c[0]);
        let c0 = c[0];
        for i in 0..n {
            c[i] = ss.phi[i] * c0 + if i + 1 < n { c[i + 1] } else { 0.0 };
        }
    }
    Ok(gamma)
}

/// The innovations of the exact Kalman filter and the log-likelihood.
#[derive(Debug, Clone, PartialEq)]
pub struct Innovations {
    /// `v_t = x_t - x̂_{t|t-1}`.
    pub innovations: Vec<f64>,
    /// `F_t`, the variance of `v_t`.
    pub variances: Vec<f64>,
    /// `-½ Σ (ln 2π + ln F_t + v_t²/F_t)`.
    pub log_likelihood: f64,
    /// The step from which the steady state was used, if reached.
    pub steady_from: Option<usize>,
}

/// The exact Gaussian log-likelihood of `x` under `model` (and its innovations).
///
/// # Errors
/// [`Error::InvalidInput`] for a model that is not stationary or has σ² ≤ 0.
pub fn innovations(model: &ArmaModel, x: &[f64]) -> Result<Innovations> {
    let ss = ArmaStateSpace::new(model)?;
    let mut innovations = try_with_capacity(x.len(), "arma::state_space", "the innovations")?;
    let mut variances = try_with_capacity(x.len(), "arma::state_space", "their variances")?;
    let mut weighted = 0.0;
    let filtered = ss.filter(x, |v, f| {
        weighted += v * v / f;
        innovations.push(v);
        variances.push(f);
    })?;
    let log_likelihood =
        -0.5 * (x.len() as f64 * (2.0 * std::f64::consts::PI).ln() + weighted + filtered.log_f);
    Ok(Innovations {
        innovations,
        variances,
        log_likelihood,
        steady_from: filtered.steady_from,
    })
}

/// The exact log-likelihood alone, without keeping the innovations (no allocation per step).
///
/// # Errors
/// As [`innovations`].
pub fn log_likelihood(model: &ArmaModel, x: &[f64]) -> Result<f64> {
    let ss = ArmaStateSpace::new(model)?;
    let mut weighted = 0.0;
    let filtered = ss.filter(x, |v, f| weighted += v * v / f)?;
    Ok(-0.5 * (x.len() as f64 * (2.0 * std::f64::consts::PI).ln() + weighted + filtered.log_f))
}

/// Σ ln F_t for F_t > 0 as the logarithm of a running product, renormalised when it leaves
/// [1e-150, 1e150]: one multiplication per step instead of a logarithm (which was half the
/// MLE's time), with rounding of the same order as the plain sum's, n·ε.
struct LogSum {
    product: f64,
    logs: f64,
}

impl LogSum {
    fn new() -> Self {
        LogSum {
            product: 1.0,
            logs: 0.0,
        }
    }

    #[inline(always)]
    fn add(&mut self, f: f64) {
        if !(1e-150..=1e150).contains(&f) {
            self.logs += f.ln();
            return;
        }
        self.product *= f;
        if !(1e-150..=1e150).contains(&self.product) {
            self.logs += self.product.ln();
            self.product = 1.0;
        }
    }

    fn total(&self) -> f64 {
        self.logs + self.product.ln()
    }
}

/// What a run of the filter gives besides the per-step values.
struct Filtered {
    /// The step from which the steady state was used.
    steady_from: Option<usize>,
    /// Σ_t ln F_t.
    log_f: f64,
}

/// The log-likelihood with σ² concentrated out, and the σ̂² that attains it: with the recursion
/// run at σ² = 1 (innovations `v_t`, variances `f_t`), `σ̂² = (1/N) Σ v_t²/f_t` and
/// `logL = -N/2 (ln 2π + ln σ̂² + 1) - ½ Σ ln f_t`. No allocation: this is the MLE's objective.
///
/// # Errors
/// As [`innovations`].
pub fn concentrated_log_likelihood(ar: &[f64], ma: &[f64], x: &[f64]) -> Result<(f64, f64)> {
    let model = ArmaModel {
        ar: ar.to_vec(),
        ma: ma.to_vec(),
        sigma2: 1.0,
    };
    let ss = ArmaStateSpace::new(&model)?;
    let mut weighted = 0.0;
    let filtered = ss.filter(x, |v, f| weighted += v * v / f)?;
    let n = x.len() as f64;
    let sigma2 = weighted / n;
    let ll =
        -0.5 * n * ((2.0 * std::f64::consts::PI).ln() + sigma2.ln() + 1.0) - 0.5 * filtered.log_f;
    Ok((ll, sigma2))
}

/// As [`concentrated_log_likelihood`] for `x = μ + y`, y the ARMA process, with the mean μ
/// profiled out too: `(logL, σ̂², μ̂)` at the maximum over μ and σ² for these φ, θ.
///
/// The filter is linear in the data, so the innovations of `x - μ` are `v_t - μ w_t`, where
/// `w_t` are those of a series of ones through the same filter (the same `f_t`). The
/// likelihood is then a quadratic in μ, maximised by the GLS mean
/// `μ̂ = Σ w_t v_t/f_t / Σ w_t²/f_t`, with `Σ (v_t - μ̂ w_t)²/f_t = Σ v_t²/f_t - μ̂ Σ w_t v_t/f_t`.
/// With an MA root near the unit circle (a differenced record) μ̂ differs much from the sample
/// mean, and so does the likelihood. Two runs of the filter; `x` should be roughly centred
/// (the subtraction above then loses nothing).
///
/// # Errors
/// As [`innovations`].
pub fn profile_mean_log_likelihood(ar: &[f64], ma: &[f64], x: &[f64]) -> Result<(f64, f64, f64)> {
    let model = ArmaModel {
        ar: ar.to_vec(),
        ma: ma.to_vec(),
        sigma2: 1.0,
    };
    let ss = ArmaStateSpace::new(&model)?;
    let ones = vec![1.0; x.len()];
    // w_t / f_t, per step.
    let mut weights = try_with_capacity(x.len(), "arma::state_space", "the mean's weights")?;
    let mut ww = 0.0;
    ss.filter(&ones, |w, f| {
        weights.push(w / f);
        ww += w * w / f;
    })?;
    let (mut wv, mut vv, mut t) = (0.0, 0.0, 0);
    let filtered = ss.filter(x, |v, f| {
        wv += weights[t] * v;
        vv += v * v / f;
        t += 1;
    })?;
    let mean = wv / ww;
    let n = x.len() as f64;
    let sigma2 = (vv - mean * wv) / n;
    let ll =
        -0.5 * n * ((2.0 * std::f64::consts::PI).ln() + sigma2.ln() + 1.0) - 0.5 * filtered.log_f;
    Ok((ll, sigma2, mean))
}

impl ArmaStateSpace {
    /// Runs the Kalman filter over `x`, calling `step(v_t, F_t)` for each observation; returns
    /// the step from which the steady state was used and Σ ln F_t.
    ///
    /// The covariance is propagated by the Chandrasekhar (CKMS) recursions rather than the
    /// Riccati equation: started from the stationary `P₁ = P₀`, `P₂ - P₁ = -K₁K₁ᵀ/F₁` has rank
    /// one, and so has every later `ΔP_t = -L_t L_tᵀ/F_t`. With `K_t = T P_t Zᵀ` (unscaled),
    /// `c = Z L_t / F_t`:
    /// `F_{t+1} = F_t - (Z L_t) c`, `K_{t+1} = K_t - T L_t c`, `L_{t+1} = T L_t - K_t c`,
    /// `L₁ = K₁` (Morf, Sidhu and Kailath 1974; statsmodels' `filter_chandrasekhar`). That is
    /// O(dim) per step instead of O(dim²): the MA models, whose filter takes thousands of steps
    /// to settle, are 2–3× faster. Up to dimension 7 the arrays have their size in the type, so
    /// the loops unroll without bounds checks.
    fn filter(&self, x: &[f64], mut step: impl FnMut(f64, f64)) -> Result<Filtered> {
        let n = self.dim;
        let w = n + 1;
        let p0 = self.stationary_covariance()?;
        let mut phi = self.phi.clone();
        phi.push(0.0);
        // K₁ = T P₀ Zᵀ, the first column of T P₀: φ_i P₀₀ + P₀_{i+1,0}; padded with a zero.
        let mut k = vec![0.0; w];
        for i in 0..n {
            let below = if i + 1 < n { p0[(i + 1) * n] } else { 0.0 };
            k[i] = phi[i] * p0[0] + below;
        }
        let f = p0[0];
        let fixed = match w {
            2 => filter_fixed::<2>(&phi, &k, f, x, &mut step),
            3 => filter_fixed::<3>(&phi, &k, f, x, &mut step),
            4 => filter_fixed::<4>(&phi, &k, f, x, &mut step),
            5 => filter_fixed::<5>(&phi, &k, f, x, &mut step),
            6 => filter_fixed::<6>(&phi, &k, f, x, &mut step),
            7 => filter_fixed::<7>(&phi, &k, f, x, &mut step),
            8 => filter_fixed::<8>(&phi, &k, f, x, &mut step),
            _ => None,
        };
        Ok(match fixed {
            Some(result) => result,
            None => {
                let (mut l, mut a) = (k.clone(), vec![0.0; w]);
                filter_steps(&phi, &mut k, &mut l, &mut a, f, x, &mut step)
            }
        })
    }
}

/// [`filter_steps`] on arrays of `W = dim + 1` values; `None` when the slices are not that long.
fn filter_fixed<const W: usize>(
    phi: &[f64],
    k: &[f64],
    f: f64,
    x: &[f64],
    step: &mut impl FnMut(f64, f64),
) -> Option<Filtered> {
    let phi: &[f64; W] = phi.try_into().ok()?;
    let mut k: [f64; W] = k.try_into().ok()?;
    let (mut l, mut a) = (k, [0.0; W]);
    Some(filter_steps(phi, &mut k, &mut l, &mut a, f, x, step))
}

/// The filter proper, from `K₁ = k` and `F₁ = f`. `phi`, `k`, `l`, `a` have `w = dim + 1`
/// values, the last zero (so that `(T v)_i = φ_i v₀ + v_{i+1}` needs no branch).
#[inline(always)]
fn filter_steps(
    phi: &[f64],
    k: &mut [f64],
    l: &mut [f64],
    a: &mut [f64],
    f: f64,
    x: &[f64],
    step: &mut impl FnMut(f64, f64),
) -> Filtered {
    let n = phi.len() - 1;
    let mut f = f;
    let mut log_f = LogSum::new();
    let mut settled = 0;
    for (t, &xt) in x.iter().enumerate() {
        let a0 = a[0];
        let v = xt - a0;
        // One division per step.
        let inverse_f = 1.0 / f;
        // a ← T a + (K / F) v (a[n] stays 0).
        let scaled_v = v * inverse_f;
        for i in 0..n {
            a[i] = phi[i] * a0 + a[i + 1] + k[i] * scaled_v;
        }
        step(v, f);
        log_f.add(f);
        // The rank-one update of F, K and L (the loop reads l[i + 1] before writing it).
        let zl = l[0];
        let c = zl * inverse_f;
        for i in 0..n {
            let tl = phi[i] * zl + l[i + 1];
            l[i] = tl - k[i] * c;
            k[i] -= tl * c;
        }
        let next_f = f - zl * c;
        if (next_f - f).abs() <= STEADY * next_f {
            settled += 1;
        } else {
            settled = 0;
        }
        f = next_f;
        if settled >= STEADY_RUN {
            // Frozen: F and the gain K/F constant, only the state moves.
            for ki in k[..n].iter_mut() {
                *ki /= f;
            }
            let rest = &x[t + 1..];
            // In a local array the state stays in registers once the size is known.
            if a.len() <= 8 {
                let mut local = [0.0; 8];
                local[..a.len()].copy_from_slice(a);
                steady_steps(phi, k, &mut local[..a.len()], f, rest, step);
            } else {
                steady_steps(phi, k, a, f, rest, step);
            }
            return Filtered {
                steady_from: Some(t + 1),
                log_f: log_f.total() + rest.len() as f64 * f.ln(),
            };
        }
    }
    Filtered {
        steady_from: None,
        log_f: log_f.total(),
    }
}

/// The filter with `F` and the gain constant: `v = x_t - a₀`, `a ← T a + gain v`, for every `x_t`.
#[inline(always)]
fn steady_steps(
    phi: &[f64],
    gain: &[f64],
    a: &mut [f64],
    f: f64,
    x: &[f64],
    step: &mut impl FnMut(f64, f64),
) {
    let n = a.len() - 1;
    for &xt in x {
        let a0 = a[0];
        let v = xt - a0;
        for i in 0..n {
            a[i] = phi[i] * a0 + a[i + 1] + gain[i] * v;
        }
        step(v, f);
    }
}

/// Whether `1 - φ₁z - … - φ_p z^p` has all roots outside the unit circle: the step-down
/// (inverse Durbin–Levinson) recursion gives partial autocorrelations all inside (-1, 1).
pub fn is_stationary(phi: &[f64]) -> bool {
    ar_to_partial(phi).is_some()
}

/// Whether `1 + θ₁z + … + θ_q z^q` has all roots outside the unit circle.
pub fn is_invertible(theta: &[f64]) -> bool {
    let negated: Vec<f64> = theta.iter().map(|t| -t).collect();
    is_stationary(&negated)
}

/// The partial autocorrelations of a stationary AR(p) (step-down recursion), or `None` when
/// it is not stationary: `a_k = φ_k^{(k)}`, `φ_j^{(k-1)} = (φ_j^{(k)} + a_k φ_{k-j}^{(k)})/(1 - a_k²)`.
pub fn ar_to_partial(phi: &[f64]) -> Option<Vec<f64>> {
    let mut current = phi.to_vec();
    let mut partial = vec![0.0; phi.len()];
    for k in (1..=phi.len()).rev() {
        let a = current[k - 1];
        if a.is_nan() || a.abs() >= 1.0 {
            return None;
        }
        partial[k - 1] = a;
        let previous: Vec<f64> = (1..k)
            .map(|j| (current[j - 1] + a * current[k - j - 1]) / (1.0 - a * a))
            .collect();
        current = previous;
    }
    Some(partial)
}

/// The AR(p) coefficients with these partial autocorrelations (Durbin–Levinson's step-up):
/// any values in (-1, 1) give a stationary AR, which is what makes it a reparametrisation.
pub fn partial_to_ar(partial: &[f64]) -> Vec<f64> {
    let mut phi: Vec<f64> = Vec::with_capacity(partial.len());
    for (k, &a) in partial.iter().enumerate() {
        let previous = phi.clone();
        for j in 0..k {
            phi[j] = previous[j] - a * previous[k - 1 - j];
        }
        phi.push(a);
    }
    phi
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `T P Tᵀ` for a symmetric `P` (row-major), straight from the definition of T, to check the
    /// Lyapunov solution against.
    fn t_p_tt(ss: &ArmaStateSpace, p: &[f64], out: &mut [f64]) {
        let n = ss.dim;
        let t = |i: usize, j: usize| {
            if j == 0 {
                ss.phi[i]
            } else if j == i + 1 {
                1.0
            } else {
                0.0
            }
        };
        for i in 0..n {
            for j in 0..n {
                out[i * n + j] = (0..n)
                    .flat_map(|k| (0..n).map(move |l| (k, l)))
                    .map(|(k, l)| t(i, k) * p[k * n + l] * t(j, l))
                    .sum();
            }
        }
    }

    fn model(ar: &[f64], ma: &[f64], sigma2: f64) -> ArmaModel {
        ArmaModel {
            ar: ar.to_vec(),
            ma: ma.to_vec(),
            sigma2,
        }
    }

    #[test]
    fn stationary_covariance_of_ar1_and_ma1() {
        // AR(1): γ(0) = σ²/(1 - φ²).
        let ss = ArmaStateSpace::new(&model(&[0.8], &[], 2.0)).unwrap();
        let p = ss.stationary_covariance().unwrap();
        assert!((p[0] - 2.0 / (1.0 - 0.64)).abs() < 1e-12);
        // MA(1): γ(0) = σ²(1 + θ²).
        let ss = ArmaStateSpace::new(&model(&[], &[0.5], 1.0)).unwrap();
        let p = ss.stationary_covariance().unwrap();
        assert!((p[0] - 1.25).abs() < 1e-12);
        // P₀ = T P₀ Tᵀ + σ² R Rᵀ holds for an ARMA(3,1).
        let ss =
            ArmaStateSpace::new(&model(&[-0.5671, -0.2613, -0.0697], &[-0.9963], 5.76)).unwrap();
        let p = ss.stationary_covariance().unwrap();
        let mut tpt = vec![0.0; 9];
        t_p_tt(&ss, &p, &mut tpt);
        for i in 0..3 {
            for j in 0..3 {
                let want = tpt[i * 3 + j] + 5.76 * ss.r[i] * ss.r[j];
                assert!((p[i * 3 + j] - want).abs() < 1e-10, "{i},{j}");
            }
        }
    }

    #[test]
    fn autocovariances_of_arma11() {
        // ARMA(1,1): γ(0) = σ²(1 + 2φθ + θ²)/(1 - φ²), γ(1) = σ²(1 + φθ)(φ + θ)/(1 - φ²),
        // γ(h) = φ γ(h-1).
        let (phi, theta, s2) = (0.6f64, 0.4f64, 2.0f64);
        let g = autocovariances(&model(&[phi], &[theta], s2), 3).unwrap();
        let g0 = s2 * (1.0 + 2.0 * phi * theta + theta * theta) / (1.0 - phi * phi);
        let g1 = s2 * (1.0 + phi * theta) * (phi + theta) / (1.0 - phi * phi);
        assert!((g[0] - g0).abs() < 1e-12 && (g[1] - g1).abs() < 1e-12);
        assert!((g[3] - phi * phi * g1).abs() < 1e-12);
    }

    #[test]
    fn white_noise_likelihood_is_the_normal_density() {
        let x = [0.3, -1.2, 0.5, 2.0];
        let inn = innovations(&model(&[], &[], 1.5), &x).unwrap();
        let want: f64 = x
            .iter()
            .map(|v| -0.5 * ((2.0 * std::f64::consts::PI * 1.5).ln() + v * v / 1.5))
            .sum();
        assert!((inn.log_likelihood - want).abs() < 1e-12);
    }

    #[test]
    fn partial_autocorrelations_round_trip() {
        let phi = [-0.5671, -0.2613, -0.0697];
        let partial = ar_to_partial(&phi).unwrap();
        let back = partial_to_ar(&partial);
        for (a, b) in phi.iter().zip(&back) {
            assert!((a - b).abs() < 1e-14);
        }
        assert!(!is_stationary(&[1.0]));
        assert!(!is_stationary(&[0.5, 0.6]));
        assert!(is_invertible(&[-0.9963]));
        assert!(!is_invertible(&[-1.2]));
    }

    #[test]
    fn non_stationary_models_are_refused() {
        let e = ArmaStateSpace::new(&model(&[1.01], &[], 1.0)).unwrap_err();
        assert!(e.to_string().contains("not stationary"), "{e}");
        assert!(ArmaStateSpace::new(&model(&[0.5], &[], 0.0)).is_err());
    }
}
