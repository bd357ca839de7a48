// A field mission driven end to end over MAVLink (docs/field-link.md): four fake ArduPilot
// Rover boats (scripts/fake-rover, node-mavlink: not Lakewatch's codec) on loopback with 10 %
// packet loss each way and reordering, linked by the server; one boat's link drops for a while.
// And a link that a restarted server cannot open again, shown on the page and forgotten there.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { spawn, execFileSync } from 'node:child_process';
import { createSocket } from 'node:dgram';
import { mkdtempSync, readFileSync, writeFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { binary, root, startServer, callApi, ms, launchBrowser, recordErrors } from './harness.mjs';

const sleep = (t) => new Promise((r) => setTimeout(r, t));

test(
  'four fake boats over MAVLink with 10 % loss: fenced, routed, mapped; a dropped link is lost within 3 s and held',
  { timeout: ms(240000) },
  async () => {
    const dir = mkdtempSync(join(tmpdir(), 'lakewatch-link-'));
    const config = join(dir, 'config.json');
    writeFileSync(config, JSON.stringify({ fleet: { budget: 50 } }));
    const lakeFile = join(dir, 'lake.json');
    execFileSync(binary, [
      'field-sim',
      '--write-lake',
      lakeFile,
      '--seed',
      '3',
      '--episode',
      '2',
      '--config',
      config,
    ]);
    const doc = JSON.parse(readFileSync(lakeFile, 'utf8'));
    const server = await startServer();
    // The crew's page: the mission's link panel connects the boats and commands them.
    const browser = await launchBrowser();
    const errors = [];
    const page = await browser.newPage({ viewport: { width: 1400, height: 1000 } });
    recordErrors(page, 'mission page', errors);
    const mission = await callApi(server.base, 'POST', '/missions', doc.mission);
    const id = mission.id;
    await page.goto(`${server.base}/#/missions/${id}`);
    await page.waitForSelector('#link-endpoint-3');
    const port = 20000 + Math.floor(Math.random() * 20000);
    const dropAt = 8;
    const dropFor = 6;
    const rover = spawn('node', [
      join(root, 'scripts/fake-rover/fake-rover.mjs'),
      '--lake',
      lakeFile,
      '--port',
      String(port),
      '--speed',
      '250',
      '--reading-hz',
      '4',
      '--loss',
      '0.1',
      '--reorder',
      '0.1',
      '--duplicate',
      '0.02',
      '--seed',
      '7',
      '--drop-link',
      `asv-3:${dropAt}:${dropFor}`,
    ]);
    let roverOut = '';
    rover.stdout.on('data', (d) => (roverOut += d));
    rover.stderr.on('data', (d) => (roverOut += d));
    const roverStarted = Date.now();
    try {
      for (const end = Date.now() + 10000; !roverOut.includes('boats on udp'); await sleep(50))
        assert.ok(Date.now() < end, `the fake boats did not start: ${roverOut}`);
      // Bad settings are refused in words: by the page, and by the API.
      await page.fill('#link-endpoint-0', 'tcp:1.2.3.4:5');
      await page.click('#link-connect');
      await page.waitForFunction(() =>
        /asv-0: endpoint "tcp:1.2.3.4:5": expected udp/.test(
          document.querySelector('#link-error').textContent,
        ),
      );
      const bad = await fetch(`${server.base}/api/v1/missions/${id}/link`, {
        method: 'POST',
        headers: { 'Content-Type': 'application/json' },
        body: JSON.stringify({ vehicles: [{ name: 'asv-0', endpoint: 'tcp:1.2.3.4:5' }] }),
      });
      assert.equal(bad.status, 400);
      assert.match((await bad.json()).message, /scheme must be udp or udpin/);
      for (let i = 0; i < 4; i++) await page.fill(`#link-endpoint-${i}`, `udp:127.0.0.1:${port + i}`);
      await page.fill('#link-replan', '0.5');
      await page.click('#link-timing summary');
      await page.fill('#link-timeout', '0.2');
      await page.click('#link-connect');
      await page.waitForSelector('#link-live:not([hidden])');
      const link = await callApi(server.base, 'GET', `/missions/${id}/link`);
      assert.equal(link.vehicles.length, 4);
      assert.equal(link.settings.timeout_s, 0.2);
      assert.equal(link.settings.replan_s, 0.5);
      assert.equal(link.settings.on_link_loss, 'hold');
      const shots = process.env.LAKEWATCH_SCREENSHOTS;
      let shot = false;

      let lostAt = null;
      let heldWhileLost = false;
      let back = false;
      let state;
      for (const end = Date.now() + ms(150000); Date.now() < end; await sleep(250)) {
        state = await callApi(server.base, 'GET', `/missions/${id}/link`);
        const lost = state.vehicles[3];
        const t = (Date.now() - roverStarted) / 1000;
        if (lost.state === 'lost' && lostAt === null) lostAt = t;
        if (lost.state === 'lost' && /HOLD \(link lost\)/.test(lost.last_command)) heldWhileLost = true;
        if (lost.state === 'lost' && lostAt === t) {
          // The page shows it lost (it reads the link each second), its commands off.
          await page.waitForFunction(
            () => {
              const row = document.querySelector('#link-table tr[data-vehicle="asv-3"]');
              return (
                row?.querySelector('.link-state').textContent === 'lost' &&
                row.querySelector('.link-resume').disabled
              );
            },
            null,
            { timeout: 2500 },
          );
          if (shots)
            await page.locator('#link-panel').screenshot({ path: join(shots, 'dashboard_field_link.png') });
        }
        if (lostAt !== null && lost.state === 'connected' && !back) {
          back = true;
          // The loss policy held it; going on is the crew's call (Lakewatch changes no mode
          // unasked): the page's Resume.
          await page.click('#link-table tr[data-vehicle="asv-3"] .link-resume:not([disabled])');
        }
        if (shots && !shot && state.vehicles.every((v) => v.uploads_verified > 1) && lostAt === null) {
          shot = true;
          await page.screenshot({ path: join(shots, 'field_link_1400.png'), fullPage: true });
        }
        const m = await callApi(server.base, 'GET', `/missions/${id}`);
        if (m.state === 'FINISHED' && back) break;
      }
      const m = await callApi(server.base, 'GET', `/missions/${id}`);
      assert.equal(m.state, 'FINISHED', `the mission did not finish: ${JSON.stringify(state)}`);
      assert.ok(lostAt !== null, 'the dropped boat was never shown lost');
      // Its heartbeats stop at dropAt; lost_after_s is 2: shown lost within 3 s of the drop.
      assert.ok(lostAt - dropAt <= 3, `shown lost ${(lostAt - dropAt).toFixed(1)} s after the drop`);
      assert.ok(heldWhileLost, 'HOLD was not sent to the lost boat');
      assert.ok(back, 'the boat never came back');
      assert.match(state.vehicles[3].last_command, /AUTO \(asked\)/, "the page's Resume was not sent");
      // At a phone's width the panel fits (its table scrolls inside itself).
      await page.setViewportSize({ width: 390, height: 900 });
      await page.waitForTimeout(300);
      if (shots) await page.screenshot({ path: join(shots, 'field_link_390.png'), fullPage: true });
      const wide = await page.evaluate(() => {
        const over = [...document.querySelectorAll('body *')]
          .filter((e) => e.getBoundingClientRect().right > 392 && e.offsetParent !== null)
          .map((e) => `${e.tagName}#${e.id}.${e.className}`);
        return `${document.documentElement.scrollWidth} px (${over.slice(0, 5).join(', ')})`;
      });
      assert.ok(wide.startsWith('390 '), `the page is ${wide} wide at 390 px`);
      assert.deepEqual(errors, []);
      for (const v of state.vehicles) {
        assert.equal(v.fence.state, 'verified', `${v.name}: fence ${JSON.stringify(v.fence)}`);
        assert.ok(v.uploads_verified > 0, `${v.name}: no route verified`);
        assert.ok(v.readings > 10, `${v.name}: ${v.readings} readings`);
      }
      for (const v of state.vehicles.slice(0, 3))
        assert.equal(v.uploads_failed, 0, `${v.name}: ${v.upload.last_failure}`);
      assert.ok(state.readings_posted > 100, `${state.readings_posted} readings posted`);

      // The map against the lake's truth, beside the same mission in simulation mode.
      const cells = (await callApi(server.base, 'GET', `/missions/${id}/map.geojson`)).features;
      let sum = 0;
      for (const f of cells)
        sum += (f.properties.mean - doc.lake.truth[f.properties.row][f.properties.col]) ** 2;
      const rmse = Math.sqrt(sum / cells.length);
      const sim = execFileSync(binary, [
        'mission',
        '--seed',
        '3',
        '--episode',
        '2',
        '--config',
        config,
        '--planner',
        'ddqn',
        '--quiet',
      ]).toString();
      const simRmse = Number(sim.match(/RMSE 33\/66\/100% [\d.]+ \/ [\d.]+ \/ ([\d.]+)/)[1]);
      console.log(
        `field link: map RMSE ${rmse.toFixed(4)} vs simulation ${simRmse.toFixed(4)}; latency p50 ${state.latency_ms.p50?.toFixed(0)} ms, p95 ${state.latency_ms.p95?.toFixed(0)} ms over ${state.latency_ms.samples} uploads; lost after ${(lostAt - dropAt).toFixed(1)} s`,
      );
      assert.ok(rmse <= 1.1 * simRmse, `map RMSE ${rmse} vs ${simRmse} in simulation mode`);

      // The boats followed their routes (the fake's own account), and the .tlog reads back.
      const tlog = Buffer.from(
        await (await fetch(`${server.base}/api/v1/missions/${id}/link/vehicles/asv-0/tlog`)).arrayBuffer(),
      );
      assert.ok(tlog.length > 1000);
      assert.equal(tlog[8], 0xfd);
      // Replayed from the page into a new mission like it: asv-0's readings again.
      const live = (await (await fetch(`${server.base}/api/v1/missions/${id}/readings.csv`)).text())
        .split('\n')
        .filter((l) => l.startsWith('asv-0,')).length;
      const again = await callApi(server.base, 'POST', '/missions', doc.mission);
      await page.goto(`${server.base}/#/missions/${again.id}`);
      await page.waitForSelector('#tlog-vehicle');
      await page.selectOption('#tlog-vehicle', 'asv-0');
      await page.setInputFiles('#readings-file', {
        name: 'asv-0.tlog',
        mimeType: 'application/octet-stream',
        buffer: tlog,
      });
      await page.waitForFunction(() =>
        /asv-0\.tlog \(asv-0\): \d+ readings/.test(document.querySelector('#readings-report').textContent),
      );
      const report = await page.textContent('#readings-report');
      const accepted = Number(report.match(/(\d+) accepted/)[1]);
      console.log(`replay: ${report}; the live mission took ${live} of asv-0's`);
      // As many as the live link got in, or more: the live batches refuse a reordered reading
      // older than one already in; the replay posts the log in time order.
      assert.ok(accepted >= 0.9 * live, `${report}; live: ${live}`);
      rover.kill('SIGTERM');
      await new Promise((r) => rover.on('exit', r));
      const summary = JSON.parse(roverOut.trim().split('\n').pop());
      for (const b of summary.boats) {
        assert.ok(b.reached > 0, `${b.name} reached no waypoint`);
        assert.ok(b.fence_items > 2, `${b.name}: no fence`);
      }
      await callApi(server.base, 'DELETE', `/missions/${id}/link`);
    } finally {
      rover.kill('SIGKILL');
      await browser.close();
      server.stop();
      rmSync(dir, { recursive: true, force: true });
    }
  },
);

test(
  'a link the restarted server cannot open again is shown with its reason and settings, and forgotten from the page',
  { timeout: ms(60000) },
  async () => {
    let server = await startServer();
    const browser = await launchBrowser();
    const errors = [];
    const squatter = createSocket('udp4');
    try {
      const mission = await callApi(server.base, 'POST', '/missions', {
        mode: 'field',
        planner: 'lawnmower',
        budget: 20,
        vehicles: [
          { name: 'alpha', sd: 0.01, start: { cell: [46, 28] } },
          { name: 'bravo', sd: 0.05, start: { cell: [46, 31] } },
        ],
      });
      const port = 40000 + Math.floor(Math.random() * 20000);
      await callApi(server.base, 'POST', `/missions/${mission.id}/link`, {
        vehicles: [{ name: 'bravo', endpoint: `udpin:127.0.0.1:${port}`, sensor: 'TURB' }],
        horizon: 3,
        on_link_loss: 'keep',
      });
      // Down, and its boat's port taken meanwhile: back up, the link cannot be opened.
      await server.kill();
      await new Promise((ok, fail) => {
        squatter.once('error', fail);
        squatter.bind(port, '127.0.0.1', ok);
      });
      server = await startServer([], { data: server.data, port: 0, wsPort: 0 });
      await server.waitForOutput(/MAVLink link was not opened again/);
      const page = await browser.newPage({ viewport: { width: 390, height: 900 } });
      recordErrors(page, 'mission page', errors);
      await page.goto(`${server.base}/#/missions/${mission.id}`);
      await page.waitForSelector('#link-unopened:not([hidden])');
      assert.match(
        await page.textContent('#link-unopened'),
        /not opened again when the server started: vehicle bravo: .*in use/,
      );
      // Its settings are in the form, to connect again as they were.
      assert.equal(await page.inputValue('#link-endpoint-1'), `udpin:127.0.0.1:${port}`);
      assert.equal(await page.inputValue('#link-sensor-1'), 'TURB');
      assert.equal(await page.inputValue('#link-endpoint-0'), '');
      assert.equal(await page.inputValue('#link-horizon'), '3');
      assert.equal(await page.inputValue('#link-on-loss'), 'keep');
      const shots = process.env.LAKEWATCH_SCREENSHOTS;
      if (shots)
        await page.locator('#link-panel').screenshot({ path: join(shots, 'field_link_unopened_390.png') });
      const width = await page.evaluate(() => document.documentElement.scrollWidth);
      assert.equal(width, 390, `the page is ${width} px wide at 390 px`);
      await page.focus('#link-forget');
      await page.keyboard.press('Enter');
      await page.waitForSelector('#link-unopened', { state: 'hidden' });
      const state = await callApi(server.base, 'GET', `/missions/${mission.id}`);
      assert.equal(state.link_unopened, undefined);
      assert.deepEqual(errors, []);
    } finally {
      squatter.close();
      await browser.close();
      server.stop();
    }
  },
);
