//! ROS 2 bags in SQLite (`.db3`, made by rosbags' writer in tests/data/logs/make_logs.py): the
//! same messages as in MCAP read the same; Humble's bags (no definitions), zstd-compressed
//! messages and rows on overflow pages; cut, damaged and foreign SQLite files give a clear error
//! naming the byte or keep what was read, never a panic. (Each value against the writer's:
//! tests/logs.rs, which reads every file of expected.json.)

use gyrokit::io::log::{parse_log, LogFormat, LogOptions, LogReader, LogTable};
use gyrokit::Error;

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/logs/");
const DB3: [&str; 4] = [
    "ros2_humble.db3",
    "ros2_rosbags.db3",
    "ros2_zstd_msg.db3",
    "ros2_late_topics.db3",
];

fn file(name: &str) -> Vec<u8> {
    std::fs::read(format!("{DIR}{name}")).unwrap()
}

fn topic(name: &str) -> LogOptions {
    LogOptions {
        topic: Some(name.into()),
        ..LogOptions::default()
    }
}

/// The same table; the topics the same but for what an MCAP's index does not give of the
/// topics not read (their log times: the db3 is read whole, so it knows them).
fn same_but_format(a: &LogTable, b: &LogTable, what: &str) {
    let brief = |t: &LogTable| -> Vec<_> {
        t.topics
            .iter()
            .map(|t| (t.name.clone(), t.type_name.clone(), t.count, t.imu))
            .collect()
    };
    assert_eq!(brief(a), brief(b), "{what}: topics");
    let read = |t: &LogTable| t.topics.iter().find(|x| x.name == t.topic).cloned();
    assert_eq!(read(a), read(b), "{what}: the topic read");
    assert_eq!(a.topic, b.topic, "{what}");
    assert_eq!(a.columns, b.columns, "{what}");
    assert_eq!(a.data, b.data, "{what}: data");
    assert_eq!(a.info, b.info, "{what}");
    assert_eq!(a.sample_rate, b.sample_rate, "{what}");
    assert_eq!(a.median_rate, b.median_rate, "{what}");
    assert_eq!(a.warnings, b.warnings, "{what}: warnings");
    assert_eq!((a.stamp, a.start_ns), (b.stamp, b.start_ns), "{what}");
}

#[test]
fn a_db3_reads_as_the_mcap_of_the_same_messages() {
    let (db3, mcap) = (file("ros2_rosbags.db3"), file("ros2_db3_twin.mcap"));
    for options in [LogOptions::default(), topic("/imu_long"), topic("/imu0")] {
        let a = parse_log(&db3, options.clone()).unwrap();
        let b = parse_log(&mcap, options.clone()).unwrap();
        assert_eq!(a.format, LogFormat::Ros2Db3);
        assert_eq!(b.format, LogFormat::Mcap);
        same_but_format(&a, &b, &format!("{options:?}"));
    }
    // The JS name of the format.
    let json = serde_json::to_value(LogFormat::Ros2Db3).unwrap();
    assert_eq!(json, "ros2-db3");
}

#[test]
fn a_humble_bag_without_definitions_is_read_with_the_standard_imu_layout_and_says_so() {
    let t = parse_log(&file("ros2_humble.db3"), LogOptions::default()).unwrap();
    assert_eq!((t.topic.as_str(), t.rows), ("/imu0", 2000));
    assert!(
        t.warnings
            .iter()
            .any(|w| w.contains("stores no message definitions")
                && w.contains("Humble")
                && w.contains("standard ROS 2 layout of sensor_msgs/msg/Imu")),
        "{:?}",
        t.warnings
    );
    // The bag with definitions says nothing of the kind.
    let t = parse_log(&file("ros2_rosbags.db3"), LogOptions::default()).unwrap();
    assert!(
        !t.warnings.iter().any(|w| w.contains("standard")),
        "{:?}",
        t.warnings
    );
}

#[test]
fn zstd_compressed_messages_are_decompressed_and_said() {
    let t = parse_log(&file("ros2_zstd_msg.db3"), LogOptions::default()).unwrap();
    let plain = parse_log(&file("ros2_humble.db3"), LogOptions::default()).unwrap();
    assert_eq!(t.data, plain.data);
    assert!(
        t.warnings
            .iter()
            .any(|w| w.contains("2000 messages were compressed")),
        "{:?}",
        t.warnings
    );
}

/// Reads with the size unknown, in pieces of `step` bytes.
fn forward(bytes: &[u8], step: usize) -> gyrokit::Result<LogTable> {
    let mut reader = LogReader::new(LogOptions::default(), None);
    while let Some(offset) = reader.next_offset() {
        let start = offset as usize;
        if start >= bytes.len() {
            break;
        }
        reader.push(&bytes[start..(start + step).min(bytes.len())])?;
    }
    reader.finish()
}

#[test]
fn a_cut_db3_keeps_the_messages_before_the_cut_and_says_so() {
    for name in DB3 {
        let bytes = file(name);
        let whole = parse_log(&bytes, LogOptions::default()).unwrap();
        if name == "ros2_late_topics.db3" {
            // Its topics are in its last pages: cut before them, no message can be placed.
            let cut = bytes.len() / 2;
            let err = parse_log(&bytes[..cut], LogOptions::default()).unwrap_err();
            assert!(
                err.to_string()
                    .contains("cut before the pages of its topics table"),
                "{err}"
            );
            assert!(offset_of(&err).is_some_and(|at| at < cut as u64), "{err}");
            continue;
        }
        for fraction in [0.5, 0.8, 0.97] {
            let cut = (bytes.len() as f64 * fraction) as usize;
            for t in [
                parse_log(&bytes[..cut], LogOptions::default()),
                forward(&bytes[..cut], 7777),
            ] {
                let t = t.unwrap_or_else(|e| panic!("{name} cut at {cut}: {e}"));
                // (The last pages are the timestamp index's.)
                let fewer = fraction < 0.9;
                assert!(
                    t.rows > 0 && t.rows <= whole.rows && (t.rows < whole.rows || !fewer),
                    "{name} cut at {cut}: {} rows",
                    t.rows
                );
                for (part, full) in t.data.iter().zip(&whole.data) {
                    assert_eq!(
                        part[..],
                        full[..part.len()],
                        "{name} cut at {cut}: a prefix"
                    );
                }
                assert!(
                    t.warnings.iter().any(|w| w.contains("cut short")),
                    "{name} cut at {cut}: {:?}",
                    t.warnings
                );
            }
        }
    }
}

fn offset_of(e: &Error) -> Option<u64> {
    match e {
        Error::BadLog { offset, .. } => Some(*offset),
        _ => None,
    }
}

#[test]
fn empty_foreign_and_out_of_scope_sqlite_files_are_named() {
    let humble = file("ros2_humble.db3");
    let err = parse_log(&humble[..60], LogOptions::default()).unwrap_err();
    assert!(err.to_string().contains("database header"), "{err}");
    // A database with no rosbag2 tables.
    let mut other = humble.clone();
    for at in 100..4096 {
        if other[at..].starts_with(b"topics") {
            other[at..at + 6].copy_from_slice(b"tables");
        }
    }
    let err = parse_log(&other, LogOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("without rosbag2's tables topics and messages"),
        "{err}"
    );
    assert!(err.contains("schema, tables, messages"), "{err}");
    // UTF-16, an unknown file format version, a page size that is none: the header's byte.
    for (at, value, says) in [
        (56, &[0u8, 0, 0, 2][..], "UTF-16le"),
        (18, &[3, 3][..], "versions 3"),
        (16, &[0x03, 0x00][..], "page size 768"),
    ] {
        let mut b = humble.clone();
        b[at..at + value.len()].copy_from_slice(value);
        let err = parse_log(&b, LogOptions::default()).unwrap_err();
        assert_eq!(offset_of(&err), Some(at as u64), "{err}");
        assert!(err.to_string().contains(says), "{err}");
    }
    // WAL mode: read, and what cannot be seen is said.
    let mut wal = humble.clone();
    wal[18..20].copy_from_slice(&[2, 2]);
    let t = parse_log(&wal, LogOptions::default()).unwrap();
    assert_eq!(t.rows, 2000);
    assert!(
        t.warnings
            .iter()
            .any(|w| w.contains("WAL mode") && w.contains("-wal")),
        "{:?}",
        t.warnings
    );
    // The shares after the first read nothing: one reader reads a bag.
    let share = gyrokit::io::log::Share { index: 1, of: 2 };
    let mut r = LogReader::with_share(LogOptions::default(), Some(humble.len() as u64), share);
    r.push(&humble).unwrap();
    assert_eq!(r.next_offset(), None);
}

/// A small xorshift generator: reproducible damage.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
}

#[test]
fn cuts_and_flipped_bytes_anywhere_give_a_table_or_an_error_naming_the_byte_never_a_panic() {
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    for name in DB3 {
        let bytes = file(name);
        let page = if name == "ros2_rosbags.db3" {
            1024
        } else {
            4096
        };
        // Cuts: at page boundaries and inside pages, from the header on.
        let mut cuts: Vec<usize> = (0..bytes.len()).step_by(page * 7).collect();
        cuts.extend((0..40).map(|_| (rng.next() % bytes.len() as u64) as usize));
        for cut in cuts {
            match parse_log(&bytes[..cut], LogOptions::default()) {
                Ok(t) => assert!(t.rows > 0),
                Err(e) => {
                    let at = offset_of(&e);
                    assert!(
                        at.is_none_or(|a| a <= cut as u64),
                        "{name} cut at {cut}: {e}"
                    );
                    assert!(!e.to_string().is_empty());
                }
            }
        }
        // Flipped bytes: in the header, the first pages (schema, topics) and anywhere.
        for k in 0..120 {
            let mut b = bytes.clone();
            let span = if k % 2 == 0 {
                (page * 8) as u64
            } else {
                b.len() as u64
            };
            for _ in 0..1 + k % 4 {
                let at = (rng.next() % span) as usize;
                b[at] ^= 1 << (rng.next() % 8);
            }
            match parse_log(&b, LogOptions::default()) {
                Ok(t) => assert!(t.rows > 0),
                Err(e) => {
                    let at = offset_of(&e);
                    assert!(at.is_none_or(|a| a < b.len() as u64), "{name}: {e}");
                }
            }
        }
    }
}

#[test]
fn no_message_of_the_test_bags_is_skipped_read_whole_or_as_a_stream() {
    for name in DB3 {
        let bytes = file(name);
        let whole = parse_log(&bytes, LogOptions::default()).unwrap();
        for t in whole.topics.iter().filter(|t| t.imu) {
            for read in [parse_log(&bytes, topic(&t.name)), forward(&bytes, 4096)] {
                let read = read.unwrap();
                assert!(
                    !read
                        .warnings
                        .iter()
                        .any(|w| w.contains("could not be decoded")),
                    "{name} {}: {:?}",
                    t.name,
                    read.warnings
                );
            }
            let read = parse_log(&bytes, topic(&t.name)).unwrap();
            assert_eq!(read.rows as u64, t.count, "{name} {}", t.name);
        }
    }
}
