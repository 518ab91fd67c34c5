//! The Allan-type deviations against their references: NIST SP 1065 (Riley 2008), Table 31, on
//! the NBS14 data sets (frequency data at rate 1, to 1e-6 relative: the table's seven digits),
//! and allantools on stored random series (tests/data/allan/, made by make_allan.py; to 1e-10).
#![cfg(not(target_arch = "wasm32"))]

mod common;

use gyrokit::allan::{allan_deviation, AllanOptions, DataType, Kind, Taus};

/// The 1000-point set: n₀ = 1234567890, nᵢ₊₁ = 16807 nᵢ mod 2147483647, values nᵢ/2147483647
/// for i = 0…999 (n₀ itself is the first value).
fn nbs14_1000() -> Vec<f64> {
    let mut n: u64 = 1_234_567_890;
    (0..1000)
        .map(|_| {
            let value = n as f64 / 2_147_483_647.0;
            n = 16807 * n % 2_147_483_647;
            value
        })
        .collect()
}

/// `got` and `want` side by side, once their lengths are seen to agree (a τ dropped or added
/// fails here rather than shortening the comparison, as a bare `zip` would).
fn paired<'a>(
    what: &str,
    got: &'a [f64],
    want: &'a [f64],
) -> impl Iterator<Item = (f64, f64)> + 'a {
    assert_eq!(
        got.len(),
        want.len(),
        "{what}: {} values, {} expected",
        got.len(),
        want.len()
    );
    got.iter().copied().zip(want.iter().copied())
}

fn check(data: &[f64], kind: Kind, taus: &[f64], want: &[f64]) {
    let options = AllanOptions {
        kind,
        taus: Taus::Explicit(taus.to_vec()),
        ..AllanOptions::new(1.0)
    };
    let curve = allan_deviation(data, &options).unwrap();
    assert_eq!(want.len(), taus.len(), "{kind:?}: the reference's length");
    assert_eq!(curve.tau, taus, "{kind:?}");
    for (tau, (got, want)) in curve.tau.iter().zip(paired("dev", &curve.dev, want)) {
        let e = (got - want).abs() / want;
        println!("{kind:?} τ = {tau}: {got:.7e} (SP 1065: {want:.7e}, {e:.1e})");
        assert!(e < 1e-6, "{kind:?} τ={tau}: {got} vs {want}");
    }
}

#[test]
fn nbs14_1000_point_set() {
    let y = nbs14_1000();
    let taus = [1.0, 10.0, 100.0];
    check(
        &y,
        Kind::Adev,
        &taus,
        &[2.922319e-01, 9.965736e-02, 3.897804e-02],
    );
    check(
        &y,
        Kind::Oadev,
        &taus,
        &[2.922319e-01, 9.159953e-02, 3.241343e-02],
    );
    check(
        &y,
        Kind::Mdev,
        &taus,
        &[2.922319e-01, 6.172376e-02, 2.170921e-02],
    );
    check(
        &y,
        Kind::Hdev,
        &taus,
        &[2.943883e-01, 1.052754e-01, 3.910860e-02],
    );
    check(
        &y,
        Kind::Ohdev,
        &taus,
        &[2.943883e-01, 9.581083e-02, 3.237638e-02],
    );
    check(
        &y,
        Kind::Tdev,
        &taus,
        &[1.687202e-01, 3.563623e-01, 1.253382e+00],
    );
}

#[test]
fn nbs14_10_point_set() {
    let y = [
        892.0, 809.0, 823.0, 798.0, 671.0, 644.0, 883.0, 903.0, 677.0,
    ];
    let taus = [1.0, 2.0];
    check(&y, Kind::Adev, &taus, &[91.22945, 115.8082]);
    check(&y, Kind::Oadev, &taus, &[91.22945, 85.95287]);
    check(&y, Kind::Mdev, &taus, &[91.22945, 74.78849]);
    check(&y, Kind::Hdev, &taus, &[70.80608, 116.7980]);
    check(&y, Kind::Tdev, &taus, &[52.67135, 86.35831]);
}

#[test]
fn allantools_on_stored_series() {
    let (mut worst, mut worst_interval, mut checked_intervals): (f64, f64, usize) = (0.0, 0.0, 0);
    let mut assumed = 0;
    for name in ["white_rate", "random_walk_rate", "gauss_markov"] {
        let g = common::load("allan", name);
        let y = common::floats(&g["y"]);
        let phase = common::floats(&g["phase"]);
        let rate = g["rate"].as_f64().unwrap();
        for kind in ["adev", "oadev", "mdev", "hdev", "ohdev", "tdev"] {
            for (grid, taus) in [("octave", Taus::Octave), ("decade", Taus::Decade)] {
                let want = &g[format!("{kind}_{grid}")];
                let options = AllanOptions {
                    kind: serde_json::from_value(serde_json::Value::from(kind)).unwrap(),
                    taus,
                    ..AllanOptions::new(rate)
                };
                let got = allan_deviation(&y, &options).unwrap();
                // The same record given as phase (allantools' frequency2phase) gives the same.
                let phase_options = AllanOptions {
                    data_type: DataType::Phase,
                    ..options.clone()
                };
                let from_phase = allan_deviation(&phase, &phase_options).unwrap();
                assert_eq!(got.tau, from_phase.tau, "{name} {kind} {grid} phase");
                for (a, b) in paired("dev from phase", &got.dev, &from_phase.dev) {
                    assert!(
                        (a - b).abs() <= 1e-9 * a,
                        "{name} {kind} {grid} phase: {a} vs {b}"
                    );
                }
                if want.get("edf").is_some() {
                    for (field, ours) in [("edf", &got.edf), ("low", &got.low), ("high", &got.high)]
                    {
                        for (a, b) in paired(field, ours, &common::floats(&want[field])) {
                            if a.is_nan() && b.is_nan() {
                                continue; // Greenhall's algorithm refuses, in both
                            }
                            let e = (a - b).abs() / b.abs();
                            worst_interval = worst_interval.max(e);
                            assert!(e < 1e-9, "{name} {kind} {grid} {field}: {a} vs {b} ({e:e})");
                        }
                    }
                    let alphas: Vec<i64> = want["alpha"]
                        .as_array()
                        .unwrap()
                        .iter()
                        .map(|v| v.as_i64().unwrap())
                        .collect();
                    assert_eq!(
                        got.alpha.iter().map(|&a| a as i64).collect::<Vec<_>>(),
                        alphas,
                        "{name} {kind} {grid}"
                    );
                    // The golden α is the widest interval's (its edf_greenhall) among the classes
                    // kept: those near allantools' lag-1 estimate, or all beyond 30 averages.
                    let identified: Vec<bool> = want["alphaIdentified"]
                        .as_array()
                        .unwrap()
                        .iter()
                        .map(|v| v.as_bool().unwrap())
                        .collect();
                    assert_eq!(got.alpha_identified, identified, "{name} {kind} {grid}");
                    // The classes the lag-1 estimate cannot exclude (two standard deviations).
                    let ranges: Vec<[i32; 2]> = want["alphaRange"]
                        .as_array()
                        .unwrap()
                        .iter()
                        .map(|v| [0, 1].map(|k| v[k].as_i64().unwrap() as i32))
                        .collect();
                    assert_eq!(got.alpha_range, ranges, "{name} {kind} {grid}");
                    assumed += identified.iter().filter(|&&i| !i).count();
                    checked_intervals += 1;
                }
                let counts: Vec<u64> = want["count"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|v| v.as_u64().unwrap())
                    .collect();
                assert_eq!(
                    got.count.iter().map(|&c| c as u64).collect::<Vec<_>>(),
                    counts,
                    "{name} {kind} {grid}"
                );
                for (field, ours) in [("tau", &got.tau), ("dev", &got.dev), ("error", &got.error)] {
                    for (a, b) in paired(field, ours, &common::floats(&want[field])) {
                        let e = (a - b).abs() / b.abs();
                        worst = worst.max(e);
                        assert!(
                            e < 1e-10,
                            "{name} {kind} {grid} {field}: {a} vs {b} ({e:e})"
                        );
                    }
                }
            }
        }
    }
    println!("allantools: worst relative deviation {worst:.1e} over 3 series x 6 kinds x 2 grids");
    println!("intervals (noise id, Greenhall EDF, χ²) on {checked_intervals} curves: worst {worst_interval:.1e}, {assumed} τ with α assumed");
    assert!(checked_intervals >= 15);
    assert!(assumed >= 30, "{assumed}");
}

#[test]
fn noise_identification_and_intervals_match_allantools() {
    use gyrokit::allan::uncertainty::{confidence_interval, noise_id};
    let (mut worst_rho, mut cases) = (0.0f64, 0);
    for name in ["white_rate", "random_walk_rate", "gauss_markov"] {
        let g = common::load("allan", name);
        let y = common::floats(&g["y"]);
        let phase = common::floats(&g["phase"]);
        for case in g["noiseId"].as_array().unwrap() {
            let af = case["af"].as_u64().unwrap() as usize;
            let (data, data_type) = match case["dataType"].as_str().unwrap() {
                "freq" => (&y, DataType::Rate),
                _ => (&phase, DataType::Phase),
            };
            let id = noise_id(data, af, data_type, 0, 2).unwrap();
            let what = format!("{name} af={af} {:?}", data_type);
            assert_eq!(
                id.alpha_int as i64,
                case["alphaInt"].as_i64().unwrap(),
                "{what}"
            );
            assert_eq!(id.d as u64, case["d"].as_u64().unwrap(), "{what}");
            let want_rho = case["rho"].as_f64().unwrap();
            worst_rho = worst_rho.max((id.rho - want_rho).abs());
            assert!(
                (id.rho - want_rho).abs() < 1e-9,
                "{what}: rho {} vs {want_rho}",
                id.rho
            );
            assert!(
                (id.alpha - case["alpha"].as_f64().unwrap()).abs() < 2e-9,
                "{what}"
            );
            cases += 1;
        }
    }
    let rows = common::load("allan", "confidence_intervals");
    let mut worst_ci = 0.0f64;
    for row in rows.as_array().unwrap() {
        let f = |k: &str| row[k].as_f64().unwrap();
        let (low, high) = confidence_interval(f("dev"), f("edf"), f("confidence")).unwrap();
        for (got, want) in [(low, f("low")), (high, f("high"))] {
            let e = (got - want).abs() / want;
            worst_ci = worst_ci.max(e);
            assert!(e < 1e-11, "{row}: {got} vs {want}");
        }
    }
    println!("noise id: {cases} cases, same α and d, |δ - allantools| ≤ {worst_rho:.1e}; intervals within {worst_ci:.1e}");
}

#[test]
fn greenhall_edf_matches_allantools() {
    use gyrokit::allan::edf::edf_greenhall;
    let rows = common::load("allan", "edf_greenhall");
    let (mut worst, mut compared, mut refused) = (0.0f64, 0, 0);
    for row in rows.as_array().unwrap() {
        let alpha = row["alpha"].as_i64().unwrap() as i32;
        let d = row["d"].as_u64().unwrap() as u32;
        let m = row["m"].as_f64().unwrap();
        let n = row["n"].as_f64().unwrap();
        let (ov, modified) = (
            row["overlapping"].as_bool().unwrap(),
            row["modified"].as_bool().unwrap(),
        );
        let ours = edf_greenhall(alpha, d, m, n, ov, modified);
        // allantools returns a non-positive EDF (meaningless) for records too short for m, where
        // gyrokit refuses with the reason; both count as refusals.
        match row["edf"].as_f64().filter(|&e| e > 0.0) {
            Some(want) => {
                let got = ours.unwrap_or_else(|e| panic!("{row}: {e}"));
                let e = (got - want).abs() / want.abs();
                worst = worst.max(e);
                assert!(e < 1e-10, "{row}: {got} vs {want}");
                compared += 1;
            }
            None => {
                refused += 1;
                assert!(
                    ours.is_err()
                        || !ours.as_ref().unwrap().is_finite()
                        || *ours.as_ref().unwrap() <= 0.0,
                    "{row}: allantools refuses, gyrokit gives {ours:?}"
                );
            }
        }
    }
    println!("Greenhall EDF: {compared} cases within {worst:.1e} of allantools; {refused} refused by both");
}
