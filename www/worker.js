// The page's computation runs here, off the main thread: the wasm core is loaded once, each
// request { id, op, args } gets one reply { id, ok, result | error }, and long operations send
// { id, progress: { … } } on the way. A "ready" (or "fatal") message says whether the core could
// be loaded. The page runs one such worker per core: the first holds the loaded record; the
// others get copies of the columns they analyse (`hold`), and read shares of a ROS bag's or
// MCAP's chunks for it (`readShare`, `shareIn`). The main thread gets summaries and decimated
// series.
import init, {
  CsvParser, LogReader, analyze, analyzeNoise, decimate, describe, fitGmwm, incrementsToRate, simulateArma,
  waveletVariance,
} from './pkg/gyrokit.js';

/** Progress is posted at most this often (ms). */
const PROGRESS_EVERY = 100;
/** Columns of the drawn series (min and max each). */
const PLOT_COLUMNS = 900;
/** Bytes read from a log file per slice (the file is never read whole), and slices read ahead. */
const LOG_SLICE = 16 << 20;
const LOG_AHEAD = 2;
/** The readers' file types: a log by its name or its first bytes, else a CSV. */
const LOG_NAME = /\.(bag|mcap|ulg|db3)$/i;

/** The paper's eq. (4): φ = (−0.5671, −0.2613, −0.0697), θ₁ = −0.9963, σ² = 5.812 (°/h)². */
const PAPER_MODEL = { ar: [-0.5671, -0.2613, -0.0697], ma: [-0.9963], sigma2: 5.812 };

/** The record the page works on: { columns, data: Float64Array[], sampleRate, … }. */
let record = null;
/** Columns handed to this worker by the page (index → Float64Array), when it is not the one
 * that holds the record. */
let held = new Map();
/** The filter outputs of the last analysis of each column (by index), for the CSV export. */
let outputs = {};

function summary(table) {
  const n = table.columns.length;
  // Stamps in an assumed or unknown unit give no rate until the user names the unit: the
  // page asks (the rate as if seconds is never shown as detected).
  const asksTimeUnit = table.timeColumn != null && ['assumed', 'unknown'].includes(table.timeUnitSource);
  return {
    columns: table.columns,
    rows: table.rows,
    sampleRate: asksTimeUnit ? null : table.sampleRate ?? null,
    medianRate: table.medianRate ?? null,
    timeColumn: table.timeColumn ?? null,
    roles: table.roles ?? Array(n).fill(null),
    axes: table.axes ?? Array(n).fill(null),
    units: table.units ?? Array(n).fill(null),
    layout: table.layout ?? null,
    timeUnit: table.timeUnit ?? null,
    timeUnitSource: table.timeUnitSource ?? null,
    timeStepWritten: table.timeStepWritten ?? null,
    timeStart: table.timeStart ?? table.startNs ?? null,
    format: table.format ?? 'csv',
    topics: table.topics ?? null,
    topic: table.topic ?? null,
    integrity: table.integrity ?? null,
    statedVariance: table.statedVariance ?? null,
    warnings: table.warnings,
    stats: table.data.map((column) => describe(column)),
    // The point-to-point spread of each column (the standard deviation of its first
    // difference), from which the page checks that a unit is plausible.
    spreads: table.data.map((column, i) => (table.columns[i] === table.timeColumn || column.length < 3
      ? null : differenceStd(column))),
    source: table.source,
  };
}

/** The standard deviation of a column's first difference (n − 1 denominator), without a copy:
 * the differences' mean is (x[n−1] − x[0]) / (n − 1) (their sum telescopes), then one pass of
 * squares in two chains (a spread for the unit check, not a reported statistic; Welford's update,
 * a division a value, took 30 ms a 4.4 M column); null when it is not finite. */
function differenceStd(x) {
  const n = x.length;
  const mean = (x[n - 1] - x[0]) / (n - 1);
  let a = 0;
  let b = 0;
  let i = 1;
  for (; i + 1 < n; i += 2) {
    const d = x[i] - x[i - 1] - mean;
    const e = x[i + 1] - x[i] - mean;
    a += d * d;
    b += e * e;
  }
  if (i < n) {
    const d = x[i] - x[i - 1] - mean;
    a += d * d;
  }
  const std = Math.sqrt((a + b) / (n - 2));
  return Number.isFinite(std) ? std : null;
}

/** Whether a file is a log (ROS 1 bag, MCAP, ULog, ROS 2 bag in SQLite): by its name, or by its
 * magic bytes. */
async function isLog(file) {
  if (LOG_NAME.test(file.name)) return true;
  const head = new Uint8Array(await file.slice(0, 16).arrayBuffer());
  const text = String.fromCharCode(...head);
  return text.startsWith('#ROSBAG V2.0') || text.startsWith('\x89MCAP') || text.startsWith('ULog\x01\x12\x35')
    || text.startsWith('SQLite format 3\0');
}

/** Streams a CSV through the parser (memory: the columns plus one chunk). */
async function readCsv(file, options, progress) {
  // The file's name is a cue for bare axes (Sensor Logger's `z,y,x` in Gyroscope.csv).
  const parser = new CsvParser({ fileName: file.name, ...options, sizeHint: file.size });
  const reader = file.stream().getReader();
  let done = 0;
  let last = 0;
  try {
    for (;;) {
      const { value, done: end } = await reader.read();
      if (end) break;
      parser.push(value);
      done += value.length;
      if (performance.now() - last > PROGRESS_EVERY) {
        last = performance.now();
        progress({ stage: 'read', done, total: file.size });
      }
    }
    return parser.finish();
  } finally {
    // Freed at once, also when a push throws: its buffers are wasm memory the finalizer would
    // otherwise hold until some later collection.
    reader.releaseLock();
    try { parser.free(); } catch { /* already consumed, or the instance is dead */ }
  }
}

/** Reads a log by File.slice where the reader asks (it may jump to the index and then to the
 * chunks that hold the topic): only the topic's columns are kept, never the whole file.
 * `split`, for a log read by several workers side by side: `{ share: { index, of } }`, and for
 * share 0 `shareOf(k)`, which resolves with share k's bytes (null when it failed). Share 0
 * appends each (reading a failed one's chunks itself) and returns the table; the others return
 * their bytes. */
async function readLog(file, options, progress, split) {
  const reader = new LogReader(options, file.size, split?.share);
  // Share 0 of n reads about the first n-th of the file: its progress is shown scaled to it.
  const scale = split?.share.index === 0 ? split.share.of : 1;
  try {
    await pump(reader, file, ({ done, total, ...rest }) => progress({ ...rest, done: Math.min(total, done * scale), total }));
    if (split?.share.index > 0) return reader.finishShare();
    if (reader.sharesPending() > 0) progress({ stage: 'join' });
    for (let k = 1; reader.sharesPending() > 0; k++) {
      let bytes = await split.shareOf(k);
      let appended = false;
      if (bytes) {
        try {
          reader.appendShare(bytes);
          appended = true;
        } catch { /* not the share expected: its chunks are read here */ }
      }
      bytes = null; // its memory, for the table
      if (!appended) {
        reader.readRest();
        await pump(reader, file, progress);
      }
    }
    return reader.finish();
  } finally {
    try { reader.free(); } catch { /* already consumed, or the instance is dead */ }
  }
}

/** Pushes the slices `reader` asks for until it needs none. The next LOG_AHEAD slices are read
 * meanwhile (the reader mostly asks for the bytes that follow; it jumps only to the index and
 * to the topic's chunks). Measured on a 1 GB MCAP in Chromium: the waits for the file 1.2 s
 * with 4 MiB slices and one ahead, 0.8 s with 16 MiB and two. */
async function pump(reader, file, progress) {
  const reading = new Map();
  const slice = (at) => {
    let bytes = reading.get(at);
    if (!bytes) {
      bytes = file.slice(at, at + LOG_SLICE).arrayBuffer();
      bytes.catch(() => { /* reported when awaited; a slice read ahead may go unused */ });
      reading.set(at, bytes);
    }
    return bytes;
  };
  let last = 0;
  for (let at; (at = reader.nextOffset()) !== undefined;) {
    const current = slice(at);
    for (const key of reading.keys()) if (key < at || key > at + LOG_AHEAD * LOG_SLICE) reading.delete(key);
    for (let k = 1; k <= LOG_AHEAD && at + k * LOG_SLICE < file.size; k++) slice(at + k * LOG_SLICE);
    reader.push(new Uint8Array(await current));
    reading.delete(at);
    if (performance.now() - last > PROGRESS_EVERY) {
      last = performance.now();
      progress({ stage: 'read', done: Math.min(file.size, at + LOG_SLICE), total: file.size });
    }
  }
}

/** Shares of split log reads that came from the other workers: `${token}:${index}` → bytes,
 * kept only while that read is in progress (`splitReads`). */
const sharesIn = new Map();
const shareWaiters = new Map();
const splitReads = new Set();

/** Share `index` of the split read `token`, once it comes. */
function shareOf(token, index) {
  const key = `${token}:${index}`;
  if (sharesIn.has(key)) {
    const bytes = sharesIn.get(key);
    sharesIn.delete(key);
    return Promise.resolve(bytes);
  }
  return new Promise((resolve) => shareWaiters.set(key, resolve));
}

/** The column an operation is about: one held here, or one of the record. */
function columnOf(index) {
  if (held.has(index)) return held.get(index);
  if (!record) throw new Error('load a record first');
  if (!Number.isInteger(index) || index < 0 || index >= record.data.length) {
    throw new Error(`no column ${index} in the record (it has ${record.data.length})`);
  }
  const column = record.columns[index];
  if (column === record.timeColumn && record.columns.indexOf(column) === index) {
    throw new Error(`“${column}” is the time column`);
  }
  return record.data[index];
}

const ops = {
  // Reads a CSV or a log file and describes each column. The previous record is replaced only
  // once the new one has been read. `options` are the reader's (a log's `topic`).
  // `split: { token, of }`: a log read with the other workers (`readShare`), this worker
  // reading share 0 and taking the others' from `shareIn`.
  async load({ file, options = {}, split }, progress) {
    if (split) splitReads.add(split.token); // before any await: a share may come at once
    const log = await isLog(file);
    let table;
    if (log && split) {
      try {
        table = await readLog(file, options, progress,
          { share: { index: 0, of: split.of }, shareOf: (k) => shareOf(split.token, k) });
      } finally {
        splitReads.delete(split.token);
        for (const key of [...sharesIn.keys()]) if (key.startsWith(`${split.token}:`)) sharesIn.delete(key);
      }
    } else {
      if (split) splitReads.delete(split.token);
      table = log ? await readLog(file, options, progress) : await readCsv(file, options, progress);
    }
    table.source = { kind: 'file', name: file.name, bytes: file.size };
    progress({ stage: 'describe', rows: table.rows });
    record = table;
    held = new Map();
    outputs = {};
    return summary(table);
  },

  // Share `index` of `of` of a log's chunks, read beside the worker that reads share 0: its
  // bytes (moved, not copied), for that worker's `shareIn`; null for a file that is no log.
  async readShare({ file, options = {}, index, of }) {
    if (!(await isLog(file))) return null;
    return readLog(file, options, () => {}, { share: { index, of } });
  },

  // Share `index` of the split read `token` (null: it failed): to the read waiting for it.
  shareIn({ token, index, bytes }) {
    const key = `${token}:${index}`;
    const waiter = shareWaiters.get(key);
    if (waiter) {
      shareWaiters.delete(key);
      waiter(bytes);
    } else if (splitReads.has(token)) {
      sharesIn.set(key, bytes);
    }
    return null;
  },

  // The demo record, seeded: an HRG rate record (°/h) with a bias of 1000 °/h whose first
  // difference is the paper's fitted ARMA(3, 1) (eq. 4, in READING.md's sign convention), so
  // that the page retraces the paper's method on a record like its own.
  demo({ seed, n, rate }) {
    const d = simulateArma(PAPER_MODEL, n - 1, seed);
    const y = new Float64Array(n);
    y[0] = 1000;
    for (let i = 1; i < n; i++) y[i] = y[i - 1] + d[i - 1];
    record = {
      columns: ['HRG rate [deg/h]'], data: [y], rows: n, sampleRate: rate, timeColumn: null,
      roles: ['gyro'], axes: [null], units: ['deg/h'], layout: null,
      warnings: [], source: { kind: 'demo', seed, n, rate, model: PAPER_MODEL },
    };
    held = new Map();
    outputs = {};
    return summary(record);
  },

  // A copy of a column of the record, for another worker (transferred, so the copy is made once).
  column({ index }) {
    return Float64Array.from(columnOf(index));
  },

  // Columns this worker is to analyse (copies from the worker that holds the record).
  hold({ columns }) {
    held = new Map(columns.map(({ index, data }) => [index, data]));
    outputs = {};
    return held.size;
  },

  // The sensor's noise model of one column: its Allan deviation and five coefficients.
  noise({ index, settings: asked }) {
    const { x, settings } = axisInput(index, asked);
    return analyzeNoise(x, settings);
  },

  // The GMWM noise model of one column (`model`: 'auto' or the terms), with the measured
  // wavelet variance it fitted (same robust choice), for the chart.
  gmwm({ index, settings: asked, model, robust }) {
    const { x, settings } = axisInput(index, asked);
    const fit = fitGmwm(x, { rate: settings.rate, model, robust });
    const wavelet = waveletVariance(x, { rate: settings.rate, robust });
    return { fit, wavelet };
  },

  // The paper's method on one column, addressed by its index (names may repeat).
  analyze({ index, settings: asked }, progress) {
    const { x, settings } = axisInput(index, asked);
    let last = 0;
    let lastStage = null;
    const report = analyze(x, settings, (stage, fraction) => {
      // A new stage is always posted (a short stage's report must not hide the next one's
      // start); within a stage, at most every PROGRESS_EVERY ms.
      if (stage !== lastStage || performance.now() - last > PROGRESS_EVERY || fraction === 1) {
        last = performance.now();
        lastStage = stage;
        progress({ stage, fraction });
      }
    });
    // The series the filters saw and their outputs, decimated for drawing; kept in full for the
    // CSV export.
    const signal = decimate(preparedSeries(x, settings.difference ?? 1), PLOT_COLUMNS);
    outputs[index] = {
      rate: report.settings.rate,
      difference: report.settings.difference,
      filters: report.filters.map((f) => ({ method: f.method, estimate: f.estimate })),
    };
    const plots = {
      signal: { index: signal.index, value: signal.value },
      filters: report.filters.map((f) => {
        const d = decimate(f.estimate, PLOT_COLUMNS);
        return { method: f.method, index: d.index, value: d.value };
      }),
    };
    for (const f of report.filters) delete f.estimate;
    return { report, plots };
  },

  // What this worker holds, in bytes: its wasm memory (which only grows: its peak), the record's
  // columns and the columns handed to it (for the benchmarks' memory figures).
  memory() {
    const bytes = (columns) => columns.reduce((sum, c) => sum + c.byteLength, 0);
    return {
      wasm: core?.memory?.buffer?.byteLength ?? null,
      record: record ? bytes(record.data) : 0,
      held: bytes([...held.values()]),
    };
  },

  // The filtered series of a column as CSV text: the values used first (as comments), then
  // time and one column per filter. Prepared sample k is raw sample k + d (d differences), so
  // it is stamped (k + d) / rate from the record's first sample, as the page draws it.
  exportCsv({ index, used }) {
    const output = outputs[index];
    if (!output) throw new Error(`column ${index + 1} has not been analysed`);
    const live = output.filters.filter((f) => f.estimate.length > 0);
    const lines = (used ?? []).map((line) => `# ${line}`);
    const d = output.difference ?? 1;
    lines.push(`# t [s]: the time of prepared sample k, (k + ${d}) / ${output.rate} Hz from the record's first sample`);
    lines.push(['t [s]', ...live.map((f) => f.method)].join(','));
    const n = live[0]?.estimate.length ?? 0;
    for (let k = 0; k < n; k++) {
      lines.push([((k + d) / output.rate).toPrecision(12), ...live.map((f) => f.estimate[k].toPrecision(12))].join(','));
    }
    return `${lines.join('\n')}\n`;
  },
};

/** A column and the core's settings for it: per-sample increments (`settings.increment`, Δθ in
 * rad or deg, Δv in m/s) become the rates Δ·rate first, in the unit the settings name. */
function axisInput(index, { increment, ...settings }) {
  const column = columnOf(index);
  if (increment == null) return { x: column, settings };
  return { x: incrementsToRate(column, { unit: increment, rate: settings.rate }).rates, settings };
}

/** The differenced, demeaned series (as analyze prepares it), for drawing. */
function preparedSeries(x, order) {
  let y = x;
  for (let d = 0; d < order; d++) {
    const next = new Float64Array(y.length - 1);
    for (let i = 0; i < next.length; i++) next[i] = y[i + 1] - y[i];
    y = next;
  }
  let mean = 0;
  for (const v of y) mean += v;
  mean /= y.length;
  return y.map((v) => v - mean);
}

/** Runs the hot paths once on a small synthetic record, so that the browser's optimising
 * compiler has tiered them up before a real record comes: a wasm function's first long call
 * otherwise runs in the baseline tier throughout (measured: the first 4.4 M-sample noise model
 * 0.87 s against 0.27–0.52 s for the next ones). Best effort: a failure here changes nothing. */
function warmUp() {
  const n = 20_000;
  const lines = ['timestamp [ns],gyro_x [rad/s],gyro_y [rad/s],gyro_z [rad/s],acc_x [m/s^2],acc_y [m/s^2],acc_z [m/s^2]'];
  let seed = 12345;
  const noise = () => ((seed = (seed * 16807) % 2147483647) / 2147483647) - 0.5;
  let walk = 0;
  const x = new Float64Array(n);
  for (let i = 0; i < n; i++) {
    walk += 1e-3 * noise();
    x[i] = walk + noise();
    if (i < 2000) lines.push(`${1700000000000000000n + BigInt(i) * 2500000n},${x[i].toPrecision(9)},${noise().toPrecision(9)},0.001,9.80665,${noise()},-0.5`);
  }
  try {
    const parser = new CsvParser({});
    parser.push(new TextEncoder().encode(`${lines.join('\n')}\n`));
    parser.finish();
    describe(x);
    analyzeNoise(x, { rate: 400, rateUnit: 'rad/s' });
  } catch { /* the real call will report its own error */ }
}

/** The wasm instance's exports (its memory is measured by the `memory` operation). */
let core = null;
const ready = init().then((exports) => {
  core = exports;
  warmUp();
});

self.onmessage = async ({ data: { id, op, args } }) => {
  try {
    await ready;
    if (!Object.hasOwn(ops, op)) throw new Error(`unknown operation ${op}`);
    const result = await ops[op](args, (progress) => self.postMessage({ id, progress }));
    // A column copy or a log share is moved, not copied again.
    const transfer = result instanceof Float64Array || result instanceof Uint8Array ? [result.buffer] : [];
    self.postMessage({ id, ok: true, result }, transfer);
  } catch (error) {
    self.postMessage({ id, ok: false, error: error?.message ?? String(error) });
  }
};

ready.then(
  () => self.postMessage({ type: 'ready' }),
  (error) => self.postMessage({ type: 'fatal', error: `the estimation core did not load: ${error?.message ?? error}` }),
);
