//! The fast path: whole lines of plain numbers, tokenised and parsed in one pass.
//!
//! It takes a line only when every field is a finite number with optional blanks around it, the
//! line has exactly the table's width and ends in `\n` or `\r\n`; blank and comment
//! lines so ended it skips (a lone `\r`, also a line end, is the general path's). Anything else (a quote, an empty or bad cell, a ragged or unfinished line) it
//! leaves, untouched, to the general path (csv-core), which is the reference: the two are
//! property-tested to give the same table on the same input.
//!
//! With a one-byte separator a row is first read as plain decimals, each field from sixteen
//! bytes at its start that also tell where it ends ([`FieldReader`]; one vector in wasm).
//! A row that does not fit this mould (blanks, exponents, long numbers, comments, the last
//! bytes of the input) is read field by field by the general number reader ([`scan_row`]); so
//! are all rows when runs of blanks separate fields. Either way each value is the correctly
//! rounded one, the same as the general path gives.

mod number;
#[cfg(target_arch = "wasm32")]
mod simd;

use std::ops::Range;

use number::{read_long_integer, scan_number, FieldReader};

/// What separates fields.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Separator {
    Byte(u8),
    Whitespace,
}

/// Lines this path took, and where it stopped.
pub(super) struct Scanned {
    /// Bytes consumed: whole lines only.
    pub consumed: usize,
    /// Newlines in the consumed bytes.
    pub lines: u64,
    /// Every whole line was taken (it stopped at the unterminated tail, not at a line it left).
    pub all_lines: bool,
}

/// Scans whole lines of `input` from the start, appending each row of numbers to `columns`
/// (one value to each). Stops before the first line it cannot take or that is not terminated.
///
/// With `field` = `(k, ranges)`, the byte range of field `k` of every row taken is appended to
/// `ranges`, in order (for the caller that keeps that field's text: the exact integer stamps).
pub(super) fn scan_lines(
    input: &[u8],
    separator: Separator,
    comment: Option<u8>,
    columns: &mut [Vec<f64>],
    mut field: Option<(usize, &mut Vec<Range<usize>>)>,
) -> Scanned {
    // Only lines ended by '\n' are taken; the tail after the last one is the general path's.
    let Some(end) = memchr::memrchr(b'\n', input).map(|i| i + 1) else {
        return Scanned {
            consumed: 0,
            lines: 0,
            all_lines: true,
        };
    };
    let reader = match separator {
        Separator::Byte(byte) => Some(FieldReader::new(byte)),
        Separator::Whitespace => None,
    };
    let mut pos = 0;
    let mut lines = 0;
    let mut batch = MAX_BATCH_ROWS;
    while pos < end {
        if let Some(reader) = &reader {
            let read = read_rows(input, end, pos, reader, batch, columns, field.as_mut());
            pos = read.end;
            lines += read.rows as u64;
            if read.whole {
                batch = MAX_BATCH_ROWS;
                continue;
            }
            // Where rows stop fitting, shorter batches keep the zero-filling small.
            batch = (2 * read.rows).clamp(MIN_BATCH_ROWS, MAX_BATCH_ROWS);
            if pos == end {
                break;
            }
        }
        let rows_before = columns.first().map_or(0, Vec::len);
        match scan_line(&input[..end], pos, separator, comment, columns) {
            Some(next) => {
                if let Some((k, ranges)) = field.as_mut() {
                    if columns.first().map_or(0, Vec::len) > rows_before {
                        ranges.push(field_range(input, pos, next, separator, *k));
                    }
                }
                pos = next;
                lines += 1;
            }
            None => break,
        }
    }
    Scanned {
        consumed: pos,
        lines,
        all_lines: pos == end,
    }
}

/// The byte range of field `k` of the row in `input[pos..next]` (its line end excluded).
fn field_range(
    input: &[u8],
    pos: usize,
    next: usize,
    separator: Separator,
    k: usize,
) -> Range<usize> {
    let line = &input[pos..next];
    let line = line.strip_suffix(b"\n").unwrap_or(line);
    let line = line.strip_suffix(b"\r").unwrap_or(line);
    match super::nth_field(line, separator, k) {
        Some(f) => {
            let start = pos + (f.as_ptr() as usize - line.as_ptr() as usize);
            start..start + f.len()
        }
        None => pos..pos,
    }
}

/// Rows [`read_rows`] reads at most in one batch: the columns are lengthened by that many zeros
/// first, so each value is stored in place, with no capacity check or growth call in the row
/// loop (a call there makes V8 keep the loop's vectors on the stack).
const MAX_BATCH_ROWS: usize = 512;
const MIN_BATCH_ROWS: usize = 8;

/// What one batch of rows read.
struct Rows {
    /// The position after the last row read.
    end: usize,
    rows: usize,
    /// It read all the rows it set out to: the next line may fit too.
    whole: bool,
}

/// Up to `batch` rows of plain numbers from `pos` (a line start) to at most `end` (a line end),
/// each field read where it starts with its end found on the way ([`FieldReader`]), appended to
/// the columns. Stops before the first line that does not fit.
fn read_rows(
    input: &[u8],
    end: usize,
    pos: usize,
    reader: &FieldReader,
    batch: usize,
    columns: &mut [Vec<f64>],
    field: Option<&mut (usize, &mut Vec<Range<usize>>)>,
) -> Rows {
    let width = columns.len();
    let base = columns.first().map_or(0, Vec::len);
    // No more rows than the input can hold (a row takes at least two bytes a field), nor, once
    // the columns are reserved, than the room left: the zeros must not make them grow.
    let room = columns
        .iter()
        .map(|c| c.capacity() - c.len())
        .min()
        .unwrap_or(0);
    let mut batch = batch.min((end - pos) / (2 * width.max(1)) + 1);
    if room > 0 {
        batch = batch.min(room);
    }
    for column in columns.iter_mut() {
        column.resize(base + batch, 0.0);
    }
    let mut outputs: Vec<&mut [f64]> = columns.iter_mut().map(|c| &mut c[base..]).collect();
    let (next, rows) = match field {
        Some((k, ranges)) => {
            let from = ranges.len();
            ranges.resize(from + batch, 0..0);
            let read = rows_into(
                input,
                pos,
                reader,
                batch,
                &mut outputs,
                *k,
                &mut ranges[from..],
            );
            ranges.truncate(from + read.1);
            read
        }
        None => rows_into(input, pos, reader, batch, &mut outputs, usize::MAX, &mut []),
    };
    for column in columns.iter_mut() {
        column.truncate(base + rows);
    }
    Rows {
        end: next,
        rows,
        whole: rows == batch,
    }
}

/// Up to `batch` rows from `pos` into `outputs` (one slice a column, row 0 first), and the range
/// of field `k` of each into `ranges` (when it has room: `k` is `usize::MAX` without): the
/// position after the last row read, and the rows read.
#[inline(always)]
fn rows_into(
    input: &[u8],
    pos: usize,
    reader: &FieldReader,
    batch: usize,
    outputs: &mut [&mut [f64]],
    k: usize,
    ranges: &mut [Range<usize>],
) -> (usize, usize) {
    let mut next = pos;
    let mut rows = 0;
    while rows < batch {
        match read_row(input, next, reader, outputs, rows, k) {
            Some((after, range)) => {
                if let Some(slot) = ranges.get_mut(rows) {
                    *slot = range;
                }
                next = after;
                rows += 1;
            }
            None => break,
        }
    }
    (next, rows)
}

/// The row at `pos` into row `row` of `outputs` (one slice a column); the position after its
/// '\n', and the range of its field `k` (empty when it has none). `None` when it does not fit,
/// with some of its values perhaps written.
#[inline(always)]
fn read_row(
    input: &[u8],
    pos: usize,
    reader: &FieldReader,
    outputs: &mut [&mut [f64]],
    row: usize,
    k: usize,
) -> Option<(usize, Range<usize>)> {
    let (last, init) = outputs.split_last_mut()?;
    let mut start = pos;
    let mut range = 0..0;
    for (i, output) in init.iter_mut().enumerate() {
        let (value, end) = read_field(reader, input, start)?;
        if *input.get(end)? != reader.separator() {
            return None;
        }
        *output.get_mut(row)? = value;
        if i == k {
            range = start..end;
        }
        start = end + 1;
    }
    // The last field, ended by the line's end.
    let (value, end) = read_field(reader, input, start)?;
    let next = if *input.get(end)? == b'\n' {
        end + 1
    } else {
        crlf_end(input, end)?
    };
    *last.get_mut(row)? = value;
    if init.len() == k {
        range = start..end;
    }
    Some((next, range))
}

/// A field by the 16-byte reader, or a long integer (a ns stamp) by [`read_long_integer`].
#[inline(always)]
fn read_field(reader: &FieldReader, input: &[u8], start: usize) -> Option<(f64, usize)> {
    reader
        .read(input, start)
        .or_else(|| read_long_integer(input, start, reader.separator()))
}

/// After the last field, a '\r' at `end` followed by '\n' ends the line too: the position after.
#[cold]
fn crlf_end(input: &[u8], end: usize) -> Option<usize> {
    (input.get(end..end + 2) == Some(b"\r\n")).then_some(end + 2)
}

/// One line at `pos` the slow way: a blank or comment line skipped, or a row read field by
/// field; the position after its '\n', or `None` where the general path must take over.
fn scan_line(
    input: &[u8],
    pos: usize,
    separator: Separator,
    comment: Option<u8>,
    columns: &mut [Vec<f64>],
) -> Option<usize> {
    let first = input[pos];
    if first == b'\n' {
        return Some(pos + 1);
    }
    if first == b'\r' && input.get(pos + 1) == Some(&b'\n') {
        return Some(pos + 2);
    }
    if Some(first) == comment {
        // A comment ends at '\n', '\r\n' or a lone '\r' (as csv-core ends it); a lone '\r' is
        // left to the general path, since only '\n' ends the lines this path counts.
        let i = pos + memchr::memchr2(b'\n', b'\r', &input[pos..])?;
        return match (input[i], input.get(i + 1)) {
            (b'\n', _) => Some(i + 1),
            (_, Some(b'\n')) => Some(i + 2),
            _ => None,
        };
    }
    scan_row(input, pos, separator, columns)
}

/// One line of exactly `columns.len()` numbers starting at `pos`, appended to the columns; the
/// position after its '\n'. A line it cannot take leaves the columns as they were.
#[inline]
fn scan_row(
    input: &[u8],
    mut pos: usize,
    separator: Separator,
    columns: &mut [Vec<f64>],
) -> Option<usize> {
    let width = columns.len();
    let mut taken = 0;
    let end = loop {
        let Some(next) = scan_field(input, pos, separator, taken + 1 == width) else {
            break None;
        };
        let (value, after) = next;
        columns[taken].push(value);
        taken += 1;
        pos = after;
        if taken == width {
            break Some(pos);
        }
    };
    if end.is_none() {
        for column in &mut columns[..taken] {
            column.pop();
        }
    }
    end
}

/// One field at `pos`: blanks, a number, blanks, then the separator (or, for the last field, the
/// line's end). Returns the value and the position after the separator or newline.
#[inline(always)]
fn scan_field(input: &[u8], pos: usize, separator: Separator, last: bool) -> Option<(f64, usize)> {
    let start = input.get(pos..)?;
    let is_blank = |b: u8| b == b' ' || (b == b'\t' && separator != Separator::Byte(b'\t'));
    let mut s = start;
    while let [b, rest @ ..] = s {
        if !is_blank(*b) {
            break;
        }
        s = rest;
    }
    let (value, rest) = scan_number(s)?;
    s = rest;
    let after_number = s.len();
    while let [b, rest @ ..] = s {
        if !is_blank(*b) {
            break;
        }
        s = rest;
    }
    let blanks = after_number - s.len();
    let taken = |s: &[u8]| pos + start.len() - s.len();
    match s {
        [b'\n', rest @ ..] if last => Some((value, taken(rest))),
        [b'\r', b'\n', rest @ ..] if last => Some((value, taken(rest))),
        [b, rest @ ..] if !last && separator == Separator::Byte(*b) => Some((value, taken(rest))),
        // A run of blanks is the separator; it was consumed above.
        [b, ..]
            if !last
                && separator == Separator::Whitespace
                && blanks > 0
                && *b != b'\n'
                && *b != b'\r' =>
        {
            Some((value, taken(s)))
        }
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_and_stops() {
        let mut columns = vec![Vec::new(), Vec::new()];
        let input = b"1,2\n\n# c\n 3 , -4e1\r\n5,\"6\"\n7,8\n9";
        let s = scan_lines(input, Separator::Byte(b','), Some(b'#'), &mut columns, None);
        assert_eq!(columns, vec![vec![1.0, 3.0], vec![2.0, -40.0]]);
        assert_eq!(&input[s.consumed..s.consumed + 3], b"5,\"");
        assert_eq!(s.lines, 4);
        assert!(!s.all_lines);
        let mut columns = vec![Vec::new(), Vec::new(), Vec::new()];
        let s = scan_lines(
            b"  1 2\t3\n4 5 6 \n",
            Separator::Whitespace,
            None,
            &mut columns,
            None,
        );
        assert_eq!(columns[2], vec![3.0, 6.0]);
        assert_eq!(s.consumed, 15);
        assert!(s.all_lines);
    }

    #[test]
    fn nanosecond_stamps_are_read_by_rows_and_correctly_rounded() {
        // 16–19-digit integers (above 2^53: rounded to the nearest f64, as the general path
        // does) are read with their rows; a 20-digit one by the field reader of `scan_line`.
        let input = b"1700000000000000000,0.5\n-1700000000002500001,-0.25\n0000000000000001,1\n\
                      17000000000000000000,2\n";
        let mut columns = vec![Vec::new(), Vec::new()];
        let s = scan_lines(input, Separator::Byte(b','), None, &mut columns, None);
        let want: f64 = "-1700000000002500001".parse().unwrap();
        assert_eq!(columns[0], vec![1.7e18, want, 1.0, 1.7e19]);
        assert_eq!(columns[1], vec![0.5, -0.25, 1.0, 2.0]);
        assert_eq!((s.lines, s.all_lines), (4, true));
        let reader = FieldReader::new(b',');
        let mut a = [0.0; 2];
        let mut b = [0.0; 2];
        let mut outputs: Vec<&mut [f64]> = vec![&mut a, &mut b];
        let row = b"1700000000002500000,0.125\n................";
        assert_eq!(
            read_row(row, 0, &reader, &mut outputs, 0, 0),
            Some((26, 0..19))
        );
        assert_eq!((a[0], b[0]), (1.7000000000025e18, 0.125));
    }

    #[test]
    fn a_comment_ended_by_a_lone_cr_is_left_to_the_general_path() {
        let mut columns = vec![Vec::new()];
        let s = scan_lines(
            b"#a\r\n1\n#b\r2\n",
            Separator::Byte(b','),
            Some(b'#'),
            &mut columns,
            None,
        );
        assert_eq!(columns, vec![vec![1.0]]);
        assert_eq!((s.consumed, s.lines, s.all_lines), (6, 2, false));
    }
}
