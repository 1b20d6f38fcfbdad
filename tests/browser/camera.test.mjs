// The page's Camera source in headless Chromium, each case on its own page: the 12 s3 images with
// their camera run live (tracked in the Worker by the wasm Tracker, filtered as they come, each
// frame drawn under its tracks; the tracks downloaded equal to the wasm Tracker's in Node on the
// same pixels), a WebM recorded in the page of the same frames plays and ends with the video
// (Reset plays it again), and a fake webcam (a Y4M of them) runs live with its intrinsics guessed
// from 60°, its skipped frames and the tracker's and filter's ms shown, until Stop. Screenshots
// go to out/screenshots/; the WebM and the Y4M to out/.
//
// Run from the repository root after scripts/build-pkg:  node tests/browser/camera.test.mjs
// The last line is "N passed, M failed"; the exit status is 1 if any case failed. ONLY=regex runs
// only the cases whose name matches.

import { readFile, readdir, writeFile } from 'node:fs/promises';
import path from 'node:path';
import { wasm } from '../../www/worker/wasm-loader.js';
import { ROOT, SHOTS, S3_FRAMES_DIR, assert, problems, openPage, status, download, dataLines } from './lib.mjs';
import { CHROMIUM, CHROMIUM_ARGS } from './harness.mjs';
import { suite } from './suite.mjs';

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
});
