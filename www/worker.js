// The page's computation runs here, off the main thread: the wasm core is loaded once, each
// request { id, op, args } gets one reply { id, ok, result | error }, and long operations send
// { id, progress: { done, total } } on the way. A "ready" (or "fatal") message says whether the
// core could be loaded.
import init, { CsvParser, describe } from './pkg/gyrokit.js';

/** Progress is posted at most this often (ms). */
const PROGRESS_EVERY = 100;

const ops = {
  // Stream a CSV file through the parser (memory: the columns plus one chunk) and describe
  // each column.
  async load({ file, options }, progress) {
    const parser = new CsvParser({ ...options, sizeHint: file.size });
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
          progress({ done, total: file.size });
        }
      }
    } finally {
      reader.releaseLock();
    }
    const table = parser.finish();
    parser.free();
    const stats = table.data.map((column) => describe(column));
    return {
      columns: table.columns,
      rows: table.rows,
      sampleRate: table.sampleRate ?? null,
      timeColumn: table.timeColumn ?? null,
      warnings: table.warnings,
      stats,
    };
  },
};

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
