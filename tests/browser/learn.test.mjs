// The page's guidance and accessibility in headless Chromium, each case on its own page: the
// first visit's overlay (shown once, remembered), the help (a paragraph for every view and plot,
// a glossary with the formulas as src/ekf and docs/filter.md write them), the basic parameters
// before a closed "Advanced", every control and canvas named in the accessibility tree (the live
// run's, the panel's and the Experiments tab's with results), and the learner's page at 390, 768
// and 1366 px (the overlay, the help, a preset from one click, the 3-D view, the timeline, the
// live Sim(3) metrics, the PNG and the WebM, every target in reach). Screenshots go to
// out/screenshots/.
//
// Run from the repository root after scripts/build-pkg:  node tests/browser/learn.test.mjs
// The last line is "N passed, M failed"; the exit status is 1 if any case failed. ONLY=regex runs
// only the cases whose name matches.

import { readFile } from 'node:fs/promises';
import path from 'node:path';
import { wasm } from '../../www/worker/wasm-loader.js';
import { FILTER_DEFAULTS, RANSAC_DEFAULTS, GROUPS } from '../../www/model/params.js';
import { PRESETS } from '../../www/model/presets.js';
import { ROOT, SHOTS, assert, problems, openPage, status, summaryOf, download } from './lib.mjs';
import { SCREENS, TOUCH_PX, layoutOf, canvasPixels, unnamedInAxTree } from './layout.mjs';
import { openLab, buildSweep, runExperiment } from './sweeps.mjs';
import { suite } from './suite.mjs';

suite(async ({ check, browser, base }) => {
  await check('the first visit\'s run waits at frame 0 behind the overlay and plays once it is closed (Got it, Escape, the backdrop; "Open the help": once the help is closed); a link with a query and a later visit play at once, with no overlay', async () => {
    const before = problems.length;
    const state = (page) => page.evaluate(() => ({ ...document.getElementById('status').dataset, guide: document.getElementById('guide').open, help: document.getElementById('help').open }));
    const plays = (page) => page.waitForFunction(() => Number(document.getElementById('status').dataset.frames) >= 10, null, { timeout: 20000 }).then(() => true, () => false);
    const lines = [];
    for (const [how, close] of [
      ['Got it', (page) => page.click('#guide-close')],
      ['Escape', (page) => page.keyboard.press('Escape')],
      ['the backdrop', (page) => page.mouse.click(5, 5)],
    ]) {
      const page = await openPage(browser, `${base}/`, { firstVisit: true });
      await page.waitForTimeout(1500); // the room's 300 frames take about 6 s at 1×
      const behind = await state(page);
      assert(behind.guide && behind.frames === '0' && behind.state === 'paused', `${how}: behind the overlay ${JSON.stringify(behind)}`);
      await close(page);
      const played = await plays(page);
      const after = await state(page);
      await page.close();
      assert(!after.guide && played && after.state === 'playing', `${how}: after closing the overlay ${JSON.stringify(after)}`);
      lines.push(`${how}: frame 0 for 1.5 s, then playing (${after.frames} frames)`);
    }
    // "Open the help": the help covers the page too, so the run waits until it is closed.
    const help = await openPage(browser, `${base}/`, { firstVisit: true });
    await help.click('#guide-help');
    await help.waitForTimeout(1500);
    const reading = await state(help);
    assert(!reading.guide && reading.help && reading.frames === '0' && reading.state === 'paused', `reading the help from the overlay: ${JSON.stringify(reading)}`);
    await help.click('#help-close');
    const helpPlayed = await plays(help);
    await help.close();
    assert(helpPlayed, 'the run did not play after the help opened from the overlay was closed');
    lines.push('"Open the help": frame 0 while the help is open, playing once it is closed');
    // A preset's link on a first visit: its run at once, no overlay (and the overlay kept for a
    // plain visit: nothing remembered).
    const link = await openPage(browser, `${base}/?${PRESETS.find((p) => p.id === 'outliers-ransac').query}`, { firstVisit: true });
    const linkPlayed = await plays(link);
    const l = await link.evaluate(() => ({ guide: document.getElementById('guide').open, stored: localStorage.getItem('monoslam.guide-seen') }));
    await link.close();
    assert(linkPlayed && !l.guide && l.stored === null, `a preset's link on a first visit: played ${linkPlayed}, ${JSON.stringify(l)}`);
    // A later visit: no overlay, it plays at once.
    const later = await openPage(browser, `${base}/`);
    const laterPlayed = await plays(later);
    const g = await later.evaluate(() => document.getElementById('guide').open);
    await later.close();
    assert(laterPlayed && !g, `a later visit: played ${laterPlayed}, overlay ${g}`);
    lines.push('a preset\'s link on a first visit and a later visit: playing at once, no overlay');
    assert(problems.length === before, problems.slice(before).join('; '));
    return lines.join('; ');
  });

  await check('the first visit shows the "what you are seeing" overlay once: dismissed, it stays so after a reload; Help opens the help', async () => {
    const before = problems.length;
    const page = await openPage(browser, `${base}/`, { firstVisit: true });
    const first = await page.evaluate(() => ({ open: document.getElementById('guide').open, stored: localStorage.getItem('monoslam.guide-seen') }));
    assert(first.open && first.stored === null, `first visit: overlay open ${first.open}, stored ${first.stored}`);
    await page.screenshot({ path: path.join(SHOTS, 'guide-overlay.png') });
    await page.click('#guide-close');
    const dismissed = await page.evaluate(() => ({ open: document.getElementById('guide').open, stored: localStorage.getItem('monoslam.guide-seen') }));
    assert(!dismissed.open && dismissed.stored === '1', `after "Got it": open ${dismissed.open}, stored ${dismissed.stored}`);
    await page.reload();
    await page.waitForFunction(() => ['playing', 'paused', 'done'].includes(document.getElementById('status').dataset.state));
    await page.waitForTimeout(300);
    const again = await page.evaluate(() => document.getElementById('guide').open);
    assert(!again, 'the overlay came back after a reload');
    await page.click('#help-button');
    const help = await page.evaluate(() => document.getElementById('help').open);
    await page.keyboard.press('Escape');
    const closed = await page.evaluate(() => !document.getElementById('help').open && !document.getElementById('guide').open);
    // A second fresh visitor: "Open the help" from the overlay dismisses it and opens the help.
    const other = await openPage(browser, `${base}/`, { firstVisit: true });
    await other.click('#guide-help');
    const second = await other.evaluate(() => ({ guide: document.getElementById('guide').open, help: document.getElementById('help').open, stored: localStorage.getItem('monoslam.guide-seen') }));
    await other.close();
    await page.close();
    assert(help && closed, `Help: opened ${help}, closed with Escape ${closed}`);
    assert(!second.guide && second.help && second.stored === '1', `"Open the help" from the overlay: ${JSON.stringify(second)}`);
    assert(problems.length === before, problems.slice(before).join('; '));
    return `first visit: overlay open, nothing stored; "Got it": closed, monoslam.guide-seen = 1; after a reload: not shown; Help opens the help, Escape closes it; "Open the help": overlay closed and remembered, help open`;
  });

  await check('the help has a paragraph for every view and plot, and the glossary every term with its formula (as src/ekf and docs/filter.md write them); it fits at 1366 and 390 px', async () => {
    const page = await openPage(browser, `${base}/`);
    await page.waitForFunction(() => document.querySelectorAll('#plots .plot').length >= 6);
    await page.click('#help-button');
    const got = await page.evaluate(() => {
      const about = (id) => document.querySelector(`#help [data-about="${id}"]`)?.textContent.replace(/\s+/g, ' ').trim() ?? null;
      const views = [...document.querySelectorAll('.views canvas')].map((c) => c.id);
      const plots = [...document.querySelectorAll('#plots .plot')].map((p) => p.id);
      return {
        paragraphs: Object.fromEntries([...views, ...plots, 'health'].map((id) => [id, about(id)])),
        terms: Object.fromEntries([...document.querySelectorAll('#help .glossary dt')].map((dt) => [dt.id, dt.nextElementSibling.textContent.replace(/\s+/g, ' ')])),
        presets: document.querySelectorAll('#help-presets dt a[data-preset]').length,
      };
    });
    const missing = Object.entries(got.paragraphs).filter(([, text]) => !text || text.length < 100).map(([id]) => id);
    assert(Object.keys(got.paragraphs).length >= 9 && missing.length === 0, `no paragraph (or a short one) for ${missing.join(', ')} of ${Object.keys(got.paragraphs).join(', ')}`);
    // Every term, with its formula as the sources write it.
    const source = await readFile(path.join(ROOT, 'src', 'ekf', 'inverse_depth.rs'), 'utf8');
    assert(source.includes('m(θ, φ) = (cos φ sin θ, −sin φ, cos φ cos θ)') && source.includes('L = 4 σ_d |cos α| / ‖p − r^W‖') && source.includes('σ_d = σ_ρ / ρ²'), 'inverse_depth.rs no longer writes m(θ, φ) or L as the help does');
    const book = await readFile(path.join(ROOT, 'docs', 'filter.md'), 'utf8');
    const filterSection = book.slice(book.indexOf('# The filter'), book.indexOf('## Results on the example scenes'));
    assert(filterSection.includes('m = (cos φ sin θ, −sin φ, cos φ cos θ)') && filterSection.includes('4 σ_d |cos α| / d'), 'docs/filter.md no longer writes m or the linearity index as the help does');
    const want = {
      'term-nis': ['NIS = νᵀ S⁻¹ ν', 'S = H P Hᵀ + R', '2m degrees of freedom'],
      'term-nees': ['NEES = eᵀ P_rr⁻¹ e', '3 dof', '[0.22, 9.35]'],
      'term-sim3': ['s R p + t', 'Σᵢ ‖yᵢ − (s R xᵢ + t)‖²', 'Umeyama'],
      'term-inverse-depth': ['y = (x, y, z, θ, φ, ρ)', 'p = (x, y, z) + (1/ρ)·m(θ, φ)', 'm(θ, φ) = (cos φ sin θ, −sin φ, cos φ cos θ)'],
      'term-rho': ['ρ₀', 'σ_ρ', '0.1 /m', '0.5 /m'],
      'term-linearity': ['L = 4σ_d |cos α| / d', 'σ_d = σ_ρ / ρ²', 'd = ‖p − r‖', '(0.1)'],
      'term-gate': ['νᵢᵀ Sᵢ⁻¹ νᵢ', '5.9915', '13.8155'],
      'term-ransac': ['one measurement', '⌈log(1 − p) / log ε⌉', 'rescued'],
    };
    for (const [id, parts] of Object.entries(want)) {
      const text = got.terms[id];
      assert(text, `no glossary term ${id} (terms: ${Object.keys(got.terms).join(', ')})`);
      for (const part of parts) assert(text.includes(part), `${id} does not say "${part}": ${text.slice(0, 160)}`);
    }
    // The numbers it quotes are the library's: the χ² points of 2 dof, the NEES band of 3.
    const [low3, high3] = wasm.chi2Band(3);
    assert(low3.toFixed(2) === '0.22' && high3.toFixed(2) === '9.35' && FILTER_DEFAULTS.gate_chi2.toFixed(4) === '5.9915' && FILTER_DEFAULTS.initial_inverse_depth === 0.1 && FILTER_DEFAULTS.inverse_depth_std === 0.5 && FILTER_DEFAULTS.linearity_threshold === 0.1,
      `band ${low3}–${high3}, gate ${FILTER_DEFAULTS.gate_chi2}, ρ₀ ${FILTER_DEFAULTS.initial_inverse_depth}, σ_ρ ${FILTER_DEFAULTS.inverse_depth_std}, threshold ${FILTER_DEFAULTS.linearity_threshold}`);
    assert(got.presets === PRESETS.length, `the help lists ${got.presets} presets of ${PRESETS.length}`);
    // One step of the filter: the state's layout and each formula as the code writes it.
    const step = await page.evaluate(() => {
      const h = document.getElementById('help-step');
      let text = '';
      for (let e = h?.nextElementSibling; e && e.tagName !== 'H3'; e = e.nextElementSibling) text += ` ${e.textContent}`;
      return h ? text.replace(/\s+/g, ' ') : null;
    });
    assert(step, 'the help has no section "One step of the filter" (#help-step)');
    const src = async (file) => readFile(path.join(ROOT, 'src', 'ekf', file), 'utf8');
    const code = {
      'motion.rs': await src('motion.rs'), 'measurement.rs': await src('measurement.rs'), 'update/mod.rs': await src('update/mod.rs'),
      'associate.rs': await src('associate.rs'), 'inverse_depth.rs': source, 'state/mod.rs': await src('state/mod.rs'), 'docs/filter.md': filterSection,
    };
    // [what the help says, where the code says it, what the code says]
    const formulas = [
      ['x = (r, q, v, ω, y₁, …, y_N)', 'motion.rs', 'CAMERA_DIM: usize = 13'],
      ['the camera\'s 13 entries, position r (3), orientation quaternion q (4), velocity v (3) and angular velocity ω (3', 'motion.rs', '`x_c = (r^W, q^WC, v^W, ω^C)`, 13 values'],
      ['6 entries per feature in inverse depth, (x, y, z, θ, φ, ρ), and 3 per feature converted to XYZ', 'docs/filter.md', 'features in inverse depth `(x, y, z, θ, φ, ρ)`'],
      ['r⁻ = r + (v + V) Δt, q⁻ = q ⊗ q((ω + Ω) Δt), v⁻ = v + V, ω⁻ = ω + Ω', 'motion.rs', "r' = r + (v + V) Δt        q' = q ⊗ q((ω + Ω) Δt)"],
      ['Q = diag((σ_a Δt)² I₃, (σ_α Δt)² I₃)', 'motion.rs', 'Q = diag((σ_a Δt)² I₃, (σ_α Δt)² I₃)'],
      ['P⁻ = F P Fᵀ + G Q Gᵀ', 'state/mod.rs', "P' = F P Fᵀ + G Q Gᵀ"],
      ['P_cc⁻ = F P_cc Fᵀ + G Q Gᵀ, P_cy⁻ = F P_cy', 'motion.rs', "`P_cc' = F P_cc Fᵀ + G Q Gᵀ` with `F = ∂f/∂x_c`, `G = ∂f/∂(V, Ω)`"],
      ['h^C = R^CW (ρ (x_i − r^W) + m(θ, φ))', 'measurement.rs', 'h^C = R^CW (ρ (x_i − r^W) + m(θ, φ))'],
      ['h^C = R^CW (p − r^W)', 'measurement.rs', 'h^C = R^CW (p − r^W)'],
      ['ν = z − h(x⁻)', 'update/mod.rs', 'The innovation `z − h`'],
      ['S = H P⁻ Hᵀ + R', 'update/mod.rs', 'K_i = P H_iᵀ (H_i P H_iᵀ + R)⁻¹'],
      ['K = P⁻ Hᵀ S⁻¹', 'update/mod.rs', 'K_i = P H_iᵀ (H_i P H_iᵀ + R)⁻¹'],
      ['x⁺ = x⁻ + K ν', 'update/mod.rs', 'x ← x + W (L⁻¹ ν)'],
      ['P⁺ = (I − K H) P⁻ = P⁻ − K S Kᵀ — the plain form, not Joseph\'s', 'update/mod.rs', 'then `P ← P − K_i S_i K_iᵀ` with the last linearisation'],
      ['B = P⁻ Hᵀ, S = H B + R = L Lᵀ (Cholesky), W = B L⁻ᵀ', 'update/mod.rs', 'S = H B + σ² I = L Lᵀ'],
      ['x⁺ = x⁻ + W (L⁻¹ ν) and P⁺ = P⁻ − W Wᵀ', 'docs/filter.md', '`P ← P − W Wᵀ`'],
      ['NIS is |L⁻¹ ν|² = νᵀ S⁻¹ ν', 'update/mod.rs', 'NIS = |L⁻¹ ν|²'],
      ['When fewer than half of 6 or more pass, the step\'s process noise is taken 3 × larger in σ and the gate tried again, at most twice', 'associate.rs', 'RECOVERY_MIN_CANDIDATES: usize = 6'],
      ['3 × larger in σ', 'associate.rs', 'RECOVERY_SIGMA_FACTOR: f64 = 3.0'],
      ['at most twice', 'associate.rs', 'RECOVERY_ROUNDS: u32 = 2'],
      ['xᵢ = x⁻ + Kᵢ νᵢ', 'associate.rs', 'the mean after an EKF update with one random measurement'],
      ['⌈log(1 − p) / log ε⌉', 'associate.rs', '⌈log(1 − p) / log(ε)⌉'],
      ['low-innovation update', 'associate.rs', 'an EKF update with the best support (the low-innovation inliers)'],
      ['high-innovation inliers of a second update', 'associate.rs', 'are rescued (high-innovation inliers) for a second update'],
      ['θ = atan2(h_x, h_z), φ = atan2(−h_y, √(h_x² + h_z²))', 'inverse_depth.rs', '`θ = atan2(h_x, h_z)`, `φ = atan2(−h_y, √(h_x² + h_z²))`'],
      ['P_yy = J_c P_cc J_cᵀ + J_z diag(σ², σ², σ_ρ²) J_zᵀ, P_y· = J_c P_c·', 'state/mod.rs', '`P_yy = J_c P_cc J_cᵀ + J_z diag(σ_px², σ_px², σ_ρ²) J_zᵀ` and `P_y· = J_c P_c·`'],
    ];
    for (const [says, file, written] of formulas) {
      assert(step.includes(says), `the help's step does not say "${says}": ${step.slice(0, 200)}…`);
      assert(code[file].includes(written), `${file} no longer writes "${written}" (the help's "${says}")`);
    }
    const update = await src('update/mod.rs') + await src('update/gain.rs') + await src('apply.rs');
    assert(!/joseph/i.test(update), 'the update now mentions the Joseph form: the help says it is not used');
    // The defaults it quotes are the library's.
    assert(step.includes(`g (${FILTER_DEFAULTS.gate_chi2.toFixed(4)} by default`) && step.includes(`p = ${RANSAC_DEFAULTS.probability}`) && RANSAC_DEFAULTS.joint_test === 0.99 && step.includes('at 99 %')
      && step.includes(`(relative ρ₀ = ${FILTER_DEFAULTS.relative_inverse_depth})`) && step.includes(`ρ₀ ± σ_ρ (${FILTER_DEFAULTS.initial_inverse_depth} ± ${FILTER_DEFAULTS.inverse_depth_std} /m)`) && RANSAC_DEFAULTS.threshold === null && step.includes('< 2σ by default'),
      `the step's defaults: gate ${FILTER_DEFAULTS.gate_chi2}, p ${RANSAC_DEFAULTS.probability}, joint ${RANSAC_DEFAULTS.joint_test}, relative ${FILTER_DEFAULTS.relative_inverse_depth}, ρ₀ ${FILTER_DEFAULTS.initial_inverse_depth} ± ${FILTER_DEFAULTS.inverse_depth_std}, threshold ${RANSAC_DEFAULTS.threshold}`);
    // Every link of the help goes somewhere: a section of the page, a preset, or a file the
    // page's server has.
    const links = await page.evaluate(() => [...document.querySelectorAll('#help a[href]')].map((a) => ({ href: a.getAttribute('href'), help: a.dataset.help ?? null, text: a.textContent.trim() })));
    const nowhere = [];
    for (const l of links) {
      if (l.help || l.href.startsWith('#')) {
        const id = l.help ?? l.href.slice(1);
        if (!(await page.evaluate((id) => Boolean(document.getElementById(id)), id))) nowhere.push(`${l.text} → #${id}`);
      } else if (l.href.startsWith('?')) {
        if (!PRESETS.some((p) => `?${p.query}` === l.href)) nowhere.push(`${l.text} → ${l.href}`);
      } else {
        const r = await page.request.get(new URL(l.href, `${base}/`).href);
        if (!r.ok()) nowhere.push(`${l.text} → ${l.href} (HTTP ${r.status()})`);
      }
    }
    const docs = links.filter((l) => !l.help && !l.href.startsWith('#') && !l.href.startsWith('?'));
    assert(nowhere.length === 0 && docs.length >= 4 && links.some((l) => l.help === 'help-nees'), `links that go nowhere: ${nowhere.join('; ')} (of ${links.length}; ${docs.length} to files)`);
    // A link to a section scrolls the help to it.
    await page.click('#help a[data-help="help-nees"]');
    await page.waitForTimeout(300);
    const shown = await page.evaluate(() => {
      const body = document.querySelector('#help .help-body').getBoundingClientRect();
      const h = document.getElementById('help-nees').getBoundingClientRect();
      return { top: h.top - body.top, height: body.height };
    });
    assert(shown.top >= -2 && shown.top < 0.5 * shown.height, `the help's link to #help-nees: the section at ${JSON.stringify(shown)}`);
    await page.evaluate(() => { document.querySelector('#help .help-body').scrollTop = 0; });
    await page.screenshot({ path: path.join(SHOTS, 'help.png') });
    const fits = [];
    for (const width of [1366, 390]) {
      await page.setViewportSize({ width, height: 900 });
      await page.waitForTimeout(200);
      const box = await page.evaluate(() => {
        const r = document.getElementById('help').getBoundingClientRect();
        return { left: r.left, right: r.right, top: r.top, bottom: r.bottom, scroll: document.documentElement.scrollWidth, height: innerHeight };
      });
      await page.screenshot({ path: path.join(SHOTS, `help-${width}.png`) });
      assert(box.left >= 0 && box.right <= width && box.top >= 0 && box.bottom <= box.height && box.scroll <= width, `the help at ${width} px: ${JSON.stringify(box)}`);
      fits.push(`${width} px: ${Math.round(box.left)}–${Math.round(box.right)} × ${Math.round(box.top)}–${Math.round(box.bottom)}`);
    }
    await page.close();
    return `${Object.keys(got.paragraphs).length} paragraphs (${Object.keys(got.paragraphs).join(', ')}); ${Object.keys(want).length} glossary terms with their formulas; one step of the filter with ${formulas.length} formulas as the code writes them; ${links.length} links, all somewhere (${docs.length} to docs/); ${got.presets} presets; ${fits.join(', ')}`;
  });

  await check('the Help\'s head shows "monoslam <version>", Cargo.toml\'s version, on one line between the title and Close at 390 and 1366 px', async () => {
    const cargo = await readFile(path.join(ROOT, 'Cargo.toml'), 'utf8');
    const version = cargo.slice(cargo.indexOf('[package]')).match(/^version = "([^"]+)"/m)?.[1];
    assert(version, 'Cargo.toml has no [package] version');
    const lines = [];
    for (const viewport of [{ width: 390, height: 844 }, { width: 1366, height: 768 }]) {
      const page = await openPage(browser, `${base}/`, { viewport });
      await page.click('#help-button');
      await page.waitForFunction(() => document.getElementById('version').dataset.version);
      const got = await page.evaluate(() => {
        const box = (id) => {
          const r = document.getElementById(id).getBoundingClientRect();
          return { left: r.left, right: r.right, top: r.top, bottom: r.bottom, height: r.height };
        };
        const el = document.getElementById('version');
        return { text: el.textContent, data: el.dataset.version, lineHeight: parseFloat(getComputedStyle(el).lineHeight) || 16, v: box('version'), title: box('help-title'), close: box('help-close'), dialog: box('help') };
      });
      await page.screenshot({ path: path.join(SHOTS, `help-version-${viewport.width}.png`) });
      await page.close();
      const { v, title, close, dialog } = got;
      assert(got.text === `monoslam ${version}` && got.data === version, `at ${viewport.width} px the page says "${got.text}" (data-version ${got.data}), Cargo.toml ${version}`);
      assert(v.left >= title.right && v.right <= close.left && v.left >= dialog.left && v.right <= dialog.right && v.height < 1.5 * got.lineHeight, `at ${viewport.width} px the version's box ${JSON.stringify(v)} is not on one line between the title ${JSON.stringify(title)} and Close ${JSON.stringify(close)}`);
      lines.push(`${viewport.width} px: "${got.text}" at ${Math.round(v.left)}–${Math.round(v.right)} px, between the title (to ${Math.round(title.right)}) and Close (from ${Math.round(close.left)})`);
    }
    return lines.join('; ');
  });

  await check('the parameter panel shows the basic parameters first (the schema\'s basic flags), the rest under a closed "Advanced" that a link changing one of them opens', async () => {
    const page = await openPage(browser, `${base}/`);
    const panel = () => page.evaluate(() => {
      const keys = (sel) => [...document.querySelectorAll(sel)].map((r) => (r.dataset.group ? `${r.dataset.group}.${r.dataset.key}` : r.querySelector('input').id.replace(/^p-/, '')));
      const advanced = document.getElementById('advanced');
      return {
        basic: keys('#params > .field, #params > fieldset .field'),
        advanced: keys('#advanced .field'),
        open: advanced.open,
        summary: advanced.querySelector('summary').textContent,
        firstAdvanced: [...document.getElementById('params').children].indexOf(advanced),
        children: document.getElementById('params').children.length,
      };
    });
    const room = await panel();
    const want = ['initFromTruth', ...GROUPS.flatMap((g) => g.fields.filter((f) => f.basic).map((f) => `${g.group}.${f.key}`))];
    const all = GROUPS.reduce((n, g) => n + g.fields.length, 1);
    assert(JSON.stringify(room.basic) === JSON.stringify(want), `basic ${room.basic.join(', ')}; want ${want.join(', ')}`);
    assert(room.basic.length >= 8 && room.basic.length <= 12 && room.basic.length + room.advanced.length === all, `${room.basic.length} basic + ${room.advanced.length} advanced of ${all}`);
    assert(!room.open && room.firstAdvanced === room.children - 1 && room.summary === `Advanced: ${room.advanced.length} more parameters`, `Advanced: ${JSON.stringify(room)}`);
    const schemaBasic = wasm.filterSchema().filter((f) => f.basic).map((f) => f.key);
    await page.close();
    // A link that changes an advanced field (the camera's focal length) opens Advanced.
    const linked = await openPage(browser, `${base}/?source=room&camera.fx=400`);
    const l = await linked.evaluate(() => ({ open: document.getElementById('advanced').open, changed: document.querySelector('#advanced .field[data-key=fx]').classList.contains('changed') }));
    await linked.close();
    assert(l.open && l.changed, `?camera.fx=400: Advanced open ${l.open}, fx marked ${l.changed}`);
    return `room: ${room.basic.length} basic (${room.basic.join(', ')}), ${room.advanced.length} under Advanced (closed); the schema's basic: ${schemaBasic.join(', ')}; ?camera.fx=400 opens Advanced`;
  });

  await check('every control and canvas has an accessible name (Chromium\'s accessibility tree): the live run\'s, the panel\'s and the Experiments tab\'s with results', async () => {
    // The Experiments tab with results: the built sweep run to its end.
    const lab = await openLab(browser, `${base}/`);
    const built = await buildSweep(lab);
    const ran = await runExperiment(lab);
    assert(built.runs === '12' && ran.state === 'done' && ran.done === 12, `the sweep whose results are named: ${JSON.stringify(built)}, then ${JSON.stringify(ran)}`);
    const experimentsTab = await unnamedInAxTree(lab);
    await lab.close();
    const page = await openPage(browser, `${base}/`);
    await page.click('#uploads summary');
    const live = await unnamedInAxTree(page);
    const vector = await page.evaluate(() => [...document.querySelectorAll('.field.vector input')].map((i) => i.getAttribute('aria-label')));
    await page.close();
    for (const [where, r] of [['the live run', live], ['the Experiments tab', experimentsTab]]) {
      assert(r.unnamed.length === 0, `${where}: no name: ${r.unnamed.join(', ')}`);
    }
    assert(vector.length >= 13 && vector.every(Boolean) && vector.includes('initial rotation q⁰, w'), `the vector boxes: ${vector.join(', ')}`);
    const count = (r) => Object.entries(r.counts).map(([k, v]) => `${v} ${k}`).join(', ');
    return `live run: ${count(live)}, all named (${live.canvases} canvases as named images; vector boxes "${vector[0]}" … "${vector.at(-1)}"); Experiments tab: ${count(experimentsTab)}, all named`;
  });

  await check('the learner\'s page at 390, 768 and 1366 px: the first visit\'s overlay and the help fit, a preset plays from one click, the 3-D view draws, the timeline goes back, the live Sim(3) metrics show, the PNG and the WebM save, every target is in reach and every control named', async () => {
    const details = [];
    for (const screen of SCREENS) {
      const at = `at ${screen.width} px`;
      const before = problems.length;
      const page = await openPage(browser, `${base}/`, { viewport: screen, firstVisit: true });
      // The box of an element, and whether it lies inside the screen's width.
      const boxOf = (sel) => page.evaluate((sel) => {
        const r = document.querySelector(sel).getBoundingClientRect();
        return { left: r.left, right: r.right, top: r.top, bottom: r.bottom, width: r.width, height: r.height, scroll: document.documentElement.scrollWidth };
      }, sel);
      const inside = (b) => b.left >= 0 && b.right <= screen.width + 0.5 && b.width > 0 && b.scroll <= screen.width;
      // 2. The overlay on a first visit, inside the screen, its buttons big enough to touch.
      const guide = await page.evaluate(() => document.getElementById('guide').open);
      const guideBox = await boxOf('#guide');
      const closeBox = await boxOf('#guide-close');
      assert(guide && inside(guideBox) && guideBox.top >= 0 && guideBox.bottom <= screen.height, `${at}: the overlay (open ${guide}) ${JSON.stringify(guideBox)}`);
      assert(screen.width >= 900 || closeBox.height >= TOUCH_PX, `${at}: "Got it" is ${closeBox.height} px high`);
      if (screen.width === 390) await page.screenshot({ path: path.join(SHOTS, 'guide-390.png') });
      await page.click('#guide-close');
      // The help, inside the screen; Escape closes it.
      await page.click('#help-button');
      const helpBox = await boxOf('#help');
      assert(inside(helpBox) && helpBox.top >= 0 && helpBox.bottom <= screen.height, `${at}: the help ${JSON.stringify(helpBox)}`);
      await page.screenshot({ path: path.join(SHOTS, `help-open-${screen.width}.png`) });
      await page.keyboard.press('Escape');
      // 3. A preset from one click: the URL is its query, it plays.
      const preset = PRESETS.find((p) => p.id === 'outliers-ransac');
      const chip = await boxOf(`#preset-list a[data-preset="${preset.id}"]`);
      assert(inside(chip) && (screen.width >= 900 || chip.height >= TOUCH_PX), `${at}: the ${preset.id} chip ${JSON.stringify(chip)}`);
      const run = (await status(page)).run;
      await page.click(`#preset-list a[data-preset="${preset.id}"]`);
      await page.waitForFunction((r) => { const d = document.getElementById('status').dataset; return d.run !== r && Number(d.frames) >= 30; }, run, { timeout: 30000 });
      const pairs = (q) => [...new URLSearchParams(q)].map(([k, v]) => `${k}=${v}`).sort().join('&');
      const url = await page.evaluate(() => location.search);
      assert(pairs(url) === pairs(preset.query), `${at}: after the ${preset.id} chip the URL is ${url}`);
      // Back to the room, played to the end at full speed.
      await page.goto(`${base}/`);
      await page.waitForFunction(() => ['playing', 'paused', 'done'].includes(document.getElementById('status').dataset.state));
      await page.selectOption('#speed', 'max');
      await page.waitForFunction(() => document.getElementById('status').dataset.state === 'done', null, { timeout: 30000 });
      // 5. The 3-D view drawn (WebGL) once in sight; the timeline back to frame 100.
      await page.locator('#view-3d').scrollIntoViewIfNeeded();
      await page.waitForTimeout(250);
      const { sample: _, ...view3d } = await canvasPixels(page, 'view-3d');
      assert(view3d.webgl === 'yes' && view3d.ink > 0.01 && view3d.points > 10 && inside(view3d), `${at}: the 3-D view ${JSON.stringify(view3d)}`);
      if (screen.width !== 1366) await page.screenshot({ path: path.join(SHOTS, `view3d-${screen.width}.png`) });
      const slider = await boxOf('#timeline');
      assert(inside(slider) && (screen.width >= 900 || slider.height >= TOUCH_PX), `${at}: the timeline ${JSON.stringify(slider)}`);
      await page.evaluate(() => {
        const t = document.getElementById('timeline');
        t.value = '100';
        t.dispatchEvent(new Event('input'));
      });
      await page.waitForFunction(() => /^frame 100 /.test(document.getElementById('camera-view').dataset.caption ?? '') && /up to frame 100 /.test(document.querySelector('#summary dd.summary-frames')?.textContent ?? ''), null, { timeout: 5000 });
      await page.click('#timeline-live');
      await page.waitForFunction(() => !/timeline/.test(document.querySelector('#summary dd.summary-frames')?.textContent ?? 'timeline'), null, { timeout: 5000 });
      // 6. The live metrics: the aligned error and the scale beside the raw one, the NEES note.
      const rows = await summaryOf(page);
      const aligned = rows['… after the best Sim(3) alignment (the shape)'] ?? '';
      const scale = Number(rows['… the alignment\'s scale (truth m per estimate unit)']);
      assert(/^\d+\.\d{4} m · \d+\.\d\d % of the/.test(aligned) && scale > 0.5 && scale < 2 && rows['position error RMS (raw)'] && Object.keys(rows).includes(''), `${at}: the summary ${JSON.stringify(rows)}`);
      const metrics = await boxOf('#summary');
      assert(inside(metrics), `${at}: the summary box ${JSON.stringify(metrics)}`);
      // 7. The PNG (views, 3-D, plots) and a short WebM.
      const png = await download(page, 'dl-png');
      const size = png.bytes.readUInt32BE(16) + '×' + png.bytes.readUInt32BE(20);
      assert(png.bytes.subarray(1, 4).toString() === 'PNG' && png.bytes.readUInt32BE(20) > 400, `${at}: the PNG ${png.name} ${size}`);
      await page.click('#rec-start');
      await page.waitForTimeout(600);
      const webm = await download(page, 'rec-stop');
      assert(webm.bytes.subarray(0, 4).equals(Buffer.from([0x1a, 0x45, 0xdf, 0xa3])) && webm.bytes.length > 500, `${at}: the WebM ${webm.name} ${webm.bytes.length} bytes`);
      // 8. Every control and canvas named; every target in reach (below 900 px: 44 px).
      const ax = await unnamedInAxTree(page);
      assert(ax.unnamed.length === 0, `${at}: unnamed: ${ax.unnamed.join(', ')}`);
      const got = await layoutOf(page);
      assert(got.overlaps.length === 0 && got.scroll <= screen.width, `${at}: overlapping ${got.overlaps.join(', ')}, ${got.scroll} px wide`);
      if (screen.width < 900) assert(got.small.length === 0, `${at}: touch targets under ${TOUCH_PX} px: ${got.small.slice(0, 6).join(', ')}`);
      assert(problems.length === before, `${at}: ${problems.slice(before).join('; ')}`);
      await page.close();
      details.push(`${screen.width} px: overlay ${Math.round(guideBox.width)} px wide, help ${Math.round(helpBox.width)} px, ${preset.id} chip ${Math.round(chip.height)} px high played, 3-D ${Math.round(view3d.width)} px wide ${(100 * view3d.ink).toFixed(0)} % inked, timeline to 100 and back, aligned ${aligned.split(' ·')[0]} scale ${scale}, PNG ${size}, WebM ${webm.bytes.length} B, ${Object.values(ax.counts).reduce((a, b) => a + b, 0)} named controls`);
    }
    return details.join(' | ');
  });
});
