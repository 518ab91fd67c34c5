// The page's computation runs here, off the main thread: the wasm core is loaded once, each
// request { id, op, args } gets one reply { id, ok, result | error }. Large arrays travel as
// transferables. A "ready" (or "fatal") message says whether the core could be loaded.
import init, { parseCsv, describe } from './pkg/gyrokit.js';

const ops = {
  // Parse a CSV file and describe each column.
  load({ bytes, options }) {
    const table = parseCsv(new Uint8Array(bytes), options ?? {});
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
    self.postMessage({ id, ok: true, result: ops[op](args) });
  } catch (error) {
    self.postMessage({ id, ok: false, error: error?.message ?? String(error) });
  }
};

ready.then(
  () => self.postMessage({ type: 'ready' }),
  (error) => self.postMessage({ type: 'fatal', error: `the estimation core did not load: ${error?.message ?? error}` }),
);
