// A share link, a saved report and a demo file carry the reader options the record was read
// with (a log's topic, a delimiter chosen on the page), in headless Chromium: opened with the
// same file, they read it so again and give the same numbers; a link whose topic the file does
// not have is refused, naming the topic, and nothing falls back to another IMU in silence.
// Needs www/pkg/ (make build). Screenshots go to target/e2e/.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFile } from 'node:fs/promises';
import { fileURLToPath, pathToFileURL } from 'node:url';
import { openPage } from '../../tools/browser.mjs';
import { seededNormal, servedPage, shots } from './harness.mjs';

const env = servedPage();
const log = fileURLToPath(new URL('../data/logs/px4_logged.ulg', import.meta.url));

const open = (url) => openPage(env.browser, url, { origin: env.base, viewport: { width: 1280, height: 900 } });
const ready = (page) => page.waitForFunction(() => document.getElementById('status').textContent.startsWith('Ready'));
const settled = (page) => page.waitForFunction(() => ['done', 'error', 'idle'].includes(document.body.dataset.state), null, { timeout: 120_000 });
const meta = (page) => page.textContent('#table-meta');
const raw = (page) => page.evaluate(() => window.gyrokit.report?.raw ?? null);
const save = async (page, button) => {
  const [download] = await Promise.all([page.waitForEvent('download'), page.click(button)]);
  const path = `${shots}${download.suggestedFilename()}`;
  await download.saveAs(path);
  return path;
};

/** Opens `link` in a fresh page with `file`: it must reach done with the raw statistics of the
 * page `first` shows; both pages are then closed, with no console error. */
async function sameFromLink(link, file, first) {
  const again = await open(env.base + link);
  await ready(again.page);
  await again.page.setInputFiles('#file', file);
  await again.page.waitForFunction(() => ['done', 'error'].includes(document.body.dataset.state) && window.gyrokit.report !== undefined, null, { timeout: 120_000 });
  assert.equal(await again.page.getAttribute('body', 'data-state'), 'done', await again.page.textContent('#error'));
  assert.deepEqual(await raw(again.page), await raw(first.page));
  for (const opened of [first, again]) {
    assert.deepEqual(opened.problems.console, []);
    await opened.page.close();
  }
}

/** The px4 log analysed on its second IMU, `sensor_combined:1` (the default is `sensor_combined`). */
async function analysedOnSecondImu() {
  const opened = await open(env.base);
  const { page } = opened;
  await ready(page);
  await page.setInputFiles('#file', log);
  await settled(page);
  assert.match(await meta(page), /topic “sensor_combined”/, 'the default topic');
  await page.selectOption('#s-topic', 'sensor_combined:1');
  await page.waitForFunction(() => document.getElementById('table-meta').textContent.includes('sensor_combined:1'), null, { timeout: 60_000 });
  await settled(page);
  if (await page.getAttribute('body', 'data-state') !== 'done') await page.click('#run');
  await page.waitForFunction(() => document.body.dataset.state === 'done' && window.gyrokit.report, null, { timeout: 120_000 });
  return opened;
}

test('a log read on a non-default topic: its link and its report read that topic again, and say the same numbers', async () => {
  const first = await analysedOnSecondImu();
  const settings = await first.page.evaluate(() => window.gyrokit.settings);
  assert.deepEqual(settings.reader, { topic: 'sensor_combined:1' });
  const expected = await raw(first.page);
  const link = await first.page.getAttribute('#share-link', 'href');
  assert.match(decodeURIComponent(link), /"reader":\{"topic":"sensor_combined:1"\}/);

  // The link, with the same file: read on sensor_combined:1, the same numbers.
  const again = await open(env.base + link);
  await ready(again.page);
  await again.page.setInputFiles('#file', log);
  await again.page.waitForFunction(() => document.body.dataset.state === 'done' && window.gyrokit.report, null, { timeout: 120_000 });
  assert.match(await meta(again.page), /topic “sensor_combined:1”/);
  assert.equal(await again.page.inputValue('#s-topic'), 'sensor_combined:1');
  assert.match(await again.page.textContent('#link-check'), /is the file of the share link/);
  assert.deepEqual(await raw(again.page), expected);

  // The saved report, reopened, then its file loaded: the same topic, the same numbers.
  const report = await save(first.page, '#x-json');
  assert.deepEqual(JSON.parse(await readFile(report, 'utf8')).settings.reader, { topic: 'sensor_combined:1' });
  const reopened = await open(env.base);
  await ready(reopened.page);
  await reopened.page.setInputFiles('#file', report);
  await reopened.page.waitForFunction(() => document.body.dataset.state === 'done');
  await reopened.page.setInputFiles('#file', log);
  await reopened.page.waitForFunction(() => document.body.dataset.state === 'done' && window.gyrokit.settings?.source?.sha256
    && /is the file of the report/.test(document.getElementById('link-check').textContent), null, { timeout: 120_000 });
  assert.match(await meta(reopened.page), /topic “sensor_combined:1”/);
  assert.deepEqual(await raw(reopened.page), expected);

  // A link of an older page (no reader options) reads the default topic, as it always did.
  const older = JSON.parse(decodeURIComponent(link.slice(1)));
  delete older.reader;
  const old = await open(`${env.base}#${encodeURIComponent(JSON.stringify(older))}`);
  await ready(old.page);
  await old.page.setInputFiles('#file', log);
  await old.page.waitForFunction(() => document.body.dataset.state === 'done' && window.gyrokit.report, null, { timeout: 120_000 });
  assert.match(await meta(old.page), /topic “sensor_combined”,/);
  for (const opened of [first, again, reopened, old]) {
    assert.deepEqual(opened.problems.console, []);
    await opened.page.close();
  }
});

test('a demo file of a log read on a non-default topic analyses that topic again', async () => {
  const first = await analysedOnSecondImu();
  const path = await save(first.page, '#x-demo-file');
  const opened = await openPage(env.browser, pathToFileURL(path).href, { origin: 'file://', viewport: { width: 1280, height: 900 } });
  await opened.page.waitForFunction(() => ['done', 'error'].includes(document.body.dataset.state) && window.gyrokit.report, null, { timeout: 180_000 });
  assert.equal(await opened.page.getAttribute('body', 'data-state'), 'done', await opened.page.textContent('#error'));
  assert.match(await meta(opened.page), /topic “sensor_combined:1”/);
  assert.deepEqual(await raw(opened.page), await raw(first.page));
  for (const page of [first, opened]) {
    assert.deepEqual(page.problems.console, []);
    await page.page.close();
  }
});

test('a link whose topic the file does not have is refused, naming the topic; the file can then be read without it', async () => {
  const first = await analysedOnSecondImu();
  const linked = JSON.parse(decodeURIComponent((await first.page.getAttribute('#share-link', 'href')).slice(1)));
  linked.reader = { topic: 'sensor_combined:7' };
  const { page, problems } = await open(`${env.base}#${encodeURIComponent(JSON.stringify(linked))}`);
  await ready(page);
  await page.setInputFiles('#file', log);
  await page.waitForFunction(() => document.body.dataset.state === 'error', null, { timeout: 120_000 });
  const error = await page.textContent('#error');
  assert.match(error, /px4_logged\.ulg could not be read as the share link says \(topic “sensor_combined:7”\)/, error);
  assert.match(error, /The share link's settings are not applied/, error);
  assert.equal(await page.evaluate(() => window.gyrokit.report), null, 'nothing was analysed');
  assert.match(await page.textContent('#link-check'), /read with topic “sensor_combined:7”/);
  await page.screenshot({ path: `${shots}link-topic-missing-1280.png` });
  await page.click('#link-check button');
  await page.waitForFunction(() => document.body.dataset.state === 'done' && window.gyrokit.report, null, { timeout: 120_000 });
  assert.match(await meta(page), /topic “sensor_combined”,/);
  assert.equal(await page.isHidden('#link-check'), true);
  assert.deepEqual(problems.console, []);
  assert.deepEqual(first.problems.console, []);
  await page.close();
  await first.page.close();
});

test('a file read as two columns on the page: its link reads it so again', async () => {
  const normal = seededNormal(17);
  const csv = Array.from({ length: 3000 }, (_, i) => `${9 + (i % 3) - 1},${String(Math.floor(5000 + 1500 * normal())).padStart(4, '0')}`).join('\n') + '\n';
  const file = { name: 'comma.csv', mimeType: 'text/csv', buffer: Buffer.from(csv) };
  const { page, problems } = await open(env.base);
  await ready(page);
  await page.setInputFiles('#file', file);
  await page.waitForFunction(() => document.body.dataset.state === 'error');
  await page.click('#link-check button:has-text("Read it as two columns")');
  await page.waitForFunction(() => document.body.dataset.state === 'idle' && document.querySelector('.column-choice[data-column="col2"]'));
  await page.fill('#s-rate', '100');
  await page.uncheck('.column-choice[data-column="col1"] input[type=checkbox]');
  await page.selectOption('.column-choice[data-column="col2"] select.role', 'gyro');
  await page.selectOption('.column-choice[data-column="col2"] select.unit', 'deg/h');
  await page.click('#run');
  await page.waitForFunction(() => document.body.dataset.state === 'done' && window.gyrokit.report, null, { timeout: 120_000 });
  assert.deepEqual(await page.evaluate(() => window.gyrokit.settings.reader), { delimiter: ',' });
  const link = await page.getAttribute('#share-link', 'href');

  await sameFromLink(link, file, { page, problems });
});

test('a CSV with a bad cell: the page offers to skip the bad rows, says which, and the link skips them again', async () => {
  const normal = seededNormal(23);
  const lines = Array.from({ length: 20_000 }, (_, i) => `${(i / 100).toFixed(2)},${(1e-3 * normal()).toPrecision(8)}`);
  lines[5000] = '50.00,NaN'; // a logger's dropout
  lines[9000] = '90.00,'; // an empty cell
  const file = { name: 'dropouts.csv', mimeType: 'text/csv', buffer: Buffer.from(`t [s],gyro_x [rad/s]\n${lines.join('\n')}\n`) };
  const { page, problems } = await open(env.base);
  await ready(page);
  await page.setInputFiles('#file', file);
  await page.waitForFunction(() => document.body.dataset.state === 'error');
  assert.match(await page.textContent('#error'), /CSV line 5002, column 2 \(gyro_x \[rad\/s\]\): expected a number, found "NaN"/);
  await page.click('#link-check button:has-text("Skip the bad rows")');
  // The stamps show the gaps the skipped rows leave: no rate is derived, the user gives it.
  await page.waitForFunction(() => document.body.dataset.needs === 'input', null, { timeout: 60_000 });
  assert.match(await page.textContent('#warnings'), /skipped 2 bad rows \(lines 5002, 9002\)/);
  assert.match(await page.textContent('#warnings'), /has gaps .* at rows 5001, 9000; no sample rate was derived/);
  await page.fill('#s-rate', '100');
  await page.click('#run');
  await page.waitForFunction(() => document.body.dataset.state === 'done' && window.gyrokit.report, null, { timeout: 120_000 });
  assert.equal((await raw(page)).n, 19_998);
  assert.equal((await page.evaluate(() => window.gyrokit.settings.reader)).onBadRow, 'skip');
  const link = await page.getAttribute('#share-link', 'href');
  await sameFromLink(link, file, { page, problems });
});
