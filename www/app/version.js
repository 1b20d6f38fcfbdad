// The version the page shows in the Help's head ("monoslam <version>"): the crate's, read from
// Cargo.toml at the repository's root beside index.html — the one place it is written (the wasm
// package is built with wasm-pack --no-pack, so pkg/ has no package.json). Where the file cannot be
// had (the page served without it), the line stays hidden and nothing else changes.

import { $ } from '../views/dom.js';

/** Cargo.toml, from www/app/. */
const CARGO_TOML = new URL('../../Cargo.toml', import.meta.url);

/** The `version` of the `[package]` table of a Cargo.toml's text, or null. */
export function packageVersion(text) {
  let inPackage = false;
  for (const raw of text.split('\n')) {
    const line = raw.replace(/#.*/, '').trim();
    if (line.startsWith('[')) inPackage = line === '[package]';
    const m = inPackage && line.match(/^version\s*=\s*"([^"]+)"$/);
    if (m) return m[1];
  }
  return null;
}

/** Fills the Help's version line (#version); resolves once it is there or known to be missing.
 * Never rejects: the page runs without it. */
export async function loadVersion() {
  const el = $('version');
  try {
    const response = await fetch(CARGO_TOML);
    const version = response.ok ? packageVersion(await response.text()) : null;
    if (version === null) return;
    el.textContent = `monoslam ${version}`;
    el.dataset.version = version;
    el.hidden = false;
  } catch {
    // no Cargo.toml where the page is served: no version line
  }
}
