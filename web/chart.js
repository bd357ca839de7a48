// The box plots of the dashboard, drawn here on a canvas (uPlot draws the line charts, in
// plots.js): quartiles by linear interpolation, whiskers at the furthest values within
// 1.5 IQR, as the server's figures draw them; and the palette every chart shares.

const PALETTE = ['#1f77b4', '#d62728', '#2ca02c', '#ff7f0e', '#9467bd', '#8c564b', '#e377c2'];
export const colour = (i) => PALETTE[i % PALETTE.length];

// The canvas at the screen's pixel ratio (sharp on HiDPI screens), drawn in CSS pixels.
function frame(canvas, title, below = 22) {
  const ratio = window.devicePixelRatio || 1;
  canvas.dataset.width ||= String(canvas.width);
  canvas.dataset.height ||= String(canvas.height);
  const w = Number(canvas.dataset.width),
    h = Number(canvas.dataset.height);
  canvas.width = Math.round(w * ratio);
  canvas.height = Math.round(h * ratio);
  canvas.style.width = `${w}px`;
  canvas.style.height = `${h}px`;
  const ctx = canvas.getContext('2d');
  ctx.setTransform(ratio, 0, 0, ratio, 0, 0);
  ctx.clearRect(0, 0, w, h);
  ctx.fillStyle = '#fff';
  ctx.fillRect(0, 0, w, h);
  ctx.fillStyle = '#1d2330';
  ctx.font = '12px sans-serif';
  ctx.fillText(title, 8, 14);
  return { ctx, left: 48, right: w - 10, top: 22, bottom: h - below };
}

// Round tick values over [lo, hi]: a step of 1, 2 or 5 times a power of ten giving about
// `count` intervals, the axis widened to whole steps, labels with the step's decimals
// (0.05 steps read 0.00, 0.05, 0.10, never 0.0477).
export function niceTicks(lo, hi, count = 4) {
  if (!(hi > lo)) {
    lo -= 0.5;
    hi += 0.5;
  }
  const raw = (hi - lo) / count;
  const power = 10 ** Math.floor(Math.log10(raw));
  const step = [1, 2, 5, 10].map((m) => m * power).find((s) => s >= raw * (1 - 1e-9));
  const first = Math.floor(lo / step + 1e-9) * step,
    last = Math.ceil(hi / step - 1e-9) * step;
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
    const y = a.bottom - ((a.bottom - a.top) * (v - t.lo)) / (t.hi - t.lo);
    ctx.beginPath();
    ctx.moveTo(a.left, y);
    ctx.lineTo(a.right, y);
    ctx.stroke();
    ctx.fillText(t.label(v), 2, y + 3);
  }
}

export function boxStats(values) {
  const v = [...values].sort((p, q) => p - q);
  const q = (f) => {
    const i = f * (v.length - 1),
      lo = Math.floor(i);
    return v[lo] + (v[Math.min(lo + 1, v.length - 1)] - v[lo]) * (i - lo);
  };
  const q1 = q(0.25),
    median = q(0.5),
    q3 = q(0.75),
    iqr = q3 - q1;
  const low = v.find((x) => x >= q1 - 1.5 * iqr),
    high = [...v].reverse().find((x) => x <= q3 + 1.5 * iqr);
  return { q1, median, q3, low, high };
}

// groups: [{label, values: [...]}]
export function boxChart(canvas, title, groups) {
  const lines = Math.max(1, ...groups.map((g) => g.label.split('\n').length));
  const a = frame(canvas, title, 10 + 12 * lines);
  const ctx = a.ctx;
  const all = groups.flatMap((g) => g.values);
  if (!all.length) return;
  const t = niceTicks(Math.min(...all), Math.max(...all));
  const Y = (v) => a.bottom - ((v - t.lo) / (t.hi - t.lo)) * (a.bottom - a.top);
  ticks(ctx, a, t);
  const slot = (a.right - a.left) / groups.length;
  groups.forEach((g, i) => {
    const s = boxStats(g.values),
      cx = a.left + slot * (i + 0.5),
      half = slot * 0.25;
    ctx.fillStyle = colour(i);
    ctx.fillRect(cx - half, Y(s.q3), 2 * half, Y(s.q1) - Y(s.q3));
    ctx.strokeStyle = '#1d2330';
    ctx.beginPath();
    ctx.moveTo(cx - half, Y(s.median));
    ctx.lineTo(cx + half, Y(s.median));
    ctx.moveTo(cx, Y(s.q3));
    ctx.lineTo(cx, Y(s.high));
    ctx.moveTo(cx, Y(s.q1));
    ctx.lineTo(cx, Y(s.low));
    ctx.stroke();
    // Its label centred under it, a line per part ("planner\n[fleet]"), never wider than its slot.
    ctx.fillStyle = '#1d2330';
    ctx.textAlign = 'center';
    g.label.split('\n').forEach((line, k) => ctx.fillText(line, cx, a.bottom + 14 + 12 * k, slot - 4));
    ctx.textAlign = 'left';
  });
}

// A vehicle's colour, as the rendered frames and figures draw it (render/map_renderer.cc
// AgentColour): by the rank of its sensor SD in the fleet, dark red for the best sensor
// through to light orange for the worst; ties in their order. One colour per vehicle in
// every view.
export function vehicleColour(sds, i) {
  const order = sds.map((_, k) => k).sort((a, b) => sds[a] - sds[b] || a - b);
  const rank = order.indexOf(i);
  const f = sds.length > 1 ? rank / (sds.length - 1) : 0;
  const best = [150, 0, 20],
    worst = [255, 170, 60];
  const c = best.map((b, k) => Math.round(b + (worst[k] - b) * f));
  return `rgb(${c[0]}, ${c[1]}, ${c[2]})`;
}
