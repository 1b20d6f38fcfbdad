//! `monoslam`: the command-line front end of the library.
//!
//! Exit status: 0 on success, 2 for bad input (a file that cannot be read or parsed, a bad
//! argument; the message names the file and the line or key), 1 when an output cannot be written.
//! Native only: in a wasm build (the tests of `wasm-pack test`) the binary is empty.

#[cfg(not(target_arch = "wasm32"))]
#[macro_use]
mod console;
#[cfg(not(target_arch = "wasm32"))]
mod args;
#[cfg(not(target_arch = "wasm32"))]
mod cli;
#[cfg(not(target_arch = "wasm32"))]
mod dataset_dir;
#[cfg(not(target_arch = "wasm32"))]
mod io;
#[cfg(not(target_arch = "wasm32"))]
mod merge;
#[cfg(not(target_arch = "wasm32"))]
mod output;
#[cfg(not(target_arch = "wasm32"))]
mod render_cmd;
#[cfg(not(target_arch = "wasm32"))]
mod run_cmd;
#[cfg(not(target_arch = "wasm32"))]
mod scene_cmd;
#[cfg(not(target_arch = "wasm32"))]
mod summary;
#[cfg(not(target_arch = "wasm32"))]
mod sweep;

#[cfg(not(target_arch = "wasm32"))]
mod track_cmd;
#[cfg(not(target_arch = "wasm32"))]
mod tune_cmd;

#[cfg(not(target_arch = "wasm32"))]
fn main() -> std::process::ExitCode {
    cli::main()
}

#[cfg(target_arch = "wasm32")]
fn main() {}
