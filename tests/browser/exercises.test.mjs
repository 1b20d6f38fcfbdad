// The page's exercises (www/model/exercises.js, www/app/exercises.js) in headless Chromium: at
// 1366 px each exercise is started (its starting query applied, as a preset's), its starting run
// played to the end is not done (the measured line says what missed), a run is not judged
// half-way, "Show the answer" applies the answer (both parts of a two-part one) and the exercise
// is marked done with the numbers the summary shows, the answer's sentence quotes them, and the
// progress is in localStorage and shown again after a reload; at 390 × 844 the section fits (no
// sideways scroll, 44 px targets), is usable from the keyboard and every control is named in the
// accessibility tree; with storage refused the page still runs them. DOM-free: the progress read
// defensively and no part judged before its run's end.
//
// Run from the repository root after scripts/build-pkg:  node tests/browser/exercises.test.mjs
// The last line is "N passed, M failed"; the exit status is 1 if any case failed. ONLY=regex runs
// only the cases whose name matches.

import path from 'node:path';
import { EXERCISES, STORAGE_KEY, parseProgress, judge } from '../../www/model/exercises.js';
import { SHOTS, assert, problems, openPage, status, summaryOf } from './lib.mjs';
import { TOUCH_PX, layoutOf, unnamedInAxTree } from './layout.mjs';
import { suite } from './suite.mjs';

const PHONE = { width: 390, height: 844 };
const LAPTOP = { width: 1366, height: 768 };

/** An exercise's item in the page: its status, parts reached, measured line and buttons' names. */
const itemOf = (page, id) => page.evaluate((id) => {
  const li = document.querySelector(`#exercise-list li[data-exercise="${id}"]`);
  return {
    status: li.dataset.status, reached: Number(li.dataset.reached), measured: li.querySelector('.exercise-measured').textContent,
    statusText: li.querySelector('.exercise-status').textContent, current: li.getAttribute('aria-current'),
    answerShown: !li.querySelector('.exercise-answer').hidden, url: location.search,
  };
}, id);

/** Clicks `selector` and waits until a new run (another run id than before) has played to its end. */
async function clickToEnd(page, selector) {
  const run = (await status(page)).run;
  await page.click(selector);
  await page.waitForFunction((r) => { const d = document.getElementById('status').dataset; return d.run !== r && d.state === 'done' && d.frames === d.total; }, run, { timeout: 120000 });
  await page.waitForTimeout(200);
}

/** The side-by-side table of a comparison: {key: [first, second]}. */
const compareTable = (page) => page.evaluate(() => Object.fromEntries([...document.querySelectorAll('#compare-summary tbody tr')].map((tr) => [tr.dataset.key, [...tr.querySelectorAll('td')].map((td) => td.textContent)])));

const NIS = 'mean NIS / dof over all frames (1 if consistent)';
const SCALE = '… the alignment\'s scale (truth m per estimate unit)';
const sim3Share = (rows) => rows['… after the best Sim(3) alignment (the shape)'].match(/· ([\d.]+ %) of/)[1];

/** What the measured line and the answer's sentence must say of the answer's run, from the
 * summary table (`rows`) and the comparison's (`table`) the page shows: [[where, text]]. */
function quotes(id, rows, table) {
  switch (id) {
    case 's3-sigma': return [['measured', `mean NIS/dof ${rows[NIS]} at σ = 0.35 px: inside 0.8–1.2 ✓`], ['why', `mean NIS/dof of ${rows[NIS]}`], ['health', 'NOT TRUSTED']];
    case 'fast-q': return [['measured', 'health trusted ✓'], ['why', `${Number(rows['rejected observations']).toLocaleString('en-US')} rejected`], ['why', `Sim(3) ATE ${sim3Share(rows)}`]];
    case 'outliers': return [['measured', `Sim(3) ATE ${sim3Share(rows)} of the path (under 0.5 %) ✓`], ['why', `${Number(rows['rejected observations']).toLocaleString('en-US')} observations, Sim(3) ATE ${sim3Share(rows)}`]];
    case 'noise-free-r': return [['measured', `mean NIS/dof ${rows[NIS]}: still under 0.05 ✓`], ['why', `mean NIS/dof is ${rows[NIS]}`], ['why', `reprojection RMS falls to ${parseFloat(rows['reprojection RMS']).toFixed(3)} px`]];
    case 'scale-features': return [['measured', `Sim(3) scale ${rows[SCALE]} (within 5 % of 1) ✓`], ['why', `Sim(3) scale ${rows[SCALE]}, NEES ${rows['mean NEES (3 if consistent)']} inside its band on ${rows['NEES inside its 95 % band']} of frames`]];
    case 'xyz-far': return [['measured', `XYZ reprojection RMS ${table.reprojection[1].replace(' px', '')} px (under 1.1)`], ['why', `reprojection RMS ${table.reprojection[1]}`], ['why', `NEES: ${table.nees[1]}, inside its band on ${table['nees-band'][1]}`], ['why', `hardly changes (${table.reprojection[0]})`]];
    default: return [['measured', '(no quotes for this exercise)']];
  }
}

suite(async ({ check, browser, base }) => {
  await check('DOM-free: the progress is read defensively (junk, unknown ids, bad counts dropped), and no part is judged before its run has played to its end', async () => {
    const empty = { active: null, done: [], reached: {} };
    for (const junk of [null, '', 'not json', '[]', '42', '{"active":7,"done":"s3-sigma","reached":[]}']) {
      const p = parseProgress(junk);
      assert(JSON.stringify(p) === JSON.stringify(empty), `${junk}: ${JSON.stringify(p)}`);
    }
    const p = parseProgress(JSON.stringify({ active: 'nope', done: ['outliers', 'nope'], reached: { 'fast-q': 1, 's3-sigma': -1, 'scale-features': 1.5, 'xyz-far': 99 } }));
    assert(p.active === null && p.done.join() === 'outliers' && JSON.stringify(p.reached) === JSON.stringify({ 'fast-q': 1, 'xyz-far': 1, outliers: 1 }), JSON.stringify(p));
    // The s3 exercise's goal met by the numbers, but the run half-way: not judged.
    const s3 = EXERCISES.find((e) => e.id === 's3-sigma');
    const state = { runId: 2, source: 's3', params: { filter: { pixel_std: 0.35 } }, summary: { meanNisPerDof: 1.066 }, health: { trusted: false, warnings: [] }, frames: 300, total: 720 };
    const half = judge(s3, 0, { ...state, done: false });
    const end = judge(s3, 0, { ...state, done: true });
    assert(!half.ready && !half.met && half.says === 'checked when the run ends (frame 300 of 720)', JSON.stringify(half));
    assert(end.ready && end.met && end.says === 'mean NIS/dof 1.066 at σ = 0.35 px: inside 0.8–1.2 ✓', JSON.stringify(end));
    assert(EXERCISES.length >= 5 && EXERCISES.every((e) => e.answer.steps.length === e.parts.length && e.hint && e.task && e.start), `${EXERCISES.length} exercises, each with its steps, hint, task and start`);
    return `${EXERCISES.length} exercises; junk → empty; half-way: "${half.says}"; at the end: "${end.says}"`;
  });

  await check('at 1366 px each exercise starts from its query, is not done with its starting state, is not judged half-way, is done with its answer (the measured line and the answer quoting the summary), and the progress is in localStorage after a reload', async () => {
    const before = problems.length;
    const page = await openPage(browser, `${base}/`, { viewport: LAPTOP });
    await page.click('#exercises summary');
    const lines = [];
    // A run half-way is not judged: the first exercise's start at 1×.
    const first = EXERCISES[0];
    let run = (await status(page)).run;
    await page.click(`#exercise-list li[data-exercise="${first.id}"] button:text-is("Start")`);
    await page.waitForFunction((r) => { const d = document.getElementById('status').dataset; return d.run !== r && Number(d.frames) >= 20; }, run, { timeout: 60000 });
    const half = await itemOf(page, first.id);
    const halfStatus = await status(page);
    assert(Number(halfStatus.frames) < Number(halfStatus.total) && half.status === 'trying' && /^Measured: checked when the run ends \(frame \d+ of 720\)$/.test(half.measured), `half-way: ${JSON.stringify(half)} at ${halfStatus.frames} of ${halfStatus.total}`);
    await page.selectOption('#speed', 'max');
    for (const exercise of EXERCISES) {
      const sel = `#exercise-list li[data-exercise="${exercise.id}"]`;
      if (exercise !== first) await clickToEnd(page, `${sel} button:text-is("Start")`);
      else await page.waitForFunction(() => { const d = document.getElementById('status').dataset; return d.state === 'done' && d.frames === d.total; }, null, { timeout: 120000 });
      await page.waitForTimeout(200);
      const started = await itemOf(page, exercise.id);
      const pairs = (q) => [...new URLSearchParams(q)].map(([k, v]) => `${k}=${v}`).sort().join('&');
      assert(pairs(started.url) === pairs(exercise.start), `${exercise.id}: started at ${started.url}, not ${exercise.start}`);
      assert(started.status === 'trying' && started.statusText === 'trying' && started.reached === 0 && started.current === 'true' && started.measured.includes('✗') && !started.measured.includes('done ✓'),
        `${exercise.id} with its starting state: ${JSON.stringify(started)}`);
      // The answer: every part's settings in turn, each run to its end.
      await page.click(`${sel} button:text-is("Show the answer")`);
      await page.waitForFunction((s) => document.querySelector(s).dataset.status === 'done', sel, { timeout: 180000 });
      await page.waitForFunction(() => { const d = document.getElementById('status').dataset; return d.state === 'done' && d.frames === d.total; }, null, { timeout: 60000 });
      await page.waitForTimeout(300);
      const done = await itemOf(page, exercise.id);
      const rows = await summaryOf(page);
      const table = await compareTable(page);
      assert(pairs(done.url) === pairs(exercise.answer.steps.at(-1)) && done.answerShown && done.statusText === 'done ✓' && done.reached === exercise.parts.length && done.measured.endsWith('— done ✓') && !done.measured.includes('✗'),
        `${exercise.id} with its answer: ${JSON.stringify(done)}`);
      const missing = quotes(exercise.id, rows, table).filter(([where, text]) => !(where === 'measured' ? done.measured : where === 'health' ? rows.health : exercise.answer.why).includes(text));
      assert(missing.length === 0, `${exercise.id}: does not say ${missing.map(([w, t]) => `${w}: "${t}"`).join(' | ')}; measured "${done.measured}", the summary ${JSON.stringify(rows)}, the comparison ${JSON.stringify(table)}`);
      lines.push(`${exercise.id}: ${done.measured.replace(/^Measured: /, '')}`);
    }
    const stored = await page.evaluate((key) => localStorage.getItem(key), STORAGE_KEY);
    const saved = parseProgress(stored);
    assert(saved.done.length === EXERCISES.length && EXERCISES.every((e) => saved.reached[e.id] === e.parts.length), `stored: ${stored}`);
    await page.screenshot({ path: path.join(SHOTS, 'exercises-1366.png') });
    await page.reload();
    await page.waitForFunction(() => ['playing', 'paused', 'done'].includes(document.getElementById('status').dataset.state));
    const after = await page.evaluate(() => ({ statuses: [...document.querySelectorAll('#exercise-list > li')].map((li) => li.dataset.status), count: document.getElementById('exercises-count').textContent }));
    await page.close();
    assert(after.statuses.length === EXERCISES.length && after.statuses.every((s) => s === 'done') && after.count === `${EXERCISES.length} of ${EXERCISES.length} done`, `after a reload: ${JSON.stringify(after)}`);
    assert(problems.length === before, problems.slice(before).join('; '));
    return `half-way at ${halfStatus.frames} of 720: "${half.measured}"; ${lines.join('; ')}; after a reload "${after.count}"`;
  });

  await check('a two-part exercise keeps its first part after a reload (the fast flight lost at σ_a = σ_α = 1: NOT TRUSTED), and the next run is judged on the second part', async () => {
    const before = problems.length;
    const page = await openPage(browser, `${base}/`, { viewport: LAPTOP });
    await page.selectOption('#speed', 'max');
    await page.click('#exercises summary');
    const sel = '#exercise-list li[data-exercise="fast-q"]';
    await clickToEnd(page, `${sel} button:text-is("Start")`);
    // As a learner would: both process noises to 1 in the panel, one run each.
    for (const id of ['p-filter-linear_accel_std', 'p-filter-angular_accel_std']) {
      const run = (await status(page)).run;
      await page.fill(`#${id}`, '1');
      await page.dispatchEvent(`#${id}`, 'change');
      await page.waitForFunction((r) => document.getElementById('status').dataset.run !== r, run);
    }
    await page.waitForFunction((s) => document.querySelector(s).dataset.reached === '1', sel, { timeout: 120000 });
    const lost = await itemOf(page, 'fast-q');
    const rows = await summaryOf(page);
    const stored = parseProgress(await page.evaluate((key) => localStorage.getItem(key), STORAGE_KEY));
    assert(rows.health === 'NOT TRUSTED' && lost.measured.includes('health NOT TRUSTED ✓') && lost.measured.endsWith('— now part 2') && stored.reached['fast-q'] === 1 && !stored.done.includes('fast-q'), `part 1: ${JSON.stringify(lost)}, health ${rows.health}, stored ${JSON.stringify(stored)}`);
    await page.goto(`${base}/?source=V102&filter.linear_accel_std=0.5&filter.angular_accel_std=0.5`);
    await page.waitForFunction(() => ['playing', 'paused', 'done'].includes(document.getElementById('status').dataset.state));
    await page.selectOption('#speed', 'max');
    await page.waitForFunction(() => { const d = document.getElementById('status').dataset; return d.state === 'done' && d.frames === d.total; }, null, { timeout: 120000 });
    await page.waitForTimeout(300);
    const again = await itemOf(page, 'fast-q');
    await page.close();
    assert(again.status === 'trying' && again.reached === 1 && again.measured.startsWith('Measured: part 2 of 2: ') && again.measured.includes('health NOT TRUSTED ✗'), `after a reload, a lost run: ${JSON.stringify(again)}`);
    assert(problems.length === before, problems.slice(before).join('; '));
    return `part 1: "${lost.measured}"; after a reload at σ = 0.5: "${again.measured}"`;
  });

  await check('at 390 × 844 the exercises fit (no sideways scroll, 44 px targets), open and work from the keyboard, and every control is named in the accessibility tree', async () => {
    const before = problems.length;
    const page = await openPage(browser, `${base}/`, { viewport: PHONE });
    await page.focus('#exercises summary');
    await page.keyboard.press('Enter');
    const open = await page.evaluate(() => document.getElementById('exercises').open);
    // The first exercise's Hint from the keyboard: Tab from the summary to Start, then Hint.
    await page.keyboard.press('Tab');
    const onStart = await page.evaluate(() => document.activeElement.getAttribute('aria-label'));
    await page.keyboard.press('Tab');
    await page.keyboard.press('Space');
    const hint = await page.evaluate(() => {
      const b = document.activeElement;
      return { label: b.getAttribute('aria-label'), expanded: b.getAttribute('aria-expanded'), shown: !document.getElementById(b.getAttribute('aria-controls')).hidden };
    });
    assert(open && onStart === `Start exercise 1: ${EXERCISES[0].title}` && hint.label === 'Hint for exercise 1' && hint.expanded === 'true' && hint.shown, `the keyboard: open ${open}, on "${onStart}", hint ${JSON.stringify(hint)}`);
    const got = await layoutOf(page);
    const box = await page.evaluate(() => {
      const items = [...document.querySelectorAll('#exercises, #exercises li.exercise, #exercises button')];
      const wide = items.filter((el) => el.getBoundingClientRect().right > innerWidth + 0.5 || el.getBoundingClientRect().left < -0.5).map((el) => el.getAttribute('aria-label') ?? el.className);
      const buttons = [...document.querySelectorAll('#exercises button')];
      const named = buttons.filter((b) => (b.getAttribute('aria-label') ?? '').startsWith(b.textContent)).length;
      const least = Math.min(...[...buttons, document.querySelector('#exercises summary')].map((el) => el.getBoundingClientRect().height));
      return { wide, buttons: buttons.length, named, least, height: document.getElementById('exercises').getBoundingClientRect().height };
    });
    const ax = await unnamedInAxTree(page);
    await page.evaluate(() => document.getElementById('exercises').scrollIntoView());
    await page.screenshot({ path: path.join(SHOTS, 'exercises-390.png') });
    await page.close();
    assert(got.scroll <= PHONE.width && box.wide.length === 0, `${got.scroll} px wide; outside the screen: ${box.wide.join(', ')}`);
    assert(got.small.length === 0 && box.least >= TOUCH_PX - 0.5, `targets under ${TOUCH_PX} px: ${got.small.join(', ')}; the exercises' least ${box.least}`);
    assert(box.buttons === 3 * EXERCISES.length && box.named === box.buttons, `${box.named} of ${box.buttons} buttons named with their visible text`);
    assert(ax.unnamed.length === 0, `unnamed: ${ax.unnamed.join(', ')}`);
    assert(problems.length === before, problems.slice(before).join('; '));
    return `${box.buttons} buttons, each named with its text, the least target ${Math.round(box.least)} px, the section ${Math.round(box.height)} px high, the page ${got.scroll} px wide; ${Object.values(ax.counts).reduce((a, b) => a + b, 0)} controls named`;
  });

  await check('with localStorage refused the exercises still run (done while the page lasts, no console error)', async () => {
    const before = problems.length;
    const page = await browser.newPage({ viewport: LAPTOP });
    const errors = [];
    page.on('pageerror', (e) => errors.push(e.message));
    page.on('console', (m) => m.type() === 'error' && errors.push(m.text()));
    await page.addInitScript(() => {
      Object.defineProperty(window, 'localStorage', { get() { throw new DOMException('refused', 'SecurityError'); } });
    });
    await page.goto(`${base}/?source=room`);
    await page.waitForFunction(() => ['playing', 'paused', 'done'].includes(document.getElementById('status').dataset.state));
    await page.selectOption('#speed', 'max');
    await page.click('#exercises summary');
    const sel = '#exercise-list li[data-exercise="outliers"]';
    await page.click(`${sel} button:text-is("Show the answer")`);
    await page.waitForFunction((s) => document.querySelector(s).dataset.status === 'done', sel, { timeout: 60000 });
    const item = await itemOf(page, 'outliers');
    await page.close();
    assert(item.statusText === 'done ✓' && errors.length === 0, `storage refused: ${JSON.stringify(item)}; errors ${errors.join('; ')}`);
    assert(problems.length === before, problems.slice(before).join('; '));
    return `"${item.measured}"`;
  });
});
