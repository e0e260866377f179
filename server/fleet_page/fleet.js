// The fleet page: polls /fleet.json (docs/api.md "Fleet page JSON") and
// draws every truck. No library, nothing fetched from elsewhere.
'use strict';

const POLL_MS = 1000;
const SIZE = 200;                // SVG user units, square
// The 3-sigma ellipse is millimetres: drawn 10 times larger in the page's
// small drawings (localize --plot draws it in an inset to its own scale).
const ELLIPSE_MAGNIFICATION = 10;
const SVG_NS = 'http://www.w3.org/2000/svg';

function el(tag, attrs, ...children) {
  const e = tag.startsWith('svg:') ? document.createElementNS(SVG_NS, tag.slice(4))
                                   : document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, v);
  for (const c of children) e.append(c);
  return e;
}

// World (metres, x right, y up) to SVG units, fitting `extent` points.
function makeView(extent) {
  let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
  for (const [x, y] of extent) {
    x0 = Math.min(x0, x); x1 = Math.max(x1, x); y0 = Math.min(y0, y); y1 = Math.max(y1, y);
  }
  if (!isFinite(x0)) { x0 = -1; x1 = 1; y0 = -1; y1 = 1; }
  const side = Math.max(x1 - x0, y1 - y0, 1.0) * 1.1 + 0.2;
  const cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;
  const scale = SIZE / side;
  const f = ([x, y]) => [(x - cx) * scale + SIZE / 2, SIZE / 2 - (y - cy) * scale];
  f.scale = scale;
  return f;
}

function pts(view, points) {
  return points.map((p) => view(p).map((v) => v.toFixed(1)).join(',')).join(' ');
}

function poseArrow(view, pose, length, colour, width) {
  const a = view([pose.x, pose.y]);
  const b = view([pose.x + length * Math.cos(pose.theta), pose.y + length * Math.sin(pose.theta)]);
  return el('svg:line', {x1: a[0], y1: a[1], x2: b[0], y2: b[1], stroke: colour,
                         'stroke-width': width, 'stroke-linecap': 'round'});
}

// A triangle at `pose` pointing along its heading.
function marker(view, pose, size, colour) {
  const c = Math.cos(pose.theta), s = Math.sin(pose.theta);
  const corners = [[size, 0], [-size * 0.6, size * 0.55], [-size * 0.6, -size * 0.55]]
      .map(([u, v]) => [pose.x + c * u - s * v, pose.y + s * u + c * v]);
  return el('svg:polygon', {points: pts(view, corners), fill: colour});
}

function scaleBar(view) {
  const metres = view.scale > 60 ? 0.5 : view.scale > 25 ? 1 : view.scale > 10 ? 2 : 5;
  const px = metres * view.scale;
  return el('svg:g', {},
            el('svg:line', {x1: 6, y1: SIZE - 6, x2: 6 + px, y2: SIZE - 6, stroke: '#666',
                            'stroke-width': 1.5}),
            el('svg:text', {x: 8, y: SIZE - 10, class: 'scale'}, `${metres} m`));
}

function outlineShapes(view, outline, colour, width) {
  return outline.map((block) => el('svg:polygon', {points: pts(view, block), fill: 'none',
                                                   stroke: colour, 'stroke-width': width}));
}

// The last localization in the LIDAR frame at its scan (as localize --plot).
function drawLocalization(l) {
  const css = getComputedStyle(document.documentElement);
  const colour = (name) => css.getPropertyValue(name).trim();
  const extent = [[0, 0]];
  if (l.pose) for (const b of l.outline) extent.push(...b);
  if (l.prior) {
    const r = l.window.radius + 0.2;
    extent.push([l.prior.x - r, l.prior.y - r], [l.prior.x + r, l.prior.y + r]);
  }
  if (extent.length === 1) extent.push(...l.points.filter(([x, y]) => Math.hypot(x, y) < 5));
  const view = makeView(extent);
  const svg = el('svg:svg', {viewBox: `0 0 ${SIZE} ${SIZE}`, class: 'localization',
                             role: 'img', 'aria-label': 'last localization'});
  if (l.prior) {
    const c = view([l.prior.x, l.prior.y]);
    svg.append(el('svg:circle', {cx: c[0], cy: c[1], r: l.window.radius * view.scale,
                                 fill: 'none', stroke: colour('--window'), 'stroke-width': 1,
                                 'stroke-dasharray': '4 3'}));
    svg.append(poseArrow(view, l.prior, 0.3, colour('--window'), 1));
  }
  for (const p of l.points) {
    const [x, y] = view(p);
    if (x < -2 || y < -2 || x > SIZE + 2 || y > SIZE + 2) continue;
    svg.append(el('svg:circle', {cx: x.toFixed(1), cy: y.toFixed(1), r: 1.3,
                                 fill: colour('--points'), class: 'point'}));
  }
  if (l.pose) {
    const fit = l.accepted ? colour('--accepted') : colour('--rejected');
    svg.append(...outlineShapes(view, l.outline, fit, 1.5));
    svg.append(poseArrow(view, l.pose, 0.25, fit, 2));
    if (l.accepted && l.ellipse.major > 0) {
      const c = view([l.pose.x, l.pose.y]);
      svg.append(el('svg:ellipse', {
        cx: c[0], cy: c[1], rx: Math.max(1, l.ellipse.major * ELLIPSE_MAGNIFICATION * view.scale),
        ry: Math.max(1, l.ellipse.minor * ELLIPSE_MAGNIFICATION * view.scale), fill: 'none',
        stroke: colour('--ellipse'), 'stroke-width': 1,
        transform: `rotate(${-l.ellipse.angle * 180 / Math.PI} ${c[0]} ${c[1]})`}));
    }
  }
  svg.append(marker(view, {x: 0, y: 0, theta: Math.PI / 2}, 0.08, '#333'));
  svg.append(scaleBar(view));
  return svg;
}

// Path, driven trajectory, pallet and truck in the odometry frame.
function drawMap(t) {
  const css = getComputedStyle(document.documentElement);
  const colour = (name) => css.getPropertyValue(name).trim();
  const extent = [...t.path, ...t.trajectory];
  for (const b of t.pallet_outline) extent.push(...b);
  if (t.estimate) extent.push([t.estimate.x, t.estimate.y]);
  const view = makeView(extent);
  const svg = el('svg:svg', {viewBox: `0 0 ${SIZE} ${SIZE}`, class: 'map', role: 'img',
                             'aria-label': 'path and trajectory'});
  svg.append(...outlineShapes(view, t.pallet_outline, colour('--pallet'), 1.5));
  if (t.trajectory.length > 1)
    svg.append(el('svg:polyline', {points: pts(view, t.trajectory), fill: 'none',
                                   stroke: colour('--driven'), 'stroke-width': 3, 'stroke-opacity': 0.6,
                                   class: 'trajectory'}));
  if (t.path.length > 1)
    svg.append(el('svg:polyline', {points: pts(view, t.path), fill: 'none',
                                   stroke: colour('--path'), 'stroke-width': 1.5,
                                   'stroke-dasharray': '5 3', class: 'path'}));
  if (t.estimate) svg.append(marker(view, t.estimate, 0.12, '#1d2733'));
  svg.append(scaleBar(view));
  return svg;
}

// What each outcome code of fleet.json (trucks[].outcome, docs/api.md) means
// to a supervisor; the server derives the code in one place
// (server/fleet_outcome.cc). An unknown code is shown as it is.
const OUTCOME_WORDS = {
  localizing: 'finding the pallet',
  docking: 'driving to the pallet',
  parked: 'link to the truck lost: waiting for it to reconnect',
  docked: 'docked: the forks are in',
  pallet_not_found: 'aborted: no pickable pallet where it was expected',
  no_docking_goal: 'aborted: the pallet cannot be entered from where it stands',
  no_path: 'aborted: no drivable path to the pallet',
  controller_failed: 'aborted: the steering could not follow the path',
  cancelled_by_truck: 'cancelled by the truck',
  stream_closed: 'stopped: the truck ended the docking',
  idle_timeout: 'aborted: the truck went silent',
  rate_limited: 'aborted: the truck sent messages too fast',
  bad_input: 'aborted: the truck sent data the server cannot use',
  not_resumed: 'lost: the truck did not reconnect in time',
  replaced: 'replaced: the truck started a new docking',
  aborted: 'aborted',
};
const GOOD_OUTCOMES = new Set(['docked']);
const LIVE_OUTCOMES = new Set(['localizing', 'docking', 'parked']);

// The localizer's verdict on the last localization (last_localization.verdict,
// docs/api.md) in plain words; an unknown code is shown as it is.
const VERDICT_WORDS = {
  pickable: 'pallet pickable: its fork openings are in view and free',
  blocked: 'pallet blocked: something stands in front of its fork openings',
  no_entry_in_view: 'pallet seen, but no fork entry faces the truck',
  nothing_found: 'no pallet in view',
};

// "blocked" with what stands in the way: how far before the openings, how
// wide, and to which side as the truck approaches (entry frame y: left).
function verdictWords(l) {
  if (!l || !l.verdict) return '';
  const words = VERDICT_WORDS[l.verdict] || l.verdict;
  const o = l.obstruction;
  if (l.verdict !== 'blocked' || !o) return words;
  const side = Math.abs(o.lateral) < 0.05 ? 'in the middle'
      : `${fmt(Math.abs(o.lateral), 2, 'm')} ${o.lateral > 0 ? 'left' : 'right'} of the middle`;
  return `pallet blocked: something ${fmt(o.width, 2, 'm')} wide stands ` +
         `${fmt(o.distance, 2, 'm')} before its fork openings, ${side}`;
}

// The RPCs of the rates tile in words.
const RPC_WORDS = {
  Localize: 'localizations', PlanPath: 'path plans', Dock: 'dockings',
  Check: 'health checks', Watch: 'health watches', ServerReflectionInfo: 'reflection',
};

function fmt(v, digits, unit) {
  if (v === null || v === undefined) return '–';
  const text = (Math.abs(v) < 0.5 * 10 ** -digits ? 0 : v).toFixed(digits);  // no "-0.0"
  return `${text}${unit ? ' ' + unit : ''}`;
}

function ago(now, time) {
  const s = Math.max(0, now - time);
  return s < 90 ? `${s.toFixed(0)} s ago` : `${(s / 60).toFixed(0)} min ago`;
}

function truckCard(t, now) {
  const state = t.parked ? 'parked' : t.state;
  const outcome = t.outcome || state;
  const card = el('article', {class: 'truck' + (t.ended ? ' ended' : ''), 'data-truck': t.truck_id,
                              'data-state': t.state, 'data-outcome': outcome});
  card.append(el('h2', {}, el('span', {class: 'id'}, t.truck_id),
                 el('span', {class: 'state ' + state}, state.replace('_', ' '))));
  const good = GOOD_OUTCOMES.has(outcome), live = LIVE_OUTCOMES.has(outcome);
  card.append(el('p', {class: 'outcome' + (good ? ' good' : live ? '' : ' bad')},
                 OUTCOME_WORDS[outcome] || outcome));
  const l = t.last_localization;
  // What the localizer made of the last scan (empty, so hidden, before one).
  card.append(el('p', {class: 'verdict' + (l && l.verdict && l.verdict !== 'pickable' ? ' bad' : ''),
                       'data-verdict': (l && l.verdict) || ''}, verdictWords(l)));
  const facts = [
    ['speed', fmt(t.speed, 2, 'm/s')], ['path left', fmt(t.remaining, 2, 'm')],
    ['lateral error', fmt(t.lateral_error * 100, 1, 'cm')],
    ['match ratio', l ? fmt(l.match_ratio, 2) : '–'],
    ['vision', l ? (l.vision || 'off') : (t.camera ? 'camera' : 'off')],
    ['localizations', `${t.localizations_accepted} / ${t.localizations} accepted`],
    ['model', t.model], ['updated', ago(now, t.updated)],
  ];
  const dl = el('dl', {class: 'facts'});
  for (const [k, v] of facts) dl.append(el('div', {}, el('dt', {}, k), el('dd', {}, v)));
  card.append(dl);
  // The server's own sentence, for the engineer, behind the plain words.
  const why = t.reason || (l && !l.accepted ? l.reason : '');
  if (why && t.state !== 'following' && t.state !== 'final_approach')
    card.append(el('details', {class: 'why'}, el('summary', {}, 'details'), why));
  const drawings = el('div', {class: 'drawings'});
  drawings.append(el('figure', {}, l ? drawLocalization(l) : el('svg:svg', {
    viewBox: `0 0 ${SIZE} ${SIZE}`, class: 'localization'}),
                     el('figcaption', {}, l ? `last localization (${l.initial ? 'first fit' :
                       're-localization'}, ${ago(now, l.time)})` : 'no localization yet')));
  drawings.append(el('figure', {}, drawMap(t), el('figcaption', {}, 'path and trajectory')));
  card.append(drawings);
  return card;
}

function render(fleet) {
  const queue = document.getElementById('queue');
  queue.textContent = `${fleet.work.queued} / ${fleet.work.capacity}`;
  document.getElementById('queue-bar').style.width =
      `${Math.min(100, 100 * fleet.work.queued / Math.max(1, fleet.work.capacity))}%`;
  document.getElementById('busy').textContent = `${fleet.work.busy} / ${fleet.work.workers}`;
  const rates = Object.entries(fleet.rates.requests_per_second)
      .filter(([, r]) => r > 0)
      .map(([rpc, r]) => `${RPC_WORDS[rpc] || rpc} ${r.toFixed(1)}`).join(', ');
  document.getElementById('rates').textContent = rates || 'none';
  document.getElementById('rates-label').textContent =
      `calls / s (last ${fleet.rates.window_seconds.toFixed(0)} s)`;
  if (fleet.dockings) {
    const d = fleet.dockings;
    document.getElementById('count-docking').textContent = String(d.localizing + d.docking + d.parked);
    document.getElementById('count-docked').textContent = String(d.docked);
    document.getElementById('count-aborted').textContent = String(d.aborted);
  }
  document.getElementById('stream-rate').textContent =
      fleet.rates.stream_messages_per_second.toFixed(0);
  document.getElementById('version').textContent = `palletdockd ${fleet.version}`;

  const trucks = document.getElementById('trucks');
  trucks.replaceChildren(...(fleet.trucks.length ? fleet.trucks.map((t) => truckCard(t, fleet.now))
      : [el('p', {id: 'no-trucks'}, 'No trucks docking.')]));

  const events = document.getElementById('events');
  events.replaceChildren(...fleet.events.map((e) => el('li', {'data-kind': e.kind},
      el('span', {class: 'time'}, new Date(e.time * 1000).toLocaleTimeString()),
      el('span', {class: 'kind'}, `${e.truck_id} ${e.kind === 'state' ? e.state : e.kind}`),
      e.detail)));
}

let updates = 0;

async function poll() {
  const status = document.getElementById('status');
  try {
    const response = await fetch('/fleet.json', {cache: 'no-store'});
    if (!response.ok) throw new Error(`HTTP ${response.status}`);
    const fleet = await response.json();
    render(fleet);
    updates += 1;
    document.body.dataset.updates = String(updates);
    status.textContent = `${fleet.trucks.length} truck(s), updated ` +
                         new Date(fleet.now * 1000).toLocaleTimeString();
    status.classList.remove('stale');
  } catch (e) {
    status.textContent = `no answer from the server (${e.message}); retrying`;
    status.classList.add('stale');
  }
  setTimeout(poll, POLL_MS);
}

poll();
