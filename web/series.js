// Chart data without a browser: tick decimals, series on different x values aligned on one
// axis, and a chart's data as CSV (tested by tests/web/chart.test.mjs under Node).

// The decimals of a tick step: 0.05 steps read 0.00, 0.05, 0.10 (never 0.0477).
export function stepDecimals(step) {
  if (!(step > 0)) return 0;
  return Math.max(0, -Math.floor(Math.log10(step) + 1e-9));
}

// Series on different x values, on one x axis: the union of the x values, each series'
// values at them (null where it has none; the line spans the gap).
export function alignSeries(series) {
  const xs = [...new Set(series.flatMap((s) => s.x))].sort((a, b) => a - b);
  const at = new Map(xs.map((x, i) => [x, i]));
  const column = (s, values) => {
    const out = new Array(xs.length).fill(null);
    s.x.forEach((x, k) => { const v = values[k]; out[at.get(x)] = Number.isFinite(v) ? v : null; });
    return out;
  };
  return { xs, ys: series.map((s) => column(s, s.y)), lo: series.map((s) => (s.lo ? column(s, s.lo) : null)), hi: series.map((s) => (s.hi ? column(s, s.hi) : null)) };
}

// The data as CSV: a column for x, one per series (and its band's bounds).
export function seriesCsv(xLabel, series) {
  const { xs, ys, lo, hi } = alignSeries(series);
  const quote = (s) => (/[",\n]/.test(s) ? `"${s.replace(/"/g, '""')}"` : s);
  const names = [xLabel];
  series.forEach((s, i) => { names.push(s.label); if (lo[i]) names.push(`${s.label} low`, `${s.label} high`); });
  const rows = xs.map((x, k) => {
    const cells = [x];
    series.forEach((s, i) => { cells.push(ys[i][k] ?? ''); if (lo[i]) cells.push(lo[i][k] ?? '', hi[i][k] ?? ''); });
    return cells.join(',');
  });
  return `${[names.map(quote).join(','), ...rows].join('\n')}\n`;
}

