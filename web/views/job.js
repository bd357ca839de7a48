// One job, training, evaluation or sweep: progress, live curves, the result table and box
// plots, artifacts and log; metrics arrive by WebSocket.
import { api, act, subscribe } from '../api.js';
import { el, present, fmt } from '../dom.js';
import { onLeave } from '../router.js';
import { boxChart } from '../chart.js';
import { plotIn } from '../plots.js';
import { settingsOf, describeValues, movingMean, meanAndRange } from '../sweep.js';
import { progressBar, jobMetrics, clusterText, resultTable, pairedTable } from './jobs.js';
import { settingsTable } from './policies.js';

// A sweep's settings overlaid: each setting's greedy evaluations and training returns, the
// mean over its seeds with their range as a band, and a table of the points.
function drawSweep(job, train, evaluations, evalBox, returnBox, table) {
  const points = job.result?.points || []; // every point, each with its state
  const settings = settingsOf(points);
  const curve = (rows, k, key, smooth) => {
    const mine = rows.filter((m) => m.point === k);
    const y = mine.map((m) => m[key]);
    return { x: mine.map((m) => m.episode), y: smooth ? movingMean(y, smooth) : y };
  };
  const overlay = (rows, key, smooth) =>
    settings.map((s) => ({
      label: s.label,
      ...meanAndRange(s.points.map((k) => curve(rows, k, key, smooth)).filter((c) => c.x.length)),
    }));
  plotIn(evalBox, {
    title: 'greedy evaluation: weighted peak RMSE at 100% (mean, band: range over seeds)',
    xLabel: 'episode',
    axes: { error: 'wRMSE peaks' },
    sync: 'sweep',
    series: overlay(evaluations, 'wrmse_peaks_100', 0),
  });
  plotIn(returnBox, {
    title: 'training return (moving mean of 25 episodes; mean, band: range over seeds)',
    xLabel: 'episode',
    axes: { return: 'return' },
    sync: 'sweep',
    series: overlay(train, 'return', 25),
  });
  const body = el('tbody');
  for (const s of settings)
    for (const k of s.points) {
      const p = points.find((q) => q.point === k);
      body.append(
        el(
          'tr',
          { 'data-point': String(k) },
          el('td', { text: `point-${k}` }),
          el('td', { text: s.label }),
          el('td', { text: describeValues(p.values), title: JSON.stringify(p.values) }),
          el('td', { text: p.state }),
          el('td', { text: p.episodes === undefined ? '–' : String(p.episodes) }),
          el('td', { text: fmt(p.last_eval?.rmse_100) }),
          el('td', { text: fmt(p.last_eval?.wrmse_peaks_100) }),
        ),
      );
    }
  table.replaceChildren(
    el('h3', { text: 'Points' }),
    el(
      'table',
      {},
      el(
        'thead',
        {},
        el(
          'tr',
          {},
          ...[
            'point',
            'setting',
            'values',
            'state',
            'episodes',
            'last eval RMSE 100%',
            'wRMSE peaks 100%',
          ].map((h) => el('th', { text: h })),
        ),
      ),
      body,
    ),
  );
}

// An evaluation's metric over the steps of the episode, a chart per fleet: each planner's
// mean over the episodes with its CI95 as a band (the server's rmse_K figures, live).
function drawStepCurves(box, groups, metric, sync) {
  const fleets = [...new Map(groups.map((g) => [g.sds.join(','), g.sds])).values()];
  const label = metric === 'rmse' ? 'RMSE' : 'wRMSE peaks';
  const charts = fleets.map((sds, k) => {
    const chart = box.querySelector(`#eval-steps-${k}`) || el('div', { id: `eval-steps-${k}` });
    const series = groups
      .filter((g) => g.sds.join(',') === sds.join(',') && g.series?.[metric])
      .map((g) => {
        const { mean, ci95 } = g.series[metric];
        return {
          label: g.planner,
          x: mean.map((_, t) => t),
          y: mean,
          lo: mean.map((m, t) => m - ci95[t]),
          hi: mean.map((m, t) => m + ci95[t]),
        };
      });
    plotIn(chart, {
      title: `${label} over the episode, SDs [${sds.join(', ')}] (mean, band: CI95)`,
      xLabel: 'step',
      axes: { error: label },
      sync,
      series,
    });
    return chart;
  });
  if (charts.some((c, i) => box.children[i] !== c)) box.replaceChildren(...charts);
}

// A job's files to download; a figure's PNG, SVG and CSV side by side under its name.
function artifactLinks(items) {
  const figures = new Map(),
    others = [];
  for (const a of items) {
    const m = a.name.match(/^(.*)\.(png|svg|csv)$/);
    const stem = m && items.some((b) => b.name === `${m[1]}.png`) ? m[1] : null;
    if (stem) figures.set(stem, [...(figures.get(stem) || []), { ...a, format: m[2] }]);
    else others.push(a);
  }
  const link = (a, text) =>
    el('a', { href: a.url, download: a.name, text, title: `${a.name} (${a.bytes} B)` });
  return [
    el('span', { text: 'Download:' }),
    ...others.map((a) => link(a, `${a.name} (${a.bytes} B)`)),
    ...[...figures].map(([stem, files]) =>
      el(
        'span',
        { class: 'figure-files', 'data-figure': stem },
        `${stem}: `,
        ...['png', 'svg', 'csv'].flatMap((f) =>
          files.filter((a) => a.format === f).map((a) => link(a, f.toUpperCase())),
        ),
      ),
    ),
  ];
}

// A training run's hyperparameters, every one (its spec, dotted keys), folded away.
function settingsPanel(job) {
  return el(
    'details',
    { id: 'job-settings' },
    el('summary', { text: "Hyperparameters (the run's whole spec)" }),
    settingsTable(job.spec, 'job-settings-table'),
  );
}

export async function jobView(box, id) {
  let job = await api('GET', `/jobs/${id}`);
  const head = el('div', { id: 'job-progress' });
  const curves = el('div', { id: 'train-curves' });
  const losses = el('div', { id: 'loss-curves' });
  const evals = el('div', { id: 'eval-curves' });
  const result = el('div', { id: 'job-result' });
  const artifacts = el('div', { class: 'controls', id: 'artifacts' });
  const logs = el('pre', { id: 'job-logs', class: 'panel' });
  const sweepEval = el('div', { id: 'sweep-eval-curves' });
  const sweepReturn = el('div', { id: 'sweep-return-curves' });
  const sweepPoints = el('div', { id: 'sweep-points' });
  const stepMetric = el(
    'select',
    { id: 'eval-steps-metric' },
    el('option', { value: 'rmse', text: 'RMSE' }),
    el('option', { value: 'wrmse_peaks', text: 'weighted peak RMSE' }),
  );
  const stepCurves = el('div', { class: 'row', id: 'eval-steps' });
  const stepPanel = el(
    'div',
    { hidden: true },
    el('div', { class: 'controls' }, el('label', {}, 'Over the episode: ', stepMetric)),
    stepCurves,
  );
  // The curves' smoothing (a moving mean's width) and log scale (loss and errors).
  const smooth = el(
    'select',
    { id: 'job-smooth', 'aria-label': 'smoothing' },
    ...[
      [0, 'none'],
      [5, '5 episodes'],
      [25, '25 episodes'],
      [100, '100 episodes'],
    ].map(([v, t]) => el('option', { value: String(v), text: t })),
  );
  smooth.value = '25';
  const log = el('input', { type: 'checkbox', id: 'job-log' });
  const curveControls = el(
    'div',
    { class: 'controls' },
    el('label', {}, 'Smoothing ', smooth),
    el('label', {}, log, ' log scale (loss, errors)'),
  );
  let train = [],
    evaluations = [];
  const draw = async () => {
    head.replaceChildren(
      ...present(
        progressBar(job),
        ['PENDING', 'RUNNING'].includes(job.state)
          ? el('button', {
              id: 'job-stop',
              onclick: act(() => api('POST', `/jobs/${id}/stop`)),
              text: 'Stop',
            })
          : null,
        job.reason ? el('span', { class: 'muted', text: ` reason: ${job.reason}` }) : null,
        // Its policy, once trained: the registry page plans and evaluates with it.
        job.type === 'train' && job.state === 'SUCCEEDED'
          ? el('a', {
              id: 'job-policy',
              href: `#/policies/${id}`,
              text: 'its policy: plan a mission, evaluate it',
            })
          : null,
        job.executor === 'slurm'
          ? el('span', { id: 'job-executor', class: 'muted', text: clusterText(job.cluster) })
          : null,
      ),
    );
    if (job.type === 'train') {
      const x = train.map((m) => m.episode);
      // Return with epsilon on its own axis (0 to 1); the loss, of another range, below.
      plotIn(curves, {
        title: 'training: return per episode, and epsilon',
        xLabel: 'episode',
        sync: `job-${id}`,
        axes: { return: 'return', epsilon: 'epsilon' },
        series: [
          { label: 'return', x, y: train.map((m) => m.return) },
          ...(Number(smooth.value) > 1
            ? [
                {
                  label: `return, moving mean of ${smooth.value}`,
                  x,
                  y: movingMean(
                    train.map((m) => m.return),
                    Number(smooth.value),
                  ),
                  width: 2.5,
                },
              ]
            : []),
          { label: 'epsilon', x, y: train.map((m) => m.epsilon), axis: 'epsilon' },
        ],
      });
      plotIn(losses, {
        title: 'training: mean TD loss per episode',
        xLabel: 'episode',
        sync: `job-${id}`,
        height: 200,
        log: log.checked,
        axes: { loss: 'loss' },
        series: [
          {
            label: Number(smooth.value) > 1 ? `loss, moving mean of ${smooth.value}` : 'loss',
            x,
            y:
              Number(smooth.value) > 1
                ? movingMean(
                    train.map((m) => m.loss),
                    Number(smooth.value),
                  )
                : train.map((m) => m.loss),
          },
        ],
      });
      plotIn(evals, {
        title: 'greedy evaluation: RMSE and weighted peak RMSE at 100%',
        xLabel: 'episode',
        sync: `job-${id}`,
        log: log.checked,
        axes: { error: 'error at 100%' },
        series: [
          { label: 'RMSE', x: evaluations.map((m) => m.episode), y: evaluations.map((m) => m.rmse_100) },
          {
            label: 'wRMSE peaks',
            x: evaluations.map((m) => m.episode),
            y: evaluations.map((m) => m.wrmse_peaks_100),
          },
        ],
      });
    }
    if (job.type === 'sweep') drawSweep(job, train, evaluations, sweepEval, sweepReturn, sweepPoints);
    const summary = job.type === 'evaluate' ? job.result : job.result?.evaluation;
    const groups = summary?.groups;
    if (groups) {
      const boxes = el('canvas', { id: 'eval-boxes', width: 620, height: 240 });
      result.replaceChildren(
        ...present(
          job.type === 'sweep' ? el('h3', { text: "Every point's policy under one protocol" }) : null,
          resultTable(groups),
          pairedTable(summary.paired),
          boxes,
        ),
      );
      boxChart(
        boxes,
        'RMSE at 100% per planner and fleet',
        // Each box by its planner and, when several fleets were compared, its fleet.
        groups.map((g) => ({
          label:
            new Set(groups.map((h) => JSON.stringify(h.sds))).size > 1
              ? `${g.planner}\n[${g.sds.join(', ')}]`
              : g.planner,
          values: g.per_episode.rmse_100,
        })),
      );
      stepPanel.hidden = false;
      drawStepCurves(stepCurves, groups, stepMetric.value, `eval-${id}`);
    }
    const files = await api('GET', `/jobs/${id}/artifacts`);
    artifacts.replaceChildren(...artifactLinks(files.items));
    const lines = await api('GET', `/jobs/${id}/logs?limit=100`);
    logs.textContent = lines.items.map((l) => l.body.line).join('\n');
  };
  stepMetric.addEventListener('change', act(draw));
  smooth.addEventListener('change', act(draw));
  log.addEventListener('change', act(draw));
  ({ train, evaluations } = await jobMetrics(id)); // the metrics so far
  const title = { train: 'Training', evaluate: 'Evaluation', sweep: 'Sweep' }[job.type] || job.type;
  box.replaceChildren(
    ...present(
      el('h2', { text: `${title} job ${id}${job.name ? ` — ${job.name}` : ''}` }),
      head,
      job.type === 'train' ? curveControls : null,
      job.type === 'train' ? el('div', { class: 'row' }, el('div', {}, curves, losses), evals) : null,
      job.type === 'train' ? settingsPanel(job) : null,
      job.type === 'sweep' ? el('div', { class: 'row' }, sweepEval, sweepReturn) : null,
      job.type === 'sweep' ? sweepPoints : null,
      result,
      stepPanel,
      artifacts,
      el('h3', { text: 'Log' }),
      logs,
    ),
  );
  if (box.isConnected)
    for (const a of document.querySelectorAll('nav a'))
      a.classList.toggle('active', a.dataset.view === (job.type === 'evaluate' ? 'evaluations' : 'training'));
  await draw();
  let pending = false,
    stale = false;
  onLeave(
    box,
    subscribe(`jobs/${id}`, async (m) => {
      if (m.type === 'metric') (m.body.series === 'eval' ? evaluations : train).push(m.body);
      if (m.type === 'progress') job.progress = { ...job.progress, ...m };
      if (m.type === 'state') job.state = m.state;
      // A new state or log line (a sweep's next point) may come with a new result.
      stale ||= m.type === 'state' || m.type === 'log';
      if (pending) return; // redraw at most once per burst
      pending = true;
      setTimeout(
        act(async () => {
          pending = false;
          if (stale || !job.result) job = await api('GET', `/jobs/${id}`);
          stale = false;
          await draw();
        }),
        200,
      );
    }),
  );
}
