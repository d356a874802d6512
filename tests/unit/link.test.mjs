// Unit tests of the page's link module (www/link.js): URL -> what the page runs, with errors
// that name their field, and back. A small catalogue stands in for the core's.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readLink, writeLink } from '../../www/link.js';

const CAT = {
  plants: [{ id: 'soft-joint' }, { id: 'scara' }],
  controllers: [{ id: 'pid', plants: ['soft-joint', 'scara'] }, { id: 'mpc-linear', plants: ['soft-joint'] }, { id: 'ctc-pd', plants: ['scara'] }],
  scenarios: [{ id: 'step' }, { id: 'line' }],
};
const EXPS = [{ id: 'paper3-line' }, { id: 'paper4-models' }];
const read = (q) => readLink(q, CAT, EXPS);
const fields = (r) => r.errors.map((e) => e.field);

test('a full link is read as asked: the selection, the overrides in order, the flags, the Tune settings', () => {
  const r = read('?plant=scara&controller=ctc-pd&scenario=line&sim.duration=2.5&controller.kp=1e3&autorun=1&embed=1&chart=xy&tune=1&tune.method=pso&tune.workers=2&tune.param=controller.kp%3D1%3A40%3Alog&tune.param=controller.kd%3D0%3A2');
  assert.deepEqual(r.errors, []);
  assert.deepEqual(r.sel, { plant: 'scara', controller: 'ctc-pd', scenario: 'line' });
  assert.deepEqual([...r.overrides], [['sim.duration', '2.5'], ['controller.kp', '1e3']]);
  assert.equal(r.flags.autorun && r.flags.embed && r.flags.tune, true);
  assert.equal(r.flags.claims, false);
  assert.equal(r.chart, 'xy');
  assert.equal(r.workers, 2);
  assert.deepEqual(r.tune, { method: 'pso', workers: '2' });
  assert.deepEqual(r.tuneParams, ['controller.kp=1:40:log', 'controller.kd=0:2']);
  assert.equal(r.experiment, null);
});

test('what a link cannot take is an error naming its field, and the rest falls back to the defaults', () => {
  const r = read('?plant=robot&scenario=zigzag&experiment=paper9&wobble=1&autorun=yes&tune.workers=9&chart=pie&debug_panic_at=abc&paper=7&grid=1');
  assert.deepEqual(fields(r), ['plant', 'scenario', 'experiment', 'autorun', 'debug_panic_at', 'paper', 'grid', 'tune.workers', 'chart', 'wobble']);
  assert.match(r.errors[0].message, /unknown plant 'robot' in the link \(known: soft-joint, scara\)/);
  assert.match(r.errors[3].message, /expected 1 \(or 0\), got 'yes'/);
  assert.match(r.errors.at(-1).message, /namespace\.key=value/);
  assert.deepEqual(r.sel, { plant: 'soft-joint', controller: 'pid', scenario: 'step' });
  assert.equal(r.experiment, null);
  assert.equal(r.flags.autorun, false);
  assert.equal(r.workers, null);
  assert.equal(r.debug.panicAt, null);
  assert.equal(r.chart, null);
  // A controller that cannot drive the plant is named, with the ones that can.
  const c = read('?plant=scara&controller=mpc-linear');
  assert.deepEqual(fields(c), ['controller']);
  assert.match(c.errors[0].message, /known: pid, ctc-pd\)/);
  assert.equal(c.sel.controller, 'pid');
  // 0 is a valid flag value (off), a step of 0 a valid test hook.
  const z = read('?autorun=0&debug_pause_at=0');
  assert.deepEqual(z.errors, []);
  assert.equal(z.flags.autorun, false);
  assert.equal(z.debug.pauseAt, 0);
});

test('the link written from a configuration reads back as the same configuration, values untouched', () => {
  const config = { plant: 'scara', controller: 'pid', scenario: 'line', set: [['scenario.note', 'a&b=c d'], ['true.i1', '0.7194'], ['sim.duration', '1e1']] };
  const tune = [['tune', '1'], ['tune.method', 'nelder-mead'], ['tune.param', 'controller.kp=1:40:log']];
  const q = writeLink({ config, tune, chart: 'signals', embed: true, extra: { autorun: '1' } });
  const r = read(q);
  assert.deepEqual(r.errors, []);
  assert.deepEqual(r.sel, { plant: 'scara', controller: 'pid', scenario: 'line' });
  assert.deepEqual([...r.overrides], config.set);
  assert.deepEqual(r.tuneParams, ['controller.kp=1:40:log']);
  assert.equal(r.tune.method, 'nelder-mead');
  assert.deepEqual([r.chart, r.flags.embed, r.flags.autorun, r.flags.tune], ['signals', true, true, true]);
  // An experiment's link carries its overrides for every variant, repeated keys kept.
  const e = read(writeLink({ experiment: 'paper4-models', expSet: [['sim.duration', '20'], ['sim.noise', '0.001']] }));
  assert.equal(e.experiment, 'paper4-models');
  assert.deepEqual([...e.overrides], [['sim.duration', '20'], ['sim.noise', '0.001']]);
  assert.equal(e.flags.embed, false);
});
