// monoslam for browsers and bundlers: an ES module that loads its wasm by URL. Call `await
// init()` once before anything else:
//
//   import init, { simulate, runSlam, Runner } from 'monoslam';
//   await init();
//
// Both builds' JS glue is imported (a few tens of KB); only the chosen build's .wasm is fetched.

import * as simdBuild from './simd/monoslam.js';
import * as scalarBuild from './scalar/monoslam.js';
import { simd } from './simd-probe.js';

export { simd };

const build = simd ? simdBuild : scalarBuild;
let loading;

/** Fetches and instantiates the wasm (once; later calls return the same promise). `wasm`, if
 * given, is where to get it instead: a URL, a `Response`, bytes or a compiled module. */
export default function init(wasm) {
  const url = simd
    ? new URL('./simd/monoslam_bg.wasm', import.meta.url)
    : new URL('./scalar/monoslam_bg.wasm', import.meta.url);
  loading ??= build.default({ module_or_path: wasm ?? url }).then(() => undefined);
  return loading;
}

export const { @@VALUES@@ } = build;
