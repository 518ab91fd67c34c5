// The page end to end: a 1e6-row CSV (about 20 MB) from the file input to data-state=done in
// headless Chromium, median of ROUNDS, with the longest main-thread task on the way. No peer:
// an absolute time (goal: under 3 s). Needs www/pkg/ (make build).
//   node benches/page.mjs
import { mkdirSync, writeFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { launch, openPage } from '../tools/browser.mjs';

const root = fileURLToPath(new URL('../www/', import.meta.url));
const dir = fileURLToPath(new URL('../target/bench/', import.meta.url));
const ROUNDS = Number(process.env.ROUNDS ?? 3);
mkdirSync(dir, { recursive: true });

// A seeded 1e6-row record: time at 100 Hz, a rate whose difference is ARMA(1, 1).
let state = 987654321;
const uniform = () => (state = (state * 16807) % 2147483647) / 2147483647;
const lines = ['t [s],gyro_z [deg/h]'];
let x = 500;
let e = 0;
let d = 0;
for (let i = 0; i < 1_000_000; i++) {
  const next = (uniform() + uniform() + uniform() + uniform() - 2) * 1.7;
  d = 0.5 * d + next - 0.7 * e;
  e = next;
  x += d;
  lines.push(`${(i / 100).toFixed(2)},${x.toPrecision(10)}`);
}
const csv = Buffer.from(`${lines.join('\n')}\n`);

const { server, base: url, browser } = await launch(root);
const times = [];
let longest = 0;
for (let r = 0; r < ROUNDS; r++) {
  const { page } = await openPage(browser, url);
  await page.waitForFunction(() => document.getElementById('status').textContent.startsWith('Ready'));
  await page.evaluate(() => document.getElementById('file').addEventListener('change', () => {
    window.changedAt = performance.now();
  }, { capture: true }));
  await page.setInputFiles('#file', { name: 'big.csv', mimeType: 'text/csv', buffer: csv });
  await page.waitForSelector('body[data-state="done"]', { timeout: 180_000 });
  const result = await page.evaluate(() => ({
    seconds: (performance.now() - window.changedAt) / 1000,
    longest: Math.max(0, ...window.longTasks.filter((t) => t.start >= window.changedAt).map((t) => t.duration)),
  }));
  times.push(result.seconds);
  longest = Math.max(longest, result.longest);
  await page.close();
}
await browser.close();
server.close();
times.sort((a, b) => a - b);
const median = times[Math.floor(times.length / 2)];
const table = ['| workload | gyrokit (page, headless Chromium) | note |', '|---|---|---|',
  `| page: 1e6-row CSV (${(csv.length / 1e6).toFixed(1)} MB), file input to done | ${median.toFixed(2)} s | `
  + `median of ${ROUNDS} (${times.map((t) => t.toFixed(2)).join(', ')}); longest main-thread task `
  + `${longest > 0 ? `${longest.toFixed(0)} ms` : 'none of 50 ms or more'} |`].join('\n');
console.log(table);
writeFileSync(`${dir}page.json`, JSON.stringify({ seconds: times, longestTaskMs: longest }));
