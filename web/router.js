// The URL's hash holds the view and its state (#/missions/ID?step=12&layers=mean), so every
// view can be linked to; leaving a view stops what it started (streams, timers, maps).

let leaving = [];

export function route() {
  const [path, query = ''] = location.hash.replace(/^#/, '').split('?');
  return { parts: path.split('/').filter(Boolean), params: new URLSearchParams(query) };
}

// Changes the URL without reloading the view (the slider's step, the layers).
export function setParams(params) {
  const { parts } = route();
  history.replaceState(null, '', `#/${parts.join('/')}?${params.toString()}`);
}

// Work the current view must stop when the user leaves it.
export const onLeave = (...stops) => { leaving.push(...stops); };

export function leaveView() {
  for (const stop of leaving) stop();
  leaving = [];
}

// routes: [[test(parts), show(parts, params)], ...], the first that matches is shown.
export async function render(routes, notFound) {
  leaveView();
  const { parts, params } = route();
  const found = routes.find(([matches]) => matches(parts));
  if (!found) return notFound(location.hash);
  return found[1](parts, params);
}
