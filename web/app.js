// The Lakewatch dashboard: missions (create, inspect step by step, compare planners),
// training jobs and evaluation jobs, all through the server's REST API and WebSocket
// streams. Plain ES modules, no framework: api.js talks to the server, router.js reads the
// URL's hash (which holds the view and its state, so every view can be linked to), and
// views/ holds one module per view.
import { api, session, showError, signOut, Refusal } from './api.js';
import { render } from './router.js';
import { missionsView } from './views/missions.js';
import { missionView } from './views/mission.js';
import { compareView } from './views/compare.js';
import { trainingView } from './views/training.js';
import { evaluationsView } from './views/evaluations.js';
import { jobView } from './views/job.js';
import { signInView } from './views/signin.js';
import { policiesView, policyView } from './views/policies.js';

const ROUTES = [
  [(p) => p[0] === 'missions' && p[1], (box, p, params) => missionView(box, p[1], params)],
  [(p) => !p.length || p[0] === 'missions', (box, p, params) => missionsView(box, params)],
  [(p) => p[0] === 'compare', (box, p, params) => compareView(box, params)],
  [(p) => p[0] === 'training', (box) => trainingView(box)],
  [(p) => p[0] === 'evaluations', (box) => evaluationsView(box)],
  [(p) => p[0] === 'jobs' && p[1], (box, p) => jobView(box, p[1])],
  // A sweep point's policy is "<job id>/point-K": the rest of the path.
  [(p) => p[0] === 'policies' && p[1], (box, p) => policyView(box, p.slice(1).join('/'))],
  [(p) => p[0] === 'policies', (box) => policiesView(box)],
];

// The menu entry of a view: a job belongs to Training (its own view may say otherwise).
function markNav() {
  const name = location.hash.replace(/^#\/?/, '').split(/[/?]/)[0] || 'missions';
  for (const a of document.querySelectorAll('nav a'))
    a.classList.toggle('active', a.dataset.view === (name === 'jobs' ? 'training' : name));
}

async function show() {
  markNav();
  showError(''); // a new view: the last one's message is not about it
  try {
    await render(ROUTES, (hash) => showError(`no such page: ${hash}`));
  } catch (e) {
    if (e instanceof Refusal) return; // said already (or the sign-in form is up)
    showError(`the page failed: ${e.message}`);
    console.error(e);
  }
}

function start() {
  api('GET', '/version')
    .then((v) => {
      session.server = v;
      document.getElementById('server-version').textContent = `lakewatch ${v.version}`;
      document.getElementById('sign-out').hidden = !v.token_required;
      show();
    })
    .catch(() => {});
}

// The skip link moves the keyboard past the header to the view (its href would change
// the route, which lives in the hash).
document.getElementById('skip-link').addEventListener('click', (e) => {
  e.preventDefault();
  document.getElementById('view').focus();
});

session.onUnauthorized = (why) => signInView(why, start);
window.addEventListener('hashchange', () => {
  if (!document.getElementById('signin')) show();
});
document.getElementById('sign-out').addEventListener('click', async () => {
  await signOut();
  document.getElementById('sign-out').hidden = true;
  start();
});
start();
