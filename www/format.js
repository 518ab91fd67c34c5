// How the page writes a measured value with its interval (issue 21, point 2): as metrologists
// do, to the digit of the interval's second significant figure, the value and both ends alike.
// Pure functions, tested in node (tests/format.test.mjs).

/** `{ value, low, high }` as text, rounded to the decade of the interval width's second
 * significant digit: 0.001979616 in 0.001958038 … 0.002000961 (width 4.3e-5) is written
 * 0.001980 in 0.001958 … 0.002001. Fixed notation for magnitudes in [1e-3, 1e7), exponent
 * notation otherwise (the same digit kept), unless `notation` ('fixed' or 'exponent', as
 * columnNotation gives it for a table column) says which. Without a usable interval:
 * `fallback`. */
export function formatMeasured(value, low, high, fallback, notation = null) {
  const width = high - low;
  if (![value, low, high].every(Number.isFinite) || !(width > 0)) {
    return { value: fallback(value), low: fallback(low), high: fallback(high) };
  }
  const write = writer(Math.floor(Math.log10(width)) - 1, notation);
  return { value: write(value), low: write(low), high: write(high) };
}

/** Writes numbers to the decade `step` of their last digit, in `notation` (null: each by its
 * magnitude). */
function writer(step, notation) {
  return (v) => {
    if (v === 0) return '0';
    const magnitude = Math.abs(v);
    if (notation === 'fixed' || (notation == null && fixedRange(magnitude))) {
      if (step >= 0) return String(Math.round(v / 10 ** step) * 10 ** step);
      return v.toFixed(Math.min(20, -step));
    }
    const digits = Math.floor(Math.log10(magnitude)) - step; // digits after the first
    if (digits < 0) return '0';
    return v.toExponential(Math.min(16, digits));
  };
}

/** An estimate and its standard error as metrologists write them: the error to two
 * significant digits, the estimate to the same digit (−0.99634 ± 0.0012 is −0.9963 and
 * 0.0012), each in its column's notation (null: by its magnitude). Without a usable error:
 * `fallback` for both. */
export function formatWithError(value, error, fallback, notation = null, errorNotation = notation) {
  if (!Number.isFinite(value) || !Number.isFinite(error) || !(error > 0)) {
    return { value: fallback(value), error: Number.isFinite(error) ? fallback(error) : '—' };
  }
  const step = Math.floor(Math.log10(error)) - 1;
  return { value: writer(step, notation)(value), error: writer(step, errorNotation)(error) };
}

/** Plain numbers of one table column (no interval): seven significant digits, in one notation
 * for the whole column (columnNotation of `values`); a dash for what is not finite. */
export function columnFormatter(values) {
  const notation = columnNotation(values);
  return (v) => {
    if (!Number.isFinite(v)) return '—';
    if (v === 0) return '0';
    return notation === 'fixed' ? String(Number(v.toPrecision(7))) : v.toExponential(6);
  };
}

const fixedRange = (magnitude) => magnitude >= 1e-3 && magnitude < 1e7;

/** One notation for a table column (issue 21, point 2): 'exponent' when any of its non-zero
 * finite `values` (values and interval ends) is outside [1e-3, 1e7), else 'fixed'; the
 * argument `notation` of formatMeasured. */
export function columnNotation(values) {
  const shown = values.filter((v) => Number.isFinite(v) && v !== 0).map(Math.abs);
  return shown.every(fixedRange) ? 'fixed' : 'exponent';
}

/** The relative size below which a mean is rounding: the mean of n values carries an error of
 * about ε·√n standard deviations (ε = 2.2e-16), under 1e-12 for any record a page can hold. */
export const ROUNDING = 1e-12;

/** A mean written as 0 when it is below rounding against the values' spread (a demeaned
 * signal's −6.2e-17 is 0), with the tolerance said; else `fallback(mean)`. */
export function formatMean(mean, variance, fallback) {
  return formatRounded(mean, Math.sqrt(variance), fallback, '|mean|');
}

/** A value written as 0 when it is below rounding against `spread` (ROUNDING·spread; a
 * dimensionless statistic such as a skewness takes spread 1), with the tolerance said as
 * `what` < …, or briefly as 0 (< …) when `what` is ''; else `fallback(value)`. */
export function formatRounded(value, spread, fallback, what = '|value|') {
  const tolerance = ROUNDING * spread;
  if (Number.isFinite(value) && tolerance > 0 && Math.abs(value) < tolerance) {
    return what === '' ? `0 (< ${tolerance.toExponential(0)})` : `0 (${what} < ${tolerance.toExponential(0)}, rounding)`;
  }
  return fallback(value);
}
