// The whole IMU on the page (issue 19) and the logs (issue 20), in headless Chromium: no silent
// guesses (a missing sample rate or unit is asked for, an implausible unit stops the automatic
// start), every gyro and accelerometer axis analysed at once with the noise models first, the
// Kalibr file with all four keys, and ROS 1 bags, MCAP and ULog files through the same flow.
// Needs www/pkg/ (make build).
import { after, before, test } from 'node:test';
import assert from 'node:assert/strict';
import { readFile } from 'node:fs/promises';
import { fileURLToPath } from 'node:url';
import { launch, openPage } from '../../tools/browser.mjs';

const root = fileURLToPath(new URL('../../www/', import.meta.url));
const logs = fileURLToPath(new URL('../data/logs/', import.meta.url));

let server;
let base;
let browser;

before(async () => {
  ({ server, base, browser } = await launch(root));
});

after(async () => {
  await browser?.close();
  server?.close();
});

const open = () => openPage(browser, base, { viewport: { width: 1200, height: 900 } });
const ready = (page) => page.waitForFunction(() => document.getElementById('status').textContent.startsWith('Ready'));
/** Done, failed, or waiting for the user. */
const settled = (page, timeout = 120_000) => page.waitForFunction(
  () => ['done', 'error'].includes(document.body.dataset.state) || document.body.dataset.needs, null, { timeout },
);
const upload = (page, name, text) => page.setInputFiles('#file', { name, mimeType: 'text/csv', buffer: Buffer.from(text) });
const state = (page) => page.evaluate(() => ({
  state: document.body.dataset.state, needs: document.body.dataset.needs ?? null, noise: document.body.dataset.noise ?? null,
  status: document.getElementById('status').textContent, error: document.getElementById('error').textContent,
  checks: document.getElementById('checks').textContent, report: window.gyrokit.report != null,
}));

/** Seeded white noise of density `n` (unit/√Hz) at `rate`, plus a bias: `rows` values. */
function white(rows, rate, n, bias, seed) {
  let s = seed;
  const u = () => ((s = (s * 16807) % 2147483647) / 2147483647);
  const sigma = n * Math.sqrt(rate);
  return Array.from({ length: rows }, () => {
    let g = -6;
    for (let k = 0; k < 12; k++) g += u();
    return bias + sigma * g;
  });
}

const DEG = Math.PI / 180;

test('no time column: the page asks for the sample rate and runs nothing until it has it', async () => {
  const { page, problems } = await open();
  await ready(page);
  const x = white(20_000, 100, (0.5 * DEG) / 60, 0.01, 7);
  await upload(page, 'norate.csv', `gx [rad/s]\n${x.map((v) => v.toPrecision(10)).join('\n')}\n`);
  await settled(page);
  const asked = await state(page);
  assert.equal(asked.state, 'idle', JSON.stringify(asked));
  assert.equal(asked.needs, 'input');
  assert.match(asked.status, /sample rate/);
  assert.equal(asked.report, false);
  assert.match(await page.textContent('#rate-evidence'), /not detected/);
  await page.fill('#s-rate', '100');
  await page.click('#run');
  await page.waitForFunction(() => ['done', 'error'].includes(document.body.dataset.state), null, { timeout: 120_000 });
  const done = await state(page);
  assert.equal(done.state, 'done', JSON.stringify(done));
  const settings = await page.evaluate(() => window.gyrokit.report.settings);
  assert.equal(settings.rate, 100);
  assert.equal(settings.rateUnit, 'rad/s');
  assert.match(await page.textContent('#used'), /sample rate 100 Hz/);
  assert.deepEqual(problems.console, []);
  await page.close();
});

test('a unit the header does not name is asked for, never assumed', async () => {
  const { page, problems } = await open();
  await ready(page);
  const x = white(20_000, 100, (0.5 * DEG) / 60, 0, 9);
  await upload(page, 'nounit.csv', `t,gx\n${x.map((v, i) => `${(i / 100).toFixed(2)},${v.toPrecision(10)}`).join('\n')}\n`);
  await settled(page);
  const asked = await state(page);
  assert.equal(asked.needs, 'input', JSON.stringify(asked));
  assert.match(asked.status, /unit of “gx”/);
  await page.selectOption('.column-choice[data-column="gx"] select.unit', 'rad/s');
  await page.click('#run');
  await page.waitForFunction(() => ['done', 'error'].includes(document.body.dataset.state), null, { timeout: 120_000 });
  assert.equal((await state(page)).state, 'done');
  assert.equal(await page.evaluate(() => window.gyrokit.report.settings.rateUnit), 'rad/s');
  assert.deepEqual(problems.console, []);
  await page.close();
});

test('rad/s values labelled °/h: the page warns and waits for the user (the MTi-G case)', async () => {
  const { page, problems } = await open();
  await ready(page);
  const x = white(20_000, 100, (1.9 * DEG) / 60, 0, 5); // rad/s
  await upload(page, 'mislabelled.csv', `t,gx [deg/h]\n${x.map((v, i) => `${(i / 100).toFixed(2)},${v.toPrecision(10)}`).join('\n')}\n`);
  await settled(page);
  const asked = await state(page);
  assert.equal(asked.needs, 'confirm', JSON.stringify(asked));
  assert.match(asked.checks, /“gx \[deg\/h\]” read as °\/h .* implausible for a gyro; its spread fits °\/s or rad\/s/);
  assert.equal(asked.report, false);
  await page.selectOption('.column-choice[data-column="gx [deg/h]"] select.unit', 'rad/s');
  assert.equal(await page.textContent('#checks'), '');
  await page.click('#run');
  await page.waitForFunction(() => ['done', 'error'].includes(document.body.dataset.state), null, { timeout: 120_000 });
  assert.equal((await state(page)).state, 'done');
  assert.deepEqual(problems.console, []);
  await page.close();
});

test('six axes: every axis analysed, the noise models first, Kalibr with all four keys', async () => {
  const { page, problems } = await open();
  await ready(page);
  const rows = 30_000;
  const rate = 100;
  const g = ['x', 'y', 'z'].map((_, k) => white(rows, rate, 1.888e-4, 0.001 * k, 11 + k));
  const a = ['x', 'y', 'z'].map((_, k) => white(rows, rate, 2.502e-3, k === 2 ? 9.81 : 0.1, 21 + k));
  const header = 't,gyro_x [rad/s],gyro_y [rad/s],gyro_z [rad/s],acc_x [m/s^2],acc_y [m/s^2],acc_z [m/s^2]';
  const lines = Array.from({ length: rows }, (_, i) => [(i / rate).toFixed(2), ...g.map((c) => c[i].toPrecision(10)), ...a.map((c) => c[i].toPrecision(10))].join(','));
  await upload(page, 'imu.csv', `${header}\n${lines.join('\n')}\n`);
  await page.waitForFunction(() => document.body.dataset.noise === 'done' || document.body.dataset.state === 'error' || document.body.dataset.needs,
    null, { timeout: 120_000 });
  const noise = await state(page);
  assert.equal(noise.noise, 'done', JSON.stringify(noise));
  assert.equal(await page.isEnabled('#x-kalibr'), true);
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#x-kalibr')]);
  const yaml = await readFile(await download.path(), 'utf8');
  for (const key of ['gyroscope_noise_density', 'gyroscope_random_walk', 'accelerometer_noise_density', 'accelerometer_random_walk', 'update_rate']) {
    assert.match(yaml, new RegExp(`^${key}:`, 'm'), yaml);
  }
  assert.match(yaml, /^update_rate: 100(\.0)?$/m, yaml);
  assert.match(yaml, /^# sample rate 100 Hz/m, yaml);
  const density = Number(yaml.match(/^gyroscope_noise_density: (\S+)/m)[1]);
  assert.ok(Math.abs(density / 1.888e-4 - 1) < 0.05, `gyroscope_noise_density ${density}`);
  await page.waitForFunction(() => ['done', 'error'].includes(document.body.dataset.state), null, { timeout: 300_000 });
  const done = await state(page);
  assert.equal(done.state, 'done', JSON.stringify(done));
  const reports = await page.evaluate(() => Object.keys(window.gyrokit.reports));
  assert.equal(reports.length, 6, reports.join(', '));
  assert.equal(await page.locator('#noise-charts img').count(), 2);
  assert.deepEqual(problems.console, []);
  await page.close();
});

for (const [file, format, axes] of [['ros1_lz4.bag', 'ROS 1 bag', 6], ['ros1_bz2.bag', 'ROS 1 bag', 6],
  ['ros2_zstd.mcap', 'MCAP log', 6], ['px4.ulg', 'PX4 ULog', 3]]) {
  test(`a log opens through the same flow: ${file}`, async () => {
    const { page, problems } = await open();
    await ready(page);
    await page.setInputFiles('#file', `${logs}${file}`);
    await page.waitForFunction(() => ['done', 'error'].includes(document.body.dataset.state), null, { timeout: 120_000 });
    const done = await state(page);
    assert.equal(done.state, 'done', JSON.stringify(done));
    assert.match(await page.textContent('#table-meta'), new RegExp(`${format}, topic`));
    assert.equal(await page.evaluate(() => Object.keys(window.gyrokit.reports).length), axes);
    assert.match(await page.textContent('#rate-evidence'), /detected from the time column/);
    assert.deepEqual(problems.console, []);
    await page.close();
  });
}
