//! Fits on simulated series recover their coefficients: the MLE's 95 % intervals (±1.96 standard
//! errors) cover the truth at about the nominal rate over many seeds.
#![cfg(not(target_arch = "wasm32"))]

use gyrokit::arma::{self, simulate::simulate_arma, ArmaModel, ArmaSpec};

fn coverage(model: &ArmaModel, n: usize, seeds: u64) -> (usize, usize) {
    let spec = ArmaSpec::new(model.ar.len(), model.ma.len());
    let truth: Vec<f64> = [model.ar.clone(), model.ma.clone(), vec![model.sigma2]].concat();
    let (mut covered, mut total) = (0, 0);
    for seed in 0..seeds {
        let x = simulate_arma(model, n, 1000 + seed).unwrap();
        let fit = arma::fit(&x, &spec).unwrap();
        assert!(fit.converged, "seed {seed}: {:?}", fit.message);
        let estimate: Vec<f64> = [fit.ar.clone(), fit.ma.clone(), vec![fit.sigma2]].concat();
        let se = fit.std_errors.expect("standard errors");
        for ((e, s), t) in estimate.iter().zip(&se).zip(&truth) {
            total += 1;
            covered += usize::from((e - t).abs() <= 1.96 * s);
        }
    }
    (covered, total)
}

#[test]
fn mle_intervals_cover_the_truth_at_the_nominal_rate() {
    for (name, model) in [
        (
            "ARMA(1,1)",
            ArmaModel {
                ar: vec![0.5],
                ma: vec![0.3],
                sigma2: 1.0,
            },
        ),
        (
            "AR(2)",
            ArmaModel {
                ar: vec![0.6, -0.3],
                ma: vec![],
                sigma2: 2.0,
            },
        ),
        (
            "MA(1) near -1",
            ArmaModel {
                ar: vec![],
                ma: vec![-0.9],
                sigma2: 1.0,
            },
        ),
    ] {
        let (covered, total) = coverage(&model, 1000, 60);
        let rate = covered as f64 / total as f64;
        println!(
            "{name}: 95 % intervals covered the truth {covered}/{total} = {:.1} %",
            100.0 * rate
        );
        // Binomial(180, 0.95) lies in [0.90, 0.99] with probability > 0.99.
        assert!((0.90..=0.99).contains(&rate), "{name}: coverage {rate}");
    }
}
