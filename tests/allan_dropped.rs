//! A term the IEEE 952 fit leaves out under three standard errors moves its share of the curve
//! into the terms it keeps. Those must not then be shown with intervals computed as if the
//! smaller model were known to be true: where leaving the term out moved a kept term by more
//! than its standard error, that term's interval takes in its interval in the fit with the term
//! kept, a note says so, and `dropped` gives the term's upper bound.
//!
//! The records are the review's (seeded as `simulateGyro` is): N 0.05, B 0.01, K 1e-3 over
//! 3000 s at 100 Hz, where B and K overlap; and the docs' model N 0.664, B 1, K 0.5 over 300 s.
//! Before the widening, B's 68 % interval covered the truth in 3 of 17 records and K's in 0 of 3,
//! with no note on any. The real records (`../shared/realdata`, read at test time) print their
//! terms and notes.
#![cfg(not(target_arch = "wasm32"))]

use gyrokit::allan::noise_model::{fit_noise_model, Coefficient, FitMethod, NoiseModel};
use gyrokit::allan::simulate::{simulate_gyro, GyroNoise};
use gyrokit::allan::terms::{Term, Terms};
use gyrokit::allan::{allan_deviation, AllanOptions};

const RATE: f64 = 100.0;

fn fit(noise: &GyroNoise, rate: f64, samples: usize, seed: u64) -> NoiseModel {
    let y = simulate_gyro(rate, samples, seed, noise).unwrap();
    let curve = allan_deviation(&y, &AllanOptions::new(rate)).unwrap();
    fit_noise_model(&curve, FitMethod::Weighted, Terms::splat(true)).unwrap()
}

fn covers(c: &Option<Coefficient>, truth: f64) -> Option<bool> {
    c.map(|c| c.low <= truth && truth <= c.high)
}

/// The fits of `seeds`, two threads.
fn fits(
    noise: &GyroNoise,
    rate: f64,
    samples: usize,
    seeds: std::ops::RangeInclusive<u64>,
) -> Vec<NoiseModel> {
    let seeds: Vec<u64> = seeds.collect();
    std::thread::scope(|scope| {
        let handles: Vec<_> = (0..2)
            .map(|t| {
                let seeds = &seeds;
                scope.spawn(move || {
                    seeds
                        .iter()
                        .skip(t)
                        .step_by(2)
                        .map(|&s| (s, fit(noise, rate, samples, s)))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        let mut all: Vec<_> = handles
            .into_iter()
            .flat_map(|h| h.join().unwrap())
            .collect();
        all.sort_by_key(|(s, _)| *s);
        all.into_iter().map(|(_, m)| m).collect()
    })
}

fn show(c: &Option<Coefficient>) -> String {
    c.map_or("null".into(), |c| {
        format!("{:.4e} [{:.4e}, {:.4e}]", c.value, c.low, c.high)
    })
}

/// Case A of the review: B and K overlap over a 3000 s record. Every shown B and K must cover
/// the truth about as often as a 68 % interval should, and a record that drops one of them
/// while it moves the other says so.
#[test]
fn overlapping_b_and_k_keep_honest_intervals() {
    let (n, b, k) = (0.05, 0.01, 1e-3);
    let noise = GyroNoise {
        angle_random_walk: n,
        bias_instability: b,
        rate_random_walk: k,
        ..GyroNoise::default()
    };
    let models = fits(&noise, RATE, 300_000, 1..=20);
    let (mut b_shown, mut b_cov, mut k_shown, mut k_cov, mut noted, mut silent_drop) =
        (0, 0, 0, 0, 0, 0);
    for (seed, m) in (1..).zip(&models) {
        let t = &m.terms;
        if let Some(c) = covers(&t.bias_instability, b) {
            b_shown += 1;
            b_cov += usize::from(c);
        }
        if let Some(c) = covers(&t.rate_random_walk, k) {
            k_shown += 1;
            k_cov += usize::from(c);
        }
        noted += usize::from(!m.notes.is_empty());
        // B or K left out with the other moved: the note must say so, and `dropped` give the bound.
        for d in &m.dropped {
            if !d.widened.is_empty() {
                silent_drop += usize::from(m.notes.is_empty());
                assert!(d.upper.is_finite() && d.upper > 0.0, "seed {seed}: {d:?}");
            }
        }
        println!(
            "seed {seed:2}: N {} B {} K {} p {:.3} dropped {:?} notes {:?}",
            show(&t.angle_random_walk),
            show(&t.bias_instability),
            show(&t.rate_random_walk),
            m.gof.unwrap().p_value,
            m.dropped
                .iter()
                .map(|d| (d.term, (d.z * 10.0).round() / 10.0, d.upper, &d.widened))
                .collect::<Vec<_>>(),
            m.notes
        );
    }
    println!(
        "B covered {b_cov}/{b_shown}, K covered {k_cov}/{k_shown}, records with notes {noted}/20"
    );
    assert_eq!(silent_drop, 0);
    // Before: B 3/17, K 0/3, notes 0/20.
    assert!(b_cov * 10 >= b_shown * 5, "B covered {b_cov}/{b_shown}");
    assert!(k_cov * 10 >= k_shown * 5, "K covered {k_cov}/{k_shown}");
    // The K of seed 5 (1.76e-3 against 1e-3) and the B of seed 1 (0.0127 [0.0114, 0.0138]).
    let k5 = models[4].terms.rate_random_walk;
    let b1 = models[0].terms.bias_instability;
    assert_eq!(covers(&b1, b), Some(true), "seed 1: B {}", show(&b1));
    if k5.is_some() {
        assert_eq!(covers(&k5, k), Some(true), "seed 5: K {}", show(&k5));
    }
}

/// Case B: the docs' model over 300 s. A record whose K is dropped while it moves B says so,
/// and B's interval takes in its value with K kept.
#[test]
fn the_docs_model_on_a_short_record_names_what_it_left_out() {
    let (b, k) = (1.0, 0.5);
    let noise = GyroNoise {
        angle_random_walk: 0.664,
        bias_instability: b,
        rate_random_walk: k,
        ..GyroNoise::default()
    };
    let models = fits(&noise, RATE, 30_000, 1..=12);
    let (mut b_shown, mut b_cov, mut calm_wrong) = (0, 0, 0);
    for (seed, m) in (1..).zip(&models) {
        let t = &m.terms;
        let passes = m.gof.unwrap().p_value >= 0.01;
        if let Some(c) = covers(&t.bias_instability, b) {
            b_shown += 1;
            b_cov += usize::from(c);
            // A B that misses the truth with K left out, shown with no note: what the review found.
            calm_wrong +=
                usize::from(!c && passes && t.rate_random_walk.is_none() && m.notes.is_empty());
        }
        println!(
            "seed {seed:2}: N {} B {} K {} p {:.2} notes {:?}",
            show(&t.angle_random_walk),
            show(&t.bias_instability),
            show(&t.rate_random_walk),
            m.gof.unwrap().p_value,
            m.notes
        );
    }
    println!("B covered {b_cov}/{b_shown}, calm misses with K left out {calm_wrong}");
    // Before: seeds 4 and 6 showed B 1.20 [1.14, 1.26] and 1.19 [1.13, 1.24], K null, no note.
    assert_eq!(calm_wrong, 0);
    for seed in [4, 6] {
        let m = &models[seed - 1];
        if m.terms.rate_random_walk.is_none() {
            let d = m
                .dropped
                .iter()
                .find(|d| d.term == Term::RateRandomWalk)
                .unwrap_or_else(|| panic!("seed {seed}: K not in dropped {:?}", m.dropped));
            assert!(
                d.widened.contains(&Term::BiasInstability),
                "seed {seed}: {d:?}"
            );
            assert!(!m.notes.is_empty(), "seed {seed}: no note");
        }
    }
}

/// The real records: each axis's terms and notes, printed (compare before and after a change to
/// the selection); every note names a term.
#[test]
fn real_records_print_their_terms_and_notes() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/realdata");
    let read = |file: &str, skip: usize| -> Option<Vec<Vec<f64>>> {
        let text = match std::fs::read_to_string(format!("{dir}/{file}")) {
            Ok(t) => t,
            Err(e) => {
                println!("skipped {file}: {e}");
                return None;
            }
        };
        let rows: Vec<Vec<f64>> = text
            .lines()
            .skip(1)
            .map(|l| {
                l.split(',')
                    .skip(skip)
                    .map(|v| v.parse().unwrap())
                    .collect()
            })
            .collect();
        Some(
            (0..rows[0].len())
                .map(|c| rows.iter().map(|r| r[c]).collect())
                .collect(),
        )
    };
    let records = [
        ("ADIS16405", read("smac_imudata_adis16405_imu1_gyro.csv", 0)),
        ("MTi-G", read("smac_imudata_mtig_cont_imu1_gyro_x.csv", 1)),
    ];
    for (name, columns) in records {
        for (axis, y) in columns.iter().flatten().enumerate() {
            let curve = allan_deviation(y, &AllanOptions::new(RATE)).unwrap();
            let m = fit_noise_model(&curve, FitMethod::Weighted, Terms::splat(true)).unwrap();
            println!(
                "{name} axis {axis}: Q {} N {} B {} K {} R {} p {:.3}",
                show(&m.terms.quantization),
                show(&m.terms.angle_random_walk),
                show(&m.terms.bias_instability),
                show(&m.terms.rate_random_walk),
                show(&m.terms.rate_ramp),
                m.gof.map_or(f64::NAN, |g| g.p_value)
            );
            for d in &m.dropped {
                println!(
                    "    dropped {:?} z {:.2} upper {:.3e} widened {:?}",
                    d.term, d.z, d.upper, d.widened
                );
            }
            for note in &m.notes {
                println!("    note: {note}");
            }
        }
    }
}

/// The ROS simulator's gyro (N 1.888e-4 rad/s/√Hz, K 2.557e-6 rad/s²/√Hz) at 400 Hz over an
/// hour: K's Wald z is 2–2.5, under the 3 needed, yet the fit without K is rejected (χ² in the
/// hundreds on 19 df) while the fit with it passes. Before, K was left out and every config
/// file said the data do not show a random walk (K shown 0/8, fits passing 2/8); a term the
/// verdict needs is now kept (6/8, passing 8/8).
#[test]
fn a_term_the_verdict_needs_is_kept() {
    let (n, k) = (1.888e-4, 2.557e-6);
    let noise = GyroNoise {
        angle_random_walk: n,
        rate_random_walk: k,
        ..GyroNoise::default()
    };
    let models = fits(&noise, 400.0, 1_440_000, 1..=8);
    let (mut shown, mut covered, mut passed) = (0, 0, 0);
    for (seed, m) in (1..).zip(&models) {
        let t = &m.terms;
        shown += usize::from(t.rate_random_walk.is_some());
        covered += usize::from(covers(&t.rate_random_walk, k) == Some(true));
        passed += usize::from(m.gof.is_some_and(|g| g.p_value >= 0.01));
        println!(
            "seed {seed}: N {} K {} p {:?}",
            show(&t.angle_random_walk),
            show(&t.rate_random_walk),
            m.gof.map(|g| g.p_value)
        );
    }
    println!("K shown {shown}/8, its interval covers the truth {covered}/8, fits pass {passed}/8");
    // Before: K shown 0/8, fits passing 2/8. Where the fit without K passes too (2 seeds
    // here), the verdict does not need it and the z rule stands.
    assert!(shown >= 6, "K shown on {shown} of 8 records");
    assert!(
        covered >= 4,
        "K's interval covers the truth on {covered} of 8"
    );
    assert!(passed >= 7, "the fit passes on {passed} of 8");
}
