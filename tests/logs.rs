//! The log readers against the files of tests/data/logs/ (made by rosbags, mcap + mcap-ros2-support
//! and a ULog writer checked by pyulog; see SOURCES.md): every value read equals the writer's.

use std::collections::BTreeMap;

use gyrokit::io::columns::Role;
use gyrokit::io::log::{
    parse_log, LogFormat, LogOptions, LogReader, LogTable, StampChoice, StampSource,
};
use serde_json::Value;

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/logs/");

fn expected() -> Value {
    let text = std::fs::read_to_string(format!("{DIR}expected.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn file(name: &str) -> Vec<u8> {
    std::fs::read(format!("{DIR}{name}")).unwrap()
}

fn files(exp: &Value) -> BTreeMap<String, Value> {
    exp["files"]
        .as_object()
        .unwrap()
        .clone()
        .into_iter()
        .collect()
}

fn ints(v: &Value) -> Vec<i64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_i64().unwrap())
        .collect()
}

fn column(v: &Value, axis: usize) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|row| row[axis].as_f64().unwrap())
        .collect()
}

/// The table equals the series: stamps exactly (start in ns, time = Δns / 1e9), values bit for bit.
fn check_series(table: &LogTable, series: &Value, stamps_key: &str, what: &str) {
    let stamps = ints(&series[stamps_key]);
    assert_eq!(table.rows, stamps.len(), "{what}: rows");
    assert_eq!(table.start_ns, stamps[0], "{what}: first stamp");
    let time: Vec<f64> = stamps
        .iter()
        .map(|&s| (s - stamps[0]) as f64 / 1e9)
        .collect();
    assert_eq!(table.data[0], time, "{what}: time column");
    let mut k = 1;
    for (key, role) in [("gyro", Role::Gyro), ("accel", Role::Accel)] {
        if series.get(key).is_none() {
            continue;
        }
        for axis in 0..3 {
            assert_eq!(table.info[k].role, role, "{what}: role of column {k}");
            assert_eq!(
                table.data[k],
                column(&series[key], axis),
                "{what}: {key} axis {axis}"
            );
            k += 1;
        }
    }
    assert_eq!(
        table.columns.len(),
        k,
        "{what}: columns {:?}",
        table.columns
    );
}

fn check_topics(table: &LogTable, entry: &Value, what: &str) {
    let want: Vec<(String, String, u64)> = entry["topics"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| {
            let n = t["count"].as_u64().unwrap();
            (
                t["name"].as_str().unwrap().into(),
                t["type"].as_str().unwrap().into(),
                n,
            )
        })
        .collect();
    let mut got: Vec<(String, String, u64)> = table
        .topics
        .iter()
        .map(|t| (t.name.clone(), t.type_name.clone(), t.count))
        .collect();
    let mut want = want;
    got.sort();
    want.sort();
    assert_eq!(got, want, "{what}: topics");
}

fn format_of(entry: &Value) -> LogFormat {
    match entry["format"].as_str().unwrap() {
        "ros1" => LogFormat::Ros1,
        "mcap" => LogFormat::Mcap,
        "ros2-db3" => LogFormat::Ros2Db3,
        _ => LogFormat::Ulog,
    }
}

#[test]
fn every_file_reads_every_imu_topic_exactly() {
    let exp = expected();
    let mut checked = 0;
    for (name, entry) in files(&exp) {
        let bytes = file(&name);
        let table =
            parse_log(&bytes, LogOptions::default()).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(table.format, format_of(&entry), "{name}");
        assert_eq!(
            table.topic,
            entry["default_topic"].as_str().unwrap(),
            "{name}: default topic"
        );
        check_topics(&table, &entry, &name);
        for (topic, series_name) in entry["series"].as_object().unwrap() {
            let options = LogOptions {
                topic: Some(topic.clone()),
                ..LogOptions::default()
            };
            let table =
                parse_log(&bytes, options).unwrap_or_else(|e| panic!("{name} {topic}: {e}"));
            assert_eq!(&table.topic, topic);
            let series = &exp["series"][series_name.as_str().unwrap()];
            check_series(&table, series, "stamp_ns", &format!("{name} {topic}"));
            let source = table.stamp;
            if table.format == LogFormat::Ulog {
                let want = if topic.starts_with("sensor_combined") {
                    StampSource::Timestamp
                } else {
                    StampSource::TimestampSample
                };
                assert_eq!(source, want, "{name} {topic}");
            } else {
                assert_eq!(source, StampSource::Header, "{name} {topic}");
            }
            assert!(
                table.warnings[0].starts_with("time: "),
                "{:?}",
                table.warnings
            );
            checked += 1;
        }
    }
    assert!(checked >= 25, "{checked} topics checked");
}

#[test]
fn log_time_can_be_chosen_for_ros_files() {
    let exp = expected();
    for (name, entry) in files(&exp) {
        if entry["format"] == "ulog" {
            continue;
        }
        let options = LogOptions {
            stamp: StampChoice::Log,
            ..LogOptions::default()
        };
        let table = parse_log(&file(&name), options).unwrap();
        assert_eq!(table.stamp, StampSource::LogTime);
        let series = entry["series"][table.topic.as_str()].as_str().unwrap();
        check_series(&table, &exp["series"][series], "log_ns", &name);
    }
}

#[test]
fn gaps_and_out_of_order_stamps_are_warned_with_their_samples() {
    let t = parse_log(&file("ros1_lz4.bag"), LogOptions::default()).unwrap();
    assert_eq!(t.sample_rate, None);
    let gap = t
        .warnings
        .iter()
        .find(|w| w.contains("gaps"))
        .expect("a gap warning");
    assert!(gap.contains("1 sample: 101"), "{gap}");
    // No rate, but the median step's, to be offered (the page asks before using it).
    let median = t.median_rate.expect("the median step's rate");
    assert!((median - 400.0).abs() < 1e-9, "{median}");
    let t = parse_log(&file("ros1_bz2.bag"), LogOptions::default()).unwrap();
    assert_eq!(t.sample_rate, None);
    assert!(t.median_rate.is_some());
    let back = t
        .warnings
        .iter()
        .find(|w| w.contains("out of order"))
        .expect("an order warning");
    assert!(back.contains("1 sample: 52"), "{back}");
    let t = parse_log(&file("ros2_zstd.mcap"), LogOptions::default()).unwrap();
    let rate = t.sample_rate.unwrap();
    assert!((rate - 400.0).abs() < 1e-9, "{rate}");
    assert_eq!(
        t.median_rate, None,
        "offered only where no rate was derived"
    );
    assert_eq!(t.info[1].unit.as_deref(), Some("rad/s"));
    assert_eq!(t.info[4].unit.as_deref(), Some("m/s^2"));
    assert_eq!(t.info[0].unit.as_deref(), Some("s"));
    for (topic, needle) in [
        ("vehicle_imu", "delta_angle / delta_angle_dt"),
        ("sensor_gyro_fifo", "x[i] × scale"),
        ("sensor_combined", "accelerometer_timestamp_relative"),
    ] {
        let options = LogOptions {
            topic: Some(topic.into()),
            ..LogOptions::default()
        };
        let u = parse_log(&file("px4.ulg"), options).unwrap();
        assert!(u.warnings[1].contains(needle), "{topic}: {:?}", u.warnings);
    }
    let u = parse_log(&file("px4.ulg"), LogOptions::default()).unwrap();
    assert!(
        u.warnings
            .iter()
            .any(|w| w.contains("dropped data 1 times (20 ms")),
        "{:?}",
        u.warnings
    );
    // The default topic has the gyro alone: the topics with the accelerometer are named.
    let alone = u
        .warnings
        .iter()
        .find(|w| w.contains("gives the gyro alone"))
        .unwrap_or_else(|| panic!("{}: {:?}", u.topic, u.warnings));
    assert!(
        alone.starts_with(&format!(
            "{} gives the gyro alone: the accelerometer is on ",
            u.topic
        )) && alone.contains("sensor_combined"),
        "{alone}"
    );
    let imu0 = t.topics.iter().find(|x| x.name == "/imu0").unwrap();
    assert_eq!((imu0.count, imu0.imu), (200, true));
    let rate = imu0.rate.unwrap();
    assert!((rate - 400.0).abs() < 1e-9, "{rate}");
}

/// Pushes `bytes` in pieces of `step` bytes from wherever the reader asks.
fn stream(bytes: &[u8], step: usize, size_known: bool) -> gyrokit::Result<LogTable> {
    let mut reader = LogReader::new(
        LogOptions::default(),
        size_known.then_some(bytes.len() as u64),
    );
    let mut pushes = 0;
    while let Some(offset) = reader.next_offset() {
        let start = offset as usize;
        if start >= bytes.len() {
            break;
        }
        reader.push(&bytes[start..(start + step).min(bytes.len())])?;
        pushes += 1;
        assert!(pushes < 10 * bytes.len() + 10, "the reader loops");
    }
    reader.finish()
}

#[test]
fn streaming_in_any_pieces_gives_the_same_table() {
    let exp = expected();
    for (name, _) in files(&exp) {
        let bytes = file(&name);
        let whole = parse_log(&bytes, LogOptions::default()).unwrap();
        for step in [1usize, 7, 4096, 65536] {
            for size_known in [true, false] {
                if step == 1 && bytes.len() > 120_000 && size_known {
                    continue;
                }
                let t = stream(&bytes, step, size_known)
                    .unwrap_or_else(|e| panic!("{name} {step}: {e}"));
                assert_eq!(t.data, whole.data, "{name} step {step} size {size_known}");
                assert_eq!(t.topic, whole.topic);
                assert_eq!(t.sample_rate, whole.sample_rate);
                let counts = |t: &LogTable| {
                    let mut c: Vec<(String, u64)> =
                        t.topics.iter().map(|x| (x.name.clone(), x.count)).collect();
                    c.sort();
                    c
                };
                assert_eq!(counts(&t), counts(&whole), "{name} step {step}");
            }
        }
    }
}

#[test]
fn an_indexed_file_is_read_by_its_index_and_skips_other_chunks() {
    // With the size known the reader jumps (footer / index first, then the chunks of the topic):
    // in these files /imu0 comes after /imu1, so the chunks of /imu1 are never given to it.
    for name in ["ros2_zstd_split.mcap", "ros1_lz4_split.bag"] {
        let bytes = file(name);
        let mut reader = LogReader::new(LogOptions::default(), Some(bytes.len() as u64));
        let mut given = 0usize;
        let mut offsets = Vec::new();
        while let Some(offset) = reader.next_offset() {
            offsets.push(offset);
            let start = offset as usize;
            let end = (start + 512).min(bytes.len());
            given += end - start;
            reader.push(&bytes[start..end]).unwrap();
        }
        let indexed = reader.finish().unwrap();
        let first_jump = offsets
            .windows(2)
            .find(|w| w[1] != w[0] + 512)
            .map(|w| w[1]);
        assert!(
            first_jump.unwrap() as usize > bytes.len() / 2,
            "{name}: the index is read first"
        );
        assert!(
            given < bytes.len() * 9 / 10,
            "{name}: given {given} of {} bytes",
            bytes.len()
        );
        let scanned = stream(&bytes, 4096, false).unwrap();
        assert_eq!(indexed.data, scanned.data, "{name}");
        assert_eq!(indexed.rows, 200);
    }
}

#[test]
fn unknown_topics_and_non_imu_topics_are_refused_by_name() {
    let bytes = file("ros1_lz4.bag");
    for (topic, needle) in [
        ("/nope", "no topic \"/nope\""),
        ("/status", "std_msgs/String, not an IMU"),
    ] {
        let options = LogOptions {
            topic: Some(topic.into()),
            ..LogOptions::default()
        };
        let err = parse_log(&bytes, options).unwrap_err().to_string();
        assert!(
            err.contains(needle) && err.contains("/imu0 (200 messages)"),
            "{err}"
        );
    }
}

#[test]
fn options_read_from_json_with_camel_case_and_unknown_keys_refused() {
    let o: LogOptions = serde_json::from_str(r#"{"topic":"/imu1","stamp":"log"}"#).unwrap();
    assert_eq!(
        (o.topic.as_deref(), o.stamp),
        (Some("/imu1"), StampChoice::Log)
    );
    assert!(serde_json::from_str::<LogOptions>(r#"{"topics":"/imu1"}"#).is_err());
    let t = parse_log(&file("px4.ulg"), LogOptions::default()).unwrap();
    let json = serde_json::to_value(&t).unwrap();
    assert_eq!(json["format"], "ulog");
    assert_eq!(json["stamp"], "timestamp-sample");
    assert_eq!(json["info"][1]["role"], "gyro");
    assert_eq!(json["info"][1]["axis"], "x");
    assert!(json["topics"][0]["type"].is_string());
    assert!(json["sampleRate"].is_number());
}
