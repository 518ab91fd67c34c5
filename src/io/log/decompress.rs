//! Chunk decompression (bz2, lz4 frame, zstd), pure Rust, bounded by the size the chunk states.

use std::borrow::Cow;
use std::io::Read;

use crate::error::{Error, Result};

/// The largest uncompressed chunk read (1 GiB): a larger stated size is refused.
pub(crate) const MAX_CHUNK: u64 = 1 << 30;

/// `data` decompressed with `kind` (`"none"`/`""`, `"bz2"`, `"lz4"`, `"zstd"`); it must give
/// exactly `size` bytes. Errors name the chunk's offset `at` in the file.
pub(crate) fn decompress<'a>(
    kind: &str,
    data: &'a [u8],
    size: u64,
    format: &'static str,
    at: u64,
) -> Result<Cow<'a, [u8]>> {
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
    let reader: Box<dyn Read + 'a> = match kind {
        "" | "none" => {
            if data.len() as u64 != size {
                return Err(bad(format!(
                    "an uncompressed chunk of {} bytes that says it has {size}",
                    data.len()
                )));
            }
            return Ok(Cow::Borrowed(data));
        }
        "bz2" => Box::new(bzip2::read::BzDecoder::new(data)),
        "lz4" => Box::new(lz4_flex::frame::FrameDecoder::new(data)),
        "zstd" => Box::new(
            ruzstd::decoding::StreamingDecoder::new(data)
                .map_err(|e| bad(format!("the zstd chunk does not start a zstd frame: {e}")))?,
        ),
        other => return Err(bad(format!("unknown chunk compression {other:?}"))),
    };
    // Reserve no more than the compressed bytes could plausibly give; grow past that as the
    // output comes.
    let reserve = size.min((data.len() as u64).saturating_mul(16).saturating_add(4096));
    let mut out = Vec::new();
    out.try_reserve(usize::try_from(reserve).unwrap_or(usize::MAX))
        .map_err(|_| bad(format!("no memory for a chunk of {size} bytes")))?;
    reader
        .take(size + 1)
        .read_to_end(&mut out)
        .map_err(|e| bad(format!("the {kind} chunk does not decompress: {e}")))?;
    if out.len() as u64 != size {
        return Err(bad(format!(
            "the {kind} chunk decompresses to {}{} bytes, but says it has {size}",
            out.len(),
            if out.len() as u64 > size { "+" } else { "" }
        )));
    }
    Ok(Cow::Owned(out))
}

/// What the front of a cut chunk decompresses to (best effort, at most `size` bytes): the
/// complete records in it can still be read.
pub(crate) fn decompress_partial(kind: &str, data: &[u8], size: u64) -> Vec<u8> {
    let size = size.min(MAX_CHUNK);
    let reader: Box<dyn Read + '_> = match kind {
        "" | "none" => return data[..data.len().min(size as usize)].to_vec(),
        "bz2" => Box::new(bzip2::read::BzDecoder::new(data)),
        "lz4" => Box::new(lz4_flex::frame::FrameDecoder::new(data)),
        "zstd" => match ruzstd::decoding::StreamingDecoder::new(data) {
            Ok(d) => Box::new(d),
            Err(_) => return Vec::new(),
        },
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
