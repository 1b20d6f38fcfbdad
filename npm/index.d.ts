// The types of the package, for both entries (browser and Node). The classes, functions and
// interfaces are those of the wasm bindings (simd/monoslam.d.ts, written by wasm-bindgen from the
// Rust crate's src/wasm, with the interfaces of src/wasm/types.rs).

export {
    @@VALUES@@
} from './simd/monoslam.js';

export type {
    @@TYPES@@
} from './simd/monoslam.js';

/** Whether this engine runs WebAssembly SIMD128: the `simd/` build is used if so, else `scalar/`
 * (the same numbers, slower). */
export declare const simd: boolean;

/** Loads the wasm; call it once, before anything else, in a browser or a bundle (in Node it
 * resolves at once: the wasm is loaded on import). `wasm`: where to get it instead of the
 * package's own file. */
export default function init(wasm?: string | URL | Response | BufferSource | WebAssembly.Module): Promise<void>;
