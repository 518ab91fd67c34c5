//! Term selection of the IEEE 952 fit (issue 18, point 5) and its goodness-of-fit verdict
//! (point 4), on simulated records of 1e6 samples at 100 Hz.
//!
//! Five composites: N+K, N+B+K, Q+N+B, N+K+R, and N+GM (white noise plus a strong first-order
//! Gauss–Markov term with τc = 10 s, in the middle of the τ range: a curve the IEEE model cannot
//! follow; there the right answer is a rejected verdict, and what the selection picks is only
//! reported). For each: how often the true set of terms is picked, how often a spurious term is
//! added, how often a real one is lost, the relative errors of the present coefficients, how
//! often their 68 % (one-sigma curve) intervals cover, and how often the verdict rejects at 1 %.
//! The 50-seed study is `#[ignore]`d (run it with `cargo test --test allan_selection -- --ignored
//! --nocapture`); a 5-seed version runs in `cargo test`.
#![cfg(not(target_arch = "wasm32"))]
#![allow(clippy::needless_range_loop)] // five terms indexed in parallel arrays

use gyrokit::allan::noise_model::{fit_noise_model, FitMethod, NoiseModel};
use gyrokit::allan::simulate::{simulate_gyro, GyroNoise};
use gyrokit::allan::terms::Terms;
use gyrokit::allan::{allan_deviation, AllanOptions};
use gyrokit::noise::simulate::{simulate, Component};

const RATE: f64 = 100.0;
const SAMPLES: usize = 1_000_000;
const NAMES: [&str; 5] = ["Q", "N", "B", "K", "R"];
/// τc of the Gauss–Markov term, s, and its stationary standard deviation, u.
const TAU_C: f64 = 10.0;
const GM_SIGMA: f64 = 1.0;

/// A composite: its name, its IEEE coefficients (Q, N, B, K, R), and whether it adds the GM term.
struct Composite {
    name: &'static str,
    truth: [f64; 5],
    gm: bool,
}

fn composites() -> Vec<Composite> {
    vec![
        Composite {
            name: "N+K",
            truth: [0.0, 0.664, 0.0, 0.5, 0.0],
            gm: false,
        },
        Composite {
            name: "N+B+K",
            truth: [0.0, 0.664, 1.0, 0.5, 0.0],
            gm: false,
        },
        Composite {
            name: "Q+N+B",
            truth: [0.1, 0.664, 1.0, 0.0, 0.0],
            gm: false,
        },
        Composite {
            name: "N+K+R",
            truth: [0.0, 0.664, 0.0, 0.5, 0.025],
            gm: false,
        },
        Composite {
            name: "N+GM",
            truth: [0.0, 0.664, 0.0, 0.0, 0.0],
            gm: true,
        },
    ]
}

fn record(c: &Composite, seed: u64) -> Vec<f64> {
    let [q, n, b, k, r] = c.truth;
    let noise = GyroNoise {
        quantization: q,
        angle_random_walk: n,
        bias_instability: b,
        rate_random_walk: k,
        rate_ramp: r,
    };
    let mut y = simulate_gyro(RATE, SAMPLES, seed, &noise).unwrap();
    if c.gm {
        let phi = (-1.0 / (RATE * TAU_C)).exp();
        let gm = Component::Gm {
            phi,
            sigma2: GM_SIGMA * GM_SIGMA * (1.0 - phi * phi),
        };
        let extra = simulate(&[gm], SAMPLES, seed ^ 0x9e37_79b9_7f4a_7c15).unwrap();
        for (a, b) in y.iter_mut().zip(extra) {
            *a += b;
        }
    }
    y
}

fn fit(c: &Composite, seed: u64) -> NoiseModel {
    let curve = allan_deviation(&record(c, seed), &AllanOptions::new(RATE)).unwrap();
    fit_noise_model(&curve, FitMethod::Weighted, Terms::splat(true)).unwrap()
}

/// The fits of `seeds` seeds, two threads.
fn fits(c: &Composite, seeds: u64) -> Vec<NoiseModel> {
    std::thread::scope(|scope| {
        let handles: Vec<_> = (0..2u64)
            .map(|t| {
                scope.spawn(move || {
                    (t..seeds)
                        .step_by(2)
                        .map(|s| (s, fit(c, s)))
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

/// What a study found on one composite.
#[derive(Debug, Default)]
struct Counts {
    seeds: usize,
    exact: usize,
    spurious: usize,
    lost: usize,
    rejected: usize,
    noted: usize,
    /// Per term: relative errors, and the number of intervals that cover.
    errors: [Vec<f64>; 5],
    covered: [usize; 5],
    picks: Vec<String>,
}

fn study(c: &Composite, seeds: u64) -> Counts {
    let mut counts = Counts {
        seeds: seeds as usize,
        ..Counts::default()
    };
    for model in fits(c, seeds) {
        let found = model.terms.into_array();
        let mut pick = String::new();
        let (mut extra, mut missing) = (false, false);
        for j in 0..5 {
            let want = c.truth[j];
            match (found[j], want > 0.0) {
                (Some(k), true) => {
                    counts.errors[j].push(k.value / want - 1.0);
                    counts.covered[j] += usize::from(k.low <= want && want <= k.high);
                }
                (None, true) => missing = true,
                (Some(_), false) => extra = true,
                (None, false) => {}
            }
            if found[j].is_some() {
                pick += NAMES[j];
            }
        }
        counts.exact += usize::from(!extra && !missing);
        counts.spurious += usize::from(extra);
        counts.lost += usize::from(missing);
        counts.noted += usize::from(!model.notes.is_empty());
        let gof = model.gof.expect("the weighted fit has a verdict");
        counts.rejected += usize::from(gof.p_value < 0.01);
        counts.picks.push(pick);
    }
    counts
}

fn print(c: &Composite, k: &Counts) {
    let mut picks = k.picks.clone();
    picks.sort();
    picks.dedup();
    let tally: Vec<String> = picks
        .iter()
        .map(|p| format!("{p}×{}", k.picks.iter().filter(|q| *q == p).count()))
        .collect();
    println!(
        "{}: true set {}/{n}, spurious term {}/{n}, real term lost {}/{n}, gof rejected at 1 % \
         {}/{n}, notes {}/{n}; picks {}",
        c.name,
        k.exact,
        k.spurious,
        k.lost,
        k.rejected,
        k.noted,
        tally.join(" "),
        n = k.seeds
    );
    for j in 0..5 {
        let e = &k.errors[j];
        if c.truth[j] > 0.0 && !e.is_empty() && !c.gm {
            let mut a: Vec<f64> = e.iter().map(|v| v.abs()).collect();
            a.sort_by(f64::total_cmp);
            println!(
                "    {}: found {}/{}, median |e| {:.2} %, max {:.2} %, 68 % interval covers {}/{}",
                NAMES[j],
                e.len(),
                k.seeds,
                100.0 * a[a.len() / 2],
                100.0 * a[a.len() - 1],
                k.covered[j],
                e.len()
            );
        }
    }
}

/// The fast version: 5 seeds each; every real term found, at most one spurious term per
/// composite, N+GM rejected.
#[test]
fn term_selection_on_five_seeds() {
    for c in composites() {
        let k = study(&c, 5);
        print(&c, &k);
        if c.gm {
            assert!(k.rejected >= 4, "{}: rejected {}/5", c.name, k.rejected);
        } else {
            assert_eq!(k.lost, 0, "{}: a real term lost", c.name);
            assert!(k.spurious <= 1, "{}: spurious {}/5", c.name, k.spurious);
        }
    }
}

/// The 50-seed study with the bounds.
#[test]
#[ignore = "slow: 250 records of 1e6 samples"]
fn term_selection_on_fifty_seeds() {
    let mut failures = Vec::new();
    for c in composites() {
        let k = study(&c, 50);
        print(&c, &k);
        if c.gm {
            if k.rejected < 45 {
                failures.push(format!("{}: rejected {}/50", c.name, k.rejected));
            }
            continue;
        }
        if k.exact < 45 || k.spurious > 2 {
            failures.push(format!(
                "{}: true set {}/50, spurious {}/50",
                c.name, k.exact, k.spurious
            ));
        }
        // The 68 % intervals cover in about 34 of 50 (binomial sd 3.3): 55 % is two sd below.
        // (The rate ramp's covered in 11 of 46 before its cross term entered the covariance.)
        for j in 0..5 {
            let found = k.errors[j].len();
            if found > 0 && k.covered[j] * 100 < found * 55 {
                failures.push(format!(
                    "{} {}: 68 % interval covers {}/{found}",
                    c.name, NAMES[j], k.covered[j]
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
}

/// Point 4: on records of the model's own terms the verdict rejects at 1 % in at most 1 of 20;
/// on the Gauss–Markov record it rejects.
#[test]
fn the_verdict_accepts_the_model_and_rejects_gauss_markov() {
    let all = composites();
    let own = &all[1];
    let k = study(own, 20);
    println!(
        "{}: gof not rejected at 1 % on {}/20 seeds",
        own.name,
        20 - k.rejected
    );
    assert!(20 - k.rejected >= 19, "rejected {}/20", k.rejected);
    let gm = &all[4];
    let model = fit(gm, 3);
    let gof = model.gof.unwrap();
    println!("{}: gof {gof:?}", gm.name);
    assert!(gof.p_value < 0.01, "{gof:?}");
}
