//! The GMWM terms and their Haar wavelet variance in closed form.
//!
//! Units are per sample (Δt = 1/rate), as gmwm's: the rate samples `y_t` are a sum of
//!
//! | term | process | parameter | implied ν²(m) |
//! | --- | --- | --- | --- |
//! | `QN` | `y_t = u_t − u_{t−1}`, `Var u = q2` | `q2` | `3 q2 / (2 m²)` |
//! | `WN` | white, `Var y = σ²` | `sigma2` | `σ² / (2m)` |
//! | `RW` | `y_t = y_{t−1} + w_t`, `Var w = γ²` | `gamma2` | `γ² (2m² + 1) / (12 m)` |
//! | `DR` | `y_t = ω t` | `omega` (ω², fitted) | `ω² m² / 4` |
//! | `GM` | `y_t = φ y_{t−1} + e_t`, `Var e = σ²`, `φ = e^{−β}` | `phi`, `sigma2` | see below |
//!
//! where m = 2^(j−1) is the half-width of the level-j Haar filter (τ_j = m Δt; gmwm labels the
//! same value by the filter width 2^j = 2m). Each follows from `ν² = Var(Ȳ_b − Ȳ_a)/4`, Ȳ_a, Ȳ_b
//! adjacent means of m samples. For the first-order Gauss–Markov (AR(1)) term,
//! `Var(S_b − S_a) = 2γ₀ [m(1−φ²) − φ(3 − 4φ^m + φ^{2m})]/(1−φ)²` with `γ₀ = σ²/(1−φ²)`, so
//!
//! `ν²(m) = σ² [m(1−φ²) − φ(3 − 4φ^m + φ^{2m})] / (2 m² (1−φ)² (1−φ²))`
//!
//! (the same as gmwm's `ar1_to_wv` with its τ = 2m). Written as it is, the numerator cancels to
//! O((mβ)³) when τc ≫ mΔt (the term then looks like a random walk). It is evaluated as
//! `ν² = σ² [2m(sinh β − β) + R(mβ)] / (4 m² (1 − e^{−β})² sinh β)` with
//! `R(x) = 2x − 3 + 4e^{−x} − e^{−2x}`, both `sinh β − β` and `R` by their series for small
//! arguments: no cancellation at any φ ∈ (0, 1).
//!
//! The two-sided spectral densities (cycles per sample, `∫_{−½}^{½} S = Var`) used for the
//! covariance of the estimates: QN `4 q2 sin²(πf)`, WN `σ²`, RW `γ²/(4 sin²(πf))`, GM
//! `σ²/((1−φ)² + 4φ sin²(πf))`; the drift is deterministic and adds none.
//!
//! Continuous-time coefficients, in the rate unit u: QN `Q = √q2 · Δt` (u·s), WN
//! `N = √(σ² Δt)` (u·√s), RW `K = √(γ²/Δt)` (u/√s), DR `R = ω/Δt` (u/s), GM
//! `σ_b = √(σ²/(1 − φ²))` (u, the stationary standard deviation) and `τc = Δt/β` (s), i.e.
//! `ḃ = −b/τc + w` with `E w(t)w(s) = (2σ_b²/τc) δ(t−s)`.

use serde::{Deserialize, Serialize};

/// A term's type.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub enum TermKind {
    /// Quantization noise.
    #[serde(rename = "QN")]
    Qn,
    /// White noise.
    #[serde(rename = "WN")]
    Wn,
    /// Random walk.
    #[serde(rename = "RW")]
    Rw,
    /// Drift (a rate ramp).
    #[serde(rename = "DR")]
    Dr,
    /// First-order Gauss–Markov (AR(1) with 0 < φ < 1).
    #[serde(rename = "GM")]
    Gm,
}

impl TermKind {
    /// `"QN"`, `"WN"`, `"RW"`, `"DR"` or `"GM"`.
    pub fn name(self) -> &'static str {
        match self {
            TermKind::Qn => "QN",
            TermKind::Wn => "WN",
            TermKind::Rw => "RW",
            TermKind::Dr => "DR",
            TermKind::Gm => "GM",
        }
    }

    /// The term for a name, if it is one of the five.
    pub fn from_name(name: &str) -> Option<Self> {
        Some(match name {
            "QN" => TermKind::Qn,
            "WN" => TermKind::Wn,
            "RW" => TermKind::Rw,
            "DR" => TermKind::Dr,
            "GM" => TermKind::Gm,
            _ => return None,
        })
    }
}

/// `ν²/c` of a linear term at half-width m (c: q2, σ², γ² or ω²). `None` for GM.
pub fn linear_basis(kind: TermKind, m: f64) -> Option<f64> {
    Some(match kind {
        TermKind::Qn => 1.5 / (m * m),
        TermKind::Wn => 0.5 / m,
        TermKind::Rw => (2.0 * m * m + 1.0) / (12.0 * m),
        TermKind::Dr => 0.25 * m * m,
        TermKind::Gm => return None,
    })
}

/// `sinh x − x` without cancellation.
fn sinh_minus_x(x: f64) -> f64 {
    if x < 1.0 {
        // x³/3! + x⁵/5! + …: 12 terms reach 1e-17 relative at x = 1.
        let x2 = x * x;
        let mut term = x * x2 / 6.0;
        let mut sum = term;
        for k in 2..14 {
            let k = k as f64;
            term *= x2 / ((2.0 * k) * (2.0 * k + 1.0));
            sum += term;
        }
        sum
    } else {
        x.sinh() - x
    }
}

/// `R(x) = 2x − 3 + 4e^{−x} − e^{−2x}` (≥ 0) without cancellation.
fn remainder(x: f64) -> f64 {
    if x < 1.0 {
        // −Σ_{k≥3} (−1)^k (2^k − 4) x^k / k!.
        let mut sum = 0.0;
        let mut power = x * x * x / 6.0; // x^k / k!
        let mut two_k = 8.0;
        let mut sign = 1.0; // −(−1)^k for k = 3
        for k in 3..30 {
            sum += sign * (two_k - 4.0) * power;
            power *= x / (k as f64 + 1.0);
            two_k *= 2.0;
            sign = -sign;
        }
        sum
    } else {
        2.0 * x - 3.0 + 4.0 * (-x).exp() - (-2.0 * x).exp()
    }
}

/// `ν²/σ²` of a GM term with `φ = e^{−β}` (β > 0) at half-width m.
pub fn gm_basis(beta: f64, m: f64) -> f64 {
    let one_minus_phi = -(-beta).exp_m1();
    let denominator = 4.0 * m * m * one_minus_phi * one_minus_phi;
    if beta > 30.0 {
        // sinh β overflows far beyond; β/sinh β and R/sinh β vanish below 1e-11.
        let s = beta.sinh();
        return (2.0 * m * (1.0 - beta / s) + remainder(m * beta) / s) / denominator;
    }
    let s = beta.sinh();
    (2.0 * m * sinh_minus_x(beta) + remainder(m * beta)) / (s * denominator)
}

/// The two-sided spectral density of a term per unit parameter at frequency f (cycles per
/// sample), `s2 = sin²(πf)`; zero for the drift.
pub fn spectral_basis(kind: TermKind, beta: f64, s2: f64) -> f64 {
    match kind {
        TermKind::Qn => 4.0 * s2,
        TermKind::Wn => 1.0,
        TermKind::Rw => 0.25 / s2,
        TermKind::Dr => 0.0,
        TermKind::Gm => {
            let phi = (-beta).exp();
            let one_minus_phi = -(-beta).exp_m1();
            1.0 / (one_minus_phi * one_minus_phi + 4.0 * phi * s2)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `ν²` of an AR(1) straight from the autocovariance, O(m²): the oracle.
    fn gm_naive(phi: f64, m: usize) -> f64 {
        let gamma = |h: i64| phi.powi(h.unsigned_abs() as i32) / (1.0 - phi * phi);
        // Var(S_b − S_a) = Σ_{i,k} c_i c_k γ(i − k), c = (−1)×m then (+1)×m.
        let c = |i: usize| if i < m { -1.0 } else { 1.0 };
        let mut v = 0.0;
        for i in 0..2 * m {
            for k in 0..2 * m {
                v += c(i) * c(k) * gamma(i as i64 - k as i64);
            }
        }
        v / (4.0 * (m * m) as f64)
    }

    #[test]
    fn gm_closed_form_equals_the_double_sum() {
        for phi in [0.01, 0.3, 0.9, 0.99, 0.999] {
            let beta = -f64::ln(phi);
            for m in [1usize, 2, 3, 8, 64] {
                let want = gm_naive(phi, m);
                let got = gm_basis(beta, m as f64);
                assert!(
                    (got - want).abs() <= 1e-9 * want,
                    "φ={phi} m={m}: {got} vs {want}"
                );
            }
        }
    }

    #[test]
    fn gm_limits_are_white_noise_and_random_walk() {
        // φ → 0: white noise of variance σ²; φ → 1: a random walk of increment variance σ².
        for m in [1.0, 4.0, 1024.0] {
            let white = gm_basis(60.0, m);
            assert!((white / (0.5 / m) - 1.0).abs() < 1e-12, "{white}");
            let walk = gm_basis(1e-12, m);
            let rw = linear_basis(TermKind::Rw, m).unwrap_or(0.0);
            assert!((walk / rw - 1.0).abs() < 1e-6, "m={m}: {walk} vs {rw}");
        }
        // Smooth through the series switch at mβ = 1 and β = 1.
        for (beta, m) in [(1.0 - 1e-9, 1.0), (0.5 - 1e-9, 2.0)] {
            let a = gm_basis(beta, m);
            let b = gm_basis(beta + 2e-9, m);
            assert!((a - b).abs() < 1e-8 * a, "{a} vs {b}");
        }
    }
}
