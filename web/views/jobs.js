// What the job views share: a job's progress bar, the lists of jobs, every metric of a job
// page by page, where a cluster job is, and an evaluation's sortable table.
import { api } from '../api.js';
import { el, present, fmt } from '../dom.js';
import { runsTable, durationText, createdText } from './runs_table.js';

export function progressBar(job) {
  const p = job.progress || {};
  const frac = p.total ? p.done / p.total : 0;
  const bar = el(
    'div',
    {
      class: 'progress',
      role: 'progressbar',
      'aria-valuenow': String(p.done || 0),
      'aria-valuemax': String(p.total || 0),
      'aria-label': `job ${job.id || ''} progress`,
    },
    el('div'),
  );
  bar.firstChild.style.width = `${(100 * frac).toFixed(1)}%`;
  const eta = p.eta_s !== undefined ? `, ETA ${Math.round(p.eta_s)} s` : '';
  const rate = p.rate_per_s !== undefined ? `, ${p.rate_per_s.toFixed(2)}/s` : '';
  return el(
    'span',
    { class: 'controls' },
    bar,
    el('span', {
      class: 'progress-text',
      text: `${p.done || 0} / ${p.total || 0}${rate}${eta} — ${job.state}`,
    }),
  );
}

// A run's name and tags, as the runs tables show them.
export function labelsCell(run) {
  return el(
    'span',
    { class: 'labels' },
    run.name || '',
    ...(run.tags || []).map((t) => el('span', { class: 'tag', text: t })),
    run.notes ? el('span', { class: 'muted', title: run.notes, text: ' ✎' }) : '',
  );
}

// The jobs of one type (null: every type), newest first, `size` a page (a runs table: the
// server sorts, filters and pages); with `pick`, a checkbox per job (the runs to overlay).
// Its `ready` resolves once the first page is in.
export function jobList(type, pick = false, size = 10) {
  return runsTable({
    id: `${type || 'all'}-jobs`,
    resource: 'jobs',
    noun: 'job',
    pageSize: size,
    fixed: type ? { type } : {},
    deleteNote:
      'Its files go with it (a training job: its policy too; the missions that planned with it keep their history, and cannot step on).',
    pick: pick
      ? (j) =>
          el('input', {
            type: 'checkbox',
            class: 'overlay-pick',
            value: j.id,
            'data-name': j.name || '',
            'aria-label': `overlay ${j.name || j.id}`,
          })
      : null,
    pickLabel: 'overlay',
    columns: [
      { label: 'job', cell: (j) => el('a', { href: `#/jobs/${j.id}`, text: j.id }) },
      { label: 'name', sort: 'name', cell: (j) => labelsCell(j) },
      ...(type === null ? [{ label: 'type', sort: 'type', cell: (j) => j.type }] : []),
      {
        label: 'state',
        sort: 'state',
        cell: (j) => (j.executor === 'slurm' ? `${j.state} (Slurm)` : j.state),
      },
      { label: 'progress', sort: 'progress', cell: (j) => progressBar(j) },
      {
        label: 'duration',
        sort: 'duration',
        cell: (j) => durationText(j.started ? (j.finished || Date.now() / 1000) - j.started : null),
      },
      { label: 'created', sort: 'created', cell: (j) => createdText(j.created) },
    ],
    filters: [
      ...(type === null
        ? [{ name: 'type', label: 'type', options: ['train', 'evaluate', 'sweep'].map((t) => [t, t]) }]
        : []),
      {
        name: 'state',
        label: 'state',
        options: ['PENDING', 'RUNNING', 'SUCCEEDED', 'FAILED', 'STOPPED'].map((t) => [t, t]),
      },
    ],
  });
}

// Every metric of a job, page by page: {train: [...], evaluations: [...]}.
export async function jobMetrics(id) {
  const train = [],
    evaluations = [];
  let token = '';
  do {
    const page = await api('GET', `/jobs/${id}/metrics?limit=100${token ? `&page_token=${token}` : ''}`);
    for (const item of page.items) (item.body.series === 'eval' ? evaluations : train).push(item.body);
    token = page.next_page_token || '';
  } while (token);
  return { train, evaluations };
}

// Where a cluster job is: "on Slurm job 12 (RUNNING), attempt 2".
export function clusterText(c) {
  if (!c || !c.slurm_job_id) return ' on Slurm: not submitted yet';
  const why = c.slurm_reason && c.slurm_reason !== 'None' ? `, ${c.slurm_reason}` : '';
  return ` on Slurm job ${c.slurm_job_id} (${c.slurm_state}${why})${c.attempt > 1 ? `, attempt ${c.attempt}` : ''}`;
}

// An evaluation's table; a click on a column's header sorts by it (again: the other way).
export function resultTable(groups) {
  const body = el('tbody');
  for (const g of groups) {
    const m = g.metrics;
    const cell = (k, d = 4) =>
      el('td', { text: `${fmt(m[k].mean, d)} ± ${fmt(m[k].ci95, d)}`, 'data-value': String(m[k].mean) });
    body.append(
      el(
        'tr',
        {},
        el('td', { text: g.planner }),
        el('td', { text: `[${g.sds.join(', ')}]` }),
        cell('rmse_100'),
        cell('wrmse_peaks_100'),
        cell('r2_100'),
        cell('crmse', 3),
      ),
    );
  }
  const headers = ['planner', 'fleet', 'RMSE 100%', 'wRMSE peaks 100%', 'R² 100%', 'CRMSE'].map(
    (h, column) => {
      const th = el('th', { text: h, class: 'sortable', title: `sort by ${h}` });
      th.addEventListener('click', () => {
        const up = th.getAttribute('aria-sort') !== 'ascending';
        for (const other of th.parentNode.children) other.removeAttribute('aria-sort');
        th.setAttribute('aria-sort', up ? 'ascending' : 'descending');
        const key = (tr) => {
          const td = tr.children[column];
          return td.dataset.value !== undefined ? Number(td.dataset.value) : td.textContent;
        };
        const rows = [...body.children].sort((a, b) => {
          const [x, y] = [key(a), key(b)];
          const order = typeof x === 'number' ? x - y : String(x).localeCompare(String(y));
          return up ? order : -order;
        });
        body.replaceChildren(...rows);
      });
      return th;
    },
  );
  return el(
    'table',
    { id: 'result-table', tabindex: '0', 'aria-label': 'the evaluation per planner and fleet' },
    el('thead', {}, el('tr', {}, ...headers)),
    body,
  );
}

// The first planner against each other on the same episodes (the engine's paired_comparison.h):
// d = first − other at 100%, its CI 95%, on how many episodes the first was lower, and whether
// the CI settles it. Rows come in pairs, RMSE then weighted peak RMSE, per fleet and planner.
export function pairedTable(paired) {
  if (!paired || paired.length === 0) return null;
  const first = paired[0].planner;
  const body = el('tbody');
  for (let k = 0; k + 1 < paired.length; k += 2) {
    const cells = (p) => [
      el('td', {
        text: `${p.mean >= 0 ? '+' : ''}${fmt(p.mean, 5)} ± ${fmt(p.ci95, 5)}`,
        'data-value': String(p.mean),
      }),
      el('td', { text: `${p.lower} of ${p.episodes}` }),
      el('td', { text: p.verdict, class: `verdict-${p.verdict}` }),
    ];
    body.append(
      el(
        'tr',
        { 'data-other': paired[k].other },
        el('td', { text: `[${paired[k].sds.join(', ')}]` }),
        el('td', { text: paired[k].other }),
        ...cells(paired[k]),
        ...cells(paired[k + 1]),
      ),
    );
  }
  const headers = [
    'fleet',
    `${first} against`,
    'd RMSE 100%',
    `${first} lower in`,
    'verdict',
    'd wRMSE peaks 100%',
    `${first} lower in`,
    'verdict',
  ];
  return el(
    'div',
    { id: 'paired' },
    el('h3', { text: `Paired on the same episodes: d = ${first} − other` }),
    el('p', {
      class: 'muted',
      text: `Negative where ${first}'s error is lower. Verdict: the CI 95% of d below 0 (lower), above (higher), or holding 0 (unresolved); narrower than the table's CIs side by side, since both planners met the same lakes.`,
    }),
    el(
      'table',
      { id: 'paired-table', tabindex: '0', 'aria-label': 'each planner paired against the first' },
      el('thead', {}, el('tr', {}, ...headers.map((h) => el('th', { text: h })))),
      body,
    ),
  );
}
