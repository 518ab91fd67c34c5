//! gyrokit's identification statistics against statsmodels and scipy on stored series
//! (tests/data/identification/, made by tests/data/make_identification.py; see SOURCES.md).
//! Statistics to 1e-8 relative, p-values to 1e-4 relative; the worst deviation of each quantity
//! is printed (`cargo test --test identification_golden -- --nocapture`).
#![cfg(not(target_arch = "wasm32"))]

use common::floats;
use gyrokit::series::{describe, difference};
use gyrokit::stats::{
    acf, adf_test, jarque_bera, kpss_test, ljung_box, pacf, AdfOptions, AutoLag, KpssLags,
};
use serde_json::Value;

mod common;

const STAT_TOL: f64 = 1e-8;
const P_TOL: f64 = 1e-4;
/// Correlations near zero are compared with this absolute floor (FFT rounding is ~1e-16 of r(0)).
const ABS_FLOOR: f64 = 1e-13;
const SERIES: [&str; 6] = [
    "white",
    "ar2",
    "arma31_paper",
    "random_walk",
    "biased_gyro",
    "ar1_persistent",
];

fn load(name: &str) -> Value {
    common::load("identification", name)
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap()
}

/// Records the worst relative deviation per quantity and fails past the tolerance.
struct Check {
    worst: Vec<(String, f64, f64)>,
}

impl Check {
    fn close(&mut self, what: &str, got: f64, want: f64, tol: f64, floor: f64) {
        let error = if got == want || (got.is_nan() && want.is_nan()) {
            0.0
        } else {
            (got - want).abs() / want.abs().max(floor / tol)
        };
        assert!(
            error <= tol,
            "{what}: got {got:e}, statsmodels {want:e}, relative deviation {error:e} > {tol:e}"
        );
        let kind = what.split(' ').nth(1).unwrap_or(what);
        let kind = kind.split('[').next().unwrap_or(kind).to_string();
        match self.worst.iter_mut().find(|(k, _, _)| *k == kind) {
            Some(entry) if entry.1 < error => entry.1 = error,
            Some(_) => {}
            None => self.worst.push((kind, error, tol)),
        }
    }

    fn all(&mut self, what: &str, got: &[f64], want: &[f64], tol: f64, floor: f64) {
        assert_eq!(got.len(), want.len(), "{what}: lengths");
        for (i, (g, w)) in got.iter().zip(want).enumerate() {
            self.close(&format!("{what}[{i}]"), *g, *w, tol, floor);
        }
    }
}

#[test]
fn identification_statistics_match_statsmodels() {
    let mut check = Check { worst: Vec::new() };
    for name in SERIES {
        let g = load(name);
        let x = floats(&g["x"]);

        let d = describe(&x).unwrap();
        let gd = &g["describe"];
        assert_eq!(d.n as u64, gd["n"].as_u64().unwrap());
        for (field, got) in [
            ("mean", d.mean),
            ("variance", d.variance),
            ("std", d.std),
            ("min", d.min),
            ("max", d.max),
            ("skewness", d.skewness.unwrap()),
            ("kurtosis", d.kurtosis.unwrap()),
        ] {
            let c = format!("{name} describe.{field}");
            check.close(&c, got, num(&gd[field]), STAT_TOL, ABS_FLOOR);
        }
        let diff = difference(&x, 1).unwrap();
        check.all(
            &format!("{name} difference"),
            &diff[..50],
            &floats(&g["difference1"]),
            1e-15,
            1e-300,
        );

        let nlags = g["acf"]["nlags"].as_u64().unwrap() as usize;
        let a = acf(&x, nlags).unwrap();
        check.all(
            &format!("{name} acf"),
            &a.values,
            &floats(&g["acf"]["values"]),
            STAT_TOL,
            ABS_FLOOR,
        );
        check.all(
            &format!("{name} acf-band"),
            &a.band,
            &floats(&g["acf"]["band"]),
            STAT_TOL,
            ABS_FLOOR,
        );
        let p = pacf(&x, nlags).unwrap();
        check.all(
            &format!("{name} pacf"),
            &p.values,
            &floats(&g["pacf"]["values"]),
            STAT_TOL,
            ABS_FLOOR,
        );
        check.all(
            &format!("{name} pacf-band"),
            &p.band,
            &floats(&g["pacf"]["band"]),
            STAT_TOL,
            ABS_FLOOR,
        );

        for (key, autolag) in [
            ("AIC", AutoLag::Aic),
            ("BIC", AutoLag::Bic),
            ("t-stat", AutoLag::TStat),
        ] {
            let want = &g["adf"][key];
            let got = adf_test(
                &x,
                &AdfOptions {
                    autolag,
                    ..AdfOptions::default()
                },
            )
            .unwrap();
            assert_eq!(
                got.used_lag as u64,
                want["usedLag"].as_u64().unwrap(),
                "{name} adf {key} lag"
            );
            assert_eq!(
                got.nobs as u64,
                want["nobs"].as_u64().unwrap(),
                "{name} adf {key} nobs"
            );
            check.close(
                &format!("{name} adf.statistic"),
                got.statistic,
                num(&want["statistic"]),
                STAT_TOL,
                0.0,
            );
            check.close(
                &format!("{name} adf.pValue"),
                got.p_value,
                num(&want["pValue"]),
                P_TOL,
                1e-300,
            );
            check.close(
                &format!("{name} adf.icBest"),
                got.ic_best.unwrap(),
                num(&want["icBest"]),
                STAT_TOL,
                0.0,
            );
            let crit = &want["criticalValues"];
            let c = got.critical_values;
            for (label, value) in [("1%", c.one), ("5%", c.five), ("10%", c.ten)] {
                check.close(
                    &format!("{name} adf.critical"),
                    value,
                    num(&crit[label]),
                    1e-12,
                    0.0,
                );
            }
        }

        for (key, lags) in [("auto", KpssLags::Auto), ("legacy", KpssLags::Legacy)] {
            let want = &g["kpss"][key];
            let got = kpss_test(&x, lags).unwrap();
            assert_eq!(
                got.lags as u64,
                want["lags"].as_u64().unwrap(),
                "{name} kpss {key} lags"
            );
            check.close(
                &format!("{name} kpss.statistic"),
                got.statistic,
                num(&want["statistic"]),
                STAT_TOL,
                0.0,
            );
            check.close(
                &format!("{name} kpss.pValue"),
                got.p_value,
                num(&want["pValue"]),
                P_TOL,
                1e-300,
            );
        }

        let lb = &g["ljungBox"];
        let lags = lb["lags"].as_u64().unwrap() as usize;
        let got = ljung_box(&x, lags, 0).unwrap();
        check.all(
            &format!("{name} ljungBox.statistic"),
            &got.statistics,
            &floats(&lb["statistics"]),
            STAT_TOL,
            0.0,
        );
        check.all(
            &format!("{name} ljungBox.pValue"),
            &got.p_values,
            &floats(&lb["pValues"]),
            P_TOL,
            1e-300,
        );
        let got = ljung_box(&x, lags, 2).unwrap();
        check.all(
            &format!("{name} ljungBox.pValue"),
            &got.p_values,
            &floats(&lb["modelDf2"]["pValues"]),
            P_TOL,
            1e-300,
        );

        let jb = jarque_bera(&x).unwrap();
        let want = &g["jarqueBera"];
        check.close(
            &format!("{name} jarqueBera.statistic"),
            jb.statistic,
            num(&want["statistic"]),
            STAT_TOL,
            0.0,
        );
        check.close(
            &format!("{name} jarqueBera.pValue"),
            jb.p_value,
            num(&want["pValue"]),
            P_TOL,
            1e-300,
        );
        check.close(
            &format!("{name} jarqueBera.kurtosis"),
            jb.kurtosis,
            num(&want["kurtosis"]),
            STAT_TOL,
            0.0,
        );
    }
    println!(
        "worst relative deviation from statsmodels/scipy over {} series:",
        SERIES.len()
    );
    for (kind, error, tol) in &check.worst {
        println!("  {kind:<24} {error:.2e}  (tolerance {tol:.0e})");
    }
}
