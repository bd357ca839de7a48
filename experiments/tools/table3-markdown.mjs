// Table 3 as markdown from experiments/tools/table3's evaluation: per combination,
// each setting's points (its seeds) with RMSE_100 and weighted peak RMSE_100 (mean ± 95% CI
// over the 100 episodes), the mean over seeds, the paper's values, and each point's training
// time; then whether the paper's conclusion holds (O_K, R2, C3 = 100 lowest in weighted peak
// RMSE for every combination, on the mean over seeds).
// Usage: node table3-markdown.mjs SWEEP_DIR EVALUATION_JSON
import { readFileSync } from 'node:fs';
import { COMBINATIONS } from './table4.mjs';

const [sweepDir, ...evaluations] = process.argv.slice(2);
const sweep = JSON.parse(readFileSync(`${sweepDir}/sweep.json`, 'utf8'));
const results = evaluations.flatMap((f) => JSON.parse(readFileSync(f, 'utf8')).results);

// The paper's Table 3: [MSE_100 mean, CI, MSE^peaks_100 mean, CI] per combination and setting.
const PAPER = {
  'O_sigma C2=0': [
    [0.0389, 0.0034, 0.2191, 0.0389],
    [0.091, 0.004, 0.5529, 0.0384],
    [0.0411, 0.0034, 0.2396, 0.0404],
  ],
  'O_sigma C2=5': [
    [0.0359, 0.0024, 0.2246, 0.0374],
    [0.0957, 0.0042, 0.5667, 0.0423],
    [0.042, 0.0032, 0.2455, 0.043],
  ],
  'O_K C3=25': [
    [0.0316, 0.0025, 0.1631, 0.0345],
    [0.0863, 0.0038, 0.4853, 0.0389],
    [0.0372, 0.0026, 0.1574, 0.0343],
  ],
  'O_K C3=50': [
    [0.0263, 0.0015, 0.0896, 0.0158],
    [0.0828, 0.0039, 0.4592, 0.0374],
    [0.033, 0.0025, 0.1045, 0.0262],
  ],
  'O_K C3=100': [
    [0.0267, 0.0023, 0.0623, 0.0109],
    [0.0808, 0.0034, 0.4396, 0.0351],
    [0.0338, 0.0024, 0.0766, 0.0196],
  ],
};

const settingOf = (config) => {
  const e = config.environment;
  return e.observation.channel === 'uncertainty' ? `O_sigma C2=${e.reward.c2}` : `O_K C3=${e.reward.c3}`;
};
const seconds = (dir) => {
  // the last log line's wall time, in seconds
  const lines = readFileSync(`${sweepDir}/${dir}/log.csv`, 'utf8').trim().split('\n');
  return Number(lines[lines.length - 1].split(',').pop());
};
const settings = new Map();
for (const p of sweep.points) {
  const name = settingOf(p.config);
  if (!settings.has(name)) settings.set(name, []);
  settings
    .get(name)
    .push({ planner: `ddqn:${p.dir}`, seed: p.config.environment.seed, seconds: seconds(p.dir) });
}
const same = (a, b) => a.length === b.length && a.every((v, i) => Math.abs(v - b[i]) < 1e-9);
const find = (planner, sds) => results.find((r) => r.planner === planner && same(r.sds, sds));
const f = (v, d = 4) => v.toFixed(d);

const lines = [];
const lowest = [];
COMBINATIONS.forEach((sds, c) => {
  lines.push(
    `**Combination ${c + 1}** [${sds.join(', ')}]`,
    '',
    '| setting | seed | RMSE 100% | wRMSE peaks 100% | paper RMSE 100% | paper wRMSE peaks 100% | training |',
    '|---|---|---:|---:|---:|---:|---:|',
  );
  const means = [];
  for (const [name, points] of settings) {
    const rows = points.map((p) => ({ ...p, r: find(p.planner, sds) }));
    if (rows.some((x) => !x.r)) throw new Error(`no result for ${name} on combination ${c + 1}`);
    const paper = PAPER[name][c];
    rows.forEach((x, k) => {
      const m = x.r.metrics;
      lines.push(
        `| ${k ? '' : name} | ${x.seed} | ${f(m.rmse_100.mean)} ± ${f(m.rmse_100.ci95)} | ${f(m.wrmse_peaks_100.mean)} ± ${f(m.wrmse_peaks_100.ci95)} | ${k ? '' : `${f(paper[0])} ± ${f(paper[1])}`} | ${k ? '' : `${f(paper[2])} ± ${f(paper[3])}`} | ${Math.round(x.seconds)} s |`,
      );
    });
    const mean = (key) => rows.reduce((a, x) => a + x.r.metrics[key].mean, 0) / rows.length;
    means.push({ name, rmse: mean('rmse_100'), peaks: mean('wrmse_peaks_100') });
    lines.push(`| | mean over seeds | ${f(mean('rmse_100'))} | ${f(mean('wrmse_peaks_100'))} | | | |`);
  }
  for (const h of ['lawnmower', 'random', 'pso']) {
    const r = find(h, sds);
    if (r)
      lines.push(
        `| ${h} | | ${f(r.metrics.rmse_100.mean)} ± ${f(r.metrics.rmse_100.ci95)} | ${f(r.metrics.wrmse_peaks_100.mean)} ± ${f(r.metrics.wrmse_peaks_100.ci95)} | | | |`,
      );
  }
  const best = means.reduce((a, b) => (b.peaks < a.peaks ? b : a));
  lowest.push(best.name);
  lines.push('', `Lowest weighted peak RMSE (mean over seeds): ${best.name}.`, '');
});
const holds = lowest.every((n) => n === 'O_K C3=100');
lines.push(
  `The paper's conclusion (O_K with R2 and C3 = 100 lowest in weighted peak RMSE for all three combinations) ${holds ? 'holds here' : `does not hold here: lowest were ${lowest.join(', ')}`}.`,
);
console.log(lines.join('\n'));
