// The Lakewatch dashboard: missions (create, inspect step by step, compare planners),
// training jobs and evaluation jobs, all through the server's REST API and WebSocket
// streams. Plain ES modules, no framework; the URL (hash) holds the view and its state,
// so every view can be linked to, a mission at a given step included.
import { lineChart, boxChart } from './chart.js';
import { settingsOf, describeValues, movingMean, meanAndRange } from './sweep.js';
import { MissionMap } from './mapview.js';
import { PlanningMap } from './fieldplan.js';
import { outlineFromText, mapNameOf } from './outline.js';

const PRESETS = {
  'Combination 1': [0.007, 0.020, 0.056, 0.091],
  'Combination 2': [0.213, 0.381, 0.130, 0.197],
  'Combination 3': [0.007, 0.020, 0.213, 0.130],
  'A Coruña': [0.008, 0.030, 0.095, 0.170],
};
const PLANNERS = ['ddqn', 'lawnmower', 'random', 'pso'];
const LAYERS = ['truth', 'mean', 'uncertainty', 'knowledge', 'redundancy'];
const view = document.getElementById('view');
let server = { websocket_port: 0 };
// The server's token, when it needs one: kept for this browser session only.
let token = sessionStorage.getItem('lakewatch-token') || '';
let cleanup = [];  // what the current view must stop when the user leaves it

// ---- plumbing -------------------------------------------------------------------------

const el = (tag, attrs = {}, ...children) => {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k.startsWith('on')) e.addEventListener(k.slice(2), v);
    else if (k === 'text') e.textContent = v;
    else if (v !== false && v !== undefined) e.setAttribute(k, v === true ? '' : v);
  }
  for (const c of children) if (c !== null && c !== undefined) e.append(c);
  return e;
};

// Children to append, without the ones left out (replaceChildren would write "null").
const present = (...children) => children.filter((c) => c !== null && c !== undefined);

function showError(message) {
  const box = document.getElementById('error');
  box.textContent = message;
  box.hidden = !message;
}

// A GET whose failure is not the user's business (an optional panel): null instead of an error.
async function quietGet(path) {
  const res = await fetch(`/api/v1${path}`, { headers: token ? { Authorization: `Bearer ${token}` } : {} }).catch(() => null);
  return res && res.ok ? res.json() : null;
}

// Every API error is shown in words: "409 conflict: mission m-... is finished".
async function api(method, path, body) {
  let res;
  try {
    const headers = body === undefined ? {} : { 'Content-Type': 'application/json' };
    if (token) headers.Authorization = `Bearer ${token}`;
    res = await fetch(`/api/v1${path}`, {
      method,
      headers,
      body: body === undefined ? (method === 'GET' ? undefined : '{}') : JSON.stringify(body),
    });
  } catch (e) {
    showError(`cannot reach the server: ${e.message}`);
    throw e;
  }
  const text = await res.text();
  let data = null;
  try { data = text ? JSON.parse(text) : null; } catch { data = null; }
  if (!res.ok) {
    const message = data && data.message ? `${res.status} ${data.error_code}: ${data.message}` : `${res.status}: ${text.slice(0, 200)}`;
    showError(message);
    if (res.status === 401) signInView(message);
    throw new Error(message);
  }
  showError('');
  return data;
}

// A click handler for work that may fail: api() has shown the error already.
const act = (work) => () => { work().catch(() => {}); };

function route() {
  const [path, query = ''] = location.hash.replace(/^#/, '').split('?');
  return { parts: path.split('/').filter(Boolean), params: new URLSearchParams(query) };
}

// Changes the URL without reloading the view (the slider's step, the layers).
function setParams(params) {
  const { parts } = route();
  history.replaceState(null, '', `#/${parts.join('/')}?${params.toString()}`);
}

function subscribe(topic, onMessage) {
  if (!server.websocket_port) return () => {};
  // Browsers cannot set headers on an upgrade: the token rides as a subprotocol.
  // On the page's own origin when the server names a path for it (a proxy forwards it),
  // else on the WebSocket port; wss under https, as a browser allows no mixed content.
  const secure = location.protocol === 'https:';
  const base = server.websocket_path ? `${secure ? 'wss' : 'ws'}://${location.host}${server.websocket_path}`
    : `${secure || server.websocket_tls ? 'wss' : 'ws'}://${location.hostname}:${server.websocket_port}`;
  let ws = null;
  let next = 0;  // the first step not yet seen
  let ended = false;
  const open = () => {
    const from = topic.startsWith('missions/') && next > 0 ? `?from=${next}` : '';
    ws = new WebSocket(`${base}/${topic}${from}`, token ? [`bearer.${token}`] : []);
    ws.onmessage = (e) => {
      const message = JSON.parse(e.data);
      if (message.type === 'step') next = message.t + 1;
      onMessage(message);
    };
    ws.onerror = () => showError(`the live stream of ${topic} failed; reload to retry`);
    // A subscriber that fell too far behind is closed with 1013 ("try again later"): it
    // comes back for the steps it has not seen.
    ws.onclose = (e) => { if (!ended && e.code === 1013) setTimeout(open, 1000); };
  };
  open();
  return () => { ended = true; ws.close(); };
}

const fmt = (v, d = 4) => (v === undefined || v === null ? '–' : Number(v).toFixed(d));
const frameUrl = (id, step, layer, paths, size = '380x580') =>
  `/api/v1/missions/${id}/frames/${step}/${layer}${paths ? '+trajectories' : ''}.png?size=${size}`;

// ---- missions ---------------------------------------------------------------------------

function fleetEditor(initial) {
  const box = el('div', { class: 'panel', id: 'fleet' });
  const rows = el('tbody');
  const add = (sd) => {
    const tr = el('tr', {},
      el('td', { text: `agent ${rows.children.length}` }),
      el('td', {}, el('input', { class: 'sd', type: 'number', step: '0.001', min: '0.005', max: '0.5', value: sd })),
      el('td', {}, el('button', { type: 'button', onclick: () => { tr.remove(); } , text: 'remove' })));
    rows.append(tr);
  };
  const set = (sds) => { rows.replaceChildren(); sds.forEach(add); };
  set(initial);
  const presets = el('div', { class: 'controls' }, 'Presets:',
    ...Object.entries(PRESETS).map(([name, sds]) => el('button', { type: 'button', 'data-preset': name, onclick: () => set(sds), text: name })),
    el('button', { type: 'button', onclick: () => add(0.05), text: '+ agent' }));
  box.append(el('h3', { text: 'Fleet (sensor SD per vehicle)' }), presets, el('table', {}, rows));
  box.values = () => [...rows.querySelectorAll('input')].map((i) => Number(i.value));
  return box;
}

async function mapOptions() {
  const maps = await api('GET', '/maps');
  return maps.items.map((m) => el('option', { value: m.name, text: m.title || m.name }));
}

// The vehicles of a field mission: name, sensor SD and start cell, one row each; starts
// default to the map's deployment cells, and a click on the planning map places the
// vehicle whose "place" button was pressed (else the next one not placed by a click).
function fieldFleetEditor() {
  const rows = el('tbody', { id: 'field-vehicles' });
  let armed = null;
  const add = (name, sd, cell) => {
    const tr = el('tr', {},
      el('td', {}, el('input', { class: 'name', value: name, size: '8' })),
      el('td', {}, el('input', { class: 'sd', type: 'number', step: '0.001', min: '0.005', max: '0.5', value: sd })),
      el('td', {}, el('input', { class: 'row', type: 'number', min: '0', value: cell ? cell[0] : '' })),
      el('td', {}, el('input', { class: 'col', type: 'number', min: '0', value: cell ? cell[1] : '' })),
      el('td', {}, el('button', { type: 'button', class: 'place', onclick: () => { armed = tr; }, text: 'place on map' }),
        el('button', { type: 'button', onclick: () => { tr.remove(); box.changed(); }, text: 'remove' })));
    rows.append(tr);
  };
  const box = el('div', { class: 'panel' }, el('h3', { text: 'Vehicles (name, sensor SD, start cell)' }),
    el('table', {}, el('thead', {}, el('tr', {}, ...['name', 'SD', 'row', 'col', ''].map((h) => el('th', { text: h })))), rows),
    el('button', { type: 'button', onclick: () => add(`asv-${rows.children.length}`, 0.05, null), text: '+ vehicle' }));
  box.changed = () => {};
  box.reset = (cells, count = Math.min(4, cells.length)) => {
    rows.replaceChildren();
    for (let i = 0; i < count; ++i) add(`asv-${i}`, PRESETS['Combination 1'][i % 4], cells[i]);
    armed = null;
  };
  // The row a click places: the armed one, else the first not yet placed by a click.
  box.target = () => armed || [...rows.children].find((tr) => !tr.dataset.placed) || null;
  box.place = (tr, cell, centre) => {
    tr.querySelector('.row').value = cell[0];
    tr.querySelector('.col').value = cell[1];
    tr.dataset.placed = '1';
    tr.dataset.lon = centre[0];
    tr.dataset.lat = centre[1];
    armed = null;
    box.changed();
  };
  box.starts = () => [...rows.children].map((tr) => ({ name: tr.querySelector('.name').value, lon: tr.dataset.lon && Number(tr.dataset.lon), lat: tr.dataset.lat && Number(tr.dataset.lat) }))
    .map((s) => (s.lon === '' || s.lon === undefined ? { name: s.name } : s));
  box.values = () => [...rows.children].map((tr) => ({
    name: tr.querySelector('.name').value,
    sd: Number(tr.querySelector('.sd').value),
    start: { cell: [Number(tr.querySelector('.row').value), Number(tr.querySelector('.col').value)] },
  }));
  return box;
}

// The policy "ddqn" plans with (the default one) and the maps it fits: the planner menu
// never offers ddqn on a map that policy would refuse, and says which policy it is.
async function defaultPolicy() {
  const policies = await api('GET', '/policies');
  return policies.items.find((p) => p.default) || null;
}
function fitsMap(policy, mapName) {
  return !!policy && (policy.network?.map_agnostic || (policy.maps || []).includes(mapName));
}
function plannerMenu(id, mapSelect, policy) {
  const menu = el('select', { id }, ...PLANNERS.map((p) => el('option', { value: p, text: p })));
  const note = el('span', { class: 'muted', id: `${id}-policy` });
  const update = () => {
    const ddqn = menu.querySelector('option[value="ddqn"]');
    const fits = fitsMap(policy, mapSelect.value);
    ddqn.disabled = !fits;
    ddqn.textContent = fits ? 'ddqn' : 'ddqn (no policy for this map)';
    if (!fits && menu.value === 'ddqn') menu.value = 'random';
    note.textContent = !policy ? 'no trained policy: ddqn is off'
      : menu.value !== 'ddqn' ? ''
      : `ddqn plans with ${policy.name} (${policy.network?.map_agnostic ? 'any map' : `maps: ${(policy.maps || []).join(', ')}`})`;
  };
  mapSelect.addEventListener('change', update);
  menu.addEventListener('change', update);
  menu.note = note;
  menu.update = update;
  return menu;
}

async function missionsView() {
  const fleet = fleetEditor(PRESETS['Combination 1']);
  const map = el('select', { id: 'map' }, ...(await mapOptions()));
  map.value = 'ypacarai';
  const policy = await defaultPolicy();
  const planner = plannerMenu('planner', map, policy);
  planner.update();
  const seed = el('input', { id: 'seed', type: 'number', min: '0', value: '3' });
  const create = async (run) => {
    const m = await api('POST', '/missions', { map: map.value, planner: planner.value, seed: Number(seed.value), sds: fleet.values() });
    if (run) await api('POST', `/missions/${m.id}/run`, { step_delay_ms: 100 });
    location.hash = `#/missions/${m.id}?step=0&layers=mean&paths=1&follow=1`;
  };
  // A field mission: no simulation; the vehicles' readings arrive through the API. Its lake
  // is a built-in map or an outline file, previewed on the planning map as the server will
  // rasterize it; clicks on the map place the vehicles' starts.
  const fieldMap = el('select', { id: 'field-map' }, ...(await mapOptions()));
  fieldMap.value = 'ypacarai';
  const fieldPlanner = plannerMenu('field-planner', fieldMap, policy);
  fieldPlanner.update();
  const budget = el('input', { id: 'field-budget', type: 'number', min: '1', value: '100' });
  const vehicles = fieldFleetEditor();
  const outlineFile = el('input', { id: 'field-outline', type: 'file', accept: '.geojson,.json,.kml,.plan' });
  const cellSize = el('input', { id: 'field-cell-size', type: 'number', min: '1', step: '1', value: '100' });
  const previewText = el('span', { id: 'field-preview', class: 'muted' });
  const planBox = el('div', { id: 'field-map-view', class: 'geo-map' });
  let upload = null;  // the outline's map upload, or null: the built-in map chosen
  const lake = () => (upload ? { ...upload, cell_size_m: Number(cellSize.value) } : fieldMap.value);
  const planning = new PlanningMap(planBox, server.tiles || '', (lon, lat) => act(async () => {
    const tr = vehicles.target();
    if (!tr) {
      showError('every vehicle is placed: press a vehicle\'s "place on map" to move it, or add one (+ vehicle)');
      throw new Error('no vehicle to place');
    }
    const name = tr.querySelector('.name').value;
    const p = (await api('POST', '/maps/preview', { map: lake(), points: [[lon, lat]] })).points[0];
    if (p.problem) {
      showError(`${name}: ${p.problem}`);
      throw new Error(p.problem);
    }
    vehicles.place(tr, p.cell, p.centre);
  })());
  vehicles.changed = () => planning.showStarts(vehicles.starts());
  const preview = async (resetStarts) => {
    const answer = await api('POST', '/maps/preview', { map: lake() });
    const size = answer.georeference ? `${Math.round(answer.georeference.cell_size_m)} m cells` : 'no georeference';
    previewText.textContent = `${answer.name}: ${answer.rows} × ${answer.cols} grid, ${size}, ${answer.water_cells} water cells`;
    planning.showLake(answer.cells);
    if (resetStarts) vehicles.reset(answer.deployment_cells || [], upload ? 2 : undefined);
    vehicles.changed();
  };
  fieldMap.addEventListener('change', act(async () => { upload = null; outlineFile.value = ''; await preview(true); }));
  cellSize.addEventListener('change', act(() => preview(!!upload)));
  outlineFile.addEventListener('change', act(async () => {
    const file = outlineFile.files[0];
    if (!file) return;
    let geojson;
    try {
      geojson = outlineFromText(file.name, await file.text());
    } catch (e) {
      showError(e.message);
      throw e;
    }
    upload = { name: mapNameOf(file.name), geojson };
    await preview(true);
  }));
  const createField = async () => {
    const m = await api('POST', '/missions', { mode: 'field', map: lake(), planner: fieldPlanner.value, budget: Number(budget.value), vehicles: vehicles.values() });
    location.hash = `#/missions/${m.id}?step=0&layers=mean,uncertainty&paths=1&follow=1`;
  };
  const list = el('tbody');
  const missions = await api('GET', '/missions?limit=50');
  for (const m of missions.items.reverse().slice(0, 10))
    list.append(el('tr', {}, el('td', {}, el('a', { href: `#/missions/${m.id}?step=0`, text: m.id })),
      el('td', { text: m.spec.mode === 'field' ? `${m.spec.planner} (field)` : m.spec.planner }), el('td', { text: m.spec.map }), el('td', { text: m.spec.seed }),
      el('td', { text: m.state }), el('td', { text: m.t })));
  // What is there first (the missions and jobs of the lists' first page, latest first), then
  // the forms to make more.
  view.replaceChildren(
    el('section', {}, el('h2', { text: 'Missions' }),
      el('table', { id: 'missions' }, el('thead', {}, el('tr', {}, ...['id', 'planner', 'map', 'seed', 'state', 'step'].map((h) => el('th', { text: h })))), list)),
    el('section', {}, el('h2', { text: 'Jobs' }), await jobList(null, false, 10)),
    el('section', {}, el('h2', { text: 'New mission' }),
      el('div', { class: 'controls' }, el('label', {}, 'Map ', map), el('label', {}, 'Planner ', planner), planner.note, el('label', {}, 'Seed ', seed)),
      fleet,
      el('div', { class: 'controls' },
        el('button', { id: 'create', onclick: act(() => create(false)), text: 'Create' }),
        el('button', { id: 'create-run', onclick: act(() => create(true)), text: 'Create and run' }))),
    el('section', {}, el('h2', { text: 'New field mission' }),
      el('p', { class: 'muted', text: 'Real boats: they post their readings to /api/v1/missions/{id}/readings and ask /next for their waypoints (or drive one with lakewatch field-sim).' }),
      el('div', { class: 'controls' }, el('label', {}, 'Map ', fieldMap), el('label', {}, 'or an outline (GeoJSON, KML, QGroundControl .plan) ', outlineFile),
        el('label', {}, 'cell size (m) ', cellSize)),
      el('div', { class: 'controls' }, previewText),
      planBox,
      el('div', { class: 'controls' }, el('label', {}, 'Planner ', fieldPlanner), fieldPlanner.note, el('label', {}, 'Budget (cells) ', budget)),
      vehicles,
      el('div', { class: 'controls' }, el('button', { id: 'create-field', onclick: act(createField), text: 'Create field mission' }))));
  cleanup.push(() => planning.remove());
  planning.map.invalidateSize();  // its box is in the page now
  await preview(true);
}

// The inspector: one global step slider drives every panel (frames, agents, metrics).
async function missionView(id, params) {
  let state = await api('GET', `/missions/${id}`);
  let steps = (await api('GET', `/missions/${id}/steps`)).items;
  const field = state.mode === 'field';
  // A field mission has no ground truth: its layers are what the vehicles measured.
  const layersHere = field ? LAYERS.filter((l) => l !== 'truth') : LAYERS;
  let layers = (params.get('layers') || 'mean').split(',').filter((l) => layersHere.includes(l));
  let paths = params.get('paths') !== '0';
  let step = Math.min(Number(params.get('step') || 0), steps.length - 1);
  let follow = params.get('follow') === '1';
  let playing = false, timer = null;

  const slider = el('input', { id: 'step', type: 'range', min: '0', max: String(steps.length - 1), value: String(step) });
  const stepLabel = el('span', { id: 'step-label' });
  const followBox = el('input', { id: 'follow', type: 'checkbox', checked: follow });
  const speed = el('select', { id: 'speed' }, ...[1, 2, 5, 10].map((v) => el('option', { value: v, text: `${v} steps/s` })));
  speed.value = '5';
  const frames = el('div', { class: 'frames', id: 'frames' });
  const agents = el('tbody');
  const canvas = el('canvas', { id: 'metrics-chart', width: 620, height: 220 });
  const r2Canvas = el('canvas', { id: 'r2-chart', width: 620, height: 160, hidden: field });
  const downloads = el('div', { class: 'controls', id: 'downloads' });
  // The map in longitudes and latitudes, when the mission's map has a georeference.
  const geoPanel = el('div', { class: 'panel', id: 'geo-panel', hidden: true });
  const geoBox = el('div', { id: 'geo-map', class: 'geo-map' });
  const geoLayer = el('select', { id: 'geo-layer' }, el('option', { value: 'mean', text: 'GP mean' }), el('option', { value: 'uncertainty', text: 'uncertainty' }));
  let geo = null, geoTracks = null, geoTimer = null, tracksStale = true;
  const drawGeo = () => {
    clearTimeout(geoTimer);  // scrubbing: the map follows once the slider rests
    geoTimer = setTimeout(async () => {
      const [cells, tracks] = await Promise.all([quietGet(`/missions/${id}/map.geojson?step=${step}`),
        tracksStale ? quietGet(`/missions/${id}/trajectories.geojson`) : geoTracks]);
      if (!cells) return;  // no georeference: the panel stays hidden
      if (!geo) {
        geoPanel.hidden = false;
        geo = new MissionMap(geoBox, server.tiles || '');
        cleanup.push(() => geo.remove());
      }
      geoTracks = tracks;
      tracksStale = false;
      geo.showCells(cells, geoLayer.value, geoImage.checked);
      if (tracks) geo.showTracks(tracks, step, paths);
      geo.showWaypoints(field && state.plan && step === steps.length - 1 ? state.plan.vehicles : []);
      geoBox.dataset.step = String(step);
    }, 150);
  };
  const geoImage = el('input', { id: 'geo-image', type: 'checkbox' });
  geoLayer.addEventListener('change', drawGeo);
  geoImage.addEventListener('change', drawGeo);
  geoPanel.append(el('h3', { text: 'On the map (longitude, latitude)' }),
    el('div', { class: 'controls' }, el('label', {}, 'Colour ', geoLayer), el('label', {}, geoImage, ' as one image (a pixel per cell)')), geoBox);

  const draw = () => {
    slider.max = String(steps.length - 1);
    slider.value = String(step);
    stepLabel.textContent = `step ${step} / ${steps.length - 1}`;
    // Panels are kept and only their image changes, so a live step that does not move the
    // slider redraws nothing.
    const wanted = layers.map((layer) => {
      let fig = [...frames.children].find((f) => f.dataset.layer === layer);
      if (!fig) {
        fig = el('figure', { 'data-layer': layer }, el('img', { 'data-layer': layer }),
          el('figcaption', {}, el('span'), ' ', el('a', { text: 'PNG' })));
      }
      const img = fig.querySelector('img'), link = fig.querySelector('a');
      // A field mission's last step is drawn with its current plan: a new plan, a new image.
      const planned = field && state.plan && step === steps.length - 1 ? `&plan=${state.plan.revision}` : '';
      const src = frameUrl(id, step, layer, paths) + planned;
      if (img.getAttribute('src') !== src) {
        img.setAttribute('src', src);
        img.setAttribute('alt', `${layer} at step ${step}`);
      }
      fig.querySelector('span').textContent = `${layer}${paths ? ' + trajectories' : ''}`;
      link.setAttribute('href', frameUrl(id, step, layer, paths, '760x1160'));
      link.setAttribute('download', `${id}-${layer}-step${step}.png`);
      return fig;
    });
    if (wanted.length !== frames.children.length || wanted.some((f, i) => frames.children[i] !== f))
      frames.replaceChildren(...wanted);
    const s = steps[step];
    agents.replaceChildren(...state.agents.map((a, i) => el('tr', {},
      el('td', { text: a.name || `agent ${i}` }), el('td', { text: fmt(a.sd, 3) }),
      el('td', { text: fmt(Math.max(0, state.budget - s.distances[i]), 1) }),
      el('td', { text: fmt(s.rewards[i], 2) }), el('td', { text: a.retired ? 'retired' : s.active[i] ? 'yes' : 'no' }))));
    const t = steps.map((r) => r.t);
    if (field) {
      lineChart(canvas, 'What is known: the GP\'s mean and largest std over the water', [
        { label: 'mean std', x: t, y: steps.map((r) => r.metrics.mean_std) },
        { label: 'max std', x: t, y: steps.map((r) => r.metrics.max_std) },
      ], step);
      document.getElementById('metric-now').textContent =
        `${s.metrics.readings} readings · mean std ${fmt(s.metrics.mean_std)} · max std ${fmt(s.metrics.max_std)}`;
      drawField();
    } else {
      // Errors on one axis, R² (which may be negative) on its own.
      lineChart(canvas, 'RMSE and weighted peak RMSE over the steps', [
        { label: 'RMSE', x: t, y: steps.map((r) => r.metrics.rmse) },
        { label: 'wRMSE peaks', x: t, y: steps.map((r) => r.metrics.wrmse_peaks) },
      ], step);
      lineChart(r2Canvas, 'R² over the steps', [{ label: 'R²', x: t, y: steps.map((r) => r.metrics.r2) }], step);
      document.getElementById('metric-now').textContent =
        `RMSE ${fmt(s.metrics.rmse)} · wRMSE peaks ${fmt(s.metrics.wrmse_peaks)} · R² ${fmt(s.metrics.r2)}`;
    }
    const p = new URLSearchParams({ step, layers: layers.join(','), paths: paths ? '1' : '0', follow: follow ? '1' : '0' });
    setParams(p);
    drawGeo();
  };
  // Field missions: the next waypoints (the plan the server last answered for the mission
  // as it is now) and each vehicle's last reading, refreshed on every live message.
  const waypoints = el('tbody', { id: 'waypoints' });
  const lastReadings = el('tbody', { id: 'last-readings' });
  const cellText = (p) => (p ? `(${p.cell[0]}, ${p.cell[1]})` : '–');
  const lonLat = (p) => (p && p.lon !== undefined ? `${p.lon.toFixed(5)}, ${p.lat.toFixed(5)}` : '–');
  function drawField() {
    const plan = state.plan;
    waypoints.replaceChildren(...(plan ? plan.vehicles : []).map((v) => el('tr', { 'data-vehicle': v.name },
      el('td', { text: v.name }), el('td', { text: cellText(v.position) }),
      el('td', { text: v.waypoint ? cellText(v.waypoint) : (v.retired ? 'retired' : 'done') }),
      el('td', { text: lonLat(v.waypoint) }), el('td', { text: fmt(v.budget_left, 1) }))));
    if (!plan) waypoints.append(el('tr', {}, el('td', { colspan: '5', class: 'muted', text: 'no plan asked for since the last readings (GET …/next)' })));
    lastReadings.replaceChildren(...state.agents.map((a) => el('tr', { 'data-vehicle': a.name },
      el('td', { text: a.name }),
      el('td', { text: a.last_reading ? fmt(a.last_reading.value, 4) : '–' }),
      el('td', { text: a.last_reading ? String(a.last_reading.time) : '–' }),
      el('td', { text: a.last_reading ? `(${a.last_reading.cell[0]}, ${a.last_reading.cell[1]})` : '–' }))));
  }
  const go = (k, byUser) => {
    step = Math.max(0, Math.min(steps.length - 1, k));
    if (byUser && step !== steps.length - 1) { follow = false; followBox.checked = false; }
    draw();
  };
  slider.addEventListener('input', () => go(Number(slider.value), true));
  followBox.addEventListener('change', () => { follow = followBox.checked; if (follow) go(steps.length - 1); });
  const play = el('button', { id: 'play', text: 'Play' });
  play.addEventListener('click', () => {
    playing = !playing;
    play.textContent = playing ? 'Pause' : 'Play';
    clearInterval(timer);
    if (playing) timer = setInterval(() => {
      if (step >= steps.length - 1) { playing = false; play.textContent = 'Play'; clearInterval(timer); return; }
      go(step + 1, false);
    }, 1000 / Number(speed.value));
  });
  const keys = (e) => {
    if (e.target.tagName === 'INPUT' && e.target.type !== 'range') return;
    if (e.key === 'ArrowRight') { go(step + 1, true); e.preventDefault(); }
    if (e.key === 'ArrowLeft') { go(step - 1, true); e.preventDefault(); }
  };
  document.addEventListener('keydown', keys);
  cleanup.push(() => document.removeEventListener('keydown', keys), () => clearInterval(timer));

  const layerBoxes = el('div', { class: 'controls', id: 'layers' }, 'Layers:',
    ...layersHere.map((l) => el('label', {}, el('input', { type: 'checkbox', value: l, checked: layers.includes(l), onchange: (e) => {
      layers = e.target.checked ? [...layers, l] : layers.filter((x) => x !== l);
      layers = layersHere.filter((x) => layers.includes(x));
      draw();
    } }), ` ${l}`)),
    el('label', {}, el('input', { id: 'paths', type: 'checkbox', checked: paths, onchange: (e) => { paths = e.target.checked; draw(); } }), ' trajectories'));

  downloads.append(...present('Download: ',
    el('a', { href: `/api/v1/missions/${id}/trajectories.geojson`, download: `${id}.geojson`, text: 'trajectories (GeoJSON)' }),
    el('a', { href: `/api/v1/missions/${id}/map.geojson`, download: `${id}-map.geojson`, text: 'map cells, mean and std (GeoJSON)' }),
    field ? el('a', { id: 'readings-csv', href: `/api/v1/missions/${id}/readings.csv`, download: `${id}-readings.csv`, text: 'readings (CSV)' }) : null,
    ...state.agents.map((a, i) => el('a', { href: `/api/v1/missions/${id}/plan?vehicle=${i}`, download: `${id}-vehicle${i}.plan`, text: `vehicle ${i} (.plan)` }))));

  const run = el('button', { id: 'run', text: 'Run to the end', onclick: act(() => api('POST', `/missions/${id}/run`, { step_delay_ms: 100 })) });
  const stop = el('button', { id: 'stop-run', text: 'Stop', title: 'stop a run after the step in progress', onclick: act(() => api('POST', `/missions/${id}/stop`)) });
  const one = el('button', { id: 'step-once', text: 'One step', onclick: act(() => api('POST', `/missions/${id}/step`)) });
  const head = (...names) => el('thead', {}, el('tr', {}, ...names.map((h) => el('th', { text: h }))));
  const fieldPanels = field ? [
    el('div', { class: 'panel' }, el('h3', { text: 'Next waypoints' }),
      el('table', { id: 'waypoints-table' }, head('vehicle', 'at', 'next', 'lon, lat', 'budget left'), waypoints)),
    el('div', { class: 'panel' }, el('h3', { text: 'Last reading per vehicle' }),
      el('table', { id: 'readings-table' }, head('vehicle', 'value', 'time', 'cell'), lastReadings)),
  ] : [];
  view.replaceChildren(
    el('h2', { text: `${field ? 'Field mission' : 'Mission'} ${id} — ${state.spec.planner} on ${state.spec.map}${field ? '' : `, seed ${state.spec.seed}`}` }),
    el('div', { class: 'controls' }, ...present(field ? null : run, field ? null : stop, field ? null : one, play, speed), el('label', {}, followBox, ' follow live'), el('span', { id: 'metric-now', class: 'muted' })),
    el('div', { class: 'controls' }, slider, stepLabel),
    layerBoxes,
    el('div', { class: 'row' }, frames,
      el('div', {}, el('div', { class: 'panel' }, el('h3', { text: field ? 'Vehicles at this step' : 'Agents at this step' }),
        el('table', { id: 'agents' }, head('', 'SD', 'distance left', 'reward', 'active'), agents)),
        ...fieldPanels,
        el('div', { class: 'panel' }, canvas, r2Canvas))),
    geoPanel,
    downloads);
  draw();
  // Live steps: the slider follows them only while "follow live" is on. A field mission
  // also announces new readings and plans: its state is read again (step 0 too, which its
  // vehicles' start readings rewrite).
  cleanup.push(subscribe(`missions/${id}`, async (m) => {
    if (m.type === 'step' && m.t >= steps.length) {
      steps.push(m.step);
      tracksStale = true;
      if (follow) step = steps.length - 1;
      draw();
    }
    if (field && (m.type === 'field' || m.type === 'plan')) {
      tracksStale = true;
      state = await api('GET', `/missions/${id}`);
      if (state.t === 0) steps = (await api('GET', `/missions/${id}/steps`)).items;
      draw();
    }
  }));
}

// ---- compare ------------------------------------------------------------------------------

async function compareView(params) {
  const ids = (params.get('missions') || '').split(',').filter(Boolean);
  if (!ids.length) {
    const fleet = fleetEditor(PRESETS['Combination 1']);
    const seed = el('input', { id: 'compare-seed', type: 'number', value: '3' });
    const checks = PLANNERS.map((p) => el('label', {}, el('input', { type: 'checkbox', value: p, checked: true }), ` ${p}`));
    const start = async () => {
      const chosen = checks.map((c) => c.querySelector('input')).filter((i) => i.checked).map((i) => i.value);
      const made = [];
      for (const p of chosen) {
        const m = await api('POST', '/missions', { planner: p, seed: Number(seed.value), sds: fleet.values() });
        await api('POST', `/missions/${m.id}/run`);
        made.push(m.id);
      }
      location.hash = `#/compare?missions=${made.join(',')}&step=0`;
    };
    view.replaceChildren(el('h2', { text: 'Compare planners on the same episode' }),
      el('div', { class: 'controls' }, el('label', {}, 'Seed ', seed), ...checks), fleet,
      el('button', { id: 'compare-start', onclick: act(start), text: 'Run side by side' }));
    return;
  }
  const all = await Promise.all(ids.map(async (id) => ({ id, state: await api('GET', `/missions/${id}`), steps: [] })));
  const refresh = async () => { for (const m of all) m.steps = (await api('GET', `/missions/${m.id}/steps`)).items; };
  await refresh();
  let step = Number(params.get('step') || 0);
  const longest = () => Math.max(...all.map((m) => m.steps.length)) - 1;
  const slider = el('input', { id: 'step', type: 'range', min: '0', max: String(longest()), value: String(step) });
  const frames = el('div', { class: 'frames', id: 'frames' });
  const canvas = el('canvas', { width: 620, height: 220 });
  const draw = () => {
    slider.max = String(longest());
    frames.replaceChildren(...all.map((m) => {
      const k = Math.min(step, m.steps.length - 1);
      return el('figure', {}, el('img', { src: frameUrl(m.id, k, 'mean', true) }),
        el('figcaption', { text: `${m.state.spec.planner}: step ${k}, RMSE ${fmt(m.steps[k].metrics.rmse)}` }));
    }));
    lineChart(canvas, 'RMSE over the steps', all.map((m) => ({ label: m.state.spec.planner, x: m.steps.map((s) => s.t), y: m.steps.map((s) => s.metrics.rmse) })), step);
    const p = route().params;
    p.set('step', step);
    setParams(p);
  };
  slider.addEventListener('input', () => { step = Number(slider.value); draw(); });
  // Missions still running grow live; the slider stays where the user put it.
  for (const m of all)
    cleanup.push(subscribe(`missions/${m.id}`, (msg) => {
      if (msg.type !== 'step' || msg.t < m.steps.length) return;
      m.steps.push(msg.step);
      draw();
    }));
  view.replaceChildren(el('h2', { text: 'Side by side: one slider for all' }),
    el('div', { class: 'controls' }, slider, el('button', { onclick: act(async () => { await refresh(); draw(); }), text: 'Refresh' })), frames, canvas);
  draw();
}

// ---- jobs (training and evaluations) ---------------------------------------------------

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
  evaluate: { seed: 11, evaluation: { sds_sets: [[0.007, 0.020, 0.056, 0.091]], planners: ['lawnmower'], episodes: 20 } },
};

function progressBar(job) {
  const p = job.progress || {};
  const frac = p.total ? p.done / p.total : 0;
  const bar = el('div', { class: 'progress', role: 'progressbar', 'aria-valuenow': String(p.done || 0), 'aria-valuemax': String(p.total || 0) }, el('div'));
  bar.firstChild.style.width = `${(100 * frac).toFixed(1)}%`;
  const eta = p.eta_s !== undefined ? `, ETA ${Math.round(p.eta_s)} s` : '';
  const rate = p.rate_per_s !== undefined ? `, ${p.rate_per_s.toFixed(2)}/s` : '';
  return el('span', { class: 'controls' }, bar, el('span', { class: 'progress-text', text: `${p.done || 0} / ${p.total || 0}${rate}${eta} — ${job.state}` }));
}

// The jobs of one type (null: every type), newest first, at most `most`; with `pick`, a
// checkbox per job (the runs to overlay).
async function jobList(type, pick = false, most = 100) {
  const jobs = await api('GET', '/jobs?limit=100');
  const body = el('tbody');
  for (const j of jobs.items.filter((x) => type === null || x.type === type).reverse().slice(0, most))
    body.append(el('tr', { 'data-job': j.id }, ...present(pick ? el('td', {}, el('input', { type: 'checkbox', class: 'overlay-pick', value: j.id, 'aria-label': `overlay ${j.id}` })) : null,
      el('td', {}, el('a', { href: `#/jobs/${j.id}`, text: j.id })), type === null ? el('td', { text: j.type }) : null,
      el('td', { text: j.executor === 'slurm' ? `${j.state} (Slurm)` : j.state }), el('td', {}, progressBar(j)))));
  return el('table', { id: `${type || 'all'}-jobs`, class: 'jobs' }, el('thead', {}, el('tr', {}, ...present(pick ? el('th', { text: 'overlay' }) : null, el('th', { text: 'job' }), type === null ? el('th', { text: 'type' }) : null, el('th', { text: 'state' }), el('th', { text: 'progress' })))), body);
}

// Every metric of a job, page by page: {train: [...], evaluations: [...]}.
async function jobMetrics(id) {
  const train = [], evaluations = [];
  let token = '';
  do {
    const page = await api('GET', `/jobs/${id}/metrics?limit=100${token ? `&page_token=${token}` : ''}`);
    for (const item of page.items) (item.body.series === 'eval' ? evaluations : train).push(item.body);
    token = page.next_page_token || '';
  } while (token);
  return { train, evaluations };
}

// Several training runs on one chart each: every run's greedy wRMSE and training return,
// and their mean with a band (the range over the runs), as MLflow users compare seeds.
async function overlayRuns(ids, evalCanvas, returnCanvas) {
  const runs = await Promise.all(ids.map(async (id) => ({ id, ...(await jobMetrics(id)) })));
  const curve = (rows, key, smooth) => {
    const y = rows.map((m) => m[key]);
    return { x: rows.map((m) => m.episode), y: smooth ? movingMean(y, smooth) : y };
  };
  const chart = (canvas, title, pick) => {
    const curves = runs.map((r) => ({ label: r.id.slice(0, 8), ...pick(r) })).filter((c) => c.x.length);
    const mean = curves.length > 1 ? [{ label: 'mean', ...meanAndRange(curves) }] : [];
    lineChart(canvas, title, [...mean, ...curves]);
  };
  chart(evalCanvas, `greedy evaluation, ${runs.length} runs: weighted peak RMSE at 100% (mean, band: range over the runs)`, (r) => curve(r.evaluations, 'wrmse_peaks_100', 0));
  chart(returnCanvas, `training return, ${runs.length} runs (moving mean of 25 episodes)`, (r) => curve(r.train, 'return', 25));
}

async function trainingView() {
  const text = el('textarea', { id: 'training-config' });
  text.value = JSON.stringify(DEFAULT_TRAINING, null, 2);
  const sweep = el('textarea', { id: 'sweep-config' });
  sweep.value = JSON.stringify(DEFAULT_SWEEP, null, 2);
  const trainJobs = await jobList('train', true);
  const runsEval = el('canvas', { id: 'runs-eval', width: 620, height: 240 });
  const runsReturn = el('canvas', { id: 'runs-return', width: 620, height: 240 });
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
    try { spec = JSON.parse(area.value); } catch (e) { showError(`the ${type === 'sweep' ? 'sweep' : 'training config'} is not valid JSON: ${e.message}`); return; }
    const job = await api('POST', '/jobs', { type, spec });
    location.hash = `#/jobs/${job.id}`;
  };
  view.replaceChildren(el('h2', { text: 'Train the Double DQN' }),
    el('p', { class: 'muted', text: 'The training config, as configs/train/*.json (unknown keys are refused by name).' }),
    text, el('div', {}, el('button', { id: 'train-submit', onclick: act(submit('train', text)), text: 'Start training' })),
    el('h2', { text: 'Training jobs' }), trainJobs,
    el('div', { class: 'controls' }, el('button', { id: 'overlay-runs', onclick: act(overlay), text: 'Overlay the checked runs' })),
    el('div', { class: 'row' }, runsEval, runsReturn),
    el('h2', { text: 'Sweep several trainings' }),
    el('p', { class: 'muted', text: 'A base config and a grid of "dotted.key": [values] (seeds as an axis), as lakewatch train --sweep reads it; an optional "evaluate" section compares every point\'s policy with the heuristics it names, in one table.' }),
    sweep, el('div', {}, el('button', { id: 'sweep-submit', onclick: act(submit('sweep', sweep)), text: 'Start sweep' })),
    el('h2', { text: 'Sweep jobs' }), await jobList('sweep'));
}

async function evaluationsView() {
  const map = el('select', { id: 'eval-map' }, ...(await mapOptions()));
  map.value = 'ypacarai';
  const fleets = Object.keys(PRESETS).map((name, i) => el('label', {}, el('input', { type: 'checkbox', value: name, checked: i === 0 }), ` ${name}`));
  const planners = PLANNERS.map((p) => el('label', {}, el('input', { type: 'checkbox', value: p, checked: true }), ` ${p}`));
  const episodes = el('input', { id: 'eval-episodes', type: 'number', min: '1', value: '20' });
  const seed = el('input', { id: 'eval-seed', type: 'number', min: '0', value: '3' });
  const picked = (labels) => labels.map((l) => l.querySelector('input')).filter((i) => i.checked).map((i) => i.value);
  const submit = async () => {
    const spec = { map: map.value, seed: Number(seed.value), evaluation: { sds_sets: picked(fleets).map((n) => PRESETS[n]), planners: picked(planners), episodes: Number(episodes.value) } };
    const job = await api('POST', '/jobs', { type: 'evaluate', spec });
    location.hash = `#/jobs/${job.id}`;
  };
  view.replaceChildren(el('h2', { text: 'Compare planners over many episodes' }),
    el('div', { class: 'controls' }, el('label', {}, 'Map ', map), el('label', {}, 'Episodes ', episodes), el('label', {}, 'Seed ', seed)),
    el('div', { class: 'controls' }, 'Fleets:', ...fleets), el('div', { class: 'controls' }, 'Planners:', ...planners),
    el('button', { id: 'eval-submit', onclick: act(submit), text: 'Start evaluation' }),
    el('h2', { text: 'Evaluation jobs' }), await jobList('evaluate'));
}

// An evaluation's table; a click on a column's header sorts by it (again: the other way).
function resultTable(groups) {
  const body = el('tbody');
  for (const g of groups) {
    const m = g.metrics;
    const cell = (k, d = 4) => el('td', { text: `${fmt(m[k].mean, d)} ± ${fmt(m[k].ci95, d)}`, 'data-value': String(m[k].mean) });
    body.append(el('tr', {}, el('td', { text: g.planner }), el('td', { text: `[${g.sds.join(', ')}]` }),
      cell('rmse_100'), cell('wrmse_peaks_100'), cell('r2_100'), cell('crmse', 3)));
  }
  const headers = ['planner', 'fleet', 'RMSE 100%', 'wRMSE peaks 100%', 'R² 100%', 'CRMSE'].map((h, column) => {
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
  });
  return el('table', { id: 'result-table' }, el('thead', {}, el('tr', {}, ...headers)), body);
}

// A sweep's settings overlaid: each setting's greedy evaluations and training returns, the
// mean over its seeds with their range as a band, and a table of the points.
function drawSweep(job, train, evaluations, evalCanvas, returnCanvas, table) {
  const points = job.result?.points || [];  // every point, each with its state
  const settings = settingsOf(points);
  const curve = (rows, k, key, smooth) => {
    const mine = rows.filter((m) => m.point === k);
    const y = mine.map((m) => m[key]);
    return { x: mine.map((m) => m.episode), y: smooth ? movingMean(y, smooth) : y };
  };
  const overlay = (rows, key, smooth) => settings.map((s) => ({ label: s.label, ...meanAndRange(s.points.map((k) => curve(rows, k, key, smooth)).filter((c) => c.x.length)) }));
  lineChart(evalCanvas, 'greedy evaluation: weighted peak RMSE at 100% (mean, band: range over seeds)', overlay(evaluations, 'wrmse_peaks_100', 0));
  lineChart(returnCanvas, 'training return (moving mean of 25 episodes; mean, band: range over seeds)', overlay(train, 'return', 25));
  const body = el('tbody');
  for (const s of settings)
    for (const k of s.points) {
      const p = points.find((q) => q.point === k);
      body.append(el('tr', { 'data-point': String(k) }, el('td', { text: `point-${k}` }), el('td', { text: s.label }),
        el('td', { text: describeValues(p.values), title: JSON.stringify(p.values) }), el('td', { text: p.state }),
        el('td', { text: p.episodes === undefined ? '–' : String(p.episodes) }),
        el('td', { text: fmt(p.last_eval?.rmse_100) }), el('td', { text: fmt(p.last_eval?.wrmse_peaks_100) })));
    }
  table.replaceChildren(el('h3', { text: 'Points' }), el('table', {}, el('thead', {}, el('tr', {}, ...['point', 'setting', 'values', 'state', 'episodes', 'last eval RMSE 100%', 'wRMSE peaks 100%'].map((h) => el('th', { text: h })))), body));
}

// Where a cluster job is: "on Slurm job 12 (RUNNING), attempt 2".
function clusterText(c) {
  if (!c || !c.slurm_job_id) return ' on Slurm: not submitted yet';
  const why = c.slurm_reason && c.slurm_reason !== 'None' ? `, ${c.slurm_reason}` : '';
  return ` on Slurm job ${c.slurm_job_id} (${c.slurm_state}${why})${c.attempt > 1 ? `, attempt ${c.attempt}` : ''}`;
}

async function jobView(id) {
  let job = await api('GET', `/jobs/${id}`);
  const head = el('div', { id: 'job-progress' });
  const curves = el('canvas', { id: 'train-curves', width: 620, height: 220 });
  const evals = el('canvas', { id: 'eval-curves', width: 620, height: 220 });
  const result = el('div', { id: 'job-result' });
  const artifacts = el('div', { class: 'controls', id: 'artifacts' });
  const logs = el('pre', { id: 'job-logs', class: 'panel' });
  const sweepEval = el('canvas', { id: 'sweep-eval-curves', width: 620, height: 240 });
  const sweepReturn = el('canvas', { id: 'sweep-return-curves', width: 620, height: 240 });
  const sweepPoints = el('div', { id: 'sweep-points' });
  let train = [], evaluations = [];
  const draw = async () => {
    head.replaceChildren(...present(progressBar(job),
      ['PENDING', 'RUNNING'].includes(job.state) ? el('button', { id: 'job-stop', onclick: act(() => api('POST', `/jobs/${id}/stop`)), text: 'Stop' }) : null,
      job.reason ? el('span', { class: 'muted', text: ` reason: ${job.reason}` }) : null,
      job.executor === 'slurm' ? el('span', { id: 'job-executor', class: 'muted', text: clusterText(job.cluster) }) : null));
    if (job.type === 'train') {
      const x = train.map((m) => m.episode);
      lineChart(curves, 'training: return, loss, epsilon (each scaled to its maximum)', ['return', 'loss', 'epsilon'].map((k) => {
        const y = train.map((m) => m[k]);
        const top = Math.max(1e-12, ...y.map(Math.abs));
        return { label: k, x, y: y.map((v) => v / top) };
      }));
      lineChart(evals, 'greedy evaluation: RMSE and weighted peak RMSE at 100%', [
        { label: 'RMSE', x: evaluations.map((m) => m.episode), y: evaluations.map((m) => m.rmse_100) },
        { label: 'wRMSE peaks', x: evaluations.map((m) => m.episode), y: evaluations.map((m) => m.wrmse_peaks_100) }]);
    }
    if (job.type === 'sweep') drawSweep(job, train, evaluations, sweepEval, sweepReturn, sweepPoints);
    const groups = job.type === 'evaluate' ? job.result?.groups : job.result?.evaluation?.groups;
    if (groups) {
      const boxes = el('canvas', { id: 'eval-boxes', width: 620, height: 240 });
      result.replaceChildren(...present(job.type === 'sweep' ? el('h3', { text: 'Every point\'s policy under one protocol' }) : null, resultTable(groups), boxes));
      boxChart(boxes, 'RMSE at 100% per planner and fleet', groups.map((g) => ({ label: `${g.planner}`, values: g.per_episode.rmse_100 })));
    }
    const files = await api('GET', `/jobs/${id}/artifacts`);
    artifacts.replaceChildren('Download: ', ...files.items.map((a) => el('a', { href: a.url, download: a.name, text: `${a.name} (${a.bytes} B)` })));
    const lines = await api('GET', `/jobs/${id}/logs?limit=100`);
    logs.textContent = lines.items.map((l) => l.body.line).join('\n');
  };
  ({ train, evaluations } = await jobMetrics(id));  // the metrics so far
  const title = { train: 'Training', evaluate: 'Evaluation', sweep: 'Sweep' }[job.type] || job.type;
  view.replaceChildren(...present(el('h2', { text: `${title} job ${id}` }), head,
    job.type === 'train' ? el('div', { class: 'row' }, curves, evals) : null,
    job.type === 'sweep' ? el('div', { class: 'row' }, sweepEval, sweepReturn) : null,
    job.type === 'sweep' ? sweepPoints : null, result, artifacts, el('h3', { text: 'Log' }), logs));
  for (const a of document.querySelectorAll('nav a')) a.classList.toggle('active', a.dataset.view === (job.type === 'evaluate' ? 'evaluations' : 'training'));
  await draw();
  let pending = false, stale = false;
  cleanup.push(subscribe(`jobs/${id}`, async (m) => {
    if (m.type === 'metric') (m.body.series === 'eval' ? evaluations : train).push(m.body);
    if (m.type === 'progress') job.progress = { ...job.progress, ...m };
    if (m.type === 'state') job.state = m.state;
    // A new state or log line (a sweep's next point) may come with a new result.
    stale ||= m.type === 'state' || m.type === 'log';
    if (pending) return;  // redraw at most once per burst
    pending = true;
    setTimeout(act(async () => {
      pending = false;
      if (stale || !job.result) job = await api('GET', `/jobs/${id}`);
      stale = false;
      await draw();
    }), 200);
  }));
}

// ---- router ---------------------------------------------------------------------------

async function render() {
  for (const stop of cleanup) stop();
  cleanup = [];
  for (const tip of document.querySelectorAll('.chart-tip')) tip.remove();  // the old view's charts
  const { parts, params } = route();
  const name = parts[0] || 'missions';
  for (const a of document.querySelectorAll('nav a')) a.classList.toggle('active', a.dataset.view === (name === 'jobs' ? 'training' : name));
  try {
    if (name === 'missions' && parts[1]) await missionView(parts[1], params);
    else if (name === 'missions') await missionsView();
    else if (name === 'compare') await compareView(params);
    else if (name === 'training') await trainingView();
    else if (name === 'evaluations') await evaluationsView();
    else if (name === 'jobs' && parts[1]) await jobView(parts[1]);
    else showError(`no such page: ${location.hash}`);
  } catch (e) {
    if (!document.getElementById('error').textContent) showError(e.message);
  }
}

// ---- signing in ------------------------------------------------------------------------

// The token form, with why it is shown. Signing in sets the session cookie (which the
// page's images and downloads carry) and keeps the token for the API calls and streams.
function signInView(why) {
  for (const stop of cleanup) stop();
  cleanup = [];
  const input = el('input', { id: 'token', type: 'password', autocomplete: 'current-password', size: '40', required: true });
  const message = el('p', { id: 'signin-message', text: why });
  const form = el('form', { id: 'signin', class: 'panel' },
    el('h2', { text: 'Sign in' }),
    el('p', { text: 'This server needs its token (the file given to lakewatch serve --token-file, or printed by --print-token).' }),
    el('label', {}, 'Token ', input), ' ', el('button', { id: 'sign-in', type: 'submit', text: 'Sign in' }), message);
  form.addEventListener('submit', async (e) => {
    e.preventDefault();
    const res = await fetch('/api/v1/session', { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify({ token: input.value }) });
    if (res.status !== 204) {
      const data = await res.json().catch(() => ({}));
      message.textContent = `${res.status} ${data.error_code || ''}: ${data.message || 'sign-in failed'}`;
      return;
    }
    token = input.value;
    sessionStorage.setItem('lakewatch-token', token);
    showError('');
    start();
  });
  view.replaceChildren(form);
  input.focus();
}

async function signOut() {
  await fetch('/api/v1/session', { method: 'DELETE', headers: token ? { Authorization: `Bearer ${token}` } : {} }).catch(() => {});
  token = '';
  sessionStorage.removeItem('lakewatch-token');
  document.getElementById('sign-out').hidden = true;
  start();
}

function start() {
  api('GET', '/version').then((v) => {
    server = v;
    document.getElementById('server-version').textContent = `lakewatch ${v.version}`;
    document.getElementById('sign-out').hidden = !v.token_required;
    render();
  }).catch(() => {});
}

window.addEventListener('hashchange', () => { if (!document.getElementById('signin')) render(); });
document.getElementById('sign-out').addEventListener('click', () => { signOut(); });
start();
