// The plot of one fleet step's GP time against cells x samples (docs/performance.md): from
// the JSON of
//   build/bench/lakewatch_bench --benchmark_filter=GpStepAtScale --benchmark_repetitions=3
//     --benchmark_report_aggregates_only=true --benchmark_out=BENCH.json --benchmark_out_format=json
// the medians of each variant (exact incremental, exact full solve, sparse, sparse rebuilt),
// both axes logarithmic, written as an SVG.
// Usage: node experiments/tools/gp-step-plot.mjs BENCH.json OUT.svg
import fs from 'node:fs';

const [input, output] = process.argv.slice(2);
if (!input || !output) {
  console.error('usage: node experiments/tools/gp-step-plot.mjs BENCH.json OUT.svg');
  process.exit(2);
}
const bench = JSON.parse(fs.readFileSync(input, 'utf8'));
const series = {
  incremental: { label: 'exact, hyperparameters held', color: '#1f77b4', points: [] },
  full: { label: 'exact, solved in full', color: '#d62728', points: [] },
  sparse: { label: 'sparse (400 points), held', color: '#2ca02c', points: [] },
  sparse_rebuild: { label: 'sparse, rebuilt', color: '#ff7f0e', points: [] },
};
for (const b of bench.benchmarks) {
  const m = /^BM_GpStepAtScale\/(\w+)\/(\d+)\/(\d+)\/.*_median$/.exec(b.name);
  if (!m || !series[m[1]]) continue;
  const ms = b.real_time * { ns: 1e-6, us: 1e-3, ms: 1, s: 1e3 }[b.time_unit];
  series[m[1]].points.push({ x: b.water_cells * Number(m[3]), y: ms, cells: b.water_cells, n: Number(m[3]) });
}
for (const s of Object.values(series)) s.points.sort((a, b) => a.x - b.x);
const all = Object.values(series).flatMap((s) => s.points);
if (all.length === 0) throw new Error(`${input}: no BM_GpStepAtScale medians`);

const W = 720,
  H = 440,
  left = 70,
  right = 20,
  top = 20,
  bottom = 60;
const lx = (v) => Math.log10(v);
const [x0, x1] = [
  Math.floor(lx(Math.min(...all.map((p) => p.x)))),
  Math.ceil(lx(Math.max(...all.map((p) => p.x)))),
];
const [y0, y1] = [
  Math.floor(lx(Math.min(...all.map((p) => p.y)))),
  Math.ceil(lx(Math.max(...all.map((p) => p.y)))),
];
const px = (v) => left + ((lx(v) - x0) / (x1 - x0)) * (W - left - right);
const py = (v) => H - bottom - ((lx(v) - y0) / (y1 - y0)) * (H - top - bottom);
const parts = [
  `<svg xmlns="http://www.w3.org/2000/svg" width="${W}" height="${H}" viewBox="0 0 ${W} ${H}" font-family="sans-serif" font-size="12">`,
  `<rect width="${W}" height="${H}" fill="white"/>`,
];
for (let e = x0; e <= x1; ++e) {
  const x = px(10 ** e);
  parts.push(`<line x1="${x}" y1="${top}" x2="${x}" y2="${H - bottom}" stroke="#ddd"/>`);
  parts.push(`<text x="${x}" y="${H - bottom + 16}" text-anchor="middle">1e${e}</text>`);
}
for (let e = y0; e <= y1; ++e) {
  const y = py(10 ** e);
  parts.push(`<line x1="${left}" y1="${y}" x2="${W - right}" y2="${y}" stroke="#ddd"/>`);
  parts.push(
    `<text x="${left - 6}" y="${y + 4}" text-anchor="end">${10 ** e >= 1 ? 10 ** e : (10 ** e).toPrecision(1)}</text>`,
  );
}
parts.push(
  `<text x="${(left + W - right) / 2}" y="${H - 20}" text-anchor="middle">water cells × samples</text>`,
);
parts.push(
  `<text transform="translate(18 ${(top + H - bottom) / 2}) rotate(-90)" text-anchor="middle">ms a fleet step (GP work, one core)</text>`,
);
let k = 0;
for (const s of Object.values(series)) {
  if (s.points.length === 0) continue;
  parts.push(
    `<polyline fill="none" stroke="${s.color}" stroke-width="2" points="${s.points.map((p) => `${px(p.x).toFixed(1)},${py(p.y).toFixed(1)}`).join(' ')}"/>`,
  );
  for (const p of s.points)
    parts.push(
      `<circle cx="${px(p.x).toFixed(1)}" cy="${py(p.y).toFixed(1)}" r="3.5" fill="${s.color}"><title>${p.cells} cells, ${p.n} samples: ${p.y.toPrecision(3)} ms</title></circle>`,
    );
  const ly = top + 14 + 18 * k++;
  parts.push(
    `<line x1="${left + 12}" y1="${ly - 4}" x2="${left + 36}" y2="${ly - 4}" stroke="${s.color}" stroke-width="2"/>`,
  );
  parts.push(`<text x="${left + 42}" y="${ly}">${s.label}</text>`);
}
parts.push('</svg>');
fs.writeFileSync(output, parts.join('\n') + '\n');
console.log(`gp-step-plot: ${all.length} medians -> ${output}`);
