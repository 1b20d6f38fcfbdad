// A feature's life and the state now. A feature is chosen by a click (or tap) on its observation
// in the robot's-eye view or on its map point in the top or side view, by its number, or as the one "Inside a step" follows; it is ringed in
// the robot's-eye view and the top and side views, and its life (the Worker's `featureLife`)
// drawn under the plots, again when the run has moved on and is paused or done. "Show the state"
// asks the Worker for the state after the last frame (`stateNow`): its layout and the heat map of
// its correlations.

import { $ } from '../views/dom.js';
import { FeatureLifeView, layoutText, drawCorrelations } from '../views/feature-life.js';

/** A click this close (CSS px) to an observation picks its feature. */
const PICK_PX = 14;

export class Inspect {
  /** `view`: the LiveView; `run()`: the LiveRun; `params()`: the run's parameters;
   * `render()`: redraws; `playing()`: whether the run plays. */
  constructor({ view, run, params, render, playing }) {
    Object.assign(this, { view, run, params, render, playing });
    this.life = new FeatureLifeView($('feature-plots'), $('feature-summary'));
    this.feature = null;
    this.fetched = null; // `${runId}/${index}/${feature}` of the life drawn
    this.busy = false;
  }

  wire() {
    $('camera-view').addEventListener('click', (ev) => this.pick(ev));
    for (const [id, map] of [['top-view', this.view.topView], ['side-view', this.view.sideView]]) {
      $(id).addEventListener('click', (ev) => {
        const r = $(id).getBoundingClientRect();
        const feature = map.pick(ev.clientX - r.left, ev.clientY - r.top, PICK_PX);
        if (feature !== null) this.select(feature);
      });
    }
    $('feature-pick').addEventListener('change', () => {
      const v = Number($('feature-pick').value);
      if (Number.isInteger(v) && v >= 0) this.select(v);
    });
    $('stage-feature').addEventListener('change', () => this.select(Number($('stage-feature').value)));
    $('state-show').addEventListener('click', () => this.showState());
    this.life.clear('Click (or tap) an observation in the robot\'s-eye view, or give a feature\'s number, to follow it.');
  }

  /** The feature nearest a click on the robot's-eye view. */
  pick(ev) {
    const canvas = $('camera-view');
    const image = canvas.imageRect;
    const live = this.run();
    const e = this.view.at?.live === live ? this.view.at.estimate : live?.latest;
    if (!image || !e) return;
    const r = canvas.getBoundingClientRect();
    const [x, y] = [ev.clientX - r.left, ev.clientY - r.top];
    let best = null;
    for (const m of e.measurements) {
      const d = Math.hypot(image.x + m.observed[0] * image.scale - x, image.y + m.observed[1] * image.scale - y);
      if (d < PICK_PX && (!best || d < best.d)) best = { d, feature: m.feature };
    }
    if (best) this.select(best.feature);
  }

  select(feature) {
    if (!Number.isInteger(feature)) return;
    this.feature = feature;
    $('feature-pick').value = String(feature);
    this.view.highlight = feature;
    this.fetched = null;
    this.render();
    this.refresh(true);
  }

  /** Fetches and draws the followed feature's life when the run has moved on since (and is
   * paused or done, or `now`). */
  async refresh(now = false) {
    const live = this.run();
    if (this.feature === null || !live?.ready || this.busy) return;
    if (!now && this.playing() && !live.done) return;
    const key = `${live.id}/${live.index}/${this.feature}`;
    if (key === this.fetched) return;
    this.busy = true;
    try {
      const reply = await live.client.request('featureLife', { runId: live.id, feature: this.feature });
      if (reply.stale || live !== this.run()) return;
      this.fetched = key;
      const p = this.params();
      this.life.draw(reply.life, { threshold: p.filter.linearity_threshold, gate: p.filter.gate_chi2 });
    } catch {
      // the Worker went (a new run): nothing to show
    } finally {
      this.busy = false;
    }
  }

  /** The state after the last frame: its layout and its correlations' heat map. */
  async showState() {
    const live = this.run();
    if (!live?.ready) return;
    try {
      const reply = await live.client.request('stateNow', { runId: live.id });
      if (reply.stale) return;
      $('state-layout').textContent = `After frame ${reply.frame}: ${layoutText(reply.layout)} The heat map is |Pᵢⱼ| / √(Pᵢᵢ Pⱼⱼ): black where two entries are fully correlated, white where independent; the camera's block is outlined in orange, each feature's in blue.`;
      const canvas = $('state-heatmap');
      canvas.hidden = false;
      drawCorrelations(canvas, reply.layout, reply.correlations);
      canvas.dataset.frame = String(reply.frame);
    } catch (e) {
      $('state-layout').textContent = `The state could not be had: ${e.message}`;
    }
  }

  /** A new run: nothing drawn is of it. */
  reset() {
    this.fetched = null;
    $('state-heatmap').hidden = true;
    $('state-layout').textContent = '';
  }
}
