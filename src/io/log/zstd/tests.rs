//! The decoder against the reference zstd (C, native only): many inputs, levels and frame
//! options give the same bytes; corrupted and cut frames give an error or the reference's
//! bytes, never a panic.

use super::*;
use zstd::zstd_safe::CParameter;

/// A small deterministic generator (xorshift64*).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    fn bytes(&mut self, n: usize) -> Vec<u8> {
        (0..n).map(|_| self.next() as u8).collect()
    }
}

/// IMU-like records: a header, a counter, float noise around constants, fixed covariances.
fn imu_records(rng: &mut Rng, n: usize) -> Vec<u8> {
    let mut v = Vec::new();
    for i in 0..n {
        v.extend_from_slice(&[0x00, 0x01, 0x00, 0x00]);
        v.extend_from_slice(&(i as u32).wrapping_mul(2_500_000).to_le_bytes());
        v.extend_from_slice(b"\x04\x00\x00\x00imu\x00");
        for k in 0..10 {
            let noise = (rng.next() % 2000) as f64 * 1e-6;
            v.extend_from_slice(&(k as f64 * 0.5 + noise).to_le_bytes());
        }
        for k in 0..27 {
            v.extend_from_slice(&(if k % 4 == 0 { 1e-4f64 } else { 0.0 }).to_le_bytes());
        }
    }
    v
}

fn words(rng: &mut Rng, n: usize) -> Vec<u8> {
    const W: [&str; 12] = [
        "gyro",
        "accel",
        "noise",
        "the ",
        "allan ",
        "variance",
        "\n",
        ", ",
        "0.001",
        "-3.5e-4",
        "random walk ",
        "bias",
    ];
    let mut v = Vec::new();
    while v.len() < n {
        v.extend_from_slice(W[rng.below(W.len())].as_bytes());
    }
    v
}

/// Periodic runs of short periods (overlapping matches with offsets 1..24), mutated now and then.
fn short_periods(rng: &mut Rng, n: usize) -> Vec<u8> {
    let mut v = Vec::new();
    while v.len() < n {
        let period = 1 + rng.below(24);
        let pattern = rng.bytes(period);
        let len = 3 + rng.below(400);
        for i in 0..len {
            v.push(pattern[i % period]);
        }
        if rng.below(3) == 0 {
            v.push(rng.next() as u8);
        }
    }
    v
}

/// Skewed bytes over the whole alphabet (Huffman weights FSE-coded), or over a few symbols.
fn skewed(rng: &mut Rng, n: usize, symbols: usize) -> Vec<u8> {
    (0..n)
        .map(|_| {
            let a = rng.below(symbols);
            let b = rng.below(symbols);
            (a.min(b) * 255 / symbols.max(2)) as u8
        })
        .collect()
}

/// Pieces of a random pool, each after one separator byte: blocks whose literals are all the
/// separator (RLE literals), of one literal each (an RLE literal-length code).
fn lone_separators(rng: &mut Rng, n: usize) -> Vec<u8> {
    let pool = rng.bytes(4000);
    let mut v = pool.clone();
    while v.len() < n {
        let start = rng.below(3800);
        let len = 40 + rng.below(150).min(3999 - start);
        v.push(b'Z');
        v.extend_from_slice(&pool[start..(start + len).min(4000)]);
    }
    v
}

/// A random 1000-byte block repeated with a byte changed here and there: every match is at
/// the last offset (an RLE offset code).
fn mutated_period(rng: &mut Rng, n: usize) -> Vec<u8> {
    let mut v = rng.bytes(1000);
    while v.len() < n {
        let at = v.len() - 1000;
        v.extend_from_within(at..at + 1000);
        for _ in 0..1 + rng.below(3) {
            let i = v.len() - 1 - rng.below(1000);
            v[i] = rng.next() as u8;
        }
    }
    v
}

fn inputs() -> Vec<(&'static str, Vec<u8>)> {
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let random = rng.bytes(200_000);
    let mut far = rng.bytes(150_000);
    far.extend_from_within(..150_000); // a 150 kB match 150 kB back
    let mut mixed = Vec::new();
    mixed.extend(words(&mut rng, 50_000));
    mixed.extend(vec![7u8; 70_000]);
    mixed.extend(rng.bytes(30_000));
    mixed.extend(imu_records(&mut rng, 200));
    mixed.extend(short_periods(&mut rng, 40_000));
    vec![
        ("empty", Vec::new()),
        ("one byte", vec![42]),
        ("random 100", rng.bytes(100)),
        ("random 5000", rng.bytes(5000)),
        ("random 200k", random),
        ("zeros 300k", vec![0; 300_000]),
        ("words 300k", words(&mut rng, 300_000)),
        ("imu 1500", imu_records(&mut rng, 1500)),
        ("short periods", short_periods(&mut rng, 200_000)),
        ("skewed 256", skewed(&mut rng, 100_000, 256)),
        ("skewed 5", skewed(&mut rng, 60_000, 5)),
        ("two symbols", skewed(&mut rng, 20_000, 2)),
        ("far match", far),
        (
            "nibbles",
            (0..30_000)
                .map(|_| (rng.below(16) * rng.below(16) / 15) as u8)
                .collect(),
        ),
        ("lone separators", lone_separators(&mut rng, 300_000)),
        ("mutated period", mutated_period(&mut rng, 200_000)),
        ("mixed", mixed),
    ]
}

fn compress(data: &[u8], level: i32, checksum: bool, content_size: bool) -> Vec<u8> {
    let mut c = zstd::bulk::Compressor::new(level).unwrap();
    c.set_parameter(CParameter::ChecksumFlag(checksum)).unwrap();
    c.set_parameter(CParameter::ContentSizeFlag(content_size))
        .unwrap();
    c.compress(data).unwrap()
}

/// A frame of unknown size written by the streaming encoder, flushed in uneven pieces (small
/// blocks, the tables repeated or not from block to block).
fn compress_streamed(data: &[u8], level: i32, rng: &mut Rng) -> Vec<u8> {
    use std::io::Write;
    let mut e = zstd::stream::Encoder::new(Vec::new(), level).unwrap();
    e.include_checksum(true).unwrap();
    let mut at = 0;
    while at < data.len() {
        let n = (1 + rng.below(40_000)).min(data.len() - at);
        e.write_all(&data[at..at + n]).unwrap();
        if rng.below(2) == 0 {
            e.flush().unwrap();
        }
        at += n;
    }
    e.finish().unwrap()
}

fn ours(decoder: &mut Decoder, src: &[u8], limit: usize) -> Result<Vec<u8>> {
    let mut out = vec![0xAA; 17]; // stale bytes: they must not show
    decoder.decode(src, &mut out, limit, limit.min(1 << 20))?;
    Ok(out)
}

#[test]
fn xxh64_known_values() {
    assert_eq!(xxh64(b""), 0xEF46_DB37_51D8_E999);
    assert_eq!(xxh64(b"a"), 0xD24E_C4F1_A98C_6E5B);
    assert_eq!(xxh64(b"abc"), 0x44BC_2CF5_AD77_0999);
    let long: Vec<u8> = (0..=255u8).cycle().take(1000).collect();
    for n in [0, 3, 4, 7, 8, 31, 32, 33, 63, 100, 1000] {
        // The frame checksum of the reference compressor (xxh64's low 32 bits) checks ours.
        let frame = compress(&long[..n], 1, true, true);
        let stored = u32::from_le_bytes(frame[frame.len() - 4..].try_into().unwrap());
        assert_eq!(stored, xxh64(&long[..n]) as u32, "{n} bytes");
    }
}

#[test]
fn every_input_level_and_option_gives_the_reference_bytes() {
    SEEN.with(|s| s.set(0));
    let mut decoder = Decoder::default();
    let mut rng = Rng(7);
    for (name, data) in inputs() {
        let levels: &[i32] = if data.len() > 100_000 {
            &[-5, -1, 1, 3, 7, 12, 16]
        } else {
            &[-7, -1, 1, 2, 3, 5, 9, 12, 15, 19]
        };
        for &level in levels {
            let checksum = rng.below(2) == 0;
            let content_size = rng.below(3) != 0;
            let frame = compress(&data, level, checksum, content_size);
            let got = ours(&mut decoder, &frame, data.len()).unwrap_or_else(|e| {
                panic!("{name}, level {level}, checksum {checksum}, size {content_size}: {e}")
            });
            assert!(got == data, "{name}, level {level}: other bytes");
        }
        // Streamed (no content size, uneven blocks), then several frames in a row with a
        // skippable frame between.
        let streamed = compress_streamed(&data, 3, &mut rng);
        assert!(
            ours(&mut decoder, &streamed, data.len()).unwrap() == data,
            "{name} streamed"
        );
        let half = data.len() / 2;
        let mut frames = compress(&data[..half], 1, true, true);
        frames.extend_from_slice(&0x184D_2A53u32.to_le_bytes());
        frames.extend_from_slice(&5u32.to_le_bytes());
        frames.extend_from_slice(b"skip!");
        frames.extend(compress_streamed(&data[half..], 6, &mut rng));
        assert!(
            ours(&mut decoder, &frames, data.len()).unwrap() == data,
            "{name} frames"
        );
        assert_eq!(
            zstd::bulk::decompress(&frames, data.len()).unwrap(),
            data,
            "{name}: the reference on several frames"
        );
    }
    let seen = SEEN.with(|s| s.get());
    let missing: Vec<&str> = FEATURES
        .iter()
        .enumerate()
        .filter(|(i, _)| seen & (1 << i) == 0)
        .map(|(_, f)| *f)
        .collect();
    assert!(missing.is_empty(), "not exercised: {missing:?}");
}

#[test]
fn the_limit_and_dictionaries_are_refused() {
    let mut decoder = Decoder::default();
    let data = words(&mut Rng(3), 10_000);
    for content_size in [true, false] {
        let frame = compress(&data, 3, false, content_size);
        assert_eq!(
            ours(&mut decoder, &frame, data.len() - 1),
            Err(Error::TooLong {
                limit: data.len() - 1
            })
        );
        assert!(ours(&mut decoder, &frame, data.len()).unwrap() == data);
    }
    let dictionary = zstd::dict::from_samples(
        &(0..100)
            .map(|i| words(&mut Rng(i + 10), 500))
            .collect::<Vec<_>>(),
        2000,
    )
    .unwrap();
    let frame = zstd::bulk::Compressor::with_dictionary(3, &dictionary)
        .unwrap()
        .compress(&data)
        .unwrap();
    let e = ours(&mut decoder, &frame, data.len()).unwrap_err();
    assert!(e.to_string().contains("dictionar"), "{e}");
    assert_eq!(ours(&mut decoder, b"", 10), Ok(Vec::new()));
    let e = ours(&mut decoder, b"\x28\xb5\x2f\xfd", 10).unwrap_err();
    assert!(e.to_string().contains("cut"), "{e}");
    let e = ours(&mut decoder, b"PK\x03\x04....", 10).unwrap_err();
    assert!(e.to_string().contains("not a zstd frame"), "{e}");
}

#[test]
fn corrupted_and_cut_frames_give_an_error_or_the_reference_bytes() {
    let mut rng = Rng(11);
    let mut samples = Vec::new();
    for (name, data) in inputs() {
        if data.len() > 60_000 {
            continue;
        }
        for level in [-3, 1, 3, 9, 19] {
            samples.push((
                name,
                data.len(),
                compress(&data, level, rng.below(2) == 0, true),
            ));
        }
        samples.push((name, data.len(), compress_streamed(&data, 5, &mut rng)));
    }
    let mut decoder = Decoder::default();
    // The reference with windows up to 2^31 bytes, as ours (its default stops at 2^27).
    let mut reference = zstd::bulk::Decompressor::new().unwrap();
    reference
        .set_parameter(zstd::zstd_safe::DParameter::WindowLogMax(31))
        .unwrap();
    let (mut same, mut refused, mut both_refuse) = (0, 0, 0);
    for round in 0..20_000 {
        let (name, len, frame) = &samples[rng.below(samples.len())];
        let mut bad = frame.clone();
        let what = match rng.below(5) {
            0 => {
                let at = rng.below(bad.len());
                bad[at] ^= 1 << rng.below(8);
                format!("bit flip at {at}")
            }
            1 => {
                let at = rng.below(bad.len());
                bad[at] = rng.next() as u8;
                format!("byte at {at}")
            }
            2 => {
                let n = rng.below(bad.len());
                bad.truncate(n);
                format!("cut to {n}")
            }
            3 => {
                // Several bytes near the start, where the headers and tables are.
                for _ in 0..3 {
                    let at = rng.below(bad.len().min(64));
                    bad[at] = rng.next() as u8;
                }
                "header bytes".to_owned()
            }
            _ => {
                let at = rng.below(bad.len());
                let n = 1 + rng.below(8);
                bad.drain(at..(at + n).min(bad.len()));
                format!("{n} bytes cut out at {at}")
            }
        };
        let limit = len + 1000;
        let reference = reference.decompress(&bad, limit);
        match (ours(&mut decoder, &bad, limit), reference) {
            (Ok(a), Ok(b)) => {
                assert!(
                    a == b,
                    "round {round}, {name}, {what}: other bytes than the reference"
                );
                same += 1;
            }
            // (The reference does not check that its fast Huffman streams end exactly.)
            (Err(_), Ok(_)) => refused += 1,
            (Err(_), Err(_)) => both_refuse += 1,
            (Ok(_), Err(e)) => {
                panic!("round {round}, {name}, {what}: decoded what the reference refuses ({e})")
            }
        }
    }
    eprintln!("corruptions: {same} decode as the reference, {refused} refused by us only, {both_refuse} by both");
    // After all that, the decoder still decodes.
    let data = words(&mut Rng(5), 50_000);
    assert!(ours(&mut decoder, &compress(&data, 3, true, true), data.len()).unwrap() == data);
}

#[test]
fn a_cut_frame_keeps_the_blocks_before_the_cut() {
    let mut decoder = Decoder::default();
    let data = imu_records(&mut Rng(8), 2000); // 6 blocks
    let frame = compress(&data, 3, true, true);
    let mut longest = 0;
    for cut in (1..frame.len()).step_by(997) {
        let mut out = Vec::new();
        let e = decoder
            .decode(&frame[..cut], &mut out, data.len(), data.len())
            .unwrap_err();
        assert!(e.to_string().contains("cut"), "cut at {cut}: {e}");
        assert!(data.starts_with(&out), "cut at {cut}: not a prefix");
        assert!(
            out.len() % BLOCK_MAX == 0 && out.len() >= longest,
            "cut at {cut}"
        );
        longest = out.len();
    }
    assert!(longest >= 4 * BLOCK_MAX, "{longest}");
}
