// How the page writes what it shows (issue 21, points 1 and 2), read off the page in headless
// Chromium on the demo and on the two real records: every chart's text is at least 12 px, tick
// labels are short (no −0, no 1.0 for 1, no run of nines or zeros), and every value shown with
// its interval has the interval's digits (the value and both ends to the same decimal).
// Needs www/pkg/ (make build).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { openPage } from '../../tools/browser.mjs';
import { servedPage } from './harness.mjs';

const env = servedPage();
const realdata = fileURLToPath(new URL('../../../shared/realdata/', import.meta.url));

/** The text elements of every chart on the page: { chart, text, size }. */
const chartTexts = (page) => page.evaluate(() => Object.entries(window.gyrokit.charts).flatMap(([chart, svg]) =>
  [...new DOMParser().parseFromString(svg, 'image/svg+xml').querySelectorAll('text')]
    .map((t) => ({ chart, text: t.textContent.trim(), size: Number(t.getAttribute('font-size')) }))
    .filter((t) => t.text !== '')));

/** Every "value / low … high" shown in a table: the value's and the interval's texts. */
const measured = (page) => page.$$eval('td small.interval', (intervals) => intervals.map((interval) => {
  // The value is the text before the line break that precedes its interval.
  const value = interval.previousSibling?.previousSibling?.textContent ?? '';
  const [low, high] = interval.textContent.split(' … ');
  return { value: value.replace(/^.*= /, '').split(' ')[0].trim(), low: low.trim(), high: high.trim() };
}));

/** The decimal of a number's last digit as written (0.0123 → −4, 1.2e-5 → −6, 120 → 0). */
function lastDigit(text) {
  const m = text.match(/^-?(\d+)(?:\.(\d+))?(?:e([+-]?\d+))?$/);
  if (!m) return null;
  return (m[3] ? Number(m[3]) : 0) - (m[2]?.length ?? 0);
}

async function check(page, what) {
  const texts = await chartTexts(page);
  assert.ok(texts.length > 0, `${what}: no chart text`);
  for (const t of texts) {
    assert.ok(t.size >= 12, `${what}, ${t.chart}: “${t.text}” at ${t.size} px`);
    assert.doesNotMatch(t.text, /^-0(\.0+)?$/, `${what}, ${t.chart}: a −0 tick`);
    assert.doesNotMatch(t.text, /^-?\d+\.0$/, `${what}, ${t.chart}: “${t.text}” (a whole number written with .0)`);
    assert.doesNotMatch(t.text, /(9{6,}|0{6,}\d)/, `${what}, ${t.chart}: “${t.text}” (rounding noise)`);
  }
  const values = await measured(page);
  assert.ok(values.length > 0, `${what}: no value with an interval`);
  for (const v of values) {
    const digits = [v.value, v.low, v.high].map(lastDigit);
    assert.ok(digits.every((d) => d != null && d === digits[0]), `${what}: ${v.value} in ${v.low} … ${v.high} not to one digit`);
  }
  return { texts: texts.length, values: values.length };
}

/** Each noise table's summary rows struck through where they come from rejected fits: with
 * every axis rejected, every summary cell; with none, no cell. Returns the tables' counts. */
async function summaryMarks(page, what) {
  const tables = await page.$$eval('#noise-body table', (all) => all.map((table) => {
    const rows = [...table.querySelectorAll('tbody tr')];
    const axes = rows.filter((r) => r.querySelector('.verdict'));
    const summary = rows.filter((r) => /^(largest|mean)/.test(r.cells[0].textContent));
    const cells = summary.flatMap((r) => [...r.cells].slice(1).filter((c) => c.textContent !== '—'));
    return { axes: axes.length, rejected: axes.filter((r) => r.querySelector('.verdict.rejected')).length,
      cells: cells.length, struck: cells.filter((c) => c.querySelector('.rejected')).length };
  }));
  for (const t of tables) {
    if (t.axes < 2) continue;
    assert.ok(t.cells > 0, `${what}: a table of ${t.axes} axes without summary rows`);
    if (t.rejected === t.axes) assert.equal(t.struck, t.cells, `${what}: every fit rejected, yet ${t.cells - t.struck} summary cells shown plainly`);
    if (t.rejected === 0) assert.equal(t.struck, 0, `${what}: no fit rejected, yet ${t.struck} summary cells struck`);
  }
  return tables;
}

test('chart text and measured values are written as issue 21 asks, on the demo and the real records', async () => {
  const { page, problems } = await openPage(env.browser, env.base, { viewport: { width: 1280, height: 900 } });
  await page.waitForFunction(() => document.getElementById('status').textContent.startsWith('Ready'));
  await page.click('#demo');
  await page.waitForFunction(() => document.body.dataset.state === 'done', null, { timeout: 180_000 });
  console.log('demo', await check(page, 'demo'));
  for (const [name, rate] of [['smac_imudata_mtig_cont_imu1_gyro_x.csv', null], ['smac_imudata_adis16405_imu1_gyro.csv', '100']]) {
    if (!existsSync(`${realdata}${name}`)) continue;
    await page.evaluate(() => { window.previousReport = window.gyrokit.report; });
    await page.setInputFiles('#file', `${realdata}${name}`);
    await page.waitForFunction(() => (window.gyrokit.report != null && window.gyrokit.report !== window.previousReport
      && document.body.dataset.state === 'done') || document.body.dataset.needs === 'input' || document.body.dataset.state === 'error',
    null, { timeout: 300_000 });
    if (await page.evaluate(() => document.body.dataset.needs)) {
      await page.fill('#s-rate', rate);
      await page.click('#run');
    }
    await page.waitForFunction(() => window.gyrokit.report != null && window.gyrokit.report !== window.previousReport
      && document.body.dataset.state === 'done', null, { timeout: 300_000 });
    console.log(name, 'noise tables', await summaryMarks(page, name));
    await page.selectOption('#s-model', 'auto');
    await page.click('#fit-gmwm');
    await page.waitForFunction(() => document.body.dataset.gmwm === 'done', null, { timeout: 300_000 });
    console.log(name, await check(page, name));
  }
  assert.deepEqual(problems.console, []);
  await page.close();
});
