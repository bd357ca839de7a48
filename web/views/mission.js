// The inspector of one mission, simulated or field: one global step slider drives every
// panel (frames, agents, charts, the georeferenced map); live steps arrive by WebSocket.
import { api, act, refuse, quietGet, subscribe, session } from '../api.js';
import { el, present, head, fmt, fieldError } from '../dom.js';
import { onLeave, setParams } from '../router.js';
import { MissionMap } from '../mapview.js';
import { plotIn } from '../plots.js';
import { LAYERS, frameUrl } from './frames.js';
import { linkPanel } from './link.js';
import { vehicleColour } from '../chart.js';

// A reading's age, when its time is seconds since 1970 (a boat's clock); else its time is
// the mission's own count and has no age.
const ageText = (time) => {
  const age = Date.now() / 1000 - time;
  if (time < 1e9 || age < 0) return '–';
  return age < 90
    ? `${Math.round(age)} s`
    : age < 5400
      ? `${Math.round(age / 60)} min`
      : `${Math.round(age / 3600)} h`;
};

// Readings from a CSV with a header row (as .../readings.csv exports them): vehicle, time,
// value, and lon, lat or row, col; other columns are left out.
export function readingsFromCsv(text) {
  const lines = text.split(/\r?\n/).filter((l) => l.trim());
  if (lines.length < 2) throw new Error('no readings: a header row and at least one reading');
  const names = lines[0].split(',').map((n) => n.trim().toLowerCase());
  const at = (n) => names.indexOf(n);
  for (const n of ['vehicle', 'time', 'value'])
    if (at(n) < 0) throw new Error(`no "${n}" column (the header is: ${lines[0]})`);
  const byLonLat = at('lon') >= 0 && at('lat') >= 0;
  if (!byLonLat && (at('row') < 0 || at('col') < 0))
    throw new Error('no position: give lon and lat columns, or row and col');
  return lines.slice(1).map((line, k) => {
    const v = line.split(',').map((c) => c.trim());
    const num = (n) => {
      const x = Number(v[at(n)]);
      if (v[at(n)] === '' || !Number.isFinite(x))
        throw new Error(`row ${k + 2}: ${n} "${v[at(n)] ?? ''}" is not a number`);
      return x;
    };
    const r = { vehicle: v[at('vehicle')], time: num('time'), value: num('value') };
    if (byLonLat && v[at('lon')] !== '') return { ...r, lon: num('lon'), lat: num('lat') };
    return { ...r, cell: [num('row'), num('col')] };
  });
}

// "ddqn (policy NAME)" when a mission plans with a policy it named.
const plannerName = (spec) => (spec.policy ? `${spec.planner} (policy ${spec.policy})` : spec.planner);

// The inspector: one global step slider drives every panel (frames, agents, metrics).
export async function missionView(box, id, params) {
  let state = await api('GET', `/missions/${id}`);
  let steps = (await api('GET', `/missions/${id}/steps`)).items;
  const field = state.mode === 'field';
  // A field mission has no ground truth: its layers are what the vehicles measured.
  const layersHere = field ? LAYERS.filter((l) => l !== 'truth') : LAYERS;
  let layers = (params.get('layers') || 'mean').split(',').filter((l) => layersHere.includes(l));
  let paths = params.get('paths') !== '0';
  // A field mission opens at its last step, following live (a crew watches "now"), unless
  // the address names a step or says otherwise.
  let follow = params.has('follow') ? params.get('follow') === '1' : field && !params.has('step');
  let step = follow ? steps.length - 1 : Math.min(Number(params.get('step') || 0), steps.length - 1);
  let playing = false,
    timer = null;

  const slider = el('input', {
    id: 'step',
    'aria-label': 'Step',
    type: 'range',
    min: '0',
    max: String(steps.length - 1),
    value: String(step),
  });
  const stepLabel = el('span', { id: 'step-label' });
  const followBox = el('input', { id: 'follow', type: 'checkbox', checked: follow });
  const speed = el(
    'select',
    { id: 'speed', 'aria-label': 'Playback speed' },
    ...[1, 2, 5, 10].map((v) => el('option', { value: v, text: `${v} steps/s` })),
  );
  speed.value = '5';
  const frames = el('div', { class: 'frames', id: 'frames' });
  const metricNow = el('span', { id: 'metric-now', class: 'muted' });
  const agents = el('tbody');
  const metricsBox = el('div', { id: 'metrics-chart' });
  const r2Box = el('div', { id: 'r2-chart', hidden: field });
  const downloads = el('div', { class: 'controls', id: 'downloads' });
  // The map in longitudes and latitudes, when the mission's map has a georeference.
  const geoPanel = el('div', { class: 'panel', id: 'geo-panel', hidden: true });
  const geoBox = el('div', { id: 'geo-map', class: 'geo-map' });
  const geoLayer = el(
    'select',
    { id: 'geo-layer' },
    el('option', { value: 'mean', text: 'GP mean' }),
    el('option', { value: 'uncertainty', text: 'uncertainty' }),
  );
  let geo = null,
    geoTracks = null,
    geoTimer = null,
    tracksStale = true;
  const drawGeo = () => {
    clearTimeout(geoTimer); // scrubbing: the map follows once the slider rests
    geoTimer = setTimeout(async () => {
      if (!box.isConnected) return; // the view was left
      const [cells, tracks] = await Promise.all([
        quietGet(`/missions/${id}/map.geojson?step=${step}`),
        tracksStale ? quietGet(`/missions/${id}/trajectories.geojson`) : geoTracks,
      ]);
      if (!cells || !box.isConnected) return; // no georeference (the panel stays hidden), or left
      if (!geo) {
        geoPanel.hidden = false;
        geo = new MissionMap(geoBox, session.server.tiles || '');
        onLeave(box, () => geo.remove());
        if (field) {
          geo.map.on('click', (e) => placeNewVehicle(e.latlng.lng, e.latlng.lat));
          // A map with a georeference: starts in lon, lat by default.
          if (!newStart.value) {
            newStartKind.value = 'lonlat';
            newStartKind.dispatchEvent(new Event('change'));
          }
        }
      }
      geoTracks = tracks;
      tracksStale = false;
      geo.showCells(cells, geoLayer.value, geoImage.checked);
      if (tracks) geo.showTracks(tracks, step, paths);
      geo.showWaypoints(field && state.plan && step === steps.length - 1 ? state.plan.vehicles : []);
      showBoats();
      geoBox.dataset.step = String(step);
    }, 150);
  };
  // A field mission's boats on a MAVLink link: their panel, and where they are on the map.
  let linkView = null;
  const showBoats = () => {
    if (!geo) return;
    const sds = state.agents.map((a) => a.sd);
    const colours = Object.fromEntries(state.agents.map((a, i) => [a.name, vehicleColour(sds, i)]));
    geo.showBoats(linkView ? linkView.vehicles : [], colours);
  };
  const link = field
    ? linkPanel(
        id,
        () => state.agents.filter((a) => !a.retired).map((a) => a.name),
        state.link,
        state.link_unopened,
        (view) => {
          linkView = view;
          showBoats();
        },
      )
    : null;
  if (link) onLeave(box, link.stop);
  const geoImage = el('input', { id: 'geo-image', type: 'checkbox' });
  geoLayer.addEventListener('change', drawGeo);
  geoImage.addEventListener('change', drawGeo);
  geoPanel.append(
    el('h3', { text: 'On the map (longitude, latitude)' }),
    el(
      'div',
      { class: 'controls' },
      el('label', {}, 'Colour ', geoLayer),
      el('label', {}, geoImage, ' as one image (a pixel per cell)'),
    ),
    geoBox,
  );

  // The charts: new data when the steps grew, else only the step marker moves. A click on a
  // chart picks its step (the slider, frames and map follow); the charts' cursors move together.
  let chartedSteps = -1;
  const pick = (t) =>
    go(
      steps.findIndex((r) => r.t === t),
      true,
    );
  const drawCharts = () => {
    if (chartedSteps === steps.length) {
      metricsBox.plot.setMarker(steps[step].t);
      if (!field) r2Box.plot.setMarker(steps[step].t);
      return;
    }
    chartedSteps = steps.length;
    const t = steps.map((r) => r.t);
    const common = { xLabel: 'step', marker: steps[step].t, onPick: pick, sync: `mission-${id}` };
    if (field) {
      plotIn(metricsBox, {
        ...common,
        title: "What is known: the GP's mean and largest std over the water",
        axes: { std: 'std' },
        series: [
          { label: 'mean std', x: t, y: steps.map((r) => r.metrics.mean_std) },
          { label: 'max std', x: t, y: steps.map((r) => r.metrics.max_std) },
        ],
      });
      return;
    }
    // Errors on one axis, R² (which may be negative) on a chart of its own.
    plotIn(metricsBox, {
      ...common,
      title: 'RMSE and weighted peak RMSE over the steps',
      axes: { error: 'error' },
      series: [
        { label: 'RMSE', x: t, y: steps.map((r) => r.metrics.rmse) },
        { label: 'wRMSE peaks', x: t, y: steps.map((r) => r.metrics.wrmse_peaks) },
      ],
    });
    plotIn(r2Box, {
      ...common,
      title: 'R² over the steps',
      height: 200,
      axes: { r2: 'R²' },
      series: [{ label: 'R²', x: t, y: steps.map((r) => r.metrics.r2) }],
    });
  };
  const draw = () => {
    // A field mission's steps are read again when its step 0 changes, while live steps may
    // have moved the slider on: it stays within the steps there are.
    step = Math.max(0, Math.min(step, steps.length - 1));
    slider.max = String(steps.length - 1);
    slider.value = String(step);
    stepLabel.textContent = `step ${step} / ${steps.length - 1}`;
    // Panels are kept and only their image changes, so a live step that does not move the
    // slider redraws nothing.
    const wanted = layers.map((layer) => {
      let fig = [...frames.children].find((f) => f.dataset.layer === layer);
      if (!fig) {
        fig = el(
          'figure',
          { 'data-layer': layer },
          el('img', { 'data-layer': layer }),
          el(
            'figcaption',
            {},
            el('span'),
            ' ',
            ...['png', 'svg', 'csv'].map((f) => el('a', { class: `frame-${f}`, text: f.toUpperCase() })),
          ),
        );
      }
      const img = fig.querySelector('img');
      // A field mission's last step is drawn with its current plan: a new plan, a new image.
      // A field mission's steps change with its readings (step 0 too): the image's URL names
      // how many there are, so that the page asks again; its last step also shows its plan.
      const planned =
        (field ? `&readings=${state.readings}` : '') +
        (field && state.plan && step === steps.length - 1 ? `&plan=${state.plan.revision}` : '');
      const src = frameUrl(id, step, layer, paths) + planned;
      if (img.getAttribute('src') !== src) {
        img.setAttribute('src', src);
        img.setAttribute('alt', `${layer} at step ${step}`);
      }
      fig.querySelector('span').textContent = `${layer}${paths ? ' + trajectories' : ''}`;
      for (const f of ['png', 'svg', 'csv']) {
        // the cells' values do not depend on the paths
        const link = fig.querySelector(`a.frame-${f}`);
        link.setAttribute('href', frameUrl(id, step, layer, f !== 'csv' && paths, '760x1160', f));
        link.setAttribute('download', `${id}-${layer}-step${step}.${f}`);
      }
      return fig;
    });
    if (wanted.length !== frames.children.length || wanted.some((f, i) => frames.children[i] !== f))
      frames.replaceChildren(...wanted);
    const s = steps[step];
    agents.replaceChildren(
      ...state.agents.map((a, i) =>
        // A field vehicle that joined later is in no step before it joined.
        i >= s.distances.length
          ? el(
              'tr',
              { class: 'not-joined' },
              el('td', { text: a.name || `agent ${i}` }),
              el('td', { text: fmt(a.sd, 3) }),
              el('td', { colspan: '3', class: 'muted', text: `joins at step ${a.joined_at}` }),
            )
          : el(
              'tr',
              {},
              el('td', { text: a.name || `agent ${i}` }),
              el('td', { text: fmt(a.sd, 3) }),
              el('td', { text: fmt(Math.max(0, state.budget - s.distances[i]), 1) }),
              el('td', { text: fmt(s.rewards[i], 2) }),
              el('td', { text: a.retired ? 'retired' : s.active[i] ? 'yes' : 'no' }),
            ),
      ),
    );
    drawCharts();
    if (field) {
      metricNow.textContent = `${s.metrics.readings} readings · mean std ${fmt(s.metrics.mean_std)} · max std ${fmt(s.metrics.max_std)}`;
      drawField();
    } else {
      metricNow.textContent = `RMSE ${fmt(s.metrics.rmse)} · wRMSE peaks ${fmt(s.metrics.wrmse_peaks)} · R² ${fmt(s.metrics.r2)}`;
    }
    const p = new URLSearchParams({
      step,
      layers: layers.join(','),
      paths: paths ? '1' : '0',
      follow: follow ? '1' : '0',
    });
    if (box.isConnected) setParams(p); // a view left while loading leaves the URL alone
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
    waypoints.replaceChildren(
      ...(plan ? plan.vehicles : []).map((v) =>
        el(
          'tr',
          { 'data-vehicle': v.name },
          el('td', { text: v.name }),
          el('td', { text: cellText(v.position) }),
          el('td', { text: v.waypoint ? cellText(v.waypoint) : v.retired ? 'retired' : 'done' }),
          el('td', { text: lonLat(v.waypoint) }),
          el('td', { class: 'route', text: (v.route || []).map((m) => cellText(m)).join(' → ') || '–' }),
          el('td', { text: fmt(v.budget_left, 1) }),
        ),
      ),
    );
    if (!plan)
      waypoints.append(
        el(
          'tr',
          {},
          el('td', {
            colspan: '6',
            class: 'muted',
            text: 'no plan since the last readings: press "Plan the next moves"',
          }),
        ),
      );
    lastReadings.replaceChildren(
      ...state.agents.map((a) =>
        el(
          'tr',
          { 'data-vehicle': a.name },
          el('td', { text: a.name }),
          el('td', { text: a.last_reading ? fmt(a.last_reading.value, 4) : '–' }),
          el('td', { text: a.last_reading ? String(a.last_reading.time) : '–' }),
          el('td', { class: 'age', text: a.last_reading ? ageText(a.last_reading.time) : '–' }),
          el('td', { text: a.last_reading ? `(${a.last_reading.cell[0]}, ${a.last_reading.cell[1]})` : '–' }),
          el(
            'td',
            {},
            a.retired
              ? 'retired'
              : el('button', {
                  type: 'button',
                  class: 'retire',
                  text: 'retire',
                  'aria-label': `retire ${a.name}`,
                  onclick: act(async () => {
                    if (!window.confirm(`Retire ${a.name}? It plans no more moves in this mission.`)) return;
                    await api(
                      'POST',
                      `/missions/${id}/vehicles/${encodeURIComponent(a.name)}/retire`,
                      undefined,
                      {
                        errorsIn: fieldProblem,
                      },
                    );
                    state = await api('GET', `/missions/${id}`);
                    draw();
                  }, fieldProblem),
                }),
          ),
        ),
      ),
    );
  }
  const go = (k, byUser) => {
    step = Math.max(0, Math.min(steps.length - 1, k));
    if (byUser && step !== steps.length - 1) {
      follow = false;
      followBox.checked = false;
    }
    draw();
  };
  slider.addEventListener('input', () => go(Number(slider.value), true));
  followBox.addEventListener('change', () => {
    follow = followBox.checked;
    if (follow) go(steps.length - 1);
  });
  const play = el('button', { id: 'play', text: 'Play' });
  play.addEventListener('click', () => {
    playing = !playing;
    play.textContent = playing ? 'Pause' : 'Play';
    clearInterval(timer);
    if (playing)
      timer = setInterval(
        () => {
          if (step >= steps.length - 1) {
            playing = false;
            play.textContent = 'Play';
            clearInterval(timer);
            return;
          }
          go(step + 1, false);
        },
        1000 / Number(speed.value),
      );
  });
  const keys = (e) => {
    if (e.target.tagName === 'INPUT' && e.target.type !== 'range') return;
    if (e.key === 'ArrowRight') {
      go(step + 1, true);
      e.preventDefault();
    }
    if (e.key === 'ArrowLeft') {
      go(step - 1, true);
      e.preventDefault();
    }
  };
  document.addEventListener('keydown', keys);
  onLeave(
    box,
    () => document.removeEventListener('keydown', keys),
    () => clearInterval(timer),
  );

  const layerBoxes = el(
    'div',
    { class: 'controls', id: 'layers' },
    'Layers:',
    ...layersHere.map((l) =>
      el(
        'label',
        {},
        el('input', {
          type: 'checkbox',
          value: l,
          checked: layers.includes(l),
          onchange: (e) => {
            layers = e.target.checked ? [...layers, l] : layers.filter((x) => x !== l);
            layers = layersHere.filter((x) => layers.includes(x));
            draw();
          },
        }),
        ` ${l}`,
      ),
    ),
    el(
      'label',
      {},
      el('input', {
        id: 'paths',
        type: 'checkbox',
        checked: paths,
        onchange: (e) => {
          paths = e.target.checked;
          draw();
        },
      }),
      ' trajectories',
    ),
  );

  // The downloads, each vehicle's .plan among them (drawn again when a vehicle joins).
  const drawDownloads = () =>
    downloads.replaceChildren(
      ...present(
        'Download: ',
        el('a', {
          href: `/api/v1/missions/${id}/trajectories.geojson`,
          download: `${id}.geojson`,
          text: 'trajectories (GeoJSON)',
        }),
        el('a', {
          href: `/api/v1/missions/${id}/map.geojson`,
          download: `${id}-map.geojson`,
          text: 'map cells, mean and std (GeoJSON)',
        }),
        field
          ? el('a', {
              id: 'readings-csv',
              href: `/api/v1/missions/${id}/readings.csv`,
              download: `${id}-readings.csv`,
              text: 'readings (CSV)',
            })
          : null,
        // QGroundControl: each vehicle's .plan (the lake as its geofence), by its name, and the
        // fleet's in one archive.
        ...state.agents.map((a, i) => {
          const name = a.name || `agent-${i}`;
          return el('a', {
            class: 'vehicle-plan',
            href: `/api/v1/missions/${id}/plan?vehicle=${i}`,
            download: `${id}-${name}.plan`,
            text: `${name} (.plan)`,
          });
        }),
        el('a', {
          id: 'fleet-plans',
          href: `/api/v1/missions/${id}/plans.tar`,
          download: `${id}-plans.tar`,
          text: 'the fleet (.plan files, .tar)',
        }),
      ),
    );
  drawDownloads();

  // The mission's state where people look, and why it ended; the buttons that cannot act
  // now are disabled (and say why when hovered).
  const stateLine = el('p', { id: 'mission-state', role: 'status' });
  const command = (button, work) => {
    button.addEventListener(
      'click',
      act(async () => {
        button.disabled = true; // until the server's answer says what may follow
        try {
          state = await work();
        } finally {
          showState();
        }
      }),
    );
    return button;
  };
  const run = command(el('button', { id: 'run', text: 'Run to the end' }), () =>
    api('POST', `/missions/${id}/run`, { step_delay_ms: 100 }),
  );
  const stop = command(
    el('button', { id: 'stop-run', text: 'Stop', title: 'stop a run after the step in progress' }),
    () => api('POST', `/missions/${id}/stop`),
  );
  const one = command(el('button', { id: 'step-once', text: 'One step' }), async () => {
    await api('POST', `/missions/${id}/step`);
    return api('GET', `/missions/${id}`);
  });
  function showState() {
    const s = state.state;
    stateLine.className = `state state-${s.toLowerCase()}`;
    stateLine.replaceChildren(
      el('strong', { text: s }),
      state.reason ? ` — ${state.reason}` : s === 'READY' && !field ? ' — it can step or run' : '',
    );
    const busy = s === 'RUNNING' || s === 'STOPPING';
    const over = state.done;
    run.disabled = busy || over;
    one.disabled = busy || over;
    stop.disabled = s !== 'RUNNING';
    run.title = over ? 'the mission is finished' : busy ? 'it is running' : 'step to the end, live';
    one.title = run.title === 'step to the end, live' ? 'one step' : run.title;
  }
  const refreshState = async () => {
    state = await api('GET', `/missions/${id}`);
    link?.know(state.link, state.link_unopened);
    showState();
  };
  // Field mode from the page: the next plan (a route of H moves), readings from a CSV.
  const fieldProblem = fieldError('field-error');
  const horizon = el('input', {
    id: 'plan-horizon',
    type: 'number',
    min: '1',
    max: '50',
    step: '1',
    value: String(state.plan?.horizon || 1),
  });
  const planNext = el('button', {
    id: 'plan-next',
    type: 'button',
    text: 'Plan the next moves',
    onclick: act(async () => {
      const h = Number(horizon.value);
      if (!Number.isInteger(h) || h < 1 || h > 50)
        refuse(fieldProblem, 'Moves ahead: a whole number from 1 to 50');
      await api('GET', `/missions/${id}/next?horizon=${h}`, undefined, {
        errorsIn: fieldProblem,
        fields: { horizon: 'Moves ahead' },
      });
      state = await api('GET', `/missions/${id}`);
      tracksStale = true;
      draw();
    }, fieldProblem),
  });
  const csvFile = el('input', {
    id: 'readings-file',
    type: 'file',
    accept: '.csv,text/csv,.tlog',
    'aria-label': 'readings file: a CSV, or a .tlog',
  });
  // A .tlog is one boat's: the vehicle it is of, chosen before the file.
  const tlogVehicle = el('select', { id: 'tlog-vehicle', 'aria-label': 'the vehicle a .tlog is of' });
  const drawTlogVehicles = () => {
    const chosen = tlogVehicle.value;
    tlogVehicle.replaceChildren(...state.agents.map((a) => el('option', { value: a.name, text: a.name })));
    if (state.agents.some((a) => a.name === chosen)) tlogVehicle.value = chosen;
  };
  drawTlogVehicles();
  const csvReport = el('span', { id: 'readings-report', class: 'muted', 'aria-live': 'polite' });
  csvFile.addEventListener(
    'change',
    act(async () => {
      const file = csvFile.files[0];
      if (!file) return;
      if (/\.tlog$/i.test(file.name)) {
        const r = await api(
          'POST',
          `/missions/${id}/readings.tlog?vehicle=${encodeURIComponent(tlogVehicle.value)}`,
          file,
          { errorsIn: fieldProblem, fields: { tlog: file.name } },
        ).finally(() => (csvFile.value = ''));
        csvReport.textContent = `${file.name} (${tlogVehicle.value}): ${r.readings_found} readings in ${r.records} packets; ${r.accepted} accepted, ${r.duplicates} already there, ${r.refused} refused${r.torn ? `; ${r.torn}` : ''}`;
        state = await api('GET', `/missions/${id}`);
        draw();
        return;
      }
      let readings;
      try {
        readings = readingsFromCsv(await file.text());
      } catch (e) {
        refuse(fieldProblem, `${file.name}: ${e.message}`);
      }
      const r = await api('POST', `/missions/${id}/readings`, { readings }, { errorsIn: fieldProblem });
      const refusedOnes = r.items.filter((i) => i.status === 'refused').slice(0, 3);
      csvReport.textContent = `${file.name}: ${r.accepted} accepted, ${r.duplicates} already there, ${r.refused} refused${refusedOnes.map((i) => `; row ${i.index + 2}: ${i.reason}`).join('')}`;
      csvFile.value = '';
      state = await api('GET', `/missions/${id}`);
      draw();
    }, fieldProblem),
  );
  // A vehicle joins the mission where it is now: its name (what its readings name), its
  // sensor's SD in the readings' unit, and its start (typed, or a click on the map below).
  const unit = state.spec.value_range?.unit;
  const newName = el('input', { id: 'new-vehicle-name', size: '10', autocomplete: 'off' });
  const newSd = el('input', { id: 'new-vehicle-sd', type: 'number', min: '0', step: 'any', size: '6' });
  const newStartKind = el(
    'select',
    { id: 'new-vehicle-start-kind', 'aria-label': 'start given as' },
    el('option', { value: 'cell', text: 'row, col' }),
    el('option', { value: 'lonlat', text: 'lon, lat' }),
  );
  const newStart = el('input', {
    id: 'new-vehicle-start',
    size: '20',
    autocomplete: 'off',
    placeholder: 'e.g. 44, 34',
    'aria-label': 'start',
  });
  newStartKind.addEventListener('change', () => {
    newStart.placeholder = newStartKind.value === 'cell' ? 'e.g. 44, 34' : 'e.g. -57.1652, -25.3171';
  });
  const placeNewVehicle = (lon, lat) => {
    newStartKind.value = 'lonlat';
    newStart.value = `${lon.toFixed(6)}, ${lat.toFixed(6)}`;
  };
  const addVehicle = el('button', {
    id: 'add-vehicle',
    type: 'button',
    text: '+ vehicle',
    onclick: act(async () => {
      const name = newName.value.trim();
      if (!/^[A-Za-z0-9_-]{1,32}$/.test(name))
        refuse(fieldProblem, "New vehicle's name: letters, digits, '-' or '_', at most 32");
      if (state.agents.some((a) => a.name === name))
        refuse(fieldProblem, `New vehicle's name: the mission has a vehicle "${name}" already`);
      const sd = Number(newSd.value);
      if (newSd.value.trim() === '' || !(sd > 0))
        refuse(fieldProblem, "New vehicle's SD: a positive number, in the readings' unit");
      const xy = newStart.value.split(',').map((v) => v.trim());
      const numbers = xy.map(Number);
      if (xy.length !== 2 || xy.some((v) => v === '') || !numbers.every(Number.isFinite))
        refuse(
          fieldProblem,
          `New vehicle's start: two numbers, ${newStartKind.value === 'cell' ? 'row, col' : 'lon, lat'} (or click the map)`,
        );
      const start =
        newStartKind.value === 'cell'
          ? { cell: numbers.map(Math.round) }
          : { lon: numbers[0], lat: numbers[1] };
      state = await api(
        'POST',
        `/missions/${id}/vehicles`,
        { name, sd, start },
        {
          errorsIn: fieldProblem,
          fields: {
            'vehicle.name': "New vehicle's name",
            'vehicle.sd': "New vehicle's SD",
            'vehicle.start': "New vehicle's start",
          },
        },
      );
      steps = (await api('GET', `/missions/${id}/steps`)).items;
      newName.value = newSd.value = newStart.value = '';
      drawTlogVehicles();
      tracksStale = true;
      drawDownloads();
      draw();
    }, fieldProblem),
  });
  const fieldPanels = field
    ? [
        el(
          'div',
          { class: 'panel', id: 'field-controls' },
          el('h3', { text: 'Operate the mission' }),
          el('div', { class: 'controls' }, el('label', {}, 'Moves ahead ', horizon), planNext),
          el(
            'div',
            { class: 'controls' },
            el(
              'label',
              {},
              "Readings (CSV: vehicle, time, value and lon, lat or row, col; or a boat's .tlog, of ",
              tlogVehicle,
              ') ',
              csvFile,
            ),
            csvReport,
          ),
          el(
            'div',
            { class: 'controls', id: 'new-vehicle' },
            el('label', {}, 'New vehicle: name ', newName),
            el('label', {}, `SD${unit ? ` (${unit})` : ''} `, newSd),
            el('label', {}, 'start ', newStartKind),
            newStart,
            addVehicle,
          ),
          el('p', {
            class: 'muted',
            text: 'It joins where the mission is now; a click on the map below places its start.',
          }),
          fieldProblem,
        ),
        el(
          'div',
          { class: 'panel' },
          el('h3', { text: 'Next waypoints' }),
          el(
            'table',
            { id: 'waypoints-table', tabindex: '0', 'aria-label': 'next waypoints and routes' },
            head('vehicle', 'at', 'next', 'lon, lat', 'route', 'budget left'),
            waypoints,
          ),
        ),
        el(
          'div',
          { class: 'panel' },
          el('h3', { text: 'Last reading per vehicle' }),
          el(
            'table',
            { id: 'readings-table' },
            head('vehicle', 'value', 'time', 'age', 'cell', ''),
            lastReadings,
          ),
        ),
      ]
    : [];
  box.replaceChildren(
    el('h2', {
      text: `${field ? 'Field mission' : 'Mission'} ${id} — ${plannerName(state.spec)} on ${state.map.name}${field ? '' : `, seed ${state.spec.seed}`}`,
    }),
    stateLine,
    el(
      'div',
      { class: 'controls' },
      ...present(field ? null : run, field ? null : stop, field ? null : one, play, speed),
      el('label', {}, followBox, ' follow live'),
      metricNow,
    ),
    el('div', { class: 'controls' }, slider, stepLabel),
    layerBoxes,
    el(
      'div',
      { class: 'row' },
      frames,
      el(
        'div',
        {},
        el(
          'div',
          { class: 'panel' },
          el('h3', { text: field ? 'Vehicles at this step' : 'Agents at this step' }),
          el(
            'table',
            { id: 'agents', tabindex: '0', 'aria-label': 'the vehicles at this step' },
            head('', 'SD', 'distance left', 'reward', 'active'),
            agents,
          ),
        ),
        ...fieldPanels,
        el('div', { class: 'panel' }, metricsBox, r2Box),
      ),
    ),
    ...present(link?.element),
    geoPanel,
    downloads,
  );
  draw();
  showState();
  // Live steps: the slider follows them only while "follow live" is on. A field mission
  // also announces new readings and plans: its state is read again (step 0 too, which its
  // vehicles' start readings rewrite).
  onLeave(
    box,
    subscribe(`missions/${id}`, async (m) => {
      if (m.type === 'step' && m.t >= steps.length) {
        // Steps are kept by their t: one that skips ahead (the list was read again
        // meanwhile) brings the steps between with it.
        if (m.t > steps.length) steps = (await api('GET', `/missions/${id}/steps`)).items;
        else steps.push(m.step);
        tracksStale = true;
        if (follow) step = steps.length - 1;
        draw();
        if (m.done) await refreshState();
      }
      if (m.type === 'state') await refreshState();
      if (field && (m.type === 'field' || m.type === 'plan')) {
        tracksStale = true;
        state = await api('GET', `/missions/${id}`);
        if (state.t === 0) {
          steps = (await api('GET', `/missions/${id}/steps`)).items;
          chartedSteps = -1;
        }
        draw();
      }
    }),
  );
}
