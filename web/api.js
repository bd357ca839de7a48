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

const authHeaders = () => (session.token ? { Authorization: `Bearer ${session.token}` } : {});

// A GET whose failure is not the user's business (an optional panel): null instead of an error.
export async function quietGet(path) {
  const res = await fetch(`/api/v1${path}`, { headers: authHeaders() }).catch(() => null);
  return res && res.ok ? res.json() : null;
}

// Every API error is shown in words: "409 conflict: mission m-... is finished".
export async function api(method, path, body) {
  let res;
  try {
    const headers = {
      ...authHeaders(),
      ...(body === undefined ? {} : { 'Content-Type': 'application/json' }),
    };
    res = await fetch(`/api/v1${path}`, {
      method,
      headers,
      body: body === undefined ? (method === 'GET' ? undefined : '{}') : JSON.stringify(body),
    });
  } catch (e) {
    showError(`cannot reach the server: ${e.message}`);
    throw e;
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
        ? `${res.status} ${data.error_code}: ${data.message}`
        : `${res.status}: ${text.slice(0, 200)}`;
    showError(message);
    if (res.status === 401) session.onUnauthorized(message);
    throw new Error(message);
  }
  showError('');
  return data;
}

// A click handler for work that may fail. An API error or a refusal is in the alert box
// already; anything else is a fault of the page: said in words, and logged (the browser
// tests fail on it).
export const act = (work) => () => {
  work().catch((e) => {
    if (!document.getElementById('error').hidden) return;
    showError(`the page failed: ${e.message}`);
    console.error(e);
  });
};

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
    ws.onerror = () => showError(`the live stream of ${topic} failed; reload to retry`);
    // A subscriber that fell too far behind is closed with 1013 ("try again later"): it
    // comes back for the steps it has not seen.
    ws.onclose = (e) => {
      if (!ended && e.code === 1013) setTimeout(open, 1000);
    };
  };
  open();
  return () => {
    ended = true;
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
  showError('');
  return null;
}

export async function signOut() {
  await fetch('/api/v1/session', { method: 'DELETE', headers: authHeaders() }).catch(() => {});
  session.token = '';
  sessionStorage.removeItem('lakewatch-token');
}
