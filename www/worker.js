// Simulation worker. Runs one job at a time:
// - 'run': steps a WebRun in slices so Stop is answered at once, streaming batches of samples
//   about 30 times a second (single runs, experiment variants, the tuner's best run);
// - 'evaluate': runs a tuning candidate to the end and prices it with the objective;
// - 'train': trains paper 4's learned model epoch by epoch, streaming the loss per epoch, so
//   Stop is answered between epochs (the best network so far is kept).
// Every message back carries the job id it belongs to.
import init, { WebRun, WebTrainer, evaluate, last_panic } from './pkg/control_playground.js';

// The page sends the module it compiled ('init', first message): compiled once, shared by
// every worker (V8 shares the code, optimised tiers included), instead of each worker
// fetching and compiling its own copy.
let resolveModule;
let wasm = null; // the instance's exports (its memory's size is reported with each run)
const ready = new Promise((r) => { resolveModule = r; }).then((module) => init({ module_or_path: module })).then((w) => { wasm = w; });
let run = null;
let stopRequested = false;
// Cross-origin isolated pages share a stop flag with the pool (Pool.spawn): set, it is seen
// between two advance(32) calls, inside a slice, instead of at the slice's end.
let stopFlag = null;
function stopAsked() {
  if (!stopRequested && stopFlag && Atomics.load(stopFlag, 0) === 1) {
    stopRequested = true;
    self.postMessage({ type: 'stopping' });
  }
  return stopRequested;
}
let token = 0; // identifies the current run; a new run or stop invalidates older loops

const SLICE_MS = 30;

function errorOf(e) {
  if (e && typeof e === 'object' && 'field' in e) return { field: e.field, message: e.message };
  return { field: 'internal', message: String(e && e.message ? e.message : e) };
}

// A trap in wasm (a Rust panic aborts): the instance is not to be trusted again, so the error
// is fatal (the pool replaces this worker) and says what panicked and on which configuration.
function isTrap(e) {
  return e instanceof WebAssembly.RuntimeError;
}
function panicError(e, config) {
  let what = '';
  try { what = last_panic(); } catch (_) { /* the instance is gone too */ }
  const cfg = config ? `${config.plant} / ${config.controller} / ${config.scenario}` + (config.set && config.set.length ? ' with ' + config.set.map(([k, v]) => `${k}=${v}`).join(', ') : '') : 'unknown';
  return { field: 'panic', message: `the simulation crashed (${what || e.message}) on ${cfg}; its worker was restarted, the next run starts afresh` };
}
function failure(e, config) {
  return isTrap(e) ? { error: panicError(e, config), fatal: true } : { error: errorOf(e) };
}

// Resolution of performance.now(): the smallest non-zero step seen.
function clockResolutionUs() {
  let best = Infinity;
  for (let i = 0; i < 50; i++) {
    const a = performance.now();
    let b = a;
    while (b === a) b = performance.now();
    best = Math.min(best, (b - a) * 1000);
  }
  return best;
}

function startRun(msg) {
  token += 1;
  const mine = token;
  const job = msg.job;
  stopRequested = false;
  if (run) {
    try { run.free(); } catch (_) { /* already consumed */ }
    run = null;
  }
  try {
    run = new WebRun(msg.config);
    if (Number.isInteger(msg.panicAt)) run.debug_panic_at(msg.panicAt);
    if (Number.isInteger(msg.pauseAt)) run.debug_pause_at(msg.pauseAt, 30);
  } catch (e) {
    self.postMessage({ type: 'error', job, ...failure(e, msg.config) });
    return;
  }
  // Solve times: a single solve here often takes less than the browser's clock step
  // (≈5 µs when cross-origin isolated, ≈100 µs otherwise). Calibrate a per-iteration cost;
  // keep per-solve wall-clock timing when one solve spans ten clock steps or more (an MPC).
  // A tuner's best-so-far run is drawn for its trajectory only: no calibration (40 ms of
  // CPU the candidates' workers would lose), solve times by the wall clock.
  const res = clockResolutionUs();
  let cost = 0;
  if (msg.quick) run.use_wall_timing(res);
  else {
    cost = run.calibrate(40);
    if (self.crossOriginIsolated && run.calibrated_solve_us() > 10 * res) run.use_wall_timing(res);
    else run.use_clock_scale(res);
  }
  const meta = run.meta();
  self.postMessage({ type: 'meta', job, meta, clock: { resolutionUs: res, isolated: !!self.crossOriginIsolated, costUs: cost, solveUs: run.calibrated_solve_us(), quick: !!msg.quick } });
  const t0 = performance.now();
  const loop = () => {
    if (mine !== token) return;
    let running = true;
    try {
      const start = performance.now();
      while (running && !stopAsked() && performance.now() - start < SLICE_MS) running = run.advance(32);
      const batch = run.take_batch();
      const wall = (performance.now() - t0) / 1000;
      const simTime = run.sim_time();
      self.postMessage({ type: 'batch', job, batch, progress: run.progress(), simTime, rtf: simTime / Math.max(wall, 1e-9) });
      if (Number.isInteger(msg.dieAt) && simTime >= msg.dieAt * meta.control_period) {
        // Test hook (the page's debug_worker_die_at): the worker dies — it closes itself, so
        // it answers nothing more, and reports an uncaught error, as a worker that hits a
        // bug in this file or is killed for its memory would.
        setTimeout(() => { self.close(); throw new Error(`worker killed by the test hook at control step ${msg.dieAt}`); }, 0);
        return;
      }
      if (running && !stopRequested) {
        setTimeout(loop, 0);
        return;
      }
      const summary = run.finish();
      self.postMessage({ type: 'done', job, summary, stopped: stopRequested && running, wall, memoryBytes: wasm.memory.buffer.byteLength });
    } catch (e) {
      self.postMessage({ type: 'error', job, error: isTrap(e) ? panicError(e, msg.config) : errorOf(e), fatal: true });
    }
  };
  loop();
}

function startTraining(msg) {
  token += 1;
  const mine = token;
  const job = msg.job;
  stopRequested = false;
  let t;
  try {
    t = new WebTrainer(msg.config);
  } catch (e) {
    self.postMessage({ type: 'error', job, ...failure(e, msg.config) });
    return;
  }
  const maxEpochs = t.max_epochs();
  const t0 = performance.now();
  let epochs = 0;
  const loop = () => {
    if (mine !== token) { t.free(); return; }
    try {
      const start = performance.now();
      const losses = [];
      // Eight mini-batches per call (~0.5 ms): an epoch on a large bench outlasts a slice, and
      // Stop is heard only between slices.
      while (!t.finished() && !stopAsked() && performance.now() - start < SLICE_MS) {
        const e = t.batches(8);
        if (e) { losses.push(e); epochs += 1; }
      }
      self.postMessage({ type: 'epochs', job, losses, maxEpochs });
      if (!t.finished() && !stopRequested) { setTimeout(loop, 0); return; }
      // Stopped inside the first epoch: no trained network to keep.
      const weights = epochs > 0 ? t.weights_json() : '';
      t.free();
      self.postMessage({ type: 'done', job, weights, stopped: stopRequested, wall: (performance.now() - t0) / 1000 });
    } catch (e) {
      self.postMessage({ type: 'error', job, error: isTrap(e) ? panicError(e, msg.config) : errorOf(e), fatal: true });
    }
  };
  loop();
}

// A download, built on request (serialising a long run takes longer than a Stop may) in parts
// of EXPORT_ROWS samples: an hour at 1 kHz is about 1.3 GB of CSV, longer than the longest
// string the browser holds and over what it keeps of a Blob in memory (in Chromium here a
// Blob of 700 MB could not be read back; 400 MB could). So the parts go to a file in the
// origin's private file system (OPFS, written through a sync access handle: on disk, never
// whole in memory), which the page then downloads. Where OPFS is missing (an old browser, a
// private window) the parts are posted one by one and joined into a Blob by the page — fine
// up to a few hundred MB. Written in slices, so a new run is not held up; a new run (token)
// abandons it.
const EXPORT_ROWS = 1024;
let exports = 0;
async function exportFile(format) {
  try {
    const dir = await navigator.storage.getDirectory();
    // One export file at a time (the last one's download has been read by now): the storage
    // of a private window can be small (Chromium's held one 1.3 GB file, not two).
    for await (const name of dir.keys()) if (name.startsWith('export-')) await dir.removeEntry(name).catch(() => {});
    const name = `export-${++exports}.${format}`;
    const handle = await (await dir.getFileHandle(name, { create: true })).createSyncAccessHandle();
    return { name, handle, at: 0 };
  } catch (_) {
    return null; // no OPFS here: parts by message
  }
}
async function exportRun(format, byMessage) {
  const mine = token, r = run;
  let parts = 0;
  try {
    if (!r) throw { field: 'export', message: 'no run to download' };
    r.export_begin(format, EXPORT_ROWS);
  } catch (e) {
    self.postMessage({ type: 'export', format, error: errorOf(e) });
    return;
  }
  const file = byMessage ? null : await exportFile(format);
  const enc = new TextEncoder();
  const fail = (e) => {
    if (file) file.handle.close();
    self.postMessage({ type: 'export', format, error: { field: 'export', message: `could not write the file: ${e && e.message ? e.message : e}; the CLI's run command prints the same text` } });
  };
  const slice = () => {
    if (mine !== token) { if (file) file.handle.close(); self.postMessage({ type: 'export', format, aborted: true }); return; }
    const start = performance.now();
    let p = null;
    try {
      while (performance.now() - start < SLICE_MS && (p = r.export_next()) !== undefined) {
        if (file) {
          const bytes = enc.encode(p);
          // A full store does not throw in Chromium: the count written comes back wrong.
          if (file.handle.write(bytes, { at: file.at }) !== bytes.length) throw new Error(`the browser's storage for this site is full after ${(file.at / 2 ** 20).toFixed(0)} MB`);
          file.at += bytes.length;
        }
        else self.postMessage({ type: 'export-part', text: p });
        parts += 1;
      }
    } catch (e) { fail(e); return; }
    if (p !== undefined) { setTimeout(slice, 0); return; }
    if (file) { file.handle.flush(); file.handle.close(); }
    self.postMessage({ type: 'export', format, parts, file: file && file.name, bytes: file ? file.at : undefined });
  };
  slice();
}

self.onmessage = async (ev) => {
  const msg = ev.data;
  if (msg.type === 'init') {
    stopFlag = msg.stopFlag || null;
    resolveModule(msg.module);
    return;
  }
  try {
    await ready;
  } catch (e) {
    self.postMessage({ type: 'error', job: msg.job, error: { field: 'wasm', message: 'could not load the module: ' + e }, fatal: true });
    return;
  }
  if (msg.type === 'stop') {
    stopRequested = true;
    // Heard between two slices: the pool now waits for this run's 'done' instead of
    // terminating the worker (see Pool.stopGracefully).
    self.postMessage({ type: 'stopping' });
    return;
  }
  if (msg.type === 'export') {
    exportRun(msg.format, msg.byMessage);
    return;
  }
  if (msg.type === 'evaluate') {
    const t0 = performance.now();
    try {
      const result = evaluate(msg.config, msg.objective);
      self.postMessage({ type: 'evaluated', job: msg.job, result, ms: performance.now() - t0 });
    } catch (e) {
      self.postMessage({ type: 'error', job: msg.job, ...failure(e, msg.config) });
    }
    return;
  }
  if (msg.type === 'run') startRun(msg);
  if (msg.type === 'train') startTraining(msg);
};
