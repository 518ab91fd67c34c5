// End-to-end tests of what the Prepare, Identify and Estimate sections say beside their numbers
// (review of the method's identification steps, points A3–A6 and A8): a p-value beyond KPSS's
// table written as a bound, the raw record's own ADF and KPSS, an MA root at the unit circle
// (over-differencing) said, the order grid's near-ties and failures shown, σ²'s unit and the
// correlograms' band kinds named. Needs www/pkg/ (make build).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { openPage } from '../../tools/browser.mjs';
import { armaRecordCsv, seededNormal, servedPage, shots } from './harness.mjs';

const env = servedPage();

/** A 100 Hz gyro record in °/h that is stationary already: white noise about a bias with a slow
 * term, as a MEMS gyro's output at rest. Its difference has an MA root at the unit circle. */
function stationaryCsv(rows, seed = 24680) {
  const normal = seededNormal(seed);
  const lines = ['t [s],gyro_x [deg/h]'];
  for (let i = 0; i < rows; i++) {
    lines.push(`${(i / 100).toFixed(2)},${(1000 + 3 * normal() + 0.2 * Math.sin(i / 1500)).toPrecision(10)}`);
  }
  return `${lines.join('\n')}\n`;
}

async function analysed(csv, settings = {}) {
  const opened = await openPage(env.browser, env.base, { viewport: { width: 1200, height: 900 } });
  const { page } = opened;
  await page.waitForFunction(() => document.getElementById('status').textContent.startsWith('Ready'));
  for (const [id, value] of Object.entries(settings)) {
    await page.locator(`#${id}`).evaluate((el, v) => { el.value = v; el.dispatchEvent(new Event('change', { bubbles: true })); }, value);
  }
  await page.setInputFiles('#file', { name: 'record.csv', mimeType: 'text/csv', buffer: Buffer.from(csv) });
  await page.waitForFunction(() => ['done', 'error'].includes(document.body.dataset.state), null, { timeout: 120_000 });
  assert.equal(await page.getAttribute('body', 'data-state'), 'done', await page.textContent('#error'));
  return opened;
}

/** The rows of the Prepare section's tests table: [test, on, statistic, p-value, verdict]. */
const testRows = (page) => page.$$eval('#prepare-body table', (tables) => [...tables[1].tBodies[0].rows]
  .map((tr) => [...tr.cells].map((c) => c.textContent.trim())));

/** The grid cells within 2 of the lowest, computed here from the report's grid. */
function nearTies(values) {
  const cells = values.flatMap((row, p) => row.map((v, q) => ({ p, q, v }))).filter((c) => c.v != null);
  const lowest = Math.min(...cells.map((c) => c.v));
  return cells.filter((c) => c.v !== lowest && c.v - lowest <= 2).map((c) => `ARMA(${c.p}, ${c.q})`);
}

test('a stationary record: the raw tests, KPSS as a bound, the MA root at the unit circle, the grid in Δ', async () => {
  const { page, problems } = await analysed(stationaryCsv(6000), { 's-criterion': 'aic' });
  const report = await page.evaluate(() => window.gyrokit.report);
  // The raw record is tested as the prepared one: its first fitSamples values.
  assert.ok(report.tests.raw?.adf && report.tests.raw?.kpss, JSON.stringify(Object.keys(report.tests)));
  const rows = await testRows(page);
  const raw = rows.filter((r) => r[1] === 'the raw record: first 6000 values');
  assert.deepEqual(raw.map((r) => r[0].slice(0, 4)), ['ADF ', 'KPSS'], JSON.stringify(rows));
  assert.match(raw[0][4], /stationary already/);
  assert.match(await page.textContent('#raw-verdict'),
    /^Whether the difference was needed: on the raw record ADF rejects a unit root \(p < 0\.0001\), KPSS does not reject stationarity \(p > 0\.10\): by both it is stationary already\. A stationary record differenced is over-differenced/);

  // KPSS beyond its table (the over-differenced series' statistic is tiny): a bound.
  assert.equal(report.tests.kpss.pValueBeyondTable, 'greater');
  const kpss = rows.find((r) => r[0].startsWith('KPSS') && r[1].startsWith('prepared'));
  assert.equal(kpss[3], '> 0.10');
  assert.ok(rows.every((r) => r[3] !== '0.1000' && r[3] !== '0.0100'), JSON.stringify(rows));

  // The MA root at z ≈ 1 is said, with what it means; the method is left as set.
  assert.equal(report.settings.difference, 1);
  const theta = report.fit.ma;
  assert.ok(theta.length >= 1 && theta.reduce((a, b) => a + b, 0) < -0.95, `θ = ${theta}`);
  const warning = await page.textContent('#estimate-body [data-warning="ma-unit-root"]');
  assert.match(warning, /z = -?1\.0\d+, lies 0\.0\d+ outside the unit circle \(([\d.]+ times its standard error|its standard error, from θ.s, at most)/);
  assert.match(warning, /over-differencing\): the difference may not have been needed/);
  assert.match(warning, /The raw record's tests \(Prepare\) say whether it is stationary: ADF rejects a unit root .*: by both it is stationary already\./);
  assert.match(warning, /near non-invertibility/);

  // σ² in the unit squared; the band kinds named under the correlograms.
  const parameters = await page.$$eval('#estimate-body table', (t) => [...t[0].tBodies[0].rows].map((r) => r.cells[0].textContent));
  assert.equal(parameters.at(-1), 'σ², (°/h)²');
  assert.match(await page.textContent('#acf-plot figcaption'), /band: 95 % Bartlett/);
  assert.match(await page.textContent('#pacf-plot figcaption'), /band: ±1\.96\/√N/);
  assert.match(await page.getAttribute('#acf-plot img', 'alt'), /outside the 5 % Bartlett band/);

  // The grid's cells write Δ from the lowest; the alt text names the orders within 2 of it.
  assert.match(await page.textContent('#grid-plot figcaption'), /^AIC minus its lowest \(Δ\) over \(p, q\)/);
  const svg = await page.evaluate(() => window.gyrokit.charts['grid-plot']);
  const labels = [...svg.matchAll(/<text[^>]*>([^<]*)<\/text>/g)].map((m) => m[1].trim());
  assert.ok(labels.includes('0') && labels.some((l) => /^\+\d/.test(l)), JSON.stringify(labels));
  const ties = nearTies(report.grid.aic);
  const alt = await page.getAttribute('#grid-plot img', 'alt');
  if (ties.length) {
    for (const t of ties) assert.ok(alt.includes(`${t} (+`), `${t} not in: ${alt}`);
    assert.match(await page.textContent('#grid-plot figcaption'), /Within 2 of the lowest, so not clearly worse: ARMA/);
  } else {
    assert.match(alt, /no other order within 2 of the lowest/);
  }
  console.log(`  near-ties ${ties.join(', ') || 'none'}; ${warning.slice(0, 160)}…`);
  await page.screenshot({ path: `${shots}identify-notes-stationary.png`, fullPage: true });
  assert.deepEqual(problems.console, []);
  await page.close();
});

test('a record that needs its difference: the raw tests say so, and no MA root is flagged', async () => {
  // The difference is the ARMA(1, 1) φ 0.5, θ −0.7: a unit root in the raw record, none in the MA.
  const { page, problems } = await analysed(armaRecordCsv(6000));
  const report = await page.evaluate(() => window.gyrokit.report);
  assert.ok(report.tests.raw.adf.pValue > 0.05, JSON.stringify(report.tests.raw.adf));
  const raw = (await testRows(page)).filter((r) => r[1].startsWith('the raw record'));
  assert.match(raw[0][4], /a unit root is not rejected: a difference is needed/);
  assert.match(await page.textContent('#raw-verdict'), /ADF does not reject a unit root .*: (by both it is not stationary, and the difference is needed|neither rejects its null)/);
  assert.equal(await page.locator('[data-warning="ma-unit-root"]').count(), 0);
  // No warning is no text at all (a null child was written as the word "null").
  assert.deepEqual(await page.$eval('#estimate-body', (body) => [...body.childNodes].filter((n) => n.nodeType === Node.TEXT_NODE).map((n) => n.textContent)), []);
  assert.deepEqual(problems.console, []);
  await page.close();
});

test('a report with a failed grid cell lists its reason; one saved without the raw tests says so', async () => {
  const { page, problems } = await analysed(armaRecordCsv(3000));
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#x-json')]);
  const saved = JSON.parse(Buffer.concat(await (await download.createReadStream()).toArray()).toString());
  const { report } = saved;
  const criterion = report.settings.criterion;
  // A cell other than the chosen one fails, as the Hannan–Rissanen MA(1) of the MTi-G record's
  // difference does (θ −1.0007); and the report predates the raw record's tests.
  const [p, q] = report.fit.p === 0 && report.fit.q === 1 ? [1, 0] : [0, 1];
  for (const c of ['aic', 'bic']) report.grid[c][p][q] = null;
  report.grid.failures = [{ p, q, message: 'the estimate is not invertible' }];
  delete report.tests.raw;
  await page.setInputFiles('#file', { name: 'failed.json', mimeType: 'application/json', buffer: Buffer.from(JSON.stringify(saved)) });
  await page.waitForFunction(() => document.getElementById('status').textContent.startsWith('failed.json')
    || document.getElementById('error').textContent.startsWith('failed.json'), null, { timeout: 30_000 });
  assert.equal(await page.getAttribute('body', 'data-state'), 'done', await page.textContent('#error'));
  const caption = await page.textContent('#grid-plot figcaption');
  assert.match(caption, new RegExp(`ARMA\\(${p}, ${q}\\) failed: the estimate is not invertible\\.`));
  assert.match(await page.getAttribute('#grid-plot img', 'alt'), new RegExp(`failed: ARMA\\(${p}, ${q}\\) \\(the estimate is not invertible\\)`));
  assert.match(caption, new RegExp(`^${criterion.toUpperCase()} minus its lowest`));
  // No raw rows, and the page says why rather than leaving the question open.
  assert.equal((await testRows(page)).filter((r) => r[1].startsWith('the raw record')).length, 0);
  assert.match(await page.textContent('#raw-verdict'), /saved before the raw record was tested/);
  assert.deepEqual(problems.console, []);
  await page.close();
});
