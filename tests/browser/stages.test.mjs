// "Inside a step" in headless Chromium: "Next stage" walks every stage of one frame of the room
// and of the s3 tracks, each stage's drawing (the robot's-eye, top and side views) differing from
// the one before, "Previous stage" and the keys going back and on; the numbers shown are the
// library's: the page's stage texts equal those made in Node from the wasm Runner's own trace of
// the same frame (stepTracksTraced, after the same frames untraced), whose estimate equals an
// untraced run's and whose update's NIS is that estimate's; after the last stage the frame is
// the run's (one more frame drawn, the same NIS/dof in the caption). Screenshots of a stage at
// 1366 and 390 px go to out/screenshots/ (docs/page.md shows them).
//
// Run from the repository root after scripts/build-pkg:  node tests/browser/stages.test.mjs
// The last line is "N passed, M failed"; ONLY=regex runs only the matching cases.

import path from 'node:path';
import { wasm } from '../../www/worker/wasm-loader.js';
import { Run } from '../../www/worker/engine.js';
import { stageText } from '../../www/model/stages.js';
import { SHOTS, assert, problems, openPage, room } from './lib.mjs';
import { suite } from './suite.mjs';

/** What the page shows of its stage: the data attributes, the title, the numbers' pairs, and a
 * fingerprint of each view's pixels. */
function shown(page) {
  return page.evaluate(() => {
    const box = document.getElementById('stages');
    const pairs = [...document.querySelectorAll('#stage-numbers dt')].map((dt) => [dt.textContent, dt.nextElementSibling.textContent]);
    const views = ['camera-view', 'top-view', 'side-view'].map((id) => document.getElementById(id).toDataURL());
    return {
      frame: Number(box.dataset.frame), stage: box.dataset.stage, index: Number(box.dataset.index), count: Number(box.dataset.count),
      title: document.getElementById('stage-title').textContent, numbers: pairs, views,
      feature: Number(document.getElementById('stage-feature').value), frames: Number(document.getElementById('status').dataset.frames),
      caption: document.getElementById('camera-view').dataset.caption,
    };
  });
}

/** Clicks `button` (or presses `key`) and waits for the stage shown to change. */
async function advance(page, { button = '#stage-next', key = null } = {}) {
  const before = await page.evaluate(() => `${document.getElementById('stages').dataset.frame}/${document.getElementById('stages').dataset.index}/${document.getElementById('stages').dataset.stage}`);
  if (key) await page.keyboard.press(key);
  else await page.click(button);
  await page.waitForFunction((b) => {
    const d = document.getElementById('stages').dataset;
    return d.stage !== '' && `${d.frame}/${d.index}/${d.stage}` !== b;
  }, before, { timeout: 30000 });
  await page.waitForTimeout(150); // the redraw after the stage is set
  return shown(page);
}

/** Walks every stage of the next frame; returns what was shown at each. */
async function walkFrame(page) {
  const first = await advance(page);
  assert(first.index === 0 && first.stage === 'prediction', `the first stage shown: ${first.index} ${first.stage}`);
  const stages = [first];
  while (stages.length < first.count) stages.push(await advance(page));
  for (let k = 1; k < stages.length; k++) {
    const [a, b] = [stages[k - 1], stages[k]];
    assert(b.frame === first.frame && b.index === k, `stage ${k}: frame ${b.frame}, index ${b.index}`);
    assert(b.views.some((v, i) => v !== a.views[i]), `stage ${k} (${b.stage}) is drawn as stage ${k - 1} (${a.stage}) was`);
  }
  // At the map stage (the last), the new features' rays in the 3-D view, one each (it is drawn
  // once in sight).
  const map = stages.at(-1);
  await page.locator('#view-3d').scrollIntoViewIfNeeded();
  await page.evaluate(() => window.dispatchEvent(new Event('resize')));
  const fresh = Number(Object.fromEntries(map.numbers)['new features']);
  await page.waitForFunction((n) => Number(document.getElementById('view-3d').dataset.rays) === n, fresh, { timeout: 5000 }).catch(() => {});
  const rays = await page.evaluate(() => Number(document.getElementById('view-3d').dataset.rays ?? -1));
  assert(map.stage === 'map' && rays === fresh, `stage ${map.stage}: ${rays} rays in the 3-D view, ${fresh} new features`);
  return stages;
}

suite(async ({ check, browser, base }) => {
  await check('the room: "Next stage" walks every stage of a frame, each drawn differently, with the numbers of the wasm Runner\'s own trace of that frame; back and on by button and key; past the last stage the frame is the run\'s', async () => {
    const before = problems.length;
    const page = await openPage(browser, `${base}/?source=room`);
    await page.waitForFunction(() => Number(document.getElementById('status').dataset.frames) >= 40, null, { timeout: 60000 });
    const stages = await walkFrame(page);
    const frame = stages[0].frame;
    const framesBefore = stages[0].frames;
    assert(frame === framesBefore, `the stages are of frame ${frame}, with ${framesBefore} frames drawn (frames 0…${framesBefore - 1})`);
    // The same frame in Node: the page's engine over the same tracks, untraced up to it, then
    // traced; and untraced throughout.
    const { roomSet, roomRunInput } = room();
    const traced = new Run(wasm, roomSet, roomRunInput);
    const plain = new Run(wasm, roomSet, roomRunInput);
    let mine;
    let theirs;
    try {
      for (let i = 0; i < frame; i++) {
        traced.step();
        plain.step();
      }
      mine = traced.step(true);
      theirs = plain.step();
    } finally {
      traced.free();
      plain.free();
    }
    assert(mine.trace.frame === frame && JSON.stringify(mine.estimate) === JSON.stringify(theirs.estimate), 'the traced step is not the untraced one');
    assert(mine.trace.stages.length === stages.length, `${stages.length} stages shown, the trace has ${mine.trace.stages.length}`);
    const feature = stages[0].feature;
    stages.forEach((s, k) => {
      const want = stageText(mine.trace, k, feature);
      assert(s.stage === want.key && s.title.endsWith(want.title), `stage ${k}: "${s.title}" (${s.stage}), the trace's ${want.key}`);
      assert(JSON.stringify(s.numbers) === JSON.stringify(want.numbers), `stage ${k} (${s.stage}) shows ${JSON.stringify(s.numbers)}, the trace ${JSON.stringify(want.numbers)}`);
    });
    const update = mine.trace.stages.find((s) => s.detail.stage === 'update').detail;
    assert(Math.abs(update.nis - theirs.estimate.nis) <= 1e-9 * theirs.estimate.nis && update.features.length === theirs.estimate.measured, `the update's NIS ${update.nis} of ${update.features.length}, the estimate's ${theirs.estimate.nis} of ${theirs.estimate.measured}`);
    const followed = theirs.estimate.measurements.find((m) => m.feature === feature);
    const predicted = stages[1].numbers.find(([label]) => label.startsWith('z (feature'));
    assert(followed && predicted && predicted[1] === `(${followed.observed.map((v) => v.toPrecision(5)).join(', ')}) px`, `feature ${feature}: shown ${predicted}, observed ${followed?.observed}`);
    // Back one stage: the drawing of that stage again; the . and , keys.
    const back = await advance(page, { button: '#stage-prev' });
    assert(back.index === stages.length - 2 && back.views.every((v, i) => v === stages[stages.length - 2].views[i]), `back: stage ${back.index}, drawn as it was: ${back.views.every((v, i) => v === stages[stages.length - 2].views[i])}`);
    const key = await advance(page, { key: '.' });
    assert(key.index === stages.length - 1, `the . key: stage ${key.index}`);
    const comma = await advance(page, { key: ',' });
    assert(comma.index === stages.length - 2, `the , key: stage ${comma.index}`);
    await advance(page, { key: '.' });
    // Past the last stage: the frame goes into the run and the next frame's first stage is shown.
    const next = await advance(page);
    assert(next.frame === frame + 1 && next.index === 0 && next.frames === framesBefore + 1, `after the last stage: frame ${next.frame} stage ${next.index}, ${next.frames} frames drawn`);
    const nisPerDof = (theirs.estimate.nis / (2 * theirs.estimate.measured)).toFixed(2);
    // Step: the frame of the stages shown becomes the run's, nothing skipped.
    await page.click('#step');
    await page.waitForFunction((n) => Number(document.getElementById('status').dataset.frames) === n, framesBefore + 2, { timeout: 10000 });
    const after = await shown(page);
    assert(after.stage === '' && /^frame \d+ /.test(after.caption), `after Step: stage "${after.stage}", caption "${after.caption}"`);
    await page.close();
    assert(problems.length === before, problems.slice(before).join('; '));
    return `frame ${frame}: ${stages.map((s) => s.stage).join(' → ')}, each drawn anew; numbers as the wasm trace's (update NIS ${update.nis.toFixed(2)} of ${update.features.length} = the estimate's, NIS/dof ${nisPerDof}); back, keys; past the last stage frame ${next.frame}'s prediction with ${next.frames} frames drawn; Step applied it`;
  });

  await check('a feature\'s life: picked by a click on its observation (or its map point in the top view), its conversion frame and rejections the estimates\'; the state\'s layout and heat map; the σ plot beside the error', async () => {
    const before = problems.length;
    const page = await openPage(browser, `${base}/?source=room`);
    await page.selectOption('#speed', 'max');
    await page.waitForFunction(() => document.getElementById('status').dataset.state === 'done', null, { timeout: 60000 });
    // The page's run in Node: every frame's estimate.
    const { roomSet, roomRunInput } = room();
    const run = new Run(wasm, roomSet, roomRunInput);
    const estimates = [];
    try {
      for (let s = run.step(); s; s = run.step()) estimates.push(s.estimate);
    } finally {
      run.free();
    }
    const last = estimates.at(-1);
    // A feature converted to XYZ during the run and still in the map: click its observation.
    const converted = last.map.find((p) => p.kind === 'xyz' && p.firstFrame > 0 && last.measurements.some((m) => m.feature === p.id && m.status === 'accepted'));
    const seen = last.measurements.find((m) => m.feature === converted.id);
    const at = await page.evaluate(([u, v]) => {
      const c = document.getElementById('camera-view');
      const r = c.getBoundingClientRect();
      return [r.left + c.imageRect.x + u * c.imageRect.scale, r.top + c.imageRect.y + v * c.imageRect.scale];
    }, seen.observed);
    await page.mouse.click(at[0], at[1]);
    await page.waitForFunction((id) => document.getElementById('feature-plots').dataset.feature === String(id), converted.id, { timeout: 10000 });
    const got = await page.evaluate(() => ({
      picked: Number(document.getElementById('feature-pick').value), conversion: document.getElementById('feature-plots').dataset.conversion,
      rejected: Number(document.getElementById('feature-plots').dataset.rejected), summary: document.getElementById('feature-summary').textContent,
      plots: [...document.querySelectorAll('#feature-plots .feature-plot')].map((p) => p.dataset.series),
    }));
    const conversionFrame = estimates.find((e, i) => i > 0 && e.map.find((p) => p.id === converted.id)?.kind === 'xyz' && estimates[i - 1].map.find((p) => p.id === converted.id)?.kind === 'inverse_depth')?.frame;
    const rejected = estimates.filter((e) => ['rejected_by_gate', 'rejected_by_ransac'].includes(e.measurements.find((m) => m.feature === converted.id)?.status)).length;
    assert(got.picked === converted.id && Number(got.conversion) === conversionFrame && got.rejected === rejected, `picked ${got.picked} (clicked ${converted.id}); conversion at ${got.conversion}, the estimates' ${conversionFrame}; rejected ${got.rejected}, the estimates' ${rejected}`);
    assert(got.plots.length === 3 && got.summary.includes(`converted to XYZ at frame ${conversionFrame}`), `plots ${JSON.stringify(got.plots)}; "${got.summary}"`);
    // Another feature, by a click on its map point in the top view (where the view draws it: its
    // own projection, the `data-pick` the view records for the tests).
    // A map point apart from the others (none drawn within 20 px), so that the click is its.
    const other = await page.evaluate((ids) => {
      const v = document.getElementById('top-view');
      const at = ids.map((id) => [id, v.pointAt(id)]).filter(([, p]) => p);
      const alone = at.find(([, p]) => at.every(([, q]) => q === p || Math.hypot(p[0] - q[0], p[1] - q[1]) > 20));
      return alone ? { id: alone[0], x: alone[1][0], y: alone[1][1] } : null;
    }, last.map.filter((p) => p.id !== converted.id).map((p) => p.id));
    assert(other, 'no map point in the top view apart from the others');
    const box = await page.locator('#top-view').boundingBox();
    await page.mouse.click(box.x + other.x, box.y + other.y);
    await page.waitForFunction((id) => document.getElementById('feature-plots').dataset.feature === String(id), other.id, { timeout: 10000 });
    // The state: its layout and a heat map of its size.
    await page.click('#state-show');
    await page.waitForFunction(() => !document.getElementById('state-heatmap').hidden, null, { timeout: 10000 });
    const state = await page.evaluate(() => ({ text: document.getElementById('state-layout').textContent, dim: Number(document.getElementById('state-heatmap').dataset.dim) }));
    const inverse = last.map.filter((p) => p.kind === 'inverse_depth').length;
    const dim = 13 + 6 * inverse + 3 * (last.map.length - inverse);
    assert(state.dim === dim && state.text.includes(`${dim} entries`) && state.text.includes(`6 × ${inverse} inverse-depth`), `the state: ${state.dim} (${state.text.slice(0, 90)}…), the estimate's map gives ${dim}`);
    const sigma = await page.evaluate(() => document.getElementById('plot-sigma')?.dataset.series);
    assert(sigma === 'error|σ from P|scale error |d̂ − d|', `the σ plot's series: ${sigma}`);
    await page.locator('#inspect').screenshot({ path: path.join(SHOTS, 'inspect-1366.png') });
    await page.close();
    assert(problems.length === before, problems.slice(before).join('; '));
    return `feature ${converted.id} picked by a click in the robot's-eye view, ${other.id} in the top view: ${converted.id} converted at frame ${conversionFrame}, ${rejected} rejected (the estimates'); the state ${dim} entries (${inverse} inverse depth); the σ plot's three lines`;
  });

  await check('the health box\'s frame numbers are links: the timeline goes to the frame', async () => {
    const before = problems.length;
    const page = await openPage(browser, `${base}/?source=room&corruption.outlier_fraction=0.1&filter.gate_chi2=null`);
    await page.selectOption('#speed', 'max');
    await page.waitForFunction(() => document.getElementById('status').dataset.state === 'done' && document.querySelector('#health .frame-link'), null, { timeout: 60000 });
    const link = await page.evaluate(() => {
      const a = document.querySelector('#health .frame-link');
      return { frame: Number(a.dataset.frame), text: a.textContent, name: a.closest('li').dataset.frames };
    });
    await page.click('#health .frame-link');
    await page.waitForFunction((f) => document.getElementById('timeline').dataset.frame === String(f), link.frame, { timeout: 10000 });
    const caption = await page.evaluate(() => document.getElementById('camera-view').dataset.caption);
    await page.close();
    assert(link.name.startsWith(`${link.frame}-`) && caption.startsWith(`frame ${link.frame} `), `the link "${link.text}" (warning of frames ${link.name}); the robot's-eye view: "${caption}"`);
    assert(problems.length === before, problems.slice(before).join('; '));
    return `"${link.text}" (frames ${link.name}): the timeline and the robot's-eye view at frame ${link.frame}`;
  });

  await check('10 % outliers with RANSAC: the stages show the hypotheses, the low-innovation update and the rescue', async () => {
    const before = problems.length;
    const page = await openPage(browser, `${base}/?source=room&corruption.outlier_fraction=0.1&filter.gate_chi2=null&ransac.enabled=true&ransac.joint_test=null`);
    await page.waitForFunction(() => Number(document.getElementById('status').dataset.frames) >= 30, null, { timeout: 60000 });
    const stages = await walkFrame(page);
    const kinds = stages.map((s) => s.stage);
    assert(kinds.join() === 'prediction,predicted,gate,ransac,low,rescue,map', `stages ${kinds.join()}`);
    const ransac = Object.fromEntries(stages[3].numbers);
    const rescue = Object.fromEntries(stages[5].numbers);
    assert(Number(ransac['hypotheses drawn']) >= 1 && Number(ransac['low-innovation inliers']) > 5, `RANSAC: ${JSON.stringify(ransac)}`);
    await page.close();
    assert(problems.length === before, problems.slice(before).join('; '));
    return `frame ${stages[0].frame}: ${kinds.join(' → ')}; ${ransac['hypotheses drawn']} hypotheses, ${ransac['low-innovation inliers']} low-innovation inliers, ${rescue.rescued} rescued, ${rescue['rejected by RANSAC']} rejected`;
  });

  await check('the s3 tracks: every stage of a frame, drawn differently; the update\'s count and NIS/dof are the frame\'s once applied; screenshots at 1366 and 390 px', async () => {
    const before = problems.length;
    const results = [];
    for (const viewport of [{ width: 1366, height: 900 }, { width: 390, height: 844 }]) {
      const page = await openPage(browser, `${base}/?source=s3`, { viewport });
      await page.waitForFunction(() => Number(document.getElementById('status').dataset.frames) >= 20, null, { timeout: 60000 });
      const stages = await walkFrame(page);
      const update = Object.fromEntries(stages.find((s) => s.stage === 'update').numbers);
      await page.locator('#stages').scrollIntoViewIfNeeded();
      await page.screenshot({ path: path.join(SHOTS, `stage-s3-${viewport.width}.png`) });
      await page.click('#step'); // the frame of the stages into the run
      await page.waitForFunction((n) => Number(document.getElementById('status').dataset.frames) === n, stages[0].frames + 1, { timeout: 10000 });
      await page.waitForTimeout(150);
      const caption = (await shown(page)).caption;
      const m = /^frame (\d+) · measured (\d+),.* NIS\/dof ([\d.]+)/.exec(caption ?? '');
      assert(m && Number(m[1]) === stages[0].frame && m[2] === update.measurements && m[3] === Number(update['NIS / dof']).toFixed(2), `${viewport.width} px: the caption "${caption}", the update stage ${JSON.stringify(update)}`);
      results.push(`${viewport.width} px: frame ${stages[0].frame}, ${stages.length} stages, ${update.measurements} measured, NIS/dof ${update['NIS / dof']}`);
      await page.close();
    }
    assert(problems.length === before, problems.slice(before).join('; '));
    return results.join('; ');
  });
});
