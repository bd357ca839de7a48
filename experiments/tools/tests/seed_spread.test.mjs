// experiments/tools/seed-spread.mjs on hand-made evaluations: per cell the mean, the SD over
// seeds and how many seeds are below the paper's D-DQL row (at the paper's value is not below),
// and on how many seeds all six cells are below on every map at once.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdtempSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, dirname } from 'node:path';
import { fileURLToPath } from 'node:url';

const script = join(dirname(fileURLToPath(import.meta.url)), '../seed-spread.mjs');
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
// Every cell at `scale` x the paper's, but combination 1's RMSE given.
const evaluation = (scale, firstRmse) => ({
  results: [0, 1, 2].map((k) => ({
    planner: 'ddqn:a',
    sds: SDS[k],
    metrics: {
      rmse_100: { mean: k === 0 ? firstRmse : scale * PAPER[k][0] },
      wrmse_peaks_100: { mean: scale * PAPER[k][1] },
    },
  })),
});

test('counts the cells below the paper per seed and the seeds where all six are, on every map', () => {
  const dir = mkdtempSync(join(tmpdir(), 'spread-'));
  const files = [
    ['builtin-1.json', evaluation(0.5, 0.02)], // all six below
    ['reference-1.json', evaluation(0.5, 0.026)], // all six below: seed 1 counts
    ['builtin-2.json', evaluation(0.5, 0.0267)], // combination 1's RMSE at the paper: 5 below
    ['reference-2.json', evaluation(0.5, 0.01)],
  ].map(([name, body]) => {
    writeFileSync(join(dir, name), JSON.stringify(body));
    return join(dir, name);
  });
  const lines = execFileSync(process.execPath, [script, ...files], { encoding: 'utf8' }).split('\n');
  const cells = (line) =>
    line
      .split('|')
      .slice(1, -1)
      .map((c) => c.trim());
  const builtin = cells(lines[lines.findIndex((l) => l.startsWith('### builtin')) + 4]);
  assert.deepEqual(builtin.slice(0, 3), ['ddqn:a', '2', '1']);
  // score: 5 x 0.5 + 0.0200 / 0.0267 = 3.249 and 5 x 0.5 + 1 = 3.5; SD of the two 0.18
  assert.equal(builtin[3], '3.37 (0.18)');
  // combination 1's RMSE: mean 0.02335, SD 0.00474, below on 1 of 2 seeds
  assert.equal(builtin[4], '0.0234 (0.0047), 1');
  assert.equal(builtin[7], '0.2198 (0.0000), 2');
  const bySeed = lines
    .slice(lines.findIndex((l) => l.startsWith('### Seed by seed')))
    .filter((l) => l.startsWith('| ddqn:a |'))
    .map(cells);
  assert.deepEqual(
    bySeed.map((c) => [c[1], c[2], c[3], c[4]]),
    [
      ['1', '6, 3.25', '6, 3.47', 'yes'],
      ['2', '5, 3.50', '6, 2.87', 'no'],
      ['all', '', '', '1 of 2'],
    ],
  );
});
