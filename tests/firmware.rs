//! The embedded core (issue 25): examples/firmware runs the filter `no_std` on a Cortex-M7 under
//! QEMU (`mps2-an500`), and its final poses equal the host's, from the same code
//! (`examples/firmware/src/run.rs`, included here) over the same files, to 1e-9. docs/embedded.md
//! quotes the firmware's size, heap and instruction counts; they must stay within 25 % of what it
//! prints.
//!
//! Needs the `thumbv7em-none-eabihf` target and Debian's `qemu-system-arm`: `bash scripts/test`
//! installs both. Without them this test fails and says so; it never passes by skipping.
#![cfg(not(target_arch = "wasm32"))]

extern crate alloc;

#[allow(dead_code)]
mod run {
    include!("../examples/firmware/src/run.rs");
}

use std::path::{Path, PathBuf};
use std::process::Command;

const MANIFEST_DIR: &str = env!("CARGO_MANIFEST_DIR");

/// Builds the firmware (its own target directory: it does not wait on this test's build lock)
/// and returns the ELF's path.
fn build_firmware() -> PathBuf {
    let dir = Path::new(MANIFEST_DIR).join("examples/firmware");
    let target_dir = Path::new(MANIFEST_DIR).join("target/firmware");
    // Cargo reads examples/firmware/.cargo/config.toml (the target, the CPU, the linker script)
    // only when run from there.
    let out = Command::new(env!("CARGO"))
        .args(["build", "--release", "--locked", "--quiet"])
        .current_dir(&dir)
        .env("CARGO_TARGET_DIR", &target_dir)
        .env_remove("RUSTFLAGS")
        .env_remove("CARGO_ENCODED_RUSTFLAGS")
        .output()
        .expect("cargo runs");
    assert!(
        out.status.success(),
        "building examples/firmware failed (is the thumbv7em-none-eabihf target installed? \
         `rustup target add thumbv7em-none-eabihf`, or run `bash scripts/test` once):\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    target_dir.join("thumbv7em-none-eabihf/release/monoslam-firmware")
}

/// Runs the firmware under QEMU, as its `.cargo/config.toml` runner does, and returns its output.
fn run_in_qemu(elf: &Path) -> String {
    let out = Command::new("qemu-system-arm")
        .args(["-machine", "mps2-an500", "-cpu", "cortex-m7", "-nographic", "-monitor", "none", "-serial", "none"])
        .args(["-semihosting-config", "enable=on,target=native", "-icount", "shift=0", "-kernel"])
        .arg(elf)
        .output()
        .unwrap_or_else(|e| {
            panic!(
                "qemu-system-arm did not run ({e}): install Debian's qemu-system-arm, or run `bash scripts/test` once"
            )
        });
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(out.status.success(), "the firmware failed under QEMU:\n{text}{}", String::from_utf8_lossy(&out.stderr));
    text
}

/// The numbers after `key` on the line that starts with `prefix`.
fn field(output: &str, prefix: &str, key: &str) -> f64 {
    let line =
        output.lines().find(|l| l.starts_with(prefix)).unwrap_or_else(|| panic!("no `{prefix}` line in:\n{output}"));
    let words: Vec<&str> = line.split_whitespace().collect();
    let at = words.iter().position(|w| *w == key).unwrap_or_else(|| panic!("no `{key}` in `{line}`"));
    words[at + 1].parse().unwrap_or_else(|e| panic!("`{line}`: {key}: {e}"))
}

/// A number docs/embedded.md gives in the table row that starts with `row`, column `col` (0-based
/// after the row's name), written with thousands separators.
fn documented(docs: &str, row: &str, col: usize) -> f64 {
    let line = docs.lines().find(|l| l.starts_with(row)).unwrap_or_else(|| panic!("docs/embedded.md: no row `{row}`"));
    let cell = line.split('|').map(str::trim).filter(|c| !c.is_empty()).nth(col + 1).unwrap();
    let digits: String =
        cell.chars().take_while(|c| c.is_ascii_digit() || *c == ',' || *c == '.').filter(|c| *c != ',').collect();
    digits.parse().unwrap_or_else(|e| panic!("docs/embedded.md: `{row}` column {col}: `{cell}`: {e}"))
}

#[test]
fn the_firmware_under_qemu_gives_the_hosts_poses() {
    // The host's products without fused multiply-adds, as the Cortex-M's (the scalar kernels).
    monoslam::linalg::Isa::choose(monoslam::linalg::Isa::Scalar).unwrap();
    let output = run_in_qemu(&build_firmware());
    println!("{output}");
    let docs = std::fs::read_to_string(Path::new(MANIFEST_DIR).join("docs/embedded.md")).unwrap();
    let per_tick = field(&output, "calibration", "instructions") / field(&output, "calibration", "ticks");
    for set in &run::TRACK_SETS {
        let host = run::run(set, &mut || 0, &mut || {}).unwrap();
        let line = output
            .lines()
            .find(|l| l.starts_with(&format!("pose {} ", set.name)))
            .unwrap_or_else(|| panic!("no pose for {} in:\n{output}", set.name));
        let got: Vec<f64> = line.split_whitespace().skip(2).map(|w| w.parse().unwrap()).collect();
        let e = &host.last;
        let want: Vec<f64> = [f64::from(e.frame)].into_iter().chain(e.position).chain(e.rotation).collect();
        assert_eq!(got.len(), want.len(), "{line}");
        for (k, (g, w)) in got.iter().zip(&want).enumerate() {
            assert!(
                (g - w).abs() <= 1e-9,
                "{}: value {k}: QEMU {g}, host {w} (differ by {:e})",
                set.name,
                (g - w).abs()
            );
        }
        let prefix = format!("cost {} ", set.name);
        assert_eq!(field(&output, &prefix, "features"), e.features_in_state as f64);
        assert_eq!(field(&output, &prefix, "frames"), host.step_costs.len() as f64);

        // The docs' table: heap (bytes) and instructions per step (mean) for this set.
        let row = format!("| {} features", e.features_in_state);
        let heap = field(&output, &prefix, "heap_peak_bytes");
        let instructions = field(&output, &prefix, "ticks_per_step_mean") * per_tick;
        for (what, measured, doc) in [
            ("heap", heap, documented(&docs, &row, 0)),
            ("instructions per step", instructions, documented(&docs, &row, 1)),
        ] {
            assert!(
                (doc - measured).abs() <= 0.25 * measured,
                "docs/embedded.md says {doc} for the {what} at {} features; the firmware measures {measured}",
                e.features_in_state
            );
        }
    }
    let text = field(&output, "size", "text");
    let documented_text = documented(&docs, "| code (`.text`)", 0);
    assert!(
        (documented_text - text).abs() <= 0.25 * text,
        "docs/embedded.md: code size {documented_text}, measured {text}"
    );
}
