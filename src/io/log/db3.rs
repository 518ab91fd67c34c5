//! ROS 2 bags in SQLite 3 (`rosbag2_…_0.db3`, rosbag2's `sqlite3` storage, the default up to
//! ROS 2 Humble), read with [`super::sqlite`].
//!
//! The rosbag2 schema: `topics(id, name, type, serialization_format, offered_qos_profiles[,
//! type_description_hash])`, `messages(id, topic_id, timestamp, data)` (data: CDR, `timestamp`:
//! the recorder's receive time, ns) and, from Iron on (and in rosbags' files),
//! `message_definitions(id, topic_type, encoding, encoded_message_definition, …)` with the
//! `.msg` text. Columns are found by name from the tables' `CREATE TABLE` statements in
//! `sqlite_schema`. A Humble bag stores no definition: `sensor_msgs/msg/Imu` is then read with
//! the standard ROS 2 definition, and a warning says so. Messages compressed one by one with
//! zstd (rosbag2's `compression_mode: MESSAGE`) are decompressed.
//!
//! Streaming: the file is read once, in order, a page at a time (pages are fixed-size). Each
//! table leaf page is read as it comes and kept only as what the table needs: a leaf of
//! `messages` as the decoded samples of its IMU rows (once the topics are known) and per-topic
//! message counts, any other leaf (schema, topics, definitions, metadata) as its rows, bounded
//! ([`SMALL_BYTES`]); an interior page as its child page numbers. Which table a page belongs to
//! is only known from the interior pages, which SQLite writes after the leaves they point to:
//! so at the end the `messages` b-tree is walked from its root, and only the leaves it reaches
//! are taken, in key order (pages of other tables, or free pages holding stale rows, are
//! dropped). Overflow pages are followed as they come. A message leaf met before the topics
//! were known is kept whole (up to [`RAW_BYTES`]) and read from memory once they are; past that,
//! and for an overflow page that lies before its cell or a page a tree reaches that was not kept,
//! the page is read again by jumping back ([`Step::Seek`], with the file size known), page by
//! page in file order. Peak memory: the IMU samples decoded, 80 bytes each until the end, then
//! the table's columns (allocated once, to the count: 56 bytes a sample), plus 4 bytes per
//! interior child and a few dozen per leaf page, the rows of the small tables, the pages kept
//! whole (at most [`RAW_BYTES`]) and the last [`RECENT`] non-b-tree pages, plus the slice being
//! read. Measured in wasm on a 109 MB bag of 277 777 IMU messages (one topic, 4 KiB pages, read
//! by 16 MiB slices): 69.5 MB of wasm memory, of which about 18 MB the slice; about 185 bytes
//! per IMU message in all, 3.3× the table's 15.6 MB. A bag is read by one reader (not split
//! into shares).
//!
//! A file cut short: the pages before the cut are read; the message leaves the tree cannot
//! reach any more (their interior page lies past the cut) but that follow the last leaf it
//! reaches, in row-id order, are kept too; a warning says so. A database in WAL mode is read
//! with a warning (a `-wal` file beside it is not seen).

use std::collections::{BTreeSet, HashMap, HashSet};

use super::collect::{Collector, Columns};
use super::msgdef::{normalize_type, Encoding, ImuPlan, ImuValues, ROS2_IMU_DEFINITION};
use super::sqlite::{self, Cell, Column, Page, Value};
use super::{Format, Step};
use crate::error::{Error, Result};

const FORMAT: &str = "ROS 2 bag (SQLite)";
/// The rows of tables other than `messages` kept while the file is read: beyond this, their
/// pages are read again when a tree needs them.
const SMALL_BYTES: usize = 64 << 20;
/// The pages kept whole to be read again from memory (a message leaf met before the topics
/// are known); past this they are read again from the file (with its size known).
const RAW_BYTES: usize = 64 << 20;
/// The longest row of a table other than `messages` assembled from overflow pages.
const MAX_ROW: u64 = 16 << 20;
/// The longest IMU message read (assembled from overflow pages, or decompressed).
const MAX_MESSAGE: u64 = 64 << 20;
/// The pages that are no b-tree pages kept, the last ones met.
const RECENT: usize = 64;
const ZSTD_MAGIC: [u8; 4] = [0x28, 0xB5, 0x2F, 0xFD];

fn bad(offset: u64, message: String) -> Error {
    Error::BadLog {
        format: FORMAT,
        offset,
        message,
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum State {
    Header,
    /// The pages in file order.
    Scan,
    /// Pages read again (see the module doc).
    Revisit,
}

/// How a page is read when it is read again.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Role {
    Small,
    Messages,
}

#[derive(Debug)]
struct Table {
    root: u32,
    columns: Vec<String>,
}

impl Table {
    fn col(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }
}

#[derive(Debug)]
struct Tables {
    topics: Table,
    messages: Table,
    definitions: Option<Table>,
    /// `messages`' columns topic_id, timestamp, data.
    topic_id: usize,
    timestamp: usize,
    data: usize,
}

/// A row of a table other than `messages`: its whole record (`None` while its overflow pages
/// are read, or when they could not be).
#[derive(Debug)]
struct Row {
    rowid: i64,
    at: u64,
    payload: Option<Vec<u8>>,
}

#[derive(Debug)]
struct Sample {
    topic: u32,
    log: i64,
    stamped: bool,
    /// `None` while its overflow pages are read, or when it could not be decoded.
    v: Option<ImuValues>,
    /// Its overflow pages are being read.
    pending: bool,
}

/// What a leaf page of `messages` gave.
#[derive(Debug, Default)]
struct MessageLeaf {
    first: i64,
    last: i64,
    samples: Vec<Sample>,
    /// Messages not decoded: (topic, count, first and last log time).
    counts: Vec<(usize, u64, i64, i64)>,
    /// Rows naming a topic id the topics table does not hold: count and the first.
    unknown: (u64, Option<String>),
}

#[derive(Debug)]
enum Stored {
    Interior(Vec<u32>),
    Small(Vec<Row>),
    Messages(Box<MessageLeaf>),
    /// A leaf to read again (from the file) once what it needs is known.
    Deferred,
    /// The same, its bytes kept (within [`RAW_BYTES`]).
    Raw(Vec<u8>),
    /// A page that does not read: the byte and why (an error only if a tree reaches it).
    Bad(Box<(u64, String)>),
}

#[derive(Debug, Clone, Copy)]
enum Target {
    Row { page: u32, row: usize },
    Sample { page: u32, sample: usize, id: i64 },
}

/// A record whose overflow pages are being read.
#[derive(Debug)]
struct Assembly {
    target: Target,
    buf: Vec<u8>,
    total: u64,
    at: u64,
}

#[derive(Debug)]
struct Topic {
    index: usize,
    plan: Option<ImuPlan>,
}

/// A tree's leaves in key order, or what stops the walk.
enum Walk {
    Leaves(Vec<u32>, bool),
    /// Pages to read first were queued.
    Queued,
    /// A page is not there yet (only when peeking).
    Incomplete,
}

/// The `.db3` reader.
#[derive(Debug)]
pub(crate) struct Db3 {
    file_size: Option<u64>,
    state: State,
    page_size: usize,
    usable: usize,
    /// The last page read in order (the file's, or the header's count without the size).
    last_page: Option<u32>,
    /// The page the scan is at.
    current: u32,
    pages: HashMap<u32, Stored>,
    /// Pages known to belong to a table other than `messages` (from its interior pages).
    small_members: HashSet<u32>,
    small_bytes: usize,
    tables: Option<Tables>,
    topics: Option<HashMap<i64, Topic>>,
    awaiting: HashMap<u32, Assembly>,
    revisit: BTreeSet<u32>,
    roles: HashMap<u32, Role>,
    revisited: HashSet<u32>,
    /// The last pages met that are no b-tree pages (page 0: a spare buffer).
    recent: std::collections::VecDeque<(u32, Vec<u8>)>,
    /// Kept pages ([`Stored::Raw`]) a tree needs, to read from memory.
    in_memory: Vec<(u32, Role)>,
    raw_bytes: usize,
    /// [`RAW_BYTES`] (less in tests).
    pub(crate) raw_limit: usize,
    /// Pages that are past the end of the file (cut short).
    cut: bool,
    bad: (u64, Option<String>),
    zstd: Option<super::zstd::Decoder>,
    scratch: Vec<u8>,
    zstd_messages: u64,
}

impl Db3 {
    pub(crate) fn new(file_size: Option<u64>) -> Self {
        Db3 {
            file_size,
            state: State::Header,
            page_size: 0,
            usable: 0,
            last_page: None,
            current: 0,
            pages: HashMap::new(),
            small_members: HashSet::from([1]),
            small_bytes: 0,
            tables: None,
            topics: None,
            awaiting: HashMap::new(),
            revisit: BTreeSet::new(),
            roles: HashMap::new(),
            revisited: HashSet::new(),
            recent: Default::default(),
            in_memory: Vec::new(),
            raw_bytes: 0,
            raw_limit: RAW_BYTES,
            cut: false,
            bad: (0, None),
            zstd: None,
            scratch: Vec::new(),
            zstd_messages: 0,
        }
    }

    fn offset(&self, page: u32) -> u64 {
        u64::from(page - 1) * self.page_size as u64
    }

    fn can_seek(&self) -> bool {
        self.file_size.is_some()
    }

    fn start(&mut self, head: &[u8], col: &mut Collector) -> Result<()> {
        let h = sqlite::header(head).map_err(|f| bad(f.at as u64, f.message))?;
        self.page_size = h.page_size;
        self.usable = h.usable;
        let size_pages = self
            .file_size
            .map(|s| u32::try_from(s / h.page_size as u64).unwrap_or(u32::MAX));
        if h.wal {
            col.warnings.push(
                "the database is in WAL mode (rosbag2's 'resilient' storage preset): messages \
                 still in a '-wal' file beside it (a recording not closed cleanly) are not in \
                 this file and were not read"
                    .into(),
            );
        }
        if let (Some(size), Some(pages)) = (self.file_size, size_pages) {
            let whole = u64::from(pages) * h.page_size as u64;
            if let Some(count) = h.pages.filter(|&n| n > pages) {
                self.cut = true;
                col.warnings.push(format!(
                    "the file is cut short: its header counts {count} pages of {} bytes, the \
                     file holds {pages} ({size} bytes); the messages in the pages before the \
                     cut were read",
                    h.page_size
                ));
            } else if size != whole {
                self.cut = true;
                col.warnings.push(format!(
                    "the file is cut short: {size} bytes are not whole pages of {} bytes; the \
                     {} bytes after byte {whole} were not read",
                    h.page_size,
                    size - whole
                ));
            }
        }
        self.last_page = match (size_pages, h.pages) {
            (Some(s), Some(n)) => Some(s.min(n)),
            (s, n) => s.or(n),
        };
        self.state = State::Scan;
        Ok(())
    }

    /// Reads page `p` (`data`: its bytes); `role` when it is read again for a tree.
    fn page(&mut self, p: u32, data: &[u8], col: &mut Collector, role: Option<Role>) {
        if let Some(a) = self.awaiting.remove(&p) {
            self.overflow_page(p, a, data);
            return;
        }
        let base = self.offset(p);
        let header_at = if p == 1 { sqlite::HEADER_LEN } else { 0 };
        let parsed = match sqlite::page(data, header_at, self.usable) {
            Ok(page) => page,
            Err(f) => {
                let message = format!("page {p}: {}", f.message);
                self.pages
                    .insert(p, Stored::Bad(Box::new((base + f.at as u64, message))));
                return;
            }
        };
        match parsed {
            Page::Other => {
                if role.is_none() {
                    self.keep_recent(p, data);
                } else {
                    let message = format!(
                        "page {p} is in a table's b-tree but is no table b-tree page (its type \
                         byte is {:#04x})",
                        data.get(header_at).copied().unwrap_or(0)
                    );
                    self.pages
                        .insert(p, Stored::Bad(Box::new((base + header_at as u64, message))));
                }
            }
            Page::Interior(children) => {
                if self.small_members.contains(&p) {
                    self.small_members.extend(children.iter().copied());
                }
                self.pages.insert(p, Stored::Interior(children));
                self.try_plan(col);
            }
            Page::Leaf(cells) => {
                let asked = role.is_some();
                match role.unwrap_or_else(|| self.classify(p, &cells)) {
                    Role::Small => {
                        if !self.small_leaf(p, &cells, asked) {
                            self.defer(p, data);
                        }
                        self.try_plan(col);
                    }
                    Role::Messages => {
                        if self.topics.is_none() {
                            self.defer(p, data);
                        } else {
                            let (leaf, spilled) = self.message_leaf(p, &cells, col);
                            self.pages.insert(p, Stored::Messages(Box::new(leaf)));
                            // (Once the leaf is in: a record may complete at once.)
                            for (first, a) in spilled {
                                self.await_page(first, a);
                            }
                        }
                    }
                }
            }
        }
    }

    /// Which table a leaf met in order seems to be of: `messages` when every row has its
    /// columns (integer topic_id and timestamp, blob data), else another (whose rows are kept,
    /// within [`SMALL_BYTES`]; so are all leaves before the schema is known).
    fn classify(&self, p: u32, cells: &[Cell]) -> Role {
        let Some(t) = self
            .tables
            .as_ref()
            .filter(|_| !self.small_members.contains(&p))
        else {
            return Role::Small;
        };
        let message_like = |c: &Cell| {
            sqlite::record(c.local, c.payload_len).is_ok_and(|cols| {
                let is = |k: usize, f: fn(&Column) -> bool| cols.get(k).is_some_and(f);
                is(t.topic_id, Column::is_int)
                    && is(t.timestamp, Column::is_int)
                    && is(t.data, Column::is_blob)
            })
        };
        if !cells.is_empty() && cells.iter().all(message_like) {
            Role::Messages
        } else {
            Role::Small
        }
    }

    /// A leaf to read again: kept whole within [`RAW_BYTES`], else read again from the file.
    fn defer(&mut self, p: u32, data: &[u8]) {
        if self.raw_bytes + data.len() <= self.raw_limit {
            self.raw_bytes += data.len();
            self.pages.insert(p, Stored::Raw(data.to_vec()));
        } else {
            self.pages.insert(p, Stored::Deferred);
        }
    }

    /// Keeps the rows of a leaf of a table other than `messages`; `false` when they would
    /// exceed [`SMALL_BYTES`] (unless `must_keep`).
    fn small_leaf(&mut self, p: u32, cells: &[Cell], must_keep: bool) -> bool {
        let bytes: usize = cells
            .iter()
            .map(|c| c.payload_len.min(MAX_ROW) as usize)
            .sum();
        if !must_keep && self.small_bytes.saturating_add(bytes) > SMALL_BYTES {
            return false;
        }
        self.small_bytes = self.small_bytes.saturating_add(bytes);
        let base = self.offset(p);
        let mut rows = Vec::with_capacity(cells.len());
        let mut spilled = Vec::new();
        for (k, c) in cells.iter().enumerate() {
            let at = base + c.at as u64;
            let payload = match c.overflow {
                None => Some(c.local.to_vec()),
                Some(first) if c.payload_len <= MAX_ROW => {
                    let a = Assembly {
                        target: Target::Row { page: p, row: k },
                        buf: c.local.to_vec(),
                        total: c.payload_len,
                        at,
                    };
                    spilled.push((first, a));
                    None
                }
                Some(_) => None,
            };
            rows.push(Row {
                rowid: c.rowid,
                at,
                payload,
            });
        }
        self.pages.insert(p, Stored::Small(rows));
        // (Once the rows are in: a record may complete at once.)
        for (first, a) in spilled {
            self.await_page(first, a);
        }
        true
    }

    /// Follows a record's overflow chain from page `next`: a page the scan has passed is read
    /// from the recent pages kept, else read again; a later one is read when the scan gets there.
    fn await_page(&mut self, mut next: u32, mut a: Assembly) {
        loop {
            let readable = next >= 1 && self.last_page.is_none_or(|last| next <= last);
            if !readable || self.awaiting.contains_key(&next) {
                let why = if readable {
                    format!("its overflow page {next} is claimed by another record")
                } else {
                    format!("its overflow page {next} lies past the end of the file")
                };
                self.fail(&a, &why);
                return;
            }
            if next <= self.current || self.state == State::Revisit {
                if let Some(k) = self.recent.iter().position(|(p, _)| *p == next) {
                    let (p, bytes) = self.recent.remove(k).expect("found");
                    let step = self.append(p, &mut a, &bytes);
                    self.recent.push_front((0, bytes)); // its buffer, to reuse
                    match step {
                        Ok(None) => self.complete(a),
                        Ok(Some(n)) => {
                            next = n;
                            continue;
                        }
                        Err(why) => self.fail(&a, &why),
                    }
                    return;
                }
                self.revisit.insert(next);
            }
            self.awaiting.insert(next, a);
            return;
        }
    }

    /// Adds overflow page `p` to the record: the next page it needs (`None`: it is complete).
    fn append(
        &self,
        p: u32,
        a: &mut Assembly,
        data: &[u8],
    ) -> std::result::Result<Option<u32>, String> {
        let (next, content) = sqlite::overflow(data, self.usable);
        let need = (a.total - a.buf.len() as u64) as usize;
        a.buf.extend_from_slice(&content[..need.min(content.len())]);
        if a.buf.len() as u64 == a.total {
            Ok(None)
        } else if next != p && next != 0 {
            Ok(Some(next))
        } else {
            Err(format!(
                "its overflow pages end at page {p} with {} of its {} bytes",
                a.buf.len(),
                a.total
            ))
        }
    }

    fn overflow_page(&mut self, p: u32, mut a: Assembly, data: &[u8]) {
        match self.append(p, &mut a, data) {
            Ok(None) => self.complete(a),
            Ok(Some(next)) => self.await_page(next, a),
            Err(why) => self.fail(&a, &why),
        }
    }

    /// Keeps a page that is no b-tree page among the last [`RECENT`] (an overflow page may come
    /// before the cell that points to it, as VACUUM lays them out).
    fn keep_recent(&mut self, p: u32, data: &[u8]) {
        let mut buf = if self.recent.len() >= RECENT {
            self.recent.pop_front().map(|(_, b)| b).unwrap_or_default()
        } else {
            Vec::new()
        };
        buf.clear();
        buf.extend_from_slice(data);
        self.recent.push_back((p, buf));
    }

    /// A record whose overflow pages cannot all be read: a message is counted as not decoded
    /// (a row of another table is an error where it is needed).
    fn fail(&mut self, a: &Assembly, why: &str) {
        if let Target::Sample { page, sample, .. } = a.target {
            note_bad(&mut self.bad, a.at, why);
            if let Some(Stored::Messages(leaf)) = self.pages.get_mut(&page) {
                if let Some(s) = leaf.samples.get_mut(sample) {
                    s.pending = false;
                }
            }
        }
    }

    /// A record whose overflow pages are all read.
    fn complete(&mut self, a: Assembly) {
        match a.target {
            Target::Row { page, row } => {
                if let Some(Stored::Small(rows)) = self.pages.get_mut(&page) {
                    if let Some(r) = rows.get_mut(row) {
                        r.payload = Some(a.buf);
                    }
                }
            }
            Target::Sample { page, sample, id } => {
                let tables = self.tables.as_ref();
                let plan = self
                    .topics
                    .as_ref()
                    .and_then(|t| t.get(&id))
                    .and_then(|t| t.plan.as_ref());
                let (Some(t), Some(plan)) = (tables, plan) else {
                    return;
                };
                let data = sqlite::record(&a.buf, a.total)
                    .ok()
                    .and_then(|cols| cols.get(t.data).and_then(|c| c.value(&a.buf)));
                let result = match data {
                    Some(Value::Blob(b)) => decode(
                        plan,
                        b,
                        &mut self.zstd,
                        &mut self.scratch,
                        &mut self.zstd_messages,
                    ),
                    _ => Err("its data column is no blob".into()),
                };
                let v = match result {
                    Ok(v) => Some(v),
                    Err(why) => {
                        note_bad(&mut self.bad, a.at, &why);
                        None
                    }
                };
                if let Some(Stored::Messages(leaf)) = self.pages.get_mut(&page) {
                    if let Some(s) = leaf.samples.get_mut(sample) {
                        s.v = v;
                        s.pending = false;
                    }
                }
            }
        }
    }

    /// A leaf of `messages`, the topics known; and its IMU records that spill onto overflow
    /// pages (their first page), to follow once the leaf is kept.
    fn message_leaf(
        &mut self,
        p: u32,
        cells: &[Cell],
        col: &mut Collector,
    ) -> (MessageLeaf, Vec<(u32, Assembly)>) {
        let base = self.offset(p);
        let mut leaf = MessageLeaf {
            first: cells.first().map_or(0, |c| c.rowid),
            last: cells.last().map_or(0, |c| c.rowid),
            ..MessageLeaf::default()
        };
        let (Some(t), Some(topics)) = (self.tables.as_ref(), self.topics.as_ref()) else {
            return (leaf, Vec::new());
        };
        let mut counts: HashMap<usize, (u64, i64, i64)> = HashMap::new();
        let mut pending = Vec::new();
        for c in cells {
            let at = base + c.at as u64;
            let fields = sqlite::record(c.local, c.payload_len).map(|cols| {
                let get = |k: usize| cols.get(k).and_then(|col| col.value(c.local));
                (
                    get(t.topic_id),
                    get(t.timestamp),
                    get(t.data),
                    cols.get(t.data).copied(),
                )
            });
            let (id, stamp, data, data_col) = match fields {
                Ok((Some(Value::Int(id)), Some(Value::Int(ts)), data, dc)) => (id, ts, data, dc),
                Ok(_) => {
                    note_bad(
                        &mut self.bad,
                        at,
                        "a row of messages whose topic_id or timestamp is no integer",
                    );
                    continue;
                }
                Err(why) => {
                    note_bad(
                        &mut self.bad,
                        at,
                        &format!("a row of messages does not read: {why}"),
                    );
                    continue;
                }
            };
            let Some(topic) = topics.get(&id) else {
                leaf.unknown.0 += 1;
                if leaf.unknown.1.is_none() {
                    leaf.unknown.1 = Some(format!("topic id {id} at byte {at}"));
                }
                continue;
            };
            let decoded = topic.plan.as_ref().filter(|_| col.keeps(topic.index));
            let Some(plan) = decoded else {
                let e = counts.entry(topic.index).or_insert((0, stamp, stamp));
                e.0 += 1;
                e.1 = e.1.min(stamp);
                e.2 = e.2.max(stamp);
                continue;
            };
            let mut sample = Sample {
                topic: topic.index as u32,
                log: stamp,
                stamped: plan.has_stamp,
                v: None,
                pending: false,
            };
            match (data, c.overflow, data_col) {
                (Some(Value::Blob(b)), None, _) => {
                    match decode(
                        plan,
                        b,
                        &mut self.zstd,
                        &mut self.scratch,
                        &mut self.zstd_messages,
                    ) {
                        Ok(v) => sample.v = Some(v),
                        Err(why) => note_bad(&mut self.bad, at, &why),
                    }
                }
                (_, Some(first), Some(dc)) if dc.is_blob() && c.payload_len <= MAX_MESSAGE => {
                    sample.pending = true;
                    pending.push((
                        leaf.samples.len(),
                        first,
                        c.local.to_vec(),
                        c.payload_len,
                        at,
                        id,
                    ));
                }
                (_, Some(_), Some(dc)) if dc.is_blob() => note_bad(
                    &mut self.bad,
                    at,
                    &format!(
                        "a message of {} bytes; at most {MAX_MESSAGE} are read",
                        c.payload_len
                    ),
                ),
                _ => note_bad(&mut self.bad, at, "its data column is no blob"),
            }
            leaf.samples.push(sample);
        }
        leaf.counts = counts
            .into_iter()
            .map(|(t, (n, a, b))| (t, n, a, b))
            .collect();
        leaf.counts.sort_unstable_by_key(|c| c.0);
        let spilled = pending
            .into_iter()
            .map(|(sample, first, buf, total, at, id)| {
                let target = Target::Sample {
                    page: p,
                    sample,
                    id,
                };
                (
                    first,
                    Assembly {
                        target,
                        buf,
                        total,
                        at,
                    },
                )
            })
            .collect();
        (leaf, spilled)
    }

    /// The leaves of the tree at `root` in key order. `queue`: pages it needs that are not
    /// kept are queued to be read again (as `role`); else the walk stops at them. The flag:
    /// pages past the end of a cut file were missed.
    fn walk(&mut self, root: u32, role: Role, queue: bool) -> Result<Walk> {
        let mut leaves = Vec::new();
        let mut stack = vec![root];
        let mut seen = HashSet::new();
        let mut queued = false;
        let mut missed = false;
        while let Some(p) = stack.pop() {
            if !seen.insert(p) {
                return Err(bad(
                    self.offset(p),
                    format!("page {p} is reached twice from the b-tree at page {root}: the tree is damaged"),
                ));
            }
            let past_end = self.last_page.is_some_and(|last| p > last);
            let wrong = match self.pages.get(&p) {
                Some(Stored::Interior(children)) => {
                    stack.extend(children.iter().rev());
                    continue;
                }
                Some(Stored::Small(_)) => role == Role::Messages,
                Some(Stored::Messages(_)) => role == Role::Small,
                Some(Stored::Raw(_)) => {
                    if !queue {
                        return Ok(Walk::Incomplete);
                    }
                    self.in_memory.push((p, role));
                    queued = true;
                    continue;
                }
                Some(Stored::Deferred) | None => true,
                Some(Stored::Bad(b)) => {
                    if !queue {
                        return Ok(Walk::Incomplete);
                    }
                    return Err(bad(b.0, b.1.clone()));
                }
            };
            if !wrong {
                leaves.push(p);
                continue;
            }
            if !queue {
                return Ok(Walk::Incomplete);
            }
            if past_end {
                missed = true;
            } else if !self.can_seek() {
                return Err(bad(
                    self.offset(p),
                    format!(
                        "page {p} of the b-tree at page {root} was not kept while the file was                          read in order, and without the file's size it cannot be read again"
                    ),
                ));
            } else if self.revisited.contains(&p) {
                return Err(bad(
                    self.offset(p),
                    format!("page {p} of the b-tree at page {root} does not read as a table page"),
                ));
            } else {
                self.revisit.insert(p);
                self.roles.insert(p, role);
                queued = true;
            }
        }
        Ok(if queued {
            Walk::Queued
        } else {
            Walk::Leaves(leaves, missed)
        })
    }

    /// The rows of a small table's leaves, in key order.
    fn rows(&self, leaves: &[u32], table: &str) -> Result<Vec<(i64, &[u8])>> {
        let mut out = Vec::new();
        for p in leaves {
            if let Some(Stored::Small(rows)) = self.pages.get(p) {
                for r in rows {
                    let Some(payload) = &r.payload else {
                        return Err(bad(
                            r.at,
                            format!(
                                "a row of table {table} whose overflow pages could not be read"
                            ),
                        ));
                    };
                    out.push((r.rowid, payload.as_slice()));
                }
            }
        }
        Ok(out)
    }

    /// While the file is read in order: the tables, then the topics, as soon as their pages
    /// are all in.
    fn try_plan(&mut self, col: &mut Collector) {
        if self.topics.is_some() {
            return;
        }
        if self.tables.is_none() {
            let Ok(Walk::Leaves(leaves, _)) = self.walk(1, Role::Small, false) else {
                return;
            };
            if let Ok(Some(t)) = self.schema(&leaves) {
                self.small_members.insert(t.topics.root);
                if let Some(d) = &t.definitions {
                    self.small_members.insert(d.root);
                }
                self.tables = Some(t);
            } else {
                return;
            }
        }
        let _ = self.topics_plan(col, false);
    }

    /// The rosbag2 tables from `sqlite_schema` (`Ok(None)`: the schema's rows are incomplete).
    fn schema(&self, leaves: &[u32]) -> Result<Option<Tables>> {
        let mut found: HashMap<String, (u32, String)> = HashMap::new();
        let mut names = Vec::new();
        for (_, payload) in self.rows(leaves, "sqlite_schema")? {
            let Ok(cols) = sqlite::record(payload, payload.len() as u64) else {
                continue;
            };
            let text = |k: usize| match cols.get(k).and_then(|c| c.value(payload)) {
                Some(Value::Text(t)) => String::from_utf8_lossy(t).into_owned(),
                _ => String::new(),
            };
            if text(0) != "table" {
                continue;
            }
            let root = match cols.get(3).and_then(|c| c.value(payload)) {
                Some(Value::Int(r)) => u32::try_from(r).unwrap_or(0),
                _ => 0,
            };
            let name = text(1);
            names.push(name.clone());
            found.insert(name, (root, text(4)));
        }
        let mut table = |name: &'static str| -> Result<Option<Table>> {
            let Some((root, sql)) = found.remove(name) else {
                return Ok(None);
            };
            if root == 0 {
                return Err(bad(
                    0,
                    format!("table {name} has no root page in sqlite_schema"),
                ));
            }
            if sql.to_ascii_uppercase().contains("WITHOUT ROWID") {
                return Err(bad(
                    0,
                    format!("table {name} is WITHOUT ROWID: not rosbag2's schema"),
                ));
            }
            Ok(Some(Table {
                root,
                columns: sqlite::create_columns(&sql),
            }))
        };
        let (Some(topics), Some(messages)) = (table("topics")?, table("messages")?) else {
            return Err(Error::InvalidInput {
                what: "io::log::parse_log",
                message: format!(
                    "an SQLite database without rosbag2's tables topics and messages (its \
                     tables: {}): not a ROS 2 bag",
                    if names.is_empty() {
                        "none".into()
                    } else {
                        names.join(", ")
                    }
                ),
            });
        };
        let definitions = table("message_definitions")?;
        let need = |name: &str| {
            messages.col(name).ok_or_else(|| {
                bad(
                    0,
                    format!(
                        "table messages has no column {name} (its columns: {})",
                        messages.columns.join(", ")
                    ),
                )
            })
        };
        let (topic_id, timestamp, data) = (need("topic_id")?, need("timestamp")?, need("data")?);
        for name in ["name", "type"] {
            if topics.col(name).is_none() {
                return Err(bad(
                    0,
                    format!(
                        "table topics has no column {name} (its columns: {})",
                        topics.columns.join(", ")
                    ),
                ));
            }
        }
        Ok(Some(Tables {
            topics,
            messages,
            definitions,
            topic_id,
            timestamp,
            data,
        }))
    }

    /// The topics and how to decode their messages, once the topics (and definitions) tables
    /// are read: registers the topics. `queue`: pages missing are queued (else `Ok(false)`).
    fn topics_plan(&mut self, col: &mut Collector, queue: bool) -> Result<bool> {
        let Some(t) = self.tables.as_ref() else {
            return Ok(false);
        };
        let (topics_root, defs_root) = (t.topics.root, t.definitions.as_ref().map(|d| d.root));
        let leaves = match self.walk(topics_root, Role::Small, queue)? {
            Walk::Leaves(l, missed) => {
                if missed {
                    return Err(bad(
                        self.offset(topics_root),
                        "the file is cut before the pages of its topics table".into(),
                    ));
                }
                l
            }
            _ => return Ok(false),
        };
        let def_leaves = match defs_root {
            None => Vec::new(),
            Some(root) => match self.walk(root, Role::Small, queue)? {
                Walk::Leaves(l, _) => l,
                _ => return Ok(false),
            },
        };
        let t = self.tables.as_ref().expect("tables");
        let mut defs: HashMap<String, (String, String)> = HashMap::new();
        if let Some(d) = &t.definitions {
            let (ty, enc, text) = (
                d.col("topic_type"),
                d.col("encoding"),
                d.col("encoded_message_definition"),
            );
            for (_, payload) in self.rows(&def_leaves, "message_definitions")? {
                let Ok(cols) = sqlite::record(payload, payload.len() as u64) else {
                    continue;
                };
                let get = |k: Option<usize>| text_of(&cols, k, payload);
                defs.insert(get(ty), (get(enc), get(text)));
            }
        }
        let (id_col, name, ty, ser) = (
            t.topics.col("id"),
            t.topics.col("name"),
            t.topics.col("type"),
            t.topics.col("serialization_format"),
        );
        let stores_definitions = t.definitions.is_some();
        let mut plan = HashMap::new();
        for (rowid, payload) in self.rows(&leaves, "topics")? {
            let Ok(cols) = sqlite::record(payload, payload.len() as u64) else {
                continue;
            };
            let id = match id_col
                .and_then(|k| cols.get(k))
                .and_then(|c| c.value(payload))
            {
                Some(Value::Int(v)) => v,
                _ => rowid,
            };
            let (topic_name, type_name) =
                (text_of(&cols, name, payload), text_of(&cols, ty, payload));
            let format = match ser {
                Some(_) => text_of(&cols, ser, payload),
                None => "cdr".into(),
            };
            let mut caution = None;
            let imu_plan = (normalize_type(&type_name) == "sensor_msgs/Imu").then(|| {
                if format != "cdr" {
                    return Err(format!(
                        "serialization format {format:?} is not read (cdr is)"
                    ));
                }
                match defs.get(&type_name) {
                    Some((enc, text)) if enc == "ros2msg" && !text.trim().is_empty() => {
                        ImuPlan::new(&type_name, text, Encoding::Cdr)
                    }
                    other => {
                        let why = match other {
                            Some((enc, _)) if enc != "ros2msg" => format!(
                                "the bag stores its definition of {type_name} as {enc:?}, which \
                                 is not read"
                            ),
                            _ if stores_definitions => {
                                format!("the bag stores no definition of {type_name}")
                            }
                            _ => "the bag stores no message definitions (ROS 2 Humble and \
                                  earlier do not)"
                                .to_owned(),
                        };
                        caution = Some(format!(
                            "{why}: {topic_name} was read with the standard ROS 2 layout of \
                             sensor_msgs/msg/Imu (header.stamp, frame_id, orientation, \
                             angular_velocity, linear_acceleration and their covariances, CDR)"
                        ));
                        ImuPlan::new("sensor_msgs/msg/Imu", ROS2_IMU_DEFINITION, Encoding::Cdr)
                    }
                }
            });
            let imu = imu_plan
                .as_ref()
                .map(|p| p.as_ref().map(|_| Columns::Both).map_err(Clone::clone));
            let index = col.topic(&topic_name, &type_name, imu);
            if let Some(c) = caution {
                col.caution(index, c);
            }
            plan.insert(
                id,
                Topic {
                    index,
                    plan: imu_plan.and_then(|p| p.ok()),
                },
            );
        }
        self.topics = Some(plan);
        Ok(true)
    }

    /// After the scan: reads again what the trees need, then hands the messages' leaves, in
    /// key order, to the collector.
    fn resolve(&mut self, col: &mut Collector) -> Result<Step> {
        loop {
            if !self.in_memory.is_empty() {
                for (p, role) in std::mem::take(&mut self.in_memory) {
                    if let Some(Stored::Raw(bytes)) = self.pages.remove(&p) {
                        self.raw_bytes -= bytes.len();
                        self.revisited.insert(p);
                        self.page(p, &bytes, col, Some(role));
                    }
                }
                continue;
            }
            if let Some(p) = self.revisit.pop_first() {
                if self.can_seek() && self.last_page.is_none_or(|last| p <= last) {
                    self.revisited.insert(p);
                    self.state = State::Revisit;
                    return Ok(Step::Seek(self.offset(p)));
                }
                continue;
            }
            if self.tables.is_none() {
                let leaves = match self.walk(1, Role::Small, true)? {
                    Walk::Leaves(l, _) => l,
                    _ => continue,
                };
                match self.schema(&leaves)? {
                    Some(t) => self.tables = Some(t),
                    None => return Err(bad(0, "the database schema does not read".into())),
                }
            }
            if self.topics.is_none() && !self.topics_plan(col, true)? {
                if self.revisit.is_empty() && self.in_memory.is_empty() {
                    return Err(bad(0, "the topics table does not read".into()));
                }
                continue;
            }
            let root = self.tables.as_ref().map_or(0, |t| t.messages.root);
            let (leaves, missed) = match self.walk(root, Role::Messages, true)? {
                Walk::Leaves(l, m) => (l, m),
                _ => continue,
            };
            self.assemble(leaves, missed, col);
            return Ok(Step::Done);
        }
    }

    fn assemble(&mut self, mut leaves: Vec<u32>, missed: bool, col: &mut Collector) {
        // Records whose overflow pages never came.
        for (_, a) in std::mem::take(&mut self.awaiting) {
            self.fail(&a, "its overflow pages are missing");
        }
        if missed {
            // Leaves after the last one reached, that the tree no longer reaches.
            let reached: HashSet<u32> = leaves.iter().copied().collect();
            let mut last = leaves
                .iter()
                .filter_map(|p| match self.pages.get(p) {
                    Some(Stored::Messages(l)) => Some(l.last),
                    _ => None,
                })
                .max()
                .unwrap_or(i64::MIN);
            let mut extra: Vec<(i64, i64, u32)> = self
                .pages
                .iter()
                .filter_map(|(p, s)| match s {
                    Stored::Messages(l) if !reached.contains(p) && l.first > last => {
                        Some((l.first, l.last, *p))
                    }
                    _ => None,
                })
                .collect();
            extra.sort_unstable();
            let mut added = 0;
            for (first, end, p) in extra {
                if first > last {
                    leaves.push(p);
                    last = end;
                    added += 1;
                }
            }
            col.warnings.push(format!(
                "pages of the messages table lie past the end of the file (it is cut short): \
                 the messages read before the cut were kept ({added} of their pages found by \
                 their row ids, the tree's pages that pointed to them being lost)"
            ));
        }
        // The columns allocated once, to the samples the leaves hold.
        let mut per_topic: HashMap<u32, usize> = HashMap::new();
        for p in &leaves {
            if let Some(Stored::Messages(leaf)) = self.pages.get(p) {
                for s in &leaf.samples {
                    *per_topic.entry(s.topic).or_default() += usize::from(s.v.is_some());
                }
            }
        }
        for (topic, n) in per_topic.into_iter().filter(|&(_, n)| n > 0) {
            col.reserve(topic as usize, n);
        }
        // Whether each IMU topic's definition has the covariances (their element 0 at −1 flags
        // a sensor as not provided, as in the other formats).
        let has_variance: HashMap<usize, [bool; 2]> = self
            .topics
            .iter()
            .flat_map(|topics| topics.values())
            .filter_map(|t| t.plan.as_ref().map(|plan| (t.index, plan.has_variance)))
            .collect();
        let mut unknown = (0u64, None);
        for p in leaves {
            let Some(Stored::Messages(leaf)) = self.pages.remove(&p) else {
                continue;
            };
            for &(topic, n, lo, hi) in &leaf.counts {
                col.message(topic, hi);
                for _ in 1..n {
                    col.message(topic, lo);
                }
            }
            for s in &leaf.samples {
                if s.pending {
                    // (Never left so: every record completes or fails; counted, not lost.)
                    let at = self.offset(p);
                    note_bad(&mut self.bad, at, "its overflow pages were not read");
                }
                let topic = s.topic as usize;
                col.message(topic, s.log);
                if let Some(v) = &s.v {
                    let has = has_variance.get(&topic).copied().unwrap_or([false; 2]);
                    col.sample_imu(topic, s.stamped.then_some(v.stamp), s.log, v, has);
                }
            }
            unknown.0 += leaf.unknown.0;
            if unknown.1.is_none() {
                unknown.1 = leaf.unknown.1;
            }
        }
        if let (n, Some(first)) = unknown {
            col.warnings.push(format!(
                "{n} messages name a topic id the topics table does not hold (the first: \
                 {first}); they were skipped"
            ));
        }
        if self.zstd_messages > 0 {
            col.warnings.push(format!(
                "{} messages were compressed one by one with zstd (compression_mode MESSAGE) \
                 and were decompressed",
                self.zstd_messages
            ));
        }
        self.pages.clear();
    }
}

fn text_of(cols: &[Column], k: Option<usize>, payload: &[u8]) -> String {
    match k.and_then(|k| cols.get(k)).and_then(|c| c.value(payload)) {
        Some(Value::Text(t)) => String::from_utf8_lossy(t).into_owned(),
        _ => String::new(),
    }
}

fn note_bad(bad: &mut (u64, Option<String>), at: u64, why: &str) {
    bad.0 += 1;
    if bad.1.is_none() {
        bad.1 = Some(format!("byte {at}: {why}"));
    }
}

/// Decodes one IMU message (decompressed first when it is a zstd frame).
fn decode(
    plan: &ImuPlan,
    data: &[u8],
    zstd: &mut Option<super::zstd::Decoder>,
    scratch: &mut Vec<u8>,
    zstd_messages: &mut u64,
) -> std::result::Result<ImuValues, String> {
    if !data.starts_with(&ZSTD_MAGIC) {
        return plan.decode(data);
    }
    let decoder = zstd.get_or_insert_with(Default::default);
    decoder
        .decode(data, scratch, MAX_MESSAGE as usize, data.len() * 4)
        .map_err(|e| format!("a zstd-compressed message does not decompress: {e}"))?;
    *zstd_messages += 1;
    plan.decode(scratch)
}

impl Format for Db3 {
    fn step(&mut self, data: &[u8], at: u64, col: &mut Collector) -> Result<Step> {
        if self.state == State::Header {
            if data.len() < sqlite::HEADER_LEN {
                return Ok(Step::NeedMore);
            }
            self.start(data, col)?;
            if !col.scans() {
                return Ok(Step::Done); // read by share 0 alone
            }
        }
        let p = u32::try_from(at / self.page_size as u64 + 1).unwrap_or(u32::MAX);
        match self.state {
            State::Scan => {
                if self.last_page.is_some_and(|last| p > last) {
                    return self.resolve(col);
                }
                if data.len() < self.page_size {
                    return Ok(Step::NeedMore);
                }
                self.current = p;
                self.page(p, &data[..self.page_size], col, None);
                Ok(Step::Consumed(self.page_size))
            }
            _ => {
                if data.len() < self.page_size {
                    return Ok(Step::NeedMore);
                }
                let role = self.roles.remove(&p);
                self.page(p, &data[..self.page_size], col, role.or(Some(Role::Small)));
                self.resolve(col)
            }
        }
    }

    fn skipped(&mut self) -> Option<&mut (u64, Option<String>)> {
        Some(&mut self.bad)
    }

    fn end(&mut self, left: &[u8], at: u64, col: &mut Collector) -> Result<()> {
        if self.state == State::Header {
            return Err(bad(
                at,
                format!(
                    "the file ends inside the SQLite database header ({} of its 100 bytes)",
                    left.len()
                ),
            ));
        }
        if self.state == State::Scan && !left.is_empty() {
            self.cut = true;
            col.warnings.push(format!(
                "the file ends inside a page at byte {at} ({} of its {} bytes): it is cut short, \
                 the pages before it were read",
                left.len(),
                self.page_size
            ));
        }
        if self.state == State::Scan {
            self.last_page = Some(u32::try_from(at / self.page_size as u64).unwrap_or(u32::MAX));
        }
        // No page can be read again now: what the trees reach of what was read.
        self.file_size = None;
        self.revisit.clear();
        self.resolve(col)?;
        self.close(col);
        Ok(())
    }
}
