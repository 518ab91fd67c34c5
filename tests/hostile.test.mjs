// "No panic, no hang" (issue 16, point 6): every export of the web build www/pkg/gyrokit.js is
// called with table-driven hostile arguments (wrapping and out-of-range integers, NaN/±∞, empty and
// wrong-typed series, null/undefined, unknown option keys, huge sizes), each case in a fresh wasm
// instance (the glue re-imported with a query string, so it holds a new `WebAssembly.Instance`),
// in worker threads that are killed when a case passes the time bound. A case passes when the call
// returns, or throws a JS `Error` whose message is neither wasm's 'unreachable' nor Rust debug
// formatting (`Some(`, `None`). The counts are printed; any panic, hang or dirty error fails,
// except the cases listed in `expectedToPanicToday` (core bugs being fixed elsewhere: remove an
// entry when its fix lands; an entry that passes is reported so that it can be removed).
//
// The chart functions (plotLines, plotCorrelogram, plotAllan, plotGrid) are skipped here: in node
// they trap because plotters measures text through the DOM (the report's n/a cases); the page's
// tests run them in Chromium. Needs www/pkg/ built (make build). Run: node --test tests/hostile.test.mjs
import { isMainThread } from 'node:worker_threads';
import { readFileSync } from 'node:fs';
import { classify, PKG, runPool, serveCases } from './wasm_pool.mjs';
/** A case that has not answered after this long (ms) is a hang. */
const TIME_BOUND = 8000;
/** Cases per worker before it is replaced (each fresh instance keeps its memory until then). */
const CASES_PER_WORKER = 40;
const WORKERS = 2;
const SKIPPED = new Set(['plotLines', 'plotCorrelogram', 'plotAllan', 'plotGrid']);

/**
 * Cases that panic (or hang, or leak Rust debug formatting) today because of a core bug another
 * helper is fixing, with the case id of ../shared/reports/bad-input-2026-12-16.md. Each is
 * `caseId → report id`.
 */
export const expectedToPanicToday = {
  // Empty: the 14 entries of before (simulateArma's n of 2^31 and 2^32-1, the 200-term MA models
  // in simulateArma and kalmanFilter) give clean errors since the numeric fixes (branch num).
};

// ---- the hostile values ---------------------------------------------------------------------

/** A seeded random-walk-plus-noise record of n samples. */
function record(n, seed = 7) {
  let s = seed;
  const u = () => ((s = (s * 16807) % 2147483647) / 2147483647);
  const x = new Float64Array(n);
  let w = 0;
  for (let i = 0; i < n; i++) {
    w += u() - 0.5;
    x[i] = w + (u() - 0.5) * 3;
  }
  return x;
}

const INTS = {
  'neg1': -1, 'zero': 0, '2^31': 2 ** 31, '2^32-1': 2 ** 32 - 1, '2^32+1': 2 ** 32 + 1, '2^53': 2 ** 53,
  'NaN': NaN, '+Inf': Infinity, '-Inf': -Infinity, '1.5': 1.5, 'null': null, 'undefined': undefined,
  'string3': '3', 'object': {}, 'array': [1],
};
const NUMS = {
  'neg1': -1, 'zero': 0, 'NaN': NaN, '+Inf': Infinity, '-Inf': -Infinity, '1e-300': 1e-300, '1e300': 1e300,
  'null': null, 'string': 'fast', 'object': {}, 'bool': true,
};
const STRS = { 'bogus': 'bogus', 'empty': '', 'number': 5, 'null': null, 'object': {}, 'markup': '<img src=x>' };
const SERIES = {
  'empty': () => new Float64Array(0),
  'one': () => new Float64Array([1]),
  'nan': () => Float64Array.from(record(200), (v, i) => (i === 50 ? NaN : v)),
  'inf': () => Float64Array.from(record(200), (v, i) => (i === 0 ? Infinity : v)),
  'constant': () => new Float64Array(200).fill(3),
  'huge': () => Float64Array.from(record(200), (v, i) => (i % 2 ? 1.7e308 : -1.7e308)),
  'scaled1e200': () => record(200).map((v) => v * 1e200),
  'plain-array': () => Array.from(record(200)),
  'strings': () => ['a', 'b', 'c'],
  'null': () => null,
  'undefined': () => undefined,
  'string': () => 'abc',
  'object': () => ({ length: 5 }),
  'number': () => 5,
};
const OPTIONS = { 'null': null, 'number': 5, 'string': 'x', 'array': [1, 2], 'unknown-key': { bogusKey: 1 } };
const BYTES = {
  'empty': () => new Uint8Array(0),
  'string': () => 'x\n1\n',
  'arraybuffer': () => new ArrayBuffer(4),
  'array': () => [300, 44],
  'null': () => null,
  'nul-bytes': () => new Uint8Array(64),
  'invalid-utf8': () => Uint8Array.from([0x67, 0xff, 0x0a, 0x31, 0x0a]),
  'ragged': () => new TextEncoder().encode('a,b\n1,2\n3\n'),
};

const csv = () => new TextEncoder().encode(`t,gx\n${Array.from({ length: 100 }, (_, i) => `${i / 100},${Math.sin(i)}`).join('\n')}\n`);
const model = () => ({ ar: [0.5], ma: [0.2], sigma2: 1 });
const allanOf = (gk) => gk.allanDeviation(record(4000), { rate: 100 });
const noiseOf = (gk) => gk.fitNoiseModel(allanOf(gk));

/**
 * Each export: `base(gk)` gives valid arguments; `series` the argument positions that are series,
 * `ints` those that are integers, `opts` the options object at a position with its keys' kinds
 * ('int', 'num', 'str', 'series', 'any').
 */
const EXPORTS = {
  describe: { base: () => [record(200)], series: [0] },
  demean: { base: () => [record(200)], series: [0] },
  detrend: { base: () => [record(200)], series: [0] },
  jarqueBera: { base: () => [record(200)], series: [0] },
  difference: { base: () => [record(200), 1], series: [0], ints: [1] },
  acf: { base: () => [record(200), 10], series: [0], ints: [1] },
  pacf: { base: () => [record(200), 10], series: [0], ints: [1] },
  decimate: { base: () => [record(2000), 100], series: [0], ints: [1] },
  ljungBox: { base: () => [record(200), 10, {}], series: [0], ints: [1], opts: { 2: { modelDf: 'int' } } },
  adfTest: { base: () => [record(200), {}], series: [0], opts: { 1: { maxLag: 'int', regression: 'str', autolag: 'str' } } },
  kpssTest: { base: () => [record(200), {}], series: [0], opts: { 1: { nlags: 'any', regression: 'str' } } },
  fitArma: {
    base: () => [record(300), { p: 1, q: 1 }], series: [0],
    opts: { 1: { p: 'int', q: 'int', method: 'str', longArOrder: 'int', longArMethod: 'str', includeMean: 'any' } },
  },
  selectArmaOrder: {
    base: () => [record(300), { maxP: 1, maxQ: 1 }], series: [0],
    opts: { 1: { maxP: 'int', maxQ: 'int', method: 'str', includeMean: 'any' } },
  },
  simulateArma: { base: () => [model(), 100, 1], ints: [1, 2], opts: { 0: { ar: 'series', ma: 'series', sigma2: 'num' } } },
  simulateGyro: {
    base: () => [{ rate: 100, n: 1000, seed: 1, angleRandomWalk: 0.1 }],
    opts: { 0: { rate: 'num', n: 'int', seed: 'int', quantization: 'num', angleRandomWalk: 'num', biasInstability: 'num', rateRandomWalk: 'num', rateRamp: 'num' } },
  },
  kalmanFilter: {
    base: () => [record(300), model(), { method: 'colored' }], series: [0],
    opts: { 1: { ar: 'series', ma: 'series', sigma2: 'num' }, 2: { method: 'str', r: 'num', rho: 'num', smooth: 'any' } },
  },
  allanDeviation: {
    base: () => [record(2000), { rate: 100 }], series: [0],
    opts: { 1: { rate: 'num', kind: 'str', taus: 'any', dataType: 'str', confidence: 'num' } },
  },
  fitNoiseModel: {
    base: (gk) => [allanOf(gk), {}],
    opts: { 0: { tau: 'series', dev: 'series', count: 'series', edf: 'series', low: 'series', high: 'series' }, 1: { method: 'str', terms: 'any' } },
  },
  convertNoiseModel: { base: (gk) => [noiseOf(gk), { rateUnit: 'deg/h' }], opts: { 1: { rateUnit: 'str', system: 'str', sensor: 'str', accelUnit: 'str' } } },
  kalibrYaml: {
    base: (gk) => [noiseOf(gk), { rateUnit: 'deg/h', rate: 100 }],
    opts: { 0: { gyro: 'any', accel: 'any' }, 1: { rateUnit: 'str', rate: 'num', topic: 'str', accelUnit: 'str', inflation: 'num' } },
  },
  filterConfig: {
    base: (gk) => [{ gyro: [noiseOf(gk), noiseOf(gk), noiseOf(gk)], accel: noiseOf(gk) }, { format: 'kalibr', rate: 100, rateUnit: 'deg/h', accelUnit: 'mg' }],
    opts: { 0: { gyro: 'any', accel: 'any' }, 1: { format: 'str', rate: 'num', rateUnit: 'str', accelUnit: 'str', topic: 'str', inflation: 'num', predictUs: 'num' } },
  },
  incrementsToRate: { base: () => [record(200), { unit: 'rad', rate: 100 }], series: [0], opts: { 1: { unit: 'str', rate: 'num' } } },
  waveletVariance: { base: () => [record(2000), { rate: 100 }], series: [0], opts: { 1: { rate: 'num', robust: 'any', confidence: 'num' } } },
  fitGmwm: {
    base: () => [record(2000), { rate: 100, model: ['WN', 'RW'] }], series: [0],
    opts: { 1: { rate: 'num', model: 'any', robust: 'any', seed: 'int', bootstrap: 'int' } },
  },
  analyze: {
    base: () => [record(2000), { rate: 100, p: 1, q: 1 }], series: [0],
    opts: { 1: { rate: 'num', difference: 'int', p: 'int', q: 'int', maxP: 'int', maxQ: 'int', longArOrder: 'int', rho: 'num', r: 'num', rFraction: 'num', method: 'str', criterion: 'str', rateUnit: 'str', guard: 'str', fitSamples: 'int' } },
  },
  analyzeNoise: {
    base: () => [record(2000), { rate: 100 }], series: [0],
    opts: { 1: { rate: 'num', rateUnit: 'str', confidence: 'num', taus: 'any', allanKind: 'str', maxP: 'int' } },
  },
  parseCsv: { base: () => [csv(), {}], bytes: [0], opts: { 1: { delimiter: 'str', header: 'any', comment: 'str', sizeHint: 'num' } } },
  parseLog: { base: () => [new Uint8Array(16), {}], bytes: [0], opts: { 1: { topic: 'str' } } },
};

const KIND_VALUES = {
  int: () => INTS,
  num: () => NUMS,
  str: () => STRS,
  series: () => Object.fromEntries(Object.entries(SERIES).map(([k, f]) => [k, f()])),
  any: () => ({ ...STRS, 'NaN': NaN, 'neg1': -1, 'array': [] }),
};

/** Every case: { id, fn, make(gk) → args | { ctor } }. Built the same way in every thread. */
function cases() {
  const list = [];
  for (const [fn, spec] of Object.entries(EXPORTS)) {
    const add = (what, mutate) => list.push({ id: `${fn}:${what}`, fn, make: (gk) => mutate(spec.base(gk)) });
    add('valid', (a) => a);
    add('no-arguments', () => []);
    for (const i of spec.series ?? []) {
      for (const [k, f] of Object.entries(SERIES)) add(`arg${i}=${k}`, (a) => { a[i] = f(); return a; });
    }
    for (const i of spec.bytes ?? []) {
      for (const [k, f] of Object.entries(BYTES)) add(`arg${i}=${k}`, (a) => { a[i] = f(); return a; });
    }
    for (const i of spec.ints ?? []) {
      for (const [k, v] of Object.entries(INTS)) add(`arg${i}=${k}`, (a) => { a[i] = v; return a; });
    }
    for (const [i, keys] of Object.entries(spec.opts ?? {})) {
      for (const [k, v] of Object.entries(OPTIONS)) add(`arg${i}=${k}`, (a) => { a[i] = v; return a; });
      for (const [key, kind] of Object.entries(keys)) {
        for (const [k, v] of Object.entries(KIND_VALUES[kind]())) {
          add(`arg${i}.${key}=${k}`, (a) => { a[i] = { ...a[i], [key]: v }; return a; });
        }
      }
    }
  }
  // The report's own reproductions (ids `report#N` are the case numbers of
  // bad-input-2026-12-16.md), each a regression test.
  const paper = { ar: [-0.5671, -0.2613, -0.0697], ma: [-0.9963], sigma2: 5.812 };
  const scaled = (gk, f) => { const c = allanOf(gk); return { ...c, ...f(c) }; };
  const report = {
    'report#935': (gk) => gk.fitArma(gk.simulateArma(paper, 5000, 1), { p: 3, q: 1, longArOrder: 1 }),
    'report#938': (gk) => gk.analyze(gk.simulateArma(paper, 5000, 1), { rate: 100, p: 3, q: 1, longArOrder: 1 }),
    'report#858': (gk) => gk.analyze(record(3000), { rate: 100, method: 'mle', longArOrder: 0 }),
    'report#714': (gk) => gk.fitNoiseModel(scaled(gk, (c) => ({ dev: c.dev.map((v) => v * 1e200) }))),
    'report#715': (gk) => gk.fitNoiseModel(scaled(gk, (c) => ({ dev: c.dev.map((v) => v * 1e-200) }))),
    'report#717': (gk) => gk.fitNoiseModel(scaled(gk, (c) => ({ tau: c.tau.map(() => 0) }))),
    'report#720': (gk) => gk.fitNoiseModel(scaled(gk, (c) => ({ count: c.count.map(() => 0) }))),
    'report#721': (gk) => gk.fitNoiseModel(scaled(gk, (c) => ({ count: c.count.map(() => -5) }))),
    'report#821': (gk) => gk.analyze(record(3000), { rate: 1e-300 }),
    'report#921': (gk) => gk.analyze(record(3000).map((v) => v * 1e150), { rate: 100 }),
    'report#bug1-decimate': (gk) => gk.decimate(new Float64Array(4.78e6), 900),
    'report#500': (gk) => gk.difference([1, 2, 3], -1),
    'report#579': (gk) => gk.simulateArma({ ar: [0.5] }, -1, 1),
    'report#119': (gk) => { const p = new gk.CsvParser({ sizeHint: 1e12 }); p.push(csv()); return p.finish(); },
    'report#130': (gk) => gk.parseCsv(new TextEncoder().encode('a,b\n1,2\n3,4\n'), { sizeHint: 1e10 }),
  };
  for (const [id, run] of Object.entries(report)) list.push({ id, fn: 'CsvParser', make: () => run });
  // The streaming parser: hostile options, chunks, and use after finish.
  const parser = (what, run) => list.push({ id: `CsvParser:${what}`, fn: 'CsvParser', make: (gk) => () => run(gk) });
  for (const [k, v] of Object.entries({ ...OPTIONS, 'sizeHint-1e12': { sizeHint: 1e12 }, 'sizeHint-neg': { sizeHint: -1 }, 'sizeHint-NaN': { sizeHint: NaN }, 'sizeHint-2^53': { sizeHint: 2 ** 53 } })) {
    parser(`options=${k}`, (gk) => { const p = new gk.CsvParser(v); try { p.push(csv()); return p.finish(); } finally { p.free?.(); } });
  }
  for (const [k, f] of Object.entries(BYTES)) {
    parser(`push=${k}`, (gk) => { const p = new gk.CsvParser({}); try { p.push(f()); return p.finish(); } finally { p.free?.(); } });
  }
  parser('finish-twice', (gk) => { const p = new gk.CsvParser({}); p.push(csv()); p.finish(); return p.finish(); });
  parser('push-after-finish', (gk) => { const p = new gk.CsvParser({}); p.push(csv()); p.finish(); return p.push(csv()); });
  parser('use-after-free', (gk) => { const p = new gk.CsvParser({}); p.free(); return p.push(csv()); });
  // The streaming log reader: hostile options, sizes and chunks, a real log cut anywhere, misuse.
  const reader = (what, run) => list.push({ id: `LogReader:${what}`, fn: 'LogReader', make: (gk) => () => run(gk) });
  const ulog = readFileSync(new URL('./data/logs/px4.ulg', import.meta.url));
  const drain = (r, bytes, piece = 4096) => {
    for (let at, n = 0; (at = r.nextOffset()) !== undefined && n < 1e5; n++) r.push(bytes.subarray(at, at + piece));
    return r.finish();
  };
  for (const [k, v] of Object.entries(OPTIONS)) {
    reader(`options=${k}`, (gk) => drain(new gk.LogReader(v, ulog.length), ulog));
  }
  for (const size of [-1, NaN, Infinity, 2 ** 53, 1e300, 0, 3]) {
    reader(`fileSize=${size}`, (gk) => drain(new gk.LogReader({}, size), ulog));
  }
  for (const [k, f] of Object.entries(BYTES)) {
    reader(`push=${k}`, (gk) => { const r = new gk.LogReader({}); try { r.push(f()); return r.finish(); } finally { r.free?.(); } });
  }
  for (const cut of [0, 1, 7, 16, 100, 1000, ulog.length >> 1, ulog.length - 1]) {
    reader(`cut=${cut}`, (gk) => drain(new gk.LogReader({}, cut), ulog.subarray(0, cut), 997));
  }
  reader('finish-twice', (gk) => { const r = new gk.LogReader({}, ulog.length); drain(r, ulog); return r.finish(); });
  reader('push-after-finish', (gk) => { const r = new gk.LogReader({}); r.finish(); return r.push(ulog); });
  reader('use-after-free', (gk) => { const r = new gk.LogReader({}); r.free(); return r.push(ulog); });
  return list;
}

// ---- the worker: one case at a time, each in a fresh instance (tests/wasm_pool.mjs) ----------

/** Runs case `index` on the fresh instance `gk`: `ok` when it returns, else the throw classified. */
function runCase(gk, index, all) {
  const c = all[index];
  try {
    if (c.fn === 'CsvParser' || c.fn === 'LogReader') {
      c.make(gk)(gk);
    } else {
      const args = c.make(gk);
      gk[c.fn](...args);
    }
    return { outcome: 'ok', message: '' };
  } catch (error) {
    return { outcome: classify(error), message: String(error?.message ?? error).slice(0, 200) };
  }
}

if (!isMainThread) {
  const all = cases();
  await serveCases((gk, index) => runCase(gk, index, all));
} else {
  const { test } = await import('node:test');
  const assert = (await import('node:assert/strict')).default;
  test('every export survives hostile arguments: no panic, no hang', { timeout: 240_000 }, async () => {
    const module = await import(new URL('gyrokit.js', PKG));
    const exported = Object.keys(module).filter((k) => k !== 'default' && k !== 'initSync');
    const covered = new Set([...Object.keys(EXPORTS), 'CsvParser', 'LogReader', ...SKIPPED]);
    const uncovered = exported.filter((k) => !covered.has(k));
    const all = cases();
    const started = performance.now();
    const results = await runPool(new URL(import.meta.url), all.length, { timeBound: TIME_BOUND, workers: WORKERS, casesPerWorker: CASES_PER_WORKER });
    const counts = { cases: all.length, ok: 0, clean: 0, panic: 0, hang: 0, dirty: 0 };
    const unexpected = [];
    const nowPassing = [];
    for (const [i, r] of results.entries()) {
      counts[r.outcome === 'ok' ? 'ok' : r.outcome]++;
      const bad = r.outcome === 'panic' || r.outcome === 'hang' || r.outcome === 'dirty';
      const expected = Object.hasOwn(expectedToPanicToday, all[i].id);
      if (bad && !expected) unexpected.push(`${all[i].id}: ${r.outcome} — ${r.message}`);
      if (!bad && expected) nowPassing.push(all[i].id);
    }
    const seconds = ((performance.now() - started) / 1000).toFixed(1);
    console.log(`hostile: ${counts.cases} cases in ${seconds} s: ${counts.ok} ok, ${counts.clean} clean errors, `
      + `${counts.panic} panics, ${counts.hang} hangs, ${counts.dirty} dirty errors `
      + `(${Object.keys(expectedToPanicToday).length} expected today); skipped in node: ${[...SKIPPED].join(', ')} `
      + '(plotters measures text through the DOM: run in Chromium)');
    if (nowPassing.length > 0) console.log(`now passing, remove from expectedToPanicToday: ${nowPassing.join(', ')}`);
    if (process.env.HOSTILE_LIST) for (const [i, r] of results.entries()) if (r.outcome !== 'ok' && r.outcome !== 'clean') console.log(`${all[i].id}\t${r.outcome}\t${r.message}`);
    assert.deepEqual(uncovered, [], `exports with no hostile cases: ${uncovered.join(', ')}`);
    assert.deepEqual(unexpected, [], `unexpected panics, hangs or dirty errors:\n${unexpected.join('\n')}`);
  });

  // Report #992/#993/#999: wasm-bindgen's own copy of a series aborted the module (or threw
  // "offset is out of bounds") before the core could refuse its size. The series is now copied
  // with a fallible allocation; a size past one wasm32 block is an error naming it, and the
  // module goes on. (The 2.7e8 zeros are allocated lazily: this takes milliseconds.)
  test('a series or bytes too big for wasm memory are refused by their size, and the module goes on', async () => {
    const gk = await import(new URL('gyrokit.js?series-copy', PKG));
    await gk.default({ module_or_path: readFileSync(new URL('gyrokit_bg.wasm', PKG)) });
    assert.throws(() => gk.describe(new Float64Array(2.7e8)),
      /^Error: describe: x has 270000000 values \(2\.2 GB\), more than the wasm module's memory can hold/);
    assert.throws(() => gk.allanDeviation(new Float64Array(3e8), { rate: 1 }), /allanDeviation: y has 300000000 values/);
    assert.throws(() => gk.describe('1,2,3'), /describe: x must be a Float64Array or an array of numbers, found string/);
    assert.throws(() => gk.describe(null), /found null/);
    assert.throws(() => gk.describe(new BigInt64Array([1n, 2n])), /found a BigInt array \(convert it: Float64Array\.from\(x, Number\)\)/);
    assert.throws(() => gk.parseCsv(new Uint8Array(2.2e9)), /parseCsv: the bytes are 2200000000 \(2\.2 GB\), more than the wasm module's memory can hold/);
    assert.equal(gk.describe([1, 2, 3]).mean, 2);
    assert.equal(gk.describe(new Float32Array([1, 2, 3, 6])).mean, 3);
    assert.equal(gk.describe(new Float64Array([4, 6])).mean, 5);
    // analyze's and analyzeNoise's stated bounds (#1000, #1001), refused before any work.
    const long = new Float64Array(5e7 + 1);
    assert.throws(() => gk.analyze(long, { rate: 100 }), /analyze: the record has 50000001 samples, more than the 50000000/);
  });
}
