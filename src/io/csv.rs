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
//! - cells parsed with `fast-float2`; a cell that is not a finite number is an error naming its
//!   line, column and text.
//!
//! A column named like time (`t`, `time`, `timestamp`, `seconds`, … with an optional unit such as
//! `time [s]`) gives `sample_rate` = 1 / mean step when it increases without gaps; steps that are
//! irregular, gaps (a step over 1.5 × the median) and non-increasing time are reported in
//! `warnings` with their data-row numbers (1-based, header not counted).

use std::ops::Range;

use crate::error::{Error, Result};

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
            s if s.len() == 1 && s.is_ascii() && s != "\"" && s != "\n" && s != "\r" => {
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

/// What the caller may set; every field left `None` is detected.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CsvOptions {
    /// Field separator; detected from the first content line when `None`.
    pub delimiter: Option<Delimiter>,
    /// Whether the first row is a header; detected when `None`.
    pub header: Option<bool>,
    /// Lines starting with this byte are skipped; `None` turns comments off. Default `#`.
    pub comment: Option<u8>,
}

impl Default for CsvOptions {
    fn default() -> Self {
        CsvOptions {
            delimiter: None,
            header: None,
            comment: Some(b'#'),
        }
    }
}

/// A parsed table: numeric columns of equal length.
#[derive(Debug, Clone, PartialEq)]
pub struct CsvTable {
    /// Column names, from the header or `col1…`.
    pub columns: Vec<String>,
    /// `data[i]` holds column `columns[i]`.
    pub data: Vec<Vec<f64>>,
    /// Number of data rows.
    pub rows: usize,
    /// Samples per second, from the time column, when its steps are regular.
    pub sample_rate: Option<f64>,
    /// Index of the column recognised as time.
    pub time_column: Option<usize>,
    /// Things the caller should know that did not stop the parse.
    pub warnings: Vec<String>,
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
    /// The first error; every later call returns it again.
    failed: Option<Error>,
}

impl CsvParser {
    /// A parser with these options.
    pub fn new(options: CsvOptions) -> Self {
        let table = TableBuilder::new(options.header);
        CsvParser {
            options,
            pending: Vec::new(),
            tokenizer: None,
            table,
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
        self.remember(result)
    }

    /// Ends the input and returns the table.
    ///
    /// # Errors
    /// As [`push`](Self::push), and [`Error::EmptyInput`] or [`Error::NoDataRows`].
    pub fn finish(mut self) -> Result<CsvTable> {
        if let Some(error) = self.failed.take() {
            return Err(error);
        }
        if self.tokenizer.is_none() {
            self.start(true);
        }
        if let Some(tokenizer) = self.tokenizer.as_mut() {
            let pending = std::mem::take(&mut self.pending);
            tokenizer.feed(&pending, &mut self.table)?;
            tokenizer.finish(&mut self.table)?;
        }
        self.table.into_table()
    }

    fn push_inner(&mut self, chunk: &[u8]) -> Result<()> {
        if let Some(error) = &self.failed {
            return Err(error.clone());
        }
        if chunk.is_empty() {
            // csv-core reads an empty buffer as the end of the input: that is `finish`'s job.
            return Ok(());
        }
        match self.tokenizer.as_mut() {
            Some(tokenizer) => tokenizer.feed(chunk, &mut self.table),
            None => {
                self.pending.extend_from_slice(chunk);
                if self.start(false) {
                    let pending = std::mem::take(&mut self.pending);
                    if let Some(tokenizer) = self.tokenizer.as_mut() {
                        tokenizer.feed(&pending, &mut self.table)?;
                    }
                }
                Ok(())
            }
        }
    }

    fn remember(&mut self, result: Result<()>) -> Result<()> {
        if let Err(error) = &result {
            self.failed = Some(error.clone());
        }
        result
    }

    /// Chooses the tokenizer once the first content line is complete (or the input ended).
    /// Strips a BOM from `pending`. Returns whether the tokenizer is now set.
    fn start(&mut self, at_end: bool) -> bool {
        if self.pending.len() < 3 && !at_end && b"\xef\xbb\xbf".starts_with(&self.pending) {
            return false;
        }
        if self.pending.starts_with(b"\xef\xbb\xbf") {
            self.pending.drain(..3);
        }
        let delimiter = match self.options.delimiter {
            Some(d) => d,
            None => match first_content_line(&self.pending, self.options.comment, at_end) {
                Some(line) => detect_delimiter(line),
                None if at_end => Delimiter::Byte(b','),
                None => return false,
            },
        };
        self.tokenizer = Some(Tokenizer::new(delimiter, self.options.comment));
        true
    }
}

/// Parses a whole buffer: [`CsvParser`] with one chunk.
///
/// # Errors
/// As [`CsvParser::push`] and [`CsvParser::finish`].
pub fn parse_csv(bytes: &[u8], options: CsvOptions) -> Result<CsvTable> {
    let mut parser = CsvParser::new(options);
    parser.push(bytes)?;
    parser.finish()
}

/// The first line that is neither blank nor a comment, once it is complete (or at the end).
fn first_content_line(bytes: &[u8], comment: Option<u8>, at_end: bool) -> Option<&[u8]> {
    let mut rest = bytes;
    loop {
        let (line, complete) = match memchr::memchr(b'\n', rest) {
            Some(i) => (&rest[..i], true),
            None => (rest, false),
        };
        if !complete && !at_end {
            return None;
        }
        let trimmed = line.trim_ascii();
        let is_comment = comment.is_some_and(|c| line.first() == Some(&c));
        if !trimmed.is_empty() && !is_comment {
            return Some(line);
        }
        if !complete {
            return None;
        }
        rest = &rest[line.len() + 1..];
    }
}

/// Tab, then `;`, then `,` (counted outside double quotes); else whitespace between tokens.
fn detect_delimiter(line: &[u8]) -> Delimiter {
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
        return Delimiter::Byte([b'\t', b';', b','][i]);
    }
    if line.trim_ascii().iter().any(|b| b.is_ascii_whitespace()) {
        Delimiter::Whitespace
    } else {
        Delimiter::Byte(b',')
    }
}

/// Splits bytes into records of fields and hands each record to the table.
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

    fn feed(&mut self, input: &[u8], table: &mut TableBuilder) -> Result<()> {
        match self {
            Tokenizer::Delimited(t) => t.feed(input, table),
            Tokenizer::Whitespace(t) => t.feed(input, table),
        }
    }

    fn finish(&mut self, table: &mut TableBuilder) -> Result<()> {
        match self {
            Tokenizer::Delimited(t) => t.feed(&[], table),
            Tokenizer::Whitespace(t) => t.finish(table),
        }
    }
}

/// csv-core, resumed across chunks: a record's bytes accumulate in `out`, its field ends in
/// `ends` (csv-core writes them as if `out` were one contiguous buffer).
struct Delimited {
    reader: csv_core::Reader,
    out: Vec<u8>,
    out_len: usize,
    ends: Vec<usize>,
    ends_len: usize,
    fields: Vec<Range<usize>>,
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
            out: vec![0; 1024],
            out_len: 0,
            ends: vec![0; 16],
            ends_len: 0,
            fields: Vec::new(),
        }
    }

    /// An empty `input` means the end of the data.
    fn feed(&mut self, mut input: &[u8], table: &mut TableBuilder) -> Result<()> {
        use csv_core::ReadRecordResult as R;
        loop {
            let (result, nin, nout, nends) = self.reader.read_record(
                input,
                &mut self.out[self.out_len..],
                &mut self.ends[self.ends_len..],
            );
            let consumed = &input[..nin];
            input = &input[nin..];
            self.out_len += nout;
            self.ends_len += nends;
            match result {
                R::InputEmpty | R::End => return Ok(()),
                R::OutputFull => self.out.resize(self.out.len() * 2, 0),
                R::OutputEndsFull => self.ends.resize(self.ends.len() * 2, 0),
                R::Record => {
                    // `line()` is the 1-based line being read: past the '\n' that ended this
                    // record, still on it when '\r' or the end of the input ended it.
                    let line = self.reader.line() - u64::from(consumed.last() == Some(&b'\n'));
                    self.fields.clear();
                    let mut start = 0;
                    for &end in &self.ends[..self.ends_len] {
                        self.fields.push(start..end);
                        start = end;
                    }
                    let result = table.record(&self.out[..self.out_len], &self.fields, line);
                    self.out_len = 0;
                    self.ends_len = 0;
                    result?;
                }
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
    line: u64,
    fields: Vec<Range<usize>>,
}

impl WhitespaceLines {
    fn new(comment: Option<u8>) -> Self {
        WhitespaceLines {
            comment,
            partial: Vec::new(),
            line: 0,
            fields: Vec::new(),
        }
    }

    fn feed(&mut self, input: &[u8], table: &mut TableBuilder) -> Result<()> {
        let mut rest = input;
        while let Some(i) = memchr::memchr(b'\n', rest) {
            if self.partial.is_empty() {
                self.line(&rest[..i], table)?;
            } else {
                let mut joined = std::mem::take(&mut self.partial);
                joined.extend_from_slice(&rest[..i]);
                self.line(&joined, table)?;
            }
            rest = &rest[i + 1..];
        }
        self.partial.extend_from_slice(rest);
        Ok(())
    }

    fn finish(&mut self, table: &mut TableBuilder) -> Result<()> {
        if self.partial.is_empty() {
            return Ok(());
        }
        let last = std::mem::take(&mut self.partial);
        self.line(&last, table)
    }

    fn line(&mut self, text: &[u8], table: &mut TableBuilder) -> Result<()> {
        self.line += 1;
        if text.trim_ascii().is_empty() || self.comment.is_some_and(|c| text.first() == Some(&c)) {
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
        table.record(text, &self.fields, self.line)
    }
}

/// Names recognised as a time column, compared lower-case, without a unit in brackets.
const TIME_NAMES: [&str; 10] = [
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
];

/// At most this many rows are listed in one warning.
const LISTED_ROWS: usize = 5;

/// Turns records into columns, deciding the header on the first record.
#[derive(Debug)]
struct TableBuilder {
    header: Option<bool>,
    names: Vec<String>,
    columns: Vec<Vec<f64>>,
    /// Fields per row, fixed by the first record.
    width: Option<usize>,
    first: &'static str,
}

impl TableBuilder {
    fn new(header: Option<bool>) -> Self {
        TableBuilder {
            header,
            names: Vec::new(),
            columns: Vec::new(),
            width: None,
            first: "first row",
        }
    }

    fn record(&mut self, bytes: &[u8], fields: &[Range<usize>], line: u64) -> Result<()> {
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
        if fields.len() != width {
            return Err(Error::RaggedRow {
                line,
                found: fields.len(),
                expected: width,
                first: self.first,
            });
        }
        for (column, field) in fields.iter().enumerate() {
            let value = self.cell(&bytes[field.clone()], line, column)?;
            self.columns[column].push(value);
        }
        Ok(())
    }

    fn first_record(&mut self, bytes: &[u8], fields: &[Range<usize>], line: u64) -> Result<()> {
        let width = fields.len();
        self.width = Some(width);
        self.columns = vec![Vec::new(); width];
        let is_header = self.header.unwrap_or_else(|| {
            fields.iter().any(|f| {
                let cell = bytes[f.clone()].trim_ascii();
                !cell.is_empty() && parse_number(cell).is_none()
            })
        });
        if is_header {
            self.first = "header";
            self.names = fields
                .iter()
                .map(|f| {
                    std::str::from_utf8(bytes[f.clone()].trim_ascii())
                        .map(str::to_owned)
                        .map_err(|_| Error::NotUtf8 { line })
                })
                .collect::<Result<_>>()?;
            Ok(())
        } else {
            self.names = (1..=width).map(|i| format!("col{i}")).collect();
            self.record(bytes, fields, line)
        }
    }

    fn cell(&self, text: &[u8], line: u64, column: usize) -> Result<f64> {
        parse_number(text.trim_ascii()).ok_or_else(|| match std::str::from_utf8(text) {
            Err(_) => Error::NotUtf8 { line },
            Ok(s) => Error::BadCell {
                line,
                column: column + 1,
                name: self.names[column].clone(),
                text: s.chars().take(40).collect(),
            },
        })
    }

    fn into_table(self) -> Result<CsvTable> {
        let Some(width) = self.width else {
            return Err(Error::EmptyInput);
        };
        let rows = self.columns.first().map_or(0, Vec::len);
        if rows == 0 {
            return Err(Error::NoDataRows { columns: width });
        }
        let time_column = self.names.iter().position(|n| is_time_name(n));
        let mut warnings = Vec::new();
        let sample_rate =
            time_column.and_then(|i| sample_rate(&self.names[i], &self.columns[i], &mut warnings));
        Ok(CsvTable {
            columns: self.names,
            data: self.columns,
            rows,
            sample_rate,
            time_column,
            warnings,
        })
    }
}

/// A finite number, or `None`.
fn parse_number(text: &[u8]) -> Option<f64> {
    fast_float2::parse::<f64, _>(text)
        .ok()
        .filter(|v: &f64| v.is_finite())
}

fn is_time_name(name: &str) -> bool {
    let base = name
        .split(['[', '('])
        .next()
        .unwrap_or(name)
        .trim()
        .to_ascii_lowercase();
    TIME_NAMES.contains(&base.as_str())
}

/// 1 / mean step of an increasing time column without gaps; warnings for anything else.
fn sample_rate(name: &str, t: &[f64], warnings: &mut Vec<String>) -> Option<f64> {
    if t.len() < 2 {
        return None;
    }
    let steps: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    // Data row k+1 (1-based) is the second sample of step k; the report names that row.
    let rows_where = |pred: &dyn Fn(f64) -> bool| -> Vec<usize> {
        steps
            .iter()
            .enumerate()
            .filter(|&(_, &s)| pred(s))
            .map(|(k, _)| k + 2)
            .collect()
    };
    let backwards = rows_where(&|s| s <= 0.0);
    if !backwards.is_empty() {
        warnings.push(format!(
            "time column `{name}` does not increase at {}; no sample rate was derived",
            list_rows(&backwards)
        ));
        return None;
    }
    let mut sorted = steps.clone();
    sorted.sort_by(f64::total_cmp);
    let median = sorted[sorted.len() / 2];
    let gaps = rows_where(&|s| s > 1.5 * median);
    if !gaps.is_empty() {
        warnings.push(format!(
            "time column `{name}` has gaps (a step over 1.5 × the median step {median}) at {}; \
             no sample rate was derived",
            list_rows(&gaps)
        ));
        return None;
    }
    let mean_step = (t[t.len() - 1] - t[0]) / steps.len() as f64;
    let irregular = rows_where(&|s| (s - median).abs() > 0.01 * median);
    if !irregular.is_empty() {
        let worst = steps
            .iter()
            .map(|s| (s - median).abs() / median)
            .fold(0.0, f64::max);
        warnings.push(format!(
            "time column `{name}` has irregular steps (up to {:.1} % off the median) at {}; \
             the sample rate is 1 / mean step",
            100.0 * worst,
            list_rows(&irregular)
        ));
    }
    Some(1.0 / mean_step)
}

fn list_rows(rows: &[usize]) -> String {
    let shown: Vec<String> = rows
        .iter()
        .take(LISTED_ROWS)
        .map(usize::to_string)
        .collect();
    let more = rows.len().saturating_sub(LISTED_ROWS);
    let noun = if rows.len() == 1 { "row" } else { "rows" };
    if more > 0 {
        format!("{noun} {} and {more} more", shown.join(", "))
    } else {
        format!("{noun} {}", shown.join(", "))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
        assert_eq!(t.warnings.len(), 1);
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
