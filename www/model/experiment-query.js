// The Experiments panel's settings in the page's address: `exp` (build, a shipped file's name,
// or upload), for a built sweep each of its settings as `exp.*`, and `exp.metric` when not the
// default. No DOM: experiment-panel.js applies what `readExperimentQuery` reads.

import { SHIPPED, SWEEP_PARAMETERS, METRICS, builderDefaults } from './experiment.js';

/** The metric the panel shows first. */
export const DEFAULT_METRIC = METRICS[0].key;

/** The pairs of the panel's settings `{mode, build, file, upload, metricKey}`. */
export function experimentQuery({ mode, build, file, upload, metricKey }) {
  const q = {};
  if (mode === 'build') {
    q.exp = 'build';
    const b = build;
    Object.assign(q, { 'exp.scene': b.scene, 'exp.param': b.param, 'exp.from': b.from, 'exp.to': b.to, 'exp.values': b.values, 'exp.spacing': b.spacing, 'exp.seeds': b.seeds });
  } else if (mode === 'file') {
    q.exp = file;
  } else {
    q.exp = 'upload';
    if (upload) q['exp.upload'] = upload.name;
  }
  if (metricKey !== DEFAULT_METRIC) q['exp.metric'] = metricKey;
  return q;
}

/**
 * Reads an address's pairs (`exp`, and params.js `fromQuery`'s `experiment`: the `exp.*` ones
 * without the prefix) against the built-in `scenes` (names): `{mode, build (a built sweep's
 * settings, in build mode), file (a shipped one's name, in file mode), metricKey (when given and
 * known), errors}`, the errors as texts for the page's notice.
 */
export function readExperimentQuery(exp, fields, scenes) {
  const errors = [];
  const out = { mode: 'build', build: undefined, file: undefined, metricKey: undefined, errors };
  if (fields.metric !== undefined) {
    if (METRICS.some((m) => m.key === fields.metric)) out.metricKey = fields.metric;
    else errors.push(`no metric "${fields.metric}" in the Experiments panel`);
  }
  if (exp === undefined || exp === 'build') {
    const scene = scenes.includes(fields.scene) ? fields.scene : scenes[0];
    if (fields.scene !== undefined && scene !== fields.scene) errors.push(`no scene "${fields.scene}" for experiments`);
    const known = SWEEP_PARAMETERS.some((p) => p.path === fields.param);
    if (fields.param !== undefined && !known) errors.push(`no sweep parameter "${fields.param}" in the list`);
    const b = builderDefaults(known ? fields.param : undefined, scene);
    for (const key of ['from', 'to', 'values', 'seeds']) {
      if (fields[key] === undefined) continue;
      const v = Number(fields[key]);
      if (fields[key].trim() !== '' && Number.isFinite(v)) b[key] = v;
      else errors.push(`exp.${key}: not a number: "${fields[key]}"`);
    }
    if (fields.spacing === 'linear' || fields.spacing === 'log') b.spacing = fields.spacing;
    else if (fields.spacing !== undefined) errors.push(`exp.spacing: "${fields.spacing}" is neither linear nor log`);
    out.build = b;
  } else if (exp === 'upload') {
    out.mode = 'upload';
    errors.push(`This link was made from an uploaded experiment${fields.upload ? ` (${fields.upload})` : ''}: upload it again in the Experiments panel`);
  } else if (SHIPPED.some((s) => s.file === exp)) {
    out.mode = 'file';
    out.file = exp;
  } else {
    errors.push(`no shipped experiment "${exp}"`);
  }
  return out;
}
