// Files in and out: reading a small upload, saving a text or a blob, and the PNG of the views
// and the plots.
// (Track files, which can be big, are read in chunks by the Worker: worker.js.)

const MB = 1 << 20;

/** The largest uploads, by kind (bytes). All but the tracks are read whole into the page. Track
 * files are read in pieces by the Worker, whose wasm memory (at most 4 GB, and one allocation
 * at most 2 GB) holds about 2.2 times the file. */
export const SIZE_LIMITS = { tracks: 1024 * MB, scene: 16 * MB, config: 1 * MB, filter: 1 * MB, truth: 16 * MB, 'camera path': 16 * MB, experiment: 16 * MB, 'image list': 64 * MB };

const WHY = { tracks: ' (the filter holds about 2.2 times the file in memory; for bigger files use the command line)' };

/** Throws an Error naming the file (`name`, its own by default) when it is bigger than its kind
 * allows (SIZE_LIMITS). */
export function checkSize(file, kind, name = file.name) {
  const limit = SIZE_LIMITS[kind];
  if (file.size > limit) {
    throw new Error(`${name}: ${(file.size / MB).toFixed(1)} MB is too big for a ${kind === 'tracks' ? 'track' : kind} file here: at most ${limit / MB} MB${WHY[kind] ?? ''}`);
  }
}

/**
 * The text of a small upload of `kind` (see SIZE_LIMITS). Throws an Error naming the file (`name`,
 * its own by default: a dataset folder's files are named by their path) when it is too big or not
 * text (a NUL byte).
 */
export async function readText(file, kind, name = file.name) {
  checkSize(file, kind, name);
  const text = await file.text();
  const nul = text.indexOf('\0');
  if (nul >= 0) {
    const line = text.slice(0, nul).split('\n').length;
    throw new Error(`${name}:${line}: contains a NUL byte (is this a binary file?)`);
  }
  return text;
}

/** JSON.parse with the file's name in the message. */
export function parseJson(text, name) {
  try {
    return JSON.parse(text);
  } catch (e) {
    throw new Error(`${name}: not valid JSON: ${e.message}`);
  }
}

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
 * One PNG of the views and the plots: a caption line, the camera view on the left, the
 * reconstruction views stacked on the right, at the canvases' own resolution; under them the
 * `below` canvases (the 3-D view), one per line; then the plots (`plots`: [{title, canvas,
 * legend: [[label, colour]]}]) in a grid, each with its title and legend. Resolves to a Blob.
 */
export function composeViews(caption, left, rightStack, plots = [], below = []) {
  // A canvas with no pixels (never drawn: hidden, or no room) cannot be drawn from: left out.
  const drawn = (c) => c.width > 0 && c.height > 0;
  rightStack = rightStack.filter(drawn);
  below = below.filter(drawn);
  plots = plots.filter((p) => drawn(p.canvas));
  const pad = 8;
  const captionH = 26;
  const titleH = 20;
  const rightW = Math.max(0, ...rightStack.map((c) => c.width));
  const rightH = rightStack.reduce((h, c) => h + c.height, 0) + pad * (rightStack.length - 1);
  const viewsW = left.width + rightW + pad;
  const viewsH = Math.max(left.height, rightH);
  const belowW = Math.max(0, ...below.map((c) => c.width));
  const belowH = below.reduce((h, c) => h + c.height + pad, 0);
  const plotW = Math.max(0, ...plots.map((p) => p.canvas.width));
  const plotH = Math.max(0, ...plots.map((p) => p.canvas.height)) + titleH;
  const columns = plots.length ? Math.max(1, Math.min(plots.length, Math.floor((viewsW + pad) / (plotW + pad)))) : 1;
  const rows = Math.ceil(plots.length / columns);
  const out = document.createElement('canvas');
  out.width = Math.max(viewsW, belowW, columns * (plotW + pad) - pad) + 2 * pad;
  out.height = captionH + viewsH + belowH + 2 * pad + (rows ? rows * (plotH + pad) : 0);
  const ctx = out.getContext('2d');
  ctx.fillStyle = '#fff';
  ctx.fillRect(0, 0, out.width, out.height);
  ctx.fillStyle = '#1d2329';
  ctx.font = '15px system-ui, sans-serif';
  ctx.textBaseline = 'middle';
  ctx.fillText(caption, pad, pad + captionH / 2);
  if (drawn(left)) ctx.drawImage(left, pad, pad + captionH);
  let y = pad + captionH;
  for (const c of rightStack) {
    ctx.drawImage(c, left.width + 2 * pad, y);
    y += c.height + pad;
  }
  y = pad + captionH + viewsH + pad;
  for (const c of below) {
    ctx.drawImage(c, pad, y);
    y += c.height + pad;
  }
  const top = y;
  plots.forEach((p, i) => {
    const x = pad + (i % columns) * (plotW + pad);
    const py = top + Math.floor(i / columns) * (plotH + pad);
    ctx.save();
    ctx.beginPath();
    ctx.rect(x, py, plotW, titleH);
    ctx.clip(); // the title and the legend stay in their cell
    ctx.fillStyle = '#1d2329';
    ctx.font = '600 13px system-ui, sans-serif';
    ctx.fillText(p.title, x, py + titleH / 2);
    let lx = x + ctx.measureText(p.title).width + 14;
    ctx.font = '12px system-ui, sans-serif';
    for (const [label, colour] of p.legend ?? []) {
      ctx.fillStyle = colour;
      ctx.fillRect(lx, py + titleH / 2 - 1.5, 14, 3);
      ctx.fillStyle = '#5f6b76';
      ctx.fillText(label, lx + 18, py + titleH / 2);
      lx += 18 + ctx.measureText(label).width + 12;
    }
    ctx.restore();
    ctx.drawImage(p.canvas, x, py + titleH);
  });
  return new Promise((resolve, reject) => out.toBlob((b) => (b ? resolve(b) : reject(new Error('toBlob failed'))), 'image/png'));
}
