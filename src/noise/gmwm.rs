//! The Generalized Method of Wavelet Moments (Guerrier, Skaloud, Stebler & Victoria-Feser 2013).
//!
//! `θ̂ = argmin (ν̂ − ν(θ))ᵀ W (ν̂ − ν(θ))`, ν(θ) the sum of the terms' closed forms
//! ([`super::terms`]) at the scales of [`super::wavelet_variance`].
//!
//! - **Parameters**: the linear ones (QN `q2`, WN `σ²`, RW `γ²`, DR `ω²`, each GM's `σ²`) are
//!   constrained ≥ 0; each GM's `u = ln β` (φ = e^{−β}, β = Δt/τc) lies in
//!   `[ln(2/m_max), ln 3]`: τc from Δt/3 to half the longest τ (a GM whose τc is longer has no
//!   visible plateau and cannot be told from a random walk; one that is shorter is white noise).
//!   A GM with τc under Δt is white noise seen through a filter (consecutive samples
//!   correlated, as a sensor's anti-alias filter makes them), not a bias: the config writers
//!   ([`crate::allan::config`]) write no Gauss–Markov bias from it and count it in N as the
//!   white noise of the same low-frequency density, `N² = σ_b²·Δt·(1 + φ)/(1 − φ)`. It is
//!   kept in the fit and in `'auto'`: on the ADIS16405 and MTi-G records every candidate with a
//!   GM puts one there, and without them the best candidate (WN + RW) has a WVIC of 32 106
//!   against 97 for RW + GM on the ADIS record.
//!   GMs are reported by increasing τc. For given u the
//!   linear part is an exact non-negative least squares (variable projection), so the search runs
//!   over the GMs' u alone (≤ 3 dimensions).
//! - **Seeded search**: from `Rng::new(seed)`, 16 points per GM drawn uniformly in the u box
//!   (sorted); the 2 best are polished by Nelder–Mead (step 1 in u, ≤ 100·g evaluations, then
//!   a restart with step 0.05, ≤ 40·g) and the best result is kept. Models without GM need no search.
//! - **Weighting**: diagonal, `W = diag(1/Var ν̂²_j)` (allowed by the GMWM theory: any positive
//!   definite W gives a consistent estimate; the full inverse is ill-conditioned here because
//!   neighbouring scales are strongly correlated). First with the data's own variances
//!   `2ν̂⁴/η_j` (η from [`super::wavelet`]); then twice with the variances the fitted model
//!   implies ([`super::covariance`]), so that a low draw does not pull the fit (the search is
//!   polished again from the previous optimum each time).
//! - **Intervals** (delta method): `Cov θ̂ = A⁺ Dᵀ W Ω W D A⁺`, `A = Dᵀ W D`, D = ∂ν/∂θ at θ̂, Ω
//!   the full covariance of ν̂ implied by the fitted model (divided by the efficiency for the
//!   robust estimate), with a drift's cross term (the drift times the mean of the noise's
//!   coefficients, [`super::covariance`]; it lies along the drift's column, so it widens the
//!   drift's interval and stays out of the weights, of the log residuals' bias and of WVIC);
//!   intervals are normal on the log of each positive parameter, on u for φ and τc, and by the
//!   delta method on ln σ_b². A parameter at its bound 0 has low = 0 and high the U with
//!   U = z·se(U), se(U) that of the fit with its column added to the free ones and Ω taken with
//!   the parameter at U (the one-sided test on the unconstrained estimate, inverted: see
//!   [`upper_bounds`]); `high` has no value when no such U exists or the column is collinear
//!   with the others, and a GM at its bound has no φ or τc interval.
//! - **Goodness of fit**: on `r_j = ln ν̂_j − ln ν_j(θ̂) − b_j`, with
//!   `b_j = ψ(η_j/2) − ln(η_j/2)` the mean of `ln(χ²_η/η)` (η_j = 2ν_j⁴/Ω_jj), whose covariance
//!   is Ω in relative terms; `T = rᵀ Σ_r⁺ r`, `Σ_r = (I − P) Ω_r (I − P)ᵀ` with P the
//!   linearised projection of the fit; df = J − (number of parameters not at a bound);
//!   p = P(χ²_df > T). See [`goodness_of_fit_projected`].
//! - **Selection** (`model: 'auto'`): every sum of a subset of {QN, WN, RW, DR} and 0–3 GM terms
//!   (63 candidates) is fitted as above; a candidate with a parameter at its bound (or a GM at an
//!   end of its τc range) is the same as a smaller one and is dropped. The rest are ranked by
//!   WVIC (Guerrier et al.'s wavelet variance information criterion, an estimate of the
//!   prediction error for an independent copy of the data), taken on the bias-corrected log
//!   residuals `r_j` of the goodness of fit: `WVIC = rᵀ W r + 2 tr(W P Ω_r)`, with the common
//!   weighting `W = diag(η_j/2)` of the data (the inverse variance of ln ν̂_j, which does not
//!   depend on the noisy level ν̂_j, so that a low draw at a long scale does not earn the
//!   candidate that dips to it a large weight), `P = D_r(D_rᵀWD_r)⁺D_rᵀW` and `Ω_r` the
//!   candidate's relative covariance.
//! - **Parsimony**: the chosen model is the one with the fewest parameters among those within
//!   [`SUPPORTED_WITHIN`] of the lowest WVIC (then the lower WVIC). At the longest scales a few
//!   wavelet coefficients leave room for a rate ramp plus a Gauss–Markov term to mimic a random
//!   walk; the lowest WVIC alone then picks the wrong terms in most seeds (measured on 20 seeds
//!   each in `tests/noise_gmwm.rs`, `auto_selection_over_seeds`: WN + RW right in 5/20 by the
//!   lowest linear-space WVIC, 17/20 with the log residuals and this rule). The candidates within
//!   the bound are flagged `supported`: the data cannot tell them apart.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::noise::covariance::Grid;
use crate::noise::solve::{nelder_mead, nnls};
use crate::noise::terms::{gm_basis, linear_basis, spectral_basis, TermKind};
use crate::noise::wavelet::{
    check_open, check_rate, wavelet_variance, WaveletOptions, WaveletVariance,
};
use crate::random::Rng;
use crate::stats::diagnostics::chi2_sf;

/// `'auto'`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Auto {
    /// Model selection by WVIC.
    Auto,
}

/// Which model to fit.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum ModelChoice {
    /// These terms (GM may repeat).
    Terms(Vec<TermKind>),
    /// `'auto'`: the best candidate by WVIC.
    Auto(Auto),
}

/// Options of [`fit_gmwm`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", default, deny_unknown_fields)]
pub struct GmwmOptions {
    /// Sample rate, Hz (required).
    pub rate: Option<f64>,
    /// The terms, or `'auto'` (the default).
    pub model: ModelChoice,
    /// Fit the robust wavelet variance.
    pub robust: bool,
    /// Seed of the starting-value search.
    pub seed: u64,
    /// Parametric bootstrap replicates for the intervals (0: the delta method).
    pub bootstrap: u32,
    /// Confidence of the intervals.
    pub confidence: f64,
    /// Efficiency of the robust estimate.
    pub efficiency: f64,
}

impl Default for GmwmOptions {
    fn default() -> Self {
        GmwmOptions {
            rate: None,
            model: ModelChoice::Auto(Auto::Auto),
            robust: false,
            seed: 1,
            bootstrap: 0,
            confidence: 0.95,
            efficiency: 0.6,
        }
    }
}

/// The parameters of a term (those that do not apply are absent).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct TermValues {
    /// QN: `Var u` per sample, u².
    #[serde(skip_serializing_if = "Option::is_none")]
    pub q2: Option<f64>,
    /// QN: Q = √q2·Δt, u·s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub quantization: Option<f64>,
    /// WN and GM: variance per sample (GM: of the innovation), u².
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sigma2: Option<f64>,
    /// WN: N = √(σ²Δt), u·√s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub angle_random_walk: Option<f64>,
    /// RW: increment variance per sample, u².
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gamma2: Option<f64>,
    /// RW: K = √(γ²/Δt), u/√s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rate_random_walk: Option<f64>,
    /// DR: slope per sample, u (its magnitude: the wavelet variance has no sign).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub omega: Option<f64>,
    /// DR: R = ω/Δt, u/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rate_ramp: Option<f64>,
    /// GM: φ = e^{−Δt/τc}.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub phi: Option<f64>,
    /// GM: stationary standard deviation √(σ²/(1−φ²)), u.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sigma_b: Option<f64>,
    /// GM: correlation time, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tau_c: Option<f64>,
}

/// One fitted term.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Term {
    /// `'QN' | 'WN' | 'RW' | 'DR' | 'GM'`.
    #[serde(rename = "type")]
    pub kind: TermKind,
    /// The estimates.
    #[serde(flatten)]
    pub value: TermValues,
    /// Lower ends of the intervals.
    pub low: TermValues,
    /// Upper ends.
    pub high: TermValues,
    /// The term's own wavelet variance at each τ of `implied`.
    pub wv: Vec<f64>,
    /// Whether the linear parameter is at its bound 0 (the data do not show the term).
    pub at_bound: bool,
}

/// The white part of a fit as one white-noise density N (u·√s, the unit of a WN term's N): its
/// WN term and every GM term with τc under the sample interval Δt (white noise seen through a
/// filter, the sensor's own: consecutive samples correlated, no bias over any τ a filter cares
/// about). An AR(1) of innovation variance σ² has the low-frequency density of white noise of
/// variance σ²/(1−φ)² per sample, so `N² = Δt·(σ²_WN + Σ σ²_k/(1−φ_k)²)`. The interval is the
/// delta method on ln N² through the fit's covariance of (σ²_WN, σ²_k, u_k), the terms trading
/// off against each other (they share the short scales), at the fit's confidence.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WhiteNoise {
    /// N, u·√s.
    pub value: f64,
    /// Lower end of its interval.
    pub low: f64,
    /// Upper end.
    pub high: f64,
}

/// [`WhiteNoise`] of an estimate, `None` when it has no GM faster than one sample.
fn white_noise(
    spec: &Spec,
    e: &Estimate,
    cov: &DMatrix<f64>,
    dt: f64,
    z: f64,
) -> Option<WhiteNoise> {
    let (l, g) = (spec.linear.len(), spec.gm);
    // τc = Δt/β: under one sample where β = e^u > 1.
    let fast: Vec<usize> = (0..g)
        .filter(|&k| e.u[k].exp() > 1.0 && e.c[l + k] > 0.0)
        .collect();
    if fast.is_empty() {
        return None;
    }
    let mut gradient = DVector::zeros(cov.nrows());
    let mut f = 0.0;
    if let Some(i) = spec.linear.iter().position(|&k| k == TermKind::Wn) {
        f += e.c[i].max(0.0);
        gradient[i] = 1.0;
    }
    for k in fast {
        let (ci, ui) = (l + k, l + g + k);
        let beta = e.u[k].exp();
        let phi = (-beta).exp();
        let one_minus = -(-beta).exp_m1();
        f += e.c[ci] / (one_minus * one_minus);
        gradient[ci] = 1.0 / (one_minus * one_minus);
        // ∂φ/∂u = −βφ, so ∂(1−φ)⁻²/∂u = −2βφ(1−φ)⁻³.
        gradient[ui] = -2.0 * e.c[ci] * beta * phi / one_minus.powi(3);
    }
    let variance = (gradient.transpose() * cov * &gradient)[(0, 0)];
    let (low, high) = positive_interval(f, variance.max(0.0).sqrt(), f64::NAN, z);
    Some(WhiteNoise {
        value: (f * dt).sqrt(),
        low: (low * dt).sqrt(),
        high: (high * dt).sqrt(),
    })
}

/// A χ² goodness-of-fit verdict.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Gof {
    /// The statistic.
    pub statistic: f64,
    /// Its degrees of freedom.
    pub df: usize,
    /// `P(χ²_df > statistic)`.
    pub p_value: f64,
}

impl Gof {
    /// Whether the model is rejected at `level` (e.g. 0.01).
    pub fn rejected(&self, level: f64) -> bool {
        self.p_value < level
    }
}

/// The implied wavelet variance.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Implied {
    /// τ, s.
    pub tau: Vec<f64>,
    /// ν²(θ̂).
    pub wv: Vec<f64>,
}

/// A candidate of the automatic selection.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Candidate {
    /// Its terms.
    pub model: Vec<TermKind>,
    /// The criterion (lower is better).
    pub wvic: f64,
    /// Its weighted distance under the common weighting.
    pub objective: f64,
    /// Within [`SUPPORTED_WITHIN`] of the lowest WVIC: as well supported by the data as the best.
    pub supported: bool,
}

/// How far above the lowest WVIC a candidate is still as well supported (see the module notes).
pub const SUPPORTED_WITHIN: f64 = 4.0;

/// A GMWM fit.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct GmwmFit {
    /// The terms fitted.
    pub model: Vec<TermKind>,
    /// Each term with its intervals.
    pub terms: Vec<Term>,
    /// The minimised weighted distance (final weighting).
    pub objective: f64,
    /// The goodness-of-fit verdict.
    pub gof: Gof,
    /// The fitted model's wavelet variance.
    pub implied: Implied,
    /// The confidence of the terms' intervals (`confidence` of the options).
    pub confidence: f64,
    /// The white part as one density, when the fit has a GM faster than one sample (absent
    /// otherwise): see [`WhiteNoise`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub white_noise: Option<WhiteNoise>,
    /// The ranked candidates of `'auto'`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub candidates: Option<Vec<Candidate>>,
    /// The measured wavelet variance that was fitted.
    #[serde(skip)]
    pub wavelet: WaveletVariance,
}

/// The measured scales of a fit and the grid of their covariance.
pub(crate) struct Problem {
    /// Half-widths m_j.
    pub m: Vec<f64>,
    /// ν̂²_j.
    pub nu: Vec<f64>,
    /// The data's own `Var ν̂²_j = 2ν̂⁴/η_j`.
    pub var0: Vec<f64>,
    /// The covariance grid.
    pub grid: Grid,
    /// Efficiency of the estimate (1 classical).
    pub efficiency: f64,
    /// Box of u = ln β.
    pub u_box: (f64, f64),
}

impl Problem {
    /// The problem of a measured wavelet variance of a record of n samples.
    pub fn new(wv: &WaveletVariance) -> Problem {
        let m_max = wv.m.last().map_or(1.0, |&v| v as f64);
        let m: Vec<f64> = wv.m.iter().map(|&v| v as f64).collect();
        let count: Vec<f64> = wv.count.iter().map(|&v| v as f64).collect();
        let var0 = wv
            .wv
            .iter()
            .zip(&wv.edf)
            .map(|(v, e)| (2.0 * v * v / e).max(1e-300))
            .collect();
        Problem {
            grid: Grid::new(&m, &count),
            m,
            nu: wv.wv.clone(),
            var0,
            efficiency: wv.efficiency,
            u_box: ((2.0 / m_max).ln(), 3f64.ln()),
        }
    }
}

/// A model: its linear terms in canonical order and the number of GM terms.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Spec {
    /// QN, WN, RW, DR present, in that order.
    pub linear: Vec<TermKind>,
    /// Number of GM terms.
    pub gm: usize,
}

impl Spec {
    /// From a list of terms (each linear term at most once).
    pub fn new(terms: &[TermKind]) -> Result<Spec> {
        let mut linear = Vec::new();
        let mut gm = 0;
        for kind in [TermKind::Qn, TermKind::Wn, TermKind::Rw, TermKind::Dr] {
            match terms.iter().filter(|&&t| t == kind).count() {
                0 => {}
                1 => linear.push(kind),
                k => {
                    return Err(Error::InvalidOption {
                        name: "model".into(),
                        message: format!("{} appears {k} times; only GM may repeat", kind.name()),
                    })
                }
            }
        }
        gm += terms.iter().filter(|&&t| t == TermKind::Gm).count();
        if linear.is_empty() && gm == 0 {
            return Err(Error::InvalidOption {
                name: "model".into(),
                message: "the model has no terms".into(),
            });
        }
        Ok(Spec { linear, gm })
    }

    /// The terms, linear ones first.
    pub fn kinds(&self) -> Vec<TermKind> {
        let mut k = self.linear.clone();
        k.extend(std::iter::repeat_n(TermKind::Gm, self.gm));
        k
    }

    /// Number of parameters.
    pub fn parameters(&self) -> usize {
        self.linear.len() + 2 * self.gm
    }
}

/// A fitted parameter vector.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Estimate {
    /// Linear parameters (linear terms, then each GM's σ²).
    pub c: Vec<f64>,
    /// Each GM's u = ln β, ascending.
    pub u: Vec<f64>,
    /// The final weights.
    pub weights: Vec<f64>,
    /// The weighted distance at the optimum.
    pub objective: f64,
}

/// The columns `∂ν/∂c` (J × (L + g)).
fn columns(p: &Problem, spec: &Spec, u: &[f64]) -> DMatrix<f64> {
    let cols = spec.linear.len() + spec.gm;
    DMatrix::from_fn(p.m.len(), cols, |j, i| {
        let m = p.m[j];
        match spec.linear.get(i) {
            Some(&kind) => linear_basis(kind, m).unwrap_or(0.0),
            None => gm_basis(u[i - spec.linear.len()].exp(), m),
        }
    })
}

/// ν(θ).
pub(crate) fn implied(p: &Problem, spec: &Spec, c: &[f64], u: &[f64]) -> Vec<f64> {
    let a = columns(p, spec, u);
    (a * DVector::from_column_slice(c))
        .iter()
        .copied()
        .collect()
}

/// For fixed u: the non-negative weighted least-squares c and the distance.
fn profile(p: &Problem, spec: &Spec, u: &[f64], w: &[f64]) -> (f64, Vec<f64>) {
    let mut a = columns(p, spec, u);
    let mut b = DVector::from_column_slice(&p.nu);
    for j in 0..a.nrows() {
        let s = w[j].sqrt();
        a.row_mut(j).scale_mut(s);
        b[j] *= s;
    }
    let norms: Vec<f64> = (0..a.ncols())
        .map(|i| a.column(i).norm().max(1e-300))
        .collect();
    for (i, n) in norms.iter().enumerate() {
        a.column_mut(i).scale_mut(1.0 / n);
    }
    let x = nnls(&a, &b);
    let objective = (&b - &a * DVector::from_column_slice(&x)).norm_squared();
    (
        objective,
        x.iter().zip(&norms).map(|(v, n)| v / n).collect(),
    )
}

/// Points drawn per GM term by the seeded search.
const SEARCH_POINTS: usize = 16;
/// How many of them are polished.
const SEARCH_STARTS: usize = 2;

/// The fit at fixed weights: seeded search plus polish (see the module notes), or a polish from
/// `starts` alone when given.
fn search(p: &Problem, spec: &Spec, w: &[f64], rng: &mut Rng, starts: &[Vec<f64>]) -> Estimate {
    let g = spec.gm;
    let (lo, hi) = p.u_box;
    let mut objective = |u: &[f64]| {
        let mut sorted = u.to_vec();
        sorted.sort_by(f64::total_cmp);
        profile(p, spec, &sorted, w).0
    };
    if g == 0 {
        let (objective, c) = profile(p, spec, &[], w);
        return Estimate {
            c,
            u: Vec::new(),
            weights: w.to_vec(),
            objective,
        };
    }
    let mut points: Vec<(f64, Vec<f64>)> =
        starts.iter().map(|s| (objective(s), s.clone())).collect();
    if starts.is_empty() {
        for _ in 0..SEARCH_POINTS * g {
            let mut u: Vec<f64> = (0..g).map(|_| lo + (hi - lo) * rng.uniform()).collect();
            u.sort_by(f64::total_cmp);
            points.push((objective(&u), u));
        }
        points.sort_by(|a, b| a.0.total_cmp(&b.0));
        points.truncate(SEARCH_STARTS);
    }
    let mut best: Option<(Vec<f64>, f64)> = None;
    for (_, start) in &points {
        let (x, v) = nelder_mead(&mut objective, start, 1.0, lo, hi, 100 * g);
        // A restart with a small simplex, which a collapsed first simplex may need.
        let (x2, v2) = nelder_mead(&mut objective, &x, 0.05, lo, hi, 40 * g);
        let (x, v) = if v2 < v { (x2, v2) } else { (x, v) };
        if best.as_ref().is_none_or(|b| v < b.1) {
            best = Some((x, v));
        }
    }
    let mut u = best.map(|b| b.0).unwrap_or_default();
    u.sort_by(f64::total_cmp);
    let (objective, c) = profile(p, spec, &u, w);
    Estimate {
        c,
        u,
        weights: w.to_vec(),
        objective,
    }
}

/// The model's spectral density on the grid.
fn density(p: &Problem, spec: &Spec, c: &[f64], u: &[f64]) -> Vec<f64> {
    let l = spec.linear.len();
    let betas: Vec<f64> = u.iter().map(|v| v.exp()).collect();
    p.grid
        .s2
        .iter()
        .map(|&s2| {
            let mut s = 0.0;
            for (i, &kind) in spec.linear.iter().enumerate() {
                s += c[i] * spectral_basis(kind, 0.0, s2);
            }
            for (k, &beta) in betas.iter().enumerate() {
                s += c[l + k] * spectral_basis(TermKind::Gm, beta, s2);
            }
            s
        })
        .collect()
}

/// The variances of ν̂² implied by the model's noise (floored at 1e-12 ν̂⁴ so none is zero):
/// the fit's weights. The drift's cross term is left out of them: it lies along the drift's
/// own column (the mean of the noise shifts every scale as the drift does), so it widens the
/// drift's interval but carries no information on the weighting; with it in the weights the
/// drift came within 10 % in 9 of 50 seeds instead of 17 (QN + WN + RW + DR).
fn model_variances(p: &Problem, spec: &Spec, e: &Estimate) -> Vec<f64> {
    let s = density(p, spec, &e.c, &e.u);
    p.grid
        .variances(&s)
        .iter()
        .zip(&p.nu)
        .map(|(v, nu)| (v / p.efficiency).max(1e-12 * nu * nu).max(1e-300))
        .collect()
}

/// The drift's cross term `ω² m_j m_k Cov(W̄_j, W̄_k)` (row-major), if the model has a drift
/// (see [`super::covariance`]): the constant it adds to every coefficient multiplies the mean
/// of the noise's.
fn drift_covariance(p: &Problem, spec: &Spec, e: &Estimate) -> Option<Vec<f64>> {
    let index = |kind| spec.linear.iter().position(|&k| k == kind);
    let omega2 = index(TermKind::Dr).map(|i| e.c[i]).filter(|&w| w > 0.0)?;
    let walk = index(TermKind::Rw);
    let gamma2 = walk.map_or(0.0, |i| e.c[i]);
    let mut stationary = e.c.clone();
    if let Some(i) = walk {
        stationary[i] = 0.0;
    }
    let s = density(p, spec, &stationary, &e.u);
    let mut c = p.grid.mean_covariance(&s, gamma2);
    let n = p.m.len();
    for j in 0..n {
        for k in 0..n {
            c[j * n + k] *= omega2 * p.m[j] * p.m[k];
        }
    }
    Some(c)
}

/// The covariance of ν̂² implied by the model's noise (row-major), divided by the efficiency.
fn model_covariance(p: &Problem, spec: &Spec, e: &Estimate) -> DMatrix<f64> {
    let s = density(p, spec, &e.c, &e.u);
    let n = p.m.len();
    let mut c = DMatrix::from_row_slice(n, n, &p.grid.covariance(&s)) / p.efficiency;
    for j in 0..n {
        c[(j, j)] = c[(j, j)].max(1e-12 * p.nu[j] * p.nu[j]).max(1e-300);
    }
    c
}

/// The full covariance of ν̂²: the noise's ([`model_covariance`]) plus the drift's cross term.
/// The log residuals' bias correction takes the noise's alone: the cross term is absorbed by
/// the fitted drift and leaves no bias in them (with it, the true model was rejected at 1 % in
/// 12 of 50 seeds of QN + WN + RW + DR).
fn full_covariance(p: &Problem, spec: &Spec, e: &Estimate, noise: &DMatrix<f64>) -> DMatrix<f64> {
    let n = p.m.len();
    match drift_covariance(p, spec, e) {
        Some(drift) => noise + DMatrix::from_row_slice(n, n, &drift) / p.efficiency,
        None => noise.clone(),
    }
}

/// The estimate for one model: data weights, then two rounds of model weights.
pub(crate) fn estimate(p: &Problem, spec: &Spec, seed: u64) -> Estimate {
    let mut rng = Rng::new(seed);
    let w0: Vec<f64> = p.var0.iter().map(|v| 1.0 / v).collect();
    let mut e = search(p, spec, &w0, &mut rng, &[]);
    for _ in 0..2 {
        let w: Vec<f64> = model_variances(p, spec, &e)
            .iter()
            .map(|v| 1.0 / v)
            .collect();
        let start = e.u.clone();
        e = search(p, spec, &w, &mut rng, &[start]);
    }
    e
}

/// `∂ν/∂θ` for θ = (c, u) (J × (L + 2g)) and which parameters are free (not at a bound).
fn jacobian(p: &Problem, spec: &Spec, e: &Estimate) -> (DMatrix<f64>, Vec<bool>) {
    let l = spec.linear.len();
    let g = spec.gm;
    let a = columns(p, spec, &e.u);
    let mut d = DMatrix::zeros(p.m.len(), l + 2 * g);
    d.columns_mut(0, l + g).copy_from(&a);
    let h = 1e-5;
    for k in 0..g {
        for (j, &m) in p.m.iter().enumerate() {
            let up = gm_basis((e.u[k] + h).exp(), m);
            let down = gm_basis((e.u[k] - h).exp(), m);
            d[(j, l + g + k)] = e.c[l + k] * (up - down) / (2.0 * h);
        }
    }
    let mut free: Vec<bool> = e.c.iter().map(|&c| c > 0.0).collect();
    free.extend((0..g).map(|k| e.c[l + k] > 0.0));
    (d, free)
}

/// The Moore–Penrose inverse of a symmetric positive semi-definite matrix and its rank
/// (eigenvalues under 1e-10 of the largest are dropped).
fn pinv_psd(a: &DMatrix<f64>) -> (DMatrix<f64>, usize) {
    // Jacobi scaling first: the parameters' scales differ by many orders of magnitude.
    let scale: Vec<f64> = (0..a.nrows())
        .map(|i| {
            let d = a[(i, i)];
            if d > 0.0 && d.is_finite() {
                1.0 / d.sqrt()
            } else {
                1.0
            }
        })
        .collect();
    let s = DMatrix::from_diagonal(&DVector::from_column_slice(&scale));
    let (inner, rank) = pinv_psd_unscaled(&(&s * a * &s));
    (&s * inner * &s, rank)
}

/// [`pinv_psd`] without the scaling.
fn pinv_psd_unscaled(a: &DMatrix<f64>) -> (DMatrix<f64>, usize) {
    let eig = a.clone().symmetric_eigen();
    let top = eig.eigenvalues.iter().fold(0.0f64, |t, v| t.max(v.abs()));
    let n = a.nrows();
    let mut out = DMatrix::zeros(n, n);
    let mut rank = 0;
    for i in 0..n {
        let lambda = eig.eigenvalues[i];
        if lambda > 1e-10 * top && lambda > 0.0 {
            let v = eig.eigenvectors.column(i);
            out += (v * v.transpose()) / lambda;
            rank += 1;
        }
    }
    (out, rank)
}

/// `A⁺ Dᵀ W Ω W D A⁺` over the parameters `index`, and whether A has full rank.
fn sandwich(
    d: &DMatrix<f64>,
    index: &[usize],
    w: &[f64],
    omega: &DMatrix<f64>,
) -> (DMatrix<f64>, bool) {
    let df = d.select_columns(index);
    let wd = DMatrix::from_diagonal(&DVector::from_column_slice(w)) * &df;
    let (a_inv, rank) = pinv_psd(&(df.transpose() * &wd));
    let middle = wd.transpose() * omega * &wd;
    (&a_inv * middle * &a_inv, rank == index.len())
}

/// `A⁺ Dᵀ W Ω W D A⁺` over the free parameters, embedded in the full parameter matrix (a
/// parameter at its bound has variance 0 here: see [`upper_bounds`]).
fn parameter_covariance(
    d: &DMatrix<f64>,
    free: &[bool],
    w: &[f64],
    omega: &DMatrix<f64>,
) -> DMatrix<f64> {
    let index: Vec<usize> = (0..free.len()).filter(|&i| free[i]).collect();
    let q = free.len();
    let mut full = DMatrix::zeros(q, q);
    if index.is_empty() {
        return full;
    }
    let (cov, _) = sandwich(d, &index, w, omega);
    for (r, &i) in index.iter().enumerate() {
        for (c, &k) in index.iter().enumerate() {
            full[(i, k)] = cov[(r, c)];
        }
    }
    full
}

/// The upper end of the interval of each linear parameter at its bound 0 (NaN for the others,
/// and where none can be read), by inverting the one-sided test on the unconstrained estimate:
/// the U with `U = z·se(U)`, se(U) the delta-method standard error of the parameter with its
/// column added to the free ones, Ω that of the fitted model with the parameter set to U and
/// the weights that model gives (as the fit's rounds of model weights would).
/// The estimate being at 0 means the unconstrained one is ≤ 0, which a true value above U
/// would give with probability under Φ(−z). se must be taken at U, not at 0: ν̂'s variance
/// grows with the term, and `z·se(0)` covered a random walk of γ² = 2e-9 (white noise σ² = 1,
/// 2e5 samples) in none of the 6 of 20 seeds where the fit put it at 0. When z·se(U) stays
/// above U (a term whose relative error is over 1/z at every size: a random walk seen at a
/// few long scales only) no upper bound can be read: NaN.
fn upper_bounds(
    p: &Problem,
    spec: &Spec,
    e: &Estimate,
    d: &DMatrix<f64>,
    free: &[bool],
    z: f64,
) -> Vec<f64> {
    let index: Vec<usize> = (0..free.len()).filter(|&i| free[i]).collect();
    let linear = spec.linear.len() + spec.gm;
    (0..linear)
        .map(|i| {
            if free[i] || e.c[i] > 0.0 {
                return f64::NAN;
            }
            let mut with = index.clone();
            with.push(i);
            let excess = |u: f64| {
                let mut at = e.clone();
                at.c[i] = u;
                // The weights the fit would end with at U (its rounds of model weights).
                let w: Vec<f64> = model_variances(p, spec, &at)
                    .iter()
                    .map(|v| 1.0 / v)
                    .collect();
                let omega = full_covariance(p, spec, &at, &model_covariance(p, spec, &at));
                let (cov, full_rank) = sandwich(d, &with, &w, &omega);
                let v = cov[(with.len() - 1, with.len() - 1)];
                if full_rank && v > 0.0 && v.is_finite() {
                    z * v.sqrt() - u
                } else {
                    f64::NAN
                }
            };
            let first = excess(0.0);
            if first.is_nan() || first <= 0.0 {
                return f64::NAN;
            }
            // Bracket the root by doubling from z·se(0), then bisect on the log scale.
            let (mut lo, mut hi) = (0.0, first);
            let mut found = false;
            for _ in 0..60 {
                match excess(hi) {
                    g if g.is_nan() => return f64::NAN,
                    g if g <= 0.0 => {
                        found = true;
                        break;
                    }
                    _ => {
                        lo = hi;
                        hi *= 2.0;
                    }
                }
            }
            if !found {
                return f64::NAN;
            }
            for _ in 0..40 {
                let mid = if lo > 0.0 { (lo * hi).sqrt() } else { 0.5 * hi };
                if excess(mid) > 0.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            hi
        })
        .collect()
}

/// The verdict of a fit whose linearised projection is known: `T = rᵀ Σ_r⁺ r` with
/// `Σ_r = (I − P) Ω (I − P)ᵀ`, `P = D (DᵀWD)⁺ DᵀW`, df = J − rank(D).
///
/// `residuals` are measured minus fitted values (in whatever space the caller fits or
/// tests: GMWM passes bias-corrected log residuals), `covariance` their covariance under the
/// model, `jacobian` ∂fitted/∂θ over the free parameters, `weights` the diagonal of the fit's
/// weighting. When the fit is weighted by the inverse covariance this reduces to Hansen's J
/// statistic; for any other weighting it remains χ²_df asymptotically (Σ_r⁺ undoes it).
///
/// # Errors
/// [`Error::InvalidInput`] when the sizes disagree or a value is not finite.
pub fn goodness_of_fit_projected(
    residuals: &[f64],
    covariance: &DMatrix<f64>,
    jacobian: &DMatrix<f64>,
    weights: &[f64],
) -> Result<Gof> {
    let n = residuals.len();
    if covariance.shape() != (n, n) || jacobian.nrows() != n || weights.len() != n {
        return Err(Error::InvalidInput {
            what: "noise::goodness_of_fit_projected",
            message: format!(
                "{n} residuals, a {:?} covariance, a {:?} Jacobian and {} weights",
                covariance.shape(),
                jacobian.shape(),
                weights.len()
            ),
        });
    }
    let finite = residuals
        .iter()
        .chain(weights)
        .chain(covariance.iter())
        .chain(jacobian.iter());
    if let Some(v) = finite.clone().find(|v| !v.is_finite()) {
        return Err(Error::InvalidInput {
            what: "noise::goodness_of_fit_projected",
            message: format!("a value is {v}, not a finite number"),
        });
    }
    let w = DMatrix::from_diagonal(&DVector::from_column_slice(weights));
    let (a_inv, rank) = pinv_psd(&(jacobian.transpose() * &w * jacobian));
    let projection = jacobian * a_inv * jacobian.transpose() * &w;
    let residual_maker = DMatrix::identity(n, n) - projection;
    let sigma = &residual_maker * covariance * residual_maker.transpose();
    let df = n.saturating_sub(rank);
    Ok(chi2_on_top(residuals, &sigma, df))
}

/// `Σ (vᵢᵀ r)²/λᵢ` over the df largest eigenpairs of `sigma`, and its p-value.
fn chi2_on_top(residuals: &[f64], sigma: &DMatrix<f64>, df: usize) -> Gof {
    let eig = sigma.clone().symmetric_eigen();
    let mut order: Vec<usize> = (0..residuals.len()).collect();
    order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
    let r = DVector::from_column_slice(residuals);
    let mut statistic = 0.0;
    let mut used = 0;
    for &i in order.iter().take(df) {
        let lambda = eig.eigenvalues[i];
        if lambda > 0.0 {
            let t = eig.eigenvectors.column(i).dot(&r);
            statistic += t * t / lambda;
            used += 1;
        }
    }
    let p_value = if used == 0 {
        1.0
    } else {
        chi2_sf(statistic, used as f64)
    };
    Gof {
        statistic,
        df: used,
        p_value,
    }
}

/// The simple verdict `T = (y − ŷ)ᵀ Ω⁻¹ (y − ŷ)`, df = J − `parameters`, for a fit weighted
/// by (approximately) Ω⁻¹ (for IEEE 952 curves: measured and fitted Allan variances, their
/// covariance under the fitted model, the number of coefficients fitted). With another
/// weighting T is stochastically larger than χ²_df: use [`goodness_of_fit_projected`].
///
/// # Errors
/// [`Error::InvalidInput`] when the sizes disagree, a value is not finite, or there are no
/// degrees of freedom left.
pub fn goodness_of_fit(
    measured: &[f64],
    fitted: &[f64],
    covariance: &DMatrix<f64>,
    parameters: usize,
) -> Result<Gof> {
    let n = measured.len();
    if fitted.len() != n || covariance.shape() != (n, n) || parameters >= n {
        return Err(Error::InvalidInput {
            what: "noise::goodness_of_fit",
            message: format!(
                "{n} measured values, {} fitted, a {:?} covariance and {parameters} parameters \
                 (fewer parameters than values needed)",
                fitted.len(),
                covariance.shape()
            ),
        });
    }
    let residuals: Vec<f64> = measured.iter().zip(fitted).map(|(a, b)| a - b).collect();
    if residuals
        .iter()
        .chain(covariance.iter())
        .any(|v| !v.is_finite())
    {
        return Err(Error::InvalidInput {
            what: "noise::goodness_of_fit",
            message: "a value is not a finite number".into(),
        });
    }
    let (inverse, rank) = pinv_psd(covariance);
    let r = DVector::from_column_slice(&residuals);
    let statistic = (r.transpose() * inverse * &r)[(0, 0)];
    let df = rank.saturating_sub(parameters).max(1);
    Ok(Gof {
        statistic,
        df,
        p_value: chi2_sf(statistic, df as f64),
    })
}

/// `ln ν̂_j − ln ν_j − b_j`, `b_j = ψ(η_j/2) − ln(η_j/2)` the mean of `ln(χ²_η/η)` with
/// `η_j = 2ν_j²/Ω_jj` (ν positive).
fn log_residuals(p: &Problem, nu: &[f64], omega: &DMatrix<f64>) -> Vec<f64> {
    (0..nu.len())
        .map(|j| {
            let eta = (2.0 * nu[j] * nu[j] / omega[(j, j)]).clamp(0.5, 1e12);
            let bias = statrs::function::gamma::digamma(0.5 * eta) - (0.5 * eta).ln();
            p.nu[j].max(1e-300).ln() - nu[j].ln() - bias
        })
        .collect()
}

/// The GMWM verdict: bias-corrected log residuals (see the module notes).
fn gmwm_gof(
    p: &Problem,
    nu: &[f64],
    d: &DMatrix<f64>,
    free: &[bool],
    w: &[f64],
    noise: &DMatrix<f64>,
    omega: &DMatrix<f64>,
) -> Result<Gof> {
    let n = nu.len();
    let fitted: Vec<f64> = nu.iter().map(|v| v.max(1e-300)).collect();
    let residuals = log_residuals(p, &fitted, noise);
    let index: Vec<usize> = (0..free.len()).filter(|&i| free[i]).collect();
    let d_rel = DMatrix::from_fn(n, index.len(), |j, i| d[(j, index[i])] / fitted[j]);
    let omega_rel = DMatrix::from_fn(n, n, |j, k| omega[(j, k)] / (fitted[j] * fitted[k]));
    let w_rel: Vec<f64> = (0..n).map(|j| w[j] * fitted[j] * fitted[j]).collect();
    goodness_of_fit_projected(&residuals, &omega_rel, &d_rel, &w_rel)
}

/// The interval of a positive parameter v with standard error se (log-normal), or [0, upper]
/// at 0 (upper from [`upper_bounds`], NaN: none).
fn positive_interval(v: f64, se: f64, upper: f64, z: f64) -> (f64, f64) {
    if v > 0.0 {
        let r = (z * se / v).min(700.0);
        (v * (-r).exp(), v * r.exp())
    } else {
        (0.0, upper)
    }
}

/// The reported terms with their intervals.
fn report_terms(
    p: &Problem,
    spec: &Spec,
    e: &Estimate,
    cov: &DMatrix<f64>,
    upper: &[f64],
    dt: f64,
    z: f64,
) -> Vec<Term> {
    let l = spec.linear.len();
    let g = spec.gm;
    let se = |i: usize| cov[(i, i)].max(0.0).sqrt();
    let upper = |i: usize| upper.get(i).copied().unwrap_or(f64::NAN);
    let mut terms = Vec::new();
    for (i, &kind) in spec.linear.iter().enumerate() {
        let v = e.c[i];
        let (lo, hi) = positive_interval(v, se(i), upper(i), z);
        let make = |c: f64| {
            let mut t = TermValues::default();
            match kind {
                TermKind::Qn => {
                    t.q2 = Some(c);
                    t.quantization = Some(c.sqrt() * dt);
                }
                TermKind::Wn => {
                    t.sigma2 = Some(c);
                    t.angle_random_walk = Some((c * dt).sqrt());
                }
                TermKind::Rw => {
                    t.gamma2 = Some(c);
                    t.rate_random_walk = Some((c / dt).sqrt());
                }
                TermKind::Dr | TermKind::Gm => {
                    t.omega = Some(c.sqrt());
                    t.rate_ramp = Some(c.sqrt() / dt);
                }
            }
            t
        };
        let wv =
            p.m.iter()
                .map(|&m| v * linear_basis(kind, m).unwrap_or(0.0))
                .collect();
        terms.push(Term {
            kind,
            value: make(v),
            low: make(lo),
            high: if hi.is_nan() {
                TermValues::default()
            } else {
                make(hi)
            },
            wv,
            at_bound: v <= 0.0,
        });
    }
    // By increasing τc: u (= ln β) is stored ascending.
    for k in (0..g).rev() {
        let (ci, ui) = (l + k, l + g + k);
        let (s2, u) = (e.c[ci], e.u[k]);
        let (s2_lo, s2_hi) = positive_interval(s2, se(ci), upper(ci), z);
        let beta = u.exp();
        let d = 2.0 * beta * (-2.0 * beta).exp() / -(-2.0 * beta).exp_m1();
        let var_ln = if s2 > 0.0 {
            cov[(ci, ci)] / (s2 * s2) - 2.0 * d * cov[(ci, ui)] / s2 + d * d * cov[(ui, ui)]
        } else {
            0.0
        };
        let sb = |s2: f64| (s2 / -(-2.0 * beta).exp_m1()).sqrt();
        let spread = (0.5 * z * var_ln.max(0.0).sqrt()).min(700.0);
        let (sb_lo, sb_hi) = if s2 > 0.0 {
            (sb(s2) * (-spread).exp(), sb(s2) * spread.exp())
        } else {
            (0.0, sb(s2_hi))
        };
        let (u_lo, u_hi) = (u - z * se(ui), u + z * se(ui));
        let values = |s2: f64, sigma_b: f64, u: f64| TermValues {
            sigma2: Some(s2),
            phi: Some((-u.exp()).exp()),
            sigma_b: Some(sigma_b),
            tau_c: Some(dt / u.exp()),
            ..TermValues::default()
        };
        let mut low = values(s2_lo, sb_lo, u_hi);
        let mut high = values(s2_hi, sb_hi, u_lo);
        // φ falls with u, τc with u: their low ends come from the high end of u.
        low.phi = Some((-u_hi.exp()).exp());
        high.phi = Some((-u_lo.exp()).exp());
        if s2 <= 0.0 {
            // At its bound the term has no shape: its φ and τc are where the search stopped,
            // with no interval; σ² and σ_b have the upper bound alone (none when not readable).
            for t in [&mut low, &mut high] {
                t.phi = None;
                t.tau_c = None;
            }
            if s2_hi.is_nan() {
                high.sigma2 = None;
                high.sigma_b = None;
            }
        }
        let wv = p.m.iter().map(|&m| s2 * gm_basis(beta, m)).collect();
        terms.push(Term {
            kind: TermKind::Gm,
            value: values(s2, sb(s2), u),
            low,
            high,
            wv,
            at_bound: s2 <= 0.0,
        });
    }
    terms
}

/// The point values of each term of an estimate (no intervals).
pub(crate) fn point_values(spec: &Spec, e: &Estimate, dt: f64) -> Vec<TermValues> {
    let q = e.c.len() + e.u.len();
    let zero = DMatrix::zeros(q, q);
    let p = Problem {
        m: Vec::new(),
        nu: Vec::new(),
        var0: Vec::new(),
        grid: Grid::new(&[], &[]),
        efficiency: 1.0,
        u_box: (0.0, 0.0),
    };
    report_terms(&p, spec, e, &zero, &[], dt, 0.0)
        .into_iter()
        .map(|t| t.value)
        .collect()
}

/// Everything reported for one estimate.
fn build_fit(
    p: &Problem,
    spec: &Spec,
    e: &Estimate,
    wv: &WaveletVariance,
    z: f64,
) -> Result<GmwmFit> {
    let noise = model_covariance(p, spec, e);
    let omega = full_covariance(p, spec, e, &noise);
    let (d, free) = jacobian(p, spec, e);
    let cov = parameter_covariance(&d, &free, &e.weights, &omega);
    let upper = upper_bounds(p, spec, e, &d, &free, z);
    let nu = implied(p, spec, &e.c, &e.u);
    let gof = gmwm_gof(p, &nu, &d, &free, &e.weights, &noise, &omega)?;
    Ok(GmwmFit {
        model: spec.kinds(),
        terms: report_terms(p, spec, e, &cov, &upper, 1.0 / wv.rate, z),
        white_noise: white_noise(spec, e, &cov, 1.0 / wv.rate, z),
        objective: e.objective,
        gof,
        implied: Implied {
            tau: wv.tau.clone(),
            wv: nu,
        },
        confidence: {
            use statrs::distribution::{ContinuousCDF, Normal};
            2.0 * Normal::standard().cdf(z) - 1.0
        },
        candidates: None,
        wavelet: wv.clone(),
    })
}

/// WVIC of an estimate on the log residuals, under the common data weighting (see the module
/// notes): `(criterion, distance)`.
pub(crate) fn wvic(p: &Problem, spec: &Spec, e: &Estimate) -> (f64, f64) {
    let n = p.nu.len();
    let nu: Vec<f64> = implied(p, spec, &e.c, &e.u)
        .iter()
        .map(|v| v.max(1e-300))
        .collect();
    // The noise's covariance alone: the drift's cross term is as large as the candidate's
    // random walk makes it, so with it the true QN + WN + RW + DR paid a penalty its rivals
    // without a walk did not (QN + WN + DR + GM chosen instead); the mode it adds lies along
    // the drift's column, which every candidate with a drift fits alike.
    let omega = model_covariance(p, spec, e);
    let residuals = log_residuals(p, &nu, &omega);
    // η_j/2 = ν̂_j²/Var ν̂_j, the inverse variance of ln ν̂_j.
    let w: Vec<f64> = (0..n).map(|j| p.nu[j] * p.nu[j] / p.var0[j]).collect();
    let distance: f64 = (0..n).map(|j| w[j] * residuals[j].powi(2)).sum();
    let (d, free) = jacobian(p, spec, e);
    let index: Vec<usize> = (0..free.len()).filter(|&i| free[i]).collect();
    let d_rel = DMatrix::from_fn(n, index.len(), |j, i| d[(j, index[i])] / nu[j]);
    let omega_rel = DMatrix::from_fn(n, n, |j, k| omega[(j, k)] / (nu[j] * nu[k]));
    let wd = DMatrix::from_diagonal(&DVector::from_column_slice(&w)) * &d_rel;
    let (a_inv, _) = pinv_psd(&(d_rel.transpose() * &wd));
    // tr(W P Ω_r) = tr(A⁺ (W D_r)ᵀ Ω_r (W D_r)).
    let penalty = 2.0 * (a_inv * (wd.transpose() * omega_rel * &wd)).trace();
    (distance + penalty, distance)
}

/// The 63 candidate models of `'auto'`.
pub(crate) fn candidates() -> Vec<Vec<TermKind>> {
    let linear = [TermKind::Qn, TermKind::Wn, TermKind::Rw, TermKind::Dr];
    let mut all = Vec::new();
    for g in 0..=3 {
        for mask in 0..16usize {
            if mask == 0 && g == 0 {
                continue;
            }
            let mut terms: Vec<TermKind> = (0..4)
                .filter(|i| mask >> i & 1 == 1)
                .map(|i| linear[i])
                .collect();
            terms.extend(std::iter::repeat_n(TermKind::Gm, g));
            all.push(terms);
        }
    }
    all
}

/// Fits a GMWM model to rate samples `y` (see the module notes).
///
/// ```
/// use gyrokit::noise::{fit_gmwm, GmwmOptions, ModelChoice, TermKind};
/// use gyrokit::noise::simulate::{simulate, Component};
/// let truth = [Component::Wn { sigma2: 1.0 }, Component::Gm { phi: 0.99, sigma2: 0.01 }];
/// let y = simulate(&truth, 100_000, 3)?;
/// let options = GmwmOptions {
///     rate: Some(100.0),
///     model: ModelChoice::Terms(vec![TermKind::Wn, TermKind::Gm]),
///     ..GmwmOptions::default()
/// };
/// let fit = fit_gmwm(&y, &options)?;
/// let tau_c = fit.terms[1].value.tau_c.unwrap_or(0.0);
/// assert!((tau_c - 0.995).abs() < 0.3, "{tau_c}"); // Δt/β = 0.01 s / 0.01005
/// # Ok::<(), gyrokit::Error>(())
/// ```
///
/// # Errors
/// As [`wavelet_variance`]; [`Error::InvalidOption`] for a model with no terms, a linear term
/// twice, more parameters than scales less one, or a confidence outside (0, 1);
/// [`Error::InvalidInput`] for a constant record.
pub fn fit_gmwm(y: &[f64], options: &GmwmOptions) -> Result<GmwmFit> {
    let rate = check_rate(options.rate)?;
    check_open("confidence", options.confidence, 0.0, 1.0)?;
    let wv = wavelet_variance(
        y,
        &WaveletOptions {
            rate: Some(rate),
            robust: options.robust,
            confidence: options.confidence,
            efficiency: options.efficiency,
        },
    )?;
    if wv.wv.iter().all(|&v| v <= 0.0) {
        return Err(Error::InvalidInput {
            what: "noise::fit_gmwm",
            message: format!(
                "y is constant ({} values): there is no noise to model",
                y.len()
            ),
        });
    }
    let p = Problem::new(&wv);
    let z = normal_quantile(0.5 + 0.5 * options.confidence);
    let scales = p.m.len();
    match &options.model {
        ModelChoice::Terms(terms) => {
            let spec = Spec::new(terms)?;
            if spec.parameters() + 1 > scales {
                return Err(Error::InvalidOption {
                    name: "model".into(),
                    message: format!(
                        "{} parameters, but {} samples give {scales} scales (at least one more needed)",
                        spec.parameters(),
                        y.len()
                    ),
                });
            }
            let e = estimate(&p, &spec, options.seed);
            let mut fit = build_fit(&p, &spec, &e, &wv, z)?;
            if options.bootstrap > 0 {
                super::bootstrap::intervals(&mut fit, &spec, &e, y.len(), options)?;
            }
            Ok(fit)
        }
        ModelChoice::Auto(_) => auto(&p, &wv, y.len(), options, z),
    }
}

/// `'auto'`: every candidate, ranked by WVIC.
fn auto(
    p: &Problem,
    wv: &WaveletVariance,
    n: usize,
    options: &GmwmOptions,
    z: f64,
) -> Result<GmwmFit> {
    let mut ranked: Vec<(f64, f64, Spec, Estimate)> = Vec::new();
    for terms in candidates() {
        let spec = Spec::new(&terms)?;
        if spec.parameters() + 1 > p.m.len() {
            continue;
        }
        let e = estimate(p, &spec, options.seed);
        // A parameter at its bound: the same fit as a smaller candidate (a GM at an end of its
        // τc range is a white noise or a random walk).
        let edge = |u: &f64| *u <= p.u_box.0 + 1e-6 || *u >= p.u_box.1 - 1e-6;
        if e.c.iter().any(|&c| c <= 0.0) || e.u.iter().any(edge) {
            continue;
        }
        let (criterion, distance) = wvic(p, &spec, &e);
        if criterion.is_finite() {
            ranked.push((criterion, distance, spec, e));
        }
    }
    ranked.sort_by(|a, b| {
        a.0.total_cmp(&b.0)
            .then(a.2.parameters().cmp(&b.2.parameters()))
    });
    let Some(lowest) = ranked.first().map(|r| r.0) else {
        return Err(Error::InvalidInput {
            what: "noise::fit_gmwm",
            message: format!("no candidate model could be fitted to {n} samples"),
        });
    };
    let supported = |criterion: f64| criterion <= lowest + SUPPORTED_WITHIN;
    // Parsimony: the fewest parameters among the supported, then the lower WVIC.
    let chosen = (0..ranked.len())
        .filter(|&i| supported(ranked[i].0))
        .min_by_key(|&i| (ranked[i].2.parameters(), i))
        .unwrap_or(0);
    let (_, _, spec, e) = &ranked[chosen];
    let mut fit = build_fit(p, spec, e, wv, z)?;
    if options.bootstrap > 0 {
        super::bootstrap::intervals(&mut fit, spec, e, n, options)?;
    }
    fit.candidates = Some(
        ranked
            .iter()
            .map(|(wvic, distance, spec, _)| Candidate {
                model: spec.kinds(),
                wvic: *wvic,
                objective: *distance,
                supported: supported(*wvic),
            })
            .collect(),
    );
    Ok(fit)
}

/// The standard normal quantile.
pub(crate) fn normal_quantile(p: f64) -> f64 {
    use statrs::distribution::{ContinuousCDF, Normal};
    Normal::standard().inverse_cdf(p)
}
