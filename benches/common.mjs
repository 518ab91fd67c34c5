// What the node benchmarks share: gyrokit's node build, the Python reference runner, the output
// directory, the paper's model, the seeded inputs and median timing.
import { execFileSync } from 'node:child_process';
import { mkdirSync } from 'node:fs';
import { createRequire } from 'node:module';
import { fileURLToPath } from 'node:url';

const require = createRequire(import.meta.url);
export const gyrokit = require(fileURLToPath(new URL('../target/pkg-node/gyrokit.js', import.meta.url)));
/** The Python of the reference tools: the first argument of every script. */
export const python = process.argv[2] ?? 'python3';
/** target/bench/, created. */
export const dir = fileURLToPath(new URL('../target/bench/', import.meta.url));
mkdirSync(dir, { recursive: true });
const reference = fileURLToPath(new URL('./reference.py', import.meta.url));

/** The paper's eq. (4) in READING.md's sign convention. */
export const paper = { ar: [-0.5671, -0.2613, -0.0697], ma: [-0.9963], sigma2: 5.812 };

/** The paper's ARMA(3,1) plus white noise of variance `r` (a second seeded series): the Kalman input. */
export function measuredArma(n, seed, r) {
  const x = gyrokit.simulateArma(paper, n, seed);
  const v = gyrokit.simulateArma({ ar: [], ma: [], sigma2: r }, n, seed + 1);
  return x.map((value, i) => value + v[i]);
}

/** A gyro rate record at 100 Hz: angle random walk, bias instability, rate random walk. */
export const gyroRecord = { rate: 100, angleRandomWalk: 0.05, biasInstability: 0.01, rateRandomWalk: 1e-4 };

/** A rate record of `n` samples whose first difference is the paper's ARMA(3,1): analyze's input. */
export function paperRecord(n, seed) {
  const d = gyrokit.simulateArma(paper, n - 1, seed);
  const x = new Float64Array(n);
  x[0] = 1000;
  for (let i = 1; i < n; i++) x[i] = x[i - 1] + d[i - 1];
  return x;
}

export const median = (xs) => [...xs].sort((a, b) => a - b)[Math.floor(xs.length / 2)];

/** `f` run `rounds` times: the median time in seconds and the last result. */
export function time(f, rounds) {
  const times = [];
  let result;
  for (let i = 0; i < rounds; i++) {
    const t = process.hrtime.bigint();
    result = f();
    times.push(Number(process.hrtime.bigint() - t) / 1e9);
  }
  return { seconds: median(times), result };
}

/** One run of `benches/reference.py TASK ARGS…`, its JSON answer. */
export const referenceRun = (...args) =>
  JSON.parse(execFileSync(python, [reference, ...args], { encoding: 'utf8' }));
