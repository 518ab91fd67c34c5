//! Streaming CSV reader for numeric gyro records.
//!
//! Bytes arrive in chunks of any size ([`CsvParser::push`]) and the table comes out at
//! [`CsvParser::finish`]; [`parse_csv`] does both for a whole buffer. The result is the same for
//! every way of cutting the input into chunks.
//!
//! What it reads:
//! - delimiters `,` `;` tab (tokenised by `csv-core`: quoted fields, `""` escapes, CRLF) or runs
//!   of whitespace (space- or tab-aligned logger output; no quoting in that mode), detected from
//!   the first content line: tab, then `;`, then `,`, then whitespace;
//! - a header, detected when the first row has a cell that is not a number; names are kept
//!   verbatim (trimmed), headerless files get `col1`, `col2`, …;
//! - `#` comment lines, blank lines, a UTF-8 BOM, one trailing delimiter at the end of a line;
//! - cells parsed as correctly rounded f64; a cell that is not a finite number is an error naming
//!   its line, column and text, or with [`BadRows::Skip`] its row is skipped and counted; under
//!   a header, a column that is text from the first data row (ROS's `field.header.frame_id`)
//!   is left out of the table with a warning;
//! - `;`-separated files with decimal commas and points both, and headerless `,` files whose
//!   rows are an integer and a digit group (`12,5`, `1,25E-3`), are refused, naming where.
//!
//! Two paths read the same language: lines of plain unquoted numbers go through a fused
//! tokenise-and-parse loop ([`fast`]), everything else through csv-core; the general path is the
//! reference, and the two are property-tested against each other.
//!
//! A time column (by default one named `t`, `time`, `timestamp`, `seconds`, … with an optional
//! unit such as `time [s]`) gives `sample_rate` = 1 / mean step when it increases without gaps;
//! irregular steps, gaps (a step over 1.5 × the median) and non-increasing time are reported in
//! `warnings` with their data-row numbers (1-based, header not counted).
//!
//! The time unit comes from the name (`time [ms]`, `t_us`, `timestamp [ns]`, `time [min]`,
//! ROS's `%time` in ns), else from the first value when it is a date from 2000 to 2100 counted
//! since 1970 in ms, µs or ns, else it is assumed to be seconds (below 1e11) or unknown (a name's
//! unit that is no time unit, or a larger first value: no unit, no rate); `time_unit_source`
//! and one warning state where it came from, with the mean step.
//!
//! Stamps in ms, µs or ns. A time column chosen by name (the default names, or
//! [`TimeColumn::Named`]) in ms, µs or ns is given as **seconds from its first stamp**, and
//! `time_start` (`timeStart` in JS) holds that first stamp, in `time_unit`, as a decimal string:
//! ns since 1970 are about 1.7e18, beyond 2^53, where an f64 steps by 256 ns, so the absolute
//! stamps cannot be f64s without loss, while the offsets (up to 2^53 ns, 104 days) can. While
//! every stamp is an integer (sign and digits, within `i64`: ns since 1970 fit until 2262) each
//! is also read as an `i64`, beside its f64 value; then each value is (stamp − first) / 10^k
//! with the difference taken in integers (correctly rounded, within 2^53 units of the first
//! stamp), and the mean step, the rate (10^k / mean step: exactly 200 for a 5 000 000 ns step)
//! and the gap, irregular-step and out-of-order warnings all come from the exact integer
//! differences. From the first stamp that is not an integer (`1.5e18`, `12.5`) on, the rows
//! come from their f64 values less the first one. A warning says which of the two it was.
//! Chunked parsing ([`CsvParser`], drained or not) gives the same values as a whole parse. A
//! column in seconds, and one found by [`TimeColumn::FirstIncreasing`], is kept as written.
//!
//! Every column's role (gyro, accelerometer, time, other), axis and unit, and the file's layout
//! (EuRoC/ASL, Kalibr, Sensor Logger, phyphox), are read from the header (module `imu`); with `;`
//! between fields a decimal comma (`0,5`) is read as a decimal mark.

mod fast;
mod imu;

use std::ops::Range;

use serde::Deserialize;

use crate::error::{Error, Result};
use crate::io::columns::ColumnInfo;
use fast::Separator;
pub use imu::Layout;

/// How fields are separated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Delimiter {
    /// One byte: `,`, `;`, tab, or any other ASCII byte.
    Byte(u8),
    /// One or more spaces or tabs; quoting is not recognised in this mode.
    Whitespace,
}

impl Delimiter {
    /// Reads a delimiter as a user writes it: `","`, `";"`, `"\t"` or `"tab"`, `"whitespace"`
    /// (or `" "`), or any other single ASCII character.
    ///
    /// # Errors
    /// [`Error::InvalidOption`] for anything else.
    pub fn from_name(name: &str) -> Result<Self> {
        match name {
            "\t" | "tab" => Ok(Delimiter::Byte(b'\t')),
            " " | "whitespace" => Ok(Delimiter::Whitespace),
            s if s.len() == 1 && s.is_ascii() && splits_numbers(s.as_bytes()[0]) => {
                Err(Error::InvalidOption {
                    name: "delimiter".into(),
                    message: format!(
                        "{name:?} occurs inside numbers (digits, '.', '-', '+', 'e', 'E') and \
                         would split them; use ',', ';', \"tab\" or \"whitespace\""
                    ),
                })
            }
            s if s.len() == 1 && s.is_ascii() && !matches!(s, "\"" | "\n" | "\r") => {
                Ok(Delimiter::Byte(s.as_bytes()[0]))
            }
            _ => Err(Error::InvalidOption {
                name: "delimiter".into(),
                message: format!(
                    "expected one ASCII character, \"tab\" or \"whitespace\", found {name:?}"
                ),
            }),
        }
    }
}

impl<'de> Deserialize<'de> for Delimiter {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        let name = String::deserialize(d)?;
        Delimiter::from_name(&name).map_err(|e| serde::de::Error::custom(e.detail()))
    }
}

/// What to do with a data row that has a bad cell or the wrong number of fields: `'error'` or
/// `'skip'`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BadRows {
    /// Stop with an error naming the line, column and text (the default).
    #[default]
    Error,
    /// Skip the row; `warnings` says how many and where.
    Skip,
}

/// Which column is time: a column name, `'first-increasing'`, or `false` (none); by default the
/// first column named like time.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum TimeColumn {
    /// The first column named like time (the default).
    #[default]
    ByName,
    /// The column with this name.
    Named(String),
    /// The first column whose values strictly increase.
    FirstIncreasing,
    /// None.
    Off,
}

/// What the caller may set; every field left `None` is detected.
#[derive(Debug, Clone, PartialEq, Eq, Deserialize)]
#[serde(default, rename_all = "camelCase", deny_unknown_fields)]
pub struct CsvOptions {
    /// Field separator; detected from the first content line when `None`.
    pub delimiter: Option<Delimiter>,
    /// Whether the first row is a header; detected when `None`.
    pub header: Option<bool>,
    /// Lines starting with this byte are skipped; `None` turns comments off. Default `#`.
    /// Written as one ASCII character, or `""` or `false` for none.
    #[serde(deserialize_with = "comment_byte")]
    pub comment: Option<u8>,
    /// Bad data rows: an error (default) or skipped.
    pub on_bad_row: BadRows,
    /// Which column gives the sample rate.
    pub time_column: TimeColumn,
    /// The total size of the input, when known: the columns are then reserved once, near their
    /// final size, instead of grown by doubling (peak memory ≈ 1× the data instead of up to 3×);
    /// a draining parser ([`CsvParser::draining`]) only estimates the rows from it.
    #[serde(deserialize_with = "byte_count")]
    pub size_hint: Option<usize>,
    /// The file's name, a cue for columns named only `x`, `y`, `z` (`Gyroscope.csv`: gyro).
    pub file_name: Option<String>,
}

/// A string, or `false` to turn the thing off.
#[derive(Deserialize)]
#[serde(untagged)]
enum TextOrOff {
    Text(String),
    Off(bool),
}

/// Whether `byte` can occur inside a number (so it cannot separate fields or start comments).
fn splits_numbers(byte: u8) -> bool {
    byte.is_ascii_digit() || matches!(byte, b'.' | b'-' | b'+' | b'e' | b'E')
}

/// `comment`: one ASCII character, or `""` / `false` for none.
fn comment_byte<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> std::result::Result<Option<u8>, D::Error> {
    let bad = |found: String| {
        serde::de::Error::custom(format!(
            "expected one ASCII character, \"\" or false, found {found}"
        ))
    };
    match TextOrOff::deserialize(d).map_err(|_| bad("another type".into()))? {
        TextOrOff::Off(false) => Ok(None),
        TextOrOff::Text(s) if s.is_empty() => Ok(None),
        TextOrOff::Text(s) if s.len() == 1 && s.is_ascii() && splits_numbers(s.as_bytes()[0]) => {
            Err(serde::de::Error::custom(format!(
                "{s:?} occurs inside numbers (digits, '.', '-', '+', 'e', 'E'): lines starting \
                 with it would be dropped as comments; use '#' or another character"
            )))
        }
        TextOrOff::Text(s) if s.len() == 1 && s.is_ascii() => Ok(Some(s.as_bytes()[0])),
        TextOrOff::Text(s) => Err(bad(format!("{s:?}"))),
        TextOrOff::Off(true) => Err(bad("true".into())),
    }
}

impl<'de> Deserialize<'de> for TimeColumn {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        let bad =
            || serde::de::Error::custom("expected a column name, 'first-increasing' or false");
        match TextOrOff::deserialize(d).map_err(|_| bad())? {
            TextOrOff::Off(false) => Ok(TimeColumn::Off),
            TextOrOff::Text(s) if s == "first-increasing" => Ok(TimeColumn::FirstIncreasing),
            TextOrOff::Text(s) if !s.is_empty() => Ok(TimeColumn::Named(s)),
            _ => Err(bad()),
        }
    }
}

/// `size_hint`: a number of bytes (a hint: one beyond the address space is taken as its end).
fn byte_count<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> std::result::Result<Option<usize>, D::Error> {
    match Option::<f64>::deserialize(d)? {
        None => Ok(None),
        Some(n) if n.is_finite() && n >= 0.0 => Ok(Some(n as usize)),
        Some(n) => Err(serde::de::Error::custom(format!(
            "expected a number of bytes, found {n}"
        ))),
    }
}

impl Default for CsvOptions {
    fn default() -> Self {
        CsvOptions {
            delimiter: None,
            header: None,
            comment: Some(b'#'),
            on_bad_row: BadRows::Error,
            time_column: TimeColumn::ByName,
            size_hint: None,
            file_name: None,
        }
    }
}

/// A parsed table: numeric columns of equal length.
#[derive(Debug, Clone, PartialEq)]
pub struct CsvTable {
    /// Column names, from the header or `col1…`.
    pub columns: Vec<String>,
    /// `data[i]` holds column `columns[i]` (after [`CsvParser::drain_rows`], only the rows
    /// since the last drain); a time column in ms, µs or ns holds seconds from its first stamp.
    pub data: Vec<Vec<f64>>,
    /// Number of data rows.
    pub rows: usize,
    /// Samples per second, from the time column, when its steps are regular.
    pub sample_rate: Option<f64>,
    /// Index of the column taken as time.
    pub time_column: Option<usize>,
    /// Things the caller should know that did not stop the parse: among them the layout and
    /// the time column's unit and mean step, with their evidence.
    pub warnings: Vec<String>,
    /// Role, axis and unit of every column, from its name (module `imu`; a unit the name
    /// does not give is `None`).
    pub info: Vec<ColumnInfo>,
    /// The layout the header shows, when it is a known one.
    pub layout: Option<Layout>,
    /// The unit of the time column's stamps as the file writes them (`"s"`, `"ms"`, `"us"`,
    /// `"ns"`, `"min"`, `"h"`), from its name, else from the magnitude of a count since 1970,
    /// else seconds (assumed); `None` when the unit is not known (see `time_unit_source`).
    pub time_unit: Option<&'static str>,
    /// Where `time_unit` came from: `"name"`, `"magnitude"` (a date from 2000 to 2100 counted
    /// since 1970), `"assumed"` (seconds: nothing said so; the caller should confirm it), or
    /// `"unknown"` (the name gives a unit that is not a time unit, or the values are too large
    /// for seconds and no such date: no `time_unit`, `sample_rate` or `time_step`; ask).
    pub time_unit_source: Option<&'static str>,
    /// The time column's mean step, s.
    pub time_step: Option<f64>,
    /// When `time_unit_source` is `"assumed"` or `"unknown"` and the steps give a rate: the
    /// mean step as the file writes it (in its own unit u, a rate of (u per second) / this).
    pub time_step_written: Option<f64>,
    /// When the time column (chosen by name) is in ms, µs or ns, its first stamp in
    /// `time_unit` (the exact integer when the stamps are integers, else the shortest decimal
    /// of its f64): the column then holds seconds from that stamp (see the module doc).
    pub time_start: Option<String>,
}

/// As the JS API gives it: `{ columns, data, rows, sampleRate?, timeColumn?, roles, axes,
/// units, info, layout, timeUnit?, timeUnitSource?, timeStep?, timeStepWritten?, timeStart?,
/// warnings }`, the time column by
/// name (`timeStart` a string, so that a ns stamp keeps every digit), each column a bulk series (a `Float64Array` in JS), and the columns' roles, axes and units as arrays
/// beside `columns`, as [`crate::io::log::LogTable`] gives them.
impl serde::Serialize for CsvTable {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let roles: Vec<_> = self.info.iter().map(|i| i.role).collect();
        let axes: Vec<_> = self.info.iter().map(|i| i.axis).collect();
        let units: Vec<_> = self.info.iter().map(|i| i.unit.as_deref()).collect();
        let time = self.time_column.and_then(|i| self.columns.get(i));
        let mut table = s.serialize_map(None)?;
        table.serialize_entry("columns", &self.columns)?;
        table.serialize_entry("data", &Columns(&self.data))?;
        table.serialize_entry("rows", &self.rows)?;
        if let Some(rate) = self.sample_rate {
            table.serialize_entry("sampleRate", &rate)?;
        }
        if let Some(name) = time {
            table.serialize_entry("timeColumn", name)?;
        }
        table.serialize_entry("roles", &roles)?;
        table.serialize_entry("axes", &axes)?;
        table.serialize_entry("units", &units)?;
        table.serialize_entry("info", &self.info)?;
        table.serialize_entry("layout", &self.layout)?;
        if let Some(unit) = self.time_unit {
            table.serialize_entry("timeUnit", unit)?;
        }
        if let Some(source) = self.time_unit_source {
            table.serialize_entry("timeUnitSource", source)?;
        }
        if let Some(step) = self.time_step {
            table.serialize_entry("timeStep", &step)?;
        }
        if let Some(step) = self.time_step_written {
            table.serialize_entry("timeStepWritten", &step)?;
        }
        if let Some(start) = &self.time_start {
            table.serialize_entry("timeStart", start)?;
        }
        table.serialize_entry("warnings", &self.warnings)?;
        table.end()
    }
}

/// The columns of a table as bulk series.
struct Columns<'a>(&'a [Vec<f64>]);

impl serde::Serialize for Columns<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        crate::series::bulk_columns(self.0, s)
    }
}

/// Streaming parser: [`push`](Self::push) chunks, then [`finish`](Self::finish).
///
/// ```
/// use gyrokit::io::csv::{CsvOptions, CsvParser};
/// let mut parser = CsvParser::new(CsvOptions::default());
/// parser.push(b"time,gyro\n0.0,1.5\n0.").unwrap();
/// parser.push(b"1,2.5\n").unwrap();
/// let table = parser.finish().unwrap();
/// assert_eq!(table.data[1], vec![1.5, 2.5]);
/// assert!((table.sample_rate.unwrap() - 10.0).abs() < 1e-12);
/// ```
#[derive(Debug)]
pub struct CsvParser {
    options: CsvOptions,
    /// Bytes held until the first content line is complete and the delimiter is known.
    pending: Vec<u8>,
    tokenizer: Option<Tokenizer>,
    table: TableBuilder,
    /// Newlines consumed so far, by either path: the line of the next byte is `line + 1`.
    line: u64,
    /// Bytes consumed so far (for the size estimate).
    consumed: usize,
    /// The first error; every later call returns it again.
    failed: Option<Error>,
}

impl CsvParser {
    /// A parser with these options.
    pub fn new(options: CsvOptions) -> Self {
        let table = TableBuilder::new(&options);
        CsvParser {
            options,
            pending: Vec::new(),
            tokenizer: None,
            table,
            line: 0,
            consumed: 0,
            failed: None,
        }
    }

    /// Feeds the next chunk of bytes.
    ///
    /// # Errors
    /// The first bad cell, ragged row or non-UTF-8 text met so far; after an error every call
    /// returns it again.
    pub fn push(&mut self, chunk: &[u8]) -> Result<()> {
        let result = self.push_inner(chunk);
        if let Err(error) = &result {
            self.failed = Some(error.clone());
        }
        result
    }

    /// Ends the input and returns the table.
    ///
    /// # Errors
    /// As [`push`](Self::push), and [`Error::EmptyInput`] or [`Error::NoDataRows`]; an unknown
    /// [`TimeColumn::Named`] is an [`Error::InvalidOption`].
    pub fn finish(mut self) -> Result<CsvTable> {
        self.end_input()?;
        self.table.into_table()
    }

    /// Rows are to be taken out as they are read ([`drain_rows`](Self::drain_rows)), so the
    /// parser holds about one chunk of them: the columns are not reserved to the size hint.
    #[must_use]
    pub fn draining(mut self) -> Self {
        self.table.drains = true;
        self
    }

    /// Hands the rows read so far to `sink`, a column at a time (its index and values, every
    /// column the same number of rows), and forgets them; `rows` and row numbers still count
    /// them. What the time analysis may need at the end (the time column; under
    /// [`TimeColumn::FirstIncreasing`] every column that has increased so far) is kept too.
    pub fn drain_rows(&mut self, sink: impl FnMut(usize, &[f64])) {
        self.table.drain(sink);
    }

    /// The number of rows the size hint implies (2 % over), once the first rows have shown how
    /// long a row is.
    pub fn expected_rows(&self) -> Option<usize> {
        self.table.expected_rows
    }

    /// The number of rows the size hint implies (2 % over), once the first rows have shown how
    /// long a row is, whether or not that many bytes were pushed yet: the size to give arrays
    /// allocated once, by a caller that can fall back when the hint was wrong.
    pub fn hinted_rows(&self) -> Option<usize> {
        self.table.hinted_rows
    }

    /// Ends the input, hands the last rows to `sink` as [`drain_rows`](Self::drain_rows) does,
    /// and returns the table without its values (`data` holds empty columns: `sink` has had
    /// them all).
    ///
    /// # Errors
    /// As [`finish`](Self::finish).
    pub fn finish_draining(mut self, sink: impl FnMut(usize, &[f64])) -> Result<CsvTable> {
        self.end_input()?;
        self.table.drain(sink);
        self.table.into_table()
    }

    /// Reads what is left: a header or content line still pending, the last unterminated line.
    fn end_input(&mut self) -> Result<()> {
        if let Some(error) = self.failed.take() {
            return Err(error);
        }
        if self.tokenizer.is_none() {
            check_options(&self.options)?;
        }
        if self.tokenizer.is_none() {
            self.start(true);
            let pending = std::mem::take(&mut self.pending);
            self.feed(&pending)?;
        }
        if let Some(tokenizer) = self.tokenizer.as_mut() {
            tokenizer.finish(&mut self.table, &mut self.line)?;
        }
        Ok(())
    }

    fn push_inner(&mut self, chunk: &[u8]) -> Result<()> {
        if let Some(error) = &self.failed {
            return Err(error.clone());
        }
        if self.tokenizer.is_none() {
            check_options(&self.options)?;
        }
        self.table.pushed = self.table.pushed.saturating_add(chunk.len());
        if chunk.is_empty() {
            // csv-core reads an empty buffer as the end of the input: that is `finish`'s job.
            return Ok(());
        }
        if self.tokenizer.is_some() {
            return self.feed(chunk);
        }
        self.pending.extend_from_slice(chunk);
        if self.start(false) {
            let pending = std::mem::take(&mut self.pending);
            self.feed(&pending)?;
        }
        Ok(())
    }

    /// Alternates the paths: the fast one over whole lines while the general one is between
    /// records, the general one for one record where the fast one stops.
    fn feed(&mut self, mut input: &[u8]) -> Result<()> {
        let Some(tokenizer) = self.tokenizer.as_mut() else {
            return Ok(());
        };
        while !input.is_empty() {
            // With a text column every line is the general path's (whose lines it checks).
            if self.table.width.is_some()
                && self.table.text_columns.is_empty()
                && tokenizer.between_records()
            {
                // Until the columns are reserved, scan a small window at a time so the
                // reservation comes early.
                let window = if self.table.reserved {
                    input.len().min(SCAN_WINDOW)
                } else {
                    input.len().min(ESTIMATE_WINDOW)
                };
                let whole = window == input.len();
                // The stamp field's ranges come from the fast path itself (a second pass over
                // the lines for them took a sixth of a parse of ns stamps).
                let stamp_field = self.table.stamp_column.filter(|_| self.table.capturing);
                let mut ranges = std::mem::take(&mut self.table.stamp_ranges);
                ranges.clear();
                let scanned = fast::scan_lines(
                    &input[..window],
                    tokenizer.separator(),
                    self.options.comment,
                    &mut self.table.columns,
                    stamp_field.map(|k| (k, &mut ranges)),
                );
                self.table
                    .capture_ranges(&input[..scanned.consumed], &ranges);
                self.table.check_fast_lines(
                    &input[..scanned.consumed],
                    tokenizer.separator(),
                    self.line,
                );
                self.table.stamp_ranges = ranges;
                input = &input[scanned.consumed..];
                self.line += scanned.lines;
                self.consumed += scanned.consumed;
                self.table.reserve_for(self.consumed)?;
                if input.is_empty() {
                    break;
                }
                if scanned.all_lines && scanned.consumed > 0 && !whole {
                    continue;
                }
            }
            let used = tokenizer.feed_record(input, &mut self.table, &mut self.line)?;
            input = &input[used..];
            self.consumed += used;
            if self.table.width.is_some() && self.table.data_start.is_none() {
                self.table.data_start = Some(self.consumed);
            }
            self.table.reserve_for(self.consumed)?;
        }
        self.table.reserve_for(self.consumed)
    }

    /// Chooses the tokenizer once the first two content lines are complete (or the input
    /// ended). Strips a BOM from `pending`; takes a lone `#` line right before the data as the
    /// header when it has the data's field count (EuRoC/ASL). Returns whether the tokenizer is
    /// now set.
    fn start(&mut self, at_end: bool) -> bool {
        if self.pending.len() < 3 && !at_end && b"\xef\xbb\xbf".starts_with(&self.pending) {
            return false;
        }
        if self.pending.starts_with(b"\xef\xbb\xbf") {
            self.pending.drain(..3);
            self.consumed += 3;
        }
        // A line longer than the limit is read now, so that the tokenizer refuses it.
        let at_end = at_end || self.pending.len() > MAX_LINE_BYTES;
        let Some(lines) = content_lines(&self.pending, self.options.comment, at_end) else {
            return false;
        };
        let delimiter = match self.options.delimiter {
            Some(d) => d,
            None => match &lines.first {
                Some(first) => detect_delimiter(
                    &self.pending[first.clone()],
                    lines.second_text(&self.pending),
                ),
                None => Delimiter::Byte(b','),
            },
        };
        self.table.detected_comma = self.options.delimiter.is_none()
            && delimiter == Delimiter::Byte(b',')
            && self.options.header.is_none();
        self.table.semicolon = delimiter == Delimiter::Byte(b';');
        self.comment_header(&lines, delimiter);
        self.tokenizer = Some(Tokenizer::new(delimiter, self.options.comment));
        true
    }

    /// A single `#` comment line right before the first content line, with that line's field
    /// count and a cell that is not a number, becomes the header (its `#` turned into a blank).
    fn comment_header(&mut self, lines: &ContentLines, delimiter: Delimiter) {
        let (Some(first), Some(comment), [only]) = (
            &lines.first,
            self.options.comment,
            lines.comments.as_slice(),
        ) else {
            return;
        };
        if self.options.header == Some(false) {
            return;
        }
        let text = &self.pending[only.clone()];
        let Some(hash) = text.iter().position(|&b| b == comment) else {
            return;
        };
        let names = split_simple(&text[hash + 1..], delimiter);
        let data = split_simple(&self.pending[first.clone()], delimiter);
        let numeric =
            |cells: &[&[u8]]| cells.iter().all(|c| parse_number(c.trim_ascii()).is_some());
        if names.len() < 2 || names.len() != data.len() || numeric(&names) || !numeric(&data) {
            return;
        }
        let shown: String = String::from_utf8_lossy(text).chars().take(60).collect();
        self.table.notes.push(format!(
            "the comment line `{shown}` was taken as the header: it is the only comment before \
             the data and has the data's {} fields",
            data.len()
        ));
        let at = only.start + hash;
        if let Some(b) = self.pending.get_mut(at) {
            *b = b' ';
        }
    }
}

/// The separator and comment options checked: neither may occur inside numbers.
fn check_options(options: &CsvOptions) -> Result<()> {
    if let Some(Delimiter::Byte(b)) = options.delimiter {
        if splits_numbers(b) {
            return Err(Error::InvalidOption {
                name: "delimiter".into(),
                message: format!(
                    "{:?} occurs inside numbers and would split them",
                    char::from(b)
                ),
            });
        }
    }
    if let Some(b) = options.comment.filter(|&b| splits_numbers(b)) {
        return Err(Error::InvalidOption {
            name: "comment".into(),
            message: format!(
                "{:?} occurs inside numbers: rows starting with it would be dropped",
                char::from(b)
            ),
        });
    }
    // A row whose first field is empty starts with the delimiter: it would be read as a
    // comment and dropped without a word (the report's cases #161, #176).
    if let (Some(c), Some(Delimiter::Byte(d))) = (options.comment, options.delimiter) {
        if c == d {
            return Err(Error::InvalidOption {
                name: "comment".into(),
                message: format!(
                    "{:?} is also the delimiter: rows whose first field is empty would be \
                     dropped as comments",
                    char::from(c)
                ),
            });
        }
    }
    Ok(())
}

/// Cells of a line split without quoting (for detection only).
fn split_simple(line: &[u8], delimiter: Delimiter) -> Vec<&[u8]> {
    let line = line.trim_ascii();
    let mut cells: Vec<&[u8]> = match delimiter {
        Delimiter::Byte(d) => line.split(move |&b| b == d).collect(),
        Delimiter::Whitespace => line
            .split(u8::is_ascii_whitespace)
            .filter(|c| !c.is_empty())
            .collect(),
    };
    if cells.len() > 1 && cells.last().is_some_and(|c| c.trim_ascii().is_empty()) {
        cells.pop();
    }
    cells
}

/// Parses a whole buffer: [`CsvParser`] with one chunk (and its size as the size hint).
///
/// # Errors
/// As [`CsvParser::push`] and [`CsvParser::finish`].
pub fn parse_csv(bytes: &[u8], mut options: CsvOptions) -> Result<CsvTable> {
    options.size_hint.get_or_insert(bytes.len());
    let mut parser = CsvParser::new(options);
    parser.push(bytes)?;
    parser.finish()
}

/// Where the first lines are: the comment lines before the first content line, and the first
/// two content lines (neither blank nor a comment), as ranges of the bytes.
struct ContentLines {
    comments: Vec<Range<usize>>,
    first: Option<Range<usize>>,
    second: Option<Range<usize>>,
}

impl ContentLines {
    fn second_text<'a>(&self, bytes: &'a [u8]) -> Option<&'a [u8]> {
        self.second.clone().map(|r| &bytes[r])
    }
}

/// Whether a line (without its end) is a comment: its first non-blank byte is `comment`.
fn is_comment_line(line: &[u8], comment: Option<u8>) -> bool {
    comment.is_some_and(|c| line.trim_ascii_start().first() == Some(&c))
}

/// The first lines of `bytes` once two content lines are complete (or at the end); lines end at
/// `\n`, `\r\n` or a lone `\r`.
fn content_lines(bytes: &[u8], comment: Option<u8>, at_end: bool) -> Option<ContentLines> {
    let mut lines = ContentLines {
        comments: Vec::new(),
        first: None,
        second: None,
    };
    let mut pos = 0;
    while pos < bytes.len() {
        let (end, next) = match memchr::memchr2(b'\n', b'\r', &bytes[pos..]) {
            Some(i) if bytes[pos + i] == b'\r' && pos + i + 1 == bytes.len() && !at_end => {
                return None;
            }
            Some(i) if bytes[pos + i] == b'\r' && bytes.get(pos + i + 1) == Some(&b'\n') => {
                (pos + i, pos + i + 2)
            }
            Some(i) => (pos + i, pos + i + 1),
            None if at_end => (bytes.len(), bytes.len()),
            None => return None,
        };
        let line = &bytes[pos..end];
        if is_comment_line(line, comment) {
            if lines.first.is_none() {
                lines.comments.push(pos..end);
            }
        } else if !line.trim_ascii().is_empty() {
            if lines.first.is_none() {
                lines.first = Some(pos..end);
            } else {
                lines.second = Some(pos..end);
                return Some(lines);
            }
        }
        pos = next;
    }
    at_end.then_some(lines)
}

/// Fields of a line split at runs of blanks.
fn blank_fields(line: &[u8]) -> usize {
    line.split(u8::is_ascii_whitespace)
        .filter(|c| !c.is_empty())
        .count()
}

/// Tab, then `;`, then `,` (counted outside double quotes); else whitespace between tokens.
/// Tabs beside runs of blanks inside a field of the data line mean whitespace separation; a
/// first line with blanks followed by a one-field line is one column (a name with spaces).
fn detect_delimiter(line: &[u8], second: Option<&[u8]>) -> Delimiter {
    let mut counts = [0usize; 3];
    let mut quoted = false;
    for &b in line {
        match b {
            b'"' => quoted = !quoted,
            b'\t' if !quoted => counts[0] += 1,
            b';' if !quoted => counts[1] += 1,
            b',' if !quoted => counts[2] += 1,
            _ => {}
        }
    }
    if let Some(i) = counts.iter().position(|&c| c > 0) {
        let data = second.unwrap_or(line);
        let mixed = i == 0
            && !line.contains(&b'"')
            && data
                .split(|&b| b == b'\t')
                .any(|f| f.trim_ascii().iter().any(u8::is_ascii_whitespace));
        if mixed {
            return Delimiter::Whitespace;
        }
        return Delimiter::Byte([b'\t', b';', b','][i]);
    }
    if line.trim_ascii().iter().any(u8::is_ascii_whitespace) {
        if second.is_some_and(|s| blank_fields(s) == 1) {
            Delimiter::Byte(b',')
        } else {
            Delimiter::Whitespace
        }
    } else {
        Delimiter::Byte(b',')
    }
}

/// The general path: splits bytes into records of fields, one record at a time.
#[derive(Debug)]
enum Tokenizer {
    Delimited(Box<Delimited>),
    Whitespace(WhitespaceLines),
}

impl Tokenizer {
    fn new(delimiter: Delimiter, comment: Option<u8>) -> Self {
        match delimiter {
            Delimiter::Byte(byte) => Tokenizer::Delimited(Box::new(Delimited::new(byte, comment))),
            Delimiter::Whitespace => Tokenizer::Whitespace(WhitespaceLines::new(comment)),
        }
    }

    fn separator(&self) -> Separator {
        match self {
            Tokenizer::Delimited(t) => Separator::Byte(t.delimiter),
            Tokenizer::Whitespace(_) => Separator::Whitespace,
        }
    }

    /// Whether no record is half read (so the fast path may take the next line).
    fn between_records(&self) -> bool {
        match self {
            Tokenizer::Delimited(t) => !t.mid_record && !t.cr_pending,
            Tokenizer::Whitespace(t) => t.partial.is_empty() && !t.skip_lf,
        }
    }

    /// Reads up to the end of one record; returns the bytes consumed.
    fn feed_record(
        &mut self,
        input: &[u8],
        table: &mut TableBuilder,
        line: &mut u64,
    ) -> Result<usize> {
        match self {
            Tokenizer::Delimited(t) => t.feed_record(input, table, line),
            Tokenizer::Whitespace(t) => t.feed_record(input, table, line),
        }
    }

    fn finish(&mut self, table: &mut TableBuilder, line: &mut u64) -> Result<()> {
        match self {
            Tokenizer::Delimited(t) => t.finish(table, line),
            Tokenizer::Whitespace(t) => t.finish(table, line),
        }
    }
}

/// csv-core, resumed across chunks: a record's bytes accumulate in `out`, its field ends in
/// `ends` (csv-core writes them as if `out` were one contiguous buffer).
struct Delimited {
    reader: csv_core::Reader,
    delimiter: u8,
    out: Vec<u8>,
    out_len: usize,
    ends: Vec<usize>,
    ends_len: usize,
    fields: Vec<Range<usize>>,
    /// csv-core has consumed bytes since its last record (it may be inside one).
    mid_record: bool,
    /// The last byte consumed was a `\r` whose line end is not counted yet.
    cr_pending: bool,
}

impl std::fmt::Debug for Delimited {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Delimited").finish_non_exhaustive()
    }
}

impl Delimited {
    fn new(delimiter: u8, comment: Option<u8>) -> Self {
        let reader = csv_core::ReaderBuilder::new()
            .delimiter(delimiter)
            .comment(comment)
            .build();
        Delimited {
            reader,
            delimiter,
            out: vec![0; 1024],
            out_len: 0,
            ends: vec![0; 16],
            ends_len: 0,
            fields: Vec::new(),
            mid_record: false,
            cr_pending: false,
        }
    }

    fn feed_record(
        &mut self,
        input: &[u8],
        table: &mut TableBuilder,
        line: &mut u64,
    ) -> Result<usize> {
        let mut used = 0;
        loop {
            let (done, n) = self.step(&input[used..], table, line)?;
            used += n;
            if done || used == input.len() {
                return Ok(used);
            }
        }
    }

    fn finish(&mut self, table: &mut TableBuilder, line: &mut u64) -> Result<()> {
        // An empty input tells csv-core the data ended; it may complete one last record.
        while !self.step(&[], table, line)?.0 {}
        Ok(())
    }

    fn fields_over_limit(&self) -> bool {
        self.ends_len > MAX_FIELDS + 1
    }

    /// Line ends in `consumed` (`\n`, `\r\n` once, a lone `\r`), given the byte after it when
    /// known; and whether `consumed` ends in a lone `\r` already counted. A `\r` at the very end
    /// of the input so far waits for the next byte (`cr_pending`).
    fn count_lines(&mut self, consumed: &[u8], next: Option<u8>) -> (u64, bool) {
        let mut count = 0;
        if std::mem::take(&mut self.cr_pending) && consumed.first() != Some(&b'\n') {
            count += 1;
        }
        count += memchr::memchr_iter(b'\n', consumed).count() as u64;
        let mut lone_end = false;
        for i in memchr::memchr_iter(b'\r', consumed) {
            match consumed
                .get(i + 1)
                .copied()
                .or(if i + 1 == consumed.len() { next } else { None })
            {
                Some(b'\n') => {}
                Some(_) => {
                    count += 1;
                    lone_end = i + 1 == consumed.len();
                }
                None => self.cr_pending = true,
            }
        }
        (count, lone_end)
    }

    /// One call of csv-core; returns (a record ended or the input is over, bytes consumed).
    fn step(
        &mut self,
        input: &[u8],
        table: &mut TableBuilder,
        line: &mut u64,
    ) -> Result<(bool, usize)> {
        use csv_core::ReadRecordResult as R;
        let (result, nin, nout, nends) = self.reader.read_record(
            input,
            &mut self.out[self.out_len..],
            &mut self.ends[self.ends_len..],
        );
        let consumed = &input[..nin];
        let (newlines, lone_cr_end) = self.count_lines(consumed, input.get(nin).copied());
        *line += newlines;
        self.out_len += nout;
        self.ends_len += nends;
        match result {
            R::InputEmpty => {
                self.mid_record = true;
                Ok((input.is_empty(), nin))
            }
            R::End => Ok((true, nin)),
            R::OutputFull => {
                if self.out.len() >= MAX_LINE_BYTES {
                    return Err(too_long(*line + 1));
                }
                self.out.resize(self.out.len() * 2, 0);
                Ok((false, nin))
            }
            R::OutputEndsFull => {
                if self.fields_over_limit() {
                    return Err(too_wide(*line + 1));
                }
                self.ends.resize(self.ends.len() * 2, 0);
                Ok((false, nin))
            }
            R::Record => {
                // A record ended by '\n' is on the line that newline closes; one ended by '\r'
                // or by the end of the input is on the line after the last counted newline.
                let ended = consumed.last() == Some(&b'\n') || lone_cr_end;
                let record_line = *line + u64::from(!ended);
                if self.fields_over_limit() {
                    return Err(too_wide(record_line));
                }
                self.fields.clear();
                let mut start = 0;
                for &end in &self.ends[..self.ends_len] {
                    self.fields.push(start..end);
                    start = end;
                }
                let result = table.record(&self.out[..self.out_len], &self.fields, record_line);
                self.out_len = 0;
                self.ends_len = 0;
                self.mid_record = false;
                result.map(|()| (true, nin))
            }
        }
    }
}

/// Whitespace-separated lines: split at '\n', fields at runs of spaces and tabs.
#[derive(Debug)]
struct WhitespaceLines {
    comment: Option<u8>,
    /// The unfinished last line of the previous chunk.
    partial: Vec<u8>,
    /// The last line ended in `\r`: a `\n` right after it belongs to that line end.
    skip_lf: bool,
    fields: Vec<Range<usize>>,
}

impl WhitespaceLines {
    fn new(comment: Option<u8>) -> Self {
        WhitespaceLines {
            comment,
            partial: Vec::new(),
            skip_lf: false,
            fields: Vec::new(),
        }
    }

    fn feed_record(
        &mut self,
        input: &[u8],
        table: &mut TableBuilder,
        line: &mut u64,
    ) -> Result<usize> {
        if std::mem::take(&mut self.skip_lf) && input.first() == Some(&b'\n') {
            return Ok(1);
        }
        let Some(i) = memchr::memchr2(b'\n', b'\r', input) else {
            if self.partial.len() + input.len() > MAX_LINE_BYTES {
                return Err(too_long(*line + 1));
            }
            self.partial.extend_from_slice(input);
            return Ok(input.len());
        };
        *line += 1;
        let mut used = i + 1;
        if input[i] == b'\r' {
            match input.get(i + 1) {
                Some(b'\n') => used += 1,
                Some(_) => {}
                None => self.skip_lf = true,
            }
        }
        if self.partial.is_empty() {
            self.line(&input[..i], table, *line)?;
        } else {
            let mut joined = std::mem::take(&mut self.partial);
            joined.extend_from_slice(&input[..i]);
            self.line(&joined, table, *line)?;
        }
        Ok(used)
    }

    fn finish(&mut self, table: &mut TableBuilder, line: &mut u64) -> Result<()> {
        if self.partial.is_empty() {
            return Ok(());
        }
        let last = std::mem::take(&mut self.partial);
        self.line(&last, table, *line + 1)
    }

    fn line(&mut self, text: &[u8], table: &mut TableBuilder, line: u64) -> Result<()> {
        if text.trim_ascii().is_empty() || is_comment_line(text, self.comment) {
            return Ok(());
        }
        self.fields.clear();
        let mut start = None;
        for (i, b) in text.iter().enumerate() {
            match (b.is_ascii_whitespace(), start) {
                (false, None) => start = Some(i),
                (true, Some(s)) => {
                    self.fields.push(s..i);
                    start = None;
                }
                _ => {}
            }
        }
        if let Some(s) = start {
            self.fields.push(s..text.len());
        }
        if self.fields.len() > MAX_FIELDS + 1 {
            return Err(too_wide(line));
        }
        table.record(text, &self.fields, line)
    }
}

/// Names recognised as a time column, compared lower-case, without a unit in brackets.
const TIME_NAMES: [&str; 13] = [
    "t",
    "time",
    "timestamp",
    "times",
    "time_s",
    "sec",
    "secs",
    "seconds",
    "elapsed",
    "time_sec",
    "seconds_elapsed",
    "elapsed_seconds",
    // MAVLink's `time_boot_ms` (its `time_usec` is `time` with a unit suffix).
    "time_boot",
];

/// At most this many fields on a line: a wider one is refused before a column is made for each.
pub const MAX_FIELDS: usize = 10_000;

/// At most this many bytes on a line (and in a header name, [`MAX_NAME_BYTES`]).
pub const MAX_LINE_BYTES: usize = 1 << 20;

/// At most this many bytes in one header name.
pub const MAX_NAME_BYTES: usize = 1024;

/// The refusal of a line with more than [`MAX_FIELDS`] fields.
fn too_wide(line: u64) -> Error {
    Error::InvalidInput {
        what: "io::csv::parse_csv",
        message: format!(
            "CSV line {line} has more than {MAX_FIELDS} fields (the limit): is this a table of \
             numbers with one row per line?"
        ),
    }
}

/// The refusal of a line longer than [`MAX_LINE_BYTES`].
fn too_long(line: u64) -> Error {
    Error::InvalidInput {
        what: "io::csv::parse_csv",
        message: format!(
            "CSV line {line} is longer than {MAX_LINE_BYTES} bytes (the limit): is this a table \
             of numbers with one row per line?"
        ),
    }
}

/// At most this many rows are listed in one warning.
const LISTED_ROWS: usize = 5;

/// `" and {n} more"` after a shortened list, or nothing when it was whole.
fn and_more(n: usize) -> String {
    if n > 0 {
        format!(" and {n} more")
    } else {
        String::new()
    }
}

/// Rows read before the size hint is turned into a reservation.
const ROWS_BEFORE_ESTIMATE: usize = 1024;

/// Bytes the fast path takes at a time until the reservation is made.
const ESTIMATE_WINDOW: usize = 64 * 1024;

/// Bytes the fast path takes at a time after it (a window's stamp ranges are scratch memory).
const SCAN_WINDOW: usize = 4 << 20;

/// Turns records into columns, deciding the header on the first record.
#[derive(Debug)]
struct TableBuilder {
    header: Option<bool>,
    on_bad_row: BadRows,
    time_column: TimeColumn,
    size_hint: Option<usize>,
    reserved: bool,
    names: Vec<String>,
    /// The header's names as written, when [`Self::unique_names`] renamed repeats: roles,
    /// axes and units are read from these (`gx [deg/h] (2)` is still in °/h).
    written_names: Vec<String>,
    /// The header line as written, until the first data row: a blank-separated header whose
    /// names hold single blanks is read again at wider gaps when the rows are narrower.
    header_text: Option<String>,
    columns: Vec<Vec<f64>>,
    /// Fields per row, fixed by the first record.
    width: Option<usize>,
    first: &'static str,
    /// Byte offset where the data rows start (after the header), for the size estimate.
    data_start: Option<usize>,
    /// Lines of the rows skipped under [`BadRows::Skip`] (the first few) and their count.
    skipped_lines: Vec<u64>,
    skipped: usize,
    /// Scratch for the values of one row.
    row: Vec<f64>,
    /// Rows are taken out as they come (see [`CsvParser::draining`]).
    drains: bool,
    /// Rows taken out by [`TableBuilder::drain`].
    drained: usize,
    /// Rows the size hint implies, once estimated, bounded by the bytes pushed so far.
    expected_rows: Option<usize>,
    /// Rows the size hint implies, not so bounded (a wrong hint makes it wrong).
    hinted_rows: Option<usize>,
    /// Once rows are drained: each column's values so far where the time analysis may need the
    /// column whole, else `None`.
    kept: Vec<Option<Vec<f64>>>,
    /// Warnings found while reading (a comment taken as the header, names made unique).
    notes: Vec<String>,
    /// The `,` and the header were both detected (for the decimal-comma check).
    detected_comma: bool,
    /// The comment byte (an indented comment line is skipped here).
    comment: Option<u8>,
    /// Bytes pushed so far: no reservation goes beyond the rows they can hold.
    pushed: usize,
    /// Bytes per data row, once measured.
    per_row: Option<f64>,
    /// Over the rows drained so far: column 1 all integers, column 2 all non-negative integers,
    /// column 2 all in [100, 1000) (the decimal-comma check).
    comma_suspect: [bool; 3],
    /// Every row so far has a second field written as digits with an optional exponent
    /// (`5`, `234E-3`), the text of a decimal comma's fraction (the decimal-comma check).
    comma_digits: bool,
    /// The first data row's line and text (the decimal-comma check names it).
    first_data_line: Option<(u64, String)>,
    /// Fields are separated by `;`: a comma in a number is a decimal mark.
    semicolon: bool,
    /// With `;` between fields: the first cell read with a decimal point, and the first with
    /// a decimal comma (line, column, text): a file with both is refused.
    first_point: Option<(u64, usize, String)>,
    first_comma: Option<(u64, usize, String)>,
    /// Cells read with a decimal comma.
    decimal_commas: usize,
    /// The file name (a cue for bare axes).
    file_name: Option<String>,
    /// The time column chosen by name, once the header is read: its stamps are captured.
    stamp_column: Option<usize>,
    /// The time column's stamps read exactly as integers, from the first row on, until one is
    /// not an integer (`capturing` is then false).
    stamps: Vec<i64>,
    capturing: bool,
    /// Scratch: the stamp fields' ranges of the rows one fast-path scan took.
    stamp_ranges: Vec<Range<usize>>,
    /// The time column's unit, decided on the first row that is converted.
    scale: Option<TimeScale>,
    /// Columns (of the header) whose cell in the first data row is text, not a number (ROS's
    /// `field.header.frame_id`): their cells are not read, and they are left out of the table
    /// with a warning. Decided on the first data row (`text_checked`).
    text_columns: Vec<usize>,
    text_checked: bool,
    /// The first data row's cell of each text column (for the error when a later one is not).
    text_first: Vec<String>,
}

impl TableBuilder {
    fn new(options: &CsvOptions) -> Self {
        TableBuilder {
            header: options.header,
            on_bad_row: options.on_bad_row,
            time_column: options.time_column.clone(),
            size_hint: options.size_hint,
            reserved: false,
            names: Vec::new(),
            written_names: Vec::new(),
            header_text: None,
            columns: Vec::new(),
            width: None,
            first: "first row",
            data_start: None,
            skipped_lines: Vec::new(),
            skipped: 0,
            row: Vec::new(),
            drains: false,
            drained: 0,
            expected_rows: None,
            hinted_rows: None,
            kept: Vec::new(),
            notes: Vec::new(),
            detected_comma: false,
            comment: options.comment,
            pushed: 0,
            per_row: None,
            comma_suspect: [true; 3],
            comma_digits: true,
            first_data_line: None,
            semicolon: false,
            first_point: None,
            first_comma: None,
            decimal_commas: 0,
            file_name: options.file_name.clone(),
            stamp_column: None,
            stamps: Vec::new(),
            capturing: false,
            stamp_ranges: Vec::new(),
            scale: None,
            text_columns: Vec::new(),
            text_checked: false,
            text_first: Vec::new(),
        }
    }

    fn rows(&self) -> usize {
        self.drained + self.columns.first().map_or(0, Vec::len)
    }

    /// See [`CsvParser::drain_rows`].
    fn drain(&mut self, mut sink: impl FnMut(usize, &[f64])) {
        let rows = self.columns.first().map_or(0, Vec::len);
        if rows == 0 {
            return;
        }
        self.convert_time();
        let first_increasing = self.time_column == TimeColumn::FirstIncreasing;
        if self.kept.is_empty() {
            let time = self.time_column_by_name();
            let capacity = self.expected_rows.unwrap_or(0);
            self.kept = (0..self.columns.len())
                .map(|i| {
                    (first_increasing || time == Some(i)).then(|| Vec::with_capacity(capacity))
                })
                .collect();
        }
        if self.detected_comma && self.columns.len() == 2 {
            self.comma_suspect = comma_flags(&self.columns, self.comma_suspect);
        }
        for ((i, column), kept) in self.columns.iter_mut().enumerate().zip(&mut self.kept) {
            // A text column is no column of the table: the others are handed out renumbered.
            match self.text_columns.binary_search(&i) {
                Ok(_) => {
                    *kept = None;
                    column.clear();
                    continue;
                }
                Err(before) => sink(i - before, column),
            }
            if let Some(values) = kept {
                let increasing = || {
                    values.last().is_none_or(|&last| column[0] > last)
                        && column.windows(2).all(|w| w[1] > w[0])
                };
                if first_increasing && !increasing() {
                    *kept = None;
                } else {
                    values.extend_from_slice(column);
                }
            }
            column.clear();
        }
        self.drained += rows;
    }

    /// Keeps the time column's stamp `text` exactly while every stamp is an integer (`i64`:
    /// ns since 1970 fit until 2262). A column in seconds (by its name or first value) is not
    /// kept: it is given as written.
    fn capture_stamp(&mut self, text: &[u8]) {
        if !self.capturing {
            return;
        }
        let Some(stamp) = parse_integer(text.trim_ascii()) else {
            self.capturing = false;
            return;
        };
        if self.stamps.is_empty() {
            let name = self.stamp_column.and_then(|k| self.names.get(k));
            if name.is_none_or(|name| layout_time_unit(&self.names, name, stamp as f64).0 == 1.0) {
                self.capturing = false;
                return;
            }
        }
        // Should memory run out, the stamps stop here and the rest come from the values.
        if self.stamps.len() == self.stamps.capacity()
            && self
                .stamps
                .try_reserve(self.stamps.len().max(1024))
                .is_err()
        {
            self.capturing = false;
            return;
        }
        self.stamps.push(stamp);
    }

    /// The stamps of the rows the fast path took, from their stamp fields' byte ranges in
    /// `input` (in row order).
    fn capture_ranges(&mut self, input: &[u8], ranges: &[Range<usize>]) {
        for range in ranges {
            if !self.capturing {
                return;
            }
            self.capture_stamp(input.get(range.clone()).unwrap_or(b""));
        }
    }

    /// The rows of the time column (chosen by name) not yet handed out, in ms, µs or ns,
    /// turned into seconds from the first stamp: from the exact integer stamps where they
    /// are known, else from the values. The unit is decided on the first row, once.
    fn convert_time(&mut self) {
        let Some(k) = self.stamp_column else {
            return;
        };
        let Some(column) = self.columns.get_mut(k) else {
            return;
        };
        if self.scale.is_none() {
            let Some(&first) = column.first() else {
                return;
            };
            let (unit, source) = layout_time_unit(&self.names, &self.names[k], first);
            self.scale = Some(TimeScale {
                unit,
                source,
                first,
                first_stamp: self.stamps.first().copied(),
            });
        }
        let Some(scale) = self.scale.filter(|s| s.unit != 1.0) else {
            return;
        };
        let exact = self.stamps.get(self.drained..).unwrap_or(&[]);
        // A stamp kept must be its row's value, rounded (a guard: should they ever disagree,
        // the stamps from there on are dropped and the values used).
        let mut agree = exact.len();
        for (j, v) in column.iter_mut().enumerate() {
            *v = match (exact.get(j).filter(|_| j < agree), scale.first_stamp) {
                (Some(&s), Some(s0)) if s as f64 == *v => scale.seconds(stamp_offset(s, s0)),
                (Some(_), Some(_)) => {
                    agree = j;
                    scale.seconds(*v - scale.first)
                }
                _ => scale.seconds(*v - scale.first),
            };
        }
        if agree < exact.len() {
            self.stamps.truncate(self.drained + agree);
            self.capturing = false;
            if self.stamps.is_empty() {
                self.scale = Some(TimeScale {
                    first_stamp: None,
                    ..scale
                });
            }
        }
    }

    /// The time column when it is given by name (or by the default names), else `None`.
    fn time_column_by_name(&self) -> Option<usize> {
        match &self.time_column {
            TimeColumn::ByName => self.names.iter().position(|n| is_time_name(n)),
            TimeColumn::Named(name) => self.names.iter().position(|n| n == name),
            TimeColumn::FirstIncreasing | TimeColumn::Off => None,
        }
    }

    /// A row of `width` values (the fast path has checked the width).
    #[inline]
    fn push_row(&mut self, values: &[f64]) {
        for (column, &v) in self.columns.iter_mut().zip(values) {
            column.push(v);
        }
    }

    /// Once enough rows are read, reserves each column for the rows the size hint implies
    /// (2 % over, so one reservation usually suffices; past it the Vec grows as usual), and
    /// never for more rows than the bytes pushed so far can hold (a wrong hint costs nothing).
    fn reserve_for(&mut self, consumed: usize) -> Result<()> {
        let rows = self.rows();
        if self.per_row.is_none() {
            if rows < ROWS_BEFORE_ESTIMATE {
                return Ok(());
            }
            let (Some(_), Some(start)) = (self.size_hint, self.data_start) else {
                self.reserved = true;
                return Ok(());
            };
            let per_row = consumed.saturating_sub(start) as f64 / rows as f64;
            if per_row <= 0.0 {
                self.reserved = true;
                return Ok(());
            }
            self.per_row = Some(per_row);
        }
        let (Some(total), Some(start), Some(per_row)) =
            (self.size_hint, self.data_start, self.per_row)
        else {
            return Ok(());
        };
        let estimate =
            |bytes: usize| (bytes.saturating_sub(start) as f64 / per_row * 1.02) as usize + 16;
        self.hinted_rows = Some(estimate(total));
        let expected = estimate(total).min(estimate(self.pushed));
        if self.expected_rows.is_some_and(|e| e >= expected) {
            return Ok(());
        }
        self.expected_rows = Some(expected);
        let first = !self.reserved;
        self.reserved = true;
        if !self.drains && first {
            for column in &mut self.columns {
                let more = expected.saturating_sub(column.len());
                column.try_reserve_exact(more).map_err(|_| Error::InvalidInput {
                    what: "io::csv::parse_csv",
                    message: format!(
                        "out of memory reserving {expected} rows per column (size hint {total} bytes)"
                    ),
                })?;
            }
        }
        // The exact stamps are kept whole, drained or not; without room they stop (the values
        // are used).
        if first && self.capturing {
            let more = expected.saturating_sub(self.stamps.len());
            if self.stamps.try_reserve_exact(more).is_err() {
                self.capturing = false;
            }
        }
        Ok(())
    }

    /// One record of the general path, on 1-based line `line`.
    fn record(&mut self, bytes: &[u8], fields: &[Range<usize>], line: u64) -> Result<()> {
        // A line of blanks is a blank line; an indented comment is a comment.
        match fields.first() {
            Some(f) if fields.len() == 1 && bytes[f.clone()].trim_ascii().is_empty() => {
                return Ok(());
            }
            Some(f) if is_comment_line(&bytes[f.clone()], self.comment) => return Ok(()),
            _ => {}
        }
        // One trailing delimiter at the end of a line ("1,2,") is not an extra column: an empty
        // last field is dropped from the first record, and from a later one only when it makes
        // the row one wider than the first (otherwise it is an empty cell).
        let fields = match fields.split_last() {
            Some((last, init))
                if !init.is_empty()
                    && bytes[last.clone()].trim_ascii().is_empty()
                    && self.width.is_none_or(|w| fields.len() == w + 1) =>
            {
                init
            }
            _ => fields,
        };
        let Some(width) = self.width else {
            return self.first_record(bytes, fields, line);
        };
        match self.data_row(bytes, fields, line, width) {
            Err(e) if self.on_bad_row == BadRows::Skip && is_bad_row(&e) => {
                self.skipped += 1;
                if self.skipped_lines.len() < LISTED_ROWS {
                    self.skipped_lines.push(line);
                }
                Ok(())
            }
            result => result,
        }
    }

    fn data_row(
        &mut self,
        bytes: &[u8],
        fields: &[Range<usize>],
        line: u64,
        width: usize,
    ) -> Result<()> {
        if fields.len() < width && self.rows() == 0 && self.first == "header" {
            let regrouped =
                (self.header_text.as_deref()).and_then(|t| names_at_wide_gaps(t, fields.len()));
            if let Some(names) = regrouped {
                self.regroup_header(names);
                return self.data_row(bytes, fields, line, fields.len());
            }
        }
        self.header_text = None;
        if fields.len() != width {
            return Err(Error::RaggedRow {
                line,
                found: fields.len(),
                expected: width,
                first: self.first,
            });
        }
        if self.detected_comma && self.first == "first row" {
            if self.first_data_line.is_none() {
                let cells: Vec<_> = fields
                    .iter()
                    .map(|f| String::from_utf8_lossy(&bytes[f.clone()]))
                    .collect();
                self.first_data_line = Some((line, cells.join(",").chars().take(60).collect()));
            }
            if self.comma_digits {
                self.comma_digits = fields
                    .get(1)
                    .is_some_and(|f| digit_group(&bytes[f.clone()]));
            }
        }
        // The first data row only (the fast path may have taken it: then there are none).
        if !self.text_checked {
            self.text_checked = true;
            if self.rows() == 0 {
                self.find_text_columns(bytes, fields, line);
            }
        }
        let mut row = std::mem::take(&mut self.row);
        row.clear();
        for (column, field) in fields.iter().enumerate() {
            if let Ok(k) = self.text_columns.binary_search(&column) {
                let cell = bytes[field.clone()].trim_ascii();
                if starts_like_a_number(cell) {
                    self.row = row;
                    return Err(Error::InvalidInput {
                        what: "io::csv::parse_csv",
                        message: format!(
                            "CSV line {line}, column {} ({}): `{}` is a number in a column of \
                             text (the first data row holds `{}`): a column is either text or \
                             numbers",
                            column + 1,
                            self.names[column],
                            String::from_utf8_lossy(cell)
                                .chars()
                                .take(40)
                                .collect::<String>(),
                            self.text_first[k]
                        ),
                    });
                }
                row.push(f64::NAN);
                continue;
            }
            match self.cell(&bytes[field.clone()], line, column) {
                Ok(v) => row.push(v),
                Err(e) => {
                    self.row = row;
                    return Err(e);
                }
            }
        }
        self.push_row(&row);
        self.row = row;
        if let Some(field) = self.stamp_column.and_then(|k| fields.get(k)) {
            self.capture_stamp(&bytes[field.clone()]);
        }
        Ok(())
    }

    fn first_record(&mut self, bytes: &[u8], fields: &[Range<usize>], line: u64) -> Result<()> {
        let width = fields.len();
        if width > MAX_FIELDS {
            return Err(too_wide(line));
        }
        if let Some(f) = fields.iter().find(|f| f.len() > MAX_NAME_BYTES) {
            return Err(Error::InvalidInput {
                what: "io::csv::parse_csv",
                message: format!(
                    "CSV line {line}: a field of {} bytes is longer than {MAX_NAME_BYTES} bytes \
                     (the limit for a name or a number)",
                    f.len()
                ),
            });
        }
        self.width = Some(width);
        self.columns = vec![Vec::new(); width];
        // A row of numbers and non-finite literals (`0.1,NaN`) with at least one number is data
        // (its `NaN` then an error): taken as a header, it lost a row silently.
        let is_number = |cell: &[u8]| {
            parse_number(cell).is_some() || (self.semicolon && decimal_comma(cell).is_some())
        };
        let is_header = self.header.unwrap_or_else(|| {
            let cells = || fields.iter().map(|f| bytes[f.clone()].trim_ascii());
            let text = cells().any(|c| !c.is_empty() && !is_number(c) && !is_non_finite(c));
            text || !cells().any(is_number) && cells().any(is_non_finite)
        });
        if is_header {
            self.first = "header";
            if let (Some(a), Some(b)) = (fields.first(), fields.last()) {
                self.header_text = std::str::from_utf8(&bytes[a.start..b.end])
                    .ok()
                    .map(str::to_owned);
            }
            self.names = fields
                .iter()
                .map(|f| {
                    std::str::from_utf8(bytes[f.clone()].trim_ascii())
                        .map(str::to_owned)
                        .map_err(|_| Error::NotUtf8 { line })
                })
                .collect::<Result<_>>()?;
            self.unique_names();
            self.stamp_column = self.time_column_by_name();
            self.capturing = self.stamp_column.is_some();
            Ok(())
        } else {
            self.names = (1..=width).map(|i| format!("col{i}")).collect();
            self.stamp_column = self.time_column_by_name();
            self.capturing = self.stamp_column.is_some();
            self.record(bytes, fields, line)
        }
    }

    /// The columns whose cell in the first data row (on `line`) is text: not starting with a
    /// digit, a sign or a mark, no non-finite literal, and valid UTF-8 without NUL bytes.
    /// Only under a header, never the time column, and never every column (a row of text
    /// there is no data: it stays an error).
    fn find_text_columns(&mut self, bytes: &[u8], fields: &[Range<usize>], line: u64) {
        if self.first != "header" {
            return;
        }
        let text: Vec<usize> = (fields.iter().enumerate())
            .filter(|&(column, f)| {
                let cell = bytes[f.clone()].trim_ascii();
                // Text starts with no digit, sign or mark (so it is no number, and `12abc` or
                // `1,2.5` stays a bad number); `NaN` and `inf` are numbers.
                !starts_like_a_number(cell)
                    && Some(column) != self.stamp_column
                    && !is_non_finite(cell)
                    && !cell.contains(&0)
                    && std::str::from_utf8(cell).is_ok()
            })
            .map(|(column, _)| column)
            .collect();
        if text.is_empty() || text.len() == fields.len() {
            return;
        }
        let shown: Vec<String> = (text.iter().take(LISTED_ROWS))
            .map(|&c| {
                let cell = String::from_utf8_lossy(bytes[fields[c].clone()].trim_ascii());
                let cell: String = cell.chars().take(40).collect();
                format!("column {} `{}` (`{cell}`)", c + 1, self.names[c])
            })
            .collect();
        let more = and_more(text.len().saturating_sub(LISTED_ROWS));
        self.notes.push(format!(
            "text, not numbers, in the first data row (line {line}): {}{more}; left out of the \
             table (a column of numbers with a bad cell is still an error)",
            shown.join(", ")
        ));
        self.text_first = (text.iter())
            .map(|&c| {
                let cell = String::from_utf8_lossy(bytes[fields[c].clone()].trim_ascii());
                cell.chars().take(40).collect()
            })
            .collect();
        self.text_columns = text;
    }

    /// The text columns (see [`Self::find_text_columns`]) taken out of the table, before it
    /// is analysed: the names, the columns, the kept values and the time column's index.
    fn drop_text_columns(&mut self) {
        for &c in self.text_columns.iter().rev() {
            self.names.remove(c);
            if !self.written_names.is_empty() {
                self.written_names.remove(c);
            }
            self.columns.remove(c);
            if c < self.kept.len() {
                self.kept.remove(c);
            }
            if let Some(k) = self.stamp_column.filter(|&k| k > c) {
                self.stamp_column = Some(k - 1);
            }
        }
        if let Some(width) = &mut self.width {
            *width -= self.text_columns.len();
        }
        self.text_columns.clear();
    }

    /// The header read again as `names` (see [`names_at_wide_gaps`]), before any row.
    fn regroup_header(&mut self, names: Vec<String>) {
        let n = names.len();
        self.notes.push(format!(
            "the header's names hold single blanks: read at tabs and runs of two or more blanks, \
             as {n} names for the rows' {n} fields"
        ));
        self.names = names;
        self.written_names = Vec::new();
        self.header_text = None;
        self.width = Some(n);
        self.columns = vec![Vec::new(); n];
        self.unique_names();
        self.stamp_column = self.time_column_by_name();
        self.capturing = self.stamp_column.is_some();
    }

    /// Makes repeated header names unique (`gx`, `gx (2)`), saying so in a warning.
    fn unique_names(&mut self) {
        let written = self.names.clone();
        let mut seen = std::collections::HashSet::new();
        let mut renamed = Vec::new();
        for i in 0..self.names.len() {
            if seen.insert(self.names[i].clone()) {
                continue;
            }
            let base = self.names[i].clone();
            let mut k = 2u64;
            let name = loop {
                let candidate = format!("{base} ({k})");
                if !self.names.contains(&candidate) && !seen.contains(&candidate) {
                    break candidate;
                }
                k += 1;
            };
            seen.insert(name.clone());
            renamed.push(format!("column {} `{base}` is now `{name}`", i + 1));
            self.names[i] = name;
        }
        if !renamed.is_empty() {
            self.written_names = written;
            let shown: Vec<&str> = renamed
                .iter()
                .take(LISTED_ROWS)
                .map(String::as_str)
                .collect();
            let more = and_more(renamed.len().saturating_sub(LISTED_ROWS));
            self.notes.push(format!(
                "the header repeats column names; made unique: {}{more}",
                shown.join(", ")
            ));
        }
    }

    fn cell(&mut self, text: &[u8], line: u64, column: usize) -> Result<f64> {
        let trimmed = text.trim_ascii();
        let value = parse_number(trimmed);
        if self.semicolon
            && value.is_some()
            && self.first_point.is_none()
            && trimmed.contains(&b'.')
        {
            self.first_point = Some((line, column + 1, String::from_utf8_lossy(trimmed).into()));
        }
        let value = value.or_else(|| {
            let value = self.semicolon.then(|| decimal_comma(trimmed)).flatten();
            self.decimal_commas += usize::from(value.is_some());
            if value.is_some() && self.first_comma.is_none() {
                self.first_comma =
                    Some((line, column + 1, String::from_utf8_lossy(trimmed).into()));
            }
            value
        });
        value.ok_or_else(|| match std::str::from_utf8(text) {
            // UTF-16 without a BOM is valid UTF-8 with a NUL after every ASCII byte: say so
            // rather than show the cell (the report's case #12).
            _ if text.contains(&0) => Error::InvalidInput {
                what: "io::csv::parse_csv",
                message: format!(
                    "CSV line {line}, column {}: {NUL_BYTES}: the file looks like UTF-16 or \
                     binary, not UTF-8 text (save it as UTF-8)",
                    column + 1
                ),
            },
            Err(_) => Error::NotUtf8 { line },
            Ok(s) => Error::BadCell {
                line,
                column: column + 1,
                name: self.names[column].clone(),
                text: s.chars().take(40).collect(),
            },
        })
    }

    /// A headerless file split at a detected `,` into two columns, integers then digit groups
    /// (`12,5` `0,0123` `1,234.5`), is more likely decimal commas or thousands separators than
    /// two columns: refused, naming the fix.
    fn check_decimal_comma(&self) -> Result<()> {
        self.check_decimal_marks()?;
        if !self.detected_comma || self.first != "first row" || self.columns.len() != 2 {
            return Ok(());
        }
        let [whole, ints, thousands] = comma_flags(&self.columns, self.comma_suspect);
        if whole && (ints || thousands || self.comma_digits) {
            let at = self
                .first_data_line
                .as_ref()
                .map_or(String::new(), |(line, text)| {
                    format!("; line {line} reads `{text}`")
                });
            return Err(Error::InvalidInput {
                what: "io::csv::parse_csv",
                message: format!(
                    "every row has two comma-separated fields, an integer and a digit group \
                     (like `12,5`, `1,25E-3` or `1,234.5`{at}): are these decimal commas or \
                     thousands separators? Write decimals with '.' and no thousands separator \
                     (or separate fields with ';'), or give delimiter ',' to read two columns"
                ),
            });
        }
        Ok(())
    }

    /// A `;`-separated file with decimal commas and decimal points both is refused, naming a
    /// cell of each: `1.000` there may be a thousands separator or a decimal point.
    fn check_decimal_marks(&self) -> Result<()> {
        let (Some((pl, pc, pt)), Some((cl, cc, ct))) = (&self.first_point, &self.first_comma)
        else {
            return Ok(());
        };
        let name = |c: usize| self.names.get(c - 1).map_or("", String::as_str);
        Err(Error::InvalidInput {
            what: "io::csv::parse_csv",
            message: format!(
                "the file mixes decimal marks: CSV line {pl}, column {pc} (`{}`) holds `{pt}` \
                 with a point, line {cl}, column {cc} (`{}`) holds `{ct}` with a comma; the \
                 fields are separated by ';', so a comma is a decimal mark, and a point may then \
                 be a thousands separator: write every number with one decimal mark (and no \
                 thousands separator)",
                name(*pc),
                name(*cc)
            ),
        })
    }

    /// The lines the fast path took (whole lines of `input`): for the decimal-comma checks,
    /// the second field's text of each (a headerless two-column `,` file), and the first cell
    /// with a decimal point (a `;` file). `line` is the line before `input`.
    fn check_fast_lines(&mut self, input: &[u8], separator: Separator, line: u64) {
        let digits = self.comma_digits
            && self.detected_comma
            && self.first == "first row"
            && self.width == Some(2);
        let points = self.semicolon && self.first_point.is_none() && input.contains(&b'.');
        if !digits && !points {
            return;
        }
        for (k, text) in input.split(|&b| b == b'\n').enumerate() {
            let text = text.strip_suffix(b"\r").unwrap_or(text);
            if text.trim_ascii().is_empty() || is_comment_line(text, self.comment) {
                continue;
            }
            if digits && self.comma_digits {
                self.comma_digits = nth_field(text, separator, 1).is_some_and(digit_group);
            }
            if points && self.first_point.is_none() {
                let mut fields = text.split(|&b| b == b';').enumerate();
                if let Some((column, cell)) = fields.find(|(_, f)| f.contains(&b'.')) {
                    let cell = cell.trim_ascii();
                    self.first_point = Some((
                        line + 1 + k as u64,
                        column + 1,
                        String::from_utf8_lossy(cell).into(),
                    ));
                }
            }
            let looking = digits && self.comma_digits || points && self.first_point.is_none();
            if !looking {
                return;
            }
        }
    }

    /// Column `i` whole: after draining, only a kept one (a drained column was not kept because
    /// it cannot be the time column).
    fn whole(&self, i: usize) -> Option<&[f64]> {
        if self.drained > 0 {
            self.kept.get(i)?.as_deref()
        } else {
            self.columns.get(i).map(Vec::as_slice)
        }
    }

    /// The analysis of time column `i`: what it found, whether the column was converted to
    /// seconds from its first stamp, and its unit. Exact integer stamps, when every row has
    /// one, are differenced as integers.
    fn analyse_time_column(
        &self,
        i: usize,
        rows: usize,
        warnings: &mut Vec<String>,
    ) -> Option<(usize, TimeFound, bool, TimeScale)> {
        let (name, t) = (self.names.get(i)?, self.whole(i)?);
        // The column converted to seconds from its first stamp, if it is this one.
        let converted_scale = self
            .scale
            .filter(|s| self.stamp_column == Some(i) && s.unit != 1.0);
        let scale = match converted_scale.or(self.scale.filter(|_| self.stamp_column == Some(i))) {
            Some(scale) => scale,
            None => {
                let first = *t.first()?;
                let (unit, source) = layout_time_unit(&self.names, name, first);
                TimeScale {
                    unit,
                    source,
                    first,
                    first_stamp: None,
                }
            }
        };
        let converted = converted_scale.is_some();
        let exact = converted && self.stamps.len() == rows;
        let mut offsets = Vec::new();
        let found = match scale.first_stamp {
            Some(s0) if exact && offsets.try_reserve_exact(rows).is_ok() => {
                // Integer differences, exact in an f64 below 2^53 units (104 days in ns).
                offsets.extend(self.stamps.iter().map(|&s| stamp_offset(s, s0)));
                analyse_time(name, &offsets, scale.per_second(), scale, warnings)
            }
            _ if converted => analyse_time(name, t, 1.0, scale, warnings),
            _ => analyse_time(name, t, scale.per_second(), scale, warnings),
        };
        if converted {
            let label = unit_label(scale.unit);
            let start = scale.start();
            warnings.push(if offsets.is_empty() {
                format!(
                    "time column `{name}`: given as seconds from its first stamp, {start} {label} \
                     (timeStart); its stamps are not all integers, so its steps come from their \
                     values as floats (exact only below 2^53 {label})"
                )
            } else {
                format!(
                    "time column `{name}`: given as seconds from its first stamp, {start} {label} \
                     (timeStart); its steps are the exact integer differences of the stamps"
                )
            });
        }
        Some((i, found, converted, scale))
    }

    fn into_table(mut self) -> Result<CsvTable> {
        let Some(width) = self.width else {
            return Err(Error::EmptyInput);
        };
        let rows = self.rows();
        if rows == 0 {
            return Err(Error::NoDataRows { columns: width });
        }
        self.check_decimal_comma()?;
        self.drop_text_columns();
        let width = self.width.unwrap_or(width);
        let mut warnings = std::mem::take(&mut self.notes);
        if self.skipped > 0 {
            let lines: Vec<String> = self.skipped_lines.iter().map(u64::to_string).collect();
            let more = and_more(self.skipped - self.skipped_lines.len());
            warnings.push(format!(
                "skipped {} bad row{} (line{} {}{more})",
                self.skipped,
                if self.skipped == 1 { "" } else { "s" },
                if self.skipped == 1 { "" } else { "s" },
                lines.join(", "),
            ));
        }
        if let TimeColumn::Named(name) = &self.time_column {
            if self.time_column_by_name().is_none() {
                return Err(Error::InvalidOption {
                    name: "time_column".into(),
                    message: format!(
                        "no column is named {name:?} (columns: {})",
                        self.names.join(", ")
                    ),
                });
            }
        }
        self.convert_time();
        // The columns whole: after draining, only the kept ones (a drained column was not kept
        // because it cannot be the time column).
        let drained = self.drained > 0;
        if drained {
            for (kept, column) in self.kept.iter_mut().zip(&self.columns) {
                if let Some(values) = kept {
                    values.extend_from_slice(column);
                }
            }
        }
        let whole = |i: usize| self.whole(i);
        let time_column = match &self.time_column {
            TimeColumn::ByName | TimeColumn::Named(_) => self.time_column_by_name(),
            TimeColumn::FirstIncreasing => (0..width).position(|i| {
                whole(i).is_some_and(|c| c.len() >= 2 && c.windows(2).all(|w| w[1] > w[0]))
            }),
            TimeColumn::Off => None,
        };
        let found = time_column.and_then(|i| self.analyse_time_column(i, rows, &mut warnings));
        let written = if self.written_names.is_empty() {
            &self.names
        } else {
            &self.written_names
        };
        let detected = imu::detect(
            written,
            found.and_then(|(i, f, converted, _)| Some((i, if converted { "s" } else { f.unit? }))),
            other_time_unit,
            self.semicolon,
            self.file_name.as_deref(),
        );
        warnings.extend(detected.warnings);
        if self.decimal_commas > 0 {
            warnings.push(format!(
                "{} cells had a decimal comma (`0,5`) and were read as decimals: the fields are \
                 separated by ';', so a comma can only be a decimal mark",
                self.decimal_commas
            ));
        }
        Ok(CsvTable {
            columns: self.names,
            data: self.columns,
            rows,
            sample_rate: found.and_then(|(_, f, _, _)| f.rate),
            time_column,
            warnings,
            info: detected.info,
            layout: detected.layout,
            time_unit: found.and_then(|(_, f, _, _)| f.unit),
            time_unit_source: found.map(|(_, f, _, _)| f.source.label()),
            time_step: found.and_then(|(_, f, _, _)| f.step),
            time_step_written: found.and_then(|(_, f, _, _)| f.step_written),
            time_start: found.and_then(|(_, _, converted, scale)| converted.then(|| scale.start())),
        })
    }
}

/// The decimal-comma flags (see `TableBuilder::comma_suspect`) updated with two columns.
fn comma_flags(columns: &[Vec<f64>], flags: [bool; 3]) -> [bool; 3] {
    let integer = |v: &f64| v.fract() == 0.0;
    let (Some(a), Some(b)) = (columns.first(), columns.get(1)) else {
        return [false; 3];
    };
    [
        flags[0] && a.iter().all(integer),
        flags[1] && b.iter().all(|v| *v >= 0.0 && integer(v)),
        flags[2] && b.iter().all(|v| (100.0..1000.0).contains(v)),
    ]
}

/// Digits with an optional exponent (`5`, `234E-3`): the text after a decimal comma.
fn digit_group(text: &[u8]) -> bool {
    let digits = |t: &[u8]| !t.is_empty() && t.iter().all(u8::is_ascii_digit);
    let text = text.trim_ascii();
    match text.iter().position(|&b| b == b'e' || b == b'E') {
        None => digits(text),
        Some(e) => {
            let exponent = &text[e + 1..];
            let exponent = (exponent.strip_prefix(b"+"))
                .or(exponent.strip_prefix(b"-"))
                .unwrap_or(exponent);
            digits(&text[..e]) && digits(exponent)
        }
    }
}

/// A number written with a decimal comma (`-0,5`, `1,25e-3`; one comma, no point), or `None`.
fn decimal_comma(text: &[u8]) -> Option<f64> {
    let comma = text.iter().position(|&b| b == b',')?;
    if text.iter().filter(|&&b| b == b',').count() != 1 || text.contains(&b'.') {
        return None;
    }
    let digit = |i: Option<usize>| i.and_then(|i| text.get(i)).is_some_and(u8::is_ascii_digit);
    if !digit(comma.checked_sub(1)) || !digit(Some(comma + 1)) {
        return None;
    }
    let mut point = text.to_vec();
    point[comma] = b'.';
    parse_number(&point)
}

/// Whether a cell starts as a number does (a digit, a sign or a decimal mark), or is empty: no
/// text then (`12abc`, `1,2.5` are bad numbers, not text).
fn starts_like_a_number(cell: &[u8]) -> bool {
    matches!(
        cell.first(),
        None | Some(b'0'..=b'9' | b'+' | b'-' | b'.' | b',')
    )
}

/// A non-finite number as a CSV writer prints it: `NaN`, `inf`, `-Infinity`, … (any case).
fn is_non_finite(text: &[u8]) -> bool {
    fast_float2::parse::<f64, _>(text).is_ok_and(|v: f64| !v.is_finite())
}

/// A finite number, or `None`.
fn parse_number(text: &[u8]) -> Option<f64> {
    fast_float2::parse::<f64, _>(text)
        .ok()
        .filter(|v: &f64| v.is_finite())
}

/// For a column named like time that is not the time column: `Some(unit)` (the unit its name
/// gives, if any); `None` for other names.
fn other_time_unit(name: &str) -> Option<Option<&'static str>> {
    if !is_time_name(name) {
        return None;
    }
    let lower = name.trim().to_ascii_lowercase();
    if lower.starts_with("seconds") {
        return Some(Some("s"));
    }
    Some(match unit_of_name(name) {
        NameUnit::Known(unit) => Some(unit_label(unit)),
        NameUnit::Unknown | NameUnit::Absent => None,
    })
}

fn is_time_name(name: &str) -> bool {
    if names_a_temperature(name) {
        return false;
    }
    let base = name
        .split(['[', '('])
        .next()
        .unwrap_or(name)
        .trim()
        .to_ascii_lowercase();
    let stem = UNIT_SUFFIXES
        .iter()
        .find_map(|(suffix, _)| base.strip_suffix(suffix))
        .unwrap_or(&base);
    TIME_NAMES.contains(&base.as_str())
        || TIME_NAMES.contains(&stem)
        || ROS_NS_TIME_NAMES.contains(&base.as_str())
}

/// Whether a name's bracketed unit is a temperature (`T [degC]`, `T (K)`): such a `T` is no time.
fn names_a_temperature(name: &str) -> bool {
    let lower = name.trim().to_lowercase();
    lower.find(['[', '(']).is_some_and(|open| {
        let unit = lower[open + 1..].trim_end_matches([']', ')', ' ']).trim();
        matches!(
            unit,
            "degc" | "°c" | "deg c" | "c" | "celsius" | "k" | "kelvin" | "degf" | "°f" | "f"
        )
    })
}

/// Suffixes of time-column names that give the unit, and its length in seconds.
const UNIT_SUFFIXES: [(&str, f64); 9] = [
    ("_msec", 1e-3),
    ("_usec", 1e-6),
    ("_nsec", 1e-9),
    ("_secs", 1.0),
    ("_sec", 1.0),
    ("_ms", 1e-3),
    ("_us", 1e-6),
    ("_ns", 1e-9),
    ("_s", 1.0),
];

/// Time-column names that are a unit themselves (seconds).
const SECONDS_NAMES: [&str; 5] = [
    "sec",
    "secs",
    "seconds",
    "seconds_elapsed",
    "elapsed_seconds",
];

/// The unit a time column's name states.
#[derive(Debug, Clone, Copy, PartialEq)]
enum NameUnit {
    /// A time unit, in seconds.
    Known(f64),
    /// A unit in brackets that is not a time unit the reader knows (`time [fortnights]`).
    Unknown,
    /// The name gives no unit.
    Absent,
}

/// The unit a time column's name states (`[ms]`, `(us)`, `[µs]`, `[min]`, `[h]`, `time_ns`;
/// ROS's `%time` and `field.header.stamp` are ns).
fn unit_of_name(name: &str) -> NameUnit {
    let lower = name.trim().to_lowercase();
    if ROS_NS_TIME_NAMES.contains(&lower.as_str()) {
        return NameUnit::Known(1e-9);
    }
    if SECONDS_NAMES.contains(&lower.as_str()) {
        return NameUnit::Known(1.0);
    }
    if let Some(open) = lower.find(['[', '(']) {
        let unit = lower[open + 1..].trim_end_matches([']', ')', ' ']).trim();
        return match unit {
            "s" | "sec" | "secs" | "second" | "seconds" => NameUnit::Known(1.0),
            "ms" | "msec" | "msecs" => NameUnit::Known(1e-3),
            "us" | "µs" | "μs" | "usec" | "usecs" => NameUnit::Known(1e-6),
            "ns" | "nsec" | "nsecs" => NameUnit::Known(1e-9),
            "min" | "mins" | "minute" | "minutes" => NameUnit::Known(60.0),
            "h" | "hr" | "hrs" | "hour" | "hours" => NameUnit::Known(3600.0),
            _ => NameUnit::Unknown,
        };
    }
    UNIT_SUFFIXES
        .iter()
        .find(|(suffix, _)| lower.ends_with(suffix))
        .map_or(NameUnit::Absent, |&(_, unit)| NameUnit::Known(unit))
}

/// ROS `rostopic echo -p` CSVs: the receive time and the message's stamp, both ns since 1970.
const ROS_NS_TIME_NAMES: [&str; 2] = ["%time", "field.header.stamp"];

/// Where a time column's unit came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum UnitSource {
    /// The name gives it.
    Name,
    /// The first value can only be a count since 1970 in this unit.
    Epoch,
    /// The file's layout defines it (PX4's `ulog2csv`: `timestamp` in µs).
    Layout,
    /// Nothing gives it: seconds (the caller should confirm it).
    Assumed,
    /// The name gives a unit that is not a time unit, or the first value is too large for
    /// seconds and no date from 2000 to 2100 in ms, µs or ns: the stamps are kept as written
    /// and no rate is derived (the caller must ask).
    Unknown,
}

impl UnitSource {
    /// As the API gives it (`timeUnitSource`).
    fn label(self) -> &'static str {
        match self {
            UnitSource::Name => "name",
            UnitSource::Epoch => "magnitude",
            UnitSource::Layout => "layout",
            UnitSource::Assumed => "assumed",
            UnitSource::Unknown => "unknown",
        }
    }
}

/// The label of a unit given in seconds.
fn unit_label(unit: f64) -> &'static str {
    [
        (1e-3, "ms"),
        (1e-6, "us"),
        (1e-9, "ns"),
        (60.0, "min"),
        (3600.0, "h"),
    ]
    .into_iter()
    .find(|&(u, _)| u == unit)
    .map_or("s", |(_, label)| label)
}

/// The unit of a time column (seconds per unit): from its name, else from the magnitude of its
/// first value when that is a date from 2000 to 2100 counted since 1970 in ns, µs or ms, else
/// seconds (assumed) when the value is plausible as seconds, else unknown.
fn time_unit(name: &str, t0: f64) -> (f64, UnitSource) {
    match unit_of_name(name) {
        NameUnit::Known(unit) => return (unit, UnitSource::Name),
        NameUnit::Unknown => return (1.0, UnitSource::Unknown),
        NameUnit::Absent => {}
    }
    // Seconds since 1970 of 2000-01-01 and 2100-01-01: the dates a count since 1970 may be.
    // Before, any first stamp from 1e11 was taken as ms since 1970 (a date in 1973): µs since
    // boot after 28 h were read as ms.
    const FROM: f64 = 946_684_800.0;
    const UNTIL: f64 = 4_102_444_800.0;
    for (unit, per_second) in [(1e-3, 1e3), (1e-6, 1e6), (1e-9, 1e9)] {
        if (FROM * per_second..UNTIL * per_second).contains(&t0) {
            return (unit, UnitSource::Epoch);
        }
    }
    // Seconds below 1e11 (3 000 years) are plausible (and negative ones, no count since 1970);
    // more is no unit the reader can tell.
    if t0 < 1e11 {
        (1.0, UnitSource::Assumed)
    } else {
        (1.0, UnitSource::Unknown)
    }
}

/// The unit of time column `name` whose first value is `t0` ([`time_unit`]), or the one the
/// layout of the header `names` defines for it: PX4's `ulog2csv` writes `timestamp` in µs since
/// boot.
fn layout_time_unit(names: &[String], name: &str, t0: f64) -> (f64, UnitSource) {
    if name.trim().eq_ignore_ascii_case("timestamp") && imu::is_px4(names) {
        return (1e-6, UnitSource::Layout);
    }
    time_unit(name, t0)
}

/// `s − s0` as the nearest f64: in i64 when it fits (one conversion instruction; i128 → f64 is
/// a library call in wasm), else in i128.
#[inline]
fn stamp_offset(s: i64, s0: i64) -> f64 {
    match s.checked_sub(s0) {
        Some(d) => d as f64,
        None => (i128::from(s) - i128::from(s0)) as f64,
    }
}

/// An integer as a CSV writes it (an optional sign, then digits), exactly, when it fits an
/// `i64`; anything else (a point, an exponent, blanks) is `None`.
fn parse_integer(text: &[u8]) -> Option<i64> {
    let (negative, digits) = match text {
        [b'-', rest @ ..] => (true, rest),
        [b'+', rest @ ..] => (false, rest),
        _ => (false, text),
    };
    if digits.is_empty() {
        return None;
    }
    // Nineteen digits cannot overflow a u64 (10^19 < 2^64): no check per digit there (a ns
    // epoch stamp has 19; this runs once a row), and no i128 (a library call in wasm); the
    // rest, and the i64 range, are checked in i128.
    let (head, tail) = digits.split_at(digits.len().min(19));
    let mut value: u64 = 0;
    for &b in head {
        let digit = b.wrapping_sub(b'0');
        if digit > 9 {
            return None;
        }
        value = value * 10 + u64::from(digit);
    }
    let mut value = i128::from(value);
    for &b in tail {
        let digit = b.wrapping_sub(b'0');
        if digit > 9 || value > i128::from(i64::MAX) {
            return None;
        }
        value = value * 10 + i128::from(digit);
    }
    i64::try_from(if negative { -value } else { value }).ok()
}

/// The names of a header split at tabs and at runs of two or more spaces, when that gives
/// exactly `n` names: `time [s]  gyro x` is two names, not four.
fn names_at_wide_gaps(text: &str, n: usize) -> Option<Vec<String>> {
    let names: Vec<String> = text
        .split('\t')
        .flat_map(|part| part.split("  "))
        .map(str::trim)
        .filter(|name| !name.is_empty())
        .map(str::to_owned)
        .collect();
    (names.len() == n).then_some(names)
}

/// Field `k` of a line without its line end (fields between `separator`s, or between runs of
/// blanks, leading blanks ignored), as the fast path splits it.
fn nth_field(line: &[u8], separator: Separator, k: usize) -> Option<&[u8]> {
    match separator {
        // Fields are short: a plain loop beats a search call per field.
        Separator::Byte(b) => {
            let mut rest = line;
            for _ in 0..k {
                rest = &rest[rest.iter().position(|&c| c == b)? + 1..];
            }
            Some(&rest[..rest.iter().position(|&c| c == b).unwrap_or(rest.len())])
        }
        Separator::Whitespace => line
            .split(u8::is_ascii_whitespace)
            .filter(|f| !f.is_empty())
            .nth(k),
    }
}

fn six_digits(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let decimals = (5 - x.abs().log10().floor() as i64).clamp(0, 20) as usize;
    let text = format!("{x:.decimals$}");
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        text
    }
}

/// The words of a cell's error for NUL bytes in it.
const NUL_BYTES: &str = "NUL (zero) bytes";

/// The errors of one row that `onBadRow: 'skip'` skips: a cell that is not a number (NUL bytes
/// in it included), a row of another width, bytes that are not UTF-8.
fn is_bad_row(e: &Error) -> bool {
    match e {
        Error::BadCell { .. } | Error::RaggedRow { .. } | Error::NotUtf8 { .. } => true,
        Error::InvalidInput { message, .. } => message.contains(NUL_BYTES),
        _ => false,
    }
}

/// What the time analysis found.
#[derive(Debug, Clone, Copy)]
struct TimeFound {
    rate: Option<f64>,
    /// The unit of the stamps as the file writes them (`None`: not known).
    unit: Option<&'static str>,
    /// Mean step, s.
    step: Option<f64>,
    /// Where the unit came from.
    source: UnitSource,
    /// When the unit is assumed or unknown: the mean step as written, when the steps give a
    /// rate (the caller's unit u then gives the rate u⁻¹ / this).
    step_written: Option<f64>,
}

/// The unit of a time column's stamps, decided once from its name or first value.
#[derive(Debug, Clone, Copy, PartialEq)]
struct TimeScale {
    /// Seconds per unit.
    unit: f64,
    source: UnitSource,
    /// The first stamp as read (a float).
    first: f64,
    /// The first stamp, exactly, when it is an integer.
    first_stamp: Option<i64>,
}

impl TimeScale {
    /// Units per second, exactly for s, ms, µs, ns (1, 1e3, 1e6, 1e9); 1/60 and 1/3600 for
    /// minutes and hours.
    fn per_second(self) -> f64 {
        if self.unit < 1.0 {
            (1.0 / self.unit).round()
        } else {
            1.0 / self.unit
        }
    }

    /// `units` of this unit in seconds (a division by an exact integer below 1 s, a
    /// multiplication by an exact integer above).
    fn seconds(self, units: f64) -> f64 {
        if self.unit < 1.0 {
            units / self.per_second()
        } else {
            units * self.unit
        }
    }

    /// The first stamp as written: exactly when it is an integer.
    fn start(self) -> String {
        match self.first_stamp {
            Some(stamp) => stamp.to_string(),
            None => self.first.to_string(),
        }
    }
}

/// The mean step and rate (for an increasing column without gaps) of a time column whose values
/// `t` are in `t_per_second` units a second; warnings for anything odd, and one that states the
/// unit (of `scale`), where it came from, and the mean step (the evidence the page shows).
fn analyse_time(
    name: &str,
    t: &[f64],
    t_per_second: f64,
    scale: TimeScale,
    warnings: &mut Vec<String>,
) -> TimeFound {
    let label = unit_label(scale.unit);
    let unknown = scale.source == UnitSource::Unknown;
    let mut found = TimeFound {
        rate: None,
        unit: (!unknown).then_some(label),
        step: None,
        source: scale.source,
        step_written: None,
    };
    if let ([first, .., last], n) = (t, t.len()) {
        found.step = Some(span_step(*first, *last, n) / t_per_second);
        found.rate = mean_step(name, t, t_per_second, warnings).map(|step| t_per_second / step);
        // Steps of 1e-320 s give a rate of ∞, an overflowing one 0: no rate exists in f64
        // (the report's cases #101, #102 returned them as the rate).
        if let Some(rate) = found.rate.filter(|r| !(r.is_finite() && *r > 0.0)) {
            warnings.push(format!(
                "time column `{name}`: its mean step gives a sample rate of {rate} Hz, which \
                 is not a usable rate; no sample rate was derived"
            ));
            found.rate = None;
        }
    }
    if matches!(scale.source, UnitSource::Assumed | UnitSource::Unknown) {
        // Read as written (t_per_second is 1): the step is in the file's own unit.
        found.step_written = found.rate.and(found.step);
    }
    if unknown {
        let step = found.step.map_or(String::new(), |step| {
            format!(
                "; mean step {} in the file's unit (in s: {} Hz, ms: {} Hz, µs: {} Hz, ns: {} Hz)",
                six_digits(step),
                six_digits(1.0 / step),
                six_digits(1e3 / step),
                six_digits(1e6 / step),
                six_digits(1e9 / step)
            )
        });
        let t0 = scale.first;
        warnings.push(match unit_of_name(name) {
            NameUnit::Unknown => format!(
                "time column `{name}`: its name gives a unit that is not a time unit the reader \
                 knows (s, ms, us, ns, min, h): the stamps are kept as written and no sample \
                 rate was derived{step}; give the unit (`time [ms]`) or the rate"
            ),
            _ => format!(
                "time column `{name}` names no unit, and its first value {t0:e} is too large \
                 for seconds and no date from 2000 to 2100 counted since 1970 in ms, µs or ns: \
                 the stamps are kept as written and no sample rate was derived{step}; give the \
                 unit (`{name} [us]`) or the rate"
            ),
        });
        found.step = None;
        found.rate = None;
        return found;
    }
    let step = match (found.step, found.rate) {
        (Some(step), Some(rate)) => {
            format!(
                "; mean step {} s ({} Hz)",
                six_digits(step),
                six_digits(rate)
            )
        }
        (Some(step), None) => format!("; mean step {} s", six_digits(step)),
        _ => String::new(),
    };
    let t0 = scale.first;
    warnings.push(match scale.source {
        UnitSource::Name => format!("time column `{name}`: in {label} (its name says so){step}"),
        UnitSource::Epoch => format!(
            "time column `{name}` names no unit; its first value {t0:e} is a count since 1970 \
             in {label} (a date from 2000 to 2100), so it was read in {label}{step}; put the \
             unit in the name (`{name} [s]`) to choose it"
        ),
        UnitSource::Layout => format!(
            "time column `{name}`: in {label}, as PX4's ulog2csv writes it (µs since boot){step}"
        ),
        // (An unknown unit was said above.)
        UnitSource::Assumed | UnitSource::Unknown => format!(
            "time column `{name}` names no unit: read in seconds (assumed: confirm it){step}; \
             put the unit in the name (`{name} [ms]`) if it is not seconds"
        ),
    });
    if let Some(rate) = found.rate.filter(|r| !(1e-3..=1e6).contains(r)) {
        warnings.push(format!(
            "the sample rate from time column `{name}` is {rate} Hz, outside 1e-3 … 1e6 Hz: is \
             the time unit right? (give it in the name, e.g. `time [ms]`)"
        ));
    }
    found
}

/// `(last − first) / (n − 1)`, without overflowing where the span leaves f64 but the mean
/// step does not (time stamps from −1.7e308 to 1.7e308).
fn span_step(first: f64, last: f64, n: usize) -> f64 {
    let k = (n - 1) as f64;
    let plain = (last - first) / k;
    if plain.is_finite() {
        plain
    } else {
        last / k - first / k
    }
}

/// The mean step in the unit of `t` (`t_per_second` of them a second), of an increasing column
/// without gaps; the warnings give steps in seconds.
fn mean_step(name: &str, t: &[f64], t_per_second: f64, warnings: &mut Vec<String>) -> Option<f64> {
    let mean_step = span_step(t[0], t[t.len() - 1], t.len());
    // The common case in one pass: when every step is within 1 % of the smallest, the median is
    // too, so there is no gap and no irregular step to report.
    let (min, max) = t
        .windows(2)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), w| {
            let s = w[1] - w[0];
            (lo.min(s), hi.max(s))
        });
    if min > 0.0 && max <= 1.01 * min {
        return Some(mean_step);
    }
    let mut steps: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    let backwards = Rows::where_step(&steps, |s| s <= 0.0);
    if backwards.count > 0 {
        warnings.push(format!(
            "time column `{name}` does not increase at {backwards}; no sample rate was derived"
        ));
        return None;
    }
    let median = {
        // O(n) selection on a copy; `steps` keeps its order for the row numbers.
        let mut sorted = steps.clone();
        let middle = sorted.len() / 2;
        *sorted.select_nth_unstable_by(middle, f64::total_cmp).1
    };
    let gaps = Rows::where_step(&steps, |s| s > 1.5 * median);
    if gaps.count > 0 {
        warnings.push(format!(
            "time column `{name}` has gaps (a step over 1.5 × the median step {} s) at \
             {gaps}; no sample rate was derived",
            six_digits(median / t_per_second)
        ));
        return None;
    }
    let irregular = Rows::where_step(&steps, |s| (s - median).abs() > 0.01 * median);
    if irregular.count > 0 {
        for s in &mut steps {
            *s = (*s - median).abs() / median;
        }
        let worst = steps.iter().copied().fold(0.0, f64::max);
        warnings.push(format!(
            "time column `{name}` has irregular steps (up to {:.1} % off the median) at \
             {irregular}; the sample rate is 1 / mean step",
            100.0 * worst
        ));
    }
    Some(mean_step)
}

/// The data rows where something holds: the first few, and how many in all.
struct Rows {
    first: Vec<usize>,
    count: usize,
}

impl Rows {
    /// Rows whose step from the previous row satisfies `pred` (step k ends at data row k + 2).
    fn where_step(steps: &[f64], pred: impl Fn(f64) -> bool) -> Rows {
        let mut rows = Rows {
            first: Vec::new(),
            count: 0,
        };
        for (k, &s) in steps.iter().enumerate() {
            if pred(s) {
                rows.count += 1;
                if rows.first.len() < LISTED_ROWS {
                    rows.first.push(k + 2);
                }
            }
        }
        rows
    }
}

impl std::fmt::Display for Rows {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let shown: Vec<String> = self.first.iter().map(usize::to_string).collect();
        let noun = if self.count == 1 { "row" } else { "rows" };
        write!(f, "{noun} {}", shown.join(", "))?;
        if self.count > self.first.len() {
            write!(f, " and {} more", self.count - self.first.len())?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integers_are_read_exactly_to_the_ends_of_i64() {
        assert_eq!(
            parse_integer(b"1700000000002500000"),
            Some(1_700_000_000_002_500_000)
        );
        assert_eq!(parse_integer(b"-9223372036854775808"), Some(i64::MIN));
        assert_eq!(parse_integer(b"+9223372036854775807"), Some(i64::MAX));
        assert_eq!(parse_integer(b"9223372036854775808"), None);
        assert_eq!(parse_integer(b"-9223372036854775809"), None);
        assert_eq!(parse_integer(&[b'7'; 400]), None);
        assert_eq!(parse_integer(b"000000000000000000000042"), Some(42));
        for bad in [&b""[..], b"-", b"12a", b"1.0", b" 1", b"1e3"] {
            assert_eq!(parse_integer(bad), None, "{bad:?}");
        }
    }

    fn parse(text: &str) -> Result<CsvTable> {
        parse_csv(text.as_bytes(), CsvOptions::default())
    }

    #[test]
    fn header_and_columns() {
        let t = parse("Gyro X [deg/h],Gyro Y [deg/h]\n1,2\n3,4.5\n").unwrap();
        assert_eq!(t.columns, ["Gyro X [deg/h]", "Gyro Y [deg/h]"]);
        assert_eq!(t.data, vec![vec![1.0, 3.0], vec![2.0, 4.5]]);
        assert_eq!(t.rows, 2);
        assert_eq!(t.sample_rate, None);
    }

    /// A rate of ∞ or 0 from the time stamps is no rate; a span that overflows while the mean
    /// step does not still gives one (the report's cases #101, #102).
    #[test]
    fn time_steps_beyond_f64_give_no_rate_or_the_right_one() {
        let tiny = parse("t,x\n0,1\n1e-320,2\n2e-320,3\n3e-320,4\n").unwrap();
        assert_eq!(tiny.sample_rate, None);
        assert!(
            tiny.warnings
                .iter()
                .any(|w| w.contains("no sample rate was derived")),
            "{:?}",
            tiny.warnings
        );
        // Read in seconds: a first stamp of -1.7e308 is no count since 1970.
        let wide = parse("t,x\n-1.7e308,1\n0,2\n1.7e308,3\n").unwrap();
        let rate = wide.sample_rate.unwrap();
        assert!(
            (rate * 1.7e308 - 1.0).abs() < 1e-9,
            "{rate:e} {:?}",
            wide.warnings
        );
    }

    /// UTF-16 text without a BOM is named as such, not shown as a cell with NUL bytes.
    #[test]
    fn nul_bytes_are_named_as_utf16_or_binary() {
        let e = parse_csv(&[0x31, 0, 0x0a, 0, 0x32, 0, 0x0a, 0], CsvOptions::default())
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("NUL (zero) bytes") && e.contains("UTF-16"),
            "{e}"
        );
        // A row with a stray NUL is a bad row like any other: skipped when asked.
        let options = CsvOptions {
            on_bad_row: BadRows::Skip,
            ..CsvOptions::default()
        };
        let t = parse_csv(b"x\n1\n2\x00\n3\n", options).unwrap();
        assert_eq!(t.data, vec![vec![1.0, 3.0]]);
    }

    /// A comment character that is the delimiter would drop rows with an empty first field.
    #[test]
    fn a_comment_equal_to_the_delimiter_is_refused() {
        let options = CsvOptions {
            comment: Some(b','),
            delimiter: Some(Delimiter::Byte(b',')),
            ..CsvOptions::default()
        };
        let e = parse_csv(b",x\n1,2\n", options).unwrap_err();
        assert!(
            matches!(&e, Error::InvalidOption { name, message } if name == "comment" && message.contains("also the delimiter")),
            "{e}"
        );
    }

    #[test]
    fn headerless_gets_col_names() {
        let t = parse("1;2\n3;4\n").unwrap();
        assert_eq!(t.columns, ["col1", "col2"]);
        assert_eq!(t.data[1], vec![2.0, 4.0]);
    }

    #[test]
    fn bom_crlf_comments_blank_lines_quotes() {
        let t = parse(
            "\u{feff}# logger v2\r\n\"t\",\"x\"\r\n\r\n0,\"1.5\"\r\n# pause\r\n0.5,-2e-3\r\n",
        )
        .unwrap();
        assert_eq!(t.columns, ["t", "x"]);
        assert_eq!(t.data[1], vec![1.5, -2e-3]);
        assert_eq!(t.sample_rate, Some(2.0));
    }

    #[test]
    fn whitespace_aligned_columns() {
        let t = parse("  time    gx      gy\n 0.00  1.0  \t 2.0\n 0.01  3.0    4.0").unwrap();
        assert_eq!(t.columns, ["time", "gx", "gy"]);
        assert_eq!(t.data[2], vec![2.0, 4.0]);
        assert!((t.sample_rate.unwrap() - 100.0).abs() < 1e-9);
    }

    #[test]
    fn bad_cell_names_line_column_and_text() {
        let err = parse("t,x\n0,1\n# note\n1,abc\n").unwrap_err();
        assert_eq!(
            err,
            Error::BadCell {
                line: 4,
                column: 2,
                name: "x".into(),
                text: "abc".into()
            }
        );
        assert_eq!(
            err.to_string(),
            "CSV line 4, column 2 (x): expected a number, found \"abc\""
        );
    }

    #[test]
    fn bad_cell_on_last_line_without_newline_and_after_crlf() {
        let err = parse("x\r\n1\r\n2\r\nnan?").unwrap_err();
        assert!(matches!(err, Error::BadCell { line: 4, .. }), "{err}");
    }

    #[test]
    fn empty_and_non_finite_cells_are_bad() {
        assert!(matches!(
            parse("a,b\n1,\n2,3\n").unwrap_err(),
            Error::BadCell {
                line: 2,
                column: 2,
                ..
            }
        ));
        assert!(matches!(
            parse("a\ninf\n").unwrap_err(),
            Error::BadCell { line: 2, .. }
        ));
    }

    #[test]
    fn ragged_rows_empty_input_and_header_only() {
        assert_eq!(
            parse("a,b\n1,2\n3\n").unwrap_err(),
            Error::RaggedRow {
                line: 3,
                found: 1,
                expected: 2,
                first: "header"
            }
        );
        assert_eq!(parse("").unwrap_err(), Error::EmptyInput);
        assert_eq!(
            parse("\u{feff}\n# only a comment\n\n").unwrap_err(),
            Error::EmptyInput
        );
        assert_eq!(
            parse("a,b\n").unwrap_err(),
            Error::NoDataRows { columns: 2 }
        );
    }

    #[test]
    fn trailing_delimiter_is_not_a_column() {
        let t = parse("a,b,\n1,2,\n3,4\n").unwrap();
        assert_eq!(t.columns, ["a", "b"]);
        assert_eq!(t.data[0], vec![1.0, 3.0]);
    }

    #[test]
    fn non_utf8_header_is_an_error() {
        let err = parse_csv(b"a,\xff\xfe\n1,2\n", CsvOptions::default()).unwrap_err();
        assert_eq!(err, Error::NotUtf8 { line: 1 });
    }

    #[test]
    fn explicit_options_override_detection() {
        let options = CsvOptions {
            delimiter: Some(Delimiter::Byte(b'|')),
            header: Some(false),
            comment: None,
            ..CsvOptions::default()
        };
        let t = parse_csv(b"1|2\n3|4\n", options).unwrap();
        assert_eq!(t.columns, ["col1", "col2"]);
        assert_eq!(t.data[0], vec![1.0, 3.0]);
        assert!(Delimiter::from_name("ab").is_err());
        assert_eq!(Delimiter::from_name("tab").unwrap(), Delimiter::Byte(b'\t'));
    }

    #[test]
    fn time_column_warnings_name_rows() {
        let t = parse("time [s],x\n0,1\n1,1\n2,1\n5,1\n6,1\n").unwrap();
        assert_eq!(t.time_column, Some(0));
        assert_eq!(t.sample_rate, None);
        // The gaps, then the time unit's evidence, then the bare axis `x`.
        assert_eq!(t.warnings.len(), 3, "{:?}", t.warnings);
        assert!(
            t.warnings[0].contains("gaps") && t.warnings[0].contains("row 4"),
            "{:?}",
            t.warnings
        );

        let t = parse("t,x\n0,1\n1,1\n0.5,1\n").unwrap();
        assert_eq!(t.sample_rate, None);
        assert!(
            t.warnings[0].contains("does not increase at row 3"),
            "{:?}",
            t.warnings
        );

        let t = parse("t,x\n0,1\n0.1,1\n0.205,1\n0.3,1\n").unwrap();
        assert!((t.sample_rate.unwrap() - 10.0).abs() < 1e-9);
        assert!(t.warnings[0].contains("irregular"), "{:?}", t.warnings);
    }

    #[test]
    fn bad_rows_can_be_skipped_and_are_counted() {
        let options = CsvOptions {
            on_bad_row: BadRows::Skip,
            ..CsvOptions::default()
        };
        let t = parse_csv(b"a,b\n1,2\n3,x\n4\n5,6\n", options).unwrap();
        assert_eq!(t.data, vec![vec![1.0, 5.0], vec![2.0, 6.0]]);
        assert_eq!(t.warnings, ["skipped 2 bad rows (lines 3, 4)"]);
    }

    #[test]
    fn time_column_by_name_by_monotonicity_or_off() {
        let text = b"x,tick\n5,0\n4,2\n3,4\n";
        let t = parse_csv(text, CsvOptions::default()).unwrap();
        assert_eq!((t.time_column, t.sample_rate), (None, None));
        let first = CsvOptions {
            time_column: TimeColumn::FirstIncreasing,
            ..CsvOptions::default()
        };
        let t = parse_csv(text, first).unwrap();
        assert_eq!((t.time_column, t.sample_rate), (Some(1), Some(0.5)));
        let named = CsvOptions {
            time_column: TimeColumn::Named("tick".into()),
            ..CsvOptions::default()
        };
        assert_eq!(parse_csv(text, named).unwrap().time_column, Some(1));
        let missing = CsvOptions {
            time_column: TimeColumn::Named("t".into()),
            ..CsvOptions::default()
        };
        let e = parse_csv(text, missing).unwrap_err();
        assert!(e.to_string().contains("no column is named \"t\""), "{e}");
        let off = CsvOptions {
            time_column: TimeColumn::Off,
            ..CsvOptions::default()
        };
        assert_eq!(
            parse_csv(b"t,x\n0,1\n1,2\n", off).unwrap().sample_rate,
            None
        );
    }

    #[test]
    fn a_temperature_named_t_is_no_time() {
        let t = parse_csv(
            b"T [degC],gx\n25.1,1\n25.0,2\n25.2,3\n",
            CsvOptions::default(),
        )
        .unwrap();
        assert_eq!(t.time_column, None);
        let t = parse_csv(b"t,T (K),gx\n0,298.1,1\n1,298.0,2\n", CsvOptions::default()).unwrap();
        assert_eq!(t.time_column, Some(0));
        assert_eq!(t.sample_rate, Some(1.0));
        // A time unit in the brackets keeps `T` a time column.
        let t = parse_csv(b"T [s],gx\n0,1\n0.5,2\n1,3\n", CsvOptions::default()).unwrap();
        assert_eq!((t.time_column, t.sample_rate), (Some(0), Some(2.0)));
    }

    #[test]
    fn size_hint_reserves_once() {
        let mut text = String::from("t,x\n");
        for i in 0..40_000 {
            text.push_str(&format!("{i:06},{}\n", i % 7));
        }
        let t = parse_csv(text.as_bytes(), CsvOptions::default()).unwrap();
        assert_eq!(t.rows, 40_000);
        // Doubling would leave 65536; the estimate from the first rows is a little over.
        let capacity = t.data[1].capacity();
        assert!((40_000..=42_000).contains(&capacity), "capacity {capacity}");
    }

    #[test]
    fn errors_stick_after_the_first() {
        let mut p = CsvParser::new(CsvOptions::default());
        p.push(b"a\n1\nx\n").unwrap_err();
        assert!(matches!(
            p.push(b"2\n").unwrap_err(),
            Error::BadCell { line: 3, .. }
        ));
        assert!(matches!(
            p.finish().unwrap_err(),
            Error::BadCell { line: 3, .. }
        ));
    }
}
