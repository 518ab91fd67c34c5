//! The CSV reader gives the same table, or the same error, for every way of cutting the input.
//!
//! Cut into single bytes, no chunk ever holds a whole line, so everything goes through the
//! general path (csv-core); whole, the fast path takes every line it can. Equal results on the
//! same input are the proof that the two paths read the same language.
#![cfg(not(target_arch = "wasm32"))]

use gyrokit::io::csv::{parse_csv, BadRows, CsvOptions, CsvParser, CsvTable, TimeColumn};
use proptest::prelude::*;

fn parse_in_pieces(
    bytes: &[u8],
    cuts: &[usize],
    options: &CsvOptions,
) -> gyrokit::Result<CsvTable> {
    let mut parser = CsvParser::new(options.clone());
    let mut start = 0;
    for &cut in cuts {
        let cut = cut.min(bytes.len()).max(start);
        parser.push(&bytes[start..cut])?;
        start = cut;
    }
    parser.push(&bytes[start..])?;
    parser.finish()
}

/// As [`parse_in_pieces`], the rows taken out after every chunk ([`CsvParser::drain_rows`], as
/// the wasm `CsvParser` does) and put back together.
fn parse_draining(bytes: &[u8], cuts: &[usize], options: &CsvOptions) -> gyrokit::Result<CsvTable> {
    let mut parser = CsvParser::new(options.clone()).draining();
    let mut data: Vec<Vec<f64>> = Vec::new();
    let mut sink = |column: usize, values: &[f64]| {
        if column == data.len() {
            data.push(Vec::new());
        }
        data[column].extend_from_slice(values);
    };
    let mut start = 0;
    for &cut in cuts.iter().chain([&bytes.len()]) {
        let cut = cut.min(bytes.len()).max(start);
        parser.push(&bytes[start..cut])?;
        parser.drain_rows(&mut sink);
        start = cut;
    }
    let mut table = parser.finish_draining(&mut sink)?;
    assert!(
        table.data.iter().all(Vec::is_empty),
        "a drained table keeps no values"
    );
    table.data = data;
    Ok(table)
}

/// Tables are equal when their values are bit for bit equal (NaN never appears).
fn same(a: &gyrokit::Result<CsvTable>, b: &gyrokit::Result<CsvTable>) -> bool {
    match (a, b) {
        (Ok(a), Ok(b)) => {
            a.columns == b.columns
                && a.rows == b.rows
                && a.warnings == b.warnings
                && a.time_column == b.time_column
                && a.sample_rate.map(f64::to_bits) == b.sample_rate.map(f64::to_bits)
                && a.time_step.map(f64::to_bits) == b.time_step.map(f64::to_bits)
                && a.time_start == b.time_start
                && a.time_unit == b.time_unit
                && a.data.len() == b.data.len()
                && a.data.iter().zip(&b.data).all(|(x, y)| {
                    x.len() == y.len() && x.iter().zip(y).all(|(u, v)| u.to_bits() == v.to_bits())
                })
        }
        (Err(a), Err(b)) => a == b,
        _ => false,
    }
}

/// A cell as loggers and people write them, good and bad.
fn cell() -> impl Strategy<Value = String> {
    prop_oneof![
        8 => (-1e6f64..1e6).prop_map(|v| format!("{v}")),
        3 => (-1e3f64..1e3).prop_map(|v| format!("{v:e}")),
        2 => (-1e3f64..1e3).prop_map(|v| format!("{v:.3}")),
        2 => any::<i32>().prop_map(|v| v.to_string()),
        1 => any::<f64>().prop_filter("finite", |v| v.is_finite()).prop_map(|v| format!("{v:e}")),
        1 => prop::sample::select(vec![
            "+1", "-0", "1.", ".5", "1e5", "1E-5", "1e+05", "0001.5000", "12345678901234567890123",
            "9007199254740993", "1e400", "2.2250738585072011e-308", "nan", "inf", "-inf", "x", "",
            " 2.5", "2.5 ", "\t3", "\"2.5\"", "\"1,5\"", "\"\"", "1e", "--1", "0x1A", "1_000",
        ])
        .prop_map(str::to_string),
    ]
}

/// Text that looks like a gyro log: optional BOM, comments, header, CRLF, blanks, bad cells and
/// ragged rows now and then.
fn gyro_csv() -> impl Strategy<Value = Vec<u8>> {
    let delimiter = prop::sample::select(vec![",", ";", "\t", "   ", " "]);
    let row = prop::collection::vec(cell(), 2..=4);
    (
        delimiter,
        any::<bool>(),
        any::<bool>(),
        any::<bool>(),
        prop::collection::vec(row, 1..40),
        prop::collection::vec(0usize..12, 40),
    )
        .prop_map(|(d, bom, crlf, header, rows, noise)| {
            let nl = if crlf { "\r\n" } else { "\n" };
            let whitespace = d.trim().is_empty();
            let mut s = String::new();
            if bom {
                s.push('\u{feff}');
            }
            s.push_str(&format!("# gyro log{nl}"));
            if header {
                s.push_str(&["time", "Gyro X [deg/h]", "gy"].join(d));
                s.push_str(nl);
            }
            for (i, r) in rows.iter().enumerate() {
                // Whitespace mode has no quoting and no empty cells: keep those to delimiters.
                let r: Vec<String> = r
                    .iter()
                    .map(|c| {
                        if whitespace && (c.contains('"') || c.trim().is_empty()) {
                            "7".to_string()
                        } else {
                            c.clone()
                        }
                    })
                    .collect();
                match noise[i % noise.len()] {
                    0 => s.push_str(nl),
                    1 => s.push_str(&format!("# pause{nl}")),
                    2 => s.push('\r'),
                    _ => {}
                }
                s.push_str(&r.join(d));
                if noise[i % noise.len()] == 3 {
                    s.push_str(d);
                }
                s.push_str(nl);
            }
            s.into_bytes()
        })
}

/// A log whose first column is integer time stamps (ns near 1.4e18, ms since 1970, or small
/// ms), then one to three cells of [`cell`]; a stamp now and then written otherwise (as a
/// float, with a sign or blanks, quoted, bad); comments, blank lines, a lone CR, CRLF and
/// trailing delimiters between rows.
fn stamped_csv() -> impl Strategy<Value = Vec<u8>> {
    let delimiter = prop::sample::select(vec![",", ";", "\t", "   "]);
    let row = (
        -30_000i64..30_000,
        0u8..40,
        prop::collection::vec(cell(), 3),
    );
    (
        delimiter,
        0usize..3,
        any::<bool>(),
        1usize..=3,
        prop::collection::vec(row, 1..60),
        prop::collection::vec(0usize..12, 40),
    )
        .prop_map(|(d, scale, crlf, width, rows, noise)| {
            let nl = if crlf { "\r\n" } else { "\n" };
            let whitespace = d.trim().is_empty();
            let (name, base, step) = [
                ("timestamp [ns]", 1_400_000_000_000_000_000i64, 5_000_000i64),
                ("time", 1_700_000_000_000, 5),
                ("t_ms", 0, 5),
            ][scale];
            let mut s = format!("# imu{nl}{name}");
            for c in 1..=width {
                s.push_str(&format!("{d}g{c}"));
            }
            s.push_str(nl);
            for (i, (jitter, kind, cells)) in rows.iter().enumerate() {
                let stamp = base + step * i as i64 + jitter * (step / 5_000_000).max(1);
                let text = match kind {
                    0 => format!("{:e}", stamp as f64),
                    1 => format!(" {stamp}"),
                    2 => format!("+{stamp}"),
                    3 if !whitespace => format!("\"{stamp}\""),
                    4 => "x".to_string(),
                    5 => format!("{stamp}.0"),
                    _ => stamp.to_string(),
                };
                match noise[i % noise.len()] {
                    0 => s.push_str(nl),
                    1 => s.push_str(&format!("# pause{nl}")),
                    2 => s.push('\r'),
                    _ => {}
                }
                s.push_str(&text);
                for c in &cells[..width] {
                    let c = if whitespace && (c.contains('"') || c.trim().is_empty()) {
                        "7"
                    } else {
                        c
                    };
                    s.push_str(d);
                    s.push_str(c);
                }
                if noise[i % noise.len()] == 3 {
                    s.push_str(d);
                }
                s.push_str(nl);
            }
            s.into_bytes()
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1000))]

    #[test]
    fn fast_and_general_paths_agree_for_any_chunking(
        bytes in gyro_csv(),
        mut cuts in prop::collection::vec(0usize..3000, 0..12),
        skip in any::<bool>(),
        time in 0usize..4,
    ) {
        cuts.sort_unstable();
        let options = CsvOptions {
            on_bad_row: if skip { BadRows::Skip } else { BadRows::Error },
            time_column: [
                TimeColumn::ByName,
                TimeColumn::FirstIncreasing,
                TimeColumn::Named("gy".into()),
                TimeColumn::Off,
            ][time]
            .clone(),
            ..CsvOptions::default()
        };
        let whole = parse_in_pieces(&bytes, &[], &options);
        let pieces = parse_in_pieces(&bytes, &cuts, &options);
        prop_assert!(same(&whole, &pieces), "whole {:?}\npieces {:?}", whole, pieces);
        let bytewise: Vec<usize> = (0..bytes.len()).collect();
        let general = parse_in_pieces(&bytes, &bytewise, &options);
        prop_assert!(same(&whole, &general), "whole {:?}\nbyte by byte {:?}", whole, general);
        // Rows taken out after every chunk, then put back, make the same table.
        let drained = parse_draining(&bytes, &cuts, &options);
        prop_assert!(same(&whole, &drained), "whole {:?}\ndrained {:?}", whole, drained);
        // parse_csv (with its size hint) reads the same table.
        prop_assert!(same(&whole, &parse_csv(&bytes, options)));
    }

    /// Integer stamps kept exact: the same values, rate, warnings and first stamp whole, in
    /// pieces, byte by byte and drained.
    #[test]
    fn integer_stamps_agree_for_any_chunking(
        bytes in stamped_csv(),
        mut cuts in prop::collection::vec(0usize..6000, 0..12),
        skip in any::<bool>(),
    ) {
        cuts.sort_unstable();
        let options = CsvOptions {
            on_bad_row: if skip { BadRows::Skip } else { BadRows::Error },
            ..CsvOptions::default()
        };
        let whole = parse_in_pieces(&bytes, &[], &options);
        let pieces = parse_in_pieces(&bytes, &cuts, &options);
        prop_assert!(same(&whole, &pieces), "whole {:?}\npieces {:?}", whole, pieces);
        let bytewise: Vec<usize> = (0..bytes.len()).collect();
        let general = parse_in_pieces(&bytes, &bytewise, &options);
        prop_assert!(same(&whole, &general), "whole {:?}\nbyte by byte {:?}", whole, general);
        let drained = parse_draining(&bytes, &cuts, &options);
        prop_assert!(same(&whole, &drained), "whole {:?}\ndrained {:?}", whole, drained);
        prop_assert!(same(&whole, &parse_csv(&bytes, options)));
    }

    /// A fuzz test: bytes from the alphabet CSV is made of, plus a few that are not UTF-8, never
    /// panic and read the same whole and byte by byte.
    #[test]
    fn random_bytes_never_panic_and_agree(
        bytes in prop::collection::vec(
            prop::sample::select(b"0123456789.,;\t \n\r\"#e-+xE\xef\xbb\xbf\xff".to_vec()), 0..300),
        cut in 0usize..300,
    ) {
        let options = CsvOptions::default();
        let whole = parse_in_pieces(&bytes, &[], &options);
        prop_assert!(same(&whole, &parse_in_pieces(&bytes, &[cut], &options)));
        let bytewise: Vec<usize> = (0..bytes.len()).collect();
        prop_assert!(same(&whole, &parse_in_pieces(&bytes, &bytewise, &options)));
    }

    #[test]
    fn any_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..400), cut in 0usize..400) {
        let _ = parse_in_pieces(&bytes, &[cut], &CsvOptions::default());
    }
}

#[path = "common/numbers.rs"]
mod numbers;

/// Every cell reads as its correctly rounded value, whichever reader takes it.
#[test]
fn every_cell_is_its_correctly_rounded_value() {
    let (text, want) = numbers::numeric_csv(20_000, 0x9e37_79b9_7f4a_7c15);
    let table = parse_csv(&text, CsvOptions::default()).unwrap();
    assert_eq!(table.columns, ["a", "b", "c", "d"]);
    for (got, want) in table.data.iter().zip(&want) {
        assert_eq!(got.len(), want.len());
        for (row, (g, w)) in got.iter().zip(want).enumerate() {
            assert_eq!(g.to_bits(), w.to_bits(), "row {row}: {g} vs {w}");
        }
    }
}

/// Draining keeps whole what the time analysis reads at the end: the time column (by name or
/// given), or under `FirstIncreasing` every column until it stops increasing (`a` here, after
/// row 900, in a later chunk than its first).
#[test]
fn draining_keeps_what_the_time_analysis_needs() {
    use std::fmt::Write;
    let mut text = String::from("a,time,b,c\n");
    for i in 0..3000 {
        let gap = if i >= 700 { 0.05 } else { 0.0 };
        let late = if i == 1500 { 0.0003 } else { 0.0 };
        let t = f64::from(i) * 0.01 + gap + late;
        let a = if i < 900 { i } else { -i };
        writeln!(text, "{a},{t:.4},{},{}", 2 * i, (i * 7919) % 101).unwrap();
    }
    let bytes = text.as_bytes();
    let cases = [
        (TimeColumn::ByName, None),
        (TimeColumn::FirstIncreasing, None),
        (TimeColumn::Named("b".into()), Some(0.5)),
        (TimeColumn::Off, None),
    ];
    for (time_column, rate) in cases {
        for size_hint in [None, Some(bytes.len())] {
            let options = CsvOptions {
                time_column: time_column.clone(),
                size_hint,
                ..CsvOptions::default()
            };
            let whole = parse_in_pieces(bytes, &[], &options);
            assert_eq!(whole.as_ref().unwrap().sample_rate, rate);
            for chunk in [100, 4096, 1 << 16] {
                let cuts: Vec<usize> = (chunk..bytes.len()).step_by(chunk).collect();
                let drained = parse_draining(bytes, &cuts, &options);
                assert!(
                    same(&whole, &drained),
                    "{time_column:?} in chunks of {chunk}:\nwhole {whole:?}\ndrained {drained:?}"
                );
            }
        }
    }
    // The gap is reported with its row whichever way the rows went.
    let options = CsvOptions::default();
    let table = parse_draining(bytes, &[100, 5000, 40_000], &options).unwrap();
    assert_eq!(table.time_column, Some(1));
    assert!(table.warnings[0].contains("gaps") && table.warnings[0].contains("row 701"));
    let options = CsvOptions {
        time_column: TimeColumn::FirstIncreasing,
        ..options
    };
    let table = parse_draining(bytes, &[100, 5000, 40_000], &options).unwrap();
    assert_eq!(table.time_column, Some(1));
}
