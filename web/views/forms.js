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
        el('input', {
          class: 'sd',
          type: 'number',
          step: '0.001',
          min: '0.005',
          max: '0.5',
          value: sd,
          'aria-label': `agent ${rows.children.length}'s sensor SD`,
        }),
      ),
      el(
        'td',
        {},
        el('button', {
          type: 'button',
          'aria-label': `remove agent ${rows.children.length}`,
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
      el('td', {}, el('input', { class: 'name', value: name, size: '8', 'aria-label': 'vehicle name' })),
      el(
        'td',
        {},
        el('input', {
          class: 'sd',
          type: 'number',
          step: '0.001',
          min: '0.005',
          max: '0.5',
          value: sd,
          'aria-label': `${name}'s sensor SD`,
        }),
      ),
      el(
        'td',
        {},
        el('input', {
          class: 'row',
          type: 'number',
          min: '0',
          value: cell ? cell[0] : '',
          'aria-label': `${name}'s start row`,
        }),
      ),
      el(
        'td',
        {},
        el('input', {
          class: 'col',
          type: 'number',
          min: '0',
          value: cell ? cell[1] : '',
          'aria-label': `${name}'s start column`,
        }),
      ),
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
  // A vehicle whose row or column is empty has no start (never "cell (0, 0)").
  box.values = () =>
    [...rows.children].map((tr) => {
      const [row, col] = ['.row', '.col'].map((c) => tr.querySelector(c).value.trim());
      return {
        name: tr.querySelector('.name').value.trim(),
        sd: Number(tr.querySelector('.sd').value),
        start: /^\d+$/.test(row) && /^\d+$/.test(col) ? { cell: [Number(row), Number(col)] } : null,
      };
    });
  return box;
}

// Every trained network the server has (GET /policies: bundled, from training jobs, from
// sweep points), the default first; the forms offer each one by name where it fits the map.
export async function loadPolicies() {
  const items = (await api('GET', '/policies')).items;
  return [...items.filter((p) => p.default), ...items.filter((p) => !p.default)];
}
// mapName: a built-in map's name, or null for an uploaded lake (only a map-agnostic
// network plans there).
export function fitsMap(policy, mapName) {
  if (!policy) return false;
  if (policy.network?.map_agnostic) return true;
  return mapName !== null && (policy.maps || []).includes(mapName);
}
// A network trained through several views of the grid plans through them (its Q values are
// the mean over the views), at that many times the cost of a decision.
function viewsNote(policy) {
  const views = policy.network?.views || 1;
  return views > 1 ? `, through ${views} views of the grid` : '';
}
// "ddqn-any-lake (bundled, any map)", "my run — j-… (training job, ypacarai)".
export function policyLabel(p) {
  const where = p.network?.map_agnostic ? 'any map' : (p.maps || []).join(', ') || 'no built-in map';
  const source = { bundled: 'bundled', job: 'training job', sweep: 'sweep point' }[p.source] || p.source;
  const title = p.title && p.title !== p.name ? `${p.title} — ${p.name}` : p.name;
  return `${title} (${source}${p.default ? ', default' : ''}, ${where}${viewsNote(p)})`;
}
// The planner menu and, for ddqn, the menu of the networks that fit the chosen map, by
// name; ddqn is off where none fits. mapName(): the map the form plans on (null: uploaded).
// menu.choice(): the planner and policy keys of a request.
export function plannerMenu(id, mapName, policies, initialPolicy = '') {
  const menu = el('select', { id }, ...PLANNERS.map((p) => el('option', { value: p, text: p })));
  const policy = el('select', { id: `${id}-policy-name`, 'aria-label': 'Policy' });
  const policyBox = el('label', { class: 'policy-pick' }, 'Policy ', policy);
  const note = el('span', { class: 'muted', id: `${id}-policy` });
  let wanted = initialPolicy;
  const update = () => {
    const fitting = policies.filter((p) => fitsMap(p, mapName()));
    const ddqn = menu.querySelector('option[value="ddqn"]');
    ddqn.disabled = !fitting.length;
    ddqn.textContent = fitting.length ? 'ddqn' : 'ddqn (no policy for this map)';
    if (!fitting.length && menu.value === 'ddqn') menu.value = 'random';
    const keep = policy.value || wanted;
    policy.replaceChildren(...fitting.map((p) => el('option', { value: p.name, text: policyLabel(p) })));
    if (fitting.some((p) => p.name === keep)) policy.value = keep;
    policyBox.hidden = menu.value !== 'ddqn';
    note.textContent = !policies.length ? 'no trained policy: ddqn is off' : '';
  };
  policy.addEventListener('change', () => {
    wanted = policy.value;
  });
  menu.addEventListener('change', update);
  menu.note = el('span', { class: 'planner-extra' }, policyBox, note);
  menu.update = update;
  menu.choice = () =>
    menu.value === 'ddqn' ? { planner: 'ddqn', policy: policy.value } : { planner: menu.value };
  menu.pickPolicy = (name) => {
    wanted = name;
    menu.value = 'ddqn';
    policy.value = name;
    update();
  };
  return menu;
}

// The networks compared beside the heuristics (compare, evaluation forms): a checkbox per
// policy that fits the map, the default one checked.
export function policyChecks(id, mapName, policies) {
  const box = el('div', { class: 'controls', id });
  const checked = new Set(policies.filter((p) => p.default).map((p) => p.name));
  box.update = () => {
    for (const i of box.querySelectorAll('input'))
      (i.checked ? checked.add : checked.delete).call(checked, i.value);
    const fitting = policies.filter((p) => fitsMap(p, mapName()));
    box.replaceChildren(
      'Policies (ddqn):',
      ...fitting.map((p) =>
        el(
          'label',
          {},
          el('input', { type: 'checkbox', value: p.name, checked: checked.has(p.name) }),
          ` ${policyLabel(p)}`,
        ),
      ),
      fitting.length ? '' : el('span', { class: 'muted', text: ' none fits this map' }),
    );
  };
  box.values = () => [...box.querySelectorAll('input')].filter((i) => i.checked).map((i) => i.value);
  box.update();
  return box;
}
