//! Recovery of a whole IMU's noise (issue 19, point 8): simulated 6-axis records with the values
//! of allan_variance_ros's simulator, fitted as the page fits them (oadev over octave τ, then the
//! weighted five-term fit with its term selection, as `pipeline::analyze` does), and checked
//! against the truth:
//!
//! - gyro: white rate noise N = 1.888e-4 rad/s/√Hz, rate random walk K = 2.557e-6 rad/s²/√Hz;
//! - accel: white noise N = 2.502e-3 m/s²/√Hz, acceleration random walk K = 6.972e-5 m/s³/√Hz;
//! - 400 Hz, the three axes of each sensor independent (seed·6 + axis).
//!
//! Criterion: every noise density N within 3 % of the truth, and every random walk K inside the
//! interval the fit gives, on ≥ 90 % of 20 seeds, counted per quantity (each of the 12: 3 axes ×
//! 2 sensors × N, K). The intervals are the fit's 95 % ones (the page shows 68.3 % intervals by
//! default; "inside the interval on ≥ 90 % of seeds" asks for a nominal level above 90 %). The
//! stricter count, seeds on which all 12 hold at once, is printed beside it: with six
//! independent 95 % intervals it is expected near 0.95⁶ ≈ 74 %, so it is reported, not asserted.
//!
//! The default test uses 2.5 h records (3.6 M samples per axis) to stay near a minute in the
//! test profile; the ROS simulator's own length, 11 000 s (4.4 M samples per axis), is the
//! `#[ignore]`d `full_length_recovery` (`cargo test --test imu_recovery -- --ignored`).
#![cfg(not(target_arch = "wasm32"))]

use gyrokit::allan::noise_model::{fit_noise_model, FitMethod, NoiseModel};
use gyrokit::allan::simulate::{simulate_gyro, GyroNoise};
use gyrokit::allan::terms::Terms;
use gyrokit::allan::{allan_deviation, AllanOptions};

const RATE: f64 = 400.0;
const SEEDS: u64 = 20;
/// (sensor, N, K) as the simulator's configuration gives them, SI units.
const SENSORS: [(&str, f64, f64); 2] =
    [("gyro", 1.888e-4, 2.557e-6), ("accel", 2.502e-3, 6.972e-5)];
const AXES: [&str; 3] = ["x", "y", "z"];

/// The fit of one axis of one seed.
fn fit(n_samples: usize, seed: u64, sensor: usize, axis: usize) -> NoiseModel {
    let (_, n, k) = SENSORS[sensor];
    let truth = GyroNoise {
        angle_random_walk: n,
        rate_random_walk: k,
        ..GyroNoise::default()
    };
    let stream = seed * 6 + (sensor * 3 + axis) as u64;
    let y = simulate_gyro(RATE, n_samples, stream, &truth).unwrap();
    let options = AllanOptions {
        confidence: Some(0.95),
        ..AllanOptions::new(RATE)
    };
    let curve = allan_deviation(&y, &options).unwrap();
    fit_noise_model(&curve, FitMethod::Weighted, Terms::splat(true)).unwrap()
}

/// Per quantity (sensor, axis, N or K): how many seeds pass; and how many seeds pass all.
fn recover(n_samples: usize) {
    let jobs: Vec<(u64, usize, usize)> = (0..SEEDS)
        .flat_map(|s| (0..2).flat_map(move |sensor| (0..3).map(move |axis| (s, sensor, axis))))
        .collect();
    // Two threads, one per core, jobs interleaved.
    let fits: Vec<((u64, usize, usize), NoiseModel)> = std::thread::scope(|scope| {
        let jobs = &jobs;
        let handles: Vec<_> = (0..2usize)
            .map(|t| {
                scope.spawn(move || {
                    jobs.iter()
                        .skip(t)
                        .step_by(2)
                        .map(|&(s, sensor, axis)| {
                            ((s, sensor, axis), fit(n_samples, s, sensor, axis))
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap())
            .collect()
    });
    // passes[sensor][axis][0: N within 3 %, 1: K covered]
    let mut passes = [[[0u32; 2]; 3]; 2];
    let mut seed_ok = vec![true; SEEDS as usize];
    let mut worst_n = [[0f64; 3]; 2];
    let mut extra = [0u32; 5];
    let mut missing_k = 0u32;
    for &((seed, sensor, axis), ref model) in &fits {
        let (_, n, k) = SENSORS[sensor];
        let t = &model.terms;
        let n_err = t
            .angle_random_walk
            .map_or(f64::INFINITY, |c| c.value / n - 1.0);
        worst_n[sensor][axis] = worst_n[sensor][axis].max(n_err.abs());
        let n_ok = n_err.abs() <= 0.03;
        let k_ok = t
            .rate_random_walk
            .is_some_and(|c| c.low <= k && k <= c.high);
        missing_k += u32::from(t.rate_random_walk.is_none());
        for (j, c) in [t.quantization, None, t.bias_instability, None, t.rate_ramp]
            .iter()
            .enumerate()
        {
            extra[j] += u32::from(c.is_some());
        }
        passes[sensor][axis][0] += u32::from(n_ok);
        passes[sensor][axis][1] += u32::from(k_ok);
        if !(n_ok && k_ok) {
            seed_ok[seed as usize] = false;
            let k_text = t.rate_random_walk.map_or("absent".to_string(), |c| {
                format!("{:.4e} [{:.4e}, {:.4e}]", c.value, c.low, c.high)
            });
            println!(
                "seed {seed} {} {}: N error {:+.2} %, K {k_text} (truth {k:e})",
                SENSORS[sensor].0,
                AXES[axis],
                100.0 * n_err
            );
        }
    }
    let need = (0.9 * SEEDS as f64).ceil() as u32;
    println!("{n_samples} samples per axis at {RATE} Hz, {SEEDS} seeds; pass needs {need}");
    let mut failed = Vec::new();
    for (sensor, (name, _, _)) in SENSORS.iter().enumerate() {
        for (axis, a) in AXES.iter().enumerate() {
            let [n_ok, k_ok] = passes[sensor][axis];
            println!(
                "{name} {a}: N within 3 % on {n_ok}/{SEEDS} (worst {:.2} %), K inside its 95 % interval on {k_ok}/{SEEDS}",
                100.0 * worst_n[sensor][axis]
            );
            if n_ok < need {
                failed.push(format!("{name} {a} N ({n_ok}/{SEEDS})"));
            }
            if k_ok < need {
                failed.push(format!("{name} {a} K ({k_ok}/{SEEDS})"));
            }
        }
    }
    let all = seed_ok.iter().filter(|&&ok| ok).count();
    println!(
        "seeds with all 12 checks at once: {all}/{SEEDS}; terms the truth lacks, fitted anyway \
         (of {} fits): Q {}, B {}, R {}; K left out: {missing_k}",
        fits.len(),
        extra[0],
        extra[2],
        extra[4]
    );
    assert!(
        failed.is_empty(),
        "below {need}/{SEEDS}: {}",
        failed.join(", ")
    );
}

#[test]
fn six_axes_recover_noise_densities_and_random_walks() {
    // 2.5 h at 400 Hz.
    recover(3_600_000);
}

/// The simulator's own length, 11 000 s; about four minutes in the test profile on two cores.
#[test]
#[ignore = "11 000 s × 6 axes × 20 seeds: minutes; run with --ignored"]
fn full_length_recovery() {
    recover(4_400_000);
}
