// The page's layout and drawing as the browser suites measure them: the screens they check, the
// boxes, overlaps, inked views and plots, touch targets and number boxes (layoutOf), a canvas's
// pixels, a plot column's ink, and the controls the accessibility tree leaves unnamed.

/** The screens the layout is checked at: a phone, a tablet, a laptop. */
export const SCREENS = [{ width: 390, height: 844 }, { width: 768, height: 1024 }, { width: 1366, height: 768 }];
/** A touch target is at least this big (CSS px) where the page lays out for narrow or touch
 * screens (below 900 px). */
export const TOUCH_PX = 44;
/** What a number box needs beside its text: Chromium's spin buttons (CSS px). */
export const SPIN_PX = 15;
/** Two series of a plot are told apart when their colours are at least this far apart (CIE76
 * ΔE: about 2 is just noticeable side by side; two oranges of 12 were taken for one). */
export const DISTINCT_DE = 20;
/** A plot's canvas has no ink in its first and last columns of this width (CSS px): a label
 * drawn there is cut. */
export const EDGE_PX = 1;
/** A card (a plot's box) has at most this much room under its contents (CSS px). */
export const CARD_SLACK_PX = 4;

/**
 * The page's layout as laid out now: the boxes of the views, the plots and the panel's sections
 * (and which of them overlap), whether each view and plot is drawn (its canvas's inked pixels;
 * for a plot, the pixels of its series' colours), the status line and the fps, the number
 * boxes whose value does not fit, the touch targets smaller than TOUCH_PX, the series of a plot
 * whose colours are not told apart (clashes), the plots with ink at a canvas's side (a label cut:
 * clipped), and the cards taller than their contents (tall).
 */
export const layoutOf = (page) => page.evaluate(({ TOUCH_PX, SPIN_PX, DISTINCT_DE, EDGE_PX, CARD_SLACK_PX }) => {
  const shown = (el) => el.getClientRects().length > 0 && getComputedStyle(el).visibility !== 'hidden';
  const rect = (el) => {
    const r = el.getBoundingClientRect();
    return { left: r.left, top: r.top + scrollY, right: r.right, bottom: r.bottom + scrollY, width: r.width, height: r.height };
  };
  const name = (el) => el.id || [...el.classList].join('.') + (el.querySelector('h2') ? `:${el.querySelector('h2').textContent}` : '');
  const parts = [...document.querySelectorAll('header, .tabs, .controls, #jumps, #camera-view, #top-view, #side-view, .view-options, #health, #plots > .plot, .sidebar > section')].filter(shown);
  const boxes = parts.map((el) => ({ name: name(el), ...rect(el) }));
  const overlaps = [];
  for (let i = 0; i < boxes.length; i++) {
    for (let j = i + 1; j < boxes.length; j++) {
      const [a, b] = [boxes[i], boxes[j]];
      const w = Math.min(a.right, b.right) - Math.max(a.left, b.left);
      const h = Math.min(a.bottom, b.bottom) - Math.max(a.top, b.top);
      if (w > 0.5 && h > 0.5) overlaps.push(`${a.name} × ${b.name} (${w.toFixed(0)}×${h.toFixed(0)} px)`);
    }
  }
  // A plot wider than its box would be clipped (or cover its neighbour).
  for (const box of document.querySelectorAll('#plots > .plot')) {
    const u = box.querySelector('.uplot');
    if (u && u.getBoundingClientRect().right > box.getBoundingClientRect().right + 0.5) overlaps.push(`${box.id}'s plot is wider than its box`);
  }
  const inked = (canvas, test) => {
    if (canvas.width === 0 || canvas.height === 0) return 0;
    const d = canvas.getContext('2d').getImageData(0, 0, canvas.width, canvas.height).data;
    let n = 0;
    for (let i = 0; i < d.length; i += 4) if (d[i + 3] > 0 && test(d[i], d[i + 1], d[i + 2])) n += 1;
    return n;
  };
  const dpr = devicePixelRatio || 1;
  const views = ['camera-view', 'top-view', 'side-view'].map((id) => {
    const c = document.getElementById(id);
    const n = inked(c, (r, g, b) => r + g + b < 700);
    return { id, ink: n / Math.max(1, c.width * c.height), fitted: c.width === Math.round(c.clientWidth * dpr) && c.height === Math.round(c.clientHeight * dpr), css: `${c.clientWidth}×${c.clientHeight}` };
  });
  const plots = [...document.querySelectorAll('#plots > .plot[data-points]')].map((box) => {
    const canvas = box.querySelector('canvas');
    // The series' colours, from their legend markers (a non-live legend has no x row).
    const colors = [...box.querySelectorAll('.u-legend .u-series .u-marker')].map((m) => getComputedStyle(m).borderColor.match(/\d+/g).slice(0, 3).map(Number));
    if (!canvas || colors.length === 0) return { id: box.id, drawn: false, note: box.querySelector('.no-truth')?.textContent ?? null };
    const n = inked(canvas, (r, g, b) => colors.some(([r0, g0, b0]) => Math.abs(r - r0) + Math.abs(g - g0) + Math.abs(b - b0) < 60));
    return { id: box.id, drawn: true, ink: n };
  });
  // Within a plot, the series of its legend in colours told apart (CIE76 ΔE ≥ DISTINCT_DE; the
  // two edges of one band, marked band-edge, are one thing and may share one).
  const lab = ([r, g, b]) => {
    const [R, G, B] = [r, g, b].map((v) => { const c = v / 255; return c <= 0.04045 ? c / 12.92 : ((c + 0.055) / 1.055) ** 2.4; });
    const f = (t) => (t > 216 / 24389 ? Math.cbrt(t) : (24389 / 27 * t + 16) / 116);
    const [x, y, z] = [(0.4124 * R + 0.3576 * G + 0.1805 * B) / 0.95047, 0.2126 * R + 0.7152 * G + 0.0722 * B, (0.0193 * R + 0.1192 * G + 0.9505 * B) / 1.08883].map(f);
    return [116 * y - 16, 500 * (x - y), 200 * (y - z)];
  };
  const clashes = [];
  let leastDe = Infinity;
  for (const box of document.querySelectorAll('#plots > .plot')) {
    const items = [...box.querySelectorAll('.u-legend .u-series')].filter((e) => getComputedStyle(e).display !== 'none' && e.querySelector('.u-marker'));
    const series = items.map((e) => ({ label: e.textContent.trim(), edge: e.classList.contains('band-edge'), lab: lab(getComputedStyle(e.querySelector('.u-marker')).borderColor.match(/[\d.]+/g).slice(0, 3).map(Number)) }));
    for (let i = 0; i < series.length; i++) {
      for (let j = i + 1; j < series.length; j++) {
        const [a, b] = [series[i], series[j]];
        if (a.edge && b.edge) continue;
        const de = Math.hypot(...a.lab.map((v, k) => v - b.lab[k]));
        leastDe = Math.min(leastDe, de);
        if (de < DISTINCT_DE) clashes.push(`${box.id}: "${a.label}" and "${b.label}" (ΔE ${de.toFixed(1)})`);
      }
    }
  }
  // No axis label cut at a plot canvas's side: nothing drawn in its first or last EDGE_PX
  // columns (the axes' labels are the only ink there).
  const clipped = [];
  for (const canvas of document.querySelectorAll('#plots > .plot canvas')) {
    if (canvas.width === 0) continue;
    const ctx = canvas.getContext('2d');
    const w = Math.max(1, Math.round(EDGE_PX * dpr));
    for (const [side, x] of [['left', 0], ['right', canvas.width - w]]) {
      const d = ctx.getImageData(x, 0, w, canvas.height).data;
      let n = 0;
      for (let i = 3; i < d.length; i += 4) if (d[i] > 40) n += 1;
      if (n > 0) clipped.push(`${canvas.closest('.plot').id}: ${n} pixels inked at its ${side} edge`);
    }
  }
  // No card taller than what it holds (stretched to its row's tallest): the room under its last
  // child, above its padding, at most CARD_SLACK_PX.
  const tall = [];
  let slackMost = 0;
  for (const box of document.querySelectorAll('#plots > .plot')) {
    if (!shown(box)) continue;
    const cs = getComputedStyle(box);
    const inner = box.getBoundingClientRect().bottom - parseFloat(cs.paddingBottom) - parseFloat(cs.borderBottomWidth);
    const last = Math.max(...[...box.children].filter(shown).map((c) => c.getBoundingClientRect().bottom + parseFloat(getComputedStyle(c).marginBottom)));
    const room = inner - last;
    slackMost = Math.max(slackMost, room);
    if (room > CARD_SLACK_PX) tall.push(`${box.id}: ${room.toFixed(0)} px empty under its contents`);
  }
  const lineCount = (el) => {
    const range = document.createRange();
    range.selectNodeContents(el);
    return new Set([...range.getClientRects()].map((r) => Math.round(r.top))).size;
  };
  const status = document.getElementById('status');
  const fps = document.getElementById('fps');
  const f = fps.getBoundingClientRect();
  const measure = document.createElement('canvas').getContext('2d');
  const narrow = [];
  let slack = Infinity;
  for (const input of document.querySelectorAll('.params input[type=number]')) {
    if (!shown(input)) continue;
    const cs = getComputedStyle(input);
    measure.font = `${cs.fontWeight} ${cs.fontSize} ${cs.fontFamily}`;
    const need = measure.measureText(input.value).width + parseFloat(cs.paddingLeft) + parseFloat(cs.paddingRight) + SPIN_PX;
    slack = Math.min(slack, input.clientWidth - need);
    if (need > input.clientWidth) narrow.push(`${input.id} "${input.value}" in ${input.clientWidth} px (needs ${Math.ceil(need)})`);
  }
  const gate = document.getElementById('p-filter-gate_chi2');
  const small = [];
  let smallest = Infinity;
  for (const el of document.querySelectorAll('button, select, input, [role=tab], a.preset, .jumps a, a.jump-back, summary')) {
    if (!shown(el) || el.closest('.u-legend')) continue;
    const target = ['checkbox', 'radio'].includes(el.type) ? el.closest('.field, label') ?? el : el;
    const r = target.getBoundingClientRect();
    const size = Math.min(r.height, el.tagName === 'BUTTON' ? r.width : Infinity);
    smallest = Math.min(smallest, size);
    if (size < TOUCH_PX - 0.5) small.push(`${el.id || el.textContent.trim().slice(0, 20) || el.type} ${r.width.toFixed(0)}×${r.height.toFixed(0)}`);
  }
  const sidebar = rect(document.querySelector('.sidebar'));
  const main = rect(document.querySelector('main'));
  return {
    boxes: Object.fromEntries(boxes.map((b) => [b.name, b])), overlaps, views, plots, sidebar, main,
    scroll: document.documentElement.scrollWidth, width: innerWidth,
    status: { text: status.textContent, title: status.title, cut: status.scrollWidth > status.clientWidth + 0.5 || status.scrollHeight > status.clientHeight + 0.5, lines: lineCount(status) },
    fps: { text: fps.textContent, value: Number(fps.dataset.fps), inside: f.width > 0 && f.left >= 0 && f.right <= innerWidth },
    narrow, slack, gate: gate ? { value: gate.value, width: gate.clientWidth } : null, small, smallest,
    clashes, leastDe, clipped, tall, slackMost,
  };
}, { TOUCH_PX, SPIN_PX, DISTINCT_DE, EDGE_PX, CARD_SLACK_PX });

/** The Experiments tab's results as laid out now: the cells of its tables whose text is cut
 * (wider than the cell), the points table's box (its scroll and client widths), the last head
 * of the table, the lines its heads take, its rows, and the page's scroll width. */
export const experimentsLayoutOf = (page) => page.evaluate(() => {
  const cut = [];
  for (const c of document.querySelectorAll('.exp-results th, .exp-results td, .exp-results caption')) {
    if (c.getClientRects().length === 0) continue;
    if (c.scrollWidth > c.clientWidth + 0.5) cut.push(`${c.tagName.toLowerCase()} "${c.textContent.trim()}" (${c.scrollWidth} > ${c.clientWidth} px)`);
  }
  const box = document.getElementById('exp-table');
  const heads = [...box.querySelectorAll('tr:first-of-type th')];
  const tall = Math.max(0, ...heads.map((h) => h.getBoundingClientRect().height));
  const line = parseFloat(getComputedStyle(heads[0] ?? box).lineHeight) || 15;
  return {
    cut, table: { scroll: box.scrollWidth, client: box.clientWidth }, lastHead: heads.at(-1)?.textContent ?? '',
    headLines: Math.round((tall - 6) / line), rows: box.querySelectorAll('tr').length, page: document.documentElement.scrollWidth,
  };
});

/** Whether the page answers within `ms` (a script looping on a canvas would never). */
export const answers = (page, ms = 3000) => Promise.race([
  page.evaluate(() => new Promise((r) => requestAnimationFrame(() => r(true)))),
  new Promise((r) => setTimeout(() => r(false), ms)),
]);

/** The pixels of the canvas `id` (for the 3-D view's WebGL one, preserveDrawingBuffer), read
 * through an image of it: the share inked (opaque and not near-white), every 7th pixel's colour,
 * its data attributes (the 3-D view's webgl, orbit and map points), its box and the page's
 * scroll width. */
export function canvasPixels(page, id) {
  return page.evaluate(async (id) => {
    const c = document.getElementById(id);
    const img = await createImageBitmap(c);
    const o = document.createElement('canvas');
    o.width = c.width;
    o.height = c.height;
    const ctx = o.getContext('2d');
    ctx.drawImage(img, 0, 0);
    const d = ctx.getImageData(0, 0, o.width, o.height).data;
    let ink = 0;
    const sample = [];
    for (let i = 0; i < d.length; i += 4) {
      if (d[i + 3] > 0 && (d[i] < 235 || d[i + 1] < 235 || d[i + 2] < 235)) ink += 1;
      if ((i / 4) % 7 === 0) sample.push(d[i], d[i + 1], d[i + 2]);
    }
    const r = c.getBoundingClientRect();
    return {
      webgl: c.dataset.webgl, antialias: c.dataset.antialias, ink: ink / (d.length / 4), sample, orbit: c.dataset.orbit, points: Number(c.dataset.points),
      left: r.left, right: r.right, width: r.width, scroll: document.documentElement.scrollWidth,
    };
  }, id);
}

/** The controls and images with no accessible name, from Chromium's accessibility tree (CDP
 * Accessibility.getFullAXTree): [role, tag#id]; and how many of each role were looked at. The
 * select's own popup (MenuListPopup, a pseudo-element of the engine) is not a control. */
export async function unnamedInAxTree(page) {
  const cdp = await page.context().newCDPSession(page);
  try {
    const { nodes } = await cdp.send('Accessibility.getFullAXTree');
    const roles = new Set(['button', 'textbox', 'spinbutton', 'combobox', 'listbox', 'checkbox', 'radio', 'switch', 'slider', 'tab', 'searchbox', 'image', 'img', 'Canvas']);
    const counts = {};
    const unnamed = [];
    for (const n of nodes) {
      const role = n.role?.value;
      if (n.ignored || !roles.has(role)) continue;
      counts[role] = (counts[role] ?? 0) + 1;
      if ((n.name?.value ?? '').trim() !== '' && role !== 'Canvas') continue;
      const d = n.backendDOMNodeId ? (await cdp.send('DOM.describeNode', { backendNodeId: n.backendDOMNodeId })).node : null;
      const attrs = d ? Object.fromEntries(d.attributes.reduce((a, v, i, all) => (i % 2 ? a : [...a, [v, all[i + 1]]]), [])) : {};
      unnamed.push(`${role} ${d?.nodeName.toLowerCase() ?? '?'}${attrs.id ? `#${attrs.id}` : ''}`);
    }
    // Every canvas in the page (shown or not) is an image with a name.
    const canvases = await page.evaluate(() => [...document.querySelectorAll('canvas')].map((c) => ({ id: c.id || c.closest('[id]')?.id, role: c.getAttribute('role'), name: c.getAttribute('aria-label') })));
    for (const c of canvases) if (c.role !== 'img' || !c.name) unnamed.push(`canvas in #${c.id}: role ${c.role}, name ${c.name}`);
    return { unnamed, counts, canvases: canvases.length };
  } finally {
    await cdp.detach();
  }
}

/** In the page: the opaque pixels of the column at canvas x `x` of the plot `id`'s canvas. */
export const columnInk = (page, id, x) => page.evaluate(([id, x]) => {
  const canvas = document.querySelector(`#${id} canvas`);
  const data = canvas.getContext('2d').getImageData(x, 0, 1, canvas.height).data;
  let n = 0;
  for (let i = 3; i < data.length; i += 4) if (data[i] > 0) n += 1;
  return { ink: n, height: canvas.height };
}, [id, x]);
