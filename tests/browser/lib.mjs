// What the suites in tests/browser/ share: the paths and limits, the page helpers (a page opened
// with its problems recorded, its status, summary, downloads, uploads, progress and click
// latencies), the page's engine and the native CLI in Node to compare with, and the room as the
// page runs it by default (simulated once per suite in Node; no case changes it).

import { spawnSync } from 'node:child_process';
import { mkdir, readFile } from 'node:fs/promises';
import { existsSync, rmSync } from 'node:fs';
import path from 'node:path';
import { wasm } from '../../www/worker/wasm-loader.js';
import { Run } from '../../www/worker/engine.js';
import { runInput } from '../../www/model/inputs.js';
import { defaultsFor } from '../../www/model/params.js';
import { ROOT } from './harness.mjs';

export { ROOT };
export { assert } from '../checks.mjs';
export const S3 = process.env.MONOSLAM_S3_DIR ?? path.join(ROOT, 'data', 's3');
export const SHOTS = path.join(ROOT, 'out', 'screenshots');
export const VIEWPORT = { width: 1600, height: 1000 };
export const PLAIN_CAMERA = { width: 640, height: 480, fx: 500, fy: 500, cx: 320, cy: 240 };
/** The s3 frames that come with the repository (the Camera source's sample, its tests). */
export const S3_FRAMES_DIR = path.join(ROOT, 'data', 's3', 'frames');
/** A click must be answered within this long (ms), while the Worker reads or filters: from the
 * input event (its timeStamp: when the browser received it, so a blocked main thread counts) to
 * the next frame after its handler, measured in the page. The time seen from the test
 * (page.click's protocol round trips and checks) is reported but not held to a limit: it measures
 * the test's machine and its load, not the page. */
export const CLICK_LIMIT_MS = 200;
export const MB = 1 << 20;
/** The experiment and CSV pinned by the native tests (tests/golden_run.rs), and the native CLI
 * (compared with too when it has been built: `cargo build --release`). */
export const GOLDEN_EXPERIMENT = path.join(ROOT, 'tests', 'golden', 'sweep-experiment.json');
export const GOLDEN_SUMMARY = path.join(ROOT, 'tests', 'golden', 'sweep-summary.csv');
export const NATIVE = path.join(ROOT, 'target', 'release', 'monoslam');

/** Console errors and failed requests, from every page of the suite (its last case checks that
 * there are none). */
export const problems = [];
/** The pages openPage opened and no case has closed yet (closePages closes them after each). */
const opened = new Set();

// ---- page helpers -------------------------------------------------------------------------------

/** A new page (its own browser context: fresh storage) at `url`, once its run is under way.
 * The first visit's overlay is marked as seen, as for a returning visitor, unless `firstVisit`. */
export async function openPage(browser, url, { firstVisit = false, viewport = VIEWPORT } = {}) {
  const page = await browser.newPage({ viewport, acceptDownloads: true });
  opened.add(page);
  const problem = (text) => page.leftOpen || problems.push(text);
  if (!firstVisit) await page.addInitScript(() => localStorage.setItem('monoslam.guide-seen', '1'));
  page.on('console', (m) => m.type() === 'error' && problem(`console error: ${m.text()}`));
  page.on('pageerror', (e) => problem(`page error: ${e.message}`));
  // A download from a blob: URL is no network request; Chromium reports it as aborted.
  page.on('requestfailed', (r) => !r.url().startsWith('blob:') && problem(`failed request: ${r.url()} ${r.failure()?.errorText}`));
  page.on('response', (r) => r.status() >= 400 && problem(`HTTP ${r.status()}: ${r.url()}`));
  await page.goto(url);
  await page.waitForFunction(() => ['playing', 'paused', 'done'].includes(document.getElementById('status').dataset.state));
  return page;
}

/** Closes the pages a case left open (one that failed half-way, say), so that no case shares a
 * page with another or plays beside it. What such a page reports while it is closed is not
 * counted as a problem of the session. */
export async function closePages() {
  for (const page of opened) {
    opened.delete(page);
    if (page.isClosed()) continue;
    page.leftOpen = true;
    await page.close().catch(() => {});
  }
}

export const status = (page) => page.evaluate(() => ({ ...document.getElementById('status').dataset }));

/** Makes sure the upload panel is open (it opens so; a test may have closed it). */
export const openUploads = (page) => page.evaluate(() => {
  document.getElementById('uploads').open = true;
});

/** The summary box's rows, {label: value}. */
export const summaryOf = (page) => page.evaluate(() => Object.fromEntries([...document.querySelectorAll('#summary dt')].map((dt) => [dt.textContent, dt.nextElementSibling.textContent])));

/** Clicks a download button; resolves to {name, bytes}. */
export async function download(page, id) {
  const [dl] = await Promise.all([page.waitForEvent('download', { timeout: 15000 }), page.click(`#${id}`)]);
  const file = await dl.path();
  return { name: dl.suggestedFilename(), bytes: await readFile(file) };
}

export const dataLines = (text) => text.split('\n').filter((l) => l.trim() !== '' && !l.startsWith('#'));

/** Uploads `text` as a file called `name` into the input `id`; resolves to the message shown
 * next to it once it says ok or error. */
export async function uploadText(page, id, name, text) {
  await page.setInputFiles(`#${id}`, { name, mimeType: 'text/plain', buffer: Buffer.from(text) });
  const msg = page.locator(`#${id}-msg.ok, #${id}-msg.error`);
  await msg.waitFor({ timeout: 10000 });
  return { text: await msg.textContent(), ok: await msg.evaluate((el) => el.classList.contains('ok')) };
}

/** The page's progress box: {phase, done, total, memory, hidden, label}. */
export const progressOf = (page) => page.evaluate(() => {
  const p = document.getElementById('progress');
  return { ...p.dataset, done: Number(p.dataset.done), total: Number(p.dataset.total), memory: Number(p.dataset.memory), hidden: p.hidden, label: document.getElementById('progress-label').textContent };
});

/**
 * Records, in the page, the time from each click's input event to the next animation frame
 * after it was handled (what the user waits for), in window.__clickLatencies.
 */
export async function recordClickLatencies(page) {
  await page.evaluate(() => {
    window.__clickLatencies = [];
    document.addEventListener('click', (ev) => {
      const t = ev.timeStamp;
      requestAnimationFrame(() => window.__clickLatencies.push(performance.now() - t));
    }, true);
  });
}

/**
 * Clicks `selector` `n` times, `pause` ms apart (an even number leaves a toggle as it was): the
 * in-page latencies (recordClickLatencies) and, from here, the time for page.click plus the
 * change of the element `id`'s property `prop` (what the user sees toggle) to be seen.
 */
export async function toggleLatencies(page, n, { selector, id, prop, pause }) {
  await page.evaluate(() => window.__clickLatencies.splice(0));
  const outside = [];
  for (let i = 0; i < n; i++) {
    const before = await page.evaluate(([i, p]) => document.getElementById(i)[p], [id, prop]);
    const t0 = performance.now();
    await page.click(selector);
    await page.waitForFunction(([i, p, b]) => document.getElementById(i)[p] !== b, [id, prop, before]);
    outside.push(performance.now() - t0);
    await page.waitForTimeout(pause);
  }
  const inside = await page.evaluate(() => window.__clickLatencies.splice(0));
  return { inside: Math.max(...inside), outside: Math.max(...outside), count: inside.length, all: [inside, outside].map((v) => v.map(Math.round).join('/')) };
}

/** toggleLatencies of the Play/Pause button: its text changes. */
export const clickLatencies = (page, n) => toggleLatencies(page, n, { selector: '#play', id: 'play', prop: 'textContent', pause: 120 });

/** Whether the page's Workers come down to `n` within 3 s (Playwright hears of a terminated one
 * a little later). */
export async function workersDownTo(page, n) {
  for (let i = 0; i < 30 && page.workers().length > n; i++) await page.waitForTimeout(100);
  return page.workers().length === n;
}

/** Main-thread JS heap of the page (CDP Performance.getMetrics), bytes. */
export async function mainHeap(page) {
  const cdp = await page.context().newCDPSession(page);
  await cdp.send('Performance.enable');
  const { metrics } = await cdp.send('Performance.getMetrics');
  await cdp.detach();
  return metrics.find((m) => m.name === 'JSHeapUsedSize').value;
}

// ---- in Node: the page's engine, the native CLI, the room ---------------------------------------

/** The page's engine (engine.js over a wasm TrackSet, as its Worker runs it) in Node, for
 * `frames` frames (all by default): its trajectory and map files. */
export function engineFiles(set, input, frames = Infinity) {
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
export function numbersDifference(a, b, rel = 1e-9) {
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
export async function nativeRun(args, dir) {
  if (!existsSync(NATIVE)) return null;
  rmSync(dir, { recursive: true, force: true });
  await mkdir(dir, { recursive: true });
  const [tum, map] = [path.join(dir, 'estimate.tum'), path.join(dir, 'map.txt')];
  const r = spawnSync(NATIVE, ['run', '--kernel', 'scalar', ...args, '--trajectory', tum, '--map-all', map], { encoding: 'utf8', timeout: 60000 });
  if (r.status !== 0) throw new Error(`monoslam run failed (${r.status}): ${(r.stderr || r.stdout).trim().split('\n').at(-1)}`);
  return { tum: await readFile(tum, 'utf8'), map: await readFile(map, 'utf8') };
}

let roomCache = null;

/** The default scene as the page's Worker runs it, in Node (after the suite's init): the scene's
 * text and source, its run input, its simulation, its TrackSet and the run input with the truth.
 * Made once per suite; the cases read it and never free or change it. */
export function room() {
  if (roomCache) return roomCache;
  const roomText = wasm.exampleScene('room');
  const roomSource = { kind: 'example', key: 'room', name: 'room.json', text: roomText, file: JSON.parse(roomText) };
  const roomInput = runInput(roomSource, defaultsFor(roomSource.file, { isScene: true, hasTruth: true }));
  const roomSim = wasm.simulate(roomInput.sceneJson);
  const roomSet = wasm.TrackSet.fromText(roomSim.tracks, 'room.txt');
  const roomRunInput = { ...roomInput, truthTum: roomSim.truthTum, truthPoints: roomSim.truthPoints };
  roomCache = { roomText, roomSource, roomInput, roomSim, roomSet, roomRunInput };
  return roomCache;
}
