//! The paper's long-AR residual method (Hannan–Rissanen), eqs. (2)–(4).
//!
//! 1. A long AR(m) is fitted (eq. 2): by Yule–Walker on the demeaned series (statsmodels'
//!    `hannan_rissanen`, always stationary) or by least squares (the paper's wording).
//! 2. Its residuals `ε̂(k) = x(k) - Σ_{i≤m} a_i x(k-i)`, k ≥ m, estimate the driving noise (eq. 3).
//! 3. `x(k)` is regressed on `x(k-1..k-p)` and `ε̂(k-1..k-q)` for k ≥ m + q, without a constant
//!    (eq. 4), by batch least squares, or by recursive least squares started exactly from the
//!    batch fit of its first rows (then both end at the same estimate). `σ² = SSR/(n_obs - p - q)`.
//!
//! With `q = 0` the method is the AR(p) least-squares fit; with `p = q = 0`, `σ²` is the
//! variance of x. Matches statsmodels `hannan_rissanen(x, ar_order=p, ma_order=q,
//! initial_ar_order=m, unbiased=False, demean=False)`.

use nalgebra::{DMatrix, DVector};

use crate::arma::{ArmaFit, ArmaSpec, LongArMethod, Method};
use crate::error::{Error, Result};
use crate::series::dot;
use crate::stats::{yule_walker, LeastSquares};

/// Fits `spec` (its method `HannanRissanen` or `Rls`) to `x`, already checked and centred.
///
/// # Errors
/// [`Error::InvalidInput`] when a regression is singular.
pub fn fit(x: &[f64], spec: &ArmaSpec) -> Result<ArmaFit> {
    let (p, q) = (spec.p, spec.q);
    let n = x.len();
    if p == 0 && q == 0 {
        let m = crate::series::mean(x);
        let sigma2 = x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / n as f64;
        return Ok(result(
            Vec::new(),
            Vec::new(),
            sigma2,
            x.to_vec(),
            spec.method,
        ));
    }
    // The residuals ε̂ of the long AR, indexed from `start`: ε̂[t - start] for t ≥ start.
    let (start, eps) = if q == 0 {
        (0, Vec::new())
    } else {
        let m = spec.long_ar_order_for(n);
        let a = match spec.long_ar_method {
            LongArMethod::YuleWalker => yule_walker(x, m)?.phi,
            LongArMethod::Ols => {
                let mut ls = LeastSquares::new(m);
                for t in m..n {
                    let row: Vec<f64> = (1..=m).map(|i| x[t - i]).collect();
                    ls.push(&row, x[t]);
                }
                ls.finish()?.fit().coefficients
            }
        };
        // Σ_i a_i x(t-i) as a dot product of the window x(t-m..t) with a reversed.
        let reversed: Vec<f64> = a.iter().rev().copied().collect();
        let eps = (m..n)
            .map(|t| x[t] - dot(&reversed, &x[t - m..t]))
            .collect();
        (m, eps)
    };
    // x(t-1..t-p) and ε̂(t-1..t-q) must both exist: t ≥ p and t ≥ start + q (the MLE's start
    // values come here with any long-AR order, so `start + q < p` happens).
    let first = if q == 0 { p } else { (start + q).max(p) };
    if n <= first.saturating_add(p + q) {
        return Err(Error::InvalidInput {
            what: "arma::fit",
            message: format!(
                "x has {n} values, too few for ARMA({p}, {q}) after a long AR of order {start}"
            ),
        });
    }
    // The regressors of x(t): x(t-1..t-p), then ε̂(t-1..t-q).
    let row = |t: usize, h: &mut [f64]| {
        for i in 0..p {
            h[i] = x[t - 1 - i];
        }
        for j in 0..q {
            h[p + j] = eps[t - 1 - j - start];
        }
    };
    let k = p + q;
    let mut h = vec![0.0; k];
    let beta = match spec.method {
        Method::Rls => recursive_least_squares(first..n, k, &row, x)?,
        _ => {
            let mut ls = LeastSquares::new(k);
            for (t, &y) in x.iter().enumerate().skip(first) {
                row(t, &mut h);
                ls.push(&h, y);
            }
            ls.finish()?.fit().coefficients
        }
    };
    let residuals: Vec<f64> = (first..n)
        .map(|t| {
            row(t, &mut h);
            x[t] - dot(&h, &beta)
        })
        .collect();
    let sigma2 = residuals.iter().map(|e| e * e).sum::<f64>() / (residuals.len() - k) as f64;
    Ok(result(
        beta[..p].to_vec(),
        beta[p..].to_vec(),
        sigma2,
        residuals,
        spec.method,
    ))
}

fn result(ar: Vec<f64>, ma: Vec<f64>, sigma2: f64, residuals: Vec<f64>, method: Method) -> ArmaFit {
    ArmaFit {
        ar,
        ma,
        sigma2,
        log_likelihood: f64::NAN,
        aic: f64::NAN,
        bic: f64::NAN,
        std_errors: None,
        std_errors_note: Some(format!("'{}' gives no standard errors", method.name())),
        mean: None,
        mean_std_error: None,
        residuals,
        converged: true,
        message: None,
        method,
    }
}

/// Recursive least squares over rows `h(t)`, `y = x[t]`: the first `2k` rows are fitted in a
/// batch (`θ = (HᵀH)⁻¹Hᵀy`, `P = (HᵀH)⁻¹`), then each row updates
/// `g = P h / (1 + hᵀ P h)`, `θ ← θ + g (y - hᵀθ)`, `P ← P - g hᵀ P` (kept symmetric).
/// Started so, the recursion is exact: it ends at the batch estimate of all rows.
fn recursive_least_squares(
    rows: std::ops::Range<usize>,
    k: usize,
    row: &dyn Fn(usize, &mut [f64]),
    x: &[f64],
) -> Result<Vec<f64>> {
    let init = (2 * k).min(rows.len());
    let mut h = vec![0.0; k];
    let h0 = DMatrix::from_fn(init, k, |i, j| {
        row(rows.start + i, &mut h);
        h[j]
    });
    let y0 = DVector::from_fn(init, |i, _| x[rows.start + i]);
    let gram = h0.transpose() * &h0;
    let mut p = gram.try_inverse().ok_or_else(|| Error::InvalidInput {
        what: "arma::hannan_rissanen",
        message: "recursive least squares: the first rows are singular; x may be too regular"
            .into(),
    })?;
    let mut theta = &p * (h0.transpose() * y0);
    for (t, &y) in x.iter().enumerate().take(rows.end).skip(rows.start + init) {
        let mut h = DVector::zeros(k);
        row(t, h.as_mut_slice());
        let ph = &p * &h;
        let denominator = 1.0 + h.dot(&ph);
        let g = &ph / denominator;
        let error = y - h.dot(&theta);
        theta += &g * error;
        p -= &g * ph.transpose();
        p = (&p + p.transpose()) * 0.5;
    }
    Ok(theta.iter().copied().collect())
}
