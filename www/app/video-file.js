// A video file taken frame by frame, none skipped: the <video> plays and each frame the browser
// presents is taken at its requestVideoFrameCallback (the video paused first, so that the frame
// copied is that one); while the Worker has AHEAD frames in hand (or the run is paused) the video
// waits, paused, so that it goes at the rate the Worker keeps up with. A frame the page was too
// late for — presented with no callback of its own (the callback's `presentedFrames` jumps by
// more than one) or dropped by the browser (its `droppedVideoFrames` grows) — is not lost: the
// video goes back to the last frame taken and plays on at half the rate, and the frames after it
// come again (a frame is taken only when its media time is past the last one taken: each once).
// Right after going back, and at the end, `presentedFrames` says nothing of the frames between:
// there a frame further from the last one taken than 1.5 times the interval between the last two
// taken is a miss as well, and an end further than that from the last frame taken sends the video
// back once.
// A rate lowered after a miss doubles again after SPEED_UP_AFTER frames taken in a row, but never
// back to a rate that missed one. The first frame is the one the browser presents when the file
// is loaded again from its start; the last, the one presented before `ended` (waited for).

/** Frames taken and not tracked yet before the video waits. */
export const AHEAD = 2;
/** The slowest rate the video plays at after going back (a fraction of real time). */
export const MIN_RATE = 1 / 16;
/** Going back this many times in a row for one frame gives that frame up (counted as skipped). */
const MAX_RETRIES = 8;
/** After this many frames taken in a row, the rate doubles again (up to the fastest that missed none). */
const SPEED_UP_AFTER = 30;

/** Resolves once `video` has sought to `time` (s). */
function seek(video, time) {
  return new Promise((resolve, reject) => {
    const done = () => {
      video.removeEventListener('error', fail);
      resolve();
    };
    const fail = () => {
      video.removeEventListener('seeked', done);
      reject(new Error(`the video could not be sought to ${time.toFixed(3)} s (${video.error?.message || 'a decoding error'})`));
    };
    video.addEventListener('seeked', done, { once: true });
    video.addEventListener('error', fail, { once: true });
    video.currentTime = time;
  });
}

/** Resolves once `video`, loaded again, has its first frame, or rejects. */
function reloaded(video) {
  return new Promise((resolve, reject) => {
    video.addEventListener('loadeddata', () => resolve(), { once: true });
    video.addEventListener('error', () => reject(new Error(`the video could not be read again (${video.error?.message || 'a decoding error'})`)), { once: true });
    video.load(); // the file again, from its start
  });
}

const dropped = (video) => video.getVideoPlaybackQuality?.().droppedVideoFrames ?? 0;
const frames = (n) => new Promise((resolve) => {
  const next = (k) => (k === 0 ? resolve() : requestAnimationFrame(() => next(k - 1)));
  next(n);
});

/** Whether this browser can take a video file frame by frame (requestVideoFrameCallback). */
export const frameByFrame = (video) => 'requestVideoFrameCallback' in video;

export class VideoFrames {
  /**
   * `video`: a loaded <video> of a file. Hooks: `take(bitmap)` → a Promise settled once that frame
   * (an ImageBitmap, the next in the file; `take` owns it) has been tracked; `wanted()`: whether to
   * go on (playing, or a Step asked for; `stepped()` is called when a frame was taken for it);
   * `current()`: false once the run is replaced; `onEnd()`: after the last frame has been tracked;
   * `onFail(message)`; `onStats()`: `taken`, `replayed` (times it went back) or `skipped` changed.
   */
  constructor(video, hooks) {
    Object.assign(this, { video, ...hooks });
    this.taken = 0;
    this.replayed = 0;
    this.skipped = 0;
    this.inFlight = 0;
    this.last = -Infinity; // media time of the last frame taken
    this.lastPresented = null; // presentedFrames of the last callback
    this.droppedAt = 0;
    this.seeking = false;
    this.ended = false;
    this.finished = false;
    this.retries = 0;
    this.inRow = 0; // frames taken since the last one missed
    this.rate = 1;
    this.ceiling = 1; // the fastest rate no frame was missed at
    this.interval = 0; // media time between the last two frames taken (s)
    this.afterSeek = false; // no frame taken since going back
    this.endChecked = false; // gone back once from an end far from the last frame taken
  }

  /** Whether a frame at media time `time` (s), or the end of the file there, is further from the
   * last frame taken than the frames' interval allows. */
  beyondNext(time) {
    return this.interval > 0 && time - this.last > 1.5 * this.interval;
  }

  async start() {
    const v = this.video;
    v.pause();
    v.loop = false;
    v.onended = () => this.onEnded();
    // Loaded again from its start, the file's first frame is presented, with its callback.
    this.seeking = true;
    v.requestVideoFrameCallback((now, meta) => this.onFrame(meta));
    try {
      await reloaded(v);
    } catch (e) {
      this.onFail(e.message);
      return;
    } finally {
      this.seeking = false;
    }
    v.playbackRate = this.rate;
    this.droppedAt = dropped(v);
    // Play goes on when the run is played again (or stepped).
    const tick = () => {
      if (!this.current() || this.finished) return;
      this.poll();
      requestAnimationFrame(tick);
    };
    requestAnimationFrame(tick);
  }

  onFrame(meta) {
    if (!this.current() || this.finished) return;
    const v = this.video;
    v.requestVideoFrameCallback((now, m) => this.onFrame(m));
    // The first frame comes while the file loads again; a frame shown by going back is one taken.
    const first = this.last === -Infinity;
    if (this.seeking && !first) return;
    v.pause(); // the frame shown stays this one until it is copied
    const jumped = this.lastPresented !== null && meta.presentedFrames > this.lastPresented + 1;
    const lost = dropped(v) > this.droppedAt;
    this.lastPresented = meta.presentedFrames;
    if (meta.mediaTime <= this.last) {
      this.poll();
      return;
    }
    if (!first && (jumped || lost || (this.afterSeek && this.beyondNext(meta.mediaTime)))) {
      this.goBack();
      return;
    }
    this.grab(meta.mediaTime);
    this.stepped?.();
    this.poll();
  }

  /** Takes the frame shown, at media time `time` (s): its picture is copied at once (the video
   * is paused), then handed to `take`. */
  grab(time) {
    const v = this.video;
    let copy;
    try {
      // A VideoFrame copies the frame shown now; createImageBitmap(video) where there is none.
      copy = typeof VideoFrame === 'function' ? new VideoFrame(v) : null;
    } catch (e) {
      this.onFail(`the video's frame at ${time.toFixed(3)} s could not be read (${e.message})`);
      return;
    }
    if (this.last > -Infinity) this.interval = time - this.last;
    this.last = time;
    this.afterSeek = false;
    this.endChecked = false;
    this.retries = 0;
    this.taken += 1;
    this.inRow += 1;
    if (this.inRow >= SPEED_UP_AFTER && this.rate < this.ceiling) {
      this.inRow = 0;
      this.rate = Math.min(this.ceiling, this.rate * 2);
      v.playbackRate = this.rate;
    }
    this.inFlight += 1;
    this.onStats();
    createImageBitmap(copy ?? v)
      .finally(() => copy?.close())
      .then((bitmap) => this.take(bitmap), (e) => this.onFail(`the video's frame at ${time.toFixed(3)} s could not be read (${e.message})`))
      .finally(() => {
        this.inFlight -= 1;
        this.maybeEnd();
        this.poll();
      });
  }

  /** A frame was missed: back to the last one taken, and on at half the rate. */
  async goBack() {
    const v = this.video;
    v.pause();
    this.retries += 1;
    this.inRow = 0;
    // A rate that missed a frame is not gone back to: the next speed-ups stop below it.
    this.ceiling = Math.max(MIN_RATE, this.rate / 2);
    this.rate = this.ceiling;
    if (this.retries > MAX_RETRIES) {
      // Missed again and again at the slowest rate: that frame is given up, and said so.
      this.skipped += 1;
      this.retries = 0;
      this.droppedAt = dropped(v);
      this.lastPresented = null;
      this.onStats();
      this.poll();
      return;
    }
    this.replayed += 1;
    this.onStats();
    this.seeking = true;
    try {
      v.playbackRate = this.rate;
      await seek(v, Math.max(0, this.last));
    } catch (e) {
      this.onFail(e.message);
      return;
    } finally {
      this.seeking = false;
    }
    this.ended = false;
    this.lastPresented = null;
    this.afterSeek = true;
    this.droppedAt = dropped(v);
    this.poll();
  }

  /** The video's end: done once the last frame's callback has come (two animation frames) and it
   * is tracked — unless it was dropped on the way. */
  async onEnded() {
    if (!this.current() || this.seeking) return;
    await frames(2);
    if (!this.current() || this.seeking || !this.video.ended) return;
    // The last frame's start is an interval before the end: further than that, frames may have
    // been missed — gone back for once (a file whose last frame lasts longer ends there then).
    const end = this.video.duration - this.interval;
    const short = Number.isFinite(end) && this.beyondNext(end) && !this.endChecked;
    if (dropped(this.video) > this.droppedAt || short) {
      this.endChecked = short || this.endChecked;
      this.goBack();
      return;
    }
    this.ended = true;
    this.maybeEnd();
  }

  maybeEnd() {
    if (this.ended && this.inFlight === 0 && !this.finished && this.current()) {
      this.finished = true;
      this.onEnd();
    }
  }

  /** Plays on when the Worker has room and the run wants frames. */
  poll() {
    const v = this.video;
    if (!this.current() || this.finished || this.ended || this.seeking) return;
    if (v.paused && !v.ended && this.inFlight < AHEAD && this.wanted()) v.play().catch(() => {});
  }
}
