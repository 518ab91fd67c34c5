//! MCAP (mcap.dev/spec, version 0).
//!
//! Magic `\x89MCAP0\r\n` at both ends; between them records of `u8` opcode, `u64` length,
//! content. Schemas (0x03: id, name, encoding, data) and channels (0x04: id, schema id, topic,
//! message encoding, metadata) come before their messages (0x05: channel id, sequence, log time,
//! publish time, data), directly or inside chunks (0x06: start and end time, uncompressed size
//! and CRC, compression `""` / `lz4` / `zstd`, records). The footer (0x02) before the closing
//! magic points to the summary section: schemas, channels, statistics (0x0B, with message counts
//! per channel) and chunk indexes (0x08: each chunk's offset, length, and the channels in it).
//!
//! With the file size known, the footer and summary are read first. When they give the counts
//! and the chunk index, the topic is chosen and only the chunks that hold it are read, in file
//! order. Otherwise (no size, no summary, no chunk index, an index listing a chunk outside the
//! data, a file cut short) every record is read in order. Messages: `cdr` with a `ros2msg` schema, or `ros1` with a `ros1msg` schema; IMU
//! types are `sensor_msgs/msg/Imu` and `sensor_msgs/Imu`.

use std::collections::HashMap;

use super::bytes::{le_u64, Cursor};
use super::collect::{Collector, Columns};
use super::decompress::{Decompressor, MAX_CHUNK};
use super::ids::ById;
use super::msgdef::{normalize_type, Encoding, ImuPlan};
use super::{Format, Step};
use crate::error::{Error, Result};

const FORMAT: &str = "MCAP";
const MAGIC: &[u8] = b"\x89MCAP0\r\n";
/// Footer record (1 + 8 + 20 bytes) and the closing magic.
const TAIL: u64 = 29 + 8;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum State {
    Magic,
    /// Records in file order.
    Records,
    /// The footer, at `size - TAIL`.
    Footer,
    /// The summary section, up to the footer.
    Summary,
    /// The chunks of the chosen topic.
    Chunks,
}

#[derive(Debug)]
struct Channel {
    topic: usize,
    plan: Option<ImuPlan>,
}

/// The MCAP reader.
#[derive(Debug)]
pub(crate) struct Mcap {
    file_size: Option<u64>,
    state: State,
    /// Schemas: id → (name, encoding, text).
    schemas: HashMap<u16, (String, String, String)>,
    channels: ById<Channel>,
    /// From the summary: message counts per channel and the chunk indexes (offset, channels).
    stats: Option<Vec<(u16, u64)>>,
    /// The statistics' message count (all channels, in chunks or not).
    stats_messages: u64,
    chunk_index: Vec<(u64, Vec<u16>)>,
    /// Messages the chunk indexes account for (from their message index lengths); `None` when a
    /// chunk index has no message indexes (the spec's "no indexing available") or a length
    /// that is not whole message index records.
    indexed_messages: Option<u64>,
    summary_start: u64,
    footer_at: u64,
    targets: Vec<u64>,
    /// Decode failures: count and the first.
    bad: (u64, Option<String>),
    dec: Decompressor,
    /// Check each chunk's records against its CRC-32 ([`super::LogOptions::verify_crc`]).
    verify_crc: bool,
}

fn bad(offset: u64, message: String) -> Error {
    Error::BadLog {
        format: FORMAT,
        offset,
        message,
    }
}

impl Mcap {
    pub(crate) fn new(file_size: Option<u64>, verify_crc: bool) -> Self {
        Mcap {
            verify_crc,
            file_size,
            state: State::Magic,
            schemas: HashMap::new(),
            channels: ById::default(),
            stats: None,
            stats_messages: 0,
            chunk_index: Vec::new(),
            indexed_messages: Some(0),
            summary_start: 0,
            footer_at: 0,
            targets: Vec::new(),
            bad: (0, None),
            dec: Decompressor::default(),
        }
    }

    fn schema(&mut self, content: &[u8], at: u64) -> Result<()> {
        let mut c = Cursor::new(content, at, FORMAT);
        let id = c.u16("schema id")?;
        let name = c.string("schema name")?.to_owned();
        let encoding = c.string("schema encoding")?.to_owned();
        let n = c.u32("schema data length")?;
        let data = c.take(u64::from(n), "schema data")?;
        let text = String::from_utf8_lossy(data).into_owned();
        self.schemas.entry(id).or_insert((name, encoding, text));
        Ok(())
    }

    fn channel(&mut self, content: &[u8], at: u64, col: &mut Collector) -> Result<()> {
        let mut c = Cursor::new(content, at, FORMAT);
        let id = c.u16("channel id")?;
        let schema_id = c.u16("channel schema id")?;
        let topic = c.string("channel topic")?;
        let encoding = c.string("channel message encoding")?;
        if self.channels.contains(u32::from(id)) {
            return Ok(());
        }
        let (type_name, plan) = match self.schemas.get(&schema_id) {
            None => {
                if schema_id != 0 && self.state == State::Chunks {
                    // Its schema may be in a chunk another share read.
                    col.depends_on_earlier_chunks();
                }
                (String::from("(no schema)"), None)
            }
            Some((name, schema_enc, text)) => {
                let is_imu = normalize_type(name) == "sensor_msgs/Imu";
                let plan = is_imu.then(|| match (encoding, schema_enc.as_str()) {
                    ("cdr", "ros2msg") => ImuPlan::new(name, text, Encoding::Cdr),
                    ("ros1", "ros1msg") => ImuPlan::new(name, text, Encoding::Ros1),
                    (m, s) => Err(format!(
                        "message encoding {m:?} with schema encoding {s:?} is not read (cdr + \
                         ros2msg and ros1 + ros1msg are)"
                    )),
                });
                (name.clone(), plan)
            }
        };
        let imu = plan
            .as_ref()
            .map(|p| p.as_ref().map(|_| Columns::Both).map_err(Clone::clone));
        let topic = col.topic(topic, &type_name, imu);
        self.channels.insert(
            u32::from(id),
            Channel {
                topic,
                plan: plan.and_then(|p| p.ok()),
            },
        );
        Ok(())
    }

    fn message(&mut self, content: &[u8], at: u64, col: &mut Collector) -> Result<()> {
        // Channel id (2 bytes), sequence (4), log time (8), publish time (8), then the data.
        let (id, log_time, data) = match (content.get(..2), le_u64(content, 6), content.get(22..)) {
            (Some(id), Some(log_time), Some(data)) => {
                (u16::from_le_bytes([id[0], id[1]]), log_time, data)
            }
            _ => {
                // Too short: the cursor names the field and offset.
                let mut c = Cursor::new(content, at, FORMAT);
                c.u16("message channel id")?;
                c.skip(4, "message sequence")?;
                c.u64("message log time")?;
                c.skip(8, "message publish time")?;
                return Err(bad(at, "a message record shorter than its header".into()));
            }
        };
        let Some(ch) = self.channels.get(u32::from(id)) else {
            return Err(bad(
                at,
                format!("a message on channel {id}, which no channel record defined before it"),
            ));
        };
        let log_ns = i64::try_from(log_time).unwrap_or(i64::MAX);
        col.message(ch.topic, log_ns);
        if let (true, Some(plan)) = (col.keeps(ch.topic), &ch.plan) {
            match plan.decode(data) {
                Ok(v) => {
                    col.sample_imu(
                        ch.topic,
                        plan.has_stamp.then_some(v.stamp),
                        log_ns,
                        &v,
                        plan.has_variance,
                    );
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

    /// A chunk record; `cut`: the file ends inside it, read the complete records at its front.
    /// Returns the messages read.
    fn chunk(&mut self, content: &[u8], at: u64, col: &mut Collector, cut: bool) -> Result<usize> {
        let mut c = Cursor::new(content, at, FORMAT);
        c.skip(16, "chunk start and end times")?;
        let size = c.u64("chunk uncompressed size")?;
        let crc = c.u32("chunk CRC")?;
        let kind = c.string("chunk compression")?.to_owned();
        let n = c.u64("chunk records length")?;
        let records = if cut {
            c.rest()
        } else {
            c.take(n, "chunk records")?
        };
        let inner = self.dec.chunk(&kind, records, size, cut, FORMAT, at)?;
        if !cut {
            // Before any of its records is used: a damaged chunk gives no value.
            self.check_crc(&inner, crc, &kind, at, col)?;
        }
        let result = self.chunk_records(&inner, &kind, at, col, cut);
        self.dec.give_back(inner);
        result
    }

    /// Checks a chunk's decompressed records against the CRC-32 it states (0: none stated),
    /// counting what was checked.
    fn check_crc(
        &self,
        records: &[u8],
        stated: u32,
        kind: &str,
        at: u64,
        col: &mut Collector,
    ) -> Result<()> {
        let counts = &mut col.integrity;
        if stated == 0 {
            counts.crc_absent += 1;
            return Ok(());
        }
        if !self.verify_crc {
            counts.crc_unchecked += 1;
            return Ok(());
        }
        let actual = super::crc::crc32(records);
        if actual != stated {
            return Err(bad(
                at,
                format!(
                    "the {} chunk's records ({} bytes{}) have CRC-32 {actual:#010x}, but the \
                     chunk states {stated:#010x}: the chunk is damaged, none of its values is \
                     used (the option verifyCrc: false reads it unchecked)",
                    if kind.is_empty() {
                        "uncompressed"
                    } else {
                        kind
                    },
                    records.len(),
                    if kind.is_empty() { "" } else { " decompressed" },
                ),
            ));
        }
        counts.crc_checked += 1;
        Ok(())
    }

    /// The records of a chunk, uncompressed.
    fn chunk_records(
        &mut self,
        inner: &[u8],
        kind: &str,
        at: u64,
        col: &mut Collector,
        cut: bool,
    ) -> Result<usize> {
        let mut pos = 0usize;
        let mut messages = 0;
        while pos < inner.len() {
            let (op, len) = match (inner.get(pos), le_u64(inner, pos + 1)) {
                (Some(&op), Some(len)) => (op, len),
                _ if cut => break,
                _ => {
                    return Err(bad(
                        at,
                        format!("the chunk's record at its byte {pos} is cut"),
                    ))
                }
            };
            let start = pos + 9;
            let end = usize::try_from(len)
                .ok()
                .and_then(|l| start.checked_add(l))
                .filter(|&e| e <= inner.len());
            let Some(end) = end else {
                if cut {
                    break;
                }
                return Err(bad(at, format!("the chunk's record at its byte {pos} says {len} bytes; the chunk has {} after it", inner.len() - start)));
            };
            messages += usize::from(op == 0x05);
            self.record(op, &inner[start..end], at, col)
                .map_err(|e| match e {
                    Error::BadLog { message, .. } => bad(
                        at,
                        format!("in the {kind:?} chunk, record at its byte {pos}: {message}"),
                    ),
                    other => other,
                })?;
            pos = end;
        }
        Ok(messages)
    }

    fn record(&mut self, op: u8, content: &[u8], at: u64, col: &mut Collector) -> Result<()> {
        match op {
            0x03 => self.schema(content, at),
            0x04 => self.channel(content, at, col),
            0x05 => self.message(content, at, col),
            0x06 => self.chunk(content, at, col, false).map(|_| ()),
            _ => Ok(()),
        }
    }

    /// The summary's statistics and chunk indexes.
    fn summary_record(
        &mut self,
        op: u8,
        content: &[u8],
        at: u64,
        col: &mut Collector,
    ) -> Result<()> {
        let mut c = Cursor::new(content, at, FORMAT);
        match op {
            0x03 => self.schema(content, at)?,
            0x04 => self.channel(content, at, col)?,
            0x0B => {
                self.stats_messages = c.u64("statistics message count")?;
                c.skip(2 + 4 + 4 + 4 + 4 + 16, "statistics")?;
                let n = c.u32("statistics channel counts length")?;
                let mut m = Cursor::new(
                    c.take(u64::from(n), "statistics channel counts")?,
                    at,
                    FORMAT,
                );
                let mut counts = Vec::new();
                while m.remaining() > 0 {
                    counts.push((m.u16("channel id")?, m.u64("message count")?));
                }
                self.stats = Some(counts);
            }
            0x08 => {
                c.skip(16, "chunk index times")?;
                let offset = c.u64("chunk start offset")?;
                c.skip(8, "chunk length")?;
                let n = c.u32("chunk index offsets length")?;
                let mut m = Cursor::new(c.take(u64::from(n), "chunk index offsets")?, at, FORMAT);
                let mut ids = Vec::new();
                while m.remaining() > 0 {
                    ids.push(m.u16("channel id")?);
                    m.skip(8, "message index offset")?;
                }
                // A message index record: opcode, length, channel id, u32 array length (15
                // bytes), then 16 bytes (log time, offset) per message.
                let index_bytes = c.u64("message index length")?;
                let records = 15 * ids.len() as u64;
                let messages = index_bytes
                    .checked_sub(records)
                    .filter(|b| b % 16 == 0 && !ids.is_empty())
                    .map(|b| b / 16);
                self.indexed_messages = self.indexed_messages.zip(messages).map(|(a, b)| a + b);
                self.chunk_index.push((offset, ids));
            }
            _ => {}
        }
        Ok(())
    }

    /// After the summary: choose the topic and the chunks to read, or scan.
    fn plan_chunks(&mut self, col: &mut Collector) -> Step {
        // The chunks an index lists hold every message only when the statistics count no more
        // than the message indexes do (messages may lie outside chunks), and the channels are
        // known (a summary may leave them out); else the records are read in order, which is
        // exact (and not split: the shares after the first read nothing).
        let all_indexed = self.indexed_messages == Some(self.stats_messages);
        let counted: u64 = self.stats.iter().flatten().map(|(_, n)| n).sum();
        let channels_known = counted == self.stats_messages
            && self
                .stats
                .iter()
                .flatten()
                .all(|(id, _)| self.channels.contains(u32::from(*id)));
        let usable =
            self.stats.is_some() && !self.chunk_index.is_empty() && all_indexed && channels_known;
        if !usable {
            self.state = State::Records;
            if !col.scans() {
                return Step::Done;
            }
            return Step::Seek(MAGIC.len() as u64);
        }
        let mut per_topic: HashMap<usize, u64> = HashMap::new();
        for (id, n) in self.stats.iter().flatten() {
            if let Some(ch) = self.channels.get(u32::from(*id)) {
                *per_topic.entry(ch.topic).or_default() += n;
            }
        }
        let counts: Vec<(usize, u64)> = per_topic.into_iter().collect();
        let Some(chosen) = col.counts_from_index(&counts, self.file_size.unwrap_or(0) / 32) else {
            return Step::Done;
        };
        let end = self.summary_start.min(self.footer_at);
        let magic = MAGIC.len() as u64;
        if let Some((off, _)) = self
            .chunk_index
            .iter()
            .find(|(off, _)| *off < magic || *off >= end)
        {
            // A damaged index: its chunks are found by reading the records in order (dropping
            // the chunk it misplaces would lose its messages silently).
            col.warnings.push(format!(
                "the chunk index lists a chunk at byte {off}, outside the data section (bytes \
                 {magic} to {end}): the records were read in order instead"
            ));
            self.state = State::Records;
            return if col.scans() {
                Step::Seek(magic)
            } else {
                Step::Done
            };
        }
        let mut targets: Vec<u64> = self
            .chunk_index
            .iter()
            .filter(|(_, ids)| {
                ids.iter().any(|id| {
                    self.channels
                        .get(u32::from(*id))
                        .is_some_and(|ch| ch.topic == chosen)
                })
            })
            .map(|(off, _)| *off)
            .collect();
        targets.sort_unstable();
        targets.dedup();
        let mut targets = col.plan(targets);
        targets.reverse();
        self.targets = targets;
        self.state = State::Chunks;
        self.next_target()
    }

    fn next_target(&mut self) -> Step {
        self.targets.pop().map_or(Step::Done, Step::Seek)
    }

    fn footer(&mut self, data: &[u8], at: u64) -> Step {
        // A footer record then the magic; anything else: no summary, scan.
        let ok = data.len() as u64 >= TAIL
            && data[0] == 0x02
            && le_u64(data, 1) == Some(20)
            && &data[29..37] == MAGIC;
        self.state = State::Records;
        if !ok {
            return Step::Seek(MAGIC.len() as u64);
        }
        let start = le_u64(data, 9).unwrap_or(0);
        if start < MAGIC.len() as u64 || start >= at {
            return Step::Seek(MAGIC.len() as u64);
        }
        self.summary_start = start;
        self.footer_at = at;
        self.state = State::Summary;
        Step::Seek(start)
    }

    fn record_step(&mut self, data: &[u8], at: u64, col: &mut Collector) -> Result<Step> {
        let (Some(&op), Some(len)) = (data.first(), le_u64(data, 1)) else {
            return Ok(Step::NeedMore);
        };
        let total = len.saturating_add(9);
        if let Some(size) = self.file_size {
            if at.saturating_add(total) > size {
                return Ok(Step::NeedMore); // cut short: `end` says so
            }
        }
        // Records the reader never needs are skipped without being buffered.
        if !matches!(op, 0x03..=0x06 | 0x08 | 0x0B | 0x02) {
            return Ok(Step::Skip(total));
        }
        if len > MAX_CHUNK.saturating_mul(2) {
            return Err(bad(
                at,
                format!(
                    "a record (opcode {op:#04x}) of {len} bytes; at most {} are read",
                    MAX_CHUNK * 2
                ),
            ));
        }
        if (data.len() as u64) < total {
            return Ok(Step::NeedMore);
        }
        let content = &data[9..total as usize];
        match (self.state, op) {
            (State::Summary, _) => {
                self.summary_record(op, content, at, col)?;
                if at.saturating_add(total) >= self.footer_at {
                    return Ok(self.plan_chunks(col));
                }
            }
            (State::Chunks, 0x06) => {
                self.chunk(content, at, col, false)?;
                return Ok(self.next_target());
            }
            (State::Chunks, _) => {
                // (A footer here too: stopping would drop the chunks after it silently.)
                return Err(bad(
                    at,
                    format!("the chunk index points to a record of opcode {op:#04x}, not a chunk"),
                ));
            }
            (_, 0x02) => return Ok(Step::Done), // the footer: the end of the data
            _ => self.record(op, content, at, col)?,
        }
        Ok(Step::Consumed(total as usize))
    }
}

impl Format for Mcap {
    fn step(&mut self, data: &[u8], at: u64, col: &mut Collector) -> Result<Step> {
        match self.state {
            State::Magic => {
                if data.len() < MAGIC.len() {
                    return Ok(Step::NeedMore);
                }
                self.state = State::Records;
                match self.file_size {
                    Some(size) if size >= MAGIC.len() as u64 + TAIL => {
                        self.state = State::Footer;
                        Ok(Step::Seek(size - TAIL))
                    }
                    _ if !col.scans() => Ok(Step::Done),
                    _ => Ok(Step::Consumed(MAGIC.len())),
                }
            }
            State::Footer => {
                if (data.len() as u64) < TAIL {
                    return Ok(Step::NeedMore);
                }
                let step = self.footer(data, at);
                if self.state == State::Records && !col.scans() {
                    return Ok(Step::Done); // no summary: scanned by share 0
                }
                Ok(step)
            }
            _ => self.record_step(data, at, col),
        }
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

    fn end(&mut self, left: &[u8], at: u64, col: &mut Collector) -> Result<()> {
        self.close(col);
        match self.state {
            State::Summary => {
                return Err(bad(at, "the summary section ends inside a record".into()))
            }
            State::Records => col.warnings.push(
                "the file does not end with an MCAP footer (cut short, or still being recorded): \
                 its records were read in order"
                    .into(),
            ),
            _ => {}
        }
        if left.first() == Some(&0x06) && matches!(self.state, State::Records | State::Chunks) {
            // The cut chunk: its complete messages.
            let content = left.get(9..).unwrap_or_default();
            if let Ok(n) = self.chunk(content, at, col, true) {
                col.warnings.push(format!(
                    "the chunk at byte {at} is cut: the {n} whole messages at its front were read"
                ));
            }
        }
        if !left.is_empty() || matches!(self.state, State::Magic | State::Footer) {
            col.warnings.push(format!(
                "the file ends inside a record at byte {at} ({} bytes of it present): it is cut \
                 short, the messages before byte {at} were read",
                left.len()
            ));
        }
        Ok(())
    }
}
