// The page's Camera source in headless Chromium, each case on its own page: the 12 s3 images with
// their camera run live (tracked in the Worker by the wasm Tracker, filtered as they come, each
// frame drawn under its tracks; the tracks downloaded equal to the wasm Tracker's in Node on the
// same pixels), a WebM recorded in the page of the same frames is taken frame by frame (every frame
// of the file, counted in its bytes, is tracked; Reset plays it again), and a 60 fps one the Worker
// cannot follow in real time (encoded with WebCodecs, muxed by files.mjs) loses none either; a fake webcam (a Y4M of them) runs live with its
// intrinsics guessed from 60°, its skipped frames and the tracker's and filter's ms shown, until
// Stop. Dataset folders: the rendered TUM RGB-D folder of tests/data/rendered/ through the folder
// picker and the EuRoC ASL one dropped on the panel run with their camera, clock and truth (the
// truth drawn, the ATE shown; the tracks, truth and trajectory downloads are `monoslam track DIR`'s);
// a bad folder (an unordered rgb.txt, a folder of nothing) names the file and the line and leaves
// the run as it was. The rendered camera (the room rendered in the Worker) runs with its truth, on
// the wasm renderer's frames. Screenshots go to out/screenshots/; the WebMs and the Y4M to out/.
//
// Run from the repository root after scripts/build-pkg:  node tests/browser/camera.test.mjs
// The last line is "N passed, M failed"; the exit status is 1 if any case failed. ONLY=regex runs
// only the cases whose name matches.

import { spawnSync } from 'node:child_process';
import { existsSync } from 'node:fs';
import { cp, mkdir, readFile, readdir, rm, writeFile } from 'node:fs/promises';
import path from 'node:path';
import { wasm } from '../../www/worker/wasm-loader.js';
import { ROOT, SHOTS, S3_FRAMES_DIR, NATIVE, assert, problems, openPage, status, download, dataLines, numbersDifference, summaryOf } from './lib.mjs';
import { CHROMIUM, CHROMIUM_ARGS } from './harness.mjs';
import { webmFrames, recordWebm, encodeWebm } from './files.mjs';
import { suite } from './suite.mjs';

/** The rendered dataset folders of the repository (tests/data/rendered/README.md). */
const RENDERED = path.join(ROOT, 'tests', 'data', 'rendered');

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

/** Every file under `dir`, relative to it (`/`-separated), sorted. */
async function filesUnder(dir) {
  const out = [];
  for (const e of await readdir(dir, { withFileTypes: true, recursive: true })) {
    if (e.isFile()) out.push(path.relative(dir, path.join(e.parentPath ?? e.path, e.name)).split(path.sep).join('/'));
  }
  return out.sort();
}

/** Resolves once a run after `run` (the status's run number before it) is done. */
const doneAfter = (page, run, timeout = 120000) => page.waitForFunction((r) => { const d = document.getElementById('status').dataset; return d.run !== r && d.state === 'done'; }, run, { timeout });

/** What a camera run shows: the numbers under the panel, the status, the message, the true path
 * drawn in the top view, the image under the tracks, the summary's Sim(3) ATE. */
const cameraRun = (page) => page.evaluate(() => {
  const st = document.getElementById('status').dataset;
  const msg = document.getElementById('camera-msg');
  return {
    budget: { ...document.getElementById('camera-budget').dataset }, budgetText: document.getElementById('camera-budget').textContent,
    state: st.state, frames: Number(st.frames), total: st.total, run: st.run,
    msg: msg.textContent, msgState: msg.dataset.state, guessed: msg.dataset.guessed,
    truthPath: Number(document.getElementById('top-view').dataset.truthPath ?? 0),
    image: document.getElementById('camera-view').dataset.image,
    ate: [...document.querySelectorAll('#summary dt')].find((dt) => dt.textContent.includes('Sim(3) alignment'))?.nextElementSibling.textContent ?? null,
    error: document.getElementById('run-error').hidden ? '' : document.getElementById('run-error').textContent,
    source: document.getElementById('source').value, url: new URL(location.href).searchParams.get('source'),
  };
});

/** `monoslam track DIR …` with the native build into a fresh `out` folder (the scalar kernels:
 * the wasm's bits): its tracks, truth and trajectory texts, or null when it has not been built. */
async function nativeTrack(dir, out, args) {
  if (!existsSync(NATIVE)) return null;
  await rm(out, { recursive: true, force: true });
  await mkdir(out, { recursive: true });
  const [t, g, e] = ['T.txt', 'G.tum', 'E.tum'].map((f) => path.join(out, f));
  const r = spawnSync(NATIVE, ['track', dir, ...args, '--out', t, '--truth-out', g, '--run', '--trajectory', e, '--kernel', 'scalar'], { encoding: 'utf8', timeout: 120000 });
  if (r.status !== 0) throw new Error(`monoslam track failed (${r.status}): ${(r.stderr || r.stdout).trim().split('\n').at(-1)}`);
  return { tracks: await readFile(t, 'utf8'), truth: await readFile(g, 'utf8'), trajectory: await readFile(e, 'utf8') };
}

/** The page's tracks, truth and trajectory downloads, as texts. */
async function runFiles(page) {
  const text = async (id) => (await download(page, id)).bytes.toString('utf8');
  return { tracks: await text('dl-tracks'), truth: await text('dl-truth'), trajectory: await text('dl-trajectory') };
}

/** The first difference between the page's files and the CLI's, or null. */
function filesDifference(page, native) {
  if (page.tracks !== native.tracks) return `the tracks differ (${dataLines(page.tracks).length} lines against the CLI's ${dataLines(native.tracks).length})`;
  for (const f of ['truth', 'trajectory']) {
    const d = numbersDifference(page[f], native[f], 1e-9);
    if (d) return `the ${f}: ${d}`;
  }
  return null;
}

suite(async ({ check, browser, base, chromium }) => {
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

  await check('Camera: "Try the s3 frames" — after its 12 frames every plot\'s frame axis spans them (not the 0–1 it was made with, before the run knew its last frame), and moved back, the timeline\'s line is drawn on every plot', async () => {
    const page = await openPage(browser, `${base}/`, { viewport: { width: 1366, height: 768 } });
    const names = await s3FrameNames();
    const run = (await status(page)).run;
    await page.click('#camera-sample');
    await doneAfter(page, run, 60000);
    await page.waitForTimeout(200); // the last redraw
    // Each drawn plot: the frame axis's [min, max] (uPlot's scales.x) and the canvas column of
    // the timeline's line, with the pixels of that column (within the plot's height) of the
    // line's grey over white.
    const plots = (cursor) => page.evaluate((cursor) => [...document.querySelectorAll('#plots > .plot')].filter((b) => b.querySelector('canvas')).map((b) => {
      const canvas = b.querySelector('canvas');
      const [min, max] = (b.dataset.xRange ?? '').split(',').map(Number);
      const x = b.dataset.cursorPx === undefined || b.dataset.cursorPx === '' ? null : Number(b.dataset.cursorPx);
      let grey = 0;
      if (x !== null) {
        const d = canvas.getContext('2d').getImageData(x, 0, 1, canvas.height).data;
        // The canvas over the page's white: the line, rgba(29, 35, 41, 0.55), is (131, 134, 136);
        // darker where it crosses a grid line.
        const over = (i) => [0, 1, 2].map((k) => d[i + k] * (d[i + 3] / 255) + 255 * (1 - d[i + 3] / 255));
        for (let i = 0; i < d.length; i += 4) {
          const [r, g, bl] = over(i);
          if (Math.abs(r - 131) < 40 && Math.abs(g - 134) < 40 && Math.abs(bl - 136) < 40) grey += 1;
        }
      }
      return { id: b.id, min, max, cursor: b.dataset.cursor ?? '', x, grey, height: canvas.height, frames: cursor };
    }), cursor);
    const last = names.length - 1;
    const atEnd = await plots(null);
    await page.evaluate(() => {
      const s = document.getElementById('timeline');
      s.value = '5';
      s.dispatchEvent(new Event('input'));
    });
    await page.waitForFunction(() => [...document.querySelectorAll('#plots > .plot')].filter((b) => b.querySelector('canvas')).every((b) => b.dataset.cursor === '5'), null, { timeout: 5000 });
    await page.waitForTimeout(100);
    const atFive = await plots(5);
    await page.locator('#plots').screenshot({ path: path.join(SHOTS, 'camera-s3-plots-timeline.png') });
    await page.close();
    assert(atEnd.length >= 3, `only ${atEnd.length} plots drawn: ${atEnd.map((p) => p.id).join(', ')}`);
    for (const p of atEnd) assert(p.min <= 0 && p.max >= last && p.max <= last + 1 && p.x === null, `${p.id} at the end: frame axis ${p.min}–${p.max} for frames 0–${last}, the timeline's line at ${p.x}`);
    // The line: in the plot area (a column of it), and drawn down most of the canvas's height.
    for (const p of atFive) assert(p.x !== null && p.grey >= 0.5 * p.height, `${p.id} at frame 5: the timeline's line at column ${p.x}, ${p.grey} of ${p.height} pixels of its grey (axis ${p.min}–${p.max})`);
    return `${atEnd.length} plots: frame axis ${atEnd.map((p) => `${p.min}–${p.max}`).join(', ')} for frames 0–${last}; at frame 5 the line at columns ${atFive.map((p) => p.x).join(', ')}, ${atFive.map((p) => `${p.grey}/${p.height}`).join(', ')} pixels of its grey`;
  });

  await check('Camera: a video file (a WebM this browser recorded of the s3 frames) is taken frame by frame: every frame of the file is tracked and filtered, none skipped, and the run ends with the video; Reset plays it again from frame 0', async () => {
    const before = problems.length;
    const page = await openPage(browser, `${base}/`);
    // A WebM of the frames at 10 fps, recorded from a canvas (MediaRecorder), as a user's video.
    const bytes = await recordWebm(page, { fps: 10, draws: 24 });
    const frames = webmFrames(bytes);
    const webm = path.join(ROOT, 'out', 's3-frames.webm');
    await writeFile(webm, bytes);
    const run = (await status(page)).run;
    await page.setInputFiles('#camera-video', webm);
    await doneAfter(page, run);
    const got = await cameraRun(page);
    assert(frames >= 10 && got.frames === frames && got.total === String(frames) && Number(got.budget.fed) === frames && got.budget.skipped === '0', `the video's ${frames} frames: ${JSON.stringify(got)}`);
    assert(Number(got.budget.tracks) >= 50 && got.image === String(frames - 1) && /every frame of the file, none skipped/.test(got.budgetText), `the video: ${got.budgetText}; image of frame ${got.image}`);
    assert(got.msg.startsWith('video s3-frames.webm: 640×480; intrinsics guessed'), `"${got.msg}"`);
    await page.click('#reset');
    await doneAfter(page, got.run);
    const again = await cameraRun(page);
    await page.close();
    assert(again.frames === frames && Number(again.budget.fed) === frames, `after Reset: ${JSON.stringify(again)}`);
    assert(problems.length === before, problems.slice(before).join('; '));
    return `a ${(bytes.length / 1024).toFixed(0)} KB WebM of ${frames} frames (counted in the file): ${got.budgetText}; after Reset ${again.frames} again`;
  });

  await check('Camera: a 60 fps video file (120 frames encoded by WebCodecs\' VP8 encoder, muxed into a WebM here), faster than the Worker tracks and filters 640×480 frames, loses no frame: all 120 are tracked, each once', async () => {
    const before = problems.length;
    const page = await openPage(browser, `${base}/`);
    const bytes = await encodeWebm(page, { fps: 60, frames: 120 });
    const webm = path.join(ROOT, 'out', 's3-frames-60fps.webm');
    await writeFile(webm, bytes);
    const run = (await status(page)).run;
    const t0 = Date.now();
    await page.setInputFiles('#camera-video', webm);
    await doneAfter(page, run);
    const seconds = (Date.now() - t0) / 1000;
    const got = await cameraRun(page);
    await page.screenshot({ path: path.join(SHOTS, 'camera-video-60fps.png') });
    await page.close();
    const workerMs = Number(got.budget.trackerMs) + Number(got.budget.filterMs);
    assert(webmFrames(bytes) === 120 && got.frames === 120 && got.total === '120' && Number(got.budget.fed) === 120 && got.budget.skipped === '0', `the file's 120 frames: ${got.frames} in the run; ${got.budgetText}`);
    assert(problems.length === before, problems.slice(before).join('; '));
    return `120 frames (2 s of video) in ${seconds.toFixed(1)} s, the Worker ${workerMs.toFixed(0)} ms a frame (the video's 16.7): ${got.budgetText}`;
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

  await check('Camera: a TUM RGB-D folder (tests/data/rendered/room-tum, the folder picker) runs with its camera.json, its clock and its truth: every image tracked and filtered, the truth drawn, the Sim(3) ATE shown; the tracks, the truth and the trajectory downloaded are monoslam track DIR --config DIR/camera.json\'s (the tracks byte for byte); its PNGs are the wasm renderer\'s frames of its scene', async () => {
    const before = problems.length;
    const dir = path.join(RENDERED, 'room-tum');
    const page = await openPage(browser, `${base}/`);
    const run = (await status(page)).run;
    await page.setInputFiles('#camera-folder', dir);
    await doneAfter(page, run);
    await page.waitForTimeout(200);
    const got = await cameraRun(page);
    await page.screenshot({ path: path.join(SHOTS, 'camera-folder-tum.png') });
    assert(got.frames === 45 && got.total === '45' && Number(got.budget.fed) === 45 && got.image === '44', `the run: ${JSON.stringify(got)}`);
    assert(got.msg.startsWith('TUM RGB-D folder room-tum: 45 images listed in room-tum/rgb.txt, 30.000 frames/s') && got.msg.includes('45 of 45 with a pose from room-tum/groundtruth.txt') && got.msg.includes('intrinsics from room-tum/camera.json (fx 200.0 px)') && got.guessed === 'false', `"${got.msg}"`);
    assert(got.truthPath === 45 && /\d %/.test(got.ate ?? '') && got.ate.includes('of the 0.91 m path'), `the truth drawn: ${got.truthPath} poses; the ATE: ${got.ate}`);
    const files = await runFiles(page);
    // The folder's PNGs as this browser decodes them are the wasm renderer's frames of its scene.
    const pngs = await page.evaluate(async (names) => {
      const out = [];
      for (const name of names) {
        const bitmap = await createImageBitmap(await (await fetch(`tests/data/rendered/room-tum/${name}`)).blob());
        const c = new OffscreenCanvas(bitmap.width, bitmap.height);
        const ctx = c.getContext('2d', { willReadFrequently: true });
        ctx.drawImage(bitmap, 0, 0);
        const d = ctx.getImageData(0, 0, bitmap.width, bitmap.height).data;
        let bin = '';
        for (let i = 0; i < d.length; i += 4) bin += String.fromCharCode(d[i]);
        out.push(btoa(bin));
      }
      return out;
    }, dataLines(await readFile(path.join(dir, 'rgb.txt'), 'utf8')).map((l) => l.split(' ')[1]));
    await page.close();
    const renderer = new wasm.SceneRenderer(await readFile(path.join(RENDERED, 'room-tum.json'), 'utf8'), 'room-tum.json');
    const unequal = pngs.findIndex((b64, k) => !Buffer.from(b64, 'base64').equals(Buffer.from(renderer.frame(k))));
    renderer.free();
    assert(pngs.length === 45 && unequal === -1, `frame ${unequal} of the wasm renderer is not the folder's PNG`);
    const native = await nativeTrack(dir, path.join(ROOT, 'out', 'camera-folder-tum'), ['--config', path.join(dir, 'camera.json')]);
    const differ = native ? filesDifference(files, native) : null;
    assert(!differ, differ);
    assert(dataLines(files.truth).length === 45 && dataLines(files.trajectory).length === 45, `${dataLines(files.truth).length} truth and ${dataLines(files.trajectory).length} estimated poses`);
    assert(problems.length === before, problems.slice(before).join('; '));
    return `${got.budgetText}; ATE ${got.ate}; ${native ? 'the tracks, truth and trajectory are monoslam track\'s' : 'the native build is not there: not compared'}; the 45 PNGs are the wasm renderer's`;
  });

  await check('Camera: an EuRoC ASL folder dropped on the panel (tests/data/rendered/room-euroc without its camera.json: the camera from mav0/cam0/sensor.yaml, radial-tangential; the body\'s truth through T_BS) runs with its truth drawn and the ATE shown; the downloads are monoslam track DIR\'s', async () => {
    const before = problems.length;
    const dir = path.join(RENDERED, 'room-euroc');
    const names = (await filesUnder(dir)).filter((f) => f !== 'camera.json');
    const page = await openPage(browser, `${base}/`);
    const run = (await status(page)).run;
    // A drop as the browser gives one: its item's entry (webkitGetAsEntry) is the folder, read
    // through DirectoryReaders in batches of at most 100, as Chromium reads them.
    const dropping = await page.evaluate(async (names) => {
      const files = await Promise.all(names.map(async (n) => new File([await (await fetch(`tests/data/rendered/room-euroc/${n}`)).blob()], n.split('/').pop())));
      const dirEntry = (fullPath) => ({ isDirectory: true, isFile: false, name: fullPath.split('/').pop(), fullPath, children: new Map() });
      const root = dirEntry('/room-euroc');
      names.forEach((n, i) => {
        const parts = n.split('/');
        let d = root;
        for (const part of parts.slice(0, -1)) {
          if (!d.children.has(part)) d.children.set(part, dirEntry(`${d.fullPath}/${part}`));
          d = d.children.get(part);
        }
        d.children.set(parts.at(-1), { isDirectory: false, isFile: true, name: parts.at(-1), fullPath: `${d.fullPath}/${parts.at(-1)}`, file: (ok) => setTimeout(() => ok(files[i])) });
      });
      const withReaders = (d) => {
        if (!d.isDirectory) return d;
        const entries = [...d.children.values()].map(withReaders);
        d.createReader = () => {
          let at = 0;
          return { readEntries: (ok) => setTimeout(() => ok(entries.slice(at, (at += 100)))) };
        };
        return d;
      };
      const transfer = { types: ['Files'], items: [{ kind: 'file', webkitGetAsEntry: () => withReaders(root) }], files: [] };
      const panel = document.getElementById('camera-panel');
      const event = (type) => Object.defineProperty(new Event(type, { bubbles: true, cancelable: true }), 'dataTransfer', { value: transfer });
      panel.dispatchEvent(event('dragenter'));
      const over = event('dragover');
      panel.dispatchEvent(over);
      const highlighted = panel.classList.contains('dropping');
      panel.dispatchEvent(event('drop'));
      return { highlighted, accepted: over.defaultPrevented, after: panel.classList.contains('dropping') };
    }, names);
    await doneAfter(page, run);
    await page.waitForTimeout(200);
    const got = await cameraRun(page);
    await page.screenshot({ path: path.join(SHOTS, 'camera-folder-euroc.png') });
    const files = await runFiles(page);
    await page.close();
    assert(dropping.highlighted && dropping.accepted && !dropping.after, `the drag over the panel: ${JSON.stringify(dropping)}`);
    assert(got.frames === 45 && Number(got.budget.fed) === 45, `the run: ${JSON.stringify(got)}`);
    assert(got.msg.startsWith('EuRoC ASL folder room-euroc: 45 images listed in room-euroc/mav0/cam0/data.csv, 20.000 frames/s') && got.msg.includes('45 of 45 with a pose from room-euroc/mav0/state_groundtruth_estimate0/data.csv') && got.msg.includes('intrinsics from room-euroc/mav0/cam0/sensor.yaml') && got.msg.includes('radtan distortion'), `"${got.msg}"`);
    assert(got.truthPath === 45 && /\d %/.test(got.ate ?? ''), `the truth drawn: ${got.truthPath} poses; the ATE: ${got.ate}`);
    // The CLI on the same files: the folder without its camera.json (which it would take).
    const copy = path.join(ROOT, 'out', 'camera-folder-euroc', 'room-euroc');
    await rm(copy, { recursive: true, force: true });
    await cp(dir, copy, { recursive: true, filter: (f) => path.basename(f) !== 'camera.json' });
    const native = await nativeTrack(copy, path.join(ROOT, 'out', 'camera-folder-euroc', 'cli'), []);
    const differ = native ? filesDifference(files, native) : null;
    assert(!differ, differ);
    assert(problems.length === before, problems.slice(before).join('; '));
    return `${names.length} files dropped: ${got.budgetText}; ATE ${got.ate}; ${native ? 'the files are monoslam track\'s' : 'not compared with the native build (not built)'}`;
  });

  await check('Camera: a bad folder — an rgb.txt out of time order, a folder with no dataset and no image — says which file and which line, and the run goes on as it was', async () => {
    const before = problems.length;
    const work = path.join(ROOT, 'out', 'bad-folders');
    await rm(work, { recursive: true, force: true });
    const bad = path.join(work, 'room-tum');
    await cp(path.join(RENDERED, 'room-tum'), bad, { recursive: true });
    const lines = (await readFile(path.join(bad, 'rgb.txt'), 'utf8')).split('\n');
    [lines[4], lines[5]] = [lines[5], lines[4]]; // images 3 and 4 swapped
    await writeFile(path.join(bad, 'rgb.txt'), lines.join('\n'));
    const empty = path.join(work, 'notes');
    await mkdir(empty, { recursive: true });
    await writeFile(path.join(empty, 'README.txt'), 'not images\n');
    const page = await openPage(browser, `${base}/`);
    const shown = [];
    for (const folder of [bad, empty]) {
      const runBefore = (await status(page)).run;
      await page.setInputFiles('#camera-folder', folder);
      await page.waitForFunction(() => document.getElementById('camera-msg').dataset.state === 'error', null, { timeout: 20000 });
      await page.waitForTimeout(300);
      const got = await cameraRun(page);
      shown.push(got);
      assert(got.run === runBefore && got.source === 'room' && got.url === 'room' && got.state === 'playing', `after ${path.basename(folder)}: the run ${got.run} (was ${runBefore}), source ${got.source}, ${got.state}`);
    }
    await page.screenshot({ path: path.join(SHOTS, 'camera-folder-bad.png') });
    await page.close();
    const [unordered, nothing] = shown;
    const want = "room-tum/rgb.txt:6: timestamp 0.066667 does not come after the previous line's 0.1: the list must be in time order";
    assert(unordered.msg === want && unordered.error.includes(want), `"${unordered.msg}" / "${unordered.error}"`);
    assert(nothing.msg.startsWith('notes: not a dataset folder'), `"${nothing.msg}"`);
    assert(problems.length === before, problems.slice(before).join('; '));
    return `"${unordered.msg}"; "${nothing.msg}"`;
  });

  await check('Camera: the rendered camera (?source=room-rendered: the room rendered in the Worker by the wasm SceneRenderer) runs with its path as the truth — drawn, the ATE shown — and its tracks are the wasm Tracker\'s on the wasm renderer\'s frames in Node', async () => {
    const before = problems.length;
    const page = await openPage(browser, `${base}/?source=room-rendered`);
    await page.waitForFunction(() => Number(document.getElementById('status').dataset.frames) >= 30, null, { timeout: 60000 });
    await page.click('#play'); // pause
    await page.waitForFunction(() => document.getElementById('status').dataset.state === 'paused', null, { timeout: 20000 });
    const got = await cameraRun(page);
    await page.screenshot({ path: path.join(SHOTS, 'camera-rendered.png') });
    const tracks = await download(page, 'dl-tracks');
    const summary = await summaryOf(page);
    await page.close();
    assert(got.source === 'room-rendered' && got.url === 'room-rendered' && got.total === '300' && got.frames >= 30, `the run: ${JSON.stringify(got)}`);
    assert(got.msg.startsWith('room-rendered.json rendered: 300 frames of 320×240 rendered in the worker') && Number(got.budget.renderMs) > 0 && got.image === String(got.frames - 1), `"${got.msg}"; ${got.budgetText}; image ${got.image}`);
    assert(got.truthPath === got.frames && /\d %/.test(got.ate ?? '') && summary.health === 'trusted', `the truth drawn: ${got.truthPath} poses of ${got.frames}; ATE ${got.ate}; health ${summary.health}`);
    // The same frames rendered and tracked in Node, by the same wasm.
    const text = tracks.bytes.toString('utf8');
    const set = wasm.TrackSet.fromText(text, tracks.name);
    const n = set.stats().frames;
    set.free();
    const sceneJson = await readFile(path.join(ROOT, 'www', 'samples', 'room-rendered.json'), 'utf8');
    const renderer = new wasm.SceneRenderer(sceneJson, 'room-rendered.json');
    const tracker = new wasm.Tracker(sceneJson, renderer.width, renderer.height);
    for (let k = 0; k < n; k++) tracker.track(renderer.frame(k));
    const want = tracker.tracksText();
    tracker.free();
    renderer.free();
    assert(n >= got.frames && text === want, `the page's ${n} frames of tracks (${dataLines(text).length} lines) differ from the wasm's in Node (${dataLines(want).length})`);
    assert(problems.length === before, problems.slice(before).join('; '));
    return `${got.frames} frames: ${got.budgetText}; ATE ${got.ate}; ${tracks.name}: the wasm's in Node`;
  });
});
