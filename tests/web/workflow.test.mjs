// The loop the dashboard exists for, in Chromium against its own server: a policy from a
// tiny training job picked by name in the mission form, the mission it plans inspected, the
// policy evaluated against the heuristics from its registry page; a mission's state and why
// it ended, with the buttons that cannot act disabled; the banner when the server is lost,
// gone again once it is back.
import { test, before } from 'node:test';
import assert from 'node:assert/strict';
import { spawnSync } from 'node:child_process';
import { readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { serverForFile, startServer, callApi, ms, binary, root } from './harness.mjs';

const shots = process.env.LAKEWATCH_SCREENSHOTS;
const shared = serverForFile();
const { page, errors: pageErrors } = shared;
let server;
let browser;
before(async () => ({ server, browser } = await shared.ready));

const api = (method, path, body) => callApi(server.base, method, path, body);

async function waitForJob(id) {
  for (const end = Date.now() + ms(120000); ; await new Promise((ok) => setTimeout(ok, 250))) {
    const job = await api('GET', `/jobs/${id}`);
    if (['SUCCEEDED', 'FAILED', 'STOPPED'].includes(job.state)) return job;
    if (Date.now() > end) assert.fail(`job ${id} is still ${job.state}`);
  }
}

test('a trained policy is picked by name, plans a mission, and is evaluated from its registry page', async () => {
  // A tiny training job on Ypacarai (its egocentric network plans there only).
  const job = await api('POST', '/jobs', {
    type: 'train',
    spec: {
      episodes: 4,
      learning_starts: 2,
      batch_size: 16,
      replay: { capacity: 20000 },
      eval: { every: 10, episodes: 1 },
    },
  });
  assert.equal((await waitForJob(job.id)).state, 'SUCCEEDED');

  // Its job page leads to its policy; the registry lists it with the bundled ones.
  const p = await page(`#/jobs/${job.id}`);
  await p.click('#job-policy');
  await p.waitForURL(new RegExp(`#/policies/${job.id}$`));
  await p.waitForSelector('#policy-facts');
  assert.match(await p.textContent('#policy-facts'), /sourcetraining job/);
  assert.match(await p.textContent('#policy-facts'), /plans onypacarai/);
  await p.goto(`${server.base}/#/policies`);
  await p.waitForSelector('#policies');
  const names = await p.$$eval('#policies tbody tr td:first-child', (tds) => tds.map((t) => t.textContent));
  assert.deepEqual(names, ['ddqn-any-lake', 'ddqn-ypacarai', job.id]);

  // The mission form offers it by name, for ddqn, on the maps it fits only.
  await p.goto(`${server.base}/#/missions`);
  await p.waitForSelector('#create-run');
  await p.selectOption('#planner', 'ddqn');
  const offered = () => p.$$eval('#planner-policy-name option', (os) => os.map((o) => o.value));
  assert.deepEqual(await offered(), ['ddqn-any-lake', 'ddqn-ypacarai', job.id]);
  await p.selectOption('#map', 'acoruna');
  assert.deepEqual(await offered(), ['ddqn-any-lake']);
  await p.selectOption('#map', 'ypacarai');
  await p.selectOption('#planner-policy-name', job.id);
  assert.match(
    await p.textContent(`#planner-policy-name option[value="${job.id}"]`),
    /training job, ypacarai/,
  );
  await p.click('#create-run');
  await p.waitForURL(/#\/missions\/m-[0-9a-f]{16}/);
  const mission = p.url().match(/m-[0-9a-f]{16}/)[0];
  assert.equal((await api('GET', `/missions/${mission}`)).spec.policy, job.id);
  assert.match(await p.textContent('h2'), new RegExp(`ddqn \\(policy ${job.id}\\) on ypacarai`));
  await p.waitForFunction(
    () => /^FINISHED/.test(document.querySelector('#mission-state')?.textContent || ''),
    null,
    {
      timeout: ms(60000),
    },
  );
  assert.match(await p.textContent('#mission-state'), /every vehicle spent its budget of 100 cells/);
  await p.waitForFunction(() => Number(document.querySelector('#step')?.max) >= 36);

  // Evaluated against the heuristics from its registry page: its own planner in the table.
  await p.goto(`${server.base}/#/policies/${job.id}`);
  await p.waitForSelector('#policy-evaluate');
  assert.deepEqual(
    await p.$$eval('#policy-eval-map option:not([disabled])', (os) => os.map((o) => o.value)),
    ['ypacarai'],
  );
  if (shots) await p.screenshot({ path: join(shots, 'dashboard_policy.png'), fullPage: true });
  await p.fill('#policy-eval-episodes', '2');
  await p.click('#policy-evaluate');
  await p.waitForURL(/#\/jobs\/j-/);
  await p.waitForFunction(
    () => /SUCCEEDED/.test(document.querySelector('#job-progress')?.textContent || ''),
    null,
    {
      timeout: ms(120000),
    },
  );
  await p.waitForSelector('#job-result table');
  const table = await p.textContent('#job-result table');
  for (const planner of [`ddqn:${job.id}`, 'lawnmower', 'random', 'pso'])
    assert.ok(table.includes(planner), table);

  // "Plan a mission with it" opens the form with it chosen.
  await p.goto(`${server.base}/#/policies/${job.id}`);
  await p.click('#policy-plan');
  await p.waitForSelector('#create-run');
  await p.waitForFunction((id) => document.querySelector('#planner-policy-name')?.value === id, job.id);
  assert.equal(await p.inputValue('#planner'), 'ddqn');
  await p.close();
});

test('training a person can read: runs that cannot learn refused, named runs compared with their settings', async () => {
  const p = await page('#/training');
  await p.waitForSelector('#train-submit');
  // 60 episodes while learning starts at 100: said at once, and refused when sent.
  await p.fill('#train-episodes', '60');
  await p.locator('#train-episodes').dispatchEvent('change');
  await p.waitForSelector('#train-warning:not([hidden])');
  assert.match(
    await p.textContent('#train-warning'),
    /^Episodes: 60 is not more than the episodes before learning starts \(learning_starts: 100\)/,
  );
  const before = (await api('GET', '/jobs?type=train')).total;
  await p.click('#train-submit');
  await p.waitForSelector('#train-error:not([hidden])');
  assert.equal(
    await p.textContent('#train-error'),
    'Not sent: this run cannot learn (the warning above says why).',
  );
  assert.equal((await api('GET', '/jobs?type=train')).total, before);
  // The server refuses it too, naming the field.
  const refused = await fetch(`${server.base}/api/v1/jobs`, {
    method: 'POST',
    headers: { 'Content-Type': 'application/json' },
    body: JSON.stringify({ type: 'train', spec: { episodes: 60 } }),
  });
  assert.equal(refused.status, 400);
  assert.match(
    (await refused.json()).message,
    /^spec\.episodes: 60 is not more than learning_starts \(100\)/,
  );
  // Two named runs that differ in their learning rate, overlaid by name, their settings side by side.
  const runs = [];
  for (const [name, rate] of [
    ['alpha run', 0.001],
    ['beta run', 0.0005],
  ]) {
    const j = await api('POST', '/jobs', {
      type: 'train',
      name,
      spec: {
        episodes: 6,
        learning_starts: 2,
        batch_size: 16,
        replay: { capacity: 5000 },
        eval: { every: 3, episodes: 1 },
        learner: { learning_rate: rate },
      },
    });
    runs.push(j.id);
  }
  for (const id of runs) assert.equal((await waitForJob(id)).state, 'SUCCEEDED');
  await p.reload();
  await p.waitForSelector(`#train-jobs input.overlay-pick[value="${runs[1]}"]`);
  for (const id of runs) await p.check(`#train-jobs input.overlay-pick[value="${id}"]`);
  await p.click('#overlay-runs');
  await p.waitForSelector('#runs-settings');
  if (shots) await p.screenshot({ path: join(shots, 'dashboard_runs_compared.png'), fullPage: true });
  const legend = await p.$$eval('#runs-eval .u-legend .u-label', (ls) => ls.map((l) => l.textContent));
  for (const name of ['alpha run', 'beta run']) assert.ok(legend.includes(name), legend.join());
  const settings = await p.$$eval('#runs-settings tr', (rows) =>
    rows.map((r) => [...r.children].map((c) => c.textContent)),
  );
  assert.deepEqual(settings[0], ['setting (where they differ)', 'beta run', 'alpha run']);
  assert.deepEqual(settings.slice(1), [['learner.learning_rate', '0.0005', '0.001']]);
  // Smoothing and log scale redraw the curves.
  assert.match(await p.textContent('#runs-return .u-title'), /moving mean of 25/);
  await p.selectOption('#runs-smooth', '0');
  await p.waitForFunction(() =>
    /per episode/.test(document.querySelector('#runs-return .u-title')?.textContent || ''),
  );
  await p.check('#runs-log');
  await p.waitForSelector('#runs-eval .u-title');
  // A run's page: its name, every hyperparameter, the same controls.
  await p.goto(`${server.base}/#/jobs/${runs[0]}`);
  await p.waitForFunction(() => /— alpha run$/.test(document.querySelector('h2')?.textContent || ''));
  await p.click('#job-settings summary');
  assert.match(await p.textContent('#job-settings-table'), /learner\.learning_rate0\.001/);
  await p.selectOption('#job-smooth', '5');
  await p.check('#job-log');
  await p.waitForFunction(() =>
    /moving mean of 5/.test(document.querySelector('#loss-curves .u-legend')?.textContent || ''),
  );
  await p.close();
});

test('a field mission made in the page: planned ahead there, driven by field-sim, its .plan fenced by the lake', async () => {
  const p = await page('#/missions');
  await p.waitForFunction(() => document.querySelectorAll('#field-vehicles tr').length === 4);
  await p.selectOption('#field-planner', 'lawnmower');
  await p.fill('#field-budget', '24');
  await p.click('#create-field');
  await p.waitForURL(/#\/missions\/m-[0-9a-f]{16}/);
  const id = p.url().match(/m-[0-9a-f]{16}/)[0];
  assert.match(await p.textContent('h2'), /^Field mission m-[0-9a-f]{16} — lawnmower on ypacarai$/);
  // A route of 3 moves per vehicle, asked for from the page.
  await p.fill('#plan-horizon', '3');
  await p.click('#plan-next');
  await p.waitForFunction(
    () => document.querySelectorAll('#waypoints tr[data-vehicle] td.route').length === 4,
  );
  const routes = await p.$$eval('#waypoints td.route', (tds) => tds.map((t) => t.textContent));
  for (const r of routes) assert.match(r, /^\(\d+, \d+\)( → \(\d+, \d+\)){2}$/);
  // Each vehicle's .plan by its name, the lake as its inclusion fence.
  const names = await p.$$eval('#downloads a.vehicle-plan', (as) =>
    as.map((a) => a.getAttribute('download')),
  );
  assert.deepEqual(
    names,
    ['asv-0', 'asv-1', 'asv-2', 'asv-3'].map((n) => `${id}-${n}.plan`),
  );
  const plan = await api('GET', `/missions/${id}/plan?vehicle=0`);
  const fence = plan.geoFence.polygons;
  const lake = JSON.parse(readFileSync(join(root, 'maps/ypacarai.geojson'), 'utf8'));
  const ring = (lake.features ? lake.features[0].geometry : lake.geometry || lake).coordinates[0];
  assert.equal(fence[0].inclusion, true);
  assert.deepEqual(
    fence[0].polygon,
    ring.slice(0, -1).map(([lon, lat]) => [lat, lon]),
  );
  assert.equal(plan.mission.items.length, 3);
  const tar = await fetch(`${server.base}/api/v1/missions/${id}/plans.tar`);
  assert.equal(tar.headers.get('content-type'), 'application/x-tar');
  // field-sim drives it, as made in the page: its boats, starts and budget are the mission's.
  const sim = spawnSync(binary, ['field-sim', '--server', server.base, '--mission', id, '--quiet'], {
    encoding: 'utf8',
    timeout: ms(120000),
  });
  assert.equal(sim.status, 0, sim.stderr + sim.stdout);
  assert.match(sim.stdout, new RegExp(`^field mission ${id}: \\d+ steps, \\d+ readings sent`));
  await p.waitForFunction(
    () => /^FINISHED/.test(document.querySelector('#mission-state')?.textContent || ''),
    null,
    {
      timeout: ms(30000),
    },
  );
  // The .plan's fence round-trips: as a field lake's outline it is the lake it came from.
  const planFile = join(server.data, 'fence-round-trip.plan');
  writeFileSync(planFile, JSON.stringify(plan));
  const outlineFile = join(server.data, 'ypacarai-outline.geojson');
  writeFileSync(
    outlineFile,
    JSON.stringify({ type: 'Feature', properties: {}, geometry: { type: 'Polygon', coordinates: [ring] } }),
  );
  await p.goto(`${server.base}/#/missions`);
  await p.waitForSelector('#field-outline');
  const preview = async (file) => {
    await p.setInputFiles('#field-outline', file);
    await p.waitForFunction(
      (stem) =>
        new RegExp(`^${stem}: \\d+ × \\d+ grid, 100 m cells`).test(
          document.querySelector('#field-preview').textContent,
        ),
      file.split('/').pop().split('.')[0],
    );
    return (await p.textContent('#field-preview')).replace(/^[^:]+: /, '');
  };
  assert.equal(await preview(planFile), await preview(outlineFile));
  await p.close();
});

test("field mode operated from the page: readings from a CSV, a vehicle retired, each reading's age", async () => {
  const m = await api('POST', '/missions', {
    mode: 'field',
    planner: 'random',
    vehicles: [
      { name: 'alpha', sd: 0.02, start: { cell: [46, 28] } },
      { name: 'bravo', sd: 0.05, start: { cell: [46, 31] } },
    ],
  });
  const p = await page(`#/missions/${m.id}?step=0`);
  await p.waitForSelector('#readings-file');
  const now = Math.round(Date.now() / 1000);
  const csv = `vehicle,time,row,col,value\nalpha,${now - 30},46,28,0.41\nbravo,${now - 30},46,31,0.22\nbravo,${now},1,1,0.3\n`;
  await p.setInputFiles('#readings-file', {
    name: 'boats.csv',
    mimeType: 'text/csv',
    buffer: Buffer.from(csv),
  });
  await p.waitForFunction(() =>
    /^boats\.csv: 2 accepted/.test(document.querySelector('#readings-report').textContent),
  );
  assert.match(await p.textContent('#readings-report'), /1 refused; row 4: /);
  await p.waitForFunction(() =>
    /0\.4100/.test(document.querySelector('#last-readings tr[data-vehicle="alpha"]').textContent),
  );
  assert.match(await p.textContent('#last-readings tr[data-vehicle="alpha"] td.age'), /^\d+ s$/);
  if (shots) await p.screenshot({ path: join(shots, 'dashboard_field_operations.png'), fullPage: true });
  // A file that is not readings is refused in words, next to it.
  await p.setInputFiles('#readings-file', {
    name: 'notes.csv',
    mimeType: 'text/csv',
    buffer: Buffer.from('when,what\n1,2\n'),
  });
  await p.waitForFunction(() =>
    /^notes\.csv: no "vehicle" column/.test(document.querySelector('#field-error').textContent),
  );
  p.once('dialog', (d) => d.accept());
  await p.click('#last-readings tr[data-vehicle="bravo"] button.retire');
  await p.waitForFunction(() =>
    /retired$/.test(document.querySelector('#last-readings tr[data-vehicle="bravo"]').textContent),
  );
  assert.equal((await api('GET', `/missions/${m.id}`)).agents[1].retired, true);
  await p.close();
});

test('a vehicle added to a field mission under way, from the page: refused in words, then planned and reporting', async () => {
  const m = await api('POST', '/missions', {
    mode: 'field',
    planner: 'random',
    vehicles: [
      { name: 'alpha', sd: 0.02, start: { cell: [46, 28] } },
      { name: 'bravo', sd: 0.05, start: { cell: [46, 31] } },
    ],
  });
  await api('POST', `/missions/${m.id}/readings`, {
    readings: [
      { vehicle: 'alpha', cell: [46, 28], value: 0.3, time: 0 },
      { vehicle: 'bravo', cell: [46, 31], value: 0.2, time: 0 },
      { vehicle: 'alpha', cell: [44, 28], value: 0.4, time: 1 },
      { vehicle: 'bravo', cell: [44, 31], value: 0.3, time: 1 },
    ],
  });
  const p = await page(`#/missions/${m.id}?step=1&follow=1`);
  await p.waitForSelector('#add-vehicle');
  // The map view (the lake has a georeference) makes lon, lat the default start.
  await p.waitForFunction(() => document.querySelector('#new-vehicle-start-kind').value === 'lonlat', null, {
    timeout: ms(10000),
  });
  const add = async (name, sd, start) => {
    await p.fill('#new-vehicle-name', name);
    await p.fill('#new-vehicle-sd', sd);
    await p.selectOption('#new-vehicle-start-kind', 'cell');
    await p.fill('#new-vehicle-start', start);
    await p.click('#add-vehicle');
  };
  const said = async (pattern) => {
    await p.waitForFunction(
      (source) => new RegExp(source).test(document.querySelector('#field-error').textContent),
      pattern.source,
    );
    assert.equal(await p.isVisible('#field-error'), true);
  };
  await add('alpha', '0.03', '42, 28');
  await said(/^New vehicle's name: the mission has a vehicle "alpha" already$/);
  await add('charlie', '', '42, 28');
  await said(/^New vehicle's SD: a positive number/);
  await add('charlie', '0.03', '0, 0');
  await said(/^New vehicle's start: cell \(0, 0\) is not water on map ypacarai$/);
  await add('charlie', '0.03', '44, 28');
  await said(/^New vehicle's start: cell \(44, 28\) is where vehicle alpha is$/);
  assert.equal((await api('GET', `/missions/${m.id}`)).agents.length, 2); // nothing was added
  // Now a free cell: it joins at step 1, at its start; the error is gone.
  await add('charlie', '0.03', '42, 28');
  await p.waitForSelector('#last-readings tr[data-vehicle="charlie"]');
  assert.equal(await p.isVisible('#field-error'), false);
  const state = await api('GET', `/missions/${m.id}`);
  assert.equal(state.agents.length, 3);
  assert.equal(state.agents[2].joined_at, 1);
  assert.deepEqual(state.agents[2].position, [42, 28]);
  assert.match(await p.locator('#agents tbody tr').nth(2).innerText(), /^charlie\s+0\.030\s+/);
  await p.waitForSelector('a.vehicle-plan[download$="-charlie.plan"]');
  // Before it joined, the step says so.
  await p.fill('#step', '0');
  await p.waitForFunction(() =>
    document.querySelector('#agents tr.not-joined')?.textContent.includes('joins at step 1'),
  );
  // Planned with the others; its reading at its first waypoint makes it move.
  await p.click('#plan-next');
  await p.waitForFunction(() => document.querySelectorAll('#waypoints tr[data-vehicle]').length === 3);
  const plan = await api('GET', `/missions/${m.id}/next`);
  const to = plan.vehicles[2].waypoint.cell;
  await api('POST', `/missions/${m.id}/readings`, {
    readings: [{ vehicle: 'charlie', cell: to, value: 0.55, time: 2 }],
  });
  await p.waitForFunction(() =>
    /0\.5500/.test(document.querySelector('#last-readings tr[data-vehicle="charlie"]').textContent),
  );
  const steps = (await api('GET', `/missions/${m.id}/steps`)).items;
  assert.deepEqual(steps.at(-1).positions[2], to);
  assert.equal(steps[0].positions.length, 2);
  // At its last step: the newcomer's track from where it joined, on the frame and the map.
  await p.fill('#step', String(steps.length - 1));
  await p.waitForFunction(
    (t) =>
      document.querySelector('#geo-map')?.dataset.step === String(t) &&
      document.querySelector('#frames img')?.complete,
    steps.length - 1,
  );
  assert.equal(await p.locator('#geo-map .vehicle-label').count(), 3);
  if (shots) await p.screenshot({ path: join(shots, 'dashboard_field_vehicle_added.png'), fullPage: true });
  await p.close();
});

test('the map a crew can read: scale bar, legend with its scale, pointer lon/lat, vehicles named in their frame colours', async () => {
  const m = await api('POST', '/missions', {
    planner: 'lawnmower',
    seed: 2,
    sds: [0.091, 0.007, 0.056, 0.02],
  });
  await api('POST', `/missions/${m.id}/step`);
  const p = await page(`#/missions/${m.id}?step=1`);
  await p.waitForSelector('#geo-map .vehicle-label');
  assert.equal(await p.textContent('#geo-map .map-legend-title'), 'GP mean (normalized, 0 to 1)');
  assert.match(await p.textContent('#geo-map .leaflet-control-scale'), /^\d+ (m|km)$/);
  await p.locator('#geo-map').scrollIntoViewIfNeeded();
  const box = await p.locator('#geo-map').boundingBox();
  await p.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
  await p.mouse.move(box.x + box.width / 2 + 5, box.y + box.height / 2 + 5);
  await p.waitForFunction(() =>
    /^-57\.\d{5}, -25\.\d{5}$/.test(document.querySelector('#geo-map .map-cursor').textContent),
  );
  assert.deepEqual(await p.$$eval('#geo-map .vehicle-label', (ls) => ls.map((l) => l.textContent)), [
    'agent 0',
    'agent 1',
    'agent 2',
    'agent 3',
  ]);
  // The frames' colours: by SD rank, dark red (best sensor) to light orange (worst).
  const fills = await p.$$eval('#geo-map path.leaflet-interactive[fill-opacity="1"]', (ps) =>
    ps.map((q) => q.getAttribute('fill')),
  );
  assert.deepEqual(fills, ['rgb(255, 170, 60)', 'rgb(150, 0, 20)', 'rgb(220, 113, 47)', 'rgb(185, 57, 33)']);
  await p.selectOption('#geo-layer', 'uncertainty');
  await p.waitForFunction(
    () => document.querySelector('#geo-map .map-legend-title').textContent === 'GP std (normalized, 0 to 1)',
  );
  await p.close();
});

test("a mission's state and why it ended are shown; buttons that cannot act are disabled", async () => {
  const p = await page('#/missions');
  await p.waitForSelector('#create');
  await p.selectOption('#map', 'acoruna');
  await p.selectOption('#planner', 'lawnmower');
  // A missing seed is an error next to the button, never seed 0.
  const before = (await api('GET', '/missions')).items.length;
  await p.fill('#seed', '');
  await p.click('#create');
  await p.waitForSelector('#create-error:not([hidden])');
  assert.match(await p.textContent('#create-error'), /^Seed: a whole number of 0 or more/);
  assert.equal((await api('GET', '/missions')).items.length, before);
  await p.fill('#seed', '3');
  await p.click('#create');
  await p.waitForURL(/#\/missions\/m-/);
  await p.waitForSelector('#mission-state');
  assert.match(await p.textContent('#mission-state'), /^READY/);
  assert.equal(await p.isDisabled('#stop-run'), true);
  assert.equal(await p.isDisabled('#run'), false);
  await p.click('#run');
  // A Coruña's lawn mower from seed 3 runs into the shore: the fleet's collision limit ends it at step 10.
  await p.waitForFunction(
    () => /^FINISHED/.test(document.querySelector('#mission-state')?.textContent || ''),
    null,
    {
      timeout: ms(30000),
    },
  );
  assert.equal(
    await p.textContent('#mission-state'),
    'FINISHED — ended on its collision limit: 12 blocked moves, more than the 10 allowed',
  );
  assert.equal(await p.getAttribute('#step', 'max'), '10');
  for (const button of ['#run', '#step-once', '#stop-run'])
    assert.equal(await p.isDisabled(button), true, button);
  assert.equal(await p.getAttribute('#run', 'title'), 'the mission is finished');
  assert.equal(await p.isHidden('#error'), true);
  await p.close();
});

test('losing the server shows a banner at once; its return clears it and the stream goes on', async () => {
  const version = await api('GET', '/version');
  const m = await api('POST', '/missions', { planner: 'random', seed: 5 });
  const p = await page(`#/missions/${m.id}?step=0&follow=1`);
  await p.waitForSelector('#mission-state');
  assert.equal(await p.isHidden('#connection'), true);
  const port = Number(new URL(server.base).port);
  await server.kill();
  await p.waitForSelector('#connection.lost', { timeout: ms(10000) });
  assert.match(await p.textContent('#connection'), /^Lost the server at .*: reconnecting…$/);
  // The file's server from now on: stopped after its tests.
  shared.server = server = await startServer([], { data: server.data, port, wsPort: version.websocket_port });
  await p.waitForSelector('#connection.back', { timeout: ms(15000) });
  assert.equal(await p.textContent('#connection'), 'Reconnected to the server.');
  await p.waitForSelector('#connection', { state: 'hidden', timeout: ms(10000) });
  // The reopened stream carries the steps of a run started after the restart.
  await api('POST', `/missions/${m.id}/run`, { step_delay_ms: 0 });
  await p.waitForFunction(
    () => /^FINISHED/.test(document.querySelector('#mission-state')?.textContent || ''),
    null,
    {
      timeout: ms(30000),
    },
  );
  assert.ok(Number(await p.getAttribute('#step', 'max')) >= 36);
  await p.close();
});

test('no page error and no console error', () => {
  // A request that cannot reach a killed server is logged by Chromium as a failed load.
  const real = pageErrors.filter((e) => !/net::ERR_CONNECTION_REFUSED|ERR_CONNECTION_RESET/.test(e));
  assert.deepEqual(real, []);
});
