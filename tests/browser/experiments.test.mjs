// The page's Experiments tab in headless Chromium, each case on its own page: the golden sweep
// uploaded and run gives the native CSV (but for time_ms) and draws the χ² band of its per-frame
// NEES with the share inside it; a sweep built in the panel runs on one worker per core, its plot
// filling and clicks answered within 200 ms, and its link reproduces it; "saved as" only after
// Save JSON; Cancel stops a 200-run sweep and its workers (the partial CSV and Resume offered, the
// live run plays on); the shipped files that refer to others fetch them, and the errors of files
// it cannot read are shown inline, as text. Screenshots go to out/screenshots/.
//
// Run from the repository root after scripts/build-pkg:  node tests/browser/experiments.test.mjs
// The last line is "N passed, M failed"; the exit status is 1 if any case failed. ONLY=regex runs
// only the cases whose name matches.

import { readFile, writeFile } from 'node:fs/promises';
import path from 'node:path';
import { wasm } from '../../www/worker/wasm-loader.js';
import {
  ROOT, SHOTS, CLICK_LIMIT_MS, GOLDEN_EXPERIMENT, GOLDEN_SUMMARY, assert, openPage, status, download, recordClickLatencies, workersDownTo,
} from './lib.mjs';
import {
  csvDifference, nativeSweep, experimentState, experimentReady, setNumber, sampleExperiment, jsonBoxLatencies, openLab, uploadGolden, buildSweep,
  runExperiment,
} from './sweeps.mjs';
import { SCREENS, experimentsLayoutOf } from './layout.mjs';
import { suite } from './suite.mjs';

/** The fields of a tidy CSV line: the wasm's csvFields, which the page reads them with. */
const csvFields = (line) => wasm.csvFields(line);

suite(async ({ check, browser, base }) => {
  await check('Experiments: the golden sweep, uploaded and run in the page, gives the native CSV (but for time_ms)', async () => {
    const lab = await openPage(browser, `${base}/`);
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
    await lab.close();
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

  await check('Experiments: the per-frame position NEES of the golden sweep draws the χ² band of a 3-run mean (the pose NEES its 6-dof band), says the share of frames inside it as experimentAneesInBand gives it on the same runs, and the table counts the untrusted runs', async () => {
    // The golden sweep, uploaded and run in the page.
    const lab = await openLab(browser, `${base}/`);
    const ready = await uploadGolden(lab);
    const ran = await runExperiment(lab);
    assert(ready.runs === '6' && ran.state === 'done' && ran.done === 6, `the golden sweep: ${JSON.stringify(ready)}, then ${JSON.stringify(ran)}`);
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
    // The pose's NEES (6 dof): its own band, [χ²₀.₀₂₅(18), χ²₀.₉₇₅(18)] / 3 = [8.230746, 31.526379] / 3.
    await lab.selectOption('#exp-frame-column', 'nees_pose');
    await lab.waitForFunction(() => document.getElementById('exp-frames-anees').textContent.includes('pose NEES'), null, { timeout: 5000 });
    const pose = await lab.evaluate(() => ({ ...document.getElementById('exp-frames').dataset, caption: document.getElementById('exp-frames-anees').textContent }));
    const wantPose = wasm.experimentAneesInBand(runs.filter((r) => r.point === 0).map((r) => r.framesCsv), 'nees_pose');
    assert(wantPose.dof === 6 && Math.abs(wantPose.low - 8.230746 / 3) < 1e-5 && Math.abs(wantPose.high - 31.526379 / 3) < 1e-5 && Number(pose.aneesLow) === wantPose.low && Number(pose.aneesShare) === wantPose.share
      && pose.caption.includes('χ²₀.₀₂₅(18)'), `the pose NEES band: ${JSON.stringify(wantPose)}, the page ${JSON.stringify(pose)}`);
    shown.push(`pose NEES of point 0: ${(100 * wantPose.share).toFixed(0)} % inside [${wantPose.low.toFixed(3)}, ${wantPose.high.toFixed(3)}]`);
    // Another column: no band, no line, no attributes.
    await lab.selectOption('#exp-frame-column', 'position_error');
    const other = await lab.evaluate(() => ({ runs: document.getElementById('exp-frames').dataset.aneesRuns, caption: document.getElementById('exp-frames-anees').textContent, legend: document.querySelector('#exp-frames-area .u-legend')?.textContent ?? '' }));
    assert(other.runs === undefined && other.caption === '' && !other.legend.includes('95 % band'), `the position error: ${JSON.stringify(other)}`);
    // The table: an untrusted column with the CSV's count of trusted = false.
    // (Its heads as read: without the soft hyphens they may wrap at on a phone.)
    const table = await lab.evaluate(() => [...document.querySelectorAll('#exp-table table.exp-points tr')].map((tr) => [...tr.children].map((c) => c.textContent.replaceAll('\u00ad', ''))));
    await lab.close();
    const col = table[0].indexOf('untrusted');
    assert(col === table[0].length - 1 && table[0][col - 1] === 'diverged', `the table's header: ${table[0].join(' | ')}`);
    for (const point of [0, 1]) {
      const want = runs.filter((r) => r.point === point && csvFields(r.row)[trustedAt] === 'false').length;
      assert(table[1 + point][col] === String(want), `point ${point}: ${table[1 + point][col]} untrusted in the table, ${want} in the rows`);
    }
    return `${shown.join('; ')}; the table's untrusted: ${table.slice(1).map((r) => r[col]).join(', ')}`;
  });

  await check('Experiments: a sweep built in the panel runs in one worker per core, its plot fills as runs finish, clicks are answered within 200 ms, its CSV has 4 × 3 rows', async () => {
    const lab = await openLab(browser, `${base}/`);
    const cores = await lab.evaluate(() => navigator.hardwareConcurrency);
    const ready = await buildSweep(lab);
    assert(ready.state === 'ready' && ready.runs === '12', `built: ${JSON.stringify(ready)}`);
    const json = await lab.textContent('#exp-json');
    const spec = JSON.parse(json);
    assert(JSON.stringify(spec.grid) === '{"noise.pixel_std":[0.5,1,1.5,2]}' && spec.seeds === 3 && spec.scene === 'room', `the JSON shown: ${json}`);
    const builtUrl = lab.url();
    const q = new URL(builtUrl).searchParams;
    assert(q.get('tab') === 'experiments' && q.get('exp') === 'build' && q.get('exp.param') === 'noise.pixel_std' && q.get('exp.values') === '4' && q.get('exp.seeds') === '3', `URL ${builtUrl}`);
    const workersBefore = lab.workers().length;
    await recordClickLatencies(lab);
    await sampleExperiment(lab);
    const t0 = Date.now();
    await lab.click('#exp-run');
    await lab.waitForFunction(() => Number(document.getElementById('exp-figure').dataset.runs) >= 1, null, { timeout: 20000 });
    const workersDuring = lab.workers().length;
    const clicks = await jsonBoxLatencies(lab, 4);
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
    await lab.close();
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
    // The sweep built in the panel (not run): its link and its JSON.
    const lab = await openLab(browser, `${base}/`);
    const built = await buildSweep(lab);
    assert(built.runs === '12', `built: ${JSON.stringify(built)}`);
    const builtUrl = lab.url();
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
    await lab.close();
    assert(got.tab === 'experiments' && got.param === 'noise.pixel_std' && got.from === '0.5' && got.to === '2' && got.values === '4' && got.seeds === '3', `the link opens ${JSON.stringify(got)}`);
    assert(got.json === want && got.runs === '12', 'the link shows another experiment');
    return new URL(builtUrl).search;
  });

  await check('Experiments: the results of a built sweep fit at 390×844, 768×1024 and 1366×768: the table of the points inside its box (no cell cut, no sideways scroll in it or the page), its heads wrapping on a phone', async () => {
    const lab = await openLab(browser, `${base}/`);
    await buildSweep(lab);
    const ran = await runExperiment(lab);
    assert(ran.state === 'done' && ran.done === 12, `the sweep: ${JSON.stringify(ran)}`);
    const details = [];
    for (const screen of SCREENS) {
      await lab.setViewportSize(screen);
      await lab.waitForTimeout(400); // the figures rebuilt at the new width
      const got = await experimentsLayoutOf(lab);
      await lab.locator('#exp-table').screenshot({ path: path.join(SHOTS, `exp-table-${screen.width}.png`) });
      const at = `at ${screen.width} px`;
      assert(got.rows >= 5, `${at}: the table has ${got.rows} rows`);
      assert(got.cut.length === 0, `${at}: cells cut: ${got.cut.join(', ')}`);
      assert(got.table.scroll <= got.table.client + 0.5, `${at}: the table (${got.table.scroll} px) is wider than its box (${got.table.client} px): "${got.lastHead}" out of sight`);
      assert(got.page <= screen.width, `${at}: the page scrolls sideways (${got.page} px)`);
      details.push(`${screen.width} px: the table ${got.table.scroll} px in its ${got.table.client} px box, heads on ${got.headLines} line(s)`);
    }
    await lab.close();
    return details.join('; ');
  });

  await check('Experiments: "saved as …" only after Save JSON, and not once the experiment changed; a file that is not an experiment is told so in JSON\'s words', async () => {
    // The sweep built in the panel.
    const lab = await openLab(browser, `${base}/`);
    await buildSweep(lab);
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
    await lab.close();
    return `before: "${before.text.slice(0, 40)}…"; after Save JSON: "${after.text.slice(0, 50)}…"; after a change: "${changed.text.slice(0, 30)}…"; ${shown.map((e) => `"${e}"`).join(' | ')}`;
  });

  await check('Experiments: Cancel stops a second run (noise-levels.json, 200 runs) and its workers; the partial CSV and Resume are offered; the live run plays on', async () => {
    const lab = await openLab(browser, `${base}/`);
    await lab.check('#exp-mode-file');
    await lab.selectOption('#exp-file', 'noise-levels.json');
    const ready = await experimentReady(lab);
    assert(ready.state === 'ready' && ready.runs === '200', `noise-levels.json: ${JSON.stringify(ready)}`);
    // Before the run: the live run's Worker and the panel's checker (made by the first check).
    const workersBefore = lab.workers().length;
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
    await lab.close();
    return `cancelled at ${a.done} of 200 runs, answered in ${cancelMs} ms; workers back to ${workersBefore}; "${a.label}"; partial CSV of ${a.done} rows; the live run went on (${f0} → ${s.frames} frames)`;
  });

  await check('Experiments: the shipped s3-real.json and robustness.json fetch the files they refer to and run; uploaded, robustness.json names the files still needed', async () => {
    const lab = await openLab(browser, `${base}/`);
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
});
