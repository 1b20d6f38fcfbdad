// A feature's life (the Worker's `featureLife`: its estimates' values over the kept frames) and the
// state with its covariance (`stateNow`: the layout and the correlations' magnitudes): the
// feature's ρ with ±2σ_ρ, its linearity index against the conversion threshold (and the frame it
// became XYZ), its observations' χ² against the gate with the rejected ones marked; the state's
// layout in words and a heat map of |correlation|. Draws what it is given; judges nothing.

import uPlot from '../vendor/uplot/uPlot.esm.js';
import { nameCanvas } from './plots.js';

const HEIGHT = 130;
const COLOURS = { rho: '#0072b2', band: 'rgba(0, 114, 178, 0.15)', linearity: '#e69f00', threshold: '#000000', chi2: '#009e73', gate: '#000000', rejected: '#d55e00', conversion: 'rgba(29, 35, 41, 0.6)' };

/** The statuses of a rejected observation. */
const REJECTED = new Set(['rejected_by_gate', 'rejected_by_ransac']);

export class FeatureLifeView {
  /** `box`: the element the plots go in; `summary`: the line above them. */
  constructor(box, summary) {
    this.box = box;
    this.summaryElement = summary;
    this.plots = [];
  }

  clear(text) {
    for (const p of this.plots) p.destroy();
    this.plots = [];
    this.box.replaceChildren();
    this.summaryElement.textContent = text;
    this.box.dataset.feature = '';
  }

  /** Draws `life` (the Worker's); `threshold`: the filter's linearity threshold; `gate`: its χ²
   * gate (null: none). */
  draw(life, { threshold, gate }) {
    for (const p of this.plots) p.destroy();
    this.plots = [];
    this.box.replaceChildren();
    const n = life.frame.length;
    this.box.dataset.feature = String(life.feature);
    if (!n) {
      this.summaryElement.textContent = `Feature ${life.feature} is not in the frames kept (it may not have been seen yet).`;
      return;
    }
    const rho = life.y.map((y) => y?.[5] ?? null);
    const low = rho.map((r, i) => (r == null ? null : r - 2 * life.inverseDepthStd[i]));
    const high = rho.map((r, i) => (r == null ? null : r + 2 * life.inverseDepthStd[i]));
    const conversion = life.kind.findIndex((k, i) => k === 'xyz' && i > 0 && life.kind[i - 1] === 'inverse_depth');
    const rejected = life.chi2.map((c, i) => (REJECTED.has(life.status[i]) ? c : null));
    this.summaryElement.textContent = describe(life, conversion, threshold);
    this.box.dataset.conversion = conversion >= 0 ? String(life.frame[conversion]) : '';
    this.box.dataset.rejected = String(rejected.filter((c) => c != null).length);
    const marker = conversion >= 0 ? life.frame[conversion] : null;
    this.plots.push(this.plot(`feature ${life.feature}: ρ ± 2σ_ρ (1/m)`, 'its inverse depth ρ while in inverse depth, with ±2σ_ρ (the σ the conversion tests); the line marks its conversion to XYZ', life.frame, [
      { label: 'ρ', stroke: COLOURS.rho, values: rho },
      { label: '−2σ', stroke: COLOURS.band, values: low, legend: false },
      { label: '+2σ', stroke: COLOURS.band, values: high, legend: false },
    ], { bands: [{ series: [3, 2], fill: COLOURS.band }], marker }));
    this.plots.push(this.plot('linearity index L (log)', `L = 4 σ_d |cos α| / d against the camera each frame; converted to XYZ once it is below the threshold ${threshold}`, life.frame, [
      { label: 'L', stroke: COLOURS.linearity, values: life.linearity.map((v) => (v > 0 && Number.isFinite(v) ? v : null)) },
      { label: `threshold ${threshold}`, stroke: COLOURS.threshold, dash: [5, 3], values: life.frame.map(() => threshold) },
    ], { log: true, marker }));
    const chi2 = [
      { label: 'χ² of its innovation', stroke: COLOURS.chi2, values: life.chi2.map((v) => (v > 0 ? v : null)) },
      { label: 'rejected', stroke: COLOURS.rejected, points: true, values: rejected.map((v) => (v > 0 ? v : null)) },
    ];
    if (gate != null) chi2.push({ label: `gate ${gate}`, stroke: COLOURS.gate, dash: [5, 3], values: life.frame.map(() => gate) });
    this.plots.push(this.plot('its measurements: νᵀ S⁻¹ ν (log)', 'each frame\'s χ² of the feature\'s innovation (2 dof) against the gate; the red points are rejected measurements (by the gate or RANSAC)', life.frame, chi2, { log: true, marker }));
  }

  plot(title, hint, frames, series, { bands = [], log = false, marker = null } = {}) {
    const box = document.createElement('figure');
    box.className = 'plot feature-plot';
    const caption = document.createElement('figcaption');
    caption.textContent = title;
    box.append(caption);
    this.box.append(box);
    const width = Math.max(box.clientWidth - 4, 200);
    const opts = {
      width, height: HEIGHT, legend: { show: true },
      scales: { x: { time: false }, y: log ? { distr: 3 } : {} },
      axes: [{ size: 30 }, { size: 56 }],
      series: [{ label: 'frame' }, ...series.map((s) => ({
        label: s.label, stroke: s.stroke, width: s.width ?? 1.5, dash: s.dash, show: true,
        points: s.points ? { show: true, size: 6, stroke: s.stroke, fill: s.stroke } : { show: false },
        paths: s.points ? () => null : undefined,
      }))],
      bands,
      hooks: marker == null ? {} : { draw: [(u) => drawMarker(u, marker)] },
    };
    const u = new uPlot(opts, [frames, ...series.map((s) => s.values)], box);
    nameCanvas(u, `plot: ${title}, over frames`, hint);
    box.dataset.series = series.filter((s) => s.legend !== false).map((s) => s.label).join('|');
    series.forEach((s, i) => {
      if (s.legend === false) u.root.querySelectorAll('.u-legend .u-series')[i + 1]?.style.setProperty('display', 'none');
    });
    return u;
  }

  fit() {
    for (const u of this.plots) {
      const width = Math.max(u.root.parentElement.clientWidth - 4, 200);
      if (Math.abs(width - u.width) >= 1) u.setSize({ width, height: HEIGHT });
    }
  }
}

/** A vertical line at frame `frame` (the conversion). */
function drawMarker(u, frame) {
  const x = u.valToPos(frame, 'x', true);
  const { ctx } = u;
  ctx.save();
  ctx.strokeStyle = COLOURS.conversion;
  ctx.setLineDash([3, 3]);
  ctx.beginPath();
  ctx.moveTo(x, u.bbox.top);
  ctx.lineTo(x, u.bbox.top + u.bbox.height);
  ctx.stroke();
  ctx.restore();
}

const fmt = (v, d = 3) => (v == null || !Number.isFinite(v) ? '—' : Number(v).toPrecision(d));

/** The feature's life in a sentence or two. */
function describe(life, conversion, threshold) {
  const n = life.frame.length;
  const first = life.frame[0];
  const inState = life.kind.filter(Boolean).length;
  const observed = life.status.filter((s) => s && s !== 'ignored').length;
  const measured = life.status.filter((s) => s === 'accepted').length;
  const byGate = life.status.filter((s) => s === 'rejected_by_gate').length;
  const byRansac = life.status.filter((s) => s === 'rejected_by_ransac').length;
  const lastKind = life.kind[n - 1];
  let lastIn = n - 1;
  while (lastIn >= 0 && life.kind[lastIn] === null) lastIn -= 1;
  const parts = [`Feature ${life.feature}: first seen at frame ${first}, in the state in ${inState} of the ${n} frames since (kept frames)`];
  const start = life.y.find(Boolean);
  if (start) parts.push(`initialised as (x, y, z, θ, φ, ρ) = (${start.map((v) => fmt(v)).join(', ')})`);
  if (conversion >= 0) parts.push(`converted to XYZ at frame ${life.frame[conversion]} (L ${fmt(life.linearity[conversion - 1])} the frame before, threshold ${threshold})`);
  else if (lastKind === 'inverse_depth') parts.push(`still in inverse depth (L ${fmt(life.linearity[n - 1])}, threshold ${threshold})`);
  const now = life.position[n - 1];
  if (lastKind === 'xyz' && now) parts.push(`now at (${now.map((v) => fmt(v)).join(', ')}) m`);
  if (lastKind === null && lastIn >= 0) parts.push(`deleted after frame ${life.frame[lastIn]}${lastIn < n - 1 ? ' (seen again later, not taken back)' : ''}`);
  parts.push(`observed in ${observed} frames, measured in ${measured}, rejected ${byGate} by the gate and ${byRansac} by RANSAC`);
  return `${parts.join('; ')}.`;
}

/** The state's layout in words: "13 + 6 × 21 + 3 × 14 = 181 entries". */
export function layoutText(layout) {
  const inverse = layout.features.filter((f) => f.kind === 'inverse_depth').length;
  const xyz = layout.features.length - inverse;
  return `${layout.dim} entries: the camera's 13 (r 3, q 4, v 3, ω 3) + 6 × ${inverse} inverse-depth features + 3 × ${xyz} XYZ features.`;
}

/** Draws the |correlation| heat map (n×n, row-major) on `canvas`, white 0 to black 1, the
 * camera's block and each feature's outlined. */
export function drawCorrelations(canvas, layout, correlations) {
  const n = layout.dim;
  const css = Math.max(Math.min(canvas.parentElement.clientWidth - 8, 520), 120);
  const dpr = window.devicePixelRatio || 1;
  canvas.style.width = `${css}px`;
  canvas.style.height = `${css}px`;
  canvas.width = Math.round(css * dpr);
  canvas.height = Math.round(css * dpr);
  const image = new ImageData(n, n);
  for (let i = 0; i < n * n; i++) {
    const v = 255 - Math.round(255 * correlations[i]);
    image.data[4 * i] = v;
    image.data[4 * i + 1] = v;
    image.data[4 * i + 2] = Math.min(255, v + 40);
    image.data[4 * i + 3] = 255;
  }
  const source = document.createElement('canvas');
  source.width = n;
  source.height = n;
  source.getContext('2d').putImageData(image, 0, 0);
  const ctx = canvas.getContext('2d');
  ctx.imageSmoothingEnabled = false;
  ctx.drawImage(source, 0, 0, canvas.width, canvas.height);
  const s = canvas.width / n;
  ctx.strokeStyle = 'rgba(213, 94, 0, 0.9)';
  ctx.lineWidth = Math.max(1, dpr);
  ctx.strokeRect(0, 0, 13 * s, 13 * s);
  ctx.strokeStyle = 'rgba(0, 114, 178, 0.35)';
  for (const f of layout.features) {
    const dim = f.kind === 'xyz' ? 3 : 6;
    ctx.strokeRect(f.offset * s, f.offset * s, dim * s, dim * s);
  }
  canvas.dataset.dim = String(n);
}
