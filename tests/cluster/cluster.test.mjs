// Jobs on a real Slurm cluster through the real server's REST API: `make test-cluster`
// (scripts/cluster/test-cluster starts a single-node Slurm and runs this with SLURM_CONF
// set). Each test submits jobs with "executor": "slurm" and watches them as a user would.
//   SLURM_CONF=... LAKEWATCH_BINARY=build/lakewatch node --test tests/cluster/cluster.test.mjs
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { spawn, execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { binary } from '../web/harness.mjs';

const data = mkdtempSync(join(tmpdir(), 'lakewatch-cluster-'));
const shared = join(data, 'shared');
let server, base;
const timings = {};

// `lakewatch serve` on the test's data folder (kept across a kill -9), Slurm by default.
async function startServer() {
  const child = spawn(binary, [
    'serve',
    '--port',
    '0',
    '--ws-port',
    '0',
    '--data-dir',
    join(data, 'server'),
    '--executor',
    'slurm',
    '--cluster-dir',
    shared,
    '--cluster-config',
    join(data, 'cluster.json'),
  ]);
  let out = '';
  const url = await new Promise((ok, fail) => {
    child.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/http:\/\/127\.0\.0\.1:(\d+)\//);
      if (m) ok(m[0]);
    });
    child.stderr.on('data', (d) => {
      out += d;
    });
    child.on('exit', (code) => fail(new Error(`serve exited with ${code}: ${out}`)));
    setTimeout(() => fail(new Error(`serve did not start: ${out}`)), 30000);
  });
  return { child, base: url.replace(/\/$/, ''), output: () => out };
}

async function api(method, path, body) {
  const r = await fetch(`${base}/api/v1${path}`, {
    method,
    headers: body ? { 'Content-Type': 'application/json' } : {},
    body: body ? JSON.stringify(body) : undefined,
  });
  const text = await r.text();
  return { status: r.status, body: text ? JSON.parse(text) : null };
}

const finalStates = ['SUCCEEDED', 'FAILED', 'STOPPED'];
async function waitFor(id, done, seconds, what) {
  const end = Date.now() + seconds * 1000;
  for (;;) {
    const j = (await api('GET', `/jobs/${id}`)).body;
    if (done(j)) return j;
    if (Date.now() > end)
      throw new Error(
        `job ${id} never ${what} in ${seconds} s: ${JSON.stringify({ state: j.state, reason: j.reason, cluster: j.cluster, progress: j.progress })}`,
      );
    await new Promise((r) => setTimeout(r, 500));
  }
}
const ended = (id, seconds) => waitFor(id, (j) => finalStates.includes(j.state), seconds, 'ended');

async function all(id, kind) {
  const items = [];
  for (let token = ''; ; ) {
    const r = await api('GET', `/jobs/${id}/${kind}?limit=100${token ? `&page_token=${token}` : ''}`);
    assert.equal(r.status, 200, JSON.stringify(r.body));
    const page = r.body;
    items.push(...page.items);
    if (!page.next_page_token) return items;
    token = page.next_page_token;
  }
}
const lines = async (id) => (await all(id, 'logs')).map((e) => e.body.line);
// What Slurm says of a job now (scontrol, as the executor reads it).
const slurmState = (slurmId) =>
  execFileSync('scontrol', ['show', 'job', '-o', slurmId])
    .toString()
    .match(/JobState=(\S+)/)[1];

const tiny = (episodes) => ({
  episodes,
  learning_starts: 2,
  batch_size: 16,
  replay: { capacity: 20000 },
  eval: { every: 50, episodes: 1 },
});
// Per-step timings differ between any two runs; everything else must be equal.
const withoutTimings = (groups) =>
  JSON.parse(JSON.stringify(groups, (k, v) => (k === 'step_ms_median' ? undefined : v)));

before(async () => {
  execFileSync('sh', ['-c', `echo '{"poll_seconds": 0.5}' > ${join(data, 'cluster.json')}`]);
  server = await startServer();
  base = server.base;
});

after(() => {
  server?.child.kill('SIGTERM');
  console.log(`cluster test timings (s): ${JSON.stringify(timings)}`);
  rmSync(data, { recursive: true, force: true });
});

test('an evaluate job runs as a 3-task Slurm array whose merged table equals the local run', async () => {
  const t0 = Date.now();
  const spec = {
    seed: 11,
    shards: 3,
    evaluation: {
      sds_sets: [[0.007, 0.02, 0.056, 0.091]],
      planners: ['random', 'lawnmower', 'pso', 'ddqn'],
      episodes: 6,
    },
  };
  const onSlurm = await api('POST', '/jobs', { type: 'evaluate', spec });
  assert.equal(onSlurm.status, 201, JSON.stringify(onSlurm.body));
  assert.equal(onSlurm.body.executor, 'slurm');
  const here = await api('POST', '/jobs', { type: 'evaluate', spec, executor: 'local' });
  assert.equal(here.body.executor, 'local');
  const a = await ended(onSlurm.body.id, 300);
  const b = await ended(here.body.id, 300);
  assert.equal(a.state, 'SUCCEEDED', JSON.stringify(a));
  assert.equal(b.state, 'SUCCEEDED');
  assert.equal(a.cluster.slurm_state, 'COMPLETED');
  assert.equal(a.progress.done, 24);
  const log = await lines(a.id);
  assert.match(log[0], /submitted to Slurm as job \d+ \(an array of 3 tasks\)/);
  for (const k of [0, 1, 2])
    assert.ok(
      log.some((l) => l.startsWith(`[task-${k}-attempt-1]`)),
      `task ${k}'s output: ${log}`,
    );
  assert.deepEqual(withoutTimings(a.result.groups), withoutTimings(b.result.groups));
  const names = (await api('GET', `/jobs/${a.id}/artifacts`)).body.items.map((x) => x.name);
  for (const n of ['result.json', 'table.md', 'steps.csv']) assert.ok(names.includes(n), names.join());
  timings.evaluate_array = (Date.now() - t0) / 1000;
});

test('a train job runs as a learner and 2 actors on Slurm, and its policy plans a mission', async () => {
  const t0 = Date.now();
  const job = await api('POST', '/jobs', { type: 'train', spec: tiny(40), cluster: { actors: 2 } });
  assert.equal(job.status, 201, JSON.stringify(job.body));
  const j = await ended(job.body.id, 300);
  assert.equal(j.state, 'SUCCEEDED', JSON.stringify(j));
  assert.equal(j.result.episodes, 40);
  assert.equal(j.result.actors, 2);
  const log = await lines(j.id);
  assert.match(log[0], /\(3 tasks\)/);
  for (const who of [/actor 1: \d+ episodes/, /actor 2: \d+ episodes/, /learner: 40 episodes/])
    assert.ok(
      log.some((l) => who.test(l)),
      `${who}: ${log.join('\n')}`,
    );
  const metrics = (await all(j.id, 'metrics')).filter((m) => m.body.series === 'train');
  assert.deepEqual(
    metrics.map((m) => m.body.episode),
    [...Array(40).keys()],
  );
  const policies = (await api('GET', '/policies')).body.items.map((p) => p.name);
  assert.ok(policies.includes(j.id), policies.join());
  const mission = await api('POST', '/missions', { planner: 'ddqn', policy: j.id, budget: 20, seed: 5 });
  assert.equal(mission.status, 201, JSON.stringify(mission.body));
  assert.equal((await api('POST', `/missions/${mission.body.id}/run`, { step_delay_ms: 0 })).status, 202);
  for (const end = Date.now() + 60000; ; ) {
    const m = (await api('GET', `/missions/${mission.body.id}`)).body;
    if (m.state === 'FINISHED') {
      assert.ok(m.t > 0);
      break;
    }
    assert.ok(Date.now() < end, `mission never finished: ${JSON.stringify(m)}`);
    await new Promise((r) => setTimeout(r, 200));
  }
  timings.train_learner_and_2_actors = (Date.now() - t0) / 1000;
});

test('a stop cancels the running Slurm job', async () => {
  const t0 = Date.now();
  const job = await api('POST', '/jobs', { type: 'train', spec: tiny(100000) });
  const running = await waitFor(job.body.id, (j) => j.state === 'RUNNING' && j.progress.done > 0, 120, 'ran');
  const slurmId = running.cluster.slurm_job_id;
  assert.equal(slurmState(slurmId), 'RUNNING');
  assert.equal((await api('POST', `/jobs/${job.body.id}/stop`)).status, 202);
  const j = await ended(job.body.id, 120);
  assert.equal(j.state, 'STOPPED');
  assert.equal(j.reason, 'stop requested');
  assert.equal(j.cluster.slurm_state, 'CANCELLED');
  assert.equal(slurmState(slurmId), 'CANCELLED');
  assert.ok((await lines(j.id)).includes(`scancel ${slurmId}`));
  timings.stop = (Date.now() - t0) / 1000;
});

test('a server killed with -9 during a cluster job re-attaches to it on restart and finishes it', async () => {
  const t0 = Date.now();
  const job = await api('POST', '/jobs', { type: 'train', spec: tiny(250) });
  const running = await waitFor(
    job.body.id,
    (j) => j.state === 'RUNNING' && j.progress.done > 10,
    120,
    'ran',
  );
  server.child.kill('SIGKILL');
  await new Promise((r) => server.child.on('exit', r));
  // The job goes on on Slurm without the server.
  assert.equal(slurmState(running.cluster.slurm_job_id), 'RUNNING');
  server = await startServer();
  base = server.base;
  const j = await ended(job.body.id, 300);
  assert.equal(j.state, 'SUCCEEDED', JSON.stringify(j));
  assert.equal(j.result.episodes, 250);
  assert.equal(j.cluster.slurm_job_id, running.cluster.slurm_job_id);
  const log = await lines(j.id);
  assert.ok(log.includes(`re-attached to Slurm job ${running.cluster.slurm_job_id}`), log.join('\n'));
  // Every episode's metric once, none lost or doubled across the restart.
  const episodes = (await all(j.id, 'metrics'))
    .filter((m) => m.body.series === 'train')
    .map((m) => m.body.episode);
  assert.deepEqual(episodes, [...Array(250).keys()]);
  timings.kill_9_and_reattach = (Date.now() - t0) / 1000;
});

test('a training job cut by its time limit is resubmitted, resumes and ends equal to an uninterrupted run', async () => {
  const t0 = Date.now();
  const episodes = 700;
  const cut = await api('POST', '/jobs', {
    type: 'train',
    spec: tiny(episodes),
    cluster: { time_limit: '1' },
  });
  const whole = await api('POST', '/jobs', { type: 'train', spec: tiny(episodes) });
  assert.equal(cut.status, 201, JSON.stringify(cut.body));
  const a = await ended(cut.body.id, 480);
  const b = await ended(whole.body.id, 480);
  assert.equal(a.state, 'SUCCEEDED', JSON.stringify(a));
  assert.equal(b.state, 'SUCCEEDED');
  assert.ok(a.cluster.attempt >= 2, `never cut: ${JSON.stringify(a.cluster)}`);
  assert.equal(b.cluster.attempt, 1);
  const log = await lines(a.id);
  assert.ok(
    log.some((l) => /DUE TO TIME LIMIT/.test(l)),
    log.join('\n'),
  );
  assert.ok(log.some((l) => /reached its time limit: resubmitting/.test(l)));
  assert.equal(a.result.episodes, episodes);
  assert.equal(b.result.episodes, episodes);
  // The logs' episodes and returns: equal, row for row (resuming is exact).
  const rows = (id) =>
    readFileSync(join(shared, id, 'train/log.csv'), 'utf8')
      .trim()
      .split('\n')
      .slice(1)
      .map((r) => r.split(',').slice(0, 2).join());
  const [ra, rb] = [rows(a.id), rows(b.id)];
  assert.equal(ra.length, episodes);
  assert.deepEqual(ra, rb);
  const metricEpisodes = (await all(a.id, 'metrics'))
    .filter((m) => m.body.series === 'train')
    .map((m) => m.body.episode);
  assert.deepEqual(metricEpisodes, [...Array(episodes).keys()]);
  timings.time_limit_and_resume = (Date.now() - t0) / 1000;
  timings.time_limit_attempts = a.cluster.attempt;
});
