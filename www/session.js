// The page's one activity at a time — a run, an experiment, a tuning search, a network's
// training, the claims scoreboard, a sweep — as a state machine without the DOM: which
// activity is on, how it ended, and the status line that says so. app.js begins and ends
// activities through it and shows `line`; tests/unit/session.test.mjs checks every
// transition.
//
// What it guarantees, whatever order the workers' messages arrive in:
// - one activity at a time (`begin` while busy is refused);
// - the status line of an ended activity stays: a progress line that arrives after the end
//   (a variant's last message, a search's last iteration) is ignored, and so is the end of
//   an earlier activity (its token is stale);
// - every end says how it ended: `done`, `stopped`, `failed` (the error is shown apart; the
//   page is idle again), or the activity's own result (`trained`, `tuned`).

/** What the page can be busy with (`app.state` while it is on). */
export const ACTIVITIES = ['running', 'experiment', 'tuning', 'training', 'claims', 'sweep'];

/** How an activity ends, and the state each end leaves (`app.state` after it). */
export const ENDS = { done: 'done', stopped: 'stopped', failed: 'idle', trained: 'trained', tuned: 'tuned' };

export class Session {
  constructor() {
    this.state = 'loading';
    this.line = 'Loading…';
    /** Activities begun so far: each one's token (a test tells this run's end from the last's). */
    this.count = 0;
    /** Stop was asked for the current activity (its end may still be `done`: it had finished). */
    this.stopping = false;
    /** Stopped, its summary still to come (`halted`). */
    this.summarising = false;
  }

  get busy() {
    return ACTIVITIES.includes(this.state);
  }

  /** The module has loaded: the page waits for the user. */
  ready(line = '') {
    if (this.state !== 'loading') throw new Error(`ready() while '${this.state}'`);
    this.state = 'idle';
    this.line = line;
  }

  /** Begin `activity` with its first status line; its token, for `end`. */
  begin(activity, line) {
    if (!ACTIVITIES.includes(activity)) throw new Error(`unknown activity '${activity}' (known: ${ACTIVITIES.join(', ')})`);
    if (this.state === 'loading') throw new Error(`'${activity}' before the module has loaded`);
    if (this.busy) throw new Error(`'${activity}' while '${this.state}' is on`);
    this.state = activity;
    this.line = line;
    this.stopping = false;
    this.summarising = false;
    this.count += 1;
    return this.count;
  }

  /** A progress line of the current activity; ignored once it has ended or been stopped. */
  say(line, token = this.count) {
    if (!this.busy || token !== this.count || this.stopping) return false;
    this.line = line;
    return true;
  }

  /** Stop was pressed: the line says so until the activity ends. False when nothing is on. */
  stop(line) {
    if (!this.busy) return false;
    this.stopping = true;
    this.line = line;
    return true;
  }

  /**
   * The current activity ended `how` (one of ENDS), with its last line. The end of an earlier
   * activity (a stale token), or a second end, changes nothing and returns false.
   */
  end(how, line, token = this.count) {
    if (!(how in ENDS)) throw new Error(`unknown end '${how}' (known: ${Object.keys(ENDS).join(', ')})`);
    if (token !== this.count) return false;
    if (!this.busy && !(this.summarising && this.state === 'stopped')) return false;
    this.state = ENDS[how];
    this.line = line;
    this.stopping = false;
    this.summarising = false;
    return true;
  }

  /**
   * Stop took effect: the activity no longer runs and its summary over what it simulated
   * follows. The state is `stopped` at once; the `end` that brings the summary only replaces
   * the line (and may say `done`, when everything had finished before the stop).
   */
  halted(line, token = this.count) {
    if (!this.busy || token !== this.count) return false;
    this.state = 'stopped';
    this.line = line;
    this.summarising = true;
    this.stopping = false;
    return true;
  }

  /** A remark while nothing is on ("Kept as #1 …"); ignored while an activity is. */
  note(line) {
    if (this.busy) return false;
    this.line = line;
    return true;
  }

  /** An error before anything began (a bad field, a link that cannot run): idle, and say so. */
  refuse(line) {
    if (this.busy) return false;
    if (this.state !== 'loading') this.state = 'idle';
    this.line = line;
    return true;
  }
}

/** "Finished in 12.3 s (a search, then 5 runs)": an experiment's whole time, its searches included. */
export function experimentLine(seconds, searches, runs) {
  const what = searches ? `${searches > 1 ? `${searches} searches` : 'a search'}, then ${runs} runs` : `${runs} runs`;
  return `Finished in ${seconds.toFixed(1)} s (${what})`;
}
