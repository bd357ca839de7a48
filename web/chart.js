// Small canvas charts for the dashboard, written here (no library): line charts with an
// optional marker at the current x, and box plots (quartiles by linear interpolation,
// whiskers at the furthest values within 1.5 IQR, as the server's figures draw them).

const PALETTE = ['#1f77b4', '#d62728', '#2ca02c', '#ff7f0e', '#9467bd', '#8c564b', '#e377c2'];
export const colour = (i) => PALETTE[i % PALETTE.length];

function frame(canvas, title) {
  const ctx = canvas.getContext('2d');
  const w = canvas.width, h = canvas.height;
  ctx.clearRect(0, 0, w, h);
  ctx.fillStyle = '#fff';
  ctx.fillRect(0, 0, w, h);
  ctx.fillStyle = '#1d2330';
  ctx.font = '12px sans-serif';
  ctx.fillText(title, 8, 14);
  return { ctx, left: 48, right: w - 10, top: 22, bottom: h - 22 };
}

// Round tick values over [lo, hi]: a step of 1, 2 or 5 times a power of ten giving about
// `count` intervals, the axis widened to whole steps, labels with the step's decimals
// (0.05 steps read 0.00, 0.05, 0.10, never 0.0477).
export function niceTicks(lo, hi, count = 4) {
  if (!(hi > lo)) { lo -= 0.5; hi += 0.5; }
  const raw = (hi - lo) / count;
  const power = 10 ** Math.floor(Math.log10(raw));
  const step = [1, 2, 5, 10].map((m) => m * power).find((s) => s >= raw * (1 - 1e-9));
  const first = Math.floor(lo / step + 1e-9) * step, last = Math.ceil(hi / step - 1e-9) * step;
  const decimals = Math.max(0, -Math.floor(Math.log10(step) + 1e-9));
  const values = [];
  for (let v = first; v <= last + step / 2; v += step) values.push(Number(v.toFixed(decimals)));
  return { lo: first, hi: last, values, label: (v) => v.toFixed(decimals) };
}

function ticks(ctx, a, t) {
  ctx.strokeStyle = '#d8dce3';
  ctx.fillStyle = '#667';
  ctx.font = '10px sans-serif';
  for (const v of t.values) {
    const y = a.bottom - (a.bottom - a.top) * (v - t.lo) / (t.hi - t.lo);
    ctx.beginPath(); ctx.moveTo(a.left, y); ctx.lineTo(a.right, y); ctx.stroke();
    ctx.fillText(t.label(v), 2, y + 3);
  }
}

// series: [{label, x: [...], y: [...], lo?, hi?}] (lo and hi: a band drawn under the line);
// marker: an x value to draw a vertical line at.
export function lineChart(canvas, title, series, marker) {
  const a = frame(canvas, title);
  const ctx = a.ctx;
  const xs = series.flatMap((s) => s.x), ys = series.flatMap((s) => [...s.y, ...(s.lo || []), ...(s.hi || [])]).filter(Number.isFinite);
  if (!xs.length || !ys.length) { ctx.fillStyle = '#667'; ctx.fillText('no data yet', a.left, a.top + 20); return; }
  let x0 = Math.min(...xs), x1 = Math.max(...xs), y0 = Math.min(...ys), y1 = Math.max(...ys);
  if (x1 === x0) x1 = x0 + 1;
  const t = niceTicks(y0, y1);
  y0 = t.lo; y1 = t.hi;
  const X = (v) => a.left + (v - x0) / (x1 - x0) * (a.right - a.left);
  const Y = (v) => a.bottom - (v - y0) / (y1 - y0) * (a.bottom - a.top);
  ticks(ctx, a, t);
  ctx.fillStyle = '#667';
  ctx.fillText(String(x0), a.left, a.bottom + 14);
  ctx.fillText(String(x1), a.right - 24, a.bottom + 14);
  series.forEach((s, i) => {
    if (s.lo && s.hi && s.x.length) {
      ctx.fillStyle = colour(i);
      ctx.globalAlpha = 0.18;
      ctx.beginPath();
      s.x.forEach((x, k) => (k ? ctx.lineTo : ctx.moveTo).call(ctx, X(x), Y(s.hi[k])));
      for (let k = s.x.length - 1; k >= 0; --k) ctx.lineTo(X(s.x[k]), Y(s.lo[k]));
      ctx.closePath();
      ctx.fill();
      ctx.globalAlpha = 1;
    }
    ctx.strokeStyle = colour(i);
    ctx.lineWidth = 1.5;
    ctx.beginPath();
    s.x.forEach((x, k) => { if (Number.isFinite(s.y[k])) (k ? ctx.lineTo : ctx.moveTo).call(ctx, X(x), Y(s.y[k])); });
    ctx.stroke();
    ctx.fillStyle = colour(i);
    ctx.fillRect(a.right - 110, a.top + 4 + 14 * i, 10, 8);
    ctx.fillStyle = '#1d2330';
    ctx.fillText(s.label, a.right - 96, a.top + 12 + 14 * i);
  });
  if (marker !== undefined && marker !== null) {
    ctx.strokeStyle = '#1d2330';
    ctx.setLineDash([3, 3]);
    ctx.beginPath(); ctx.moveTo(X(marker), a.top); ctx.lineTo(X(marker), a.bottom); ctx.stroke();
    ctx.setLineDash([]);
  }
  // What hovering reads: the last drawing's series and its x scale.
  canvas.chart = { series, x0, x1, left: a.left, right: a.right };
  if (!canvas.dataset.hover) hoverValues(canvas);
}

// The values at the pointer: the nearest x of the first series and every series' value there,
// in a tip beside the pointer (a chart redrawn live keeps its tip up to date on the next move).
function hoverValues(canvas) {
  canvas.dataset.hover = '1';
  const tip = document.createElement('div');
  tip.className = 'chart-tip';
  tip.hidden = true;
  document.body.append(tip);
  canvas.addEventListener('mousemove', (e) => {
    const c = canvas.chart;
    if (!c || !c.series.length || !c.series[0].x.length) return;
    const box = canvas.getBoundingClientRect();
    const px = (e.clientX - box.left) * (canvas.width / box.width);
    const x = c.x0 + (px - c.left) / (c.right - c.left) * (c.x1 - c.x0);
    const xs = c.series[0].x;
    let k = 0;
    xs.forEach((v, i) => { if (Math.abs(v - x) < Math.abs(xs[k] - x)) k = i; });
    const at = xs[k];
    const parts = c.series.map((s) => {
      const i = s.x.indexOf(at);
      return i < 0 || !Number.isFinite(s.y[i]) ? null : `${s.label} ${Number(s.y[i]).toPrecision(4)}`;
    }).filter(Boolean);
    tip.textContent = [`x ${at}`, ...parts].join(' · ');
    tip.style.left = `${e.pageX + 12}px`;
    tip.style.top = `${e.pageY + 12}px`;
    tip.hidden = false;
  });
  canvas.addEventListener('mouseleave', () => { tip.hidden = true; });
}

export function boxStats(values) {
  const v = [...values].sort((p, q) => p - q);
  const q = (f) => { const i = f * (v.length - 1), lo = Math.floor(i); return v[lo] + (v[Math.min(lo + 1, v.length - 1)] - v[lo]) * (i - lo); };
  const q1 = q(0.25), median = q(0.5), q3 = q(0.75), iqr = q3 - q1;
  const low = v.find((x) => x >= q1 - 1.5 * iqr), high = [...v].reverse().find((x) => x <= q3 + 1.5 * iqr);
  return { q1, median, q3, low, high };
}

// groups: [{label, values: [...]}]
export function boxChart(canvas, title, groups) {
  const a = frame(canvas, title);
  const ctx = a.ctx;
  const all = groups.flatMap((g) => g.values);
  if (!all.length) return;
  const t = niceTicks(Math.min(...all), Math.max(...all));
  const Y = (v) => a.bottom - (v - t.lo) / (t.hi - t.lo) * (a.bottom - a.top);
  ticks(ctx, a, t);
  const slot = (a.right - a.left) / groups.length;
  groups.forEach((g, i) => {
    const s = boxStats(g.values), cx = a.left + slot * (i + 0.5), half = slot * 0.25;
    ctx.fillStyle = colour(i);
    ctx.fillRect(cx - half, Y(s.q3), 2 * half, Y(s.q1) - Y(s.q3));
    ctx.strokeStyle = '#1d2330';
    ctx.beginPath();
    ctx.moveTo(cx - half, Y(s.median)); ctx.lineTo(cx + half, Y(s.median));
    ctx.moveTo(cx, Y(s.q3)); ctx.lineTo(cx, Y(s.high));
    ctx.moveTo(cx, Y(s.q1)); ctx.lineTo(cx, Y(s.low));
    ctx.stroke();
    ctx.fillStyle = '#1d2330';
    ctx.fillText(g.label, cx - half, a.bottom + 14);
  });
}
