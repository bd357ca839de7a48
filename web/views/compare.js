// Several planners on the same episode, side by side, one slider for all.
import { api, act, subscribe } from '../api.js';
import { el, fmt } from '../dom.js';
import { onLeave, route, setParams } from '../router.js';
import { plotIn } from '../plots.js';
import { PRESETS, PLANNERS, fleetEditor, mapOptions, loadPolicies, policyChecks } from './forms.js';
import { frameUrl } from './frames.js';

// A mission's planner as the compare view labels it: a network by its policy's name.
const runLabel = (spec) => (spec.planner === 'ddqn' && spec.policy ? `ddqn ${spec.policy}` : spec.planner);

export async function compareView(box, params) {
  const ids = (params.get('missions') || '').split(',').filter(Boolean);
  if (!ids.length) {
    const fleet = fleetEditor(PRESETS['Combination 1']);
    const map = el('select', { id: 'compare-map' }, ...(await mapOptions()));
    map.value = 'ypacarai';
    const seed = el('input', { id: 'compare-seed', type: 'number', min: '0', value: '3', required: true });
    const checks = PLANNERS.filter((p) => p !== 'ddqn').map((p) =>
      el('label', {}, el('input', { type: 'checkbox', value: p, checked: true }), ` ${p}`),
    );
    const networks = policyChecks('compare-policies', () => map.value, await loadPolicies());
    map.addEventListener('change', networks.update);
    const start = async () => {
      const chosen = checks
        .map((c) => c.querySelector('input'))
        .filter((i) => i.checked)
        .map((i) => ({ planner: i.value }))
        .concat(networks.values().map((name) => ({ planner: 'ddqn', policy: name })));
      const made = [];
      for (const p of chosen) {
        const m = await api('POST', '/missions', {
          map: map.value,
          ...p,
          seed: Number(seed.value),
          sds: fleet.values(),
        });
        await api('POST', `/missions/${m.id}/run`);
        made.push(m.id);
      }
      location.hash = `#/compare?missions=${made.join(',')}&step=0`;
    };
    box.replaceChildren(
      el('h2', { text: 'Compare planners on the same episode' }),
      el(
        'div',
        { class: 'controls' },
        el('label', {}, 'Map ', map),
        el('label', {}, 'Seed ', seed),
        ...checks,
      ),
      networks,
      fleet,
      el('button', { id: 'compare-start', onclick: act(start), text: 'Run side by side' }),
    );
    return;
  }
  const all = await Promise.all(
    ids.map(async (id) => ({ id, state: await api('GET', `/missions/${id}`), steps: [] })),
  );
  const refresh = async () => {
    for (const m of all) m.steps = (await api('GET', `/missions/${m.id}/steps`)).items;
  };
  await refresh();
  let step = Number(params.get('step') || 0);
  const longest = () => Math.max(...all.map((m) => m.steps.length)) - 1;
  const slider = el('input', {
    id: 'step',
    'aria-label': 'Step',
    type: 'range',
    min: '0',
    max: String(longest()),
    value: String(step),
  });
  const frames = el('div', { class: 'frames', id: 'frames' });
  const chart = el('div', { id: 'compare-chart' });
  const draw = () => {
    slider.max = String(longest());
    slider.value = String(step);
    frames.replaceChildren(
      ...all.map((m) => {
        const k = Math.min(step, m.steps.length - 1);
        return el(
          'figure',
          {},
          el('img', {
            src: frameUrl(m.id, k, 'mean', true),
            alt: `GP mean and trajectories of ${m.id} at step ${k}`,
          }),
          el('figcaption', {
            text: `${runLabel(m.state.spec)}: step ${k}, RMSE ${fmt(m.steps[k].metrics.rmse)}`,
          }),
        );
      }),
    );
    plotIn(chart, {
      title: 'RMSE over the steps',
      xLabel: 'step',
      axes: { error: 'RMSE' },
      marker: step,
      onPick: (t) => {
        step = t;
        draw();
      },
      series: all.map((m) => ({
        label: runLabel(m.state.spec),
        x: m.steps.map((s) => s.t),
        y: m.steps.map((s) => s.metrics.rmse),
      })),
    });
    const p = route().params;
    p.set('step', step);
    if (box.isConnected) setParams(p); // a view left while loading leaves the URL alone
  };
  slider.addEventListener('input', () => {
    step = Number(slider.value);
    draw();
  });
  // Missions still running grow live; the slider stays where the user put it.
  for (const m of all)
    onLeave(
      box,
      subscribe(`missions/${m.id}`, (msg) => {
        if (msg.type !== 'step' || msg.t < m.steps.length) return;
        m.steps.push(msg.step);
        draw();
      }),
    );
  box.replaceChildren(
    el('h2', { text: 'Side by side: one slider for all' }),
    el(
      'div',
      { class: 'controls' },
      slider,
      el('button', {
        onclick: act(async () => {
          await refresh();
          draw();
        }),
        text: 'Refresh',
      }),
    ),
    frames,
    chart,
  );
  draw();
}
