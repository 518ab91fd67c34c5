//! Regression tests for the CSV cases of the adversarial report of 2026-12-16 (issue 16): each
//! failed before the fix it names. Bug numbers and case ids are the report's.
//!
//! The byte-level fuzz at the end is bounded to run in seconds; run it longer with
//! `PROPTEST_CASES=100000 cargo test --release --test csv_hostile fuzz`.
#![cfg(not(target_arch = "wasm32"))]

use gyrokit::io::csv::{parse_csv, CsvOptions, CsvParser, CsvTable, Delimiter};
use gyrokit::Error;
use proptest::prelude::*;

fn parse(text: &str) -> gyrokit::Result<CsvTable> {
    parse_csv(text.as_bytes(), CsvOptions::default())
}

fn message(e: &Error) -> String {
    e.to_string()
}

/// Bug 2 (P25, #974, #975): a very wide single line is refused before a column is made per field.
#[test]
fn wide_and_long_lines_are_refused() {
    let wide = "1.5,".repeat(20_000);
    let e = parse(&wide).unwrap_err();
    assert!(
        message(&e).contains("line 1") && message(&e).contains("10000"),
        "{e}"
    );
    let long = "1".repeat(3 << 20);
    let e = parse(&long).unwrap_err();
    assert!(
        message(&e).contains("line 1") && message(&e).contains("bytes"),
        "{e}"
    );
    let blanks = "1 ".repeat(20_000);
    let e = parse(&blanks).unwrap_err();
    assert!(message(&e).contains("line 1"), "{e}");
    // Streamed in chunks, the same.
    let mut p = CsvParser::new(CsvOptions::default());
    let mut result = Ok(());
    for chunk in wide.as_bytes().chunks(4096) {
        result = p.push(chunk);
        if result.is_err() {
            break;
        }
    }
    let e = result.and_then(|()| p.finish().map(|_| ())).unwrap_err();
    assert!(message(&e).contains("10000"), "{e}");
    let name = format!("{},x\n1,2\n", "n".repeat(5000));
    assert!(message(&parse(&name).unwrap_err()).contains("1024"));
}

/// Bug 9 (#976 and the sizeHint cases): a hint far beyond the input reserves no more than the
/// bytes pushed can hold.
#[test]
fn size_hint_is_capped_by_the_bytes_pushed() {
    let mut text = String::from("t,x\n");
    for i in 0..3000 {
        text.push_str(&format!("{},1\n", i as f64 / 100.0));
    }
    for hint in [1e10 as usize, usize::MAX / 2, usize::MAX] {
        let options = CsvOptions {
            size_hint: Some(hint),
            ..CsvOptions::default()
        };
        let mut p = CsvParser::new(options.clone());
        p.push(text.as_bytes()).unwrap();
        let expected = p.expected_rows().unwrap();
        assert!(expected < 3300, "expected rows {expected}");
        let t = p.finish().unwrap();
        assert!(t.data[1].capacity() <= 4096, "{}", t.data[1].capacity());
        let mut p = CsvParser::new(options).draining();
        p.push(text.as_bytes()).unwrap();
        assert!(p.expected_rows().unwrap() < 3300);
    }
}

/// Bug 5 (P21, P22): the time unit in the name is honoured.
#[test]
fn time_units_from_the_name() {
    for (name, step, rate, unit) in [
        ("time [ms]", 5.0, 200.0, "ms"),
        ("time_ms", 5.0, 200.0, "ms"),
        ("t_us", 5000.0, 200.0, "us"),
        ("time [µs]", 5000.0, 200.0, "us"),
        ("timestamp_ns", 5e6, 200.0, "ns"),
        ("timestamp [ns]", 5e6, 200.0, "ns"),
        ("time [s]", 0.005, 200.0, "s"),
    ] {
        let mut text = format!("{name},gx\n");
        for i in 0..10 {
            text.push_str(&format!("{},1\n", i as f64 * step));
        }
        let t = parse(&text).unwrap();
        assert_eq!(t.time_column, Some(0), "{name}");
        let r = t.sample_rate.unwrap();
        assert!((r - rate).abs() < 1e-6 * rate, "{name}: {r}");
        // The unit and the mean step are stated (the evidence the page shows).
        assert_eq!(t.time_unit, Some(unit), "{name}");
        assert!((t.time_step.unwrap() - 0.005).abs() < 1e-12, "{name}");
        assert_eq!(
            t.warnings[0],
            format!(
                "time column `{name}`: in {unit} (its name says so); mean step 0.005 s (200 Hz)"
            )
        );
    }
}

/// Bug 5: ns since the epoch without a unit are read as ns, with a warning; a rate outside
/// 1e-3 … 1e6 Hz is warned about.
#[test]
fn epoch_nanoseconds_without_unit_and_odd_rates() {
    let t = parse(
        "timestamp,gx\n1403636579758555392,1\n1403636579763555328,2\n1403636579768555520,3\n",
    )
    .unwrap();
    let r = t.sample_rate.unwrap();
    assert!((r - 200.0).abs() < 0.01, "{r}");
    assert!(
        t.warnings.iter().any(|w| w.contains("ns")),
        "{:?}",
        t.warnings
    );
    let t = parse("t,x\n0,1\n10000,2\n20000,3\n").unwrap();
    assert!(
        t.warnings.iter().any(|w| w.contains("outside 1e-3")),
        "{:?}",
        t.warnings
    );
}

/// Bug 5 (P19, P20): the EuRoC/ASL header on a `#` line.
#[test]
fn euroc_comment_header() {
    let text = "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1]\n\
                1403636579758555392,0.1,0.2\n1403636579763555328,0.2,0.3\n1403636579768555520,0.3,0.4\n";
    let t = parse(text).unwrap();
    assert_eq!(
        t.columns,
        [
            "timestamp [ns]",
            "w_RS_S_x [rad s^-1]",
            "w_RS_S_y [rad s^-1]"
        ]
    );
    assert_eq!(t.time_column, Some(0));
    assert!((t.sample_rate.unwrap() - 200.0).abs() < 0.01);
    assert!(
        t.warnings.iter().any(|w| w.contains("taken as the header")),
        "{:?}",
        t.warnings
    );
    // Two comment lines: still comments.
    let t = parse("# logger\n#a,b\n1.5,2.5\n3.5,4.5\n").unwrap();
    assert_eq!(t.columns, ["col1", "col2"]);
    // A comment with another field count: still a comment.
    let t = parse("#a,b,c\n1.5,2.5\n3.5,4.5\n").unwrap();
    assert_eq!(t.columns, ["col1", "col2"]);
}

/// Bug 10 (P12, #969, #970): one column whose name has spaces.
#[test]
fn one_column_with_spaces_in_its_name() {
    let t = parse("Gyro X [deg/h]\n0.1\n0.2\n").unwrap();
    assert_eq!(t.columns, ["Gyro X [deg/h]"]);
    assert_eq!(t.data[0], vec![0.1, 0.2]);
    let t = parse("time [s]\n0\n0.1\n").unwrap();
    assert_eq!(t.columns, ["time [s]"]);
}

/// Bug 10 (P10): tabs mixed with runs of spaces.
#[test]
fn tabs_mixed_with_spaces() {
    let t = parse("  0\t1.0e-5   -2500\n  1\t2.0e-5   -2400\n").unwrap();
    assert_eq!(t.columns, ["col1", "col2", "col3"]);
    assert_eq!(t.data[2], vec![-2500.0, -2400.0]);
    // A tab-separated header with spaces in names stays tab-separated.
    let t = parse("Gyro X\tGyro Y\n1\t2\n3\t4\n").unwrap();
    assert_eq!(t.columns, ["Gyro X", "Gyro Y"]);
}

/// Bug 10 (P13, #967, #968): lines of blanks are blank lines; an indented comment is a comment.
#[test]
fn blank_lines_and_indented_comments() {
    let t = parse("gx\n1\n   \n2\n").unwrap();
    assert_eq!(t.data[0], vec![1.0, 2.0]);
    let t = parse("a,b\n1,2\n \n3,4\n").unwrap();
    assert_eq!(t.data[1], vec![2.0, 4.0]);
    let t = parse("  # a note with spaces\na,b\n1,2\n  # pause\n3,4\n").unwrap();
    assert_eq!(t.columns, ["a", "b"]);
    assert_eq!(t.rows, 2);
    let t = parse("x y\n1 2\n   # pause\n3 4\n").unwrap();
    assert_eq!(t.rows, 2);
}

/// Bug 10 (P11, P16, #973): CR-only line endings split rows and errors name the right line.
#[test]
fn cr_only_line_endings() {
    let t = parse("x y\r1 2\r3 4\r5 6\r").unwrap();
    assert_eq!((t.rows, t.columns.len()), (3, 2));
    let t = parse("gx\r1\r2\r3\r").unwrap();
    assert_eq!(t.rows, 3);
    let e = parse("a,b\r1,2\r3,4\r5,x\r").unwrap_err();
    assert!(matches!(e, Error::BadCell { line: 4, .. }), "{e}");
    let e = parse("a b\r1 2\r3 x\r").unwrap_err();
    assert!(matches!(e, Error::BadCell { line: 3, .. }), "{e}");
    // Every chunking, the same line.
    let text = b"a,b\r1,2\r\n3,4\r5,x\r";
    for cut in 0..text.len() {
        let mut p = CsvParser::new(CsvOptions::default());
        let e = p
            .push(&text[..cut])
            .and_then(|()| p.push(&text[cut..]))
            .and_then(|()| p.finish().map(|_| ()))
            .unwrap_err();
        assert!(
            matches!(e, Error::BadCell { line: 4, .. }),
            "cut {cut}: {e}"
        );
    }
}

/// Bug 11 (P18): decimal commas and thousands separators are refused, naming the fix.
#[test]
fn decimal_commas_are_refused() {
    for text in [
        "12,5\n13,7\n14,1\n",
        "0,0123\n0,0456\n",
        "1,234.5\n2,345.25\n",
    ] {
        let e = parse(text).unwrap_err();
        assert!(message(&e).contains("decimal commas"), "{text:?}: {e}");
    }
    let options = CsvOptions {
        delimiter: Some(Delimiter::Byte(b',')),
        ..CsvOptions::default()
    };
    let t = parse_csv(b"12,5\n13,7\n", options).unwrap();
    assert_eq!(t.data[1], vec![5.0, 7.0]);
    // Two real columns of decimals are fine.
    assert!(parse("0.1,0.5\n0.2,0.7\n").is_ok());
    assert!(parse("a,b\n12,5\n13,7\n").is_ok());
}

/// Bug 12 (P23): duplicate names are made unique, with a warning.
#[test]
fn duplicate_names_are_made_unique() {
    let t = parse("gx,gx,gx (2),gx\n1,2,3,4\n").unwrap();
    assert_eq!(t.columns, ["gx", "gx (3)", "gx (2)", "gx (4)"]);
    assert!(
        t.warnings.iter().any(|w| w.contains("unique")),
        "{:?}",
        t.warnings
    );
}

/// Bug 17: delimiters and comment characters that occur inside numbers are refused.
#[test]
fn delimiters_inside_numbers_are_refused() {
    for d in [".", "-", "+", "e", "E", "5"] {
        assert!(Delimiter::from_name(d).is_err(), "{d}");
    }
    let options: Result<CsvOptions, _> = serde_json::from_str(r#"{"comment": "-"}"#);
    assert!(options.is_err());
    let options = CsvOptions {
        comment: Some(b'-'),
        ..CsvOptions::default()
    };
    let e = parse_csv(b"x\n1\n-2\n", options).unwrap_err();
    assert!(
        matches!(e, Error::InvalidOption { ref name, .. } if name == "comment"),
        "{e}"
    );
}

fn parse_chunked(bytes: &[u8], cuts: &[usize]) -> gyrokit::Result<CsvTable> {
    let mut parser = CsvParser::new(CsvOptions::default());
    let mut start = 0;
    for &cut in cuts {
        let cut = cut.min(bytes.len()).max(start);
        parser.push(&bytes[start..cut])?;
        start = cut;
    }
    parser.push(&bytes[start..])?;
    parser.finish()
}

/// Valid tables to mutate.
const SEEDS: [&str; 5] = [
    "t,gx,gy\n0,1.5,-2\n0.01,2.5,3e-3\n0.02,1,2\n",
    "# note\r\ntime [ms];x\r\n0;1\r\n5;2\r\n10;3\r\n",
    "  a   b\n 1  2\n\t3 4\n",
    "\"q\",x\n\"1\",2\n3,\"4\"\n",
    "1\n2\n3\n",
];

/// The same table (capacities aside) or the same error.
fn same(
    whole: gyrokit::Result<CsvTable>,
    pieces: gyrokit::Result<CsvTable>,
) -> Result<(), TestCaseError> {
    match (whole, pieces) {
        (Ok(a), Ok(b)) => {
            prop_assert_eq!(&a.columns, &b.columns);
            prop_assert_eq!(&a.data, &b.data);
            prop_assert_eq!(a.rows, b.rows);
            prop_assert_eq!(a.sample_rate, b.sample_rate);
            prop_assert_eq!(&a.warnings, &b.warnings);
        }
        (Err(a), Err(b)) => prop_assert_eq!(a, b),
        (a, b) => prop_assert!(false, "whole {:?}, pieces {:?}", a, b),
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Random bytes: no panic, and the same result for every chunking.
    #[test]
    fn fuzz_random_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..200),
                         cuts in proptest::collection::vec(0usize..200, 0..6)) {
        let mut cuts = cuts;
        cuts.sort_unstable();
        same(parse_csv(&bytes, CsvOptions::default()), parse_chunked(&bytes, &cuts))?;
    }

    /// Mutated valid tables: no panic; a valid one gives the same table for every chunking.
    #[test]
    fn fuzz_mutated_tables(seed in 0usize..SEEDS.len(),
                           edits in proptest::collection::vec((0usize..64, any::<u8>()), 0..4),
                           cuts in proptest::collection::vec(0usize..64, 0..6)) {
        let mut bytes = SEEDS[seed].as_bytes().to_vec();
        for (at, b) in edits {
            if !bytes.is_empty() {
                let at = at % bytes.len();
                bytes[at] = b;
            }
        }
        let mut cuts = cuts;
        cuts.sort_unstable();
        same(parse_csv(&bytes, CsvOptions::default()), parse_chunked(&bytes, &cuts))?;
    }
}

/// Whole and byte by byte, the same table or error (for the exhaustive line-end test).
fn agree(bytes: &[u8]) -> Result<(), String> {
    let whole = parse_csv(bytes, CsvOptions::default());
    let bytewise: Vec<usize> = (0..bytes.len()).collect();
    let mut cuts = vec![bytewise];
    cuts.extend((0..=bytes.len()).map(|c| vec![c]));
    for cuts in cuts {
        let pieces = parse_chunked(bytes, &cuts);
        let equal = match (&whole, &pieces) {
            (Ok(a), Ok(b)) => {
                a.columns == b.columns
                    && a.data == b.data
                    && a.rows == b.rows
                    && a.warnings == b.warnings
            }
            (Err(a), Err(b)) => a == b,
            _ => false,
        };
        if !equal {
            return Err(format!(
                "{:?} cut at {cuts:?}: whole {whole:?}, pieces {pieces:?}",
                String::from_utf8_lossy(bytes)
            ));
        }
    }
    Ok(())
}

/// A lone `\r` ends a line everywhere (comments, the header search, the counted lines, both
/// tokenizers, the fast path) and `\r\n` is one line end even when cut between its bytes: every
/// short text over a line-end alphabet, after a table start or alone, reads the same whole and in
/// pieces.
#[test]
fn line_ends_agree_exhaustively() {
    let alphabet = b"0,#\r\n x";
    let mut failures = Vec::new();
    let mut word = Vec::new();
    // Every word of up to 5 letters, as a number in base 7 with a length.
    for len in 0..=5u32 {
        for n in 0..7usize.pow(len) {
            word.clear();
            let mut k = n;
            for _ in 0..len {
                word.push(alphabet[k % 7]);
                k /= 7;
            }
            for prefix in [&b""[..], b"0\n", b"0,0\r\n", b"a b\n1 2\n"] {
                let text = [prefix, &word].concat();
                if let Err(e) = agree(&text) {
                    failures.push(e);
                }
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} disagree, first: {:?}",
        failures.len(),
        &failures[..failures.len().min(3)]
    );
    // The report's case: the comment `#` ends at its lone `\r`, the bad `.` is on line 5.
    let e = parse("0\n#\r0\r0\n.").unwrap_err();
    assert!(matches!(e, Error::BadCell { line: 5, .. }), "{e}");
}
