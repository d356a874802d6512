// Control Playground page: forms generated from the core's catalogue, runs in a Web Worker,
// live plotters-canvas charts drawn by the same wasm module on this thread.
import init, { catalog, validate, Charts } from './pkg/control_playground.js';
import { drawRobot } from './robot.js';

await init();
const CAT = catalog();
const $ = (id) => document.getElementById(id);
const query = new URLSearchParams(location.search);
const embed = query.get('embed') === '1';
if (embed) document.body.classList.add('embed');

// Exposed for the end-to-end tests and for curious students (open the console).
const app = (window.__app = { state: 'loading', frameTimes: [], summary: null, json: null, error: null, urlErrors: [] });

const byId = (list, id) => list.find((e) => e.id === id);
const plantsFor = () => CAT.plants;
const controllersFor = (plant) => CAT.controllers.filter((c) => c.plants.includes(plant));

// ---------- selection from the URL, with clear errors for bad ids ----------
function pickFromUrl(kind, list, fallback) {
  const want = query.get(kind);
  if (want === null) return fallback;
  if (byId(list, want)) return want;
  app.urlErrors.push({ field: kind, message: `unknown ${kind} '${want}' in the link (known: ${list.map((e) => e.id).join(', ')})` });
  return fallback;
}
const sel = {};
sel.plant = pickFromUrl('plant', CAT.plants, 'soft-joint');
sel.controller = pickFromUrl('controller', controllersFor(sel.plant), controllersFor(sel.plant)[0].id);
sel.scenario = pickFromUrl('scenario', CAT.scenarios, 'step');
const RESERVED = new Set(['plant', 'controller', 'scenario', 'autorun', 'embed']);
let urlOverrides = new Map([...query.entries()].filter(([k]) => !RESERVED.has(k) && k.includes('.')));
for (const [k] of query.entries()) {
  if (!RESERVED.has(k) && !k.includes('.')) app.urlErrors.push({ field: k, message: `unknown link parameter '${k}' (overrides are written namespace.key=value)` });
}

// ---------- parameter forms ----------
const fmt = (v) => (Array.isArray(v) ? v.join(',') : String(v));

// Layered defaults, as the core resolves them: built-in < scenario < plant paper settings.
function defaults() {
  const d = new Map();
  const plant = byId(CAT.plants, sel.plant), ctrl = byId(CAT.controllers, sel.controller), scen = byId(CAT.scenarios, sel.scenario);
  for (const [ns, specs] of [['plant', plant.params], ['controller', ctrl.params], ['scenario', scen.params], ['sim', CAT.sim]]) {
    for (const s of specs) d.set(`${ns}.${s.key}`, fmt(s.default));
  }
  for (const p of plant.params) d.set(`true.${p.key}`, fmt(p.default));
  for (const { key, value } of [...scen.defaults, ...plant.defaults]) {
    const [ns, k] = [key.slice(0, key.indexOf('.')), key.slice(key.indexOf('.') + 1)];
    const dest = ns === 'sim' ? 'sim' : ns === sel.controller ? 'controller' : ns === sel.scenario ? 'scenario' : null;
    if (dest) d.set(`${dest}.${k}`, value);
  }
  // A plant override also moves the true plant's default.
  return d;
}

function specOf(key) {
  const [ns, k] = [key.slice(0, key.indexOf('.')), key.slice(key.indexOf('.') + 1)];
  const list = { plant: byId(CAT.plants, sel.plant).params, true: byId(CAT.plants, sel.plant).params, model: byId(CAT.plants, sel.plant).params,
    controller: byId(CAT.controllers, sel.controller).params, scenario: byId(CAT.scenarios, sel.scenario).params, sim: CAT.sim }[ns];
  return list ? list.find((s) => s.key === k) : undefined;
}

// Angles are SI (rad) in the core, the CLI and links; the form shows degrees, as the papers do.
const DEG = 180 / Math.PI;
const angular = (spec) => spec.unit === 'rad' || spec.unit === 'rad/s';
const shownUnit = (spec) => (spec.unit === 'rad' ? 'deg' : spec.unit === 'rad/s' ? 'deg/s' : spec.unit);
const tidy = (x) => String(Number(x.toPrecision(12)));
const mapNumbers = (text, f) => text.replace(/^\[|\]$/g, '').split(',').map((p) => (p.trim() !== '' && Number.isFinite(Number(p)) ? f(Number(p)) : p)).join(',');
const toShown = (spec, si) => (angular(spec) && si.trim() !== '' ? mapNumbers(si, (v) => tidy(v * DEG)) : si);
const toSI = (spec, shown) => (angular(spec) && shown.trim() !== '' ? mapNumbers(shown, (v) => String(v / DEG)) : shown);
const shownRange = (spec) => (angular(spec) ? [tidy(spec.min * DEG), tidy(spec.max * DEG)] : [spec.min, spec.max]);

// Client-side check mirroring the core's (the core validates again on Run); `text` is in the
// units shown.
function check(spec, text) {
  const t = text.trim();
  const k = angular(spec) ? 1 / DEG : 1;
  const inRange = (v) => Number.isFinite(v) && v * k >= spec.min && v * k <= spec.max;
  const num = (s) => (s.trim() === '' ? NaN : Number(s));
  const [lo, hi] = shownRange(spec);
  switch (spec.type) {
    case 'real': { const v = num(t); return inRange(v) ? null : !Number.isFinite(v) ? 'must be a finite number' : `${v} is outside the valid range [${lo}, ${hi}]`; }
    case 'integer': { const v = num(t); return Number.isInteger(v) && inRange(v) ? null : `expected an integer in [${lo}, ${hi}]`; }
    case 'vector': {
      if (t === '') return null;
      for (const p of t.replace(/^\[|\]$/g, '').split(',')) { const v = num(p); if (!inRange(v)) return `'${p.trim()}' must be a number in [${lo}, ${hi}]`; }
      return null;
    }
    default: return null;
  }
}

function paramRow(key, spec, value, def) {
  const row = document.createElement('div');
  row.className = 'param';
  row.dataset.key = key;
  const name = document.createElement('label');
  name.className = 'name';
  const unit = shownUnit(spec);
  const [lo, hi] = shownRange(spec);
  // Shown in degrees where the core works in rad; the SI text is kept until the field is edited,
  // so links round-trip exactly.
  const shownValue = toShown(spec, value), shownDef = toShown(spec, def);
  name.textContent = spec.key + (unit ? ` [${unit}]` : '');
  name.title = `${spec.doc}${spec.min !== undefined ? `\nrange [${lo}, ${hi}]` : ''}\ndefault ${shownDef}`;
  let input;
  if (spec.type === 'choice' || spec.type === 'bool') {
    input = document.createElement('select');
    for (const o of spec.type === 'bool' ? ['false', 'true'] : spec.options) input.append(new Option(o, o));
  } else {
    input = document.createElement('input');
    input.type = 'text';
    input.inputMode = spec.type === 'vector' ? 'text' : 'decimal';
  }
  input.value = shownValue;
  input.dataset.key = key;
  input.dataset.default = shownDef;
  input.dataset.si = value;
  input.dataset.shown = shownValue;
  input.spec = spec;
  input.setAttribute('aria-label', key);
  name.htmlFor = input.id = 'p-' + key.replace(/\./g, '-');
  const msg = document.createElement('div');
  msg.className = 'msg';
  row.append(name, input, msg);
  const refresh = () => {
    const err = check(spec, input.value);
    msg.textContent = err ? `${key}: ${err}` : '';
    row.classList.toggle('invalid', !!err);
    row.classList.toggle('changed', input.value.trim() !== shownDef);
  };
  input.refresh = refresh;
  input.addEventListener('input', () => { refresh(); updateUrl(); });
  input.addEventListener('change', () => { refresh(); updateUrl(); });
  refresh();
  return row;
}

function buildForm() {
  const form = $('params');
  form.replaceChildren();
  const d = defaults();
  const sections = [
    ['plant', `Plant: ${byId(CAT.plants, sel.plant).name}`, byId(CAT.plants, sel.plant).params],
    ['controller', `Controller: ${byId(CAT.controllers, sel.controller).name}`, byId(CAT.controllers, sel.controller).params],
    ['scenario', `Scenario: ${byId(CAT.scenarios, sel.scenario).name}`, byId(CAT.scenarios, sel.scenario).params],
    ['sim', 'Simulation', CAT.sim],
  ];
  for (const [ns, title, specs] of sections) {
    const fs = document.createElement('fieldset');
    fs.append(Object.assign(document.createElement('legend'), { textContent: title }));
    for (const s of specs) {
      const key = `${ns}.${s.key}`;
      fs.append(paramRow(key, s, urlOverrides.get(key) ?? d.get(key), d.get(key)));
    }
    form.append(fs);
  }
  // Parameter variation: the simulated plant differs from the controller's model.
  const det = document.createElement('details');
  det.append(Object.assign(document.createElement('summary'), { textContent: 'True plant differs from the model (parameter variation)' }));
  for (const s of byId(CAT.plants, sel.plant).params) {
    const key = `true.${s.key}`;
    const def = d.get(key);
    det.append(paramRow(key, s, urlOverrides.get(key) ?? def, def));
  }
  if ([...urlOverrides.keys()].some((k) => k.startsWith('true.'))) det.open = true;
  form.append(det);
  const pe = byId(CAT.plants, sel.plant);
  $('paper').textContent = `${pe.paper} — ${pe.equations}`;
  // Unknown override keys from the link are reported, not silently dropped.
  for (const k of urlOverrides.keys()) {
    if (!specOf(k)) app.urlErrors.push({ field: k, message: 'unknown parameter in the link' });
  }
}

function overrides() {
  const set = [];
  for (const input of $('params').querySelectorAll('[data-key]')) {
    if (input.tagName === 'DIV') continue;
    const v = input.value.trim();
    if (v === input.dataset.default) continue;
    set.push([input.dataset.key, v === input.dataset.shown ? input.dataset.si : toSI(input.spec, v)]);
  }
  return set;
}

function config() {
  return { plant: sel.plant, controller: sel.controller, scenario: sel.scenario, set: overrides() };
}

function linkFor(cfg, extra = {}) {
  const q = new URLSearchParams({ plant: cfg.plant, controller: cfg.controller, scenario: cfg.scenario });
  for (const [k, v] of cfg.set) q.set(k, v);
  if (embed) q.set('embed', '1');
  for (const [k, v] of Object.entries(extra)) q.set(k, v);
  return `${location.pathname}?${q}`;
}

function updateUrl() {
  history.replaceState(null, '', linkFor(config()));
}

function fillSelect(el, items, value) {
  el.replaceChildren(...items.map((i) => new Option(i.name, i.id)));
  el.value = value;
}

function onSelect() {
  sel.plant = $('plant').value;
  const ctrls = controllersFor(sel.plant);
  if (!ctrls.some((c) => c.id === $('controller').value)) $('controller').value = ctrls[0].id;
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
  const input = $('params').querySelector(`input[data-key="${err.field}"], select[data-key="${err.field}"]`);
  if (input) {
    const row = input.closest('.param');
    row.classList.add('invalid');
    row.querySelector('.msg').textContent = `${err.field}: ${err.message}`;
    input.focus();
  }
  app.error = err;
}

// ---------- worker ----------
let worker = null;
function newWorker() {
  if (worker) worker.terminate();
  worker = new Worker(new URL('./worker.js', import.meta.url), { type: 'module' });
  worker.onmessage = (e) => onWorker(e.data);
  worker.onerror = (e) => {
    showError({ field: 'worker', message: e.message || 'the simulation worker failed; it has been restarted' });
    setIdle();
    newWorker();
  };
}

let charts = null, meta = null, drawPending = false, runConfig = null;
// Recorded states and references, kept as the worker's typed-array chunks (no per-sample
// objects on the main thread, however long the run).
let chunks = [], samples = 0;
function sampleAt(k) {
  for (const c of chunks) {
    if (k < c.start + c.t.length) {
      const i = k - c.start;
      return [c.state.map((col) => col[i]), c.reference.map((col) => col[i])];
    }
  }
  return [null, null];
}

function sizeCanvas(c) {
  const dpr = window.devicePixelRatio || 1;
  c.width = Math.max(200, Math.round(c.clientWidth * dpr));
  c.height = Math.max(100, Math.round(c.clientHeight * dpr));
}

function scheduleDraw() {
  if (drawPending) return;
  drawPending = true;
  requestAnimationFrame(() => {
    drawPending = false;
    const t = performance.now();
    try { charts && charts.draw(false); } catch (err) { showError(err); }
    if (samples) drawRobot($('robot'), meta, ...sampleAt(samples - 1));
    app.frameTimes.push(performance.now() - t);
  });
}

function onWorker(m) {
  if (m.type === 'export') {
    const name = `${runConfig.plant}-${runConfig.controller}-${runConfig.scenario}.${m.format}`;
    app.exported = m;
    download(name, m.text, m.format === 'csv' ? 'text/csv' : 'application/json');
    return;
  }
  if (m.type === 'error') {
    showError(m.error);
    setIdle();
    if (m.fatal) newWorker();
    return;
  }
  if (m.type === 'meta') {
    meta = m.meta;
    for (const id of ['chart-angles', 'chart-inputs', 'chart-solve']) sizeCanvas($(id));
    charts = new Charts('chart-angles', 'chart-inputs', 'chart-solve', meta);
    charts.set_log($('logscale').checked);
    $('timing-note').textContent = `Solve time: ${meta.timing}` + (m.clock.isolated ? ' (page is cross-origin isolated)' : ' (page is not cross-origin isolated: coarse clock)');
    app.clock = m.clock;
    return;
  }
  if (m.type === 'batch') {
    charts.append(m.batch);
    const b = m.batch;
    if (b.t.length) {
      chunks.push({ start: samples, t: b.t, state: b.state, reference: b.reference });
      samples += b.t.length;
    }
    $('progress-fill').style.width = `${(100 * m.progress).toFixed(1)}%`;
    $('status').textContent = `t = ${m.simTime.toFixed(2)} s · ${m.rtf >= 10 ? m.rtf.toFixed(0) : m.rtf.toFixed(1)}× real time`;
    app.rtf = m.rtf;
    scheduleDraw();
    return;
  }
  if (m.type === 'done') {
    app.summary = m.summary;
    const st = m.summary.status;
    $('status').textContent = m.stopped ? `Stopped at t = ${(Math.max(0, samples - 1) * meta.control_period).toFixed(2)} s`
      : st.diverged ? `Diverged at t = ${st.t.toFixed(3)} s: ${st.reason}` : `Finished · ${app.rtf ? app.rtf.toFixed(0) : '?'}× real time`;
    if (st.diverged) showError({ field: 'simulation', message: `diverged at t = ${st.t.toFixed(3)} s: ${st.reason}` });
    renderMetrics(m.summary);
    $('results').hidden = false;
    $('share').href = linkFor(runConfig, { autorun: '1' });
    app.state = m.stopped ? 'stopped' : 'done';
    if (charts) charts.draw(true);
    setIdle(true);
  }
}

function setIdle(keepState) {
  $('run').disabled = false;
  $('stop').disabled = true;
  if (!keepState) app.state = 'idle';
}

function run() {
  showError(null);
  // Re-check every field: clears marks left by the core's last verdict.
  for (const input of $('params').querySelectorAll('input[data-key], select[data-key]')) input.refresh();
  for (const row of $('params').querySelectorAll('.param.invalid')) {
    const input = row.querySelector('[data-key]');
    showError({ field: input.dataset.key, message: row.querySelector('.msg').textContent.replace(/^[^:]*: /, '') });
    return;
  }
  const cfg = config();
  const err = validate(cfg);
  if (err) { showError(err); return; }
  runConfig = cfg;
  chunks = []; samples = 0; charts = null;
  $('results').hidden = true;
  $('progress-fill').style.width = '0%';
  $('status').textContent = 'Starting…';
  $('run').disabled = true;
  $('stop').disabled = false;
  app.state = 'running';
  app.summary = null;
  app.error = null;
  app.frameTimes = [];
  worker.postMessage({ type: 'run', config: cfg });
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
      if (typeof c === 'object' && c !== null) { td.textContent = num(c.v); td.dataset.metric = c.k; td.dataset.value = String(c.v); }
      else td.textContent = c;
      tr.append(td);
    }
    t.append(tr);
  };
  row(['output', 'ISE', 'IAE', 'ITAE', 'RMS error', 'max error', 'rise [s]', 'overshoot [%]', 'settling [s]', 'ss error', 'oscillations'], true);
  s.metrics.outputs.forEach((o, i) => {
    const ms = o.mean_step;
    const k = (f) => `outputs.${i}.${f}`;
    row([o.name, { k: k('ise'), v: o.ise }, { k: k('iae'), v: o.iae }, { k: k('itae'), v: o.itae }, { k: k('rms_error'), v: o.rms_error }, { k: k('max_error'), v: o.max_error },
      ms ? { k: k('mean_step.rise_time'), v: ms.rise_time } : '—', ms ? { k: k('mean_step.overshoot_pct'), v: ms.overshoot_pct } : '—',
      ms ? { k: k('mean_step.settling_time'), v: ms.settling_time } : '—', ms ? { k: k('mean_step.steady_state_error'), v: ms.steady_state_error } : '—',
      ms ? { k: k('mean_step.oscillations'), v: ms.oscillations } : '—']);
  });
  const st = s.metrics.solve_time;
  row(['solve time [µs]', 'mean', 'p50', 'p99', 'max', 'misses', 'budget'], true);
  row([meta ? meta.timing : '', { k: 'solve_time.mean_us', v: st.mean_us }, { k: 'solve_time.p50_us', v: st.p50_us }, { k: 'solve_time.p99_us', v: st.p99_us },
    { k: 'solve_time.max_us', v: st.max_us }, String(st.deadline_misses), num(st.budget_us, 0)]);
  row(['∫u² per input', ...s.metrics.input_energy.map((v, i) => ({ k: `input_energy.${i}`, v }))], false);
  row(['accumulated cost', { k: 'cost', v: s.metrics.cost }], false);
}

function download(name, text, type) {
  const a = document.createElement('a');
  a.href = URL.createObjectURL(new Blob([text], { type }));
  a.download = name;
  a.click();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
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
    const k = Math.min(samples - 1, Math.round(t / meta.control_period));
    drawRobot($('robot'), meta, ...sampleAt(k));
    if (k < samples - 1) replayTimer = requestAnimationFrame(step);
  };
  step();
}

// ---------- wiring ----------
fillSelect($('plant'), plantsFor(), sel.plant);
fillSelect($('controller'), controllersFor(sel.plant), sel.controller);
fillSelect($('scenario'), CAT.scenarios, sel.scenario);
for (const id of ['plant', 'controller', 'scenario']) $(id).addEventListener('change', onSelect);
buildForm();
$('run').addEventListener('click', run);
$('stop').addEventListener('click', () => { $('status').textContent = 'Stopping…'; worker.postMessage({ type: 'stop' }); });
$('logscale').addEventListener('change', () => { if (charts) { charts.set_log($('logscale').checked); charts.draw(true); } });
$('dl-csv').addEventListener('click', () => worker.postMessage({ type: 'export', format: 'csv' }));
$('dl-json').addEventListener('click', () => worker.postMessage({ type: 'export', format: 'json' }));
$('replay').addEventListener('click', replay);
window.addEventListener('resize', () => { if (charts) { for (const id of ['chart-angles', 'chart-inputs', 'chart-solve']) sizeCanvas($(id)); charts.draw(true); } });
newWorker();
$('run').disabled = false;
$('status').textContent = 'Ready';
app.state = 'idle';
app.readyMs = performance.now();
if (app.urlErrors.length) showError(app.urlErrors[0]);
if (query.get('autorun') === '1' && !app.urlErrors.length) run();
