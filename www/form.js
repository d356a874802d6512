// The parameter form, generated from the core's catalogue: one row per parameter with its
// unit, range and documentation, layered defaults as the core resolves them, inline checks
// that mirror the core's. Angles are SI (rad) in the core, the CLI and links; the form shows
// degrees, as the papers do, and keeps the SI text of a value until it is edited, so links
// round-trip exactly.

const byId = (list, id) => list.find((e) => e.id === id);
const fmt = (v) => (Array.isArray(v) ? v.join(',') : String(v));
const DEG = 180 / Math.PI;
export const angular = (spec) => spec.unit === 'rad' || spec.unit === 'rad/s';
const shownUnit = (spec) => (spec.unit === 'rad' ? 'deg' : spec.unit === 'rad/s' ? 'deg/s' : spec.unit);
const tidy = (x) => String(Number(x.toPrecision(12)));
// A decimal number as the core parses it (Rust's f64 grammar, finite values): JavaScript's
// Number() also takes '0x10', '0b1' and '' (0), which the core refuses on Run.
const DECIMAL = /^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$/;
export const parseDecimal = (s) => (DECIMAL.test(s.trim()) ? Number(s.trim()) : NaN);
const mapNumbers = (text, f) => text.replace(/^\[|\]$/g, '').split(',').map((p) => (Number.isFinite(parseDecimal(p)) ? f(parseDecimal(p)) : p)).join(',');
export const toShown = (spec, si) => (angular(spec) && si.trim() !== '' ? mapNumbers(si, (v) => tidy(v * DEG)) : si);
export const toSI = (spec, shown) => (angular(spec) && shown.trim() !== '' ? mapNumbers(shown, (v) => String(v / DEG)) : shown);
const shownRange = (spec) => (angular(spec) ? [tidy(spec.min * DEG), tidy(spec.max * DEG)] : [spec.min, spec.max]);

// Client-side check mirroring the core's (the core validates again on Run); `text` is in the
// units shown.
function check(spec, text) {
  const t = text.trim();
  const k = angular(spec) ? 1 / DEG : 1;
  const inRange = (v) => Number.isFinite(v) && v * k >= spec.min && v * k <= spec.max;
  const num = parseDecimal;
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

export class Form {
  constructor(CAT, el, onChange) {
    this.CAT = CAT;
    this.el = el;
    this.onChange = onChange;
    this.sel = null;
    this.unknown = [];
  }

  // Layered defaults, as the core resolves them: built-in < scenario < plant paper settings.
  defaults() {
    const { CAT, sel } = this;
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
    return d;
  }

  specOf(key) {
    const { CAT, sel } = this;
    const [ns, k] = [key.slice(0, key.indexOf('.')), key.slice(key.indexOf('.') + 1)];
    const plant = byId(CAT.plants, sel.plant).params;
    const list = { plant, true: plant, model: plant, controller: byId(CAT.controllers, sel.controller).params, scenario: byId(CAT.scenarios, sel.scenario).params, sim: CAT.sim }[ns];
    return list ? list.find((s) => s.key === k) : undefined;
  }

  row(key, spec, value, def) {
    const row = document.createElement('div');
    row.className = 'param';
    row.dataset.key = key;
    const name = document.createElement('label');
    name.className = 'name';
    const unit = shownUnit(spec);
    const [lo, hi] = shownRange(spec);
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
      const group = row.closest('details.group');
      if (group) this.count(group);
    };
    input.refresh = refresh;
    input.addEventListener('input', () => { refresh(); this.onChange(); });
    input.addEventListener('change', () => { refresh(); this.onChange(); });
    refresh();
    return row;
  }

  /** Build for `sel` = {plant, controller, scenario} with SI overrides (a Map key → value). */
  build(sel, urlOverrides) {
    this.sel = sel;
    const { CAT, el } = this;
    el.replaceChildren();
    const d = this.defaults();
    const sections = [
      ['plant', `Plant: ${byId(CAT.plants, sel.plant).name}`, byId(CAT.plants, sel.plant).params],
      ['controller', `Controller: ${byId(CAT.controllers, sel.controller).name}`, byId(CAT.controllers, sel.controller).params],
      ['scenario', `Scenario: ${byId(CAT.scenarios, sel.scenario).name}`, byId(CAT.scenarios, sel.scenario).params],
      ['sim', 'Simulation', CAT.sim],
    ];
    // One collapsed group per namespace (a student sees four lines, not 100 fields, before
    // the charts); a group opens where the link changed one of its values.
    sections.push(['true', 'True plant differs from the model (parameter variation)', byId(CAT.plants, sel.plant).params]);
    for (const [ns, title, specs] of sections) {
      const group = document.createElement('details');
      group.className = 'group';
      group.dataset.ns = ns;
      const summary = document.createElement('summary');
      summary.append(Object.assign(document.createElement('span'), { className: 'title', textContent: title }), Object.assign(document.createElement('span'), { className: 'count' }));
      group.append(summary);
      for (const s of specs) {
        const key = `${ns}.${s.key}`;
        group.append(this.row(key, s, urlOverrides.get(key) ?? d.get(key), d.get(key)));
      }
      if ([...urlOverrides.keys()].some((k) => k.startsWith(ns + '.'))) group.open = true;
      el.append(group);
      this.count(group);
    }
    // Unknown override keys from the link are reported, not silently dropped.
    this.unknown = [...urlOverrides.keys()].filter((k) => !this.specOf(k)).map((k) => ({ field: k, message: 'unknown parameter in the link' }));
  }

  // A group's summary: how many values it holds, how many differ from the defaults, and
  // whether one is invalid (so that a closed group does not hide an error).
  count(group) {
    const rows = group.querySelectorAll('.param');
    const changed = group.querySelectorAll('.param.changed').length, invalid = group.querySelectorAll('.param.invalid').length;
    const parts = [`${rows.length} values`];
    if (changed) parts.push(`${changed} changed`);
    if (invalid) parts.push(`${invalid} invalid`);
    group.querySelector('summary .count').textContent = ` · ${parts.join(', ')}`;
    group.classList.toggle('invalid', invalid > 0);
  }

  /** Open the group that holds `key` (a test, a student's error, Apply best). */
  reveal(key) {
    const group = this.input(key)?.closest('details.group');
    if (group) group.open = true;
  }

  inputs() {
    return [...this.el.querySelectorAll('input[data-key], select[data-key]')];
  }

  input(key) {
    return this.el.querySelector(`input[data-key="${key}"], select[data-key="${key}"]`);
  }

  /** The changed values as [key, SI value] pairs. */
  overrides() {
    const set = [];
    for (const input of this.inputs()) {
      const v = input.value.trim();
      if (v === input.dataset.default) continue;
      set.push([input.dataset.key, v === input.dataset.shown ? input.dataset.si : toSI(input.spec, v)]);
    }
    return set;
  }

  /** The value in force (SI) of `key`. */
  value(key) {
    const input = this.input(key);
    if (!input) return undefined;
    const v = input.value.trim();
    return v === input.dataset.shown ? input.dataset.si : toSI(input.spec, v);
  }

  /** Set `key` to an SI value (Apply best); false if the form has no such field. */
  setValue(key, si) {
    const input = this.input(key);
    if (!input) return false;
    input.dataset.si = si;
    input.dataset.shown = toShown(input.spec, si);
    input.value = input.dataset.shown;
    input.refresh();
    this.reveal(key);
    return true;
  }

  /** Re-check every field; the first invalid one as {field, message}, or null. */
  firstInvalid() {
    for (const input of this.inputs()) input.refresh();
    const row = this.el.querySelector('.param.invalid');
    if (!row) return null;
    const input = row.querySelector('[data-key]');
    return { field: input.dataset.key, message: row.querySelector('.msg').textContent.replace(/^[^:]*: /, '') };
  }

  /** Mark the field the core rejected. */
  mark(err) {
    const input = this.input(err.field);
    if (!input) return;
    const row = input.closest('.param');
    row.classList.add('invalid');
    row.querySelector('.msg').textContent = `${err.field}: ${err.message}`;
    const group = row.closest('details.group');
    if (group) { group.open = true; this.count(group); }
    input.focus();
  }

  /** Numeric parameters of the current configuration, for the Tune panel: controller first. */
  numeric() {
    const out = [];
    for (const input of this.inputs()) {
      const s = input.spec;
      if (!['real', 'integer', 'vector'].includes(s.type) || input.dataset.key.startsWith('true.')) continue;
      out.push({ key: input.dataset.key, spec: s, si: this.value(input.dataset.key) });
    }
    const rank = (k) => ['controller', 'plant', 'scenario', 'sim'].indexOf(k.slice(0, k.indexOf('.')));
    return out.sort((a, b) => rank(a.key) - rank(b.key));
  }
}
