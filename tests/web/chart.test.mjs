// The charts' tick values, by hand: round steps (1, 2 or 5 times a power of ten), the axis
// widened to whole steps, labels with the step's decimals. Run by ctest (make test):
//   node --test tests/web/chart.test.mjs
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { niceTicks } from '../../web/chart.js';

test('tick values are round and cover the data', () => {
  const t = niceTicks(0.0115, 0.1873);  // an RMSE curve: raw step 0.044 -> 0.05
  assert.deepEqual(t.values, [0, 0.05, 0.1, 0.15, 0.2]);
  assert.deepEqual(t.values.map(t.label), ['0.00', '0.05', '0.10', '0.15', '0.20']);
  const r2 = niceTicks(-0.0115, 0.9589);  // R²: raw step 0.243 -> 0.5
  assert.deepEqual(r2.values, [-0.5, 0, 0.5, 1]);
  assert.deepEqual(niceTicks(86.1, 873).values, [0, 200, 400, 600, 800, 1000]);
  assert.deepEqual(niceTicks(3, 3).values.map(niceTicks(3, 3).label), ['2.5', '3.0', '3.5']);
  for (const [lo, hi] of [[0.0802, 0.98], [-3.2, 7.9], [1e-4, 3e-4]]) {
    const u = niceTicks(lo, hi);
    assert.ok(u.lo <= lo && u.hi >= hi, `[${u.lo}, ${u.hi}] covers [${lo}, ${hi}]`);
    assert.ok(u.values.length >= 3 && u.values.length <= 9, `${u.values}`);
  }
});
