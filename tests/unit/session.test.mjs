// Unit tests of the page's activity state machine (www/session.js): one activity at a time,
// status lines that stay true after the end, stale ends ignored.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { Session, ACTIVITIES, ENDS, experimentLine } from '../../www/session.js';

const ready = () => { const s = new Session(); s.ready('Ready'); return s; };

test('an activity begins, says its progress and ends in the state its end names', () => {
  const s = ready();
  assert.equal(s.state, 'idle');
  const t = s.begin('experiment', 'Running 15 runs on 2 workers…');
  assert.equal(s.busy, true);
  assert.equal(s.state, 'experiment');
  assert.equal(s.say('7 of 15 runs done', t), true);
  assert.equal(s.line, '7 of 15 runs done');
  assert.equal(s.end('done', 'Finished in 3.1 s (15 runs)', t), true);
  assert.equal(s.state, 'done');
  assert.equal(s.busy, false);
  assert.equal(s.line, 'Finished in 3.1 s (15 runs)');
  // Each end leaves its own state; a failure leaves the page idle.
  for (const [how, state] of Object.entries(ENDS)) {
    const k = s.begin('running', 'Starting…');
    s.end(how, how, k);
    assert.equal(s.state, state, how);
  }
  assert.equal(ENDS.failed, 'idle');
});

test('one activity at a time: a second begin is refused, naming both', () => {
  const s = ready();
  s.begin('tuning', 'Tuning…');
  assert.throws(() => s.begin('running', 'Starting…'), /'running' while 'tuning' is on/);
  assert.throws(() => new Session().begin('running', 'x'), /before the module has loaded/);
  assert.throws(() => s.begin('dancing', 'x'), /unknown activity 'dancing'/);
  assert.equal(ACTIVITIES.length, 6);
});

test('the status line of an ended activity stays: late progress and stale ends change nothing', () => {
  const s = ready();
  const first = s.begin('experiment', 'Running 2 runs on 2 workers…');
  s.end('failed', 'Not running: sim.duration must be positive', first);
  // A variant's message that arrives after the error (the bug of issue 26: "Running 2 runs"
  // after the error).
  assert.equal(s.say('1 of 2 runs done', first), false);
  assert.equal(s.line, 'Not running: sim.duration must be positive');
  assert.equal(s.state, 'idle');
  // A second end of the same activity, and the end of an earlier one during a later one.
  assert.equal(s.end('done', 'Finished', first), false);
  const second = s.begin('running', 'Starting…');
  assert.equal(s.end('done', 'Finished · 900× real time', first), false);
  assert.equal(s.state, 'running');
  assert.equal(s.say('t = 1.0 s', first), false);
  assert.equal(s.say('t = 1.0 s', second), true);
  assert.equal(s.end('done', 'Finished · 900× real time', second), true);
  assert.equal(s.count, 2);
});

test('Stop: the line says stopping until the end, which says how it ended', () => {
  const s = ready();
  const t = s.begin('tuning', 'Tuning: iteration 1 of 400');
  assert.equal(s.stop('Stopping…'), true);
  assert.equal(s.stopping, true);
  assert.equal(s.say('Tuning: iteration 272 of 400', t), false, 'no progress over "Stopping…"');
  assert.equal(s.line, 'Stopping…');
  s.end('stopped', 'Tuning stopped: best cost 1.5 after 272 runs', t);
  assert.equal(s.state, 'stopped');
  assert.equal(s.stopping, false);
  assert.equal(s.stop('Stopping…'), false, 'nothing to stop');
  assert.equal(s.line, 'Tuning stopped: best cost 1.5 after 272 runs');
});

test('an error before anything began leaves the page idle with the error line, never over a busy one', () => {
  const s = ready();
  assert.equal(s.refuse('controller.kp: expected a number, got "0x10"'), true);
  assert.equal(s.state, 'idle');
  s.begin('running', 'Starting…');
  assert.equal(s.refuse('x'), false);
  assert.equal(s.line, 'Starting…');
  // A loading page keeps loading (the error is shown apart).
  const l = new Session();
  assert.equal(l.refuse('plant: unknown plant'), true);
  assert.equal(l.state, 'loading');
});

test('an experiment\'s finished line counts its searches and runs and gives its whole time', () => {
  assert.equal(experimentLine(3.14, 0, 15), 'Finished in 3.1 s (15 runs)');
  assert.equal(experimentLine(12.04, 1, 2), 'Finished in 12.0 s (a search, then 2 runs)');
  assert.equal(experimentLine(47.7, 2, 5), 'Finished in 47.7 s (2 searches, then 5 runs)');
});

test('Stop that takes effect before the summary: stopped at once, the summary then only refines the line', () => {
  const s = ready();
  const t = s.begin('experiment', 'Running 15 runs on 2 workers…');
  s.stop('Stopping…');
  assert.equal(s.halted('Stopped · summarising what was simulated…', t), true);
  assert.equal(s.state, 'stopped');
  assert.equal(s.busy, false);
  assert.equal(s.say('9 of 15 runs done', t), false);
  assert.equal(s.end('stopped', 'Stopped: the summary covers what was simulated', t), true);
  assert.equal(s.line, 'Stopped: the summary covers what was simulated');
  // Once summarised, nothing more changes it; a new activity can begin.
  assert.equal(s.end('done', 'Finished', t), false);
  assert.equal(s.state, 'stopped');
  const u = s.begin('running', 'Starting…');
  assert.equal(s.halted('x', t), false, 'a stale halt');
  assert.equal(u, t + 1);
});

test('a remark while idle replaces the line; never while busy', () => {
  const s = ready();
  assert.equal(s.note('Kept as #1 Two-stage: the next run is drawn beside it'), true);
  assert.equal(s.state, 'idle');
  s.begin('running', 'Starting…');
  assert.equal(s.note('Best parameters applied'), false);
  assert.equal(s.line, 'Starting…');
});
