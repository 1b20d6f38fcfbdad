// Screenshots of the comparison preset ("Why is EKF SLAM overconfident, and what fixes it": the
// standard EKF and the OC-EKF on the same tracks) at a phone's width and a laptop's, played to the
// end, and the numbers the page shows for both runs (its side-by-side table) printed as JSON.
// Run from the repository root after scripts/build-pkg:  node tests/browser/compare-shots.mjs
// Screenshots go to out/screenshots/compare-<width>.png (the whole page) and
// compare-<width>-plots.png (the plots).

import { chromium } from 'playwright-core';
import { mkdir } from 'node:fs/promises';
import path from 'node:path';
import { ROOT, CHROMIUM, CHROMIUM_ARGS, startServer } from './harness.mjs';

const SHOTS = path.join(ROOT, 'out', 'screenshots');
const PRESET = 'ekf-vs-oc';

async function main() {
  await mkdir(SHOTS, { recursive: true });
  const { child, base } = await startServer();
  const browser = await chromium.launch({ executablePath: CHROMIUM, args: CHROMIUM_ARGS });
  const problems = [];
  try {
    for (const width of [390, 1366]) {
      const page = await browser.newPage({ viewport: { width, height: width < 600 ? 844 : 900 } });
      page.on('console', (m) => m.type() === 'error' && problems.push(m.text()));
      page.on('pageerror', (e) => problems.push(e.message));
      await page.goto(`${base}/`);
      await page.click('#guide-close'); // the first visit's overlay: "Got it"
      await page.selectOption('#speed', 'max');
      await page.click(`#preset-list a[data-preset="${PRESET}"]`);
      await page.waitForFunction(() => document.getElementById('status').dataset.state === 'done' && document.querySelector('#compare-summary tbody tr'), null, { timeout: 120000 });
      await page.waitForTimeout(500);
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
