// The robot's-eye view: the image rectangle, the frame's observations, the filter's predictions
// with their 2-σ innovation ellipses, the observations rejected by the gate and by RANSAC (apart),
// and newly initialised features.

import { prepare, legend, legendLineCount, LEGEND_LINE } from './canvas.js';
import { ellipseFromCovariance } from '../model/geometry.js';

export const COLORS = {
  background: '#15191e',
  frame: '#8a96a3',
  text: '#1d2329',
  ignored: '#77828e',
  measured: '#ffd24a',
  predicted: '#4fc3f7',
  rejected: '#ff5a5a',
  ransac: '#ff9a1f',
  initialised: '#5ee08a',
  unpredictable: '#d88cff',
  highlight: '#ffffff',
};

const LEGEND = [
  { shape: 'dot', color: COLORS.measured, label: 'measured' },
  { shape: 'cross', color: COLORS.predicted, label: 'predicted' },
  { shape: 'ellipse', color: COLORS.predicted, label: '2σ of S' },
  { shape: 'x', color: COLORS.rejected, label: 'rejected by the gate' },
  { shape: 'ring', color: COLORS.ransac, label: 'rejected by RANSAC' },
  { shape: 'square', color: COLORS.initialised, label: 'initialised' },
  { shape: 'x', color: COLORS.unpredictable, label: 'unpredictable' },
  { shape: 'dot', color: COLORS.ignored, label: 'not in the state' },
];

/** The height of a caption line (CSS px). */
const CAPTION_LINE = 18;
/** A canvas smaller than this (CSS px) is not drawn on. */
const MIN_SIZE = 40;

/** Draws the camera view of `estimate` (or an empty image before the first frame);
 * `frame` (an ImageBitmap or canvas, or null): the camera's image, drawn dimmed under the tracks;
 * `highlight`: the id of a feature to ring (the one followed). */
export function drawCameraView(canvas, camera, estimate, caption, frame = null, highlight = null) {
  const { ctx, width, height, drawable } = prepare(canvas);
  if (!drawable || width < MIN_SIZE || height < MIN_SIZE) return; // no room (a hidden or squeezed canvas)
  const legendHeight = legendLineCount(ctx, LEGEND, width - 20) * LEGEND_LINE + 10;
  const captionLines = captionLayout(ctx, caption, width);
  const captionHeight = CAPTION_LINE * captionLines.length + 4;
  // The image rectangle, scaled uniformly to fit between the caption and the legend.
  const availableH = height - legendHeight - captionHeight;
  if (availableH < MIN_SIZE / 2) return;
  const scale = Math.min((width - 4) / camera.width, (availableH - 4) / camera.height);
  const image = {
    x: (width - camera.width * scale) / 2,
    y: captionHeight + (availableH - camera.height * scale) / 2,
    w: camera.width * scale,
    h: camera.height * scale,
  };
  ctx.fillStyle = '#fff';
  ctx.fillRect(0, 0, width, height);
  drawCaption(ctx, captionLines);
  ctx.fillStyle = COLORS.background;
  ctx.fillRect(image.x, image.y, image.w, image.h);
  if (frame) {
    ctx.drawImage(frame, image.x, image.y, image.w, image.h);
    ctx.fillStyle = 'rgba(10, 14, 18, 0.35)'; // dimmed, so that the marks stand out
    ctx.fillRect(image.x, image.y, image.w, image.h);
  }
  ctx.save();
  ctx.beginPath();
  ctx.rect(image.x, image.y, image.w, image.h);
  ctx.clip();
  const toCanvas = ([u, v]) => [image.x + u * scale, image.y + v * scale];
  canvas.imageRect = { x: image.x, y: image.y, scale }; // for a click to find its pixel (app/inspect.js)
  if (estimate) drawMeasurements(ctx, estimate.measurements, toCanvas, scale);
  const ringed = estimate?.highlight ?? highlight;
  if (estimate && ringed != null) drawHighlight(ctx, estimate.measurements.find((m) => m.feature === ringed), toCanvas);
  ctx.restore();
  ctx.strokeStyle = COLORS.frame;
  ctx.lineWidth = 1;
  ctx.strokeRect(image.x, image.y, image.w, image.h);
  legend(ctx, LEGEND, 10, height - legendHeight + 5 + LEGEND_LINE / 2, COLORS.text, width - 20);
}

const TITLE_FONT = 'bold 13px system-ui, sans-serif';
const DETAILS_FONT = '12px system-ui, sans-serif';

/** "Title · details" laid out in `width`: the title in bold, the details after it on the same
 * line when they fit, else on lines of their own, broken at " · " (a part too long for a line
 * is cut with "…"). [{x, text, font}] per line. */
function captionLayout(ctx, [title, details], width) {
  ctx.font = TITLE_FONT;
  const x = 4 + ctx.measureText(title).width + 10;
  ctx.font = DETAILS_FONT;
  const room = width - 8;
  if (x + ctx.measureText(details).width <= width - 4) return [[{ x: 4, text: title, font: TITLE_FONT }, { x, text: details, font: DETAILS_FONT }]];
  const lines = [[{ x: 4, text: title, font: TITLE_FONT }]];
  let line = '';
  for (const part of details.split(' · ')) {
    const joined = line ? `${line} · ${part}` : part;
    if (!line || ctx.measureText(joined).width <= room) {
      line = joined;
      continue;
    }
    lines.push([{ x: 4, text: cut(ctx, line, room), font: DETAILS_FONT }]);
    line = part;
  }
  if (line) lines.push([{ x: 4, text: cut(ctx, line, room), font: DETAILS_FONT }]);
  return lines;
}

/** `text` cut with "…" to `room` px in the context's font. */
function cut(ctx, text, room) {
  if (ctx.measureText(text).width <= room) return text;
  let n = text.length;
  while (n > 0 && ctx.measureText(`${text.slice(0, n)}…`).width > room) n -= 1;
  return `${text.slice(0, n)}…`;
}

function drawCaption(ctx, lines) {
  ctx.textBaseline = 'middle';
  ctx.fillStyle = COLORS.text;
  lines.forEach((line, i) => {
    for (const { x, text, font } of line) {
      ctx.font = font;
      ctx.fillText(text, x, 2 + CAPTION_LINE * (i + 0.5));
    }
  });
}

/**
 * The observations by what became of them. Each kind is one path (one fill or stroke), which
 * keeps the view cheap to draw at 60 frames per second.
 */
function drawMeasurements(ctx, measurements, toCanvas, scale) {
  const ignored = new Path2D();
  const measured = new Path2D();
  // By kind: accepted, rejected (by the gate), ransac (passed the gate, rejected by RANSAC).
  const links = { accepted: new Path2D(), rejected: new Path2D(), ransac: new Path2D() };
  const crosses = { accepted: new Path2D(), rejected: new Path2D(), ransac: new Path2D() };
  const ellipses = { accepted: new Path2D(), rejected: new Path2D(), ransac: new Path2D() };
  const rejectedMarks = new Path2D();
  const ransacMarks = new Path2D();
  const unpredictable = new Path2D();
  const initialised = new Path2D();
  const pending = new Path2D();
  for (const m of measurements) {
    const [x, y] = toCanvas(m.observed);
    switch (m.status) {
      case 'ignored':
        ignored.rect(x - 1.3, y - 1.3, 2.6, 2.6);
        break;
      case 'observed': // a step's first stage: the observation, nothing predicted yet
        measured.moveTo(x + 2, y);
        measured.arc(x, y, 2, 0, 2 * Math.PI);
        break;
      case 'predicted': // a step's stage: predicted, not yet accepted nor rejected
      case 'accepted':
      case 'rejected_by_gate':
      case 'rejected_by_ransac': {
        const kind = { predicted: 'accepted', accepted: 'accepted', rejected_by_gate: 'rejected', rejected_by_ransac: 'ransac' }[m.status];
        const [px, py] = toCanvas(m.predicted);
        // S is in pixels², in canvas units it scales by scale²; the ellipse at k = 2 (2-σ).
        const [[a, b], [, d]] = m.innovationCovariance;
        const s2 = scale * scale;
        addEllipse(ellipses[kind], px, py, ellipseFromCovariance(a * s2, b * s2, d * s2, 2));
        links[kind].moveTo(px, py);
        links[kind].lineTo(x, y);
        addCross(crosses[kind], px, py, 5);
        if (m.status === 'predicted') {
          pending.moveTo(x + 2, y);
          pending.arc(x, y, 2, 0, 2 * Math.PI);
        } else if (kind === 'accepted') {
          measured.moveTo(x + 2, y);
          measured.arc(x, y, 2, 0, 2 * Math.PI);
        } else if (kind === 'ransac') {
          ransacMarks.moveTo(x + 3.5, y);
          ransacMarks.arc(x, y, 3.5, 0, 2 * Math.PI);
        } else {
          addX(rejectedMarks, x, y, 3.5);
        }
        break;
      }
      case 'unpredictable':
        addX(unpredictable, x, y, 3.5);
        break;
      case 'initialised':
        initialised.rect(x - 4, y - 4, 8, 8);
        break;
    }
  }
  ctx.fillStyle = COLORS.ignored;
  ctx.fill(ignored);
  ctx.lineWidth = 1;
  for (const [kind, color] of [['accepted', COLORS.predicted], ['rejected', COLORS.rejected], ['ransac', COLORS.ransac]]) {
    ctx.strokeStyle = color;
    ctx.stroke(ellipses[kind]);
    ctx.stroke(links[kind]);
    ctx.lineWidth = 1.3;
    ctx.stroke(crosses[kind]);
    ctx.lineWidth = 1;
  }
  // The measurement on top of its prediction: the cross's arms reach past it.
  ctx.fillStyle = COLORS.measured;
  ctx.fill(measured);
  ctx.fillStyle = COLORS.predicted;
  ctx.fill(pending);
  ctx.lineWidth = 1.4;
  ctx.strokeStyle = COLORS.rejected;
  ctx.stroke(rejectedMarks);
  ctx.strokeStyle = COLORS.ransac;
  ctx.stroke(ransacMarks);
  ctx.strokeStyle = COLORS.unpredictable;
  ctx.stroke(unpredictable);
  ctx.strokeStyle = COLORS.initialised;
  ctx.stroke(initialised);
}

/** A ring around the selected feature's observation (a step's stages). */
function drawHighlight(ctx, m, toCanvas) {
  if (!m) return;
  const [x, y] = toCanvas(m.observed);
  ctx.lineWidth = 2;
  ctx.strokeStyle = COLORS.highlight;
  ctx.beginPath();
  ctx.arc(x, y, 9, 0, 2 * Math.PI);
  ctx.stroke();
}

function addEllipse(path, x, y, e) {
  if (!e) return;
  // Start each ellipse with a moveTo to its first point, so that the path does not join them.
  path.moveTo(x + e.rx * Math.cos(e.angle), y + e.rx * Math.sin(e.angle));
  path.ellipse(x, y, Math.max(e.rx, 0.01), Math.max(e.ry, 0.01), e.angle, 0, 2 * Math.PI);
}

function addCross(path, x, y, r) {
  path.moveTo(x - r, y);
  path.lineTo(x + r, y);
  path.moveTo(x, y - r);
  path.lineTo(x, y + r);
}

function addX(path, x, y, r) {
  path.moveTo(x - r, y - r);
  path.lineTo(x + r, y + r);
  path.moveTo(x - r, y + r);
  path.lineTo(x + r, y - r);
}
