// Training: a form for the common settings (the JSON config as the advanced option), the
// training jobs with several runs overlaid on one chart, and sweeps.
import { api, act, showError } from '../api.js';
import { el } from '../dom.js';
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
// and their mean with a band (the range over the runs), as MLflow users compare seeds.
async function overlayRuns(ids, evalBox, returnBox) {
  const runs = await Promise.all(ids.map(async (id) => ({ id, ...(await jobMetrics(id)) })));
  const curve = (rows, key, smooth) => {
    const y = rows.map((m) => m[key]);
    return { x: rows.map((m) => m.episode), y: smooth ? movingMean(y, smooth) : y };
  };
  const chart = (box, title, axis, pick) => {
    const curves = runs.map((r) => ({ label: r.id.slice(0, 8), ...pick(r) })).filter((c) => c.x.length);
    const mean = curves.length > 1 ? [{ label: 'mean', width: 2.5, ...meanAndRange(curves) }] : [];
    plotIn(box, { title, xLabel: 'episode', axes: axis, sync: 'overlay', series: [...mean, ...curves] });
  };
  chart(
    evalBox,
    `greedy evaluation, ${runs.length} runs: weighted peak RMSE at 100% (mean, band: range over the runs)`,
    { error: 'wRMSE peaks' },
    (r) => curve(r.evaluations, 'wrmse_peaks_100', 0),
  );
  chart(
    returnBox,
    `training return, ${runs.length} runs (moving mean of 25 episodes)`,
    { return: 'return' },
    (r) => curve(r.train, 'return', 25),
  );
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
  for (const field of [map, episodes, network, rate, seed]) field.addEventListener('change', write);
  text.addEventListener('change', show);
  show();
  return el(
    'div',
    { class: 'controls', id: 'training-form' },
    el('label', {}, 'Lakes ', map),
    el('label', {}, 'Episodes ', episodes),
    el('label', {}, 'Network ', network),
    el('label', {}, 'Learning rate ', rate),
    el('label', {}, 'Seed ', seed),
  );
}

export async function trainingView(box) {
  const text = el('textarea', { id: 'training-config' });
  text.value = JSON.stringify(DEFAULT_TRAINING, null, 2);
  const form = trainingForm(text, (await api('GET', '/maps')).items);
  const sweep = el('textarea', { id: 'sweep-config', 'aria-label': 'the sweep (JSON)' });
  sweep.value = JSON.stringify(DEFAULT_SWEEP, null, 2);
  const trainJobs = await jobList('train', true);
  const runsEval = el('div', { id: 'runs-eval' });
  const runsReturn = el('div', { id: 'runs-return' });
  const overlay = async () => {
    const ids = [...trainJobs.querySelectorAll('.overlay-pick:checked')].map((c) => c.value);
    if (!ids.length) {
      showError('check the runs to overlay first');
      throw new Error('no runs checked');
    }
    await overlayRuns(ids, runsEval, runsReturn);
  };
  const submit = (type, area) => async () => {
    let spec;
    try {
      spec = JSON.parse(area.value);
    } catch (e) {
      showError(`the ${type === 'sweep' ? 'sweep' : 'training config'} is not valid JSON: ${e.message}`);
      return;
    }
    const job = await api('POST', '/jobs', { type, spec });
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
      {},
      el('button', { id: 'train-submit', onclick: act(submit('train', text)), text: 'Start training' }),
    ),
    el('h2', { text: 'Training jobs' }),
    trainJobs,
    el(
      'div',
      { class: 'controls' },
      el('button', { id: 'overlay-runs', onclick: act(overlay), text: 'Overlay the checked runs' }),
    ),
    el('div', { class: 'row' }, runsEval, runsReturn),
    el('h2', { text: 'Sweep several trainings' }),
    el('p', {
      class: 'muted',
      text: 'A base config and a grid of "dotted.key": [values] (seeds as an axis), as lakewatch train --sweep reads it; an optional "evaluate" section compares every point\'s policy with the heuristics it names, in one table.',
    }),
    sweep,
    el(
      'div',
      {},
      el('button', { id: 'sweep-submit', onclick: act(submit('sweep', sweep)), text: 'Start sweep' }),
    ),
    el('h2', { text: 'Sweep jobs' }),
    await jobList('sweep'),
  );
}
