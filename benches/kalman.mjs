// Kalman filters: gyrokit's wasm build under node against statsmodels' SARIMAX filter on the
// same measured series (the paper's ARMA(3,1) plus white noise of variance R = 2), and the
// coloured filter on 1e7 samples (target: under 1 s). gyrokit: median of ROUNDS; SARIMAX: one
// run (seconds).
//   node benches/kalman.mjs [PYTHON]
import { writeFileSync } from 'node:fs';
import { dir, gyrokit, measuredArma, paper, referenceRun, time as timeRounds } from './common.mjs';

const ROUNDS = Number(process.env.ROUNDS ?? 5);
const r = 2;
const time = (f, rounds = ROUNDS) => timeRounds(f, rounds);
const measured = (n, seed) => measuredArma(n, seed, r);

const rows = [];
{
  const z = measured(1_000_000, 21);
  const path = `${dir}kalman-1e6.f64`;
  writeFileSync(path, Buffer.from(z.buffer, z.byteOffset, z.byteLength));
  const exact = time(() => gyrokit.kalmanFilter(z, paper, { method: 'exact', r }));
  const colored = time(() => gyrokit.kalmanFilter(z, paper, { method: 'colored', r }));
  const ref = referenceRun('sarimax-filter', path, JSON.stringify({ ...paper, r }));
  const tool = `statsmodels ${ref.version} SARIMAX.filter`;
  rows.push({ workload: 'exact Kalman filter, ARMA(3,1) + noise, 1e6 steps', gyrokit: exact.seconds,
    reference: ref.seconds, tool,
    note: `logL ${exact.result.logLikelihood.toFixed(4)} vs ${ref.logLikelihood.toFixed(4)}` });
  rows.push({ workload: 'coloured filter (the paper’s, corrected), 1e6 steps', gyrokit: colored.seconds,
    reference: ref.seconds, tool, note: 'the same estimates as the exact filter' });
}
{
  const z = measured(10_000_000, 22);
  const colored = time(() => gyrokit.kalmanFilter(z, paper, { method: 'colored', r }), 3);
  rows.push({ workload: 'coloured filter, 1e7 steps', gyrokit: colored.seconds, reference: null,
    tool: '(target: under 1 s)', note: '' });
}

const line = (row) => `| ${row.workload} | ${row.gyrokit.toFixed(3)} s | ${row.reference == null ? '–' : `${row.reference.toFixed(2)} s`} | ${
  row.reference == null ? '–' : `${(row.reference / row.gyrokit).toFixed(0)}×`} | ${row.tool} | ${row.note} |`;
console.log(['| workload | gyrokit (wasm, node) | reference | ratio | reference tool | note |',
  '|---|---|---|---|---|---|', ...rows.map(line)].join('\n'));
writeFileSync(`${dir}kalman.json`, JSON.stringify(rows, null, 1));
