//! Truth evaluation of the four filters on simulated records, where the true signal is known:
//! for each method, the RMSE of x̂ − x, its ratio to the optimal filter's Riccati bound (for the
//! true model and the true R), and the output variance (the paper's Table 1 metric). The filters
//! are told the true R (a tenth of and equal to the signal's variance) or R by maximum likelihood
//! (φ, θ held at the true model where p ≤ q, where R is not identified jointly; jointly with
//! φ, θ, σ² where p > q); the adaptive filter runs under the default guard and under the
//! paper's rules unchanged. Prints the table the README shows
//! (`cargo test --release --test kalman_truth -- --nocapture`).
#![cfg(not(target_arch = "wasm32"))]

use gyrokit::arma::{simulate::simulate_arma, ArmaModel};
use gyrokit::kalman::{
    estimate_r, filter_with, riccati_bound, FilterOptions, Guard, MeasurementNoise, Method,
};
use gyrokit::random::Rng;
use gyrokit::series::describe;

const N: usize = 20_000;

fn variance(v: &[f64]) -> f64 {
    describe(v).unwrap().variance
}

fn models() -> Vec<(&'static str, ArmaModel)> {
    vec![
        (
            "paper ARMA(3,1)",
            ArmaModel {
                ar: vec![-0.5671, -0.2613, -0.0697],
                ma: vec![-0.9963],
                sigma2: 5.812,
            },
        ),
        (
            "ARMA(1,1) φ=0.9 θ=0.5",
            ArmaModel {
                ar: vec![0.9],
                ma: vec![0.5],
                sigma2: 1.0,
            },
        ),
        (
            "MA(2) θ=(-0.7,0.2)",
            ArmaModel {
                ar: vec![],
                ma: vec![-0.7, 0.2],
                sigma2: 1.0,
            },
        ),
    ]
}

const METHODS: [(&str, Method, Guard); 7] = [
    ("classic", Method::Classic, Guard::Floor),
    ("colored", Method::Colored, Guard::Floor),
    (
        "adaptive ρ=0.5",
        Method::Adaptive { rho: 0.5 },
        Guard::Floor,
    ),
    (
        "adaptive ρ=0.9",
        Method::Adaptive { rho: 0.9 },
        Guard::Floor,
    ),
    (
        "adaptive ρ=0.5, paper's rules",
        Method::Adaptive { rho: 0.5 },
        Guard::Paper,
    ),
    (
        "adaptive ρ=0.9, paper's rules",
        Method::Adaptive { rho: 0.9 },
        Guard::Paper,
    ),
    ("exact", Method::Exact, Guard::Floor),
];

#[test]
fn truth_table() {
    println!("| model | R told (source) | method | RMSE | RMSE² / bound | output variance |");
    println!("|---|---|---|---|---|---|");
    for (name, model) in &models() {
        let x = simulate_arma(model, N, 41).unwrap();
        let signal_variance = variance(&x);
        for r_fraction in [0.1, 1.0] {
            let r_true = r_fraction * signal_variance;
            let mut rng = Rng::new(42);
            let z: Vec<f64> = x.iter().map(|v| v + r_true.sqrt() * rng.normal()).collect();
            let bound = riccati_bound(model, r_true).unwrap();
            let joint = model.ar.len() > model.ma.len();
            let fit = estimate_r(&z, model, joint).unwrap();
            assert!(fit.converged, "{name}: {:?}", fit.message);
            let choices = [
                (
                    MeasurementNoise::Given(r_true),
                    format!("{r_true:.3} (true)"),
                ),
                (
                    MeasurementNoise::Mle { joint },
                    format!(
                        "{:.3} (mle{})",
                        fit.r,
                        if joint { ", joint" } else { ", φ θ held" }
                    ),
                ),
            ];
            for (choice, told) in &choices {
                let mse = |estimate: &[f64]| {
                    estimate
                        .iter()
                        .zip(&x)
                        .map(|(a, b)| (a - b).powi(2))
                        .sum::<f64>()
                        / N as f64
                };
                let row = |label: &str, estimate: &[f64]| {
                    let m = mse(estimate);
                    println!(
                        "| {name} | {told} | {label} | {:.4} | {:.3} | {:.4} |",
                        m.sqrt(),
                        m / bound,
                        variance(estimate)
                    );
                    m
                };
                row("measured z", &z);
                let mut results = Vec::new();
                for (label, method, guard) in METHODS {
                    let options = FilterOptions {
                        r: *choice,
                        guard,
                        ..FilterOptions::default()
                    };
                    match filter_with(&z, model, method, &options) {
                        Ok(out) => results.push((label, row(label, &out.estimate))),
                        Err(e) => println!("| {name} | {told} | {label} | stopped: {e} | | |"),
                    }
                }
                let get = |l: &str| results.iter().find(|(k, _)| *k == l).map(|(_, m)| *m);
                // The optimal filter is within 3 % of its bound with the true R (within 2 % on
                // 1e5 samples, see tests/kalman.rs), colored equals it, and no method beats the
                // bound by more than sampling noise; every guarded filter runs.
                let exact = get("exact").unwrap();
                if matches!(choice, MeasurementNoise::Given(_)) {
                    assert!((exact / bound - 1.0).abs() < 0.03, "{name} R={r_true}");
                }
                assert!((get("colored").unwrap() / exact - 1.0).abs() < 1e-9);
                for (label, m) in &results {
                    assert!(*m > 0.97 * bound, "{label} beats the bound: {m} < {bound}");
                }
                for label in ["classic", "adaptive ρ=0.5", "adaptive ρ=0.9"] {
                    assert!(get(label).is_some(), "{name}: {label} did not run");
                }
            }
        }
    }
}
