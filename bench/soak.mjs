// `make soak`: a bounded load test of `lakewatch serve` on loopback. For --seconds it runs
// wrk against a cached route (GET /api/v1/maps) and a frame route (a finished mission's
// PNG), keeps --missions simulations running (paced, so that they are mid-run when the
// server dies), WebSocket subscribers that read every step and some that never read,
// clients that trickle their headers, and kills the server with SIGKILL --kills times in
// the first half (restarting it on the same data folder and running the missions on).
// Then every mission is run again as a twin on the same server without interruption, and
// every stored step is compared with its twin's. It prints what held and exits non-zero
// if a step was lost or differs, a 5xx was answered, a stream skipped a step, or the
// server's RSS in the last minute is more than 10% above its RSS in the first minute after
// warm-up (medians of samples every 5 s). Hostile clients run
// throughout: requests smuggled behind a GET's body or a bare LF (none may run), answers
// asked with 1 000 ranges (none may be larger than the whole file), subscribers that send a
// fragmented message that never ends (each closed with 1009), and 600 connections that
// trickle from ten loopback addresses while /healthz is probed from another (its slowest
// answer is reported; the server's --max-connections is set above the flood, beyond which
// connections would wait their turn).
// Usage: node bench/soak.mjs --binary build/lakewatch [--seconds 600] [--report FILE]
import { spawn, execFile } from 'node:child_process';
import crypto from 'node:crypto';
import fs from 'node:fs';
import net from 'node:net';
import os from 'node:os';
import path from 'node:path';

const args = Object.fromEntries(
  process.argv
    .slice(2)
    .reduce((pairs, a, k, all) => (a.startsWith('--') ? [...pairs, [a.slice(2), all[k + 1]]] : pairs), []),
);
if ('help' in args) {
  console.log(
    'usage: node bench/soak.mjs --binary PATH [--seconds 600] [--missions 6] ' +
      '[--kills 3] [--port 18700] [--idle-missions-mb 32] [--frame-cache-mb 16] ' +
      '[--no-flood] [--no-fragments] [--report FILE]',
  );
  process.exit(0);
}
const binary = args.binary ?? 'build/lakewatch';
const seconds = Number(args.seconds ?? 600);
const concurrentMissions = Number(args.missions ?? 6);
const kills = Number(args.kills ?? 3);
const port = Number(args.port ?? 18700);
// The server's two memory caches, small so that they are full within the warm-up: what
// grows after it is not a cache filling.
const idleMb = Number(args['idle-missions-mb'] ?? 32);
const frameMb = Number(args['frame-cache-mb'] ?? 16);
const wsPort = port + 1;
const data = fs.mkdtempSync(path.join(os.tmpdir(), 'lakewatch-soak-'));
const base = `http://127.0.0.1:${port}`;
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const log = (...a) => console.log(`soak ${((Date.now() - t0) / 1000).toFixed(0).padStart(4)} s:`, ...a);
const t0 = Date.now();

const tally = {
  requests: 0,
  status5xx: 0,
  whileDown: 0,
  otherErrors: 0,
  missionsRun: 0,
  kills: 0,
  slowRefused: 0,
  stalledClosed: 0,
  streamSteps: 0,
  streamGaps: 0,
  smuggledSent: 0,
  rangeAsks: 0,
  rangeTooLarge: 0,
  fragmentersClosed1009: 0,
  fragmenters: 0,
  floodRefused503: 0,
  healthzProbes: 0,
  healthzSlowestMs: 0,
};
const fail = [];

// ---- the server ---------------------------------------------------------------------------
let server = null;
let down = true; // between a kill and the restarted server's first answer
async function startServer() {
  server = spawn(
    binary,
    [
      'serve',
      '--port',
      String(port),
      '--ws-port',
      String(wsPort),
      '--data-dir',
      data,
      '--idle-missions-mb',
      String(idleMb),
      '--frame-cache-mb',
      String(frameMb),
      '--max-connections',
      '1024',
    ],
    { stdio: ['ignore', 'ignore', 'pipe'] },
  );
  server.stderr.on('data', (d) => fs.appendFileSync(path.join(data, 'serve.log'), d));
  for (let k = 0; k < 300; ++k) {
    try {
      if ((await fetch(`${base}/healthz`)).ok) {
        down = false;
        return;
      }
    } catch {
      /* not up yet */
    }
    await sleep(100);
  }
  throw new Error('the server did not start: see ' + path.join(data, 'serve.log'));
}
// The server's resident memory, or null while it is not running (between a kill and its restart).
function rssMb() {
  try {
    const status = fs.readFileSync(`/proc/${server.pid}/status`, 'utf8');
    return Number(/VmRSS:\s+(\d+)/.exec(status)[1]) / 1024;
  } catch {
    return null;
  }
}
async function killServer() {
  down = true;
  const gone = new Promise((r) => server.once('exit', r));
  server.kill('SIGKILL');
  await gone;
  tally.kills++;
}

async function api(method, route, body) {
  tally.requests++;
  let r;
  try {
    r = await fetch(base + route, {
      method,
      headers: body ? { 'Content-Type': 'application/json' } : {},
      body: body ? JSON.stringify(body) : undefined,
    });
  } catch (e) {
    if (down) tally.whileDown++;
    else {
      tally.otherErrors++;
      log('request failed:', method, route, e.cause?.code ?? e.message);
    }
    return null;
  }
  if (r.status >= 500) {
    if (down) tally.whileDown++;
    else {
      tally.status5xx++;
      fail.push(`${method} ${route}: ${r.status} ${await r.text()}`);
    }
    return null;
  }
  const text = await r.text();
  return {
    status: r.status,
    body: text && r.headers.get('content-type')?.includes('json') ? JSON.parse(text) : text,
  };
}

// ---- missions -----------------------------------------------------------------------------
const planners = ['lawnmower', 'random', 'pso', 'ddqn'];
const missions = new Map(); // id -> spec
let nextSeed = 1;
function newSpec() {
  const k = nextSeed++;
  return {
    planner: planners[k % planners.length],
    sds: [0.007, 0.02, 0.056].slice(0, 2 + (k % 2)),
    budget: 60 + 10 * (k % 5),
    seed: 1000 + k,
  };
}
async function runMission(id) {
  await api('POST', `/api/v1/missions/${id}/run`, { step_delay_ms: 40 });
}
async function missionWorker(until) {
  while (Date.now() < until) {
    if (down) {
      await sleep(200);
      continue;
    }
    const spec = newSpec();
    const created = await api('POST', '/api/v1/missions', spec);
    if (!created || created.status !== 201) {
      await sleep(500);
      continue;
    }
    const id = created.body.id;
    missions.set(id, spec);
    tally.missionsRun++;
    await runMission(id);
    while (Date.now() < until) {
      await sleep(300);
      const m = await api('GET', `/api/v1/missions/${id}`);
      if (!m) continue;
      if (m.body.state === 'FINISHED') break;
      // After a restart the mission waits at its last durable step: run it on.
      if (m.body.state !== 'RUNNING') await runMission(id);
    }
  }
}

// ---- WebSocket subscribers ----------------------------------------------------------------
// A reader checks that the steps come in order without a gap; a stalled one completes the
// handshake, then reads nothing for its time, and then drains what is there: a close frame
// from the server (1013 when it fell too far behind) says the server let it go.
function subscribe(topic, { read }, seconds) {
  return new Promise((resolve) => {
    const socket = net.connect(wsPort, '127.0.0.1');
    const key = crypto.randomBytes(16).toString('base64');
    let buffer = Buffer.alloc(0);
    let upgraded = false;
    let expected = null;
    let closeCode = null;
    const timer = setTimeout(() => {
      if (read) return socket.destroy();
      socket.resume(); // the stalled one drains, then goes
      setTimeout(() => socket.destroy(), 3000);
    }, seconds * 1000);
    socket.on('connect', () =>
      socket.write(
        `GET /${topic} HTTP/1.1\r\nHost: 127.0.0.1:${wsPort}\r\nUpgrade: websocket\r\n` +
          `Connection: Upgrade\r\nSec-WebSocket-Key: ${key}\r\nSec-WebSocket-Version: 13\r\n\r\n`,
      ),
    );
    socket.on('data', (chunk) => {
      buffer = Buffer.concat([buffer, chunk]);
      if (!upgraded) {
        const end = buffer.indexOf('\r\n\r\n');
        if (end < 0) return;
        upgraded = buffer.subarray(0, 12).toString().includes('101');
        buffer = buffer.subarray(end + 4);
        if (!read) socket.pause(); // reads nothing: the kernel's buffers fill
      }
      while (buffer.length >= 2) {
        const opcode = buffer[0] & 15;
        let length = buffer[1] & 127,
          at = 2;
        if (length === 126) {
          if (buffer.length < 4) return;
          length = buffer.readUInt16BE(2);
          at = 4;
        } else if (length === 127) {
          if (buffer.length < 10) return;
          length = Number(buffer.readBigUInt64BE(2));
          at = 10;
        }
        if (buffer.length < at + length) return;
        const payload = buffer.subarray(at, at + length);
        buffer = buffer.subarray(at + length);
        if (opcode === 8) closeCode = payload.length >= 2 ? payload.readUInt16BE(0) : 1005;
        if (opcode !== 1 || !read) continue;
        const message = JSON.parse(payload.toString());
        if (message.type !== 'step') continue;
        tally.streamSteps++;
        if (expected !== null && message.t !== expected) {
          tally.streamGaps++;
          fail.push(`${topic}: step ${message.t} after ${expected - 1}`);
        }
        expected = message.t + 1;
      }
    });
    socket.on('error', () => {});
    socket.on('close', () => {
      clearTimeout(timer);
      if (!read && closeCode === 1013) tally.stalledClosed++;
      resolve(expected);
    });
  });
}
async function subscriberWorker(until, read) {
  while (Date.now() < until) {
    const running = [...missions.keys()].slice(-concurrentMissions);
    if (down || running.length === 0) {
      await sleep(500);
      continue;
    }
    const id = running[Math.floor(Math.random() * running.length)];
    const hold = Math.max(1, Math.min(read ? 20 : 60, (until - Date.now()) / 1000));
    await subscribe(`missions/${id}`, { read }, hold);
  }
}

// ---- slow clients -------------------------------------------------------------------------
// Each sends a request line, then a header line every 500 ms: the head deadline answers it.
function slowClient() {
  return new Promise((resolve) => {
    const socket = net.connect(port, '127.0.0.1');
    let answer = '';
    const timer = setInterval(() => socket.write('X-Slow: 1\r\n'), 500);
    socket.on('connect', () => socket.write(`GET /healthz HTTP/1.1\r\nHost: 127.0.0.1:${port}\r\n`));
    socket.on('data', (d) => {
      answer += d;
    });
    socket.on('error', () => {});
    socket.on('close', () => {
      clearInterval(timer);
      if (answer.startsWith('HTTP/1.1 408')) tally.slowRefused++;
      resolve();
    });
  });
}
async function slowWorker(until) {
  while (Date.now() < until) {
    if (down) {
      await sleep(500);
      continue;
    }
    await slowClient();
  }
}

// ---- hostile clients ----------------------------------------------------------------------
// One raw exchange from `source` (a loopback address): the bytes, then all that comes back
// until the server closes or `ms` pass.
function raw(bytes, { source = '127.0.0.1', ms = 3000 } = {}) {
  return new Promise((resolve) => {
    const socket = net.connect({ port, host: '127.0.0.1', localAddress: source });
    let answer = Buffer.alloc(0);
    const timer = setTimeout(() => socket.destroy(), ms);
    socket.on('connect', () => socket.write(bytes));
    socket.on('data', (d) => (answer = Buffer.concat([answer, d])));
    socket.on('error', () => {});
    socket.on('close', () => {
      clearTimeout(timer);
      resolve(answer);
    });
  });
}
const host = `Host: 127.0.0.1:${port}\r\n`;
// A mission named "smuggled" hidden behind a framing the server must refuse: it never runs.
const hiddenBody = '{"planner": "random", "name": "smuggled-soak"}';
const hidden =
  `POST /api/v1/missions HTTP/1.1\r\n${host}Content-Type: application/json\r\n` +
  `Content-Length: ${hiddenBody.length}\r\n\r\n${hiddenBody}`;
async function smuggleWorker(until) {
  while (Date.now() < until) {
    if (!down) {
      await raw(`GET /api/v1/version HTTP/1.1\r\n${host}Content-Length: ${hidden.length}\r\n\r\n${hidden}`);
      await raw(`GET /api/v1/version HTTP/1.1\n${host}Content-Length: ${hidden.length}\r\n\r\n${hidden}`);
      tally.smuggledSent += 2;
    }
    await sleep(1000);
  }
}
// A static file asked with 1 000 ranges: at most the file once, plus its head.
async function rangeWorker(until) {
  const whole = (await (await fetch(`${base}/app.js`).catch(() => null))?.arrayBuffer())?.byteLength ?? 0;
  const ranges = Array.from({ length: 1000 }, () => '0-').join(',');
  while (Date.now() < until) {
    if (!down && whole) {
      const answer = await raw(
        `GET /app.js HTTP/1.1\r\n${host}Accept-Encoding: identity\r\nRange: bytes=${ranges}\r\nConnection: close\r\n\r\n`,
      );
      tally.rangeAsks++;
      if (answer.length > whole + 4096) {
        tally.rangeTooLarge++;
        fail.push(`a 1000-range ask answered ${answer.length} bytes for a ${whole}-byte file`);
      }
    }
    await sleep(2000);
  }
}
// A subscriber that sends one text message in fragments of 16 KiB that never ends.
function fragmenter() {
  return new Promise((resolve) => {
    const socket = net.connect(wsPort, '127.0.0.1');
    const key = crypto.randomBytes(16).toString('base64');
    let buffer = Buffer.alloc(0),
      upgraded = false,
      sent = 0,
      timer = null;
    const frame = (first) => {
      const payload = Buffer.alloc(16 * 1024, 120);
      const head = Buffer.from([first ? 0x01 : 0x00, 0x80 | 126, 0x40, 0x00, 1, 2, 3, 4]);
      for (let k = 0; k < payload.length; ++k) payload[k] ^= head[4 + (k % 4)];
      return Buffer.concat([head, payload]);
    };
    const done = setTimeout(() => socket.destroy(), 10000);
    socket.on('connect', () =>
      socket.write(
        `GET /missions/${[...missions.keys()].at(-1)} HTTP/1.1\r\nHost: 127.0.0.1:${wsPort}\r\n` +
          `Upgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Key: ${key}\r\nSec-WebSocket-Version: 13\r\n\r\n`,
      ),
    );
    socket.on('data', (chunk) => {
      buffer = Buffer.concat([buffer, chunk]);
      if (!upgraded) {
        const end = buffer.indexOf('\r\n\r\n');
        if (end < 0) return;
        upgraded = true;
        buffer = buffer.subarray(end + 4);
        timer = setInterval(() => socket.write(frame(sent++ === 0)), 20);
      }
      // A close frame with 1009 (message too big) anywhere in what came.
      for (
        let at = buffer.indexOf(0x88);
        at >= 0 && at + 3 < buffer.length;
        at = buffer.indexOf(0x88, at + 1)
      )
        if (buffer[at + 1] >= 2 && buffer.readUInt16BE(at + 2) === 1009) {
          tally.fragmentersClosed1009++;
          buffer = Buffer.alloc(0);
          break;
        }
    });
    socket.on('error', () => {});
    socket.on('close', () => {
      clearInterval(timer);
      clearTimeout(done);
      tally.fragmenters++;
      resolve();
    });
  });
}
async function fragmentWorker(until) {
  while (Date.now() < until) {
    if (down || missions.size === 0) await sleep(500);
    else await fragmenter();
  }
}
// 600 connections from 127.0.0.2 .. 127.0.0.11 that trickle their heads (each is answered
// 408 at its deadline and opened again), and /healthz asked from 127.0.0.12 meanwhile.
function trickler(source) {
  return new Promise((resolve) => {
    const socket = net.connect({ port, host: '127.0.0.1', localAddress: source });
    let answer = '';
    const timer = setInterval(() => socket.write('X-Slow: 1\r\n'), 1000);
    socket.on('connect', () => socket.write(`GET /healthz HTTP/1.1\r\n${host}`));
    socket.on('data', (d) => (answer += d));
    socket.on('error', () => {});
    socket.on('close', () => {
      clearInterval(timer);
      if (answer.startsWith('HTTP/1.1 503')) tally.floodRefused503++;
      resolve();
    });
  });
}
async function floodWorker(until, source) {
  while (Date.now() < until) {
    if (down) await sleep(500);
    else await trickler(source);
  }
}
async function healthzProbe(until) {
  while (Date.now() < until) {
    if (!down) {
      const started = Date.now();
      const answer = await raw(`GET /healthz HTTP/1.1\r\n${host}Connection: close\r\n\r\n`, {
        source: '127.0.0.12',
      });
      if (!down && answer.toString().startsWith('HTTP/1.1 200')) {
        tally.healthzProbes++;
        tally.healthzSlowestMs = Math.max(tally.healthzSlowestMs, Date.now() - started);
      }
    }
    await sleep(250);
  }
}

// ---- wrk ----------------------------------------------------------------------------------
const wrkRounds = [];
function wrk(route, secs) {
  return new Promise((resolve) => {
    execFile('wrk', ['-t1', '-c8', `-d${secs}s`, '--latency', base + route], (err, out) => {
      const rps = Number(/Requests\/sec:\s+([\d.]+)/.exec(out ?? '')?.[1] ?? 0);
      const p99 = /\s99%\s+([\d.]+)(us|ms|s)/.exec(out ?? '');
      const p99ms = p99 ? Number(p99[1]) * { us: 0.001, ms: 1, s: 1000 }[p99[2]] : NaN;
      const non2xx = Number(/Non-2xx or 3xx responses:\s+(\d+)/.exec(out ?? '')?.[1] ?? 0);
      resolve({ route, rps, p99ms, non2xx, error: err ? String(err) : '' });
    });
  });
}

// ---- the run ------------------------------------------------------------------------------
await startServer();
log(
  `server up (pid ${server.pid}), data ${data}; ${seconds} s, ${concurrentMissions} missions, ${kills} kills`,
);
const end = t0 + seconds * 1000;
const loadEnd = end - 5000;
const workers = [
  ...Array.from({ length: concurrentMissions }, () => missionWorker(loadEnd)),
  ...Array.from({ length: 4 }, () => subscriberWorker(loadEnd, true)),
  ...Array.from({ length: 4 }, () => subscriberWorker(loadEnd, false)),
  ...Array.from({ length: 16 }, () => slowWorker(loadEnd)),
  smuggleWorker(loadEnd),
  rangeWorker(loadEnd),
  ...Array.from({ length: 'no-fragments' in args ? 0 : 2 }, () => fragmentWorker(loadEnd)),
  ...Array.from({ length: 'no-flood' in args ? 0 : 600 }, (_, k) =>
    floodWorker(loadEnd, `127.0.0.${2 + (k % 10)}`),
  ),
  healthzProbe(loadEnd),
];
// Kills in the first half; the rest is one server's life, whose memory is measured.
const killTimes = Array.from({ length: kills }, (_, k) => t0 + ((k + 1) * seconds * 500) / (kills + 1));
const rssSamples = [];
let warmRss = null,
  rssSampler = null,
  warmAt = null,
  frameRoute = null;
const lastKill = killTimes.length ? killTimes[killTimes.length - 1] : t0;
while (Date.now() < loadEnd - 1000) {
  if (killTimes.length && Date.now() >= killTimes[0]) {
    killTimes.shift();
    log(`kill -9 (RSS ${rssMb()?.toFixed(0)} MB)`);
    await killServer();
    await startServer();
    log('restarted');
    continue;
  }
  if (!warmRss && Date.now() >= lastKill + 60000) {
    warmRss = rssMb();
    warmAt = Date.now();
    log(`RSS after warm-up ${warmRss.toFixed(0)} MB`);
    // RSS swings by tens of MB with each render and burst: it is sampled every 5 s from here
    // on, and the median of the first minute is compared with the median of the last.
    rssSampler = setInterval(() => {
      const mb = rssMb();
      if (mb !== null) rssSamples.push({ at: Date.now(), mb });
    }, 5000);
  }
  if (!frameRoute) {
    const done = await api('GET', '/api/v1/missions?limit=50');
    const finished = done?.body?.items?.find((m) => m.state === 'FINISHED');
    if (finished)
      frameRoute = `/api/v1/missions/${finished.id}/frames/${finished.t}/mean+trajectories.png?size=380x580`;
  }
  const secs = Math.max(
    1,
    Math.min(15, Math.floor((Math.min(loadEnd, killTimes[0] ?? loadEnd) - Date.now()) / 1000) - 1),
  );
  const round = await wrk(wrkRounds.length % 2 === 0 || !frameRoute ? '/api/v1/maps' : frameRoute, secs);
  wrkRounds.push(round);
  if (round.non2xx > 0) fail.push(`wrk ${round.route}: ${round.non2xx} answers not 2xx/3xx`);
}
await Promise.all(workers);
clearInterval(rssSampler);
const endRss = rssMb();
const loadOver = Date.now();
const windowMedian = (from, to) => {
  const mbs = rssSamples.filter((x) => x.at >= from && x.at <= to).map((x) => x.mb);
  mbs.sort((a, b) => a - b);
  return mbs.length ? mbs[Math.floor(mbs.length / 2)] : null;
};
const firstMinuteRss = warmAt ? windowMedian(warmAt, warmAt + 60000) : null;
const lastMinuteRss = windowMedian(loadOver - 60000, loadOver);
log(`load over; RSS ${endRss.toFixed(0)} MB; finishing every mission`);

// ---- every mission to its end, then its twin, step for step ---------------------------------
for (const id of missions.keys()) {
  for (let k = 0; k < 600; ++k) {
    const m = await api('GET', `/api/v1/missions/${id}`);
    if (m?.body?.state === 'FINISHED') break;
    if (m && m.body.state !== 'RUNNING')
      await api('POST', `/api/v1/missions/${id}/run`, { step_delay_ms: 0 });
    await sleep(100);
  }
}
let checked = 0,
  lost = 0,
  different = 0;
async function checkAgainstTwin(id, spec) {
  const twin = await api('POST', '/api/v1/missions', spec);
  await api('POST', `/api/v1/missions/${twin.body.id}/run`, { step_delay_ms: 0 });
  for (let k = 0; k < 600; ++k) {
    if ((await api('GET', `/api/v1/missions/${twin.body.id}`))?.body?.state === 'FINISHED') break;
    await sleep(100);
  }
  const mine = (await api('GET', `/api/v1/missions/${id}/steps?from=0&to=100000`)).body.items;
  const theirs = (await api('GET', `/api/v1/missions/${twin.body.id}/steps?from=0&to=100000`)).body.items;
  checked += mine.length;
  lost += Math.max(0, theirs.length - mine.length);
  for (let t = 0; t < Math.min(mine.length, theirs.length); ++t)
    if (JSON.stringify(mine[t]) !== JSON.stringify(theirs[t])) {
      different++;
      if (different <= 3) fail.push(`${id} step ${t} differs from its twin's`);
    }
  if (mine.length !== theirs.length) fail.push(`${id}: ${mine.length} steps, its twin ${theirs.length}`);
}
const toCheck = [...missions];
await Promise.all(
  Array.from({ length: concurrentMissions }, async () => {
    while (toCheck.length) await checkAgainstTwin(...toCheck.shift());
  }),
);
server.kill('SIGTERM');

const median = (xs) => {
  const s = [...xs].sort((a, b) => a - b);
  return s.length ? s[Math.floor(s.length / 2)] : NaN;
};
const smuggledRun = (await api('GET', '/api/v1/missions?q=smuggled-soak'))?.body?.total ?? 0;
const byRoute = (prefix) => wrkRounds.filter((r) => r.route.startsWith(prefix) && r.rps > 0);
const report = {
  seconds,
  kills: tally.kills,
  missions: missions.size,
  wrk_rounds: wrkRounds.length,
  maps_rps_median: median(byRoute('/api/v1/maps').map((r) => r.rps)),
  maps_p99_ms_median: median(byRoute('/api/v1/maps').map((r) => r.p99ms)),
  frame_rps_median: median(byRoute('/api/v1/missions/').map((r) => r.rps)),
  frame_p99_ms_median: median(byRoute('/api/v1/missions/').map((r) => r.p99ms)),
  api_requests: tally.requests,
  status_5xx: tally.status5xx,
  refused_while_down: tally.whileDown,
  other_errors: tally.otherErrors,
  stream_steps: tally.streamSteps,
  stream_gaps: tally.streamGaps,
  stalled_subscribers_closed: tally.stalledClosed,
  slow_clients_408: tally.slowRefused,
  rss_after_warmup_mb: warmRss,
  rss_end_mb: endRss,
  rss_first_minute_median_mb: firstMinuteRss,
  rss_last_minute_median_mb: lastMinuteRss,
  rss_samples: rssSamples.length,
  rss_measured_over_s: warmAt ? Math.round((loadOver - warmAt) / 1000) : 0,
  smuggled_sent: tally.smuggledSent,
  smuggled_run: smuggledRun,
  range_asks: tally.rangeAsks,
  range_answers_too_large: tally.rangeTooLarge,
  fragmented_subscribers: tally.fragmenters,
  fragmented_closed_1009: tally.fragmentersClosed1009,
  flood_connections_refused_503: tally.floodRefused503,
  healthz_probes: tally.healthzProbes,
  healthz_slowest_ms: tally.healthzSlowestMs,
  steps_checked: checked,
  steps_lost: lost,
  steps_different: different,
};
if (smuggledRun > 0) fail.push(`${smuggledRun} smuggled requests ran`);
if (tally.fragmenters > 0 && tally.fragmentersClosed1009 === 0)
  fail.push('no fragmented subscriber was closed with 1009');
if (firstMinuteRss && lastMinuteRss && lastMinuteRss > 1.1 * firstMinuteRss)
  fail.push(
    `RSS grew from ${firstMinuteRss.toFixed(0)} to ${lastMinuteRss.toFixed(0)} MB (medians of the first and last minute)`,
  );
if (!warmRss) fail.push('no RSS after warm-up (run longer: --seconds 600)');
if (lost || different) fail.push(`${lost} steps lost, ${different} different`);
console.log(JSON.stringify(report, null, 1));
if (args.report) fs.writeFileSync(args.report, JSON.stringify(report, null, 1) + '\n');
if (fail.length) {
  console.log('soak: FAILED\n  ' + fail.slice(0, 20).join('\n  '));
  process.exit(1);
}
fs.rmSync(data, { recursive: true, force: true });
console.log('soak: held');
