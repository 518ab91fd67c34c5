// Reading a large MCAP of 400 Hz ROS 2 IMU messages (issue 20, point 5), in the wasm build under
// node, as the page's worker reads a dropped file: `LogReader` fed 16 MiB pieces at the offsets it
// asks for (the file is never held whole), beside the Python readers (rosbags; mcap with
// mcap-ros2-support) on the same file in the same run, and the CSV reader's MB/s on the 100 MB
// CSV of benches/csv_read.mjs for the issue's "at least as fast as the CSV reader". Peak memory:
// the wasm memory (it only grows) against the columns kept.
// Further MCAPs (other chunk compressions) get gyrokit's row only; CSVs the CSV reader's.
//   node benches/logs.mjs <python> <file.mcap> [more.mcap | file.csv]…   (MCAPs: tests/data/logs/make_logs.py --big)
//   node benches/logs.mjs --crc <file.mcap>…   the cost of the chunk CRC check: each MCAP read with
//                                              and without it (verifyCrc), gyrokit only
import { execFileSync } from 'node:child_process';
import { closeSync, openSync, readFileSync, readSync, statSync, writeFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import * as gyrokit from '../www/pkg/gyrokit.js';

const [python, path, ...more] = process.argv.slice(2);
const csvPaths = more.filter((f) => f.endsWith('.csv'));
const otherLogs = more.filter((f) => !f.endsWith('.csv'));
const wasm = gyrokit.initSync({ module: readFileSync(fileURLToPath(new URL('../www/pkg/gyrokit_bg.wasm', import.meta.url))) });
const dir = fileURLToPath(new URL('../target/bench/', import.meta.url));
const ROUNDS = 3;
const PIECE = 4 << 20;
/** The page's worker reads a log by 16 MiB slices (www/worker.js LOG_SLICE). */
const LOG_PIECE = 16 << 20;

/** The file through LogReader in pieces, as the worker does with File.slice. */
function streamed(file, options = {}) {
  const size = statSync(file).size;
  const fd = openSync(file);
  const reader = new gyrokit.LogReader(options, size);
  const buffer = new Uint8Array(LOG_PIECE);
  try {
    for (let at; (at = reader.nextOffset()) !== undefined;) {
      const n = readSync(fd, buffer, 0, LOG_PIECE, at);
      if (n === 0) break;
      reader.push(buffer.subarray(0, n));
    }
    return reader.finish();
  } finally {
    closeSync(fd);
  }
}

/** The CSV through CsvParser in pieces, as the worker does. */
function csvStreamed(file) {
  const size = statSync(file).size;
  const fd = openSync(file);
  const parser = new gyrokit.CsvParser({ sizeHint: size });
  const buffer = new Uint8Array(PIECE);
  try {
    for (let at = 0; ;) {
      const n = readSync(fd, buffer, 0, PIECE, at);
      if (n === 0) break;
      parser.push(buffer.subarray(0, n));
      at += n;
    }
    return parser.finish();
  } finally {
    closeSync(fd);
  }
}

const best = (run) => {
  let seconds = Infinity;
  let result;
  for (let r = 0; r < ROUNDS; r++) {
    const t = performance.now();
    result = run();
    seconds = Math.min(seconds, (performance.now() - t) / 1000);
  }
  return { seconds, result };
};

if (python === '--crc') {
  // Each file with the check and without it, alternately, best of ROUNDS each.
  const lines = ['| file | chunks read | with the CRC check | without (verifyCrc: false) | cost |', '|---|---|---|---|---|'];
  for (const file of [path, ...more]) {
    const mb = statSync(file).size / 1e6;
    const on = { seconds: Infinity };
    const off = { seconds: Infinity };
    for (let r = 0; r < ROUNDS; r++) {
      for (const [into, options] of [[on, {}], [off, { verifyCrc: false }]]) {
        const t = performance.now();
        const result = streamed(file, options);
        const seconds = (performance.now() - t) / 1000;
        if (seconds < into.seconds) Object.assign(into, { seconds, result });
      }
    }
    const i = on.result.integrity;
    const kind = file.match(/-(zstd|lz4|none)\.mcap$/)?.[1] ?? 'zstd'; // make_logs.py --big's default
    lines.push(`| ${(mb).toFixed(0)} MB MCAP, ${kind} chunks, ${(on.result.rows / 1e6).toFixed(2)} M messages | ${i.crcChecked} checked, ${i.crcAbsent} without CRC | `
      + `${on.seconds.toFixed(2)} s (${(mb / on.seconds).toFixed(0)} MB/s) | ${off.seconds.toFixed(2)} s (${(mb / off.seconds).toFixed(0)} MB/s) | `
      + `+${(on.seconds - off.seconds).toFixed(2)} s (${((on.seconds / off.seconds - 1) * 100).toFixed(1)} %) |`);
  }
  console.log(lines.join('\n'));
  process.exit(0);
}

const size = statSync(path).size;
const log = best(() => streamed(path));
const rows = log.result.rows;
const kept = log.result.data.reduce((s, c) => s + c.byteLength, 0);
const peak = wasm.memory.buffer.byteLength;
const checksum = [log.result.data[1].reduce((s, v) => s + v, 0), log.result.data[6].reduce((s, v) => s + v, 0)];
const csvs = csvPaths.map((file) => {
  const { seconds, result } = best(() => csvStreamed(file));
  return { file, seconds, rows: result.rows, columns: result.columns.length, mbps: statSync(file).size / 1e6 / seconds };
});
const others = otherLogs.map((file) => {
  const { seconds, result } = best(() => streamed(file));
  return { file, seconds, rows: result.rows, mbps: statSync(file).size / 1e6 / seconds };
});

const python_ = execFileSync(python, [fileURLToPath(new URL('./logs_reference.py', import.meta.url)), path, log.result.topic],
  { encoding: 'utf8', maxBuffer: 1 << 20 }).trim().split('\n').map((line) => JSON.parse(line));

// The C reference zstd decoder alone on the same chunks, natively: the ceiling of any decoder.
const czstd = JSON.parse(execFileSync(python, [fileURLToPath(new URL('./logs_reference.py', import.meta.url)), path, log.result.topic, 'czstd'],
  { encoding: 'utf8', maxBuffer: 1 << 20 }).trim());

const mbps = size / 1e6 / log.seconds;
const lines = ['| workload | gyrokit (wasm, node) | reference | ratio | note |', '|---|---|---|---|---|'];
for (const p of python_) {
  // The same messages, and the same sums of gyro x and accel z, or the row says so.
  const same = p.messages === rows && Math.abs(p.checksum[1] - checksum[0]) <= 1e-9 * Math.max(1, Math.abs(checksum[0]))
    && Math.abs(p.checksum[2] - checksum[1]) <= 1e-9 * Math.abs(checksum[1]);
  lines.push(`| MCAP, ${(size / 1e6).toFixed(0)} MB, ${(rows / 1e6).toFixed(2)} M IMU messages (zstd) | ${log.seconds.toFixed(2)} s (${mbps.toFixed(0)} MB/s) | `
    + `${p.reader} ${p.version}: ${p.seconds.toFixed(2)} s (${p.mb_per_s.toFixed(0)} MB/s) | ${(p.seconds / log.seconds).toFixed(1)}× | `
    + `${same ? 'same messages and sums' : `DIFFERENT: ${p.messages} messages, sums ${p.checksum.slice(1)} vs ${checksum}`}; best of ${ROUNDS}, 16 MiB pieces |`);
}
lines.push(`| the same file's ${czstd.chunks} zstd chunks decompressed, nothing else | — | ${czstd.version}, native, one thread: ${czstd.seconds.toFixed(2)} s `
  + `(${czstd.mb_per_s.toFixed(0)} MB/s of file, ${czstd.out_mb_per_s.toFixed(0)} MB/s out) | ${(mbps / czstd.mb_per_s).toFixed(2)}× | `
  + `gyrokit's whole read against the C decoder alone: no decoder in one thread reads this file faster than that column |`);
lines.push(`| peak wasm memory reading that MCAP | ${(peak / 2 ** 20).toFixed(0)} MiB | — | — | the columns kept: ${(kept / 2 ** 20).toFixed(0)} MiB (${(peak / kept).toFixed(2)}×); the file is never held whole |`);
for (const o of others) {
  lines.push(`| MCAP, ${(statSync(o.file).size / 1e6).toFixed(0)} MB, ${(o.rows / 1e6).toFixed(2)} M IMU messages (${o.file.match(/-(\w+)\.mcap$/)?.[1] ?? 'other'} chunks) | `
    + `${o.seconds.toFixed(2)} s (${o.mbps.toFixed(0)} MB/s) | — | — | gyrokit only; best of ${ROUNDS} |`);
}
for (const c of csvs) {
  lines.push(`| CSV reader on ${(statSync(c.file).size / 1e6).toFixed(0)} MB (${(c.rows / 1e6).toFixed(2)} M rows × ${c.columns}), the same way | `
    + `${c.seconds.toFixed(2)} s (${c.mbps.toFixed(0)} MB/s) | — | — | the zstd MCAP at ${(mbps / c.mbps).toFixed(2)}× its MB/s${others.map((o) => `, ${o.file.match(/-(\w+)\.mcap$/)?.[1] ?? 'other'} at ${(o.mbps / c.mbps).toFixed(2)}×`).join('')} |`);
}
console.log(lines.join('\n'));
writeFileSync(`${dir}logs.json`, JSON.stringify({ size, rows, seconds: log.seconds, peak, kept, python: python_, czstd, csvs, others }));
