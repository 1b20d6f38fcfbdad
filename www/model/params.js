// The page's parameters: their schema (units, hints), defaults, and the URL query string. No DOM.
//
// A parameter set is {camera: {width, height, fx, fy, cx, cy}, noise: {pixel_std, seed},
// corruption: {outlier_fraction, outlier_seed, dropout_fraction, dropout_seed, swap_count,
// swap_max_distance, swap_seed}, filter: {…every field of the config's "filter" section but
// "ransac"…}, ransac: {enabled, threshold, probability, max_hypotheses, seed}, initFromTruth: bool}.
// `noise` and `corruption` exist for simulated scenes only (null otherwise). The defaults of a
// source are its file's values merged over the library's defaults.
//
// Every field (label, unit, hint, kind, default) is the library's: `initParams(wasm)` builds the
// filter's and RANSAC's from `wasm.filterSchema()` and the camera's, the simulated noise's and
// the simulated corruption's from `wasm.sceneSchema()`, before anything else here is used (the
// page, Node tests).

/** The defaults of the config's "filter" section but "ransac" (`FilterConfig::default`, from
 * the schema). */
export let FILTER_DEFAULTS = null;

/** The defaults of the `"ransac"` object of the filter section (`RansacConfig`, from the
 * schema), and `enabled` (on when the schema's default section is an object, off when null);
 * threshold null means "the filter's pixel_std". */
export let RANSAC_DEFAULTS = null;

let FILTER_FIELDS = null;
let RANSAC_FIELDS = null;
/** The wasm module: its `effectiveFilter(json, name)` (a file's whole "filter" section as the
 * library reads it) and `sceneNoise(json, name)` (a scene's noise and corruption, likewise). */
let LIBRARY = null;

/** A field of the wasm schema as the panel takes it (kind → type; null choices undefined;
 * `basic`: shown first, the others under "Advanced"). */
function panelField(f) {
  return { key: f.key, label: f.label, unit: f.unit, type: f.kind, hint: f.hint, nullable: f.nullable ?? undefined, suggest: f.suggest ?? undefined, choices: f.choices ?? undefined, basic: Boolean(f.basic) };
}

/**
 * Builds the filter's and RANSAC's fields and defaults from `schema`, the wasm `filterSchema()`
 * (one descriptor per key of the "filter" section, in display order; the "ransac" object a
 * section with its own fields). The RANSAC group gets an on/off switch, `enabled`, for the
 * section's null (off) or object (on). The camera, noise and corruption groups come from the
 * wasm `sceneSchema()` alike.
 */
export function initParams(wasm) {
  const schema = wasm.filterSchema();
  LIBRARY = wasm;
  const sections = schema.filter((f) => f.kind === 'section');
  const ransac = sections.find((f) => f.key === 'ransac');
  if (!ransac || sections.length !== 1) throw new Error(`the filter schema has sections ${sections.map((f) => f.key).join(', ') || 'none'}; the page knows one, ransac`);
  const plain = schema.filter((f) => f.kind !== 'section');
  FILTER_FIELDS = plain.map(panelField);
  FILTER_DEFAULTS = Object.freeze(Object.fromEntries(plain.map((f) => [f.key, f.default])));
  RANSAC_FIELDS = [{ key: 'enabled', label: ransac.label, unit: '', type: 'bool', hint: ransac.hint, basic: Boolean(ransac.basic) }, ...ransac.fields.map(panelField)];
  const on = ransac.default !== null;
  RANSAC_DEFAULTS = Object.freeze({ enabled: on, ...Object.fromEntries(ransac.fields.map((f) => [f.key, f.default])), ...(on ? ransac.default : {}) });
  const scene = wasm.sceneSchema();
  GROUPS.splice(0, GROUPS.length,
    { group: 'camera', title: 'Camera', fields: scene.camera.map(panelField) },
    { group: 'noise', title: 'Simulated noise', fields: scene.noise.map(panelField) },
    { group: 'corruption', title: 'Simulated corruption', fields: scene.corruption.map(panelField) },
    { group: 'filter', title: 'Filter', fields: FILTER_FIELDS },
    { group: 'ransac', title: '1-point RANSAC', fields: RANSAC_FIELDS, switch: 'enabled' });
}

// A field as the panel takes it: type "number" (finite), "int" (non-negative integer), "vec3",
// "quat" (4 numbers), "bool" (a checkbox), "choice" (one of `choices`, a list); nullable: the
// label of the null choice; suggest: the value a null field's box offers when its default is null
// too; basic: shown first, the others under "Advanced" (the schema's kinds are the same words).

/** The groups of the parameter panel, in order (filled by `initParams`). A group whose value is
 * null in a parameter set (noise and corruption for uploaded tracks) is not shown. */
export const GROUPS = [];

/** The checkbox "start from the truth". */
export const INIT_FIELD = {
  key: 'initFromTruth', label: 'start from the truth',
  hint: 'initial pose and velocities from the first two truth poses (--init-from-truth); off: the filter starts from the initial values r⁰, q⁰, v⁰, ω⁰ (Advanced), its world is not the truth\'s, and the truth plots compare unaligned frames (as the CLI does)',
};

const clone = (v) => JSON.parse(JSON.stringify(v));

/**
 * The defaults of a source: `file` is the parsed scene or config JSON, `isScene` whether it is
 * simulated (then it has noise and the truth), `hasTruth` whether a truth comes with it.
 */
export function defaultsFor(file, { isScene, hasTruth }) {
  if (!LIBRARY) throw new Error('params.js: initParams(wasm) first');
  const cam = file.camera;
  const text = JSON.stringify(file);
  const simulated = isScene ? LIBRARY.sceneNoise(text, 'the scene') : null;
  const filter = { ...clone(FILTER_DEFAULTS) };
  const params = {
    camera: { width: cam.width, height: cam.height, fx: cam.fx, fy: cam.fy, cx: cam.cx, cy: cam.cy },
    noise: simulated?.noise ?? null,
    corruption: simulated?.corruption ?? null,
    filter,
    ransac: { ...RANSAC_DEFAULTS },
    initFromTruth: Boolean(isScene && hasTruth),
  };
  // The file's whole "filter" section as the library reads it (its fields over the defaults, the
  // frame rate from its trajectory unless it sets one).
  return applyFilterFields(params, LIBRARY.effectiveFilter(text, 'the source'));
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
  if (field.type === 'choice') {
    if (field.choices.includes(t)) return { value: t };
    return { error: `${field.key}: expected one of ${field.choices.join(', ')}, found "${t}"` };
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
