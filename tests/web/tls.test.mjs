// The dashboard over TLS, twice: behind Debian's nginx as a TLS reverse proxy running
// scripts/deploy/nginx-lakewatch.conf as it is (serve --trust-proxy --ws-path /ws, the
// streams on the page's own origin), and with serve's own --tls-cert (HTTPS and WSS on its
// two ports, no proxy). Each time the page signs in, creates and runs a mission and watches it
// stream live over wss://; the certificate is made by openssl here. Run by ctest (make test):
//   LAKEWATCH_BINARY=build/lakewatch node --test tests/web/tls.test.mjs
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync, spawn } from 'node:child_process';
import { mkdtempSync, readFileSync, writeFileSync, rmSync, mkdirSync } from 'node:fs';
import { createServer } from 'node:net';
import { tmpdir } from 'node:os';
import { connect as tlsConnect } from 'node:tls';
import { join } from 'node:path';
import { root, startServer, launchBrowser, watchAMission } from './harness.mjs';

let dir, cert, key, browser;
const pageErrors = [];

before(async () => {
  dir = mkdtempSync(join(tmpdir(), 'lakewatch-tls-'));
  cert = join(dir, 'cert.pem');
  key = join(dir, 'key.pem');
  execFileSync(
    'openssl',
    [
      'req',
      '-x509',
      '-newkey',
      'rsa:2048',
      '-nodes',
      '-days',
      '1',
      '-keyout',
      key,
      '-out',
      cert,
      '-subj',
      '/CN=localhost',
      '-addext',
      'subjectAltName=DNS:localhost,IP:127.0.0.1',
    ],
    { stdio: 'ignore' },
  );
  browser = await launchBrowser();
});

after(async () => {
  await browser?.close();
  if (dir && !process.env.LAKEWATCH_KEEP) rmSync(dir, { recursive: true, force: true });
});

const freePort = () =>
  new Promise((ok) => {
    const s = createServer();
    s.listen(0, '127.0.0.1', () => {
      const { port } = s.address();
      s.close(() => ok(port));
    });
  });

test('behind nginx as a TLS reverse proxy: https and wss on one origin', async () => {
  const server = await startServer(['--print-token', '--trust-proxy', '--ws-path', '/ws']);
  let nginx = null;
  try {
    // the server (and nginx) stop whatever fails, or node would wait on them for ever
    const token = readFileSync(join(server.data, 'token'), 'utf8').trim();
    await server.waitForOutput(/--trust-proxy: X-Forwarded-Proto\/Host are believed/);
    const ws = server.output().match(/WebSocket ws:\/\/127\.0\.0\.1:(\d+)/)[1];
    const http = new URL(server.base).port;
    const port = await freePort();
    const prefix = join(dir, 'nginx');
    mkdirSync(join(prefix, 'logs'), { recursive: true });
    // The deploy file as it is, with this test's ports and certificate.
    const site = readFileSync(join(root, 'scripts/deploy/nginx-lakewatch.conf'), 'utf8')
      .replace('listen 8443 ssl', `listen 127.0.0.1:${port} ssl`)
      .replace('/etc/ssl/lakewatch/cert.pem', cert)
      .replace('/etc/ssl/lakewatch/key.pem', key)
      .replace('proxy_pass http://127.0.0.1:8081/', `proxy_pass http://127.0.0.1:${ws}/`)
      .replace('proxy_pass http://127.0.0.1:8080;', `proxy_pass http://127.0.0.1:${http};`);
    writeFileSync(join(prefix, 'site.conf'), site);
    writeFileSync(
      join(prefix, 'nginx.conf'),
      [
        process.getuid?.() === 0 ? 'user root;' : '',
        'daemon off;',
        'worker_processes 1;',
        `pid ${prefix}/nginx.pid;`,
        `error_log ${prefix}/logs/error.log;`,
        'events {}',
        'http {',
        `  access_log ${prefix}/logs/access.log;`,
        ...['client_body', 'proxy', 'fastcgi', 'uwsgi', 'scgi'].map(
          (t) => `  ${t}_temp_path ${prefix}/${t};`,
        ),
        `  include ${prefix}/site.conf;`,
        '}',
        '',
      ].join('\n'),
    );
    nginx = spawn('/usr/sbin/nginx', ['-p', prefix, '-c', join(prefix, 'nginx.conf')], { stdio: 'ignore' });
    const url = `https://localhost:${port}`;
    for (let k = 0; k < 100; ++k) {
      // until nginx listens
      try {
        execFileSync('curl', ['-sk', '-o', '/dev/null', `${url}/healthz`]);
        break;
      } catch {
        await new Promise((r) => setTimeout(r, 100));
      }
    }
    const sockets = await watchAMission(browser, url, token, pageErrors);
    assert.ok(
      sockets.length > 0 && sockets.every((s) => s.startsWith(`wss://localhost:${port}/ws/`)),
      sockets.join(' '),
    );
    // A foreign origin through the proxy is still refused.
    const status = execFileSync('curl', [
      '-sk',
      '-o',
      '/dev/null',
      '-w',
      '%{http_code}',
      '-X',
      'POST',
      '-H',
      'Origin: https://evil.example',
      '-H',
      `Authorization: Bearer ${token}`,
      `${url}/api/v1/missions`,
    ]).toString();
    assert.equal(status, '403');
    // A request hidden in the body of one nginx passes on (an unknown method's, a GET's) or
    // behind a bare LF never runs: serve refuses the outer one and closes the connection.
    const missions = () =>
      JSON.parse(
        execFileSync('curl', [
          '-sk',
          '-H',
          `Authorization: Bearer ${token}`,
          `${url}/api/v1/missions`,
        ]).toString(),
      ).total;
    const before = missions();
    const host = `Host: localhost:${port}\r\n`;
    const hidden =
      `POST /api/v1/missions HTTP/1.1\r\n${host}Authorization: Bearer ${token}\r\n` +
      'Content-Type: application/json\r\nContent-Length: 2\r\n\r\n{}';
    const smuggled = {
      'an unknown method': `BREW /api/v1/version HTTP/1.1\r\n${host}Connection: close\r\nContent-Length: ${hidden.length}\r\n\r\n${hidden}`,
      "a GET's body": `GET /api/v1/version HTTP/1.1\r\n${host}Connection: close\r\nContent-Length: ${hidden.length}\r\n\r\n${hidden}`,
      'a bare LF': `GET /api/v1/version HTTP/1.1\n${host}Connection: close\r\nContent-Length: ${hidden.length}\r\n\r\n${hidden}`,
    };
    for (const [what, bytes] of Object.entries(smuggled)) {
      const answer = await new Promise((done) => {
        let got = '';
        const socket = tlsConnect(
          { host: '127.0.0.1', port, servername: 'localhost', rejectUnauthorized: false },
          () => socket.write(bytes),
        );
        socket.setTimeout(5000, () => socket.destroy());
        socket.on('data', (d) => (got += d));
        socket.on('close', () => done(got));
        socket.on('error', () => {});
      });
      assert.match(answer, /^HTTP\/1\.1 4\d\d/, `${what}: ${answer.slice(0, 200)}`);
      assert.equal(
        (answer.match(/HTTP\/1\.1 /g) || []).length,
        1,
        `${what}: a second answer: ${answer.slice(0, 600)}`,
      );
    }
    await new Promise((r) => setTimeout(r, 300)); // a hidden request would have run by now
    assert.equal(missions(), before, 'a hidden POST ran');
  } finally {
    nginx?.kill('SIGTERM');
    server.stop();
  }
});

test("with serve's own certificate: https and wss on its two ports, no proxy", async () => {
  const server = await startServer(['--print-token', '--tls-cert', cert, '--tls-key', key]);
  try {
    const token = readFileSync(join(server.data, 'token'), 'utf8').trim();
    assert.match(server.base, /^https:\/\/127\.0\.0\.1:\d+$/);
    const ws = server.output().match(/WebSocket wss:\/\/127\.0\.0\.1:(\d+)/)[1];
    const sockets = await watchAMission(browser, server.base, token, pageErrors);
    assert.ok(
      sockets.length > 0 && sockets.every((s) => s.startsWith(`wss://127.0.0.1:${ws}/`)),
      sockets.join(' '),
    );
  } finally {
    server.stop();
  }
});

test('no uncaught errors and no console errors in any page', () => {
  assert.deepEqual(pageErrors, []);
});
