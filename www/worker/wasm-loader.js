// The one place that loads the wasm package, for the page, its Workers and the Node tests that
// import the page's modules: pkg/ (built with SIMD128: the covariance update's f64x2 kernels)
// where the engine validates a SIMD module, else pkg-scalar/ (the same code without SIMD; the
// same numbers to the bit, only slower). Both are built by scripts/build-pkg.
//
//   import { init, wasm } from './wasm-loader.js';   // as `import init, * as wasm from '../../pkg/monoslam.js'`

import * as withSimd from '../../pkg/monoslam.js';
import * as scalar from '../../pkg-scalar/monoslam.js';

/** A minimal module with SIMD128 in it (the bytes of the wasm-feature-detect library's `simd`
 * check): one function of type `[] → [v128]` whose body is `i32.const 0; i8x16.splat;
 * i8x16.popcnt`. It validates only where the engine supports SIMD128. */
export const SIMD_PROBE = new Uint8Array([
  0, 97, 115, 109, 1, 0, 0, 0, 1, 5, 1, 96, 0, 1, 123, 3, 2, 1, 0, 10, 10, 1, 8, 0, 65, 0, 253, 15, 253, 98, 11,
]);

/** Whether this engine runs SIMD128. */
export const simd = WebAssembly.validate(SIMD_PROBE);

/** The directory of the package chosen: `pkg` or `pkg-scalar`. */
export const packageDir = simd ? 'pkg' : 'pkg-scalar';

/** The chosen package's namespace (every export of monoslam.js). Both packages' JS glue is
 * imported statically (a few tens of KB); only the chosen one's .wasm is fetched, by `init()`. No
 * top-level await here: a module Worker that awaits at its top level drops the messages that
 * arrive meanwhile (its `onmessage` is not yet set), which stalled the page's Workers. */
export const wasm = simd ? withSimd : scalar;

/** Its initialiser (the package's default export): `await init()` in a page or Worker, `await
 * init({module_or_path: bytes})` in Node. */
export const init = wasm.default;
