// The shared loader of the node harnesses (tests/hostile.test.mjs, tests/report_cases.test.mjs):
// each case runs in a fresh wasm instance (the glue of www/pkg/gyrokit.js re-imported with a query
// string, so that it holds a new `WebAssembly.Instance` of one compiled module), in worker threads
// that are killed when a case passes its time bound. A harness builds its list of cases the same
// way in every thread and calls `serveCases` in the workers and `runPool` in the main thread.
import { parentPort, Worker } from 'node:worker_threads';
import { readFileSync } from 'node:fs';

/** The web build: www/pkg/, or the folder in GYROKIT_PKG. */
export const PKG = process.env.GYROKIT_PKG
  ? new URL(`file://${process.env.GYROKIT_PKG.replace(/\/?$/, '/')}`)
  : new URL('../www/pkg/', import.meta.url);

/**
 * What a throw is: `panic` (wasm's 'unreachable', any `WebAssembly.RuntimeError`), `dirty` (not an
 * `Error`, or a message with Rust debug formatting or wasm-bindgen's aliasing guard), or `clean`.
 */
export function classify(error) {
  if (error instanceof WebAssembly.RuntimeError || /unreachable/i.test(String(error?.message ?? error))) return 'panic';
  if (!(error instanceof Error)) return 'dirty';
  if (/Some\(|\bNone\b|recursive use of an object/.test(error.message)) return 'dirty';
  return 'clean';
}

/**
 * The worker's side: answers `{ index }` messages with `run(gk, index)`'s reply (an object with at
 * least `outcome` and `message`), each index in a fresh instance. A throw out of `run` is classified.
 */
export async function serveCases(run) {
  const module = new WebAssembly.Module(readFileSync(new URL('gyrokit_bg.wasm', PKG)));
  parentPort.on('message', async ({ index }) => {
    let reply;
    try {
      const gk = await import(new URL(`gyrokit.js?case=${index}`, PKG));
      gk.initSync({ module });
      reply = await run(gk, index);
    } catch (error) {
      reply = { outcome: classify(error), message: String(error?.message ?? error).slice(0, 300) };
    }
    parentPort.postMessage({ ...reply, index });
  });
  parentPort.postMessage({ ready: true });
}

/**
 * The main thread's side: runs cases 0…count-1 in `workers` lanes of worker threads started from
 * `workerUrl` (a module that calls `serveCases` when it is not the main thread). A case that has
 * not answered after `timeBound(index)` ms is `{ outcome: 'hang' }` and its worker is replaced; a
 * worker that dies takes its case with it (`panic`). A worker is replaced after `casesPerWorker`
 * cases, and after any case for which `alone(index)` is true (a case that may hold much memory).
 * Returns the replies, by index.
 */
export async function runPool(workerUrl, count, { timeBound, workers = 2, casesPerWorker = 40, alone = () => false }) {
  const bound = typeof timeBound === 'function' ? timeBound : () => timeBound;
  const results = new Array(count);
  let next = 0;
  const lane = () => new Promise((resolveLane) => {
    let worker;
    let done = 0;
    let timer;
    const spawn = () => {
      const w = new Worker(workerUrl);
      worker = w;
      done = 0;
      w.on('message', (m) => {
        if (w !== worker) return; // a late answer from a worker already replaced
        if (m.ready) return feed();
        clearTimeout(timer);
        results[m.index] = m;
        done++;
        if (done >= casesPerWorker || alone(m.index)) {
          worker.terminate();
          spawn();
        } else {
          feed();
        }
      });
      w.on('error', (e) => {
        if (w !== worker) return;
        clearTimeout(timer);
        const index = worker.current;
        if (index != null && !results[index]) results[index] = { index, outcome: 'panic', message: `worker died: ${e.message}` };
        spawn();
      });
    };
    const feed = () => {
      if (next >= count) {
        worker.terminate();
        resolveLane();
        return;
      }
      const index = next++;
      worker.current = index;
      const ms = bound(index);
      timer = setTimeout(() => {
        results[index] = { index, outcome: 'hang', message: `no answer in ${ms} ms` };
        worker.terminate();
        spawn();
      }, ms);
      worker.postMessage({ index });
    };
    spawn();
  });
  await Promise.all(Array.from({ length: workers }, lane));
  return results;
}
