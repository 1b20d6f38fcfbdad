// Assembles the npm package `monoslam` into a directory from this template (npm/) and the two
// wasm builds of scripts/build-pkg (pkg/ with SIMD128, pkg-scalar/ without); scripts/npm-pack
// runs it and then `npm pack`. The entries' export lists come from the bindings' .d.ts, so that a
// new binding is exported without editing them.
//
//   node npm/assemble.mjs OUT_DIR

import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const root = path.resolve(here, '..');
const out = path.resolve(process.argv[2] ?? path.join(root, 'out/npm/monoslam'));

const cargo = fs.readFileSync(path.join(root, 'Cargo.toml'), 'utf8');
const version = cargo.split(/^\[/m).find((s) => s.startsWith('package]'))?.match(/^version\s*=\s*"([^"]+)"/m)?.[1];
if (!version) throw new Error("Cargo.toml: no [package] version");

const builds = { simd: path.join(root, 'pkg'), scalar: path.join(root, 'pkg-scalar') };
for (const dir of Object.values(builds)) {
  if (!fs.existsSync(path.join(dir, 'monoslam_bg.wasm'))) {
    throw new Error(`${path.relative(root, dir)}/ has no wasm build: run scripts/build-pkg first`);
  }
}

// What the bindings export: values (classes, functions) and types (interfaces, type aliases),
// less wasm-bindgen's initialisation (the entries do it) and the start function (run by it).
const dts = fs.readFileSync(path.join(builds.simd, 'monoslam.d.ts'), 'utf8');
const internal = new Set(['initSync', 'start', 'InitInput', 'InitOutput', 'SyncInitInput']);
const values = [];
const types = [];
for (const [, kind, name] of dts.matchAll(/^export (?:declare )?(class|function|const|interface|type|enum) (\w+)/gm)) {
  if (internal.has(name)) continue;
  (kind === 'interface' || kind === 'type' ? types : values).push(name);
}
if (!values.includes('Runner') || !types.includes('Report')) {
  throw new Error('pkg/monoslam.d.ts lacks Runner or Report: is it the current build?');
}

fs.rmSync(out, { recursive: true, force: true });
fs.mkdirSync(out, { recursive: true });
for (const f of ['index.js', 'node.js', 'index.d.ts']) {
  const sep = f.endsWith('.js') ? ', ' : ',\n    ';
  const text = fs.readFileSync(path.join(here, f), 'utf8');
  fs.writeFileSync(path.join(out, f), text.replace('@@VALUES@@', values.join(sep)).replace('@@TYPES@@', types.join(sep)));
}
for (const f of ['simd-probe.js', 'README.md']) {
  fs.copyFileSync(path.join(here, f), path.join(out, f));
}
// The licences are the crate's, at the repository's root: one copy for crates.io and npm.
for (const f of ['LICENSE-MIT', 'LICENSE-APACHE']) {
  fs.copyFileSync(path.join(here, '..', f), path.join(out, f));
}
const pkg = JSON.parse(fs.readFileSync(path.join(here, 'package.json'), 'utf8'));
pkg.version = version;
fs.writeFileSync(path.join(out, 'package.json'), `${JSON.stringify(pkg, null, 2)}\n`);
for (const [name, dir] of Object.entries(builds)) {
  fs.mkdirSync(path.join(out, name));
  const files = ['monoslam.js', 'monoslam_bg.wasm', ...(name === 'simd' ? ['monoslam.d.ts'] : [])];
  for (const f of files) fs.copyFileSync(path.join(dir, f), path.join(out, name, f));
}
console.log(`${path.relative(root, out) || out}: monoslam ${version}, ${values.length} exports and ${types.length} types`);
