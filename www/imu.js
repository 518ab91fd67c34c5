// What the page needs to know about a record's columns before it may analyse them, and the
// sanity checks it runs first (issue 19, point 0: no silent guesses). Pure functions of the
// record's summary, so they are tested in node (tests/imu.test.mjs) without a browser.

/** Standard gravity, m/s² (the conventional value, CGPM 1901). */
export const G = 9.80665;

/** The rate units a gyro column may have, as rad/s per unit. */
export const GYRO_UNITS = {
  'deg/h': Math.PI / 180 / 3600,
  'deg/s': Math.PI / 180,
  'rad/s': 1,
};

/** The units an accelerometer column may have, as m/s² per unit. */
export const ACCEL_UNITS = { 'm/s^2': 1, g: G, mg: G / 1e3, ug: G / 1e6 };

/** Per-sample increments a column may hold instead of rates (Δθ, Δv integrated over one sample,
 * as many IMUs and PX4 log them), each with the rate unit that Δ·rate is in. */
export const INCREMENT_UNITS = { gyro: { rad: 'rad/s', deg: 'deg/s' }, accel: { 'm/s': 'm/s^2' } };

/** How each unit is written on the page. */
export const UNIT_TEXT = {
  'deg/h': '°/h', 'deg/s': '°/s', 'rad/s': 'rad/s', 'm/s^2': 'm/s²', g: 'g', mg: 'mg', ug: 'µg',
  rad: 'Δθ in rad per sample', deg: 'Δθ in ° per sample', 'm/s': 'Δv in m/s per sample',
};

/** The units offered for a role (none for time and other columns): rates, then increments. */
export function unitsFor(role) {
  if (role === 'gyro') return [...Object.keys(GYRO_UNITS), ...Object.keys(INCREMENT_UNITS.gyro)];
  if (role === 'accel') return [...Object.keys(ACCEL_UNITS), ...Object.keys(INCREMENT_UNITS.accel)];
  return [];
}

/** The rate unit a column's values are analysed in: its own, or for increments that of Δ·rate. */
export function rateUnitOf(role, unit) {
  return INCREMENT_UNITS[role]?.[unit] ?? unit;
}

/** Whether `unit` is a per-sample increment for `role`. */
export function isIncrement(role, unit) {
  return INCREMENT_UNITS[role]?.[unit] != null;
}

/** The factor from a column's values to SI rates (rad/s, m/s²) at `rate` Hz. */
function siFactor(role, unit, rate) {
  const table = role === 'gyro' ? GYRO_UNITS : ACCEL_UNITS;
  return isIncrement(role, unit) ? table[rateUnitOf(role, unit)] * rate : table[unit];
}

/** A detected unit in the reader's spelling (`m/s^2`, `deg/s`, `rad/s`, …) mapped to the page's
 * name for it, or null when the page has no such unit for the role. */
export function knownUnit(role, unit) {
  if (unit == null) return null;
  const u = String(unit).trim().toLowerCase().replace('µ', 'u').replace('²', '^2').replace(/\s+/g, '');
  const aliases = {
    'deg/h': 'deg/h', '°/h': 'deg/h', dph: 'deg/h',
    'deg/s': 'deg/s', '°/s': 'deg/s', dps: 'deg/s',
    'rad/s': 'rad/s',
    'm/s^2': 'm/s^2', 'm/s2': 'm/s^2', 'ms^-2': 'm/s^2', mps2: 'm/s^2',
    g: 'g', mg: 'mg', ug: 'ug',
    rad: 'rad', deg: 'deg', '°': 'deg', 'm/s': 'm/s',
  };
  const name = aliases[u] ?? null;
  return name != null && unitsFor(role).includes(name) ? name : null;
}

/** The role a column has when the reader gave none but its unit tells (a rate unit: a gyro). */
export function roleOf(role, unit) {
  if (role && role !== 'other') return role;
  for (const r of ['gyro', 'accel']) if (knownUnit(r, unit)) return r;
  return role ?? 'other';
}

/** Bounds of the sample rates the page accepts without asking, Hz. */
export const RATE_RANGE = [1, 1e5];
/** The shortest record for Allan work without a warning, s. */
export const MIN_DURATION = 100;

/**
 * The white-noise density a column's point-to-point spread implies, in the SI unit of the
 * sensor (rad/s/√Hz for a gyro, m/s²/√Hz for an accelerometer): for white noise of density N
 * sampled at f, the first difference has standard deviation N·√(2f).
 */
export function impliedDensity(spread, rate, factor) {
  return (spread * factor) / Math.sqrt(2 * rate);
}

/** Plausible white-noise densities: gyros 3e-5 … 100 °/√h (navigation grade to the poorest
 * MEMS), accelerometers 1 µg/√Hz … 10 mg/√Hz. Outside these, the unit is likely wrong. */
const PLAUSIBLE = {
  gyro: [3e-5 * (Math.PI / 180) / 60, 100 * (Math.PI / 180) / 60],
  accel: [1e-6 * G, 1e-2 * G],
};

/** The units of a role under which a column's spread gives a plausible white-noise density
 * (the spread cannot tell units apart that differ by less than the plausible range, such as
 * °/s and rad/s: all of them are given). Empty when none fits or nothing is known. */
export function unitsBySpread(role, spread, rate) {
  const range = PLAUSIBLE[role];
  if (!range || !(spread > 0) || !(rate > 0)) return [];
  return unitsFor(role)
    .filter((u) => { const n = impliedDensity(spread, rate, siFactor(role, u, rate)); return n >= range[0] && n <= range[1]; });
}

/** Whether a reader's warning says the logger subsampled the topic (PX4's per-IMU topics). */
export function isSubsampled(text) {
  return text.startsWith('subsampled:');
}

/**
 * The checks before a run, each `{ text, blocking }`: a blocking one stops the automatic start
 * (the user reads it and presses Analyse). `columns` are the columns to analyse, each
 * `{ label, role, unit, mean, spread }` (spread: the standard deviation of the first
 * difference); `rate` in Hz; `rows` the record's length; `warnings` the reader's (its
 * `subsampled:` ones block); `timeColumn` the time column's name, null when there is none
 * (rows the reader skipped then hold the run: nothing shows where they were).
 */
export function sanityChecks({ columns, rate, rows, warnings = [], timeColumn = null }) {
  // A log reader's `subsampled:` warning (the logger kept part of the sensor's samples: noise
  // figures from them are not the sensor's) holds the run until the user has seen it.
  const out = warnings.map(String).filter(isSubsampled).map((text) => ({ blocking: true, text }));
  // Rows skipped where no stamps show the gaps: the samples either side are joined silently.
  const skipped = warnings.map(String).find((w) => /^skipped \d+ bad rows?/.test(w));
  if (skipped && timeColumn == null) {
    out.push({ blocking: true, text: `The reader ${skipped} and the file has no time column: the samples either side of each skipped row are joined as if one sample period apart. Check that they are few, then press Analyse.` });
  }
  if (!(rate > 0) || !Number.isFinite(rate)) return out;
  if (rate < RATE_RANGE[0] || rate > RATE_RANGE[1]) {
    out.push({ blocking: true, text: `The sample rate ${fmt(rate)} Hz is outside ${RATE_RANGE[0]} Hz … ${fmt(RATE_RANGE[1])} Hz: check it (a time column in ms read as s gives 1000× too low).` });
  }
  const duration = rows / rate;
  if (duration < MIN_DURATION) {
    out.push({ blocking: false, text: `The record lasts ${fmt(duration)} s, under ${MIN_DURATION} s: the Allan deviation reaches only τ ≤ ${fmt(duration / 9)} s, too short for bias instability and rate random walk.` });
  }
  for (const c of columns) {
    if (!c.unit) continue;
    const fits = unitsBySpread(c.role, c.spread, rate);
    if (fits.length > 0 && !fits.includes(c.unit)) {
      const n = impliedDensity(c.spread, rate, siFactor(c.role, c.unit, rate));
      const sensor = c.role === 'gyro' ? 'gyro' : 'accelerometer';
      out.push({ blocking: true, text: `“${c.label}” read as ${UNIT_TEXT[c.unit]} gives a white-noise density of ${fmt(n)} ${c.role === 'gyro' ? 'rad/s/√Hz' : 'm/s²/√Hz'}, implausible for a ${sensor}; its spread fits ${fits.map((u) => UNIT_TEXT[u]).join(' or ')}. Check the unit.` });
    }
  }
  out.push(...gravityCheck(columns.filter((c) => c.role === 'accel' && c.unit), rate));
  return out;
}

/** At rest the accelerometers' means add up to 1 g: a norm near 1 g only in another unit means
 * the unit is wrong. */
function gravityCheck(accels, rate) {
  if (accels.length === 0) return [];
  const units = new Set(accels.map((c) => c.unit));
  if (units.size !== 1) return [];
  const [unit] = units;
  const raw = Math.hypot(...accels.map((c) => c.mean));
  const near = (v) => Math.abs(v - G) < 0.1 * G;
  const asDeclared = raw * siFactor('accel', unit, rate);
  if (near(asDeclared)) return [];
  const other = unitsFor('accel').map((u) => [u, siFactor('accel', u, rate)]).find(([u, f]) => u !== unit && near(raw * f));
  if (!other) return [];
  const names = accels.map((c) => `“${c.label}”`).join(', ');
  return [{ blocking: true, text: `The mean specific force of ${names} is ${fmt(asDeclared)} m/s² in ${UNIT_TEXT[unit]}, but ${fmt(raw * other[1])} m/s² (1 g, gravity at rest) in ${UNIT_TEXT[other[0]]}: check the unit.` }];
}

/** The per-axis summary rows as Kalibr users take them: the largest of each term, and the mean. */
export function summaryRows(values) {
  const live = values.filter((v) => Number.isFinite(v));
  if (live.length === 0) return { largest: null, mean: null };
  return { largest: Math.max(...live), mean: live.reduce((s, v) => s + v, 0) / live.length };
}

/** The models a filter config is written from, per sensor in axis order. An axis without a
 * model stays in its place as null, so the files keep the axes' names (x, y, z by position), and
 * is named in a WARNING line of each file; a sensor none of whose axes has a model is left out,
 * named the same way. `axes`: [{ role, label }]; `modelOf(axis)`: { model, reason } (model null:
 * no fit, reason: why). Returns { input: { gyro?, accel? }, warnings: [line] }. */
export function configModels(axes, modelOf) {
  const input = {};
  const warnings = [];
  for (const role of ['gyro', 'accel']) {
    const members = axes.filter((a) => a.role === role);
    const entries = members.map((a) => ({ label: a.label, ...modelOf(a) }));
    const position = (i) => (entries.length === 3 ? 'xyz'[i] : String(i + 1));
    const fitted = entries.some((e) => e.model);
    entries.forEach((e, i) => {
      if (e.model) return;
      warnings.push(`WARNING: ${role} axis ${position(i)} (${e.label}): no fit (${e.reason || 'not fitted'}); `
        + (fitted ? 'the values below exclude it' : `no ${role} value is written`));
    });
    if (fitted) input[role] = entries.map((e) => e.model ?? null);
  }
  return { input, warnings };
}

function fmt(v) {
  if (!Number.isFinite(v)) return String(v);
  const a = Math.abs(v);
  return a !== 0 && (a < 1e-3 || a >= 1e6) ? v.toExponential(2) : String(Number(v.toPrecision(3)));
}
