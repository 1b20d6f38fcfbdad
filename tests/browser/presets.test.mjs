// The page's presets in headless Chromium, each case on its own page: each runs from one click (a
// link: the page's URL becomes its query) and plays; each one's sentence quotes the numbers its
// run gives, played to the end, and what it teaches holds; the s3 preset fetches the real tracks
// (no upload) and runs them to a straight path; the compare preset (standard EKF vs OC-EKF) plays
// both runs together, overlays their plots and paths, quotes the page's numbers, and Stop
// comparing goes back to one. Screenshots go to out/screenshots/.
//
// Run from the repository root after scripts/build-pkg:  node tests/browser/presets.test.mjs
// The last line is "N passed, M failed"; the exit status is 1 if any case failed. ONLY=regex runs
// only the cases whose name matches.

import { readFile } from 'node:fs/promises';
import path from 'node:path';
import { PRESETS } from '../../www/model/presets.js';
import { wasm } from '../../www/worker/wasm-loader.js';
import { ROOT, SHOTS, assert, problems, openPage, status, summaryOf, download, dataLines } from './lib.mjs';
import { canvasPixels } from './layout.mjs';
import { suite } from './suite.mjs';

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

/** The presets that compare two runs (a `compare` pair). */
const COMPARED = PRESETS.filter((p) => new URLSearchParams(p.query).has('compare'));

suite(async ({ check, browser, base }) => {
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
    // Runs `start` (a click or a navigation) to its last frame; the summary table's rows, and
    // the health box's warnings under `warnings`.
    const toEnd = async (start) => {
      const run = (await status(page)).run;
      await start();
      await page.waitForFunction((r) => { const d = document.getElementById('status').dataset; return d.run !== r && d.state === 'done' && d.frames === d.total; }, run, { timeout: 120000 });
      await page.waitForTimeout(300); // the last summary
      const warnings = await page.evaluate(() => [...document.querySelectorAll('#health li')].map((li) => li.textContent));
      const box = await page.evaluate(() => ({
        hidden: document.getElementById('health').hidden,
        truth: [...document.querySelectorAll('#health .health-truth')].map((p) => ({ nees: p.dataset.nees, text: p.textContent, help: p.querySelector('a[data-help]')?.dataset.help ?? null })),
        which: document.querySelector('#health li[data-kind=inconsistent] .health-which')?.textContent ?? null,
      }));
      return { ...(await summaryOf(page)), warnings, box };
    };
    const rows = {};
    for (const preset of PRESETS) {
      if (preset.id === 's3' || COMPARED.includes(preset)) continue; // their own checks, below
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
    const nis2 = (r) => num(r, 'mean NIS / dof over all frames (1 if consistent)').toFixed(2);
    const nees = (r) => r['mean NEES (3 if consistent)'];
    const sim3 = (r) => r['… after the best Sim(3) alignment (the shape)'].match(/· ([\d.]+ %) of/)[1];
    const scale = (r) => r['… the alignment\'s scale (truth m per estimate unit)'];
    const thousands = (v) => Math.round(Number(v)).toLocaleString('en-US');
    const row0 = (v) => v ?? '';
    const r = rows;
    const raw2 = (r) => parseFloat(r['position error RMS (raw)']).toFixed(2);
    const byKind = (r) => r['… by the gate / RANSAC / unpredictable'].split(' / ').map(Number);
    const quotes = {
      'noise-free': [`Sim(3) ATE ${sim3(r['noise-free'])}`, `scale drifts by ${(100 * Math.abs(1 - Number(scale(r['noise-free'])))).toFixed(1)} %`, `mean NEES of ${nees(r['noise-free'])},`,
        `inside its band on ${r['noise-free']['NEES inside its 95 % band']} of frames`,
        `Its NIS/dof is ${r['noise-free']['mean NIS / dof over all frames (1 if consistent)']}, not 1 (inside its band on ${r['noise-free']['NIS / dof inside its 95 % band']} of frames)`,
        `about a ${Math.sqrt(num(r['noise-free'], 'mean NIS / dof over all frames (1 if consistent)')) < 0.15 ? 'tenth' : '(not a tenth)'} of the σ`],
      'sigma-1': [`reprojection RMS ${rms2(r['sigma-1'])} px`, `NIS/dof ${nis2(r['sigma-1'])}`, `mean NEES ${nees(r['sigma-1'])}, inside the band on ${r['sigma-1']['NEES inside its 95 % band']} of frames`,
        `Sim(3) ATE ${sim3(r['sigma-1'])} of its length against ${sim3(r['noise-free'])} noise-free`, `Sim(3) scale ${scale(r['sigma-1'])}`],
      fig6: [`(${rms2(r.fig6)} px, ${Math.round(50 * num(r.fig6, 'reprojection RMS'))} %)`, `position error of ${raw2(r.fig6)} m RMS against ${raw2(r['sigma-1'])} m`,
        `Sim(3) scale is ${scale(r.fig6)} against ${scale(r['sigma-1'])}`, `error is ${sim3(r.fig6)} of the path against ${sim3(r['sigma-1'])}`,
        `mean NEES ${nees(r.fig6)}, inside the band on ${r.fig6['NEES inside its 95 % band']} of frames`],
      'wrong-focal': [`reprojection RMS ${rms2(r['wrong-focal'])} px against ${rms2(other.sample)}`, `NEES in the thousands (${thousands(nees(r['wrong-focal']))})`,
        ...(r['wrong-focal'].warnings.join(' ').match(/NIS\/dof [\d.]+|\d+ standard deviations/g) ?? ['(no overconfidence warning)'])],
      'outliers-gate': [`${thousands(r['outliers-gate']['rejected observations'])} in all`],
      'outliers-ransac': [],
      'no-gate': [`reprojection RMS ${Math.round(num(r['no-gate'], 'reprojection RMS'))} px`],
      'fast-motion': [`Sim(3) ATE ${sim3(r['fast-motion'])}`, `${thousands(r['fast-motion']['rejected observations'])} observations rejected, all by 1-point RANSAC`,
        `${thousands(other.slow['rejected observations'])} observations rejected (${thousands(byKind(other.slow)[0])} by the gate)`, `${other.slow['frames with no measurement (shaded)']} blind frames`,
        `recoveries in ${other.slow['frames with recoveries (ticks at the foot)']} frames`, `Sim(3) ATE ${sim3(other.slow)}, NOT TRUSTED`],
    };
    const missing = [];
    for (const [id, qs] of Object.entries(quotes)) {
      const teaches = PRESETS.find((p) => p.id === id).teaches;
      for (const q of qs) if (!teaches.includes(q)) missing.push(`${id}: "${q}"`);
    }
    assert(Object.keys(quotes).length === PRESETS.length - 1 - COMPARED.length, `quotes for ${Object.keys(quotes)}`);
    assert(missing.length === 0, `the sentences do not say ${missing.join(' | ')} (the page shows ${JSON.stringify(rows)}; ${JSON.stringify(other)})`);
    // The lessons: noise-free under a third of the 3 of a consistent filter (P too cautious),
    // σ = 1 inside the band and above the noise-free run's; the wrong focal length in the
    // thousands, and not trusted (its late windows fail the overconfidence test); the gate and RANSAC each keep the outliers out and hold the
    // path, without either the run is lost; the fast flight holds and, with σ = 0.5, is not trusted.
    const health = (row) => row.health;
    assert(Number(nees(r['noise-free'])) < 3 / 3 && Number(nees(r['sigma-1'])) > Number(nees(r['noise-free'])) && Number(nees(r['sigma-1'])) > 0.22 && Number(nees(r['sigma-1'])) < 9.35, `NEES noise-free ${nees(r['noise-free'])}, σ = 1 ${nees(r['sigma-1'])}`);
    // Noise-free: R = 1 px against perfect pixels, so the NIS/dof far under 1 and never in its band.
    assert(num(r['noise-free'], 'mean NIS / dof over all frames (1 if consistent)') < 0.05 && r['noise-free']['NIS / dof inside its 95 % band'] === '0 %', `noise-free NIS/dof ${r['noise-free']['mean NIS / dof over all frames (1 if consistent)']}, in band ${r['noise-free']['NIS / dof inside its 95 % band']}`);
    // Fig. 6: a larger raw error than σ = 1's, most of it scale (the aligned error far smaller), and P covering it.
    assert(parseFloat(r.fig6['position error RMS (raw)']) > 2 * parseFloat(r['sigma-1']['position error RMS (raw)']) && Math.abs(Number(scale(r.fig6)) - 1) > Math.abs(Number(scale(r['sigma-1'])) - 1)
      && parseFloat(r.fig6['… after the best Sim(3) alignment (the shape)']) < 0.5 * parseFloat(r.fig6['position error RMS (raw)']) && Number(nees(r.fig6)) < 9.35, `fig6 ${JSON.stringify(r.fig6)}; σ = 1 ${JSON.stringify(r['sigma-1'])}`);
    const fast = byKind(r['fast-motion']);
    assert(fast[0] === 0 && fast[1] === Number(r['fast-motion']['rejected observations']) && byKind(other.slow)[0] > byKind(other.slow)[1], `fast motion's rejections ${fast}; with σ = 0.5 ${byKind(other.slow)}`);
    assert(health(r['wrong-focal']) === 'NOT TRUSTED' && Number(nees(r['wrong-focal'])) >= 1000, `wrong focal: ${health(r['wrong-focal'])}, NEES ${nees(r['wrong-focal'])}`);
    const [gate, ransac] = [r['outliers-gate'], r['outliers-ransac']].map((row) => row['… by the gate / RANSAC / unpredictable'].split(' / ').map(Number));
    assert(health(r['outliers-gate']) === 'trusted' && gate[0] === Number(r['outliers-gate']['rejected observations']) && gate[1] === 0 && parseFloat(sim3(r['outliers-gate'])) < 0.5, `the gate alone: ${health(r['outliers-gate'])}, ${gate}, Sim(3) ${sim3(r['outliers-gate'])}`);
    assert(health(r['outliers-ransac']) === 'trusted' && ransac[0] === 0 && ransac[1] > 0 && parseFloat(sim3(r['outliers-ransac'])) < 0.5, `RANSAC alone: ${health(r['outliers-ransac'])}, ${ransac}, Sim(3) ${sim3(r['outliers-ransac'])}`);
    assert(health(r['no-gate']) === 'NOT TRUSTED' && num(r['no-gate'], 'reprojection RMS') > 100, `no gate: ${health(r['no-gate'])}, RMS ${r['no-gate']['reprojection RMS']}`);
    assert(health(r['fast-motion']) === 'trusted' && health(other.slow) === 'NOT TRUSTED' && Number(other.slow['frames with no measurement (shaded)']) > 0 && Number(other.slow['frames with recoveries (ticks at the foot)']) > 0, `fast motion: ${health(r['fast-motion'])}; with σ = 0.5 ${JSON.stringify(other.slow)}`);
    // The health box says what the truth says when the NEES is out of its band (its mean outside
    // the library's χ²₃ band, or inside it on under half the frames), with the table's numbers,
    // that the health is judged from the innovations alone, and a link to the help's why; not
    // when it is inside. A run-wide NIS warning says which frames its mean is over, beside the
    // summary's mean over all frames.
    const [low3, high3] = wasm.chi2Band(3).map((v) => v.toFixed(2));
    for (const [id, row] of Object.entries(r)) {
      const mean = Number(nees(row));
      const out = mean > Number(high3) || mean < Number(low3) || parseFloat(row['NEES inside its 95 % band']) < 50;
      const t = row.box.truth;
      if (!out) {
        assert(t.length === 0 && !row['… against the truth (NEES)'], `${id}: NEES ${mean} in its band, yet the box says ${JSON.stringify(t)}`);
        continue;
      }
      const says = `mean NEES ${nees(row)}, ${mean > Number(high3) ? 'above' : 'inside'} its 95 % band [${low3}, ${high3}], inside it on ${row['NEES inside its 95 % band']} of frames`;
      assert(t.length === 1 && t[0].nees === 'over' && t[0].text.includes(says) && t[0].text.includes('judged from the innovations alone') && t[0].help === 'help-nees' && !row.box.hidden
        && row['… against the truth (NEES)'] === `over-confident — mean NEES ${nees(row)} ${mean > Number(high3) ? `above [${low3}, ${high3}]` : `inside [${low3}, ${high3}] on only ${row['NEES inside its 95 % band']} of frames`} (above the plots)`, `${id}: NEES ${mean} out of its band: the box ${JSON.stringify(row.box)}, the row ${row['… against the truth (NEES)']}`);
    }
    assert(r['sigma-1'].box.hidden && r['wrong-focal'].box.truth.length === 1 && r['no-gate'].box.truth.length === 1, `the boxes: σ = 1 ${JSON.stringify(r['sigma-1'].box)}, wrong focal ${JSON.stringify(r['wrong-focal'].box)}`);
    const nisAll = r['no-gate']['mean NIS / dof over all frames (1 if consistent)'];
    assert(r['no-gate'].warnings.some((w) => /^the mean NIS\/dof is [\d.]+ /.test(w)) && row0(r['no-gate'].box.which).includes(`summary's mean NIS/dof, ${nisAll}, is over all frames`) && row0(r['no-gate'].box.which).includes('leaves out the start'),
      `no gate: the NIS warning's note ${r['no-gate'].box.which} (the summary's ${nisAll})`);
    assert(problems.length === before, problems.slice(before).join('; '));
    return Object.entries(quotes).map(([id, qs]) => `${id}: ${qs.length ? qs.join(', ') : health(r[id])}`).join('; ');
  });

  await check('a preset changed keeps its note, names what differs and links back (fast motion with σ_a = σ_α = 0.5, as its note advises); far from every preset: "Your own settings"', async () => {
    const before = problems.length;
    const preset = PRESETS.find((p) => p.id === 'fast-motion');
    const page = await openPage(browser, `${base}/`);
    const note = () => page.evaluate(() => { const n = document.getElementById('preset-note'); return { preset: n.dataset.preset, changes: n.dataset.changes, text: n.textContent, back: n.querySelector('a[data-preset]')?.getAttribute('href') ?? null, current: document.querySelector('#preset-list a[aria-current=true]')?.dataset.preset ?? null, url: location.search }; });
    let run = (await status(page)).run;
    await page.click(`#preset-list a[data-preset="${preset.id}"]`);
    await page.waitForFunction((r) => document.getElementById('status').dataset.run !== r, run);
    const exact = await note();
    // Its advice: both process noises to 0.5, typed in the panel (the last box's change comes
    // again on its blur, when the link back is pressed: the note must not be made again under it).
    for (const id of ['p-filter-linear_accel_std', 'p-filter-angular_accel_std']) {
      run = (await status(page)).run;
      await page.fill(`#${id}`, '0.5');
      await page.dispatchEvent(`#${id}`, 'change');
      await page.waitForFunction((r) => document.getElementById('status').dataset.run !== r, run);
    }
    const changed = await note();
    assert(exact.preset === preset.id && exact.changes === '0' && exact.text === `${preset.title}: ${preset.teaches}` && exact.current === preset.id && exact.back === null, `the preset itself: ${JSON.stringify(exact)}`);
    assert(new URLSearchParams(changed.url).get('filter.linear_accel_std') === '0.5' && new URLSearchParams(changed.url).get('filter.angular_accel_std') === '0.5', `the URL after the change: ${changed.url}`);
    assert(changed.preset === preset.id && changed.changes === '2' && changed.text.startsWith(`${preset.title}, changed: σ_a = 0.5, σ_α = 0.5.`) && changed.text.includes(preset.teaches) && changed.back === `?${preset.query}` && changed.current === null,
      `the note with σ_a = σ_α = 0.5: ${JSON.stringify(changed)}`);
    // The link back: the preset again, its note alone.
    run = (await status(page)).run;
    await page.click('#preset-note a[data-preset]');
    await page.waitForFunction((r) => document.getElementById('status').dataset.run !== r, run);
    const back = await note();
    const pairs = (q) => [...new URLSearchParams(q)].map(([k, v]) => `${k}=${v}`).sort().join('&');
    assert(pairs(back.url) === pairs(preset.query) && back.preset === preset.id && back.changes === '0' && back.current === preset.id, `after the link back: ${JSON.stringify(back)}`);
    // Far from every preset (five changes on the room): the learner's own settings.
    await page.goto(`${base}/?source=room&filter.pixel_std=2&filter.linear_accel_std=3&filter.angular_accel_std=3&filter.max_features=50&noise.seed=7`);
    await page.waitForFunction(() => ['playing', 'paused', 'done'].includes(document.getElementById('status').dataset.state));
    const own = await note();
    assert(own.preset === '' && own.text.startsWith('Your own settings') && own.back === null, `five changes on the room: ${JSON.stringify(own)}`);
    // One change on the room: the σ = 1 preset (the room's defaults) with it.
    await page.goto(`${base}/?source=room&filter.pixel_std=2`);
    await page.waitForFunction(() => ['playing', 'paused', 'done'].includes(document.getElementById('status').dataset.state));
    const one = await note();
    await page.close();
    assert(one.preset === 'sigma-1' && one.text.startsWith('σ = 1 px (Fig. 3), changed: measurement σ = 2.'), `one change on the room: ${JSON.stringify(one)}`);
    assert(problems.length === before, problems.slice(before).join('; '));
    return `"${changed.text.slice(0, 80)}…" with a link back to ${changed.back}; back: the preset's own note; five changes: "${own.text.slice(0, 18)}…"; one change on the room: "${one.text.slice(0, 48)}…"`;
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
    return `720 frames in ${seconds.toFixed(1)} s at max speed, fetched into the upload slots; reprojection RMS ${rms} px (${rows['mean NIS / dof over all frames (1 if consistent)']} NIS/dof); path ${line.extent.toFixed(2)} long along its axis, ${line.rms.toFixed(3)} RMS (${(100 * line.rms / line.extent).toFixed(1)} %), ${line.max.toFixed(3)} max off its straight line`;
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
        table: Object.fromEntries([...document.querySelectorAll('#compare-summary tbody tr')].map((tr) => [tr.dataset.key, [...tr.querySelectorAll('td:not(.difference)')].map((td) => td.textContent)])),
        heads: [...document.querySelectorAll('#compare-summary thead th[data-run]')].map((th) => th.textContent),
        frames: document.getElementById('status').dataset.frames,
      };
    });
    const view3d = await canvasPixels(page, 'view-3d');
    const truthNotes = await page.evaluate(() => [...document.querySelectorAll('#health .health-truth')].map((p) => ({ run: p.dataset.run, nees: p.dataset.nees, text: p.textContent })));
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
    // The health box: the standard EKF over-confident against the truth (its NEES the table's), the OC-EKF not named.
    assert(truthNotes.length === 1 && truthNotes[0].run === 'standard EKF' && truthNotes[0].nees === 'over' && truthNotes[0].text.startsWith('standard EKF: against the truth, the filter is over-confident')
      && Number(Number(truthNotes[0].text.match(/mean NEES ([\d.]+),/)?.[1]).toPrecision(3)) === Number(t.nees[0]), `the health box's truth notes ${JSON.stringify(truthNotes)} (the table's NEES ${t.nees})`);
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
    const after = await page.evaluate(() => { const n = document.getElementById('preset-note'); return { url: location.search, note: n.dataset.preset, changes: n.dataset.changes, text: n.textContent, legend3d: document.getElementById('view-3d-legend').dataset.labels }; });
    // The first run alone: the standard EKF the preset pins (no preset is that run alone, so the
    // note is the preset's, "without the comparison"), its NEES the first column's.
    await page.waitForFunction(() => document.getElementById('status').dataset.state === 'done', null, { timeout: 90000 });
    await page.waitForTimeout(300);
    const first = await summaryOf(page);
    await page.close();
    const q = new URLSearchParams(after.url);
    assert(!q.has('compare') && q.get('source') === 'V102' && q.get('filter.linearization') === 'standard' && after.legend3d === 'true path|estimate', `after Stop comparing: ${JSON.stringify(after)}`);
    assert(after.note === preset.id && after.changes === '1' && after.text.startsWith(`${preset.title}, changed: without the comparison.`) && after.text.includes(preset.teaches), `the note after Stop comparing: ${JSON.stringify(after)}`);
    assert(Number(first['mean NEES (3 if consistent)']).toPrecision(3) === Number(nees0).toPrecision(3), `after Stop comparing the run's NEES is ${first['mean NEES (3 if consistent)']}, the standard EKF's in the comparison ${nees0}`);
    assert(problems.length === before, problems.slice(before).join('; '));
    return `600 + 600 frames in ${seconds.toFixed(1)} s at max speed; mean NEES ${nees0} vs ${nees1} (inside the band ${band0} vs ${band1}), scale ${t.scale.join(' vs ')}, truth in its 2σ ${in0} vs ${in1}, Sim(3) ${ate0} % vs ${ate1} %; the OC-EKF alone gives ${one['mean NEES (3 if consistent)']}; 3-D paths ${got.paths}`;
  });
  await check('the compare presets (inverse depth vs XYZ, RANSAC on/off with outliers, Q too small, Q too large): each plays both runs to the end, names them, its sentence quotes the side-by-side table, what it teaches holds, and the difference column is the second run\'s number against the first\'s', async () => {
    const before = problems.length;
    const ids = ['inverse-depth-vs-xyz', 'ransac-vs-none', 'q-small', 'q-large'];
    assert(ids.every((id) => COMPARED.some((p) => p.id === id)), `the compare presets: ${COMPARED.map((p) => p.id)}`);
    const page = await openPage(browser, `${base}/`);
    await page.selectOption('#speed', 'max');
    const got = {};
    for (const id of ids) {
      const run = (await status(page)).run;
      await page.click(`#preset-list a[data-preset="${id}"]`);
      await page.waitForFunction((r) => { const d = document.getElementById('status').dataset; return d.run !== r && d.state === 'done' && d.frames === d.total && document.querySelector('#compare-summary tr[data-key=frames]'); }, run, { timeout: 120000 });
      await page.waitForTimeout(300); // the last summary
      got[id] = await page.evaluate(() => ({
        heads: [...document.querySelectorAll('#compare-summary thead th')].map((th) => th.textContent),
        bar: document.getElementById('compare-bar').dataset.labels,
        table: Object.fromEntries([...document.querySelectorAll('#compare-summary tbody tr')].map((tr) => [tr.dataset.key, [...tr.querySelectorAll('td:not(.difference)')].map((td) => td.textContent)])),
        diff: Object.fromEntries([...document.querySelectorAll('#compare-summary tbody tr')].map((tr) => [tr.dataset.key, tr.querySelector('td.difference')?.textContent ?? null])),
        total: document.getElementById('status').dataset.total,
      }));
    }
    await page.close();
    const labels = {
      'inverse-depth-vs-xyz': 'inverse depth|XYZ', 'ransac-vs-none': 'no RANSAC|1-point RANSAC',
      'q-small': 'σ_a 0.3, σ_α 0.1|σ_a 0.01, σ_α 0.01', 'q-large': 'σ_a 0.3, σ_α 0.1|σ_a 8, σ_α 8',
    };
    for (const id of ids) {
      const g = got[id];
      assert(g.bar === labels[id] && g.heads.join('|') === `|${labels[id]}|difference`, `${id}: the bar ${g.bar}, the table's heads ${g.heads}`);
      assert(g.table.frames.join() === `${g.total},${g.total}`, `${id}: frames ${g.table.frames} of ${g.total}`);
    }
    // The difference column, from the two columns' numbers: second − first of the shown numbers,
    // exactly (signed, U+2212 for minus; percentages in points), or second ÷ first (×) within
    // the rounding of the shown numbers (the column divides the Runner's unrounded ones).
    const signed = (t) => Number(t.replace('−', '-').replace(/^\+/, '').replace(/,/g, '').replace(/ (px|pp)$/, ''));
    const lead = (t) => Number(t.replace(/,/g, '').match(/^-?[\d.]+(e[-+]?\d+)?/)[0]);
    const diffErrors = [];
    for (const id of ids) {
      const { table: t, diff: d } = got[id];
      const expectDelta = (key, a, b, digits) => { if (Math.abs(signed(d[key]) - (b - a)) > 1e-9 * Math.max(1, Math.abs(b - a))) diffErrors.push(`${id} ${key}: ${d[key]} for ${t[key]}`); };
      const expectRatio = (key) => {
        const [a, b] = t[key].map(lead);
        const r = Number(d[key].replace('×', ''));
        // Each shown number rounded to its last digit: the ratio of the shown ones within that.
        const digits = (v) => (v.split(/[^\d.]/)[0].split('.')[1] ?? '').length;
        const [ea, eb] = t[key].map((v) => 0.5 * 10 ** -digits(v.replace(/,/g, '')));
        const lo = (b - eb) / (a + ea);
        const hi = (b + eb) / (a - ea);
        if (!(d[key].startsWith('×') && r >= lo * 0.995 && r <= hi * 1.005)) diffErrors.push(`${id} ${key}: ${d[key]} for ${t[key]} (${lo}–${hi})`);
      };
      if (d.health !== (t.health[0] === t.health[1] ? 'same' : 'differs')) diffErrors.push(`${id} health: ${d.health} for ${t.health}`);
      expectDelta('frames', ...t.frames.map(Number), 0);
      expectDelta('reprojection', ...t.reprojection.map(lead), 3);
      expectDelta('rejected', ...t.rejected.map(lead), 0);
      const [gate, ransac] = t['rejected-by'].map((v) => v.split(' / ').map((x) => Number(x.replace(/,/g, ''))));
      if (d['rejected-by'] !== gate.map((v, i) => { const x = ransac[i] - v; return `${x > 0 ? '+' : x < 0 ? '−' : ''}${Math.abs(x).toLocaleString('en-US')}`; }).join(' / ')) diffErrors.push(`${id} rejected-by: ${d['rejected-by']} for ${t['rejected-by']}`);
      for (const key of ['nees-band', 'scale-2sigma']) expectDelta(key, ...t[key].map(lead), 0);
      expectDelta('scale', ...t.scale.map(lead), 3);
      for (const key of ['nis', 'nees', 'ate-sim3', 'ate-raw']) expectRatio(key);
    }
    assert(diffErrors.length === 0, `the difference column: ${diffErrors.join(' | ')}`);
    // The sentences quote the table.
    const T = (id) => got[id].table;
    const D = (id) => got[id].diff;
    const [x0, x1] = ['inverse-depth-vs-xyz'].map(T)[0].nees;
    const thousands = (v) => Math.round(Number(v)).toLocaleString('en-US');
    const ate = (id, i) => T(id)['ate-sim3'][i];
    const byKind = (id, i) => T(id)['rejected-by'][i].split(' / ');
    const quotes = {
      'inverse-depth-vs-xyz': [`(${byKind('inverse-depth-vs-xyz', 1)[2]} observations unpredictable)`, `Sim(3) ATE ${ate('inverse-depth-vs-xyz', 1)} against ${ate('inverse-depth-vs-xyz', 0)}, ${D('inverse-depth-vs-xyz')['ate-sim3']};`,
        `scale ${T('inverse-depth-vs-xyz').scale[1].split(' ±')[0]} against ${T('inverse-depth-vs-xyz').scale[0].split(' ±')[0]})`, `mean NEES ${x1} against ${x0} (${T('inverse-depth-vs-xyz')['nees-band'][1]} of frames inside the band against ${T('inverse-depth-vs-xyz')['nees-band'][0]})`,
        `reprojection RMS ${T('inverse-depth-vs-xyz').reprojection[1]} against ${T('inverse-depth-vs-xyz').reprojection[0]}, ${T('inverse-depth-vs-xyz').health[1]})`],
      'ransac-vs-none': [`reprojection RMS ${T('ransac-vs-none').reprojection[0]}, mean NEES ${T('ransac-vs-none').nees[0]}, ${T('ransac-vs-none').health[0]})`, `RANSAC rejects ${byKind('ransac-vs-none', 1)[1]} observations`,
        `reprojection RMS ${T('ransac-vs-none').reprojection[1]}, mean NEES ${T('ransac-vs-none').nees[1]}, Sim(3) ATE ${ate('ransac-vs-none', 1)})`],
      'q-small': [`rejects ${byKind('q-small', 1)[0]} observations at the gate`, `${Number(D('q-small')['ate-sim3'].replace('×', ''))} times worse (Sim(3) ATE ${ate('q-small', 1)} against ${ate('q-small', 0)})`,
        `mean NEES ${thousands(T('q-small').nees[1])} against ${T('q-small').nees[0]}`, `2σ on ${T('q-small')['scale-2sigma'][1]} of frames`,
        `NIS/dof ${T('q-small').nis[1]} against ${T('q-small').nis[0]}, reprojection RMS ${T('q-small').reprojection[1]} against ${T('q-small').reprojection[0]}, ${T('q-small').health[1]})`],
      'q-large': [`reprojection RMS ${T('q-large').reprojection[1]} against ${T('q-large').reprojection[0]}`, `mean NEES ${T('q-large').nees[1]}, the truth inside its scale's 2σ on ${T('q-large')['scale-2sigma'][1]} of frames`,
        `the scale ${T('q-large').scale[1]} against ${T('q-large').scale[0]}`, `the raw position error ${T('q-large')['ate-raw'][1]} against ${T('q-large')['ate-raw'][0]}`, `Sim(3) ATE ${ate('q-large', 1)} against ${ate('q-large', 0)}.`],
    };
    const missing = [];
    for (const [id, qs] of Object.entries(quotes)) for (const q of qs) if (!PRESETS.find((p) => p.id === id).teaches.includes(q)) missing.push(`${id}: "${q}"`);
    assert(missing.length === 0, `the sentences do not say ${missing.join(' | ')} (the page shows ${JSON.stringify(got)})`);
    // What they teach holds. XYZ: far worse and over-confident, inverse depth consistent.
    const n = (id, key, i) => lead(T(id)[key][i]);
    assert(n('inverse-depth-vs-xyz', 'nees', 0) < 9.35 && n('inverse-depth-vs-xyz', 'nees', 1) > 100 && n('inverse-depth-vs-xyz', 'ate-sim3', 1) > 10 * n('inverse-depth-vs-xyz', 'ate-sim3', 0)
      && T('inverse-depth-vs-xyz').health.join() === 'trusted,NOT TRUSTED' && Number(byKind('inverse-depth-vs-xyz', 1)[2]) > 0, `inverse depth vs XYZ: ${JSON.stringify(T('inverse-depth-vs-xyz'))}`);
    // RANSAC: without it (and no gate) lost; with it every rejection its own and the run consistent.
    assert(T('ransac-vs-none').health.join() === 'NOT TRUSTED,trusted' && n('ransac-vs-none', 'reprojection', 0) > 100 && n('ransac-vs-none', 'reprojection', 1) < 1.5
      && Number(byKind('ransac-vs-none', 1)[1].replace(/,/g, '')) === n('ransac-vs-none', 'rejected', 1) && n('ransac-vs-none', 'nees', 1) < 9.35, `RANSAC on/off: ${JSON.stringify(T('ransac-vs-none'))}`);
    // Q too small: over-confident and not trusted; too large: honest but the scale's σ and the raw error far larger.
    assert(T('q-small').health.join() === 'trusted,NOT TRUSTED' && n('q-small', 'nees', 1) > 1000 && n('q-small', 'nees', 0) < 9.35, `Q too small: ${JSON.stringify(T('q-small'))}`);
    const sigma = (i) => Number(T('q-large').scale[i].match(/± ([\d.e+]+) %/)[1]);
    assert(T('q-large').health.join() === 'trusted,trusted' && n('q-large', 'nees', 1) < 9.35 && sigma(1) > 5 * sigma(0) && n('q-large', 'ate-raw', 1) > 3 * n('q-large', 'ate-raw', 0)
      && T('q-large')['scale-2sigma'][1] === '100 %', `Q too large: ${JSON.stringify(T('q-large'))}`);
    assert(problems.length === before, problems.slice(before).join('; '));
    return ids.map((id) => `${id}: NEES ${T(id).nees.join(' vs ')} (${D(id).nees}), Sim(3) ${T(id)['ate-sim3'].join(' vs ')} (${D(id)['ate-sim3']}), ${T(id).health.join(' / ')}`).join('; ');
  });
});
