//! The covariance of Haar wavelet-variance estimates for a given spectral density.
//!
//! For a Gaussian process with two-sided spectral density S (cycles per sample) and the level
//! filters' squared gains `A_j(f) = sin⁴(π f m_j) / (m_j² sin²(π f))`, the estimates
//! `ν̂²_j = (1/M_j) Σ_t W²_{j,t}` have, for large M (Percival & Walden 2000, §8.3; Parseval on
//! `Cov(W²_j, W²_k) = 2 Cov(W_j, W_k)²`),
//!
//! `ν²_j = 2 ∫_0^½ A_j S df`, `Cov(ν̂²_j, ν̂²_k) ≈ (4 / max(M_j, M_k)) ∫_0^½ A_j A_k S² df`.
//!
//! The integrals run on a grid uniform in ln f from `f_lo = 10⁻³/m_max` to ½ (the part below is a
//! rectangle: the integrands are flat or vanish there for every term), trapezoidal in ln f with
//! `PER_PERIOD` points per period of `sin⁴(π f m)` at `f = K/m`. Above `K/m` the oscillating
//! `sin⁴(π f m)` is replaced by its mean 3/8 (the envelope varies by O(1/K) per period there);
//! where both factors of a product are so replaced, the mean of the product is used:
//! `E sin⁸ = 35/128` for j = k, `E sin⁴x sin⁴2x = 7/64` for neighbours, (3/8)² beyond. With
//! K = 16 the result agrees with brute-force quadrature to well under 1 % (tested), at a cost of
//! about 2 700 grid points for 2^22-sample scales.
//!
//! **A drift adds a cross term.** With a rate ramp `ω t` every coefficient is shifted by the
//! constant `c_j = ω m_j / 2`, so `ν̂²_j = c_j² + 2 c_j W̄_j + (1/M_j) Σ W²` (W the noise part)
//! and `Cov(ν̂²_j, ν̂²_k)` gains `4 c_j c_k Cov(W̄_j, W̄_k) = ω² m_j m_k Cov(W̄_j, W̄_k)` (the
//! third moments vanish for Gaussian W). The sum telescopes: `Σ_t W_{j,t} = (T_j^end·y −
//! T_j^start·y)/(2m_j)`, T a triangle of width 2m_j and area m_j² at each end of the record. For
//! a random walk (γ²) the two ends differ by a walk over M_j samples: `Cov(ΣW_j, ΣW_k) ≈ γ² m_j
//! m_k min(M_j, M_k)/4`, which dominates; for the stationary terms the ends are independent and
//! `Cov(ΣW_j, ΣW_k) = (1/(m_j m_k)) ∫_0^½ cos(2πf(m_j − m_k)) P_j P_k S df`, `P = sin²(πfm)/sin²(πf)`
//! ([`Grid::mean_covariance`]). Without this term the drift's intervals covered its value in
//! 27 of 50 seeds (QN + WN + RW + DR, `coverage_over_50_seeds`).

/// Oscillations resolved exactly below `K/m`.
const K: f64 = 16.0;
/// Grid points per oscillation period at `f = K/m`.
const PER_PERIOD: f64 = 8.0;

/// A frequency grid and the squared gains of the level filters on it.
#[derive(Debug, Clone)]
pub struct Grid {
    /// Frequencies, ascending.
    pub f: Vec<f64>,
    /// `sin²(π f)` at each frequency.
    pub s2: Vec<f64>,
    /// Quadrature weights (df).
    weight: Vec<f64>,
    /// `A_j(f)` per scale (used below `K/m_j`).
    exact: Vec<Vec<f64>>,
    /// `A_j(f)` with sin⁴ replaced by 3/8 (used above `K/m_j`).
    smooth: Vec<Vec<f64>>,
    /// First grid index where scale j is smoothed.
    smooth_from: Vec<usize>,
    /// Number of coefficients M_j.
    count: Vec<f64>,
    /// Half-widths m_j.
    m: Vec<f64>,
}

impl Grid {
    /// The grid for half-widths `m` (ascending) with `count[j]` coefficients each.
    pub fn new(m: &[f64], count: &[f64]) -> Grid {
        let m_max = m.iter().copied().fold(1.0, f64::max);
        let lo = 1e-3 / m_max;
        let step = 1.0 / (K * PER_PERIOD);
        let points = ((0.5f64 / lo).ln() / step).ceil() as usize + 1;
        let step = (0.5f64 / lo).ln() / (points - 1) as f64;
        let f: Vec<f64> = (0..points)
            .map(|i| (lo.ln() + step * i as f64).exp().min(0.5))
            .collect();
        let mut weight: Vec<f64> = f.iter().map(|v| v * step).collect();
        weight[0] = 0.5 * weight[0] + lo; // trapezoid end, plus the rectangle [0, f_lo]
        if let Some(last) = weight.last_mut() {
            *last *= 0.5;
        }
        let s2: Vec<f64> = f
            .iter()
            .map(|v| {
                let s = (std::f64::consts::PI * v).sin();
                s * s
            })
            .collect();
        let mut exact = Vec::with_capacity(m.len());
        let mut smooth = Vec::with_capacity(m.len());
        let mut smooth_from = Vec::with_capacity(m.len());
        for &mj in m {
            smooth_from.push(f.partition_point(|&v| v <= K / mj));
            exact.push(
                f.iter()
                    .zip(&s2)
                    .map(|(&v, &s2)| {
                        let s = (std::f64::consts::PI * v * mj).sin();
                        s * s * s * s / (mj * mj * s2)
                    })
                    .collect(),
            );
            smooth.push(s2.iter().map(|&s2| 0.375 / (mj * mj * s2)).collect());
        }
        Grid {
            f,
            s2,
            weight,
            exact,
            smooth,
            smooth_from,
            count: count.to_vec(),
            m: m.to_vec(),
        }
    }

    /// Number of scales.
    pub fn scales(&self) -> usize {
        self.exact.len()
    }

    /// `2 ∫ A_j S df`: the wavelet variance of the density `s` (on the grid).
    pub fn wv(&self, j: usize, s: &[f64]) -> f64 {
        let split = self.smooth_from[j];
        let mut sum = 0.0;
        for (i, (&v, &w)) in s.iter().zip(&self.weight).enumerate() {
            let a = if i < split {
                self.exact[j][i]
            } else {
                self.smooth[j][i]
            };
            sum += a * v * w;
        }
        2.0 * sum
    }

    /// `Cov(ν̂²_j, ν̂²_k)` for the density squared `s_sq` on the grid: exact products below
    /// `K/m` of the coarser scale; above it the coarser factor is smoothed, and the finer one
    /// too with the mean of the product for the same or neighbouring scales.
    pub fn cov(&self, j: usize, k: usize, s_sq: &[f64]) -> f64 {
        let (fine, coarse) = if j <= k { (j, k) } else { (k, j) };
        let split = self.smooth_from[coarse];
        let fine_split = self.smooth_from[fine];
        let (ef, sf) = (&self.exact[fine], &self.smooth[fine]);
        let (ec, sc) = (&self.exact[coarse], &self.smooth[coarse]);
        let mut sum = 0.0;
        for i in 0..self.f.len() {
            let product = if i < split {
                ef[i] * ec[i]
            } else {
                match coarse - fine {
                    0 => 35.0 / 18.0 * sc[i] * sc[i],
                    1 => 7.0 / 9.0 * sf[i] * sc[i],
                    _ if i < fine_split => ef[i] * sc[i],
                    _ => sf[i] * sc[i],
                }
            };
            sum += product * s_sq[i] * self.weight[i];
        }
        let n = self.count[j].max(self.count[k]);
        4.0 * sum / n
    }

    /// The full covariance matrix (row-major J×J) for the density `s`.
    pub fn covariance(&self, s: &[f64]) -> Vec<f64> {
        let s_sq: Vec<f64> = s.iter().map(|v| v * v).collect();
        let n = self.scales();
        let mut c = vec![0.0; n * n];
        for j in 0..n {
            for k in j..n {
                let v = self.cov(j, k, &s_sq);
                c[j * n + k] = v;
                c[k * n + j] = v;
            }
        }
        c
    }

    /// `Cov(W̄_j, W̄_k)` (row-major J×J), W̄_j the mean of the level-j coefficients, for the
    /// stationary density `s` plus a random walk of increment variance `gamma2` (see the
    /// module notes). Above `K/m` of the coarser scale its oscillating factors are replaced by
    /// their means; the part there is O(K⁻³) of the whole for white noise.
    pub fn mean_covariance(&self, s: &[f64], gamma2: f64) -> Vec<f64> {
        let n = self.scales();
        let mut c = vec![0.0; n * n];
        let two_pi = 2.0 * std::f64::consts::PI;
        for j in 0..n {
            for k in j..n {
                let (mf, mc) = (self.m[j], self.m[k]);
                let split = self.smooth_from[k];
                let fine_split = self.smooth_from[j];
                let mut sum = 0.0;
                for (i, (&f, &s2)) in self.f.iter().zip(&self.s2).enumerate() {
                    // P_j P_k / (m_j m_k) = √(A_j A_k) / sin²(πf).
                    let product = if i < split {
                        (self.exact[j][i] * self.exact[k][i]).sqrt()
                            * (two_pi * f * (mf - mc)).cos()
                            / s2
                    } else if j == k {
                        self.smooth[j][i] / s2
                    } else if i < fine_split {
                        // Mean over the coarse period of sin²x cos(2y − 2x): −cos(2y)/4.
                        let sf = (std::f64::consts::PI * f * mf).sin();
                        -0.25 * (two_pi * f * mf).cos() * sf * sf / (mf * mc * s2 * s2)
                    } else {
                        let mean = if k == j + 1 { -1.0 / 16.0 } else { 1.0 / 16.0 };
                        mean / (mf * mc * s2 * s2)
                    };
                    sum += product * s[i] * self.weight[i];
                }
                let walk = gamma2 * mf * mc * self.count[j].min(self.count[k]) / 4.0;
                let v = (sum + walk) / (self.count[j] * self.count[k]);
                c[j * n + k] = v;
                c[k * n + j] = v;
            }
        }
        c
    }

    /// `Var ν̂²_j` for the density `s`.
    pub fn variance_at(&self, j: usize, s: &[f64]) -> f64 {
        let s_sq: Vec<f64> = s.iter().map(|v| v * v).collect();
        self.cov(j, j, &s_sq)
    }

    /// The variances alone (the diagonal) for the density `s`.
    pub fn variances(&self, s: &[f64]) -> Vec<f64> {
        let s_sq: Vec<f64> = s.iter().map(|v| v * v).collect();
        (0..self.scales()).map(|j| self.cov(j, j, &s_sq)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::noise::terms::{gm_basis, linear_basis, spectral_basis, TermKind};

    /// Brute-force `∫_0^½ A_j A_k S² df` by the midpoint rule on a uniform grid.
    fn brute(mj: f64, mk: f64, kind: TermKind, beta: f64) -> f64 {
        let n = 2_000_000;
        let h = 0.5 / n as f64;
        (0..n)
            .map(|i| {
                let f = (i as f64 + 0.5) * h;
                let s2 = (std::f64::consts::PI * f).sin().powi(2);
                let a = |m: f64| (std::f64::consts::PI * f * m).sin().powi(4) / (m * m * s2);
                let s = spectral_basis(kind, beta, s2);
                a(mj) * a(mk) * s * s * h
            })
            .sum()
    }

    #[test]
    fn the_grid_integrates_like_brute_force() {
        let m = [1.0, 2.0, 4.0, 8.0, 16.0, 32.0, 64.0, 128.0];
        let count = [1.0; 8];
        let grid = Grid::new(&m, &count);
        for (kind, beta) in [
            (TermKind::Wn, 0.0),
            (TermKind::Rw, 0.0),
            (TermKind::Qn, 0.0),
            (TermKind::Gm, 0.05),
        ] {
            let s: Vec<f64> = grid
                .s2
                .iter()
                .map(|&s2| spectral_basis(kind, beta, s2))
                .collect();
            // The wavelet variance from the grid equals the closed form.
            for (j, &mj) in m.iter().enumerate() {
                let want = linear_basis(kind, mj).unwrap_or_else(|| gm_basis(beta, mj));
                let got = grid.wv(j, &s);
                assert!(
                    (got / want - 1.0).abs() < 2e-3,
                    "{kind:?} m={mj}: {got} vs {want}"
                );
            }
            let c = grid.covariance(&s);
            for (j, k) in [(0, 0), (2, 3), (5, 5), (6, 7), (4, 7), (7, 7)] {
                let want = 4.0 * brute(m[j], m[k], kind, beta);
                let got = c[j * 8 + k];
                assert!(
                    (got / want - 1.0).abs() < 0.01,
                    "{kind:?} ({j},{k}): {got} vs {want}"
                );
            }
        }
    }

    /// The weights of the samples y_t in `Σ_t W_{j,t}` for a record of n samples, from the
    /// definition `W_t = (Ȳ_{t+m..t+2m} − Ȳ_{t..t+m}) / 2`.
    fn sum_weights(n: usize, m: usize) -> Vec<f64> {
        let mut g = vec![0.0; n];
        for t in 0..=n - 2 * m {
            for i in 0..m {
                g[t + i] -= 0.5 / m as f64;
                g[t + m + i] += 0.5 / m as f64;
            }
        }
        g
    }

    #[test]
    fn mean_covariance_matches_the_exact_sums() {
        // Exact Cov(W̄_j, W̄_k) from the weights: Σ g_j g_k γ(s − t) for the stationary terms,
        // and for a random walk y = cumsum w, γ² Σ_s G_j(s) G_k(s) with G(s) = Σ_{t≥s} g(t).
        let n = 4096;
        let m = [1.0, 2.0, 4.0, 8.0, 16.0, 32.0, 64.0];
        let count: Vec<f64> = m.iter().map(|&v| n as f64 - 2.0 * v + 1.0).collect();
        let grid = Grid::new(&m, &count);
        let g: Vec<Vec<f64>> = m.iter().map(|&v| sum_weights(n, v as usize)).collect();
        let tail = |g: &[f64]| {
            let mut out = g.to_vec();
            for i in (0..n - 1).rev() {
                out[i] += out[i + 1];
            }
            out
        };
        let big: Vec<Vec<f64>> = g.iter().map(|v| tail(v)).collect();
        let phi: f64 = (-0.05f64).exp();
        for (kind, beta) in [
            (TermKind::Wn, 0.0),
            (TermKind::Gm, 0.05),
            (TermKind::Rw, 0.0),
        ] {
            let s: Vec<f64> = if kind == TermKind::Rw {
                vec![0.0; grid.f.len()]
            } else {
                grid.s2
                    .iter()
                    .map(|&s2| spectral_basis(kind, beta, s2))
                    .collect()
            };
            let gamma2 = if kind == TermKind::Rw { 1.0 } else { 0.0 };
            let c = grid.mean_covariance(&s, gamma2);
            for (j, k) in [(0, 0), (1, 2), (3, 3), (2, 5), (5, 6), (6, 6)] {
                let exact = match kind {
                    TermKind::Wn => (0..n).map(|t| g[j][t] * g[k][t]).sum::<f64>(),
                    TermKind::Rw => (0..n).map(|t| big[j][t] * big[k][t]).sum::<f64>(),
                    _ => {
                        // AR(1) with unit innovations: γ(h) = φ^|h| / (1 − φ²).
                        let mut sum = 0.0;
                        for a in 0..n {
                            for b in 0..n {
                                let h = a.abs_diff(b) as i32;
                                sum += g[j][a] * g[k][b] * phi.powi(h);
                            }
                        }
                        sum / (1.0 - phi * phi)
                    }
                } / (count[j] * count[k]);
                let got = c[j * m.len() + k];
                // The walk's local fluctuations, O(m/M) of the whole, are left out.
                let tolerance = if kind == TermKind::Rw { 0.03 } else { 1e-3 };
                assert!(
                    (got / exact - 1.0).abs() < tolerance,
                    "{kind:?} ({j},{k}): {got:e} vs {exact:e}"
                );
            }
        }
    }
}
