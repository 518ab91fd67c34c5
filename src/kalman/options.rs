//! What a caller asks of the filters, with the defaults of the JS API: `method` is required;
//! R is a number, `'mle'` (maximum likelihood with φ and θ held), `'mle-joint'` (φ, θ, σ² and R
//! together) or, absent, the paper's eq. (27) with r = 0.1; ρ is required for `adaptive` (the
//! paper gives no value for eq. (23)); `guard` is the adaptive filter's safeguard; `smooth`
//! runs the Rauch–Tung–Striebel smoother of `exact`.

use serde::{Deserialize, Serialize};

use crate::arma::ArmaModel;
use crate::error::{Error, Result};
use crate::kalman::{filter_with, noise, smooth, FilterOptions, FilterOutput, Guard};
use crate::kalman::{MeasurementNoise, Method, Path};

/// The filter's name: `'classic'`, `'colored'`, `'adaptive'` or `'exact'`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FilterName {
    /// The companion form, the noise correlation ignored.
    Classic,
    /// The corrected coloured-noise filter.
    Colored,
    /// The paper's adaptive filter.
    Adaptive,
    /// The exact ARMA state space.
    Exact,
}

/// R as a caller writes it: a number, `'mle'` or `'mle-joint'`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(untagged)]
pub enum RChoice {
    /// This variance.
    Value(f64),
    /// By maximum likelihood.
    Named(RName),
}

/// The named ways to get R.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RName {
    /// Maximum likelihood, φ and θ held at the model.
    Mle,
    /// Maximum likelihood, φ, θ and σ² re-estimated with R.
    MleJoint,
}

impl<'de> Deserialize<'de> for RChoice {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct Choice;
        impl serde::de::Visitor<'_> for Choice {
            type Value = RChoice;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a variance, 'mle' or 'mle-joint'")
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> std::result::Result<RChoice, E> {
                Ok(RChoice::Value(v))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> std::result::Result<RChoice, E> {
                Ok(RChoice::Value(v as f64))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> std::result::Result<RChoice, E> {
                Ok(RChoice::Value(v as f64))
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> std::result::Result<RChoice, E> {
                match v {
                    "mle" => Ok(RChoice::Named(RName::Mle)),
                    "mle-joint" => Ok(RChoice::Named(RName::MleJoint)),
                    _ => Err(E::invalid_value(serde::de::Unexpected::Str(v), &self)),
                }
            }
        }
        d.deserialize_any(Choice)
    }
}

impl RChoice {
    /// The measurement noise it asks for; absent, eq. (27) with r = `fraction`.
    pub fn noise(choice: Option<RChoice>, fraction: f64) -> MeasurementNoise {
        match choice {
            None => MeasurementNoise::Paper { fraction },
            Some(RChoice::Value(r)) => MeasurementNoise::Given(r),
            Some(RChoice::Named(RName::Mle)) => MeasurementNoise::Mle { joint: false },
            Some(RChoice::Named(RName::MleJoint)) => MeasurementNoise::Mle { joint: true },
        }
    }
}

/// The options of [`run`].
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KalmanOptions {
    /// Which filter.
    pub method: FilterName,
    /// The measurement-noise variance R, or how to get it; absent: eq. (27) with r = 0.1.
    #[serde(default)]
    pub r: Option<RChoice>,
    /// ρ of eq. (23), required for `adaptive`.
    #[serde(default)]
    pub rho: Option<f64>,
    /// The adaptive filter's safeguard (`'floor'`, the default, or `'paper'`: its rules alone).
    #[serde(default)]
    pub guard: Guard,
    /// The smoothed x̂(k|N) instead of the filtered x̂(k|k) (`exact` only).
    #[serde(default)]
    pub smooth: bool,
}

/// The R fraction of eq. (27) when R is not given.
const PAPER_FRACTION: f64 = 0.1;

/// Runs the filter `options` name on `z` for `model`.
///
/// # Errors
/// [`Error::InvalidOption`] for `adaptive` without ρ, or `smooth` with another method than
/// `exact`; the errors of [`filter_with`] and [`smooth`].
pub fn run(z: &[f64], model: &ArmaModel, options: &KalmanOptions) -> Result<FilterOutput> {
    let method = match options.method {
        FilterName::Classic => Method::Classic,
        FilterName::Colored => Method::Colored,
        FilterName::Exact => Method::Exact,
        FilterName::Adaptive => Method::Adaptive {
            rho: options.rho.ok_or_else(|| Error::InvalidOption {
                name: "rho".into(),
                message: "is required for 'adaptive' (the paper gives no value for eq. (23))"
                    .into(),
            })?,
        },
    };
    let filter_options = FilterOptions {
        r: RChoice::noise(options.r, PAPER_FRACTION),
        path: Path::Fast,
        guard: options.guard,
    };
    match (options.smooth, method) {
        (false, _) => filter_with(z, model, method, &filter_options),
        (true, Method::Exact) => {
            let (r, source, model) = noise::resolve(z, model, &filter_options.r)?;
            let mut out = smooth(z, &model, r)?;
            out.set_source(r, source, model);
            out.warning = super::offset_warning(z, source);
            Ok(out)
        }
        (true, _) => Err(Error::InvalidOption {
            name: "smooth".into(),
            message: "the smoother is that of the exact filter: use method 'exact'".into(),
        }),
    }
}
