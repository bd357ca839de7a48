// A training sweep's points grouped into settings (a point's values without its seed), and
// each setting's curves over its seeds: the mean and the range (lowest to highest seed),
// so that a difference between settings can be told from one run's luck.

const isSeed = (key) => /(^|\.)seed$/.test(key);

// points: [{point, values: {"dotted.key": value}}] -> [{label, values, points: [k...]}],
// in the order of their first point.
export function settingsOf(points) {
  const settings = [];
  for (const p of points) {
    const values = Object.fromEntries(Object.entries(p.values).filter(([k]) => !isSeed(k)));
    const key = JSON.stringify(values);
    let s = settings.find((x) => x.key === key);
    if (!s) settings.push((s = { key, label: `S${settings.length + 1}`, values, points: [] }));
    s.points.push(p.point);
  }
  return settings;
}

// A short text for a setting's values: scalars as key=value, objects by their changed leaves.
export function describeValues(values) {
  const leaves = [];
  const walk = (prefix, v) => {
    if (v !== null && typeof v === 'object' && !Array.isArray(v))
      for (const [k, w] of Object.entries(v)) walk(prefix ? `${prefix}.${k}` : k, w);
    else leaves.push(`${prefix}=${JSON.stringify(v)}`);
  };
  walk('', values);
  return leaves.join(', ') || '(the base)';
}

// The moving mean of the last `window` values (fewer at the start).
export function movingMean(y, window) {
  const out = [];
  let sum = 0;
  y.forEach((v, i) => {
    sum += v;
    if (i >= window) sum -= y[i - window];
    out.push(sum / Math.min(i + 1, window));
  });
  return out;
}

// curves: one {x: [...], y: [...]} per seed -> {x, y: mean, lo, hi} at the x values every
// seed has.
export function meanAndRange(curves) {
  if (!curves.length) return { x: [], y: [], lo: [], hi: [] };
  const maps = curves.map((c) => new Map(c.x.map((x, i) => [x, c.y[i]])));
  const x = curves[0].x.filter((v) => maps.every((m) => m.has(v)));
  const at = (v) => maps.map((m) => m.get(v));
  return {
    x,
    y: x.map((v) => at(v).reduce((a, b) => a + b, 0) / maps.length),
    lo: x.map((v) => Math.min(...at(v))),
    hi: x.map((v) => Math.max(...at(v))),
  };
}
