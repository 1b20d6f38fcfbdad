// The frames of a run the Worker keeps for the page's timeline and a feature's life (worker.js
// `frameAt`, `featureLife`): each one's estimate, row and the run's summary after it. No DOM.

/** At most this many frames' estimates are kept for the timeline (beyond it every other one is
 * dropped and only every stride-th frame kept from then on, as series.js thins its columns). */
export const KEPT_FRAMES = 600;

/** The estimates and rows of the frames kept for the timeline, in frame order. */
export class Kept {
  constructor() {
    this.frames = [];
    this.items = [];
    this.stride = 1;
    this.seen = 0;
  }

  /** `summary()`: the run's summary after this frame (asked for only when the frame is kept). */
  push(estimate, row, summary) {
    if (this.seen % this.stride === 0) {
      if (this.frames.length >= KEPT_FRAMES) {
        this.frames = this.frames.filter((_, i) => i % 2 === 0);
        this.items = this.items.filter((_, i) => i % 2 === 0);
        this.stride *= 2;
      }
      if (this.seen % this.stride === 0) {
        this.frames.push(estimate.frame);
        this.items.push({ frame: estimate.frame, estimate, row, summary: summary() });
      }
    }
    this.seen += 1;
  }

  /** The item of the last kept frame at or before `frame` (the first one if none is). */
  at(frame) {
    let lo = 0;
    let hi = this.frames.length;
    while (lo < hi) {
      const mid = (lo + hi) >> 1;
      if (this.frames[mid] <= frame) lo = mid + 1;
      else hi = mid;
    }
    return this.items[Math.max(lo - 1, 0)] ?? null;
  }
}
