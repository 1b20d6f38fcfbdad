// The compare mode in headless Chromium: two compare presets (inverse depth against XYZ on the
// corridor, RANSAC off against on with 10 % outliers and no gate on the room) played to the end at
// speed max — every plot draws both runs, the top, side and 3-D views both paths whole, and each
// run's numbers in the side-by-side table are `monoslam run`'s on the same tracks with that run's
// filter file (when target/release/monoslam is built: `cargo build --release`), the first run's
// downloaded trajectory too; and "Compare with…" in the panel, by its labels and the keyboard,
// starts a comparison of a choice, a number and a null (no gate), refuses a bad value, and Stop
// comparing ends it.
//
// Run from the repository root after scripts/build-pkg:  node tests/browser/compare.test.mjs
// The last line is "N passed, M failed"; the exit status is 1 if any case failed. ONLY=regex runs
// only the cases whose name matches.

import { readFile, writeFile, mkdir } from 'node:fs/promises';
import { existsSync } from 'node:fs';
import { spawnSync } from 'node:child_process';
import path from 'node:path';
import { PRESETS } from '../../www/model/presets.js';
import { parseCompare } from '../../www/model/compare.js';
import { defaultsFor, applyOverrides, fromQuery } from '../../www/model/params.js';
import { runInput } from '../../www/model/inputs.js';
import { wasm } from '../../www/worker/wasm-loader.js';
import { ROOT, SHOTS, NATIVE, assert, problems, openPage, status, download, nativeRun, numbersDifference } from './lib.mjs';
import { suite } from './suite.mjs';

/** What the page shows of a comparison played to its end: the bar's labels, each plot's series
 * (its legend as shown, data-series, data-points-by-run), the views' paths, the table's columns
 * (by row key: [first, second]) and difference. */
const comparisonOf = (page) => page.evaluate(() => ({
  labels: document.getElementById('compare-bar').dataset.labels.split('|'),
  total: Number(document.getElementById('status').dataset.total),
  plots: [...document.querySelectorAll('#plots .plot:not(.summary)')].map((b) => ({
    id: b.id, series: b.dataset.series, byRun: b.dataset.pointsByRun,
    legend: [...b.querySelectorAll('.u-legend .u-series')].filter((e) => getComputedStyle(e).display !== 'none').map((e) => e.textContent.trim()),
  })),
  paths: Object.fromEntries(['top-view', 'side-view', 'view-3d'].map((id) => [id, document.getElementById(id).dataset.paths])),
  table: Object.fromEntries([...document.querySelectorAll('#compare-summary tbody tr')].map((tr) => [tr.dataset.key, [...tr.querySelectorAll('td:not(.difference)')].map((td) => td.textContent)])),
  difference: Object.fromEntries([...document.querySelectorAll('#compare-summary tbody tr')].map((tr) => [tr.dataset.key, tr.querySelector('td.difference')?.textContent ?? null])),
}));

/** A built-in scene as the page's source menu has it. */
function exampleSource(key) {
  const text = wasm.exampleScene(key);
  return { kind: 'example', key, name: `${key}.json`, text, file: JSON.parse(text) };
}

/**
 * `monoslam run` of a preset's two runs, as the page makes them: the preset's scene with its
 * parameters simulated by `monoslam simulate`, then run from the truth with each run's filter
 * file (the first run's parameters, and them with the compare pair applied). [{tum, metrics}]
 * per run, or null without the native build.
 */
async function nativeRuns(preset) {
  if (!existsSync(NATIVE)) return null;
  const q = fromQuery(preset.query);
  const source = exampleSource(q.source);
  const params = applyOverrides(defaultsFor(source.file, { isScene: true, hasTruth: true }), q.overrides);
  const second = applyOverrides(params, parseCompare(q.extra.compare).overrides);
  const dir = path.join(ROOT, 'out', 'compare-native', preset.id);
  await mkdir(dir, { recursive: true });
  const file = (name) => path.join(dir, name);
  const first = runInput(source, params);
  await writeFile(file('scene.json'), first.sceneJson);
  const sim = spawnSync(NATIVE, ['simulate', file('scene.json'), '--tracks', file('tracks.txt'), '--truth', file('truth.tum'), '--truth-points', file('points.txt')], { encoding: 'utf8', timeout: 60000 });
  if (sim.status !== 0) throw new Error(`monoslam simulate: ${sim.stderr}`);
  const out = [];
  for (const [i, p] of [params, second].entries()) {
    const input = runInput(source, p);
    assert(input.sceneJson === first.sceneJson, 'the two runs\' scenes differ: not the same tracks');
    await writeFile(file(`filter-${i}.json`), input.filterJson);
    const args = [file('tracks.txt'), '--config', file('scene.json'), '--filter', file(`filter-${i}.json`), '--truth', file('truth.tum'), '--truth-points', file('points.txt'), '--report', file(`report-${i}.json`)];
    if (p.initFromTruth) args.push('--init-from-truth');
    const run = await nativeRun(args, path.join(dir, `run-${i}`));
    out.push({ tum: run.tum, metrics: JSON.parse(await readFile(file(`report-${i}.json`), 'utf8')).metrics });
  }
  return out;
}

/** A run's report metrics as the side-by-side table writes them (live-view.js compareRows). */
function tableOfReport(m) {
  const sig = (v) => String(Number(v.toPrecision(3)));
  const count = (v) => v.toLocaleString('en-US');
  return {
    frames: String(m.frames),
    reprojection: `${m.reprojection_rms.toFixed(3)} px`,
    nis: m.mean_nis.toFixed(3),
    rejected: count(m.rejected),
    'rejected-by': `${count(m.rejected_by_gate)} / ${count(m.rejected_by_ransac)} / ${count(m.rejected - m.rejected_by_gate - m.rejected_by_ransac)}`,
    nees: sig(m.mean_nees),
    scale: `${m.scale.toFixed(3)} ± ${(100 * m.scale_std).toPrecision(2)} %`,
    'scale-2sigma': `${Math.round(100 * m.scale_in_2sigma)} %`,
    'ate-sim3': `${(100 * m.ate_rmse_sim3 / m.trajectory_length).toFixed(2)} %`,
    'ate-raw': `${m.ate_rmse.toFixed(3)} m`,
  };
}

suite(async ({ check, browser, base }) => {
  for (const [id, labels] of [['inverse-depth-vs-xyz', ['inverse depth', 'XYZ']], ['ransac-vs-none', ['no RANSAC', '1-point RANSAC']]]) {
    await check(`the compare preset ${id}, played to the end at max: every plot draws both runs (${labels.join(' and ')}), the top, side and 3-D views both paths whole, and each run's numbers in the table are monoslam run's on the same tracks with its filter file (the first run's trajectory download too)`, async () => {
      const before = problems.length;
      const preset = PRESETS.find((p) => p.id === id);
      assert(preset && new URLSearchParams(preset.query).has('compare'), `the preset ${id}: ${JSON.stringify(preset)}`);
      const page = await openPage(browser, `${base}/`);
      await page.selectOption('#speed', 'max');
      const run = (await status(page)).run;
      const t0 = Date.now();
      await page.click(`#preset-list a[data-preset="${id}"]`);
      await page.waitForFunction((r) => { const d = document.getElementById('status').dataset; return d.run !== r && d.state === 'done' && d.frames === d.total && document.querySelector('#compare-summary tr[data-key=frames]'); }, run, { timeout: 120000 });
      await page.waitForTimeout(300); // the last draw
      const seconds = (Date.now() - t0) / 1000;
      const got = await comparisonOf(page);
      const estimate = (await download(page, 'dl-trajectory')).bytes.toString();
      await page.screenshot({ path: path.join(SHOTS, `compare-${id}.png`), fullPage: true });
      await page.close();
      const n = got.total;
      assert(got.labels.join('|') === labels.join('|'), `the runs' labels ${got.labels}`);
      // Every plot: both runs in its legend (a series named by each run's label), drawn to the
      // end (each run's first series with a point at every frame but the first's, where the
      // update's numbers are not yet there).
      const plotErrors = [];
      for (const p of got.plots) {
        const byRun = (p.byRun ?? '').split(',').map(Number);
        const named = labels.map((label) => p.legend.filter((s) => s === label || s.startsWith(`${label} `) || s.endsWith(`, ${label}`)).length);
        if (named.some((k) => k === 0) || named[0] !== named[1] || p.legend.join('|') !== p.series) plotErrors.push(`${p.id}: legend ${p.legend.join('|')} (series ${p.series})`);
        if (!(byRun.length === 2 && byRun[0] === byRun[1] && byRun[0] >= n - 1)) plotErrors.push(`${p.id}: points by run ${p.byRun} of ${n} frames`);
      }
      assert(got.plots.length >= 6 && plotErrors.length === 0, `${got.plots.length} plots: ${plotErrors.join(' | ')}`);
      // The map views and the 3-D view: both paths, every frame's pose.
      assert(Object.values(got.paths).every((v) => v === `${n},${n}`), `the views' paths ${JSON.stringify(got.paths)} (${n} frames)`);
      // Each run's numbers: monoslam run's report on the same tracks, as the table writes them.
      const native = await nativeRuns(preset);
      let said = 'no target/release/monoslam: the CLI not compared';
      if (native !== null) {
        const wrong = [];
        native.forEach(({ metrics }, i) => {
          for (const [key, value] of Object.entries(tableOfReport(metrics))) if (got.table[key]?.[i] !== value) wrong.push(`${got.labels[i]} ${key}: the page ${got.table[key]?.[i]}, monoslam run ${value}`);
        });
        assert(wrong.length === 0, `the table against monoslam run: ${wrong.join(' | ')}`);
        const d = numbersDifference(estimate, native[0].tum, 0);
        assert(d === null, `the first run's trajectory download against monoslam run's: ${d}`);
        said = `each run's ${Object.keys(tableOfReport(native[0].metrics)).length} numbers are monoslam run's (NEES ${native.map((r) => r.metrics.mean_nees.toFixed(2)).join(' and ')}, map RMSE after Sim(3) ${native.map((r) => r.metrics.map_rmse_sim3.toFixed(3)).join(' and ')} m), the first's trajectory exactly`;
      }
      assert(problems.length === before, problems.slice(before).join('; '));
      return `${n} + ${n} frames in ${seconds.toFixed(1)} s; ${got.plots.length} plots with both runs (${got.plots.map((p) => p.id.replace('plot-', '')).join(', ')}); paths ${got.paths['top-view']} in the top, side and 3-D views; ${said}`;
    });
  }

  await check('"Compare with…" in the panel: a choice (initialization: XYZ), a number typed and sent with Enter (σ_a 0.5), a null (no gate), each from its labelled control, start a comparison into the URL, the bar and the table; a bad value is refused in words and nothing restarts; Stop comparing ends it', async () => {
    const before = problems.length;
    const page = await openPage(browser, `${base}/?source=room`);
    await page.selectOption('#speed', 'max');
    // Each control is named by its label (the accessible name), the button by its text.
    const names = await page.evaluate(() => ['compare-param', 'compare-value', 'compare-null'].map((id) => [...(document.getElementById(id)?.labels ?? [])].map((l) => l.textContent).join('')));
    const legend = await page.evaluate(() => document.querySelector('#compare-form legend').textContent);
    assert(names[0] === 'parameter' && names[1] === 'value' && legend === 'Compare with…' && await page.getByRole('button', { name: 'Compare', exact: true }).count() === 1, `the controls' names ${JSON.stringify(names)}, legend ${legend}`);
    const shown = async () => page.evaluate(() => ({
      url: new URLSearchParams(location.search).get('compare'), bar: document.getElementById('compare-bar').hidden ? null : document.getElementById('compare-bar').dataset.labels,
      heads: [...document.querySelectorAll('#compare-summary thead th[data-run]')].map((th) => th.textContent), comparing: document.getElementById('compare-form').dataset.comparing,
      error: document.getElementById('compare-error').hidden ? null : document.getElementById('compare-error').textContent, run: document.getElementById('status').dataset.run,
    }));
    const started = async (run) => {
      await page.waitForFunction((r) => { const d = document.getElementById('status').dataset; return d.run !== r && document.querySelector('#compare-summary tr[data-key=frames]'); }, run, { timeout: 30000 });
      return shown();
    };
    // A choice: its menu offers the other value first.
    await page.selectOption('#compare-param', 'filter.initialization');
    const offered = await page.inputValue('#compare-value');
    let run = (await status(page)).run;
    await page.click('#compare-start');
    const xyz = await started(run);
    assert(offered === 'xyz' && xyz.url === 'filter.initialization:xyz' && xyz.bar === 'inverse depth|XYZ' && xyz.heads.join('|') === 'inverse depth|XYZ' && xyz.comparing === 'true', `initialization: offered ${offered}; ${JSON.stringify(xyz)}`);
    // A number, by the keyboard: a bad one refused (no restart), then 0.5 and Enter.
    await page.selectOption('#compare-param', 'filter.linear_accel_std');
    await page.fill('#compare-value', 'fast');
    await page.press('#compare-value', 'Enter');
    await page.waitForTimeout(300);
    const bad = await shown();
    assert(bad.error === 'compare: filter.linear_accel_std: expected a number, found "fast"' && bad.run === xyz.run && bad.url === xyz.url, `a bad value: ${JSON.stringify(bad)}`);
    await page.fill('#compare-value', '0.5');
    run = bad.run;
    await page.press('#compare-value', 'Enter');
    const slow = await started(run);
    assert(slow.url === 'filter.linear_accel_std:0.5' && slow.bar === 'σ_a 0.3|σ_a 0.5' && slow.error === null, `σ_a 0.5: ${JSON.stringify(slow)}`);
    // A null: the gate's "no gate", a checkbox that disables the box.
    await page.selectOption('#compare-param', 'filter.gate_chi2');
    const nullLabel = await page.evaluate(() => ({ text: document.getElementById('compare-null-label').textContent, shown: !document.getElementById('compare-null-row').hidden }));
    await page.check('#compare-null');
    const disabled = await page.isDisabled('#compare-value');
    run = slow.run;
    await page.click('#compare-start');
    const gate = await started(run);
    assert(nullLabel.text === 'no gate' && nullLabel.shown && disabled && gate.url === 'filter.gate_chi2:null' && gate.bar.endsWith('|gate_chi2 null'), `no gate: ${JSON.stringify(nullLabel)}, disabled ${disabled}; ${JSON.stringify(gate)}`);
    // Stop comparing: one run, the form says so.
    await page.click('#compare-stop');
    await page.waitForFunction(() => document.getElementById('compare-bar').hidden && !document.getElementById('compare-summary'));
    const stopped = await shown();
    await page.close();
    assert(stopped.url === null && stopped.comparing === 'false', `after Stop comparing: ${JSON.stringify(stopped)}`);
    assert(problems.length === before, problems.slice(before).join('; '));
    return `${xyz.bar}, then "${bad.error}", then ${slow.bar}, then ${gate.bar}; stopped`;
  });
});
