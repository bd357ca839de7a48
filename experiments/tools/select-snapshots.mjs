// The table of experiments/tools/select-snapshots: per network, its score on Ypacarai at
// each seed — the sum over combinations 1-3 of RMSE_100 / paper + weighted peak RMSE_100 /
// paper, the paper's D-DQL row of Table 4, so 6 is the paper's level and lower is better —
// the mean over seeds, the mean RMSE_100 / weighted peak RMSE_100 of each combination over
// seeds, the pond's combination-1 RMSE_100, and how many of the six cells are at or above the
// paper's on each seed; best mean score first. The selection rule (README, "The bundled
// policies"): of the networks with 0 cells above the paper on every seed, the lowest mean score.
// Usage: node select-snapshots.mjs EVALUATION_JSON...  (ypacarai-SEED.json, pond-K-SEED.json)
import { readFileSync } from 'node:fs';
import { basename } from 'node:path';
import { D_DQL as PAPER, combinationOf } from './table4.mjs';

const rows = new Map(); // planner -> {scores: [], cells: [[[rmse...], [peaks...]] x 3], pond: [], above: []}
const row = (planner) => {
  if (!rows.has(planner))
    rows.set(planner, { scores: [], cells: PAPER.map(() => [[], []]), pond: [], above: [] });
  return rows.get(planner);
};
for (const file of process.argv.slice(2)) {
  const evaluation = JSON.parse(readFileSync(file, 'utf8'));
  const isPond = !basename(file).startsWith('ypacarai-');
  const score = new Map();
  const above = new Map();
  for (const r of evaluation.results) {
    const k = combinationOf(r.sds);
    if (k < 0) continue;
    const rmse = r.metrics.rmse_100.mean,
      peaks = r.metrics.wrmse_peaks_100.mean;
    const entry = row(r.planner);
    if (isPond) {
      if (k === 0) entry.pond.push(rmse);
      continue;
    }
    entry.cells[k][0].push(rmse);
    entry.cells[k][1].push(peaks);
    score.set(r.planner, (score.get(r.planner) ?? 0) + rmse / PAPER[k][0] + peaks / PAPER[k][1]);
    above.set(r.planner, (above.get(r.planner) ?? 0) + (rmse >= PAPER[k][0]) + (peaks >= PAPER[k][1]));
  }
  for (const [planner, s] of score) row(planner).scores.push(s);
  for (const [planner, n] of above) row(planner).above.push(n);
}
const mean = (xs) => xs.reduce((a, b) => a + b, 0) / xs.length;
const f4 = (x) => (Number.isFinite(x) ? x.toFixed(4) : '');
const sorted = [...rows.entries()].sort((a, b) => mean(a[1].scores) - mean(b[1].scores));
console.log(
  '| network | score per seed | mean score | comb. 1 | comb. 2 | comb. 3 | pond comb. 1 RMSE | cells above the paper, per seed |',
);
console.log('|---|---|---:|---|---|---|---:|---|');
for (const [planner, r] of sorted) {
  const cells = r.cells.map(([rm, pk]) => `${f4(mean(rm))} / ${f4(mean(pk))}`);
  console.log(
    `| ${planner} | ${r.scores.map((s) => s.toFixed(2)).join(', ')} | ${mean(r.scores).toFixed(2)} | ` +
      `${cells.join(' | ')} | ${f4(mean(r.pond))} | ${r.above.join(', ')} |`,
  );
}
