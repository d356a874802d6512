// The page's link: what a URL asks for — a plant, controller and scenario or an experiment,
// parameter overrides, the page's flags — with an error naming each field it cannot take;
// and the link back from what the page shows. Pure (no DOM, no wasm): tests/unit/link.test.mjs.

/** Keys that are the page's own, not parameter overrides (and every `tune.` key). */
export const RESERVED = new Set(['plant', 'controller', 'scenario', 'autorun', 'embed', 'experiment', 'chart', 'tune', 'claims', 'sweep', 'grid', 'paper',
  'debug_panic_at', 'debug_pause_at', 'debug_worker_die_at', 'debug_wall_clock', 'debug_export_by_message']);
const FLAGS = ['autorun', 'embed', 'tune', 'claims', 'debug_wall_clock', 'debug_export_by_message'];
const STEPS = ['debug_panic_at', 'debug_pause_at', 'debug_worker_die_at'];
const CHARTS = ['phase', 'xy', 'signals', 'commands', 'none'];
export const isReserved = (k) => RESERVED.has(k) || k.startsWith('tune.');

const byId = (list, id) => list.find((e) => e.id === id);
const known = (list) => list.map((e) => e.id).join(', ');

/**
 * Read a link's query (`location.search`) against the catalogue `cat` ({plants, controllers,
 * scenarios}) and the experiments `exps`. Returns what it asks for; `errors` holds one
 * `{field, message}` per part it cannot take (the rest still applies, with the defaults).
 */
export function readLink(search, cat, exps) {
  const q = new URLSearchParams(search);
  const errors = [];
  const err = (field, message) => errors.push({ field, message });
  const controllersFor = (plant) => cat.controllers.filter((c) => c.plants.includes(plant));
  const pick = (kind, list, fallback) => {
    const want = q.get(kind);
    if (want === null) return fallback;
    if (byId(list, want)) return want;
    err(kind, `unknown ${kind} '${want}' in the link (known: ${known(list)})`);
    return fallback;
  };
  const plant = pick('plant', cat.plants, 'soft-joint');
  const sel = { plant, controller: pick('controller', controllersFor(plant), controllersFor(plant)[0].id), scenario: pick('scenario', cat.scenarios, 'step') };
  let experiment = q.get('experiment');
  if (experiment !== null && !byId(exps, experiment)) {
    err('experiment', `unknown experiment '${experiment}' in the link (known: ${known(exps)})`);
    experiment = null;
  }
  const flags = {};
  for (const f of FLAGS) {
    const v = q.get(f);
    flags[f] = v === '1';
    if (v !== null && v !== '1' && v !== '0') err(f, `expected 1 (or 0), got '${v}'`);
  }
  const integer = (key, lo, hi) => {
    const v = q.get(key);
    if (v === null) return null;
    if (/^\d+$/.test(v) && Number(v) >= lo && Number(v) <= hi) return Number(v);
    err(key, `expected an integer from ${lo} to ${hi}, got '${v}'`);
    return null;
  };
  const steps = Object.fromEntries(STEPS.map((k) => [k, integer(k, 0, 1e9)]));
  const paper = integer('paper', 1, 5);
  const grid = integer('grid', 2, 41);
  const workers = integer('tune.workers', 1, 8);
  let chart = q.get('chart');
  if (chart !== null && !CHARTS.includes(chart)) {
    err('chart', `unknown chart '${chart}' (${CHARTS.join(', ')})`);
    chart = null;
  }
  const overrides = new Map();
  for (const [k, v] of q.entries()) {
    if (isReserved(k)) continue;
    if (k.includes('.')) overrides.set(k, v);
    else err(k, `unknown link parameter '${k}' (overrides are written namespace.key=value)`);
  }
  const tune = {};
  for (const k of ['method', 'objective', 'iterations', 'agents', 'seed', 'workers']) if (q.get(`tune.${k}`) !== null) tune[k] = q.get(`tune.${k}`);
  return {
    sel, experiment, overrides, flags, chart, paper, grid, sweep: q.get('sweep'), workers,
    tune, tuneParams: q.getAll('tune.param'),
    debug: { panicAt: steps.debug_panic_at, pauseAt: steps.debug_pause_at, dieAt: steps.debug_worker_die_at },
    errors,
  };
}

/**
 * The link (`?…`) to what the page shows: an experiment with its overrides for every variant,
 * or a single run's configuration with its overrides (and the Tune panel's settings when it
 * is open); the fourth chart when it is not the default; `embed`; then `extra` (autorun).
 */
export function writeLink({ experiment = null, expSet = [], config = null, tune = null, chart = null, embed = false, extra = {} }) {
  const q = new URLSearchParams();
  if (experiment) {
    q.set('experiment', experiment);
    for (const [k, v] of expSet) q.append(k, v);
  } else {
    q.set('plant', config.plant); q.set('controller', config.controller); q.set('scenario', config.scenario);
    for (const [k, v] of config.set) q.set(k, v);
    if (tune) for (const [k, v] of tune) q.append(k, v);
  }
  if (chart) q.set('chart', chart);
  if (embed) q.set('embed', '1');
  for (const [k, v] of Object.entries(extra)) q.set(k, v);
  return `?${q}`;
}
