//! The Kalman filters: the corrected coloured-noise filter is the optimal filter (it equals the
//! exact state-space filter), and the filters behave as filters.
#![cfg(not(target_arch = "wasm32"))]

mod common;

use gyrokit::arma::{simulate::simulate_arma, ArmaModel};
use gyrokit::kalman::{self, filter, paper_measurement_noise, Method};
use gyrokit::random::Rng;
use gyrokit::series::describe;

fn measured(model: &ArmaModel, n: usize, r: f64, seed: u64) -> (Vec<f64>, Vec<f64>) {
    let x = simulate_arma(model, n, seed).unwrap();
    let mut rng = Rng::new(seed + 1);
    let z = x.iter().map(|v| v + r.sqrt() * rng.normal()).collect();
    (x, z)
}

/// The paper's eq. (4) in our sign convention, with its Table 1 variance as σ².
fn paper() -> ArmaModel {
    ArmaModel {
        ar: vec![-0.5671, -0.2613, -0.0697],
        ma: vec![-0.9963],
        sigma2: 5.812,
    }
}

/// Mean square error of an estimate against the truth.
fn mse(estimate: &[f64], truth: &[f64]) -> f64 {
    estimate
        .iter()
        .zip(truth)
        .map(|(a, b)| (a - b).powi(2))
        .sum::<f64>()
        / truth.len() as f64
}

fn max_relative(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs() / scale)
        .fold(0.0, f64::max)
}

#[test]
fn colored_equals_exact_for_ma1_noise() {
    let models = [
        ("paper ARMA(3,1)", paper()),
        (
            "ARMA(1,1)",
            ArmaModel {
                ar: vec![0.7],
                ma: vec![0.4],
                sigma2: 1.0,
            },
        ),
        (
            "ARMA(2,1)",
            ArmaModel {
                ar: vec![0.5, -0.3],
                ma: vec![-0.6],
                sigma2: 2.0,
            },
        ),
    ];
    for (name, model) in &models {
        for r in [0.1, 1.0, 10.0] {
            let (_, z) = measured(model, 5000, r, 3);
            let colored = filter(&z, model, Method::Colored, r).unwrap();
            let exact = filter(&z, model, Method::Exact, r).unwrap();
            let e = max_relative(&colored.estimate, &exact.estimate);
            let v = max_relative(&colored.variance, &exact.variance);
            let s = max_relative(&colored.innovation_variance, &exact.innovation_variance);
            println!(
                "{name}, R = {r}: estimate {e:.1e}, variance {v:.1e}, innovation variance {s:.1e}"
            );
            assert!(
                e < 1e-9 && v < 1e-9 && s < 1e-9,
                "{name} R={r}: {e:e} {v:e} {s:e}"
            );
        }
    }
}

#[test]
fn filters_reduce_the_error_and_the_optimal_one_most() {
    let model = paper();
    let r = 4.0;
    let (x, z) = measured(&model, 20_000, r, 11);
    let mse = |est: &[f64]| mse(est, &x);
    let raw = mse(&z);
    let classic = mse(&filter(&z, &model, Method::Classic, r).unwrap().estimate);
    let exact = filter(&z, &model, Method::Exact, r).unwrap();
    let optimal = mse(&exact.estimate);
    println!("MSE: raw {raw:.3}, classic {classic:.3}, exact {optimal:.3}");
    assert!(optimal < classic && classic < raw);
    // The exact filter's own error variance is what it achieves (the Riccati bound), within 3 %.
    let claimed = exact.variance[x.len() - 1];
    assert!(
        (optimal / claimed - 1.0).abs() < 0.03,
        "{optimal} vs {claimed}"
    );
    assert!(exact.log_likelihood.unwrap().is_finite());
}

#[test]
fn bad_inputs_are_refused() {
    let ma2 = ArmaModel {
        ar: vec![0.5],
        ma: vec![0.3, 0.2],
        sigma2: 1.0,
    };
    let z = [0.1, 0.2, 0.3];
    let e = filter(&z, &ma2, Method::Colored, 1.0).unwrap_err();
    assert!(e.to_string().contains("MA(1)"), "{e}");
    assert!(filter(&z, &ma2, Method::Exact, 1.0).is_ok());
    assert!(filter(&z, &ma2, Method::Exact, 0.0)
        .unwrap_err()
        .to_string()
        .contains("positive"));
    let unit = ArmaModel {
        ar: vec![1.0],
        ma: vec![],
        sigma2: 1.0,
    };
    assert!(filter(&z, &unit, Method::Classic, 1.0).is_err());
    assert!((paper_measurement_noise(&[1.0, -3.0], 0.1) - 0.05).abs() < 1e-15);
}

#[test]
fn exact_filter_and_smoother_match_statsmodels_sarimax() {
    use gyrokit::kalman::smooth;
    for name in ["paper_arma31_r2", "arma22_r05"] {
        let g = common::load("kalman", name);
        let z = common::floats(&g["z"]);
        let model = ArmaModel {
            ar: common::floats(&g["model"]["ar"]),
            ma: common::floats(&g["model"]["ma"]),
            sigma2: g["model"]["sigma2"].as_f64().unwrap(),
        };
        let r = g["r"].as_f64().unwrap();
        let f = filter(&z, &model, Method::Exact, r).unwrap();
        let s = smooth(&z, &model, r).unwrap();
        let checks = [
            (
                "filtered state",
                max_relative(&f.estimate, &common::floats(&g["filteredState"])),
            ),
            (
                "filtered variance",
                max_relative(&f.variance, &common::floats(&g["filteredVariance"])),
            ),
            (
                "innovations",
                max_relative(&f.innovations, &common::floats(&g["innovations"])),
            ),
            (
                "innovation variance",
                max_relative(
                    &f.innovation_variance,
                    &common::floats(&g["innovationVariance"]),
                ),
            ),
            (
                "smoothed state",
                max_relative(&s.estimate, &common::floats(&g["smoothedState"])),
            ),
            (
                "smoothed variance",
                max_relative(&s.variance, &common::floats(&g["smoothedVariance"])),
            ),
        ];
        let ll = f.log_likelihood.unwrap();
        let ll_e = (ll - g["logLikelihood"].as_f64().unwrap()).abs() / ll.abs();
        println!(
            "{name}: {} logL {ll_e:.1e}",
            checks
                .iter()
                .map(|(n, e)| format!("{n} {e:.1e}"))
                .collect::<Vec<_>>()
                .join(", ")
        );
        for (what, e) in checks {
            assert!(e < 1e-9, "{name} {what}: {e:e}");
        }
        assert!(ll_e < 1e-10, "{name} logL {ll_e:e}");
    }
}

#[test]
fn adaptive_q_stays_psd_where_the_plain_update_would_not() {
    let model = paper();
    // Told R = 25 while the true noise variance is 0.01, the filter sees innovations far smaller
    // than it expects (e² ≪ S): each Sage-Husa term K(e² - S)Kᵀ pulls Q̂ down along K, away from
    // e₁, and the plain estimate loses definiteness.
    let (_, z) = measured(&model, 4000, 0.01, 5);
    let out = filter(&z, &model, Method::Adaptive { rho: 0.5 }, 25.0).unwrap();
    let clipped = out.q_clipped.unwrap();
    println!(
        "adaptive: Q̂ clipped to PSD at {clipped} of {} steps, P(k|k-1) at {:?}",
        z.len(),
        out.p_clipped
    );
    assert!(
        clipped > 0,
        "the series should drive the plain update indefinite"
    );
    assert!(out.estimate.iter().all(|v| v.is_finite()));
    assert!(out.variance.iter().all(|&v| v >= -1e-9 && v.is_finite()));
    assert!(filter(&z, &model, Method::Adaptive { rho: -1.0 }, 25.0).is_err());
    // Told eq. (27)'s R on a record whose true noise is 25, with ρ = 0.1, it diverges (the
    // innovations feed Q̂, Q̂ feeds M̂, M̂ feeds the prediction), and says so.
    let (_, noisy) = measured(&model, 4000, 25.0, 5);
    let r = paper_measurement_noise(&noisy, 0.1);
    let Err(e) = filter(&noisy, &model, Method::Adaptive { rho: 0.1 }, r) else {
        panic!("expected the adaptive filter to diverge");
    };
    let e = e.to_string();
    assert!(
        e.contains("diverged at step") && e.contains("eq. (27)"),
        "{e}"
    );
}

#[test]
fn adaptive_lowers_the_output_variance_the_paper_reports() {
    // The paper's Table 1 metric (output variance) and the error against the truth, side by side.
    let model = paper();
    let (x, z) = measured(&model, 20_000, 1.0, 21);
    let r = paper_measurement_noise(&z, 0.1);
    let var = |v: &[f64]| describe(v).unwrap().variance;
    let mse = |est: &[f64]| mse(est, &x);
    let colored = filter(&z, &model, Method::Colored, r).unwrap().estimate;
    let adaptive = filter(&z, &model, Method::Adaptive { rho: 0.9 }, r)
        .unwrap()
        .estimate;
    println!(
        "variance: signal {:.3}, colored {:.3}, adaptive {:.3}; MSE vs truth: colored {:.3}, adaptive {:.3}",
        var(&z), var(&colored), var(&adaptive), mse(&colored), mse(&adaptive)
    );
    assert!(var(&adaptive) < var(&colored));
}

#[test]
fn exact_filter_reaches_the_riccati_bound() {
    use gyrokit::kalman::riccati_bound;
    let model = paper();
    for r in [0.5, 4.0] {
        let bound = riccati_bound(&model, r).unwrap();
        let (x, z) = measured(&model, 100_000, r, 31);
        let out = filter(&z, &model, Method::Exact, r).unwrap();
        let mse = mse(&out.estimate, &x);
        println!(
            "R = {r}: exact filter MSE {mse:.4}, Riccati bound {bound:.4}, ratio {:.4}",
            mse / bound
        );
        assert!((mse / bound - 1.0).abs() < 0.02, "R={r}: {mse} vs {bound}");
        assert!((out.variance[x.len() - 1] - bound).abs() < 1e-9 * bound);
    }
}

#[test]
fn the_fixed_size_path_equals_the_dense_oracle() {
    // Several models and dimensions (companion p = 1…4, exact dimension up to 4), both noise
    // levels, every method; the fast path freezes the covariance once it repeats, the oracle
    // never does, and the adaptive one repairs PSD by Cholesky first.
    let models = [
        paper(),
        ArmaModel {
            ar: vec![0.6],
            ma: vec![0.3],
            sigma2: 1.0,
        },
        ArmaModel {
            ar: vec![0.5, -0.3],
            ma: vec![],
            sigma2: 2.0,
        },
        ArmaModel {
            ar: vec![0.4, 0.2, -0.1, 0.05],
            ma: vec![-0.5],
            sigma2: 0.7,
        },
        ArmaModel {
            ar: vec![0.3, 0.2],
            ma: vec![0.4, 0.2, -0.3],
            sigma2: 1.5,
        },
    ];
    let mut worst: f64 = 0.0;
    for (i, model) in models.iter().enumerate() {
        for r in [0.1, 3.0] {
            let (z, _) = measured(model, 5000, r, 40 + i as u64);
            let mut methods = vec![Method::Exact, Method::Classic];
            if model.ma.len() <= 1 {
                methods.extend([Method::Colored, Method::Adaptive { rho: 0.5 }]);
            }
            for method in methods {
                let fast = filter(&z, model, method, r).unwrap();
                let dense = kalman::filter_dense(&z, model, method, r).unwrap();
                assert_eq!(
                    (fast.q_clipped, fast.p_clipped),
                    (dense.q_clipped, dense.p_clipped),
                    "model {i} {method:?}"
                );
                for (a, b) in [
                    (&fast.estimate, &dense.estimate),
                    (&fast.variance, &dense.variance),
                    (&fast.innovation_variance, &dense.innovation_variance),
                ] {
                    let e = max_relative(a, b);
                    worst = worst.max(e);
                    assert!(e < 1e-10, "model {i} {method:?} r={r}: {e:e}");
                }
                if let (Some(a), Some(b)) = (fast.log_likelihood, dense.log_likelihood) {
                    assert!((a - b).abs() < 1e-9 * b.abs(), "model {i}: llf {a} vs {b}");
                }
            }
        }
    }
    println!("fixed-size path against the dense oracle: worst relative difference {worst:.1e}");
}
