// The page's DOM-free parts in Node, against the wasm (no browser, no server): every module of
// www/model/ (it loads here, names no DOM, imports only its folder), its maths (the
// 2-σ ellipse, the covariance projection), the parameter panel's fields and defaults (the wasm
// filterSchema), the compare pair of the query, the engine its Worker runs (the CLI report's
// rows, summary, trajectory and map; runSlamTracks; the thinned series; the health of a run in
// trouble), a bool field through the query, the scene groups of the panel (wasm sceneSchema), and the
// Experiments panel's builder, run labels, CSV, bands, metrics (the golden sweep's CSV; the χ² band of
// an S-run average NEES, the CLI's) and address.
//
// Run from the repository root after scripts/build-pkg:  node tests/browser/model.test.mjs
// The last line is "N passed, M failed"; the exit status is 1 if any case failed. ONLY=regex runs
// only the cases whose name matches.

import { spawnSync } from 'node:child_process';
import { readFile, readdir } from 'node:fs/promises';
import { existsSync, rmSync } from 'node:fs';
import path from 'node:path';
import { pathToFileURL } from 'node:url';
import { wasm } from '../../www/worker/wasm-loader.js';
import { Run } from '../../www/worker/engine.js';
import { Series } from '../../www/model/series.js';
import { runInput } from '../../www/model/inputs.js';
import { defaultsFor, applyOverrides, initParams, toQuery, fromQuery, FILTER_DEFAULTS, RANSAC_DEFAULTS, GROUPS } from '../../www/model/params.js';
import { parseCompare, formatCompare, runLabels } from '../../www/model/compare.js';
import { PRESETS, MAX_CHANGES, presetMatch, presetOf, describeChange } from '../../www/model/presets.js';
import { ellipseFromCovariance, projectCovariance } from '../../www/model/geometry.js';
import {
  SHIPPED, buildExperiment, rangeValues, ExperimentResults, METRICS,
} from '../../www/model/experiment.js';
import { ROOT, PLAIN_CAMERA, GOLDEN_EXPERIMENT, GOLDEN_SUMMARY, NATIVE, assert, dataLines, room } from './lib.mjs';
import { TROUBLE, troubleTracks, troubleInput } from './files.mjs';
import { csvDifference } from './sweeps.mjs';
import { DEFAULT_METRIC, experimentQuery, readExperimentQuery } from '../../www/model/experiment-query.js';
import { suite } from './suite.mjs';

/** The fields of a tidy CSV line: the wasm's csvFields, which the page reads them with. */
const csvFields = (line) => wasm.csvFields(line);

suite(async ({ check }) => {
  // What the Worker does, in Node: simulate into a TrackSet, run, rows into the series.
  const { roomText, roomSource, roomInput, roomSim, roomSet, roomRunInput } = room();

  await check('geometry: 2-σ ellipse, covariance projection', () => {
    const close = (a, b) => Math.abs(a - b) < 1e-12;
    const e = ellipseFromCovariance(4, 0, 1, 2);
    assert(close(e.rx, 4) && close(e.ry, 2) && close(e.angle, 0), `diag(4, 1): ${JSON.stringify(e)}`);
    // [[2, 1], [1, 2]] has eigenvalues 3 and 1, the major axis at 45°.
    const r = ellipseFromCovariance(2, 1, 2, 1);
    assert(close(r.rx, Math.sqrt(3)) && close(r.ry, 1) && close(r.angle, Math.PI / 4), `[[2,1],[1,2]]: ${JSON.stringify(r)}`);
    const P = [[1, 0.5, 0.2], [0.5, 2, 0.3], [0.2, 0.3, 3]];
    const [a, b, d] = projectCovariance(P, [1, 0, 0], [0, 0, -1]);
    assert(a === 1 && b === -0.2 && d === 3, `projection onto (x, −z): ${[a, b, d]}`);
  });

  await check('every module of www/model/ loads in Node, names no DOM and imports only from www/model/', async () => {
    const dir = path.join(ROOT, 'www', 'model');
    const names = (await readdir(dir)).filter((f) => f.endsWith('.js')).sort();
    for (const name of names) {
      const text = await readFile(path.join(dir, name), 'utf8');
      const dom = text.match(/\b(document|window|HTMLElement|getContext|requestAnimationFrame|localStorage|querySelector)\b/);
      assert(!dom, `www/model/${name} names the DOM: ${dom?.[0]}`);
      const outside = [...text.matchAll(/^(?:import|export)\s[^'"`;=]*?\bfrom\s*['"]([^'"]+)['"]/gm)].map((m) => m[1]).filter((s) => !s.startsWith('./'));
      assert(outside.length === 0, `www/model/${name} imports from outside www/model/: ${outside.join(', ')}`);
      await import(pathToFileURL(path.join(dir, name)).href);
    }
    assert(names.length >= 10, `only ${names.length} modules in www/model/`);
    return `${names.length} modules: ${names.join(', ')}`;
  });

  await check('the parameter panel\'s filter fields and defaults are the library\'s (wasm filterSchema)', () => {
    const schema = wasm.filterSchema();
    initParams(wasm);
    const filter = GROUPS.find((g) => g.group === 'filter').fields;
    const ransac = GROUPS.find((g) => g.group === 'ransac').fields;
    const plain = schema.filter((f) => f.kind !== 'section');
    assert(JSON.stringify(filter.map((f) => f.key)) === JSON.stringify(plain.map((f) => f.key)), `filter fields ${filter.map((f) => f.key)}`);
    assert(ransac[0].key === 'enabled' && ransac.slice(1).map((f) => f.key).join() === 'threshold,probability,max_hypotheses,seed,joint_test', `RANSAC fields ${ransac.map((f) => f.key)}`);
    // The defaults are the ones the library fills in for a config without a filter section.
    const parsed = wasm.parseConfig(JSON.stringify({ camera: PLAIN_CAMERA }), 'plain.json');
    assert(parsed.pixelStd === FILTER_DEFAULTS.pixel_std && parsed.gateChi2 === FILTER_DEFAULTS.gate_chi2 && parsed.fps === FILTER_DEFAULTS.fps, `parseConfig ${JSON.stringify(parsed)}, defaults ${JSON.stringify(FILTER_DEFAULTS)}`);
    // RANSAC is on by default when the schema's default "ransac" is an object (null: off).
    const ransacDefault = schema.find((f) => f.key === 'ransac').default;
    assert(RANSAC_DEFAULTS.enabled === (ransacDefault !== null) && RANSAC_DEFAULTS.threshold === (ransacDefault?.threshold ?? null) && RANSAC_DEFAULTS.probability === 0.99, `RANSAC defaults ${JSON.stringify(RANSAC_DEFAULTS)}, the schema's ${JSON.stringify(ransacDefault)}`);
    const parsedRansac = wasm.effectiveFilter(JSON.stringify({ camera: PLAIN_CAMERA }), 'plain.json').ransac;
    assert((parsedRansac !== null) === RANSAC_DEFAULTS.enabled, `the library's default ransac ${JSON.stringify(parsedRansac)}, the panel's enabled ${RANSAC_DEFAULTS.enabled}`);
    const gate = filter.find((f) => f.key === 'gate_chi2');
    assert(gate.nullable === 'no gate' && gate.type === 'number', `gate_chi2 ${JSON.stringify(gate)}`);
    return `${filter.length} filter fields and ${ransac.length - 1} RANSAC fields from the schema; defaults as parseConfig's`;
  });

  await check('compare.js reads and writes the query\'s compare pair: filter and RANSAC parameters only (the tracks stay the same), labels by the values', () => {
    const ok = parseCompare('filter.linearization:observability_constrained;ransac.enabled:true');
    assert(ok.errors.length === 0 && JSON.stringify(ok.overrides) === JSON.stringify([{ group: 'filter', key: 'linearization', value: 'observability_constrained' }, { group: 'ransac', key: 'enabled', value: true }]), JSON.stringify(ok));
    assert(formatCompare(ok.overrides) === 'filter.linearization:observability_constrained;ransac.enabled:true' && formatCompare([]) === undefined, formatCompare(ok.overrides));
    const bad = parseCompare('noise.seed:3;filter.nope:1;filter.linearization:sideways;filter.pixel_std');
    assert(bad.overrides.length === 0 && bad.errors.length === 4 && bad.errors[0].includes('changes the tracks'), JSON.stringify(bad.errors));
    const params = { filter: { ...FILTER_DEFAULTS, linearization: 'standard' } };
    const labels = runLabels(params, parseCompare('filter.linearization:observability_constrained').overrides);
    const same = runLabels(params, parseCompare('filter.linearization:standard').overrides);
    const numeric = runLabels(params, parseCompare('filter.pixel_std:2').overrides);
    assert(labels.join('|') === 'standard EKF|OC-EKF' && same[1] === 'standard EKF (again)' && numeric.join('|') === `pixel_std ${FILTER_DEFAULTS.pixel_std}|pixel_std 2`, `${labels} / ${same} / ${numeric}`);
    return `${labels.join(' vs ')}; ${bad.errors.length} bad items reported`;
  });

  await check('the page\'s engine (the wasm Runner, in Node) gives the CLI report\'s rows, summary, trajectory and map', () => {
    const run = new Run(wasm, roomSet, roomRunInput);
    const series = new Series();
    const roomRows = [];
    const retired = [];
    for (let s = run.step(); s; s = run.step()) {
      series.push(s.row);
      roomRows.push(s.row);
      retired.push(...s.retired);
    }
    const m = run.summary();
    const tum = run.trajectoryTum();
    const mapText = run.mapText();
    const report = run.report();
    run.free();
    assert(run.error === null && report.per_frame.length === roomRows.length && series.frame.length === roomRows.length, 'frame counts differ');
    // The same engine: the rows are the report's lines, exactly.
    const [low, high] = wasm.chi2Band(3);
    report.per_frame.forEach((f, i) => {
      const r = roomRows[i];
      const pairs = [
        ['frame', f.frame, r.frame], ['nees', f.nees, r.nees], ['position_error', f.position_error, r.positionError],
        ['reprojection_rms', f.reprojection_rms, r.reprojectionRms], ['nis_dof', f.nis_dof, r.nisDof],
        ['nis / dof', f.nis === null ? null : f.nis / f.nis_dof, r.nisPerDof], ['features_in_state', f.features_in_state, r.featuresInState],
        ['measured', f.measured, r.measured], ['rejected', f.rejected, r.rejected], ['rejected_by_ransac', f.rejected_by_ransac, r.rejectedByRansac],
      ];
      for (const [key, want, got] of pairs) {
        const same = key === 'nis / dof' ? (want === null) === (got === null) && (want === null || Math.abs(want - got) <= 1e-12 * Math.abs(want)) : want === got;
        assert(same, `frame ${f.frame}: ${key} ${got}, the report's ${want}`);
      }
      assert(f.position.every((v, k) => v === r.position[k]), `frame ${f.frame}: position`);
      assert(r.neesLow === low && r.neesHigh === high, `frame ${f.frame}: NEES band [${r.neesLow}, ${r.neesHigh}], chi2Band(3) [${low}, ${high}]`);
      if (r.nisPerDof !== null) {
        const [a, b] = wasm.chi2Band(r.nisDof);
        assert(Math.abs(r.nisLow - a / r.nisDof) < 1e-12 && Math.abs(r.nisHigh - b / r.nisDof) < 1e-12, `frame ${f.frame}: NIS band`);
      }
    });
    const x = report.metrics;
    const close = (a, b) => Math.abs(a - b) <= 1e-12 * Math.max(Math.abs(b), 1);
    assert(m.frames === x.frames && close(m.reprojectionRms, x.reprojection_rms) && close(m.meanNisPerDof, x.mean_nis) && close(m.meanNees, x.mean_nees) && close(m.ateRaw, x.ate_rmse),
      `summary ${JSON.stringify(m)} against the report's metrics`);
    assert(m.rejected === x.rejected && m.rejectedByGate === x.rejected_by_gate && m.rejectedByRansac === x.rejected_by_ransac && m.error === null, 'rejection counts differ');
    // The trajectory file: the report's poses, one line per frame (TUM: t x y z qx qy qz qw).
    const poses = dataLines(tum).map((l) => l.split(' ').map(Number));
    assert(tum.startsWith('# ') && poses.length === report.per_frame.length, `trajectory: ${poses.length} poses`);
    report.per_frame.forEach((f, i) => {
      const p = poses[i];
      const want = [f.frame / roomInput.fps, ...f.position, f.rotation[1], f.rotation[2], f.rotation[3], f.rotation[0]];
      assert(want.every((v, k) => Math.abs(v - p[k]) <= 1e-12 * Math.max(Math.abs(v), 1)), `trajectory line ${i + 1}: ${p} ≠ ${want}`);
    });
    // The map file: `monoslam run --map-all`'s header, each feature once, the deleted ones too.
    const mapLines = dataLines(mapText);
    const ids = mapLines.map((l) => Number(l.split(' ')[0]));
    assert(mapText.split('\n')[0] === '# id x y z (world coordinates)', `map header ${mapText.split('\n')[0]}`);
    assert(new Set(ids).size === ids.length && retired.every((p) => !p.position || ids.includes(p.id)), 'map: an id twice, or a deleted feature missing');
    return `${roomRows.length} rows equal to the report's lines; summary equal to its metrics (reprojection RMS ${m.reprojectionRms.toFixed(4)} px); ${poses.length} poses, ${mapLines.length} map points (${retired.length} deleted)`;
  });

  await check('runSlamTracks (over a TrackSet) gives runSlam\'s report, with progress', () => {
    const options = { truthPoints: roomSim.truthPoints, initFromTruth: true, filter: roomInput.filterJson };
    const a = wasm.runSlam(roomSim.tracks, roomInput.configJson, roomSim.truthTum, options);
    const calls = [];
    const b = wasm.runSlamTracks(roomSet, roomInput.configJson, roomSim.truthTum, options, (done, total) => calls.push([done, total]));
    delete a.timing;
    delete b.timing;
    assert(JSON.stringify(a) === JSON.stringify(b), 'the reports differ');
    assert(calls.length === 100 && calls.at(-1)[0] === 300 && calls.at(-1)[1] === 300, `progress calls: ${calls.length}, last ${calls.at(-1)}`);
    return `same report; ${calls.length} progress calls`;
  });

  await check('the series thinned for long runs keeps every stride-th row', () => {
    // The room's rows, as the page's engine gives them.
    const roomRows = [];
    const run = new Run(wasm, roomSet, roomRunInput);
    for (let s = run.step(); s; s = run.step()) roomRows.push(s.row);
    run.free();
    const full = new Series();
    const thin = new Series(16);
    for (const r of roomRows) {
      full.push(r);
      thin.push(r);
    }
    assert(full.frame.length === roomRows.length && thin.rows === roomRows.length, `${full.frame.length} points of ${roomRows.length} rows`);
    assert(thin.frame.length <= 16 && thin.stride === 32, `${thin.frame.length} points, stride ${thin.stride}`);
    assert(thin.frame.every((f, i) => f === full.frame[i * thin.stride] && thin.nees[i] === full.nees[i * thin.stride]), 'thinned rows are not every stride-th');
    return `300 rows into ${thin.frame.length} points (every ${thin.stride}th)`;
  });

  await check('a bool field of the filter group (recovery) is in the panel and round-trips through the query', () => {
    const field = GROUPS.find((g) => g.group === 'filter').fields.find((f) => f.key === 'recovery');
    assert(field && field.type === 'bool' && FILTER_DEFAULTS.recovery === true, `recovery: ${JSON.stringify(field)}, default ${FILTER_DEFAULTS.recovery}`);
    const defaults = defaultsFor(roomSource.file, { isScene: true, hasTruth: true });
    const off = applyOverrides(defaults, [{ group: 'filter', key: 'recovery', value: false }]);
    const query = toQuery('room', off, defaults);
    assert(new URLSearchParams(query).get('filter.recovery') === 'false', `query ${query}`);
    const back = fromQuery(`?${query}`);
    assert(back.errors.length === 0 && JSON.stringify(back.overrides) === '[{"group":"filter","key":"recovery","value":false}]', `read back: ${JSON.stringify(back)}`);
    assert(!new URLSearchParams(toQuery('room', defaults, defaults)).has('filter.recovery'), 'the default is in the query');
    assert(JSON.parse(runInput(roomSource, off).filterJson).recovery === false, 'the run\'s filter does not get recovery false');
    assert(fromQuery('?filter.recovery=maybe').errors[0]?.includes('expected true or false'), 'a bad bool is not reported');
    return query;
  });

  await check('the run\'s health (wasm Runner.health, as the Worker sends it) is the report\'s; a run with a bad stretch is not trusted', () => {
    const run = new Run(wasm, roomSet, roomRunInput);
    while (run.step());
    const health = run.health();
    const report = run.report();
    run.free();
    assert(JSON.stringify(health) === JSON.stringify(report.health), `health ${JSON.stringify(health)} ≠ the report's ${JSON.stringify(report.health)}`);
    assert(health.trusted === true && health.warnings.length === 0 && health.blind_frames === 0, `the room: ${JSON.stringify(health)}`);
    const bad = troubleTracks(roomSim.tracks);
    const set = wasm.TrackSet.fromText(bad, 'jumps.txt');
    const r = new Run(wasm, set, troubleInput(roomText));
    let recoveries = 0;
    for (let s = r.step(); s; s = r.step()) recoveries += s.estimate.recoveries > 0 ? 1 : 0;
    const h = r.health();
    r.free();
    set.free();
    const blind = h.warnings.filter((w) => w.kind === 'blind');
    assert(!h.trusted && blind.length >= 1 && blind[0].frames[0] >= TROUBLE.from && blind[0].frames[1] < TROUBLE.to, `the jumps: ${JSON.stringify(h)}`);
    assert(h.recovery_frames === recoveries && recoveries > 0, `${h.recovery_frames} recovery frames in the health, ${recoveries} estimates with recoveries`);
    return `the room: trusted, no warning, equal to the report's health; observations jumping in frames ${TROUBLE.from}–${TROUBLE.to - 1}: NOT TRUSTED, "${blind[0].message.slice(0, 60)}…", ${recoveries} frames with recoveries`;
  });

  await check('experiments (DOM-free, in Node): the builder, the points, the CSV and the band statistics agree with the wasm', async () => {
    const built = buildExperiment({ scene: 'room', param: 'noise.pixel_std', from: 0.5, to: 2, values: 4, spacing: 'linear', seeds: 3 }, wasm.builtinScenes().map((s) => s.name));
    assert(JSON.stringify(built.spec.grid) === '{"noise.pixel_std":[0.5,1,1.5,2]}' && built.spec.seeds === 3, `built: ${JSON.stringify(built.spec)}`);
    assert(JSON.stringify(JSON.parse(built.text)) === JSON.stringify(built.spec), 'the JSON text is not the experiment');
    const log = rangeValues({ from: 0.25, to: 4, values: 5, spacing: 'log' });
    assert(JSON.stringify(log) === '[0.25,0.5,1,2,4]', `log values ${log}`);
    let refused = null;
    try {
      rangeValues({ from: 0, to: 1, values: 3, spacing: 'log' }, { path: 'outliers.fraction' });
    } catch (e) {
      refused = e.message;
    }
    assert(refused?.includes('log spacing'), `log spacing from 0: ${refused}`);
    const e = new wasm.Experiment(built.text);
    assert(e.runCount === 12 && e.pointCount === 4 && e.parameters().join() === 'noise.pixel_std', `wasm: ${e.runCount} runs`);
    e.free();
    // Every shipped file is listed; the points and seeds read back from each one's JSON are the
    // wasm's (its run labels).
    const files = (await readdir(path.join(ROOT, 'examples', 'experiments'))).filter((f) => f.endsWith('.json')).sort();
    assert(JSON.stringify(files) === JSON.stringify(SHIPPED.map((x) => x.file).sort()), `examples/experiments/ has ${files}, the panel lists ${SHIPPED.map((x) => x.file)}`);
    let labels = 0;
    let readable = 0;
    for (const file of files) {
      const text = await readFile(path.join(ROOT, 'examples', 'experiments', file), 'utf8');
      // The files it refers to, read beside it as the page fetches them; without them it says
      // which it needs.
      const refs = wasm.experimentFiles(text);
      const given = {};
      for (const ref of refs) given[ref] = await readFile(path.join(ROOT, 'examples', 'experiments', ref), 'utf8');
      if (refs.length) {
        let message = null;
        try {
          new wasm.Experiment(text, null).free();
        } catch (err) {
          message = err.message;
        }
        assert(message?.includes(`the page needs the file \`${refs[0]}\``), `${file} without its files: ${message}`);
      }
      const x = new wasm.Experiment(text, given);
      readable += 1;
      const meta = { parameters: x.parameters(), pointCount: x.pointCount, seeds: x.runCount / x.pointCount };
      meta.points = x.points();
      meta.seedList = x.seeds();
      assert(meta.points.length === meta.pointCount && meta.seedList.length === meta.seeds, `${file}: ${meta.points.length} points, ${meta.seedList.length} seeds`);
      // The wasm writes a value as JSON does (1.0 stays 1.0): compare numbers as numbers.
      const norm = (l) => l.replace(/=(-?[\d.e+-]+)/g, (_, v) => `=${Number(v)}`);
      // The page labels a point by the wasm's pointTexts (its tables and axes), and has no copy of
      // the run label's rule any more (runLabel is gone): a run's label is its point's and its seed.
      meta.pointTexts = x.pointTexts();
      const runLabel = (m, i) => {
        const p = Math.floor(i / m.seeds);
        const seed = m.seedList[i - p * m.seeds];
        const parts = m.parameters.map((k, j) => `${k}=${m.pointTexts[p][j]}`);
        if (seed !== null) parts.push(`seed=${seed}`);
        return parts.length ? parts.join(', ') : 'the only run';
      };
      for (let i = 0; i < x.runCount; i++) {
        assert(norm(x.label(i)) === norm(runLabel(meta, i)) && x.pointOf(i) === Math.floor(i / meta.seeds), `${file} run ${i}: ${x.label(i)} ≠ ${runLabel(meta, i)}`);
        labels += 1;
      }
      x.free();
    }
    // The CSV's fields, quoted ones too.
    const fields = csvFields('"noise.pixel_std,filter.pixel_std",seed,"a ""b"" c",,x');
    assert(JSON.stringify(fields) === JSON.stringify(['noise.pixel_std,filter.pixel_std', 'seed', 'a "b" c', '', 'x']), `fields ${JSON.stringify(fields)}`);
    // The wasm spread (what the plots draw over seeds) is the wasm band's, over per-frame files
    // of one frame each; non-finite values are left out, none gives null.
    const values = [0.3, 2.5, 1.1, 0.7, 9, 4.25, 0.05];
    const csvs = values.map((v) => `frame,position_error,reprojection_rms,nis,nis_dof,nees,features_in_state,measured,rejected\n0,${v},1,1,2,1,1,1,0\n`);
    const band = wasm.experimentBand(csvs, 'position_error');
    const spread = wasm.spread([...values, NaN, Infinity]);
    for (const k of ['mean', 'low', 'high']) assert(band[k][0] === spread[k], `${k}: band ${band[k][0]}, spread ${spread[k]}`);
    assert(spread.n === values.length && wasm.spread([]) === null, `spread n ${spread.n}, of none ${wasm.spread([])}`);
    // The results of the golden experiment, its runs done here in another order, give its CSV.
    const golden = await readFile(GOLDEN_EXPERIMENT, 'utf8');
    const g = new wasm.Experiment(golden);
    const results = new ExperimentResults({ header: g.header(), parameters: g.parameters(), runCount: g.runCount, pointCount: g.pointCount, seeds: g.runCount / g.pointCount }, wasm);
    for (const i of [5, 0, 3, 1, 4, 2]) results.add({ index: i, ...g.run(i) });
    g.free();
    const diff = csvDifference(results.csv(), await readFile(GOLDEN_SUMMARY, 'utf8'));
    assert(results.complete && diff === null, `the golden CSV from runs out of order: ${diff}`);
    const ate = results.stats(METRICS[0]);
    const v = results.values[0];
    const pct = METRICS[0].value(v, wasm);
    assert(METRICS[0].key === 'ate_pct' && Math.abs(pct - (100 * v.ate_rmse_sim3) / v.trajectory_length) < 1e-12 * pct, `ate_pct ${pct} of ${JSON.stringify(v)}`);
    assert(ate.length === 2 && ate.every((st) => st.runs === 3 && st.count === 3 && st.low <= st.mean && st.mean <= st.high), `stats ${JSON.stringify(ate)}`);
    return `builder values and JSON; ${files.length} shipped files listed, ${labels} run labels of ${readable} of them from the wasm Experiment's points and seeds; the wasm spread equal to the wasm band; the golden CSV from 6 runs done out of order`;
  });

  await check('experiments (DOM-free, in Node): the χ² band of an S-run average NEES and the share of frames inside it (experimentAneesInBand) are the sweep\'s; the new metrics and the untrusted count', async () => {
    const header = 'frame,position_error,reprojection_rms,nis,nis_dof,nees,features_in_state,measured,rejected';
    const csvOf = (nees) => `${header}\n${nees.map((v, k) => `${k},0.1,1,1,2,${v ?? ''},1,1,0`).join('\n')}\n`;
    // The band for S runs is [χ²₀.₀₂₅(3S), χ²₀.₉₇₅(3S)] / S (quantiles from the standard tables).
    const tables = { 1: [0.215795, 9.348404], 3: [2.700389, 19.022768], 20: [40.481749, 83.297675] };
    const shown = [];
    for (const [S, [q0, q1]] of Object.entries(tables).map(([k, v]) => [Number(k), v])) {
      const a = wasm.experimentAneesInBand(Array.from({ length: S }, () => csvOf([3, 3])));
      assert(Math.abs(a.low - q0 / S) < 1e-5 && Math.abs(a.high - q1 / S) < 1e-5, `S = ${S}: band ${a.low} … ${a.high}, the tables give ${q0 / S} … ${q1 / S}`);
      assert(a.low === wasm.chi2Quantile(0.025, 3 * S) / S && a.high === wasm.chi2Quantile(0.975, 3 * S) / S, `S = ${S}: not chi2Quantile's`);
      assert(a.runs === S && a.frames === 2 && a.inside === 2 && a.share === 1, `S = ${S}: ${JSON.stringify(a)}`);
      shown.push(`S = ${S}: [${a.low.toFixed(3)}, ${a.high.toFixed(3)}]`);
    }
    // Two runs: means 3 (inside), 15 (above), a frame one run lacks (left out), 0.1 (below), 7 (inside).
    const two = wasm.experimentAneesInBand([csvOf([3, 10, null, 0.1, 7]), csvOf([3, 20, 3, 0.1, 7])]);
    assert(two.frames === 4 && two.inside === 2 && two.share === 0.5, `two runs: ${JSON.stringify(two)}`);
    assert(wasm.experimentAneesInBand([csvOf([null, null])]) === null && wasm.experimentAneesInBand([]) === null, 'no NEES (or no runs) is not null');
    // The golden experiment: the new metrics read the CSV's columns; untrusted counts trusted = false.
    const golden = await readFile(GOLDEN_EXPERIMENT, 'utf8');
    const g = new wasm.Experiment(golden);
    const meta = { header: g.header(), parameters: g.parameters(), runCount: g.runCount, pointCount: g.pointCount, seeds: g.runCount / g.pointCount };
    const results = new ExperimentResults(meta, wasm);
    const runs = [];
    for (let i = 0; i < g.runCount; i++) {
      const r = g.run(i);
      runs.push(r);
      results.add({ index: i, ...r });
    }
    g.free();
    const metric = (key) => METRICS.find((m) => m.key === key);
    for (const key of ['mean_nees_orientation', 'mean_nees_pose', 'scale_in_2sigma_pct', 'scale_std']) assert(metric(key), `no metric ${key}`);
    const v = results.values[0];
    assert(metric('scale_in_2sigma_pct').value(v) === 100 * v.scale_in_2sigma && metric('mean_nees_orientation').value(v) === v.mean_nees_orientation && metric('scale_std').value(v) === v.scale_std, `the new metrics of ${JSON.stringify(v)}`);
    const stats = results.stats(metric('mean_nees_orientation'));
    for (let p = 0; p < meta.pointCount; p++) {
      const want = results.values.filter((x, i) => Math.floor(i / meta.seeds) === p && x.trusted === false).length;
      assert(stats[p].untrusted === want, `point ${p}: ${stats[p].untrusted} untrusted, the CSV has ${want}`);
    }
    // Fake a verdict: a run whose trusted is false is counted.
    const faked = new ExperimentResults(meta, wasm);
    runs.forEach((r, i) => faked.add({ index: i, ...r, row: i === 1 ? r.row.replace(/,(true|false),([^,]*)$/, ',false,$2') : r.row }));
    assert(faked.stats(METRICS[0])[0].untrusted === stats[0].untrusted + (results.values[1].trusted === false ? 0 : 1), 'a run made untrusted is not counted');
    // The CLI's "ANEES in band" on the same rows (its per-frame files), when it is built.
    let native = 'no target/release/monoslam: the CLI not compared';
    if (existsSync(NATIVE)) {
      const dir = path.join(ROOT, 'out', 'sweep-anees-native');
      rmSync(dir, { recursive: true, force: true });
      const r = spawnSync(NATIVE, ['sweep', GOLDEN_EXPERIMENT, '--out', dir], { encoding: 'utf8', timeout: 60000 });
      assert(r.status === 0, `monoslam sweep: ${r.stderr}`);
      const lines = r.stdout.split('\n').filter((l) => /^ {2}noise\.pixel_std = /.test(l));
      assert(lines.length === meta.pointCount, `the table: ${r.stdout}`);
      const got = [];
      for (let p = 0; p < meta.pointCount; p++) {
        const ids = runs.filter((x) => x.point === p).map((x) => x.id);
        const csvs = await Promise.all(ids.map((id) => readFile(path.join(dir, 'runs', `${id}.frames.csv`), 'utf8')));
        const a = wasm.experimentAneesInBand(csvs);
        const page = wasm.experimentAneesInBand(runs.filter((x) => x.point === p).map((x) => x.framesCsv));
        // … ANEES in band, scale in 2σ, untrusted, diverged: the last four columns.
        const cli = lines[p].match(/(\d+) %\s+(?:\d+ %|—)\s+\d+\s+\d+\s*$/);
        assert(cli && Number(cli[1]) === Math.round(100 * a.share), `point ${p}: the CLI says "${lines[p].trim()}", the wasm ${100 * a.share} %`);
        assert(JSON.stringify(page) === JSON.stringify(a), `point ${p}: the wasm runs' ANEES ${JSON.stringify(page)}, the CLI's files' ${JSON.stringify(a)}`);
        got.push(`${(100 * a.share).toFixed(0)} % of ${a.frames}`);
      }
      native = `the CLI's "ANEES in band" equal to the wasm's on its per-frame files and on the wasm's runs (${got.join(', ')})`;
    }
    return `${shown.join('; ')}: the χ² tables and chi2Quantile; 2 runs: 2 of 4 frames inside; the new metrics and the untrusted count; ${native}`;
  });

  await check('the panel\'s camera, noise and corruption groups are the library\'s (wasm sceneSchema), and a scene\'s values fill them (sceneNoise)', () => {
    const schema = wasm.sceneSchema();
    const details = [];
    for (const group of ['camera', 'noise', 'corruption']) {
      const fields = GROUPS.find((g) => g.group === group).fields;
      const keys = fields.map((f) => f.key);
      assert(JSON.stringify(keys) === JSON.stringify(schema[group].map((f) => f.key)), `${group}: the panel's ${keys}, the schema's ${schema[group].map((f) => f.key)}`);
      for (const [i, f] of fields.entries()) {
        const w = schema[group][i];
        assert(f.label === w.label && f.unit === w.unit && f.hint === w.hint && f.type === w.kind && f.basic === Boolean(w.basic), `${group}.${f.key}: ${JSON.stringify(f)} against ${JSON.stringify(w)}`);
      }
      details.push(`${group}: ${keys.length}`);
    }
    const defaults = defaultsFor(JSON.parse(roomText), { isScene: true, hasTruth: true });
    for (const group of ['noise', 'corruption']) {
      const keys = Object.keys(defaults[group]).sort();
      const want = schema[group].map((f) => f.key).sort();
      assert(JSON.stringify(keys) === JSON.stringify(want), `${group}: the room's values have ${keys}, the schema ${want}`);
    }
    assert(defaults.corruption.swap_max_distance === schema.corruption.find((f) => f.key === 'swap_max_distance').default, 'the swap distance\'s default');
    return details.join(', ');
  });

  await check('presets.js: a query is its preset (any order, the view and the tab aside), or a preset with changes named by the library\'s labels, or none (another source, more than MAX_CHANGES away)', () => {
    const fast = PRESETS.find((p) => p.id === 'fast-motion');
    const compare = PRESETS.find((p) => p.id === 'ekf-vs-oc');
    const fig6 = PRESETS.find((p) => p.id === 'fig6');
    const reversed = [...new URLSearchParams(fig6.query)].reverse().map(([k, v]) => `${k}=${v}`).join('&');
    assert(presetOf(`?${reversed}&view=z&tab=live`) === fig6 && presetMatch(fig6.query).changes.length === 0, `fig6 in another order, with view and tab: ${presetOf(reversed)?.id}`);
    for (const p of PRESETS) assert(presetOf(p.query) === p, `${p.id}'s own query is ${presetOf(p.query)?.id}`);
    // Its advice followed: both process noises to 0.5.
    const slow = presetMatch('source=V102&filter.linear_accel_std=0.5&filter.angular_accel_std=0.5');
    assert(slow?.preset === fast && slow.changes.map(describeChange).join(', ') === 'σ_a = 0.5, σ_α = 0.5' && presetOf('source=V102&filter.linear_accel_std=0.5') === null, `fast motion with σ = 0.5: ${JSON.stringify(slow)}`);
    // The compare preset without its comparison is it (two pairs shared), not fast motion (one).
    const stopped = presetMatch('source=V102&filter.linearization=standard');
    assert(stopped?.preset === compare && stopped.changes.length === 1 && describeChange(stopped.changes[0]) === 'without the comparison', `the compare preset stopped: ${JSON.stringify(stopped)}`);
    // A pair of the preset's gone (back to its default), a null value, the truth switch.
    const back = presetMatch(fig6.query.replace('&filter.linear_accel_std=6.3', ''));
    assert(back?.preset === fig6 && describeChange(back.changes[0]) === 'σ_a back to its default', `fig6 without σ_a: ${JSON.stringify(back)}`);
    assert(describeChange({ key: 'filter.gate_chi2', value: 'null' }) === 'χ² gate: no gate' && describeChange({ key: 'truth', value: '0' }) === 'not started from the truth'
      && describeChange({ key: 'compare', value: 'filter.linearization:standard' }) === 'compared with linearization = standard', 'describeChange of a null, the truth, a comparison');
    // Far: another source, or more than MAX_CHANGES pairs away.
    const many = ['filter.pixel_std=2', 'filter.linear_accel_std=3', 'filter.angular_accel_std=3', 'filter.max_features=50', 'noise.seed=7'].slice(0, MAX_CHANGES + 1).join('&');
    assert(presetMatch('source=MH01') === null && presetMatch(`source=room&${many}`) === null && presetMatch('source=upload&files=a.txt') === null, 'a far state matched a preset');
    const near = presetMatch(`source=room&${many.split('&').slice(0, MAX_CHANGES).join('&')}`);
    assert(near?.preset.id === 'sigma-1' && near.changes.length === MAX_CHANGES, `${MAX_CHANGES} changes on the room: ${JSON.stringify(near)}`);
    return `${PRESETS.length} presets are their own queries; fast motion + σ_a = σ_α = 0.5 → "${slow.changes.map(describeChange).join(', ')}"; the compare preset stopped → "${describeChange(stopped.changes[0])}"; ${MAX_CHANGES + 1} changes on the room → none`;
  });

  await check('the Experiments panel\'s address (experiment-query.js): a built sweep and a shipped file round-trip; unknown values are named', () => {
    const scenes = wasm.builtinScenes().map((s) => s.name);
    const strip = (q) => Object.fromEntries(Object.entries(q).filter(([k]) => k.startsWith('exp.')).map(([k, v]) => [k.slice(4), String(v)]));
    const build = { scene: 'corridor', param: 'noise.pixel_std', from: 0.5, to: 2, values: 4, spacing: 'log', seeds: 3 };
    const q = experimentQuery({ mode: 'build', build, metricKey: 'mean_nees' });
    const read = readExperimentQuery(q.exp, strip(q), scenes);
    assert(read.mode === 'build' && read.errors.length === 0 && read.metricKey === 'mean_nees', JSON.stringify(read));
    for (const k of Object.keys(build)) assert(read.build[k] === build[k], `${k}: ${read.build[k]} for ${build[k]}`);
    const file = experimentQuery({ mode: 'file', file: SHIPPED[0].file, metricKey: DEFAULT_METRIC });
    assert(!('exp.metric' in file), 'the default metric is left out');
    const back = readExperimentQuery(file.exp, {}, scenes);
    assert(back.mode === 'file' && back.file === SHIPPED[0].file && back.errors.length === 0, JSON.stringify(back));
    const bad = readExperimentQuery('build', { scene: 'kitchen', param: 'nope', from: 'x', spacing: 'cubic', metric: 'speed' }, scenes);
    const said = bad.errors.join(' | ');
    for (const w of ['no scene "kitchen"', 'no sweep parameter "nope"', 'exp.from: not a number', 'exp.spacing: "cubic"', 'no metric "speed"']) assert(said.includes(w), `${w}: ${said}`);
    assert(readExperimentQuery('nothing.json', {}, scenes).errors[0] === 'no shipped experiment "nothing.json"', 'an unknown shipped file');
    assert(readExperimentQuery('upload', { upload: 'mine.json' }, scenes).mode === 'upload', 'an upload');
    return `${Object.keys(q).length} pairs of a built sweep read back; ${bad.errors.length} errors named`;
  });
}, { browser: false });
