// The filter's step in wasm (Node), on the frames `cargo bench --bench step` steps natively
// (src/run/bench.rs: the room loop with N features in the state and about M measured): the median
// time of one step over stretches of 20 frames, for each package given (default: pkg/, the SIMD128
// build, and pkg-scalar/), the packages' runs interleaved so that the machine's load falls on all
// alike. Not a test: run it by hand after scripts/build-pkg, from the repository root:
//
//   node benches/wasm-step.mjs [package dir ...]     e.g. node benches/wasm-step.mjs pkg pkg-scalar
//
// ROUNDS=n sets the stretches timed per case (default 31); CASES=100x30,100x60 picks cases.

import { readFile } from 'node:fs/promises';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';

const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
/** (features, measured) as in benches/step.rs; 25 × 60 is the 25 × 30 case (all 25 measured). */
const ALL_CASES = [[25, 30], [50, 30], [100, 30], [200, 30], [50, 60], [100, 60], [200, 60]];
const ROUNDS = Number(process.env.ROUNDS ?? 31);
const CASES = process.env.CASES
  ? process.env.CASES.split(',').map((c) => c.split('x').map(Number))
  : ALL_CASES;

const dirs = process.argv.length > 2 ? process.argv.slice(2) : ['pkg', 'pkg-scalar'];
const scene = await readFile(path.join(ROOT, 'examples', 'scenes', 'room-loop.json'), 'utf8');

const packages = [];
for (const dir of dirs) {
  const mod = await import(pathToFileURL(path.resolve(ROOT, dir, 'monoslam.js')).href);
  await mod.default({ module_or_path: await readFile(path.resolve(ROOT, dir, 'monoslam_bg.wasm')) });
  packages.push({ dir, mod, kernels: mod.StepBench.kernels() });
}
console.log(`node ${process.version}; ${packages.map((p) => `${p.dir}: ${p.kernels}`).join(', ')}; ${ROUNDS} stretches per case`);

const median = (v) => [...v].sort((a, b) => a - b)[v.length >> 1];

for (const [features, measured] of CASES) {
  const benches = packages.map((p) => new p.mod.StepBench(scene, features, measured));
  const frames = packages[0].mod.StepBench.stretch();
  const times = benches.map(() => []);
  for (let r = 0; r < ROUNDS; r++) {
    benches.forEach((b, i) => {
      b.prepare();
      const t0 = performance.now();
      b.run();
      times[i].push((performance.now() - t0) / frames);
    });
  }
  const cells = packages.map((p, i) => `${p.dir} ${median(times[i]).toFixed(3)} ms`);
  console.log(`features ${String(features).padStart(3)}  n ${String(benches[0].dim()).padStart(4)}  measured ${String(benches[0].measured()).padStart(2)}  step: ${cells.join(', ')}`);
  benches.forEach((b) => b.free());
}
