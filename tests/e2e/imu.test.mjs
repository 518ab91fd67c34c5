// The whole IMU on the page (issue 19) and the logs (issue 20), in headless Chromium: no silent
// guesses (a missing sample rate or unit is asked for, an implausible unit stops the automatic
// start), every gyro and accelerometer axis analysed at once with the noise models first, the
// Kalibr file with all four keys, and ROS 1 bags, MCAP and ULog files through the same flow.
// Needs www/pkg/ (make build).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFile } from 'node:fs/promises';
import { fileURLToPath } from 'node:url';
import { openPage } from '../../tools/browser.mjs';
import { servedPage } from './harness.mjs';

const logs = fileURLToPath(new URL('../data/logs/', import.meta.url));

const env = servedPage();

const open = () => openPage(env.browser, env.base, { viewport: { width: 1200, height: 900 } });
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

/** Seeded white noise of density `n` (unit/√Hz) at `rate`, plus a bias that starts at `bias`
 * and walks with density `k` (unit/s/√Hz; 0: constant): `rows` values. */
function white(rows, rate, n, bias, seed, k = 0) {
  let s = seed;
  const u = () => ((s = (s * 16807) % 2147483647) / 2147483647);
  const gauss = () => {
    let g = -6;
    for (let j = 0; j < 12; j++) g += u();
    return g;
  };
  const sigma = n * Math.sqrt(rate);
  const step = k / Math.sqrt(rate);
  let b = bias;
  return Array.from({ length: rows }, () => {
    b += step * gauss();
    return b + sigma * gauss();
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
  await upload(page, 'nounit.csv', `t [s],gx\n${x.map((v, i) => `${(i / 100).toFixed(2)},${v.toPrecision(10)}`).join('\n')}\n`);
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

test('stamps whose unit nothing names: the page asks for the unit, shows what each gives, and the link keeps the choice', async () => {
  const { page, problems } = await open();
  await ready(page);
  // Integer ms stamps at 1 kHz under a bare `t` (the review's case: read as seconds, 1 Hz).
  const x = white(20_000, 1000, (0.5 * DEG) / 60, 0, 13);
  const a = white(20_000, 1000, 2.5e-3, 9.81, 14);
  const text = `t,gyro_x [deg/s],acc_z [m/s^2]\n${x.map((v, i) => `${i},${(v / DEG).toPrecision(10)},${a[i].toPrecision(10)}`).join('\n')}\n`;
  await upload(page, 'ms.csv', text);
  await settled(page);
  const asked = await state(page);
  assert.equal(asked.needs, 'input', JSON.stringify(asked));
  assert.match(asked.status, /unit of the time column “t”/);
  assert.equal(asked.report, false);
  assert.equal(await page.isVisible('#s-timeunit'), true);
  assert.equal(await page.inputValue('#s-rate'), '');
  assert.match(await page.textContent('#table-meta'), /sample rate not known/);
  const evidence = await page.textContent('#time-unit-evidence');
  assert.match(evidence, /names no unit: its mean step is 1 as written; in s: 1 Hz, in ms: 1000 Hz, in µs: 1000000 Hz, in ns: 1\.000000e\+9 Hz/);
  await page.selectOption('#s-timeunit', 'ms');
  assert.equal(await page.inputValue('#s-rate'), '1000');
  assert.match(await page.textContent('#rate-evidence'), /stamps in ms \(your choice\): mean step 1 ms, 1000 Hz/);
  await page.click('#run');
  await page.waitForFunction(() => document.body.dataset.noise === 'done' || document.body.dataset.state === 'error', null, { timeout: 120_000 });
  assert.equal(await page.evaluate(() => document.body.dataset.noise), 'done', (await state(page)).error);
  await page.waitForFunction(() => ['done', 'error'].includes(document.body.dataset.state), null, { timeout: 300_000 });
  const settings = await page.evaluate(() => window.gyrokit.settings);
  assert.equal(settings.rate, 1000);
  assert.equal(settings.timeUnit, 'ms');
  assert.match(await page.textContent('#used'), /sample rate 1000 Hz \(from the time column “t”, stamps in ms \(your choice\)/);
  // The link (its hash) on the same file: the unit is the link's, nothing is asked.
  const hash = await page.evaluate(() => location.hash);
  await page.close();
  const again = await openPage(env.browser, `${env.base}${hash}`, { origin: env.base, viewport: { width: 1200, height: 900 } });
  await ready(again.page);
  await upload(again.page, 'ms.csv', text);
  await again.page.waitForFunction(() => document.body.dataset.noise === 'done' || document.body.dataset.state === 'error' || document.body.dataset.needs,
    null, { timeout: 120_000 });
  assert.equal(await again.page.evaluate(() => document.body.dataset.needs ?? null), null, JSON.stringify(await state(again.page)));
  assert.equal(await again.page.inputValue('#s-timeunit'), 'ms');
  assert.equal(await again.page.inputValue('#s-rate'), '1000');
  assert.deepEqual(problems.console, []);
  assert.deepEqual(again.problems.console, []);
  await again.page.close();
});

test('the file\'s name reaches the reader: Sensor Logger\'s bare z, y, x in Gyroscope.csv are gyro axes', async () => {
  const { page, problems } = await open();
  await ready(page);
  const x = white(3000, 100, 1e-3, 0, 17);
  const first = 1698312345123456789n;
  const lines = x.map((v, i) => `${first + BigInt(i) * 10_000_000n},${(i / 100).toFixed(2)},${v.toPrecision(8)},${(-v).toPrecision(8)},${(2 * v).toPrecision(8)}`);
  await upload(page, 'Gyroscope.csv', `time,seconds_elapsed,z,y,x\n${lines.join('\n')}\n`);
  await settled(page);
  for (const axis of ['x', 'y', 'z']) {
    assert.equal(await page.inputValue(`.column-choice[data-column="${axis}"] select.role`), 'gyro', axis);
  }
  assert.deepEqual(problems.console, []);
  await page.close();
});

test('rad/s values labelled °/h: the page warns and waits for the user (the MTi-G case)', async () => {
  const { page, problems } = await open();
  await ready(page);
  const x = white(20_000, 100, (1.9 * DEG) / 60, 0, 5); // rad/s
  await upload(page, 'mislabelled.csv', `t [s],gx [deg/h]\n${x.map((v, i) => `${(i / 100).toFixed(2)},${v.toPrecision(10)}`).join('\n')}\n`);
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
  // The simulator's white densities, and random walks large enough for 300 s to show them
  // (crossing the white noise near τ = 5 s, τ = √3·N/K).
  const g = ['x', 'y', 'z'].map((_, k) => white(rows, rate, 1.888e-4, 0.001 * k, 11 + k, 6.5e-5));
  const a = ['x', 'y', 'z'].map((_, k) => white(rows, rate, 2.502e-3, k === 2 ? 9.81 : 0.1, 21 + k, 8.7e-4));
  const header = 't [s],gyro_x [rad/s],gyro_y [rad/s],gyro_z [rad/s],acc_x [m/s^2],acc_y [m/s^2],acc_z [m/s^2]';
  const lines = Array.from({ length: rows }, (_, i) => [(i / rate).toFixed(2), ...g.map((c) => c[i].toPrecision(10)), ...a.map((c) => c[i].toPrecision(10))].join(','));
  await upload(page, 'imu.csv', `${header}\n${lines.join('\n')}\n`);
  await page.waitForFunction(() => document.body.dataset.noise === 'done' || document.body.dataset.state === 'error' || document.body.dataset.needs,
    null, { timeout: 120_000 });
  const noise = await state(page);
  assert.equal(noise.noise, 'done', JSON.stringify(noise));
  assert.equal(await page.isEnabled('#x-kalibr'), true);
  for (const column of ['gyro_x [rad/s]', 'acc_z [m/s^2]']) {
    const evidence = await page.textContent(`.column-choice[data-column="${column}"] .evidence`);
    assert.match(evidence, /^detected: (gyro|accelerometer) [xz]; unit (rad\/s|m\/s²) from the header$/, evidence);
  }
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#x-kalibr')]);
  const yaml = await readFile(await download.path(), 'utf8');
  for (const key of ['gyroscope_noise_density', 'gyroscope_random_walk', 'accelerometer_noise_density', 'accelerometer_random_walk', 'update_rate']) {
    assert.match(yaml, new RegExp(`^${key}:`, 'm'), yaml);
  }
  assert.match(yaml, /^update_rate: 100(\.0)?(\s|$)/m, yaml);
  assert.match(yaml, /^# sample rate 100 Hz/m, yaml);
  const density = Number(yaml.match(/^gyroscope_noise_density: (\S+)/m)[1]);
  assert.ok(Math.abs(density / 1.888e-4 - 1) < 0.05, `gyroscope_noise_density ${density}`);
  // The other filters' files, each with its keys, its convention and the values used.
  const config = async (button, keys) => {
    const [file] = await Promise.all([page.waitForEvent('download'), page.click(button)]);
    const text = await readFile(await file.path(), 'utf8');
    for (const key of keys) assert.match(text, new RegExp(`^(\\s*|param set )${key}\\b`, 'm'), `${button}: ${key}\n${text}`);
    assert.match(text, /^# sample rate 100 Hz/m, text);
    assert.match(text, /continuous|discrete/i, text);
    return text;
  };
  await config('#x-openvins', ['gyroscope_noise_density', 'accelerometer_random_walk']);
  await config('#x-vins', ['acc_n', 'gyr_n', 'acc_w', 'gyr_w']);
  const px4 = await config('#x-px4', ['EKF2_GYR_NOISE', 'EKF2_ACC_NOISE']);
  // EKF2 takes N/√dt with dt = 10 ms by default.
  const gyrNoise = Number(px4.match(/^param set EKF2_GYR_NOISE (\S+)/m)[1]);
  assert.ok(Math.abs(gyrNoise / (density / Math.sqrt(0.01)) - 1) < 1e-3, `EKF2_GYR_NOISE ${gyrNoise} for N ${density}`);
  await config('#x-gm', []);
  // An inflation factor is applied and said.
  await page.fill('#s-inflation', '2');
  const [inflated] = await Promise.all([page.waitForEvent('download'), page.click('#x-kalibr')]);
  const twice = await readFile(await inflated.path(), 'utf8');
  const d2 = Number(twice.match(/^gyroscope_noise_density: (\S+)/m)[1]);
  assert.ok(Math.abs(d2 / (2 * density) - 1) < 1e-3, `inflated ${d2} vs ${density}`);
  assert.match(twice, /inflat/i);
  await page.fill('#s-inflation', '0.5');
  await page.click('#x-kalibr');
  assert.match(await page.textContent('#kalibr'), /inflation factor must be a number ≥ 1/);
  await page.waitForFunction(() => ['done', 'error'].includes(document.body.dataset.state), null, { timeout: 300_000 });
  const done = await state(page);
  assert.equal(done.state, 'done', JSON.stringify(done));
  const reports = await page.evaluate(() => Object.keys(window.gyrokit.reports));
  assert.equal(reports.length, 6, reports.join(', '));
  assert.equal(await page.locator('#noise-charts img').count(), 2);
  assert.deepEqual(problems.console, []);
  await page.close();
});

test('a dead axis (no fit) beside a live one: the noise models finish, and each config names the axis left out', async () => {
  const { page, problems } = await open();
  await ready(page);
  const rate = 100;
  const rows = 30_000;
  const g = white(rows, rate, 1e-4, 0.001, 41);
  const lines = Array.from({ length: rows }, (_, i) => `${(i / rate).toFixed(2)},${g[i].toPrecision(10)},0.001`);
  await upload(page, 'dead.csv', `t [s],gyro_x [rad/s],gyro_y [rad/s]\n${lines.join('\n')}\n`);
  // Before, the Allan chart refused the dead axis's `fitted: null` and the page stopped there.
  await page.waitForFunction(() => document.body.dataset.noise === 'done' || document.body.dataset.state === 'error', null, { timeout: 120_000 });
  assert.equal(await page.evaluate(() => document.body.dataset.noise), 'done', await page.textContent('#error'));
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#x-kalibr')]);
  const yaml = await readFile(await download.path(), 'utf8');
  assert.match(yaml, /^# WARNING: gyro axis 2 \(gyro_y \[rad\/s\]\): no fit \(.+\); the values below exclude it$/m, yaml);
  const density = Number(yaml.match(/^gyroscope_noise_density: (\S+)/m)[1]);
  assert.ok(Math.abs(density / 1e-4 - 1) < 0.05, `gyroscope_noise_density ${density}`);
  // The paper's method cannot run on the dead axis; the live one's results come all the same,
  // and the dead one is named with its error (before, it stopped every axis's method).
  await settled(page);
  const after = await state(page);
  assert.equal(after.state, 'done', JSON.stringify(after));
  const { reports, failures } = await page.evaluate(() => ({
    reports: Object.keys(window.gyrokit.reports), failures: window.gyrokit.failures,
  }));
  assert.deepEqual(reports, ['gyro_x [rad/s]']);
  assert.deepEqual(Object.keys(failures), ['gyro_y [rad/s]']);
  assert.match(failures['gyro_y [rad/s]'], /constant/);
  assert.ok(await page.isVisible('#method-failed'));
  assert.match(await page.textContent('#method-failed'), /could not run on “gyro_y \[rad\/s\]” \(.*constant.*\)/);
  assert.match(after.status, /failed on 1 axis/);
  assert.ok(await page.isVisible('#allan-plot'));
  assert.deepEqual(problems.console, []);
  await page.close();
});

test('angle increments (Δθ per sample) are detected, analysed as rates and said so', async () => {
  const { page, problems } = await open();
  await ready(page);
  const rows = 40_000;
  const rate = 200;
  // Δθ = rate sample / rate: the simulator's gyro density with a random walk, integrated per sample.
  const g = ['x', 'y', 'z'].map((_, k) => white(rows, rate, 1.888e-4, 0.002 * k, 31 + k, 6.5e-5).map((w) => w / rate));
  const header = 'timestamp [s],dtheta_x [rad],dtheta_y [rad],dtheta_z [rad]';
  const lines = Array.from({ length: rows }, (_, i) => [(i / rate).toFixed(3), ...g.map((c) => c[i].toPrecision(10))].join(','));
  await upload(page, 'increments.csv', `${header}\n${lines.join('\n')}\n`);
  await page.waitForFunction(() => document.body.dataset.noise === 'done' || document.body.dataset.state === 'error' || document.body.dataset.needs,
    null, { timeout: 120_000 });
  const noise = await state(page);
  assert.equal(noise.noise, 'done', JSON.stringify(noise));
  assert.equal(await page.inputValue('.column-choice[data-column="dtheta_x [rad]"] select.unit'), 'rad');
  // The evidence says where the unit came from and that the column is an increment, and
  // nothing else (a unit the page uses is never called one it cannot use).
  const evidence = await page.textContent('.column-choice[data-column="dtheta_x [rad]"] .evidence');
  assert.equal(evidence, 'detected: gyro x; unit Δθ in rad per sample from the header; analysed as the rate Δ × the sample rate');
  assert.doesNotMatch(evidence, /cannot use/, evidence);
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#x-kalibr')]);
  const yaml = await readFile(await download.path(), 'utf8');
  assert.match(yaml, /Δθ in rad per sample, analysed as the rate Δ × 200 Hz in rad\/s/, yaml);
  const density = Number(yaml.match(/^gyroscope_noise_density: (\S+)/m)[1]);
  assert.ok(Math.abs(density / 1.888e-4 - 1) < 0.05, `gyroscope_noise_density ${density}`);
  assert.deepEqual(problems.console, []);
  await page.close();
});

for (const [file, format, axes, gap] of [['ros1_lz4.bag', 'ROS 1 bag', 6, true], ['ros1_bz2.bag', 'ROS 1 bag', 6, true],
  ['ros2_zstd.mcap', 'MCAP log', 6, false], ['px4.ulg', 'PX4 ULog', 3, false]]) {
  test(`a log opens through the same flow: ${file}`, async () => {
    const { page, problems } = await open();
    await ready(page);
    await page.setInputFiles('#file', `${logs}${file}`);
    await settled(page);
    if (gap) {
      // The bags have a dropped message: no rate is derived, the median step's is offered.
      assert.equal((await state(page)).needs, 'input');
      assert.match(await page.textContent('#rate-evidence'), /median step gives 400 Hz/);
      await page.click('#use-median-rate');
      assert.match(await page.textContent('#rate-evidence'), /from the median step of the stamps, chosen by you/);
      await page.click('#run');
    }
    await page.waitForFunction(() => ['done', 'error'].includes(document.body.dataset.state), null, { timeout: 120_000 });
    const done = await state(page);
    assert.equal(done.state, 'done', JSON.stringify(done));
    assert.match(await page.textContent('#table-meta'), new RegExp(`${format}, topic`));
    assert.equal(await page.evaluate(() => Object.keys(window.gyrokit.reports).length), axes);
    assert.match(await page.textContent('#rate-evidence'), gap ? /median step/ : /detected from the time column/);
    // Each sensor's Allan chart is shown at the size it was drawn (gyros and accelerometers side
    // by side: drawn at the page's width, they were shown at half scale, their text at 5 px).
    const scales = await page.$$eval('#noise-charts img.chart', (images) => images.map((i) => (i.naturalWidth > 0 ? i.getBoundingClientRect().width / i.naturalWidth : 0)));
    assert.equal(scales.length, axes === 6 ? 2 : 1);
    for (const scale of scales) assert.ok(scale > 0.85, `an Allan chart shown at ${scale.toFixed(2)} of its drawn size`);
    // A ROS log's Kalibr file names the topic read, not the placeholder.
    if (format !== 'PX4 ULog') {
      const [download] = await Promise.all([page.waitForEvent('download'), page.click('#x-kalibr')]);
      const yaml = await readFile(await download.path(), 'utf8');
      const topic = await page.evaluate(() => window.gyrokit.settings.reader?.topic);
      assert.ok(topic, 'the topic read');
      assert.match(yaml, new RegExp(`^rostopic: ${topic}\\s*$`, 'm'), yaml);
    }
    assert.deepEqual(problems.console, []);
    await page.close();
  });
}

// A ROS bag or MCAP is read by the two workers side by side, each a share of its chunks: the
// table the page gets is the one reader's (the core's parseLog, here in node), also when the
// second worker's share fails (the first then reads those chunks itself).
test('a log read by both workers gives the one reader\'s table, also when one share fails', async () => {
  const { initSync, parseLog, describe } = await import('../../www/pkg/gyrokit.js');
  initSync({ module: await readFile(fileURLToPath(new URL('../../www/pkg/gyrokit_bg.wasm', import.meta.url))) });
  for (const file of ['ros1_bz2.bag', 'ros2_zstd.mcap']) {
    const expected = parseLog(await readFile(`${logs}${file}`), {});
    for (const failing of [false, true]) {
      const instrument = (fail) => {
          window.posted = [];
          window.loads = [];
          const W = window.Worker;
          let count = 0;
          window.Worker = class extends W {
            constructor(...a) {
              super(...a);
              const me = count++;
              const post = this.postMessage.bind(this);
              const ids = new Map();
              this.postMessage = (msg, ...rest) => {
                if (msg?.op) {
                  window.posted.push({ worker: me, op: msg.op });
                  ids.set(msg.id, msg.op);
                  // A share that fails: its reader refuses the share's index.
                  if (fail && msg.op === 'readShare') msg = { ...msg, args: { ...msg.args, index: 99 } };
                }
                return post(msg, ...rest);
              };
              this.addEventListener('message', ({ data }) => {
                if (ids.get(data?.id) === 'load' && data.ok) window.loads.push(data.result);
                if (ids.get(data?.id) === 'readShare') window.shareFailed = !data.ok;
              });
            }
          };
      };
      const { page, problems } = await openPage(env.browser, env.base, {
        viewport: { width: 1200, height: 900 }, init: `(${instrument})(${failing})`,
      });
      await ready(page);
      await page.setInputFiles('#file', `${logs}${file}`);
      await page.waitForFunction(() => window.loads.length > 0, null, { timeout: 60_000 });
      const { posted, load, shareFailed } = await page.evaluate(() => ({ posted: window.posted, load: window.loads[0], shareFailed: window.shareFailed }));
      const what = `${file}${failing ? ', its share failing' : ''}`;
      assert.ok(posted.some((p) => p.op === 'readShare' && p.worker === 1), `${what}: the second worker reads a share`);
      assert.ok(posted.some((p) => p.op === 'shareIn' && p.worker === 0), `${what}: the first gets it`);
      assert.equal(shareFailed, failing, what);
      assert.equal(load.rows, expected.rows, what);
      assert.deepEqual(load.warnings, expected.warnings, what);
      assert.equal(load.sampleRate ?? null, expected.sampleRate ?? null, what);
      assert.deepEqual(load.stats, expected.data.map((c) => describe(c)), `${what}: every column's statistics`);
      assert.deepEqual(problems.console, []);
      await page.close();
    }
  }
});
