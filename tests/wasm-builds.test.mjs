// The page's two wasm packages in Node: www/worker/wasm-loader.js picks pkg/ (SIMD128) where SIMD is
// validated (Node 20 has it), pkg/ runs the simd128 kernels and pkg-scalar/ the scalar ones, and
// both give the same reports, to the bit but for the timing section, on the golden run's scene
// and on the room example (the page's default run): wasm has no fused
// multiply-add and the two kernels sum in the same order (src/linalg/).
//
// Run from the repository root after scripts/build-pkg:  node tests/wasm-builds.test.mjs
// The last line is "N passed, M failed"; the exit status is 1 if any case failed.

import { readFile } from 'node:fs/promises';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';
import { packageDir, simd, SIMD_PROBE } from '../www/worker/wasm-loader.js';
import { checker, assert } from './checks.mjs';

const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const { results, check } = checker();


async function load(dir) {
  const mod = await import(pathToFileURL(path.join(ROOT, dir, 'monoslam.js')).href);
  await mod.default({ module_or_path: await readFile(path.join(ROOT, dir, 'monoslam_bg.wasm')) });
  return mod;
}

/** The report of `runSlam` on a simulated scene (init from truth), without its timing section. */
function report(wasm, sceneJson) {
  const sim = wasm.simulate(sceneJson);
  const r = wasm.runSlam(sim.tracks, sceneJson, sim.truthTum, { truthPoints: sim.truthPoints, initFromTruth: true });
  delete r.timing;
  return r;
}

/** The first place two JSON values differ, or null. */
function firstDifference(a, b, at = 'report') {
  if (typeof a !== typeof b || Array.isArray(a) !== Array.isArray(b) || (a === null) !== (b === null)) return at;
  if (a === null || typeof a !== 'object') return Object.is(a, b) ? null : `${at}: ${a} vs ${b}`;
  const keys = new Set([...Object.keys(a), ...Object.keys(b)]);
  for (const k of keys) {
    const d = firstDifference(a[k], b[k], `${at}.${k}`);
    if (d) return d;
  }
  return null;
}

await check('the loader picks pkg/ (SIMD128) where the SIMD probe validates', () => {
  assert(simd === WebAssembly.validate(SIMD_PROBE) && simd, `Node ${process.version} validates SIMD128: ${simd}`);
  assert(packageDir === 'pkg', `picked ${packageDir}`);
  return `Node ${process.version}`;
});

const [withSimd, scalar] = [await load('pkg'), await load('pkg-scalar')];

await check('pkg/ runs the simd128 kernels, pkg-scalar/ the scalar ones', () => {
  const kinds = [withSimd.StepBench.kernels(), scalar.StepBench.kernels()];
  assert(kinds[0] === 'simd128' && kinds[1] === 'scalar', `kernels ${kinds}`);
});

for (const [name, scene] of [
  ['the golden run', await readFile(path.join(ROOT, 'tests', 'golden', 'run-scene.json'), 'utf8')],
  ['the room example', withSimd.exampleScene('room')],
]) {
  await check(`${name}: the SIMD and scalar packages give the same report to the bit`, () => {
    const [a, b] = [report(withSimd, scene), report(scalar, scene)];
    const d = firstDifference(a, b);
    assert(d === null, `first difference at ${d}`);
    return `${a.per_frame.length} frames, up to ${Math.max(...a.per_frame.map((f) => f.features_in_state))} features in the state`;
  });
}

const passed = results.filter(Boolean).length;
console.log(`${passed} passed, ${results.length - passed} failed`);
process.exit(passed === results.length ? 0 : 1);
