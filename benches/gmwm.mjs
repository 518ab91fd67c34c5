// GMWM (issue 18, point 9): waveletVariance plus fitGmwm 'auto' on 1e7 samples in gyrokit's
// wasm build under node, and the cost of the model search (fitGmwm minus its own wavelet
// variance). No reference runs beside it: R's gmwm/simts are the only other implementation,
// and R's package registry is not reachable here. Medians of ROUNDS runs.
//   node benches/gmwm.mjs
import { writeFileSync } from 'node:fs';
import { dir, gyrokit, median, time } from './common.mjs';

const ROUNDS = Number(process.env.ROUNDS ?? 3);
const RATE = 100;
const N = 10_000_000;

/** Seeded WN + RW + two Gauss–Markov terms (per-sample variances; φ = e^{−β}). */
function composite(n, seed) {
  let s = seed;
  const u = () => ((s = (s * 16807) % 2147483647) / 2147483647);
  const gauss = () => Math.sqrt(-2 * Math.log(u() || 1e-300)) * Math.cos(2 * Math.PI * u());
  const gms = [{ beta: 0.05, sigma2: 1.0 }, { beta: 0.002, sigma2: 0.3 }].map((g) => ({ phi: Math.exp(-g.beta), drive: Math.sqrt(g.sigma2 * (1 - Math.exp(-2 * g.beta))), x: 0 }));
  const y = new Float64Array(n);
  let walk = 0;
  for (let i = 0; i < n; i++) {
    walk += Math.sqrt(1e-5) * gauss();
    let v = walk + gauss();
    for (const g of gms) {
      g.x = g.phi * g.x + g.drive * gauss();
      v += g.x;
    }
    y[i] = v;
  }
  return y;
}

const records = [
  ['IEEE 952 gyro (N, B, K), simulateGyro', gyrokit.simulateGyro({ rate: RATE, angleRandomWalk: 0.05, biasInstability: 0.01, rateRandomWalk: 1e-4, n: N, seed: 11 })],
  ['WN + RW + 2 GM', composite(N, 12345)],
];
const rows = [];
for (const [name, y] of records) {
  gyrokit.waveletVariance(y, { rate: RATE }); // grows the wasm memory once
  const wv = [], auto = [], fixed = [];
  let fit;
  for (let r = 0; r < ROUNDS; r++) {
    wv.push(time(() => gyrokit.waveletVariance(y, { rate: RATE }), 1).seconds);
    const a = time(() => gyrokit.fitGmwm(y, { rate: RATE }), 1);
    auto.push(a.seconds);
    fit = a.result;
    fixed.push(time(() => gyrokit.fitGmwm(y, { rate: RATE, model: ['WN', 'RW', 'GM', 'GM'] }), 1).seconds);
  }
  const w = median(wv), a = median(auto);
  rows.push({ workload: `waveletVariance + fitGmwm 'auto', ${name}, n = 1e7`, wavelet: w, auto: a, total: w + a,
    search: a - w, fixed: median(fixed), candidates: fit.candidates.length, model: fit.model.join(' + '), p: fit.gof.pValue });
}

const s = (v) => `${v.toFixed(3)} s`;
console.log(['| workload | waveletVariance | fitGmwm auto | the two | of which the search | fitGmwm WN+RW+2GM | candidates kept | model chosen (χ² p) |',
  '|---|---|---|---|---|---|---|---|',
  ...rows.map((r) => `| ${r.workload} | ${s(r.wavelet)} | ${s(r.auto)} | ${s(r.total)} | ${s(r.search)} | ${s(r.fixed)} | ${r.candidates} of 63 | ${r.model} (${r.p.toPrecision(2)}) |`)].join('\n'));
writeFileSync(`${dir}gmwm.json`, JSON.stringify(rows, null, 1));
