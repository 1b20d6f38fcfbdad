// The Experiments panel's figures (index.html #exp-figure, #exp-frames): the metric against the
// swept parameters (experiment-plots.js SweepFigure) and the per-frame band of one point
// (FrameFigure), redrawn as runs come in — at most every DRAW_INTERVAL_MS, the per-frame one at
// most every FRAMES_INTERVAL_MS while runs go on (it re-reads every per-frame CSV) — and rebuilt
// when stale (made while hidden, resized, another metric).

import { FRAME_COLUMNS } from '../model/experiment.js';
import { SweepFigure, FrameFigure } from './experiment-plots.js';
import { $ } from './dom.js';

const DRAW_INTERVAL_MS = 150;
const FRAMES_INTERVAL_MS = 1000;

export class ExperimentView {
  /** `wasm`: the page's module (the per-frame bands); `state()`: what to draw, `{meta, error,
   * results, metric, running, frameColumn, framePoint, pointLabels}` (the panel's, read at each
   * draw). */
  constructor(wasm, state) {
    this.state = state;
    this.visible = false;
    this.stale = true; // the figures must be rebuilt
    this.drawTimer = null;
    this.framesDrawnAt = 0;
    this.figure = new SweepFigure($('exp-figure-area'), $('exp-table'), $('exp-figure'));
    this.frames = new FrameFigure($('exp-frames-area'), $('exp-frames'), wasm, $('exp-frames-anees'));
  }

  /** The figures are to be rebuilt at the next draw. */
  invalidate() {
    this.stale = true;
  }

  /** Redraws the figure (rebuilt when stale) now, or soon (at most every DRAW_INTERVAL_MS). */
  draw(now = false) {
    if (!now) {
      this.drawTimer ??= setTimeout(() => {
        this.drawTimer = null;
        this.draw(true);
      }, DRAW_INTERVAL_MS);
      return;
    }
    if (!this.visible) return;
    const { meta, error, results, metric, running } = this.state();
    const title = $('exp-figure-title');
    const note = $('exp-figure-note');
    if (!meta) {
      this.figure.destroy();
      this.frames.destroy();
      $('exp-figure').dataset.kind = 'none';
      $('exp-figure').dataset.points = '0';
      $('exp-figure').dataset.runs = '0';
      const p = document.createElement('p');
      p.className = 'no-truth';
      p.textContent = error ? 'this experiment cannot run here (see the message on the left)' : 'choose an experiment';
      $('exp-figure-area').replaceChildren(p);
      $('exp-table').replaceChildren();
      title.textContent = 'Against the swept parameter';
      note.textContent = '';
      this.stale = true;
      return;
    }
    const wasStale = this.stale;
    if (this.stale) {
      this.figure.reset(meta, metric);
      this.stale = false;
    }
    this.figure.update(results);
    const n = meta.parameters.length;
    title.textContent = n === 0 ? `${meta.name}: ${meta.seeds === 1 ? 'its run' : `over its ${meta.seeds} seeds`}`
      : n === 1 ? `${metric.short} against ${meta.parameters[0]}`
        : n === 2 ? `${metric.short} over ${meta.parameters[0]} and ${meta.parameters[1]}` : `${metric.short} at each point`;
    note.textContent = n === 1
      ? `Each dot is a run; the line is the mean over the seeds finished so far (${results.done} of ${meta.runCount} runs), the band their 5–95 % range.`
      : n === 0 ? '' : `The mean over the seeds finished so far (${results.done} of ${meta.runCount} runs).`;
    if (wasStale || !running || performance.now() - this.framesDrawnAt >= FRAMES_INTERVAL_MS) this.drawFrames();
  }

  /** Redraws the per-frame band of the chosen point and column. */
  drawFrames() {
    const { results, frameColumn, framePoint, pointLabels } = this.state();
    if (!this.visible || !results) return;
    this.framesDrawnAt = performance.now();
    const column = FRAME_COLUMNS.find((c) => c.key === frameColumn) ?? FRAME_COLUMNS[0];
    $('exp-frame-point').value = String(framePoint);
    try {
      this.frames.draw(results, column, framePoint, pointLabels);
    } catch (e) {
      const p = document.createElement('p');
      p.className = 'error';
      p.textContent = `the per-frame band: ${e.message}`;
      $('exp-frames-area').replaceChildren(p);
    }
  }
}
