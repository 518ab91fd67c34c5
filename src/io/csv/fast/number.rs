//! Reading one number: exactly, quickly, and the same as the general path.
//!
//! [`FieldReader`] is the common case, a field of plain decimal digits read without a branch on
//! them (in wasm by one 16-byte vector, [`super::simd`]); [`scan_number`] reads any finite number
//! at the start of a text. Both give the correctly rounded value (Clinger's exact case, else
//! fast-float2), so whichever reads a cell, the table is the one the general path (csv-core)
//! would give.

/// `b'0'` in every byte: xored with it, the digits of a word become 0…9.
const ZEROS: u64 = u64::from_le_bytes([b'0'; 8]);

/// The top `n` bytes of a word, for n = 0..=8.
#[cfg(not(target_arch = "wasm32"))]
const TOP_BYTES: [u64; 9] = {
    let mut table = [0; 9];
    let mut n = 1;
    while n <= 8 {
        table[n] = u64::MAX << (64 - 8 * n);
        n += 1;
    }
    table
};

/// Reads the field at `start` when it is `[+-]? digits [. digits]` with at most 15 digits (here
/// at most 8 before the point; the wasm reader takes any split), ended within 16 bytes by the
/// separator, '\r' or '\n': its value and the position of that byte. Else `None`, and the
/// caller reads the field another way.
#[cfg(not(target_arch = "wasm32"))]
#[derive(Clone, Copy)]
pub(super) struct FieldReader {
    separator: u8,
}

#[cfg(not(target_arch = "wasm32"))]
impl FieldReader {
    pub fn new(separator: u8) -> Self {
        FieldReader { separator }
    }

    pub fn separator(&self) -> u8 {
        self.separator
    }

    #[inline(always)]
    pub fn read(&self, input: &[u8], start: usize) -> Option<(f64, usize)> {
        let bytes: &[u8; 16] = input.get(start..start + 16)?.try_into().ok()?;
        let end = start + field_length(bytes, self.separator)?;
        read_plain(input, start, end).map(|value| (value, end))
    }
}

#[cfg(target_arch = "wasm32")]
pub(super) use super::simd::FieldReader;

/// Where the first separator, '\r' or '\n' is in sixteen bytes, eight at a time in a word: a
/// byte is zero exactly where its low seven bits plus 0x7f, or-ed with it, leave the high bit
/// clear (no carry crosses bytes).
#[cfg(not(target_arch = "wasm32"))]
#[inline(always)]
fn field_length(bytes: &[u8; 16], separator: u8) -> Option<usize> {
    const LOW7: u64 = 0x7f7f_7f7f_7f7f_7f7f;
    const ONES: u64 = 0x0101_0101_0101_0101;
    let zero_bytes = |y: u64| !(((y & LOW7).wrapping_add(LOW7)) | y | LOW7);
    let ends = |word: u64| {
        zero_bytes(word ^ (u64::from(separator) * ONES))
            | zero_bytes(word ^ (u64::from(b'\n') * ONES))
            | zero_bytes(word ^ (u64::from(b'\r') * ONES))
    };
    let (low, high) = bytes.split_at(8);
    let low = ends(u64::from_le_bytes(low.try_into().ok()?));
    let high = ends(u64::from_le_bytes(high.try_into().ok()?));
    let at = (u128::from(high) << 64 | u128::from(low)).trailing_zeros() / 8;
    (at < 16).then_some(at as usize)
}

/// The field `input[start..end]` when it is `[+-]? digits [. digits]` with at most 8 digits
/// before the point and 15 in all; else `None`. It needs 8 readable bytes from `start` and 16
/// before `end`.
///
/// Three unaligned 8-byte loads: one from the start, whose first non-digit (see [`digits`]) is
/// the point; two ending at the field's end for the fraction, masked to its length, each
/// checked to be all digits and converted with three multiplications. Up to 15 digits make an
/// exact mantissa and 10^k for k ≤ 15 is exact, so one division is the correctly rounded value.
/// The sign goes on the bits: a rate's sign is random and a branch on it would be mispredicted.
#[cfg(not(target_arch = "wasm32"))]
#[inline(always)]
fn read_plain(input: &[u8], start: usize, end: usize) -> Option<f64> {
    let first = *input.get(start)?;
    let negative = first == b'-';
    let from = start + usize::from(negative | (first == b'+'));
    let head = word(input, from)? ^ ZEROS;
    let int_digits = (not_digits(head).trailing_zeros() / 8) as usize;
    if int_digits == 0 {
        return None;
    }
    let int_value = eight_digits(head << (64 - 8 * int_digits));
    let point = from + int_digits;
    let (mantissa, frac_digits) = if point == end {
        (int_value, 0)
    } else {
        let frac_digits = end.checked_sub(point + 1)?;
        if input[point] != b'.' || frac_digits == 0 || int_digits + frac_digits > 15 {
            return None;
        }
        let low_digits = frac_digits.min(8);
        let high_at = end.checked_sub(16)?;
        let low = (word(input, high_at + 8)? ^ ZEROS) & TOP_BYTES[low_digits];
        let high = (word(input, high_at)? ^ ZEROS) & TOP_BYTES[frac_digits - low_digits];
        if not_digits(low) | not_digits(high) != 0 {
            return None;
        }
        let frac_value = eight_digits(high) * POW10_U64[8] + eight_digits(low);
        (int_value * POW10_U64[frac_digits] + frac_value, frac_digits)
    };
    Some(exact_decimal(mantissa, frac_digits, negative))
}

/// `±mantissa / 10^frac_digits`, correctly rounded, for a mantissa below 2^53 and at most 22
/// fraction digits: one exact conversion and one division. The conversion is the signed one (a
/// single instruction; the unsigned one is a sequence in wasm), the sign is set on the bits.
#[cfg(not(target_arch = "wasm32"))]
#[inline(always)]
fn exact_decimal(mantissa: u64, frac_digits: usize, negative: bool) -> f64 {
    let value = mantissa as i64 as f64 / POW10[frac_digits];
    f64::from_bits(value.to_bits() | u64::from(negative) << 63)
}

/// The eight bytes at `at` as a little-endian word.
#[cfg(not(target_arch = "wasm32"))]
#[inline(always)]
fn word(input: &[u8], at: usize) -> Option<u64> {
    Some(u64::from_le_bytes(input.get(at..at + 8)?.try_into().ok()?))
}

/// The high bit of each byte of `t = bytes ^ 0x30…` that is not a digit. Exact for the lowest
/// such byte, and nonzero exactly when some byte is not a digit (zero bytes raise no flag and
/// carry nothing).
#[inline(always)]
fn not_digits(t: u64) -> u64 {
    (t.wrapping_add(0x7676_7676_7676_7676) | t) & 0x8080_8080_8080_8080
}

/// Exact powers of ten as f64: 10^0 … 10^22.
const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// A plain integer field `[+-]? digits` of 16 to 19 digits at `start` (a nanosecond stamp: the
/// 16-byte [`FieldReader`] cannot hold it), ended by the separator, '\r' or '\n': its value and
/// the position of that byte. The digits make an exact u64 whose conversion to f64 rounds to
/// nearest, so the value is the correctly rounded one, as the general path gives. Without it
/// every row of a file with ns stamps left the fast path (parsing at a third of the speed).
#[inline(never)]
pub(super) fn read_long_integer(input: &[u8], start: usize, separator: u8) -> Option<(f64, usize)> {
    let (negative, from) = match *input.get(start)? {
        b'-' => (true, start + 1),
        b'+' => (false, start + 1),
        _ => (false, start),
    };
    let (mantissa, n, _) = digits(input.get(from..)?, 0);
    if !(16..=19).contains(&n) {
        return None;
    }
    let end = from + n;
    let next = *input.get(end)?;
    if next != separator && next != b'\n' && next != b'\r' {
        return None;
    }
    let value = mantissa as f64;
    Some((if negative { -value } else { value }, end))
}

/// A finite number `[+-]? digits [. digits] [(e|E) [+-]? digits]` at the start of `text`: its
/// value and the rest of the text. Up to 19 significant digits with `m ≤ 2⁵³` and `|e| ≤ 22`
/// is Clinger's exact case, one correctly rounded operation; anything else is fast-float2 on the
/// same text. Both are the correctly rounded value, so the result is the general path's.
#[inline(always)]
pub(super) fn scan_number(text: &[u8]) -> Option<(f64, &[u8])> {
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
        let m = mantissa as i64 as f64; // exact: at most 2^53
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

/// 10^k as u64 for k = 0..=15.
const POW10_U64: [u64; 16] = {
    let mut table = [1; 16];
    let mut k = 1;
    while k < 16 {
        table[k] = table[k - 1] * 10;
        k += 1;
    }
    table
};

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
        let t = u64::from_le_bytes([a, b, c, d, e, f, g, h]) ^ ZEROS;
        let flags = not_digits(t);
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
}
