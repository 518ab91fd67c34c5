//! Kalman filters for an ARMA-modelled gyro error observed in white noise: `z(k) = x(k) + v(k)`,
//! `x ~ ARMA(p, q)`, `v ~ N(0, R)` (Section 3 of the paper, as corrected in
//! `shared/paper/READING.md`).
//!
//! - [`Method::Classic`]: the ordinary Kalman filter on the paper's companion form (eq. 5),
//!   state `X_k = [x(k), …, x(k-p+1)]`, `Φ` the companion matrix of φ, process noise
//!   `W_k = e₁(ε(k) + Σθ_j ε(k-j))` with `Q = σ²(1 + Σθ_j²) e₁e₁ᵀ`, its correlation over time
//!   ignored.
//! - [`Method::Colored`]: the corrected coloured-noise recursion (eqs. 19, 21, 22, 24), for
//!   q = 1, where `M = E[W_k W_{k-1}ᵀ] = σ²θ₁ e₁e₁ᵀ`:
//!   `x̂_{k|k-1} = Φ x̂_{k-1|k-1} + M Hᵀ S_{k-1}⁻¹ e_{k-1}`,
//!   `C_{k-1} = (I - K_{k-1} H) Mᵀ`,
//!   `P_{k|k-1} = Φ P_{k-1|k-1} Φᵀ + Q + Φ C_{k-1} + C_{k-1}ᵀ Φᵀ - M Hᵀ S_{k-1}⁻¹ H Mᵀ`,
//!   then the usual gain and the Joseph-form update. With fixed Q, M, R this is the optimal
//!   linear filter: it equals [`Method::Exact`] to rounding (tested).
//! - [`Method::Adaptive`]: the paper's "improved" filter: `colored` with the gain of eq. (23)
//!   divided by `α_k = (1 - ρᵏ)/(1 - ρ)` (k from 1), Q estimated by eq. (25) (Sage–Husa,
//!   `d_k = 1/k`, with `Φ P_{k-1|k-1} Φᵀ` where the print has a scalar) from `Q₀ = σ² I`
//!   (eq. 26, σ² the ARMA residual variance), `M̂ = θ₁/(1 + θ₁²) Q̂`. The plain update loses
//!   positive definiteness and diverges; here Q̂ is replaced at every step by the nearest
//!   symmetric PSD matrix (negative eigenvalues clipped to zero), and so is the predicted
//!   covariance, which a fast-moving Q̂ can push out of the PSD cone; the number of steps where
//!   each happened is reported (`q_clipped`, `p_clipped`). R is the caller's, eq. (27) by default
//!   ([`paper_measurement_noise`]). Note that `α_k → 1/(1 - ρ)` shrinks the gain: the output
//!   is smoothed harder, which lowers its variance whether or not it is closer to the truth.
//! - [`Method::Exact`]: the ordinary Kalman filter on the exact ARMA state space
//!   ([`crate::arma::state_space`], Harvey's form, any p, q), with the log-likelihood; and
//!   [`smooth`], its Rauch–Tung–Striebel smoother, and [`riccati_bound`], its steady-state error
//!   variance: the bound every method is judged by.
//!
//! All start from `x̂_{0|-1} = 0` and the stationary covariance of the state. `estimate[k]` is
//! `x̂(k|k)`, `variance[k]` its error variance, `innovation_variance[k] = S_k`.
//! These are the dense, obviously-correct forms (nalgebra `DMatrix`); filters of state
//! dimension up to [`fast::MAX_DIM`] run on the fixed-size path of [`fast`], which the tests
//! compare with these ([`filter_dense`]).

pub mod fast;
pub mod options;

pub use options::{run, FilterName, KalmanOptions, KalmanRun};

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use crate::arma::state_space::{autocovariances, ArmaStateSpace};
use crate::arma::ArmaModel;
use crate::error::{Error, Result};
use crate::series::check_series;

/// Which filter.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// The ordinary Kalman filter on the companion form, the noise correlation ignored.
    Classic,
    /// The corrected coloured-noise filter (q = 1).
    Colored,
    /// The coloured filter with the paper's adaptive gain and noise estimate (eqs. 23, 25–27),
    /// with weight `rho`.
    Adaptive {
        /// ρ of eq. (23).
        rho: f64,
    },
    /// The ordinary Kalman filter on the exact ARMA state space.
    Exact,
}

/// What a filter returns (its series are bulk: `Float64Array`s in JS).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct FilterOutput {
    /// `x̂(k|k)`.
    #[serde(serialize_with = "crate::series::bulk")]
    pub estimate: Vec<f64>,
    /// `e_k = z_k - x̂(k|k-1)`.
    #[serde(serialize_with = "crate::series::bulk")]
    pub innovations: Vec<f64>,
    /// `S_k`, the variance of `e_k`.
    #[serde(serialize_with = "crate::series::bulk")]
    pub innovation_variance: Vec<f64>,
    /// `P(k|k)[0,0]`, the error variance of `x̂(k|k)`.
    #[serde(serialize_with = "crate::series::bulk")]
    pub variance: Vec<f64>,
    /// `-½ Σ (ln 2π + ln S_k + e_k²/S_k)` (the exact filter only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub log_likelihood: Option<f64>,
    /// Steps at which the adaptive filter's Q̂ had a negative eigenvalue clipped to zero.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub q_clipped: Option<usize>,
    /// Steps at which the adaptive filter's predicted covariance had one clipped (a Q̂ that moved
    /// faster than M̂ = θ₁/(1+θ₁²) Q̂ can follow makes the recursion leave the PSD cone).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub p_clipped: Option<usize>,
}

/// The measurement-noise variance of the paper's eq. (27): `R = (1/N) Σ (r z(k))²`.
pub fn paper_measurement_noise(z: &[f64], r: f64) -> f64 {
    z.iter().map(|v| (r * v).powi(2)).sum::<f64>() / z.len() as f64
}

/// Runs `method` on the measurements `z` for `model` with measurement-noise variance `r`.
///
/// # Errors
/// [`Error::InvalidInput`] for a non-stationary model, `r ≤ 0`, non-finite measurements, a model
/// the method does not cover (`classic`/`colored` need p ≥ 1; `colored` needs q ≤ 1).
pub fn filter(z: &[f64], model: &ArmaModel, method: Method, r: f64) -> Result<FilterOutput> {
    check_inputs(z, r)?;
    match method {
        Method::Exact => exact(z, model, r),
        Method::Adaptive { rho } if !(rho.is_finite() && rho > 0.0) => Err(Error::InvalidOption {
            name: "rho".into(),
            message: format!("the weight of eq. (23) must be positive, found {rho}"),
        }),
        Method::Classic | Method::Colored | Method::Adaptive { .. } => {
            companion(z, model, method, r)
        }
    }
}

/// Finite measurements and a positive measurement-noise variance.
fn check_inputs(z: &[f64], r: f64) -> Result<()> {
    check_series("kalman::filter", "z", z, 1)?;
    if !(r > 0.0 && r.is_finite()) {
        return Err(Error::InvalidOption {
            name: "r".into(),
            message: format!("the measurement-noise variance must be positive, found {r}"),
        });
    }
    Ok(())
}

/// Classic and coloured filters on the companion form.
fn companion(z: &[f64], model: &ArmaModel, method: Method, r: f64) -> Result<FilterOutput> {
    let p = model.ar.len();
    if p == 0 {
        return Err(Error::InvalidInput {
            what: "kalman::filter",
            message: "the companion form needs p ≥ 1; use method 'exact' for a pure MA".into(),
        });
    }
    if method != Method::Classic && model.ma.len() > 1 {
        return Err(Error::InvalidInput {
            what: "kalman::filter",
            message: format!(
                "the coloured filter is derived for MA(1) process noise (the paper's case), \
                 the model has q = {}; use method 'exact'",
                model.ma.len()
            ),
        });
    }
    let gamma = autocovariances(model, p)?;
    let phi = DMatrix::from_fn(p, p, |i, j| {
        if i == 0 {
            model.ar[j]
        } else if j + 1 == i {
            1.0
        } else {
            0.0
        }
    });
    let e1 = |value: f64| DMatrix::from_fn(p, p, |i, j| if i == 0 && j == 0 { value } else { 0.0 });
    let sum_theta2: f64 = model.ma.iter().map(|t| t * t).sum();
    let theta1 = model.ma.first().copied().unwrap_or(0.0);
    let adaptive_rho = match method {
        Method::Adaptive { rho } => Some(rho),
        _ => None,
    };
    // Adaptive: Q₀ = σ² I (eq. 26, σ² the ARMA residual variance), M̂ = θ₁/(1+θ₁²) Q̂.
    let mut q = match adaptive_rho {
        Some(_) => DMatrix::identity(p, p) * model.sigma2,
        None => e1(model.sigma2 * (1.0 + sum_theta2)),
    };
    let ma_share = theta1 / (1.0 + theta1 * theta1);
    let mut m = match method {
        Method::Colored => e1(model.sigma2 * theta1),
        Method::Adaptive { .. } => &q * ma_share,
        _ => DMatrix::zeros(p, p),
    };
    let mut clipped = 0;
    let mut p_clipped = 0;
    let h = DMatrix::from_fn(1, p, |_, j| if j == 0 { 1.0 } else { 0.0 });
    let identity = DMatrix::<f64>::identity(p, p);

    // Stationary covariance of [x(k), …, x(k-p+1)]: the Toeplitz matrix of γ.
    let mut pred_p = DMatrix::from_fn(p, p, |i, j| gamma[i.abs_diff(j)]);
    if let (Some(rho), false) = (adaptive_rho, DENSE_ONLY.with(|d| d.get())) {
        let (f, q0, p0) = (phi.as_slice(), q.as_slice(), pred_p.as_slice());
        let run = match p {
            1 => Some(fast::adaptive::<1>(z, f, q0, p0, r, rho, ma_share)),
            2 => Some(fast::adaptive::<2>(z, f, q0, p0, r, rho, ma_share)),
            3 => Some(fast::adaptive::<3>(z, f, q0, p0, r, rho, ma_share)),
            4 => Some(fast::adaptive::<4>(z, f, q0, p0, r, rho, ma_share)),
            5 => Some(fast::adaptive::<5>(z, f, q0, p0, r, rho, ma_share)),
            6 => Some(fast::adaptive::<6>(z, f, q0, p0, r, rho, ma_share)),
            _ => None,
        };
        match run {
            Some((_, fast::AdaptiveEnd::Diverged(k))) => return Err(diverged(k, true, r)),
            Some((
                mut out,
                fast::AdaptiveEnd::Done {
                    q_clipped,
                    p_clipped,
                },
            )) => {
                out.q_clipped = Some(q_clipped);
                out.p_clipped = Some(p_clipped);
                return Ok(out);
            }
            None => {}
        }
    }
    if adaptive_rho.is_none() && !DENSE_ONLY.with(|d| d.get()) {
        let (f, qq, mm, p0) = (
            phi.as_slice(),
            q.as_slice(),
            m.as_slice(),
            pred_p.as_slice(),
        );
        let out = match p {
            1 => Some(fast::companion::<1>(z, f, qq, mm, p0, r)),
            2 => Some(fast::companion::<2>(z, f, qq, mm, p0, r)),
            3 => Some(fast::companion::<3>(z, f, qq, mm, p0, r)),
            4 => Some(fast::companion::<4>(z, f, qq, mm, p0, r)),
            5 => Some(fast::companion::<5>(z, f, qq, mm, p0, r)),
            6 => Some(fast::companion::<6>(z, f, qq, mm, p0, r)),
            _ => None,
        };
        if let Some(out) = out {
            return finite(out, false, r);
        }
    }
    let mut pred_x = DVector::<f64>::zeros(p);
    let mut out = FilterOutput::with_capacity(z.len());
    let mut filtered_x = DVector::<f64>::zeros(p);
    let mut filtered_p = pred_p.clone();
    let mut last: Option<(f64, f64, DMatrix<f64>)> = None; // (e, S, K) of the previous step
    for (k, &zk) in z.iter().enumerate() {
        if k > 0 {
            // Step k-1 has run, so its innovation, variance and gain are there.
            let (e, s, gain) = last.clone().unwrap_or((0.0, 1.0, DMatrix::zeros(p, 1)));
            let m_ht = &m * h.transpose();
            pred_x = &phi * &filtered_x + &m_ht * (e / s);
            let c = (&identity - &gain * &h) * m.transpose();
            pred_p = &phi * &filtered_p * phi.transpose()
                + &q
                + &phi * &c
                + c.transpose() * phi.transpose()
                - &m_ht * m_ht.transpose() / s;
            if adaptive_rho.is_some() {
                let (psd, was_clipped) = nearest_psd(&pred_p);
                p_clipped += usize::from(was_clipped);
                pred_p = psd;
            }
        }
        let e = zk - pred_x[0];
        let s = pred_p[(0, 0)] + r;
        // Eq. (23): the gain divided by α_k = (1 - ρᵏ)/(1 - ρ), k counted from 1 (α = 1 first).
        let alpha = adaptive_rho.map_or(1.0, |rho| {
            let k1 = (k + 1) as f64;
            if (rho - 1.0).abs() < 1e-12 {
                k1
            } else {
                (1.0 - rho.powf(k1)) / (1.0 - rho)
            }
        });
        let gain = pred_p.column(0).clone_owned() / (alpha * s);
        let previous_p = filtered_p.clone();
        filtered_x = &pred_x + &gain * e;
        let i_kh = &identity - &gain * &h;
        filtered_p = &i_kh * &pred_p * i_kh.transpose() + &gain * gain.transpose() * r;
        if !(filtered_x[0].is_finite() && filtered_p[(0, 0)].is_finite()) {
            return Err(diverged(k, adaptive_rho.is_some(), r));
        }
        out.push(filtered_x[0], e, s, filtered_p[(0, 0)]);
        if adaptive_rho.is_some() && k > 0 {
            // Eq. (25), d_k = 1/k: Q̂ ← (1-d)Q̂ + d (K e eᵀ Kᵀ + P_{k|k} - Φ P_{k-1|k-1} Φᵀ),
            // kept symmetric PSD by clipping negative eigenvalues (the plain update diverges).
            let d = 1.0 / k as f64;
            let innovation_term = &gain * gain.transpose() * (e * e);
            let update = innovation_term + &filtered_p - &phi * &previous_p * phi.transpose();
            let raw = &q * (1.0 - d) + update * d;
            if !raw.iter().all(|v| v.is_finite()) {
                // Checked before the eigen-decomposition, which need not end on NaN.
                return Err(diverged(k, true, r));
            }
            let (psd, was_clipped) = nearest_psd(&raw);
            clipped += usize::from(was_clipped);
            q = psd;
            m = &q * ma_share;
        }
        last = Some((e, s, DMatrix::from_column_slice(p, 1, gain.as_slice())));
    }
    if adaptive_rho.is_some() {
        out.q_clipped = Some(clipped);
        out.p_clipped = Some(p_clipped);
    }
    Ok(out)
}

/// The error of a companion-form filter whose estimates stopped being finite at step `k`.
fn diverged(k: usize, adaptive: bool, r: f64) -> Error {
    let why = if adaptive {
        format!(
            " (the noise estimate Q̂ grew without bound; the measurement-noise variance R = {r} \
             may be far from the truth: eq. (27) takes 1 % of the mean square of z)"
        )
    } else {
        String::new()
    };
    Error::InvalidInput {
        what: "kalman::filter",
        message: format!(
            "the filter diverged at step {k}: its estimates are no longer finite{why}"
        ),
    }
}

/// The symmetric part of `a` with negative eigenvalues set to zero, and whether any were.
fn nearest_psd(a: &DMatrix<f64>) -> (DMatrix<f64>, bool) {
    let symmetric = (a + a.transpose()) * 0.5;
    let eigen = symmetric.clone().symmetric_eigen();
    if eigen.eigenvalues.iter().all(|&l| l >= 0.0) {
        return (symmetric, false);
    }
    let clipped = eigen.eigenvalues.map(|l| l.max(0.0));
    let v = &eigen.eigenvectors;
    (v * DMatrix::from_diagonal(&clipped) * v.transpose(), true)
}

/// The steady-state error variance of the exact filter, `P∞(k|k)[0,0]`: the Riccati recursion
/// `P ← T (P - P Zᵀ Z P / (Z P Zᵀ + R)) Tᵀ + σ² R Rᵀ` iterated from the stationary covariance
/// until it settles (relative change below 1e-14). No linear filter of `z` can estimate x(k)
/// from z(0…k) with a smaller mean square error: the bound the other methods are judged by.
///
/// # Errors
/// As [`filter`].
pub fn riccati_bound(model: &ArmaModel, r: f64) -> Result<f64> {
    check_inputs(&[0.0], r)?;
    let ss = ArmaStateSpace::new(model)?;
    let n = ss.dim;
    let t = ss.transition();
    let rr = DVector::from_column_slice(&ss.r);
    let q = &rr * rr.transpose() * ss.sigma2;
    let mut p = DMatrix::from_row_slice(n, n, &ss.stationary_covariance()?);
    let mut previous = f64::INFINITY;
    for _ in 0..1_000_000 {
        let s = p[(0, 0)] + r;
        let column = p.column(0).clone_owned();
        let filtered = &p - &column * column.transpose() / s;
        let value = filtered[(0, 0)];
        if (value - previous).abs() <= 1e-14 * value.abs() {
            return Ok(value);
        }
        previous = value;
        p = &t * filtered * t.transpose() + &q;
    }
    Ok(previous)
}

/// The exact filter followed by the Rauch–Tung–Striebel smoother: `estimate[k] = x̂(k|N)`,
/// `variance[k] = P(k|N)[0,0]` (innovations and the likelihood are the filter's). With
/// `J_t = P_{t|t} Tᵀ P_{t+1|t}⁻¹`: `a_{t|N} = a_{t|t} + J_t (a_{t+1|N} - a_{t+1|t})`,
/// `P_{t|N} = P_{t|t} + J_t (P_{t+1|N} - P_{t+1|t}) J_tᵀ`.
///
/// # Errors
/// As [`filter`].
pub fn smooth(z: &[f64], model: &ArmaModel, r: f64) -> Result<FilterOutput> {
    check_inputs(z, r)?;
    let mut steps = Vec::with_capacity(z.len());
    let mut out = exact_with(z, model, r, |step| steps.push(step))?;
    let t = ArmaStateSpace::new(model)?.transition();
    let n = steps.len();
    let mut a_s = steps[n - 1].filtered_x.clone();
    let mut p_s = steps[n - 1].filtered_p.clone();
    out.estimate[n - 1] = a_s[0];
    out.variance[n - 1] = p_s[(0, 0)];
    for k in (0..n - 1).rev() {
        let step = &steps[k];
        let next = &steps[k + 1];
        let inverse = next
            .predicted_p
            .clone()
            .try_inverse()
            .or_else(|| next.predicted_p.clone().pseudo_inverse(1e-14).ok())
            .ok_or_else(|| Error::InvalidInput {
                what: "kalman::smooth",
                message: "the predicted covariance cannot be inverted".into(),
            })?;
        let j = &step.filtered_p * t.transpose() * inverse;
        a_s = &step.filtered_x + &j * (&a_s - &next.predicted_x);
        p_s = &step.filtered_p + &j * (&p_s - &next.predicted_p) * j.transpose();
        out.estimate[k] = a_s[0];
        out.variance[k] = p_s[(0, 0)];
    }
    Ok(out)
}

/// One step of the exact filter, kept for the smoother.
struct Step {
    predicted_x: DVector<f64>,
    predicted_p: DMatrix<f64>,
    filtered_x: DVector<f64>,
    filtered_p: DMatrix<f64>,
}

/// The ordinary Kalman filter on the exact (Harvey) state space with measurement noise.
fn exact(z: &[f64], model: &ArmaModel, r: f64) -> Result<FilterOutput> {
    let ss = ArmaStateSpace::new(model)?;
    if !DENSE_ONLY.with(|d| d.get()) {
        let rr = DVector::from_column_slice(&ss.r);
        let q = &rr * rr.transpose() * ss.sigma2;
        let t = ss.transition();
        let p0 = DMatrix::from_row_slice(ss.dim, ss.dim, &ss.stationary_covariance()?);
        let (tt, qq, pp) = (t.as_slice(), q.as_slice(), p0.as_slice());
        let out = match ss.dim {
            1 => Some(fast::exact::<1>(z, tt, qq, pp, r)),
            2 => Some(fast::exact::<2>(z, tt, qq, pp, r)),
            3 => Some(fast::exact::<3>(z, tt, qq, pp, r)),
            4 => Some(fast::exact::<4>(z, tt, qq, pp, r)),
            5 => Some(fast::exact::<5>(z, tt, qq, pp, r)),
            6 => Some(fast::exact::<6>(z, tt, qq, pp, r)),
            _ => None,
        };
        if let Some(out) = out {
            return finite(out, false, r);
        }
    }
    exact_with(z, model, r, |_| {})
}

thread_local! {
    /// Set by [`filter_dense`]: the dense forms only, as the oracle of the fixed-size path.
    static DENSE_ONLY: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// [`filter`] on the dense forms only (the oracle the fixed-size path is tested against).
///
/// # Errors
/// As [`filter`].
pub fn filter_dense(z: &[f64], model: &ArmaModel, method: Method, r: f64) -> Result<FilterOutput> {
    DENSE_ONLY.with(|d| d.set(true));
    let out = filter(z, model, method, r);
    DENSE_ONLY.with(|d| d.set(false));
    out
}

/// A fast-path output, or the divergence error if its estimates stopped being finite.
fn finite(out: FilterOutput, adaptive: bool, r: f64) -> Result<FilterOutput> {
    match out.estimate.iter().position(|v| !v.is_finite()) {
        Some(k) => Err(diverged(k, adaptive, r)),
        None => Ok(out),
    }
}

/// [`exact`], handing every step to `keep`.
fn exact_with(
    z: &[f64],
    model: &ArmaModel,
    r: f64,
    mut keep: impl FnMut(Step),
) -> Result<FilterOutput> {
    let ss = ArmaStateSpace::new(model)?;
    let n = ss.dim;
    let t = ss.transition();
    let rr = DVector::from_column_slice(&ss.r);
    let q = &rr * rr.transpose() * ss.sigma2;
    let identity = DMatrix::<f64>::identity(n, n);
    let h = DMatrix::from_fn(1, n, |_, j| if j == 0 { 1.0 } else { 0.0 });
    let mut a = DVector::<f64>::zeros(n);
    let mut p = DMatrix::from_row_slice(n, n, &ss.stationary_covariance()?);
    let mut out = FilterOutput::with_capacity(z.len());
    let mut sum = 0.0;
    for &zk in z {
        let e = zk - a[0];
        let s = p[(0, 0)] + r;
        let gain = p.column(0).clone_owned() / s;
        let filtered = &a + &gain * e;
        let i_kh = &identity - &gain * &h;
        let filtered_p = &i_kh * &p * i_kh.transpose() + &gain * gain.transpose() * r;
        out.push(filtered[0], e, s, filtered_p[(0, 0)]);
        sum += s.ln() + e * e / s;
        let next_a = &t * &filtered;
        let next_p = &t * &filtered_p * t.transpose() + &q;
        keep(Step {
            predicted_x: a,
            predicted_p: p,
            filtered_x: filtered,
            filtered_p,
        });
        a = next_a;
        p = next_p;
    }
    out.log_likelihood = Some(-0.5 * (z.len() as f64 * (2.0 * std::f64::consts::PI).ln() + sum));
    Ok(out)
}

impl FilterOutput {
    fn with_capacity(n: usize) -> Self {
        FilterOutput {
            estimate: Vec::with_capacity(n),
            innovations: Vec::with_capacity(n),
            innovation_variance: Vec::with_capacity(n),
            variance: Vec::with_capacity(n),
            log_likelihood: None,
            q_clipped: None,
            p_clipped: None,
        }
    }

    fn push(&mut self, estimate: f64, innovation: f64, s: f64, variance: f64) {
        self.estimate.push(estimate);
        self.innovations.push(innovation);
        self.innovation_variance.push(s);
        self.variance.push(variance);
    }
}

// proptest is a dev-dependency of native builds only.
#[cfg(all(test, not(target_arch = "wasm32")))]
mod tests {
    use super::*;
    use crate::arma::state_space::partial_to_ar;
    use proptest::prelude::*;

    /// The smallest eigenvalue of the symmetric part, and the asymmetry, relative to the size.
    fn psd_defect(p: &DMatrix<f64>) -> (f64, f64) {
        let scale = p.amax().max(f64::MIN_POSITIVE);
        let asymmetry = (p - p.transpose()).amax() / scale;
        let lowest = ((p + p.transpose()) * 0.5)
            .symmetric_eigen()
            .eigenvalues
            .min();
        (lowest / scale, asymmetry)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        /// Every predicted and filtered covariance of the exact filter is symmetric PSD, and
        /// every filter's error variance is ≥ 0 with S ≥ R, for random stationary models (AR
        /// from partial autocorrelations in (-0.95, 0.95)), MA terms, noise levels and data.
        #[test]
        fn covariances_stay_symmetric_psd_at_every_step(
            partial in prop::collection::vec(-0.95f64..0.95, 1..4),
            ma in prop::collection::vec(-0.95f64..0.95, 0..3),
            log_r in -4.0f64..3.0,
            seed in 0u64..1000,
        ) {
            let model = ArmaModel { ar: partial_to_ar(&partial), ma, sigma2: 1.3 };
            let r = log_r.exp();
            let mut rng = crate::random::Rng::new(seed);
            let z: Vec<f64> = (0..300).map(|_| 3.0 * rng.normal()).collect();
            let mut worst = (0.0f64, 0.0f64);
            exact_with(&z, &model, r, |step| {
                for p in [&step.predicted_p, &step.filtered_p] {
                    let (lowest, asymmetry) = psd_defect(p);
                    worst = (worst.0.min(lowest), worst.1.max(asymmetry));
                }
            }).unwrap();
            prop_assert!(worst.0 > -1e-12, "an eigenvalue {:e}", worst.0);
            prop_assert!(worst.1 < 1e-12, "asymmetry {:e}", worst.1);
            let mut methods = vec![Method::Exact, Method::Classic, Method::Adaptive { rho: 0.7 }];
            if model.ma.len() <= 1 {
                methods.push(Method::Colored);
            }
            for method in methods {
                let (fast, dense) = (filter(&z, &model, method, r), filter_dense(&z, &model, method, r));
                for out in [fast, dense] {
                    let Ok(out) = out else { continue }; // adaptive may refuse a divergent run
                    prop_assert!(out.variance.iter().all(|v| *v >= -1e-12), "{method:?}");
                    prop_assert!(out.innovation_variance.iter().all(|s| *s >= r * (1.0 - 1e-12)), "{method:?}");
                }
            }
        }
    }
}
