// The npm package `monoslam` as a user gets it: scripts/npm-pack makes the tarball from pkg/ and
// pkg-scalar/ (scripts/build-pkg), and this installs it into an empty folder with `npm install
// <tarball>` (offline: it has no dependencies), then
//   - imports it in Node with no bundler and runs examples/streaming.mjs there: the pose streamed
//     frame by frame is the batch runSlam's at every frame, to the bit;
//   - runs `tsc --noEmit --strict` there over examples/streaming.ts and over every binding's real
//     value written as a literal of its declared interface (a missing, extra or mistyped key fails),
//     and checks that no declaration the package exports says `any`;
//   - serves the installed package with examples/web/index.html to headless Chromium, uploads
//     data/s3's track and camera files, and checks that the path is drawn and that its final pose
//     is the Node run's.
//
// Run from the repository root after scripts/build-pkg:  node tests/npm.test.mjs
// The last line is "N passed, M failed"; the exit status is 1 if any case failed.

import { execFileSync, spawn } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';
import { chromium } from 'playwright-core';
import { CHROMIUM, CHROMIUM_ARGS, startServer } from './browser/harness.mjs';
import { checker, assert } from './checks.mjs';

const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const { results, check } = checker();
const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'monoslam-npm-'));
const installed = path.join(tmp, 'node_modules', 'monoslam');
const S3 = { tracks: path.join(ROOT, 'data/s3/tracks.txt'), camera: path.join(ROOT, 'data/s3/camera.json') };
const run = (cmd, args, cwd = tmp) => execFileSync(cmd, args, { cwd, encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'] });

let tarball = null;
let nodeFinal = null; // the streaming example's final pose on data/s3, for the page's

await check('scripts/npm-pack makes one tarball: name, version of Cargo.toml, licence, exports, engines, both builds', () => {
  tarball = path.join(ROOT, run('bash', ['scripts/npm-pack'], ROOT).trim().split('\n').at(-1));
  const list = run('tar', ['tzf', tarball]).split('\n').filter(Boolean).map((f) => f.replace(/^package\//, ''));
  for (const f of ['package.json', 'README.md', 'LICENSE-MIT', 'LICENSE-APACHE', 'index.js', 'node.js', 'index.d.ts',
    'simd-probe.js', 'simd/monoslam.js', 'simd/monoslam_bg.wasm', 'simd/monoslam.d.ts', 'scalar/monoslam.js', 'scalar/monoslam_bg.wasm']) {
    assert(list.includes(f), `the tarball has no ${f}`);
  }
  const pkg = JSON.parse(run('tar', ['xzOf', tarball, 'package/package.json']));
  const cargoVersion = fs.readFileSync(path.join(ROOT, 'Cargo.toml'), 'utf8').match(/^version = "([^"]+)"/m)[1];
  assert(pkg.name === 'monoslam' && pkg.version === cargoVersion, `${pkg.name}@${pkg.version}, Cargo.toml ${cargoVersion}`);
  assert(pkg.license === 'MIT OR Apache-2.0' && pkg.engines?.node === '>=18' && pkg.type === 'module', 'licence, engines, type');
  const e = pkg.exports['.'];
  assert(e.types === './index.d.ts' && e.node === './node.js' && e.browser === './index.js' && e.default === './index.js', JSON.stringify(e));
  assert(!pkg.dependencies && list.length <= 16, `dependencies ${JSON.stringify(pkg.dependencies)}, ${list.length} files`);
  return `${path.relative(ROOT, tarball)}, ${(fs.statSync(tarball).size / 1e6).toFixed(2)} MB, ${list.length} files`;
});

await check('npm install <tarball> into an empty folder, offline', () => {
  fs.writeFileSync(path.join(tmp, 'package.json'), JSON.stringify({ name: 'npm-test', private: true, type: 'module' }));
  run('npm', ['install', '--offline', '--no-audit', '--no-fund', '--loglevel=error', tarball]);
  assert(fs.existsSync(path.join(installed, 'simd/monoslam_bg.wasm')), 'node_modules/monoslam has no wasm');
  const pkg = JSON.parse(fs.readFileSync(path.join(tmp, 'package.json'), 'utf8'));
  return `dependencies ${JSON.stringify(pkg.dependencies)}`;
});

await check("Node, no bundler: import { simulate, runSlam, Runner, Tracker } from 'monoslam' works at once (SIMD build)", () => {
  fs.writeFileSync(path.join(tmp, 'imports.mjs'), `import init, { simulate, runSlam, Runner, Tracker, simd, exampleScene } from 'monoslam';
await init();
const scene = exampleScene('corridor');
const r = runSlam(simulate(scene).tracks, scene);
console.log(JSON.stringify({ kinds: [simulate, runSlam, Runner, Tracker].map((f) => typeof f), simd, frames: r.metrics.frames }));`);
  const out = JSON.parse(run('node', ['imports.mjs']));
  assert(out.kinds.every((k) => k === 'function') && out.simd === true && out.frames > 0, JSON.stringify(out));
  return `the corridor: ${out.frames} frames`;
});

// An engine without SIMD128, as the package sees it: the probe does not validate.
const NO_SIMD = `const validate = WebAssembly.validate;
WebAssembly.validate = (bytes) => (bytes.length === 31 ? false : validate(bytes));`;

await check('where the SIMD probe does not validate, the scalar build is used, with the same numbers', () => {
  fs.writeFileSync(path.join(tmp, 'builds.mjs'), `if (process.argv[2] === 'scalar') { ${NO_SIMD} }
const m = await import('monoslam');
const scene = m.exampleScene('room');
const sim = m.simulate(scene);
const r = m.runSlam(sim.tracks, scene, sim.truthTum, { initFromTruth: true });
console.log(JSON.stringify({ simd: m.simd, kernels: m.StepBench.kernels(), metrics: r.metrics, last: r.per_frame.at(-1) }));`);
  const [a, b] = ['simd', 'scalar'].map((k) => JSON.parse(run('node', ['builds.mjs', k])));
  assert(a.simd === true && a.kernels === 'simd128' && b.simd === false && b.kernels === 'scalar', `${a.kernels}, ${b.kernels}`);
  assert(JSON.stringify(a.metrics) === JSON.stringify(b.metrics) && JSON.stringify(a.last) === JSON.stringify(b.last), 'the two builds differ');
  return `the room: Sim(3) ATE ${a.metrics.ate_rmse_sim3.toFixed(5)} m in both`;
});

await check('examples/streaming.mjs in that folder: the streamed pose is the batch runSlam\'s at every frame, to the bit', () => {
  fs.copyFileSync(path.join(ROOT, 'examples/streaming.mjs'), path.join(tmp, 'streaming.mjs'));
  const room = run('node', ['streaming.mjs']);
  assert(/the same poses at every frame, to the bit/.test(room), room);
  const out = JSON.parse(run('node', ['streaming.mjs', S3.tracks, S3.camera, '--json']));
  assert(out.same === true, 'the stream and the batch differ');
  assert(out.frames === 720 && out.final.frame === out.batchFinal.frame, `${out.frames} frames`);
  assert(out.final.position.every((v, i) => v === out.batchFinal.position[i]), 'final positions differ');
  const P = out.final.positionCovariance;
  assert(P.length === 3 && P.every((row, i) => row.length === 3 && row[i] > 0 && row.every((v, j) => v === P[j][i])),
    `the position covariance is not a symmetric 3×3 with a positive diagonal: ${JSON.stringify(P)}`);
  nodeFinal = { frame: out.final.frame, position: out.final.position, rotation: out.final.rotation };
  return `room: "${room.trim().split('\n')[1].trim()}"; s3: ${out.frames} frames, final position ${out.final.position.map((v) => v.toFixed(3))}`;
});

/** A value as a TypeScript literal (arrays longer than 8 cut to 8: the elements' types are checked,
 * tuples, of at most 7, are whole). */
function literal(v) {
  if (v === null) return 'null';
  if (v === undefined) return 'undefined';
  if (typeof v === 'number') return Number.isFinite(v) ? String(v) : v > 0 ? 'Infinity' : v < 0 ? '-Infinity' : 'NaN';
  if (typeof v === 'string' || typeof v === 'boolean') return JSON.stringify(v);
  if (Array.isArray(v)) return `[${v.slice(0, 8).map(literal).join(', ')}]`;
  if (typeof v === 'object') return `{${Object.entries(v).map(([k, x]) => `${JSON.stringify(k)}: ${literal(x)}`).join(', ')}}`;
  throw new Error(`no literal for a ${typeof v}`);
}

/** Every binding that returns an object, called on real inputs: [name, declared type, value]. */
async function realValues() {
  const m = await import(pathToFileURL(path.join(installed, 'node.js')).href);
  const scene = m.exampleScene('room');
  const sim = m.simulate(scene);
  const short = sim.tracks.split('\n').filter((l) => l.startsWith('#') || Number(l.split(' ')[0]) < 40).join('\n');
  const truth = { truthTum: sim.truthTum, initFromTruth: true };
  const set = m.TrackSet.fromText(short, 'short');
  const values = [
    ['builtinScenes', 'BuiltinScene[]', m.builtinScenes()],
    ['simulate', 'Simulation', sim],
    ['parseTracks', 'ParsedTracks', m.parseTracks(short, 'short')],
    ['parseTruth', 'TruthPose[]', m.parseTruth(sim.truthTum, 30, 'truth')],
    ['parsePoints', 'PointRow[]', m.parsePoints(sim.truthPoints, 'points')],
    ['parseConfig', 'ParsedConfig', m.parseConfig(scene, 'room')],
    ['filterSchema', 'FieldSchema[]', m.filterSchema()],
    ['effectiveFilter', 'FilterSection', m.effectiveFilter(scene, 'room')],
    ['sceneNoise', 'SceneNoise', m.sceneNoise(scene, 'room')],
    ['sceneSchema', 'SceneSchema', m.sceneSchema()],
    ['trackerSchema', 'FieldSchema[]', m.trackerSchema()],
    ['sceneFromTrajectory', 'TrajectoryScene', m.sceneFromTrajectory(sim.truthTum, 'truth', null, { frames: 10 })],
    ['runSlam', 'Report', m.runSlam(short, scene, sim.truthTum, { initFromTruth: true, truthPoints: sim.truthPoints })],
    // Too small a pixel σ: warnings in the health.
    ['runSlam (warnings)', 'Report', m.runSlam(short, scene, sim.truthTum, { initFromTruth: true, filter: '{"pixel_std": 0.02}' })],
    ['runSlamTracks', 'Report', m.runSlamTracks(set, scene, sim.truthTum, truth, () => {})],
    ['TrackSet.stats', 'TrackSetStats', set.stats()],
    ['tuneTracks', 'Tuning', m.tuneTracks(set, scene, { maxFrames: 20 }, () => {})],
  ];
  const runner = new m.Runner(scene, truth);
  const frames = m.parseTracks(short, 'short').frames;
  const obs = (k) => frames[k].observations.map(([feature, u, v]) => ({ feature, u, v }));
  values.push(['Runner.step', 'Step', runner.step(frames[0].frame, obs(0))]);
  for (let k = 1; k < 20; k++) values.push(['Runner.stepTracks', 'Step', runner.stepTracks(set, k)]);
  values.push(['Runner.stepTracksTraced', 'TracedStep', runner.stepTracksTraced(set, 20)]);
  values.push(['Runner.summary', 'LiveSummary', runner.summary()], ['Runner.health', 'Health', runner.health()],
    ['Runner.scaleSoFar', 'ScaleSoFar', runner.scaleSoFar()], ['Runner.stateLayout', 'StateLayout', runner.stateLayout()]);
  const slam = new m.Slam(scene, truth);
  for (let k = 0; k < 20; k++) values.push(['Slam.stepTracks', 'FrameEstimate', slam.stepTracks(set, k)]);
  values.push(['Slam.step', 'FrameEstimate', slam.step(frames[20].frame, obs(20))],
    ['Slam.map', 'MapPoint[]', slam.map()], ['Slam.retired', 'MapPoint[]', slam.retired()], ['Slam.features', 'StateFeature[]', slam.features()]);
  const tracker = new m.Tracker(null, 96, 72);
  const gray = new Uint8Array(96 * 72).map((_, i) => ((i % 96) * 7 + Math.floor(i / 96) * 13) % 251);
  values.push(['Tracker.track', 'TrackedFrame', tracker.track(gray)], ['Tracker.stats', 'TrackerStats', tracker.stats()]);
  const paths = ['ds/rgb.txt', 'ds/groundtruth.txt', 'ds/rgb/1.0.png', 'ds/rgb/1.1.png', 'ds/rgb/1.2.png'];
  const plan = m.datasetPlan(paths);
  values.push(['datasetPlan', 'DatasetPlan | null', plan]);
  const list = '# rgb\n1.0 rgb/1.0.png\n1.1 rgb/1.1.png\n1.2 rgb/1.2.png\n';
  const gt = '# truth\n1.0 0 0 0 0 0 0 1\n1.1 0.1 0 0 0 0 0 1\n1.2 0.2 0 0 0 0 0 1\n';
  values.push(['datasetFromTexts', 'Dataset', m.datasetFromTexts(plan, { list, truth: gt, camera: scene }, paths)]);
  const experiment = new m.Experiment(fs.readFileSync(path.join(ROOT, 'examples/experiments/fig5-trajectory.json'), 'utf8'), {});
  const one = experiment.run(0);
  values.push(['Experiment.points', 'JsonValue[][]', experiment.points()], ['Experiment.pointTexts', 'string[][]', experiment.pointTexts()],
    ['Experiment.seeds', '(number | null)[]', experiment.seeds()], ['Experiment.run', 'ExperimentRun', one],
    ['experimentBand', 'Band', m.experimentBand([one.framesCsv, one.framesCsv], 'nees')],
    ['experimentAneesInBand', 'AneesInBand | null', m.experimentAneesInBand([one.framesCsv, one.framesCsv])],
    ['spread', 'Spread | null', m.spread([1, 2, 3, 4])]);
  return values;
}

const TSC = path.join(ROOT, 'node_modules/.bin/tsc');

await check('tsc --noEmit --strict: examples/streaming.ts and every binding\'s real value as its declared type', async () => {
  assert(fs.existsSync(TSC), 'no node_modules/.bin/tsc: run npm ci (typescript is a devDependency)');
  fs.copyFileSync(path.join(ROOT, 'examples/streaming.ts'), path.join(tmp, 'streaming.ts'));
  const values = await realValues();
  const types = [...new Set(values.flatMap(([, t]) => t.match(/[A-Z]\w+/g) ?? []))].filter((t) => t !== 'Record');
  const lines = [`import type { ${types.join(', ')} } from 'monoslam';`];
  values.forEach(([name, type, value], k) => lines.push(`// ${name}\nexport const v${k}: ${type} = ${literal(value)};`));
  fs.writeFileSync(path.join(tmp, 'values.ts'), `${lines.join('\n')}\n`);
  fs.writeFileSync(path.join(tmp, 'tsconfig.json'), JSON.stringify({
    compilerOptions: { strict: true, noEmit: true, target: 'es2022', module: 'nodenext', moduleResolution: 'nodenext',
      lib: ['es2022', 'esnext.disposable', 'dom'], types: [], skipLibCheck: false },
    files: ['streaming.ts', 'values.ts'],
  }));
  try {
    run(TSC, ['--noEmit', '--strict', '-p', 'tsconfig.json']);
  } catch (e) {
    const out = `${e.stdout}${e.stderr}`.trim().split('\n');
    throw new Error(`${out.length} lines of errors: ${out.slice(0, 6).join(' | ')}`);
  }
  const kinds = new Set(values.map(([name]) => name));
  return `${values.length} values of ${kinds.size} bindings, ${types.length} types`;
});

await check("no declaration the package exports says `any` (wasm-bindgen's InitOutput, the raw ABI, is not exported)", async () => {
  const ts = (await import(pathToFileURL(path.join(ROOT, 'node_modules/typescript/lib/typescript.js')).href)).default;
  const found = [];
  let declarations = 0;
  for (const file of ['index.d.ts', 'simd/monoslam.d.ts']) {
    const text = fs.readFileSync(path.join(installed, file), 'utf8');
    const source = ts.createSourceFile(file, text, ts.ScriptTarget.ES2022, true);
    const visit = (node, owner) => {
      if (node.kind === ts.SyntaxKind.AnyKeyword && owner !== 'InitOutput') {
        found.push(`${file}:${source.getLineAndCharacterOfPosition(node.pos).line + 1} (${owner})`);
      }
      const name = node.parent === source && node.name ? node.name.text : owner;
      ts.forEachChild(node, (child) => visit(child, name));
    };
    ts.forEachChild(source, (n) => {
      declarations += 1;
      visit(n, n.name?.text ?? ts.SyntaxKind[n.kind]);
    });
  }
  assert(found.length === 0, `\`any\` at ${found.join(', ')}`);
  const index = fs.readFileSync(path.join(installed, 'index.d.ts'), 'utf8');
  assert(!/\bInitOutput\b|\binitSync\b/.test(index), 'index.d.ts exports wasm-bindgen\'s InitOutput or initSync');
  // Every value the entries export is declared, and nothing more.
  const m = await import(pathToFileURL(path.join(installed, 'node.js')).href);
  const declared = [...index.matchAll(/^\s{4}(\w+),?$/gm)].map((x) => x[1]);
  const exported = Object.keys(m).filter((k) => k !== 'default' && k !== 'simd');
  const missing = exported.filter((k) => !declared.includes(k));
  assert(missing.length === 0, `exported without a type: ${missing}`);
  return `${declarations} top-level declarations, ${exported.length} exported values`;
});

await check('examples/web in Chromium with the installed package: data/s3 uploaded, its path drawn, the Node run\'s final pose (SIMD, and scalar where the probe fails)', async () => {
  fs.copyFileSync(path.join(ROOT, 'examples/web/index.html'), path.join(tmp, 'index.html'));
  const lines = fs.readFileSync(path.join(ROOT, 'examples/web/index.html'), 'utf8').trimEnd().split('\n').length;
  assert(lines <= 60, `examples/web/index.html has ${lines} lines`);
  const { child, base } = await startServer(tmp);
  const browser = await chromium.launch({ executablePath: CHROMIUM, args: CHROMIUM_ARGS });
  try {
    const errors = [];
    /** The page's run of data/s3: its final pose, the build it says and the drawn canvas's pixels. */
    async function upload(init) {
      const page = await browser.newPage();
      if (init) await page.addInitScript(init);
      page.on('pageerror', (e) => errors.push(e.message));
      page.on('console', (m) => m.type() === 'error' && errors.push(m.text()));
      await page.goto(`${base}/index.html`);
      await page.waitForFunction(() => document.getElementById('out').textContent.startsWith('Ready'), null, { timeout: 20000 });
      const ready = await page.textContent('#out');
      await page.setInputFiles('#tracks', S3.tracks);
      await page.setInputFiles('#config', S3.camera);
      await page.click('#run');
      await page.waitForFunction(() => document.getElementById('out').dataset.final, null, { timeout: 30000 });
      return { page, ready, final: JSON.parse(await page.getAttribute('#out', 'data-final')) };
    }
    const { page, ready, final } = await upload();
    assert(ready.includes('the SIMD build'), ready);
    const scalar = await upload(NO_SIMD);
    assert(scalar.ready.includes('the scalar build'), scalar.ready);
    assert(JSON.stringify(scalar.final) === JSON.stringify(final), 'the scalar build gives another pose');
    const drawn = await page.evaluate(() => {
      const c = document.getElementById('view');
      const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
      let path = 0, end = 0;
      for (let i = 0; i < d.length; i += 4) {
        if (d[i + 3] > 0 && d[i + 2] > d[i]) path += 1;
        if (d[i + 3] > 0 && d[i] > d[i + 2]) end += 1;
      }
      return { path, end };
    });
    assert(drawn.path > 300 && drawn.end > 10, `drawn pixels: ${JSON.stringify(drawn)}`);
    assert(nodeFinal, 'no Node run to compare with');
    assert(JSON.stringify(final) === JSON.stringify(nodeFinal), `the page's ${JSON.stringify(final)} against Node's ${JSON.stringify(nodeFinal)}`);
    assert(errors.length === 0, `page errors: ${errors.join(' | ')}`);
    return `${lines} lines; ${drawn.path} path pixels; frame ${final.frame} at ${final.position.map((v) => v.toFixed(3))} as in Node, SIMD and scalar`;
  } finally {
    await browser.close();
    child.kill();
  }
});

fs.rmSync(tmp, { recursive: true, force: true });
const passed = results.filter(Boolean).length;
console.log(`${passed} passed, ${results.length - passed} failed`);
process.exit(passed === results.length ? 0 : 1);
