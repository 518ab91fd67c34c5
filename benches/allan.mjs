// Allan deviation: gyrokit's wasm build under node against allantools.oadev (octave τ), on the
// same seeded gyro record, alternating one run each for ROUNDS rounds; medians reported.
//   node benches/allan.mjs [PYTHON]
import { writeFileSync } from 'node:fs';
import { dir, gyrokit, gyroRecord, median, referenceRun, time } from './common.mjs';

const ROUNDS = Number(process.env.ROUNDS ?? 5);
const seconds = (f) => {
  const { seconds: s, result } = time(f, 1);
  return { s, result };
};
const { rate } = gyroRecord;

const rows = [];
for (const n of [1_000_000, 10_000_000]) {
  const y = gyrokit.simulateGyro({ ...gyroRecord, n, seed: 11 });
  const path = `${dir}gyro-${n}.f64`;
  writeFileSync(path, Buffer.from(y.buffer, y.byteOffset, y.byteLength));
  gyrokit.allanDeviation(y, { rate, confidence: null }); // grows the wasm memory once
  const ours = [], withIntervals = [], theirs = [];
  let last, ref;
  for (let r = 0; r < ROUNDS; r++) {
    const a = seconds(() => gyrokit.allanDeviation(y, { rate, confidence: null }));
    ours.push(a.s);
    last = a.result;
    withIntervals.push(seconds(() => gyrokit.allanDeviation(y, { rate })).s);
    ref = referenceRun('oadev', path, String(rate));
    theirs.push(ref.seconds);
  }
  const worst = Math.max(...last.dev.map((d, i) => Math.abs(d - ref.dev[i]) / ref.dev[i]));
  rows.push({ workload: `oadev, octave τ, n = ${n.toExponential(0)}`, gyrokit: median(ours),
    reference: median(theirs), tool: `allantools ${ref.version} oadev`,
    note: `${last.tau.length} τ, same τ as allantools: ${last.tau.length === ref.tau.length}, ` +
      `largest relative difference ${worst.toExponential(1)}` });
  rows.push({ workload: `… with noise type, EDF and 68 % intervals, n = ${n.toExponential(0)}`,
    gyrokit: median(withIntervals), reference: null, tool: '(allantools has no such call)', note: '' });
}

const line = (r) => `| ${r.workload} | ${r.gyrokit.toFixed(3)} s | ${r.reference == null ? '–' : r.reference.toFixed(3) + ' s'} | ${
  r.reference == null ? '–' : (r.reference / r.gyrokit).toFixed(1) + '×'} | ${r.tool} | ${r.note} |`;
const table = ['| workload | gyrokit (wasm, node) | reference | ratio | reference tool | note |',
  '|---|---|---|---|---|---|', ...rows.map(line)].join('\n');
console.log(table);
writeFileSync(`${dir}allan.json`, JSON.stringify(rows, null, 1));
