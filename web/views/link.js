// A field mission's MAVLink link (docs/field-link.md): connect its boats, watch each one's
// link, mode, battery and uploads, and command them. Read again every second while shown.
import { api, act, refuse, authHeaders } from '../api.js';
import { el, head, fieldError } from '../dom.js';

const ENDPOINT = /^udp(in)?:[^:\s]+:\d{1,5}$/;
const SENSOR = /^[\x21-\x7e]{1,10}$/;

const ageText = (s) =>
  s === null || s === undefined ? '–' : s < 10 ? `${s.toFixed(1)} s` : `${Math.round(s)} s`;

// What an upload or the fence is doing, in words: its state, and why it failed when it did.
const uploadText = (u) =>
  u.state === 'failed' ? `failed: ${u.failure}` : u.state === 'none' ? '–' : u.state;

// The link panel of mission `id`; vehicles() names the mission's vehicles, in its order;
// hasLinkNow says whether it has a link, unopenedNow the link a restart could not open again
// ({reason, settings}), if any. onView(view or null) is told each state read, for the map.
// Returns {element, know(hasLink, unopened): told again by each read of the mission, stop}.
export function linkPanel(id, vehicles, hasLinkNow, unopenedNow, onView) {
  const problem = fieldError('link-error');
  // A kept link the server could not open when it started: why, its settings in the form.
  const unopenedText = el('span');
  const forget = el('button', {
    id: 'link-forget',
    type: 'button',
    text: 'Forget this link',
    title: 'the server stops trying to open it when it starts',
  });
  const unopenedBox = el(
    'div',
    { id: 'link-unopened', class: 'field-error', role: 'alert', hidden: true },
    unopenedText,
    ' ',
    forget,
  );
  // Not a live region: it changes every second.
  const summary = el('p', { id: 'link-summary', class: 'muted' });
  const rows = el('tbody');
  const table = el(
    'table',
    { id: 'link-table', tabindex: '0', 'aria-label': 'each boat on the MAVLink link' },
    head(
      'boat',
      'link',
      'heartbeat',
      'mode',
      'battery',
      'waypoint',
      'route on the boat',
      'upload',
      'fence',
      'readings',
      '',
    ),
    rows,
  );
  // The form that starts the link: an endpoint and a sensor name per vehicle (the mission's
  // vehicles now: one may have joined since), and the rules. What was typed stays.
  const typed = new Map();
  const formRows = el('tbody');
  const drawForm = () => {
    const names = vehicles();
    if (formRows.dataset.names === names.join(',')) return;
    formRows.dataset.names = names.join(',');
    formRows.replaceChildren(
      ...names.map((name, i) => {
        if (!typed.has(name))
          typed.set(name, {
            endpoint: el('input', {
              id: `link-endpoint-${i}`,
              size: '22',
              autocomplete: 'off',
              placeholder: `udp:127.0.0.1:${14550 + i}`,
              'aria-label': `${name}: endpoint`,
            }),
            sensor: el('input', {
              id: `link-sensor-${i}`,
              size: '6',
              value: 'CONC',
              'aria-label': `${name}: sensor name`,
            }),
          });
        const t = typed.get(name);
        return el('tr', {}, el('td', { text: name }), el('td', {}, t.endpoint), el('td', {}, t.sensor));
      }),
    );
  };
  const horizon = el('input', {
    id: 'link-horizon',
    type: 'number',
    min: '1',
    max: '100',
    step: '1',
    value: '6',
    size: '4',
  });
  const replan = el('input', {
    id: 'link-replan',
    type: 'number',
    min: '0.1',
    step: 'any',
    value: '1',
    size: '4',
  });
  const onLoss = el(
    'select',
    { id: 'link-on-loss' },
    el('option', { value: 'hold', text: 'hold (HOLD mode)' }),
    el('option', { value: 'return', text: 'return (RTL mode)' }),
    el('option', { value: 'keep', text: 'keep its mission' }),
  );
  // The link's timing, for radios slower than a loopback or a Wi-Fi bridge.
  const lostAfter = el('input', {
    id: 'link-lost-after',
    type: 'number',
    min: '0.5',
    step: 'any',
    value: '2',
    size: '4',
  });
  const answerTimeout = el('input', {
    id: 'link-timeout',
    type: 'number',
    min: '0.05',
    step: 'any',
    value: '0.4',
    size: '4',
  });
  const retries = el('input', {
    id: 'link-retries',
    type: 'number',
    min: '0',
    max: '100',
    step: '1',
    value: '8',
    size: '4',
  });
  const connect = el('button', { id: 'link-connect', type: 'button', text: 'Connect the boats' });
  const form = el(
    'div',
    { id: 'link-form' },
    el('p', {
      class: 'muted',
      text: 'Each boat by its MAVLink endpoint: udp:HOST:PORT (Lakewatch sends first) or udpin:HOST:PORT (it listens), and the NAMED_VALUE_FLOAT name its sensor sends. Leave a boat blank to leave it off the link. Lakewatch never arms a boat; it changes modes only on the loss policy or your command.',
    }),
    el('table', { id: 'link-form-table' }, head('vehicle', 'endpoint', 'sensor'), formRows),
    el(
      'div',
      { class: 'controls' },
      el('label', {}, 'Moves per route ', horizon),
      el('label', {}, 'Replan at most every (s) ', replan),
      el('label', {}, 'On link loss ', onLoss),
    ),
    el(
      'details',
      { id: 'link-timing' },
      el('summary', { text: 'Link timing (slow radios)' }),
      el(
        'div',
        { class: 'controls' },
        el('label', {}, 'Lost after no heartbeat for (s) ', lostAfter),
        el('label', {}, 'Wait for each answer (s) ', answerTimeout),
        el('label', {}, 'Tries before an upload fails ', retries),
      ),
    ),
    el('div', { class: 'controls' }, connect),
  );
  const disconnect = el('button', { id: 'link-disconnect', type: 'button', text: 'Disconnect' });
  const live = el(
    'div',
    { id: 'link-live', hidden: true },
    summary,
    table,
    el('div', { class: 'controls' }, disconnect),
  );
  const element = el(
    'div',
    { class: 'panel', id: 'link-panel' },
    el('h3', { text: 'Boats over MAVLink' }),
    unopenedBox,
    form,
    live,
    problem,
  );

  let timer = null;
  let stopped = false;
  // The form filled once with the unopened link's settings (what is typed after stays).
  let offered = null;
  const offer = (unopened) => {
    unopenedBox.hidden = !unopened;
    if (!unopened || offered === unopened.reason) return;
    offered = unopened.reason;
    unopenedText.textContent = `The boats' link was not opened again when the server started: ${unopened.reason}. Its settings are in the form below: connect the boats again, or forget it.`;
    const s = unopened.settings;
    if (!s) return;
    drawForm();
    for (const v of s.vehicles) {
      const t = typed.get(v.name);
      if (!t) continue;
      t.endpoint.value = v.endpoint;
      t.sensor.value = v.sensor;
    }
    horizon.value = String(s.horizon);
    replan.value = String(s.replan_s);
    onLoss.value = s.on_link_loss;
    lostAfter.value = String(s.lost_after_s);
    answerTimeout.value = String(s.timeout_s);
    retries.value = String(s.retries);
  };
  const show = (view) => {
    onView(view);
    form.hidden = !!view;
    live.hidden = !view;
    if (view) unopenedBox.hidden = true;
    if (!view) return drawForm();
    const l = view.latency_ms;
    summary.textContent =
      `${view.running ? 'Running' : 'Stopped'}${view.failure ? ` (${view.failure})` : ''} — ${view.plans} plans, ` +
      `${view.readings_posted} readings in${view.readings_refused ? `, ${view.readings_refused} refused (${view.last_refusal})` : ''}; ` +
      `reading to verified route${l.samples ? ` ${Math.round(l.p50)} ms median, ${Math.round(l.p95)} ms at the 95th percentile` : ': none yet'}; ` +
      `on link loss: ${view.settings.on_link_loss}.`;
    // Rows are kept and their cells rewritten, so that a focused button keeps its focus.
    const wanted = view.vehicles.map((v) => boatRow(v.name).update(v));
    if (wanted.length !== rows.children.length || wanted.some((tr, i) => rows.children[i] !== tr))
      rows.replaceChildren(...wanted);
  };
  const boatRows = new Map();
  const boatRow = (name) => {
    if (boatRows.has(name)) return boatRows.get(name);
    const cell = (cls) => el('td', cls ? { class: cls } : {});
    const cells = {
      name: el('td', { text: name }),
      state: cell('link-state'),
      heartbeat: cell(),
      mode: cell(),
      battery: cell(),
      waypoint: cell(),
      route: cell(),
      upload: cell('link-upload'),
      fence: cell(),
      readings: cell(),
    };
    const command = (what, label, title) =>
      el('button', {
        type: 'button',
        class: `link-${what}`,
        text: label,
        title,
        'aria-label': `${label}: ${name}`,
        onclick: act(async () => {
          show(
            await api(
              'POST',
              `/missions/${id}/link/vehicles/${encodeURIComponent(name)}/${what}`,
              undefined,
              { errorsIn: problem },
            ),
          );
        }, problem),
      });
    const buttons = [
      command('upload', 'Upload now', 'send its route again, now'),
      command('hold', 'Hold', 'HOLD mode: it stops where it is'),
      command('resume', 'Resume', 'AUTO mode: it follows its route'),
    ];
    const tlog = el('a', {
      href: `/api/v1/missions/${id}/link/vehicles/${encodeURIComponent(name)}/tlog`,
      download: `${id}-${name}.tlog`,
      text: '.tlog',
      title: 'every MAVLink packet to and from it (QGroundControl and MAVProxy read it)',
    });
    const tr = el(
      'tr',
      { 'data-vehicle': name },
      ...Object.values(cells),
      el('td', { class: 'link-commands' }, ...buttons, tlog),
    );
    tr.update = (v) => {
      tr.className = `link-${v.state}`;
      cells.name.title = `${v.endpoint}, sensor ${v.sensor}`;
      cells.state.textContent = v.state;
      cells.heartbeat.textContent = ageText(v.heartbeat_age_s);
      cells.mode.textContent = v.mode ? `${v.mode}${v.armed ? ', armed' : ''}` : '–';
      cells.mode.title = v.last_command ? `last sent: ${v.last_command}` : '';
      cells.battery.textContent = v.battery_percent === null ? '–' : `${v.battery_percent} %`;
      cells.waypoint.textContent =
        v.current_item === null
          ? '–'
          : `${v.current_item}${v.uploaded.length ? ` of ${v.uploaded.length}` : ''}`;
      cells.route.textContent = v.uploaded.length ? `${v.uploaded.length} waypoints` : '–';
      cells.route.title = v.uploading.length ? `sending ${v.uploading.length} waypoints` : '';
      cells.upload.textContent = uploadText(v.upload);
      cells.upload.title = `${v.uploads_verified} verified, ${v.uploads_failed} failed${v.upload.last_failure ? `; last failure: ${v.upload.last_failure}` : ''}`;
      cells.fence.textContent = uploadText(v.fence);
      cells.readings.textContent = String(v.readings);
      for (const b of buttons) {
        b.disabled = v.state !== 'connected';
        b.title = b.disabled ? `${name} is not connected` : b.dataset.title || b.title;
      }
      return tr;
    };
    for (const b of buttons) b.dataset.title = b.title;
    boatRows.set(name, tr);
    return tr;
  };
  // Read each second while there is a link; GET .../link answers 404 once it is gone (the form
  // is shown again). No link, no reading: the mission's state says when there is one.
  const read = async () => {
    clearTimeout(timer);
    timer = null;
    const res = await fetch(`/api/v1/missions/${id}/link`, {
      headers: authHeaders(),
    }).catch(() => null);
    if (stopped) return;
    if (res && res.status === 404) return show(null);
    if (res && res.ok) show(await res.json());
    timer = setTimeout(read, 1000);
  };
  const follow = () => {
    if (timer === null && !stopped) timer = setTimeout(read, 0);
  };
  connect.addEventListener(
    'click',
    act(async () => {
      const chosen = [];
      vehicles().forEach((name) => {
        const endpoint = typed.get(name).endpoint.value.trim();
        const sensor = typed.get(name).sensor.value.trim();
        if (!endpoint) return;
        if (!ENDPOINT.test(endpoint))
          refuse(problem, `${name}: endpoint "${endpoint}": expected udp:HOST:PORT or udpin:HOST:PORT`);
        if (!SENSOR.test(sensor)) refuse(problem, `${name}: sensor name: 1 to 10 characters, no spaces`);
        chosen.push({ name, endpoint, sensor });
      });
      if (chosen.length === 0) refuse(problem, 'Give at least one boat an endpoint');
      const h = Number(horizon.value);
      if (!Number.isInteger(h) || h < 1 || h > 100)
        refuse(problem, 'Moves per route: a whole number from 1 to 100');
      const every = Number(replan.value);
      if (!(every > 0)) refuse(problem, 'Replan at most every: a positive number of seconds');
      const timing = {};
      for (const [key, input, label] of [
        ['lost_after_s', lostAfter, 'Lost after'],
        ['timeout_s', answerTimeout, 'Wait for each answer'],
        ['retries', retries, 'Tries'],
      ]) {
        const v = Number(input.value);
        if (input.value.trim() === '' || !Number.isFinite(v) || v < 0)
          refuse(problem, `${label}: a number, 0 or more`);
        timing[key] = v;
      }
      const started = await api(
        'POST',
        `/missions/${id}/link`,
        { vehicles: chosen, horizon: h, replan_s: every, on_link_loss: onLoss.value, ...timing },
        {
          errorsIn: problem,
          fields: {
            'link.horizon': 'Moves per route',
            'link.replan_s': 'Replan at most every',
            'link.lost_after_s': 'Lost after',
            'link.timeout_s': 'Wait for each answer',
            'link.retries': 'Tries',
            'link.vehicles': 'Boats',
          },
        },
      ).catch((e) => {
        if (/has a link already/.test(e.message)) follow(); // started elsewhere: shown
        throw e;
      });
      show(started);
      follow();
    }, problem),
  );
  disconnect.addEventListener(
    'click',
    act(async () => {
      await api('DELETE', `/missions/${id}/link`, undefined, { errorsIn: problem });
      clearTimeout(timer);
      timer = null;
      show(null);
    }, problem),
  );
  forget.addEventListener(
    'click',
    act(async () => {
      await api('DELETE', `/missions/${id}/link`, undefined, { errorsIn: problem });
      offer(null);
    }, problem),
  );
  const know = (hasLink, unopened) => {
    if (hasLink) return follow();
    offer(unopened);
  };
  if (hasLinkNow) follow();
  else {
    show(null);
    offer(unopenedNow);
  }
  return {
    element,
    know,
    stop: () => {
      stopped = true;
      clearTimeout(timer);
    },
  };
}
