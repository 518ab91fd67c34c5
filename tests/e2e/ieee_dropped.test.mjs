// A term the IEEE 952 fit would leave out under the three standard errors it asks of a term,
// where the fit without it is rejected and the fit with it passes: the fit keeps it, and the
// page shows it. The record is the review's: N 30 °/h·√s and B 5 °/h at 100 Hz over 2000 s
// (seed 32), where B's z is 2.6. Before, B was left out, the fit rejected and struck through,
// and the advice blamed 'a term the IEEE 952 model lacks (a Gauss–Markov bias, say)'.
// Needs www/pkg/.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFile } from 'node:fs/promises';
import { openPage } from '../../tools/browser.mjs';
import { servedPage, shots } from './harness.mjs';
import { initSync, simulateGyro, analyzeNoise } from '../../www/pkg/gyrokit.js';

initSync({ module: await readFile(new URL('../../www/pkg/gyrokit_bg.wasm', import.meta.url)) });

const env = servedPage();

test('a term the verdict needs (B at 2.6 standard errors) is kept and shown, its interval covering the truth', async () => {
  const rate = 100;
  const y = simulateGyro({ rate, n: 200_000, seed: 32, angleRandomWalk: 30, biasInstability: 5 });
  const { model } = analyzeNoise(y, { rate, rateUnit: 'deg/h' });
  const b = model.biasInstability;
  assert.ok(b && b.low <= 5 && 5 <= b.high, JSON.stringify(b));
  assert.ok(model.gof.pValue >= 0.01, JSON.stringify(model.gof));
  assert.ok(!model.dropped.some((d) => d.term === 'biasInstability'), JSON.stringify(model.dropped));

  const { page, problems } = await openPage(env.browser, env.base, { viewport: { width: 1280, height: 900 } });
  await page.waitForFunction(() => document.getElementById('status').textContent.startsWith('Ready'));
  const lines = Array.from(y, (v, i) => `${(i / rate).toFixed(2)},${v.toPrecision(10)}`);
  await page.setInputFiles('#file', { name: 'n_b.csv', mimeType: 'text/csv',
    buffer: Buffer.from(`t [s],gyro_z [deg/h]\n${lines.join('\n')}\n`) });
  await page.waitForFunction(() => document.body.dataset.noise === 'done' || document.body.dataset.state === 'error', null, { timeout: 120_000 });
  assert.equal(await page.evaluate(() => document.body.dataset.noise), 'done', await page.textContent('#error'));
  const body = await page.textContent('#noise-body');
  assert.match(body, /0\.664·B = /, 'B is shown, with its floor');
  assert.doesNotMatch(body, /does not fit the measured Allan deviation/);
  await page.locator('#noise-body').screenshot({ path: `${shots}ieee-kept.png` });
  assert.deepEqual(problems, { console: [], foreign: [] });
});
