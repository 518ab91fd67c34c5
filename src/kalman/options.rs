//! What a caller asks of the filters, with the defaults of the JS API: `method` is required,
//! R defaults to the paper's eq. (27) with r = 0.1, ρ is required for `adaptive` (the paper gives
//! no value for eq. (23)), and `smooth` runs the Rauch–Tung–Striebel smoother of `exact`.

use serde::{Deserialize, Serialize};

use crate::arma::ArmaModel;
use crate::error::{Error, Result};
use crate::kalman::{filter, paper_measurement_noise, smooth, FilterOutput, Method};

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

/// The options of [`run`].
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KalmanOptions {
    /// Which filter.
    pub method: FilterName,
    /// The measurement-noise variance R; absent: eq. (27) with r = 0.1.
    #[serde(default)]
    pub r: Option<f64>,
    /// ρ of eq. (23), required for `adaptive`.
    #[serde(default)]
    pub rho: Option<f64>,
    /// The smoothed x̂(k|N) instead of the filtered x̂(k|k) (`exact` only).
    #[serde(default)]
    pub smooth: bool,
}

/// A filter's output with the R it used.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KalmanRun {
    /// The estimates, innovations and variances.
    #[serde(flatten)]
    pub output: FilterOutput,
    /// The measurement-noise variance used.
    pub r: f64,
}

/// The R fraction of eq. (27) when R is not given.
const PAPER_FRACTION: f64 = 0.1;

/// Runs the filter `options` name on `z` for `model`.
///
/// # Errors
/// [`Error::InvalidOption`] for `adaptive` without ρ, or `smooth` with another method than
/// `exact`; the errors of [`filter`] and [`smooth`].
pub fn run(z: &[f64], model: &ArmaModel, options: &KalmanOptions) -> Result<KalmanRun> {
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
    let r = options
        .r
        .unwrap_or_else(|| paper_measurement_noise(z, PAPER_FRACTION));
    let output = match (options.smooth, method) {
        (false, _) => filter(z, model, method, r)?,
        (true, Method::Exact) => smooth(z, model, r)?,
        (true, _) => {
            return Err(Error::InvalidOption {
                name: "smooth".into(),
                message: "the smoother is that of the exact filter: use method 'exact'".into(),
            })
        }
    };
    Ok(KalmanRun { output, r })
}
