//! Issue 19 (points 1, 2 and 6), the CSV half: every column's role, axis and unit from its name,
//! and the known layouts (EuRoC/ASL, Kalibr, Sensor Logger, phyphox), on small files written
//! here in each layout's shape (the numbers are made up), and on the real records of
//! `../shared/realdata` when that folder is present (read at test time, never copied).

use gyrokit::io::columns::{Axis, Role};
use gyrokit::io::csv::{parse_csv, CsvOptions, CsvParser, CsvTable, Layout};

fn parse(text: &str) -> CsvTable {
    parse_csv(text.as_bytes(), CsvOptions::default()).unwrap()
}

fn roles(t: &CsvTable) -> Vec<Role> {
    t.info.iter().map(|i| i.role).collect()
}

fn axes(t: &CsvTable) -> Vec<Option<Axis>> {
    t.info.iter().map(|i| i.axis).collect()
}

fn units(t: &CsvTable) -> Vec<Option<&str>> {
    t.info.iter().map(|i| i.unit.as_deref()).collect()
}

fn warned(t: &CsvTable, text: &str) -> bool {
    t.warnings.iter().any(|w| w.contains(text))
}

use Axis::{X, Y, Z};
use Role::{Accel, Gyro, Other, Time};

/// Rows of `time` (from `start`, `step` apart, written by `stamp`) and `cells` after it.
fn rows(n: usize, stamp: impl Fn(usize) -> String, cells: &str) -> String {
    (0..n).map(|i| format!("{}{cells}\n", stamp(i))).collect()
}

#[test]
fn euroc() {
    let text = format!(
        "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],\
         a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n{}",
        rows(
            50,
            |i| (1_500_000_000_000_000_000u64 + 5_000_000 * i as u64).to_string(),
            ",0.01,-0.02,0.03,9.8,0.1,-0.2"
        )
    );
    let t = parse(&text);
    assert_eq!(t.layout, Some(Layout::Euroc));
    assert_eq!(roles(&t), [Time, Gyro, Gyro, Gyro, Accel, Accel, Accel]);
    assert_eq!(
        axes(&t),
        [None, Some(X), Some(Y), Some(Z), Some(X), Some(Y), Some(Z)]
    );
    assert_eq!(
        &units(&t)[1..],
        [
            Some("rad/s"),
            Some("rad/s"),
            Some("rad/s"),
            Some("m/s^2"),
            Some("m/s^2"),
            Some("m/s^2")
        ]
    );
    assert_eq!(t.time_unit, Some("ns"));
    assert_eq!(units(&t)[0], Some("s"));
    assert_eq!(t.data[0][..3], [0.0, 0.005, 0.01]);
    assert_eq!(t.sample_rate, Some(200.0));
    assert!(warned(&t, "layout: EuRoC/ASL"), "{:?}", t.warnings);
    assert!(warned(&t, "mean step 0.005 s (200 Hz)"), "{:?}", t.warnings);
}

#[test]
fn kalibr() {
    let text = format!(
        "timestamp,omega_x,omega_y,omega_z,alpha_x,alpha_y,alpha_z\n{}",
        rows(
            20,
            |i| (1_600_000_000_000_000_000u64 + 2_500_000 * i as u64).to_string(),
            ",0.1,0.2,0.3,0.4,0.5,9.7"
        )
    );
    let t = parse(&text);
    assert_eq!(t.layout, Some(Layout::Kalibr));
    assert_eq!(roles(&t), [Time, Gyro, Gyro, Gyro, Accel, Accel, Accel]);
    assert_eq!(axes(&t)[4..], [Some(X), Some(Y), Some(Z)]);
    // Kalibr means rad/s and m/s^2, but the file does not say so: not guessed.
    assert!(units(&t)[1..].iter().all(Option::is_none));
    assert_eq!(t.time_unit, Some("ns"));
    assert_eq!(t.sample_rate, Some(400.0));
    assert!(warned(&t, "layout: Kalibr"), "{:?}", t.warnings);
    assert!(warned(&t, "name no unit"), "{:?}", t.warnings);
}

#[test]
fn sensor_logger() {
    let body = rows(
        30,
        |i| {
            format!(
                "{},{}",
                1_698_000_000_123_456_789u64 + 10_000_000 * i as u64,
                i as f64 * 0.01
            )
        },
        ",0.003,-0.002,0.001",
    );
    let text = format!("time,seconds_elapsed,z,y,x\n{body}");
    // No cue: the axes are known, the sensor is asked for.
    let t = parse(&text);
    assert_eq!(t.layout, Some(Layout::SensorLogger));
    assert_eq!(roles(&t), [Time, Time, Other, Other, Other]);
    assert_eq!(axes(&t), [None, None, Some(Z), Some(Y), Some(X)]);
    assert_eq!(units(&t)[1], Some("s"));
    assert!(warned(&t, "which sensor"), "{:?}", t.warnings);
    assert_eq!(t.time_column, Some(0));
    assert_eq!(t.time_unit, Some("ns"));
    assert_eq!(t.sample_rate, Some(100.0));
    // The file name is the cue.
    for (file, role) in [("Gyroscope.csv", Gyro), ("Accelerometer.csv", Accel)] {
        let options = CsvOptions {
            file_name: Some(file.into()),
            ..CsvOptions::default()
        };
        let t = parse_csv(text.as_bytes(), options).unwrap();
        assert_eq!(roles(&t)[2..], [role, role, role], "{file}");
        assert_eq!(axes(&t)[2..], [Some(Z), Some(Y), Some(X)]);
        assert!(units(&t)[2..].iter().all(Option::is_none));
        assert!(!warned(&t, "which sensor"), "{:?}", t.warnings);
    }
    let options = CsvOptions {
        file_name: Some("Gravity.csv".into()),
        ..CsvOptions::default()
    };
    let t = parse_csv(text.as_bytes(), options).unwrap();
    assert_eq!(roles(&t)[2..], [Other, Other, Other]);
    assert!(warned(&t, "which sensor"), "{:?}", t.warnings);
}

#[test]
fn phyphox_semicolons_and_decimal_commas() {
    let header = "\"Time (s)\";\"Gyroscope x (rad/s)\";\"Gyroscope y (rad/s)\";\
                  \"Gyroscope z (rad/s)\";\"Absolute (rad/s)\"\n";
    let body = rows(
        40,
        |i| format!("{},{:02}", i / 100, i % 100),
        ";1,5E-2;-2,25E-3;0;1,5E-2",
    );
    let text = format!("{header}{body}");
    for (name, t) in [
        ("whole", parse(&text)),
        ("chunked", {
            let mut p = CsvParser::new(CsvOptions::default());
            for piece in text.as_bytes().chunks(7) {
                p.push(piece).unwrap();
            }
            p.finish().unwrap()
        }),
    ] {
        assert_eq!(t.layout, Some(Layout::Phyphox), "{name}");
        assert_eq!(roles(&t), [Time, Gyro, Gyro, Gyro, Other], "{name}");
        assert_eq!(axes(&t), [None, Some(X), Some(Y), Some(Z), None]);
        assert_eq!(units(&t)[1..4], [Some("rad/s"); 3]);
        assert_eq!(t.data[1][0], 1.5e-2);
        assert_eq!(t.data[2][0], -2.25e-3);
        assert!((t.sample_rate.unwrap() - 100.0).abs() < 1e-6, "{name}");
        assert!(warned(&t, "layout: phyphox"), "{:?}", t.warnings);
        assert!(warned(&t, "decimal comma"), "{:?}", t.warnings);
    }
    // A comma and a point in one number (a thousands separator?) is refused.
    assert!(parse_csv(b"a;b\n1,2.5;3\n", CsvOptions::default()).is_err());
    // A headerless ';' file of decimal commas is data, not a header.
    let t = parse("0,5;1,25\n1,5;2\n");
    assert_eq!(t.columns, ["col1", "col2"]);
    assert_eq!(t.data, vec![vec![0.5, 1.5], vec![1.25, 2.0]]);
}

#[test]
fn generic_names_units_and_increments() {
    let t = parse("time [s],gyro_x_dps,gyro_y [deg/h],acc_z_mps2,temp\n0,1,2,3,4\n0.01,1,2,3,4\n");
    assert_eq!(t.layout, None);
    assert_eq!(roles(&t), [Time, Gyro, Gyro, Accel, Other]);
    assert_eq!(
        units(&t),
        [Some("s"), Some("deg/s"), Some("deg/h"), Some("m/s^2"), None]
    );
    // Increments: the unit when tagged, the word "increment" in a warning.
    let t = parse("t,dtheta_x [rad],delta_angle_y,dv_z_mps,delta_vel_x\n0,1,2,3,4\n1,1,2,3,4\n");
    assert_eq!(roles(&t), [Time, Gyro, Gyro, Accel, Accel]);
    assert_eq!(units(&t)[1..], [Some("rad"), None, Some("m/s"), None]);
    assert!(warned(&t, "increments"), "{:?}", t.warnings);
    // A unit that does not fit the column is not used, and said.
    let t = parse("gx [m/s^2],ax\n1,2\n");
    assert_eq!(units(&t), [None, None]);
    assert!(warned(&t, "does not fit"), "{:?}", t.warnings);
    // Bare axes without a cue ask; with a unit tag they are told.
    let t = parse("x,y,z\n1,2,3\n");
    assert_eq!(roles(&t), [Other, Other, Other]);
    assert!(warned(&t, "which sensor"), "{:?}", t.warnings);
    let t = parse("x [rad/s],y [g]\n1,2\n");
    assert_eq!(roles(&t), [Gyro, Accel]);
    // Headerless: nothing known.
    let t = parse("1.5,2\n3,4\n");
    assert_eq!(roles(&t), [Other, Other]);
    assert!(t.info.iter().all(|i| i.axis.is_none() && i.unit.is_none()));
}

#[test]
fn serialised_like_a_log_table() {
    let t = parse("time [s],gx [rad/s],x\n0,1,2\n0.5,1,2\n");
    let json = serde_json::to_value(&t).unwrap();
    assert_eq!(json["roles"], serde_json::json!(["time", "gyro", "other"]));
    assert_eq!(json["axes"], serde_json::json!([null, "x", "x"]));
    assert_eq!(json["units"], serde_json::json!(["s", "rad/s", null]));
    assert_eq!(json["layout"], serde_json::Value::Null);
    assert_eq!(json["timeUnit"], "s");
    assert_eq!(json["timeStep"], 0.5);
    let t = parse("timestamp,omega_x,alpha_x\n0,1,2\n1,1,2\n");
    assert_eq!(serde_json::to_value(&t).unwrap()["layout"], "kalibr");
}

/// The real records (see `../shared/realdata/SOURCES.md`), read at test time.
#[test]
fn real_records() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/realdata");
    let read = |file: &str| match std::fs::read(format!("{dir}/{file}")) {
        Ok(bytes) => Some(parse_csv(&bytes, CsvOptions::default()).unwrap()),
        Err(e) => {
            println!("skipped {file}: {dir} is not readable here ({e})");
            None
        }
    };
    // ADIS16405, gyro only, deg/s in the names, no time column.
    if let Some(t) = read("smac_imudata_adis16405_imu1_gyro.csv") {
        assert_eq!(roles(&t), [Gyro, Gyro, Gyro]);
        assert_eq!(axes(&t), [Some(X), Some(Y), Some(Z)]);
        assert_eq!(units(&t), [Some("deg/s"); 3]);
        assert_eq!((t.layout, t.time_column, t.sample_rate), (None, None, None));
    }
    // Xsens MTi-G gyro x, rad/s in the name, a time column in s at 100 Hz.
    if let Some(t) = read("smac_imudata_mtig_cont_imu1_gyro_x.csv") {
        assert_eq!(roles(&t), [Time, Gyro]);
        assert_eq!(axes(&t), [None, Some(X)]);
        assert_eq!(units(&t), [Some("s"), Some("rad/s")]);
        assert_eq!(t.layout, None);
        assert_eq!(t.time_unit, Some("s"));
        assert!((t.sample_rate.unwrap() - 100.0).abs() < 1e-6);
        assert!(warned(&t, "(its name says so)"), "{:?}", t.warnings);
    }
}

/// Rows taken out after every `chunk` bytes (as the wasm `CsvParser` does), put back together.
fn parse_draining(bytes: &[u8], chunk: usize) -> CsvTable {
    let mut parser = CsvParser::new(CsvOptions::default()).draining();
    let mut data: Vec<Vec<f64>> = Vec::new();
    let mut sink = |column: usize, values: &[f64]| {
        if column == data.len() {
            data.push(Vec::new());
        }
        data[column].extend_from_slice(values);
    };
    for piece in bytes.chunks(chunk) {
        parser.push(piece).unwrap();
        parser.drain_rows(&mut sink);
    }
    let mut table = parser.finish_draining(&mut sink).unwrap();
    table.data = data;
    table
}

/// Nanosecond stamps exceed 2^53: read as integers, differenced exactly; the time column is
/// seconds from the first stamp, the same whole, in pieces and drained.
#[test]
fn nanosecond_stamps_keep_their_precision() {
    let first = 1_700_000_000_000_000_000i64;
    // A 1 ns jitter every other row: invisible to a float (its step there is 256 ns).
    let stamps: Vec<i64> = (0..300).map(|i| first + 5_000_000 * i + i % 2).collect();
    let text: String = std::iter::once("timestamp,gx [rad/s]\n".to_owned())
        .chain(stamps.iter().map(|s| format!("{s},0.5\n")))
        .collect();
    let t = parse(&text);
    assert_eq!(t.time_unit, Some("ns"));
    assert_eq!(t.time_start.as_deref(), Some("1700000000000000000"));
    assert_eq!(units(&t)[0], Some("s"));
    for (i, &s) in stamps.iter().enumerate() {
        assert_eq!(t.data[0][i], (s - first) as f64 / 1e9, "row {i}");
    }
    let span = (stamps[299] - first) as f64;
    assert_eq!(t.sample_rate, Some(1e9 / (span / 299.0)));
    for table in [
        parse_draining(text.as_bytes(), 1000),
        parse_draining(text.as_bytes(), 7),
    ] {
        assert_eq!(table.data, t.data);
        assert_eq!(table.sample_rate, t.sample_rate);
        assert_eq!(table.warnings, t.warnings);
        assert_eq!(table.time_start, t.time_start);
    }
    // One stamp written as a float: the rows before it stay exact, the rest come from the
    // values; the same whole and drained.
    let text = text.replacen("1700000000750000000,", "1.70000000075e18,", 1);
    let t = parse(&text);
    assert_eq!(t.data[0][149], (stamps[149] - first) as f64 / 1e9);
    for chunk in [5, 64, 100_000] {
        let d = parse_draining(text.as_bytes(), chunk);
        assert_eq!(
            (&d.data, d.sample_rate),
            (&t.data, t.sample_rate),
            "{chunk}"
        );
    }
    // Milliseconds and microseconds by name, floats: seconds from the first stamp too.
    let t = parse("time [ms],gx\n1000.5,1\n1005.5,1\n1010.5,1\n");
    assert_eq!(t.data[0], vec![0.0, 0.005, 0.01]);
    assert_eq!(t.time_start.as_deref(), Some("1000.5"));
    assert_eq!(t.sample_rate, Some(200.0));
    // Seconds stay as written.
    let t = parse("time,gx\n10,1\n10.5,1\n");
    assert_eq!((t.data[0].clone(), t.time_start), (vec![10.0, 10.5], None));
}

/// Every way of reading `text` in pieces: drained after every piece (as the wasm `CsvParser`
/// does) and pushed whole-kept, for several piece sizes; each must give `whole`.
fn assert_chunked_agree(text: &str, whole: &CsvTable) {
    for chunk in [1, 3, 7, 64, 1000, 4096, text.len()] {
        let drained = parse_draining(text.as_bytes(), chunk);
        assert_eq!(&drained, whole, "drained, pieces of {chunk} bytes");
        let mut parser = CsvParser::new(CsvOptions::default());
        for piece in text.as_bytes().chunks(chunk) {
            parser.push(piece).unwrap();
        }
        assert_eq!(&parser.finish().unwrap(), whole, "pieces of {chunk} bytes");
    }
}

/// The EuRoC layout's header over `stamps` (ns), one gyro and accelerometer row each.
fn euroc_text(stamps: &[i64]) -> String {
    let header = "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],\
                  a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n";
    std::iter::once(header.to_owned())
        .chain(
            stamps
                .iter()
                .map(|s| format!("{s},-0.0013,0.0201,0.0768,9.0589,0.3840,-3.3524\n")),
        )
        .collect()
}

/// The ulp of an f64 at `x` (> 0): the distance to the next one up.
fn ulp(x: f64) -> f64 {
    f64::from_bits(x.to_bits() + 1) - x
}

/// A 200 Hz EuRoC-style record at 1.4e18 ns: an f64 holds those stamps only to 256 ns, so read
/// as floats no step would be 5 000 000 ns. Read as integers: the rate is exactly 200 Hz and
/// every time value is exactly i / 200 s.
#[test]
fn euroc_200_hz_at_1_4e18_ns() {
    let first: i64 = 1_400_000_000_000_000_123;
    let n = 2000;
    let stamps: Vec<i64> = (0..n).map(|i| first + 5_000_000 * i).collect();
    // What an f64 read would give: every step off by a multiple of 256 ns.
    assert_eq!(ulp(first as f64), 256.0);
    let float_steps: Vec<f64> = stamps
        .windows(2)
        .map(|w| w[1] as f64 - w[0] as f64)
        .collect();
    assert!(
        float_steps.iter().all(|&s| s != 5e6),
        "{:?}",
        &float_steps[..4]
    );
    assert!(float_steps.contains(&4_999_936.0) && float_steps.contains(&5_000_192.0));

    let text = euroc_text(&stamps);
    let t = parse(&text);
    assert_eq!(t.layout, Some(Layout::Euroc));
    assert_eq!((t.time_column, t.time_unit), (Some(0), Some("ns")));
    assert_eq!(t.time_start, Some(first.to_string()));
    assert_eq!(t.sample_rate, Some(200.0));
    assert_eq!(t.time_step, Some(0.005));
    let expected: Vec<f64> = (0..n).map(|i| i as f64 / 200.0).collect();
    assert_eq!(t.data[0], expected);
    assert_eq!(units(&t)[0], Some("s"));
    assert!(warned(&t, "mean step 0.005 s (200 Hz)"), "{:?}", t.warnings);
    assert!(
        warned(&t, "exact integer differences of the stamps"),
        "{:?}",
        t.warnings
    );
    assert!(!warned(&t, "irregular"), "{:?}", t.warnings);
    let json = serde_json::to_value(&t).unwrap();
    assert_eq!(json["timeStart"], "1400000000000000123");
    assert_eq!(json["sampleRate"], 200.0);
    assert_chunked_agree(&text, &t);
}

/// A small deterministic generator (the stamps' jitter).
fn jitter(seed: &mut u64, amplitude: i64) -> i64 {
    *seed = seed
        .wrapping_mul(6_364_136_223_846_793_005)
        .wrapping_add(1_442_695_040_888_963_407);
    ((*seed >> 33) as i64 % (2 * amplitude + 1)) - amplitude
}

/// Jittered ns stamps: the values, the rate and the warnings all from the integer differences,
/// and the same in pieces. A 100 ns step that an f64 read would see as no step at all is an
/// irregular step, not time going backwards; a real gap and a real step back are named by row.
#[test]
fn jittered_ns_stamps() {
    let first: i64 = 1_400_000_000_000_000_000;
    let n: i64 = 3000;
    let mut seed = 19;
    // ±20 µs around a 5 ms step: no step more than 1 % off the median.
    let stamps: Vec<i64> = (0..n)
        .map(|i| first + 5_000_000 * i + jitter(&mut seed, 20_000))
        .collect();
    let exact = |t: &CsvTable, stamps: &[i64]| {
        for (i, &s) in stamps.iter().enumerate() {
            assert_eq!(t.data[0][i], (s - stamps[0]) as f64 / 1e9, "row {i}");
        }
    };
    let text = euroc_text(&stamps);
    let t = parse(&text);
    exact(&t, &stamps);
    let span = (stamps[stamps.len() - 1] - stamps[0]) as f64;
    let rate = 1e9 / (span / (n - 1) as f64);
    assert_eq!(t.sample_rate, Some(rate));
    assert!((rate - 200.0).abs() < 1e-2, "{rate}");
    assert!(!warned(&t, "irregular"), "{:?}", t.warnings);
    assert_chunked_agree(&text, &t);

    // A pair 100 ns apart that rounds to one f64 (ulp 256): irregular, with a rate.
    let k = 1500;
    let mut pair = stamps.clone();
    pair[k] = pair[k] / 256 * 256 + 10;
    pair.insert(k + 1, pair[k] + 100);
    assert_eq!(pair[k] as f64, pair[k + 1] as f64);
    let text = euroc_text(&pair);
    let t = parse(&text);
    exact(&t, &pair);
    assert!(t.data[0][k + 1] > t.data[0][k]);
    assert!(!warned(&t, "does not increase"), "{:?}", t.warnings);
    assert!(warned(&t, "irregular steps"), "{:?}", t.warnings);
    assert!(warned(&t, &format!("row {}", k + 2)), "{:?}", t.warnings);
    assert!(t.sample_rate.is_some());
    assert_chunked_agree(&text, &t);

    // A gap of three samples after data row 2000, then a step back at row 2500.
    let mut gapped = stamps.clone();
    gapped[2000..].iter_mut().for_each(|s| *s += 15_000_000);
    let text = euroc_text(&gapped);
    let t = parse(&text);
    exact(&t, &gapped);
    assert_eq!(t.sample_rate, None);
    assert!(warned(&t, "has gaps"), "{:?}", t.warnings);
    assert!(
        warned(&t, " s) at row 2001; no sample rate"),
        "{:?}",
        t.warnings
    );
    assert_chunked_agree(&text, &t);
    let mut back = stamps.clone();
    back.swap(2499, 2500);
    let text = euroc_text(&back);
    let t = parse(&text);
    exact(&t, &back);
    assert_eq!(t.sample_rate, None);
    assert!(
        warned(&t, "does not increase at row 2501"),
        "{:?}",
        t.warnings
    );
    assert_chunked_agree(&text, &t);
}

/// Sensor Logger's ns-epoch `time` (no unit in the name): ns from its magnitude, exact; the
/// `seconds_elapsed` column beside it is left as written.
#[test]
fn sensor_logger_ns_epoch_exact() {
    let first: i64 = 1_700_000_000_123_456_789;
    let stamps: Vec<i64> = (0..500).map(|i| first + 10_000_000 * i).collect();
    let text: String = std::iter::once("time,seconds_elapsed,z,y,x\n".to_owned())
        .chain(
            stamps
                .iter()
                .enumerate()
                .map(|(i, s)| format!("{s},{},0.001,-0.002,0.003\n", i as f64 * 0.01 + 0.0123)),
        )
        .collect();
    let t = parse(&text);
    assert_eq!((t.time_column, t.time_unit), (Some(0), Some("ns")));
    assert_eq!(t.time_start, Some(first.to_string()));
    assert_eq!(t.sample_rate, Some(100.0));
    let expected: Vec<f64> = (0..500).map(|i| i as f64 / 100.0).collect();
    assert_eq!(t.data[0], expected);
    assert_eq!(t.data[1][1], 0.01 + 0.0123);
    assert!(warned(&t, "is a count since 1970"), "{:?}", t.warnings);
    assert_chunked_agree(&text, &t);
}

/// Where the stamps are not all integers, or are in seconds, nothing is claimed exact.
#[test]
fn stamps_that_are_not_integers() {
    // Integer ms stamps that turn fractional at row 3: the rows before are exact, the rest
    // from their values; stated.
    let t = parse("time [ms],gx\n1000,1\n1005,1\n1010.5,1\n1015,1\n");
    assert_eq!(t.data[0], vec![0.0, 0.005, 0.0105, 0.015]);
    assert_eq!(t.time_start.as_deref(), Some("1000"));
    assert!(warned(&t, "not all integers"), "{:?}", t.warnings);
    // Integer seconds are kept as written (and not held as integers).
    let t = parse("time,gx\n100,1\n101,1\n102,1\n");
    assert_eq!(
        (t.data[0].clone(), t.time_start),
        (vec![100.0, 101.0, 102.0], None)
    );
    assert_eq!(t.sample_rate, Some(1.0));
    // A stamp beyond i64 is read as a float; an exponent too.
    let t = parse("t_ns,gx\n1e18,1\n1.000000000005e18,1\n");
    assert_eq!(t.data[0], vec![0.0, (1.000000000005e18 - 1e18) / 1e9]);
    assert!(warned(&t, "not all integers"), "{:?}", t.warnings);
    let t = parse("t_ns,gx\n9223372036854775808,1\n9223372036859775808,1\n");
    assert_eq!(t.time_start.as_deref(), Some("9223372036854776000"));
    assert!(warned(&t, "not all integers"), "{:?}", t.warnings);
    // Negative and signed integer stamps are integers too.
    let t = parse("t_us,gx\n-5000,1\n+0,1\n5000,1\n");
    assert_eq!(t.data[0], vec![0.0, 0.005, 0.01]);
    assert_eq!(t.time_start.as_deref(), Some("-5000"));
    assert_eq!(t.sample_rate, Some(200.0));
}

/// Real EuRoC-style or phone records with ms/µs/ns stamps under `../shared/realdata`, if any
/// (read at test time; skipped when there are none): the values, the rate and the first stamp
/// against the stamps read here as integers, and chunked equal to whole.
#[test]
fn real_integer_stamped_records() {
    let dir = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/realdata"));
    let mut files = Vec::new();
    let mut pending = vec![dir.to_path_buf()];
    while let Some(d) = pending.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else {
            continue;
        };
        for entry in entries.flatten() {
            let path = entry.path();
            if path.is_dir() {
                pending.push(path);
            } else if path
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("csv"))
            {
                files.push(path);
            }
        }
    }
    files.sort();
    let mut checked = 0;
    for path in &files {
        let bytes = std::fs::read(path).unwrap();
        let t = parse_csv(&bytes, CsvOptions::default()).unwrap();
        let (Some(k), Some(start)) = (t.time_column, t.time_start.as_deref()) else {
            continue;
        };
        let unit = t.time_unit.unwrap();
        let per_second = match unit {
            "ms" => 1e3,
            "us" => 1e6,
            "ns" => 1e9,
            other => panic!("{other}"),
        };
        // The stamps as integers, from the lines whose field k is one.
        let text = String::from_utf8_lossy(&bytes);
        let delimiter = if text.lines().nth(1).is_some_and(|l| l.contains(';')) {
            ';'
        } else {
            ','
        };
        let stamps: Vec<i64> = text
            .lines()
            .filter_map(|l| l.split(delimiter).nth(k))
            .filter_map(|f| f.trim().trim_matches('"').parse().ok())
            .collect();
        println!(
            "{}: {} rows, stamps in {unit} from {start}, rate {:?} Hz, layout {:?}",
            path.display(),
            t.rows,
            t.sample_rate,
            t.layout
        );
        if stamps.len() == t.rows {
            assert_eq!(start, stamps[0].to_string());
            for (i, &s) in stamps.iter().enumerate() {
                assert_eq!(
                    t.data[k][i],
                    (s - stamps[0]) as f64 / per_second,
                    "{path:?} row {i}"
                );
            }
            if let Some(rate) = t.sample_rate {
                let span = (stamps[stamps.len() - 1] - stamps[0]) as f64;
                assert_eq!(rate, per_second / (span / (t.rows - 1) as f64));
            }
        }
        let text = std::str::from_utf8(&bytes).unwrap();
        for chunk in [4096, 1 << 16] {
            assert_eq!(parse_draining(text.as_bytes(), chunk), t, "{path:?}");
        }
        checked += 1;
    }
    if checked == 0 {
        println!(
            "skipped: no record with ms, µs or ns stamps under {} ({} CSV files)",
            dir.display(),
            files.len()
        );
    }
}

/// A headerless file whose first column is named as the time column: converted too.
#[test]
fn headerless_named_time_column() {
    let options = CsvOptions {
        time_column: gyrokit::io::csv::TimeColumn::Named("col1".into()),
        ..CsvOptions::default()
    };
    let text = "1400000000000000123,1,0.5\n1400000000005000123,2,0.5\n1400000000010000123,3,0.5\n";
    let t = parse_csv(text.as_bytes(), options).unwrap();
    assert_eq!((t.time_column, t.time_unit), (Some(0), Some("ns")));
    assert_eq!(t.data[0], vec![0.0, 0.005, 0.01]);
    assert_eq!(t.sample_rate, Some(200.0));
    assert_eq!(t.time_start.as_deref(), Some("1400000000000000123"));
}

#[test]
fn repeated_names_keep_their_role_and_unit() {
    // Two columns named alike are made unique (`… (2)`), and both keep what the header says.
    let t = parse("t,gx [deg/h],gx [deg/h]\n0,1,2\n0.1,1,2\n0.2,1,2\n");
    assert_eq!(t.columns[2], "gx [deg/h] (2)");
    assert_eq!(roles(&t), [Time, Gyro, Gyro]);
    assert_eq!(units(&t)[1..], [Some("deg/h"), Some("deg/h")]);
    assert!(warned(&t, "made unique"));
}

#[test]
fn a_blank_separated_header_with_spaces_in_its_names() {
    // Names with single blanks, two blanks between them (report case #972): read as two names,
    // whole and in any pieces, and said.
    let text = "time [s]  gyro x [deg/h]\n0  1\n0.1  2\n0.2  3\n";
    let t = parse(text);
    assert_eq!(t.columns, ["time [s]", "gyro x [deg/h]"]);
    assert_eq!(roles(&t), [Time, Gyro]);
    assert_eq!(units(&t)[1], Some("deg/h"));
    assert_eq!(t.data[1], [1.0, 2.0, 3.0]);
    assert!(warned(&t, "names hold single blanks"), "{:?}", t.warnings);
    for piece in [1, 2, 3, 7] {
        let mut parser = CsvParser::new(CsvOptions::default());
        for chunk in text.as_bytes().chunks(piece) {
            parser.push(chunk).unwrap();
        }
        let u = parser.finish().unwrap();
        assert_eq!(
            (u.columns.clone(), u.data.clone()),
            (t.columns.clone(), t.data.clone()),
            "pieces of {piece}"
        );
    }
    // Tabs between names with blanks in them.
    let t = parse("t [s]\tgyro z\n0\t1\n1\t2\n");
    assert_eq!(t.columns, ["t [s]", "gyro z"]);
    // When no grouping fits, the error is as before.
    let e = parse_csv(b"a b c\n1 2\n", CsvOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("2 fields, but the header has 3"), "{e}");
}

#[test]
fn px4_ulog2csv() {
    // sensor_combined as PX4's ulog2csv writes it: `timestamp` in µs since boot (250 Hz here).
    let header = "timestamp,gyro_rad[0],gyro_rad[1],gyro_rad[2],gyro_integral_dt,\
                  accelerometer_timestamp_relative,accelerometer_m_s2[0],accelerometer_m_s2[1],\
                  accelerometer_m_s2[2],accelerometer_integral_dt,accelerometer_clipping\n";
    let body = rows(
        500,
        |i| (12_345_678 + 4000 * i).to_string(),
        ",0.001,-0.002,0.0005,4000,0,0.05,-0.03,-9.81,4000,0",
    );
    let t = parse(&format!("{header}{body}"));
    assert_eq!(t.layout, Some(Layout::Px4));
    assert_eq!(t.time_unit, Some("us"));
    assert_eq!(t.time_unit_source, Some("layout"));
    assert_eq!(t.sample_rate, Some(250.0));
    assert_eq!(
        roles(&t),
        [Time, Gyro, Gyro, Gyro, Other, Other, Accel, Accel, Accel, Other, Other]
    );
    assert_eq!(axes(&t)[1..4], [Some(X), Some(Y), Some(Z)]);
    assert_eq!(units(&t)[1], Some("rad/s"));
    assert_eq!(units(&t)[6], Some("m/s^2"));
    assert!(warned(&t, "PX4's ulog2csv writes it"), "{:?}", t.warnings);
    // The same `timestamp` beside no PX4 field names no unit: asked, not taken for µs.
    let plain = parse(&format!(
        "timestamp,gx\n{}",
        rows(50, |i| (1000 * i).to_string(), ",0.1")
    ));
    assert_eq!(plain.time_unit_source, Some("assumed"));
}

#[test]
fn mavlink_names_and_time_units_in_their_names() {
    // HIGHRES_IMU as a MAVLink log exporter writes it: µs since boot, axis letters first.
    let body = rows(
        200,
        |i| (5_000_000 + 2500 * i).to_string(),
        ",0.01,-0.02,-9.8,0.001,0.002,-0.001",
    );
    let t = parse(&format!(
        "time_usec,xacc,yacc,zacc,xgyro,ygyro,zgyro\n{body}"
    ));
    assert_eq!(
        (t.time_unit, t.time_unit_source, t.sample_rate),
        (Some("us"), Some("name"), Some(400.0))
    );
    assert_eq!(roles(&t), [Time, Accel, Accel, Accel, Gyro, Gyro, Gyro]);
    assert_eq!(axes(&t)[4..], [Some(X), Some(Y), Some(Z)]);
    // Units MAVLink messages differ in (raw, mG, m/s²; mrad/s, rad/s): left to the user.
    assert!(units(&t)[1..].iter().all(Option::is_none));
    // Other names that carry their unit.
    for (name, unit, rate) in [
        ("time_boot_ms", "ms", 100.0),
        ("seconds", "s", 100.0),
        ("time_sec", "s", 100.0),
        ("t_nsec", "ns", 100.0),
    ] {
        let step = match unit {
            "ms" => 10.0,
            "ns" => 1e7,
            _ => 0.01,
        };
        let text = format!(
            "{name},gx\n{}",
            rows(50, |i| format!("{}", i as f64 * step), ",0.1")
        );
        let t = parse(&text);
        assert_eq!(
            (t.time_unit, t.time_unit_source),
            (Some(unit), Some("name")),
            "{name}: {:?}",
            t.warnings
        );
        assert!((t.sample_rate.unwrap() / rate - 1.0).abs() < 1e-9, "{name}");
    }
}
