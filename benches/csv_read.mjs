// CSV reading: gyrokit's wasm build under node against pandas.read_csv, on the same file, in the
// same run, alternating, median of ROUNDS. gyrokit streams the file from disk in 1 MiB chunks
// through CsvParser (what the page does); pandas reads the path. Peak memory of gyrokit is the
// peak RSS (VmHWM, Linux) of a child process that only parses, minus that of one that only loads
// the module; it counts the wasm memory and the Float64Arrays handed to JS.
//   node benches/csv_read.mjs FILE [PYTHON]
import { openSync, readSync, closeSync, statSync, readFileSync } from 'node:fs';
import { execFileSync } from 'node:child_process';
import { createRequire } from 'node:module';
import { fileURLToPath } from 'node:url';

const require = createRequire(import.meta.url);
const PKG = fileURLToPath(new URL('../target/pkg-node/gyrokit.js', import.meta.url));
const CHUNK = 1 << 20;
const ROUNDS = Number(process.env.ROUNDS ?? 7);

function parseWithGyrokit(gyrokit, path) {
  const size = statSync(path).size;
  const parser = new gyrokit.CsvParser({ sizeHint: size });
  const buffer = new Uint8Array(CHUNK);
  const fd = openSync(path, 'r');
  try {
    for (;;) {
      const n = readSync(fd, buffer, 0, CHUNK, null);
      if (n === 0) break;
      parser.push(buffer.subarray(0, n));
    }
  } finally {
    closeSync(fd);
  }
  return parser.finish();
}

const median = (xs) => [...xs].sort((a, b) => a - b)[Math.floor(xs.length / 2)];

if (process.argv[2] === '--child') {
  // Peak-memory probe: parse once (or only load the module) and report max RSS in bytes.
  const gyrokit = require(PKG);
  let rows = 0;
  if (process.argv[3] === 'parse') rows = parseWithGyrokit(gyrokit, process.argv[4]).rows;
  // VmHWM is this process's own peak; ru_maxrss would carry the parent's over on Linux.
  const hwm = readFileSync('/proc/self/status', 'utf8').match(/VmHWM:\s+(\d+) kB/);
  process.stdout.write(JSON.stringify({ maxRss: Number(hwm[1]) * 1024, rows }));
  process.exit(0);
}

const [path, python = 'python3'] = process.argv.slice(2);
const size = statSync(path).size;
const gyrokit = require(PKG);
const pandasOnce = `
import sys, time, pandas as pd
t = time.perf_counter(); df = pd.read_csv(sys.argv[1]); dt = time.perf_counter() - t
print(dt, len(df), len(df.columns), pd.__version__)`;

const ours = [];
const theirs = [];
let shape;
let pandasVersion;
for (let round = 0; round < ROUNDS; round++) {
  const t0 = process.hrtime.bigint();
  const table = parseWithGyrokit(gyrokit, path);
  ours.push(Number(process.hrtime.bigint() - t0) / 1e9);
  shape = [table.rows, table.columns.length];
  const [seconds, rows, cols, version] = execFileSync(python, ['-c', pandasOnce, path], { encoding: 'utf8' })
    .trim().split(/\s+/);
  theirs.push(Number(seconds));
  pandasVersion = version;
  if (Number(rows) !== shape[0] || Number(cols) !== shape[1]) {
    throw new Error(`pandas read ${rows}x${cols}, gyrokit ${shape[0]}x${shape[1]}`);
  }
}

const probe = (...args) => JSON.parse(execFileSync(process.execPath, [fileURLToPath(import.meta.url), '--child', ...args], { encoding: 'utf8' }));
const baseline = probe('load').maxRss;
const peak = probe('parse', path).maxRss;
const columnsBytes = shape[0] * shape[1] * 8;

const mb = size / 1e6;
const result = {
  file: path, megabytes: mb, rows: shape[0], columns: shape[1], rounds: ROUNDS,
  gyrokitSeconds: median(ours), pandasSeconds: median(theirs), pandasVersion,
  gyrokitMBps: mb / median(ours), pandasMBps: mb / median(theirs),
  speedRatio: median(theirs) / median(ours),
  peakExtraBytes: peak - baseline, parsedColumnsBytes: columnsBytes, chunkBytes: CHUNK,
  peakOverColumns: (peak - baseline) / columnsBytes,
};
console.log(`CSV ${mb.toFixed(1)} MB, ${shape[0]} rows x ${shape[1]} columns, median of ${ROUNDS} alternating runs`);
console.log(`  gyrokit (wasm, node ${process.version})  ${result.gyrokitSeconds.toFixed(3)} s  ${result.gyrokitMBps.toFixed(0)} MB/s`);
console.log(`  pandas ${pandasVersion} read_csv        ${result.pandasSeconds.toFixed(3)} s  ${result.pandasMBps.toFixed(0)} MB/s`);
console.log(`  ratio (pandas time / gyrokit time)  ${result.speedRatio.toFixed(2)}x`);
console.log(`  gyrokit peak memory over baseline   ${(result.peakExtraBytes / 1e6).toFixed(1)} MB` +
  ` = ${result.peakOverColumns.toFixed(2)}x the parsed columns (${(columnsBytes / 1e6).toFixed(1)} MB) ; chunk ${CHUNK / 1e6} MB`);
console.log(JSON.stringify(result));
