// The exercises (model/exercises.js) under the presets: a <details> with each exercise's task,
// its status (not started, trying, done ✓), Start (applies its starting query as a preset's link
// does), Hint, Show the answer (applies the answer's query, part after part, so that the learner
// sees the goal met), and a line saying what the page measured against the goal. The exercise
// started last is the one checked, once its run has played to its end; only runs begun after
// its Start count. Progress (done, parts reached, started, the active one) is kept in
// localStorage (STORAGE_KEY), read defensively: storage may be refused, and the page works
// without it. Text is only ever set as text.

import { EXERCISES, STORAGE_KEY, exerciseById, emptyProgress, parseProgress, progressText, judge } from '../model/exercises.js';
import { $ } from '../views/dom.js';

/** localStorage, or null where it is not to be had (a sandboxed frame, storage turned off). */
function storage() {
  try {
    return window.localStorage;
  } catch {
    return null;
  }
}

const setText = (el, text) => {
  if (el.textContent !== text) el.textContent = text;
};

export class Exercises {
  /** `onApply(query)`: the page applies a query string (as a preset's) and plays it. */
  constructor({ onApply }) {
    this.onApply = onApply;
    this.progress = emptyProgress();
    this.started = new Set(); // the exercises started at least once (kept with the progress)
    this.items = new Map(); // id → {li, status, measured, parts, answer, hint, ...}
    this.lastRunId = 0; // the latest run seen by update()
    this.ignoreUpTo = 0; // runs up to this id were begun before the active exercise's Start
    this.answering = false; // Show the answer: its next step is applied once a part is met
    this.counted = null; // {runId, says}: the run that met the part last reached, and what it measured
  }

  load() {
    let text = null;
    try {
      text = storage()?.getItem(STORAGE_KEY) ?? null;
    } catch {
      text = null;
    }
    this.progress = parseProgress(text);
    let started = [];
    try {
      started = JSON.parse(text)?.started ?? [];
    } catch {
      started = [];
    }
    this.started = new Set(Array.isArray(started) ? started.filter((id) => exerciseById(id)) : []);
    if (this.progress.active) this.started.add(this.progress.active);
  }

  save() {
    try {
      const p = JSON.parse(progressText(this.progress));
      p.started = [...this.started];
      storage()?.setItem(STORAGE_KEY, JSON.stringify(p));
    } catch {
      // storage full or refused: the progress lasts as long as the page
    }
  }

  wire() {
    this.load();
    const list = $('exercise-list');
    EXERCISES.forEach((exercise, i) => {
      const n = i + 1;
      const li = document.createElement('li');
      li.className = 'exercise';
      li.dataset.exercise = exercise.id;
      const head = document.createElement('h3');
      head.className = 'exercise-title';
      const title = document.createElement('span');
      title.textContent = `${n}. ${exercise.title}`;
      const status = document.createElement('span');
      status.className = 'exercise-status';
      head.append(title, ' ', status);
      const task = document.createElement('p');
      task.className = 'exercise-task';
      task.textContent = exercise.task;
      const parts = document.createElement(exercise.parts.length > 1 ? 'ol' : 'ul');
      parts.className = 'exercise-parts';
      const partItems = exercise.parts.map((part) => {
        const p = document.createElement('li');
        p.textContent = part.goal;
        parts.append(p);
        return p;
      });
      const buttons = document.createElement('div');
      buttons.className = 'exercise-buttons';
      const start = this.button('Start', `Start exercise ${n}: ${exercise.title}`, `applies its starting settings: ?${exercise.start}`);
      const hintButton = this.button('Hint', `Hint for exercise ${n}`);
      const answerButton = this.button('Show the answer', `Show the answer to exercise ${n}`, 'applies the answer\'s settings and plays them');
      buttons.append(start, hintButton, answerButton);
      const hint = document.createElement('p');
      hint.className = 'exercise-hint';
      hint.id = `exercise-hint-${exercise.id}`;
      hint.hidden = true;
      hint.textContent = `Hint: ${exercise.hint}`;
      hintButton.setAttribute('aria-controls', hint.id);
      hintButton.setAttribute('aria-expanded', 'false');
      const answer = document.createElement('p');
      answer.className = 'exercise-answer';
      answer.id = `exercise-answer-${exercise.id}`;
      answer.hidden = true;
      const links = exercise.answer.steps.map((query, k) => {
        const a = document.createElement('a');
        a.href = `?${query}`;
        a.textContent = exercise.answer.steps.length > 1 ? `${k + 1}. ?${query}` : `?${query}`;
        a.addEventListener('click', (ev) => {
          if (ev.button !== 0 || ev.ctrlKey || ev.metaKey || ev.shiftKey || ev.altKey) return;
          ev.preventDefault();
          this.begin(exercise, query, false);
        });
        return a;
      });
      answer.append('Answer: ');
      links.forEach((a, k) => answer.append(...(k ? [' then ', a] : [a])));
      answer.append(` — ${exercise.answer.why}`);
      answerButton.setAttribute('aria-controls', answer.id);
      const measured = document.createElement('p');
      measured.className = 'exercise-measured';
      measured.setAttribute('aria-live', 'polite');
      li.append(head, task, parts, buttons, hint, answer, measured);
      list.append(li);
      start.addEventListener('click', () => this.begin(exercise, exercise.start, false));
      hintButton.addEventListener('click', () => {
        hint.hidden = !hint.hidden;
        hintButton.setAttribute('aria-expanded', String(!hint.hidden));
      });
      answerButton.addEventListener('click', () => {
        answer.hidden = false;
        const reached = this.reached(exercise);
        const step = exercise.answer.steps[Math.min(reached, exercise.answer.steps.length - 1)];
        this.begin(exercise, step, reached < exercise.parts.length);
      });
      this.items.set(exercise.id, { li, status, measured, partItems, start });
    });
    this.refresh();
  }

  button(text, label, title = null) {
    const b = document.createElement('button');
    b.type = 'button';
    b.textContent = text;
    b.setAttribute('aria-label', label);
    if (title) b.title = title;
    return b;
  }

  reached(exercise) {
    return this.progress.reached[exercise.id] ?? 0;
  }

  /** Makes `exercise` the active one and applies `query`; `answering`: the answer's next step
   * follows each part met. */
  begin(exercise, query, answering) {
    this.progress.active = exercise.id;
    this.started.add(exercise.id);
    this.answering = answering;
    this.ignoreUpTo = this.lastRunId;
    this.counted = null;
    this.save();
    this.refresh();
    $('exercises').open = true;
    this.onApply(query);
  }

  /** The statuses, the parts reached and the count in the summary. */
  refresh() {
    for (const exercise of EXERCISES) {
      const item = this.items.get(exercise.id);
      const done = this.progress.done.includes(exercise.id);
      const reached = this.reached(exercise);
      const status = done ? 'done' : this.progress.active === exercise.id || this.started.has(exercise.id) ? 'trying' : 'not-started';
      item.li.dataset.status = status;
      item.li.dataset.reached = String(reached);
      if (this.progress.active === exercise.id) item.li.setAttribute('aria-current', 'true');
      else item.li.removeAttribute('aria-current');
      setText(item.status, { done: 'done ✓', trying: 'trying', 'not-started': 'not started' }[status]);
      item.partItems.forEach((p, k) => p.classList.toggle('reached', k < reached));
      if (this.progress.active !== exercise.id && !done) setText(item.measured, '');
    }
    setText($('exercises-count'), `${this.progress.done.length} of ${EXERCISES.length} done`);
  }

  /**
   * The live run as it stands (main.js, at every status update): {runId, source, params,
   * summary, health, done, frames, total}, or null (no run). The active exercise is judged on
   * it; a part met at the end of a run is reached (and saved), the exercise done once all are.
   */
  update(state) {
    if (state) this.lastRunId = state.runId;
    const exercise = exerciseById(this.progress.active);
    if (!exercise) return;
    const item = this.items.get(exercise.id);
    const parts = exercise.parts.length;
    const reachedBefore = this.reached(exercise);
    let text;
    if (this.counted && state?.runId === this.counted.runId) {
      text = this.counted.says;
    } else if (!state || state.runId <= this.ignoreUpTo) {
      text = 'starting the run…';
    } else {
      const j = judge(exercise, reachedBefore, state);
      const which = parts > 1 && j.part !== null ? `part ${j.part + 1} of ${parts}: ` : '';
      text = j.part === null ? `done ✓ (${j.says})` : `${which}${j.says}`;
      if (j.ready && j.met && j.part !== null) {
        const reached = j.part + 1;
        this.progress.reached[exercise.id] = reached;
        if (reached === parts && !this.progress.done.includes(exercise.id)) this.progress.done.push(exercise.id);
        text = `${which}${j.says}${reached === parts ? ' — done ✓' : ` — now part ${reached + 1}`}`;
        this.counted = { runId: state.runId, says: text };
        this.save();
        this.refresh();
        // Showing the answer: its next part's settings, once this run is drawn.
        if (this.answering && reached < parts) {
          const next = exercise.answer.steps[Math.min(reached, exercise.answer.steps.length - 1)];
          setTimeout(() => {
            if (this.progress.active === exercise.id && this.answering) this.begin(exercise, next, true);
          }, 0);
        } else if (reached === parts) this.answering = false;
      }
    }
    item.li.dataset.measured = this.counted && state?.runId === this.counted.runId ? 'met' : '';
    setText(item.measured, `Measured: ${text}`);
  }
}
