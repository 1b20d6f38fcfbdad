// The Experiments panel as the suites drive it: its progress and readiness, its number boxes, the
// golden experiment uploaded, the sweep the builder makes for the cases, a run to its end; the
// tidy CSVs compared without their time column, and the native sweep to compare with.

import { spawnSync } from 'node:child_process';
import { readFile } from 'node:fs/promises';
import { existsSync, rmSync } from 'node:fs';
import path from 'node:path';
import { GOLDEN_EXPERIMENT, NATIVE, openPage, toggleLatencies } from './lib.mjs';

/** The lines of a tidy CSV without their last column (`time_ms`, the only one that differs
 * between runs; it is never quoted). */
export const withoutTime = (csv) => csv.split('\n').filter((l) => l !== '').map((l) => l.replace(/,[^,]*$/, ''));

/** The first line where two CSVs (without their time column) differ, or null. */
export function csvDifference(a, b) {
  const [x, y] = [withoutTime(a), withoutTime(b)];
  for (let i = 0; i < Math.max(x.length, y.length); i++) {
    if (x[i] !== y[i]) return `line ${i + 1}: ${x[i] ?? '(none)'} ≠ ${y[i] ?? '(none)'}`;
  }
  return null;
}

/** `monoslam sweep EXPERIMENT --out DIR` with the native build (in a fresh DIR): its
 * summary.csv, or null when the binary has not been built. */
export async function nativeSweep(experiment, dir) {
  if (!existsSync(NATIVE)) return null;
  rmSync(dir, { recursive: true, force: true });
  const r = spawnSync(NATIVE, ['sweep', experiment, '--out', dir], { encoding: 'utf8', timeout: 60000 });
  if (r.status !== 0) throw new Error(`monoslam sweep ${path.basename(experiment)} failed (${r.status}): ${(r.stderr || r.stdout).trim().split('\n').at(-1)}`);
  return readFile(path.join(dir, 'summary.csv'), 'utf8');
}

/** The Experiments panel's progress box (its data attributes) and the plot's. */
export const experimentState = (page) => page.evaluate(() => {
  const p = document.getElementById('exp-progress').dataset;
  const f = document.getElementById('exp-figure').dataset;
  return {
    state: p.state, done: Number(p.done ?? 0), total: Number(p.total ?? 0), workers: Number(p.workers ?? 0), slots: Number(p.slots ?? 0), failed: Number(p.failed ?? 0),
    kind: f.kind, points: Number(f.points), runs: Number(f.runs), label: document.getElementById('exp-progress-label').textContent,
  };
});

/** Waits until the panel has checked its experiment; resolves to its summary ({state, runs,
 * error}). */
export async function experimentReady(page) {
  await page.waitForFunction(() => ['ready', 'error'].includes(document.getElementById('exp-summary').dataset.state), null, { timeout: 15000 });
  return page.evaluate(() => {
    const error = document.getElementById('exp-error');
    return { ...document.getElementById('exp-summary').dataset, error: error.hidden ? null : error.textContent };
  });
}

/** Sets a number box of the panel as a user does (its value, then a change event). */
export async function setNumber(page, id, value) {
  await page.fill(`#${id}`, String(value));
  await page.dispatchEvent(`#${id}`, 'change');
}

/** Records, in the page, the Experiments panel's progress every 25 ms: window.__expSamples. */
export async function sampleExperiment(page) {
  await page.evaluate(() => {
    window.__expSamples = [];
    const take = () => {
      const p = document.getElementById('exp-progress').dataset;
      const f = document.getElementById('exp-figure').dataset;
      window.__expSamples.push({ t: performance.now(), state: p.state, done: Number(p.done), workers: Number(p.workers), runs: Number(f.runs), points: Number(f.points) });
    };
    clearInterval(window.__expSampler);
    window.__expSampler = setInterval(take, 25);
  });
}

/** toggleLatencies (lib.mjs) of the experiment JSON box: it opens or closes. */
export const jsonBoxLatencies = (page, n) => toggleLatencies(page, n, { selector: '#exp-json-box > summary', id: 'exp-json-box', prop: 'open', pause: 60 });

/** A page (openPage) on its Experiments tab. */
export async function openLab(browser, url) {
  const lab = await openPage(browser, url);
  await lab.click('#tab-experiments');
  return lab;
}

/** Uploads the golden experiment into the panel; resolves to its summary once checked. */
export async function uploadGolden(lab) {
  await lab.check('#exp-mode-upload');
  await lab.setInputFiles('#exp-upload', GOLDEN_EXPERIMENT);
  return experimentReady(lab);
}

/** Builds in the panel the sweep of the cases: the room, noise.pixel_std from 0.5 to 2 in 4
 * linear values, 3 seeds (12 runs); resolves to its summary once checked. */
export async function buildSweep(lab) {
  await lab.check('#exp-mode-build');
  await lab.selectOption('#exp-scene', 'room');
  await lab.selectOption('#exp-param', 'noise.pixel_std');
  await setNumber(lab, 'exp-from', 0.5);
  await setNumber(lab, 'exp-to', 2);
  await setNumber(lab, 'exp-values', 4);
  await lab.selectOption('#exp-spacing', 'linear');
  await setNumber(lab, 'exp-seeds', 3);
  return experimentReady(lab);
}

/** Runs the panel's experiment (Run) until it is no longer running; resolves to its state. */
export async function runExperiment(lab, timeout = 60000) {
  await lab.click('#exp-run');
  await lab.waitForFunction(() => document.getElementById('exp-progress').dataset.state !== 'running', null, { timeout });
  return experimentState(lab);
}
