//! Units of the five noise coefficients, made explicit.
//!
//! A fit gives each coefficient in the user's rate unit u = A/s (A an angle): Q in u·s = A,
//! N in u·√s = A/√s, B in u = A/s, K in u/√s = A/s^1.5, R in u/s = A/s². So a coefficient is an
//! angle times `s^p`, p = 0, −½, −1, −³⁄₂, −2; converting is a factor for the angle
//! (rad, °) and `3600^(−p)` from seconds to hours. Two systems:
//! - gyro: Q in µrad, N in °/√h, B in °/h, K in °/h/√h, R in °/h²;
//! - SI: Q in µrad, N in rad/s/√Hz (= rad/√s), B in rad/s, K in rad/s²/√Hz (= rad/s^1.5),
//!   R in rad/s².
//!
//! N and K in SI are the continuous-time noise densities that Kalibr's `imu.yaml` and most
//! navigation filters ask for ([`kalibr_yaml`]).

use std::f64::consts::PI;

use serde::{Deserialize, Serialize};

use crate::allan::noise_model::NoiseModel;
use crate::allan::terms::{Term, Terms};
use crate::error::{Error, Result};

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

/// What [`convert`] is asked: the unit of the samples and the system wanted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct ConvertOptions {
    /// The unit of the rate samples the model was fitted to.
    pub rate_unit: RateUnit,
    /// The units wanted (default gyro).
    #[serde(default)]
    pub system: UnitSystem,
}

/// What [`kalibr_yaml`] is asked: the unit of the samples and their rate.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct KalibrOptions {
    /// The unit of the rate samples the model was fitted to.
    pub rate_unit: RateUnit,
    /// The sample rate, Hz.
    pub rate: f64,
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
}

/// The five coefficients in a system's units (`None` where the term is absent).
pub type ConvertedModel = Terms<Option<Converted>>;

/// The unit of each term, Q … R, per system.
const UNITS: [[&str; 5]; 2] = [
    ["µrad", "°/√h", "°/h", "°/h/√h", "°/h²"],
    ["µrad", "rad/s/√Hz", "rad/s", "rad/s²/√Hz", "rad/s²"],
];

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

/// `model` (in `unit`) in `system`'s units.
pub fn convert(model: &NoiseModel, unit: RateUnit, system: UnitSystem) -> ConvertedModel {
    let row = match system {
        UnitSystem::Gyro => 0,
        UnitSystem::Si => 1,
    };
    model.terms.map(|term, c| {
        c.map(|c| {
            let f = factor(term, unit, system);
            Converted {
                value: c.value * f,
                low: c.low * f,
                high: c.high * f,
                unit: UNITS[row][term.index()],
            }
        })
    })
}

/// The gyroscope lines of a Kalibr `imu.yaml`: `gyroscope_noise_density` (N) and
/// `gyroscope_random_walk` (K), continuous-time densities in rad/s/√Hz and rad/s²/√Hz, and
/// `update_rate`. A term the data do not show is left as a comment (Kalibr needs a number: put
/// an upper bound of your own).
///
/// # Errors
/// [`Error::InvalidOption`] for a rate that is not positive.
pub fn kalibr_yaml(model: &NoiseModel, unit: RateUnit, rate: f64) -> Result<String> {
    if !(rate > 0.0 && rate.is_finite()) {
        return Err(Error::InvalidOption {
            name: "rate".into(),
            message: format!("the sample rate must be positive (Hz), found {rate}"),
        });
    }
    let si = convert(model, unit, UnitSystem::Si);
    let line = |key: &str, c: &Option<Converted>, what: &str| match c {
        Some(c) => format!(
            "{key}: {:.6e}   # {what}, {} (continuous time; {:.0} % interval {:.3e} … {:.3e})\n",
            c.value,
            c.unit,
            100.0 * model.confidence,
            c.low,
            c.high
        ),
        None => format!("# {key}: not shown by the data ({what})\n"),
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
    fn kalibr_lines() {
        let yaml = kalibr_yaml(&model(2.0e-4, 3.0e-6), RateUnit::RadPerSecond, 200.0).unwrap();
        assert!(
            yaml.contains("gyroscope_noise_density: 2.000000e-4"),
            "{yaml}"
        );
        assert!(
            yaml.contains("gyroscope_random_walk: 3.000000e-6"),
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
    }
}
