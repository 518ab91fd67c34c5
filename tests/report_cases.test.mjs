// The node cases of ../shared/reports/bad-input-2026-12-16.md replayed as regression tests (issue 16:
// "Every bug in the report becomes a regression test"; done when the report's cases give a clear
// error or a correct answer, with 0 panics, 0 hangs, 0 silent wrong results and 0 data lost).
//
// Every node case whose outcome in the report is not ok/ok-error (misleading-error, panic, hang,
// silent-wrong, data-lost, leak) is rebuilt from the report's description and the snippets of its
// "Bugs" section, and judged by what a careful user needs: either a clean `Error` whose message
// names the right thing (the option, the argument, the value, the limit, the line), or a correct
// result (values checked: a rate from `time [ms]`, statistics of a series scaled by 1e300 against
// the same statistics of the unscaled series, no NaN/∞ where the answer is defined). Every 10th
// ok/ok-error case of each table is replayed too, to catch regressions. Each case runs in a fresh
// wasm instance with a time bound (tests/wasm_pool.mjs, shared with tests/hostile.test.mjs). The
// outcomes are tallied in the report's taxonomy and printed as "before (the report) → now".
//
// One test per case: it fails when a case is not ok/ok-error now, except the cases of `openToday`
// (known open bugs, each with its reason), whose test fails when the case has become ok/ok-error,
// so that the map is kept to what is really open. The chart cases count a trap as "n/a" (in node,
// plotters measures text through the DOM; the page's tests run them in Chromium). Cases that need gigabytes or minutes (#25, #30 and the memory table
// #992–#1003) run only with REPORT_HEAVY=1. Needs www/pkg/ (make build).
// Run: node --test tests/report_cases.test.mjs; REPORT_CASES=#25,#30 replays those cases only (heavy
// ones included); REPORT_LIST=1 prints every case's outcome (plain with `node tests/report_cases.test.mjs`,
// which node --test would escape). About 10 s on 2 cores (heavy cases left out).
//
// The page cases (P1…P94) run in Chromium and are not replayed here. The 38 that the report found
// wrong (not ok/ok-error), and which test of tests/e2e/ covers each (found by their P ids and by
// what the tests do):
//   covered, tests/e2e/robust.test.mjs:
//     P23 (two columns named gx)           'duplicate column names: each column is analysed, …'
//     P24 (1e5 columns × 2 rows)           'a file of 1e5 columns is shown within a second, …'
//     P25 (a trap kills the worker)        'after a trap in the worker the page replaces it, …'
//                                          (with p = 2^32−1 from a link, not the 50 MB line)
//     P46 (difference 4294967295 in a link) 'a tampered link fails cleanly, …' and the trap test
//     P54 (a file link, then difference 2^32−1) the trap test (a demo link; no file link)
//     P58–P62 (a report that fails to render), P64 (acf.values ±1.7e308),
//     P65 (plots.signal.value ±1.7e308)    'a report that cannot be shown leaves the view untouched; …'
//     P75 (CSV export after opening a report) the same test (#x-csv disabled)
//     P78 (Analyse clicked twice)          'Analyse clicked twice: done only for the second request'
//     (also P14, P15, P37, P44, ok-error in the report but with an inconsistent page state.)
//   covered, tests/e2e/report_page_cases.test.mjs (one test per case, named by its P id):
//     P10–P13, P16–P19, P26 (decimate of 5e6 in Chromium; the 105 MB file with REPORT_HEAVY=1),
//     P28, P41, P45, P48–P52, P84–P86, P89 (REPORT_HEAVY=1).
//   The 56 ok/ok-error P-cases are not listed one by one; tests/e2e/page.test.mjs ('a bad CSV sets
//   the error state, names the line, …') covers the kind of P5, P7–P9.
import { isMainThread } from 'node:worker_threads';
import { classify, runPool, serveCases } from './wasm_pool.mjs';

/** A case that has not answered after this long (ms) is a hang (unless the case sets its own). */
const TIME_BOUND = 8000;
const HEAVY = process.env.REPORT_HEAVY === '1';

/**
 * The cases that are known not to be ok/ok-error today: report id → why (the bug, in one line).
 * Each one's test fails once the case gives a clear error or a correct answer: then remove it.
 */
export const openToday = {
  // None: the last five (#992, #993, #999, #1000, #1001, heavy) give clean errors since the
  // series are copied in fallibly and analyze / analyzeNoise have their stated size bounds.
};

// ---- inputs ---------------------------------------------------------------------------------

const enc = (s) => new TextEncoder().encode(s);

/** A Park–Miller generator in (0, 1). */
function uniform(seed) {
  let s = (seed * 7919 + 17) % 2147483647;
  return () => ((s = (s * 16807) % 2147483647) / 2147483647);
}

/** n standard normal values (Box–Muller), deterministic for a seed. */
function white(n, seed = 1) {
  const u = uniform(seed);
  const x = new Float64Array(n);
  for (let i = 0; i < n; i += 2) {
    const r = Math.sqrt(-2 * Math.log(u()));
    const t = 2 * Math.PI * u();
    x[i] = r * Math.cos(t);
    if (i + 1 < n) x[i + 1] = r * Math.sin(t);
  }
  return x;
}

const cumsum = (x) => { let s = 0; return Float64Array.from(x, (v) => (s += v)); };
const put = (x, i, v) => { x[i] = v; return x; };
const alt = (n, a) => Float64Array.from({ length: n }, (_, i) => (i % 2 ? a : -a));
/** A random walk plus white noise: a gyro record that `analyze` (difference 1) takes. */
const walk = (n, seed = 3) => { const w = cumsum(white(n, seed)); const e = white(n, seed + 1); return w.map((v, i) => v + 2 * e[i]); };

/** The report's named series (1000 values unless the name says otherwise). */
const SERIES = {
  empty: () => new Float64Array(0),
  len1: () => new Float64Array([1.5]),
  len2: () => new Float64Array([1.5, 2.5]),
  len3: () => new Float64Array([1.5, 2.5, 0.5]),
  const1000: () => new Float64Array(1000).fill(100),
  'nan-in-1000': () => put(white(1000), 500, NaN),
  'inf-in-1000': () => put(white(1000), 10, Infinity),
  'neginf-in-1000': () => put(white(1000), 999, -Infinity),
  white1000: () => white(1000),
  huge1e300: () => white(1000).map((v) => v * 1e300),
  'huge1e308-alt': () => alt(1000, 1.7e308),
  'tiny1e-300': () => white(1000).map((v) => v * 1e-300),
  subnormal: () => white(1000).map((v) => v * 1e-310),
  randomwalk1000: () => cumsum(white(1000)),
  trend1000: () => white(1000).map((v, i) => i / 100 + v),
  bias1e12: () => white(1000).map((v) => v + 1e12),
  'strings-array': () => Array.from({ length: 10 }, (_, i) => `s${i}`),
  undefined: () => undefined,
};
/** The unscaled series behind a scaled one, and the factor. */
const SCALED = {
  huge1e300: ['white1000', 1e300],
  'huge1e308-alt': [() => alt(1000, 1), 1.7e308],
};

const ARMA11 = { ar: [0.5], ma: [0.3], sigma2: 1 };
const PAPER = { ar: [-0.5671, -0.2613, -0.0697], ma: [-0.9963], sigma2: 5.812 };
/** The default arguments after the series of each function in the report's `num-<fn>-<series>` cases. */
const CALL = {
  describe: (gk, x) => gk.describe(x),
  difference: (gk, x) => gk.difference(x),
  demean: (gk, x) => gk.demean(x),
  detrend: (gk, x) => gk.detrend(x),
  acf: (gk, x) => gk.acf(x, 5),
  pacf: (gk, x) => gk.pacf(x, 5),
  adfTest: (gk, x) => gk.adfTest(x, {}),
  kpssTest: (gk, x) => gk.kpssTest(x, {}),
  ljungBox: (gk, x) => gk.ljungBox(x, 5, {}),
  jarqueBera: (gk, x) => gk.jarqueBera(x),
  fitArma: (gk, x) => gk.fitArma(x, { p: 1, q: 1 }),
  selectArmaOrder: (gk, x) => gk.selectArmaOrder(x, { maxP: 2, maxQ: 1 }),
  kalmanFilter: (gk, x) => gk.kalmanFilter(x, ARMA11, { method: 'colored' }),
  'kalmanFilter-adaptive': (gk, x) => gk.kalmanFilter(x, ARMA11, { method: 'adaptive', rho: 0.5 }),
  allanDeviation: (gk, x) => gk.allanDeviation(x, { rate: 100 }),
  decimate: (gk, x) => gk.decimate(x, 10),
  analyze: (gk, x) => gk.analyze(x, { rate: 100 }),
};
const seriesOf = (s) => (typeof s === 'function' ? s() : SERIES[s]());

const gyro = (gk, n = 1e5) => gk.simulateGyro({ rate: 100, n, seed: 1, angleRandomWalk: 0.1 });
const curve = (gk) => gk.allanDeviation(gyro(gk), { rate: 100 });
const noise = (gk) => gk.fitNoiseModel(curve(gk));
/** `time,x` rows at 100 Hz (a time column), or `x,y` rows without one. */
const rowsCsv = (n, time) => enc(`${time ? 't,x' : 'x,y'}\n${Array.from({ length: n }, (_, i) => `${time ? i / 100 : Math.sin(i)},${Math.cos(i)}`).join('\n')}\n`);

// ---- judging ---------------------------------------------------------------------------------

/** Every finite-or-null check: the paths of NaN/±∞ numbers in a result (typed arrays included). */
function nonFinite(value, path = '', out = []) {
  if (typeof value === 'number') {
    if (!Number.isFinite(value)) out.push(`${path || 'value'}=${value}`);
  } else if (ArrayBuffer.isView(value) || Array.isArray(value)) {
    for (let i = 0; i < value.length && out.length < 5; i++) nonFinite(value[i], `${path}[${i}]`, out);
  } else if (value && typeof value === 'object') {
    for (const [k, v] of Object.entries(value)) nonFinite(v, path ? `${path}.${k}` : k, out);
  }
  return out;
}
const allFinite = (r) => { const bad = nonFinite(r); return bad.length === 0 || `non-finite: ${bad.join(', ')}`; };

/**
 * `base` with each number at a key in `powers` multiplied by k^power (the power of an array's
 * elements is its key's; '' is the top level), the rest unchanged: what f(k·x) must return.
 */
function scaled(base, k, powers, key = '') {
  const p = powers[key] ?? 0;
  const f = (v) => { let r = v; for (let i = 0; i < Math.abs(p); i++) r = p > 0 ? r * k : r / k; return r; };
  if (typeof base === 'number') return f(base);
  if (ArrayBuffer.isView(base)) return Float64Array.from(base, f);
  if (Array.isArray(base)) return base.map((v) => (typeof v === 'number' ? f(v) : scaled(v, k, powers, key)));
  if (base && typeof base === 'object') return Object.fromEntries(Object.entries(base).map(([kk, v]) => [kk, scaled(v, k, powers, kk)]));
  return base;
}

/** null when `a` equals `e` to `rtol` (arrays: relative to their largest element), else where not. */
function differs(a, e, rtol, path = '') {
  const num = (x, y, scale) => {
    if (Number.isNaN(y)) return Number.isNaN(x) ? null : `${path}: ${x}, expected NaN`;
    if (!Number.isFinite(y)) return x === y ? null : `${path}: ${x}, expected ${y}`;
    return typeof x === 'number' && Math.abs(x - y) <= rtol * scale + 1e-300 ? null : `${path}: ${x}, expected ${y}`;
  };
  if (typeof e === 'number') return num(a, e, Math.abs(e));
  if (ArrayBuffer.isView(e) || Array.isArray(e)) {
    if (!a || a.length !== e.length) return `${path}: length ${a?.length}, expected ${e.length}`;
    const finite = Array.from(e).filter((v) => typeof v === 'number' && Number.isFinite(v));
    const scale = finite.reduce((m, v) => Math.max(m, Math.abs(v)), 0);
    for (let i = 0; i < e.length; i++) {
      const d = typeof e[i] === 'number' ? num(a[i], e[i], Math.max(scale, Math.abs(e[i]))) : differs(a[i], e[i], rtol, `${path}[${i}]`);
      if (d) return d.startsWith(path) && typeof e[i] === 'number' ? `${path}[${i}]${d.slice(path.length)}` : d;
    }
    return null;
  }
  if (e && typeof e === 'object') {
    for (const [k, v] of Object.entries(e)) {
      const d = differs(a?.[k], v, rtol, path ? `${path}.${k}` : k);
      if (d) return d;
    }
    return null;
  }
  return a === e ? null : `${path}: ${JSON.stringify(a)}, expected ${JSON.stringify(e)}`;
}

/** A short description of a value for messages. */
function show(v) {
  try {
    return JSON.stringify(v, (k, x) => (ArrayBuffer.isView(x) ? Array.from(x.slice(0, 6)) : typeof x === 'number' && !Number.isFinite(x) ? String(x) : x)).slice(0, 200);
  } catch {
    return String(v).slice(0, 200);
  }
}

const matches = (want, message, gk) => (typeof want === 'function' ? want(message, gk) : [want].flat().every((re) => re.test(message)));
const wrongKinds = new Set(['silent-wrong', 'data-lost', 'leak']);

/**
 * Runs case `c` on `gk` and names its outcome in the report's taxonomy: a throw is a panic, a
 * misleading error (dirty, or not matching `c.error`) or ok-error; a value is ok when `c.value`
 * accepts it, else `c.wrong` (by default the report's outcome when it was a wrong value, else
 * silent-wrong). Chart cases call a trap n/a (node only).
 */
async function judge(gk, c) {
  let r;
  try {
    r = await c.run(gk);
  } catch (error) {
    const message = String(error?.message ?? error).slice(0, 300);
    const kind = classify(error);
    if (kind === 'panic') return { outcome: c.plot ? 'n/a' : 'panic', message };
    if (kind === 'dirty') return { outcome: 'misleading-error', message: `dirty: ${message}` };
    if (c.error && matches(c.error, message, gk)) return { outcome: 'ok-error', message };
    return { outcome: 'misleading-error', message: `${message} (wanted ${c.error ? `an error matching ${c.error}` : 'a result'})` };
  }
  const wrong = c.wrong ?? (wrongKinds.has(c.before) ? c.before : 'silent-wrong');
  if (!c.value) return { outcome: wrong, message: `returned ${show(r)}, wanted an error matching ${c.error}` };
  let verdict;
  try {
    verdict = c.value(r, gk);
  } catch (error) {
    verdict = `the check threw: ${error?.message ?? error}`;
    if (classify(error) === 'panic') return { outcome: 'panic', message: verdict };
  }
  return verdict === true ? { outcome: 'ok', message: '' } : { outcome: wrong, message: `${verdict}; returned ${show(r)}` };
}

// ---- the cases ----------------------------------------------------------------------------------

/** Value checks. */
const col = (r, i) => Array.from(r.data[i]);
const same = (a, b, tol = 1e-12) => a.length === b.length && a.every((v, i) => Math.abs(v - b[i]) <= tol * Math.max(1, Math.abs(b[i])));
const columnsAre = (names, values) => (r) => {
  if (JSON.stringify(r.columns) !== JSON.stringify(names)) return `columns ${JSON.stringify(r.columns)}, expected ${JSON.stringify(names)}`;
  for (const [i, v] of values.entries()) if (!same(col(r, i), v)) return `column ${names[i]} = ${JSON.stringify(col(r, i))}, expected ${JSON.stringify(v)}`;
  return true;
};
const valuesAre = (values) => (r) => (r.columns.length === values.length && values.every((v, i) => same(col(r, i), v))) || `read as ${r.columns.length} columns ${JSON.stringify(r.data.map((d) => Array.from(d).slice(0, 4)))}, expected ${JSON.stringify(values)}`;
const rateIs = (hz, tol = 1e-6) => (r) => (typeof r.sampleRate === 'number' && Math.abs(r.sampleRate / hz - 1) < tol) || `sampleRate ${r.sampleRate}, expected ${hz}`;
const either = (...checks) => (r, gk) => {
  const why = [];
  for (const check of checks) {
    const v = check(r, gk);
    if (v === true) return true;
    why.push(v);
  }
  return why.join('; or ');
};
const warns = (re) => (r) => (r.warnings ?? []).some((w) => re.test(w)) || `no warning matching ${re} (warnings ${JSON.stringify(r.warnings)})`;
/** f(k·x) against f(x) scaled (`powers`: the power of k per field), or the same error as f(x). */
const scaledLike = (call, base, k, powers, rtol = 1e-7) => (r, gk) => {
  let b;
  try {
    b = call(gk, seriesOf(base));
  } catch (error) {
    return `the unscaled series gives an error (${error.message}), the scaled one a result`;
  }
  return differs(r, scaled(b, k, powers), rtol) ?? true;
};
/** A buffer behind the returned columns no larger than 4× their values (plus 1 MiB). */
const buffersBounded = (rows) => (r) => {
  if (r.rows !== rows) return `rows ${r.rows}, expected ${rows}`;
  const buffers = new Set(r.data.map((d) => d.buffer));
  const held = [...buffers].reduce((s, b) => s + b.byteLength, 0);
  const need = r.data.reduce((s, d) => s + d.byteLength, 0);
  return held <= 4 * need + (1 << 20) || `the columns hold ${(held / 2 ** 20).toFixed(1)} MiB of buffer for ${(need / 2 ** 20).toFixed(2)} MiB of values`;
};
const noNaN = (r) => { const bad = []; (function walk(v, p) { if (typeof v === 'number' && Number.isNaN(v)) bad.push(p); else if (v && typeof v === 'object') for (const [k, x] of Object.entries(v)) walk(x, `${p}.${k}`); })(r, ''); return bad.length === 0 || `NaN at ${bad.slice(0, 3).join(', ')}`; };

const TOO_LARGE = /too large|overflow|too small|underflow|scale|range|not finite|finite/i;
/** A Kalman error that blames the data's scale, not option `r`, which was not given. */
const notOptionR = (m) => !/option `r`/.test(m) && /\bz\b|data|measurement|variance|large|small|scale|finite|R\b/.test(m);

function buildCases() {
  const list = [];
  const add = (id, table, before, name, spec) => list.push({ id: `#${id}`, table, before, name, ...spec });
  const csv = (id, before, name, spec) => add(id, 'csv', before, name, spec);
  const num = (id, before, name, spec) => add(id, 'num', before, name, spec);
  const an = (id, before, name, spec) => add(id, 'analyze', before, name, spec);
  const fu = (id, before, name, spec) => add(id, 'follow', before, name, spec);
  const mem = (id, before, name, spec) => add(id, 'mem', before, name, { heavy: true, alone: true, bound: 180_000, ...spec });
  const parse = (text, options) => (gk) => gk.parseCsv(typeof text === 'string' ? enc(text) : text, options);

  // ---- CSV reader: the cases that were not ok/ok-error --------------------------------------
  csv(5, 'misleading-error', 'csv-only-blank-lines', { run: parse('\n\n\r\n  \n'), error: (m) => /empty|no data/i.test(m) && !/expected a number/.test(m) });
  csv(12, 'misleading-error', 'csv-utf16le-nobom-numbers', {
    run: parse(Uint8Array.from([0x31, 0, 0x0a, 0, 0x32, 0, 0x0a, 0, 0x33, 0, 0x0a, 0])),
    error: /UTF-16|NUL\b|null byte|zero byte|binary/i,
  });
  csv(25, 'panic', 'csv-50MB-single-line-fields', { heavy: true, alone: true, bound: 120_000, run: parse('1.5,'.repeat(12.5e6)), error: [/line 1\b/, /fields|columns|wide/i] });
  csv(26, 'misleading-error', 'csv-50MB-single-number', { alone: true, bound: 30_000, run: parse('1'.repeat(5e7)), error: (m) => /line 1\b/.test(m) && !/no data rows/.test(m) });
  // The blank-separated reader meets the line-length limit before the width limit: either names
  // line 1 and a limit of the table's shape.
  csv(30, 'panic', 'csv-50MB-whitespace-line', { heavy: true, alone: true, bound: 120_000, run: parse('1.5 '.repeat(12.5e6)), error: [/line 1\b/, /fields|columns|wide|longer than \d+ bytes \(the limit\)/i] });
  csv(39, 'misleading-error', 'csv-tabs-spaces', { run: parse('  0\t1.0e-5   -2500\n  1\t2.0e-5   -2400\n'), value: valuesAre([[0, 1], [1e-5, 2e-5], [-2500, -2400]]) });
  csv(71, 'silent-wrong', 'csv-decimal-comma-single-col-noheader', {
    run: parse('0,0123\n-0,0456\n0,0789\n'), error: /decimal/i,
    value: either(valuesAre([[0.0123, -0.0456, 0.0789]]), warns(/decimal|comma/i)),
  });
  csv(74, 'silent-wrong', 'csv-thousands-unquoted-noheader', {
    run: parse('1,234.5\n2,345.6\n'), error: /thousand|decimal|separator/i,
    value: either(valuesAre([[1234.5, 2345.6]]), warns(/thousand|decimal|comma|separator/i)),
  });
  csv(83, 'misleading-error', 'csv-cr-only-bad-line5', { run: parse('a,b\r1,2\r3,4\r5,6\r7,x\r'), error: /line 5, column 2/ });
  csv(85, 'silent-wrong', 'csv-cr-only-ws', { run: parse('1 2\r3 4\r5 6\r'), value: valuesAre([[1, 3, 5], [2, 4, 6]]) });
  csv(86, 'misleading-error', 'csv-cr-only-single-col', { run: parse('x\r1\r2\r3\r'), value: columnsAre(['x'], [[1, 2, 3]]) });
  const ns = (n, header, eol = '\n') => {
    const t0 = 1403636579758555392n;
    return enc(`${header}${eol}${Array.from({ length: n }, (_, i) => `${t0 + BigInt(i) * 5000000n},${Math.sin(i).toFixed(6)}`).join(eol)}${eol}`);
  };
  csv(92, 'silent-wrong', 'csv-time-ns-epoch', { run: parse(ns(200, 'timestamp,gx')), value: either(rateIs(200), warns(/ns|nano|unit|rate|Hz/i)) });
  csv(93, 'silent-wrong', 'csv-time-ns-unit', { run: parse(ns(200, 'timestamp [ns],gx')), value: rateIs(200) });
  csv(94, 'silent-wrong', 'csv-time-ms-unit', { run: parse(`time [ms],gx\n${Array.from({ length: 100 }, (_, i) => `${5 * i},${Math.sin(i)}`).join('\n')}\n`), value: rateIs(200) });
  const euroc = (eol) => {
    const t0 = 1403636579758555392n;
    const head = '#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]';
    const rows = Array.from({ length: 200 }, (_, i) => [`${t0 + BigInt(i) * 5000000n}`, ...[1, 2, 3, 4, 5, 6].map((k) => Math.sin(i * k).toFixed(6))].join(','));
    return enc([head, ...rows].join(eol) + eol);
  };
  const eurocRead = (r) => {
    if (r.columns.length !== 7 || !/timestamp/.test(r.columns[0]) || !/w_RS_S_x/.test(r.columns[1])) return `columns ${JSON.stringify(r.columns)}`;
    return rateIs(200)(r);
  };
  csv(95, 'silent-wrong', 'csv-euroc', { run: parse(euroc('\n')), value: eurocRead });
  csv(96, 'silent-wrong', 'csv-euroc-crlf', { run: parse(euroc('\r\n')), value: eurocRead });
  csv(101, 'silent-wrong', 'csv-time-overflow-range', {
    run: parse('t,x\n-1.7e308,1\n0,2\n1.7e308,3\n'), error: /time|rate|step/i,
    value: (r) => r.sampleRate == null || Math.abs(r.sampleRate * 1.7e308 - 1) < 1e-6 || `sampleRate ${r.sampleRate} (steps of 1.7e308 s)`,
  });
  csv(102, 'silent-wrong', 'csv-time-tiny-steps', {
    run: parse('t,x\n0,1\n1e-320,2\n2e-320,3\n3e-320,4\n'), error: /time|rate|step/i,
    value: (r) => r.sampleRate == null || `sampleRate ${r.sampleRate} from steps of 1e-320 s (no finite rate exists)`,
  });
  const everyChunk = (bytes) => (gk) => {
    const messages = [];
    for (let size = 1; size <= 40; size++) {
      const p = new gk.CsvParser({});
      try {
        for (let at = 0; at < bytes.length; at += size) p.push(bytes.subarray(at, at + size));
        p.finish();
        messages.push('no error');
      } catch (error) {
        if (classify(error) !== 'clean') throw error;
        messages.push(error.message);
      } finally {
        p.free?.();
      }
    }
    return messages;
  };
  const allMatch = (re) => (r) => (new Set(r).size === 1 && re.test(r[0])) || `chunk sizes give ${JSON.stringify([...new Set(r)])}, wanted ${re}`;
  csv(108, 'misleading-error', 'csv-chunk-every-size-cr-bad', { run: everyChunk(enc('t,x\r0,1\r1,2\r2,q\r3,4\r')), value: allMatch(/CSV line 4, column 2/), wrong: 'misleading-error' });
  const hinted = (hint, time) => (gk) => {
    const p = new gk.CsvParser({ sizeHint: hint });
    p.push(rowsCsv(5000, time));
    return p.finish();
  };
  for (const [id, before, name, hint, time] of [
    [111, 'leak', 'csv-sizehint-x1000-time', 'x1000', true], [112, 'leak', 'csv-sizehint-x1000-notime', 'x1000', false],
    [115, 'leak', 'csv-sizehint-1e9-time', 1e9, true], [116, 'leak', 'csv-sizehint-1e9-notime', 1e9, false],
    [117, 'panic', 'csv-sizehint-1e10-time', 1e10, true], [118, 'leak', 'csv-sizehint-1e10-notime', 1e10, false],
    [119, 'panic', 'csv-sizehint-1e12-time', 1e12, true], [120, 'leak', 'csv-sizehint-1e12-notime', 1e12, false],
    [121, 'panic', 'csv-sizehint-1e15-time', 1e15, true], [122, 'leak', 'csv-sizehint-1e15-notime', 1e15, false],
    [123, 'panic', 'csv-sizehint-MAX_SAFE-time', Number.MAX_SAFE_INTEGER, true], [124, 'leak', 'csv-sizehint-MAX_SAFE-notime', Number.MAX_SAFE_INTEGER, false],
    [125, 'panic', 'csv-sizehint-1e300-time', 1e300, true], [126, 'leak', 'csv-sizehint-1e300-notime', 1e300, false],
  ]) {
    const size = hint === 'x1000' ? rowsCsv(5000, time).length * 1000 : hint;
    csv(id, before, name, { alone: true, bound: 20_000, run: hinted(size, time), error: /sizeHint/, value: buffersBounded(5000), wrong: 'leak' });
  }
  csv(129, 'panic', 'csv-sizehint-parseCsv-1e12', { alone: true, bound: 20_000, run: parse(rowsCsv(3000, true), { sizeHint: 1e12 }), error: /sizeHint/, value: buffersBounded(3000), wrong: 'leak' });
  csv(130, 'panic', 'csv-sizehint-parseCsv-1e10-notime', { alone: true, bound: 20_000, run: parse(enc('a,b\n1,2\n3,4\n'), { sizeHint: 1e10 }), error: /sizeHint/, value: buffersBounded(2), wrong: 'leak' });
  const bytesArg = /Uint8Array|bytes|byte array|ArrayBuffer|string/i;
  csv(141, 'misleading-error', 'csv-push-string', {
    run: (gk) => { const p = new gk.CsvParser({}); p.push('x\n1\n'); return p.finish(); },
    error: (m) => bytesArg.test(m) && !/no data rows/.test(m), value: columnsAre(['x'], [[1]]),
  });
  csv(142, 'misleading-error', 'csv-push-array-300', {
    run: (gk) => { const p = new gk.CsvParser({}); p.push(enc('x\n1\n2\n')); p.push([300, 10]); return p.finish(); },
    error: /Uint8Array|byte|300/i,
  });
  csv(143, 'misleading-error', 'csv-parse-string-arg', { run: (gk) => gk.parseCsv('x\n1\n2\n'), error: (m) => bytesArg.test(m) && !/no data rows/.test(m), value: columnsAre(['x'], [[1, 2]]) });
  csv(145, 'misleading-error', 'csv-parse-arraybuffer', { run: (gk) => gk.parseCsv(enc('x\n1\n2\n').buffer), error: (m) => bytesArg.test(m) && !/is empty/.test(m), value: columnsAre(['x'], [[1, 2]]) });
  const delimiterRefused = /option `delimiter`/;
  csv(153, 'silent-wrong', 'csv-opt-delim-dot', { run: parse('x,y\n1,-2\n3,4\n', { delimiter: '.' }), error: delimiterRefused });
  csv(155, 'silent-wrong', 'csv-opt-delim-e', { run: parse('x,y\n1,-2\n3,4\n', { delimiter: 'e' }), error: delimiterRefused });
  csv(171, 'silent-wrong', 'csv-opt-delim-minus-neg-numbers', { run: parse('1-2\n-3-4\n', { delimiter: '-' }), error: delimiterRefused });
  csv(172, 'silent-wrong', 'csv-opt-delim-dot', { run: parse('1.5\n2.5\n', { delimiter: '.' }), error: delimiterRefused });
  csv(173, 'silent-wrong', 'csv-opt-delim-e', { run: parse('1e5\n2e5\n', { delimiter: 'e' }), error: delimiterRefused });
  const commentTold = { error: /comment/, value: warns(/comment/i) };
  csv(159, 'data-lost', 'csv-opt-comment-digit', { run: parse('x,y\n1,-2\n3,4\n', { comment: '1' }), ...commentTold });
  csv(160, 'data-lost', 'csv-opt-comment-minus', { run: parse('x,y\n1,-2\n3,4\n', { comment: '-' }), ...commentTold });
  csv(161, 'data-lost', 'csv-opt-comment-equals-delim', { run: parse('x,y\n1,-2\n3,4\n', { comment: ',', delimiter: ',' }), ...commentTold });
  csv(174, 'data-lost', 'csv-opt-comment-minus', { run: parse('x\n1\n-2\n3\n', { comment: '-' }), ...commentTold });
  csv(175, 'data-lost', 'csv-opt-comment-digit', { run: parse('x\n1\n2\n10\n', { comment: '1' }), ...commentTold });
  csv(176, 'data-lost', 'csv-opt-comment-equals-delim', { run: parse(',x\n1,2\n', { comment: ',', delimiter: ',' }), ...commentTold });
  csv(188, 'misleading-error', 'csv-leading-space-comment', { run: parse('  # note\nx\n1\n2\n'), value: columnsAre(['x'], [[1, 2]]) });

  // ---- numeric API: the cases that were not ok/ok-error --------------------------------------
  const numCase = (id, before, fn, series, spec) => num(id, before, `num-${fn}-${series}`, { run: (gk) => CALL[fn](gk, seriesOf(series)), ...spec });
  /** The scale-invariant statistics: f(1e300·x) = f(x), or a clean "too large". */
  const invariant = (id, fn, series, powers = {}) => {
    const [base, k] = SCALED[series];
    const sameError = (m, gk) => { try { CALL[fn](gk, seriesOf(base)); return false; } catch (error) { return error.message === m; } };
    numCase(id, 'silent-wrong', fn, series, { error: (m, gk) => TOO_LARGE.test(m) || sameError(m, gk), value: scaledLike(CALL[fn], base, k, powers) });
  };
  const MOMENTS = { mean: 1, std: 1, min: 1, max: 1, variance: 2 };
  invariant(202, 'describe', 'huge1e300', MOMENTS);
  invariant(203, 'describe', 'huge1e308-alt', MOMENTS);
  numCase(221, 'silent-wrong', 'difference', 'huge1e308-alt', { error: TOO_LARGE, value: allFinite });
  invariant(239, 'demean', 'huge1e308-alt', { '': 1 });
  invariant(257, 'detrend', 'huge1e308-alt', { '': 1 });
  for (const [fn, ids] of [['acf', [274, 275]], ['pacf', [292, 293]], ['kpssTest', [328, 329]], ['ljungBox', [346, 347]], ['jarqueBera', [364, 365]]]) {
    invariant(ids[0], fn, 'huge1e300');
    invariant(ids[1], fn, 'huge1e308-alt');
  }
  // adfTest: everything scale-invariant but icBest, the AIC of the lag search, n·ln σ̂² + 2k,
  // which moves by m·ln k² (m the observations of the search's regressions, at most nobs).
  const adfScaled = (base, k) => (r, gk) => {
    const b = CALL.adfTest(gk, seriesOf(base));
    const d = differs({ ...r, icBest: 0 }, { ...b, icBest: 0 }, 1e-7);
    if (d) return d;
    if (r.icBest === null && b.icBest === null) return true;
    const m = (r.icBest - b.icBest) / (2 * Math.log(k));
    return (Math.abs(m - Math.round(m)) < 1e-6 && m >= 1 && m <= b.nobs + 1) || `icBest ${r.icBest}: not ${b.icBest} + m·ln k² for a whole m ≤ nobs (m = ${m})`;
  };
  for (const [id, series] of [[310, 'huge1e300'], [311, 'huge1e308-alt']]) {
    const [base, k] = SCALED[series];
    const sameError = (m, gk) => { try { CALL.adfTest(gk, seriesOf(base)); return false; } catch (error) { return error.message === m; } };
    numCase(id, 'silent-wrong', 'adfTest', series, { error: (m, gk) => TOO_LARGE.test(m) || sameError(m, gk), value: adfScaled(base, k) });
  }
  numCase(317, 'misleading-error', 'adfTest', 'bias1e12', {
    value: (r, gk) => {
      const b = gk.adfTest(white(1000), {});
      return (Math.abs(r.statistic - b.statistic) < 1e-3 * Math.abs(b.statistic) && r.usedLag === b.usedLag) || `statistic ${r.statistic} (lag ${r.usedLag}); without the offset ${b.statistic} (lag ${b.usedLag})`;
    },
  });
  for (const [id, series] of [[418, 'huge1e300'], [419, 'huge1e308-alt'], [420, 'tiny1e-300'], [421, 'subnormal']]) {
    numCase(id, 'misleading-error', 'kalmanFilter', series, { error: notOptionR, value: allFinite });
  }
  for (const [id, series] of [[436, 'huge1e300'], [437, 'huge1e308-alt'], [438, 'tiny1e-300'], [439, 'subnormal']]) {
    num(id, 'misleading-error', `num-kalmanFilter-adaptive-${series}`, { run: (gk) => CALL['kalmanFilter-adaptive'](gk, seriesOf(series)), error: notOptionR, value: allFinite });
  }
  const ALLAN = { dev: 1, low: 1, high: 1, error: 1 };
  numCase(454, 'silent-wrong', 'allanDeviation', 'huge1e300', { error: TOO_LARGE, value: scaledLike(CALL.allanDeviation, 'white1000', 1e300, ALLAN) });
  num(500, 'panic', 'difference-order-neg1', { run: (gk) => gk.difference([1, 2, 3], -1), error: [/order/, /-1/] });
  num(502, 'silent-wrong', 'difference-order-NaN', { run: (gk) => gk.difference([1, 2, 3], NaN), error: [/order/, /NaN/] });
  num(504, 'silent-wrong', 'difference-order-2^32+1', { run: (gk) => gk.difference([1, 4, 9, 16], 2 ** 32 + 1), error: [/order/, /4294967297|too large|at most|above/] });
  num(507, 'silent-wrong', 'difference-overflow', { run: (gk) => gk.difference([-1.7e308, 1.7e308]), error: TOO_LARGE, value: allFinite });
  num(512, 'silent-wrong', 'acf-nlags-NaN', { run: (gk) => gk.acf(white(100), NaN), error: [/nlags/, /NaN/] });
  num(513, 'silent-wrong', 'acf-nlags-2^32', { run: (gk) => gk.acf(white(100), 2 ** 32), error: /nlags/ });
  const ljungModelDf = { error: /modelDf|model_df/, value: noNaN };
  num(523, 'silent-wrong', 'ljungBox-modeldf-ge-lags', { run: (gk) => gk.ljungBox(white(100), 5, { modelDf: 5 }), ...ljungModelDf });
  num(524, 'silent-wrong', 'ljungBox-modeldf-gt-lags', { run: (gk) => gk.ljungBox(white(100), 5, { modelDf: 10 }), ...ljungModelDf });
  const arma2000 = (gk) => gk.simulateArma(ARMA11, 2000, 1);
  num(545, 'hang', 'fitArma-p20q10', { run: (gk) => gk.fitArma(arma2000(gk), { p: 20, q: 10 }), error: /`p`|`q`|order/, value: allFinite });
  num(565, 'panic', 'fitArma-p-2^32-1', { run: (gk) => gk.fitArma(arma2000(gk), { p: 4294967295, q: 0 }), error: /`p`/ });
  num(574, 'hang', 'selectArma-maxP20-maxQ10', { run: (gk) => gk.selectArmaOrder(arma2000(gk), { maxP: 20, maxQ: 10 }), error: /maxP|maxQ|grid|cells/, value: (r) => !!r.best || 'no best order' });
  const simN = /`n`|\bn\b/;
  num(579, 'panic', 'simulateArma-n-neg1', { run: (gk) => gk.simulateArma({ ar: [0.5] }, -1, 1), error: [simN, /-1/] });
  num(580, 'silent-wrong', 'simulateArma-n-2^32+5', { run: (gk) => gk.simulateArma({ ar: [0.5] }, 2 ** 32 + 5, 1), error: simN, value: (r) => r.length === 2 ** 32 + 5 || `length ${r.length}` });
  num(581, 'silent-wrong', 'simulateArma-n-NaN', { run: (gk) => gk.simulateArma({ ar: [0.5] }, NaN, 1), error: [simN, /NaN/] });
  num(584, 'panic', 'simulateArma-n-1e9', { alone: true, bound: 30_000, run: (gk) => gk.simulateArma({ ar: [0.5] }, 1e9, 1), error: simN });
  num(585, 'panic', 'simulateArma-n-3e8', { alone: true, bound: 60_000, run: (gk) => { const x = gk.simulateArma({ ar: [0.5] }, 3e8, 1); return { length: x.length, head: Array.from(x.subarray(0, 5)) }; }, error: simN, value: (r) => (r.length === 3e8 && r.head.every(Number.isFinite)) || `length ${r.length}` });
  num(603, 'silent-wrong', 'simulateArma-huge-sigma2', { run: (gk) => gk.simulateArma({ ar: [0.5], sigma2: 1e308 }, 10, 1), error: /sigma2/, value: allFinite });
  const z1000 = () => walk(1000, 5);
  num(631, 'silent-wrong', 'kalman-adaptive-rho1', { run: (gk) => gk.kalmanFilter(z1000(), ARMA11, { method: 'adaptive', rho: 1 }), error: [/rho/, /\b1\b/] });
  num(633, 'silent-wrong', 'kalman-adaptive-rho1.5', { run: (gk) => gk.kalmanFilter(z1000(), ARMA11, { method: 'adaptive', rho: 1.5 }), error: [/rho/, /1\.5/] });
  num(648, 'misleading-error', 'kalman-paper-huge-z', { run: (gk) => gk.kalmanFilter(z1000().map((v) => v * 1e300), PAPER, { method: 'colored' }), error: notOptionR, value: allFinite });
  num(656, 'silent-wrong', 'allan-rate-tiny', {
    run: (gk) => gk.allanDeviation(white(1e4), { rate: 1e-300 }), error: /rate/,
    value: (r, gk) => differs(r, scaled(gk.allanDeviation(white(1e4), { rate: 100 }), 1e302, { tau: 1, rate: -1 }), 1e-7) ?? true,
  });
  num(693, 'hang', 'allan-all-2e5', { bound: 10_000, run: (gk) => gk.allanDeviation(white(2e5), { rate: 100, taus: 'all' }), error: /taus|'all'|all/, value: (r) => r.tau.length > 1000 || `${r.tau.length} τ` });
  num(699, 'silent-wrong', 'allan-huge-values-phase', {
    run: (gk) => gk.allanDeviation(white(1e4).map((v) => v * 1e300), { rate: 1e-10, dataType: 'phase' }), error: TOO_LARGE,
    value: (r, gk) => differs(r, scaled(gk.allanDeviation(white(1e4), { rate: 1e-10, dataType: 'phase' }), 1e300, ALLAN), 1e-7) ?? true,
  });
  const edited = (edit, options) => (gk) => { const c = curve(gk); edit(c); return gk.fitNoiseModel(c, options); };
  num(708, 'silent-wrong', 'fitNoise-alpha-short', { run: edited((c) => { c.alpha = c.alpha.slice(0, 3); }), error: /alpha/ });
  num(709, 'silent-wrong', 'fitNoise-alpha-short-slopes', { run: edited((c) => { c.alpha = c.alpha.slice(0, 3); }, { method: 'slopes' }), error: /alpha/ });
  num(711, 'silent-wrong', 'fitNoise-neg-dev', { run: edited((c) => { c.dev[2] = -c.dev[2]; }), error: /dev/ });
  num(713, 'silent-wrong', 'fitNoise-inf-dev', { run: edited((c) => { c.dev[2] = Infinity; }), error: /dev/ });
  const NOISE = { value: 1, low: 1, high: 1, fitted: 1 };
  const scaledDev = (k) => (gk) => { const c = curve(gk); return gk.fitNoiseModel({ ...c, dev: c.dev.map((v) => v * k), low: c.low.map((v) => v * k), high: c.high.map((v) => v * k), error: c.error.map((v) => v * k) }); };
  const scaledFit = (k) => (r, gk) => differs(r, scaled(gk.fitNoiseModel(curve(gk)), k, NOISE), 1e-6) ?? true;
  num(714, 'panic', 'fitNoise-huge-dev', { run: scaledDev(1e200), error: TOO_LARGE, value: scaledFit(1e200) });
  num(715, 'panic', 'fitNoise-tiny-dev', { run: scaledDev(1e-200), error: TOO_LARGE, value: scaledFit(1e-200) });
  num(716, 'silent-wrong', 'fitNoise-neg-tau', { run: edited((c) => { c.tau[0] = -c.tau[0]; }), error: /tau|τ/ });
  num(717, 'panic', 'fitNoise-zero-tau', { run: edited((c) => { c.tau = c.tau.map(() => 0); }), error: /tau|τ/ });
  num(720, 'panic', 'fitNoise-count0', { run: edited((c) => { c.count = c.count.map(() => 0); }), error: /count/ });
  num(721, 'panic', 'fitNoise-count-neg', { run: edited((c) => { c.count = c.count.map(() => -5); }), error: /count/ });
  num(734, 'silent-wrong', 'fitNoise-count-float', { run: edited((c) => { c.count = c.count.map(() => 1.5); }), error: /count/ });
  num(741, 'panic', 'simGyro-n1e9', { alone: true, bound: 30_000, run: (gk) => gk.simulateGyro({ rate: 100, n: 1e9, seed: 1, angleRandomWalk: 0.1 }), error: simN });
  const badArw = (value, low, high) => (gk) => { const m = noise(gk); m.angleRandomWalk = { value, low, high }; return m; };
  const ARW = /angleRandomWalk|angle_random_walk|angle random walk|\bN\b/;
  num(763, 'silent-wrong', 'convert-nan-model', { run: (gk) => gk.convertNoiseModel(badArw(NaN, NaN, NaN)(gk), { rateUnit: 'deg/h' }), error: ARW });
  num(764, 'silent-wrong', 'convert-neg-model', { run: (gk) => gk.convertNoiseModel(badArw(-1, -2, 0)(gk), { rateUnit: 'deg/h' }), error: ARW });
  num(773, 'silent-wrong', 'kalibr-nan-N', { run: (gk) => gk.kalibrYaml(badArw(NaN, NaN, NaN)(gk), { rateUnit: 'deg/h', rate: 100 }), error: ARW });
  num(774, 'silent-wrong', 'kalibr-neg-N', { run: (gk) => gk.kalibrYaml(badArw(-1, -2, 0)(gk), { rateUnit: 'deg/h', rate: 100 }), error: ARW });
  const svg = (r) => (typeof r === 'string' && r.includes('<svg')) || 'not an SVG';
  num(793, 'hang', 'plotLines-huge', { plot: true, run: (gk) => gk.plotLines([{ name: 'a', x: [0, 1], y: [-1.7e308, 1.7e308] }], {}), error: /./, value: svg });

  // ---- analyze: the cases that were not ok/ok-error --------------------------------------------
  const rec = () => walk(3000);
  const analyze = (settings, x = rec) => (gk) => gk.analyze(x(), settings);
  const fullReport = (r) => {
    if (!Array.isArray(r.table1) || r.table1.length < 5) return `table1 has ${r.table1?.length} rows (the signal and the four filters expected)`;
    return allFinite(r);
  };
  an(821, 'panic', 'analyze-rate-tiny', { run: analyze({ rate: 1e-300 }), error: /rate/, value: allFinite });
  an(831, 'panic', 'analyze-diff-u32max', { run: analyze({ rate: 100, difference: 4294967295 }), error: /difference/ });
  an(834, 'misleading-error', 'analyze-diff-n-29', { run: analyze({ rate: 100, difference: 4971 }, () => walk(5000)), error: [/difference/, /4971/] });
  an(840, 'hang', 'analyze-p20q10', { run: analyze({ rate: 100, p: 20, q: 10 }), error: /`p`|`q`|order/, value: allFinite });
  an(842, 'hang', 'analyze-p50q0', { run: analyze({ rate: 100, p: 50, q: 0 }), error: /`p`|order/, value: allFinite });
  an(844, 'panic', 'analyze-p-u32max', { run: analyze({ rate: 100, p: 4294967295, q: 0 }), error: /`p`/ });
  an(848, 'hang', 'analyze-maxP100', { run: analyze({ rate: 100, maxP: 100, maxQ: 0 }), error: /maxP|grid/, value: allFinite });
  an(849, 'panic', 'analyze-maxP-u32max', { run: analyze({ rate: 100, maxP: 4294967295, maxQ: 0 }), error: /maxP/ });
  an(858, 'panic', 'analyze-longAr-mle', { run: analyze({ rate: 100, method: 'mle', longArOrder: 0 }), error: /longArOrder/, value: fullReport });
  for (const [id, v] of [[871, 0], [873, NaN], [874, Infinity], [875, 1e300], [876, 1e-200]]) {
    an(id, 'silent-wrong', `analyze-rFraction-${v}`, { run: analyze({ rate: 100, rFraction: v }), error: /rFraction|r_fraction/, value: fullReport });
  }
  an(872, 'silent-wrong', 'analyze-rFraction-neg', { run: analyze({ rate: 100, rFraction: -1 }), error: /rFraction|r_fraction/ });
  an(900, 'silent-wrong', 'analyze-unknown-key', { run: analyze({ rate: 100, foo: 1 }), error: /`foo`/ });
  an(901, 'silent-wrong', 'analyze-unknown-key-typo', { run: analyze({ rate: 100, fitsamples: 100 }), error: /`fitsamples`/ });
  an(902, 'silent-wrong', 'analyze-proto-key', { run: analyze(JSON.parse('{"rate":100,"__proto__":{"rate":5}}')), error: /__proto__/ });
  an(903, 'silent-wrong', 'analyze-constructor-key', { run: analyze(JSON.parse('{"rate":100,"constructor":{"x":1}}')), error: /constructor/ });
  an(904, 'silent-wrong', 'analyze-settings-array', { run: analyze([100]), error: /settings|object|array/i });
  an(907, 'silent-wrong', 'analyze-settings-columns-extra', { run: analyze({ rate: 100, columns: ['a'], column: 'a', source: { kind: 'demo' } }), error: /`columns`|`column`|`source`/ });
  an(921, 'panic', 'analyze-input-huge1e150', { run: analyze({ rate: 100 }, () => rec().map((v) => v * 1e150)), error: TOO_LARGE, value: allFinite });

  // ---- follow-up cases that were not ok/ok-error ---------------------------------------------
  const paper5000 = (gk) => gk.simulateArma(PAPER, 5000, 1);
  fu(935, 'panic', 'fitArma-mle-longAr1-p3q1', {
    run: (gk) => gk.fitArma(paper5000(gk), { p: 3, q: 1, longArOrder: 1 }), error: /longArOrder/,
    value: (r) => (r.ar.length === 3 && same(r.ar, [-0.5783, -0.2584, -0.0967], 0.05)) || `ar ${JSON.stringify(r.ar)}`,
  });
  fu(938, 'panic', 'analyze-p3q1-longAr1', { run: (gk) => gk.analyze(cumsum(paper5000(gk)), { rate: 100, p: 3, q: 1, longArOrder: 1 }), error: /longArOrder/, value: fullReport });
  fu(956, 'hang', 'plotLines-x-huge', { plot: true, run: (gk) => gk.plotLines([{ name: 'a', x: [0, 1.7e308], y: [0, 1] }], {}), error: /./, value: svg });
  fu(958, 'hang', 'plotCorrelogram-huge', { plot: true, run: (gk) => gk.plotCorrelogram([1, 1.7e308, -1.7e308], [0, 0.1, 0.1], {}), error: /./, value: svg });
  fu(963, 'panic', 'panic-inside-parser-then-reuse', {
    run: (gk) => {
      const p = new gk.CsvParser({ sizeHint: 1e12 });
      const replies = [];
      for (const step of [() => p.push(rowsCsv(3000, true)), () => p.push(enc('30,2\n')), () => p.finish().rows]) {
        try { replies.push(step() ?? 'ok'); } catch (error) { if (classify(error) === 'panic') throw error; replies.push(`error: ${error.message}`); }
      }
      return replies;
    },
    value: (r) => (r[2] === 3001 || r.every((m) => typeof m === 'string' && !/recursive use/.test(m))) || `replies ${JSON.stringify(r)}`,
    wrong: 'misleading-error',
  });
  fu(967, 'misleading-error', 'csv-blank-spaces-line', { run: parse('gx\n1\n   \n2\n'), value: columnsAre(['gx'], [[1, 2]]) });
  fu(968, 'misleading-error', 'csv-blank-spaces-line-2col', { run: parse('a,b\n1,2\n \n3,4\n'), value: columnsAre(['a', 'b'], [[1, 3], [2, 4]]) });
  fu(969, 'misleading-error', 'csv-single-col-space-header', { run: parse('Gyro X [deg/h]\n0.1\n0.2\n'), value: columnsAre(['Gyro X [deg/h]'], [[0.1, 0.2]]) });
  fu(970, 'misleading-error', 'csv-single-col-time-s', { run: parse('time [s]\n0\n0.1\n'), value: columnsAre(['time [s]'], [[0, 0.1]]) });
  fu(972, 'misleading-error', 'csv-ws-header-multi-space-names', {
    run: parse('time [s]  gyro x\n0  1\n0.1  2\n0.2  3\n'), error: [/header|line 1\b/, /delimiter|space|blank|names/i],
    value: columnsAre(['time [s]', 'gyro x'], [[0, 0.1, 0.2], [1, 2, 3]]),
  });
  fu(973, 'silent-wrong', 'csv-cr-only-ws-1e5', {
    run: (gk) => { const r = gk.parseCsv(enc(Array.from({ length: 1e5 }, (_, i) => `${i} ${i % 7}`).join('\r') + '\r')); return { rows: r.rows, cols: r.columns.length, last: r.data[0]?.[r.rows - 1] }; },
    value: (r) => (r.rows === 1e5 && r.cols === 2 && r.last === 99999) || `${r.rows} rows × ${r.cols} columns`,
  });

  // ---- memory limits (REPORT_HEAVY=1 only): an Error naming the size, or the result --------------
  const sizeError = /memory|too (large|long|many)|at most|limit|values|bytes|allocate/i;
  mem(992, 'misleading-error', 'mem-describe-6e8', { run: (gk) => gk.describe(new Float64Array(6e8)), error: sizeError, value: (r) => r.n === 6e8 || `n ${r.n}` });
  mem(993, 'panic', 'mem-describe-5.3e8', { run: (gk) => gk.describe(new Float64Array(5.3e8)), error: sizeError, value: (r) => r.n === 5.3e8 || `n ${r.n}` });
  const kalmanN = (n, options) => (gk) => { const r = gk.kalmanFilter(white(n), PAPER, options); return { len: r.estimate.length }; };
  mem(996, 'panic', 'mem-kalman-colored-1.3e8', { run: kalmanN(1.3e8, { method: 'colored' }), error: sizeError, value: (r) => r.len === 1.3e8 || `len ${r.len}` });
  mem(997, 'panic', 'mem-kalman-colored-1.6e8', { run: kalmanN(1.6e8, { method: 'colored' }), error: sizeError, value: (r) => r.len === 1.6e8 || `len ${r.len}` });
  const allanN = (n) => (gk) => ({ taus: gk.allanDeviation(white(n), { rate: 100 }).tau.length });
  mem(998, 'panic', 'mem-allan-octave-2e8', { run: allanN(2e8), error: sizeError, value: (r) => r.taus > 20 || `${r.taus} τ` });
  mem(999, 'panic', 'mem-allan-octave-3e8', { run: allanN(3e8), error: sizeError, value: (r) => r.taus > 20 || `${r.taus} τ` });
  const analyzeN = (n) => (gk) => { const r = gk.analyze(cumsum(white(n)), { rate: 100 }); return { table1: r.table1.length }; };
  mem(1000, 'panic', 'mem-analyze-7e7', { run: analyzeN(7e7), error: sizeError, value: () => true });
  mem(1001, 'panic', 'mem-analyze-1e8', { run: analyzeN(1e8), error: sizeError, value: () => true });
  mem(1003, 'panic', 'mem-kalman-exact-smooth-5e7', { run: kalmanN(5e7, { method: 'exact', smooth: true }), error: sizeError, value: (r) => r.len === 5e7 || `len ${r.len}` });

  // ---- a sample of the ok/ok-error cases (every 10th of each table; a heavy one replaced by its
  // neighbour): regressions --------------------------------------------------------------------
  const ok = (check = () => true) => ({ value: check });
  const okErr = (re) => ({ error: re });
  const first = (v) => (r) => (r.data[0][0] === v && r.rows === 2) || `first ${r.data[0][0]}, rows ${r.rows}`;
  csv(11, 'ok-error', 'csv-utf16le-numbers-only', { run: parse(Uint8Array.from([0xff, 0xfe, 0x31, 0, 0x0a, 0, 0x32, 0, 0x0a, 0, 0x33, 0, 0x0a, 0])), ...okErr(/UTF-8|UTF-16/) });
  csv(21, 'ok-error', 'csv-latin1-header', { run: parse(Uint8Array.from([...enc('Gyro '), 0xb0, ...enc('/h\n1\n2\n')])), ...okErr([/line 1\b/, /UTF-8/]) });
  csv(35, 'ok-error', 'csv-unterminated-quote', { run: parse('a\n"1\n2\n3\n'), ...okErr(/line [25]\b/) });
  csv(46, 'ok', 'csv-number-1e-400', { run: parse('x\n1e-400\n2\n'), ...ok(first(0)) });
  csv(56, 'ok-error', 'csv-number-0x1A', { run: parse('x\n0x1A\n2\n'), ...okErr(/line 2, column 1 \(x\)/) });
  csv(66, 'ok', 'csv-number-1e308', { run: parse('x\n1e308\n2\n'), ...ok(first(1e308)) });
  csv(78, 'ok', 'csv-long-digits-300', { run: parse(`x\n${'1'.repeat(300)}\n2\n`), ...ok((r) => Math.abs(r.data[0][0] / 1.1111111111111112e299 - 1) < 1e-15 || `${r.data[0][0]}`) });
  csv(91, 'ok', 'csv-time-gap', { run: parse('t,x\n0,1\n0.1,2\n0.2,3\n0.9,4\n1.0,5\n'), ...ok(warns(/gap/)) });
  // Column a is text on the first data row ("x\ny"), so the number on line 4 is the error (after
  // the quoted line end, counted at every chunk size).
  csv(109, 'ok', 'csv-chunk-every-size-quoted-nl', { run: everyChunk(enc('a,b\n"x\ny",3\n4,5\n')), ...ok(allMatch(/CSV line 4, column 1 \(a\): `4` is a number in a column of text/)) });
  csv(135, 'ok', 'csv-skewed-long-first-rows', {
    run: (gk) => {
      const text = `a,b\n${Array.from({ length: 202000 }, (_, i) => (i < 2000 ? `${i}.123456789012,${i}.123456789012` : `${i},0`)).join('\n')}\n`;
      const bytes = enc(text);
      const p = new gk.CsvParser({ sizeHint: bytes.length });
      p.push(bytes);
      return p.finish();
    },
    ...ok(buffersBounded(202000)),
  });
  csv(149, 'ok-error', 'csv-opt-delim-2chars', { run: parse('x,y\n1,-2\n3,4\n', { delimiter: 'ab' }), ...okErr(/option `delimiter`/) });
  csv(164, 'ok-error', 'csv-opt-onbadrow-ignore', { run: parse('x,y\n1,-2\n3,4\n', { onBadRow: 'ignore' }), ...okErr(/option `onBadRow`/) });
  csv(180, 'ok', 'csv-skip-no-time', { run: parse('x\n1\n2\nq\n3\n', { onBadRow: 'skip' }), ...ok((r) => (r.rows === 3 && warns(/line 4/)(r) === true) || `rows ${r.rows}, warnings ${JSON.stringify(r.warnings)}`) });
  csv(181, 'ok', 'csv-dup-names', { run: parse('gx,gx\n0,1\n1,2\n'), ...ok((r) => new Set(r.columns).size === 2 || `columns ${JSON.stringify(r.columns)}: two columns of one name (the second cannot be addressed)`), wrong: 'data-lost' });
  csv(191, 'ok', 'csv-header-with-inf-name', { run: parse('inf,nan\n1,2\n'), ...ok(columnsAre(['inf', 'nan'], [[1], [2]])) });

  const numOk = (id, fn, series, check) => numCase(id, 'ok', fn, series, ok(check));
  const numErr = (id, fn, series, re) => numCase(id, 'ok-error', fn, series, okErr(re));
  const anyError = /./;
  // The report's 'ok' was { variance: 0, std: 0, skewness: NaN }, a wrong result: the variance
  // of values near 1e-310 (about 1e-620) has no f64, so the right answer is a clean refusal.
  numCase(205, 'ok', 'describe', 'subnormal', { error: /too small/ });
  numOk(215, 'difference', 'len3', (r) => same(Array.from(r), [1, -2]) || `${Array.from(r)}`);
  numOk(226, 'difference', 'white1000', (r) => r.length === 999 || `length ${r.length}`);
  numErr(236, 'demean', 'inf-in-1000', /index 10\b/);
  numErr(247, 'demean', 'undefined', anyError);
  numOk(258, 'detrend', 'tiny1e-300', allFinite);
  numErr(268, 'acf', 'len2', /nlags/);
  numOk(280, 'acf', 'white1000', (r) => r.values[0] === 1 || `values ${r.values}`);
  numErr(290, 'pacf', 'inf-in-1000', /index 10\b/);
  numErr(302, 'adfTest', 'empty', /at least/);
  numOk(314, 'adfTest', 'randomwalk1000', (r) => (r.pValue > 0.05 && Number.isFinite(r.statistic)) || `pValue ${r.pValue}`);
  numErr(325, 'kpssTest', 'nan-in-1000', /index 500\b/);
  numErr(337, 'kpssTest', 'undefined', anyError);
  numCase(349, 'ok-error', 'ljungBox', 'subnormal', { error: /constant|too small|scale/i, value: (r, gk) => differs(r, CALL.ljungBox(gk, white(1000)), 1e-6) ?? true });
  numOk(359, 'jarqueBera', 'len3', (r) => r.statistic === 0.28125 || `statistic ${r.statistic}`);
  numOk(371, 'jarqueBera', 'bias1e12', allFinite);
  numErr(381, 'fitArma', 'neginf-in-1000', /index 999\b/);
  numErr(391, 'fitArma', 'undefined', anyError);
  numCase(401, 'ok-error', 'selectArmaOrder', 'huge1e308-alt', { error: anyError, value: allFinite });
  numOk(411, 'kalmanFilter', 'len1', allFinite);
  numOk(425, 'kalmanFilter', 'bias1e12', allFinite);
  num(435, 'ok-error', 'num-kalmanFilter-adaptive-neginf-in-1000', { run: (gk) => CALL['kalmanFilter-adaptive'](gk, seriesOf('neginf-in-1000')), ...okErr(/index 999\b/) });
  numOk(449, 'allanDeviation', 'len3', (r) => Math.abs(r.dev[0] - 1.118033988749895) < 1e-12 || `dev ${r.dev}`);
  numOk(460, 'allanDeviation', 'white1000', allFinite);
  numOk(470, 'decimate', 'inf-in-1000', (r) => r.index.length === 20 || `${r.index.length} points`);
  numCase(480, 'ok', 'decimate', 'strings-array', { error: anyError, value: () => true });
  numCase(490, 'ok-error', 'analyze', 'huge1e300', { error: anyError, value: allFinite });
  num(501, 'ok', 'difference-order-0', { run: (gk) => gk.difference([1, 2, 3], 0), ...ok((r) => same(Array.from(r), [1, 2, 3]) || `${Array.from(r)}`) });
  num(516, 'ok', 'pacf-nlags-0', { run: (gk) => gk.pacf(white(100), 0), ...ok((r) => same(r.values, [1]) || `${r.values}`) });
  num(528, 'ok', 'adf-maxlag-0', { run: (gk) => gk.adfTest(white(100), { maxLag: 0 }), ...ok((r) => r.usedLag === 0 || `usedLag ${r.usedLag}`) });
  num(538, 'ok', 'kpss-nlags-legacy', { run: (gk) => gk.kpssTest(white(100), { nlags: 'legacy' }), ...ok((r) => r.lags === 12 || `lags ${r.lags}`) });
  num(549, 'ok-error', 'fitArma-longAr0', { run: (gk) => gk.fitArma(arma2000(gk), { p: 1, q: 1, method: 'hannan-rissanen', longArOrder: 0 }), ...okErr(/option `longArOrder`/) });
  num(559, 'ok-error', 'fitArma-p-missing', { run: (gk) => gk.fitArma(arma2000(gk), { q: 1 }), ...okErr(/option `p`/) });
  num(570, 'ok', 'fitArma-trend', { run: (gk) => gk.fitArma(SERIES.trend1000(), { p: 2, q: 1 }), ...ok(allFinite) });
  num(586, 'ok-error', 'simulateArma-explosive', { run: (gk) => gk.simulateArma({ ar: [1.5] }, 10, 1), ...okErr(/stationary/) });
  num(596, 'ok-error', 'simulateArma-seed-neg', { run: (gk) => gk.simulateArma({ ar: [0.5] }, 10, -1), ...okErr(/option `seed`/) });
  num(607, 'ok-error', 'kalman-R0-adaptive', { run: (gk) => gk.kalmanFilter(z1000(), ARMA11, { method: 'adaptive', r: 0, rho: 0.5 }), ...okErr(/option `r`/) });
  num(617, 'ok-error', 'kalman-explosive-AR-adaptive', { run: (gk) => gk.kalmanFilter(z1000(), { ar: [1.5], ma: [0.3], sigma2: 1 }, { method: 'adaptive', rho: 0.5 }), ...okErr(/stationary/) });
  num(627, 'ok-error', 'kalman-colored-q2', { run: (gk) => gk.kalmanFilter(z1000(), { ar: [0.5], ma: [0.3, 0.1], sigma2: 1 }, { method: 'colored' }), error: /MA\(1\)/, value: allFinite });
  num(639, 'ok-error', 'kalman-options-undefined', { run: (gk) => gk.kalmanFilter(z1000(), ARMA11, undefined), ...okErr(/option `method`/) });
  num(650, 'ok-error', 'kalman-model-unknown-key', { run: (gk) => gk.kalmanFilter(z1000(), { ar: [0.5], theta: [0.3] }, { method: 'exact' }), ...okErr(/`theta`/) });
  num(661, 'ok', 'allan-taus-neg', { run: (gk) => gk.allanDeviation(white(1e4), { rate: 100, taus: [-1, 0.1] }), error: /taus|τ/, value: (r) => same(r.tau, [0.1]) || `tau ${r.tau}` });
  num(671, 'ok-error', 'allan-taus-bogus', { run: (gk) => gk.allanDeviation(white(1e4), { rate: 100, taus: 'weekly' }), ...okErr(/option `taus`/) });
  num(681, 'ok-error', 'allan-kind-bogus', { run: (gk) => gk.allanDeviation(white(1e4), { rate: 100, kind: 'totdev' }), ...okErr(/option `kind`/) });
  num(691, 'ok-error', 'allan-conf-string', { run: (gk) => gk.allanDeviation(white(1e4), { rate: 100, confidence: '0.9' }), ...okErr(/confidence|invalid type/) });
  num(703, 'ok-error', 'fitNoise-3pts', { run: edited((c) => { for (const k of ['tau', 'dev', 'error', 'count', 'alpha', 'alphaIdentified', 'alphaRange', 'edf', 'low', 'high']) c[k] = c[k].slice(0, 3); }), ...okErr(/3 points/) });
  num(723, 'ok', 'fitNoise-rate0', { run: edited((c) => { c.rate = 0; }), error: /rate/, value: allFinite });
  num(733, 'ok', 'fitNoise-json-roundtrip', { run: (gk) => gk.fitNoiseModel(JSON.parse(JSON.stringify(curve(gk)))), ...ok((r) => !!r.angleRandomWalk || 'no angle random walk') });
  num(745, 'ok-error', 'simGyro-n-string', { run: (gk) => gk.simulateGyro({ rate: 100, n: '10', seed: 1 }), ...okErr(/\bn\b|invalid type/) });
  num(755, 'ok-error', 'simGyro-seed-neg', { run: (gk) => gk.simulateGyro({ rate: 100, n: 10, seed: -1 }), ...okErr(/option `seed`/) });
  num(767, 'ok-error', 'convert-unit-number', { run: (gk) => gk.convertNoiseModel(noise(gk), { rateUnit: 5 }), ...okErr(/rateUnit|invalid type/) });
  num(779, 'ok', 'decimate-neg1-long', { run: (gk) => gk.decimate(white(1e5), -1), error: /columns/, value: (r) => r.index.length > 0 || 'empty' });
  num(790, 'ok', 'plotLines-const', { plot: true, run: (gk) => gk.plotLines([{ name: 'a', x: [0, 1, 2], y: [3, 3, 3] }], {}), ...ok(svg) });
  num(802, 'ok', 'plotGrid-chosen-out', { plot: true, run: (gk) => gk.plotGrid([[1, 2], [3, null]], [5, 7], {}), error: /chosen/, value: svg });

  an(823, 'ok-error', 'analyze-unit-bogus', { run: analyze({ rate: 100, rateUnit: 'rpm' }), ...okErr(/option `rateUnit`/) });
  an(835, 'ok-error', 'analyze-diff-string', { run: analyze({ rate: 100, difference: '1' }), ...okErr(/difference|invalid type/) });
  an(850, 'ok-error', 'analyze-criterion-bogus', { run: analyze({ rate: 100, criterion: 'hqic' }), ...okErr(/option `criterion`/) });
  an(861, 'ok', 'analyze-fitSamples50', { run: analyze({ rate: 100, fitSamples: 50 }), ...ok(fullReport) });
  an(877, 'ok', 'analyze-rFraction-10', { run: analyze({ rate: 100, rFraction: 10 }), ...ok(fullReport) });
  an(887, 'ok-error', 'analyze-taus-all', { run: analyze({ rate: 100, taus: 'all' }), ...okErr(/option `taus`/) });
  an(897, 'ok', 'analyze-nlags0', { run: analyze({ rate: 100, nlags: 0 }), error: /nlags/, value: fullReport });
  // An Allan curve's edf/low/high are NaN where Greenhall's EDF does not apply (documented: here
  // white phase noise, alpha 2, at m = 32 of 99 points); everything else must be finite.
  const finiteButNoInterval = (r) => {
    const { allan, ...rest } = r;
    const bad = nonFinite(rest);
    for (const [i, a] of allan.entries()) {
      const { edf, low, high, ...curve } = a.curve;
      bad.push(...nonFinite({ ...a, curve }, `allan[${i}]`));
      for (const [k, v] of Object.entries({ edf, low, high })) {
        const inf = Array.from(v).findIndex((x) => x === Infinity || x === -Infinity);
        if (inf >= 0) bad.push(`allan[${i}].curve.${k}[${inf}]=${v[inf]}`);
      }
    }
    return bad.length === 0 || `non-finite: ${bad.slice(0, 5).join(', ')}`;
  };
  an(913, 'ok', 'analyze-input-n100', { run: analyze({ rate: 100 }, () => walk(100)), ...ok(finiteButNoInterval) });
  an(924, 'ok', 'analyze-input-bias1e15', { run: analyze({ rate: 100 }, () => rec().map((v) => v + 1e15)), error: TOO_LARGE, value: allFinite });
  an(934, 'ok', 'analyze-progress-reentrant-describe', {
    run: (gk) => { let inner = 0; gk.analyze(rec(), { rate: 100 }, () => { inner = gk.describe([1, 2, 3]).n; }); return { inner }; },
    ...ok((r) => r.inner === 3 || `inner describe gave ${r.inner}`),
  });
  fu(946, 'ok', 'kalman-adaptive-near-unit', { run: (gk) => gk.kalmanFilter(walk(5000), { ar: [0.999999], ma: [0.3], sigma2: 1 }, { method: 'adaptive', rho: 0.5 }), ...ok(allFinite) });
  fu(964, 'ok-error', 'analyze-1e5-allan-all-not-allowed', { run: analyze({ rate: 100, taus: 'all' }, () => walk(1e5)), ...okErr(/option `taus`/) });

  return list;
}

const OUTCOMES = ['ok', 'ok-error', 'misleading-error', 'panic', 'hang', 'silent-wrong', 'data-lost', 'leak', 'n/a'];
const GOOD = new Set(['ok', 'ok-error', 'n/a']);

/** REPORT_CASES=#25,#30 replays only those cases (heavy ones included when named). */
const ONLY = process.env.REPORT_CASES ? new Set(process.env.REPORT_CASES.split(',').map((id) => id.trim().replace(/^(?!#)/, '#'))) : null;
/** The cases this run replays (the same list in every thread). */
const replayed = () => buildCases().filter((c) => (ONLY ? ONLY.has(c.id) : HEAVY || !c.heavy));

if (!isMainThread) {
  const all = replayed();
  await serveCases((gk, index) => judge(gk, all[index]));
} else {
  const { before, test } = await import('node:test');
  const assert = (await import('node:assert/strict')).default;
  const every = buildCases();
  const ids = every.map((c) => c.id);
  const all = replayed();
  let results;
  let seconds;
  before(async () => {
    const started = performance.now();
    results = await runPool(new URL(import.meta.url), all.length, {
      timeBound: (i) => all[i].bound ?? TIME_BOUND,
      alone: (i) => !!all[i].alone,
      casesPerWorker: 30,
      workers: HEAVY || ONLY ? 1 : 2,
    });
    seconds = ((performance.now() - started) / 1000).toFixed(1);
  }, { timeout: 600_000 });
  // One test per case, named by its report id: ok/ok-error now, or still open if openToday says so.
  for (const [i, c] of all.entries()) {
    const open = openToday[c.id];
    test(`${c.id} ${c.name} (the report: ${c.before})${open ? ` open today: ${open}` : ''}`, () => {
      const r = results[i];
      if (open) assert.ok(!GOOD.has(r.outcome), `${c.before} → ${r.outcome}: it passes now, remove ${c.id} from openToday`);
      else assert.ok(GOOD.has(r.outcome), `${c.before} → ${r.outcome}: ${r.message}`);
    });
  }
  test('the tally: before (the report) → now', () => {
    const before = Object.fromEntries(OUTCOMES.map((o) => [o, 0]));
    const now = Object.fromEntries(OUTCOMES.map((o) => [o, 0]));
    const nowPassing = [];
    for (const [i, r] of results.entries()) {
      const c = all[i];
      before[c.before]++;
      now[r.outcome] = (now[r.outcome] ?? 0) + 1;
      if (GOOD.has(r.outcome) && Object.hasOwn(openToday, c.id)) nowPassing.push(c.id);
      if (process.env.REPORT_LIST) console.log(`${c.id}\t${c.name}\t${c.before} → ${r.outcome}\t${r.message}`);
    }
    const replayedIds = new Set(all.map((c) => c.id));
    const skipped = every.filter((c) => !replayedIds.has(c.id));
    const wrongBefore = all.filter((c) => !GOOD.has(c.before)).length;
    const open = all.filter((c, i) => !GOOD.has(results[i].outcome) && Object.hasOwn(openToday, c.id)).length;
    console.log([
      `report cases: ${all.length} replayed in ${seconds} s (${wrongBefore} that the report found wrong, ${all.length - wrongBefore} of its ok/ok-error as a sample); `
        + `${skipped.length} not replayed (${HEAVY || ONLY ? 'not asked for' : 'heavy: REPORT_HEAVY=1 runs them'}: ${skipped.slice(0, 20).map((c) => c.id).join(' ')}${skipped.length > 20 ? ' …' : ''}); `
        + `${open} of the ${Object.keys(openToday).length} cases of openToday still open`,
      '  outcome            before (the report) → now',
      ...OUTCOMES.map((o) => `  ${o.padEnd(18)} ${String(before[o]).padStart(5)} → ${String(now[o] ?? 0).padStart(4)}`),
    ].join('\n'));
    if (nowPassing.length > 0) console.log(`now passing, remove from openToday: ${nowPassing.join(', ')}`);
    assert.equal(new Set(ids).size, ids.length, `duplicate case ids: ${ids.filter((id, i) => ids.indexOf(id) !== i)}`);
    const unknown = Object.keys(openToday).filter((id) => !ids.includes(id));
    assert.deepEqual(unknown, [], `openToday names cases that do not exist: ${unknown.join(', ')}`);
  });
}
