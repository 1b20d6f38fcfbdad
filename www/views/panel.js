// The parameter panel: one input per parameter, with its unit and hint, built from the schema
// in params.js; the basic fields first, the others under "Advanced". Reports changes; never
// interprets them.

import { GROUPS, INIT_FIELD, formatValue, parseValue } from '../model/params.js';
// Short names of the schema's choices, where the word as written is too long for the column.
import { CHOICE_LABELS } from '../model/compare.js';

/** The names of a vector's components, by type (a quaternion is [w, x, y, z], as the schema's
 * unit says). */
const COMPONENTS = { vec3: ['x', 'y', 'z'], quat: ['w', 'x', 'y', 'z'] };

export class ParamPanel {
  /** `onChange(group, key, value)` for a valid edit, `onError(message)` for an invalid one
   * (group "initFromTruth" for the checkbox). */
  constructor(container, { onChange, onError }) {
    this.container = container;
    this.onChange = onChange;
    this.onError = onError;
  }

  /**
   * Rebuilds the form for `params`, marking values that differ from `defaults`: the basic fields
   * first (each group's `basic` ones, in its own fieldset), then the rest under "Advanced" (a
   * <details>, open when it was, or when one of its values differs from the defaults — a link
   * that changes an advanced field shows it).
   */
  render(params, defaults, { hasTruth }) {
    const wasOpen = this.container.querySelector('#advanced')?.open ?? false;
    this.container.replaceChildren();
    const init = this.checkboxRow(params.initFromTruth, hasTruth);
    this.container.append(init);
    const advanced = document.createElement('details');
    advanced.id = 'advanced';
    advanced.className = 'advanced';
    const summary = document.createElement('summary');
    advanced.append(summary);
    let count = 0;
    let changed = false;
    for (const { group, title, fields, switch: onOff } of GROUPS) {
      if (!params[group]) continue;
      for (const basic of [true, false]) {
        const some = fields.filter((f) => Boolean(f.basic) === basic);
        if (some.length === 0) continue;
        const set = document.createElement('fieldset');
        set.dataset.group = group;
        set.dataset.level = basic ? 'basic' : 'advanced';
        const legend = document.createElement('legend');
        legend.textContent = title;
        set.append(legend);
        for (const field of some) {
          const row = field.type === 'bool'
            ? this.boolRow(group, field, params[group][field.key], defaults[group][field.key], field.key === onOff)
            : field.type === 'choice'
              ? this.choiceRow(group, field, params[group][field.key], defaults[group][field.key])
              : this.fieldRow(group, field, params[group][field.key], defaults[group][field.key]);
          set.append(row);
          if (!basic && row.classList.contains('changed')) changed = true;
        }
        if (onOff) set.classList.toggle('off', !params[group][onOff]);
        if (basic) {
          this.container.append(set);
        } else {
          advanced.append(set);
          count += some.length;
        }
      }
    }
    summary.textContent = `Advanced: ${count} more parameter${count === 1 ? '' : 's'}`;
    advanced.dataset.count = String(count);
    advanced.open = wasOpen || changed;
    if (count > 0) this.container.append(advanced);
  }

  /** A parameter that is a checkbox; a group's on/off switch (`isSwitch`: RANSAC's `enabled`)
   * also dims the rest of its group, a plain one (the filter's `recovery`) does not. */
  boolRow(group, field, value, defaultValue, isSwitch) {
    const row = document.createElement('div');
    row.className = 'field checkbox';
    row.dataset.group = group;
    row.dataset.key = field.key;
    if (value !== defaultValue) row.classList.add('changed');
    row.title = `${field.hint} (default ${defaultValue ? 'on' : 'off'})`;
    const input = document.createElement('input');
    input.type = 'checkbox';
    input.id = `p-${group}-${field.key}`;
    input.checked = value;
    input.addEventListener('change', () => {
      // The group's switch dims its other fields, basic and advanced.
      if (isSwitch) for (const set of this.container.querySelectorAll(`fieldset[data-group="${group}"]`)) set.classList.toggle('off', !input.checked);
      this.onChange(group, field.key, input.checked);
    });
    const label = document.createElement('label');
    label.htmlFor = input.id;
    label.textContent = field.label;
    const hint = document.createElement('small');
    hint.className = 'hint';
    hint.textContent = field.hint;
    row.append(input, label, hint);
    return row;
  }

  /** A parameter that is one of a list of words (the filter's `linearization`): a select, its
   * options named short enough for the panel's column (the value is the word as written). */
  choiceRow(group, field, value, defaultValue) {
    const row = document.createElement('div');
    row.className = 'field';
    row.dataset.group = group;
    row.dataset.key = field.key;
    if (value !== defaultValue) row.classList.add('changed');
    row.title = `${field.hint} (default ${defaultValue})`;
    const select = document.createElement('select');
    select.id = `p-${group}-${field.key}`;
    for (const choice of field.choices) {
      const option = document.createElement('option');
      option.value = choice;
      option.textContent = CHOICE_LABELS[choice] ?? choice.replaceAll('_', ' ');
      select.append(option);
    }
    select.value = value;
    select.addEventListener('change', () => this.onChange(group, field.key, select.value));
    const label = document.createElement('label');
    label.htmlFor = select.id;
    label.textContent = field.label;
    const inputs = document.createElement('span');
    inputs.className = 'inputs';
    inputs.append(select);
    const hint = document.createElement('small');
    hint.className = 'hint';
    hint.textContent = field.hint;
    row.append(label, inputs, document.createElement('span'), hint);
    return row;
  }

  /** Marks the rows whose values differ from the defaults, leaving the inputs (and the focus)
   * as they are. */
  mark(params, defaults) {
    for (const row of this.container.querySelectorAll('.field[data-group]')) {
      const { group, key } = row.dataset;
      row.classList.toggle('changed', formatValue(params[group][key]) !== formatValue(defaults[group][key]));
    }
  }

  checkboxRow(checked, enabled) {
    const row = document.createElement('div');
    row.className = 'field checkbox';
    row.title = INIT_FIELD.hint;
    const input = document.createElement('input');
    input.type = 'checkbox';
    input.id = 'p-initFromTruth';
    input.checked = checked;
    input.disabled = !enabled;
    input.addEventListener('change', () => this.onChange('initFromTruth', null, input.checked));
    const label = document.createElement('label');
    label.htmlFor = input.id;
    label.textContent = INIT_FIELD.label + (enabled ? '' : ' (no truth)');
    const hint = document.createElement('small');
    hint.className = 'hint';
    hint.textContent = INIT_FIELD.hint;
    row.append(input, label, hint);
    return row;
  }

  fieldRow(group, field, value, defaultValue) {
    const id = `p-${group}-${field.key}`;
    const row = document.createElement('div');
    row.className = field.type === 'vec3' || field.type === 'quat' ? 'field vector' : 'field';
    row.dataset.group = group;
    row.dataset.key = field.key;
    if (formatValue(value) !== formatValue(defaultValue)) row.classList.add('changed');
    row.title = `${field.hint} (default ${formatValue(defaultValue)})`;
    const label = document.createElement('label');
    label.htmlFor = field.type === 'vec3' || field.type === 'quat' ? `${id}-0` : id;
    label.textContent = field.label;
    const inputs = document.createElement('span');
    inputs.className = 'inputs';
    const count = { vec3: 3, quat: 4 }[field.type] ?? 1;
    const boxes = [];
    for (let i = 0; i < count; i++) {
      const input = document.createElement('input');
      input.type = 'number';
      input.step = field.type === 'int' ? '1' : 'any';
      input.id = count === 1 ? id : `${id}-${i}`;
      // A vector's boxes share one label: each is named by it and its component.
      if (count > 1) input.setAttribute('aria-label', `${field.label}, ${COMPONENTS[field.type][i]}`);
      input.dataset.group = group;
      input.dataset.key = field.key;
      // A null value (or default) leaves the box disabled, showing what unticking would start from.
      const v = value === null ? defaultValue ?? field.suggest : count === 1 ? value : value[i];
      input.value = v === null || v === undefined ? '' : String(v);
      input.disabled = value === null;
      inputs.append(input);
      boxes.push(input);
    }
    let nullBox = null;
    if (field.nullable) {
      nullBox = document.createElement('input');
      nullBox.type = 'checkbox';
      nullBox.id = `${id}-null`;
      nullBox.checked = value === null;
      const nullLabel = document.createElement('label');
      nullLabel.htmlFor = nullBox.id;
      nullLabel.className = 'null-choice';
      nullLabel.append(nullBox, document.createTextNode(field.nullable));
      inputs.append(nullLabel);
    }
    const commit = () => {
      if (nullBox?.checked) {
        boxes.forEach((b) => (b.disabled = true));
        this.onChange(group, field.key, null);
        return;
      }
      boxes.forEach((b) => (b.disabled = false));
      const parsed = parseValue(field, boxes.map((b) => b.value).join(','));
      if (parsed.error) this.onError(`${group}.${parsed.error}`);
      else this.onChange(group, field.key, parsed.value);
    };
    boxes.forEach((b) => b.addEventListener('change', commit));
    nullBox?.addEventListener('change', commit);
    const unit = document.createElement('span');
    unit.className = 'unit';
    unit.textContent = field.unit;
    const hint = document.createElement('small');
    hint.className = 'hint';
    hint.textContent = field.hint;
    row.append(label, inputs, unit, hint);
    return row;
  }
}
