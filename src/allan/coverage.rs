//! The coverage study of the Allan intervals: simulated records of pure power-law gyro noises
//! and an ADIS-like mix, the exact Allan deviation of each (`simulated_allan_variance`), and how
//! often the 68 % and 95 % intervals of each noise-identification [`Rule`] cover it, by how many
//! block means remain at the τ. `make test` runs a short version (a few seconds); the long one:
//! `cargo test --lib allan::coverage::long -- --ignored --nocapture`.

use std::collections::BTreeMap;

use crate::allan::simulate::{simulate_gyro, simulated_allan_variance, GyroNoise};
use crate::allan::uncertainty::{confidence_interval, fill_intervals_by, Rule, ONE_SIGMA};
use crate::allan::{allan_deviation, AllanOptions, DataType, Kind};

/// The confidence of the second interval checked.
const NINETY_FIVE: f64 = 0.95;

/// The noises studied, at 1 Hz: each pure power law, and a mix where white, flicker and
/// random-walk rate noise each lead over part of the τ range (as an ADIS16405's).
fn noises() -> Vec<(&'static str, GyroNoise)> {
    let none = GyroNoise::default();
    vec![
        (
            "white rate (α 0)",
            GyroNoise {
                angle_random_walk: 1.0,
                ..none
            },
        ),
        (
            "flicker rate (α −1)",
            GyroNoise {
                bias_instability: 1.0,
                ..none
            },
        ),
        (
            "random-walk rate (α −2)",
            GyroNoise {
                rate_random_walk: 1.0,
                ..none
            },
        ),
        (
            "quantization (α 2)",
            GyroNoise {
                quantization: 1.0,
                ..none
            },
        ),
        (
            "ADIS-like mix",
            GyroNoise {
                angle_random_walk: 1.0,
                bias_instability: 0.27,
                rate_random_walk: 0.01,
                ..none
            },
        ),
    ]
}

/// The bands of the number of block means at a τ.
const BANDS: [(usize, &str); 5] = [
    (100, "≥ 100"),
    (60, "60–100"),
    (30, "30–60"),
    (10, "10–30"),
    (0, "< 10"),
];

fn band_of(means: usize) -> usize {
    BANDS
        .iter()
        .position(|&(floor, _)| means >= floor)
        .unwrap_or(BANDS.len() - 1)
}

/// What one group of τ gave: records, covered at 68 % and at 95 %, Σ ln(high/low) at 68 %.
#[derive(Debug, Default, Clone, Copy)]
struct Tally {
    records: usize,
    covered: usize,
    covered_95: usize,
    log_width: f64,
    identified: usize,
}

impl Tally {
    fn share(&self) -> f64 {
        self.covered as f64 / self.records as f64
    }
    fn share_95(&self) -> f64 {
        self.covered_95 as f64 / self.records as f64
    }
}

/// The tallies of one rule on one noise: by band, and by (band, α assumed).
#[derive(Debug, Default)]
struct Study {
    by_band: BTreeMap<usize, Tally>,
    by_alpha: BTreeMap<(usize, i32), Tally>,
}

/// Runs `rules` over `records` seeded records of `n` samples of `noise` (`kind` deviation,
/// octave τ): one study per rule.
fn study(noise: &GyroNoise, n: usize, records: u64, kind: Kind, rules: &[Rule]) -> Vec<Study> {
    let mut studies: Vec<Study> = rules.iter().map(|_| Study::default()).collect();
    let options = AllanOptions {
        kind,
        confidence: None,
        ..AllanOptions::new(1.0)
    };
    for seed in 1..=records {
        let y = simulate_gyro(1.0, n, 1000 + seed, noise).unwrap();
        let bare = allan_deviation(&y, &options).unwrap();
        let ms: Vec<usize> = bare.tau.iter().map(|t| t.round() as usize).collect();
        for (rule, study) in rules.iter().zip(&mut studies) {
            let mut curve = bare.clone();
            curve.confidence = ONE_SIGMA;
            fill_intervals_by(
                &mut curve,
                &ms,
                &y,
                y.len() + 1,
                DataType::Rate,
                ONE_SIGMA,
                *rule,
            );
            for (i, &m) in ms.iter().enumerate() {
                if !curve.edf[i].is_finite() {
                    continue;
                }
                let truth = simulated_allan_variance(1.0, n, noise, m).sqrt();
                let dev = curve.dev[i];
                let (low_95, high_95) = confidence_interval(dev, curve.edf[i], NINETY_FIVE)
                    .unwrap_or((f64::NAN, f64::NAN));
                let band = band_of(n / m);
                for tally in [
                    study.by_band.entry(band).or_default(),
                    study.by_alpha.entry((band, curve.alpha[i])).or_default(),
                ] {
                    tally.records += 1;
                    tally.covered += usize::from(curve.low[i] <= truth && truth <= curve.high[i]);
                    tally.covered_95 += usize::from(low_95 <= truth && truth <= high_95);
                    tally.log_width += (curve.high[i] / curve.low[i]).ln();
                    tally.identified += usize::from(curve.alpha_identified[i]);
                }
            }
        }
    }
    studies
}

/// One line per band (and per α assumed within it, indented).
fn print(name: &str, rule: &Rule, study: &Study) {
    println!("{name} — {rule:?}");
    println!("  means    α   records  identified  68 % covers  95 % covers  high/low at 68 %");
    for (&band, tally) in &study.by_band {
        let line = |label: String, t: &Tally| {
            println!(
                "  {label:<10} {:>6}  {:>9.0} %  {:>10.1} %  {:>10.1} %  {:>10.3}",
                t.records,
                100.0 * t.identified as f64 / t.records as f64,
                100.0 * t.share(),
                100.0 * t.share_95(),
                (t.log_width / t.records as f64).exp()
            );
        };
        line(format!("{:<7} all", BANDS[band].1), tally);
        for (&(b, alpha), t) in &study.by_alpha {
            if b == band {
                line(format!("{:<7} {alpha:>2}", ""), t);
            }
        }
    }
}

/// The honesty asked of a rule: in every band of 20 τ or more the 68 % intervals cover the
/// truth at least `floor` of the time and the 95 % ones at least 85 %; in every (band, α
/// assumed) group of 20 or more, at least `floor` − 5 % and 80 % (a group is chosen by the data,
/// so its coverage is not the nominal one even under a right α). Returns the groups that fail.
fn failures(study: &Study, floor: f64) -> Vec<String> {
    let mut failed = Vec::new();
    let check = |label: String, t: &Tally, floors: (f64, f64), failed: &mut Vec<String>| {
        if t.records >= 20 && (t.share() < floors.0 || t.share_95() < floors.1) {
            failed.push(format!(
                "{label}: 68 % covers {:.1} %, 95 % covers {:.1} % of {}",
                100.0 * t.share(),
                100.0 * t.share_95(),
                t.records
            ));
        }
    };
    for (&band, t) in &study.by_band {
        check(
            format!("{} means", BANDS[band].1),
            t,
            (floor, 0.85),
            &mut failed,
        );
    }
    for (&(band, alpha), t) in &study.by_alpha {
        check(
            format!("{} means, α {alpha}", BANDS[band].1),
            t,
            (floor - 0.05, 0.8),
            &mut failed,
        );
    }
    failed
}

/// The rules compared: the rule until 2026-12-17, the widest α below 60 and 100 means, the
/// lag-1 spread at one and two standard deviations, the spread then the B1 ratio, and the
/// widest α everywhere (the width an honest rule need never exceed).
fn rules() -> Vec<Rule> {
    vec![
        Rule::Rounded { min_values: 30 },
        Rule::Rounded { min_values: 60 },
        Rule::Rounded { min_values: 100 },
        Rule::Spread {
            min_values: 30,
            z: 1.0,
        },
        Rule::Spread {
            min_values: 30,
            z: 2.0,
        },
        Rule::SpreadThenB1 {
            min_values: 30,
            z: 2.0,
        },
        Rule::Rounded {
            min_values: usize::MAX,
        },
    ]
}

#[test]
fn intervals_cover_the_truth_where_few_block_means_remain() {
    // 200 records of 2e4 samples: octave τ reach 78 block means (m = 256), 39 (m = 512) and
    // 19 (m = 1024).
    let rules = [Rule::Rounded { min_values: 30 }, Rule::DEFAULT];
    let mut failed_before = Vec::new();
    for (name, noise) in noises() {
        let studies = study(&noise, 20_000, 200, Kind::Oadev, &rules);
        for (rule, study) in rules.iter().zip(&studies) {
            print(name, rule, study);
        }
        // 58 %: nominal (68.3 %) less three standard errors of 200 records.
        let failed = failures(&studies[1], 0.58);
        assert!(failed.is_empty(), "{name}: {failed:#?}");
        failed_before.extend(
            failures(&studies[0], 0.58)
                .into_iter()
                .map(|f| format!("{name}, {f}")),
        );
    }
    // The rounded class alone (the rule until 2026-12-17) fails the same check: white rate
    // noise read as flicker phase (α 1) at 30–60 means.
    println!("the rounded rule fails: {failed_before:#?}");
    assert!(failed_before
        .iter()
        .any(|f| f.contains("white rate (α 0), 30–60 means, α 1")));
}

/// The long study: `cargo test --lib allan::coverage::long -- --ignored --nocapture`.
#[test]
#[ignore]
fn long_study_of_every_rule() {
    for (name, noise) in noises() {
        let rules = rules();
        for (rule, study) in rules
            .iter()
            .zip(study(&noise, 100_000, 300, Kind::Oadev, &rules))
        {
            print(name, rule, &study);
            let failed = failures(&study, 0.6);
            println!("  fails: {failed:?}");
        }
    }
}

/// A file of `../shared/realdata` (read at test time, never copied), or `None` with a note.
fn real_file(path: &str) -> Option<String> {
    let full = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/realdata/").to_string() + path;
    let text = if full.ends_with(".gz") {
        let out = std::process::Command::new("gzip")
            .args(["-dc", &full])
            .output()
            .ok()?;
        String::from_utf8(out.stdout).ok().filter(|t| !t.is_empty())
    } else {
        std::fs::read_to_string(&full).ok()
    };
    if text.is_none() {
        println!("skipped: {full} not readable");
    }
    text
}

/// The numbers of column `column` of a text table, lines starting with `#` (or not a number
/// there) left out.
fn column_of(text: &str, column: usize, separator: char) -> Vec<f64> {
    text.lines()
        .filter(|l| !l.starts_with('#'))
        .filter_map(|l| {
            let mut fields = l.split(separator).filter(|f| !f.trim().is_empty());
            fields.nth(column)?.trim().parse::<f64>().ok()
        })
        .collect()
}

/// The curve of `data` at averaging factors `ms` (1 Hz) with intervals by `rule`.
fn curve_by(
    data: &[f64],
    data_type: DataType,
    kind: Kind,
    ms: &[usize],
    rate: f64,
    rule: Rule,
) -> crate::allan::AllanCurve {
    let options = AllanOptions {
        kind,
        data_type,
        taus: crate::allan::Taus::Explicit(ms.iter().map(|&m| m as f64 / rate).collect()),
        confidence: None,
        ..AllanOptions::new(rate)
    };
    let mut curve = allan_deviation(data, &options).unwrap();
    let kept: Vec<usize> = curve
        .tau
        .iter()
        .map(|t| (t * rate).round() as usize)
        .collect();
    let phase_points = match data_type {
        DataType::Rate => data.len() + 1,
        DataType::Phase => data.len(),
    };
    curve.confidence = ONE_SIGMA;
    fill_intervals_by(
        &mut curve,
        &kept,
        data,
        phase_points,
        data_type,
        ONE_SIGMA,
        rule,
    );
    curve
}

/// A record of `allantools_conformance`: name, file, column, data type, and Stable32's
/// tables of it (kind, file).
type Conformance = (
    &'static str,
    &'static str,
    usize,
    DataType,
    &'static [(Kind, &'static str)],
);

/// Stable32's α (the `Alpha` column of its tables in `allantools_conformance`) against the
/// α the rule until 2026-12-17 and today's assume, and whether Stable32's lies in today's
/// `alpha_range`: printed per table, split at 30 block means.
/// `cargo test --lib allan::coverage::stable32 -- --nocapture`.
#[test]
fn stable32_alpha_against_ours() {
    let cases: [Conformance; 3] = [
        (
            "OCXO (frequency)",
            "allantools_conformance/ocxo/ocxo_frequency.txt",
            0,
            DataType::Rate,
            &[
                (
                    Kind::Adev,
                    "allantools_conformance/ocxo/stable32_adev_alltau.txt",
                ),
                (
                    Kind::Oadev,
                    "allantools_conformance/ocxo/stable32_oadev_alltau.txt",
                ),
                (
                    Kind::Mdev,
                    "allantools_conformance/ocxo/stable32_mdev_alltau.txt",
                ),
                (
                    Kind::Hdev,
                    "allantools_conformance/ocxo/stable32_hdev_alltau.txt",
                ),
                (
                    Kind::Ohdev,
                    "allantools_conformance/ocxo/stable32_ohdev_alltau.txt",
                ),
            ],
        ),
        (
            "PHASE.DAT (phase)",
            "allantools_conformance/phasedat/PHASE.DAT",
            0,
            DataType::Phase,
            &[
                (
                    Kind::Adev,
                    "allantools_conformance/phasedat/phase_dat_adev.txt",
                ),
                (
                    Kind::Oadev,
                    "allantools_conformance/phasedat/phase_dat_oadev.txt",
                ),
                (
                    Kind::Mdev,
                    "allantools_conformance/phasedat/phase_dat_mdev.txt",
                ),
                (
                    Kind::Hdev,
                    "allantools_conformance/phasedat/phase_dat_hdev.txt",
                ),
            ],
        ),
        (
            "GPS 1PPS (phase)",
            "allantools_conformance/gps/gps_1pps_phase_data.txt.gz",
            0,
            DataType::Phase,
            &[
                (
                    Kind::Adev,
                    "allantools_conformance/gps/stable32_ADEV_decade.txt",
                ),
                (
                    Kind::Oadev,
                    "allantools_conformance/gps/stable32_OADEV_octave.txt",
                ),
                (
                    Kind::Mdev,
                    "allantools_conformance/gps/stable32_MDEV_octave.txt",
                ),
                (
                    Kind::Hdev,
                    "allantools_conformance/gps/stable32_HDEV_octave.txt",
                ),
                (
                    Kind::Ohdev,
                    "allantools_conformance/gps/stable32_OHDEV_octave.txt",
                ),
            ],
        ),
    ];
    let before = Rule::Rounded { min_values: 30 };
    // (≥ 30 means, < 30): τ compared, old α agrees, new α agrees, Stable32's in the new range,
    // Stable32's in the range of the spread-then-B1 rule (its B1 class below 30 means).
    let mut totals = [[0usize; 5]; 2];
    let b1 = Rule::SpreadThenB1 {
        min_values: 30,
        z: 2.0,
    };
    for (name, data_file, column, data_type, tables) in cases {
        let Some(text) = real_file(data_file) else {
            continue;
        };
        let data = column_of(&text, column, ' ');
        for &(kind, table_file) in tables {
            let Some(table) = real_file(table_file) else {
                continue;
            };
            let rows: Vec<(usize, i32)> = table
                .lines()
                .filter(|l| !l.starts_with('#'))
                .filter_map(|l| {
                    let f: Vec<&str> = l.split_whitespace().collect();
                    Some((f.first()?.parse().ok()?, f.get(3)?.parse().ok()?))
                })
                .collect();
            let ms: Vec<usize> = rows.iter().map(|r| r.0).collect();
            let old = curve_by(&data, data_type, kind, &ms, 1.0, before);
            let new = curve_by(&data, data_type, kind, &ms, 1.0, Rule::DEFAULT);
            let with_b1 = curve_by(&data, data_type, kind, &ms, 1.0, b1);
            let mut counts = [[0usize; 5]; 2];
            for (i, tau) in new.tau.iter().enumerate() {
                let m = tau.round() as usize;
                let Some(&(_, theirs)) = rows.iter().find(|r| r.0 == m) else {
                    continue;
                };
                let means = match data_type {
                    DataType::Rate => data.len() / m,
                    DataType::Phase => data.len().div_ceil(m),
                };
                let c = &mut counts[usize::from(means < 30)];
                c[0] += 1;
                c[1] += usize::from(old.alpha[i] == theirs);
                c[2] += usize::from(new.alpha[i] == theirs);
                let [low, high] = new.alpha_range[i];
                c[3] += usize::from(low <= theirs && theirs <= high);
                let [low, high] = with_b1.alpha_range[i];
                c[4] += usize::from(low <= theirs && theirs <= high);
            }
            for (band, c) in ["≥ 30", "< 30"].iter().zip(&counts) {
                println!(
                    "{name} {kind:?} {band} means: {} τ; Stable32's α = the old rule's at {}, \
                     today's at {}, within today's range at {}, within B1's at {}",
                    c[0], c[1], c[2], c[3], c[4]
                );
            }
            for (t, c) in totals.iter_mut().zip(counts) {
                for (a, b) in t.iter_mut().zip(c) {
                    *a += b;
                }
            }
        }
    }
    println!("all tables (≥ 30, < 30 means): {totals:?}");
}

/// The long τ of the two real gyro records, before (the rounded class from 30 means) and
/// after (today's rule): τ, block means, α, range, EDF and the 68 % interval relative to the
/// deviation. `cargo test --lib allan::coverage::real_gyro -- --nocapture`.
#[test]
fn real_gyro_records_before_and_after() {
    let records = [
        ("ADIS16405 X", "smac_imudata_adis16405_imu1_gyro.csv", 0),
        ("ADIS16405 Y", "smac_imudata_adis16405_imu1_gyro.csv", 1),
        ("ADIS16405 Z", "smac_imudata_adis16405_imu1_gyro.csv", 2),
        ("MTi-G X", "smac_imudata_mtig_cont_imu1_gyro_x.csv", 1),
    ];
    let mut texts = BTreeMap::new();
    for (name, file, column) in records {
        if !texts.contains_key(file) {
            let Some(text) = real_file(file) else {
                continue;
            };
            texts.insert(file, text);
        }
        let y: Vec<f64> = column_of(&texts[file], column, ',');
        let ms: Vec<usize> = (0..20).map(|k| 1usize << k).collect();
        let old = curve_by(
            &y,
            DataType::Rate,
            Kind::Oadev,
            &ms,
            100.0,
            Rule::Rounded { min_values: 30 },
        );
        let new = curve_by(&y, DataType::Rate, Kind::Oadev, &ms, 100.0, Rule::DEFAULT);
        println!("{name}: {} samples", y.len());
        println!("      τ s  means | before: α  edf   low/dev high/dev | after: α range     edf   low/dev high/dev");
        for i in 0..new.tau.len() {
            let means = y.len() / (new.tau[i] * 100.0).round() as usize;
            if means >= 200 {
                continue;
            }
            let dev = new.dev[i];
            println!(
                "  {:>7.2} {:>6} | {:>9} {:>5.1} {:>8.3} {:>8.3} | {:>8} {:>8} {:>5.1} {:>8.3} {:>8.3}",
                new.tau[i],
                means,
                format!("{}{}", old.alpha[i], if old.alpha_identified[i] { "" } else { "*" }),
                old.edf[i],
                old.low[i] / dev,
                old.high[i] / dev,
                format!("{}{}", new.alpha[i], if new.alpha_identified[i] { "" } else { "*" }),
                format!("[{}, {}]", new.alpha_range[i][0], new.alpha_range[i][1]),
                new.edf[i],
                new.low[i] / dev,
                new.high[i] / dev,
            );
        }
    }
}

/// The non-overlapping adev (same truth, other degrees of freedom), the old rule and today's:
/// `cargo test --lib allan::coverage::adev -- --ignored --nocapture`.
#[test]
#[ignore]
fn adev_study_of_the_old_and_new_rule() {
    let rules = [Rule::Rounded { min_values: 30 }, Rule::DEFAULT];
    for (name, noise) in noises() {
        for (rule, study) in rules
            .iter()
            .zip(study(&noise, 100_000, 150, Kind::Adev, &rules))
        {
            print(name, rule, &study);
            println!("  fails: {:?}", failures(&study, 0.6));
        }
    }
}
