//! Small dense solvers for the GMWM: non-negative least squares (Lawson & Hanson 1974, ch. 23)
//! and a box-clamped Nelder–Mead simplex (Lagarias et al. 1998 coefficients 1, 2, ½, ½).

use nalgebra::{DMatrix, DVector};

/// Least squares on the columns `set` of `a`: the solution on those columns (QR).
fn subset_lstsq(a: &DMatrix<f64>, b: &DVector<f64>, set: &[usize]) -> Vec<f64> {
    let sub = a.select_columns(set);
    let qr = sub.clone().qr();
    let qtb = qr.q().transpose() * b;
    let r = qr.r();
    let k = set.len();
    let mut x = vec![0.0; k];
    for i in (0..k).rev() {
        let mut s = qtb[i];
        for j in i + 1..k {
            s -= r[(i, j)] * x[j];
        }
        let d = r[(i, i)];
        x[i] = if d.abs() > 1e-300 { s / d } else { 0.0 };
    }
    x
}

/// `argmin ‖a x − b‖, x ≥ 0`. The columns should be of comparable norm (the caller scales them).
pub fn nnls(a: &DMatrix<f64>, b: &DVector<f64>) -> Vec<f64> {
    let p = a.ncols();
    let mut x = vec![0.0; p];
    let mut passive = vec![false; p];
    let tol = 1e-12 * (a.norm() * b.norm()).max(1e-300);
    for _outer in 0..3 * p + 3 {
        let residual = b - a * DVector::from_column_slice(&x);
        let gradient = a.transpose() * residual;
        let candidate = (0..p)
            .filter(|&i| !passive[i])
            .max_by(|&i, &j| gradient[i].total_cmp(&gradient[j]));
        match candidate {
            Some(i) if gradient[i] > tol => passive[i] = true,
            _ => break,
        }
        for _inner in 0..3 * p + 3 {
            let set: Vec<usize> = (0..p).filter(|&i| passive[i]).collect();
            let s = subset_lstsq(a, b, &set);
            if s.iter().all(|&v| v > 0.0) {
                for (k, &i) in set.iter().enumerate() {
                    x[i] = s[k];
                }
                break;
            }
            let mut alpha = 1.0f64;
            for (k, &i) in set.iter().enumerate() {
                if s[k] <= 0.0 {
                    let denominator = x[i] - s[k];
                    if denominator > 0.0 {
                        alpha = alpha.min(x[i] / denominator);
                    } else {
                        alpha = 0.0;
                    }
                }
            }
            for (k, &i) in set.iter().enumerate() {
                let before = x[i];
                x[i] += alpha * (s[k] - before);
                if x[i] <= 0.0 || (s[k] <= 0.0 && x[i] <= 1e-12 * before) {
                    x[i] = 0.0;
                    passive[i] = false;
                }
            }
            if set.iter().all(|&i| !passive[i]) {
                break;
            }
        }
    }
    x
}

/// Minimises `f` from `x0` within the box `[lo, hi]` (each coordinate clamped), with an initial
/// simplex of edge `step`, for at most `evaluations` calls. Returns `(x, f(x))`.
pub fn nelder_mead(
    f: &mut dyn FnMut(&[f64]) -> f64,
    x0: &[f64],
    step: f64,
    lo: f64,
    hi: f64,
    evaluations: usize,
) -> (Vec<f64>, f64) {
    let n = x0.len();
    let clamp = |v: Vec<f64>| -> Vec<f64> { v.into_iter().map(|t| t.clamp(lo, hi)).collect() };
    let mut simplex: Vec<(Vec<f64>, f64)> = Vec::with_capacity(n + 1);
    let start = clamp(x0.to_vec());
    let value = f(&start);
    simplex.push((start.clone(), value));
    for i in 0..n {
        let mut v = start.clone();
        v[i] = if v[i] + step <= hi {
            v[i] + step
        } else {
            v[i] - step
        };
        let v = clamp(v);
        let value = f(&v);
        simplex.push((v, value));
    }
    let mut used = n + 1;
    while used < evaluations {
        simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
        let best = simplex[0].1;
        let worst = simplex[n].1;
        if (worst - best).abs() <= 1e-12 * best.abs().max(1e-300) {
            break;
        }
        let centroid: Vec<f64> = (0..n)
            .map(|i| simplex[..n].iter().map(|p| p.0[i]).sum::<f64>() / n as f64)
            .collect();
        let along = |t: f64, w: &[f64]| -> Vec<f64> {
            clamp(
                centroid
                    .iter()
                    .zip(w)
                    .map(|(c, x)| c + t * (x - c))
                    .collect(),
            )
        };
        let worst_point = simplex[n].0.clone();
        let reflected = along(-1.0, &worst_point);
        let fr = f(&reflected);
        used += 1;
        if fr < simplex[0].1 {
            let expanded = along(-2.0, &worst_point);
            let fe = f(&expanded);
            used += 1;
            simplex[n] = if fe < fr {
                (expanded, fe)
            } else {
                (reflected, fr)
            };
        } else if fr < simplex[n - 1].1 {
            simplex[n] = (reflected, fr);
        } else {
            let contracted = if fr < worst {
                along(-0.5, &worst_point)
            } else {
                along(0.5, &worst_point)
            };
            let fc = f(&contracted);
            used += 1;
            if fc < worst.min(fr) {
                simplex[n] = (contracted, fc);
            } else {
                let best_point = simplex[0].0.clone();
                for p in simplex.iter_mut().skip(1) {
                    let shrunk = clamp(
                        best_point
                            .iter()
                            .zip(&p.0)
                            .map(|(b, x)| b + 0.5 * (x - b))
                            .collect(),
                    );
                    let value = f(&shrunk);
                    *p = (shrunk, value);
                }
                used += n;
            }
        }
    }
    simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
    simplex.swap_remove(0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nnls_finds_the_constrained_optimum() {
        // Brute force over supports of a 6×3 problem with a negative unconstrained solution.
        let a = DMatrix::from_row_slice(
            6,
            3,
            &[
                1.0, 0.2, 0.1, 0.8, 0.5, 0.3, 0.5, 0.9, 0.2, 0.3, 0.4, 0.9, 0.1, 0.2, 1.0, 0.0,
                0.1, 0.7,
            ],
        );
        let b = DVector::from_column_slice(&[1.0, 0.5, -0.2, 0.1, 0.9, 0.8]);
        let x = nnls(&a, &b);
        let cost = |x: &[f64]| (&b - &a * DVector::from_column_slice(x)).norm_squared();
        let mut best = f64::INFINITY;
        for mask in 0..8usize {
            let set: Vec<usize> = (0..3).filter(|i| mask >> i & 1 == 1).collect();
            if set.is_empty() {
                best = best.min(cost(&[0.0; 3]));
                continue;
            }
            let s = subset_lstsq(&a, &b, &set);
            if s.iter().all(|&v| v >= 0.0) {
                let mut full = [0.0; 3];
                for (k, &i) in set.iter().enumerate() {
                    full[i] = s[k];
                }
                best = best.min(cost(&full));
            }
        }
        assert!(x.iter().all(|&v| v >= 0.0));
        assert!((cost(&x) - best).abs() < 1e-12, "{} vs {best}", cost(&x));
    }

    #[test]
    fn nelder_mead_finds_a_bowl() {
        let mut f = |x: &[f64]| (x[0] - 1.0).powi(2) + 10.0 * (x[1] + 0.5).powi(2);
        let (x, v) = nelder_mead(&mut f, &[3.0, 3.0], 1.0, -5.0, 5.0, 500);
        assert!(v < 1e-10 && (x[0] - 1.0).abs() < 1e-4, "{x:?}");
    }
}
