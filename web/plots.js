// Every line chart of the page, drawn by uPlot (npm, served from web/node_modules): round
// tick values, an axis per kind of quantity, the values under the pointer in the legend,
// zoom by dragging across (a double click zooms back out), HiDPI canvases, and a dashed
// marker at the current step that follows the step slider; a click on a chart picks that
// step. Each chart's data downloads as CSV.
import uPlot from '/node_modules/uplot/dist/uPlot.esm.js';
import { el } from './dom.js';
import { onLeave } from './router.js';
import { colour } from './chart.js';
import { alignSeries, seriesCsv, stepDecimals, ROUND_STEPS } from './series.js';

const tickLabels = (u, splits) => {
  const d = stepDecimals(splits.length > 1 ? Math.abs(splits[1] - splits[0]) : 1);
  return splits.map((v) => (v === null ? '' : v.toFixed(d)));
};
// On a narrow screen a chart takes the page's width (less its margins), never more.
const narrowWidth = () => Math.max(240, document.documentElement.clientWidth - 64);
const valueText = (v) =>
  v === null || v === undefined || !Number.isFinite(v) ? '–' : Number(v).toPrecision(4);

// Bands (the range over seeds, a CI) under the lines, in the series' colour.
function bandsPlugin(plot) {
  return {
    hooks: {
      drawAxes: (u) => {
        const ctx = u.ctx;
        plot.bands.forEach((band, i) => {
          if (!band || !u.series[i + 1].show) return; // a series hidden from the legend hides its band too
          const scale = u.series[i + 1].scale;
          const xs = u.data[0];
          const ks = xs.map((_, k) => k).filter((k) => band.lo[k] !== null && band.hi[k] !== null);
          if (ks.length < 2) return;
          ctx.save();
          ctx.beginPath(); // inside the plot area, never over the axes
          ctx.rect(u.bbox.left, u.bbox.top, u.bbox.width, u.bbox.height);
          ctx.clip();
          ctx.fillStyle = colour(plot.colours[i]);
          ctx.globalAlpha = 0.18;
          ctx.beginPath();
          ks.forEach((k, j) =>
            (j ? ctx.lineTo : ctx.moveTo).call(
              ctx,
              u.valToPos(xs[k], 'x', true),
              u.valToPos(band.hi[k], scale, true),
            ),
          );
          [...ks]
            .reverse()
            .forEach((k) => ctx.lineTo(u.valToPos(xs[k], 'x', true), u.valToPos(band.lo[k], scale, true)));
          ctx.closePath();
          ctx.fill();
          ctx.restore();
        });
      },
      // The current step: a dashed line across the plot.
      draw: (u) => {
        if (plot.marker === null || plot.marker === undefined) return;
        const x = u.valToPos(plot.marker, 'x', true);
        if (!(x >= u.bbox.left && x <= u.bbox.left + u.bbox.width)) return;
        const ctx = u.ctx;
        ctx.save();
        ctx.strokeStyle = '#1d2330';
        ctx.lineWidth = uPlot.pxRatio;
        ctx.setLineDash([4 * uPlot.pxRatio, 4 * uPlot.pxRatio]);
        ctx.beginPath();
        ctx.moveTo(x, u.bbox.top);
        ctx.lineTo(x, u.bbox.top + u.bbox.height);
        ctx.stroke();
        ctx.restore();
      },
    },
  };
}

// A chart in `box` (a div with the chart's id). spec: {title, xLabel, series: [{label, x, y,
// lo?, hi?, axis?}], axes: {name: label} (the first is the left axis, a second the right
// one), marker?, onPick?(x), sync? (a key shared by the charts whose cursors move together),
// width?, height?}. update(spec) redraws with new data, keeping a zoom the user made.
export class LinePlot {
  constructor(box, spec) {
    this.box = box;
    this.box.classList.add('plot');
    this.csvLink = el('a', { class: 'plot-csv', href: '#', text: 'CSV', title: "this chart's data" });
    this.csvLink.addEventListener('click', (e) => {
      e.preventDefault();
      this.downloadCsv();
    });
    this.holder = el('div');
    this.box.replaceChildren(this.holder, el('div', { class: 'plot-links' }, this.csvLink));
    this.u = null;
    // A window made narrower (a phone turned, a window resized) narrows the chart with it.
    this.onResize = () => {
      if (this.u)
        this.u.setSize({
          width: Math.min(this.spec.width || 620, narrowWidth()),
          height: this.spec.height || 240,
        });
    };
    window.addEventListener('resize', this.onResize);
    onLeave(null, () => this.destroy()); // its window listeners go with the view
    this.update(spec);
  }

  update(spec) {
    this.spec = spec;
    this.marker = spec.marker;
    const { xs, ys, lo, hi } = alignSeries(spec.series);
    this.bands = spec.series.map((s, i) => (lo[i] ? { lo: lo[i], hi: hi[i] } : null));
    this.colours = spec.series.map((s, i) => (s.colour === undefined ? i : s.colour));
    const axisNames = Object.keys(spec.axes || { y: '' });
    // A new shape (other series or axes): a new chart; the same: new data only.
    const shape = JSON.stringify([
      spec.title,
      spec.series.map((s) => [s.label, s.axis || axisNames[0]]),
      spec.axes,
      !!spec.log,
    ]);
    const data = [xs, ...ys];
    if (this.u && shape === this.shape) {
      const x = this.u.scales.x,
        full = this.fullX;
      const zoomed = full && (x.min > full[0] || x.max < full[1]);
      this.fullX = [xs[0], xs[xs.length - 1]];
      this.u.setData(data, !zoomed);
      if (zoomed) this.u.redraw();
      this.followMarker();
      return;
    }
    this.shape = shape;
    this.fullX = [xs[0], xs[xs.length - 1]];
    if (this.u) this.u.destroy();
    const scales = { x: { time: false } };
    // Each value axis spans its lines and their bands (uPlot's own range sees the lines only).
    // spec.log: every value axis in powers of ten (errors and losses over orders of size).
    for (const name of axisNames)
      scales[name] = spec.log
        ? { auto: true, distr: 3, log: 10 }
        : {
            auto: true,
            range: (u, min, max) => uPlot.rangeNum(...this.withBands(name, min, max), 0.1, true),
          };
    const axes = [
      { label: spec.xLabel || 'step', values: tickLabels, incrs: ROUND_STEPS },
      ...axisNames.map((name, i) => ({
        scale: name,
        label: spec.axes ? spec.axes[name] : '',
        side: i === 0 ? 3 : 1,
        values: spec.log
          ? (u, splits) => splits.map((v) => (v === null ? '' : Number(v.toPrecision(2)).toString()))
          : tickLabels,
        ...(spec.log ? {} : { incrs: ROUND_STEPS }),
        grid: { show: i === 0 },
        size: 56,
      })),
    ];
    const series = [
      { label: spec.xLabel || 'step', value: (u, v) => (v === null ? '–' : String(v)) },
      ...spec.series.map((s, i) => ({
        label: s.label,
        scale: s.axis || axisNames[0],
        stroke: colour(this.colours[i]),
        width: s.width || 1.5,
        spanGaps: true,
        points: { show: false },
        value: (u, v) => valueText(v),
      })),
    ];
    this.u = new uPlot(
      {
        title: spec.title,
        width: Math.min(spec.width || 620, narrowWidth()),
        height: spec.height || 240,
        scales,
        axes,
        series,
        cursor: { sync: spec.sync ? { key: spec.sync } : undefined, drag: { x: true, y: false } },
        legend: { live: true },
        plugins: [bandsPlugin(this)],
        hooks: {
          setCursor: [
            (u) => {
              if (u.cursor.idx === null || u.cursor.idx === undefined) this.followMarker();
            },
          ],
        },
      },
      data,
      this.holder,
    );
    // A click (not a drag that zooms) picks the step under the pointer.
    let downAt = null;
    this.u.over.addEventListener('mousedown', (e) => {
      downAt = e.clientX;
    });
    this.u.over.addEventListener('mouseup', (e) => {
      const idx = this.u.cursor.idx;
      if (
        downAt !== null &&
        Math.abs(e.clientX - downAt) < 3 &&
        idx !== null &&
        idx !== undefined &&
        this.spec.onPick
      )
        this.spec.onPick(this.u.data[0][idx]);
      downAt = null;
    });
    this.followMarker();
  }

  // [min, max] of the axis `name` widened to the bands of its shown series.
  withBands(name, min, max) {
    const axisNames = Object.keys(this.spec.axes || { y: '' });
    this.bands.forEach((band, i) => {
      const s = this.spec.series[i];
      if (!band || (s.axis || axisNames[0]) !== name || (this.u && !this.u.series[i + 1].show)) return;
      for (const v of [...band.lo, ...band.hi])
        if (v !== null && Number.isFinite(v)) {
          min = min == null ? v : Math.min(min, v);
          max = max == null ? v : Math.max(max, v);
        }
    });
    return [min, max];
  }

  // The marker moved (the slider): redraw it; the legend reads the marker's step while the
  // pointer is elsewhere.
  setMarker(x) {
    this.marker = x;
    this.u.redraw(false, false);
    this.followMarker();
  }

  followMarker() {
    if (!this.u || this.marker === null || this.marker === undefined) return;
    if (this.u.cursor.left >= 0) return; // the pointer is on the chart: it reads there
    const idx = this.u.data[0].indexOf(this.marker);
    if (idx >= 0) this.u.setLegend({ idx }, false);
  }

  downloadCsv() {
    const blob = new Blob([seriesCsv(this.spec.xLabel || 'step', this.spec.series)], { type: 'text/csv' });
    const a = el('a', { href: URL.createObjectURL(blob), download: `${this.box.id || 'chart'}.csv` });
    document.body.append(a);
    a.click();
    setTimeout(() => {
      URL.revokeObjectURL(a.href);
      a.remove();
    }, 1000);
  }

  destroy() {
    window.removeEventListener('resize', this.onResize);
    if (this.u) this.u.destroy();
    this.u = null;
  }
}

// The chart in `box`, made on the first call and updated after.
export function plotIn(box, spec) {
  if (box.plot) box.plot.update(spec);
  else box.plot = new LinePlot(box, spec);
  return box.plot;
}
