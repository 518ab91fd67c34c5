// Work in progress and share/reimport (issue 21, points 6 and 7), in headless Chromium: the
// controls that would start other work are disabled while an analysis runs (Cancel stays
// live), the elapsed time is shown, the progress moves during "identifying the model"; a share
// link records the file's name, size and SHA-256 and, opened with another file, asks before it
// applies anything; an exported report opened again restores the form and the CSV export.
// Needs www/pkg/ (make build). Screenshots go to target/e2e/.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { createHash } from 'node:crypto';
import { readFile } from 'node:fs/promises';
import { openPage } from '../../tools/browser.mjs';
import { seededNormal, servedPage, shots } from './harness.mjs';


const env = servedPage();

const open = (url, width = 1280) => openPage(env.browser, url, { origin: env.base, viewport: { width, height: 900 } });
const ready = (page) => page.waitForFunction(() => document.getElementById('status').textContent.startsWith('Ready'));
const settled = (page, timeout = 180_000) =>
  page.waitForFunction(() => ['done', 'error', 'idle'].includes(document.body.dataset.state), null, { timeout });

/** A seeded record of `rows` lines at `rate` Hz: a time column and `axes` gyro axes in °/h
 * whose difference is ARMA(1, 1); `tweak` changes one value (same length, other content). */
function recordCsv(rows, { rate = 100, axes = 1, seed = 987654321, tweak = false } = {}) {
  const normal = seededNormal(seed);
  const names = ['gyro_z', 'gyro_x', 'gyro_y'].slice(0, axes);
  const lines = [`t [s],${names.map((n) => `${n} [deg/h]`).join(',')}`];
  const x = names.map(() => 500);
  const e = names.map(() => 0);
  const d = names.map(() => 0);
  for (let i = 0; i < rows; i++) {
    const values = names.map((_, j) => {
      const next = normal();
      d[j] = 0.5 * d[j] + next - 0.7 * e[j];
      e[j] = next;
      x[j] += d[j];
      return x[j].toPrecision(10);
    });
    lines.push(`${(i / rate).toFixed(3)},${values.join(',')}`);
  }
  // The last digit of one value changed in the middle: the name and the size stay, the
  // content differs.
  if (tweak) {
    const k = Math.floor(rows / 2);
    lines[k] = lines[k].replace(/\d$/, (digit) => String((Number(digit) + 1) % 10));
  }
  return `${lines.join('\n')}\n`;
}

/** The controls that would start other work, and whether each is disabled. */
const controlStates = (page) => page.evaluate(() => Object.fromEntries(
  ['file', 'demo', 'demo-seed', 'run', 'paper-order', 's-rate', 's-method', 's-difference', 's-columns', 'cancel']
    .map((id) => [id, document.getElementById(id).disabled])));

test('while an analysis runs: controls disabled, Cancel live, elapsed shown, progress moving in "identifying the model"', async () => {
  const { page, problems } = await open(env.base);
  await ready(page);
  // Every change of the bar and the status line, with its time, from the page's own side.
  await page.evaluate(() => {
    window.seen = [];
    const note = () => window.seen.push({ t: performance.now(), value: document.getElementById('progress').value,
      status: document.getElementById('status').textContent, elapsed: document.getElementById('elapsed').textContent });
    new MutationObserver(note).observe(document.getElementById('progress'), { attributes: true, attributeFilter: ['value'] });
    new MutationObserver(note).observe(document.getElementById('status'), { childList: true, characterData: true, subtree: true });
    new MutationObserver(note).observe(document.getElementById('elapsed'), { childList: true, characterData: true, subtree: true });
  });
  // Three axes at 200 Hz (25 min): seconds of work, with the order grid run for each axis.
  const csv = recordCsv(300_000, { rate: 200, axes: 3 });
  await page.setInputFiles('#file', { name: 'imu200.csv', mimeType: 'text/csv', buffer: Buffer.from(csv) });
  await page.waitForFunction(() => /paper's method/.test(document.getElementById('status').textContent), null, { timeout: 120_000 });
  const during = await controlStates(page);
  assert.deepEqual(during, { file: true, demo: true, 'demo-seed': true, run: true, 'paper-order': true, 's-rate': true,
    's-method': true, 's-difference': true, 's-columns': true, cancel: false }, JSON.stringify(during));
  assert.equal(await page.isVisible('#cancel'), true);
  assert.equal(await page.isVisible('#elapsed'), true);
  await page.locator('#settings').screenshot({ path: `${shots}working-form-1280.png` });
  console.log(`the form's screenshot was taken in the state ${await page.getAttribute('body', 'data-state')}`);
  await page.evaluate(() => window.scrollTo(0, 0));
  await page.screenshot({ path: `${shots}working-1280.png` });
  await page.setViewportSize({ width: 390, height: 844 });
  await page.screenshot({ path: `${shots}working-390.png` });
  await page.setViewportSize({ width: 1280, height: 900 });
  await settled(page);
  assert.equal(await page.getAttribute('body', 'data-state'), 'done', await page.textContent('#error'));
  const seen = await page.evaluate(() => window.seen);
  // The elapsed time counted up each second while the work ran, whether or not progress arrived.
  const ticks = seen.filter((s, i) => i === 0 || s.elapsed !== seen[i - 1].elapsed).filter((s) => /^elapsed \d+ s$/.test(s.elapsed));
  const seconds = ticks.map((s) => Number(s.elapsed.match(/\d+/)[0]));
  // (A tick the busy machine delays can skip a second; it never stands still or goes back.)
  // The run lasts from about 2 s (an idle machine) to tens of seconds (a loaded one): the
  // counter must reach its length, give or take the skipped tick.
  const lasted = (seen[seen.length - 1].t - seen[0].t) / 1000;
  assert.ok(seconds.length >= 2 && seconds[seconds.length - 1] >= Math.floor(lasted) - 2
    && seconds.every((v, i) => i === 0 || (v > seconds[i - 1] && v <= seconds[i - 1] + 2)), `elapsed: ${seconds.join(' ')} over ${lasted.toFixed(1)} s`);
  const identify = seen.filter((s) => /identifying the model/.test(s.status));
  const values = [...new Set(identify.map((s) => s.value))];
  const span = identify.length ? identify.at(-1).t - identify[0].t : 0;
  console.log(`identify: ${identify.length} updates over ${span.toFixed(0)} ms, ${values.length} distinct values `
    + `${values[0]} … ${values.at(-1)}; longest pause of the bar in the analysis: ${longestPause(seen).toFixed(0)} ms`);
  assert.ok(values.length >= 5, `the bar took ${values.length} values in "identifying the model": ${values.join(' ')}`);
  // Each axis's fraction only grows, and so does their mean.
  for (let i = 1; i < values.length; i++) assert.ok(values[i] > values[i - 1], values.join(' '));
  // Every stage is named when it starts (the worker's throttle once dropped the start of the
  // filters, which then ran under "identifying the model"), and the bar moves within the
  // filters and the Allan analyses too.
  for (const [stage, least] of [['preparing', 1], ['estimating', 1], ['filtering', 3], ['computing the Allan deviations', 3]]) {
    const during = [...new Set(seen.filter((s) => s.status.includes(`: ${stage}…`)).map((s) => s.value))];
    assert.ok(during.length >= least, `"${stage}": the bar took ${during.length} values (${during.join(' ')})`);
  }
  // After the run every control is live again, and the elapsed time goes.
  const afterRun = await controlStates(page);
  assert.ok(Object.entries(afterRun).every(([id, disabled]) => !disabled || id === 'cancel'), JSON.stringify(afterRun));
  assert.equal(await page.isHidden('#elapsed'), true);
  assert.equal(await page.isHidden('#cancel'), true);
  assert.deepEqual(problems.console, []);
  await page.close();
});

/** The longest time between two changes of the bar's value while the paper's method ran (ms). */
function longestPause(seen) {
  const method = seen.filter((s) => /paper's method/.test(s.status));
  let longest = 0;
  for (let i = 1; i < method.length; i++) {
    if (method[i].value !== method[i - 1].value) continue;
    let j = i;
    while (j < method.length && method[j].value === method[i - 1].value) j++;
    longest = Math.max(longest, (method[Math.min(j, method.length - 1)].t - method[i - 1].t));
    i = j;
  }
  return longest;
}

test('Cancel during a run re-enables the controls, and a drop during a run loads nothing', async () => {
  const { page, problems } = await open(env.base);
  await ready(page);
  await page.setInputFiles('#file', { name: 'rec.csv', mimeType: 'text/csv', buffer: Buffer.from(recordCsv(20_000)) });
  await settled(page);
  // In one task, so that the cancel surely lands while the analysis runs.
  const states = await page.evaluate(() => {
    document.getElementById('run').click();
    const working = { state: document.body.dataset.state, run: document.getElementById('run').disabled,
      cancel: document.getElementById('cancel').disabled || document.getElementById('cancel').hidden };
    // A drop starts nothing while work runs, and says so.
    const data = new DataTransfer();
    data.items.add(new File(['t [s],g [deg/h]\n0,1\n'], 'dropped.csv', { type: 'text/csv' }));
    document.getElementById('drop').dispatchEvent(new DragEvent('drop', { dataTransfer: data, bubbles: true, cancelable: true }));
    working.status = document.getElementById('status').textContent;
    document.getElementById('cancel').click();
    return working;
  });
  assert.equal(states.state, 'working');
  assert.equal(states.run, true);
  assert.equal(states.cancel, false);
  assert.match(states.status, /dropped\.csv was not loaded: work is running/);
  await page.waitForFunction(() => document.body.dataset.state === 'done');
  assert.match(await page.textContent('#table-meta'), /^rec\.csv/);
  assert.ok(Object.entries(await controlStates(page)).every(([id, disabled]) => !disabled || id === 'cancel'));
  assert.deepEqual(problems.console, []);
  await page.close();
});

test('several files dropped at once: the one read and the ones not read are named, in the table and the report', async () => {
  const { page, problems } = await open(env.base);
  await ready(page);
  const csv = recordCsv(20_000);
  await page.evaluate((text) => {
    const data = new DataTransfer();
    data.items.add(new File([text], 'Gyroscope.csv', { type: 'text/csv' }));
    data.items.add(new File([text], 'Accelerometer.csv', { type: 'text/csv' }));
    data.items.add(new File(['x\n1\n'], 'Gravity.csv', { type: 'text/csv' }));
    document.getElementById('drop').dispatchEvent(new DragEvent('drop', { dataTransfer: data, bubbles: true, cancelable: true }));
  }, csv);
  await page.waitForFunction(() => document.body.dataset.state === 'done', null, { timeout: 180_000 });
  assert.match(await page.textContent('#table-meta'), /^Gyroscope\.csv/);
  const first = await page.textContent('#warnings li');
  assert.match(first, /^3 files were dropped; only “Gyroscope\.csv” was read/);
  assert.match(first, /Not read: “Accelerometer\.csv”, “Gravity\.csv”\./);
  const warnings = await page.evaluate(() => window.gyrokit.report.table.warnings);
  assert.equal(warnings[0], first);
  assert.deepEqual(problems.console, []);
  await page.close();
});

test('a share link records the file identity; another file is named before its settings are applied', async () => {
  const csv = recordCsv(20_000);
  const { page, problems } = await open(env.base);
  await ready(page);
  await page.setInputFiles('#file', { name: 'rec.csv', mimeType: 'text/csv', buffer: Buffer.from(csv) });
  await settled(page);
  // A setting the detection would not choose, so that applying the link shows.
  await page.selectOption('#s-method', 'hannan-rissanen');
  await page.click('#run');
  await page.waitForFunction(() => document.body.dataset.state === 'done' && window.gyrokit.settings?.method === 'hannan-rissanen');
  const settings = await page.evaluate(() => window.gyrokit.settings);
  assert.deepEqual(settings.source, { kind: 'file', name: 'rec.csv', bytes: Buffer.byteLength(csv),
    sha256: createHash('sha256').update(csv).digest('hex'), hashed: 'whole' });
  assert.match(await page.textContent('#share .explain'), /never its data/);
  const link = page.url();
  assert.match(decodeURIComponent(link), /"sha256":"[0-9a-f]{64}"/);

  // Opened with a file of the same name and size but another content: the page says so and
  // applies nothing until the user chooses.
  const other = await open(link);
  await ready(other.page);
  assert.match(await other.page.textContent('#status'), /rec\.csv \(\d+\.\d KiB, SHA-256 [0-9a-f]{12}…\).*not its data/);
  const tweaked = recordCsv(20_000, { tweak: true });
  assert.equal(Buffer.byteLength(tweaked), Buffer.byteLength(csv));
  assert.notEqual(tweaked, csv);
  await other.page.setInputFiles('#file', { name: 'rec.csv', mimeType: 'text/csv', buffer: Buffer.from(tweaked) });
  await other.page.waitForFunction(() => document.body.dataset.needs === 'link');
  const warning = await other.page.textContent('#link-check');
  assert.match(warning, /differs in the content \(SHA-256 [0-9a-f]{12}… recorded, [0-9a-f]{12}… loaded\)/, warning);
  assert.doesNotMatch(warning, /the name|the size/, warning);
  assert.equal(await other.page.getAttribute('body', 'data-state'), 'idle');
  assert.equal(await other.page.evaluate(() => window.gyrokit.report), null);
  assert.equal(await other.page.inputValue('#s-method'), 'mle', 'the link settings were applied before the choice');
  await other.page.screenshot({ path: `${shots}link-mismatch-1280.png` });
  await other.page.setViewportSize({ width: 390, height: 844 });
  await other.page.locator('#link-check').scrollIntoViewIfNeeded();
  await other.page.screenshot({ path: `${shots}link-mismatch-390.png` });
  await other.page.setViewportSize({ width: 1280, height: 900 });
  await other.page.click('#link-check button:has-text("Apply the share link")');
  await settled(other.page);
  assert.equal(await other.page.getAttribute('body', 'data-state'), 'done', await other.page.textContent('#error'));
  assert.equal(await other.page.evaluate(() => window.gyrokit.settings.method), 'hannan-rissanen');

  // Opened with the same file: its settings apply at once, and the page says the file matches.
  const same = await open(link);
  await ready(same.page);
  await same.page.setInputFiles('#file', { name: 'rec.csv', mimeType: 'text/csv', buffer: Buffer.from(csv) });
  await same.page.waitForFunction(() => document.body.dataset.state === 'done', null, { timeout: 120_000 });
  assert.match(await same.page.textContent('#link-check'), /is the file of the share link \(name, size, content match; SHA-256 of the whole file\)/);
  assert.equal(await same.page.evaluate(() => window.gyrokit.settings.method), 'hannan-rissanen');
  assert.deepEqual(await same.page.evaluate(() => window.gyrokit.report.fit), await page.evaluate(() => window.gyrokit.report.fit));
  for (const opened of [{ page, problems }, other, same]) {
    assert.deepEqual(opened.problems.console, []);
    await opened.page.close();
  }
});

test('a reimported report fills the form, and its CSV export works (the demo: at once; a file: once loaded)', async () => {
  const { page, problems } = await open(env.base);
  await ready(page);
  await page.click('#demo');
  await settled(page);
  await page.selectOption('#s-guard', 'paper');
  await page.click('#run');
  await page.waitForFunction(() => document.body.dataset.state === 'done' && window.gyrokit.settings?.guard === 'paper');
  const save = async (p, button) => {
    const [download] = await Promise.all([p.waitForEvent('download'), p.click(button)]);
    const path = `${shots}${download.suggestedFilename()}`;
    await download.saveAs(path);
    return { text: await readFile(path, 'utf8'), path };
  };
  const csv = await save(page, '#x-csv');
  const json = await save(page, '#x-json');
  const kalibr = await save(page, '#x-kalibr');

  const fresh = await open(env.base);
  await ready(fresh.page);
  await fresh.page.setInputFiles('#file', json.path);
  await fresh.page.waitForFunction(() => document.body.dataset.state === 'done');
  assert.match(await fresh.page.textContent('#status'), /saved report.*settings are in the form/);
  // The form holds the report's settings.
  assert.equal(await fresh.page.inputValue('#s-rate'), '100');
  assert.equal(await fresh.page.inputValue('#s-guard'), 'paper');
  assert.equal(await fresh.page.inputValue('#s-method'), 'mle');
  assert.equal(await fresh.page.isChecked('#s-columns input[type=checkbox]'), true);
  assert.equal(await fresh.page.inputValue('#s-columns select.unit'), 'deg/h');
  // Every export: the CSV is computed again from the demo record and equals the first one.
  assert.equal(await fresh.page.isDisabled('#x-csv'), false);
  const again = await save(fresh.page, '#x-csv');
  assert.equal(again.text, csv.text);
  // The noise section comes back for the report's axis, and its config export with it.
  const values = (text) => text.split('\n').filter((line) => !line.startsWith('#')).join('\n');
  assert.equal(await fresh.page.isVisible('#noise'), true);
  assert.equal(values((await save(fresh.page, '#x-kalibr')).text), values(kalibr.text));
  const jsonAgain = JSON.parse((await save(fresh.page, '#x-json')).text);
  assert.deepEqual(jsonAgain.report.fit, JSON.parse(json.text).report.fit);
  for (const width of [1280, 390]) {
    await fresh.page.setViewportSize({ width, height: width > 400 ? 900 : 844 });
    await fresh.page.evaluate(() => window.scrollTo(0, 0));
    await fresh.page.screenshot({ path: `${shots}report-reimported-${width}.png` });
    await fresh.page.locator('#settings').screenshot({ path: `${shots}report-reimported-form-${width}.png` });
  }

  // A file's report: the CSV asks for the file, which is checked and analysed with the report's settings.
  const record = recordCsv(20_000);
  await page.setInputFiles('#file', { name: 'rec.csv', mimeType: 'text/csv', buffer: Buffer.from(record) });
  await page.waitForFunction(() => document.body.dataset.state === 'done' && window.gyrokit.settings?.source?.kind === 'file');
  const fileJson = await save(page, '#x-json');
  const fileCsv = await save(page, '#x-csv');
  const third = await open(env.base);
  await ready(third.page);
  await third.page.setInputFiles('#file', fileJson.path);
  await third.page.waitForFunction(() => document.body.dataset.state === 'done');
  assert.match(await third.page.textContent('#status'), /load rec\.csv/);
  assert.equal(await third.page.inputValue('#s-rate'), '100');
  assert.equal(await third.page.getAttribute('#s-columns .column-choice', 'data-column'), 'gyro_z [deg/h]');
  await third.page.click('#x-csv');
  assert.match(await third.page.textContent('#status'), /could not be exported: the report holds no data: load rec\.csv/);
  await third.page.setInputFiles('#file', { name: 'rec.csv', mimeType: 'text/csv', buffer: Buffer.from(record) });
  await third.page.waitForFunction(() => document.body.dataset.state === 'done' && window.gyrokit.settings?.source?.sha256);
  // The same series (the comment on where the rate came from now names the report's link).
  assert.equal(values((await save(third.page, '#x-csv')).text), values(fileCsv.text));
  for (const opened of [{ page, problems }, fresh, third]) {
    assert.deepEqual(opened.problems.console, []);
    await opened.page.close();
  }
});
