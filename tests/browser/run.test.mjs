// The page's live run in headless Chromium, each case on its own page: it loads cleanly and opens
// playing the room, plays at 30 fps or more with its plots filling and its frame budget shown,
// re-runs a parameter change from frame 0 and keeps it in the URL, and its downloads are valid
// files (the estimate and the map the engine's in Node); the pipelined playback never names a
// frame it has not drawn, and pauses, steps and holds the timeline's frame; a run that ended plays
// again after a change or Reset; RANSAC at work on a scene with outliers (from the URL); a bool
// of the filter (the recovery) through the URL; a healthy run says "trusted", one in trouble lists
// its warnings, says NOT TRUSTED and shades its frames. Screenshots go to out/screenshots/.
//
// Run from the repository root after scripts/build-pkg:  node tests/browser/run.test.mjs
// The last line is "N passed, M failed"; the exit status is 1 if any case failed. ONLY=regex runs
// only the cases whose name matches.

import { writeFile } from 'node:fs/promises';
import path from 'node:path';
import { wasm } from '../../www/worker/wasm-loader.js';
import { Run } from '../../www/worker/engine.js';
import { runInput } from '../../www/model/inputs.js';
import { defaultsFor, applyOverrides } from '../../www/model/params.js';
import {
  SHOTS, assert, problems, openPage, status, openUploads, download, dataLines, uploadText, engineFiles, room,
} from './lib.mjs';
import { TROUBLE, troubleTracks, troubleInput } from './files.mjs';
import { columnInk } from './layout.mjs';
import { suite } from './suite.mjs';

suite(async ({ check, browser, base }) => {
  const { roomText, roomSource, roomSim, roomSet } = room();

  await check('the page loads with no console error and no failed request', async () => {
    const page = await openPage(browser, `${base}/`);
    await page.waitForTimeout(500);
    assert(problems.length === 0, problems.join('; '));
    const s = await status(page);
    await page.close();
    assert(s.state === 'playing', `expected to open playing, state is ${s.state}`);
    return `opens playing the room, ${s.total} frames`;
  });

  await check('the default scene plays at 30 fps or more and its plots fill; the frame budget (filter and drawing ms a frame) is shown', async () => {
    const page = await openPage(browser, `${base}/`);
    await page.waitForTimeout(500); // as long as the page has played when the load is checked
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
    await page.close();
    const filterMs = Number(budget.filterMs);
    const drawMs = Number(budget.drawMs);
    assert(filterMs > 0 && filterMs < 1000 && drawMs > 0 && drawMs < 1000 && budget.text === `filter ${filterMs.toFixed(1)} ms · drawing ${drawMs.toFixed(1)} ms a frame`, `the frame budget: ${JSON.stringify(budget)}`);
    return `${b.frames} frames after 3 s; measured ${fps.toFixed(1)} frames/s, the page shows ${shown}; "${budget.text}"`;
  });

  await check('a parameter change re-runs from frame 0 and is in the URL; the URL reproduces it', async () => {
    const page = await openPage(browser, `${base}/`);
    const before = await status(page);
    const after = await page.evaluate(() => {
      const input = document.getElementById('p-filter-pixel_std');
      input.value = '2';
      input.dispatchEvent(new Event('change'));
      return { ...document.getElementById('status').dataset };
    });
    assert(after.run !== before.run, 'no new run');
    assert(after.frames === '0', `the new run starts at ${after.frames} frames, not 0`);
    const changedUrl = page.url();
    assert(new URL(changedUrl).searchParams.get('filter.pixel_std') === '2', `URL is ${changedUrl}`);
    await page.waitForTimeout(400);
    assert(Number((await status(page)).frames) > 0, 'the new run does not play');
    const other = await openPage(browser, changedUrl);
    const value = await other.inputValue('#p-filter-pixel_std');
    const changed = await other.evaluate(() => document.getElementById('p-filter-pixel_std').closest('.field').classList.contains('changed'));
    await other.close();
    await page.close();
    assert(value === '2', `the link opens with pixel_std ${value}`);
    assert(changed, 'the link\'s value is not marked as changed');
    return new URL(changedUrl).search;
  });

  await check('downloads: tracks, truth, estimate, map, report, PNG', async () => {
    // The room after a parameter change (pixel_std 2), as a visitor makes it.
    const page = await openPage(browser, `${base}/`);
    await page.evaluate(() => {
      const input = document.getElementById('p-filter-pixel_std');
      input.value = '2';
      input.dispatchEvent(new Event('change'));
    });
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
    await page.close();
    return `${frames} poses, ${mapLines.length} map points, report mean NIS/dof ${report.metrics.mean_nis.toFixed(3)}, PNG ${png.bytes.length} bytes`;
  });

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

  await check('the filter\'s recovery (a bool of the filter group) opens off from the URL, unmarks its group nothing, and back on leaves the URL', async () => {
    const healthy = await openPage(browser, `${base}/?source=room&filter.recovery=false`);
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
    const search = new URL(healthy.url()).search;
    await healthy.close();
    return `opened with filter.recovery=false unticked and marked; ticked: re-ran, out of the URL; unticked again: ${search}`;
  });

  await check('a healthy default run (the room) says "trusted" in its summary and shows no warning', async () => {
    // The room with its defaults (the recovery on), from a link.
    const healthy = await openPage(browser, `${base}/?source=room`);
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
      items: [...document.querySelectorAll('#health li')].map((li) => ({ kind: li.dataset.kind, frames: li.dataset.frames, text: li.querySelector('.health-message').textContent, links: [...li.querySelectorAll('.frame-link')].map((a) => Number(a.dataset.frame)) })),
      plots: Object.fromEntries([...document.querySelectorAll('.plot[data-points]')].map((p) => [p.id, { marks: p.dataset.marks ?? '', px: p.dataset.markPx ?? '', ticks: Number(p.dataset.ticks ?? 0), drawn: Boolean(p.querySelector('canvas')) }])),
    }));
    assert(got.state === 'done', `state ${got.state}`);
    assert(got.health === 'NOT TRUSTED' && got.box.trusted === 'false' && !got.box.hidden, `summary ${got.health}, box ${JSON.stringify(got.box)}`);
    assert(got.title.includes('NOT TRUSTED'), `title ${got.title}`);
    assert(got.badge, 'no "suspect" badge by the summary of a run that is not trusted');
    assert(JSON.stringify(got.items.map((i) => i.text)) === JSON.stringify(want.warnings.map((w) => w.message)), `the list ${JSON.stringify(got.items)} ≠ the engine's warnings ${JSON.stringify(want.warnings)}`);
    // Each warning's frames as links to them.
    assert(JSON.stringify(got.items.map((i) => i.links)) === JSON.stringify(want.warnings.map((w) => [...new Set(w.frames)])), `the frame links ${JSON.stringify(got.items.map((i) => i.links))}, the warnings' frames ${JSON.stringify(want.warnings.map((w) => w.frames))}`);
    // The frames shaded: those of every warning of a shaded kind the engine's health lists, in
    // its order: the blind stretch of the jumps and, when the windowed innovation tests raise
    // them, the stretch where the filter lost track (a window around the jumps) or was far
    // overconfident, and failures.
    const shadedKinds = ['blind', 'lost', 'overconfident', 'failed'];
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
});
