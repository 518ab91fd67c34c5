//! The four filters on real gyro records (issue 17, point 5): MTi-G gyro X and ADIS16405 X, Y, Z
//! from `../shared/realdata/`, read at test time and never copied into the repository (their
//! licences forbid it); skipped with a printed reason when the folder is absent.
//!
//! At the page's defaults: first difference, demeaned; the model by BIC over p ≤ 3, q ≤ 2 by
//! exact MLE on the first 10 000 values; R from eq. (27) with r = 0.1; ρ = 0.5. For each record
//! it prints the model, R and its source, each filter's output variance and the Ljung–Box
//! p-value (10 lags, p + q degrees of freedom taken) of its innovations, and asserts that all four
//! filters complete with finite outputs. Run with
//! `cargo test --release --test kalman_real -- --nocapture`.
#![cfg(not(target_arch = "wasm32"))]

use gyrokit::arma::select::select_order;
use gyrokit::arma::{fit, ArmaSpec};
use gyrokit::kalman::{
    filter_with, FilterOptions, FilterOutput, MeasurementNoise, Method, RSource,
};
use gyrokit::series::{demean, describe, difference};
use gyrokit::stats::ljung_box;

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

/// The records: name, file, column.
const RECORDS: [(&str, &str, usize); 4] = [
    ("MTi-G X", "smac_imudata_mtig_cont_imu1_gyro_x.csv", 1),
    ("ADIS X", "smac_imudata_adis16405_imu1_gyro.csv", 0),
    ("ADIS Y", "smac_imudata_adis16405_imu1_gyro.csv", 1),
    ("ADIS Z", "smac_imudata_adis16405_imu1_gyro.csv", 2),
];

fn source_name(source: RSource) -> &'static str {
    match source {
        RSource::Given => "given",
        RSource::Paper => "eq. (27), r = 0.1",
        RSource::Mle => "mle (φ, θ held)",
        RSource::MleJoint => "mle (joint)",
    }
}

#[test]
fn the_four_filters_complete_on_the_real_records_at_the_defaults() {
    if !std::path::Path::new(DIR).is_dir() {
        println!("skipped: {DIR} is absent (the real records are not part of the repository)");
        return;
    }
    println!("| record | model | R (source) | method | output variance | innovations' Ljung–Box p | repairs |");
    println!("|---|---|---|---|---|---|---|");
    for (name, file, column) in RECORDS {
        let x = match read_column(file, column) {
            Ok(x) => x,
            Err(why) => {
                println!("skipped {name}: {why}");
                continue;
            }
        };
        let prepared = demean(&difference(&x, 1).unwrap()).unwrap();
        let fit_data = &prepared[..prepared.len().min(10_000)];
        let grid = select_order(fit_data, 3, 2, &ArmaSpec::new(0, 0)).unwrap();
        let (p, q) = (grid.best.bic.p, grid.best.bic.q);
        let model = fit(fit_data, &ArmaSpec::new(p, q)).unwrap().model();
        let options = FilterOptions {
            r: MeasurementNoise::Paper { fraction: 0.1 },
            ..FilterOptions::default()
        };
        for (label, method) in [
            ("classic", Method::Classic),
            ("colored", Method::Colored),
            ("adaptive ρ=0.5", Method::Adaptive { rho: 0.5 }),
            ("exact", Method::Exact),
        ] {
            let out: FilterOutput = filter_with(&prepared, &model, method, &options)
                .unwrap_or_else(|e| panic!("{name} {label}: {e}"));
            let variance = describe(&out.estimate).unwrap().variance;
            let lb = ljung_box(&out.innovations, 10.max(p + q + 1), p + q).unwrap();
            let repairs = match (
                out.q_clipped,
                out.p_clipped,
                out.p_floored,
                out.s_floored,
                out.loop_shrunk,
            ) {
                (Some(a), Some(b), Some(c), Some(d), Some(e)) => {
                    format!(
                        "Q̂ clipped {a}, P clipped {b}, P floored {c}, S floored {d}, loop shrunk {e} \
                         (DC held {}), DC gain {:.4}",
                        out.dc_held.unwrap_or(0),
                        out.dc_gain.unwrap_or(f64::NAN)
                    )
                }
                _ => String::new(),
            };
            println!(
                "| {name} | ARMA({p},{q}) φ={:?} θ={:?} σ²={:.4e} | {:.4e} ({}) | {label} | {variance:.4e} | {:.3e} | {repairs} |",
                model.ar, model.ma, model.sigma2, out.r, source_name(out.r_source), lb.p_value
            );
            assert_eq!(out.estimate.len(), prepared.len());
            assert!(out.estimate.iter().all(|v| v.is_finite()), "{name} {label}");
            assert!(
                variance.is_finite() && lb.p_value.is_finite(),
                "{name} {label}"
            );
            assert_eq!(out.r_source, RSource::Paper);
        }
    }
}

/// `analyze`, as the page runs it at its defaults (rate 100 Hz), gives four finite filter outputs
/// on each record, Table 1 a row for each, and says where R came from.
#[test]
fn analyze_reports_four_filters_on_each_real_record() {
    use gyrokit::pipeline::{analyze, Settings};
    if !std::path::Path::new(DIR).is_dir() {
        println!("skipped: {DIR} is absent (the real records are not part of the repository)");
        return;
    }
    for (name, file, column) in RECORDS {
        let x = read_column(file, column).unwrap();
        let settings = Settings {
            rate: 100.0,
            ..Settings::default()
        };
        let report = analyze(&x, &settings, &mut |_, _| {}).unwrap();
        assert_eq!(report.r_source, RSource::Paper, "{name}");
        assert_eq!(report.filters.len(), 4, "{name}");
        for f in &report.filters {
            assert!(f.note.is_none(), "{name} {}: {:?}", f.method, f.note);
            // None is degenerate at the defaults (under the fixed 0.9999 loop bound the adaptive
            // filter on ADIS X was a near-integrator: its slow level 544 times the exact's).
            assert!(f.warning.is_none(), "{name} {}: {:?}", f.method, f.warning);
            assert_eq!(f.estimate.len(), x.len() - 1, "{name} {}", f.method);
            assert!(
                f.estimate.iter().all(|v| v.is_finite()),
                "{name} {}",
                f.method
            );
        }
        assert_eq!(report.table1.len(), 5, "{name}");
        println!(
            "{name}: ARMA({}, {}), R = {:.4e} ({:?}), Table 1 variances {:?}",
            report.fit.p,
            report.fit.q,
            report.r,
            report.r_source,
            report.table1.iter().map(|r| r.variance).collect::<Vec<_>>()
        );
    }
}

/// The page's defaults on the first 50 000 rows of ADIS16405 X (review finding 1): BIC picks
/// ARMA(1,1), φ = 0.18, θ = −0.998. Under the fixed 0.9999 loop bound the adaptive filter was a
/// near-integrator: its mean was 0.1087, 0.24 of the signal's std, its slow level 459 times the
/// exact filter's, and nothing but a neutral repair count said so. With the bound tied to the
/// optimal filter's loop its mean is within 1 % of the std and it carries no warning; Table 1
/// and Table 2 carry none either.
#[test]
fn the_adaptive_filter_is_no_integrator_on_adis_x() {
    use gyrokit::pipeline::{analyze, Settings};
    if !std::path::Path::new(DIR).is_dir() {
        println!("skipped: {DIR} is absent (the real records are not part of the repository)");
        return;
    }
    let mut x = read_column(RECORDS[1].1, RECORDS[1].2).unwrap();
    x.truncate(50_000);
    let settings = Settings {
        rate: 100.0,
        ..Settings::default()
    };
    let report = analyze(&x, &settings, &mut |_, _| {}).unwrap();
    let std = report.prepared.std;
    let adaptive = report
        .table1
        .iter()
        .find(|r| r.signal == "adaptive")
        .unwrap();
    println!(
        "ADIS X 50 000: ARMA({}, {}), adaptive mean {:.4e} ({:.2e} of the std), repairs {:?}",
        report.fit.p,
        report.fit.q,
        adaptive.mean,
        adaptive.mean.abs() / std,
        report.filters[2].repairs
    );
    assert!(adaptive.mean.abs() < 0.01 * std, "{}", adaptive.mean);
    assert!(report.filters.iter().all(|f| f.warning.is_none()));
    assert!(report.table1.iter().all(|r| r.warning.is_none()));
    assert!(report.allan.iter().all(|a| a.warning.is_none()));
}

/// R by maximum likelihood jointly with an ARMA(2,1) on the first 5000 values of MTi-G X
/// (differenced, demeaned; review finding 3). From statsmodels' ARMA(2,1) the search ended at
/// R/σ² = 7.6e-8, just above the 1e-8 floor, and was reported as a converged R = 3.3e-12,
/// though the likelihood-ratio test against R = 0 gives 0.0045 (the 5 % critical value is
/// 2.71); from gyrokit's own fit it ends at R/σ² = 4.1e-5, 2ΔlogL = 3e-9, and was reported as a
/// converged R = 1.8e-9. Either is the boundary.
#[test]
fn an_r_the_likelihood_cannot_tell_from_zero_is_the_boundary() {
    use gyrokit::kalman::estimate_r;
    if !std::path::Path::new(DIR).is_dir() {
        println!("skipped: {DIR} is absent (the real records are not part of the repository)");
        return;
    }
    let mut x = read_column(RECORDS[0].1, RECORDS[0].2).unwrap();
    x.truncate(5000);
    let z = demean(&difference(&x, 1).unwrap()).unwrap();
    let model = fit(&z, &ArmaSpec::new(2, 1)).unwrap().model();
    let r = estimate_r(&z, &model, true).unwrap();
    println!(
        "MTi-G X 5000, ARMA(2,1) joint: R = {:e} (R/σ² = {:e}), converged {}, {:?}",
        r.r,
        r.r / r.model.sigma2,
        r.converged,
        r.message
    );
    assert!(!r.converged, "R = {:e} reported as converged", r.r);
    let message = r.message.unwrap_or_default();
    assert!(message.contains("R = 0"), "{message}");
}
