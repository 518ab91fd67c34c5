//! The fast path of the four filters: the same recursions as the dense
//! forms of [`super`] (which stay as their oracle, compared in the tests), on nalgebra's
//! fixed-size matrices (`SMatrix<f64, N, N>`, on the stack, no allocation per step) for the
//! state dimensions of gyro models, N ≤ 6.
//!
//! With fixed Q, M and R the covariance recursion does not depend on the data and converges to
//! its steady state; once the predicted covariance repeats to rounding (no element moves by
//! more than 4 ulp of the largest, `settled`), later steps would compute the same gain and
//! covariance again, so they are kept and only the state is updated: from there on each step
//! costs a few multiply-adds. (The dense oracle never freezes; they agree to 1e-13.)

use nalgebra::{RowSVector, SMatrix, SVector};

use super::FilterOutput;

/// The largest state dimension with a fixed-size path.
pub const MAX_DIM: usize = 6;

/// The companion-form filter (classic: `m = 0`; coloured: `m = σ²θ₁ e₁e₁ᵀ`) for `N = p`.
/// Arguments as the dense form builds them: Φ, Q, M, the initial covariance, R.
pub(super) fn companion<const N: usize>(
    z: &[f64],
    phi: &[f64],
    q: &[f64],
    m: &[f64],
    p0: &[f64],
    r: f64,
) -> FilterOutput {
    let phi = SMatrix::<f64, N, N>::from_column_slice(phi);
    let q = SMatrix::<f64, N, N>::from_column_slice(q);
    let m = SMatrix::<f64, N, N>::from_column_slice(m);
    let identity = SMatrix::<f64, N, N>::identity();
    let h = RowSVector::<f64, N>::from_fn(|_, j| if j == 0 { 1.0 } else { 0.0 });
    let m_ht: SVector<f64, N> = m * h.transpose();
    let mut pred_p = SMatrix::<f64, N, N>::from_column_slice(p0);
    let mut pred_x = SVector::<f64, N>::zeros();
    let mut filtered_x = SVector::<f64, N>::zeros();
    let mut filtered_p = pred_p;
    let mut out = FilterOutput::with_capacity(z.len());
    let mut last: Option<(f64, f64, SVector<f64, N>)> = None;
    let mut k = 0;
    // The transient: the full recursion until the covariance settles.
    while k < z.len() {
        let mut steady = false;
        if k > 0 {
            let (e, s, gain) = last.unwrap_or((0.0, 1.0, SVector::zeros()));
            pred_x = phi * filtered_x + m_ht * (e / s);
            let c = (identity - gain * h) * m.transpose();
            let next =
                phi * filtered_p * phi.transpose() + q + phi * c + c.transpose() * phi.transpose()
                    - m_ht * m_ht.transpose() / s;
            steady = settled(&next, &pred_p);
            pred_p = next;
        }
        let e = z[k] - pred_x[0];
        let s = pred_p[(0, 0)] + r;
        let gain: SVector<f64, N> = pred_p.column(0).into_owned() / s;
        filtered_x = pred_x + gain * e;
        let i_kh = identity - gain * h;
        filtered_p = i_kh * pred_p * i_kh.transpose() + gain * gain.transpose() * r;
        out.push(filtered_x[0], e, s, filtered_p[(0, 0)]);
        last = Some((e, s, gain));
        k += 1;
        if steady {
            break;
        }
    }
    // The steady state: gain, S and P(k|k) fixed; only the state moves.
    if let Some((mut e, s, gain)) = last {
        let (variance, correction) = (filtered_p[(0, 0)], m_ht / s);
        for &zk in &z[k..] {
            pred_x = phi * filtered_x + correction * e;
            e = zk - pred_x[0];
            filtered_x = pred_x + gain * e;
            out.push(filtered_x[0], e, s, variance);
        }
    }
    out
}

/// The exact filter on Harvey's form (transition `t`, `Q = σ² R Rᵀ`) for `N` = its dimension,
/// with the log-likelihood.
pub(super) fn exact<const N: usize>(
    z: &[f64],
    t: &[f64],
    q: &[f64],
    p0: &[f64],
    r: f64,
) -> FilterOutput {
    let t = SMatrix::<f64, N, N>::from_column_slice(t);
    let q = SMatrix::<f64, N, N>::from_column_slice(q);
    let identity = SMatrix::<f64, N, N>::identity();
    let h = RowSVector::<f64, N>::from_fn(|_, j| if j == 0 { 1.0 } else { 0.0 });
    let mut a = SVector::<f64, N>::zeros();
    let mut p = SMatrix::<f64, N, N>::from_column_slice(p0);
    let mut filtered_p = p;
    let mut out = FilterOutput::with_capacity(z.len());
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
    out
}

/// Whether two successive covariances agree to rounding: every element within 4 ulp of the
/// largest element.
fn settled<const N: usize>(next: &SMatrix<f64, N, N>, previous: &SMatrix<f64, N, N>) -> bool {
    let scale = previous.amax();
    (next - previous).amax() <= 4.0 * f64::EPSILON * scale
}

/// What the adaptive filter returns besides the output: steps at which Q̂ and the predicted
/// covariance were clipped, or the step at which it diverged.
pub(super) enum AdaptiveEnd {
    /// It ran to the end.
    Done {
        /// Steps with Q̂ clipped.
        q_clipped: usize,
        /// Steps with P(k|k-1) clipped.
        p_clipped: usize,
    },
    /// The estimates stopped being finite at this step.
    Diverged(usize),
}

/// The adaptive filter (eqs. 23, 25, 26 with `M̂ = θ₁/(1+θ₁²) Q̂`), the dense form's recursion on
/// fixed-size matrices. Q̂ changes with the data, so there is no steady state; the PSD repair
/// first tries a Cholesky factorisation (which succeeds on nearly every step) and only when
/// that fails takes the eigen-decomposition of [`super::nearest_psd`].
#[allow(clippy::too_many_arguments)]
pub(super) fn adaptive<const N: usize>(
    z: &[f64],
    phi: &[f64],
    q0: &[f64],
    p0: &[f64],
    r: f64,
    rho: f64,
    ma_share: f64,
) -> (FilterOutput, AdaptiveEnd) {
    let phi = SMatrix::<f64, N, N>::from_column_slice(phi);
    let mut q = SMatrix::<f64, N, N>::from_column_slice(q0);
    let mut m = q * ma_share;
    let identity = SMatrix::<f64, N, N>::identity();
    let h = RowSVector::<f64, N>::from_fn(|_, j| if j == 0 { 1.0 } else { 0.0 });
    let mut pred_p = SMatrix::<f64, N, N>::from_column_slice(p0);
    let mut pred_x = SVector::<f64, N>::zeros();
    let mut filtered_x = SVector::<f64, N>::zeros();
    let mut filtered_p = pred_p;
    let mut out = FilterOutput::with_capacity(z.len());
    let (mut q_clipped, mut p_clipped) = (0, 0);
    let mut last: Option<(f64, f64, SVector<f64, N>)> = None;
    for (k, &zk) in z.iter().enumerate() {
        if k > 0 {
            let (e, s, gain) = last.unwrap_or((0.0, 1.0, SVector::zeros()));
            let m_ht: SVector<f64, N> = m * h.transpose();
            pred_x = phi * filtered_x + m_ht * (e / s);
            let c = (identity - gain * h) * m.transpose();
            pred_p =
                phi * filtered_p * phi.transpose() + q + phi * c + c.transpose() * phi.transpose()
                    - m_ht * m_ht.transpose() / s;
            let (psd, was_clipped) = nearest_psd(&pred_p);
            p_clipped += usize::from(was_clipped);
            pred_p = psd;
        }
        let e = zk - pred_x[0];
        let s = pred_p[(0, 0)] + r;
        let k1 = (k + 1) as f64;
        let alpha = if (rho - 1.0).abs() < 1e-12 {
            k1
        } else {
            (1.0 - rho.powf(k1)) / (1.0 - rho)
        };
        let gain: SVector<f64, N> = pred_p.column(0).into_owned() / (alpha * s);
        let previous_p = filtered_p;
        filtered_x = pred_x + gain * e;
        let i_kh = identity - gain * h;
        filtered_p = i_kh * pred_p * i_kh.transpose() + gain * gain.transpose() * r;
        if !(filtered_x[0].is_finite() && filtered_p[(0, 0)].is_finite()) {
            return (out, AdaptiveEnd::Diverged(k));
        }
        out.push(filtered_x[0], e, s, filtered_p[(0, 0)]);
        if k > 0 {
            let d = 1.0 / k as f64;
            let update =
                gain * gain.transpose() * (e * e) + filtered_p - phi * previous_p * phi.transpose();
            let raw = q * (1.0 - d) + update * d;
            if !raw.iter().all(|v| v.is_finite()) {
                return (out, AdaptiveEnd::Diverged(k));
            }
            let (psd, was_clipped) = nearest_psd(&raw);
            q_clipped += usize::from(was_clipped);
            q = psd;
            m = q * ma_share;
        }
        last = Some((e, s, gain));
    }
    (
        out,
        AdaptiveEnd::Done {
            q_clipped,
            p_clipped,
        },
    )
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
