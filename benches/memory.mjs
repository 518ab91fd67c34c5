// Peak memory of each gyrokit workload in the wasm build under node. Each workload runs once in
// a child process of its own: the child builds the input, runs the workload once on its first
// 2000 values (so that V8 has compiled the functions it uses: that code is not the workload's
// data), resets the kernel's peak-RSS mark (`5` to /proc/self/clear_refs, Linux), runs the
// workload and reports how far its peak resident set rose above the resident set at the reset.
// That counts the wasm linear memory the call grew and the arrays handed back to JS, and not
// the module, its compiled code or the input.
//   node benches/memory.mjs
import { execFileSync } from 'node:child_process';
import { readFileSync, writeFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { dir, gyrokit, gyroRecord, measuredArma, paper, paperRecord } from './common.mjs';

const arma = (n) => gyrokit.simulateArma(paper, n, 7);
const gyro = (n) => gyrokit.simulateGyro({ ...gyroRecord, n, seed: 11 });
const kalman = (n) => measuredArma(n, 21, 2);
const { rate } = gyroRecord;

/** name → [input, workload on it]. The CSV workload's peak is measured by csv_read.mjs. */
const workloads = {
  'exact MLE ARMA(3,1), n = 1e4': [() => arma(1e4), (x) => gyrokit.fitArma(x, { p: 3, q: 1 })],
  'exact MLE ARMA(3,1), n = 1e5': [() => arma(1e5), (x) => gyrokit.fitArma(x, { p: 3, q: 1 })],
  'order grid p ≤ 4, q ≤ 2, n = 1e4': [() => arma(1e4), (x) => gyrokit.selectArmaOrder(x, { maxP: 4, maxQ: 2 })],
  'Hannan–Rissanen ARMA(3,1), n = 1e6': [() => arma(1e6),
    (x) => gyrokit.fitArma(x, { p: 3, q: 1, method: 'hannan-rissanen', longArOrder: 6 })],
  'oadev octave τ, n = 1e6': [() => gyro(1e6), (y) => gyrokit.allanDeviation(y, { rate, confidence: null })],
  'oadev octave τ, n = 1e7': [() => gyro(1e7), (y) => gyrokit.allanDeviation(y, { rate, confidence: null })],
  'oadev with intervals, n = 1e7': [() => gyro(1e7), (y) => gyrokit.allanDeviation(y, { rate })],
  'exact Kalman filter, 1e6 steps': [() => kalman(1e6), (z) => gyrokit.kalmanFilter(z, paper, { method: 'exact', r: 2 })],
  'coloured filter, 1e6 steps': [() => kalman(1e6), (z) => gyrokit.kalmanFilter(z, paper, { method: 'colored', r: 2 })],
  'coloured filter, 1e7 steps': [() => kalman(1e7), (z) => gyrokit.kalmanFilter(z, paper, { method: 'colored', r: 2 })],
  'analyze end to end, n = 1e6': [() => paperRecord(1e6, 5), (x) => gyrokit.analyze(x, { rate: 100 })],
};

const status = (field) => Number(readFileSync('/proc/self/status', 'utf8').match(new RegExp(`${field}:\\s+(\\d+) kB`))[1]) * 1024;

if (process.argv[2] === '--child') {
  const [input, run] = workloads[process.argv[3]];
  const x = input();
  run(x.subarray(0, 2000));
  global.gc?.();
  writeFileSync('/proc/self/clear_refs', '5');
  const before = status('VmRSS');
  const result = run(x);
  const peak = status('VmHWM');
  process.stdout.write(JSON.stringify({ peakExtraBytes: peak - before, inputBytes: x.byteLength, kept: result != null }));
  process.exit(0);
}

const rows = Object.keys(workloads).map((name) => ({
  workload: name,
  ...JSON.parse(execFileSync(process.execPath, ['--expose-gc', fileURLToPath(import.meta.url), '--child', name],
    { encoding: 'utf8' })),
}));
const mb = (bytes) => (bytes / 1e6).toFixed(1);
console.log(`Peak memory of gyrokit (wasm, node ${process.version}): the rise of the process's peak RSS during the call`);
console.log(['| workload | input | peak over the input | ratio to input |', '|---|---|---|---|',
  ...rows.map((r) => `| ${r.workload} | ${mb(r.inputBytes)} MB | ${mb(r.peakExtraBytes)} MB | ${(r.peakExtraBytes / r.inputBytes).toFixed(1)}× |`)].join('\n'));
writeFileSync(`${dir}memory.json`, JSON.stringify(rows, null, 1));
