// The filter run behind the page: the wasm `Slam` stepped frame by frame over a `TrackSet`, each
// frame's estimate turned into a compact row for the plots (series.js), the trajectory kept for
// the TUM export, and the text exports. No DOM: it runs in the Worker (worker.js) and in Node.

import { nees3, subtract } from './geometry.js';

/** The 95 % two-sided band of a χ² variable with `dof` degrees of freedom, divided by `dof`:
 * [χ²₀.₀₂₅(dof)/dof, χ²₀.₉₇₅(dof)/dof]. NIS/dof of a consistent filter falls inside it 95 % of
 * the time. Cached per dof. */
function chi2Band(wasm, cache, dof) {
  let band = cache.get(dof);
  if (!band) {
    band = [wasm.chi2Quantile(0.025, dof) / dof, wasm.chi2Quantile(0.975, dof) / dof];
    cache.set(dof, band);
  }
  return band;
}

/** Numbers per frame in `Run.trajectory`: frame, r (3), q [w, x, y, z] (4). */
const POSE = 8;

/** Lines per piece of an exported text (a Blob is made of pieces, never one huge string). */
const LINES_PER_PIECE = 20_000;

/**
 * One run of the filter over a wasm `TrackSet`. `input`: {configJson, filterJson, truthTum
 * (TUM text or null), truthName, truthPoints (`id x y z` text or null), initFromTruth, fps}.
 * Throws the wasm's Error for a bad config or truth.
 */
export class Run {
  constructor(wasm, set, input) {
    this.wasm = wasm;
    this.set = set;
    this.input = input;
    this.total = set.frameCount;
    this.firstFrame = this.total > 0 ? set.frameNumber(0) : 0;
    this.lastFrame = this.total > 0 ? set.frameNumber(this.total - 1) : 0;
    this.truthPoses = input.truthTum ? wasm.parseTruth(input.truthTum, input.fps, input.truthName ?? 'truth') : null;
    this.truth = this.truthPoses ? new Map(this.truthPoses.map((p) => [p.frame, p])) : null;
    this.truthPoints = input.truthPoints ? wasm.parsePoints(input.truthPoints, 'truth points') : null;
    this.slam = new wasm.Slam(input.configJson, {
      filter: input.filterJson,
      truthTum: input.truthTum ?? undefined,
      initFromTruth: input.initFromTruth,
      firstFrame: this.firstFrame,
    });
    this.index = 0; // next frame to step, an index into the TrackSet
    this.error = null; // the message of a failed step
    this.trajectory = new Float64Array(POSE * Math.min(Math.max(this.total, 1), 4096)); // grows
    this.bandCache = new Map();
    // The 95 % band of the position NEES (3 dof): [χ²₀.₀₂₅(3), χ²₀.₉₇₅(3)].
    this.neesBand = [wasm.chi2Quantile(0.025, 3), wasm.chi2Quantile(0.975, 3)];
    this.previousMap = new Map(); // id → map point of the last step, to see what a step deleted
  }

  get done() {
    return this.index >= this.total || this.error !== null;
  }

  /**
   * Steps the next frame: {estimate, row, deleted} (deleted: the map points the step removed, at
   * their estimate before it, for drawing), or null at the end or after an error.
   */
  step() {
    if (this.done) return null;
    let e;
    try {
      e = this.slam.stepTracks(this.set, this.index);
    } catch (err) {
      this.error = err.message;
      return null;
    }
    this.index += 1;
    this.keepPose(e);
    const deleted = [];
    const map = new Map(e.map.map((p) => [p.id, p]));
    if (e.deleted > 0) {
      for (const [id, p] of this.previousMap) if (!map.has(id) && p.position) deleted.push({ id, kind: p.kind, position: p.position });
    }
    this.previousMap = map;
    return { estimate: e, row: this.row(e), deleted };
  }

  keepPose(e) {
    const at = (this.index - 1) * POSE;
    if (at + POSE > this.trajectory.length) {
      const grown = new Float64Array(Math.max(2 * this.trajectory.length, at + POSE));
      grown.set(this.trajectory);
      this.trajectory = grown;
    }
    this.trajectory.set([e.frame, ...e.position, ...e.rotation], at);
  }

  /** A frame's values for the plots and the summary (null where not defined). */
  row(e) {
    const r = {
      frame: e.frame,
      position: e.position,
      reprojectionRms: e.reprojection_rms,
      nisDof: e.nis_dof,
      nisPerDof: null,
      nisLow: null,
      nisHigh: null,
      positionError: null,
      nees: null,
      featuresInState: e.features_in_state,
      inverseDepth: e.inverse_depth_features,
      measured: e.measured,
      rejected: e.rejected,
      rejectedByGate: e.rejected_by_gate,
      rejectedByRansac: e.rejected_by_ransac,
      unpredictable: e.unpredictable,
      deleted: e.deleted,
    };
    if (e.nis !== null && e.nis_dof > 0) {
      const [low, high] = chi2Band(this.wasm, this.bandCache, e.nis_dof);
      r.nisPerDof = e.nis / e.nis_dof;
      r.nisLow = low;
      r.nisHigh = high;
    }
    const truth = this.truth?.get(e.frame);
    if (truth) {
      // e = estimated − true position; NEES = eᵀ P_rr⁻¹ e with P_rr the top-left 3×3 of the pose
      // covariance (over r, q).
      const err = subtract(e.position, truth.position);
      const P = e.pose_covariance.slice(0, 3).map((row) => row.slice(0, 3));
      r.positionError = Math.hypot(...err);
      r.nees = nees3(err, P);
    }
    return r;
  }

  /** The estimated trajectory of the first `upTo` frames (default: all so far) as the pieces of
   * a TUM text (timestamp = frame / fps, qw last). */
  trajectoryTum(upTo = this.index) {
    const fps = this.input.fps;
    const n = Math.min(upTo, this.index);
    const pieces = ['# timestamp tx ty tz qx qy qz qw (world_from_camera)\n'];
    let lines = [];
    for (let i = 0; i < n; i++) {
      const t = this.trajectory.subarray(i * POSE, (i + 1) * POSE);
      lines.push(`${t[0] / fps} ${t[1]} ${t[2]} ${t[3]} ${t[5]} ${t[6]} ${t[7]} ${t[4]}\n`);
      if (lines.length === LINES_PER_PIECE) {
        pieces.push(lines.join(''));
        lines = [];
      }
    }
    pieces.push(lines.join(''));
    return pieces;
  }

  /** The map as `id x y z` lines: the current map, then the features deleted along the way at
   * their last estimate. Features at or beyond infinity (ρ ≤ 0, no position) are left out. */
  mapText() {
    const lines = ['# id x y z (world coordinates; current map, then deleted features at their last estimate)'];
    for (const p of [...this.slam.map(), ...this.slam.retired()]) if (p.position) lines.push([p.id, ...p.position].join(' '));
    return lines.join('\n') + '\n';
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
    this.slam.free();
  }
}
