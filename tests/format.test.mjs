// The page's writing of a value with its interval (www/format.js; issue 21, point 2).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { columnFormatter, columnNotation, formatMean, formatMeasured, formatRounded, formatWithError } from '../www/format.js';

const plain = (v) => String(v);

test('a value and its interval are written to the interval width\'s second digit', () => {
  assert.deepEqual(formatMeasured(0.001979616, 0.001958038, 0.002000961, plain),
    { value: '0.001980', low: '0.001958', high: '0.002001' });
  assert.deepEqual(formatMeasured(0.6498, 0.6483117, 0.6512577, plain),
    { value: '0.6498', low: '0.6483', high: '0.6513' });
  assert.deepEqual(formatMeasured(45.9, 43.7, 48.0, plain), { value: '45.9', low: '43.7', high: '48.0' });
  // A width of 70 has its second digit in the units; of 700, in the tens.
  assert.deepEqual(formatMeasured(1234.5, 1200, 1270, plain), { value: '1235', low: '1200', high: '1270' });
  assert.deepEqual(formatMeasured(12345, 12000, 12700, plain), { value: '12350', low: '12000', high: '12700' });
  // Exponent notation keeps the same digit.
  assert.deepEqual(formatMeasured(1.8941e-4, 1.885e-4, 1.904e-4, plain),
    { value: '1.894e-4', low: '1.885e-4', high: '1.904e-4' });
  assert.deepEqual(formatMeasured(2.557e-6, 1.1e-6, 4.0e-6, plain), { value: '2.6e-6', low: '1.1e-6', high: '4.0e-6' });
});

test('without a usable interval the fallback writes each number', () => {
  assert.deepEqual(formatMeasured(1.5, NaN, 2, plain), { value: '1.5', low: 'NaN', high: '2' });
  assert.deepEqual(formatMeasured(1.5, 2, 2, plain), { value: '1.5', low: '2', high: '2' });
  assert.deepEqual(formatMeasured(0, -1e-9, 1e-9, plain), { value: '0', low: '-1.0e-9', high: '1.0e-9' });
});

test('a mean below rounding is 0, with its tolerance; others as the fallback writes them', () => {
  assert.equal(formatMean(-6.2e-17, 0.25, plain), '0 (|mean| < 5e-13, rounding)');
  assert.equal(formatMean(1e-6, 0.25, plain), String(1e-6));
  assert.equal(formatMean(3.5, 0, plain), '3.5');
  assert.equal(formatMean(NaN, 1, plain), 'NaN');
});

test('one notation per column: exponent as soon as one value needs it, the same digits kept', () => {
  assert.equal(columnNotation([0.0712, 0.059, 0.081, 1.2]), 'fixed');
  assert.equal(columnNotation([0.0712, 0.059, 0.081, 1.9e-4]), 'exponent');
  assert.equal(columnNotation([0, NaN, 2]), 'fixed');
  assert.equal(columnNotation([]), 'fixed');
  // 0.071 (0.059 … 0.081) in a column that also holds 1.9e-4: 7.1e-2 (5.9e-2 … 8.1e-2).
  assert.deepEqual(formatMeasured(0.0712, 0.059, 0.081, plain, 'exponent'), { value: '7.1e-2', low: '5.9e-2', high: '8.1e-2' });
  // 1.894e-4 in a fixed column keeps its digit: 0.0001894.
  assert.deepEqual(formatMeasured(1.8941e-4, 1.885e-4, 1.904e-4, plain, 'fixed'), { value: '0.0001894', low: '0.0001885', high: '0.0001904' });
  // Without a notation each value picks its own, as before.
  assert.deepEqual(formatMeasured(0.0712, 0.059, 0.081, plain), { value: '0.071', low: '0.059', high: '0.081' });
});

test('an estimate with its standard error: the error to two digits, the estimate to the same digit', () => {
  assert.deepEqual(formatWithError(-0.996341, 0.00123, plain), { value: '-0.9963', error: '0.0012' });
  assert.deepEqual(formatWithError(5.81234, 0.0261, plain), { value: '5.812', error: '0.026' });
  assert.deepEqual(formatWithError(1.23456e-5, 3.4e-7, plain), { value: '1.235e-5', error: '3.4e-7' });
  assert.deepEqual(formatWithError(0.5671, 0.0123, plain, 'exponent'), { value: '5.67e-1', error: '1.2e-2' });
  assert.deepEqual(formatWithError(-0.99746, 9.5e-4, plain, 'fixed', 'exponent'), { value: '-0.99746', error: '9.5e-4' });
  assert.deepEqual(formatWithError(1.5, NaN, plain), { value: '1.5', error: '—' });
  assert.deepEqual(formatWithError(1.5, 0, plain), { value: '1.5', error: '0' });
});

test('plain numbers of a column share one notation', () => {
  const mixed = columnFormatter([5.812, 4.2e-4]);
  assert.deepEqual([mixed(5.812), mixed(4.2e-4), mixed(NaN), mixed(0)], ['5.812000e+0', '4.200000e-4', '—', '0']);
  const fixed = columnFormatter([5.812, 0.0042]);
  assert.deepEqual([fixed(5.812), fixed(0.0042)], ['5.812', '0.0042']);
});

test('a dimensionless statistic below rounding is 0 with its tolerance', () => {
  assert.equal(formatRounded(-1.994999e-16, 1, plain, '|skewness|'), '0 (|skewness| < 1e-12, rounding)');
  assert.equal(formatRounded(-1.2, 1, plain, '|kurtosis|'), '-1.2');
  assert.equal(formatRounded(3e-17, 1, plain, ''), '0 (< 1e-12)');
});
