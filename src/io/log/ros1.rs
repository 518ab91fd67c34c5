//! ROS 1 bag v2.0 (wiki.ros.org/Bags/Format/2.0).
//!
//! After the 13-byte magic, records: `u32` header length, header fields (`u32` length, then
//! `name=value`), `u32` data length, data. The bag header (op 0x03) gives `index_pos`; chunks
//! (op 0x05, `compression` none / bz2 / lz4, `size` uncompressed) hold connection (0x07) and
//! message data (0x02: `conn`, `time` = u32 sec, u32 nsec) records; the index section at
//! `index_pos` holds the connections again and one chunk info (0x06: `chunk_pos`, and per
//! connection its message count) per chunk.
//!
//! With the file size known and an index present, the index is read first: the topic is chosen
//! from its counts and only the chunks that hold it are read. Otherwise (no size, an index that
//! is missing or does not fit the file — a bag still being recorded or cut short) every record is
//! read in order.

use std::collections::HashMap;

use super::bytes::{le_u32, Cursor};
use super::collect::{Collector, Columns};
use super::decompress::{Decompressor, MAX_CHUNK};
use super::ids::ById;
use super::msgdef::{Encoding, ImuPlan};
use super::{Format, Step};
use crate::error::{Error, Result};

const FORMAT: &str = "ROS 1 bag";
const MAGIC_LEN: u64 = 13;
/// The largest record header read (connection headers carry message definitions).
const MAX_HEADER: u32 = 16 << 20;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum State {
    Magic,
    /// Records in file order.
    Records,
    /// The index section, from `index_pos` to the end.
    Index,
    /// The chunks of the chosen topic, from the index.
    Chunks,
}

#[derive(Debug)]
struct Conn {
    topic: usize,
    plan: Option<ImuPlan>,
}

/// The ROS 1 bag reader.
#[derive(Debug)]
pub(crate) struct Ros1 {
    file_size: Option<u64>,
    state: State,
    conns: ById<Conn>,
    /// From the chunk infos: (chunk_pos, [(conn, count)]).
    chunk_infos: Vec<(u64, Vec<(u32, u32)>)>,
    /// Chunk positions still to read (index mode), in reverse order.
    targets: Vec<u64>,
    index_pos: u64,
    /// Decode failures, for the warning: (count, first offset and message).
    bad: (u64, Option<String>),
    /// The index was found unusable: read in order, never jump to it again.
    scan_only: bool,
    dec: Decompressor,
}

/// One record's header (its fields checked whole, read where asked: nothing is allocated per
/// record) and data.
struct Record<'a> {
    header: &'a [u8],
    data: &'a [u8],
    len: u64,
}

impl<'a> Record<'a> {
    /// The value of the first field `name` (which holds no `=`).
    fn field(&self, name: &[u8]) -> Option<&'a [u8]> {
        let mut rest = self.header;
        while let Some(n) = le_u32(rest, 0) {
            let end = (n as usize).checked_add(4)?;
            let field = rest.get(4..end)?;
            rest = &rest[end..];
            if field.len() > name.len() && field[name.len()] == b'=' && field.starts_with(name) {
                return Some(&field[name.len() + 1..]);
            }
        }
        None
    }

    fn op(&self) -> Option<u8> {
        self.field(b"op").and_then(|v| v.first().copied())
    }

    fn u32(&self, name: &str, at: u64) -> Result<u32> {
        self.field(name.as_bytes())
            .and_then(|v| le_u32(v, 0))
            .ok_or_else(|| bad(at, format!("the record has no 4-byte field `{name}`")))
    }

    fn u64(&self, name: &str, at: u64) -> Result<u64> {
        self.field(name.as_bytes())
            .and_then(|v| super::bytes::le_u64(v, 0))
            .ok_or_else(|| bad(at, format!("the record has no 8-byte field `{name}`")))
    }
}

fn bad(offset: u64, message: String) -> Error {
    Error::BadLog {
        format: FORMAT,
        offset,
        message,
    }
}

/// The record at the front of `data` (at file offset `at`): `Ok(None)` if it is not all there,
/// with its total length when the lengths are.
fn record(
    data: &[u8],
    at: u64,
    limit: Option<u64>,
) -> Result<std::result::Result<Record<'_>, Option<u64>>> {
    let Some(header_len) = le_u32(data, 0) else {
        return Ok(Err(None));
    };
    if header_len > MAX_HEADER {
        return Err(bad(
            at,
            format!("a record header of {header_len} bytes (at most {MAX_HEADER})"),
        ));
    }
    let data_at = 4 + header_len as usize;
    let Some(data_len) = le_u32(data, data_at) else {
        return Ok(Err(None));
    };
    let total = 8 + u64::from(header_len) + u64::from(data_len);
    if u64::from(data_len) > MAX_CHUNK {
        return Err(bad(
            at,
            format!("a record of {data_len} bytes of data (at most {MAX_CHUNK})"),
        ));
    }
    if let Some(limit) = limit {
        if at.saturating_add(total) > limit {
            return Ok(Err(Some(total)));
        }
    }
    if (data.len() as u64) < total {
        return Ok(Err(Some(total)));
    }
    let header = &data[4..data_at];
    check_header(header, at + 4)?;
    let body = &data[data_at + 4..total as usize];
    Ok(Ok(Record {
        header,
        data: body,
        len: total,
    }))
}

/// Checks that a record header is whole `name=value` fields, each after its `u32` length.
fn check_header(header: &[u8], at: u64) -> Result<()> {
    let mut c = Cursor::new(header, at, FORMAT);
    while c.remaining() > 0 {
        let n = c.u32("a header field's length")?;
        let field = c.take(u64::from(n), "a header field")?;
        if !field.contains(&b'=') {
            return Err(c.error("a header field without `=`"));
        }
    }
    Ok(())
}

/// The front of a record the file ends inside: its header, and the data that is there.
fn cut_record(data: &[u8], at: u64) -> Option<Record<'_>> {
    let header_len = le_u32(data, 0)?;
    let data_at = 4usize.checked_add(usize::try_from(header_len).ok()?)?;
    le_u32(data, data_at)?;
    let header = data.get(4..data_at)?;
    check_header(header, at + 4).ok()?;
    Some(Record {
        header,
        data: data.get(data_at + 4..)?,
        len: data.len() as u64,
    })
}

impl Ros1 {
    pub(crate) fn new(file_size: Option<u64>) -> Self {
        Ros1 {
            file_size,
            state: State::Magic,
            conns: ById::default(),
            chunk_infos: Vec::new(),
            targets: Vec::new(),
            index_pos: 0,
            bad: (0, None),
            scan_only: false,
            dec: Decompressor::default(),
        }
    }

    /// Registers a connection record.
    fn connection(&mut self, rec: &Record<'_>, at: u64, c: &mut Collector) -> Result<()> {
        let id = rec.u32("conn", at)?;
        if self.conns.contains(id) {
            return Ok(());
        }
        let topic = String::from_utf8_lossy(rec.field(b"topic").unwrap_or_default()).into_owned();
        let mut inner = Vec::new();
        let mut cur = Cursor::new(rec.data, at, FORMAT);
        while cur.remaining() > 0 {
            let n = cur.u32("a connection field's length")?;
            let f = cur.take(u64::from(n), "a connection field")?;
            if let Some(eq) = memchr::memchr(b'=', f) {
                inner.push((&f[..eq], &f[eq + 1..]));
            }
        }
        let get = |k: &[u8]| {
            inner
                .iter()
                .find(|(n, _)| *n == k)
                .map(|(_, v)| String::from_utf8_lossy(v).into_owned())
                .unwrap_or_default()
        };
        let type_name = get(b"type");
        let is_imu = type_name == "sensor_msgs/Imu";
        let plan =
            is_imu.then(|| ImuPlan::new(&type_name, &get(b"message_definition"), Encoding::Ros1));
        let imu = plan
            .as_ref()
            .map(|p| p.as_ref().map(|_| Columns::Both).map_err(Clone::clone));
        let topic = c.topic(&topic, &type_name, imu);
        self.conns.insert(
            id,
            Conn {
                topic,
                plan: plan.and_then(|p| p.ok()),
            },
        );
        Ok(())
    }

    /// A message data record.
    fn message(&mut self, rec: &Record<'_>, at: u64, c: &mut Collector) -> Result<()> {
        let id = rec.u32("conn", at)?;
        let time = rec.u64("time", at)?;
        let log_ns = i64::from(time as u32) * 1_000_000_000 + i64::from((time >> 32) as u32);
        let Some(conn) = self.conns.get(id) else {
            return Err(bad(
                at,
                format!(
                    "a message of connection {id}, which no connection record defined before it"
                ),
            ));
        };
        c.message(conn.topic, log_ns);
        if let (true, Some(plan)) = (c.keeps(conn.topic), &conn.plan) {
            match plan.decode(rec.data) {
                Ok(v) => {
                    let stamp = plan.has_stamp.then_some(v.stamp);
                    c.sample_imu(conn.topic, stamp, log_ns, &v, plan.has_variance);
                }
                Err(why) => {
                    self.bad.0 += 1;
                    if self.bad.1.is_none() {
                        self.bad.1 = Some(format!("byte {at}: {why}"));
                    }
                }
            }
        }
        Ok(())
    }

    /// The records inside a chunk; `cut`: the file ends inside it, read the complete records at
    /// its front. Returns the messages read.
    fn chunk(&mut self, rec: &Record<'_>, at: u64, c: &mut Collector, cut: bool) -> Result<usize> {
        let kind =
            String::from_utf8_lossy(rec.field(b"compression").unwrap_or(b"none")).into_owned();
        let size = rec.u32("size", at)?;
        let inner = self
            .dec
            .chunk(&kind, rec.data, u64::from(size), cut, FORMAT, at)?;
        let result = self.chunk_records(&inner, &kind, at, c, cut);
        self.dec.give_back(inner);
        result
    }

    /// The records of a chunk, uncompressed.
    fn chunk_records(
        &mut self,
        inner: &[u8],
        kind: &str,
        at: u64,
        c: &mut Collector,
        cut: bool,
    ) -> Result<usize> {
        let mut pos = 0usize;
        let mut messages = 0;
        while pos < inner.len() {
            let here = pos as u64;
            let found = record(&inner[pos..], here, None).map_err(|e| in_chunk(e, at, kind))?;
            let r = match found {
                Ok(r) => r,
                Err(_) if cut => break,
                Err(_) => {
                    return Err(bad(at, format!("the {kind} chunk's record at its byte {pos} runs past its end ({} bytes)", inner.len())));
                }
            };
            messages += usize::from(r.op() == Some(0x02));
            match r.op() {
                Some(0x07) => self.connection(&r, at, c),
                Some(0x02) => self.message(&r, at, c),
                _ => Ok(()),
            }
            .map_err(|e| in_chunk(e, at, kind))?;
            pos += r.len as usize;
        }
        Ok(messages)
    }

    fn chunk_info(&mut self, rec: &Record<'_>, at: u64) -> Result<()> {
        let pos = rec.u64("chunk_pos", at)?;
        let mut cur = Cursor::new(rec.data, at, FORMAT);
        let mut counts = Vec::new();
        while cur.remaining() >= 8 {
            counts.push((cur.u32("conn")?, cur.u32("count")?));
        }
        self.chunk_infos.push((pos, counts));
        Ok(())
    }

    /// After the index: the topic, and the chunks to read.
    fn plan_chunks(&mut self, c: &mut Collector) -> Step {
        let mut per_topic: HashMap<usize, u64> = HashMap::new();
        for (_, counts) in &self.chunk_infos {
            for (conn, n) in counts {
                if let Some(k) = self.conns.get(*conn) {
                    *per_topic.entry(k.topic).or_default() += u64::from(*n);
                }
            }
        }
        let counts: Vec<(usize, u64)> = per_topic.into_iter().collect();
        let Some(chosen) = c.counts_from_index(&counts, self.file_size.unwrap_or(0) / 32) else {
            return Step::Done; // the error is given at the end
        };
        let misplaced = self
            .chunk_infos
            .iter()
            .find(|(p, _)| *p < MAGIC_LEN || *p >= self.index_pos);
        if let Some((p, _)) = misplaced {
            // A damaged index: its chunks are found by reading the records in order (dropping
            // the chunk it misplaces would lose its messages silently).
            c.warnings.push(format!(
                "the bag's index lists a chunk at byte {p}, outside the data (bytes {MAGIC_LEN} to \
                 {}): its records were read in order instead",
                self.index_pos
            ));
            self.state = State::Records;
            self.scan_only = true;
            return if c.scans() {
                Step::Seek(MAGIC_LEN)
            } else {
                Step::Done
            };
        }
        let mut targets: Vec<u64> = self
            .chunk_infos
            .iter()
            .filter(|(_, counts)| {
                counts.iter().any(|(conn, n)| {
                    *n > 0 && self.conns.get(*conn).is_some_and(|k| k.topic == chosen)
                })
            })
            .map(|(pos, _)| *pos)
            .collect();
        targets.sort_unstable();
        targets.dedup();
        let mut targets = c.plan(targets);
        targets.reverse();
        self.targets = targets;
        self.state = State::Chunks;
        self.next_target()
    }

    fn next_target(&mut self) -> Step {
        match self.targets.pop() {
            Some(p) => Step::Seek(p),
            None => Step::Done,
        }
    }

    fn record_step(&mut self, data: &[u8], at: u64, c: &mut Collector) -> Result<Step> {
        let limit = self.file_size;
        let r = match record(data, at, limit)? {
            Ok(r) => r,
            Err(Some(total)) if limit.is_some_and(|l| at.saturating_add(total) > l) => {
                if self.state == State::Index {
                    // The index is cut: read the records in order instead, once.
                    c.warnings.push(format!(
                        "the bag's index is cut at byte {at}: its records were read in order"
                    ));
                    self.chunk_infos.clear();
                    self.state = State::Records;
                    self.scan_only = true;
                    if !c.scans() {
                        return Ok(Step::Done);
                    }
                    return Ok(Step::Seek(MAGIC_LEN));
                }
                return Ok(Step::NeedMore); // cut short: `end` says so
            }
            Err(_) => return Ok(Step::NeedMore),
        };
        let len = r.len as usize;
        match (self.state, r.op()) {
            (State::Chunks, Some(0x05)) => {
                self.chunk(&r, at, c, false)?;
                return Ok(self.next_target());
            }
            (State::Chunks, op) => {
                // (A bag header here too: jumping to its index again would loop.)
                return Err(bad(
                    at,
                    format!("the index's chunk_pos points to a record of op {op:?}, not a chunk"),
                ));
            }
            (State::Index, Some(0x07)) => self.connection(&r, at, c)?,
            (State::Index, Some(0x06)) => self.chunk_info(&r, at)?,
            (State::Index, _) => {}
            (_, Some(0x03)) => {
                self.index_pos = r.u64("index_pos", at)?;
                if let (Some(size), false) = (self.file_size, self.scan_only) {
                    if self.index_pos >= at + r.len && self.index_pos < size {
                        self.state = State::Index;
                        return Ok(Step::Seek(self.index_pos));
                    }
                    c.warnings.push(format!(
                        "the bag has no index (index_pos {} in a file of {size} bytes: still being \
                         recorded, or cut short): its records were read in order",
                        self.index_pos
                    ));
                }
                if !c.scans() {
                    return Ok(Step::Done); // read in order by share 0
                }
            }
            (_, Some(0x05)) => {
                self.chunk(&r, at, c, false)?;
            }
            (_, Some(0x07)) => self.connection(&r, at, c)?,
            (_, Some(0x02)) => self.message(&r, at, c)?,
            (_, Some(0x04 | 0x06)) => {}
            (_, op) => return Err(bad(at, format!("a record of unknown op {op:?}"))),
        }
        if self.state == State::Index && self.file_size == Some(at + r.len) {
            return Ok(self.plan_chunks(c));
        }
        Ok(Step::Consumed(len))
    }
}

fn in_chunk(e: Error, at: u64, kind: &str) -> Error {
    match e {
        Error::BadLog {
            message, offset, ..
        } => bad(
            at,
            format!("in the {kind} chunk, at its uncompressed byte {offset}: {message}"),
        ),
        other => other,
    }
}

impl Format for Ros1 {
    fn step(&mut self, data: &[u8], at: u64, c: &mut Collector) -> Result<Step> {
        if self.state == State::Magic {
            if (data.len() as u64) < MAGIC_LEN {
                return Ok(Step::NeedMore);
            }
            self.state = State::Records;
            return Ok(Step::Consumed(MAGIC_LEN as usize));
        }
        self.record_step(data, at, c)
    }

    fn skipped(&mut self) -> Option<&mut (u64, Option<String>)> {
        Some(&mut self.bad)
    }

    fn resume(&mut self, mut targets: Vec<u64>) -> Option<u64> {
        targets.reverse();
        self.targets = targets;
        self.state = State::Chunks;
        self.targets.pop()
    }

    fn end(&mut self, left: &[u8], at: u64, c: &mut Collector) -> Result<()> {
        self.close(c);
        if self.state == State::Index {
            // The index ended early: read what it lists.
            return Err(bad(
                at,
                "the bag's index section ends inside a record".into(),
            ));
        }
        if let Some(r) = cut_record(left, at).filter(|r| r.op() == Some(0x05)) {
            if let Ok(n) = self.chunk(&r, at, c, true) {
                c.warnings.push(format!(
                    "the chunk at byte {at} is cut: the {n} whole messages at its front were read"
                ));
            }
        }
        if !left.is_empty() || self.state == State::Magic {
            c.warnings.push(format!(
                "the file ends inside a record at byte {at} ({} bytes of it present): it is cut \
                 short, the messages before byte {at} were read",
                left.len()
            ));
        }
        Ok(())
    }
}
