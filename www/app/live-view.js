// The live run on screen: the robot's-eye view, the top and side views, the plots over frames and
// the summary box. It draws what a LiveRun holds (rows, estimate and summary all from the wasm
// Runner, through the Worker); it computes no metric.

import { drawCameraView } from '../camera-view.js';
import { MapView, VIEW_PRESETS } from '../map-view.js';
import { Plots } from '../plots.js';
import { lastIndexAtMost } from '../live-run.js';
import { isScene } from '../inputs.js';
import { clearCanvas } from './dom.js';

/** The plots are redrawn at most this often while playing (ms); the views every frame. */
const PLOT_INTERVAL_MS = 100;

/** The summary before the first frame. */
const NO_FRAMES = {
  frames: 0, reprojectionRms: null, meanNisPerDof: null, nisInBand: null, meanNees: null, neesInBand: null, ateRaw: null,
  rejected: 0, rejectedByGate: 0, rejectedByRansac: 0, unpredictable: 0, featuresInState: 0, deleted: 0,
};

export class LiveView {
  /** `elements`: {camera, top, side (canvases), plots (the plots' container), viewSummary}. */
  constructor(elements) {
    this.elements = elements;
    this.plots = new Plots(elements.plots);
    this.topView = new MapView(elements.top, 'Top view', true);
    this.sideView = new MapView(elements.side, 'Side view', false);
    this.viewUp = 'auto'; // 'auto' or a key of VIEW_PRESETS
    this.plottedAt = 0; // when the plots were last redrawn
  }

  /** Sets which way is up ('auto' or a key of VIEW_PRESETS); false if there is no such preset. */
  setViewUp(value) {
    if (value !== 'auto' && !VIEW_PRESETS[value]) return false;
    this.viewUp = value;
    return true;
  }

  /** Sets the views' planes for a run of `source` with `params`. */
  applyPlanes(source, params) {
    const preset = VIEW_PRESETS[this.resolvedViewUp(source, params)];
    this.topView.setPlane(preset.top);
    this.sideView.setPlane(preset.side);
    this.elements.viewSummary.textContent = `showing ${preset.label}`;
  }

  /** "auto": when the filter starts from the truth its world is the truth's, and the file's
   * `trajectory.up` (a scene's) says which way is up; otherwise the filter's world is its first
   * camera's frame (x right, y down, z forward), where −y is up. */
  resolvedViewUp(source, params) {
    if (this.viewUp !== 'auto') return this.viewUp;
    const up = source.file.trajectory?.up ?? (isScene(source) ? [0, 0, 1] : null);
    if (params.initFromTruth && up) {
      const axis = up.map(Math.abs).indexOf(Math.max(...up.map(Math.abs)));
      if (axis === 2 && up[2] > 0) return 'z';
    }
    return '-y';
  }

  /** New, empty plots for `live` (also when their width may have changed). */
  resetPlots(live) {
    this.plots.reset(live.firstFrame, live.lastFrame, live.hasTruth);
  }

  /** Nothing to show (a run that could not start). */
  clear() {
    for (const canvas of [this.elements.camera, this.elements.top, this.elements.side]) clearCanvas(canvas);
    this.plots.reset(0, 1, false);
  }

  /** Whether the plots are due for a redraw at `now` while `live` plays. */
  plotsDue(now, live) {
    return live.done || now - this.plottedAt >= PLOT_INTERVAL_MS;
  }

  /** Draws `live` (ready): the views, and the plots and the summary if `plots`. */
  draw(live, { plots = true } = {}) {
    const e = live.latest;
    drawCameraView(this.elements.camera, live.input.camera, e, cameraCaption(live, e));
    const truthPose = e ? live.truthPoseAt(e.frame) : null;
    const data = {
      truthPath: live.truthPath.length ? live.truthPath : null,
      truthIndex: e ? lastIndexAtMost(live.truthPathFrames, e.frame) : -1,
      estimatePath: live.series.path,
      truthPoints: live.truthPoints,
      map: e?.map ?? [],
      retired: live.deleted,
      camera: live.input.camera,
      estimatePose: e ? { position: e.position, rotation: e.rotation } : null,
      truthPose: truthPose ? { position: truthPose.position, rotation: truthPose.rotation } : null,
    };
    this.topView.draw(data);
    this.sideView.draw(data);
    if (plots) {
      this.plots.update(live.series);
      this.plots.setSummary(summaryRows(live.summary ?? NO_FRAMES, live.total, live.hasTruth));
      this.plottedAt = performance.now();
    }
  }

  /** The canvases of the views, for the PNG: the camera view, then the top and side views. */
  canvases() {
    return { left: this.elements.camera, right: [this.elements.top, this.elements.side] };
  }
}

/** The summary box's rows: the Runner's summary `m` as text. */
function summaryRows(m, total, withTruth) {
  const f = (v, digits) => (v === null ? '—' : v.toFixed(digits));
  const pct = (v) => (v === null ? '—' : `${Math.round(100 * v)} %`);
  const rows = [
    ['frames', `${m.frames} of ${total}`],
    ['reprojection RMS', `${f(m.reprojectionRms, 3)} px`],
    ['mean NIS / dof (1 if consistent)', f(m.meanNisPerDof, 3)],
    ['NIS / dof inside its 95 % band', pct(m.nisInBand)],
  ];
  if (withTruth) {
    rows.push(['position error RMS (raw)', `${f(m.ateRaw, 4)} m`]);
    rows.push(['mean NEES (3 if consistent)', f(m.meanNees, 2)]);
    rows.push(['NEES inside its 95 % band', pct(m.neesInBand)]);
  }
  rows.push(['rejected observations', String(m.rejected)]);
  rows.push(['… by the gate / RANSAC / unpredictable', `${m.rejectedByGate} / ${m.rejectedByRansac} / ${m.unpredictable}`]);
  rows.push(['features in the state / deleted', `${m.featuresInState} / ${m.deleted}`]);
  return rows;
}

/** The camera view's caption: the frame's row (NIS/dof, RMS) and counts. */
function cameraCaption(live, e) {
  if (!e) return ["Robot's-eye view", `${live.input.tracksName} · frame —`];
  const row = live.lastRow;
  const nis = row?.nisPerDof != null ? row.nisPerDof.toFixed(2) : '—';
  const rms = e.reprojectionRms !== null ? e.reprojectionRms.toFixed(2) : '—';
  const rejected = e.rejectedByRansac > 0 ? `${e.rejected} (gate ${e.rejectedByGate}, RANSAC ${e.rejectedByRansac})` : String(e.rejected);
  return ["Robot's-eye view", `frame ${e.frame} · measured ${e.measured}, rejected ${rejected}, new ${e.initialised} · NIS/dof ${nis} · RMS ${rms} px`];
}
