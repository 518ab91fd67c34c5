// A rejected IEEE 952 fit that left a real term out near the three standard errors it needs:
// the page's advice names that term first, not only a term the model lacks (a Gauss–Markov
// bias). The record is the review's: N 30 °/h·√s and B 5 °/h at 100 Hz over 2000 s (seed 32),
// where B is left out at 2.6 standard errors and the fit without it is rejected. Before, the
// advice blamed 'a term the IEEE 952 model lacks (a Gauss–Markov bias, say)'. Needs www/pkg/.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFile } from 'node:fs/promises';
import { openPage } from '../../tools/browser.mjs';
import { servedPage, shots } from './harness.mjs';
import { initSync, simulateGyro, analyzeNoise } from '../../www/pkg/gyrokit.js';

initSync({ module: await readFile(new URL('../../www/pkg/gyrokit_bg.wasm', import.meta.url)) });

const env = servedPage();

test('a rejected fit that left out B at 2.6 standard errors names B in its advice', async () => {
  const rate = 100;
  const y = simulateGyro({ rate, n: 200_000, seed: 32, angleRandomWalk: 30, biasInstability: 5 });
  // What the page will show, computed here first: B dropped near the threshold, fit rejected.
  const { model } = analyzeNoise(y, { rate, rateUnit: 'deg/h' });
  const b = model.dropped.find((d) => d.term === 'biasInstability');
  assert.ok(b && b.z >= 2 && b.z < 3, JSON.stringify(model.dropped));
  assert.ok(model.gof.pValue < 0.01, JSON.stringify(model.gof));
  console.log(`B left out at z = ${b.z.toFixed(2)}, upper ${b.upper.toPrecision(3)} °/h; with B kept p = ${b.gof?.pValue}`);

  const { page, problems } = await openPage(env.browser, env.base, { viewport: { width: 1280, height: 900 } });
  await page.waitForFunction(() => document.getElementById('status').textContent.startsWith('Ready'));
  const lines = Array.from(y, (v, i) => `${(i / rate).toFixed(2)},${v.toPrecision(10)}`);
  await page.setInputFiles('#file', { name: 'n_b.csv', mimeType: 'text/csv',
    buffer: Buffer.from(`t [s],gyro_z [deg/h]\n${lines.join('\n')}\n`) });
  await page.waitForFunction(() => document.body.dataset.noise === 'done' || document.body.dataset.state === 'error', null, { timeout: 120_000 });
  assert.equal(await page.evaluate(() => document.body.dataset.noise), 'done', await page.textContent('#error'));
  const notes = await page.$$eval('#noise-body ul.warnings li', (lis) => lis.map((li) => li.textContent));
  const advice = notes.find((n) => /does not fit the measured Allan deviation/.test(n));
  assert.ok(advice, JSON.stringify(notes));
  assert.match(advice, /The fit left out bias instability B \(2\.\d standard errors/);
  assert.match(advice, /the misfit may be that term/);
  // The model's own note, with its bound, is listed as well.
  assert.ok(notes.some((n) => /bias instability B left out: 2\.\d standard errors/.test(n)), JSON.stringify(notes));
  await page.locator('#noise-body').screenshot({ path: `${shots}ieee-dropped-advice.png` });
  assert.deepEqual(problems, { console: [], foreign: [] });
});
