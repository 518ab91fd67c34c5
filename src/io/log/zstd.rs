//! A Zstandard frame decoder (RFC 8878), written for speed on wasm32 in safe Rust.
//!
//! It decodes a whole chunk into one flat `Vec<u8>` sized from the size the chunk states: a
//! match is copied from the output itself (no ring buffer, no second copy), in 16-byte steps
//! when the offset allows, so that the copies compile to vector loads and stores. Literals are
//! Huffman-decoded by a single table lookup per symbol, four streams interleaved; the sequences
//! by FSE tables that carry each code's baseline and extra bits.
//!
//! Every malformed input is an [`Error`] naming what is wrong and where (never a panic, never
//! an endless loop); the output never grows past the limit the caller gives. Dictionaries are
//! refused (MCAP writers do not use them).

use std::fmt;

/// The largest block, compressed or not (RFC 8878 § 3.1.1.2.3).
const BLOCK_MAX: usize = 128 << 10;
/// Bytes past the end of the output and literal buffers that the wide copies may overwrite.
const SLACK: usize = 32;

/// Why a zstd chunk does not decode.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum Error {
    /// The input is malformed: `what`, at byte `at` of the compressed input.
    Corrupt { at: usize, what: String },
    /// The frames decode to more than the `limit` bytes allowed.
    TooLong { limit: usize },
    /// No memory for the output.
    NoMemory { bytes: usize },
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Corrupt { at, what } => write!(f, "{what} (at byte {at} of the zstd data)"),
            Error::TooLong { limit } => write!(f, "its frames give more than {limit} bytes"),
            Error::NoMemory { bytes } => write!(f, "no memory for {bytes} bytes"),
        }
    }
}

type Result<T> = std::result::Result<T, Error>;

/// The format's features, for the tests to show that their inputs exercise each one.
#[cfg(all(test, not(target_arch = "wasm32")))]
const FEATURES: [&str; 25] = [
    "raw block",
    "RLE block",
    "compressed block",
    "raw literals",
    "RLE literals",
    "Huffman, 1 stream",
    "Huffman, 4 streams",
    "Huffman table repeated",
    "Huffman weights direct",
    "Huffman weights FSE",
    "literal lengths predefined",
    "literal lengths RLE",
    "literal lengths FSE",
    "literal lengths repeated",
    "offsets predefined",
    "offsets RLE",
    "offsets FSE",
    "offsets repeated",
    "match lengths predefined",
    "match lengths RLE",
    "match lengths FSE",
    "match lengths repeated",
    "checksum",
    "skippable frame",
    "no sequences",
];

#[cfg(test)]
thread_local! {
    static SEEN: std::cell::Cell<u64> = const { std::cell::Cell::new(0) };
}

/// Notes that feature `_i` of [`FEATURES`] was decoded (tests only).
#[inline(always)]
fn seen(_i: usize) {
    #[cfg(test)]
    SEEN.with(|s| s.set(s.get() | 1 << _i));
}

fn corrupt<T>(at: usize, what: impl Into<String>) -> Result<T> {
    Err(Error::Corrupt {
        at,
        what: what.into(),
    })
}

// ---------------------------------------------------------------------------------------------
// Code tables (RFC 8878 § 3.1.1.3.2.1)

const LL_BASE: [u32; 36] = [
    0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 18, 20, 22, 24, 28, 32, 40, 48, 64,
    128, 256, 512, 1024, 2048, 4096, 8192, 16384, 32768, 65536,
];
const LL_BITS: [u8; 36] = [
    0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 3, 3, 4, 6, 7, 8, 9, 10, 11,
    12, 13, 14, 15, 16,
];
const ML_BASE: [u32; 53] = [
    3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22, 23, 24, 25, 26, 27,
    28, 29, 30, 31, 32, 33, 34, 35, 37, 39, 41, 43, 47, 51, 59, 67, 83, 99, 131, 259, 515, 1027,
    2051, 4099, 8195, 16387, 32771, 65539,
];
const ML_BITS: [u8; 53] = [
    0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
    1, 1, 1, 1, 2, 2, 3, 3, 4, 4, 5, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16,
];
/// The largest offset code (its value has 31 extra bits).
const OF_MAX: usize = 31;

/// The code tables padded to 256 entries (past each code's largest: zeros, never used).
const fn padded<T: Copy, const N: usize>(table: [T; N], zero: T) -> [T; 256] {
    let mut out = [zero; 256];
    let mut i = 0;
    while i < N {
        out[i] = table[i];
        i += 1;
    }
    out
}
const LL_BASES: [u32; 256] = padded(LL_BASE, 0);
const LL_EXTRAS: [u8; 256] = padded(LL_BITS, 0);
const ML_BASES: [u32; 256] = padded(ML_BASE, 0);
const ML_EXTRAS: [u8; 256] = padded(ML_BITS, 0);
const OF_BASES: [u32; 256] = {
    let mut out = [0u32; 256];
    let mut i = 0;
    while i <= OF_MAX {
        out[i] = 1 << i;
        i += 1;
    }
    out
};
const OF_EXTRAS: [u8; 256] = {
    let mut out = [0u8; 256];
    let mut i = 0;
    while i <= OF_MAX {
        out[i] = i as u8;
        i += 1;
    }
    out
};

/// The predefined distributions and their accuracy logs (§ 3.1.1.3.2.2).
const LL_DEFAULT: [i16; 36] = [
    4, 3, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 1, 1, 1, 2, 2, 2, 2, 2, 2, 2, 2, 2, 3, 2, 1, 1, 1, 1, 1,
    -1, -1, -1, -1,
];
const ML_DEFAULT: [i16; 53] = [
    1, 4, 3, 2, 2, 2, 2, 2, 2, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1,
    1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, -1, -1, -1, -1, -1, -1, -1,
];
const OF_DEFAULT: [i16; 29] = [
    1, 1, 1, 1, 1, 1, 2, 2, 2, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, -1, -1, -1, -1, -1,
];

// ---------------------------------------------------------------------------------------------
// Bit streams

/// A bit stream read backwards (§ 4.1): from the last byte's highest set bit (the end mark,
/// not data) down to bit 0 of the first byte. `container` holds the 8 bytes at `pos` (zeros
/// past the end when the stream is shorter), of which the top `consumed` bits are read.
#[derive(Clone, Copy)]
struct BackBits<'a> {
    src: &'a [u8],
    pos: usize,
    container: u64,
    consumed: u32,
}

#[inline(always)]
fn load_u64(src: &[u8], pos: usize) -> u64 {
    match src.get(pos..pos + 8) {
        Some(b) => u64::from_le_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]]),
        None => {
            let mut b = [0u8; 8];
            let rest = src.get(pos..).unwrap_or(&[]);
            b[..rest.len().min(8)].copy_from_slice(&rest[..rest.len().min(8)]);
            u64::from_le_bytes(b)
        }
    }
}

impl<'a> BackBits<'a> {
    /// `None` when the stream is empty or its last byte has no end mark.
    fn new(src: &'a [u8]) -> Option<Self> {
        let last = *src.last()?;
        if last == 0 {
            return None;
        }
        let (pos, padding) = if src.len() >= 8 {
            (src.len() - 8, 0)
        } else {
            (0, (8 - src.len() as u32) * 8)
        };
        Some(BackBits {
            src,
            pos,
            container: load_u64(src, pos),
            consumed: padding + last.leading_zeros() + 1,
        })
    }

    /// The next `n` bits (`n` ≤ 56 after a [`refill`](Self::refill)), not consumed. Past the
    /// start of the stream the bits are zeros or garbage, which [`left`](Self::left) shows.
    #[inline(always)]
    fn peek(&self, n: u32) -> u64 {
        ((self.container << (self.consumed & 63)) >> 1) >> ((63 - n) & 63)
    }

    #[inline(always)]
    fn read(&mut self, n: u32) -> u64 {
        let v = self.peek(n);
        self.consumed += n;
        v
    }

    /// Moves the container back so that at least 56 bits are unread in it (or the stream's
    /// first 8 bytes are in it).
    #[inline(always)]
    fn refill(&mut self) {
        let back = ((self.consumed >> 3) as usize).min(self.pos);
        self.pos -= back;
        self.consumed -= (back as u32) << 3;
        self.container = load_u64(self.src, self.pos);
    }

    /// The bits not yet read: negative when reading went past the start.
    fn left(&self) -> i64 {
        self.pos as i64 * 8 + 64 - i64::from(self.consumed)
    }
}

/// `n` ≤ 24 bits of `src` from bit `at` on, read forwards (zeros past its end).
fn forward_bits(src: &[u8], at: usize, n: u32) -> u32 {
    let byte = at >> 3;
    let word = match src.get(byte..byte + 4) {
        Some(b) => u32::from_le_bytes([b[0], b[1], b[2], b[3]]),
        None => {
            let mut b = [0u8; 4];
            for (i, v) in b.iter_mut().enumerate() {
                *v = src.get(byte + i).copied().unwrap_or(0);
            }
            u32::from_le_bytes(b)
        }
    };
    (word >> (at & 7)) & ((1u32 << n) - 1)
}

// ---------------------------------------------------------------------------------------------
// FSE tables (§ 4.1.1)

/// Reads an FSE table description: the normalized counts into `norm` (at most `max_symbol`
/// + 1 of them), returning (symbols described, accuracy log, bytes read).
fn read_counts(
    src: &[u8],
    at: usize,
    max_symbol: usize,
    max_log: u32,
    norm: &mut [i16; 256],
) -> Result<(usize, u32, usize)> {
    let Some(&first) = src.first() else {
        return corrupt(at, "an FSE table description is missing");
    };
    let log = u32::from(first & 15) + 5;
    if log > max_log {
        return corrupt(
            at,
            format!("an FSE table's accuracy log is {log}, more than {max_log}"),
        );
    }
    let mut bit = 4usize;
    let mut remaining: i32 = (1 << log) + 1;
    let mut threshold: i32 = 1 << log;
    let mut nbits = log + 1;
    let mut symbol = 0usize;
    while remaining > 1 {
        if symbol > max_symbol {
            return corrupt(
                at,
                format!(
                    "an FSE table describes more than {} symbols",
                    max_symbol + 1
                ),
            );
        }
        let max = 2 * threshold - 1 - remaining;
        let v = forward_bits(src, bit, nbits) as i32;
        let value = if (v & (threshold - 1)) < max {
            bit += nbits as usize - 1;
            v & (threshold - 1)
        } else {
            bit += nbits as usize;
            let v = v & (2 * threshold - 1);
            if v >= threshold {
                v - max
            } else {
                v
            }
        };
        let count = value - 1;
        remaining -= count.abs();
        norm[symbol] = count as i16;
        symbol += 1;
        if count == 0 {
            // A run of zero counts: 2-bit repeat flags, 3 meaning "3 more, and another flag".
            loop {
                let repeat = forward_bits(src, bit, 2) as usize;
                bit += 2;
                if symbol + repeat > max_symbol + 1 {
                    return corrupt(
                        at,
                        format!(
                            "an FSE table describes more than {} symbols",
                            max_symbol + 1
                        ),
                    );
                }
                norm[symbol..symbol + repeat].fill(0);
                symbol += repeat;
                if repeat != 3 {
                    break;
                }
            }
        }
        while remaining < threshold {
            nbits -= 1;
            threshold >>= 1;
        }
        if bit > src.len() * 8 {
            break;
        }
    }
    let bytes = bit.div_ceil(8);
    if remaining != 1 || bytes > src.len() {
        return corrupt(at, "an FSE table description is corrupted");
    }
    Ok((symbol, log, bytes))
}

/// One state of a plain FSE table: its symbol, and the next state's base and bit count.
#[derive(Clone, Copy, Default)]
struct Cell {
    symbol: u8,
    bits: u8,
    next: u16,
}

/// Spreads the symbols of the normalized counts `norm` (summing to 2^`log`, -1 meaning "less
/// than 1") over the states of their decoding table, into `symbols[..1 << log]`; `next`
/// receives each symbol's first state count (§ 4.1.1).
fn spread(
    norm: &[i16],
    log: u32,
    symbols: &mut [u8; 512],
    next: &mut [u16; 256],
) -> std::result::Result<(), ()> {
    let size = 1usize << log;
    let total: i32 = norm.iter().map(|&p| i32::from(p).abs()).sum();
    if total != size as i32 || norm.len() > 256 || size > 512 {
        return Err(());
    }
    let mut high = size as isize - 1;
    for (s, &p) in norm.iter().enumerate() {
        if p == -1 {
            symbols[high as usize] = s as u8;
            high -= 1;
            next[s] = 1;
        } else {
            next[s] = p.max(0) as u16;
        }
    }
    let step = (size >> 1) + (size >> 3) + 3;
    let mask = size - 1;
    let mut pos = 0usize;
    if high == size as isize - 1 {
        // No "less than 1" symbols: every state takes the next symbol.
        for (s, &p) in norm.iter().enumerate() {
            for _ in 0..p {
                symbols[pos & 511] = s as u8;
                pos = (pos + step) & mask;
            }
        }
    } else {
        for (s, &p) in norm.iter().enumerate() {
            for _ in 0..p.max(0) {
                symbols[pos & 511] = s as u8;
                pos = (pos + step) & mask;
                while pos as isize > high {
                    pos = (pos + step) & mask;
                }
            }
        }
    }
    if pos != 0 {
        return Err(());
    }
    Ok(())
}

/// The number of bits and the next state's base of state `x` (counted from the symbol's
/// count up) in a table of 2^`log` states.
#[inline(always)]
fn fse_next(x: u16, log: u32) -> (u8, u16) {
    let bits = log - (15 - x.leading_zeros());
    (bits as u8, ((u32::from(x) << bits) - (1u32 << log)) as u16)
}

/// Builds the decoding table of the normalized counts `norm` into `cells[..1 << log]`.
fn build_cells(norm: &[i16], log: u32, cells: &mut [Cell]) -> std::result::Result<(), ()> {
    let mut symbols = [0u8; 512];
    let mut next = [0u16; 256];
    spread(norm, log, &mut symbols, &mut next)?;
    for (cell, &symbol) in cells.iter_mut().zip(&symbols[..1 << log]) {
        let x = next[symbol as usize];
        next[symbol as usize] += 1;
        let (bits, base) = fse_next(x, log);
        *cell = Cell {
            symbol,
            bits,
            next: base,
        };
    }
    Ok(())
}

/// One state of a sequence table: the code's baseline and extra bits with the FSE fields.
#[derive(Clone, Copy, Default)]
struct SeqCell {
    base: u32,
    next: u16,
    bits: u8,
    extra: u8,
}

/// A literal-length, match-length or offset table, the last one used (for the repeat mode).
#[derive(Clone)]
struct SeqTable<const N: usize> {
    cells: [SeqCell; N],
    log: u32,
    /// Whether the table is set in this frame (the repeat mode needs one).
    set: bool,
}

impl<const N: usize> Default for SeqTable<N> {
    fn default() -> Self {
        SeqTable {
            cells: [SeqCell::default(); N],
            log: 0,
            set: false,
        }
    }
}

/// Which of the three sequence codes.
#[derive(Clone, Copy)]
enum Code {
    Literals,
    Offsets,
    Matches,
}

impl Code {
    fn name(self) -> &'static str {
        match self {
            Code::Literals => "literal length",
            Code::Offsets => "offset",
            Code::Matches => "match length",
        }
    }
    fn max_symbol(self) -> usize {
        match self {
            Code::Literals => 35,
            Code::Offsets => OF_MAX,
            Code::Matches => 52,
        }
    }
    fn max_log(self) -> u32 {
        match self {
            Code::Offsets => 8,
            _ => 9,
        }
    }
    /// The baseline and extra bits of each code (any table symbol ≤ 255 indexes them).
    fn tables(self) -> (&'static [u32; 256], &'static [u8; 256]) {
        match self {
            Code::Literals => (&LL_BASES, &LL_EXTRAS),
            Code::Matches => (&ML_BASES, &ML_EXTRAS),
            Code::Offsets => (&OF_BASES, &OF_EXTRAS),
        }
    }
    fn cell(self, symbol: u8) -> SeqCell {
        let (bases, extras) = self.tables();
        SeqCell {
            base: bases[symbol as usize],
            next: 0,
            bits: 0,
            extra: extras[symbol as usize],
        }
    }
}

impl<const N: usize> SeqTable<N> {
    fn build(&mut self, code: Code, norm: &[i16], log: u32) -> std::result::Result<(), ()> {
        let mut symbols = [0u8; 512];
        let mut next = [0u16; 256];
        spread(norm, log, &mut symbols, &mut next)?;
        let (bases, extras) = code.tables();
        for (cell, &symbol) in self.cells.iter_mut().zip(&symbols[..1 << log]) {
            let s = symbol as usize;
            let x = next[s];
            next[s] += 1;
            let (bits, base) = fse_next(x, log);
            *cell = SeqCell {
                base: bases[s],
                next: base,
                bits,
                extra: extras[s],
            };
        }
        self.log = log;
        self.set = true;
        Ok(())
    }

    fn rle(&mut self, code: Code, symbol: u8) {
        self.cells[0] = code.cell(symbol);
        self.log = 0;
        self.set = true;
    }

    /// Reads the table of `mode` from `src` (at byte `at` of the input), returning the bytes
    /// read.
    fn read(
        &mut self,
        code: Code,
        mode: u8,
        src: &[u8],
        at: usize,
        predefined: &Self,
    ) -> Result<usize> {
        match mode {
            0 => {
                self.clone_from(predefined);
                Ok(0)
            }
            1 => {
                let Some(&symbol) = src.first() else {
                    return corrupt(at, format!("the {} RLE symbol is missing", code.name()));
                };
                if symbol as usize > code.max_symbol() {
                    return corrupt(at, format!("{} code {symbol} does not exist", code.name()));
                }
                self.rle(code, symbol);
                Ok(1)
            }
            2 => {
                let mut norm = [0i16; 256];
                let (n, log, bytes) =
                    read_counts(src, at, code.max_symbol(), code.max_log(), &mut norm)?;
                if self.build(code, &norm[..n], log).is_err() {
                    return corrupt(at, format!("the {} FSE table is corrupted", code.name()));
                }
                Ok(bytes)
            }
            _ => {
                if !self.set {
                    return corrupt(
                        at,
                        format!(
                            "the {} table repeats, but there is none before",
                            code.name()
                        ),
                    );
                }
                Ok(0)
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Huffman literals (§ 4.2)

/// The largest Huffman code length.
const HUF_MAX_BITS: u32 = 11;

/// A Huffman decoding table: for each `log`-bit prefix, the symbol (high byte) and its code
/// length (low byte). `log` 0: none yet in this frame.
struct HufTable {
    cells: [u16; 1 << HUF_MAX_BITS],
    log: u32,
}

impl Default for HufTable {
    fn default() -> Self {
        HufTable {
            cells: [0; 1 << HUF_MAX_BITS],
            log: 0,
        }
    }
}

impl HufTable {
    /// Reads a Huffman tree description (§ 4.2.1) at the start of `src`, returning its length.
    fn read(&mut self, src: &[u8], at: usize) -> Result<usize> {
        let Some(&header) = src.first() else {
            return corrupt(at, "the Huffman tree description is missing");
        };
        let mut weights = [0u8; 256];
        let (count, used) = if header >= 128 {
            // Weights stored directly, 4 bits each.
            seen(8);
            let n = header as usize - 127;
            let bytes = n.div_ceil(2);
            let Some(packed) = src.get(1..1 + bytes) else {
                return corrupt(at, "the Huffman weights are cut");
            };
            for i in 0..n {
                let b = packed[i / 2];
                weights[i] = if i % 2 == 0 { b >> 4 } else { b & 15 };
            }
            (n, 1 + bytes)
        } else {
            let size = header as usize;
            seen(9);
            let Some(packed) = src.get(1..1 + size) else {
                return corrupt(at, "the Huffman weights are cut");
            };
            (fse_weights(packed, at + 1, &mut weights)?, 1 + size)
        };
        self.build(&mut weights, count, at)?;
        Ok(used)
    }

    /// Builds the table from `count` weights, the last one implied (§ 4.2.1.3).
    fn build(&mut self, weights: &mut [u8; 256], count: usize, at: usize) -> Result<()> {
        let bad = |what: &str| corrupt(at, format!("the Huffman weights are corrupted: {what}"));
        if count == 0 || count > 255 {
            return bad("no weights");
        }
        let mut total = 0u32;
        for &w in &weights[..count] {
            if w > HUF_MAX_BITS as u8 {
                return bad("a weight above 11");
            }
            if w > 0 {
                total += 1 << (w - 1);
            }
        }
        if total == 0 {
            return bad("all zero");
        }
        let log = 32 - total.leading_zeros(); // the highest bit of total, plus one
        if log > HUF_MAX_BITS {
            return bad("codes longer than 11 bits");
        }
        let rest = (1u32 << log) - total;
        if !rest.is_power_of_two() {
            return bad("they do not make a complete code");
        }
        weights[count] = (rest.trailing_zeros() + 1) as u8;
        let symbols = count + 1;
        let mut per_weight = [0u32; 16];
        for &w in &weights[..symbols] {
            per_weight[w as usize] += 1;
        }
        if per_weight[1] < 2 || per_weight[1] % 2 == 1 {
            return bad("not an even number of longest codes");
        }
        let mut start = [0usize; 16];
        let mut next = 0usize;
        for w in 1..=log as usize {
            start[w] = next;
            next += (per_weight[w] as usize) << (w - 1);
        }
        for (symbol, &w) in weights[..symbols].iter().enumerate() {
            if w == 0 {
                continue;
            }
            let w = w as usize;
            let len = 1usize << (w - 1);
            let cell = ((symbol as u16) << 8) | (log as u16 + 1 - w as u16);
            self.cells[start[w]..start[w] + len].fill(cell);
            start[w] += len;
        }
        self.log = log;
        Ok(())
    }

    /// Decodes one stream of `out.len()` literals.
    fn decode1(&self, src: &[u8], at: usize, out: &mut [u8]) -> Result<()> {
        let Some(mut bits) = BackBits::new(src) else {
            return corrupt(at, "a Huffman stream has no end mark");
        };
        let shift = 64 - self.log;
        let mut chunks = out.chunks_exact_mut(4);
        for quad in &mut chunks {
            bits.refill();
            for v in quad {
                *v = self.symbol(&mut bits, shift);
            }
        }
        for v in chunks.into_remainder() {
            bits.refill();
            *v = self.symbol(&mut bits, shift);
        }
        bits.refill();
        if bits.left() != 0 {
            return corrupt(at, "a Huffman stream does not end with its literals");
        }
        Ok(())
    }

    /// Decodes the four streams of `out.len()` literals, after their 6-byte jump table.
    fn decode4(&self, src: &[u8], at: usize, out: &mut [u8]) -> Result<()> {
        if src.len() < 6 {
            return corrupt(at, "the Huffman jump table is cut");
        }
        let size = |i: usize| u16::from_le_bytes([src[i], src[i + 1]]) as usize;
        let (s1, s2, s3) = (size(0), size(2), size(4));
        let streams = &src[6..];
        if s1 + s2 + s3 > streams.len() {
            return corrupt(at, "the Huffman jump table points past the literals");
        }
        let segment = out.len().div_ceil(4);
        if 3 * segment > out.len() {
            return corrupt(at, "too few literals for four Huffman streams");
        }
        let (a, rest) = streams.split_at(s1);
        let (b, rest) = rest.split_at(s2);
        let (c, d) = rest.split_at(s3);
        let starts = [at + 6, at + 6 + s1, at + 6 + s1 + s2, at + 6 + s1 + s2 + s3];
        let stream = |s, at| match BackBits::new(s) {
            Some(bits) => Ok(bits),
            None => corrupt(at, "a Huffman stream has no end mark"),
        };
        let mut r1 = stream(a, starts[0])?;
        let mut r2 = stream(b, starts[1])?;
        let mut r3 = stream(c, starts[2])?;
        let mut r4 = stream(d, starts[3])?;
        let (o1, rest) = out.split_at_mut(segment);
        let (o2, rest) = rest.split_at_mut(segment);
        let (o3, o4) = rest.split_at_mut(segment);
        let shift = 64 - self.log;
        // The four streams interleaved while the last (the shortest) has 4 more literals.
        let quads = o4.len() / 4;
        for (((q1, q2), q3), q4) in o1
            .chunks_exact_mut(4)
            .zip(o2.chunks_exact_mut(4))
            .zip(o3.chunks_exact_mut(4))
            .zip(o4.chunks_exact_mut(4))
            .take(quads)
        {
            r1.refill();
            r2.refill();
            r3.refill();
            r4.refill();
            for k in 0..4 {
                q1[k] = self.symbol(&mut r1, shift);
                q2[k] = self.symbol(&mut r2, shift);
                q3[k] = self.symbol(&mut r3, shift);
                q4[k] = self.symbol(&mut r4, shift);
            }
        }
        for (i, (mut bits, out)) in [(r1, o1), (r2, o2), (r3, o3), (r4, o4)]
            .into_iter()
            .enumerate()
        {
            for v in &mut out[quads * 4..] {
                bits.refill();
                *v = self.symbol(&mut bits, shift);
            }
            bits.refill();
            if bits.left() != 0 {
                return corrupt(starts[i], "a Huffman stream does not end with its literals");
            }
        }
        Ok(())
    }

    #[inline(always)]
    fn symbol(&self, bits: &mut BackBits<'_>, shift: u32) -> u8 {
        let index = ((bits.container << (bits.consumed & 63)) >> shift) as usize;
        let cell = self.cells[index & ((1 << HUF_MAX_BITS) - 1)];
        bits.consumed += u32::from(cell & 0xFF);
        (cell >> 8) as u8
    }
}

/// Decodes FSE-compressed Huffman weights (§ 4.2.1.2): two states take turns on one stream
/// until it is read past its start. Returns the number of weights.
fn fse_weights(src: &[u8], at: usize, weights: &mut [u8; 256]) -> Result<usize> {
    let mut norm = [0i16; 256];
    let (n, log, used) = read_counts(src, at, 255, 6, &mut norm)?;
    let mut cells = [Cell::default(); 64];
    if build_cells(&norm[..n], log, &mut cells).is_err() {
        return corrupt(at, "the Huffman weights' FSE table is corrupted");
    }
    let Some(mut bits) = BackBits::new(&src[used..]) else {
        return corrupt(at + used, "the Huffman weights' stream has no end mark");
    };
    let mut states = [bits.read(log) as usize, 0];
    states[1] = bits.read(log) as usize;
    bits.refill();
    let mut count = 0usize;
    let mut turn = 0;
    loop {
        if count + 2 > 255 {
            return corrupt(at, "more than 255 Huffman weights");
        }
        let cell = cells[states[turn] & 63];
        weights[count] = cell.symbol;
        count += 1;
        states[turn] = cell.next as usize + bits.read(u32::from(cell.bits)) as usize;
        bits.refill();
        if bits.left() < 0 {
            weights[count] = cells[states[1 - turn] & 63].symbol;
            count += 1;
            return Ok(count);
        }
        turn = 1 - turn;
    }
}

// ---------------------------------------------------------------------------------------------
// Copies

/// Copies `len` bytes from `src[from..]` to `dst[to..]`; may write up to 32 bytes past
/// `to + len` (and read past `from + len`) when both slices have room.
#[inline(always)]
fn copy_literals(dst: &mut [u8], to: usize, src: &[u8], from: usize, len: usize) {
    if len <= 16 && from + 16 <= src.len() && to + 16 <= dst.len() {
        dst[to..to + 16].copy_from_slice(&src[from..from + 16]);
    } else if len <= 128 && from + len + 32 <= src.len() && to + len + 32 <= dst.len() {
        // Steps of 32 bytes, cheaper than a call for these lengths.
        let mut done = 0;
        while done < len {
            dst[to + done..to + done + 32].copy_from_slice(&src[from + done..from + done + 32]);
            done += 32;
        }
    } else {
        dst[to..to + len].copy_from_slice(&src[from..from + len]);
    }
}

/// Copies the match of `len` bytes at `offset` (1 ≤ `offset` ≤ `to`) back, to `dst[to..]`;
/// may write up to 16 bytes past its end when `dst` has room.
#[inline(always)]
fn copy_match(dst: &mut [u8], to: usize, offset: usize, len: usize) {
    let from = to - offset;
    if to + len + 16 > dst.len() {
        // (Not with the slack the callers keep.)
        for i in 0..len {
            dst[to + i] = dst[from + i];
        }
    } else if offset >= 32 && to + len + 32 <= dst.len() {
        // Each 32-byte step reads bytes written before it.
        let mut done = 0;
        while done < len {
            let (head, tail) = dst.split_at_mut(to + done);
            tail[..32].copy_from_slice(&head[from + done..from + done + 32]);
            done += 32;
        }
    } else if offset >= 16 {
        // Each 16-byte step reads bytes written before it.
        let mut done = 0;
        while done < len {
            let (head, tail) = dst.split_at_mut(to + done);
            tail[..16].copy_from_slice(&head[from + done..from + done + 16]);
            done += 16;
        }
    } else if offset == 1 {
        let byte = dst[from];
        dst[to..to + len].fill(byte);
    } else {
        // A short period: once `far - offset` bytes are written byte by byte, the same
        // bytes repeat `far` back, a multiple of the period of at least 8 bytes.
        const FAR: [usize; 8] = [8, 8, 8, 9, 8, 10, 12, 14]; // offset * ceil(8 / offset)
        let far = if offset >= 8 { offset } else { FAR[offset] };
        let first = (far - offset).min(len);
        for i in 0..first {
            dst[to + i] = dst[from + i];
        }
        let mut done = first;
        while done < len {
            let (head, tail) = dst.split_at_mut(to + done);
            tail[..8].copy_from_slice(&head[to + done - far..to + done - far + 8]);
            done += 8;
        }
    }
}

// ---------------------------------------------------------------------------------------------
// xxHash64, for the frame checksum (§ 3.1.1)

const P1: u64 = 0x9E37_79B1_85EB_CA87;
const P2: u64 = 0xC2B2_AE3D_27D4_EB4F;
const P3: u64 = 0x1656_67B1_9E37_79F9;
const P4: u64 = 0x85EB_CA77_C2B2_AE63;
const P5: u64 = 0x27D4_EB2F_1656_67C5;

fn xxh_round(acc: u64, input: u64) -> u64 {
    acc.wrapping_add(input.wrapping_mul(P2))
        .rotate_left(31)
        .wrapping_mul(P1)
}

fn xxh_merge(acc: u64, v: u64) -> u64 {
    (acc ^ xxh_round(0, v)).wrapping_mul(P1).wrapping_add(P4)
}

fn u64_at(b: &[u8], i: usize) -> u64 {
    u64::from_le_bytes([
        b[i],
        b[i + 1],
        b[i + 2],
        b[i + 3],
        b[i + 4],
        b[i + 5],
        b[i + 6],
        b[i + 7],
    ])
}

/// xxHash64 of `data` with seed 0.
pub(crate) fn xxh64(data: &[u8]) -> u64 {
    let mut stripes = data.chunks_exact(32);
    let mut h = if data.len() >= 32 {
        let mut v = [P1.wrapping_add(P2), P2, 0, 0u64.wrapping_sub(P1)];
        for s in &mut stripes {
            for (k, acc) in v.iter_mut().enumerate() {
                *acc = xxh_round(*acc, u64_at(s, 8 * k));
            }
        }
        let mut h = v[0]
            .rotate_left(1)
            .wrapping_add(v[1].rotate_left(7))
            .wrapping_add(v[2].rotate_left(12))
            .wrapping_add(v[3].rotate_left(18));
        for acc in v {
            h = xxh_merge(h, acc);
        }
        h
    } else {
        P5
    };
    h = h.wrapping_add(data.len() as u64);
    let tail = stripes.remainder();
    let mut words = tail.chunks_exact(8);
    for w in &mut words {
        h ^= xxh_round(0, u64_at(w, 0));
        h = h.rotate_left(27).wrapping_mul(P1).wrapping_add(P4);
    }
    let mut rest = words.remainder();
    if rest.len() >= 4 {
        let w = u32::from_le_bytes([rest[0], rest[1], rest[2], rest[3]]);
        h ^= u64::from(w).wrapping_mul(P1);
        h = h.rotate_left(23).wrapping_mul(P2).wrapping_add(P3);
        rest = &rest[4..];
    }
    for &b in rest {
        h ^= u64::from(b).wrapping_mul(P5);
        h = h.rotate_left(11).wrapping_mul(P1);
    }
    h ^= h >> 33;
    h = h.wrapping_mul(P2);
    h ^= h >> 29;
    h = h.wrapping_mul(P3);
    h ^ (h >> 32)
}

// ---------------------------------------------------------------------------------------------
// The decoder

/// The tables of the sequences: the last ones used in the frame, and the predefined ones.
struct Tables {
    ll: SeqTable<512>,
    ml: SeqTable<512>,
    of: SeqTable<256>,
    ll_default: SeqTable<512>,
    ml_default: SeqTable<512>,
    of_default: SeqTable<256>,
    /// The repeat offsets (§ 3.1.1.5).
    rep: [usize; 3],
}

impl Default for Tables {
    fn default() -> Self {
        let mut t = Tables {
            ll: SeqTable::default(),
            ml: SeqTable::default(),
            of: SeqTable::default(),
            ll_default: SeqTable::default(),
            ml_default: SeqTable::default(),
            of_default: SeqTable::default(),
            rep: [1, 4, 8],
        };
        // The predefined distributions are valid: these cannot fail.
        let built = [
            t.ll_default.build(Code::Literals, &LL_DEFAULT, 6),
            t.ml_default.build(Code::Matches, &ML_DEFAULT, 6),
            t.of_default.build(Code::Offsets, &OF_DEFAULT, 5),
        ];
        debug_assert!(built.iter().all(|b| b.is_ok()));
        t
    }
}

/// A reusable zstd decoder: its tables and literal buffer are allocated once.
pub(crate) struct Decoder {
    huf: Box<HufTable>,
    tables: Box<Tables>,
    /// The literals of the current block, and `SLACK` bytes for the wide copies.
    literals: Vec<u8>,
}

impl Default for Decoder {
    fn default() -> Self {
        Decoder {
            huf: Box::default(),
            tables: Box::default(),
            literals: vec![0; BLOCK_MAX + SLACK],
        }
    }
}

impl fmt::Debug for Decoder {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("zstd::Decoder")
    }
}

/// The output while it is written: `buf` (its length is its room, which may hold stale bytes
/// past `len`), of which `len` bytes are decoded; it never grows past `limit` + [`SLACK`].
struct Output<'a> {
    buf: &'a mut Vec<u8>,
    len: usize,
    limit: usize,
}

impl Output<'_> {
    /// Makes room for `more` bytes after `len` (and the slack), or says the limit is passed.
    fn room(&mut self, more: usize) -> Result<()> {
        let need = self.len + more;
        if need > self.limit {
            return Err(Error::TooLong { limit: self.limit });
        }
        self.grow(need + SLACK)
    }

    /// Room for up to `more` bytes, as far as the limit allows (blocks of unknown output).
    fn room_upto(&mut self, more: usize) -> Result<()> {
        self.grow((self.len + more).min(self.limit) + SLACK)
    }

    fn grow(&mut self, need: usize) -> Result<()> {
        if self.buf.len() >= need {
            return Ok(());
        }
        // Double, up to the limit: no more than the limit and slack is ever allocated.
        let target = need
            .max(self.buf.len().saturating_mul(2))
            .min(self.limit + SLACK);
        let target = target.max(need);
        if self.buf.try_reserve_exact(target - self.buf.len()).is_err() {
            return Err(Error::NoMemory { bytes: target });
        }
        self.buf.resize(target, 0);
        Ok(())
    }
}

impl Decoder {
    /// Decodes the zstd frames of `src` (skippable frames skipped) into `out`, replacing what
    /// it held: at most `limit` bytes, room for `expected` of them made first. On an error,
    /// `out` holds the blocks decoded before it.
    pub(crate) fn decode(
        &mut self,
        src: &[u8],
        out: &mut Vec<u8>,
        limit: usize,
        expected: usize,
    ) -> Result<()> {
        let mut o = Output {
            buf: out,
            len: 0,
            limit,
        };
        let result = o.grow(expected.min(limit) + SLACK).and_then(|()| {
            // (No bytes are no frames, as for the reference decoder.)
            let mut at = 0;
            while at < src.len() {
                at = self.frame(src, at, &mut o)?;
            }
            Ok(())
        });
        let len = o.len;
        out.truncate(len);
        result
    }

    /// Decodes the frame at `src[at..]`, returning where it ends.
    fn frame(&mut self, src: &[u8], at: usize, out: &mut Output<'_>) -> Result<usize> {
        let Some(magic) = src.get(at..at + 4) else {
            return corrupt(at, "a frame is cut in its magic number");
        };
        let magic = u32::from_le_bytes([magic[0], magic[1], magic[2], magic[3]]);
        if magic & 0xFFFF_FFF0 == 0x184D_2A50 {
            let Some(size) = src.get(at + 4..at + 8) else {
                return corrupt(at, "a skippable frame is cut in its size");
            };
            let size = u32::from_le_bytes([size[0], size[1], size[2], size[3]]) as usize;
            if size > src.len() - (at + 8) {
                return corrupt(at, format!("a skippable frame of {size} bytes is cut"));
            }
            seen(23);
            return Ok(at + 8 + size);
        }
        if magic != 0xFD2F_B528 {
            return corrupt(at, format!("not a zstd frame (magic number {magic:#010x})"));
        }
        let mut pos = at + 4;
        let Some(&descriptor) = src.get(pos) else {
            return corrupt(pos, "the frame header is cut");
        };
        pos += 1;
        let size_flag = descriptor >> 6;
        let single_segment = descriptor & 0x20 != 0;
        let has_checksum = descriptor & 0x04 != 0;
        let dict_flag = descriptor & 3;
        if descriptor & 0x08 != 0 {
            return corrupt(at + 4, "the frame header's reserved bit is set");
        }
        let dict_bytes = [0usize, 1, 2, 4][dict_flag as usize];
        let size_bytes = match size_flag {
            0 => usize::from(single_segment),
            1 => 2,
            2 => 4,
            _ => 8,
        };
        let header_end = pos + usize::from(!single_segment) + dict_bytes + size_bytes;
        let Some(header) = src.get(pos..header_end) else {
            return corrupt(pos, "the frame header is cut");
        };
        let le = |b: &[u8]| b.iter().rev().fold(0u64, |v, &x| (v << 8) | u64::from(x));
        let mut h = 0;
        let mut window: u64 = 0;
        if !single_segment {
            let w = header[0];
            let log = 10 + u32::from(w >> 3);
            if log > 31 {
                return corrupt(pos, format!("a window of 2^{log} bytes (at most 2^31)"));
            }
            let base = 1u64 << log;
            window = base + (base >> 3) * u64::from(w & 7);
            h = 1;
        }
        let dict = le(&header[h..h + dict_bytes]);
        h += dict_bytes;
        if dict != 0 {
            return corrupt(
                pos,
                format!("the frame needs dictionary {dict}; dictionaries are not supported"),
            );
        }
        let content_size = match size_bytes {
            0 => None,
            2 => Some(le(&header[h..h + 2]) + 256),
            n => Some(le(&header[h..h + n])),
        };
        if single_segment {
            // (The size is there: the flags give it at least one byte.)
            window = content_size.unwrap_or(0);
        }
        if let Some(size) = content_size {
            if size > (out.limit - out.len) as u64 {
                return Err(Error::TooLong { limit: out.limit });
            }
        }
        let block_max = window.min(BLOCK_MAX as u64) as usize;
        pos = header_end;

        // A new frame: no tables, the first repeat offsets.
        self.huf.log = 0;
        self.tables.ll.set = false;
        self.tables.ml.set = false;
        self.tables.of.set = false;
        self.tables.rep = [1, 4, 8];
        let start = out.len;
        if let Some(size) = content_size {
            out.room(size as usize)?;
        }
        loop {
            let Some(b) = src.get(pos..pos + 3) else {
                return corrupt(pos, "a block header is cut");
            };
            let header = u32::from(b[0]) | u32::from(b[1]) << 8 | u32::from(b[2]) << 16;
            let last = header & 1 != 0;
            let kind = (header >> 1) & 3;
            let size = (header >> 3) as usize;
            let block_at = pos;
            pos += 3;
            if size > block_max {
                return corrupt(
                    block_at,
                    format!("a block of {size} bytes, more than the {block_max} allowed"),
                );
            }
            match kind {
                0 => {
                    seen(0);
                    let Some(raw) = src.get(pos..pos + size) else {
                        return corrupt(block_at, format!("a raw block of {size} bytes is cut"));
                    };
                    out.room(size)?;
                    out.buf[out.len..out.len + size].copy_from_slice(raw);
                    out.len += size;
                    pos += size;
                }
                1 => {
                    seen(1);
                    let Some(&byte) = src.get(pos) else {
                        return corrupt(block_at, "an RLE block is cut");
                    };
                    out.room(size)?;
                    out.buf[out.len..out.len + size].fill(byte);
                    out.len += size;
                    pos += 1;
                }
                2 => {
                    seen(2);
                    let Some(block) = src.get(pos..pos + size) else {
                        return corrupt(
                            block_at,
                            format!("a compressed block of {size} bytes is cut"),
                        );
                    };
                    out.room_upto(block_max)?;
                    out.len = self.compressed_block(block, pos, out, start, block_max)?;
                    pos += size;
                }
                _ => return corrupt(block_at, "a block of the reserved type"),
            }
            if last {
                break;
            }
        }
        let produced = out.len - start;
        if let Some(size) = content_size {
            if produced as u64 != size {
                return corrupt(
                    at,
                    format!("the frame says it has {size} bytes, its blocks give {produced}"),
                );
            }
        }
        if has_checksum {
            let Some(c) = src.get(pos..pos + 4) else {
                return corrupt(pos, "the frame's checksum is cut");
            };
            seen(22);
            let stored = u32::from_le_bytes([c[0], c[1], c[2], c[3]]);
            let computed = xxh64(&out.buf[start..out.len]) as u32;
            if stored != computed {
                return corrupt(
                    pos,
                    format!(
                        "the frame's checksum is {stored:#010x}, its content's {computed:#010x}"
                    ),
                );
            }
            pos += 4;
        }
        Ok(pos)
    }

    /// Decodes a compressed block (`block` at byte `at` of the input) to `out.buf[out.len..]`,
    /// whose frame starts at `frame_start`, at most `block_max` bytes; returns the new length.
    fn compressed_block(
        &mut self,
        block: &[u8],
        at: usize,
        out: &mut Output<'_>,
        frame_start: usize,
        block_max: usize,
    ) -> Result<usize> {
        let limit = out.limit;
        let end = (out.len + block_max).min(limit);
        let too_long = || {
            if end == limit {
                Error::TooLong { limit }
            } else {
                Error::Corrupt {
                    at,
                    what: format!("a block decodes to more than {block_max} bytes"),
                }
            }
        };
        // Literals section (§ 3.1.1.3.1).
        let Some(&b0) = block.first() else {
            return corrupt(at, "an empty compressed block");
        };
        let kind = b0 & 3;
        let format = (b0 >> 2) & 3;
        let byte = |i: usize| block.get(i).copied().map(u32::from);
        let cut = || corrupt(at, "the literals header is cut");
        let literals: &[u8];
        let count: usize;
        let seq_start: usize;
        match kind {
            0 | 1 => {
                let (size, header) = match format {
                    0 | 2 => (u32::from(b0 >> 3), 1),
                    1 => match byte(1) {
                        Some(b1) => (u32::from(b0 >> 4) | b1 << 4, 2),
                        None => return cut(),
                    },
                    _ => match (byte(1), byte(2)) {
                        (Some(b1), Some(b2)) => (u32::from(b0 >> 4) | b1 << 4 | b2 << 12, 3),
                        _ => return cut(),
                    },
                };
                count = size as usize;
                seen(3 + kind as usize);
                if count > BLOCK_MAX {
                    return corrupt(at, format!("{count} literals in a block"));
                }
                if kind == 0 {
                    if header + count > block.len() {
                        return corrupt(at, format!("{count} raw literals are cut"));
                    }
                    // The raw literals are read in place, with the rest of the block as slack.
                    literals = &block[header..];
                    seq_start = header + count;
                } else {
                    let Some(&v) = block.get(header) else {
                        return corrupt(at, "the RLE literal is missing");
                    };
                    self.literals[..count].fill(v);
                    literals = &self.literals;
                    seq_start = header + 1;
                }
            }
            _ => {
                let (header, bits) = match format {
                    0 | 1 => (3, 10),
                    2 => (4, 14),
                    _ => (5, 18),
                };
                let Some(h) = block.get(..header) else {
                    return cut();
                };
                let h = h.iter().rev().fold(0u64, |v, &x| (v << 8) | u64::from(x));
                let mask = (1u64 << bits) - 1;
                count = ((h >> 4) & mask) as usize;
                let compressed = ((h >> (4 + bits)) & mask) as usize;
                if count > BLOCK_MAX {
                    return corrupt(at, format!("{count} literals in a block"));
                }
                let Some(payload) = block.get(header..header + compressed) else {
                    return corrupt(
                        at,
                        format!("{compressed} bytes of Huffman literals are cut"),
                    );
                };
                let mut used = 0;
                seen(if kind == 3 {
                    7
                } else if format == 0 {
                    5
                } else {
                    6
                });
                if kind == 2 {
                    used = self.huf.read(payload, at + header)?;
                } else if self.huf.log == 0 {
                    return corrupt(
                        at,
                        "the literals reuse a Huffman table, but there is none before",
                    );
                }
                let streams = &payload[used..];
                let dst = &mut self.literals[..count];
                if format == 0 {
                    self.huf.decode1(streams, at + header + used, dst)?;
                } else {
                    self.huf.decode4(streams, at + header + used, dst)?;
                }
                literals = &self.literals;
                seq_start = header + compressed;
            }
        }

        // Sequences section (§ 3.1.1.3.2).
        let seq = &block[seq_start..];
        let seq_at = at + seq_start;
        let Some(&s0) = seq.first() else {
            return corrupt(seq_at, "the sequences section is missing");
        };
        let (sequences, mut pos) = match s0 {
            0..=127 => (usize::from(s0), 1),
            128..=254 => match seq.get(1) {
                Some(&s1) => ((usize::from(s0 - 128) << 8) + usize::from(s1), 2),
                None => return corrupt(seq_at, "the sequences header is cut"),
            },
            255 => match seq.get(1..3) {
                Some(s) => (usize::from(s[0]) + (usize::from(s[1]) << 8) + 0x7F00, 3),
                None => return corrupt(seq_at, "the sequences header is cut"),
            },
        };
        let buf = &mut out.buf[..];
        let mut op = out.len;
        if sequences == 0 {
            seen(24);
            if pos != seq.len() {
                return corrupt(seq_at, "bytes after a block's empty sequences section");
            }
            if op + count > end {
                return Err(too_long());
            }
            copy_literals(buf, op, literals, 0, count);
            return Ok(op + count);
        }
        let Some(&modes) = seq.get(pos) else {
            return corrupt(seq_at, "the sequences' modes are missing");
        };
        if modes & 3 != 0 {
            return corrupt(seq_at + pos, "the sequences' reserved bits are set");
        }
        pos += 1;
        let t = &mut *self.tables;
        let mut table_bytes = |table_pos: &mut usize, code: Code, mode: u8| -> Result<()> {
            seen(10 + 4 * code as usize + mode as usize);
            let from = (*table_pos).min(seq.len());
            let n = match code {
                Code::Literals => {
                    t.ll.read(code, mode, &seq[from..], seq_at + from, &t.ll_default)
                }
                Code::Offsets => {
                    t.of.read(code, mode, &seq[from..], seq_at + from, &t.of_default)
                }
                Code::Matches => {
                    t.ml.read(code, mode, &seq[from..], seq_at + from, &t.ml_default)
                }
            }?;
            *table_pos += n;
            Ok(())
        };
        table_bytes(&mut pos, Code::Literals, modes >> 6)?;
        table_bytes(&mut pos, Code::Offsets, (modes >> 4) & 3)?;
        table_bytes(&mut pos, Code::Matches, (modes >> 2) & 3)?;
        let Some(mut bits) = seq.get(pos..).and_then(BackBits::new) else {
            return corrupt(seq_at + pos, "the sequences' bit stream has no end mark");
        };
        let t = &mut *self.tables;
        let (ll_t, ml_t, of_t) = (&t.ll.cells, &t.ml.cells, &t.of.cells);
        let mut ll_state = bits.read(t.ll.log) as usize;
        let mut of_state = bits.read(t.of.log) as usize;
        let mut ml_state = bits.read(t.ml.log) as usize;
        bits.refill();
        let [mut rep0, mut rep1, mut rep2] = t.rep;
        let mut lit = 0usize;
        for i in 0..sequences {
            let ll_c = ll_t[ll_state & 511];
            let ml_c = ml_t[ml_state & 511];
            let of_c = of_t[of_state & 255];
            let value = of_c.base as usize + bits.read(u32::from(of_c.extra)) as usize;
            let ml = ml_c.base as usize + bits.read(u32::from(ml_c.extra)) as usize;
            if u32::from(of_c.extra) + u32::from(ml_c.extra) + u32::from(ll_c.extra) >= 31 {
                bits.refill();
            }
            let ll = ll_c.base as usize + bits.read(u32::from(ll_c.extra)) as usize;
            let offset = if value > 3 {
                rep2 = rep1;
                rep1 = rep0;
                rep0 = value - 3;
                rep0
            } else {
                match value - 1 + usize::from(ll == 0) {
                    0 => rep0,
                    1 => {
                        std::mem::swap(&mut rep0, &mut rep1);
                        rep0
                    }
                    2 => {
                        let r = rep2;
                        rep2 = rep1;
                        rep1 = rep0;
                        rep0 = r;
                        r
                    }
                    _ => {
                        let r = rep0.wrapping_sub(1);
                        rep2 = rep1;
                        rep1 = rep0;
                        rep0 = r;
                        r
                    }
                }
            };
            if i + 1 < sequences {
                ll_state = usize::from(ll_c.next) + bits.read(u32::from(ll_c.bits)) as usize;
                ml_state = usize::from(ml_c.next) + bits.read(u32::from(ml_c.bits)) as usize;
                of_state = usize::from(of_c.next) + bits.read(u32::from(of_c.bits)) as usize;
                bits.refill();
            }
            if lit + ll > count || op + ll + ml > end {
                if lit + ll > count {
                    return corrupt(
                        seq_at,
                        format!("sequence {i} needs more than the {count} literals"),
                    );
                }
                return Err(too_long());
            }
            copy_literals(buf, op, literals, lit, ll);
            op += ll;
            lit += ll;
            if offset.wrapping_sub(1) >= op - frame_start {
                return corrupt(
                    seq_at,
                    format!(
                        "sequence {i} copies from {offset} bytes back, before the frame's start"
                    ),
                );
            }
            copy_match(buf, op, offset, ml);
            op += ml;
        }
        bits.refill();
        if bits.left() != 0 {
            return corrupt(seq_at, "the sequences' bit stream does not end with them");
        }
        t.rep = [rep0, rep1, rep2];
        let rest = count - lit;
        if op + rest > end {
            return Err(too_long());
        }
        copy_literals(buf, op, literals, lit, rest);
        Ok(op + rest)
    }
}

#[cfg(all(test, not(target_arch = "wasm32")))]
mod tests;
