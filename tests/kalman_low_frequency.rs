//! The filters' low-frequency gain on the real records and on simulated ARMA records, through
//! the page's path (`analyze` at its defaults: first difference, mean removal, ARMA by BIC over
//! p ≤ 3, q ≤ 2, R of eq. (27), ρ = 0.5, guard 'floor'). For each filter it measures
//!
//! - the DC gain: how much a small constant offset c added to the prepared series moves the
//!   output's mean, divided by c (the filter run again with the same model and R);
//! - the slow level (RMS of 20 block means, as the pipeline's warning measures it) against the
//!   exact filter's and the signal's;
//! - the overlapping Allan deviation at the longest τ (geometric mean over the last three octaves)
//!   against the exact filter's and the signal's;
//! - Table 2's bias instability B and rate random walk K.
//!
//! The real records are read at test time from `../shared/realdata/` and never copied (skipped
//! with a printed reason when absent). Prints the table (`cargo test --release --test
//! kalman_low_frequency -- --nocapture`).
#![cfg(not(target_arch = "wasm32"))]

use gyrokit::allan::units::RateUnit;
use gyrokit::arma::{simulate::simulate_arma, ArmaModel};
use gyrokit::kalman::{filter_with, FilterOptions, MeasurementNoise, Method};
use gyrokit::pipeline::{analyze, Report, Settings};
use gyrokit::random::Rng;
use gyrokit::series::{demean, describe, difference};

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/realdata");

/// Column `column` of a CSV with a header line, or why not.
fn read_column(file: &str, column: usize) -> Result<Vec<f64>, String> {
    let path = format!("{DIR}/{file}");
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{path}: {e}"))?;
    text.lines()
        .skip(1)
        .map(|line| {
            line.split(',')
                .nth(column)
                .and_then(|v| v.trim().parse::<f64>().ok())
                .ok_or_else(|| format!("{path}: a row without a number in column {column}"))
        })
        .collect()
}

/// The real records: name, file, column, unit (from the header, as the page reads it).
const RECORDS: [(&str, &str, usize, RateUnit); 4] = [
    (
        "MTi-G X",
        "smac_imudata_mtig_cont_imu1_gyro_x.csv",
        1,
        RateUnit::RadPerSecond,
    ),
    (
        "ADIS X",
        "smac_imudata_adis16405_imu1_gyro.csv",
        0,
        RateUnit::DegPerSecond,
    ),
    (
        "ADIS Y",
        "smac_imudata_adis16405_imu1_gyro.csv",
        1,
        RateUnit::DegPerSecond,
    ),
    (
        "ADIS Z",
        "smac_imudata_adis16405_imu1_gyro.csv",
        2,
        RateUnit::DegPerSecond,
    ),
];

/// The RMS of the means of 20 consecutive blocks (the pipeline's slow level).
fn slow_level(y: &[f64]) -> f64 {
    let len = y.len() / 20;
    let squares: f64 = (y.chunks_exact(len).take(20))
        .map(|b| (b.iter().sum::<f64>() / len as f64).powi(2))
        .sum();
    (squares / 20.0).sqrt()
}

/// What was measured of one filter on one record.
#[derive(Debug, Clone, Copy)]
struct Measured {
    dc_gain: f64,
    level_vs_exact: f64,
    level_vs_signal: f64,
    adev_vs_exact: f64,
    adev_vs_signal: f64,
    bias_instability: f64,
    rate_random_walk: f64,
}

/// The longest-τ Allan deviation of `signal` in the report: the geometric mean over its last
/// three τ.
fn long_adev(report: &Report, signal: &str) -> f64 {
    let curve = &report
        .allan
        .iter()
        .find(|a| a.signal == signal)
        .unwrap()
        .curve;
    let last: Vec<f64> = curve.dev.iter().rev().take(3).copied().collect();
    (last.iter().map(|v| v.ln()).sum::<f64>() / last.len() as f64).exp()
}

/// Table 2's B and K of `signal` in its gyro units (NaN where the fit has none).
fn b_and_k(report: &Report, signal: &str) -> (f64, f64) {
    let entry = report.allan.iter().find(|a| a.signal == signal).unwrap();
    let value =
        |c: &Option<gyrokit::allan::units::Converted>| c.as_ref().map_or(f64::NAN, |c| c.value);
    match &entry.converted {
        Some(m) => (value(&m.bias_instability), value(&m.rate_random_walk)),
        None => (f64::NAN, f64::NAN),
    }
}

/// The DC gain of `method` on `z` (model and R as the report's): the output mean moved by a
/// constant c = 0.05 std added to z, divided by c.
fn dc_gain(z: &[f64], report: &Report, method: Method) -> f64 {
    let options = FilterOptions {
        r: MeasurementNoise::Given(report.r),
        guard: report.settings.guard,
        ..FilterOptions::default()
    };
    let c = 0.05 * describe(z).unwrap().std;
    let shifted: Vec<f64> = z.iter().map(|v| v + c).collect();
    let mean = |z: &[f64]| {
        let out = filter_with(z, &report.filter_model, method, &options).unwrap();
        describe(&out.estimate).unwrap().mean
    };
    (mean(&shifted) - mean(z)) / c
}

/// Every filter's figures on the record `x` analysed with `settings`.
fn measure(x: &[f64], settings: &Settings) -> (Report, Vec<(String, Measured)>) {
    let report = analyze(x, settings, &mut |_, _| {}).unwrap();
    let z = demean(&difference(x, settings.difference).unwrap()).unwrap();
    let exact = &report.filters[3].estimate;
    let (signal_level, exact_level) = (slow_level(&z), slow_level(exact));
    let (signal_adev, exact_adev) = (long_adev(&report, "signal"), long_adev(&report, "exact"));
    let mut rows = Vec::new();
    let (b, k) = b_and_k(&report, "signal");
    rows.push((
        "signal".to_string(),
        Measured {
            dc_gain: 1.0,
            level_vs_exact: signal_level / exact_level,
            level_vs_signal: 1.0,
            adev_vs_exact: signal_adev / exact_adev,
            adev_vs_signal: 1.0,
            bias_instability: b,
            rate_random_walk: k,
        },
    ));
    let methods = [
        Method::Classic,
        Method::Colored,
        Method::Adaptive { rho: settings.rho },
        Method::Exact,
    ];
    for (f, method) in report.filters.iter().zip(methods) {
        let level = slow_level(&f.estimate);
        let adev = long_adev(&report, &f.method);
        let (b, k) = b_and_k(&report, &f.method);
        rows.push((
            f.method.clone(),
            Measured {
                dc_gain: dc_gain(&z, &report, method),
                level_vs_exact: level / exact_level,
                level_vs_signal: level / signal_level,
                adev_vs_exact: adev / exact_adev,
                adev_vs_signal: adev / signal_adev,
                bias_instability: b,
                rate_random_walk: k,
            },
        ));
    }
    (report, rows)
}

fn print_rows(name: &str, report: &Report, rows: &[(String, Measured)]) {
    let model = &report.filter_model;
    for (signal, m) in rows {
        let filter = report.filters.iter().find(|f| &f.method == signal);
        let warned = filter.is_some_and(|f| f.warning.is_some());
        let loop_gain = filter
            .and_then(|f| f.dc_gain)
            .map_or(String::new(), |g| format!(" (loop {g:.3})"));
        println!(
            "| {name} | ARMA({},{}) φ={:.3?} θ={:.4?} | {signal} | {:.3}{loop_gain} | {:.2} / {:.2} | {:.2} / {:.2} | {:.4e} | {:.4e} | {} |",
            report.fit.p,
            report.fit.q,
            model.ar,
            model.ma,
            m.dc_gain,
            m.level_vs_exact,
            m.level_vs_signal,
            m.adev_vs_exact,
            m.adev_vs_signal,
            m.bias_instability,
            m.rate_random_walk,
            if warned { "warning" } else { "" }
        );
    }
}

fn header() {
    println!("| record | model | signal | DC gain | slow level / exact, / signal | long-τ ADEV / exact, / signal | B | K | |");
    println!("|---|---|---|---|---|---|---|---|---|");
}

fn figures<'a>(rows: &'a [(String, Measured)], signal: &str) -> &'a Measured {
    &rows.iter().find(|(s, _)| s == signal).unwrap().1
}

/// On the real records at the page's defaults the guarded adaptive filter's DC gain is within
/// [0, 1] (it was −5.6 … −8 on ADIS X, Y, Z before the DC bound), and its long-τ Allan deviation
/// within 3 times the exact filter's.
#[test]
fn the_adaptive_filter_passes_slow_content_as_an_estimate_on_the_real_records() {
    real_records(1);
}

/// The same with no difference taken (the page's `difference: 0`): the rate record itself,
/// whose slow content (bias drift) is what Table 2's B and K measure. The adaptive filter's DC
/// gain was 0.49–0.90 there before the DC bound too, and the bound does not act. A measurement
/// (the order grid on the raw records takes about 95 s): run with `--ignored`.
#[test]
#[ignore = "about 95 s: run with --ignored"]
fn the_adaptive_filter_passes_slow_content_as_an_estimate_on_the_undifferenced_records() {
    real_records(0);
}

fn real_records(difference: usize) {
    if !std::path::Path::new(DIR).is_dir() {
        println!("skipped: {DIR} is absent (the real records are not part of the repository)");
        return;
    }
    header();
    let mut failures = Vec::new();
    for (name, file, column, unit) in RECORDS {
        let x = match read_column(file, column) {
            Ok(x) => x,
            Err(why) => {
                println!("skipped {name}: {why}");
                continue;
            }
        };
        let settings = Settings {
            rate: 100.0,
            rate_unit: unit,
            difference,
            ..Settings::default()
        };
        let (report, rows) = measure(&x, &settings);
        print_rows(&format!("{name}, difference {difference}"), &report, &rows);
        let adaptive = figures(&rows, "adaptive");
        let exact = figures(&rows, "exact");
        assert!(
            (0.0..=1.0).contains(&exact.dc_gain),
            "{name}: exact {}",
            exact.dc_gain
        );
        if !(-0.05..=1.05).contains(&adaptive.dc_gain) || adaptive.adev_vs_exact > 3.0 {
            failures.push(format!("{name}: {adaptive:?}"));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// The same on simulated records: z an ARMA plus white noise (R a tenth of its variance), the
/// record its running sum, so that the page's first difference gives z back.
#[test]
fn the_adaptive_filter_passes_slow_content_as_an_estimate_on_simulated_records() {
    let models = [
        (
            "ARMA(1,1) φ=0.18 θ=−0.999",
            ArmaModel {
                ar: vec![0.18],
                ma: vec![-0.999],
                sigma2: 0.118,
            },
        ),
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
    header();
    let mut failures = Vec::new();
    for (name, model) in &models {
        let x = simulate_arma(model, 100_000, 41).unwrap();
        let r = 0.1 * describe(&x).unwrap().variance;
        let mut rng = Rng::new(42);
        let mut sum = 0.0;
        let record: Vec<f64> = std::iter::once(0.0)
            .chain(x.iter().map(|v| {
                sum += v + r.sqrt() * rng.normal();
                sum
            }))
            .collect();
        let settings = Settings {
            rate: 100.0,
            rate_unit: RateUnit::DegPerSecond,
            ..Settings::default()
        };
        let (report, rows) = measure(&record, &settings);
        print_rows(name, &report, &rows);
        let adaptive = figures(&rows, "adaptive");
        if !(-0.05..=1.05).contains(&adaptive.dc_gain) || adaptive.adev_vs_exact > 3.0 {
            failures.push(format!("{name}: {adaptive:?}"));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// The cost of the DC bound where it acts: on simulated ARMA(1,1) φ = 0.18, θ = −0.999 (the
/// page's model for ADIS16405 X) in white noise, the guarded adaptive filter's RMSE² over the
/// optimal filter's Riccati bound (true model, true R) and its DC gain (an offset of 0.05 moved
/// through the filter, as in `tests/kalman.rs`), at R = 0.002 (the offset test's) and at R a
/// tenth of the signal's variance, ρ = 0.5 and 0.9. (On ARMA(1,1) φ = 0.9, θ = 0.5, the
/// `kalman_truth` table, the bound never acts: θ > 0 makes the weights raise the DC gain.)
#[test]
fn the_dc_bound_costs_little_where_it_acts() {
    use gyrokit::kalman::{filter, riccati_bound};
    let model = ArmaModel {
        ar: vec![0.18],
        ma: vec![-0.999],
        sigma2: 0.118,
    };
    let x = simulate_arma(&model, 20_000, 17).unwrap();
    println!("| R | ρ | adaptive RMSE² / bound | DC gain (adaptive, exact) | DC held at | loop shrunk at |");
    println!("|---|---|---|---|---|---|");
    for r in [0.002, 0.1 * describe(&x).unwrap().variance] {
        let mut rng = Rng::new(18);
        let z: Vec<f64> = x.iter().map(|v| v + r.sqrt() * rng.normal()).collect();
        let bound = riccati_bound(&model, r).unwrap();
        let shifted: Vec<f64> = z.iter().map(|v| v + 0.05).collect();
        let mean = |m: Method, z: &[f64]| {
            describe(&filter(z, &model, m, r).unwrap().estimate)
                .unwrap()
                .mean
        };
        let exact_gain = (mean(Method::Exact, &shifted) - mean(Method::Exact, &z)) / 0.05;
        for rho in [0.5, 0.9] {
            let method = Method::Adaptive { rho };
            let out = filter(&z, &model, method, r).unwrap();
            let mse = (out.estimate.iter().zip(&x))
                .map(|(a, b)| (a - b).powi(2))
                .sum::<f64>()
                / x.len() as f64;
            let gain = (mean(method, &shifted) - mean(method, &z)) / 0.05;
            println!(
                "| {r:.4} | {rho} | {:.3} | {gain:.3} (loop {:?}), {exact_gain:.3} | {:?} | {:?} |",
                mse / bound,
                out.dc_gain,
                out.dc_held,
                out.loop_shrunk
            );
            assert!(
                (-0.05..=1.05).contains(&gain),
                "R {r}, ρ {rho}: DC gain {gain}"
            );
        }
    }
}
