// The editors the mission forms share: a fleet's sensor SDs, a field mission's vehicles and
// their starts, the map menu, and the planner menu that never offers ddqn on a map its
// policy would refuse.
import { api } from '../api.js';
import { el } from '../dom.js';

export const PRESETS = {
  'Combination 1': [0.007, 0.02, 0.056, 0.091],
  'Combination 2': [0.213, 0.381, 0.13, 0.197],
  'Combination 3': [0.007, 0.02, 0.213, 0.13],
  'A Coruña': [0.008, 0.03, 0.095, 0.17],
};
export const PLANNERS = ['ddqn', 'lawnmower', 'random', 'pso'];

export function fleetEditor(initial) {
  const box = el('div', { class: 'panel', id: 'fleet' });
  const rows = el('tbody');
  const add = (sd) => {
    const tr = el(
      'tr',
      {},
      el('td', { text: `agent ${rows.children.length}` }),
      el(
        'td',
        {},
        el('input', { class: 'sd', type: 'number', step: '0.001', min: '0.005', max: '0.5', value: sd }),
      ),
      el(
        'td',
        {},
        el('button', {
          type: 'button',
          onclick: () => {
            tr.remove();
          },
          text: 'remove',
        }),
      ),
    );
    rows.append(tr);
  };
  const set = (sds) => {
    rows.replaceChildren();
    sds.forEach(add);
  };
  set(initial);
  const presets = el(
    'div',
    { class: 'controls' },
    'Presets:',
    ...Object.entries(PRESETS).map(([name, sds]) =>
      el('button', { type: 'button', 'data-preset': name, onclick: () => set(sds), text: name }),
    ),
    el('button', { type: 'button', onclick: () => add(0.05), text: '+ agent' }),
  );
  box.append(el('h3', { text: 'Fleet (sensor SD per vehicle)' }), presets, el('table', {}, rows));
  box.values = () => [...rows.querySelectorAll('input')].map((i) => Number(i.value));
  return box;
}

export async function mapOptions() {
  const maps = await api('GET', '/maps');
  return maps.items.map((m) => el('option', { value: m.name, text: m.title || m.name }));
}

// The vehicles of a field mission: name, sensor SD and start cell, one row each; starts
// default to the map's deployment cells, and a click on the planning map places the
// vehicle whose "place" button was pressed (else the next one not placed by a click).
export function fieldFleetEditor() {
  const rows = el('tbody', { id: 'field-vehicles' });
  let armed = null;
  const add = (name, sd, cell) => {
    const tr = el(
      'tr',
      {},
      el('td', {}, el('input', { class: 'name', value: name, size: '8' })),
      el(
        'td',
        {},
        el('input', { class: 'sd', type: 'number', step: '0.001', min: '0.005', max: '0.5', value: sd }),
      ),
      el('td', {}, el('input', { class: 'row', type: 'number', min: '0', value: cell ? cell[0] : '' })),
      el('td', {}, el('input', { class: 'col', type: 'number', min: '0', value: cell ? cell[1] : '' })),
      el(
        'td',
        {},
        el('button', {
          type: 'button',
          class: 'place',
          onclick: () => {
            armed = tr;
          },
          text: 'place on map',
        }),
        el('button', {
          type: 'button',
          onclick: () => {
            tr.remove();
            box.changed();
          },
          text: 'remove',
        }),
      ),
    );
    rows.append(tr);
  };
  const box = el(
    'div',
    { class: 'panel' },
    el('h3', { text: 'Vehicles (name, sensor SD, start cell)' }),
    el(
      'table',
      {},
      el('thead', {}, el('tr', {}, ...['name', 'SD', 'row', 'col', ''].map((h) => el('th', { text: h })))),
      rows,
    ),
    el('button', {
      type: 'button',
      onclick: () => add(`asv-${rows.children.length}`, 0.05, null),
      text: '+ vehicle',
    }),
  );
  box.changed = () => {};
  box.reset = (cells, count = Math.min(4, cells.length)) => {
    rows.replaceChildren();
    for (let i = 0; i < count; ++i) add(`asv-${i}`, PRESETS['Combination 1'][i % 4], cells[i]);
    armed = null;
  };
  // The row a click places: the armed one, else the first not yet placed by a click.
  box.target = () => armed || [...rows.children].find((tr) => !tr.dataset.placed) || null;
  box.place = (tr, cell, centre) => {
    tr.querySelector('.row').value = cell[0];
    tr.querySelector('.col').value = cell[1];
    tr.dataset.placed = '1';
    tr.dataset.lon = centre[0];
    tr.dataset.lat = centre[1];
    armed = null;
    box.changed();
  };
  box.starts = () =>
    [...rows.children]
      .map((tr) => ({
        name: tr.querySelector('.name').value,
        lon: tr.dataset.lon && Number(tr.dataset.lon),
        lat: tr.dataset.lat && Number(tr.dataset.lat),
      }))
      .map((s) => (s.lon === '' || s.lon === undefined ? { name: s.name } : s));
  box.values = () =>
    [...rows.children].map((tr) => ({
      name: tr.querySelector('.name').value,
      sd: Number(tr.querySelector('.sd').value),
      start: { cell: [Number(tr.querySelector('.row').value), Number(tr.querySelector('.col').value)] },
    }));
  return box;
}

// The policy "ddqn" plans with (the default one) and the maps it fits: the planner menu
// never offers ddqn on a map that policy would refuse, and says which policy it is.
export async function defaultPolicy() {
  const policies = await api('GET', '/policies');
  return policies.items.find((p) => p.default) || null;
}
export function fitsMap(policy, mapName) {
  return !!policy && (policy.network?.map_agnostic || (policy.maps || []).includes(mapName));
}
// A network trained through several views of the grid plans through them (its Q values are
// the mean over the views), at that many times the cost of a decision.
function viewsNote(policy) {
  const views = policy.network?.views || 1;
  return views > 1 ? `, through ${views} views of the grid` : '';
}
export function plannerMenu(id, mapSelect, policy) {
  const menu = el('select', { id }, ...PLANNERS.map((p) => el('option', { value: p, text: p })));
  const note = el('span', { class: 'muted', id: `${id}-policy` });
  const update = () => {
    const ddqn = menu.querySelector('option[value="ddqn"]');
    const fits = fitsMap(policy, mapSelect.value);
    ddqn.disabled = !fits;
    ddqn.textContent = fits ? 'ddqn' : 'ddqn (no policy for this map)';
    if (!fits && menu.value === 'ddqn') menu.value = 'random';
    note.textContent = !policy
      ? 'no trained policy: ddqn is off'
      : menu.value !== 'ddqn'
        ? ''
        : `ddqn plans with ${policy.name} (${policy.network?.map_agnostic ? 'any map' : `maps: ${(policy.maps || []).join(', ')}`}${viewsNote(policy)})`;
  };
  mapSelect.addEventListener('change', update);
  menu.addEventListener('change', update);
  menu.note = note;
  menu.update = update;
  return menu;
}
