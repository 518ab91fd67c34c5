//! Noise models from the Haar wavelet variance: the wavelet variance itself (classical and
//! robust), the Generalized Method of Wavelet Moments (GMWM) with quantization (QN), white
//! (WN), random-walk (RW), drift (DR) and first-order Gauss–Markov (GM) terms, automatic model
//! selection by WVIC, a χ² goodness-of-fit verdict, and robust outlier detection.
//!
//! - [`wavelet`]: `ν̂²_j`, τ_j = 2^(j−1)/rate, = oadev²/2 at the same τ; χ² intervals.
//! - [`terms`]: each term's ν²(m) in closed form and its spectral density.
//! - [`covariance`]: `Cov(ν̂²_j, ν̂²_k)` for a spectral density.
//! - [`gmwm`]: the estimator, its intervals, the verdict and `'auto'`.
//! - [`outliers`]: MAD-based detection, removal, winsorising.
//! - [`simulate`]: seeded composites, for tests.
//!
//! References: Percival & Walden, *Wavelet Methods for Time Series Analysis* (2000), ch. 8;
//! Guerrier, Skaloud, Stebler & Victoria-Feser, "Wavelet-variance-based estimation for composite
//! stochastic processes", JASA 108 (2013); Guerrier, Molinari & Victoria-Feser, "Estimation of
//! time series models via robust wavelet variance", Austrian J. Stat. 43 (2014); Guerrier,
//! Molinari & Stebler, "Theoretical limitations of Allan variance-based regression for time
//! series model estimation", IEEE SPL 23 (2016); the R packages gmwm and simts (read, not
//! ported line by line).

pub mod bootstrap;
pub mod covariance;
pub mod gmwm;
pub mod outliers;
pub mod simulate;
pub mod solve;
pub mod terms;
pub mod wavelet;

pub use gmwm::{
    fit_gmwm, goodness_of_fit, goodness_of_fit_projected, Candidate, GmwmFit, GmwmOptions, Gof,
    Implied, ModelChoice, Term, TermValues,
};
pub use outliers::{detect_outliers, OutlierAction, OutlierMethod, OutlierOptions, Outliers};
pub use terms::TermKind;
pub use wavelet::{wavelet_variance, WaveletOptions, WaveletVariance};
