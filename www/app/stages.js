// "Inside a step": the next frame's step played stage by stage. "Next stage" (key .) pauses the
// run, waits for the frames already asked for to be drawn, and asks the run's Worker for the next
// frame traced (worker.js `step` with `trace`: the wasm Runner's stepTracksTraced, the same step
// as an untraced one); its reply is held (LiveRun `held`) while its stages are shown — each drawn
// in the robot's-eye view, the top and side views and the 3-D view (the camera and the map after
// it, the observations as they stand then, the innovations magnified), with its equation and this
// frame's numbers beside — and goes into the run when the last stage is passed (then the next
// frame's first stage is shown) or when the run goes on (Play, Step). "Previous stage" (key ,)
// goes back within the frame. The numbers are the trace's (model/stages.js only formats them).

import { stageView, stageText, predictedFeatures } from '../model/stages.js';
import { $ } from '../views/dom.js';

export class Stages {
  /** `view`: the LiveView; `run()`: the current LiveRun; `playback`; `render()`: redraws;
   * `onStatus()`: the play state changed. */
  constructor({ view, run, playback, render, onStatus }) {
    Object.assign(this, { view, run, playback, render, onStatus });
    this.trace = null; // {live, reply, k, feature}: the frame whose stages are shown
    this.busy = false;
  }

  wire() {
    $('stage-next').addEventListener('click', () => this.next());
    $('stage-prev').addEventListener('click', () => this.previous());
    $('stage-magnify').addEventListener('change', () => this.show());
    $('stage-feature').addEventListener('change', () => {
      if (!this.trace) return;
      this.trace.feature = Number($('stage-feature').value);
      this.show();
    });
    document.addEventListener('keydown', (ev) => {
      if (ev.ctrlKey || ev.metaKey || ev.altKey || typingIn(ev.target)) return;
      if (ev.key === '.') this.next();
      else if (ev.key === ',') this.previous();
      else return;
      ev.preventDefault();
    });
    this.playback.onRelease = () => this.released();
    this.update();
  }

  /** The stage after the one shown: the next frame's first stage when none is shown (or the last
   * one is). */
  async next() {
    const t = this.current();
    if (t && t.k < t.reply.trace.stages.length - 1) {
      t.k += 1;
      this.show();
      return;
    }
    await this.start();
  }

  previous() {
    const t = this.current();
    if (!t || t.k === 0) return;
    t.k -= 1;
    this.show();
  }

  /** The shown frame's trace, if it is of the current run and still held. */
  current() {
    const t = this.trace;
    return t && t.live === this.run() && t.live.held === t.reply ? t : null;
  }

  /** Pauses, lets what was asked for be drawn, and asks for the next frame traced. */
  async start() {
    const live = this.run();
    if (this.busy || !live?.ready || live.pushed) return;
    this.playback.release(live); // the frame shown so far goes in first
    this.playback.pause();
    this.onStatus();
    this.busy = true;
    this.update();
    try {
      // The frames asked for before the pause are drawn at the next animation frames.
      while (live === this.run() && live.pending) await new Promise((r) => requestAnimationFrame(r));
      if (live !== this.run() || live.done) return;
      const reply = await this.playback.request(live, { count: 1, trace: true });
      if (!reply?.trace || live !== this.run()) {
        if (reply) live.waiting.push({ reply }); // a step without stages (the run's end): drawn as a step
        return;
      }
      live.held = reply;
      const features = predictedFeatures(reply.trace);
      const gate = reply.trace.stages.find((s) => s.detail.stage === 'gate')?.detail;
      // The feature followed: the one followed before if it is still predicted, else the first that passed the gate.
      const kept = this.trace?.feature;
      const feature = features.includes(kept) ? kept : (gate?.passed[0] ?? features[0] ?? null);
      this.trace = { live, reply, k: 0, feature };
      this.fillFeatures(features, feature);
      this.show();
    } finally {
      this.busy = false;
      this.update();
    }
  }

  /** The held frame went into the run (Play, Step, or the next frame's stages): the views follow
   * the run again. */
  released() {
    if (this.view.at?.stage) this.view.at = null;
    this.trace = null;
    this.update();
  }

  fillFeatures(features, selected) {
    const select = $('stage-feature');
    select.replaceChildren(...features.map((f) => new Option(`feature ${f}`, String(f), false, f === selected)));
  }

  /** Draws the stage shown and says what it is. */
  show() {
    const t = this.current();
    if (!t) return this.update();
    const { reply, k, feature, live } = t;
    const trace = reply.trace;
    const magnify = Number($('stage-magnify').value) || 1;
    const estimate = stageView(trace, k, reply.latest, { magnify, feature });
    const text = stageText(trace, k, feature);
    const n = trace.stages.length;
    const title = `frame ${trace.frame}, stage ${k + 1} of ${n}: ${text.title}`;
    const zoom = magnify > 1 ? ` · innovations and ellipses ×${magnify}` : '';
    this.view.at = {
      live, frame: trace.frame, estimate, row: reply.rows[0], summary: live.summary, compare: null, stage: text.key,
      caption: [`Robot's-eye view — ${text.title}`, `frame ${trace.frame} · stage ${k + 1} of ${n}${zoom}`],
    };
    $('stage-title').textContent = title;
    $('stage-what').textContent = text.what;
    $('stage-equation').textContent = text.equation;
    const dl = $('stage-numbers');
    dl.replaceChildren(...text.numbers.flatMap(([label, value]) => {
      const dt = document.createElement('dt');
      dt.textContent = label;
      const dd = document.createElement('dd');
      dd.textContent = value;
      return [dt, dd];
    }));
    const box = $('stages');
    box.dataset.frame = String(trace.frame);
    box.dataset.stage = text.key;
    box.dataset.index = String(k);
    box.dataset.count = String(n);
    this.render();
    this.update();
  }

  /** The buttons' states. */
  update() {
    const live = this.run();
    const t = this.current();
    const camera = Boolean(live?.pushed);
    $('stage-next').disabled = this.busy || !live?.ready || camera || (live.done && !t);
    $('stage-prev').disabled = !t || t.k === 0;
    $('stage-detail').hidden = !t;
    $('stage-feature').disabled = !t;
    if (!t) {
      $('stages').dataset.stage = '';
      $('stage-title').textContent = camera
        ? 'The stages are for track files and simulated scenes (a camera\'s frames come once).'
        : '"Next stage" (or the . key) pauses and plays the next frame\'s step one stage at a time; , goes back.';
    }
  }
}

/** Whether a key went to a text field (its own keys, not the page's). */
function typingIn(target) {
  const tag = target?.tagName;
  return tag === 'INPUT' || tag === 'TEXTAREA' || tag === 'SELECT' || target?.isContentEditable;
}
