// The live view's page: polls bytewrist-view for new samples (it never talks to the daemon itself)
// and draws them; with --control, sends control requests carrying the printed token. The state
// the browser test reads is in window.bytewristView.
import { Wrist3D } from '/wrist3d.js';

const AXES = ['roll', 'pitch', 'yaw'];
const POLL_MS = 100;
const PLOT_MS = 250;  // the plots are drawn at most this often, the status at every poll
const TRAIL_S = 3;
const $ = (id) => document.getElementById(id);
const fmt = (v, digits = 3) => (typeof v === 'number' ? v.toFixed(digits) : '–');

const view = {
  info: null, seq: 0, samples: [], status: null, pose: null, polls: 0,
  // The number of points each plot holds now (the test watches them grow).
  plotLengths: () => plots.map((p) => p.data[0].length),
  stepPlotLength: () => stepPlot?.data[0].length ?? 0,
};
window.bytewristView = view;
const plots = [];

async function getJson(url) {
  const res = await fetch(url, { cache: 'no-store' });
  return res.json();
}

function plot(el, title, series, height = 140) {
  const width = Math.max(300, el.parentElement.clientWidth - 20);
  const opts = {
    title, width: el.classList.contains('motor') ? 300 : width, height,
    scales: { x: { time: false } }, legend: { live: false },
    series: [{ label: 't (s)' }, ...series],
    axes: [{ label: 's' }, { size: 56 }],
  };
  const p = new uPlot(opts, [[], ...series.map(() => [])], el);
  plots.push(p);
  return p;
}

const COMMAND = { label: 'command', stroke: '#1f77b4' };
const TARGET = { label: 'target', stroke: '#2ca02c', dash: [4, 4] };
const MEASURED = { label: 'measured', stroke: '#ff7f0e' };
let axisPlots = [];
let motorPlots = [];
let torquePlot = null;

function makePlots() {
  axisPlots = AXES.map((a) => plot($('plot-' + a), a + ' (rad)', [COMMAND, TARGET, MEASURED]));
  for (let i = 0; i < 3; i++) {
    const el = document.createElement('div');
    el.className = 'plot motor';
    $('motor-plots').appendChild(el);
    motorPlots.push(plot(el, 'motor ' + (i + 1) + ' position (rad)',
                         [COMMAND, MEASURED], 120));
  }
  const el = document.createElement('div');
  el.className = 'plot motor';
  $('motor-plots').appendChild(el);
  torquePlot = plot(el, 'torque (N·m)', [
    { label: 'motor 1', stroke: '#6a1b9a' }, { label: 'motor 2', stroke: '#00838f' },
    { label: 'motor 3', stroke: '#ef6c00' }], 120);
}

// Samples as plot columns, time relative to `now` (live) or to the first row (replay).
function drawPlots(t, get) {
  axisPlots.forEach((p, a) => p.setData([t, get((s) => s.cmd?.[a]), get((s) => s.target?.[a]),
                                         get((s) => s.meas?.[a])]));
  motorPlots.forEach((p, m) => p.setData([t, get((s) => s.motors[m].cmd),
                                          get((s) => s.motors[m].pos)]));
  torquePlot.setData([t, ...[0, 1, 2].map((m) => get((s) => s.motors[m].tau))]);
}

function drawLivePlots() {
  const s = view.samples;
  if (!s.length) return;
  const now = s[s.length - 1].t;
  const t = s.map((x) => x.t - now);
  drawPlots(t, (f) => s.map((x) => f(x) ?? null));
}

// How far the measured pose lags the command: the shift (in samples) that best lines them up,
// on the axis that moved most over the window.
function delayMs() {
  const s = view.samples.filter((x) => x.cmd && x.meas);
  if (s.length < 50) return null;
  let axis = 0, widest = 0;
  for (let a = 0; a < 3; a++) {
    const v = s.map((x) => x.cmd[a]);
    const range = Math.max(...v) - Math.min(...v);
    if (range > widest) { widest = range; axis = a; }
  }
  if (widest < 0.02) return null;
  const dt = (s[s.length - 1].t - s[0].t) / (s.length - 1);
  let best = 0, bestError = Infinity;
  for (let k = 0; k <= Math.min(30, s.length / 2); k++) {
    let e = 0;
    for (let i = k; i < s.length; i++) e += (s[i].meas[axis] - s[i - k].cmd[axis]) ** 2;
    e /= s.length - k;
    if (e < bestError) { bestError = e; best = k; }
  }
  return best * dt * 1000;
}

function drawTilt(status) {
  const c = $('tilt-disk');
  const g = c.getContext('2d');
  const w = c.width, h = c.height, r = view.info.workspace.radius;
  const scale = (Math.min(w, h) / 2 - 14) / r;
  const xy = (roll, pitch) => [w / 2 + roll * scale, h / 2 - pitch * scale];
  g.clearRect(0, 0, w, h);
  g.strokeStyle = '#c7ccd1'; g.lineWidth = 1;
  g.beginPath(); g.moveTo(0, h / 2); g.lineTo(w, h / 2); g.moveTo(w / 2, 0); g.lineTo(w / 2, h);
  g.stroke();
  g.strokeStyle = '#c62828'; g.lineWidth = 2;
  g.beginPath(); g.arc(w / 2, h / 2, r * scale, 0, 2 * Math.PI); g.stroke();
  g.setLineDash([5, 4]); g.lineWidth = 1;
  g.beginPath(); g.arc(w / 2, h / 2, (r - view.info.workspace.margin) * scale, 0, 2 * Math.PI);
  g.stroke(); g.setLineDash([]);
  g.fillStyle = '#5f6b77'; g.font = '11px system-ui';
  g.fillText('roll →', w - 44, h / 2 - 4); g.fillText('↑ pitch', w / 2 + 4, 12);
  g.fillText(r + ' rad', w / 2 + r * scale * 0.72 + 4, h / 2 - r * scale * 0.72);
  const trail = (key, colour) => {
    const s = view.samples;
    if (!s.length) return;
    const since = s[s.length - 1].t - TRAIL_S;
    g.strokeStyle = colour; g.globalAlpha = 0.5; g.beginPath();
    let first = true;
    for (const x of s) {
      if (x.t < since || !x[key] || x[key][0] == null) continue;
      const [px, py] = xy(x[key][0], x[key][1]);
      if (first) g.moveTo(px, py); else g.lineTo(px, py);
      first = false;
    }
    g.stroke(); g.globalAlpha = 1;
  };
  const dot = (rpy, colour) => {
    if (!rpy || rpy[0] == null) return;
    const [px, py] = xy(rpy[0], rpy[1]);
    g.fillStyle = colour; g.beginPath(); g.arc(px, py, 5, 0, 2 * Math.PI); g.fill();
  };
  trail('cmd', '#1f77b4'); trail('meas', '#ff7f0e');
  dot(status?.rpy_cmd, '#1f77b4'); dot(status?.rpy_meas, '#ff7f0e');
}

// The daemon's own thresholds (status `temperature_limits`) when it gives them; else the page's
// (--temperature-warning, --temperature-fault), as for a replay.
function temperatureMarks(status) {
  const limits = status.temperature_limits;
  const given = limits && typeof limits.warning === 'number' && typeof limits.fault === 'number';
  return given ? limits : view.info.temperature;
}

function temperatureBar(t, marks) {
  const top = marks.fault * 1.1;
  const span = document.createElement('span');
  span.className = 'temp' + (t >= marks.fault ? ' hot' : t >= marks.warning ? ' warning' : '');
  span.title = 'warning at ' + marks.warning + ' °C, fault at ' + marks.fault + ' °C';
  const fill = document.createElement('i');
  fill.style.width = Math.max(0, Math.min(100, (100 * t) / top)) + '%';
  span.appendChild(fill);
  for (const mark of [marks.warning, marks.fault]) {
    const b = document.createElement('b');
    b.style.left = (100 * mark) / top + '%';
    span.appendChild(b);
  }
  return span;
}

// Sets a cell's text only when it changed: a page that rewrote its tables at every poll would
// have the browser lay out and paint them again each time.
function setText(el, text) {
  const t = String(text);
  if (el.textContent !== t) el.textContent = t;
}

// The table body's rows, made once, `columns` cells each.
function rowsOf(body, count, columns) {
  while (body.rows.length < count) {
    const r = body.insertRow();
    for (let c = 0; c < columns; c++) r.insertCell();
  }
  return body.rows;
}

function drawMotors(status) {
  const motors = status.motors || [];
  const marks = temperatureMarks(status);
  view.temperatureMarks = marks;  // for the test
  const rows = rowsOf($('motor-table').tBodies[0], motors.length, 11);
  motors.forEach((m, i) => {
    const tr = rows[i];
    tr.dataset.motor = i + 1;
    const texts = ['motor ' + (i + 1), m.id ?? '–', m.mode ?? '–', fmt(m.cmd_position),
      fmt(m.position), fmt(m.velocity, 2) + ' rad/s', fmt(m.torque, 3) + ' N·m', null,
      (m.faults || []).join(', '), m.age_ms == null ? '–' : fmt(m.age_ms, 1) + ' ms',
      m.reply_misses ?? '–'];
    texts.forEach((text, c) => { if (text !== null) setText(tr.cells[c], text); });
    tr.cells[8].className = 'faults';
    const temp = tr.cells[7];
    const label = fmt(m.temperature, 1) + ' °C';
    const drawn = label + ' ' + marks.warning + ' ' + marks.fault;
    if (temp.dataset.label !== drawn) {
      temp.dataset.label = drawn;
      temp.textContent = label;
      if (typeof m.temperature === 'number') temp.appendChild(temperatureBar(m.temperature, marks));
    }
  });
}

let lastBus = null;
function busLoad(status) {
  const b = status.bus;
  if (!b || typeof status.t !== 'number') return null;
  const frames = (b.tx_frames || 0) + (b.rx_frames || 0);
  let load = null;
  if (lastBus && status.t > lastBus.t + 0.5) {
    // An extended data frame of 8 bytes is about 130 bits on the wire with its stuffing.
    load = ((frames - lastBus.frames) * 130) / (status.t - lastBus.t) / view.info.bitrate;
    lastBus = { t: status.t, frames, load };
  } else if (!lastBus) {
    lastBus = { t: status.t, frames, load: null };
  }
  return lastBus.load;
}

function drawLoop(status) {
  const l = status.loop || {}, b = status.bus || {}, tr = status.trajectory;
  const load = busLoad(status);
  const rows = [
    ['loop rate', fmt(l.rate_hz, 0) + ' Hz'], ['cycles', l.cycles ?? '–'],
    ['overruns', l.overruns ?? '–'], ['skipped deadlines', l.skipped_deadlines ?? '–'],
    ['period mean / p99 / max', fmt(l.period_mean_us, 0) + ' / ' + fmt(l.period_p99_us, 0) +
      ' / ' + fmt(l.period_max_us, 0) + ' µs'],
    ['stalls (longest)', (l.stalls ?? '–') + ' (' + fmt(l.longest_stall_ms, 1) + ' ms)'],
    ['bus state', b.state ?? '–'],
    ['frames tx / rx', (b.tx_frames ?? '–') + ' / ' + (b.rx_frames ?? '–')],
    ['tx errors, error frames', (b.tx_errors ?? '–') + ', ' + (b.error_frames ?? '–')],
    ['unexpected frames, reply misses', (b.unexpected_frames ?? '–') + ', ' +
      (b.reply_misses ?? '–')],
    ['bus load', load == null ? '–' : (100 * load).toFixed(1) + ' %'],
    ['trajectory', tr ? tr.points + ' points, ' + (tr.started === false ? 'waiting' : 'followed') +
      (tr.lagging ? ', lagging' : '') : 'none (setpoints)'],
    ['setpoint', status.setpoint_stale ? 'stale' : status.setpoint_seen === false ? 'none yet' : 'fresh'],
  ];
  const table = rowsOf($('loop-table').tBodies[0], rows.length, 2);
  rows.forEach(([name, value], i) => {
    setText(table[i].cells[0], name);
    setText(table[i].cells[1], value);
  });
}

function drawStatus(status) {
  const state = $('state');
  setText(state, status.state ?? 'unknown');
  state.className = 'badge state ' + (status.state ?? '');
  const fault = status.fault ? 'fault: ' + status.fault : '';
  if (fault !== $('fault').textContent) view.faultShownAt = Date.now();  // for the test
  setText($('fault'), fault);
  drawMotors(status);
  drawGains(status);
  drawLoop(status);
  drawTilt(status);
}

let wrist = null;
function drawPose(pose) {
  view.pose = pose;
  if (!pose || pose.error) {
    setText($('pose-note'), pose ? pose.error : '');
    return;
  }
  wrist.update(pose);
  setText($('pose-note'), 'roll ' + fmt(pose.rpy[0]) + ', pitch ' + fmt(pose.rpy[1]) +
    ', yaw ' + fmt(pose.rpy[2]) + ' rad');
}

let plotted = -Infinity;
async function poll() {
  const started = performance.now();
  try {
    const asked = performance.now();
    const answer = await getJson('/api/live?since=' + view.seq);
    const answered = performance.now();
    if (answer.seq < view.seq) view.samples = [];  // a restarted view numbers afresh
    view.seq = answer.seq;
    view.samples.push(...answer.samples);
    collectStep(answer.samples);
    if (view.samples.length) {
      const keep = view.samples[view.samples.length - 1].t - view.info.history_s;
      const first = view.samples.findIndex((s) => s.t >= keep);
      if (first > 0) view.samples.splice(0, first);
    }
    view.polls++;
    const link = $('link');
    setText(link, answer.link.connected ? 'live from ' + answer.link.socket : answer.link.error);
    link.className = 'link' + (answer.link.connected ? '' : ' lost');
    if (answer.status) {
      view.status = answer.status;
      drawStatus(answer.status);
      drawPose(answer.pose);
      if (answered - plotted >= PLOT_MS) {
        plotted = answered;
        drawLivePlots();
      }
    }
    const d = delayMs();
    setText($('delay'), d == null ? '' : '· measured lags the command by ~' + d.toFixed(0) + ' ms');
    view.timing = { fetch_ms: answered - asked, draw_ms: performance.now() - answered };
  } catch (e) {
    $('link').textContent = 'bytewrist-view does not answer: ' + e;
    $('link').className = 'link lost';
  }
  setTimeout(poll, Math.max(0, POLL_MS - (performance.now() - started)));
}

// --- control -------------------------------------------------------------------------------
async function control(body) {
  const res = await fetch('/api/control', {
    method: 'POST', headers: { 'Content-Type': 'application/json',
                               'X-Bytewrist-Token': $('token').value.trim() },
    body: JSON.stringify(body) });
  const answer = await res.json();
  $('control-message').textContent = !answer.ok
    ? body.cmd + ' refused (' + res.status + '): ' + answer.error
    : body.cmd === 'gains' ? 'gains: motor ' + answer.reply.motor + ' now kp ' + answer.reply.kp +
      ', kd ' + answer.reply.kd
    : body.cmd + ': done' + (answer.reply.clamped ? ' (clamped onto the workspace)' : '');
  return { status: res.status, answer };
}
view.control = control;

function setupControl() {
  if (!view.info.control) return;
  $('control-off').hidden = true;
  $('control-on').hidden = false;
  $('control').classList.add('wide');  // room for the tuning table and the step plot
  const fromUrl = () => {
    const token = new URLSearchParams(location.hash.slice(1)).get('token');
    if (token) $('token').value = token;
  };
  fromUrl();
  window.addEventListener('hashchange', fromUrl);
  for (const cmd of ['enable', 'disable', 'stop', 'clear_fault']) {
    $(cmd).addEventListener('click', () => control({ cmd }));
  }
  for (const b of document.querySelectorAll('[data-jog]')) {
    b.addEventListener('click', () => {
      const [axis, sign] = b.dataset.jog.split(',').map(Number);
      const from = view.status?.rpy_target ?? view.status?.rpy_meas ?? [0, 0, 0];
      const rpy = from.map((v) => v ?? 0);
      rpy[axis] += sign * Number($('jog-step').value);
      control({ cmd: 'set', rpy });
    });
  }
  $('send-pose').addEventListener('click', () => control({
    cmd: 'set', rpy: ['pose-roll', 'pose-pitch', 'pose-yaw'].map((id) => Number($(id).value)) }));
  setupTuning();
}

// --- tuning: each motor's gains, and a step response to judge them by ---------------------------
const step = { active: false, axis: 1, since: null, samples: [], points: 0 };
view.step = step;
let stepPlot = null;

function setupTuning() {
  const body = $('gains-table').tBodies[0];
  view.info.motors.forEach((m, i) => {
    const tr = body.insertRow();
    tr.dataset.motor = i + 1;
    const cell = () => tr.insertCell();
    cell().textContent = 'motor ' + (i + 1);
    cell().className = 'now';
    for (const [name, value, range] of [['kp', m.kp, m.kp_range], ['kd', m.kd, m.kd_range]]) {
      const input = document.createElement('input');
      Object.assign(input, { type: 'number', step: 'any', value, min: range[0], max: range[1] });
      input.className = name;
      cell().appendChild(input);
    }
    cell().textContent = [m.kp_range, m.kd_range].map(
      (r) => r.map((v) => +v.toPrecision(4)).join('–')).join(', ');
    const apply = document.createElement('button');
    apply.className = 'apply';
    apply.textContent = 'Apply';
    apply.addEventListener('click', () => control({ cmd: 'gains', motor: i + 1,
      kp: Number(tr.querySelector('.kp').value), kd: Number(tr.querySelector('.kd').value) }));
    cell().appendChild(apply);
  });
  stepPlot = plot($('step-plot'), 'step response (rad, s since the step)', [TARGET, COMMAND,
                                                                             MEASURED], 160);
  plots.pop();  // not one of the live plots: it fills during a step only
  $('step-response').addEventListener('click', stepResponse);
}

function drawGains(status) {
  const rows = $('gains-table')?.tBodies[0].rows;
  if (!rows) return;
  (status.motors || []).forEach((m, i) => {
    if (rows[i]) setText(rows[i].cells[1], fmt(m.kp, 2) + ', ' + fmt(m.kd, 3));
  });
}

// New samples of a step under way, plotted against the step's own time.
function collectStep(samples) {
  if (step.since == null) return;
  step.samples.push(...samples.filter((x) => x.t >= step.since));
  const a = step.axis;
  // Time 0: the first sample whose target has stepped (the click's time until then).
  const stepped = step.samples.find((x) => Math.abs((x.target?.[a] ?? step.from) - step.from) >
                                            step.size / 2);
  const t0 = stepped ? stepped.t : step.since + 0.2;
  stepPlot.setData([step.samples.map((x) => x.t - t0), ...['target', 'cmd', 'meas'].map(
    (key) => step.samples.map((x) => x[key]?.[a] ?? null))]);
  step.points = step.samples.length;
}

const wait = (s) => new Promise((done) => setTimeout(done, 1000 * s));

// A step of the chosen size in one axis from the current target, held, then back; the plot shows
// the target, the shaped command and the measured pose (how far it overshoots, how fast it
// settles: what kp and kd change).
async function stepResponse() {
  if (step.active || !view.status) return;
  const axis = Number($('step-axis').value), size = Number($('step-size').value);
  const hold = Number($('step-hold').value);
  const from = (view.status.rpy_target ?? view.status.rpy_meas).map((v) => v ?? 0);
  const to = from.slice();
  to[axis] += size;
  Object.assign(step, { active: true, axis, samples: [], points: 0, done: false,
    from: from[axis], size,
    since: view.samples.length ? view.samples[view.samples.length - 1].t - 0.2 : null });
  setText($('step-note'), 'stepping ' + AXES[axis] + ' by ' + size + ' rad…');
  const out = await control({ cmd: 'set', rpy: to });
  if (out.answer.ok) {
    await wait(hold);
    await control({ cmd: 'set', rpy: from });
    await wait(hold);
  }
  const meas = step.samples.map((x) => x.meas?.[axis]).filter((v) => v != null);
  const peak = meas.length ? Math.max(...meas.map((v) => (v - from[axis]) / size)) : NaN;
  setText($('step-note'), out.answer.ok
    ? AXES[axis] + ' step of ' + size + ' rad: the measured pose peaked at ' +
      (100 * peak).toFixed(0) + ' % of it (' + step.points + ' samples)'
    : 'no step: ' + out.answer.error);
  step.since = null;
  step.active = false;
  step.done = true;
}

// --- replay ----------------------------------------------------------------------------------
async function setupReplay() {
  $('replay').hidden = false;
  $('control').hidden = true;
  const summary = await getJson('/api/replay');
  view.replay = summary;
  $('replay-file').textContent = summary.file + ', ' + summary.rows + ' rows';
  const s = summary.series;
  const col = (name) => s[name] ?? summary.t.map(() => null);
  axisPlots.forEach((p, a) => p.setData([summary.t, col('rpy_cmd_' + AXES[a]),
    col('rpy_target_' + AXES[a]), col('rpy_meas_' + AXES[a])]));
  motorPlots.forEach((p, m) => p.setData([summary.t, col('cmd_position' + (m + 1)),
                                          col('position' + (m + 1))]));
  torquePlot.setData([summary.t, ...[1, 2, 3].map((m) => col('torque' + m))]);
  const slider = $('replay-slider');
  slider.max = summary.rows - 1;
  const show = async (i) => {
    const row = await getJson('/api/replay/row?i=' + i);
    view.status = row;
    const t = typeof row.t === 'number' ? row.t : null;
    $('replay-time').textContent = 'row ' + i + (t == null ? '' : ', t ' + (t - summary.t0).toFixed(3) + ' s');
    drawStatus(row);
    drawPose(row.pose);
    const k = summary.row_of.findIndex((r) => r >= i);
    if (k >= 0) plots.slice(0, 6).forEach((p) => p.setCursor({
      left: p.valToPos(summary.t[k], 'x'), top: 10 }));
  };
  slider.addEventListener('input', () => show(Number(slider.value)));
  const f = summary.fault;
  const at = f ? 't ' + f.t.toFixed(3) + ' s (row ' + f.row + ')' : '';
  $('replay-summary').textContent = !f ? 'no fault in this file'
    : f.kind === 'latched' ? 'fault ' + f.name + ' latched at ' + at
    : f.kind === 'state' ? 'the wrist is in fault from ' + at + '; this file does not name the fault'
    : 'a flight-recorder dump ends in the cycle before its fault latched: ' + at +
      '; the daemon\'s log and status name the fault';
  const first = f ? f.row : 0;
  if (f) {
    const go = $('replay-fault');
    go.hidden = false;
    go.addEventListener('click', () => { slider.value = f.row; show(f.row); });
  }
  slider.value = first;
  await show(first);
}

async function start() {
  view.info = await getJson('/api/info');
  $('mode').textContent = view.info.mode === 'live'
    ? (view.info.control ? 'live · control' : 'live · read-only') : 'replay';
  makePlots();
  wrist = new Wrist3D($('wrist'), view.info.geometry);
  setupControl();
  if (view.info.mode === 'replay') await setupReplay(); else poll();
  document.body.dataset.ready = 'true';
}
start();
