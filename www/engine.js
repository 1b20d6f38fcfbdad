// The filter run behind the page: stepping the wasm `Slam` frame by frame, the per-frame series
// for the plots, and the text exports. No DOM, so that it can move into a Web Worker.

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

/** One run of the filter over a track file. `input` as made by inputs.js's `runInput`. */
export class Run {
  constructor(wasm, input) {
    this.wasm = wasm;
    this.input = input;
    this.tracks = wasm.parseTracks(input.tracksText, input.tracksName);
    this.truth = input.truthTum ? truthByFrame(wasm.parseTruth(input.truthTum, input.fps, 'truth')) : null;
    this.truthPoints = input.truthPoints ? wasm.parsePoints(input.truthPoints, 'truth points') : null;
    this.slam = new wasm.Slam(input.configJson, {
      filter: input.filterJson,
      truthTum: input.truthTum ?? undefined,
      initFromTruth: input.initFromTruth,
      firstFrame: this.tracks.first_frame,
    });
    this.index = 0; // next frame to step, an index into tracks.frames
    this.latest = null; // the last estimate
    this.error = null; // the message of a failed step
    this.trajectory = []; // [{frame, position, rotation}]
    this.path = []; // the estimated positions, for drawing
    this.retired = []; // features deleted so far, at their last estimate (refreshed on deletions)
    this.bandCache = new Map();
    // The 95 % band of the position NEES (3 dof): [χ²₀.₀₂₅(3), χ²₀.₉₇₅(3)].
    this.neesBand = [wasm.chi2Quantile(0.025, 3), wasm.chi2Quantile(0.975, 3)];
    this.series = {
      frame: [],
      positionError: [],
      reprojectionRms: [],
      nisPerDof: [],
      nisDof: [],
      nisLow: [],
      nisHigh: [],
      nees: [],
      neesLow: [],
      neesHigh: [],
      featuresInState: [],
      inverseDepth: [],
      measured: [],
      rejected: [],
    };
  }

  get total() {
    return this.tracks.frames.length;
  }

  get done() {
    return this.index >= this.total || this.error !== null;
  }

  /** Steps the next frame; returns its estimate, or null at the end or after an error. */
  step() {
    if (this.done) return null;
    const f = this.tracks.frames[this.index];
    const observations = f.observations.map(([feature, u, v]) => ({ feature, u, v }));
    let e;
    try {
      e = this.slam.step(f.frame, observations);
    } catch (err) {
      this.error = err.message;
      return null;
    }
    this.index += 1;
    this.latest = e;
    this.trajectory.push({ frame: e.frame, position: e.position, rotation: e.rotation });
    this.path.push(e.position);
    if (e.deleted > 0) this.retired = this.slam.retired();
    this.record(e);
    return e;
  }

  /** Appends a frame's values to the series (null where not defined). */
  record(e) {
    const s = this.series;
    s.frame.push(e.frame);
    s.reprojectionRms.push(e.reprojection_rms);
    s.nisDof.push(e.nis_dof);
    if (e.nis !== null && e.nis_dof > 0) {
      const [low, high] = chi2Band(this.wasm, this.bandCache, e.nis_dof);
      s.nisPerDof.push(e.nis / e.nis_dof);
      s.nisLow.push(low);
      s.nisHigh.push(high);
    } else {
      s.nisPerDof.push(null);
      s.nisLow.push(null);
      s.nisHigh.push(null);
    }
    const truth = this.truth?.get(e.frame);
    if (truth) {
      // e = estimated − true position; NEES = eᵀ P_rr⁻¹ e with P_rr the top-left 3×3 of the pose
      // covariance (over r, q).
      const err = subtract(e.position, truth.position);
      const P = e.pose_covariance.slice(0, 3).map((row) => row.slice(0, 3));
      s.positionError.push(Math.hypot(...err));
      s.nees.push(nees3(err, P));
    } else {
      s.positionError.push(null);
      s.nees.push(null);
    }
    s.neesLow.push(this.neesBand[0]);
    s.neesHigh.push(this.neesBand[1]);
    s.featuresInState.push(e.features_in_state);
    s.inverseDepth.push(e.inverse_depth_features);
    s.measured.push(e.measured);
    s.rejected.push(e.rejected);
  }

  /**
   * The run so far in numbers, as the CLI's summary defines them: the reprojection RMS pooled
   * over every measured coordinate (√(Σ rms² · dof / Σ dof)), the mean of NIS/dof and of the
   * NEES, the share of frames inside their 95 % bands, the raw ATE (RMS of the position error).
   */
  summary() {
    const s = this.series;
    let sq = 0;
    let dof = 0;
    s.reprojectionRms.forEach((r, i) => {
      if (r !== null) {
        sq += r * r * s.nisDof[i];
        dof += s.nisDof[i];
      }
    });
    const inside = (values, low, high) => share(values.map((v, i) => (v === null ? null : v >= low[i] && v <= high[i])));
    return {
      frames: this.index,
      total: this.total,
      reprojectionRms: dof > 0 ? Math.sqrt(sq / dof) : null,
      meanNisPerDof: mean(s.nisPerDof),
      nisInBand: inside(s.nisPerDof, s.nisLow, s.nisHigh),
      meanNees: mean(s.nees),
      neesInBand: inside(s.nees, s.neesLow, s.neesHigh),
      ateRaw: this.truth ? rms(s.positionError) : null,
      rejected: s.rejected.reduce((a, b) => a + b, 0),
      featuresInState: this.latest?.features_in_state ?? 0,
      retired: this.retired.length,
    };
  }

  /** The current map followed by the retired features (deleted ones, at their last estimate). */
  mapPoints() {
    return { current: this.slam.map(), retired: this.slam.retired() };
  }

  /** The estimated trajectory so far as TUM text (timestamp = frame / fps, qw last). */
  trajectoryTum() {
    const fps = this.input.fps;
    const lines = ['# timestamp tx ty tz qx qy qz qw (world_from_camera)'];
    for (const { frame, position: p, rotation: [w, x, y, z] } of this.trajectory) {
      lines.push([frame / fps, p[0], p[1], p[2], x, y, z, w].join(' '));
    }
    return lines.join('\n') + '\n';
  }

  /** The map as `id x y z` lines: the current map, then the retired features. Features at or
   * beyond infinity (ρ ≤ 0, no position) are left out. */
  mapText() {
    const { current, retired } = this.mapPoints();
    const lines = ['# id x y z (world coordinates; current map, then deleted features at their last estimate)'];
    for (const p of [...current, ...retired]) if (p.position) lines.push([p.id, ...p.position].join(' '));
    return lines.join('\n') + '\n';
  }

  /** The CLI's report (`monoslam run --report`) for the same inputs and options. */
  report() {
    const i = this.input;
    return this.wasm.runSlam(i.tracksText, i.configJson, i.truthTum ?? undefined, {
      truthPoints: i.truthPoints ?? undefined,
      initFromTruth: i.initFromTruth,
      filter: i.filterJson,
    });
  }

  free() {
    this.slam.free();
  }
}

function truthByFrame(poses) {
  const m = new Map();
  for (const p of poses) m.set(p.frame, p);
  return m;
}

function defined(values) {
  return values.filter((v) => v !== null && v !== undefined);
}

function mean(values) {
  const v = defined(values);
  return v.length ? v.reduce((a, b) => a + b, 0) / v.length : null;
}

function rms(values) {
  const v = defined(values);
  return v.length ? Math.sqrt(v.reduce((a, b) => a + b * b, 0) / v.length) : null;
}

/** The share of true among the defined booleans. */
function share(flags) {
  const v = defined(flags);
  return v.length ? v.filter(Boolean).length / v.length : null;
}
