// The dashboard against a server that needs a token (lakewatch serve --print-token): the
// page asks for it, refuses a wrong one in words, and once signed in creates, runs and
// watches a mission live (frames carry the session cookie, the stream the subprotocol)
// and submits a tiny training job. Run by ctest (make test):
//   LAKEWATCH_BINARY=build/lakewatch node --test tests/web/signin.test.mjs
import { test, before } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { serverForFile, watchAMission, ms } from './harness.mjs';

const shots = process.env.LAKEWATCH_SCREENSHOTS;
const shared = serverForFile(['--print-token']);
const { page, errors: pageErrors } = shared;
let server, browser, token;

before(async () => {
  ({ server, browser } = await shared.ready);
  token = readFileSync(join(server.data, 'token'), 'utf8').trim();
  assert.match(server.output(), new RegExp(`made a new token in .*token`));
  assert.match(server.output(), new RegExp(`token ${token}`));
});

async function signIn(p, value) {
  await p.fill('#token', value);
  await p.click('#sign-in');
}

test('without the token the page asks for it; a wrong one is refused in words', async () => {
  const p = await page('#/missions');
  await p.waitForSelector('#signin');
  // A first visit is not an error: the form says what it needs, nothing is shown in red.
  assert.equal(await p.isHidden('#signin-message'), true);
  assert.equal(await p.isHidden('#error'), true);
  assert.match(await p.textContent('#signin'), /This server needs its token/);
  assert.equal(await p.locator('#create').count(), 0, 'nothing of the API is shown');
  await signIn(p, 'not-the-token-0000000000');
  await p.waitForFunction(() =>
    /that is not this server's token/.test(document.querySelector('#signin-message')?.textContent || ''),
  );
  assert.equal(await p.locator('#signin').count(), 1);
  if (shots) await p.screenshot({ path: join(shots, 'dashboard_signin.png') });
  await p.close();
});

test('signed in: create and run a mission, watch it stream live, see its frames', async () => {
  // Live steps arrive over the WebSocket (the token as its subprotocol) and the slider follows;
  // an <img> cannot send a header: the frames load with the session cookie.
  const sockets = await watchAMission(browser, server.base, token, pageErrors, async (p) => {
    // A reload keeps the sign-in for this browser session.
    await p.reload();
    await p.waitForSelector('#frames img');
    assert.equal(await p.locator('#signin').count(), 0);
  });
  assert.ok(sockets.length > 0 && sockets.every((s) => s.startsWith('ws://')), sockets.join(' '));
});

test('signed in: submit a tiny training job and see it finish', async () => {
  const p = await page('#/training');
  await signIn(p, token);
  await p.waitForSelector('#training-advanced summary');
  await p.click('#training-advanced summary');
  const config = {
    episodes: 12,
    learning_starts: 2,
    batch_size: 16,
    replay: { capacity: 5000 },
    eval: { every: 6, episodes: 1 },
  };
  await p.fill('#training-config', JSON.stringify(config));
  await p.click('#train-submit');
  await p.waitForURL(/#\/jobs\/j-/);
  await p.waitForFunction(
    () => /SUCCEEDED/.test(document.querySelector('#job-progress')?.textContent || ''),
    null,
    { timeout: ms(120000) },
  );
  await p.waitForSelector('#artifacts a');
  // Signing out shows the form again; the API refuses the page until it signs in anew.
  await p.click('#sign-out');
  await p.waitForSelector('#signin');
  const status = await p.evaluate(async () => (await fetch('/api/v1/jobs')).status);
  assert.equal(status, 401);
  await p.close();
});

test('no uncaught errors and no console errors in any page', () => {
  assert.deepEqual(pageErrors, []);
});
