// A pool of simulation workers (worker.js). Jobs wait in a queue and go to the first free
// worker; each job's messages are routed back to it by its id, and its promise resolves with
// the job's last message ('done', 'evaluated', 'error', or {type: 'stopped'}). Results are
// collected by the caller in job order, so the number of workers never changes a result.

let nextJob = 1;

export class Pool {
  /** `module`: the compiled wasm module every worker instantiates. */
  constructor(module, size, name = 'pool') {
    this.module = module;
    this.size = Math.max(1, size);
    this.name = name;
    this.slots = [];
    this.queue = [];
  }

  spawn() {
    const w = new Worker(new URL('./worker.js', import.meta.url), { type: 'module' });
    // Where memory can be shared (cross-origin isolated), a stop flag the worker reads inside
    // its slices: Stop is heard within 32 control steps, not at the end of a 30 ms slice.
    const stopFlag = self.crossOriginIsolated ? new Int32Array(new SharedArrayBuffer(4)) : null;
    w.postMessage({ type: 'init', module: this.module, stopFlag });
    const slot = { w, job: null, stopFlag };
    w.onmessage = (e) => this.onMessage(slot, e.data);
    w.onerror = (e) => {
      // A worker that died (a panic in wasm aborts it): fail its job, replace the worker.
      e.preventDefault && e.preventDefault();
      const job = slot.job;
      this.replace(slot);
      if (job) {
        const c = job.msg && job.msg.config;
        const cfg = c ? ` on ${c.plant} / ${c.controller} / ${c.scenario}` + (c.set && c.set.length ? ' with ' + c.set.map(([k, v]) => `${k}=${v}`).join(', ') : '') : '';
        job.resolve({ type: 'error', job: job.id, error: { field: 'worker', message: `the simulation worker died (${(e.message || 'unknown error').replace(/^Uncaught Error: /, '')})${cfg}; it has been restarted, the next run starts afresh` }, fatal: true });
      }
      this.pump();
      this.checkStopped();
    };
    return slot;
  }

  /** Terminate a slot's worker. Its successor is started a moment later (or at once by a job
   *  that needs it): starting a worker costs CPU the other workers need to hear a Stop. */
  replace(slot) {
    try { slot.w.terminate(); } catch (_) { /* gone */ }
    const i = this.slots.indexOf(slot);
    if (i >= 0) this.slots.splice(i, 1);
    slot.job = null;
    setTimeout(() => this.warm(), 250);
  }

  /** Start every worker now (they load while the page is idle, not at the first job). */
  warm() {
    while (this.slots.length < this.size) this.slots.push(this.spawn());
  }

  resize(size) {
    this.size = Math.max(1, size);
    while (this.slots.length > this.size) {
      const s = this.slots.pop();
      if (s.job) this.queue.unshift(s.job);
      s.w.terminate();
    }
    this.pump();
  }

  onMessage(slot, m) {
    const job = slot.job;
    if (m.type === 'export' || m.type === 'export-part') { this.onExport && this.onExport(m); return; }
    if (m.type === 'stopping') { slot.heard = job; this.checkStopped(); return; }
    if (!job || m.job !== job.id) return; // a late message of a job already given up
    job.spoke = true;
    if (job.onMessage) job.onMessage(m);
    if (m.type === 'done' || m.type === 'evaluated' || m.type === 'error') {
      slot.job = null;
      job.resolve(m);
      if (m.fatal) this.replace(slot);
      this.pump();
      this.checkStopped();
    }
  }

  /** Resolve the stop requests whose jobs have all stopped simulating. */
  checkStopped() {
    this.stopWaits = (this.stopWaits || []).filter((w) => {
      const ended = w.asked.every(([s, job]) => s.job !== job || s.heard === job);
      if (ended) w.resolve();
      return !ended;
    });
  }

  pump() {
    while (this.slots.length < this.size && this.queue.length) this.slots.push(this.spawn());
    for (const slot of this.slots) {
      if (slot.job || !this.queue.length) continue;
      const job = this.queue.shift();
      slot.job = job;
      job.started = performance.now();
      if (slot.stopFlag) Atomics.store(slot.stopFlag, 0, 0);
      slot.w.postMessage({ ...job.msg, job: job.id });
    }
  }

  /** Queue a message ({type: 'run' | 'evaluate', …}); `onMessage` sees every message of the job. */
  submit(msg, onMessage) {
    return new Promise((resolve) => {
      this.queue.push({ id: nextJob++, msg, onMessage, resolve });
      this.pump();
    });
  }

  busy() {
    return this.queue.length > 0 || this.slots.some((s) => s.job);
  }

  /** Ask running runs to stop (they send their 'done' at the end of the slice, with what they
   *  simulated); queued jobs are dropped. A worker that has not even heard the request
   *  within `graceMs` is busy in something a message cannot interrupt (building a controller
   *  whose design runs an experiment, such as pi-zn's Ziegler–Nichols search): it is
   *  terminated and replaced, its job resolved as stopped (nothing was simulated yet), so
   *  Stop answers within the grace in every state. 60 ms: a running worker hears the request
   *  within one 30 ms slice; one still calibrating (40 ms) is replaced, losing no samples.
   *  A job that has sent nothing yet is still being built (or calibrated): nothing to keep,
   *  so its worker is replaced at once rather than after the grace.
   *  Returns a promise that resolves once no asked job simulates any more: each has heard
   *  the request (a worker hears it between two advance calls, by the shared flag, or
   *  between slices, by the message; its run has ended there, and its
   *  summary — metrics over every sample, tens of ms for a long run — follows in 'done'),
   *  ended, or been replaced. */
  stopGracefully(graceMs = 60) {
    for (const job of this.queue.splice(0)) job.resolve({ type: 'stopped', job: job.id });
    for (const s of this.slots.filter((s) => s.job && !s.job.spoke)) {
      const job = s.job;
      this.replace(s);
      job.resolve({ type: 'stopped', job: job.id });
    }
    const asked = this.slots.filter((s) => s.job).map((s) => [s, s.job]);
    for (const [s] of asked) {
      if (s.stopFlag) Atomics.store(s.stopFlag, 0, 1);
      s.w.postMessage({ type: 'stop' });
    }
    const stopped = new Promise((resolve) => { (this.stopWaits ||= []).push({ asked, resolve }); });
    this.checkStopped();
    setTimeout(() => {
      for (const [s, job] of asked) {
        if (s.job !== job || s.heard === job) continue; // done, or finishing its slice
        this.replace(s);
        job.resolve({ type: 'stopped', job: job.id });
      }
      this.pump();
      this.checkStopped();
    }, graceMs);
    return stopped;
  }

  /** Stop now: drop queued jobs, terminate busy workers (a candidate's evaluation cannot be
   *  interrupted otherwise) and replace them. */
  stopNow() {
    for (const job of this.queue.splice(0)) job.resolve({ type: 'stopped', job: job.id });
    for (const s of [...this.slots]) {
      if (!s.job) continue;
      const job = s.job;
      this.replace(s);
      job.resolve({ type: 'stopped', job: job.id });
    }
  }

  /** The worker that ran the last job on slot 0 (exports of a single run). */
  post(msg) {
    if (!this.slots.length) this.slots.push(this.spawn());
    this.slots[0].w.postMessage(msg);
  }
}
