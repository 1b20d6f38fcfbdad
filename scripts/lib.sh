# Shared set-up steps for scripts/serve and scripts/test: each installs what is missing and does
# nothing when it is there (see the README's Set-up section for why each step is so).
# shellcheck shell=bash

WASM_PACK_VERSION=0.15.1
export PATH="$PWD/node_modules/.bin:$HOME/.cargo/bin:$PATH"

step() { echo "== $*"; }

ensure_wasm_target() {
    if ! rustup target list --installed | grep -qx wasm32-unknown-unknown; then
        step "installing the wasm32-unknown-unknown target"
        rustup target add wasm32-unknown-unknown
    fi
}

ensure_wasm_pack() {
    if ! wasm-pack --version 2>/dev/null | grep -q " $WASM_PACK_VERSION$"; then
        step "installing wasm-pack $WASM_PACK_VERSION (cargo install, about 2 minutes)"
        cargo install wasm-pack --locked --version "$WASM_PACK_VERSION"
    fi
}

# The CLI must match the wasm-bindgen crate in Cargo.lock exactly, or wasm-pack builds its own.
ensure_wasm_bindgen_cli() {
    local want
    want=$(awk '/^name = "wasm-bindgen"$/{getline; gsub(/version = |"/,""); print; exit}' Cargo.lock)
    if ! wasm-bindgen --version 2>/dev/null | grep -q " $want$"; then
        step "installing wasm-bindgen-cli $want (cargo install, about 2.5 minutes)"
        # Not --locked: its lock file pins a webpki-roots the registry here lacks.
        cargo install wasm-bindgen-cli --version "$want"
    fi
}

# playwright-core (browser tests) and binaryen (npm's wasm-opt; Debian's breaks the module).
ensure_node_modules() {
    if [ ! -x node_modules/.bin/wasm-opt ] || [ ! -d node_modules/playwright-core ]; then
        step "npm ci (playwright-core, binaryen)"
        npm ci --no-audit --no-fund
    fi
}

ensure_chromium() {
    if [ ! -x /usr/bin/chromium ] || [ ! -x /usr/bin/chromedriver ]; then
        step "installing Debian's chromium and chromium-driver"
        local sudo=""
        [ "$(id -u)" -eq 0 ] || sudo="sudo"
        $sudo apt-get update -qq
        $sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium chromium-driver
    fi
}

# The style check of scripts/ needs Debian's shellcheck.
ensure_shellcheck() {
    if ! command -v shellcheck >/dev/null; then
        step "installing Debian's shellcheck"
        local sudo=""
        [ "$(id -u)" -eq 0 ] || sudo="sudo"
        $sudo apt-get update -qq
        $sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq shellcheck
    fi
}

# Builds pkg/ (release, wasm-opt from npm's binaryen) for the page.
build_pkg() {
    step "building pkg/ with wasm-pack"
    wasm-pack build --release --target web --out-dir pkg --no-pack
}
