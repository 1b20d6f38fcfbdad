// The page in headless Chromium: it loads cleanly, plays the room at 30 fps or more, keeps its
// parameters in the URL, runs on uploaded files (the s3 tracks), reports malformed uploads with
// their line, and its downloads are valid files. Screenshots go to out/screenshots/.
//
// Run from the repository root after scripts/build-pkg:  node tests/browser/page.test.mjs
// The last line is "N passed, M failed"; the exit status is 1 if any case failed.

import { chromium } from 'playwright-core';
import { spawn } from 'node:child_process';
import { createServer } from 'node:net';
import { mkdir, readFile, writeFile } from 'node:fs/promises';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import init, * as wasm from '../../pkg/monoslam.js';
import { Run } from '../../www/engine.js';
import { runInput } from '../../www/inputs.js';
import { defaultsFor } from '../../www/params.js';
import { ellipseFromCovariance, projectCovariance, nees3 } from '../../www/geometry.js';

const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');
const S3 = process.env.MONOSLAM_S3_DIR ?? path.join(ROOT, '..', 'shared', 'data', 's3');
const SHOTS = path.join(ROOT, 'out', 'screenshots');
const CHROMIUM_ARGS = [
  '--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync',
];
const VIEWPORT = { width: 1600, height: 1000 };

const results = [];
let server = null; // the static server's process, killed at the end whatever happens
const problems = []; // console errors and failed requests, from every page

/** Runs one case: `ok name (detail)` or `FAIL name: why`. */
async function check(name, fn) {
  try {
    const detail = await fn();
    results.push(true);
    console.log(`ok ${name}${detail ? ` (${detail})` : ''}`);
  } catch (e) {
    results.push(false);
    console.log(`FAIL ${name}: ${e.message.split('\n')[0]}`);
  }
}

function assert(condition, message) {
  if (!condition) throw new Error(message);
}

// ---- the static server ------------------------------------------------------------------------

function freePort() {
  return new Promise((resolve, reject) => {
    const s = createServer();
    s.once('error', reject);
    s.listen(0, '127.0.0.1', () => {
      const { port } = s.address();
      s.close(() => resolve(port));
    });
  });
}

async function startServer() {
  const port = await freePort();
  const child = spawn('python3', ['-m', 'http.server', String(port), '--bind', '127.0.0.1'], { cwd: ROOT, stdio: 'ignore' });
  const base = `http://127.0.0.1:${port}`;
  for (let i = 0; i < 100; i++) {
    try {
      if ((await fetch(`${base}/index.html`)).ok) return { child, base };
    } catch {
      // not listening yet
    }
    await new Promise((r) => setTimeout(r, 100));
  }
  child.kill();
  throw new Error('the static server did not start');
}

// ---- page helpers -------------------------------------------------------------------------------

async function openPage(browser, url) {
  const page = await browser.newPage({ viewport: VIEWPORT, acceptDownloads: true });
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

/** Clicks a download button; resolves to {name, bytes}. */
async function download(page, id) {
  const [dl] = await Promise.all([page.waitForEvent('download', { timeout: 15000 }), page.click(`#${id}`)]);
  const file = await dl.path();
  return { name: dl.suggestedFilename(), bytes: await readFile(file) };
}

const dataLines = (text) => text.split('\n').filter((l) => l.trim() !== '' && !l.startsWith('#'));

// ---- the cases ----------------------------------------------------------------------------------

async function main() {
  await init({ module_or_path: await readFile(path.join(ROOT, 'pkg', 'monoslam_bg.wasm')) });
  await mkdir(SHOTS, { recursive: true });
  // The DOM-free parts first, in Node: they are the page's maths.
  await check('geometry: 2-σ ellipse, covariance projection, NEES', () => {
    const close = (a, b) => Math.abs(a - b) < 1e-12;
    const e = ellipseFromCovariance(4, 0, 1, 2);
    assert(close(e.rx, 4) && close(e.ry, 2) && close(e.angle, 0), `diag(4, 1): ${JSON.stringify(e)}`);
    // [[2, 1], [1, 2]] has eigenvalues 3 and 1, the major axis at 45°.
    const r = ellipseFromCovariance(2, 1, 2, 1);
    assert(close(r.rx, Math.sqrt(3)) && close(r.ry, 1) && close(r.angle, Math.PI / 4), `[[2,1],[1,2]]: ${JSON.stringify(r)}`);
    const P = [[1, 0.5, 0.2], [0.5, 2, 0.3], [0.2, 0.3, 3]];
    const [a, b, d] = projectCovariance(P, [1, 0, 0], [0, 0, -1]);
    assert(a === 1 && b === -0.2 && d === 3, `projection onto (x, −z): ${[a, b, d]}`);
    assert(close(nees3([1, 2, 3], [[1, 0, 0], [0, 4, 0], [0, 0, 9]]), 3), 'NEES of a diagonal covariance');
    assert(nees3([1, 0, 0], [[0, 0, 0], [0, 1, 0], [0, 0, 1]]) === null, 'NEES of a singular covariance');
  });

  await check('the engine (DOM-free, in Node) reproduces the CLI report frame by frame', () => {
    const text = wasm.exampleScene('room');
    const source = { kind: 'example', key: 'room', name: 'room.json', text, file: JSON.parse(text) };
    const run = new Run(wasm, runInput(wasm, source, defaultsFor(source.file, { isScene: true, hasTruth: true })));
    while (!run.done) run.step();
    const report = run.report();
    run.free();
    assert(run.error === null && report.per_frame.length === run.series.frame.length, 'frame counts differ');
    let worst = 0;
    report.per_frame.forEach((f, i) => {
      for (const [want, got] of [[f.nees, run.series.nees[i]], [f.position_error, run.series.positionError[i]], [f.reprojection_rms, run.series.reprojectionRms[i]]]) {
        assert((want === null) === (got === null), `frame ${f.frame}: null against a value`);
        if (want !== null) worst = Math.max(worst, Math.abs(want - got) / Math.max(Math.abs(want), 1e-12));
      }
    });
    assert(worst < 1e-9, `largest relative difference ${worst}`);
    const m = run.summary();
    assert(Math.abs(m.meanNees - report.metrics.mean_nees) < 1e-9 && Math.abs(m.meanNisPerDof - report.metrics.mean_nis) < 1e-12, 'means differ');
    return `300 frames; NEES, position error and reprojection RMS agree to ${worst.toExponential(1)}`;
  });

  const started = await startServer();
  server = started.child;
  const base = started.base;
  let browser;
  try {
    browser = await chromium.launch({ executablePath: '/usr/bin/chromium', args: CHROMIUM_ARGS });
    let page;

    await check('the page loads with no console error and no failed request', async () => {
      page = await openPage(browser, `${base}/`);
      await page.waitForTimeout(500);
      assert(problems.length === 0, problems.join('; '));
      const s = await status(page);
      assert(s.state === 'playing', `expected to open playing, state is ${s.state}`);
      return `opens playing the room, ${s.total} frames`;
    });

    await check('the default scene plays at 30 fps or more and its plots fill', async () => {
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
      return `${b.frames} frames after 3 s; measured ${fps.toFixed(1)} frames/s, the page shows ${shown}`;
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
      const report = JSON.parse((await download(page, 'dl-report')).bytes.toString());
      assert(report.metrics && Array.isArray(report.per_frame) && report.timing, 'report: no metrics, per_frame or timing');
      assert(report.per_frame.length === 300 && report.error === null, `report: ${report.per_frame.length} frames, error ${report.error}`);
      const png = await download(page, 'dl-png');
      assert(png.bytes.subarray(0, 8).equals(Buffer.from([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a])), 'PNG signature');
      await writeFile(path.join(SHOTS, 'room-views.png'), png.bytes);
      return `${frames} poses, ${mapLines.length} map points, report mean NIS/dof ${report.metrics.mean_nis.toFixed(3)}, PNG ${png.bytes.length} bytes`;
    });
    await page?.close();

    let upload;
    await check('a malformed track file shows its line number inline', async () => {
      upload = await openPage(browser, `${base}/`);
      await upload.click('#uploads summary'); // open the upload panel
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
      assert(await upload.inputValue('#p-filter-pixel_std') === '1.5', 'pixel_std is not 1.5');
      const url = new URL(upload.url()).searchParams;
      assert(url.get('source') === 'upload' && url.get('filter.pixel_std') === '1.5', `URL ${upload.url()}`);
      const noTruth = await upload.evaluate(() => ['plot-error', 'plot-nees'].every((id) => document.querySelector(`#${id} .no-truth`)));
      assert(noTruth, 'truth plots without truth');
      // The page's live run is the CLI's: its last estimate is the report's last frame.
      const report = wasm.runSlam(await readFile(path.join(S3, 'tracks.txt'), 'utf8'), await readFile(path.join(S3, 'camera.json'), 'utf8'),
        undefined, { filter: await readFile(path.join(ROOT, 'examples', 'filters', 's3.json'), 'utf8') });
      const last = dataLines((await download(upload, 'dl-trajectory')).bytes.toString()).at(-1).split(' ').map(Number);
      const want = report.per_frame.at(-1).position;
      assert(want.every((v, i) => Math.abs(v - last[i + 1]) < 1e-9), `last position ${last.slice(1, 4)} ≠ the report's ${want}`);
      const png = await download(upload, 'dl-png');
      assert(png.bytes.subarray(0, 4).equals(Buffer.from([0x89, 0x50, 0x4e, 0x47])), 'PNG signature');
      await writeFile(path.join(SHOTS, 's3-views.png'), png.bytes);
      return `720 frames in ${seconds.toFixed(1)} s at 16×; last position equals the CLI report's`;
    });
    await upload?.close();

    await check('no console error and no failed request in the whole session', async () => {
      assert(problems.length === 0, problems.join('; '));
    });
  } finally {
    await browser?.close();
    server.kill();
    server = null;
  }
}

const watchdog = setTimeout(() => {
  console.log('FAIL the test run: took longer than 150 s');
  server?.kill();
  console.log(`${results.filter(Boolean).length} passed, ${results.filter((r) => !r).length + 1} failed`);
  process.exit(1);
}, 150_000);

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
