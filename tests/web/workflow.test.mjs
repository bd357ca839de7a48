// The loop the dashboard exists for, in Chromium against its own server: a policy from a
// tiny training job picked by name in the mission form, the mission it plans inspected, the
// policy evaluated against the heuristics from its registry page; a mission's state and why
// it ended, with the buttons that cannot act disabled; the banner when the server is lost,
// gone again once it is back.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { startServer, launchBrowser, recordErrors, ms } from './harness.mjs';

let server;
let browser;
const pageErrors = [];

before(async () => {
  server = await startServer();
  browser = await launchBrowser();
});

after(async () => {
  await browser?.close();
  server?.stop();
});

async function page(path) {
  const p = await browser.newPage({ viewport: { width: 1400, height: 1000 } });
  recordErrors(p, path, pageErrors);
  await p.goto(`${server.base}/${path}`);
  return p;
}

async function api(method, path, body) {
  const r = await fetch(`${server.base}/api/v1${path}`, {
    method,
    headers: body ? { 'Content-Type': 'application/json' } : {},
    body: body ? JSON.stringify(body) : undefined,
  });
  const text = await r.text();
  if (!r.ok) assert.fail(`${method} ${path}: ${r.status} ${text}`);
  return text ? JSON.parse(text) : null;
}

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
  server = await startServer([], { data: server.data, port, wsPort: version.websocket_port });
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
