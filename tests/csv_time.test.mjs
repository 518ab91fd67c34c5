// The CSV reader's time unit as the JS API gives it (the review of silent misreads): where it
// came from (timeUnitSource), the mean step as written when it was assumed or is unknown
// (timeStepWritten), and the file's name as a cue (fileName, parseCsv and CsvParser).
// Needs www/pkg/ (make build). Run: node --test tests/csv_time.test.mjs
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { initSync, parseCsv, CsvParser } from '../www/pkg/gyrokit.js';

initSync({ module: readFileSync(new URL('../www/pkg/gyrokit_bg.wasm', import.meta.url)) });
const bytes = (text) => new TextEncoder().encode(text);
const rows = (n, row) => Array.from({ length: n }, (_, i) => row(i)).join('\n') + '\n';

test('integer ms stamps under a bare `t`: the unit is said to be assumed, with the step as written', () => {
  const text = `t,gyro_x [deg/s],acc_z [m/s^2]\n${rows(200_000, (i) => `${i},0.1,9.8`)}`;
  const t = parseCsv(bytes(text));
  assert.equal(t.timeUnit, 's');
  assert.equal(t.timeUnitSource, 'assumed');
  assert.equal(t.timeStepWritten, 1);
  const named = parseCsv(bytes('time [ms],g\n0,1\n1,2\n2,3\n'));
  assert.equal(named.timeUnitSource, 'name');
  assert.equal(named.timeStepWritten, undefined);
});

test('an unknown unit, and µs since boot that are no date since 1970: no unit, no rate', () => {
  const unknown = parseCsv(bytes('time [fortnights],g\n0,1\n2,2\n4,3\n'));
  assert.equal(unknown.timeUnitSource, 'unknown');
  assert.equal(unknown.timeUnit, undefined);
  assert.equal(unknown.sampleRate, undefined);
  assert.equal(unknown.timeStepWritten, 2);
  const boot = parseCsv(bytes(`timestamp,gyro_x\n${rows(100, (i) => `${100000000000 + 500 * i},0.1`)}`));
  assert.equal(boot.timeUnitSource, 'unknown');
  assert.equal(boot.sampleRate, undefined);
  const minutes = parseCsv(bytes(`time [min],gyro_x [rad/s]\n${rows(100, (i) => (i * 0.0025).toFixed(4) + ',0.1')}`));
  assert.equal(minutes.timeUnit, 'min');
  assert.ok(Math.abs(minutes.sampleRate - 1 / 0.15) < 1e-9, String(minutes.sampleRate));
});

test('fileName reaches the reader in parseCsv and CsvParser: bare z, y, x in Gyroscope.csv are gyro axes', () => {
  const text = 'time,seconds_elapsed,z,y,x\n1698312345123456789,0.0,0.001,-0.002,0.003\n1698312345133456789,0.01,0.001,-0.002,0.003\n';
  assert.deepEqual(parseCsv(bytes(text), { fileName: 'Gyroscope.csv' }).roles.slice(2), ['gyro', 'gyro', 'gyro']);
  const parser = new CsvParser({ fileName: 'Gyroscope.csv' });
  parser.push(bytes(text));
  const t = parser.finish();
  assert.deepEqual(t.roles.slice(2), ['gyro', 'gyro', 'gyro']);
  assert.equal(t.timeUnitSource, 'magnitude');
});

test('a ROS `rostopic echo -p` CSV: %time in ns, the frame_id text column left out, named', () => {
  const header = '%time,field.header.seq,field.header.stamp,field.header.frame_id,field.angular_velocity.x';
  const text = `${header}\n${rows(50, (i) => `${1700000000000000000n + 5000000n * BigInt(i)},${i},${1700000000000000000n + 5000000n * BigInt(i)},imu4,0.01`)}`;
  const parser = new CsvParser({});
  parser.push(bytes(text));
  const t = parser.finish();
  assert.deepEqual(t.columns, ['%time', 'field.header.seq', 'field.header.stamp', 'field.angular_velocity.x']);
  assert.equal(t.data.length, 4);
  assert.equal(t.data[3][0], 0.01);
  assert.equal(t.sampleRate, 200);
  assert.equal(t.timeUnitSource, 'name');
  assert.ok(t.warnings.some((w) => w.includes('`field.header.frame_id` (`imu4`)')), t.warnings.join('\n'));
});
