// experiments/tools/select-snapshots.mjs on hand-made evaluations: the score (the six
// Ypacarai cells over the paper's D-DQL row, summed), the order, and the count of cells at
// or above the paper on each seed, which the selection rule reads.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdtempSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, dirname } from 'node:path';
import { fileURLToPath } from 'node:url';

const script = join(dirname(fileURLToPath(import.meta.url)), '../select-snapshots.mjs');
const PAPER = [
  [0.0267, 0.0623],
  [0.0808, 0.4396],
  [0.0338, 0.0766],
];
const SDS = [
  [0.007, 0.02, 0.056, 0.091],
  [0.213, 0.381, 0.13, 0.197],
  [0.007, 0.02, 0.213, 0.13],
];
const result = (planner, k, rmse, peaks) => ({
  planner,
  sds: SDS[k],
  metrics: { rmse_100: { mean: rmse }, wrmse_peaks_100: { mean: peaks } },
});

test('scores, orders and counts the cells above the paper per seed', () => {
  const dir = mkdtempSync(join(tmpdir(), 'select-'));
  const ypacarai = (bFirstRmse) => ({
    results: [0, 1, 2].flatMap((k) => [
      // a: every cell at 0.9x the paper's, on both seeds: score 5.4, none above
      result('ddqn:a', k, 0.9 * PAPER[k][0], 0.9 * PAPER[k][1]),
      // b: half the paper's, but combination 1's RMSE given per seed
      result('ddqn:b', k, k === 0 ? bFirstRmse : 0.5 * PAPER[k][0], 0.5 * PAPER[k][1]),
    ]),
  });
  const pond = {
    results: [result('ddqn:a', 0, 0.02, 0.1), result('ddqn:b', 0, 0.03, 0.1), result('ddqn:b', 1, 9, 9)],
  };
  const files = [
    ['ypacarai-1.json', ypacarai(0.0267)], // b exactly at the paper: counts as above
    ['pond-7-1.json', pond],
    ['ypacarai-2.json', ypacarai(0.5 * 0.0267)],
  ].map(([name, body]) => {
    writeFileSync(join(dir, name), JSON.stringify(body));
    return join(dir, name);
  });
  const lines = execFileSync(process.execPath, [script, ...files], { encoding: 'utf8' })
    .trim()
    .split('\n');
  assert.equal(lines.length, 4);
  const cells = (line) =>
    line
      .split('|')
      .slice(1, -1)
      .map((c) => c.trim());
  const [b, a] = [cells(lines[2]), cells(lines[3])];
  // b: 1 + 5 x 0.5 = 3.5 on seed 1, 6 x 0.5 = 3.0 on seed 2
  assert.deepEqual(b.slice(0, 3), ['ddqn:b', '3.50, 3.00', '3.25']);
  assert.equal(b[3], '0.0200 / 0.0312'); // combination 1: RMSE (0.0267 + 0.01335) / 2, peaks 0.03115
  assert.equal(b[6], '0.0300'); // the pond's combination 1 only
  assert.equal(b[7], '1, 0');
  assert.deepEqual([a[0], a[1], a[2], a[7]], ['ddqn:a', '5.40, 5.40', '5.40', '0, 0']);
  assert.equal(a[4], '0.0727 / 0.3956');
});
