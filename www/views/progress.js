// The progress box under the controls: what the page is busy with (reading an upload, simulating,
// computing a report, filtering a long upload), how far it is, and its Cancel button.

const MB = 1 << 20;

export class ProgressBox {
  /** `root` holds #progress-label, #progress-bar and #cancel; `onCancel()` on a click. */
  constructor(root, onCancel) {
    this.root = root;
    this.label = root.querySelector('#progress-label');
    this.bar = root.querySelector('#progress-bar');
    this.cancel = root.querySelector('#cancel');
    this.cancel.addEventListener('click', onCancel);
    this.shown = null; // what is shown, to touch the DOM only on a change
  }

  /**
   * Shows `task`: {phase, label, done, total (null: not known), cancellable, memory (bytes)}, or
   * hides the box for null. The data attributes (phase, done, total, memory) are for tests.
   */
  show(task) {
    const key = task ? [task.phase, task.label, task.done, task.total, task.cancellable, task.memory].join('|') : '';
    if (key === this.shown) return;
    this.shown = key;
    if (!task) {
      this.root.hidden = true;
      this.root.dataset.phase = '';
      return;
    }
    this.root.hidden = false;
    const d = this.root.dataset;
    d.phase = task.phase;
    d.done = String(task.done ?? 0);
    d.total = String(task.total ?? 0);
    d.memory = String(task.memory ?? 0);
    this.label.textContent = task.label;
    if (task.total) {
      this.bar.max = task.total;
      this.bar.value = task.done ?? 0;
    } else {
      this.bar.removeAttribute('value'); // indeterminate
    }
    this.cancel.hidden = !task.cancellable;
  }
}

/** "34.0 of 102.4 MB". */
export function megabytes(done, total) {
  return `${(done / MB).toFixed(1)} of ${(total / MB).toFixed(1)} MB`;
}

/** "223 MB". */
export function memoryText(bytes) {
  return `${Math.round(bytes / MB)} MB`;
}
