// What the e2e test files share: the served page and a browser for a file's tests, the
// screenshot folder, and the seeded records they upload. (Not a test file itself: node --test
// runs only the *.test.mjs files.)
import { after, before } from 'node:test';
import { mkdir } from 'node:fs/promises';
import { fileURLToPath } from 'node:url';
import { launch } from '../../tools/browser.mjs';

export const root = fileURLToPath(new URL('../../www/', import.meta.url));
export const shots = fileURLToPath(new URL('../../target/e2e/', import.meta.url));

/** Serves www/ and starts Debian's Chromium before the file's tests and stops both after them;
 * the returned object holds `base` (the page's URL) and `browser` once they run. */
export function servedPage() {
  const env = {};
  before(async () => {
    Object.assign(env, await launch(root));
    await mkdir(shots, { recursive: true });
  });
  after(async () => {
    await env.browser?.close();
    env.server?.close();
  });
  return env;
}

/** Seeded near-normal draws: the sum of 12 Park–Miller uniforms less 6 (mean 0, variance 1). */
export function seededNormal(seed) {
  let state = seed;
  return () => {
    let u = 0;
    for (let k = 0; k < 12; k++) {
      state = (state * 16807) % 2147483647;
      u += state / 2147483647;
    }
    return u - 6;
  };
}

/** A seeded 100 Hz gyro record in °/h whose first difference is an ARMA(1, 1)
 * (φ 0.5, θ −0.7), as CSV text with a time column: `rows` rows. */
export function armaRecordCsv(rows, seed = 987654321) {
  const normal = seededNormal(seed);
  const lines = ['t [s],gyro_z [deg/h]'];
  let x = 500;
  let e = 0;
  let d = 0;
  for (let i = 0; i < rows; i++) {
    const next = normal();
    d = 0.5 * d + next - 0.7 * e;
    e = next;
    x += d;
    lines.push(`${(i / 100).toFixed(2)},${x.toPrecision(10)}`);
  }
  return `${lines.join('\n')}\n`;
}
