// The page cases of ../shared/reports/bad-input-2026-12-16.md that no other test of tests/e2e/
// replays (issue 16, points 5 and 6): P10–P13, P16–P19, P26, P28, P41, P45, P48–P52, P84–P86, P89.
// Each is replayed on the served page in headless Chromium as a new user meets it: the CSV the
// report describes is chosen in the file input, the share link it names is opened, or the form is
// used as it says. Each is judged by what a careful user needs: the right answer shown (the
// columns read right, the rate and unit stated, the numbers of the analysis equal to the file's),
// or a clear error that names what and the fix (never a raw JS or Rust message, never
// "unreachable"); and in every case the page is usable afterwards (the next action works: the
// asked-for rate and units entered and Analyse, or the demo record).
//
// A case found open is listed in `openToday` with its reason: its test then fails once the case
// passes (as in tests/report_cases.test.mjs), so that the map holds only what is really open.
//
// Heavy cases, run only with REPORT_HEAVY=1 (about 30 s more, and some 7 GB of memory at the
// peak): P26 in full (a 105 MB, 5e6-row CSV written to target/e2e/ and analysed through the page;
// without REPORT_HEAVY, `decimate` of 5e6 values, the cause of P26, is checked in the page), and
// P89 (`describe` of 2e8, 2.6e8 and 5.4e8 values in a worker of the page's origin). Needs www/pkg/
// (make build). Screenshots go to target/e2e/report-P*.png. 40–70 s on 2 cores without the
// heavy ones. Run: node --test tests/e2e/report_page_cases.test.mjs.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { createWriteStream } from 'node:fs';
import { rm } from 'node:fs/promises';
import { once } from 'node:events';
import { openPage } from '../../tools/browser.mjs';
import { seededNormal, servedPage, shots } from './harness.mjs';

const HEAVY = process.env.REPORT_HEAVY === '1';

/**
 * The cases that are known to fail today: P id → why (one line). Each one's test fails once the
 * case passes: then remove it.
 */
export const openToday = {};

const env = servedPage();
/** The pages a case opened: closed when it ends, also when it fails. */
const opened = new Set();

// ---- the page -------------------------------------------------------------------------------

/** Opens `url` (the page, or a share link) recording every change of <body data-state> in
 * `window.stateLog`, so that a test can wait for the end of the action it started. */
async function open(url = env.base) {
  const result = await openPage(env.browser, url, {
    origin: env.base,
    viewport: { width: 1200, height: 900 },
    init: () => {
      window.stateLog = [];
      new MutationObserver((records) => {
        for (const r of records) if (r.target === document.body) window.stateLog.push(document.body.dataset.state);
      }).observe(document, { subtree: true, attributes: true, attributeFilter: ['data-state'] });
    },
  });
  opened.add(result.page);
  return result;
}

/** What the user sees once the page stops working. */
function seen(page) {
  return page.evaluate(() => ({
    state: document.body.dataset.state,
    needs: document.body.dataset.needs ?? null,
    status: document.getElementById('status').textContent,
    error: document.getElementById('error').hidden ? '' : document.getElementById('error').textContent,
    warnings: [...document.querySelectorAll('#warnings li, #checks li')].map((li) => li.textContent),
    meta: document.getElementById('table-meta').textContent,
  }));
}

/** Runs `action` (a click, a file chosen) and waits until the page stops working: done, error, or
 * idle asking for something. A page still working after `timeout` ms is a hang. */
async function act(page, action, timeout = 60_000) {
  const mark = await page.evaluate(() => window.stateLog.length);
  await action();
  try {
    await page.waitForFunction((m) => window.stateLog.length > m && document.body.dataset.state !== 'working', mark, { timeout });
  } catch {
    const now = await seen(page);
    assert.fail(`hang: still working after ${timeout / 1000} s (${now.status})`);
  }
  return seen(page);
}

/** Waits for the end of the work the page started by itself (a share link's analysis). */
async function started(page, timeout = 60_000) {
  try {
    await page.waitForFunction(() => window.stateLog.length > 0 && document.body.dataset.state !== 'working', null, { timeout });
  } catch {
    assert.fail(`hang: still working after ${timeout / 1000} s (${(await seen(page)).status})`);
  }
  return seen(page);
}

const ready = (page) => page.waitForFunction(() => document.getElementById('status').textContent.startsWith('Ready'));

/** Chooses a file in the file input: `content` is its text, or a path on disk. */
const choose = (page, name, content) => act(page, () => page.setInputFiles('#file',
  typeof content === 'string' && content.startsWith('/') ? content : { name, mimeType: 'text/csv', buffer: Buffer.from(content) }), 120_000);

/** Messages a user cannot act on: a trap, a raw JS error, Rust or serde formatting. */
const RAW = /unreachable|RuntimeError|is not a function|Cannot read properties|undefined|invalid type|Some\(|\bNone\b|recursive use|\[object /;

/** A clean error: the error state, a message that names each of `patterns`, nothing raw. */
function assertCleanError(out, ...patterns) {
  assert.equal(out.state, 'error', `expected an error, the page is ${out.state}: ${out.status} ${out.error}`);
  assert.doesNotMatch(out.error, RAW, out.error);
  for (const p of patterns) assert.match(out.error, p, out.error);
}

/** The page answers the next action: the demo record is analysed to the end. */
async function demoWorks(page) {
  const out = await act(page, () => page.click('#demo'));
  assert.equal(out.state, 'done', `the demo after the case: ${out.status} ${out.error}`);
  assert.equal(await page.evaluate(() => window.gyrokit.report.raw.n), 100_000);
}

/** Enters what the page asked for (the rate; each axis's role and unit) and presses Analyse. */
async function answer(page, rate, axes) {
  await page.fill('#s-rate', String(rate));
  for (const [label, [role, unit]] of Object.entries(axes)) {
    const row = `.column-choice[data-column="${label}"]`;
    await page.selectOption(`${row} select.role`, role);
    await page.selectOption(`${row} select.unit`, unit);
  }
  return act(page, () => page.click('#run'));
}

/** The summary table shown: each column's name, count and mean. */
const table = (page) => page.evaluate(() => [...document.querySelectorAll('#summary tbody tr')].map((tr) => ({
  column: tr.dataset.column,
  n: Number(tr.querySelector('td[data-field="n"]')?.textContent),
  mean: Number(tr.querySelector('td[data-field="mean"]')?.dataset.value),
})));

const mean = (x) => x.reduce((s, v) => s + v, 0) / x.length;
const close = (a, b, tol = 1e-9) => Math.abs(a - b) <= tol * Math.max(1, Math.abs(b));

/** Prints what a case ended in (node --test shows it as a comment). */
const note = (id, out) => console.log(`${id}: ${out.state}${out.error ? ` — ${out.error}` : ''}`);

async function shot(page, id) {
  await page.screenshot({ path: `${shots}report-${id}.png`, fullPage: true });
}

/** One test per case: it must pass, unless `openToday` lists it, when it must fail. */
function pageCase(id, title, run, { heavy = false } = {}) {
  test(`${id}: ${title}`, { skip: heavy && !HEAVY ? 'heavy: REPORT_HEAVY=1 runs it' : false }, async () => {
    let failure = null;
    try {
      await run();
    } catch (error) {
      failure = error;
    } finally {
      for (const page of opened) await page.close({ runBeforeUnload: false }).catch(() => {});
      opened.clear();
    }
    if (Object.hasOwn(openToday, id)) {
      assert.ok(failure, `${id} passes now: remove it from openToday (${openToday[id]})`);
      console.log(`${id} still open (${openToday[id]}): ${String(failure.message).split('\n')[0]}`);
    } else if (failure) {
      throw failure;
    }
  });
}

// ---- records --------------------------------------------------------------------------------

/** n values of a seeded random walk plus white noise, around `level` (°/h-like). */
function walk(n, seed, level = 0) {
  const normal = seededNormal(seed);
  let w = level;
  return Array.from({ length: n }, () => (w += 0.05 * normal()) + normal());
}

/** No console error, no uncaught exception and no request to another origin. */
function noProblems(problems) {
  assert.deepEqual(problems.console, []);
  assert.deepEqual(problems.foreign, []);
}

// ---- bad CSV uploads --------------------------------------------------------------------------

pageCase('P10', 'logger output with tabs and runs of spaces is read as three columns', async () => {
  const { page, problems } = await open();
  await ready(page);
  const x = walk(3000, 10, -2500);
  const text = x.map((v, i) => `  ${i}\t${((i + 1) * 1e-5).toExponential(3)}   ${v.toFixed(4)}`).join('\n') + '\n';
  const out = await choose(page, 'logger.txt', text);
  // The file has no header: the page reads three columns and asks for the rate and the roles.
  assert.equal(out.state, 'idle', `${out.status} ${out.error}`);
  assert.equal(out.needs, 'input', out.status);
  const rows = await table(page);
  assert.deepEqual(rows.map((r) => r.column), ['col1', 'col2', 'col3']);
  assert.deepEqual(rows.map((r) => r.n), [3000, 3000, 3000]);
  assert.ok(close(rows[2].mean, mean(x.map((v) => Number(v.toFixed(4))))), `col3 mean ${rows[2].mean}`);
  const done = await answer(page, 100, { col3: ['gyro', 'deg/h'] });
  assert.equal(done.state, 'done', `${done.status} ${done.error}`);
  const report = await page.evaluate(() => window.gyrokit.report);
  assert.equal(report.raw.n, 3000);
  assert.ok(close(report.raw.mean, mean(x.map((v) => Number(v.toFixed(4))))), `analysed mean ${report.raw.mean}`);
  noProblems(problems);
  await page.close();
});

/** A CSV with a time column at 100 Hz and two gyro axes in °/h; line `bad` (1-based, the header
 * is line 1) holds "abc" in column 3. */
function crOnly(rows, bad) {
  const gx = walk(rows, 11, 100);
  const gy = walk(rows, 12, -40);
  const lines = gx.map((v, i) => `${(i / 100).toFixed(2)},${v.toFixed(4)},${i + 2 === bad ? 'abc' : gy[i].toFixed(4)}`);
  return { text: `t [s],gx [deg/h],gy [deg/h]\r${lines.join('\r')}\r`, gx };
}

pageCase('P11', 'CR-only line endings: the bad cell is named at its own line, and the fixed file reads', async () => {
  const { page, problems } = await open();
  await ready(page);
  const bad = crOnly(3000, 121);
  const out = await choose(page, 'cr.csv', bad.text);
  assertCleanError(out, /cr\.csv/, /line 121, column 3 \(gy \[deg\/h\]\)/, /"abc"/);
  await shot(page, 'P11');
  // The user fixes line 121 and chooses the file again: it is read and analysed.
  const good = crOnly(3000, -1);
  const done = await choose(page, 'cr.csv', good.text);
  assert.equal(done.state, 'done', `${done.status} ${done.error}`);
  assert.match(done.meta, /3000 rows · time column “t \[s\]” · sample rate 100 Hz/);
  const reports = await page.evaluate(() => Object.fromEntries(Object.entries(window.gyrokit.reports).map(([c, r]) => [c, r.raw])));
  assert.deepEqual(Object.keys(reports).sort(), ['gx [deg/h]', 'gy [deg/h]']);
  assert.ok(close(reports['gx [deg/h]'].mean, mean(good.gx.map((v) => Number(v.toFixed(4))))));
  noProblems(problems);
  await page.close();
});

pageCase('P12', 'one column whose header has spaces ("Gyro X [deg/h]") is read, its unit taken', async () => {
  const { page, problems } = await open();
  await ready(page);
  const x = walk(3000, 13, 1000).map((v) => Number(v.toFixed(4)));
  const out = await choose(page, 'one.csv', `Gyro X [deg/h]\n${x.join('\n')}\n`);
  assert.equal(out.state, 'idle', `${out.status} ${out.error}`);
  // No time column: the rate is asked for, nothing else.
  assert.equal(out.needs, 'input');
  assert.match(out.status, /tell the page the sample rate, then press Analyse/);
  const rows = await table(page);
  assert.deepEqual(rows.map((r) => [r.column, r.n]), [['Gyro X [deg/h]', 3000]]);
  assert.equal(await page.inputValue('.column-choice[data-column="Gyro X [deg/h]"] select.unit'), 'deg/h');
  const done = await answer(page, 100, {});
  assert.equal(done.state, 'done', `${done.status} ${done.error}`);
  const report = await page.evaluate(() => window.gyrokit.report);
  assert.equal(report.raw.n, 3000);
  assert.ok(close(report.raw.mean, mean(x)));
  assert.equal(report.settings.rateUnit, 'deg/h');
  noProblems(problems);
  await page.close();
});

pageCase('P13', 'a line of three spaces (line 1501) is skipped as a blank line', async () => {
  const { page, problems } = await open();
  await ready(page);
  const x = walk(3000, 14, 20).map((v) => Number(v.toFixed(4)));
  const lines = x.map(String);
  lines.splice(1499, 0, '   '); // line 1501: the header is line 1
  const out = await choose(page, 'blank.csv', `gx\n${lines.join('\n')}\n`);
  assert.equal(out.state, 'idle', `${out.status} ${out.error}`);
  assert.equal(out.needs, 'input');
  const rows = await table(page);
  assert.deepEqual(rows.map((r) => [r.column, r.n]), [['gx', 3000]]);
  assert.ok(close(rows[0].mean, mean(x)));
  // "gx" names no unit: the page asks for it, and for the rate.
  assert.match(out.status, /the sample rate and the unit of “gx”/);
  const done = await answer(page, 100, { gx: ['gyro', 'deg/h'] });
  assert.equal(done.state, 'done', `${done.status} ${done.error}`);
  assert.equal(await page.evaluate(() => window.gyrokit.report.raw.n), 3000);
  noProblems(problems);
  await page.close();
});

pageCase('P16', 'CR-only, blank-separated, 1e5 rows: 1e5 rows of 2 columns, not one row', async () => {
  const { page, problems } = await open();
  await ready(page);
  const n = 100_000;
  const x = walk(n, 16, 5).map((v) => Number(v.toFixed(4)));
  const out = await choose(page, 'cr-blank.txt', `${x.map((v, i) => `${(i / 100).toFixed(2)} ${v}`).join('\r')}\r`);
  assert.equal(out.state, 'idle', `${out.status} ${out.error}`);
  const rows = await table(page);
  assert.deepEqual(rows.map((r) => [r.column, r.n]), [['col1', n], ['col2', n]]);
  assert.ok(close(rows[1].mean, mean(x)));
  const done = await answer(page, 100, { col2: ['gyro', 'deg/h'] });
  assert.equal(done.state, 'done', `${done.status} ${done.error}`);
  assert.equal(await page.evaluate(() => window.gyrokit.report.raw.n), n);
  noProblems(problems);
  await page.close();
});

/** A headerless one-column file with decimal commas: `integer(i)` gives each row's integer part. */
function decimalComma(rows, integer, seed) {
  const normal = seededNormal(seed);
  return Array.from({ length: rows }, (_, i) => `${integer(i)},${String(Math.floor(5000 + 1500 * normal())).padStart(4, '0')}`).join('\n') + '\n';
}

for (const [id, title, integer] of [
  ['P17', 'decimal comma, constant integer part', () => 1],
  ['P18', 'decimal comma, varying integer part (never analysed as integers)', (i) => 9 + (i % 3) - 1],
]) {
  pageCase(id, `${title}: refused, naming decimal commas and the fix; the demo then works`, async () => {
    const { page, problems } = await open();
    await ready(page);
    const out = await choose(page, 'comma.csv', decimalComma(3000, integer, 17));
    note(id, out);
    // Read as two integer columns, the record would be analysed calmly: it must be refused (or
    // read as one column of decimals).
    if (out.state === 'error') {
      assertCleanError(out, /comma\.csv/, /decimal comma/, /with '\.'/, /press “Read it as two columns” below/);
      assert.doesNotMatch(out.error, /give delimiter/, 'the page has no delimiter option: it offers a button');
      // The button reads the file as the two columns it may be, and says nothing is decimal.
      const two = await act(page, () => page.click('#link-check button'));
      assert.equal(two.state, 'idle', `${two.status} ${two.error}`);
      assert.deepEqual((await table(page)).map((r) => r.column), ['col1', 'col2']);
    } else {
      const rows = await table(page);
      assert.deepEqual(rows.map((r) => r.column).length, 1, `read as ${rows.map((r) => r.column).join(', ')}`);
    }
    await shot(page, id);
    await demoWorks(page);
    noProblems(problems);
    await page.close();
  });
}

pageCase('P19', "EuRoC imu0 header '#timestamp [ns],w_RS_S_x …': its columns, ns stamps, 200 Hz", async () => {
  const { page, problems } = await open();
  await ready(page);
  const n = 2000;
  const normal = seededNormal(19);
  const t0 = 1403636579758555392n;
  const names = ['w_RS_S_x [rad s^-1]', 'w_RS_S_y [rad s^-1]', 'w_RS_S_z [rad s^-1]', 'a_RS_S_x [m s^-2]', 'a_RS_S_y [m s^-2]', 'a_RS_S_z [m s^-2]'];
  const level = [0.01, -0.02, 0.005, 0.1, -0.2, 9.81];
  const values = level.map((l, k) => Array.from({ length: n }, () => Number((l + (k < 3 ? 2.4e-3 : 0.03) * normal()).toFixed(7))));
  const lines = Array.from({ length: n }, (_, i) => [`${t0 + BigInt(i) * 5_000_000n}`, ...values.map((v) => v[i])].join(','));
  const out = await choose(page, 'data.csv', `#timestamp [ns],${names.join(',')}\n${lines.join('\n')}\n`);
  // Every unit is in the header and the rate in the stamps: the six axes are analysed at once.
  assert.equal(out.state, 'done', `${out.status} ${out.error}`);
  assert.match(out.meta, /EuRoC \/ ASL layout, 2000 rows · time column “timestamp \[ns\]” · sample rate 200 Hz/);
  assert.ok(out.warnings.some((w) => /comment line .* was taken as the header/.test(w)), out.warnings.join('\n'));
  const reports = await page.evaluate(() => Object.fromEntries(Object.entries(window.gyrokit.reports)
    .map(([c, r]) => [c, { n: r.raw.n, mean: r.raw.mean, rate: r.settings.rate, unit: r.settings.sensor === 'accel' ? r.settings.accelUnit : r.settings.rateUnit }])));
  assert.deepEqual(Object.keys(reports).sort(), [...names].sort());
  names.forEach((name, k) => {
    const r = reports[name];
    assert.equal(r.n, n, name);
    assert.equal(r.rate, 200, name);
    assert.equal(r.unit, k < 3 ? 'rad/s' : 'm/s^2', name);
    assert.ok(close(r.mean, mean(values[k])), `${name}: ${r.mean} vs ${mean(values[k])}`);
  });
  noProblems(problems);
  await page.close();
});

pageCase('P22', "a time column in milliseconds, 'time [ms]': 200 Hz, not 0.2 Hz", async () => {
  const { page, problems } = await open();
  await ready(page);
  const n = 3000;
  const normal = seededNormal(22);
  const values = Array.from({ length: n }, () => Number((0.5 + 0.02 * normal()).toFixed(6)));
  const lines = values.map((v, i) => `${(i * 5).toFixed(0)},${v}`);
  const out = await choose(page, 'ms.csv', `time [ms],gyro_x [deg/s]\n${lines.join('\n')}\n`);
  assert.equal(out.state, 'done', `${out.status} ${out.error}`);
  assert.match(out.meta, /time column “time \[ms\]” · sample rate 200 Hz/);
  const r = await page.evaluate(() => { const x = window.gyrokit.report; return { n: x.raw.n, rate: x.settings.rate, unit: x.settings.rateUnit }; });
  assert.deepEqual(r, { n, rate: 200, unit: 'deg/s' });
  noProblems(problems);
  await page.close();
});

// ---- a long record ----------------------------------------------------------------------------

pageCase('P26', 'decimate of 5e6 values in Chromium (the cause of P26: its run bounds wrapped)', async () => {
  const { page, problems } = await open();
  await ready(page);
  const r = await page.evaluate(async () => {
    const gk = await import('./pkg/gyrokit.js?p26');
    await gk.default({ module_or_path: './pkg/gyrokit_bg.wasm' });
    const n = 5e6;
    const x = new Float64Array(n);
    for (let i = 0; i < n; i++) x[i] = i % 1000 === 7 ? -1 : i / n;
    const d = gk.decimate(x, 900);
    const value = Array.from(d.value);
    return { columns: d.index.length, values: value.length, min: Math.min(...value), max: Math.max(...value), last: d.index.at(-1) };
  });
  // Min and max of each of 900 columns: the extremes of the whole series are kept.
  assert.ok(r.columns >= 900 && r.columns <= 1800, JSON.stringify(r));
  assert.equal(r.min, -1);
  assert.ok(r.max > 0.9999 && r.max < 1, JSON.stringify(r));
  assert.ok(r.last >= 5e6 - 5600 && r.last < 5e6, JSON.stringify(r));
  noProblems(problems);
  await page.close();
});

pageCase('P26', 'a valid 5e6-row CSV (105 MB, 100 Hz) is analysed to the end', async () => {
  const { page, problems } = await open();
  await ready(page);
  const n = 5_000_000;
  const path = `${shots}p26-5e6.csv`;
  const file = createWriteStream(path);
  const normal = seededNormal(26);
  let sum = 0;
  let w = 1000;
  file.write('time [s],Gyro X [deg/h]\n');
  for (let i = 0; i < n; i += 10_000) {
    const lines = [];
    for (let k = i; k < i + 10_000; k++) {
      w += 0.01 * normal();
      const v = Number((w + normal()).toFixed(4));
      sum += v;
      lines.push(`${(k / 100).toFixed(2)},${v}`);
    }
    if (!file.write(`${lines.join('\n')}\n`)) await once(file, 'drain');
  }
  file.end();
  await once(file, 'finish');
  const out = await choose(page, 'p26.csv', path).finally(() => rm(path, { force: true }));
  assert.equal(out.state, 'done', `${out.status} ${out.error}`);
  const report = await page.evaluate(() => ({ n: window.gyrokit.report.raw.n, mean: window.gyrokit.report.raw.mean, rate: window.gyrokit.report.settings.rate }));
  assert.equal(report.n, n);
  assert.equal(report.rate, 100);
  assert.ok(close(report.mean, sum / n, 1e-9), `${report.mean} vs ${sum / n}`);
  noProblems(problems);
  await page.close();
}, { heavy: true });

// ---- the form ---------------------------------------------------------------------------------

pageCase('P28', "long-AR order 1, the MLE, and \"The paper's ARMA(3, 1)\": the fit (or a clean refusal); cleared, the same fit", async () => {
  const { page, problems } = await open();
  await ready(page);
  assert.equal((await act(page, () => page.click('#demo'))).state, 'done');
  assert.equal(await page.inputValue('#s-method'), 'mle');
  await page.fill('#s-longar', '1');
  const out = await act(page, () => page.click('#paper-order'));
  note('P28', out);
  if (out.state === 'error') {
    assertCleanError(out, /longArOrder/, /\b1\b/, /\b3\b/);
    await shot(page, 'P28');
  }
  const first = out.state === 'done' ? await page.evaluate(() => window.gyrokit.report.fit) : null;
  if (first) assertPaperModel(first);
  await page.fill('#s-longar', '');
  const again = await act(page, () => page.click('#run'));
  assert.equal(again.state, 'done', `${again.status} ${again.error}`);
  const fit = await page.evaluate(() => window.gyrokit.report.fit);
  assertPaperModel(fit);
  // The MLE from other start values reaches the same maximum.
  if (first) [...first.ar, ...first.ma].forEach((v, i) => assert.ok(Math.abs(v - [...fit.ar, ...fit.ma][i]) < 1e-3, `${first.ar} ${first.ma} vs ${fit.ar} ${fit.ma}`));
  noProblems(problems);
  await page.close();
});

/** An ARMA(3, 1) fit of the demo record near the model it is simulated from (eq. 4 of the paper:
 * φ = (−0.5671, −0.2613, −0.0697), θ₁ = −0.9963; 1e5 samples give it to about 0.02). */
function assertPaperModel(fit) {
  assert.deepEqual([fit.p, fit.q], [3, 1]);
  [...fit.ar, ...fit.ma].forEach((v, i) => assert.ok(Math.abs(v - [-0.5671, -0.2613, -0.0697, -0.9963][i]) < 0.05, `ARMA(3, 1): ${fit.ar} ${fit.ma}`));
}

// ---- share links ------------------------------------------------------------------------------

/** A share link of the demo record with `settings` added. */
const demoLink = (settings, seed = 1) =>
  `${env.base}#${encodeURIComponent(JSON.stringify({ source: { kind: 'demo', seed, n: 100000, rate: 100 }, ...settings }))}`;

for (const columns of ['notarray', 5]) {
  pageCase('P41', `a link with columns = ${JSON.stringify(columns)} is ignored for the axis choice; the demo record is analysed`, async () => {
    const { page, problems } = await open(demoLink({ columns }));
    const out = await started(page);
    note('P41', out);
    // The demo has one axis: a malformed `columns` chooses nothing, so the record's axis is analysed.
    if (out.state === 'error') assertCleanError(out, /columns/);
    else {
      assert.equal(out.state, 'done', `${out.status} ${out.error}`);
      assert.equal(await page.evaluate(() => window.gyrokit.report.raw.n), 100_000);
    }
    noProblems(problems);
    await page.close();
  });
}

pageCase('P45', 'a link with rate "fast": the page says the link\'s rate is not a number and asks; the demo then works', async () => {
  const { page, problems } = await open(demoLink({ rate: 'fast' }));
  const out = await started(page);
  await shot(page, 'P45');
  if (out.state === 'error') {
    assertCleanError(out, /rate/, /fast/);
  } else {
    // Asked for the rate: the form must not claim a rate from the link that it does not hold.
    assert.equal(out.state, 'idle', `${out.status} ${out.error}`);
    assert.match(out.status, /tell the page the sample rate/);
    const evidence = await page.textContent('#rate-evidence');
    assert.doesNotMatch(evidence, RAW, evidence);
    assert.doesNotMatch(evidence, /NaN|fast Hz|\(\s*Hz\)/, `the rate field is empty, yet: ${evidence}`);
    assert.match(evidence, /“fast”, is not a number/, `the link's value is named: ${evidence}`);
    assert.equal(await page.inputValue('#s-rate'), '');
  }
  await demoWorks(page);
  noProblems(problems);
  await page.close();
});

pageCase('P48', 'a link with p 3, q 1, longArOrder 1: the ARMA(3, 1) fit (or a clean refusal); the demo then works', async () => {
  const { page, problems } = await open(demoLink({ p: 3, q: 1, longArOrder: 1 }));
  const out = await started(page);
  note('P48', out);
  if (out.state === 'error') assertCleanError(out, /longArOrder/, /\b1\b/);
  else {
    assert.equal(out.state, 'done', `${out.status} ${out.error}`);
    assertPaperModel(await page.evaluate(() => window.gyrokit.report.fit));
  }
  await demoWorks(page);
  noProblems(problems);
  await page.close();
});

pageCase('P49', 'a link with rate 1e-300: stopped by the rate check; Analyse anyway gives no trap and no NaN', async () => {
  const { page, problems } = await open(demoLink({ rate: 1e-300 }));
  const out = await started(page);
  // The page checks the rate before it starts: a blocking warning names it and the range.
  assert.equal(out.state, 'idle', `${out.status} ${out.error}`);
  assert.equal(out.needs, 'confirm');
  assert.ok(out.warnings.some((w) => /sample rate 1\.00e-300 Hz is outside 1 Hz/.test(w)), out.warnings.join('\n'));
  await shot(page, 'P49');
  // Pressed anyway: the core refuses it (the noise model's SVD trapped in the report) or answers.
  const forced = await act(page, () => page.click('#run'));
  note('P49 (Analyse anyway)', forced);
  if (forced.state === 'error') assertCleanError(forced, /rate/);
  else {
    // Analysed at the rate the user confirmed: no NaN or ∞ shown, and the warning stays.
    assert.equal(forced.state, 'done', forced.status);
    assert.ok(forced.warnings.some((w) => /sample rate 1\.00e-300 Hz is outside/.test(w)));
    const shown = await page.evaluate(() => document.body.innerText);
    assert.doesNotMatch(shown, /NaN|Infinity|∞/);
  }
  await demoWorks(page);
  noProblems(problems);
  await page.close();
});

for (const [id, rFraction] of [['P50', 0], ['P51', -5]]) {
  pageCase(id, `a link with rFraction ${rFraction}: refused, naming rFraction, not "done" with every filter failed`, async () => {
    const { page, problems } = await open(demoLink({ rFraction }));
    const out = await started(page);
    note(id, out);
    assertCleanError(out, /rFraction/, new RegExp(`${rFraction}\\b`));
    await shot(page, id);
    await demoWorks(page);
    assert.equal(await page.inputValue('#s-rfrac'), '0.1');
    noProblems(problems);
    await page.close();
  });
}

pageCase('P52', 'a link with p 20, q 10: refused at once, naming the bound; the demo then works', async () => {
  const { page, problems } = await open(demoLink({ p: 20, q: 10 }));
  let out;
  try {
    out = await started(page, 20_000);
  } catch (error) {
    // Hung: Cancel must recover (it did in the report), and the case stays open.
    await act(page, () => page.click('#cancel'));
    throw error;
  }
  note('P52', out);
  assertCleanError(out, /\b(p|q)\b/, /20|10/);
  await shot(page, 'P52');
  await demoWorks(page);
  noProblems(problems);
  await page.close();
});

// ---- charts with an overflowing range, in Chromium ----------------------------------------------

const CHARTS = {
  P84: ['plotLines y = ±1.7e308', 'plotLines', [[{ name: 'a', x: [0, 1, 2], y: [-1.7e308, 1.7e308, 0] }], {}]],
  P85: ['plotLines x from 0 to 1.7e308', 'plotLines', [[{ name: 'a', x: [0, 1.7e308], y: [1, 2] }], {}]],
  P86: ['plotCorrelogram with ±1.7e308', 'plotCorrelogram', [[1, 1.7e308, -1.7e308], [0.1, 0.1, 0.1], {}]],
};

for (const [id, [title, fn, args]] of Object.entries(CHARTS)) {
  pageCase(id, `${title}: returns within seconds (an SVG or a clean error), and the next chart is drawn`, async () => {
    const { page, problems } = await open();
    await ready(page);
    const call = page.evaluate(async ({ fn, args }) => {
      const gk = await import(`./pkg/gyrokit.js?${fn}-${Math.random()}`);
      await gk.default({ module_or_path: './pkg/gyrokit_bg.wasm' });
      const t = performance.now();
      let result;
      try {
        const svg = gk[fn](...args);
        result = { svg: typeof svg === 'string' && svg.startsWith('<svg'), nan: /NaN|Infinity/.test(svg) };
      } catch (error) {
        result = { error: String(error?.message ?? error), trap: error instanceof WebAssembly.RuntimeError };
      }
      // The same instance draws an ordinary chart next.
      const next = gk.plotLines([{ name: 'b', x: [0, 1, 2], y: [1, 3, 2] }], {});
      return { ...result, ms: performance.now() - t, next: next.startsWith('<svg') };
    }, { fn, args });
    let timer;
    const r = await Promise.race([call, new Promise((resolve) => { timer = setTimeout(() => resolve(null), 15_000); })]);
    clearTimeout(timer);
    if (r == null) {
      await page.close({ runBeforeUnload: false }).catch(() => {});
      assert.fail(`hang: ${fn} did not return in 15 s`);
    }
    console.log(`${id}: ${JSON.stringify(r)}`);
    if (r.error != null) {
      assert.equal(r.trap, false, r.error);
      assert.doesNotMatch(r.error, RAW, r.error);
    } else {
      assert.ok(r.svg, JSON.stringify(r));
      assert.equal(r.nan, false, 'the SVG holds NaN or Infinity');
    }
    assert.ok(r.next, 'the next chart');
    assert.ok(r.ms < 5000, `${r.ms} ms`);
    noProblems(problems);
    await page.close();
  });
}

// ---- the worker's memory ----------------------------------------------------------------------

pageCase('P89', 'describe in a worker: 2e8 and 2.6e8 values work; 5.4e8 (over wasm32\'s 4 GB) is an Error naming the size, not a trap', async () => {
  const { page, problems } = await open();
  await ready(page);
  // A worker of the page's origin (the CSP allows only those), served by the test.
  await page.context().route('**/__p89-worker.js', (route) => route.fulfill({
    contentType: 'text/javascript',
    body: `import init, { describe } from './pkg/gyrokit.js';
      init().then(() => postMessage('ready'));
      onmessage = ({ data: n }) => {
        let reply;
        let x;
        try { x = n === 3 ? [1, 2, 3] : new Float64Array(n); }
        catch (e) { postMessage({ jsAllocation: String(e?.message ?? e) }); return; }
        try { reply = { n: describe(x).n }; }
        catch (e) { reply = { error: String(e?.message ?? e), trap: e instanceof WebAssembly.RuntimeError }; }
        postMessage(reply);
      };`,
  }));
  const replies = await page.evaluate(async () => {
    const worker = new Worker('./__p89-worker.js', { type: 'module' });
    const next = () => new Promise((resolve) => { worker.onmessage = ({ data }) => resolve(data); });
    await next();
    const out = [];
    for (const n of [2e8, 2.6e8, 5.4e8, 3]) {
      worker.postMessage(n);
      out.push(await next());
    }
    worker.terminate();
    return out;
  });
  const [big, bigger, beyond, small] = replies;
  console.log(`P89: describe in a worker: 2e8 ${JSON.stringify(big)}, 2.6e8 ${JSON.stringify(bigger)}, 5.4e8 ${JSON.stringify(beyond)}`);
  assert.equal(big.n, 2e8, JSON.stringify(big));
  // 2.6e8 (2.1 GB) trapped in the report; the right answer or a clean error naming the size now.
  // 5.4e8 (4.3 GB) cannot fit in wasm32's 4 GB: a clean error naming the size.
  for (const [n, r] of [[2.6e8, bigger], [5.4e8, beyond]]) {
    if (r.jsAllocation != null) continue; // the test's own array could not be allocated
    if (r.error != null) {
      assert.equal(r.trap, false, r.error);
      assert.doesNotMatch(r.error, RAW, r.error);
      assert.match(r.error, new RegExp(`${n}|${n.toExponential().replace('+', '\\+')}|memory|too (large|long)`, 'i'), r.error);
    } else {
      assert.equal(r.n, n, JSON.stringify(r));
      assert.ok(n < 5e8, `${n} values cannot fit in wasm32 memory: ${JSON.stringify(r)}`);
    }
  }
  assert.equal(beyond.jsAllocation, undefined, `the 5.4e8 case was not run: ${beyond.jsAllocation}`);
  // The instance still answers.
  assert.equal(small.n, 3, JSON.stringify(small));
  await demoWorks(page);
  noProblems(problems);
  await page.close();
}, { heavy: true });
