// What the node benchmarks share: gyrokit's node build, the Python reference runner, the output
// directory, the paper's model and median timing.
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
