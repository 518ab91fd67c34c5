// Reading on the page (issue 20, point 5, as a user meets it): each file dropped on the page's
// file input in headless Chromium, timed from the input's change to the first worker's reply
// to its `load` (the file read by File.slice and made a table, with each column's statistics),
// in MB/s of the file. A ROS bag or MCAP is read by both workers side by side (each a share of
// its chunks); said in the row, with each worker's wasm memory after the load. The CSVs give
// the reader's MB/s on the page to compare with. Fresh page per file, best of `ROUNDS`.
//   node benches/logs_page.mjs <file>…      (needs www/pkg/: make build)
import { statSync } from 'node:fs';
import { basename } from 'node:path';
import { fileURLToPath } from 'node:url';
import { launch, openPage } from '../tools/browser.mjs';

const ROUNDS = 2;
const files = process.argv.slice(2);
const root = fileURLToPath(new URL('../www/', import.meta.url));
const { server, base, browser } = await launch(root);

/** The page's workers, their requests seen: op, worker, sent and answered (ms). */
function instrument() {
  window.requests = [];
  const W = window.Worker;
  let count = 0;
  window.Worker = class extends W {
    constructor(...a) {
      super(...a);
      const me = count++;
      const open = new Map();
      const post = this.postMessage.bind(this);
      this.postMessage = (msg, ...rest) => {
        if (msg?.op) open.set(msg.id, { worker: me, op: msg.op, sent: performance.now() });
        return post(msg, ...rest);
      };
      this.addEventListener('message', ({ data }) => {
        const r = open.get(data?.id);
        if (!r || data.progress) return;
        r.answered = performance.now();
        r.ok = data.ok;
        r.result = r.op === 'memory' ? data.result : undefined;
        window.requests.push(r);
        open.delete(data.id);
      });
      window.workers = [...(window.workers ?? []), this];
    }
  };
}

async function once(path) {
  const { page } = await openPage(browser, base, { viewport: { width: 1280, height: 900 }, init: instrument });
  await page.waitForFunction(() => document.getElementById('status').textContent.startsWith('Ready'));
  await page.evaluate(() => {
    document.getElementById('file').addEventListener('change', () => { window.changedAt = performance.now(); }, { capture: true });
  });
  await page.setInputFiles('#file', path);
  await page.waitForFunction(() => window.requests.some((r) => r.op === 'load'), null, { timeout: 600_000, polling: 50 });
  const out = await page.evaluate(() => {
    const load = window.requests.find((r) => r.op === 'load');
    return {
      seconds: (load.answered - window.changedAt) / 1000,
      ok: load.ok,
      split: window.requests.some((r) => r.op === 'readShare'),
    };
  });
  // Each worker's wasm memory once the file is read (it only grows: its peak).
  out.memory = await page.evaluate(() => Promise.all(window.workers.map((w) => new Promise((resolve) => {
    const id = 1e9 + Math.random();
    const listen = ({ data }) => { if (data?.id === id) { w.removeEventListener('message', listen); resolve(data.result?.wasm ?? null); } };
    w.addEventListener('message', listen);
    w.postMessage({ id, op: 'memory', args: {} });
  }))));
  await page.close();
  return out;
}

const rows = [];
for (const path of files) {
  let best = null;
  for (let r = 0; r < ROUNDS; r++) {
    const run = await once(path);
    if (!run.ok) throw new Error(`${path}: the page could not read it`);
    if (!best || run.seconds < best.seconds) best = run;
  }
  const size = statSync(path).size;
  rows.push({ file: basename(path), size, ...best, mbps: size / 1e6 / best.seconds });
}
await browser.close();
server.close();

const csv = rows.filter((r) => r.file.endsWith('.csv'));
const lines = ['| file read on the page (Chromium, 2 workers) | size | to the table | MB/s | against the CSV reader on the page | note |', '|---|---|---|---|---|---|'];
for (const r of rows) {
  const against = r.file.endsWith('.csv') || csv.length === 0 ? '—' : csv.map((c) => `${(r.mbps / c.mbps).toFixed(2)}× (${c.file})`).join(', ');
  const memory = r.memory.map((m) => (m == null ? '?' : `${(m / 2 ** 20).toFixed(0)} MiB`)).join(' + ');
  lines.push(`| ${r.file} | ${(r.size / 1e6).toFixed(0)} MB | ${r.seconds.toFixed(2)} s | ${r.mbps.toFixed(0)} | ${against} | `
    + `${r.split ? 'read by both workers, each a share of the chunks' : 'one worker'}; wasm memory after: ${memory}; best of ${ROUNDS} |`);
}
console.log(lines.join('\n'));
