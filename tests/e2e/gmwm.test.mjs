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
  // In the IEEE 952 table's units (it wrote N in rad/√s beside the IEEE table's °/√h).
  assert.match(await page.getAttribute('#gmwm-plot img', 'alt'), /GMWM model WN.*: N [0-9.e-]+ °\/√h/);
  const ieeeN = await page.$$eval('#noise-body table', ([t]) => {
    const column = [...t.querySelectorAll('thead th')].findIndex((th) => /Angle random walk/.test(th.textContent));
    return [...t.querySelectorAll('tbody tr')].slice(0, 3).map((tr) => Number(tr.children[column].querySelector('span')?.firstChild.textContent));
  });
  const gmwmN = table.map((row) => Number(row[2].match(/N = ([0-9.]+) °\/√h/)?.[1]));
  for (const [i, n] of gmwmN.entries()) assert.ok(Math.abs(n / ieeeN[i] - 1) < 0.05, `GMWM N ${n} °/√h against IEEE 952 N ${ieeeN[i]} °/√h: ${table[i][2]}`);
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
    assert.match(cell, /Q = 0 µrad/, cell);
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

test('a saved report reopened shows the GMWM fit it recorded, and its config files are written from it as before', async () => {
  const { page, problems } = await openPage(env.browser, env.base, { viewport: { width: 1280, height: 900 } });
  await page.waitForFunction(() => document.getElementById('status').textContent.startsWith('Ready'));
  const rows = 20_000;
  const rate = 100;
  const truth = { n: 1.888e-4, k: 1e-4 };
  const axes = [gyro(rows, rate, truth, 5), gyro(rows, rate, { ...truth, sigmaB: 2e-3, tauC: 5 }, 7)];
  const lines = Array.from({ length: rows }, (_, i) => [(i / rate).toFixed(2), ...axes.map((c) => c[i].toPrecision(10))].join(','));
  await page.setInputFiles('#file', { name: 'gyro2.csv', mimeType: 'text/csv',
    buffer: Buffer.from(`t [s],gyro_x [rad/s],gyro_y [rad/s]\n${lines.join('\n')}\n`) });
  await page.waitForFunction(() => ['done', 'error'].includes(document.body.dataset.state) && document.body.dataset.noise === 'done', null, { timeout: 180_000 });
  assert.equal(await page.getAttribute('body', 'data-state'), 'done', await text(page, '#error'));
  await page.selectOption('#s-model', 'auto');
  await page.check('#s-gmwm-robust');
  await fit(page);
  assert.equal(await page.evaluate(() => document.body.dataset.gmwm), 'done', await text(page, '#gmwm-status'));
  const before = await download(page, '#x-openvins');
  assert.match(before, /^# noise model: GMWM \(fitGmwm, terms chosen by WVIC, robust\)/m, before);
  const tableBefore = await page.$$eval('#gmwm-body table tbody tr', (trs) => trs.map((tr) => tr.textContent));
  const [saved] = await Promise.all([page.waitForEvent('download'), page.click('#x-json')]);
  const path = `${shots}gmwm-report.json`;
  await saved.saveAs(path);
  assert.equal(JSON.parse(await readFile(path, 'utf8')).noiseModel.fit, 'fitGmwm');

  const { page: reopened, problems: reopenedProblems } = await openPage(env.browser, env.base, { viewport: { width: 1280, height: 900 } });
  await reopened.waitForFunction(() => document.getElementById('status').textContent.startsWith('Ready'));
  await reopened.setInputFiles('#file', path);
  await reopened.waitForFunction(() => document.body.dataset.state === 'done');
  assert.equal(await reopened.evaluate(() => document.body.dataset.gmwm), 'done', await text(reopened, '#gmwm-status'));
  assert.match(await text(reopened, '#gmwm-status'), /Shown: GMWM \(fitGmwm, terms chosen by WVIC, robust\) on 2 axes.*Restored from the saved report/);
  assert.equal(await reopened.inputValue('#s-model'), 'auto');
  assert.equal(await reopened.isChecked('#s-gmwm-robust'), true);
  assert.deepEqual(await reopened.$$eval('#gmwm-body table tbody tr', (trs) => trs.map((tr) => tr.textContent)), tableBefore);
  assert.match(await reopened.evaluate(() => window.gyrokit.charts['gmwm-plot']), /wavelet variance \(rad\/s\)²/);
  // The config file: the GMWM fit of both axes, the values as before saving.
  const after = await download(reopened, '#x-openvins');
  assert.match(after, /^# noise model: GMWM \(fitGmwm, terms chosen by WVIC, robust\)/m, after);
  const values = (t) => t.split('\n').filter((line) => !line.startsWith('#')).join('\n');
  assert.equal(values(after), values(before));
  await reopened.locator('#gmwm').screenshot({ path: `${shots}gmwm-restored-1280.png` });

  // A report saved before the wavelet variances were kept: the fit and the configs, no chart,
  // said so. One whose GMWM model cannot be read: said not restored, the configs say IEEE 952.
  const report = JSON.parse(await readFile(path, 'utf8'));
  const variant = async (name, change) => {
    const copy = structuredClone(report);
    change(copy.noiseModel);
    await reopened.setInputFiles('#file', { name, mimeType: 'application/json', buffer: Buffer.from(JSON.stringify(copy)) });
    await reopened.waitForFunction((n) => document.body.dataset.state === 'done' && document.getElementById('status').textContent.startsWith(n), name);
  };
  await variant('older.json', (model) => { delete model.wavelets; });
  assert.match(await text(reopened, '#gmwm-charts'), /Its chart is not drawn: the report does not hold the measured wavelet variance/);
  assert.equal(values(await download(reopened, '#x-openvins')), values(before));
  await variant('broken.json', (model) => { model.choice = ['XX']; });
  assert.match(await text(reopened, '#gmwm-status'), /GMWM noise model was not restored \(its choice of terms, \["XX"\], is not/);
  assert.match(await download(reopened, '#x-openvins'), /^# noise model: IEEE 952/m);
  await reopened.locator('#gmwm').screenshot({ path: `${shots}gmwm-not-restored-1280.png` });
  assert.deepEqual(problems.console, []);
  assert.deepEqual(reopenedProblems.console, []);
  await page.close();
  await reopened.close();
});

test('a share link carries the GMWM model shown: opened with the same file, it fits that model again; IEEE 952 chosen, the link drops it', async () => {
  const { page, problems } = await openPage(env.browser, env.base, { viewport: { width: 1280, height: 900 } });
  await page.waitForFunction(() => document.getElementById('status').textContent.startsWith('Ready'));
  const rows = 20_000;
  const rate = 100;
  const axes = [gyro(rows, rate, { n: 1.888e-4, k: 1e-4 }, 5), gyro(rows, rate, { n: 1.888e-4, k: 1e-4, sigmaB: 2e-3, tauC: 5 }, 7)];
  const lines = Array.from({ length: rows }, (_, i) => [(i / rate).toFixed(2), ...axes.map((c) => c[i].toPrecision(10))].join(','));
  const file = { name: 'gyro2.csv', mimeType: 'text/csv', buffer: Buffer.from(`t [s],gyro_x [rad/s],gyro_y [rad/s]\n${lines.join('\n')}\n`) };
  await page.setInputFiles('#file', file);
  await page.waitForFunction(() => ['done', 'error'].includes(document.body.dataset.state) && document.body.dataset.noise === 'done', null, { timeout: 180_000 });
  assert.equal(await page.getAttribute('body', 'data-state'), 'done', await text(page, '#error'));
  assert.equal(await page.evaluate(() => window.gyrokit.settings.gmwm), undefined);
  await page.selectOption('#s-model', 'terms');
  await page.selectOption('#gm-count', '1');
  await fit(page);
  assert.equal(await page.evaluate(() => document.body.dataset.gmwm), 'done', await text(page, '#gmwm-status'));
  assert.deepEqual(await page.evaluate(() => window.gyrokit.settings.gmwm), { choice: ['WN', 'RW', 'GM'], robust: false });
  const link = await page.getAttribute('#share-link', 'href');
  assert.match(decodeURIComponent(link), /"gmwm":\{"choice":\["WN","RW","GM"\],"robust":false\}/);
  const before = await download(page, '#x-kalibr');
  assert.match(before, /^# noise model: GMWM \(fitGmwm, terms WN \+ RW \+ GM\)/m, before);

  const { page: again, problems: againProblems } = await openPage(env.browser, env.base + link, { viewport: { width: 1280, height: 900 } });
  await again.waitForFunction(() => document.getElementById('status').textContent.startsWith('Ready'));
  await again.setInputFiles('#file', file);
  await again.waitForFunction(() => document.body.dataset.state === 'done' && document.body.dataset.gmwm === 'done', null, { timeout: 180_000 });
  assert.equal(await again.inputValue('#s-model'), 'terms');
  assert.equal(await again.inputValue('#gm-count'), '1');
  const values = (t) => t.split('\n').filter((line) => !line.startsWith('#')).join('\n');
  const after = await download(again, '#x-kalibr');
  assert.match(after, /^# noise model: GMWM \(fitGmwm, terms WN \+ RW \+ GM\)/m, after);
  assert.equal(values(after), values(before));
  assert.equal(await again.getAttribute('#share-link', 'href'), link, 'the link reproduced is the link');

  // A link whose GMWM model this page cannot fit: analysed, and said not fitted.
  const tampered = JSON.parse(decodeURIComponent(link.slice(1)));
  tampered.gmwm = { choice: ['XX'], robust: false };
  const { page: bad, problems: badProblems } = await openPage(env.browser, `${env.base}#${encodeURIComponent(JSON.stringify(tampered))}`, { viewport: { width: 1280, height: 900 } });
  await bad.waitForFunction(() => document.getElementById('status').textContent.startsWith('Ready'));
  await bad.setInputFiles('#file', file);
  await bad.waitForFunction(() => document.body.dataset.state === 'done', null, { timeout: 180_000 });
  assert.match(await text(bad, '#gmwm-status'), /The share link's GMWM model, .*"XX".*, is not one this page fits .*it was not fitted, and the config files are written from the IEEE 952 fit/);
  assert.match(await download(bad, '#x-kalibr'), /^# noise model: IEEE 952/m);
  await bad.locator('#gmwm').screenshot({ path: `${shots}gmwm-link-bad-1280.png` });
  assert.deepEqual(badProblems.console, []);
  await bad.close();

  // Back to IEEE 952: the link no longer asks for the GMWM fit.
  await page.selectOption('#s-model', 'ieee');
  assert.equal(await page.evaluate(() => window.gyrokit.settings.gmwm), undefined);
  assert.doesNotMatch(decodeURIComponent(await page.getAttribute('#share-link', 'href')), /gmwm/);
  assert.deepEqual(problems.console, []);
  assert.deepEqual(againProblems.console, []);
  await page.close();
  await again.close();
});
