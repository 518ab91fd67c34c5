//! The fast path: whole lines of plain numbers, tokenised and parsed in one pass.
//!
//! It takes a line only when every field is a finite number with optional blanks around it, the
//! line has exactly the table's width and ends in `\n` or `\r\n`; blank and comment
//! lines it skips. Anything else (a quote, an empty or bad cell, a ragged or unfinished line) it
//! leaves, untouched, to the general path (csv-core), which is the reference: the two are
//! property-tested to give the same table on the same input.
//!
//! Numbers are read digit runs eight bytes at a time (SWAR) and converted exactly where Clinger's
//! fast case applies, else by fast-float2: either way the correctly rounded value, the same as
//! the general path gives.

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
pub(super) fn scan_lines(
    input: &[u8],
    separator: Separator,
    comment: Option<u8>,
    columns: &mut [Vec<f64>],
) -> Scanned {
    // Only lines ended by '\n' are taken; the tail after the last one is the general path's.
    let end = match memchr::memrchr(b'\n', input) {
        Some(i) => i + 1,
        None => {
            return Scanned {
                consumed: 0,
                lines: 0,
                all_lines: true,
            }
        }
    };
    let input = &input[..end];
    let mut pos = 0;
    let mut lines = 0;
    while pos < end {
        let first = input[pos];
        if first == b'\n' || (first == b'\r' && input.get(pos + 1) == Some(&b'\n')) {
            pos += if first == b'\n' { 1 } else { 2 };
            lines += 1;
            continue;
        }
        if Some(first) == comment {
            match memchr::memchr(b'\n', &input[pos..]) {
                Some(i) => {
                    pos += i + 1;
                    lines += 1;
                    continue;
                }
                None => break,
            }
        }
        match scan_row(input, pos, separator, columns) {
            Some(next) => {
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
    let number_start = start.len() - s.len();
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
        _ => {
            let _ = number_start;
            None
        }
    }
}

/// Exact powers of ten as f64: 10^0 … 10^22.
const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// A finite number `[+-]? digits [. digits] [(e|E) [+-]? digits]` at the start of `text`: its
/// value and the rest of the text. Up to 19 significant digits with `m ≤ 2⁵³` and `|e| ≤ 22`
/// is Clinger's exact case, one correctly rounded operation; anything else is fast-float2 on the
/// same text. Both are the correctly rounded value, so the result is the general path's.
#[inline(always)]
fn scan_number(text: &[u8]) -> Option<(f64, &[u8])> {
    let (negative, mut s) = sign(text);
    let (mut mantissa, int_digits, rest) = digits(s, 0);
    s = rest;
    if int_digits == 0 {
        return None;
    }
    let mut frac_digits = 0;
    if let [b'.', rest @ ..] = s {
        let (m, n, after) = digits(rest, mantissa);
        mantissa = m;
        frac_digits = n;
        s = after;
        if frac_digits == 0 {
            return None;
        }
    }
    let mut exponent = -(frac_digits as i64);
    if let [b'e' | b'E', rest @ ..] = s {
        let exp_negative;
        (exp_negative, s) = sign(rest);
        let before = s.len();
        let mut e: i64 = 0;
        while let [b @ b'0'..=b'9', rest @ ..] = s {
            e = (e * 10 + i64::from(b - b'0')).min(100_000);
            s = rest;
        }
        if before == s.len() {
            return None;
        }
        exponent += if exp_negative { -e } else { e };
    }
    if int_digits + frac_digits <= 19 && mantissa <= 1 << 53 && (-22..=22).contains(&exponent) {
        let m = mantissa as f64;
        let value = if exponent >= 0 {
            m * POW10[exponent as usize]
        } else {
            m / POW10[(-exponent) as usize]
        };
        return Some((if negative { -value } else { value }, s));
    }
    let used = text.len() - s.len();
    let value: f64 = fast_float2::parse(&text[..used]).ok()?;
    value.is_finite().then_some((value, s))
}

/// An optional sign: (negative, the rest).
#[inline(always)]
fn sign(s: &[u8]) -> (bool, &[u8]) {
    match s {
        [b'-', rest @ ..] => (true, rest),
        [b'+', rest @ ..] => (false, rest),
        _ => (false, s),
    }
}

/// 10^k as u64 for k = 0..=8.
const POW10_U64: [u64; 9] = [
    1,
    10,
    100,
    1_000,
    10_000,
    100_000,
    1_000_000,
    10_000_000,
    100_000_000,
];

/// Appends the run of decimal digits at the start of `s` to `m` (`m·10^k + digits`; meaningful
/// while the total stays within 19 digits); returns (m, k, the rest).
///
/// Eight bytes at a time (SWAR, as simdjson and fast_float do): with `t = bytes ^ 0x30…`, '0'…'9'
/// become 0…9 and a byte is not a digit when `t + 0x76` or `t` has its high bit set (a carry only
/// runs upward from such a byte, so the lowest flag is exact); the k leading digits, shifted to
/// the top, convert with three multiplications. The last bytes of the input go one at a time.
#[inline(always)]
fn digits(mut s: &[u8], mut m: u64) -> (u64, usize, &[u8]) {
    let before = s.len();
    while let [a, b, c, d, e, f, g, h, ..] = *s {
        let t = u64::from_le_bytes([a, b, c, d, e, f, g, h]) ^ 0x3030_3030_3030_3030;
        let flags = (t.wrapping_add(0x7676_7676_7676_7676) | t) & 0x8080_8080_8080_8080;
        let k = (flags.trailing_zeros() / 8) as usize;
        if k == 8 {
            m = m.wrapping_mul(POW10_U64[8]).wrapping_add(eight_digits(t));
            s = &s[8..];
            continue;
        }
        if k > 0 {
            m = m
                .wrapping_mul(POW10_U64[k])
                .wrapping_add(eight_digits(t << (64 - 8 * k as u32)));
        }
        return (m, before - s.len() + k, &s[k..]);
    }
    while let [b @ b'0'..=b'9', rest @ ..] = s {
        m = m.wrapping_mul(10).wrapping_add(u64::from(b - b'0'));
        s = rest;
    }
    (m, before - s.len(), s)
}

/// The value of eight digit bytes (0…9 each, the first digit in the lowest byte).
#[inline(always)]
fn eight_digits(t: u64) -> u64 {
    const MASK: u64 = 0x0000_00FF_0000_00FF;
    const MUL1: u64 = 100 + (1_000_000 << 32);
    const MUL2: u64 = 1 + (10_000 << 32);
    let t = t.wrapping_mul(10).wrapping_add(t >> 8);
    ((t & MASK)
        .wrapping_mul(MUL1)
        .wrapping_add(((t >> 16) & MASK).wrapping_mul(MUL2)))
        >> 32
}

#[cfg(test)]
mod tests {
    use super::*;

    fn number(text: &str) -> Option<f64> {
        scan_number(text.as_bytes())
            .filter(|(_, rest)| rest.is_empty())
            .map(|(v, _)| v)
    }

    #[test]
    fn numbers_are_correctly_rounded() {
        for text in [
            "0",
            "-0",
            "+1",
            "1.5",
            "-2.5e-3",
            "1000.17279",
            "0.307393369",
            "123456789012345678",
            "1234567890123456789012",
            "9007199254740993",
            "2.2250738585072014e-308",
            "1e22",
            "1e23",
            "4.9e-324",
            "0.000000000000000000000001",
            "1.7976931348623157e308",
        ] {
            let want: f64 = text.parse().unwrap();
            let got = number(text).unwrap_or_else(|| panic!("{text} not parsed"));
            assert_eq!(got.to_bits(), want.to_bits(), "{text}");
        }
    }

    #[test]
    fn every_digit_count_and_point_position_near_and_far_from_the_end() {
        let digits = "9182736450192837465019283746";
        for len in 1..=26 {
            for point in 0..len {
                let mut text = digits[..len].to_string();
                if point > 0 {
                    text.insert(point, '.');
                }
                let want: f64 = text.parse().unwrap();
                for tail in ["", ",", "\n", ",1234567890"] {
                    let line = format!("{text}{tail}");
                    let (got, rest) = scan_number(line.as_bytes()).unwrap();
                    assert_eq!(got.to_bits(), want.to_bits(), "{line:?}");
                    assert_eq!(rest.len(), tail.len(), "{line:?}");
                }
            }
        }
    }

    #[cfg(not(target_arch = "wasm32"))]
    proptest::proptest! {
        #[test]
        fn random_floats_in_every_format(v in proptest::num::f64::NORMAL | proptest::num::f64::SUBNORMAL | proptest::num::f64::ZERO,
                                         precision in 0usize..20) {
            for text in [format!("{v}"), format!("{v:e}"), format!("{v:.precision$}"), format!("{v:.precision$e}")] {
                let want: f64 = text.parse().unwrap();
                let (got, rest) = scan_number(text.as_bytes()).unwrap();
                proptest::prop_assert_eq!(got.to_bits(), want.to_bits(), "{}", text);
                proptest::prop_assert!(rest.is_empty());
            }
        }
    }

    #[test]
    fn leaves_what_it_does_not_vouch_for() {
        for text in [
            "", "-", ".5", "1.", "1e", "1e+", "nan", "inf", "1e400", "0x10",
        ] {
            assert_eq!(number(text), None, "{text:?}");
        }
    }

    #[test]
    fn rows_and_stops() {
        let mut columns = vec![Vec::new(), Vec::new()];
        let input = b"1,2\n\n# c\n 3 , -4e1\r\n5,\"6\"\n7,8\n9";
        let s = scan_lines(input, Separator::Byte(b','), Some(b'#'), &mut columns);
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
        );
        assert_eq!(columns[2], vec![3.0, 6.0]);
        assert_eq!(s.consumed, 15);
        assert!(s.all_lines);
    }
}
