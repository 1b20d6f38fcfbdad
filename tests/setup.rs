//! The set-up steps of `scripts/lib.sh`, run by bash against a fake `PATH` of stub commands that
//! log how they were called: in a dry run (`MONOSLAM_DRY_RUN=1`), what each machine installs — as
//! root, as a user with sudo, as a user without — and that nothing runs when everything is there;
//! without a dry run, that the printed commands are the ones run.
#![cfg(all(unix, not(target_arch = "wasm32")))]

use std::fs;
use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::process::Command;

const STEPS: &str = "ensure_wasm_target && ensure_wasm_pack && ensure_wasm_bindgen_cli && ensure_node_modules \
                     && ensure_chromium && ensure_shellcheck && ensure_embedded_target && ensure_qemu";
/// The same without Chromium, whose real location (/usr/bin) is what a run that is not dry checks.
const STEPS_BUT_CHROMIUM: &str = "ensure_wasm_target && ensure_wasm_pack && ensure_wasm_bindgen_cli && ensure_node_modules && ensure_shellcheck \
     && ensure_embedded_target && ensure_qemu";
const APT_CHROMIUM: &str = "env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium chromium-driver";
const APT_SHELLCHECK: &str = "env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq shellcheck";
const APT_QEMU: &str = "env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq qemu-system-arm";

fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The wasm-bindgen version in Cargo.lock, which the CLI must match.
fn wasm_bindgen_version() -> String {
    let lock = fs::read_to_string(repo().join("Cargo.lock")).unwrap();
    let mut lines = lock.lines();
    lines.find(|l| *l == "name = \"wasm-bindgen\"").expect("wasm-bindgen in Cargo.lock");
    let v = lines.next().unwrap().strip_prefix("version = \"").unwrap().strip_suffix('"').unwrap();
    v.to_string()
}

/// A real executable on the test's own PATH.
fn real(name: &str) -> PathBuf {
    let path = std::env::var_os("PATH").expect("PATH");
    std::env::split_paths(&path).map(|d| d.join(name)).find(|p| p.is_file()).unwrap_or_else(|| panic!("{name} on PATH"))
}

/// A scratch machine: `bin/` is the whole PATH (stubs, plus the real grep and awk the detection
/// uses), `work/` the current directory (with the repo's Cargo.lock), `home/` HOME, `chromium/` the
/// dry run's stand-in for /usr/bin, `calls.log` every stub's arguments, one call a line.
struct Machine {
    dir: PathBuf,
    bin: PathBuf,
    work: PathBuf,
}

struct Outcome {
    ok: bool,
    stdout: String,
    stderr: String,
    calls: Vec<String>,
}

impl Outcome {
    /// The commands a dry run printed, in order.
    fn would_run(&self) -> Vec<&str> {
        self.stdout.lines().filter_map(|l| l.strip_prefix("would run: ")).collect()
    }

    /// The calls of the stubs that are not detection (`id -u`, `rustup target list --installed`, `--version`).
    fn installs(&self) -> Vec<&str> {
        let detection = |c: &&str| *c == "id -u" || *c == "rustup target list --installed" || c.ends_with(" --version");
        self.calls.iter().map(String::as_str).filter(|c| !detection(c)).collect()
    }
}

impl Machine {
    fn new(name: &str) -> Machine {
        let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("setup-{name}"));
        let _ = fs::remove_dir_all(&dir);
        let (bin, work) = (dir.join("bin"), dir.join("work"));
        for d in [&bin, &work, &dir.join("home"), &dir.join("chromium")] {
            fs::create_dir_all(d).unwrap();
        }
        fs::copy(repo().join("Cargo.lock"), work.join("Cargo.lock")).unwrap();
        for tool in ["grep", "awk"] {
            std::os::unix::fs::symlink(real(tool), bin.join(tool)).unwrap();
        }
        Machine { dir, bin, work }
    }

    /// An executable at `path` that logs its name and arguments and prints `output`.
    fn script(&self, path: &Path, output: &str) {
        let name = path.file_name().unwrap().to_str().unwrap();
        let log = self.dir.join("calls.log");
        let mut text = format!("#!{}\nprintf '%s\\n' \"{name} $*\" >> '{}'\n", real("bash").display(), log.display());
        if !output.is_empty() {
            text += &format!("printf '%s\\n' '{output}'\n");
        }
        fs::write(path, text).unwrap();
        fs::set_permissions(path, fs::Permissions::from_mode(0o755)).unwrap();
    }

    fn stub(&self, name: &str, output: &str) -> &Machine {
        self.script(&self.bin.join(name), output);
        self
    }

    /// What every fresh machine has: rustup without the wasm target, cargo, npm and apt-get.
    fn fresh(name: &str, uid: u32, sudo: bool) -> Machine {
        let m = Machine::new(name);
        m.stub("id", &uid.to_string())
            .stub("rustup", "x86_64-unknown-linux-gnu")
            .stub("cargo", "")
            .stub("npm", "")
            .stub("apt-get", "")
            .stub("env", "");
        if sudo {
            m.stub("sudo", "");
        }
        m
    }

    /// Everything the set-up installs, at the versions it wants.
    fn install_everything(&self) {
        self.stub("rustup", "x86_64-unknown-linux-gnu\nwasm32-unknown-unknown\nthumbv7em-none-eabihf")
            .stub("wasm-pack", "wasm-pack 0.15.1")
            .stub("wasm-bindgen", &format!("wasm-bindgen {}", wasm_bindgen_version()))
            .stub("shellcheck", "")
            .stub("qemu-system-arm", "");
        fs::create_dir_all(self.work.join("node_modules/.bin")).unwrap();
        fs::create_dir_all(self.work.join("node_modules/playwright-core")).unwrap();
        self.script(&self.work.join("node_modules/.bin/wasm-opt"), "");
        self.script(&self.work.join("node_modules/.bin/tsc"), "");
        self.script(&self.dir.join("chromium/chromium"), "");
        self.script(&self.dir.join("chromium/chromedriver"), "");
    }

    /// Sources scripts/lib.sh as scripts/test does and runs `steps`, with nothing of the test's
    /// environment but what is set here.
    fn run(&self, dry: bool, steps: &str) -> Outcome {
        let _ = fs::remove_file(self.dir.join("calls.log"));
        let mut cmd = Command::new(real("bash"));
        cmd.env_clear()
            .current_dir(&self.work)
            .env("PATH", &self.bin)
            .env("HOME", self.dir.join("home"))
            .env("MONOSLAM_CHROMIUM_DIR", self.dir.join("chromium"))
            .arg("-c")
            .arg(format!("set -uo pipefail\nsource \"$1\"\n{steps}"))
            .arg("setup-test")
            .arg(repo().join("scripts/lib.sh"));
        if dry {
            cmd.env("MONOSLAM_DRY_RUN", "1");
        }
        let out = cmd.output().unwrap();
        let calls = fs::read_to_string(self.dir.join("calls.log")).unwrap_or_default();
        Outcome {
            ok: out.status.success(),
            stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
            stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
            calls: calls.lines().map(str::to_string).collect(),
        }
    }
}

/// Everything a fresh machine installs, in order, with `sudo` before the apt-get lines.
fn fresh_installs(sudo: &str) -> Vec<String> {
    vec![
        "rustup target add wasm32-unknown-unknown".to_string(),
        "cargo install wasm-pack --locked --version 0.15.1".to_string(),
        format!("cargo install wasm-bindgen-cli --version {}", wasm_bindgen_version()),
        "npm ci --no-audit --no-fund".to_string(),
        format!("{sudo}apt-get update -qq"),
        format!("{sudo}{APT_CHROMIUM}"),
        format!("{sudo}apt-get update -qq"),
        format!("{sudo}{APT_SHELLCHECK}"),
        "rustup target add thumbv7em-none-eabihf".to_string(),
        format!("{sudo}apt-get update -qq"),
        format!("{sudo}{APT_QEMU}"),
    ]
}

#[test]
fn nothing_installed_as_root_prints_every_install_and_no_sudo() {
    // sudo is there but root does not need it.
    let m = Machine::fresh("root", 0, true);
    let o = m.run(true, STEPS);
    assert!(o.ok, "{}{}", o.stdout, o.stderr);
    assert_eq!(o.would_run(), fresh_installs(""), "{}", o.stdout);
    assert_eq!(o.stdout.lines().filter(|l| l.starts_with("== ")).count(), 8, "one step line per step: {}", o.stdout);
    assert!(o.installs().is_empty(), "a dry run ran {:?}", o.installs());
    assert!(o.calls.iter().any(|c| c == "id -u"), "root is detected with id -u: {:?}", o.calls);
}

#[test]
fn nothing_installed_as_a_user_with_sudo_prints_apt_get_through_sudo() {
    let m = Machine::fresh("sudo-user", 1000, true);
    let o = m.run(true, STEPS);
    assert!(o.ok, "{}{}", o.stdout, o.stderr);
    assert_eq!(o.would_run(), fresh_installs("sudo "), "{}", o.stdout);
    assert!(o.installs().is_empty(), "a dry run ran {:?}", o.installs());
}

#[test]
fn a_user_without_sudo_is_told_what_to_install() {
    let m = Machine::fresh("no-sudo", 1000, false);
    // The steps that need no root still work.
    let o = m.run(true, "ensure_wasm_target && ensure_wasm_pack && ensure_wasm_bindgen_cli && ensure_node_modules");
    assert!(o.ok, "{}{}", o.stdout, o.stderr);
    assert_eq!(o.would_run(), fresh_installs("")[..4]);
    for (step, packages) in [
        ("ensure_chromium", "chromium chromium-driver"),
        ("ensure_shellcheck", "shellcheck"),
        ("ensure_qemu", "qemu-system-arm"),
    ] {
        let o = m.run(true, step);
        assert!(!o.ok, "{step} succeeded without root or sudo: {}", o.stdout);
        assert!(o.would_run().is_empty(), "{step} printed {:?}", o.would_run());
        assert!(o.stderr.contains(&format!("apt-get install {packages}'")), "{step}: {}", o.stderr);
        assert!(o.stderr.contains("run this as root") && o.stderr.contains("no sudo"), "{step}: {}", o.stderr);
        assert!(!o.stderr.contains("command not found"), "{step}: {}", o.stderr);
        assert!(o.installs().is_empty(), "{step} ran {:?}", o.installs());
    }
    // As scripts/test chains them: the chain stops at Chromium.
    let o = m.run(true, STEPS);
    assert!(!o.ok);
    assert_eq!(o.would_run(), fresh_installs("")[..4]);
}

#[test]
fn no_apt_get_or_no_cargo_is_named() {
    let m = Machine::fresh("no-apt", 0, true);
    fs::remove_file(m.bin.join("apt-get")).unwrap();
    fs::remove_file(m.bin.join("cargo")).unwrap();
    let o = m.run(true, "ensure_shellcheck");
    assert!(!o.ok);
    assert!(o.stderr.contains("no apt-get here: install shellcheck"), "{}", o.stderr);
    let o = m.run(true, "ensure_wasm_pack");
    assert!(!o.ok);
    assert!(o.stderr.contains("cargo not found; it is needed to run: cargo install wasm-pack"), "{}", o.stderr);
    assert!(!o.stderr.contains("command not found"), "{}", o.stderr);
}

#[test]
fn everything_installed_runs_no_step() {
    // A user without sudo: any apt-get step would fail.
    let m = Machine::fresh("all-there", 1000, false);
    m.install_everything();
    let o = m.run(true, STEPS);
    assert!(o.ok, "{}{}", o.stdout, o.stderr);
    assert_eq!(o.stdout, "", "nothing to do, nothing said");
    assert!(o.installs().is_empty(), "{:?}", o.installs());
    // The versions were asked, so they were what made the steps skip.
    assert!(o.calls.iter().any(|c| c == "wasm-pack --version"), "{:?}", o.calls);
    assert!(o.calls.iter().any(|c| c == "wasm-bindgen --version"), "{:?}", o.calls);
    // Not a dry run either.
    let o = m.run(false, STEPS_BUT_CHROMIUM);
    assert!(o.ok, "{}{}", o.stdout, o.stderr);
    assert_eq!(o.stdout, "");
    assert!(o.installs().is_empty(), "{:?}", o.installs());
}

#[test]
fn wrong_versions_are_reinstalled() {
    let m = Machine::fresh("old", 1000, true);
    m.install_everything();
    m.stub("wasm-pack", "wasm-pack 0.14.0").stub("wasm-bindgen", "wasm-bindgen 0.2.99");
    let o = m.run(true, STEPS);
    assert!(o.ok, "{}{}", o.stdout, o.stderr);
    assert_eq!(o.would_run(), fresh_installs("")[1..3]);
    // Half of the node modules is not enough.
    fs::remove_dir(m.work.join("node_modules/playwright-core")).unwrap();
    let o = m.run(true, "ensure_node_modules");
    assert_eq!(o.would_run(), ["npm ci --no-audit --no-fund"]);
}

#[test]
fn without_a_dry_run_the_printed_commands_are_the_ones_run() {
    for (uid, sudo) in [(0, ""), (1000, "sudo ")] {
        let m = Machine::fresh(&format!("real-{uid}"), uid, true);
        let dry = m.run(true, STEPS_BUT_CHROMIUM);
        let real = m.run(false, STEPS_BUT_CHROMIUM);
        assert!(dry.ok && real.ok, "{}{}", real.stdout, real.stderr);
        assert!(real.would_run().is_empty());
        assert_eq!(dry.would_run().len(), 9);
        assert_eq!(dry.would_run(), real.installs(), "uid {uid}");
        assert_eq!(real.installs().last().unwrap(), &format!("{sudo}{APT_QEMU}"));
    }
}

#[test]
fn the_chromium_dir_is_only_looked_elsewhere_in_a_dry_run() {
    // MONOSLAM_CHROMIUM_DIR points at an empty directory: a dry run installs; a real run looks
    // at /usr/bin, where the browser test runs Chromium from.
    let m = Machine::fresh("chromium-dir", 1000, true);
    assert_eq!(m.run(true, "ensure_chromium").would_run(), fresh_installs("sudo ")[4..6]);
    let at_usr_bin = ["/usr/bin/chromium", "/usr/bin/chromedriver"].iter().all(|p| Path::new(p).exists());
    let o = m.run(false, "ensure_chromium");
    assert!(o.ok, "{}{}", o.stdout, o.stderr);
    let want: Vec<String> = if at_usr_bin { vec![] } else { fresh_installs("sudo ")[4..6].to_vec() };
    assert_eq!(o.installs(), want);
}
