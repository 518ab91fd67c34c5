//! Identification statistics (Section 2 of the paper): correlograms, stationarity, whiteness and
//! normality tests, each matching the statsmodels function its module names. Distributions come
//! from statrs; least squares from nalgebra's QR.

pub mod correlation;
pub mod diagnostics;
pub(crate) mod ols;
pub(crate) use ols::LeastSquares;
pub mod unit_root;

pub use correlation::{
    acf, autocovariance, durbin_levinson, pacf, yule_walker, Correlogram, Levinson,
};
pub use diagnostics::{jarque_bera, ljung_box, JarqueBera, LjungBox, LjungBoxOptions};
pub use unit_root::{
    adf_test, kpss_test, AdfOptions, AdfResult, AutoLag, KpssLags, KpssOptions, KpssResult,
    Regression,
};
