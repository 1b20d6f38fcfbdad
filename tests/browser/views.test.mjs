// The page's views and exports in headless Chromium, each case on its own page: the PNG draws the
// 3-D view when it was left undrawn out of sight, holds the views, the 3-D view at its canvas's
// pixels and the plots; recording saves a WebM; the 3-D view draws (WebGL), orbits and zooms; the
// timeline's frame moves the views, the deleted features, the summary box and the plots' cursor;
// the live Sim(3) metrics are the wasm Runner's; and the layout holds on a phone, a tablet and a
// laptop (every view and plot drawn, nothing overlapping, 44 px touch targets). Screenshots go to
// out/screenshots/.
//
// Run from the repository root after scripts/build-pkg:  node tests/browser/views.test.mjs
// The last line is "N passed, M failed"; the exit status is 1 if any case failed. ONLY=regex runs
// only the cases whose name matches.

import { writeFile } from 'node:fs/promises';
import path from 'node:path';
import { wasm } from '../../www/worker/wasm-loader.js';
import { Run } from '../../www/worker/engine.js';
import { SHOTS, VIEWPORT, assert, problems, openPage, summaryOf, download, room } from './lib.mjs';
import { SCREENS, TOUCH_PX, layoutOf, answers, canvasPixels } from './layout.mjs';
import { suite } from './suite.mjs';

suite(async ({ check, browser, base }) => {
  const { roomSet, roomRunInput } = room();

  await check('the PNG draws the 3-D view first when it was left undrawn out of sight (1366 × 600: it is below the fold)', async () => {
    const page = await openPage(browser, `${base}/`, { viewport: { width: 1366, height: 600 } });
    await page.waitForFunction(() => Number(document.getElementById('status').dataset.frames) >= 30);
    await page.click('#play'); // pause
    await page.waitForFunction(() => document.getElementById('status').dataset.state === 'paused');
    await page.waitForTimeout(150);
    const view = () => page.evaluate(() => {
      const c = document.getElementById('view-3d');
      return { top: c.getBoundingClientRect().top, draws: Number(c.dataset.draws ?? 0), points: Number(c.dataset.points ?? 0), frame: document.getElementById('status').dataset.frames };
    });
    const before = await view();
    await download(page, 'dl-png');
    const after = await view();
    await page.close();
    assert(before.top > 600, `the 3-D view's top at ${before.top} px is in the 600-px window`);
    assert(after.draws === before.draws + 1 && after.points > 10, `the PNG: the 3-D view drawn ${before.draws} → ${after.draws} times, ${after.points} map points`);
    return `out of sight at ${before.top.toFixed(0)} px: drawn ${before.draws} times in ${before.frame} frames, then once for the PNG (${after.points} map points)`;
  });

  await check('export: the PNG has the views, the 3-D view (its canvas\'s pixels) and the plots (plot pixels inked); Start/Stop recording saves a WebM (EBML magic) of the robot\'s-eye and map views', async () => {
    const page = await openPage(browser, `${base}/`);
    await page.waitForFunction(() => Number(document.getElementById('status').dataset.frames) >= 30);
    const idle = await page.evaluate(() => [document.getElementById('rec-start').disabled, document.getElementById('rec-stop').disabled]);
    await page.click('#rec-start');
    const during = await page.evaluate(() => [document.getElementById('rec-start').disabled, document.getElementById('rec-stop').disabled, document.getElementById('rec-state').dataset.state]);
    await page.waitForTimeout(1500);
    const webm = await download(page, 'rec-stop');
    const after = await page.evaluate(() => [document.getElementById('rec-start').disabled, document.getElementById('rec-stop').disabled]);
    await writeFile(path.join(SHOTS, 'room-run.webm'), webm.bytes);
    assert(JSON.stringify(idle) === '[false,true]' && JSON.stringify(during) === '[true,false,"recording"]' && JSON.stringify(after) === '[false,true]', `buttons idle ${idle}, recording ${during}, after ${after}`);
    assert(webm.name.endsWith('.webm') && webm.bytes.length > 1000, `${webm.name}: ${webm.bytes.length} bytes`);
    assert(webm.bytes.subarray(0, 4).equals(Buffer.from([0x1a, 0x45, 0xdf, 0xa3])), `WebM starts ${webm.bytes.subarray(0, 4).toString('hex')}, not the EBML magic 1a45dfa3`);
    await page.click('#play'); // pause: the views and the plots stay as they are
    await page.waitForFunction(() => document.getElementById('status').dataset.state === 'paused');
    await page.waitForTimeout(150);
    const png = await download(page, 'dl-png');
    await writeFile(path.join(SHOTS, 'room-views-plots.png'), png.bytes);
    const got = await page.evaluate(async (b64) => {
      const bytes = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
      const img = await createImageBitmap(new Blob([bytes], { type: 'image/png' }));
      const c = document.createElement('canvas');
      c.width = img.width;
      c.height = img.height;
      const ctx = c.getContext('2d');
      ctx.drawImage(img, 0, 0);
      const [cam, top, side, v3] = ['camera-view', 'top-view', 'side-view', 'view-3d'].map((id) => document.getElementById(id));
      // composeViews: caption 26 px, padding 8 px, the camera beside the two map views, the 3-D
      // view under them, then the plots.
      const viewsH = 26 + Math.max(cam.height, top.height + side.height + 8) + 16;
      // The 3-D view's pixels in the PNG are the canvas's (WebGL, preserveDrawingBuffer).
      const own = document.createElement('canvas');
      own.width = v3.width;
      own.height = v3.height;
      const octx = own.getContext('2d');
      octx.fillStyle = '#fff';
      octx.fillRect(0, 0, own.width, own.height);
      octx.drawImage(v3, 0, 0);
      const a = octx.getImageData(0, 0, own.width, own.height).data;
      const b = ctx.getImageData(8, viewsH, own.width, own.height).data;
      let diff = 0;
      let ink3d = 0;
      for (let i = 0; i < a.length; i += 4) {
        diff += Math.abs(a[i] - b[i]) + Math.abs(a[i + 1] - b[i + 1]) + Math.abs(a[i + 2] - b[i + 2]);
        if (b[i] < 200 || b[i + 1] < 200 || b[i + 2] < 200) ink3d += 1;
      }
      const plotsTop = viewsH + v3.height + 8;
      const below = ctx.getImageData(0, plotsTop, c.width, c.height - plotsTop).data;
      let ink = 0;
      for (let i = 0; i < below.length; i += 4) if (below[i] < 200 || below[i + 1] < 200 || below[i + 2] < 200) ink += 1;
      return { width: img.width, height: img.height, viewsH, plotsTop, v3: [v3.width, v3.height], diff3d: diff / (a.length / 4), ink3d, ink, plots: document.querySelectorAll('.plot .uplot').length };
    }, png.bytes.toString('base64'));
    await page.close();
    assert(got.height > got.plotsTop + 100, `the PNG is ${got.width}×${got.height}, the views and the 3-D view alone ${got.plotsTop} high`);
    assert(got.v3[0] > 100 && got.v3[1] > 100 && got.diff3d < 1 && got.ink3d > 1000, `the 3-D view (${got.v3.join('×')}) in the PNG differs from its canvas by ${got.diff3d.toFixed(2)} per pixel, ${got.ink3d} inked pixels`);
    assert(got.ink > 5000, `only ${got.ink} inked pixels under the views (${got.plots} plots)`);
    return `WebM ${webm.bytes.length} bytes after 1.5 s (starts 1a45dfa3); PNG ${got.width}×${got.height} (views ${got.viewsH} px high, then the ${got.v3.join('×')} 3-D view: ${got.ink3d} inked pixels, ${got.diff3d.toFixed(3)} off its canvas per pixel), ${got.ink} inked pixels of ${got.plots} plots under them`;
  });

  await check('the 3-D view draws the run (WebGL, non-blank), a drag orbits it (the picture changes), the wheel zooms; the timeline goes back to a frame: the robot\'s-eye view\'s frame label, the views, the deleted features, the summary box and a line on the plots follow, "latest" comes back', async () => {
    const page = await openPage(browser, `${base}/`);
    await page.selectOption('#speed', 'max');
    await page.waitForFunction(() => document.getElementById('status').dataset.state === 'done', null, { timeout: 20000 });
    await page.waitForTimeout(200);
    await page.locator('#view-3d').scrollIntoViewIfNeeded();
    await page.waitForTimeout(200); // drawn once in sight
    const differing = (a, b) => a.sample.reduce((n, v, i) => n + (Math.abs(v - b.sample[i]) > 24 ? 1 : 0), 0);
    const before = await canvasPixels(page, 'view-3d');
    assert(before.webgl === 'yes' && before.ink > 0.01 && before.points > 10, `3-D view: WebGL ${before.webgl}, ${(100 * before.ink).toFixed(1)} % of the pixels inked, ${before.points} map points`);
    // Headless Chromium without a GPU draws WebGL in software (SwiftShader): no multisampling.
    assert(before.antialias === 'false', `3-D view in software WebGL: antialias ${before.antialias}`);
    const box = await page.locator('#view-3d').boundingBox();
    await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
    await page.mouse.down();
    await page.mouse.move(box.x + box.width / 2 + 120, box.y + box.height / 2 + 40, { steps: 6 });
    await page.mouse.up();
    const dragged = await canvasPixels(page, 'view-3d');
    const changed = differing(before, dragged);
    assert(dragged.orbit !== before.orbit && changed > 200 && dragged.ink > 0.01, `after a drag: orbit ${before.orbit} → ${dragged.orbit}, ${changed} sampled pixels changed`);
    await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
    await page.mouse.wheel(0, -300);
    await page.waitForTimeout(100);
    const zoomed = await canvasPixels(page, 'view-3d');
    const distance = (o) => Number(o.orbit.split(',')[2]);
    assert(distance(zoomed) < distance(dragged), `the wheel did not zoom in: distance ${distance(dragged)} → ${distance(zoomed)}`);
    await page.screenshot({ path: path.join(SHOTS, 'view3d.png'), fullPage: false, clip: { x: 0, y: Math.max(0, box.y - 60), width: VIEWPORT.width, height: Math.min(VIEWPORT.height, box.height + 120) } });
    // The timeline: back to frame 100.
    const latest = await page.evaluate(() => document.getElementById('camera-view').dataset.caption);
    // The summary box as text, label → value; the deleted features the 3-D view draws.
    const summaryNow = () => page.evaluate(() => {
      const out = {};
      const dts = [...document.querySelectorAll('#summary dt')];
      for (const dt of dts) out[dt.textContent] = dt.nextElementSibling?.textContent ?? '';
      return { rows: out, retired: Number(document.getElementById('view-3d').dataset.retired) };
    });
    const deletedOf = (rows) => Number((rows['features in the state / deleted'] ?? '').split('/')[1]);
    const summaryLatest = await summaryNow();
    const cameraBefore = await canvasPixels(page, 'camera-view');
    const top = await canvasPixels(page, 'top-view');
    await page.evaluate(() => {
      const s = document.getElementById('timeline');
      s.value = '100';
      s.dispatchEvent(new Event('input'));
    });
    await page.waitForFunction(() => /^frame 100 /.test(document.getElementById('camera-view').dataset.caption ?? ''), null, { timeout: 5000 });
    await page.waitForTimeout(100);
    const got = await page.evaluate(() => ({
      caption: document.getElementById('camera-view').dataset.caption,
      label: document.getElementById('timeline-label').textContent,
      slider: document.getElementById('timeline').value,
      cursors: [...document.querySelectorAll('.plot[data-cursor]')].map((p) => p.dataset.cursor),
      state: document.getElementById('status').dataset.state,
    }));
    const cameraAt = await canvasPixels(page, 'camera-view');
    const topAt = await canvasPixels(page, 'top-view');
    const summaryAt = await summaryNow();
    await page.screenshot({ path: path.join(SHOTS, 'timeline.png') });
    // The summary box is the run's after frame 100 (the Runner's then), the deleted features
    // those deleted by then: fewer than at the end, and as many as the summary counts.
    assert(/^101 of 300, up to frame 100 /.test(summaryAt.rows.frames ?? ''), `summary frames at 100: "${summaryAt.rows.frames}" (latest "${summaryLatest.rows.frames}")`);
    assert(summaryAt.rows['reprojection RMS'] !== summaryLatest.rows['reprojection RMS'], `the summary's reprojection RMS stayed ${summaryAt.rows['reprojection RMS']}`);
    assert(deletedOf(summaryAt.rows) < deletedOf(summaryLatest.rows) && summaryAt.retired === deletedOf(summaryAt.rows) && summaryLatest.retired === deletedOf(summaryLatest.rows),
      `deleted: at 100 the summary says ${deletedOf(summaryAt.rows)} and the 3-D view draws ${summaryAt.retired}; at the end ${deletedOf(summaryLatest.rows)} and ${summaryLatest.retired}`);
    assert(got.cursors.length >= 3 && got.cursors.every((c) => c === '100'), `plot cursors ${got.cursors}`);
    assert(differing(cameraBefore, cameraAt) > 100 && differing(top, topAt) > 20, `the views did not change: camera ${differing(cameraBefore, cameraAt)}, top ${differing(top, topAt)} sampled pixels`);
    assert(got.label.startsWith('frame 100 of 299') && got.slider === '100', `timeline label "${got.label}", slider at ${got.slider}`);
    await page.click('#timeline-live');
    await page.waitForFunction((c) => document.getElementById('camera-view').dataset.caption === c, latest, { timeout: 5000 });
    const cursorsAfter = await page.evaluate(() => [...document.querySelectorAll('.plot[data-cursor]')].map((p) => p.dataset.cursor).filter(Boolean));
    await page.close();
    assert(cursorsAfter.length === 0, `cursors left after "latest": ${cursorsAfter}`);
    return `3-D: ${(100 * before.ink).toFixed(1)} % of the pixels inked, ${before.points} map points, antialias ${before.antialias} (software WebGL); a drag changed ${changed} of ${before.sample.length / 3} sampled pixels (orbit ${before.orbit} → ${dragged.orbit}); the wheel: distance ${distance(dragged).toFixed(2)} → ${distance(zoomed).toFixed(2)}; timeline to 100: "${got.caption.slice(0, 40)}…" (was "${latest.slice(0, 12)}…"), label "${got.label}", cursor on ${got.cursors.length} plots, ${got.state}; summary "${summaryAt.rows.frames}", RMS ${summaryAt.rows['reprojection RMS']} (end ${summaryLatest.rows['reprojection RMS']}), deleted ${summaryAt.retired} (end ${summaryLatest.retired}); "latest" back`;
  });

  await check('live metrics: the summary shows the Sim(3)-aligned ATE (m, % of the path) and the scale beside the raw error, the wasm Runner\'s (the report\'s at the end); NEES has its note; no "suspect" badge on a trusted run', async () => {
    const page = await openPage(browser, `${base}/`);
    await page.selectOption('#speed', 'max');
    // While it runs: the aligned error is shown (a number) before the end.
    await page.waitForFunction(() => Number(document.getElementById('status').dataset.frames) >= 60);
    const early = (await summaryOf(page))['… after the best Sim(3) alignment (the shape)'];
    await page.waitForFunction(() => document.getElementById('status').dataset.state === 'done', null, { timeout: 20000 });
    await page.waitForTimeout(150);
    const rows = await summaryOf(page);
    const got = await page.evaluate(() => ({
      badge: document.getElementById('suspect-badge')?.hidden,
      note: document.querySelector('#summary dd.nees-note')?.textContent ?? '',
      order: [...document.querySelectorAll('#summary dd')].map((d) => d.className),
    }));
    await page.locator('#summary').screenshot({ path: path.join(SHOTS, 'live-metrics.png') });
    await page.close();
    // The same run in Node: the Runner's summary and the report.
    const run = new Run(wasm, roomSet, roomRunInput);
    while (run.step());
    const m = run.summary();
    const x = run.report().metrics;
    run.free();
    const close = (a, b) => Math.abs(a - b) <= 1e-9 * Math.max(Math.abs(b), 1);
    assert(close(m.ateSim3, x.ate_rmse_sim3) && close(m.sim3Scale, x.sim3_scale) && close(m.trajectoryLength, x.trajectory_length), `summary ${JSON.stringify(m)} ≠ report ${JSON.stringify(x)}`);
    const aligned = rows['… after the best Sim(3) alignment (the shape)'];
    const want = `${m.ateSim3.toFixed(4)} m · ${(100 * m.ateSim3OfPath).toFixed(2)} % of the ${m.trajectoryLength.toFixed(2)} m path`;
    assert(aligned === want, `the page shows "${aligned}", the Runner's summary gives "${want}"`);
    assert(rows['… the alignment\'s scale (truth m per estimate unit)'] === m.sim3Scale.toFixed(3), `scale ${rows['… the alignment\'s scale (truth m per estimate unit)']}`);
    assert(m.ateSim3 < m.ateRaw && rows['position error RMS (raw)'] === `${m.ateRaw.toFixed(4)} m`, `raw ${rows['position error RMS (raw)']}, aligned ${m.ateSim3}`);
    assert(got.order.indexOf('ate-sim3') === got.order.indexOf('ate-raw') + 1, `the aligned error is not beside the raw: ${got.order}`);
    assert(/unobservable|cannot observe the scale/.test(got.note) && got.order.indexOf('nees-note') === got.order.indexOf('nees') + 1, `NEES note "${got.note}"`);
    assert(/^\d/.test(early ?? ''), `at frame 60 the aligned error reads "${early}"`);
    assert(got.badge === true, 'the "suspect" badge is shown on a trusted run');
    return `raw ${rows['position error RMS (raw)']}, aligned ${aligned}, scale ${m.sim3Scale.toFixed(3)} (report: ${x.ate_rmse_sim3.toFixed(4)} m, ${x.sim3_scale.toFixed(3)}); at frame ≥ 60: ${early}; mean NEES ${rows['mean NEES (3 if consistent)']} with its note`;
  });

  await check('the layout at 390×844, 768×1024 and 1366×768: one column on a phone, the sidebar under the views below 900 px and beside them above; no console error, every view and plot drawn at its size, nothing overlapping, no sideways scroll, the fps and the whole status line shown, number boxes wide enough for their values, touch targets of 44 px below 900 px', async () => {
    const details = [];
    for (const screen of SCREENS) {
      const before = problems.length;
      const page = await openPage(browser, `${base}/`, { viewport: screen });
      await page.click('#uploads summary'); // its file inputs are measured too
      await page.waitForFunction(() => Number(document.getElementById('status').dataset.frames) >= 60 && Number(document.getElementById('fps').dataset.fps) > 0, null, { timeout: 15000 });
      await page.waitForTimeout(150); // the plots' next redraw
      const got = await layoutOf(page);
      await page.evaluate(() => scrollTo(0, 0));
      await page.screenshot({ path: path.join(SHOTS, `layout-${screen.width}.png`) });
      const at = `at ${screen.width} px`;
      assert(problems.length === before, `${at}: ${problems.slice(before).join('; ')}`);
      assert(got.scroll <= screen.width, `${at}: the page scrolls sideways (${got.scroll} px wide)`);
      assert(got.overlaps.length === 0, `${at}: overlapping: ${got.overlaps.join(', ')}`);
      for (const v of got.views) assert(v.fitted && v.ink > 0.01, `${at}: ${v.id} (${v.css}) ${v.fitted ? '' : 'not drawn at its size, '}${(100 * v.ink).toFixed(2)} % inked`);
      for (const p of got.plots) assert(p.drawn && p.ink >= 30, `${at}: ${p.id} ${p.drawn ? `has ${p.ink} pixels of its series` : `is not drawn (${p.note})`}`);
      assert(got.fps.inside && got.fps.value > 0 && /\d/.test(got.fps.text), `${at}: the fps "${got.fps.text}" (${got.fps.value}), inside the screen: ${got.fps.inside}`);
      assert(!got.status.cut && got.status.title === got.status.text, `${at}: the status line "${got.status.text}" is cut (title "${got.status.title}")`);
      assert(got.narrow.length === 0, `${at}: number boxes too narrow: ${got.narrow.join(', ')}`);
      assert(got.gate && got.gate.value === '13.8155', `${at}: the gate box shows ${JSON.stringify(got.gate)}`);
      assert(got.clashes.length === 0, `${at}: series of one plot in colours not told apart: ${got.clashes.join(', ')}`);
      assert(got.clipped.length === 0, `${at}: axis labels cut at a plot's side: ${got.clipped.join(', ')}`);
      assert(got.tall.length === 0, `${at}: cards taller than their contents: ${got.tall.join(', ')}`);
      const b = got.boxes;
      const column = ['camera-view', 'top-view', 'side-view', 'plot-error', 'plot-features', 'summary'].map((id) => b[id]);
      const sideBySide = (x, y) => Math.abs(x.top - y.top) < 1 && x.right <= y.left;
      if (screen.width < 900) {
        assert(got.sidebar.top >= b['plot-features'].bottom && got.sidebar.top >= b.summary.bottom && got.sidebar.width >= screen.width - 20, `${at}: the sidebar is not under the run: ${JSON.stringify(got.sidebar)}`);
        assert(got.small.length === 0, `${at}: touch targets under ${TOUCH_PX} px: ${got.small.slice(0, 6).join(', ')}${got.small.length > 6 ? ` and ${got.small.length - 6} more` : ''}`);
      } else {
        assert(got.sidebar.left >= got.main.right - 1 && got.sidebar.top < 1, `${at}: the sidebar is not beside the run: ${JSON.stringify(got.sidebar)}`);
      }
      if (screen.width < 600) {
        assert(column.every((x) => Math.abs(x.left - column[0].left) < 1 && x.width >= got.main.width - 20), `${at}: not one column: ${column.map((x) => `${x.left.toFixed(0)}+${x.width.toFixed(0)}`).join(', ')}`);
        assert(column.every((x, i) => i === 0 || x.top >= column[i - 1].bottom), `${at}: the column is not in order`);
      } else {
        assert(sideBySide(b['camera-view'], b['top-view']) && sideBySide(b['plot-error'], b['plot-reprojection']), `${at}: the views or the plots are not side by side`);
      }
      const columns = new Set(got.plots.map((p) => Math.round(b[p.id].left))).size;
      // Shrunk to nothing and back: no loop, no error, every view drawn again at its size.
      let tiny = '';
      if (screen.width === 390) {
        for (const width of [120, 1]) {
          await page.setViewportSize({ width, height: screen.height });
          await page.waitForTimeout(250);
          assert(await answers(page), `at ${width} px the page does not answer`);
        }
        await page.setViewportSize(screen);
        await page.waitForTimeout(300);
        const again = await layoutOf(page);
        assert(problems.length === before && again.views.every((v) => v.fitted && v.ink > 0.01), `after 120 and 1 px: ${problems.slice(before).join('; ')} ${JSON.stringify(again.views)}`);
        tiny = '; at 120 and 1 px wide it answers, and back at 390 every view is drawn again';
      }
      await page.close();
      details.push(`${screen.width} px: ${got.plots.length} plots in ${columns} column(s), sidebar ${screen.width < 900 ? 'under' : 'beside'}, views ${got.views.map((v) => `${v.css} ${(100 * v.ink).toFixed(0)} %`).join(' / ')}, plot series ${got.plots.map((p) => p.ink).join('/')} px, `
        + `fps "${got.fps.text}", status on ${got.status.lines} line(s), box slack ≥ ${got.slack.toFixed(0)} px (gate ${got.gate.value} in ${got.gate.width} px), smallest target ${got.smallest.toFixed(0)} px, `
        + `series colours ≥ ΔE ${got.leastDe.toFixed(0)} apart, cards ≤ ${got.slackMost.toFixed(0)} px taller than their contents${tiny}`);
    }
    return details.join(' | ');
  });
  await check('the plots with NIS in the thousands (10 % outliers, no gate) at 390×844, 768×1024 and 1366×768: each y axis as wide as its labels (none cut at its canvas\'s side), the series of each plot in colours told apart, no card taller than its contents', async () => {
    const details = [];
    for (const screen of SCREENS) {
      const page = await openPage(browser, `${base}/?source=room&corruption.outlier_fraction=0.1&filter.gate_chi2=null`, { viewport: screen });
      await page.selectOption('#speed', 'max');
      await page.waitForFunction(() => document.getElementById('status').dataset.state === 'done', null, { timeout: 30000 });
      await page.waitForTimeout(200); // the last redraw
      const got = await layoutOf(page);
      const nis = await page.evaluate(() => Number([...document.querySelectorAll('#summary dt')].find((dt) => dt.textContent.startsWith('mean NIS'))?.nextElementSibling.textContent));
      await page.locator('#plots').screenshot({ path: path.join(SHOTS, `plots-no-gate-${screen.width}.png`) });
      await page.close();
      const at = `at ${screen.width} px`;
      assert(nis > 1000, `${at}: the mean NIS/dof is ${nis}, not in the thousands: the case does not test long labels`);
      assert(got.clipped.length === 0, `${at}: axis labels cut at a plot's side: ${got.clipped.join(', ')}`);
      assert(got.clashes.length === 0, `${at}: series of one plot in colours not told apart: ${got.clashes.join(', ')}`);
      assert(got.tall.length === 0, `${at}: cards taller than their contents: ${got.tall.join(', ')}`);
      assert(got.overlaps.length === 0 && got.scroll <= screen.width, `${at}: overlapping: ${got.overlaps.join(', ')}; ${got.scroll} px wide`);
      details.push(`${screen.width} px: mean NIS/dof ${nis}, colours ≥ ΔE ${got.leastDe.toFixed(0)} apart, cards ≤ ${got.slackMost.toFixed(0)} px over their contents`);
    }
    return details.join(' | ');
  });

  await check('without hover (a phone, 390×844): each plot\'s definition opens under it ("what is this?"), "Parameters ↓" goes to the parameters and "back to the run" to the controls; at 1366×768, with the panel beside the run, no jump is shown', async () => {
    const page = await openPage(browser, `${base}/`, { viewport: { width: 390, height: 844 } });
    await page.click('#play'); // paused: nothing moves while the page is scrolled
    await page.waitForFunction(() => document.getElementById('status').dataset.state === 'paused');
    const defs = await page.evaluate(() => [...document.querySelectorAll('#plots > .plot[title]')].map((b) => ({ id: b.id, hint: b.title, what: b.querySelector('.plot-what p')?.textContent ?? null })));
    assert(defs.length >= 6 && defs.every((d) => d.what === d.hint), `plots without their definition under them: ${defs.filter((d) => d.what !== d.hint).map((d) => d.id).join(', ')} (of ${defs.length})`);
    await page.locator('#plot-nis .plot-what summary').click();
    const opened = await page.evaluate(() => {
      const p = document.querySelector('#plot-nis .plot-what p');
      const r = p.getBoundingClientRect();
      const box = document.getElementById('plot-nis').getBoundingClientRect();
      return { height: r.height, inside: r.left >= box.left && r.right <= box.right + 0.5 && r.bottom <= box.bottom + 0.5, inView: r.top >= 0 && r.bottom <= innerHeight };
    });
    await page.locator('#plot-nis').screenshot({ path: path.join(SHOTS, 'plot-what-390.png') });
    assert(opened.height > 20 && opened.inside && opened.inView, `the NIS plot's definition, opened: ${JSON.stringify(opened)}`);
    const inView = (selector) => page.evaluate((sel) => { const r = document.querySelector(sel).getBoundingClientRect(); return { top: Math.round(r.top), shown: r.top >= 0 && r.top < innerHeight - 40 }; }, selector);
    await page.evaluate(() => scrollTo(0, 0));
    const far = await page.evaluate(() => Math.round(document.getElementById('parameters').getBoundingClientRect().top));
    await page.click('#jumps a[href="#parameters"]');
    await page.waitForTimeout(200);
    const atParams = await inView('#params');
    const back = await inView('#parameters .jump-back');
    await page.screenshot({ path: path.join(SHOTS, 'jump-parameters-390.png') });
    await page.click('#parameters .jump-back');
    await page.waitForTimeout(200);
    const atRun = await inView('.controls');
    await page.evaluate(() => scrollTo(0, 0));
    await page.click('#jumps a[href="#data-panel"]');
    await page.waitForTimeout(200);
    const atData = await inView('#source');
    await page.close();
    assert(far > 2 * 844, `the parameters are only ${far} px down: the jump is not tested`);
    assert(atParams.shown && back.shown, `after "Parameters ↓": the parameters at ${atParams.top} px, "back to the run" at ${back.top} px`);
    assert(atRun.shown, `after "back to the run": the controls at ${atRun.top} px`);
    assert(atData.shown, `after "Data ↓": the scene menu at ${atData.top} px`);
    const wide = await openPage(browser, `${base}/`, { viewport: { width: 1366, height: 768 } });
    const shownWide = await wide.evaluate(() => [...document.querySelectorAll('#jumps, #jumps a, .jump-back')].filter((e) => e.getClientRects().length > 0).map((e) => e.textContent.trim()));
    await wide.close();
    assert(shownWide.length === 0, `at 1366 px, beside the run: ${shownWide.join(', ')} shown`);
    return `${defs.length} plots with their definition under them (the NIS one opened: ${opened.height.toFixed(0)} px tall); the parameters ${far} px down, in view after the jump (at ${atParams.top} px), the controls after "back to the run" (at ${atRun.top} px), the scene menu after "Data ↓" (at ${atData.top} px); none at 1366 px`;
  });
});
