// Files in and out: reading an upload, saving a text or a blob, and the PNG of the views.

/** Saves `content` (text or Blob) as a download named `name`. */
export function save(name, content, type = 'text/plain') {
  const blob = content instanceof Blob ? content : new Blob([content], { type });
  const url = URL.createObjectURL(blob);
  const a = document.createElement('a');
  a.href = url;
  a.download = name;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 10_000);
}

/**
 * One PNG of the views: a caption line, the camera view on the left, the reconstruction views
 * stacked on the right, at the canvases' own resolution. Resolves to a Blob.
 */
export function composeViews(caption, left, rightStack) {
  const pad = 8;
  const captionH = 26;
  const rightW = Math.max(...rightStack.map((c) => c.width));
  const rightH = rightStack.reduce((h, c) => h + c.height, 0) + pad * (rightStack.length - 1);
  const out = document.createElement('canvas');
  out.width = left.width + rightW + 3 * pad;
  out.height = captionH + Math.max(left.height, rightH) + 2 * pad;
  const ctx = out.getContext('2d');
  ctx.fillStyle = '#fff';
  ctx.fillRect(0, 0, out.width, out.height);
  ctx.fillStyle = '#1d2329';
  ctx.font = '15px system-ui, sans-serif';
  ctx.textBaseline = 'middle';
  ctx.fillText(caption, pad, pad + captionH / 2);
  ctx.drawImage(left, pad, pad + captionH);
  let y = pad + captionH;
  for (const c of rightStack) {
    ctx.drawImage(c, left.width + 2 * pad, y);
    y += c.height + pad;
  }
  return new Promise((resolve, reject) => out.toBlob((b) => (b ? resolve(b) : reject(new Error('toBlob failed'))), 'image/png'));
}
