// The status line under the controls (state, frame, frames done, features in the state; its data
// attributes are what the tests read) and the Play button's text.

import { setLiveText, setText, showRunError } from '../views/dom.js';

export class StatusLine {
  /** `el`: the #status element; `play`: the Play/Pause button. */
  constructor(el, play) {
    this.el = el;
    this.play = play;
  }

  /** Shows the state of `live` (the current LiveRun or null), run number `runId`. */
  update(live, runId, playing) {
    const el = this.el;
    if (!live || live.failure) {
      setText(el, 'no run');
      el.dataset.state = 'error';
      el.dataset.frames = '0';
      el.dataset.run = String(runId);
      return;
    }
    let state;
    if (!live.ready) state = 'starting';
    else if (live.error) state = 'error';
    else if (live.done) state = 'done';
    else if (playing) state = 'playing';
    else state = live.pending ? 'pausing' : 'paused'; // pausing: a step asked for or stepped is not drawn yet
    const frame = live.latest ? live.latest.frame : '—';
    const total = !live.ready ? '…' : live.total;
    // Paused before the first frame (a change or Reset while paused): say how to go on.
    const hint = state === 'paused' && live.index === 0 ? ' — press Play to run' : '';
    const counted = Number.isFinite(total) || total === '…' ? `${live.index} of ${total} frames` : `${live.index} frames so far`;
    // While playing, the text at most every LIVE_TEXT_MS (the data attributes every frame).
    setLiveText(el, `${state}${hint} · frame ${frame} · ${counted} · ${live.latest?.featuresInState ?? 0} features in the state`, state === 'playing');
    if (el.title !== el.textContent) el.title = el.textContent; // the whole text, if the row cuts it
    el.dataset.state = state;
    el.dataset.frames = String(live.index);
    el.dataset.total = Number.isFinite(live.total) ? String(live.total) : '';
    el.dataset.run = String(runId);
    el.dataset.ransac = String(live.latest?.rejectedByRansac ?? 0); // of the frame shown
    setText(this.play, playing ? 'Pause' : 'Play');
    if (live.error) {
      const n = live.index;
      showRunError(`The filter stopped: ${live.error}. The ${n} frame${n === 1 ? '' : 's'} before it ${n === 1 ? 'is' : 'are'} shown and can be downloaded (estimate, map, report).`);
    }
  }
}
