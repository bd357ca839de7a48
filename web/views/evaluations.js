// Evaluations: the form that compares planners over many episodes, and the jobs so far.
import { api, act } from '../api.js';
import { el } from '../dom.js';
import { PRESETS, PLANNERS, mapOptions, loadPolicies, policyChecks } from './forms.js';
import { jobList } from './jobs.js';

export async function evaluationsView(box) {
  const map = el('select', { id: 'eval-map' }, ...(await mapOptions()));
  map.value = 'ypacarai';
  const fleets = Object.keys(PRESETS).map((name, i) =>
    el('label', {}, el('input', { type: 'checkbox', value: name, checked: i === 0 }), ` ${name}`),
  );
  const planners = PLANNERS.filter((p) => p !== 'ddqn').map((p) =>
    el('label', {}, el('input', { type: 'checkbox', value: p, checked: true }), ` ${p}`),
  );
  const networks = policyChecks('eval-policies', () => map.value, await loadPolicies());
  map.addEventListener('change', networks.update);
  const episodes = el('input', { id: 'eval-episodes', type: 'number', min: '1', value: '20' });
  const seed = el('input', { id: 'eval-seed', type: 'number', min: '0', value: '3' });
  const picked = (labels) =>
    labels
      .map((l) => l.querySelector('input'))
      .filter((i) => i.checked)
      .map((i) => i.value);
  const submit = async () => {
    const spec = {
      map: map.value,
      seed: Number(seed.value),
      evaluation: {
        sds_sets: picked(fleets).map((n) => PRESETS[n]),
        planners: picked(planners),
        episodes: Number(episodes.value),
      },
    };
    if (networks.values().length) spec.policies = networks.values();
    const job = await api('POST', '/jobs', { type: 'evaluate', spec });
    location.hash = `#/jobs/${job.id}`;
  };
  const evaluateJobs = jobList('evaluate');
  await evaluateJobs.ready;
  box.replaceChildren(
    el('h2', { text: 'Compare planners over many episodes' }),
    el(
      'div',
      { class: 'controls' },
      el('label', {}, 'Map ', map),
      el('label', {}, 'Episodes ', episodes),
      el('label', {}, 'Seed ', seed),
    ),
    el('div', { class: 'controls' }, 'Fleets:', ...fleets),
    el('div', { class: 'controls' }, 'Heuristics:', ...planners),
    networks,
    el('button', { id: 'eval-submit', onclick: act(submit), text: 'Start evaluation' }),
    el('h2', { text: 'Evaluation jobs' }),
    evaluateJobs,
  );
}
