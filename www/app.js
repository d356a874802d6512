// Control Playground page: forms generated from the core's catalogue, runs in Web Workers,
// live plotters-canvas charts drawn by the same wasm module on this thread. Three modes share
// the charts: a single run (with runs the student keeps drawn under it), an experiment (a
// paper's comparison: its variants overlaid, the summary beside the paper's numbers) and
// tuning (PSO or Nelder–Mead over a pool of workers).
import init, { robot_picture, catalog, validate, experiments, experiment_jobs, experiment_tuning, experiment_report, experiment_csv, Charts, BarChart, ConvergenceChart, LineChart, WebTuner, palette } from './pkg/control_playground.js';
import { renderClaims, claimsLine, computeReport, computeSweep, drawSweep, claimsByPaper } from './claims.js';
import { drawRobot, sizeRobot } from './robot.js';
import { Form } from './form.js';
import { Pool } from './pool.js';
import { SharePanel } from './share.js';
import { renderCards } from './start.js';
import { readLink, writeLink } from './link.js';
import { Session, experimentLine } from './session.js';

// Compiled once here and handed to every worker (see worker.js).
const WASM_URL = new URL('./pkg/control_playground_bg.wasm', import.meta.url);
const wasmModule = await WebAssembly.compileStreaming(fetch(WASM_URL)).catch(async () => WebAssembly.compile(await (await fetch(WASM_URL)).arrayBuffer()));
const wasm = await init({ module_or_path: wasmModule });
const CAT = catalog();
const EXPS = experiments();
const COLORS = palette();
const $ = (id) => document.getElementById(id);
// What the link asks for (link.js): every part it cannot take is an error naming its field.
const link = readLink(location.search, CAT, EXPS);
const embed = link.flags.embed;
if (embed) document.body.classList.add('embed');

// Exposed for the end-to-end tests and for curious students (open the console).
const app = (window.__app = { frameTimes: [], frameStarts: [], liveDrawMs: 0, summary: null, json: null, error: null, urlErrors: [...link.errors], experiment: null, tune: null });

// The page's one activity at a time and its status line (www/session.js): `app.state` reads
// it, the tests wait on it.
const session = new Session();
Object.defineProperty(app, 'state', { get: () => session.state, enumerable: true });
const showStatus = () => { $('status').textContent = session.line; };
/** A progress line of the activity `token` (ignored once it has ended or been stopped). */
const say = (line, token) => { if (session.say(line, token)) showStatus(); };
/** The activity `token` ended `how` (www/session.js ENDS) with its last line. */
const finish = (how, line, token) => { if (session.end(how, line, token)) showStatus(); };
/** A remark while idle. */
const note = (line) => { if (session.note(line)) showStatus(); };

const byId = (list, id) => list.find((e) => e.id === id);
const controllersFor = (plant) => CAT.controllers.filter((c) => c.plants.includes(plant));
const MAX_KEPT = 8;
// Workers for experiments and tuning: one per core, at most 4 (more only contend).
const hw = Math.max(1, Math.min(navigator.hardwareConcurrency || 2, 8));
const POOL_SIZE = link.workers ?? Math.min(hw, 4);

// ---------- selection and test hooks from the link ----------
const sel = { ...link.sel };
let experimentId = link.experiment;
// Test hook (end-to-end tests only): the next single run panics inside wasm at this control
// step, so that the crash report and the recovery can be checked.
let debugPanicAt = link.debug.panicAt;
// Test hook (end-to-end tests only): the next single run's worker is held up 30 ms inside the
// timed window of this control step, as a garbage collection would hold it.
let debugPauseAt = link.debug.pauseAt;
// Test hook (end-to-end tests only): the next single run's worker dies of an uncaught error at
// this control step.
let debugDieAt = link.debug.dieAt;
// Test hook (end-to-end tests only): single runs time every solve by the wall clock, never
// by the calibrated model — so that readings below the clock's resolution occur and their
// drawing can be checked.
const debugWallClock = link.flags.debug_wall_clock;
// Test hook: downloads by posted parts, as where the browser has no private file system.
const debugExportByMessage = link.flags.debug_export_by_message;
let urlOverrides = new Map(link.overrides);

// ---------- form ----------
const form = new Form(CAT, $('params'), () => { updateUrl(); syncTrainPanel(); });
// Share: the page's link and an <iframe> code for a course page (share.js).
const share = new SharePanel($, () => linkFor(), () => (experimentId ? byId(EXPS, experimentId).title
  : [byId(CAT.plants, sel.plant), byId(CAT.controllers, sel.controller), byId(CAT.scenarios, sel.scenario)].map((e) => e.name).join(', ')));
function buildForm() {
  form.build(sel, urlOverrides);
  const pe = byId(CAT.plants, sel.plant);
  $('paper').textContent = `${pe.paper} — ${pe.equations}`;
  // An experiment's overrides (and its `search.` ones) are checked against its own variants
  // when it runs (experiment_jobs names the variant a key does not fit), not against this form.
  if (!experimentId) app.urlErrors.push(...form.unknown);
  fillExtraKinds();
  buildTunePanel();
  syncTrainPanel();
}

function config() {
  return { plant: sel.plant, controller: sel.controller, scenario: sel.scenario, set: form.overrides() };
}

function linkFor(extra = {}) {
  const chart = $('extra-kind').value && $('extra-kind').value !== defaultExtra() ? $('extra-kind').value : null;
  return location.pathname + (experimentId
    ? writeLink({ experiment: experimentId, expSet: expOverrides().set, chart, embed, extra })
    : writeLink({ config: config(), tune: $('tune-panel').open ? tuneUrl() : null, chart, embed, extra }));
}

function updateUrl() {
  history.replaceState(null, '', linkFor());
  share.refresh();
}

function fillSelect(el, items, value) {
  el.replaceChildren(...items.map((i) => new Option(i.name, i.id)));
  el.value = value;
}

function onSelect() {
  sel.plant = $('plant').value;
  const ctrls = controllersFor(sel.plant);
  fillSelect($('controller'), ctrls, ctrls.some((c) => c.id === $('controller').value) ? $('controller').value : ctrls[0].id);
  sel.controller = $('controller').value;
  sel.scenario = $('scenario').value;
  urlOverrides = new Map();
  buildForm();
  updateUrl();
}

// ---------- errors ----------
function showError(err) {
  const box = $('error');
  if (!err) { box.hidden = true; box.textContent = ''; app.error = null; return; }
  box.hidden = false;
  box.textContent = `${err.field}: ${err.message}`;
  form.mark(err);
  app.error = err;
}
// An error ends (or prevents) what was asked: the status line says so instead of keeping the
// last progress ("Running 2 runs…").
function fail(err) {
  showError(err);
  const line = `Not running: error in ${err.field} (the message is above)`;
  if (!session.end('failed', line)) session.refuse(line);
  showStatus();
}
const errorOf = (e) => (e && typeof e === 'object' && 'field' in e ? { field: e.field, message: e.message } : { field: 'internal', message: String(e && e.message ? e.message : e) });

// ---------- workers ----------
const main = new Pool(wasmModule, 1, 'main'); // single runs and the tuner's best run
const pool = new Pool(wasmModule, POOL_SIZE, 'pool'); // experiment variants and tuning candidates
// A download is a file the worker wrote in the origin's private file system, or, where there
// is none, parts posted one by one (worker.js: exportRun), joined into a Blob here.
let exportParts = [];
main.onExport = async (m) => {
  if (m.type === 'export-part') { exportParts.push(new Blob([m.text])); return; }
  const parts = exportParts;
  exportParts = [];
  if (m.aborted) return;
  if (m.error) { showError(m.error); return; }
  const name = `${runConfig.plant}-${runConfig.controller}-${runConfig.scenario}.${m.format}`;
  let data = parts;
  if (m.file) {
    try { data = await (await (await navigator.storage.getDirectory()).getFileHandle(m.file)).getFile(); } catch (err) {
      showError({ field: 'export', message: `could not read the file written (${err.message})` });
      return;
    }
  }
  app.exported = { format: m.format, parts: m.parts, file: !!m.file, bytes: m.file ? m.bytes : parts.reduce((n, b) => n + b.size, 0) };
  // Without a file, a Blob this large cannot be read back (Chromium: 700 MB could not, 400 MB
  // could) and the browser would cancel the download without a word: say so instead.
  if (!m.file && app.exported.bytes > 400 * 2 ** 20) {
    showError({ field: 'export', message: `this run's ${m.format.toUpperCase()} is ${(app.exported.bytes / 2 ** 20).toFixed(0)} MB, more than this browser can save without a private file system (OPFS); the CLI's run command prints the same text` });
    return;
  }
  download(name, data, m.format === 'csv' ? 'text/csv' : 'application/json');
};

// ---------- charts and their layers ----------
const CHART_IDS = ['chart-angles', 'chart-inputs', 'chart-solve', 'chart-extra'];
const charts = new Charts(...CHART_IDS);
// What the solve-time chart last drew (values, below-resolution markers, legend).
app.solveDrawn = () => charts.solve_drawn();
// A full redraw at the canvases' present size, timed (e2e: a long run's charts stay usable).
app.redrawMs = () => { const t = performance.now(); sizeCharts(); drawCharts(true); return performance.now() - t; };
// Layers on the charts: {id, label, color, kind: 'current' | 'kept' | 'variant' | 'tune', plant, visible}.
let layers = [];
let drawPending = false;
let signalsSeen = false;
let meta = null, runConfig = null;
// The current run's states and references for the robot drawing: the last sample (drawn
// live) and at most ROBOT_KEPT evenly spaced ones for the replay, which shows any run in
// about 10 s (~600 frames); every other kept sample is dropped and the stride doubled when
// full, so memory stays bounded however long the run (an hour at 1 kHz is 3.6 M samples).
const ROBOT_KEPT = 8192;
const track = {
  clear() { this.t = []; this.rows = []; this.stride = 1; this.seen = 0; this.last = [null, null]; },
  push(b) {
    const n = b.t.length;
    const row = (i) => [b.state.map((c) => c[i]), b.reference.map((c) => c[i])];
    for (let i = 0; i < n; i++, this.seen++) {
      if (this.seen % this.stride) continue;
      this.t.push(b.t[i]);
      this.rows.push(row(i));
      if (this.t.length >= ROBOT_KEPT) {
        this.t = this.t.filter((_, j) => j % 2 === 0);
        this.rows = this.rows.filter((_, j) => j % 2 === 0);
        this.stride *= 2;
      }
    }
    if (n) this.last = row(n - 1);
  },
  /** The last kept sample at or before time t. */
  at(t) {
    let lo = 0, hi = this.t.length - 1;
    if (hi < 0) return [null, null];
    while (lo < hi) {
      const mid = (lo + hi + 1) >> 1;
      if (this.t[mid] <= t) lo = mid; else hi = mid - 1;
    }
    return this.rows[lo];
  },
};
track.clear();
let samples = 0;

// Each chart's key, drawn under it from the chart model (Charts.keys: what the chart shows
// besides the runs, which the shared legend above the charts keys). Redrawn only on change.
const KEY_LISTS = { angles: 'keys-angles', inputs: 'keys-inputs', solve: 'keys-solve', extra: 'keys-extra' };
const shownKeys = {};
function drawCharts(force) {
  charts.draw(force);
  const keys = charts.keys();
  app.keys = keys;
  for (const [k, id] of Object.entries(KEY_LISTS)) {
    const text = JSON.stringify(keys[k]);
    if (shownKeys[k] === text) continue;
    shownKeys[k] = text;
    $(id).replaceChildren(...keys[k].map((key) => {
      const li = document.createElement('li');
      const mark = Object.assign(document.createElement('span'), { className: `mark ${key.mark}` });
      mark.style.setProperty('--c', key.color);
      mark.setAttribute('aria-hidden', 'true');
      li.append(mark, document.createTextNode(key.label));
      return li;
    }));
  }
}

function sizeCanvas(c) {
  const dpr = window.devicePixelRatio || 1;
  c.width = Math.max(200, Math.round(c.clientWidth * dpr));
  c.height = Math.max(100, Math.round(c.clientHeight * dpr));
}
const sizeCharts = () => { for (const id of [...CHART_IDS, 'chart-convergence']) sizeCanvas($(id)); sizeRobot($('robot')); };

// While a run streams on a machine of two cores or fewer, the charts redraw at most every
// LIVE_DRAW_MS: each repaint is CPU the worker does not get, and the solve times it measures
// would be the page's (docs/benchmarks.md). Outside a run every draw is at once.
const LIVE_DRAW_MS = (navigator.hardwareConcurrency || 2) <= 2 ? 100 : 0;
app.liveDrawMs = LIVE_DRAW_MS;
let streaming = false, lastDraw = 0, drawTimer = null;
const drawFrame = () => requestAnimationFrame(() => {
  drawPending = false;
  const t = (lastDraw = performance.now());
  try { drawCharts(false); } catch (err) { showError(errorOf(err)); }
  if (samples && meta) drawRobot($('robot'), meta, ...track.last);
  app.frameTimes.push(performance.now() - t);
  if (streaming) app.frameStarts.push(t);
});
function scheduleDraw() {
  if (drawPending) return;
  drawPending = true;
  const wait = streaming ? Math.max(0, lastDraw + LIVE_DRAW_MS - performance.now()) : 0;
  if (wait > 0) drawTimer = setTimeout(() => { drawTimer = null; drawFrame(); }, wait);
  else drawFrame();
}

function freeColor(preferred) {
  const used = new Set(layers.map((l) => l.color));
  if (!used.has(preferred)) return preferred;
  for (let i = 0; i < COLORS.length; i++) if (!used.has(i)) return i;
  return preferred;
}

// Legend order: kept runs first, then the run(s) of now in their own order (variants as the
// experiment lists them, whichever finished setting up first).
const RANK = { kept: 0, current: 1, tune: 1, variant: 1 };
function addLayer(m, label, kind, color, order = 0) {
  const c = kind === 'variant' ? color : freeColor(color);
  const id = charts.add_layer(m, label, c);
  const l = { id, label, color: c, kind, plant: m.plant, visible: true, order };
  layers.push(l);
  layers.sort((a, b) => RANK[a.kind] - RANK[b.kind] || a.order - b.order);
  renderLegend();
  return l;
}

function removeLayers(pred) {
  for (const l of layers.filter(pred)) charts.remove(l.id);
  layers = layers.filter((l) => !pred(l));
  renderLegend();
  scheduleDraw();
}

function setVisible(l, on) {
  l.visible = on;
  charts.set_visible(l.id, on);
  renderLegend();
  scheduleDraw();
}

function renderLegend() {
  app.layers = layers.map((l) => ({ label: l.label, kind: l.kind, visible: l.visible, samples: charts.len(l.id) }));
  const ul = $('legend');
  ul.replaceChildren();
  // Runs of another plant have other joints: they stay listed but are not drawn.
  const plant = experimentId ? byId(EXPS, experimentId).variants[0].plant : sel.plant;
  for (const l of layers) {
    const other = l.plant !== plant;
    if (other && l.visible) { l.visible = false; charts.set_visible(l.id, false); }
    const li = document.createElement('li');
    li.dataset.kind = l.kind;
    const cb = Object.assign(document.createElement('input'), { type: 'checkbox', checked: l.visible, disabled: other });
    cb.setAttribute('aria-label', `show ${l.label}`);
    cb.addEventListener('change', () => setVisible(l, cb.checked));
    const sw = Object.assign(document.createElement('span'), { className: 'swatch' });
    sw.style.background = COLORS[l.color % COLORS.length];
    const name = Object.assign(document.createElement('span'), { className: 'label', textContent: l.label + (other ? ` (${l.plant}: hidden)` : '') });
    const lab = document.createElement('label');
    lab.append(cb, sw, name);
    li.append(lab);
    if (l.kind === 'kept') {
      const x = Object.assign(document.createElement('button'), { type: 'button', className: 'remove', textContent: '×', title: 'remove this kept run' });
      x.addEventListener('click', () => removeLayers((o) => o === l));
      li.append(x);
    }
    ul.append(li);
  }
  ul.hidden = layers.length < 2;
  $('clear').disabled = !layers.some((l) => l.kind === 'kept') || app.state === 'running';
  $('keep').disabled = !(layers.some((l) => l.kind === 'current') && ['done', 'stopped'].includes(app.state) && layers.filter((l) => l.kind === 'kept').length < MAX_KEPT);
}

// The fourth chart: which kinds suit this plant, controller or experiment.
function extraKinds() {
  const kinds = [['phase', 'phase plane θ–θ̇']];
  const plantIds = experimentId ? byId(EXPS, experimentId).variants.map((v) => v.plant) : [sel.plant];
  if (plantIds.some((p) => byId(CAT.plants, p).has_tip)) kinds.push(['xy', 'tip path x–y']);
  // Controllers name their signals when they run: offered once a run has reported some.
  // An experiment that asks for them offers them from the start.
  const expSignals = experimentId && (byId(EXPS, experimentId).charts || []).includes('signals');
  if (signalsSeen || expSignals || link.chart === 'signals') kinds.push(['signals', 'controller signals']);
  // Where the inputs are not the torques (volts, pressures), the commands get a chart too.
  if (plantIds.some((p) => byId(CAT.plants, p).inputs.some((i) => i.unit !== 'N·m'))) kinds.push(['commands', 'actuator commands']);
  kinds.push(['none', 'none']);
  return kinds;
}
function defaultExtra() {
  if (experimentId) return (byId(EXPS, experimentId).charts || [])[0] || 'phase';
  const k = extraKinds().map((x) => x[0]);
  return k.includes('xy') && sel.scenario === 'line' ? 'xy' : 'phase';
}
function fillExtraKinds() {
  const el = $('extra-kind');
  const want = link.chart && !el.dataset.touched ? link.chart : el.value;
  el.replaceChildren(...extraKinds().map(([v, t]) => new Option(t, v)));
  el.value = extraKinds().some(([v]) => v === want) ? want : defaultExtra();
  setExtra();
}
function setExtra() {
  const kind = $('extra-kind').value;
  charts.set_extra(kind);
  $('chart-extra').hidden = kind === 'none';
  $('extra-note').textContent = { phase: 'each joint’s angle against its rate', xy: 'dashed: the reference path', signals: 'values the controller reports at every step', commands: 'what the controller sent each actuator, after its limits (the torque chart shows what they produced)', none: '' }[kind] || '';
  scheduleDraw();
}

// The note under the solve-time chart: how its times were measured and why that way (the
// worker times each solve by the wall clock only where one spans ten or more of the page's
// clock ticks; a page that is not cross-origin isolated has ~100 µs ticks).
function timingNote(meta, clock) {
  const res = clock.resolutionUs.toPrecision(2);
  let why;
  if (meta.timing_short.startsWith('deterministic')) why = 'sim.timing=iterations asked for the deterministic clock: the same times on every machine';
  else if (clock.quick) why = 'this run was asked for the clock without a calibration (a tuner\'s best run so far, drawn for its path; or the debug_wall_clock link hook)';
  else if (meta.timing_short.startsWith('wall clock')) why = `one solve (~${clock.solveUs.toPrecision(2)} µs) spans ten or more of this page's ${res} µs clock ticks, so each is timed by the clock`;
  else if (!clock.isolated) why = `this page is not cross-origin isolated (in an iframe of another site, say), so its clock ticks only every ${res} µs: each solve is charged by a model calibrated on this machine`;
  else why = `one solve (~${clock.solveUs.toPrecision(2)} µs) is shorter than ten of this page's ${res} µs clock ticks, so each is charged by a model calibrated on this machine`;
  return `Solve time: ${meta.timing}. Why: ${why}.`;
}

// ---------- single runs ----------
function onRunMessage(m) {
  if (m.type === 'meta') {
    meta = m.meta;
    if (meta.signals.length && !signalsSeen) { signalsSeen = true; fillExtraKinds(); }
    removeLayers((l) => l.kind === 'current' || l.kind === 'variant' || l.kind === 'tune');
    const label = `${runConfig.controller} on ${runConfig.scenario}` + (runConfig.set.length ? ` (${runConfig.set.map(([k, v]) => `${k}=${v}`).join(', ')})` : '');
    addLayer(meta, label, 'current', 0);
    charts.set_log($('logscale').checked);
    $('timing-note').textContent = timingNote(meta, m.clock);
    app.clock = m.clock;
    return;
  }
  if (m.type === 'batch') {
    const cur = layers.find((l) => l.kind === 'current');
    if (cur) charts.append(cur.id, m.batch);
    const b = m.batch;
    if (b.t.length) {
      track.push(b);
      samples += b.t.length;
    }
    $('progress-fill').style.width = `${(100 * m.progress).toFixed(1)}%`;
    say(`t = ${m.simTime.toFixed(2)} s · ${m.rtf >= 10 ? m.rtf.toFixed(0) : m.rtf.toFixed(1)}× real time`, runToken);
    app.rtf = m.rtf;
    scheduleDraw();
  }
}

function onRunEnd(m) {
  if (m.type === 'error') {
    fail(m.error);
    setIdle();
    return;
  }
  if (m.type === 'stopped') {
    // Stopped before the first sample (the controller was still being built).
    finish('stopped', 'Stopped before the run started', runToken);
    setIdle();
    return;
  }
  app.summary = m.summary;
  // Memory: the worker's wasm (the run's record: every sample), this page's wasm (the charts:
  // a fixed decimation per series) and its JS heap (Chromium only), for the e2e check.
  app.memory = { samples, worker: m.memoryBytes, page: wasm.memory.buffer.byteLength, heap: performance.memory ? performance.memory.usedJSHeapSize : null };
  const st = m.summary.status;
  finish(m.stopped ? 'stopped' : 'done', m.stopped ? `Stopped at t = ${(Math.max(0, samples - 1) * meta.control_period).toFixed(2)} s`
    : st.diverged ? `Diverged at t = ${st.t.toFixed(3)} s: ${st.reason}` : `Finished · ${app.rtf ? app.rtf.toFixed(0) : '?'}× real time`, runToken);
  if (st.diverged) showError({ field: 'simulation', message: `diverged at t = ${st.t.toFixed(3)} s: ${st.reason}` });
  if (m.summary.clock_scale) $('timing-note').textContent += ` — ×${m.summary.clock_scale.toPrecision(3)} of the calibration by the end`;
  renderMetrics(m.summary);
  renderZn([m.summary.params]);
  $('results').hidden = false;
  $('share').href = linkFor({ autorun: '1' });
  drawCharts(true);
  setIdle();
}

function setIdle() {
  streaming = false;
  // A run's last samples are drawn at the next frame, not at the throttle's next turn.
  if (drawTimer !== null) {
    clearTimeout(drawTimer);
    drawTimer = null;
    drawFrame();
  }
  $('run').disabled = false;
  $('stop').disabled = true;
  $('tune-start').disabled = false;
  renderLegend();
}

/** Begin activity `state` (www/session.js ACTIVITIES) with its first line; its token. */
function busyUi(state, line) {
  showError(null);
  const token = session.begin(state, line);
  showStatus();
  app.runCount = session.count; // lets a test tell this run's end from the last one's
  $('run').disabled = true;
  $('stop').disabled = false;
  $('tune-start').disabled = true;
  $('keep').disabled = true;
  streaming = true;
  app.error = null;
  app.frameTimes = [];
  app.frameStarts = [];
  $('progress-fill').style.width = '0%';
  return token;
}

// ---------- claims: the scoreboard (?claims=1) and a claim's sweep (?sweep=ID) ----------
const boardMode = link.flags.claims;
// `paper=N` limits the scoreboard to one paper (a course page embeds one paper's claims).
const boardPaper = link.paper;
const onBoard = (p) => boardPaper === null || p === boardPaper;
const sweepId = link.sweep;
const sweepGrid = link.grid ?? 9;
let boardStop = false;
const boardDone = new Map(); // claim id → evaluated claim
function showBoard() {
  const box = $('board-papers');
  box.replaceChildren();
  const all = [];
  for (const [p, list] of claimsByPaper(EXPS)) {
    if (!onBoard(p)) continue;
    const sec = Object.assign(document.createElement('section'), { className: 'board-paper' });
    sec.dataset.paper = String(p);
    const paperName = (EXPS.find((e) => e.id.startsWith(`paper${p}-`)) || {}).paper || `Paper ${p}`;
    sec.append(Object.assign(document.createElement('h3'), { textContent: paperName }));
    const rows = list.map(({ claim }) => boardDone.get(claim.id) || { ...claim, verdict: 'pending', ours: null, reason: null });
    all.push(...rows);
    if (!rows.length) {
      sec.append(Object.assign(document.createElement('p'), { className: 'hint', textContent: 'No claims of this paper are registered yet.' }));
    } else {
      const done = rows.filter((r) => r.verdict !== 'pending');
      sec.append(Object.assign(document.createElement('p'), { className: 'hint', textContent: done.length ? claimsLine(done) + (done.length < rows.length ? ` (${rows.length - done.length} not computed yet)` : '') : `${rows.length} claims, not computed yet` }));
      // Wide tables scroll sideways: focusable, so a keyboard can scroll them too.
      const wrap = Object.assign(document.createElement('div'), { className: 'scroll', tabIndex: 0 });
      wrap.setAttribute('role', 'region');
      wrap.setAttribute('aria-label', `claims of paper ${p}`);
      const t = Object.assign(document.createElement('table'), { className: 'claims' });
      renderClaims(t, rows);
      wrap.append(t);
      sec.append(wrap);
    }
    box.append(sec);
  }
  const done = all.filter((r) => r.verdict !== 'pending');
  $('board-line').textContent = done.length ? `All papers: ${claimsLine(done)}` : `${all.length} claims registered`;
}
async function runBoard() {
  const tok = busyUi('claims', 'Computing the claims…');
  boardStop = false;
  pool.resize(POOL_SIZE);
  const t0 = performance.now();
  const withClaims = EXPS.filter((e) => (e.claims || []).length && onBoard(Number((/^paper(\d)/.exec(e.id) || [])[1])));
  for (const [i, e] of withClaims.entries()) {
    let rep;
    try {
      rep = await computeReport(pool, e.id, [], () => boardStop, (what) => {
        say(`Computing ${e.id} (${i + 1} of ${withClaims.length}): ${what} on ${POOL_SIZE} workers…`, tok);
      });
    } catch (err) { fail(errorOf(err)); setIdle(); return; }
    if (!rep) { finish('stopped', `Stopped after ${i} of ${withClaims.length} experiments`, tok); setIdle(); return; }
    for (const c of rep.claims) boardDone.set(c.id, c);
    $('progress-fill').style.width = `${((100 * (i + 1)) / withClaims.length).toFixed(1)}%`;
    showBoard();
  }
  app.claims = [...boardDone.values()];
  finish('done', `Finished: ${withClaims.length} experiments in ${((performance.now() - t0) / 1000).toFixed(1)} s`, tok);
  setIdle();
}
async function runSweepView() {
  const tok = busyUi('sweep', 'Sweeping…');
  boardStop = false;
  pool.resize(POOL_SIZE);
  const t0 = performance.now();
  let g;
  try {
    g = await computeSweep(pool, sweepId, sweepGrid, [], () => boardStop, (done, total) => {
      say(`Sweeping: ${done} of ${total} cells on ${POOL_SIZE} workers…`, tok);
      $('progress-fill').style.width = `${((100 * done) / total).toFixed(1)}%`;
    });
  } catch (err) { fail(errorOf(err)); setIdle(); return; }
  if (!g) { finish('stopped', 'Stopped: the sweep is incomplete', tok); setIdle(); return; }
  app.sweep = g;
  sizeCanvas($('chart-sweep'));
  drawSweep('chart-sweep', g);
  const errs = $('sweep-errors');
  errs.replaceChildren(...g.errors.map((e) => Object.assign(document.createElement('li'), { textContent: `${e.set.map(([k, v]) => `${k}=${v}`).join(', ')}: ${e.error}` })));
  const n = g.holds.flat().filter(Boolean).length;
  finish('done', `Finished: holds in ${n} of ${g.holds.flat().length} cells (${((performance.now() - t0) / 1000).toFixed(1)} s)`, tok);
  setIdle();
}
function showClaimsMode() {
  if (!boardMode && sweepId === null) return;
  document.body.classList.add('claims-mode');
  for (const id of ['controls', 'legend']) $(id).hidden = true;
  document.querySelector('.stage').hidden = true;
  if (boardMode) { $('claims-board').hidden = false; showBoard(); return; }
  $('sweep-view').hidden = false;
  const hit = EXPS.flatMap((e) => (e.claims || []).map((c) => [e, c])).find(([, c]) => c.id === sweepId);
  if (!hit) { app.urlErrors.push({ field: 'sweep', message: `unknown claim '${sweepId}'` }); return; }
  const [e, c] = hit;
  $('sweep-title').textContent = `Sweep of ${c.id}`;
  $('sweep-statement').textContent = `${c.source}: ${c.statement} — paper: ${c.paper_text}`;
  $('sweep-axes').textContent = c.sweep.length ? c.sweep.map((a) => `${a.key} from ${a.lo} to ${a.hi}${a.log ? ' (log)' : ''}: ${a.why}`).join(' · ') : 'This claim declares no parameters to sweep.';
  if (!c.sweep.length) app.urlErrors.push({ field: 'sweep', message: `'${c.id}' declares no unstated parameters to sweep` });
  $('sweep-experiment').href = `${location.pathname}?experiment=${e.id}`;
}
$('sweep-json').addEventListener('click', () => app.sweep && download(`${app.sweep.claim}.sweep.json`, JSON.stringify(app.sweep), 'application/json'));

/** The token of the single run on the main worker (its messages and end carry no other). */
let runToken = 0;
function run() {
  if (sweepId !== null) { runSweepView(); return; }
  if (boardMode) { runBoard(); return; }
  if (experimentId) { runExperiment(); return; }
  showError(null);
  const bad = form.firstInvalid();
  if (bad) { fail(bad); return; }
  const cfg = config();
  if (needsNetwork()) {
    // Paper 4's learned model: train its network in the worker first (with progress, and
    // stoppable), unless one trained on these settings, or loaded, is at hand.
    const key = trainKey(cfg);
    if (!learned || (learned.key !== 'loaded' && learned.key !== key)) { train(cfg, key, true); return; }
    cfg.learned = learned.net;
  }
  const err = validate(cfg);
  if (err) { fail(err); return; }
  runConfig = cfg;
  track.clear(); samples = 0;
  $('results').hidden = true;
  $('zn').hidden = true;
  runToken = busyUi('running', 'Starting…');
  app.summary = null;
  const msg = { type: 'run', config: cfg };
  if (Number.isInteger(debugPanicAt)) { msg.panicAt = debugPanicAt; debugPanicAt = null; }
  if (Number.isInteger(debugPauseAt)) { msg.pauseAt = debugPauseAt; debugPauseAt = null; }
  if (Number.isInteger(debugDieAt)) { msg.dieAt = debugDieAt; debugDieAt = null; }
  if (debugWallClock) msg.quick = true;
  main.submit(msg, onRunMessage).then(onRunEnd);
}

function stop() {
  if (!session.stop('Stopping…')) return;
  showStatus();
  if (app.state === 'claims' || app.state === 'sweep') { boardStop = true; pool.stopNow(); return; }
  if (app.state === 'tuning') { stopTune(); return; }
  // A run or an experiment's variants are stopped once no worker simulates any more (each
  // stops within 32 control steps, or at the end of its slice); the summary over what they
  // simulated follows (a summary that came first has ended the activity: nothing changes).
  const token = session.count;
  const ended = () => { if (session.halted('Stopped · summarising what was simulated…', token)) showStatus(); };
  if (app.state === 'experiment') {
    // A search's candidate runs cannot be cut short usefully: end them.
    if (app.expPhase === 'search') { expStop = true; pool.stopNow(); } else pool.stopGracefully().then(ended);
    return;
  }
  main.stopGracefully().then(ended);
}

function keep() {
  const cur = layers.find((l) => l.kind === 'current');
  if (!cur) return;
  const n = layers.filter((l) => l.kind === 'kept').length + 1;
  cur.kind = 'kept';
  cur.order = n;
  cur.label = `#${n} ${cur.label}`;
  charts.set_label(cur.id, cur.label);
  renderLegend();
  scheduleDraw();
  note(`Kept as ${cur.label}: the next run is drawn beside it`);
}

// ---------- paper 4's learned model (section 3.4) ----------
// The network a run with controller.model=learned uses: trained in the main worker on the
// form's settings (its key: the plant and the plant.*, model.*, controller.nn_* and
// controller.id_* overrides it was trained with) or loaded from a weights file (key 'loaded').
let learned = null; // {key, weights: the file's text, net: its `learned` member, curve}
const needsNetwork = () => sel.controller === 'mpc-linear' && form.value('controller.model') === 'learned';
function trainKey(cfg) {
  return JSON.stringify([cfg.plant, cfg.set.filter(([k]) => /^(plant|model)\.|^controller\.(nn_|id_)/.test(k))]);
}
function syncTrainPanel() {
  $('train-results').hidden = !needsNetwork() || experimentId != null;
}
const rmsDeg = (mse) => (Math.sqrt(mse) * 180) / Math.PI;
function drawTrainChart(curve, maxEpochs) {
  sizeCanvas($('chart-train'));
  const x = curve.map((e) => e.epoch);
  const best = curve.reduce((b, e) => (!b || e.validation_mse < b.validation_mse ? e : b), null);
  new LineChart('chart-train').draw({
    title: `Training: RMS error of θ[k+1] per epoch (at most ${maxEpochs})`,
    x_label: 'epoch', y_label: 'RMS error (°)',
    series: [
      { label: 'training', x, y: curve.map((e) => rmsDeg(e.train_mse)), color: 0 },
      { label: 'validation', x, y: curve.map((e) => rmsDeg(e.validation_mse)), color: 1 },
    ],
    marks: best ? [[best.epoch, 'best (kept)']] : [],
  });
}
function describeNetwork(file, how) {
  const t = file.training || {};
  const sizes = file.learned && file.learned.net ? file.learned.net.sizes.join('-') : '?';
  const rms = typeof t.validation_mse === 'number' ? `, validation RMS ${rmsDeg(t.validation_mse).toFixed(3)}°` : '';
  return `Network ${sizes} ${how}: ${t.epochs ?? '?'} epochs, best at ${t.best_epoch ?? '?'}${rms}.`;
}
function train(cfg, key, thenRun) {
  showError(null);
  const tok = busyUi('training', 'Training the network (collecting the bench data)…');
  $('train-results').hidden = false;
  const curve = [];
  let maxEpochs = 0;
  app.trainEpochs = 0;
  main.submit({ type: 'train', config: cfg }, (m) => {
    if (m.type !== 'epochs' || !m.losses.length) return;
    curve.push(...m.losses);
    maxEpochs = m.maxEpochs;
    const last = curve[curve.length - 1];
    $('progress-fill').style.width = `${((100 * last.epoch) / maxEpochs).toFixed(1)}%`;
    say(`Training the network: epoch ${last.epoch} (at most ${maxEpochs}) · validation RMS ${rmsDeg(last.validation_mse).toFixed(3)}°`, tok);
    app.trainEpochs = curve.length;
    drawTrainChart(curve, maxEpochs);
  }).then((m) => {
    if (m.type === 'error') { fail(m.error); setIdle(); return; }
    if (m.type === 'stopped' || !m.weights) {
      finish('stopped', 'Training stopped before the first epoch', tok);
      setIdle();
      return;
    }
    const file = JSON.parse(m.weights);
    learned = { key, weights: m.weights, net: file.learned, curve: file.training.curve };
    app.learned = { epochs: file.training.epochs, stopped: m.stopped, wall: m.wall, weights: m.weights };
    drawTrainChart(learned.curve, maxEpochs);
    $('train-status').textContent = describeNetwork(file, m.stopped ? 'stopped by you (the best so far is kept)' : `trained in ${m.wall.toFixed(1)} s`);
    finish(m.stopped ? 'stopped' : 'trained', m.stopped ? 'Training stopped: Run uses the best network so far' : 'Network trained', tok);
    setIdle();
    if (thenRun && !m.stopped) run();
  });
}
function loadWeights(text) {
  let file;
  try {
    file = JSON.parse(text);
  } catch (e) {
    showError({ field: 'weights', message: `not a weights file (not JSON: ${e.message})` });
    return;
  }
  const net = file && file.learned ? file.learned : file;
  if (!net || !net.net) { showError({ field: 'weights', message: "no network in the file (expected the JSON that Download weights or the CLI's train writes)" }); return; }
  learned = { key: 'loaded', weights: text, net, curve: (file.training && file.training.curve) || [] };
  if (learned.curve.length) drawTrainChart(learned.curve, learned.curve.length);
  $('train-status').textContent = describeNetwork(file.learned ? file : { learned: net }, 'loaded from a file (used until you retrain)');
  note('Network loaded from the file: Run uses it');
  showError(null);
}

// ---------- results ----------
const num = (v, d = 4) => (typeof v !== 'number' ? '—' : Math.abs(v) >= 1e4 || (Math.abs(v) < 1e-3 && v !== 0) ? v.toExponential(3) : v.toFixed(d));
function renderMetrics(s) {
  const t = $('metrics');
  t.replaceChildren();
  const row = (cells, head) => {
    const tr = document.createElement('tr');
    for (const c of cells) {
      const td = document.createElement(head ? 'th' : 'td');
      if (typeof c === 'object' && c !== null) {
        td.textContent = c.unit !== undefined ? `${num(c.shown)} ${c.unit}` : num(c.v);
        td.dataset.metric = c.k; td.dataset.value = String(c.v);
      }
      else td.textContent = c;
      tr.append(td);
    }
    t.append(tr);
  };
  row(['output', 'ISE', 'IAE', 'ITAE', 'RMS error', 'max error', 'rise [s]', 'overshoot [%]', 'settling [s]', 'ss error', 'oscillations'], true);
  s.metrics.outputs.forEach((o, i) => {
    const ms = o.mean_step;
    const k = (f) => `outputs.${i}.${f}`;
    // Errors in the charts' unit (degrees for angles), named in each cell; data-value keeps
    // the core's SI value (what the CLI prints).
    const out = meta && meta.outputs[i];
    const sc = out ? out.display_scale : 1, du = out ? out.display_unit : '';
    const e = (f, v, p = 1, tail = '') => (v === null || v === undefined ? '—' : { k: k(f), v, shown: v * sc ** p, unit: `${du}${p === 2 ? '²' : ''}${tail}` });
    row([o.name, e('ise', o.ise, 2, '·s'), e('iae', o.iae, 1, '·s'), e('itae', o.itae, 1, '·s²'), e('rms_error', o.rms_error), e('max_error', o.max_error),
      ms ? { k: k('mean_step.rise_time'), v: ms.rise_time } : '—', ms ? { k: k('mean_step.overshoot_pct'), v: ms.overshoot_pct } : '—',
      ms ? { k: k('mean_step.settling_time'), v: ms.settling_time } : '—', ms ? e('mean_step.steady_state_error', ms.steady_state_error) : '—',
      ms ? { k: k('mean_step.oscillations'), v: ms.oscillations } : '—']);
  });
  const st = s.metrics.solve_time;
  row(['solve time [µs]', 'mean', 'p50', 'p99', 'max', 'misses', 'budget'], true);
  row([meta ? meta.timing : '', { k: 'solve_time.mean_us', v: st.mean_us }, { k: 'solve_time.p50_us', v: st.p50_us }, { k: 'solve_time.p99_us', v: st.p99_us },
    { k: 'solve_time.max_us', v: st.max_us }, String(st.deadline_misses), num(st.budget_us, 0)]);
  // A pause (the machine, not the solver) sets the max; say what the solver's own was.
  if (st.pauses > 0) {
    row([`without the ${st.pauses} pause${st.pauses > 1 ? 's' : ''}`, '', '', '', { k: 'solve_time.max_unpaused_us', v: st.max_unpaused_us }, '', ''], false);
  }
  row(['∫u² per input', ...s.metrics.input_energy.map((v, i) => ({ k: `input_energy.${i}`, v }))], false);
  row(['accumulated cost', { k: 'cost', v: s.metrics.cost }], false);
}

/** Save `text` (a string, a Blob or File, or an array of parts) as a file. The file's URL
 *  lives until the next download: the browser reads a gigabyte (an hour's CSV) for seconds,
 *  and a URL revoked meanwhile cancels the download. */
let downloadUrl = null;
function download(name, text, type) {
  if (downloadUrl) URL.revokeObjectURL(downloadUrl);
  const a = document.createElement('a');
  const blob = text instanceof Blob ? text : new Blob(Array.isArray(text) ? text : [text], { type });
  a.href = downloadUrl = URL.createObjectURL(blob);
  a.download = name;
  a.click();
}

let replayTimer = null;
function replay() {
  if (!samples || !meta) return;
  cancelAnimationFrame(replayTimer);
  const dur = (samples - 1) * meta.control_period;
  const speed = Math.max(1, dur / 10);
  const t0 = performance.now();
  const step = () => {
    const t = ((performance.now() - t0) / 1000) * speed;
    drawRobot($('robot'), meta, ...(t < dur ? track.at(t) : track.last));
    if (t < dur) replayTimer = requestAnimationFrame(step);
  };
  step();
}

// ---------- the Ziegler–Nichols experiment of a pi-zn run ----------
function renderZn(paramsList) {
  const box = $('zn-charts');
  box.replaceChildren();
  // Variants that share one Ziegler–Nichols experiment (same joint, K_u and T_u) show it once.
  const seen = new Set();
  const tests = paramsList.flatMap((p) => (p && p.controller && p.controller.zn_test) || [])
    .filter((z) => { const key = `${z.joint}|${z.gain}|${z.tu}`; if (seen.has(key)) return false; seen.add(key); return true; });
  $('zn').hidden = tests.length === 0;
  for (const z of tests) {
    const canvas = Object.assign(document.createElement('canvas'), { className: 'chart', id: `zn-${z.joint}-${box.children.length}` });
    canvas.setAttribute('aria-label', `Ziegler–Nichols oscillation of joint ${z.joint + 1}`);
    box.append(canvas);
    sizeCanvas(canvas);
    // Mark one period between two peaks of the same sign, after the step's first swings.
    const k0 = z.t.findIndex((t, i) => t >= 1.0 && i > 0 && i < z.e.length - 1 && (z.e[i] - z.e[i - 1]) * (z.e[i + 1] - z.e[i]) < 0);
    const marks = k0 > 0 ? [[z.t[k0], `T_u = ${z.tu.toFixed(4)} s`], [z.t[k0] + z.tu, '']] : [];
    new LineChart(canvas.id).draw({
      title: `joint ${z.joint + 1}: P-only at K_u = ${z.gain.toFixed(1)}`,
      x_label: 't [s]', y_label: 'error [rad]',
      series: [{ label: 'e = r − y', x: z.t, y: z.e, color: z.joint }],
      marks,
    });
  }
}

// ---------- experiments ----------
function expOverrides() {
  const set = [], errors = [];
  for (const line of $('exp-set').value.split('\n')) {
    const t = line.trim();
    if (!t) continue;
    const i = t.indexOf('=');
    if (i <= 0) errors.push({ field: t, message: 'expected key=value' });
    else set.push([t.slice(0, i).trim(), t.slice(i + 1).trim()]);
  }
  return { set, errors };
}

function showExperimentCard() {
  const on = !!experimentId;
  document.body.classList.toggle('experiment-mode', on);
  $('experiment-card').hidden = !on;
  $('single-pick').hidden = on;
  $('params').hidden = on;
  $('tune-panel').hidden = on;
  $('paper').hidden = on;
  $('keep').hidden = on;
  $('clear').hidden = on;
  if (!on) return;
  const e = byId(EXPS, experimentId);
  $('exp-title').textContent = e.title;
  $('exp-source').textContent = `${e.paper} — reproduces ${e.reproduces}`;
  $('exp-explanation').textContent = e.explanation;
  const ul = $('exp-variants');
  ul.replaceChildren();
  e.variants.forEach((v, i) => {
    const li = document.createElement('li');
    const sw = Object.assign(document.createElement('span'), { className: 'swatch' });
    sw.style.background = COLORS[i % COLORS.length];
    const a = document.createElement('a');
    const q = new URLSearchParams({ plant: v.plant, controller: v.controller, scenario: v.scenario });
    for (const [k, val] of [...e.set, ...v.set]) q.set(k, val);
    a.href = `${location.pathname}?${q}`;
    a.textContent = v.label;
    a.title = 'open this variant as a single run, to change it';
    const cfg = document.createElement('span');
    cfg.className = 'cfg';
    cfg.textContent = ` — ${v.plant} / ${v.controller} / ${v.scenario}` + ([...e.set, ...v.set].length ? ` · ${[...e.set, ...v.set].map(([k, val]) => `${k}=${val}`).join(', ')}` : '') + (v.seeds.length ? ` · seeds ${v.seeds.join(', ')}` : '');
    li.append(sw, a, cfg);
    ul.append(li);
  });
}

function onExperimentPick() {
  experimentId = $('experiment').value || null;
  if (!experimentId) {
    // Back to single runs: kept runs come back.
    removeLayers((l) => l.kind === 'variant');
    for (const l of layers) if (l.kind === 'kept') setVisible(l, true);
  }
  $('exp-results').hidden = true;
  showExperimentCard();
  fillExtraKinds();
  renderLegend();
  updateUrl();
}

// A search on the worker pool (the Tune panel's, an experiment's): each iteration's candidates
// are dispatched as soon as the last ones are told, before this thread draws anything, so the
// workers never wait for the page; `onTold(report)` follows every iteration. Ends when the
// optimiser is done, `stopped()` says so, or the pool was stopped.
async function searchOnPool(tuner, objective, stopped, onTold) {
  const submitAll = (cands) => Promise.all(cands.map((c) => pool.submit({ type: 'evaluate', config: c, objective })));
  let cands = tuner.ask();
  let pending = cands && submitAll(cands);
  while (pending && !stopped()) {
    const res = await pending;
    if (stopped() || res.some((r) => r.type === 'stopped')) return;
    tuner.tell(res.map((r) => (r.type === 'evaluated' ? r.result : { cost: 3e9, penalty: `worker failed: ${r.error ? r.error.message : r.type}` })));
    cands = tuner.ask();
    pending = cands && submitAll(cands);
    onTold(tuner.report());
  }
}

let expStop = false;
// Each running search's fraction done (they run side by side: the bar shows their mean).
const searchDone = [];

// One of an experiment's searches (paper 2's PSO over η, paper 4's Nelder–Mead over W on each
// disturbed model): run on the pool, its convergence chart streamed into its own section.
// Returns the tuner's report, or null if stopped.
function searchSection(i, t) {
  const sec = Object.assign(document.createElement('section'), { className: 'search' });
  const h = Object.assign(document.createElement('h4'), { textContent: t.label });
  const status = Object.assign(document.createElement('p'), { id: `exp-tune-status-${i}`, className: 'hint' });
  const paper = Object.assign(document.createElement('p'), { id: `exp-tune-paper-${i}`, className: 'paper', textContent: `Paper: ${t.paper}` });
  const canvas = Object.assign(document.createElement('canvas'), { id: `chart-exp-convergence-${i}`, className: 'chart' });
  canvas.setAttribute('aria-label', `search convergence, ${t.label} (best and mean cost per iteration)`);
  sec.append(h, status, paper, canvas);
  $('exp-searches').append(sec);
  sizeCanvas(canvas);
  return { status, canvas };
}

async function runExperimentSearch(e, i, treq) {
  const t = e.tuning[i];
  const tuner = new WebTuner(treq);
  $('exp-tuning').hidden = false;
  const { status } = searchSection(i, t);
  const conv = new ConvergenceChart(`chart-exp-convergence-${i}`);
  const objective = tuner.objective().spec;
  let rep = tuner.report();
  const total = rep.settings.iterations;
  const t0 = performance.now();
  const of = e.tuning.length > 1 ? ` (search ${i + 1} of ${e.tuning.length})` : '';
  let lastDrawn = -Infinity;
  await searchOnPool(tuner, objective, () => expStop, (rep) => {
    const now = performance.now();
    app.expTuneStats = { search: i, evaluations: rep.evaluations, seconds: (now - t0) / 1000, workers: pool.size };
    if (rep.history.length && now - lastDrawn > 200) {
      lastDrawn = now;
      conv.draw(rep.history, total);
      const last = rep.history[rep.history.length - 1];
      status.textContent = `${t.method.toUpperCase()} iteration ${last.iteration} of ${total}${of} · ${rep.evaluations} runs in ${((now - t0) / 1000).toFixed(1)} s on ${pool.size} worker${pool.size > 1 ? 's' : ''} · best cost ${num(last.best_cost, 6)} at ${Object.entries(last.best_params).map(([k, v]) => `${k} = ${num(v, 5)}`).join(', ')}`;
      searchDone[i] = Math.min(1, last.iteration / total);
      $('progress-fill').style.width = `${((100 * searchDone.reduce((a, b) => a + (b || 0), 0)) / e.tuning.length).toFixed(1)}%`;
    }
  });
  if (expStop) return null;
  rep = tuner.report();
  const secs = (performance.now() - t0) / 1000;
  app.expTuneStats = { search: i, evaluations: rep.evaluations, seconds: secs, workers: pool.size };
  if (rep.history.length) conv.draw(rep.history, total);
  const reached = rep.history.find((h) => h.best_cost === rep.best.cost);
  status.textContent = `${t.method.toUpperCase()} ${rep.status}: best cost ${num(rep.best.cost, 6)} (reached at iteration ${reached ? reached.iteration : '?'}) at ${Object.entries(rep.best.params).map(([k, v]) => `${k} = ${num(v, 6)}`).join(', ')} · ${rep.evaluations} runs in ${secs.toFixed(1)} s on ${pool.size} worker${pool.size > 1 ? 's' : ''}`;
  return rep;
}

async function runExperiment() {
  const e = byId(EXPS, experimentId);
  const started = performance.now(); // the experiment's whole time: its searches and its runs
  const { set, errors } = expOverrides();
  if (errors.length) { fail(errors[0]); return; }
  let jobs, treqs = [];
  try { treqs = experiment_tuning(e.id, set); jobs = experiment_jobs(e.id, set, null); } catch (err) { fail(errorOf(err)); return; }
  const searching = `Searching (${e.tuning.map((t) => t.method).join(', ')}${treqs.length > 1 ? `, ${treqs.length} side by side` : ''}) on ${POOL_SIZE} workers…`;
  const running = (n) => `Running ${n} runs on ${Math.min(POOL_SIZE, n)} workers…`;
  const tok = busyUi('experiment', treqs.length ? searching : running(jobs.length));
  expStop = false;
  pool.resize(POOL_SIZE);
  app.experiment = null;
  removeLayers((l) => l.kind === 'current' || l.kind === 'variant' || l.kind === 'tune');
  for (const l of layers) if (l.kind === 'kept') setVisible(l, false);
  track.clear(); samples = 0; meta = null;
  $('results').hidden = true;
  $('exp-results').hidden = false;
  $('exp-tuning').hidden = true;
  $('exp-searches').replaceChildren();
  $('exp-summary').replaceChildren();
  $('exp-bars').replaceChildren();
  $('exp-notes').replaceChildren();
  $('exp-progress').replaceChildren();
  let tuned = null, tuning = null;
  if (treqs.length) {
    tuned = []; tuning = [];
    app.expPhase = 'search';
    // The searches run side by side on the pool (each alone would keep one worker busy: a
    // Nelder–Mead step is one candidate or two); each ends as it would alone.
    let reps;
    try { reps = await Promise.all(treqs.map((treq, i) => runExperimentSearch(e, i, treq))); } catch (err) { app.expPhase = null; fail(errorOf(err)); setIdle(); return; }
    if (reps.some((rep) => !rep)) { app.expPhase = null; finish('stopped', 'Stopped during the search', tok); setIdle(); return; }
    for (const rep of reps) {
      tuned.push(rep.best.set);
      tuning.push(rep);
    }
    app.expPhase = null;
    app.expTuning = tuning;
    try { jobs = experiment_jobs(e.id, set, tuned); } catch (err) { fail(errorOf(err)); setIdle(); return; }
  }
  say(running(jobs.length), tok);
  // One progress bar per run (a variant with several seeds has one per seed).
  const prog = $('exp-progress');
  prog.replaceChildren();
  const bars = jobs.map((j) => {
    const li = document.createElement('li');
    const v = e.variants[j.variant];
    const sw = Object.assign(document.createElement('span'), { className: 'swatch' });
    sw.style.background = COLORS[j.variant % COLORS.length];
    const name = Object.assign(document.createElement('span'), { className: 'label', textContent: v.label + (j.seed !== null && j.seed !== undefined ? ` (seed ${j.seed})` : '') });
    const bar = Object.assign(document.createElement('div'), { className: 'progress' });
    const fill = document.createElement('div');
    bar.append(fill);
    const st = Object.assign(document.createElement('span'), { className: 'state', textContent: 'queued' });
    li.append(sw, name, bar, st);
    prog.append(li);
    return { fill, st };
  });
  const t0 = performance.now();
  const done = await Promise.all(jobs.map((j, i) => {
    let layer = null;
    const first = jobs.findIndex((o) => o.variant === j.variant) === i; // one layer per variant
    return pool.submit({ type: 'run', config: j.config }, (m) => {
      if (m.type === 'meta') {
        bars[i].st.textContent = 'running';
        if (first) layer = addLayer(m.meta, e.variants[j.variant].label, 'variant', j.variant, j.variant);
        if (first && j.variant === 0) { meta = m.meta; charts.set_log($('logscale').checked); $('timing-note').textContent = timingNote(m.meta, m.clock); }
      } else if (m.type === 'batch') {
        bars[i].fill.style.width = `${(100 * m.progress).toFixed(1)}%`;
        if (layer) charts.append(layer.id, m.batch);
        if (first && j.variant === 0 && m.batch.t.length) {
          track.push(m.batch);
          samples += m.batch.t.length;
        }
        const overall = bars.reduce((s, b) => s + parseFloat(b.fill.style.width || '0'), 0) / bars.length;
        $('progress-fill').style.width = `${overall.toFixed(1)}%`;
        scheduleDraw();
      }
    }).then((m) => {
      bars[i].st.textContent = m.type === 'done' ? (m.stopped ? 'stopped' : m.summary.status.diverged ? 'diverged' : 'finished') : m.type === 'stopped' ? 'not run' : 'error';
      if (m.type === 'done') bars[i].fill.style.width = m.stopped ? bars[i].fill.style.width : '100%';
      return m;
    });
  }));
  const wall = (performance.now() - t0) / 1000;
  const failed = done.find((m) => m.type === 'error');
  if (failed) { fail(failed.error); setIdle(); return; }
  if (done.some((m) => m.type !== 'done')) {
    finish('stopped', 'Stopped: some variants did not run', tok);
    setIdle();
    return;
  }
  const outcomes = done.map((m) => ({ metrics: m.summary.metrics, params: m.summary.params, status: m.summary.status, inputs: m.summary.inputs }));
  let report;
  try { report = experiment_report(e.id, set, outcomes, tuned, tuning); } catch (err) { fail(errorOf(err)); setIdle(); return; }
  app.experiment = report;
  app.experimentWall = wall;
  renderSummary(report);
  renderZn(report.variants.map((v) => v.params));
  const stopped = done.some((m) => m.stopped);
  app.experimentTotal = (performance.now() - started) / 1000;
  finish(stopped ? 'stopped' : 'done', stopped ? 'Stopped: the summary covers what was simulated' : experimentLine(app.experimentTotal, treqs.length, jobs.length), tok);
  $('exp-share').href = linkFor({ autorun: '1' });
  drawCharts(true);
  setIdle();
}

function renderSummary(rep) {
  const t = $('exp-summary');
  t.replaceChildren();
  const cols = rep.summary.columns;
  const head = document.createElement('tr');
  for (const c of cols) {
    const th = document.createElement('th');
    th.textContent = c.label + (c.unit ? ` [${c.unit}]` : '');
    th.className = c.kind;
    head.append(th);
  }
  t.append(head);
  const pv = (variant, column) => rep.paper_values.find((p) => p.variant === variant && p.column === column);
  rep.summary.rows.forEach((r, ri) => {
    const tr = document.createElement('tr');
    r.forEach((v, i) => {
      const c = cols[i];
      const td = document.createElement('td');
      td.className = c.kind;
      td.dataset.column = c.key;
      td.dataset.variant = r[0];
      if (c.kind === 'variant') {
        const sw = Object.assign(document.createElement('span'), { className: 'swatch' });
        sw.style.background = COLORS[ri % COLORS.length];
        td.append(sw, document.createTextNode(v));
      } else if (typeof v === 'number') {
        td.textContent = num(v, 3);
        td.dataset.value = String(v);
      } else td.textContent = v === null ? '—' : v;
      if (c.kind === 'paper') {
        const p = pv(r[0], c.key.slice('paper:'.length));
        if (p) td.title = `${p.source}: ${p.note}`;
      }
      tr.append(td);
    });
    t.append(tr);
  });
  const notes = $('exp-notes');
  notes.replaceChildren();
  for (const p of rep.paper_values) {
    notes.append(Object.assign(document.createElement('li'), { textContent: `Paper (${p.source}), ${p.variant}, ${cols.find((c) => c.key === p.column).label}: ${p.text || p.value} — ${p.note}` }));
  }
  for (const n of rep.summary.notes) notes.append(Object.assign(document.createElement('li'), { textContent: `${n.variant}, ${n.column}: ${n.note}` }));
  const claims = rep.claims || [];
  $('exp-claims-panel').hidden = !claims.length;
  if (claims.length) {
    renderClaims($('exp-claims'), claims);
    $('exp-claims-line').textContent = claimsLine(claims);
  }
  const box = $('exp-bars');
  box.replaceChildren();
  for (const b of rep.bars) {
    const col = cols.find((c) => c.key === b.column);
    const at = cols.indexOf(col);
    const canvas = Object.assign(document.createElement('canvas'), { className: 'chart bars', id: `bars-${b.column}` });
    canvas.setAttribute('aria-label', `${col.label} per variant`);
    box.append(canvas);
    sizeCanvas(canvas);
    const paperAt = cols.findIndex((c) => c.key === `paper:${b.column}`);
    let line = null;
    if (b.line) {
      const [label, path, factor] = b.line;
      const v = path.replace(/^params\./, '').split('.').reduce((o, k) => (o == null ? o : o[k]), rep.variants[0].params);
      if (typeof v === 'number') line = [label, v * factor];
    }
    const bars = rep.summary.rows.map((r, i) => ({ label: r[0], value: typeof r[at] === 'number' ? r[at] : null, color: i, paper: paperAt >= 0 && typeof r[paperAt] === 'number' ? r[paperAt] : null }));
    const drawn = new BarChart(canvas.id).draw({ title: `${col.label}${col.unit ? ` [${col.unit}]` : ''}`, unit: col.unit, bars, line });
    // Labels cut to fit their bars are given whole in the tooltip.
    canvas.title = bars.map((b, i) => `${drawn.labels[i] === b.label ? '' : `${drawn.labels[i] || '(no room)'} = `}${b.label}: ${b.value ?? '–'}`).join('\n');
    (app.barLabels ||= {})[canvas.id] = { ...drawn, full: bars.map((b) => b.label) };
  }
}

// ---------- tuning ----------
let tuner = null, tuneStop = false;
// `keep`: the rows to select, name → LO:HI[:log] (default: the link's tune.param).
function buildTunePanel(keep = null) {
  const t = $('tune-params');
  t.replaceChildren();
  const head = document.createElement('tr');
  // The checkbox column's header is for screen readers only (the column is 20 px wide).
  const use = document.createElement('th');
  use.append(Object.assign(document.createElement('span'), { className: 'sr-only', textContent: 'tune' }));
  head.append(use);
  for (const h of ['parameter', 'low', 'high', 'log']) head.append(Object.assign(document.createElement('th'), { textContent: h }));
  t.append(head);
  const wanted = keep || new Map(link.tuneParams.map((p) => [p.slice(0, p.indexOf('=')), p.slice(p.indexOf('=') + 1)]));
  for (const { key, spec, si } of form.numeric()) {
    const vals = String(si).replace(/^\[|\]$/g, '').split(',').map(Number);
    const names = spec.type === 'vector' && vals.length > 1 ? vals.map((_, i) => `${key}[${i}]`) : [key];
    names.forEach((name, i) => {
      const v = vals[i] ?? vals[0];
      // A range a decade either side of the value in force (log), else the spec's range.
      const lo = v > 0 ? Math.max(spec.min, v / 10) : spec.min;
      const hi = v > 0 ? Math.min(spec.max, v * 10) : Math.min(spec.max, Math.max(spec.min + 1, 1));
      const log = v > 0 && lo > 0 && hi / lo >= 100;
      const tr = document.createElement('tr');
      tr.dataset.name = name;
      const cb = Object.assign(document.createElement('input'), { type: 'checkbox' });
      const loI = Object.assign(document.createElement('input'), { value: String(Number(lo.toPrecision(6))), className: 'lo' });
      const hiI = Object.assign(document.createElement('input'), { value: String(Number(hi.toPrecision(6))), className: 'hi' });
      const lg = Object.assign(document.createElement('input'), { type: 'checkbox', checked: log, className: 'log' });
      if (wanted.has(name)) {
        const [a, b, s] = wanted.get(name).split(':');
        cb.checked = true; loI.value = a; hiI.value = b; lg.checked = s === 'log';
      }
      for (const el of [cb, loI, hiI, lg]) el.addEventListener('change', updateUrl);
      cb.setAttribute('aria-label', `tune ${name}`);
      loI.setAttribute('aria-label', `${name}: low end of the range`);
      hiI.setAttribute('aria-label', `${name}: high end of the range`);
      lg.setAttribute('aria-label', `${name}: log scale`);
      const unit = spec.unit ? ` [${spec.unit}]` : '';
      const cells = [cb, Object.assign(document.createElement('span'), { textContent: name + unit, title: spec.doc }), loI, hiI, lg];
      for (const c of cells) { const td = document.createElement('td'); td.append(c); tr.append(td); }
      t.append(tr);
    });
  }
  $('tune-hint').textContent = 'Objective: a comma list of metric[:weight] — ise, iae, itae, rms_error, max_error, rise_time, overshoot_pct, settling_time, steady_state_error, oscillations (per output, summed), input_energy (per input, summed), cost — or paper2-eq49, paper4-eq6.7[:D=…][:E=…]… Ranges are in SI units (rad, not degrees).';
}

function tuneDims() {
  return [...$('tune-params').querySelectorAll('tr[data-name]')].filter((tr) => tr.querySelector('input[type=checkbox]').checked)
    .map((tr) => `${tr.dataset.name}=${tr.querySelector('.lo').value.trim()}:${tr.querySelector('.hi').value.trim()}${tr.querySelector('.log').checked ? ':log' : ''}`);
}

function tuneUrl() {
  const out = [['tune', '1'], ['tune.method', $('tune-method').value], ['tune.objective', $('tune-objective').value.trim()],
    ['tune.iterations', $('tune-iterations').value.trim()], ['tune.seed', $('tune-seed').value.trim()]];
  if ($('tune-method').value === 'pso') out.push(['tune.agents', $('tune-agents').value.trim()]);
  if ($('tune-workers').value.trim()) out.push(['tune.workers', $('tune-workers').value.trim()]);
  for (const d of tuneDims()) out.push(['tune.param', d]);
  return out;
}

function intField(id, field) {
  const t = $(id).value.trim();
  if (t === '') return undefined;
  const v = Number(t);
  if (!Number.isInteger(v) || v < 0) throw { field, message: `expected a non-negative integer, got '${t}'` };
  return v;
}

async function startTune() {
  if (experimentId) return;
  const bad = form.firstInvalid();
  if (bad) { fail(bad); return; }
  let req;
  try {
    const method = $('tune-method').value;
    req = { ...config(), method, params: tuneDims(), objective: $('tune-objective').value.trim(), iterations: intField('tune-iterations', 'tune.iterations'),
      agents: method === 'pso' ? intField('tune-agents', 'tune.agents') : undefined, seed: intField('tune-seed', 'tune.seed') };
    const w = intField('tune-workers', 'tune.workers');
    if (w !== undefined && (w < 1 || w > 8)) throw { field: 'tune.workers', message: `expected 1 to 8 workers, got ${w}` };
    pool.resize(w || POOL_SIZE);
    tuner = new WebTuner(req);
  } catch (e) { fail(errorOf(e)); return; }
  const tok = busyUi('tuning', `Tuning on ${pool.size} worker${pool.size > 1 ? 's' : ''}…`);
  tuneStop = false;
  app.tune = null;
  app.tuneSeen = [];
  app.tuneLiveDraws = 0;
  $('tune-results').hidden = false;
  $('tune-apply').disabled = true;
  $('tune-best').replaceChildren();
  sizeCanvas($('chart-convergence'));
  const conv = new ConvergenceChart('chart-convergence');
  const objective = tuner.objective().spec;
  let best = Infinity;
  const t0 = performance.now();
  const runBest = () => {
    // The best candidate so far, drawn on the charts (on the single-run worker, beside the pool).
    if (main.busy()) { main.stopGracefully(); }
    app.displayRuns = (app.displayRuns || 0) + 1;
    const cfg = tuner.best_config();
    main.submit({ type: 'run', config: cfg, quick: true }, (m) => {
      if (m.type === 'meta') {
        removeLayers((l) => l.kind === 'tune' || l.kind === 'current');
        meta = m.meta; track.clear(); samples = 0;
        addLayer(m.meta, 'best so far', 'tune', 0);
      } else if (m.type === 'batch') {
        const l = layers.find((x) => x.kind === 'tune');
        if (l) charts.append(l.id, m.batch);
        if (m.batch.t.length) { track.push(m.batch); samples += m.batch.t.length; }
        scheduleDraw();
      }
    });
  };
  let rep = tuner.report();
  const total = rep.settings.iterations;
  let lastShown = -Infinity, lastDrawn = -Infinity, first = null;
  await searchOnPool(tuner, objective, () => tuneStop, (r) => {
    rep = r;
    const now = performance.now();
    const secs = (now - t0) / 1000;
    // Steady state: from the end of the first iteration (the workers' start-up excluded).
    if (!first) first = { t: now, n: rep.evaluations };
    const steady = rep.evaluations > first.n ? (rep.evaluations - first.n) / ((now - first.t) / 1000) : null;
    app.tuneStats = { evaluations: rep.evaluations, seconds: secs, rate: rep.evaluations / secs, steady, workers: pool.size };
    // The chart and status redraw at most 5 times a second: on two cores every repaint is
    // time the workers do not get.
    if (rep.history.length && now - lastDrawn > 200) {
      lastDrawn = now;
      conv.draw(rep.history, total);
      app.tuneLiveDraws += 1;
      const last = rep.history[rep.history.length - 1];
      $('tune-status').textContent = `iteration ${last.iteration} of ${total} · ${rep.evaluations} runs · ${app.tuneStats.rate.toFixed(1)} runs/s on ${pool.size} worker${pool.size > 1 ? 's' : ''} · best cost ${num(last.best_cost, 6)}`;
      $('progress-fill').style.width = `${Math.min(100, (100 * last.iteration) / total).toFixed(1)}%`;
      // The best run is re-run for the charts when it improves, at most every 2 s (it
      // competes with the candidates for the cores) and once more at the end.
      if (last.best_cost < best && performance.now() - lastShown > 2000) { best = last.best_cost; lastShown = performance.now(); runBest(); }
    }
    app.tuneHistory = rep.history;
    app.tuneSeen.push(rep.history.length); // what the chart could draw, iteration by iteration
  });
  if (tuneStop) tuner.stop();
  rep = tuner.report();
  if (rep.history.length && rep.best.cost < best) runBest();
  app.tune = rep;
  if (rep.history.length) conv.draw(rep.history, total);
  renderTuneBest(rep);
  $('tune-apply').disabled = !rep.history.length;
  $('tune-share').href = linkFor({ autorun: '1' });
  const tuneLine = `Tuning ${rep.status}: best cost ${num(rep.best.cost, 6)} after ${rep.evaluations} runs`;
  const lastIt = rep.history.length ? rep.history[rep.history.length - 1].iteration : 0;
  $('tune-status').textContent = `${rep.status} after iteration ${lastIt} of ${total} · ${rep.evaluations} runs in ${((performance.now() - t0) / 1000).toFixed(1)} s · best cost ${num(rep.best.cost, 6)}`;
  if (rep.history.length) $('progress-fill').style.width = `${Math.min(100, (100 * lastIt) / total).toFixed(1)}%`;
  finish(tuneStop ? 'stopped' : 'tuned', tuneLine, tok);
  setIdle();
}

function renderTuneBest(rep) {
  const t = $('tune-best');
  t.replaceChildren();
  const tr = document.createElement('tr');
  for (const h of ['parameter', 'best value', 'start']) tr.append(Object.assign(document.createElement('th'), { textContent: h }));
  t.append(tr);
  for (const p of rep.settings.params) {
    const r = document.createElement('tr');
    r.dataset.name = p.name;
    for (const c of [p.name, num(rep.best.params[p.name], 6), num(p.start, 6)]) r.append(Object.assign(document.createElement('td'), { textContent: c }));
    t.append(r);
  }
  const r = document.createElement('tr');
  for (const c of ['cost', num(rep.best.cost, 6), '']) r.append(Object.assign(document.createElement('td'), { textContent: c }));
  t.append(r);
}

function stopTune() {
  tuneStop = true;
  pool.stopNow();
}

function applyBest() {
  if (!app.tune) return;
  const missing = [];
  for (const [k, v] of app.tune.best.set) if (!form.setValue(k, v)) missing.push(k);
  if (missing.length) showError({ field: missing[0], message: 'is not in the form; add it to the link by hand' });
  // The same parameters stay selected, with their ranges, so the next Tune starts from here.
  const selected = new Map(tuneDims().map((d) => [d.slice(0, d.indexOf('=')), d.slice(d.indexOf('=') + 1)]));
  buildTunePanel(selected);
  updateUrl();
  note('Best parameters applied: Run to see them');
}

// ---------- wiring ----------
fillSelect($('experiment'), [{ id: '', name: '— single run —' }, ...EXPS.map((e) => ({ id: e.id, name: `${e.id}: ${e.title}` }))], experimentId || '');
fillSelect($('plant'), CAT.plants, sel.plant);
fillSelect($('controller'), controllersFor(sel.plant), sel.controller);
fillSelect($('scenario'), CAT.scenarios, sel.scenario);
for (const id of ['plant', 'controller', 'scenario']) $(id).addEventListener('change', onSelect);
$('experiment').addEventListener('change', onExperimentPick);
if (experimentId) $('exp-set').value = [...urlOverrides].map(([k, v]) => `${k}=${v}`).join('\n');
$('exp-set').addEventListener('input', updateUrl);
buildForm();
if (experimentId) urlOverrides = new Map();
showExperimentCard();
showClaimsMode();
// A first visit (a link with nothing in it): the five papers' cards above the charts.
if (!location.search) {
  $('start').hidden = false;
  renderCards($('start-cards'), {
    picture: (canvas, plant) => { const p = robot_picture(plant); drawRobot(canvas, p.meta, p.state, null, { labels: false }); },
    link: (id) => `${location.pathname}?experiment=${encodeURIComponent(id)}&autorun=1`,
    titleOf: (id) => byId(EXPS, id).title,
  });
}
sizeCharts();
if (link.flags.tune) {
  $('tune-panel').open = true;
  for (const k of ['method', 'objective', 'iterations', 'agents', 'seed', 'workers']) if (link.tune[k] !== undefined) $(`tune-${k}`).value = link.tune[k];
}
const syncAgents = () => { $('tune-agents-label').hidden = $('tune-method').value !== 'pso'; };
syncAgents();
$('tune-method').addEventListener('change', () => { syncAgents(); updateUrl(); });
for (const id of ['tune-objective', 'tune-iterations', 'tune-agents', 'tune-seed', 'tune-workers']) $(id).addEventListener('change', updateUrl);
$('tune-panel').addEventListener('toggle', updateUrl);
$('run').addEventListener('click', run);
$('stop').addEventListener('click', stop);
$('keep').addEventListener('click', keep);
$('clear').addEventListener('click', () => removeLayers((l) => l.kind === 'kept'));
$('tune-start').addEventListener('click', startTune);
$('tune-apply').addEventListener('click', applyBest);
$('logscale').addEventListener('change', () => { charts.set_log($('logscale').checked); drawCharts(true); });
$('extra-kind').addEventListener('change', () => { $('extra-kind').dataset.touched = '1'; setExtra(); updateUrl(); });
$('dl-csv').addEventListener('click', () => main.post({ type: 'export', format: 'csv', byMessage: debugExportByMessage }));
$('dl-json').addEventListener('click', () => main.post({ type: 'export', format: 'json', byMessage: debugExportByMessage }));
$('exp-csv').addEventListener('click', () => app.experiment && download(`${app.experiment.id}.csv`, experiment_csv(app.experiment), 'text/csv'));
$('exp-json').addEventListener('click', () => app.experiment && download(`${app.experiment.id}.json`, JSON.stringify(app.experiment), 'application/json'));
$('tune-json').addEventListener('click', () => app.tune && download('tune.json', JSON.stringify(app.tune), 'application/json'));
$('replay').addEventListener('click', replay);
$('train-json').addEventListener('click', () => learned && download('learned-weights.json', learned.weights, 'application/json'));
$('train-again').addEventListener('click', () => { const cfg = config(); learned = null; train(cfg, trainKey(cfg), false); });
$('train-load').addEventListener('change', async (ev) => { const f = ev.target.files[0]; if (f) loadWeights(await f.text()); ev.target.value = ''; });
let resizeTimer = null;
window.addEventListener('resize', () => {
  clearTimeout(resizeTimer);
  resizeTimer = setTimeout(() => {
    sizeCharts();
    drawCharts(true);
    if (samples && meta) drawRobot($('robot'), meta, ...track.last);
    if (app.experiment) renderSummary(app.experiment);
    if (app.tune) new ConvergenceChart('chart-convergence').draw(app.tune.history, app.tune.settings.iterations);
  }, 100);
});
charts.set_log(true);
drawCharts(true);
$('run').disabled = false;
session.ready(session.line === 'Loading…' ? 'Ready' : session.line);
showStatus();
app.readyMs = performance.now();
app.poolSize = POOL_SIZE;
main.warm();
// The pool's workers start once the page is idle (an experiment or a tuning run then begins
// at once, and the page's own start is not slowed).
(window.requestIdleCallback || ((f) => setTimeout(f, 300)))(() => pool.warm());
renderLegend();
if (app.urlErrors.length) fail(app.urlErrors[0]);
if (link.flags.autorun && !app.urlErrors.length) {
  if (link.flags.tune && !experimentId) startTune();
  else run();
}
