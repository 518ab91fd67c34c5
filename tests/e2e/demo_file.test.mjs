// "Save as a demo file" (issue 21, point 9), in headless Chromium: the page with the user's own
// record and settings inside, one HTML file that, opened from disk with nothing else, runs the
// same analysis and gives the same numbers to the last bit; written from the served page and
// again from the demo file itself (the offline page writes itself). Needs www/pkg/ (make build).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { stat } from 'node:fs/promises';
import { pathToFileURL } from 'node:url';
import { openPage } from '../../tools/browser.mjs';
import { armaRecordCsv, servedPage, shots } from './harness.mjs';

const env = servedPage();

const settled = (page) => page.waitForFunction(() => ['done', 'error'].includes(document.body.dataset.state)
  && !document.getElementById('status').textContent.startsWith('Loading'), null, { timeout: 180_000 });
/** What a reproduction must give again exactly: the report's numbers and the settings. */
const numbers = (page) => page.evaluate(() => {
  const r = window.gyrokit.report;
  return { fit: r.fit, table1: r.table1, r: r.r, filters: r.filters, allan: r.allan, settings: window.gyrokit.settings };
});

/** Saves the page's demo file to target/e2e/`name`; returns its path. */
async function saveDemoFile(page, name) {
  const [download] = await Promise.all([page.waitForEvent('download', { timeout: 60_000 }), page.click('#x-demo-file')]);
  const path = `${shots}${name}`;
  await download.saveAs(path);
  return path;
}

/** Opens a demo file from disk and waits for its analysis. */
async function openDemoFile(path) {
  const opened = await openPage(env.browser, pathToFileURL(path).href, { origin: 'file://', viewport: { width: 1280, height: 900 } });
  await settled(opened.page);
  assert.equal(await opened.page.getAttribute('body', 'data-state'), 'done', await opened.page.textContent('#error'));
  return opened;
}

test('a demo file reproduces the analysis of the record inside it, opened from disk, to the last bit', async () => {
  const { page, problems } = await openPage(env.browser, env.base, { viewport: { width: 1280, height: 900 } });
  await page.waitForFunction(() => document.getElementById('status').textContent.startsWith('Ready'));
  const csv = armaRecordCsv(20_000, 123456789);
  await page.setInputFiles('#file', { name: 'my-gyro.csv', mimeType: 'text/csv', buffer: Buffer.from(csv) });
  await settled(page);
  assert.equal(await page.getAttribute('body', 'data-state'), 'done', await page.textContent('#error'));
  // A setting the user changed travels too: ρ of the adaptive filter.
  await page.fill('#s-rho', '0.3');
  await page.click('#run');
  await page.waitForFunction(() => document.body.dataset.state === 'done' && window.gyrokit.settings?.rho === 0.3, null, { timeout: 180_000 });
  const original = await numbers(page);
  const first = await saveDemoFile(page, 'my-gyro-demo.html');
  const status = await page.textContent('#demo-file-status');
  assert.match(status, /^Saved \S+-demo\.html \([0-9.]+ MiB: the page/, status);
  console.log(`demo file of a 20 000-row CSV (${(csv.length / 1024).toFixed(0)} KiB): ${(await stat(first)).size} bytes; ${status}`);
  assert.deepEqual(problems.console, []);
  await page.close();

  // Opened from disk: the same numbers, with nothing fetched.
  const opened = await openDemoFile(first);
  assert.deepEqual(await numbers(opened.page), original);
  assert.match(await opened.page.textContent('#link-check'), /is the file of the demo file/);
  assert.deepEqual(opened.problems.foreign, []);
  assert.deepEqual(opened.problems.console, []);
  await opened.page.screenshot({ path: `${shots}demo-file.png` });

  // The demo file writes a demo file of its own record, which gives the same numbers again.
  const second = await saveDemoFile(opened.page, 'my-gyro-demo-again.html');
  await opened.page.close();
  const again = await openDemoFile(second);
  assert.deepEqual(await numbers(again.page), original);
  assert.deepEqual(again.problems.console, []);
  await again.page.close();
});

test('the demo record needs no demo file: the button says why', async () => {
  const { page } = await openPage(env.browser, env.base, { viewport: { width: 1280, height: 900 } });
  await page.waitForFunction(() => document.getElementById('status').textContent.startsWith('Ready'));
  await page.click('#demo');
  await settled(page);
  await page.click('#x-demo-file');
  assert.match(await page.textContent('#demo-file-status'), /the demo record needs no demo file: its share link reproduces it/);
  await page.close();
});
