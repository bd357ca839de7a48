// A runs table (missions, jobs) as people use one every day: newest first, a page at a time
// from the server (its cursor), a click on a header sorts by that column (again: the other
// way), filters and a text search, the count of what passes, and per row its labels (name,
// tags, notes) to edit, archive and delete. Nothing is sorted or filtered here: the server
// does it, so the table stays fast however many runs there are.
import { api, act, refuse } from '../api.js';
import { el, fieldError } from '../dom.js';

// spec: {id, resource: 'missions' | 'jobs', noun: 'mission', columns: [{label, sort?, cell(row)}],
//        filters: [{name, label, options: [[value, text], ...]}], fixed: {type: 'train'},
//        pageSize, pick?(row) -> a cell of its own first (a checkbox)}
export function runsTable(spec) {
  const size = spec.pageSize || 10;
  const state = { sort: '', dir: 'asc', q: '', filters: {}, archived: 'hidden' };
  const body = el('tbody');
  const count = el('span', { class: 'muted', id: `${spec.id}-count`, 'aria-live': 'polite' });
  const more = el('button', {
    type: 'button',
    id: `${spec.id}-older`,
    text: `Older ${spec.noun}s`,
    hidden: true,
  });
  const none = el('p', { class: 'muted', id: `${spec.id}-none`, hidden: true });
  const problem = fieldError(`${spec.id}-error`);
  let token = '';
  const columns = [...spec.columns, { label: '', cell: (row) => actions(row) }];
  const headers = columns.map((c) => {
    const th = el('th', { scope: 'col' });
    if (!c.sort) {
      th.textContent = c.label;
      return th;
    }
    th.classList.add('sortable');
    th.append(
      el('button', {
        type: 'button',
        class: 'sort',
        text: c.label,
        title: `sort by ${c.label}`,
        onclick: act(async () => {
          state.dir = state.sort === c.sort && state.dir === 'asc' ? 'desc' : 'asc';
          state.sort = c.sort;
          await reload();
        }, problem),
      }),
    );
    return th;
  });
  const markSort = () =>
    columns.forEach((c, i) => {
      if (c.sort)
        headers[i].setAttribute(
          'aria-sort',
          state.sort !== c.sort ? 'none' : state.dir === 'asc' ? 'ascending' : 'descending',
        );
    });

  const query = () => {
    const p = new URLSearchParams({ limit: String(size), ...(spec.fixed || {}) });
    if (state.sort) {
      p.set('sort', state.sort);
      p.set('dir', state.dir);
    } else p.set('order', 'newest');
    if (state.q) p.set('q', state.q);
    for (const [k, v] of Object.entries(state.filters)) if (v) p.set(k, v);
    if (state.archived !== 'hidden') p.set('archived', state.archived);
    if (token) p.set('page_token', token);
    return p.toString();
  };
  const page = async () => {
    const answer = await api('GET', `/${spec.resource}?${query()}`, undefined, { errorsIn: problem });
    for (const row of answer.items) body.append(rowOf(row));
    token = answer.next_page_token || '';
    more.hidden = !token;
    const shown = body.children.length;
    count.textContent = `${shown} of ${answer.total} ${spec.noun}${answer.total === 1 ? '' : 's'}`;
    const filtered = state.q || Object.values(state.filters).some(Boolean) || state.archived !== 'hidden';
    none.textContent = filtered
      ? `No ${spec.noun} matches: change the search or the filters.`
      : spec.empty || `No ${spec.noun}s yet.`;
    none.hidden = shown > 0;
  };
  const reload = async () => {
    token = '';
    body.replaceChildren();
    markSort();
    await page();
  };
  more.addEventListener('click', act(page, problem));

  // A row's labels and what can be done with it.
  function rowOf(row) {
    const tr = el('tr', { [`data-${spec.noun}`]: row.id });
    if (row.archived) tr.classList.add('archived');
    if (spec.pick) tr.append(el('td', {}, spec.pick(row)));
    for (const c of columns) tr.append(el('td', {}, c.cell(row)));
    return tr;
  }
  function actions(row) {
    const path = `/${spec.resource}/${row.id}`;
    const edit = el('button', {
      type: 'button',
      class: 'edit-labels',
      text: 'labels',
      'aria-label': `edit the labels of ${row.id}`,
    });
    const archive = el('button', {
      type: 'button',
      class: 'archive',
      text: row.archived ? 'unarchive' : 'archive',
      'aria-label': `${row.archived ? 'unarchive' : 'archive'} ${row.id}`,
    });
    const remove = el('button', {
      type: 'button',
      class: 'delete',
      text: 'delete',
      'aria-label': `delete ${row.id}`,
    });
    edit.addEventListener(
      'click',
      act(async () => {
        const tr = edit.closest('tr');
        if (tr.nextSibling?.classList?.contains('labels-row')) return tr.nextSibling.remove();
        tr.after(labelsEditor(row, path, tr));
      }, problem),
    );
    archive.addEventListener(
      'click',
      act(async () => {
        await api('PATCH', path, { archived: !row.archived }, { errorsIn: problem });
        await reload();
      }, problem),
    );
    remove.addEventListener(
      'click',
      act(async () => {
        if (!window.confirm(`Delete ${spec.noun} ${row.name || row.id}? ${spec.deleteNote || ''}`)) return;
        await api('DELETE', path, undefined, { errorsIn: problem });
        await reload();
      }, problem),
    );
    return el('span', { class: 'row-actions' }, edit, archive, remove);
  }
  function labelsEditor(row, path, tr) {
    const name = el('input', {
      class: 'label-name',
      value: row.name || '',
      maxlength: '80',
      'aria-label': 'name',
    });
    const tags = el('input', {
      class: 'label-tags',
      value: (row.tags || []).join(' '),
      'aria-label': 'tags, separated by spaces',
    });
    const notes = el('textarea', { class: 'label-notes', 'aria-label': 'notes', rows: '2' });
    notes.value = row.notes || '';
    const said = fieldError(`${row.id}-labels-error`);
    const save = el('button', {
      type: 'button',
      class: 'save-labels',
      text: 'Save',
      onclick: act(async () => {
        const list = tags.value.split(/[\s,]+/).filter(Boolean);
        const bad = list.find((t) => !/^[A-Za-z0-9_.:-]{1,32}$/.test(t));
        if (bad) refuse(said, `Tags: "${bad}" is not a tag (1 to 32 of letters, digits, - _ . :)`);
        await api(
          'PATCH',
          path,
          { name: name.value.trim(), tags: list, notes: notes.value },
          { errorsIn: said, fields: { name: 'Name', tags: 'Tags', notes: 'Notes' } },
        );
        await reload();
      }, said),
    });
    return el(
      'tr',
      { class: 'labels-row' },
      el(
        'td',
        { colspan: String(tr.children.length) },
        el(
          'div',
          { class: 'controls' },
          el('label', {}, 'Name ', name),
          el('label', {}, 'Tags ', tags),
          el('label', {}, 'Notes ', notes),
          save,
        ),
        said,
      ),
    );
  }

  // The toolbar: search, filters, archived; each change asks the server again.
  const search = el('input', {
    type: 'search',
    id: `${spec.id}-search`,
    placeholder: `Search ${spec.noun}s`,
    'aria-label': `search ${spec.noun}s by id, name, tag, notes`,
  });
  let typing = null;
  search.addEventListener('input', () => {
    clearTimeout(typing);
    typing = setTimeout(
      act(async () => {
        state.q = search.value.trim();
        await reload();
      }, problem),
      250,
    );
  });
  const filterMenus = (spec.filters || []).map((f) => {
    const menu = el(
      'select',
      { id: `${spec.id}-filter-${f.name}`, 'aria-label': f.label },
      el('option', { value: '', text: `any ${f.label}` }),
      ...f.options.map(([value, text]) => el('option', { value, text })),
    );
    menu.addEventListener(
      'change',
      act(async () => {
        state.filters[f.name] = menu.value;
        await reload();
      }, problem),
    );
    return menu;
  });
  const archived = el(
    'select',
    { id: `${spec.id}-archived`, 'aria-label': 'archived' },
    el('option', { value: 'hidden', text: 'not archived' }),
    el('option', { value: 'only', text: 'archived only' }),
    el('option', { value: 'all', text: 'archived too' }),
  );
  archived.addEventListener(
    'change',
    act(async () => {
      state.archived = archived.value;
      await reload();
    }, problem),
  );
  const table = el(
    'table',
    { id: spec.id, class: 'runs' },
    el(
      'thead',
      {},
      el('tr', {}, ...(spec.pick ? [el('th', { text: spec.pickLabel || '' })] : []), ...headers),
    ),
    body,
  );
  const box = el(
    'div',
    { class: 'runs-table' },
    el('div', { class: 'controls runs-toolbar' }, search, ...filterMenus, archived, count),
    problem,
    el('div', { class: 'table-scroll' }, table),
    none,
    more,
  );
  box.ready = reload();
  box.reload = reload;
  return box;
}

// "3 min", "42 s", "1 h 5 min": a run's duration as people read it.
export function durationText(seconds) {
  if (seconds === null || seconds === undefined) return '–';
  if (seconds < 60) return `${Math.round(seconds)} s`;
  if (seconds < 3600) return `${Math.round(seconds / 60)} min`;
  return `${Math.floor(seconds / 3600)} h ${Math.round((seconds % 3600) / 60)} min`;
}

// A creation time: today's as its time, older ones as their day.
export function createdText(epochSeconds) {
  const d = new Date(epochSeconds * 1000);
  return d.toDateString() === new Date().toDateString()
    ? d.toLocaleTimeString([], { hour: '2-digit', minute: '2-digit' })
    : d.toISOString().slice(0, 10);
}
