//! gyrokit's ARMA estimators against statsmodels on stored series (tests/data/arma/, made by
//! tests/data/make_arma.py; see SOURCES.md). The worst deviations are printed
//! (`cargo test --test arma_golden -- --nocapture`).
#![cfg(not(target_arch = "wasm32"))]

use common::floats;
use gyrokit::arma::{self, state_space, ArmaModel, ArmaSpec, Method};
use serde_json::Value;

mod common;

const SERIES: [&str; 6] = [
    "paper_arma31",
    "ar2",
    "ma2",
    "arma22",
    "near_unit_ar1",
    "paper_arma31_long",
];

fn load(name: &str) -> Value {
    common::load("arma", name)
}

fn relative(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

fn worst(got: &[f64], want: &[f64]) -> f64 {
    assert_eq!(got.len(), want.len());
    got.iter()
        .zip(want)
        .map(|(a, b)| relative(*a, *b))
        .fold(0.0, f64::max)
}

fn spec(g: &Value, method: Method) -> ArmaSpec {
    let mut spec = ArmaSpec::new(
        g["p"].as_u64().unwrap() as usize,
        g["q"].as_u64().unwrap() as usize,
    );
    spec.method = method;
    spec.long_ar_order = Some(6);
    spec
}

#[test]
fn hannan_rissanen_matches_statsmodels_and_rls_matches_batch() {
    println!("series               HR params   HR sigma2   HR resid    RLS - batch");
    for name in SERIES {
        let g = load(name);
        let x = floats(&g["x"]);
        let want = &g["hannanRissanen"];
        let fit = arma::fit(&x, &spec(&g, Method::HannanRissanen)).unwrap();
        let params = [fit.ar.clone(), fit.ma.clone()].concat();
        let want_params = [floats(&want["ar"]), floats(&want["ma"])].concat();
        let e_params = worst(&params, &want_params);
        let e_sigma = relative(fit.sigma2, want["sigma2"].as_f64().unwrap());
        assert_eq!(
            fit.residuals.len() as u64,
            want["residualsLen"].as_u64().unwrap(),
            "{name}"
        );
        let e_resid = worst(&fit.residuals[..20], &floats(&want["residualsHead"]));
        assert!(
            e_params < 1e-8 && e_sigma < 1e-8 && e_resid < 1e-8,
            "{name}: {e_params:e} {e_sigma:e} {e_resid:e}"
        );

        let rls = arma::fit(&x, &spec(&g, Method::Rls)).unwrap();
        let rls_params = [rls.ar.clone(), rls.ma.clone()].concat();
        let e_rls = worst(&rls_params, &params);
        assert!(e_rls < 1e-8, "{name}: RLS differs from batch by {e_rls:e}");
        assert!((rls.sigma2 - fit.sigma2).abs() < 1e-8 * fit.sigma2);
        println!("{name:<20} {e_params:.1e}     {e_sigma:.1e}     {e_resid:.1e}     {e_rls:.1e}");
    }
}

#[test]
fn exact_log_likelihood_matches_statsmodels_at_its_estimate() {
    println!("series               logL relative deviation at statsmodels' MLE");
    for name in SERIES {
        let g = load(name);
        let x = floats(&g["x"]);
        let mle = &g["mle"];
        let model = ArmaModel {
            ar: floats(&mle["ar"]),
            ma: floats(&mle["ma"]),
            sigma2: mle["sigma2"].as_f64().unwrap(),
        };
        let inn = state_space::innovations(&model, &x).unwrap();
        let e = relative(inn.log_likelihood, mle["logLikelihood"].as_f64().unwrap());
        assert!(
            e < 1e-9,
            "{name}: logL {} vs {} ({e:e})",
            inn.log_likelihood,
            mle["logLikelihood"]
        );
        println!(
            "{name:<20} {e:.1e} (steady state from step {:?})",
            inn.steady_from
        );
    }
}

#[test]
fn mle_matches_statsmodels_arima() {
    println!("series               max |param diff|   logL (ours - statsmodels)/|theirs|   seconds (statsmodels)");
    for name in SERIES {
        let g = load(name);
        let x = floats(&g["x"]);
        let want = &g["mle"];
        let started = std::time::Instant::now();
        let fit = arma::fit(&x, &spec(&g, Method::Mle)).unwrap();
        let seconds = started.elapsed().as_secs_f64();
        assert!(fit.converged, "{name}: {:?}", fit.message);
        let ours = [fit.ar.clone(), fit.ma.clone()].concat();
        let theirs = [floats(&want["ar"]), floats(&want["ma"])].concat();
        let diff = ours
            .iter()
            .zip(&theirs)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        let ll_theirs = want["logLikelihood"].as_f64().unwrap();
        let ll_gain = (fit.log_likelihood - ll_theirs) / ll_theirs.abs();
        assert!(
            diff < 5e-4,
            "{name}: parameters differ by {diff:e}: {ours:?} vs {theirs:?}"
        );
        assert!(
            ll_gain > -1e-6,
            "{name}: logL {} below statsmodels' {ll_theirs}",
            fit.log_likelihood
        );
        let sigma_rel = relative(fit.sigma2, want["sigma2"].as_f64().unwrap());
        assert!(sigma_rel < 1e-3, "{name}: sigma2 {sigma_rel:e}");
        let se = fit.std_errors.clone().expect("standard errors");
        // Against statsmodels' Hessian-based errors (its `bse` are outer-product-of-gradients).
        let se_theirs = floats(&want["stdErrorsHessian"]);
        let se_rel = worst(&se, &se_theirs);
        assert!(
            se_rel < 0.01,
            "{name}: standard errors {se:?} vs {se_theirs:?}"
        );
        println!(
            "{name:<20} {diff:.1e}            {ll_gain:+.1e}                            {seconds:.3}s ({:.1}s) se {se_rel:.1e}",
            want["seconds"].as_f64().unwrap()
        );
    }
}

#[test]
fn order_selection_matches_arma_order_select_ic() {
    use gyrokit::arma::select::select_order;
    for name in ["paper_arma31", "arma22"] {
        let g = load(name);
        let x = floats(&g["x"]);
        let want = &g["orderSelection"];
        let (max_p, max_q) = (
            want["maxP"].as_u64().unwrap() as usize,
            want["maxQ"].as_u64().unwrap() as usize,
        );
        let started = std::time::Instant::now();
        let got = select_order(&x, max_p, max_q, &ArmaSpec::new(0, 0)).unwrap();
        let seconds = started.elapsed().as_secs_f64();
        let mut worst_gain: f64 = 0.0;
        let mut worst_loss: f64 = 0.0;
        for (criterion, table) in [("aic", &got.aic), ("bic", &got.bic)] {
            for p in 0..=max_p {
                for q in 0..=max_q {
                    let theirs = want[criterion][p][q].as_f64();
                    let ours = table[p][q];
                    let (Some(theirs), Some(ours)) = (theirs, ours) else {
                        panic!(
                            "{name} {criterion}[{p}][{q}]: ours {ours:?}, statsmodels {theirs:?}"
                        );
                    };
                    // Lower is better: ours may be lower (a better optimum), never higher.
                    let d = (ours - theirs) / theirs.abs();
                    assert!(d < 1e-6, "{name} {criterion}[{p}][{q}]: {ours} vs {theirs}");
                    worst_gain = worst_gain.min(d);
                    worst_loss = worst_loss.max(d);
                }
            }
        }
        let order = |v: &Value| {
            (
                v[0].as_u64().unwrap() as usize,
                v[1].as_u64().unwrap() as usize,
            )
        };
        assert_eq!(
            (got.best.aic.p, got.best.aic.q),
            order(&want["aicMinOrder"]),
            "{name} AIC"
        );
        assert_eq!(
            (got.best.bic.p, got.best.bic.q),
            order(&want["bicMinOrder"]),
            "{name} BIC"
        );
        println!(
            "{name}: best AIC {:?} BIC {:?}; cells within [{worst_gain:.1e}, {worst_loss:.1e}] of statsmodels; {seconds:.2}s ({:.1}s)",
            got.best.aic, got.best.bic, want["seconds"].as_f64().unwrap()
        );
    }
}

/// `include_mean` by MLE against statsmodels `ARIMA(trend='c')` (tests/data/make_arma_mean.py):
/// the mean is the maximum-likelihood (GLS) one, not the sample mean. On the near-unit-root MA(1)
/// the two differ by several standard errors, and the sample mean's fit has a lower likelihood.
#[test]
fn mle_with_a_mean_matches_statsmodels_trend_c() {
    println!("series              (p,q)  mean (ours - theirs)/se  max |coef diff|  logL ours - theirs   se rel   mean se rel");
    for name in ["mean_near_unit_ma1", "mean_arma11"] {
        let g = load(name);
        let x = floats(&g["x"]);
        for want in g["fits"].as_array().unwrap() {
            let (p, q) = (
                want["p"].as_u64().unwrap() as usize,
                want["q"].as_u64().unwrap() as usize,
            );
            let spec = ArmaSpec {
                include_mean: true,
                ..ArmaSpec::new(p, q)
            };
            let fit = arma::fit(&x, &spec).unwrap();
            assert!(fit.converged, "{name} ({p},{q}): {:?}", fit.message);
            let mean = fit.mean.unwrap();
            let mean_se = fit.mean_std_error.expect("the mean's standard error");
            let want_mean = want["mean"].as_f64().unwrap();
            let want_mean_se = want["meanStdErrorHessian"].as_f64().unwrap();
            let e_mean = (mean - want_mean) / want_mean_se;
            let coef = [fit.ar.clone(), fit.ma.clone()].concat();
            let want_coef = [floats(&want["ar"]), floats(&want["ma"])].concat();
            let e_coef = coef
                .iter()
                .zip(&want_coef)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            let ll_theirs = want["logLikelihood"].as_f64().unwrap();
            let gain = fit.log_likelihood - ll_theirs;
            let se = fit.std_errors.clone().expect("standard errors");
            let e_se = worst(&se, &floats(&want["stdErrorsHessian"]));
            let e_mean_se = relative(mean_se, want_mean_se);
            println!(
                "{name:<19} ({p},{q})  {e_mean:+.1e}                 {e_coef:.1e}          {gain:+.1e}            {e_se:.1e}  {e_mean_se:.1e}"
            );
            // statsmodels stops a little short of the optimum near θ = −1 (logL 3.7e-4 below
            // ours, its mean 0.03 standard errors off); its `loglike` at our estimate equals
            // ours to 3e-10.
            assert!(
                e_mean.abs() < 0.05,
                "{name} ({p},{q}): mean {mean} vs statsmodels' {want_mean} (se {want_mean_se})"
            );
            assert!(e_coef < 1e-4, "{name} ({p},{q}): {coef:?} vs {want_coef:?}");
            assert!(
                gain > -1e-9 * ll_theirs.abs() && gain < 1e-3,
                "{name} ({p},{q}): logL {} vs statsmodels' {ll_theirs}",
                fit.log_likelihood
            );
            assert!(
                e_se < 0.01 && e_mean_se < 0.01,
                "{name} ({p},{q}): {se:?} {mean_se}"
            );
            let k = (p + q + 2) as f64;
            assert!((fit.aic - (-2.0 * fit.log_likelihood + 2.0 * k)).abs() < 1e-9 * fit.aic.abs());
        }
    }
}

/// An AR(1) on a random walk (tests/data/make_arma_mean.py): φ̂ = 0.99998, so close to the unit
/// root that a Hessian step of 1e-4 in φ left the stationary region and the standard errors were
/// lost. The reference is the closed-form AR(1) likelihood's optimum and analytic Hessian
/// (statsmodels stops short of that optimum here; its logL is below ours).
#[test]
fn standard_errors_at_a_near_unit_root_match_the_analytic_ones() {
    let g = load("boundary_ar1");
    let x = floats(&g["x"]);
    let exact = &g["exact"];
    let fit = arma::fit(&x, &ArmaSpec::new(1, 0)).unwrap();
    assert!(fit.converged, "{:?}", fit.message);
    let want_se = floats(&exact["stdErrors"]);
    // The profile is flat to rounding over 1e-10 in φ: agreement to 1e-3 standard errors.
    let phi = exact["ar"][0].as_f64().unwrap();
    assert!(
        (fit.ar[0] - phi).abs() < 1e-3 * want_se[0],
        "{} vs {phi}",
        fit.ar[0]
    );
    let ll = exact["logLikelihood"].as_f64().unwrap();
    assert!(
        relative(fit.log_likelihood, ll) < 1e-12,
        "{} vs {ll}",
        fit.log_likelihood
    );
    assert!(fit.log_likelihood > g["fits"][0]["logLikelihood"].as_f64().unwrap());
    let se = fit.std_errors.clone().unwrap_or_else(|| {
        panic!("no standard errors: {:?}", fit.std_errors_note);
    });
    let e = worst(&se, &want_se);
    println!(
        "boundary_ar1: phi {} se {se:?} vs {want_se:?} ({e:.1e})",
        fit.ar[0]
    );
    assert!(e < 1e-3, "{se:?} vs {want_se:?}");
    assert!(fit.std_errors_note.is_none());
}

/// The real records of `../shared/realdata/`, read at test time and never copied into the
/// repository; the tests that use them are skipped, saying so, when the folder is absent.
const REAL_DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/realdata");

/// The first `n` values of column `column` of a real record, or `None` (printed) when absent.
fn real_record(file: &str, column: usize, n: usize) -> Option<Vec<f64>> {
    let path = format!("{REAL_DATA}/{file}");
    let Ok(text) = std::fs::read_to_string(&path) else {
        println!("skipped: {path} is absent (the real records are not part of the repository)");
        return None;
    };
    let values = text
        .lines()
        .skip(1)
        .take(n)
        .map(|line| line.split(',').nth(column).unwrap().trim().parse().unwrap())
        .collect();
    Some(values)
}

/// ADIS16405 gyro X, the first 20 000 rows, differenced and not demeaned, by ARMA(p, q) with a
/// mean. statsmodels `ARIMA(trend='c').fit()` (run on the same rows, see SOURCES.md) stops at
/// worse optima near θ = −1 from every start tried, so its estimate is the check of the
/// likelihood (ours at its parameters equals its logL) and its logL a floor for our optimum.
/// With the sample mean in place of the ML mean gyrokit stayed 21.7 (ARMA(1, 1)) and 18.0
/// (ARMA(2, 1)) below statsmodels; it is now 1.5 and 5.0 above it.
#[test]
fn the_mean_by_mle_on_a_differenced_real_record() {
    let Some(raw) = real_record("smac_imudata_adis16405_imu1_gyro.csv", 0, 20_000) else {
        return;
    };
    let x = gyrokit::series::difference(&raw, 1).unwrap();
    // statsmodels 0.15.0: mean, φ, θ, σ², logL.
    let statsmodels: [(usize, usize, &[f64], f64); 2] = [
        (
            1,
            1,
            &[
                -6.826027783316721e-07,
                0.1749839841853433,
                -0.9988791093832466,
                0.11806293842965651,
            ],
            -6981.282190864718,
        ),
        (
            2,
            1,
            &[
                3.0827541984449265e-09,
                0.18837155185692203,
                -0.02042864129278156,
                -0.9985176206547334,
                0.11605332584929506,
            ],
            -6983.005516443726,
        ),
    ];
    for (p, q, params, ll_theirs) in statsmodels {
        let model = ArmaModel {
            ar: params[1..1 + p].to_vec(),
            ma: params[1 + p..1 + p + q].to_vec(),
            sigma2: params[1 + p + q],
        };
        let centred: Vec<f64> = x.iter().map(|v| v - params[0]).collect();
        let at_theirs = state_space::log_likelihood(&model, &centred).unwrap();
        assert!(
            relative(at_theirs, ll_theirs) < 1e-9,
            "ARMA({p},{q}): our logL at statsmodels' estimate {at_theirs} vs its {ll_theirs}"
        );
        let spec = ArmaSpec {
            include_mean: true,
            ..ArmaSpec::new(p, q)
        };
        let fit = arma::fit(&x, &spec).unwrap();
        let mean = fit.mean.unwrap();
        let se = fit.mean_std_error.unwrap();
        println!(
            "ARMA({p},{q}): logL {} (statsmodels {ll_theirs}, +{:.3}), mean {mean:e} ± {se:e}, sample mean {:e}",
            fit.log_likelihood,
            fit.log_likelihood - ll_theirs,
            gyrokit::series::mean(&x)
        );
        assert!(fit.converged, "{:?}", fit.message);
        assert!(fit.log_likelihood > ll_theirs, "ARMA({p},{q})");
        // The mean is the likelihood's maximum given (φ, θ, σ²): a step of one standard error
        // either way lowers it.
        let at = |mu: f64| {
            let shifted: Vec<f64> = x.iter().map(|v| v - mu).collect();
            state_space::log_likelihood(&fit.model(), &shifted).unwrap()
        };
        let best = at(mean);
        assert!(relative(best, fit.log_likelihood) < 1e-12);
        assert!(at(mean + se) < best && at(mean - se) < best);
    }
}

/// The grid's cell and the fit shown below it are the same model (the review of 2026-12-17:
/// ADIS16405 gyro X, 20 000 rows, AIC over p ≤ 3, q ≤ 2: the grid's ARMA(3, 2) at AIC 14007.546,
/// the fit at 14005.472, two local optima), and the standard errors of that fit are there.
#[test]
fn the_grid_cell_and_the_fit_agree_on_a_real_record() {
    use gyrokit::pipeline::{analyze, Criterion, Settings};
    let Some(x) = real_record("smac_imudata_adis16405_imu1_gyro.csv", 0, 20_000) else {
        return;
    };
    let settings = Settings {
        rate: 100.0,
        criterion: Criterion::Aic,
        fit_samples: 20_000,
        ..Settings::default()
    };
    let report = analyze(&x, &settings, &mut |_, _| {}).unwrap();
    let grid = report.grid.as_ref().unwrap();
    let (p, q) = (report.fit.p, report.fit.q);
    let cell_aic = grid.aic[p][q].unwrap();
    let cell_bic = grid.bic[p][q].unwrap();
    println!(
        "ARMA({p},{q}): grid AIC {cell_aic}, fit AIC {}; se {:?} ({:?})",
        report.fit.estimate.aic,
        report.fit.estimate.std_errors,
        report.fit.estimate.std_errors_note
    );
    assert_eq!((p, q), (3, 2));
    assert_eq!(report.fit.estimate.aic, cell_aic);
    assert_eq!(report.fit.estimate.bic, cell_bic);
    assert!(
        cell_aic < 14006.0,
        "the better of the two optima: {cell_aic}"
    );
    assert!(report.fit.estimate.std_errors.is_some());
}
