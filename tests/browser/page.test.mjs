// The page in headless Chromium: it loads cleanly, plays the room at 30 fps or more, keeps its
// parameters in the URL, runs on uploaded files (the s3 tracks), reports malformed, binary and
// non-finite uploads with their line and bad configs with their key, stays responsive while a
// 100 MB upload is read and filtered in its Worker (and Cancel works), reports a filter that
// diverges with the frames before it, shows RANSAC at work on a scene with outliers, and its
// downloads are valid files; and its Experiments panel runs an experiment over one Worker per
// core, filling its plot as runs finish, and writes the CSV that `monoslam sweep` writes (but for
// the time column), built in the panel, shipped or uploaded, with Cancel, and with the errors of
// files it cannot read shown inline. It guides: a first visit's overlay (once), a help with a
// paragraph per view and plot and a glossary, the basic parameters before the Advanced ones,
// presets that each run from one click (the s3 tracks fetched, no upload), uploads that say what
// is still needed and offer the bundled cameras, and sample files that are valid.
// Its layout holds on a phone, a tablet and a laptop (every view drawn, nothing overlapping,
// 44 px touch targets), and every control and canvas has an accessible name. Screenshots go to
// out/screenshots/; the big file to out/.
//
// Run from the repository root after scripts/build-pkg:  node tests/browser/page.test.mjs
// The last line is "N passed, M failed"; the exit status is 1 if any case failed. ONLY=regex runs
// only the cases whose name matches.

import { chromium } from 'playwright-core';
import { spawnSync } from 'node:child_process';
import { mkdir, readFile, readdir, writeFile } from 'node:fs/promises';
import { closeSync, existsSync, openSync, renameSync, rmSync, statSync, truncateSync, unlinkSync, writeSync } from 'node:fs';
import path from 'node:path';
import { init, wasm, packageDir } from '../../www/wasm-loader.js';
import { Run } from '../../www/engine.js';
import { ROOT, CHROMIUM, CHROMIUM_ARGS, startServer } from './harness.mjs';
import { Series } from '../../www/series.js';
import { runInput } from '../../www/inputs.js';
import { defaultsFor, applyFilterFields, applyOverrides, initParams, toQuery, fromQuery, FILTER_DEFAULTS, RANSAC_DEFAULTS, GROUPS } from '../../www/params.js';
import { PRESETS } from '../../www/presets.js';
import { parseCompare, formatCompare, runLabels } from '../../www/compare.js';
import { ellipseFromCovariance, projectCovariance } from '../../www/geometry.js';
import {
  SHIPPED, buildExperiment, rangeValues, csvFields, runLabel, ExperimentResults, METRICS,
} from '../../www/experiment.js';
import { checker, assert } from '../checks.mjs';

const S3 = process.env.MONOSLAM_S3_DIR ?? path.join(ROOT, 'data', 's3');
const SHOTS = path.join(ROOT, 'out', 'screenshots');
const VIEWPORT = { width: 1600, height: 1000 };
/** The big upload: FRAMES × FEATURES observations (two lines each), about 100 MB. */
const BIG = { frames: 45_000, features: 50, life: 1000 };
const BIG_TRACKS = path.join(ROOT, 'out', `big-tracks-${BIG.frames}x${BIG.features}.txt`);
const PLAIN_CAMERA = { width: 640, height: 480, fx: 500, fy: 500, cx: 320, cy: 240 };
/** The s3 frames that come with the repository (the Camera source's sample, its tests). */
const S3_FRAMES_DIR = path.join(ROOT, 'data', 's3', 'frames');
/** A click must be answered within this long (ms), while the Worker reads or filters: from the
 * input event (its timeStamp: when the browser received it, so a blocked main thread counts) to
 * the next frame after its handler, measured in the page. The time seen from the test
 * (page.click's protocol round trips and checks) is reported but not held to a limit: it measures
 * the test's machine and its load, not the page. */
const CLICK_LIMIT_MS = 200;
const MB = 1 << 20;
/** The experiment and CSV pinned by the native tests (tests/golden_run.rs), and the native CLI
 * (compared with too when it has been built: `cargo build --release`). */
const GOLDEN_EXPERIMENT = path.join(ROOT, 'tests', 'golden', 'sweep-experiment.json');
const GOLDEN_SUMMARY = path.join(ROOT, 'tests', 'golden', 'sweep-summary.csv');
const NATIVE = path.join(ROOT, 'target', 'release', 'monoslam');

const { results, check } = checker();
let server = null; // the static server's process, killed at the end whatever happens
const problems = []; // console errors and failed requests, from every page

// ---- page helpers -------------------------------------------------------------------------------

/** A new page (its own browser context: fresh storage) at `url`, once its run is under way.
 * The first visit's overlay is marked as seen, as for a returning visitor, unless `firstVisit`. */
async function openPage(browser, url, { firstVisit = false, viewport = VIEWPORT } = {}) {
  const page = await browser.newPage({ viewport, acceptDownloads: true });
  if (!firstVisit) await page.addInitScript(() => localStorage.setItem('monoslam.guide-seen', '1'));
  page.on('console', (m) => m.type() === 'error' && problems.push(`console error: ${m.text()}`));
  page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
  // A download from a blob: URL is no network request; Chromium reports it as aborted.
  page.on('requestfailed', (r) => !r.url().startsWith('blob:') && problems.push(`failed request: ${r.url()} ${r.failure()?.errorText}`));
  page.on('response', (r) => r.status() >= 400 && problems.push(`HTTP ${r.status()}: ${r.url()}`));
  await page.goto(url);
  await page.waitForFunction(() => ['playing', 'paused', 'done'].includes(document.getElementById('status').dataset.state));
  return page;
}

const status = (page) => page.evaluate(() => ({ ...document.getElementById('status').dataset }));

/** Makes sure the upload panel is open (it opens so; a test may have closed it). */
const openUploads = (page) => page.evaluate(() => {
  document.getElementById('uploads').open = true;
});

/** The summary box's rows, {label: value}. */
const summaryOf = (page) => page.evaluate(() => Object.fromEntries([...document.querySelectorAll('#summary dt')].map((dt) => [dt.textContent, dt.nextElementSibling.textContent])));

/** How far a path is from a straight line: the RMS and the largest distance of its points from
 * their principal axis, and its extent along it (metrics' `straightness`, in JS). */
function straightness(points) {
  const n = points.length;
  const mean = [0, 1, 2].map((k) => points.reduce((s, p) => s + p[k], 0) / n);
  const c = [[0, 0, 0], [0, 0, 0], [0, 0, 0]];
  for (const p of points) for (let i = 0; i < 3; i++) for (let j = 0; j < 3; j++) c[i][j] += (p[i] - mean[i]) * (p[j] - mean[j]);
  // The principal axis by power iteration on the scatter matrix.
  let axis = [1, 1, 1];
  for (let it = 0; it < 200; it++) {
    const next = [0, 1, 2].map((i) => c[i][0] * axis[0] + c[i][1] * axis[1] + c[i][2] * axis[2]);
    const norm = Math.hypot(...next);
    axis = next.map((v) => v / norm);
  }
  let sum = 0;
  let max = 0;
  let lo = Infinity;
  let hi = -Infinity;
  for (const p of points) {
    const d = [0, 1, 2].map((k) => p[k] - mean[k]);
    const along = d[0] * axis[0] + d[1] * axis[1] + d[2] * axis[2];
    const off = Math.hypot(d[0] - along * axis[0], d[1] - along * axis[1], d[2] - along * axis[2]);
    sum += off * off;
    max = Math.max(max, off);
    lo = Math.min(lo, along);
    hi = Math.max(hi, along);
  }
  return { rms: Math.sqrt(sum / n), max, extent: hi - lo };
}

/** Clicks a download button; resolves to {name, bytes}. */
async function download(page, id) {
  const [dl] = await Promise.all([page.waitForEvent('download', { timeout: 15000 }), page.click(`#${id}`)]);
  const file = await dl.path();
  return { name: dl.suggestedFilename(), bytes: await readFile(file) };
}

const dataLines = (text) => text.split('\n').filter((l) => l.trim() !== '' && !l.startsWith('#'));

/** The page's engine (engine.js over a wasm TrackSet, as its Worker runs it) in Node, for
 * `frames` frames (all by default): its trajectory and map files. */
function engineFiles(set, input, frames = Infinity) {
  const run = new Run(wasm, set, input);
  try {
    for (let i = 0; i < frames && run.step(); i++);
    return { tum: run.trajectoryTum(), map: run.mapText(), frames: run.index };
  } finally {
    run.free();
  }
}

/** The first difference between two files of numbers (a TUM or an `id x y z` file) beyond `rel`
 * relative, or null: the same comment lines, the same number of lines and of fields, the same
 * ids, numbers equal to `rel` (the native build and the wasm agree to ~1e-13, not to the bit:
 * their libm differs). */
function numbersDifference(a, b, rel = 1e-9) {
  const [x, y] = [a.split('\n'), b.split('\n')];
  if (x.length !== y.length) return `${x.length} lines against ${y.length}`;
  for (let i = 0; i < x.length; i++) {
    if (x[i] === y[i]) continue;
    const [p, q] = [x[i].split(' '), y[i].split(' ')];
    const bad = x[i].startsWith('#') || p.length !== q.length || p.some((v, k) => {
      const [u, w] = [Number(v), Number(q[k])];
      return k === 0 && !x[i].includes('.') ? v !== q[k] : !(Math.abs(u - w) <= rel * Math.max(Math.abs(u), Math.abs(w), 1));
    });
    if (bad) return `line ${i + 1}: ${x[i]} ≠ ${y[i]}`;
  }
  return null;
}

/** `monoslam run` with the native build (into a fresh DIR): its trajectory and map-all files,
 * or null when the binary has not been built. With the scalar kernels (`--kernel scalar`): no
 * fused multiply-add, as in wasm, so the same bits (with the x86 kernels' fused ones, s3's 720
 * frames part by 10⁻⁸). */
async function nativeRun(args, dir) {
  if (!existsSync(NATIVE)) return null;
  rmSync(dir, { recursive: true, force: true });
  await mkdir(dir, { recursive: true });
  const [tum, map] = [path.join(dir, 'estimate.tum'), path.join(dir, 'map.txt')];
  const r = spawnSync(NATIVE, ['run', '--kernel', 'scalar', ...args, '--trajectory', tum, '--map-all', map], { encoding: 'utf8', timeout: 60000 });
  if (r.status !== 0) throw new Error(`monoslam run failed (${r.status}): ${(r.stderr || r.stdout).trim().split('\n').at(-1)}`);
  return { tum: await readFile(tum, 'utf8'), map: await readFile(map, 'utf8') };
}

/** Uploads `text` as a file called `name` into the input `id`; resolves to the message shown
 * next to it once it says ok or error. */
async function uploadText(page, id, name, text) {
  await page.setInputFiles(`#${id}`, { name, mimeType: 'text/plain', buffer: Buffer.from(text) });
  const msg = page.locator(`#${id}-msg.ok, #${id}-msg.error`);
  await msg.waitFor({ timeout: 10000 });
  return { text: await msg.textContent(), ok: await msg.evaluate((el) => el.classList.contains('ok')) };
}

/** The page's progress box: {phase, done, total, memory, hidden, label}. */
const progressOf = (page) => page.evaluate(() => {
  const p = document.getElementById('progress');
  return { ...p.dataset, done: Number(p.dataset.done), total: Number(p.dataset.total), memory: Number(p.dataset.memory), hidden: p.hidden, label: document.getElementById('progress-label').textContent };
});

/**
 * Records, in the page, the time from each click's input event to the next animation frame
 * after it was handled (what the user waits for), in window.__clickLatencies.
 */
/** The names of the s3 frames in the repository, in order. */
const s3FrameNames = async () => (await readdir(S3_FRAMES_DIR)).filter((n) => n.endsWith('.jpg')).sort();

/** The s3 frames `names` as this browser decodes them: their RGBA bytes (Uint8Arrays). */
async function decodedFrames(page, names) {
  const b64 = await page.evaluate(async (files) => {
    const out = [];
    for (const name of files) {
      const bitmap = await createImageBitmap(await (await fetch(`data/s3/frames/${name}`)).blob());
      const c = new OffscreenCanvas(bitmap.width, bitmap.height);
      const ctx = c.getContext('2d', { willReadFrequently: true });
      ctx.drawImage(bitmap, 0, 0);
      const bytes = ctx.getImageData(0, 0, bitmap.width, bitmap.height).data;
      let bin = '';
      for (let i = 0; i < bytes.length; i += 0x8000) bin += String.fromCharCode(...bytes.subarray(i, i + 0x8000));
      out.push(btoa(bin));
    }
    return out;
  }, names);
  return b64.map((b) => new Uint8Array(Buffer.from(b, 'base64')));
}

async function recordClickLatencies(page) {
  await page.evaluate(() => {
    window.__clickLatencies = [];
    document.addEventListener('click', (ev) => {
      const t = ev.timeStamp;
      requestAnimationFrame(() => window.__clickLatencies.push(performance.now() - t));
    }, true);
  });
}

/**
 * Clicks the Play/Pause button `n` times (an even number leaves it as it was): the in-page
 * latencies and, from here, the time for page.click plus the button's new text to be seen.
 */
async function clickLatencies(page, n) {
  await page.evaluate(() => window.__clickLatencies.splice(0));
  const outside = [];
  for (let i = 0; i < n; i++) {
    const before = await page.textContent('#play');
    const t0 = performance.now();
    await page.click('#play');
    await page.waitForFunction((b) => document.getElementById('play').textContent !== b, before);
    outside.push(performance.now() - t0);
    await page.waitForTimeout(120);
  }
  const inside = await page.evaluate(() => window.__clickLatencies.splice(0));
  return { inside: Math.max(...inside), outside: Math.max(...outside), count: inside.length, all: [inside, outside].map((v) => v.map(Math.round).join('/')) };
}

/** Whether the page's Workers come down to `n` within 3 s (Playwright hears of a terminated one
 * a little later). */
async function workersDownTo(page, n) {
  for (let i = 0; i < 30 && page.workers().length > n; i++) await page.waitForTimeout(100);
  return page.workers().length === n;
}

/** Main-thread JS heap of the page (CDP Performance.getMetrics), bytes. */
async function mainHeap(page) {
  const cdp = await page.context().newCDPSession(page);
  await cdp.send('Performance.enable');
  const { metrics } = await cdp.send('Performance.getMetrics');
  await cdp.detach();
  return metrics.find((m) => m.name === 'JSHeapUsedSize').value;
}

/**
 * Writes the big track file (once; kept in out/ for the next run): BIG.frames frames of
 * BIG.features features seen by a still camera, each track living BIG.life frames, pixels with
 * six decimals. Written in 1 MB pieces to a temporary, renamed when complete.
 */
function bigTrackFile() {
  if (existsSync(BIG_TRACKS)) return { bytes: statSync(BIG_TRACKS).size, seconds: 0, cached: true };
  const t0 = Date.now();
  let seed = 12345;
  const random = () => (seed = (Math.imul(seed, 1103515245) + 12345) >>> 0) / 4294967296;
  const tmp = `${BIG_TRACKS}.tmp`;
  const fd = openSync(tmp, 'w');
  let piece = '# frame feature dim value: generated by tests/browser/page.test.mjs (a still 640x480 camera)\n';
  for (let f = 0; f < BIG.frames; f++) {
    for (let k = 0; k < BIG.features; k++) {
      const id = k + BIG.features * Math.floor((f + 4 * k) / BIG.life);
      const h = Math.imul(id + 1, 2654435761) >>> 0; // the feature's pixel, from its id
      const u = 20 + (h % 600) + (random() - 0.5);
      const v = 20 + ((h >>> 12) % 440) + (random() - 0.5);
      piece += `${f} ${id} 0 ${u.toFixed(6)}\n${f} ${id} 1 ${v.toFixed(6)}\n`;
    }
    if (piece.length > MB) {
      writeSync(fd, piece);
      piece = '';
    }
  }
  writeSync(fd, piece);
  closeSync(fd);
  renameSync(tmp, BIG_TRACKS);
  return { bytes: statSync(BIG_TRACKS).size, seconds: (Date.now() - t0) / 1000, cached: false };
}

/** The lines of a tidy CSV without their last column (`time_ms`, the only one that differs
 * between runs; it is never quoted). */
const withoutTime = (csv) => csv.split('\n').filter((l) => l !== '').map((l) => l.replace(/,[^,]*$/, ''));

/** The first line where two CSVs (without their time column) differ, or null. */
function csvDifference(a, b) {
  const [x, y] = [withoutTime(a), withoutTime(b)];
  for (let i = 0; i < Math.max(x.length, y.length); i++) {
    if (x[i] !== y[i]) return `line ${i + 1}: ${x[i] ?? '(none)'} ≠ ${y[i] ?? '(none)'}`;
  }
  return null;
}

/** `monoslam sweep EXPERIMENT --out DIR` with the native build (in a fresh DIR): its
 * summary.csv, or null when the binary has not been built. */
async function nativeSweep(experiment, dir) {
  if (!existsSync(NATIVE)) return null;
  rmSync(dir, { recursive: true, force: true });
  const r = spawnSync(NATIVE, ['sweep', experiment, '--out', dir], { encoding: 'utf8', timeout: 60000 });
  if (r.status !== 0) throw new Error(`monoslam sweep ${path.basename(experiment)} failed (${r.status}): ${(r.stderr || r.stdout).trim().split('\n').at(-1)}`);
  return readFile(path.join(dir, 'summary.csv'), 'utf8');
}

/** The Experiments panel's progress box (its data attributes) and the plot's. */
const experimentState = (page) => page.evaluate(() => {
  const p = document.getElementById('exp-progress').dataset;
  const f = document.getElementById('exp-figure').dataset;
  return {
    state: p.state, done: Number(p.done ?? 0), total: Number(p.total ?? 0), workers: Number(p.workers ?? 0), slots: Number(p.slots ?? 0), failed: Number(p.failed ?? 0),
    kind: f.kind, points: Number(f.points), runs: Number(f.runs), label: document.getElementById('exp-progress-label').textContent,
  };
});

/** Waits until the panel has checked its experiment; resolves to its summary ({state, runs,
 * error}). */
async function experimentReady(page) {
  await page.waitForFunction(() => ['ready', 'error'].includes(document.getElementById('exp-summary').dataset.state), null, { timeout: 15000 });
  return page.evaluate(() => {
    const error = document.getElementById('exp-error');
    return { ...document.getElementById('exp-summary').dataset, error: error.hidden ? null : error.textContent };
  });
}

/** Sets a number box of the panel as a user does (its value, then a change event). */
async function setNumber(page, id, value) {
  await page.fill(`#${id}`, String(value));
  await page.dispatchEvent(`#${id}`, 'change');
}

/** Records, in the page, the Experiments panel's progress every 25 ms: window.__expSamples. */
async function sampleExperiment(page) {
  await page.evaluate(() => {
    window.__expSamples = [];
    const take = () => {
      const p = document.getElementById('exp-progress').dataset;
      const f = document.getElementById('exp-figure').dataset;
      window.__expSamples.push({ t: performance.now(), state: p.state, done: Number(p.done), workers: Number(p.workers), runs: Number(f.runs), points: Number(f.points) });
    };
    clearInterval(window.__expSampler);
    window.__expSampler = setInterval(take, 25);
  });
}

/** Toggles the experiment JSON box `n` times (an even number leaves it as it was): the in-page
 * latencies (recordClickLatencies) and, from here, the time until the toggle is seen. */
async function toggleLatencies(page, n) {
  await page.evaluate(() => window.__clickLatencies.splice(0));
  const outside = [];
  for (let i = 0; i < n; i++) {
    const before = await page.evaluate(() => document.getElementById('exp-json-box').open);
    const t0 = performance.now();
    await page.click('#exp-json-box > summary');
    await page.waitForFunction((b) => document.getElementById('exp-json-box').open !== b, before);
    outside.push(performance.now() - t0);
    await page.waitForTimeout(60);
  }
  const inside = await page.evaluate(() => window.__clickLatencies.splice(0));
  return { inside: Math.max(...inside), outside: Math.max(...outside), all: [inside, outside].map((v) => v.map(Math.round).join('/')) };
}

/** The frames [from, to) where troubleTracks moves every observation far from its track. */
const TROUBLE = { from: 150, to: 160, seed: 7 };

/** A track file with trouble: `tracks` with each feature's u (or v) moved by a random ±60…140 px
 * (its own, so that no motion explains them all) in the TROUBLE frames: the gate rejects them. */
function troubleTracks(tracks) {
  let seed = TROUBLE.seed;
  const random = () => (seed = (Math.imul(seed, 1103515245) + 12345) >>> 0) / 4294967296;
  const offsets = new Map();
  return tracks.split('\n').map((l) => {
    const p = l.split(' ');
    if (l.startsWith('#') || p.length !== 4 || Number(p[0]) < TROUBLE.from || Number(p[0]) >= TROUBLE.to) return l;
    const key = `${p[1]} ${p[2]}`;
    if (!offsets.has(key)) offsets.set(key, (random() < 0.5 ? -1 : 1) * (60 + 80 * random()));
    return `${p[0]} ${p[1]} ${p[2]} ${(Number(p[3]) + offsets.get(key)).toFixed(3)}`;
  }).join('\n');
}

/** The run input of uploaded tracks with `configText` (a scene file as the config), no truth,
 * the default parameters: what the page runs for troubleTracks. */
function troubleInput(configText) {
  const file = JSON.parse(configText);
  const source = { kind: 'upload', key: 'upload', name: 'jumps.txt', tracks: { name: 'jumps.txt' }, config: { name: 'room.json', text: configText, file }, truth: null, file };
  return { ...runInput(source, defaultsFor(file, { isScene: false, hasTruth: false })), truthPoints: null };
}

/** A smooth camera path as a TUM file: `n` poses at 30 Hz, moving forward and swaying, turning
 * slowly about the vertical (y) axis; one timestamp left out after pose `gap` (a dropped frame:
 * an irregular step). */
function smoothPath(n, gap) {
  const lines = ['# timestamp tx ty tz qx qy qz qw: made by tests/browser/page.test.mjs'];
  for (let i = 0, k = 0; i < n; i++, k++) {
    if (i === gap) k += 1;
    const t = k / 30;
    const yaw = 0.25 * Math.sin(t / 2);
    lines.push([t.toFixed(6), 0.6 * Math.sin(t / 1.5), 0.1 * Math.sin(t), 0.3 * t, 0, Math.sin(yaw / 2), 0, Math.cos(yaw / 2)].map((v) => (typeof v === 'number' ? Number(v.toFixed(9)) : v)).join(' '));
  }
  return `${lines.join('\n')}\n`;
}

/** In the page: the opaque pixels of the column at canvas x `x` of the plot `id`'s canvas. */
const columnInk = (page, id, x) => page.evaluate(([id, x]) => {
  const canvas = document.querySelector(`#${id} canvas`);
  const data = canvas.getContext('2d').getImageData(x, 0, 1, canvas.height).data;
  let n = 0;
  for (let i = 3; i < data.length; i += 4) if (data[i] > 0) n += 1;
  return { ink: n, height: canvas.height };
}, [id, x]);

/** The screens the layout is checked at: a phone, a tablet, a laptop. */
const SCREENS = [{ width: 390, height: 844 }, { width: 768, height: 1024 }, { width: 1366, height: 768 }];
/** A touch target is at least this big (CSS px) where the page lays out for narrow or touch
 * screens (below 900 px). */
const TOUCH_PX = 44;
/** What a number box needs beside its text: Chromium's spin buttons (CSS px). */
const SPIN_PX = 15;

/**
 * The page's layout as laid out now: the boxes of the views, the plots and the panel's sections
 * (and which of them overlap), whether each view and plot is drawn (its canvas's inked pixels;
 * for a plot, the pixels of its series' colours), the status line and the fps, the number
 * boxes whose value does not fit, and the touch targets smaller than TOUCH_PX.
 */
const layoutOf = (page) => page.evaluate(({ TOUCH_PX, SPIN_PX }) => {
  const shown = (el) => el.getClientRects().length > 0 && getComputedStyle(el).visibility !== 'hidden';
  const rect = (el) => {
    const r = el.getBoundingClientRect();
    return { left: r.left, top: r.top + scrollY, right: r.right, bottom: r.bottom + scrollY, width: r.width, height: r.height };
  };
  const name = (el) => el.id || [...el.classList].join('.') + (el.querySelector('h2') ? `:${el.querySelector('h2').textContent}` : '');
  const parts = [...document.querySelectorAll('header, .tabs, .controls, #camera-view, #top-view, #side-view, .view-options, #health, #plots > .plot, .sidebar > section')].filter(shown);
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
  for (const el of document.querySelectorAll('button, select, input, [role=tab], a.preset, summary')) {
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
  };
}, { TOUCH_PX, SPIN_PX });

/** Whether the page answers within `ms` (a script looping on a canvas would never). */
const answers = (page, ms = 3000) => Promise.race([
  page.evaluate(() => new Promise((r) => requestAnimationFrame(() => r(true)))),
  new Promise((r) => setTimeout(() => r(false), ms)),
]);

/** The controls and images with no accessible name, from Chromium's accessibility tree (CDP
 * Accessibility.getFullAXTree): [role, tag#id]; and how many of each role were looked at. The
 * select's own popup (MenuListPopup, a pseudo-element of the engine) is not a control. */
/** The pixels of the canvas `id` (for the 3-D view's WebGL one, preserveDrawingBuffer), read
 * through an image of it: the share inked (opaque and not near-white), every 7th pixel's colour,
 * its data attributes (the 3-D view's webgl, orbit and map points), its box and the page's
 * scroll width. */
function canvasPixels(page, id) {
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

async function unnamedInAxTree(page) {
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

// ---- the cases ----------------------------------------------------------------------------------

async function main() {
  await init({ module_or_path: await readFile(path.join(ROOT, packageDir, 'monoslam_bg.wasm')) });
  initParams(wasm); // as the page does before its panel is built
  await mkdir(SHOTS, { recursive: true });
  // The DOM-free parts first, in Node: they are the page's maths.
  await check('geometry: 2-σ ellipse, covariance projection', () => {
    const close = (a, b) => Math.abs(a - b) < 1e-12;
    const e = ellipseFromCovariance(4, 0, 1, 2);
    assert(close(e.rx, 4) && close(e.ry, 2) && close(e.angle, 0), `diag(4, 1): ${JSON.stringify(e)}`);
    // [[2, 1], [1, 2]] has eigenvalues 3 and 1, the major axis at 45°.
    const r = ellipseFromCovariance(2, 1, 2, 1);
    assert(close(r.rx, Math.sqrt(3)) && close(r.ry, 1) && close(r.angle, Math.PI / 4), `[[2,1],[1,2]]: ${JSON.stringify(r)}`);
    const P = [[1, 0.5, 0.2], [0.5, 2, 0.3], [0.2, 0.3, 3]];
    const [a, b, d] = projectCovariance(P, [1, 0, 0], [0, 0, -1]);
    assert(a === 1 && b === -0.2 && d === 3, `projection onto (x, −z): ${[a, b, d]}`);
  });

  await check('the parameter panel\'s filter fields and defaults are the library\'s (wasm filterSchema)', () => {
    const schema = wasm.filterSchema();
    initParams(wasm);
    const filter = GROUPS.find((g) => g.group === 'filter').fields;
    const ransac = GROUPS.find((g) => g.group === 'ransac').fields;
    const plain = schema.filter((f) => f.kind !== 'section');
    assert(JSON.stringify(filter.map((f) => f.key)) === JSON.stringify(plain.map((f) => f.key)), `filter fields ${filter.map((f) => f.key)}`);
    assert(ransac[0].key === 'enabled' && ransac.slice(1).map((f) => f.key).join() === 'threshold,probability,max_hypotheses,seed,joint_test', `RANSAC fields ${ransac.map((f) => f.key)}`);
    // The defaults are the ones the library fills in for a config without a filter section.
    const parsed = wasm.parseConfig(JSON.stringify({ camera: PLAIN_CAMERA }), 'plain.json');
    assert(parsed.pixelStd === FILTER_DEFAULTS.pixel_std && parsed.gateChi2 === FILTER_DEFAULTS.gate_chi2 && parsed.fps === FILTER_DEFAULTS.fps, `parseConfig ${JSON.stringify(parsed)}, defaults ${JSON.stringify(FILTER_DEFAULTS)}`);
    // RANSAC is on by default when the schema's default "ransac" is an object (null: off).
    const ransacDefault = schema.find((f) => f.key === 'ransac').default;
    assert(RANSAC_DEFAULTS.enabled === (ransacDefault !== null) && RANSAC_DEFAULTS.threshold === (ransacDefault?.threshold ?? null) && RANSAC_DEFAULTS.probability === 0.99, `RANSAC defaults ${JSON.stringify(RANSAC_DEFAULTS)}, the schema's ${JSON.stringify(ransacDefault)}`);
    const parsedRansac = wasm.effectiveFilter(JSON.stringify({ camera: PLAIN_CAMERA }), 'plain.json').ransac;
    assert((parsedRansac !== null) === RANSAC_DEFAULTS.enabled, `the library's default ransac ${JSON.stringify(parsedRansac)}, the panel's enabled ${RANSAC_DEFAULTS.enabled}`);
    const gate = filter.find((f) => f.key === 'gate_chi2');
    assert(gate.nullable === 'no gate' && gate.type === 'number', `gate_chi2 ${JSON.stringify(gate)}`);
    return `${filter.length} filter fields and ${ransac.length - 1} RANSAC fields from the schema; defaults as parseConfig's`;
  });

  await check('compare.js reads and writes the query\'s compare pair: filter and RANSAC parameters only (the tracks stay the same), labels by the values', () => {
    const ok = parseCompare('filter.linearization:observability_constrained;ransac.enabled:true');
    assert(ok.errors.length === 0 && JSON.stringify(ok.overrides) === JSON.stringify([{ group: 'filter', key: 'linearization', value: 'observability_constrained' }, { group: 'ransac', key: 'enabled', value: true }]), JSON.stringify(ok));
    assert(formatCompare(ok.overrides) === 'filter.linearization:observability_constrained;ransac.enabled:true' && formatCompare([]) === undefined, formatCompare(ok.overrides));
    const bad = parseCompare('noise.seed:3;filter.nope:1;filter.linearization:sideways;filter.pixel_std');
    assert(bad.overrides.length === 0 && bad.errors.length === 4 && bad.errors[0].includes('changes the tracks'), JSON.stringify(bad.errors));
    const params = { filter: { ...FILTER_DEFAULTS, linearization: 'standard' } };
    const labels = runLabels(params, parseCompare('filter.linearization:observability_constrained').overrides);
    const same = runLabels(params, parseCompare('filter.linearization:standard').overrides);
    const numeric = runLabels(params, parseCompare('filter.pixel_std:2').overrides);
    assert(labels.join('|') === 'standard EKF|OC-EKF' && same[1] === 'standard EKF (again)' && numeric.join('|') === `pixel_std ${FILTER_DEFAULTS.pixel_std}|pixel_std 2`, `${labels} / ${same} / ${numeric}`);
    return `${labels.join(' vs ')}; ${bad.errors.length} bad items reported`;
  });

  // What the Worker does, in Node: simulate into a TrackSet, run, rows into the series.
  const roomText = wasm.exampleScene('room');
  const roomSource = { kind: 'example', key: 'room', name: 'room.json', text: roomText, file: JSON.parse(roomText) };
  const roomInput = runInput(roomSource, defaultsFor(roomSource.file, { isScene: true, hasTruth: true }));
  const roomSim = wasm.simulate(roomInput.sceneJson);
  const roomSet = wasm.TrackSet.fromText(roomSim.tracks, 'room.txt');
  const roomRunInput = { ...roomInput, truthTum: roomSim.truthTum, truthPoints: roomSim.truthPoints };
  const roomRows = [];

  await check('the page\'s engine (the wasm Runner, in Node) gives the CLI report\'s rows, summary, trajectory and map', () => {
    const run = new Run(wasm, roomSet, roomRunInput);
    const series = new Series();
    const retired = [];
    for (let s = run.step(); s; s = run.step()) {
      series.push(s.row);
      roomRows.push(s.row);
      retired.push(...s.retired);
    }
    const m = run.summary();
    const tum = run.trajectoryTum();
    const mapText = run.mapText();
    const report = run.report();
    run.free();
    assert(run.error === null && report.per_frame.length === roomRows.length && series.frame.length === roomRows.length, 'frame counts differ');
    // The same engine: the rows are the report's lines, exactly.
    const [low, high] = wasm.chi2Band(3);
    report.per_frame.forEach((f, i) => {
      const r = roomRows[i];
      const pairs = [
        ['frame', f.frame, r.frame], ['nees', f.nees, r.nees], ['position_error', f.position_error, r.positionError],
        ['reprojection_rms', f.reprojection_rms, r.reprojectionRms], ['nis_dof', f.nis_dof, r.nisDof],
        ['nis / dof', f.nis === null ? null : f.nis / f.nis_dof, r.nisPerDof], ['features_in_state', f.features_in_state, r.featuresInState],
        ['measured', f.measured, r.measured], ['rejected', f.rejected, r.rejected], ['rejected_by_ransac', f.rejected_by_ransac, r.rejectedByRansac],
      ];
      for (const [key, want, got] of pairs) {
        const same = key === 'nis / dof' ? (want === null) === (got === null) && (want === null || Math.abs(want - got) <= 1e-12 * Math.abs(want)) : want === got;
        assert(same, `frame ${f.frame}: ${key} ${got}, the report's ${want}`);
      }
      assert(f.position.every((v, k) => v === r.position[k]), `frame ${f.frame}: position`);
      assert(r.neesLow === low && r.neesHigh === high, `frame ${f.frame}: NEES band [${r.neesLow}, ${r.neesHigh}], chi2Band(3) [${low}, ${high}]`);
      if (r.nisPerDof !== null) {
        const [a, b] = wasm.chi2Band(r.nisDof);
        assert(Math.abs(r.nisLow - a / r.nisDof) < 1e-12 && Math.abs(r.nisHigh - b / r.nisDof) < 1e-12, `frame ${f.frame}: NIS band`);
      }
    });
    const x = report.metrics;
    const close = (a, b) => Math.abs(a - b) <= 1e-12 * Math.max(Math.abs(b), 1);
    assert(m.frames === x.frames && close(m.reprojectionRms, x.reprojection_rms) && close(m.meanNisPerDof, x.mean_nis) && close(m.meanNees, x.mean_nees) && close(m.ateRaw, x.ate_rmse),
      `summary ${JSON.stringify(m)} against the report's metrics`);
    assert(m.rejected === x.rejected && m.rejectedByGate === x.rejected_by_gate && m.rejectedByRansac === x.rejected_by_ransac && m.error === null, 'rejection counts differ');
    // The trajectory file: the report's poses, one line per frame (TUM: t x y z qx qy qz qw).
    const poses = dataLines(tum).map((l) => l.split(' ').map(Number));
    assert(tum.startsWith('# ') && poses.length === report.per_frame.length, `trajectory: ${poses.length} poses`);
    report.per_frame.forEach((f, i) => {
      const p = poses[i];
      const want = [f.frame / roomInput.fps, ...f.position, f.rotation[1], f.rotation[2], f.rotation[3], f.rotation[0]];
      assert(want.every((v, k) => Math.abs(v - p[k]) <= 1e-12 * Math.max(Math.abs(v), 1)), `trajectory line ${i + 1}: ${p} ≠ ${want}`);
    });
    // The map file: `monoslam run --map-all`'s header, each feature once, the deleted ones too.
    const mapLines = dataLines(mapText);
    const ids = mapLines.map((l) => Number(l.split(' ')[0]));
    assert(mapText.split('\n')[0] === '# id x y z (world coordinates)', `map header ${mapText.split('\n')[0]}`);
    assert(new Set(ids).size === ids.length && retired.every((p) => !p.position || ids.includes(p.id)), 'map: an id twice, or a deleted feature missing');
    return `${roomRows.length} rows equal to the report's lines; summary equal to its metrics (reprojection RMS ${m.reprojectionRms.toFixed(4)} px); ${poses.length} poses, ${mapLines.length} map points (${retired.length} deleted)`;
  });

  await check('runSlamTracks (over a TrackSet) gives runSlam\'s report, with progress', () => {
    const options = { truthPoints: roomSim.truthPoints, initFromTruth: true, filter: roomInput.filterJson };
    const a = wasm.runSlam(roomSim.tracks, roomInput.configJson, roomSim.truthTum, options);
    const calls = [];
    const b = wasm.runSlamTracks(roomSet, roomInput.configJson, roomSim.truthTum, options, (done, total) => calls.push([done, total]));
    delete a.timing;
    delete b.timing;
    assert(JSON.stringify(a) === JSON.stringify(b), 'the reports differ');
    assert(calls.length === 100 && calls.at(-1)[0] === 300 && calls.at(-1)[1] === 300, `progress calls: ${calls.length}, last ${calls.at(-1)}`);
    return `same report; ${calls.length} progress calls`;
  });

  await check('the series thinned for long runs keeps every stride-th row', () => {
    const full = new Series();
    const thin = new Series(16);
    for (const r of roomRows) {
      full.push(r);
      thin.push(r);
    }
    assert(full.frame.length === roomRows.length && thin.rows === roomRows.length, `${full.frame.length} points of ${roomRows.length} rows`);
    assert(thin.frame.length <= 16 && thin.stride === 32, `${thin.frame.length} points, stride ${thin.stride}`);
    assert(thin.frame.every((f, i) => f === full.frame[i * thin.stride] && thin.nees[i] === full.nees[i * thin.stride]), 'thinned rows are not every stride-th');
    return `300 rows into ${thin.frame.length} points (every ${thin.stride}th)`;
  });

  await check('a bool field of the filter group (recovery) is in the panel and round-trips through the query', () => {
    const field = GROUPS.find((g) => g.group === 'filter').fields.find((f) => f.key === 'recovery');
    assert(field && field.type === 'bool' && FILTER_DEFAULTS.recovery === true, `recovery: ${JSON.stringify(field)}, default ${FILTER_DEFAULTS.recovery}`);
    const defaults = defaultsFor(roomSource.file, { isScene: true, hasTruth: true });
    const off = applyOverrides(defaults, [{ group: 'filter', key: 'recovery', value: false }]);
    const query = toQuery('room', off, defaults);
    assert(new URLSearchParams(query).get('filter.recovery') === 'false', `query ${query}`);
    const back = fromQuery(`?${query}`);
    assert(back.errors.length === 0 && JSON.stringify(back.overrides) === '[{"group":"filter","key":"recovery","value":false}]', `read back: ${JSON.stringify(back)}`);
    assert(!new URLSearchParams(toQuery('room', defaults, defaults)).has('filter.recovery'), 'the default is in the query');
    assert(JSON.parse(runInput(roomSource, off).filterJson).recovery === false, 'the run\'s filter does not get recovery false');
    assert(fromQuery('?filter.recovery=maybe').errors[0]?.includes('expected true or false'), 'a bad bool is not reported');
    return query;
  });

  await check('the run\'s health (wasm Runner.health, as the Worker sends it) is the report\'s; a run with a bad stretch is not trusted', () => {
    const run = new Run(wasm, roomSet, roomRunInput);
    while (run.step());
    const health = run.health();
    const report = run.report();
    run.free();
    assert(JSON.stringify(health) === JSON.stringify(report.health), `health ${JSON.stringify(health)} ≠ the report's ${JSON.stringify(report.health)}`);
    assert(health.trusted === true && health.warnings.length === 0 && health.blind_frames === 0, `the room: ${JSON.stringify(health)}`);
    const bad = troubleTracks(roomSim.tracks);
    const set = wasm.TrackSet.fromText(bad, 'jumps.txt');
    const r = new Run(wasm, set, troubleInput(roomText));
    let recoveries = 0;
    for (let s = r.step(); s; s = r.step()) recoveries += s.estimate.recoveries > 0 ? 1 : 0;
    const h = r.health();
    r.free();
    set.free();
    const blind = h.warnings.filter((w) => w.kind === 'blind');
    assert(!h.trusted && blind.length >= 1 && blind[0].frames[0] >= TROUBLE.from && blind[0].frames[1] < TROUBLE.to, `the jumps: ${JSON.stringify(h)}`);
    assert(h.recovery_frames === recoveries && recoveries > 0, `${h.recovery_frames} recovery frames in the health, ${recoveries} estimates with recoveries`);
    return `the room: trusted, no warning, equal to the report's health; observations jumping in frames ${TROUBLE.from}–${TROUBLE.to - 1}: NOT TRUSTED, "${blind[0].message.slice(0, 60)}…", ${recoveries} frames with recoveries`;
  });

  await check('experiments (DOM-free, in Node): the builder, the points, the CSV and the band statistics agree with the wasm', async () => {
    const built = buildExperiment({ scene: 'room', param: 'noise.pixel_std', from: 0.5, to: 2, values: 4, spacing: 'linear', seeds: 3 }, wasm.builtinScenes());
    assert(JSON.stringify(built.spec.grid) === '{"noise.pixel_std":[0.5,1,1.5,2]}' && built.spec.seeds === 3, `built: ${JSON.stringify(built.spec)}`);
    assert(JSON.stringify(JSON.parse(built.text)) === JSON.stringify(built.spec), 'the JSON text is not the experiment');
    const log = rangeValues({ from: 0.25, to: 4, values: 5, spacing: 'log' });
    assert(JSON.stringify(log) === '[0.25,0.5,1,2,4]', `log values ${log}`);
    let refused = null;
    try {
      rangeValues({ from: 0, to: 1, values: 3, spacing: 'log' }, { path: 'outliers.fraction' });
    } catch (e) {
      refused = e.message;
    }
    assert(refused?.includes('log spacing'), `log spacing from 0: ${refused}`);
    const e = new wasm.Experiment(built.text);
    assert(e.runCount === 12 && e.pointCount === 4 && e.parameters().join() === 'noise.pixel_std', `wasm: ${e.runCount} runs`);
    e.free();
    // Every shipped file is listed; the points and seeds read back from each one's JSON are the
    // wasm's (its run labels).
    const files = (await readdir(path.join(ROOT, 'examples', 'experiments'))).filter((f) => f.endsWith('.json')).sort();
    assert(JSON.stringify(files) === JSON.stringify(SHIPPED.map((x) => x.file).sort()), `examples/experiments/ has ${files}, the panel lists ${SHIPPED.map((x) => x.file)}`);
    let labels = 0;
    let readable = 0;
    for (const file of files) {
      const text = await readFile(path.join(ROOT, 'examples', 'experiments', file), 'utf8');
      // The files it refers to, read beside it as the page fetches them; without them it says
      // which it needs.
      const refs = wasm.experimentFiles(text);
      const given = {};
      for (const ref of refs) given[ref] = await readFile(path.join(ROOT, 'examples', 'experiments', ref), 'utf8');
      if (refs.length) {
        let message = null;
        try {
          new wasm.Experiment(text, null).free();
        } catch (err) {
          message = err.message;
        }
        assert(message?.includes(`the page needs the file \`${refs[0]}\``), `${file} without its files: ${message}`);
      }
      const x = new wasm.Experiment(text, given);
      readable += 1;
      const meta = { parameters: x.parameters(), pointCount: x.pointCount, seeds: x.runCount / x.pointCount };
      meta.points = x.points();
      meta.seedList = x.seeds();
      assert(meta.points.length === meta.pointCount && meta.seedList.length === meta.seeds, `${file}: ${meta.points.length} points, ${meta.seedList.length} seeds`);
      // The wasm writes a value as JSON does (1.0 stays 1.0): compare numbers as numbers.
      const norm = (l) => l.replace(/=(-?[\d.e+-]+)/g, (_, v) => `=${Number(v)}`);
      for (let i = 0; i < x.runCount; i++) {
        assert(norm(x.label(i)) === norm(runLabel(meta, i)) && x.pointOf(i) === Math.floor(i / meta.seeds), `${file} run ${i}: ${x.label(i)} ≠ ${runLabel(meta, i)}`);
        labels += 1;
      }
      x.free();
    }
    // The CSV's fields, quoted ones too.
    const fields = csvFields('"noise.pixel_std,filter.pixel_std",seed,"a ""b"" c",,x');
    assert(JSON.stringify(fields) === JSON.stringify(['noise.pixel_std,filter.pixel_std', 'seed', 'a "b" c', '', 'x']), `fields ${JSON.stringify(fields)}`);
    // The wasm spread (what the plots draw over seeds) is the wasm band's, over per-frame files
    // of one frame each; non-finite values are left out, none gives null.
    const values = [0.3, 2.5, 1.1, 0.7, 9, 4.25, 0.05];
    const csvs = values.map((v) => `frame,position_error,reprojection_rms,nis,nis_dof,nees,features_in_state,measured,rejected\n0,${v},1,1,2,1,1,1,0\n`);
    const band = wasm.experimentBand(csvs, 'position_error');
    const spread = wasm.spread([...values, NaN, Infinity]);
    for (const k of ['mean', 'low', 'high']) assert(band[k][0] === spread[k], `${k}: band ${band[k][0]}, spread ${spread[k]}`);
    assert(spread.n === values.length && wasm.spread([]) === null, `spread n ${spread.n}, of none ${wasm.spread([])}`);
    // The results of the golden experiment, its runs done here in another order, give its CSV.
    const golden = await readFile(GOLDEN_EXPERIMENT, 'utf8');
    const g = new wasm.Experiment(golden);
    const results = new ExperimentResults({ header: g.header(), parameters: g.parameters(), runCount: g.runCount, pointCount: g.pointCount, seeds: g.runCount / g.pointCount }, wasm);
    for (const i of [5, 0, 3, 1, 4, 2]) results.add({ index: i, ...g.run(i) });
    g.free();
    const diff = csvDifference(results.csv(), await readFile(GOLDEN_SUMMARY, 'utf8'));
    assert(results.complete && diff === null, `the golden CSV from runs out of order: ${diff}`);
    const ate = results.stats(METRICS[0]);
    const v = results.values[0];
    const pct = METRICS[0].value(v, wasm);
    assert(METRICS[0].key === 'ate_pct' && Math.abs(pct - (100 * v.ate_rmse_sim3) / v.trajectory_length) < 1e-12 * pct, `ate_pct ${pct} of ${JSON.stringify(v)}`);
    assert(ate.length === 2 && ate.every((st) => st.runs === 3 && st.count === 3 && st.low <= st.mean && st.mean <= st.high), `stats ${JSON.stringify(ate)}`);
    return `builder values and JSON; ${files.length} shipped files listed, ${labels} run labels of ${readable} of them from the wasm Experiment's points and seeds; the wasm spread equal to the wasm band; the golden CSV from 6 runs done out of order`;
  });

  await check('experiments (DOM-free, in Node): the χ² band of an S-run average NEES and the share of frames inside it (experimentAneesInBand) are the sweep\'s; the new metrics and the untrusted count', async () => {
    const header = 'frame,position_error,reprojection_rms,nis,nis_dof,nees,features_in_state,measured,rejected';
    const csvOf = (nees) => `${header}\n${nees.map((v, k) => `${k},0.1,1,1,2,${v ?? ''},1,1,0`).join('\n')}\n`;
    // The band for S runs is [χ²₀.₀₂₅(3S), χ²₀.₉₇₅(3S)] / S (quantiles from the standard tables).
    const tables = { 1: [0.215795, 9.348404], 3: [2.700389, 19.022768], 20: [40.481749, 83.297675] };
    const shown = [];
    for (const [S, [q0, q1]] of Object.entries(tables).map(([k, v]) => [Number(k), v])) {
      const a = wasm.experimentAneesInBand(Array.from({ length: S }, () => csvOf([3, 3])));
      assert(Math.abs(a.low - q0 / S) < 1e-5 && Math.abs(a.high - q1 / S) < 1e-5, `S = ${S}: band ${a.low} … ${a.high}, the tables give ${q0 / S} … ${q1 / S}`);
      assert(a.low === wasm.chi2Quantile(0.025, 3 * S) / S && a.high === wasm.chi2Quantile(0.975, 3 * S) / S, `S = ${S}: not chi2Quantile's`);
      assert(a.runs === S && a.frames === 2 && a.inside === 2 && a.share === 1, `S = ${S}: ${JSON.stringify(a)}`);
      shown.push(`S = ${S}: [${a.low.toFixed(3)}, ${a.high.toFixed(3)}]`);
    }
    // Two runs: means 3 (inside), 15 (above), a frame one run lacks (left out), 0.1 (below), 7 (inside).
    const two = wasm.experimentAneesInBand([csvOf([3, 10, null, 0.1, 7]), csvOf([3, 20, 3, 0.1, 7])]);
    assert(two.frames === 4 && two.inside === 2 && two.share === 0.5, `two runs: ${JSON.stringify(two)}`);
    assert(wasm.experimentAneesInBand([csvOf([null, null])]) === null && wasm.experimentAneesInBand([]) === null, 'no NEES (or no runs) is not null');
    // The golden experiment: the new metrics read the CSV's columns; untrusted counts trusted = false.
    const golden = await readFile(GOLDEN_EXPERIMENT, 'utf8');
    const g = new wasm.Experiment(golden);
    const meta = { header: g.header(), parameters: g.parameters(), runCount: g.runCount, pointCount: g.pointCount, seeds: g.runCount / g.pointCount };
    const results = new ExperimentResults(meta, wasm);
    const runs = [];
    for (let i = 0; i < g.runCount; i++) {
      const r = g.run(i);
      runs.push(r);
      results.add({ index: i, ...r });
    }
    g.free();
    const metric = (key) => METRICS.find((m) => m.key === key);
    for (const key of ['mean_nees_orientation', 'mean_nees_pose', 'scale_in_2sigma_pct', 'scale_std']) assert(metric(key), `no metric ${key}`);
    const v = results.values[0];
    assert(metric('scale_in_2sigma_pct').value(v) === 100 * v.scale_in_2sigma && metric('mean_nees_orientation').value(v) === v.mean_nees_orientation && metric('scale_std').value(v) === v.scale_std, `the new metrics of ${JSON.stringify(v)}`);
    const stats = results.stats(metric('mean_nees_orientation'));
    for (let p = 0; p < meta.pointCount; p++) {
      const want = results.values.filter((x, i) => Math.floor(i / meta.seeds) === p && x.trusted === false).length;
      assert(stats[p].untrusted === want, `point ${p}: ${stats[p].untrusted} untrusted, the CSV has ${want}`);
    }
    // Fake a verdict: a run whose trusted is false is counted.
    const faked = new ExperimentResults(meta, wasm);
    runs.forEach((r, i) => faked.add({ index: i, ...r, row: i === 1 ? r.row.replace(/,(true|false),([^,]*)$/, ',false,$2') : r.row }));
    assert(faked.stats(METRICS[0])[0].untrusted === stats[0].untrusted + (results.values[1].trusted === false ? 0 : 1), 'a run made untrusted is not counted');
    // The CLI's "ANEES in band" on the same rows (its per-frame files), when it is built.
    let native = 'no target/release/monoslam: the CLI not compared';
    if (existsSync(NATIVE)) {
      const dir = path.join(ROOT, 'out', 'sweep-anees-native');
      rmSync(dir, { recursive: true, force: true });
      const r = spawnSync(NATIVE, ['sweep', GOLDEN_EXPERIMENT, '--out', dir], { encoding: 'utf8', timeout: 60000 });
      assert(r.status === 0, `monoslam sweep: ${r.stderr}`);
      const lines = r.stdout.split('\n').filter((l) => /^ {2}noise\.pixel_std = /.test(l));
      assert(lines.length === meta.pointCount, `the table: ${r.stdout}`);
      const got = [];
      for (let p = 0; p < meta.pointCount; p++) {
        const ids = runs.filter((x) => x.point === p).map((x) => x.id);
        const csvs = await Promise.all(ids.map((id) => readFile(path.join(dir, 'runs', `${id}.frames.csv`), 'utf8')));
        const a = wasm.experimentAneesInBand(csvs);
        const page = wasm.experimentAneesInBand(runs.filter((x) => x.point === p).map((x) => x.framesCsv));
        // … ANEES in band, scale in 2σ, untrusted, diverged: the last four columns.
        const cli = lines[p].match(/(\d+) %\s+(?:\d+ %|—)\s+\d+\s+\d+\s*$/);
        assert(cli && Number(cli[1]) === Math.round(100 * a.share), `point ${p}: the CLI says "${lines[p].trim()}", the wasm ${100 * a.share} %`);
        assert(JSON.stringify(page) === JSON.stringify(a), `point ${p}: the wasm runs' ANEES ${JSON.stringify(page)}, the CLI's files' ${JSON.stringify(a)}`);
        got.push(`${(100 * a.share).toFixed(0)} % of ${a.frames}`);
      }
      native = `the CLI's "ANEES in band" equal to the wasm's on its per-frame files and on the wasm's runs (${got.join(', ')})`;
    }
    return `${shown.join('; ')}: the χ² tables and chi2Quantile; 2 runs: 2 of 4 frames inside; the new metrics and the untrusted count; ${native}`;
  });

  const started = await startServer();
  server = started.child;
  const base = started.base;
  let browser;
  try {
    browser = await chromium.launch({ executablePath: CHROMIUM, args: CHROMIUM_ARGS });
    let page;

    await check('the page loads with no console error and no failed request', async () => {
      page = await openPage(browser, `${base}/`);
      await page.waitForTimeout(500);
      assert(problems.length === 0, problems.join('; '));
      const s = await status(page);
      assert(s.state === 'playing', `expected to open playing, state is ${s.state}`);
      return `opens playing the room, ${s.total} frames`;
    });

    await check('the default scene plays at 30 fps or more and its plots fill; the frame budget (filter and drawing ms a frame) is shown', async () => {
      assert(page, 'no page');
      await page.waitForTimeout(1000);
      const a = { frames: Number((await status(page)).frames), t: Date.now() };
      await page.waitForTimeout(2000);
      const b = { frames: Number((await status(page)).frames), t: Date.now() };
      const fps = (b.frames - a.frames) / ((b.t - a.t) / 1000);
      const shown = await page.evaluate(() => document.getElementById('fps').dataset.fps);
      await page.screenshot({ path: path.join(SHOTS, 'room.png') });
      assert(b.frames >= 60, `only ${b.frames} frames after 3 s`);
      const points = await page.evaluate(() =>
        Object.fromEntries([...document.querySelectorAll('.plot[data-points]')].map((p) => [p.id, Number(p.dataset.points)])));
      for (const id of ['plot-error', 'plot-reprojection', 'plot-nis', 'plot-nees', 'plot-features']) {
        assert(points[id] >= 30, `${id} has ${points[id]} points after ${b.frames} frames`);
      }
      assert(fps >= 30, `measured ${fps.toFixed(1)} frames/s (the page shows ${shown})`);
      // The frame budget: the filter's time per frame (its Worker's) and the drawing's, shown.
      const budget = await page.evaluate(() => ({ ...document.getElementById('budget').dataset, text: document.getElementById('budget').textContent }));
      const filterMs = Number(budget.filterMs);
      const drawMs = Number(budget.drawMs);
      assert(filterMs > 0 && filterMs < 1000 && drawMs > 0 && drawMs < 1000 && budget.text === `filter ${filterMs.toFixed(1)} ms · drawing ${drawMs.toFixed(1)} ms a frame`, `the frame budget: ${JSON.stringify(budget)}`);
      return `${b.frames} frames after 3 s; measured ${fps.toFixed(1)} frames/s, the page shows ${shown}; "${budget.text}"`;
    });

    let changedUrl;
    await check('a parameter change re-runs from frame 0 and is in the URL; the URL reproduces it', async () => {
      const before = await status(page);
      const after = await page.evaluate(() => {
        const input = document.getElementById('p-filter-pixel_std');
        input.value = '2';
        input.dispatchEvent(new Event('change'));
        return { ...document.getElementById('status').dataset };
      });
      assert(after.run !== before.run, 'no new run');
      assert(after.frames === '0', `the new run starts at ${after.frames} frames, not 0`);
      changedUrl = page.url();
      assert(new URL(changedUrl).searchParams.get('filter.pixel_std') === '2', `URL is ${changedUrl}`);
      await page.waitForTimeout(400);
      assert(Number((await status(page)).frames) > 0, 'the new run does not play');
      const other = await openPage(browser, changedUrl);
      const value = await other.inputValue('#p-filter-pixel_std');
      const changed = await other.evaluate(() => document.getElementById('p-filter-pixel_std').closest('.field').classList.contains('changed'));
      await other.close();
      assert(value === '2', `the link opens with pixel_std ${value}`);
      assert(changed, 'the link\'s value is not marked as changed');
      return new URL(changedUrl).search;
    });

    await check('downloads: tracks, truth, estimate, map, report, PNG', async () => {
      await page.waitForFunction(() => Number(document.getElementById('status').dataset.frames) >= 40);
      await page.click('#play'); // pause, so that the estimate and the count agree
      // "paused" once the step the Worker may be doing has come back.
      await page.waitForFunction(() => document.getElementById('status').dataset.state === 'paused');
      const frames = Number((await status(page)).frames);
      const tracks = await download(page, 'dl-tracks');
      const parsed = wasm.parseTracks(tracks.bytes.toString(), tracks.name);
      assert(parsed.frames.length === 300, `tracks: ${parsed.frames.length} frames`);
      const truth = await download(page, 'dl-truth');
      assert(dataLines(truth.bytes.toString()).length === 300, 'truth: not 300 poses');
      assert(wasm.parseTruth(truth.bytes.toString(), 30, truth.name).length === 300, 'truth does not parse');
      const estimate = await download(page, 'dl-trajectory');
      const poses = dataLines(estimate.bytes.toString());
      assert(poses.length === frames, `estimate: ${poses.length} poses for ${frames} frames`);
      assert(poses.every((l) => l.split(' ').length === 8), 'estimate: a line without 8 fields');
      assert(wasm.parseTruth(estimate.bytes.toString(), 30, estimate.name).length === frames, 'estimate does not parse as TUM');
      const map = await download(page, 'dl-map');
      const mapLines = dataLines(map.bytes.toString());
      const number = '-?\\d+(\\.\\d+)?(e-?\\d+)?';
      assert(mapLines.length > 10, `map: ${mapLines.length} points`);
      assert(mapLines.every((l) => new RegExp(`^\\d+ ${number} ${number} ${number}$`).test(l)), 'map: a line that is not `id x y z`');
      assert(wasm.parsePoints(map.bytes.toString(), map.name).length === mapLines.length, 'map does not parse');
      // The same files as the page's engine writes in Node for the same parameters and frames.
      const params = applyOverrides(defaultsFor(roomSource.file, { isScene: true, hasTruth: true }), [{ group: 'filter', key: 'pixel_std', value: 2 }]);
      const mine = engineFiles(roomSet, { ...runInput(roomSource, params), truthTum: roomSim.truthTum, truthPoints: roomSim.truthPoints }, frames);
      assert(estimate.bytes.toString() === mine.tum, 'the estimate is not the engine\'s trajectory file');
      assert(map.bytes.toString() === mine.map, 'the map is not the engine\'s map file');
      const report = JSON.parse((await download(page, 'dl-report')).bytes.toString());
      assert(report.metrics && Array.isArray(report.per_frame) && report.timing, 'report: no metrics, per_frame or timing');
      assert(report.per_frame.length === 300 && report.error === null, `report: ${report.per_frame.length} frames, error ${report.error}`);
      const png = await download(page, 'dl-png');
      assert(png.bytes.subarray(0, 8).equals(Buffer.from([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a])), 'PNG signature');
      await writeFile(path.join(SHOTS, 'room-views.png'), png.bytes);
      return `${frames} poses, ${mapLines.length} map points, report mean NIS/dof ${report.metrics.mean_nis.toFixed(3)}, PNG ${png.bytes.length} bytes`;
    });
    await page?.close();

    await check('the pipelined playback (100 features in the state: the Worker steps the next frame while the page draws one): the status line never names a frame not drawn, and while playing changes at most every 100 ms; paused, the page shows every frame stepped and Step draws exactly the next one; the timeline stays at the frame it was moved to while the last steps come in', async () => {
      const page = await openPage(browser, `${base}/?filter.max_missed=100000&filter.target_measured=60`);
      // Each time the status line changes: its frame and the one the robot's-eye view drew.
      await page.evaluate(() => {
        const frameOf = (text) => /frame (\d+|—)/.exec(text ?? '')?.[1];
        // gaps: ms between consecutive texts that both say "playing" (set at most every 100 ms).
        window.statusChecks = { n: 0, bad: [], gaps: [], playingAt: null };
        new MutationObserver(() => {
          const text = document.getElementById('status').textContent;
          const now = performance.now();
          const c = window.statusChecks;
          if (text.startsWith('playing')) {
            if (c.playingAt !== null) c.gaps.push(now - c.playingAt);
            c.playingAt = now;
          } else c.playingAt = null;
          if (/timeline:/.test(document.getElementById('timeline-label').textContent)) return; // a past frame shown
          const said = frameOf(text);
          const drawn = frameOf(document.getElementById('camera-view').dataset.caption);
          window.statusChecks.n += 1;
          if (said !== drawn && window.statusChecks.bad.length < 5) window.statusChecks.bad.push(`status frame ${said}, drawn ${drawn}`);
        }).observe(document.getElementById('status'), { childList: true, characterData: true, subtree: true });
      });
      const frameOf = (text) => Number(/frame (\d+)/.exec(text)?.[1]);
      const shown = () => page.evaluate(() => ({ ...document.getElementById('status').dataset, text: document.getElementById('status').textContent, caption: document.getElementById('camera-view').dataset.caption, fps: document.getElementById('fps').textContent }));
      // Playing: at least 40 frames, and 15 changes of the status line seen (ten a second at most).
      await page.waitForFunction(() => Number(document.getElementById('status').dataset.frames) >= 40 && window.statusChecks.n >= 15, null, { timeout: 30000 });
      await page.click('#play'); // pause
      await page.waitForFunction(() => document.getElementById('status').dataset.state === 'paused', null, { timeout: 5000 });
      const paused = await shown();
      await page.waitForTimeout(300);
      const later = await shown();
      assert(later.frames === paused.frames && later.caption === paused.caption, `after the pause: ${paused.frames} frames, then ${later.frames}`);
      assert(frameOf(paused.text) === Number(paused.frames) - 1 && frameOf(paused.caption) === frameOf(paused.text), `paused: "${paused.text}", drawn "${paused.caption}"`);
      assert(/^paused \(last \d/.test(paused.fps), `the fps display says "${paused.fps}"`);
      const features = Number(/(\d+) features in the state/.exec(paused.text)?.[1]);
      // Step: exactly one more frame each time, drawn.
      let at = Number(paused.frames);
      for (let i = 0; i < 5; i++) {
        await page.click('#step');
        await page.waitForFunction((n) => Number(document.getElementById('status').dataset.frames) > n && document.getElementById('status').dataset.state === 'paused', at, { timeout: 5000 });
        await page.waitForTimeout(100);
        const s = await shown();
        assert(Number(s.frames) === at + 1 && frameOf(s.caption) === at && frameOf(s.text) === at, `Step from ${at} frames: ${s.frames} frames, "${s.text}", drawn "${s.caption}"`);
        at += 1;
      }
      // The timeline moved while playing: it pauses, and the steps asked for before come in
      // without taking the view back to the latest frame.
      await page.click('#play');
      await page.waitForFunction((n) => Number(document.getElementById('status').dataset.frames) > n + 10, at, { timeout: 10000 });
      await page.evaluate(() => {
        const s = document.getElementById('timeline');
        s.value = '10';
        s.dispatchEvent(new Event('input'));
      });
      await page.waitForFunction(() => /^frame 10 /.test(document.getElementById('camera-view').dataset.caption ?? '') && document.getElementById('status').dataset.state === 'paused', null, { timeout: 5000 });
      await page.waitForTimeout(300);
      const pinned = await shown();
      const checks = await page.evaluate(() => window.statusChecks);
      await page.close();
      assert(/^frame 10 /.test(pinned.caption), `the timeline's frame 10 was left for "${pinned.caption}"`);
      assert(checks.n > 20 && checks.bad.length === 0, `${checks.n} status changes; ${checks.bad.join('; ')}`);
      // While playing, the status text changes at most every LIVE_TEXT_MS = 100 ms (a changed text
      // lays the page out again), whatever the frame rate. The observer runs at the end of the
      // task that set the text, so one gap can look shorter by that task's rest (75 ms seen on a
      // loaded machine); their mean, the span of the playing over the changes, cannot.
      const meanGap = checks.gaps.reduce((a, b) => a + b, 0) / checks.gaps.length;
      assert(checks.gaps.length >= 10 && meanGap >= 90, `${checks.gaps.length} gaps between "playing" texts, ${meanGap.toFixed(1)} ms on average, the shortest ${Math.min(...checks.gaps).toFixed(1)} ms`);
      assert(features >= 80, `${features} features in the state at frame ${frameOf(paused.text)}`);
      return `paused at ${paused.frames} frames (${features} features in the state), 5 Steps to ${at}; ${checks.n} status changes, each naming the frame drawn, while playing ${(checks.gaps.reduce((a, b) => a + b, 0) / checks.gaps.length).toFixed(0)} ms apart on average (the shortest ${Math.min(...checks.gaps).toFixed(0)} ms); the timeline held frame 10`;
    });

    let upload;
    await check('a malformed track file shows its line number inline', async () => {
      upload = await openPage(browser, `${base}/`);
      await openUploads(upload);
      await upload.setInputFiles('#upload-tracks', {
        name: 'bad-tracks.txt', mimeType: 'text/plain', buffer: Buffer.from('# frame feature dim value\n0 1 0 5\n0 1 1\n'),
      });
      const msg = upload.locator('#upload-tracks-msg.error');
      await msg.waitFor({ timeout: 5000 });
      const text = await msg.textContent();
      assert(text.includes('bad-tracks.txt:3') && text.includes('found 3'), `message: ${text}`);
      return text;
    });

    await check('an upload of the s3 tracks, camera and filter runs to the end (720 frames)', async () => {
      await upload.selectOption('#speed', '16');
      await upload.setInputFiles('#upload-tracks', path.join(S3, 'tracks.txt'));
      // Read in the Worker: the filter file applies to the source running when it comes.
      await upload.locator('#upload-tracks-msg.ok').waitFor({ timeout: 10000 });
      await upload.setInputFiles('#upload-config', path.join(S3, 'camera.json'));
      await upload.locator('#upload-config-msg.ok').waitFor({ timeout: 10000 });
      await upload.setInputFiles('#upload-filter', path.join(ROOT, 'examples', 'filters', 's3.json'));
      await upload.locator('#upload-filter-msg.ok').waitFor({ timeout: 10000 });
      const t0 = Date.now();
      await upload.waitForFunction(() => ['done', 'error'].includes(document.getElementById('status').dataset.state), null, { timeout: 60000 });
      const seconds = (Date.now() - t0) / 1000;
      const s = await status(upload);
      const error = await upload.evaluate(() => { const e = document.getElementById('run-error'); return e.hidden ? null : e.textContent; });
      await upload.screenshot({ path: path.join(SHOTS, 's3.png') });
      assert(s.state === 'done' && !error, `state ${s.state}: ${error}`);
      assert(s.frames === '720', `${s.frames} frames`);
      const s3Filter = JSON.parse(await readFile(path.join(ROOT, 'examples', 'filters', 's3.json'), 'utf8'));
      const applied = await upload.evaluate(() => document.getElementById('upload-filter-msg').textContent);
      assert(applied.includes(`applied ${Object.keys(s3Filter).join(', ')}`), `the filter upload says: ${applied}`);
      assert(Number(await upload.inputValue('#p-filter-pixel_std')) === s3Filter.pixel_std, `pixel_std is not s3.json's ${s3Filter.pixel_std}`);
      const url = new URL(upload.url()).searchParams;
      // The URL holds each of the file's fields that differs from the default (and none that does not).
      const fileDefaults = defaultsFor(JSON.parse(await readFile(path.join(S3, 'camera.json'), 'utf8')), { isScene: false, hasTruth: false }).filter;
      const inUrl = Object.entries(s3Filter).filter(([k]) => k !== 'ransac').map(([k, v]) => [k, url.get(`filter.${k}`), v === fileDefaults[k] ? null : String(v)]);
      assert(url.get('source') === 'upload' && inUrl.every(([, got, want]) => got === want), `URL ${upload.url()}: ${JSON.stringify(inUrl)}`);
      const noTruth = await upload.evaluate(() => ['plot-error', 'plot-nees'].every((id) => document.querySelector(`#${id} .no-truth`)));
      assert(noTruth, 'truth plots without truth');
      // The page's live run is the CLI's: its last estimate is the report's last frame.
      const report = wasm.runSlam(await readFile(path.join(S3, 'tracks.txt'), 'utf8'), await readFile(path.join(S3, 'camera.json'), 'utf8'),
        undefined, { filter: await readFile(path.join(ROOT, 'examples', 'filters', 's3.json'), 'utf8') });
      const last = dataLines((await download(upload, 'dl-trajectory')).bytes.toString()).at(-1).split(' ').map(Number);
      const want = report.per_frame.at(-1).position;
      assert(want.every((v, i) => Math.abs(v - last[i + 1]) < 1e-9), `last position ${last.slice(1, 4)} ≠ the report's ${want}`);
      // Its estimate and map files, byte for byte: the engine's in Node over the same inputs, and
      // `monoslam run --trajectory --map-all`'s when the CLI is built.
      const tracksText = await readFile(path.join(S3, 'tracks.txt'), 'utf8');
      const cameraText = await readFile(path.join(S3, 'camera.json'), 'utf8');
      const filterPath = path.join(ROOT, 'examples', 'filters', 's3.json');
      const source = { kind: 'upload', key: 'upload', name: 'tracks.txt', tracks: { name: 'tracks.txt' }, config: { name: 'camera.json', text: cameraText, file: JSON.parse(cameraText) }, truth: null, file: JSON.parse(cameraText) };
      const params = applyFilterFields(defaultsFor(source.file, { isScene: false, hasTruth: false }), JSON.parse(await readFile(filterPath, 'utf8')));
      const s3Set = wasm.TrackSet.fromText(tracksText, 'tracks.txt');
      const mine = engineFiles(s3Set, { ...runInput(source, params), truthPoints: null });
      s3Set.free();
      const estimate = (await download(upload, 'dl-trajectory')).bytes.toString();
      const map = (await download(upload, 'dl-map')).bytes.toString();
      assert(mine.frames === 720 && estimate === mine.tum && map === mine.map, `the downloads are not the engine's files (${mine.frames} frames)`);
      const native = await nativeRun([path.join(S3, 'tracks.txt'), '--config', path.join(S3, 'camera.json'), '--filter', filterPath], path.join(ROOT, 'out', 'run-s3-native'));
      if (native !== null) {
        const d = numbersDifference(estimate, native.tum, 0) ?? numbersDifference(map, native.map, 0);
        assert(d === null, `the downloads against monoslam run's files: ${d}`);
      }
      const png = await download(upload, 'dl-png');
      assert(png.bytes.subarray(0, 4).equals(Buffer.from([0x89, 0x50, 0x4e, 0x47])), 'PNG signature');
      await writeFile(path.join(SHOTS, 's3-views.png'), png.bytes);
      return `720 frames in ${seconds.toFixed(1)} s at 16×; last position equals the CLI report's; estimate and map files equal the engine's${native === null ? ' (no target/release/monoslam to compare with)' : ', and monoslam run\'s exactly (same lines, ids, format and numbers)'}`;
    });

    await check('binary, non-finite, too big and hostile uploads and bad configs are reported with their line or key, as text', async () => {
      const shown = [];
      const cases = [
        ['upload-tracks', 'nul.txt', '0 1 0 5\n0 1 1 5\n1 1 0 \0\0\0\n', ['nul.txt:3', 'NUL']],
        ['upload-tracks', 'inf.txt', '0 1 0 5\n0 1 1 1e999\n', ['inf.txt:2', '1e999', 'not finite']],
        ['upload-tracks', 'nan.txt', '# ok\n0 1 0 NaN\n', ['nan.txt:2', 'NaN']],
        ['upload-tracks', 'long.txt', `0 1 0 5\n0 1 1 5\n${'7'.repeat(1_100_000)}\n`, ['long.txt:3', 'longer than']],
        ['upload-tracks', '<img src=x onerror="window.__injected=1">.txt', '0 1 0\n', ['<img src=x onerror="window.__injected=1">.txt:1']],
        ['upload-config', 'broken.json', '{"camera": ', ['broken.json', 'not valid JSON']],
        ['upload-config', 'typo.json', JSON.stringify({ camera: PLAIN_CAMERA, filtre: {} }), ['typo.json', 'filtre']],
        ['upload-config', 'ransac-typo.json', JSON.stringify({ camera: PLAIN_CAMERA, filter: { ransac: { treshold: 2 } } }), ['filter.ransac.treshold']],
        ['upload-filter', 'filter-typo.json', '{"pixel_sd": 2}', ['pixel_sd']],
        ['upload-scene', 'binary.json', '{"camera"\0}', ['binary.json:1', 'NUL']],
        // The budgets (docs/robustness.md, "Hostile and broken input"): refused before anything is allocated.
        ['upload-scene', 'ten-million.json', JSON.stringify({
          camera: PLAIN_CAMERA, random_points: { count: 10_000_000, min: [-5, -5, -5], max: [5, 5, 5], seed: 1 },
          trajectory: { keyframes: [{ frame: 0, position: [0, 0, 0], look_at: [1, 0, 0] }, { frame: 99, position: [1, 0, 0], look_at: [2, 0, 0] }] },
        }), ['ten-million.json', 'point-frames', '10000000']],
        ['upload-scene', 'far.json', JSON.stringify({
          camera: PLAIN_CAMERA, points: [[2, 0, 0]],
          trajectory: { keyframes: [{ frame: 0, position: [0, 0, 0], look_at: [1, 0, 0] }, { frame: 9, position: [1e300, 0, 0], look_at: [2, 0, 0] }] },
        }), ['far.json', 'trajectory.keyframes[1].position', 'beyond the limit']],
        ['upload-config', 'long-key.json', `{"camera": ${JSON.stringify(PLAIN_CAMERA)}, "filter": {"${'k'.repeat(500_000)}": 1}}`, ['long-key.json', 'unknown field', '…']],
      ];
      // A file too big for the page (sparse: no disk used, never read): refused by its size.
      const huge = path.join(ROOT, 'out', 'huge-tracks.txt');
      closeSync(openSync(huge, 'w'));
      truncateSync(huge, 1100 * MB);
      await upload.setInputFiles('#upload-tracks', huge);
      await upload.locator('#upload-tracks-msg.error').waitFor({ timeout: 5000 });
      const tooBig = await upload.textContent('#upload-tracks-msg');
      assert(tooBig.includes('huge-tracks.txt') && tooBig.includes('too big'), `a 1.1 GB file: ${tooBig}`);
      for (const [id, name, text, wants] of cases) {
        const { text: message, ok } = await uploadText(upload, id, name, text);
        assert(!ok, `${name}: accepted (${message})`);
        for (const want of wants) assert(message.includes(want), `${name}: "${message.slice(0, 160)}" does not say ${want}`);
        assert(message.length < 2000, `${name}: a message of ${message.length} characters`);
        shown.push(message.length > 70 ? `${message.slice(0, 70)}…` : message);
      }
      const injected = await upload.evaluate(() => ({
        flag: window.__injected,
        elements: [...document.querySelectorAll('.msg, #run-error, #param-error, #notice, #status, #progress-label')].reduce((n, el) => n + el.children.length, 0),
        images: document.querySelectorAll('img').length,
      }));
      assert(injected.flag === undefined && injected.elements === 0 && injected.images === 0, `markup from a file name got into the page: ${JSON.stringify(injected)}`);
      const s = await status(upload);
      assert(['playing', 'paused', 'done'].includes(s.state), `the page is left in state ${s.state}`);
      unlinkSync(huge);
      return `${cases.length + 1} rejected: ${[...shown.slice(0, 4), tooBig].join(' | ')}`;
    });
    await upload?.close();

    let big;
    await check('a 100 MB track file: the progress bar moves, clicks are answered within 200 ms (in the page), Cancel keeps the previous run', async () => {
      const made = bigTrackFile();
      big = await openPage(browser, `${base}/`);
      await recordClickLatencies(big);
      await openUploads(big);
      const before = await status(big);
      const t0 = Date.now();
      await big.setInputFiles('#upload-tracks', BIG_TRACKS);
      await big.waitForFunction(() => { const p = document.getElementById('progress'); return p.dataset.phase === 'reading' && Number(p.dataset.done) > 0; }, null, { timeout: 10000 });
      const p1 = await progressOf(big);
      // Two clicks (Pause, Play): more would race the reading's end on a loaded machine.
      const clicks = await clickLatencies(big, 2);
      const p2 = await progressOf(big);
      await big.screenshot({ path: path.join(SHOTS, 'big-upload.png') });
      assert(p2.phase === 'reading', `the reading ended before the clicks did (${p2.phase})`);
      assert(p2.done > p1.done, `the progress bar did not move: ${p1.done} then ${p2.done} bytes`);
      assert(p2.total === made.bytes, `progress total ${p2.total}, file ${made.bytes}`);
      assert(clicks.inside < CLICK_LIMIT_MS, `worst click: ${clicks.inside.toFixed(0)} ms in the page, ${clicks.outside.toFixed(0)} ms seen from the test (${clicks.all.join(', ')})`);
      const tc = Date.now();
      await big.click('#cancel');
      await big.locator('#upload-tracks-msg.error').waitFor({ timeout: 5000 });
      const cancelMs = Date.now() - tc;
      const message = await big.textContent('#upload-tracks-msg');
      assert(message.includes('cancelled'), `message after Cancel: ${message}`);
      assert((await progressOf(big)).hidden, 'the progress box is still shown');
      const a = await status(big);
      await big.waitForTimeout(400);
      const b = await status(big);
      assert(a.run === before.run && b.state === 'playing' && Number(b.frames) > Number(a.frames), `the previous run is not intact: run ${before.run} → ${b.run}, state ${b.state}, frames ${a.frames} → ${b.frames}`);
      assert(await workersDownTo(big, 1), `${big.workers().length} workers left (the reading one should be gone)`);
      return `${(made.bytes / MB).toFixed(1)} MB, ${BIG.frames * BIG.features * 2} lines ${made.cached ? 'from out/' : `written in ${made.seconds.toFixed(1)} s`}; `
        + `clicks during the reading (ms, in the page / from the test): ${clicks.all.join(' ; ')}; `
        + `Cancel clicked ${((tc - t0) / 1000).toFixed(1)} s after the upload, at ${(p2.done / MB).toFixed(0)} MB read, answered in ${cancelMs} ms; the room played on`;
    });

    await check('a 100 MB track file read to the end is filtered with progress, responsive, in under 3× its size; its report can be cancelled', async () => {
      assert(big, 'no page');
      const bytes = statSync(BIG_TRACKS).size;
      await uploadText(big, 'upload-config', 'camera-640x480.json', JSON.stringify({ camera: PLAIN_CAMERA }));
      const t0 = Date.now();
      await big.setInputFiles('#upload-tracks', BIG_TRACKS);
      await big.locator('#upload-tracks-msg.ok').waitFor({ timeout: 60000 });
      const readSeconds = (Date.now() - t0) / 1000;
      const message = await big.textContent('#upload-tracks-msg');
      assert(message.includes(`${BIG.frames} frames`), `message: ${message}`);
      await big.selectOption('#speed', 'max');
      await big.waitForFunction(() => { const p = document.getElementById('progress'); return p.dataset.phase === 'filtering' && Number(p.dataset.done) > 0; }, null, { timeout: 10000 });
      const p1 = await progressOf(big);
      const t1 = Date.now();
      const clicks = await clickLatencies(big, 4);
      await big.waitForTimeout(1000);
      const p2 = await progressOf(big);
      const rate = (p2.done - p1.done) / ((Date.now() - t1) / 1000);
      await big.screenshot({ path: path.join(SHOTS, 'big-filtering.png') });
      const heap = await mainHeap(big);
      assert(p2.phase === 'filtering' && p2.done > p1.done && p2.total === BIG.frames, `filtering progress ${p1.done} → ${p2.done} of ${p2.total} (${p2.phase})`);
      assert(clicks.inside < CLICK_LIMIT_MS, `worst click: ${clicks.inside.toFixed(0)} ms in the page, ${clicks.outside.toFixed(0)} ms seen from the test (${clicks.all.join(', ')})`);
      const ratio = (p2.memory + heap) / bytes;
      assert(p2.memory > 0 && ratio < 3, `worker wasm memory ${(p2.memory / MB).toFixed(0)} MB + page heap ${(heap / MB).toFixed(0)} MB = ${ratio.toFixed(2)}× the file`);
      const s = await status(big);
      assert(s.state === 'playing' && s.total === String(BIG.frames), `status ${s.state}, total ${s.total}`);
      assert(await big.getAttribute('#upload-tracks-msg', 'class') === 'msg ok', 'the upload message is not shown as ok');
      // The report is the whole run again, in the Worker: it shows its progress, and Cancel
      // stops it (the Worker goes, and the page goes back to the room).
      await big.click('#dl-report');
      await big.waitForFunction(() => { const p = document.getElementById('progress'); return p.dataset.phase === 'report' && Number(p.dataset.done) > 0; }, null, { timeout: 20000 });
      const report = await progressOf(big);
      await big.click('#cancel');
      await big.waitForFunction(() => { const d = document.getElementById('status').dataset; return d.state === 'playing' && Number(d.frames) > 5; }, null, { timeout: 10000 });
      const notice = await big.textContent('#notice');
      assert(notice.includes('report was cancelled') && await big.inputValue('#source') === 'room', `after cancelling the report: ${notice}`);
      assert(await workersDownTo(big, 1), `${big.workers().length} workers after the report was cancelled`);
      return `read and parsed in ${readSeconds.toFixed(1)} s; filtering at "max": ${rate.toFixed(0)} frames/s (${p2.done} of ${p2.total} so far); `
        + `clicks (ms, in the page / from the test): ${clicks.all.join(' ; ')}; the report reached ${report.done} of ${report.total} frames, then Cancel went back to the room; `
        + `memory: worker wasm ${(p2.memory / MB).toFixed(0)} MB (${(p2.memory / bytes).toFixed(2)}× the file) + page JS heap ${(heap / MB).toFixed(0)} MB = ${ratio.toFixed(2)}× the ${(bytes / MB).toFixed(0)} MB file`;
    });
    await big?.close();

    await check('a filter that diverges is reported with its frame; the frames before it are shown and downloadable; the page goes on', async () => {
      const page = await openPage(browser, `${base}/`);
      await openUploads(page);
      const config = { camera: PLAIN_CAMERA, filter: { initial_velocity: [1e308, 1e308, 0] } };
      assert((await uploadText(page, 'upload-config', 'diverge.json', JSON.stringify(config))).ok, 'config not accepted');
      const tracks = '0 1 0 100\n0 1 1 100\n0 2 0 200\n0 2 1 200\n4000000000 1 0 100\n4000000000 1 1 100\n';
      assert((await uploadText(page, 'upload-tracks', 'diverge.txt', tracks)).ok, 'tracks not accepted');
      await page.waitForFunction(() => document.getElementById('status').dataset.state === 'error', null, { timeout: 10000 });
      const error = await page.textContent('#run-error');
      assert(await page.isVisible('#run-error'), 'the error is not shown');
      assert(error.includes('frame 4000000000') && error.includes('diverged'), `error: ${error}`);
      const s = await status(page);
      assert(s.frames === '1' && s.total === '2', `frames ${s.frames} of ${s.total}`);
      await page.screenshot({ path: path.join(SHOTS, 'diverged.png') });
      const estimate = dataLines((await download(page, 'dl-trajectory')).bytes.toString());
      assert(estimate.length === 1 && estimate[0].startsWith('0 '), `estimate: ${estimate.length} poses`);
      const report = JSON.parse((await download(page, 'dl-report')).bytes.toString());
      assert(report.per_frame.length === 1 && report.error?.includes('diverged'), `report: ${report.per_frame.length} frames, error ${report.error}`);
      const map = dataLines((await download(page, 'dl-map')).bytes.toString());
      await page.selectOption('#source', 'room');
      await page.waitForFunction(() => { const d = document.getElementById('status').dataset; return d.state === 'playing' && Number(d.frames) > 10; }, null, { timeout: 10000 });
      assert(!(await page.isVisible('#run-error')), 'the error is still shown after choosing the room');
      await page.close();
      return `"${error.slice(0, 120)}"; estimate 1 pose, map ${map.length} points, report error set; the room plays again`;
    });

    await check('a scene with 10 % outliers, no gate and RANSAC on (from the URL) runs and shows RANSAC rejections', async () => {
      const url = `${base}/?source=room&corruption.outlier_fraction=0.1&corruption.outlier_seed=3&filter.gate_chi2=null&ransac.enabled=true&ransac.threshold=2`;
      const page = await openPage(browser, url);
      assert(await page.isChecked('#p-ransac-enabled'), 'RANSAC is not on in the panel');
      assert(await page.inputValue('#p-corruption-outlier_fraction') === '0.1', 'outlier fraction not 0.1');
      assert(await page.inputValue('#p-ransac-threshold') === '2', 'threshold not 2');
      assert(await page.isChecked('#p-filter-gate_chi2-null'), 'the gate is not off');
      await page.waitForFunction(() => Number(document.getElementById('status').dataset.frames) >= 60, null, { timeout: 20000 });
      await page.click('#play');
      await page.waitForFunction(() => document.getElementById('status').dataset.state === 'paused');
      // Step to a frame with RANSAC rejections, for the screenshot.
      let ransac = 0;
      for (let i = 0; i < 120 && ransac === 0; i++) {
        const frames = Number((await status(page)).frames);
        await page.click('#step');
        await page.waitForFunction((n) => Number(document.getElementById('status').dataset.frames) > n, frames);
        ransac = Number((await status(page)).ransac);
      }
      const s = await status(page);
      await page.screenshot({ path: path.join(SHOTS, 'outliers-ransac.png') });
      const rows = await page.evaluate(() => Object.fromEntries([...document.querySelectorAll('#summary dt')].map((dt) => [dt.textContent, dt.nextElementSibling.textContent])));
      const summary = rows['… by the gate / RANSAC / unpredictable'];
      const [gate, byRansac] = (summary ?? '').split('/').map((v) => Number(v.trim()));
      const rms = parseFloat(rows['reprojection RMS']);
      const q = new URL(page.url()).searchParams;
      await page.close();
      assert(ransac > 0, `no frame with RANSAC rejections up to frame ${s.frames}`);
      assert(byRansac > 0 && gate === 0, `summary gate / RANSAC / unpredictable: ${summary}`);
      assert(rms < 1.5, `reprojection RMS ${rms} px: the outliers got in`);
      assert(q.get('ransac.enabled') === 'true' && q.get('corruption.outlier_fraction') === '0.1' && q.get('filter.gate_chi2') === 'null', `URL ${q}`);
      return `frame ${s.frames}: ${ransac} rejected by RANSAC; so far rejected by the gate / RANSAC / unpredictable: ${summary}; reprojection RMS ${rms} px`;
    });

    let healthy;
    await check('the filter\'s recovery (a bool of the filter group) opens off from the URL, unmarks its group nothing, and back on leaves the URL', async () => {
      healthy = await openPage(browser, `${base}/?source=room&filter.recovery=false`);
      const box = await healthy.evaluate(() => {
        const input = document.getElementById('p-filter-recovery');
        return { checked: input?.checked, changed: input?.closest('.field').classList.contains('changed'), off: input?.closest('fieldset').classList.contains('off'), group: input?.closest('fieldset').dataset.group };
      });
      assert(box.checked === false && box.changed && box.group === 'filter' && !box.off, `the recovery box from the URL: ${JSON.stringify(box)}`);
      const run = (await status(healthy)).run;
      await healthy.click('#p-filter-recovery');
      await healthy.waitForFunction((r) => document.getElementById('status').dataset.run !== r, run);
      const q = new URL(healthy.url()).searchParams;
      const after = await healthy.evaluate(() => document.getElementById('p-filter-recovery').closest('.field').classList.contains('changed'));
      assert(!q.has('filter.recovery') && !after, `after ticking it: URL ${healthy.url()}, marked ${after}`);
      await healthy.click('#p-filter-recovery');
      await healthy.waitForFunction(() => new URL(location.href).searchParams.get('filter.recovery') === 'false');
      await healthy.click('#p-filter-recovery');
      await healthy.waitForFunction(() => !new URL(location.href).searchParams.has('filter.recovery'));
      return `opened with filter.recovery=false unticked and marked; ticked: re-ran, out of the URL; unticked again: ${new URL(healthy.url()).search}`;
    });

    await check('a healthy default run (the room) says "trusted" in its summary and shows no warning', async () => {
      assert(healthy, 'no page');
      await healthy.selectOption('#speed', 'max');
      await healthy.waitForFunction(() => document.getElementById('status').dataset.state === 'done', null, { timeout: 20000 });
      await healthy.waitForTimeout(150); // the last redraw
      const got = await healthy.evaluate(() => ({
        health: document.querySelector('#summary dd.health-line')?.textContent,
        box: { ...document.getElementById('health').dataset, hidden: document.getElementById('health').hidden, items: document.querySelectorAll('#health li').length },
        marks: [...document.querySelectorAll('.plot[data-marks]')].map((p) => p.dataset.marks).filter(Boolean),
        blind: [...document.querySelectorAll('#summary dt')].find((dt) => dt.textContent.startsWith('frames with no measurement'))?.nextElementSibling.textContent,
      }));
      await healthy.close();
      assert(got.health === 'trusted', `the summary says ${got.health}`);
      assert(got.box.hidden && got.box.trusted === 'true' && got.box.warnings === '0' && got.box.items === 0, `the warnings box: ${JSON.stringify(got.box)}`);
      assert(got.marks.length === 0 && got.blind === '0', `marks ${got.marks}, blind frames ${got.blind}`);
      return `summary: ${got.health}; no warning, nothing shaded, ${got.blind} frames with no measurement`;
    });

    await check('a run in trouble (tracks jumping in frames 150–159) lists the warnings, says NOT TRUSTED and shades the frames on the plots; the layout holds at 1366 and 390 px', async () => {
      const page = await openPage(browser, `${base}/`);
      await openUploads(page);
      await page.selectOption('#speed', 'max');
      const tracks = troubleTracks(roomSim.tracks);
      // The Node engine's health for the same inputs: what the page must show.
      const set = wasm.TrackSet.fromText(tracks, 'jumps.txt');
      const run = new Run(wasm, set, troubleInput(roomText));
      const recoveries = [];
      for (let s = run.step(); s; s = run.step()) if (s.estimate.recoveries > 0) recoveries.push(s.estimate.frame);
      const want = run.health();
      run.free();
      set.free();
      assert((await uploadText(page, 'upload-config', 'room.json', roomText)).ok, 'config not accepted');
      assert((await uploadText(page, 'upload-tracks', 'jumps.txt', tracks)).ok, 'tracks not accepted');
      await page.waitForFunction(() => ['done', 'error'].includes(document.getElementById('status').dataset.state), null, { timeout: 30000 });
      await page.waitForTimeout(150);
      const got = await page.evaluate(() => ({
        state: document.getElementById('status').dataset.state,
        health: document.querySelector('#summary dd.health-line')?.textContent,
        box: { ...document.getElementById('health').dataset, hidden: document.getElementById('health').hidden },
        title: document.querySelector('#health .health-title')?.textContent,
        badge: !document.getElementById('suspect-badge').hidden && document.getElementById('suspect-badge').getBoundingClientRect().width > 0,
        items: [...document.querySelectorAll('#health li')].map((li) => ({ kind: li.dataset.kind, frames: li.dataset.frames, text: li.textContent })),
        plots: Object.fromEntries([...document.querySelectorAll('.plot[data-points]')].map((p) => [p.id, { marks: p.dataset.marks ?? '', px: p.dataset.markPx ?? '', ticks: Number(p.dataset.ticks ?? 0), drawn: Boolean(p.querySelector('canvas')) }])),
      }));
      assert(got.state === 'done', `state ${got.state}`);
      assert(got.health === 'NOT TRUSTED' && got.box.trusted === 'false' && !got.box.hidden, `summary ${got.health}, box ${JSON.stringify(got.box)}`);
      assert(got.title.includes('NOT TRUSTED'), `title ${got.title}`);
      assert(got.badge, 'no "suspect" badge by the summary of a run that is not trusted');
      assert(JSON.stringify(got.items.map((i) => i.text)) === JSON.stringify(want.warnings.map((w) => w.message)), `the list ${JSON.stringify(got.items)} ≠ the engine's warnings ${JSON.stringify(want.warnings)}`);
      // The frames shaded: those of every warning of a shaded kind the engine's health lists, in
      // its order: the blind stretch of the jumps and, when the windowed innovation test raises
      // it, the stretch where the filter lost track (a window around the jumps), and failures.
      const shadedKinds = ['blind', 'lost', 'failed'];
      const bands = want.warnings.filter((w) => shadedKinds.includes(w.kind));
      const shaded = bands.map((w) => `${w.frames[0]}-${w.frames[1]}`).join(' ');
      const blind = bands.filter((w) => w.kind === 'blind');
      assert(blind.length >= 1 && blind.every((w) => w.frames[0] >= TROUBLE.from && w.frames[1] < TROUBLE.to) && got.items.some((i) => i.kind === 'blind' && i.frames === `${blind[0].frames[0]}-${blind[0].frames[1]}`), `blind warnings ${JSON.stringify(blind)}, items ${JSON.stringify(got.items)}`);
      // A 'lost' stretch, if any, is about the jumps: it overlaps them, and the page lists it.
      for (const w of bands.filter((b) => b.kind === 'lost')) {
        assert(w.frames[0] < TROUBLE.to && w.frames[1] >= TROUBLE.from && got.items.some((i) => i.kind === 'lost' && i.frames === `${w.frames[0]}-${w.frames[1]}`), `the 'lost' warning ${JSON.stringify(w)}, items ${JSON.stringify(got.items)}`);
      }
      for (const [id, p] of Object.entries(got.plots)) {
        if (!p.drawn) continue;
        assert(p.marks === shaded && p.ticks === recoveries.length, `${id}: marks "${p.marks}" (want "${shaded}"), ${p.ticks} ticks (want ${recoveries.length})`);
      }
      // The shading is drawn: the band's column is inked over the plot's height, a column left of
      // it (before the trouble) only where lines and grid cross it.
      const [x0, x1] = got.plots['plot-reprojection'].px.split(',').map(Number);
      const inside = await columnInk(page, 'plot-reprojection', Math.round((x0 + x1) / 2));
      const outside = await columnInk(page, 'plot-reprojection', x0 - 40);
      assert(inside.ink > 0.6 * inside.height && inside.ink > 2 * outside.ink, `the band's column has ${inside.ink} inked pixels, one before it ${outside.ink}, of ${inside.height}`);
      await page.screenshot({ path: path.join(SHOTS, 'health-trouble.png') });
      // The layout at a laptop's and a phone's width: the box is within the page, no sideways scroll.
      const widths = [];
      for (const width of [1366, 390]) {
        await page.setViewportSize({ width, height: 900 });
        await page.waitForTimeout(200);
        const box = await page.evaluate(() => {
          const r = document.getElementById('health').getBoundingClientRect();
          const p = document.getElementById('plots').getBoundingClientRect();
          return { left: r.left, right: r.right, above: r.bottom <= p.top + 1, scroll: document.documentElement.scrollWidth, width: innerWidth };
        });
        await page.evaluate(() => document.getElementById('health').scrollIntoView({ block: 'start' }));
        await page.screenshot({ path: path.join(SHOTS, `health-${width}.png`) });
        assert(box.left >= 0 && box.right <= width && box.above && box.scroll <= width, `at ${width} px: ${JSON.stringify(box)}`);
        widths.push(`${width} px: box ${Math.round(box.left)}–${Math.round(box.right)}`);
      }
      await page.close();
      return `${got.items.length} warning(s): "${got.items[0].text.slice(0, 70)}…"; shaded ${shaded} on every plot (band column ${inside.ink} inked px, before it ${outside.ink}); ${recoveries.length} recovery ticks; ${widths.join(', ')}`;
    });

    await check('the layout at 390×844, 768×1024 and 1366×768: one column on a phone, the sidebar under the views below 900 px and beside them above; no console error, every view and plot drawn at its size, nothing overlapping, no sideways scroll, the fps and the whole status line shown, number boxes wide enough for their values, touch targets of 44 px below 900 px', async () => {
      const details = [];
      for (const screen of SCREENS) {
        const before = problems.length;
        const page = await openPage(browser, `${base}/`, { viewport: screen });
        await page.click('#uploads summary'); // its file inputs are measured too
        await page.waitForFunction(() => Number(document.getElementById('status').dataset.frames) >= 60 && Number(document.getElementById('fps').dataset.fps) > 0, null, { timeout: 15000 });
        await page.waitForTimeout(150); // the plots' next redraw
        const got = await layoutOf(page);
        await page.evaluate(() => scrollTo(0, 0));
        await page.screenshot({ path: path.join(SHOTS, `layout-${screen.width}.png`) });
        const at = `at ${screen.width} px`;
        assert(problems.length === before, `${at}: ${problems.slice(before).join('; ')}`);
        assert(got.scroll <= screen.width, `${at}: the page scrolls sideways (${got.scroll} px wide)`);
        assert(got.overlaps.length === 0, `${at}: overlapping: ${got.overlaps.join(', ')}`);
        for (const v of got.views) assert(v.fitted && v.ink > 0.01, `${at}: ${v.id} (${v.css}) ${v.fitted ? '' : 'not drawn at its size, '}${(100 * v.ink).toFixed(2)} % inked`);
        for (const p of got.plots) assert(p.drawn && p.ink >= 30, `${at}: ${p.id} ${p.drawn ? `has ${p.ink} pixels of its series` : `is not drawn (${p.note})`}`);
        assert(got.fps.inside && got.fps.value > 0 && /\d/.test(got.fps.text), `${at}: the fps "${got.fps.text}" (${got.fps.value}), inside the screen: ${got.fps.inside}`);
        assert(!got.status.cut && got.status.title === got.status.text, `${at}: the status line "${got.status.text}" is cut (title "${got.status.title}")`);
        assert(got.narrow.length === 0, `${at}: number boxes too narrow: ${got.narrow.join(', ')}`);
        assert(got.gate && got.gate.value === '13.8155', `${at}: the gate box shows ${JSON.stringify(got.gate)}`);
        const b = got.boxes;
        const column = ['camera-view', 'top-view', 'side-view', 'plot-error', 'plot-features', 'summary'].map((id) => b[id]);
        const sideBySide = (x, y) => Math.abs(x.top - y.top) < 1 && x.right <= y.left;
        if (screen.width < 900) {
          assert(got.sidebar.top >= b['plot-features'].bottom && got.sidebar.top >= b.summary.bottom && got.sidebar.width >= screen.width - 20, `${at}: the sidebar is not under the run: ${JSON.stringify(got.sidebar)}`);
          assert(got.small.length === 0, `${at}: touch targets under ${TOUCH_PX} px: ${got.small.slice(0, 6).join(', ')}${got.small.length > 6 ? ` and ${got.small.length - 6} more` : ''}`);
        } else {
          assert(got.sidebar.left >= got.main.right - 1 && got.sidebar.top < 1, `${at}: the sidebar is not beside the run: ${JSON.stringify(got.sidebar)}`);
        }
        if (screen.width < 600) {
          assert(column.every((x) => Math.abs(x.left - column[0].left) < 1 && x.width >= got.main.width - 20), `${at}: not one column: ${column.map((x) => `${x.left.toFixed(0)}+${x.width.toFixed(0)}`).join(', ')}`);
          assert(column.every((x, i) => i === 0 || x.top >= column[i - 1].bottom), `${at}: the column is not in order`);
        } else {
          assert(sideBySide(b['camera-view'], b['top-view']) && sideBySide(b['plot-error'], b['plot-reprojection']), `${at}: the views or the plots are not side by side`);
        }
        const columns = new Set(got.plots.map((p) => Math.round(b[p.id].left))).size;
        // Shrunk to nothing and back: no loop, no error, every view drawn again at its size.
        let tiny = '';
        if (screen.width === 390) {
          for (const width of [120, 1]) {
            await page.setViewportSize({ width, height: screen.height });
            await page.waitForTimeout(250);
            assert(await answers(page), `at ${width} px the page does not answer`);
          }
          await page.setViewportSize(screen);
          await page.waitForTimeout(300);
          const again = await layoutOf(page);
          assert(problems.length === before && again.views.every((v) => v.fitted && v.ink > 0.01), `after 120 and 1 px: ${problems.slice(before).join('; ')} ${JSON.stringify(again.views)}`);
          tiny = '; at 120 and 1 px wide it answers, and back at 390 every view is drawn again';
        }
        await page.close();
        details.push(`${screen.width} px: ${got.plots.length} plots in ${columns} column(s), sidebar ${screen.width < 900 ? 'under' : 'beside'}, views ${got.views.map((v) => `${v.css} ${(100 * v.ink).toFixed(0)} %`).join(' / ')}, plot series ${got.plots.map((p) => p.ink).join('/')} px, `
          + `fps "${got.fps.text}", status on ${got.status.lines} line(s), box slack ≥ ${got.slack.toFixed(0)} px (gate ${got.gate.value} in ${got.gate.width} px), smallest target ${got.smallest.toFixed(0)} px${tiny}`);
      }
      return details.join(' | ');
    });

    await check('after a run played to its end, a parameter change and Reset play again from frame 0; paused, a Reset stays paused and says "press Play"', async () => {
      const page = await openPage(browser, `${base}/`);
      await page.selectOption('#speed', 'max');
      const done = () => page.waitForFunction(() => document.getElementById('status').dataset.state === 'done', null, { timeout: 30000 });
      const playsAgain = async (what) => {
        const run = (await status(page)).run;
        await page.waitForFunction((r) => {
          const d = document.getElementById('status').dataset;
          return d.run !== r || d.state === 'playing';
        }, run, { timeout: 2000 }).catch(() => {});
        await page.waitForFunction(() => Number(document.getElementById('status').dataset.frames) > 0, null, { timeout: 5000 }).catch(() => {});
        const s = await status(page);
        assert(['playing', 'done'].includes(s.state) && Number(s.frames) > 0, `after ${what}: ${s.state} at ${s.frames} frames ("${await page.textContent('#status')}")`);
        return `${what}: ${s.state}, ${s.frames} frames`;
      };
      await done();
      const runBefore = (await status(page)).run;
      await page.evaluate(() => {
        const input = document.getElementById('p-filter-pixel_std');
        input.value = '1.5';
        input.dispatchEvent(new Event('change'));
      });
      assert((await status(page)).run !== runBefore, 'no new run');
      const change = await playsAgain('a change');
      await done();
      await page.selectOption('#speed', '1'); // 5 s for the room: still playing when paused below
      await page.click('#reset');
      const reset = await playsAgain('Reset');
      await page.click('#play'); // pause
      await page.click('#reset');
      await page.waitForTimeout(300);
      const s = await status(page);
      const text = await page.textContent('#status');
      await page.close();
      assert(s.state === 'paused' && s.frames === '0' && text.includes('press Play'), `paused, then Reset: ${s.state} at ${s.frames} frames, "${text}"`);
      return `${change}; ${reset}; paused then Reset: "${text}"`;
    });

    await check('live metrics: the summary shows the Sim(3)-aligned ATE (m, % of the path) and the scale beside the raw error, the wasm Runner\'s (the report\'s at the end); NEES has its note; no "suspect" badge on a trusted run', async () => {
      const page = await openPage(browser, `${base}/`);
      await page.selectOption('#speed', 'max');
      // While it runs: the aligned error is shown (a number) before the end.
      await page.waitForFunction(() => Number(document.getElementById('status').dataset.frames) >= 60);
      const early = (await summaryOf(page))['… after the best Sim(3) alignment (the shape)'];
      await page.waitForFunction(() => document.getElementById('status').dataset.state === 'done', null, { timeout: 20000 });
      await page.waitForTimeout(150);
      const rows = await summaryOf(page);
      const got = await page.evaluate(() => ({
        badge: document.getElementById('suspect-badge')?.hidden,
        note: document.querySelector('#summary dd.nees-note')?.textContent ?? '',
        order: [...document.querySelectorAll('#summary dd')].map((d) => d.className),
      }));
      await page.locator('#summary').screenshot({ path: path.join(SHOTS, 'live-metrics.png') });
      await page.close();
      // The same run in Node: the Runner's summary and the report.
      const run = new Run(wasm, roomSet, roomRunInput);
      while (run.step());
      const m = run.summary();
      const x = run.report().metrics;
      run.free();
      const close = (a, b) => Math.abs(a - b) <= 1e-9 * Math.max(Math.abs(b), 1);
      assert(close(m.ateSim3, x.ate_rmse_sim3) && close(m.sim3Scale, x.sim3_scale) && close(m.trajectoryLength, x.trajectory_length), `summary ${JSON.stringify(m)} ≠ report ${JSON.stringify(x)}`);
      const aligned = rows['… after the best Sim(3) alignment (the shape)'];
      const want = `${m.ateSim3.toFixed(4)} m · ${(100 * m.ateSim3OfPath).toFixed(2)} % of the ${m.trajectoryLength.toFixed(2)} m path`;
      assert(aligned === want, `the page shows "${aligned}", the Runner's summary gives "${want}"`);
      assert(rows['… the alignment\'s scale (truth m per estimate unit)'] === m.sim3Scale.toFixed(3), `scale ${rows['… the alignment\'s scale (truth m per estimate unit)']}`);
      assert(m.ateSim3 < m.ateRaw && rows['position error RMS (raw)'] === `${m.ateRaw.toFixed(4)} m`, `raw ${rows['position error RMS (raw)']}, aligned ${m.ateSim3}`);
      assert(got.order.indexOf('ate-sim3') === got.order.indexOf('ate-raw') + 1, `the aligned error is not beside the raw: ${got.order}`);
      assert(/unobservable|cannot observe the scale/.test(got.note) && got.order.indexOf('nees-note') === got.order.indexOf('nees') + 1, `NEES note "${got.note}"`);
      assert(/^\d/.test(early ?? ''), `at frame 60 the aligned error reads "${early}"`);
      assert(got.badge === true, 'the "suspect" badge is shown on a trusted run');
      return `raw ${rows['position error RMS (raw)']}, aligned ${aligned}, scale ${m.sim3Scale.toFixed(3)} (report: ${x.ate_rmse_sim3.toFixed(4)} m, ${x.sim3_scale.toFixed(3)}); at frame ≥ 60: ${early}; mean NEES ${rows['mean NEES (3 if consistent)']} with its note`;
    });

    await check('the PNG draws the 3-D view first when it was left undrawn out of sight (1366 × 600: it is below the fold)', async () => {
      const page = await openPage(browser, `${base}/`, { viewport: { width: 1366, height: 600 } });
      await page.waitForFunction(() => Number(document.getElementById('status').dataset.frames) >= 30);
      await page.click('#play'); // pause
      await page.waitForFunction(() => document.getElementById('status').dataset.state === 'paused');
      await page.waitForTimeout(150);
      const view = () => page.evaluate(() => {
        const c = document.getElementById('view-3d');
        return { top: c.getBoundingClientRect().top, draws: Number(c.dataset.draws ?? 0), points: Number(c.dataset.points ?? 0), frame: document.getElementById('status').dataset.frames };
      });
      const before = await view();
      await download(page, 'dl-png');
      const after = await view();
      await page.close();
      assert(before.top > 600, `the 3-D view's top at ${before.top} px is in the 600-px window`);
      assert(after.draws === before.draws + 1 && after.points > 10, `the PNG: the 3-D view drawn ${before.draws} → ${after.draws} times, ${after.points} map points`);
      return `out of sight at ${before.top.toFixed(0)} px: drawn ${before.draws} times in ${before.frame} frames, then once for the PNG (${after.points} map points)`;
    });

    await check('export: the PNG has the views, the 3-D view (its canvas\'s pixels) and the plots (plot pixels inked); Start/Stop recording saves a WebM (EBML magic) of the robot\'s-eye and map views', async () => {
      const page = await openPage(browser, `${base}/`);
      await page.waitForFunction(() => Number(document.getElementById('status').dataset.frames) >= 30);
      const idle = await page.evaluate(() => [document.getElementById('rec-start').disabled, document.getElementById('rec-stop').disabled]);
      await page.click('#rec-start');
      const during = await page.evaluate(() => [document.getElementById('rec-start').disabled, document.getElementById('rec-stop').disabled, document.getElementById('rec-state').dataset.state]);
      await page.waitForTimeout(1500);
      const webm = await download(page, 'rec-stop');
      const after = await page.evaluate(() => [document.getElementById('rec-start').disabled, document.getElementById('rec-stop').disabled]);
      await writeFile(path.join(SHOTS, 'room-run.webm'), webm.bytes);
      assert(JSON.stringify(idle) === '[false,true]' && JSON.stringify(during) === '[true,false,"recording"]' && JSON.stringify(after) === '[false,true]', `buttons idle ${idle}, recording ${during}, after ${after}`);
      assert(webm.name.endsWith('.webm') && webm.bytes.length > 1000, `${webm.name}: ${webm.bytes.length} bytes`);
      assert(webm.bytes.subarray(0, 4).equals(Buffer.from([0x1a, 0x45, 0xdf, 0xa3])), `WebM starts ${webm.bytes.subarray(0, 4).toString('hex')}, not the EBML magic 1a45dfa3`);
      await page.click('#play'); // pause: the views and the plots stay as they are
      await page.waitForFunction(() => document.getElementById('status').dataset.state === 'paused');
      await page.waitForTimeout(150);
      const png = await download(page, 'dl-png');
      await writeFile(path.join(SHOTS, 'room-views-plots.png'), png.bytes);
      const got = await page.evaluate(async (b64) => {
        const bytes = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
        const img = await createImageBitmap(new Blob([bytes], { type: 'image/png' }));
        const c = document.createElement('canvas');
        c.width = img.width;
        c.height = img.height;
        const ctx = c.getContext('2d');
        ctx.drawImage(img, 0, 0);
        const [cam, top, side, v3] = ['camera-view', 'top-view', 'side-view', 'view-3d'].map((id) => document.getElementById(id));
        // composeViews: caption 26 px, padding 8 px, the camera beside the two map views, the 3-D
        // view under them, then the plots.
        const viewsH = 26 + Math.max(cam.height, top.height + side.height + 8) + 16;
        // The 3-D view's pixels in the PNG are the canvas's (WebGL, preserveDrawingBuffer).
        const own = document.createElement('canvas');
        own.width = v3.width;
        own.height = v3.height;
        const octx = own.getContext('2d');
        octx.fillStyle = '#fff';
        octx.fillRect(0, 0, own.width, own.height);
        octx.drawImage(v3, 0, 0);
        const a = octx.getImageData(0, 0, own.width, own.height).data;
        const b = ctx.getImageData(8, viewsH, own.width, own.height).data;
        let diff = 0;
        let ink3d = 0;
        for (let i = 0; i < a.length; i += 4) {
          diff += Math.abs(a[i] - b[i]) + Math.abs(a[i + 1] - b[i + 1]) + Math.abs(a[i + 2] - b[i + 2]);
          if (b[i] < 200 || b[i + 1] < 200 || b[i + 2] < 200) ink3d += 1;
        }
        const plotsTop = viewsH + v3.height + 8;
        const below = ctx.getImageData(0, plotsTop, c.width, c.height - plotsTop).data;
        let ink = 0;
        for (let i = 0; i < below.length; i += 4) if (below[i] < 200 || below[i + 1] < 200 || below[i + 2] < 200) ink += 1;
        return { width: img.width, height: img.height, viewsH, plotsTop, v3: [v3.width, v3.height], diff3d: diff / (a.length / 4), ink3d, ink, plots: document.querySelectorAll('.plot .uplot').length };
      }, png.bytes.toString('base64'));
      await page.close();
      assert(got.height > got.plotsTop + 100, `the PNG is ${got.width}×${got.height}, the views and the 3-D view alone ${got.plotsTop} high`);
      assert(got.v3[0] > 100 && got.v3[1] > 100 && got.diff3d < 1 && got.ink3d > 1000, `the 3-D view (${got.v3.join('×')}) in the PNG differs from its canvas by ${got.diff3d.toFixed(2)} per pixel, ${got.ink3d} inked pixels`);
      assert(got.ink > 5000, `only ${got.ink} inked pixels under the views (${got.plots} plots)`);
      return `WebM ${webm.bytes.length} bytes after 1.5 s (starts 1a45dfa3); PNG ${got.width}×${got.height} (views ${got.viewsH} px high, then the ${got.v3.join('×')} 3-D view: ${got.ink3d} inked pixels, ${got.diff3d.toFixed(3)} off its canvas per pixel), ${got.ink} inked pixels of ${got.plots} plots under them`;
    });

    await check('the 3-D view draws the run (WebGL, non-blank), a drag orbits it (the picture changes), the wheel zooms; the timeline goes back to a frame: the robot\'s-eye view\'s frame label, the views, the deleted features, the summary box and a line on the plots follow, "latest" comes back', async () => {
      const page = await openPage(browser, `${base}/`);
      await page.selectOption('#speed', 'max');
      await page.waitForFunction(() => document.getElementById('status').dataset.state === 'done', null, { timeout: 20000 });
      await page.waitForTimeout(200);
      await page.locator('#view-3d').scrollIntoViewIfNeeded();
      await page.waitForTimeout(200); // drawn once in sight
      const differing = (a, b) => a.sample.reduce((n, v, i) => n + (Math.abs(v - b.sample[i]) > 24 ? 1 : 0), 0);
      const before = await canvasPixels(page, 'view-3d');
      assert(before.webgl === 'yes' && before.ink > 0.01 && before.points > 10, `3-D view: WebGL ${before.webgl}, ${(100 * before.ink).toFixed(1)} % of the pixels inked, ${before.points} map points`);
      // Headless Chromium without a GPU draws WebGL in software (SwiftShader): no multisampling.
      assert(before.antialias === 'false', `3-D view in software WebGL: antialias ${before.antialias}`);
      const box = await page.locator('#view-3d').boundingBox();
      await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
      await page.mouse.down();
      await page.mouse.move(box.x + box.width / 2 + 120, box.y + box.height / 2 + 40, { steps: 6 });
      await page.mouse.up();
      const dragged = await canvasPixels(page, 'view-3d');
      const changed = differing(before, dragged);
      assert(dragged.orbit !== before.orbit && changed > 200 && dragged.ink > 0.01, `after a drag: orbit ${before.orbit} → ${dragged.orbit}, ${changed} sampled pixels changed`);
      await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
      await page.mouse.wheel(0, -300);
      await page.waitForTimeout(100);
      const zoomed = await canvasPixels(page, 'view-3d');
      const distance = (o) => Number(o.orbit.split(',')[2]);
      assert(distance(zoomed) < distance(dragged), `the wheel did not zoom in: distance ${distance(dragged)} → ${distance(zoomed)}`);
      await page.screenshot({ path: path.join(SHOTS, 'view3d.png'), fullPage: false, clip: { x: 0, y: Math.max(0, box.y - 60), width: VIEWPORT.width, height: Math.min(VIEWPORT.height, box.height + 120) } });
      // The timeline: back to frame 100.
      const latest = await page.evaluate(() => document.getElementById('camera-view').dataset.caption);
      // The summary box as text, label → value; the deleted features the 3-D view draws.
      const summaryNow = () => page.evaluate(() => {
        const out = {};
        const dts = [...document.querySelectorAll('#summary dt')];
        for (const dt of dts) out[dt.textContent] = dt.nextElementSibling?.textContent ?? '';
        return { rows: out, retired: Number(document.getElementById('view-3d').dataset.retired) };
      });
      const deletedOf = (rows) => Number((rows['features in the state / deleted'] ?? '').split('/')[1]);
      const summaryLatest = await summaryNow();
      const cameraBefore = await canvasPixels(page, 'camera-view');
      const top = await canvasPixels(page, 'top-view');
      await page.evaluate(() => {
        const s = document.getElementById('timeline');
        s.value = '100';
        s.dispatchEvent(new Event('input'));
      });
      await page.waitForFunction(() => /^frame 100 /.test(document.getElementById('camera-view').dataset.caption ?? ''), null, { timeout: 5000 });
      await page.waitForTimeout(100);
      const got = await page.evaluate(() => ({
        caption: document.getElementById('camera-view').dataset.caption,
        label: document.getElementById('timeline-label').textContent,
        slider: document.getElementById('timeline').value,
        cursors: [...document.querySelectorAll('.plot[data-cursor]')].map((p) => p.dataset.cursor),
        state: document.getElementById('status').dataset.state,
      }));
      const cameraAt = await canvasPixels(page, 'camera-view');
      const topAt = await canvasPixels(page, 'top-view');
      const summaryAt = await summaryNow();
      await page.screenshot({ path: path.join(SHOTS, 'timeline.png') });
      // The summary box is the run's after frame 100 (the Runner's then), the deleted features
      // those deleted by then: fewer than at the end, and as many as the summary counts.
      assert(/^101 of 300, up to frame 100 /.test(summaryAt.rows.frames ?? ''), `summary frames at 100: "${summaryAt.rows.frames}" (latest "${summaryLatest.rows.frames}")`);
      assert(summaryAt.rows['reprojection RMS'] !== summaryLatest.rows['reprojection RMS'], `the summary's reprojection RMS stayed ${summaryAt.rows['reprojection RMS']}`);
      assert(deletedOf(summaryAt.rows) < deletedOf(summaryLatest.rows) && summaryAt.retired === deletedOf(summaryAt.rows) && summaryLatest.retired === deletedOf(summaryLatest.rows),
        `deleted: at 100 the summary says ${deletedOf(summaryAt.rows)} and the 3-D view draws ${summaryAt.retired}; at the end ${deletedOf(summaryLatest.rows)} and ${summaryLatest.retired}`);
      assert(got.cursors.length >= 3 && got.cursors.every((c) => c === '100'), `plot cursors ${got.cursors}`);
      assert(differing(cameraBefore, cameraAt) > 100 && differing(top, topAt) > 20, `the views did not change: camera ${differing(cameraBefore, cameraAt)}, top ${differing(top, topAt)} sampled pixels`);
      assert(got.label.startsWith('frame 100 of 299') && got.slider === '100', `timeline label "${got.label}", slider at ${got.slider}`);
      await page.click('#timeline-live');
      await page.waitForFunction((c) => document.getElementById('camera-view').dataset.caption === c, latest, { timeout: 5000 });
      const cursorsAfter = await page.evaluate(() => [...document.querySelectorAll('.plot[data-cursor]')].map((p) => p.dataset.cursor).filter(Boolean));
      await page.close();
      assert(cursorsAfter.length === 0, `cursors left after "latest": ${cursorsAfter}`);
      return `3-D: ${(100 * before.ink).toFixed(1)} % of the pixels inked, ${before.points} map points, antialias ${before.antialias} (software WebGL); a drag changed ${changed} of ${before.sample.length / 3} sampled pixels (orbit ${before.orbit} → ${dragged.orbit}); the wheel: distance ${distance(dragged).toFixed(2)} → ${distance(zoomed).toFixed(2)}; timeline to 100: "${got.caption.slice(0, 40)}…" (was "${latest.slice(0, 12)}…"), label "${got.label}", cursor on ${got.cursors.length} plots, ${got.state}; summary "${summaryAt.rows.frames}", RMS ${summaryAt.rows['reprojection RMS']} (end ${summaryLatest.rows['reprojection RMS']}), deleted ${summaryAt.retired} (end ${summaryLatest.retired}); "latest" back`;
    });

    await check('Suggest settings: off for a scene; on uploaded tracks (the room\'s first 80 frames, its config without "filter") it runs wasm tuneTracks in the Worker with progress, shows one line and applies the Node result to the panel', async () => {
      const before = problems.length;
      const tracks = `${roomSim.tracks.split('\n').filter((l) => l.startsWith('#') || (l.trim() !== '' && Number(l.split(' ')[0]) < 80)).join('\n')}\n`;
      const file = JSON.parse(roomText);
      delete file.filter;
      const configText = JSON.stringify(file);
      // What the page must suggest: the wasm's search over the same tracks, config and panel filter.
      const source = { kind: 'upload', key: 'upload', name: 'room-80.txt', tracks: { name: 'room-80.txt' }, config: { name: 'room-config.json', text: configText, file }, truth: null, file };
      const input = runInput(source, defaultsFor(file, { isScene: false, hasTruth: false }));
      const set = wasm.TrackSet.fromText(tracks, 'room-80.txt');
      let want;
      try {
        want = wasm.tuneTracks(set, input.configJson, { filter: input.filterJson });
      } finally {
        set.free();
      }
      const chosen = want.candidates[want.chosen];
      assert(want.admissible, `the Node search found no admissible candidate: ${JSON.stringify(chosen)}`);
      const page = await openPage(browser, `${base}/`);
      await openUploads(page);
      const off = await page.evaluate(() => ({ disabled: document.getElementById('suggest').disabled, hint: document.getElementById('suggest-hint').hidden ? null : document.getElementById('suggest-hint').textContent }));
      assert(off.disabled && off.hint?.includes('for uploaded tracks'), `on the room: ${JSON.stringify(off)}`);
      assert((await uploadText(page, 'upload-config', 'room-config.json', configText)).ok, 'config not accepted');
      assert((await uploadText(page, 'upload-tracks', 'room-80.txt', tracks)).ok, 'tracks not accepted');
      await page.waitForFunction(() => !document.getElementById('suggest').disabled, null, { timeout: 10000 });
      const accelBefore = await page.inputValue('#p-filter-linear_accel_std');
      await page.click('#suggest');
      await page.waitForSelector('#progress[data-phase="tuning"]', { timeout: 10000 });
      await page.waitForFunction(() => document.getElementById('suggest-msg').textContent.startsWith('suggested'), null, { timeout: 120000 });
      const got = await page.evaluate(() => ({
        line: document.getElementById('suggest-msg').textContent,
        cls: document.getElementById('suggest-msg').className,
        phase: document.getElementById('progress').dataset.phase,
      }));
      const line = `suggested: σ_a = σ_α = ${chosen.accelStd}, pixel_std = ${chosen.pixelStd} px (mean NIS/dof ${chosen.meanNis.toFixed(2)}, ${(100 * chosen.rejectedShare).toFixed(1)} % rejected) — applied`;
      assert(got.line === line && got.cls === 'msg ok', `the line "${got.line}" (${got.cls}), want "${line}"`);
      assert(got.phase !== 'tuning', 'the progress box still shows the search');
      const panel = { linear: await page.inputValue('#p-filter-linear_accel_std'), angular: await page.inputValue('#p-filter-angular_accel_std'), pixel: await page.inputValue('#p-filter-pixel_std') };
      assert(panel.linear === String(want.filter.linear_accel_std) && panel.angular === String(want.filter.angular_accel_std) && panel.pixel === String(want.filter.pixel_std),
        `the panel ${JSON.stringify(panel)}, the Node result ${want.filter.linear_accel_std}/${want.filter.angular_accel_std}/${want.filter.pixel_std}`);
      await page.waitForFunction(() => ['playing', 'done'].includes(document.getElementById('status').dataset.state), null, { timeout: 10000 });
      const url = new URL(page.url()).searchParams;
      assert(url.get('source') === 'upload' && (panel.linear === accelBefore || url.get('filter.linear_accel_std') === panel.linear), `URL ${page.url()}`);
      await page.screenshot({ path: path.join(SHOTS, 'suggest-settings.png') });
      await page.close();
      assert(problems.length === before, problems.slice(before).join('; '));
      return `"${got.line}"; linear_accel_std ${accelBefore} → ${panel.linear}`;
    });

    await check('a camera path (TUM) upload becomes a scene that plays with its truth, with a note of its frames, fps, points and irregular steps; a bad line is named', async () => {
      const page = await openPage(browser, `${base}/`);
      await openUploads(page);
      const bad = await uploadText(page, 'upload-path', 'bad.tum', '0 0 0 0 0 0 0 1\n0.1 0 0\n');
      assert(!bad.ok && bad.text.includes('bad.tum:2'), `a bad line: ${bad.text}`);
      const tum = smoothPath(240, 120);
      const camera = JSON.parse(roomText).camera;
      const want = wasm.sceneFromTrajectory(tum, 'sway.tum', JSON.stringify({ ...camera, ...defaultsFor(JSON.parse(roomText), { isScene: true, hasTruth: true }).camera }), {});
      assert(want.frames === 240 && want.irregularSteps === 1 && Math.abs(want.fps - 30) < 1e-9, `the wasm scene: ${JSON.stringify({ ...want, scene: undefined })}`);
      await page.selectOption('#speed', 'max');
      const note = await uploadText(page, 'upload-path', 'sway.tum', tum);
      assert(note.ok, `not accepted: ${note.text}`);
      for (const part of [`${want.frames} frames`, `${want.fps} fps`, `${want.points} points`, `${want.medianVisible} seen`, '1 irregular time step']) {
        assert(note.text.includes(part), `the note "${note.text}" does not say ${part}`);
      }
      await page.waitForFunction(() => ['done', 'error'].includes(document.getElementById('status').dataset.state), null, { timeout: 30000 });
      await page.waitForTimeout(150);
      const s = await status(page);
      const got = await page.evaluate(() => ({
        source: document.getElementById('source').value,
        error: document.getElementById('run-error').hidden ? null : document.getElementById('run-error').textContent,
        points: Number(document.querySelector('#plot-error').dataset.points),
        health: document.querySelector('#summary dd.health-line')?.textContent,
        url: new URL(location.href).searchParams.get('files'),
      }));
      await page.screenshot({ path: path.join(SHOTS, 'camera-path.png') });
      await page.close();
      assert(s.state === 'done' && s.total === String(want.frames) && !got.error, `state ${s.state}, ${s.frames} of ${s.total}: ${got.error}`);
      assert(got.source === 'scene-file' && got.points > 100 && got.url === 'sway.tum', `source ${got.source}, ${got.points} position errors plotted, files=${got.url}`);
      return `"${note.text}"; played to the end (${s.frames} frames, with the truth; health: ${got.health}); bad.tum: "${bad.text.slice(0, 80)}"`;
    });

    let lab; // the page of the Experiments cases
    await check('the first visit shows the "what you are seeing" overlay once: dismissed, it stays so after a reload; Help opens the help', async () => {
      const before = problems.length;
      const page = await openPage(browser, `${base}/`, { firstVisit: true });
      const first = await page.evaluate(() => ({ open: document.getElementById('guide').open, stored: localStorage.getItem('monoslam.guide-seen') }));
      assert(first.open && first.stored === null, `first visit: overlay open ${first.open}, stored ${first.stored}`);
      await page.screenshot({ path: path.join(SHOTS, 'guide-overlay.png') });
      await page.click('#guide-close');
      const dismissed = await page.evaluate(() => ({ open: document.getElementById('guide').open, stored: localStorage.getItem('monoslam.guide-seen') }));
      assert(!dismissed.open && dismissed.stored === '1', `after "Got it": open ${dismissed.open}, stored ${dismissed.stored}`);
      await page.reload();
      await page.waitForFunction(() => ['playing', 'paused', 'done'].includes(document.getElementById('status').dataset.state));
      await page.waitForTimeout(300);
      const again = await page.evaluate(() => document.getElementById('guide').open);
      assert(!again, 'the overlay came back after a reload');
      await page.click('#help-button');
      const help = await page.evaluate(() => document.getElementById('help').open);
      await page.keyboard.press('Escape');
      const closed = await page.evaluate(() => !document.getElementById('help').open && !document.getElementById('guide').open);
      // A second fresh visitor: "Open the help" from the overlay dismisses it and opens the help.
      const other = await openPage(browser, `${base}/`, { firstVisit: true });
      await other.click('#guide-help');
      const second = await other.evaluate(() => ({ guide: document.getElementById('guide').open, help: document.getElementById('help').open, stored: localStorage.getItem('monoslam.guide-seen') }));
      await other.close();
      await page.close();
      assert(help && closed, `Help: opened ${help}, closed with Escape ${closed}`);
      assert(!second.guide && second.help && second.stored === '1', `"Open the help" from the overlay: ${JSON.stringify(second)}`);
      assert(problems.length === before, problems.slice(before).join('; '));
      return `first visit: overlay open, nothing stored; "Got it": closed, monoslam.guide-seen = 1; after a reload: not shown; Help opens the help, Escape closes it; "Open the help": overlay closed and remembered, help open`;
    });

    await check('the help has a paragraph for every view and plot, and the glossary every term with its formula (as src/ekf and docs/filter.md write them); it fits at 1366 and 390 px', async () => {
      const page = await openPage(browser, `${base}/`);
      await page.waitForFunction(() => document.querySelectorAll('#plots .plot').length >= 6);
      await page.click('#help-button');
      const got = await page.evaluate(() => {
        const about = (id) => document.querySelector(`#help [data-about="${id}"]`)?.textContent.replace(/\s+/g, ' ').trim() ?? null;
        const views = [...document.querySelectorAll('.views canvas')].map((c) => c.id);
        const plots = [...document.querySelectorAll('#plots .plot')].map((p) => p.id);
        return {
          paragraphs: Object.fromEntries([...views, ...plots, 'health'].map((id) => [id, about(id)])),
          terms: Object.fromEntries([...document.querySelectorAll('#help .glossary dt')].map((dt) => [dt.id, dt.nextElementSibling.textContent.replace(/\s+/g, ' ')])),
          presets: document.querySelectorAll('#help-presets dt a[data-preset]').length,
        };
      });
      const missing = Object.entries(got.paragraphs).filter(([, text]) => !text || text.length < 100).map(([id]) => id);
      assert(Object.keys(got.paragraphs).length >= 9 && missing.length === 0, `no paragraph (or a short one) for ${missing.join(', ')} of ${Object.keys(got.paragraphs).join(', ')}`);
      // Every term, with its formula as the sources write it.
      const source = await readFile(path.join(ROOT, 'src', 'ekf', 'inverse_depth.rs'), 'utf8');
      assert(source.includes('m(θ, φ) = (cos φ sin θ, −sin φ, cos φ cos θ)') && source.includes('L = 4 σ_d |cos α| / ‖p − r^W‖') && source.includes('σ_d = σ_ρ / ρ²'), 'inverse_depth.rs no longer writes m(θ, φ) or L as the help does');
      const book = await readFile(path.join(ROOT, 'docs', 'filter.md'), 'utf8');
      const filterSection = book.slice(book.indexOf('# The filter'), book.indexOf('## Results on the example scenes'));
      assert(filterSection.includes('m = (cos φ sin θ, −sin φ, cos φ cos θ)') && filterSection.includes('4 σ_d |cos α| / d'), 'docs/filter.md no longer writes m or the linearity index as the help does');
      const want = {
        'term-nis': ['NIS = νᵀ S⁻¹ ν', 'S = H P Hᵀ + R', '2m degrees of freedom'],
        'term-nees': ['NEES = eᵀ P_rr⁻¹ e', '3 dof', '[0.22, 9.35]'],
        'term-sim3': ['s R p + t', 'Σᵢ ‖yᵢ − (s R xᵢ + t)‖²', 'Umeyama'],
        'term-inverse-depth': ['y = (x, y, z, θ, φ, ρ)', 'p = (x, y, z) + (1/ρ)·m(θ, φ)', 'm(θ, φ) = (cos φ sin θ, −sin φ, cos φ cos θ)'],
        'term-rho': ['ρ₀', 'σ_ρ', '0.1 /m', '0.5 /m'],
        'term-linearity': ['L = 4σ_d |cos α| / d', 'σ_d = σ_ρ / ρ²', 'd = ‖p − r‖', '(0.1)'],
        'term-gate': ['νᵢᵀ Sᵢ⁻¹ νᵢ', '5.9915', '13.8155'],
        'term-ransac': ['one measurement', '⌈log(1 − p) / log ε⌉', 'rescued'],
      };
      for (const [id, parts] of Object.entries(want)) {
        const text = got.terms[id];
        assert(text, `no glossary term ${id} (terms: ${Object.keys(got.terms).join(', ')})`);
        for (const part of parts) assert(text.includes(part), `${id} does not say "${part}": ${text.slice(0, 160)}`);
      }
      // The numbers it quotes are the library's: the χ² points of 2 dof, the NEES band of 3.
      const [low3, high3] = wasm.chi2Band(3);
      assert(low3.toFixed(2) === '0.22' && high3.toFixed(2) === '9.35' && FILTER_DEFAULTS.gate_chi2.toFixed(4) === '5.9915' && FILTER_DEFAULTS.initial_inverse_depth === 0.1 && FILTER_DEFAULTS.inverse_depth_std === 0.5 && FILTER_DEFAULTS.linearity_threshold === 0.1,
        `band ${low3}–${high3}, gate ${FILTER_DEFAULTS.gate_chi2}, ρ₀ ${FILTER_DEFAULTS.initial_inverse_depth}, σ_ρ ${FILTER_DEFAULTS.inverse_depth_std}, threshold ${FILTER_DEFAULTS.linearity_threshold}`);
      assert(got.presets === PRESETS.length, `the help lists ${got.presets} presets of ${PRESETS.length}`);
      await page.screenshot({ path: path.join(SHOTS, 'help.png') });
      const fits = [];
      for (const width of [1366, 390]) {
        await page.setViewportSize({ width, height: 900 });
        await page.waitForTimeout(200);
        const box = await page.evaluate(() => {
          const r = document.getElementById('help').getBoundingClientRect();
          return { left: r.left, right: r.right, top: r.top, bottom: r.bottom, scroll: document.documentElement.scrollWidth, height: innerHeight };
        });
        await page.screenshot({ path: path.join(SHOTS, `help-${width}.png`) });
        assert(box.left >= 0 && box.right <= width && box.top >= 0 && box.bottom <= box.height && box.scroll <= width, `the help at ${width} px: ${JSON.stringify(box)}`);
        fits.push(`${width} px: ${Math.round(box.left)}–${Math.round(box.right)} × ${Math.round(box.top)}–${Math.round(box.bottom)}`);
      }
      await page.close();
      return `${Object.keys(got.paragraphs).length} paragraphs (${Object.keys(got.paragraphs).join(', ')}); ${Object.keys(want).length} glossary terms with their formulas; ${got.presets} presets; ${fits.join(', ')}`;
    });

    await check('the parameter panel shows the basic parameters first (the schema\'s basic flags), the rest under a closed "Advanced" that a link changing one of them opens', async () => {
      const page = await openPage(browser, `${base}/`);
      const panel = () => page.evaluate(() => {
        const keys = (sel) => [...document.querySelectorAll(sel)].map((r) => (r.dataset.group ? `${r.dataset.group}.${r.dataset.key}` : r.querySelector('input').id.replace(/^p-/, '')));
        const advanced = document.getElementById('advanced');
        return {
          basic: keys('#params > .field, #params > fieldset .field'),
          advanced: keys('#advanced .field'),
          open: advanced.open,
          summary: advanced.querySelector('summary').textContent,
          firstAdvanced: [...document.getElementById('params').children].indexOf(advanced),
          children: document.getElementById('params').children.length,
        };
      });
      const room = await panel();
      const want = ['initFromTruth', ...GROUPS.flatMap((g) => g.fields.filter((f) => f.basic).map((f) => `${g.group}.${f.key}`))];
      const all = GROUPS.reduce((n, g) => n + g.fields.length, 1);
      assert(JSON.stringify(room.basic) === JSON.stringify(want), `basic ${room.basic.join(', ')}; want ${want.join(', ')}`);
      assert(room.basic.length >= 8 && room.basic.length <= 12 && room.basic.length + room.advanced.length === all, `${room.basic.length} basic + ${room.advanced.length} advanced of ${all}`);
      assert(!room.open && room.firstAdvanced === room.children - 1 && room.summary === `Advanced: ${room.advanced.length} more parameters`, `Advanced: ${JSON.stringify(room)}`);
      const schemaBasic = wasm.filterSchema().filter((f) => f.basic).map((f) => f.key);
      await page.close();
      // A link that changes an advanced field (the camera's focal length) opens Advanced.
      const linked = await openPage(browser, `${base}/?source=room&camera.fx=400`);
      const l = await linked.evaluate(() => ({ open: document.getElementById('advanced').open, changed: document.querySelector('#advanced .field[data-key=fx]').classList.contains('changed') }));
      await linked.close();
      assert(l.open && l.changed, `?camera.fx=400: Advanced open ${l.open}, fx marked ${l.changed}`);
      return `room: ${room.basic.length} basic (${room.basic.join(', ')}), ${room.advanced.length} under Advanced (closed); the schema's basic: ${schemaBasic.join(', ')}; ?camera.fx=400 opens Advanced`;
    });

    await check('each preset runs from one click (a link: the page\'s URL becomes its query), plays frames, with no console error', async () => {
      const before = problems.length;
      const page = await openPage(browser, `${base}/`);
      const shown = await page.evaluate(() => [...document.querySelectorAll('#preset-list a.preset')].map((a) => ({ id: a.dataset.preset, href: a.getAttribute('href'), title: a.title })));
      assert(shown.length === PRESETS.length && shown.every((a, i) => a.id === PRESETS[i].id && a.href === `?${PRESETS[i].query}` && a.title === PRESETS[i].teaches), `the strip: ${JSON.stringify(shown.map((a) => a.id))}`);
      const lines = [];
      for (const preset of PRESETS) {
        if (preset.id === 's3') continue; // below, to the end
        const run = (await status(page)).run;
        const t0 = Date.now();
        await page.click(`#preset-list a[data-preset="${preset.id}"]`);
        await page.waitForFunction((r) => { const d = document.getElementById('status').dataset; return d.run !== r && Number(d.frames) >= Math.min(30, Number(d.total)) && ['playing', 'done'].includes(d.state); }, run, { timeout: 30000 });
        const seconds = (Date.now() - t0) / 1000;
        const got = await page.evaluate(() => ({
          url: location.search, note: document.getElementById('preset-note').dataset.preset, current: document.querySelector('#preset-list a[aria-current=true]')?.dataset.preset,
          error: document.getElementById('run-error').hidden ? null : document.getElementById('run-error').textContent, notice: document.getElementById('notice').hidden ? null : document.getElementById('notice').textContent,
          source: document.getElementById('source').value,
        }));
        const s = await status(page);
        const pairs = (q) => [...new URLSearchParams(q)].map(([k, v]) => `${k}=${v}`).sort().join('&');
        assert(pairs(got.url) === pairs(preset.query) && got.note === preset.id && got.current === preset.id, `${preset.id}: URL ${got.url}, note ${got.note}, marked ${got.current}`);
        assert(!got.error && !got.notice && got.source === new URLSearchParams(preset.query).get('source'), `${preset.id}: error ${got.error}, notice ${got.notice}, source ${got.source}`);
        assert(problems.length === before, `${preset.id}: ${problems.slice(before).join('; ')}`);
        const rms = (await summaryOf(page))['reprojection RMS'];
        lines.push(`${preset.id} ${s.frames}/${s.total} frames in ${seconds.toFixed(1)} s, RMS ${rms}`);
      }
      await page.screenshot({ path: path.join(SHOTS, 'preset.png') });
      // A preset's link opened as a page gives the same state.
      const linked = await openPage(browser, `${base}/?${PRESETS.find((p) => p.id === 'outliers-ransac').query}`);
      const l = await linked.evaluate(() => ({ note: document.getElementById('preset-note').dataset.preset, ransac: document.getElementById('p-ransac-enabled').checked, gate: document.getElementById('p-filter-gate_chi2-null').checked }));
      await linked.close();
      await page.close();
      assert(l.note === 'outliers-ransac' && l.ransac && l.gate, `the outliers-ransac link opened: ${JSON.stringify(l)}`);
      return `${lines.join('; ')}; the outliers-ransac link reproduces it`;
    });

    await check('each preset\'s sentence quotes the numbers its run gives, played to the end (the summary table), and what it teaches holds', async () => {
      const before = problems.length;
      const page = await openPage(browser, `${base}/`);
      await page.selectOption('#speed', 'max');
      // Runs `start` (a click or a navigation) to its last frame; the summary table's rows.
      const toEnd = async (start) => {
        const run = (await status(page)).run;
        await start();
        await page.waitForFunction((r) => { const d = document.getElementById('status').dataset; return d.run !== r && d.state === 'done' && d.frames === d.total; }, run, { timeout: 120000 });
        await page.waitForTimeout(300); // the last summary
        return summaryOf(page);
      };
      const rows = {};
      for (const preset of PRESETS) {
        if (['s3', 'ekf-vs-oc'].includes(preset.id)) continue; // their own checks, below
        rows[preset.id] = await toEnd(() => page.click(`#preset-list a[data-preset="${preset.id}"]`));
      }
      // The runs the sentences compare with: the sample tracks with their own focal length, and
      // the fast flight with σ_a = σ_α = 0.5 ("set both to 0.5").
      const other = {};
      for (const [id, query] of [['sample', 'source=sample'], ['slow', 'source=V102&filter.linear_accel_std=0.5&filter.angular_accel_std=0.5']]) {
        await page.goto(`${base}/?${query}`);
        await page.selectOption('#speed', 'max');
        await page.waitForFunction(() => { const d = document.getElementById('status').dataset; return d.state === 'done' && d.frames === d.total; }, null, { timeout: 120000 });
        await page.waitForTimeout(300);
        other[id] = await summaryOf(page);
      }
      await page.close();
      const num = (r, key) => parseFloat(r[key]);
      const rms2 = (r) => num(r, 'reprojection RMS').toFixed(2);
      const nis2 = (r) => num(r, 'mean NIS / dof (1 if consistent)').toFixed(2);
      const nees = (r) => r['mean NEES (3 if consistent)'];
      const sim3 = (r) => r['… after the best Sim(3) alignment (the shape)'].match(/· ([\d.]+ %) of/)[1];
      const scale = (r) => r['… the alignment\'s scale (truth m per estimate unit)'];
      const thousands = (v) => Math.round(Number(v)).toLocaleString('en-US');
      const r = rows;
      const quotes = {
        'noise-free': [`Sim(3) ATE ${sim3(r['noise-free'])}`, `scale drifts by ${(100 * Math.abs(1 - Number(scale(r['noise-free'])))).toFixed(1)} %`, `mean NEES of ${nees(r['noise-free'])},`,
          `inside its band on ${r['noise-free']['NEES inside its 95 % band']} of frames`],
        'sigma-1': [`reprojection RMS ${rms2(r['sigma-1'])} px`, `NIS/dof ${nis2(r['sigma-1'])}`, `mean NEES ${nees(r['sigma-1'])}, inside the band on ${r['sigma-1']['NEES inside its 95 % band']} of frames`,
          `Sim(3) ATE ${sim3(r['sigma-1'])} of its length against ${sim3(r['noise-free'])} noise-free`, `Sim(3) scale ${scale(r['sigma-1'])}`],
        fig6: [`(${rms2(r.fig6)} px, ${Math.round(50 * num(r.fig6, 'reprojection RMS'))} %)`],
        'wrong-focal': [`reprojection RMS ${rms2(r['wrong-focal'])} px against ${rms2(other.sample)}`, `NEES in the thousands (${thousands(nees(r['wrong-focal']))})`],
        'outliers-gate': [`${thousands(r['outliers-gate']['rejected observations'])} in all`],
        'outliers-ransac': [],
        'no-gate': [`reprojection RMS ${Math.round(num(r['no-gate'], 'reprojection RMS'))} px`],
        'fast-motion': [`Sim(3) ATE ${sim3(r['fast-motion'])}`, `recoveries in ${other.slow['frames with recoveries (ticks at the foot)']} frames`],
      };
      const missing = [];
      for (const [id, qs] of Object.entries(quotes)) {
        const teaches = PRESETS.find((p) => p.id === id).teaches;
        for (const q of qs) if (!teaches.includes(q)) missing.push(`${id}: "${q}"`);
      }
      assert(Object.keys(quotes).length === PRESETS.length - 2, `quotes for ${Object.keys(quotes)}`);
      assert(missing.length === 0, `the sentences do not say ${missing.join(' | ')} (the page shows ${JSON.stringify(rows)}; ${JSON.stringify(other)})`);
      // The lessons: noise-free under a third of the 3 of a consistent filter (P too cautious),
      // σ = 1 inside the band and above the noise-free run's; the wrong focal length
      // trusted but in the thousands; the gate and RANSAC each keep the outliers out and hold the
      // path, without either the run is lost; the fast flight holds and, with σ = 0.5, is not trusted.
      const health = (row) => row.health;
      assert(Number(nees(r['noise-free'])) < 3 / 3 && Number(nees(r['sigma-1'])) > Number(nees(r['noise-free'])) && Number(nees(r['sigma-1'])) > 0.22 && Number(nees(r['sigma-1'])) < 9.35, `NEES noise-free ${nees(r['noise-free'])}, σ = 1 ${nees(r['sigma-1'])}`);
      assert(health(r['wrong-focal']) === 'trusted' && Number(nees(r['wrong-focal'])) >= 1000, `wrong focal: ${health(r['wrong-focal'])}, NEES ${nees(r['wrong-focal'])}`);
      const [gate, ransac] = [r['outliers-gate'], r['outliers-ransac']].map((row) => row['… by the gate / RANSAC / unpredictable'].split(' / ').map(Number));
      assert(health(r['outliers-gate']) === 'trusted' && gate[0] === Number(r['outliers-gate']['rejected observations']) && gate[1] === 0 && parseFloat(sim3(r['outliers-gate'])) < 0.5, `the gate alone: ${health(r['outliers-gate'])}, ${gate}, Sim(3) ${sim3(r['outliers-gate'])}`);
      assert(health(r['outliers-ransac']) === 'trusted' && ransac[0] === 0 && ransac[1] > 0 && parseFloat(sim3(r['outliers-ransac'])) < 0.5, `RANSAC alone: ${health(r['outliers-ransac'])}, ${ransac}, Sim(3) ${sim3(r['outliers-ransac'])}`);
      assert(health(r['no-gate']) === 'NOT TRUSTED' && num(r['no-gate'], 'reprojection RMS') > 100, `no gate: ${health(r['no-gate'])}, RMS ${r['no-gate']['reprojection RMS']}`);
      assert(health(r['fast-motion']) === 'trusted' && health(other.slow) === 'NOT TRUSTED' && Number(other.slow['frames with no measurement (shaded)']) > 0 && Number(other.slow['frames with recoveries (ticks at the foot)']) > 0, `fast motion: ${health(r['fast-motion'])}; with σ = 0.5 ${JSON.stringify(other.slow)}`);
      assert(problems.length === before, problems.slice(before).join('; '));
      return Object.entries(quotes).map(([id, qs]) => `${id}: ${qs.length ? qs.join(', ') : health(r[id])}`).join('; ');
    });

    await check('the s3 preset: the real tracks fetched from the page\'s server (no upload) run to the end in one click — a straight path, reprojection RMS about a pixel', async () => {
      const before = problems.length;
      const page = await openPage(browser, `${base}/`);
      await page.selectOption('#speed', 'max');
      const t0 = Date.now();
      await page.click('#preset-list a[data-preset="s3"]');
      await page.waitForFunction(() => { const d = document.getElementById('status').dataset; return d.total === '720' && ['done', 'error'].includes(d.state); }, null, { timeout: 90000 });
      await page.waitForTimeout(200);
      const seconds = (Date.now() - t0) / 1000;
      const s = await status(page);
      const rows = await summaryOf(page);
      const rms = parseFloat(rows['reprojection RMS']);
      const got = await page.evaluate(() => ({
        url: location.search, source: document.getElementById('source').value, pixel: document.getElementById('p-filter-pixel_std').value,
        tracks: document.getElementById('upload-tracks-msg').textContent, config: document.getElementById('upload-config-msg').textContent,
      }));
      const tum = (await download(page, 'dl-trajectory')).bytes.toString();
      const points = dataLines(tum).map((l) => l.split(' ').slice(1, 4).map(Number));
      const line = straightness(points);
      await page.screenshot({ path: path.join(SHOTS, 'preset-s3.png') });
      await page.close();
      assert(s.state === 'done' && s.frames === '720', `state ${s.state}, ${s.frames} frames`);
      // The preset's filter is examples/filters/s3.json's, as its sentence says.
      const s3Filter = JSON.parse(await readFile(path.join(ROOT, 'examples', 'filters', 's3.json'), 'utf8'));
      assert(got.source === 's3' && new URLSearchParams(got.url).get('source') === 's3' && Number(got.pixel) === s3Filter.pixel_std, `source ${got.source}, URL ${got.url}, pixel_std ${got.pixel} (s3.json: ${s3Filter.pixel_std})`);
      assert(got.tracks.includes('bundled: data/s3/tracks.txt') && got.tracks.includes('720 frames') && got.config.includes('bundled: data/s3/camera.json'), `the upload slots: ${got.tracks} | ${got.config}`);
      assert(rms > 0.3 && rms < 1.5, `reprojection RMS ${rms} px`);
      const teaches = PRESETS.find((p) => p.id === 's3').teaches;
      assert(teaches.includes(`reprojection RMS about ${rms.toFixed(1)} px`), `the sentence does not say "about ${rms.toFixed(1)} px": ${teaches}`);
      assert(points.length === 720 && line.rms < 0.03 * line.extent && line.max < 0.06 * line.extent, `the path: ${points.length} poses, ${JSON.stringify(line)}`);
      assert(problems.length === before, problems.slice(before).join('; '));
      return `720 frames in ${seconds.toFixed(1)} s at max speed, fetched into the upload slots; reprojection RMS ${rms} px (${rows['mean NIS / dof (1 if consistent)']} NIS/dof); path ${line.extent.toFixed(2)} long along its axis, ${line.rms.toFixed(3)} RMS (${(100 * line.rms / line.extent).toFixed(1)} %), ${line.max.toFixed(3)} max off its straight line`;
    });

    await check('the compare preset (standard EKF vs OC-EKF): both runs on the same tracks play to the end together; the NEES and scale plots overlay both, labelled, with their bands; the 3-D view draws both paths with a legend; the numbers its sentence quotes are the page\'s; the second run is the OC-EKF\'s own run; Stop comparing goes back to one, the standard EKF the preset pins', async () => {
      const before = problems.length;
      const preset = PRESETS.find((p) => p.id === 'ekf-vs-oc');
      assert(preset && new URLSearchParams(preset.query).get('compare') === 'filter.linearization:observability_constrained', `the preset: ${JSON.stringify(preset)}`);
      const page = await openPage(browser, `${base}/`);
      await page.selectOption('#speed', 'max');
      const t0 = Date.now();
      await page.click(`#preset-list a[data-preset="${preset.id}"]`);
      await page.waitForFunction(() => document.getElementById('status').dataset.state === 'done' && document.querySelector('#compare-summary tr[data-key=frames]'), null, { timeout: 90000 });
      await page.waitForTimeout(300); // the last draw
      const seconds = (Date.now() - t0) / 1000;
      const got = await page.evaluate(() => {
        const plot = (id) => { const b = document.getElementById(id); return { series: b.dataset.series, byRun: b.dataset.pointsByRun, legend: [...b.querySelectorAll('.u-legend .u-series')].filter((e) => getComputedStyle(e).display !== 'none').map((e) => e.textContent.trim()) }; };
        return {
          url: location.search, bar: document.getElementById('compare-bar').hidden ? null : document.getElementById('compare-bar').dataset.labels,
          nees: plot('plot-nees'), scale: plot('plot-scale'), error: plot('plot-error'),
          paths: document.getElementById('view-3d').dataset.paths, legend3d: document.getElementById('view-3d-legend').dataset.labels,
          table: Object.fromEntries([...document.querySelectorAll('#compare-summary tbody tr')].map((tr) => [tr.dataset.key, [...tr.querySelectorAll('td')].map((td) => td.textContent)])),
          heads: [...document.querySelectorAll('#compare-summary thead th[data-run]')].map((th) => th.textContent),
          frames: document.getElementById('status').dataset.frames,
        };
      });
      const view3d = await canvasPixels(page, 'view-3d');
      await page.screenshot({ path: path.join(SHOTS, 'preset-compare.png'), fullPage: true });
      const pairs = (q) => [...new URLSearchParams(q)].map(([k, v]) => `${k}=${v}`).sort().join('&');
      assert(pairs(got.url) === pairs(preset.query), `URL ${got.url}`);
      assert(got.bar === 'standard EKF|OC-EKF' && got.heads.join('|') === 'standard EKF|OC-EKF', `the bar ${got.bar}, the table's columns ${got.heads}`);
      // Both runs to the end, frame for frame.
      const t = got.table;
      assert(got.frames === '600' && t.frames?.join() === '600,600', `frames: status ${got.frames}, table ${t.frames}`);
      // The plots: two series, named by the runs, with the χ² band (NEES) and each run's 2σ (scale).
      assert(got.nees.series === 'standard EKF|OC-EKF|2.5 %|97.5 %' && got.nees.legend.join('|') === got.nees.series, `the NEES plot's series ${got.nees.series}, legend ${got.nees.legend}`);
      assert(got.scale.series === 'standard EKF ± 2σ|OC-EKF ± 2σ|truth (1)' && got.scale.legend.join('|') === got.scale.series, `the scale plot's series ${got.scale.series}, legend ${got.scale.legend}`);
      assert(got.error.series === 'standard EKF|OC-EKF', `the error plot's series ${got.error.series}`);
      const [n0, n1] = got.nees.byRun.split(',').map(Number);
      const [s0, s1] = got.scale.byRun.split(',').map(Number);
      assert(n0 >= 590 && n1 === n0 && s0 >= 590 && s1 === s0, `points by run: NEES ${got.nees.byRun}, scale ${got.scale.byRun}`);
      // The 3-D view: both paths drawn whole, named in its legend; the second run's orange on it.
      const orange = [];
      for (let i = 0; i < view3d.sample.length; i += 3) {
        const [r, g, b] = view3d.sample.slice(i, i + 3);
        if (Math.abs(r - 224) < 30 && Math.abs(g - 123) < 30 && b < 60) orange.push(i);
      }
      assert(got.paths === '600,600' && got.legend3d === 'true path|standard EKF (its map)|OC-EKF' && orange.length > 0, `3-D paths ${got.paths}, legend ${got.legend3d}, ${orange.length} orange samples`);
      // The sentence quotes the table's numbers.
      const [ate0, ate1] = t['ate-sim3'].map((v) => v.replace(' %', ''));
      const [nees0, nees1] = t.nees;
      const [band0, band1] = t['nees-band'];
      const [[sc0, sd0], [sc1, sd1]] = t.scale.map((v) => v.match(/^([\d.]+) ± ([\d.]+) %$/).slice(1));
      const [in0, in1] = t['scale-2sigma'];
      const quoted = [
        `Sim(3) ATE ${ate0} % and ${ate1} %`, `mean NEES is ${nees0} (${band0} of frames inside the χ² band)`, `scale ${sc0} to ±${sd0} %`, `2σ on ${in0} of frames`,
        `mean NEES ${nees1} (${band1} inside)`, `scale ${sc1} ± ${sd1} %`, `2σ on ${in1} of frames.`,
      ];
      const missing = quoted.filter((q) => !preset.teaches.includes(q));
      assert(missing.length === 0, `the sentence does not say ${missing.join(' | ')} (the page shows ${JSON.stringify(t)})`);
      // What the sentence teaches holds: the standard EKF far above the band and its scale's 2σ
      // missing the truth; the OC-EKF near 3 and its 2σ covering it.
      assert(Number(nees0) > 100 && Number(nees1) < 9.35 && parseFloat(in0) < 10 && parseFloat(in1) >= 95, `NEES ${nees0} / ${nees1}, truth in 2σ ${in0} / ${in1}`);
      // The second run is the OC-EKF's run on the same tracks: a page with that filter alone
      // shows the same numbers.
      const alone = await openPage(browser, `${base}/?source=V102&filter.linearization=observability_constrained`);
      await alone.selectOption('#speed', 'max');
      await alone.waitForFunction(() => document.getElementById('status').dataset.state === 'done', null, { timeout: 90000 });
      await alone.waitForTimeout(300);
      const one = await summaryOf(alone);
      await alone.close();
      assert(Number(one['mean NEES (3 if consistent)']).toPrecision(3) === Number(nees1).toPrecision(3) && one['… after the best Sim(3) alignment (the shape)'].includes(`${ate1} %`), `the OC-EKF alone: NEES ${one['mean NEES (3 if consistent)']}, Sim(3) ${one['… after the best Sim(3) alignment (the shape)']}; in the comparison ${nees1}, ${ate1} %`);
      // Stop comparing: one run again, the URL without compare.
      await page.click('#compare-stop');
      await page.waitForFunction(() => document.getElementById('compare-bar').hidden && !document.getElementById('compare-summary') && document.getElementById('plot-nees').dataset.series === 'NEES|2.5 %|97.5 %');
      const after = await page.evaluate(() => ({ url: location.search, note: document.getElementById('preset-note').dataset.preset, legend3d: document.getElementById('view-3d-legend').dataset.labels }));
      // The first run alone: the standard EKF the preset pins (no preset is that run alone, so no
      // preset is named), its NEES the first column's.
      await page.waitForFunction(() => document.getElementById('status').dataset.state === 'done', null, { timeout: 90000 });
      await page.waitForTimeout(300);
      const first = await summaryOf(page);
      await page.close();
      const q = new URLSearchParams(after.url);
      assert(!q.has('compare') && q.get('source') === 'V102' && q.get('filter.linearization') === 'standard' && after.note === '' && after.legend3d === 'true path|estimate', `after Stop comparing: ${JSON.stringify(after)}`);
      assert(Number(first['mean NEES (3 if consistent)']).toPrecision(3) === Number(nees0).toPrecision(3), `after Stop comparing the run's NEES is ${first['mean NEES (3 if consistent)']}, the standard EKF's in the comparison ${nees0}`);
      assert(problems.length === before, problems.slice(before).join('; '));
      return `600 + 600 frames in ${seconds.toFixed(1)} s at max speed; mean NEES ${nees0} vs ${nees1} (inside the band ${band0} vs ${band1}), scale ${t.scale.join(' vs ')}, truth in its 2σ ${in0} vs ${in1}, Sim(3) ${ate0} % vs ${ate1} %; the OC-EKF alone gives ${one['mean NEES (3 if consistent)']}; 3-D paths ${got.paths}`;
    });

    await check('uploads guide: the panel is open; after a track file alone it says a config is needed and offers the bundled cameras; one click applies one and the tracks run; a link made from it names the files to upload again', async () => {
      const before = problems.length;
      const page = await openPage(browser, `${base}/`);
      const start = await page.evaluate(() => ({ open: document.getElementById('uploads').open, need: document.getElementById('upload-next').dataset.need, cameras: document.getElementById('bundled-cameras').hidden }));
      assert(start.open && start.need === 'both' && start.cameras, `at the start: ${JSON.stringify(start)}`);
      const run = (await status(page)).run;
      await page.setInputFiles('#upload-tracks', path.join(S3, 'tracks.txt'));
      await page.locator('#upload-tracks-msg.ok').waitFor({ timeout: 15000 });
      const after = await page.evaluate(() => ({
        need: document.getElementById('upload-next').dataset.need, text: document.getElementById('upload-next').textContent,
        cameras: [...document.querySelectorAll('#bundled-cameras button')].filter((b) => b.offsetParent !== null).map((b) => b.textContent),
        source: document.getElementById('source').value, run: document.getElementById('status').dataset.run,
      }));
      assert(after.need === 'config' && after.text.includes('Now a config: the camera intrinsics') && after.cameras.length === 2, `after the track file: ${JSON.stringify(after)}`);
      assert(after.source === 'room' && after.run === run, `the tracks alone changed the run: ${JSON.stringify(after)}`);
      await page.screenshot({ path: path.join(SHOTS, 'upload-needs-config.png') });
      await page.click('#use-camera-0');
      await page.locator('#upload-config-msg.ok').waitFor({ timeout: 10000 });
      await page.waitForFunction((r) => { const d = document.getElementById('status').dataset; return d.run !== r && Number(d.frames) > 10; }, run, { timeout: 20000 });
      const applied = await page.evaluate(() => ({
        config: document.getElementById('upload-config-msg').textContent, need: document.getElementById('upload-next').dataset.need,
        cameras: document.getElementById('bundled-cameras').hidden, source: document.getElementById('source').value, url: location.search,
        fx: document.getElementById('p-camera-fx').value,
      }));
      const q = new URLSearchParams(applied.url);
      assert(applied.config.startsWith('camera.json (bundled: data/s3/camera.json): camera 640×480') && applied.need === 'none' && !applied.cameras, `after the s3 camera: ${JSON.stringify(applied)}`);
      assert(applied.source === 'upload' && q.get('source') === 'upload' && q.get('files') === 'tracks.txt,camera.json' && applied.fx === '525.0601431492404', `the run: ${JSON.stringify(applied)}`);
      // The EuRoC camera, a camera alone, is wrapped as a config.
      const run2 = (await status(page)).run;
      await page.click('#use-camera-1');
      await page.waitForFunction((r) => document.getElementById('status').dataset.run !== r && document.getElementById('upload-config-msg').className === 'msg ok', run2, { timeout: 20000 });
      const euroc = await page.textContent('#upload-config-msg');
      assert(euroc.startsWith('euroc-camera.json (bundled: examples/scenes/motions/euroc-camera.json): camera 752×480'), `the EuRoC camera: ${euroc}`);
      const link = page.url();
      await page.close();
      // The link made from these uploads: which files to upload again, at the inputs too.
      const again = await openPage(browser, link);
      const said = await again.evaluate(() => ({
        notice: document.getElementById('notice').textContent, tracks: document.getElementById('upload-tracks-msg').textContent,
        config: document.getElementById('upload-config-msg').textContent, next: document.getElementById('upload-next').textContent,
      }));
      await again.close();
      assert(said.notice.includes('the track file tracks.txt and the config euroc-camera.json') && said.tracks.includes('track file tracks.txt: upload it again')
        && said.config.includes('config euroc-camera.json') && said.config.includes('or use the bundled EuRoC camera') && said.next.includes('This link was made from'), `the link's notes: ${JSON.stringify(said)}`);
      assert(problems.length === before, problems.slice(before).join('; '));
      return `"${after.text.slice(0, 70)}…", offered: ${after.cameras.join(' / ')}; the s3 camera applied and ran (${q.get('files')}); the EuRoC camera wrapped; the link says "${said.notice.slice(0, 110)}…"`;
    });

    await check('Camera: image files and a camera.json run live — tracked in the Worker (wasm Tracker), filtered as they come, each frame drawn under its tracks; the downloaded tracks are the wasm Tracker\'s in Node on the same pixels and upload again', async () => {
      const before = problems.length;
      const page = await openPage(browser, `${base}/`);
      const names = await s3FrameNames();
      await page.setInputFiles('#camera-config', path.join(ROOT, 'data', 's3', 'camera.json'));
      const run = (await status(page)).run;
      await page.setInputFiles('#camera-images', names.map((n) => path.join(S3_FRAMES_DIR, n)));
      await page.waitForFunction((r) => { const d = document.getElementById('status').dataset; return d.run !== r && d.state === 'done'; }, run, { timeout: 60000 });
      await page.waitForTimeout(200);
      const got = await page.evaluate(() => {
        const b = document.getElementById('camera-budget').dataset;
        const c = document.getElementById('camera-view');
        // The image rectangle's pixels: a camera image is not the flat dark background.
        const ctx = c.getContext('2d');
        const d = ctx.getImageData(Math.round(c.width * 0.3), Math.round(c.height * 0.35), Math.round(c.width * 0.4), Math.round(c.height * 0.3)).data;
        const levels = new Set();
        for (let i = 0; i < d.length; i += 4) levels.add(d[i] >> 2);
        return {
          fed: Number(b.fed), tracks: Number(b.tracks), trackerMs: Number(b.trackerMs), filterMs: Number(b.filterMs), skipped: Number(b.skipped),
          image: c.dataset.image, levels: levels.size, msg: document.getElementById('camera-msg').textContent, guessed: document.getElementById('camera-msg').dataset.guessed,
          source: document.getElementById('source').value, total: document.getElementById('status').dataset.total, frames: Number(document.getElementById('status').dataset.frames),
          url: new URL(location.href).searchParams.get('source'),
        };
      });
      await page.screenshot({ path: path.join(SHOTS, 'camera-images.png') });
      await page.locator('#camera-view').screenshot({ path: path.join(SHOTS, 'camera-view-s3.png') });
      assert(got.fed === names.length && got.frames === names.length && got.total === String(names.length) && got.skipped === 0, `fed ${got.fed}, status ${got.frames} of ${got.total}, skipped ${got.skipped} of ${names.length} images`);
      assert(got.tracks >= 50 && got.trackerMs > 0 && got.filterMs > 0, `last frame: ${got.tracks} tracks, tracker ${got.trackerMs} ms, filter ${got.filterMs} ms`);
      assert(got.image === String(names.length - 1) && got.levels > 20, `the camera view's image: frame ${got.image}, ${got.levels} grey levels in its middle`);
      assert(got.source === 'camera' && got.url === 'camera' && got.guessed === 'false' && got.msg.includes('intrinsics from camera.json'), `source ${got.source} (URL ${got.url}); "${got.msg}"`);
      // The tracks as a file: the wasm Tracker's on the same pixels (decoded by this browser), in Node.
      const tracks = await download(page, 'dl-tracks');
      const text = tracks.bytes.toString('utf8');
      const rgba = await decodedFrames(page, names);
      const camera = JSON.parse(await readFile(path.join(ROOT, 'data', 's3', 'camera.json'), 'utf8'));
      const tracker = new wasm.Tracker(JSON.stringify(camera), 640, 480);
      for (const bytes of rgba) tracker.trackRgba(bytes);
      const want = tracker.tracksText();
      tracker.free();
      assert(text === want, `the page's tracks (${dataLines(text).length} lines) differ from the wasm Tracker's in Node (${dataLines(want).length} lines)`);
      const set = wasm.TrackSet.fromText(text, tracks.name);
      const stats = set.stats();
      set.free();
      assert(stats.frames === names.length && stats.features >= 50, `the downloaded ${tracks.name}: ${JSON.stringify(stats)}`);
      const trajectory = await download(page, 'dl-trajectory');
      const poses = dataLines(trajectory.bytes.toString('utf8'));
      await page.close();
      assert(poses.length === names.length, `the trajectory has ${poses.length} poses`);
      assert(problems.length === before, problems.slice(before).join('; '));
      return `${names.length} s3 images: ${got.fed} tracked and filtered, ${got.tracks} tracks in the last (tracker ${got.trackerMs} ms, filter ${got.filterMs} ms a frame), the image under them (${got.levels} grey levels); ${tracks.name}: ${stats.features} features, equal to the wasm Tracker in Node; trajectory ${poses.length} poses; "${got.msg.slice(0, 80)}…"`;
    });

    await check('Camera: a video file (a WebM this browser recorded of the s3 frames) plays, is tracked and filtered live, and ends with the video; Reset plays it again from frame 0', async () => {
      const before = problems.length;
      const page = await openPage(browser, `${base}/`);
      const names = await s3FrameNames();
      // A WebM of the frames at 10 fps, recorded from a canvas (MediaRecorder), as a user's video.
      const b64 = await page.evaluate(async (files) => {
        const frames = [];
        for (const name of files) frames.push(await createImageBitmap(await (await fetch(`data/s3/frames/${name}`)).blob()));
        const c = document.createElement('canvas');
        c.width = 640;
        c.height = 480;
        const ctx = c.getContext('2d');
        ctx.drawImage(frames[0], 0, 0);
        const stream = c.captureStream(10);
        const rec = new MediaRecorder(stream, { mimeType: 'video/webm' });
        const chunks = [];
        rec.ondataavailable = (e) => chunks.push(e.data);
        const stopped = new Promise((r) => (rec.onstop = r));
        rec.start();
        for (const f of [...frames, ...frames]) {
          ctx.drawImage(f, 0, 0);
          await new Promise((r) => setTimeout(r, 100));
        }
        rec.stop();
        await stopped;
        const bytes = new Uint8Array(await new Blob(chunks).arrayBuffer());
        let bin = '';
        for (let i = 0; i < bytes.length; i += 0x8000) bin += String.fromCharCode(...bytes.subarray(i, i + 0x8000));
        return btoa(bin);
      }, names);
      const webm = path.join(ROOT, 'out', 's3-frames.webm');
      await writeFile(webm, Buffer.from(b64, 'base64'));
      const run = (await status(page)).run;
      await page.setInputFiles('#camera-video', webm);
      await page.waitForFunction((r) => { const d = document.getElementById('status').dataset; return d.run !== r && d.state === 'done'; }, run, { timeout: 60000 });
      const got = await page.evaluate(() => ({ ...document.getElementById('camera-budget').dataset, frames: Number(document.getElementById('status').dataset.frames), total: document.getElementById('status').dataset.total, msg: document.getElementById('camera-msg').textContent, image: document.getElementById('camera-view').dataset.image }));
      assert(got.frames >= 5 && got.total === String(got.frames) && Number(got.fed) === got.frames && Number(got.tracks) >= 50 && got.image === String(got.frames - 1), `the video: ${JSON.stringify(got)}`);
      assert(got.msg.startsWith('video s3-frames.webm: 640×480; intrinsics guessed'), `"${got.msg}"`);
      const run2 = (await status(page)).run;
      await page.click('#reset');
      await page.waitForFunction((r) => { const d = document.getElementById('status').dataset; return d.run !== r && d.state === 'done'; }, run2, { timeout: 60000 });
      const again = await page.evaluate(() => ({ frames: Number(document.getElementById('status').dataset.frames), fed: Number(document.getElementById('camera-budget').dataset.fed) }));
      await page.close();
      assert(again.frames >= 5 && again.fed === again.frames, `after Reset: ${JSON.stringify(again)}`);
      assert(problems.length === before, problems.slice(before).join('; '));
      return `a ${(Buffer.from(b64, 'base64').length / 1024).toFixed(0)} KB WebM of 2.4 s: ${got.frames} frames tracked and filtered (${got.skipped} skipped while the worker was busy), ${got.tracks} tracks in the last; after Reset ${again.frames} again`;
    });

    await check('Camera: a fake webcam (Chromium\'s Y4M capture, made of the s3 frames) runs live: tracks and a trajectory appear, the intrinsics are guessed from 60° and said so, skipped frames and the tracker\'s and filter\'s times are shown; Stop ends the run', async () => {
      const before = problems.length;
      // The Y4M: the frames' grey levels (decoded by Chromium) as its Y plane, U = V = 128.
      const page0 = await openPage(browser, `${base}/`);
      const names = await s3FrameNames();
      // Grey frames: the R of each RGBA pixel (the JPEGs are grey).
      const greys = (await decodedFrames(page0, names)).map((d) => Buffer.from(d.filter((_, k) => k % 4 === 0)));
      await page0.close();
      const [w, h] = [640, 480];
      const chroma = Buffer.alloc((w / 2) * (h / 2) * 2, 128);
      const parts = [Buffer.from(`YUV4MPEG2 W${w} H${h} F15:1 Ip A1:1 C420jpeg\n`)];
      for (const g of greys) parts.push(Buffer.from('FRAME\n'), g, chroma);
      const y4m = path.join(ROOT, 'out', 'fake-webcam-s3.y4m');
      await writeFile(y4m, Buffer.concat(parts));
      const cam = await chromium.launch({
        executablePath: CHROMIUM,
        args: [...CHROMIUM_ARGS, '--use-fake-device-for-media-stream', '--use-fake-ui-for-media-stream', `--use-file-for-fake-video-capture=${y4m}`],
      });
      try {
        const page = await openPage(cam, `${base}/`);
        const run = (await status(page)).run;
        await page.click('#camera-webcam');
        await page.waitForFunction((r) => { const d = document.getElementById('status').dataset; return d.run !== r && Number(d.frames) >= 30; }, run, { timeout: 60000 });
        const during = await page.evaluate(() => ({
          state: document.getElementById('status').dataset.state, total: document.getElementById('status').dataset.total,
          budget: { ...document.getElementById('camera-budget').dataset }, budgetText: document.getElementById('camera-budget').textContent,
          msg: document.getElementById('camera-msg').textContent, fx: Number(document.getElementById('camera-msg').dataset.fx), guessed: document.getElementById('camera-msg').dataset.guessed,
          image: document.getElementById('camera-view').dataset.image, path: Number(document.querySelector('#plot-features')?.dataset.points ?? 0),
          stop: document.getElementById('camera-stop').disabled,
        }));
        await page.screenshot({ path: path.join(SHOTS, 'camera-webcam.png') });
        await page.click('#camera-stop');
        await page.waitForFunction(() => document.getElementById('status').dataset.state === 'done', null, { timeout: 10000 });
        const after = await page.evaluate(() => ({ frames: Number(document.getElementById('status').dataset.frames), total: document.getElementById('status').dataset.total, stop: document.getElementById('camera-stop').disabled }));
        const trajectory = dataLines((await download(page, 'dl-trajectory')).bytes.toString('utf8'));
        const tracks = await download(page, 'dl-tracks');
        await page.close();
        const set = wasm.TrackSet.fromText(tracks.bytes.toString('utf8'), tracks.name);
        const stats = set.stats();
        set.free();
        const fx = 320 / Math.tan(Math.PI / 6);
        assert(during.state === 'playing' && during.total === '' && !during.stop, `while live: state ${during.state}, total "${during.total}", Stop disabled ${during.stop}`);
        assert(during.guessed === 'true' && Math.abs(during.fx - fx) < 1e-9 && during.msg.includes('60° horizontal field of view'), `the intrinsics: "${during.msg}" (fx ${during.fx}, want ${fx})`);
        assert(Number(during.budget.tracks) >= 50 && Number(during.budget.trackerMs) > 0 && Number(during.budget.filterMs) > 0 && during.budget.skipped !== undefined && /skipped/.test(during.budgetText), `the budget line: ${during.budgetText}`);
        assert(Number(during.image) >= 29, `the camera view's image is of frame ${during.image}`);
        assert(after.frames >= 30 && after.total === String(after.frames) && after.stop && trajectory.length === after.frames && stats.frames === after.frames && stats.features >= 50,
          `after Stop: ${after.frames} frames of ${after.total}, Stop disabled ${after.stop}; trajectory ${trajectory.length} poses, tracks ${JSON.stringify(stats)}`);
        assert(problems.length === before, problems.slice(before).join('; '));
        return `the webcam (a ${greys.length}-frame Y4M, looping): ${during.budgetText}; "${during.msg.slice(0, 90)}…"; after Stop ${after.frames} frames, trajectory ${trajectory.length} poses, ${stats.features} features tracked`;
      } finally {
        await cam.close();
      }
    });

    await check('the sample files download, are valid (the tracks are the sample scene\'s simulation to 0.001 px, the truth exactly) and run from one click with their truth', async () => {
      const before = problems.length;
      const page = await openPage(browser, `${base}/`);
      const files = {};
      for (const a of await page.$$('#samples a[download]')) {
        const [dl] = await Promise.all([page.waitForEvent('download', { timeout: 15000 }), a.click()]);
        files[dl.suggestedFilename()] = await readFile(await dl.path(), 'utf8');
      }
      const names = Object.keys(files).sort().join(', ');
      assert(names === 'room-150-camera.json, room-150-tracks.txt, room-150-truth.tum, room-150.json', `downloaded ${names}`);
      const config = wasm.parseConfig(files['room-150-camera.json'], 'room-150-camera.json');
      const set = wasm.TrackSet.fromText(files['room-150-tracks.txt'], 'room-150-tracks.txt');
      const stats = set.stats();
      set.free();
      const poses = wasm.parseTruth(files['room-150-truth.tum'], config.fps, 'room-150-truth.tum');
      assert(config.camera.width === 640 && config.camera.fx === 500 && config.fps === 30 && stats.frames === 151 && poses.length === 151, `config ${JSON.stringify(config.camera)} at ${config.fps} fps, ${stats.frames} frames, ${poses.length} poses`);
      // Made from the sample scene: its simulation, the pixels rounded to 0.001 px.
      const sim = wasm.simulate(files['room-150.json']);
      const simLines = dataLines(sim.tracks);
      const sampleLines = dataLines(files['room-150-tracks.txt']);
      assert(simLines.length === sampleLines.length, `${sampleLines.length} lines, the simulation ${simLines.length}`);
      let worst = 0;
      sampleLines.forEach((l, i) => {
        const [a, b] = [l.split(' '), simLines[i].split(' ')];
        assert(a.slice(0, 3).join(' ') === b.slice(0, 3).join(' '), `line ${i + 1}: ${l} against ${simLines[i]}`);
        worst = Math.max(worst, Math.abs(Number(a[3]) - Number(b[3])));
      });
      assert(worst <= 0.0005 + 1e-9 && files['room-150-truth.tum'] === sim.truthTum, `the tracks differ by up to ${worst} px; the truth is ${files['room-150-truth.tum'] === sim.truthTum ? '' : 'not '}the simulation's`);
      await page.selectOption('#speed', 'max');
      const run = (await status(page)).run;
      await page.click('#use-sample');
      await page.waitForFunction((r) => { const d = document.getElementById('status').dataset; return d.run !== r && d.state === 'done'; }, run, { timeout: 30000 });
      await page.waitForTimeout(200);
      const rows = await summaryOf(page);
      const got = await page.evaluate(() => ({ url: location.search, truth: document.getElementById('p-initFromTruth').checked, view: document.getElementById('view-summary').textContent }));
      await page.close();
      assert(new URLSearchParams(got.url).get('source') === 'sample' && got.truth && got.view.includes('z up'), `the samples' run: ${JSON.stringify(got)}`);
      assert(parseFloat(rows['position error RMS (raw)']) < 0.2 && rows.health === 'trusted', `summary ${JSON.stringify(rows)}`);
      assert(problems.length === before, problems.slice(before).join('; '));
      return `${names}: ${stats.observations} observations in ${stats.frames} frames, within ${worst.toFixed(4)} px of the scene's simulation; ${poses.length} truth poses equal to it; run from "Run the samples": ${rows.health}, reprojection RMS ${rows['reprojection RMS']}, position error RMS ${rows['position error RMS (raw)']}, mean NEES ${rows['mean NEES (3 if consistent)']}`;
    });

    await check('Experiments: the golden sweep, uploaded and run in the page, gives the native CSV (but for time_ms)', async () => {
      lab = await openPage(browser, `${base}/`);
      await lab.click('#tab-experiments');
      assert(await lab.isVisible('#experiments') && !(await lab.isVisible('#camera-view')), 'the Experiments tab does not replace the live views');
      await lab.check('#exp-mode-upload');
      await lab.setInputFiles('#exp-upload', GOLDEN_EXPERIMENT);
      const ready = await experimentReady(lab);
      assert(ready.state === 'ready' && ready.runs === '6', `after the upload: ${JSON.stringify(ready)}`);
      const t0 = Date.now();
      await lab.click('#exp-run');
      await lab.waitForFunction(() => document.getElementById('exp-progress').dataset.state !== 'running', null, { timeout: 30000 });
      const seconds = (Date.now() - t0) / 1000;
      const st = await experimentState(lab);
      assert(st.state === 'done' && st.done === 6 && st.failed === 0, `state ${st.state}, ${st.done} done, ${st.failed} failed: ${st.label}`);
      const csv = await download(lab, 'exp-dl-csv');
      const text = csv.bytes.toString();
      const diff = csvDifference(text, await readFile(GOLDEN_SUMMARY, 'utf8'));
      assert(diff === null, `page CSV against tests/golden/sweep-summary.csv: ${diff}`);
      assert(csv.name === 'small-summary.csv' && text.endsWith('\n') && text.split('\n').length === 8, `download ${csv.name}, ${text.split('\n').length - 1} lines`);
      const native = await nativeSweep(GOLDEN_EXPERIMENT, path.join(ROOT, 'out', 'sweep-native'));
      if (native !== null) {
        const nd = csvDifference(text, native);
        assert(nd === null, `page CSV against a fresh native sweep: ${nd}`);
      }
      return `6 runs in ${seconds.toFixed(1)} s on ${st.workers} workers; the CSV equals tests/golden/sweep-summary.csv line by line without time_ms`
        + (native === null ? '; no target/release/monoslam, so no fresh native sweep to compare with' : ', and equals a fresh `monoslam sweep` (target/release/monoslam, into out/sweep-native)');
    });

    await check('Experiments: the per-frame position NEES of the golden sweep draws the χ² band of a 3-run mean, says the share of frames inside it as experimentAneesInBand gives it on the same runs, and the table counts the untrusted runs', async () => {
      assert(lab, 'no page');
      const golden = await readFile(GOLDEN_EXPERIMENT, 'utf8');
      const g = new wasm.Experiment(golden);
      const runs = Array.from({ length: g.runCount }, (_, i) => g.run(i));
      const trustedAt = csvFields(g.header()).indexOf('trusted');
      g.free();
      const shown = [];
      for (const point of [1, 0]) {
        await lab.selectOption('#exp-frame-column', 'nees');
        await lab.selectOption('#exp-frame-point', String(point));
        await lab.waitForFunction(() => document.getElementById('exp-frames').dataset.aneesRuns !== undefined, null, { timeout: 5000 });
        const got = await lab.evaluate(() => {
          const legend = [...document.querySelectorAll('#exp-frames-area .u-legend .u-series')].map((e) => ({ text: e.textContent.trim(), shown: e.style.display !== 'none' }));
          return { ...document.getElementById('exp-frames').dataset, caption: document.getElementById('exp-frames-anees').textContent, legend };
        });
        const want = wasm.experimentAneesInBand(runs.filter((r) => r.point === point).map((r) => r.framesCsv));
        assert(want && want.runs === 3 && want.frames > 0, `the wasm on point ${point}: ${JSON.stringify(want)}`);
        for (const k of ['runs', 'low', 'high', 'frames', 'inside', 'share']) {
          const key = `anees${k[0].toUpperCase()}${k.slice(1)}`;
          assert(Number(got[key]) === want[k], `point ${point}: ${k} ${got[key]} in the page, ${want[k]} from experimentAneesInBand on the same runs`);
        }
        // S = 3: [χ²₀.₀₂₅(9), χ²₀.₉₇₅(9)] / 3 = [2.700389, 19.022768] / 3.
        assert(Math.abs(want.low - 2.700389 / 3) < 1e-5 && Math.abs(want.high - 19.022768 / 3) < 1e-5, `the band ${want.low} … ${want.high}`);
        const pct = `${(100 * want.share).toFixed(0)} %`;
        assert(got.caption.includes(`on ${pct} of the frames (${want.inside} of ${want.frames})`) && got.caption.includes('3 runs') && got.caption.includes('[0.9, 6.34]'), `the caption: ${got.caption}`);
        const band = got.legend.filter((e) => e.text.includes('95 % band'));
        assert(band.length === 2 && band[0].shown && band[0].text.includes('95 % band of a 3-run mean') && !band[1].shown, `the legend: ${JSON.stringify(got.legend)}`);
        shown.push(`point ${point}: ${pct} of ${want.frames} frames (${want.inside}) inside [${want.low.toFixed(3)}, ${want.high.toFixed(3)}]`);
      }
      await lab.locator('#exp-frames').screenshot({ path: path.join(SHOTS, 'experiments-nees-band.png') });
      // Another column: no band, no line, no attributes.
      await lab.selectOption('#exp-frame-column', 'position_error');
      const other = await lab.evaluate(() => ({ runs: document.getElementById('exp-frames').dataset.aneesRuns, caption: document.getElementById('exp-frames-anees').textContent, legend: document.querySelector('#exp-frames-area .u-legend')?.textContent ?? '' }));
      assert(other.runs === undefined && other.caption === '' && !other.legend.includes('95 % band'), `the position error: ${JSON.stringify(other)}`);
      // The table: an untrusted column with the CSV's count of trusted = false.
      const table = await lab.evaluate(() => [...document.querySelectorAll('#exp-table table.exp-points tr')].map((tr) => [...tr.children].map((c) => c.textContent)));
      const col = table[0].indexOf('untrusted');
      assert(col === table[0].length - 1 && table[0][col - 1] === 'diverged', `the table's header: ${table[0].join(' | ')}`);
      for (const point of [0, 1]) {
        const want = runs.filter((r) => r.point === point && csvFields(r.row)[trustedAt] === 'false').length;
        assert(table[1 + point][col] === String(want), `point ${point}: ${table[1 + point][col]} untrusted in the table, ${want} in the rows`);
      }
      return `${shown.join('; ')}; the table's untrusted: ${table.slice(1).map((r) => r[col]).join(', ')}`;
    });

    let builtUrl;
    await check('Experiments: a sweep built in the panel runs in one worker per core, its plot fills as runs finish, clicks are answered within 200 ms, its CSV has 4 × 3 rows', async () => {
      assert(lab, 'no page');
      const cores = await lab.evaluate(() => navigator.hardwareConcurrency);
      await lab.check('#exp-mode-build');
      await lab.selectOption('#exp-scene', 'room');
      await lab.selectOption('#exp-param', 'noise.pixel_std');
      await setNumber(lab, 'exp-from', 0.5);
      await setNumber(lab, 'exp-to', 2);
      await setNumber(lab, 'exp-values', 4);
      await lab.selectOption('#exp-spacing', 'linear');
      await setNumber(lab, 'exp-seeds', 3);
      const ready = await experimentReady(lab);
      assert(ready.state === 'ready' && ready.runs === '12', `built: ${JSON.stringify(ready)}`);
      const json = await lab.textContent('#exp-json');
      const spec = JSON.parse(json);
      assert(JSON.stringify(spec.grid) === '{"noise.pixel_std":[0.5,1,1.5,2]}' && spec.seeds === 3 && spec.scene === 'room', `the JSON shown: ${json}`);
      builtUrl = lab.url();
      const q = new URL(builtUrl).searchParams;
      assert(q.get('tab') === 'experiments' && q.get('exp') === 'build' && q.get('exp.param') === 'noise.pixel_std' && q.get('exp.values') === '4' && q.get('exp.seeds') === '3', `URL ${builtUrl}`);
      const workersBefore = lab.workers().length;
      await recordClickLatencies(lab);
      await sampleExperiment(lab);
      const t0 = Date.now();
      await lab.click('#exp-run');
      await lab.waitForFunction(() => Number(document.getElementById('exp-figure').dataset.runs) >= 1, null, { timeout: 20000 });
      const workersDuring = lab.workers().length;
      const clicks = await toggleLatencies(lab, 4);
      let shot = false;
      for (;;) {
        const st = await experimentState(lab);
        if (st.state !== 'running') break;
        if (!shot && st.runs >= 6) {
          await lab.screenshot({ path: path.join(SHOTS, 'experiments-filling.png') });
          shot = true;
        }
        await lab.waitForTimeout(40);
        assert(Date.now() - t0 < 60000, 'the sweep took more than a minute');
      }
      const seconds = (Date.now() - t0) / 1000;
      const samples = await lab.evaluate(() => {
        clearInterval(window.__expSampler);
        return window.__expSamples;
      });
      await lab.waitForTimeout(200); // the last redraw
      await lab.screenshot({ path: path.join(SHOTS, 'experiments.png') });
      const st = await experimentState(lab);
      const during = samples.filter((x) => x.state === 'running');
      const grew = during.filter((x, i) => i > 0 && x.runs > during[i - 1].runs).length;
      const seen = [...new Set(during.map((x) => x.runs))];
      const most = Math.max(...during.map((x) => x.workers));
      assert(st.state === 'done' && st.done === 12 && st.failed === 0, `state ${st.state}, ${st.done} of 12 (${st.label})`);
      assert(most === cores && st.slots === cores, `workers: ${most} running, ${st.slots} gave results, ${cores} cores`);
      assert(workersDuring >= workersBefore + cores, `${workersDuring} workers during the run, ${workersBefore} before, ${cores} cores`);
      assert(grew >= 2, `the plotted runs grew ${grew} times during the run (seen ${seen.join(', ')})`);
      assert(st.kind === 'line' && st.points === 4 && st.runs === 12, `the plot at the end: ${st.kind}, ${st.points} means, ${st.runs} runs`);
      assert(clicks.inside < CLICK_LIMIT_MS, `worst click: ${clicks.inside.toFixed(0)} ms in the page, ${clicks.outside.toFixed(0)} ms from the test (${clicks.all.join(', ')})`);
      assert(await workersDownTo(lab, workersBefore), `${lab.workers().length} workers after the run, ${workersBefore} before`);
      const csv = (await download(lab, 'exp-dl-csv')).bytes.toString();
      const lines = csv.split('\n');
      assert(lines.at(-1) === '' && lines.length === 14, `${lines.length - 1} lines`);
      assert(lines[0] === 'noise.pixel_std,seed,ate_rmse,ate_rmse_sim3,sim3_scale,map_rmse_sim3,reprojection_rms,reprojection_rms_settled,mean_nees,mean_nis,mean_nees_orientation,mean_nees_pose,scale,scale_std,scale_in_2sigma,trajectory_length,frames,diverged,trusted,time_ms', `header ${lines[0]}`);
      const order = lines.slice(1, 13).map((l) => l.split(',').slice(0, 2).join('/')).join(' ');
      assert(order === '0.5/0 0.5/1 0.5/2 1/0 1/1 1/2 1.5/0 1.5/1 1.5/2 2/0 2/1 2/2', `rows in the order ${order}`);
      assert(lines.slice(1, 13).every((l) => l.split(',').length === 20 && l.split(',')[16] === '300'), 'a row without the header\'s 20 fields or 300 frames');
      // The same file natively, when the CLI is built.
      const file = path.join(ROOT, 'out', 'experiment-built.json');
      await writeFile(file, json);
      const native = await nativeSweep(file, path.join(ROOT, 'out', 'sweep-built-native'));
      if (native !== null) {
        const nd = csvDifference(csv, native);
        assert(nd === null, `the built sweep's CSV against monoslam sweep: ${nd}`);
      }
      return `12 runs in ${seconds.toFixed(1)} s on ${cores} workers (${cores} cores; ${workersDuring} page workers during the run); plotted runs seen while running: ${seen.join(' → ')}; `
        + `clicks (ms, in the page / from the test): ${clicks.all.join(' ; ')}; CSV: header + 12 rows in run order${native === null ? '' : ', equal to monoslam sweep\'s but for time_ms'}`;
    });

    await check('Experiments: a link reproduces the built sweep', async () => {
      assert(builtUrl, 'no URL');
      const other = await openPage(browser, builtUrl);
      await experimentReady(other);
      const got = await other.evaluate(() => ({
        tab: document.getElementById('page').dataset.tab,
        param: document.getElementById('exp-param').value,
        from: document.getElementById('exp-from').value,
        to: document.getElementById('exp-to').value,
        values: document.getElementById('exp-values').value,
        seeds: document.getElementById('exp-seeds').value,
        json: document.getElementById('exp-json').textContent,
        runs: document.getElementById('exp-summary').dataset.runs,
      }));
      const want = await lab.textContent('#exp-json');
      await other.close();
      assert(got.tab === 'experiments' && got.param === 'noise.pixel_std' && got.from === '0.5' && got.to === '2' && got.values === '4' && got.seeds === '3', `the link opens ${JSON.stringify(got)}`);
      assert(got.json === want && got.runs === '12', 'the link shows another experiment');
      return new URL(builtUrl).search;
    });

    await check('every control and canvas has an accessible name (Chromium\'s accessibility tree): the live run\'s, the panel\'s and the Experiments tab\'s with results', async () => {
      assert(lab, 'no page');
      const experimentsTab = await unnamedInAxTree(lab);
      const page = await openPage(browser, `${base}/`);
      await page.click('#uploads summary');
      const live = await unnamedInAxTree(page);
      const vector = await page.evaluate(() => [...document.querySelectorAll('.field.vector input')].map((i) => i.getAttribute('aria-label')));
      await page.close();
      for (const [where, r] of [['the live run', live], ['the Experiments tab', experimentsTab]]) {
        assert(r.unnamed.length === 0, `${where}: no name: ${r.unnamed.join(', ')}`);
      }
      assert(vector.length >= 13 && vector.every(Boolean) && vector.includes('initial rotation q⁰, w'), `the vector boxes: ${vector.join(', ')}`);
      const count = (r) => Object.entries(r.counts).map(([k, v]) => `${v} ${k}`).join(', ');
      return `live run: ${count(live)}, all named (${live.canvases} canvases as named images; vector boxes "${vector[0]}" … "${vector.at(-1)}"); Experiments tab: ${count(experimentsTab)}, all named`;
    });

    await check('Experiments: "saved as …" only after Save JSON, and not once the experiment changed; a file that is not an experiment is told so in JSON\'s words', async () => {
      assert(lab, 'no page');
      await lab.check('#exp-mode-build');
      await setNumber(lab, 'exp-seeds', 2);
      await experimentReady(lab);
      const cli = () => lab.evaluate(() => ({ text: document.getElementById('exp-cli').textContent, saved: document.getElementById('exp-cli').dataset.saved }));
      const before = await cli();
      const file = await download(lab, 'exp-dl-json');
      const after = await cli();
      await setNumber(lab, 'exp-seeds', 3);
      await experimentReady(lab);
      const changed = await cli();
      assert(before.saved === 'false' && !before.text.startsWith('saved'), `before Save JSON: ${JSON.stringify(before)}`);
      assert(after.saved === 'true' && after.text.startsWith(`saved as ${file.name}`), `after Save JSON (${file.name}): ${JSON.stringify(after)}`);
      assert(changed.saved === 'false' && !changed.text.startsWith('saved'), `after a change: ${JSON.stringify(changed)}`);
      await lab.check('#exp-mode-upload');
      const shown = [];
      for (const [name, text] of [['array.json', '[{"scene": "room"}]'], ['string.json', '"room"']]) {
        await lab.setInputFiles('#exp-upload', { name, mimeType: 'application/json', buffer: Buffer.from(text) });
        await lab.waitForFunction((n) => document.getElementById('exp-error').textContent.includes(n), name, { timeout: 10000 });
        const error = (await experimentReady(lab)).error;
        assert(error.includes('the file is not an experiment: expected a JSON object') && !/ExperimentSpec|struct|sequence/.test(error), `${name}: ${error}`);
        shown.push(error);
      }
      await lab.check('#exp-mode-build');
      await experimentReady(lab);
      return `before: "${before.text.slice(0, 40)}…"; after Save JSON: "${after.text.slice(0, 50)}…"; after a change: "${changed.text.slice(0, 30)}…"; ${shown.map((e) => `"${e}"`).join(' | ')}`;
    });

    await check('Experiments: Cancel stops a second run (noise-levels.json, 200 runs) and its workers; the partial CSV and Resume are offered; the live run plays on', async () => {
      assert(lab, 'no page');
      const workersBefore = lab.workers().length;
      await lab.check('#exp-mode-file');
      await lab.selectOption('#exp-file', 'noise-levels.json');
      const ready = await experimentReady(lab);
      assert(ready.state === 'ready' && ready.runs === '200', `noise-levels.json: ${JSON.stringify(ready)}`);
      await lab.click('#exp-run');
      await lab.waitForFunction(() => Number(document.getElementById('exp-progress').dataset.done) >= 3, null, { timeout: 30000 });
      assert(lab.workers().length >= workersBefore + 2, `${lab.workers().length} workers while running`);
      const running = await experimentState(lab);
      assert(/about .* left/.test(running.label) && running.label.includes('elapsed'), `progress: ${running.label}`);
      const tc = Date.now();
      await lab.click('#exp-cancel');
      await lab.waitForFunction(() => document.getElementById('exp-progress').dataset.state === 'cancelled', null, { timeout: 5000 });
      const cancelMs = Date.now() - tc;
      const a = await experimentState(lab);
      const down = await workersDownTo(lab, workersBefore);
      await lab.waitForTimeout(800);
      const b = await experimentState(lab);
      assert(down, `${lab.workers().length} workers after Cancel, ${workersBefore} before the run`);
      assert(a.done === b.done && a.done < 200, `runs went on after Cancel: ${a.done} then ${b.done}`);
      assert(await lab.isDisabled('#exp-dl-csv') && !(await lab.isDisabled('#exp-dl-partial')), 'after Cancel the full CSV is offered, or the partial one is not');
      const resume = await lab.textContent('#exp-run');
      assert(resume.includes(`Resume (${200 - a.done} runs left)`), `the Run button says ${resume}`);
      const partial = await download(lab, 'exp-dl-partial');
      const rows = partial.bytes.toString().split('\n').filter((l) => l !== '');
      assert(partial.name.includes('partial') && rows.length === a.done + 1 && rows[0].startsWith('"noise.pixel_std,filter.pixel_std",seed,'), `partial CSV ${partial.name}: ${rows.length} lines for ${a.done} runs`);
      // Back to the live run: it plays on from where it was.
      await lab.click('#tab-live');
      const f0 = Number((await status(lab)).frames);
      await lab.waitForTimeout(600);
      const s = await status(lab);
      assert(s.state === 'playing' && Number(s.frames) > f0, `the live run after the Experiments tab: ${s.state}, frames ${f0} → ${s.frames}`);
      await lab.click('#tab-experiments');
      return `cancelled at ${a.done} of 200 runs, answered in ${cancelMs} ms; workers back to ${workersBefore}; "${a.label}"; partial CSV of ${a.done} rows; the live run went on (${f0} → ${s.frames} frames)`;
    });

    await check('Experiments: the shipped s3-real.json and robustness.json fetch the files they refer to and run; uploaded, robustness.json names the files still needed', async () => {
      assert(lab, 'no page');
      await lab.check('#exp-mode-file');
      await lab.selectOption('#exp-file', 's3-real.json');
      const s3 = await experimentReady(lab);
      assert(s3.state === 'ready' && s3.runs === '1', `s3-real.json: ${JSON.stringify(s3)}`);
      await lab.click('#exp-run');
      await lab.waitForFunction(() => document.getElementById('exp-progress').dataset.state !== 'running', null, { timeout: 60000 });
      const s3run = await experimentState(lab);
      assert(s3run.state === 'done' && s3run.done === 1 && s3run.failed === 0, `s3-real.json run: ${JSON.stringify(s3run)}`);
      const s3csv = (await download(lab, 'exp-dl-csv')).bytes.toString().trim().split('\n');
      const s3row = Object.fromEntries(csvFields(s3csv[0]).map((k, i) => [k, csvFields(s3csv[1])[i]]));
      const rms = Number(s3row.reprojection_rms);
      assert(s3csv.length === 2 && rms > 0.3 && rms < 1.5, `s3-real.json CSV: ${s3csv.join(' | ')}`);
      await lab.selectOption('#exp-file', 'robustness.json');
      const rob = await experimentReady(lab);
      assert(rob.state === 'ready' && rob.runs === '12', `robustness.json: ${JSON.stringify(rob)}`);
      await lab.check('#exp-mode-upload');
      await lab.setInputFiles('#exp-upload', path.join(ROOT, 'examples', 'experiments', 'robustness.json'));
      await lab.waitForFunction(() => document.getElementById('exp-error').textContent.includes('not given yet'), null, { timeout: 10000 });
      const needs = await experimentReady(lab);
      assert(needs.state === 'error' && ['MH01.json', 'V101.json', 'V102.json', '3 files'].every((n) => needs.error.includes(n)) && await lab.isDisabled('#exp-run'), `robustness.json uploaded alone: ${JSON.stringify(needs)}`);
      await lab.screenshot({ path: path.join(SHOTS, 'experiments-needs-files.png') });
      await lab.setInputFiles('#exp-upload-files', ['MH01', 'V101', 'V102'].map((m) => path.join(ROOT, 'examples', 'scenes', 'motions', `${m}.json`)));
      await lab.waitForFunction(() => document.getElementById('exp-summary').dataset.runs === '12', null, { timeout: 15000 });
      const given = await experimentReady(lab);
      assert(given.state === 'ready' && given.error === null, `robustness.json with its files: ${JSON.stringify(given)}`);
      const shown = [needs.error];
      await lab.check('#exp-mode-build');
      await lab.selectOption('#exp-param', 'camera.fx,camera.fy');
      await lab.selectOption('#exp-spacing', 'linear');
      await setNumber(lab, 'exp-from', -100);
      const fx = await experimentReady(lab);
      assert(fx.state === 'error' && fx.error.includes('camera.fx') && fx.error.includes('positive'), `a negative focal length: ${JSON.stringify(fx)}`);
      shown.push(fx.error);
      await lab.selectOption('#exp-spacing', 'log');
      const logError = await lab.textContent('#exp-error');
      assert(logError.includes('log spacing'), `log spacing from −100: ${logError}`);
      shown.push(logError);
      await lab.check('#exp-mode-upload');
      const hostile = '<img src=x onerror="window.__injected=1">.json';
      await lab.setInputFiles('#exp-upload', { name: hostile, mimeType: 'application/json', buffer: Buffer.from('{"scene": "room", "grid": {"noise.pixel_std": [1, ') });
      await lab.waitForFunction(() => document.getElementById('exp-error').textContent.includes('onerror'), null, { timeout: 10000 });
      const bad = await experimentReady(lab);
      assert(bad.state === 'error' && bad.error.includes(hostile), `a broken upload: ${JSON.stringify(bad)}`);
      shown.push(bad.error);
      await lab.setInputFiles('#exp-upload', { name: 'typo.json', mimeType: 'application/json', buffer: Buffer.from('{"scene": "room", "grid": {"noise.pixel_std": [1]}, "seed": 3}') });
      await lab.waitForFunction(() => document.getElementById('exp-error').textContent.includes('typo.json'), null, { timeout: 10000 });
      const typo = await experimentReady(lab);
      assert(typo.state === 'error' && typo.error.includes('seed'), `an unknown key: ${JSON.stringify(typo)}`);
      shown.push(typo.error);
      const injected = await lab.evaluate(() => ({ flag: window.__injected, images: document.querySelectorAll('img').length, children: document.getElementById('exp-error').children.length }));
      assert(injected.flag === undefined && injected.images === 0 && injected.children === 0, `markup got into the page: ${JSON.stringify(injected)}`);
      await lab.close();
      return `s3-real.json fetched its tracks and ran (reprojection RMS ${rms.toFixed(3)} px); robustness.json ready with 12 runs, fetched and uploaded; errors: `
        + shown.map((m) => (m.length > 90 ? `${m.slice(0, 90)}…` : m)).join(' | ');
    });


    await check('the learner\'s page at 390, 768 and 1366 px: the first visit\'s overlay and the help fit, a preset plays from one click, the 3-D view draws, the timeline goes back, the live Sim(3) metrics show, the PNG and the WebM save, every target is in reach and every control named', async () => {
      const details = [];
      for (const screen of SCREENS) {
        const at = `at ${screen.width} px`;
        const before = problems.length;
        const page = await openPage(browser, `${base}/`, { viewport: screen, firstVisit: true });
        // The box of an element, and whether it lies inside the screen's width.
        const boxOf = (sel) => page.evaluate((sel) => {
          const r = document.querySelector(sel).getBoundingClientRect();
          return { left: r.left, right: r.right, top: r.top, bottom: r.bottom, width: r.width, height: r.height, scroll: document.documentElement.scrollWidth };
        }, sel);
        const inside = (b) => b.left >= 0 && b.right <= screen.width + 0.5 && b.width > 0 && b.scroll <= screen.width;
        // 2. The overlay on a first visit, inside the screen, its buttons big enough to touch.
        const guide = await page.evaluate(() => document.getElementById('guide').open);
        const guideBox = await boxOf('#guide');
        const closeBox = await boxOf('#guide-close');
        assert(guide && inside(guideBox) && guideBox.top >= 0 && guideBox.bottom <= screen.height, `${at}: the overlay (open ${guide}) ${JSON.stringify(guideBox)}`);
        assert(screen.width >= 900 || closeBox.height >= TOUCH_PX, `${at}: "Got it" is ${closeBox.height} px high`);
        if (screen.width === 390) await page.screenshot({ path: path.join(SHOTS, 'guide-390.png') });
        await page.click('#guide-close');
        // The help, inside the screen; Escape closes it.
        await page.click('#help-button');
        const helpBox = await boxOf('#help');
        assert(inside(helpBox) && helpBox.top >= 0 && helpBox.bottom <= screen.height, `${at}: the help ${JSON.stringify(helpBox)}`);
        await page.screenshot({ path: path.join(SHOTS, `help-open-${screen.width}.png`) });
        await page.keyboard.press('Escape');
        // 3. A preset from one click: the URL is its query, it plays.
        const preset = PRESETS.find((p) => p.id === 'outliers-ransac');
        const chip = await boxOf(`#preset-list a[data-preset="${preset.id}"]`);
        assert(inside(chip) && (screen.width >= 900 || chip.height >= TOUCH_PX), `${at}: the ${preset.id} chip ${JSON.stringify(chip)}`);
        const run = (await status(page)).run;
        await page.click(`#preset-list a[data-preset="${preset.id}"]`);
        await page.waitForFunction((r) => { const d = document.getElementById('status').dataset; return d.run !== r && Number(d.frames) >= 30; }, run, { timeout: 30000 });
        const pairs = (q) => [...new URLSearchParams(q)].map(([k, v]) => `${k}=${v}`).sort().join('&');
        const url = await page.evaluate(() => location.search);
        assert(pairs(url) === pairs(preset.query), `${at}: after the ${preset.id} chip the URL is ${url}`);
        // Back to the room, played to the end at full speed.
        await page.goto(`${base}/`);
        await page.waitForFunction(() => ['playing', 'paused', 'done'].includes(document.getElementById('status').dataset.state));
        await page.selectOption('#speed', 'max');
        await page.waitForFunction(() => document.getElementById('status').dataset.state === 'done', null, { timeout: 30000 });
        // 5. The 3-D view drawn (WebGL) once in sight; the timeline back to frame 100.
        await page.locator('#view-3d').scrollIntoViewIfNeeded();
        await page.waitForTimeout(250);
        const { sample: _, ...view3d } = await canvasPixels(page, 'view-3d');
        assert(view3d.webgl === 'yes' && view3d.ink > 0.01 && view3d.points > 10 && inside(view3d), `${at}: the 3-D view ${JSON.stringify(view3d)}`);
        if (screen.width !== 1366) await page.screenshot({ path: path.join(SHOTS, `view3d-${screen.width}.png`) });
        const slider = await boxOf('#timeline');
        assert(inside(slider) && (screen.width >= 900 || slider.height >= TOUCH_PX), `${at}: the timeline ${JSON.stringify(slider)}`);
        await page.evaluate(() => {
          const t = document.getElementById('timeline');
          t.value = '100';
          t.dispatchEvent(new Event('input'));
        });
        await page.waitForFunction(() => /^frame 100 /.test(document.getElementById('camera-view').dataset.caption ?? '') && /up to frame 100 /.test(document.querySelector('#summary dd.summary-frames')?.textContent ?? ''), null, { timeout: 5000 });
        await page.click('#timeline-live');
        await page.waitForFunction(() => !/timeline/.test(document.querySelector('#summary dd.summary-frames')?.textContent ?? 'timeline'), null, { timeout: 5000 });
        // 6. The live metrics: the aligned error and the scale beside the raw one, the NEES note.
        const rows = await summaryOf(page);
        const aligned = rows['… after the best Sim(3) alignment (the shape)'] ?? '';
        const scale = Number(rows['… the alignment\'s scale (truth m per estimate unit)']);
        assert(/^\d+\.\d{4} m · \d+\.\d\d % of the/.test(aligned) && scale > 0.5 && scale < 2 && rows['position error RMS (raw)'] && Object.keys(rows).includes(''), `${at}: the summary ${JSON.stringify(rows)}`);
        const metrics = await boxOf('#summary');
        assert(inside(metrics), `${at}: the summary box ${JSON.stringify(metrics)}`);
        // 7. The PNG (views, 3-D, plots) and a short WebM.
        const png = await download(page, 'dl-png');
        const size = png.bytes.readUInt32BE(16) + '×' + png.bytes.readUInt32BE(20);
        assert(png.bytes.subarray(1, 4).toString() === 'PNG' && png.bytes.readUInt32BE(20) > 400, `${at}: the PNG ${png.name} ${size}`);
        await page.click('#rec-start');
        await page.waitForTimeout(600);
        const webm = await download(page, 'rec-stop');
        assert(webm.bytes.subarray(0, 4).equals(Buffer.from([0x1a, 0x45, 0xdf, 0xa3])) && webm.bytes.length > 500, `${at}: the WebM ${webm.name} ${webm.bytes.length} bytes`);
        // 8. Every control and canvas named; every target in reach (below 900 px: 44 px).
        const ax = await unnamedInAxTree(page);
        assert(ax.unnamed.length === 0, `${at}: unnamed: ${ax.unnamed.join(', ')}`);
        const got = await layoutOf(page);
        assert(got.overlaps.length === 0 && got.scroll <= screen.width, `${at}: overlapping ${got.overlaps.join(', ')}, ${got.scroll} px wide`);
        if (screen.width < 900) assert(got.small.length === 0, `${at}: touch targets under ${TOUCH_PX} px: ${got.small.slice(0, 6).join(', ')}`);
        assert(problems.length === before, `${at}: ${problems.slice(before).join('; ')}`);
        await page.close();
        details.push(`${screen.width} px: overlay ${Math.round(guideBox.width)} px wide, help ${Math.round(helpBox.width)} px, ${preset.id} chip ${Math.round(chip.height)} px high played, 3-D ${Math.round(view3d.width)} px wide ${(100 * view3d.ink).toFixed(0)} % inked, timeline to 100 and back, aligned ${aligned.split(' ·')[0]} scale ${scale}, PNG ${size}, WebM ${webm.bytes.length} B, ${Object.values(ax.counts).reduce((a, b) => a + b, 0)} named controls`);
      }
      return details.join(' | ');
    });

    await check('no console error and no failed request in the whole session', async () => {
      assert(problems.length === 0, problems.join('; '));
    });
  } finally {
    await browser?.close();
    server.kill();
    server = null;
  }
}

// A guard against a hung browser or server, not a speed goal (the checks that are about speed
// measure it themselves): the whole suite takes about two minutes on a 2-core machine.
const WATCHDOG_S = 600;
const watchdog = setTimeout(() => {
  console.log(`FAIL the test run: took longer than ${WATCHDOG_S} s (hung?)`);
  server?.kill();
  console.log(`${results.filter(Boolean).length} passed, ${results.filter((r) => !r).length + 1} failed`);
  process.exit(1);
}, WATCHDOG_S * 1000);

main()
  .catch((e) => {
    results.push(false);
    console.log(`FAIL the test run: ${e.message}`);
  })
  .finally(() => {
    clearTimeout(watchdog);
    const passed = results.filter(Boolean).length;
    const failed = results.length - passed;
    console.log(`${passed} passed, ${failed} failed`);
    process.exitCode = failed > 0 ? 1 : 0;
  });
