// The page's side of one filter run: what the Worker has sent of it so far (the series, the last
// full estimate, the Runner's summary and health, the deleted features and the frames with
// recoveries for drawing) and the truth to draw against it; with "compare with" (compare.js), the
// second run over the same tracks, a LiveRun of its own stepped and applied with this one. No DOM.

import { Series, MAX_POINTS } from './series.js';

/** At most this many deleted features are drawn (the most recent ones). */
export const MAX_DELETED_SHOWN = 20_000;
/** At most this many frames with recoveries are marked on the plots (the most recent ones). */
export const MAX_RECOVERIES_SHOWN = 5_000;

export class LiveRun {
  /** `client`: the WorkerClient that runs it; `input`: inputs.js `runInput`; `compareInput`:
   * the second run's (the same tracks, other filter parameters), or null; `labels`: the two
   * runs' names, or null. */
  constructor(id, client, input, { compareInput = null, labels = null } = {}) {
    this.id = id;
    this.client = client;
    this.input = input;
    this.compare = compareInput ? new LiveRun(id, client, compareInput) : null;
    this.labels = labels;
    this.scale = null; // the metric scale so far (the Runner's scaleSoFar), as last sent with the health
    this.series = null; // set by begin()
    this.total = 0;
    this.index = 0; // frames stepped
    this.latest = null; // the full estimate of the last frame stepped
    this.lastRow = null; // its row (the Runner's)
    this.summary = null; // the Runner's summary after the last frame stepped
    this.health = null; // the Runner's health (the report's `health` section), as last sent
    this.recoveries = []; // frames where the gate's recovery inflated the process noise (the last MAX_RECOVERIES_SHOWN)
    this.deleted = []; // features deleted so far (the last MAX_DELETED_SHOWN), {id, kind, position, frame}
    this.error = null; // the filter's error (a step failed)
    this.failure = null; // the run could not start (bad parameters, bad files)
    this.inFlight = false; // a step request is waiting for its reply
    // Step replies in, not applied yet: frames the Worker has stepped that the page has not drawn.
    // Playback applies them at an animation frame, just before it draws them, so that every field
    // above (and the status line, the summary, the downloads' frame count) is of frames drawn.
    this.waiting = [];
    // A traced step's reply (app/stages.js), shown stage by stage: applied (into `waiting`) when
    // its last stage is passed or the run goes on (Play, Step), never stepped past.
    this.held = null;
  }

  /** A step is asked for or stepped and not drawn yet (the status says "pausing" meanwhile). */
  get pending() {
    return this.inFlight || this.waiting.length > 0;
  }

  /** Whether the Worker has stepped to the end (or to an error), counting the replies waiting:
   * nothing more to ask for. */
  get steppedAll() {
    const last = this.held ?? this.waiting[this.waiting.length - 1];
    return last ? last.done : this.done;
  }

  /** The Worker's `start` reply. */
  begin(started) {
    this.total = started.total ?? Infinity; // Infinity: frames still to come (the Camera source)
    this.pushed = started.pushed ?? started.total === null; // frames pushed by the page (the Camera source), not stepped on request
    this.firstFrame = started.firstFrame;
    this.lastFrame = started.lastFrame;
    this.series = new Series();
    this.truthPoints = started.truthPoints;
    this.truthPoses = started.truthPoses; // [{frame, position, rotation}] in frame order, or null
    this.truthFrames = (started.truthPoses ?? []).map((p) => p.frame);
    // The drawn true path, thinned as the series are.
    const stride = Math.max(1, Math.ceil(this.truthFrames.length / MAX_POINTS));
    const drawn = (started.truthPoses ?? []).filter((_, i) => i % stride === 0);
    this.truthPath = drawn.map((p) => p.position);
    this.truthPathFrames = drawn.map((p) => p.frame);
    if (this.compare) this.compare.begin(started.compare);
  }

  get ready() {
    return this.series !== null && this.failure === null;
  }

  /** Stepped to the end (or to an error), with the second run if there is one. */
  get done() {
    return this.ready && (this.index >= this.total || this.error !== null) && (!this.compare || this.compare.done);
  }

  get hasTruth() {
    return Boolean(this.truthPoses);
  }

  /** A `step` reply: its rows into the series (Playback calls it when it draws the reply). */
  apply(reply) {
    for (const row of reply.rows) this.series.push(row);
    for (const d of reply.deleted) this.deleted.push(d);
    if (this.deleted.length > MAX_DELETED_SHOWN) this.deleted.splice(0, this.deleted.length - MAX_DELETED_SHOWN);
    if (reply.latest) this.latest = reply.latest;
    if (reply.rows.length) this.lastRow = reply.rows[reply.rows.length - 1];
    if (reply.summary) this.summary = reply.summary;
    if (reply.health) this.health = reply.health;
    for (const f of reply.recoveries ?? []) this.recoveries.push(f);
    if (this.recoveries.length > MAX_RECOVERIES_SHOWN) this.recoveries.splice(0, this.recoveries.length - MAX_RECOVERIES_SHOWN);
    this.index = reply.index;
    if (reply.total !== undefined) this.total = reply.total ?? Infinity;
    this.error = reply.error;
    if (reply.scale) this.scale = reply.scale;
    if (this.compare && reply.compare) this.compare.apply(reply.compare);
  }

  fail(message) {
    this.failure = message;
  }

  /** The true pose at the last truth frame at or before `frame`, or null. */
  truthPoseAt(frame) {
    const i = lastIndexAtMost(this.truthFrames ?? [], frame);
    return i >= 0 ? this.truthPoses[i] : null;
  }
}

/** Index of the last element of the sorted `values` that is ≤ `x`, or −1. */
export function lastIndexAtMost(values, x) {
  let lo = 0;
  let hi = values.length;
  while (lo < hi) {
    const mid = (lo + hi) >> 1;
    if (values[mid] <= x) lo = mid + 1;
    else hi = mid;
  }
  return lo - 1;
}
