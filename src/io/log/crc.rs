//! CRC-32 (the IEEE polynomial of zlib and MCAP) of a chunk's records.
//!
//! Natively [`crc32fast`] (carry-less multiply where the CPU has it). wasm32 has no carry-less
//! multiply, and there crc32fast runs table-driven slicing-by-16 along one chain of dependencies:
//! 1.6–1.7 GB/s in node. Here the buffer is cut into [`STREAMS`] parts whose CRCs run
//! interleaved (slicing-by-8 from 64-bit loads), then joined by crc32fast's `combine`:
//! 2.6–2.9 GB/s measured the same way (a 64 MiB buffer, node 20). Tests hold it equal to
//! crc32fast.

/// The CRC-32 of `bytes`.
pub(crate) fn crc32(bytes: &[u8]) -> u32 {
    if cfg!(target_arch = "wasm32") {
        interleaved(bytes)
    } else {
        crc32fast::hash(bytes)
    }
}

/// Parts whose CRCs run side by side: enough to hide the table loads' latency.
const STREAMS: usize = 4;

/// Buffers shorter than this go to crc32fast whole (joining parts costs a few µs).
const SHORT: usize = 4096;

/// Slicing-by-8 tables: `TABLES[k][b]` is the CRC of byte `b` followed by `k` zero bytes.
static TABLES: [[u32; 256]; 8] = tables();

const fn tables() -> [[u32; 256]; 8] {
    let mut t = [[0u32; 256]; 8];
    let mut i = 0;
    while i < 256 {
        let mut c = i as u32;
        let mut k = 0;
        while k < 8 {
            c = if c & 1 != 0 {
                0xEDB8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
            k += 1;
        }
        t[0][i] = c;
        i += 1;
    }
    let mut s = 1;
    while s < 8 {
        let mut i = 0;
        while i < 256 {
            let p = t[s - 1][i];
            t[s][i] = (p >> 8) ^ t[0][(p & 0xff) as usize];
            i += 1;
        }
        s += 1;
    }
    t
}

/// The running (inverted) CRC `crc` after the eight bytes of `word` (little-endian).
#[inline(always)]
fn fold8(crc: u32, word: u64) -> u32 {
    let x = word ^ u64::from(crc);
    let byte = |k: u32| ((x >> (8 * k)) & 0xff) as usize;
    TABLES[7][byte(0)]
        ^ TABLES[6][byte(1)]
        ^ TABLES[5][byte(2)]
        ^ TABLES[4][byte(3)]
        ^ TABLES[3][byte(4)]
        ^ TABLES[2][byte(5)]
        ^ TABLES[1][byte(6)]
        ^ TABLES[0][byte(7)]
}

/// The CRC of `bytes` as [`STREAMS`] interleaved parts of whole words, then the tail.
#[cfg_attr(not(target_arch = "wasm32"), allow(dead_code))]
fn interleaved(bytes: &[u8]) -> u32 {
    if bytes.len() < SHORT {
        return crc32fast::hash(bytes);
    }
    let part = bytes.len() / STREAMS / 8 * 8;
    let (a, rest) = bytes.split_at(part);
    let (b, rest) = rest.split_at(part);
    let (c, rest) = rest.split_at(part);
    let (d, tail) = rest.split_at(part);
    // (Indexing each part in one loop is faster in wasm than iterating the four.)
    let word = |s: &[u8], i: usize| u64::from_le_bytes(s[i..i + 8].try_into().unwrap_or_default());
    let mut crc = [!0u32; STREAMS];
    let mut i = 0;
    while i < part {
        crc[0] = fold8(crc[0], word(a, i));
        crc[1] = fold8(crc[1], word(b, i));
        crc[2] = fold8(crc[2], word(c, i));
        crc[3] = fold8(crc[3], word(d, i));
        i += 8;
    }
    let len = part as u64;
    let mut whole = crc32fast::Hasher::new_with_initial_len(!crc[0], len);
    for &c in &crc[1..] {
        whole.combine(&crc32fast::Hasher::new_with_initial_len(!c, len));
    }
    whole.update(tail);
    whole.finalize()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_interleaved_crc_is_crc32fasts_for_every_length_and_content() {
        let mut state = 0x9E37_79B9_7F4A_7C15u64;
        let mut bytes = Vec::new();
        for _ in 0..70_000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            bytes.push((state >> 24) as u8);
        }
        let lengths = (0..200).chain([
            SHORT - 1,
            SHORT,
            SHORT + 1,
            SHORT + 31,
            65_536,
            65_537,
            69_999,
            70_000,
        ]);
        for n in lengths {
            assert_eq!(
                interleaved(&bytes[..n]),
                crc32fast::hash(&bytes[..n]),
                "{n} bytes"
            );
            assert_eq!(
                interleaved(&bytes[3..3 + n.min(bytes.len() - 3)]),
                crc32fast::hash(&bytes[3..3 + n.min(bytes.len() - 3)]),
                "{n} bytes, unaligned"
            );
        }
        assert_eq!(
            interleaved(&[0xAB; 10_000]),
            crc32fast::hash(&[0xAB; 10_000])
        );
        // The check value of CRC-32/ISO-HDLC.
        assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
    }
}
