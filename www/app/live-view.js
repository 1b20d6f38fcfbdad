// The live run on screen: the robot's-eye view, the top and side views, the plots over frames,
// the summary box and the run's health (its warnings above the plots, the frames they name
// shaded on the plots, the frames with recoveries ticked). It draws what a LiveRun holds (rows,
// estimate, summary and health all from the wasm Runner, through the Worker); it computes no
// metric and judges nothing. Comparing two runs (compare.js), the second one's path and camera
// are drawn beside the first's in the views, its lines beside the first's on the plots, and the
// numbers of both side by side in a table.

import { drawCameraView } from '../views/camera-view.js';
import { MapView, VIEW_PRESETS } from '../views/map-view.js';
import { Plots, MARK_FILL } from '../views/plots.js';
import { lastIndexAtMost } from '../model/live-run.js';
import { isScene } from '../model/inputs.js';
import { clearCanvas } from '../views/dom.js';
import { View3D } from '../views/view3d.js';
import { RUN_COLOURS } from '../model/compare.js';
import { COLORS } from '../views/map-view.js';

/** The plots are redrawn at most this often while playing (ms); the views every frame. */
const PLOT_INTERVAL_MS = 100;

/** The kinds of warning shaded on the plots, which name their frames: blind stretches, a window
 * where the filter lost itself or was far overconfident (the windowed innovation tests), a failure. */
const SHADED_KINDS = new Set(['blind', 'lost', 'overconfident', 'failed']);

/** A run whose NEES is inside its 95 % band on fewer than this share of frames is called out of
 * it (a consistent filter's is inside on about 95 %), as is one whose mean NEES is outside the
 * band itself. */
const NEES_IN_BAND_LOW = 0.5;
/** …and only once the run has this many frames: a mean over the first few says little (the
 * room's mean NEES leaves its band in frames 1–11, on its way to 1.87). */
const NEES_MIN_FRAMES = 30;

/** The summary before the first frame. */
const NO_FRAMES = {
  frames: 0, reprojectionRms: null, meanNisPerDof: null, nisInBand: null, meanNees: null, neesInBand: null, ateRaw: null,
  ateSim3: null, sim3Scale: null, trajectoryLength: null, ateSim3OfPath: null,
  rejected: 0, rejectedByGate: 0, rejectedByRansac: 0, unpredictable: 0, featuresInState: 0, deleted: 0,
};

export class LiveView {
  /** `elements`: {camera, top, side, view3d (canvases), view3dLegend (the 3-D view's legend),
   * plots (the plots' container), viewSummary, health (the warnings' box above the plots)}. */
  constructor(elements) {
    this.elements = elements;
    this.view3d = new View3D(elements.view3d);
    // The timeline's frame: {live, frame, estimate, row} (the Worker's kept frame), or null: the
    // latest frame stepped.
    this.at = null;
    this.background = null; // {frame, bitmap}: the camera frame under the tracks (the Camera source)
    this.plots = new Plots(elements.plots);
    this.topView = new MapView(elements.top, 'Top view', true);
    this.sideView = new MapView(elements.side, 'Side view', false);
    this.viewUp = 'auto'; // 'auto' or a key of VIEW_PRESETS
    this.plottedAt = 0; // when the plots were last redrawn
    this.healthShown = null; // the key of the warnings shown
    this.highlight = null; // the id of the feature followed (app/inspect.js), ringed in the views
  }

  /** Sets which way is up ('auto' or a key of VIEW_PRESETS); false if there is no such preset. */
  setViewUp(value) {
    if (value !== 'auto' && !VIEW_PRESETS[value]) return false;
    this.viewUp = value;
    return true;
  }

  /** Sets the views' planes for a run of `source` with `params`. */
  applyPlanes(source, params) {
    const key = this.resolvedViewUp(source, params);
    const preset = VIEW_PRESETS[key];
    this.topView.setPlane(preset.top);
    this.sideView.setPlane(preset.side);
    this.view3d.setUp(key === 'z' ? [0, 0, 1] : [0, -1, 0]);
    this.elements.viewSummary.textContent = `showing ${preset.label}`;
  }

  /** "auto": when the filter starts from the truth (or at its first pose: a dataset folder) its
   * world is the truth's, and the file's `trajectory.up` (a scene's, or a bundled track set's or
   * a dataset's `up`) says which way is up; otherwise the filter's world is its first camera's
   * frame (x right, y down, z forward), where −y is up. */
  resolvedViewUp(source, params) {
    if (this.viewUp !== 'auto') return this.viewUp;
    const up = source.file.trajectory?.up ?? source.up ?? (isScene(source) ? [0, 0, 1] : null);
    if ((params.initFromTruth || source.startsAtTruth) && up) {
      const axis = up.map(Math.abs).indexOf(Math.max(...up.map(Math.abs)));
      if (axis === 2 && up[2] > 0) return 'z';
    }
    return '-y';
  }

  /** New, empty plots for `live` (also when their width may have changed), and the 3-D view's
   * legend for its run or runs. */
  resetPlots(live) {
    const labels = live.compare?.ready ? live.labels : null;
    this.plots.reset(live.firstFrame, live.lastFrame, live.hasTruth, labels);
    this.setLegend3d(labels, live.hasTruth);
  }

  /** The 3-D view's legend: the true path, the estimate (or the two runs' by their labels). */
  setLegend3d(labels, hasTruth) {
    const box = this.elements.view3dLegend;
    if (!box) return;
    const items = [];
    if (hasTruth) items.push(['true path', COLORS.truthPath]);
    if (labels) labels.forEach((label, i) => items.push([`${label}${i === 0 ? ' (its map)' : ''}`, RUN_COLOURS[i]]));
    else items.push(['estimate', COLORS.estimatePath]);
    box.replaceChildren(...items.map(([label, colour]) => {
      const item = document.createElement('span');
      item.className = 'legend-item';
      const swatch = document.createElement('span');
      swatch.className = 'swatch line';
      swatch.style.background = colour;
      item.append(swatch, document.createTextNode(label));
      return item;
    }));
    box.dataset.labels = items.map(([label]) => label).join('|');
  }

  /** A new run: the 3-D view fits it afresh, the timeline follows its latest frame. */
  resetRun() {
    this.setBackground(0, null);
    this.view3d.reset();
    this.at = null;
  }

  /** Nothing to show (a run that could not start). */
  clear() {
    for (const canvas of [this.elements.camera, this.elements.top, this.elements.side]) clearCanvas(canvas);
    this.at = null;
    this.plots.setMarks({ bands: [], ticks: [] });
    this.plots.reset(0, 1, false);
    this.showHealth(null);
  }

  /** The camera image of `frame` (an ImageBitmap, or null: none), drawn under its tracks in the
   * robot's-eye view; the one before is closed. */
  setBackground(frame, bitmap) {
    if (this.background?.bitmap && this.background.bitmap !== bitmap) this.background.bitmap.close();
    this.background = bitmap ? { frame, bitmap } : null;
  }

  /** Whether the plots are due for a redraw at `now` while `live` plays. */
  plotsDue(now, live) {
    return live.done || now - this.plottedAt >= PLOT_INTERVAL_MS;
  }

  /** Draws `live` (ready): the views, and the plots and the summary if `plots`. */
  draw(live, { plots = true } = {}) {
    const at = this.at?.live === live ? this.at : null; // the timeline's frame, or the latest
    const e = at ? at.estimate : live.latest;
    const row = at ? at.row : live.lastRow;
    const caption = at?.caption ?? cameraCaption(live, e, row, Boolean(at)); // a step's stage says its own
    const image = e && this.background?.frame === e.frame ? this.background.bitmap : null;
    drawCameraView(this.elements.camera, live.input.camera, e, caption, image, this.highlight);
    this.elements.camera.dataset.image = image ? String(e.frame) : '';
    // What the caption says, for the tests and for assistive technology.
    if (this.elements.camera.dataset.caption !== caption[1]) this.elements.camera.dataset.caption = caption[1];
    const truthPose = e ? live.truthPoseAt(e.frame) : null;
    const upTo = (run) => (at ? run.series.path.slice(0, lastIndexAtMost(run.series.frame, at.frame) + 1) : run.series.path);
    const path = upTo(live);
    // The second run, at the same frame (the timeline's, or its latest).
    const c = live.compare?.ready ? live.compare : null;
    const ce = c ? (at ? at.compare?.estimate : c.latest) : null;
    const data = {
      truthPath: live.truthPath.length ? live.truthPath : null,
      truthIndex: e ? lastIndexAtMost(live.truthPathFrames, e.frame) : -1,
      estimatePath: path,
      truthPoints: live.truthPoints,
      map: e?.map ?? [],
      retired: at ? live.deleted.filter((d) => d.frame <= at.frame) : live.deleted,
      camera: live.input.camera,
      estimatePose: e ? { position: e.position, rotation: e.rotation } : null,
      rays: e?.rays ?? [], // a step's map stage: the new features' rays
      highlight: this.highlight, // the feature followed (app/inspect.js), ringed
      truthPose: truthPose ? { position: truthPose.position, rotation: truthPose.rotation } : null,
      compare: c ? { path: upTo(c), pose: ce ? { position: ce.position, rotation: ce.rotation } : null, labels: live.labels } : null,
    };
    this.topView.draw(data);
    this.sideView.draw(data);
    // The 3-D view as often as the plots while playing (WebGL without a GPU is drawn in software).
    if (plots || at) this.view3d.draw(data);
    if (plots || at) {
      const warnings = live.health?.warnings ?? [];
      this.plots.setMarks({
        bands: warnings.filter((w) => SHADED_KINDS.has(w.kind)).map((w) => ({ first: w.frames[0], last: w.frames[1], kind: w.kind })),
        ticks: live.recoveries,
        cursor: at ? at.frame : null,
      });
      this.plots.update(live.series, c?.series ?? null);
      // At a timeline's frame: the summary after it; the health (computed over the whole run so
      // far) is the latest one's, and said so.
      const summary = at ? at.summary : live.summary;
      const verdict = live.hasTruth ? truthVerdict(summary, neesBand(live)) : null;
      this.plots.setSummary(summaryRows(summary ?? NO_FRAMES, live.total, live.hasTruth, live.health, at?.frame ?? null, verdict, Boolean(at?.stage)), live.health?.trusted === false);
      if (c) {
        const both = [
          { summary: at ? at.summary : live.summary, health: live.health, scale: live.scale },
          { summary: at ? at.compare?.summary : c.summary, health: c.health, scale: c.scale },
        ];
        this.plots.setCompare(compareRows(both, live.hasTruth));
      }
      const runs = [{ live, label: c ? live.labels[0] : null }];
      if (c) runs.push({ live: c, label: live.labels[1] });
      this.showHealth(live.health, live.summary, live.hasTruth ? runs.map(({ live: run, label }) => truthVerdict(run.summary, neesBand(run), label, run.health?.trusted !== false)).filter(Boolean) : [], c ? live.labels[0] : null);
      this.plottedAt = performance.now();
    }
  }

  /** The health's warnings above the plots (hidden when there is none and the truth has nothing
   * to add): each message, its kind and frames in data attributes, a swatch of its shading for
   * the shaded kinds; the run-wide mean NIS/dof's warning says which frames it is over, beside the
   * summary's (`summary`: the latest, as the health). Then, for each run whose NEES is out of its
   * band (`verdicts`, truthVerdict's), what the truth says that the health cannot, with a link to
   * the help's section on why. The box's data-trusted, data-warnings and data-truth say what it
   * shows. */
  showHealth(health, summary = null, verdicts = [], firstLabel = null) {
    const box = this.elements.health;
    const warnings = health?.warnings ?? [];
    // The numbers that change as a run plays are set in place (a link is not replaced under the
    // pointer); the box is made again only when what it says changes.
    const which = warnings.some((w) => w.kind === 'inconsistent') ? inconsistentText(summary) : null;
    const texts = verdicts.map(verdictText);
    const key = health || verdicts.length ? JSON.stringify([health?.trusted, warnings, verdicts.map((v) => [v.kind, v.label, v.trusted]), firstLabel]) : '';
    if (key === this.healthShown) {
      const spans = box.querySelectorAll('.health-which, .health-truth-text');
      [...(which === null ? [] : [which]), ...texts].forEach((text, i) => {
        if (spans[i] && spans[i].textContent !== text) spans[i].textContent = text;
      });
      return;
    }
    this.healthShown = key;
    box.dataset.trusted = health ? String(health.trusted) : '';
    box.dataset.warnings = String(warnings.length);
    box.dataset.truth = verdicts.map((v) => v.kind).join(' ');
    box.hidden = warnings.length === 0 && verdicts.length === 0;
    const title = document.createElement('p');
    title.className = 'health-title';
    // Comparing, the warnings are the first run's: the title says whose.
    const of = firstLabel ? ` of the first run (${firstLabel})` : '';
    if (!warnings.length && health?.trusted !== false) title.textContent = `The health${of} says "trusted": its tests need no truth. The truth says more:`;
    else {
      title.textContent = health?.trusted
        ? 'Notes on this run (it is still trusted):'
        : `This run is NOT TRUSTED${warnings.some((w) => SHADED_KINDS.has(w.kind)) ? ' — the frames named are shaded on the plots' : ''}:`;
    }
    const list = document.createElement('ul');
    for (const w of warnings) {
      const li = document.createElement('li');
      li.dataset.kind = w.kind;
      li.dataset.frames = `${w.frames[0]}-${w.frames[1]}`;
      if (SHADED_KINDS.has(w.kind)) {
        const swatch = document.createElement('span');
        swatch.className = 'swatch';
        swatch.style.background = MARK_FILL[w.kind];
        li.append(swatch);
      }
      const message = document.createElement('span');
      message.className = 'health-message';
      message.textContent = w.message;
      li.append(message);
      // The frames it names, as links: the timeline goes there (main.js listens for goto-frame).
      if (Number.isInteger(w.frames?.[0])) {
        li.append(' ');
        for (const [i, frame] of [...new Set(w.frames)].entries()) {
          const a = document.createElement('button');
          a.type = 'button';
          a.className = 'frame-link';
          a.dataset.frame = String(frame);
          a.textContent = `${i === 0 ? 'go to frame' : 'or'} ${frame}`;
          a.addEventListener('click', () => box.dispatchEvent(new CustomEvent('goto-frame', { detail: frame, bubbles: true })));
          li.append(a, ' ');
        }
      }
      if (w.kind === 'inconsistent') {
        const span = document.createElement('span');
        span.className = 'health-which';
        span.textContent = which;
        li.append(span);
      }
      list.append(li);
    }
    const parts = [title, list];
    verdicts.forEach((v, i) => {
      const p = document.createElement('p');
      p.className = 'health-truth';
      p.dataset.nees = v.kind;
      if (v.label) p.dataset.run = v.label;
      const strong = document.createElement('strong');
      strong.textContent = `${v.label ? `${v.label}: a` : 'A'}gainst the truth, the filter is ${v.kind === 'over' ? 'over-confident' : 'more cautious than it needs to be'}`;
      const text = document.createElement('span');
      text.className = 'health-truth-text';
      text.textContent = texts[i];
      const why = document.createElement('a');
      why.href = '#help-nees';
      why.dataset.help = 'help-nees';
      why.textContent = 'Why the NEES can leave its band';
      p.append(strong, text, why);
      parts.push(p);
    });
    box.replaceChildren(...parts);
  }

  /** The canvases of the views, for the PNG: the camera view, then the top and side views, the
   * 3-D view below them; and the plots drawn ([{title, canvas, legend}]). */
  canvases() {
    this.view3d.flush(); // drawn now if it was skipped out of sight
    return { left: this.elements.camera, right: [this.elements.top, this.elements.side], below: [this.elements.view3d], plots: this.plots.figures() };
  }
}

/** The summary box's rows: the Runner's summary `m` and `health` (or null: not sent yet) as
 * text; `atFrame`: the timeline's frame the summary is of (null: the latest); `verdict`:
 * truthVerdict's for `m`, said under the health when the NEES is out of its band. */
function summaryRows(m, total, withTruth, health, atFrame = null, verdict = null, stage = false) {
  const f = (v, digits) => (v === null ? '—' : v.toFixed(digits));
  const pct = (v) => (v === null ? '—' : `${Math.round(100 * v)} %`);
  const rows = [
    ['health', health ? (health.trusted ? 'trusted' : 'NOT TRUSTED') : '—', health ? (health.trusted ? 'health-line trusted' : 'health-line untrusted') : 'health-line'],
  ];
  if (verdict) rows.push(['… against the truth (NEES)', `${verdict.kind === 'over' ? 'over-confident' : 'too cautious'} — ${verdict.short} (above the plots)`, 'nees-verdict']);
  rows.push(
    ['frames', `${m.frames}${Number.isFinite(total) ? ` of ${total}` : ''}${atFrame === null ? '' : stage ? `, before frame ${atFrame} (inside its step)` : `, up to frame ${atFrame} (timeline; health: the latest frame's)`}`, 'summary-frames'],
    ['reprojection RMS', `${f(m.reprojectionRms, 3)} px`],
    ['mean NIS / dof over all frames (1 if consistent)', f(m.meanNisPerDof, 3)],
    ['NIS / dof inside its 95 % band', pct(m.nisInBand)],
  );
  if (withTruth) {
    rows.push(['position error RMS (raw)', `${f(m.ateRaw, 4)} m`, 'ate-raw']);
    const share = m.ateSim3OfPath === null ? '—' : `${(100 * m.ateSim3OfPath).toFixed(2)} %`;
    rows.push(['… after the best Sim(3) alignment (the shape)', `${f(m.ateSim3, 4)} m · ${share} of the ${f(m.trajectoryLength, 2)} m path`, 'ate-sim3']);
    rows.push(['… the alignment\'s scale (truth m per estimate unit)', f(m.sim3Scale, 3), 'sim3-scale']);
    rows.push(['mean NEES (3 if consistent)', f(m.meanNees, 2), 'nees']);
    rows.push(['', 'a single camera cannot observe the scale: the default filter (observability-constrained) says so in its covariance, so the scale\'s drift alone does not take its NEES out of the band (a wrong camera or motion model still can); with linearization "standard" it climbs as the scale drifts, even when the shape (the aligned error) is right', 'nees-note']);
    rows.push(['NEES inside its 95 % band', pct(m.neesInBand)]);
  }
  rows.push(['rejected observations', String(m.rejected)]);
  rows.push(['… by the gate / RANSAC / unpredictable', `${m.rejectedByGate} / ${m.rejectedByRansac} / ${m.unpredictable}`]);
  rows.push(['features in the state / deleted', `${m.featuresInState} / ${m.deleted}`]);
  if (health) {
    rows.push(['frames with no measurement (shaded)', String(health.blind_frames)]);
    rows.push(['frames with recoveries (ticks at the foot)', String(health.recovery_frames)]);
  }
  return rows;
}

/**
 * What the truth says of a run that its health cannot: with a summary `m` (the Runner's) whose
 * mean NEES is outside the 95 % band `band` (neesBand's), or inside it on fewer than
 * NEES_IN_BAND_LOW of the frames, after NEES_MIN_FRAMES frames:
 * {kind: 'over' (the mean above 3) or 'under', text, short (for the summary), label, trusted (the
 * run's health)}; else
 * null. The numbers are the
 * library's; the page only compares them.
 */
function truthVerdict(m, band, label = null, trusted = true) {
  const mean = m?.meanNees;
  const [low, high] = band ?? [null, null];
  if (mean == null || low == null || high == null || m.frames < NEES_MIN_FRAMES) return null;
  const share = m.neesInBand;
  if (mean >= low && mean <= high && (share == null || share >= NEES_IN_BAND_LOW)) return null;
  const kind = mean > 3 ? 'over' : 'under';
  const where = mean > high ? 'above' : mean < low ? 'below' : 'inside';
  const text = `mean NEES ${mean.toFixed(2)}, ${where} its 95 % band [${low.toFixed(2)}, ${high.toFixed(2)}]${share == null ? '' : `, inside it on ${Math.round(100 * share)} % of frames`}`;
  const short = `mean NEES ${mean.toFixed(2)} ${where === 'inside' ? `inside [${low.toFixed(2)}, ${high.toFixed(2)}] on only ${Math.round(100 * share)} % of frames` : `${where} [${low.toFixed(2)}, ${high.toFixed(2)}]`}`;
  return { kind, text, short, label, trusted };
}

/** What the health box adds to the warning of the run's mean NIS/dof: which frames it is over,
 * and the summary's mean (`summary`, the Runner's: over all frames). */
function inconsistentText(summary) {
  const all = summary?.meanNisPerDof;
  return ` (This mean leaves out the start, the frames while the filter settles: it is the report's mean_nis_settled. The summary's mean NIS/dof${all == null ? '' : `, ${all.toFixed(3)},`} is over all frames.)`;
}

/** A truthVerdict's sentence in the health box, after its bold start. */
function verdictText(v) {
  const health = !v.trusted
    ? 'The health, judged from the innovations alone (it needs no truth), does not trust it either.'
    : v.kind === 'over'
      ? 'The health is judged from the innovations alone (it needs no truth), and they look right: they can, while the estimate drifts along what one camera cannot observe — its scale, above all — where P says it cannot.'
      : 'The health is judged from the innovations alone (it needs no truth); against the truth, the error is smaller than P says.';
  return ` — ${v.text}. ${health} `;
}

/** The position NEES's 95 % band of a run, [low, high]: its latest report line's with one (the
 * Runner's neesLow and neesHigh, the χ²₃ points), or null. */
function neesBand(run) {
  const { neesLow, neesHigh } = run.series;
  for (let i = neesLow.length - 1; i >= 0; i--) if (neesLow[i] != null && neesHigh[i] != null) return [neesLow[i], neesHigh[i]];
  return null;
}

/** The side-by-side table's rows for the two runs' {summary, health, scale} (the Runner's
 * summary, health and scaleSoFar; each null until sent): [{key, label, values, difference}].
 * `difference` is the second run's number against the first's, from the same numbers (the page
 * computes no metric): `+0.012 px`, `−3` (second − first of the numbers as shown; of the shown
 * percentages, in points: `+94 pp`), or `×185` (second ÷ first, for the NIS, the NEES and the
 * errors, which span orders of magnitude); '—' when either is missing. */
function compareRows(runs, withTruth) {
  const f = (v, digits) => (v === null || v === undefined ? '—' : v.toFixed(digits));
  const sig = (v) => (v === null || v === undefined ? '—' : String(Number(v.toPrecision(3))));
  const pct = (v) => (v === null || v === undefined ? '—' : `${Math.round(100 * v)} %`);
  const missing = (a, b) => a === null || a === undefined || b === null || b === undefined;
  // second − first of the numbers as shown (rounded to `digits`), signed: "+0.012 px", "−3", "0".
  const delta = (digits, unit = '') => (a, b) => {
    if (missing(a, b)) return '—';
    const d = Number((Number(b.toFixed(digits)) - Number(a.toFixed(digits))).toFixed(digits));
    return `${d > 0 ? '+' : d < 0 ? '−' : ''}${Math.abs(d).toLocaleString('en-US', { minimumFractionDigits: digits, maximumFractionDigits: digits })}${unit}`;
  };
  // second ÷ first, to 3 significant digits: "×185".
  const ratio = (a, b) => (missing(a, b) || a === 0 ? '—' : `×${sig(b / a)}`);
  // Of shares shown as whole percentages: the shown numbers' difference, in points.
  const points = (a, b) => (missing(a, b) ? '—' : delta(0, ' pp')(Math.round(100 * a), Math.round(100 * b)));
  const row = (key, label, value, number = null, diff = null) => {
    const m = runs.map((r) => r.summary ?? NO_FRAMES);
    const values = runs.map((r, i) => value(m[i], r));
    const difference = number ? diff(number(m[0], runs[0]), number(m[1], runs[1])) : values[0] === values[1] ? 'same' : 'differs';
    return { key, label, values, difference };
  };
  const count = (v) => v.toLocaleString('en-US');
  const rows = [
    row('health', 'health', (m, r) => (r.health ? (r.health.trusted ? 'trusted' : 'NOT TRUSTED') : '—')),
    row('frames', 'frames', (m) => String(m.frames), (m) => m.frames, delta(0)),
    row('reprojection', 'reprojection RMS', (m) => `${f(m.reprojectionRms, 3)} px`, (m) => m.reprojectionRms, delta(3, ' px')),
    row('nis', 'mean NIS / dof over all frames (1 if consistent)', (m) => f(m.meanNisPerDof, 3), (m) => m.meanNisPerDof, ratio),
    row('rejected', 'rejected observations', (m) => count(m.rejected), (m) => m.rejected, delta(0)),
    row('rejected-by', '… by the gate / RANSAC / unpredictable', (m) => `${count(m.rejectedByGate)} / ${count(m.rejectedByRansac)} / ${count(m.unpredictable)}`,
      (m) => [m.rejectedByGate, m.rejectedByRansac, m.unpredictable], (a, b) => a.map((v, i) => delta(0)(v, b[i])).join(' / ')),
  ];
  if (withTruth) {
    rows.push(
      row('nees', 'mean NEES (3 if consistent)', (m) => sig(m.meanNees), (m) => m.meanNees, ratio),
      row('nees-band', 'NEES inside its 95 % band', (m) => pct(m.neesInBand), (m) => m.neesInBand, points),
      row('scale', 'scale at the latest frame ± the filter\'s σ', (m, r) => (r.scale?.scale == null ? '—' : `${r.scale.scale.toFixed(3)} ± ${(100 * r.scale.scaleStd).toPrecision(2)} %`), (m, r) => r.scale?.scale, delta(3)),
      row('scale-2sigma', 'frames with the truth inside its scale 2σ', (m, r) => pct(r.scale?.in2sigma), (m, r) => r.scale?.in2sigma, points),
      row('ate-sim3', 'Sim(3) ATE (the shape), of the path', (m) => (m.ateSim3OfPath === null ? '—' : `${(100 * m.ateSim3OfPath).toFixed(2)} %`), (m) => m.ateSim3OfPath, ratio),
      row('ate-raw', 'position error RMS (raw)', (m) => `${f(m.ateRaw, 3)} m`, (m) => m.ateRaw, ratio),
    );
  }
  return rows;
}

/** The camera view's caption: the frame's row (NIS/dof, RMS) and counts; `past`: a frame the
 * timeline went back to. */
function cameraCaption(live, e, row, past) {
  if (!e) return ["Robot's-eye view", `${live.input.tracksName} · frame —`];
  const nis = row?.nisPerDof != null ? row.nisPerDof.toFixed(2) : '—';
  const rms = e.reprojectionRms !== null ? e.reprojectionRms.toFixed(2) : '—';
  const rejected = e.rejectedByRansac > 0 ? `${e.rejected} (gate ${e.rejectedByGate}, RANSAC ${e.rejectedByRansac})` : String(e.rejected);
  return [past ? "Robot's-eye view (timeline)" : "Robot's-eye view", `frame ${e.frame} · measured ${e.measured}, rejected ${rejected}, new ${e.initialised} · NIS/dof ${nis} · RMS ${rms} px`];
}
