//! The Kalman filters: the corrected coloured-noise filter is the optimal filter (it equals the
//! exact state-space filter), and the filters behave as filters.
#![cfg(not(target_arch = "wasm32"))]

mod common;

use gyrokit::arma::{simulate::simulate_arma, ArmaModel};
use gyrokit::kalman::{
    self, filter, paper_measurement_noise, FilterOptions, Guard, MeasurementNoise, Method, Path,
};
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

/// The largest |a - b| relative to the largest |b|; infinite when the lengths differ or any
/// value is not finite (f64::max would drop a NaN silently).
fn max_relative(a: &[f64], b: &[f64]) -> f64 {
    if a.len() != b.len() || !a.iter().chain(b).all(|v| v.is_finite()) {
        return f64::INFINITY;
    }
    let scale = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs() / scale)
        .fold(0.0, f64::max)
}

/// A stationary, invertible ARMA(p, q) with distinct, non-trivial coefficients for each order.
fn model_of(p: usize, q: usize) -> ArmaModel {
    let ar_all = [0.5, -0.3, 0.2, -0.1];
    let ma_all = [-0.6, 0.3, -0.2];
    ArmaModel {
        ar: ar_all[..p].to_vec(),
        ma: ma_all[..q].to_vec(),
        sigma2: 1.3,
    }
}

#[test]
fn colored_equals_exact_for_every_order() {
    // p = 0…4, q = 0…3 (the MA(q) generalisation), plus the paper's ARMA(3,1), at two noise
    // levels; both paths.
    let mut cases: Vec<(String, ArmaModel)> = Vec::new();
    for p in 0..=4 {
        for q in 0..=3 {
            cases.push((format!("ARMA({p},{q})"), model_of(p, q)));
        }
    }
    cases.push(("paper ARMA(3,1)".into(), paper()));
    let mut worst: f64 = 0.0;
    for (name, model) in &cases {
        for r in [0.1, 10.0] {
            let (_, z) = measured(model, 3000, r, 3);
            let exact = filter(&z, model, Method::Exact, r).unwrap();
            for path in [Path::Fast, Path::Dense] {
                let colored =
                    kalman::filter_with(&z, model, Method::Colored, &given(r, path)).unwrap();
                let e = max_relative(&colored.estimate, &exact.estimate);
                let v = max_relative(&colored.variance, &exact.variance);
                let s = max_relative(&colored.innovation_variance, &exact.innovation_variance);
                let i = max_relative(&colored.innovations, &exact.innovations);
                let m = e.max(v).max(s).max(i);
                worst = worst.max(m);
                if path == Path::Fast {
                    println!("{name}, R = {r}: max relative |colored - exact| {m:.1e}");
                }
                assert!(m < 1e-9, "{name} R={r} {path:?}: {e:e} {v:e} {s:e} {i:e}");
            }
        }
    }
    println!("colored against exact, worst over all orders: {worst:.1e}");
}

/// Options with R given and the path chosen.
fn given(r: f64, path: Path) -> FilterOptions {
    FilterOptions {
        r: MeasurementNoise::Given(r),
        path,
        ..FilterOptions::default()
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
    assert!(filter(&z, &ma2, Method::Colored, 1.0).is_ok());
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
    // Told eq. (27)'s R on a record whose true noise is 25, with ρ = 0.1, the paper's rules
    // diverge (the innovations feed Q̂, Q̂ feeds M̂, M̂ feeds the prediction), and say so in one
    // line that names the setting that makes it run; the guarded default runs.
    let (_, noisy) = measured(&model, 4000, 25.0, 5);
    let r = paper_measurement_noise(&noisy, 0.1);
    let paper_rules = FilterOptions {
        r: MeasurementNoise::Given(r),
        guard: Guard::Paper,
        ..FilterOptions::default()
    };
    let Err(e) = kalman::filter_with(&noisy, &model, Method::Adaptive { rho: 0.1 }, &paper_rules)
    else {
        panic!("expected the paper's adaptive filter to diverge");
    };
    let e = e.to_string();
    assert!(
        e.contains("diverged at step") && e.contains("guard 'floor'") && !e.contains('\n'),
        "{e}"
    );
    let guarded = filter(&noisy, &model, Method::Adaptive { rho: 0.1 }, r).unwrap();
    assert!(guarded.estimate.iter().all(|v| v.is_finite()));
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
    // Every order p = 0…4, q = 0…3 and the paper's model, two noise levels, every method (the
    // adaptive one under both guards), on measurements z = x + v (the truth x plus the noise
    // whose variance the filters are told). The fast path freezes the covariance once it
    // repeats, the oracle never does, and the adaptive one repairs PSD by Cholesky first.
    let mut models = vec![paper()];
    for p in 0..=4 {
        for q in 0..=3 {
            models.push(model_of(p, q));
        }
    }
    let mut worst: f64 = 0.0;
    let mut repairs = [0usize; 4];
    for (i, model) in models.iter().enumerate() {
        for r in [0.1, 3.0] {
            let (_, z) = measured(model, 4000, r, 40 + i as u64);
            for (method, guard) in [
                (Method::Exact, Guard::Floor),
                (Method::Classic, Guard::Floor),
                (Method::Colored, Guard::Floor),
                (Method::Adaptive { rho: 0.5 }, Guard::Floor),
                (Method::Adaptive { rho: 0.5 }, Guard::Paper),
            ] {
                let options = |path| FilterOptions {
                    guard,
                    ..given(r, path)
                };
                let fast = kalman::filter_with(&z, model, method, &options(Path::Fast));
                let dense = kalman::filter_with(&z, model, method, &options(Path::Dense));
                let (fast, dense) = match (fast, dense) {
                    (Ok(f), Ok(d)) => (f, d),
                    (Err(f), Err(d)) => {
                        assert_eq!(f, d, "model {i} {method:?} {guard:?}: different refusals");
                        continue;
                    }
                    (f, d) => panic!("model {i} {method:?} {guard:?}: {f:?} vs {d:?}"),
                };
                let counts =
                    |o: &kalman::FilterOutput| (o.q_clipped, o.p_clipped, o.p_floored, o.s_floored);
                assert_eq!(
                    counts(&fast),
                    counts(&dense),
                    "model {i} {method:?} {guard:?}"
                );
                if let (Some(q), Some(p), Some(f), Some(s)) = counts(&fast) {
                    for (total, n) in repairs.iter_mut().zip([q, p, f, s]) {
                        *total += n;
                    }
                }
                for (a, b) in [
                    (&fast.estimate, &dense.estimate),
                    (&fast.innovations, &dense.innovations),
                    (&fast.variance, &dense.variance),
                    (&fast.innovation_variance, &dense.innovation_variance),
                ] {
                    assert_eq!(a.len(), b.len());
                    let e = max_relative(a, b);
                    worst = worst.max(e);
                    assert!(e < 1e-10, "model {i} {method:?} {guard:?} r={r}: {e:e}");
                }
                if let (Some(a), Some(b)) = (fast.log_likelihood, dense.log_likelihood) {
                    assert!((a - b).abs() < 1e-9 * b.abs(), "model {i}: llf {a} vs {b}");
                }
            }
        }
    }
    println!(
        "fixed-size path against the dense oracle: worst relative difference {worst:.1e}; \
         adaptive repairs exercised (Q̂ clipped, P clipped, P floored, S floored): {repairs:?}"
    );
    // The comparison must have exercised the adaptive filter's Q̂ clipping and both floors.
    assert!(
        repairs[0] > 0 && repairs[2] > 0 && repairs[3] > 0,
        "{repairs:?}"
    );
}

#[test]
fn r_by_maximum_likelihood_matches_statsmodels_sarimax() {
    // SARIMAX(order=(p,0,q), measurement_error=True): joint cases estimate φ, θ, σ², R; held
    // cases fix φ, θ at the drawing model (fit_constrained) and estimate σ², R.
    for name in [
        "r_mle_ar1_joint",
        "r_mle_ar2_joint",
        "r_mle_arma21_joint",
        "r_mle_arma11_held",
        "r_mle_ma2_held",
    ] {
        let g = common::load("kalman", name);
        let z = common::floats(&g["z"]);
        let joint = g["joint"].as_bool().unwrap();
        let drawn = ArmaModel {
            ar: common::floats(&g["drawn"]["ar"]),
            ma: common::floats(&g["drawn"]["ma"]),
            sigma2: g["drawn"]["sigma2"].as_f64().unwrap(),
        };
        let want = &g["estimate"];
        let fit = kalman::estimate_r(&z, &drawn, joint).unwrap();
        assert!(fit.converged, "{name}: {:?}", fit.message);
        let ll_want = g["logLikelihood"].as_f64().unwrap();
        let ll_e = (fit.log_likelihood - ll_want).abs() / ll_want.abs();
        let r_want = want["r"].as_f64().unwrap();
        let r_e = (fit.r - r_want).abs() / r_want;
        let s_want = want["sigma2"].as_f64().unwrap();
        let s_e = (fit.model.sigma2 - s_want).abs() / s_want;
        let coef_e = fit
            .model
            .ar
            .iter()
            .chain(&fit.model.ma)
            .zip(
                common::floats(&want["ar"])
                    .iter()
                    .chain(&common::floats(&want["ma"])),
            )
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        println!(
            "{name}: R {:.6} vs {r_want:.6} (rel {r_e:.1e}), σ² rel {s_e:.1e}, coefficients {coef_e:.1e}, logL rel {ll_e:.1e}",
            fit.r
        );
        assert!(
            ll_e < 1e-6,
            "{name}: logL {} vs {ll_want}",
            fit.log_likelihood
        );
        assert!(r_e < 1e-3, "{name}: R {} vs {r_want}", fit.r);
        assert!(
            s_e < 1e-3 && coef_e < 1e-3,
            "{name}: σ² {s_e:e}, coefficients {coef_e:e}"
        );
        // The filter says which R it used and where it came from.
        let out = kalman::filter_with(
            &z,
            &drawn,
            Method::Exact,
            &FilterOptions {
                r: MeasurementNoise::Mle { joint },
                ..FilterOptions::default()
            },
        )
        .unwrap();
        assert_eq!(out.r, fit.r);
        assert_eq!(
            out.r_source,
            if joint {
                kalman::RSource::MleJoint
            } else {
                kalman::RSource::Mle
            }
        );
        assert!((out.log_likelihood.unwrap() - fit.log_likelihood).abs() < 1e-9 * ll_want.abs());
    }
}

#[test]
fn joint_r_is_refused_where_it_is_not_identified() {
    // ARMA(p, q) plus white noise is an ARMA(p, max(p, q)): for p ≤ q, R is not identified.
    let model = ArmaModel {
        ar: vec![],
        ma: vec![-0.5],
        sigma2: 1.0,
    };
    let (_, z) = measured(&model, 500, 0.5, 9);
    let e = kalman::estimate_r(&z, &model, true)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("not identified") && e.contains("joint = false"),
        "{e}"
    );
    assert!(kalman::estimate_r(&z, &model, false).unwrap().converged);
}

#[test]
fn the_paper_rules_diverge_where_the_guard_runs() {
    // A simulated ARMA(1,1) near the first difference of white rate noise (θ ≈ -1), eq. (27)'s R
    // and ρ = 0.5: the page's defaults. The paper's rules clip the predicted variance to zero,
    // S = R, and the innovation feedback exceeds 1; the guarded filter completes.
    let model = ArmaModel {
        ar: vec![0.18],
        ma: vec![-0.999],
        sigma2: 0.118,
    };
    let (_, z) = measured(&model, 20_000, 0.002, 17);
    let r = paper_measurement_noise(&z, 0.1);
    let paper = kalman::filter_with(
        &z,
        &model,
        Method::Adaptive { rho: 0.5 },
        &FilterOptions {
            r: MeasurementNoise::Given(r),
            guard: Guard::Paper,
            ..FilterOptions::default()
        },
    );
    let guarded = filter(&z, &model, Method::Adaptive { rho: 0.5 }, r).unwrap();
    println!(
        "paper rules: {:?}; guarded: P floored {:?}, S floored {:?}, loop shrunk {:?}",
        paper.as_ref().map(|_| "ran").map_err(|e| e.to_string()),
        guarded.p_floored,
        guarded.s_floored,
        guarded.loop_shrunk
    );
    let e = paper.unwrap_err().to_string();
    assert!(
        e.contains("diverged at step") && e.contains("guard 'floor'"),
        "{e}"
    );
    assert!(!e.contains('\n'), "one line: {e}");
    assert!(guarded.estimate.iter().all(|v| v.is_finite()));
}

/// The guarded adaptive filter is no integrator (review finding 1): on the page's defaults'
/// model (ARMA(1,1), φ = 0.18, θ = −0.999) its loop was bounded at a fixed 0.9999, so it settled
/// next to 1 and amplified any slow content: a constant input of 5 gave estimates down to −993,
/// an offset of 0.05 on 3000 ADIS16405 X samples a mean of −27.6. With the bound tied to the
/// optimal filter's loop the estimates of a constant stay within its size (−1.7 … 2.2), and an
/// offset of 0.05 moved the output's mean by −0.36 (the exact filter's by 0.044): a DC gain of
/// about −7, not −555, but still slow content amplified with its sign flipped. With the loop's
/// DC gain held in [0, 1] (where every optimal filter's lies) the offset moves it by 5e-6, and
/// the estimates of a constant 5 lie in 0 … 2.2.
#[test]
fn the_guarded_adaptive_filter_is_no_integrator() {
    let model = ArmaModel {
        ar: vec![0.18],
        ma: vec![-0.999],
        sigma2: 0.118,
    };
    let adaptive = Method::Adaptive { rho: 0.5 };
    let constant = vec![5.0; 500];
    let r = paper_measurement_noise(&constant, 0.1);
    let out = filter(&constant, &model, adaptive, r).unwrap();
    let (low, high) = (out.estimate.iter())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
            (l.min(v), h.max(v))
        });
    println!("constant 5: adaptive estimates {low} … {high}");
    assert!(low > -5.0 && high < 5.0, "{low} … {high}");
    let (_, z) = measured(&model, 20_000, 0.002, 17);
    let r = paper_measurement_noise(&z, 0.1);
    let shifted: Vec<f64> = z.iter().map(|v| v + 0.05).collect();
    let mean = |m: Method, z: &[f64]| {
        describe(&filter(z, &model, m, r).unwrap().estimate)
            .unwrap()
            .mean
    };
    let moved = mean(adaptive, &shifted) - mean(adaptive, &z);
    let exact = mean(Method::Exact, &shifted) - mean(Method::Exact, &z);
    println!("offset 0.05 moves the mean by {moved} (adaptive), {exact} (exact)");
    assert!(moved.abs() < 0.5 && exact.abs() < 0.06, "{moved}, {exact}");
    assert!(
        (-0.05..=1.05).contains(&(moved / 0.05)),
        "DC gain {}",
        moved / 0.05
    );
    let out = filter(&z, &model, adaptive, r).unwrap();
    let loop_gain = out.dc_gain.unwrap();
    println!("loop DC gain {loop_gain}, held at {:?} steps", out.dc_held);
    assert!((-1e-6..=1.0).contains(&loop_gain), "{loop_gain}");
    assert!(out.dc_held.unwrap() > 10_000, "{:?}", out.dc_held);
}

/// The paper's rules keep their loop: the DC bound is the floor guard's alone, and the loop's
/// DC gain is reported under either guard (on ARMA(1,1) φ = 0.9, θ = 0.5, where the paper's
/// rules run, 0.80 under the floor guard, whose loop bound acts, and 0.83 under the paper's
/// rules: θ > 0 raises the DC gain, and the DC bound never acts).
#[test]
fn the_dc_bound_is_the_floor_guards_alone() {
    let model = ArmaModel {
        ar: vec![0.9],
        ma: vec![0.5],
        sigma2: 1.0,
    };
    let (_, z) = measured(&model, 5000, 1.0, 23);
    let run = |guard| {
        let options = FilterOptions {
            r: MeasurementNoise::Given(1.0),
            guard,
            ..FilterOptions::default()
        };
        kalman::filter_with(&z, &model, Method::Adaptive { rho: 0.5 }, &options).unwrap()
    };
    let (floor, paper) = (run(Guard::Floor), run(Guard::Paper));
    println!(
        "DC gain floor {:?} (held {:?}), paper {:?} (held {:?})",
        floor.dc_gain, floor.dc_held, paper.dc_gain, paper.dc_held
    );
    assert_eq!(paper.dc_held, Some(0));
    assert_eq!(floor.dc_held, Some(0));
    let (f, p) = (floor.dc_gain.unwrap(), paper.dc_gain.unwrap());
    assert!(
        (0.0..=1.0).contains(&f) && (0.0..=1.0).contains(&p),
        "{f}, {p}"
    );
    assert_eq!(
        filter(&z, &model, Method::Exact, 1.0).unwrap().dc_gain,
        None
    );
}

/// The smoother refuses a non-finite result as the filter does, and no divergence advises R by
/// maximum likelihood where the variances overflowed (review finding 5: σ² = 1e300 gave 2999
/// NaN of 3000 smoothed values without an error, and `colored` advised `r: 'mle'`).
#[test]
fn overflowing_variances_are_errors_that_say_rescale() {
    let model = ArmaModel {
        ar: vec![0.18],
        ma: vec![-0.999],
        sigma2: 1e300,
    };
    let (_, z) = measured(
        &ArmaModel {
            sigma2: 0.118,
            ..model.clone()
        },
        3000,
        0.002,
        5,
    );
    let r = paper_measurement_noise(&z, 0.1);
    let e = kalman::smooth(&z, &model, r).unwrap_err().to_string();
    assert!(e.contains("not finite") && e.contains("rescale z"), "{e}");
    for method in [
        Method::Colored,
        Method::Classic,
        Method::Adaptive { rho: 0.5 },
    ] {
        if let Err(e) = filter(&z, &model, method, r) {
            let e = e.to_string();
            assert!(
                e.contains("rescale z") && !e.contains("'mle'"),
                "{method:?}: {e}"
            );
        }
    }
}

/// A z far from zero-mean carries a warning (review finding 6: with z + 1e8 eq. (27)'s R is
/// 1e14 and every filter outputs about 2e-7); a demeaned z does not.
#[test]
fn an_offset_z_carries_a_warning() {
    let (_, z) = measured(&paper(), 2000, 2.0, 3);
    let centred = gyrokit::series::demean(&z).unwrap();
    let out = filter(&centred, &paper(), Method::Exact, 2.0).unwrap();
    assert_eq!(out.warning, None);
    let shifted: Vec<f64> = centred.iter().map(|v| v + 1e8).collect();
    let options = FilterOptions::default();
    for method in [Method::Exact, Method::Colored] {
        let out = kalman::filter_with(&shifted, &paper(), method, &options).unwrap();
        let warning = out.warning.unwrap_or_default();
        assert!(
            warning.contains("no mean term") && warning.contains("into R"),
            "{warning}"
        );
    }
}
