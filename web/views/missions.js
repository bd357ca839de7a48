// The first screen: the missions and jobs there are, then the forms to make a mission, a
// simulated one or a field one (its lake a built-in map or an outline file, its vehicles'
// starts clicked on the planning map).
import { api, act, refuse, session } from '../api.js';
import { el, fieldError, fmt } from '../dom.js';
import { onLeave } from '../router.js';
import { PlanningMap } from '../fieldplan.js';
import { outlineFromText, mapNameOf } from '../outline.js';
import {
  PRESETS,
  fleetEditor,
  fieldFleetEditor,
  mapOptions,
  loadPolicies,
  plannerMenu,
  fitsMap,
  PLANNERS,
} from './forms.js';
import { jobList, labelsCell } from './jobs.js';
import { runsTable, durationText, createdText } from './runs_table.js';

// params: policy=NAME (from the policy registry: "plan a mission with it") picks ddqn and
// that policy in both forms.
// "ddqn (policy NAME)", "lawnmower (field)".
const plannerText = (m) =>
  `${m.planner}${m.policy ? ` (${m.policy})` : ''}${m.mode === 'field' ? ' (field)' : ''}`;

export async function missionsView(box, params = new URLSearchParams()) {
  const fleet = fleetEditor(PRESETS['Combination 1']);
  const map = el('select', { id: 'map' }, ...(await mapOptions()));
  map.value = 'ypacarai';
  const policies = await loadPolicies();
  const planner = plannerMenu('planner', () => map.value, policies);
  map.addEventListener('change', planner.update);
  planner.update();
  const seed = el('input', { id: 'seed', type: 'number', min: '0', step: '1', value: '3', required: true });
  const createError = fieldError('create-error');
  const create = async (run) => {
    const sds = fleet.values();
    if (!/^\d+$/.test(seed.value))
      refuse(createError, 'Seed: a whole number of 0 or more (the same seed, the same episode)');
    if (!sds.length) refuse(createError, 'Fleet: add a vehicle (+ agent)');
    sds.forEach((sd, i) => {
      if (!(sd >= 0.005 && sd <= 0.5))
        refuse(createError, `Fleet: agent ${i}'s SD must be from 0.005 to 0.5`);
    });
    const m = await api(
      'POST',
      '/missions',
      { map: map.value, ...planner.choice(), seed: Number(seed.value), sds },
      { errorsIn: createError, fields: { sds: 'Fleet', seed: 'Seed', map: 'Map', policy: 'Policy' } },
    );
    if (run) await api('POST', `/missions/${m.id}/run`, { step_delay_ms: 100 }, { errorsIn: createError });
    location.hash = `#/missions/${m.id}?step=0&layers=mean&paths=1&follow=1`;
  };
  // A field mission: no simulation; the vehicles' readings arrive through the API. Its lake
  // is a built-in map or an outline file, previewed on the planning map as the server will
  // rasterize it; clicks on the map place the vehicles' starts.
  const fieldMap = el('select', { id: 'field-map' }, ...(await mapOptions()));
  fieldMap.value = 'ypacarai';
  let upload = null; // the outline's map upload, or null: the built-in map chosen
  const fieldPlanner = plannerMenu('field-planner', () => (upload ? null : fieldMap.value), policies);
  fieldPlanner.update();
  const budget = el('input', { id: 'field-budget', type: 'number', min: '1', value: '100' });
  const vehicles = fieldFleetEditor();
  const outlineFile = el('input', { id: 'field-outline', type: 'file', accept: '.geojson,.json,.kml,.plan' });
  const cellSize = el('input', { id: 'field-cell-size', type: 'number', min: '1', step: '1', value: '100' });
  const previewText = el('span', { id: 'field-preview', class: 'muted' });
  const planBox = el('div', { id: 'field-map-view', class: 'geo-map' });
  const lake = () => (upload ? { ...upload, cell_size_m: Number(cellSize.value) } : fieldMap.value);
  // What is wrong with the lake or a click on it is said under the map, where the click was.
  const mapError = fieldError('field-map-error');
  const planning = new PlanningMap(planBox, session.server.tiles || '', (lon, lat) =>
    act(async () => {
      const tr = vehicles.target();
      if (!tr)
        refuse(
          mapError,
          'every vehicle is placed: press a vehicle\'s "place on map" to move it, or add one (+ vehicle)',
        );
      const name = tr.querySelector('.name').value;
      const answer = await api(
        'POST',
        '/maps/preview',
        { map: lake(), points: [[lon, lat]] },
        { errorsIn: mapError },
      );
      const p = answer.points[0];
      if (p.problem) refuse(mapError, `${name}: ${p.problem}`);
      vehicles.place(tr, p.cell, p.centre);
    }, mapError)(),
  );
  vehicles.changed = () => planning.showStarts(vehicles.starts());
  // Only the latest preview is shown: a slow answer to an earlier lake (a cell size changed,
  // then a file chosen) must not replace the lake chosen since.
  let previews = 0;
  const preview = async (resetStarts) => {
    const asked = ++previews;
    const answer = await api(
      'POST',
      '/maps/preview',
      { map: lake() },
      { errorsIn: mapError, fields: { map: 'Lake' } },
    );
    if (asked !== previews) return;
    const size = answer.georeference
      ? `${Math.round(answer.georeference.cell_size_m)} m cells`
      : 'no georeference';
    previewText.textContent = `${answer.name}: ${answer.rows} × ${answer.cols} grid, ${size}, ${answer.water_cells} water cells`;
    planning.showLake(answer.cells);
    fieldPlanner.update(); // an uploaded lake takes map-agnostic policies only
    if (resetStarts) vehicles.reset(answer.deployment_cells || [], upload ? 2 : undefined);
    vehicles.changed();
  };
  // An outline drawn by hand: corners clicked on the planning map, closed into a polygon.
  const drawButton = el('button', {
    id: 'draw-outline',
    type: 'button',
    text: 'Draw the outline on the map',
  });
  const drawHint = el('span', { id: 'draw-hint', class: 'muted' });
  drawButton.addEventListener(
    'click',
    act(async () => {
      if (!planning.drawing) {
        planning.startOutline();
        drawButton.textContent = 'Finish the outline';
        drawHint.textContent = 'click the shore corner by corner, then Finish';
        return;
      }
      const corners = planning.finishOutline();
      drawButton.textContent = 'Draw the outline on the map';
      drawHint.textContent = '';
      if (corners.length < 3)
        refuse(
          mapError,
          `an outline needs at least 3 corners: ${corners.length} clicked; press "Draw the outline on the map" to start again`,
        );
      outlineFile.value = '';
      upload = {
        name: 'drawn-lake',
        geojson: {
          type: 'Feature',
          properties: { name: 'drawn-lake' },
          geometry: { type: 'Polygon', coordinates: [[...corners, corners[0]]] },
        },
      };
      await preview(true);
    }, mapError),
  );
  fieldMap.addEventListener(
    'change',
    act(async () => {
      upload = null;
      outlineFile.value = '';
      await preview(true);
    }, mapError),
  );
  cellSize.addEventListener(
    'change',
    act(() => preview(!!upload), mapError),
  );
  outlineFile.addEventListener(
    'change',
    act(async () => {
      const file = outlineFile.files[0];
      if (!file) return;
      let geojson;
      try {
        geojson = outlineFromText(file.name, await file.text());
      } catch (e) {
        refuse(mapError, `${file.name}: ${e.message}`);
      }
      upload = { name: mapNameOf(file.name), geojson };
      await preview(true);
    }, mapError),
  );
  const fieldError_ = fieldError('create-field-error');
  const createField = async () => {
    if (!(Number(budget.value) > 0)) refuse(fieldError_, 'Budget: a distance in cells, more than 0');
    const fleetNow = vehicles.values();
    if (!fleetNow.length) refuse(fieldError_, 'Vehicles: add one (+ vehicle)');
    for (const v of fleetNow) {
      if (!v.name) refuse(fieldError_, 'Vehicles: every vehicle needs a name');
      if (!v.start)
        refuse(fieldError_, `${v.name}: no start: click the map to place it, or type its row and column`);
      if (!(v.sd >= 0.005 && v.sd <= 0.5)) refuse(fieldError_, `${v.name}: its SD must be from 0.005 to 0.5`);
    }
    const names = Object.fromEntries(
      fleetNow.flatMap((v, i) => [
        [`vehicles[${i}].start`, `${v.name}'s start`],
        [`vehicles[${i}].sd`, `${v.name}'s SD`],
        [`vehicles[${i}]`, v.name],
      ]),
    );
    const m = await api(
      'POST',
      '/missions',
      {
        mode: 'field',
        map: lake(),
        ...fieldPlanner.choice(),
        budget: Number(budget.value),
        vehicles: fleetNow,
      },
      { errorsIn: fieldError_, fields: { ...names, budget: 'Budget', map: 'Lake', policy: 'Policy' } },
    );
    location.hash = `#/missions/${m.id}?step=0&layers=mean,uncertainty&paths=1&follow=1`;
  };
  // The missions newest first, ten a page, from the server: sorted, filtered, searched there.
  const maps = await api('GET', '/maps');
  const missionsTable = runsTable({
    id: 'missions',
    resource: 'missions',
    noun: 'mission',
    empty: 'No missions yet: create one below.',
    columns: [
      { label: 'id', cell: (m) => el('a', { href: `#/missions/${m.id}?step=0`, text: m.id }) },
      { label: 'name', sort: 'name', cell: (m) => labelsCell(m) },
      { label: 'planner', sort: 'planner', cell: (m) => plannerText(m) },
      { label: 'map', sort: 'map', cell: (m) => m.map },
      { label: 'seed', cell: (m) => (m.mode === 'field' ? 'field' : String(m.spec.seed)) },
      { label: 'state', sort: 'state', cell: (m) => m.state },
      { label: 'steps', sort: 'steps', cell: (m) => String(m.t) },
      { label: 'RMSE', sort: 'rmse', cell: (m) => fmt(m.rmse) },
      { label: 'peak error', sort: 'peak', cell: (m) => fmt(m.peak) },
      { label: 'duration', sort: 'duration', cell: (m) => durationText(m.duration_s) },
      { label: 'created', sort: 'created', cell: (m) => createdText(m.created) },
    ],
    filters: [
      { name: 'map', label: 'map', options: maps.items.map((m) => [m.name, m.name]) },
      { name: 'planner', label: 'planner', options: PLANNERS.map((p) => [p, p]) },
      { name: 'policy', label: 'policy', options: policies.map((p) => [p.name, p.title || p.name]) },
      { name: 'state', label: 'state', options: ['READY', 'FINISHED', 'FAILED'].map((s) => [s, s]) },
      {
        name: 'mode',
        label: 'mode',
        options: [
          ['simulation', 'simulation'],
          ['field', 'field'],
        ],
      },
    ],
  });
  const jobsTable = jobList(null, false, 10);
  await Promise.all([missionsTable.ready, jobsTable.ready]);
  // The forms are below the lists: two buttons at the top take the keyboard (and the eye) there.
  const jump = (id, target, text) =>
    el('button', {
      type: 'button',
      id,
      text,
      onclick: () => {
        document.getElementById(target).scrollIntoView({ block: 'center' });
        document.getElementById(target).focus();
      },
    });
  box.replaceChildren(
    el(
      'div',
      { class: 'controls', id: 'missions-actions' },
      jump('goto-new-mission', 'map', 'New mission'),
      jump('goto-new-field', 'field-map', 'New field mission'),
    ),
    el('section', {}, el('h2', { text: 'Missions' }), missionsTable),
    el('section', {}, el('h2', { text: 'Jobs' }), jobsTable),
    el(
      'section',
      {},
      el('h2', { text: 'New mission' }),
      el(
        'div',
        { class: 'controls' },
        el('label', {}, 'Map ', map),
        el('label', {}, 'Planner ', planner),
        planner.note,
        el('label', {}, 'Seed ', seed),
      ),
      fleet,
      el(
        'div',
        { class: 'controls' },
        el('button', { id: 'create', onclick: act(() => create(false), createError), text: 'Create' }),
        el('button', {
          id: 'create-run',
          onclick: act(() => create(true), createError),
          text: 'Create and run',
        }),
      ),
      createError,
    ),
    el(
      'section',
      {},
      el('h2', { text: 'New field mission' }),
      el('p', {
        class: 'muted',
        text: 'Real boats: they post their readings to /api/v1/missions/{id}/readings and ask /next for their waypoints (or drive one with lakewatch field-sim).',
      }),
      el(
        'div',
        { class: 'controls' },
        el('label', {}, 'Map ', fieldMap),
        el('label', {}, 'or an outline (GeoJSON, KML, QGroundControl .plan) ', outlineFile),
        drawButton,
        drawHint,
        el('label', {}, 'cell size (m) ', cellSize),
      ),
      el('div', { class: 'controls' }, previewText),
      planBox,
      mapError,
      el(
        'div',
        { class: 'controls' },
        el('label', {}, 'Planner ', fieldPlanner),
        fieldPlanner.note,
        el('label', {}, 'Budget (cells) ', budget),
      ),
      vehicles,
      el(
        'div',
        { class: 'controls' },
        el('button', {
          id: 'create-field',
          onclick: act(createField, fieldError_),
          text: 'Create field mission',
        }),
      ),
      fieldError_,
    ),
  );
  onLeave(box, () => planning.remove());
  if (!box.isConnected) return; // left while loading: the planning map is gone already
  planning.map.invalidateSize(); // its box is in the page now
  await preview(true);
  const asked = params.get('policy');
  if (asked) {
    const wanted = policies.find((p) => p.name === asked);
    if (wanted && !fitsMap(wanted, map.value) && wanted.maps?.length) {
      map.value = wanted.maps[0];
      fieldMap.value = wanted.maps[0];
      await preview(true);
    }
    planner.pickPolicy(asked);
    fieldPlanner.pickPolicy(asked);
    document.getElementById('planner').focus();
  }
}
