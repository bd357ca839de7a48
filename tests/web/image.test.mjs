// The container image, running (scripts/test-image starts it and sets LAKEWATCH_URL and
// LAKEWATCH_TOKEN): it serves the page, answers the API with the token and refuses it
// without, and a browser signs in, runs a mission and watches it stream over WebSocket.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { launchBrowser, watchAMission } from './harness.mjs';

const url = process.env.LAKEWATCH_URL;
const token = process.env.LAKEWATCH_TOKEN;
let browser;
const pageErrors = [];

before(async () => {
  assert.ok(url && token, 'LAKEWATCH_URL and LAKEWATCH_TOKEN name the running image');
  browser = await launchBrowser();
});

after(async () => {
  await browser?.close();
});

test('the page is served and the API needs the token', async () => {
  const page = await fetch(`${url}/`);
  assert.equal(page.status, 200);
  assert.match(await page.text(), /<script type="module" src="\/app.js">/);
  assert.equal((await fetch(`${url}/healthz`)).status, 200);
  const without = await fetch(`${url}/api/v1/maps`);
  assert.equal(without.status, 401);
  assert.equal((await without.json()).error_code, 'unauthorized');
  const wrong = await fetch(`${url}/api/v1/maps`, {
    headers: { Authorization: 'Bearer not-the-token-000000' },
  });
  assert.equal(wrong.status, 401);
  const maps = await fetch(`${url}/api/v1/maps`, { headers: { Authorization: `Bearer ${token}` } });
  assert.equal(maps.status, 200);
  assert.deepEqual(
    (await maps.json()).items.map((m) => m.name),
    ['acoruna', 'ypacarai'],
  );
  const version = await (
    await fetch(`${url}/api/v1/version`, { headers: { Authorization: `Bearer ${token}` } })
  ).json();
  assert.equal(version.token_required, true);
});

test('signed in, a mission runs and streams live over WebSocket', async () => {
  const sockets = await watchAMission(browser, url, token, pageErrors);
  assert.ok(sockets.length > 0 && sockets.every((s) => s.startsWith('ws://')), sockets.join(' '));
});

test('no uncaught errors and no console errors in any page', () => {
  assert.deepEqual(pageErrors, []);
});
