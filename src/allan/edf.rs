//! Equivalent degrees of freedom of Allan-type variances: Greenhall's algorithm (C. A. Greenhall
//! and W. J. Riley, "Uncertainty of stability variances based on finite differences", PTTI 2003;
//! allantools' `edf_greenhall`).
//!
//! For a power-law noise `S_y(f) ∝ f^α`, a variance of difference order d (1 first difference,
//! 2 Allan, 3 Hadamard), averaging factor m, N phase points, filter factor F (m, or 1 for the
//! modified variances) and stride factor S (m overlapping, 1 not): with `L = m/F + m d`,
//! `M = 1 + ⌊S (N - L)/m⌋`, `J = min(M, (d+1) S)`,
//! `1/edf = Σ(J) / (s_z(0)² M)`, `Σ(J) = s_z(0)² + (1 - J/M) s_z(J/S)² + 2 Σ_{j<J} (1 - j/M) s_z(j/S)²`,
//! where `s_z` is the d-fold second difference of `s_x`, itself of the kernel
//! `s_w(t) = -|t|, t² ln|t|, |t|³, t⁴ ln|t|, |t|⁵, …` for α = 2, 1, 0, −1, −2, …
//! Past J = 100 the asymptotic forms of Greenhall's tables 1–3 are used, as the paper gives.

use crate::error::{Error, Result};

const J_MAX: f64 = 100.0;

/// Greenhall's EDF for noise exponent `alpha` (2 … −4), difference order `d` (1, 2, 3),
/// averaging factor `m`, `n` phase points.
///
/// # Errors
/// [`Error::InvalidInput`] when `alpha + 2d ≤ 1` (the variance does not converge for that noise)
/// or the case is one Greenhall leaves open (white phase noise with too short a record).
pub fn edf_greenhall(
    alpha: i32,
    d: u32,
    m: f64,
    n: f64,
    overlapping: bool,
    modified: bool,
) -> Result<f64> {
    let invalid = |message: String| Error::InvalidInput {
        what: "allan::edf_greenhall",
        message,
    };
    if !(1..=3).contains(&d) || !(-4..=2).contains(&alpha) || alpha + 2 * d as i32 <= 1 {
        return Err(invalid(format!(
            "Greenhall's algorithm needs -4 ≤ α ≤ 2, d in 1..3 and α + 2d > 1, got α = {alpha}, d = {d}"
        )));
    }
    let df = f64::from(d);
    let f = if modified { 1.0 } else { m.trunc() };
    let s = if overlapping { m.trunc() } else { 1.0 };
    let l = m / f + m * df;
    let big_m = 1.0 + (s * (n - l) / m).floor();
    if big_m < 1.0 {
        return Err(invalid(format!(
            "{n} phase points are too few for averaging factor {m} (filter length {l})"
        )));
    }
    let j = big_m.min((df + 1.0) * s);
    let r = big_m / s;
    let sum = |j: f64, big_m: f64, s: f64, f: f64, alpha: i32| basic_sum(j, big_m, s, f, alpha, d);
    let sz0 = |f: f64, alpha: i32| sz(0.0, f, alpha, d);
    let inv = if modified {
        if j <= J_MAX {
            sum(j, big_m, s, 1.0, alpha) / (sz0(1.0, alpha).powi(2) * big_m)
        } else if r > df + 1.0 {
            let (a0, a1) = table1(alpha, d)
                .ok_or_else(|| invalid(format!("no table-1 entry for α = {alpha}, d = {d}")))?;
            (a0 - a1 / r) / r
        } else {
            let m_prime = J_MAX / r;
            sum(J_MAX, J_MAX, m_prime, 1.0, alpha) / (sz0(f, alpha).powi(2) * J_MAX)
        }
    } else if alpha <= 0 {
        if j <= J_MAX {
            let m_prime = if m * (df + 1.0) <= J_MAX {
                m
            } else {
                f64::INFINITY
            };
            sum(j, big_m, s, m_prime, alpha) / (sz0(m_prime, alpha).powi(2) * big_m)
        } else if r > df + 1.0 {
            let (a0, a1) = table2(alpha, d)
                .ok_or_else(|| invalid(format!("no table-2 entry for α = {alpha}, d = {d}")))?;
            (a0 - a1 / r) / r
        } else {
            let m_prime = J_MAX / r;
            sum(J_MAX, J_MAX, m_prime, f64::INFINITY, alpha)
                / (sz0(f64::INFINITY, alpha).powi(2) * J_MAX)
        }
    } else if alpha == 1 {
        let (b0, b1) = [(6.0, 4.0), (15.23, 12.0), (47.8, 40.0)][d as usize - 1];
        if j <= J_MAX {
            sum(j, big_m, s, m, 1) / (sz0(m, 1).powi(2) * big_m)
        } else if r > df + 1.0 {
            let (a0, a1) = table2(1, d).ok_or_else(|| invalid("no table-2 entry".into()))?;
            (a0 - a1 / r) / ((b0 + b1 * m.ln()).powi(2) * r)
        } else {
            let m_prime = J_MAX / r;
            sum(J_MAX, J_MAX, m_prime, m_prime, 1) / ((b0 + b1 * m.ln()).powi(2) * J_MAX)
        }
    } else {
        // α = 2, unmodified.
        if r.ceil() <= df {
            return Err(invalid(format!(
                "white phase noise needs more than {d} non-overlapping differences, have {r}"
            )));
        }
        let a0 = binomial(4 * d, 2 * d) / binomial(2 * d, d).powi(2);
        let a1 = df / 2.0;
        (a0 - a1 / r) / big_m
    };
    Ok(1.0 / inv)
}

fn basic_sum(j: f64, big_m: f64, s: f64, f: f64, alpha: i32, d: u32) -> f64 {
    let term = |t: f64| sz(t, f, alpha, d).powi(2);
    let mut sum = term(0.0) + (1.0 - j / big_m) * term(j / s);
    for k in 1..j as usize {
        let k = k as f64;
        sum += 2.0 * (1.0 - k / big_m) * term(k / s);
    }
    sum
}

/// The d-fold second difference of `s_x` at unit spacing.
fn sz(t: f64, f: f64, alpha: i32, d: u32) -> f64 {
    let x = |u: f64| sx(u, f, alpha);
    match d {
        1 => 2.0 * x(t) - x(t - 1.0) - x(t + 1.0),
        2 => 6.0 * x(t) - 4.0 * x(t - 1.0) - 4.0 * x(t + 1.0) + x(t - 2.0) + x(t + 2.0),
        _ => {
            20.0 * x(t) - 15.0 * x(t - 1.0) - 15.0 * x(t + 1.0)
                + 6.0 * x(t - 2.0)
                + 6.0 * x(t + 2.0)
                - x(t - 3.0)
                - x(t + 3.0)
        }
    }
}

/// `s_x`: the second difference of `s_w` at spacing 1/F, times F²; `s_w(·, α+2)` for F = ∞.
fn sx(t: f64, f: f64, alpha: i32) -> f64 {
    if f.is_infinite() {
        return sw(t, alpha + 2);
    }
    f * f * (2.0 * sw(t, alpha) - sw(t - 1.0 / f, alpha) - sw(t + 1.0 / f, alpha))
}

/// Greenhall's kernel for noise exponent α.
fn sw(t: f64, alpha: i32) -> f64 {
    let log_term = |p: i32| {
        if t == 0.0 {
            0.0
        } else {
            t.powi(p) * t.abs().ln()
        }
    };
    match alpha {
        2 => -t.abs(),
        1 => log_term(2),
        0 => t.abs().powi(3),
        -1 => log_term(4),
        -2 => t.abs().powi(5),
        -3 => log_term(6),
        _ => t.abs().powi(7),
    }
}

fn binomial(n: u32, k: u32) -> f64 {
    (1..=k).fold(1.0, |acc, i| acc * f64::from(n - k + i) / f64::from(i))
}

/// Greenhall's table 1 (modified variances), rows α = 2 … −4, columns d = 1 … 3.
fn table1(alpha: i32, d: u32) -> Option<(f64, f64)> {
    const T: [[(f64, f64); 3]; 7] = [
        [
            (2.0 / 3.0, 1.0 / 3.0),
            (7.0 / 9.0, 1.0 / 2.0),
            (22.0 / 25.0, 2.0 / 3.0),
        ],
        [(0.840, 0.345), (0.997, 0.616), (1.141, 0.843)],
        [(1.079, 0.368), (1.033, 0.607), (1.184, 0.848)],
        [(-1.0, -1.0), (1.048, 0.534), (1.180, 0.816)],
        [(-1.0, -1.0), (1.302, 0.535), (1.175, 0.777)],
        [(-1.0, -1.0), (-1.0, -1.0), (1.194, 0.703)],
        [(-1.0, -1.0), (-1.0, -1.0), (1.489, 0.702)],
    ];
    let entry = T[(2 - alpha) as usize][d as usize - 1];
    (entry.0 > 0.0).then_some(entry)
}

/// Greenhall's table 2 (unmodified variances), rows α = 2 … −3, columns d = 1 … 3. The α = −4
/// row is kept but not used: allantools, the reference, refuses it, and so does gyrokit.
fn table2(alpha: i32, d: u32) -> Option<(f64, f64)> {
    if alpha < -3 {
        return None;
    }
    const T: [[(f64, f64); 3]; 7] = [
        [
            (3.0 / 2.0, 1.0 / 2.0),
            (35.0 / 18.0, 1.0),
            (231.0 / 100.0, 3.0 / 2.0),
        ],
        [(78.6, 25.2), (790.0, 410.0), (9950.0, 6520.0)],
        [
            (2.0 / 3.0, 1.0 / 6.0),
            (2.0 / 3.0, 1.0 / 3.0),
            (7.0 / 9.0, 1.0 / 2.0),
        ],
        [(-1.0, -1.0), (0.852, 0.375), (0.997, 0.617)],
        [(-1.0, -1.0), (1.079, 0.368), (1.033, 0.607)],
        [(-1.0, -1.0), (-1.0, -1.0), (1.053, 0.553)],
        [(-1.0, -1.0), (-1.0, -1.0), (1.302, 0.535)],
    ];
    let entry = T[(2 - alpha) as usize][d as usize - 1];
    (entry.0 > 0.0).then_some(entry)
}
