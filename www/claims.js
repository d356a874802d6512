// The papers' claims in the page: an experiment's claims panel, the scoreboard of every claim
// (`?claims=1`) and a claim's sweep as a heatmap (`?sweep=CLAIM_ID`). The verdicts come from
// the core (the experiment report's `claims`, `sweep_grid`), never from here: this module lays
// them out and runs the experiments and sweeps on the worker pool.

import { experiment_jobs, experiment_tuning, experiment_report, sweep_cells, sweep_grid, WebTuner, HeatmapChart } from './pkg/control_playground.js';

const MARK = { holds: '✔', fails: '✘', 'not-comparable': '–' };
const num = (v) => (typeof v !== 'number' ? '—' : Math.abs(v) >= 1e4 || (Math.abs(v) < 1e-3 && v !== 0) ? v.toExponential(3) : String(Number(v.toPrecision(4))));
const el = (tag, props = {}, ...kids) => {
  const e = Object.assign(document.createElement(tag), props);
  e.append(...kids);
  return e;
};

/// A page link to a claim's sweep.
export const sweepHref = (id) => `${location.pathname}?sweep=${encodeURIComponent(id)}`;

/// One row per claim: ✔ / ✘ / –, the paper's words and source, the paper's value, ours, the
/// role, and, while it does not hold, the reason with a link to its sweep.
export function renderClaims(table, claims) {
  table.replaceChildren();
  // The verdict column's header is for screen readers only (the column holds ✔ / ✘ / –).
  const verdict = el('th', {});
  verdict.append(el('span', { className: 'sr-only', textContent: 'verdict' }));
  table.append(el('tr', {}, verdict, ...['claim', 'paper', 'ours', 'role', 'why it does not hold'].map((h) => el('th', { textContent: h }))));
  for (const c of claims) {
    const tr = el('tr', { className: `claim ${c.verdict}` });
    tr.dataset.claim = c.id;
    tr.dataset.verdict = c.verdict;
    const mark = el('td', { className: 'mark', textContent: MARK[c.verdict] || '?', title: c.verdict });
    mark.setAttribute('aria-label', c.verdict);
    const what = el('td', {}, el('span', { textContent: c.statement }), el('br'), el('small', { className: 'source', textContent: `${c.source} · ${c.id}` }));
    const paper = el('td', { textContent: c.paper_text });
    const ours = el('td', { textContent: c.ours === null || c.ours === undefined ? '—' : `${num(c.ours)}${c.unit ? ` ${c.unit}` : ''}` });
    if (c.ours_note) ours.title = c.ours_note;
    const role = el('td', { textContent: c.role === 'calibration' ? 'calibration target (fitted)' : 'prediction' });
    const why = el('td', { className: 'why' });
    if (c.verdict !== 'holds' && c.reason) {
      why.append(el('strong', { textContent: `${c.reason_kind}: ` }), document.createTextNode(c.reason));
      if (c.ours_note) why.append(el('br'), el('small', { textContent: c.ours_note }));
      if (c.sweep) why.append(' ', el('a', { href: sweepHref(c.id), textContent: 'sweep' }));
    } else if (c.verdict === 'holds' && c.sweep) {
      why.append(el('a', { href: sweepHref(c.id), textContent: 'sweep' }));
    }
    tr.append(mark, what, paper, ours, role, why);
    table.append(tr);
  }
}

/// `{holds, fails, not_comparable, predictions}` in one line.
export function claimsLine(claims) {
  const n = (v) => claims.filter((c) => c.verdict === v).length;
  const pred = claims.filter((c) => c.role === 'prediction');
  return `${claims.length} claims: ${n('holds')} hold, ${n('fails')} fail, ${n('not-comparable')} not comparable; predictions ${pred.filter((c) => c.verdict === 'holds').length} of ${pred.length} hold`;
}

// A search on the pool; resolves with the tuner's report, or null when stopped.
async function search(pool, treq, stopped) {
  const tuner = new WebTuner(treq);
  const objective = tuner.objective().spec;
  const submitAll = (cands) => Promise.all(cands.map((c) => pool.submit({ type: 'evaluate', config: c, objective })));
  let cands = tuner.ask();
  while (cands) {
    const res = await submitAll(cands);
    if (stopped() || res.some((r) => r.type === 'stopped')) return null;
    tuner.tell(res.map((r) => (r.type === 'evaluated' ? r.result : { cost: 3e9, penalty: `worker failed: ${r.error ? r.error.message : r.type}` })));
    cands = tuner.ask();
  }
  return tuner.report();
}

const outcomeOf = (m) => ({ metrics: m.summary.metrics, params: m.summary.params, status: m.summary.status, inputs: m.summary.inputs });

/// An experiment's report computed on the pool, without drawing: its searches, then its runs
/// (what `experiment run` prints). `onStatus(text)` follows the phases; null when stopped.
export async function computeReport(pool, id, set, stopped, onStatus) {
  const treqs = experiment_tuning(id, set);
  if (treqs.length) onStatus(treqs.length > 1 ? `${treqs.length} searches side by side` : 'its search');
  const tuning = await Promise.all(treqs.map((treq) => search(pool, treq, stopped)));
  if (tuning.some((rep) => !rep)) return null;
  const tuned = tuning.map((rep) => rep.best.set);
  const jobs = experiment_jobs(id, set, treqs.length ? tuned : null);
  onStatus(`${jobs.length} runs`);
  const done = await Promise.all(jobs.map((j) => pool.submit({ type: 'run', config: j.config })));
  const failed = done.find((m) => m.type === 'error');
  if (failed) throw failed.error;
  if (done.some((m) => m.type !== 'done' || m.stopped) || stopped()) return null;
  return experiment_report(id, set, done.map(outcomeOf), treqs.length ? tuned : null, treqs.length ? tuning : null);
}

/// A claim's sweep computed on the pool: every cell's runs, then the grid. `onProgress(done,
/// total)` follows the cells; null when stopped.
export async function computeSweep(pool, claim, grid, set, stopped, onProgress) {
  const cells = sweep_cells(claim, grid, set);
  let finished = 0;
  const results = await Promise.all(cells.map(async (c) => {
    const done = await Promise.all(c.jobs.map((j) => pool.submit({ type: 'run', config: j.config })));
    onProgress(++finished, cells.length);
    const err = done.find((m) => m.type === 'error');
    if (err) return { error: `${err.error.field}: ${err.error.message}` };
    if (done.some((m) => m.type !== 'done' || m.stopped)) return null;
    return done.map(outcomeOf);
  }));
  if (stopped() || results.some((r) => r === null)) return null;
  return sweep_grid(claim, grid, set, results);
}

/// Draw a sweep's grid on `canvasId`, the default marked.
export function drawSweep(canvasId, g) {
  new HeatmapChart(canvasId).draw({
    title: `${g.claim}: where it holds`,
    params: g.params.map((p) => ({ key: p.key, values: p.values, log: p.log })),
    holds: g.holds,
    ours: g.ours,
    default: g.params.map((p) => (typeof p.default === 'number' ? p.default : null)),
  });
}

/// Every registered claim, paper by paper, from the experiment catalogue: `[[paper, [{claim,
/// experiment}]]]` for papers 1 to 5.
export function claimsByPaper(exps) {
  const out = [1, 2, 3, 4, 5].map((p) => [p, []]);
  for (const e of exps) {
    const p = Number((/^paper(\d)/.exec(e.id) || [])[1]);
    for (const c of e.claims || []) out[p - 1][1].push({ claim: c, experiment: e.id });
  }
  return out;
}
