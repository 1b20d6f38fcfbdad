// "Compare with": a second run over the same tracks with a few filter parameters changed (the
// standard EKF beside the OC-EKF), played with the first frame for frame, both drawn on the same
// plots and views. Its state is the query's `compare` pair: `group.key:value` items joined by
// `;` (`compare=filter.linearization:observability_constrained`). Only the filter's and RANSAC's
// parameters may differ: the tracks (the scene, its noise, its corruption) are the same. No DOM.

import { GROUPS, parseValue, formatValue } from './params.js';

/** The groups a comparison may change: the filter's. */
const COMPARABLE = new Set(['filter', 'ransac']);

/** The colours of the first and the second run (plots, views, legends): blue and orange. */
export const RUN_COLOURS = ['#1f5fd6', '#e07b00'];

/** The names of a choice's values, for the panel's selects and the runs' labels. */
export const CHOICE_LABELS = { observability_constrained: 'OC-EKF', standard: 'standard EKF', inverse_depth: 'inverse depth', xyz: 'XYZ' };

/** The names of a switch's two values, for the runs' labels: RANSAC's on/off. */
const SWITCH_LABELS = { 'ransac.enabled': ['no RANSAC', '1-point RANSAC'] };

/** Reads a `compare` value: {overrides: [{group, key, value}], errors}. Empty or absent: none. */
export function parseCompare(text) {
  const out = { overrides: [], errors: [] };
  if (!text) return out;
  for (const item of text.split(';')) {
    const at = item.indexOf(':');
    const name = at < 0 ? item : item.slice(0, at);
    const dot = name.indexOf('.');
    const [group, key] = dot < 0 ? [name, ''] : [name.slice(0, dot), name.slice(dot + 1)];
    const field = GROUPS.find((g) => g.group === group)?.fields.find((f) => f.key === key);
    if (at < 0 || !field) {
      out.errors.push(`compare: expected group.key:value, found "${item}"`);
      continue;
    }
    if (!COMPARABLE.has(group)) {
      out.errors.push(`compare: ${name} changes the tracks; only filter.* and ransac.* parameters can be compared`);
      continue;
    }
    const parsed = parseValue(field, item.slice(at + 1));
    if (parsed.error) out.errors.push(`compare: ${group}.${parsed.error}`);
    else out.overrides.push({ group, key, value: parsed.value });
  }
  return out;
}

/** The `compare` value of `overrides` (parseCompare's inverse), or undefined for none. */
export function formatCompare(overrides) {
  if (!overrides?.length) return undefined;
  return overrides.map(({ group, key, value }) => `${group}.${key}:${formatValue(value)}`).join(';');
}

/** A parameter's value as a run's label: a choice's name (CHOICE_LABELS), a switch's
 * (SWITCH_LABELS), else `name value`, the name the library's label when it is a symbol (one
 * word, its parenthesis left out: `σ_a 0.3`), else the key (`pixel_std 2`). */
function valueLabel(group, key, value) {
  const onOff = SWITCH_LABELS[`${group}.${key}`];
  if (onOff && typeof value === 'boolean') return onOff[Number(value)];
  if (CHOICE_LABELS[value]) return CHOICE_LABELS[value];
  const label = GROUPS.find((g) => g.group === group)?.fields.find((f) => f.key === key)?.label.replace(/ \(.*\)$/, '');
  return `${label && !label.includes(' ') ? label : key} ${formatValue(value)}`;
}

/** The labels of the two runs: the first by its values of the compared parameters (`params`),
 * the second by `overrides`' (["standard EKF", "OC-EKF"]). */
export function runLabels(params, overrides) {
  const first = overrides.map(({ group, key }) => valueLabel(group, key, params[group]?.[key])).join(', ');
  const second = overrides.map(({ group, key, value }) => valueLabel(group, key, value)).join(', ');
  return [first, first === second ? `${second} (again)` : second];
}
