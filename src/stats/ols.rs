//! Ordinary least squares by Householder QR, streamed over row blocks.
//!
//! The R factor of `[X | y]` (K regressors, one response) is accumulated block by block: the
//! current `(K+1)×(K+1)` triangle is stacked on the next rows and factorised again (the R factor
//! of stacked blocks is the R factor of the whole; Golub & Van Loan, *Matrix Computations*, §5.2).
//! Memory is one block, whatever N; the accuracy is that of QR (condition number κ, not κ²).
//! With `R = [[R_xx, z], [0, ρ]]`:
//! - `β = R_xx⁻¹ z`, `SSR = ρ²`, `Cov(β) = σ² R_xx⁻¹ R_xx⁻ᵀ` with `σ² = SSR/(N - K)`;
//! - the regression on the first `c` columns only has `SSR_c = ρ² + Σ_{i=c}^{K-1} z_i²` and the
//!   t-value of its last coefficient is `sign(R_{c-1,c-1}) z_{c-1} / σ_c`: one factorisation
//!   gives every nested fit (what ADF's lag search needs).

use nalgebra::DMatrix;

use crate::error::{Error, Result};

/// Rows buffered before they are folded into the triangle.
const BLOCK_ROWS: usize = 256;

/// Accumulates rows of `[x | y]` into the R factor.
#[derive(Debug, Clone)]
pub(crate) struct LeastSquares {
    k: usize,
    /// Upper-triangular, `min(rows, k+1)` rows of `k+1` columns.
    r: DMatrix<f64>,
    /// Buffered rows, row-major, `k+1` values each.
    block: Vec<f64>,
    rows: usize,
}

impl LeastSquares {
    /// A regression on `k` regressors.
    pub(crate) fn new(k: usize) -> Self {
        LeastSquares {
            k,
            r: DMatrix::zeros(0, k + 1),
            block: Vec::with_capacity(BLOCK_ROWS * (k + 1)),
            rows: 0,
        }
    }

    /// Adds one observation: regressors `x` (length k) and response `y`.
    pub(crate) fn push(&mut self, x: &[f64], y: f64) {
        debug_assert_eq!(x.len(), self.k);
        self.block.extend_from_slice(x);
        self.block.push(y);
        self.rows += 1;
        if self.block.len() >= BLOCK_ROWS * (self.k + 1) {
            self.fold();
        }
    }

    fn fold(&mut self) {
        let width = self.k + 1;
        let new_rows = self.block.len() / width;
        if new_rows == 0 {
            return;
        }
        let top = self.r.nrows();
        let stacked = DMatrix::from_fn(top + new_rows, width, |i, j| {
            if i < top {
                self.r[(i, j)]
            } else {
                self.block[(i - top) * width + j]
            }
        });
        self.r = stacked.qr().r();
        self.block.clear();
    }

    /// Ends the input.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] when there are no more observations than regressors, or the
    /// regressors are collinear.
    pub(crate) fn finish(mut self) -> Result<Triangle> {
        self.fold();
        let k = self.k;
        if self.rows <= k {
            return Err(Error::InvalidInput {
                what: "stats::ols",
                message: format!("{} observations for {k} regressors", self.rows),
            });
        }
        for i in 0..k {
            let column_norm = self.r.view((0, i), (i + 1, 1)).norm();
            if self.r[(i, i)].abs() <= 1e-11 * column_norm || column_norm == 0.0 {
                return Err(Error::InvalidInput {
                    what: "stats::ols",
                    message: format!("regressor {i} is a linear combination of the others"),
                });
            }
        }
        Ok(Triangle {
            k,
            r: self.r,
            nobs: self.rows,
        })
    }
}

/// The R factor of `[X | y]`: every quantity of the fit, and of its nested fits.
#[derive(Debug, Clone)]
pub(crate) struct Triangle {
    k: usize,
    r: DMatrix<f64>,
    nobs: usize,
}

/// Coefficients and their uncertainty.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct OlsFit {
    pub coefficients: Vec<f64>,
    pub std_errors: Vec<f64>,
    pub ssr: f64,
}

impl OlsFit {
    /// `β_i / se(β_i)`.
    pub(crate) fn t_value(&self, i: usize) -> f64 {
        self.coefficients[i] / self.std_errors[i]
    }
}

impl Triangle {
    /// Number of observations.
    pub(crate) fn nobs(&self) -> usize {
        self.nobs
    }

    /// Residual sum of squares of the regression on the first `columns` regressors.
    pub(crate) fn nested_ssr(&self, columns: usize) -> f64 {
        let rho = self.r[(self.k, self.k)];
        rho * rho
            + (columns..self.k)
                .map(|i| self.r[(i, self.k)].powi(2))
                .sum::<f64>()
    }

    /// t-value of the last coefficient of the regression on the first `columns` regressors.
    pub(crate) fn nested_last_t(&self, columns: usize) -> f64 {
        let last = columns - 1;
        let sigma = (self.nested_ssr(columns) / (self.nobs - columns) as f64).sqrt();
        self.r[(last, self.k)] * self.r[(last, last)].signum() / sigma
    }

    /// The full regression.
    pub(crate) fn fit(&self) -> OlsFit {
        let k = self.k;
        let rxx = self.r.view((0, 0), (k, k)).upper_triangle();
        let z = self.r.view((0, k), (k, 1)).clone_owned();
        // `finish` checked the diagonal, so the triangular solves succeed.
        let beta = rxx
            .solve_upper_triangular(&z)
            .unwrap_or_else(|| DMatrix::from_element(k, 1, f64::NAN));
        let inverse = rxx
            .solve_upper_triangular(&DMatrix::identity(k, k))
            .unwrap_or_else(|| DMatrix::from_element(k, k, f64::NAN));
        let ssr = self.nested_ssr(k);
        let sigma2 = ssr / (self.nobs - k) as f64;
        let std_errors = (0..k)
            .map(|i| (sigma2 * inverse.row(i).norm_squared()).sqrt())
            .collect();
        OlsFit {
            coefficients: beta.iter().copied().collect(),
            std_errors,
            ssr,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_an_exact_line_and_nested_fits() {
        // y = 2 + 3 t + e with e = +½ −½ −½ +½ repeating, orthogonal to 1 and t (n divisible by
        // 4), so β = (2, 3) exactly; the nested fit on the constant alone has the SSR of y about
        // its mean.
        let n = 1000;
        let mut ls = LeastSquares::new(2);
        let mut ys = Vec::new();
        for t in 0..n {
            let y = 2.0 + 3.0 * t as f64 + [0.5, -0.5, -0.5, 0.5][t % 4];
            ys.push(y);
            ls.push(&[1.0, t as f64], y);
        }
        let tri = ls.finish().unwrap();
        let fit = tri.fit();
        assert!(
            (fit.coefficients[0] - 2.0).abs() < 1e-9,
            "{:?}",
            fit.coefficients
        );
        assert!((fit.coefficients[1] - 3.0).abs() < 1e-12);
        let mean = ys.iter().sum::<f64>() / n as f64;
        let ss: f64 = ys.iter().map(|y| (y - mean).powi(2)).sum();
        assert!((tri.nested_ssr(1) - ss).abs() < 1e-9 * ss);
        assert!((tri.nested_last_t(2) - fit.t_value(1)).abs() < 1e-9 * fit.t_value(1).abs());
    }

    #[test]
    fn collinear_and_short_inputs_are_errors() {
        let mut ls = LeastSquares::new(2);
        for t in 0..10 {
            ls.push(&[t as f64, 2.0 * t as f64], t as f64);
        }
        assert!(ls.finish().is_err());
        let mut ls = LeastSquares::new(2);
        ls.push(&[1.0, 2.0], 3.0);
        assert!(ls.finish().is_err());
    }
}
