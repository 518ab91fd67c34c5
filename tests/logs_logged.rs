//! What the log readers say about how a log was kept: PX4's logger subsampling its IMU topics,
//! sensor_combined's invalid accelerometer samples, ULog appended data, MCAP messages outside the
//! chunks its index lists (files of tests/data/logs/, see SOURCES.md; their values are checked
//! against the writers' and pyulog's in tests/logs.rs).

use gyrokit::io::log::{parse_log, LogOptions, LogTable, StampChoice};

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/logs/");

fn read(name: &str, topic: &str, stamp: StampChoice) -> LogTable {
    let bytes = std::fs::read(format!("{DIR}{name}")).unwrap();
    let options = LogOptions {
        topic: Some(topic.into()),
        stamp,
        ..LogOptions::default()
    };
    parse_log(&bytes, options).unwrap_or_else(|e| panic!("{name} {topic}: {e}"))
}

fn subsampled(t: &LogTable) -> Vec<&String> {
    t.warnings
        .iter()
        .filter(|w| w.starts_with("subsampled:"))
        .collect()
}

#[test]
fn topics_the_logger_subsampled_are_said_to_be() {
    let t = read("px4_logged.ulg", "vehicle_imu", StampChoice::Auto);
    let w = subsampled(&t);
    assert_eq!(w.len(), 1, "{:?}", t.warnings);
    assert!(
        w[0].contains("cover 0.80 %") && w[0].contains("sensor_combined"),
        "{}",
        w[0]
    );
    for topic in ["sensor_gyro", "sensor_accel"] {
        let t = read("px4_logged.ulg", topic, StampChoice::Auto);
        let w = subsampled(&t);
        assert_eq!(w.len(), 1, "{topic}: {:?}", t.warnings);
        assert!(w[0].contains("logged at 1.000 Hz"), "{}", w[0]);
    }
    // Logged in full: no such warning.
    for topic in [
        "vehicle_imu",
        "sensor_gyro",
        "sensor_accel",
        "sensor_combined",
    ] {
        let t = read("px4.ulg", topic, StampChoice::Auto);
        assert!(subsampled(&t).is_empty(), "{topic}: {:?}", t.warnings);
    }
}

#[test]
fn invalid_accelerometer_samples_of_sensor_combined_are_never_shown() {
    let t = read("px4_logged.ulg", "sensor_combined", StampChoice::Auto);
    assert_eq!(t.columns, ["time", "gyro_x", "gyro_y", "gyro_z"]);
    assert_eq!(t.rows, 60);
    assert!(
        t.warnings.iter().any(|w| w.contains("30 of 60")
            && w.contains("0x7fffffff")
            && w.contains("sensor_accel")),
        "{:?}",
        t.warnings
    );
    // An accelerometer offset varying over the step: the columns are kept, at the gyro's times.
    let t = read("px4_logged.ulg", "sensor_combined:1", StampChoice::Auto);
    assert_eq!(t.columns.len(), 7);
    assert!(
        t.warnings
            .iter()
            .any(|w| w.contains("varies from -2770 to -1000 µs") && w.contains("gyro's times")),
        "{:?}",
        t.warnings
    );
    let t = read("px4.ulg", "sensor_combined", StampChoice::Auto);
    assert!(
        !t.warnings.iter().any(|w| w.contains("gyro's times")),
        "{:?}",
        t.warnings
    );
}

#[test]
fn sensor_stamp_of_sensor_combined_is_its_timestamp_and_said_so() {
    let t = read("px4.ulg", "sensor_combined", StampChoice::Sensor);
    let auto = read("px4.ulg", "sensor_combined", StampChoice::Auto);
    assert_eq!(t.data[0], auto.data[0]);
    assert_eq!(t.start_ns, auto.start_ns);
    assert!(t.start_ns > 0);
    assert!(
        t.warnings
            .iter()
            .any(|w| w.contains("stamp 'sensor'") && w.contains("sensor_combined")),
        "{:?}",
        t.warnings
    );
    assert!(
        !t.warnings.iter().any(|w| w.contains("have a zero")),
        "{:?}",
        t.warnings
    );
}

#[test]
fn ulog_appended_data_is_read_from_its_offset() {
    let t = read("px4_appended.ulg", "sensor_gyro", StampChoice::Auto);
    assert_eq!(t.rows, 99);
    assert!(
        t.warnings
            .iter()
            .any(|w| w.contains("appended at byte") && w.contains("cut message was dropped")),
        "{:?}",
        t.warnings
    );
    assert!(
        !t.warnings.iter().any(|w| w.contains("cut short")),
        "{:?}",
        t.warnings
    );
}

#[test]
fn mcap_messages_outside_the_indexed_chunks_are_read() {
    for name in [
        "ros2_tail.mcap",
        "ros2_chunkindex.mcap",
        "ros2_norepeat.mcap",
    ] {
        let t = read(name, "/imu0", StampChoice::Auto);
        assert_eq!(t.rows, 200, "{name}");
        assert_eq!(t.topics[0].count, 200, "{name}");
    }
}

#[test]
fn topic_samples_are_the_samples_read_and_a_fifo_topics_rate_its_samples() {
    // A FIFO topic not read: its rate is its samples' (16 per message at 125 µs), not its
    // messages'.
    let t = read("px4.ulg", "sensor_combined", StampChoice::Auto);
    let fifo = t
        .topics
        .iter()
        .find(|x| x.name == "sensor_gyro_fifo")
        .unwrap();
    assert_eq!((fifo.count, fifo.samples), (50, 800));
    let rate = fifo.rate.unwrap();
    assert!((rate - 8000.0).abs() < 1.0, "{rate}");
    // The topic read: its samples are the rows, not the index's count, when messages fail.
    let mut bytes = std::fs::read(format!("{DIR}ros2_none.mcap")).unwrap();
    let stamp = b"\x00\x01\x00\x00\x00\xf1\x53\x65";
    let mut altered = 0;
    for at in 0..bytes.len() - stamp.len() {
        if &bytes[at..at + stamp.len()] == stamp && altered < 3 {
            bytes[at + 1] = 0x0b; // PL_CDR2: refused
            altered += 1;
        }
    }
    assert_eq!(altered, 3);
    let t = parse_log(
        &bytes,
        LogOptions {
            topic: Some("/imu0".into()),
            // The chunks' CRCs would refuse the altered chunks first.
            verify_crc: false,
            ..LogOptions::default()
        },
    )
    .unwrap();
    let topic = t.topics.iter().find(|x| x.name == t.topic).unwrap();
    assert_eq!(topic.count, 200);
    assert_eq!(topic.samples, t.rows as u64);
    assert!(t.rows < 200, "{}", t.rows);
}
