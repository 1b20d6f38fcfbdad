// The per-frame values of a run, on the page's side: the columns the plots draw and the path the
// views draw, thinned for long runs, and the run's summary, kept as running sums so that it is
// exact whatever the thinning. No DOM. Rows come from engine.js (`Run.row`) through the Worker.

/** At most this many points per column: beyond it every other point is dropped and only every
 * `stride`-th frame is kept from then on (2, 4, 8, …), so that the plots and the path stay cheap
 * to draw for runs of any length. */
export const MAX_POINTS = 8192;

const COLUMNS = [
  'frame', 'positionError', 'reprojectionRms', 'nisPerDof', 'nisLow', 'nisHigh', 'nees', 'neesLow', 'neesHigh',
  'featuresInState', 'inverseDepth', 'measured', 'rejected', 'rejectedByRansac', 'path',
];

export class Series {
  /** `neesBand`: [low, high] of the position NEES (3 dof); `total`: frames in the run. */
  constructor(neesBand, total, maxPoints = MAX_POINTS) {
    this.neesBand = neesBand;
    this.total = total;
    this.maxPoints = maxPoints;
    this.stride = 1; // every stride-th row is kept in the columns
    this.rows = 0; // rows seen
    for (const c of COLUMNS) this[c] = [];
    this.sums = {
      reprojectionSq: 0, reprojectionDof: 0,
      nis: 0, nisCount: 0, nisInside: 0,
      nees: 0, neesCount: 0, neesInside: 0,
      errorSq: 0, errorCount: 0,
      rejected: 0, rejectedByGate: 0, rejectedByRansac: 0, unpredictable: 0, deleted: 0,
    };
    this.last = null; // the last row
  }

  /** Adds a frame's row (see engine.js `Run.row`). */
  push(r) {
    this.accumulate(r);
    if (this.rows % this.stride === 0) {
      if (this.frame.length >= this.maxPoints) this.thin();
      if (this.rows % this.stride === 0) this.keep(r);
    }
    this.rows += 1;
    this.last = r;
  }

  keep(r) {
    this.frame.push(r.frame);
    this.positionError.push(r.positionError);
    this.reprojectionRms.push(r.reprojectionRms);
    this.nisPerDof.push(r.nisPerDof);
    this.nisLow.push(r.nisLow);
    this.nisHigh.push(r.nisHigh);
    this.nees.push(r.nees);
    this.neesLow.push(this.neesBand[0]);
    this.neesHigh.push(this.neesBand[1]);
    this.featuresInState.push(r.featuresInState);
    this.inverseDepth.push(r.inverseDepth);
    this.measured.push(r.measured);
    this.rejected.push(r.rejected);
    this.rejectedByRansac.push(r.rejectedByRansac);
    this.path.push(r.position);
  }

  /** Keeps every other point of every column and doubles the stride. */
  thin() {
    for (const c of COLUMNS) this[c] = this[c].filter((_, i) => i % 2 === 0);
    this.stride *= 2;
  }

  /** The running sums, in frame order, exactly as a sum over all the rows would be. */
  accumulate(r) {
    const s = this.sums;
    if (r.reprojectionRms !== null) {
      s.reprojectionSq += r.reprojectionRms * r.reprojectionRms * r.nisDof;
      s.reprojectionDof += r.nisDof;
    }
    if (r.nisPerDof !== null) {
      s.nis += r.nisPerDof;
      s.nisCount += 1;
      if (r.nisPerDof >= r.nisLow && r.nisPerDof <= r.nisHigh) s.nisInside += 1;
    }
    if (r.nees !== null) {
      s.nees += r.nees;
      s.neesCount += 1;
      if (r.nees >= this.neesBand[0] && r.nees <= this.neesBand[1]) s.neesInside += 1;
    }
    if (r.positionError !== null) {
      s.errorSq += r.positionError * r.positionError;
      s.errorCount += 1;
    }
    s.rejected += r.rejected;
    s.rejectedByGate += r.rejectedByGate;
    s.rejectedByRansac += r.rejectedByRansac;
    s.unpredictable += r.unpredictable;
    s.deleted += r.deleted;
  }

  /**
   * The run so far in numbers, as the CLI's summary defines them: the reprojection RMS pooled
   * over every measured coordinate (√(Σ rms² · dof / Σ dof)), the mean of NIS/dof and of the
   * NEES, the share of frames inside their 95 % bands, the raw ATE (RMS of the position error).
   */
  summary() {
    const s = this.sums;
    const ratio = (a, n) => (n > 0 ? a / n : null);
    return {
      frames: this.rows,
      total: this.total,
      reprojectionRms: s.reprojectionDof > 0 ? Math.sqrt(s.reprojectionSq / s.reprojectionDof) : null,
      meanNisPerDof: ratio(s.nis, s.nisCount),
      nisInBand: ratio(s.nisInside, s.nisCount),
      meanNees: ratio(s.nees, s.neesCount),
      neesInBand: ratio(s.neesInside, s.neesCount),
      ateRaw: s.errorCount > 0 ? Math.sqrt(s.errorSq / s.errorCount) : null,
      rejected: s.rejected,
      rejectedByGate: s.rejectedByGate,
      rejectedByRansac: s.rejectedByRansac,
      unpredictable: s.unpredictable,
      featuresInState: this.last?.featuresInState ?? 0,
      deleted: s.deleted,
    };
  }
}
