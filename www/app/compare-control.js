// "Compare with…" (in the panel, under Parameters): a second run over the same tracks with one
// filter or RANSAC parameter changed, played with the first (compare.js; the bar above the views
// names both runs and stops the comparison). The parameters and their values are the schema's
// (params.js GROUPS, as the panel builds them): a choice or a switch is a menu, a number a box
// (with the field's null choice, "no gate", a checkbox). Reports the comparison asked for;
// interprets nothing.

import { GROUPS, formatValue, parseValue } from '../model/params.js';
import { CHOICE_LABELS } from '../model/compare.js';
import { $ } from '../views/dom.js';

/** The groups a comparison may change (compare.js's): the filter's and RANSAC's. */
const GROUPS_COMPARED = ['filter', 'ransac'];

/** The parameter shown first: the one the paper's argument is about. */
const FIRST = 'filter.initialization';

export class CompareControl {
  /** `onCompare(overrides)`: [{group, key, value}], the second run's parameter. */
  constructor({ onCompare }) {
    this.onCompare = onCompare;
    this.shown = null; // the comparison the form was last set from (formatCompare-like text)
  }

  wire() {
    const param = $('compare-param');
    for (const group of GROUPS.filter((g) => GROUPS_COMPARED.includes(g.group))) {
      const set = document.createElement('optgroup');
      set.label = group.title;
      for (const field of group.fields) set.append(new Option(field.label, `${group.group}.${field.key}`));
      param.append(set);
    }
    param.value = FIRST;
    param.addEventListener('change', () => this.showValue(this.params));
    $('compare-null').addEventListener('change', () => {
      $('compare-value').disabled = $('compare-null').checked;
    });
    $('compare-form').addEventListener('submit', (ev) => {
      ev.preventDefault();
      this.submit();
    });
  }

  /** The field of the parameter chosen: {group, field}. */
  chosen() {
    const [group, key] = $('compare-param').value.split('.');
    return { group, field: GROUPS.find((g) => g.group === group).fields.find((f) => f.key === key) };
  }

  /**
   * After every restart: the current parameters (`params`, each value's default in the form is
   * one that differs from it) and comparison (`compare`, its first parameter and value shown);
   * `comparable` false (the Camera source) disables the form. Left alone while the focus is in
   * it, so that a run restarting never changes what is being typed.
   */
  update(params, compare, comparable) {
    this.params = params;
    const form = $('compare-form');
    $('compare-start').disabled = !comparable;
    form.dataset.comparing = compare ? 'true' : 'false';
    if (form.contains(document.activeElement) && this.shown !== null) return;
    const key = compare ? compare.map((o) => `${o.group}.${o.key}:${formatValue(o.value)}`).join(';') : '';
    if (key === this.shown) return;
    this.shown = key;
    if (compare?.length) $('compare-param').value = `${compare[0].group}.${compare[0].key}`;
    this.showValue(params, compare?.[0]?.value);
  }

  /** The value editor of the parameter chosen: a menu (a choice, a switch) or a box, set to
   * `value`, else to a value other than the current one where there is one (the other choice,
   * the switch flipped), else the current value. */
  showValue(params, value) {
    const { group, field } = this.chosen();
    const current = params?.[group]?.[field.key];
    const box = $('compare-value-box');
    const nullRow = $('compare-null-row');
    let input;
    if (field.type === 'choice' || field.type === 'bool') {
      input = document.createElement('select');
      const options = field.type === 'bool' ? [['true', 'on'], ['false', 'off']] : field.choices.map((c) => [c, CHOICE_LABELS[c] ?? c.replaceAll('_', ' ')]);
      for (const [v, text] of options) input.append(new Option(text, v));
      const other = options.map(([v]) => v).find((v) => v !== formatValue(current));
      input.value = value !== undefined ? formatValue(value) : other ?? formatValue(current);
      nullRow.hidden = true;
    } else {
      input = document.createElement('input');
      input.type = 'text';
      input.inputMode = 'decimal';
      input.size = 10;
      const count = { vec3: 3, quat: 4 }[field.type];
      input.placeholder = count ? `${count} numbers, a,b,…` : field.type === 'int' ? 'an integer' : 'a number';
      const shown = value !== undefined ? value : current;
      input.value = shown === null || shown === undefined ? (field.suggest === undefined ? '' : formatValue(field.suggest)) : formatValue(shown);
      nullRow.hidden = !field.nullable;
      $('compare-null-label').textContent = field.nullable ?? '';
      $('compare-null').checked = Boolean(field.nullable) && shown === null;
      input.disabled = $('compare-null').checked;
    }
    input.id = 'compare-value';
    input.title = `${field.hint}${field.unit ? ` (${field.unit})` : ''}; now ${formatValue(current)}`;
    box.replaceChildren(input);
    $('compare-unit').textContent = field.unit ?? '';
    $('compare-error').hidden = true;
  }

  /** Compare: the value read as the panel reads it (params.js parseValue), or its error said. */
  submit() {
    const { group, field } = this.chosen();
    const text = field.nullable && $('compare-null').checked ? 'null' : $('compare-value').value;
    const parsed = parseValue(field, text);
    const error = $('compare-error');
    if (parsed.error) {
      error.textContent = `compare: ${group}.${parsed.error}`;
      error.hidden = false;
      return;
    }
    error.hidden = true;
    this.shown = `${group}.${field.key}:${formatValue(parsed.value)}`;
    this.onCompare([{ group, key: field.key, value: parsed.value }]);
  }
}
