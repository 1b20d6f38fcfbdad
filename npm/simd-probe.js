// Whether this engine runs WebAssembly SIMD128: the bytes of a minimal module with a SIMD
// instruction in it (the wasm-feature-detect library's `simd` check: one function `[] → [v128]`,
// `i32.const 0; i8x16.splat; i8x16.popcnt`), which validates only where SIMD128 is supported.
// The package then loads simd/ (the covariance update's f64x2 kernels) or else scalar/ (the same
// code without SIMD: the same numbers to the bit, only slower).

const SIMD_PROBE = new Uint8Array([
  0, 97, 115, 109, 1, 0, 0, 0, 1, 5, 1, 96, 0, 1, 123, 3, 2, 1, 0, 10, 10, 1, 8, 0, 65, 0, 253, 15, 253, 98, 11,
]);

/** Whether this engine runs SIMD128 (then the `simd/` build is used, else `scalar/`). */
export const simd = WebAssembly.validate(SIMD_PROBE);
