// The page's computation runs here, off the main thread: the wasm core is loaded once, each
// request { id, op, args } gets one reply { id, ok, result | error }, and long operations send
// { id, progress: { … } } on the way. A "ready" (or "fatal") message says whether the core could
// be loaded. The loaded record stays here; the main thread gets summaries and decimated series.
import init, { CsvParser, analyze, decimate, describe, simulateArma } from './pkg/gyrokit.js';

/** Progress is posted at most this often (ms). */
const PROGRESS_EVERY = 100;
/** Columns of the drawn series (min and max each). */
const PLOT_COLUMNS = 900;

/** The paper's eq. (4): φ = (−0.5671, −0.2613, −0.0697), θ₁ = −0.9963, σ² = 5.812 (°/h)². */
const PAPER_MODEL = { ar: [-0.5671, -0.2613, -0.0697], ma: [-0.9963], sigma2: 5.812 };

/** The record the page works on: { columns, data: Float64Array[], sampleRate, … }. */
let record = null;
/** The filter outputs of the last analysis of each column (by index), for the CSV export. */
let outputs = {};

function summary(table) {
  return {
    columns: table.columns,
    rows: table.rows,
    sampleRate: table.sampleRate ?? null,
    timeColumn: table.timeColumn ?? null,
    warnings: table.warnings,
    stats: table.data.map((column) => describe(column)),
    source: table.source,
  };
}

const ops = {
  // Stream a CSV file through the parser (memory: the columns plus one chunk) and describe
  // each column. The previous record is replaced only once the new one has parsed.
  async load({ file, options }, progress) {
    const parser = new CsvParser({ ...options, sizeHint: file.size });
    const reader = file.stream().getReader();
    let done = 0;
    let last = 0;
    let table;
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
      table = parser.finish();
    } finally {
      // Freed at once, also when a push throws: its buffers are wasm memory the finalizer would
      // otherwise hold until some later collection.
      reader.releaseLock();
      try { parser.free(); } catch { /* already consumed, or the instance is dead */ }
    }
    table.source = { kind: 'file', name: file.name, bytes: file.size };
    record = table;
    outputs = {};
    return summary(table);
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
      warnings: [], source: { kind: 'demo', seed, n, rate, model: PAPER_MODEL },
    };
    outputs = {};
    return summary(record);
  },

  // The paper's method on one column of the record, addressed by its index (names may repeat).
  analyze({ index, settings }, progress) {
    if (!record) throw new Error('load a record first');
    if (!Number.isInteger(index) || index < 0 || index >= record.data.length) {
      throw new Error(`no column ${index} in the record (it has ${record.data.length})`);
    }
    const column = record.columns[index];
    if (column === record.timeColumn && record.columns.indexOf(column) === index) {
      throw new Error(`“${column}” is the time column`);
    }
    let last = 0;
    const report = analyze(record.data[index], settings, (stage, fraction) => {
      if (performance.now() - last > PROGRESS_EVERY || fraction === 1) {
        last = performance.now();
        progress({ stage, fraction });
      }
    });
    // The series the filters saw and their outputs, decimated for drawing; kept in full for the
    // CSV export.
    const signal = decimate(preparedSeries(record.data[index], settings.difference ?? 1), PLOT_COLUMNS);
    outputs[index] = {
      rate: report.settings.rate,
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

  // The filtered series of a column as CSV text: time, then one column per filter.
  exportCsv({ index }) {
    const output = outputs[index];
    if (!output) throw new Error(`column ${index + 1} (“${record?.columns[index] ?? '?'}”) has not been analysed`);
    const live = output.filters.filter((f) => f.estimate.length > 0);
    const lines = [['t [s]', ...live.map((f) => f.method)].join(',')];
    const n = live[0]?.estimate.length ?? 0;
    for (let k = 0; k < n; k++) {
      lines.push([(k / output.rate).toPrecision(12), ...live.map((f) => f.estimate[k].toPrecision(12))].join(','));
    }
    return `${lines.join('\n')}\n`;
  },
};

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

const ready = init();

self.onmessage = async ({ data: { id, op, args } }) => {
  try {
    await ready;
    if (!Object.hasOwn(ops, op)) throw new Error(`unknown operation ${op}`);
    const result = await ops[op](args, (progress) => self.postMessage({ id, progress }));
    self.postMessage({ id, ok: true, result });
  } catch (error) {
    self.postMessage({ id, ok: false, error: error?.message ?? String(error) });
  }
};

ready.then(
  () => self.postMessage({ type: 'ready' }),
  (error) => self.postMessage({ type: 'fatal', error: `the estimation core did not load: ${error?.message ?? error}` }),
);
