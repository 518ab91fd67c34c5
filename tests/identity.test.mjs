// The file identity a share link and a report record (www/identity.js): the SHA-256 against
// node's own, the head-and-tail hash of a file over the limit, and the comparison's sentences.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { createHash } from 'node:crypto';
import { HASH_PART, HASH_WHOLE_LIMIT, compareIdentity, fileIdentity } from '../www/identity.js';

const sha = (...parts) => {
  const h = createHash('sha256');
  for (const p of parts) h.update(p);
  return h.digest('hex');
};

test('a file up to the limit is hashed whole, as sha256sum would', async () => {
  const text = 't,g\n0,1\n0.01,2\n';
  const id = await fileIdentity(new File([text], 'a.csv'));
  assert.deepEqual(id, { name: 'a.csv', bytes: text.length, sha256: sha(text), hashed: 'whole' });
});

test('a larger file is hashed by its first and last parts, and its size is kept', async () => {
  const bytes = new Uint8Array(HASH_WHOLE_LIMIT + 1000);
  for (let i = 0; i < bytes.length; i += 4096) bytes[i] = (i / 4096) % 251;
  const id = await fileIdentity(new File([bytes], 'big.bag'));
  assert.equal(id.hashed, 'head-tail');
  assert.equal(id.bytes, bytes.length);
  assert.equal(id.sha256, sha(bytes.subarray(0, HASH_PART), bytes.subarray(bytes.length - HASH_PART)));
});

test('the comparison names each part that differs, and what it could not check', () => {
  const recorded = { name: 'a.csv', bytes: 10, sha256: 'ab'.repeat(32), hashed: 'whole' };
  assert.deepEqual(compareIdentity(recorded, { ...recorded }), { differences: [], unchecked: [] });
  const other = compareIdentity(recorded, { name: 'a.csv', bytes: 10, sha256: 'cd'.repeat(32), hashed: 'whole' });
  assert.deepEqual(other.differences, ['the content (SHA-256 abababababab… recorded, cdcdcdcdcdcd… loaded)']);
  const renamed = compareIdentity(recorded, { ...recorded, name: 'b.csv', bytes: 11 });
  assert.equal(renamed.differences.length, 2);
  assert.match(renamed.differences[0], /the name \(“a\.csv” recorded, “b\.csv” loaded\)/);
  // An older link records no hash: the content is said to be unchecked, never taken as equal.
  const old = compareIdentity({ name: 'a.csv', bytes: 10 }, recorded);
  assert.deepEqual(old, { differences: [], unchecked: ['the content (no hash is recorded)'] });
});
