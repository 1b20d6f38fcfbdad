// The timeline: a slider over the frames of the run to go back to any frame stepped. Moving it
// pauses the run and asks the run's Worker for the estimate and row it kept of that frame (every
// frame of a run up to 600, then every 2nd, 4th, …: worker.js `frameAt`); the robot's-eye view,
// the top, side and 3-D views show that frame (the features deleted by then, not those after),
// the plots a line at it and the summary box the run's summary after it. "latest" (or Play, or a
// step) goes back to following the latest frame.

import { $, LIVE_TEXT_MS, setLiveText } from '../views/dom.js';

export class Timeline {
  /** `view`: the LiveView; `run()`: the current LiveRun; `pause()`: pauses the playback;
   * `render()`: redraws. */
  constructor({ view, run, pause, render }) {
    Object.assign(this, { view, run, pause, render });
    this.slider = $('timeline');
    this.label = $('timeline-label');
    this.wanted = null; // the frame asked for while a request is in flight
    this.busy = false;
    this.pinned = null; // the frame the slider was moved to (until "latest", Play or a step)
    this.movedAt = -Infinity; // when the slider's range and value were last set
  }

  wire() {
    this.slider.addEventListener('input', () => this.go(Number(this.slider.value)));
    $('timeline-live').addEventListener('click', () => this.follow({ redraw: true }));
  }

  /** Back to the latest frame (a step came in, Play, "latest"). */
  follow({ redraw = false } = {}) {
    this.pinned = null;
    this.wanted = null;
    if (!this.view.at) return;
    this.view.at = null;
    if (redraw) this.render();
  }

  /** Shows frame `frame` (the last kept one at or before it). */
  go(frame) {
    const live = this.run();
    if (!live?.ready || live.index === 0) return;
    this.pinned = frame;
    this.pause();
    this.wanted = frame;
    if (!this.busy) this.fetch(live);
  }

  async fetch(live) {
    this.busy = true;
    try {
      while (this.wanted !== null) {
        const frame = this.wanted;
        this.wanted = null;
        const reply = await live.client.request('frameAt', { runId: live.id, frame });
        if (reply.stale || live !== this.run() || this.pinned === null) return;
        this.view.at = { live, frame: reply.frame, estimate: reply.estimate, row: reply.row, summary: reply.summary, compare: reply.compare ?? null };
        this.render();
      }
    } catch {
      // the Worker went (Cancel, a new run): nothing to show
    } finally {
      this.busy = false;
    }
  }

  /** The slider follows the run: its range the frames stepped, its value the frame shown; its
   * label, while `playing` and following the latest frame, at most every LIVE_TEXT_MS. */
  update(live, playing = false) {
    const s = this.slider;
    if (!live?.ready || live.index === 0) {
      s.disabled = true;
      this.label.textContent = '';
      return;
    }
    s.disabled = false;
    const last = live.lastRow?.frame ?? live.firstFrame;
    const at = this.view.at?.live === live ? this.view.at : null;
    const shown = at ? at.frame : last;
    // Following the latest frame while playing (not at the end), the slider moves as often as
    // the texts do (LIVE_TEXT_MS): a moved thumb lays the page out again.
    const following = playing && !live.done && !at && this.pinned === null;
    const now = performance.now();
    if (!(following && now - this.movedAt < LIVE_TEXT_MS)) {
      const min = String(live.firstFrame);
      const max = String(Math.max(last, live.firstFrame + 1));
      const value = String(this.pinned ?? shown);
      if (s.min !== min) s.min = min;
      if (s.max !== max) s.max = max;
      if (s.value !== value) s.value = value;
      this.movedAt = now;
    }
    const text = at?.stage
      ? `frame ${shown}, inside its step (Next stage, Step or Play goes on)`
      : at ? `frame ${shown} of ${last} (timeline: "latest" or Play goes back)` : `frame ${shown} (latest)`;
    setLiveText(this.label, text, following); // the frame the timeline was moved to at once
    s.dataset.frame = String(shown);
  }
}
