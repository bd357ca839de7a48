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

// Work a view must stop when the user leaves it. box: the view's own box (null: the
// current view's); a view that was left while it was still loading stops it at once.
export const onLeave = (box, ...stops) => {
  if (box && !box.isConnected) for (const stop of stops) stop();
  else leaving.push(...stops);
};

export function leaveView() {
  for (const stop of leaving) stop();
  leaving = [];
}

// routes: [[test(parts), show(box, parts, params)], ...], the first that matches is shown.
// Each view draws into a box of its own, put in the page at once: a view still loading
// when the user moves on draws into its box, which is no longer in the page.
export async function render(routes, notFound) {
  leaveView();
  const { parts, params } = route();
  const box = document.createElement('div');
  document.getElementById('view').replaceChildren(box);
  const found = routes.find(([matches]) => matches(parts));
  if (!found) return notFound(location.hash);
  return found[1](box, parts, params);
}
