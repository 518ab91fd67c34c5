//! Robotics logs in: ROS 1 bags, MCAP (ROS 2 and ROS 1 messages), ROS 2 bags in SQLite (`.db3`),
//! PX4 ULog — the IMU topic of a log as a table of time, gyro and accelerometer columns, read in
//! pure Rust and in chunks.
//!
//! Formats, told apart by their magic bytes:
//! - ROS 1 bag v2.0 (`#ROSBAG V2.0\n`; wiki.ros.org/Bags/Format/2.0): chunks uncompressed, bz2 or
//!   lz4; `sensor_msgs/Imu` decoded from the connection's own message definition ([`msgdef`]).
//! - MCAP (`\x89MCAP0\r\n`; mcap.dev/spec): `sensor_msgs/msg/Imu` in CDR (`ros2msg` schemas) or
//!   ROS 1 messages (`ros1msg`), chunks uncompressed, zstd or lz4, with or without summary.
//! - ROS 2 bag in SQLite 3 (`SQLite format 3\0`; sqlite.org/fileformat2.html; rosbag2's
//!   `sqlite3` storage, the default up to Humble): `sensor_msgs/msg/Imu` in CDR from the tables
//!   `topics`, `messages` and (Iron on) `message_definitions`, else the standard definition with
//!   a warning; per-message zstd decompressed. Our own read-only SQLite reader ([`sqlite`]), the
//!   file read once in order a page at a time, the `messages` b-tree walked at the end
//!   ([`db3`]: design and peak memory); not split into shares.
//! - PX4 ULog (`ULog\x01\x12\x35`; docs.px4.io, ULog File Format): `sensor_combined`,
//!   `sensor_gyro`, `sensor_accel`, `vehicle_imu` (increments over their dt, given as rates) and
//!   `sensor_gyro_fifo` / `sensor_accel_fifo` unpacked sample by sample: value = raw × scale,
//!   t_i = timestamp_sample − (N − 1 − i)·dt, the newest sample at timestamp_sample.
//!
//! Streaming ([`LogReader`]): bytes are pushed in chunks of any size, from the offset the reader
//! asks for ([`LogReader::next_offset`]). Without the file's size the reader scans forward once.
//! With it, it may ask to jump: an MCAP's footer and summary at the end are read first, the topic
//! is chosen from the statistics, and only the chunks that hold it are read (unless the summary
//! may miss messages: then the file is read in order); a ROS 1 bag's index
//! (connections and chunk infos at `index_pos`) likewise; a `.db3` is read in order, jumping back
//! only to pages it could not place the first time. Only the samples of IMU topics are
//! kept (of the chosen one when it is known before reading), 8 bytes per value: a multi-GB log is
//! read in the memory of its IMU columns plus one chunk. [`parse_log`] does it all for a buffer.
//! Several readers can read one indexed log side by side, each a share of its chunks, the first
//! appending the others' samples ([`Share`]; `share.rs`).
//!
//! The table: `time` (s from the first stamp, differences taken in integer ns), then `gyro_x…z`
//! (rad/s) and/or `accel_x…z` (m/s²). Stamps: the sensor's (ROS `header.stamp`, ULog
//! `timestamp_sample`) unless it is zero or the caller asks for the log time (bag/MCAP log time,
//! ULog `timestamp`); `stamp` and the first warning say which. The sample rate is (n − 1) / span
//! when the stamps increase without gaps; out-of-order, repeated and gapped stamps are warned
//! with counts and first samples, as the CSV reader does.
//!
//! Bad input: every size read from a file is checked against the bytes there and against a
//! limit before anything is allocated; a wrong or truncated file gives an [`Error::BadLog`]
//! naming the byte offset, except a file cut short, which keeps the messages before the cut and
//! says so in a warning.

mod bytes;
mod collect;
mod crc;
mod db3;
mod decompress;
mod ids;
mod mcap;
mod msgdef;
mod ros1;
mod share;
mod sqlite;
mod ulog;
mod zstd;

pub use share::{LogShare, Share};

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::io::columns::ColumnInfo;
use collect::Collector;

/// The container format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LogFormat {
    /// ROS 1 bag v2.0.
    Ros1,
    /// MCAP.
    Mcap,
    /// PX4 ULog.
    Ulog,
    /// A ROS 2 bag in SQLite 3 (rosbag2's `sqlite3` storage, `.db3`).
    #[serde(rename = "ros2-db3")]
    Ros2Db3,
}

/// Which stamp becomes the time column.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StampChoice {
    /// The sensor's stamp, or the log time when the first sensor stamp is zero (the default).
    #[default]
    Auto,
    /// The sensor's stamp (ROS `header.stamp`, ULog `timestamp_sample`); for a topic without
    /// one (`sensor_combined`, whose `timestamp` is the gyro's sample time) the log time, with a
    /// warning.
    Sensor,
    /// The time the logger recorded (bag / MCAP log time, ULog `timestamp`).
    Log,
}

/// The stamp the time column was made from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StampSource {
    /// ROS `header.stamp`.
    Header,
    /// The bag's or MCAP's log (receive) time.
    LogTime,
    /// ULog `timestamp_sample`.
    TimestampSample,
    /// ULog `timestamp` (the publication time; for `sensor_combined`, the gyro's sample time).
    Timestamp,
}

impl StampSource {
    fn describe(self) -> &'static str {
        match self {
            StampSource::Header => "header.stamp (the sensor's time)",
            StampSource::LogTime => "the log time (when the recorder received each message)",
            StampSource::TimestampSample => "timestamp_sample (the sensor's sample time)",
            StampSource::Timestamp => {
                "timestamp (the publication time; for sensor_combined, the gyro's sample time)"
            }
        }
    }
}

/// What the caller may choose.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields, rename_all = "camelCase")]
pub struct LogOptions {
    /// The topic to read (ROS topic, or ULog message name with `:N` for instance N > 0); by
    /// default the IMU topic with the most samples.
    pub topic: Option<String>,
    /// Which stamp gives the time column.
    pub stamp: StampChoice,
    /// Whether an MCAP chunk's records are checked against the CRC-32 the chunk states (the
    /// default); `false` reads them unchecked, counted in [`LogIntegrity::crc_unchecked`].
    pub verify_crc: bool,
}

impl Default for LogOptions {
    fn default() -> Self {
        LogOptions {
            topic: None,
            stamp: StampChoice::default(),
            verify_crc: true,
        }
    }
}

/// What was checked of an MCAP file's chunks (those read: with an index, the chunks that hold
/// the topic). Counts of chunks, summed over the shares of a split read.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct LogIntegrity {
    /// Chunks whose decompressed records matched their stated CRC-32.
    pub crc_checked: u64,
    /// Chunks that state no CRC (0: the writer computed none), read unchecked.
    pub crc_absent: u64,
    /// Chunks with a CRC, read unchecked because `verify_crc` was `false`.
    pub crc_unchecked: u64,
}

/// One topic of the log.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct TopicInfo {
    /// Topic name.
    pub name: String,
    /// Message type (`sensor_msgs/Imu`, `sensor_msgs/msg/Imu`, ULog message name).
    #[serde(rename = "type")]
    pub type_name: String,
    /// Messages (from the index when the reader used one).
    pub count: u64,
    /// Samples it gives (a FIFO message gives several; for the topic read, the samples read,
    /// without the messages that could not be decoded); 0 for a topic that is not IMU data or
    /// was not read (a ULog FIFO topic not read: its messages' `samples` summed).
    pub samples: u64,
    /// Whether it is an IMU topic that can be read.
    pub imu: bool,
    /// Messages per second, (count − 1) / (end − start), or samples per second when its
    /// samples are known (the topic read, a FIFO topic).
    pub rate: Option<f64>,
    /// First log time, s (for the topic read: its first stamp); `None` when not read.
    pub start: Option<f64>,
    /// Last log time, s.
    pub end: Option<f64>,
}

/// A log's IMU topic as a table, like [`crate::io::csv::CsvTable`], plus what the log holds.
/// Serialised as the JS API gives it (see the `Serialize` impl).
#[derive(Debug, Clone, PartialEq)]
pub struct LogTable {
    /// The container format.
    pub format: LogFormat,
    /// Every topic of the log.
    pub topics: Vec<TopicInfo>,
    /// The topic read.
    pub topic: String,
    /// Column names: `time`, then `gyro_x…z` and/or `accel_x…z`.
    pub columns: Vec<String>,
    /// `data[i]` holds column `columns[i]`.
    pub data: Vec<Vec<f64>>,
    /// Number of samples.
    pub rows: usize,
    /// Samples per second, when the stamps are regular.
    pub sample_rate: Option<f64>,
    /// 1 / the median step, Hz, when no sample rate was derived (gaps or disordered stamps)
    /// but the stamps have a positive median step: a value to offer the user, never to use
    /// unasked.
    pub median_rate: Option<f64>,
    /// Index of the time column (0).
    pub time_column: Option<usize>,
    /// Role, axis and unit of every column.
    pub info: Vec<ColumnInfo>,
    /// What the caller should know: the stamp used first, then gaps, out-of-order stamps, …
    pub warnings: Vec<String>,
    /// The stamp the time column was made from.
    pub stamp: StampSource,
    /// The first stamp, ns (the time column counts from it).
    pub start_ns: i64,
    /// MCAP: the chunks whose CRC was checked, absent or not checked; `None` for the other
    /// formats (they carry no checksum).
    pub integrity: Option<LogIntegrity>,
    /// The variances the driver states on the diagonal of the `sensor_msgs/Imu` covariances,
    /// when any message states them; `None` for the other formats.
    pub stated_variance: Option<StatedVariance>,
}

/// The range of the covariance diagonals the messages of the topic read state, per sensor
/// (in the column's unit squared): the driver's own figure, to set beside the measured noise.
/// Only messages whose diagonal is not all zero ("unknown", by the message's definition) and
/// whose element 0 is not −1 ("not provided") count.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct StatedVariance {
    /// `angular_velocity_covariance[0, 4, 8]`, (rad/s)².
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gyro: Option<VarianceRange>,
    /// `linear_acceleration_covariance[0, 4, 8]`, (m/s²)².
    #[serde(skip_serializing_if = "Option::is_none")]
    pub accel: Option<VarianceRange>,
}

/// The least and greatest stated variance of each axis, and the messages that state one.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct VarianceRange {
    /// Messages with a stated diagonal.
    pub messages: u64,
    /// Per axis x, y, z.
    pub min: [f64; 3],
    /// Per axis x, y, z.
    pub max: [f64; 3],
}

/// `{ format, topics, topic, columns, data, rows, sampleRate?, medianRate?, timeColumn?, roles, axes, units,
/// info, warnings, stamp, startNs, integrity?, statedVariance? }`: each column a bulk series (a `Float64Array` in JS), the
/// time column by name, the columns' roles, axes and units as arrays beside `columns` (and as
/// `info`), and the first stamp in ns as a decimal string (it exceeds 2^53).
impl Serialize for LogTable {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let roles: Vec<_> = self.info.iter().map(|i| i.role).collect();
        let axes: Vec<_> = self.info.iter().map(|i| i.axis).collect();
        let units: Vec<_> = self.info.iter().map(|i| i.unit.as_deref()).collect();
        let time = self.time_column.and_then(|i| self.columns.get(i));
        let mut map = s.serialize_map(None)?;
        map.serialize_entry("format", &self.format)?;
        map.serialize_entry("topics", &self.topics)?;
        map.serialize_entry("topic", &self.topic)?;
        map.serialize_entry("columns", &self.columns)?;
        map.serialize_entry("data", &BulkColumns(&self.data))?;
        map.serialize_entry("rows", &self.rows)?;
        if let Some(rate) = self.sample_rate {
            map.serialize_entry("sampleRate", &rate)?;
        }
        if let Some(rate) = self.median_rate {
            map.serialize_entry("medianRate", &rate)?;
        }
        if let Some(name) = time {
            map.serialize_entry("timeColumn", name)?;
        }
        map.serialize_entry("roles", &roles)?;
        map.serialize_entry("axes", &axes)?;
        map.serialize_entry("units", &units)?;
        map.serialize_entry("info", &self.info)?;
        map.serialize_entry("warnings", &self.warnings)?;
        map.serialize_entry("stamp", &self.stamp)?;
        map.serialize_entry("startNs", &self.start_ns.to_string())?;
        if let Some(integrity) = &self.integrity {
            map.serialize_entry("integrity", integrity)?;
        }
        if let Some(stated) = &self.stated_variance {
            map.serialize_entry("statedVariance", stated)?;
        }
        map.end()
    }
}

/// The columns as bulk series.
struct BulkColumns<'a>(&'a [Vec<f64>]);

impl Serialize for BulkColumns<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        crate::series::bulk_columns(self.0, s)
    }
}

/// What a format reader did with the bytes it was given.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Step {
    /// Used this many bytes (at least one); call again.
    Consumed(usize),
    /// Needs more bytes than it has.
    NeedMore,
    /// Skip this many bytes (maybe more than it has).
    Skip(u64),
    /// Wants the bytes from this offset next (only asked when the file size is known).
    Seek(u64),
    /// Needs nothing more.
    Done,
}

/// A format reader: parses whole records from the front of what it is given.
pub(crate) trait Format {
    /// Reads from `data`, the file's bytes from offset `at`.
    fn step(&mut self, data: &[u8], at: u64, c: &mut Collector) -> Result<Step>;
    /// The input ended at `at` with `left` unread: a warning for a cut record, or an error.
    /// Says what [`close`](Self::close) says first.
    fn end(&mut self, left: &[u8], at: u64, c: &mut Collector) -> Result<()>;
    /// The reading is over (also when it stopped early, after an index's last chunk): the
    /// warning for the messages [`skipped`](Self::skipped), once.
    fn close(&mut self, c: &mut Collector) {
        if let Some((n, first)) = self.skipped() {
            if let Some(first) = first.take() {
                c.warnings.push(format!(
                    "{n} IMU messages could not be decoded and were skipped; the first at {first}"
                ));
            }
        }
    }
    /// The count and first of the messages that could not be decoded (merged across shares).
    fn skipped(&mut self) -> Option<&mut (u64, Option<String>)> {
        None
    }
    /// Reads these chunks (file offsets, in order) next, after an index's last chunk; returns
    /// the first. `None` for a format without an index.
    fn resume(&mut self, _targets: Vec<u64>) -> Option<u64> {
        None
    }
}

#[derive(Debug)]
enum Inner {
    Ros1(ros1::Ros1),
    Mcap(mcap::Mcap),
    Ulog(ulog::Ulog),
    Db3(Box<db3::Db3>),
}

impl Inner {
    fn format(&mut self) -> &mut dyn Format {
        match self {
            Inner::Ros1(r) => r,
            Inner::Mcap(r) => r,
            Inner::Ulog(r) => r,
            Inner::Db3(r) => &mut **r,
        }
    }

    fn kind(&self) -> LogFormat {
        match self {
            Inner::Ros1(_) => LogFormat::Ros1,
            Inner::Mcap(_) => LogFormat::Mcap,
            Inner::Ulog(_) => LogFormat::Ulog,
            Inner::Db3(_) => LogFormat::Ros2Db3,
        }
    }
}

/// The least of a new chunk copied at a time to complete a record cut at the last one's end.
const MIN_COPY: usize = 1 << 16;

/// The longest magic: what detection needs at most.
const MAGIC_LEN: usize = 16;
/// The first bytes an error shows.
const SHOWN_LEN: usize = 13;

/// The format of a file from its first bytes: `Ok(None)` while too few bytes have come.
///
/// # Errors
/// [`Error::InvalidInput`] when the bytes are none of the three formats (or a ROS bag of
/// another version).
pub fn detect_format(head: &[u8], at_end: bool) -> Result<Option<LogFormat>> {
    const MAGICS: [(&[u8], LogFormat); 4] = [
        (b"#ROSBAG V2.0\n", LogFormat::Ros1),
        (b"\x89MCAP0\r\n", LogFormat::Mcap),
        (b"ULog\x01\x12\x35", LogFormat::Ulog),
        (sqlite::MAGIC, LogFormat::Ros2Db3),
    ];
    for (magic, format) in MAGICS {
        if head.starts_with(magic) {
            return Ok(Some(format));
        }
        if !at_end && magic.starts_with(head) {
            return Ok(None);
        }
    }
    if !at_end && b"#ROSBAG V".starts_with(&head[..head.len().min(9)]) && head.len() < MAGIC_LEN {
        return Ok(None);
    }
    let shown: String = head
        .iter()
        .take(SHOWN_LEN)
        .map(|&b| if b.is_ascii_graphic() { b as char } else { '.' })
        .collect();
    Err(Error::InvalidInput {
        what: "io::log::parse_log",
        message: if head.is_empty() {
            "the file is empty".into()
        } else if head.starts_with(b"#ROSBAG V") {
            format!("a ROS bag of version {shown:?}; only version 2.0 is read")
        } else {
            format!(
                "the first bytes {shown:?} are not a ROS 1 bag (#ROSBAG V2.0), an MCAP \
                 (\\x89MCAP0), a ULog (ULog\\x01\\x12\\x35) or a ROS 2 bag in SQLite (SQLite \
                 format 3) file"
            )
        },
    })
}

/// Streaming reader: push the bytes from [`next_offset`](Self::next_offset), then
/// [`finish`](Self::finish).
///
/// The caller always pushes the file's bytes starting at `next_offset()`: usually where the last
/// push ended, but after a jump (a record it does not need, an index at the end, the next chunk
/// of the chosen topic) elsewhere. Without the file size it only ever jumps forward, past
/// records it skips; a caller reading a stream drops the bytes up to that offset.
///
/// ```
/// use gyrokit::io::log::{LogOptions, LogReader};
/// # fn read(file: &[u8]) -> gyrokit::Result<()> {
/// let mut reader = LogReader::new(LogOptions::default(), Some(file.len() as u64));
/// while let Some(offset) = reader.next_offset() {
///     let start = offset as usize;
///     if start >= file.len() { break; }
///     let end = (start + (1 << 20)).min(file.len()); // File.slice(start, end) in a worker
///     reader.push(&file[start..end])?;
/// }
/// let table = reader.finish()?;
/// # Ok(()) }
/// ```
#[derive(Debug)]
pub struct LogReader {
    file_size: Option<u64>,
    verify_crc: bool,
    inner: Option<Inner>,
    collector: Collector,
    /// Bytes not yet used; `buf[0]` is at file offset `at`.
    buf: Vec<u8>,
    at: u64,
    done: bool,
    failed: Option<Error>,
    /// [`MIN_COPY`] (smaller in tests, to take every branch of the copy on small files).
    min_copy: usize,
}

impl LogReader {
    /// A reader with these options. `file_size`, when known, lets it read an index at the end
    /// of the file first and skip what it does not need (the caller must then push the bytes
    /// from [`next_offset`](Self::next_offset)); without it, it scans forward.
    pub fn new(options: LogOptions, file_size: Option<u64>) -> Self {
        Self::with_share(options, file_size, Share::WHOLE)
    }

    /// A reader of one share of an indexed log's chunks, beside readers of the others (see
    /// [`share`](mod@share)): share 0 makes the table ([`append_share`](Self::append_share)),
    /// the others [`finish_share`](Self::finish_share).
    pub fn with_share(options: LogOptions, file_size: Option<u64>, share: Share) -> Self {
        LogReader {
            file_size,
            verify_crc: options.verify_crc,
            inner: None,
            collector: Collector::new(options.topic, options.stamp, share),
            buf: Vec::new(),
            at: 0,
            done: false,
            failed: None,
            min_copy: MIN_COPY,
        }
    }

    /// The file offset the next pushed chunk must start at; `None` when the reader needs
    /// nothing more (call [`finish`](Self::finish)).
    pub fn next_offset(&self) -> Option<u64> {
        if self.done || self.failed.is_some() {
            return None;
        }
        let next = self.at + self.buf.len() as u64;
        match self.file_size {
            Some(size) if next >= size => None,
            _ => Some(next),
        }
    }

    /// Feeds the file's bytes from [`next_offset`](Self::next_offset).
    ///
    /// # Errors
    /// The first malformed record, naming its offset; every later call returns it again.
    pub fn push(&mut self, chunk: &[u8]) -> Result<()> {
        if let Some(e) = &self.failed {
            return Err(e.clone());
        }
        let result = self.push_inner(chunk);
        if let Err(e) = &result {
            self.failed = Some(e.clone());
        }
        result
    }

    fn push_inner(&mut self, chunk: &[u8]) -> Result<()> {
        if self.done || chunk.is_empty() {
            return Ok(());
        }
        // The file offset of `chunk[0]`.
        let chunk_at = self.at + self.buf.len() as u64;
        let mut from = 0usize;
        if !self.buf.is_empty() {
            // The record cut at the end of the last push is completed from the chunk's front,
            // a piece at a time (doubling: the record may be long). Once the reader is past the
            // bytes kept from before, it goes on in the chunk itself: the chunk is never copied
            // whole.
            let mut appended = 0usize;
            loop {
                let more = self
                    .buf
                    .len()
                    .max(self.min_copy)
                    .min(chunk.len() - appended);
                self.buf
                    .extend_from_slice(&chunk[appended..appended + more]);
                appended += more;
                let buf = std::mem::take(&mut self.buf);
                let at = self.at;
                let used = self.process(&buf, at)?;
                self.buf = buf;
                self.buf.drain(..used.min(self.buf.len()));
                if self.done || self.at >= chunk_at {
                    break;
                }
                if self.buf.is_empty() || appended == chunk.len() {
                    // A jump back, or a record longer than what has come: wait for the bytes
                    // from `next_offset`.
                    return Ok(());
                }
            }
            if self.done {
                return Ok(());
            }
            let skip = self.at - chunk_at;
            if skip >= chunk.len() as u64 {
                return Ok(()); // a jump past the chunk (nothing is buffered then)
            }
            // What is buffered is the chunk's, from `skip`: read there instead.
            self.buf.clear();
            from = skip as usize;
        }
        let at = self.at;
        let rest = &chunk[from..];
        let used = self.process(rest, at)?;
        if let Some(left) = rest.get(used..) {
            self.buf.extend_from_slice(left);
        }
        Ok(())
    }

    /// Runs the format reader over `data` (at file offset `at`); returns the bytes used
    /// (`data.len()` after a jump past it) and sets `at` for what follows.
    fn process(&mut self, data: &[u8], at: u64) -> Result<usize> {
        let mut pos = 0usize;
        loop {
            if self.inner.is_none() && !self.start(&data[pos..], false)? {
                self.at = at;
                return Ok(pos);
            }
            let Some(inner) = self.inner.as_mut() else {
                return Ok(pos);
            };
            let here = at + pos as u64;
            match inner
                .format()
                .step(&data[pos..], here, &mut self.collector)?
            {
                Step::Consumed(n) => pos = (pos + n.max(1)).min(data.len()),
                Step::NeedMore => {
                    self.at = here;
                    return Ok(pos);
                }
                Step::Skip(n) => {
                    let left = (data.len() - pos) as u64;
                    if n <= left {
                        pos += n as usize;
                    } else {
                        // The next bytes wanted are past this record: a forward jump.
                        self.at = here.saturating_add(n);
                        return Ok(data.len());
                    }
                }
                Step::Seek(offset) => {
                    // A jump forward within what is here is no jump.
                    let end = at + data.len() as u64;
                    if offset >= here && offset < end {
                        pos = (offset - at) as usize;
                        continue;
                    }
                    self.at = offset;
                    return Ok(data.len());
                }
                Step::Done => {
                    self.done = true;
                    self.at = here;
                    return Ok(data.len());
                }
            }
        }
    }

    /// Detects the format once enough bytes have come; returns whether a reader is set.
    fn start(&mut self, head: &[u8], at_end: bool) -> Result<bool> {
        let Some(format) = detect_format(head, at_end)? else {
            return Ok(false);
        };
        self.inner = Some(match format {
            LogFormat::Ros1 => Inner::Ros1(ros1::Ros1::new(self.file_size)),
            LogFormat::Mcap => Inner::Mcap(mcap::Mcap::new(self.file_size, self.verify_crc)),
            LogFormat::Ulog => Inner::Ulog(ulog::Ulog::new()),
            LogFormat::Ros2Db3 => Inner::Db3(Box::new(db3::Db3::new(self.file_size))),
        });
        if matches!(format, LogFormat::Ulog | LogFormat::Ros2Db3) && !self.collector.scans() {
            self.done = true; // not split: share 0 reads it all
        }
        Ok(true)
    }

    /// Share 0 of a split read, its own chunks read: the shares still to append, in order.
    ///
    /// 0 also when the reader stopped before the end of its own chunks (the input ended inside
    /// one, as in a file cut short or a chunk whose length runs past the end): one reader stops
    /// there too, so the other shares' chunks are not read.
    pub fn shares_pending(&self) -> usize {
        if self.failed.is_some() || !self.done {
            0
        } else {
            self.collector.shares_pending()
        }
    }

    /// Share 0: appends the next share's samples (from [`finish_share`](Self::finish_share) of
    /// share 1, then 2, …), once its own chunks are read.
    ///
    /// # Errors
    /// As [`append_share_bytes`](Self::append_share_bytes).
    pub fn append_share(&mut self, share: &LogShare) -> Result<()> {
        self.append_share_bytes(&share.to_bytes())
    }

    /// [`append_share`](Self::append_share) of an encoded share ([`LogShare::encode`]).
    ///
    /// # Errors
    /// As [`append_share_from`](Self::append_share_from).
    pub fn append_share_bytes(&mut self, bytes: &[u8]) -> Result<()> {
        self.append_share_from(bytes.len(), &mut |at, out| {
            out.copy_from_slice(&bytes[at..at + out.len()]);
        })
    }

    /// [`append_share`](Self::append_share) of an encoded share of `len` bytes that
    /// `read(at, out)` copies from where it lies (a JS buffer: the samples are copied in pieces,
    /// never whole). `read` is only asked for bytes within `len`.
    ///
    /// # Errors
    /// [`Error::State`] when this reader has not read its own chunks, or the share is not the
    /// one expected next; [`Error::BadLog`] when the bytes are no share. Nothing is changed
    /// then: read its chunks with [`read_rest`](Self::read_rest). The reader's own error if it
    /// failed.
    pub fn append_share_from(
        &mut self,
        len: usize,
        read: &mut dyn FnMut(usize, &mut [u8]),
    ) -> Result<()> {
        if let Some(e) = &self.failed {
            return Err(e.clone());
        }
        if !self.done {
            return Err(Error::State(
                "io::log: a share appended before the reader's own chunks were read",
            ));
        }
        let (head, at) = share::ShareHead::read(len, read)?;
        let (n, first) = head.bad.clone();
        self.collector.append_share(head, read, at)?;
        if let Some(bad) = self.inner.as_mut().and_then(|i| i.format().skipped()) {
            bad.0 += n;
            if bad.1.is_none() {
                bad.1 = first;
            }
        }
        Ok(())
    }

    /// Share 0: the chunks of the shares not appended are read by this reader
    /// ([`next_offset`](Self::next_offset) asks for them).
    pub fn read_rest(&mut self) {
        if !self.done {
            return; // stopped inside its own chunks: `finish` ends there, as one reader does
        }
        let rest = self.collector.take_pending();
        if rest.is_empty() || self.failed.is_some() {
            return;
        }
        if let Some(first) = self.inner.as_mut().and_then(|i| i.format().resume(rest)) {
            self.done = false;
            self.at = first;
            self.buf.clear();
        }
    }

    /// A share k > 0: what it read, for share 0's [`append_share`](Self::append_share).
    ///
    /// # Errors
    /// As [`push`](Self::push); [`Error::State`] when its chunks were not all read.
    pub fn finish_share(mut self) -> Result<LogShare> {
        if let Some(e) = self.failed.take() {
            return Err(e);
        }
        let bad = self
            .inner
            .as_mut()
            .and_then(|i| i.format().skipped())
            .map(std::mem::take)
            .unwrap_or_default();
        let unsure = self.collector.unsure;
        let share = self.collector.into_share(bad);
        if !self.done && !share.taken.is_empty() {
            return Err(Error::State(
                "io::log: the share's chunks were not all read",
            ));
        }
        let rows = share.stamps.len();
        let flags_ok = share.flags.is_empty() || share.flags.len() == rows;
        if share.log.len() != rows || share.columns.iter().any(|c| c.len() != rows) || !flags_ok {
            return Err(Error::State(
                "io::log: the share's columns differ in length",
            ));
        }
        if unsure {
            return Err(Error::State(
                "io::log: the share's chunks depend on earlier ones (a channel whose schema it \
                 does not know): read them in share 0",
            ));
        }
        Ok(share)
    }

    /// Ends the input and returns the table of the chosen topic.
    ///
    /// # Errors
    /// As [`push`](Self::push); an unknown or non-IMU [`LogOptions::topic`] is an
    /// [`Error::InvalidOption`]; a log with no readable IMU topic an [`Error::InvalidInput`].
    pub fn finish(mut self) -> Result<LogTable> {
        if let Some(e) = self.failed.take() {
            return Err(e);
        }
        if !self.done {
            // The input ended inside this reader's own chunks: one reader stops there too.
            self.collector.take_pending();
        } else if self.collector.shares_pending() > 0 {
            // A table without them would lack their samples.
            return Err(Error::State(
                "io::log: shares of a split read were neither appended nor read (read_rest)",
            ));
        }
        if self.inner.is_none() {
            let head = std::mem::take(&mut self.buf);
            self.start(&head, true)?;
            self.buf = head;
        }
        let Some(mut inner) = self.inner.take() else {
            return Err(Error::State("io::log: no format detected"));
        };
        if self.done {
            inner.format().close(&mut self.collector);
        } else {
            let at = self.at;
            inner.format().end(&self.buf, at, &mut self.collector)?;
        }
        self.collector.into_table(inner.kind())
    }
}

/// Reads a whole log held in memory: [`LogReader`] with the buffer's size known.
///
/// # Errors
/// As [`LogReader::push`] and [`LogReader::finish`].
pub fn parse_log(bytes: &[u8], options: LogOptions) -> Result<LogTable> {
    let mut reader = LogReader::new(options, Some(bytes.len() as u64));
    while let Some(offset) = reader.next_offset() {
        let Some(rest) = usize::try_from(offset).ok().and_then(|o| bytes.get(o..)) else {
            break;
        };
        if rest.is_empty() {
            break;
        }
        reader.push(rest)?;
    }
    reader.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Pushes `bytes` in pieces of the sizes of `steps` (in turn) from wherever the reader asks.
    fn stream(bytes: &[u8], steps: &[usize], min_copy: usize, size_known: bool) -> LogTable {
        let size = size_known.then_some(bytes.len() as u64);
        let mut reader = LogReader::new(LogOptions::default(), size);
        reader.min_copy = min_copy;
        let mut k = 0;
        while let Some(offset) = reader.next_offset() {
            let start = offset as usize;
            if start >= bytes.len() {
                break;
            }
            let end = (start + steps[k % steps.len()]).min(bytes.len());
            reader.push(&bytes[start..end]).unwrap();
            k += 1;
            assert!(k < 100 * bytes.len(), "the reader loops");
        }
        reader.finish().unwrap()
    }

    #[test]
    fn a_db3_whose_topics_come_after_its_messages_reads_its_pages_again_by_jumping_back() {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/logs");
        let bytes = std::fs::read(format!("{dir}/ros2_late_topics.db3")).unwrap();
        let whole = parse_log(&bytes, LogOptions::default()).unwrap();
        // No page kept whole: the message pages met before the topics are read again.
        let mut reader = LogReader::new(LogOptions::default(), Some(bytes.len() as u64));
        reader.push(&bytes[..16]).unwrap();
        let Some(Inner::Db3(db3)) = reader.inner.as_mut() else {
            panic!("not read as a db3");
        };
        db3.raw_limit = 0;
        let (mut pushes, mut back) = (0, 0);
        let mut last = 0;
        while let Some(offset) = reader.next_offset() {
            back += usize::from(offset < last);
            last = offset;
            let start = offset as usize;
            reader
                .push(&bytes[start..(start + (64 << 10)).min(bytes.len())])
                .unwrap();
            pushes += 1;
        }
        let t = reader.finish().unwrap();
        assert_eq!(t.data, whole.data);
        assert_eq!(t.warnings, whole.warnings);
        assert!(
            back >= 1 && pushes > bytes.len() / (64 << 10),
            "{back} jumps back, {pushes} pushes"
        );
    }

    #[test]
    fn a_record_cut_between_pushes_is_completed_piece_by_piece_then_read_in_place() {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/logs");
        let mut read = 0;
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
            if !matches!(ext, "bag" | "mcap" | "ulg" | "db3") {
                continue;
            }
            let bytes = std::fs::read(&path).unwrap();
            let whole = parse_log(&bytes, LogOptions::default()).unwrap();
            for steps in [&[100, 30_000][..], &[3, 50_000, 999], &[4096, 1 << 20]] {
                for min_copy in [1, 64, 1 << 16] {
                    for size_known in [true, false] {
                        let t = stream(&bytes, steps, min_copy, size_known);
                        assert_eq!(t.data, whole.data, "{path:?} {steps:?} {min_copy}");
                        assert_eq!(t.warnings, whole.warnings, "{path:?} {steps:?}");
                    }
                }
            }
            read += 1;
        }
        assert!(read >= 10, "{read} files");
    }
}
