//! The companion-form filters (`classic`, `colored`, `adaptive`) for any ARMA(p, q): the system
//! they run on, and their dense recursion (the oracle of [`super::fast`]).
//!
//! State `X_k = [x(k), …, x(k-d+1)]ᵀ`, `d = max(p, 1)` (for p = 0 the state is x(k) itself and
//! `Φ = [0]`), `X_k = Φ X_{k-1} + W_k`, `W_k = e₁ w(k)`, `w(k) = ε(k) + Σ_{j=1}^{q} θ_j ε(k-j)`,
//! `Z_k = H X_k + V_k`, `H = e₁ᵀ`. The process noise is MA(q): with θ₀ = 1,
//! `M_l = E[W_{k+l} W_kᵀ] = σ² Σ_{i=0}^{q-l} θ_i θ_{i+l} · e₁e₁ᵀ` for `l = 0…q` (`M₀ = Q`), and
//! zero beyond q. Written `M_l = s_l Q` with the MA's autocorrelations `s_l = γ_w(l)/γ_w(0)`.
//!
//! The coloured recursion for MA(q) noise (derived in `docs/filters.md`): the
//! one-step prediction adds the projection of `W_k` on the last q innovations,
//! `Ŵ_{k|k-1} = Σ_{j=1}^{q} u_{k-j}^{(j)} e_{k-j} / S_{k-j}`, with
//! `u_i^{(l)} = E[W_{i+l} e_iᵀ] = (H G_i^{(l)})ᵀ` and `G_i^{(l)} = E[x̃_{i|i-1} W_{i+l}ᵀ]`, kept by
//! `G_k^{(l)} = Φ F_{k-1}^{(l+1)} + M_lᵀ - Σ_{j=1}^{q-l} u_{k-j}^{(j)} (u_{k-j}^{(l+j)})ᵀ / S_{k-j}`,
//! `F_k^{(l)} = E[x̃_{k|k} W_{k+l}ᵀ] = (I - K_k H) G_k^{(l)}` (`F^{(q+1)} = 0`), and
//! `P_{k|k-1} = Φ P_{k-1|k-1} Φᵀ + Φ F_{k-1}^{(1)} + F_{k-1}^{(1)ᵀ} Φᵀ + Q - Σ_j u u ᵀ / S`.
//! For q = 1 this is the corrected eqs. (19, 21): `G^{(1)} = M₁ᵀ`, `F^{(1)} = C`.
//! `classic` is the same recursion with no lags (the correlation ignored, `Q = σ²(1+Σθ²) e₁e₁ᵀ`);
//! `adaptive` uses `Q̂` of eq. (25) from `Q̂₀ = σ² I` (eq. 26), `M̂_l = s_l Q̂` (for q = 1,
//! `s₁ = θ₁/(1+θ₁²)`, the paper's rule), and the gain of eq. (23).
//!
//! Start: `x̂_{0|-1} = 0`, `P_{0|-1}` the Toeplitz matrix of γ(0…d-1), and for `colored` the
//! exact `G_0^{(l)} = E[X_0 W_lᵀ]`, whose first column holds `E[x(-i) w(l)] = σ² Σ_j θ_j ψ_{j-l-i}`
//! (ψ the MA(∞) weights, zero at negative lags); `adaptive` starts from `G_0^{(l)} = M̂_lᵀ`, as
//! the q = 1 rule always has.

use std::collections::VecDeque;

use nalgebra::{DMatrix, DVector};

use super::{diverged, nearest_psd, Divergence, FilterOutput, Guard};
use crate::arma::state_space::autocovariances;
use crate::arma::ArmaModel;
use crate::error::Result;

/// Which companion filter, with the adaptive settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Kind {
    /// The MA correlation ignored.
    Classic,
    /// The coloured recursion with the model's noise.
    Colored,
    /// Eqs. (23, 25, 26) on the coloured recursion.
    Adaptive {
        /// ρ of eq. (23).
        rho: f64,
        /// The safeguard on the predicted variance.
        guard: Guard,
    },
}

/// What the companion filters run on (column-major matrices of size `dim`).
#[derive(Debug, Clone)]
pub(super) struct System {
    /// d = max(p, 1).
    pub dim: usize,
    /// Φ, the companion matrix of φ.
    pub phi: DMatrix<f64>,
    /// Q (fixed filters) or Q̂₀ (adaptive).
    pub q0: DMatrix<f64>,
    /// `s_l`, l = 1…q: `M_l = s_l Q` (empty for `classic`).
    pub shares: Vec<f64>,
    /// `P_{0|-1}`.
    pub p0: DMatrix<f64>,
    /// `G_0^{(l)}`, l = 1…q.
    pub g0: Vec<DMatrix<f64>>,
    /// `1/(1 + Σθ²)`: the share of `Q̂[0,0]` that no past data can predict (σ̂² = it · Q̂[0,0]).
    pub unpredictable: f64,
    /// The spectral radius [`Guard::Floor`] keeps the state prediction's closed loop within
    /// ([`loop_bound`]; [`LOOP_BOUND`] until [`System::with_loop_bound`] sets it).
    pub loop_bound: f64,
    /// The filter.
    pub kind: Kind,
}

impl System {
    /// The system of `kind` for `model`.
    pub fn new(model: &ArmaModel, kind: Kind) -> Result<Self> {
        let p = model.ar.len();
        let d = p.max(1);
        let gamma = autocovariances(model, d)?;
        let phi = DMatrix::from_fn(d, d, |i, j| match (i, model.ar.get(j)) {
            (0, Some(&a)) => a,
            _ if j + 1 == i => 1.0,
            _ => 0.0,
        });
        let theta: Vec<f64> = std::iter::once(1.0)
            .chain(model.ma.iter().copied())
            .collect();
        let q = model.ma.len();
        let gamma_w = |l: usize| -> f64 { (0..=q - l).map(|i| theta[i] * theta[i + l]).sum() };
        let e1 = |v: f64| DMatrix::from_fn(d, d, |i, j| if i == 0 && j == 0 { v } else { 0.0 });
        let lag0 = gamma_w(0);
        let shares: Vec<f64> = match kind {
            Kind::Classic => Vec::new(),
            _ => (1..=q).map(|l| gamma_w(l) / lag0).collect(),
        };
        let q0 = match kind {
            Kind::Adaptive { .. } => DMatrix::identity(d, d) * model.sigma2,
            _ => e1(model.sigma2 * lag0),
        };
        let g0 = match kind {
            Kind::Classic => Vec::new(),
            Kind::Adaptive { .. } => shares.iter().map(|s| q0.transpose() * *s).collect(),
            Kind::Colored => {
                let psi = psi_weights(model, q + d);
                (1..=q)
                    .map(|l| {
                        DMatrix::from_fn(d, d, |i, j| match j {
                            0 => {
                                model.sigma2
                                    * (0..=q)
                                        .filter(|&m| m >= l + i)
                                        .map(|m| theta[m] * psi[m - l - i])
                                        .sum::<f64>()
                            }
                            _ => 0.0,
                        })
                    })
                    .collect()
            }
        };
        Ok(System {
            dim: d,
            phi,
            q0,
            shares,
            p0: DMatrix::from_fn(d, d, |i, j| gamma[i.abs_diff(j)]),
            g0,
            unpredictable: 1.0 / lag0,
            loop_bound: LOOP_BOUND,
            kind,
        })
    }

    /// The system with [`Guard::Floor`]'s loop bound tied to the model and R ([`loop_bound`]).
    ///
    /// # Errors
    /// Those of the exact state space for the model.
    pub fn with_loop_bound(mut self, model: &ArmaModel, r: f64) -> Result<Self> {
        if let Kind::Adaptive {
            guard: Guard::Floor,
            ..
        } = self.kind
        {
            self.loop_bound = loop_bound(super::steady_loop_radius(model, r)?);
        }
        Ok(self)
    }

    /// [`Guard::Floor`]'s lower bound `σ̂² + R` on the innovation variances the noise projection
    /// divides by, `σ̂² = Q̂[0,0]/(1 + Σθ²)` for the current `Q̂[0,0] = q00`; zero otherwise.
    pub fn s_floor(&self, q00: f64, r: f64) -> f64 {
        match self.kind {
            Kind::Adaptive {
                guard: Guard::Floor,
                ..
            } => q00 * self.unpredictable + r,
            _ => 0.0,
        }
    }

    /// ρ and the guard of an adaptive filter.
    pub fn adaptive(&self) -> Option<(f64, Guard)> {
        match self.kind {
            Kind::Adaptive { rho, guard } => Some((rho, guard)),
            _ => None,
        }
    }
}

/// `ψ_0…ψ_n` of `x = Σ ψ_m ε(k-m)`: `ψ_0 = 1`, `ψ_m = θ_m + Σ_i φ_i ψ_{m-i}`.
fn psi_weights(model: &ArmaModel, n: usize) -> Vec<f64> {
    let mut psi: Vec<f64> = Vec::with_capacity(n + 1);
    for m in 0..=n {
        let ma = if m == 0 {
            1.0
        } else {
            model.ma.get(m - 1).copied().unwrap_or(0.0)
        };
        let ar: f64 = (1..=m.min(model.ar.len()))
            .map(|i| model.ar[i - 1] * psi[m - i])
            .sum();
        psi.push(ma + ar);
    }
    psi
}

/// `α_k = (1 - ρ^{k+1})/(1 - ρ)` of eq. (23), k counted from 0 (α = 1 at the first step).
pub(super) fn alpha(rho: f64, k: usize) -> f64 {
    let k1 = (k + 1) as f64;
    if (rho - 1.0).abs() < 1e-12 {
        k1
    } else {
        (1.0 - rho.powf(k1)) / (1.0 - rho)
    }
}

/// One past step: its innovation, variance and `u^{(l)} = E[W_{k+l} e_kᵀ]`, l = 1…q.
struct Past {
    e: f64,
    s: f64,
    u: Vec<DVector<f64>>,
}

/// Counts of the adaptive filter's repairs.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Repairs {
    pub q_clipped: usize,
    pub p_clipped: usize,
    pub p_floored: usize,
    /// Steps at which the noise projection's weights were shrunk to keep the state prediction's
    /// closed loop stable ([`loop_scale`]).
    pub loop_shrunk: usize,
    /// Steps at which the weights at full size would have put the frozen loop's DC gain outside
    /// [0, 1], so that they were shrunk to at most [`dc_limit`].
    pub dc_held: usize,
    /// Past innovation variances raised to `σ̂² + R` for the projection (each time one was raised).
    pub s_floored: usize,
    /// The first step at which the predicted variance was clipped or floored.
    pub first: Option<usize>,
    /// The sum and count of the frozen loop's DC gains ([`dc_gain`], the weights as they are
    /// applied), over the steps where it is finite.
    pub dc_sum: f64,
    pub dc_steps: usize,
}

impl Repairs {
    /// Adds a step's DC gain to the mean (a non-finite one is left out).
    pub fn add_dc(&mut self, gain: f64) {
        if gain.is_finite() {
            self.dc_sum += gain;
            self.dc_steps += 1;
        }
    }

    /// The mean DC gain over the steps, or `None` when no step had a finite one.
    pub fn dc_gain(&self) -> Option<f64> {
        (self.dc_steps > 0).then(|| self.dc_sum / self.dc_steps as f64)
    }
}

/// The dense recursion: the derivation, term by term, with no shortcut.
pub(super) fn dense(z: &[f64], sys: &System, r: f64) -> Result<FilterOutput> {
    let (n, lags) = (sys.dim, sys.shares.len());
    let h = DMatrix::from_fn(1, n, |_, j| if j == 0 { 1.0 } else { 0.0 });
    let identity = DMatrix::<f64>::identity(n, n);
    let mut q = sys.q0.clone();
    let mut x = DVector::<f64>::zeros(n);
    let mut p = sys.p0.clone();
    let mut f: Vec<DMatrix<f64>> = vec![DMatrix::zeros(n, n); lags];
    let mut history: VecDeque<Past> = VecDeque::with_capacity(lags + 1);
    let mut repairs = Repairs::default();
    let mut shrink = 1.0;
    let mut out = FilterOutput::with_capacity(z.len())?;
    for (k, &zk) in z.iter().enumerate() {
        let (pred_x, pred_p) = if k == 0 {
            (DVector::zeros(n), sys.p0.clone())
        } else {
            let mut px = &sys.phi * &x;
            let mut pp = &sys.phi * &p * sys.phi.transpose() + &q;
            if let Some(f1) = f.first() {
                let phi_f = &sys.phi * f1;
                pp += &phi_f + phi_f.transpose();
            }
            for (j, past) in history.iter().enumerate() {
                let u = &past.u[j];
                px += u * (shrink * past.e / past.s);
                pp -= u * u.transpose() / past.s;
            }
            if let Some((_, guard)) = sys.adaptive() {
                pp = repair(pp, &q, sys.unpredictable, guard, k, &mut repairs);
            }
            (px, pp)
        };
        let e = zk - pred_x[0];
        let s = pred_p[(0, 0)] + r;
        let a = sys.adaptive().map_or(1.0, |(rho, _)| alpha(rho, k));
        let gain = pred_p.column(0).clone_owned() / (a * s);
        let previous_p = std::mem::replace(&mut p, DMatrix::zeros(n, n));
        x = &pred_x + &gain * e;
        let i_kh = &identity - &gain * &h;
        p = &i_kh * &pred_p * i_kh.transpose() + &gain * gain.transpose() * r;
        if !(x[0].is_finite() && p[(0, 0)].is_finite()) {
            return Err(diverged(k, Divergence::of(sys, &repairs, r)));
        }
        out.push(x[0], e, s, p[(0, 0)]);
        if sys.adaptive().is_some() && k > 0 {
            // Eq. (25), d_k = 1/k: Q̂ ← (1-d)Q̂ + d (K e eᵀ Kᵀ + P_{k|k} - Φ P_{k-1|k-1} Φᵀ).
            let d = 1.0 / k as f64;
            let update = &gain * gain.transpose() * (e * e) + &p
                - &sys.phi * &previous_p * sys.phi.transpose();
            let raw = &q * (1.0 - d) + update * d;
            if !raw.iter().all(|v| v.is_finite()) {
                return Err(diverged(k, Divergence::of(sys, &repairs, r)));
            }
            let (psd, clipped) = nearest_psd(&raw);
            repairs.q_clipped += usize::from(clipped);
            q = psd;
        }
        // Guard::Floor: the innovation variances the noise projection divides by are at least
        // σ̂² + R for the current Q̂ (zero otherwise).
        let s_floor = sys.s_floor(q[(0, 0)], r);
        if lags > 0 {
            for past in history.iter_mut() {
                if past.s < s_floor {
                    past.s = s_floor;
                    repairs.s_floored += 1;
                }
            }
            let g = next_cross(sys, &q, &f, &history, k);
            f = g.iter().map(|g| &i_kh * g).collect();
            let u = g.iter().map(|g| g.row(0).transpose()).collect();
            repairs.s_floored += usize::from(s < s_floor);
            history.push_front(Past {
                e,
                s: s.max(s_floor),
                u,
            });
            history.truncate(lags);
            if s_floor > 0.0 {
                let weights: Vec<DVector<f64>> = (history.iter().enumerate())
                    .map(|(j, past)| &past.u[j] / past.s)
                    .collect();
                let phi_row: Vec<f64> = sys.phi.row(0).iter().copied().collect();
                let flat: Vec<f64> = weights.iter().flat_map(|w| w.iter().copied()).collect();
                let limit = dc_limit(&phi_row, (&sys.phi * &gain).as_slice(), gain[0], &flat);
                shrink = loop_scale(&sys.phi, &gain, &weights, sys.loop_bound, limit);
                repairs.loop_shrunk += usize::from(shrink < 1.0);
                repairs.dc_held += usize::from(limit < 1.0);
            }
        }
        if sys.adaptive().is_some() {
            let phi_row: Vec<f64> = sys.phi.row(0).iter().copied().collect();
            let flat: Vec<f64> = (history.iter().enumerate())
                .flat_map(|(j, past)| (&past.u[j] / past.s).iter().copied().collect::<Vec<_>>())
                .collect();
            let phi_k = &sys.phi * &gain;
            repairs.add_dc(dc_gain(&phi_row, phi_k.as_slice(), gain[0], &flat, shrink));
        }
    }
    out.set_repairs(sys, &repairs);
    Ok(out)
}

/// The largest spectral radius the closed loop of the guarded adaptive filter's state prediction
/// is ever allowed (the bound before it was tied to the model, and its ceiling now).
pub(super) const LOOP_BOUND: f64 = 0.9999;

/// [`Guard::Floor`]'s bound on the spectral radius of the adaptive filter's closed loop, from the
/// optimal (exact) filter's steady closed-loop radius `r*` for the same model and R:
/// `(1 + r*)/2`, at most [`LOOP_BOUND`]. Its time constant `1/(1 − bound)` is twice the optimal
/// filter's: the adaptive filter may forget the past more slowly than the optimal one, but not
/// without limit. A fixed 0.9999 let the loop settle next to 1 on ADIS16405 X (φ = 0.18,
/// θ = −0.998): a near-integrator whose output drifted (mean 0.24 of the signal's std on 50 000
/// samples, DC gain about −555); with the tied bound (0.949 there) its mean is 5e-4 of the std.
pub(super) fn loop_bound(optimal_radius: f64) -> f64 {
    (0.5 * (1.0 + optimal_radius)).min(LOOP_BOUND)
}

/// [`Guard::Floor`]'s last safeguard: the factor γ ∈ (0, 1] by which the noise projection's
/// weights `w_j = u^{(j)}/S` of the next prediction are shrunk so that the frozen closed loop of
/// the state prediction is stable. With `ξ_k = [x̂_{k|k-1}; e_{k-1}; …; e_{k-q+1}]`, the
/// recursion `x̂_{k+1|k} = Φ (x̂_{k|k-1} + K_k e_k) + Σ_j w_j e_{k+1-j}`, `e_k = z_k - H x̂_{k|k-1}`
/// is `ξ_{k+1} = A ξ_k + (input)` with
/// `A = [[Φ(I - K_k H) - w_1 H, w_2 … w_q], [-H, 0], [0, shift]]`. When its spectral radius
/// exceeds `bound` ([`loop_bound`]; beyond 1 each innovation would be a growing multiple of the
/// last: the divergence of the paper's rules; near 1 the filter is an integrator), γ is the
/// largest factor, found by bisection, that brings it within; else 1.
///
/// γ is also at most `dc_limit` ([`dc_limit`]): the largest factor that keeps the frozen loop's
/// DC gain within [0, 1].
pub(super) fn loop_scale(
    phi: &DMatrix<f64>,
    gain: &DVector<f64>,
    weights: &[DVector<f64>],
    bound: f64,
    dc_limit: f64,
) -> f64 {
    if weights.is_empty() {
        return 1.0;
    }
    loop_scale_by(dc_limit, |gamma| {
        closed_loop_radius(phi, gain, weights, gamma) <= bound
    })
}

/// [`loop_scale`]'s search, given whether the spectral radius of `A` with the weights scaled by
/// γ is within the bound, and the DC gain's limit on γ: 1 if the radius is within at γ = 1 and
/// the limit is at least 1; the limit itself if it is below 1 and the radius is within there;
/// 0 if the radius is not within at γ = 0; else the largest γ below both, to 2⁻³⁰ by bisection.
pub(super) fn loop_scale_by(dc_limit: f64, mut radius_within: impl FnMut(f64) -> bool) -> f64 {
    if dc_limit < 1.0 {
        if radius_within(dc_limit) {
            return dc_limit;
        }
    } else if radius_within(1.0) {
        return 1.0;
    }
    let mut within = |gamma: f64| gamma <= dc_limit && radius_within(gamma);
    if !within(0.0) {
        return 0.0;
    }
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..30 {
        let mid = 0.5 * (lo + hi);
        if within(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// [`Guard::Floor`]'s bound on the loop's low-frequency response: the largest γ ≥ 0 for which the
/// frozen loop of [`loop_scale`] (gain K = `gain0` at the top, `Φ K` = `phi_k`, weights
/// `w_j` = `weights`, one after the other, `phi_row` Φ's first row) has its DC gain, from z to
/// x̂(k|k), within [0, 1]; ∞ when no γ ≥ 0 leaves the band (or none can reach it).
///
/// With a constant input every innovation is the same e, so the predicted state is
/// `x̂ = Φ x̂ + b e`, `b = Φ K + γ Σ_j w_j`, and `e = z − H x̂`, `x̂(k|k) = H x̂ + K₀ e`:
/// with `h = H (I − Φ)⁻¹ b`, the DC gain is `G = (h + K₀)/(1 + h)`, and `G − 1 = (K₀ − 1)/(1 + h)`.
/// As 0 < K₀ < 1, G ∈ [0, 1] iff `h ≥ −K₀`, and h is linear in γ: `h = h_K + γ h_w`. Every optimal
/// filter's DC gain lies in [0, 1] (it is `1 − R/√(S·(f_x(0) + R))`, f_x the signal's spectral
/// density, S its innovation variance), so a gain outside is the adaptive filter's own: an MA
/// root near 1 (θ ≈ −1, the differenced gyro record) makes `Σ w_j` nearly cancel `I − Φ`, and
/// the projection then passes slow content amplified with its sign flipped (DC gain −7.5 on
/// ADIS16405 X at the page's defaults, the optimal filter's +0.88). `H (I − Φ)⁻¹ v` for the
/// companion Φ: `y_i = y_0 + Σ_{m=1}^{i} v_m` for i ≥ 1, and row 0 gives
/// `y_0 = (v_0 + Σ_{j≥1} φ_{j+1} Σ_{m=1}^{j} v_m)/(1 − Σ φ)`.
pub(super) fn dc_limit(phi_row: &[f64], phi_k: &[f64], gain0: f64, weights: &[f64]) -> f64 {
    let Some((h_gain, h_weights)) = dc_levels(phi_row, phi_k, weights) else {
        return f64::INFINITY;
    };
    let at_zero = h_gain + gain0;
    // No γ leaves the band (the weights raise h), or γ = 0 is already outside it: no limit.
    if !(h_weights < 0.0 && at_zero >= 0.0 && at_zero.is_finite()) {
        return f64::INFINITY;
    }
    at_zero / -h_weights
}

/// The frozen loop's DC gain `G = (h + K₀)/(1 + h)`, `h = h_K + γ h_w`, of [`dc_limit`] (the
/// weights scaled by `gamma`); NaN for a non-stationary Φ.
pub(super) fn dc_gain(
    phi_row: &[f64],
    phi_k: &[f64],
    gain0: f64,
    weights: &[f64],
    gamma: f64,
) -> f64 {
    match dc_levels(phi_row, phi_k, weights) {
        Some((h_gain, h_weights)) => {
            let h = h_gain + gamma * h_weights;
            (h + gain0) / (1.0 + h)
        }
        None => f64::NAN,
    }
}

/// `(h_K, h_w)` of [`dc_limit`]: `H (I − Φ)⁻¹ Φ K` and `H (I − Φ)⁻¹ Σ_j w_j` (no weights: 0);
/// `None` unless `1 − Σ φ > 0`.
fn dc_levels(phi_row: &[f64], phi_k: &[f64], weights: &[f64]) -> Option<(f64, f64)> {
    let d = phi_row.len();
    let a1 = 1.0 - phi_row.iter().sum::<f64>();
    // NaN fails `a1 > 0.0` too.
    let stationary = a1 > 0.0;
    if d == 0 || phi_k.len() != d || weights.len() % d != 0 || !stationary {
        return None;
    }
    let level = |v: &dyn Fn(usize) -> f64| -> f64 {
        let (mut partial, mut sum) = (0.0, v(0));
        for (j, phi) in phi_row.iter().enumerate().skip(1) {
            partial += v(j);
            sum += phi * partial;
        }
        sum / a1
    };
    let h_gain = level(&|i| phi_k[i]);
    let h_weights = level(&|i| weights.iter().skip(i).step_by(d).sum::<f64>());
    Some((h_gain, h_weights))
}

/// The spectral radius of [`loop_scale`]'s `A` with the weights scaled by `gamma`.
pub(super) fn closed_loop_radius(
    phi: &DMatrix<f64>,
    gain: &DVector<f64>,
    weights: &[DVector<f64>],
    gamma: f64,
) -> f64 {
    let d = phi.nrows();
    let q = weights.len();
    let n = d + q - 1;
    let mut a = DMatrix::<f64>::zeros(n, n);
    // Φ(I - K H) - γ w₁ H = Φ with ΦK + γ w₁ taken from its first column.
    let phi_k = phi * gain;
    a.view_mut((0, 0), (d, d)).copy_from(phi);
    for i in 0..d {
        a[(i, 0)] -= phi_k[i] + gamma * weights[0][i];
    }
    for (j, w) in weights.iter().enumerate().skip(1) {
        for i in 0..d {
            a[(i, d + j - 1)] = gamma * w[i];
        }
    }
    if q > 1 {
        a[(d, 0)] = -1.0;
        for j in 1..q - 1 {
            a[(d + j, d + j - 1)] = 1.0;
        }
    }
    a.complex_eigenvalues()
        .iter()
        .map(|c| c.norm())
        .fold(0.0, f64::max)
}

/// `G_k^{(l)}`, l = 1…q, from `F_{k-1}` and the past steps (most recent first).
fn next_cross(
    sys: &System,
    q: &DMatrix<f64>,
    f: &[DMatrix<f64>],
    history: &VecDeque<Past>,
    k: usize,
) -> Vec<DMatrix<f64>> {
    let lags = sys.shares.len();
    if k == 0 {
        return sys.g0.clone();
    }
    (1..=lags)
        .map(|l| {
            let mut g = q.transpose() * sys.shares[l - 1];
            if let Some(next) = f.get(l) {
                g += &sys.phi * next;
            }
            for j in 1..=lags - l {
                if let Some(past) = history.get(j - 1) {
                    g -= &past.u[j - 1] * past.u[l + j - 1].transpose() / past.s;
                }
            }
            g
        })
        .collect()
}
/// The adaptive filter's repairs of the predicted covariance: the nearest symmetric PSD matrix
/// (the paper's rules, as the corrected reading keeps them), then, with [`Guard::Floor`], `P[0,0]` raised
/// to `σ̂² = Q̂[0,0]/(1 + Σθ²)`.
fn repair(
    pp: DMatrix<f64>,
    q: &DMatrix<f64>,
    unpredictable: f64,
    guard: Guard,
    k: usize,
    repairs: &mut Repairs,
) -> DMatrix<f64> {
    let (mut pp, clipped) = nearest_psd(&pp);
    repairs.p_clipped += usize::from(clipped);
    let floor = q[(0, 0)] * unpredictable;
    let floored = guard == Guard::Floor && pp[(0, 0)] < floor;
    if floored {
        pp[(0, 0)] = floor;
        repairs.p_floored += 1;
    }
    if (clipped || floored) && repairs.first.is_none() {
        repairs.first = Some(k);
    }
    pp
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The DC gain of the frozen loop from its state space, `C (I − A)⁻¹ B + D` with `A` of
    /// [`loop_scale`], `B = [Φ K + γ w₁; 1; 0…]`, `C = [(1 − K₀) H, 0…]`, `D = K₀`.
    fn dense_dc_gain(phi: &DMatrix<f64>, gain: &DVector<f64>, w: &[DVector<f64>], g: f64) -> f64 {
        let (d, q) = (phi.nrows(), w.len());
        let n = d + q - 1;
        let phi_k = phi * gain;
        let mut a = DMatrix::<f64>::zeros(n, n);
        a.view_mut((0, 0), (d, d)).copy_from(phi);
        let mut b = DVector::<f64>::zeros(n);
        for i in 0..d {
            a[(i, 0)] -= phi_k[i] + g * w[0][i];
            b[i] = phi_k[i] + g * w[0][i];
        }
        for (j, wj) in w.iter().enumerate().skip(1) {
            for i in 0..d {
                a[(i, d + j - 1)] = g * wj[i];
            }
        }
        if q > 1 {
            a[(d, 0)] = -1.0;
            b[d] = 1.0;
            for j in 1..q - 1 {
                a[(d + j, d + j - 1)] = 1.0;
            }
        }
        let x = (DMatrix::identity(n, n) - a).lu().solve(&b).unwrap();
        (1.0 - gain[0]) * x[0] + gain[0]
    }

    /// [`dc_gain`] is the state space's DC gain, and at [`dc_limit`] (when finite) the DC gain
    /// is 0 and inside [0, 1] below it, for random stationary systems of d ≤ 4, q ≤ 3.
    #[test]
    fn the_dc_gain_and_its_limit_agree_with_the_state_space() {
        let mut rng = crate::random::Rng::new(3);
        let mut limited = 0;
        for case in 0..3000 {
            let (d, q) = (1 + case % 4, 1 + (case / 4) % 3);
            let partial: Vec<f64> = (0..d).map(|_| 0.9 * (2.0 * rng.uniform() - 1.0)).collect();
            let phi_row = crate::arma::state_space::partial_to_ar(&partial);
            let phi = DMatrix::from_fn(d, d, |i, j| match i {
                0 => phi_row[j],
                _ if j + 1 == i => 1.0,
                _ => 0.0,
            });
            let gain = DVector::from_fn(d, |i, _| {
                if i == 0 {
                    rng.uniform()
                } else {
                    0.5 * rng.normal()
                }
            });
            let w: Vec<DVector<f64>> = (0..q)
                .map(|_| DVector::from_fn(d, |_, _| 0.6 * rng.normal()))
                .collect();
            let flat: Vec<f64> = w.iter().flat_map(|v| v.iter().copied()).collect();
            let phi_k = &phi * &gain;
            for g in [0.0, 0.3, 1.0] {
                let want = dense_dc_gain(&phi, &gain, &w, g);
                let got = dc_gain(&phi_row, phi_k.as_slice(), gain[0], &flat, g);
                if want.abs() < 1e6 {
                    assert!(
                        (got - want).abs() <= 1e-8 * (1.0 + want.abs()),
                        "case {case}: {got} vs {want}"
                    );
                }
            }
            let limit = dc_limit(&phi_row, phi_k.as_slice(), gain[0], &flat);
            if limit.is_finite() {
                limited += 1;
                let at = dc_gain(&phi_row, phi_k.as_slice(), gain[0], &flat, limit);
                assert!(at.abs() < 1e-9, "case {case}: {at} at the limit {limit}");
                let below = dc_gain(&phi_row, phi_k.as_slice(), gain[0], &flat, 0.5 * limit);
                assert!((0.0..=1.0).contains(&below), "case {case}: {below}");
            } else {
                // No limit: every γ ≥ 0 keeps the gain in [0, 1], or γ = 0 is outside already.
                let at_zero = dc_gain(&phi_row, phi_k.as_slice(), gain[0], &flat, 0.0);
                let at_ten = dc_gain(&phi_row, phi_k.as_slice(), gain[0], &flat, 10.0);
                assert!(
                    !(0.0..=1.0).contains(&at_zero) || (0.0..=1.0).contains(&at_ten),
                    "case {case}: {at_zero}, {at_ten}"
                );
            }
        }
        assert!(limited > 300, "{limited}");
    }

    /// The search returns the DC limit itself when the radius allows it, and the radius's
    /// γ when that is smaller.
    #[test]
    fn the_search_takes_the_smaller_of_the_two_limits() {
        assert_eq!(loop_scale_by(0.3, |_| true), 0.3);
        assert_eq!(loop_scale_by(f64::INFINITY, |_| true), 1.0);
        let gamma = loop_scale_by(0.8, |g| g <= 0.5);
        assert!((gamma - 0.5).abs() < 1e-8 && gamma <= 0.5, "{gamma}");
        let gamma = loop_scale_by(0.2, |g| g <= 0.5);
        assert_eq!(gamma, 0.2);
        assert_eq!(loop_scale_by(0.2, |_| false), 0.0);
    }
}
