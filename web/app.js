// memsnav incident command page: plain JS + SVG, no external fetches. Data: /api/units, /api/units/NAME/track,
// live updates from /api/events (server-sent events). Plan view: screen up = n's x (each unit's initial
// forward at the entry point), screen right = n's y; heading clockwise from x (docs/conventions.md).
'use strict';

const PALETTE = ['#4e9af1', '#f58518', '#54a24b', '#e45756', '#b279a2', '#eeca3b', '#72b7b2', '#ff9da6'];  // distinct on dark
const COLS = { seq: 0, t_ns: 1, recv_ns: 2, x: 3, y: 4, heading: 5, a: 6, b: 7, angle: 8, still: 9 };
const units = new Map();      // name -> { info, rows: [], color }
let activeAlarms = [];
let replayNs = null;          // null = live
let incident = '';
let source = null;
let dirty = true;

const $ = (id) => document.getElementById(id);
const svgNS = 'http://www.w3.org/2000/svg';

function colorOf(name) {
  let h = 0;
  for (const ch of name) h = (h * 31 + ch.charCodeAt(0)) >>> 0;
  return PALETTE[h % PALETTE.length];
}

function fmtAgo(ns, nowNs) {
  if (!ns) return 'never';
  const s = Math.max(0, (nowNs - ns) / 1e9);
  if (s < 60) return s.toFixed(0) + ' s ago';
  if (s < 3600) return (s / 60).toFixed(0) + ' min ago';
  return (s / 3600).toFixed(1) + ' h ago';
}

function nowNs() { return Date.now() * 1e6; }

async function api(path) {
  const r = await fetch(path, { credentials: 'same-origin' });
  if (r.status === 401) { showLogin(); throw new Error('login required'); }
  if (!r.ok) throw new Error(path + ': ' + r.status);
  return r.json();
}

function showLogin() {
  $('login').classList.remove('hidden');
  if (source) { source.close(); source = null; }
}

async function login(ev) {
  ev.preventDefault();
  $('login-error').textContent = '';
  const r = await fetch('/login', {
    method: 'POST', credentials: 'same-origin', headers: { 'Content-Type': 'application/json' },
    body: JSON.stringify({ user: $('user').value, password: $('password').value }),
  });
  if (!r.ok) { $('login-error').textContent = 'Wrong user or password.'; return; }
  $('password').value = '';
  $('login').classList.add('hidden');
  start();
}

async function logout() {
  await fetch('/logout', { method: 'POST', credentials: 'same-origin' });
  units.clear();
  showLogin();
}

function unitEntry(name) {
  let u = units.get(name);
  if (!u) { u = { info: { name, alarms: [] }, rows: [], color: colorOf(name) }; units.set(name, u); }
  return u;
}

function insertRow(u, row) {
  const rows = u.rows;
  const seq = row[COLS.seq];
  if (rows.length === 0 || rows[rows.length - 1][COLS.seq] < seq) { rows.push(row); return; }
  let lo = 0, hi = rows.length;              // backfill: keep seq order, no duplicates
  while (lo < hi) { const mid = (lo + hi) >> 1; if (rows[mid][COLS.seq] < seq) lo = mid + 1; else hi = mid; }
  if (lo < rows.length && rows[lo][COLS.seq] === seq) return;
  rows.splice(lo, 0, row);
}

async function refreshUnits() {
  const d = await api('/api/units');
  incident = d.incident;
  $('incident').textContent = 'Incident ' + d.incident;
  $('link').textContent = d.broker_connected ? 'broker connected' : 'broker disconnected';
  $('link').className = d.broker_connected ? 'link-up' : 'link-down';
  activeAlarms = d.alarms;
  for (const info of d.units) {
    const u = unitEntry(info.name);
    u.info = info;
  }
  dirty = true;
  return d;
}

async function loadTracks() {
  for (const [name, u] of units) {
    const after = u.rows.length ? u.rows[u.rows.length - 1][COLS.seq] : 0;
    const t = await api('/api/units/' + encodeURIComponent(name) + '/track?after=' + after);
    for (const row of t.rows) insertRow(u, row);
  }
  dirty = true;
}

function onState(s) {
  const u = unitEntry(s.unit);
  insertRow(u, [s.seq, s.t_ns, s.recv_ns, s.p_nb_n[0], s.p_nb_n[1], s.heading_deg, s.ellipse.a_m, s.ellipse.b_m,
                s.ellipse.angle_deg, s.still ? 1 : 0]);
  if (!u.info.latest || u.info.latest.seq < s.seq) u.info.latest = s;
  u.info.last_recv_ns = Math.max(u.info.last_recv_ns || 0, s.recv_ns);
  dirty = true;
}

function connectEvents() {
  if (source) source.close();
  source = new EventSource('/api/events');
  source.addEventListener('state', (e) => onState(JSON.parse(e.data)));
  source.addEventListener('status', (e) => {
    const s = JSON.parse(e.data);
    const u = unitEntry(s.unit);
    u.info.online = s.online;
    u.info.status_reason = s.reason;
    dirty = true;
  });
  source.addEventListener('alarm', () => refreshUnits().catch(() => {}));
  source.addEventListener('event', () => refreshUnits().catch(() => {}));
  source.addEventListener('gap', () => refreshUnits().catch(() => {}));
  source.onerror = () => { $('link').textContent = 'server connection lost, retrying'; $('link').className = 'link-down'; };
}

// The row of a unit at time tNs (server receive time), or the newest.
function rowAt(u, tNs) {
  if (u.rows.length === 0) return null;
  if (tNs === null) return u.rows[u.rows.length - 1];
  let best = null;
  for (const r of u.rows) if (r[COLS.recv_ns] <= tNs && (!best || r[COLS.t_ns] > best[COLS.t_ns])) best = r;
  return best;
}

function timeSpan() {
  let lo = Infinity, hi = -Infinity;
  for (const u of units.values()) for (const r of u.rows) { lo = Math.min(lo, r[COLS.recv_ns]); hi = Math.max(hi, r[COLS.recv_ns]); }
  return lo === Infinity ? null : [lo, hi];
}

function el(tag, attrs, parent) {
  const e = document.createElementNS(svgNS, tag);
  for (const k in attrs) e.setAttribute(k, attrs[k]);
  if (parent) parent.appendChild(e);
  return e;
}

function renderPlan() {
  const svg = $('plan');
  while (svg.firstChild) svg.removeChild(svg.firstChild);
  // Screen coordinates: sx = y, sy = -x (m).
  let minX = -2, maxX = 2, minY = -2, maxY = 2;
  for (const u of units.values()) for (const r of u.rows) {
    minX = Math.min(minX, r[COLS.y]); maxX = Math.max(maxX, r[COLS.y]);
    minY = Math.min(minY, -r[COLS.x]); maxY = Math.max(maxY, -r[COLS.x]);
  }
  const pad = Math.max(2, 0.08 * Math.max(maxX - minX, maxY - minY));
  minX -= pad; maxX += pad; minY -= pad; maxY += pad;
  const span = Math.max(maxX - minX, maxY - minY);
  svg.setAttribute('viewBox', `${minX} ${minY} ${maxX - minX} ${maxY - minY}`);
  const stroke = span / 400, font = span / 45;
  const step = [1, 2, 5, 10, 20, 50, 100, 200, 500].find((s) => span / s <= 25) || 1000;
  const grid = el('g', { stroke: '#1f2833', 'stroke-width': stroke }, svg);
  for (let gx = Math.ceil(minX / step) * step; gx <= maxX; gx += step) el('line', { x1: gx, y1: minY, x2: gx, y2: maxY }, grid);
  for (let gy = Math.ceil(minY / step) * step; gy <= maxY; gy += step) el('line', { x1: minX, y1: gy, x2: maxX, y2: gy }, grid);
  $('scale').textContent = `grid ${step} m · up = initial forward (x), right = initial right (y)`;
  const entry = el('g', { class: 'entry' }, svg);
  el('rect', { x: -font / 2, y: -font / 2, width: font, height: font, fill: 'none', stroke: '#fff', 'stroke-width': stroke * 2 }, entry);
  el('text', { x: font * 0.8, y: font * 0.3, 'font-size': font, fill: '#fff' }, entry).textContent = 'ENTRY';
  for (const [name, u] of units) {
    const g = el('g', { class: 'unit-plan', 'data-unit': name }, svg);
    const pts = [];
    for (const r of u.rows) { if (replayNs !== null && r[COLS.recv_ns] > replayNs) continue; pts.push(`${r[COLS.y]},${-r[COLS.x]}`); }
    if (pts.length > 1) el('polyline', { points: pts.join(' '), fill: 'none', stroke: u.color, 'stroke-width': stroke * 2, 'stroke-opacity': 0.8 }, g);
    const r = rowAt(u, replayNs);
    if (!r) continue;
    const sx = r[COLS.y], sy = -r[COLS.x];
    if (r[COLS.a] > 0) {
      el('ellipse', { cx: 0, cy: 0, rx: r[COLS.a], ry: Math.max(r[COLS.b], stroke), fill: u.color, 'fill-opacity': 0.15, stroke: u.color,
                      'stroke-width': stroke, transform: `translate(${sx} ${sy}) rotate(${r[COLS.angle] - 90})`, class: 'sigma' }, g);
    }
    const alarmed = (u.info.alarms || []).length > 0;
    const m = el('g', { class: 'marker', 'data-unit': name, transform: `translate(${sx} ${sy}) rotate(${r[COLS.heading]})` }, g);
    el('circle', { r: font * 0.45, fill: u.color, stroke: alarmed ? '#ff2d2d' : '#000', 'stroke-width': alarmed ? stroke * 4 : stroke }, m);
    el('path', { d: `M0 ${-font * 1.1} L${font * 0.3} ${-font * 0.4} L${-font * 0.3} ${-font * 0.4} Z`, fill: u.color }, m);
    el('text', { x: sx + font * 0.7, y: sy - font * 0.5, 'font-size': font, fill: u.color, 'font-weight': 700 }, g).textContent = name;
  }
}

function renderUnits() {
  const list = $('units');
  const now = nowNs();
  const names = [...units.keys()].sort();
  list.textContent = '';
  for (const name of names) {
    const u = units.get(name);
    const info = u.info;
    const card = document.createElement('div');
    card.className = 'unit' + (info.online ? '' : ' offline') + ((info.alarms || []).length ? ' alarmed' : '');
    card.dataset.unit = name;
    card.style.setProperty('--c', u.color);
    const h = document.createElement('h2');
    const n = document.createElement('span'); n.textContent = name; h.appendChild(n);
    const st = document.createElement('span');
    st.textContent = info.online ? 'online' : 'offline' + (info.status_reason ? ' (' + info.status_reason + ')' : '');
    h.appendChild(st);
    card.appendChild(h);
    const r = rowAt(u, replayNs);
    const rows = [];
    if (r) {
      rows.push([r[COLS.still] ? 'still' : 'moving', r[COLS.still] ? 'state-still' : 'state-moving']);
      rows.push([`x ${r[COLS.x].toFixed(1)} m, y ${r[COLS.y].toFixed(1)} m, heading ${r[COLS.heading].toFixed(0)} deg`]);
      // zeros in cov_xy_m2: the navigator estimates no uncertainty (docs/telemetry.md)
      rows.push([r[COLS.a] > 0 ? `1-sigma ${r[COLS.a].toFixed(2)} m` : '1-sigma not estimated']);
    }
    rows.push(['last contact ' + fmtAgo(info.last_recv_ns, now)]);
    // Seqs the store lacks: asked for again while the unit is online; given up when the unit no longer
    // has them or never answers (docs/telemetry.md, "Resend").
    if (info.missing > 0) rows.push([`${info.missing} samples missing` + (info.online ? ', asked for again' : ''), 'missing']);
    const lost = (info.gaps || []).reduce((n, g) => n + (g.to - g.from + 1), 0);
    if (lost > 0) rows.push([`${lost} samples lost`, 'lost']);
    if (info.latest && info.latest.battery_frac !== undefined) rows.push(['battery ' + Math.round(info.latest.battery_frac * 100) + ' %']);
    for (const [text, cls] of rows) {
      const d = document.createElement('div'); d.className = 'row' + (cls ? ' ' + cls : ''); d.textContent = text; card.appendChild(d);
    }
    for (const a of info.alarms || []) {
      const b = document.createElement('span'); b.className = 'alarm'; b.dataset.alarm = a; b.textContent = a.replace('_', ' ');
      card.appendChild(b);
    }
    list.appendChild(card);
  }
  const banner = $('alarms');
  banner.textContent = '';
  for (const a of activeAlarms) {
    const d = document.createElement('div');
    d.className = 'banner'; d.dataset.unit = a.unit; d.dataset.alarm = a.kind;
    d.textContent = `${a.unit}: ${a.kind.replace('_', ' ')} — ${a.detail}`;
    banner.appendChild(d);
  }
  let total = 0;
  for (const u of units.values()) total += u.rows.length;
  $('counts').textContent = `${units.size} units · ${total} positions`;
}

function renderSlider() {
  const span = timeSpan();
  if (replayNs === null) { $('slider').value = 1000; $('slider-time').textContent = 'live'; return; }
  if (span) $('slider-time').textContent = new Date(replayNs / 1e6).toLocaleTimeString();
}

function render() {
  $('clock').textContent = new Date().toLocaleTimeString();
  if (dirty) { dirty = false; renderPlan(); renderUnits(); renderSlider(); }
}

function onSlider() {
  const span = timeSpan();
  const v = Number($('slider').value);
  if (!span || v >= 1000) replayNs = null;
  else replayNs = span[0] + (span[1] - span[0]) * v / 1000;
  dirty = true;
}

async function start() {
  try {
    await refreshUnits();
    await loadTracks();
    connectEvents();
  } catch (e) { console.warn(e); }
}

$('login-form').addEventListener('submit', (e) => login(e).catch((err) => { $('login-error').textContent = String(err); }));
$('logout').addEventListener('click', () => logout());
$('slider').addEventListener('input', onSlider);
$('live').addEventListener('click', () => { replayNs = null; dirty = true; });
setInterval(render, 250);
setInterval(() => { dirty = true; if (!$('login').classList.contains('hidden')) return; refreshUnits().then(loadTracks).catch(() => {}); }, 3000);
// Already logged in (a reload with a valid cookie)?
fetch('/api/units', { credentials: 'same-origin' }).then((r) => { if (r.ok) { $('login').classList.add('hidden'); start(); } });
