//! The log readers on bad input: empty, truncated, corrupted files and absurd sizes give a clear
//! error naming the offset, or the messages before a cut with a warning; never a panic.
#![cfg(not(target_arch = "wasm32"))]

use gyrokit::io::log::{parse_log, LogOptions, LogReader, LogTable};
use gyrokit::Error;
use proptest::prelude::*;

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/logs/");
const FILES: [&str; 14] = [
    "px4.ulg",
    "ros1_bz2.bag",
    "ros1_in.mcap",
    "ros1_lz4.bag",
    "ros1_lz4_split.bag",
    "ros1_none.bag",
    "ros2_lz4.mcap",
    "ros2_none.mcap",
    "ros2_rosbags.mcap",
    "ros2_unchunked.mcap",
    "ros2_unchunked_nosummary.mcap",
    "ros2_zstd.mcap",
    "ros2_zstd_nosummary.mcap",
    "ros2_zstd_split.mcap",
];

fn file(name: &str) -> Vec<u8> {
    std::fs::read(format!("{DIR}{name}")).unwrap()
}

/// A forward read without the size, in pieces of `step`.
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
fn empty_and_foreign_files_are_named() {
    let err = parse_log(b"", LogOptions::default())
        .unwrap_err()
        .to_string();
    assert!(err.contains("empty"), "{err}");
    let err = parse_log(b"time,gyro\n0,1\n", LogOptions::default())
        .unwrap_err()
        .to_string();
    assert!(err.contains("not a ROS 1 bag"), "{err}");
    let err = parse_log(b"#ROSBAG V1.2\n....", LogOptions::default())
        .unwrap_err()
        .to_string();
    assert!(err.contains("only version 2.0"), "{err}");
    for magic in [
        &b"#ROSBAG V2.0\n"[..],
        b"\x89MCAP0\r\n",
        b"ULog\x01\x12\x35\x01",
    ] {
        let err = parse_log(magic, LogOptions::default())
            .unwrap_err()
            .to_string();
        assert!(err.contains("no IMU topic"), "{err}");
    }
}

#[test]
fn a_truncated_file_keeps_the_messages_before_the_cut() {
    for name in FILES {
        let bytes = file(name);
        // A ULog's FIFO topics end early in the file: read a topic that runs to its end.
        let ulog = name.ends_with(".ulg");
        let default = parse_log(&bytes, LogOptions::default()).unwrap().topic;
        let options = LogOptions {
            topic: Some(if ulog {
                "sensor_gyro".to_owned()
            } else {
                default
            }),
            ..LogOptions::default()
        };
        let whole = parse_log(&bytes, options.clone()).unwrap();
        for fraction in [0.6, 0.8, 0.95] {
            let cut = (bytes.len() as f64 * fraction) as usize;
            let t = parse_log(&bytes[..cut], options.clone())
                .unwrap_or_else(|e| panic!("{name} cut at {cut}: {e}"));
            assert!(
                t.rows > 0 && t.rows <= whole.rows,
                "{name} cut at {cut}: {} rows",
                t.rows
            );
            for (part, full) in t.data.iter().zip(&whole.data).skip(1) {
                assert_eq!(
                    part[..],
                    full[..part.len()],
                    "{name} cut at {cut}: a prefix"
                );
            }
            // (A ULog has no end marker: a cut between two messages cannot be seen.)
            assert!(
                ulog || t
                    .warnings
                    .iter()
                    .any(|w| w.contains("cut") || w.contains("footer")),
                "{name} cut at {cut}: {:?}",
                t.warnings
            );
            if !ulog && name != "ros1_lz4_split.bag" && name != "ros2_zstd_split.mcap" {
                let f = forward(&bytes[..cut], 1000).unwrap();
                assert_eq!(
                    f.data[1..],
                    t.data[1..],
                    "{name} cut at {cut}: forward read"
                );
            }
        }
    }
}

fn set(bytes: &mut [u8], at: usize, value: &[u8]) {
    bytes[at..at + value.len()].copy_from_slice(value);
}

fn offset_of(e: &Error) -> Option<u64> {
    match e {
        Error::BadLog { offset, .. } => Some(*offset),
        _ => None,
    }
}

#[test]
fn absurd_sizes_are_refused_with_their_offset() {
    // A ROS 1 record header of 4 GiB at the first record (byte 13).
    let mut bag = file("ros1_lz4.bag");
    set(&mut bag, 13, &u32::MAX.to_le_bytes());
    let e = parse_log(&bag, LogOptions::default()).unwrap_err();
    assert_eq!(offset_of(&e), Some(13), "{e}");
    assert!(e.to_string().contains("4294967295"), "{e}");
    // An MCAP chunk that says it holds 2^60 bytes uncompressed.
    let mut mcap = file("ros2_zstd_nosummary.mcap");
    let chunk = find_op(&mcap, 0x06).unwrap();
    set(&mut mcap, chunk + 9 + 16, &(1u64 << 60).to_le_bytes());
    let e = forward(&mcap, 1 << 16).unwrap_err();
    assert_eq!(offset_of(&e), Some(chunk as u64), "{e}");
    assert!(e.to_string().contains("1152921504606846976"), "{e}");
    // A chunk whose uncompressed size is one byte off.
    let mut mcap = file("ros2_lz4.mcap");
    let chunk = find_op(&mcap, 0x06).unwrap();
    let size = u64::from_le_bytes(mcap[chunk + 25..chunk + 33].try_into().unwrap());
    set(&mut mcap, chunk + 25, &(size + 1).to_le_bytes());
    let e = forward(&mcap, 1 << 16).unwrap_err();
    assert_eq!(offset_of(&e), Some(chunk as u64), "{e}");
    assert!(e.to_string().contains("decompresses to"), "{e}");
    // A ULog message of an unknown type.
    let mut ulog = file("px4.ulg");
    ulog[16 + 2] = 0x7F;
    let e = parse_log(&ulog, LogOptions::default()).unwrap_err();
    assert_eq!(offset_of(&e), Some(16), "{e}");
}

/// The first MCAP record with this opcode (after the magic).
fn find_op(bytes: &[u8], op: u8) -> Option<usize> {
    let mut at = 8;
    while at + 9 <= bytes.len() {
        let len = u64::from_le_bytes(bytes[at + 1..at + 9].try_into().ok()?) as usize;
        if bytes[at] == op {
            return Some(at);
        }
        at += 9 + len;
    }
    None
}

#[test]
fn flipped_bytes_in_a_bz2_chunk_are_an_error_at_the_chunk() {
    let mut bag = file("ros1_bz2.bag");
    let whole = bag.len();
    for b in &mut bag[whole / 3..whole / 3 + 16] {
        *b ^= 0x5A;
    }
    match parse_log(&bag, LogOptions::default()) {
        Err(e) => assert!(
            offset_of(&e).is_some() || e.to_string().contains("byte"),
            "{e}"
        ),
        Ok(t) => assert!(!t.warnings.is_empty()),
    }
}

#[derive(Debug, Clone)]
enum Mutation {
    Flip { at: usize, mask: u8 },
    Word { at: usize, value: u64 },
    Cut { at: usize },
    Delete { at: usize, n: usize },
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), 1u8..=255).prop_map(|(at, mask)| Mutation::Flip { at, mask }),
        (
            any::<usize>(),
            prop_oneof![
                Just(u64::MAX),
                Just(u64::from(u32::MAX)),
                Just(0),
                any::<u64>()
            ]
        )
            .prop_map(|(at, value)| Mutation::Word { at, value }),
        any::<usize>().prop_map(|at| Mutation::Cut { at }),
        (any::<usize>(), 1usize..64).prop_map(|(at, n)| Mutation::Delete { at, n }),
    ]
}

fn apply(bytes: &mut Vec<u8>, m: &Mutation) {
    if bytes.is_empty() {
        return;
    }
    match *m {
        Mutation::Flip { at, mask } => {
            let i = at % bytes.len();
            bytes[i] ^= mask;
        }
        Mutation::Word { at, value } => {
            let i = at % bytes.len();
            let n = (bytes.len() - i).min(8);
            bytes[i..i + n].copy_from_slice(&value.to_le_bytes()[..n]);
        }
        Mutation::Cut { at } => bytes.truncate(at % bytes.len()),
        Mutation::Delete { at, n } => {
            let i = at % bytes.len();
            let end = (i + n).min(bytes.len());
            bytes.drain(i..end);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 600, ..ProptestConfig::default() })]

    /// Any mutation of any test file: an error or a table, never a panic; an error that is a
    /// `BadLog` names an offset inside the file.
    #[test]
    fn mutated_files_never_panic(which in 0..FILES.len(), muts in prop::collection::vec(mutation(), 1..4), step in 1usize..5000) {
        let mut bytes = file(FILES[which]);
        for m in &muts {
            apply(&mut bytes, m);
        }
        for result in [parse_log(&bytes, LogOptions::default()), forward(&bytes, step)] {
            match result {
                Ok(t) => {
                    prop_assert!(t.data.iter().all(|c| c.len() == t.rows));
                    prop_assert!(t.data[0].iter().all(|x| x.is_finite()));
                }
                Err(e) => {
                    if let Some(offset) = offset_of(&e) {
                        prop_assert!(offset <= bytes.len() as u64, "{} past the end {}", e, bytes.len());
                    }
                    prop_assert!(!e.to_string().is_empty());
                }
            }
        }
    }
}

#[test]
fn a_message_that_cannot_be_decoded_is_warned_whether_the_file_is_read_by_its_index_or_in_order() {
    // A message that cannot be decoded is skipped, and a warning says so, also when the index
    // was read (the reader then stops after the topic's last chunk, before the file's end).
    // The MCAP chunk's CRC would refuse the altered chunk first (tested below): unchecked here.
    let options = LogOptions {
        verify_crc: false,
        ..LogOptions::default()
    };
    for name in ["ros2_none.mcap", "ros1_none.bag"] {
        let mut bytes = std::fs::read(format!("{DIR}{name}")).unwrap();
        let whole = parse_log(&bytes, options.clone()).unwrap();
        // The first IMU message's frame_id length (u32, little-endian, before "imu_link…") made
        // larger than the message: that message cannot be decoded.
        let at = bytes
            .windows(8)
            .position(|w| w == b"imu_link")
            .expect("a frame_id");
        bytes[at - 1] = 0x7f;
        for size_known in [true, false] {
            let mut reader =
                LogReader::new(options.clone(), size_known.then_some(bytes.len() as u64));
            while let Some(offset) = reader.next_offset() {
                let start = offset as usize;
                if start >= bytes.len() {
                    break;
                }
                reader.push(&bytes[start..]).unwrap();
            }
            let t = reader.finish().unwrap();
            assert_eq!(t.rows, whole.rows - 1, "{name} size known {size_known}");
            assert!(
                t.warnings
                    .iter()
                    .any(|w| w.contains("1 IMU messages could not be decoded")),
                "{name} size known {size_known}: {:?}",
                t.warnings
            );
        }
    }
}
