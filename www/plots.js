// The plots over frames (uPlot): position error, reprojection RMS, NIS/dof with its 95 % band,
// position NEES with its 95 % band, and the feature counts. Behind the lines, the frames the
// run's health warns about are shaded, and the frames with recoveries ticked at the foot of
// each plot (what to mark is given: setMarks; nothing is judged here).

import uPlot from './vendor/uplot/uPlot.esm.js';

const BAND_FILL = 'rgba(46, 160, 67, 0.13)';
const BAND_STROKE = 'rgba(46, 160, 67, 0.8)';
/** The shading of the frames a warning names, by its kind (the page's legend uses the same). */
export const MARK_FILL = { blind: 'rgba(214, 39, 40, 0.16)', failed: 'rgba(214, 39, 40, 0.4)' };
/** The timeline's frame on the plots. */
const CURSOR_FILL = 'rgba(29, 35, 41, 0.55)';
/** The ticks of the frames with recoveries. */
export const RECOVERY_FILL = 'rgba(224, 123, 0, 0.95)';
/** A shaded stretch is at least this wide, and a tick this wide and tall (CSS px). */
const MIN_MARK_PX = 3;
const TICK_PX = [1.5, 6];

/** The plots: `series` name columns of series.js's `Series`; `band` names the [high, low]
 * series (uPlot indices, x being 0) between which the 95 % band is filled. */
const PLOTS = [
  {
    id: 'plot-error', title: 'Position error (m)', truthOnly: true,
    hint: '|r̂ − r|: the estimated camera position minus the true one, in the world frame, unaligned (as the CLI\'s position_error)',
    series: [{ key: 'positionError', label: 'error', stroke: '#d62728' }],
  },
  {
    id: 'plot-reprojection', title: 'Reprojection RMS (px)',
    hint: 'RMS over the u and v coordinates of the measured features of z − h(x) after the update',
    series: [{ key: 'reprojectionRms', label: 'RMS', stroke: '#1f5fd6' }],
  },
  {
    id: 'plot-nis', title: 'NIS / dof, with its 95 % band',
    hint: 'νᵀS⁻¹ν of the update divided by its n = 2 × measured degrees of freedom; the band is [χ²₀.₀₂₅(n)/n, χ²₀.₉₇₅(n)/n], frame by frame',
    series: [
      { key: 'nisPerDof', label: 'NIS/dof', stroke: '#6a3dc2' },
      { key: 'nisLow', label: '2.5 %', stroke: BAND_STROKE, dash: [4, 3], width: 1 },
      { key: 'nisHigh', label: '97.5 %', stroke: BAND_STROKE, dash: [4, 3], width: 1 },
    ],
    band: [3, 2],
  },
  {
    id: 'plot-nees', title: 'Position NEES (log), with its 95 % band', truthOnly: true, log: true,
    hint: 'eᵀ P_rr⁻¹ e with e = estimated − true position and P_rr the position block of the covariance; band [χ²₀.₀₂₅(3), χ²₀.₉₇₅(3)] = [0.22, 9.35]',
    series: [
      { key: 'nees', label: 'NEES', stroke: '#d62728' },
      { key: 'neesLow', label: '2.5 %', stroke: BAND_STROKE, dash: [4, 3], width: 1 },
      { key: 'neesHigh', label: '97.5 %', stroke: BAND_STROKE, dash: [4, 3], width: 1 },
    ],
    band: [3, 2],
  },
  {
    id: 'plot-features', title: 'Features',
    hint: 'in the state (of which in inverse depth), measured in the update, rejected (by the gate, RANSAC or unpredictable), of which by RANSAC',
    series: [
      { key: 'featuresInState', label: 'in state', stroke: '#1f5fd6' },
      { key: 'inverseDepth', label: 'inv. depth', stroke: '#e07b00' },
      { key: 'measured', label: 'measured', stroke: '#2ca02c' },
      { key: 'rejected', label: 'rejected', stroke: '#d62728' },
      { key: 'rejectedByRansac', label: 'by RANSAC', stroke: '#ff9a1f', dash: [3, 2] },
    ],
  },
];

const HEIGHT = 150;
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
   * there is no truth. */
  reset(first, last, hasTruth) {
    for (const p of this.plots) p.uplot?.destroy();
    this.container.replaceChildren();
    this.plots = PLOTS.map((def) => this.makePlot(def, first, last, hasTruth));
    this.summary = document.createElement('figure');
    this.summary.className = 'plot summary';
    this.summary.id = 'summary';
    const caption = document.createElement('figcaption');
    caption.textContent = 'This run so far';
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

  makePlot(def, first, last, hasTruth) {
    const box = document.createElement('figure');
    box.className = 'plot';
    box.id = def.id;
    if (def.hint) box.title = def.hint;
    const caption = document.createElement('figcaption');
    caption.textContent = def.title;
    box.append(caption);
    this.container.append(box);
    box.dataset.points = '0';
    if (def.truthOnly && !hasTruth) {
      const note = document.createElement('p');
      note.className = 'no-truth';
      note.textContent = 'no truth for these data';
      box.append(note);
      return { def, box, uplot: null };
    }
    const opts = {
      width: plotWidth(box),
      height: HEIGHT,
      scales: {
        x: { time: false, auto: false, range: [first, Math.max(last, first + 1)] },
        y: def.log ? { distr: 3, log: 10 } : { auto: true },
      },
      axes: [
        { size: 28, font: '11px system-ui, sans-serif', label: undefined, values: frameLabels },
        { size: 48, font: '11px system-ui, sans-serif', ...(def.log ? { splits: decades, values: decadeLabels } : {}) },
      ],
      legend: { show: true, live: false },
      cursor: { drag: { x: false, y: false } },
      series: [
        { label: 'frame' },
        ...def.series.map((s) => ({ label: s.label, stroke: s.stroke, width: s.width ?? 1.5, dash: s.dash, points: { show: false } })),
      ],
      bands: def.band ? [{ series: def.band, fill: BAND_FILL }] : [],
      hooks: { drawClear: [(u) => this.drawMarks(u, box)] },
    };
    const empty = [[], ...def.series.map(() => [])];
    const uplot = new uPlot(opts, empty, box);
    nameCanvas(uplot, `plot: ${def.title}, over frames`, def.hint);
    return { def, box, uplot };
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

  /** Redraws every plot from the run's series. */
  update(series) {
    for (const p of this.plots) {
      if (!p.uplot) continue;
      const ys = p.def.series.map((s) => series[s.key]);
      p.uplot.setData([series.frame, ...ys]);
      p.box.dataset.points = String(ys[0].filter((v) => v !== null).length);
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
      legend: p.def.series.map((s) => [s.label, s.stroke]),
    }));
  }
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
