// A log topic the logger subsampled (PX4's vehicle_imu every 500 ms): the page shows the
// reader's `subsampled:` warning among the table's warnings, marked, and among the checks
// before a run, and waits for the user instead of starting the analysis by itself.
// Needs www/pkg/ (make build).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { fileURLToPath } from 'node:url';
import { openPage } from '../../tools/browser.mjs';
import { servedPage, shots } from './harness.mjs';

const logs = fileURLToPath(new URL('../data/logs/', import.meta.url));

const env = servedPage();

test('a subsampled log topic is shown as such and not analysed unasked', async () => {
  const { page, problems } = await openPage(env.browser, env.base, { viewport: { width: 1200, height: 900 } });
  await page.waitForFunction(() => document.getElementById('status').textContent.startsWith('Ready'));
  await page.setInputFiles('#file', `${logs}px4_logged.ulg`);
  await page.waitForFunction(() => ['done', 'error'].includes(document.body.dataset.state) || document.body.dataset.needs, null, { timeout: 120_000 });
  await page.selectOption('#s-topic', 'vehicle_imu');
  await page.waitForFunction(() => document.getElementById('table-meta').textContent.includes('vehicle_imu')
    && (document.body.dataset.needs || ['done', 'error'].includes(document.body.dataset.state)), null, { timeout: 120_000 });
  assert.equal(await page.evaluate(() => document.body.dataset.needs), 'confirm');
  const marked = await page.$$eval('#warnings li.warn', (items) => items.map((li) => li.textContent));
  assert.equal(marked.length, 1, JSON.stringify(marked));
  assert.match(marked[0], /^subsampled: vehicle_imu's increments .* cover 0\.80 %/);
  assert.match(await page.textContent('#checks'), /subsampled: vehicle_imu/);
  assert.deepEqual(problems.console, []);
  await page.close();
});

// An MCAP whose driver flags the accelerometer as not provided in every message and the gyro in
// 7 of 200 (make_logs.py): read by both workers, the page shows the gyro columns alone, the
// reader's warnings, that every chunk read was checked against its CRC, and the variances the
// driver states.
test('a flagged sensor is left out, and the page says the chunk CRCs were checked', async () => {
  const { page, problems } = await openPage(env.browser, env.base, { viewport: { width: 1200, height: 900 } });
  await page.waitForFunction(() => document.getElementById('status').textContent.startsWith('Ready'));
  await page.setInputFiles('#file', `${logs}ros2_flagged.mcap`);
  await page.waitForFunction(() => document.getElementById('table-meta').textContent.includes('ros2_flagged')
    && (document.body.dataset.needs || ['done', 'error'].includes(document.body.dataset.state)), null, { timeout: 120_000 });
  const meta = await page.textContent('#table-meta');
  assert.match(meta, /193 rows/);
  assert.match(meta, /CRC-32 checked on \d+ chunks/);
  assert.doesNotMatch(meta, /without a CRC|without checking/);
  assert.match(meta, /variances the driver states \(covariance diagonal\): gyro x 1\.000000e-6, y 2\.000000e-6, z 3\.000000e-6 \(rad\/s\)²/);
  const warnings = await page.$$eval('#warnings li', (items) => items.map((li) => li.textContent).join('\n'));
  assert.match(warnings, /every one of its 200 messages flags linear_acceleration as not provided/);
  assert.match(warnings, /7 of its 200 messages flag angular_velocity as not provided/);
  const columns = await page.$$eval('#summary tbody tr', (rows) => rows.map((tr) => tr.cells[0]?.textContent ?? ''));
  assert.ok(!columns.some((c) => /accel/.test(c)), JSON.stringify(columns));
  assert.deepEqual(problems.console, []);
  await page.close();
});

test('a ROS 2 bag in SQLite (.db3, as Humble records it) is read like its MCAP', async () => {
  const { page, problems } = await openPage(env.browser, env.base, { viewport: { width: 1200, height: 900 } });
  await page.waitForFunction(() => document.getElementById('status').textContent.startsWith('Ready'));
  assert.match(await page.getAttribute('#file', 'accept'), /\.db3/);
  await page.setInputFiles('#file', `${logs}ros2_humble.db3`);
  await page.waitForFunction(() => ['done', 'error'].includes(document.body.dataset.state) || document.body.dataset.needs, null, { timeout: 120_000 });
  const state = await page.evaluate(() => ({ state: document.body.dataset.state, needs: document.body.dataset.needs, status: document.getElementById('status').textContent }));
  assert.equal(state.state, 'done', JSON.stringify(state));
  const meta = await page.textContent('#table-meta');
  assert.match(meta, /ros2_humble\.db3: ROS 2 bag \(SQLite\), topic “\/imu0”, 2000 rows/, meta);
  assert.match(meta, /sample rate 400 Hz/, meta);
  const warnings = await page.$$eval('#warnings li', (items) => items.map((li) => li.textContent));
  assert.ok(warnings.some((w) => /stores no message definitions .*standard ROS 2 layout of sensor_msgs\/msg\/Imu/.test(w)), JSON.stringify(warnings));
  assert.equal(await page.evaluate(() => Object.keys(window.gyrokit.reports).length), 6);
  await (await page.$('#table-meta')).scrollIntoViewIfNeeded();
  await page.screenshot({ path: `${shots}logs_db3.png` });
  assert.deepEqual(problems.console, []);
  await page.close();
});
