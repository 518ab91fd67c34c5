//! The noise models of a whole IMU written as the configuration files of navigation filters:
//! Kalibr's `imu.yaml`, OpenVINS's `kalibr_imu_chain.yaml`, VINS-Fusion's IMU keys, PX4 EKF2's
//! parameters, and a table of first-order Gauss–Markov biases (σ, τc per axis) with the
//! `imunoise` block of KF-GINS. Each file states its convention in a comment line: continuous or
//! discrete time, σ or σ², units.
//!
//! Input ([`ConfigInput`]): `{ gyro, accel }`, each one model or one per axis, a model being a
//! `fitNoiseModel` result (coefficients in the sample unit u) or a `fitGmwm` result (its `WN`,
//! `RW`, `QN`, `DR` terms read as N, K, Q, R; its `GM` terms as Gauss–Markov biases). With
//! several axes, the filters that take one value per sensor get the largest axis per key, as
//! Kalibr users take it, and the file says so with every axis's value.
//!
//! Conventions used (N the white-noise density, K the bias random walk density, both
//! continuous-time σ in SI units, from [`crate::allan::units`]):
//! - Kalibr, OpenVINS: N and K as they are (`*_noise_density` in rad/s/√Hz, m/s²/√Hz;
//!   `*_random_walk` in rad/s²/√Hz, m/s³/√Hz); both tools discretize them themselves (σ_d =
//!   N/√Δt, σ_bd = K·√Δt).
//! - VINS-Fusion: its config calls `acc_n`, `gyr_n`, `acc_w`, `gyr_w` "standard deviations"
//!   without a time base. Its midpoint pre-integration (`integration_base.h`) adds
//!   `(dt/2)²·gyr_n²` at each end of a step, `0.5·dt²·gyr_n²` per step, to the angle's
//!   variance and `dt²·gyr_w²` to the bias's (acc likewise): per-sample values. Matching the
//!   continuous `N²·dt` and `K²·dt` at the analysed rate f = 1/dt gives `gyr_n = N·√(2f)`,
//!   `gyr_w = K·√f`; the file writes those (option `rate` required) with N and K in comments.
//!
//! No value that is not positive is written as a number (a GMWM term at its bound 0: no filter
//! takes a density ≤ 0); every number is written as YAML 1.1 reads a float ([`yaml_float`]).
//! - PX4 EKF2: per prediction step dt (`EKF2_PREDICT_US`, 10 000 µs by default), EKF2 adds
//!   `(dt·EKF2_GYR_NOISE)²` to each angle's variance and `(dt·EKF2_GYR_B_NOISE)²` to each gyro
//!   bias's (likewise `ACC` for velocity and accelerometer bias), i.e. they are σ of the rate
//!   (rad/s, m/s²) and of the bias's rate of change (rad/s², m/s³) held over dt. A white density
//!   N adds N²·dt to the angle over dt and a random walk K adds K²·dt to the bias, so
//!   `EKF2_*_NOISE = N/√dt` and `EKF2_*_B_NOISE = K/√dt` (read from PX4's `covariance.cpp`).
//! - Gauss–Markov: `ḃ = −b/τc + w`, `E w(t)w(s) = (2σ²/τc) δ(t−s)`, σ the stationary standard
//!   deviation. From a GMWM `GM` term σ = `sigmaB`, τc = `tauC`. From an Allan fit's bias
//!   instability B, the rule of [`gm_from_bias_instability`]: the Allan deviation of such a
//!   process peaks at `GM_PEAK.1 · σ` (0.6174 σ, i.e. 0.4365·√(q·τc) with q = 2σ²/τc the
//!   driving noise's density) at τ = `GM_PEAK.0 · τc` (1.8926 τc), matched to the floor
//!   `0.664·B` at τmin, the minimum of the fitted model's Allan deviation; so
//!   σ = 0.664 B / 0.6174 = 1.076 B and τc = τmin / 1.8926.
//!
//! An optional `inflation` (≥ 1, default 1: off) multiplies every noise value written, since a
//! static lab record gives a lower bound of what a moving platform sees; the file states it
//! when it is used. References: Kalibr's wiki "IMU Noise Model"; OpenVINS's propagation notes;
//! PX4's EKF2 parameter reference and `EKF/covariance.cpp`; KF-GINS's `kf-gins.yaml`.

use serde::Deserialize;

use crate::allan::noise_model::{Coefficient, NoiseModel, FLICKER_FLOOR};
use crate::allan::terms::{Sensor, Term, Terms};
use crate::allan::units::{
    factor_and_unit, kalibr_yaml, sample_unit, yaml_float, AccelUnit, RateUnit, SampleUnit,
    UnitSystem,
};
use crate::error::{Error, Result};
use crate::noise::TermKind;

/// The function named in errors.
const WHAT: &str = "allan::config";

/// What the writers are given: one model (a gyro, as `kalibrYaml(model, …)` has always taken)
/// or the models of an IMU.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(
    untagged,
    expecting = "a fitNoiseModel (or fitGmwm) result, or { gyro, accel } of them, each one model or an array with one per axis (null for an axis without a model)"
)]
pub enum ConfigInput {
    /// `{ gyro?, accel? }`.
    Imu(ImuModels),
    /// One gyro model.
    Single(AxisModel),
}

/// The models of an IMU's gyros and accelerometers.
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ImuModels {
    /// The gyro model(s).
    pub gyro: Option<Axes>,
    /// The accelerometer model(s).
    pub accel: Option<Axes>,
}

/// One model for a sensor, or one per axis.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum Axes {
    /// One per axis (x, y, z when there are three); `null` for an axis without a model (its
    /// fit failed), which keeps the other axes' names and is named in a WARNING line.
    Many(Vec<Option<AxisModel>>),
    /// One for the sensor.
    One(AxisModel),
}

/// The model of one axis.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum AxisModel {
    /// A `fitGmwm` result (told apart by its `terms` array).
    Gmwm(GmwmModel),
    /// A `fitNoiseModel` result.
    Allan(Box<NoiseModel>),
}

/// The part of a `fitGmwm` result the writers read (other keys are ignored).
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct GmwmModel {
    /// The fitted terms.
    pub terms: Vec<GmwmTerm>,
    /// The scales of the fit, the first of which is the sample interval (absent: not known).
    #[serde(default)]
    pub implied: Option<GmwmScales>,
    /// The confidence of the terms' intervals (absent: not known, and not stated).
    #[serde(default)]
    pub confidence: Option<f64>,
    /// The white part as one density N (u·√s) with its interval, when a GM is faster than one
    /// sample (absent: none, or a result from before it was returned).
    #[serde(default, rename = "whiteNoise")]
    pub white_noise: Option<Coefficient>,
}

/// The scales of a `fitGmwm` result's `implied` (its `wv` is not read).
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
pub struct GmwmScales {
    /// τ, s: the first is the sample interval Δt.
    #[serde(default)]
    pub tau: Vec<f64>,
}

/// One GMWM term as `fitGmwm` returns it.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct GmwmTerm {
    /// `'QN' | 'WN' | 'RW' | 'DR' | 'GM'`.
    #[serde(rename = "type")]
    pub kind: TermKind,
    /// The estimates.
    #[serde(flatten)]
    pub value: GmwmValues,
    /// Lower ends.
    #[serde(default)]
    pub low: GmwmValues,
    /// Upper ends.
    #[serde(default)]
    pub high: GmwmValues,
}

/// The continuous-time parameters of a GMWM term (`null` or absent: not this term's).
#[derive(Debug, Clone, Copy, PartialEq, Default, Deserialize)]
#[serde(rename_all = "camelCase", default)]
pub struct GmwmValues {
    /// QN: Q, u·s.
    pub quantization: Option<f64>,
    /// WN: N, u·√s.
    pub angle_random_walk: Option<f64>,
    /// RW: K, u/√s.
    pub rate_random_walk: Option<f64>,
    /// DR: R, u/s.
    pub rate_ramp: Option<f64>,
    /// GM: stationary σ, u.
    pub sigma_b: Option<f64>,
    /// GM: correlation time, s.
    pub tau_c: Option<f64>,
}

/// Which file [`filter_config`] writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Format {
    /// Kalibr's `imu.yaml`.
    #[default]
    Kalibr,
    /// OpenVINS's `kalibr_imu_chain.yaml`.
    Openvins,
    /// VINS-Fusion's IMU keys.
    VinsFusion,
    /// PX4 EKF2's parameters.
    Px4,
    /// A Gauss–Markov bias table with KF-GINS's `imunoise` block.
    GaussMarkov,
}

impl Format {
    /// The name `filterConfig`'s `format` option gives it.
    pub fn js_name(self) -> &'static str {
        match self {
            Format::Kalibr => "kalibr",
            Format::Openvins => "openvins",
            Format::VinsFusion => "vins-fusion",
            Format::Px4 => "px4",
            Format::GaussMarkov => "gauss-markov",
        }
    }
}

/// What [`filter_config`] is asked (`filterConfig`'s options).
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(rename_all = "camelCase", default, deny_unknown_fields)]
pub struct ConfigOptions {
    /// The file to write (default Kalibr).
    pub format: Format,
    /// The IMU's sample rate, Hz (Kalibr and OpenVINS write it as `update_rate`).
    pub rate: Option<f64>,
    /// The unit of the gyro samples the gyro models were fitted to.
    pub rate_unit: Option<RateUnit>,
    /// The unit of the accelerometer samples.
    pub accel_unit: Option<AccelUnit>,
    /// The ROS topic (Kalibr, OpenVINS: `rostopic`, a stated placeholder `/imu0` when absent;
    /// VINS-Fusion: `imu_topic`, written only when given).
    pub topic: Option<String>,
    /// Every noise value × this (≥ 1; default 1, off).
    pub inflation: Option<f64>,
    /// PX4: EKF2's prediction period `EKF2_PREDICT_US`, µs (default 10 000, PX4's own).
    pub predict_us: Option<f64>,
}

/// What [`kalibr_config`] is asked (`kalibrYaml`'s options).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct KalibrOptions {
    /// The sample rate, Hz.
    pub rate: f64,
    /// The unit of the gyro samples.
    #[serde(default)]
    pub rate_unit: Option<RateUnit>,
    /// The unit of the accelerometer samples.
    #[serde(default)]
    pub accel_unit: Option<AccelUnit>,
    /// The ROS topic.
    #[serde(default)]
    pub topic: Option<String>,
    /// Every noise value × this (≥ 1; default 1, off).
    #[serde(default)]
    pub inflation: Option<f64>,
}

/// `kalibrYaml(models, options)`: the one-gyro-model form with only `rateUnit` and `rate` is
/// [`kalibr_yaml`]'s text, unchanged; anything else is [`filter_config`]'s Kalibr file.
///
/// # Errors
/// As [`filter_config`].
pub fn kalibr_config(input: &ConfigInput, options: &KalibrOptions) -> Result<String> {
    if let (ConfigInput::Single(AxisModel::Allan(model)), Some(unit), None, None, None) = (
        input,
        options.rate_unit,
        options.accel_unit,
        &options.topic,
        options.inflation,
    ) {
        return kalibr_yaml(model, unit, options.rate);
    }
    filter_config(
        input,
        &ConfigOptions {
            format: Format::Kalibr,
            rate: Some(options.rate),
            rate_unit: options.rate_unit,
            accel_unit: options.accel_unit,
            topic: options.topic.clone(),
            inflation: options.inflation,
            predict_us: None,
        },
    )
}

/// The configuration file `options.format` names, for the models `input`.
///
/// # Errors
/// [`Error::InvalidOption`] for a missing or meaningless option (a unit for a sensor not given,
/// a rate for a format that has none, an inflation below 1, a topic with a line break);
/// [`Error::InvalidInput`] when no model is given or a coefficient is negative or not finite.
pub fn filter_config(input: &ConfigInput, options: &ConfigOptions) -> Result<String> {
    let imu = Imu::resolve(input, options)?;
    check_options(options)?;
    let inflation = options.inflation.unwrap_or(1.0);
    let w = Writer {
        imu: &imu,
        inflation,
        overflow: std::cell::Cell::new(None),
    };
    let text = match options.format {
        Format::Kalibr => w.kalibr(required_rate(options)?, options.topic.as_deref()),
        Format::Openvins => w.openvins(required_rate(options)?, options.topic.as_deref()),
        Format::VinsFusion => w.vins_fusion(required_rate(options)?, options.topic.as_deref()),
        Format::Px4 => w.px4(options.predict_us.unwrap_or(PX4_PREDICT_US)),
        Format::GaussMarkov => w.gauss_markov(),
    };
    match w.overflow.get() {
        None => Ok(text),
        Some(key) => Err(Error::InvalidInput {
            what: WHAT,
            message: format!(
                "{key} comes out infinite or NaN: the model's coefficients (or the inflation, \
                 predictUs) are out of range"
            ),
        }),
    }
}

/// PX4's default `EKF2_PREDICT_US`, µs.
pub const PX4_PREDICT_US: f64 = 10_000.0;

fn invalid(name: &str, message: String) -> Error {
    Error::InvalidOption {
        name: name.into(),
        message,
    }
}

/// The options that must be there, the ones that must not, and their ranges.
fn check_options(o: &ConfigOptions) -> Result<()> {
    let format = o.format;
    let unused = |name: &str| {
        invalid(
            name,
            format!(
                "is not used by the '{}' format (it would be ignored)",
                format.js_name()
            ),
        )
    };
    let rated = matches!(
        format,
        Format::Kalibr | Format::Openvins | Format::VinsFusion
    );
    if o.rate.is_some() && !rated {
        return Err(unused("rate"));
    }
    if o.topic.is_some() && matches!(format, Format::Px4 | Format::GaussMarkov) {
        return Err(unused("topic"));
    }
    if o.predict_us.is_some() && format != Format::Px4 {
        return Err(unused("predict_us"));
    }
    if let Some(p) = o.predict_us {
        if !(p > 0.0 && p.is_finite()) {
            return Err(invalid(
                "predict_us",
                format!("EKF2's prediction period must be positive (µs), found {p}"),
            ));
        }
    }
    if let Some(f) = o.inflation {
        if !(1.0..=1000.0).contains(&f) {
            return Err(invalid(
                "inflation",
                format!("must be a factor from 1 (off) to 1000, found {f}"),
            ));
        }
    }
    if let Some(t) = &o.topic {
        if t.is_empty() || t.chars().any(|c| c.is_control() || c == '#') {
            return Err(invalid(
                "topic",
                format!(
                    "must be a non-empty topic name without control characters or '#', found {t:?}"
                ),
            ));
        }
    }
    Ok(())
}

fn required_rate(o: &ConfigOptions) -> Result<f64> {
    match o.rate {
        Some(r) if r > 0.0 && r.is_finite() => Ok(r),
        Some(r) => Err(invalid(
            "rate",
            format!("the sample rate must be positive (Hz), found {r}"),
        )),
        None => Err(invalid(
            "rate",
            format!(
                "is required by the '{}' format ({}, Hz)",
                o.format.js_name(),
                if o.format == Format::VinsFusion {
                    "its keys are per-sample values at the IMU's rate"
                } else {
                    "its update_rate"
                }
            ),
        )),
    }
}

// ---- the models, resolved ---------------------------------------------------------------

/// One axis: its five coefficients in u, where they came from, and its Gauss–Markov terms.
#[derive(Debug, Clone)]
struct Axis {
    terms: Terms<Option<Coefficient>>,
    /// The confidence of the intervals (NaN: not known).
    confidence: f64,
    source: String,
    /// GMWM `GM` terms: (σ_b, τc) in u and s.
    gm: Vec<(f64, f64)>,
    /// GMWM `GM` terms with τc under the sample interval: (σ_b, τc, Δt) in u, s and s. White
    /// noise seen through a filter, not a bias: no writer takes them as one; N counts them.
    sub_sample_gm: Vec<(f64, f64, f64)>,
}

/// The axes of one sensor with their unit (None: an axis given as `null`, no model).
#[derive(Debug, Clone)]
struct SensorModels {
    unit: SampleUnit,
    axes: Vec<Option<Axis>>,
}

/// The IMU as the writers see it.
#[derive(Debug, Clone)]
struct Imu {
    gyro: Option<SensorModels>,
    accel: Option<SensorModels>,
}

impl Imu {
    fn resolve(input: &ConfigInput, o: &ConfigOptions) -> Result<Imu> {
        let (gyro, accel) = match input {
            ConfigInput::Single(m) => (Some(vec![Some(m)]), None),
            ConfigInput::Imu(imu) => (
                imu.gyro.as_ref().map(Axes::list),
                imu.accel.as_ref().map(Axes::list),
            ),
        };
        let gyro = gyro.filter(|a| !a.is_empty());
        let accel = accel.filter(|a| !a.is_empty());
        for (name, axes) in [("gyro", &gyro), ("accel", &accel)] {
            if axes.as_ref().is_some_and(|a| a.iter().all(Option::is_none)) {
                return Err(Error::InvalidInput {
                    what: WHAT,
                    message: format!(
                        "{name}: every axis is null (no model): leave {name} out instead"
                    ),
                });
            }
        }
        if gyro.is_none() && accel.is_none() {
            return Err(Error::InvalidInput {
                what: WHAT,
                message: "no model given: pass { gyro, accel } with at least one model".into(),
            });
        }
        if gyro.is_none() && o.rate_unit.is_some() {
            return Err(invalid("rate_unit", "is given but no gyro model is".into()));
        }
        if accel.is_none() && o.accel_unit.is_some() {
            return Err(invalid(
                "accel_unit",
                "is given but no accel model is".into(),
            ));
        }
        let resolve = |sensor: Sensor, models: &[Option<&AxisModel>]| -> Result<SensorModels> {
            let unit = match sensor {
                Sensor::Gyro => sample_unit(sensor, o.rate_unit, None)?,
                Sensor::Accel => sample_unit(sensor, None, o.accel_unit)?,
            };
            let axes = models
                .iter()
                .enumerate()
                .map(|(i, m)| {
                    m.map(|m| Axis::resolve(m, sensor, i, models.len()))
                        .transpose()
                })
                .collect::<Result<_>>()?;
            Ok(SensorModels { unit, axes })
        };
        Ok(Imu {
            gyro: gyro.map(|g| resolve(Sensor::Gyro, &g)).transpose()?,
            accel: accel.map(|a| resolve(Sensor::Accel, &a)).transpose()?,
        })
    }
}

impl Axes {
    fn list(&self) -> Vec<Option<&AxisModel>> {
        match self {
            Axes::Many(v) => v.iter().map(Option::as_ref).collect(),
            Axes::One(m) => vec![Some(m)],
        }
    }
}

/// `x`, `y`, `z` for three axes, `1`, `2`, … otherwise.
fn axis_label(i: usize, n: usize) -> String {
    match (n, i) {
        (3, 0) => "x".into(),
        (3, 1) => "y".into(),
        (3, 2) => "z".into(),
        _ => format!("{}", i + 1),
    }
}

impl Axis {
    fn resolve(model: &AxisModel, sensor: Sensor, i: usize, n: usize) -> Result<Axis> {
        let where_ = || format!("{sensor:?} axis {}", axis_label(i, n)).to_lowercase();
        let axis = match model {
            AxisModel::Allan(m) => {
                m.check(WHAT, &where_())?;
                Axis {
                    terms: m.terms,
                    confidence: m.confidence,
                    source: format!(
                        "fitNoiseModel, {}",
                        format!("{:?}", m.method).to_lowercase()
                    ),
                    gm: Vec::new(),
                    sub_sample_gm: Vec::new(),
                }
            }
            AxisModel::Gmwm(g) => from_gmwm(g),
        };
        if axis.terms.iter().all(|(_, c)| c.is_none())
            && axis.gm.is_empty()
            && axis.sub_sample_gm.is_empty()
        {
            return Err(Error::InvalidInput {
                what: WHAT,
                message: format!(
                    "{}: the model has no coefficient (expected a fitNoiseModel or fitGmwm result)",
                    where_()
                ),
            });
        }
        for (term, c) in axis.terms.iter() {
            if let Some(c) = c {
                if !(c.value.is_finite() && c.value >= 0.0) {
                    return Err(Error::InvalidInput {
                        what: WHAT,
                        message: format!(
                            "{}: {} = {}, not a finite value ≥ 0",
                            where_(),
                            term.field(),
                            c.value
                        ),
                    });
                }
            }
        }
        if let Some((s, t)) = axis
            .gm
            .iter()
            .copied()
            .chain(axis.sub_sample_gm.iter().map(|&(s, t, _)| (s, t)))
            .find(|(s, t)| !(s.is_finite() && *s >= 0.0 && t.is_finite() && *t > 0.0))
        {
            return Err(Error::InvalidInput {
                what: WHAT,
                message: format!("{}: a GM term with sigmaB = {s}, tauC = {t}", where_()),
            });
        }
        Ok(axis)
    }
}

/// The N, K, Q, R and GM terms of a GMWM fit (a term at its bound 0 is kept: its value says so;
/// a GM with τc under the sample interval, `implied.tau[0]`, is set apart).
fn from_gmwm(g: &GmwmModel) -> Axis {
    let mut terms: Terms<Option<Coefficient>> = Terms::splat(None);
    let mut gm = Vec::new();
    let mut sub_sample_gm = Vec::new();
    let dt = g
        .implied
        .as_ref()
        .and_then(|i| i.tau.first().copied())
        .filter(|t| t.is_finite() && *t > 0.0);
    for t in &g.terms {
        let pick = |f: fn(&GmwmValues) -> Option<f64>| {
            f(&t.value).map(|value| Coefficient {
                value,
                low: f(&t.low).unwrap_or(f64::NAN),
                high: f(&t.high).unwrap_or(f64::NAN),
            })
        };
        match t.kind {
            TermKind::Qn => terms.quantization = pick(|v| v.quantization),
            TermKind::Wn => terms.angle_random_walk = pick(|v| v.angle_random_walk),
            TermKind::Rw => terms.rate_random_walk = pick(|v| v.rate_random_walk),
            TermKind::Dr => terms.rate_ramp = pick(|v| v.rate_ramp),
            TermKind::Gm => {
                let sigma = t.value.sigma_b.unwrap_or(f64::NAN);
                let tau = t.value.tau_c.unwrap_or(f64::NAN);
                match dt {
                    Some(dt) if tau < dt => sub_sample_gm.push((sigma, tau, dt)),
                    _ => gm.push((sigma, tau)),
                }
            }
        }
    }
    if !sub_sample_gm.is_empty() {
        // N² adds up over the white parts; its interval comes with the fit (`whiteNoise`, from
        // the fit's covariance of the terms, which trade off), or is not known.
        let wn = terms.angle_random_walk.map_or(0.0, |c| c.value);
        let total = sub_sample_gm
            .iter()
            .map(|&g| white_equivalent(g).powi(2))
            .sum::<f64>()
            + wn * wn;
        let interval = g
            .white_noise
            .filter(|w| (w.value / total.sqrt() - 1.0).abs() < 1e-9)
            .map_or((f64::NAN, f64::NAN), |w| (w.low, w.high));
        terms.angle_random_walk = Some(Coefficient {
            value: total.sqrt(),
            low: interval.0,
            high: interval.1,
        });
    }
    Axis {
        terms,
        confidence: g
            .confidence
            .filter(|c| c.is_finite() && *c > 0.0 && *c < 1.0)
            .unwrap_or(f64::NAN),
        source: GMWM_SOURCE.into(),
        gm,
        sub_sample_gm,
    }
}

/// A term of one sensor in SI: the largest axis's value, and every axis's.
struct Pick {
    /// The largest value, its interval, and the axis it came from.
    value: f64,
    low: f64,
    high: f64,
    axis: usize,
    /// Every axis's value (None: not shown there).
    all: Vec<Option<f64>>,
    unit: &'static str,
}

impl SensorModels {
    fn pick(&self, term: Term) -> Option<Pick> {
        let (f, unit) = factor_and_unit(term, self.unit, UnitSystem::Si);
        let all: Vec<Option<f64>> = self
            .axes
            .iter()
            .map(|a| a.as_ref().and_then(|a| a.terms[term]).map(|c| c.value * f))
            .collect();
        let (axis, value) = all
            .iter()
            .enumerate()
            .filter_map(|(i, v)| v.map(|v| (i, v)))
            .max_by(|a, b| a.1.total_cmp(&b.1))?;
        let c = self.axes.get(axis)?.as_ref()?.terms[term]?;
        Some(Pick {
            value,
            low: c.low * f,
            high: c.high * f,
            axis,
            all,
            unit,
        })
    }

    fn sensor(&self) -> Sensor {
        self.unit.sensor()
    }

    /// The labels of the axes given as `null`.
    fn missing(&self) -> Vec<String> {
        let n = self.axes.len();
        (0..n)
            .filter(|&i| self.axes[i].is_none())
            .map(|i| axis_label(i, n))
            .collect()
    }

    /// Whether every axis with a model is a GMWM fit (a term it lacks is not in its model).
    fn all_gmwm(&self) -> bool {
        self.axes.iter().flatten().all(|a| a.source == GMWM_SOURCE)
    }

    /// The largest upper interval end of a term over the axes, in SI (NaN: none known).
    fn highest(&self, term: Term) -> f64 {
        let (f, _) = factor_and_unit(term, self.unit, UnitSystem::Si);
        self.axes
            .iter()
            .flatten()
            .filter_map(|a| a.terms[term].map(|c| c.high * f))
            .filter(|h| h.is_finite() && *h > 0.0)
            .fold(f64::NAN, f64::max)
    }
}

/// The source named for a `fitGmwm` model.
const GMWM_SOURCE: &str = "fitGmwm";

// ---- the writers ------------------------------------------------------------------------

struct Writer<'a> {
    imu: &'a Imu,
    inflation: f64,
    /// The first value that came out infinite or NaN (a model or an option far out of range).
    overflow: std::cell::Cell<Option<&'static str>>,
}

/// Kalibr's four keys: (sensor, term, key).
const KALIBR_KEYS: [(Sensor, Term, &str); 4] = [
    (
        Sensor::Gyro,
        Term::AngleRandomWalk,
        "gyroscope_noise_density",
    ),
    (Sensor::Gyro, Term::RateRandomWalk, "gyroscope_random_walk"),
    (
        Sensor::Accel,
        Term::AngleRandomWalk,
        "accelerometer_noise_density",
    ),
    (
        Sensor::Accel,
        Term::RateRandomWalk,
        "accelerometer_random_walk",
    ),
];

impl Writer<'_> {
    /// `x` as written (`{:.6e}`), remembering `key` when it is not finite.
    fn num(&self, key: &'static str, x: f64) -> String {
        if !x.is_finite() && self.overflow.get().is_none() {
            self.overflow.set(Some(key));
        }
        yaml_float(x)
    }

    fn sensor(&self, sensor: Sensor) -> Option<&SensorModels> {
        match sensor {
            Sensor::Gyro => self.imu.gyro.as_ref(),
            Sensor::Accel => self.imu.accel.as_ref(),
        }
    }

    /// The comment lines every file opens with: the models' sources and the inflation.
    fn provenance(&self, largest: bool) -> String {
        let mut out = String::new();
        for s in [&self.imu.gyro, &self.imu.accel].into_iter().flatten() {
            let n = s.axes.len();
            let mut sources: Vec<&str> =
                s.axes.iter().flatten().map(|a| a.source.as_str()).collect();
            sources.dedup();
            let models = s.axes.iter().flatten().count();
            out += &format!(
                "# {}: {} ({}){}\n",
                sensor_word(s.sensor()),
                match (models == n, n) {
                    (true, 1) => "1 axis model".to_string(),
                    (true, _) => format!("{n} axis models"),
                    (false, _) => format!("{n} axes, {models} with a model"),
                },
                sources.join(", "),
                if n > 1 && largest {
                    "; each key takes the largest axis, as Kalibr users do"
                } else {
                    ""
                }
            );
        }
        for s in [&self.imu.gyro, &self.imu.accel].into_iter().flatten() {
            for label in s.missing() {
                out += &format!(
                    "# WARNING: {} axis {label}: no model given (null): the values below exclude it\n",
                    sensor_word(s.sensor())
                );
            }
        }
        if self.inflation != 1.0 {
            out += &format!(
                "# inflation: every noise value below is the fit's × {f}: σ × {f} (variance × {f}²; \
                 option inflation)\n",
                f = self.inflation
            );
        }
        out
    }

    /// `key: value   # what, unit, axes, interval`, or a comment when there is no value (a
    /// term not shown, or a value not positive: no filter takes a density ≤ 0). `unit`: the
    /// unit written (None: the continuous SI unit when `scale` is 1, else none).
    fn line(
        &self,
        indent: &str,
        key: &'static str,
        (sensor, term): (Sensor, Term),
        scale: f64,
        unit: Option<&str>,
    ) -> String {
        let Some(s) = self.sensor(sensor) else {
            return format!("{indent}# {key}: no {} model given\n", sensor_word(sensor));
        };
        let name = term.name(sensor);
        let Some(p) = s.pick(term) else {
            if s.all_gmwm() {
                return format!(
                    "{indent}# {key}: not in the GMWM model (no {} term: {name} {}; fit one, or put \
                     an upper bound of your own)\n",
                    gmwm_type(term),
                    term.symbol()
                );
            }
            return format!(
                "{indent}# {key}: not shown by the data ({name} {}; put an upper bound of your own)\n",
                term.symbol()
            );
        };
        let f = scale * self.inflation;
        let unit = match unit {
            Some(u) => u.to_string(),
            None if scale == 1.0 => p.unit.to_string(),
            None => String::new(),
        };
        let unit = if unit.is_empty() {
            String::new()
        } else {
            format!(", {unit}")
        };
        let written = p.value * f;
        if written <= 0.0 {
            let high = s.highest(term) * f;
            let bound = if high.is_finite() {
                format!(
                    "its upper bound is {}{unit} (the interval's high end): write that, or a bound of \
                     your own, if the filter needs a value",
                    yaml_float(high)
                )
            } else {
                "no upper bound can be read: put one of your own".into()
            };
            return format!(
                "{indent}# {key}: not written: the fit gives 0 ({name} {}, at its bound; a filter \
                 takes no value ≤ 0); {bound}\n",
                term.symbol()
            );
        }
        format!(
            "{indent}{key}: {}   # {name} {}{unit}{}{}{}\n",
            self.num(key, written),
            term.symbol(),
            axes_note(&p, f),
            interval_note(s, &p, f),
            sub_sample_in_n(s, &p, term),
        )
    }

    fn kalibr(&self, rate: f64, topic: Option<&str>) -> String {
        let mut out = String::from("# IMU noise from gyrokit, for Kalibr's imu.yaml.\n");
        out += KALIBR_CONVENTION;
        out += &self.provenance(true);
        for (sensor, term, key) in KALIBR_KEYS {
            out += &self.line("", key, (sensor, term), 1.0, None);
        }
        out += &topic_line("", "rostopic", topic);
        out += &format!("update_rate: {rate}   # Hz\n");
        out
    }

    fn openvins(&self, rate: f64, topic: Option<&str>) -> String {
        let mut out = String::from(
            "%YAML:1.0 # need to specify the file type at the top!\n\
             # IMU noise from gyrokit, for OpenVINS's kalibr_imu_chain.yaml.\n",
        );
        out += KALIBR_CONVENTION;
        out += "# OpenVINS discretizes them itself. The IMU intrinsics (model, Dw, Da, Tg, \
                R_IMUtoGYRO/ACC) are Kalibr's calibration's, not a noise model's: add them.\n";
        out += &self.provenance(true);
        out += "imu0:\n  T_i_b:\n";
        for row in 0..4 {
            let cells: Vec<&str> = (0..4)
                .map(|c| if c == row { "1.0" } else { "0.0" })
                .collect();
            out += &format!("    - [{}]\n", cells.join(", "));
        }
        for (sensor, term, key) in [
            KALIBR_KEYS[2],
            KALIBR_KEYS[3],
            KALIBR_KEYS[0],
            KALIBR_KEYS[1],
        ] {
            out += &self.line("  ", key, (sensor, term), 1.0, None);
        }
        out += &topic_line("  ", "rostopic", topic);
        out += "  time_offset: 0.0   # s, Kalibr's camera-IMU calibration gives it\n";
        out += &format!("  update_rate: {}   # Hz\n", yaml_rate(rate));
        out
    }

    fn vins_fusion(&self, rate: f64, topic: Option<&str>) -> String {
        let mut out = String::from("# IMU noise from gyrokit, for VINS-Fusion's config yaml.\n");
        out += "# Convention: discrete, per IMU sample at the rate f below, σ (not σ²), SI units: \
                acc_n m/s², gyr_n rad/s, acc_w m/s³, gyr_w rad/s². VINS-Fusion's midpoint \
                integration (integration_base.h) adds (dt/2)²·gyr_n² at each end of a step, \
                0.5·dt²·gyr_n² per step, to the angle, and dt²·gyr_w² to the bias (acc \
                likewise): matching the continuous N²·dt and K²·dt gives gyr_n = N·√(2f) and \
                gyr_w = K·√f, N and K the continuous densities of Kalibr's imu.yaml (each \
                line's comment ends with the continuous value; its axes and interval are \
                discrete, as the key).\n";
        out += &format!(
            "# f = {} Hz (option rate, the rate analysed): √(2f) = {:.6}, √f = {:.6}. At another \
             IMU rate the keys change: write them again for it. Its example files use values \
             10–100 times an Allan fit's (see option inflation).\n",
            yaml_rate(rate),
            (2.0 * rate).sqrt(),
            rate.sqrt()
        );
        out += &self.provenance(true);
        if topic.is_some() {
            out += &topic_line("", "imu_topic", topic);
        }
        for (sensor, term, key, unit) in [
            (Sensor::Accel, Term::AngleRandomWalk, "acc_n", "m/s²"),
            (Sensor::Gyro, Term::AngleRandomWalk, "gyr_n", "rad/s"),
            (Sensor::Accel, Term::RateRandomWalk, "acc_w", "m/s³"),
            (Sensor::Gyro, Term::RateRandomWalk, "gyr_w", "rad/s²"),
        ] {
            let scale = match term {
                Term::AngleRandomWalk => (2.0 * rate).sqrt(),
                _ => rate.sqrt(),
            };
            let line = self.line("", key, (sensor, term), scale, Some(unit));
            out += &match self.sensor(sensor).and_then(|s| s.pick(term)) {
                Some(p) if !line.starts_with('#') => {
                    line.trim_end().to_string()
                        + &format!(
                            "; continuous {} = {:.4e} {}\n",
                            term.symbol(),
                            p.value * self.inflation,
                            p.unit
                        )
                }
                _ => line,
            };
        }
        out
    }

    fn px4(&self, predict_us: f64) -> String {
        let dt = predict_us * 1e-6;
        let mut out = String::from(
            "# PX4 EKF2 IMU noise from gyrokit: a shell script of `param set NAME VALUE` lines, for \
             the MAVLink console (nsh) or an airframe/extras script; not a QGroundControl .params \
             file.\n",
        );
        out +=
            "# Convention: discrete, per EKF2 prediction step dt: EKF2 adds (dt·EKF2_GYR_NOISE)² \
                to each angle's variance and (dt·EKF2_GYR_B_NOISE)² to each gyro bias's (ACC \
                likewise for velocity and accelerometer bias): σ (not σ²) of the rate in rad/s, \
                m/s² and of the bias's rate of change in rad/s², m/s³. From the continuous \
                densities N (white) and K (bias random walk): N²·dt = (dt·σ)² gives σ = N/√dt, \
                K²·dt = (dt·σ_b)² gives σ_b = K/√dt.\n";
        out += &format!(
            "# dt = {dt} s (EKF2_PREDICT_US = {predict_us}{}): 1/√dt = {:.6}\n",
            if predict_us == PX4_PREDICT_US {
                ", PX4's default; option predictUs"
            } else {
                ", option predictUs"
            },
            1.0 / dt.sqrt()
        );
        out += "# PX4's own defaults are far larger: they also cover vibration and model error, \
                which a static record does not show (see option inflation).\n";
        out += &self.provenance(true);
        let scale = 1.0 / dt.sqrt();
        for (sensor, term, key, unit) in [
            (
                Sensor::Gyro,
                Term::AngleRandomWalk,
                "EKF2_GYR_NOISE",
                "rad/s",
            ),
            (
                Sensor::Accel,
                Term::AngleRandomWalk,
                "EKF2_ACC_NOISE",
                "m/s²",
            ),
            (
                Sensor::Gyro,
                Term::RateRandomWalk,
                "EKF2_GYR_B_NOISE",
                "rad/s²",
            ),
            (
                Sensor::Accel,
                Term::RateRandomWalk,
                "EKF2_ACC_B_NOISE",
                "m/s³",
            ),
        ] {
            let line = self.line("", key, (sensor, term), scale, Some(""));
            // `key: v   # …` → `param set key v   # unit, …`
            out += &match line.split_once(": ") {
                Some((k, rest)) if !k.starts_with('#') => {
                    let (v, note) = rest.split_once("   # ").unwrap_or((rest.trim_end(), ""));
                    let range = px4_range_note(key, v.parse().unwrap_or(f64::NAN));
                    format!(
                        "param set {k} {v}   # {unit}, {}{range}",
                        if note.is_empty() { "\n" } else { note }
                    )
                }
                _ => line,
            };
        }
        out
    }
}

/// PX4's documented range of its IMU noise parameters (its `ekf2` parameter definitions: the
/// ground station and `param set` hold a value to them).
const PX4_RANGES: [(&str, f64, f64); 4] = [
    ("EKF2_GYR_NOISE", 1e-4, 0.1),
    ("EKF2_ACC_NOISE", 0.01, 1.0),
    ("EKF2_GYR_B_NOISE", 0.0, 0.01),
    ("EKF2_ACC_B_NOISE", 0.0, 0.01),
];

/// `# WARNING …` lines when `v` lies outside the parameter's documented range.
fn px4_range_note(key: &str, v: f64) -> String {
    let Some(&(_, min, max)) = PX4_RANGES.iter().find(|r| r.0 == key) else {
        return String::new();
    };
    let side = if v < min {
        format!("below PX4's documented minimum {min}")
    } else if v > max {
        format!("above PX4's documented maximum {max}")
    } else {
        return String::new();
    };
    format!(
        "# WARNING: {key} {v:e} is {side}: PX4's ground station refuses it and PX4 may hold it \
         to the range, so EKF2 would run with another value than this one\n"
    )
}

const KALIBR_CONVENTION: &str = "# Convention: continuous-time noise densities of Kalibr's IMU \
     noise model, σ (not σ²), SI units: *_noise_density (white noise) in rad/s/√Hz and \
     m/s²/√Hz, *_random_walk (bias random walk) in rad/s²/√Hz and m/s³/√Hz.\n";

fn sensor_word(sensor: Sensor) -> &'static str {
    match sensor {
        Sensor::Gyro => "gyroscope",
        Sensor::Accel => "accelerometer",
    }
}

fn topic_line(indent: &str, key: &str, topic: Option<&str>) -> String {
    match topic {
        Some(t) => format!("{indent}{key}: {t}\n"),
        None => {
            format!("{indent}{key}: /imu0   # a placeholder (option topic): your IMU's topic\n")
        }
    }
}

/// The GMWM term type of a coefficient.
fn gmwm_type(term: Term) -> &'static str {
    match term {
        Term::Quantization => "QN",
        Term::AngleRandomWalk => "WN",
        Term::BiasInstability => "GM",
        Term::RateRandomWalk => "RW",
        Term::RateRamp => "DR",
    }
}

/// A rate as YAML reads a float (`200.0`, `0.5`): Display never uses an exponent.
fn yaml_rate(rate: f64) -> String {
    let text = format!("{rate}");
    if text.contains('.') {
        text
    } else {
        text + ".0"
    }
}

/// `; largest: axis y (x: 1.2e-4, y: 1.3e-4, z: —)` for several axes, nothing for one.
fn axes_note(p: &Pick, f: f64) -> String {
    let n = p.all.len();
    if n < 2 {
        return String::new();
    }
    let all: Vec<String> = p
        .all
        .iter()
        .enumerate()
        .map(|(i, v)| {
            let v = v.map_or("—".to_string(), |v| format!("{:.4e}", v * f));
            format!("{}: {v}", axis_label(i, n))
        })
        .collect();
    format!(
        "; largest: axis {} ({})",
        axis_label(p.axis, n),
        all.join(", ")
    )
}

/// For N from a GMWM fit with a GM term shorter than a sample: that it is counted in.
fn sub_sample_in_n(s: &SensorModels, p: &Pick, term: Term) -> &'static str {
    let axis = s.axes.get(p.axis).and_then(Option::as_ref);
    let counted = axis.is_some_and(|a| !a.sub_sample_gm.is_empty());
    let with_interval = axis
        .and_then(|a| a.terms.angle_random_walk)
        .is_some_and(|c| c.high.is_finite());
    match (term == Term::AngleRandomWalk && counted, with_interval) {
        (false, _) => "",
        (true, true) => {
            "; with the white noise of a GM term whose tau_c is under the sample interval \
             (N² = σ_b²·Δt·(1 + φ)/(1 − φ)), its interval from the fit's covariance of both"
        }
        (true, false) => {
            "; with the white noise of a GM term whose tau_c is under the sample interval \
             (N² = σ_b²·Δt·(1 + φ)/(1 − φ)), no interval"
        }
    }
}

/// `; 68 % interval a … b` when the interval is known.
fn interval_note(s: &SensorModels, p: &Pick, f: f64) -> String {
    let confidence = s
        .axes
        .get(p.axis)
        .and_then(Option::as_ref)
        .map_or(f64::NAN, |a| a.confidence);
    if !(p.low.is_finite() && p.high.is_finite()) {
        return String::new();
    }
    let level = if confidence.is_finite() {
        format!("{:.0} % ", 100.0 * confidence)
    } else {
        String::new()
    };
    format!("; {level}interval {:.3e} … {:.3e}", p.low * f, p.high * f)
}

// ---- Gauss–Markov -----------------------------------------------------------------------

/// The peak of a first-order Gauss–Markov process's Allan deviation: (τ/τc, σ_A/σ) at the
/// maximum of `σ_A²/σ² = (2x − 3 + 4e^{−x} − e^{−2x})/x²`, x = τ/τc (computed in the tests;
/// x = 1.892 618, σ_A/σ = 0.617 364).
pub const GM_PEAK: (f64, f64) = (1.892_618, 0.617_364);

/// `σ_A²(τ)/σ²` of a first-order Gauss–Markov process, x = τ/τc (series below x = 1e-3, where
/// the closed form cancels).
pub fn gm_allan_variance(x: f64) -> f64 {
    if x < 1e-3 {
        // 2x/3 − x²/2 + 7x³/30 …
        return x * (2.0 / 3.0 - x * (0.5 - 7.0 * x / 30.0));
    }
    (2.0 * x - 3.0 + 4.0 * (-x).exp() - (-2.0 * x).exp()) / (x * x)
}

/// The τ of the minimum of the model's Allan deviation (coefficients Q … R), or `None` when
/// it has none (no rising term K or R, or no falling one Q or N). σ²(τ) is convex, so its
/// derivative `−6Q²/τ³ − N²/τ² + K²/3 + R²τ` is increasing: bisection on its sign in log τ.
pub fn model_minimum(c: [f64; 5]) -> Option<f64> {
    let [q, n, _, k, r] = c.map(|v| v * v);
    if (q == 0.0 && n == 0.0) || (k == 0.0 && r == 0.0) {
        return None;
    }
    let slope = |tau: f64| -6.0 * q / tau.powi(3) - n / (tau * tau) + k / 3.0 + r * tau;
    let (mut lo, mut hi) = (-30.0f64, 30.0f64); // log10 τ
    if slope(10f64.powf(lo)) > 0.0 || slope(10f64.powf(hi)) < 0.0 {
        return None;
    }
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if slope(10f64.powf(mid)) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(10f64.powf(0.5 * (lo + hi)))
}

/// A Gauss–Markov bias (σ in u, τc in s) from an Allan fit's bias instability B and the
/// minimum of its fitted curve: σ = FLICKER_FLOOR·B / GM_PEAK.1, τc = τmin / GM_PEAK.0
/// (module notes); `Err` with the reason when B or the minimum is missing.
pub fn gm_from_bias_instability(
    terms: &Terms<Option<Coefficient>>,
) -> std::result::Result<(f64, f64, f64), &'static str> {
    let b = terms
        .bias_instability
        .ok_or("no bias instability B in the fit")?
        .value;
    let c = terms.map(|_, c| c.map_or(0.0, |c| c.value)).into_array();
    let tau_min =
        model_minimum(c).ok_or("the fitted curve has no minimum (no K or R term, or no Q or N)")?;
    Ok((FLICKER_FLOOR * b / GM_PEAK.1, tau_min / GM_PEAK.0, tau_min))
}

/// One Gauss–Markov bias of an axis: σ (SI), τc (s), where it came from.
struct GmBias {
    sigma: f64,
    tau: f64,
    source: String,
}

/// The Gauss–Markov biases of each axis of a sensor, in axis order (label kept), or why an
/// axis has none.
type AxisBiases = Vec<(String, std::result::Result<Vec<GmBias>, String>)>;

/// Why a GMWM GM term with τc under the sample interval is no Gauss–Markov bias.
fn sub_sample_note((sigma, tau, dt): (f64, f64, f64), f: f64, unit: &str) -> String {
    format!(
        "its GM term (sigma {:.4e} {unit}, tau_c {tau:.4e} s) is shorter than the sample \
         interval {dt:.4e} s: white noise seen through a filter (the sensor's, say), not a bias; \
         counted in N as white noise of the same low-frequency density",
        sigma * f
    )
}

/// The white noise N (u·√s) with the low-frequency density of a GM term (σ_b, τc, Δt): the
/// AR(1) `b_k = φ b_{k−1} + e_k` sums to `Var e/(1 − φ)² = σ_b²(1 + φ)/(1 − φ)` per sample.
fn white_equivalent((sigma, tau, dt): (f64, f64, f64)) -> f64 {
    let phi = (-dt / tau).exp();
    sigma * (dt * (1.0 + phi) / (1.0 - phi)).sqrt()
}

impl Writer<'_> {
    fn gm_biases(&self, s: &SensorModels) -> AxisBiases {
        let (f, unit) = factor_and_unit(Term::BiasInstability, s.unit, UnitSystem::Si);
        let n = s.axes.len();
        s.axes
            .iter()
            .enumerate()
            .map(|(i, a)| {
                let label = axis_label(i, n);
                let biases = match a {
                    None => Err("no model given (null)".to_string()),
                    Some(a) if !a.gm.is_empty() => Ok(a
                        .gm
                        .iter()
                        .enumerate()
                        .map(|(k, &(sigma, tau))| GmBias {
                            sigma: sigma * f,
                            tau,
                            source: if a.gm.len() == 1 {
                                "fitGmwm GM term".into()
                            } else {
                                format!("fitGmwm GM term {} of {}", k + 1, a.gm.len())
                            },
                        })
                        .collect()),
                    Some(a) if a.source == GMWM_SOURCE => Err(match a.sub_sample_gm.first() {
                        Some(&g) => sub_sample_note(g, f, unit),
                        None => "no GM term in the GMWM model".to_string(),
                    }),
                    Some(a) => gm_from_bias_instability(&a.terms)
                        .map(|(sigma, tau, tau_min)| {
                            vec![GmBias {
                                sigma: sigma * f,
                                tau,
                                source: format!(
                                    "B = {:.4e} {unit}, τmin = {:.4} s",
                                    a.terms.bias_instability.map_or(f64::NAN, |c| c.value) * f,
                                    tau_min
                                ),
                            }]
                        })
                        .map_err(str::to_string),
                };
                (label, biases)
            })
            .collect()
    }

    fn gauss_markov(&self) -> String {
        let mut out = String::from(
            "# First-order Gauss–Markov bias per axis from gyrokit, for INS filters (KF-GINS and the like).\n",
        );
        out += "# Convention: continuous time, ḃ = −b/τc + w with E[w(t)w(s)] = (2σ²/τc)·δ(t−s): \
                sigma is the bias's stationary standard deviation (σ, not σ²) in SI units, tau_c \
                its correlation time in s.\n";
        out += &format!(
            "# From an Allan fit: sigma = 0.664·B/{} = {:.4}·B and tau_c = τmin/{}, τmin the minimum \
             of the fitted Allan deviation (a Gauss–Markov process's Allan deviation peaks at {}·σ \
             at τ = {}·τc, matched here to the bias-instability floor 0.664·B). A fitGmwm 'GM' \
             term is taken as it is.\n",
            GM_PEAK.1,
            FLICKER_FLOOR / GM_PEAK.1,
            GM_PEAK.0,
            GM_PEAK.1,
            GM_PEAK.0
        );
        out += &self.provenance(false);
        out += "# The table (comments, so that the file stays YAML): sensor axis sigma unit \
                tau_c_s source\n";
        let mut all = Vec::new();
        for s in [&self.imu.gyro, &self.imu.accel].into_iter().flatten() {
            let (g_factor, unit) = factor_and_unit(Term::BiasInstability, s.unit, UnitSystem::Si);
            let word = sensor_word(s.sensor());
            let biases = self.gm_biases(s);
            for (axis, (label, b)) in s.axes.iter().zip(&biases) {
                match b {
                    Ok(b) => {
                        // Other GM terms of the axis, too short to be a bias, are named.
                        for &g in axis.iter().flat_map(|a| &a.sub_sample_gm) {
                            out += &format!(
                                "# {word} {label}: {}: no Gauss–Markov bias from it\n",
                                sub_sample_note(g, g_factor, unit)
                            );
                        }
                        for g in b {
                            let sigma = g.sigma * self.inflation;
                            out += &if sigma > 0.0 {
                                format!(
                                    "# {word} {label} {} {unit} {}   # {}\n",
                                    self.num("sigma", sigma),
                                    self.num("tau_c", g.tau),
                                    g.source
                                )
                            } else {
                                format!(
                                    "# {word} {label}: {} with sigma = {sigma} (at its bound): no \
                                     Gauss–Markov bias\n",
                                    g.source
                                )
                            };
                        }
                    }
                    Err(why) => out += &format!("# {word} {label}: {why}: no Gauss–Markov bias\n"),
                }
            }
            all.push((s, biases));
        }
        out += &self.kf_gins(&all);
        out
    }

    /// KF-GINS's `imunoise` block: every sensor with one model or three axes, each axis with
    /// N and exactly one Gauss–Markov bias, both positive; else not written, saying which axis
    /// lacks what (never a value moved to another axis).
    fn kf_gins(&self, sensors: &[(&SensorModels, AxisBiases)]) -> String {
        let mut out = String::from(
            "# KF-GINS (kf-gins.yaml, imunoise): arw deg/√h and vrw m/s/√h from N; gbstd deg/h and \
             abstd mGal (1e-5 m/s²) from sigma, one Gauss–Markov bias per axis; one corrtime (h) \
             for all axes: the geometric mean of the axes' tau_c. gsstd, asstd (scale factors) \
             are not a noise model's: add them.\n",
        );
        let (mut lines, mut taus, mut why) = (Vec::new(), Vec::new(), Vec::new());
        let mut notes = Vec::new();
        for (s, biases) in sensors {
            let word = sensor_word(s.sensor());
            let (n_key, b_key, n_scale, b_scale) = match s.sensor() {
                Sensor::Gyro => ("arw", "gbstd", 60.0f64.to_degrees(), 3600f64.to_degrees()),
                Sensor::Accel => ("vrw", "abstd", 60.0, 1e5),
            };
            if !matches!(s.axes.len(), 1 | 3) {
                why.push(format!(
                    "{word}: {} axes (KF-GINS takes 3, or one model for all three)",
                    s.axes.len()
                ));
                continue;
            }
            let (f, _) = factor_and_unit(Term::AngleRandomWalk, s.unit, UnitSystem::Si);
            let (mut n, mut b) = (Vec::new(), Vec::new());
            for (a, (label, bias)) in s.axes.iter().zip(biases) {
                let Some(a) = a else {
                    why.push(format!("{word} axis {label}: no model given (null)"));
                    continue;
                };
                match a.terms.angle_random_walk.map(|c| c.value) {
                    Some(v) if v > 0.0 => n.push(v * f * n_scale),
                    Some(v) => why.push(format!("{word} axis {label}: N = {v} (at its bound)")),
                    None => why.push(format!("{word} axis {label}: no N (white noise)")),
                }
                match bias {
                    Ok(g) if g.len() == 1 && g[0].sigma > 0.0 => {
                        b.push(g[0].sigma * b_scale);
                        taus.push(g[0].tau);
                    }
                    Ok(g) if g.len() == 1 => why.push(format!(
                        "{word} axis {label}: its Gauss–Markov sigma is {} (at its bound)",
                        g[0].sigma
                    )),
                    Ok(g) => why.push(format!(
                        "{word} axis {label}: {} Gauss–Markov terms (KF-GINS takes one per axis)",
                        g.len()
                    )),
                    Err(e) => why.push(format!("{word} axis {label}: {e}")),
                }
            }
            let three = |v: &[f64]| {
                let v = if v.len() == 1 {
                    vec![v[0]; 3]
                } else {
                    v.to_vec()
                };
                v.iter()
                    .map(|x| self.num("imunoise", x * self.inflation))
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            if n.len() == s.axes.len() && b.len() == s.axes.len() {
                if s.axes.len() == 1 {
                    notes.push(format!(
                        "# {word}: one model given: its {n_key} and {b_key} are written for x, y \
                         and z alike\n"
                    ));
                }
                lines.push(format!("  {n_key}: [{}]\n", three(&n)));
                lines.push(format!("  {b_key}: [{}]\n", three(&b)));
            }
        }
        if !why.is_empty() {
            return out + &format!("# not written: {}\n", why.join("; "));
        }
        for (sensor, keys) in [(Sensor::Gyro, "arw, gbstd"), (Sensor::Accel, "vrw, abstd")] {
            if !sensors.iter().any(|(s, _)| s.sensor() == sensor) {
                notes.push(format!(
                    "# no {} model given: {keys} not written\n",
                    sensor_word(sensor)
                ));
            }
        }
        for note in notes {
            out += &note;
        }
        let mean = (taus.iter().map(|t| t.ln()).sum::<f64>() / taus.len() as f64).exp();
        let (lo, hi) = taus.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &t| {
            (lo.min(t), hi.max(t))
        });
        if hi > lo {
            out += &format!(
                "# corrtime: the axes' tau_c run from {lo:.4e} to {hi:.4e} s; one value for all \
                 is a compromise\n"
            );
        }
        out += "imunoise:\n";
        for l in lines {
            out += &l;
        }
        out += &format!("  corrtime: {}\n", self.num("corrtime", mean / 3600.0));
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::allan::noise_model::FitMethod;

    /// A fit with N, B, K (B may be zero: absent) and ±10 % intervals.
    fn model(n: f64, b: f64, k: f64) -> NoiseModel {
        let c = |v: f64| {
            (v > 0.0).then_some(Coefficient {
                value: v,
                low: 0.9 * v,
                high: 1.1 * v,
            })
        };
        NoiseModel {
            terms: Terms {
                quantization: None,
                angle_random_walk: c(n),
                bias_instability: c(b),
                rate_random_walk: c(k),
                rate_ramp: None,
            },
            method: FitMethod::Weighted,
            confidence: 0.95,
            fitted: Vec::new(),
            gof: None,
            notes: Vec::new(),
            dropped: Vec::new(),
        }
    }

    fn imu(gyro: Vec<NoiseModel>, accel: Vec<NoiseModel>) -> ConfigInput {
        let axes = |v: Vec<NoiseModel>| {
            (!v.is_empty()).then(|| {
                Axes::Many(
                    v.into_iter()
                        .map(|m| Some(AxisModel::Allan(Box::new(m))))
                        .collect(),
                )
            })
        };
        ConfigInput::Imu(ImuModels {
            gyro: axes(gyro),
            accel: axes(accel),
        })
    }

    fn options(format: Format) -> ConfigOptions {
        ConfigOptions {
            format,
            rate_unit: Some(RateUnit::RadPerSecond),
            accel_unit: Some(AccelUnit::MetrePerSecondSquared),
            ..ConfigOptions::default()
        }
    }

    /// The number after `key: ` (or `param set key `) on its line.
    fn value(text: &str, key: &str) -> f64 {
        let line = text
            .lines()
            .find(|l| {
                l.trim_start().starts_with(&format!("{key}:"))
                    || l.starts_with(&format!("param set {key} "))
            })
            .unwrap_or_else(|| panic!("{key} in\n{text}"));
        let rest = line.split_once(key).unwrap().1.trim_start_matches(':');
        rest.split_whitespace().next().unwrap().parse().unwrap()
    }

    fn six_axes() -> ConfigInput {
        imu(
            vec![
                model(1.8e-4, 0.0, 2.0e-6),
                model(1.9e-4, 0.0, 2.6e-6),
                model(1.7e-4, 0.0, 2.4e-6),
            ],
            vec![
                model(2.5e-3, 0.0, 7.0e-5),
                model(2.4e-3, 0.0, 6.0e-5),
                model(2.6e-3, 0.0, 5.0e-5),
            ],
        )
    }

    #[test]
    fn the_gauss_markov_peak_is_where_the_constants_say() {
        // Golden-section search for the maximum of σ_A²/σ² over x = τ/τc.
        let (mut lo, mut hi) = (0.5f64, 5.0f64);
        for _ in 0..200 {
            let (a, b) = (lo + (hi - lo) / 3.0, hi - (hi - lo) / 3.0);
            if gm_allan_variance(a) < gm_allan_variance(b) {
                lo = a
            } else {
                hi = b
            }
        }
        let x = 0.5 * (lo + hi);
        assert!((x - GM_PEAK.0).abs() < 1e-5, "x = {x}");
        assert!((gm_allan_variance(x).sqrt() - GM_PEAK.1).abs() < 1e-6);
        // The series and the closed form meet at x = 1e-3; the white-noise limit 2/x.
        let closed = |x: f64| (2.0 * x - 3.0 + 4.0 * (-x).exp() - (-2.0 * x).exp()) / (x * x);
        assert!((gm_allan_variance(0.999_999e-3) / closed(1e-3) - 1.0).abs() < 1e-5);
        assert!((gm_allan_variance(1e6) * 1e6 / 2.0 - 1.0).abs() < 1e-5);
    }

    #[test]
    fn the_minimum_of_n_and_k_is_at_root_three_n_over_k() {
        let (n, k) = (0.3, 0.002);
        let tau = model_minimum([0.0, n, 1.0, k, 0.0]).unwrap();
        assert!((tau / (3f64.sqrt() * n / k) - 1.0).abs() < 1e-12, "{tau}");
        assert!(model_minimum([0.0, n, 1.0, 0.0, 0.0]).is_none());
        assert!(model_minimum([0.0, 0.0, 1.0, k, 0.0]).is_none());
    }

    #[test]
    fn kalibr_takes_the_largest_axis_and_writes_all_four_keys() {
        let yaml = filter_config(
            &six_axes(),
            &ConfigOptions {
                rate: Some(400.0),
                ..options(Format::Kalibr)
            },
        )
        .unwrap();
        assert_eq!(value(&yaml, "gyroscope_noise_density"), 1.9e-4, "{yaml}");
        assert_eq!(value(&yaml, "gyroscope_random_walk"), 2.6e-6);
        assert_eq!(value(&yaml, "accelerometer_noise_density"), 2.6e-3);
        assert_eq!(value(&yaml, "accelerometer_random_walk"), 7.0e-5);
        assert!(
            yaml.contains("largest: axis y (x: 1.8000e-4, y: 1.9000e-4, z: 1.7000e-4)"),
            "{yaml}"
        );
        assert!(yaml.contains("# Convention: continuous-time noise densities"));
        assert!(yaml.contains("rostopic: /imu0   # a placeholder"));
        assert!(yaml.contains("update_rate: 400   # Hz\n"));
        assert!(!yaml.contains("inflation"));
        // Accelerometer samples in g: × 9.80665.
        let g = ConfigOptions {
            rate: Some(400.0),
            accel_unit: Some(AccelUnit::G),
            topic: Some("/imu/data".into()),
            inflation: Some(2.0),
            ..options(Format::Kalibr)
        };
        let yaml = filter_config(&six_axes(), &g).unwrap();
        let want = 2.6e-3 * 9.806_65 * 2.0;
        assert!(
            (value(&yaml, "accelerometer_noise_density") / want - 1.0).abs() < 1e-6,
            "{yaml}"
        );
        assert!(yaml.contains("# inflation: every noise value below is the fit's × 2"));
        assert!(yaml.contains("rostopic: /imu/data\n"));
    }

    #[test]
    fn the_one_model_form_is_kalibr_yaml_unchanged() {
        let m = model(2.0e-4, 1e-5, 3.0e-6);
        let input: ConfigInput = serde_json::from_value(serde_json::to_value(&m).unwrap()).unwrap();
        assert!(matches!(input, ConfigInput::Single(AxisModel::Allan(_))));
        let o: KalibrOptions =
            serde_json::from_str(r#"{"rateUnit": "rad/s", "rate": 200}"#).unwrap();
        assert_eq!(
            kalibr_config(&input, &o).unwrap(),
            kalibr_yaml(&m, RateUnit::RadPerSecond, 200.0).unwrap()
        );
        // With a topic it is the IMU file, gyro only, the accelerometer keys left as comments.
        let o: KalibrOptions =
            serde_json::from_str(r#"{"rateUnit": "rad/s", "rate": 200, "topic": "/imu0"}"#)
                .unwrap();
        let yaml = kalibr_config(&input, &o).unwrap();
        assert!(
            yaml.contains("# accelerometer_noise_density: no accelerometer model given"),
            "{yaml}"
        );
        assert_eq!(value(&yaml, "gyroscope_noise_density"), 2.0e-4);
    }

    #[test]
    fn inputs_read_from_json() {
        let m = serde_json::to_value(model(1e-4, 0.0, 1e-6)).unwrap();
        let json = serde_json::json!({ "gyro": [m.clone(), m.clone(), m.clone()], "accel": m });
        let input: ConfigInput = serde_json::from_value(json).unwrap();
        let ConfigInput::Imu(ImuModels {
            gyro: Some(Axes::Many(g)),
            accel: Some(Axes::One(_)),
        }) = &input
        else {
            panic!("{input:?}");
        };
        assert_eq!(g.len(), 3);
        let gmwm = serde_json::json!({ "model": ["WN", "GM"], "objective": 1.0, "terms": [
            { "type": "WN", "sigma2": 1e-6, "angleRandomWalk": 5e-5, "low": { "angleRandomWalk": 4e-5 }, "high": { "angleRandomWalk": 6e-5 }, "wv": [], "atBound": false },
            { "type": "GM", "phi": 0.99, "sigma2": 1e-9, "sigmaB": 2e-5, "tauC": 150.0, "low": {}, "high": {}, "wv": [], "atBound": false }
        ]});
        let input: ConfigInput =
            serde_json::from_value(serde_json::json!({ "gyro": gmwm })).unwrap();
        let text = filter_config(
            &input,
            &ConfigOptions {
                accel_unit: None,
                ..options(Format::GaussMarkov)
            },
        )
        .unwrap();
        assert!(
            text.contains("# gyroscope 1 2.000000e-05 rad/s 1.500000e+02   # fitGmwm GM term"),
            "{text}"
        );
        // One model: KF-GINS gets it on all three axes; arw in deg/√h, gbstd in deg/h.
        let arw = 5e-5 * 60.0 * 180.0 / std::f64::consts::PI;
        assert!(
            text.contains(&format!("  arw: [{a}, {a}, {a}]", a = yaml_float(arw))),
            "{text}"
        );
        // … and says so; the accelerometer's keys are said to be missing.
        assert!(
            text.contains(
                "# gyroscope: one model given: its arw and gbstd are written for x, y and z alike"
            ),
            "{text}"
        );
        assert!(
            text.contains("# no accelerometer model given: vrw, abstd not written"),
            "{text}"
        );
        assert!(
            text.contains(&format!("  corrtime: {}", yaml_float(150.0 / 3600.0))),
            "{text}"
        );
        // A misspelt key reads as a model without coefficients, which is refused.
        for typo in [
            serde_json::json!({ "gyros": [] }),
            serde_json::json!({ "gyro": 1 }),
        ] {
            let typo: ConfigInput = serde_json::from_value(typo).unwrap();
            let o = ConfigOptions {
                accel_unit: None,
                ..options(Format::Px4)
            };
            let e = filter_config(&typo, &o).unwrap_err();
            assert!(e.to_string().contains("no coefficient"), "{e}");
        }
    }

    #[test]
    fn gauss_markov_from_bias_instability_by_the_stated_rule() {
        let (n, b, k) = (1e-4, 2e-5, 1e-6);
        let input = imu(vec![model(n, b, k)], vec![model(2e-3, 0.0, 5e-5)]);
        let text = filter_config(&input, &options(Format::GaussMarkov)).unwrap();
        let sigma = FLICKER_FLOOR * b / GM_PEAK.1;
        let tau = 3f64.sqrt() * n / k / GM_PEAK.0;
        assert!(
            text.contains(&format!(
                "# gyroscope 1 {} rad/s {}",
                yaml_float(sigma),
                yaml_float(tau)
            )),
            "{text}"
        );
        assert!((sigma / b - 1.076).abs() < 1e-3);
        assert!(
            text.contains(
                "# accelerometer 1: no bias instability B in the fit: no Gauss–Markov bias"
            ),
            "{text}"
        );
        assert!(
            text.contains("# not written: accelerometer axis 1: no bias instability B in the fit"),
            "{text}"
        );
        assert!(text.contains("# Convention: continuous time"));
    }

    #[test]
    fn px4_vins_and_openvins() {
        let px4 = filter_config(&six_axes(), &options(Format::Px4)).unwrap();
        // dt = 0.01 s: σ = N/√dt = 10 N.
        assert!(
            (value(&px4, "EKF2_GYR_NOISE") / 1.9e-3 - 1.0).abs() < 1e-6,
            "{px4}"
        );
        assert!((value(&px4, "EKF2_ACC_B_NOISE") / 7.0e-4 - 1.0).abs() < 1e-6);
        assert!(
            px4.contains("param set EKF2_ACC_NOISE 2.600000e-02   # m/s², velocity random walk N"),
            "{px4}"
        );
        assert!(px4.contains("PX4's default"));
        // Within EKF2's documented ranges: no warning; × 1000 above them: one per key.
        assert!(!px4.contains("WARNING"), "{px4}");
        let loud = filter_config(
            &six_axes(),
            &ConfigOptions {
                inflation: Some(1000.0),
                ..options(Format::Px4)
            },
        )
        .unwrap();
        assert!(
            loud.contains("# WARNING: EKF2_ACC_NOISE 2.6e1 is above PX4's documented maximum 1"),
            "{loud}"
        );
        let slow = filter_config(
            &six_axes(),
            &ConfigOptions {
                predict_us: Some(4000.0),
                ..options(Format::Px4)
            },
        )
        .unwrap();
        assert!((value(&slow, "EKF2_GYR_NOISE") / (1.9e-4 / 0.004f64.sqrt()) - 1.0).abs() < 1e-6);
        let vins = filter_config(&six_axes(), &rated(Format::VinsFusion)).unwrap();
        assert!((value(&vins, "acc_n") / (2.6e-3 * 800f64.sqrt()) - 1.0).abs() < 1e-6);
        assert!(!vins.contains("imu_topic"));
        let ov = filter_config(
            &six_axes(),
            &ConfigOptions {
                rate: Some(200.0),
                ..options(Format::Openvins)
            },
        )
        .unwrap();
        assert!(ov.starts_with("%YAML:1.0"));
        assert!(
            ov.contains("imu0:\n  T_i_b:\n    - [1.0, 0.0, 0.0, 0.0]\n"),
            "{ov}"
        );
        assert_eq!(value(&ov, "gyroscope_random_walk"), 2.6e-6);
        assert!(ov.contains("  update_rate: 200.0   # Hz"));
    }

    /// A GMWM model of the given terms: ("WN", N), ("RW", K) with an interval, ("GM", σ, τc).
    fn gmwm(terms: &[(&str, f64, f64)]) -> serde_json::Value {
        let terms: Vec<serde_json::Value> = terms
            .iter()
            .map(|&(kind, a, b)| match kind {
                "WN" => serde_json::json!({ "type": "WN", "angleRandomWalk": a }),
                "RW" => serde_json::json!({ "type": "RW", "rateRandomWalk": a,
                    "low": { "rateRandomWalk": 0.0 }, "high": { "rateRandomWalk": b } }),
                _ => serde_json::json!({ "type": "GM", "sigmaB": a, "tauC": b }),
            })
            .collect();
        serde_json::json!({ "terms": terms })
    }

    fn gyro_gmwm(axes: Vec<serde_json::Value>) -> ConfigInput {
        serde_json::from_value(serde_json::json!({ "gyro": axes })).unwrap()
    }

    fn gyro_options(format: Format) -> ConfigOptions {
        ConfigOptions {
            accel_unit: None,
            rate: matches!(
                format,
                Format::Kalibr | Format::Openvins | Format::VinsFusion
            )
            .then_some(100.0),
            ..options(format)
        }
    }

    #[test]
    fn a_gmwm_interval_states_its_confidence() {
        let mut model = gmwm(&[("WN", 1e-3, 0.0), ("RW", 1e-6, 2e-6)]);
        let config = |model: &serde_json::Value| {
            let input = gyro_gmwm(vec![model.clone()]);
            filter_config(&input, &gyro_options(Format::Kalibr)).unwrap()
        };
        // Without the fit's confidence the level is not guessed; with it, it is written.
        assert!(config(&model).contains("; interval "), "{}", config(&model));
        model["confidence"] = serde_json::json!(0.95);
        let text = config(&model);
        assert!(
            text.contains("; 95 % interval 0.000e0 … 2.000e-6") || text.contains("; 95 % interval"),
            "{text}"
        );
    }

    #[test]
    fn kf_gins_takes_one_gauss_markov_term_per_axis_never_rows_shifted() {
        // x: two GM terms, y: one, z: none (a random walk instead). Before: gbstd [x1, x2, y]
        // written as x, y, z and corrtime the mean of all three rows.
        let input = gyro_gmwm(vec![
            gmwm(&[("WN", 1e-3, 0.0), ("GM", 1e-5, 10.0), ("GM", 2e-5, 1000.0)]),
            gmwm(&[("WN", 1e-3, 0.0), ("GM", 3e-5, 100.0)]),
            gmwm(&[("WN", 1e-3, 0.0), ("RW", 1e-6, 2e-6)]),
        ]);
        let text = filter_config(&input, &gyro_options(Format::GaussMarkov)).unwrap();
        assert!(
            !text.contains("gbstd") || text.contains("# not written"),
            "{text}"
        );
        assert!(!text.contains("imunoise:"), "{text}");
        assert!(
            text.contains("gyroscope axis x: 2 Gauss–Markov terms"),
            "{text}"
        );
        assert!(text.contains("gyroscope axis z: "), "{text}");
        // The table keeps each term on its own axis.
        assert!(
            text.contains("# gyroscope x 1.000000e-05 rad/s 1.000000e+01"),
            "{text}"
        );
        assert!(
            text.contains("# gyroscope x 2.000000e-05 rad/s 1.000000e+03"),
            "{text}"
        );
        assert!(
            text.contains("# gyroscope y 3.000000e-05 rad/s 1.000000e+02"),
            "{text}"
        );
        // One term per axis: written in axis order, corrtime the mean of those three.
        let input = gyro_gmwm(vec![
            gmwm(&[("WN", 1e-3, 0.0), ("GM", 1e-5, 10.0)]),
            gmwm(&[("WN", 2e-3, 0.0), ("GM", 2e-5, 1000.0)]),
            gmwm(&[("WN", 3e-3, 0.0), ("GM", 3e-5, 100.0)]),
        ]);
        let text = filter_config(&input, &gyro_options(Format::GaussMarkov)).unwrap();
        let deg_h = 3600f64.to_degrees();
        let want: Vec<String> = [1e-5, 2e-5, 3e-5]
            .iter()
            .map(|s| yaml_float(s * deg_h))
            .collect();
        assert!(
            text.contains(&format!("  gbstd: [{}]", want.join(", "))),
            "{text}"
        );
        assert!(
            text.contains(&format!("  corrtime: {}", yaml_float(100.0 / 3600.0))),
            "{text}"
        );
    }

    /// Every `key: value` of a file (outside comments), with the file's name.
    fn values(text: &str) -> Vec<(String, String)> {
        let mut out = Vec::new();
        for line in text.lines() {
            let code = line.split('#').next().unwrap_or("").trim();
            let code = code.strip_prefix("- ").unwrap_or(code);
            let (key, rest) = match code.split_once(':') {
                Some((k, v)) => (k.trim().to_string(), v.trim()),
                None if code.starts_with("param set ") => {
                    let mut w = code.split_whitespace().skip(2);
                    (w.next().unwrap().to_string(), w.next().unwrap_or(""))
                }
                None => (code.to_string(), code),
            };
            let rest = rest.trim_start_matches('[').trim_end_matches(']');
            for v in rest.split(',').map(str::trim).filter(|v| !v.is_empty()) {
                if v.starts_with(|c: char| c.is_ascii_digit() || c == '-' || c == '.') {
                    out.push((key.clone(), v.to_string()));
                }
            }
        }
        out
    }

    /// A YAML 1.1 float: `[-+]?([0-9][0-9_]*)?\.[0-9.]*([eE][-+][0-9]+)?`, or an integer.
    fn yaml11_number(v: &str) -> bool {
        let v = v.strip_prefix(['-', '+']).unwrap_or(v);
        if !v.is_empty() && v.bytes().all(|b| b.is_ascii_digit()) {
            return true;
        }
        let (mantissa, exponent) = match v.find(['e', 'E']) {
            Some(i) => (&v[..i], Some(&v[i + 1..])),
            None => (v, None),
        };
        let Some((int, frac)) = mantissa.split_once('.') else {
            return false;
        };
        let digits = |s: &str| s.bytes().all(|b| b.is_ascii_digit());
        let exponent_ok =
            exponent.is_none_or(|e| e.len() > 1 && e.starts_with(['-', '+']) && digits(&e[1..]));
        digits(int) && digits(frac) && exponent_ok
    }

    /// Every file, for an input and its options by format.
    fn every_file(input: &ConfigInput, o: impl Fn(Format) -> ConfigOptions) -> Vec<String> {
        [
            Format::Kalibr,
            Format::Openvins,
            Format::VinsFusion,
            Format::Px4,
            Format::GaussMarkov,
        ]
        .into_iter()
        .map(|f| filter_config(input, &o(f)).unwrap())
        .collect()
    }

    fn rated(format: Format) -> ConfigOptions {
        ConfigOptions {
            rate: matches!(
                format,
                Format::Kalibr | Format::Openvins | Format::VinsFusion
            )
            .then_some(400.0),
            ..options(format)
        }
    }

    #[test]
    fn every_number_in_every_file_reads_as_a_yaml_1_1_float() {
        let with_b = imu(
            vec![model(1.251e-4, 2e-5, 2e-6); 3],
            vec![model(2.5e-3, 1e-4, 7e-5)],
        );
        for text in every_file(&with_b, rated) {
            let numbers = values(&text);
            assert!(numbers.len() >= 4, "{text}");
            for (key, v) in numbers {
                assert!(yaml11_number(&v), "{key}: {v} in\n{text}");
            }
        }
        assert!(yaml11_number("1.251000e+00") && yaml11_number("400") && yaml11_number("0.0"));
        assert!(!yaml11_number("1.251000e0") && !yaml11_number("2e-5"));
        // The Gauss–Markov file is YAML: its table is comments, then `imunoise:`.
        let gm = filter_config(&with_b, &options(Format::GaussMarkov)).unwrap();
        for line in gm.lines() {
            let t = line.trim_start();
            assert!(
                t.is_empty() || t.starts_with('#') || t.contains(": ") || t.ends_with(':'),
                "{line:?} in\n{gm}"
            );
        }
        assert!(gm.contains("\nimunoise:\n"), "{gm}");
    }

    #[test]
    fn a_zero_is_never_written_as_a_number() {
        // A GMWM random walk at its bound 0 (interval 0 … 3e-6), a GM term at σ = 0.
        let input = gyro_gmwm(vec![gmwm(&[
            ("WN", 1e-3, 0.0),
            ("RW", 0.0, 3e-6),
            ("GM", 0.0, 50.0),
        ])]);
        for text in every_file(&input, gyro_options) {
            for (key, v) in values(&text) {
                let x: f64 = v.parse().unwrap();
                assert!(
                    x > 0.0
                        || matches!(key.as_str(), "- [1.0" | "T_i_b" | "time_offset")
                        || v == "0.0",
                    "{key}: {v} in\n{text}"
                );
            }
        }
        let kalibr = filter_config(&input, &gyro_options(Format::Kalibr)).unwrap();
        assert!(
            kalibr.contains("# gyroscope_random_walk: not written: the fit gives 0"),
            "{kalibr}"
        );
        assert!(kalibr.contains("3.000000e-06"), "{kalibr}");
        let gm = filter_config(&input, &gyro_options(Format::GaussMarkov)).unwrap();
        assert!(!gm.contains("imunoise:"), "{gm}");
    }

    #[test]
    fn a_gm_shorter_than_a_sample_is_no_bias() {
        // The ADIS16405 x axis's 'auto' fit of before: RW + GM with τc = 5.5 ms at 100 Hz.
        let with_scales = |mut m: serde_json::Value| {
            m["implied"] = serde_json::json!({ "tau": [0.01, 0.02, 0.04], "wv": [1.0, 0.5, 0.25] });
            m
        };
        let short = with_scales(gmwm(&[("RW", 1e-3, 2e-3), ("GM", 0.349, 0.0055)]));
        let gm = filter_config(
            &gyro_gmwm(vec![short.clone()]),
            &gyro_options(Format::GaussMarkov),
        )
        .unwrap();
        assert!(gm.contains("counted in N"), "{gm}");
        assert!(!gm.contains("# gyroscope 1 "), "{gm}");
        assert!(
            gm.contains("shorter than the sample interval 1.0000e-2 s: white noise"),
            "{gm}"
        );
        assert!(!gm.contains("imunoise:"), "{gm}");
        // Kalibr's noise density is that GM's white noise: N² = σ_b²·Δt·(1 + φ)/(1 − φ).
        let phi = (-0.01f64 / 0.0055).exp();
        let n = 0.349 * (0.01 * (1.0 + phi) / (1.0 - phi)).sqrt();
        let kalibr = filter_config(
            &gyro_gmwm(vec![short.clone()]),
            &gyro_options(Format::Kalibr),
        )
        .unwrap();
        let as_wn = filter_config(
            &gyro_gmwm(vec![gmwm(&[("WN", n, 0.0), ("RW", 1e-3, 2e-3)])]),
            &gyro_options(Format::Kalibr),
        )
        .unwrap();
        let close = |a: f64, b: f64| (a / b - 1.0).abs() < 1e-6;
        assert!(
            close(
                value(&kalibr, "gyroscope_noise_density"),
                value(&as_wn, "gyroscope_noise_density")
            ),
            "{kalibr}\n{as_wn}"
        );
        assert!(
            kalibr.contains("tau_c is under the sample interval") && kalibr.contains("no interval"),
            "{kalibr}"
        );
        // With the fit's whiteNoise (its interval from the fit's covariance), that interval is
        // written; one for another N (a hand-edited result) is not taken.
        let mut with_white = short.clone();
        with_white["whiteNoise"] =
            serde_json::json!({ "value": n, "low": 0.9 * n, "high": 1.1 * n });
        let kalibr = filter_config(
            &gyro_gmwm(vec![with_white.clone()]),
            &gyro_options(Format::Kalibr),
        )
        .unwrap();
        assert!(
            kalibr.contains("its interval from the fit's covariance"),
            "{kalibr}"
        );
        let interval = format!("interval {:.3e} … {:.3e}", 0.9 * n, 1.1 * n);
        assert!(kalibr.contains(&interval), "{interval} in {kalibr}");
        with_white["whiteNoise"]["value"] = serde_json::json!(2.0 * n);
        let kalibr =
            filter_config(&gyro_gmwm(vec![with_white]), &gyro_options(Format::Kalibr)).unwrap();
        assert!(kalibr.contains("no interval"), "{kalibr}");
        // With a GM of τc ≥ Δt too, that one is the bias and the short one is named.
        let both = with_scales(gmwm(&[
            ("WN", 1e-3, 0.0),
            ("GM", 0.349, 0.0055),
            ("GM", 1e-3, 50.0),
        ]));
        let gm = filter_config(&gyro_gmwm(vec![both]), &gyro_options(Format::GaussMarkov)).unwrap();
        assert!(gm.contains("# gyroscope 1 "), "{gm}");
        assert!(gm.contains("5.000000e+01"), "{gm}");
        assert!(!gm.contains("5.500000e-03"), "{gm}");
        assert!(gm.contains("no Gauss–Markov bias from it"), "{gm}");
        // Without `implied` (the sample interval not known) the term is taken as it is.
        let bare = gmwm(&[("RW", 1e-3, 2e-3), ("GM", 0.349, 0.0055)]);
        let gm = filter_config(&gyro_gmwm(vec![bare]), &gyro_options(Format::GaussMarkov)).unwrap();
        assert!(gm.contains("# gyroscope 1 "), "{gm}");
    }

    #[test]
    fn vins_fusion_keys_are_discrete_at_the_rate() {
        // Its midpoint step adds 2·(dt/2)²·gyr_n² to the angle and dt²·gyr_w² to the bias:
        // N²·dt and K²·dt give gyr_n = N·√(2f), gyr_w = K·√f.
        let vins = filter_config(&six_axes(), &rated(Format::VinsFusion)).unwrap();
        let close = |a: f64, b: f64| (a / b - 1.0).abs() < 1e-6;
        assert!(
            close(value(&vins, "gyr_n"), 1.9e-4 * 800f64.sqrt()),
            "{vins}"
        );
        assert!(
            close(value(&vins, "acc_n"), 2.6e-3 * 800f64.sqrt()),
            "{vins}"
        );
        assert!(close(value(&vins, "gyr_w"), 2.6e-6 * 20.0), "{vins}");
        assert!(close(value(&vins, "acc_w"), 7.0e-5 * 20.0), "{vins}");
        assert!(vins.contains("continuous"), "{vins}");
        assert!(
            vins.contains("continuous N = 1.9000e-4 rad/s/√Hz"),
            "{vins}"
        );
        let e = filter_config(&six_axes(), &options(Format::VinsFusion)).unwrap_err();
        assert!(
            matches!(e, Error::InvalidOption { ref name, .. } if name == "rate"),
            "{e}"
        );
    }

    #[test]
    fn a_missing_axis_keeps_the_others_names_and_is_named() {
        let m = |n: f64| serde_json::to_value(model(n, 0.0, 1e-6)).unwrap();
        let input: ConfigInput =
            serde_json::from_value(serde_json::json!({ "gyro": [m(1e-4), null, m(3e-4)] }))
                .unwrap();
        let yaml = filter_config(&input, &gyro_options(Format::Kalibr)).unwrap();
        assert!(
            yaml.contains("largest: axis z (x: 1.0000e-4, y: —, z: 3.0000e-4)"),
            "{yaml}"
        );
        assert!(
            yaml.contains("# WARNING: gyroscope axis y: no model given"),
            "{yaml}"
        );
        assert!(
            yaml.contains("# gyroscope: 3 axes, 2 with a model"),
            "{yaml}"
        );
        let gm = filter_config(&input, &gyro_options(Format::GaussMarkov)).unwrap();
        assert!(gm.contains("gyroscope axis y: no model given"), "{gm}");
        let all_null: ConfigInput =
            serde_json::from_value(serde_json::json!({ "gyro": [null, null] })).unwrap();
        assert!(filter_config(&all_null, &gyro_options(Format::Px4)).is_err());
    }

    #[test]
    fn bad_options_and_inputs_are_refused_by_name() {
        let name = |input: &ConfigInput, o: ConfigOptions| match filter_config(input, &o) {
            Err(Error::InvalidOption { name, .. }) => name,
            Err(Error::InvalidInput { message, .. }) => message,
            other => panic!("{other:?}"),
        };
        let imu6 = six_axes();
        assert_eq!(name(&imu6, options(Format::Kalibr)), "rate");
        assert_eq!(
            name(
                &imu6,
                ConfigOptions {
                    rate: Some(-1.0),
                    ..options(Format::Kalibr)
                }
            ),
            "rate"
        );
        assert_eq!(
            name(
                &imu6,
                ConfigOptions {
                    rate: Some(100.0),
                    ..options(Format::Px4)
                }
            ),
            "rate"
        );
        assert_eq!(
            name(
                &imu6,
                ConfigOptions {
                    predict_us: Some(1.0),
                    ..options(Format::VinsFusion)
                }
            ),
            "predict_us"
        );
        assert_eq!(
            name(
                &imu6,
                ConfigOptions {
                    predict_us: Some(0.0),
                    ..options(Format::Px4)
                }
            ),
            "predict_us"
        );
        assert_eq!(
            name(
                &imu6,
                ConfigOptions {
                    inflation: Some(0.5),
                    ..options(Format::Px4)
                }
            ),
            "inflation"
        );
        assert_eq!(
            name(
                &imu6,
                ConfigOptions {
                    inflation: Some(f64::NAN),
                    ..options(Format::Px4)
                }
            ),
            "inflation"
        );
        assert_eq!(
            name(
                &imu6,
                ConfigOptions {
                    topic: Some("a\nb".into()),
                    rate: Some(1.0),
                    ..options(Format::Kalibr)
                }
            ),
            "topic"
        );
        assert_eq!(
            name(
                &imu6,
                ConfigOptions {
                    accel_unit: None,
                    ..options(Format::Px4)
                }
            ),
            "accel_unit"
        );
        let gyro_only = imu(vec![model(1e-4, 0.0, 1e-6)], vec![]);
        assert_eq!(name(&gyro_only, options(Format::Px4)), "accel_unit");
        assert!(name(&imu(vec![], vec![]), options(Format::Px4)).starts_with("no model given"));
        let bad = imu(
            vec![model(1e-4, 0.0, 1e-6), model(f64::INFINITY, 0.0, 1e-6)],
            vec![],
        );
        let message = name(
            &bad,
            ConfigOptions {
                accel_unit: None,
                ..options(Format::Px4)
            },
        );
        assert!(
            message.contains("gyro axis 2: `angle_random_walk`.value = inf"),
            "{message}"
        );
        // An interval end or a confidence no fit gives is refused too, naming where it is.
        let mut low = model(1e-4, 0.0, 1e-6);
        low.terms.rate_random_walk.as_mut().unwrap().low = -1e-7;
        let mut confidence = model(1e-4, 0.0, 1e-6);
        confidence.confidence = 1.5;
        for (m, words) in [
            (low, "gyro axis 1: `rate_random_walk`.low = -0.0000001"),
            (confidence, "gyro axis 1: confidence = 1.5"),
        ] {
            let o = ConfigOptions {
                accel_unit: None,
                ..options(Format::Px4)
            };
            let message = name(&imu(vec![m], vec![]), o);
            assert!(message.contains(words), "{message}");
        }
        assert_eq!(
            name(
                &imu6,
                ConfigOptions {
                    inflation: Some(1001.0),
                    ..options(Format::Px4)
                }
            ),
            "inflation"
        );
        // Finite in, infinite out: refused, not written as `inf`.
        let huge = imu(vec![model(1e306, 0.0, 1e-6)], vec![]);
        let o = ConfigOptions {
            accel_unit: None,
            inflation: Some(1000.0),
            ..options(Format::Px4)
        };
        let message = name(&huge, o);
        assert!(
            message.starts_with("EKF2_GYR_NOISE comes out infinite"),
            "{message}"
        );
    }
}
