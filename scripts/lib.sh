# Shared set-up steps for scripts/serve and scripts/test: each installs what is missing and does
# nothing when it is there (see the README's Set-up section for why each step is so).
#
# MONOSLAM_DRY_RUN=1: every install step prints the command it would run ("would run: ...") instead
# of running it; what is missing is still detected for real. tests/setup.rs runs these functions in
# a dry run against stub commands, with MONOSLAM_CHROMIUM_DIR for /usr/bin (read only in a dry run).
# shellcheck shell=bash

WASM_PACK_VERSION=0.15.1
export PATH="$PWD/node_modules/.bin:$HOME/.cargo/bin:$PATH"

step() { echo "== $*"; }

dry_run() { [ "${MONOSLAM_DRY_RUN:-}" = 1 ]; }

# Runs an install command, or prints it in a dry run; a missing command is named, not run.
install_cmd() {
    if ! command -v "$1" >/dev/null; then
        echo "!! $1 not found; it is needed to run: $*" >&2
        return 1
    fi
    if dry_run; then
        echo "would run: $*"
    else
        "$@"
    fi
}

# Debian packages: apt-get as root, through sudo for a user who has it; else says what to install.
apt_install() {
    local sudo=()
    if ! command -v apt-get >/dev/null; then
        echo "!! no apt-get here: install $* (Debian's package names) by hand, then run this again" >&2
        return 1
    fi
    if [ "$(id -u)" != 0 ]; then
        if ! command -v sudo >/dev/null; then
            echo "!! installing Debian's $* needs root, and there is no sudo here: run this as root," \
                "or have root run 'apt-get install $*', then run this again" >&2
            return 1
        fi
        sudo=(sudo)
    fi
    install_cmd "${sudo[@]}" apt-get update -qq \
        && install_cmd "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "$@"
}

# `grep -x … >/dev/null`, not `grep -q`: -q exits at the first match, and a target listed after it
# then makes rustup (or the test's stub) die of SIGPIPE, which pipefail takes for "not installed".
ensure_wasm_target() {
    if ! rustup target list --installed | grep -x wasm32-unknown-unknown >/dev/null; then
        step "installing the wasm32-unknown-unknown target"
        install_cmd rustup target add wasm32-unknown-unknown
    fi
}

# The two cargo installs are most of a first set-up: about 18 minutes together on 2 cores.
ensure_wasm_pack() {
    if ! wasm-pack --version 2>/dev/null | grep -q " $WASM_PACK_VERSION$"; then
        step "installing wasm-pack $WASM_PACK_VERSION (cargo install, several minutes)"
        install_cmd cargo install wasm-pack --locked --version "$WASM_PACK_VERSION"
    fi
}

# The CLI must match the wasm-bindgen crate in Cargo.lock exactly, or wasm-pack builds its own.
ensure_wasm_bindgen_cli() {
    local want
    want=$(awk '/^name = "wasm-bindgen"$/{getline; gsub(/version = |"/,""); print; exit}' Cargo.lock)
    if [ -z "$want" ]; then
        echo "!! no wasm-bindgen in Cargo.lock" >&2
        return 1
    fi
    if ! wasm-bindgen --version 2>/dev/null | grep -q " $want$"; then
        step "installing wasm-bindgen-cli $want (cargo install, several minutes)"
        # Not --locked: its lock file pins a webpki-roots the registry here lacks.
        install_cmd cargo install wasm-bindgen-cli --version "$want"
    fi
}

# playwright-core (browser tests) and binaryen (npm's wasm-opt; Debian's breaks the module).
ensure_node_modules() {
    if [ ! -x node_modules/.bin/wasm-opt ] || [ ! -d node_modules/playwright-core ] || [ ! -x node_modules/.bin/tsc ]; then
        step "npm ci (playwright-core, binaryen, typescript)"
        install_cmd npm ci --no-audit --no-fund
    fi
}

# The browser test runs /usr/bin/chromium, where apt-get puts it.
ensure_chromium() {
    local dir=/usr/bin
    if dry_run; then dir=${MONOSLAM_CHROMIUM_DIR:-/usr/bin}; fi
    if [ ! -x "$dir/chromium" ] || [ ! -x "$dir/chromedriver" ]; then
        step "installing Debian's chromium and chromium-driver"
        apt_install chromium chromium-driver
    fi
}

# The embedded core's build (thumbv7em-none-eabihf: Cortex-M4F/M7F) and its run under QEMU
# (tests/firmware.rs, docs/embedded.md).
ensure_embedded_target() {
    if ! rustup target list --installed | grep -x thumbv7em-none-eabihf >/dev/null; then
        step "installing the thumbv7em-none-eabihf target (the embedded core)"
        install_cmd rustup target add thumbv7em-none-eabihf
    fi
}

ensure_qemu() {
    if ! command -v qemu-system-arm >/dev/null; then
        step "installing Debian's qemu-system-arm (the firmware's test board)"
        apt_install qemu-system-arm
    fi
}

# The style check of scripts/ needs Debian's shellcheck.
ensure_shellcheck() {
    if ! command -v shellcheck >/dev/null; then
        step "installing Debian's shellcheck"
        apt_install shellcheck
    fi
}

# Builds the page's two wasm packages (release, wasm-opt from npm's binaryen): pkg/ with SIMD128
# (.cargo/config.toml's flags) and pkg-scalar/ without, for browsers that lack it (the page picks
# one at load, www/worker/wasm-loader.js). The scalar build has its own target directory, so that the
# two flag sets do not rebuild each other's crates.
build_pkg() {
    step "building pkg/ (SIMD128) with wasm-pack"
    # The bindings alone (feature `wasm`), without the command line's codecs.
    local features=(-- --no-default-features --features wasm)
    local build=(wasm-pack build --release --target web --out-dir pkg --no-pack . "${features[@]}")
    local scalar=(env RUSTFLAGS="-C target-feature=-simd128" CARGO_TARGET_DIR=target/wasm-scalar
        wasm-pack build --release --target web --out-dir pkg-scalar --no-pack . "${features[@]}")
    if dry_run; then echo "would run: ${build[*]}"; else "${build[@]}" || return 1; fi
    step "building pkg-scalar/ (no SIMD) with wasm-pack"
    if dry_run; then echo "would run: ${scalar[*]}"; else "${scalar[@]}"; fi
}

# examples/firmware is its own package (tests/firmware.rs builds and runs it): rustfmt and clippy
# from its directory, where its .cargo/config.toml sets the target.
firmware_style() {
    (cd examples/firmware && cargo fmt --check && CARGO_TARGET_DIR=../../target/firmware \
        cargo clippy --locked --release -- -D warnings)
}

# The pure core, as `cargo add monoslam --no-default-features` gives it: its dependency tree has no
# JS binding, command line or image codec crate, and none that needs std. (That it compiles, the
# clippy check without default features says on the host; tests/firmware.rs builds it `no_std` for
# a Cortex-M, links and runs it.)
lean_core() {
    local tree bad
    tree=$(cargo tree --locked --no-default-features -e normal --prefix none) || return 1
    bad=$(grep -E '^(wasm-bindgen|js-sys|web-sys|serde-wasm-bindgen|console_error_panic_hook|clap|anyhow|rayon|plotters|png|jpeg-decoder|zune-jpeg|image|optical-flow-lk|yaml-rust2) ' <<<"$tree" | sort -u)
    if [ -n "$bad" ]; then
        echo "!! the core without default features depends on: $bad"
        return 1
    fi
    echo "the core without default features: $(awk '{print $1}' <<<"$tree" | sort -u | wc -l) crates, none of them bindings, CLI, codecs or std-only"
}

