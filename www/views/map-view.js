// The reconstruction seen from above and from the side: true and estimated trajectories, true
// points, the estimated map with its projected 2-σ ellipses, and the current camera.

import { prepare, MIN_DRAW_PX, marker, strokeEllipse, legend, legendLineCount, LEGEND_LINE } from './canvas.js';
import { dot, ellipseFromCovariance, projectCovariance, rotate } from '../model/geometry.js';
import { RUN_COLOURS } from '../model/compare.js';

export const COLORS = {
  grid: '#e6e9ed',
  gridText: '#8a939c',
  text: '#1d2329',
  truthPoint: '#b7bec6',
  truthPath: '#d62728',
  truthFuture: 'rgba(214, 39, 40, 0.22)',
  estimatePath: '#1f5fd6',
  xyz: '#1f5fd6',
  xyzEllipse: 'rgba(31, 95, 214, 0.55)',
  inverseDepth: '#e07b00',
  inverseDepthEllipse: 'rgba(224, 123, 0, 0.45)',
  retired: 'rgba(31, 95, 214, 0.28)',
  comparePath: RUN_COLOURS[1],
  ray: '#1a9850',
};

/** View planes by the world's up axis: `right` and `up` are the screen axes in world coordinates
 * (x always to the right; the top view looks down the up axis, the side view along the horizontal). */
export const VIEW_PRESETS = {
  z: {
    label: 'z up (scene)',
    top: { right: [1, 0, 0], up: [0, 1, 0], names: ['x', 'y'] },
    side: { right: [1, 0, 0], up: [0, 0, 1], names: ['x', 'z'] },
  },
  '-y': {
    label: '−y up (camera frame)',
    top: { right: [1, 0, 0], up: [0, 0, 1], names: ['x', 'z'] },
    side: { right: [1, 0, 0], up: [0, -1, 0], names: ['x', '−y'] },
  },
};

const LEGEND = [
  { shape: 'line', color: COLORS.truthPath, label: 'true path' },
  { shape: 'line', color: COLORS.estimatePath, label: 'estimate' },
  { shape: 'dot', color: COLORS.truthPoint, label: 'true points' },
  { shape: 'dot', color: COLORS.xyz, label: 'map, XYZ' },
  { shape: 'diamond', color: COLORS.inverseDepth, label: 'map, inv. depth' },
  { shape: 'ellipse', color: COLORS.xyz, label: '2σ' },
  { shape: 'dot', color: COLORS.retired, label: 'deleted' },
];

/** The legend of `data`: with a second run (`data.compare`), the two estimates by their labels. */
function legendOf(data) {
  if (!data.compare) return LEGEND;
  const items = LEGEND.map((item) => (item.label === 'estimate' ? { ...item, label: data.compare.labels[0] } : item));
  items.splice(2, 0, { shape: 'line', color: COLORS.comparePath, label: data.compare.labels[1] });
  return items;
}

const TITLE_HEIGHT = 20;
/** A canvas smaller than this (CSS px) is not drawn on. */
const MIN_SIZE = 40;
const MARGIN = 8;
/** Grid lines are at least this far apart (CSS px), and at most this many per axis. */
const MIN_GRID_PX = 8;
const MAX_GRID_LINES = 200;
/** The view is refitted when the bounds it should show differ from the shown ones by more than
 * this fraction of their size; in between, the view (and its cached background) stays put. */
const REFIT = 0.04;

export class MapView {
  constructor(canvas, title, withLegend) {
    this.canvas = canvas;
    this.title = title;
    this.withLegend = withLegend;
    this.plane = null;
    this.reset();
    canvas.pointAt = (id) => this.pointAt(id); // for the tests: where a map point is drawn
  }

  setPlane(plane) {
    this.plane = plane;
    this.reset();
  }

  /** Forget the bounds and the cached background: the next draw fits afresh. */
  reset() {
    this.bounds = null; // shown [xmin, xmax, ymin, ymax] in plane coordinates
    this.background = null; // {canvas, key}: grid, true points, the whole true path, labels
    this.truthBox = undefined; // cached bounds of the truth, per truth data
    this.truthKey = null;
  }

  /** Plane coordinates of a world point. */
  project(p) {
    return [dot(p, this.plane.right), dot(p, this.plane.up)];
  }

  /**
   * Draws `data`: {truthPath: [[x,y,z]] (whole run), truthIndex (how much of it is past),
   * estimatePath, truthPoints: [[id,x,y,z]], map (current map points), retired, camera
   * (intrinsics), estimatePose, truthPose ({position, rotation}), compare (a second run: {path,
   * pose, labels: both runs' names}, or null) }.
   */
  draw(data) {
    const { ctx, width, height, drawable } = prepare(this.canvas);
    if (!drawable || width < MIN_SIZE || height < MIN_SIZE) return; // no room (a hidden or squeezed canvas)
    this.header = TITLE_HEIGHT + (this.withLegend ? legendLineCount(ctx, legendOf(data), width - 16) * LEGEND_LINE + 2 : 0);
    if (height - this.header - 2 * MARGIN < MIN_SIZE / 2) return;
    const target = this.targetBounds(data);
    if (!this.bounds || differs(this.bounds, target, REFIT)) this.bounds = target;
    const [x0, x1, y0, y1] = this.bounds;
    const areaW = width - 2 * MARGIN;
    const areaH = height - this.header - 2 * MARGIN;
    // The same scale s on both axes (pixels per world unit), centred.
    const s = Math.min(areaW / (x1 - x0), areaH / (y1 - y0));
    const cx = MARGIN + areaW / 2 - s * (x0 + x1) / 2;
    const cy = this.header + MARGIN + areaH / 2 + s * (y0 + y1) / 2;
    const toCanvas = (p) => {
      const [a, b] = this.project(p);
      return [cx + s * a, cy - s * b];
    };
    const view = { ctx, s, cx, cy, toCanvas, width, height };

    if (!(s > 0 && Number.isFinite(s))) return; // bounds of no size: nothing to fit
    const key = [width, height, this.header, this.canvas.width, this.canvas.height, x0, x1, y0, y1, data.truthPath?.length, data.truthPoints?.length, data.compare?.labels.join('|')].join();
    if (this.background?.key !== key) this.background = { key, canvas: this.drawBackground(view, data) };
    if (this.background.canvas.width < MIN_DRAW_PX || this.background.canvas.height < MIN_DRAW_PX) return;
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.drawImage(this.background.canvas, 0, 0);
    const dpr = this.canvas.width / width;
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);

    ctx.save();
    ctx.beginPath();
    ctx.rect(0, this.header, width, height - this.header);
    ctx.clip();
    drawDots(view, (data.retired ?? []).map((p) => p.position).filter(Boolean), 1.6, COLORS.retired);
    if (data.truthPath) drawPath(view, data.truthPath.slice(0, data.truthIndex + 1), COLORS.truthPath, 1.6);
    // How much of the true path is drawn (its poses so far), for the tests.
    const truthShown = String(data.truthPath ? data.truthIndex + 1 : 0);
    if (this.canvas.dataset.truthPath !== truthShown) this.canvas.dataset.truthPath = truthShown;
    if (data.compare) drawPath(view, data.compare.path, COLORS.comparePath, 1.6);
    drawPath(view, data.estimatePath, COLORS.estimatePath, 1.6);
    // The poses of the paths drawn, the estimate's and the second run's when comparing ("300,300"), as the 3-D view says them.
    const paths = [data.estimatePath?.length ?? 0, ...(data.compare ? [data.compare.path?.length ?? 0] : [])].join(',');
    if (this.canvas.dataset.paths !== paths) this.canvas.dataset.paths = paths;
    for (const p of data.map ?? []) this.drawMapPoint(view, p);
    this.drawn = { toCanvas, map: data.map ?? [] }; // for a click to find its map point (pick)
    for (const r of data.rays ?? []) drawRay(view, r);
    const ringed = data.highlight == null ? null : (data.map ?? []).find((p) => p.id === data.highlight);
    if (ringed?.position) {
      const [x, y] = view.toCanvas(ringed.position);
      ctx.strokeStyle = COLORS.text;
      ctx.lineWidth = 1.5;
      ctx.beginPath();
      ctx.arc(x, y, 7, 0, 2 * Math.PI);
      ctx.stroke();
    }
    if (data.compare?.pose) drawCamera(view, data.compare.pose, data.camera, COLORS.comparePath, this.cameraSize());
    if (data.truthPose) drawCamera(view, data.truthPose, data.camera, COLORS.truthPath, this.cameraSize());
    if (data.estimatePose) drawCamera(view, data.estimatePose, data.camera, COLORS.estimatePath, this.cameraSize());
    ctx.restore();
  }

  /** Where map point `id` was last drawn, [x, y] in CSS px of the canvas (null if it was not). */
  pointAt(id) {
    const p = this.drawn?.map.find((q) => q.id === id && q.position);
    return p ? this.drawn.toCanvas(p.position) : null;
  }

  /** The id of the map point drawn nearest (`x`, `y`) (CSS px in the canvas), within `radius`;
   * null if none is. */
  pick(x, y, radius) {
    let best = null;
    for (const p of this.drawn?.map ?? []) {
      if (!p.position) continue;
      const [px, py] = this.drawn.toCanvas(p.position);
      const d = Math.hypot(px - x, py - y);
      if (d < radius && (!best || d < best.d)) best = { d, id: p.id };
    }
    return best?.id ?? null;
  }

  /** What does not change from frame to frame, drawn once per fit into an offscreen canvas. */
  drawBackground(view, data) {
    const canvas = document.createElement('canvas');
    canvas.width = this.canvas.width;
    canvas.height = this.canvas.height;
    const ctx = canvas.getContext('2d');
    const dpr = canvas.width / view.width;
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    const v = { ...view, ctx };
    ctx.fillStyle = '#fff';
    ctx.fillRect(0, 0, view.width, view.height);
    ctx.save();
    ctx.beginPath();
    ctx.rect(0, this.header, view.width, view.height - this.header);
    ctx.clip();
    const step = this.drawGrid(v);
    drawDots(v, (data.truthPoints ?? []).map(([, x, y, z]) => [x, y, z]), 1.4, COLORS.truthPoint);
    if (data.truthPath) drawPath(v, data.truthPath, COLORS.truthFuture, 1);
    ctx.restore();

    ctx.font = 'bold 13px system-ui, sans-serif';
    ctx.textBaseline = 'middle';
    ctx.fillStyle = COLORS.text;
    const label = `${this.title} (${this.plane.names[0]} →, ${this.plane.names[1]} ↑${step ? `; grid ${formatTick(step)}` : ''})`;
    ctx.fillText(label, 4, TITLE_HEIGHT / 2);
    if (this.withLegend) legend(ctx, legendOf(data), 8, TITLE_HEIGHT + LEGEND_LINE / 2, COLORS.text, view.width - 16);
    return canvas;
  }

  /** Size of the drawn camera frustum, in world units: 4 % of the view's larger extent. */
  cameraSize() {
    const [x0, x1, y0, y1] = this.bounds;
    return 0.04 * Math.max(x1 - x0, y1 - y0);
  }

  drawMapPoint(view, p) {
    if (!p.position) return;
    const [x, y] = view.toCanvas(p.position);
    const xyz = p.kind === 'xyz';
    if (p.covariance) {
      // Plane covariance M P Mᵀ in world units², then to canvas: x scales by s, y by −s (the
      // screen's y points down), so a → s²a, b → −s²b, d → s²d.
      const [a, b, d] = projectCovariance(p.covariance, this.plane.right, this.plane.up);
      const s2 = view.s * view.s;
      const e = ellipseFromCovariance(a * s2, -b * s2, d * s2, 2);
      // An ellipse much larger than the view is a band across it: leave it out, the marker says where.
      if (e && e.rx < 2 * Math.max(view.width, view.height)) {
        strokeEllipse(view.ctx, x, y, e, xyz ? COLORS.xyzEllipse : COLORS.inverseDepthEllipse, xyz ? null : [3, 3]);
      }
    }
    if (xyz) marker(view.ctx, 'dot', x, y, 2.2, COLORS.xyz);
    else marker(view.ctx, 'diamond', x, y, 3.2, COLORS.inverseDepth);
  }

  /** A grid at a round step with its values along the left and bottom edges; returns the step
   * (null, and no grid, when the view has no usable scale). The step is at least MIN_GRID_PX on
   * screen, and a step that would still give more than MAX_GRID_LINES lines draws none: the loops
   * below always end, whatever the canvas's size. */
  drawGrid(view) {
    const { ctx, s, cx, cy, width, height } = view;
    const step = niceStep(Math.max(Math.max(width, height) / s / 10, MIN_GRID_PX / s));
    if (!(step > 0 && Number.isFinite(step))) return null;
    ctx.strokeStyle = COLORS.grid;
    ctx.lineWidth = 1;
    ctx.fillStyle = COLORS.gridText;
    ctx.font = '10px system-ui, sans-serif';
    ctx.textBaseline = 'bottom';
    ctx.beginPath();
    const a0 = Math.ceil((0 - cx) / s / step);
    const a1 = Math.floor((width - cx) / s / step);
    const b0 = Math.ceil((cy - height) / s / step);
    const b1 = Math.floor((cy - this.header) / s / step);
    if (!(a1 - a0 <= MAX_GRID_LINES && b1 - b0 <= MAX_GRID_LINES)) return null;
    for (let i = a0; i <= a1; i++) {
      const x = Math.round(cx + i * step * s) + 0.5;
      ctx.moveTo(x, this.header);
      ctx.lineTo(x, height);
      ctx.fillText(formatTick(i * step), x + 2, height - 1);
    }
    for (let j = b0; j <= b1; j++) {
      const y = Math.round(cy - j * step * s) + 0.5;
      ctx.moveTo(0, y);
      ctx.lineTo(width, y);
      ctx.fillText(formatTick(j * step), 2, y - 1);
    }
    ctx.stroke();
    return step;
  }

  /**
   * The bounds to fit, in plane coordinates, padded by 8 %. With the truth: the true path and
   * the true points near it, and the estimated path. Without: the estimated path and the map
   * points near it — XYZ ones, or while there are none the inverse-depth ones. "Near" is
   * within max(3 × the path's extent, 2 × the points' median distance) of the path's centre,
   * so that a far-away cluster or a feature at ρ ≈ 0 does not shrink the view to a dot.
   */
  targetBounds(data) {
    let box;
    if (data.truthPath || data.truthPoints) {
      const key = [data.truthPath, data.truthPoints];
      if (!this.truthKey || this.truthKey[0] !== key[0] || this.truthKey[1] !== key[1]) {
        this.truthKey = key;
        const path = (data.truthPath ?? []).map((p) => this.project(p));
        const points = (data.truthPoints ?? []).map(([, x, y, z]) => this.project([x, y, z]));
        this.truthBox = nearBox(path, points);
      }
      box = union(this.truthBox, boxOf([...(data.estimatePath ?? []), ...(data.compare?.path ?? [])].map((p) => this.project(p))));
    } else {
      const mapped = [...(data.map ?? []), ...(data.retired ?? [])].filter((p) => p.position);
      const xyz = mapped.filter((p) => p.kind === 'xyz');
      const points = (xyz.length >= 5 ? xyz : mapped).map((p) => this.project(p.position));
      box = nearBox((data.estimatePath ?? []).map((p) => this.project(p)), points);
    }
    box = box ?? [-1, 1, -1, 1];
    const w = Math.max(box[1] - box[0], 1e-3);
    const h = Math.max(box[3] - box[2], 1e-3);
    const pad = 0.08 * Math.max(w, h);
    return [box[0] - pad, box[1] + pad, box[2] - pad, box[3] + pad];
  }
}

/** The box of `path` and of the `points` near it (see `targetBounds`). */
function nearBox(path, points) {
  const box = boxOf(path);
  const centre = box ? [(box[0] + box[1]) / 2, (box[2] + box[3]) / 2] : [0, 0];
  const extent = box ? Math.max(box[1] - box[0], box[3] - box[2]) : 0;
  const distances = points.map((q) => Math.max(Math.abs(q[0] - centre[0]), Math.abs(q[1] - centre[1])));
  const cap = Math.max(3 * extent, 2 * median(distances));
  return union(box, boxOf(points.filter((_, i) => distances[i] <= cap)));
}

/** Whether two boxes differ by more than `fraction` of the first's size. */
function differs(a, b, fraction) {
  const size = Math.max(a[1] - a[0], a[3] - a[2]);
  return a.some((v, i) => Math.abs(v - b[i]) > fraction * size);
}

/** Small squares at world points, in one path. */
function drawDots(view, points, r, color) {
  const { ctx } = view;
  ctx.beginPath();
  for (const p of points) {
    const [x, y] = view.toCanvas(p);
    ctx.rect(x - r, y - r, 2 * r, 2 * r);
  }
  ctx.fillStyle = color;
  ctx.fill();
}

function drawPath(view, path, color, lineWidth) {
  if (!path || path.length < 2) return;
  const { ctx } = view;
  ctx.beginPath();
  path.forEach((p, i) => {
    const [x, y] = view.toCanvas(p);
    if (i === 0) ctx.moveTo(x, y);
    else ctx.lineTo(x, y);
  });
  ctx.strokeStyle = color;
  ctx.lineWidth = lineWidth;
  ctx.lineJoin = 'round';
  ctx.stroke();
}

/** The camera as a frustum: its centre joined to the image corners back-projected to `depth`
 * (world_from_camera rotation of ((u − cx)/fx, (v − cy)/fy, 1) · depth). */
function drawCamera(view, pose, camera, color, depth) {
  const { ctx } = view;
  const corners = [[0, 0], [camera.width, 0], [camera.width, camera.height], [0, camera.height]].map(([u, v]) => {
    const ray = [((u - camera.cx) / camera.fx) * depth, ((v - camera.cy) / camera.fy) * depth, depth];
    const r = rotate(pose.rotation, ray);
    return view.toCanvas([pose.position[0] + r[0], pose.position[1] + r[1], pose.position[2] + r[2]]);
  });
  const [ox, oy] = view.toCanvas(pose.position);
  ctx.beginPath();
  for (const [x, y] of corners) {
    ctx.moveTo(ox, oy);
    ctx.lineTo(x, y);
  }
  corners.forEach(([x, y], i) => (i === 0 ? ctx.moveTo(x, y) : ctx.lineTo(x, y)));
  ctx.closePath();
  ctx.strokeStyle = color;
  ctx.lineWidth = 1.5;
  ctx.stroke();
  marker(ctx, 'dot', ox, oy, 3, color);
}

/** 1, 2 or 5 times a power of ten, at least `raw` (NaN unless `raw` is finite and positive). */
function niceStep(raw) {
  if (!(raw > 0 && Number.isFinite(raw))) return NaN;
  const p = 10 ** Math.floor(Math.log10(raw));
  for (const m of [1, 2, 5, 10]) if (m * p >= raw) return m * p;
  return 10 * p;
}

function formatTick(v) {
  return String(Math.round(v * 1000) / 1000);
}

function boxOf(points) {
  if (points.length === 0) return null;
  const box = [Infinity, -Infinity, Infinity, -Infinity];
  for (const [a, b] of points) {
    box[0] = Math.min(box[0], a);
    box[1] = Math.max(box[1], a);
    box[2] = Math.min(box[2], b);
    box[3] = Math.max(box[3], b);
  }
  return box;
}

function union(a, b) {
  if (!a) return b;
  if (!b) return a;
  return [Math.min(a[0], b[0]), Math.max(a[1], b[1]), Math.min(a[2], b[2]), Math.max(a[3], b[3])];
}

function median(values) {
  if (values.length === 0) return 0;
  const v = [...values].sort((x, y) => x - y);
  return v[Math.floor(v.length / 2)];
}

/** A new feature's ray over its 95 % depth interval (a step's map stage), dashed where it is open
 * beyond. */
function drawRay(view, { from, to, open }) {
  const { ctx } = view;
  const [x0, y0] = view.toCanvas(from);
  const [x1, y1] = view.toCanvas(to);
  ctx.save();
  ctx.strokeStyle = COLORS.ray;
  ctx.lineWidth = 1.2;
  if (open) ctx.setLineDash([4, 3]);
  ctx.beginPath();
  ctx.moveTo(x0, y0);
  ctx.lineTo(x1, y1);
  ctx.stroke();
  ctx.restore();
}
