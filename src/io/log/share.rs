//! One log read by several readers side by side (the page's workers, one per core): each reads a
//! share of the chunks the index lists for the topic, and the first appends the others' samples
//! to its own before it makes the table — the table, warnings and errors those of one reader.
//!
//! How it stays exact: every share reads the same footer and index, so each makes the same plan
//! (topic, chunk list, whether to split). Share k of n takes the k-th contiguous run of the
//! chunks (by count), in file order. A share k > 0 keeps both stamps of each sample (which one
//! the time column uses is decided at the log's first sample, in share 0 unless it has none) and
//! hands over what it saw: its chunks, the topics its chunks defined, its samples, its warnings
//! from the chunks, and its undecodable messages. Share 0 checks that the chunks are those it
//! expects and appends them in order; when a share fails or does not match, share 0 reads those
//! chunks itself ([`super::LogReader::read_rest`]).
//!
//! A file without a usable index (scanned in order), a ULog, fewer chunks than readers, or a
//! topic whose columns would exceed [`SPLIT_LIMIT`] (share 0 would hold its own and a share's
//! samples at once) is not split: share 0 reads it all and the others read nothing.

use super::bytes::Cursor;
use super::collect::Columns;
use super::{LogIntegrity, VarianceRange};
use crate::error::{Error, Result};

/// Columns (bytes) above which a read is not split.
pub(crate) const SPLIT_LIMIT: u64 = 1 << 30;

/// Which share of a log's chunks a reader takes: `index` of `of` (0 ≤ index < of).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Share {
    /// This reader's share, from 0 (the one that makes the table).
    pub index: usize,
    /// Readers in all.
    pub of: usize,
}

impl Share {
    /// One reader for the whole log.
    pub const WHOLE: Share = Share { index: 0, of: 1 };

    /// A share, checked.
    ///
    /// # Errors
    /// [`Error::InvalidOption`] unless `index < of` and `of` ≤ 64.
    pub fn new(index: usize, of: usize) -> Result<Share> {
        if of == 0 || index >= of || of > 64 {
            return Err(Error::InvalidOption {
                name: "share".into(),
                message: format!(
                    "share {index} of {of}: the index must be below the count, at most 64"
                ),
            });
        }
        Ok(Share { index, of })
    }

    /// The chunks (`targets`, in file order) of each share, or `None` when not split.
    pub(crate) fn runs(self, targets: &[u64], columns_bytes: u64) -> Option<Vec<Vec<u64>>> {
        if self.of < 2 || targets.len() < self.of || columns_bytes > SPLIT_LIMIT {
            return None;
        }
        let bound = |k: usize| k * targets.len() / self.of;
        Some(
            (0..self.of)
                .map(|k| targets[bound(k)..bound(k + 1)].to_vec())
                .collect(),
        )
    }
}

/// A topic a share's chunks defined: name, type and IMU columns (as the collector holds them).
pub(crate) type ShareTopic = (String, String, Option<std::result::Result<Columns, String>>);

/// What a share k > 0 read, for share 0 to append ([`super::LogReader::finish_share`]).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LogShare {
    /// The chunks it read (file offsets, in order).
    pub(crate) taken: Vec<u64>,
    /// Every topic it knew, in the order it registered them.
    pub(crate) topics: Vec<ShareTopic>,
    /// The topic read.
    pub(crate) chosen: String,
    /// Each sample's primary stamp (0 when it has none) and log time, ns.
    pub(crate) stamps: Vec<i64>,
    pub(crate) log: Vec<i64>,
    /// Its values, in [`Columns`] order.
    pub(crate) columns: Vec<Vec<f64>>,
    /// Warnings from its chunks.
    pub(crate) warnings: Vec<String>,
    /// Messages that could not be decoded: count and the first.
    pub(crate) bad: (u64, Option<String>),
    /// Per sample, what its message flags as not provided (empty when none does).
    pub(crate) flags: Vec<u8>,
    /// The variances its messages state (gyro, accel).
    pub(crate) stated: [Option<VarianceRange>; 2],
    /// The CRCs of its chunks.
    pub(crate) integrity: LogIntegrity,
}

const MAGIC: &[u8; 8] = b"GKSHARE2";
const WHAT: &str = "log share";

fn columns_code(c: &Option<std::result::Result<Columns, String>>) -> u8 {
    match c {
        None => 0,
        Some(Ok(Columns::Both)) => 1,
        Some(Ok(Columns::Gyro)) => 2,
        Some(Ok(Columns::Accel)) => 3,
        Some(Err(_)) => 4,
    }
}

/// Writes to `sink` in pieces of at most 64 KiB.
struct Writer<'a, F: FnMut(&[u8])> {
    buf: Vec<u8>,
    sink: &'a mut F,
}

impl<F: FnMut(&[u8])> Writer<'_, F> {
    fn bytes(&mut self, b: &[u8]) {
        if self.buf.len() + b.len() > 1 << 16 {
            self.flush();
        }
        if b.len() > 1 << 16 {
            (self.sink)(b);
        } else {
            self.buf.extend_from_slice(b);
        }
    }
    fn u64(&mut self, v: u64) {
        self.bytes(&v.to_le_bytes());
    }
    fn str(&mut self, s: &str) {
        // Strings here are topic names, types and warnings: far below 4 GiB.
        let s = &s.as_bytes()[..s.len().min(u32::MAX as usize)];
        self.bytes(&(s.len() as u32).to_le_bytes());
        self.bytes(s);
    }
    fn flush(&mut self) {
        if !self.buf.is_empty() {
            (self.sink)(&self.buf);
            self.buf.clear();
        }
    }
}

/// What a share says besides its samples: the encoding's head, read first (it is small), so
/// that the samples can be appended in pieces from where they lie.
#[derive(Debug, Clone, PartialEq, Default)]
pub(crate) struct ShareHead {
    pub(crate) taken: Vec<u64>,
    pub(crate) topics: Vec<ShareTopic>,
    pub(crate) chosen: String,
    pub(crate) rows: usize,
    pub(crate) columns: usize,
    pub(crate) warnings: Vec<String>,
    pub(crate) bad: (u64, Option<String>),
    /// The samples' flags follow the columns (one byte a sample).
    pub(crate) flagged: bool,
    pub(crate) stated: [Option<VarianceRange>; 2],
    pub(crate) integrity: LogIntegrity,
}

impl ShareHead {
    /// Bytes of the samples: the two stamps and the columns, 8 bytes each, then the flags.
    fn samples_len(&self) -> Option<usize> {
        self.rows
            .checked_mul(8)
            .and_then(|r| r.checked_mul(self.columns + 2))
            .and_then(|b| b.checked_add(if self.flagged { self.rows } else { 0 }))
    }

    fn write<F: FnMut(&[u8])>(&self, w: &mut Writer<'_, F>) {
        w.u64(self.taken.len() as u64);
        for &t in &self.taken {
            w.u64(t);
        }
        w.u64(self.topics.len() as u64);
        for (name, type_name, imu) in &self.topics {
            w.str(name);
            w.str(type_name);
            w.bytes(&[columns_code(imu)]);
            if let Some(Err(why)) = imu {
                w.str(why);
            }
        }
        w.str(&self.chosen);
        w.u64(self.rows as u64);
        w.u64(self.columns as u64);
        w.u64(self.warnings.len() as u64);
        for s in &self.warnings {
            w.str(s);
        }
        w.u64(self.bad.0);
        w.bytes(&[u8::from(self.bad.1.is_some())]);
        if let Some(first) = &self.bad.1 {
            w.str(first);
        }
        let i = &self.integrity;
        for n in [i.crc_checked, i.crc_absent, i.crc_unchecked] {
            w.u64(n);
        }
        for range in &self.stated {
            w.bytes(&[u8::from(range.is_some())]);
            if let Some(r) = range {
                w.u64(r.messages);
                for v in r.min.iter().chain(&r.max) {
                    w.bytes(&v.to_le_bytes());
                }
            }
        }
        w.bytes(&[u8::from(self.flagged)]);
    }

    fn len(&self) -> usize {
        let mut n = 0;
        let mut count = |b: &[u8]| n += b.len();
        let mut w = Writer {
            buf: Vec::new(),
            sink: &mut count,
        };
        self.write(&mut w);
        w.flush();
        n
    }

    /// The head from the front of a share's encoding, and where its samples start, given the
    /// share's whole length. The first 16 bytes (magic and the head's length) tell how many
    /// bytes `read(at, out)` is asked for.
    ///
    /// # Errors
    /// [`Error::BadLog`] (format "log share") naming the offset of what does not fit, also
    /// when the samples the head announces are not the bytes that follow it.
    pub(crate) fn read(
        total: usize,
        read: &mut dyn FnMut(usize, &mut [u8]),
    ) -> Result<(ShareHead, usize)> {
        let mut front = [0u8; 16];
        if total < front.len() {
            return Err(Cursor::new(&[], 0, WHAT).error("shorter than a share's head"));
        }
        read(0, &mut front);
        let mut c = Cursor::new(&front, 0, WHAT);
        if c.take(8, "magic")? != MAGIC {
            return Err(c.error("not a gyrokit log share"));
        }
        let n = c.u64("head length")?;
        let n = usize::try_from(n)
            .ok()
            .filter(|&n| n <= total - 16)
            .ok_or_else(|| c.error(format!("a head of {n} bytes in a share of {total}")))?;
        let mut head = vec![0u8; n];
        read(16, &mut head);
        let h = ShareHead::decode(&head)?;
        if h.samples_len() != Some(total - 16 - n) {
            return Err(Cursor::new(&[], (16 + n) as u64, WHAT).error(format!(
                "{} rows of {} columns{} announced, {} bytes of samples",
                h.rows,
                h.columns,
                if h.flagged { " and flags" } else { "" },
                total - 16 - n
            )));
        }
        Ok((h, 16 + n))
    }

    fn decode(head: &[u8]) -> Result<ShareHead> {
        let mut c = Cursor::new(head, 16, WHAT);
        let count = |c: &mut Cursor<'_>, what: &str, size: usize| -> Result<usize> {
            let n = c.u64(what)?;
            usize::try_from(n)
                .ok()
                .filter(|&n| n.saturating_mul(size) <= c.remaining())
                .ok_or_else(|| c.error(format!("{what} {n}: more than the share holds")))
        };
        let n = count(&mut c, "chunk count", 8)?;
        let mut taken = Vec::with_capacity(n);
        for _ in 0..n {
            taken.push(c.u64("chunk offset")?);
        }
        let n = count(&mut c, "topic count", 9)?;
        let mut topics = Vec::with_capacity(n);
        for _ in 0..n {
            let name = c.string("topic name")?.to_owned();
            let type_name = c.string("topic type")?.to_owned();
            let imu = match c.take(1, "topic columns")?[0] {
                0 => None,
                1 => Some(Ok(Columns::Both)),
                2 => Some(Ok(Columns::Gyro)),
                3 => Some(Ok(Columns::Accel)),
                4 => Some(Err(c.string("topic refusal")?.to_owned())),
                k => return Err(c.error(format!("topic columns code {k}"))),
            };
            topics.push((name, type_name, imu));
        }
        let chosen = c.string("topic read")?.to_owned();
        let rows = c.u64("rows")?;
        let columns = c.u64("columns")?;
        let (Ok(rows), true) = (usize::try_from(rows), columns <= 6) else {
            return Err(c.error(format!("{rows} rows of {columns} columns")));
        };
        let n = count(&mut c, "warning count", 4)?;
        let mut warnings = Vec::with_capacity(n);
        for _ in 0..n {
            warnings.push(c.string("warning")?.to_owned());
        }
        let bad_count = c.u64("undecoded count")?;
        let first = match c.take(1, "undecoded first")?[0] {
            0 => None,
            _ => Some(c.string("undecoded first")?.to_owned()),
        };
        let integrity = LogIntegrity {
            crc_checked: c.u64("CRCs checked")?,
            crc_absent: c.u64("CRCs absent")?,
            crc_unchecked: c.u64("CRCs unchecked")?,
        };
        let mut stated = [None; 2];
        for range in &mut stated {
            if c.take(1, "stated variance")?[0] != 0 {
                let messages = c.u64("stated variance messages")?;
                let mut v = [0.0; 6];
                for x in &mut v {
                    *x = f64::from_bits(c.u64("stated variance")?);
                }
                *range = Some(VarianceRange {
                    messages,
                    min: [v[0], v[1], v[2]],
                    max: [v[3], v[4], v[5]],
                });
            }
        }
        let flagged = c.take(1, "flags")?[0] != 0;
        if c.remaining() != 0 {
            return Err(c.error(format!("{} bytes after the head's end", c.remaining())));
        }
        Ok(ShareHead {
            taken,
            topics,
            chosen,
            rows,
            columns: columns as usize,
            warnings,
            bad: (bad_count, first),
            flagged,
            stated,
            integrity,
        })
    }
}

/// Reads `n` 8-byte values from `at` (where `read` takes them), in pieces of 64 KiB, into `out`.
pub(crate) fn read_words<T>(
    read: &mut dyn FnMut(usize, &mut [u8]),
    at: usize,
    n: usize,
    out: &mut Vec<T>,
    from: fn([u8; 8]) -> T,
) {
    let mut buf = vec![0u8; 1 << 16];
    out.reserve(n);
    let mut done = 0;
    while done < n {
        let m = (n - done).min(buf.len() / 8);
        read(at + 8 * done, &mut buf[..8 * m]);
        out.extend(
            buf[..8 * m]
                .chunks_exact(8)
                .map(|x| from(<[u8; 8]>::try_from(x).unwrap_or_default())),
        );
        done += m;
    }
}

impl LogShare {
    /// Samples in it.
    pub fn rows(&self) -> usize {
        self.stamps.len()
    }

    fn head(&self) -> ShareHead {
        ShareHead {
            taken: self.taken.clone(),
            topics: self.topics.clone(),
            chosen: self.chosen.clone(),
            rows: self.stamps.len(),
            columns: self.columns.len(),
            warnings: self.warnings.clone(),
            bad: self.bad.clone(),
            flagged: !self.flags.is_empty(),
            stated: self.stated,
            integrity: self.integrity,
        }
    }

    /// The encoded size, bytes.
    pub fn encoded_len(&self) -> usize {
        let head = self.head();
        16 + head.len() + head.samples_len().unwrap_or(usize::MAX - 16 - head.len())
    }

    /// Writes the share to `sink` in pieces (little-endian; strings with a `u32` length): the
    /// magic, the head's length, the head (chunks, topics, the topic read, rows, columns,
    /// warnings, undecoded messages), then the primary stamps, the log times and each column.
    pub fn encode(&self, mut sink: impl FnMut(&[u8])) {
        let head = self.head();
        let mut w = Writer {
            buf: Vec::with_capacity(1 << 16),
            sink: &mut sink,
        };
        w.bytes(MAGIC);
        w.u64(head.len() as u64);
        head.write(&mut w);
        for series in [&self.stamps, &self.log] {
            for v in series {
                w.bytes(&v.to_le_bytes());
            }
        }
        for c in &self.columns {
            for v in c {
                w.bytes(&v.to_le_bytes());
            }
        }
        for piece in self.flags.chunks(1 << 16) {
            w.bytes(piece);
        }
        w.flush();
    }

    /// The share as one buffer.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(self.encoded_len());
        self.encode(|b| out.extend_from_slice(b));
        out
    }

    /// Reads what [`encode`](Self::encode) wrote.
    ///
    /// # Errors
    /// [`Error::BadLog`] (format "log share") naming the offset of what does not fit.
    pub fn decode(bytes: &[u8]) -> Result<LogShare> {
        let mut read = |at: usize, out: &mut [u8]| out.copy_from_slice(&bytes[at..at + out.len()]);
        let (h, mut at) = ShareHead::read(bytes.len(), &mut read)?;
        let mut stamps = Vec::new();
        read_words(&mut read, at, h.rows, &mut stamps, i64::from_le_bytes);
        at += 8 * h.rows;
        let mut log = Vec::new();
        read_words(&mut read, at, h.rows, &mut log, i64::from_le_bytes);
        at += 8 * h.rows;
        let mut columns = Vec::new();
        for _ in 0..h.columns {
            let mut c = Vec::new();
            read_words(&mut read, at, h.rows, &mut c, f64::from_le_bytes);
            at += 8 * h.rows;
            columns.push(c);
        }
        let flags = if h.flagged {
            bytes[at..at + h.rows].to_vec()
        } else {
            Vec::new()
        };
        Ok(LogShare {
            taken: h.taken,
            topics: h.topics,
            chosen: h.chosen,
            stamps,
            log,
            columns,
            warnings: h.warnings,
            bad: h.bad,
            flags,
            stated: h.stated,
            integrity: h.integrity,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> LogShare {
        LogShare {
            taken: vec![100, 2000],
            topics: vec![
                (
                    "/imu".into(),
                    "sensor_msgs/Imu".into(),
                    Some(Ok(Columns::Both)),
                ),
                ("/s".into(), "std_msgs/String".into(), None),
                (
                    "/x".into(),
                    "sensor_msgs/Imu".into(),
                    Some(Err("no".into())),
                ),
            ],
            chosen: "/imu".into(),
            stamps: vec![5, 0, 7],
            log: vec![6, 7, 8],
            columns: (0..6).map(|k| vec![k as f64, -0.5, f64::NAN]).collect(),
            warnings: vec!["w1".into(), "ü".into()],
            bad: (2, Some("byte 9: short".into())),
            flags: vec![0, 3, 1],
            stated: [
                None,
                Some(VarianceRange {
                    messages: 2,
                    min: [1e-4, 2e-4, 3e-4],
                    max: [1e-4, 2.5e-4, 3e-4],
                }),
            ],
            integrity: LogIntegrity {
                crc_checked: 4,
                crc_absent: 1,
                crc_unchecked: 0,
            },
        }
    }

    #[test]
    fn a_share_reads_back_as_written_and_its_length_is_known() {
        let s = sample();
        let b = s.to_bytes();
        assert_eq!(b.len(), s.encoded_len());
        let back = LogShare::decode(&b).unwrap();
        assert_eq!(back.taken, s.taken);
        assert_eq!(back.topics, s.topics);
        assert_eq!(back.stamps, s.stamps);
        assert_eq!(back.log, s.log);
        assert_eq!(back.warnings, s.warnings);
        assert_eq!(back.bad, s.bad);
        assert_eq!(back.flags, s.flags);
        assert_eq!(back.stated, s.stated);
        assert_eq!(back.integrity, s.integrity);
        for (a, b) in back.columns.iter().zip(&s.columns) {
            assert_eq!(
                a.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                b.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
            );
        }
        let empty = LogShare::default();
        assert_eq!(LogShare::decode(&empty.to_bytes()).unwrap(), empty);
    }

    #[test]
    fn a_cut_or_altered_share_is_an_error_never_a_panic() {
        let b = sample().to_bytes();
        for cut in 0..b.len() {
            assert!(LogShare::decode(&b[..cut]).is_err(), "cut at {cut}");
        }
        for at in 0..b.len() {
            for v in [0u8, 0xff, 0x7f] {
                let mut m = b.clone();
                m[at] = v;
                let _ = LogShare::decode(&m);
            }
        }
        let mut longer = b.clone();
        longer.push(0);
        assert!(LogShare::decode(&longer).is_err());
    }

    #[test]
    fn shares_split_the_chunks_in_contiguous_runs_unless_too_few_or_too_big() {
        let t: Vec<u64> = (0..7).collect();
        let runs = Share::new(0, 3).unwrap().runs(&t, 0).unwrap();
        assert_eq!(runs, vec![vec![0, 1], vec![2, 3], vec![4, 5, 6]]);
        assert_eq!(Share::new(0, 8).unwrap().runs(&t, 0), None);
        assert_eq!(Share::WHOLE.runs(&t, 0), None);
        assert_eq!(Share::new(1, 2).unwrap().runs(&t, SPLIT_LIMIT + 1), None);
        assert!(Share::new(2, 2).is_err() && Share::new(0, 0).is_err());
    }
}
