// The consistency study (examples/experiments/consistency.json: 3 linearisations × 3 EuRoC paths ×
// truth/rest × 20 seeds = 360 runs) run in the page's Experiments tab, as a user would: how long it
// takes, the table of the points, the per-frame position NEES of a few points with the χ² band of
// their 20-run mean and the share of frames inside it, printed as JSON; screenshots at a laptop's
// width and a phone's. Run from the repository root after scripts/build-pkg (it takes minutes):
//   node tests/browser/consistency-shots.mjs
// Screenshots go to out/screenshots/consistency-<width>*.png.

import { chromium } from 'playwright-core';
import { mkdir } from 'node:fs/promises';
import path from 'node:path';
import { ROOT, CHROMIUM, CHROMIUM_ARGS, startServer } from './harness.mjs';

const SHOTS = path.join(ROOT, 'out', 'screenshots');
/** The points whose NEES is drawn (by their label's parts); the third is shot. */
const SHOWN = [
  ['MH01', 'init_from_truth=true', 'standard'],
  ['MH01', 'init_from_truth=true', 'observability_constrained'],
  ['V102', 'init_from_truth=true', 'observability_constrained'],
  ['V101', 'init_from_truth=false', 'observability_constrained'],
];

async function main() {
  await mkdir(SHOTS, { recursive: true });
  const { child, base } = await startServer();
  const browser = await chromium.launch({ executablePath: CHROMIUM, args: CHROMIUM_ARGS });
  const problems = [];
  try {
    const page = await browser.newPage({ viewport: { width: 1366, height: 900 } });
    page.on('console', (m) => m.type() === 'error' && problems.push(m.text()));
    page.on('pageerror', (e) => problems.push(e.message));
    await page.goto(`${base}/?tab=experiments&exp=consistency.json`);
    await page.click('#guide-close'); // the first visit's overlay: "Got it"
    await page.waitForFunction(() => document.getElementById('exp-summary').dataset.state === 'ready', null, { timeout: 30000 });
    const summary = await page.textContent('#exp-summary');
    const t0 = Date.now();
    await page.click('#exp-run');
    let said = 0;
    for (;;) {
      const p = await page.evaluate(() => ({ ...document.getElementById('exp-progress').dataset, label: document.getElementById('exp-progress-label').textContent }));
      if (p.state !== 'running') break;
      if (Date.now() - said > 30000) {
        said = Date.now();
        console.error(p.label);
      }
      await page.waitForTimeout(1000);
    }
    const seconds = (Date.now() - t0) / 1000;
    const progress = await page.textContent('#exp-progress-label');
    await page.selectOption('#exp-metric', 'mean_nees');
    await page.selectOption('#exp-frame-column', 'nees');
    const labels = await page.evaluate(() => [...document.getElementById('exp-frame-point').options].map((o) => o.textContent));
    const pick = (parts) => labels.findIndex((l) => parts.every((x) => l.includes(x)));
    const nees = [];
    for (const parts of SHOWN) {
      const i = pick(parts);
      if (i < 0) throw new Error(`no point ${parts.join(', ')} in ${labels.join(' | ')}`);
      await page.selectOption('#exp-frame-point', String(i));
      const d = await page.evaluate(() => ({ ...document.getElementById('exp-frames').dataset, caption: document.getElementById('exp-frames-anees').textContent }));
      nees.push({ point: labels[i], runs: d.runs, share: Number(d.aneesShare), low: Number(d.aneesLow), high: Number(d.aneesHigh), frames: Number(d.aneesFrames), caption: d.caption });
    }
    const table = await page.evaluate(() => [...document.querySelectorAll('#exp-table table.exp-points tr')].map((tr) => [...tr.children].map((c) => c.textContent).join(' | ')));
    console.log(JSON.stringify({ summary, seconds, progress, nees, table }, null, 1));
    // The last point picked stays chosen; shots of the tab, its table and the per-frame plot.
    for (const width of [1366, 390]) {
      await page.setViewportSize({ width, height: width < 600 ? 844 : 900 });
      await page.waitForTimeout(600); // the panel redraws on resize
      await page.selectOption('#exp-frame-point', String(pick(SHOWN[2])));
      await page.waitForTimeout(200);
      await page.locator('#exp-frames').screenshot({ path: path.join(SHOTS, `consistency-${width}-nees.png`) });
      await page.locator('#exp-table').screenshot({ path: path.join(SHOTS, `consistency-${width}-table.png`) });
      await page.locator('#exp-frames').scrollIntoViewIfNeeded();
      await page.screenshot({ path: path.join(SHOTS, `consistency-${width}.png`) });
    }
    await page.close();
  } finally {
    await browser.close();
    child.kill();
  }
  if (problems.length) {
    console.error(problems.join('\n'));
    process.exitCode = 1;
  }
}

main().catch((e) => {
  console.error(e);
  process.exitCode = 1;
});
