// A video file taken frame by frame, none skipped: the <video> plays and each frame the browser
// presents is taken at its requestVideoFrameCallback; while the Worker has AHEAD frames in hand
// (or the run is paused) the video waits, paused, so that it goes at the rate the Worker keeps up
// with. A frame the page was too late for — presented with no callback of its own (the callback's
// `presentedFrames` jumps by more than one) or dropped by the browser (its `droppedVideoFrames`
// grows) — is not lost: the video goes back to the last frame taken and plays on at half the
// rate, and the frames after it come again. The first frame is the one shown after seeking to 0.

/** Frames taken and not tracked yet before the video waits. */
export const AHEAD = 2;
/** The slowest rate the video plays at after going back (a fraction of real time). */
export const MIN_RATE = 1 / 16;
/** Going back this many times in a row for one frame gives that frame up (counted as skipped). */
const MAX_RETRIES = 8;

/** Resolves once `video` has sought to `time` (s). */
function seek(video, time) {
  return new Promise((resolve, reject) => {
    const done = () => {
      video.removeEventListener('seeked', done);
      video.removeEventListener('error', fail);
      resolve();
    };
    const fail = () => {
      video.removeEventListener('seeked', done);
      reject(new Error(`the video could not be sought to ${time.toFixed(3)} s (${video.error?.message || 'a decoding error'})`));
    };
    video.addEventListener('seeked', done);
    video.addEventListener('error', fail, { once: true });
    video.currentTime = time;
  });
}

const dropped = (video) => video.getVideoPlaybackQuality?.().droppedVideoFrames ?? 0;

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
    this.rate = 1;
  }

  async start() {
    const v = this.video;
    v.pause();
    v.loop = false;
    v.playbackRate = this.rate;
    v.onended = () => this.onEnded();
    this.seeking = true;
    try {
      await seek(v, 0);
    } catch (e) {
      this.onFail(e.message);
      return;
    } finally {
      this.seeking = false;
    }
    if (!this.current()) return;
    this.droppedAt = dropped(v);
    v.requestVideoFrameCallback((now, meta) => this.onFrame(meta));
    this.grab(null); // the first frame, shown after the seek
    // Play goes on when the run is played again (or stepped).
    const tick = () => {
      if (!this.current() || this.finished) return;
      this.poll();
      requestAnimationFrame(tick);
    };
    requestAnimationFrame(tick);
  }

  /** Takes the frame shown (`meta`: its callback's, or null for the one shown after a seek): its
   * picture is copied at once, then handed to `take`. */
  grab(meta) {
    const v = this.video;
    let source = v;
    let time = meta ? meta.mediaTime : v.currentTime;
    try {
      if (typeof VideoFrame === 'function') {
        source = new VideoFrame(v);
        if (!meta) time = source.timestamp / 1e6;
      }
    } catch (e) {
      this.onFail(`the video's frame at ${time.toFixed(3)} s could not be read (${e.message})`);
      return;
    }
    this.last = time;
    this.retries = 0;
    this.taken += 1;
    this.inFlight += 1;
    this.onStats();
    createImageBitmap(source)
      .finally(() => source !== v && source.close())
      .then((bitmap) => this.take(bitmap), (e) => this.onFail(`the video's frame at ${time.toFixed(3)} s could not be read (${e.message})`))
      .finally(() => {
        this.inFlight -= 1;
        this.maybeEnd();
        this.poll();
      });
  }

  onFrame(meta) {
    if (!this.current() || this.finished) return;
    const v = this.video;
    v.requestVideoFrameCallback((now, m) => this.onFrame(m));
    if (this.seeking) return;
    const jumped = this.lastPresented !== null && meta.presentedFrames > this.lastPresented + 1;
    const lost = dropped(v) > this.droppedAt;
    this.lastPresented = meta.presentedFrames;
    if (meta.mediaTime <= this.last) return; // taken already (shown again after going back)
    if (jumped || lost) {
      this.goBack();
      return;
    }
    this.grab(meta);
    this.stepped?.();
    if (this.inFlight >= AHEAD || !this.wanted()) v.pause();
  }

  /** A frame was missed: back to the last one taken, and on at half the rate. */
  async goBack() {
    const v = this.video;
    v.pause();
    this.retries += 1;
    this.rate = Math.max(MIN_RATE, this.rate / 2);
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
    this.droppedAt = dropped(v);
    this.poll();
  }

  /** The video's end: done once the last frame is tracked — unless it was dropped on the way. */
  onEnded() {
    if (!this.current() || this.seeking) return;
    if (dropped(this.video) > this.droppedAt) {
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
    if (v.paused && this.inFlight < AHEAD && this.wanted()) v.play().catch(() => {});
  }
}
