// Accessibility of the page (issue 21, points 5 and 8), in headless Chromium at 1280 and 390 px:
// axe-core finds no serious or critical violation in any state (idle, working, done, error);
// the focus ring is on one element at a time; at 390 px no table hides a column in a sideways
// scroll; each chart's text alternative states its key values.
//
// axe runs inside the page under the page's own CSP: its source is evaluated through the
// DevTools protocol (page.evaluate), which the CSP does not govern, instead of a <script> tag,
// which it would block. Needs www/pkg/ (make build). Screenshots go to target/e2e/.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync } from 'node:fs';
import { readFile } from 'node:fs/promises';
import { createRequire } from 'node:module';
import { fileURLToPath } from 'node:url';
import { openPage } from '../../tools/browser.mjs';
import { servedPage, shots } from './harness.mjs';

const axeSource = await readFile(createRequire(import.meta.url).resolve('axe-core/axe.min.js'), 'utf8');

/** The real records (../shared/realdata/SOURCES.md), read at test time; skipped when absent. */
const realdata = fileURLToPath(new URL('../../../shared/realdata/', import.meta.url));
/** Recorded files: the two real gyro records, and a six-axis MCAP log (tests/data/logs). */
const RECORDS = [`${realdata}smac_imudata_adis16405_imu1_gyro.csv`, `${realdata}smac_imudata_mtig_cont_imu1_gyro_x.csv`,
  fileURLToPath(new URL('../data/logs/ros2_zstd.mcap', import.meta.url))];

const VIEWPORTS = { 1280: { width: 1280, height: 900 }, 390: { width: 390, height: 844 } };

const env = servedPage();

/**
 * Opens the page at `width` with a switch that holds the worker's replies (its progress still
 * passes): `window.holdReplies = true` keeps the page in its working state, as long as an audit
 * takes, whatever the machine's speed; `window.releaseReplies()` delivers what was held.
 */
async function open(width) {
  const { page, problems } = await openPage(env.browser, env.base, { viewport: VIEWPORTS[width], init: holdable });
  await page.waitForFunction(() => document.getElementById('status').textContent.startsWith('Ready'));
  return { page, problems };
}

/** The init script that lets a test hold the worker's final replies (see `open`). It wraps the
 * message listeners the page adds to its workers; it must run before the page's module does. */
function holdable() {
  window.holdReplies = false;
  window.heldReplies = [];
  window.releaseReplies = () => {
    window.holdReplies = false;
    for (const [listener, event] of window.heldReplies.splice(0)) listener(event);
  };
  // The workers the page has started (each adds its message listeners once, when made).
  const started = new WeakSet();
  window.workersStarted = 0;
  const add = Worker.prototype.addEventListener;
  Worker.prototype.addEventListener = function (type, listener, options) {
    if (!started.has(this)) {
      started.add(this);
      window.workersStarted += 1;
    }
    if (type !== 'message') return add.call(this, type, listener, options);
    return add.call(this, type, (event) => {
      const final = event.data && 'id' in event.data && !event.data.progress;
      if (window.holdReplies && final) window.heldReplies.push([listener, event]);
      else listener(event);
    }, options);
  };
}

/** axe's serious and critical violations on the page as it is, each with where it is. */
async function audit(page) {
  if (!(await page.evaluate(() => 'axe' in window))) await page.evaluate(`${axeSource}\n;void 0`);
  const violations = await page.evaluate(async () => {
    const result = await window.axe.run(document, { resultTypes: ['violations'] });
    return result.violations.map((v) => ({
      id: v.id, impact: v.impact, help: v.help,
      nodes: v.nodes.map((n) => `${n.target.join(' ')}: ${n.failureSummary.split('\n').slice(1).join(' ').trim()}`),
    }));
  });
  const grave = violations.filter((v) => v.impact === 'serious' || v.impact === 'critical');
  for (const v of violations) {
    console.log(`  axe ${v.impact} ${v.id} (${v.help}), ${v.nodes.length} node(s)`);
    for (const n of v.nodes.slice(0, 5)) console.log(`    ${n}`);
  }
  return grave;
}

async function assertAccessible(page, what) {
  const grave = await audit(page);
  assert.deepEqual(grave.map((v) => `${v.impact} ${v.id}: ${v.nodes.join(' | ')}`), [], `${what}: serious or critical axe violations`);
}

const state = (page) => page.getAttribute('body', 'data-state');

for (const width of [1280, 390]) {
  test(`${width} px: axe finds no serious or critical violation idle, working, done and in error`, async () => {
    const { page, problems } = await open(width);
    assert.equal(await state(page), 'idle');
    await assertAccessible(page, `${width} px, idle`);

    // Working on a new record: the demo is simulated, its reply held.
    await page.evaluate(() => { window.holdReplies = true; });
    await page.click('#demo');
    await page.waitForFunction(() => window.heldReplies.length > 0);
    assert.equal(await state(page), 'working');
    await assertAccessible(page, `${width} px, working (reading the record)`);
    await page.evaluate(() => window.releaseReplies());
    await page.waitForSelector('body[data-state="done"]', { timeout: 120_000 });

    // Done: every section shown.
    await assertAccessible(page, `${width} px, done`);
    await page.screenshot({ path: `${shots}a11y-done-${width}.png`, fullPage: true });
    await assertChartsDescribed(page);
    await assertNoSidewaysTables(page, width);

    // Working again, with the results of the first run on the page and the progress bar shown.
    await page.evaluate(() => { window.holdReplies = true; });
    await page.click('#run');
    await page.waitForFunction(() => window.heldReplies.length > 0 && !document.getElementById('progress').hidden);
    assert.equal(await state(page), 'working');
    await assertAccessible(page, `${width} px, working (analysing, earlier results shown)`);
    // The status is words only (no emoji, which shows as a box without an emoji font and is read
    // aloud), and the progress bar has a name.
    const status = await page.evaluate(() => {
      const box = document.getElementById('status');
      const extra = (pseudo) => getComputedStyle(box, pseudo).content.replace(/^none$|^normal$/, '');
      return `${extra('::before')}${box.textContent}${extra('::after')}`;
    });
    assert.doesNotMatch(status, /\p{Extended_Pictographic}/u, `status: ${status}`);
    assert.match(await page.getAttribute('#progress', 'aria-label') ?? '', /\w/);
    await page.screenshot({ path: `${shots}a11y-working-${width}.png` });
    await page.evaluate(() => window.releaseReplies());
    await page.waitForSelector('body[data-state="done"]', { timeout: 120_000 });

    // Error: a CSV with a bad line, the results of the demo still shown.
    await page.setInputFiles('#file', { name: 'bad.csv', mimeType: 'text/csv', buffer: Buffer.from('t,gx\n0,1\n0.01,2\n0.02,3,4\n') });
    await page.waitForSelector('body[data-state="error"]');
    await assertAccessible(page, `${width} px, error`);

    assert.deepEqual(problems.console, []);
    assert.deepEqual(problems.foreign, []);
    await page.close();
  });
}

for (const file of RECORDS) {
  const name = file.split('/').at(-1);
  test(`a recorded file, ${name}: axe finds nothing serious once done, at 1280 and 390 px; no table scrolls sideways`,
    { skip: !existsSync(file) && `${file} is absent` }, async () => {
      for (const width of [1280, 390]) {
        const { page, problems } = await open(width);
        await page.setInputFiles('#file', file);
        await page.waitForFunction(() => document.body.dataset.state !== 'working', null, { timeout: 60_000 });
        if (await page.getAttribute('body', 'data-needs') === 'input') {
          // The ADIS record has no time column: the page asks for the rate (100 Hz, SOURCES.md).
          await assertAccessible(page, `${name}, ${width} px, the rate asked for`);
          await page.fill('#s-rate', '100');
          await page.click('#run');
        }
        await page.waitForSelector('body[data-state="done"]', { timeout: 300_000 });
        await assertAccessible(page, `${name}, ${width} px, done`);
        await assertNoSidewaysTables(page, width);
        // The GMWM table chosen by WVIC: on the ADIS16405 record its GM cells carry a
        // sentence-long note (a term faster than one sample), which pushed the verdict column out
        // of sight at 1280 px.
        await page.selectOption('#s-model', 'auto');
        await page.click('#fit-gmwm');
        await page.waitForSelector('body[data-gmwm="done"]', { timeout: 300_000 });
        await assertAccessible(page, `${name}, ${width} px, GMWM fitted`);
        await assertNoSidewaysTables(page, width);
        await page.screenshot({ path: `${shots}a11y-${name.replace(/\.\w+$/, '')}-${width}.png`, fullPage: true });
        assert.deepEqual(problems.console, []);
        await page.close();
      }
    });
}

/** Each chart's text alternative states values, not its caption again; the Allan chart's
 * names N, B and K with their units. */
async function assertChartsDescribed(page) {
  const charts = await page.$$eval('figure', (figures) => figures
    .filter((f) => f.querySelector('img.chart'))
    .map((f) => ({ id: f.id, alt: f.querySelector('img').alt, caption: f.querySelector('figcaption')?.textContent ?? '' })));
  assert.ok(charts.length >= 6, `charts found: ${charts.map((c) => c.id)}`);
  for (const { id, alt, caption } of charts) {
    assert.notEqual(alt, caption, `${id}: the alt text repeats the caption`);
    assert.match(alt, /\d/, `${id}: the alt text states no value: ${alt}`);
  }
  const allan = charts.find((c) => c.id === 'allan-plot').alt;
  console.log(`  allan-plot alt: ${allan}`);
  for (const term of [/Angle random walk \(N\) [-\d.e]+ °\/√h/, /Bias instability \(B\) [-\d.e]+ °\/h/, /Rate random walk \(K\) ([-\d.e]+ °\/h\/√h|not resolved)/]) {
    assert.match(allan, term);
  }
  const noise = charts.find((c) => c.id.startsWith('noise-plot')).alt;
  assert.match(noise, /Angle random walk \(N\) [-\d.e]+ °\/√h/);
}

/** Nothing wider than the screen and no table in a sideways scroll (at 1280 px the column
 * headers wrap; at 390 px every table stacks, each cell labelled with its column). */
async function assertNoSidewaysTables(page, width) {
  const layout = await page.evaluate(() => ({
    page: document.documentElement.scrollWidth,
    wide: [...document.querySelectorAll('.table-scroll')].filter((box) => box.offsetParent && box.scrollWidth > box.clientWidth + 1)
      .map((box) => `${box.getAttribute('aria-label')}: ${box.scrollWidth} > ${box.clientWidth}`),
    unlabelled: [...document.querySelectorAll('table td:not([colspan])')].filter((td) => !td.dataset.label)
      .map((td) => td.closest('.table-scroll')?.getAttribute('aria-label')),
    stacked: [...document.querySelectorAll('table')].filter((t) => t.offsetParent)
      .every((t) => getComputedStyle(t).display === 'block'),
  }));
  assert.ok(layout.page <= width, `the page is ${layout.page} px wide at ${width} px`);
  assert.deepEqual(layout.wide, [], `tables that scroll sideways at ${width} px`);
  assert.deepEqual([...new Set(layout.unlabelled)], [], 'tables with cells lacking data-label');
  assert.equal(layout.stacked, width <= 640, `every table shown is stacked at ${width} px, and only on a phone`);
}

/** WCAG relative-luminance contrast of two computed CSS colours (rgb or rgba, opaque). */
function contrast(a, b) {
  const lum = (css) => {
    const [r, g, bl] = css.match(/[\d.]+/g).slice(0, 3).map((v) => {
      const c = Number(v) / 255;
      return c <= 0.03928 ? c / 12.92 : ((c + 0.055) / 1.055) ** 2.4;
    });
    return 0.2126 * r + 0.7152 * g + 0.0722 * bl;
  };
  const [hi, lo] = [lum(a), lum(b)].sort((x, y) => y - x);
  return (hi + 0.05) / (lo + 0.05);
}

test('one focus ring at a time, at least 3:1 against the page; field borders at least 3:1', async () => {
  const { page } = await open(1280);
  await page.click('#demo');
  await page.waitForSelector('body[data-state="done"]', { timeout: 120_000 });
  await page.evaluate(() => document.activeElement?.blur());
  const page_ = await page.evaluate(() => getComputedStyle(document.documentElement).backgroundColor);
  for (let i = 0; i < 12; i++) {
    await page.keyboard.press('Tab');
    const ringed = await page.evaluate(() => [...document.querySelectorAll('body *')]
      .filter((e) => e.checkVisibility({ opacityProperty: true }))
      .map((e) => ({ e, s: getComputedStyle(e) }))
      .filter(({ s }) => s.outlineStyle !== 'none' && parseFloat(s.outlineWidth) > 0)
      .map(({ e, s }) => ({ what: e.id || e.textContent.trim().slice(0, 30) || e.tagName, color: s.outlineColor, width: s.outlineWidth })));
    const focused = await page.evaluate(() => document.activeElement.id || document.activeElement.tagName);
    assert.equal(ringed.length, 1, `focus on ${focused}: rings on ${JSON.stringify(ringed)}`);
    assert.ok(parseFloat(ringed[0].width) >= 2, `focus ring of ${focused}: ${ringed[0].width}`);
    assert.ok(contrast(ringed[0].color, page_) >= 3, `focus ring of ${focused}: ${ringed[0].color} on ${page_}`);
  }
  const fields = await page.evaluate(() => [...document.querySelectorAll('input:not([type=checkbox]):not([type=file]), select')]
    .filter((e) => e.checkVisibility() && !e.disabled)
    .map((e) => {
      let ground = e.parentElement;
      while (ground && getComputedStyle(ground).backgroundColor === 'rgba(0, 0, 0, 0)') ground = ground.parentElement;
      return { id: e.id || e.getAttribute('aria-label'), border: getComputedStyle(e).borderTopColor,
        ground: getComputedStyle(ground ?? document.documentElement).backgroundColor };
    }));
  assert.ok(fields.length > 10, `fields found: ${fields.length}`);
  for (const { id, border, ground } of fields) {
    assert.ok(contrast(border, ground) >= 3, `${id}: border ${border} on ${ground}: ${contrast(border, ground).toFixed(2)}:1`);
  }
  await page.close();
});

test('a file chosen while work is in flight is read by fresh workers at once; one that fails leaves the previous record usable', async () => {
  const { page, problems } = await open(1280);
  const csv = (rows) => {
    const lines = ['time [s],Gyro X [deg/h]'];
    let state = 7;
    for (let i = 0; i < rows; i++) {
      state = (state * 16807) % 2147483647;
      lines.push(`${(i / 100).toFixed(2)},${(1000 + state / 2147483647).toPrecision(12)}`);
    }
    return Buffer.from(`${lines.join('\n')}\n`);
  };
  await page.waitForFunction(() => window.workersStarted >= Math.min(2, navigator.hardwareConcurrency || 2));
  // The demo's reading is in flight (its reply held): a new file replaces the workers.
  await page.evaluate(() => { window.holdReplies = true; });
  await page.click('#demo');
  await page.waitForFunction(() => window.heldReplies.length > 0);
  const before = await page.evaluate(() => { window.holdReplies = false; return window.workersStarted; });
  await page.setInputFiles('#file', { name: 'next.csv', mimeType: 'text/csv', buffer: csv(4000) });
  await page.waitForFunction(() => document.body.dataset.state === 'done', null, { timeout: 120_000 });
  assert.ok(await page.evaluate(() => window.workersStarted) > before, 'the busy workers were not replaced');
  // The old reply, delivered now, changes nothing.
  await page.evaluate(() => window.releaseReplies());
  await new Promise((resolve) => setTimeout(resolve, 300));
  assert.equal(await page.evaluate(() => window.gyrokit.report?.settings?.column ?? window.gyrokit.settings?.column), 'Gyro X [deg/h]');
  assert.equal(await state(page), 'done');

  // A GMWM fit in flight, then a file that cannot be read: the error is shown, the record
  // analysed before is read into the new workers again, the fit's state is reset, asking the
  // replaced workers for more says so (never waits for ever), and Analyse works.
  await page.selectOption('#s-model', 'auto');
  await page.evaluate(() => { window.holdReplies = true; });
  await page.click('#fit-gmwm');
  await page.waitForFunction(() => window.heldReplies.length > 0);
  const again = await page.evaluate(() => { window.holdReplies = false; return window.workersStarted; });
  await page.setInputFiles('#file', { name: 'bad.csv', mimeType: 'text/csv', buffer: Buffer.from('t,gx\n0,1\n0.01,2\n0.02,3,4\n') });
  await page.waitForSelector('body[data-state="error"]');
  assert.ok(await page.evaluate(() => window.workersStarted) > again, 'the busy workers were not replaced');
  assert.match(await page.textContent('#error'), /line 4/);
  await page.evaluate(() => { window.heldReplies.splice(0); });
  assert.doesNotMatch(await page.textContent('#gmwm-status'), /^Fitting/);
  await page.click('#fit-gmwm');
  await page.waitForFunction(() => /press Analyse/.test(document.getElementById('gmwm-status').textContent), null, { timeout: 30_000 });
  await page.click('#run');
  await page.waitForFunction(() => document.body.dataset.state === 'done', null, { timeout: 120_000 });
  assert.deepEqual(problems.console, []);
  await page.close();
});

test('a cancel reads the record again as it was read: a log\'s chosen topic stays the one analysed', async () => {
  const { page, problems } = await open(1280);
  await page.setInputFiles('#file', RECORDS[2]);
  await page.waitForFunction(() => ['done', 'error'].includes(document.body.dataset.state), null, { timeout: 120_000 });
  await page.selectOption('#s-topic', '/imu1');
  await page.waitForFunction(() => document.body.dataset.state === 'done' && /\/imu1/.test(document.getElementById('table-meta').textContent), null, { timeout: 120_000 });
  assert.match(await page.textContent('#status'), /\b80 samples analysed/);
  await page.evaluate(() => { window.holdReplies = true; });
  await page.click('#run');
  await page.waitForFunction(() => window.heldReplies.length > 0);
  await page.evaluate(() => { window.holdReplies = false; });
  await page.click('#cancel');
  await page.waitForFunction(() => /^Cancelled/.test(document.getElementById('status').textContent) && !/loading/.test(document.getElementById('status').textContent));
  await page.evaluate(() => { window.heldReplies.splice(0); });
  await page.click('#run');
  await page.waitForFunction(() => document.body.dataset.state === 'done', null, { timeout: 120_000 });
  assert.match(await page.textContent('#status'), /\b80 samples analysed/, 'after the cancel, another topic was analysed');
  assert.deepEqual(problems.console, []);
  await page.close();
});
