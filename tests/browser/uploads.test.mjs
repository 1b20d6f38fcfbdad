// The page's uploads in headless Chromium, each case on its own page: a malformed track file
// shows its line; the s3 tracks, camera and filter run to the end (the downloads the engine's in
// Node and `monoslam run`'s); binary, non-finite, too big and hostile uploads and bad configs are
// reported with their line or key, as text; a filter that diverges is reported with its frame;
// the uploads guide says what is still needed and offers the bundled cameras; the sample files are
// valid and run from one click; a camera path (TUM) becomes a scene; Suggest settings runs the
// wasm search in the Worker; and a 100 MB track file keeps the page responsive while it is read
// and filtered (and Cancel works), in under 3× its size. Screenshots go to out/screenshots/; the
// big file to out/.
//
// Run from the repository root after scripts/build-pkg:  node tests/browser/uploads.test.mjs
// The last line is "N passed, M failed"; the exit status is 1 if any case failed. ONLY=regex runs
// only the cases whose name matches.

import { readFile, writeFile } from 'node:fs/promises';
import { closeSync, openSync, statSync, truncateSync, unlinkSync } from 'node:fs';
import path from 'node:path';
import { wasm } from '../../www/worker/wasm-loader.js';
import { runInput } from '../../www/model/inputs.js';
import { defaultsFor, applyFilterFields } from '../../www/model/params.js';
import {
  ROOT, S3, SHOTS, PLAIN_CAMERA, CLICK_LIMIT_MS, MB, assert, problems, openPage, status, openUploads, summaryOf, download, dataLines,
  uploadText, progressOf, recordClickLatencies, clickLatencies, workersDownTo, mainHeap, engineFiles, nativeRun, numbersDifference, room,
} from './lib.mjs';
import { BIG, BIG_TRACKS, bigTrackFile, smoothPath } from './files.mjs';
import { suite } from './suite.mjs';

suite(async ({ check, browser, base }) => {
  const { roomText, roomSim } = room();

  await check('a malformed track file shows its line number inline', async () => {
    const upload = await openPage(browser, `${base}/`);
    await openUploads(upload);
    await upload.setInputFiles('#upload-tracks', {
      name: 'bad-tracks.txt', mimeType: 'text/plain', buffer: Buffer.from('# frame feature dim value\n0 1 0 5\n0 1 1\n'),
    });
    const msg = upload.locator('#upload-tracks-msg.error');
    await msg.waitFor({ timeout: 5000 });
    const text = await msg.textContent();
    await upload.close();
    assert(text.includes('bad-tracks.txt:3') && text.includes('found 3'), `message: ${text}`);
    return text;
  });

  await check('an upload of the s3 tracks, camera and filter runs to the end (720 frames)', async () => {
    const upload = await openPage(browser, `${base}/`);
    await openUploads(upload);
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
    await upload.close();
    return `720 frames in ${seconds.toFixed(1)} s at 16×; last position equals the CLI report's; estimate and map files equal the engine's${native === null ? ' (no target/release/monoslam to compare with)' : ', and monoslam run\'s exactly (same lines, ids, format and numbers)'}`;
  });

  await check('binary, non-finite, too big and hostile uploads and bad configs are reported with their line or key, as text', async () => {
    const upload = await openPage(browser, `${base}/`);
    await openUploads(upload);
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
    await upload.close();
    return `${cases.length + 1} rejected: ${[...shown.slice(0, 4), tooBig].join(' | ')}`;
  });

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

  await check('the sample files download, are valid (the tracks are the sample scene\'s simulation to 0.001 px, the truth exactly) and run from one click with their truth, as the same files uploaded by hand do', async () => {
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
    // The same three files uploaded by hand, the truth last (it arrives after the run started
    // without one): the same run as the button's, started from the truth.
    const hand = await openPage(browser, `${base}/`);
    await hand.selectOption('#speed', 'max');
    const asFile = (name, mimeType) => ({ name, mimeType, buffer: Buffer.from(files[name]) });
    await hand.setInputFiles('#upload-tracks', asFile('room-150-tracks.txt', 'text/plain'));
    await hand.setInputFiles('#upload-config', asFile('room-150-camera.json', 'application/json'));
    await hand.waitForFunction(() => new URLSearchParams(location.search).get('source') === 'upload' && document.getElementById('status').dataset.state === 'done', null, { timeout: 30000 });
    const withoutTruth = await hand.evaluate(() => document.getElementById('p-initFromTruth').disabled);
    const handRun = (await status(hand)).run;
    await hand.setInputFiles('#upload-truth', asFile('room-150-truth.tum', 'text/plain'));
    await hand.waitForFunction((r) => { const d = document.getElementById('status').dataset; return d.run !== r && d.state === 'done'; }, handRun, { timeout: 30000 });
    await hand.waitForTimeout(200);
    const handRows = await summaryOf(hand);
    const handTruth = await hand.evaluate(() => document.getElementById('p-initFromTruth').checked);
    await hand.close();
    const same = ['position error RMS (raw)', 'reprojection RMS', 'mean NEES (3 if consistent)', 'health'];
    const differ = same.filter((k) => handRows[k] !== rows[k]);
    assert(withoutTruth && handTruth && differ.length === 0, `uploaded by hand: the box disabled without a truth ${withoutTruth}, ticked with it ${handTruth}; differs from the button's run in ${differ.map((k) => `${k} ${handRows[k]} against ${rows[k]}`).join(', ')}`);
    assert(problems.length === before, problems.slice(before).join('; '));
    return `${names}: ${stats.observations} observations in ${stats.frames} frames, within ${worst.toFixed(4)} px of the scene's simulation; ${poses.length} truth poses equal to it; run from "Run the samples": ${rows.health}, reprojection RMS ${rows['reprojection RMS']}, position error RMS ${rows['position error RMS (raw)']}, mean NEES ${rows['mean NEES (3 if consistent)']}; uploaded by hand (the truth last): started from the truth, the same numbers`;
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

  await check('a 100 MB track file: the progress bar moves, clicks are answered within 200 ms (in the page), Cancel keeps the previous run', async () => {
    const made = bigTrackFile();
    const big = await openPage(browser, `${base}/`);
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
    await big.close();
    return `${(made.bytes / MB).toFixed(1)} MB, ${BIG.frames * BIG.features * 2} lines ${made.cached ? 'from out/' : `written in ${made.seconds.toFixed(1)} s`}; `
      + `clicks during the reading (ms, in the page / from the test): ${clicks.all.join(' ; ')}; `
      + `Cancel clicked ${((tc - t0) / 1000).toFixed(1)} s after the upload, at ${(p2.done / MB).toFixed(0)} MB read, answered in ${cancelMs} ms; the room played on`;
  });

  await check('a 100 MB track file read to the end is filtered with progress, responsive, in under 3× its size; its report can be cancelled', async () => {
    // The room playing, its clicks recorded, the upload panel open.
    bigTrackFile();
    const big = await openPage(browser, `${base}/`);
    await recordClickLatencies(big);
    await openUploads(big);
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
    await big.close();
    return `read and parsed in ${readSeconds.toFixed(1)} s; filtering at "max": ${rate.toFixed(0)} frames/s (${p2.done} of ${p2.total} so far); `
      + `clicks (ms, in the page / from the test): ${clicks.all.join(' ; ')}; the report reached ${report.done} of ${report.total} frames, then Cancel went back to the room; `
      + `memory: worker wasm ${(p2.memory / MB).toFixed(0)} MB (${(p2.memory / bytes).toFixed(2)}× the file) + page JS heap ${(heap / MB).toFixed(0)} MB = ${ratio.toFixed(2)}× the ${(bytes / MB).toFixed(0)} MB file`;
  });
});
