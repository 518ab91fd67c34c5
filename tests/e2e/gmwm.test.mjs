// The GMWM noise model on the page (issue 18, point 8), in headless Chromium: the model choice
// (IEEE 952, terms chosen by WVIC, terms ticked), the wavelet-variance chart with each term's
// curve, the parameter table with intervals and the verdict, a rejected fit marked, and the
// config files written from the fit shown and saying which. Needs www/pkg/ (make build).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFile } from 'node:fs/promises';
import { createRequire } from 'node:module';
import { openPage } from '../../tools/browser.mjs';
import { servedPage, shots } from './harness.mjs';

const env = servedPage();
const axeSource = await readFile(createRequire(import.meta.url).resolve('axe-core/axe.min.js'), 'utf8');

/** axe's serious and critical violations on the page (its source evaluated outside the CSP, as
 * in a11y.test.mjs). */
async function graveViolations(page) {
  if (!(await page.evaluate(() => 'axe' in window))) await page.evaluate(`${axeSource}\n;void 0`);
  return page.evaluate(async () => (await window.axe.run(document, { resultTypes: ['violations'] })).violations
    .filter((v) => v.impact === 'serious' || v.impact === 'critical')
    .map((v) => `${v.impact} ${v.id}: ${v.nodes.map((n) => n.target.join(' ')).join(' | ')}`));
}

/** Seeded gyro rates at `rate`: white noise of density n (rad/s/√Hz), a rate random walk of
 * density k (rad/s²/√Hz) and a first-order Gauss–Markov bias (σ_b, τc s; σ_b 0: none). */
function gyro(rows, rate, { n, k, sigmaB = 0, tauC = 1 }, seed) {
  let s = seed;
  const u = () => ((s = (s * 16807) % 2147483647) / 2147483647);
  const gauss = () => {
    let g = -6;
    for (let j = 0; j < 12; j++) g += u();
    return g;
  };
  const phi = Math.exp(-1 / (rate * tauC));
  const drive = sigmaB * Math.sqrt(1 - phi * phi);
  let walk = 0;
  let gm = 0;
  return Array.from({ length: rows }, () => {
    walk += (k / Math.sqrt(rate)) * gauss();
    gm = phi * gm + drive * gauss();
    return walk + gm + n * Math.sqrt(rate) * gauss();
  });
}

const text = (page, selector) => page.textContent(selector);
const download = async (page, selector) => {
  const [file] = await Promise.all([page.waitForEvent('download'), page.click(selector)]);
  return readFile(await file.path(), 'utf8');
};
const fit = async (page) => {
  await page.click('#fit-gmwm');
  await page.waitForFunction(() => document.body.dataset.gmwm === 'done' || /stopped|could not/.test(document.getElementById('gmwm-status').textContent),
    null, { timeout: 120_000 });
};

test('GMWM on three gyro axes: auto, the chart and table, configs from the fit; a wrong model is rejected and said', async () => {
  const { page, problems } = await openPage(env.browser, env.base, { viewport: { width: 1280, height: 900 } });
  await page.waitForFunction(() => document.getElementById('status').textContent.startsWith('Ready'));
  const rows = 100_000;
  const rate = 100;
  // A random walk strong enough to show over 1000 s (it crosses the white noise near τ = 3 s).
  const truth = { n: 1.888e-4, k: 1e-4 };
  const axes = [gyro(rows, rate, truth, 5), gyro(rows, rate, truth, 6), gyro(rows, rate, { ...truth, sigmaB: 2e-3, tauC: 5 }, 7)];
  const lines = Array.from({ length: rows }, (_, i) => [(i / rate).toFixed(2), ...axes.map((c) => c[i].toPrecision(10))].join(','));
  await page.setInputFiles('#file', { name: 'gyro3.csv', mimeType: 'text/csv',
    buffer: Buffer.from(`t [s],gyro_x [rad/s],gyro_y [rad/s],gyro_z [rad/s]\n${lines.join('\n')}\n`) });
  await page.waitForFunction(() => document.body.dataset.noise === 'done' || document.body.dataset.state === 'error', null, { timeout: 120_000 });
  assert.equal(await page.evaluate(() => document.body.dataset.noise), 'done', await text(page, '#error'));

  // IEEE 952 first: the config files say so.
  assert.match(await text(page, '#gmwm-status'), /IEEE 952/);
  assert.match(await download(page, '#x-kalibr'), /^# noise model: IEEE 952 \(fitNoiseModel/m);

  // Terms chosen by WVIC on every axis.
  await page.selectOption('#s-model', 'auto');
  assert.match(await text(page, '#gmwm-status'), /Press “Fit the model”/);
  await fit(page);
  assert.equal(await page.evaluate(() => document.body.dataset.gmwm), 'done', await text(page, '#gmwm-status'));
  const table = await page.$$eval('#gmwm-body table tbody tr', (trs) => trs.map((tr) => [...tr.children].map((c) => c.textContent)));
  assert.equal(table.length, 3, JSON.stringify(table));
  for (const row of table) assert.match(row[1], /WN/, JSON.stringify(row));
  assert.ok(table.slice(0, 2).every((row) => /RW/.test(row[1])), `the random walk of x and y: ${JSON.stringify(table)}`);
  assert.match(table[2][1], /GM/, `the Gauss–Markov bias of z: ${JSON.stringify(table[2])}`);
  assert.match(await text(page, '#gmwm-body'), /Model selection \(WVIC/);
  assert.match(await text(page, '#gmwm-body'), /chosen \(WVIC \+/);
  // The chart: the measured wavelet variance and each term dashed, under its own title.
  const svg = await page.evaluate(() => window.gyrokit.charts['gmwm-plot']);
  assert.match(svg, /wavelet variance \(rad\/s\)²/);
  assert.match(svg, />\s*WN\s*<\/text>/);
  assert.match(await page.getAttribute('#gmwm-plot img', 'alt'), /GMWM model WN.*: N [0-9.e-]+ rad\/√s/);
  await page.selectOption('#s-gmwm-axis', 'gyro_z [rad/s]');
  const svgZ = await page.evaluate(() => window.gyrokit.charts['gmwm-plot']);
  await page.locator('#gmwm').screenshot({ path: `${shots}gmwm-auto-1280.png` });
  assert.deepEqual(await graveViolations(page), []);
  await page.setViewportSize({ width: 390, height: 844 });
  assert.deepEqual(await graveViolations(page), []);
  await page.locator('#gmwm').screenshot({ path: `${shots}gmwm-auto-390.png` });
  await page.setViewportSize({ width: 1280, height: 900 });
  assert.match(svgZ, />\s*GM\s*<\/text>/);
  // The config files come from the GMWM fit and say so; N within 5 % of the truth.
  const yaml = await download(page, '#x-kalibr');
  assert.match(yaml, /^# noise model: GMWM \(fitGmwm, terms chosen by WVIC\)/m, yaml);
  const density = Number(yaml.match(/^gyroscope_noise_density: (\S+)/m)[1]);
  assert.ok(Math.abs(density / truth.n - 1) < 0.05, `gyroscope_noise_density ${density}`);

  // A wrong model (quantization alone) is rejected: struck through, warned, and the config
  // files carry the warning.
  await page.selectOption('#s-model', 'terms');
  for (const id of ['#gm-wn', '#gm-rw']) await page.uncheck(id);
  await page.check('#gm-qn');
  await page.selectOption('#gm-count', '0');
  assert.match(await download(page, '#x-kalibr'), /^# noise model: IEEE 952/m, 'a changed form falls back to IEEE 952 until fitted');
  await fit(page);
  assert.equal(await page.locator('#gmwm-body .verdict.rejected').count(), 3);
  assert.ok(await page.locator('#gmwm-body span.rejected').count() >= 3);
  assert.match(await text(page, '#gmwm-body .warnings'), /rejected by its χ² test at 1 %/);
  const rejectedYaml = await page.click('#x-kalibr').then(() => text(page, '#kalibr'));
  assert.match(rejectedYaml, /^# WARNING: the noise model of gyro_x \[rad\/s\], gyro_y \[rad\/s\], gyro_z \[rad\/s\] is rejected/m, rejectedYaml);
  assert.match(rejectedYaml, /^# noise model: GMWM \(fitGmwm, terms QN\)/m, rejectedYaml);

  // A term the data do not show (quantization on these records) is at its bound 0: the table
  // gives its upper bound, never an interval "0 … 0"; the files write no number for it.
  for (const id of ['#gm-wn', '#gm-rw']) await page.check(id);
  await fit(page);
  const qn = await page.$$eval('#gmwm-body table tbody tr', (trs) => trs.map((tr) => tr.children[2].textContent));
  assert.ok(qn.some((cell) => /at its bound 0/.test(cell)), qn.join(' | '));
  for (const cell of qn.filter((c) => /at its bound 0/.test(c))) {
    assert.match(cell, /Q = 0 rad\/s·s|Q = 0 rad/, cell);
    assert.match(cell, /upper bound (\d|n\/a)/, cell);
    assert.doesNotMatch(cell, /0 … 0/, cell);
  }
  await page.locator('#gmwm').screenshot({ path: `${shots}gmwm-bound-1280.png` });

  // Back to IEEE 952.
  await page.selectOption('#s-model', 'ieee');
  assert.equal(await page.isHidden('#gmwm-out'), true);
  assert.match(await download(page, '#x-kalibr'), /^# noise model: IEEE 952/m);
  await page.screenshot({ path: `${shots}gmwm-ieee.png` });
  assert.deepEqual(problems.console, []);
  await page.close();
});
