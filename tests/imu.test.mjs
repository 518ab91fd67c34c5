// The page's checks before an analysis (www/imu.js; issue 19, point 0): units named by the
// readers are mapped, never guessed; a spread that fits another unit, a gravity norm that is 1 g
// only in another unit, a rate outside 1 Hz … 100 kHz and a short record are reported.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import {
  G, GYRO_UNITS, ACCEL_UNITS, configModels, impliedDensity, isIncrement, knownUnit, rateUnitOf, roleOf, sanityChecks, summaryRows,
  unitsBySpread, unitsFor,
} from '../www/imu.js';

const DEG = Math.PI / 180;
/** The first-difference spread of white noise of density n (SI unit/√Hz) sampled at f. */
const spreadOf = (n, f) => n * Math.sqrt(2 * f);

test('reader units map to the page\'s names, and nothing else does', () => {
  assert.equal(knownUnit('gyro', 'rad/s'), 'rad/s');
  assert.equal(knownUnit('gyro', 'deg/s'), 'deg/s');
  assert.equal(knownUnit('gyro', '°/h'), 'deg/h');
  assert.equal(knownUnit('accel', 'm/s^2'), 'm/s^2');
  assert.equal(knownUnit('accel', 'm/s²'), 'm/s^2');
  assert.equal(knownUnit('accel', 'µg'), 'ug');
  assert.equal(knownUnit('gyro', 'm/s^2'), null); // a unit of the other sensor
  assert.equal(knownUnit('gyro', 'furlong'), null);
  assert.equal(knownUnit('gyro', null), null);
  assert.equal(roleOf(null, 'deg/h'), 'gyro');
  assert.equal(roleOf('other', 'g'), 'accel');
  assert.equal(roleOf(null, null), 'other');
  assert.equal(roleOf('time', 's'), 'time');
});

test('the implied density inverts the white-noise spread', () => {
  const n = 1.888e-4;
  assert.ok(Math.abs(impliedDensity(spreadOf(n, 400), 400, 1) / n - 1) < 1e-12);
  // 1 °/√h is (π/180)/60 rad/s/√Hz.
  const spread = spreadOf((1 * DEG) / 60, 100) / GYRO_UNITS['deg/h'];
  assert.ok(Math.abs(impliedDensity(spread, 100, GYRO_UNITS['deg/h']) / ((1 * DEG) / 60) - 1) < 1e-12);
});

test('rad/s read as °/h is caught (the MTi-G case: ARW 1.9 °/√h)', () => {
  const spread = spreadOf((1.9 * DEG) / 60, 100); // in rad/s
  const checks = sanityChecks({ rate: 100, rows: 1e5, columns: [{ label: 'gx', role: 'gyro', unit: 'deg/h', mean: 0, spread }] });
  assert.equal(checks.length, 1, JSON.stringify(checks));
  assert.ok(checks[0].blocking);
  assert.match(checks[0].text, /“gx” read as °\/h .* implausible for a gyro; its spread fits °\/s or rad\/s/);
  assert.deepEqual(sanityChecks({ rate: 100, rows: 1e5, columns: [{ label: 'gx', role: 'gyro', unit: 'rad/s', mean: 0, spread }] }), []);
  // (Δθ in ° per sample at 100 Hz is 100 °/s per unit: near rad/s, so it fits too.)
  assert.deepEqual(unitsBySpread('gyro', spread, 100), ['deg/s', 'rad/s', 'deg']);
});

test('rows skipped in a file with no time column hold the run; with stamps they do not', () => {
  const warnings = ['skipped 2 bad rows (lines 52, 72)'];
  const checks = sanityChecks({ rate: 100, rows: 1e5, columns: [], warnings });
  assert.equal(checks.length, 1, JSON.stringify(checks));
  assert.ok(checks[0].blocking);
  assert.match(checks[0].text, /^The reader skipped 2 bad rows \(lines 52, 72\) and the file has no time column/);
  assert.deepEqual(sanityChecks({ rate: 100, rows: 1e5, columns: [], warnings, timeColumn: 't [s]' }), []);
});

test('accelerometers: a gravity norm of 1 g only in another unit is caught', () => {
  const at = (unit, means) => sanityChecks({
    rate: 200, rows: 1e6,
    columns: means.map((mean, i) => ({ label: 'xyz'[i], role: 'accel', unit, mean, spread: spreadOf(2.5e-3, 200) / ACCEL_UNITS[unit] })),
  });
  // m/s² values read as g.
  const wrong = at('g', [0.3, -0.2, 9.79]);
  assert.equal(wrong.filter((c) => /gravity/.test(c.text)).length, 1, JSON.stringify(wrong));
  // The same values declared in m/s², and g values declared in g: nothing to say about gravity.
  assert.deepEqual(at('m/s^2', [0.3, -0.2, 9.79]).filter((c) => /gravity/.test(c.text)), []);
  assert.deepEqual(at('g', [0.03, -0.02, 0.998]).filter((c) => /gravity/.test(c.text)), []);
  assert.equal(G, 9.80665);
});

test('a rate outside 1 Hz … 100 kHz blocks; a short record warns without blocking', () => {
  const col = [{ label: 'gx', role: 'gyro', unit: 'rad/s', mean: 0, spread: spreadOf(1e-4, 0.2) }];
  const slow = sanityChecks({ rate: 0.2, rows: 1e5, columns: col });
  assert.ok(slow.some((c) => c.blocking && /0\.2 Hz is outside/.test(c.text)), JSON.stringify(slow));
  const short = sanityChecks({ rate: 100, rows: 5000, columns: [{ ...col[0], spread: spreadOf(1e-4, 100) }] });
  assert.equal(short.length, 1);
  assert.equal(short[0].blocking, false);
  assert.match(short[0].text, /lasts 50 s, under 100 s/);
});

test('the summary row takes the largest axis, and the mean', () => {
  assert.deepEqual(summaryRows([1, 3, 2]), { largest: 3, mean: 2 });
  assert.deepEqual(summaryRows([null, 2, NaN]), { largest: 2, mean: 2 });
  assert.deepEqual(summaryRows([null]), { largest: null, mean: null });
});

test('increments: Δθ and Δv per sample are offered, analysed as Δ·rate, and checked as such', () => {
  assert.deepEqual(unitsFor('gyro').filter((u) => isIncrement('gyro', u)), ['rad', 'deg']);
  assert.deepEqual(unitsFor('accel').filter((u) => isIncrement('accel', u)), ['m/s']);
  assert.equal(rateUnitOf('gyro', 'rad'), 'rad/s');
  assert.equal(rateUnitOf('gyro', 'deg'), 'deg/s');
  assert.equal(rateUnitOf('accel', 'm/s'), 'm/s^2');
  assert.equal(rateUnitOf('gyro', 'deg/h'), 'deg/h');
  // The readers' spellings of increments (dtheta_x [rad], dv_z_mps) map; the other sensor's do not.
  assert.equal(knownUnit('gyro', 'rad'), 'rad');
  assert.equal(knownUnit('accel', 'm/s'), 'm/s');
  assert.equal(knownUnit('gyro', 'm/s'), null);
  assert.equal(knownUnit('accel', 'rad'), null);
  // Δv at 200 Hz at rest: the means add up to g/200 per sample. Declared Δv: nothing to say;
  // declared m/s², the norm is 1 g only as Δv: said.
  const rate = 200;
  const columns = (unit) => [0.0015, -0.001, G / rate].map((mean, i) => ({
    label: 'xyz'[i], role: 'accel', unit, mean, spread: spreadOf(2.5e-3, rate) / rate,
  }));
  assert.deepEqual(sanityChecks({ rate, rows: 1e6, columns: columns('m/s') }), []);
  const wrong = sanityChecks({ rate, rows: 1e6, columns: columns('m/s^2') }).filter((c) => /gravity/.test(c.text));
  assert.equal(wrong.length, 1);
  assert.match(wrong[0].text, /in Δv in m\/s per sample/);
});

test('a config keeps every axis in its place: one without a fit is null and named, never dropped', () => {
  const axes = [
    { role: 'gyro', label: 'gx' }, { role: 'gyro', label: 'gy' }, { role: 'gyro', label: 'gz' },
    { role: 'accel', label: 'ax' }, { role: 'accel', label: 'ay' }, { role: 'accel', label: 'az' },
  ];
  const fits = { gx: 'mx', gz: 'mz', ax: 'ma', ay: 'mb', az: 'mc' };
  const { input, warnings } = configModels(axes, (a) => ({ model: fits[a.label] ?? null, reason: 'too few τ' }));
  // Before: .filter(Boolean) gave [mx, mz], written as axes 1 and 2.
  assert.deepEqual(input, { gyro: ['mx', null, 'mz'], accel: ['ma', 'mb', 'mc'] });
  assert.deepEqual(warnings, ['WARNING: gyro axis y (gy): no fit (too few τ); the values below exclude it']);
  // No axis of a sensor fitted: the sensor is left out, and each axis named.
  const none = configModels(axes.slice(3), () => ({ model: null, reason: undefined }));
  assert.deepEqual(none.input, {});
  assert.equal(none.warnings.length, 3);
  assert.match(none.warnings[0], /^WARNING: accel axis x \(ax\): no fit \(not fitted\); no accel value is written$/);
});
