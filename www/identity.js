// A loaded file's identity, as a share link and a report record it: its name, its size in
// bytes and a SHA-256 of its content. A link carries the settings and this identity, never the
// data; opened with another file, the page compares the identities before it applies anything.

/** Files up to this size are hashed whole; larger ones by their first and last HASH_PART
 * bytes (with the size, which is compared too), so that a multi-gigabyte log is not read
 * twice. SubtleCrypto has no incremental digest, and a part keeps the memory bounded. */
export const HASH_WHOLE_LIMIT = 64 * 1024 * 1024;
export const HASH_PART = 32 * 1024 * 1024;

/** What was hashed, in words, by the `hashed` field of an identity. */
export const HASHED_TEXT = {
  whole: 'of the whole file',
  'head-tail': `of its first and last ${HASH_PART / (1024 * 1024)} MiB (the file is over ${HASH_WHOLE_LIMIT / (1024 * 1024)} MiB)`,
};

/** The identity of a File or Blob: { name, bytes, sha256 (hex), hashed ('whole' or
 * 'head-tail') }. */
export async function fileIdentity(file) {
  const whole = file.size <= HASH_WHOLE_LIMIT;
  const content = whole ? await file.arrayBuffer()
    : await new Blob([file.slice(0, HASH_PART), file.slice(file.size - HASH_PART)]).arrayBuffer();
  const digest = new Uint8Array(await crypto.subtle.digest('SHA-256', content));
  return {
    name: file.name ?? '',
    bytes: file.size,
    sha256: Array.from(digest, (b) => b.toString(16).padStart(2, '0')).join(''),
    hashed: whole ? 'whole' : 'head-tail',
  };
}

/** How a loaded file's identity differs from the one a link or report recorded: a list of
 * sentences, empty when every recorded part matches. A part the link does not record (an
 * older link has no hash) is not compared, and `unchecked` names it. */
export function compareIdentity(recorded, loaded) {
  const differences = [];
  const unchecked = [];
  if (typeof recorded?.name === 'string' && recorded.name !== loaded.name) {
    differences.push(`the name (“${recorded.name}” recorded, “${loaded.name}” loaded)`);
  }
  if (Number.isFinite(recorded?.bytes)) {
    if (recorded.bytes !== loaded.bytes) differences.push(`the size (${recorded.bytes} bytes recorded, ${loaded.bytes} loaded)`);
  } else unchecked.push('the size');
  if (typeof recorded?.sha256 === 'string') {
    if (loaded.sha256 == null) unchecked.push('the content (the loaded file could not be hashed)');
    else if (recorded.hashed !== loaded.hashed || recorded.sha256.toLowerCase() !== loaded.sha256) {
      differences.push(`the content (SHA-256 ${short(recorded.sha256)}… recorded, ${short(loaded.sha256)}… loaded)`);
    }
  } else unchecked.push('the content (no hash is recorded)');
  return { differences, unchecked };
}

/** The first 12 hex digits of a hash, as the page shows it. */
export function short(hash) {
  return String(hash).slice(0, 12);
}
