// End-to-end tests of the whole method in headless Chromium: the demo record through every
// section, a share link reproducing the same numbers, the self-contained dist/gyrokit.html from
// file://, and a 1e6-row CSV analysed without a main-thread task over 200 ms.
// Needs www/pkg/ (make build) and dist/gyrokit.html (make dist).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFile } from 'node:fs/promises';
import { openPage } from '../../tools/browser.mjs';
import { armaRecordCsv, servedPage, shots } from './harness.mjs';

const dist = new URL('../../dist/gyrokit.html', import.meta.url).href;
const SECTIONS = ['prepare', 'identify', 'estimate', 'filter', 'allan', 'share'];

const env = servedPage();

/** Opens `url` at 1200 × 900, recording problems and long tasks (tools/browser.mjs). */
const open = (url, origin) => openPage(env.browser, url, { origin, viewport: { width: 1200, height: 900 } });

const settled = (page, timeout = 120_000) =>
  page.waitForFunction(() => ['done', 'error'].includes(document.body.dataset.state)
    && !document.getElementById('status').textContent.startsWith('Loading'), null, { timeout });

/** Every section shown and filled: tables with rows, charts drawn. */
async function assertFilled(page) {
  for (const id of SECTIONS) assert.equal(await page.isHidden(`#${id}`), false, `section ${id} hidden`);
  for (const id of ['acf-plot', 'pacf-plot', 'filter-plot', 'allan-plot']) {
    const src = await page.getAttribute(`#${id} img`, 'src');
    assert.ok(src?.startsWith('blob:'), `${id}: no chart`);
  }
  const width = await page.evaluate(() => [...document.querySelectorAll('img.chart')].map((i) => i.naturalWidth));
  assert.ok(width.every((w) => w > 100), `charts rendered: ${width}`);
  assert.ok(await page.locator('#allan-body tbody tr').count() >= 3);
  assert.ok(await page.locator('#filter-body tbody tr').count() >= 2);
}

/** The numbers of a report that a reproduction must give again exactly. */
const numbers = (r) => ({ fit: r.fit, table1: r.table1, r: r.r,
  allan: r.allan.map((a) => ({ signal: a.signal, dev: a.curve.dev, model: a.model })) });

test('the demo record goes through every section, and its share link reproduces the numbers', async () => {
  const { page, problems } = await open(env.base, env.base);
  await page.waitForFunction(() => document.getElementById('status').textContent.startsWith('Ready'));
  const start = Date.now();
  await page.click('#demo');
  await settled(page);
  assert.equal(await page.getAttribute('body', 'data-state'), 'done', await page.textContent('#error'));
  console.log(`demo record (1e5 samples): button to done in ${Date.now() - start} ms`);
  await assertFilled(page);
  const report = await page.evaluate(() => window.gyrokit.report);
  // The demo's difference is the paper's ARMA(3, 1): BIC finds it and the fit is close.
  assert.deepEqual([report.fit.p, report.fit.q], [3, 1]);
  assert.ok(Math.abs(report.fit.ma[0] + 0.9963) < 0.01, `θ₁ = ${report.fit.ma[0]}`);
  assert.equal(report.filters.length, 4);
  assert.ok(report.filters.every((f) => f.note == null));
  await page.screenshot({ path: `${shots}page-demo.png`, fullPage: true });
  // The terms are named, and B has the floor datasheets quote beside it.
  assert.match(await page.textContent('#allan-body thead'), /Angle random walk \(N\), °\/√h/);
  assert.match(await page.textContent('#allan-body thead'), /Bias instability \(B\)/);
  if (report.allan[0].model?.biasInstability) {
    assert.match(await page.textContent('#noise-body'), /0\.664·B = \S+ \(B alone\)fitted minimum \S+ at τ ≈ \S+ s/);
  }
  // The headline comes before Table 2: N, B as the coefficient and as the floor, K, the verdict.
  const headline = await page.$$eval('#allan-headline tbody tr', (trs) => trs.map((tr) => tr.textContent));
  assert.equal(headline.length, 5, JSON.stringify(headline));
  assert.match(headline[0], /^Angle random walk \(N\)\S* ?[0-9.e-]+ °\/√h/);
  assert.match(headline[1], /Bias instability, the IEEE 952 coefficient \(B\)/);
  assert.match(headline[2], /the B term's floor \(0\.664·B\)/);
  if (report.allan[0].model?.biasInstability) assert.match(headline[2], /the fitted curve's minimum, which datasheets quote: \S+ °\/h at/);
  if (report.allan[0].model?.biasInstability) assert.match(headline[2], /at τ ≈ \S+ s/);
  assert.match(headline[3], /^Rate random walk \(K\)/);
  assert.match(headline[4], /^Fit \(χ² test\)(fits|rejected)/);
  if (/rejected/.test(headline[4])) {
    // The chart's legend says it too.
    assert.match(await page.evaluate(() => window.gyrokit.charts['allan-plot']), /raw \(fit rejected\)/);
    // The advice can be acted on: the button fits the GMWM model of section 3.
    await page.click('#x-try-gmwm');
    await page.waitForFunction(() => document.body.dataset.gmwm === 'done', null, { timeout: 120_000 });
    assert.equal(await page.inputValue('#s-model'), 'auto');
    assert.match(await page.textContent('#gmwm-status'), /^Shown: GMWM/);
  }
  // Table 2's units are the user's choice.
  assert.match(await page.textContent('#allan-body thead'), /°\/√h/);
  await page.selectOption('#s-table2', 'si');
  assert.match(await page.textContent('#allan-body thead'), /rad\/s\/√Hz/);
  await page.selectOption('#s-table2', 'input');
  assert.match(await page.textContent('#allan-body thead'), /°\/h·s/);

  const link = page.url();
  assert.match(link, /#/);
  const again = await open(link, env.base);
  await settled(again.page);
  assert.equal(await again.page.getAttribute('body', 'data-state'), 'done');
  const reproduced = await again.page.evaluate(() => window.gyrokit.report);
  assert.deepEqual(numbers(reproduced), numbers(report));
  assert.deepEqual(await again.page.evaluate(() => window.gyrokit.settings),
    await page.evaluate(() => window.gyrokit.settings));

  // The paper's order, one click away, then a bad setting: the error state keeps the results.
  await page.click('#paper-order');
  await settled(page);
  assert.equal(await page.getAttribute('body', 'data-state'), 'done');
  assert.equal((await page.evaluate(() => window.gyrokit.report)).grid, null);
  await page.fill('#s-rate', '0');
  await page.click('#run');
  await page.waitForSelector('body[data-state="error"]');
  // The page asks for a rate instead of running with a wrong one.
  assert.match(await page.textContent('#error'), /tell the page the sample rate/);
  await assertFilled(page);
  for (const opened of [{ page, problems }, again]) {
    assert.deepEqual(opened.problems.console, []);
    assert.deepEqual(opened.problems.foreign, []);
    await opened.page.close();
  }
});

/** A seeded record of `rows` lines: time at 100 Hz and a rate whose difference is ARMA(1,1). */
const recordCsv = (rows) => armaRecordCsv(rows);

test('dist/gyrokit.html works opened from disk', async () => {
  const { page, problems } = await open(dist, 'file://');
  await page.waitForFunction(() => document.getElementById('status').textContent.startsWith('Ready'));
  await page.setInputFiles('#file', { name: 'record.csv', mimeType: 'text/csv', buffer: Buffer.from(recordCsv(20_000)) });
  await settled(page);
  assert.equal(await page.getAttribute('body', 'data-state'), 'done', await page.textContent('#error'));
  await assertFilled(page);
  const report = await page.evaluate(() => window.gyrokit.report);
  assert.equal(report.raw.n, 20_000);
  assert.equal(report.settings.rate, 100);
  await page.screenshot({ path: `${shots}dist-file.png` });
  assert.deepEqual(problems.console, []);
  assert.deepEqual(problems.foreign, []);
  await page.close();
});

test('a 1e6-row record is analysed with no main-thread task over 200 ms', async () => {
  const { page, problems } = await open(env.base, env.base);
  await page.waitForFunction(() => document.getElementById('status').textContent.startsWith('Ready'));
  const csv = Buffer.from(recordCsv(1_000_000));
  // Only what the page does counts, from the input's change event on: handing a 20 MB buffer
  // to the page is the test harness's own long task.
  await page.evaluate(() => document.getElementById('file').addEventListener('change', () => {
    window.changedAt = performance.now();
  }, { capture: true }));
  const start = Date.now();
  await page.setInputFiles('#file', { name: 'big.csv', mimeType: 'text/csv', buffer: csv });
  await settled(page, 180_000);
  const elapsed = Date.now() - start;
  const fromChange = await page.evaluate(() => performance.now() - window.changedAt);
  assert.equal(await page.getAttribute('body', 'data-state'), 'done', await page.textContent('#error'));
  const tasks = await page.evaluate(() => window.longTasks.filter((t) => t.start >= window.changedAt));
  const longest = Math.max(0, ...tasks.map((t) => t.duration));
  console.log(`1e6 rows (${(csv.length / 1e6).toFixed(1)} MB): file chosen to done in ${fromChange.toFixed(0)} ms `
    + `(${elapsed} ms with the harness handing the file over); longest main-thread task after that `
    + `${longest.toFixed(0)} ms (tasks under 50 ms are not reported by the browser)`);
  assert.ok(longest < 200, `a main-thread task took ${longest} ms`);
  await assertFilled(page);
  assert.deepEqual(problems.console, []);
  await page.close();
});

test('several axes are analysed at once and each can be shown', async () => {
  const { page, problems } = await open(env.base, env.base);
  await page.waitForFunction(() => document.getElementById('status').textContent.startsWith('Ready'));
  const one = recordCsv(20_000).trim().split('\n');
  const csv = `${one.map((line, i) => (i === 0 ? `${line},gyro_x [deg/h]`
    : `${line},${(Number(line.split(',')[1]) * 0.5 + (i % 7) * 0.01).toPrecision(10)}`)).join('\n')}\n`;
  await page.setInputFiles('#file', { name: 'two.csv', mimeType: 'text/csv', buffer: Buffer.from(csv) });
  // Every gyro axis is analysed without asking.
  await page.waitForFunction(() => document.body.dataset.state === 'done'
    && Object.keys(window.gyrokit.reports ?? {}).length === 2, null, { timeout: 120_000 });
  assert.equal(await page.isHidden('#axis-bar'), false);
  assert.equal(await page.evaluate(() => window.gyrokit.report.column), 'gyro_z [deg/h]');
  await page.selectOption('#s-axis', 'gyro_x [deg/h]');
  assert.equal(await page.evaluate(() => window.gyrokit.report.column), 'gyro_x [deg/h]');
  const settings = await page.evaluate(() => window.gyrokit.settings);
  assert.deepEqual(settings.columns, ['gyro_z [deg/h]', 'gyro_x [deg/h]']);
  assert.equal(settings.column, 'gyro_x [deg/h]');
  await assertFilled(page);
  // A saved report holds every axis's noise model: reopened, it shows both axes and writes the
  // same config file (before, the one axis of its method, and a Kalibr file of that axis alone).
  const save = async (p, button) => {
    const [download] = await Promise.all([p.waitForEvent('download'), p.click(button)]);
    const path = `${shots}two-${download.suggestedFilename()}`;
    await download.saveAs(path);
    return { text: await readFile(path, 'utf8'), path };
  };
  const kalibr = await save(page, '#x-kalibr');
  const json = await save(page, '#x-json');
  const fresh = await open(env.base, env.base);
  await fresh.page.waitForFunction(() => document.getElementById('status').textContent.startsWith('Ready'));
  await fresh.page.setInputFiles('#file', json.path);
  await fresh.page.waitForFunction(() => document.body.dataset.state === 'done' && document.body.dataset.noise === 'done');
  assert.equal(await fresh.page.locator('#noise-body tbody tr').count(), 4, 'two axes, the largest and the mean');
  const values = (text) => text.split('\n').filter((line) => !line.startsWith('#')).join('\n');
  const again = await save(fresh.page, '#x-kalibr');
  assert.equal(values(again.text), values(kalibr.text));
  assert.match(again.text, /gyroscope: 2 axis models/);
  assert.deepEqual(fresh.problems.console, []);
  await fresh.page.close();
  assert.deepEqual(problems.console, []);
  assert.deepEqual(problems.foreign, []);
  await page.close();
});

test('exports download, a saved report restores the view, and Cancel keeps the record', async () => {
  const { page, problems } = await open(env.base, env.base);
  await page.waitForFunction(() => document.getElementById('status').textContent.startsWith('Ready'));
  await page.setInputFiles('#file', { name: 'rec.csv', mimeType: 'text/csv', buffer: Buffer.from(recordCsv(20_000)) });
  await settled(page);
  assert.equal(await page.getAttribute('body', 'data-state'), 'done', await page.textContent('#error'));
  const save = async (button) => {
    const [download] = await Promise.all([page.waitForEvent('download'), page.click(button)]);
    const path = `${shots}${download.suggestedFilename()}`;
    await download.saveAs(path);
    return { name: download.suggestedFilename(), text: await readFile(path, 'utf8'), path };
  };
  const csv = await save('#x-csv');
  // The values used come first, as comments.
  const comments = csv.text.split('\n').filter((line) => line.startsWith('#'));
  assert.match(comments[0], /^# sample rate 100 Hz \(detected from the time column “t \[s\]”/);
  assert.match(comments[1], /^# “gyro_z \[deg\/h\]”: gyro, °\/h$/);
  const lines = csv.text.trim().split('\n').filter((line) => !line.startsWith('#'));
  const live = await page.evaluate(() => window.gyrokit.report.filters.filter((f) => f.note == null).map((f) => f.method));
  assert.ok(live.includes('exact'));
  assert.equal(lines[0], ['t [s]', ...live].join(','));
  // The file says how its series were made: the model, the one the filters ran on, and R.
  assert.ok(comments.some((c) => /^# model: ARMA\(\d, \d\) by \S+ on \d+ values: φ1 -?\d/.test(c)), comments.join('\n'));
  assert.ok(comments.some((c) => /^# filters ran on: φ1 /.test(c)), comments.join('\n'));
  assert.ok(comments.some((c) => /^# R \d\S* \(\w[\w-]*.*\); adaptive ρ 0\.5; safeguard \w+$/.test(c)), comments.join('\n'));
  // Prepared sample 0 is raw sample 1 (one difference): at 0.01 s, as the chart draws it.
  assert.match(lines[1], /^0\.0100000000000,/);
  assert.equal(lines.length, 20_000); // the differenced series: one sample fewer, plus the header
  const report = await save('#x-json');
  const saved = JSON.parse(report.text);
  assert.equal(saved.report.fit.p, await page.evaluate(() => window.gyrokit.report.fit.p));
  const [svg] = await Promise.all([page.waitForEvent('download'), page.click('#x-svg')]);
  assert.match(svg.suggestedFilename(), /\.svg$/);
  const yaml = await save('#x-kalibr');
  assert.match(yaml.text, /gyroscope_noise_density/);
  assert.match(yaml.text, /update_rate: 100/);

  // A fresh page opened on the saved report shows the same numbers, no record needed.
  const fresh = await open(env.base, env.base);
  await fresh.page.waitForFunction(() => document.getElementById('status').textContent.startsWith('Ready'));
  await fresh.page.setInputFiles('#file', report.path);
  await settled(fresh.page);
  assert.equal(await fresh.page.getAttribute('body', 'data-state'), 'done');
  assert.deepEqual(await fresh.page.evaluate(() => window.gyrokit.report.table1), saved.report.table1);
  assert.equal(await fresh.page.textContent('#filter-body'), await page.textContent('#filter-body'));

  // Cancel during an analysis: the previous results stay, and the record can be analysed again.
  // Both clicks in one task, so the cancel surely lands while the analysis runs: a separate
  // click can arrive after a 20 000-sample analysis has already ended (and Cancel is hidden).
  const during = await page.evaluate(() => {
    document.getElementById('run').click();
    const state = document.body.dataset.state;
    document.getElementById('cancel').click();
    return state;
  });
  assert.equal(during, 'working');
  await page.waitForFunction(() => document.body.dataset.state === 'done');
  await page.click('#run');
  await settled(page);
  assert.equal(await page.getAttribute('body', 'data-state'), 'done', await page.textContent('#error'));
  assert.deepEqual(problems.console, []);
  assert.deepEqual(fresh.problems.console, []);
  await fresh.page.close();
  await page.close();
});

test('a degenerate filter output is a warning, struck through in Table 1 and Table 2, and its rate of change is not a result', async () => {
  const { page } = await open(env.base, env.base);
  await page.waitForFunction(() => document.getElementById('status').textContent.startsWith('Ready'));
  await page.click('#demo');
  await settled(page);
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#x-json')]);
  const saved = JSON.parse(await readFile(await download.path(), 'utf8'));
  await page.close();
  // The core's flag on a filter that ran as an integrator (the adaptive filter under the former
  // 0.9999 loop bound on ADIS16405 X): on its filter, Table 1 and Table 2 entries.
  const warning = 'not to be trusted: its slow level (the RMS of its means over 20 blocks) is 1.096e-1, 459 times the exact filter\'s (2.389e-4), and its mean is 1.087e-1 (0.24 of the signal\'s std): the filter amplifies the record\'s slow content (an integrator), so its mean, variance and Allan deviation are not those of an estimate; the loop guard acted at 49983 of 49999 steps';
  for (const list of [saved.report.filters, saved.report.table1]) {
    const entry = list.find((f) => (f.method ?? f.signal) === 'adaptive');
    entry.warning = warning;
  }
  saved.report.allan.find((a) => a.signal === 'adaptive').warning = warning;
  // The guard's count of steps at which it held the loop's DC gain in [0, 1] is said.
  const adaptive = saved.report.filters.find((f) => f.method === 'adaptive');
  assert.ok(adaptive.repairs, 'the adaptive filter reports its repairs');
  assert.equal(typeof adaptive.repairs.dcHeld, 'number');
  assert.equal(typeof adaptive.dcGain, 'number');
  adaptive.repairs.dcHeld = 123;
  // Held at the band's lower edge, the loop passes no slow content: its long-τ deviation reads
  // low, and the page says that is the guard, not better filtering.
  adaptive.dcGain = 0.0001;

  const { page: fresh, problems } = await open(env.base, env.base);
  await fresh.waitForFunction(() => document.getElementById('status').textContent.startsWith('Ready'));
  await fresh.setInputFiles('#file', { name: 'degenerate-report.json', mimeType: 'application/json', buffer: Buffer.from(JSON.stringify(saved)) });
  await settled(fresh);
  assert.equal(await fresh.getAttribute('body', 'data-state'), 'done', await fresh.textContent('#error'));
  assert.match(await fresh.textContent('#filter-body p.warning'), /adaptive filter's output is not to be trusted: .*459 times.*struck through/);
  assert.match(await fresh.textContent('#filter-body'), /the loop shrunk at \d+ steps, at 123 of them to hold its DC gain in \[0, 1\]/);
  assert.match(await fresh.textContent('#filter-body'), /passes little of the signal's slow part \(mean DC gain 1(\.0+)?e-4\): its long-τ Allan deviation.*read low for that reason, not as better filtering/);
  const rowOf = (selector, name) => fresh.$$eval(`${selector} tbody tr`, (trs, n) => {
    const tr = trs.find((t) => t.textContent.startsWith(n));
    return tr && { text: tr.textContent, struck: tr.querySelectorAll('td .rejected').length, cells: tr.querySelectorAll('td').length };
  }, name);
  const t1 = await rowOf('#filter-body', 'adaptive');
  assert.match(t1.text, /not to be trusted/);
  assert.equal(t1.struck, 2, 'mean and variance struck through');
  const exact1 = await rowOf('#filter-body', 'exact');
  assert.equal(exact1.struck, 0);
  const t2 = await rowOf('#allan-body', 'adaptive');
  assert.match(t2.text, /not to be trusted/);
  assert.ok(t2.struck >= 1, 'its coefficients struck through');
  assert.match(await fresh.textContent('#allan-body'), /adaptive: not a result/);
  assert.match(await fresh.textContent('#filter-body'), /divisor n − 1/);
  assert.deepEqual(problems.console, []);
  await fresh.close();
});

test('a filter that did not run keeps its place: the legends, Table 1 and Table 2 say so, and its advice is a button', async () => {
  const { page } = await open(env.base, env.base);
  await page.waitForFunction(() => document.getElementById('status').textContent.startsWith('Ready'));
  await page.click('#demo');
  await settled(page);
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#x-json')]);
  const saved = JSON.parse(await readFile(await download.path(), 'utf8'));
  await page.close();
  // The report of a run whose adaptive filter diverged (as the paper's rules can, issue 11):
  // its note says why and names the setting that makes it run.
  const k = saved.report.filters.findIndex((f) => f.method === 'adaptive');
  saved.report.filters[k].note = "the adaptive filter diverged at step 12: the noise estimate Q̂ of eq. (25) grew without bound with R = 1e0 and ρ = 0.5; set r to 'mle' (R by maximum likelihood) to run it";
  saved.report.allan = saved.report.allan.filter((a) => a.signal !== 'adaptive');
  saved.report.table1 = saved.report.table1.filter((r) => r.signal !== 'adaptive');
  saved.plots.filters[k] = { method: 'adaptive', index: [], value: [] };

  const { page: fresh, problems } = await open(env.base, env.base);
  await fresh.waitForFunction(() => document.getElementById('status').textContent.startsWith('Ready'));
  await fresh.setInputFiles('#file', { name: 'diverged-report.json', mimeType: 'application/json', buffer: Buffer.from(JSON.stringify(saved)) });
  await settled(fresh);
  assert.equal(await fresh.getAttribute('body', 'data-state'), 'done', await fresh.textContent('#error'));
  const charts = await fresh.evaluate(() => window.gyrokit.charts);
  for (const id of ['filter-plot', 'allan-plot']) assert.match(charts[id], /adaptive: did not run/, id);
  const rowOf = (selector) => fresh.$$eval(`${selector} tbody tr`, (trs) => trs.map((tr) => tr.textContent).find((t) => t.startsWith('adaptive')));
  assert.match(await rowOf('#filter-body'), /did not run/);
  assert.match(await rowOf('#allan-body'), /did not run \(see the filter section\)/);
  assert.match(await fresh.textContent('#filter-body .warnings'), /adaptive did not run: the adaptive filter diverged/);
  // The advice acts: R by maximum likelihood, and the record analysed again.
  await fresh.click('text=Run again with R by maximum likelihood');
  assert.equal(await fresh.inputValue('#s-rsource'), 'mle');
  await fresh.waitForFunction(() => document.body.dataset.state === 'done' && window.gyrokit.settings?.r === 'mle', null, { timeout: 120_000 });
  assert.ok((await fresh.evaluate(() => window.gyrokit.report.filters)).every((f) => f.note == null));
  assert.deepEqual(problems.console, []);
  await fresh.close();
});

test('samples on a coarse lattice: its step is stated; noise under one step is warned about', async () => {
  const { page, problems } = await open(env.base);
  await page.waitForFunction(() => document.getElementById('status').textContent.startsWith('Ready'));
  // Seeded white noise rounded to 0.05 °/s (the ADIS16405's LSB): x spans 6 steps, y a fifth
  // of one (its Allan deviation at τ₀ reads about 40 % low).
  let s = 7;
  const u = () => ((s = (s * 16807) % 2147483647) + 0.5) / 2147483647;
  const gauss = () => Math.sqrt(-2 * Math.log(u())) * Math.cos(2 * Math.PI * u());
  const step = (v) => (Math.round(v / 0.05) * 0.05).toFixed(2);
  const rows = Array.from({ length: 20_000 }, (_, i) => `${(i / 100).toFixed(2)},${step(0.3 * gauss())},${step(0.01 * gauss())}`);
  await page.setInputFiles('#file', { name: 'lsb.csv', mimeType: 'text/csv', buffer: Buffer.from(`t [s],gyro_x [deg/s],gyro_y [deg/s]\n${rows.join('\n')}\n`) });
  await page.waitForFunction(() => document.body.dataset.noise === 'done' || document.body.dataset.state === 'error', null, { timeout: 120_000 });
  const used = await page.$$eval('#noise-body ul.used li', (l) => l.map((x) => x.textContent));
  const x = used.find((line) => line.startsWith('“gyro_x [deg/s]”: samples on steps'));
  assert.match(x ?? '', /steps of q = 0\.05 °\/s .*the noise at τ₀ is 6\.\d+ steps\); its rounding, white noise of q²\/12, is 0\.\d+ % of the Allan variance/, used.join('\n'));
  const warnings = await page.$$eval('#noise-body ul.warnings li', (l) => l.map((w) => w.textContent));
  assert.ok(warnings.some((w) => /^gyro_y \[deg\/s\]: the noise at τ₀ is 0\.\d+ of the samples' step \(0\.05 °\/s\): under one step/.test(w)), warnings.join('\n'));
  assert.ok(!warnings.some((w) => /^gyro_x .*under one step/.test(w)), 'x spans several steps: no warning');
  assert.deepEqual(problems.console, []);
  await page.close();
});
