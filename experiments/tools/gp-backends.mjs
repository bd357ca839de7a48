// The GP backends' cost against their accuracy (docs/performance.md, "The sparse backend"):
// one 4-boat lawn-mower mission of the same 25 km (budget = 25 km / cell size) on the
// Ypacarai outline rasterized at 250, 125, 62.5 and 31.25 m, by the exact GP and by the
// sparse one with 100, 400 and 1 600 inducing points, each on one core (taskset -c 0).
// Per run: wall time a step (less a 2-step run's, the start), peak memory (the process's maximum RSS), the final map's RMSE
// to the exact GP's final map and to the ground truth, and the largest std difference.
// Usage: node experiments/tools/gp-backends.mjs [BUILD_DIR] [OUT_DIR] [--episodes N]
//        [--sizes 250,125,62.5,31.25] [--backends exact,sparse-100,sparse-400,sparse-1600]
// Writes OUT_DIR/<size>-<backend>-<episode>.json (lakewatch mission --json) and prints the
// markdown table (also OUT_DIR/table.md).
import { spawnSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';

const argv = process.argv.slice(2);
const flag = (name, fallback) => {
  const k = argv.indexOf(`--${name}`);
  return k >= 0 ? argv[k + 1] : fallback;
};
const positional = argv.filter((a, k) => !a.startsWith('--') && !(k > 0 && argv[k - 1].startsWith('--')));
const build = positional[0] ?? 'build';
const out = positional[1] ?? 'gp-backends-out';
const episodes = Number(flag('episodes', '3'));
const sizes = flag('sizes', '250,125,62.5,31.25').split(',').map(Number);
const chosen = flag('backends', 'exact,sparse-100,sparse-400,sparse-1600').split(',');
const backends = chosen.map((name) => {
  const m = /^sparse-(\d+)$/.exec(name);
  if (name !== 'exact' && !m) throw new Error(`--backends: ${name} is neither exact nor sparse-M`);
  return { name, gp: m ? { backend: 'sparse', inducing_points: Number(m[1]) } : { backend: 'exact' } };
});
fs.mkdirSync(out, { recursive: true });

// The outline without its own grid's properties, so --cell-size rasterizes it.
const root = path.resolve(path.dirname(new URL(import.meta.url).pathname), '../..');
const outline = JSON.parse(fs.readFileSync(path.join(root, 'maps/ypacarai.geojson'), 'utf8'));
for (const f of outline.features) f.properties = { name: 'ypacarai-fine' };
const outlineFile = path.join(out, 'ypacarai-outline.geojson');
fs.writeFileSync(outlineFile, JSON.stringify(outline));

function run(size, backend, episode, budget = Math.round(25000 / size)) {
  const file = path.join(out, `${size}-${backend.name}-${episode}-${budget}.json`);
  const config = path.join(out, `${size}-${backend.name}-${budget}.config.json`);
  fs.writeFileSync(config, JSON.stringify({ fleet: { budget, deployment: 'random' }, gp: backend.gp }));
  const args = ['-f', '%e %M', 'taskset', '-c', '0', path.join(build, 'lakewatch'), 'mission'];
  args.push('--map-file', outlineFile, '--cell-size', String(size), '--planner', 'lawnmower');
  args.push('--config', config, '--episode', String(episode), '--quiet', '--json', file);
  const r = spawnSync('/usr/bin/time', args, { encoding: 'utf8' });
  if (r.status !== 0) throw new Error(`${size} m ${backend.name}: ${r.stderr}`);
  const [seconds, maxKb] = r.stderr.trim().split('\n').pop().split(' ').map(Number);
  const episodeJson = JSON.parse(fs.readFileSync(file, 'utf8'));
  return { seconds, mb: maxKb / 1024, episode: episodeJson };
}

function compare(a, b, water) {
  let se = 0,
    worstStd = 0;
  for (const i of water) {
    se += (a.final.mean[i] - b.final.mean[i]) ** 2;
    worstStd = Math.max(worstStd, Math.abs(a.final.std[i] - b.final.std[i]));
  }
  return { rmse: Math.sqrt(se / water.length), worstStd };
}

const truthRmse = (e) => e.steps[e.steps.length - 1].metrics.rmse;

const rows = [];
for (const size of sizes) {
  const runs = {};
  const startup = {};
  for (const backend of backends) {
    // A 2-step mission: the start (libraries, the outline rasterized) and the first fit,
    // taken off each run's wall time so that a step's time is the steps' own.
    startup[backend.name] = run(size, backend, 0, 2);
    runs[backend.name] = [];
    for (let e = 0; e < episodes; ++e) {
      const r = run(size, backend, e);
      runs[backend.name].push(r);
      console.error(
        `gp-backends: ${size} m ${backend.name} episode ${e}: ${r.seconds} s, ${r.mb.toFixed(0)} MB`,
      );
    }
  }
  const { grid, cols } = runs.exact[0].episode.map; // 1: water
  const water = grid.flatMap((row, r) => row.flatMap((v, c) => (v === 1 ? [r * cols + c] : [])));
  for (const backend of backends) {
    const rs = runs[backend.name];
    const base = startup[backend.name];
    const baseSteps = base.episode.steps.length - 1;
    const steps = rs.map((r) => r.episode.steps.length - 1 - baseSteps);
    const mean = (xs) => xs.reduce((s, x) => s + x, 0) / xs.length;
    const vsExact = rs.map((r, e) => compare(r.episode, runs.exact[e].episode, water));
    rows.push({
      size,
      cells: water.length,
      backend: backend.name,
      msPerStep: mean(rs.map((r, e) => (1000 * (r.seconds - base.seconds)) / steps[e])),
      mb: Math.max(...rs.map((r) => r.mb)),
      rmseToExact: mean(vsExact.map((v) => v.rmse)),
      worstStd: Math.max(...vsExact.map((v) => v.worstStd)),
      rmseToTruth: mean(rs.map((r) => truthRmse(r.episode))),
    });
  }
}
const lines = [
  `| cell | water cells | backend | ms a step | peak MB | RMSE to the exact map | largest std gap | RMSE to the truth |`,
  '|---|---:|---|---:|---:|---:|---:|---:|',
  ...rows.map(
    (r) =>
      `| ${r.size} m | ${r.cells} | ${r.backend} | ${r.msPerStep.toFixed(1)} | ${r.mb.toFixed(0)} | ` +
      `${r.backend === 'exact' ? '—' : r.rmseToExact.toExponential(1)} | ` +
      `${r.backend === 'exact' ? '—' : r.worstStd.toExponential(1)} | ${r.rmseToTruth.toFixed(4)} |`,
  ),
];
fs.writeFileSync(path.join(out, 'table.md'), lines.join('\n') + '\n');
console.log(lines.join('\n'));
