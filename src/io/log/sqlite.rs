//! The SQLite 3 database file format, read-only (sqlite.org/fileformat2.html): the 100-byte
//! database header, table b-tree pages (interior 0x05, leaf 0x0D), their cells, varints, the
//! record format and overflow pages. Index b-trees are not read (their pages are told apart by
//! their type byte and left alone).
//!
//! Everything here works on one page at a time and names the byte (within the page) where a
//! check failed: the caller ([`super::db3`]) adds the page's file offset.

/// The first 16 bytes of every SQLite 3 database.
pub(crate) const MAGIC: &[u8] = b"SQLite format 3\0";
/// The database header, at the front of page 1.
pub(crate) const HEADER_LEN: usize = 100;
/// Columns of a record beyond this are refused (SQLite's own default limit is 2000).
const MAX_COLUMNS: u64 = 2000;

/// A failed check at byte `at` of the page (or of the header).
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Fault {
    pub at: usize,
    pub message: String,
}

fn fault(at: usize, message: impl Into<String>) -> Fault {
    Fault {
        at,
        message: message.into(),
    }
}

fn be16(b: &[u8], at: usize) -> Option<u16> {
    let s = b.get(at..at.checked_add(2)?)?;
    Some(u16::from_be_bytes([s[0], s[1]]))
}

pub(crate) fn be32(b: &[u8], at: usize) -> Option<u32> {
    let s = b.get(at..at.checked_add(4)?)?;
    Some(u32::from_be_bytes([s[0], s[1], s[2], s[3]]))
}

/// What the database header says.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct DbHeader {
    /// Bytes per page: a power of two from 512 to 65536 (stored as 1).
    pub page_size: usize,
    /// The bytes of each page that hold content: the page size less the reserved bytes.
    pub usable: usize,
    /// The file is in write-ahead-log mode (read or write version 2).
    pub wal: bool,
    /// The database's size in pages, when the header's count is valid (its change counter
    /// matches "version-valid-for", as SQLite 3.7.0 and later write it).
    pub pages: Option<u32>,
}

/// Reads the 100-byte database header.
///
/// # Errors
/// Where the header says the file is no database this reader can read: not the magic, a page
/// size that is not a power of two, a newer read version, payload fractions other than 64, 32,
/// 32, a text encoding other than UTF-8.
pub(crate) fn header(h: &[u8]) -> Result<DbHeader, Fault> {
    if h.len() < HEADER_LEN {
        return Err(fault(h.len(), "the database header is cut (100 bytes)"));
    }
    if !h.starts_with(MAGIC) {
        return Err(fault(
            0,
            "not an SQLite 3 database (no \"SQLite format 3\" magic)",
        ));
    }
    let raw = be16(h, 16).unwrap_or(0);
    let page_size = if raw == 1 { 65536 } else { usize::from(raw) };
    if !(512..=65536).contains(&page_size) || !page_size.is_power_of_two() {
        return Err(fault(
            16,
            format!("page size {raw}: not a power of two from 512 to 32768 (or 1 for 65536)"),
        ));
    }
    let (write, read) = (h[18], h[19]);
    if !(1..=2).contains(&read) || !(1..=2).contains(&write) {
        return Err(fault(
            18,
            format!(
                "file format versions {write} (write) and {read} (read): only 1 (rollback \
                 journal) and 2 (WAL) are known"
            ),
        ));
    }
    let reserved = usize::from(h[20]);
    let usable = page_size - reserved;
    if usable < 480 {
        return Err(fault(
            20,
            format!("{reserved} reserved bytes per page of {page_size}: fewer than 480 usable"),
        ));
    }
    if h[21..24] != [64, 32, 32] {
        return Err(fault(
            21,
            format!(
                "payload fractions {}, {}, {} (every SQLite 3 file has 64, 32, 32)",
                h[21], h[22], h[23]
            ),
        ));
    }
    let schema_format = be32(h, 44).unwrap_or(0);
    if schema_format > 4 {
        return Err(fault(
            44,
            format!("schema format {schema_format}: 1 to 4 are known"),
        ));
    }
    match be32(h, 56).unwrap_or(0) {
        0 | 1 => {}
        e @ (2 | 3) => {
            return Err(fault(
                56,
                format!(
                    "text encoding UTF-16{}: only UTF-8 databases are read (rosbag2 writes UTF-8)",
                    if e == 2 { "le" } else { "be" }
                ),
            ))
        }
        e => return Err(fault(56, format!("text encoding {e}: 1 to 3 are known"))),
    }
    let counter = be32(h, 24).unwrap_or(0);
    let pages = be32(h, 28).unwrap_or(0);
    let valid_for = be32(h, 92).unwrap_or(0);
    Ok(DbHeader {
        page_size,
        usable,
        wal: read == 2 || write == 2,
        pages: (pages > 0 && counter == valid_for).then_some(pages),
    })
}

/// A varint (1 to 9 bytes, big-endian, 7 bits a byte, all 8 of the ninth): the value and its
/// length; `None` when `b` ends inside it.
#[inline]
pub(crate) fn varint(b: &[u8]) -> Option<(u64, usize)> {
    let mut v = 0u64;
    for i in 0..9 {
        let byte = *b.get(i)?;
        if i == 8 {
            return Some(((v << 8) | u64::from(byte), 9));
        }
        v = (v << 7) | u64::from(byte & 0x7F);
        if byte & 0x80 == 0 {
            return Some((v, i + 1));
        }
    }
    None
}

/// One cell of a table leaf page: a row.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Cell<'a> {
    /// Byte of the page where the cell starts.
    pub at: usize,
    pub rowid: i64,
    /// The record's full size.
    pub payload_len: u64,
    /// The part of the record on this page.
    pub local: &'a [u8],
    /// The first overflow page, when the record does not fit.
    pub overflow: Option<u32>,
}

/// A page as a table b-tree page.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum Page<'a> {
    /// Child pages in key order, the right-most last.
    Interior(Vec<u32>),
    /// Rows in key order.
    Leaf(Vec<Cell<'a>>),
    /// An index b-tree page, or no b-tree page (an overflow, freelist or pointer-map page).
    Other,
}

/// How much of a record of `p` bytes a table leaf page keeps, for `usable` bytes per page.
pub(crate) fn local_size(p: u64, usable: usize) -> u64 {
    let u = usable as u64;
    let x = u - 35;
    if p <= x {
        return p;
    }
    let m = ((u - 12) * 32 / 255) - 23;
    let k = m + (p - m) % (u - 4);
    if k <= x {
        k
    } else {
        m
    }
}

/// Reads `data`, one whole page, as a table b-tree page whose header is at `header_at` (100 on
/// page 1, else 0); `usable`: the bytes of the page that hold content.
///
/// # Errors
/// A cell count, cell pointer or cell that runs past the page, a zero child page number.
pub(crate) fn page(data: &[u8], header_at: usize, usable: usize) -> Result<Page<'_>, Fault> {
    let usable = usable.min(data.len());
    let Some(&kind) = data.get(header_at) else {
        return Err(fault(header_at, "the page is cut before its header"));
    };
    let interior = match kind {
        0x05 => true,
        0x0D => false,
        _ => return Ok(Page::Other),
    };
    let head = if interior { 12 } else { 8 };
    let cells = usize::from(be16(data, header_at + 3).unwrap_or(0));
    let pointers = header_at + head;
    if pointers + 2 * cells > usable {
        return Err(fault(
            header_at + 3,
            format!("{cells} cells: their pointers run past the page's {usable} usable bytes"),
        ));
    }
    let first_content = pointers + 2 * cells;
    let cell_at = |k: usize| -> Result<usize, Fault> {
        let at = usize::from(be16(data, pointers + 2 * k).unwrap_or(0));
        if at < first_content || at >= usable {
            return Err(fault(
                pointers + 2 * k,
                format!(
                    "cell {k} points to byte {at}, outside the cell area (bytes {first_content} \
                     to {usable})"
                ),
            ));
        }
        Ok(at)
    };
    if interior {
        let mut children = Vec::with_capacity(cells + 1);
        for k in 0..cells {
            let at = cell_at(k)?;
            let child = be32(&data[..usable], at)
                .ok_or_else(|| fault(at, "an interior cell cut at the page's end"))?;
            if child == 0 {
                return Err(fault(at, "an interior cell points to page 0"));
            }
            children.push(child);
        }
        let right = be32(data, header_at + 8).unwrap_or(0);
        if right == 0 {
            return Err(fault(header_at + 8, "the right-most child is page 0"));
        }
        children.push(right);
        return Ok(Page::Interior(children));
    }
    let mut out = Vec::with_capacity(cells);
    for k in 0..cells {
        let at = cell_at(k)?;
        let area = &data[at..usable];
        let (payload_len, a) =
            varint(area).ok_or_else(|| fault(at, "a cell's payload size runs past the page"))?;
        let (rowid, b) = varint(&area[a..])
            .ok_or_else(|| fault(at + a, "a cell's row id runs past the page"))?;
        let start = a + b;
        let local = local_size(payload_len, usable);
        let spills = local < payload_len;
        let need = start as u64 + local + if spills { 4 } else { 0 };
        if need > area.len() as u64 {
            return Err(fault(
                at,
                format!(
                    "a cell of {payload_len} bytes ({local} on the page) runs past the page by {} \
                     bytes",
                    need - area.len() as u64
                ),
            ));
        }
        let end = start + local as usize;
        let overflow = if spills {
            let next = be32(area, end).unwrap_or(0);
            if next == 0 {
                return Err(fault(at + end, "a cell's first overflow page is page 0"));
            }
            Some(next)
        } else {
            None
        };
        out.push(Cell {
            at,
            rowid: rowid as i64,
            payload_len,
            local: &area[start..end],
            overflow,
        });
    }
    Ok(Page::Leaf(out))
}

/// An overflow page: the next overflow page (0 at the chain's end) and its content.
pub(crate) fn overflow(data: &[u8], usable: usize) -> (u32, &[u8]) {
    let usable = usable.min(data.len());
    (
        be32(data, 0).unwrap_or(0),
        data.get(4..usable).unwrap_or_default(),
    )
}

/// One column of a record: its serial type and where its value lies in the payload.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Column {
    pub serial: u64,
    pub start: u64,
    pub len: u64,
}

/// A column's value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Value<'a> {
    Null,
    Int(i64),
    Real(f64),
    Text(&'a [u8]),
    Blob(&'a [u8]),
}

impl Column {
    /// Whether it holds an integer (serial types 1 to 6, 8, 9).
    pub(crate) fn is_int(&self) -> bool {
        matches!(self.serial, 1..=6 | 8 | 9)
    }

    /// Whether it holds a blob (even serial types from 12).
    pub(crate) fn is_blob(&self) -> bool {
        self.serial >= 12 && self.serial % 2 == 0
    }

    /// Its value, from `payload` (the record's bytes from its start); `None` when the value
    /// lies past what `payload` holds (on overflow pages).
    pub(crate) fn value<'a>(&self, payload: &'a [u8]) -> Option<Value<'a>> {
        let start = usize::try_from(self.start).ok()?;
        let end = start.checked_add(usize::try_from(self.len).ok()?)?;
        let b = payload.get(start..end)?;
        Some(match self.serial {
            0 => Value::Null,
            1..=6 => {
                let mut v: i64 = if b[0] & 0x80 != 0 { -1 } else { 0 };
                for &byte in b {
                    v = (v << 8) | i64::from(byte);
                }
                Value::Int(v)
            }
            7 => Value::Real(f64::from_be_bytes(b.try_into().ok()?)),
            8 => Value::Int(0),
            9 => Value::Int(1),
            s if s % 2 == 0 => Value::Blob(b),
            _ => Value::Text(b),
        })
    }
}

/// The columns of a record whose first bytes are `payload` and whole size `total`.
///
/// # Errors
/// A record header that runs past `payload` or the record, a reserved serial type (10, 11),
/// values that run past the record.
pub(crate) fn record(payload: &[u8], total: u64) -> Result<Vec<Column>, String> {
    let (head_len, mut pos) =
        varint(payload).ok_or("the record's header size runs past its bytes")?;
    if head_len > total || head_len as usize > payload.len() {
        return Err(format!(
            "a record header of {head_len} bytes in a record of {total} ({} on its page)",
            payload.len()
        ));
    }
    let head_len = head_len as usize;
    let mut columns = Vec::new();
    let mut start = head_len as u64;
    while pos < head_len {
        let (serial, n) =
            varint(&payload[pos..head_len]).ok_or("a serial type runs past the record header")?;
        pos += n;
        let len = match serial {
            0 | 8 | 9 => 0,
            1..=4 => serial,
            5 => 6,
            6 | 7 => 8,
            10 | 11 => return Err(format!("reserved serial type {serial}")),
            s => (s - 12) / 2,
        };
        columns.push(Column { serial, start, len });
        start = start.saturating_add(len);
        if columns.len() as u64 > MAX_COLUMNS {
            return Err(format!("more than {MAX_COLUMNS} columns"));
        }
    }
    if start > total {
        return Err(format!(
            "its values take {start} bytes, the record has {total}"
        ));
    }
    Ok(columns)
}

/// The column names of a `CREATE TABLE` statement, lowercased, in order (table constraints
/// such as `PRIMARY KEY (…)` left out).
pub(crate) fn create_columns(sql: &str) -> Vec<String> {
    let Some(open) = sql.find('(') else {
        return Vec::new();
    };
    let body = &sql[open + 1..];
    let mut items = Vec::new();
    let (mut depth, mut from) = (0i32, 0usize);
    for (i, ch) in body.char_indices() {
        match ch {
            '(' => depth += 1,
            ')' if depth == 0 => {
                items.push(&body[from..i]);
                break;
            }
            ')' => depth -= 1,
            ',' if depth == 0 => {
                items.push(&body[from..i]);
                from = i + 1;
            }
            _ => {}
        }
    }
    items
        .into_iter()
        .filter_map(|item| {
            let word = item.split_whitespace().next()?;
            let name = word.trim_matches(|c| matches!(c, '"' | '`' | '[' | ']' | '\''));
            let lower = name.to_ascii_lowercase();
            let constraint = matches!(
                lower.as_str(),
                "primary" | "unique" | "check" | "foreign" | "constraint"
            );
            (!constraint && !name.is_empty()).then_some(lower)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn varints_of_one_to_nine_bytes() {
        assert_eq!(varint(&[0x05]), Some((5, 1)));
        assert_eq!(varint(&[0x81, 0x00]), Some((128, 2)));
        assert_eq!(varint(&[0xFF; 9]), Some((u64::MAX, 9)));
        assert_eq!(varint(&[0x81]), None);
    }

    #[test]
    fn local_sizes_follow_the_spec() {
        // 4096-byte pages: up to 4061 bytes stay; past that M = 489 plus the remainder.
        assert_eq!(local_size(4061, 4096), 4061);
        // K = M + (P − M) mod (U − 4): 4062 gives 4062 > X, so M; 10 000 gives 1816.
        assert_eq!(local_size(4062, 4096), 489);
        assert_eq!(local_size(10_000, 4096), 1816);
    }

    #[test]
    fn records_give_their_values() {
        // Header: size 5, NULL, i8, f64, text of 2.
        let mut r = vec![5u8, 0, 1, 7, 13 + 4];
        r.push(0xFE); // -2
        r.extend(1.5f64.to_be_bytes());
        r.extend(b"ab");
        let cols = record(&r, r.len() as u64).unwrap();
        let v: Vec<_> = cols.iter().map(|c| c.value(&r).unwrap()).collect();
        assert_eq!(
            v,
            [
                Value::Null,
                Value::Int(-2),
                Value::Real(1.5),
                Value::Text(b"ab")
            ]
        );
        assert!(record(&r, 3).is_err());
        assert!(record(&[2, 10], 2).is_err());
    }

    #[test]
    fn create_statements_give_column_names() {
        let sql = "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, \
                   \"timestamp\" INTEGER NOT NULL, data BLOB NOT NULL, CHECK (id > 0))";
        assert_eq!(create_columns(sql), ["id", "topic_id", "timestamp", "data"]);
    }
}
