// The charts' tick values, by hand: round steps (1, 2 or 5 times a power of ten), the axis
// widened to whole steps, labels with the step's decimals. Run by ctest (make test):
//   node --test tests/web/chart.test.mjs
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { niceTicks } from '../../web/chart.js';
import { alignSeries, seriesCsv, stepDecimals, ROUND_STEPS } from '../../web/series.js';

test('tick values are round and cover the data', () => {
  const t = niceTicks(0.0115, 0.1873); // an RMSE curve: raw step 0.044 -> 0.05
  assert.deepEqual(t.values, [0, 0.05, 0.1, 0.15, 0.2]);
  assert.deepEqual(t.values.map(t.label), ['0.00', '0.05', '0.10', '0.15', '0.20']);
  const r2 = niceTicks(-0.0115, 0.9589); // R²: raw step 0.243 -> 0.5
  assert.deepEqual(r2.values, [-0.5, 0, 0.5, 1]);
  assert.deepEqual(niceTicks(86.1, 873).values, [0, 200, 400, 600, 800, 1000]);
  assert.deepEqual(niceTicks(3, 3).values.map(niceTicks(3, 3).label), ['2.5', '3.0', '3.5']);
  for (const [lo, hi] of [
    [0.0802, 0.98],
    [-3.2, 7.9],
    [1e-4, 3e-4],
  ]) {
    const u = niceTicks(lo, hi);
    assert.ok(u.lo <= lo && u.hi >= hi, `[${u.lo}, ${u.hi}] covers [${lo}, ${hi}]`);
    assert.ok(u.values.length >= 3 && u.values.length <= 9, `${u.values}`);
  }
});

test('series on different x values align on one axis, and their CSV keeps every value', () => {
  const a = { label: 'run a', x: [0, 10, 20], y: [1, 2, 3] };
  const b = { label: 'run "b"', x: [10, 30], y: [5, NaN], lo: [4, 4], hi: [6, 6] };
  const { xs, ys, lo, hi } = alignSeries([a, b]);
  assert.deepEqual(xs, [0, 10, 20, 30]);
  assert.deepEqual(ys, [
    [1, 2, 3, null],
    [null, 5, null, null],
  ]); // NaN is no value
  assert.equal(lo[0], null);
  assert.deepEqual(
    [lo[1], hi[1]],
    [
      [null, 4, null, 4],
      [null, 6, null, 6],
    ],
  );
  assert.equal(
    seriesCsv('episode', [a, b]),
    'episode,run a,"run ""b""","run ""b"" low","run ""b"" high"\n0,1,,,\n10,2,5,4,6\n20,3,,,\n30,,,4,6\n',
  );
});

test('axis labels carry the decimals of their tick step', () => {
  assert.equal(stepDecimals(0.05), 2);
  assert.equal(stepDecimals(0.1), 1);
  assert.equal(stepDecimals(0.002), 3);
  assert.equal(stepDecimals(5), 0);
  assert.equal(stepDecimals(200), 0);
  assert.equal(stepDecimals(0), 0);
  assert.equal(stepDecimals(0.25), 2); // never 0.3 for 0.25
  assert.equal(stepDecimals(2.5), 1);
  assert.equal(stepDecimals(0.0002), 4);
});

test('tick steps are 1, 2 or 5 times a power of ten, increasing', () => {
  const at = ROUND_STEPS.findIndex((v) => Math.abs(v - 0.1) < 1e-12);
  assert.deepEqual(
    ROUND_STEPS.slice(at, at + 4).map((v) => Number(v.toPrecision(6))),
    [0.1, 0.2, 0.5, 1],
  );
  for (const v of ROUND_STEPS) {
    const mantissa = v / 10 ** Math.floor(Math.log10(v) + 1e-9);
    assert.ok(
      [1, 2, 5].some((m) => Math.abs(mantissa - m) < 1e-9),
      `${v}`,
    );
  }
  for (let i = 1; i < ROUND_STEPS.length; ++i) assert.ok(ROUND_STEPS[i] > ROUND_STEPS[i - 1]);
});
