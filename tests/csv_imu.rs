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
    assert!((t.sample_rate.unwrap() - 200.0).abs() < 1e-3); // PRECISION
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
    assert!((t.sample_rate.unwrap() - 400.0).abs() < 1e-3); // PRECISION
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
    assert!((t.sample_rate.unwrap() - 100.0).abs() < 1e-3); // PRECISION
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
