//! The paper's method end to end on one series: one [`Settings`] in, one [`Report`] out, the
//! settings echoed so that the report can be reproduced. The page, the JS API and the tests run
//! this same code.
//!
//! 1. Prepare: difference `difference` times (the paper: once), then remove the mean; describe
//!    the raw and prepared series; ADF and KPSS (stationarity), Jarque–Bera (normality),
//!    Ljung–Box (whiteness).
//! 2. Identify: ACF and PACF with their bands; the AIC/BIC grid p ≤ maxP, q ≤ maxQ unless
//!    (p, q) is given, the order then the grid's best by `criterion`.
//! 3. Estimate: ARMA(p, q) by `method`. On long records the tests, the grid and the fit use the
//!    first `fitSamples` values (1e4 by default: the estimates are settled long before, and the
//!    grid costs a dozen likelihood fits); the correlograms, filters and Allan analysis use all.
//! 4. Filter: classic, colored, adaptive (ρ) and exact on the prepared series, with measurement
//!    noise R given or from eq. (27) with `rFraction`; colored and adaptive need q = 1 and are
//!    reported as not applicable otherwise.
//! 5. Compare: Table 1 (mean, variance) of the prepared signal and each output; Table 2, the
//!    Allan deviation and the five coefficients of the raw record (the sensor's own), of the
//!    prepared signal and of each output (the paper's Table 2), in the input unit and in gyro units.

use serde::{Deserialize, Serialize};

use crate::allan::noise_model::{fit_noise_model, FitMethod, NoiseModel};
use crate::allan::units::{convert, ConvertedModel, RateUnit, UnitSystem};
use crate::allan::{allan_deviation, AllanCurve, AllanOptions, Kind, Taus};
use crate::arma::select::{select_order, OrderSelection};
use crate::arma::{self, ArmaFit, ArmaSpec, Method};
use crate::error::{Error, Result};
use crate::kalman;
use crate::series::{self, Description};
use crate::stats::{self, AdfResult, Correlogram, JarqueBera, KpssLags, KpssResult, LjungBox};

/// The fewest values the prepared series may have: below this the tests, the correlograms and
/// the grid have nothing to stand on.
pub const MIN_SAMPLES: usize = 30;

/// Everything `analyze` can be told; every field has a default.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, rename_all = "camelCase", deny_unknown_fields)]
pub struct Settings {
    /// Sample rate, Hz.
    pub rate: f64,
    /// Unit of the samples: `'deg/h'`, `'deg/s'` or `'rad/s'`.
    pub rate_unit: String,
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
    /// `'bic'` or `'aic'`.
    pub criterion: String,
    /// `'mle'`, `'hannan-rissanen'` or `'rls'`.
    pub method: String,
    /// Long-AR order of the residual methods (the paper: 6); absent: statsmodels' default.
    pub long_ar_order: Option<usize>,
    /// How many values the grid and the fit use at most.
    pub fit_samples: usize,
    /// Measurement-noise variance R; absent: eq. (27).
    pub r: Option<f64>,
    /// The fraction r of eq. (27): R = r² · mean square / … (the paper: 0.1).
    pub r_fraction: f64,
    /// ρ of the adaptive filter's eq. (23).
    pub rho: f64,
    /// Allan kind: `'oadev'` (the fit needs it), `'adev'`, …
    pub allan_kind: String,
    /// `'octave'` or `'decade'`.
    pub taus: String,
    /// Confidence of the intervals.
    pub confidence: f64,
    /// Lags of the ACF and PACF.
    pub nlags: usize,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            rate: 1.0,
            rate_unit: "deg/h".into(),
            difference: 1,
            p: None,
            q: None,
            max_p: 3,
            max_q: 2,
            criterion: "bic".into(),
            method: "mle".into(),
            long_ar_order: None,
            fit_samples: 10_000,
            r: None,
            r_fraction: 0.1,
            rho: 0.5,
            allan_kind: "oadev".into(),
            taus: "octave".into(),
            confidence: crate::allan::uncertainty::ONE_SIGMA,
            nlags: 40,
        }
    }
}

/// The statistical tests of the prepared series.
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
}

/// The fitted model (its residual series is not serialised), with what the report adds.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct FitSummary {
    /// AR order.
    pub p: usize,
    /// MA order.
    pub q: usize,
    /// The fit itself: coefficients, σ², criteria, standard errors, convergence, method.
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
    /// x̂(k|k), or empty when the filter does not apply. (Not serialised: the JS API hands it
    /// over as a `Float64Array`.)
    #[serde(skip)]
    pub estimate: Vec<f64>,
    /// Why it does not apply.
    pub note: Option<String>,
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
    /// The four filters.
    pub filters: Vec<FilterResult>,
    /// Mean and variance of the prepared signal and each output.
    pub table1: Vec<Table1Row>,
    /// Allan deviation and coefficients of the raw record, the prepared signal and each output.
    pub allan: Vec<AllanResult>,
}

/// The paper's method on `x` (see the module notes). `progress(stage, fraction)` is called as
/// the work advances.
///
/// # Errors
/// [`Error::InvalidOption`] for a setting out of range; the input errors of each step (too short
/// a record, a constant one, a non-finite value), naming the step.
pub fn analyze(
    x: &[f64],
    settings: &Settings,
    progress: &mut dyn FnMut(&str, f64),
) -> Result<Report> {
    let invalid = |name: &str, message: String| Error::InvalidOption {
        name: name.into(),
        message,
    };
    if !(settings.rate > 0.0 && settings.rate.is_finite()) {
        return Err(invalid(
            "rate",
            format!(
                "the sample rate must be positive (Hz), found {}",
                settings.rate
            ),
        ));
    }
    let unit = RateUnit::from_name(&settings.rate_unit)?;
    let method = Method::from_name(&settings.method)?;
    let by_aic = match settings.criterion.as_str() {
        "aic" => true,
        "bic" => false,
        other => {
            return Err(invalid(
                "criterion",
                format!("expected 'aic' or 'bic', found {other:?}"),
            ))
        }
    };
    let kind = Kind::from_name(&settings.allan_kind)?;
    let taus = match settings.taus.as_str() {
        "octave" => Taus::Octave,
        "decade" => Taus::Decade,
        other => {
            return Err(invalid(
                "taus",
                format!("expected 'octave' or 'decade', found {other:?}"),
            ))
        }
    };
    if !(settings.rho > 0.0 && settings.rho < 1.0) {
        return Err(invalid(
            "rho",
            format!("expected 0 < ρ < 1, found {}", settings.rho),
        ));
    }
    if settings.p.is_some() != settings.q.is_some() {
        return Err(invalid(
            "p",
            "give both p and q for a fixed order, or neither for the grid".into(),
        ));
    }
    if settings.fit_samples < 50 {
        return Err(invalid(
            "fitSamples",
            format!("at least 50, found {}", settings.fit_samples),
        ));
    }

    progress("prepare", 0.0);
    let raw = series::describe(x)?;
    let prepared = series::demean(&series::difference(x, settings.difference)?)?;
    crate::series::check_series("analyze (the prepared series)", &prepared, MIN_SAMPLES)?;
    let prepared_description = series::describe(&prepared)?;
    let fit_data = &prepared[..prepared.len().min(settings.fit_samples)];
    let tests = Tests {
        adf: stats::adf_test(
            fit_data,
            &stats::AdfOptions {
                max_lag: Some(adf_max_lag(fit_data.len())),
                ..stats::AdfOptions::default()
            },
        )?,
        kpss: stats::kpss_test(fit_data, KpssLags::Auto)?,
        jarque_bera: stats::jarque_bera(&prepared)?,
        ljung_box: last_lag(stats::ljung_box(&prepared, 10, 0)?),
    };

    progress("identify", 0.15);
    let nlags = settings.nlags.min(prepared.len() / 2).max(1);
    let acf = stats::acf(&prepared, nlags)?;
    let pacf = stats::pacf(&prepared, nlags.min(prepared.len() / 2 - 1).max(1))?; // len ≥ MIN_SAMPLES
    let template = ArmaSpec {
        method,
        long_ar_order: settings.long_ar_order,
        ..ArmaSpec::new(0, 0)
    };
    let (grid, (p, q)) = match (settings.p, settings.q) {
        (Some(p), Some(q)) => (None, (p, q)),
        _ => {
            let grid = select_order(fit_data, settings.max_p, settings.max_q, &template)?;
            let best = if by_aic { grid.best.aic } else { grid.best.bic };
            (Some(grid), (best.p, best.q))
        }
    };

    progress("estimate", 0.45);
    let fit = arma::fit(fit_data, &ArmaSpec { p, q, ..template })?;
    let model = fit.model();
    let fit_summary = FitSummary {
        p,
        q,
        samples: fit_data.len(),
        residual_ljung_box: last_lag(stats::ljung_box(&fit.residuals, 10.max(p + q + 1), p + q)?),
        residual_jarque_bera: stats::jarque_bera(&fit.residuals)?,
        estimate: fit,
    };

    progress("filter", 0.6);
    let r = match settings.r {
        Some(r) if r > 0.0 && r.is_finite() => r,
        Some(r) => return Err(invalid("r", format!("R must be positive, found {r}"))),
        None => kalman::paper_measurement_noise(&prepared, settings.r_fraction),
    };
    let methods = [
        ("classic", kalman::Method::Classic),
        ("colored", kalman::Method::Colored),
        ("adaptive", kalman::Method::Adaptive { rho: settings.rho }),
        ("exact", kalman::Method::Exact),
    ];
    let mut filters = Vec::new();
    for (name, method) in methods {
        let result = match kalman::filter(&prepared, &model, method, r) {
            Ok(out) => FilterResult {
                method: name.into(),
                estimate: out.estimate,
                note: None,
            },
            Err(e) => FilterResult {
                method: name.into(),
                estimate: Vec::new(),
                note: Some(e.to_string()),
            },
        };
        filters.push(result);
    }

    progress("compare", 0.8);
    let mut table1 = vec![Table1Row {
        signal: "signal".into(),
        mean: prepared_description.mean,
        variance: prepared_description.variance,
    }];
    for f in filters.iter().filter(|f| !f.estimate.is_empty()) {
        let d = series::describe(&f.estimate)?;
        table1.push(Table1Row {
            signal: f.method.clone(),
            mean: d.mean,
            variance: d.variance,
        });
    }
    let options = AllanOptions {
        kind,
        taus,
        confidence: Some(settings.confidence),
        ..AllanOptions::new(settings.rate)
    };
    let mut signals: Vec<(String, &[f64])> = vec![("raw".into(), x), ("signal".into(), &prepared)];
    for f in filters.iter().filter(|f| !f.estimate.is_empty()) {
        signals.push((f.method.clone(), &f.estimate));
    }
    let mut allan = Vec::new();
    for (signal, data) in signals {
        let curve = allan_deviation(data, &options)?;
        let (model, note) = match fit_noise_model(&curve, FitMethod::Weighted, [true; 5]) {
            Ok(m) => (Some(m), None),
            Err(e) => (None, Some(e.to_string())),
        };
        allan.push(AllanResult {
            signal,
            converted: model.as_ref().map(|m| convert(m, unit, UnitSystem::Gyro)),
            curve,
            model,
            note,
        });
    }
    progress("done", 1.0);
    Ok(Report {
        settings: settings.clone(),
        raw,
        prepared: prepared_description,
        tests,
        acf,
        pacf,
        grid,
        fit: fit_summary,
        r,
        filters,
        table1,
        allan,
    })
}

/// statsmodels' default ADF lag bound, capped at 24 (the chosen lag is far below it on gyro
/// data, and each lag is a column of the regression).
fn adf_max_lag(n: usize) -> usize {
    let default = (12.0 * (n as f64 / 100.0).powf(0.25)).ceil() as usize;
    default.min(24).min((n / 2).saturating_sub(2))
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
        let report = analyze(&x, &settings, &mut |s, f| stages.push((s.to_string(), f))).unwrap();
        assert_eq!(stages.last().unwrap().0, "done");
        assert_eq!(report.prepared.n, 4000);
        assert!(report.prepared.mean.abs() < 1e-12);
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
            criterion: "hqic".into(),
            ..Settings::default()
        })
        .contains("'bic'"));
        for short in [0, 1, 2, 5, 30] {
            let e = analyze(&x[..short], &Settings::default(), &mut |_, _| {}).unwrap_err();
            assert!(!e.to_string().is_empty());
        }
        let e = analyze(&x[..20], &Settings::default(), &mut |_, _| {}).unwrap_err();
        assert!(e.to_string().contains("at least 30"), "{e}");
    }
}
