//! What a log says about its own data: `sensor_msgs/Imu` covariances whose element 0 is −1
//! ("not provided": the estimate must be disregarded) and MCAP chunk CRCs. The files are made by
//! the ecosystem's writers (tests/data/logs/make_logs.py); every read is exact, through
//! `parse_log`, a forward read without the size, and reads split in shares.
#![cfg(not(target_arch = "wasm32"))]

use gyrokit::io::columns::Role;
use gyrokit::io::log::{
    parse_log, LogIntegrity, LogOptions, LogReader, LogTable, Share, VarianceRange,
};
use gyrokit::Error;
use serde_json::Value;

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/logs/");

fn file(name: &str) -> Vec<u8> {
    std::fs::read(format!("{DIR}{name}")).unwrap()
}

fn expected() -> Value {
    let text = std::fs::read_to_string(format!("{DIR}expected.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

/// Pushes what `reader` asks for, `step` bytes at a time.
fn feed(reader: &mut LogReader, bytes: &[u8], step: usize) -> gyrokit::Result<()> {
    while let Some(offset) = reader.next_offset() {
        let start = offset as usize;
        if start >= bytes.len() {
            break;
        }
        reader.push(&bytes[start..(start + step).min(bytes.len())])?;
    }
    Ok(())
}

/// A forward read, the size unknown (the file scanned in order).
fn forward(bytes: &[u8], options: &LogOptions) -> gyrokit::Result<LogTable> {
    let mut reader = LogReader::new(options.clone(), None);
    feed(&mut reader, bytes, 1000)?;
    reader.finish()
}

/// The read split in `of` shares (each share through its encoding, as between workers); the
/// table and how many shares were appended.
fn split(bytes: &[u8], options: &LogOptions, of: usize) -> (gyrokit::Result<LogTable>, usize) {
    let size = Some(bytes.len() as u64);
    let mut first = LogReader::with_share(options.clone(), size, Share::new(0, of).unwrap());
    if let Err(e) = feed(&mut first, bytes, 4096) {
        return (Err(e), 0);
    }
    let mut appended = 0;
    for k in 1..of {
        if first.shares_pending() == 0 {
            break;
        }
        let mut r = LogReader::with_share(options.clone(), size, Share::new(k, of).unwrap());
        let share = feed(&mut r, bytes, 4096).and_then(|()| r.finish_share());
        let ok = match share {
            Ok(s) => first.append_share_bytes(&s.to_bytes()).is_ok(),
            Err(_) => false,
        };
        if !ok {
            first.read_rest();
            if let Err(e) = feed(&mut first, bytes, 4096) {
                return (Err(e), appended);
            }
            break;
        }
        appended += 1;
    }
    (first.finish(), appended)
}

fn same(a: &gyrokit::Result<LogTable>, b: &gyrokit::Result<LogTable>, what: &str) {
    match (a, b) {
        (Ok(a), Ok(b)) => assert!(format!("{a:?}") == format!("{b:?}"), "{what}: differ"),
        (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string(), "{what}"),
        _ => panic!("{what}: {a:?} against {b:?}"),
    }
}

fn column(v: &Value, axis: usize) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|row| row[axis].as_f64().unwrap())
        .collect()
}

fn indices(v: &Value) -> Vec<usize> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_u64().unwrap() as usize)
        .collect()
}

#[test]
fn a_sensor_flagged_not_provided_is_left_out_exactly_in_every_imu_path() {
    let exp = expected();
    let flagged = exp["flagged"].as_object().unwrap();
    assert_eq!(
        flagged.len(),
        4,
        "a ROS 1 bag, ROS 2 CDR in MCAP, ROS 1 in MCAP, a ROS 2 .db3"
    );
    for (name, entry) in flagged {
        let series = &exp["series"][entry["series"].as_str().unwrap()];
        let bytes = file(name);
        let t = parse_log(&bytes, LogOptions::default()).unwrap_or_else(|e| panic!("{name}: {e}"));
        let n = series["stamp_ns"].as_array().unwrap().len();
        let gyro_out = indices(&series["flagged_gyro"]);
        assert_eq!(indices(&series["flagged_accel"]).len(), n, "{name}");
        // Every message flags the acceleration: its columns are gone, not zeros called 'accel'.
        assert_eq!(t.columns, ["time", "gyro_x", "gyro_y", "gyro_z"], "{name}");
        let roles: Vec<Role> = t.info.iter().map(|i| i.role).collect();
        assert_eq!(
            roles,
            [Role::Time, Role::Gyro, Role::Gyro, Role::Gyro],
            "{name}"
        );
        // Some messages flag the angular velocity: those messages are left out, exactly.
        let kept: Vec<usize> = (0..n).filter(|i| !gyro_out.contains(i)).collect();
        assert_eq!(t.rows, kept.len(), "{name}");
        let stamps: Vec<i64> = series["stamp_ns"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| s.as_i64().unwrap())
            .collect();
        let t0 = stamps[kept[0]];
        assert_eq!(t.start_ns, t0, "{name}");
        let time: Vec<f64> = kept
            .iter()
            .map(|&i| (stamps[i] - t0) as f64 / 1e9)
            .collect();
        assert_eq!(t.data[0], time, "{name}: time");
        for axis in 0..3 {
            let written = column(&series["gyro"], axis);
            let want: Vec<f64> = kept.iter().map(|&i| written[i]).collect();
            assert_eq!(t.data[1 + axis], want, "{name}: gyro axis {axis}");
        }
        assert!(
            t.data.iter().flatten().all(|v| v.is_finite()),
            "{name}: no placeholder"
        );
        let said = t.warnings.join("\n");
        assert!(
            said.contains(&format!(
                "/imu0: every one of its {n} messages flags linear_acceleration as not provided"
            )),
            "{name}: {said}"
        );
        assert!(
            said.contains(&format!(
                "/imu0: {} of its {n} messages flag angular_velocity as not provided",
                gyro_out.len()
            )) && said.contains(&format!("the first at message {}", gyro_out[0] + 1)),
            "{name}: {said}"
        );
        // The gaps the left-out messages make are reported as gaps, with no rate made up.
        assert!(said.contains("gaps"), "{name}: {said}");
        assert_eq!(t.sample_rate, None, "{name}");
        // The driver's stated variances: those of the messages that state them.
        let stated = t.stated_variance.expect("a stated variance");
        let v: Vec<f64> = series["gyro_variance"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        assert_eq!(
            stated.gyro,
            Some(VarianceRange {
                messages: kept.len() as u64,
                min: [v[0], v[1], v[2]],
                max: [v[0], v[1], v[2]],
            }),
            "{name}"
        );
        assert_eq!(stated.accel, None, "{name}");
        // The same through every other way of reading it.
        let options = LogOptions::default();
        let f = forward(&bytes, &options).unwrap();
        assert!(
            f.data == t.data && f.warnings == t.warnings && f.info == t.info,
            "{name} forward: {:?}",
            f.warnings
        );
        assert_eq!(f.stated_variance, t.stated_variance, "{name} forward");
        // A .db3 is not split (share 0 reads it all).
        let shares: &[usize] = if name.ends_with(".db3") { &[] } else { &[2, 3] };
        for &of in shares {
            let (s, appended) = split(&bytes, &options, of);
            assert!(appended > 0, "{name} in {of} shares: not split");
            same(&s, &Ok(t.clone()), &format!("{name} in {of} shares"));
        }
    }
}

#[test]
fn a_file_that_states_no_flag_keeps_both_sensors_and_gives_the_stated_variances() {
    // The other test files state random covariances (never −1): six columns, as before.
    for name in ["ros1_lz4.bag", "ros2_zstd.mcap", "ros1_in.mcap"] {
        let t = parse_log(&file(name), LogOptions::default()).unwrap();
        assert_eq!(t.columns.len(), 7, "{name}");
        assert!(
            !t.warnings.iter().any(|w| w.contains("not provided")),
            "{name}"
        );
        let stated = t.stated_variance.expect("stated");
        assert_eq!(
            stated.gyro.map(|g| g.messages),
            Some(t.rows as u64),
            "{name}"
        );
    }
    // A ULog has no covariances.
    let t = parse_log(&file("px4.ulg"), LogOptions::default()).unwrap();
    assert_eq!((t.stated_variance, t.integrity), (None, None));
}

#[test]
fn a_stated_diagonal_that_is_no_variance_is_not_shown() {
    // ros2_none.mcap (uncompressed chunks) with one gyro variance negated in every message:
    // read unchecked (the chunks' CRCs no longer match), it states no gyro variance, and says why.
    let mut bytes = file("ros2_none.mcap");
    let stated = parse_log(&bytes, LogOptions::default())
        .unwrap()
        .stated_variance
        .expect("stated")
        .gyro
        .expect("gyro");
    let v = stated.min[1];
    assert!(v > 0.0 && stated.max[1] == v);
    let (from, to) = (v.to_le_bytes(), (-v).to_le_bytes());
    let mut changed = 0;
    for at in 0..bytes.len() - 8 {
        if bytes[at..at + 8] == from {
            bytes[at..at + 8].copy_from_slice(&to);
            changed += 1;
        }
    }
    assert!(changed > 0);
    let options = LogOptions {
        verify_crc: false,
        ..LogOptions::default()
    };
    let t = parse_log(&bytes, options).unwrap();
    let stated = t.stated_variance.expect("the accelerometer's still stated");
    assert_eq!(stated.gyro, None);
    assert!(stated.accel.is_some());
    assert!(
        t.warnings.iter().any(|w| w.contains(
            "the diagonal of angular_velocity_covariance is not a variance in every message"
        ) && w.contains(&format!("{:e}", -v))),
        "{:?}",
        t.warnings
    );
}

/// The file offsets of the MCAP records with this opcode, top level.
fn records(bytes: &[u8], op: u8) -> Vec<usize> {
    let mut at = 8;
    let mut out = Vec::new();
    while at + 9 <= bytes.len() {
        let len = u64::from_le_bytes(bytes[at + 1..at + 9].try_into().unwrap()) as usize;
        if bytes[at] == op {
            out.push(at);
        }
        if bytes[at] == 0x02 {
            break;
        }
        at += 9 + len;
    }
    out
}

#[test]
fn every_chunk_read_is_checked_against_its_crc_and_counted_in_every_share() {
    for name in [
        "ros2_zstd.mcap",
        "ros2_lz4.mcap",
        "ros2_none.mcap",
        "ros2_flagged.mcap",
    ] {
        let bytes = file(name);
        let chunks = records(&bytes, 0x06).len() as u64;
        let t = parse_log(&bytes, LogOptions::default()).unwrap();
        let i = t.integrity.expect("an MCAP's integrity");
        // The indexed read takes the chunks of the topic (here all but maybe a few).
        assert!(
            i.crc_checked > 0 && i.crc_checked <= chunks,
            "{name}: {i:?} of {chunks}"
        );
        assert_eq!((i.crc_absent, i.crc_unchecked), (0, 0), "{name}");
        // Read in order, every chunk is read and checked.
        let f = forward(&bytes, &LogOptions::default()).unwrap();
        assert_eq!(
            f.integrity,
            Some(LogIntegrity {
                crc_checked: chunks,
                crc_absent: 0,
                crc_unchecked: 0
            }),
            "{name}"
        );
        let unchecked = LogOptions {
            verify_crc: false,
            ..LogOptions::default()
        };
        let u = parse_log(&bytes, unchecked.clone()).unwrap();
        assert_eq!(u.data, t.data, "{name}");
        assert_eq!(
            u.integrity,
            Some(LogIntegrity {
                crc_checked: 0,
                crc_absent: 0,
                crc_unchecked: i.crc_checked
            })
        );
        for options in [LogOptions::default(), unchecked] {
            for of in [2, 3] {
                let (s, appended) = split(&bytes, &options, of);
                assert!(appended > 0, "{name}");
                same(
                    &s,
                    &parse_log(&bytes, options.clone()),
                    &format!("{name} {of}"),
                );
            }
        }
    }
    // rosbags' MCAP writer states no CRC (0): counted as absent, read unchecked.
    let t = parse_log(&file("ros2_rosbags.mcap"), LogOptions::default()).unwrap();
    assert_eq!(
        t.integrity,
        Some(LogIntegrity {
            crc_checked: 0,
            crc_absent: 1,
            crc_unchecked: 0
        })
    );
    // Unchunked: no chunk, nothing to check; ROS 1 bags carry no CRC.
    let t = parse_log(&file("ros2_unchunked.mcap"), LogOptions::default()).unwrap();
    assert_eq!(t.integrity, Some(LogIntegrity::default()));
    let t = parse_log(&file("ros1_lz4.bag"), LogOptions::default()).unwrap();
    assert_eq!(t.integrity, None);
}

#[test]
fn a_byte_changed_inside_a_chunk_is_an_error_at_the_chunk_not_a_wrong_value() {
    let exp = expected();
    let gyro = column(&exp["series"]["imu0_plain"]["gyro"], 0);
    for name in ["ros2_none.mcap", "ros2_lz4.mcap"] {
        let bytes = file(name);
        let whole = parse_log(&bytes, LogOptions::default()).unwrap();
        // A gyro value as written (an lz4 chunk keeps random doubles as literals): its last
        // byte changed, the value is another plausible number.
        let (k, at) = gyro
            .iter()
            .enumerate()
            .skip(60)
            .find_map(|(k, v)| {
                let b = v.to_le_bytes();
                bytes.windows(8).position(|w| w == b).map(|at| (k, at))
            })
            .unwrap_or_else(|| panic!("{name}: no gyro value found as written"));
        let mut m = bytes.clone();
        m[at] ^= 0x5A;
        let chunk = *records(&m, 0x06).iter().rfind(|&&c| c < at).unwrap();
        // Unchecked, the reader takes the changed value calmly (as before the check).
        let unchecked = LogOptions {
            verify_crc: false,
            ..LogOptions::default()
        };
        let calm = parse_log(&m, unchecked).unwrap();
        assert_ne!(calm.data[1][k], whole.data[1][k], "{name}");
        // Checked: an error naming the chunk, however it is read.
        for result in [
            parse_log(&m, LogOptions::default()),
            forward(&m, &LogOptions::default()),
            split(&m, &LogOptions::default(), 2).0,
            split(&m, &LogOptions::default(), 3).0,
        ] {
            match result {
                Err(Error::BadLog {
                    offset, message, ..
                }) => {
                    assert_eq!(offset, chunk as u64, "{name}: {message}");
                    assert!(message.contains("CRC-32"), "{name}: {message}");
                }
                other => panic!("{name}: {other:?}"),
            }
        }
    }
}
