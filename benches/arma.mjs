// ARMA estimation: gyrokit's wasm build under node against statsmodels, on the same seeded
// series, in the same run. gyrokit's times are medians of ROUNDS after one untimed call (V8
// compiles the wasm functions to optimised code on their first calls); statsmodels' are one run
// each where a run takes seconds (its times vary less than that matters here).
//   node benches/arma.mjs [PYTHON]
import { writeFileSync } from 'node:fs';
import { dir, gyrokit, paper, referenceRun as refRun, time as timeRounds } from './common.mjs';

const ROUNDS = Number(process.env.ROUNDS ?? 5);
const time = (f, rounds = ROUNDS) => {
  f();
  return timeRounds(f, rounds);
};
const series = (n, seed) => {
  const x = gyrokit.simulateArma(paper, n, seed);
  const path = `${dir}arma-${n}.txt`;
  writeFileSync(path, Array.from(x, (v) => v.toPrecision(17)).join('\n'));
  return { x: Float64Array.from(x.map((v) => Number(v.toPrecision(17)))), path };
};

const rows = [];
for (const n of [10_000, 100_000]) {
  const { x, path } = series(n, 7);
  const ours = time(() => gyrokit.fitArma(x, { p: 3, q: 1 }));
  const theirs = refRun('arima-mle', path, '3', '1');
  rows.push({ workload: `exact MLE ARMA(3,1), n = ${n}`, gyrokit: ours.seconds, reference: theirs.seconds,
    tool: `statsmodels ${theirs.version} ARIMA.fit`,
    note: `logL ${ours.result.logLikelihood.toFixed(3)} vs ${theirs.logLikelihood.toFixed(3)}` });
}
{
  const { x, path } = series(10_000, 8);
  const ours = time(() => gyrokit.selectArmaOrder(x, { maxP: 4, maxQ: 2 }));
  const theirs = refRun('order-select', path, '4', '2');
  const b = ours.result.best.bic;
  rows.push({ workload: 'order grid p ≤ 4, q ≤ 2 by MLE, n = 10000', gyrokit: ours.seconds, reference: theirs.seconds,
    tool: `statsmodels ${theirs.version} arma_order_select_ic`, note: `BIC picks (${b.p},${b.q}) vs (${theirs.bic})` });
}
{
  const x = gyrokit.simulateArma(paper, 1_000_000, 9);
  const ours = time(() => gyrokit.fitArma(x, { p: 3, q: 1, method: 'hannan-rissanen', longArOrder: 6 }));
  rows.push({ workload: 'Hannan–Rissanen ARMA(3,1), long AR(6), n = 1e6', gyrokit: ours.seconds, reference: null,
    tool: '(target: under 1 s)', note: '' });
}

console.log(`ARMA estimation, gyrokit wasm under node ${process.version}, median of ${ROUNDS} after a warm-up call`);
for (const r of rows) {
  const ratio = r.reference ? `${(r.reference / r.gyrokit).toFixed(1)}x` : '';
  console.log(`  ${r.workload.padEnd(48)} gyrokit ${r.gyrokit.toFixed(3)} s  ${r.tool} ${r.reference ? r.reference.toFixed(2) + ' s' : ''}  ${ratio}  ${r.note}`);
}
console.log(JSON.stringify(rows));
