//! Units of the five noise coefficients, made explicit, for gyros and accelerometers.
//!
//! A fit gives each coefficient in the user's sample unit u: Q in u·s, N in u·√s, B in u, K in
//! u/√s, R in u/s, i.e. u times `s^p`, p = 1, ½, 0, −½, −1 ([`Term::time_power`]).
//!
//! Gyros (u = A/s, A an angle): converting is a factor for the angle (rad, °) and `3600^(−p')`
//! from seconds to hours, p' = p − 1 the power of seconds once u is written A/s. Two systems:
//! - gyro: Q in µrad, N in °/√h, B in °/h, K in °/h/√h, R in °/h²;
//! - SI: Q in µrad, N in rad/s/√Hz (= rad/√s), B in rad/s, K in rad/s²/√Hz (= rad/s^1.5),
//!   R in rad/s².
//!
//! Accelerometers (u an acceleration: m/s², g, mg, µg; [`AccelUnit`]), IEEE Std 1293's terms
//! (velocity quantization, velocity random walk, bias instability, acceleration random walk,
//! acceleration ramp). g is standard gravity, [`STANDARD_GRAVITY`] = 9.80665 m/s² exactly (the
//! CGPM's value), never a local one. With `a` the factor from u to m/s²:
//! - SI: Q in m/s (×a), N in m/s²/√Hz (= m/s/√s, ×a), B in m/s² (×a), K in m/s³/√Hz
//!   (= m/s²/√s, ×a), R in m/s³ (×a);
//! - the navigation units (`system: 'gyro'`, the same name as for a gyro): Q in m/s (×a),
//!   N in m/s/√h (×60a: 1/√s = 60/√h), B in µg (×a·10⁶/9.80665), K in m/s²/√h (×60a),
//!   R in m/s²/h (×3600a).
//!
//! N and K in SI are the continuous-time noise densities that Kalibr's `imu.yaml` and most
//! navigation filters ask for ([`kalibr_yaml`], [`crate::allan::config`]).
//!
//! Increments: many IMUs (and PX4's `vehicle_imu`) log the angle and velocity integrated over
//! each sample, Δθ (rad or °) and Δv (m/s), instead of rates. [`increments_to_rate`] turns them
//! into rates before any Allan analysis: `y_k = Δ_k · rate` (rate in Hz, i.e. Δ_k/τ₀, the mean
//! rate over the interval), in rad/s, °/s or m/s² ([`IncrementUnit`]). The increment units are a
//! separate enum on purpose: no fit or conversion accepts them, so a record of increments can
//! never be analysed as if it were rates (the coefficients would be off by the factor τ₀).

use std::f64::consts::PI;

use serde::{Deserialize, Serialize};

use crate::allan::noise_model::NoiseModel;
use crate::allan::terms::{Sensor, Term, Terms};
use crate::error::{Error, Result};

/// Standard gravity g₀ = 9.80665 m/s² (exact by definition, 3rd CGPM 1901): the `g` of
/// [`AccelUnit`]; a local gravity would differ by up to 0.3 %.
pub const STANDARD_GRAVITY: f64 = 9.806_65;

/// The unit of the rate samples: `'deg/s'`, `'deg/h'` or `'rad/s'`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum RateUnit {
    /// °/s.
    #[serde(rename = "deg/s")]
    DegPerSecond,
    /// °/h.
    #[default]
    #[serde(rename = "deg/h")]
    DegPerHour,
    /// rad/s.
    #[serde(rename = "rad/s")]
    RadPerSecond,
}

impl RateUnit {
    /// rad/s per unit.
    pub fn to_rad_per_second(self) -> f64 {
        match self {
            RateUnit::DegPerSecond => PI / 180.0,
            RateUnit::DegPerHour => PI / 180.0 / 3600.0,
            RateUnit::RadPerSecond => 1.0,
        }
    }
}

/// Which units to give: `'gyro'` or `'si'`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum UnitSystem {
    /// µrad, °/√h, °/h, °/h/√h, °/h².
    #[default]
    Gyro,
    /// µrad, rad/s/√Hz, rad/s, rad/s²/√Hz, rad/s².
    Si,
}

/// The unit of accelerometer samples: `'m/s^2'`, `'g'`, `'mg'` or `'ug'` (g = [`STANDARD_GRAVITY`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum AccelUnit {
    /// m/s².
    #[serde(rename = "m/s^2")]
    MetrePerSecondSquared,
    /// g (standard gravity, 9.80665 m/s²).
    #[serde(rename = "g")]
    G,
    /// mg = 10⁻³ g.
    #[serde(rename = "mg")]
    MilliG,
    /// µg = 10⁻⁶ g.
    #[serde(rename = "ug")]
    MicroG,
}

impl AccelUnit {
    /// m/s² per unit.
    pub fn to_metre_per_second_squared(self) -> f64 {
        match self {
            AccelUnit::MetrePerSecondSquared => 1.0,
            AccelUnit::G => STANDARD_GRAVITY,
            AccelUnit::MilliG => STANDARD_GRAVITY * 1e-3,
            AccelUnit::MicroG => STANDARD_GRAVITY * 1e-6,
        }
    }
}

/// The unit of a record's samples, gyro or accelerometer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SampleUnit {
    /// Angular rate.
    Gyro(RateUnit),
    /// Specific force.
    Accel(AccelUnit),
}

impl SampleUnit {
    /// The kind of sensor.
    pub fn sensor(self) -> Sensor {
        match self {
            SampleUnit::Gyro(_) => Sensor::Gyro,
            SampleUnit::Accel(_) => Sensor::Accel,
        }
    }
}

/// What [`convert_with`] is asked: the sensor, the unit of its samples and the system wanted.
/// `sensor` is `'gyro'` by default, which needs `rate_unit`; `'accel'` needs `accel_unit`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "camelCase", default, deny_unknown_fields)]
pub struct ConvertOptions {
    /// Which sensor the model was fitted to (default gyro).
    pub sensor: Sensor,
    /// The unit of the rate samples (gyro).
    pub rate_unit: Option<RateUnit>,
    /// The unit of the acceleration samples (accel).
    pub accel_unit: Option<AccelUnit>,
    /// The units wanted (default gyro, for an accelerometer the navigation units).
    pub system: UnitSystem,
}

impl ConvertOptions {
    /// The sample unit these options name.
    ///
    /// # Errors
    /// [`Error::InvalidOption`] when the sensor's unit is missing or the other sensor's is given.
    pub fn unit(&self) -> Result<SampleUnit> {
        sample_unit(self.sensor, self.rate_unit, self.accel_unit)
    }
}

/// The unit of `sensor`'s samples from the two unit options: the sensor's own must be given,
/// the other's must not (it would be a sign that the sensor is not the one meant).
///
/// # Errors
/// [`Error::InvalidOption`] naming `rate_unit` or `accel_unit`.
pub fn sample_unit(
    sensor: Sensor,
    rate_unit: Option<RateUnit>,
    accel_unit: Option<AccelUnit>,
) -> Result<SampleUnit> {
    let invalid = |name: &str, message: &str| Error::InvalidOption {
        name: name.into(),
        message: message.into(),
    };
    match (sensor, rate_unit, accel_unit) {
        (Sensor::Gyro, Some(u), None) => Ok(SampleUnit::Gyro(u)),
        (Sensor::Accel, None, Some(u)) => Ok(SampleUnit::Accel(u)),
        (Sensor::Gyro, _, Some(_)) => Err(invalid(
            "accel_unit",
            "is for sensor 'accel'; a gyro's unit is `rate_unit`",
        )),
        (Sensor::Accel, Some(_), _) => Err(invalid(
            "rate_unit",
            "is for sensor 'gyro'; an accelerometer's unit is `accel_unit`",
        )),
        (Sensor::Gyro, None, None) => Err(invalid(
            "rate_unit",
            "is required: the unit of the gyro samples ('deg/s', 'deg/h' or 'rad/s')",
        )),
        (Sensor::Accel, None, None) => Err(invalid(
            "accel_unit",
            "is required: the unit of the accelerometer samples ('m/s^2', 'g', 'mg' or 'ug')",
        )),
    }
}

/// A coefficient in a named unit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Converted {
    /// The estimate.
    pub value: f64,
    /// Lower end of its interval.
    pub low: f64,
    /// Upper end.
    pub high: f64,
    /// The unit, e.g. `°/√h`.
    pub unit: &'static str,
    /// The term's name for the sensor, e.g. "angle random walk", "velocity random walk".
    pub name: &'static str,
}

/// The five coefficients in a system's units (`None` where the term is absent).
pub type ConvertedModel = Terms<Option<Converted>>;

/// The unit of each term, Q … R, per system (gyro, SI).
const UNITS: [[&str; 5]; 2] = [
    ["µrad", "°/√h", "°/h", "°/h/√h", "°/h²"],
    ["µrad", "rad/s/√Hz", "rad/s", "rad/s²/√Hz", "rad/s²"],
];

/// An accelerometer's units, Q … R, per system (navigation, SI).
const ACCEL_UNITS: [[&str; 5]; 2] = [
    ["m/s", "m/s/√h", "µg", "m/s²/√h", "m/s²/h"],
    ["m/s", "m/s²/√Hz", "m/s²", "m/s³/√Hz", "m/s³"],
];

/// The navigation units' factors from SI, Q … R (module notes).
const ACCEL_NAV: [f64; 5] = [1.0, 60.0, 1e6 / STANDARD_GRAVITY, 60.0, 3600.0];

/// The factor from the user's unit to `system`'s for `term`.
pub fn factor(term: Term, unit: RateUnit, system: UnitSystem) -> f64 {
    let si = unit.to_rad_per_second(); // A/s → rad/s, so A → rad
    if term == Term::Quantization {
        return si * 1e6; // µrad in both systems
    }
    match system {
        UnitSystem::Si => si,
        // u·s^p = A·s^(p-1) with A the angle, and s^e = 3600^(-e) h^e.
        UnitSystem::Gyro => si * 180.0 / PI * 3600f64.powf(1.0 - term.time_power()),
    }
}

/// The factor from the accelerometer unit `unit` to `system`'s for `term`.
pub fn accel_factor(term: Term, unit: AccelUnit, system: UnitSystem) -> f64 {
    let si = unit.to_metre_per_second_squared();
    match system {
        UnitSystem::Si => si,
        UnitSystem::Gyro => si * ACCEL_NAV[term.index()],
    }
}

/// The factor and the unit of `term` from `unit` to `system`.
pub fn factor_and_unit(term: Term, unit: SampleUnit, system: UnitSystem) -> (f64, &'static str) {
    let row = match system {
        UnitSystem::Gyro => 0,
        UnitSystem::Si => 1,
    };
    match unit {
        SampleUnit::Gyro(u) => (factor(term, u, system), UNITS[row][term.index()]),
        SampleUnit::Accel(u) => (
            accel_factor(term, u, system),
            ACCEL_UNITS[row][term.index()],
        ),
    }
}

/// `model` (in the gyro unit `unit`) in `system`'s units.
pub fn convert(model: &NoiseModel, unit: RateUnit, system: UnitSystem) -> ConvertedModel {
    convert_sample(model, SampleUnit::Gyro(unit), system)
}

/// `model` (fitted to samples in `unit`, gyro or accelerometer) in `system`'s units.
pub fn convert_sample(model: &NoiseModel, unit: SampleUnit, system: UnitSystem) -> ConvertedModel {
    model.terms.map(|term, c| {
        c.map(|c| {
            let (f, unit_name) = factor_and_unit(term, unit, system);
            Converted {
                value: c.value * f,
                low: c.low * f,
                high: c.high * f,
                unit: unit_name,
                name: term.name(unit.sensor()),
            }
        })
    })
}

/// `model` in the units `options` ask for (what `convertNoiseModel` does).
///
/// # Errors
/// [`Error::InvalidOption`] when the sensor's unit is missing or the other sensor's is given;
/// [`Error::InvalidInput`] for a model no fit returns ([`NoiseModel::check`]) or one with no
/// coefficient at all (every term null would read as "the data show none of them", which no
/// fit says: the config writers refuse it alike).
pub fn convert_with(model: &NoiseModel, options: &ConvertOptions) -> Result<ConvertedModel> {
    let unit = options.unit()?;
    model.check(CONVERT, "model")?;
    if model.terms.iter().all(|(_, c)| c.is_none()) {
        return Err(Error::InvalidInput {
            what: CONVERT,
            message: "model: the model has no coefficient (expected a fitNoiseModel result with \
                      at least one of quantization, angleRandomWalk, biasInstability, \
                      rateRandomWalk, rateRamp)"
                .into(),
        });
    }
    Ok(convert_sample(model, unit, options.system))
}

/// The unit of per-sample increments: `'rad'` or `'deg'` (Δθ), `'m/s'` (Δv).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum IncrementUnit {
    /// Δθ in rad per sample.
    #[serde(rename = "rad")]
    Rad,
    /// Δθ in degrees per sample.
    #[serde(rename = "deg")]
    Deg,
    /// Δv in m/s per sample.
    #[serde(rename = "m/s")]
    MetrePerSecond,
}

impl IncrementUnit {
    /// The unit of the rates `Δ·rate`: rad/s, °/s or m/s².
    pub fn rate_unit(self) -> SampleUnit {
        match self {
            IncrementUnit::Rad => SampleUnit::Gyro(RateUnit::RadPerSecond),
            IncrementUnit::Deg => SampleUnit::Gyro(RateUnit::DegPerSecond),
            IncrementUnit::MetrePerSecond => SampleUnit::Accel(AccelUnit::MetrePerSecondSquared),
        }
    }
}

/// What [`increments_to_rate`] is asked: the increments' unit and the sample rate.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct IncrementOptions {
    /// The unit of the increments.
    pub unit: IncrementUnit,
    /// The sample rate, Hz (one increment per sample).
    pub rate: f64,
}

/// Rates made from increments, with their unit.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Rates {
    /// `Δ_k · rate`.
    #[serde(serialize_with = "crate::series::bulk")]
    pub rates: Vec<f64>,
    /// Their unit: `'rad/s'`, `'deg/s'` or `'m/s^2'`.
    pub unit: &'static str,
    /// `'gyro'` or `'accel'`.
    pub sensor: Sensor,
}

/// The function named in errors.
const INCREMENTS: &str = "allan::units::increments_to_rate";
/// The function named in [`convert_with`]'s errors.
const CONVERT: &str = "allan::units::convert";

/// Per-sample increments Δθ or Δv as rates, `y_k = Δ_k · rate` (the mean rate over each
/// interval), ready for the Allan analysis in the unit [`IncrementUnit::rate_unit`] gives.
///
/// # Errors
/// [`Error::InvalidOption`] for a rate that is not positive and finite;
/// [`Error::InvalidInput`] for an empty or non-finite series.
pub fn increments_to_rate(x: &[f64], unit: IncrementUnit, rate: f64) -> Result<Rates> {
    if !(rate > 0.0 && rate.is_finite()) {
        return Err(Error::InvalidOption {
            name: "rate".into(),
            message: format!("the sample rate must be positive (Hz), found {rate}"),
        });
    }
    crate::series::check_series(INCREMENTS, "x", x, 1)?;
    let rates: Vec<f64> = x.iter().map(|d| d * rate).collect();
    if let Some(i) = rates.iter().position(|r| !r.is_finite()) {
        return Err(Error::InvalidInput {
            what: INCREMENTS,
            message: format!(
                "x[{i}] = {:e} times the rate {rate} Hz overflows",
                x.get(i).copied().unwrap_or(f64::NAN)
            ),
        });
    }
    let (unit, sensor) = match unit.rate_unit() {
        SampleUnit::Gyro(RateUnit::RadPerSecond) => ("rad/s", Sensor::Gyro),
        SampleUnit::Gyro(_) => ("deg/s", Sensor::Gyro),
        SampleUnit::Accel(_) => ("m/s^2", Sensor::Accel),
    };
    Ok(Rates {
        rates,
        unit,
        sensor,
    })
}

/// The gyroscope lines of a Kalibr `imu.yaml`: `gyroscope_noise_density` (N) and
/// `gyroscope_random_walk` (K), continuous-time densities in rad/s/√Hz and rad/s²/√Hz, and
/// `update_rate`. A term the data do not show is left as a comment (Kalibr needs a number: put
/// an upper bound of your own).
///
/// # Errors
/// [`Error::InvalidOption`] for a rate that is not positive; [`Error::InvalidInput`] for a
/// model no fit returns ([`NoiseModel::check`]).
pub fn kalibr_yaml(model: &NoiseModel, unit: RateUnit, rate: f64) -> Result<String> {
    if !(rate > 0.0 && rate.is_finite()) {
        return Err(Error::InvalidOption {
            name: "rate".into(),
            message: format!("the sample rate must be positive (Hz), found {rate}"),
        });
    }
    model.check("allan::units::kalibr_yaml", "model")?;
    let si = convert(model, unit, UnitSystem::Si);
    let line = |key: &str, c: &Option<Converted>, what: &str| {
        match c {
        Some(c) if c.value > 0.0 && c.value.is_finite() => format!(
            "{key}: {}   # {what}, {} (continuous time; {})\n",
            yaml_float(c.value),
            c.unit,
            interval_words(model.confidence, c.low, c.high),
        ),
        // Kalibr refuses a density ≤ 0: a fitted 0 is no number to write.
        Some(c) => format!(
            "# {key}: not written: the fit gives {} ({what}, {}; {}): put an upper bound of your own\n",
            c.value,
            c.unit,
            interval_words(model.confidence, c.low, c.high),
        ),
        None => format!("# {key}: not shown by the data ({what})\n"),
    }
    };
    Ok(format!(
        "# Gyroscope noise from gyrokit's Allan fit ({:?}), for Kalibr's imu.yaml.\n{}{}update_rate: {rate}   # Hz\n",
        model.method,
        line(
            "gyroscope_noise_density",
            &si.angle_random_walk,
            "angle random walk N"
        ),
        line(
            "gyroscope_random_walk",
            &si.rate_random_walk,
            "rate random walk K"
        ),
    ))
}

/// `x` as YAML 1.1 (Kalibr's PyYAML `safe_load`) reads a float: a dot and a signed exponent of
/// two digits or more, `1.251000e+00`, `2.000000e-05` (Rust's `{:.6e}` writes `1.251000e0`,
/// which YAML 1.1 reads as a string). Non-finite values as `{:e}` (the writers refuse them).
pub fn yaml_float(x: f64) -> String {
    let text = format!("{x:.6e}");
    match text.split_once('e') {
        Some((mantissa, exponent)) if x.is_finite() => {
            let (sign, digits) = match exponent.strip_prefix('-') {
                Some(d) => ('-', d),
                None => ('+', exponent),
            };
            format!("{mantissa}e{sign}{digits:0>2}")
        }
        _ => text,
    }
}

/// `95 % interval a … b`, `interval a … b` (no confidence), or `no interval`.
fn interval_words(confidence: f64, low: f64, high: f64) -> String {
    if !(low.is_finite() && high.is_finite()) {
        return "no interval".into();
    }
    let level = if confidence.is_finite() {
        format!("{:.0} % ", 100.0 * confidence)
    } else {
        String::new()
    };
    format!("{level}interval {low:.3e} … {high:.3e}")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::allan::noise_model::{Coefficient, FitMethod};

    fn model(n: f64, k: f64) -> NoiseModel {
        let c = |v: f64| {
            Some(Coefficient {
                value: v,
                low: 0.9 * v,
                high: 1.1 * v,
            })
        };
        NoiseModel {
            terms: Terms {
                quantization: None,
                angle_random_walk: c(n),
                bias_instability: c(1.0),
                rate_random_walk: (k > 0.0).then(|| c(k).unwrap()),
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

    #[test]
    fn convert_refuses_a_model_with_no_coefficient() {
        let options = ConvertOptions {
            rate_unit: Some(RateUnit::DegPerSecond),
            ..ConvertOptions::default()
        };
        let mut empty = model(1.0, 0.0);
        empty.terms = Terms::splat(None);
        let e = convert_with(&empty, &options).unwrap_err().to_string();
        assert!(e.contains("no coefficient"), "{e}");
        assert!(convert_with(&model(1.0, 0.0), &options).is_ok());
    }

    #[test]
    fn a_model_with_unknown_keys_is_refused_by_name() {
        let what = "allan::units::convert";
        // A fitNoiseModel result's own keys pass.
        let json = serde_json::to_value(model(1.0, 1.0)).unwrap();
        let keys: Vec<String> = json.as_object().unwrap().keys().cloned().collect();
        NoiseModel::check_keys(keys.iter().map(String::as_str), what, "model").unwrap();
        // … and those of a real fit, every key of the struct (`dropped` among them).
        let curve = crate::allan::allan_deviation(
            &crate::allan::simulate::simulate_gyro(
                100.0,
                100_000,
                1,
                &crate::allan::simulate::GyroNoise {
                    angle_random_walk: 1.0,
                    bias_instability: 0.1,
                    ..Default::default()
                },
            )
            .unwrap(),
            &crate::allan::AllanOptions::new(100.0),
        )
        .unwrap();
        let fitted = crate::allan::noise_model::fit_noise_model(
            &curve,
            crate::allan::noise_model::FitMethod::Weighted,
            crate::allan::terms::Terms::splat(true),
        )
        .unwrap();
        let json = serde_json::to_value(&fitted).unwrap();
        let keys: Vec<String> = json.as_object().unwrap().keys().cloned().collect();
        assert!(keys.iter().any(|k| k == "dropped"), "{keys:?}");
        NoiseModel::check_keys(keys.iter().map(String::as_str), what, "model").unwrap();
        for (keys, named, hint) in [
            (vec!["angle_random_walk"], "\"angle_random_walk\"", ""),
            (vec!["angleRandomWalkk"], "\"angleRandomWalkk\"", ""),
            (
                vec!["model", "terms", "objective", "gof", "implied"],
                "\"model\"",
                "fitGmwm result",
            ),
            (
                vec!["signal", "curve", "model", "converted", "note"],
                "\"signal\"",
                "analyzeNoise result",
            ),
        ] {
            let e = NoiseModel::check_keys(keys.iter().copied(), what, "model")
                .unwrap_err()
                .to_string();
            assert!(e.contains(named), "{keys:?}: {e}");
            assert!(
                e.contains("angleRandomWalk, biasInstability"),
                "{keys:?}: {e}"
            );
            assert!(e.contains(hint), "{keys:?}: {e}");
            assert!(!e.contains("  "), "{keys:?}: a run of spaces in {e}");
        }
    }

    #[test]
    fn textbook_conversions() {
        // N = 1 (°/s)·√s = 60 °/√h; B = 1 °/s = 3600 °/h; K = 1 (°/s)/√s = 216000 °/h/√h.
        let gyro = convert(&model(1.0, 1.0), RateUnit::DegPerSecond, UnitSystem::Gyro);
        let n = gyro.angle_random_walk.unwrap();
        assert!((n.value - 60.0).abs() < 1e-12 && n.unit == "°/√h");
        assert!((gyro.bias_instability.unwrap().value - 3600.0).abs() < 1e-9);
        assert!((gyro.rate_random_walk.unwrap().value - 216_000.0).abs() < 1e-6);
        // Rate in °/h: N = 6 (°/h)·√s is 0.1 °/√h, and 6·(π/180)/3600 = 2.909e-5 rad/s/√Hz.
        let m = model(6.0, 0.0);
        let gyro = convert(&m, RateUnit::DegPerHour, UnitSystem::Gyro);
        assert!((gyro.angle_random_walk.unwrap().value - 0.1).abs() < 1e-15);
        let si = convert(&m, RateUnit::DegPerHour, UnitSystem::Si);
        let n = si.angle_random_walk.unwrap();
        assert!((n.value - 2.908_882_086_657_216e-5).abs() < 1e-18 && n.unit == "rad/s/√Hz");
        assert!(si.rate_random_walk.is_none());
    }

    #[test]
    fn accelerometer_conversions() {
        // The constants by hand: g₀ = 9.80665 m/s², 1/√s = 60/√h, 1/s = 3600/h.
        let g0 = 9.806_65;
        let m = model(1.0, 1.0);
        let unit = |u: &str| serde_json::from_str::<AccelUnit>(&format!("\"{u}\"")).unwrap();
        assert_eq!(unit("m/s^2"), AccelUnit::MetrePerSecondSquared);
        assert!(serde_json::from_str::<AccelUnit>("\"m/s2\"").is_err());
        // N = 1 mg·√s: 9.80665e-3 m/s²/√Hz, ×60 = 0.588399 m/s/√h.
        let si = convert_sample(&m, SampleUnit::Accel(unit("mg")), UnitSystem::Si);
        let n = si.angle_random_walk.unwrap();
        assert!((n.value - g0 * 1e-3).abs() < 1e-18 && n.unit == "m/s²/√Hz");
        assert_eq!(n.name, "velocity random walk");
        assert!((n.low - 0.9 * g0 * 1e-3).abs() < 1e-18);
        let nav = convert_sample(&m, SampleUnit::Accel(unit("mg")), UnitSystem::Gyro);
        let n = nav.angle_random_walk.unwrap();
        assert!((n.value - g0 * 1e-3 * 60.0).abs() < 1e-15 && n.unit == "m/s/√h");
        // B = 1 mg = 1000 µg; in SI 9.80665e-3 m/s².
        let b = nav.bias_instability.unwrap();
        assert!((b.value - 1000.0).abs() < 1e-9 && b.unit == "µg");
        assert!((si.bias_instability.unwrap().value - g0 * 1e-3).abs() < 1e-18);
        // K = 1 g/√s = 9.80665 m/s³/√Hz = 588.399 m/s²/√h.
        let k_si = convert_sample(&m, SampleUnit::Accel(unit("g")), UnitSystem::Si);
        let k = k_si.rate_random_walk.unwrap();
        assert!((k.value - g0).abs() < 1e-15 && k.unit == "m/s³/√Hz");
        assert_eq!(k.name, "acceleration random walk");
        let k_nav = convert_sample(&m, SampleUnit::Accel(unit("ug")), UnitSystem::Gyro);
        let k = k_nav.rate_random_walk.unwrap();
        assert!((k.value - g0 * 1e-6 * 60.0).abs() < 1e-18 && k.unit == "m/s²/√h");
        // The gyro form is unchanged and names its terms.
        let gyro = convert(&m, RateUnit::DegPerSecond, UnitSystem::Gyro);
        assert_eq!(gyro.angle_random_walk.unwrap().name, "angle random walk");
    }

    #[test]
    fn convert_options_name_the_sensor_and_its_unit() {
        let read = |json: &str| serde_json::from_str::<ConvertOptions>(json).unwrap();
        let gyro = read(r#"{"rateUnit": "rad/s"}"#);
        assert_eq!(
            gyro.unit().unwrap(),
            SampleUnit::Gyro(RateUnit::RadPerSecond)
        );
        let accel = read(r#"{"sensor": "accel", "accelUnit": "g", "system": "si"}"#);
        assert_eq!(accel.unit().unwrap(), SampleUnit::Accel(AccelUnit::G));
        let name = |json: &str| match read(json).unit() {
            Err(Error::InvalidOption { name, .. }) => name,
            other => panic!("{other:?}"),
        };
        assert_eq!(name(r#"{}"#), "rate_unit");
        assert_eq!(name(r#"{"sensor": "accel"}"#), "accel_unit");
        assert_eq!(
            name(r#"{"sensor": "accel", "rateUnit": "rad/s"}"#),
            "rate_unit"
        );
        assert_eq!(
            name(r#"{"rateUnit": "rad/s", "accelUnit": "g"}"#),
            "accel_unit"
        );
        assert!(serde_json::from_str::<ConvertOptions>(r#"{"rateUnit": "rad"}"#).is_err());
    }

    #[test]
    fn increments_become_rates() {
        let r = increments_to_rate(&[1e-3, -2e-3], IncrementUnit::Rad, 400.0).unwrap();
        assert_eq!(r.rates, vec![0.4, -0.8]);
        assert_eq!((r.unit, r.sensor), ("rad/s", Sensor::Gyro));
        let v = increments_to_rate(&[0.01], IncrementUnit::MetrePerSecond, 200.0).unwrap();
        assert_eq!(
            (v.rates[0], v.unit, v.sensor),
            (2.0, "m/s^2", Sensor::Accel)
        );
        let d = increments_to_rate(&[0.5], IncrementUnit::Deg, 10.0).unwrap();
        assert_eq!((d.rates[0], d.unit), (5.0, "deg/s"));
        assert!(increments_to_rate(&[1.0], IncrementUnit::Rad, 0.0).is_err());
        assert!(increments_to_rate(&[], IncrementUnit::Rad, 1.0).is_err());
        assert!(increments_to_rate(&[1e308], IncrementUnit::Rad, 1e3).is_err());
        let unit: IncrementUnit = serde_json::from_str("\"m/s\"").unwrap();
        assert_eq!(unit, IncrementUnit::MetrePerSecond);
    }

    #[test]
    fn kalibr_lines() {
        let yaml = kalibr_yaml(&model(2.0e-4, 3.0e-6), RateUnit::RadPerSecond, 200.0).unwrap();
        assert!(
            yaml.contains("gyroscope_noise_density: 2.000000e-04"),
            "{yaml}"
        );
        assert!(
            yaml.contains("gyroscope_random_walk: 3.000000e-06"),
            "{yaml}"
        );
        assert!(yaml.contains("update_rate: 200"), "{yaml}");
        let no_k = kalibr_yaml(&model(2.0e-4, 0.0), RateUnit::RadPerSecond, 200.0).unwrap();
        assert!(
            no_k.contains("# gyroscope_random_walk: not shown"),
            "{no_k}"
        );
        assert!(kalibr_yaml(&model(1.0, 1.0), RateUnit::RadPerSecond, 0.0).is_err());
        assert!(serde_json::from_str::<RateUnit>("\"rpm\"").is_err());
        // A model without intervals says so (it wrote `NaN % interval NaN … NaN`).
        let mut bare = model(2.0e-4, 3.0e-6);
        bare.confidence = f64::NAN;
        bare.terms.angle_random_walk = Some(Coefficient {
            value: 2.0e-4,
            low: f64::NAN,
            high: f64::NAN,
        });
        let yaml = kalibr_yaml(&bare, RateUnit::RadPerSecond, 200.0).unwrap();
        assert!(!yaml.contains("NaN"), "{yaml}");
        assert!(yaml.contains("(continuous time; no interval)"), "{yaml}");
        // A fitted 0 is not a number Kalibr takes: a comment.
        let mut zero = model(2.0e-4, 3.0e-6);
        zero.terms.rate_random_walk.as_mut().unwrap().value = 0.0;
        zero.terms.rate_random_walk.as_mut().unwrap().low = 0.0;
        let yaml = kalibr_yaml(&zero, RateUnit::RadPerSecond, 200.0).unwrap();
        assert!(
            yaml.contains("# gyroscope_random_walk: not written: the fit gives 0"),
            "{yaml}"
        );
    }

    #[test]
    fn yaml_floats_have_a_dot_and_a_signed_exponent() {
        assert_eq!(yaml_float(1.251), "1.251000e+00");
        assert_eq!(yaml_float(2e-5), "2.000000e-05");
        assert_eq!(yaml_float(-3.5e120), "-3.500000e+120");
        assert_eq!(yaml_float(0.0), "0.000000e+00");
    }

    /// Models no fit returns, each with the words its refusal must contain (the report's cases
    /// #763, #764, #773, #774: NaN and negative coefficients were converted and written).
    fn malformed() -> Vec<(NoiseModel, &'static str)> {
        let with_n = |value: f64, low: f64, high: f64| {
            let mut m = model(1e-3, 1e-5);
            m.terms.angle_random_walk = Some(Coefficient { value, low, high });
            m
        };
        let mut confidence = model(1e-3, 1e-5);
        confidence.confidence = 95.0;
        vec![
            (
                with_n(f64::NAN, f64::NAN, f64::NAN),
                "`angle_random_walk`.value = NaN",
            ),
            (with_n(-1.0, -2.0, 0.0), "`angle_random_walk`.value = -1"),
            (
                with_n(f64::INFINITY, 1.0, 2.0),
                "`angle_random_walk`.value = inf",
            ),
            (with_n(1.0, -0.5, 2.0), "`angle_random_walk`.low = -0.5"),
            (
                with_n(1.0, 0.5, f64::INFINITY),
                "`angle_random_walk`.high = inf",
            ),
            (confidence, "confidence = 95"),
        ]
    }

    #[test]
    fn a_malformed_model_is_refused_by_name_not_converted() {
        let options: ConvertOptions = serde_json::from_str(r#"{ "rateUnit": "deg/h" }"#).unwrap();
        for (m, words) in malformed() {
            let e = convert_with(&m, &options).unwrap_err();
            assert!(
                matches!(&e, Error::InvalidInput { what: "allan::units::convert", message } if message.contains(words)),
                "{e}"
            );
            let e = kalibr_yaml(&m, RateUnit::DegPerHour, 100.0).unwrap_err();
            assert!(
                matches!(&e, Error::InvalidInput { what: "allan::units::kalibr_yaml", message } if message.contains(words)),
                "{e}"
            );
        }
        // No interval (JS null) is a model of its own, accepted.
        let mut m = model(1e-3, 1e-5);
        m.terms.angle_random_walk = Some(Coefficient {
            value: 1e-3,
            low: f64::NAN,
            high: f64::NAN,
        });
        m.confidence = f64::NAN;
        assert!(convert_with(&m, &options).is_ok());
        assert!(kalibr_yaml(&m, RateUnit::DegPerHour, 100.0).is_ok());
    }
}
