//! A log read by several readers side by side (shares of its chunks, appended by share 0) gives
//! the table, warnings and errors of one reader; a share that fails or does not match is read by
//! share 0 itself.
#![cfg(not(target_arch = "wasm32"))]

use gyrokit::io::log::{parse_log, LogOptions, LogReader, LogShare, LogTable, Share, StampChoice};

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/logs/");

fn files() -> Vec<(String, Vec<u8>)> {
    let mut out: Vec<(String, Vec<u8>)> = std::fs::read_dir(DIR)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            matches!(
                p.extension().and_then(|e| e.to_str()),
                Some("bag" | "mcap" | "ulg" | "db3")
            )
        })
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read(&p).unwrap(),
            )
        })
        .collect();
    out.sort();
    out
}

/// Pushes what `reader` asks for, `step` bytes at a time, until it asks for nothing.
fn feed(reader: &mut LogReader, bytes: &[u8], step: usize) -> gyrokit::Result<()> {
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
    Ok(())
}

/// Share k's result, through its encoding (as it crosses between workers).
fn share(
    bytes: &[u8],
    options: &LogOptions,
    k: usize,
    of: usize,
    step: usize,
) -> gyrokit::Result<LogShare> {
    let mut r = LogReader::with_share(
        options.clone(),
        Some(bytes.len() as u64),
        Share::new(k, of).unwrap(),
    );
    feed(&mut r, bytes, step)?;
    let s = r.finish_share()?;
    Ok(LogShare::decode(&s.to_bytes()).unwrap())
}

/// The read split in `of` shares; `lost`: the shares whose result never comes.
fn split(
    bytes: &[u8],
    options: &LogOptions,
    of: usize,
    step: usize,
    lost: &[usize],
) -> (gyrokit::Result<LogTable>, usize) {
    let mut first = LogReader::with_share(
        options.clone(),
        Some(bytes.len() as u64),
        Share::new(0, of).unwrap(),
    );
    if let Err(e) = feed(&mut first, bytes, step) {
        return (Err(e), 0);
    }
    let mut appended = 0;
    for k in 1..of {
        if first.shares_pending() == 0 {
            break;
        }
        let ok = match (lost.contains(&k), share(bytes, options, k, of, step)) {
            (false, Ok(s)) => first.append_share(&s).is_ok(),
            _ => false,
        };
        if !ok {
            first.read_rest();
            if let Err(e) = feed(&mut first, bytes, step) {
                return (Err(e), appended);
            }
            break;
        }
        appended += 1;
    }
    assert_eq!(first.shares_pending(), 0);
    (first.finish(), appended)
}

fn same(a: &gyrokit::Result<LogTable>, b: &gyrokit::Result<LogTable>, what: &str) {
    match (a, b) {
        (Ok(a), Ok(b)) => {
            assert_eq!(format!("{a:?}"), format!("{b:?}"), "{what}");
        }
        (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string(), "{what}"),
        _ => panic!(
            "{what}: {:?} against {:?}",
            a.as_ref().map(|t| t.rows),
            b.as_ref().map(|t| t.rows)
        ),
    }
}

#[test]
fn every_file_split_in_shares_reads_as_one_reader_reads_it() {
    let mut split_reads = 0;
    for (name, bytes) in files() {
        for options in [
            LogOptions::default(),
            LogOptions {
                stamp: StampChoice::Log,
                ..LogOptions::default()
            },
        ] {
            let whole = parse_log(&bytes, options.clone());
            for of in [2, 3, 5] {
                for step in [777, 1 << 20] {
                    let (t, appended) = split(&bytes, &options, of, step, &[]);
                    same(
                        &t,
                        &whole,
                        &format!("{name} in {of} shares, pieces of {step}"),
                    );
                    split_reads += usize::from(appended > 0);
                }
            }
        }
    }
    // The indexed MCAPs and bags are split; ULog and files without an index are not.
    assert!(split_reads >= 40, "{split_reads} split reads");
}

#[test]
fn a_share_that_never_comes_is_read_by_share_0_itself() {
    for (name, bytes) in files() {
        let whole = parse_log(&bytes, LogOptions::default());
        for (of, lost) in [
            (2, &[1][..]),
            (3, &[1][..]),
            (3, &[2][..]),
            (4, &[1, 3][..]),
        ] {
            let (t, _) = split(&bytes, &LogOptions::default(), of, 4096, lost);
            same(&t, &whole, &format!("{name} in {of} shares, {lost:?} lost"));
        }
    }
}

#[test]
fn a_share_of_another_split_or_topic_is_refused_and_changes_nothing() {
    let bytes = std::fs::read(format!("{DIR}ros2_zstd.mcap")).unwrap();
    let whole = parse_log(&bytes, LogOptions::default());
    let options = LogOptions::default();
    // Finished without its share, share 0 refuses: its table would lack the share's samples.
    let mut early = LogReader::with_share(
        options.clone(),
        Some(bytes.len() as u64),
        Share::new(0, 2).unwrap(),
    );
    feed(&mut early, &bytes, 4096).unwrap();
    let err = early.finish().unwrap_err().to_string();
    assert!(err.contains("neither appended nor read"), "{err}");
    let mut first = LogReader::with_share(
        options.clone(),
        Some(bytes.len() as u64),
        Share::new(0, 2).unwrap(),
    );
    feed(&mut first, &bytes, 4096).unwrap();
    assert_eq!(first.shares_pending(), 1);
    // Share 1 of 3 covers other chunks; share 1 of 2 of another topic holds other samples.
    let other_split = share(&bytes, &options, 1, 3, 4096).unwrap();
    let err = first.append_share(&other_split).unwrap_err().to_string();
    assert!(err.contains("not the one expected"), "{err}");
    let imu1 = LogOptions {
        topic: Some("/imu1".into()),
        ..LogOptions::default()
    };
    assert!(first
        .append_share(&share(&bytes, &imu1, 1, 2, 4096).unwrap())
        .is_err());
    assert_eq!(first.shares_pending(), 1);
    first
        .append_share(&share(&bytes, &options, 1, 2, 4096).unwrap())
        .unwrap();
    assert!(
        first.append_share(&LogShare::default()).is_err(),
        "no share is expected now"
    );
    same(&first.finish(), &whole, "after the refusals");
}

#[test]
fn a_corrupt_chunk_in_a_share_gives_the_error_one_reader_gives() {
    // A byte flipped in each chunk's compressed data in turn: the whole read's error (or table),
    // whichever share holds the chunk.
    let bytes = std::fs::read(format!("{DIR}ros1_bz2.bag")).unwrap();
    let mut compared = 0;
    for at in (bytes.len() / 10..bytes.len() * 9 / 10).step_by(bytes.len() / 40) {
        let mut m = bytes.clone();
        m[at] ^= 0x55;
        let whole = parse_log(&m, LogOptions::default());
        let (t, _) = split(&m, &LogOptions::default(), 2, 4096, &[]);
        same(&t, &whole, &format!("byte {at} flipped"));
        compared += usize::from(whole.is_err());
    }
    assert!(compared >= 5, "{compared} corruptions gave an error");
}

#[test]
fn messages_that_cannot_be_decoded_are_counted_across_shares() {
    // The frame_id length of the first and of the last IMU message made larger than the message:
    // one undecodable message in share 0 and one in the last share, or only the last one's.
    // (The MCAP chunks' CRCs would refuse the altered chunks first: unchecked here.)
    let options = LogOptions {
        verify_crc: false,
        ..LogOptions::default()
    };
    for name in ["ros2_none.mcap", "ros1_none.bag"] {
        let bytes = std::fs::read(format!("{DIR}{name}")).unwrap();
        let links: Vec<usize> = bytes
            .windows(8)
            .enumerate()
            .filter(|(_, w)| *w == b"imu_link")
            .map(|(i, _)| i)
            .collect();
        assert!(links.len() > 10, "{name}");
        for which in [
            vec![links[0], links[links.len() - 1]],
            vec![links[links.len() - 1]],
        ] {
            let mut m = bytes.clone();
            for &at in &which {
                m[at - 1] = 0x7f;
            }
            let whole = parse_log(&m, options.clone());
            let needle = format!("{} IMU messages could not be decoded", which.len());
            assert!(
                whole
                    .as_ref()
                    .unwrap()
                    .warnings
                    .iter()
                    .any(|w| w.contains(&needle)),
                "{name}"
            );
            for of in [2, 3] {
                let (t, appended) = split(&m, &options, of, 4096, &[]);
                assert!(appended > 0, "{name}: split");
                same(
                    &t,
                    &whole,
                    &format!("{name} with {} undecodable, {of} shares", which.len()),
                );
            }
        }
    }
}

/// The first chunk record of an MCAP or a ROS 1 bag, and where its length is written.
fn first_chunk(bytes: &[u8]) -> (usize, usize) {
    let u32_at = |i: usize| u32::from_le_bytes(bytes[i..i + 4].try_into().unwrap()) as usize;
    let u64_at = |i: usize| u64::from_le_bytes(bytes[i..i + 8].try_into().unwrap()) as usize;
    if bytes.starts_with(b"\x89MCAP") {
        let mut at = 8;
        while bytes[at] != 0x06 {
            at += 9 + u64_at(at + 1);
        }
        (at, at + 1)
    } else {
        let mut at = 13;
        loop {
            let header_len = u32_at(at);
            let header = &bytes[at + 4..at + 4 + header_len];
            let data_len_at = at + 4 + header_len;
            if header.windows(4).any(|w| w == b"op=\x05") {
                return (at, data_len_at);
            }
            at = data_len_at + 4 + u32_at(data_len_at);
        }
    }
}

#[test]
fn a_chunk_in_share_0_that_runs_past_the_end_stops_the_split_read_where_one_reader_stops() {
    // One reader waits for the chunk's bytes until the file ends, reads the whole messages at
    // its front and stops: share 0 must not read the other shares' chunks then.
    for name in [
        "ros1_none.bag",
        "ros2_none.mcap",
        "ros2_zstd.mcap",
        "ros1_lz4.bag",
    ] {
        let mut m = std::fs::read(format!("{DIR}{name}")).unwrap();
        let (at, len_at) = first_chunk(&m);
        let past = (m.len() - at + 1000) as u64;
        if name.ends_with(".mcap") {
            m[len_at..len_at + 8].copy_from_slice(&past.to_le_bytes());
        } else {
            m[len_at..len_at + 4].copy_from_slice(&(past as u32).to_le_bytes());
        }
        let whole = parse_log(&m, LogOptions::default());
        for of in [2, 3] {
            let (t, _) = split(&m, &LogOptions::default(), of, 4096, &[]);
            same(
                &t,
                &whole,
                &format!("{name}: first chunk past the end, {of} shares"),
            );
        }
    }
}

#[test]
fn a_damaged_index_is_read_in_order_or_an_error_never_a_silent_loss_or_a_loop() {
    let u64_at = |b: &[u8], i: usize| u64::from_le_bytes(b[i..i + 8].try_into().unwrap()) as usize;
    let first_index_entry = |m: &[u8]| {
        let mut at = u64_at(m, m.len() - 37 + 9);
        while m[at] != 0x08 {
            at += 9 + u64_at(m, at + 1);
        }
        at + 9 + 16 // its chunk_start_offset
    };
    // MCAP: the first chunk index entry made to point at the footer, outside the data: the
    // records are read in order, every message kept, and it is said.
    let mut m = std::fs::read(format!("{DIR}ros2_zstd.mcap")).unwrap();
    let footer = m.len() - 37;
    let entry = first_index_entry(&m);
    m[entry..entry + 8].copy_from_slice(&(footer as u64).to_le_bytes());
    let whole = parse_log(&m, LogOptions::default());
    let t = whole.as_ref().unwrap();
    assert_eq!(t.rows, 200);
    assert!(
        t.warnings
            .iter()
            .any(|w| w.contains("outside the data section")),
        "{:?}",
        t.warnings
    );
    same(
        &split(&m, &LogOptions::default(), 2, 4096, &[]).0,
        &whole,
        "MCAP, outside",
    );
    // The record the entry points at made a footer's (opcode 0x02): an error, not a silent stop.
    let mut f = std::fs::read(format!("{DIR}ros2_zstd.mcap")).unwrap();
    let entry = first_index_entry(&f);
    let chunk_at = u64_at(&f, entry);
    f[chunk_at] = 0x02;
    let whole = parse_log(&f, LogOptions::default());
    let err = whole.as_ref().unwrap_err().to_string();
    assert!(err.contains("opcode 0x02, not a chunk"), "{err}");
    same(
        &split(&f, &LogOptions::default(), 2, 4096, &[]).0,
        &whole,
        "MCAP, footer opcode",
    );
    // ROS 1: the first chunk_pos made the file's end: read in order, every message kept.
    let mut b = std::fs::read(format!("{DIR}ros1_lz4.bag")).unwrap();
    let whole_before = parse_log(&b, LogOptions::default()).unwrap();
    let p = b.windows(10).position(|w| w == b"chunk_pos=").unwrap() + 10;
    let end = b.len() as u64;
    b[p..p + 8].copy_from_slice(&end.to_le_bytes());
    let whole = parse_log(&b, LogOptions::default());
    let t = whole.as_ref().unwrap();
    assert_eq!(t.rows, whole_before.rows);
    assert!(
        t.warnings.iter().any(|w| w.contains("outside the data")),
        "{:?}",
        t.warnings
    );
    same(
        &split(&b, &LogOptions::default(), 2, 4096, &[]).0,
        &whole,
        "ROS 1, outside",
    );
    // ROS 1: every chunk_pos made the bag header's (byte 13): it looped before.
    let mut b = std::fs::read(format!("{DIR}ros1_lz4.bag")).unwrap();
    let positions: Vec<usize> = b
        .windows(10)
        .enumerate()
        .filter(|(_, w)| *w == b"chunk_pos=")
        .map(|(i, _)| i + 10)
        .collect();
    assert!(!positions.is_empty());
    for p in positions {
        b[p..p + 8].copy_from_slice(&13u64.to_le_bytes());
    }
    let whole = parse_log(&b, LogOptions::default());
    let err = whole.as_ref().unwrap_err().to_string();
    assert!(err.contains("not a chunk"), "{err}");
    same(
        &split(&b, &LogOptions::default(), 2, 4096, &[]).0,
        &whole,
        "ROS 1",
    );
}
