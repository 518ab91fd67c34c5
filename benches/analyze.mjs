// analyze end to end in the wasm build under node, on 1e6 samples of a seeded record whose
// difference is the paper's ARMA(3,1) (no peer: an absolute time), with the wasm memory it
// needed (the linear memory only grows, so its size after the run is the peak).
//   node benches/analyze.mjs
import { writeFileSync } from 'node:fs';
import { dir, gyrokit, paperRecord } from './common.mjs';

const ROUNDS = Number(process.env.ROUNDS ?? 3);
const n = 1_000_000;
const x = paperRecord(n, 5);
const times = [];
let report;
for (let r = 0; r < ROUNDS; r++) {
  const t = process.hrtime.bigint();
  report = gyrokit.analyze(x, { rate: 100 });
  times.push(Number(process.hrtime.bigint() - t) / 1e9);
}
times.sort((a, b) => a - b);
const seconds = times[Math.floor(times.length / 2)];
const rss = process.resourceUsage().maxRSS / 1024; // MiB
const row = `| analyze end to end, n = 1e6 (grid, fit, 4 filters, 6 Allan fits) | ${seconds.toFixed(2)} s | – | – | `
  + `(no peer) | ARMA(${report.fit.p}, ${report.fit.q}); node peak RSS ${rss.toFixed(0)} MiB for an 8 MB record |`;
console.log(['| workload | gyrokit (wasm, node) | reference | ratio | reference tool | note |',
  '|---|---|---|---|---|---|', row].join('\n'));
writeFileSync(`${dir}analyze.json`, JSON.stringify({ seconds: times, maxRssMiB: rss, order: [report.fit.p, report.fit.q] }));
