// The page's parameters: their schema (units, hints), defaults, and the URL query string. No DOM.
//
// A parameter set is {camera: {width, height, fx, fy, cx, cy}, noise: {pixel_std, seed},
// corruption: {outlier_fraction, outlier_seed, dropout_fraction, dropout_seed, swap_count,
// swap_max_distance, swap_seed}, filter: {…every field of the config's "filter" section but
// "ransac"…}, ransac: {enabled, threshold, probability, max_hypotheses, seed}, initFromTruth: bool}.
// `noise` and `corruption` exist for simulated scenes only (null otherwise). The defaults of a
// source are its file's values merged over the documented defaults (README, config table).

/** The documented defaults of the config's "filter" section (README, `FilterConfig::default`). */
export const FILTER_DEFAULTS = Object.freeze({
  fps: 30,
  initial_position: [0, 0, 0],
  initial_rotation: [1, 0, 0, 0],
  initial_velocity: [0, 0, 0],
  initial_angular_velocity: [0, 0, 0],
  velocity_std: 0.75,
  angular_velocity_std: 0.75,
  linear_accel_std: 2,
  angular_accel_std: 2,
  pixel_std: 1,
  initial_inverse_depth: 0.1,
  inverse_depth_std: 0.5,
  linearity_threshold: 0.1,
  gate_chi2: 5.9915,
  max_missed: 20,
  delete_below_ratio: 0.5,
  delete_after: 5,
  max_features: 100,
  target_measured: 30,
  init_max_displacement: 30,
  update_iterations: 1,
});

/** The defaults of the `"ransac"` object of the filter section (`RansacConfig`); threshold null
 * means "the filter's pixel_std". */
export const RANSAC_DEFAULTS = Object.freeze({ enabled: false, threshold: null, probability: 0.99, max_hypotheses: 1000, seed: 0 });

// type: "number" (finite), "int" (non-negative integer), "vec3", "quat" (4 numbers), "bool" (a
// checkbox); nullable: the label of the null choice; suggest: the value a null field's box offers
// when its default is null too.
const CAMERA_FIELDS = [
  { key: 'width', label: 'width', unit: 'px', type: 'int', hint: 'image width; points are seen when 0 ≤ u < width' },
  { key: 'height', label: 'height', unit: 'px', type: 'int', hint: 'image height; points are seen when 0 ≤ v < height' },
  { key: 'fx', label: 'fx', unit: 'px', type: 'number', hint: 'focal length in pixels, horizontal' },
  { key: 'fy', label: 'fy', unit: 'px', type: 'number', hint: 'focal length in pixels, vertical' },
  { key: 'cx', label: 'cx', unit: 'px', type: 'number', hint: 'principal point, u' },
  { key: 'cy', label: 'cy', unit: 'px', type: 'number', hint: 'principal point, v' },
];

const NOISE_FIELDS = [
  { key: 'pixel_std', label: 'pixel noise σ', unit: 'px', type: 'number', hint: 'simulated N(0, σ²) noise added to u and v' },
  { key: 'seed', label: 'noise seed', unit: '', type: 'int', hint: 'the same seed gives the same track file' },
];

const FILTER_FIELDS = [
  { key: 'fps', label: 'frame rate', unit: 'frames/s', type: 'number', hint: 'Δt = 1/fps between frames' },
  { key: 'initial_position', label: 'initial position r⁰', unit: 'm', type: 'vec3', hint: 'world, known exactly (defines the world frame); taken from the truth when starting from the truth' },
  { key: 'initial_rotation', label: 'initial rotation q⁰', unit: '[w, x, y, z]', type: 'quat', hint: 'world_from_camera, known exactly; taken from the truth when starting from the truth' },
  { key: 'initial_velocity', label: 'initial velocity v⁰', unit: 'm/s', type: 'vec3', hint: 'world frame; from the first two truth poses when starting from the truth' },
  { key: 'initial_angular_velocity', label: 'initial angular velocity ω⁰', unit: 'rad/s', type: 'vec3', hint: 'camera frame; from the first two truth poses when starting from the truth' },
  { key: 'velocity_std', label: 'σ of v⁰', unit: 'm/s', type: 'number', hint: 'initial uncertainty of each component of v⁰' },
  { key: 'angular_velocity_std', label: 'σ of ω⁰', unit: 'rad/s', type: 'number', hint: 'initial uncertainty of each component of ω⁰' },
  { key: 'linear_accel_std', label: 'σ_a (process noise)', unit: 'm/s²', type: 'number', hint: 'linear acceleration impulses of the constant-velocity model' },
  { key: 'angular_accel_std', label: 'σ_α (process noise)', unit: 'rad/s²', type: 'number', hint: 'angular acceleration impulses of the constant-velocity model' },
  { key: 'pixel_std', label: 'measurement σ', unit: 'px', type: 'number', hint: 'R: the filter\'s σ of u and of v' },
  { key: 'initial_inverse_depth', label: 'initial inverse depth ρ₀', unit: '1/m', type: 'number', hint: 'given to every new feature' },
  { key: 'inverse_depth_std', label: 'σ_ρ', unit: '1/m', type: 'number', hint: 'uncertainty of ρ₀' },
  { key: 'linearity_threshold', label: 'linearity threshold', unit: '', type: 'number', hint: 'convert to XYZ when the linearity index 4σ_d|cos α|/d falls below this' },
  { key: 'gate_chi2', label: 'χ² gate', unit: 'χ², 2 dof', type: 'number', nullable: 'no gate', hint: 'reject an observation whose νᵀS⁻¹ν exceeds this (5.9915 = 95 %, 13.8155 = 99.9 %)' },
  { key: 'max_missed', label: 'max missed', unit: 'frames', type: 'int', hint: 'delete a feature not measured for more than this many frames' },
  { key: 'delete_below_ratio', label: 'delete below ratio', unit: 'of predicted', type: 'number', hint: 'delete a feature used in fewer than this fraction of the frames it was predicted in (Civera\'s map management: born from a mismatch, or sliding along an edge); 0: off' },
  { key: 'delete_after', label: 'delete after', unit: 'frames', type: 'int', hint: 'the ratio rule applies once a feature has been predicted in more than this many frames' },
  { key: 'max_features', label: 'max features', unit: 'features', type: 'int', nullable: 'no cap', hint: 'at most this many features in the state' },
  { key: 'target_measured', label: 'target measured', unit: 'per frame', type: 'int', nullable: 'every new one', hint: 'initialise new features (spread over the image) until this many are measured' },
  { key: 'init_max_displacement', label: 'init max displacement', unit: 'px', type: 'number', nullable: 'no check', hint: 'initialise a new feature only from a track also seen in the previous frame less than this far away: a mismatch rarely lands next to the track\'s last pixel' },
  { key: 'update_iterations', label: 'update iterations', unit: '', type: 'int', hint: '1: EKF; more: iterated EKF' },
];

const RANSAC_FIELDS = [
  { key: 'enabled', label: '1-point RANSAC', unit: '', type: 'bool', hint: 'after the gate, keep the largest set of measurements that agree with the update from a single one (Civera, Grasa, Davison & Montiel, JFR 2010); off: the gate alone' },
  { key: 'threshold', label: 'inlier threshold', unit: 'px', type: 'number', nullable: '= measurement σ', suggest: 2, hint: 'a measurement supports a hypothesis when its residual after that hypothesis\'s update is below this' },
  { key: 'probability', label: 'success probability', unit: '', type: 'number', hint: 'of drawing at least one outlier-free hypothesis; sets how many are drawn (0 < p < 1)' },
  { key: 'max_hypotheses', label: 'max hypotheses', unit: 'per frame', type: 'int', hint: 'at most this many hypotheses per frame' },
  { key: 'seed', label: 'RANSAC seed', unit: '', type: 'int', hint: 'of the hypothesis draws, mixed with the frame number' },
];

const CORRUPTION_FIELDS = [
  { key: 'outlier_fraction', label: 'outliers', unit: 'fraction', type: 'number', hint: 'each observation is replaced, with this probability, by a pixel uniform over the image (a mismatch); 0: none' },
  { key: 'outlier_seed', label: 'outlier seed', unit: '', type: 'int', hint: 'of the outliers (each corruption has its own seed)' },
  { key: 'dropout_fraction', label: 'dropout', unit: 'fraction', type: 'number', hint: 'each observation is removed with this probability; 0: none' },
  { key: 'dropout_seed', label: 'dropout seed', unit: '', type: 'int', hint: 'of the dropout' },
  { key: 'swap_count', label: 'track swaps', unit: 'swaps', type: 'int', hint: 'this many times, a random frame and a pair of features seen there closer than the max distance exchange their ids from that frame on (a tracker jumping to its neighbour); 0: none' },
  { key: 'swap_max_distance', label: 'swap max distance', unit: 'px', type: 'number', hint: 'the largest pixel distance of a swapped pair' },
  { key: 'swap_seed', label: 'swap seed', unit: '', type: 'int', hint: 'of the swaps' },
];

/** The groups of the parameter panel, in order. A group whose value is null in a parameter set
 * (noise and corruption for uploaded tracks) is not shown. */
export const GROUPS = [
  { group: 'camera', title: 'Camera', fields: CAMERA_FIELDS },
  { group: 'noise', title: 'Simulated noise', fields: NOISE_FIELDS },
  { group: 'corruption', title: 'Simulated corruption', fields: CORRUPTION_FIELDS },
  { group: 'filter', title: 'Filter', fields: FILTER_FIELDS },
  { group: 'ransac', title: '1-point RANSAC', fields: RANSAC_FIELDS, switch: 'enabled' },
];

/** The checkbox "start from the truth". */
export const INIT_FIELD = {
  key: 'initFromTruth', label: 'start from the truth',
  hint: 'initial pose and velocities from the first two truth poses (--init-from-truth); off: the filter starts from the initial values below, its world is not the truth\'s, and the truth plots compare unaligned frames (as the CLI does)',
};

const clone = (v) => JSON.parse(JSON.stringify(v));

/**
 * The defaults of a source: `file` is the parsed scene or config JSON, `isScene` whether it is
 * simulated (then it has noise and the truth), `hasTruth` whether a truth comes with it.
 */
export function defaultsFor(file, { isScene, hasTruth }) {
  const cam = file.camera;
  const filter = { ...clone(FILTER_DEFAULTS) };
  if (file.trajectory && Number.isFinite(file.trajectory.fps)) filter.fps = file.trajectory.fps;
  const params = {
    camera: { width: cam.width, height: cam.height, fx: cam.fx, fy: cam.fy, cx: cam.cx, cy: cam.cy },
    noise: isScene ? { pixel_std: file.noise?.pixel_std ?? 0, seed: file.noise?.seed ?? 0 } : null,
    corruption: isScene ? corruptionOf(file) : null,
    filter,
    ransac: { ...RANSAC_DEFAULTS },
    initFromTruth: Boolean(isScene && hasTruth),
  };
  return applyFilterFields(params, file.filter || {});
}

/** The corruption of a scene file as panel values (0 where absent). */
function corruptionOf(file) {
  return {
    outlier_fraction: file.outliers?.fraction ?? 0,
    outlier_seed: file.outliers?.seed ?? 0,
    dropout_fraction: file.dropout?.fraction ?? 0,
    dropout_seed: file.dropout?.seed ?? 0,
    swap_count: file.track_swaps?.count ?? 0,
    swap_max_distance: file.track_swaps?.max_distance ?? 20,
    swap_seed: file.track_swaps?.seed ?? 0,
  };
}

/**
 * A copy of `params` with the fields of a `"filter"` section (as in a config file or a
 * `--filter` file) applied: `"ransac"` (an object turns it on, null off) goes to the ransac
 * group, every other field to `filter`.
 */
export function applyFilterFields(params, section) {
  const p = clone(params);
  for (const [key, value] of Object.entries(section)) {
    if (key !== 'ransac') p.filter[key] = clone(value);
    else if (value === null) p.ransac.enabled = false;
    else p.ransac = { ...RANSAC_DEFAULTS, ...clone(value), enabled: true };
  }
  return p;
}

/** The `"filter"` overrides of a parameter set, as `--filter` takes them: every filter field,
 * and `"ransac"` as an object (threshold left out when it is the default, pixel_std) or null. */
export function filterSection(params) {
  const r = params.ransac;
  let ransac = null;
  if (r.enabled) {
    ransac = { probability: r.probability, max_hypotheses: r.max_hypotheses, seed: r.seed };
    if (r.threshold !== null) ransac.threshold = r.threshold;
  }
  return { ...params.filter, ransac };
}

/** Formats a value for an input or the URL: numbers in shortest round-trip form, null as "null". */
export function formatValue(value) {
  if (value === null) return 'null';
  if (Array.isArray(value)) return value.map(String).join(',');
  return String(value);
}

/**
 * Parses the text of a field (`type` as in the schema); returns {value} or {error}. Vectors are
 * comma-separated. Range checks beyond "a number" are the wasm validation's job.
 */
export function parseValue(field, text) {
  const t = String(text).trim();
  if (field.type === 'bool') {
    if (t === 'true' || t === '1') return { value: true };
    if (t === 'false' || t === '0') return { value: false };
    return { error: `${field.key}: expected true or false, found "${t}"` };
  }
  if (field.nullable && t === 'null') return { value: null };
  const numbers = t.split(',').map((s) => (s.trim() === '' ? NaN : Number(s)));
  const count = { vec3: 3, quat: 4 }[field.type] ?? 1;
  if (numbers.length !== count || !numbers.every(Number.isFinite)) {
    return { error: `${field.key}: expected ${count === 1 ? 'a number' : `${count} numbers`}, found "${t}"` };
  }
  if (field.type === 'int' && !(Number.isInteger(numbers[0]) && numbers[0] >= 0)) {
    return { error: `${field.key}: expected a non-negative integer, found "${t}"` };
  }
  return { value: count === 1 ? numbers[0] : numbers };
}

const sameValue = (a, b) => formatValue(a) === formatValue(b);

/**
 * The query string of a parameter set: the source, then every parameter that differs from the
 * source's defaults, as `group.key=value` (`filter.pixel_std=2`, `camera.fx=480`,
 * `noise.seed=7`, `ransac.enabled=true`, `truth=0`), and `extra` pairs (view, speed) as given.
 */
export function toQuery(sourceKey, params, defaults, extra = {}) {
  const q = new URLSearchParams();
  q.set('source', sourceKey);
  for (const { group, fields } of GROUPS) {
    if (!params[group]) continue;
    for (const f of fields) {
      if (!sameValue(params[group][f.key], defaults[group][f.key])) q.set(`${group}.${f.key}`, formatValue(params[group][f.key]));
    }
  }
  if (params.initFromTruth !== defaults.initFromTruth) q.set('truth', params.initFromTruth ? '1' : '0');
  for (const [k, v] of Object.entries(extra)) if (v !== undefined && v !== null) q.set(k, String(v));
  return q.toString();
}

/**
 * Reads a query string: {source, overrides: [{group, key, value}], initFromTruth?, extra,
 * experiment, errors}. `experiment` has the Experiments panel's `exp.*` pairs (without the
 * prefix), for experiment-panel.js to read. Unknown or malformed parameters are reported in
 * `errors` and skipped.
 */
export function fromQuery(search) {
  const q = new URLSearchParams(search);
  const out = { source: q.get('source'), overrides: [], initFromTruth: undefined, extra: {}, experiment: {}, errors: [] };
  for (const [name, text] of q) {
    if (name === 'source') continue;
    if (name.startsWith('exp.')) {
      out.experiment[name.slice(4)] = text;
      continue;
    }
    if (name === 'truth') {
      out.initFromTruth = text === '1';
      continue;
    }
    const dot = name.indexOf('.');
    if (dot < 0) {
      out.extra[name] = text;
      continue;
    }
    const group = name.slice(0, dot);
    const key = name.slice(dot + 1);
    const field = GROUPS.find((g) => g.group === group)?.fields.find((f) => f.key === key);
    if (!field) {
      out.errors.push(`unknown parameter ${name}`);
      continue;
    }
    const parsed = parseValue(field, text);
    if (parsed.error) out.errors.push(`${group}.${parsed.error}`);
    else out.overrides.push({ group, key, value: parsed.value });
  }
  return out;
}

/** A copy of `params` with `overrides` ([{group, key, value}]) applied where the group exists. */
export function applyOverrides(params, overrides) {
  const p = clone(params);
  for (const { group, key, value } of overrides) if (p[group]) p[group][key] = clone(value);
  return p;
}

export { clone };
