// The page: makes its parts and wires them together. Each part owns its own state and is given
// what it needs:
// - app/session.js: the source, its defaults, the parameters and the current run (LiveRun);
// - app/workers.js: the Workers that simulate, read uploads and run the filter (worker/worker.js);
// - app/playback.js: the animation loop, play/pause/step/speed, the fps display;
// - app/live-view.js: the camera, top, side and 3-D views, the plots and the summary;
// - app/timeline.js: the slider back to any frame of the run;
// - app/stages.js: "Inside a step", the next frame's step played stage by stage;
// - app/inspect.js: a feature's life (chosen by a click) and the state with its covariance;
// - app/status.js, app/tasks.js: the status line and the progress box;
// - app/uploads.js, app/downloads.js: the upload panel and the download buttons;
// - app/camera.js: the Camera source (image files, a dataset folder, a video, the webcam, the
//   rendered camera), tracked in a Worker;
// - app/tabs.js and app/experiment-panel.js: the Experiments tab (its own Workers, one per core);
// - model/bundles.js: the files that come with the page (EuRoC motions, the rendered room, the s3
//   tracks, the sample);
// - app/guide.js and model/presets.js: the first visit's overlay, the help, the presets;
// - app/exercises.js and model/exercises.js: the exercises, goals checked from the run's numbers.
// The state of the live run is set from a query string in one place, `applyQuery` (the URL at
// the start, a preset's link); every change writes it back into the URL (`updateUrl`). Its
// `compare` pair (compare.js) adds a second run over the same tracks with other filter
// parameters, played with the first; the bar above the views names both and stops it, and
// "Compare with…" in the panel (app/compare-control.js) starts one.
// Tracks, simulation and filter live in Workers, never on this thread; the numbers the page
// shows (rows, summary, files) are the wasm Runner's. While the Experiments tab is shown the live
// run is neither stepped nor drawn; it goes on where it was when its tab comes back.

import { init, wasm } from '../worker/wasm-loader.js';
import { fromQuery, initParams } from '../model/params.js';
import { presetMatch } from '../model/presets.js';
import { parseCompare, RUN_COLOURS } from '../model/compare.js';
import { ParamPanel } from '../views/panel.js';
import { ProgressBox, memoryText } from '../views/progress.js';
import { ExperimentPanel } from './experiment-panel.js';
import { $, hide, hideErrors, showRunError, showParamError, showNotice } from '../views/dom.js';
import { Tasks } from './tasks.js';
import { Workers } from './workers.js';
import { Session, exampleSource } from './session.js';
import { CompareControl } from './compare-control.js';
import { Playback } from './playback.js';
import { LiveView } from './live-view.js';
import { StatusLine } from './status.js';
import { Uploads, linkFiles, describeLinkFiles } from './uploads.js';
import { Downloads } from './downloads.js';
import { Tabs } from './tabs.js';
import { SCENES, TRACK_SETS, RENDERED, sceneSource } from '../model/bundles.js';
import { Guide, loadHelp } from './guide.js';
import { loadVersion } from './version.js';
import { Timeline } from './timeline.js';
import { Stages } from './stages.js';
import { Inspect } from './inspect.js';
import { CameraInput } from './camera.js';
import { Exercises } from './exercises.js';

main().catch((e) => showRunError(`the page failed to start: ${e.message}`));

async function main() {
  const helpLoaded = loadHelp(); // www/help.html into the Help dialog, while the wasm loads
  loadVersion(); // the Help's "monoslam <version>" line, from Cargo.toml
  await init(); // this thread's own wasm: the schema, the example scenes, checking small uploads
  initParams(wasm);
  await helpLoaded; // before the page is wired: guide.wire() lists the presets in the help
  startPage(location.search, navigator.hardwareConcurrency || 1);
}

/** Makes the page's parts, wires them, and starts the run the query `search` asks for. */
function startPage(search, cores) {
  const scenes = wasm.builtinScenes(); // the built-in scenes, [{name, description}] (exampleScene gives each)
  const builtin = scenes.map((s) => s.name);
  // They head the source menu, before the bundled paths and track sets.
  $('source').prepend(...scenes.map((s) => Object.assign(new Option(s.name, s.name), { title: s.description })));
  const tasks = new Tasks(new ProgressBox($('progress'), () => tasks.cancel()), filteringTask);
  const workers = new Workers(tasks);
  const view = new LiveView({ camera: $('camera-view'), top: $('top-view'), side: $('side-view'), view3d: $('view-3d'), view3dLegend: $('view-3d-legend'), plots: $('plots'), viewSummary: $('view-summary'), health: $('health') });
  const status = new StatusLine($('status'), $('play'));
  const panel = new ParamPanel($('params'), { onChange: (group, key, value) => session.setParam(group, key, value), onError: showParamError });
  const session = new Session({
    workers, tasks, panel, sourceMenu: $('source'),
    onRestart: () => {
      playback.resetClock();
      inspect.reset();
      if (session.source.kind !== 'camera') camera.leave();
      // A run that played to its end stopped there; a change or Reset plays the new one (paused
      // by the user, it stays paused, and the status says "press Play").
      if (playback.endedPlaying) playback.play();
      hideErrors();
      updateUrl();
      updateStatus();
      uploads.updateSuggest();
      showCompare();
      compareControl.update(session.params, session.compare, session.comparable);
    },
    onStarted: (live) => {
      view.resetRun();
      view.applyPlanes(session.source, session.params);
      view.resetPlots(live);
      render();
      if (live.pushed) camera.begin(live); // the Camera source: its frames, from the first
    },
    onFailed: (live, message) => {
      showRunError(message);
      showParamError(message); // most often a parameter out of range: say it at the panel too
      view.clear();
      updateStatus();
    },
    onCancel: resetWorker,
  });
  const playback = new Playback({
    run: () => session.live,
    shown: () => tabs.current === 'live',
    draw: (now) => {
      // Steps drawn while playing: the latest frame. Paused (by the timeline too), the steps
      // asked for before the pause are drawn without leaving the frame the timeline shows.
      if (playback.playing) timeline.follow();
      render({ plots: view.plotsDue(now, session.live) });
    },
    onStatus: updateStatus,
    onFailure: (live, message) => {
      live.fail(message);
      showRunError(message);
      updateStatus();
    },
    fps: $('fps'),
    budget: $('budget'),
  });
  const downloads = new Downloads({ session, tasks, view, onCancel: resetWorker });
  const compareControl = new CompareControl({ onCompare: (overrides) => session.setCompare(overrides) });
  const timeline = new Timeline({
    view,
    run: () => session.live,
    pause: () => {
      playback.pause();
      updateStatus();
    },
    render: () => render(),
  });
  const stages = new Stages({ view, run: () => session.live, playback, render: () => render(), onStatus: () => updateStatus() });
  const inspect = new Inspect({ view, run: () => session.live, params: () => session.params, render: () => render(), playing: () => playback.playing });
  const uploads = new Uploads({ wasm, session, workers, playback, tasks, onCancel: resetWorker });
  const camera = new CameraInput({ session, playback, view, onError: showRunError });
  const tabs = new Tabs(onTab);
  const experiments = new ExperimentPanel({ wasm, cores, onChange: updateUrl });
  const guide = new Guide({
    onPreset: (preset) => {
      if (tabs.current !== 'live') tabs.set('live');
      applyQuery(preset.query);
      playback.play();
    },
  });
  const exercises = new Exercises({
    onApply: (query) => {
      if (tabs.current !== 'live') tabs.set('live');
      applyQuery(query);
      playback.play();
    },
  });
  let sourceSeq = 0; // the latest chooseSource; an earlier one still fetching gives way

  /** Whether `key` names a source the page has without an upload (the source menu's). */
  function knownSource(key) {
    return builtin.includes(key) || Boolean(SCENES[key] || TRACK_SETS[key] || RENDERED[key]);
  }

  /**
   * Makes the source `key` current (knownSource) with `options` (Session.setSource's): an example
   * at once, a bundled scene or track set once fetched from the page's server (a track set is
   * read into the upload panel's slots, with progress and Cancel). A source chosen meanwhile
   * wins; a failure is shown and leaves the run as it was.
   */
  async function chooseSource(key, options = {}) {
    const seq = ++sourceSeq;
    if (builtin.includes(key)) {
      session.setSource(exampleSource(wasm, key), options);
      return;
    }
    const changes = session.sourceChanges;
    $('source').value = key;
    try {
      if (RENDERED[key]) {
        // The rendered camera: its source is the Camera source's (app/camera.js).
        await camera.useRendered(key, options, () => seq === sourceSeq && session.sourceChanges === changes);
        return;
      }
      const source = SCENES[key] ? await sceneSource(key) : await uploads.loadTrackSet(key);
      if (seq !== sourceSeq || session.sourceChanges !== changes) return;
      session.setSource(source, options);
    } catch (e) {
      if (seq !== sourceSeq || session.sourceChanges !== changes) return;
      showRunError(`${key}: ${e.message}`);
      if (session.source) session.sourceMenu.value = session.sourceKey;
      else chooseSource('room');
    }
  }

  /**
   * The one way the live run's state is set from a query string (params.js `fromQuery`): the URL
   * at the start, a preset's link. The source and its parameters, the view planes, the notes
   * (a link made from uploaded files: which to upload again); at the start (`initial`) also the
   * Experiments panel and the tab.
   */
  function applyQuery(search, { initial = false } = {}) {
    const q = fromQuery(search);
    const up = q.extra.view ?? 'auto';
    if (view.setViewUp(up)) $('view-up').value = up;
    const notes = [...q.errors];
    const compare = parseCompare(q.extra.compare);
    notes.push(...compare.errors);
    if (q.source === 'camera') {
      notes.unshift(`This link was made from the Camera source (${q.extra.files ?? 'frames'}); choose the images, the folder, the video or the webcam again (Your camera, in the side panel). Meanwhile: the room.`);
      chooseSource('room', { compare: null });
    } else if (q.source === 'scene-file' || q.source === 'upload') {
      uploads.expect(q);
      const files = linkFiles(q);
      const them = Object.values(files).filter(Boolean).length === 1 ? 'it' : 'them';
      notes.unshift(`This link was made from ${describeLinkFiles(files)}; upload ${them} again (Upload, in the side panel) and the link's parameters will be applied. Meanwhile: the room.`);
      chooseSource('room', { compare: null });
    } else {
      const key = knownSource(q.source) ? q.source : 'room';
      if (q.source && q.source !== key) notes.push(`no scene called "${q.source}"; showing the room`);
      chooseSource(key, { overrides: q.overrides, initFromTruth: q.initFromTruth, compare: compare.overrides });
    }
    if (initial) {
      notes.push(...experiments.applyQuery(q.extra.exp, q.experiment));
      if (q.extra.tab === 'experiments') tabs.set('experiments');
      else if (q.extra.tab !== undefined && q.extra.tab !== 'live') notes.push(`no tab called "${q.extra.tab}"`);
    }
    if (notes.length) showNotice(notes.join(' · '));
    else hide($('notice'));
  }

  /** The bar above the views while two runs are compared: their names in their colours (the
   * plots' and the views'), and Stop comparing. Hidden otherwise. */
  function showCompare() {
    const bar = $('compare-bar');
    const labels = session.comparable ? session.compareLabels : null;
    bar.hidden = !labels;
    bar.dataset.labels = labels ? labels.join('|') : '';
    if (!labels) return;
    const names = labels.map((label, i) => {
      const b = document.createElement('strong');
      const swatch = document.createElement('span');
      swatch.className = 'swatch line';
      swatch.style.background = RUN_COLOURS[i];
      b.append(swatch, document.createTextNode(label));
      return b;
    });
    $('compare-what').replaceChildren('Side by side on the same tracks: ', names[0], ' and ', names[1], ', played together; the plots and the views draw both.');
  }

  /** The progress box when no task runs: the filtering of uploaded tracks. */
  function filteringTask() {
    const live = session.live;
    if (!live?.ready || session.source.kind !== 'upload' || live.done) return null;
    const memory = live.client.memory;
    return {
      phase: 'filtering', done: live.index, total: live.total, memory, cancellable: false,
      label: `filtering ${live.input.tracksName}: frame ${live.index} of ${live.total}${playback.playing ? '' : ' (paused)'} · worker memory ${memoryText(memory)}`,
    };
  }

  function updateStatus() {
    status.update(session.live, session.runId, playback.playing);
    downloads.update(session.live);
    timeline.update(session.live, playback.playing);
    stages.update();
    inspect.refresh();
    tasks.refresh();
    exercises.update(exerciseState());
  }

  /** What the exercises judge: the live run's numbers as the Runner gave them (and the second
   * run's, when compared), its parameters and whether it has played to its end; null: no run. */
  function exerciseState() {
    const live = session.live;
    if (!live?.ready) return null;
    const compare = live.compare && session.compare ? { summary: live.compare.summary, health: live.compare.health, overrides: session.compare } : null;
    return { runId: live.id, source: session.sourceKey, params: session.params, summary: live.summary, health: live.health, done: live.done, frames: live.index, total: live.total, compare };
  }

  /** Draws the live run (when it is shown), then the status. */
  function render({ plots = true } = {}) {
    const live = session.live;
    if (live?.ready && tabs.current === 'live') {
      const t0 = performance.now();
      view.draw(live, { plots });
      playback.drawn(performance.now() - t0);
    }
    updateStatus(); // last: the canvases read their size before any text changes the layout
  }

  /** The query string: the source, the parameters that differ from its defaults, the view; on
   * the Experiments tab, the tab and the panel's settings. */
  function updateUrl() {
    const source = session.source;
    if (!source) return; // not started yet
    const extra = { view: view.viewUp === 'auto' ? undefined : view.viewUp };
    if (tabs.current === 'experiments') Object.assign(extra, { tab: 'experiments' }, experiments.query());
    if (source.kind === 'upload' && !source.bundled) extra.files = [source.tracks.name, source.config.name, source.truth?.name].filter(Boolean).join(',');
    if (source.kind === 'scene-file') extra.files = source.upload ?? source.name; // a camera path: its TUM file
    if (source.kind === 'camera') extra.files = source.name;
    history.replaceState(null, '', `${location.pathname}?${session.query(extra)}`);
    guide.showPreset(presetMatch(location.search));
  }

  /**
   * Cancel of a Worker that holds a run (a long simulation, a report): it is terminated, and the
   * page goes back to the room in a fresh Worker. Uploaded tracks it held must be uploaded again.
   */
  function resetWorker(client, why) {
    const kind = workers.stop(client, why);
    tasks.clear();
    if (kind === 'tracks') uploads.forgetTracks(why);
    session.setSource(exampleSource(wasm, 'room'));
    showNotice(`${why}; back to the room.`);
  }

  function onTab(tab) {
    if (tab === 'experiments') {
      experiments.show();
    } else {
      experiments.hide();
      playback.resetClock();
      const live = session.live;
      if (live?.ready) {
        // The plots were sized (or not) while hidden: made again at their width, from the series.
        view.resetPlots(live);
        render();
      }
    }
    updateUrl();
  }

  function wireControls() {
    $('play').addEventListener('click', () => {
      if (playback.playing) {
        playback.pause();
      } else {
        if (session.live?.done && !session.live.error) session.restart(); // at the end: play again from frame 0
        playback.play();
        timeline.follow({ redraw: true });
      }
      updateStatus();
    });
    $('step').addEventListener('click', () => {
      timeline.follow({ redraw: true }); // a step goes on from the latest frame
      if (session.live?.pushed) {
        camera.stepOnce();
        updateStatus();
      } else playback.stepOnce();
    });
    $('reset').addEventListener('click', () => session.restart());
    $('speed').addEventListener('change', () => {
      const v = $('speed').value;
      playback.setSpeed(v === 'max' ? Infinity : Number(v));
    });
    $('view-up').addEventListener('change', () => {
      view.setViewUp($('view-up').value);
      view.applyPlanes(session.source, session.params);
      updateUrl();
      render();
    });
    $('source').addEventListener('change', () => {
      const v = $('source').value;
      if (knownSource(v)) chooseSource(v);
      else if (v === 'camera') camera.resume();
      else if (v === 'scene-file' && uploads.scene) session.setSource(uploads.scene);
      else if (v === 'upload' && uploads.ready) session.setSource(uploads.source());
      playback.play();
    });
    $('use-sample').addEventListener('click', () => {
      chooseSource('sample');
      playback.play();
    });
    $('defaults').addEventListener('click', () => session.resetParams());
    $('compare-stop').addEventListener('click', () => session.setCompare(null));
    $('params').addEventListener('submit', (ev) => ev.preventDefault());
    // The views and the plots follow their boxes' sizes, whatever changed them (the window, the
    // layout, a scroll bar): redrawn, the plots refitted; a box of no size is not drawn on.
    let relayout = 0;
    const observer = new ResizeObserver(() => {
      relayout ||= requestAnimationFrame(() => {
        relayout = 0;
        if (tabs.current !== 'live' || !session.live?.ready) return;
        view.plots.fit();
        render();
      });
    });
    for (const id of ['camera-view', 'top-view', 'side-view', 'plots']) observer.observe($(id));
    window.addEventListener('resize', () => {
      if (tabs.current !== 'live') {
        experiments.resize();
        return;
      }
      const live = session.live;
      if (live?.ready) {
        view.resetPlots(live);
        render();
      }
    });
  }

  wireControls();
  tabs.wire();
  uploads.wire();
  camera.wire();
  downloads.wire();
  timeline.wire();
  // The health box's frame links: the timeline goes to the frame.
  $('health').addEventListener('goto-frame', (ev) => timeline.go(ev.detail));
  stages.wire();
  inspect.wire();
  compareControl.wire();
  guide.wire();
  exercises.wire();
  uploads.guide();
  applyQuery(search, { initial: true });
  // A first visit's overlay: the run waits at frame 0 behind it, and plays once it is closed.
  if (guide.firstVisit(search, () => {
    playback.play();
    updateStatus();
  })) playback.pause();
  playback.start();
}
