// The server's API as the page uses it: JSON requests with the token, errors in words in
// the page's alert box, and WebSocket streams that come back after a slow-consumer close.
// Nothing here draws a view.

// What the server said of itself (GET /version) and the token, when it needs one (kept for
// this browser session only).
export const session = {
  server: { websocket_port: 0 },
  token: sessionStorage.getItem('lakewatch-token') || '',
  onUnauthorized: () => {}, // the sign-in form, set by the page
};

export function showError(message) {
  const box = document.getElementById('error');
  box.textContent = message;
  box.hidden = !message;
}

// The link to the server, watched as QGroundControl watches a vehicle's: a request that
// cannot reach it or a stream that drops shows the banner at once; /healthz is then asked
// every two seconds, and when it answers the banner says so, the streams reopen (from the
// first step they have not seen) and the banner goes.
const reconnects = new Set();
let lostSince = null;
function banner(text, kind) {
  const box = document.getElementById('connection');
  box.textContent = text;
  box.className = kind;
  box.hidden = !text;
}
export function connectionLost() {
  if (lostSince) return;
  lostSince = new Date();
  banner(`Lost the server at ${lostSince.toLocaleTimeString()}: reconnecting…`, 'lost');
  const probe = async () => {
    const res = await fetch('/healthz', { cache: 'no-store' }).catch(() => null);
    if (!res || !res.ok) return setTimeout(probe, 2000);
    lostSince = null;
    banner('Reconnected to the server.', 'back');
    setTimeout(() => {
      if (!lostSince) banner('', '');
    }, 3000);
    for (const again of [...reconnects]) again();
  };
  setTimeout(probe, 2000);
}

// The token's header for a request made with fetch itself (one whose 404 is an answer).
export const authHeaders = () => (session.token ? { Authorization: `Bearer ${session.token}` } : {});

// A GET whose failure is not the user's business (an optional panel): null instead of an error.
export async function quietGet(path) {
  const res = await fetch(`/api/v1${path}`, { headers: authHeaders() }).catch(() => null);
  return res && res.ok ? res.json() : null;
}

// A refusal in the form's own words: the API's key at the start of the server's message
// ("spec.evaluation.episodes: ...") replaced by the label the form shows ("Episodes: ...").
export function inFormTerms(message, fields = {}) {
  for (const [key, label] of Object.entries(fields))
    if (message.startsWith(`${key}:`) || message.startsWith(`${key}[`) || message.startsWith(`${key}.`))
      return `${label}${message.slice(key.length)}`;
  return message;
}

// Every API error is shown in words: "409 conflict: mission m-... is finished", in the
// page's alert box, or next to the form that sent it (options.errorsIn, a fieldError box,
// with options.fields naming the API's keys as the form does).
export async function api(method, path, body, options = {}) {
  const say = (message) => (options.errorsIn ? options.errorsIn.say(message) : showError(message));
  let res;
  try {
    // A Blob (a file the user chose) is sent as it is.
    const raw = body instanceof Blob;
    const headers = {
      ...authHeaders(),
      ...(body === undefined
        ? {}
        : { 'Content-Type': raw ? 'application/octet-stream' : 'application/json' }),
    };
    res = await fetch(`/api/v1${path}`, {
      method,
      headers,
      body: body === undefined ? (method === 'GET' ? undefined : '{}') : raw ? body : JSON.stringify(body),
    });
  } catch (e) {
    say(`cannot reach the server: ${e.message}`);
    connectionLost();
    throw new Refusal(e.message);
  }
  const text = await res.text();
  let data = null;
  try {
    data = text ? JSON.parse(text) : null;
  } catch {
    data = null;
  }
  if (!res.ok) {
    const message =
      data && data.message
        ? inFormTerms(data.message, options.fields)
        : `${res.status}: ${text.slice(0, 200)}`;
    // 401: the sign-in form, which says why only when a token was refused (a first visit
    // is not an error).
    if (res.status === 401)
      session.onUnauthorized(session.token ? `the server refused the token it had: ${message}` : '');
    else say(res.status >= 500 ? `the server failed (${res.status}): ${message}` : message);
    throw new Refusal(message);
  }
  return data;
}

// What the page has said already (an API error, a check before sending): not a fault.
export class Refusal extends Error {}

// A handler for work a user started, that may fail. The message of the last one stays
// until the user acts again (a background request never wipes it); `where`: a fieldError
// box next to the form, else the page's alert box. A refusal is shown already; anything
// else is a fault of the page: said in words, and logged (the browser tests fail on it).
export const act =
  (work, where = null) =>
  (...args) => {
    if (where) where.say('');
    else showError('');
    return Promise.resolve()
      .then(() => work(...args))
      .catch((e) => {
        if (e instanceof Refusal) return;
        (where ? where.say : showError)(`the page failed: ${e.message}`);
        console.error(e);
      });
  };

// A check before sending: said next to the form, and the action ends there.
export function refuse(where, message) {
  if (where) where.say(message);
  else showError(message);
  throw new Refusal(message);
}

// A live stream (missions/ID or jobs/ID); returns the function that closes it.
export function subscribe(topic, onMessage) {
  const server = session.server;
  if (!server.websocket_port) return () => {};
  // Browsers cannot set headers on an upgrade: the token rides as a subprotocol.
  // On the page's own origin when the server names a path for it (a proxy forwards it),
  // else on the WebSocket port; wss under https, as a browser allows no mixed content.
  const secure = location.protocol === 'https:';
  const base = server.websocket_path
    ? `${secure ? 'wss' : 'ws'}://${location.host}${server.websocket_path}`
    : `${secure || server.websocket_tls ? 'wss' : 'ws'}://${location.hostname}:${server.websocket_port}`;
  let ws = null;
  let next = 0; // the first step not yet seen
  let ended = false;
  const open = () => {
    const from = topic.startsWith('missions/') && next > 0 ? `?from=${next}` : '';
    ws = new WebSocket(`${base}/${topic}${from}`, session.token ? [`bearer.${session.token}`] : []);
    ws.onmessage = (e) => {
      const message = JSON.parse(e.data);
      if (message.type === 'step') next = message.t + 1;
      onMessage(message);
    };
    // A subscriber that fell too far behind is closed with 1013 ("try again later"): it
    // comes back for the steps it has not seen; a stream that dropped (the server gone)
    // comes back with the server.
    ws.onclose = (e) => {
      if (ended) return;
      if (e.code === 1013) return setTimeout(open, 1000);
      reconnects.add(reopen);
      connectionLost();
    };
  };
  const reopen = () => {
    reconnects.delete(reopen);
    if (!ended) open();
  };
  open();
  return () => {
    ended = true;
    reconnects.delete(reopen);
    ws.close();
  };
}

// Signing in sets the session cookie (which the page's images and downloads carry); the
// token is kept for the API calls and streams. Answers null, or what the server refused.
export async function signIn(token) {
  const res = await fetch('/api/v1/session', {
    method: 'POST',
    headers: { 'Content-Type': 'application/json' },
    body: JSON.stringify({ token }),
  });
  if (res.status !== 204) {
    const data = await res.json().catch(() => ({}));
    return `${res.status} ${data.error_code || ''}: ${data.message || 'sign-in failed'}`;
  }
  session.token = token;
  sessionStorage.setItem('lakewatch-token', token);
  return null;
}

export async function signOut() {
  await fetch('/api/v1/session', { method: 'DELETE', headers: authHeaders() }).catch(() => {});
  session.token = '';
  sessionStorage.removeItem('lakewatch-token');
}
