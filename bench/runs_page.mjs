// How long the dashboard takes to draw its missions table with 10 000 missions in the
// database: Chromium opens #/missions on a real server, timed from navigation to the first
// page's rows (target: at most 1 s). The database is the one `make bench`'s
// BM_MissionsFirstPage/10000 leaves in the temporary folder (run that first):
//   node bench/runs_page.mjs [DATA_DIR]   (default: $TMPDIR/lakewatch_bench_runs_10000)
import { spawn } from 'node:child_process';
import { existsSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, dirname, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from '../tests/web/node_modules/playwright-core/index.mjs';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '..');
const data = process.argv[2] || join(tmpdir(), 'lakewatch_bench_runs_10000');
if (!existsSync(join(data, 'ready'))) {
  console.error(
    `no database in ${data}: run build/bench/lakewatch_bench --benchmark_filter=MissionsFirstPage first`,
  );
  process.exit(2);
}
const server = spawn(join(root, 'build/lakewatch'), [
  'serve',
  '--port',
  '0',
  '--ws-port',
  '0',
  '--data-dir',
  data,
  '--web-dir',
  join(root, 'web'),
]);
const base = await new Promise((ok, fail) => {
  let out = '';
  server.stdout.on('data', (d) => {
    out += d;
    const m = out.match(/http:\/\/127\.0\.0\.1:(\d+)\//);
    if (m) ok(`http://127.0.0.1:${m[1]}`);
  });
  server.on('exit', (code) => fail(new Error(`lakewatch serve exited with ${code}`)));
});
const browser = await chromium.launch({
  executablePath: '/usr/bin/chromium',
  args: ['--no-sandbox', '--disable-gpu'],
});
const times = [];
for (let k = 0; k < 5; ++k) {
  const p = await browser.newPage({ viewport: { width: 1400, height: 1000 } });
  const start = Date.now();
  await p.goto(`${base}/#/missions`);
  await p.waitForFunction(() => document.querySelectorAll('#missions tbody tr').length === 10);
  times.push(Date.now() - start);
  const count = await p.textContent('#missions-count');
  if (k === 0) console.log(`table: ${count}`);
  await p.close();
}
times.sort((a, b) => a - b);
console.log(`missions table drawn in ${times.join(', ')} ms (median ${times[2]} ms; target 1000 ms)`);
await browser.close();
server.kill('SIGTERM');
