// monoslam for Node ≥ 18, with no bundler: the wasm is read from the package's folder and
// instantiated when this module is imported, so that
//
//   import { simulate, runSlam, Runner, Tracker } from 'monoslam';
//
// works at once. `init()` is there too (it does nothing) so that code written for the browser
// entry runs unchanged.

import { readFileSync } from 'node:fs';
import * as simdBuild from './simd/monoslam.js';
import * as scalarBuild from './scalar/monoslam.js';
import { simd } from './simd-probe.js';

export { simd };

const build = simd ? simdBuild : scalarBuild;
const file = simd ? './simd/monoslam_bg.wasm' : './scalar/monoslam_bg.wasm';
build.initSync({ module: readFileSync(new URL(file, import.meta.url)) });

/** The wasm is already loaded in Node: resolves at once. */
export default function init() {
  return Promise.resolve();
}

export const { @@VALUES@@ } = build;
