//! Truth evaluation of the four filters on simulated records, where the true signal is known:
//! for each method, the RMSE of x̂ − x, its ratio to the optimal filter's Riccati bound, and the
//! output variance (the paper's Table 1 metric). Prints the table the README shows
//! (`cargo test --release --test kalman_truth -- --nocapture`).
#![cfg(not(target_arch = "wasm32"))]

use gyrokit::arma::{simulate::simulate_arma, ArmaModel};
use gyrokit::kalman::{filter, riccati_bound, Method};
use gyrokit::random::Rng;
use gyrokit::series::describe;

const N: usize = 20_000;

fn variance(v: &[f64]) -> f64 {
    describe(v).unwrap().variance
}

#[test]
fn truth_table() {
    let models = [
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
    ];
    println!("| model | R | method | RMSE | RMSE² / bound | output variance |");
    println!("|---|---|---|---|---|---|");
    for (name, model) in &models {
        let x = simulate_arma(model, N, 41).unwrap();
        let signal_variance = variance(&x);
        for r_fraction in [0.1, 1.0] {
            let r = r_fraction * signal_variance;
            let mut rng = Rng::new(42);
            let z: Vec<f64> = x.iter().map(|v| v + r.sqrt() * rng.normal()).collect();
            let bound = riccati_bound(model, r).unwrap();
            let mut rows = vec![("measured z", z.clone())];
            for (label, method) in [
                ("classic", Method::Classic),
                ("colored", Method::Colored),
                ("adaptive ρ=0.5", Method::Adaptive { rho: 0.5 }),
                ("adaptive ρ=0.9", Method::Adaptive { rho: 0.9 }),
                ("exact", Method::Exact),
            ] {
                match filter(&z, model, method, r) {
                    Ok(out) => rows.push((label, out.estimate)),
                    Err(e) => println!("| {name} | {r:.3} | {label} | diverged: {e} | | |"),
                }
            }
            let mut results = Vec::new();
            for (label, estimate) in &rows {
                let mse = estimate
                    .iter()
                    .zip(&x)
                    .map(|(a, b)| (a - b).powi(2))
                    .sum::<f64>()
                    / N as f64;
                println!(
                    "| {name} | {r:.3} | {label} | {:.4} | {:.3} | {:.4} |",
                    mse.sqrt(),
                    mse / bound,
                    variance(estimate)
                );
                results.push((*label, mse));
            }
            let get = |l: &str| {
                results
                    .iter()
                    .find(|(k, _)| *k == l)
                    .map(|(_, m)| *m)
                    .unwrap()
            };
            // The optimal filter is within 3 % of its bound here (within 2 % on 1e5 samples, see
            // tests/kalman.rs), and no method beats it by more than sampling noise.
            assert!((get("exact") / bound - 1.0).abs() < 0.03, "{name} R={r}");
            assert!((get("colored") / get("exact") - 1.0).abs() < 1e-9);
            for (label, mse) in &results {
                assert!(
                    *mse > 0.97 * bound,
                    "{label} beats the bound: {mse} < {bound}"
                );
            }
        }
    }
}
