//! Chunk decompression (bz2, lz4 frame, zstd), pure Rust, bounded by the size the chunk states.
//!
//! A [`Decompressor`] keeps its output buffer and zstd decoder from chunk to chunk, so a log of
//! thousands of chunks allocates once. zstd is our own decoder ([`super::zstd`]), which writes
//! straight into the output buffer.

use std::io::Read;

use crate::error::{Error, Result};

/// The largest uncompressed chunk read (1 GiB): a larger stated size is refused.
pub(crate) const MAX_CHUNK: u64 = 1 << 30;

/// Reusable decompression state.
#[derive(Default)]
pub(crate) struct Decompressor {
    zstd: Option<super::zstd::Decoder>,
    /// The last chunk's bytes.
    pub out: Vec<u8>,
}

impl std::fmt::Debug for Decompressor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Decompressor({} bytes)", self.out.len())
    }
}

impl Decompressor {
    /// Decompresses `data` with `kind` (`"bz2"`, `"lz4"`, `"zstd"`; not `"none"`, which the
    /// caller reads in place) into [`out`](Self::out); it must give exactly `size` bytes. Errors
    /// name the chunk's offset `at`.
    pub(crate) fn run(
        &mut self,
        kind: &str,
        data: &[u8],
        size: u64,
        format: &'static str,
        at: u64,
    ) -> Result<()> {
        let bad = |message: String| Error::BadLog {
            format,
            offset: at,
            message,
        };
        if size > MAX_CHUNK {
            return Err(bad(format!(
                "a chunk of {size} bytes uncompressed; at most {MAX_CHUNK} are read"
            )));
        }
        // Reserve no more than the compressed bytes could plausibly give; past that the output
        // grows as it comes.
        let plausible = (data.len() as u64)
            .saturating_mul(64)
            .saturating_add(1 << 16);
        let reserve = size.min(plausible) as usize;
        if kind == "zstd" {
            // The buffer is not cleared: the decoder overwrites it (no zero-filling each chunk).
            let decoder = self.zstd.get_or_insert_with(Default::default);
            return match decoder.decode(data, &mut self.out, size as usize, reserve) {
                Ok(()) if self.out.len() as u64 == size => Ok(()),
                Ok(()) => Err(bad(format!(
                    "the zstd chunk decompresses to {} bytes, but says it has {size}",
                    self.out.len()
                ))),
                Err(super::zstd::Error::TooLong { .. }) => Err(bad(format!(
                    "the zstd chunk decompresses to {size}+ bytes, but says it has {size}"
                ))),
                Err(e) => Err(bad(format!("the zstd chunk does not decompress: {e}"))),
            };
        }
        self.out.clear();
        self.out
            .try_reserve(reserve)
            .map_err(|_| bad(format!("no memory for a chunk of {size} bytes")))?;
        let result = match kind {
            "bz2" => read_into(bzip2::read::BzDecoder::new(data), size, &mut self.out),
            "lz4" => read_into(
                lz4_flex::frame::FrameDecoder::new(data),
                size,
                &mut self.out,
            ),
            other => return Err(bad(format!("unknown chunk compression {other:?}"))),
        };
        result.map_err(|e| bad(format!("the {kind} chunk does not decompress: {e}")))?;
        if self.out.len() as u64 != size {
            return Err(bad(format!(
                "the {kind} chunk decompresses to {}{} bytes, but says it has {size}",
                self.out.len(),
                if self.out.len() as u64 > size {
                    "+"
                } else {
                    ""
                }
            )));
        }
        Ok(())
    }
}

fn read_into(reader: impl Read, size: u64, out: &mut Vec<u8>) -> std::result::Result<(), String> {
    reader
        .take(size + 1)
        .read_to_end(out)
        .map(|_| ())
        .map_err(|e| e.to_string())
}

/// What the front of a cut chunk decompresses to (best effort, at most `size` bytes): the
/// complete records in it can still be read.
pub(crate) fn decompress_partial(kind: &str, data: &[u8], size: u64) -> Vec<u8> {
    let size = size.min(MAX_CHUNK);
    let reader: Box<dyn Read + '_> = match kind {
        "" | "none" => return data[..data.len().min(size as usize)].to_vec(),
        "bz2" => Box::new(bzip2::read::BzDecoder::new(data)),
        "lz4" => Box::new(lz4_flex::frame::FrameDecoder::new(data)),
        "zstd" => {
            // The blocks before the cut; the error is the cut.
            let mut out = Vec::new();
            let reserve = data.len().saturating_mul(8);
            let _ = super::zstd::Decoder::default().decode(data, &mut out, size as usize, reserve);
            return out;
        }
        _ => return Vec::new(),
    };
    let mut out = Vec::new();
    let mut reader = reader.take(size);
    let mut piece = [0u8; 1 << 14];
    // Read piece by piece and keep what came before the cut.
    while let Ok(n) = reader.read(&mut piece) {
        if n == 0 {
            break;
        }
        out.extend_from_slice(&piece[..n]);
    }
    out
}

impl Decompressor {
    /// The uncompressed bytes of a chunk: `data` itself when it is not compressed, else its
    /// decompression (taken out of [`out`](Self::out): give it back with
    /// [`give_back`](Self::give_back)); for a `cut` chunk, what its front gives.
    ///
    /// # Errors
    /// As [`run`](Self::run); an uncompressed chunk whose length is not `size`.
    pub(crate) fn chunk<'a>(
        &mut self,
        kind: &str,
        data: &'a [u8],
        size: u64,
        cut: bool,
        format: &'static str,
        at: u64,
    ) -> Result<std::borrow::Cow<'a, [u8]>> {
        use std::borrow::Cow;
        if cut {
            return Ok(Cow::Owned(decompress_partial(kind, data, size)));
        }
        if matches!(kind, "" | "none") {
            if data.len() as u64 != size {
                return Err(Error::BadLog {
                    format,
                    offset: at,
                    message: format!(
                        "an uncompressed chunk of {} bytes that says it has {size}",
                        data.len()
                    ),
                });
            }
            return Ok(Cow::Borrowed(data));
        }
        self.run(kind, data, size, format, at)?;
        Ok(Cow::Owned(std::mem::take(&mut self.out)))
    }

    /// Takes back the buffer [`chunk`](Self::chunk) lent, to be reused.
    pub(crate) fn give_back(&mut self, bytes: std::borrow::Cow<'_, [u8]>) {
        if let std::borrow::Cow::Owned(v) = bytes {
            if v.capacity() > self.out.capacity() {
                self.out = v;
            }
        }
    }
}
