// Browser tests of the dashboard: the real `lakewatch serve` binary on free ports, Debian's
// Chromium driven by playwright-core (never a downloaded browser). Run by ctest (make test):
//   LAKEWATCH_BINARY=build/lakewatch node --test tests/web/dashboard.test.mjs
// With LAKEWATCH_SCREENSHOTS=DIR it also writes the README's screenshots of the three views.
import { test, before } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync, writeFileSync, mkdtempSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { spawn } from 'node:child_process';
import { serverForFile, recordErrors, ms, binary } from './harness.mjs';

const shots = process.env.LAKEWATCH_SCREENSHOTS;
// make test-cluster runs the training test against `serve --executor slurm` this way.
const serveArgs = (process.env.LAKEWATCH_SERVE_ARGS || '').split(' ').filter(Boolean);
const onSlurm = serveArgs.join(' ').includes('--executor slurm');
const shared = serverForFile(serveArgs, { acceptDownloads: true });
const { page, errors: pageErrors } = shared; // uncaught errors in the page: there must be none
let server, base, browser;
before(async () => {
  ({ server, browser } = await shared.ready);
  base = server.base;
});

// A uPlot chart's legend: {series label: value shown}, the x series as "step"/"episode".
async function legend(p, selector) {
  return p.$$eval(`${selector} .u-legend tr.u-series`, (rows) =>
    Object.fromEntries(
      rows.map((r) => [r.querySelector('.u-label').textContent, r.querySelector('.u-value').textContent]),
    ),
  );
}

// The src of the first map image, once it has loaded.
async function loadedImage(p) {
  const img = p.locator('#frames img').first();
  await img.waitFor();
  await p.waitForFunction(() => {
    const i = document.querySelector('#frames img');
    return i && i.complete && i.naturalWidth > 0;
  });
  return img;
}

let missionId;

test('the ddqn planner names its policy and plans on both built-in maps', async () => {
  const p = await page('#/missions');
  await p.selectOption('#map', 'acoruna');
  await p.selectOption('#planner', 'ddqn');
  assert.equal(await p.locator('#planner option[value="ddqn"]').isDisabled(), false);
  // The default policy is chosen, named with what it plans on; the Ypacarai specialist is
  // not offered on A Coruña.
  assert.equal(await p.inputValue('#planner-policy-name'), 'ddqn-any-lake');
  assert.match(
    await p.textContent('#planner-policy-name option:checked'),
    /^ddqn-any-lake \(bundled, default, any map, through 8 views of the grid\)$/,
  );
  assert.equal(await p.locator('#planner-policy-name option[value="ddqn-ypacarai"]').count(), 0);
  await p.click('#create');
  await p.waitForURL(/#\/missions\/m-[0-9a-f]{16}/);
  // The mission's own view replaces the form: its heading names the planner, policy and map.
  await p.waitForFunction(() =>
    /ddqn \(policy ddqn-any-lake\) on acoruna/.test(document.querySelector('h2')?.textContent || ''),
  );
  await p.close();
});

test('create a mission, scrub the slider and see the map change, toggle layers', async () => {
  const p = await page('#/missions');
  await p.click('button[data-preset="Combination 1"]');
  await p.selectOption('#planner', 'random');
  await p.fill('#seed', '3');
  await p.click('#create-run');
  await p.waitForURL(/#\/missions\/m-[0-9a-f]{16}/);
  missionId = p.url().match(/missions\/(m-[0-9a-f]{16})/)[1];
  // Live steps arrive and the slider follows them to the end (follow live is on).
  await p.waitForFunction(() => Number(document.querySelector('#step')?.max) >= 36, null, {
    timeout: ms(30000),
  });
  await p.fill('#step', '2');
  const before = await (await loadedImage(p)).screenshot();
  assert.match(
    await p.locator('#frames img').first().getAttribute('src'),
    /\/frames\/2\/mean\+trajectories\.png/,
  );
  await p.fill('#step', '20');
  assert.match(await p.locator('#frames img').first().getAttribute('src'), /\/frames\/20\//);
  const later = await (await loadedImage(p)).screenshot();
  assert.notDeepEqual(before, later, 'the map image must change with the step');
  // The moved slider stays where the user put it, and the URL records it.
  await p.waitForTimeout(400);
  assert.equal(await p.inputValue('#step'), '20');
  assert.match(p.url(), /step=20/);
  assert.equal(await p.isChecked('#follow'), false);
  // Arrow keys step.
  await p.locator('#step').focus();
  await p.keyboard.press('ArrowRight');
  assert.equal(await p.inputValue('#step'), '21');
  // Layers: add uncertainty (two panels), drop the mean (one), drop the trajectories.
  await p.check('#layers input[value="uncertainty"]');
  assert.equal(await p.locator('#frames img').count(), 2);
  await p.uncheck('#layers input[value="mean"]');
  assert.equal(await p.locator('#frames img').count(), 1);
  assert.equal(await p.locator('#frames img').getAttribute('data-layer'), 'uncertainty');
  await p.uncheck('#paths');
  assert.match(await p.locator('#frames img').getAttribute('src'), /\/frames\/21\/uncertainty\.png/);
  // The download row names its files, and no missing one as "null".
  assert.doesNotMatch(await p.textContent('#downloads'), /null|undefined/);
  // The agents panel shows the four vehicles at this step.
  assert.equal(await p.locator('#agents tbody tr').count(), 4);
  // R² has its own chart beside the errors'.
  assert.equal(await p.locator('#r2-chart').isVisible(), true);
  // The charts (uPlot): with the pointer elsewhere the legend reads the slider's step.
  let read = await legend(p, '#metrics-chart');
  assert.equal(read.step, '21');
  assert.match(read.RMSE, /^0\.\d+$/);
  assert.match(read['wRMSE peaks'], /^0\.\d+$/);
  assert.equal((await legend(p, '#r2-chart')).step, '21');
  // Hovering reads the values at the step under the pointer, in both charts (their cursors
  // move together): that step's RMSE is the one the server has for it.
  const over = p.locator('#metrics-chart .u-over');
  await over.scrollIntoViewIfNeeded();
  const box = await over.boundingBox();
  await p.mouse.move(box.x + box.width * 0.3, box.y + box.height / 2);
  read = await legend(p, '#metrics-chart');
  const hovered = Number(read.step);
  assert.ok(hovered > 0 && hovered < 21, `hovered step ${read.step}`);
  const stepsNow = await (await fetch(`${base}/api/v1/missions/${missionId}/steps`)).json();
  assert.equal(Number(read.RMSE), Number(stepsNow.items[hovered].metrics.rmse.toPrecision(4)));
  assert.equal((await legend(p, '#r2-chart')).step, read.step);
  // A click picks that step: the slider and the frames follow.
  await p.mouse.click(box.x + box.width * 0.3, box.y + box.height / 2);
  assert.equal(await p.inputValue('#step'), read.step);
  assert.match(await p.locator('#frames img').getAttribute('src'), new RegExp(`/frames/${read.step}/`));
  // Dragging across zooms in on those steps; a double click zooms back out.
  const xRange = () =>
    p.evaluate(() => {
      const x = document.querySelector('#metrics-chart').plot.u.scales.x;
      return [x.min, x.max];
    });
  const [full0, full1] = await xRange();
  await p.mouse.move(box.x + box.width * 0.2, box.y + box.height / 2);
  await p.mouse.down();
  await p.mouse.move(box.x + box.width * 0.5, box.y + box.height / 2, { steps: 5 });
  await p.mouse.up();
  const [zoom0, zoom1] = await xRange();
  assert.ok(zoom0 > full0 && zoom1 < full1, `zoomed [${zoom0}, ${zoom1}] within [${full0}, ${full1}]`);
  await p.mouse.dblclick(box.x + box.width * 0.4, box.y + box.height / 2);
  assert.deepEqual(await xRange(), [full0, full1]);
  await p.mouse.move(0, 0);
  if (shots) {
    await p.check('#layers input[value="mean"]');
    await p.check('#paths');
    await loadedImage(p);
    await p.waitForTimeout(300);
    await p.screenshot({ path: join(shots, 'dashboard_mission.png'), fullPage: true });
  }
  await p.close();
});

test('a deep link opens the mission at the step and layers it names', async () => {
  const p = await page(`#/missions/${missionId}?step=7&layers=knowledge&paths=0`);
  await loadedImage(p);
  assert.equal(await p.inputValue('#step'), '7');
  assert.match(await p.locator('#frames img').getAttribute('src'), /\/frames\/7\/knowledge\.png/);
  assert.equal(await p.isChecked('#layers input[value="knowledge"]'), true);
  await p.close();
});

test('the map view places the lake and the vehicles by longitude and latitude, and follows the step', async () => {
  const p = await page(`#/missions/${missionId}?step=10&layers=mean&paths=1`);
  await p.waitForSelector('#geo-panel:not([hidden])');
  await p.waitForFunction(() => document.querySelector('#geo-map')?.dataset.step === '10');
  // Ypacarai's 830 water cells as filled shapes, four tracks and four vehicle dots.
  const shapes = () =>
    p.evaluate(() => {
      const paths = [...document.querySelectorAll('#geo-map path.leaflet-interactive')];
      return {
        cells: paths.filter(
          (e) => e.getAttribute('stroke') === 'none' || e.getAttribute('stroke-width') === '0',
        ).length,
        lines: paths.filter((e) => e.getAttribute('fill') === 'none' && !e.classList.contains('heading'))
          .length,
        fills: new Set(paths.map((e) => e.getAttribute('fill'))).size,
      };
    });
  const at10 = await shapes();
  assert.equal(at10.cells, 830);
  assert.equal(at10.lines, 4);
  assert.ok(at10.fills > 20, `the mean is drawn in many colours: ${at10.fills}`);
  // Each vehicle's heading: a short line from where it is, on along its last move.
  const ends = await p.evaluate(() => {
    const xy = (e) =>
      e
        .getAttribute('d')
        .match(/-?\d+(\.\d+)?/g)
        .map(Number);
    const tracks = [...document.querySelectorAll('#geo-map path[fill="none"]:not(.heading)')].map(xy);
    return { heads: [...document.querySelectorAll('#geo-map path.heading')].map(xy), tracks };
  });
  assert.equal(ends.heads.length, 4);
  for (const h of ends.heads) {
    const t = ends.tracks.find((c) => Math.hypot(c[c.length - 2] - h[0], c[c.length - 1] - h[1]) < 1.5);
    assert.ok(t, `a heading starts where a track ends: ${h}`);
    // Along the last move: the heading's direction is the track's last segment's.
    let k = t.length - 4;
    while (k >= 0 && Math.hypot(t[k] - h[0], t[k + 1] - h[1]) < 1) k -= 2; // the last point it came from
    const along = [h[0] - t[k], h[1] - t[k + 1]],
      ahead = [h[2] - h[0], h[3] - h[1]];
    const cos = (along[0] * ahead[0] + along[1] * ahead[1]) / (Math.hypot(...along) * Math.hypot(...ahead));
    assert.ok(cos > 0.95, `heading ${ahead} along the last move ${along}`);
  }
  // A later step: the tracks grow (longer SVG paths) and the colours change.
  const length = () =>
    p.evaluate(() =>
      [...document.querySelectorAll('#geo-map path[fill="none"]:not(.heading)')]
        .map((e) => e.getAttribute('d').length)
        .reduce((a, b) => a + b, 0),
    );
  const before = await length();
  await p.fill('#step', '30');
  await p.waitForFunction(() => document.querySelector('#geo-map')?.dataset.step === '30');
  assert.ok((await length()) > before, 'the tracks grow with the step');
  await p.selectOption('#geo-layer', 'uncertainty');
  await p.waitForTimeout(400);
  assert.equal((await shapes()).cells, 830);
  // As one image overlay: its corners are the grid's georeferenced corners, so that every
  // cell's square (map.geojson, in lon/lat) is the overlay's pixel (row, col).
  await p.check('#geo-image');
  await p.waitForSelector('#geo-map img.gp-overlay');
  await p.waitForFunction(() => document.querySelector('#geo-map').dataset.overlay);
  const [[south, west], [north, east]] = JSON.parse(await p.getAttribute('#geo-map', 'data-overlay'));
  const cells = await (await fetch(`${base}/api/v1/missions/${missionId}/map.geojson?step=30`)).json();
  const { rows, cols, north_west: nw, south_east: se } = cells.properties.grid;
  assert.deepEqual([rows, cols], [58, 38]);
  assert.deepEqual([west, north, east, south], [nw[0], nw[1], se[0], se[1]]);
  const ypacarai = await (await fetch(`${base}/api/v1/maps/ypacarai`)).json();
  assert.equal(west, ypacarai.georeference.origin_lon); // the corner of cell (0, 0)
  assert.equal(north, ypacarai.georeference.origin_lat);
  for (const f of cells.features.filter((_, k) => k % 97 === 0)) {
    const { row, col } = f.properties;
    const [swLon, swLat] = f.geometry.coordinates[0][0]; // the square's south-west corner
    assert.ok(Math.abs(swLon - (west + ((east - west) * col) / cols)) < 1e-9, `cell (${row}, ${col}) lon`);
    assert.ok(
      Math.abs(swLat - (north - ((north - south) * (row + 1)) / rows)) < 1e-9,
      `cell (${row}, ${col}) lat`,
    );
  }
  assert.equal((await shapes()).cells, 0); // the image replaces the squares
  if (shots) await p.locator('#geo-panel').screenshot({ path: join(shots, 'dashboard_map.png') });
  await p.close();
});

test('a view left while it still loads never draws over the next one', async () => {
  const p = await browser.newPage({ viewport: { width: 1400, height: 1000 } });
  recordErrors(p, 'left while loading', pageErrors);
  // The mission's steps come late: the user is on the training page by then.
  await p.route('**/api/v1/missions/*/steps*', async (r) => {
    await new Promise((ok) => setTimeout(ok, 1500));
    await r.continue();
  });
  await p.goto(`${base}/#/missions/${missionId}?step=3`);
  await p.waitForFunction(() => document.querySelector('h2') === null); // the mission view is loading
  await p.evaluate(() => {
    location.hash = '#/training';
  });
  await p.waitForSelector('#training-form');
  await p.waitForTimeout(2500); // the steps have come, the mission view has finished, unseen
  assert.equal(await p.locator('#step').count(), 0);
  assert.equal(await p.textContent('h2'), 'Train the Double DQN');
  assert.match(p.url(), /#\/training$/);
  await p.close();
});

test('download a frame as PNG, SVG and CSV and check each is one', async () => {
  const p = await page(`#/missions/${missionId}?step=5&layers=truth&paths=1`);
  await loadedImage(p);
  const fetchOf = async (format) => {
    const [download] = await Promise.all([
      p.waitForEvent('download'),
      p.click(`#frames figcaption a.frame-${format}`),
    ]);
    assert.equal(download.suggestedFilename(), `${missionId}-truth-step5.${format}`);
    return readFileSync(await download.path());
  };
  const bytes = await fetchOf('png');
  assert.deepEqual([...bytes.subarray(0, 8)], [0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a]);
  assert.ok(bytes.length > 10000);
  const svg = (await fetchOf('svg')).toString();
  assert.match(svg, /^<svg xmlns="http:\/\/www\.w3\.org\/2000\/svg" width="760" height="1160"/);
  assert.match(svg, /<polyline points="/); // the trajectories
  const csv = (await fetchOf('csv')).toString().trim().split('\n');
  assert.equal(csv[0], 'row,col,water,value');
  assert.equal(csv.length, 1 + 58 * 38);
  await p.close();
});

test('an API error is shown in words', async () => {
  const p = await page('#/training');
  await p.click('#training-advanced summary');
  await p.fill('#training-config', JSON.stringify({ episodes: 150, colour: 'blue' }));
  await p.click('#train-submit');
  // Next to the button that sent it.
  await p.waitForSelector('#train-error:not([hidden])');
  assert.match(await p.textContent('#train-error'), /^spec\.colour: unknown key/);
  await p.close();
});

test('start a tiny training job and see its progress move', async () => {
  const p = await page('#/training');
  // The form writes the common settings into the JSON config (the advanced option) and shows
  // the JSON's values; many lakes take the foveated network only.
  const config = () => p.inputValue('#training-config').then(JSON.parse);
  assert.equal(await p.isVisible('#training-config'), false);
  await p.selectOption('#train-map', '*lakes');
  assert.equal(await p.inputValue('#train-network'), 'foveated');
  assert.equal(await p.locator('#train-network option[value="egocentric"]').isDisabled(), true);
  assert.deepEqual((await config()).lakes.agents, [2, 8]);
  await p.selectOption('#train-network', 'foveated-clock'); // map-agnostic too: kept
  assert.equal((await config()).network.architecture, 'foveated-clock');
  await p.selectOption('#train-map', 'acoruna');
  await p.selectOption('#train-network', 'egocentric');
  let c = await config();
  assert.equal(c.lakes, undefined);
  assert.deepEqual([c.environment.map, c.network.architecture], ['acoruna', 'egocentric']);
  await p.click('#training-advanced summary');
  await p.fill(
    '#training-config',
    JSON.stringify(
      {
        episodes: 3,
        learning_starts: 2,
        batch_size: 16,
        replay: { capacity: 20000 },
        eval: { every: 10, episodes: 1 },
      },
      null,
      1,
    ),
  );
  await p.locator('#training-config').dispatchEvent('change');
  assert.equal(await p.inputValue('#train-episodes'), '3');
  await p.fill('#train-episodes', '40');
  await p.fill('#train-seed', '7');
  await p.fill('#train-rate', '0.0002');
  await p.locator('#train-rate').blur();
  c = await config();
  assert.deepEqual(
    [c.episodes, c.environment.seed, c.learner.seed, c.learner.learning_rate, c.batch_size],
    [40, 7, 7, 0.0002, 16],
  );
  await p.click('#train-submit');
  await p.waitForURL(/#\/jobs\/j-/);
  const done = async () =>
    Number((await p.getAttribute('#job-progress [role=progressbar]', 'aria-valuenow')) || 0);
  await p.waitForFunction(
    () =>
      Number(document.querySelector('#job-progress [role=progressbar]')?.getAttribute('aria-valuenow')) > 0,
    null,
    { timeout: ms(60000) },
  );
  const first = await done();
  await p.waitForFunction(
    (n) =>
      Number(document.querySelector('#job-progress [role=progressbar]')?.getAttribute('aria-valuenow')) > n,
    first,
    { timeout: ms(60000) },
  );
  await p.waitForFunction(
    () => /SUCCEEDED/.test(document.querySelector('#job-progress')?.textContent || ''),
    null,
    { timeout: ms(120000) },
  );
  assert.equal(await done(), 40);
  // Against a Slurm-backed server (make test-cluster), the job ran there and says so.
  if (onSlurm)
    await p.waitForFunction(() =>
      /on Slurm job \d+ \(COMPLETED\)/.test(document.querySelector('#job-executor')?.textContent || ''),
    );
  await p.waitForSelector('#artifacts a');
  assert.ok((await p.textContent('#artifacts')).includes('policy.pt'));
  assert.doesNotMatch(await p.textContent('main'), /null|undefined/);
  if (shots) await p.screenshot({ path: join(shots, 'dashboard_training.png'), fullPage: true });
  await p.close();
});

test("charts are drawn for the screen's pixel ratio (HiDPI)", async () => {
  const p = await browser.newPage({ viewport: { width: 1400, height: 1000 }, deviceScaleFactor: 2 });
  recordErrors(p, 'hidpi', pageErrors);
  await p.goto(`${base}/#/missions/${missionId}?step=5`);
  const canvas = p.locator('#metrics-chart canvas');
  await canvas.waitFor();
  const size = await canvas.evaluate((c) => ({ pixels: c.width, css: c.getBoundingClientRect().width }));
  assert.ok(size.css > 100 && Math.abs(size.pixels - 2 * size.css) <= 2, JSON.stringify(size));
  await p.close();
});

test('two training runs overlay on one chart, with their mean and a band, and hovering reads each', async () => {
  const spec = (seed) => ({
    episodes: 20,
    learning_starts: 2,
    batch_size: 16,
    replay: { capacity: 20000 },
    eval: { every: 5, episodes: 1 },
    learner: { seed },
  });
  const ids = [];
  for (const seed of [1, 2]) {
    const r = await fetch(`${base}/api/v1/jobs`, {
      method: 'POST',
      headers: { 'Content-Type': 'application/json' },
      body: JSON.stringify({ type: 'train', spec: spec(seed) }),
    });
    const text = await r.text();
    assert.equal(r.status, 201, text);
    ids.push(JSON.parse(text).id);
  }
  for (const id of ids)
    for (const end = Date.now() + ms(120000); ; ) {
      const j = await (await fetch(`${base}/api/v1/jobs/${id}`)).json();
      if (j.state === 'SUCCEEDED') break;
      assert.ok(Date.now() < end && !['FAILED', 'STOPPED'].includes(j.state), JSON.stringify(j));
      await new Promise((r) => setTimeout(r, 300));
    }
  const p = await page('#/training');
  for (const id of ids) await p.check(`#train-jobs input.overlay-pick[value="${id}"]`);
  await p.click('#overlay-runs');
  const labels = ids.map((id) => id.slice(0, 8));
  // The chart is drawn once its metrics are in; hovering reads the mean and both runs there.
  const over = p.locator('#runs-eval .u-over');
  await over.waitFor();
  await over.scrollIntoViewIfNeeded();
  const box = await over.boundingBox();
  for (const end = Date.now() + ms(10000); ; ) {
    await p.mouse.move(box.x + box.width * 0.6, box.y + box.height / 2);
    await p.mouse.move(box.x + box.width * 0.61, box.y + box.height / 2);
    const read = await legend(p, '#runs-eval');
    if (labels.every((l) => /^0\.\d+$/.test(read[l] || '')) && /^0\.\d+$/.test(read.mean || '')) {
      assert.match(read.episode, /^\d+$/);
      const values = labels.map((l) => Number(read[l]));
      assert.ok(
        Number(read.mean) >= Math.min(...values) - 1e-4 && Number(read.mean) <= Math.max(...values) + 1e-4,
        JSON.stringify(read),
      );
      break;
    }
    assert.ok(Date.now() < end, `the overlay's legend never read both runs: ${JSON.stringify(read)}`);
    await new Promise((r) => setTimeout(r, 200));
  }
  // Its data downloads as CSV: an episode column, the mean with its band, and each run.
  const [download] = await Promise.all([p.waitForEvent('download'), p.click('#runs-eval .plot-csv')]);
  const csv = readFileSync(await download.path(), 'utf8')
    .trim()
    .split('\n');
  const columns = csv[0].split(',');
  assert.deepEqual(columns.slice(0, 4), ['episode', 'mean', 'mean low', 'mean high']);
  assert.deepEqual(columns.slice(4).sort(), [...labels].sort());
  assert.ok(csv.length > 2, csv.join('\n'));
  if (shots)
    await (
      await p.locator('#runs-eval').elementHandle()
    ).screenshot({ path: join(shots, 'dashboard_runs_overlay.png') });
  await p.close();
});

test('start a tiny sweep: every point, its settings overlaid over seeds, one comparison table', async () => {
  const p = await page('#/training');
  const sweep = {
    base: {
      episodes: 6,
      learning_starts: 1,
      batch_size: 8,
      replay: { capacity: 2000 },
      eval: { every: 3, episodes: 1 },
    },
    grid: { 'environment.reward.c3': [25, 100], 'environment.seed': [0, 1] },
    evaluate: {
      seed: 5,
      evaluation: { sds_sets: [[0.007, 0.02, 0.056, 0.091]], planners: ['lawnmower'], episodes: 2 },
    },
  };
  await p.fill('#sweep-config', JSON.stringify(sweep, null, 1));
  await p.click('#sweep-submit');
  await p.waitForURL(/#\/jobs\/j-/);
  await p.waitForFunction(() => /^Sweep job j-/.test(document.querySelector('h2')?.textContent || ''));
  await p.waitForFunction(
    () => /SUCCEEDED/.test(document.querySelector('#job-progress')?.textContent || ''),
    null,
    { timeout: ms(180000) },
  );
  await p.waitForSelector('#result-table tbody tr');
  // Four points in two settings (the seed is not a setting), each trained to its end.
  const points = await p.locator('#sweep-points tbody tr').allTextContents();
  assert.equal(points.length, 4);
  assert.match(points[0], /^point-0S1environment\.reward\.c3=25, environment\.seed=0done6/);
  assert.match(points[1], /^point-1S1environment\.reward\.c3=25, environment\.seed=1done6/);
  assert.match(points[2], /^point-2S2environment\.reward\.c3=100, environment\.seed=0done6/);
  assert.match(points[3], /^point-3S2environment\.reward\.c3=100, environment\.seed=1done6/);
  // The comparison: the lawn mower and each point's policy, with CIs.
  const rows = await p.locator('#result-table tbody tr').allTextContents();
  assert.deepEqual(
    rows.map((r) => r.split('[')[0]),
    ['lawnmower', 'ddqn:point-0', 'ddqn:point-1', 'ddqn:point-2', 'ddqn:point-3'],
  );
  for (const r of rows) assert.match(r, /\]0\.\d{4} ± 0\.\d{4}/);
  // Both overlays drew a line in each setting's colour (not "no data yet"). Each setting is
  // looked at alone, the other hidden from the legend: two settings whose tiny networks
  // evaluate alike draw one line over the other.
  const colouredPixels = (id) =>
    p.$eval(`${id} canvas`, (c) => {
      const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
      const seen = { blue: 0, red: 0, reddish: 0 }; // reddish: the red line or its band, blended
      for (let k = 0; k < d.length; k += 4) {
        if (d[k] < 60 && d[k + 1] > 100 && d[k + 2] > 160) seen.blue++;
        if (d[k] > 190 && d[k + 1] < 70 && d[k + 2] < 70) seen.red++;
        if (d[k] > 190 && d[k] - d[k + 1] > 20 && d[k] - d[k + 2] > 20) seen.reddish++;
      }
      return seen;
    });
  for (const id of ['#sweep-eval-curves', '#sweep-return-curves']) {
    const legend = p.locator(`${id} .u-legend .u-series`); // the x axis, then the two settings
    assert.equal(await legend.count(), 3);
    for (const [shown, hidden, colour, other] of [
      [1, 2, 'blue', 'red'],
      [2, 1, 'red', 'blue'],
    ]) {
      await legend.nth(hidden).click();
      const alone = await colouredPixels(id);
      assert.ok(
        alone[colour] > 30 && alone[other] === 0,
        `${id}, setting ${shown} alone: ${JSON.stringify(alone)}`,
      );
      if (colour === 'blue')
        assert.equal(alone.reddish, 0, `${id}: the hidden setting's band is still drawn`);
      await legend.nth(hidden).click();
    }
    const both = await colouredPixels(id);
    assert.ok(both.blue + both.red > 30, `${id}: ${JSON.stringify(both)}`);
    // The value axis spans the bands as well as the lines: no band runs off the chart.
    const outside = await p.$eval(id, (box) => {
      const { u, bands, spec } = box.plot;
      const scale = u.scales[Object.keys(spec.axes)[0]];
      return bands
        .flatMap((b) => (b ? [...b.lo, ...b.hi] : []))
        .filter((v) => v !== null && (v < scale.min || v > scale.max));
    });
    assert.deepEqual(outside, [], `${id}: band values outside the axis`);
  }
  assert.ok((await p.textContent('#artifacts')).includes('point-3/policy.pt'));
  assert.doesNotMatch(await p.textContent('main'), /null|undefined|NaN/);
  if (shots) await p.screenshot({ path: join(shots, 'dashboard_sweep.png'), fullPage: true });
  await p.close();
});

test('start a tiny evaluation and read its table', async () => {
  const p = await page('#/evaluations');
  await p.fill('#eval-episodes', '3');
  await p.uncheck('label:has-text("pso") input');
  await p.click('#eval-submit');
  await p.waitForURL(/#\/jobs\/j-/);
  await p.waitForSelector('#result-table tbody tr', { timeout: ms(120000) });
  const rows = await p.locator('#result-table tbody tr').allTextContents();
  assert.equal(rows.length, 3); // the default policy, lawnmower, random on combination 1
  assert.match(rows[0], /^ddqn:ddqn-any-lake\[0\.007, 0\.02, 0\.056, 0\.091\]0\.\d{4} ± 0\.\d{4}/);
  // Sortable: by RMSE, then the other way (once the job is over: no redraw comes after).
  await p.waitForFunction(() => /SUCCEEDED/.test(document.querySelector('#job-progress')?.textContent || ''));
  await p.waitForTimeout(500);
  const rmse = () =>
    p.$$eval('#result-table tbody tr td:nth-child(3)', (tds) => tds.map((td) => Number(td.dataset.value)));
  await p.click('#result-table th:nth-child(3)');
  const up = await rmse();
  assert.deepEqual(
    up,
    [...up].sort((a, b) => a - b),
  );
  assert.equal(await p.getAttribute('#result-table th:nth-child(3)', 'aria-sort'), 'ascending');
  await p.click('#result-table th:nth-child(3)');
  assert.deepEqual(await rmse(), [...up].reverse());
  // RMSE over the episode, a chart per fleet (one here), each planner with its CI95 band;
  // hovering reads the three planners at that step; the metric menu switches to the peaks.
  const steps = p.locator('#eval-steps-0 .u-over');
  await steps.scrollIntoViewIfNeeded();
  const sbox = await steps.boundingBox();
  await p.mouse.move(sbox.x + sbox.width * 0.5, sbox.y + sbox.height / 2);
  const read = await legend(p, '#eval-steps-0');
  assert.match(read.step, /^\d+$/);
  for (const planner of ['ddqn:ddqn-any-lake', 'lawnmower', 'random'])
    assert.match(read[planner], /^0\.\d+$/, JSON.stringify(read));
  const job = await (await fetch(`${base}/api/v1/jobs/${p.url().match(/j-[0-9a-f]{16}/)[0]}`)).json();
  const ddqn = job.result.groups.find((g) => g.planner === 'ddqn:ddqn-any-lake');
  assert.equal(
    Number(read['ddqn:ddqn-any-lake']),
    Number(ddqn.series.rmse.mean[Number(read.step)].toPrecision(4)),
  );
  // ddqn, the first planner, paired against each other on the same three episodes: the
  // page's differences are the API's, each with its CI, count and verdict.
  const paired = await p.locator('#paired-table tbody tr').evaluateAll((trs) =>
    trs.map((tr) => ({
      other: tr.dataset.other,
      cells: [...tr.children].map((td) => td.dataset.value ?? td.textContent),
    })),
  );
  assert.deepEqual(
    paired.map((r) => r.other),
    ['lawnmower', 'random'],
  );
  for (const row of paired) {
    const api = job.result.paired.filter((d) => d.other === row.other);
    assert.deepEqual(
      api.map((d) => d.metric),
      ['rmse_100', 'wrmse_peaks_100'],
    );
    assert.equal(Number(row.cells[2]), api[0].mean);
    assert.equal(row.cells[3], `${api[0].lower} of 3`);
    assert.equal(row.cells[4], api[0].verdict);
    assert.equal(Number(row.cells[5]), api[1].mean);
    assert.match(row.cells[7], /^(lower|higher|unresolved)$/);
  }
  assert.match(
    await p.textContent('#paired-table tbody tr'),
    /^\[0\.007, 0\.02, 0\.056, 0\.091\]lawnmower[+-]0\.\d{5} ± 0\.\d{5}/,
  );
  await p.selectOption('#eval-steps-metric', 'wrmse_peaks');
  await p.waitForFunction(() =>
    /^wRMSE peaks over the episode/.test(document.querySelector('#eval-steps-0 .u-title')?.textContent || ''),
  );
  // Each figure downloads as PNG, SVG and CSV, side by side under its name.
  await p.waitForSelector('#artifacts [data-figure="box_rmse_1"]');
  assert.deepEqual(await p.locator('#artifacts [data-figure="box_rmse_1"] a').allTextContents(), [
    'PNG',
    'SVG',
    'CSV',
  ]);
  const [download] = await Promise.all([
    p.waitForEvent('download'),
    p.click('#artifacts [data-figure="rmse_1"] a:has-text("SVG")'),
  ]);
  assert.match(readFileSync(await download.path(), 'utf8'), /^<svg [^>]*width="900" height="560"/);
  if (shots) await p.screenshot({ path: join(shots, 'dashboard_evaluation.png'), fullPage: true });
  await p.close();
});

test('compare planners side by side with one slider', async () => {
  const p = await page('#/compare');
  await p.uncheck('label:has-text("pso") input');
  await p.click('#compare-start');
  await p.waitForURL(/#\/compare\?missions=m-/);
  await p.waitForFunction(() => document.querySelectorAll('#frames img').length === 3);
  // Wait until the three runs have finished (on a busy machine they take a while); the
  // view follows their steps live.
  const ids = p
    .url()
    .match(/missions=([^&]+)/)[1]
    .split(',');
  await p.waitForFunction(
    async (list) => {
      const states = await Promise.all(
        list.map((id) => fetch(`/api/v1/missions/${id}`).then((r) => r.json())),
      );
      return states.every((m) => m.state === 'FINISHED');
    },
    ids,
    { timeout: ms(60000), polling: 200 },
  );
  await p.click('text=Refresh');
  await p.waitForFunction(() => document.querySelectorAll('#frames img').length === 3);
  await p.fill('#step', '12');
  // The refreshed view may still be drawing its panels: wait until all three follow the slider.
  await p
    .waitForFunction(
      () =>
        [...document.querySelectorAll('#frames img')].every((i) =>
          /\/frames\/12\//.test(i.getAttribute('src') || ''),
        ),
      null,
      { timeout: ms(10000) },
    )
    .catch(() => {});
  const srcs = await p.locator('#frames img').evaluateAll((imgs) => imgs.map((i) => i.getAttribute('src')));
  assert.equal(srcs.length, 3);
  for (const src of srcs) assert.match(src, /\/frames\/12\/mean\+trajectories\.png/);
  assert.match(p.url(), /step=12/);
  await p.close();
});

test('a field mission is shown live: readings, next waypoints, the map and its tracks', async () => {
  const call = async (method, path, body) => {
    const r = await fetch(`${base}/api/v1${path}`, {
      method,
      headers: { 'Content-Type': 'application/json' },
      body: body && JSON.stringify(body),
    });
    assert.ok(r.ok, `${method} ${path}: ${r.status} ${await r.clone().text()}`);
    return r.json();
  };
  const m = await call('POST', '/missions', {
    mode: 'field',
    planner: 'random',
    budget: 30,
    vehicles: [
      { name: 'alpha', sd: 0.01, start: { cell: [46, 28] } },
      { name: 'bravo', sd: 0.05, start: { cell: [46, 31] } },
    ],
  });
  await call('POST', `/missions/${m.id}/readings`, {
    readings: [
      { vehicle: 'alpha', cell: [46, 28], value: 0.3, time: 0 },
      { vehicle: 'bravo', cell: [46, 31], value: 0.2, time: 0 },
    ],
  });
  const p = await page(`#/missions/${m.id}?step=0&layers=mean,uncertainty&paths=1&follow=1`);
  await loadedImage(p);
  assert.equal(await p.locator('#layers input[value="truth"]').count(), 0); // no ground truth
  assert.equal(await p.locator('#run').count(), 0);
  assert.match(
    await p.locator('#last-readings tr[data-vehicle="alpha"]').innerText(),
    /alpha\s+0\.3000\s+0\s+–\s+\(46, 28\)\s+retire/,
  );
  // The plan is asked for (as a boat's client would): the page shows it without a reload.
  const plan = await call('GET', `/missions/${m.id}/next`);
  await p.waitForFunction(() => document.querySelectorAll('#waypoints tr[data-vehicle]').length === 2);
  const next = plan.vehicles[0].waypoint.cell;
  // The map is drawn again with the waypoints on it (the image's URL names the plan).
  await p.waitForFunction(
    (rev) => document.querySelector('#frames img').getAttribute('src').endsWith(`&plan=${rev}`),
    plan.revision,
  );
  assert.match(
    await p.locator('#waypoints tr[data-vehicle="alpha"]').innerText(),
    new RegExp(`\\(${next[0]}, ${next[1]}\\)`),
  );
  // The map view draws each vehicle's next leg.
  await p.waitForFunction(() => document.querySelectorAll('#geo-map path.next-leg').length === 2, null, {
    timeout: ms(10000),
  });
  // The vehicles get there and report: a new step arrives live, the readings panel follows.
  await call('POST', `/missions/${m.id}/readings`, {
    readings: plan.vehicles.map((v, i) => ({
      vehicle: v.name,
      cell: v.waypoint.cell,
      value: 0.4 + i / 10,
      time: 60,
    })),
  });
  await p.waitForFunction(() => Number(document.querySelector('#step').max) === 1);
  await p.waitForFunction(() =>
    /0\.4000/.test(document.querySelector('#last-readings tr[data-vehicle="alpha"]').textContent),
  );
  assert.match(
    await p.locator('#frames img').first().getAttribute('src'),
    /\/frames\/1\/mean\+trajectories\.png/,
  );
  assert.match(await p.locator('#metric-now').innerText(), /^4 readings · mean std 0\.\d{4}/);
  await p.waitForFunction(() => document.querySelector('#waypoints').textContent.includes('no plan'));
  assert.equal(
    await p.locator('#readings-csv').getAttribute('href'),
    `/api/v1/missions/${m.id}/readings.csv`,
  );
  // Planned again from the new positions, 6 moves ahead: the waypoints come back, on the
  // maps too, and the map view draws each vehicle's route beyond its next waypoint.
  const again = await call('GET', `/missions/${m.id}/next?horizon=6`);
  assert.ok(again.revision > plan.revision);
  assert.equal(again.vehicles[0].route.length, 6);
  await p.waitForFunction(
    (rev) => document.querySelector('#frames img').getAttribute('src').endsWith(`&plan=${rev}`),
    again.revision,
  );
  await p.waitForFunction(() => document.querySelectorAll('#waypoints tr[data-vehicle]').length === 2);
  await p.waitForFunction(() => document.querySelectorAll('#geo-map path.route-leg').length === 2, null, {
    timeout: ms(10000),
  });
  assert.equal(await p.locator('#geo-map path.route-waypoint').count(), 10);
  await loadedImage(p);
  if (shots) await p.screenshot({ path: join(shots, 'dashboard_field.png'), fullPage: true });
  await p.close();
});

test('create a field mission from the page: starts from the map, errors in words', async () => {
  const p = await page('#/missions');
  await p.waitForFunction(() => document.querySelectorAll('#field-vehicles tr').length === 4);
  // A start on land is refused, naming the vehicle.
  await p.fill('#field-vehicles tr:nth-child(2) .row', '0');
  await p.fill('#field-vehicles tr:nth-child(2) .col', '0');
  await p.click('#create-field');
  // Said next to the button, in the form's terms: the vehicle by its name.
  await p.waitForSelector('#create-field-error:not([hidden])');
  assert.match(
    await p.locator('#create-field-error').innerText(),
    /^asv-1's start: cell \(0, 0\) is not water/,
  );
  assert.equal(await p.isHidden('#error'), true);
  // A vehicle with no start is refused before sending, never sent as cell (0, 0).
  await p.fill('#field-vehicles tr:nth-child(3) .row', '');
  await p.click('#create-field');
  await p.waitForFunction(() =>
    /^asv-2: no start: click the map/.test(document.querySelector('#create-field-error').textContent),
  );
  await p.selectOption('#field-map', 'ypacarai'); // back to the map's deployment cells
  await p.dispatchEvent('#field-map', 'change');
  await p.waitForFunction(() => document.querySelector('#field-vehicles tr:nth-child(2) .row').value !== '0');
  await p.selectOption('#field-planner', 'random');
  await p.click('#create-field');
  await p.waitForURL(/#\/missions\/m-[0-9a-f]{16}/);
  await p.waitForFunction(() => document.querySelector('h2')?.textContent.startsWith('Field mission'));
  assert.equal(await p.locator('#last-readings tr[data-vehicle]').count(), 4);
  await p.close();
});

// Field form helpers: a click on the planning map that places vehicle k (1-based), and the
// mission the form creates, as the API has it.
async function placeAt(p, k, x, y) {
  await p.mouse.click(x, y);
  await p
    .waitForFunction(
      (n) => document.querySelector(`#field-vehicles tr:nth-child(${n})`).dataset.placed === '1',
      k,
      { timeout: ms(5000) },
    )
    .catch(async (e) => {
      throw new Error(
        `${e.message}; the page says: ${await p.textContent('#field-map-error')}; ${await p.textContent('#field-preview')}`,
      );
    });
}
async function createField(p, planner) {
  await p.selectOption('#field-planner', planner);
  await p.click('#create-field');
  await p.waitForURL(/#\/missions\/m-[0-9a-f]{16}/);
  return (await fetch(`${base}/api/v1/missions/${p.url().match(/m-[0-9a-f]{16}/)[0]}`)).json();
}

test('a slow preview of the lake chosen before never replaces the lake chosen since', async () => {
  const dir = mkdtempSync(join(tmpdir(), 'lakewatch-race-'));
  const [lon0, lat0] = [-57.3, -25.3];
  writeFileSync(
    join(dir, 'pond.geojson'),
    JSON.stringify({
      type: 'Feature',
      properties: { name: 'pond' },
      geometry: {
        type: 'Polygon',
        coordinates: [
          [
            [lon0, lat0],
            [lon0 + 0.01, lat0],
            [lon0 + 0.01, lat0 + 0.01],
            [lon0, lat0 + 0.01],
            [lon0, lat0],
          ],
        ],
      },
    }),
  );
  const p = await page('#/missions');
  await p.waitForFunction(() =>
    /ypacarai: 58 × 38 grid/.test(document.querySelector('#field-preview')?.textContent || ''),
  );
  // The built-in lake's preview answers late; the outline's at once.
  await p.route('**/api/v1/maps/preview', async (r) => {
    if (/"map":"ypacarai"/.test(r.request().postData() || ''))
      await new Promise((ok) => setTimeout(ok, 1500));
    await r.continue();
  });
  await p.fill('#field-cell-size', '120');
  await p.locator('#field-cell-size').blur(); // the built-in lake previewed again, slowly
  await p.setInputFiles('#field-outline', join(dir, 'pond.geojson'));
  await p.waitForFunction(() => /^pond: /.test(document.querySelector('#field-preview').textContent));
  await p.waitForTimeout(2500); // the late answer has come by now
  assert.match(await p.textContent('#field-preview'), /^pond: \d+ × \d+ grid, 120 m cells/);
  await p.close();
});

test('a field mission on a KML outline, then a .plan geofence, with starts placed by clicking the map', async () => {
  const dir = mkdtempSync(join(tmpdir(), 'lakewatch-outlines-'));
  // A 2 km x 1.5 km pond as KML (lon,lat[,alt] tuples), and a triangle as a .plan's geofence ([lat, lon]).
  const [lon0, lat0, dlon, dlat] = [-57.3, -25.3, 0.0199, 0.0135];
  const ring = [
    [lon0, lat0],
    [lon0 + dlon, lat0],
    [lon0 + dlon, lat0 + dlat],
    [lon0, lat0 + dlat],
    [lon0, lat0],
  ];
  writeFileSync(
    join(dir, 'Laguna Test.kml'),
    `<?xml version="1.0" encoding="UTF-8"?>
<kml xmlns="http://www.opengis.net/kml/2.2"><Document><Placemark><name>Laguna</name><Polygon><outerBoundaryIs><LinearRing>
<coordinates>${ring.map(([x, y]) => `${x},${y},0`).join(' ')}</coordinates></LinearRing></outerBoundaryIs></Polygon></Placemark></Document></kml>`,
  );
  writeFileSync(
    join(dir, 'fence.plan'),
    JSON.stringify({
      fileType: 'Plan',
      version: 1,
      groundStation: 'QGroundControl',
      mission: { items: [], plannedHomePosition: [lat0, lon0, 0], version: 2 },
      rallyPoints: { points: [], version: 2 },
      geoFence: {
        circles: [],
        version: 2,
        polygons: [
          {
            inclusion: true,
            version: 1,
            polygon: [
              [lat0, lon0],
              [lat0, lon0 + dlon],
              [lat0 + dlat, lon0 + dlon / 2],
            ],
          },
        ],
      },
    }),
  );
  const p = await page('#/missions');
  await p.waitForFunction(() =>
    /ypacarai: 58 × 38 grid/.test(document.querySelector('#field-preview')?.textContent || ''),
  );
  await p.setInputFiles('#field-outline', join(dir, 'Laguna Test.kml'));
  await p.waitForFunction(() =>
    /^laguna-test: \d+ × \d+ grid, 100 m cells, \d+ water cells$/.test(
      document.querySelector('#field-preview').textContent,
    ),
  );
  assert.equal(await p.locator('#field-vehicles tr').count(), 2); // no deployment cells: two to place
  await p.locator('#field-map-view').scrollIntoViewIfNeeded();
  const box = await p.locator('#field-map-view').boundingBox();
  // A click off the lake is refused, naming the vehicle; then two clicks on it place both.
  await p.mouse.click(box.x + 3, box.y + 3);
  await p.waitForFunction(() =>
    /^asv-0: (off the map|on land)/.test(document.getElementById('field-map-error').textContent),
  );
  // Said right under the map, where the click was.
  const said = await p.locator('#field-map-error').boundingBox();
  assert.ok(said.y - (box.y + box.height) >= 0 && said.y - (box.y + box.height) < 40, JSON.stringify(said));
  await placeAt(p, 1, box.x + box.width / 2, box.y + box.height / 2);
  await placeAt(p, 2, box.x + box.width / 2 + 60, box.y + box.height / 2 + 20);
  assert.equal(await p.locator('#field-map-view path.start-marker').count(), 2);
  const starts = await p.$$eval('#field-vehicles tr', (rows) =>
    rows.map((r) => [r.querySelector('.row').value, r.querySelector('.col').value].join()),
  );
  assert.notEqual(starts[0], starts[1]);
  if (shots) await p.screenshot({ path: join(shots, 'dashboard_field_outline.png'), fullPage: true });
  const mission = await createField(p, 'ddqn'); // the map-agnostic default plans on an uploaded lake
  assert.equal(mission.spec.map.name, 'laguna-test');
  assert.equal(mission.spec.vehicles[0].start.cell.join(), starts[0]);
  // The .plan's geofence: a triangle, previewed at a coarser cell size.
  await p.goto(`${base}/#/missions`);
  await p.waitForFunction(() =>
    /ypacarai: 58 × 38 grid/.test(document.querySelector('#field-preview')?.textContent || ''),
  );
  await p.fill('#field-cell-size', '150');
  await p.locator('#field-cell-size').blur(); // its change is taken now, not at the first click
  await p.setInputFiles('#field-outline', join(dir, 'fence.plan'));
  await p.waitForFunction(() =>
    /^fence: \d+ × \d+ grid, 150 m cells, \d+ water cells$/.test(
      document.querySelector('#field-preview').textContent,
    ),
  );
  const water = Number((await p.textContent('#field-preview')).match(/(\d+) water cells/)[1]);
  const cells = await p.locator('#field-map-view path.leaflet-interactive').count();
  assert.ok(cells >= water, `${cells} squares drawn for ${water} water cells`);
  // Two starts clicked inside the triangle, and the mission made on the geofence's lake.
  await p.locator('#field-map-view').scrollIntoViewIfNeeded();
  const fence = await p.locator('#field-map-view').boundingBox();
  await placeAt(p, 1, fence.x + fence.width / 2, fence.y + fence.height * 0.6);
  await placeAt(p, 2, fence.x + fence.width / 2 + 30, fence.y + fence.height * 0.7);
  const fenced = await createField(p, 'random');
  assert.equal(fenced.spec.map.name, 'fence');
  assert.equal(fenced.spec.map.cell_size_m, 150);
  // An outline drawn by hand: two corners are refused in words, four make a lake.
  await p.goto(`${base}/#/missions`);
  await p.waitForFunction(() =>
    /ypacarai: 58 × 38 grid/.test(document.querySelector('#field-preview')?.textContent || ''),
  );
  await p.locator('#field-map-view').scrollIntoViewIfNeeded();
  const drawn = await p.locator('#field-map-view').boundingBox();
  const [cx, cy] = [drawn.x + drawn.width / 2, drawn.y + drawn.height / 2];
  await p.click('#draw-outline');
  await p.mouse.click(cx - 100, cy - 80);
  await p.mouse.click(cx + 100, cy - 80);
  await p.click('#draw-outline');
  await p.waitForFunction(() =>
    /an outline needs at least 3 corners: 2 clicked/.test(
      document.getElementById('field-map-error').textContent,
    ),
  );
  await p.click('#draw-outline');
  assert.equal(await p.textContent('#draw-outline'), 'Finish the outline');
  for (const [dx, dy] of [
    [-100, -80],
    [100, -80],
    [120, 90],
    [-90, 70],
  ])
    await p.mouse.click(cx + dx, cy + dy);
  assert.equal(await p.locator('#field-map-view path.outline-sketch').count(), 1);
  await p.click('#draw-outline');
  await p.waitForFunction(() =>
    /^drawn-lake: \d+ × \d+ grid, 100 m cells, \d+ water cells$/.test(
      document.querySelector('#field-preview').textContent,
    ),
  );
  assert.ok(Number((await p.textContent('#field-preview')).match(/(\d+) water cells/)[1]) > 100);
  await placeAt(p, 1, cx, cy);
  await placeAt(p, 2, cx + 30, cy + 20);
  const hand = await createField(p, 'random');
  assert.equal(hand.spec.map.name, 'drawn-lake');
  assert.equal(hand.spec.map.geojson.geometry.coordinates[0].length, 5); // four corners, closed
  await p.close();
});

test('readings posted by lakewatch field-sim move the vehicles on the map view, live', async () => {
  // The real client: `lakewatch field-sim` posts a simulated lake's readings and follows the waypoints.
  const fieldSim = (args) =>
    new Promise((ok, fail) => {
      const child = spawn(binary, ['field-sim', '--server', base, '--planner', 'random', '--quiet', ...args]);
      let out = '';
      child.stdout.on('data', (d) => {
        out += d;
      });
      child.stderr.on('data', (d) => {
        out += d;
      });
      child.on('exit', (code) =>
        code === 0 ? ok(out) : fail(new Error(`field-sim exited with ${code}: ${out}`)),
      );
    });
  const id = (await fieldSim(['--stop-at', '2'])).match(/field mission (m-[0-9a-f]{16})/)[1];
  const p = await page(`#/missions/${id}?step=2&layers=mean&paths=1&follow=1`);
  await p.waitForSelector('#geo-panel:not([hidden])');
  await p.waitForFunction(
    () => document.querySelectorAll('#geo-map path[fill="none"]:not(.heading)').length === 4,
    null,
    { timeout: ms(10000) },
  );
  const length = () =>
    p.evaluate(() =>
      [...document.querySelectorAll('#geo-map path[fill="none"]:not(.heading)')]
        .map((e) => e.getAttribute('d').length)
        .reduce((a, b) => a + b, 0),
    );
  const before = await length();
  // field-sim goes on with the same mission while the page watches: the tracks grow on the map.
  await fieldSim(['--mission', id, '--stop-at', '8']);
  await p.waitForFunction(() => Number(document.querySelector('#step').max) === 8, null, {
    timeout: ms(20000),
  });
  await p.waitForFunction(
    (b) =>
      [...document.querySelectorAll('#geo-map path[fill="none"]:not(.heading)')]
        .map((e) => e.getAttribute('d').length)
        .reduce((x, y) => x + y, 0) > b,
    before,
    { timeout: ms(20000) },
  );
  assert.ok((await length()) > before);
  await p.close();
});

test('no uncaught errors and no console errors in any page', () => {
  assert.deepEqual(pageErrors, []);
});
