// The per-frame values of a run, on the page's side: the columns the plots draw and the path the
// views draw, thinned for long runs. No DOM. Rows are the wasm Runner's (engine.js), sent by the
// Worker; the run's summary is the Runner's too (exact whatever the thinning), never summed here.

/** At most this many points per column: beyond it every other point is dropped and only every
 * `stride`-th frame is kept from then on (2, 4, 8, …), so that the plots and the path stay cheap
 * to draw for runs of any length. */
export const MAX_POINTS = 8192;

const COLUMNS = [
  'frame', 'positionError', 'reprojectionRms', 'nisPerDof', 'nisLow', 'nisHigh', 'nees', 'neesLow', 'neesHigh',
  'featuresInState', 'inverseDepth', 'measured', 'rejected', 'rejectedByRansac', 'path',
  'scale', 'scaleStd', 'scaleLow', 'scaleHigh', 'positionStd', 'scaleError',
];

export class Series {
  constructor(maxPoints = MAX_POINTS) {
    this.maxPoints = maxPoints;
    this.stride = 1; // every stride-th row is kept in the columns
    this.rows = 0; // rows seen
    for (const c of COLUMNS) this[c] = [];
  }

  /** Adds a frame's row (the Runner's `row`: camelCase, null where not defined). */
  push(r) {
    if (this.rows % this.stride === 0) {
      if (this.frame.length >= this.maxPoints) this.thin();
      if (this.rows % this.stride === 0) this.keep(r);
    }
    this.rows += 1;
  }

  keep(r) {
    this.frame.push(r.frame);
    this.positionError.push(r.positionError);
    this.reprojectionRms.push(r.reprojectionRms);
    this.nisPerDof.push(r.nisPerDof);
    this.nisLow.push(r.nisLow);
    this.nisHigh.push(r.nisHigh);
    this.nees.push(r.nees);
    this.neesLow.push(r.neesLow);
    this.neesHigh.push(r.neesHigh);
    this.featuresInState.push(r.featuresInState);
    this.inverseDepth.push(r.inverseDepth);
    this.measured.push(r.measured);
    this.rejected.push(r.rejected);
    this.rejectedByRansac.push(r.rejectedByRansac);
    this.path.push(r.position);
    // The scale against the truth and the band the filter's own 2σ allows (the Runner's row,
    // run::scale_band): the truth's 1 lies inside [low, high] exactly when the report counts
    // the frame as within 2σ.
    this.scale.push(r.scale ?? null);
    this.scaleStd.push(r.scaleStd ?? null);
    this.scaleLow.push(r.scaleLow ?? null);
    this.scaleHigh.push(r.scaleHigh ?? null);
    // The filter's σ of its position, √(tr P_rr), and the error of its distance from the start
    // (the Runner's): beside the position error, why the NEES leaves its band.
    this.positionStd.push(r.positionStd ?? null);
    this.scaleError.push(r.scaleError ?? null);
  }

  /** Keeps every other point of every column and doubles the stride. */
  thin() {
    for (const c of COLUMNS) this[c] = this[c].filter((_, i) => i % 2 === 0);
    this.stride *= 2;
  }
}
