// Building the page's elements by hand (no framework), and the number format of its tables.

// el('a', {href, text, onclick}, ...children): attributes, listeners ("on..."), text.
export const el = (tag, attrs = {}, ...children) => {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k.startsWith('on')) e.addEventListener(k.slice(2), v);
    else if (k === 'text') e.textContent = v;
    else if (v !== false && v !== undefined) e.setAttribute(k, v === true ? '' : v);
  }
  for (const c of children) if (c !== null && c !== undefined) e.append(c);
  return e;
};

// Children to append, without the ones left out (replaceChildren would write "null").
export const present = (...children) => children.filter((c) => c !== null && c !== undefined);

// A table's head row.
export const head = (...names) => el('thead', {}, el('tr', {}, ...names.map((h) => el('th', { text: h }))));

export const fmt = (v, d = 4) => (v === undefined || v === null ? '–' : Number(v).toFixed(d));

// The page's one view element.
export const viewBox = () => document.getElementById('view');

// The place a form's errors appear, next to the field or button they are about: say(text)
// shows it (role=alert reads it out), say('') hides it.
export function fieldError(id) {
  const box = el('p', { id, class: 'field-error', role: 'alert', hidden: true });
  box.say = (message) => {
    box.textContent = message;
    box.hidden = !message;
  };
  return box;
}
