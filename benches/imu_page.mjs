// The whole IMU at the ROS simulator's size (issue 19, point 7): a 6-axis CSV of 400 Hz ×
// 11 000 s (4.4 M rows, about 0.5 GB) from the page's file input to data-noise="done" (every
// axis's Allan deviation, fit, intervals and verdict; the config files ready), and on to
// data-state="done" (the paper's whole method on six axes), in headless Chromium. Beside it, in
// the same run, the script a user would otherwise write: pandas.read_csv, then allantools.oadev
// per axis on octave τ (which gives less: no fit, no intervals).
//   node benches/imu_page.mjs <python> [rows]      (needs www/pkg/: make build)
import { execFileSync } from 'node:child_process';
import { createWriteStream, mkdirSync, readFileSync, readdirSync, statSync, writeFileSync } from 'node:fs';
import { once } from 'node:events';
import { fileURLToPath } from 'node:url';
import { launch, openPage } from '../tools/browser.mjs';

const [python, rowsArg] = process.argv.slice(2);
const ROWS = Number(rowsArg ?? 4_400_000);
const RATE = 400;
const root = fileURLToPath(new URL('../www/', import.meta.url));
const dir = fileURLToPath(new URL('../target/bench/', import.meta.url));
mkdirSync(dir, { recursive: true });
const path = `${dir}imu-${ROWS}.csv`;

// The simulator's noise: gyro N 1.888e-4 rad/s/√Hz, K 2.557e-6 rad/s²/√Hz; accelerometer N
// 2.502e-3 m/s²/√Hz, K 6.972e-5 m/s³/√Hz (seeded; written once per size).
let exists = false;
try { exists = statSync(path).size > 0; } catch { /* written below */ }
if (!exists) {
  let s = 123456789;
  const u = () => (s = (s * 16807) % 2147483647) / 2147483647;
  const gauss = () => u() + u() + u() + u() + u() + u() + u() + u() + u() + u() + u() + u() - 6;
  const n = [1.888e-4, 1.888e-4, 1.888e-4, 2.502e-3, 2.502e-3, 2.502e-3].map((d) => d * Math.sqrt(RATE));
  const k = [2.557e-6, 2.557e-6, 2.557e-6, 6.972e-5, 6.972e-5, 6.972e-5].map((d) => d / Math.sqrt(RATE));
  const bias = [0.001, -0.002, 0.0005, 0.05, -0.03, 9.80665];
  const out = createWriteStream(path);
  out.write('timestamp [ns],gyro_x [rad/s],gyro_y [rad/s],gyro_z [rad/s],acc_x [m/s^2],acc_y [m/s^2],acc_z [m/s^2]\n');
  let lines = [];
  for (let i = 0; i < ROWS; i++) {
    const cells = [String(1_700_000_000_000_000_000n + BigInt(i) * 2_500_000n)];
    for (let a = 0; a < 6; a++) {
      bias[a] += k[a] * gauss();
      cells.push((bias[a] + n[a] * gauss()).toPrecision(9));
    }
    lines.push(cells.join(','));
    if (lines.length === 10_000) {
      if (!out.write(`${lines.join('\n')}\n`)) await once(out, 'drain');
      lines = [];
    }
  }
  out.write(lines.length ? `${lines.join('\n')}\n` : '');
  out.end();
  await once(out, 'finish');
}
const bytes = statSync(path).size;

/** Resident memory (bytes) of this process's descendants (the browser's processes), from /proc. */
function browserResident() {
  const parent = new Map();
  const resident = new Map();
  for (const pid of readdirSync('/proc').filter((d) => /^\d+$/.test(d))) {
    try {
      const stat = readFileSync(`/proc/${pid}/stat`, 'utf8');
      const fields = stat.slice(stat.lastIndexOf(')') + 2).split(' ');
      parent.set(pid, fields[1]);
      resident.set(pid, Number(fields[21]) * 4096);
    } catch { /* the process ended */ }
  }
  const ours = (pid) => {
    for (let p = pid, hops = 0; p && p !== '0' && hops < 64; p = parent.get(p), hops++) if (p === String(process.pid)) return true;
    return false;
  };
  let total = 0;
  for (const [pid, rss] of resident) if (pid !== String(process.pid) && ours(pid)) total += rss;
  return total;
}

// The page: file input to the noise models, then to the whole method. The workers are recorded
// (window.benchWorkers) so that each can be asked what it holds.
const { server, base, browser } = await launch(root);
const { page } = await openPage(browser, base, {
  viewport: { width: 1280, height: 900 },
  init: () => {
    window.benchWorkers = [];
    const Base = window.Worker;
    window.Worker = class extends Base {
      constructor(...args) {
        super(...args);
        window.benchWorkers.push(this);
      }
    };
  },
});
await page.waitForFunction(() => document.getElementById('status').textContent.startsWith('Ready'));
// Every worker started and warmed up before the baseline is taken.
await page.waitForFunction(() => window.benchWorkers.length >= Math.min(8, navigator.hardwareConcurrency || 1), null, { timeout: 60_000 });
await new Promise((resolve) => setTimeout(resolve, 2000));
const baseline = browserResident();
let peak = baseline;
const sampler = setInterval(() => { peak = Math.max(peak, browserResident()); }, 50);
await page.evaluate(() => {
  document.getElementById('file').addEventListener('change', () => { window.changedAt = performance.now(); }, { capture: true });
  new MutationObserver(() => {
    if (document.body.dataset.noise === 'done' && window.noiseAt == null) window.noiseAt = performance.now();
  }).observe(document.body, { attributes: true });
});
await page.setInputFiles('#file', path);
await page.waitForFunction(() => window.noiseAt != null || ['error'].includes(document.body.dataset.state) || document.body.dataset.needs,
  null, { timeout: 600_000, polling: 100 });
const noiseState = await page.evaluate(() => ({ needs: document.body.dataset.needs, error: document.getElementById('error').textContent }));
const peakAtNoise = peak;
// What each worker holds at data-noise="done": its wasm memory (its peak), the record's columns
// and the copies handed to it.
const held = await page.evaluate(() => Promise.all(window.benchWorkers.map((worker, k) => new Promise((resolve) => {
  const id = -1 - k;
  const listen = ({ data }) => {
    if (data?.id !== id) return;
    worker.removeEventListener('message', listen);
    resolve(data.ok ? data.result : { error: data.error });
  };
  worker.addEventListener('message', listen);
  worker.postMessage({ id, op: 'memory', args: {} });
}))));
if (noiseState.needs || noiseState.error) throw new Error(`the page did not reach the noise models: ${JSON.stringify(noiseState)}`);
await page.waitForFunction(() => ['done', 'error'].includes(document.body.dataset.state), null, { timeout: 1_800_000, polling: 500 });
const page6 = await page.evaluate(() => ({
  noise: (window.noiseAt - window.changedAt) / 1000,
  done: (performance.now() - window.changedAt) / 1000,
  state: document.body.dataset.state,
  error: document.getElementById('error').textContent,
  axes: Object.keys(window.gyrokit.reports ?? {}).length,
  workers: Math.min(8, navigator.hardwareConcurrency || 1),
}));
const kalibr = await page.evaluate(() => !document.getElementById('x-kalibr').disabled);
clearInterval(sampler);
const MB = (b) => `${(b / 1e6).toFixed(0)} MB`;
const columns = held.reduce((sum, w) => sum + (w.record ?? 0), 0);
const copies = held.reduce((sum, w) => sum + (w.held ?? 0), 0);
const memory = {
  baseline, peakAtNoise, peakAtDone: peak, columns, copies,
  wasm: held.map((w) => w.wasm),
};
await page.screenshot({ path: `${dir}imu-page.png`, fullPage: true });
await browser.close();
server.close();

// The Python script, in the same run.
const script = `
import sys, time
import pandas, allantools
t0 = time.perf_counter()
df = pandas.read_csv(sys.argv[1])
for c in df.columns[1:]:
    allantools.oadev(df[c].to_numpy(), rate=${RATE}, data_type='freq', taus='octave')
print(time.perf_counter() - t0, pandas.__version__, allantools.__version__)
`;
const [pySeconds, pandasVersion, allanVersion] = execFileSync(python, ['-c', script, path], { encoding: 'utf8', maxBuffer: 1 << 20 })
  .trim().split(/\s+/);
const py = Number(pySeconds);

const mb = (bytes / 1e6).toFixed(0);
const table = ['| workload | gyrokit (page, headless Chromium) | pandas + allantools | ratio | note |', '|---|---|---|---|---|',
  `| 6-axis CSV, ${(ROWS / 1e6).toFixed(1)} M rows (${mb} MB), file input to data-noise=done | ${page6.noise.toFixed(1)} s | `
  + `${py.toFixed(1)} s | ${(py / page6.noise).toFixed(1)}× | every axis's oadev, fit, intervals, verdict and the configs; `
  + `the script: read_csv + oadev per axis only (pandas ${pandasVersion}, allantools ${allanVersion}); ${page6.workers} workers |`,
  `| the same, to data-state=done (the paper's method on ${page6.axes} axes) | ${page6.done.toFixed(1)} s | — | — | state ${page6.state}${page6.error ? `: ${page6.error}` : ''}; Kalibr ready ${kalibr} |`,
  `| memory at data-noise=done: the browser's resident rise | ${MB(peakAtNoise - baseline)} | — | — | `
  + `the parsed columns ${MB(columns)}, the other workers' copies ${MB(copies)}, wasm memories ${memory.wasm.map(MB).join(' and ')} (their peaks) |`,
  `| the same, to data-state=done | ${MB(peak - baseline)} | — | — | ${((peak - baseline) / columns).toFixed(1)}× the parsed columns |`,
].join('\n');
console.log(table);
writeFileSync(`${dir}imu_page.json`, JSON.stringify({ rows: ROWS, bytes, page: page6, python: py, memory }));
