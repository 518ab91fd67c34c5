//! GMWM on simulated composites and real records (issue 18, points 1–7).
//!
//! The 50-seed recovery and coverage study is `#[ignore]`d (about five minutes with the test
//! profile): `cargo test --test noise_gmwm -- --ignored --nocapture` prints the counts.

use gyrokit::allan::simulate::{simulate_gyro, GyroNoise};
use gyrokit::allan::{allan_deviation, AllanOptions};
use gyrokit::noise::simulate::{simulate, Component};
use gyrokit::noise::{
    fit_gmwm, wavelet_variance, GmwmFit, GmwmOptions, ModelChoice, TermKind, WaveletOptions,
};
use gyrokit::random::Rng;

const RATE: f64 = 100.0;
const N: usize = 1_000_000;

fn options(model: &[TermKind]) -> GmwmOptions {
    GmwmOptions {
        rate: Some(RATE),
        model: ModelChoice::Terms(model.to_vec()),
        ..GmwmOptions::default()
    }
}

fn gm(beta: f64, sigma_b2: f64) -> Component {
    let phi = (-beta).exp();
    Component::Gm {
        phi,
        sigma2: sigma_b2 * (1.0 - phi * phi),
    }
}

/// The three composites of point 7 and their models.
fn composites() -> Vec<(&'static str, Vec<Component>)> {
    vec![
        (
            "WN + GM",
            vec![Component::Wn { sigma2: 1.0 }, gm(0.01, 0.5)],
        ),
        (
            "WN + 2 GM + RW",
            vec![
                Component::Wn { sigma2: 1.0 },
                Component::Rw { gamma2: 1e-5 },
                gm(0.05, 1.0),
                gm(0.002, 0.3),
            ],
        ),
        (
            "QN + WN + RW + DR",
            vec![
                Component::Qn { q2: 2.0 },
                Component::Wn { sigma2: 1.0 },
                Component::Rw { gamma2: 3.3e-5 },
                Component::Dr { omega: 2.7e-5 },
            ],
        ),
    ]
}

/// The truth as (name, value, tolerance) per checked parameter, in the fit's term order
/// (linear terms QN, WN, RW, DR, then GMs by decreasing β, i.e. increasing τc).
fn truth_table(components: &[Component]) -> Vec<(String, f64, f64)> {
    let mut linear: Vec<(TermKind, f64)> = Vec::new();
    let mut gms: Vec<(f64, f64)> = Vec::new();
    for c in components {
        match *c {
            Component::Qn { q2 } => linear.push((TermKind::Qn, q2)),
            Component::Wn { sigma2 } => linear.push((TermKind::Wn, sigma2)),
            Component::Rw { gamma2 } => linear.push((TermKind::Rw, gamma2)),
            Component::Dr { omega } => linear.push((TermKind::Dr, omega)),
            Component::Gm { phi, sigma2 } => gms.push((phi, sigma2)),
        }
    }
    linear.sort_by_key(|t| t.0);
    gms.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut out = Vec::new();
    for (kind, v) in linear {
        out.push((kind.name().to_string(), v, 0.10));
    }
    for (k, (phi, sigma2)) in gms.iter().enumerate() {
        let tau_c = -1.0 / (RATE * phi.ln());
        out.push((
            format!("GM{k}.sigmaB"),
            (sigma2 / (1.0 - phi * phi)).sqrt(),
            0.10,
        ));
        out.push((format!("GM{k}.tauC"), tau_c, 0.20));
    }
    out
}

/// The fitted (value, low, high) per checked parameter, in the order of [`truth_table`].
fn fitted_table(fit: &GmwmFit) -> Vec<(f64, f64, f64)> {
    let mut out = Vec::new();
    for t in fit.terms.iter().filter(|t| t.kind != TermKind::Gm) {
        let pick = |v: &gyrokit::noise::TermValues| {
            v.q2.or(v.gamma2)
                .or(v.omega)
                .or(v.sigma2)
                .unwrap_or(f64::NAN)
        };
        out.push((pick(&t.value), pick(&t.low), pick(&t.high)));
    }
    for t in fit.terms.iter().filter(|t| t.kind == TermKind::Gm) {
        let get = |v: &gyrokit::noise::TermValues, tau: bool| {
            if tau { v.tau_c } else { v.sigma_b }.unwrap_or(f64::NAN)
        };
        out.push((
            get(&t.value, false),
            get(&t.low, false),
            get(&t.high, false),
        ));
        out.push((get(&t.value, true), get(&t.low, true), get(&t.high, true)));
    }
    out
}

fn model_of(components: &[Component]) -> Vec<TermKind> {
    components.iter().map(|c| c.kind()).collect()
}

/// Adds ±50σ spikes at 1 % of the samples (seeded positions and signs).
fn contaminate(y: &mut [f64], seed: u64) {
    let mut rng = Rng::new(seed ^ 0xABCD);
    for v in y.iter_mut() {
        if rng.uniform() < 0.01 {
            *v += if rng.uniform() < 0.5 { 50.0 } else { -50.0 };
        }
    }
}

/// (within bounds, covered) per parameter for one record.
fn check(components: &[Component], fit: &GmwmFit) -> Vec<(bool, bool)> {
    truth_table(components)
        .iter()
        .zip(fitted_table(fit))
        .map(|((_, truth, tol), (v, lo, hi))| {
            (
                (v / truth - 1.0).abs() <= *tol,
                lo <= *truth && *truth <= hi,
            )
        })
        .collect()
}

#[test]
fn wavelet_variance_is_half_the_allan_variance() {
    let series: Vec<Vec<f64>> = vec![
        simulate(&[Component::Wn { sigma2: 2.0 }], 20_001, 1).unwrap(),
        simulate(
            &[
                Component::Wn { sigma2: 1.0 },
                Component::Rw { gamma2: 1e-3 },
            ],
            65_536,
            2,
        )
        .unwrap(),
        simulate(&[Component::Qn { q2: 1.0 }, gm(0.01, 4.0)], 30_000, 3).unwrap(),
        simulate(
            &[
                Component::Wn { sigma2: 1e-6 },
                Component::Dr { omega: 1e-7 },
            ],
            10_000,
            4,
        )
        .unwrap()
        .iter()
        .map(|v| v + 250.0)
        .collect(),
        simulate_gyro(
            200.0,
            40_000,
            5,
            &GyroNoise {
                angle_random_walk: 0.01,
                bias_instability: 0.002,
                ..GyroNoise::default()
            },
        )
        .unwrap(),
    ];
    for (i, y) in series.iter().enumerate() {
        let rate = if i == 4 { 200.0 } else { 10.0 };
        let wv = wavelet_variance(
            y,
            &WaveletOptions {
                rate: Some(rate),
                ..WaveletOptions::default()
            },
        )
        .unwrap();
        let allan = allan_deviation(
            y,
            &AllanOptions {
                confidence: None,
                ..AllanOptions::new(rate)
            },
        )
        .unwrap();
        assert_eq!(wv.tau, allan.tau, "series {i}");
        for ((v, d), tau) in wv.wv.iter().zip(&allan.dev).zip(&wv.tau) {
            let half = 0.5 * d * d;
            assert!(
                (v - half).abs() <= 1e-10 * half,
                "series {i} τ={tau}: {v} vs {half}"
            );
        }
    }
}

#[test]
fn each_term_has_its_wavelet_variance() {
    // Long records of each process alone: measured/implied within 4 standard errors of the
    // estimate (the WV's own interval width) at every scale with ≥ 100 equivalent dof.
    let one = |c: Component, seeds: u64| {
        let mut ratio_sum = [0.0; 12];
        for seed in 0..seeds {
            let y = simulate(&[c], 1 << 20, 10 + seed).unwrap();
            let wv = wavelet_variance(
                &y,
                &WaveletOptions {
                    rate: Some(1.0),
                    ..WaveletOptions::default()
                },
            )
            .unwrap();
            for (j, r) in ratio_sum.iter_mut().enumerate() {
                *r += wv.wv[j] / c.wv(wv.m[j] as f64) / seeds as f64;
            }
        }
        for (j, r) in ratio_sum.iter().enumerate() {
            assert!((r - 1.0).abs() < 0.06, "{c:?} m={}: ratio {r}", 1 << j);
        }
    };
    one(Component::Wn { sigma2: 3.0 }, 1);
    one(Component::Qn { q2: 0.5 }, 1);
    one(gm(0.05, 2.0), 1);
    one(gm(0.003, 2.0), 4);
    one(Component::Dr { omega: 1e-4 }, 1);
    one(Component::Rw { gamma2: 1e-2 }, 8);
}

#[test]
fn gyro_simulator_terms_convert_to_gmwm_parameters() {
    // simulate_gyro's IEEE 952 coefficients: q2 = (Q/Δt)², σ² = N²/Δt, γ² = K²Δt, ω = RΔt.
    let dt = 1.0 / RATE;
    let noise = GyroNoise {
        quantization: 2e-3,
        angle_random_walk: 0.02,
        rate_random_walk: 2e-4,
        rate_ramp: 2e-5,
        ..GyroNoise::default()
    };
    let y = simulate_gyro(RATE, N, 21, &noise).unwrap();
    let fit = fit_gmwm(
        &y,
        &options(&[TermKind::Qn, TermKind::Wn, TermKind::Rw, TermKind::Dr]),
    )
    .unwrap();
    let v = |i: usize| fit.terms[i].value;
    let q = v(0).quantization.unwrap_or(0.0);
    let n = v(1).angle_random_walk.unwrap_or(0.0);
    let k = v(2).rate_random_walk.unwrap_or(0.0);
    let r = v(3).rate_ramp.unwrap_or(0.0);
    println!("Q {q} N {n} K {k} R {r}; q2 {:?}", v(0).q2);
    assert!((q / 2e-3 - 1.0).abs() < 0.1, "Q {q}");
    assert!((n / 0.02 - 1.0).abs() < 0.05, "N {n}");
    assert!((k / 2e-4 - 1.0).abs() < 0.3, "K {k}");
    assert!((r / 2e-5 - 1.0).abs() < 0.3, "R {r}");
    assert!((v(1).sigma2.unwrap_or(0.0) * dt / (n * n) - 1.0).abs() < 1e-12);
}

#[test]
fn composites_are_recovered_and_covered() {
    // One seed each in `cargo test`; the 50-seed study is `coverage_over_50_seeds`.
    for (name, components) in composites() {
        let y = simulate(&components, N, 7).unwrap();
        let fit = fit_gmwm(&y, &options(&model_of(&components))).unwrap();
        let names = truth_table(&components);
        for ((label, truth, tol), (v, lo, hi)) in names.iter().zip(fitted_table(&fit)) {
            println!("{name}: {label} truth {truth:.4e} fit {v:.4e} [{lo:.4e}, {hi:.4e}]");
            assert!(
                (v / truth - 1.0).abs() <= *tol,
                "{name} {label}: {v} vs {truth}"
            );
            assert!(
                lo <= *truth && *truth <= hi,
                "{name} {label}: [{lo}, {hi}] ∌ {truth}"
            );
        }
        println!("{name}: gof {:?}", fit.gof);
        assert!(
            fit.gof.p_value > 0.01,
            "{name}: the true model rejected: {:?}",
            fit.gof
        );
    }
}

#[test]
fn the_search_is_stable_over_seeds() {
    let (_, components) = &composites()[1];
    let y = simulate(components, N, 3).unwrap();
    let fits: Vec<GmwmFit> = [1u64, 2, 99, 12345]
        .iter()
        .map(|&seed| {
            fit_gmwm(
                &y,
                &GmwmOptions {
                    seed,
                    ..options(&model_of(components))
                },
            )
            .unwrap()
        })
        .collect();
    let first = fitted_table(&fits[0]);
    for fit in &fits[1..] {
        for (a, b) in first.iter().zip(fitted_table(fit)) {
            assert!((a.0 - b.0).abs() <= 1e-4 * a.0.abs(), "{a:?} vs {b:?}");
        }
        assert!((fit.objective - fits[0].objective).abs() <= 1e-6 * fits[0].objective);
    }
}

/// The selection studies: name, truth, rate, length.
fn selection_studies() -> Vec<(&'static str, Vec<Component>, f64, usize)> {
    let mut studies = vec![("WN + RW (400 Hz, 2e6)", two_term_gyro(), 400.0, 2_000_000)];
    for (name, c) in composites() {
        studies.push((name, c, RATE, N));
    }
    studies
}

fn auto_model(y: &[f64], rate: f64) -> GmwmFit {
    fit_gmwm(
        y,
        &GmwmOptions {
            rate: Some(rate),
            ..GmwmOptions::default()
        },
    )
    .unwrap()
}

fn sorted(mut terms: Vec<TermKind>) -> Vec<TermKind> {
    terms.sort();
    terms
}

#[test]
fn auto_picks_the_true_terms() {
    for (name, components, rate, n) in selection_studies() {
        let y = simulate(&components, n, 11).unwrap();
        let started = std::time::Instant::now();
        let fit = auto_model(&y, rate);
        let candidates = fit.candidates.clone().unwrap_or_default();
        println!(
            "{name}: auto in {:?}, {} candidates, chose {:?}",
            started.elapsed(),
            candidates.len(),
            fit.model
        );
        for c in candidates.iter().take(5) {
            println!(
                "  {:?} wvic {:.2} distance {:.2} supported {}",
                c.model, c.wvic, c.objective, c.supported
            );
        }
        assert_eq!(
            sorted(fit.model.clone()),
            sorted(model_of(&components)),
            "{name}"
        );
        // The chosen model is among the supported, and the ranking is by WVIC.
        let chosen = candidates
            .iter()
            .find(|c| c.model == fit.model)
            .expect("the chosen model is a candidate");
        assert!(chosen.supported, "{name}");
        assert!(candidates.windows(2).all(|w| w[0].wvic <= w[1].wvic));
    }
}

#[test]
fn robust_fit_resists_one_percent_outliers() {
    let (name, components) = &composites()[0];
    let mut y = simulate(components, N, 5).unwrap();
    contaminate(&mut y, 5);
    let model = model_of(components);
    let classical = fit_gmwm(&y, &options(&model)).unwrap();
    let robust = fit_gmwm(
        &y,
        &GmwmOptions {
            robust: true,
            ..options(&model)
        },
    )
    .unwrap();
    let classical_ok = check(components, &classical);
    let robust_ok = check(components, &robust);
    println!("{name} with 1 % outliers: classical {classical_ok:?}, robust {robust_ok:?}");
    assert!(
        robust_ok.iter().all(|c| c.0),
        "robust out of bounds: {robust_ok:?}"
    );
    assert!(
        classical_ok.iter().any(|c| !c.0),
        "classical within bounds: {classical_ok:?}"
    );
}

#[test]
#[ignore = "the 50-seed study: about five minutes; run with --ignored --nocapture"]
fn coverage_over_50_seeds() {
    // Asserted: every interval covers the truth in ≥ 90 % of seeds, the true model is rejected
    // at 1 % in ≤ 10 %, and every parameter is within its tolerance in ≥ 90 % of seeds where
    // the record can tell it to that: where the median 95 % half-width is within the tolerance.
    // Where it is wider (the RW of WN + 2 GM + RW, the DR of QN + WN + RW + DR: about ±50 %
    // at 1e6 samples) no estimator of that accuracy is within 10 % in 90 % of seeds; for the
    // drift the bound is the mean of the walk's increments, whose standard error is γ/(ω√N)
    // = 21 % of ω here, so even it is within 10 % in only about 37 % of seeds. Those counts
    // are printed, not asserted.
    let mut failures = Vec::new();
    for robust in [false, true] {
        for (name, components) in composites() {
            let names = truth_table(&components);
            let mut within = vec![0; names.len()];
            let mut covered = vec![0; names.len()];
            let mut rejected = 0;
            let mut widths = vec![Vec::new(); names.len()];
            for seed in 0..50 {
                let mut y = simulate(&components, N, 1000 + seed).unwrap();
                if robust {
                    contaminate(&mut y, seed);
                }
                let fit = fit_gmwm(
                    &y,
                    &GmwmOptions {
                        robust,
                        ..options(&model_of(&components))
                    },
                )
                .unwrap();
                for (i, (w, c)) in check(&components, &fit).iter().enumerate() {
                    within[i] += *w as usize;
                    covered[i] += *c as usize;
                }
                for (i, ((_, truth, _), (_, lo, hi))) in
                    names.iter().zip(fitted_table(&fit)).enumerate()
                {
                    widths[i].push((hi - lo) / (2.0 * truth));
                }
                rejected += fit.gof.rejected(0.01) as usize;
            }
            let label = if robust {
                "robust, 1 % outliers"
            } else {
                "classical"
            };
            println!("{name} ({label}): rejected at 1 % in {rejected}/50");
            if rejected > 5 {
                failures.push(format!("{name} ({label}): rejected in {rejected}/50"));
            }
            for (i, (p, _, tol)) in names.iter().enumerate() {
                widths[i].sort_by(f64::total_cmp);
                let half = widths[i][25];
                let attainable = half <= *tol;
                println!(
                    "  {p}: within {:.0} % in {}/50{}, covered in {}/50, median half-width {:.1} %",
                    tol * 100.0,
                    within[i],
                    if attainable { "" } else { " (not attainable)" },
                    covered[i],
                    100.0 * half
                );
                if covered[i] < 45 {
                    failures.push(format!(
                        "{name} ({label}) {p}: covered in {}/50",
                        covered[i]
                    ));
                }
                if attainable && within[i] < 45 {
                    failures.push(format!("{name} ({label}) {p}: within in {}/50", within[i]));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// The two real records of ../shared/realdata, read at test time (never copied).
fn real_record(file: &str, column: usize) -> Option<Vec<f64>> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/realdata/").to_string() + file;
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) => {
            println!("skipped: {path} not readable ({e})");
            return None;
        }
    };
    Some(
        text.lines()
            .skip(1)
            .filter_map(|l| l.split(',').nth(column)?.trim().parse::<f64>().ok())
            .collect(),
    )
}

#[test]
fn real_records_fit_or_are_rejected() {
    let records = [
        (
            "ADIS16405 gyro X (deg/s)",
            "smac_imudata_adis16405_imu1_gyro.csv",
            0,
            false,
        ),
        (
            "MTi-G gyro X (rad/s), robust",
            "smac_imudata_mtig_cont_imu1_gyro_x.csv",
            1,
            true,
        ),
    ];
    for (name, file, column, robust) in records {
        let Some(y) = real_record(file, column) else {
            continue;
        };
        let started = std::time::Instant::now();
        let fit = fit_gmwm(
            &y,
            &GmwmOptions {
                rate: Some(100.0),
                robust,
                ..GmwmOptions::default()
            },
        )
        .unwrap();
        let wv = &fit.wavelet;
        let inside = fit
            .implied
            .wv
            .iter()
            .zip(wv.low.iter().zip(&wv.high))
            .filter(|(v, (lo, hi))| lo <= v && v <= hi)
            .count();
        let share = inside as f64 / wv.wv.len() as f64;
        println!(
            "{name}: {} samples, auto in {:?}, model {:?}, {inside}/{} scales inside the 95 % \
             intervals, gof {:?} ({}), outliers replaced {}",
            y.len(),
            started.elapsed(),
            fit.model,
            wv.wv.len(),
            fit.gof,
            if fit.gof.rejected(0.01) {
                "rejected at 1 %"
            } else {
                "not rejected"
            },
            wv.outliers
        );
        for t in &fit.terms {
            println!(
                "  {} {}",
                t.kind.name(),
                serde_json::to_string(&t.value).unwrap_or_default()
            );
        }
        for c in fit.candidates.iter().flatten().take(4) {
            println!("  candidate {:?} wvic {:.1}", c.model, c.wvic);
        }
        assert!(
            share >= 0.8 || fit.gof.rejected(0.01),
            "{name}: {share} inside, not rejected"
        );
    }
}

#[test]
#[ignore = "timing: run with --release --ignored --nocapture"]
fn speed_on_1e7_samples() {
    let (_, components) = &composites()[1];
    let y = simulate(components, 10_000_000, 1).unwrap();
    let started = std::time::Instant::now();
    let wv = wavelet_variance(
        &y,
        &WaveletOptions {
            rate: Some(RATE),
            ..WaveletOptions::default()
        },
    )
    .unwrap();
    let t_wv = started.elapsed();
    let started = std::time::Instant::now();
    let robust = wavelet_variance(
        &y,
        &WaveletOptions {
            rate: Some(RATE),
            robust: true,
            ..WaveletOptions::default()
        },
    )
    .unwrap();
    let t_robust = started.elapsed();
    let started = std::time::Instant::now();
    let fit = fit_gmwm(
        &y,
        &GmwmOptions {
            rate: Some(RATE),
            ..GmwmOptions::default()
        },
    )
    .unwrap();
    let t_auto = started.elapsed();
    let started = std::time::Instant::now();
    let fixed = fit_gmwm(&y, &options(&model_of(components))).unwrap();
    let t_fixed = started.elapsed();
    println!(
        "1e7 samples, {} scales: wavelet variance {t_wv:?}, robust {t_robust:?} ({} scales); \
         fitGmwm auto {t_auto:?} (includes its own WV; {} candidates kept, model {:?}); \
         fixed model {t_fixed:?} (gof p {:.3})",
        wv.wv.len(),
        robust.wv.len(),
        fit.candidates.as_ref().map_or(0, |c| c.len()),
        fit.model,
        fixed.gof.p_value
    );
}

/// The ROS IMU simulator's two-term gyro (issue 18): white rate noise and a rate random walk,
/// N = 1.888e-4 rad/s/√Hz, K = 2.557e-6 rad/s²/√Hz at 400 Hz, as per-sample variances.
fn two_term_gyro() -> Vec<Component> {
    let rate = 400.0_f64;
    vec![
        Component::Wn {
            sigma2: 1.888e-4_f64.powi(2) * rate,
        },
        Component::Rw {
            gamma2: 2.557e-6_f64.powi(2) / rate,
        },
    ]
}

#[test]
#[ignore = "the selection study: about a minute; run with --ignored --nocapture"]
fn auto_selection_over_seeds() {
    for (name, components, rate, n) in selection_studies() {
        let want = sorted(model_of(&components));
        let mut counts: std::collections::BTreeMap<String, usize> = Default::default();
        let seeds = 20;
        let mut right = 0u64;
        for seed in 0..seeds {
            let y = simulate(&components, n, 7000 + seed).unwrap();
            let got = sorted(auto_model(&y, rate).model);
            right += (got == want) as u64;
            *counts.entry(format!("{got:?}")).or_default() += 1;
        }
        println!("{name}: true terms {want:?} in {right}/{seeds}; all: {counts:?}");
        assert!(right * 10 >= seeds * 8, "{name}: {right}/{seeds}");
    }
}

/// A term the data do not show (its parameter at the bound 0) gets a one-sided upper bound
/// `[0, U]`, U = z·se(U) with the term's own column in the covariance (it was [0, 0]: no
/// column, no variance). The bound covers a small true term whenever the fit puts it at 0.
#[test]
fn a_term_at_its_bound_has_an_upper_bound() {
    let white = [Component::Wn { sigma2: 1.0 }];
    let y = simulate(&white, 200_000, 21).unwrap();
    for (model, key) in [
        (vec![TermKind::Wn, TermKind::Rw], "gamma2"),
        (vec![TermKind::Wn, TermKind::Dr], "omega"),
        (vec![TermKind::Qn, TermKind::Wn], "q2"),
    ] {
        let fit = fit_gmwm(&y, &options(&model)).unwrap();
        let t = fit.terms.iter().find(|t| t.at_bound).unwrap_or_else(|| {
            panic!(
                "{model:?}: no term at its bound on white noise: {:?}",
                fit.terms
            )
        });
        let json = serde_json::to_value(t.high).unwrap();
        let high = json[key].as_f64().unwrap_or(f64::NAN);
        assert!(
            high.is_finite() && high > 0.0,
            "{model:?}: {} at its bound, upper bound {high} ({json})",
            t.kind.name()
        );
    }
    // A random walk too small to be seen in every record: where the fit puts it at 0, its
    // upper bound still covers it.
    // At its bound in 6 of 20 seeds; z·se taken at 0 (not at the bound U) covered it in none.
    let gamma2 = 2e-9;
    let truth = [Component::Wn { sigma2: 1.0 }, Component::Rw { gamma2 }];
    let (mut bound, mut covered) = (0, 0);
    for seed in 1..=20 {
        let y = simulate(&truth, 200_000, seed).unwrap();
        let fit = fit_gmwm(&y, &options(&[TermKind::Wn, TermKind::Rw])).unwrap();
        let rw = &fit.terms[1];
        if rw.at_bound {
            bound += 1;
            covered += usize::from(rw.high.gamma2.is_some_and(|h| h >= gamma2));
        }
    }
    println!("RW γ² = {gamma2}: at its bound in {bound}/20 seeds, covered in {covered}");
    assert!(bound >= 3, "the study needs seeds at the bound: {bound}/20");
    assert!(
        covered as f64 >= 0.9 * bound as f64,
        "{covered}/{bound} covered"
    );
}

/// White noise seen through a filter (the ADIS16405's case: a GM term with τc under one
/// sample) gives one white-noise density N with an interval from the fit's covariance: on 20
/// seeds of WN + an AR(1) of φ 0.3 (τc 0.83 Δt), the 95 % interval covers the true N in ≥ 17.
#[test]
fn white_noise_through_a_filter_has_one_density_with_an_interval() {
    let (sigma2, phi, innovation) = (1.0, 0.3, 2.0);
    let truth = [
        Component::Wn { sigma2 },
        Component::Gm {
            phi,
            sigma2: innovation,
        },
    ];
    // N² = Δt·(σ²_WN + σ²/(1−φ)²): the low-frequency density of the sum.
    let n_true = ((sigma2 + innovation / ((1.0 - phi) * (1.0 - phi))) / RATE).sqrt();
    let (mut found, mut covered) = (0, 0);
    let mut widths = Vec::new();
    for seed in 1..=20 {
        let y = simulate(&truth, 200_000, seed).unwrap();
        let fit = fit_gmwm(&y, &options(&[TermKind::Wn, TermKind::Gm])).unwrap();
        let Some(w) = fit.white_noise else { continue };
        found += 1;
        assert!(w.low < w.value && w.value < w.high, "{w:?}");
        covered += usize::from(w.low <= n_true && n_true <= w.high);
        widths.push(w.high / w.low - 1.0);
    }
    println!(
        "N = {n_true:.5}: a fast GM in {found}/20 fits, covered in {covered}; widths {:.3?}",
        widths
    );
    assert!(found >= 18, "{found}/20 fits put the GM under one sample");
    assert!(covered >= 17 * found / 20, "{covered}/{found} covered");
    // A GM slower than one sample is a bias: no white part is reported.
    let slow = [Component::Wn { sigma2 }, gm(0.01, 0.5)];
    let y = simulate(&slow, 200_000, 1).unwrap();
    let fit = fit_gmwm(&y, &options(&[TermKind::Wn, TermKind::Gm])).unwrap();
    assert_eq!(fit.white_noise, None);
}
