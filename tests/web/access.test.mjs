// Every page of the dashboard on a phone's width and by keyboard, in Chromium: at 390 px
// nothing scrolls the page sideways; axe-core (npm, run in the page) finds no serious or
// critical violation; a skip link is the first stop and leads past the header; focus is
// visible. The pages are filled first (a mission run to its end, a field mission with
// readings, a finished training and evaluation job), so that their tables and charts are
// there to be audited.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { createRequire } from 'node:module';
import { startServer, launchBrowser, recordErrors, callApi, ms } from './harness.mjs';

const axeSource = readFileSync(createRequire(import.meta.url).resolve('axe-core/axe.min.js'), 'utf8');

let server, locked, browser;
const pageErrors = [];
const made = {};

const api = (method, path, body) => callApi(server.base, method, path, body);

async function until(what, check) {
  for (const end = Date.now() + ms(120000); !(await check()); await new Promise((ok) => setTimeout(ok, 200)))
    if (Date.now() > end) assert.fail(`never: ${what}`);
}

before(async () => {
  server = await startServer();
  locked = await startServer(['--print-token']);
  browser = await launchBrowser();
  const runTo = async (body) => {
    const m = await api('POST', '/missions', body);
    await api('POST', `/missions/${m.id}/run`, { step_delay_ms: 0 });
    await until(`${m.id} finished`, async () => (await api('GET', `/missions/${m.id}`)).state === 'FINISHED');
    return m.id;
  };
  made.mission = await runTo({ planner: 'lawnmower', seed: 1 });
  made.other = await runTo({ planner: 'random', seed: 1 });
  const field = await api('POST', '/missions', {
    mode: 'field',
    planner: 'lawnmower',
    vehicles: [
      { name: 'alpha', sd: 0.02, start: { cell: [46, 28] } },
      { name: 'bravo', sd: 0.05, start: { cell: [46, 31] } },
    ],
  });
  await api('POST', `/missions/${field.id}/readings`, {
    readings: [{ vehicle: 'alpha', cell: [46, 28], value: 0.4, time: 1 }],
  });
  await api('GET', `/missions/${field.id}/next?horizon=3`);
  made.field = field.id;
  const job = async (body) => {
    const j = await api('POST', '/jobs', body);
    await until(`${j.id} over`, async () => (await api('GET', `/jobs/${j.id}`)).state === 'SUCCEEDED');
    return j.id;
  };
  made.train = await job({
    type: 'train',
    spec: {
      episodes: 4,
      learning_starts: 2,
      batch_size: 16,
      replay: { capacity: 20000 },
      eval: { every: 2, episodes: 1 },
    },
  });
  made.evaluate = await job({
    type: 'evaluate',
    spec: { evaluation: { sds_sets: [[0.007, 0.02]], planners: ['lawnmower', 'random'], episodes: 2 } },
  });
});

after(async () => {
  await browser?.close();
  server?.stop();
  locked?.stop();
});

const pages = () => [
  ['missions', '#/missions', '#create'],
  ['mission', `#/missions/${made.mission}?step=5`, '#frames img'],
  ['field mission', `#/missions/${made.field}?step=0`, '#waypoints tr'],
  ['compare form', '#/compare', '#compare-start'],
  ['compare', `#/compare?missions=${made.mission},${made.other}&step=3`, '#frames img'],
  ['training', '#/training', '#train-submit'],
  ['evaluations', '#/evaluations', '#eval-submit'],
  ['training job', `#/jobs/${made.train}`, '#train-curves .uplot'],
  ['evaluation job', `#/jobs/${made.evaluate}`, '#result-table tbody tr'],
  ['policies', '#/policies', '#policies tbody tr'],
  ['policy', '#/policies/ddqn-any-lake', '#policy-evaluate'],
];

async function open(base, path, ready, width) {
  // The page's Content-Security-Policy allows its own scripts only: the audit's script is
  // let in by the browser (bypassCSP), the page itself runs as served.
  const p = await browser.newPage({ viewport: { width, height: 844 }, bypassCSP: true });
  recordErrors(p, `${path} at ${width} px`, pageErrors);
  await p.goto(`${base}/${path}`);
  await p.waitForSelector(ready, { timeout: ms(30000) });
  await p.waitForTimeout(ms(400)); // the map tiles and charts that follow
  return p;
}

// axe-core's violations of impact serious or critical, each as "rule: the first element".
async function seriousFindings(p) {
  await p.addScriptTag({ content: axeSource });
  const found = await p.evaluate(async () => {
    const r = await window.axe.run(document, { resultTypes: ['violations'] });
    return r.violations.map((v) => ({
      id: v.id,
      impact: v.impact,
      help: v.help,
      node: v.nodes[0]?.target.join(' '),
    }));
  });
  return found.filter((v) => v.impact === 'serious' || v.impact === 'critical');
}

test('every page at 390 px wide: no sideways scroll', async () => {
  for (const [name, path, ready] of pages()) {
    const p = await open(server.base, path, ready, 390);
    const wide = await p.evaluate(() => document.documentElement.scrollWidth);
    assert.ok(wide <= 390, `${name}: the page is ${wide} px wide at 390`);
    await p.close();
  }
});

test('axe-core finds nothing serious or critical on any page', async () => {
  const findings = [];
  for (const [name, path, ready] of pages()) {
    for (const width of [1280, 390]) {
      const p = await open(server.base, path, ready, width);
      for (const v of await seriousFindings(p))
        findings.push(`${name} at ${width} px: ${v.id} (${v.help}) at ${v.node}`);
      await p.close();
    }
  }
  // The sign-in form of a server that needs its token.
  const p = await open(locked.base, '#/missions', '#signin', 390);
  for (const v of await seriousFindings(p)) findings.push(`sign-in: ${v.id} (${v.help}) at ${v.node}`);
  assert.equal(await p.evaluate(() => document.documentElement.scrollWidth), 390);
  await p.close();
  assert.deepEqual(findings, []);
});

test('by keyboard: the skip link is the first stop and leads past the header; focus is visible', async () => {
  const p = await open(server.base, '#/missions', '#create', 1280);
  await p.keyboard.press('Tab');
  assert.equal(await p.evaluate(() => document.activeElement.id), 'skip-link');
  assert.equal(await p.isVisible('#skip-link'), true);
  const ring = await p.evaluate(() => getComputedStyle(document.activeElement).outlineStyle);
  assert.equal(ring, 'solid');
  await p.keyboard.press('Enter');
  assert.equal(await p.evaluate(() => document.activeElement.id), 'view');
  // The next stop is in the view, not the header's menu.
  await p.keyboard.press('Tab');
  assert.equal(await p.evaluate(() => !!document.activeElement.closest('main')), true);
  // The first stop in the view takes the keyboard to the new mission's first field.
  assert.equal(await p.evaluate(() => document.activeElement.id), 'goto-new-mission');
  await p.keyboard.press('Enter');
  assert.equal(await p.evaluate(() => document.activeElement.id), 'map');
  await p.keyboard.press('Shift+Tab');
  assert.equal(await p.evaluate(() => !!document.activeElement.closest('main')), true);
  await p.close();
});

test('no page error and no console error', () => {
  assert.deepEqual(pageErrors, []);
});
