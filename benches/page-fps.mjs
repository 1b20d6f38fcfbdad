// The page's live run in headless Chromium (1366 × 768 unless VIEWPORT says otherwise): how many filter frames it draws a second
// (its fps display, `#fps` data-fps), its frame budget (`#budget`: the filter's and the drawing's
// ms a frame), the frames played and the features in the state, for the default room and for the
// room with about 100 features in the state and 60 measured. Not a test (speed is never asserted
// by a test here): run it by hand after scripts/build-pkg, from the repository root:
//
//   node benches/page-fps.mjs
//
// RUNS=n runs every case n times (default 1, the cases interleaved so that the machine's load falls
// on all alike); SECONDS=s plays each for s seconds (default 5); VIEWPORT=390x844 sets the window
// (default 1366x768). One line per case and run: the
// median and range of the page's fps over the samples taken while it played (every 250 ms after
// the first second), the frames drawn a second from the status line over the same time, the last
// frame budget, the frames played, and the features in the state (the status line's) over that
// time; and the animation frames the browser ran a second over that time, with the share of them
// that drew no new filter frame (the Worker's reply was not in yet).

import { chromium } from 'playwright-core';
import { CHROMIUM, CHROMIUM_ARGS, startServer } from '../tests/browser/harness.mjs';

const CASES = [
  { name: 'room', query: '' },
  { name: 'room, 100 features', query: '?filter.max_missed=100000&filter.target_measured=60' },
];
const RUNS = Number(process.env.RUNS ?? 1);
const SECONDS = Number(process.env.SECONDS ?? 5);
const [width, height] = (process.env.VIEWPORT ?? '1366x768').split('x').map(Number);
if (!(width > 0 && height > 0)) throw new Error(`VIEWPORT=${process.env.VIEWPORT}: expected WIDTHxHEIGHT, e.g. 390x844`);
const VIEWPORT = { width, height };
const SAMPLE_MS = 250;

const median = (v) => [...v].sort((a, b) => a - b)[v.length >> 1];

/** The page's state now: the status line's frames, state and features, the fps and the budget. */
const sample = (page) => page.evaluate(() => {
  const status = document.getElementById('status');
  const features = /(\d+) features in the state/.exec(status.textContent);
  const budget = document.getElementById('budget').dataset;
  return {
    t: performance.now(),
    state: status.dataset.state,
    frames: Number(status.dataset.frames),
    features: features ? Number(features[1]) : null,
    fps: Number(document.getElementById('fps').dataset.fps ?? NaN),
    filterMs: Number(budget.filterMs ?? NaN),
    drawMs: Number(budget.drawMs ?? NaN),
  };
});

async function measure(browser, base, { query }) {
  const page = await browser.newPage({ viewport: VIEWPORT });
  try {
    await page.addInitScript(() => {
      localStorage.setItem('monoslam.guide-seen', '1'); // no first visit's overlay
      // Every animation frame: when, and the frames the status line counts then (a tiny callback).
      window.benchFrames = [];
      const look = (t) => {
        const frames = Number(document.getElementById('status')?.dataset.frames ?? 0);
        window.benchFrames.push([t, frames]);
        requestAnimationFrame(look);
      };
      requestAnimationFrame(look);
    });
    await page.goto(`${base}/${query}`);
    await page.waitForFunction(() => document.getElementById('status').dataset.state === 'playing', null, { timeout: 30000 });
    const samples = [];
    const t0 = Date.now();
    while (Date.now() - t0 < SECONDS * 1000) {
      samples.push(await sample(page));
      await page.waitForTimeout(SAMPLE_MS);
    }
    const end = await sample(page);
    const playing = samples.filter((s) => s.state === 'playing' && s.t - samples[0].t >= 1000);
    if (playing.length < 2) return { end, error: 'it did not play for a second' };
    const first = playing[0];
    const last = playing[playing.length - 1];
    const fps = playing.map((s) => s.fps).filter(Number.isFinite);
    // The animation frames over the same time: how many a second the browser ran, and the share
    // in which no new filter frame was drawn (the Worker's reply was not in: what pipelining is
    // for; the rest of the gap to 60 is the page's own frames coming late: its main thread).
    const frames = (await page.evaluate(() => window.benchFrames)).filter(([t]) => t >= first.t && t <= last.t);
    let idle = 0;
    for (let i = 1; i < frames.length; i++) if (frames[i][1] === frames[i - 1][1]) idle += 1;
    const span = (frames[frames.length - 1][0] - frames[0][0]) / 1000;
    return {
      animation: { perSecond: (frames.length - 1) / span, idle: idle / (frames.length - 1) },
      end,
      fps: { median: median(fps), low: Math.min(...fps), high: Math.max(...fps) },
      statusFps: (last.frames - first.frames) / ((last.t - first.t) / 1000),
      features: { low: Math.min(...playing.map((s) => s.features)), high: Math.max(...playing.map((s) => s.features)) },
    };
  } finally {
    await page.close();
  }
}

const { child: server, base } = await startServer();
let browser;
try {
  browser = await chromium.launch({ executablePath: CHROMIUM, args: CHROMIUM_ARGS });
  console.log(`Chromium ${browser.version()}, ${VIEWPORT.width} × ${VIEWPORT.height}, ${SECONDS} s a case, ${RUNS} run(s)`);
  for (let run = 1; run <= RUNS; run++) {
    for (const c of CASES) {
      const m = await measure(browser, base, c);
      const e = m.end;
      const head = `${c.name.padEnd(20)} run ${run}:`;
      if (m.error) {
        console.log(`${head} ${m.error} (state ${e.state}, ${e.frames} frames)`);
        continue;
      }
      console.log(`${head} fps ${m.fps.median.toFixed(1)} (${m.fps.low.toFixed(1)}–${m.fps.high.toFixed(1)}), `
        + `status ${m.statusFps.toFixed(1)} frames/s; animation frames ${m.animation.perSecond.toFixed(1)}/s, ${(100 * m.animation.idle).toFixed(0)} % without a new frame; filter ${e.filterMs.toFixed(1)} ms, drawing ${e.drawMs.toFixed(1)} ms a frame; `
        + `${e.frames} frames (${e.state}); ${m.features.low}–${m.features.high} features in the state`);
    }
  }
} finally {
  await browser?.close();
  server.kill();
}
