// Unit tests of the Start-here cards' data (www/start.js) against the core's own lists, read
// from the built wasm module (www/pkg, which `cargo xtask test` builds before this runs).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { CARDS } from '../../www/start.js';
import init, { catalog, experiments, experiment_jobs, robot_picture, validate } from '../../www/pkg/control_playground.js';

await init({ module_or_path: readFileSync(new URL('../../www/pkg/control_playground_bg.wasm', import.meta.url)) });

test('each card names a plant and an experiment the core has, one card per paper, the experiment on that plant', () => {
  const plants = new Set(catalog().plants.map((p) => p.id));
  const exps = new Map(experiments().map((e) => [e.id, e]));
  assert.deepEqual(CARDS.map((c) => c.paper), [1, 2, 3, 4, 5]);
  for (const c of CARDS) {
    assert.ok(plants.has(c.plant), `${c.plant} is no plant`);
    const e = exps.get(c.experiment);
    assert.ok(e, `${c.experiment} is no experiment`);
    assert.ok(e.variants.some((v) => v.plant === c.plant), `${c.experiment} does not run ${c.plant}`);
    assert.match(e.paper, new RegExp(`^Paper ${c.paper} `), c.experiment);
    const pic = robot_picture(c.plant);
    assert.equal(pic.meta.plant, c.plant);
  }
});

test('every override a card tells a student to try is one its experiment accepts', () => {
  let seen = 0;
  for (const c of CARDS) {
    const set = [...c.tryThis.matchAll(/\b([a-z]+\.[a-z_0-9]+)=([^\s,;)]+)/g)].map((m) => [m[1], m[2]]);
    seen += set.length;
    const jobs = experiment_jobs(c.experiment, set, null);
    for (const j of jobs) {
      for (const [k, v] of set) assert.ok(j.config.set.some(([jk, jv]) => jk === k && jv === v), `${c.experiment} / ${j.variant}: ${k}=${v} not applied`);
      assert.equal(validate(j.config), null, `${c.experiment} / ${j.variant}`);
    }
  }
  assert.ok(seen >= 1);
  // The check can fail: an override out of range is named.
  const [bad] = experiment_jobs('paper2-cases', [['sim.noise', '-1']], null);
  assert.equal(validate(bad.config).field, 'sim.noise');
});
