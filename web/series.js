// Chart data without a browser: tick decimals, series on different x values aligned on one
// axis, and a chart's data as CSV (tested by tests/web/chart.test.mjs under Node).

// The decimals of a tick step, enough to write it exactly: 0.05 steps read 0.00, 0.05,
// 0.10 (never 0.0477), 0.25 steps 0.25, 0.50, 2.5 steps 2.5, 5.0.
export function stepDecimals(step) {
  if (!(step > 0)) return 0;
  for (let d = 0; d < 10; ++d) {
    const scaled = step * 10 ** d;
    if (Math.abs(scaled - Math.round(scaled)) < 1e-6 * Math.max(1, scaled)) return d;
  }
  return 10;
}

// Tick steps of 1, 2 or 5 times a power of ten, from 1e-9 to 1e9: round values on every axis.
export const ROUND_STEPS = Array.from({ length: 19 }, (_, k) => 10 ** (k - 9)).flatMap((p) => [
  p,
  2 * p,
  5 * p,
]);

// Series on different x values, on one x axis: the union of the x values, each series'
// values at them (null where it has none; the line spans the gap).
export function alignSeries(series) {
  const xs = [...new Set(series.flatMap((s) => s.x))].sort((a, b) => a - b);
  const at = new Map(xs.map((x, i) => [x, i]));
  const column = (s, values) => {
    const out = new Array(xs.length).fill(null);
    s.x.forEach((x, k) => {
      const v = values[k];
      out[at.get(x)] = Number.isFinite(v) ? v : null;
    });
    return out;
  };
  return {
    xs,
    ys: series.map((s) => column(s, s.y)),
    lo: series.map((s) => (s.lo ? column(s, s.lo) : null)),
    hi: series.map((s) => (s.hi ? column(s, s.hi) : null)),
  };
}

// The data as CSV: a column for x, one per series (and its band's bounds).
export function seriesCsv(xLabel, series) {
  const { xs, ys, lo, hi } = alignSeries(series);
  const quote = (s) => (/[",\n]/.test(s) ? `"${s.replace(/"/g, '""')}"` : s);
  const names = [xLabel];
  series.forEach((s, i) => {
    names.push(s.label);
    if (lo[i]) names.push(`${s.label} low`, `${s.label} high`);
  });
  const rows = xs.map((x, k) => {
    const cells = [x];
    series.forEach((s, i) => {
      cells.push(ys[i][k] ?? '');
      if (lo[i]) cells.push(lo[i][k] ?? '', hi[i][k] ?? '');
    });
    return cells.join(',');
  });
  return `${[names.map(quote).join(','), ...rows].join('\n')}\n`;
}
