// A stranger's path through the README: the server `make run` starts (its own command line,
// read from the Makefile), then every command of the README's five-minute tour, read from the
// README itself and run as written, in order, from a folder laid out like the repository root.
// Three things differ from a person at a terminal, each said here: the server listens on ports
// the system picks (--port 0: the README's localhost:8080 is replaced by the one it prints,
// and field-sim is told the address);
// the ids a command printed (m-..., j-...) are put where the README writes them; and after a
// command that starts background work, the test waits for that work as a person would.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync, spawn } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync, symlinkSync, existsSync, statSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '../..');
const binary = process.env.LAKEWATCH_BINARY || join(root, 'build/lakewatch');
const slowdown = Number(process.env.LAKEWATCH_TEST_SLOWDOWN || 1);

const sleep = (ms) => new Promise((ok) => setTimeout(ok, ms));

// The tour's shell lines: the fenced blocks between "## A five-minute tour" and the next "## ".
function tourCommands() {
  const readme = readFileSync(join(root, 'README.md'), 'utf8');
  const tour = readme.slice(
    readme.indexOf('## A five-minute tour'),
    readme.indexOf('\n## ', readme.indexOf('## A five-minute tour') + 5),
  );
  const commands = [];
  for (const [, block] of tour.matchAll(/```sh\n([\s\S]*?)```/g)) {
    for (const line of block.replace(/\\\n\s*/g, ' ').split('\n')) {
      const command = line.replace(/\s+#.*$/, '').trim();
      if (command && !command.startsWith('#')) commands.push(command);
    }
  }
  return commands;
}

// `make run`'s server command, from the Makefile's run target.
function makeRunArguments() {
  const makefile = readFileSync(join(root, 'Makefile'), 'utf8');
  const recipe = makefile.match(/^run:.*\n\t(.*)$/m);
  assert.ok(recipe, 'no run target in the Makefile');
  return recipe[1].replace(/^\$\(BUILD_DIR\)\/lakewatch\s+/, '').split(/\s+/);
}

// A GET, tried again once when its kept-alive connection was closed under it: the server
// closes idle connections after 5 s, and a pooled one may be reused just as it does.
async function getJson(url) {
  const r = await fetch(url).catch(() => sleep(100).then(() => fetch(url)));
  assert.equal(r.status, 200, `${url}: ${r.status} ${await r.clone().text()}`);
  return r.json();
}

async function waitFor(what, url, done, seconds) {
  const until = Date.now() + seconds * 1000 * slowdown;
  for (;;) {
    const body = await getJson(url);
    if (done(body)) return body;
    assert.ok(
      Date.now() < until,
      `${what} not done after ${seconds} s: ${JSON.stringify(body).slice(0, 400)}`,
    );
    await sleep(250);
  }
}

test(
  "the README's tour runs as written against the server make run starts",
  { timeout: 600_000 * slowdown },
  async () => {
    const commands = tourCommands();
    assert.ok(
      commands.length >= 6,
      `the tour has ${commands.length} commands: the README's tour was not found`,
    );

    // A folder like the repository root: build/ is the tested build, the rest the tree's own.
    const work = mkdtempSync(join(tmpdir(), 'lakewatch-tour-'));
    symlinkSync(dirname(binary), join(work, 'build'));
    for (const folder of ['configs', 'maps', 'policies']) symlinkSync(join(root, folder), join(work, folder));

    const args = makeRunArguments().map((a) => a.replace(/^(8080|8081)$/, '0'));
    assert.equal(args.filter((a) => a === '0').length, 2, `make run's ports not found in ${args.join(' ')}`);
    const server = spawn(binary, args, { cwd: work, stdio: ['ignore', 'pipe', 'pipe'] });
    let serverLog = '';
    server.stdout.on('data', (d) => (serverLog += d));
    server.stderr.on('data', (d) => (serverLog += d));
    let port = 0;
    try {
      for (let waited = 0; !port; waited += 100) {
        port = Number((serverLog.match(/serve: http:\/\/127\.0\.0\.1:(\d+)\//) || [])[1] || 0);
        assert.ok(
          waited < 60_000 * slowdown && server.exitCode === null,
          `the server did not start:\n${serverLog}`,
        );
        if (!port) await sleep(100);
      }
      const base = `http://127.0.0.1:${port}`;
      await getJson(`${base}/healthz`).catch((e) => {
        throw new Error(`${e.message}\nserver:\n${serverLog}`);
      });

      let mission = null;
      let job = null;
      for (const written of commands) {
        let command = written.replaceAll('localhost:8080', `127.0.0.1:${port}`);
        if (mission) command = command.replaceAll('m-...', mission);
        if (job) command = command.replaceAll('j-...', job);
        if (/lakewatch field-sim/.test(command)) command += ` --server ${base}`;
        assert.ok(!/[mj]-\.\.\./.test(command), `"${written}": no id printed before it`);
        let out;
        try {
          out = execFileSync('bash', ['-c', `set -o pipefail; ${command}`], {
            cwd: work,
            encoding: 'utf8',
            timeout: 300_000 * slowdown,
          });
        } catch (e) {
          assert.fail(
            `"${written}" failed (${e.status}):\n${e.stdout}\n${e.stderr}\nserver:\n${serverLog.slice(-2000)}`,
          );
        }
        // execFileSync held the event loop: fetch's pooled connection may have been closed by
        // the server's keep-alive deadline meanwhile, unseen. A turn of the loop sees it closed
        // (reused, the next fetch fails: "other side closed").
        await sleep(100);
        // A curl that printed the API's error JSON failed, whatever its exit code.
        assert.ok(!/^\{"error_code"/.test(out), `"${written}" answered an error: ${out}`);
        if (/-XPOST \S*\/api\/v1\/missions /.test(command)) {
          const created = JSON.parse(out);
          assert.match(created.id, /^m-/);
          assert.equal(created.state, 'READY');
          mission = created.id;
        } else if (/\/api\/v1\/jobs /.test(command) && /-XPOST/.test(command)) {
          const created = JSON.parse(out);
          assert.match(created.id, /^j-/);
          job = created.id;
        } else if (/\/missions\/m-[^/\s]+\/run/.test(command)) {
          await waitFor(
            'the mission',
            `${base}/api/v1/missions/${mission}`,
            (m) => m.state === 'FINISHED',
            60,
          );
        } else if (/\/jobs\/j-[^/\s]+$/.test(command.split(' ').pop())) {
          const finished = await waitFor(
            'the training job',
            `${base}/api/v1/jobs/${job}`,
            (j) => j.state !== 'PENDING' && j.state !== 'RUNNING',
            400,
          );
          assert.equal(finished.state, 'SUCCEEDED', JSON.stringify(finished).slice(0, 600));
        } else if (/lakewatch evaluate/.test(command)) {
          assert.match(out, /\| random \|/, 'the evaluation printed no table');
        } else if (/lakewatch field-sim/.test(command)) {
          assert.match(out, /same trajectory and metrics as simulation mode/);
        } else if (/lakewatch mission/.test(command)) {
          assert.match(out, /RMSE/);
        }
      }
      // The frame the tour downloads is a real PNG, and the trained policy plans a mission by
      // the job's id, as the tour says.
      const png = readFileSync(join(work, 'mean.png'));
      assert.equal(png.subarray(1, 4).toString(), 'PNG');
      assert.ok(statSync(join(work, 'mean.png')).size > 1000);
      const r = await fetch(`${base}/api/v1/missions`, {
        method: 'POST',
        headers: { 'Content-Type': 'application/json' },
        body: JSON.stringify({ map: 'ypacarai', planner: 'ddqn', policy: job }),
      });
      assert.equal(r.status, 201, await r.text());
    } catch (e) {
      // What the server said, and whether it is still there, beside any failure.
      e.message += `\nserver (exit ${server.exitCode}, signal ${server.signalCode}):\n${serverLog.slice(-3000)}`;
      throw e;
    } finally {
      server.kill('SIGTERM');
      await new Promise((ok) => (server.exitCode !== null ? ok() : server.on('exit', ok)));
      if (existsSync(work)) rmSync(work, { recursive: true, force: true });
    }
  },
);
