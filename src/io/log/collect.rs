//! The topics of a log and the IMU samples kept from them, and the table built from those at
//! the end (time column, sample rate, warnings).

use std::collections::HashMap;

use super::msgdef::ImuValues;
use super::share::{read_words, LogShare, Share, ShareHead};
use super::{
    LogFormat, LogIntegrity, LogTable, StampChoice, StampSource, StatedVariance, TopicInfo,
    VarianceRange,
};
use crate::error::{Error, Result};
use crate::io::columns::{Axis, ColumnInfo, Role};

/// Which sensor columns an IMU topic gives, in this order: gyro x, y, z, then accel x, y, z.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Columns {
    Both,
    Gyro,
    Accel,
}

impl Columns {
    pub(crate) fn count(self) -> usize {
        match self {
            Columns::Both => 6,
            Columns::Gyro | Columns::Accel => 3,
        }
    }
}

/// One topic (ROS topic, MCAP channel topic, ULog message name and instance).
#[derive(Debug)]
pub(crate) struct Topic {
    name: String,
    type_name: String,
    /// The IMU columns it gives; `Err` when its type is an IMU type it could not be read as.
    imu: Option<std::result::Result<Columns, String>>,
    count: u64,
    samples: u64,
    first: Option<i64>,
    last: Option<i64>,
    series: Option<Series>,
    /// How its columns were made, when that is more than a copy (said in the warnings).
    note: Option<String>,
    /// Warnings about its data, given when it is read (after the note).
    cautions: Vec<String>,
}

/// The samples kept from one topic.
#[derive(Debug, Default)]
struct Series {
    /// The stamps used (in a share k > 0: the primary stamps, 0 where there is none).
    stamps: Vec<i64>,
    /// In a share k > 0: the log times (which stamp is used is decided in share 0).
    log: Vec<i64>,
    columns: Vec<Vec<f64>>,
    /// The primary stamp (header / timestamp_sample) is used, not the log time.
    primary: bool,
    /// Samples whose primary stamp was zero while the primary stamp was used.
    zero_stamps: u64,
    /// Whether `primary` has been decided (at the first sample).
    decided: bool,
    /// The sensor's stamp was asked for, but the topic has none: the log time is used.
    no_sensor_stamp: bool,
    /// Per sample, [`GYRO_FLAGGED`] and [`ACCEL_FLAGGED`]: what the message flags as not
    /// provided (element 0 of its covariance −1). Empty until a message flags one; then as
    /// long as `stamps`.
    flags: Vec<u8>,
    /// The stated variances (gyro, accel) of the messages that state them.
    stated: [Option<VarianceRange>; 2],
}

/// A `sensor_msgs/Imu` flags its angular velocity as not provided.
pub(crate) const GYRO_FLAGGED: u8 = 1;
/// … its linear acceleration.
pub(crate) const ACCEL_FLAGGED: u8 = 2;

/// `a` and `b` together.
pub(crate) fn merge_ranges(
    a: Option<VarianceRange>,
    b: Option<VarianceRange>,
) -> Option<VarianceRange> {
    match (a, b) {
        (Some(mut a), Some(b)) => {
            a.messages += b.messages;
            for k in 0..3 {
                a.min[k] = a.min[k].min(b.min[k]);
                a.max[k] = a.max[k].max(b.max[k]);
            }
            Some(a)
        }
        (a, b) => a.or(b),
    }
}

/// Appends `other`'s flags (`other_rows` samples) to `flags` (`rows` samples), each empty
/// when no sample of it is flagged.
pub(crate) fn append_flags(flags: &mut Vec<u8>, rows: usize, other: &[u8], other_rows: usize) {
    match (flags.is_empty(), other.is_empty()) {
        (_, true) if !flags.is_empty() => flags.resize(rows + other_rows, 0),
        (_, true) => {}
        (true, false) => {
            flags.resize(rows, 0);
            flags.extend_from_slice(other);
        }
        (false, false) => flags.extend_from_slice(other),
    }
}

/// Everything read so far.
#[derive(Debug)]
pub(crate) struct Collector {
    topics: Vec<Topic>,
    by_name: HashMap<String, usize>,
    wanted: Option<String>,
    stamp: StampChoice,
    /// The topic chosen before reading (from an index, or by name).
    chosen: Option<usize>,
    /// Counts come from an index: messages are not counted as they are read.
    counted: bool,
    /// Warnings of the readers.
    pub warnings: Vec<String>,
    /// The share of the chunks this reader takes.
    share: Share,
    /// Share 0 of a split read: the chunks of each other share, still to append.
    pending: std::collections::VecDeque<Vec<u64>>,
    /// A share k > 0: the chunks it takes.
    taken: Vec<u64>,
    /// Warnings given before the chunks were read (every share gives them).
    planned_warnings: usize,
    /// The most samples the file's size allows (bounds the reservations).
    max_samples: u64,
    /// A share k > 0 that cannot be handed over ([`Self::depends_on_earlier_chunks`]).
    pub(crate) unsure: bool,
    /// MCAP: the chunks read whose CRC was checked, absent, not checked.
    pub(crate) integrity: LogIntegrity,
}

impl Collector {
    pub(crate) fn new(wanted: Option<String>, stamp: StampChoice, share: Share) -> Self {
        Collector {
            topics: Vec::new(),
            by_name: HashMap::new(),
            wanted,
            stamp,
            chosen: None,
            counted: false,
            warnings: Vec::new(),
            share,
            pending: Default::default(),
            taken: Vec::new(),
            planned_warnings: 0,
            max_samples: 0,
            unsure: false,
            integrity: LogIntegrity::default(),
        }
    }

    /// Whether this reader reads a log that has no usable index (scanned in order): share 0
    /// does; the others read nothing then.
    pub(crate) fn scans(&self) -> bool {
        self.share.index == 0
    }

    /// The chunks an index lists for the chosen topic (in file order) that this reader reads:
    /// its share's run when the read is split, else all of them (share 0) or none.
    pub(crate) fn plan(&mut self, targets: Vec<u64>) -> Vec<u64> {
        self.planned_warnings = self.warnings.len();
        match self.share.runs(&targets, self.columns_bytes()) {
            None if self.share.index == 0 => targets,
            None => Vec::new(),
            Some(mut runs) => {
                let mine = std::mem::take(&mut runs[self.share.index]);
                if self.share.index == 0 {
                    self.pending = runs.into_iter().skip(1).collect();
                } else {
                    self.taken.clone_from(&mine);
                    self.reserve_share(mine.len(), targets.len());
                }
                mine
            }
        }
    }

    /// A share k > 0: its columns reserved to its part of the count (its chunks of all), and a
    /// little more (best effort: they grow if the chunks hold more).
    fn reserve_share(&mut self, mine: usize, all: usize) {
        let max = self.max_samples;
        let Some(t) = self.chosen.and_then(|c| self.topics.get_mut(c)) else {
            return;
        };
        let n = t.count.min(max) as u128;
        let part = usize::try_from(n * mine as u128 / all.max(1) as u128 + n / 64).unwrap_or(0);
        if let Some(series) = &mut t.series {
            let _ = series.stamps.try_reserve_exact(part);
            let _ = series.log.try_reserve_exact(part);
            for c in &mut series.columns {
                let _ = c.try_reserve_exact(part);
            }
        }
    }

    /// A share k > 0 met something that the chunks before its run define (an MCAP channel
    /// whose schema it does not know): what it read may differ from one reader's, so it is not
    /// handed over (share 0 reads its chunks itself).
    pub(crate) fn depends_on_earlier_chunks(&mut self) {
        if self.share.index > 0 {
            self.unsure = true;
        }
    }

    /// What the chosen topic's columns and stamps take, bytes, from the index's count.
    fn columns_bytes(&self) -> u64 {
        self.chosen.and_then(|c| self.topics.get(c)).map_or(0, |t| {
            let cols = match t.imu {
                Some(Ok(c)) => c.count(),
                _ => 6,
            } as u64;
            t.count.saturating_mul(cols + 2).saturating_mul(8)
        })
    }

    /// Share 0 of a split read: the other shares still to append.
    pub(crate) fn shares_pending(&self) -> usize {
        self.pending.len()
    }

    /// Share 0: the chunks of the shares not appended, to read itself.
    pub(crate) fn take_pending(&mut self) -> Vec<u64> {
        self.pending.drain(..).flatten().collect()
    }

    /// A share k > 0: what it read, for share 0.
    pub(crate) fn into_share(mut self, bad: (u64, Option<String>)) -> LogShare {
        let chosen = self.chosen.and_then(|c| self.topics.get_mut(c));
        let (chosen, series) = match chosen {
            Some(t) => (t.name.clone(), t.series.take().unwrap_or_default()),
            None => (String::new(), Series::default()),
        };
        let warnings = self
            .warnings
            .split_off(self.planned_warnings.min(self.warnings.len()));
        LogShare {
            taken: std::mem::take(&mut self.taken),
            topics: self
                .topics
                .into_iter()
                .map(|t| (t.name, t.type_name, t.imu))
                .collect(),
            chosen,
            stamps: series.stamps,
            log: series.log,
            columns: series.columns,
            warnings,
            bad,
            flags: series.flags,
            stated: series.stated,
            integrity: self.integrity,
        }
    }

    /// Share 0: appends the next share, as if its samples had been read here after these:
    /// `head`, then its samples, which `read(at, out)` gives from byte `at` of the share on
    /// (primary stamps, log times, each column; [`LogShare::encode`]).
    ///
    /// # Errors
    /// [`Error::State`] when it is not the share expected next (its chunks or topic differ),
    /// or its columns do not match the topic's; nothing is changed then.
    pub(crate) fn append_share(
        &mut self,
        head: ShareHead,
        read: &mut dyn FnMut(usize, &mut [u8]),
        mut at: usize,
    ) -> Result<()> {
        let expected = self.pending.front().ok_or(Error::State(
            "io::log: no share is expected (the read is not split, or all are in)",
        ))?;
        let chosen = self.chosen.and_then(|c| self.topics.get(c).map(|t| (c, t)));
        let Some((c, topic)) = chosen else {
            return Err(Error::State(
                "io::log: a share came before the topic was chosen",
            ));
        };
        let cols = match topic.imu {
            Some(Ok(cols)) => cols.count(),
            _ => 0,
        };
        if *expected != head.taken || topic.name != head.chosen || head.columns != cols {
            return Err(Error::State(
                "io::log: the share is not the one expected next",
            ));
        }
        // Room for its samples first (nothing changed when there is none).
        if let Some(series) = &mut self.topics[c].series {
            let rows = head.rows;
            let room = series.stamps.try_reserve(rows).is_ok()
                && series
                    .columns
                    .iter_mut()
                    .all(|v| v.try_reserve(rows).is_ok());
            if !room {
                return Err(Error::InvalidInput {
                    what: "io::log::append_share",
                    message: format!("no memory for the share's {rows} samples"),
                });
            }
        }
        self.pending.pop_front();
        for (name, type_name, imu) in head.topics {
            self.topic(&name, &type_name, imu);
        }
        let stamp = self.stamp;
        let rows = head.rows;
        let t = &mut self.topics[c];
        let series = t.series.get_or_insert_with(|| Series {
            columns: vec![Vec::new(); cols],
            ..Series::default()
        });
        if !series.decided && rows > 0 {
            // The share's first sample is the log's first: it decides, as in `sample`.
            let mut first = [0u8; 8];
            read(at, &mut first);
            series.decided = true;
            series.primary = match stamp {
                StampChoice::Auto => i64::from_le_bytes(first) != 0,
                StampChoice::Sensor => true,
                StampChoice::Log => false,
            };
        }
        let before = series.stamps.len();
        for (mine, theirs) in series.stated.iter_mut().zip(head.stated) {
            *mine = merge_ranges(*mine, theirs);
        }
        self.integrity.crc_checked += head.integrity.crc_checked;
        self.integrity.crc_absent += head.integrity.crc_absent;
        self.integrity.crc_unchecked += head.integrity.crc_unchecked;
        // The primary stamps, or the log times after them.
        let used = if series.primary { at } else { at + 8 * rows };
        read_words(read, used, rows, &mut series.stamps, i64::from_le_bytes);
        if series.primary {
            series.zero_stamps +=
                series.stamps[before..].iter().filter(|&&p| p == 0).count() as u64;
        }
        at += 16 * rows;
        for column in &mut series.columns {
            read_words(read, at, rows, column, f64::from_le_bytes);
            at += 8 * rows;
        }
        let mut flags = Vec::new();
        if head.flagged {
            flags.resize(rows, 0);
            for (k, piece) in flags.chunks_mut(1 << 16).enumerate() {
                read(at + (k << 16), piece);
            }
        }
        append_flags(&mut series.flags, before, &flags, rows);
        if !self.counted {
            t.samples += rows as u64;
        }
        self.warnings.extend(head.warnings);
        Ok(())
    }

    /// The index of topic `name`, registered with this type and IMU columns if new.
    pub(crate) fn topic(
        &mut self,
        name: &str,
        type_name: &str,
        imu: Option<std::result::Result<Columns, String>>,
    ) -> usize {
        if let Some(&i) = self.by_name.get(name) {
            return i;
        }
        let i = self.topics.len();
        self.topics.push(Topic {
            name: name.to_owned(),
            type_name: type_name.to_owned(),
            imu,
            count: 0,
            samples: 0,
            first: None,
            last: None,
            series: None,
            note: None,
            cautions: Vec::new(),
        });
        self.by_name.insert(name.to_owned(), i);
        i
    }

    /// Says how topic `i`'s columns are made from its fields (a warning when it is read).
    pub(crate) fn note(&mut self, i: usize, note: String) {
        if let Some(t) = self.topics.get_mut(i) {
            t.note = Some(note);
        }
    }

    /// A warning about topic `i`'s data, given when it is the topic read.
    pub(crate) fn caution(&mut self, i: usize, warning: String) {
        if let Some(t) = self.topics.get_mut(i) {
            t.cautions.push(warning);
        }
    }

    /// Topic `i` gives its gyro columns only (its accelerometer values are not samples): the
    /// accelerometer columns kept so far are dropped. For a reader that is not split (ULog).
    pub(crate) fn drop_accel(&mut self, i: usize) {
        let Some(t) = self.topics.get_mut(i) else {
            return;
        };
        if t.imu == Some(Ok(Columns::Both)) {
            t.imu = Some(Ok(Columns::Gyro));
            if let Some(series) = &mut t.series {
                series.columns.truncate(3);
            }
        }
    }

    /// Whether the samples of topic `i` are to be decoded and kept.
    pub(crate) fn keeps(&self, i: usize) -> bool {
        let Some(t) = self.topics.get(i) else {
            return false;
        };
        if !matches!(t.imu, Some(Ok(_))) {
            return false;
        }
        match (&self.wanted, self.chosen) {
            (_, Some(c)) => c == i,
            (Some(name), None) => *name == t.name,
            (None, None) => true,
        }
    }

    /// Counts `n` samples of topic `i` that are not kept (a FIFO message's, so that the topic's
    /// rate is its samples').
    pub(crate) fn count_samples(&mut self, i: usize, n: u64) {
        if let Some(t) = self.topics.get_mut(i) {
            t.samples = t.samples.saturating_add(n);
        }
    }

    /// Counts one message of topic `i` logged at `log_ns`.
    pub(crate) fn message(&mut self, i: usize, log_ns: i64) {
        if self.counted {
            return;
        }
        if let Some(t) = self.topics.get_mut(i) {
            t.count += 1;
            t.first = Some(t.first.map_or(log_ns, |f| f.min(log_ns)));
            t.last = Some(t.last.map_or(log_ns, |l| l.max(log_ns)));
        }
    }

    /// Counts from an index, before reading: message counts per topic; then the topic to read
    /// is chosen and only its messages are kept. Returns the chosen topic.
    ///
    /// The chosen topic's columns are reserved to its count, but to no more than
    /// `max_samples` (what the file's size allows), so a wrong count allocates nothing absurd.
    pub(crate) fn counts_from_index(
        &mut self,
        counts: &[(usize, u64)],
        max_samples: u64,
    ) -> Option<usize> {
        for &(i, n) in counts {
            if let Some(t) = self.topics.get_mut(i) {
                t.count = t.count.saturating_add(n);
                t.samples = t.count;
            }
        }
        self.counted = true;
        self.chosen = self.choose().ok();
        if let Some(t) = self.chosen.and_then(|c| self.topics.get_mut(c)) {
            if let (Some(Ok(cols)), None) = (&t.imu, &t.series) {
                let mut n = usize::try_from(t.count.min(max_samples)).unwrap_or(0);
                self.max_samples = max_samples;
                // A share k > 0 reserves its part once the plan is made (`plan`); share 0 ends
                // with all, as does a read not split.
                if self.share.index > 0 {
                    n = 0;
                }
                let mut series = Series {
                    columns: vec![Vec::new(); cols.count()],
                    ..Series::default()
                };
                // Best effort: without the memory the columns grow as they are read.
                let _ = series.stamps.try_reserve_exact(n);
                if self.share.index > 0 {
                    let _ = series.log.try_reserve_exact(n);
                }
                for c in &mut series.columns {
                    let _ = c.try_reserve_exact(n);
                }
                t.series = Some(series);
            }
        }
        self.chosen
    }

    /// Room for `n` more samples of topic `i`, for a reader that knows how many it is about to
    /// give (a `.db3`'s leaves, decoded before they are handed over in key order): the columns
    /// are then allocated once. Best effort: without the memory they grow as they are read.
    pub(crate) fn reserve(&mut self, i: usize, n: usize) {
        let Some(t) = self.topics.get_mut(i) else {
            return;
        };
        let Some(Ok(cols)) = t.imu else {
            return;
        };
        let series = t.series.get_or_insert_with(|| Series {
            columns: vec![Vec::new(); cols.count()],
            ..Series::default()
        });
        let _ = series.stamps.try_reserve_exact(n);
        for c in &mut series.columns {
            let _ = c.try_reserve_exact(n);
        }
    }

    /// Keeps one sample of topic `i`: its primary stamp (header stamp, ULog timestamp_sample)
    /// if it has one, its log time, and its values in [`Columns`] order.
    pub(crate) fn sample(&mut self, i: usize, primary: Option<i64>, log_ns: i64, values: &[f64]) {
        let stamp = self.stamp;
        let Some(t) = self.topics.get_mut(i) else {
            return;
        };
        let Some(Ok(cols)) = t.imu else {
            return;
        };
        if !self.counted {
            t.samples += 1;
        }
        let series = t.series.get_or_insert_with(|| Series {
            columns: vec![Vec::new(); cols.count()],
            ..Series::default()
        });
        if self.share.index > 0 {
            // Both stamps: share 0 decides which one is used.
            series.stamps.push(primary.unwrap_or(0));
            series.log.push(log_ns);
            for (column, &v) in series.columns.iter_mut().zip(values) {
                column.push(v);
            }
            return;
        }
        if !series.decided {
            series.decided = true;
            series.primary = match stamp {
                StampChoice::Auto => primary.is_some_and(|p| p != 0),
                StampChoice::Sensor => {
                    series.no_sensor_stamp = primary.is_none();
                    primary.is_some()
                }
                StampChoice::Log => false,
            };
        }
        let stamp = if series.primary {
            let p = primary.unwrap_or(0);
            if p == 0 {
                series.zero_stamps += 1;
            }
            p
        } else {
            log_ns
        };
        series.stamps.push(stamp);
        for (column, &v) in series.columns.iter_mut().zip(values) {
            column.push(v);
        }
    }

    /// Keeps one `sensor_msgs/Imu` sample as [`sample`](Self::sample) does, with what its
    /// covariances say: element 0 at −1 flags the angular velocity or the linear acceleration
    /// as not provided (decided on at the end, [`Self::leave_out_flagged`]); a diagonal not all
    /// zero is a stated variance. `has_variance`: whether the definition has the gyro, accel
    /// covariance (none: nothing flagged, nothing stated).
    pub(crate) fn sample_imu(
        &mut self,
        i: usize,
        primary: Option<i64>,
        log_ns: i64,
        v: &ImuValues,
        has_variance: [bool; 2],
    ) {
        self.sample(i, primary, log_ns, &v.values);
        let Some(series) = self.topics.get_mut(i).and_then(|t| t.series.as_mut()) else {
            return;
        };
        let row = series.stamps.len().saturating_sub(1);
        let mut bits = 0;
        for (k, bit) in [GYRO_FLAGGED, ACCEL_FLAGGED].into_iter().enumerate() {
            let diagonal = [
                v.variance[3 * k],
                v.variance[3 * k + 1],
                v.variance[3 * k + 2],
            ];
            if !has_variance[k] {
                continue;
            }
            if diagonal[0] == -1.0 {
                bits |= bit;
            } else if diagonal.iter().any(|&d| d != 0.0) {
                // A NaN would vanish in the ranges' min and max: kept as −∞, which, as any
                // negative value, keeps the range from being shown as variances.
                let min = diagonal.map(|d| if d.is_nan() { f64::NEG_INFINITY } else { d });
                let one = VarianceRange {
                    messages: 1,
                    min,
                    max: diagonal,
                };
                series.stated[k] = merge_ranges(series.stated[k], Some(one));
            }
        }
        if bits != 0 && series.flags.is_empty() {
            series.flags.resize(row, 0);
        }
        if bits != 0 || !series.flags.is_empty() {
            series.flags.push(bits);
        }
    }

    /// The chosen topic's samples flagged as not provided, handled: a sensor flagged in every
    /// message loses its columns; one flagged in some messages loses those messages (both
    /// sensors', so that the columns stay aligned in time; the gap shows in the time column).
    /// Returns the warnings, or the error when both sensors are flagged in every message.
    fn leave_out_flagged(&mut self, chosen: usize) -> Result<Vec<String>> {
        let topic = &mut self.topics[chosen];
        let Some(series) = topic.series.as_mut() else {
            return Ok(Vec::new());
        };
        if series.flags.is_empty() {
            return Ok(Vec::new());
        }
        let n = series.stamps.len();
        let name = topic.name.clone();
        let sensors = [
            (GYRO_FLAGGED, "angular_velocity", "gyro"),
            (ACCEL_FLAGGED, "linear_acceleration", "accelerometer"),
        ];
        let count = |bit: u8| series.flags.iter().filter(|&&f| f & bit != 0).count();
        let every = |bit: u8| count(bit) == n;
        if every(GYRO_FLAGGED) && every(ACCEL_FLAGGED) {
            return Err(Error::InvalidInput {
                what: "io::log::parse_log",
                message: format!(
                    "every one of the {n} messages of {name} flags both angular_velocity and \
                     linear_acceleration as not provided (element 0 of their covariance is −1): \
                     it holds no IMU data"
                ),
            });
        }
        let mut warnings = Vec::new();
        let mut dropped_rows = 0u8;
        for (bit, field, sensor) in sensors {
            let flagged = count(bit);
            if flagged == 0 {
                continue;
            }
            if flagged == n {
                warnings.push(format!(
                    "{name}: every one of its {n} messages flags {field} as not provided \
                     ({field}_covariance[0] = −1): the {sensor} columns are left out (their \
                     values are not data)"
                ));
                continue;
            }
            dropped_rows |= bit;
            let first = series.flags.iter().position(|&f| f & bit != 0).unwrap_or(0);
            let t = series.stamps[first].saturating_sub(series.stamps[0]) as f64 / 1e9;
            warnings.push(format!(
                "{name}: {flagged} of its {n} messages flag {field} as not provided \
                 ({field}_covariance[0] = −1), the first at message {} ({t:.6} s after the \
                 first message read): those messages are left out of the table, every column \
                 of them (the columns share one time column), and the holes show as gaps",
                first + 1
            ));
        }
        if series.columns.len() != 6 {
            // Not a `sensor_msgs/Imu` (it alone flags): nothing to leave out.
        } else if every(GYRO_FLAGGED) {
            series.columns.drain(..3);
            topic.imu = Some(Ok(Columns::Accel));
        } else if every(ACCEL_FLAGGED) {
            series.columns.truncate(3);
            topic.imu = Some(Ok(Columns::Gyro));
        }
        if dropped_rows != 0 {
            let flags = std::mem::take(&mut series.flags);
            let keep = |k: usize| flags[k] & dropped_rows == 0;
            compact(&mut series.stamps, keep);
            for column in &mut series.columns {
                compact(column, keep);
            }
            if series.stamps.is_empty() {
                return Err(Error::InvalidInput {
                    what: "io::log::parse_log",
                    message: format!(
                        "every message of {name} flags its angular velocity or its linear \
                         acceleration as not provided: no message is left; {}",
                        warnings.join("; ")
                    ),
                });
            }
        }
        Ok(warnings)
    }

    /// The topic to read: the named one, or the IMU topic with the most samples.
    fn choose(&self) -> Result<usize> {
        if let Some(name) = &self.wanted {
            let Some(&i) = self.by_name.get(name) else {
                return Err(Error::InvalidOption {
                    name: "topic".into(),
                    message: format!("no topic {name:?} in the file; {}", self.imu_list()),
                });
            };
            return match &self.topics[i].imu {
                Some(Ok(_)) => Ok(i),
                Some(Err(why)) => Err(Error::InvalidOption {
                    name: "topic".into(),
                    message: format!("topic {name:?} cannot be read as IMU data: {why}"),
                }),
                None => Err(Error::InvalidOption {
                    name: "topic".into(),
                    message: format!(
                        "topic {name:?} is {}, not an IMU message; {}",
                        self.topics[i].type_name,
                        self.imu_list()
                    ),
                }),
            };
        }
        let best = (0..self.topics.len())
            .filter(|&i| matches!(self.topics[i].imu, Some(Ok(_))))
            .max_by_key(|&i| (self.topics[i].samples, std::cmp::Reverse(i)));
        if let Some(i) = best {
            return Ok(i);
        }
        let bad: Vec<String> = self
            .topics
            .iter()
            .filter_map(|t| match &t.imu {
                Some(Err(why)) => Some(format!("{} ({}): {why}", t.name, t.type_name)),
                _ => None,
            })
            .collect();
        let listed: Vec<String> = self
            .topics
            .iter()
            .map(|t| format!("{} ({})", t.name, t.type_name))
            .collect();
        Err(Error::InvalidInput {
            what: "io::log::parse_log",
            message: if bad.is_empty() {
                format!(
                    "the file has no IMU topic (sensor_msgs/Imu, PX4 sensor_combined, sensor_gyro, \
                     sensor_accel, vehicle_imu, sensor_*_fifo); its topics: {}",
                    if listed.is_empty() { "none".into() } else { listed.join(", ") }
                )
            } else {
                format!("no IMU topic could be read: {}", bad.join("; "))
            },
        })
    }

    /// A "nothing to read" error with what the reader noticed (a cut, skipped messages).
    fn with_warnings(&self, e: Error) -> Error {
        match e {
            Error::InvalidInput { what, message } if !self.warnings.is_empty() => {
                Error::InvalidInput {
                    what,
                    message: format!("{message}; {}", self.warnings.join("; ")),
                }
            }
            other => other,
        }
    }

    fn imu_list(&self) -> String {
        let imu: Vec<String> = self
            .topics
            .iter()
            .filter(|t| t.imu.is_some())
            .map(|t| format!("{} ({} messages)", t.name, t.count))
            .collect();
        if imu.is_empty() {
            "it has no IMU topic".into()
        } else {
            format!("its IMU topics: {}", imu.join(", "))
        }
    }

    /// The table of the chosen topic.
    pub(crate) fn into_table(mut self, format: LogFormat) -> Result<LogTable> {
        let chosen = match self.choose() {
            Ok(c) => c,
            Err(e) => return Err(self.with_warnings(e)),
        };
        let flagged = match self.leave_out_flagged(chosen) {
            Ok(w) => w,
            Err(e) => return Err(self.with_warnings(e)),
        };
        let topics = self.topic_infos(chosen);
        let integrity = (format == LogFormat::Mcap).then_some(self.integrity);
        let mut warnings = std::mem::take(&mut self.warnings);
        let topic = &mut self.topics[chosen];
        let cols = match topic.imu {
            Some(Ok(c)) => c,
            _ => Columns::Both,
        };
        let series = topic.series.take().unwrap_or_default();
        if series.stamps.is_empty() {
            let e = Error::InvalidInput {
                what: "io::log::parse_log",
                message: format!("topic {} has no message that could be read", topic.name),
            };
            self.warnings = warnings;
            return Err(self.with_warnings(e));
        }
        let source = stamp_source(format, series.primary);
        let t0 = series.stamps[0];
        warnings.insert(
            0,
            format!(
                "time: {} of {}, in s from the first stamp ({} ns)",
                source.describe(),
                topic.name,
                t0
            ),
        );
        let mut at = 1;
        if let Some(note) = topic.note.take() {
            warnings.insert(at, note);
            at += 1;
        }
        if series.no_sensor_stamp {
            warnings.insert(
                at,
                format!(
                    "stamp 'sensor' was asked for, but {} has no sensor stamp apart from the one \
                     used",
                    topic.name
                ),
            );
            at += 1;
        }
        for caution in std::mem::take(&mut topic.cautions)
            .into_iter()
            .chain(flagged)
        {
            warnings.insert(at, caution);
            at += 1;
        }
        // A diagonal with a negative or non-finite value is no variance: not shown, said.
        let mut stated = series.stated;
        for (range, (field, sensor)) in stated.iter_mut().zip([
            ("angular_velocity_covariance", "gyro"),
            ("linear_acceleration_covariance", "accelerometer"),
        ]) {
            let Some(r) = *range else { continue };
            let valid = |v: &f64| v.is_finite() && *v >= 0.0;
            if !(r.min.iter().all(valid) && r.max.iter().all(valid)) {
                let least = r.min.iter().copied().fold(f64::INFINITY, f64::min);
                warnings.push(format!(
                    "{}: the diagonal of {field} is not a variance in every message (least \
                     value {least:e}; a variance is finite and ≥ 0): the variances the driver \
                     states for the {sensor} are not shown",
                    topic.name
                ));
                *range = None;
            }
        }
        let stated_variance = match stated {
            [None, None] => None,
            [gyro, accel] => Some(StatedVariance { gyro, accel }),
        };
        if cols != Columns::Both {
            // One sensor read where the log has the other on other topics: said, with their names.
            let other = if cols == Columns::Gyro {
                Columns::Accel
            } else {
                Columns::Gyro
            };
            let names: Vec<&str> = self
                .topics
                .iter()
                .enumerate()
                .filter(|&(i, t)| {
                    i != chosen && matches!(t.imu, Some(Ok(c)) if c == Columns::Both || c == other)
                })
                .map(|(_, t)| t.name.as_str())
                .collect();
            if !names.is_empty() {
                let (read, missing) = match cols {
                    Columns::Gyro => ("gyro", "accelerometer"),
                    _ => ("accelerometer", "gyro"),
                };
                warnings.insert(
                    at,
                    format!(
                        "{} gives the {read} alone: the {missing} is on {} (choose it as the topic)",
                        self.topics[chosen].name,
                        names.join(", ")
                    ),
                );
            }
        }
        let topic = &mut self.topics[chosen];
        if series.zero_stamps > 0 {
            warnings.push(format!(
                "{} of {} messages of {} have a zero {}",
                series.zero_stamps,
                series.stamps.len(),
                topic.name,
                source.describe()
            ));
        }
        let (sample_rate, median_rate) = sample_rate(&series.stamps, &mut warnings);
        // In place: the stamps' memory becomes the time column.
        let time: Vec<f64> = series
            .stamps
            .into_iter()
            .map(|s| s.saturating_sub(t0) as f64 / 1e9)
            .collect();
        let rows = time.len();
        let (names, infos) = column_names(cols);
        let mut data = vec![time];
        data.extend(series.columns);
        Ok(LogTable {
            format,
            topics,
            topic: topic.name.clone(),
            columns: names,
            data,
            rows,
            sample_rate,
            median_rate,
            time_column: Some(0),
            info: infos,
            warnings,
            stamp: source,
            start_ns: t0,
            integrity,
            stated_variance,
        })
    }

    fn topic_infos(&self, chosen: usize) -> Vec<TopicInfo> {
        self.topics
            .iter()
            .enumerate()
            .map(|(i, t)| {
                let (first, last) = match (&t.series, i == chosen) {
                    (Some(s), true) if !s.stamps.is_empty() => {
                        let lo = s.stamps.iter().copied().min();
                        let hi = s.stamps.iter().copied().max();
                        (lo, hi)
                    }
                    _ => (t.first, t.last),
                };
                let span = match (first, last) {
                    (Some(a), Some(b)) if b > a => Some(b.saturating_sub(a) as f64 / 1e9),
                    _ => None,
                };
                // The topic read: the samples it gave (an index's count includes messages that
                // could not be decoded); another: its samples when known (a FIFO message holds
                // several), else its messages.
                let read = matches!((&t.series, i == chosen), (Some(_), true));
                let samples = match (&t.series, read) {
                    (Some(s), true) => s.stamps.len() as u64,
                    _ => t.samples,
                };
                // The span of the stamps read, or of the messages' log times: a FIFO message's
                // samples reach back before its time, so its rate is the messages' times the
                // samples per message.
                let per_message = if read || samples == 0 || t.count == 0 {
                    1.0
                } else {
                    samples as f64 / t.count as f64
                };
                let n = if read { samples } else { t.count };
                TopicInfo {
                    name: t.name.clone(),
                    type_name: t.type_name.clone(),
                    count: t.count,
                    samples,
                    imu: matches!(t.imu, Some(Ok(_))),
                    rate: span.map(|s| n.saturating_sub(1) as f64 / s * per_message),
                    start: first.map(|f| f as f64 / 1e9),
                    end: last.map(|l| l as f64 / 1e9),
                }
            })
            .collect()
    }
}

/// Keeps the elements `k` of `v` for which `keep(k)` holds, in order.
fn compact<T: Copy>(v: &mut Vec<T>, keep: impl Fn(usize) -> bool) {
    let mut to = 0;
    for from in 0..v.len() {
        if keep(from) {
            v[to] = v[from];
            to += 1;
        }
    }
    v.truncate(to);
}

fn stamp_source(format: LogFormat, primary: bool) -> StampSource {
    match (format, primary) {
        (LogFormat::Ulog, true) => StampSource::TimestampSample,
        (LogFormat::Ulog, false) => StampSource::Timestamp,
        (_, true) => StampSource::Header,
        (_, false) => StampSource::LogTime,
    }
}

fn column_names(cols: Columns) -> (Vec<String>, Vec<ColumnInfo>) {
    let mut names = vec!["time".to_owned()];
    let mut infos = vec![ColumnInfo::new(Role::Time, None, Some("s"))];
    let axes = [("x", Axis::X), ("y", Axis::Y), ("z", Axis::Z)];
    if cols != Columns::Accel {
        for (a, axis) in axes {
            names.push(format!("gyro_{a}"));
            infos.push(ColumnInfo::new(Role::Gyro, Some(axis), Some("rad/s")));
        }
    }
    if cols != Columns::Gyro {
        for (a, axis) in axes {
            names.push(format!("accel_{a}"));
            infos.push(ColumnInfo::new(Role::Accel, Some(axis), Some("m/s^2")));
        }
    }
    (names, infos)
}

/// Samples (1-based) where a step condition holds: the first few and how many.
struct Where {
    first: Vec<(usize, f64)>,
    count: usize,
}

const LISTED: usize = 5;

impl Where {
    fn new() -> Where {
        Where {
            first: Vec::new(),
            count: 0,
        }
    }

    /// Step `k` (from stamp `k` to `k + 1`, 0-based) holds the condition.
    #[cold]
    fn add(&mut self, k: usize, stamps: &[i64]) {
        self.count += 1;
        if self.first.len() < LISTED {
            let t0 = stamps.first().copied().unwrap_or(0);
            let t = stamps.get(k + 1).copied().unwrap_or(t0);
            self.first.push((k + 2, t.saturating_sub(t0) as f64 / 1e9));
        }
    }
}

impl std::fmt::Display for Where {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let shown: Vec<String> = self
            .first
            .iter()
            .map(|(k, t)| format!("{k} (t = {t:.6} s)"))
            .collect();
        let noun = if self.count == 1 { "sample" } else { "samples" };
        write!(f, "{} {noun}: {}", self.count, shown.join(", "))?;
        if self.count > self.first.len() {
            write!(f, " and {} more", self.count - self.first.len())?;
        }
        Ok(())
    }
}

/// Samples per second = (n − 1) / (last − first stamp), when the stamps increase without gaps;
/// warnings (counts and first samples) for out-of-order and repeated stamps, gaps (a step over
/// 1.5 × the median) and irregular steps (over 1 % off the median). Where no rate is derived
/// but the median step is positive, 1 / that step comes second, to be offered to the user.
fn sample_rate(stamps: &[i64], warnings: &mut Vec<String>) -> (Option<f64>, Option<f64>) {
    if stamps.len() < 2 {
        warnings.push("one sample: no sample rate".into());
        return (None, None);
    }
    // Two passes over the steps besides the median's: the disordered ones, then (against the
    // median) the gaps and irregular ones.
    let mut steps: Vec<i64> = stamps
        .windows(2)
        .map(|w| w[1].saturating_sub(w[0]))
        .collect();
    let (mut backwards, mut repeated) = (Where::new(), Where::new());
    for (k, &d) in steps.iter().enumerate() {
        if d <= 0 {
            if d < 0 {
                backwards.add(k, stamps);
            } else {
                repeated.add(k, stamps);
            }
        }
    }
    if backwards.count > 0 {
        warnings.push(format!(
            "stamps out of order (earlier than the previous one) at {backwards}"
        ));
    }
    if repeated.count > 0 {
        warnings.push(format!(
            "stamps repeated (equal to the previous one) at {repeated}"
        ));
    }
    let middle = steps.len() / 2;
    let median = *steps.select_nth_unstable(middle).1;
    if median <= 0 {
        warnings.push("the median step between stamps is not positive: no sample rate".into());
        return (None, None);
    }
    let med = median as f64;
    let (mut gaps, mut irregular) = (Where::new(), Where::new());
    for (k, pair) in stamps.windows(2).enumerate() {
        let d = pair[1].saturating_sub(pair[0]) as f64;
        if d > 1.5 * med {
            gaps.add(k, stamps);
        }
        if (d - med).abs() > 0.01 * med {
            irregular.add(k, stamps);
        }
    }
    if gaps.count > 0 {
        warnings.push(format!(
            "gaps (a step over 1.5 × the median step {:.6} ms) at {gaps}",
            med / 1e6
        ));
    }
    if backwards.count > 0 || repeated.count > 0 || gaps.count > 0 {
        warnings.push(format!(
            "no sample rate was derived (the median step gives {:.6} Hz)",
            1e9 / med
        ));
        return (None, Some(1e9 / med));
    }
    if irregular.count > 0 {
        warnings.push(format!(
            "irregular steps (over 1 % off the median step {:.6} ms) at {irregular}; the sample \
             rate is 1 / mean step",
            med / 1e6
        ));
    }
    let span = stamps[stamps.len() - 1].saturating_sub(stamps[0]) as f64;
    (Some((stamps.len() - 1) as f64 * 1e9 / span), None)
}
