//! Seeded simulation of ARMA processes, identical on every platform.
//!
//! Normals come from [`crate::random::Rng`], so the same seed gives the same series bit for bit
//! natively and in wasm.
//!
//! The state of the exact state space starts from its stationary distribution `N(0, P₀)` (by the
//! Cholesky factor of `P₀`), so no sample is transient; when `P₀` is singular (a zero
//! coefficient) it starts from zero instead, and a burn-in of [`BURN_IN`] steps is discarded
//! either way.

use nalgebra::DMatrix;

use crate::arma::state_space::ArmaStateSpace;
use crate::arma::ArmaModel;
use crate::error::{Error, Result};
use crate::random::Rng;
use crate::series::try_with_capacity;

/// The most samples one call simulates (8 GB of output; a wasm instance holds at most 4 GB, so
/// there the memory runs out first, which is refused naming the size).
pub const MAX_SAMPLES: usize = 1_000_000_000;

/// Steps discarded before the first returned sample.
pub const BURN_IN: usize = 2000;

/// `n` samples of `model`, seeded.
///
/// ```
/// use gyrokit::arma::{simulate::simulate_arma, ArmaModel};
/// let model = ArmaModel { ar: vec![0.5], ma: vec![0.3], sigma2: 1.0 };
/// let x = simulate_arma(&model, 1000, 42).unwrap();
/// assert_eq!(x, simulate_arma(&model, 1000, 42).unwrap());
/// ```
///
/// # Errors
/// [`crate::Error::InvalidInput`] for a model that is not stationary or has σ² ≤ 0, when the
/// series would overflow f64 (σ² of 1e308); [`crate::Error::InvalidOption`] (`n`) for more than
/// [`MAX_SAMPLES`] samples; [`crate::Error::InvalidInput`] when the memory for n samples is not
/// there (naming the size).
pub fn simulate_arma(model: &ArmaModel, n: usize, seed: u64) -> Result<Vec<f64>> {
    const WHAT: &str = "arma::simulate_arma";
    if n > MAX_SAMPLES {
        return Err(Error::InvalidOption {
            name: "n".into(),
            message: format!("{n} samples asked, at most {MAX_SAMPLES:.0e}"),
        });
    }
    let ss = ArmaStateSpace::new(model)?;
    let dim = ss.dim;
    let mut rng = Rng::new(seed);
    let sigma = ss.sigma2.sqrt();
    let p0 = ss.stationary_covariance()?;
    let mut state = vec![0.0; dim];
    if let Some(chol) = DMatrix::from_row_slice(dim, dim, &p0).cholesky() {
        let z: Vec<f64> = (0..dim).map(|_| rng.normal()).collect();
        let l = chol.l();
        for i in 0..dim {
            state[i] = (0..=i).map(|j| l[(i, j)] * z[j]).sum();
        }
    }
    let mut out = try_with_capacity(n, WHAT, "the simulated series")
        // The size is the caller's `n`: say so (the report's #584, #585, #741 read only a count).
        .map_err(|e| Error::InvalidInput {
            what: WHAT,
            message: format!("{}; take a smaller `n`", e.detail()),
        })?;
    for t in 0..BURN_IN + n {
        if t >= BURN_IN {
            out.push(state[0]);
        }
        // α ← T α + R ε: shift up, add φ α₀ and the new shock.
        let e = sigma * rng.normal();
        let a0 = state[0];
        for i in 0..dim {
            let next = if i + 1 < dim { state[i + 1] } else { 0.0 };
            state[i] = ss.phi[i] * a0 + next + ss.r[i] * e;
        }
    }
    if let Some((i, v)) = out.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(Error::InvalidInput {
            what: WHAT,
            message: format!(
                "values too large for the simulated series: sample {i} is {v} \
                 (sigma2 = {:e}; the values must stay below 1.8e308)",
                model.sigma2
            ),
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moments_of_simulated_series() {
        let model = ArmaModel {
            ar: vec![0.6, -0.3],
            ma: vec![0.4],
            sigma2: 2.0,
        };
        let x = simulate_arma(&model, 200_000, 7).unwrap();
        let p0 = ArmaStateSpace::new(&model)
            .unwrap()
            .stationary_covariance()
            .unwrap();
        let var = x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64;
        assert!((var / p0[0] - 1.0).abs() < 0.02, "{var} vs {}", p0[0]);
        let mean = x.iter().sum::<f64>() / x.len() as f64;
        assert!(mean.abs() < 0.02);
    }
}
