//! A little-endian reader over a byte slice that knows its offset in the file: every read is
//! bounds-checked and a short read names the offset, so no input can index out of range.

use crate::error::Error;

/// Reads fields from `data`, which starts at byte `base` of the file.
#[derive(Debug, Clone)]
pub(crate) struct Cursor<'a> {
    data: &'a [u8],
    pos: usize,
    base: u64,
    format: &'static str,
}

impl<'a> Cursor<'a> {
    /// A cursor over `data`, found at byte `base` of a file of this format.
    pub(crate) fn new(data: &'a [u8], base: u64, format: &'static str) -> Self {
        Cursor {
            data,
            pos: 0,
            base,
            format,
        }
    }

    /// The file offset of the next byte.
    pub(crate) fn offset(&self) -> u64 {
        self.base + self.pos as u64
    }

    /// Bytes left.
    pub(crate) fn remaining(&self) -> usize {
        self.data.len() - self.pos
    }

    /// An error at the cursor's offset.
    pub(crate) fn error(&self, message: impl Into<String>) -> Error {
        Error::BadLog {
            format: self.format,
            offset: self.offset(),
            message: message.into(),
        }
    }

    /// The next `n` bytes (`n` from the file: checked against what is there).
    pub(crate) fn take(&mut self, n: u64, what: &str) -> Result<&'a [u8], Error> {
        let left = self.remaining();
        match usize::try_from(n) {
            Ok(n) if n <= left => {
                let out = &self.data[self.pos..self.pos + n];
                self.pos += n;
                Ok(out)
            }
            _ => Err(self.error(format!(
                "{what} needs {n} bytes, only {left} are left in its record"
            ))),
        }
    }

    /// Skips `n` bytes.
    pub(crate) fn skip(&mut self, n: u64, what: &str) -> Result<(), Error> {
        self.take(n, what).map(|_| ())
    }

    /// What is left, consumed.
    pub(crate) fn rest(&mut self) -> &'a [u8] {
        let out = &self.data[self.pos..];
        self.pos = self.data.len();
        out
    }

    fn array<const N: usize>(&mut self, what: &str) -> Result<[u8; N], Error> {
        let bytes = self.take(N as u64, what)?;
        let mut out = [0u8; N];
        out.copy_from_slice(bytes);
        Ok(out)
    }

    /// A little-endian `u16`.
    pub(crate) fn u16(&mut self, what: &str) -> Result<u16, Error> {
        Ok(u16::from_le_bytes(self.array(what)?))
    }

    /// A little-endian `u32`.
    pub(crate) fn u32(&mut self, what: &str) -> Result<u32, Error> {
        Ok(u32::from_le_bytes(self.array(what)?))
    }

    /// A little-endian `u64`.
    pub(crate) fn u64(&mut self, what: &str) -> Result<u64, Error> {
        Ok(u64::from_le_bytes(self.array(what)?))
    }

    /// A string prefixed by its `u32` length (MCAP), as UTF-8.
    pub(crate) fn string(&mut self, what: &str) -> Result<&'a str, Error> {
        let at = self.offset();
        let n = self.u32(what)?;
        let bytes = self.take(u64::from(n), what)?;
        std::str::from_utf8(bytes).map_err(|_| Error::BadLog {
            format: self.format,
            offset: at,
            message: format!("{what} is not UTF-8 text"),
        })
    }
}

/// Reads a little-endian `u32` at `at` of `data`, if it is there.
pub(crate) fn le_u32(data: &[u8], at: usize) -> Option<u32> {
    let bytes = data.get(at..at.checked_add(4)?)?;
    Some(u32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]))
}

/// Reads a little-endian `u64` at `at` of `data`, if it is there.
pub(crate) fn le_u64(data: &[u8], at: usize) -> Option<u64> {
    let bytes = data.get(at..at.checked_add(8)?)?;
    let mut out = [0u8; 8];
    out.copy_from_slice(bytes);
    Some(u64::from_le_bytes(out))
}
