//! The common field in one 16-byte wasm vector (`simd128`): where it ends, whether it is a plain
//! decimal, and its digits, with no branch on them.
//!
//! From the sixteen bytes at the field's start: a bitmask of the bytes that may end it (the
//! separator and the control bytes, '\n' and '\r' among them) gives its length by a short chain
//! of operations, so the next field's load need not wait for this one's checks; a bitmask of
//! its non-digits must be the sign and one point only; a swizzle drops them and right-aligns
//! the digits (leading zeros fill the rest), and three multiply-adds of neighbours (×10 within
//! each 16-bit lane, then ×100 and ×10⁴ by `i32x4.dot_i16x8_s` with narrowing between) turn
//! sixteen digits into two eight-digit numbers, as the SIMD integer parsers of simdjson do. The
//! mantissa, at most 15 digits, and 10^k are then exact, so one division is the correctly
//! rounded value, the same as the scalar reading gives.

use core::arch::wasm32::{
    f64x2, f64x2_convert_low_i32x4, f64x2_extract_lane, f64x2_mul, i16x8, i16x8_add, i16x8_mul,
    i16x8_narrow_i32x4, i32x4_dot_i16x8, i8x16, i8x16_add, i8x16_lt, i8x16_splat, i8x16_swizzle,
    u16x8_shr, u16x8_splat, u64x2, u8x16_bitmask, u8x16_eq, u8x16_min, u8x16_splat, u8x16_sub,
    v128, v128_and, v128_or,
};

/// 10^k for k = 0..=15, then −10^k: dividing by the second half negates the quotient exactly.
static SIGNED_POW10: [f64; 32] = {
    let mut table = [0.0; 32];
    let mut k = 0;
    let mut p = 1.0;
    while k < 16 {
        table[k] = p;
        table[k + 16] = -p;
        p *= 10.0;
        k += 1;
    }
    table
};

/// See [`super::number::FieldReader`]: the same contract, read by vector, except that a '+'
/// sign is left to the general reader and the field may end at any control byte (the caller
/// rejects all but the separator and the line's end).
///
/// It holds the vectors it compares with and multiplies by: V8 builds a constant vector anew at
/// each use (three instructions; eight uses a field), while a value made once and opaquely
/// (`black_box`) lives in a register or one load away across the whole row loop.
#[derive(Clone, Copy)]
pub(in crate::io::csv) struct FieldReader {
    separator_byte: u8,
    separator: v128,
    seven: v128,
    fifteen: v128,
    point: v128,
    zero: v128,
    nine: v128,
    lane: v128,
    low_bytes: v128,
    ten: v128,
    hundred: v128,
    ten_thousand: v128,
    halves: v128,
}

impl FieldReader {
    pub fn new(separator_byte: u8) -> Self {
        core::hint::black_box(FieldReader {
            separator_byte,
            separator: u8x16_splat(separator_byte),
            seven: u8x16_splat(7),
            fifteen: u8x16_splat(15),
            point: u8x16_splat(b'.'),
            zero: u8x16_splat(b'0'),
            nine: u8x16_splat(9),
            lane: i8x16(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15),
            low_bytes: u16x8_splat(0xff),
            ten: u16x8_splat(10),
            hundred: i16x8(100, 1, 100, 1, 100, 1, 100, 1),
            ten_thousand: i16x8(10_000, 1, 10_000, 1, 10_000, 1, 10_000, 1),
            halves: f64x2(1e8, 1.0),
        })
    }

    pub fn separator(&self) -> u8 {
        self.separator_byte
    }

    #[inline(always)]
    pub fn read(&self, input: &[u8], start: usize) -> Option<(f64, usize)> {
        let bytes: &[u8; 16] = input.get(start..)?.get(..16)?.try_into().ok()?;
        let v = vector(bytes);
        // The field ends at the first separator or control byte ('\n', '\r', …): a short chain
        // of operations from the load to the next field's start, the checks beside it. The
        // caller checks that this byte is the separator or the line's end.
        let ends = v128_or(
            u8x16_eq(v, self.separator),
            u8x16_eq(v128_or(v, self.seven), self.fifteen),
        );
        let len = u32::from(u8x16_bitmask(ends)).trailing_zeros();
        let digits = u8x16_sub(v, self.zero);
        let is_digit = u8x16_eq(u8x16_min(digits, self.nine), digits);
        // A leading '-' is the sign ('+' is rare enough to leave to the general reader).
        let negative = u32::from(bytes[0] == b'-');
        // Within the field, the non-digits after the sign: none, or one point.
        let field = (1u32 << (len & 31)) - 1;
        let marks = !u32::from(u8x16_bitmask(is_digit)) & field & !negative;
        let points = u32::from(u8x16_bitmask(u8x16_eq(v, self.point)));
        let has_point = marks != 0;
        let point = if has_point {
            marks.trailing_zeros()
        } else {
            len
        };
        let frac_digits = len.wrapping_sub(point + u32::from(has_point));
        let total_digits = len.wrapping_sub(negative + u32::from(has_point));
        // One mark at most, a point; 1 to 15 digits ("5." and ".5" too, as the general reader
        // takes them), which also rules out a field not ended within the 16 bytes (`len` 32).
        if (marks & !points != 0)
            | (marks & marks.wrapping_sub(1) != 0)
            | (total_digits.wrapping_sub(1) > 14)
        {
            return None;
        }
        // The digits alone, zero in the sign's and the point's lanes.
        let digits = v128_and(digits, is_digit);
        let fraction_lane = if has_point { 16 - frac_digits } else { 0 };
        let mantissa = self.mantissa(digits, len, fraction_lane);
        // Exact mantissa, exact ±10^k: the quotient is the correctly rounded value, its sign
        // the divisor's.
        let value = mantissa / SIGNED_POW10[(negative << 4 | frac_digits) as usize & 31];
        Some((value, start + len as usize))
    }

    /// The number the digits of the field make (`digits`: zero where the field has no digit),
    /// exactly: output byte j takes input byte `j + len − 16`, one further left for the bytes
    /// left of `fraction_lane` (the fraction's first when there is a point, else 0), and
    /// nothing (swizzle index out of range: zero) left of the field.
    #[inline(always)]
    fn mantissa(&self, digits: v128, len: u32, fraction_lane: u32) -> f64 {
        // -1 (all ones) in the lanes left of the fraction.
        let shift = i8x16_lt(self.lane, i8x16_splat(fraction_lane as i8));
        let source = i8x16_add(i8x16_add(self.lane, i8x16_splat(len as i8 - 16)), shift);
        let aligned = i8x16_swizzle(digits, source);
        // Each 16-bit lane holds two digits, the first in its low byte: 10·low + high.
        let pairs = i16x8_add(
            i16x8_mul(v128_and(aligned, self.low_bytes), self.ten),
            u16x8_shr(aligned, 8),
        );
        let quads = i32x4_dot_i16x8(pairs, self.hundred);
        let quads = i16x8_narrow_i32x4(quads, quads);
        let eights = i32x4_dot_i16x8(quads, self.ten_thousand);
        // high · 10⁸ + low, both below 10⁸: exact in f64 (below 10¹⁵ < 2⁵³).
        let halves = f64x2_mul(f64x2_convert_low_i32x4(eights), self.halves);
        f64x2_extract_lane::<0>(halves) + f64x2_extract_lane::<1>(halves)
    }
}

/// Sixteen bytes as a vector (one unaligned `v128.load`).
#[inline(always)]
fn vector(bytes: &[u8; 16]) -> v128 {
    let (low, high) = bytes.split_at(8);
    let word = |b: &[u8]| u64::from_le_bytes(b.try_into().unwrap_or([0; 8]));
    u64x2(word(low), word(high))
}
