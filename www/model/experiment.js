// Experiments on the page's side, with no DOM and no wasm of its own: the sweeps the Experiments
// panel builds (a scene, one parameter, a range of values, seeds → an experiment file as
// `monoslam sweep` reads it), the files shipped in examples/experiments/, the points of an
// experiment read back from its JSON, the tidy CSV's rows read back, and the results as they
// come in. The wasm `Experiment` (in the Workers) parses, validates and runs; the statistics over
// seeds that the plots draw (the mean and the 5–95 % band) are the wasm `spread`, given to
// `ExperimentResults` by the panel.

/** The experiment files shipped in examples/experiments/ (the page fetches them from its own
 * server, with the files they refer to: `s3-real.json` the s3 tracks in data/s3/, `robustness.json` and
 * `consistency.json` the scenes in examples/scenes/motions/). */
export const SHIPPED = [
  { file: 'noise-levels.json', title: 'accuracy against the pixel noise (10 levels × 20 seeds)' },
  { file: 'focal-length.json', title: 'accuracy against the focal length (5 × 10)' },
  { file: 'initial-variance.json', title: 'accuracy against the initial σ_v and σ_ρ (6 × 3 × 5)' },
  { file: 'fig3-position-error.json', title: 'thesis Fig. 3: noise-free and σ = 1 (2 × 20)' },
  { file: 'fig5-trajectory.json', title: 'thesis Fig. 5: route and map (one run)' },
  { file: 'fig6-reprojection.json', title: 'thesis Fig. 6: reprojection error, 4 noise levels (4 × 10)' },
  { file: 's3-real.json', title: 'thesis Fig. 4 and 5 on the real s3 tracks (1 run)' },
  { file: 'robustness.json', title: 'the default filter on recorded EuRoC camera paths (3 × 2 × 2)' },
  { file: 'consistency.json', title: 'does the covariance tell the truth? three linearisations on EuRoC paths (3 × 2 × 3 × 20)' },
];

/** The parameters the panel can sweep: a dotted path (several, joined by commas, take the same
 * value), a label and unit, and the range offered when it is chosen. `positive`: the values
 * must be > 0 (then log spacing makes sense); `max`: an upper bound. */
export const SWEEP_PARAMETERS = [
  { path: 'noise.pixel_std', label: 'pixel noise σ, R unchanged', unit: 'px', from: 0.5, to: 2, values: 4, spacing: 'linear', min: 0 },
  { path: 'noise.pixel_std,filter.pixel_std', label: 'pixel noise σ, with R matching', unit: 'px', from: 0.25, to: 4, values: 5, spacing: 'log', positive: true },
  { path: 'camera.fx,camera.fy', label: 'focal length f = fx = fy', unit: 'px', from: 250, to: 1000, values: 5, spacing: 'log', positive: true },
  { path: 'filter.linear_accel_std', label: 'σ_a: linear process noise', unit: 'm/s²', from: 0.1, to: 10, values: 5, spacing: 'log', positive: true },
  { path: 'filter.angular_accel_std', label: 'σ_α: angular process noise', unit: 'rad/s²', from: 0.03, to: 3, values: 5, spacing: 'log', positive: true },
  { path: 'filter.velocity_std,filter.angular_velocity_std', label: 'σ of v⁰ and of ω⁰ (initial velocities)', unit: 'm/s, rad/s', from: 0.003, to: 1, values: 6, spacing: 'log', positive: true },
  { path: 'filter.inverse_depth_std', label: 'σ_ρ of a new feature', unit: '1/m', from: 0.1, to: 1, values: 4, spacing: 'log', positive: true },
  { path: 'filter.initial_inverse_depth', label: 'ρ₀ of a new feature', unit: '1/m', from: 0.05, to: 0.5, values: 4, spacing: 'log', positive: true },
  { path: 'outliers.fraction', label: 'outliers: fraction of mismatches', unit: 'fraction', from: 0, to: 0.5, values: 6, spacing: 'linear', min: 0, max: 1 },
];


/** Limits of the builder (the experiment format allows more; the page is slower than the CLI). */
export const MAX_VALUES = 50;
export const MAX_SEEDS = 1000;

/** The builder's settings for `path` with its offered range. */
export function builderDefaults(path = SWEEP_PARAMETERS[0].path, scene = 'room') {
  const p = SWEEP_PARAMETERS.find((q) => q.path === path) ?? SWEEP_PARAMETERS[0];
  return { scene, param: p.path, from: p.from, to: p.to, values: p.values, spacing: p.spacing, seeds: 5 };
}

/** A number in its shortest form at 6 significant digits (0.1 + 0.2 → 0.3). */
export const tidy = (x) => Number(x.toPrecision(6));

/** The values of a range: `count` from `from` to `to`, evenly spaced ("linear") or in equal
 * ratios ("log"). Throws an Error that says what is wrong with the range. */
export function rangeValues({ from, to, values: count, spacing }, parameter) {
  const name = parameter?.path ?? 'the parameter';
  if (!Number.isFinite(from) || !Number.isFinite(to)) throw new Error(`${name}: "from" and "to" must be numbers`);
  if (!Number.isInteger(count) || count < 1 || count > MAX_VALUES) throw new Error(`${name}: the number of values must be an integer from 1 to ${MAX_VALUES}`);
  if (spacing !== 'linear' && spacing !== 'log') throw new Error(`${name}: spacing must be linear or log`);
  if (spacing === 'log' && !(from > 0 && to > 0)) throw new Error(`${name}: log spacing needs "from" and "to" above 0 (found ${from} and ${to}); use linear`);
  if (count === 1) return [tidy(from)];
  if (count > 1 && from === to) throw new Error(`${name}: "from" and "to" are the same; choose 1 value or a range`);
  const out = [];
  for (let i = 0; i < count; i++) {
    const t = i / (count - 1);
    out.push(tidy(spacing === 'log' ? from * (to / from) ** t : from + (to - from) * t));
  }
  return out;
}

/**
 * The experiment of the builder's settings {scene, param, from, to, values, spacing, seeds}, its
 * scene one of `scenes` (the names of the wasm's `builtinScenes()`): {spec (the object), text (the JSON as a
 * file would hold it)}. Throws an Error naming what is
 * wrong; the ranges of the values themselves (a negative σ, a zero focal length) are the wasm
 * parser's to check, which names the key and the run.
 */
export function buildExperiment(settings, scenes) {
  const parameter = SWEEP_PARAMETERS.find((p) => p.path === settings.param);
  if (!parameter) throw new Error(`no parameter ${settings.param} in the list`);
  if (!scenes.includes(settings.scene)) throw new Error(`no built-in scene ${settings.scene} (there are ${scenes.join(' and ')})`);
  const { seeds } = settings;
  if (!Number.isInteger(seeds) || seeds < 1 || seeds > MAX_SEEDS) throw new Error(`seeds: must be an integer from 1 to ${MAX_SEEDS}`);
  const values = rangeValues(settings, parameter);
  const spec = {
    name: `${settings.scene}-${parameter.path.replace(/[._,]/g, '-')}`,
    description: `${parameter.path} (${parameter.label}) from ${values[0]} to ${values.at(-1)} ${parameter.unit}, `
      + `${values.length} value${values.length === 1 ? '' : 's'}${values.length > 2 ? ` (${settings.spacing})` : ''} × ${seeds} seed${seeds === 1 ? '' : 's'}, `
      + `on the ${settings.scene}, started from the truth; built in the monoslam page`,
    scene: settings.scene,
    seeds,
    grid: { [parameter.path]: values },
  };
  return { spec, text: formatExperiment(spec) };
}

/** An experiment object as a file: one key per line, lists and objects inside on one line. */
export function formatExperiment(spec) {
  const lines = Object.entries(spec).map(([k, v]) => `  ${JSON.stringify(k)}: ${inline(v)}`);
  return `{\n${lines.join(',\n')}\n}\n`;
}

function inline(v) {
  if (Array.isArray(v)) return `[${v.map(inline).join(', ')}]`;
  if (v && typeof v === 'object') return `{${Object.entries(v).map(([k, x]) => `${JSON.stringify(k)}: ${inline(x)}`).join(', ')}}`;
  return JSON.stringify(v);
}

/** The metrics the panel plots against the swept parameter, from a run's summary row (an
 * object of the CSV's columns, numbers or null). `log`: drawn on a log axis when positive. */
export const METRICS = [
  { key: 'ate_pct', label: 'Sim(3) ATE, % of the path length', short: 'Sim(3) ATE / length (%)', value: (r, lib) => lib.atePercent(r.ate_rmse_sim3 ?? undefined, r.trajectory_length ?? undefined) ?? null },
  { key: 'ate_rmse_sim3', label: 'Sim(3) ATE (m)', short: 'Sim(3) ATE (m)' },
  { key: 'ate_rmse', label: 'raw ATE, unaligned (m)', short: 'raw ATE (m)' },
  { key: 'reprojection_rms_settled', label: 'reprojection RMS from frame 30 (px)', short: 'reprojection RMS, settled (px)' },
  { key: 'mean_nees', label: 'mean NEES of the position (3 if consistent)', short: 'mean NEES', log: true },
  { key: 'mean_nees_orientation', label: 'mean NEES of the orientation (3 if consistent)', short: 'mean orientation NEES', log: true },
  { key: 'mean_nees_pose', label: 'mean NEES of the pose, 6 dof (6 if consistent)', short: 'mean pose NEES', log: true },
  { key: 'mean_nis', label: 'mean NIS / dof (1 if consistent)', short: 'mean NIS / dof' },
  { key: 'scale_in_2sigma_pct', label: 'truth within the scale\'s 2σ, % of frames (about 95 if honest)', short: 'scale in 2σ (%)', value: (r) => (r.scale_in_2sigma === null || r.scale_in_2sigma === undefined ? null : 100 * r.scale_in_2sigma) },
  { key: 'scale_std', label: 'the filter\'s σ of the metric scale, relative, last frame', short: 'scale σ (relative)', log: true },
  { key: 'scale', label: 'metric scale, estimated over true, last frame (1: the true scale)', short: 'scale' },
  { key: 'sim3_scale', label: 'Sim(3) scale (1: the true scale)', short: 'Sim(3) scale' },
  { key: 'map_rmse_sim3', label: 'map RMSE after Sim(3) (m)', short: 'map RMSE (m)' },
];
for (const m of METRICS) m.value ??= (r) => r[m.key];
// `lib`: the wasm module (or anything with its `spread` and `atePercent`), for derived metrics.

/** The per-frame columns the Experiments tab offers (`experimentBand` takes any column of the
 * per-frame CSV, src/run/frames_csv.rs); `nees`: the NEES's name, for the χ² band of its average
 * over the runs (`experimentAneesInBand`, which knows its degrees of freedom). */
export const FRAME_COLUMNS = [
  { key: 'position_error', label: 'position error (m)' },
  { key: 'reprojection_rms', label: 'reprojection RMS (px)' },
  { key: 'nees', label: 'position NEES (log)', log: true, nees: 'position NEES' },
  { key: 'nees_orientation', label: 'orientation NEES (log)', log: true, nees: 'orientation NEES' },
  { key: 'nees_pose', label: 'pose NEES, 6 dof (log)', log: true, nees: 'pose NEES' },
  { key: 'nis_per_dof', label: 'NIS / dof' },
  { key: 'scale', label: 'metric scale, estimated over true (1: the true scale)' },
  { key: 'scale_std', label: 'the filter\'s σ of the scale, relative (log)', log: true },
];

/**
 * The results of an experiment as they come in, in any order: each run's CSV row (kept by run
 * index, for the CSV in index order), its summary values, its per-frame CSV (for the bands; at
 * most `maxFramesPerPoint` per point — 100, fewer when there are more than 30 points — to bound
 * memory) and the runs that failed.
 */
export class ExperimentResults {
  /** `meta`: the Worker's `experiment` reply ({header, parameters, runCount, pointCount, seeds});
   * `lib`: the wasm module, whose `csvFields(line)` (the CSV's fields, as the CLI reads them), `spread(values)` ({mean, low, high, n} of the finite values,
   * the sweep's own statistics; null for none) and `atePercent` the results use. */
  constructor(meta, lib, { maxFramesPerPoint = Math.min(100, Math.max(3, Math.floor(3000 / meta.pointCount))) } = {}) {
    this.meta = meta;
    this.lib = lib;
    this.columns = lib.csvFields(meta.header);
    this.rows = new Array(meta.runCount).fill(null); // CSV lines by run index
    this.values = new Array(meta.runCount).fill(null); // {column: number|null} by run index
    this.points = new Array(meta.runCount).fill(-1); // point of each finished run
    this.frames = Array.from({ length: meta.pointCount }, () => []); // per-frame CSVs by point
    this.failures = new Map(); // run index → {label, message}
    this.done = 0; // runs with a row
    this.diverged = 0;
    this.maxFramesPerPoint = maxFramesPerPoint;
  }

  /** A run's result: {index, point, row, framesCsv, diverged} (worker.js `experimentRun`). */
  add(r) {
    if (this.rows[r.index] !== null) return;
    const fields = this.lib.csvFields(r.row);
    if (fields.length !== this.columns.length) throw new Error(`run ${r.index}: ${fields.length} fields for ${this.columns.length} columns`);
    const v = {};
    this.columns.forEach((c, i) => {
      const f = fields[i];
      v[c] = f === '' ? null : f === 'true' ? true : f === 'false' ? false : Number.isFinite(Number(f)) ? Number(f) : f;
    });
    this.rows[r.index] = r.row;
    this.values[r.index] = v;
    this.points[r.index] = r.point;
    if (this.frames[r.point].length < this.maxFramesPerPoint) this.frames[r.point].push(r.framesCsv);
    this.failures.delete(r.index);
    this.done += 1;
    if (r.diverged) this.diverged += 1;
  }

  fail(index, label, message) {
    this.failures.set(index, { label, message });
  }

  get complete() {
    return this.done === this.meta.runCount;
  }

  /** Run indices without a row, in order (what a resumed run does). */
  remaining() {
    const out = [];
    for (let i = 0; i < this.rows.length; i++) if (this.rows[i] === null) out.push(i);
    return out;
  }

  /** The tidy CSV of the runs finished so far, in run-index order: `monoslam sweep`'s
   * `summary.csv` when all are. */
  csv() {
    let out = `${this.meta.header}\n`;
    for (const row of this.rows) if (row !== null) out += `${row}\n`;
    return out;
  }

  /** For each point, of `metric` (an entry of METRICS): {runs (finished), count (of them with a
   * value), mean, low, high (5 % and 95 %; null without values), diverged, untrusted (runs whose
   * `trusted` is false: the verdict's own warning), bySeed (the value of each seed, null where
   * not finished or missing)}. */
  stats(metric) {
    const seeds = this.meta.seeds;
    return Array.from({ length: this.meta.pointCount }, (_, p) => {
      const values = [];
      let n = 0;
      let diverged = 0;
      let untrusted = 0;
      const bySeed = new Array(seeds).fill(null);
      for (let s = 0; s < seeds; s++) {
        const v = this.values[p * seeds + s];
        if (!v) continue;
        n += 1;
        if (v.diverged === true) diverged += 1;
        if (v.trusted === false) untrusted += 1;
        const x = metric.value(v, this.lib);
        if (x !== null && Number.isFinite(x)) {
          values.push(x);
          bySeed[s] = x;
        }
      }
      const m = this.lib.spread(values);
      return { runs: n, count: values.length, diverged, untrusted, bySeed, mean: m?.mean ?? null, low: m?.low ?? null, high: m?.high ?? null };
    });
  }
}

/** "1 run", "2 runs". */
export const plural = (n, word) => `${n} ${word}${n === 1 ? '' : 's'}`;

/** "1.2 s", "3 min 05 s". */
export function duration(seconds) {
  if (!Number.isFinite(seconds)) return '—';
  if (seconds < 60) return `${seconds.toFixed(seconds < 10 ? 1 : 0)} s`;
  const m = Math.floor(seconds / 60);
  const s = Math.round(seconds - 60 * m);
  return `${m} min ${String(s).padStart(2, '0')} s`;
}
