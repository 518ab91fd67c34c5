//! The fast path of the four filters: the same recursions as the dense
//! forms of [`super`] and [`super::companion`] (which stay as their oracle, compared in the
//! tests), on nalgebra's fixed-size matrices (`SMatrix<f64, N, N>`, on the stack, no
//! allocation per step) for the state dimensions of gyro models, N ≤ 6. One dispatch on the
//! dimension per filter family ([`companion`], [`exact`]); larger states take the dense forms.
//!
//! With fixed Q, M and R the covariance recursion does not depend on the data and converges to
//! its steady state; once the predicted covariance and the cross-covariances `G^{(l)}` with the
//! coming noise repeat to rounding (no element moves by more than 4 ulp of the largest,
//! `settled`) for q + 1 steps in a row, later steps would compute the same gain and covariance
//! again, so they are kept and only the state is updated: from there on each step costs a few
//! multiply-adds. (The dense oracle never freezes; they agree to 1e-13.) The adaptive filter's
//! Q̂ changes with the data, so it has no steady state and runs the full recursion throughout;
//! its PSD repair first tries a Cholesky factorisation (which succeeds on nearly every step) and
//! only when that fails takes the eigen-decomposition of the dense form.

use std::collections::VecDeque;

use nalgebra::{DMatrix, DVector, RowSVector, SMatrix, SVector};

use super::companion::{self, alpha, Repairs, System};
use super::stability;
use super::{diverged, Divergence, FilterOutput, Guard};
use crate::error::Result;

/// The largest state dimension with a fixed-size path.
pub const MAX_DIM: usize = 6;

/// The companion-form filters of `sys` (classic, coloured, adaptive), fixed-size for
/// `sys.dim ≤ MAX_DIM`, else the dense form.
///
/// # Errors
/// The divergence of the filter.
pub(super) fn companion(z: &[f64], sys: &System, r: f64) -> Result<FilterOutput> {
    match sys.dim {
        1 => companion_n::<1>(z, sys, r),
        2 => companion_n::<2>(z, sys, r),
        3 => companion_n::<3>(z, sys, r),
        4 => companion_n::<4>(z, sys, r),
        5 => companion_n::<5>(z, sys, r),
        6 => companion_n::<6>(z, sys, r),
        _ => companion::dense(z, sys, r),
    }
}

/// The exact filter on Harvey's form (transition `t`, `Q = σ² R Rᵀ`, initial covariance `p0`),
/// fixed-size for dimensions up to `MAX_DIM` (the caller checks).
pub(super) fn exact(
    z: &[f64],
    t: &DMatrix<f64>,
    q: &DMatrix<f64>,
    p0: &DMatrix<f64>,
    r: f64,
) -> Result<FilterOutput> {
    let (t, q, p0) = (t.as_slice(), q.as_slice(), p0.as_slice());
    match p0.len() {
        1 => exact_n::<1>(z, t, q, p0, r),
        4 => exact_n::<2>(z, t, q, p0, r),
        9 => exact_n::<3>(z, t, q, p0, r),
        16 => exact_n::<4>(z, t, q, p0, r),
        25 => exact_n::<5>(z, t, q, p0, r),
        _ => exact_n::<6>(z, t, q, p0, r),
    }
}

/// One past step: innovation, variance, `u^{(l)}`, l = 1…q.
struct Past<const N: usize> {
    e: f64,
    s: f64,
    u: Vec<SVector<f64, N>>,
}

/// The fixed-size matrix of a dense one of the same size.
fn fixed<const N: usize>(a: &DMatrix<f64>) -> SMatrix<f64, N, N> {
    SMatrix::<f64, N, N>::from_column_slice(a.as_slice())
}

/// The companion recursion of [`companion::dense`] on `N × N` matrices: the transient, then
/// (fixed Q, M) the steady state.
fn companion_n<const N: usize>(z: &[f64], sys: &System, r: f64) -> Result<FilterOutput> {
    let lags = sys.shares.len();
    let adaptive = sys.adaptive();
    let phi = fixed::<N>(&sys.phi);
    let mut q = fixed::<N>(&sys.q0);
    let identity = SMatrix::<f64, N, N>::identity();
    let h = RowSVector::<f64, N>::from_fn(|_, j| if j == 0 { 1.0 } else { 0.0 });
    let mut x = SVector::<f64, N>::zeros();
    let mut p = fixed::<N>(&sys.p0);
    let mut f = vec![SMatrix::<f64, N, N>::zeros(); lags];
    let mut g_last = vec![SMatrix::<f64, N, N>::zeros(); lags];
    let mut history: VecDeque<Past<N>> = VecDeque::with_capacity(lags + 1);
    let mut repairs = Repairs::default();
    let mut shrink = 1.0;
    let mut scratch = LoopScratch {
        phi_row: sys.phi.row(0).iter().copied().collect(),
        weights: Vec::new(),
        test: stability::Scratch::default(),
    };
    let mut out = FilterOutput::with_capacity(z.len())?;
    let (mut pred_last, mut run, mut k) = (p, 0usize, 0usize);
    let mut gain = SVector::<f64, N>::zeros();
    let mut last_s = f64::NAN;
    while k < z.len() {
        let (pred_x, pred_p) = if k == 0 {
            (x, p)
        } else {
            let mut px = phi * x;
            let mut pp = phi * p * phi.transpose() + q;
            if let Some(f1) = f.first() {
                let phi_f = phi * f1;
                pp += phi_f + phi_f.transpose();
            }
            for (j, past) in history.iter().enumerate() {
                let u = past.u[j];
                px += u * (shrink * past.e / past.s);
                pp -= u * u.transpose() / past.s;
            }
            if let Some((_, guard)) = adaptive {
                pp = repair(pp, &q, sys.unpredictable, guard, k, &mut repairs);
            }
            (px, pp)
        };
        let e = z[k] - pred_x[0];
        let s = pred_p[(0, 0)] + r;
        last_s = s;
        let a = adaptive.map_or(1.0, |(rho, _)| alpha(rho, k));
        gain = pred_p.column(0).into_owned() / (a * s);
        let previous_p = p;
        x = pred_x + gain * e;
        let i_kh = identity - gain * h;
        p = i_kh * pred_p * i_kh.transpose() + gain * gain.transpose() * r;
        if !(x[0].is_finite() && p[(0, 0)].is_finite()) {
            return Err(diverged(k, Divergence::of(sys, &repairs, r)));
        }
        out.push(x[0], e, s, p[(0, 0)]);
        if adaptive.is_some() && k > 0 {
            let terms = (gain, e, p, previous_p);
            let Some((psd, clipped)) = sage_husa(&phi, &q, terms, k) else {
                return Err(diverged(k, Divergence::of(sys, &repairs, r)));
            };
            repairs.q_clipped += usize::from(clipped);
            q = psd;
        }
        // Guard::Floor: the innovation variances the noise projection divides by are at least
        // σ̂² + R for the current Q̂ (zero otherwise).
        let s_floor = sys.s_floor(q[(0, 0)], r);
        let mut steady = k > 0 && settled(&pred_p, &pred_last);
        if lags > 0 {
            repairs.s_floored += floor_history(&mut history, s_floor);
            let g = next_cross(sys, &phi, &q, &f, &history, k);
            steady &= g.iter().zip(&g_last).all(|(a, b)| settled(a, b));
            f = g.iter().map(|g| i_kh * g).collect();
            let u = g.iter().map(|g| g.row(0).transpose()).collect();
            repairs.s_floored += usize::from(s < s_floor);
            history.push_front(Past {
                e,
                s: s.max(s_floor),
                u,
            });
            history.truncate(lags);
            g_last = g;
            if s_floor > 0.0 {
                shrink = loop_scale(
                    (sys, &phi),
                    &gain,
                    &history,
                    &mut scratch,
                    &mut repairs.dc_held,
                );
                repairs.loop_shrunk += usize::from(shrink < 1.0);
            }
        }
        if adaptive.is_some() {
            let weights = &mut scratch.weights;
            weights.clear();
            for (j, past) in history.iter().enumerate() {
                weights.extend_from_slice((past.u[j] / past.s).as_slice());
            }
            let phi_k = phi * gain;
            let phi_row = &scratch.phi_row;
            let dc = companion::dc_gain(phi_row, phi_k.as_slice(), gain[0], weights, shrink);
            repairs.add_dc(dc);
        }
        pred_last = pred_p;
        run = if steady { run + 1 } else { 0 };
        k += 1;
        if adaptive.is_none() && run > lags {
            break;
        }
    }
    if k < z.len() {
        let frozen = (gain, last_s, p[(0, 0)]);
        steady_state(&z[k..], (&phi, &history), frozen, &mut x, &mut out);
    }
    out.set_repairs(sys, &repairs);
    Ok(out)
}

/// Eq. (25), `d_k = 1/k`: `Q̂ ← (1-d)Q̂ + d (K e eᵀ Kᵀ + P_{k|k} - Φ P_{k-1|k-1} Φᵀ)`, kept PSD,
/// with whether it was clipped; `None` when it is not finite.
fn sage_husa<const N: usize>(
    phi: &SMatrix<f64, N, N>,
    q: &SMatrix<f64, N, N>,
    (gain, e, p, previous_p): (SVector<f64, N>, f64, SMatrix<f64, N, N>, SMatrix<f64, N, N>),
    k: usize,
) -> Option<(SMatrix<f64, N, N>, bool)> {
    let d = 1.0 / k as f64;
    let update = gain * gain.transpose() * (e * e) + p - phi * previous_p * phi.transpose();
    let raw = q * (1.0 - d) + update * d;
    raw.iter().all(|v| v.is_finite()).then(|| nearest_psd(&raw))
}

/// Raises the past innovation variances below `floor` to it; how many were.
fn floor_history<const N: usize>(history: &mut VecDeque<Past<N>>, floor: f64) -> usize {
    let mut raised = 0;
    for past in history.iter_mut().filter(|past| past.s < floor) {
        past.s = floor;
        raised += 1;
    }
    raised
}

/// [`companion::loop_scale`] for the weights `w_j = u^{(j)}/S` of the next prediction, with the
/// same decisions: each by the Schur–Cohn test of [`stability::within`] on `A`'s characteristic
/// polynomial, and by the eigenvalues of the dense `A` only where that test leaves it (a radius
/// within its margin of the bound), with γ at most the DC gain's [`companion::dc_limit`]
/// (counted in `dc_held` when it is below 1). On most steps this is one test at γ = 1.
fn loop_scale<const N: usize>(
    (sys, phi): (&System, &SMatrix<f64, N, N>),
    gain: &SVector<f64, N>,
    history: &VecDeque<Past<N>>,
    scratch: &mut LoopScratch,
    dc_held: &mut usize,
) -> f64 {
    let LoopScratch {
        phi_row,
        weights,
        test,
    } = scratch;
    weights.clear();
    for (j, past) in history.iter().enumerate() {
        weights.extend_from_slice((past.u[j] / past.s).as_slice());
    }
    if weights.is_empty() {
        return 1.0;
    }
    let phi_k = phi * gain;
    let mut dense: Option<(DVector<f64>, Vec<DVector<f64>>)> = None;
    let bound = sys.loop_bound;
    let limit = companion::dc_limit(phi_row, phi_k.as_slice(), gain[0], weights);
    *dc_held += usize::from(limit < 1.0);
    stability::loop_scale(
        phi_row,
        phi_k.as_slice(),
        weights,
        (bound, limit),
        test,
        |gamma| {
            let (dense_gain, dense_weights) = dense.get_or_insert_with(|| {
                let w = weights.chunks_exact(N).map(DVector::from_column_slice);
                (DVector::from_column_slice(gain.as_slice()), w.collect())
            });
            companion::closed_loop_radius(&sys.phi, dense_gain, dense_weights, gamma) <= bound
        },
    )
}

/// What [`loop_scale`] reuses from step to step: Φ's first row, the weights (one after the
/// other) and the test's buffers.
struct LoopScratch {
    phi_row: Vec<f64>,
    weights: Vec<f64>,
    test: stability::Scratch,
}

/// The steady state of a fixed companion filter: gain, S, P(k|k) and the noise projection's
/// weights `u^{(j)}/S` fixed; only the state and the last q innovations move.
fn steady_state<const N: usize>(
    z: &[f64],
    (phi, history): (&SMatrix<f64, N, N>, &VecDeque<Past<N>>),
    (gain, s, variance): (SVector<f64, N>, f64, f64),
    x: &mut SVector<f64, N>,
    out: &mut FilterOutput,
) {
    let weights: Vec<SVector<f64, N>> = history
        .iter()
        .enumerate()
        .map(|(j, past)| past.u[j] / past.s)
        .collect();
    let mut innovations: VecDeque<f64> = history.iter().map(|past| past.e).collect();
    for &zk in z {
        let mut pred_x = phi * *x;
        for (w, e) in weights.iter().zip(&innovations) {
            pred_x += w * *e;
        }
        let e = zk - pred_x[0];
        *x = pred_x + gain * e;
        out.push(x[0], e, s, variance);
        if !innovations.is_empty() {
            innovations.pop_back();
            innovations.push_front(e);
        }
    }
}

/// `G_k^{(l)}`, l = 1…q, as [`companion`]'s dense form computes them.
fn next_cross<const N: usize>(
    sys: &System,
    phi: &SMatrix<f64, N, N>,
    q: &SMatrix<f64, N, N>,
    f: &[SMatrix<f64, N, N>],
    history: &VecDeque<Past<N>>,
    k: usize,
) -> Vec<SMatrix<f64, N, N>> {
    let lags = sys.shares.len();
    if k == 0 {
        return sys.g0.iter().map(fixed::<N>).collect();
    }
    (1..=lags)
        .map(|l| {
            let mut g = q.transpose() * sys.shares[l - 1];
            if let Some(next) = f.get(l) {
                g += phi * next;
            }
            for j in 1..=lags - l {
                if let Some(past) = history.get(j - 1) {
                    g -= past.u[j - 1] * past.u[l + j - 1].transpose() / past.s;
                }
            }
            g
        })
        .collect()
}
/// The adaptive filter's repairs of the predicted covariance, as the dense form's.
fn repair<const N: usize>(
    pp: SMatrix<f64, N, N>,
    q: &SMatrix<f64, N, N>,
    unpredictable: f64,
    guard: Guard,
    k: usize,
    repairs: &mut Repairs,
) -> SMatrix<f64, N, N> {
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

/// The exact filter on Harvey's form (transition `t`, `Q = σ² R Rᵀ`) for `N` = its dimension,
/// with the log-likelihood.
fn exact_n<const N: usize>(
    z: &[f64],
    t: &[f64],
    q: &[f64],
    p0: &[f64],
    r: f64,
) -> Result<FilterOutput> {
    let t = SMatrix::<f64, N, N>::from_column_slice(t);
    let q = SMatrix::<f64, N, N>::from_column_slice(q);
    let identity = SMatrix::<f64, N, N>::identity();
    let h = RowSVector::<f64, N>::from_fn(|_, j| if j == 0 { 1.0 } else { 0.0 });
    let mut a = SVector::<f64, N>::zeros();
    let mut p = SMatrix::<f64, N, N>::from_column_slice(p0);
    let mut filtered_p = p;
    let mut out = FilterOutput::with_capacity(z.len())?;
    let mut sum = 0.0;
    let mut k = 0;
    // The transient: the full recursion until the covariance settles.
    while k < z.len() {
        let e = z[k] - a[0];
        let s = p[(0, 0)] + r;
        let gain: SVector<f64, N> = p.column(0).into_owned() / s;
        let filtered = a + gain * e;
        let i_kh = identity - gain * h;
        filtered_p = i_kh * p * i_kh.transpose() + gain * gain.transpose() * r;
        out.push(filtered[0], e, s, filtered_p[(0, 0)]);
        sum += s.ln() + e * e / s;
        a = t * filtered;
        let next = t * filtered_p * t.transpose() + q;
        let steady = settled(&next, &p);
        p = next;
        k += 1;
        if steady {
            break;
        }
    }
    // The steady state: gain, S and P(k|k) fixed; only the state moves.
    let s = p[(0, 0)] + r;
    let gain: SVector<f64, N> = p.column(0).into_owned() / s;
    let (variance, log_s) = (filtered_p[(0, 0)], s.ln());
    let mut squares = 0.0;
    for &zk in &z[k..] {
        let e = zk - a[0];
        let filtered = a + gain * e;
        out.push(filtered[0], e, s, variance);
        squares += e * e;
        a = t * filtered;
    }
    sum += (z.len() - k) as f64 * log_s + squares / s;
    out.log_likelihood = Some(-0.5 * (z.len() as f64 * (2.0 * std::f64::consts::PI).ln() + sum));
    Ok(out)
}

/// Whether two successive covariances agree to rounding: every element within 4 ulp of the
/// largest element.
fn settled<const N: usize>(next: &SMatrix<f64, N, N>, previous: &SMatrix<f64, N, N>) -> bool {
    let scale = previous.amax();
    (next - previous).amax() <= 4.0 * f64::EPSILON * scale
}

/// The symmetric part of `a`, and, unless it has a Cholesky factor (so no negative eigenvalue),
/// the dense [`super::nearest_psd`] of it; with whether anything was clipped.
fn nearest_psd<const N: usize>(a: &SMatrix<f64, N, N>) -> (SMatrix<f64, N, N>, bool) {
    let symmetric = (a + a.transpose()) * 0.5;
    if symmetric.cholesky().is_some() {
        return (symmetric, false);
    }
    let dense = nalgebra::DMatrix::from_column_slice(N, N, symmetric.as_slice());
    let (psd, clipped) = super::nearest_psd(&dense);
    (
        SMatrix::<f64, N, N>::from_column_slice(psd.as_slice()),
        clipped,
    )
}
