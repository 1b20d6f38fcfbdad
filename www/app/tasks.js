// What the progress box shows: the task the page is busy with (reading or simulating an upload, a
// slow start, a report), with its Cancel, or else what `idle()` says (the filtering of a long
// upload), or nothing.

export class Tasks {
  /** `box`: the ProgressBox (progress.js); `idle()`: the box's content when no task runs (or null). */
  constructor(box, idle) {
    this.box = box;
    this.idle = idle;
    this.current = null; // the handle of the task shown
  }

  /**
   * Shows `task` ({phase, label, done, total, cancellable, cancel, memory}); returns its handle:
   * `update(changes)` redraws it with some fields changed and `end()` takes it down, both only
   * while it is the task shown (a later one has replaced it otherwise).
   */
  begin(task) {
    const handle = {
      task,
      update: (changes) => {
        if (this.current !== handle) return;
        handle.task = { ...task, ...changes };
        this.refresh();
      },
      end: () => {
        if (this.current !== handle) return;
        this.current = null;
        this.refresh();
      },
    };
    this.current = handle;
    this.refresh();
    return handle;
  }

  /** Takes down whatever task is shown. */
  clear() {
    this.current = null;
    this.refresh();
  }

  /** The Cancel button: cancels the task shown. */
  cancel() {
    this.current?.task.cancel?.();
  }

  refresh() {
    this.box.show(this.current ? this.current.task : this.idle());
  }
}
