// The page survives bad input and keeps its view consistent (issue 16, the page's part; the
// P-cases of ../shared/reports/bad-input-2026-12-16.md): duplicate column names (P23), a failed
// report import (P58–P62, P64), the CSV export after opening a report (P75), a CSV whose analysis
// fails (P14, P15), Analyse clicked twice (P78), a tampered link (P37, P44, P46), 1e5 columns (P24).
// Needs www/pkg/ (make build).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { openPage } from '../../tools/browser.mjs';
import { servedPage } from './harness.mjs';


const env = servedPage();

const open = (url) => openPage(env.browser, url, { origin: env.base, viewport: { width: 1200, height: 900 } });
const ready = (page) => page.waitForFunction(() => document.getElementById('status').textContent.startsWith('Ready'));
const settled = (page, timeout = 120_000) =>
  page.waitForFunction(() => ['done', 'error', 'idle'].includes(document.body.dataset.state) || document.body.dataset.needs, null, { timeout });
const upload = (page, name, text) => page.setInputFiles('#file', { name, mimeType: 'text/csv', buffer: Buffer.from(text) });

/** A CSV with a time column at `rate` Hz and gyro columns in °/h, so that the page needs to ask
 * nothing: `columns` maps each name to its values. */
function record(columns, rate = 10) {
  const names = Object.keys(columns);
  const n = columns[names[0]].length;
  const lines = Array.from({ length: n }, (_, i) => [(i / rate).toFixed(3), ...names.map((c) => columns[c][i])].join(','));
  return `t [s],${names.map((c) => `${c} [deg/h]`).join(',')}\n${lines.join('\n')}\n`;
}

/** A seeded random walk plus noise, n values. */
function walk(n, seed) {
  let s = seed;
  const u = () => ((s = (s * 16807) % 2147483647) / 2147483647);
  let w = 0;
  return Array.from({ length: n }, () => (w += u() - 0.5) + (u() - 0.5));
}

test('duplicate column names: each column is analysed, not the first twice (P23)', async () => {
  const { page, problems } = await open(env.base);
  await ready(page);
  const a = walk(3000, 3);
  const b = walk(3000, 11).map((v) => v * 10 + 500);
  const lines = a.map((v, i) => `${(i / 10).toFixed(1)},${v},${b[i]}`);
  await upload(page, 'dup.csv', `t [s],gx [deg/h],gx [deg/h]\n${lines.join('\n')}\n`);
  // Both are gyro columns, so both are analysed without asking.
  await page.waitForFunction(() => document.body.dataset.state === 'done' && Object.keys(window.gyrokit.reports).length === 2,
    null, { timeout: 120_000 });
  const means = await page.evaluate(() => Object.fromEntries(Object.entries(window.gyrokit.reports).map(([c, r]) => [c, r.raw.mean])));
  const mean = (x) => x.reduce((s, v) => s + v, 0) / x.length;
  const [first, second] = Object.keys(means).sort();
  assert.ok(Math.abs(means[first] - mean(a)) < 1e-9 * Math.max(1, Math.abs(mean(a))), JSON.stringify(means));
  assert.ok(Math.abs(means[second] - mean(b)) < 1e-9 * Math.abs(mean(b)), JSON.stringify(means));
  assert.deepEqual(problems.console, []);
  await page.close();
});

test('a report that cannot be shown leaves the view untouched; a saved report restores its CSV export', async () => {
  const { page, problems } = await open(env.base);
  await ready(page);
  await page.click('#demo');
  await settled(page);
  assert.equal(await page.getAttribute('body', 'data-state'), 'done', await page.textContent('#error'));
  const view = () => page.evaluate(() => ['summary', 'prepare-body', 'estimate-body', 'filter-body', 'allan-body', 'acf-plot']
    .map((id) => document.getElementById(id).innerHTML));
  const before = await view();
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#x-json')]);
  const saved = JSON.parse(await (await download.createReadStream()).toArray().then((c) => Buffer.concat(c).toString()));
  const broken = {
    'no-tests': (r) => { delete r.report.tests; },
    'no-allan': (r) => { delete r.report.allan; },
    'settings-5': (r) => { r.report.settings = 5; },
    'ar-string': (r) => { r.report.fit.ar = 'abc'; },
    'stats-empty': (r) => { r.report.table.stats = []; },
    'acf-huge': (r) => { r.report.acf.values = [1, 1.7e308, -1.7e308]; },
    'signal-huge': (r) => { r.plots.signal.value = r.plots.signal.value.map((_, i) => (i % 2 ? 1.7e308 : -1.7e308)); },
  };
  for (const [name, spoil] of Object.entries(broken)) {
    const copy = structuredClone(saved);
    spoil(copy);
    await page.setInputFiles('#file', { name: `${name}.json`, mimeType: 'application/json', buffer: Buffer.from(JSON.stringify(copy)) });
    await page.waitForFunction((n) => document.getElementById('error').textContent.startsWith(`${n}.json`), name, { timeout: 10_000 });
    const message = await page.textContent('#error');
    assert.match(message, /cannot be shown|not a gyrokit report/, `${name}: ${message}`);
    assert.doesNotMatch(message, /Cannot read properties|is not a function/, `${name}: ${message}`);
    assert.deepEqual(await view(), before, `${name}: the view changed`);
  }
  // The saved report itself opens; its filtered series are computed again from the demo record
  // (issue 21: the export works), never another record's.
  await page.setInputFiles('#file', { name: 'good.json', mimeType: 'application/json', buffer: Buffer.from(JSON.stringify(saved)) });
  await page.waitForFunction(() => document.getElementById('status').textContent.startsWith('good.json'));
  assert.equal(await page.getAttribute('body', 'data-state'), 'done');
  assert.equal(await page.isDisabled('#x-csv'), false);
  // The Allan caption says the report's kind and confidence, and where the noise type could not
  // be identified (the octave grid's longest τ hold fewer than 30 averages).
  const allanCaption = () => page.textContent('#allan-plot figcaption');
  assert.match(await allanCaption(), /^Allan deviation with 68 % intervals; dashed: the fitted model\. Beyond τ = \S+ s .*could not be identified: the intervals there take the widest/);
  // And where, with 30 averages or more, the lag-1 estimate left neighbouring types (alphaRange).
  assert.match(await allanCaption(), / At \d+ τ \(\S+ s to \S+ s\) the averages leave neighbouring noise types possible: the intervals there take the widest of them\./);
  const relabelled = structuredClone(saved);
  for (const a of relabelled.report.allan) Object.assign(a.curve, { kind: 'mdev', confidence: 0.95 });
  await page.setInputFiles('#file', { name: 'mdev.json', mimeType: 'application/json', buffer: Buffer.from(JSON.stringify(relabelled)) });
  await page.waitForFunction(() => document.getElementById('status').textContent.startsWith('mdev.json'));
  assert.match(await allanCaption(), /^Modified Allan deviation with 95 % intervals/);
  // A report written before alphaIdentified existed says nothing of it (and shows).
  const older = structuredClone(saved);
  for (const a of older.report.allan) delete a.curve.alphaIdentified;
  await page.setInputFiles('#file', { name: 'older.json', mimeType: 'application/json', buffer: Buffer.from(JSON.stringify(older)) });
  await page.waitForFunction(() => document.getElementById('status').textContent.startsWith('older.json'));
  assert.doesNotMatch(await allanCaption(), /Beyond τ/);
  // A report whose numbers the record does not give again exports nothing, and says why.
  const edited = structuredClone(saved);
  edited.report.table1[0].variance *= 1.5;
  await page.setInputFiles('#file', { name: 'edited.json', mimeType: 'application/json', buffer: Buffer.from(JSON.stringify(edited)) });
  await page.waitForFunction(() => document.getElementById('status').textContent.startsWith('edited.json'));
  await page.click('#x-csv');
  await page.waitForFunction(() => /could not be exported: the record gives other numbers than the saved report/
    .test(document.getElementById('status').textContent), null, { timeout: 60_000 });
  assert.deepEqual(problems.console, []);
  await page.close();
});

test('a CSV whose analysis fails clears the previous results, and the next file works (P14, P15)', async () => {
  const { page, problems } = await open(env.base);
  await ready(page);
  await upload(page, 'good.csv', record({ gx: walk(3000, 5) }));
  await settled(page);
  assert.equal(await page.getAttribute('body', 'data-state'), 'done');
  await upload(page, 'const.csv', record({ gx: Array(200).fill('3') }, 1.5));
  await page.waitForFunction(() => document.body.dataset.state === 'error');
  assert.match(await page.textContent('#error'), /previous record were cleared/);
  assert.equal(await page.isHidden('#prepare'), true);
  assert.equal(await page.evaluate(() => window.gyrokit.report), null);
  await upload(page, 'good2.csv', record({ gx: walk(3000, 9) }));
  await page.waitForFunction(() => document.body.dataset.state === 'done');
  assert.deepEqual(problems.console, []);
  await page.close();
});

test('Analyse clicked twice: the second click, on a disabled button, starts nothing; done once (P78)', async () => {
  const { page, problems } = await open(env.base);
  await ready(page);
  await upload(page, 'rec.csv', record({ gx: walk(100_000, 13) }, 100));
  await settled(page);
  const states = await page.evaluate(() => new Promise((resolve) => {
    const seen = [];
    new MutationObserver(() => {
      seen.push(document.body.dataset.state);
      if (document.body.dataset.state !== 'working') resolve(seen);
    }).observe(document.body, { attributes: true, attributeFilter: ['data-state'] });
    document.getElementById('s-order').value = 'auto';
    document.getElementById('run').click();
    document.getElementById('s-order').value = 'fixed';
    document.getElementById('s-order').dispatchEvent(new Event('change'));
    document.getElementById('s-p').value = '2';
    document.getElementById('s-q').value = '0';
    document.getElementById('run').click();
  }));
  assert.equal(states.at(-1), 'done', await page.textContent('#error'));
  assert.equal(states.filter((s) => s === 'done').length, 1, states.join(' '));
  // The form is disabled while the first analysis runs (issue 21): the order chosen by the
  // criterion is the one shown, not the fixed (2, 0) set behind the disabled controls.
  const report = await page.evaluate(() => window.gyrokit.report);
  assert.notEqual(report.grid, null);
  assert.deepEqual(problems.console, []);
  await page.close();
});

test('a tampered link fails cleanly, and the demo button then works with the defaults (P37, P44, P46)', async () => {
  const link = { source: { kind: 'demo', seed: 1, n: 100000, rate: 100 }, difference: 4294967295, rho: 5, method: '<b>' };
  const { page, problems } = await open(`${env.base}#${encodeURIComponent(JSON.stringify(link))}`);
  await page.waitForFunction(() => document.body.dataset.state === 'error', null, { timeout: 60_000 });
  await page.click('#demo');
  await page.waitForFunction(() => ['done', 'error'].includes(document.body.dataset.state)
    && !document.getElementById('status').textContent.startsWith('Simulating'), null, { timeout: 60_000 });
  await settled(page);
  assert.equal(await page.getAttribute('body', 'data-state'), 'done', await page.textContent('#error'));
  assert.equal(await page.inputValue('#s-difference'), '1');
  assert.equal(await page.inputValue('#s-rho'), '0.5');
  assert.equal(await page.inputValue('#s-method'), 'mle');
  assert.deepEqual(problems.console, []);
  await page.close();
});

test('a file of 1e5 columns is refused within a second, naming the limit, and the page stays usable (P24)', async () => {
  const { page, problems } = await open(env.base);
  await ready(page);
  const n = 100_000;
  const row = (k) => Array.from({ length: n }, (_, i) => ((i * 7 + k) % 13) / 10).join(',');
  const text = `${Array.from({ length: n }, (_, i) => `c${i}`).join(',')}\n${row(1)}\n${row(2)}\n`;
  await page.evaluate(() => { window.changedAt = performance.now(); });
  await upload(page, 'wide.csv', text);
  await page.waitForFunction(() => document.body.dataset.state === 'error', null, { timeout: 60_000 });
  // The reader bounds a line's fields (io::csv), so such a file is named, not drawn.
  assert.match(await page.textContent('#error'), /wide\.csv: .*line 1 has more than 10000 fields/);
  const longest = await page.evaluate(() => Math.max(0, ...window.longTasks.filter((t) => t.start >= window.changedAt).map((t) => t.duration)));
  assert.ok(longest < 1000, `a main-thread task took ${longest} ms`);
  // A table under the limit but wider than the page shows is bounded.
  const m = 5000;
  const wide = (k) => Array.from({ length: m }, (_, i) => ((i * 7 + k) % 13) / 10).join(',');
  await upload(page, 'wide2.csv', `${Array.from({ length: m }, (_, i) => `c${i}`).join(',')}\n${wide(1)}\n${wide(2)}\n`);
  await settled(page, 60_000);
  const rows = await page.locator('#summary tbody tr').count();
  assert.ok(rows <= 51, `${rows} summary rows`);
  assert.ok(await page.locator('#s-columns input').count() <= 50);
  assert.match(await page.textContent('#summary'), /more columns/);
  assert.deepEqual(problems.console, []);
  await page.close();
});

test('after a trap in the worker the page replaces it, and the next action works (P25, P46, P54)', async () => {
  // p = 2^32 − 1 from a link traps in the core today (report #844); once the core refuses it, this
  // still checks that the next action works after the error.
  const link = { source: { kind: 'demo', seed: 2, n: 100000, rate: 100 }, p: 4294967295, q: 0 };
  const { page, problems } = await open(`${env.base}#${encodeURIComponent(JSON.stringify(link))}`);
  await page.waitForFunction(() => document.body.dataset.state === 'error', null, { timeout: 60_000 });
  const message = await page.textContent('#error');
  if (/unreachable/.test(message)) assert.match(message, /worker was restarted/, message);
  await page.click('#demo');
  await page.waitForFunction(() => document.body.dataset.state === 'done', null, { timeout: 60_000 });
  await page.click('#run');
  await page.waitForFunction(() => document.body.dataset.state === 'done', null, { timeout: 60_000 });
  assert.equal(await page.evaluate(() => window.gyrokit.report.raw.n), 100000);
  assert.deepEqual(problems.console.filter((m) => !/unreachable|RuntimeError|panicked/.test(m)), []);
  await page.close();
});

test('the chart exports survive hostile arguments in Chromium, each in a fresh instance', async () => {
  // The node harness (tests/hostile.test.mjs) skips these: plotters measures text through the DOM.
  // Not here: ranges near ±1.7e308, which plotters never finishes today (report #956, #958; the
  // page refuses such reports before drawing), and sizes above 1e4 pixels.
  const { page } = await open(env.base);
  await ready(page);
  const counts = await page.evaluate(async () => {
    const line = (y) => [{ name: 'a', x: y.map((_, i) => i), y }];
    const sizes = [-1, 0, 1, NaN, Infinity, 1.5, null, 'x', 2 ** 32 + 1];
    const cases = [];
    for (const lines of [[], null, 5, 'x', [{}], [{ name: 'a', x: [0, 1], y: [NaN, 1] }], line([]), line([1e300, -1e300]), line([1e-320, 0])]) {
      cases.push(['plotLines', [lines, {}]]);
    }
    for (const width of sizes) cases.push(['plotLines', [line([1, 2, 3]), { width, height: width }]]);
    for (const options of [null, 5, 'x', { bogus: 1 }]) cases.push(['plotLines', [line([1, 2]), options]]);
    for (const values of [[], [NaN], [1, 2, 3], null, 'x']) cases.push(['plotCorrelogram', [values, [0.1], {}]]);
    for (const width of sizes) cases.push(['plotCorrelogram', [[1, 0.5], [0.1, 0.1], { width }]]);
    const curve = { tau: [0.01, 0.02], dev: [1, 0.7], low: [0.9, 0.6], high: [1.1, 0.8], count: [100, 50], edf: [90, 40] };
    for (const lines of [[], null, 5, [{}], [{ name: 'a', curve: {} }], [{ name: 'a', curve: { ...curve, tau: [0, -1] } }], [{ name: 'a', curve }]]) {
      cases.push(['plotAllan', [lines, {}]]);
    }
    for (const width of sizes) cases.push(['plotAllan', [[{ name: 'a', curve }], { width }]]);
    for (const [values, chosen] of [[[], []], [[[1, 2], [3]], [0, 0]], [[[1]], [5, 5]], [null, null], [[[NaN]], [0, 0]], [[[1, 2]], [2 ** 32 + 1, -1]]]) {
      cases.push(['plotGrid', [values, chosen, {}]]);
    }
    const tally = { cases: cases.length, ok: 0, clean: 0, panic: 0, dirty: 0, panics: [] };
    for (const [i, [fn, args]] of cases.entries()) {
      const gk = await import(`./pkg/gyrokit.js?chart=${i}`);
      await gk.default({ module_or_path: './pkg/gyrokit_bg.wasm' });
      try {
        gk[fn](...args);
        tally.ok++;
      } catch (error) {
        const m = String(error?.message ?? error);
        if (error instanceof WebAssembly.RuntimeError || /unreachable/.test(m)) { tally.panic++; tally.panics.push(`${fn} #${i}: ${m}`); }
        else if (!(error instanceof Error) || /Some\(|\bNone\b/.test(m)) { tally.dirty++; tally.panics.push(`${fn} #${i}: ${m}`); }
        else tally.clean++;
      }
    }
    return tally;
  });
  console.log(`charts in Chromium: ${counts.cases} cases, ${counts.ok} ok, ${counts.clean} clean errors, ${counts.panic} panics, ${counts.dirty} dirty errors`);
  assert.deepEqual(counts.panics, []);
  await page.close();
});
