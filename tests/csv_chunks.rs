//! The CSV reader gives the same table, or the same error, for every way of cutting the input.
#![cfg(not(target_arch = "wasm32"))]

use gyrokit::io::csv::{parse_csv, CsvOptions, CsvParser};
use proptest::prelude::*;

fn parse_in_pieces(bytes: &[u8], cuts: &[usize]) -> gyrokit::Result<gyrokit::io::csv::CsvTable> {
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

/// Text that looks like a gyro log: optional BOM, comments, header, quoted cells, CRLF, blanks,
/// the occasional bad cell or ragged row.
fn gyro_csv() -> impl Strategy<Value = Vec<u8>> {
    let delimiter = prop::sample::select(vec![",", ";", "\t", "   "]);
    let cell = prop_oneof![
        8 => (-1e6f64..1e6).prop_map(|v| format!("{v}")),
        2 => (-1e3f64..1e3).prop_map(|v| format!("{v:e}")),
        1 => Just("\"2.5\"".to_string()),
        1 => Just("x".to_string()),
    ];
    let row = prop::collection::vec(cell, 3..=3);
    (
        delimiter,
        any::<bool>(),
        any::<bool>(),
        prop::collection::vec(row, 1..30),
        prop::collection::vec(0usize..4, 30),
    )
        .prop_map(|(d, bom, crlf, rows, noise)| {
            let nl = if crlf { "\r\n" } else { "\n" };
            let quoted_ok = d != "   ";
            let mut s = String::new();
            if bom {
                s.push('\u{feff}');
            }
            s.push_str(&format!("# gyro log{nl}time{d}Gyro X [deg/h]{d}gy{nl}"));
            for (i, r) in rows.iter().enumerate() {
                let r: Vec<String> = r
                    .iter()
                    .map(|c| {
                        if !quoted_ok && c.starts_with('"') {
                            "2.5".into()
                        } else {
                            c.clone()
                        }
                    })
                    .collect();
                match noise[i % noise.len()] {
                    0 => s.push_str(nl),
                    1 => s.push_str(&format!("# pause{nl}")),
                    _ => {}
                }
                s.push_str(&r.join(d));
                s.push_str(nl);
            }
            s.into_bytes()
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn any_chunking_gives_the_same_result(bytes in gyro_csv(), mut cuts in prop::collection::vec(0usize..2000, 0..12)) {
        cuts.sort_unstable();
        let whole = parse_csv(&bytes, CsvOptions::default());
        let pieces = parse_in_pieces(&bytes, &cuts);
        prop_assert_eq!(&whole, &pieces);
        let bytewise: Vec<usize> = (0..bytes.len()).collect();
        prop_assert_eq!(&whole, &parse_in_pieces(&bytes, &bytewise));
    }

    #[test]
    fn random_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..400), cut in 0usize..400) {
        let _ = parse_in_pieces(&bytes, &[cut]);
    }
}
