// The Experiments panel's figures: a metric against the swept parameter (uPlot: every run a
// dot, the mean over the seeds finished so far as a line, their 5–95 % band filled), a heat map
// of the mean over two parameters, a single summary with none, the table of the points, and the
// per-frame mean and band of the points (from the wasm `experimentBand`). They are redrawn from
// experiment.js's `ExperimentResults` as runs come in. Text is only ever set as text.

import uPlot from '../vendor/uplot/uPlot.esm.js';
import { METRICS, plural } from '../model/experiment.js';
import { nameCanvas } from './plots.js';

const ACCENT = '#1f5fd6';
const DOTS = 'rgba(31, 95, 214, 0.42)';
const BAND_FILL = 'rgba(31, 95, 214, 0.14)';
const BAND_STROKE = 'rgba(31, 95, 214, 0.55)';
const PALETTE = ['#1f77b4', '#d62728', '#2ca02c', '#ff7f0e', '#9467bd', '#8c564b', '#e377c2', '#7f7f7f', '#bcbd22', '#17becf'];
/** Runs are drawn as dots for at most this many seeds (the mean and band use them all). */
const MAX_DOT_SEEDS = 40;
/** The per-frame plot draws the means of every point up to this many points (else only the
 * chosen one). */
const MAX_FRAME_LINES = PALETTE.length;
const FONT = '11px system-ui, sans-serif';

/** 3 significant digits, as text; "—" for none. */
export function fmt(v) {
  if (v === null || v === undefined || !Number.isFinite(v)) return '—';
  if (v === 0) return '0';
  const a = Math.abs(v);
  if (a >= 1e5 || a < 1e-3) return v.toExponential(2);
  return String(Number(v.toPrecision(3)));
}

function el(tag, className, text) {
  const e = document.createElement(tag);
  if (className) e.className = className;
  if (text !== undefined) e.textContent = text;
  return e;
}

/** `e` holding `name` (a parameter's, `group.key`) that may wrap after its dots, not inside its
 * words (the table's heads on a phone); its text stays the name. */
function breakable(e, name) {
  name.split(/(?<=\.)/).forEach((part, i) => {
    if (i > 0) e.append(document.createElement('wbr'));
    e.append(part);
  });
  return e;
}

/** The x positions of the points of a one-parameter experiment: numeric when every value is a
 * distinct finite number (on a log axis when all are positive and span a factor of 20 or more,
 * or the values are in equal ratios), else categorical (0, 1, … labelled with the values). */
export function xLayout(meta) {
  const values = meta.points?.map((p) => p[0]);
  const numeric = values && values.every((v) => typeof v === 'number' && Number.isFinite(v)) && new Set(values).size === values.length;
  if (!numeric) {
    const labels = values ? meta.pointTexts.map((t) => t[0]) : meta.points === null ? Array.from({ length: meta.pointCount }, (_, i) => `point ${i}`) : [];
    return { numeric: false, log: false, xs: labels.map((_, i) => i), order: labels.map((_, i) => i), labels };
  }
  const order = values.map((_, i) => i).sort((a, b) => values[a] - values[b]);
  const xs = order.map((i) => values[i]);
  const positive = xs[0] > 0;
  const ratios = xs.length >= 3 && positive && xs.slice(2).every((x, i) => Math.abs(Math.log(x / xs[i + 1]) - Math.log(xs[i + 1] / xs[i])) < 0.05 * Math.abs(Math.log(xs[1] / xs[0])));
  const log = positive && xs.length >= 2 && (xs.at(-1) / xs[0] >= 20 || ratios);
  return { numeric: true, log, xs, order, labels: xs.map(String) };
}

/** A value range with some room, for a linear or a log axis; [0, 1] with no data. */
function paddedRange(min, max, log) {
  if (min === null || max === null || !Number.isFinite(min) || !Number.isFinite(max)) return log ? [0.1, 10] : [0, 1];
  if (log) {
    const lo = Math.log10(min);
    const hi = Math.log10(max);
    const pad = Math.max((hi - lo) * 0.08, 0.15);
    return [10 ** (lo - pad), 10 ** (hi + pad)];
  }
  if (min === max) {
    const d = Math.abs(min) * 0.1 || 1;
    return [min - d, max + d];
  }
  const pad = (max - min) * 0.08;
  return [min >= 0 && min - pad < 0 ? 0 : min - pad, max + pad];
}

/** Ticks at the powers of ten (and 2×, 5× when there are few decades) inside [min, max]. */
function logSplits(u, axisIdx, min, max) {
  const out = [];
  const lo = Math.floor(Math.log10(min));
  const hi = Math.ceil(Math.log10(max));
  const steps = hi - lo <= 2 ? [1, 2, 5] : [1];
  for (let k = lo; k <= hi; k++) for (const m of steps) {
    const v = m * 10 ** k;
    if (v >= min && v <= max) out.push(Number(v.toPrecision(3)));
  }
  return out;
}

const numberLabels = (u, splits) => splits.map((v) => (v === null ? null : fmt(v)));

/** A log axis with our ticks, every one labelled (uPlot's default labels only the powers of
 * ten). */
const LOG_AXIS = { splits: logSplits, values: numberLabels, filter: (u, splits) => splits };

/**
 * The metric against the swept parameter, or its heat map, or the single summary — chosen by
 * the number of parameters — and the table of the points below it.
 */
export class SweepFigure {
  /** `area`: where the figure goes; `table`: the table's box; `figure`: the element whose data
   * attributes say what is drawn (kind, points, runs; for tests). */
  constructor(area, table, figure) {
    this.area = area;
    this.tableBox = table;
    this.figure = figure;
    this.uplot = null;
    this.meta = null;
  }

  /** A new, empty figure for an experiment (`meta`: the Worker's `experiment` reply) and a
   * metric (an entry of METRICS). */
  reset(meta, metric) {
    this.uplot?.destroy();
    this.uplot = null;
    this.meta = meta;
    this.metric = metric;
    this.area.replaceChildren();
    this.tableBox.replaceChildren();
    const n = meta.parameters.length;
    this.kind = n === 0 ? 'summary' : n === 1 ? 'line' : n === 2 && meta.points ? 'heatmap' : 'table';
    this.figure.dataset.kind = this.kind;
    this.figure.dataset.points = '0';
    this.figure.dataset.runs = '0';
    if (this.kind === 'line') this.makeLine();
    if (this.kind === 'summary') this.summary = this.area.appendChild(el('dl', 'exp-single'));
    if (this.kind === 'heatmap') this.heat = this.area.appendChild(el('div', 'exp-heat-box'));
    if (this.kind === 'table') this.area.append(el('p', 'muted', `${n} parameters: the points are in the table below.`));
  }

  makeLine() {
    const meta = this.meta;
    this.layout = xLayout(meta);
    const { xs, log, numeric, labels } = this.layout;
    this.dotSeeds = Math.min(meta.seeds, MAX_DOT_SEEDS);
    const width = Math.max(this.area.clientWidth - 4, 200);
    const xRange = numeric ? paddedRange(xs[0], xs.at(-1), log) : [-0.5, xs.length - 0.5];
    const dot = { stroke: DOTS, fill: DOTS, paths: () => null, points: { show: true, size: 5, width: 1, stroke: DOTS, fill: DOTS } };
    this.yLog = Boolean(this.metric.log);
    const opts = {
      width,
      height: 300,
      scales: {
        x: { time: false, auto: false, range: xRange, ...(log ? { distr: 3, log: 10 } : {}) },
        y: this.yLog
          ? { distr: 3, log: 10, range: (u, min, max) => paddedRange(min > 0 ? min : null, max > 0 ? max : null, true) }
          : { range: (u, min, max) => paddedRange(min, max, false) },
      },
      axes: [
        {
          font: FONT, size: 40, label: meta.parameters[0], labelSize: 16, labelFont: 'bold 12px system-ui, sans-serif',
          ...(numeric ? (log ? LOG_AXIS : { values: numberLabels }) : { splits: () => xs, values: () => labels }),
        },
        { font: FONT, size: 56, label: this.metric.short, labelSize: 18, labelFont: 'bold 12px system-ui, sans-serif', values: numberLabels, ...(this.yLog ? LOG_AXIS : {}) },
      ],
      legend: { show: false },
      cursor: { drag: { x: false, y: false }, points: { show: false } },
      series: [
        { label: meta.parameters[0] },
        { label: 'mean', stroke: ACCENT, width: 2, spanGaps: true, points: { show: true, size: 8, width: 2, stroke: ACCENT, fill: '#fff' } },
        { label: '5 %', stroke: BAND_STROKE, width: 1, dash: [4, 3], spanGaps: true, points: { show: false } },
        { label: '95 %', stroke: BAND_STROKE, width: 1, dash: [4, 3], spanGaps: true, points: { show: false } },
        ...Array.from({ length: this.dotSeeds }, (_, s) => ({ label: `seed ${s}`, ...dot })),
      ],
      bands: [{ series: [3, 2], fill: BAND_FILL }],
    };
    this.uplot = new uPlot(opts, this.emptyData(), this.area);
    nameCanvas(this.uplot, `plot: ${this.metric.label} against ${meta.parameters[0]}`, 'the mean over the seeds at each value, its 5–95 % band, and each seed\'s value as a dot');
  }

  emptyData() {
    const { xs } = this.layout;
    return [xs, ...Array.from({ length: 3 + this.dotSeeds }, () => xs.map(() => null))];
  }

  /** Redraws from the results. */
  update(results) {
    const stats = results.stats(this.metric);
    const withMean = stats.filter((s) => s.mean !== null).length;
    const runs = stats.reduce((n, s) => n + s.count, 0);
    this.figure.dataset.points = String(withMean);
    this.figure.dataset.runs = String(runs);
    if (this.kind === 'line') this.updateLine(stats);
    if (this.kind === 'summary') this.updateSummary(results);
    if (this.kind === 'heatmap') this.updateHeat(stats);
    this.updateTable(stats);
  }

  updateLine(stats) {
    const { xs, order } = this.layout;
    const pick = (f) => order.map((p) => f(stats[p]));
    const logOk = (v) => (this.yLog && !(v > 0) ? null : v);
    const data = [
      xs,
      pick((s) => logOk(s.mean)),
      pick((s) => logOk(s.low)),
      pick((s) => logOk(s.high)),
      ...Array.from({ length: this.dotSeeds }, (_, k) => pick((s) => logOk(s.bySeed[k]))),
    ];
    this.uplot.setData(data);
  }

  updateSummary(results) {
    const rows = [];
    for (const m of METRICS) {
      const s = results.stats(m)[0];
      const band = s.count > 1 ? ` (5–95 %: ${fmt(s.low)} … ${fmt(s.high)})` : '';
      rows.push(el('dt', m.key === this.metric.key ? 'chosen' : '', m.label), el('dd', '', s.count ? `${fmt(s.mean)}${band}` : '—'));
    }
    const s0 = results.stats(this.metric)[0];
    rows.push(el('dt', '', 'runs finished'), el('dd', '', `${s0.runs} of ${this.meta.seeds}${s0.diverged ? `, ${s0.diverged} diverged` : ''}${s0.untrusted ? `, ${s0.untrusted} not trusted` : ''}`));
    this.summary.replaceChildren(...rows);
  }

  /** Two parameters: rows are the first one's values, columns the second's; each cell the mean
   * of the metric, coloured from light (low) to dark (high). */
  updateHeat(stats) {
    const meta = this.meta;
    const texts = meta.pointTexts;
    const rowValues = [...new Set(texts.map((t) => t[0]))];
    const colValues = [...new Set(texts.map((t) => t[1]))];
    const cell = new Map(texts.map((t, i) => [`${t[0]}|${t[1]}`, stats[i]]));
    const means = stats.map((s) => s.mean).filter((v) => v !== null);
    const log = this.metric.log && means.every((v) => v > 0);
    const t = (v) => (log ? Math.log(v) : v);
    const lo = Math.min(...means.map(t));
    const hi = Math.max(...means.map(t));
    const table = el('table', 'exp-heat');
    const caption = el('caption', '', `mean ${this.metric.short} over the seeds finished (darker: higher)`);
    const over = el('tr');
    const colName = el('th', 'axis', `${meta.parameters[1]} →`);
    colName.colSpan = colValues.length;
    over.append(el('th', 'corner'), colName);
    const head = el('tr');
    head.append(el('th', 'corner', `${meta.parameters[0]} ↓`), ...colValues.map((c) => el('th', 'col', c)));
    table.append(caption, over, head);
    for (const r of rowValues) {
      const tr = el('tr');
      tr.append(el('th', '', r));
      for (const c of colValues) {
        const s = cell.get(`${r}|${c}`);
        const td = el('td');
        if (s && s.mean !== null) {
          const f = hi > lo ? (t(s.mean) - lo) / (hi - lo) : 0.5;
          td.style.backgroundColor = heatColor(f);
          td.style.color = f > 0.55 ? '#fff' : '#1d2329';
          td.textContent = fmt(s.mean);
          td.title = `${meta.parameters[0]} = ${r}, ${meta.parameters[1]} = ${c}: mean ${fmt(s.mean)}, 5–95 % ${fmt(s.low)} … ${fmt(s.high)} over ${s.count} runs`;
        } else {
          td.textContent = s?.runs ? '—' : '';
          td.className = 'empty';
        }
        tr.append(td);
      }
      table.append(tr);
    }
    this.heat.replaceChildren(table);
  }

  /** The points: their values, runs finished, mean, 5 % and 95 % of the metric, diverged, not
   * trusted (the run's own verdict, `trusted` false). */
  updateTable(stats) {
    if (this.kind === 'summary') return;
    const meta = this.meta;
    const table = el('table', 'exp-points');
    table.append(el('caption', '', `${this.metric.label} at each point: the mean and the 5–95 % range over the seeds finished`));
    const head = el('tr');
    const params = meta.points ? meta.parameters : ['point'];
    head.append(...params.map((p) => breakable(el('th', 'param'), p)), el('th', '', 'runs'), el('th', '', 'mean'), el('th', '', '5 %'), el('th', '', '95 %'), el('th', '', 'di\u00adverged'), el('th', '', 'un\u00adtrusted')); // soft hyphens: they wrap on a phone
    table.append(head);
    stats.forEach((s, p) => {
      const tr = el('tr');
      if (s.runs === 0) tr.className = 'waiting';
      const values = meta.points ? meta.pointTexts[p] : [String(p)];
      tr.append(...values.map((v) => el('td', 'param', v)), el('td', '', `${s.runs}/${meta.seeds}`), el('td', '', fmt(s.mean)), el('td', '', fmt(s.low)), el('td', '', fmt(s.high)), el('td', '', String(s.diverged)), el('td', '', String(s.untrusted)));
      table.append(tr);
    });
    this.tableBox.replaceChildren(table);
  }

  destroy() {
    this.uplot?.destroy();
    this.uplot = null;
  }
}

/** From light yellow (0) through teal to dark blue (1). */
function heatColor(f) {
  const stops = [[255, 247, 188], [161, 218, 180], [65, 182, 196], [34, 94, 168], [12, 44, 132]];
  const x = Math.min(Math.max(f, 0), 1) * (stops.length - 1);
  const i = Math.min(Math.floor(x), stops.length - 2);
  const t = x - i;
  const c = stops[i].map((a, k) => Math.round(a + (stops[i + 1][k] - a) * t));
  return `rgb(${c[0]}, ${c[1]}, ${c[2]})`;
}

/** The grey of the χ² band of the average NEES (as the live NEES plot's band). */
const CHI2_STROKE = 'rgba(90, 90, 90, 0.9)';
const CHI2_FILL = 'rgba(120, 120, 120, 0.16)';

/**
 * Over frames: the mean of a per-frame column over the seeds of each point (up to
 * MAX_FRAME_LINES points), and the 5–95 % band of the chosen point, from `experimentBand`. For
 * the position NEES also the 95 % χ² band of the chosen point's average over its S runs and the
 * share of frames inside it (`experimentAneesInBand`, the sweep's "ANEES in band"), said in
 * `caption` (and in the figure's data-anees-* attributes, for tests).
 */
export class FrameFigure {
  constructor(area, figure, wasm, caption) {
    this.area = area;
    this.figure = figure;
    this.wasm = wasm;
    this.caption = caption;
    this.uplot = null;
  }

  /** The ANEES line under the plot and the figure's data attributes (none: cleared); `column`: the
   * FRAME_COLUMNS entry of that NEES. */
  showAnees(a, column) {
    const d = this.figure.dataset;
    if (!a) {
      for (const k of ['aneesRuns', 'aneesLow', 'aneesHigh', 'aneesFrames', 'aneesInside', 'aneesShare']) delete d[k];
      if (this.caption) this.caption.textContent = '';
      return;
    }
    Object.assign(d, { aneesRuns: String(a.runs), aneesLow: String(a.low), aneesHigh: String(a.high), aneesFrames: String(a.frames), aneesInside: String(a.inside), aneesShare: String(a.share) });
    if (this.caption) {
      const pct = `${(100 * a.share).toFixed(0)} %`;
      const sweep = column.key === 'nees' ? ' (monoslam sweep\'s table gives the same share)' : '';
      this.caption.textContent = `ANEES in band: the ${column.nees} averaged over the ${plural(a.runs, 'run')} of this point lies inside the grey 95 % band of such a mean, `
        + `[χ²₀.₀₂₅(${a.dof * a.runs}), χ²₀.₉₇₅(${a.dof * a.runs})] / ${a.runs} = [${fmt(a.low)}, ${fmt(a.high)}], on ${pct} of the frames (${a.inside} of ${a.frames}); `
        + `about 95 % for a consistent filter${sweep}.`;
    }
  }

  /** Draws `column` (an entry of FRAME_COLUMNS) for `point` (its index) from the results;
   * `labels`: the points' names. */
  draw(results, column, point, labels) {
    this.uplot?.destroy();
    this.uplot = null;
    this.area.replaceChildren();
    const meta = results.meta;
    const chosen = results.frames[point] ?? [];
    const others = meta.pointCount <= MAX_FRAME_LINES ? [...Array(meta.pointCount).keys()].filter((p) => p !== point && results.frames[p].length > 0) : [];
    this.figure.dataset.runs = String(chosen.length);
    this.showAnees(null);
    if (chosen.length === 0) {
      this.area.append(el('p', 'no-truth', results.done ? 'no run of this point has finished yet' : 'waiting for the first runs…'));
      return;
    }
    const band = (csvs) => this.wasm.experimentBand(csvs, column.key);
    const b = band(chosen);
    // A NEES: the χ² band of the chosen point's average over its runs.
    const anees = column.nees ? this.wasm.experimentAneesInBand(chosen, column.key) : null;
    const tables = [[b.frames, b.mean, b.low, b.high]];
    if (anees) tables.push([b.frames, b.frames.map(() => anees.low), b.frames.map(() => anees.high)]);
    for (const p of others) {
      const o = band(results.frames[p]);
      tables.push([o.frames, o.mean]);
    }
    const logOk = (a) => (column.log ? a.map((v) => (v > 0 ? v : null)) : a);
    const data = uPlot.join(tables).map((a, i) => (i === 0 ? a : logOk(a)));
    this.showAnees(anees, column);
    const chi2Series = anees ? [
      { label: `95 % band of a ${anees.runs}-run mean`, stroke: CHI2_STROKE, width: 1.5, spanGaps: true, points: { show: false } },
      { label: '95 % band, upper end', stroke: CHI2_STROKE, width: 1.5, spanGaps: true, points: { show: false } },
    ] : [];
    const color = PALETTE[point % PALETTE.length];
    const width = Math.max(this.area.clientWidth - 4, 200);
    const opts = {
      width,
      height: 220,
      scales: { x: { time: false }, y: column.log ? { distr: 3, log: 10 } : { auto: true } },
      axes: [
        { font: FONT, size: 36, label: 'frame', labelSize: 14, labelFont: 'bold 12px system-ui, sans-serif' },
        { font: FONT, size: 56, values: numberLabels, ...(column.log ? LOG_AXIS : {}) },
      ],
      legend: { show: true, live: false },
      cursor: { drag: { x: false, y: false } },
      series: [
        { label: 'frame' },
        { label: `${labels[point]} (${plural(chosen.length, 'run')})`, stroke: color, width: 2, spanGaps: true, points: { show: false } },
        { label: '5 %', stroke: color, width: 1, dash: [4, 3], alpha: 0.7, spanGaps: true, points: { show: false } },
        { label: '95 %', stroke: color, width: 1, dash: [4, 3], alpha: 0.7, spanGaps: true, points: { show: false } },
        ...chi2Series,
        ...others.map((p) => ({ label: labels[p], stroke: PALETTE[p % PALETTE.length], width: 1, alpha: 0.75, spanGaps: true, points: { show: false } })),
      ],
      bands: [{ series: [3, 2], fill: hexAlpha(color, 0.15) }, ...(anees ? [{ series: [5, 4], fill: CHI2_FILL }] : [])],
    };
    this.uplot = new uPlot(opts, data, this.area);
    if (anees) {
      // One legend entry for the χ² band: its upper edge is left out.
      const items = this.uplot.root.querySelectorAll('.u-legend .u-series');
      const item = items[items.length - (opts.series.length - 1) + 4];
      if (item) item.style.display = 'none';
    }
    const chi2Text = anees ? `; grey: the 95 % χ² band of a ${anees.runs}-run mean NEES, ${fmt(anees.low)} to ${fmt(anees.high)}, the chosen point's mean inside it on ${(100 * anees.share).toFixed(0)} % of the frames` : '';
    nameCanvas(this.uplot, `plot: ${column.label ?? column.key} per frame, ${labels[point]}`, `the mean over the seeds of each point, frame by frame; the chosen point with its 5–95 % band${chi2Text}`);
  }

  destroy() {
    this.uplot?.destroy();
    this.uplot = null;
  }
}

function hexAlpha(hex, a) {
  const n = parseInt(hex.slice(1), 16);
  return `rgba(${n >> 16}, ${(n >> 8) & 255}, ${n & 255}, ${a})`;
}
