// The filter run behind the page: the wasm `Runner` (the library's engine, the CLI's) stepped
// frame by frame over a `TrackSet`. Each step gives the frame's estimate, its row for the plots
// and the features it deleted; the summary, the trajectory, the map and the report come from the
// Runner too. This file only drives it. No DOM: it runs in the Worker (worker.js) and in Node.

/** What every run of the page reads from its wasm `Runner` (`this.runner`): the summary, the
 * health and the CLI's files, so far. */
class RunnerRun {
  /** The run so far in numbers (the Runner's summary: the report's definitions). */
  summary() {
    return this.runner.summary();
  }

  /** The health of the run so far (the Runner's: the report's `health` section, snake_case
   * keys). O(frames): the Worker asks for it now and then, not every frame. */
  health() {
    return this.runner.health();
  }

  /** The metric scale so far, as the report's metrics give it: {scale, scaleStd, in2sigma}
   * (the last frame's scale against the truth and the filter's σ of it, the share of frames
   * with the truth within 2σ; null without truth). O(frames), as the health. */
  scaleSoFar() {
    return this.runner.scaleSoFar();
  }

  /** The estimated trajectory so far: the text of `monoslam run --trajectory`. */
  trajectoryTum() {
    return this.runner.trajectoryTum();
  }

  /** The map so far: the text of `monoslam run --map-all`. */
  mapText() {
    return this.runner.mapText();
  }
}

/**
 * One run of the filter over a wasm `TrackSet`. `input`: {configJson, filterJson, truthTum
 * (TUM text or null), truthName, truthPoints (`id x y z` text or null), initFromTruth, fps}.
 * Throws the wasm's Error for a bad config or truth.
 */
export class Run extends RunnerRun {
  constructor(wasm, set, input) {
    super();
    this.wasm = wasm;
    this.set = set;
    this.input = input;
    this.total = set.frameCount;
    this.firstFrame = this.total > 0 ? set.frameNumber(0) : 0;
    this.lastFrame = this.total > 0 ? set.frameNumber(this.total - 1) : 0;
    // Parsed here (besides the Runner) for drawing, and so that a bad truth is named by its file.
    this.truthPoses = input.truthTum ? wasm.parseTruth(input.truthTum, input.fps, input.truthName ?? 'truth') : null;
    this.truthPoints = input.truthPoints ? wasm.parsePoints(input.truthPoints, 'truth points') : null;
    this.runner = new wasm.Runner(input.configJson, {
      filter: input.filterJson,
      truthTum: input.truthTum ?? undefined,
      truthPoints: input.truthPoints ?? undefined,
      initFromTruth: input.initFromTruth,
      firstFrame: this.firstFrame,
    });
    this.index = 0; // next frame to step, an index into the TrackSet
    this.error = null; // the message of a failed step
  }

  get done() {
    return this.index >= this.total || this.error !== null;
  }

  /**
   * Steps the next frame: the Runner's {estimate, row, retired} (retired: the map points the
   * step deleted, at their estimate before it), with `traced` also `trace` (the step's stages,
   * the wasm `stepTracksTraced`: the same step), or null at the end or after an error.
   */
  step(traced = false) {
    if (this.done) return null;
    try {
      const s = traced ? this.runner.stepTracksTraced(this.set, this.index) : this.runner.stepTracks(this.set, this.index);
      this.index += 1;
      return s;
    } catch (err) {
      this.error = err.message;
      return null;
    }
  }

  /** The CLI's report (`monoslam run --report`) for the same inputs and options, over the whole
   * track set; `onProgress(done, total)` every 1 % of the frames. */
  report(onProgress) {
    const i = this.input;
    return this.wasm.runSlamTracks(this.set, i.configJson, i.truthTum ?? undefined, {
      truthPoints: i.truthPoints ?? undefined,
      initFromTruth: i.initFromTruth,
      filter: i.filterJson,
    }, onProgress);
  }

  free() {
    this.runner.free();
  }
}

/**
 * A run on camera frames (the page's Camera source: image files, a dataset folder, a video, the
 * webcam, the rendered camera): each frame is tracked by the wasm `Tracker` (the library's,
 * `monoslam track`'s) and its tracks filtered at once by a wasm `Runner`, as they come. `input`:
 * as for Run (with the truth of a dataset folder or of a rendered scene, at its frame ids);
 * `size`: {width, height} of the frames, in pixels; `feed`: {count (frames to come, when known),
 * timestamps (a dataset's images' times: a wasm `FrameClock` numbers its frames by them, a
 * dropped image a gap, and the trajectory and tracks files are at the images' own times, as
 * `monoslam track DIR` writes them)}. The tracks so far are a track file (`tracksText`), so that
 * they download and upload again.
 */
export class CameraRun extends RunnerRun {
  constructor(wasm, input, { width, height }, { count = null, timestamps = null } = {}) {
    super();
    this.wasm = wasm;
    this.input = input;
    this.width = width;
    this.height = height;
    this.total = count ?? Infinity; // frames to come: unknown (a video, the webcam) until the source ends (`end`)
    this.firstFrame = 0;
    this.lastFrame = 0;
    this.truthPoses = input.truthTum ? wasm.parseTruth(input.truthTum, input.fps, input.truthName ?? 'truth') : null;
    this.truthPoints = null;
    this.clock = timestamps ? new wasm.FrameClock(timestamps) : null;
    this.frameIds = this.clock ? this.clock.frames() : null; // image k is frame frameIds[k]
    try {
      this.tracker = new wasm.Tracker(input.configJson, width, height);
      this.runner = new wasm.Runner(input.configJson, {
        filter: input.filterJson,
        truthTum: input.truthTum ?? undefined,
        initFromTruth: Boolean(input.truthTum) && input.initFromTruth,
        firstFrame: this.frameOf(0),
      });
    } catch (e) {
      this.tracker?.free();
      this.clock?.free();
      throw e;
    }
    this.index = 0; // frames tracked and filtered
    this.error = null;
  }

  get done() {
    return this.index >= this.total || this.error !== null;
  }

  /** The frame id of the `k`-th frame fed: its dataset clock's, else `k`. */
  frameOf(k) {
    return this.frameIds ? this.frameIds[k] : k;
  }

  /** No more frames will come: the run is done after those fed. */
  end() {
    this.total = this.index;
    this.lastFrame = this.frameOf(Math.max(0, this.index - 1));
  }

  /**
   * Tracks one frame (`rgba`: its RGBA bytes, width × height × 4) and steps the filter with its
   * tracks: {step (the Runner's {estimate, row, retired}, or null after an error), tracks (how
   * many), trackerMs, filterMs}.
   */
  feed(rgba) {
    return this.feedWith(() => this.tracker.trackRgba(rgba));
  }

  /** As `feed`, from grey bytes (width × height: a rendered frame). */
  feedGrey(grey) {
    return this.feedWith(() => this.tracker.track(grey));
  }

  feedWith(track) {
    const frame = this.frameOf(this.index);
    const t0 = performance.now();
    if (frame === undefined) {
      this.error = `frame ${this.index + 1} is past the dataset's ${this.frameIds.length} images`;
      return { step: null, tracks: 0, trackerMs: 0, filterMs: 0 };
    }
    const { ids, u, v } = track();
    const observations = ids.map((feature, i) => ({ feature, u: u[i], v: v[i] }));
    const t1 = performance.now();
    let step = null;
    try {
      step = this.runner.step(frame, observations);
      this.index += 1;
      this.lastFrame = frame;
    } catch (err) {
      this.error = err.message;
    }
    return { step, tracks: observations.length, trackerMs: t1 - t0, filterMs: performance.now() - t1 };
  }

  /** The tracks so far as a track file (`frame feature dim value`), as `monoslam track` writes
   * (a dataset's: numbered by its clock). */
  tracksText() {
    return this.clock ? this.tracker.tracksTextAt(this.clock) : this.tracker.tracksText();
  }

  /** The estimated trajectory so far (a dataset's: at its images' own timestamps). */
  trajectoryTum() {
    return this.clock ? this.runner.trajectoryTumAt(this.clock) : this.runner.trajectoryTum();
  }

  /** The CLI's report (`monoslam run --report`) over the tracks so far. */
  report(onProgress) {
    const i = this.input;
    const set = this.wasm.TrackSet.fromText(this.tracksText(), i.tracksName);
    try {
      return this.wasm.runSlamTracks(set, i.configJson, i.truthTum ?? undefined, { initFromTruth: Boolean(i.truthTum) && i.initFromTruth, filter: i.filterJson }, onProgress);
    } finally {
      set.free();
    }
  }

  free() {
    this.runner.free();
    this.tracker.free();
    this.clock?.free();
  }
}
