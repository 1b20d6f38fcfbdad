// The runs of an experiment, spread over Web Workers: one per core, each a worker.js instance
// (through worker-client.js) given the experiment once (`experiment {json, files}`) and then one run
// index at a time (`experimentRun {index}`) from a shared queue, so that a slow run holds up no
// other. A run that throws is reported and the others go on; a Worker that traps (a panic, out
// of memory) is replaced by a fresh one. Cancel terminates every Worker at once. No DOM.

import { WorkerClient, Cancelled } from './worker-client.js';

export class ExperimentRunner {
  /**
   * `json`: the experiment's text; `files`: `{path: text}` of the files it refers to (or null);
   * `indices`: the runs to do, handed out in this order;
   * `workers`: how many Workers; `onResult(reply, slot)` for each run done (worker.js
   * `experimentRun`'s reply; `slot`: which Worker, 0…workers−1), `onFailure(index, label|null,
   * message)` for each run that failed (null: a label could not be had), `onEnd(state, message?)` once: 'done', 'cancelled', or
   * 'failed' (the experiment could not be loaded in a Worker).
   */
  constructor(json, indices, { files = null, workers, onResult, onFailure, onEnd, makeClient = () => new WorkerClient() }) {
    this.json = json;
    this.files = files;
    this.queue = [...indices];
    this.total = indices.length;
    this.workers = Math.max(1, Math.min(workers, indices.length || 1));
    this.callbacks = { onResult, onFailure, onEnd };
    this.makeClient = makeClient;
    this.clients = [];
    this.state = 'idle';
    this.startedAt = 0;
    this.finished = 0; // runs done or failed in this session
    this.replacements = 0; // Workers replaced after a trap
  }

  /** Starts every Worker; resolves when all have ended (or at Cancel). */
  start() {
    this.state = 'running';
    this.startedAt = performance.now();
    const slots = Array.from({ length: this.workers }, (_, k) => this.slot(k));
    return Promise.all(slots).then(() => this.end(this.state === 'running' ? 'done' : this.state));
  }

  /** Stops every Worker now; the runs in flight are dropped (they stay to do). */
  cancel() {
    if (this.state !== 'running') return;
    this.state = 'cancelled';
    for (const c of this.clients) c?.terminate('cancelled');
    this.end('cancelled');
  }

  /** Workers alive. */
  get alive() {
    return this.clients.filter((c) => c && !c.dead).length;
  }

  end(state, message) {
    if (this.ended) return;
    this.ended = true;
    this.state = state;
    for (const c of this.clients) c?.terminate('the experiment ended');
    this.callbacks.onEnd(state, message);
  }

  /** A Worker with the experiment loaded, or null when it could not be (then the whole run
   * fails: every run was checked before, so this is not one run's problem). */
  async load(k) {
    const client = this.makeClient();
    this.clients[k] = client;
    try {
      await client.request('experiment', { json: this.json, files: this.files });
      return client;
    } catch (e) {
      if (!(e instanceof Cancelled) && this.state === 'running') {
        this.state = 'failed';
        for (const c of this.clients) c?.terminate('failed');
        this.end('failed', `a worker could not load the experiment: ${e.message}`);
      }
      return null;
    }
  }

  /** One Worker's loop: the next index from the queue, until it is empty. */
  async slot(k) {
    let client = await this.load(k);
    while (client && this.state === 'running') {
      const index = this.queue.shift();
      if (index === undefined) return;
      try {
        const reply = await client.request('experimentRun', { index });
        if (this.state !== 'running') return;
        this.finished += 1;
        if (reply.error !== undefined) this.callbacks.onFailure(index, reply.label, reply.error);
        else this.callbacks.onResult(reply, k);
      } catch (e) {
        if (this.state !== 'running' || e instanceof Cancelled) return;
        // The Worker trapped on this run: it is reported (labelled by the fresh Worker, which
        // has the experiment too), and a fresh Worker takes the rest (at most as many
        // replacements as runs, so that a broken build cannot loop).
        this.finished += 1;
        if (client.dead) {
          if (++this.replacements > this.total) {
            this.callbacks.onFailure(index, null, e.message);
            return;
          }
          client = await this.load(k);
        }
        const label = client ? await client.request('experimentLabel', { index }).then((r) => r.label, () => null) : null;
        if (this.state !== 'running') return;
        this.callbacks.onFailure(index, label, e.message);
      }
    }
  }
}
