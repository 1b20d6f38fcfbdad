// The page's parameters: their schema (units, hints), defaults, and the URL query string. No DOM.
//
// A parameter set is {camera: {width, height, fx, fy, cx, cy}, noise: {pixel_std, seed},
// filter: {…every field of the config's "filter" section…}, initFromTruth: bool}. The defaults
// of a source are its file's values merged over the documented defaults (README, config table).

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
  max_features: 100,
  target_measured: 30,
  update_iterations: 1,
});

// type: "number" (finite), "int" (non-negative integer), "vec3", "quat" (4 numbers);
// nullable: the label of the null choice; scene: only for simulated scenes.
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
  { key: 'max_features', label: 'max features', unit: 'features', type: 'int', nullable: 'no cap', hint: 'at most this many features in the state' },
  { key: 'target_measured', label: 'target measured', unit: 'per frame', type: 'int', nullable: 'every new one', hint: 'initialise new features (spread over the image) until this many are measured' },
  { key: 'update_iterations', label: 'update iterations', unit: '', type: 'int', hint: '1: EKF; more: iterated EKF' },
];

/** The groups of the parameter panel, in order. */
export const GROUPS = [
  { group: 'camera', title: 'Camera', fields: CAMERA_FIELDS },
  { group: 'noise', title: 'Simulated noise', fields: NOISE_FIELDS, sceneOnly: true },
  { group: 'filter', title: 'Filter', fields: FILTER_FIELDS },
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
  Object.assign(filter, clone(file.filter || {}));
  return {
    camera: { width: cam.width, height: cam.height, fx: cam.fx, fy: cam.fy, cx: cam.cx, cy: cam.cy },
    noise: isScene ? { pixel_std: file.noise?.pixel_std ?? 0, seed: file.noise?.seed ?? 0 } : null,
    filter,
    initFromTruth: Boolean(isScene && hasTruth),
  };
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
 * `noise.seed=7`, `truth=0`), and `extra` pairs (view, speed) as given.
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
 * Reads a query string: {source, overrides: [{group, key, value}], initFromTruth?, extra, errors}.
 * Unknown or malformed parameters are reported in `errors` and skipped.
 */
export function fromQuery(search) {
  const q = new URLSearchParams(search);
  const out = { source: q.get('source'), overrides: [], initFromTruth: undefined, extra: {}, errors: [] };
  for (const [name, text] of q) {
    if (name === 'source') continue;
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
