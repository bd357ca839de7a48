// What the browser tests share: the real `lakewatch serve` on free ports, and Debian's
// Chromium driven by playwright-core (never a downloaded browser).
import { spawn } from 'node:child_process';
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, dirname, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { before, after } from 'node:test';
import { chromium } from 'playwright-core';

const here = dirname(fileURLToPath(import.meta.url));
export const root = resolve(here, '../..');
export const binary = process.env.LAKEWATCH_BINARY || join(root, 'build/lakewatch');
// Under the sanitizers (make sanitize) the server runs several times slower: every wait
// scales by LAKEWATCH_TEST_SLOWDOWN (1 by default).
export const slowdown = Math.max(1, Number(process.env.LAKEWATCH_TEST_SLOWDOWN) || 1);
export const ms = (n) => n * slowdown;

// Starts the server on a fresh data folder with `extra` flags; resolves to
// { base, data, output(), waitForOutput(pattern), stop(), kill() } once it prints its
// address. `again`: { data, port, wsPort } of a server killed before, to start it anew on
// its folder and ports (a restart, as the page sees one).
export async function startServer(extra = [], again = null) {
  const data = again ? again.data : mkdtempSync(join(tmpdir(), 'lakewatch-web-'));
  const server = spawn(binary, [
    'serve',
    '--port',
    String(again ? again.port : 0),
    '--ws-port',
    String(again ? again.wsPort : 0),
    '--data-dir',
    data,
    '--web-dir',
    join(root, 'web'),
    ...extra.map((a) => a.replaceAll('{data}', data)),
  ]);
  let out = '';
  const base = await new Promise((ok, fail) => {
    server.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/(https?):\/\/127\.0\.0\.1:(\d+)\//);
      if (m) ok(`${m[1]}://127.0.0.1:${m[2]}`);
    });
    server.stderr.on('data', (d) => {
      out += d;
    });
    server.on('exit', (code) => fail(new Error(`lakewatch serve exited with ${code}: ${out}`)));
    setTimeout(() => fail(new Error(`lakewatch serve did not start: ${out}`)), ms(30000));
  });
  return {
    base,
    data,
    output: () => out,
    // Lines printed after the address line (e.g. the --trust-proxy notice) come a moment later.
    waitForOutput: async (pattern, ms = 10000) => {
      for (const end = Date.now() + ms; !pattern.test(out); await new Promise((r) => setTimeout(r, 50)))
        if (Date.now() > end) throw new Error(`lakewatch serve never printed ${pattern}: ${out}`);
    },
    stop: () => {
      server.kill('SIGTERM');
      rmSync(data, { recursive: true, force: true });
    },
    // Gone at once, as a crash or a pulled cable: its folder stays for a restart.
    kill: () =>
      new Promise((ok) => {
        server.on('exit', ok);
        server.kill('SIGKILL');
      }),
  };
}

// A JSON request to the API of the server at `base` (no token): its answer, or an error
// naming the request and what the server said.
export async function callApi(base, method, path, body) {
  const r = await fetch(`${base}/api/v1${path}`, {
    method,
    headers: body ? { 'Content-Type': 'application/json' } : {},
    body: body ? JSON.stringify(body) : undefined,
  });
  const text = await r.text();
  if (!r.ok) throw new Error(`${method} ${path}: ${r.status} ${text}`);
  return text ? JSON.parse(text) : null;
}

export function launchBrowser() {
  return chromium.launch({
    executablePath: '/usr/bin/chromium',
    headless: true, // playwright passes --headless and a fresh --user-data-dir itself
    args: [
      '--no-sandbox',
      '--disable-gpu',
      '--disable-background-networking',
      '--disable-component-update',
      '--disable-sync',
      '--no-first-run',
    ],
  });
}

// Records what a page must never do: throw, or log an error to the console. A request the
// test makes fail on purpose (a 4xx shown in words on the page) is logged by Chromium as
// "Failed to load resource: ... status of 4xx": that one is expected and not recorded.
export function recordErrors(page, label, errors) {
  page.on('pageerror', (e) => errors.push(`${label}: ${e.message}`));
  page.on('console', (m) => {
    if (m.type() !== 'error') return;
    if (/^Failed to load resource: the server responded with a status of 4\d\d/.test(m.text())) return;
    errors.push(`${label}: console: ${m.text()}`);
  });
}

// In a fresh browser context at `url` (a self-signed certificate accepted): signs in with
// `token`, creates and runs a lawn-mower mission and waits for its live steps and a frame;
// then runs the caller's `more(page)` checks; returns the WebSocket URLs the page opened.
// Page errors go to `errors`.
export async function watchAMission(browser, url, token, errors, more = async () => {}) {
  const context = await browser.newContext({
    ignoreHTTPSErrors: true,
    viewport: { width: 1400, height: 1000 },
  });
  const p = await context.newPage();
  recordErrors(p, url, errors);
  const sockets = [];
  p.on('websocket', (ws) => sockets.push(ws.url()));
  await p.goto(`${url}/#/missions`);
  await p.waitForSelector('#signin');
  await p.fill('#token', token);
  await p.click('#sign-in');
  await p.waitForSelector('#create-run');
  await p.click('button[data-preset="Combination 1"]');
  await p.selectOption('#planner', 'lawnmower');
  await p.click('#create-run');
  await p.waitForURL(/#\/missions\/m-[0-9a-f]{16}/);
  await p.waitForFunction(() => Number(document.querySelector('#step')?.max) >= 36, null, {
    timeout: ms(30000),
  });
  await p.waitForFunction(
    () => {
      const i = document.querySelector('#frames img');
      return i && i.complete && i.naturalWidth > 0;
    },
    null,
    { timeout: ms(30000) },
  );
  const shown = await p.textContent('#error');
  if (shown) throw new Error(`the page shows an error: ${shown}`);
  // The session cookie is Secure over TLS.
  const cookie = (await context.cookies()).find((c) => c.name === 'lakewatch_token');
  if (!cookie || cookie.secure !== url.startsWith('https:'))
    throw new Error(`session cookie: ${JSON.stringify(cookie)}`);
  await more(p);
  await context.close();
  return sockets;
}

// One server (started with `extra` flags) and one browser for a test file's tests, started
// before them and stopped after: { server, browser, errors, page(path), ready }. ready
// resolves once both are started (node runs a file's top-level before hooks without waiting
// for one another: a hook of the file awaits it). page(path) opens the server's `path`
// 1400 px wide (with `pageOptions`), its uncaught errors kept in `errors`, which must stay empty.
export function serverForFile(extra = [], pageOptions = {}) {
  const shared = { server: null, browser: null, errors: [] };
  let settle;
  shared.ready = new Promise((ok, fail) => (settle = { ok, fail }));
  before(async () => {
    try {
      shared.server = await startServer(extra);
      shared.browser = await launchBrowser();
      settle.ok(shared);
    } catch (e) {
      settle.fail(e);
      throw e;
    }
  });
  after(async () => {
    await shared.browser?.close();
    shared.server?.stop();
  });
  shared.page = async (path) => {
    const p = await shared.browser.newPage({ viewport: { width: 1400, height: 1000 }, ...pageOptions });
    recordErrors(p, path, shared.errors);
    await p.goto(`${shared.server.base}/${path}`);
    return p;
  };
  return shared;
}
