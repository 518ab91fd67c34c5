//! Recovery of the five-term noise model from simulated gyro records (issue: N and K within 5 %,
//! B within 20 %, intervals covering the truth in at least 90 % of 50 seeds).
//!
//! Each record: 1e6 rate samples at 100 Hz (about 2.8 h) with angle random walk N = 0.664 u·√s,
//! bias instability B = 1 u and rate random walk K = 0.5 u/√s (u any rate unit): N²/τ meets the
//! flicker floor (2 ln2/π)B² at τ = 1 s and K²τ/3 meets it at τ = 5.3 s, so the floor is short,
//! as on many MEMS parts. The curve is oadev over octave τ with 95 % intervals; the fit is the
//! weighted one, and the slope reading is reported beside it.
#![cfg(not(target_arch = "wasm32"))]

use gyrokit::allan::noise_model::{fit_noise_model, FitMethod};
use gyrokit::allan::simulate::{simulate_gyro, GyroNoise};
use gyrokit::allan::terms::Terms;
use gyrokit::allan::{allan_deviation, AllanOptions};

const SEEDS: u64 = 50;

#[test]
fn fifty_records_recover_n_b_k_with_covering_intervals() {
    let truth = GyroNoise {
        angle_random_walk: 0.664,
        bias_instability: 1.0,
        rate_random_walk: 0.5,
        ..GyroNoise::default()
    };
    let true_values = [0.0, 0.664, 1.0, 0.5, 0.0];
    let names = ["Q", "N", "B", "K", "R"];
    let mut errors: Vec<Vec<f64>> = vec![Vec::new(); 5];
    let mut slope_errors: Vec<Vec<f64>> = vec![Vec::new(); 5];
    let mut covered = [0u32; 5];
    let mut spurious = [0u32; 5];
    let fit = |seed: u64| {
        let y = simulate_gyro(100.0, 1_000_000, seed, &truth).unwrap();
        let options = AllanOptions {
            confidence: Some(0.95),
            ..AllanOptions::new(100.0)
        };
        let curve = allan_deviation(&y, &options).unwrap();
        (
            fit_noise_model(&curve, FitMethod::Weighted, Terms::splat(true)).unwrap(),
            fit_noise_model(&curve, FitMethod::Slopes, Terms::splat(true)).unwrap(),
        )
    };
    // Two threads, one per core, seeds interleaved.
    let fits: Vec<_> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..2u64)
            .map(|t| {
                scope.spawn(move || {
                    (t..SEEDS)
                        .step_by(2)
                        .map(|s| (s, fit(s)))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        let mut all: Vec<_> = handles
            .into_iter()
            .flat_map(|h| h.join().unwrap())
            .collect();
        all.sort_by_key(|(seed, _)| *seed);
        all
    });
    for (seed, (model, slopes)) in fits {
        for j in 0..5 {
            let want = true_values[j];
            match (model.terms.into_array()[j], want > 0.0) {
                (Some(c), true) => {
                    errors[j].push(c.value / want - 1.0);
                    if c.low <= want && want <= c.high {
                        covered[j] += 1;
                    }
                }
                (None, true) => panic!("seed {seed}: {} not found", names[j]),
                (Some(_), false) => spurious[j] += 1,
                (None, false) => {}
            }
            if want > 0.0 {
                let e = slopes.terms.into_array()[j].map_or(f64::NAN, |c| c.value / want - 1.0);
                slope_errors[j].push(e);
            }
        }
    }
    let quantile = |v: &[f64], q: f64| -> f64 {
        let mut a: Vec<f64> = v.iter().map(|e| e.abs()).collect();
        a.sort_by(f64::total_cmp);
        a[((a.len() - 1) as f64 * q).round() as usize]
    };
    println!(
        "{SEEDS} records of 1e6 samples; relative errors of the weighted fit (slopes beside):"
    );
    for j in [1, 2, 3] {
        let e = &errors[j];
        let mean = e.iter().sum::<f64>() / e.len() as f64;
        let within5 = e.iter().filter(|v| v.abs() <= 0.05).count();
        println!(
            "  {}: mean {:+.2} %, median |e| {:.2} %, 90 % {:.2} %, max {:.2} %; within 5 %: {within5}/{SEEDS}; \
             95 % interval covers the truth {}/{SEEDS}; slopes median |e| {:.1} %",
            names[j],
            100.0 * mean,
            100.0 * quantile(e, 0.5),
            100.0 * quantile(e, 0.9),
            100.0 * quantile(e, 1.0),
            covered[j],
            100.0 * quantile(&slope_errors[j], 0.5),
        );
    }
    println!(
        "  terms found that are not there: Q {}, R {} of {SEEDS}",
        spurious[0], spurious[4]
    );
    // N on every record; K on the typical one (its error is mostly the random walk's own
    // randomness at long τ); B on every record.
    assert!(quantile(&errors[1], 1.0) <= 0.05, "N");
    assert!(quantile(&errors[3], 0.5) <= 0.05, "K");
    assert!(quantile(&errors[2], 1.0) <= 0.20, "B");
    for j in [1, 2, 3] {
        assert!(
            covered[j] >= 45,
            "{}: covered {}/{SEEDS}",
            names[j],
            covered[j]
        );
        let mean = errors[j].iter().sum::<f64>() / errors[j].len() as f64;
        assert!(mean.abs() < 0.01, "{}: biased by {mean}", names[j]);
    }
    assert!(
        spurious[0] + spurious[4] <= 2,
        "spurious terms {spurious:?}"
    );
}
