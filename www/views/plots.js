// The plots over frames (uPlot): position error, reprojection RMS, NIS/dof with its 95 % band,
// position NEES with its 95 % band, the metric scale with the filter's 2σ of it, and the feature
// counts. Behind the lines, the frames the run's health warns about are shaded, and the frames
// with recoveries ticked at the foot of each plot (what to mark is given: setMarks; nothing is
// judged here). Comparing two runs (compare.js), each run's lines are drawn in its colour and
// named by its label in the legends, and a table sets their numbers side by side.

import uPlot from '../vendor/uplot/uPlot.esm.js';
import { RUN_COLOURS } from '../model/compare.js';
import { PLOTS, BAND_FILL } from './plot-defs.js';

/** The shading of the frames a warning names, by its kind (the page's legend uses the same). */
export const MARK_FILL = { blind: 'rgba(214, 39, 40, 0.16)', lost: 'rgba(148, 103, 189, 0.22)', overconfident: 'rgba(188, 189, 34, 0.25)', failed: 'rgba(214, 39, 40, 0.4)' };
/** The timeline's frame on the plots. */
const CURSOR_FILL = 'rgba(29, 35, 41, 0.55)';
/** The ticks of the frames with recoveries. */
export const RECOVERY_FILL = 'rgba(224, 123, 0, 0.95)';
/** A shaded stretch is at least this wide, and a tick this wide and tall (CSS px). */
const MIN_MARK_PX = 3;
const TICK_PX = [1.5, 6];

const HEIGHT = 150;
/** The axes' font, and what a y axis holds beside its longest label: uPlot's ticks (10 px) and
 * gap (5 px), and a margin to the box's edge (CSS px). */
const AXIS_FONT = '11px system-ui, sans-serif';
const Y_AXIS_BESIDE = 10 + 5 + 4;
/** A y axis is at least this wide, so that plots side by side keep their areas in line while
 * their labels are short (CSS px). */
const Y_AXIS_MIN = 40;
/** A plot is never made narrower than this (CSS px); its box clips it (overflow: hidden), so
 * that a plot wider than its box never covers its neighbour. */
const MIN_WIDTH = 120;

/** The width for a uPlot in `box` (its border and padding left out). */
function plotWidth(box) {
  return Math.max(box.clientWidth - 4, MIN_WIDTH);
}

/** Names a uPlot's canvas for assistive technology: an image called `name`, described by
 * `description` (what it shows). */
export function nameCanvas(uplot, name, description) {
  const canvas = uplot.ctx.canvas;
  canvas.setAttribute('role', 'img');
  canvas.setAttribute('aria-label', name);
  if (description) canvas.setAttribute('aria-description', description);
}

export class Plots {
  /** Builds the plot boxes inside `container` (emptied first). */
  constructor(container) {
    this.container = container;
    this.plots = [];
    this.marks = { bands: [], ticks: [] };
  }

  /** What to mark at the next redraw: `bands` [{first, last, kind}] (frames, shaded by kind,
   * MARK_FILL), `ticks` [frame] (the frames with recoveries), `cursor` (the timeline's frame, a
   * vertical line; null when it follows the latest frame). */
  setMarks(marks) {
    this.marks = marks;
  }

  /** New, empty plots for a run over frames [first, last]; the truth-only ones show a note when
   * there is no truth. `labels`: the two runs' names when comparing (null: one run). */
  reset(first, last, hasTruth, labels = null) {
    for (const p of this.plots) p.uplot?.destroy();
    this.container.replaceChildren();
    this.labels = labels;
    this.xRange = [first, Math.max(last, first + 1)];
    this.plots = PLOTS.map((def) => this.makePlot(def, first, last, hasTruth, labels));
    this.compareBox = null;
    if (labels) this.container.append(this.makeCompareBox(labels));
    this.summary = document.createElement('figure');
    this.summary.className = 'plot summary';
    this.summary.id = 'summary';
    const caption = document.createElement('figcaption');
    caption.textContent = labels ? `This run so far: ${labels[0]}` : 'This run so far';
    // The badge of a run its health flags (not trusted): the numbers under it are suspect.
    this.badge = document.createElement('span');
    this.badge.className = 'suspect-badge';
    this.badge.id = 'suspect-badge';
    this.badge.textContent = 'suspect';
    this.badge.title = 'the run\'s health says it is not trusted: see the warnings above the plots';
    this.badge.hidden = true;
    caption.append(' ', this.badge);
    this.summaryList = document.createElement('dl');
    this.summary.append(caption, this.summaryList);
    this.container.append(this.summary);
  }

  /** Shows [label, value text, class?] rows in the summary box (the class on both), and the
   * "suspect" badge by its title when `suspect`. */
  setSummary(rows, suspect = false) {
    if (this.badge) this.badge.hidden = !suspect;
    const items = this.summaryList.children;
    // The same rows as shown (the case while a run plays): only the texts that changed are set,
    // so that an unchanged box is not laid out again.
    if (items.length === 2 * rows.length) {
      rows.forEach(([label, value, cls], i) => {
        const [dt, dd] = [items[2 * i], items[2 * i + 1]];
        if (dt.textContent !== label) dt.textContent = label;
        if (dd.textContent !== value) dd.textContent = value;
        if (dt.className !== (cls ?? '')) dt.className = dd.className = cls ?? '';
      });
      return;
    }
    const fresh = [];
    for (const [label, value, cls] of rows) {
      const dt = document.createElement('dt');
      dt.textContent = label;
      const dd = document.createElement('dd');
      dd.textContent = value;
      if (cls) dt.className = dd.className = cls;
      fresh.push(dt, dd);
    }
    this.summaryList.replaceChildren(...fresh);
  }

  /** The table of the two runs side by side (the runs' summaries, their health and scale):
   * `#compare-summary`, a row per quantity (data-key), a column per run. */
  makeCompareBox(labels) {
    const box = document.createElement('figure');
    box.className = 'plot summary compare-summary';
    box.id = 'compare-summary';
    const caption = document.createElement('figcaption');
    caption.textContent = 'The two runs side by side';
    const table = document.createElement('table');
    const head = table.createTHead().insertRow();
    head.append(document.createElement('th'));
    labels.forEach((label, i) => {
      const th = document.createElement('th');
      th.scope = 'col';
      th.dataset.run = String(i);
      const swatch = document.createElement('span');
      swatch.className = 'swatch';
      swatch.style.background = RUN_COLOURS[i];
      th.append(swatch, document.createTextNode(label));
      head.append(th);
    });
    const diff = document.createElement('th');
    diff.scope = 'col';
    diff.className = 'difference';
    diff.textContent = 'difference';
    diff.title = `${labels[1]} against ${labels[0]}: + or − the second's number minus the first's (pp: percentage points), × the second's over the first's`;
    head.append(diff);
    this.compareBody = table.createTBody();
    box.append(caption, table);
    this.compareBox = box;
    return box;
  }

  /** The side-by-side table's rows: [{key, label, values: [text, text], difference: text}] (the
   * last column, td.difference). */
  setCompare(rows) {
    if (!this.compareBody) return;
    const body = this.compareBody;
    if (body.rows.length !== rows.length) {
      body.replaceChildren();
      for (const r of rows) {
        const tr = body.insertRow();
        tr.dataset.key = r.key;
        const th = document.createElement('th');
        th.scope = 'row';
        const diff = document.createElement('td');
        diff.className = 'difference';
        tr.append(th, document.createElement('td'), document.createElement('td'), diff);
      }
    }
    rows.forEach((r, i) => {
      const tr = body.rows[i];
      if (tr.dataset.key !== r.key) tr.dataset.key = r.key;
      const cells = tr.children;
      if (cells[0].textContent !== r.label) cells[0].textContent = r.label;
      [...r.values, r.difference ?? ''].forEach((v, k) => {
        if (cells[k + 1].textContent !== v) cells[k + 1].textContent = v;
      });
    });
  }

  /** The uPlot series of a plot, one run or two: [{key, run, label, stroke, …}]. */
  entries(def, labels) {
    const out = [];
    const runs = labels ? [0, 1] : [0];
    const single = def.series.filter((s) => s.perRun && s.legend !== false).length === 1;
    for (const s of def.series) {
      if (!labels || !s.perRun || def.compare === 'first') {
        const label = labels && s.firstRun ? `${s.label} (${labels[0]})` : s.label;
        out.push({ ...s, run: 0, label });
        continue;
      }
      for (const run of runs) {
        const name = labels[run];
        const label = s.runLabel ? s.runLabel(name) : single ? name : `${s.label}, ${name}`;
        const colour = RUN_COLOURS[run];
        const stroke = s.legend === false ? fade(colour, 0.5) : colour;
        out.push({ ...s, run, label, stroke, bandFill: s.bandFill ? fade(colour, 0.14) : undefined });
      }
    }
    return out;
  }

  makePlot(def, first, last, hasTruth, labels = null) {
    const box = document.createElement('figure');
    box.className = 'plot';
    box.id = def.id;
    if (def.hint) box.title = def.hint;
    const caption = document.createElement('figcaption');
    caption.textContent = labels && def.compare === 'first' ? `${def.title}: ${labels[0]}` : def.title;
    box.append(caption);
    this.container.append(box);
    box.dataset.points = '0';
    if (def.truthOnly && !hasTruth) {
      const note = document.createElement('p');
      note.className = 'no-truth';
      note.textContent = 'no truth for these data';
      box.append(note);
      if (def.hint) box.append(whatIsThis(def.hint));
      return { def, box, uplot: null, entries: [] };
    }
    const entries = this.entries(labels && def.compareSeries ? { ...def, series: def.compareSeries } : def, labels);
    // The bands: [high, low] by key, per run (index in uPlot's series, x being 0).
    const bands = [];
    if (def.band) {
      for (const run of labels ? [0, 1] : [0]) {
        const hi = entries.findIndex((e) => e.key === def.band[0] && e.run === run);
        const lo = entries.findIndex((e) => e.key === def.band[1] && e.run === run);
        if (hi < 0 || lo < 0) continue;
        const main = entries.find((e) => e.run === run && e.bandFill);
        bands.push({ series: [hi + 1, lo + 1], fill: main?.bandFill ?? BAND_FILL });
      }
    }
    const opts = {
      width: plotWidth(box),
      height: HEIGHT,
      scales: {
        // [first, last], or up to the last frame so far when that is later (see update).
        x: { time: false, auto: false, range: () => [this.xRange[0], this.xRange[1]] },
        y: def.log ? { distr: 3, log: 10 } : def.yRange ? { range: (u, min, max) => def.yRange(min, max) } : { auto: true },
      },
      axes: [
        { size: 28, font: AXIS_FONT, label: undefined, values: frameLabels },
        { size: yAxisSize, font: AXIS_FONT, ...(def.log ? { splits: decades, values: decadeLabels } : {}) },
      ],
      legend: { show: true, live: false },
      cursor: { drag: { x: false, y: false } },
      series: [
        { label: 'frame' },
        ...entries.map((s) => ({ label: s.label, stroke: s.stroke, width: s.width ?? 1.5, dash: s.dash, points: { show: false } })),
      ],
      bands,
      hooks: { drawClear: [(u) => this.drawMarks(u, box)] },
    };
    const empty = [[], ...entries.map(() => [])];
    const uplot = new uPlot(opts, empty, box);
    // The legend without the series it leaves out (a band's edges).
    const items = uplot.root.querySelectorAll('.u-legend .u-series');
    const skip = items.length - entries.length; // the x series' item, when uPlot shows one
    const edges = new Set(def.band ?? []);
    entries.forEach((e, i) => {
      const item = items[skip + i];
      if (!item) return;
      if (e.legend === false) item.style.display = 'none';
      // The two edges of a band are one thing, drawn alike (the other series each in its own colour).
      if (edges.has(e.key)) item.classList.add('band-edge');
    });
    box.dataset.series = entries.filter((e) => e.legend !== false).map((e) => e.label).join('|');
    nameCanvas(uplot, `plot: ${def.title}, over frames`, def.hint);
    if (def.hint) box.append(whatIsThis(def.hint));
    return { def, box, uplot, entries };
  }

  /** Fits each plot to its box's width (the boxes changed size: the layout changed, a scroll
   * bar came or went); a box with no width (a hidden tab) is left alone. */
  fit() {
    for (const p of this.plots) {
      if (!p.uplot || p.box.clientWidth < 2) continue;
      const width = plotWidth(p.box);
      if (Math.abs(width - p.uplot.width) >= 1) p.uplot.setSize({ width, height: HEIGHT });
    }
  }

  /** Redraws every plot from the run's series (and the second run's, `compare`, when
   * comparing: its columns are of the same frames, the runs being stepped together; the longer
   * run's frames are the x axis, the other's columns padded with nulls). */
  update(series, compare = null) {
    const runs = compare ? [series, compare] : [series];
    const frames = runs.reduce((a, r) => (r.frame.length > a.length ? r.frame : a), series.frame);
    const column = (run, key) => {
      const c = runs[run][key];
      return c.length === frames.length ? c : frames.map((_, i) => c[i] ?? null);
    };
    // A run whose last frame was not known at its start (a video, the webcam): the frame axis
    // follows its frames.
    const lastFrame = frames.length ? frames[frames.length - 1] : null;
    if (lastFrame !== null && lastFrame > this.xRange[1]) this.xRange[1] = lastFrame;
    for (const p of this.plots) {
      if (!p.uplot) continue;
      const ys = p.entries.map((e) => (e.constant !== undefined ? frames.map(() => e.constant) : column(e.run, e.key)));
      p.uplot.setData([frames, ...ys]);
      const count = (ys0) => String(ys0.filter((v) => v !== null).length);
      p.box.dataset.points = count(ys[0]);
      // Comparing: the points of each run's first series (data-points-by-run "n0,n1").
      if (compare) p.box.dataset.pointsByRun = [0, 1].map((run) => { const i = p.entries.findIndex((e) => e.run === run && e.perRun); return i < 0 ? '' : count(ys[i]); }).join(',');
    }
  }

  /** Behind the series (uPlot's drawClear): the shaded stretches and the recovery ticks, clipped
   * to the plot area. `box` says what it shows: data-marks "first-last …", data-mark-px the
   * canvas columns of the first stretch, data-ticks the number of ticks. */
  drawMarks(u, box) {
    const { ctx, bbox } = u;
    const { bands, ticks } = this.marks;
    const dpr = devicePixelRatio || 1; // canvas px per CSS px, as uPlot draws
    ctx.save();
    ctx.beginPath();
    ctx.rect(bbox.left, bbox.top, bbox.width, bbox.height);
    ctx.clip();
    let firstPx = '';
    for (const b of bands) {
      let x0 = u.valToPos(b.first - 0.5, 'x', true);
      let x1 = u.valToPos(b.last + 0.5, 'x', true);
      if (x1 - x0 < MIN_MARK_PX * dpr) {
        const c = (x0 + x1) / 2;
        [x0, x1] = [c - (MIN_MARK_PX * dpr) / 2, c + (MIN_MARK_PX * dpr) / 2];
      }
      ctx.fillStyle = MARK_FILL[b.kind] ?? MARK_FILL.blind;
      ctx.fillRect(x0, bbox.top, x1 - x0, bbox.height);
      if (!firstPx) firstPx = `${Math.round(Math.max(x0, bbox.left))},${Math.round(Math.min(x1, bbox.left + bbox.width))}`;
    }
    ctx.fillStyle = RECOVERY_FILL;
    const [w, h] = TICK_PX.map((v) => v * dpr);
    for (const f of ticks) ctx.fillRect(u.valToPos(f, 'x', true) - w / 2, bbox.top + bbox.height - h, w, h);
    const cursor = this.marks.cursor ?? null;
    if (cursor !== null) {
      ctx.fillStyle = CURSOR_FILL;
      ctx.fillRect(Math.round(u.valToPos(cursor, 'x', true) - dpr), bbox.top, Math.max(2, Math.round(2 * dpr)), bbox.height);
    }
    ctx.restore();
    const shownCursor = cursor === null ? '' : String(cursor);
    if (box.dataset.cursor !== shownCursor) box.dataset.cursor = shownCursor;
    // What the frame axis spans, and the canvas column of the cursor's line (empty when there is
    // none, or when it is outside the plot area and so not drawn).
    const xRange = `${u.scales.x.min},${u.scales.x.max}`;
    if (box.dataset.xRange !== xRange) box.dataset.xRange = xRange;
    const cx = cursor === null ? null : Math.round(u.valToPos(cursor, 'x', true));
    const cursorPx = cx !== null && cx >= bbox.left && cx <= bbox.left + bbox.width ? String(cx) : '';
    if (box.dataset.cursorPx !== cursorPx) box.dataset.cursorPx = cursorPx;
    const marks = bands.map((b) => `${b.first}-${b.last}`).join(' ');
    if (box.dataset.marks !== marks) box.dataset.marks = marks;
    if (box.dataset.markPx !== firstPx) box.dataset.markPx = firstPx;
    if (box.dataset.ticks !== String(ticks.length)) box.dataset.ticks = String(ticks.length);
  }

  /** The plots' canvases, for the PNG. */
  canvases() {
    return this.plots.filter((p) => p.uplot).map((p) => p.uplot.ctx.canvas);
  }

  /** The plots drawn, for the PNG: [{title, canvas, legend}] (legend: [[label, colour]]). */
  figures() {
    return this.plots.filter((p) => p.uplot).map((p) => ({
      title: p.def.title,
      canvas: p.uplot.ctx.canvas,
      legend: p.entries.filter((s) => s.legend !== false).map((s) => [s.label, s.stroke]),
    }));
  }
}

/** A plot's definition, readable without hovering (a touch screen has none): "what is this?",
 * opened to the hint. */
function whatIsThis(hint) {
  const details = document.createElement('details');
  details.className = 'plot-what';
  const summary = document.createElement('summary');
  summary.textContent = 'what is this?';
  const p = document.createElement('p');
  p.textContent = hint;
  details.append(summary, p);
  return details;
}

/** A y axis as wide as its longest tick label (NIS in the thousands, say) and what it holds
 * beside it (uPlot's axis `size`: called again with the labels once they are known). */
function yAxisSize(u, values, axisIdx, cycleNum) {
  const axis = u.axes[axisIdx];
  if (cycleNum > 1) return axis._size; // settled: no more rounds of resizing
  const labels = (values ?? []).filter((v) => v !== null && v !== '');
  if (!labels.length) return Y_AXIS_MIN;
  const ctx = u.ctx;
  ctx.save();
  ctx.font = AXIS_FONT;
  const width = Math.max(...labels.map((v) => ctx.measureText(String(v)).width)); // CSS px
  ctx.restore();
  return Math.max(Y_AXIS_MIN, Math.ceil(width + Y_AXIS_BESIDE));
}

/** `#rrggbb` as rgba() with opacity `alpha`. */
function fade(hex, alpha) {
  const n = parseInt(hex.slice(1), 16);
  return `rgba(${n >> 16}, ${(n >> 8) & 255}, ${n & 255}, ${alpha})`;
}

const COMPACT = new Intl.NumberFormat('en', { notation: 'compact', maximumFractionDigits: 1 });

/** Frame numbers on the x axis: in full up to 99,999, then compact (120K, 4B). */
function frameLabels(u, splits) {
  const big = Math.max(...splits.map(Math.abs)) >= 1e5;
  return splits.map((v) => (v === null ? null : big ? COMPACT.format(v) : v.toLocaleString('en')));
}

/** On a log axis, ticks and grid lines at the powers of ten in [min, max] (every other one when
 * there are many). */
function decades(u, axisIdx, min, max) {
  const lo = Math.ceil(Math.log10(min) - 1e-9);
  const hi = Math.floor(Math.log10(max) + 1e-9);
  const every = hi - lo > 5 ? 2 : 1;
  const out = [];
  for (let k = lo; k <= hi; k++) if ((k - lo) % every === 0) out.push(10 ** k);
  return out;
}

function decadeLabels(u, splits) {
  return splits.map((v) => {
    if (v === null) return null;
    const k = Math.round(Math.log10(v));
    return k >= 4 || k <= -3 ? `1e${k}` : String(10 ** k >= 1 ? 10 ** k : Number((10 ** k).toPrecision(1)));
  });
}
