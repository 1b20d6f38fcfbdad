// The runner of the suites in tests/browser/ (*.test.mjs): it loads the wasm (and the page's
// parameter schema from it, as the page does) and, for a browser suite, serves the repository
// root and launches Debian's Chromium, runs the suite's cases, closes after each case the pages it
// left open, ends a browser suite with "no console error and no failed request in the whole
// session", and prints the last line, "N passed, M failed" (exit status 1 if a case failed).
// ONLY=regex runs only the cases whose name matches (each case sets up its own state, so any one
// of them runs alone); TIMES=1 prints each case's seconds (tests/checks.mjs).

import { mkdir, readFile } from 'node:fs/promises';
import path from 'node:path';
import { init, wasm, packageDir } from '../../www/worker/wasm-loader.js';
import { initParams } from '../../www/model/params.js';
import { ROOT, CHROMIUM, CHROMIUM_ARGS, startServer } from './harness.mjs';
import { checker, assert } from '../checks.mjs';
import { SHOTS, problems, closePages } from './lib.mjs';

/** A guard against a hung browser or server, not a speed goal (the checks that are about speed
 * measure it themselves): no suite takes more than a few minutes on a 2-core machine. */
const WATCHDOG_S = 600;

/**
 * Runs `body({check, browser, base, chromium})` as a suite: `check(name, fn)` as tests/checks.mjs
 * has it, `browser` the Chromium launched, `base` the static server's URL, `chromium`
 * playwright-core's launcher (for a case that needs a browser of its own). With `browser: false`
 * the suite is DOM-free: no server, no browser, `body({check})` alone.
 */
export function suite(body, { browser: withBrowser = true } = {}) {
  const { results, check } = checker();
  let server = null; // the static server's process, killed at the end whatever happens

  const watchdog = setTimeout(() => {
    console.log(`FAIL the test run: took longer than ${WATCHDOG_S} s (hung?)`);
    server?.kill();
    console.log(`${results.filter(Boolean).length} passed, ${results.filter((r) => !r).length + 1} failed`);
    process.exit(1);
  }, WATCHDOG_S * 1000);

  async function main() {
    await init({ module_or_path: await readFile(path.join(ROOT, packageDir, 'monoslam_bg.wasm')) });
    initParams(wasm); // as the page does before its panel is built
    if (!withBrowser) {
      await body({ check });
      return;
    }
    await mkdir(SHOTS, { recursive: true });
    const started = await startServer();
    server = started.child;
    let browser;
    try {
      const { chromium } = await import('playwright-core');
      browser = await chromium.launch({ executablePath: CHROMIUM, args: CHROMIUM_ARGS });
      // Each case on its own pages: whatever it left open is closed before the next one starts.
      const ownPages = (name, fn) => check(name, async () => {
        try {
          return await fn();
        } finally {
          await closePages();
        }
      });
      await body({ check: ownPages, browser, base: started.base, chromium });
      await check('no console error and no failed request in the whole session', async () => {
        assert(problems.length === 0, problems.join('; '));
      });
    } finally {
      await browser?.close();
      server.kill();
      server = null;
    }
  }

  main()
    .catch((e) => {
      results.push(false);
      console.log(`FAIL the test run: ${e.message}`);
    })
    .finally(() => {
      clearTimeout(watchdog);
      const passed = results.filter(Boolean).length;
      const failed = results.length - passed;
      console.log(`${passed} passed, ${failed} failed`);
      process.exitCode = failed > 0 ? 1 : 0;
    });
}
