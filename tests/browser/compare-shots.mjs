// Screenshots of the comparison presets at a phone's width and a laptop's, played to the end,
// and the numbers the page shows for both runs (its side-by-side table) printed as JSON.
// Run from the repository root after scripts/build-pkg:  node tests/browser/compare-shots.mjs
// Screenshots go to out/screenshots/compare-<width>.png (the whole page) and
// compare-<width>-{3d,plots,top,nees,scale,table}.png (its parts), for the "Why is EKF SLAM
// overconfident?" preset.
//
// With --docs, the docs' pictures instead (docs/page.md), at 390 × 844 and 1366 × 768:
// - docs/page-stage-{phone,desktop}.png: "Inside a step" — the room paused after 40 frames and
//   stepped to the third stage of the next frame, 40 (the χ² gate), the stage's box and the views;
// - docs/page-compare-{phone,desktop}.png: the inverse depth vs XYZ preset played to the end —
//   on the laptop the bar naming the runs down to the plots and the side-by-side table, on the
//   phone the last plots and the table (the page is some 9,000 px long there).

import { chromium } from 'playwright-core';
import { mkdir, stat } from 'node:fs/promises';
import path from 'node:path';
import { ROOT, CHROMIUM, CHROMIUM_ARGS, startServer } from './harness.mjs';

const SHOTS = path.join(ROOT, 'out', 'screenshots');
const DOCS = path.join(ROOT, 'docs');
const PRESET = 'ekf-vs-oc';
const SCREENS = [{ name: 'phone', width: 390, height: 844 }, { name: 'desktop', width: 1366, height: 768 }];

/** Waits for the run to play to its end (and a comparison's table to be there), then its last draw. */
async function toEnd(page) {
  await page.waitForFunction(() => { const d = document.getElementById('status').dataset; return d.state === 'done' && d.frames === d.total && (document.getElementById('compare-bar').hidden || document.querySelector('#compare-summary tbody tr')); }, null, { timeout: 120000 });
  await page.waitForTimeout(500);
}

/** A screenshot of the page's region from the top of `from` to the bottom of `to` (selectors),
 * the width of the element `across` (the main column), into `file`. */
async function shootRegion(page, file, { from, to, across = 'main' }) {
  // The whole region in the viewport (a full-page screenshot resizes the page under the 3-D
  // view's WebGL canvas, which shows black until its next draw): the viewport as tall as the
  // page, then the views redrawn at their sizes.
  const size = page.viewportSize();
  const tall = await page.evaluate(() => document.documentElement.scrollHeight);
  await page.setViewportSize({ width: size.width, height: Math.max(size.height, tall) });
  await page.waitForTimeout(600);
  const clip = await page.evaluate(({ from, to, across }) => {
    const r = (s) => document.querySelector(s).getBoundingClientRect();
    const [a, b, w] = [r(from), r(to), r(across)];
    return { x: Math.max(0, w.left + scrollX), y: a.top + scrollY - 4, width: Math.min(w.width, document.documentElement.clientWidth), height: b.bottom - a.top + 8 };
  }, { from, to, across });
  await page.screenshot({ path: file, clip });
  await page.setViewportSize(size);
  const bytes = (await stat(file)).size;
  console.log(`${path.relative(ROOT, file)}: ${Math.round(clip.width)} × ${Math.round(clip.height)} px, ${Math.round(bytes / 1024)} KB`);
}

/** The docs' pictures (--docs). */
async function docs(browser, base, problems) {
  for (const screen of SCREENS) {
    const page = await browser.newPage({ viewport: { width: screen.width, height: screen.height } });
    page.on('console', (m) => m.type() === 'error' && problems.push(m.text()));
    page.on('pageerror', (e) => problems.push(e.message));
    await page.addInitScript(() => localStorage.setItem('monoslam.guide-seen', '1'));
    // A stage: the room paused after exactly 40 frames (paused, then Reset, then 40 Steps), the
    // next frame's step (frame 40) to its third stage (the gate).
    await page.goto(`${base}/?source=room`);
    await page.waitForFunction(() => ['playing', 'paused', 'done'].includes(document.getElementById('status').dataset.state));
    if (await page.evaluate(() => document.getElementById('status').dataset.state === 'playing')) await page.click('#play');
    const run = await page.evaluate(() => document.getElementById('status').dataset.run);
    await page.click('#reset');
    await page.waitForFunction((r) => { const d = document.getElementById('status').dataset; return d.run !== r && d.frames === '0' && d.state === 'paused'; }, run, { timeout: 30000 });
    for (let i = 1; i <= 40; i++) {
      await page.click('#step');
      await page.waitForFunction((n) => Number(document.getElementById('status').dataset.frames) === n, i, { timeout: 30000 });
    }
    for (let i = 0; i < 3; i++) {
      const before = await page.evaluate(() => { const d = document.getElementById('stages').dataset; return `${d.frame}/${d.index}/${d.stage}`; });
      await page.click('#stage-next');
      await page.waitForFunction((b) => { const d = document.getElementById('stages').dataset; return d.stage !== '' && `${d.frame}/${d.index}/${d.stage}` !== b; }, before, { timeout: 30000 });
    }
    await page.waitForTimeout(400);
    console.log(`stage: ${await page.evaluate(() => document.getElementById('stage-title').textContent)}`);
    // On the phone the views are one column: the box and the robot's-eye view and the map views.
    await shootRegion(page, path.join(DOCS, `page-stage-${screen.name}.png`), { from: '#stages', to: '.views' });
    // A comparison: inverse depth against XYZ on the corridor.
    await page.goto(`${base}/?source=corridor&compare=filter.initialization:xyz`);
    await page.selectOption('#speed', 'max');
    await toEnd(page);
    if (screen.name === 'desktop') await shootRegion(page, path.join(DOCS, `page-compare-${screen.name}.png`), { from: '#compare-bar', to: '#plots' });
    else await shootRegion(page, path.join(DOCS, `page-compare-${screen.name}.png`), { from: '#plot-features', to: '#compare-summary' });
    await page.close();
  }
}

async function main() {
  await mkdir(SHOTS, { recursive: true });
  const { child, base } = await startServer();
  const browser = await chromium.launch({ executablePath: CHROMIUM, args: CHROMIUM_ARGS });
  const problems = [];
  try {
    if (process.argv.includes('--docs')) {
      await docs(browser, base, problems);
      return;
    }
    for (const width of [390, 1366]) {
      const page = await browser.newPage({ viewport: { width, height: width < 600 ? 844 : 900 } });
      page.on('console', (m) => m.type() === 'error' && problems.push(m.text()));
      page.on('pageerror', (e) => problems.push(e.message));
      await page.goto(`${base}/`);
      await page.click('#guide-close'); // the first visit's overlay: "Got it"
      await page.selectOption('#speed', 'max');
      await page.click(`#preset-list a[data-preset="${PRESET}"]`);
      await toEnd(page);
      const table = await page.evaluate(() => Object.fromEntries([...document.querySelectorAll('#compare-summary tbody tr')].map((tr) => [tr.dataset.key, [...tr.querySelectorAll('td')].map((td) => td.textContent)])));
      console.log(JSON.stringify({ width, table }));
      await page.evaluate(() => window.scrollTo(0, 0));
      await page.screenshot({ path: path.join(SHOTS, `compare-${width}.png`), fullPage: true });
      await page.locator('.view3d').screenshot({ path: path.join(SHOTS, `compare-${width}-3d.png`) });
      await page.locator('#plots').screenshot({ path: path.join(SHOTS, `compare-${width}-plots.png`) });
      // The parts one by one (a phone's full page is too long to look at whole).
      for (const [name, selector] of [['top', 'main'], ['nees', '#plot-nees'], ['scale', '#plot-scale'], ['table', '#compare-summary']]) {
        if (name === 'top') {
          await page.evaluate(() => window.scrollTo(0, 0));
          await page.screenshot({ path: path.join(SHOTS, `compare-${width}-top.png`) });
        } else await page.locator(selector).screenshot({ path: path.join(SHOTS, `compare-${width}-${name}.png`) });
      }
      await page.close();
    }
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
