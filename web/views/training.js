// Training: a form for the common settings (the JSON config as the advanced option), the
// training jobs with several runs overlaid on one chart, and sweeps.
import { api, act, refuse, showError } from '../api.js';
import { el, fieldError } from '../dom.js';
import { plotIn } from '../plots.js';
import { movingMean, meanAndRange } from '../sweep.js';
import { jobList, jobMetrics } from './jobs.js';

const DEFAULT_TRAINING = {
  environment: { map: 'ypacarai', observation: { channel: 'knowledge' }, reward: { c1: 10, c2: 0, c3: 100 } },
  network: { architecture: 'egocentric' },
  learner: { reward_scale: 0.01 },
  episodes: 300,
  eval: { every: 50, episodes: 5 },
};

// Two settings of the paper's Table 3 over two seeds, short enough to watch, the points
// compared with the lawn mower once trained (configs/sweep/paper-table3.json is the full one).
const DEFAULT_SWEEP = {
  base: { ...DEFAULT_TRAINING, episodes: 150, eval: { every: 25, episodes: 3 } },
  grid: { 'environment.reward.c3': [25, 100], 'environment.seed': [0, 1] },
  evaluate: {
    seed: 11,
    evaluation: { sds_sets: [[0.007, 0.02, 0.056, 0.091]], planners: ['lawnmower'], episodes: 20 },
  },
};

// Several training runs on one chart each: every run's greedy wRMSE and training return,
// and their mean with a band (the range over the runs), as MLflow users compare seeds;
// each run by its name; the settings in which they differ side by side. view: {smooth (a
// moving mean's width, 0: none), log (error axis in powers of ten)}.
async function overlayRuns(runs, boxes, view) {
  const loaded = await Promise.all(
    runs.map(async (r) => ({ ...r, ...(await jobMetrics(r.id)), job: await api('GET', `/jobs/${r.id}`) })),
  );
  const curve = (rows, key, smooth) => {
    const y = rows.map((m) => m[key]);
    return { x: rows.map((m) => m.episode), y: smooth > 1 ? movingMean(y, smooth) : y };
  };
  const chart = (box, title, axis, pick, log) => {
    const curves = loaded
      .map((r) => ({ label: r.name || r.id.slice(0, 8), ...pick(r) }))
      .filter((c) => c.x.length);
    const mean = curves.length > 1 ? [{ label: 'mean', width: 2.5, ...meanAndRange(curves) }] : [];
    plotIn(box, { title, xLabel: 'episode', axes: axis, sync: 'overlay', log, series: [...mean, ...curves] });
  };
  const smoothText = view.smooth > 1 ? `, moving mean of ${view.smooth}` : '';
  chart(
    boxes.evaluation,
    `greedy evaluation, ${loaded.length} runs: weighted peak RMSE at 100% (mean, band: range over the runs${smoothText})`,
    { error: 'wRMSE peaks' },
    (r) => curve(r.evaluations, 'wrmse_peaks_100', view.smooth),
    view.log,
  );
  chart(
    boxes.training,
    `training return, ${loaded.length} runs${smoothText || ', per episode'}`,
    { return: 'return' },
    (r) => curve(r.train, 'return', view.smooth),
    false,
  );
  boxes.settings.replaceChildren(differingSettings(loaded));
}

// The settings in which the runs differ, one column per run (all the same: said so).
function differingSettings(runs) {
  const flat = (v, key = '', out = {}) => {
    if (v && typeof v === 'object' && !Array.isArray(v))
      for (const [k, sub] of Object.entries(v)) flat(sub, key ? `${key}.${k}` : k, out);
    else out[key] = JSON.stringify(v);
    return out;
  };
  const settings = runs.map((r) => flat(r.job.spec));
  const keys = [...new Set(settings.flatMap((s) => Object.keys(s)))].sort();
  const differ = keys.filter((k) => new Set(settings.map((s) => s[k] ?? '(default)')).size > 1);
  if (runs.length > 1 && !differ.length)
    return el('p', {
      class: 'muted',
      text: 'These runs have the same settings (they differ by chance only).',
    });
  const shown = runs.length > 1 ? differ : keys;
  return el(
    'table',
    { id: 'runs-settings', tabindex: '0', 'aria-label': 'the settings of the overlaid runs' },
    el(
      'thead',
      {},
      el(
        'tr',
        {},
        el('th', { text: runs.length > 1 ? 'setting (where they differ)' : 'setting' }),
        ...runs.map((r) => el('th', { text: r.name || r.id })),
      ),
    ),
    el(
      'tbody',
      {},
      ...shown.map((k) =>
        el('tr', {}, el('td', { text: k }), ...settings.map((s) => el('td', { text: s[k] ?? '(default)' }))),
      ),
    ),
  );
}

// Before a run is sent: the ones that cannot learn (the server refuses them too), in words.
function cannotLearn(c) {
  const starts = c.learning_starts ?? 100;
  if (c.episodes !== undefined && c.episodes <= starts)
    return `Episodes: ${c.episodes} is not more than the episodes before learning starts (learning_starts: ${starts}): the network would never be updated. Give more episodes or an earlier learning_starts.`;
  const batch = c.batch_size ?? 128;
  const capacity = c.replay?.capacity ?? 1000000;
  if (batch > capacity)
    return `Batch size ${batch} is more than the replay's capacity (${capacity}): no batch could be drawn.`;
  return '';
}

// The lakes a "many lakes" run trains on: both built-in maps and generated lakes (never the
// hold-out ones), 2 to 8 vehicles an episode, as configs/train/any-lake.json.
const MANY_LAKES = {
  maps: ['ypacarai', 'acoruna'],
  generated_fraction: 0.4,
  generated_count: 100000,
  agents: [2, 8],
};

// The common settings as a form over the JSON config: each field writes its key into the
// JSON (the advanced option, below), and the JSON's values show in the fields.
function trainingForm(text, maps) {
  const map = el(
    'select',
    { id: 'train-map' },
    el('option', { value: '*lakes', text: 'many lakes (built-in and generated)' }),
    ...maps.map((m) => el('option', { value: m.name, text: m.title || m.name })),
  );
  const episodes = el('input', { id: 'train-episodes', type: 'number', min: '1', step: '1' });
  const network = el(
    'select',
    { id: 'train-network' },
    el('option', { value: 'egocentric', text: 'egocentric (one map)' }),
    el('option', { value: 'foveated', text: 'foveated (any map)' }),
    el('option', { value: 'foveated-clock', text: 'foveated + budget left (any map)' }),
    el('option', { value: 'foveated-sigma', text: 'foveated + model uncertainty (any map)' }),
  );
  const rate = el('input', { id: 'train-rate', type: 'number', min: '0', max: '1', step: 'any' });
  const seed = el('input', { id: 'train-seed', type: 'number', min: '0', step: '1' });
  const config = () => JSON.parse(text.value);
  const show = () => {
    let c;
    try {
      c = config();
    } catch {
      return;
    } // being edited: the fields wait for valid JSON
    map.value = c.lakes ? '*lakes' : c.environment?.map || 'ypacarai';
    episodes.value = c.episodes ?? '';
    network.value = c.network?.architecture || 'egocentric';
    rate.value = c.learner?.learning_rate ?? 0.0001;
    seed.value = c.environment?.seed ?? 0;
    // The egocentric network sees one map's whole grid: many lakes need the foveated one.
    network.querySelector('option[value="egocentric"]').disabled = map.value === '*lakes';
  };
  const write = () => {
    let c;
    try {
      c = config();
    } catch (e) {
      showError(`the training config is not valid JSON (${e.message}): fix it below or reload the page`);
      return;
    }
    c.environment = c.environment || {};
    c.network = c.network || {};
    c.learner = c.learner || {};
    if (map.value === '*lakes') {
      c.lakes = c.lakes || MANY_LAKES;
      // Many lakes need a map-agnostic network: the chosen one if it is, else the foveated one.
      c.network.architecture = network.value.startsWith('foveated') ? network.value : 'foveated';
    } else {
      delete c.lakes;
      c.environment.map = map.value;
      c.network.architecture = network.value;
    }
    if (episodes.value !== '') c.episodes = Number(episodes.value);
    if (rate.value !== '') c.learner.learning_rate = Number(rate.value);
    if (seed.value !== '') {
      c.environment.seed = Number(seed.value);
      c.learner.seed = Number(seed.value);
    }
    text.value = JSON.stringify(c, null, 2);
    show();
  };
  // Said as soon as the settings cannot learn, before anything is sent.
  const warning = el('p', { id: 'train-warning', class: 'field-error', role: 'alert', hidden: true });
  const warn = () => {
    let c;
    try {
      c = config();
    } catch {
      return;
    }
    warning.textContent = cannotLearn(c);
    warning.hidden = !warning.textContent;
  };
  for (const field of [map, episodes, network, rate, seed]) field.addEventListener('change', write);
  for (const field of [map, episodes, network, rate, seed]) field.addEventListener('change', warn);
  text.addEventListener('change', show);
  text.addEventListener('change', warn);
  show();
  const box = el(
    'div',
    {},
    el(
      'div',
      { class: 'controls', id: 'training-form' },
      el('label', {}, 'Lakes ', map),
      el('label', {}, 'Episodes ', episodes),
      el('label', {}, 'Network ', network),
      el('label', {}, 'Learning rate ', rate),
      el('label', {}, 'Seed ', seed),
    ),
  );
  box.warn = warn;
  box.warning = warning; // shown under the Start button: a banner above it would move it
  return box;
}

export async function trainingView(box) {
  const text = el('textarea', { id: 'training-config' });
  text.value = JSON.stringify(DEFAULT_TRAINING, null, 2);
  const form = trainingForm(text, (await api('GET', '/maps')).items);
  const sweep = el('textarea', { id: 'sweep-config', 'aria-label': 'the sweep (JSON)' });
  sweep.value = JSON.stringify(DEFAULT_SWEEP, null, 2);
  const trainJobs = jobList('train', true);
  const sweepJobs = jobList('sweep');
  await Promise.all([trainJobs.ready, sweepJobs.ready]);
  const boxes = {
    evaluation: el('div', { id: 'runs-eval' }),
    training: el('div', { id: 'runs-return' }),
    settings: el('div', { id: 'runs-settings-box', class: 'table-scroll' }),
  };
  // TensorBoard's and W&B's habits: a smoothing width and a log scale for the curves.
  const smooth = el(
    'select',
    { id: 'runs-smooth', 'aria-label': 'smoothing' },
    ...[
      [0, 'none'],
      [5, '5 episodes'],
      [25, '25 episodes'],
      [100, '100 episodes'],
    ].map(([v, t]) => el('option', { value: String(v), text: t })),
  );
  smooth.value = '25';
  const log = el('input', { type: 'checkbox', id: 'runs-log' });
  const overlayError = fieldError('overlay-error');
  let picked = [];
  const overlay = async () => {
    picked = [...trainJobs.querySelectorAll('.overlay-pick:checked')].map((c) => ({
      id: c.value,
      name: c.dataset.name,
    }));
    if (!picked.length)
      refuse(overlayError, 'check the runs to overlay first (the boxes in the overlay column)');
    await overlayRuns(picked, boxes, { smooth: Number(smooth.value), log: log.checked });
  };
  const redraw = act(async () => {
    if (picked.length) await overlayRuns(picked, boxes, { smooth: Number(smooth.value), log: log.checked });
  }, overlayError);
  smooth.addEventListener('change', redraw);
  log.addEventListener('change', redraw);
  const trainError = fieldError('train-error');
  const sweepError = fieldError('sweep-error');
  const runName = el('input', { id: 'train-name', maxlength: '80', placeholder: 'e.g. c3=100 seed 1' });
  const submit = (type, area, where) => async () => {
    let spec;
    try {
      spec = JSON.parse(area.value);
    } catch (e) {
      refuse(where, `the ${type === 'sweep' ? 'sweep' : 'training config'} is not valid JSON: ${e.message}`);
    }
    if (type === 'train' && cannotLearn(spec)) {
      form.warn(); // the reason, said under the button
      refuse(where, 'Not sent: this run cannot learn (the warning above says why).');
    }
    const name = type === 'train' ? runName.value.trim() : '';
    const job = await api(
      'POST',
      '/jobs',
      { type, spec, ...(name ? { name } : {}) },
      {
        errorsIn: where,
        fields: { 'spec.episodes': 'Episodes', 'spec.batch_size': 'Batch size', name: 'Run name' },
      },
    );
    location.hash = `#/jobs/${job.id}`;
  };
  box.replaceChildren(
    el('h2', { text: 'Train the Double DQN' }),
    form,
    el(
      'details',
      { id: 'training-advanced' },
      el('summary', { text: 'Advanced: the whole training config (JSON)' }),
      el('p', {
        class: 'muted',
        text: 'As configs/train/*.json; the fields above write into it, and unknown keys are refused by name.',
      }),
      text,
    ),
    el(
      'div',
      { class: 'controls' },
      el('label', {}, 'Run name ', runName),
      el('button', {
        id: 'train-submit',
        onclick: act(submit('train', text, trainError), trainError),
        text: 'Start training',
      }),
    ),
    form.warning,
    trainError,
    el('h2', { text: 'Training jobs' }),
    trainJobs,
    el(
      'div',
      { class: 'controls' },
      el('button', {
        id: 'overlay-runs',
        onclick: act(overlay, overlayError),
        text: 'Overlay the checked runs',
      }),
      el('label', {}, 'Smoothing ', smooth),
      el('label', {}, log, ' log scale (errors)'),
    ),
    overlayError,
    el('div', { class: 'row' }, boxes.evaluation, boxes.training),
    boxes.settings,
    el('h2', { text: 'Sweep several trainings' }),
    el('p', {
      class: 'muted',
      text: 'A base config and a grid of "dotted.key": [values] (seeds as an axis), as lakewatch train --sweep reads it; an optional "evaluate" section compares every point\'s policy with the heuristics it names, in one table.',
    }),
    sweep,
    el(
      'div',
      {},
      el('button', {
        id: 'sweep-submit',
        onclick: act(submit('sweep', sweep, sweepError), sweepError),
        text: 'Start sweep',
      }),
    ),
    sweepError,
    el('h2', { text: 'Sweep jobs' }),
    sweepJobs,
  );
}
