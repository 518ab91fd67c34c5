//! The paper's method end to end on one series: one [`Settings`] in, one [`Report`] out, the
//! settings echoed so that the report can be reproduced. The page, the JS API and the tests run
//! this same code.
//!
//! 1. Prepare: difference `difference` times (the paper: once), then remove the mean; describe
//!    the raw and prepared series; ADF and KPSS (stationarity), Jarque–Bera (normality),
//!    Ljung–Box (whiteness).
//! 2. Identify: ACF and PACF with their bands; the AIC/BIC grid p ≤ `max_p`, q ≤ `max_q` unless
//!    (p, q) is given, the order then the grid's best by `criterion`.
//! 3. Estimate: ARMA(p, q) by `method`. On long records the tests, the grid and the fit use the
//!    first `fit_samples` values (1e4 by default: the estimates are settled long before, and the
//!    grid costs a dozen likelihood fits); the correlograms, filters and Allan analysis use all.
//! 4. Filter: classic, colored, adaptive (ρ, `guard`) and exact on the prepared series, for any
//!    (p, q), with the measurement noise R given, from eq. (27) with `r_fraction`, or by maximum
//!    likelihood, resolved once and reported with its source; a filter that cannot run says why
//!    in its note, and one that ran but whose output amplifies the record's slow content (an
//!    integrator: [`degenerate_output`]) carries a warning, repeated on its Table 1 and Table 2
//!    entries.
//! 5. Compare: Table 1 (mean, variance) of the prepared signal and each output; Table 2, the
//!    Allan deviation and the five coefficients of the raw record (the sensor's own), of the
//!    prepared signal and of each output (the paper's Table 2), in the input unit and in gyro units.

use serde::{Deserialize, Serialize};

use crate::allan::noise_model::{fit_noise_model, FitMethod, NoiseModel};
use crate::allan::terms::{Sensor, Terms};
use crate::allan::units::{
    convert_sample, AccelUnit, ConvertedModel, RateUnit, SampleUnit, UnitSystem,
};
use crate::allan::{allan_deviation, AllanCurve, AllanOptions, Kind, Taus};
use crate::arma::select::{select_order_and_fits, GridFits, OrderSelection};
use crate::arma::{self, ArmaFit, ArmaModel, ArmaSpec, Method};
use crate::error::{Error, Result};
use crate::kalman;
use crate::series::{self, Description};
use crate::stats::{self, AdfResult, Correlogram, JarqueBera, KpssLags, KpssResult, LjungBox};

/// The fewest values the prepared series may have: below this the tests, the correlograms and
/// the grid have nothing to stand on.
pub const MIN_SAMPLES: usize = 30;

/// The longest record [`analyze`] takes: the whole method holds about 86 bytes per sample at
/// its peak (measured, docs/benchmarks.md), and wasm32 has 4 GiB; it also bounds the time
/// (3e7 samples took 116 s in Chromium). The page takes 3e7 (a browser worker has ~2.2 GB).
pub const MAX_METHOD_SAMPLES: usize = 50_000_000;

/// The longest record [`noise`] takes (about 34 bytes per sample at its peak).
pub const MAX_NOISE_SAMPLES: usize = 100_000_000;

/// Refuses a record longer than `limit`, naming its size and the limit.
fn check_size(what: &'static str, n: usize, limit: usize, instead: &str) -> Result<()> {
    if n <= limit {
        return Ok(());
    }
    Err(Error::InvalidInput {
        what,
        message: format!(
            "the record has {n} samples, more than the {limit} this is bounded to (the memory \
             of wasm32 and the time); {instead}"
        ),
    })
}

/// The function named in errors.
const WHAT: &str = "pipeline::analyze";

/// A prepared series none of whose values exceeds this many units in the last place of the
/// record's largest |value| (per difference taken) is rounding error, not noise: a differenced
/// ramp leaves 1–2 ulps; a record of real noise on a huge offset (1e15 + N(0, 3)) leaves tens.
const ROUNDING_ULPS: f64 = 4.0;

/// How the order is chosen on the grid: `'bic'` or `'aic'`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Criterion {
    /// Akaike.
    Aic,
    /// Bayesian (Schwarz).
    #[default]
    Bic,
}

/// Everything `analyze` can be told; every field has a default.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, rename_all = "camelCase", deny_unknown_fields)]
pub struct Settings {
    /// Sample rate, Hz.
    pub rate: f64,
    /// Which sensor the samples come from: `'gyro'` (default; unit `rate_unit`) or `'accel'`
    /// (unit `accel_unit`, which must then be given).
    pub sensor: Sensor,
    /// Unit of gyro samples.
    pub rate_unit: RateUnit,
    /// Unit of accelerometer samples (`sensor: 'accel'` only).
    pub accel_unit: Option<AccelUnit>,
    /// How many times to difference (the paper: 1).
    pub difference: usize,
    /// Fixed AR order (with `q`); absent: chosen on the grid.
    pub p: Option<usize>,
    /// Fixed MA order (with `p`).
    pub q: Option<usize>,
    /// Largest AR order of the grid.
    pub max_p: usize,
    /// Largest MA order of the grid.
    pub max_q: usize,
    /// How the grid chooses.
    pub criterion: Criterion,
    /// The estimator.
    pub method: Method,
    /// Long-AR order of the residual methods (the paper: 6); absent: statsmodels' default.
    pub long_ar_order: Option<usize>,
    /// How many values the grid and the fit use at most.
    pub fit_samples: usize,
    /// Measurement-noise variance R: a number, `'mle'` (φ and θ held) or `'mle-joint'`;
    /// absent: eq. (27).
    pub r: Option<kalman::RChoice>,
    /// The adaptive filter's safeguard: `'floor'` (default) or `'paper'` (its rules alone).
    pub guard: kalman::Guard,
    /// The fraction r of eq. (27): R = (1/N) Σ (r z(k))² (the paper: 0.1).
    pub r_fraction: f64,
    /// ρ of the adaptive filter's eq. (23).
    pub rho: f64,
    /// Allan kind (the noise-model fit needs `oadev`).
    pub allan_kind: Kind,
    /// The τ grid (`octave`, `decade` or explicit τ; not `all`, which is quadratic).
    pub taus: Taus,
    /// Confidence of the intervals.
    pub confidence: f64,
    /// Lags of the ACF and PACF.
    pub nlags: usize,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            rate: 1.0,
            sensor: Sensor::Gyro,
            rate_unit: RateUnit::DegPerHour,
            accel_unit: None,
            difference: 1,
            p: None,
            q: None,
            max_p: 3,
            max_q: 2,
            criterion: Criterion::Bic,
            method: Method::Mle,
            long_ar_order: None,
            fit_samples: 10_000,
            r: None,
            guard: kalman::Guard::Floor,
            r_fraction: 0.1,
            rho: 0.5,
            allan_kind: Kind::Oadev,
            taus: Taus::Octave,
            confidence: crate::allan::uncertainty::ONE_SIGMA,
            nlags: 40,
        }
    }
}

/// Where the analysis is, for progress reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Stage {
    /// Differencing, describing, testing.
    Prepare,
    /// Correlograms and the order grid.
    Identify,
    /// The ARMA fit.
    Estimate,
    /// The four filters.
    Filter,
    /// Table 1 and the Allan analyses.
    Compare,
    /// Finished.
    Done,
}

impl Stage {
    /// The stage's name, as serde writes it.
    pub fn name(self) -> &'static str {
        match self {
            Stage::Prepare => "prepare",
            Stage::Identify => "identify",
            Stage::Estimate => "estimate",
            Stage::Filter => "filter",
            Stage::Compare => "compare",
            Stage::Done => "done",
        }
    }

    /// The fraction of the work done when the stage starts.
    pub fn start(self) -> f64 {
        match self {
            Stage::Prepare => 0.0,
            Stage::Identify => 0.15,
            Stage::Estimate => 0.45,
            Stage::Filter => 0.6,
            Stage::Compare => 0.8,
            Stage::Done => 1.0,
        }
    }

    /// The fraction of the work done when `done` of the stage's `parts` equal parts are.
    pub fn part(self, done: usize, parts: usize) -> f64 {
        let next = match self {
            Stage::Prepare => Stage::Identify,
            Stage::Identify => Stage::Estimate,
            Stage::Estimate => Stage::Filter,
            Stage::Filter => Stage::Compare,
            Stage::Compare | Stage::Done => Stage::Done,
        };
        if done >= parts {
            // Exactly the next stage's start: the fractions never step back.
            return next.start();
        }
        let span = next.start() - self.start();
        self.start() + span * done as f64 / parts as f64
    }
}

/// The statistical tests of the prepared series, and the stationarity tests of the raw record.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Tests {
    /// Augmented Dickey–Fuller (null: a unit root).
    pub adf: AdfResult,
    /// KPSS (null: stationary).
    pub kpss: KpssResult,
    /// Jarque–Bera (null: normal).
    pub jarque_bera: JarqueBera,
    /// Ljung–Box at 10 lags (null: white).
    pub ljung_box: LjungBox,
    /// ADF and KPSS of the raw record, before any difference.
    pub raw: RawTests,
}

/// ADF and KPSS of the raw record, run as on the prepared series (the first `fit_samples`
/// values, the same options): whether the record needed a difference at all. A gyro's output is
/// often white noise plus slow terms, stationary already; its difference then has an MA root at
/// the unit circle (over-differencing), which these tests, not the prepared series', reveal.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct RawTests {
    /// Augmented Dickey–Fuller (null: a unit root).
    pub adf: AdfResult,
    /// KPSS (null: stationary).
    pub kpss: KpssResult,
}

/// The fitted model (its residual series is not serialised), with what the report adds.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct FitSummary {
    /// AR order.
    pub p: usize,
    /// MA order.
    pub q: usize,
    /// The fit itself: coefficients, σ², criteria, standard errors, convergence, method (its
    /// residuals are left out of the report).
    #[serde(flatten)]
    pub estimate: ArmaFit,
    /// How many values it used.
    pub samples: usize,
    /// Ljung–Box of the residuals at 10 lags, p + q degrees of freedom taken off.
    pub residual_ljung_box: LjungBox,
    /// Jarque–Bera of the residuals.
    pub residual_jarque_bera: JarqueBera,
}

/// One filter's output.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct FilterResult {
    /// `'classic'`, `'colored'`, `'adaptive'` or `'exact'`.
    pub method: String,
    /// x̂(k|k), or empty when the filter does not apply (a bulk series: a `Float64Array` in JS).
    #[serde(serialize_with = "crate::series::bulk")]
    pub estimate: Vec<f64>,
    /// Why it does not apply.
    pub note: Option<String>,
    /// Why its output, though it ran, is not to be trusted ([`degenerate_output`]): absent when
    /// nothing was found. Table 1 and Table 2 carry it on the filter's rows.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub warning: Option<String>,
    /// How often the adaptive filter's safeguards acted: Q̂ clipped to PSD, `P(k|k-1)` clipped,
    /// floored, past S floored, the loop's weights shrunk (adaptive only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub repairs: Option<Repairs>,
    /// The adaptive filter's loop's DC gain, the mean over the steps ([`kalman::FilterOutput`]'s
    /// `dc_gain`; adaptive only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dc_gain: Option<f64>,
}

/// The adaptive filter's repair counts (see [`kalman::FilterOutput`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Repairs {
    /// Steps with Q̂ clipped to PSD.
    pub q_clipped: usize,
    /// Steps with the predicted covariance clipped to PSD.
    pub p_clipped: usize,
    /// Steps with `P(k|k-1)[0,0]` floored.
    pub p_floored: usize,
    /// Past innovation variances floored.
    pub s_floored: usize,
    /// Steps whose projection weights were shrunk.
    pub loop_shrunk: usize,
    /// Steps at which the shrinking held the loop's DC gain within [0, 1].
    pub dc_held: usize,
}

impl Repairs {
    fn of(out: &kalman::FilterOutput) -> Option<Repairs> {
        Some(Repairs {
            q_clipped: out.q_clipped?,
            p_clipped: out.p_clipped.unwrap_or(0),
            p_floored: out.p_floored.unwrap_or(0),
            s_floored: out.s_floored.unwrap_or(0),
            loop_shrunk: out.loop_shrunk.unwrap_or(0),
            dc_held: out.dc_held.unwrap_or(0),
        })
    }
}

/// A row of Table 1.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Table1Row {
    /// Which signal.
    pub signal: String,
    /// Mean.
    pub mean: f64,
    /// Variance (n − 1).
    pub variance: f64,
    /// The filter's [`FilterResult::warning`]: this row is not to be trusted.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub warning: Option<String>,
}

/// The Allan analysis of one signal.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct AllanResult {
    /// Which signal.
    pub signal: String,
    /// The deviation with its intervals.
    pub curve: AllanCurve,
    /// The five coefficients (oadev only), in the input unit.
    pub model: Option<NoiseModel>,
    /// The same in gyro units (µrad, °/√h, °/h, °/h/√h, °/h²).
    pub converted: Option<ConvertedModel>,
    /// Why there is no model.
    pub note: Option<String>,
    /// The lattice the samples sit on (a sensor's LSB), if any: its step and what its
    /// rounding makes of the Allan variance at τ₀.
    pub lattice: Option<series::Lattice>,
    /// The filter's [`FilterResult::warning`]: this signal is not to be trusted.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub warning: Option<String>,
}

/// What `analyze` returns.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Report {
    /// The settings used, defaults filled in.
    pub settings: Settings,
    /// The raw record.
    pub raw: Description,
    /// After differencing and mean removal.
    pub prepared: Description,
    /// Stationarity, normality, whiteness.
    pub tests: Tests,
    /// ACF of the prepared series.
    pub acf: Correlogram,
    /// PACF of the prepared series.
    pub pacf: Correlogram,
    /// The AIC/BIC grid, unless the order was given.
    pub grid: Option<OrderSelection>,
    /// The model.
    pub fit: FitSummary,
    /// The measurement-noise variance the filters used.
    pub r: f64,
    /// Where it came from: given, eq. (27), or maximum likelihood (φ, θ held, or joint).
    pub r_source: kalman::RSource,
    /// The model the filters ran on: the fit's, or with R by maximum likelihood the fit's φ, θ
    /// with σ² re-estimated (`'mle'`), or all re-estimated with R (`'mle-joint'`).
    pub filter_model: ArmaModel,
    /// The four filters.
    pub filters: Vec<FilterResult>,
    /// Mean and variance of the prepared signal and each output.
    pub table1: Vec<Table1Row>,
    /// Allan deviation and coefficients of the raw record, the prepared signal and each output.
    pub allan: Vec<AllanResult>,
}

/// The paper's method on `x` (see the module notes), in its five stages. `progress(stage,
/// fraction)` is called as the work advances.
///
/// ```
/// use gyrokit::pipeline::{analyze, Settings};
/// // A random walk of rate: its first difference is white.
/// let mut rng = gyrokit::random::Rng::new(1);
/// let mut x = vec![0.0];
/// for _ in 0..2000 {
///     x.push(x.last().unwrap() + rng.normal());
/// }
/// let settings = Settings { rate: 100.0, max_p: 1, max_q: 1, ..Settings::default() };
/// let report = analyze(&x, &settings, &mut |_, _| {})?;
/// assert_eq!((report.fit.p, report.fit.q), (0, 0));
/// assert_eq!(report.filters.len(), 4);
/// # Ok::<(), gyrokit::Error>(())
/// ```
///
/// # Errors
/// [`Error::InvalidOption`] for a setting out of range; the input errors of each step (too short
/// a record, a constant one, a non-finite value), naming the step.
pub fn analyze(
    x: &[f64],
    settings: &Settings,
    progress: &mut dyn FnMut(Stage, f64),
) -> Result<Report> {
    check(settings)?;
    check_size(
        "pipeline::analyze",
        x.len(),
        MAX_METHOD_SAMPLES,
        "analyse a part of it, or take its noise model alone with analyzeNoise",
    )?;
    progress(Stage::Prepare, Stage::Prepare.start());
    let prepared = prepare(x, settings)?;
    check_paper_r(&prepared.series, settings)?;
    let fit_data = &prepared.series[..prepared.series.len().min(settings.fit_samples)];
    progress(Stage::Identify, Stage::Identify.start());
    let identified = identify(&prepared.series, fit_data, settings, progress)?;
    progress(Stage::Estimate, Stage::Estimate.start());
    let fit = estimate(
        fit_data,
        identified.order,
        identified.grid_fits.as_ref(),
        settings,
    )?;
    progress(Stage::Filter, Stage::Filter.start());
    let model = fit.estimate.model();
    let noise = kalman::RChoice::noise(settings.r, settings.r_fraction);
    let (r, r_source, model) = kalman::noise::resolve(&prepared.series, &model, &noise)?;
    let filters = filter(&prepared.series, &model, r, settings, progress);
    let filter_model = model;
    progress(Stage::Compare, Stage::Compare.start());
    let (table1, allan) = compare(x, &prepared, &filters, settings, progress)?;
    progress(Stage::Done, Stage::Done.start());
    Ok(Report {
        settings: settings.clone(),
        raw: prepared.raw,
        prepared: prepared.description,
        tests: prepared.tests,
        acf: identified.acf,
        pacf: identified.pacf,
        grid: identified.grid,
        fit,
        r,
        r_source,
        filter_model,
        filters,
        table1,
        allan,
    })
}

/// The settings' ranges (each type already holds only valid names).
fn check(settings: &Settings) -> Result<()> {
    let invalid = |name: &str, message: String| {
        Err(Error::InvalidOption {
            name: name.into(),
            message,
        })
    };
    if !(settings.rate > 0.0 && settings.rate.is_finite()) {
        let rate = settings.rate;
        return invalid(
            "rate",
            format!("the sample rate must be positive (Hz), found {rate}"),
        );
    }
    match (settings.sensor, settings.accel_unit) {
        (Sensor::Accel, None) => {
            let message = "an accelerometer's samples need their unit: 'm/s^2', 'g', 'mg' or 'ug'";
            return invalid("accel_unit", message.into());
        }
        (Sensor::Gyro, Some(_)) => {
            let message = "is for sensor 'accel'; a gyro's unit is `rate_unit`";
            return invalid("accel_unit", message.into());
        }
        _ => {}
    }
    if !(settings.rho > 0.0 && settings.rho < 1.0) {
        return invalid("rho", format!("expected 0 < ρ < 1, found {}", settings.rho));
    }
    if !(settings.r_fraction > 0.0 && settings.r_fraction.is_finite()) {
        let r = settings.r_fraction;
        return invalid(
            "r_fraction",
            format!("expected a positive fraction, found {r}"),
        );
    }
    if let Some(kalman::RChoice::Value(r)) = settings.r {
        if !(r > 0.0 && r.is_finite()) {
            return invalid("r", format!("R must be positive, found {r}"));
        }
    }
    if settings.p.is_some() != settings.q.is_some() {
        let message = "give both p and q for a fixed order, or neither for the grid";
        return invalid("p", message.into());
    }
    if settings.fit_samples < 50 {
        let n = settings.fit_samples;
        return invalid("fit_samples", format!("at least 50, found {n}"));
    }
    if settings.taus == Taus::All {
        let message = "expected 'octave', 'decade' or explicit τ ('all' is quadratic in n)";
        return invalid("taus", message.into());
    }
    Ok(())
}

/// Eq. (27)'s R, when it is the one used (`r` not given), is a positive finite variance: else
/// every filter would fail and Table 1 hold the signal alone (the report's cases #875, #876:
/// `r_fraction` 1e300 or 1e-200). Checked before the order search, which it does not need.
fn check_paper_r(prepared: &[f64], settings: &Settings) -> Result<()> {
    if settings.r.is_some() {
        return Ok(());
    }
    let fraction = settings.r_fraction;
    let r = kalman::paper_measurement_noise(prepared, fraction);
    if r > 0.0 && r.is_finite() {
        return Ok(());
    }
    let largest = prepared.iter().map(|v| v.abs()).fold(0.0, f64::max);
    let (r, fraction) = (kalman::noise::short(r), kalman::noise::short(fraction));
    Err(Error::InvalidOption {
        name: "r_fraction".into(),
        message: format!(
            "R of eq. (27), the mean of (`r_fraction`·z)² over the prepared series z (largest \
             |z| = {largest:e}), is {r} with `r_fraction` = {fraction}: not a positive finite \
             variance; take a fraction nearer the paper's 0.1, or give `r`"
        ),
    })
}

/// Stage 1's result: the descriptions, the prepared series and its tests.
struct Prepared {
    raw: Description,
    series: Vec<f64>,
    description: Description,
    tests: Tests,
}

/// Stage 1: difference, demean, describe and test.
fn prepare(x: &[f64], settings: &Settings) -> Result<Prepared> {
    let raw = series::describe(x)?;
    if raw.n > 0 && raw.min == raw.max {
        return Err(Error::InvalidInput {
            what: WHAT,
            message: format!(
                "the record is constant (all {} samples are {}): a dead or saturated axis has no \
                 random error to model",
                raw.n, raw.min
            ),
        });
    }
    let prepared = series::demean(&series::difference(x, settings.difference)?)?;
    series::check_series(WHAT, "the prepared series", &prepared, MIN_SAMPLES)?;
    let description = series::describe(&prepared)?;
    // Constant to rounding: a ramp (a time or counter column given a sensor's role) differenced
    // leaves only rounding error, an ulp or two of its values, which would be modelled as a signal.
    let scale = raw.min.abs().max(raw.max.abs());
    let ulps = description.min.abs().max(description.max.abs()) / (f64::EPSILON * scale);
    if ulps <= ROUNDING_ULPS * 2f64.powi(settings.difference as i32) {
        return Err(Error::InvalidInput {
            what: WHAT,
            message: format!(
                "after {} difference(s) the record is constant to rounding (every value within \
                 {ulps:.1} units in the last place of its largest |value| {scale:.6e}): a \
                 polynomial of that degree (a time or counter column?) has no random error to \
                 model",
                settings.difference
            ),
        });
    }
    let fit_data = &prepared[..prepared.len().min(settings.fit_samples)];
    // statsmodels' `adfuller` defaults: lag bound 12 (n/100)^¼, lag chosen by AIC.
    let adf = stats::AdfOptions::default();
    let tests = Tests {
        adf: stats::adf_test(fit_data, &adf)?,
        kpss: stats::kpss_test(fit_data, KpssLags::Auto)?,
        jarque_bera: stats::jarque_bera(&prepared)?,
        ljung_box: last_lag(stats::ljung_box(&prepared, 10, 0)?),
        // After the prepared series' tests: a raw start too flat to test (a stuck sensor) has
        // a constant difference there, refused above with the prepared series named.
        raw: {
            let raw_fit = &x[..x.len().min(settings.fit_samples)];
            RawTests {
                adf: stats::adf_test(raw_fit, &adf)?,
                kpss: stats::kpss_test(raw_fit, KpssLags::Auto)?,
            }
        },
    };
    Ok(Prepared {
        raw,
        series: prepared,
        description,
        tests,
    })
}

/// Stage 2's result: the correlograms, the grid (unless the order was given) and the order.
struct Identified {
    acf: Correlogram,
    pacf: Correlogram,
    grid: Option<OrderSelection>,
    /// The grid's fits, whose chosen cell the estimate completes.
    grid_fits: Option<GridFits>,
    order: (usize, usize),
}

/// Stage 2: ACF and PACF of the whole prepared series; the order given or chosen on the grid.
fn identify(
    prepared: &[f64],
    fit_data: &[f64],
    settings: &Settings,
    progress: &mut dyn FnMut(Stage, f64),
) -> Result<Identified> {
    let nlags = settings.nlags.min(prepared.len() / 2).max(1);
    let acf = stats::acf(prepared, nlags)?;
    // len ≥ MIN_SAMPLES, so the PACF's bound len/2 - 1 is at least 14.
    let pacf = stats::pacf(prepared, nlags.min(prepared.len() / 2 - 1).max(1))?;
    let (grid, grid_fits, order) = match (settings.p, settings.q) {
        (Some(p), Some(q)) => (None, None, (p, q)),
        _ => {
            let template = spec(settings, 0, 0);
            // The grid's cells move the progress through the stage.
            let mut cell = |done: usize, cells: usize| {
                progress(Stage::Identify, Stage::Identify.part(done, cells))
            };
            let (grid, fits) = select_order_and_fits(
                fit_data,
                settings.max_p,
                settings.max_q,
                &template,
                &mut cell,
            )?;
            let best = match settings.criterion {
                Criterion::Aic => grid.best.aic,
                Criterion::Bic => grid.best.bic,
            };
            (Some(grid), Some(fits), (best.p, best.q))
        }
    };
    Ok(Identified {
        acf,
        pacf,
        grid,
        grid_fits,
        order,
    })
}

/// The ARMA(p, q) spec of the settings.
fn spec(settings: &Settings, p: usize, q: usize) -> ArmaSpec {
    ArmaSpec {
        method: settings.method,
        long_ar_order: settings.long_ar_order,
        ..ArmaSpec::new(p, q)
    }
}

/// Stage 3: the fit and the tests of its residuals. An MLE of an order the grid fitted is its
/// cell's estimate, completed (standard errors, residuals), not a new search: the grid searched
/// from Hannan–Rissanen (all a new search does) and from the neighbouring cell, and kept the
/// better, so the grid's cell and the fit shown below it are the same model.
fn estimate(
    fit_data: &[f64],
    (p, q): (usize, usize),
    grid_fits: Option<&GridFits>,
    settings: &Settings,
) -> Result<FitSummary> {
    let spec = spec(settings, p, q);
    let cell = grid_fits
        .and_then(|fits| fits.get(p)?.get(q)?.as_ref())
        .filter(|_| spec.method == Method::Mle);
    let mut fit = match cell {
        Some(found) => arma::complete_fit(fit_data, &spec, found)?,
        None => arma::fit(fit_data, &spec)?,
    };
    let lags = 10.max(p + q + 1);
    // The residuals are tested here and not carried in the report.
    let residuals = std::mem::take(&mut fit.residuals);
    Ok(FitSummary {
        p,
        q,
        samples: fit_data.len(),
        residual_ljung_box: last_lag(stats::ljung_box(&residuals, lags, p + q)?),
        residual_jarque_bera: stats::jarque_bera(&residuals)?,
        estimate: fit,
    })
}

/// Stage 4: the four filters with R as resolved; a filter that cannot run says why.
fn filter(
    prepared: &[f64],
    model: &ArmaModel,
    r: f64,
    settings: &Settings,
    progress: &mut dyn FnMut(Stage, f64),
) -> Vec<FilterResult> {
    let methods = [
        ("classic", kalman::Method::Classic),
        ("colored", kalman::Method::Colored),
        ("adaptive", kalman::Method::Adaptive { rho: settings.rho }),
        ("exact", kalman::Method::Exact),
    ];
    let options = kalman::FilterOptions {
        r: kalman::MeasurementNoise::Given(r),
        guard: settings.guard,
        ..kalman::FilterOptions::default()
    };
    let count = methods.len();
    let mut results: Vec<FilterResult> = methods
        .into_iter()
        .enumerate()
        .map(|(k, (name, method))| {
            let (repairs, dc_gain, estimate, note) =
                match kalman::filter_with(prepared, model, method, &options) {
                    Ok(out) => (Repairs::of(&out), out.dc_gain, out.estimate, None),
                    Err(e) => (None, None, Vec::new(), Some(e.detail())),
                };
            // Each filter moves the progress through the stage (a long record takes seconds).
            progress(Stage::Filter, Stage::Filter.part(k + 1, count));
            FilterResult {
                method: name.into(),
                estimate,
                note,
                warning: None,
                repairs,
                dc_gain,
            }
        })
        .collect();
    let exact = results
        .iter()
        .find(|f| f.method == "exact" && !f.estimate.is_empty())
        .map(|f| f.estimate.clone());
    for result in results.iter_mut().filter(|f| f.method != "exact") {
        result.warning = degenerate_output(prepared, exact.as_deref(), result);
    }
    results
}

/// The number of consecutive blocks whose means measure an output's slow level.
const LEVEL_BLOCKS: usize = 20;

/// How many times the optimal filter's (and the signal's) slow level a filter's output may have
/// before it is called degenerate. A linear estimate of x from z passes a level on with a gain
/// near 1 (the exact filter's is at most ~1); on the real records the adaptive filter's level is
/// 0.5–2.8 times the exact filter's when it works, and 400–550 times when its loop sat next to 1
/// (an integrator, DC gain about −555: ADIS16405 X under the 0.9999 bound).
const LEVEL_RATIO: f64 = 10.0;

/// The slow level of `y`: the RMS of its means over [`LEVEL_BLOCKS`] consecutive blocks (its
/// content at periods of n/20 samples and longer, its mean included); `None` when the record
/// is too short for blocks of 10 values.
fn slow_level(y: &[f64]) -> Option<f64> {
    let len = y.len() / LEVEL_BLOCKS;
    if len < 10 {
        return None;
    }
    let squares: f64 = y
        .chunks_exact(len)
        .take(LEVEL_BLOCKS)
        .map(|block| (block.iter().sum::<f64>() / len as f64).powi(2))
        .sum();
    Some((squares / LEVEL_BLOCKS as f64).sqrt())
}

/// How far outside [0, 1] an adaptive filter's loop DC gain ([`FilterResult::dc_gain`]) may be
/// before its output is flagged. Every optimal filter's DC gain lies in [0, 1]; the guarded
/// filter's is held there. Before that bound the adaptive filter's loop on the differenced real
/// records had DC gains of −7.5 (ADIS16405 X), −1.0 (Y), −0.85 (MTi-G X) and −0.07 (Z) against
/// the exact filter's +0.87: a quarter outside the band flags the first three, and no filter
/// that works (classic 0.99, colored and exact 0.87, the guarded adaptive filter 0.00).
const DC_MARGIN: f64 = 0.25;

/// Why a filter's output is not an estimate of x, or `None`: its slow level ([`slow_level`]) is
/// more than [`LEVEL_RATIO`] times both the exact filter's and the signal's, i.e. it amplifies
/// the record's slow content (a drifting offset that Table 1's mean and Table 2's long τ would
/// show as results); or its loop's DC gain is more than [`DC_MARGIN`] outside [0, 1], i.e. it
/// passes slow content (bias drift, what Table 2's B and K measure) amplified or sign-flipped
/// though its slow level may look ordinary (a differenced record has little slow content to
/// amplify: the DC gain of −7.5 left ADIS16405 X's slow level at 1.8 times the exact filter's).
/// The message names the figures and, for the adaptive filter, how often the loop guard acted.
fn degenerate_output(
    prepared: &[f64],
    exact: Option<&[f64]>,
    result: &FilterResult,
) -> Option<String> {
    let output = slow_level(&result.estimate)?;
    let signal = slow_level(prepared)?;
    let optimal = exact.and_then(slow_level).unwrap_or(signal);
    let reference = optimal.max(signal);
    let n = result.estimate.len();
    let guard = result.repairs.map_or(String::new(), |r| {
        format!(
            "; the loop guard acted at {} of {} steps",
            r.loop_shrunk,
            n.saturating_sub(1)
        )
    });
    let integrator =
        output > LEVEL_RATIO * reference && output.is_finite() && reference.is_finite();
    if !integrator {
        let outside = |g: &f64| g.is_finite() && !(-DC_MARGIN..=1.0 + DC_MARGIN).contains(g);
        let dc = result.dc_gain.filter(outside)?;
        let what = if dc < 0.0 {
            "with its sign flipped"
        } else {
            "amplified"
        };
        return Some(format!(
            "not to be trusted: its loop's DC gain (from z to x̂, the mean over the steps) is \
             {dc:.3}, outside [0, 1], where every optimal filter's lies: slow content (bias drift, \
             what Table 2's B and K measure) comes out {what}, so its mean, long-τ Allan \
             deviation and coefficients are not those of an estimate{guard}"
        ));
    }
    let mean = result.estimate.iter().sum::<f64>() / n as f64;
    let std = series::describe(prepared)
        .map(|d| d.std)
        .unwrap_or(f64::NAN);
    let against = if exact.is_some() {
        "the exact filter's"
    } else {
        "the signal's"
    };
    Some(format!(
        "not to be trusted: its slow level (the RMS of its means over {LEVEL_BLOCKS} blocks) is \
         {output:.3e}, {:.0} times {against} ({optimal:.3e}), and its mean is {mean:.3e} ({:.2} of \
         the signal's std): the filter amplifies the record's slow content (an integrator), so its \
         mean, variance and Allan deviation are not those of an estimate{guard}",
        output / optimal,
        mean.abs() / std,
    ))
}

/// Stage 5: Table 1 and the Allan analysis of the raw record, the signal and each output.
fn compare(
    x: &[f64],
    prepared: &Prepared,
    filters: &[FilterResult],
    settings: &Settings,
    progress: &mut dyn FnMut(Stage, f64),
) -> Result<(Vec<Table1Row>, Vec<AllanResult>)> {
    let live: Vec<&FilterResult> = filters.iter().filter(|f| !f.estimate.is_empty()).collect();
    let mut table1 = vec![Table1Row {
        signal: "signal".into(),
        mean: prepared.description.mean,
        variance: prepared.description.variance,
        warning: None,
    }];
    for f in &live {
        let d = series::describe(&f.estimate)?;
        table1.push(Table1Row {
            signal: f.method.clone(),
            mean: d.mean,
            variance: d.variance,
            warning: f.warning.clone(),
        });
    }
    let options = allan_options(settings);
    let mut signals: Vec<(String, &[f64])> =
        vec![("raw".into(), x), ("signal".into(), &prepared.series)];
    signals.extend(
        live.iter()
            .map(|f| (f.method.clone(), f.estimate.as_slice())),
    );
    let count = signals.len();
    let mut allan: Vec<AllanResult> = signals
        .into_iter()
        .enumerate()
        .map(|(k, (signal, data))| {
            let result = allan_result(signal, data, &options, sample_unit(settings));
            // Each Allan analysis moves the progress through the stage.
            progress(Stage::Compare, Stage::Compare.part(k + 1, count));
            result
        })
        .collect::<Result<_>>()?;
    for result in &mut allan {
        result.warning = (live.iter())
            .find(|f| f.method == result.signal)
            .and_then(|f| f.warning.clone());
    }
    Ok((table1, allan))
}

/// The Allan options of the settings (kind, τ set, confidence at the record's rate).
fn allan_options(settings: &Settings) -> AllanOptions {
    AllanOptions {
        kind: settings.allan_kind,
        taus: settings.taus.clone(),
        confidence: Some(settings.confidence),
        ..AllanOptions::new(settings.rate)
    }
}

/// The sensor's own noise model: the Allan curve of the raw record and its five coefficients,
/// exactly as [`analyze`] gives them in its `allan` entry for `"raw"`. This is the quick part
/// of the method (no ARMA fit, no filters), so a page can show every axis's noise model before
/// the whole method has run on any of them.
///
/// # Errors
/// [`Error::InvalidOption`] for a setting out of range; the Allan deviation's input errors.
pub fn noise(x: &[f64], settings: &Settings) -> Result<AllanResult> {
    check(settings)?;
    check_size(
        "pipeline::noise",
        x.len(),
        MAX_NOISE_SAMPLES,
        "analyse a part of it",
    )?;
    allan_result(
        "raw".into(),
        x,
        &allan_options(settings),
        sample_unit(settings),
    )
}

/// The Allan curve of one signal and its five coefficients (or why there are none).
fn allan_result(
    signal: String,
    data: &[f64],
    options: &AllanOptions,
    unit: SampleUnit,
) -> Result<AllanResult> {
    let curve = allan_deviation(data, options)?;
    let (model, note) = match fit_noise_model(&curve, FitMethod::Weighted, Terms::splat(true)) {
        Ok(m) => (Some(m), None),
        Err(e) => (None, Some(e.detail())),
    };
    Ok(AllanResult {
        signal,
        converted: model
            .as_ref()
            .map(|m| convert_sample(m, unit, UnitSystem::Gyro)),
        curve,
        model,
        note,
        lattice: series::lattice(data),
        warning: None,
    })
}

/// The unit of the samples, as the settings name it ([`check`] has made sure it is given).
fn sample_unit(settings: &Settings) -> SampleUnit {
    match (settings.sensor, settings.accel_unit) {
        (Sensor::Accel, Some(unit)) => SampleUnit::Accel(unit),
        _ => SampleUnit::Gyro(settings.rate_unit),
    }
}

/// The Ljung–Box result at its largest lag only.
fn last_lag(lb: LjungBox) -> LjungBox {
    LjungBox {
        statistics: vec![lb.statistic],
        p_values: vec![lb.p_value],
        statistic: lb.statistic,
        p_value: lb.p_value,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arma::simulate::simulate_arma;
    use crate::arma::ArmaModel;

    #[test]
    fn progress_moves_through_every_stage_and_never_back() {
        let mut rng = crate::random::Rng::new(3);
        let mut x = vec![0.0];
        for _ in 0..3000 {
            x.push(x.last().unwrap() + rng.normal());
        }
        let settings = Settings {
            rate: 100.0,
            max_p: 1,
            max_q: 1,
            ..Settings::default()
        };
        let mut seen: Vec<(Stage, f64)> = Vec::new();
        analyze(&x, &settings, &mut |stage, fraction| {
            seen.push((stage, fraction))
        })
        .unwrap();
        assert!(seen.windows(2).all(|w| w[0].1 <= w[1].1), "{seen:?}");
        let inside = |stage: Stage| {
            seen.iter()
                .filter(|(s, f)| *s == stage && *f > stage.start())
                .count()
        };
        // The grid's 4 cells, the 4 filters and the 6 Allan analyses each report.
        assert_eq!(inside(Stage::Identify), 4, "{seen:?}");
        assert_eq!(inside(Stage::Filter), 4, "{seen:?}");
        assert_eq!(inside(Stage::Compare), 6, "{seen:?}");
        assert_eq!(seen.last(), Some(&(Stage::Done, 1.0)));
        assert_eq!(Stage::Filter.part(4, 4), Stage::Compare.start());
    }

    #[test]
    fn the_noise_model_alone_equals_the_reports_raw_entry() {
        let mut rng = crate::random::Rng::new(7);
        let mut x = vec![0.0];
        for _ in 0..5000 {
            x.push(0.999 * x.last().unwrap() + rng.normal());
        }
        let settings = Settings {
            rate: 100.0,
            max_p: 1,
            max_q: 1,
            ..Settings::default()
        };
        let report = analyze(&x, &settings, &mut |_, _| {}).unwrap();
        let alone = noise(&x, &settings).unwrap();
        let raw = &report.allan[0];
        assert_eq!(raw.signal, "raw");
        assert_eq!(
            serde_json::to_string(raw).unwrap(),
            serde_json::to_string(&alone).unwrap()
        );
    }

    #[test]
    fn an_accelerometer_axis_gets_the_accelerometer_units() {
        let mut rng = crate::random::Rng::new(11);
        let x: Vec<f64> = (0..20_000).map(|_| 1000.0 + rng.normal()).collect();
        let gyro = Settings {
            rate: 100.0,
            ..Settings::default()
        };
        let accel = Settings {
            sensor: Sensor::Accel,
            accel_unit: Some(AccelUnit::MilliG),
            ..gyro.clone()
        };
        let (g, a) = (noise(&x, &gyro).unwrap(), noise(&x, &accel).unwrap());
        // The same fit; only the conversion differs.
        assert_eq!(g.model, a.model);
        let n = |r: &AllanResult| {
            r.converted
                .as_ref()
                .unwrap()
                .angle_random_walk
                .clone()
                .unwrap()
        };
        assert_eq!(n(&g).unit, "°/√h");
        assert_eq!(n(&a).unit, "m/s/√h");
        // 1 mg/√Hz white noise: N = 1e-3 · 9.80665 m/s²/√Hz = 60 × that in m/s/√h.
        let want = n(&a).value / (60.0 * 9.80665e-3);
        assert!(
            (want
                - a.model
                    .as_ref()
                    .unwrap()
                    .terms
                    .angle_random_walk
                    .unwrap()
                    .value)
                .abs()
                < 1e-12 * want
        );
        let missing = Settings {
            accel_unit: None,
            ..accel.clone()
        };
        let message = noise(&x, &missing).unwrap_err().to_string();
        assert!(message.contains("accel_unit"), "{message}");
        let crossed = Settings {
            sensor: Sensor::Gyro,
            ..accel
        };
        assert!(noise(&x, &crossed)
            .unwrap_err()
            .to_string()
            .contains("accel_unit"));
    }

    #[test]
    fn the_papers_method_on_a_simulated_record() {
        // A random walk of rate whose first difference is the paper's ARMA(3,1).
        let paper = ArmaModel {
            ar: vec![-0.5671, -0.2613, -0.0697],
            ma: vec![-0.9963],
            sigma2: 5.812,
        };
        let d = simulate_arma(&paper, 4000, 3).unwrap();
        let mut x = vec![100.0];
        for v in &d {
            x.push(x.last().unwrap() + v);
        }
        let settings = Settings {
            rate: 10.0,
            max_p: 3,
            max_q: 1,
            ..Settings::default()
        };
        let mut stages = Vec::new();
        let report = analyze(&x, &settings, &mut |s, f| stages.push((s, f))).unwrap();
        assert_eq!(stages.last().unwrap(), &(Stage::Done, 1.0));
        assert_eq!(report.prepared.n, 4000);
        assert!(report.prepared.mean.abs() < 1e-12);
        // ADF with statsmodels' `adfuller` defaults (lag bound 12 (n/100)^¼ = 31 at n = 4000, AIC).
        let prepared = series::demean(&series::difference(&x, 1).unwrap()).unwrap();
        let adf = stats::adf_test(&prepared, &stats::AdfOptions::default()).unwrap();
        assert_eq!(report.tests.adf.max_lag, 31);
        assert_eq!(report.tests.adf.statistic, adf.statistic);
        assert_eq!((report.fit.p, report.fit.q), (3, 1));
        assert!(
            (report.fit.estimate.ma[0] + 0.9963).abs() < 0.02,
            "{:?}",
            report.fit.estimate.ma
        );
        assert_eq!(report.filters.len(), 4);
        assert!(report.filters.iter().all(|f| f.estimate.len() == 4000));
        // Table 1 as the paper: the filtered outputs have smaller variance than the signal.
        assert_eq!(report.table1.len(), 5);
        assert!(report.table1[1..]
            .iter()
            .all(|r| r.variance < report.table1[0].variance));
        assert_eq!(report.allan.len(), 6);
        assert!(report.allan.iter().all(|a| !a.curve.tau.is_empty()));
        assert_eq!(report.settings, settings);
        // Colored equals exact (the corrected recursion is the optimal filter).
        let (c, e) = (&report.filters[1].estimate, &report.filters[3].estimate);
        assert!(c.iter().zip(e).all(|(a, b)| (a - b).abs() < 1e-8));
    }

    #[test]
    fn the_raw_record_is_tested_as_the_prepared_one_is() {
        let mut rng = crate::random::Rng::new(5);
        // A gyro's output: white noise about a bias, with a slow term; stationary already.
        let white: Vec<f64> = (0..3000)
            .map(|k| 20.0 + rng.normal() + 0.1 * (k as f64 / 900.0).sin())
            .collect();
        // Its running sum: a unit root, which only the difference removes.
        let walk: Vec<f64> = white
            .iter()
            .scan(0.0, |sum, v| {
                *sum += v - 20.0;
                Some(*sum)
            })
            .collect();
        let settings = Settings {
            fit_samples: 2000,
            ..Settings::default()
        };
        for (x, stationary) in [(&white, true), (&walk, false)] {
            let tests = prepare(x, &settings).unwrap().tests;
            // The same sub-sample and options as the prepared series: the first fitSamples values.
            let first = &x[..2000];
            let adf = stats::adf_test(first, &stats::AdfOptions::default()).unwrap();
            assert_eq!(tests.raw.adf, adf);
            assert_eq!(
                tests.raw.kpss,
                stats::kpss_test(first, KpssLags::Auto).unwrap()
            );
            assert_eq!(tests.raw.adf.p_value < 0.01, stationary, "{:?}", tests.raw);
            // The difference looks stationary either way: only the raw tests tell them apart.
            assert!(tests.adf.p_value < 0.01, "{:?}", tests.adf);
        }
    }

    #[test]
    fn a_constant_record_is_refused_by_name() {
        let run = |x: &[f64], difference| {
            let s = Settings {
                difference,
                ..Settings::default()
            };
            analyze(x, &s, &mut |_, _| {}).unwrap_err().to_string()
        };
        let e = run(&[0.001; 500], 1);
        assert!(
            e.contains("the record is constant (all 500 samples are 0.001)"),
            "{e}"
        );
        // A straight line differenced once: constant.
        let line: Vec<f64> = (0..500).map(|k| k as f64).collect();
        let e = run(&line, 1);
        assert!(
            e.contains("after 1 difference(s) the record is constant"),
            "{e}"
        );
        // A ramp of stamps in seconds: differenced, only rounding is left.
        let stamps: Vec<f64> = (0..500).map(|k| k as f64 / 100.0).collect();
        let e = run(&stamps, 1);
        assert!(e.contains("constant to rounding"), "{e}");
        // A parabola needs two differences; with one, it is a signal (a ramp of differences).
        let parabola: Vec<f64> = (0..500).map(|k| (k * k) as f64).collect();
        assert!(run(&parabola, 2).contains("after 2 difference(s)"));
        // Real noise on a huge offset is noise (at 1e15 an ulp is 0.125; the steps are tens).
        let mut rng = crate::random::Rng::new(5);
        let mut level = 0.0;
        let offset: Vec<f64> = (0..3000)
            .map(|_| {
                level += rng.normal();
                1e15 + level + 2.0 * rng.normal()
            })
            .collect();
        let s = Settings::default();
        if let Err(e) = analyze(&offset, &s, &mut |_, _| {}) {
            assert!(!e.to_string().contains("constant"), "{e}");
        }
    }

    #[test]
    fn settings_are_checked() {
        let x: Vec<f64> = (0..500).map(|k| (k as f64 * 0.37).sin()).collect();
        let run = |s: Settings| analyze(&x, &s, &mut |_, _| {}).unwrap_err().to_string();
        assert!(run(Settings {
            rate: 0.0,
            ..Settings::default()
        })
        .contains("rate"));
        assert!(run(Settings {
            rho: 1.5,
            ..Settings::default()
        })
        .contains("ρ"));
        assert!(run(Settings {
            p: Some(1),
            ..Settings::default()
        })
        .contains("both p and q"));
        assert!(run(Settings {
            r_fraction: 0.0,
            ..Settings::default()
        })
        .contains("option `r_fraction`: expected a positive fraction, found 0"));
        // A fraction that makes eq. (27)'s R leave f64 is refused by name (it passed the range
        // check, then every filter failed: the report's cases #875, #876).
        let mut rng = crate::random::Rng::new(3);
        let mut level = 0.0;
        let walk: Vec<f64> = (0..500)
            .map(|_| {
                level += rng.normal();
                level + rng.normal()
            })
            .collect();
        let run = |s: Settings| analyze(&walk, &s, &mut |_, _| {}).unwrap_err().to_string();
        for fraction in [1e300, 1e-200] {
            let e = run(Settings {
                r_fraction: fraction,
                ..Settings::default()
            });
            assert!(
                e.starts_with("option `r_fraction`: R of eq. (27)")
                    && e.contains(&format!("`r_fraction` = {fraction:e}")),
                "{e}"
            );
        }
        // Names and keys are the serde types': a wrong name or an unknown key is an error that
        // names the valid ones.
        let named = serde_json::from_str::<Settings>(r#"{"criterion": "hqic"}"#).unwrap_err();
        assert!(
            named.to_string().contains("expected `aic` or `bic`"),
            "{named}"
        );
        let unknown = serde_json::from_str::<Settings>(r#"{"fitsamples": 100}"#).unwrap_err();
        assert!(
            unknown.to_string().contains("unknown field `fitsamples`"),
            "{unknown}"
        );
        // Each too-short record is refused by the step that cannot work, with its length.
        for (short, message) in [
            (0, "series::describe: x has 0 values, at least 2 needed"),
            (1, "series::describe: x has 1 values, at least 2 needed"),
            (
                2,
                "pipeline::analyze: the prepared series has 1 values, at least 30 needed",
            ),
            (
                5,
                "pipeline::analyze: the prepared series has 4 values, at least 30 needed",
            ),
            (
                30,
                "pipeline::analyze: the prepared series has 29 values, at least 30 needed",
            ),
        ] {
            let e = analyze(&x[..short], &Settings::default(), &mut |_, _| {}).unwrap_err();
            assert_eq!(e.to_string(), message);
        }
        let e = analyze(&x[..20], &Settings::default(), &mut |_, _| {}).unwrap_err();
        assert!(e.to_string().contains("at least 30"), "{e}");
    }

    /// A filter output that amplifies the record's slow content is flagged, with its figures,
    /// and the flag reaches Table 1's and Table 2's rows; the optimal filter's own output, a
    /// smoothed one and the signal are not (review finding 1: the near-integrator's biased
    /// output went into both tables with a neutral line only).
    #[test]
    fn a_degenerate_filter_output_is_flagged_in_both_tables() {
        let model = ArmaModel {
            ar: vec![0.18],
            ma: vec![-0.999],
            sigma2: 0.118,
        };
        let prepared = simulate_arma(&model, 20_000, 5).unwrap();
        let exact = kalman::filter(&prepared, &model, kalman::Method::Exact, 2e-3).unwrap();
        let result = |method: &str, estimate: Vec<f64>| FilterResult {
            method: method.into(),
            estimate,
            note: None,
            warning: None,
            repairs: None,
            dc_gain: None,
        };
        let own = result("classic", exact.estimate.clone());
        assert_eq!(
            degenerate_output(&prepared, Some(&exact.estimate), &own),
            None
        );
        let halved = result("adaptive", prepared.iter().map(|v| 0.5 * v).collect());
        assert_eq!(
            degenerate_output(&prepared, Some(&exact.estimate), &halved),
            None
        );
        // An integrator's drift: a slow wander of 0.1, a quarter of the signal's std.
        let n = prepared.len() as f64;
        let drifted: Vec<f64> = (prepared.iter().enumerate())
            .map(|(k, v)| 0.5 * v + 0.1 + 0.05 * (6.0 * k as f64 / n).sin())
            .collect();
        let mut bad = result("adaptive", drifted);
        bad.repairs = Some(Repairs {
            q_clipped: 0,
            p_clipped: 0,
            p_floored: 19_992,
            s_floored: 0,
            loop_shrunk: 19_981,
            dc_held: 0,
        });
        let warning = degenerate_output(&prepared, Some(&exact.estimate), &bad).unwrap();
        assert!(
            warning.starts_with("not to be trusted") && warning.contains("19981 of 19999 steps"),
            "{warning}"
        );
        bad.warning = Some(warning.clone());
        let x: Vec<f64> = prepared
            .iter()
            .scan(0.0, |s, v| {
                *s += v;
                Some(*s)
            })
            .collect();
        let prepared = prepare(&x, &Settings::default()).unwrap();
        let filters = vec![result("exact", exact.estimate), bad];
        let settings = Settings {
            rate: 100.0,
            ..Settings::default()
        };
        let (table1, allan) = compare(&x, &prepared, &filters, &settings, &mut |_, _| {}).unwrap();
        let row = table1.iter().find(|r| r.signal == "adaptive").unwrap();
        assert_eq!(row.warning.as_deref(), Some(warning.as_str()));
        let entry = allan.iter().find(|a| a.signal == "adaptive").unwrap();
        assert_eq!(entry.warning.as_deref(), Some(warning.as_str()));
        assert!(table1
            .iter()
            .filter(|r| r.signal != "adaptive")
            .all(|r| r.warning.is_none()));
        assert!(allan
            .iter()
            .filter(|a| a.signal != "adaptive")
            .all(|a| a.warning.is_none()));
    }

    /// An output whose slow level looks ordinary but whose loop's DC gain is well outside
    /// [0, 1] is flagged (before the DC bound, the adaptive filter on ADIS16405 X had −7.5 with
    /// a slow level 1.8 times the exact filter's, and no warning); DC gains inside the band, or
    /// within its margin, or unknown are not.
    #[test]
    fn a_sign_flipping_loop_is_flagged() {
        let model = ArmaModel {
            ar: vec![0.18],
            ma: vec![-0.999],
            sigma2: 0.118,
        };
        let prepared = simulate_arma(&model, 20_000, 5).unwrap();
        let exact = kalman::filter(&prepared, &model, kalman::Method::Exact, 2e-3).unwrap();
        let with_gain = |dc_gain: Option<f64>| FilterResult {
            method: "adaptive".into(),
            estimate: exact.estimate.iter().map(|v| 0.5 * v).collect(),
            note: None,
            warning: None,
            repairs: None,
            dc_gain,
        };
        for ok in [
            None,
            Some(0.0),
            Some(0.88),
            Some(-0.07),
            Some(1.2),
            Some(f64::NAN),
        ] {
            let flag = degenerate_output(&prepared, Some(&exact.estimate), &with_gain(ok));
            assert_eq!(flag, None, "{ok:?}");
        }
        for (bad, what) in [
            (-7.5, "sign flipped"),
            (-0.85, "sign flipped"),
            (3.0, "amplified"),
        ] {
            let flag = degenerate_output(&prepared, Some(&exact.estimate), &with_gain(Some(bad)))
                .unwrap_or_default();
            assert!(
                flag.starts_with("not to be trusted: its loop's DC gain")
                    && flag.contains(&format!("{bad:.3}"))
                    && flag.contains(what)
                    && !flag.contains("  "),
                "{bad}: {flag}"
            );
        }
    }
}
