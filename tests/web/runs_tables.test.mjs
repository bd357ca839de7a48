// The missions and jobs lists of the page against a server with more runs than one page:
// newest first, "Older missions" pages on, an empty server says so. Their own server, so that
// the many runs made here change no other test's lists.
import { test, before } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { serverForFile, ms } from './harness.mjs';

const shots = process.env.LAKEWATCH_SCREENSHOTS;

const shared = serverForFile();
const { page, errors: pageErrors } = shared;
let server;
let browser;
before(async () => ({ server, browser } = await shared.ready));

async function post(path, body) {
  for (;;) {
    const r = await fetch(`${server.base}/api/v1${path}`, {
      method: 'POST',
      headers: { 'Content-Type': 'application/json' },
      body: JSON.stringify(body),
    });
    // A full job queue says when to come back; a test that makes many jobs waits for it.
    if (r.status === 429) {
      await new Promise((ok) => setTimeout(ok, ms(200)));
      continue;
    }
    if (r.status !== 201) assert.fail(`${path}: ${r.status} ${await r.text()}`);
    return r.json();
  }
}

const ids = (p, table) =>
  p.$$eval(`${table} tbody tr td:first-child a`, (as) => as.map((a) => a.textContent));

test('an empty server says it has no missions yet', async () => {
  const p = await page('#/missions');
  await p.waitForSelector('#missions-none:not([hidden])');
  assert.equal(await p.locator('#missions tbody tr').count(), 0);
  assert.ok(await p.locator('#missions-older').isHidden());
  await p.close();
});

test('with 60 missions the newest is first, and "Older missions" pages on in order', async () => {
  const made = [];
  for (let k = 0; k < 60; ++k) made.push((await post('/missions', { planner: 'random', seed: k })).id);
  const p = await page('#/missions');
  await p.waitForSelector('#missions tbody tr');
  const first = await ids(p, '#missions');
  assert.deepEqual(first, made.slice(-10).reverse());
  assert.ok(await p.locator('#missions-none').isHidden());
  await p.click('#missions-older');
  await p.waitForFunction(() => document.querySelectorAll('#missions tbody tr').length === 20);
  assert.deepEqual(await ids(p, '#missions'), made.slice(-20).reverse());
  await p.close();
});

test('the missions table sorts, filters, searches, labels, archives and deletes, through the server', async () => {
  const mowers = [];
  for (let k = 0; k < 2; ++k)
    mowers.push((await post('/missions', { planner: 'lawnmower', seed: 100 + k })).id);
  const p = await page('#/missions');
  await p.waitForSelector('#missions tbody tr');
  const get = async (query) => (await fetch(`${server.base}/api/v1/missions?${query}`)).json();
  const shownIds = () => ids(p, '#missions');
  const settled = (n) =>
    p.waitForFunction((k) => document.querySelectorAll('#missions tbody tr').length === k, n);
  // A header sorts by its column on the server, then the other way.
  await p.click('#missions th:has(button:text-is("RMSE")) button');
  await p.waitForSelector('#missions th[aria-sort="ascending"]');
  const ascending = (await get('sort=rmse&dir=asc&limit=10')).items.map((m) => m.id);
  await p.waitForFunction(
    (want) =>
      [...document.querySelectorAll('#missions tbody tr td:first-child a')]
        .map((a) => a.textContent)
        .join() === want,
    ascending.join(),
  );
  await p.click('#missions th:has(button:text-is("RMSE")) button');
  await p.waitForSelector('#missions th[aria-sort="descending"]');
  const descending = (await get('sort=rmse&dir=desc&limit=10')).items.map((m) => m.id);
  await p.waitForFunction(
    (want) =>
      [...document.querySelectorAll('#missions tbody tr td:first-child a')]
        .map((a) => a.textContent)
        .join() === want,
    descending.join(),
  );
  // A filter, with its count.
  await p.selectOption('#missions-filter-planner', 'lawnmower');
  await settled(2);
  assert.deepEqual(new Set(await shownIds()), new Set(mowers));
  assert.equal(await p.textContent('#missions-count'), '2 of 2 missions');
  // Labels: named and tagged in the row, then found by the search.
  await p.click(`#missions tr[data-mission="${mowers[0]}"] .edit-labels`);
  await p.fill('.labels-row .label-name', 'North bay');
  await p.fill('.labels-row .label-tags', 'cal east-shore');
  await p.fill('.labels-row .label-notes', 'calibration run');
  await p.click('.labels-row .save-labels');
  await p.waitForFunction(
    (id) => /North bay/.test(document.querySelector(`#missions tr[data-mission="${id}"]`)?.textContent || ''),
    mowers[0],
  );
  const labelled = (await (await fetch(`${server.base}/api/v1/missions?q=north`)).json()).items;
  assert.deepEqual(
    labelled.map((m) => [m.id, m.name, m.tags, m.notes]),
    [[mowers[0], 'North bay', ['cal', 'east-shore'], 'calibration run']],
  );
  // A bad tag is refused next to the editor, nothing saved.
  await p.click(`#missions tr[data-mission="${mowers[1]}"] .edit-labels`);
  await p.fill('.labels-row .label-tags', 'no/slash');
  await p.click('.labels-row .save-labels');
  await p.waitForSelector('.labels-row .field-error:not([hidden])');
  assert.match(await p.textContent('.labels-row .field-error'), /^Tags: "no\/slash" is not a tag/);
  if (shots) await p.screenshot({ path: join(shots, 'dashboard_runs_table.png') });
  await p.selectOption('#missions-filter-planner', '');
  await p.fill('#missions-search', 'north');
  await settled(1);
  assert.deepEqual(await shownIds(), [mowers[0]]);
  // Archived: out of the table, there when asked for.
  await p.click(`#missions tr[data-mission="${mowers[0]}"] .archive`);
  await settled(0);
  assert.equal(
    await p.textContent('#missions-none'),
    'No mission matches: change the search or the filters.',
  );
  await p.selectOption('#missions-archived', 'only');
  await settled(1);
  // Deleted after a confirmation: gone from the server.
  p.once('dialog', (d) => d.accept());
  await p.click(`#missions tr[data-mission="${mowers[0]}"] .delete`);
  await settled(0);
  assert.equal((await fetch(`${server.base}/api/v1/missions/${mowers[0]}`)).status, 404);
  await p.close();
});

test('with 120 jobs the newest of each list is first', async () => {
  // Tiny evaluations, so that 120 of them run in seconds.
  const spec = {
    fleet: { budget: 6 },
    evaluation: { sds_sets: [[0.05, 0.1]], planners: ['random'], episodes: 1 },
    shards: 1,
  };
  const made = [];
  for (let k = 0; k < 120; ++k) made.push((await post('/jobs', { type: 'evaluate', spec })).id);
  for (const [path, table] of [
    ['#/missions', '#all-jobs'],
    ['#/evaluations', '#evaluate-jobs'],
  ]) {
    const p = await page(path);
    await p.waitForSelector(`${table} tbody tr`);
    const shown = await ids(p, table);
    assert.equal(shown[0], made[made.length - 1], `${path}: the newest job is not first`);
    assert.deepEqual(shown.slice(0, 10), made.slice(-10).reverse());
    await p.close();
  }
});

test('no uncaught errors and no console errors in these pages', () => {
  assert.deepEqual(pageErrors, []);
});
