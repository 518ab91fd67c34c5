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
