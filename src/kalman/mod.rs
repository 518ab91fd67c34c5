//! Kalman filters for an ARMA-modelled gyro error observed in white noise: `z(k) = x(k) + v(k)`,
//! `x ~ ARMA(p, q)`, `v ~ N(0, R)` (Section 3 of the paper, with its garbled equations corrected as
//! `docs/filters.md` writes them out), for every (p, q).
//!
//! - [`Method::Classic`]: the ordinary Kalman filter on the paper's companion form (eq. 5),
//!   state `X_k = [x(k), …, x(k-d+1)]`, `d = max(p, 1)`, `Φ` the companion matrix of φ, process
//!   noise `W_k = e₁(ε(k) + Σθ_j ε(k-j))` with `Q = σ²(1 + Σθ_j²) e₁e₁ᵀ`, its correlation over
//!   time ignored.
//! - [`Method::Colored`]: the corrected coloured-noise recursion (eqs. 19, 21, 22, 24),
//!   generalised from MA(1) to MA(q) process noise: the prediction adds the projection of `W_k`
//!   on the last q innovations, whose cross-covariances with the state are carried along
//!   (see [`companion`] and `docs/filters.md`). For q = 1 it is the corrected recursion
//!   `x̂_{k|k-1} = Φ x̂_{k-1|k-1} + M Hᵀ S_{k-1}⁻¹ e_{k-1}`, `C_{k-1} = (I - K_{k-1} H) Mᵀ`,
//!   `P_{k|k-1} = Φ P_{k-1|k-1} Φᵀ + Q + Φ C_{k-1} + C_{k-1}ᵀ Φᵀ - M Hᵀ S_{k-1}⁻¹ H Mᵀ`.
//!   With fixed Q, M, R this is the optimal linear filter: it equals [`Method::Exact`] to
//!   rounding (tested for p = 0…4, q = 0…3).
//! - [`Method::Adaptive`]: the paper's "improved" filter: `colored` with the gain of eq. (23)
//!   divided by `α_k = (1 - ρᵏ)/(1 - ρ)` (k from 1), Q estimated by eq. (25) (Sage–Husa,
//!   `d_k = 1/k`, with `Φ P_{k-1|k-1} Φᵀ` where the print has a scalar) from `Q₀ = σ² I`
//!   (eq. 26, σ² the ARMA residual variance), and `M̂_l = s_l Q̂` for every lag l ≤ q, `s_l` the
//!   MA's autocorrelation at lag l (for q = 1, `s₁ = θ₁/(1 + θ₁²)`: the paper's rule). The plain
//!   update loses positive definiteness; Q̂ is replaced at every step by the nearest symmetric
//!   PSD matrix (negative eigenvalues clipped to zero), and so is the predicted covariance
//!   (`q_clipped`, `p_clipped` count the steps). Those are the paper's rules as the
//!   corrected reading keeps them ([`Guard::Paper`]). They diverge on common records: once the predicted variance
//!   is clipped to zero, `S = R` and the prediction's innovation feedback `M̂ Hᵀ/S` exceeds 1,
//!   so each innovation is a multiple of the last. The default, [`Guard::Floor`], also keeps
//!   `P(k|k-1)[0,0] ≥ σ̂² = Q̂[0,0]/(1 + Σθ²)`, the variance of the part of the noise that no
//!   past data can predict (the `ε(k)` in `w(k)`); the optimal filter meets that bound on its
//!   own, and with it the feedback of an MA(1) is at most |θ₁| < 1 (`p_floored` counts the
//!   steps where it acted); it also bounds the state prediction's frozen closed loop, its
//!   spectral radius (`companion::loop_scale`) and its DC gain (`companion::dc_limit`:
//!   within [0, 1], where every optimal filter's lies; `dc_held`). R is the caller's ([`MeasurementNoise`]). Note that
//!   `α_k → 1/(1 - ρ)` shrinks the gain: the output is smoothed harder, which lowers its variance
//!   whether or not it is closer to the truth.
//! - [`Method::Exact`]: the ordinary Kalman filter on the exact ARMA state space
//!   ([`crate::arma::state_space`], Harvey's form, any p, q), with the log-likelihood; and
//!   [`smooth`], its Rauch–Tung–Striebel smoother, and [`riccati_bound`], its steady-state error
//!   variance: the bound every method is judged by.
//!
//! All start from `x̂_{0|-1} = 0` and the stationary covariance of the state. `estimate[k]` is
//! `x̂(k|k)`, `variance[k]` the filter's own `P(k|k)[0,0]`, `innovation_variance[k] = S_k`: the
//! error and innovation variances for `exact` and `colored`, close to them for `classic`, and
//! far below the real ones for `adaptive` (see [`FilterOutput`]).
//! The dense forms (nalgebra `DMatrix`) are the obviously-correct ones; filters of state
//! dimension up to [`fast::MAX_DIM`] run on the fixed-size path of [`fast`] unless
//! [`Path::Dense`] is asked for, and the tests compare the two.
//!
//! The measurement-noise variance R is given, eq. (27)'s ([`paper_measurement_noise`]), or the
//! maximum-likelihood one of [`noise`] (the model statsmodels fits as
//! `SARIMAX(order=(p, 0, q), measurement_error=True)`); every output says which
//! (`r`, `r_source`).

pub mod companion;
pub mod fast;
pub mod noise;
pub mod options;
mod stability;

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::arma::state_space::ArmaStateSpace;
use crate::arma::ArmaModel;
use crate::error::{Error, Result};
use crate::series::{check_series, try_with_capacity};
use companion::{Kind, Repairs, System};
pub use noise::{estimate_r, MeasurementNoise, RFit, RSource};
pub use options::{run, FilterName, KalmanOptions, RChoice};

/// Which filter.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// The ordinary Kalman filter on the companion form, the noise correlation ignored.
    Classic,
    /// The corrected coloured-noise filter (MA(q) process noise, any q).
    Colored,
    /// The coloured filter with the paper's adaptive gain and noise estimate (eqs. 23, 25–27),
    /// with weight `rho`, `0 < rho < 1`.
    Adaptive {
        /// ρ of eq. (23).
        rho: f64,
    },
    /// The ordinary Kalman filter on the exact ARMA state space.
    Exact,
}

/// Which implementation runs the recursion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Path {
    /// The fixed-size path of [`fast`] for state dimensions up to [`fast::MAX_DIM`] (the dense
    /// forms above it).
    #[default]
    Fast,
    /// The dense forms only: the oracle the fixed-size path is tested against.
    Dense,
}

/// The adaptive filter's safeguard on its predicted covariance.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Guard {
    /// Also keep `P(k|k-1)[0,0] ≥ Q̂[0,0]/(1 + Σθ²)`, the unpredictable part of the noise, the
    /// past S the projection divides by at least `σ̂² + R`, and the state prediction's frozen
    /// closed loop within `(1 + r*)/2` with its DC gain in [0, 1] (`docs/filters.md`).
    #[default]
    Floor,
    /// The paper's rules unchanged (Q̂ and P(k|k-1) kept PSD by clipping eigenvalues only), as
    /// in its Table 1; may diverge.
    Paper,
}

/// How a filter runs besides its method.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields, rename_all = "camelCase")]
pub struct FilterOptions {
    /// The measurement-noise variance R, or how to get it.
    pub r: MeasurementNoise,
    /// Fixed-size or dense recursion.
    pub path: Path,
    /// The adaptive filter's safeguard.
    pub guard: Guard,
}

impl Default for FilterOptions {
    fn default() -> Self {
        FilterOptions {
            r: MeasurementNoise::Paper { fraction: 0.1 },
            path: Path::Fast,
            guard: Guard::Floor,
        }
    }
}

/// What a filter returns (its series are bulk: `Float64Array`s in JS).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct FilterOutput {
    /// `x̂(k|k)`.
    #[serde(serialize_with = "crate::series::bulk")]
    pub estimate: Vec<f64>,
    /// `e_k = z_k - x̂(k|k-1)`.
    #[serde(serialize_with = "crate::series::bulk")]
    pub innovations: Vec<f64>,
    /// `S_k`, the filter's own variance of `e_k`: the true one for `exact` and `colored`;
    /// close to it for `classic` (which ignores the noise's correlation); for `adaptive` only
    /// what its gain is computed from, not the variance its innovations have (on a model fitted
    /// to MTi-G X their variance was 177 times S).
    #[serde(serialize_with = "crate::series::bulk")]
    pub innovation_variance: Vec<f64>,
    /// `P(k|k)[0,0]`, the filter's own covariance of `x̂(k|k)`'s error. For `exact` and
    /// `colored` it is the error variance (their mean square error against the truth matches it
    /// to 1 %, and smoothed, `P(k|N)[0,0]`); for `classic` within about 2 %; for `adaptive` it is
    /// not an error variance at all: its α-shrunk gain and Q̂ understate the real mean square
    /// error 3 to 7760 times on simulated records (`docs/filters.md`).
    #[serde(serialize_with = "crate::series::bulk")]
    pub variance: Vec<f64>,
    /// `-½ Σ (ln 2π + ln S_k + e_k²/S_k)` (the exact filter only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub log_likelihood: Option<f64>,
    /// Steps at which the adaptive filter's Q̂ had a negative eigenvalue clipped to zero.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub q_clipped: Option<usize>,
    /// Steps at which the adaptive filter's predicted covariance had one clipped (a Q̂ that moved
    /// faster than M̂ = s Q̂ can follow makes the recursion leave the PSD cone).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub p_clipped: Option<usize>,
    /// Steps at which [`Guard::Floor`] raised `P(k|k-1)[0,0]` to `Q̂[0,0]/(1 + Σθ²)` (adaptive
    /// only; `Some(0)` under [`Guard::Paper`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub p_floored: Option<usize>,
    /// Times [`Guard::Floor`] raised a past innovation variance that the noise projection
    /// divides by to `σ̂² + R` for the current Q̂ (adaptive only; `Some(0)` under
    /// [`Guard::Paper`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub s_floored: Option<usize>,
    /// Steps at which [`Guard::Floor`] shrank the noise projection's weights so that the state
    /// prediction's closed loop stays within `(1 + r*)/2`, r* the exact filter's steady
    /// closed-loop radius ([`steady_loop_radius`]), at most 0.9999, and its DC gain within
    /// [0, 1] (adaptive only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub loop_shrunk: Option<usize>,
    /// Steps at which the weights at full size would have put the frozen loop's DC gain (from z
    /// to x̂(k|k)) outside [0, 1], where every optimal filter's lies, and [`Guard::Floor`] held it
    /// there (adaptive only; `Some(0)` under [`Guard::Paper`]). On the differenced gyro records
    /// (an MA root near 1) the weights alone gave DC gains down to −7.5: slow content amplified
    /// with its sign flipped.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dc_held: Option<usize>,
    /// The mean over the steps of the adaptive filter's frozen loop's DC gain, from z to
    /// x̂(k|k), with the noise projection's weights as applied (adaptive only, under either
    /// guard). Every optimal filter's lies in [0, 1] (the exact filter's was 0.87–0.88 on the
    /// differenced real records); under [`Guard::Floor`] the adaptive filter's is held there, and
    /// outside it slow content comes out amplified or with its sign flipped.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dc_gain: Option<f64>,
    /// Why the output may not be what the caller expects, though the filter ran: z's mean is
    /// large against its spread ([`offset_warning`]). Absent when there is nothing to say.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub warning: Option<String>,
    /// The measurement-noise variance the filter used.
    pub r: f64,
    /// Where it came from.
    pub r_source: RSource,
    /// The model the filter ran on (re-estimated with R by [`MeasurementNoise::Mle`] with
    /// `joint`, else the caller's).
    pub model: ArmaModel,
}

/// The measurement-noise variance of the paper's eq. (27): `R = (1/N) Σ (r z(k))²`. Where the
/// plain sum overflows or vanishes, it is taken relative to the largest |r z(k)|, so that a
/// finite R is found whenever one exists (∞ or 0 then mean that R itself leaves f64).
pub fn paper_measurement_noise(z: &[f64], r: f64) -> f64 {
    let n = z.len().max(1) as f64;
    let plain = z.iter().map(|v| (r * v).powi(2)).sum::<f64>() / n;
    if plain.is_finite() && plain > 0.0 {
        return plain;
    }
    let scale = z.iter().map(|v| (r * v).abs()).fold(0.0, f64::max);
    if !(scale.is_finite() && scale > 0.0) {
        return plain;
    }
    let relative = z.iter().map(|v| (r * v / scale).powi(2)).sum::<f64>() / n;
    // √relative·scale, squared: the order keeps a representable R from overflowing on the way.
    let root = relative.sqrt() * scale;
    root * root
}

/// Runs `method` on the measurements `z` for `model` with measurement-noise variance `r`
/// (given), on the fast path, with the default adaptive safeguard.
///
/// ```
/// use gyrokit::arma::{simulate::simulate_arma, ArmaModel};
/// use gyrokit::kalman::{filter, Method};
/// // The paper's ARMA(3, 1), observed in white noise of variance 2.
/// let model = ArmaModel { ar: vec![-0.5671, -0.2613, -0.0697], ma: vec![-0.9963], sigma2: 5.812 };
/// let x = simulate_arma(&model, 2000, 1)?;
/// let mut rng = gyrokit::random::Rng::new(2);
/// let z: Vec<f64> = x.iter().map(|v| v + 2f64.sqrt() * rng.normal()).collect();
/// let colored = filter(&z, &model, Method::Colored, 2.0)?;
/// let exact = filter(&z, &model, Method::Exact, 2.0)?;
/// // The corrected coloured-noise filter is the optimal one.
/// let gap = colored.estimate.iter().zip(&exact.estimate).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
/// assert!(gap < 1e-9);
/// # Ok::<(), gyrokit::Error>(())
/// ```
///
/// # Errors
/// [`Error::InvalidInput`] for a non-stationary model, non-finite measurements, or a filter
/// that diverged (the message names the cause and the setting that makes it run);
/// [`Error::InvalidOption`] for `r ≤ 0` or `ρ ≤ 0`.
pub fn filter(z: &[f64], model: &ArmaModel, method: Method, r: f64) -> Result<FilterOutput> {
    filter_with(
        z,
        model,
        method,
        &FilterOptions {
            r: MeasurementNoise::Given(r),
            ..FilterOptions::default()
        },
    )
}

/// [`filter`] on the dense forms only (the oracle the fixed-size path is tested against).
///
/// # Errors
/// As [`filter`].
pub fn filter_dense(z: &[f64], model: &ArmaModel, method: Method, r: f64) -> Result<FilterOutput> {
    filter_with(
        z,
        model,
        method,
        &FilterOptions {
            r: MeasurementNoise::Given(r),
            path: Path::Dense,
            ..FilterOptions::default()
        },
    )
}

/// Runs `method` on `z` for `model`, R and the path as `options` say.
///
/// # Errors
/// As [`filter`], and those of [`estimate_r`] for [`MeasurementNoise::Mle`].
pub fn filter_with(
    z: &[f64],
    model: &ArmaModel,
    method: Method,
    options: &FilterOptions,
) -> Result<FilterOutput> {
    check_series("kalman::filter", "z", z, 1)?;
    let (r, r_source, model) = noise::resolve(z, model, &options.r)?;
    check_r(r)?;
    let kind = match method {
        Method::Exact => {
            let mut out = exact(z, &model, r, options.path)?;
            out.set_source(r, r_source, model);
            out.warning = offset_warning(z, r_source);
            return Ok(out);
        }
        // ρ ≥ 1 makes the weight (1 − ρᵏ)/(1 − ρ) of eq. (23) grow without bound.
        Method::Adaptive { rho } if !(rho > 0.0 && rho < 1.0) => {
            return Err(Error::InvalidOption {
                name: "rho".into(),
                message: format!("the weight of eq. (23) must satisfy 0 < ρ < 1, found {rho}"),
            })
        }
        Method::Adaptive { rho } => Kind::Adaptive {
            rho,
            guard: options.guard,
        },
        Method::Classic => Kind::Classic,
        Method::Colored => Kind::Colored,
    };
    let system = System::new(&model, kind)?.with_loop_bound(&model, r)?;
    let mut out = match options.path {
        Path::Fast => fast::companion(z, &system, r)?,
        Path::Dense => companion::dense(z, &system, r)?,
    };
    out.set_source(r, r_source, model);
    out.warning = offset_warning(z, r_source);
    Ok(out)
}

/// How large z's mean may be against its standard deviation before the output carries a
/// warning: at 0.1, eq. (27)'s R is 1 % above what the spread alone gives.
pub const OFFSET_RATIO: f64 = 0.1;

/// The warning for a z whose mean is more than [`OFFSET_RATIO`] of its standard deviation: the
/// model has no mean term, so the filters take the offset for signal (x̂ follows it with the
/// filter's DC gain), and eq. (27), `R = mean((r z)²)`, counts the mean² into R. `None` for a
/// z of fewer than 2 values or a mean within the ratio.
pub fn offset_warning(z: &[f64], source: RSource) -> Option<String> {
    let d = crate::series::describe(z).ok()?;
    if d.mean.abs() <= OFFSET_RATIO * d.std || !d.std.is_finite() {
        return None;
    }
    let r_part = if source == RSource::Paper {
        format!(
            " and eq. (27) counts the mean² into R ({:.0} % of it)",
            100.0 * d.mean * d.mean / (d.mean * d.mean + d.variance)
        )
    } else {
        String::new()
    };
    Some(format!(
        "z's mean ({:e}) is {:.2} of its standard deviation ({:e}): the ARMA model has no mean \
         term, so the filter takes the offset for signal{r_part}; remove the mean (demean z) first",
        d.mean,
        d.mean.abs() / d.std,
        d.std
    ))
}

/// A positive, finite measurement-noise variance.
fn check_r(r: f64) -> Result<()> {
    if !(r > 0.0 && r.is_finite()) {
        return Err(Error::InvalidOption {
            name: "r".into(),
            message: format!("the measurement-noise variance must be positive, found {r}"),
        });
    }
    Ok(())
}

/// What is known about a companion filter when it diverges.
pub(crate) struct Divergence {
    /// ρ and the guard, for the adaptive filter.
    adaptive: Option<(f64, Guard)>,
    /// The first step at which the predicted covariance was repaired.
    first_repair: Option<usize>,
    /// R.
    r: f64,
    /// The variance of the model's process noise (σ²(1 + Σθ²), or Q̂₀'s σ²).
    noise: f64,
}

impl Divergence {
    fn of(sys: &System, repairs: &Repairs, r: f64) -> Self {
        Divergence {
            adaptive: sys.adaptive(),
            first_repair: repairs.first,
            r,
            noise: sys.q0[(0, 0)],
        }
    }

    fn plain(r: f64, model: &ArmaModel) -> Self {
        Divergence {
            adaptive: None,
            first_repair: None,
            r,
            noise: model.sigma2 * (1.0 + model.ma.iter().map(|t| t * t).sum::<f64>()),
        }
    }

    /// Whether the variances themselves are beyond what f64 products survive (1e150).
    fn overflowed(&self) -> bool {
        !(self.noise <= 1e150 && self.r <= 1e150)
    }
}

/// The one-line error of a filter whose estimates stopped being finite at step `k`: the cause
/// and what makes it run. Not R by maximum likelihood: it is refused on the real records
/// (the likelihood rises to R = 0), and it cannot help where σ² or R overflowed.
fn diverged(k: usize, why: Divergence) -> Error {
    let r = why.r;
    let message = if why.overflowed() {
        let filter = if why.adaptive.is_some() {
            "the adaptive filter"
        } else {
            "the filter"
        };
        format!(
            "{filter} diverged at step {k}: the noise variance {:e} and R = {r:e} are so large \
             that its covariances overflow f64; rescale z (and with it σ² and R) to values \
             near 1",
            why.noise
        )
    } else {
        diverged_within_range(k, &why)
    };
    Error::InvalidInput {
        what: "kalman::filter",
        message,
    }
}

/// [`diverged`]'s message where the variances are within range.
fn diverged_within_range(k: usize, why: &Divergence) -> String {
    let r = why.r;
    match why.adaptive {
        Some((_, Guard::Paper)) => {
            let from = why
                .first_repair
                .map_or(String::new(), |j| format!(" from step {j}"));
            format!(
                "the adaptive filter (the paper's rules) diverged at step {k}: its predicted \
                 variance was clipped to zero{from}, so S = R = {r:e} and the prediction's \
                 innovation feedback M̂/S exceeded 1, multiplying each innovation by it; set \
                 guard 'floor' (the default) to run it"
            )
        }
        Some((rho, Guard::Floor)) => format!(
            "the adaptive filter diverged at step {k}: the noise estimate Q̂ of eq. (25) grew \
             without bound with R = {r:e} and ρ = {rho}; the colored and exact filters, whose \
             noise is the model's, do not estimate Q̂ and run on these data"
        ),
        None => format!(
            "the filter diverged at step {k}: its estimates are no longer finite with \
             R = {r:e} and noise variance {:e}; check the model (a root on or near the unit \
             circle) and the scale of z",
            why.noise
        ),
    }
}

/// The symmetric part of `a` with negative eigenvalues set to zero, and whether any were.
fn nearest_psd(a: &DMatrix<f64>) -> (DMatrix<f64>, bool) {
    let symmetric = (a + a.transpose()) * 0.5;
    let eigen = symmetric.clone().symmetric_eigen();
    if eigen.eigenvalues.iter().all(|&l| l >= 0.0) {
        return (symmetric, false);
    }
    let clipped = eigen.eigenvalues.map(|l| l.max(0.0));
    let v = &eigen.eigenvectors;
    (v * DMatrix::from_diagonal(&clipped) * v.transpose(), true)
}

/// The steady-state error variance of the exact filter, `P∞(k|k)[0,0]`: the Riccati recursion
/// `P ← T (P - P Zᵀ Z P / (Z P Zᵀ + R)) Tᵀ + σ² R Rᵀ` iterated from the stationary covariance
/// until it settles (relative change below 1e-14). No linear filter of `z` can estimate x(k)
/// from z(0…k) with a smaller mean square error: the bound the other methods are judged by.
///
/// # Errors
/// As [`filter`].
pub fn riccati_bound(model: &ArmaModel, r: f64) -> Result<f64> {
    check_r(r)?;
    Ok(steady_riccati(model, r)?.filtered[(0, 0)])
}

/// The exact filter's steady state: its transition, predicted and filtered covariances.
struct SteadyState {
    transition: DMatrix<f64>,
    predicted: DMatrix<f64>,
    filtered: DMatrix<f64>,
}

/// The Riccati recursion of [`riccati_bound`] iterated until `P(k|k)[0,0]` settles.
fn steady_riccati(model: &ArmaModel, r: f64) -> Result<SteadyState> {
    let ss = ArmaStateSpace::new(model)?;
    let n = ss.dim;
    let t = ss.transition();
    let rr = DVector::from_column_slice(&ss.r);
    let q = &rr * rr.transpose() * ss.sigma2;
    let mut p = DMatrix::from_row_slice(n, n, &ss.stationary_covariance()?);
    let mut previous = f64::INFINITY;
    for _ in 0..1_000_000 {
        let s = p[(0, 0)] + r;
        let column = p.column(0).clone_owned();
        let filtered = &p - &column * column.transpose() / s;
        let value = filtered[(0, 0)];
        if (value - previous).abs() <= 1e-14 * value.abs() || !value.is_finite() {
            return Ok(SteadyState {
                transition: t,
                predicted: p,
                filtered,
            });
        }
        previous = value;
        p = &t * &filtered * t.transpose() + &q;
    }
    let filtered = &p - p.column(0) * p.row(0) / (p[(0, 0)] + r);
    Ok(SteadyState {
        transition: t,
        predicted: p,
        filtered,
    })
}

/// The spectral radius of the optimal (exact) filter's steady closed loop `T (I − K H)`,
/// `K = P Hᵀ / (H P Hᵀ + R)`: how fast the optimal filter for this model and R forgets its past.
/// The guarded adaptive filter's loop is bounded from it ([`companion::loop_bound`]).
///
/// # Errors
/// Those of the exact state space for the model.
pub fn steady_loop_radius(model: &ArmaModel, r: f64) -> Result<f64> {
    let steady = steady_riccati(model, r)?;
    let n = steady.predicted.nrows();
    let gain = steady.predicted.column(0) / (steady.predicted[(0, 0)] + r);
    let mut i_kh = DMatrix::<f64>::identity(n, n);
    for i in 0..n {
        i_kh[(i, 0)] -= gain[i];
    }
    let closed = &steady.transition * i_kh;
    let radius = closed
        .complex_eigenvalues()
        .iter()
        .map(|c| c.norm())
        .fold(0.0, f64::max);
    // A loop the eigenvalues cannot size (non-finite covariances) leaves the ceiling in place.
    Ok(if radius.is_finite() { radius } else { 1.0 })
}

/// The exact filter followed by the Rauch–Tung–Striebel smoother: `estimate[k] = x̂(k|N)`,
/// `variance[k] = P(k|N)[0,0]` (innovations and the likelihood are the filter's). With
/// `J_t = P_{t|t} Tᵀ P_{t+1|t}⁻¹`: `a_{t|N} = a_{t|t} + J_t (a_{t+1|N} - a_{t+1|t})`,
/// `P_{t|N} = P_{t|t} + J_t (P_{t+1|N} - P_{t+1|t}) J_tᵀ`.
///
/// # Errors
/// As [`filter`].
pub fn smooth(z: &[f64], model: &ArmaModel, r: f64) -> Result<FilterOutput> {
    check_series("kalman::smooth", "z", z, 1)?;
    check_r(r)?;
    let mut steps = try_with_capacity(z.len(), "kalman::smooth", "the smoother's steps")?;
    let mut out = exact_with(z, model, r, |step| steps.push(step))?;
    let t = ArmaStateSpace::new(model)?.transition();
    let n = steps.len();
    let mut a_s = steps[n - 1].filtered_x.clone();
    let mut p_s = steps[n - 1].filtered_p.clone();
    out.estimate[n - 1] = a_s[0];
    out.variance[n - 1] = p_s[(0, 0)];
    for k in (0..n - 1).rev() {
        let step = &steps[k];
        let next = &steps[k + 1];
        let inverse = next
            .predicted_p
            .clone()
            .try_inverse()
            .or_else(|| next.predicted_p.clone().pseudo_inverse(1e-14).ok())
            .ok_or_else(|| Error::InvalidInput {
                what: "kalman::smooth",
                message: "the predicted covariance cannot be inverted".into(),
            })?;
        let j = &step.filtered_p * t.transpose() * inverse;
        a_s = &step.filtered_x + &j * (&a_s - &next.predicted_x);
        p_s = &step.filtered_p + &j * (&p_s - &next.predicted_p) * j.transpose();
        out.estimate[k] = a_s[0];
        out.variance[k] = p_s[(0, 0)];
    }
    // As for the filter itself: a smoothed value that is not finite is an error, not a NaN
    // handed on (σ² = 1e300 overflows P in the backward pass while the filter stays finite).
    let bad = (out.estimate.iter().zip(&out.variance))
        .position(|(a, p)| !(a.is_finite() && p.is_finite()));
    if let Some(k) = bad {
        return Err(Error::InvalidInput {
            what: "kalman::smooth",
            message: format!(
                "the smoother's estimate at step {k} is not finite: {}",
                overflow_advice(model, r).unwrap_or_else(|| {
                    "its covariances left f64 (a model root near the unit circle?); filter \
                     without smoothing, or check the model"
                        .into()
                })
            ),
        });
    }
    Ok(out)
}

/// What to say when the model's or R's scale is what overflowed: σ² (times the MA's gain) or R
/// beyond 1e150, whose products in P leave f64; `None` otherwise.
fn overflow_advice(model: &ArmaModel, r: f64) -> Option<String> {
    let scale = model.sigma2 * (1.0 + model.ma.iter().map(|t| t * t).sum::<f64>());
    (scale > 1e150 || r > 1e150 || !scale.is_finite()).then(|| {
        format!(
            "σ² = {:e} and R = {r:e} are so large that the covariances overflow f64; rescale z \
             (and with it σ² and R) to values near 1",
            model.sigma2
        )
    })
}

/// One step of the exact filter, kept for the smoother.
struct Step {
    predicted_x: DVector<f64>,
    predicted_p: DMatrix<f64>,
    filtered_x: DVector<f64>,
    filtered_p: DMatrix<f64>,
}

/// The ordinary Kalman filter on the exact (Harvey) state space with measurement noise.
fn exact(z: &[f64], model: &ArmaModel, r: f64, path: Path) -> Result<FilterOutput> {
    let ss = ArmaStateSpace::new(model)?;
    if path == Path::Fast && ss.dim <= fast::MAX_DIM {
        let rr = DVector::from_column_slice(&ss.r);
        let q = &rr * rr.transpose() * ss.sigma2;
        let t = ss.transition();
        let p0 = DMatrix::from_row_slice(ss.dim, ss.dim, &ss.stationary_covariance()?);
        let out = fast::exact(z, &t, &q, &p0, r)?;
        return match out.estimate.iter().position(|v| !v.is_finite()) {
            Some(k) => Err(diverged(k, Divergence::plain(r, model))),
            None => Ok(out),
        };
    }
    exact_with(z, model, r, |_| {})
}

/// [`exact`], handing every step to `keep`.
fn exact_with(
    z: &[f64],
    model: &ArmaModel,
    r: f64,
    mut keep: impl FnMut(Step),
) -> Result<FilterOutput> {
    let ss = ArmaStateSpace::new(model)?;
    let n = ss.dim;
    let t = ss.transition();
    let rr = DVector::from_column_slice(&ss.r);
    let q = &rr * rr.transpose() * ss.sigma2;
    let identity = DMatrix::<f64>::identity(n, n);
    let h = DMatrix::from_fn(1, n, |_, j| if j == 0 { 1.0 } else { 0.0 });
    let mut a = DVector::<f64>::zeros(n);
    let mut p = DMatrix::from_row_slice(n, n, &ss.stationary_covariance()?);
    let mut out = FilterOutput::with_capacity(z.len())?;
    out.model = model.clone();
    let mut sum = 0.0;
    for &zk in z {
        let e = zk - a[0];
        let s = p[(0, 0)] + r;
        let gain = p.column(0).clone_owned() / s;
        let filtered = &a + &gain * e;
        let i_kh = &identity - &gain * &h;
        let filtered_p = &i_kh * &p * i_kh.transpose() + &gain * gain.transpose() * r;
        out.push(filtered[0], e, s, filtered_p[(0, 0)]);
        sum += s.ln() + e * e / s;
        let next_a = &t * &filtered;
        let next_p = &t * &filtered_p * t.transpose() + &q;
        keep(Step {
            predicted_x: a,
            predicted_p: p,
            filtered_x: filtered,
            filtered_p,
        });
        a = next_a;
        p = next_p;
    }
    out.log_likelihood = Some(-0.5 * (z.len() as f64 * (2.0 * std::f64::consts::PI).ln() + sum));
    Ok(out)
}

impl FilterOutput {
    /// Room for `n` steps, reserved fallibly: running out of memory (four series of n values) is
    /// an error naming the size.
    fn with_capacity(n: usize) -> Result<Self> {
        let reserve = || try_with_capacity(n, "kalman::filter", "the filter's output series");
        Ok(FilterOutput {
            estimate: reserve()?,
            innovations: reserve()?,
            innovation_variance: reserve()?,
            variance: reserve()?,
            log_likelihood: None,
            q_clipped: None,
            p_clipped: None,
            p_floored: None,
            s_floored: None,
            loop_shrunk: None,
            dc_held: None,
            dc_gain: None,
            warning: None,
            r: f64::NAN,
            r_source: RSource::Given,
            model: ArmaModel {
                ar: Vec::new(),
                ma: Vec::new(),
                sigma2: f64::NAN,
            },
        })
    }

    /// Records R, its source and the model.
    pub(super) fn set_source(&mut self, r: f64, source: RSource, model: ArmaModel) {
        self.r = r;
        self.r_source = source;
        self.model = model;
    }

    /// Records the adaptive filter's repair counts.
    fn set_repairs(&mut self, sys: &System, repairs: &Repairs) {
        if sys.adaptive().is_some() {
            self.q_clipped = Some(repairs.q_clipped);
            self.p_clipped = Some(repairs.p_clipped);
            self.p_floored = Some(repairs.p_floored);
            self.s_floored = Some(repairs.s_floored);
            self.loop_shrunk = Some(repairs.loop_shrunk);
            self.dc_held = Some(repairs.dc_held);
            self.dc_gain = repairs.dc_gain();
        }
    }

    fn push(&mut self, estimate: f64, innovation: f64, s: f64, variance: f64) {
        self.estimate.push(estimate);
        self.innovations.push(innovation);
        self.innovation_variance.push(s);
        self.variance.push(variance);
    }
}

// proptest is a dev-dependency of native builds only.
#[cfg(all(test, not(target_arch = "wasm32")))]
mod tests {
    use super::*;
    use crate::arma::state_space::partial_to_ar;
    use proptest::prelude::*;

    /// The smallest eigenvalue of the symmetric part, and the asymmetry, relative to the size.
    fn psd_defect(p: &DMatrix<f64>) -> (f64, f64) {
        let scale = p.amax().max(f64::MIN_POSITIVE);
        let asymmetry = (p - p.transpose()).amax() / scale;
        let lowest = ((p + p.transpose()) * 0.5)
            .symmetric_eigen()
            .eigenvalues
            .min();
        (lowest / scale, asymmetry)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        /// Every predicted and filtered covariance of the exact filter is symmetric PSD, and
        /// every filter's error variance is ≥ 0 with S ≥ R, for random stationary models (AR
        /// from partial autocorrelations in (-0.95, 0.95)), MA terms, noise levels and data.
        #[test]
        fn covariances_stay_symmetric_psd_at_every_step(
            partial in prop::collection::vec(-0.95f64..0.95, 1..4),
            ma in prop::collection::vec(-0.95f64..0.95, 0..3),
            log_r in -4.0f64..3.0,
            seed in 0u64..1000,
        ) {
            let model = ArmaModel { ar: partial_to_ar(&partial), ma, sigma2: 1.3 };
            let r = log_r.exp();
            let mut rng = crate::random::Rng::new(seed);
            let z: Vec<f64> = (0..300).map(|_| 3.0 * rng.normal()).collect();
            let mut worst = (0.0f64, 0.0f64);
            exact_with(&z, &model, r, |step| {
                for p in [&step.predicted_p, &step.filtered_p] {
                    let (lowest, asymmetry) = psd_defect(p);
                    worst = (worst.0.min(lowest), worst.1.max(asymmetry));
                }
            }).unwrap();
            prop_assert!(worst.0 > -1e-12, "an eigenvalue {:e}", worst.0);
            prop_assert!(worst.1 < 1e-12, "asymmetry {:e}", worst.1);
            // Every method on every model (all (p, q) now), both paths: each must run (the
            // guarded adaptive filter included), and its variances be ≥ 0 with S ≥ R.
            let methods = [Method::Exact, Method::Classic, Method::Colored, Method::Adaptive { rho: 0.7 }];
            let mut checked = 0;
            for method in methods {
                for path in [Path::Fast, Path::Dense] {
                    let options = FilterOptions { r: MeasurementNoise::Given(r), path, ..FilterOptions::default() };
                    let out = filter_with(&z, &model, method, &options);
                    prop_assert!(out.is_ok(), "{method:?} {path:?}: {:?}", out.err());
                    let out = out.unwrap();
                    prop_assert_eq!(out.estimate.len(), z.len());
                    prop_assert!(out.estimate.iter().all(|v| v.is_finite()), "{method:?}");
                    prop_assert!(out.variance.iter().all(|v| *v >= -1e-12), "{method:?}");
                    prop_assert!(out.innovation_variance.iter().all(|s| *s >= r * (1.0 - 1e-12)), "{method:?}");
                    checked += 1;
                }
            }
            prop_assert_eq!(checked, 8);
            // The paper's rules may diverge, but only with the one-line divergence message.
            let paper = FilterOptions { r: MeasurementNoise::Given(r), guard: Guard::Paper, ..FilterOptions::default() };
            if let Err(e) = filter_with(&z, &model, Method::Adaptive { rho: 0.7 }, &paper) {
                let e = e.to_string();
                prop_assert!(e.contains("diverged at step") && !e.contains('\n'), "{}", e);
            }
        }
    }

    /// An R out of range is blamed on where it came from: option `r` only when it was given;
    /// eq. (27)'s on z's scale (the report's cases #418–#421, #436–#439, #648 read "option `r`",
    /// which was not given).
    #[test]
    fn the_r_error_names_where_r_came_from() {
        let model = ArmaModel {
            ar: vec![0.5],
            ma: vec![0.3],
            sigma2: 1.0,
        };
        let z: Vec<f64> = (0..200).map(|k| (k as f64 * 0.7).sin()).collect();
        let paper = FilterOptions {
            r: MeasurementNoise::Paper { fraction: 0.1 },
            path: Path::Fast,
            guard: Guard::default(),
        };
        for scale in [1e300, 1e-300, 1e-310] {
            let scaled: Vec<f64> = z.iter().map(|v| v * scale).collect();
            for method in [
                Method::Colored,
                Method::Adaptive { rho: 0.5 },
                Method::Exact,
            ] {
                let e = filter_with(&scaled, &model, method, &paper).unwrap_err();
                assert!(
                    matches!(&e, Error::InvalidInput { what: "kalman::filter", message }
                        if message.starts_with("R of eq. (27)") && message.contains("rescale z")),
                    "{e}"
                );
            }
        }
        let given = FilterOptions {
            r: MeasurementNoise::Given(f64::INFINITY),
            ..paper
        };
        let e = filter_with(&z, &model, Method::Colored, &given).unwrap_err();
        assert!(
            matches!(&e, Error::InvalidOption { name, .. } if name == "r"),
            "{e}"
        );
        // Values whose squares overflow, but whose eq. (27) R is finite: found, not ∞.
        assert_eq!(paper_measurement_noise(&[1e160; 10], 0.1), f64::INFINITY);
        let r = paper_measurement_noise(&[3e153; 100_000], 1.0);
        assert!((r / 9e306 - 1.0).abs() < 1e-12, "{r}");
    }
}
