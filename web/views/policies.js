// The policy registry: every trained network the server has (bundled, from training jobs,
// from sweep points), what it takes and where it plans, its training record, and the two
// things people do with one: plan a mission with it, and evaluate it against the heuristics.
import { api, act } from '../api.js';
import { el, head, fmt } from '../dom.js';
import { plotIn } from '../plots.js';
import { PRESETS, PLANNERS, mapOptions, loadPolicies, policyLabel } from './forms.js';

const SOURCES = { bundled: 'bundled', job: 'training job', sweep: 'sweep point' };
const mapsText = (p) => (p.network?.map_agnostic ? 'any map' : (p.maps || []).join(', ') || '–');
const sizeText = (bytes) => (bytes ? `${(bytes / 1048576).toFixed(1)} MB` : '–');
export const policyHref = (name) => `#/policies/${name}`;

export async function policiesView(box) {
  const policies = await loadPolicies();
  box.replaceChildren(
    el('h2', { text: `Policies (${policies.length})` }),
    el('p', {
      class: 'muted',
      text: 'Every trained network: the bundled ones, those of finished training jobs and each point of finished sweeps.',
    }),
    el(
      'div',
      { class: 'table-scroll' },
      el(
        'table',
        { id: 'policies' },
        head('name', 'source', 'network', 'plans on', 'size', ''),
        el(
          'tbody',
          {},
          ...policies.map((p) =>
            el(
              'tr',
              {},
              el('td', {}, el('a', { href: policyHref(p.name), text: p.title || p.name })),
              el('td', { text: `${SOURCES[p.source] || p.source}${p.default ? ' (default)' : ''}` }),
              el('td', { text: p.network?.architecture || '–' }),
              el('td', { text: mapsText(p) }),
              el('td', { text: sizeText(p.bytes) }),
              el(
                'td',
                {},
                el('a', { href: `#/missions?policy=${encodeURIComponent(p.name)}`, text: 'plan a mission' }),
              ),
            ),
          ),
        ),
      ),
    ),
  );
}

// A config as a table of dotted keys ("learner.gamma": 0.99): what people compare runs by.
export function settingsTable(config, id) {
  const rows = [];
  const walk = (v, key) => {
    if (v && typeof v === 'object' && !Array.isArray(v)) {
      for (const [k, sub] of Object.entries(v)) walk(sub, key ? `${key}.${k}` : k);
    } else {
      rows.push([key, Array.isArray(v) ? JSON.stringify(v) : String(v)]);
    }
  };
  walk(config || {}, '');
  return el(
    'div',
    { class: 'table-scroll settings' },
    el(
      'table',
      { id, tabindex: '0', 'aria-label': 'every setting' },
      head('setting', 'value'),
      el('tbody', {}, ...rows.map(([k, v]) => el('tr', {}, el('td', { text: k }), el('td', { text: v })))),
    ),
  );
}

// A bundled policy's evaluation curve: its eval.csv (episode, rmse_100, ...).
function evalCurve(box, csv) {
  const lines = (csv || '').trim().split('\n');
  if (lines.length < 2) return false;
  const names = lines[0].split(',');
  const rows = lines.slice(1).map((l) => l.split(',').map(Number));
  const column = (name) => rows.map((r) => r[names.indexOf(name)]);
  const x = column('episode');
  plotIn(box, {
    title: 'evaluation during training: RMSE at the end of the episode',
    xLabel: 'episode',
    axes: { error: 'error' },
    series: ['rmse_100', 'wrmse_peaks_100']
      .filter((n) => names.includes(n))
      .map((n) => ({ label: n, x, y: column(n) })),
  });
  return true;
}

export async function policyView(box, name) {
  const policies = await loadPolicies();
  const p = policies.find((q) => q.name === name);
  if (!p) {
    box.replaceChildren(
      el('h2', { text: `No policy named ${name}` }),
      el('p', {}, el('a', { href: '#/policies', text: 'Every policy' })),
    );
    return;
  }
  // Evaluate it against the heuristics on a map it fits, as an evaluation job.
  const map = el('select', { id: 'policy-eval-map' }, ...(await mapOptions()));
  for (const o of map.options) o.disabled = !(p.network?.map_agnostic || (p.maps || []).includes(o.value));
  const usable = [...map.options].filter((o) => !o.disabled).map((o) => o.value);
  map.value = usable.includes('ypacarai') ? 'ypacarai' : usable[0] || '';
  const episodes = el('input', {
    id: 'policy-eval-episodes',
    type: 'number',
    min: '1',
    value: '10',
    required: true,
  });
  const heuristics = PLANNERS.filter((q) => q !== 'ddqn').map((q) =>
    el('label', {}, el('input', { type: 'checkbox', value: q, checked: true }), ` ${q}`),
  );
  const evaluate = async () => {
    const job = await api('POST', '/jobs', {
      type: 'evaluate',
      spec: {
        map: map.value,
        policies: [p.name],
        evaluation: {
          sds_sets: [PRESETS['Combination 1']],
          planners: heuristics
            .map((l) => l.querySelector('input'))
            .filter((i) => i.checked)
            .map((i) => i.value),
          episodes: Number(episodes.value),
        },
      },
    });
    location.hash = `#/jobs/${job.id}`;
  };
  const curve = el('div', { id: 'policy-eval-curve' });
  const jobId = p.source === 'bundled' ? null : p.name.split('/')[0];
  const metrics = p.metrics && typeof p.metrics === 'object' ? p.metrics : null;
  box.replaceChildren(
    el('h2', { text: `Policy ${p.title || p.name}` }),
    el('p', { class: 'muted', text: policyLabel(p) }),
    el(
      'div',
      { class: 'controls' },
      el('a', {
        id: 'policy-plan',
        class: 'button',
        href: `#/missions?policy=${encodeURIComponent(p.name)}`,
        text: 'Plan a mission with it',
      }),
      jobId ? el('a', { href: `#/jobs/${jobId}`, text: `its training job ${jobId}` }) : '',
      el('a', { href: '#/policies', text: 'every policy' }),
    ),
    el(
      'table',
      { id: 'policy-facts', class: 'facts', tabindex: '0', 'aria-label': 'the policy' },
      el(
        'tbody',
        {},
        ...[
          ['name', p.name],
          ['source', `${SOURCES[p.source] || p.source}${p.default ? ' (the default)' : ''}`],
          ['network', p.network?.architecture || '–'],
          ['observation', p.network?.input || '–'],
          ['views of the grid', String(p.network?.views || 1)],
          ['plans on', mapsText(p)],
          ['size', sizeText(p.bytes)],
        ].map(([k, v]) => el('tr', {}, el('th', { text: k }), el('td', { text: v }))),
      ),
    ),
    el(
      'section',
      { class: 'panel' },
      el('h3', { text: 'Evaluate it against the heuristics' }),
      el(
        'div',
        { class: 'controls' },
        el('label', {}, 'Map ', map),
        el('label', {}, 'Episodes ', episodes),
        ...heuristics,
      ),
      el('button', { id: 'policy-evaluate', onclick: act(evaluate), text: 'Start the evaluation' }),
    ),
    metrics
      ? el(
          'p',
          { id: 'policy-metrics' },
          `Last evaluation in training: ${Object.entries(metrics)
            .filter(([, v]) => typeof v === 'number')
            .map(([k, v]) => `${k} ${fmt(v)}`)
            .join(' · ')}`,
        )
      : '',
    curve,
    el(
      'details',
      { id: 'policy-settings' },
      el('summary', { text: 'Training settings (every hyperparameter)' }),
      settingsTable(p.config, 'policy-config'),
    ),
  );
  if (!evalCurve(curve, p.eval_csv)) curve.remove();
}
