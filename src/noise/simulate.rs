//! Seeded records of GMWM composites (per-sample parameters, as [`super::terms`]), for tests and
//! recovery studies: a sum of independent QN (Gaussian `u_t`, `y_t = u_t − u_{t−1}`), WN, RW
//! (`y_0 = 0`), DR (`y_t = ω t`) and GM terms (stationary start `y_0 ~ N(0, σ²/(1−φ²))`), each
//! drawn from one [`Rng`] in the order given.

use crate::error::{Error, Result};
use crate::noise::terms::{gm_basis, linear_basis, TermKind};
use crate::random::Rng;

/// One term with its per-sample parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Component {
    /// Quantization noise, `Var u = q2`.
    Qn {
        /// q2.
        q2: f64,
    },
    /// White noise of variance σ².
    Wn {
        /// σ².
        sigma2: f64,
    },
    /// Random walk of increment variance γ².
    Rw {
        /// γ².
        gamma2: f64,
    },
    /// Drift ω per sample.
    Dr {
        /// ω.
        omega: f64,
    },
    /// Gauss–Markov / AR(1).
    Gm {
        /// φ in (0, 1).
        phi: f64,
        /// Innovation variance σ².
        sigma2: f64,
    },
}

impl Component {
    /// The term's type.
    pub fn kind(&self) -> TermKind {
        match self {
            Component::Qn { .. } => TermKind::Qn,
            Component::Wn { .. } => TermKind::Wn,
            Component::Rw { .. } => TermKind::Rw,
            Component::Dr { .. } => TermKind::Dr,
            Component::Gm { .. } => TermKind::Gm,
        }
    }

    /// Its wavelet variance at half-width m.
    pub fn wv(&self, m: f64) -> f64 {
        match *self {
            Component::Qn { q2 } => q2 * linear_basis(TermKind::Qn, m).unwrap_or(0.0),
            Component::Wn { sigma2 } => sigma2 * linear_basis(TermKind::Wn, m).unwrap_or(0.0),
            Component::Rw { gamma2 } => gamma2 * linear_basis(TermKind::Rw, m).unwrap_or(0.0),
            Component::Dr { omega } => omega * omega * linear_basis(TermKind::Dr, m).unwrap_or(0.0),
            Component::Gm { phi, sigma2 } => sigma2 * gm_basis(-phi.ln(), m),
        }
    }
}

/// `n` samples of the sum of `components`, seeded.
///
/// # Errors
/// [`Error::InvalidOption`] for n = 0 or above 1e9, a negative or non-finite parameter, or φ
/// outside (0, 1); [`Error::InvalidInput`] when the memory for n samples is not there.
pub fn simulate(components: &[Component], n: usize, seed: u64) -> Result<Vec<f64>> {
    if !(1..=crate::allan::simulate::MAX_SAMPLES).contains(&n) {
        return Err(Error::InvalidOption {
            name: "n".into(),
            message: format!("expected a number of samples from 1 to 1e9, found {n}"),
        });
    }
    let mut rng = Rng::new(seed);
    let mut y = crate::series::try_filled(n, 0.0, "noise::simulate", "the simulated series")?;
    for c in components {
        let bad = |name: &str, v: f64| Error::InvalidOption {
            name: name.into(),
            message: format!(
                "{} term: expected a finite value ≥ 0, found {v}",
                c.kind().name()
            ),
        };
        match *c {
            Component::Qn { q2 } | Component::Wn { sigma2: q2 } | Component::Rw { gamma2: q2 }
                if !(q2 >= 0.0 && q2.is_finite()) =>
            {
                return Err(bad("variance", q2))
            }
            Component::Qn { q2 } => {
                let s = q2.sqrt();
                let mut previous = s * rng.normal();
                for v in y.iter_mut() {
                    let next = s * rng.normal();
                    *v += next - previous;
                    previous = next;
                }
            }
            Component::Wn { sigma2 } => {
                let s = sigma2.sqrt();
                y.iter_mut().for_each(|v| *v += s * rng.normal());
            }
            Component::Rw { gamma2 } => {
                let s = gamma2.sqrt();
                let mut b = 0.0;
                for v in y.iter_mut() {
                    *v += b;
                    b += s * rng.normal();
                }
            }
            Component::Dr { omega } => {
                if !omega.is_finite() {
                    return Err(bad("omega", omega));
                }
                y.iter_mut()
                    .enumerate()
                    .for_each(|(k, v)| *v += omega * k as f64);
            }
            Component::Gm { phi, sigma2 } => {
                if !(phi > 0.0 && phi < 1.0 && sigma2 >= 0.0 && sigma2.is_finite()) {
                    return Err(Error::InvalidOption {
                        name: "phi".into(),
                        message: format!("GM term: expected 0 < φ < 1 and σ² ≥ 0, found φ = {phi}, σ² = {sigma2}"),
                    });
                }
                let s = sigma2.sqrt();
                let mut g = s / (1.0 - phi * phi).sqrt() * rng.normal();
                for v in y.iter_mut() {
                    *v += g;
                    g = phi * g + s * rng.normal();
                }
            }
        }
    }
    Ok(y)
}
