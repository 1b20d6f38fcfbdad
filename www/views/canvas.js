// Canvas helpers shared by the views: sizing for the device pixel ratio, markers, legends.

/** A canvas narrower or lower than this (CSS px, or backing-store px) is never drawn on: a
 * zero-size canvas cannot be a drawImage source, and a view fitted into it divides by zero. */
export const MIN_DRAW_PX = 2;

/** Sizes a canvas's backing store to its CSS box times devicePixelRatio; returns the 2-D context
 * with a transform so that drawing is in CSS pixels, the CSS size, and `drawable`: false when
 * the canvas (its box or its backing store) is under MIN_DRAW_PX either way (hidden, squeezed),
 * and then nothing must be drawn. */
export function prepare(canvas) {
  const dpr = window.devicePixelRatio || 1;
  const w = canvas.clientWidth;
  const h = canvas.clientHeight;
  if (w < MIN_DRAW_PX || h < MIN_DRAW_PX) return { ctx: null, width: w, height: h, drawable: false };
  if (canvas.width !== Math.round(w * dpr) || canvas.height !== Math.round(h * dpr)) {
    canvas.width = Math.round(w * dpr);
    canvas.height = Math.round(h * dpr);
  }
  const ctx = canvas.getContext('2d');
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  const drawable = canvas.width >= MIN_DRAW_PX && canvas.height >= MIN_DRAW_PX;
  return { ctx, width: w, height: h, drawable };
}

/** Draws a marker of `shape` ("dot", "ring", "square", "cross", "diamond", "x") at (x, y). */
export function marker(ctx, shape, x, y, size, color) {
  ctx.beginPath();
  switch (shape) {
    case 'dot':
      ctx.arc(x, y, size, 0, 2 * Math.PI);
      ctx.fillStyle = color;
      ctx.fill();
      return;
    case 'ring':
      ctx.arc(x, y, size, 0, 2 * Math.PI);
      break;
    case 'square':
      ctx.rect(x - size, y - size, 2 * size, 2 * size);
      break;
    case 'diamond':
      ctx.moveTo(x, y - size);
      ctx.lineTo(x + size, y);
      ctx.lineTo(x, y + size);
      ctx.lineTo(x - size, y);
      ctx.closePath();
      break;
    case 'cross':
      ctx.moveTo(x - size, y);
      ctx.lineTo(x + size, y);
      ctx.moveTo(x, y - size);
      ctx.lineTo(x, y + size);
      break;
    case 'x':
      ctx.moveTo(x - size, y - size);
      ctx.lineTo(x + size, y + size);
      ctx.moveTo(x - size, y + size);
      ctx.lineTo(x + size, y - size);
      break;
  }
  ctx.strokeStyle = color;
  ctx.lineWidth = 1.3;
  ctx.stroke();
}

/** Draws an ellipse {rx, ry, angle} centred at (x, y), stroked. */
export function strokeEllipse(ctx, x, y, ellipse, color, dash = null) {
  if (!ellipse) return;
  ctx.beginPath();
  ctx.ellipse(x, y, Math.max(ellipse.rx, 0.01), Math.max(ellipse.ry, 0.01), ellipse.angle, 0, 2 * Math.PI);
  ctx.strokeStyle = color;
  ctx.lineWidth = 1;
  ctx.setLineDash(dash ?? []);
  ctx.stroke();
  ctx.setLineDash([]);
}

const LEGEND_FONT = '11px system-ui, sans-serif';
export const LEGEND_LINE = 16;

/** The legend items laid out in rows no wider than `maxWidth`: [[{item, x}]] (x from 0). */
function legendRows(ctx, items, maxWidth) {
  ctx.font = LEGEND_FONT;
  const rows = [[]];
  let x = 0;
  for (const item of items) {
    const w = 11 + ctx.measureText(item.label).width + 14;
    if (x > 0 && x + w - 14 > maxWidth) {
      rows.push([]);
      x = 0;
    }
    rows[rows.length - 1].push({ item, x });
    x += w;
  }
  return rows;
}

/** How many rows the legend takes in `maxWidth`. */
export function legendLineCount(ctx, items, maxWidth) {
  return legendRows(ctx, items, maxWidth).length;
}

/** A legend of [{shape, color, label}], wrapped to `maxWidth`, its first row centred on y. */
export function legend(ctx, items, x, y, textColor, maxWidth = Infinity) {
  const rows = legendRows(ctx, items, maxWidth);
  ctx.font = LEGEND_FONT;
  ctx.textBaseline = 'middle';
  rows.forEach((row, r) => {
    const cy = y + r * LEGEND_LINE;
    for (const { item, x: dx } of row) {
      const cx = x + 6 + dx;
      if (item.shape === 'line') {
        ctx.beginPath();
        ctx.moveTo(cx - 6, cy);
        ctx.lineTo(cx + 6, cy);
        ctx.strokeStyle = item.color;
        ctx.lineWidth = 2;
        ctx.stroke();
      } else if (item.shape === 'ellipse') {
        strokeEllipse(ctx, cx, cy, { rx: 7, ry: 4, angle: 0.4 }, item.color, item.dash);
      } else {
        marker(ctx, item.shape, cx, cy, 3.5, item.color);
      }
      ctx.font = LEGEND_FONT;
      ctx.fillStyle = textColor;
      ctx.fillText(item.label, cx + 11, cy);
    }
  });
}
