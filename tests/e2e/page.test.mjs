// End-to-end test of the served page in headless Chromium (Debian's, never a downloaded one):
// upload a CSV through the file input, wait for data-state=done, check the figures shown against
// the file's true mean and variance, then upload a bad CSV and check the error state.
// Needs www/pkg/ built (make build). Screenshots go to target/e2e/.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { writeFile } from 'node:fs/promises';
import { openPage } from '../../tools/browser.mjs';
import { servedPage, shots } from './harness.mjs';


const env = servedPage();

/** A seeded gyro-like record: time at 100 Hz and two axes of biased noise, printed as text. */
function gyroCsv(rows) {
  let state = 12345;
  const uniform = () => {
    state = (state * 16807) % 2147483647;
    return state / 2147483647;
  };
  const lines = ['time [s],Gyro X [deg/h],Gyro Y [deg/h]'];
  for (let i = 0; i < rows; i++) {
    const gx = 1000 + (uniform() - 0.5) * 3;
    const gy = -2.5 + (uniform() + uniform() - 1) * 0.01;
    lines.push(`${(i / 2).toFixed(1)},${gx.toPrecision(12)},${gy.toPrecision(12)}`);
  }
  return `${lines.join('\n')}\n`;
}

/** Mean and variance (n - 1) of each column, computed here from the text, independently. */
function trueStats(csv) {
  const [header, ...rows] = csv.trim().split('\n');
  const names = header.split(',');
  const values = names.map((_, j) => rows.map((row) => Number(row.split(',')[j])));
  return names.map((name, j) => {
    const x = values[j];
    const mean = x.reduce((s, v) => s + v, 0) / x.length;
    const variance = x.reduce((s, v) => s + (v - mean) ** 2, 0) / (x.length - 1);
    return { name, mean, variance };
  });
}

/** Opens the page at 1100 × 800, recording problems (tools/browser.mjs), once it is ready. */
async function openReady() {
  const opened = await openPage(env.browser, env.base, { viewport: { width: 1100, height: 800 } });
  await opened.page.waitForFunction(() => document.getElementById('status').textContent.startsWith('Ready'));
  return opened;
}

const relative = (a, b) => Math.abs(a - b) / Math.max(Math.abs(b), 1e-300);

test('a CSV chosen in the file input shows its true mean and variance', async () => {
  const { page, problems } = await openReady();
  assert.equal(await page.getAttribute('body', 'data-state'), 'idle');
  const csv = gyroCsv(500);
  await page.setInputFiles('#file', { name: 'gyro.csv', mimeType: 'text/csv', buffer: Buffer.from(csv) });
  await page.waitForSelector('body[data-state="done"]');

  for (const { name, mean, variance } of trueStats(csv)) {
    const row = page.locator(`tr[data-column="${name}"]`);
    for (const [field, truth] of [['mean', mean], ['variance', variance]]) {
      const cell = row.locator(`td[data-field="${field}"]`);
      const shown = Number(await cell.textContent());
      const exact = Number(await cell.getAttribute('data-value'));
      assert.ok(relative(shown, truth) < 1e-6, `${name} ${field}: shown ${shown}, true ${truth}`);
      assert.ok(relative(exact, truth) < 1e-10, `${name} ${field}: value ${exact}, true ${truth}`);
    }
  }
  const meta = await page.textContent('#table-meta');
  assert.match(meta, /500 rows/);
  assert.match(meta, /sample rate 2 Hz/);
  const report = await page.evaluate(() => window.gyrokit.report);
  assert.equal(report.table.rows, 500);
  assert.deepEqual(report.table.columns, ['time [s]', 'Gyro X [deg/h]', 'Gyro Y [deg/h]']);

  // Choosing the same file from disk twice (after editing it, say) loads it twice.
  const onDisk = `${shots}same.csv`;
  await writeFile(onDisk, csv);
  for (let i = 0; i < 2; i++) {
    await page.evaluate(() => { window.previousReport = window.gyrokit.report; });
    await page.setInputFiles('#file', onDisk);
    await page.waitForFunction(() => window.gyrokit.report !== window.previousReport
      && document.body.dataset.state === 'done', null, { timeout: 5000 });
  }

  await page.screenshot({ path: `${shots}page-done.png`, fullPage: true });
  assert.deepEqual(problems.console, []);
  assert.deepEqual(problems.foreign, []);
  await page.close();
});

test('a bad CSV sets the error state, names the line, and keeps what was shown', async () => {
  const { page, problems } = await openReady();
  await page.setInputFiles('#file', { name: 'good.csv', mimeType: 'text/csv', buffer: Buffer.from(gyroCsv(500)) });
  await page.waitForSelector('body[data-state="done"]');

  const bad = 'time,gx\n0.00,1.5\n0.01,1.7\n0.02,1,7\n';
  await page.setInputFiles('#file', { name: 'bad.csv', mimeType: 'text/csv', buffer: Buffer.from(bad) });
  await page.waitForSelector('body[data-state="error"]');
  const message = await page.textContent('#error');
  assert.match(message, /bad\.csv/);
  assert.match(message, /line 4/);

  const badCell = 'gx,gy\n1,2\n3,abc\n';
  await page.setInputFiles('#file', { name: 'cell.csv', mimeType: 'text/csv', buffer: Buffer.from(badCell) });
  await page.waitForFunction(() => document.getElementById('error').textContent.includes('cell.csv'));
  assert.match(await page.textContent('#error'), /line 3, column 2 \(gy\).*"abc"/);
  assert.equal(await page.getAttribute('body', 'data-state'), 'error');

  // The table of the good file is still there.
  assert.equal(await page.locator('tr[data-column="Gyro X [deg/h]"]').count(), 1);
  assert.equal(await page.evaluate(() => window.gyrokit.report.table.rows), 500);
  await page.screenshot({ path: `${shots}page-error.png`, fullPage: true });
  assert.deepEqual(problems.console, []);
  assert.deepEqual(problems.foreign, []);
  await page.close();
});
