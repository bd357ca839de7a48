// The tables of experiments/tools/seed-spread: per network and map, over the seeds, each of
// the six cells' mean and standard deviation and on how many seeds it is below the paper's
// D-DQL row of Table 4; the score (the sum of the six cells over the paper's: 6 is the paper's
// level); and on how many seeds all six cells are below, on each map and on both at once.
// Usage: node seed-spread.mjs EVALUATION_JSON...  (builtin-SEED.json, reference-SEED.json)
import { readFileSync } from 'node:fs';
import { basename } from 'node:path';
import { D_DQL as PAPER, combinationOf } from './table4.mjs';

// runs: network -> map -> seed -> the six cells [c1 rmse, c1 peaks, c2 rmse, ...]
const runs = new Map();
const maps = [];
for (const file of process.argv.slice(2)) {
  const m = basename(file).match(/^(.+)-(\d+)\.json$/);
  if (!m) throw new Error(`${file}: expected MAP-SEED.json`);
  const [, map, seed] = m;
  if (!maps.includes(map)) maps.push(map);
  for (const r of JSON.parse(readFileSync(file, 'utf8')).results) {
    const k = combinationOf(r.sds);
    if (k < 0) continue;
    if (!runs.has(r.planner)) runs.set(r.planner, new Map());
    const byMap = runs.get(r.planner);
    if (!byMap.has(map)) byMap.set(map, new Map());
    const cells = byMap.get(map).get(seed) ?? new Array(6).fill(NaN);
    cells[2 * k] = r.metrics.rmse_100.mean;
    cells[2 * k + 1] = r.metrics.wrmse_peaks_100.mean;
    byMap.get(map).set(seed, cells);
  }
}
const paperCell = (i) => PAPER[Math.floor(i / 2)][i % 2];
const complete = (cells) => cells.every(Number.isFinite);
const below = (cells) => cells.filter((v, i) => v < paperCell(i)).length;
const score = (cells) => cells.reduce((s, v, i) => s + v / paperCell(i), 0);
const mean = (xs) => xs.reduce((a, b) => a + b, 0) / xs.length;
const sd = (xs) => Math.sqrt(xs.reduce((a, x) => a + (x - mean(xs)) ** 2, 0) / Math.max(1, xs.length - 1));
const NAMES = [
  'comb. 1 RMSE',
  'comb. 1 peaks',
  'comb. 2 RMSE',
  'comb. 2 peaks',
  'comb. 3 RMSE',
  'comb. 3 peaks',
];

for (const map of maps) {
  console.log(`\n### ${map}: mean (SD) over seeds, and on how many seeds the cell is below the paper\n`);
  console.log(
    `| network | seeds | all six below | score | ${NAMES.map((n, i) => `${n} (paper ${paperCell(i)})`).join(' | ')} |`,
  );
  console.log(`|---|---:|---:|---|${NAMES.map(() => '---').join('|')}|`);
  for (const [network, byMap] of runs) {
    const seeds = [...(byMap.get(map) ?? new Map()).values()].filter(complete);
    if (seeds.length === 0) continue;
    const scores = seeds.map(score);
    const cells = NAMES.map((_, i) => {
      const xs = seeds.map((c) => c[i]);
      return `${mean(xs).toFixed(4)} (${sd(xs).toFixed(4)}), ${xs.filter((x) => x < paperCell(i)).length}`;
    });
    console.log(
      `| ${network} | ${seeds.length} | ${seeds.filter((c) => below(c) === 6).length} | ` +
        `${mean(scores).toFixed(2)} (${sd(scores).toFixed(2)}) | ${cells.join(' | ')} |`,
    );
  }
}

console.log('\n### Seed by seed: cells below the paper on each map (of 6), and the score\n');
console.log(`| network | seed | ${maps.join(' | ')} | all six on every map |`);
console.log(`|---|---:|${maps.map(() => '---').join('|')}|---|`);
for (const [network, byMap] of runs) {
  const seeds = [...new Set(maps.flatMap((m) => [...(byMap.get(m) ?? new Map()).keys()]))];
  seeds.sort((a, b) => Number(a) - Number(b));
  let every = 0;
  for (const seed of seeds) {
    const perMap = maps.map((m) => byMap.get(m)?.get(seed));
    const all = perMap.every((c) => c && complete(c) && below(c) === 6);
    if (all) every += 1;
    const shown = perMap.map((c) => (c && complete(c) ? `${below(c)}, ${score(c).toFixed(2)}` : ''));
    console.log(`| ${network} | ${seed} | ${shown.join(' | ')} | ${all ? 'yes' : 'no'} |`);
  }
  console.log(`| ${network} | all | ${maps.map(() => '').join(' | ')} | ${every} of ${seeds.length} |`);
}
