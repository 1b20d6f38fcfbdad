// Canvas helpers shared by the views: sizing for the device pixel ratio, markers, legends.

/** Sizes a canvas's backing store to its CSS box times devicePixelRatio; returns the 2-D context
 * with a transform so that drawing is in CSS pixels, and the CSS size. */
export function prepare(canvas) {
  const dpr = window.devicePixelRatio || 1;
  const w = canvas.clientWidth;
  const h = canvas.clientHeight;
  if (canvas.width !== Math.round(w * dpr) || canvas.height !== Math.round(h * dpr)) {
    canvas.width = Math.round(w * dpr);
    canvas.height = Math.round(h * dpr);
  }
  const ctx = canvas.getContext('2d');
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  return { ctx, width: w, height: h };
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

/** A one-line legend of [{shape, color, label}] starting at (x, y); returns the width used. */
export function legend(ctx, items, x, y, textColor) {
  ctx.font = '11px system-ui, sans-serif';
  ctx.textBaseline = 'middle';
  let cx = x;
  for (const item of items) {
    if (item.shape === 'line') {
      ctx.beginPath();
      ctx.moveTo(cx - 6, y);
      ctx.lineTo(cx + 6, y);
      ctx.strokeStyle = item.color;
      ctx.lineWidth = 2;
      ctx.setLineDash(item.dash ?? []);
      ctx.stroke();
      ctx.setLineDash([]);
    } else if (item.shape === 'ellipse') {
      strokeEllipse(ctx, cx, y, { rx: 7, ry: 4, angle: 0.4 }, item.color, item.dash);
    } else {
      marker(ctx, item.shape, cx, y, 3.5, item.color);
    }
    ctx.fillStyle = textColor;
    ctx.fillText(item.label, cx + 11, y);
    cx += 11 + ctx.measureText(item.label).width + 14;
  }
  return cx - x;
}
