// The page: wires the Workers (worker.js, through worker-client.js), the views, the plots and the
// panel together, and runs the animation loop — one filter step per animation frame at speed 1.
//
// Tracks, simulation and filter live in Workers, never on this thread:
// - `app.workers.scenes` simulates the scenes (examples, an uploaded scene) and runs them;
// - `app.workers.tracks` holds an uploaded track file (a TrackSet in its wasm memory) and runs it;
// - `app.workers.loading` reads a new upload; only when that succeeds does it replace the worker
//   of its kind, so that Cancel (terminating it) leaves the previous run as it was.
// This thread keeps what it draws: the series (thinned for long runs) and the last estimate.
//
// Two tabs: the live run (the views, the plots, the sidebar's parameters) and the Experiments
// panel (experiment-panel.js, its own Workers, one per core). While the Experiments tab is shown
// the live run is neither stepped nor drawn; it goes on where it was when its tab comes back.

import init, * as wasm from '../pkg/monoslam.js';
import { runInput, isScene } from './inputs.js';
import { defaultsFor, applyOverrides, applyFilterFields, toQuery, fromQuery, clone } from './params.js';
import { ParamPanel } from './panel.js';
import { drawCameraView } from './camera-view.js';
import { MapView, VIEW_PRESETS } from './map-view.js';
import { Plots } from './plots.js';
import { save, composeViews, readText, parseJson, checkSize } from './files.js';
import { WorkerClient, Cancelled } from './worker-client.js';
import { LiveRun, lastIndexAtMost } from './live-run.js';
import { ProgressBox, megabytes, memoryText } from './progress.js';
import { ExperimentPanel } from './experiment-panel.js';

const $ = (id) => document.getElementById(id);

/** The longest the Worker may spend stepping for one animation frame at speeds above 1 (ms):
 * beyond it the rest is dropped, never carried over, so that the page does not fall behind. */
const STEP_BUDGET_MS = 24;
/** At speed "max", the Worker steps for this long per request, and the next request goes as soon
 * as the reply is in. */
const MAX_SPEED_BUDGET_MS = 40;
/** The plots are redrawn at most this often while playing (ms); the views every frame. */
const PLOT_INTERVAL_MS = 100;
/** A run that takes longer than this to start (ms; a big simulation, a busy Worker) shows in
 * the progress box, with Cancel. */
const SLOW_MS = 300;

const app = {
  source: null, // the data source (see inputs.js)
  defaults: null, // the source's defaults
  params: null, // the current parameters
  live: null, // the current LiveRun
  runId: 0,
  workers: { scenes: null, tracks: null, loading: null },
  task: null, // what the progress box shows besides filtering: {phase, label, done, total, cancel, memory}
  playing: true,
  speed: 1,
  carry: 0, // fractional steps owed at speeds below 1
  dirty: false, // a step reply came in: draw at the next animation frame
  viewUp: 'auto',
  pending: null, // parameters of a link made from uploaded files, applied to the next upload
  uploads: { tracks: null, config: null, truth: null, scene: null },
  stepLog: [], // {t, n}: when step replies came in and how many frames they had, for the fps display
  plottedAt: 0, // when the plots were last redrawn
  tab: 'live', // or 'experiments'
};

const panel = new ParamPanel($('params'), { onChange: onParamChange, onError: showParamError });
const plots = new Plots($('plots'));
const topView = new MapView($('top-view'), 'Top view', true);
const sideView = new MapView($('side-view'), 'Side view', false);
const progress = new ProgressBox($('progress'), () => app.task?.cancel?.());
let experiments = null; // the ExperimentPanel, once the wasm is ready

main().catch((e) => showRunError(`the page failed to start: ${e.message}`));

async function main() {
  await init(); // this thread's own wasm: the example scenes, checking small uploads, bands
  app.workers.scenes = new WorkerClient();
  experiments = new ExperimentPanel({ wasm, cores: navigator.hardwareConcurrency || 1, onChange: updateUrl });
  wireControls();
  wireTabs();
  wireUploads();
  wireDownloads();
  const q = fromQuery(location.search);
  if (q.extra.view && (q.extra.view === 'auto' || VIEW_PRESETS[q.extra.view])) {
    app.viewUp = q.extra.view;
    $('view-up').value = q.extra.view;
  }
  const notes = [...q.errors];
  if (q.source === 'scene-file' || q.source === 'upload') {
    app.pending = q;
    notes.unshift(`This link was made from uploaded files${q.extra.files ? ` (${q.extra.files})` : ''}; upload them again and the link's parameters will be applied to them. Meanwhile: the room.`);
    setSource(exampleSource('room'));
  } else {
    const name = q.source === 'corridor' ? 'corridor' : 'room';
    if (q.source && q.source !== name) notes.push(`no scene called "${q.source}"; showing the room`);
    setSource(exampleSource(name), { overrides: q.overrides, initFromTruth: q.initFromTruth });
  }
  notes.push(...experiments.applyQuery(q.extra.exp, q.experiment));
  if (q.extra.tab === 'experiments') setTab('experiments');
  else if (q.extra.tab !== undefined && q.extra.tab !== 'live') notes.push(`no tab called "${q.extra.tab}"`);
  if (notes.length) showNotice(notes.join(' · '));
  requestAnimationFrame(tick);
}

// ---- tabs -----------------------------------------------------------------------------------

/** Shows the live run or the Experiments panel. */
function setTab(tab) {
  if (tab === app.tab) return;
  app.tab = tab;
  $('page').dataset.tab = tab;
  for (const t of ['live', 'experiments']) {
    const button = $(`tab-${t}`);
    button.setAttribute('aria-selected', String(t === tab));
    button.tabIndex = t === tab ? 0 : -1;
    $(t).hidden = t !== tab;
  }
  if (tab === 'experiments') {
    experiments.show();
  } else {
    experiments.hide();
    app.stepLog = [];
    const live = app.live;
    if (live?.ready) {
      // The plots were sized (or not) while hidden: made again at their width, from the series.
      plots.reset(live.firstFrame, live.lastFrame, live.hasTruth);
      render();
    }
  }
  updateUrl();
}

function wireTabs() {
  const tabs = ['live', 'experiments'];
  for (const t of tabs) {
    const button = $(`tab-${t}`);
    button.addEventListener('click', () => setTab(t));
    button.addEventListener('keydown', (ev) => {
      if (ev.key !== 'ArrowRight' && ev.key !== 'ArrowLeft') return;
      const next = tabs[(tabs.indexOf(t) + (ev.key === 'ArrowRight' ? 1 : tabs.length - 1)) % tabs.length];
      setTab(next);
      $(`tab-${next}`).focus();
    });
  }
}

// ---- sources and runs --------------------------------------------------------------------

function exampleSource(name) {
  const text = wasm.exampleScene(name);
  return { kind: 'example', key: name, name: `${name}.json`, text, file: JSON.parse(text) };
}

function hasTruth(source) {
  return isScene(source) || Boolean(source.truth);
}

/** The Worker that runs `source`: the tracks Worker for uploaded tracks, else the scenes one
 * (made afresh if it is gone). */
function clientFor(source) {
  if (source.kind === 'upload') return app.workers.tracks;
  if (!app.workers.scenes || app.workers.scenes.dead) app.workers.scenes = new WorkerClient();
  return app.workers.scenes;
}

/**
 * Makes `source` current: its defaults, with `overrides` ([{group, key, value}]) and
 * `initFromTruth` applied, or the current parameters kept (`keepParams`); then re-runs.
 */
function setSource(source, { overrides = [], initFromTruth, keepParams = false } = {}) {
  const defaults = defaultsFor(source.file, { isScene: isScene(source), hasTruth: hasTruth(source) });
  let params = keepParams && app.params ? keepCommon(app.params, defaults) : defaults;
  params = applyOverrides(params, overrides);
  if (initFromTruth !== undefined) params.initFromTruth = initFromTruth;
  if (!hasTruth(source)) params.initFromTruth = false;
  app.source = source;
  app.defaults = defaults;
  app.params = params;
  $('source').value = source.kind === 'example' ? source.key : source.kind;
  panel.render(params, defaults, { hasTruth: hasTruth(source) });
  restart();
}

/** The current parameters for a source with `defaults`: the groups that both have. */
function keepCommon(params, defaults) {
  const p = clone(params);
  for (const group of Object.keys(defaults)) if ((p[group] === null) !== (defaults[group] === null)) p[group] = clone(defaults[group]);
  return p;
}

/** Re-runs from frame 0 with the current source and parameters. */
function restart() {
  app.runId += 1;
  app.carry = 0;
  app.stepLog = [];
  hide($('run-error'));
  hide($('param-error'));
  updateUrl();
  const live = new LiveRun(app.runId, clientFor(app.source), runInput(app.source, app.params));
  app.live = live;
  updateStatus();
  startRun(live);
}

/** Simulates (scenes) and starts `live` in its Worker; draws its first, empty frame. */
async function startRun(live) {
  const client = live.client;
  let task = null; // shown if the start is slow
  const slow = setTimeout(() => {
    if (live !== app.live || live.ready) return;
    const what = live.input.sceneJson ? `the simulation of ${app.source.name}` : `the start of the filter on ${live.input.tracksName}`;
    task = { phase: 'starting', label: `${what}…`, cancellable: true, cancel: () => resetWorker(client, `${what} was cancelled`) };
    setTask(task);
  }, SLOW_MS);
  try {
    if (!client || client.dead) throw new Error(`the tracks are gone${client?.dead ? ` (${client.dead.message})` : ''}; upload them again`);
    const { sceneJson, camera, ...input } = live.input;
    if (sceneJson) await client.request('simulate', { sceneJson, name: app.source.name });
    if (live !== app.live) return;
    const started = await client.request('start', { runId: live.id, input });
    if (live !== app.live) return;
    live.begin(started);
    applyViewPlanes();
    plots.reset(live.firstFrame, live.lastFrame, live.hasTruth);
    render();
  } catch (e) {
    if (live !== app.live || e instanceof Cancelled) return;
    live.fail(e.message);
    showRunError(e.message);
    showParamError(e.message); // most often a parameter out of range: say it at the panel too
    for (const id of ['camera-view', 'top-view', 'side-view']) clearCanvas($(id));
    plots.reset(0, 1, false);
    updateStatus();
  } finally {
    clearTimeout(slow);
    if (task && app.task === task) setTask(null);
  }
}

/**
 * Cancel of a Worker that holds a run (a long simulation, a report): it is terminated, and the
 * page goes back to the room in a fresh Worker. Uploaded tracks it held must be uploaded again.
 */
function resetWorker(client, why) {
  client.terminate(why);
  setTask(null);
  if (client === app.workers.tracks) {
    app.workers.tracks = null;
    app.uploads.tracks = null;
    disableOption('upload', 'uploaded tracks');
    const msg = $('upload-tracks-msg');
    msg.textContent = `${why}: upload the track file again to run it`;
    msg.className = 'msg error';
  }
  if (client === app.workers.scenes) app.workers.scenes = new WorkerClient();
  setSource(exampleSource('room'));
  showNotice(`${why}; back to the room.`);
}

function onParamChange(group, key, value) {
  if (group === 'initFromTruth') app.params.initFromTruth = value;
  else app.params[group][key] = value;
  panel.mark(app.params, app.defaults);
  restart();
}

function showParamError(message) {
  const el = $('param-error');
  el.textContent = message;
  el.hidden = false;
}

/** The query string: the source, the parameters that differ from its defaults, the view; on
 * the Experiments tab, the tab and the panel's settings. */
function updateUrl() {
  if (!app.source) return; // not started yet
  const extra = { view: app.viewUp === 'auto' ? undefined : app.viewUp };
  if (app.tab === 'experiments') Object.assign(extra, { tab: 'experiments' }, experiments.query());
  if (app.source.kind === 'upload') extra.files = [app.source.tracks.name, app.source.config.name, app.source.truth?.name].filter(Boolean).join(',');
  if (app.source.kind === 'scene-file') extra.files = app.source.name;
  const query = toQuery(app.source.kind === 'example' ? app.source.key : app.source.kind, app.params, app.defaults, extra);
  history.replaceState(null, '', `${location.pathname}?${query}`);
}

// ---- the loop -------------------------------------------------------------------------------

/** Each animation frame: draw what the last step reply brought, then ask for the next steps. */
function tick(now) {
  requestAnimationFrame(tick);
  if (app.tab !== 'live') return; // the live run waits while the Experiments tab is shown
  const live = app.live;
  if (app.dirty && live?.ready) {
    app.dirty = false;
    render({ plots: live.done || now - app.plottedAt >= PLOT_INTERVAL_MS });
  }
  if (app.playing && live?.ready && !live.done && !live.inFlight) {
    const count = stepsOwed();
    if (count > 0) requestSteps(live, count);
  }
  updateFps(now);
}

/** Steps owed this animation frame: `speed` of them, with at most one frame's work carried
 * (speeds < 1); at "max" as many as the Worker's budget allows. */
function stepsOwed() {
  if (app.speed === Infinity) return Number.MAX_SAFE_INTEGER;
  app.carry = Math.min(app.carry + app.speed, Math.max(app.speed, 1));
  const n = Math.floor(app.carry);
  app.carry -= n;
  return n;
}

/** Asks the Worker for `count` steps of `live`; the reply goes into the series at once (so that
 * the status is the Worker's), and is drawn at the next animation frame. */
function requestSteps(live, count) {
  live.inFlight = true;
  const budgetMs = app.speed === Infinity ? MAX_SPEED_BUDGET_MS : STEP_BUDGET_MS;
  live.client.request('step', { runId: live.id, count, budgetMs }).then((reply) => {
    live.inFlight = false;
    if (live !== app.live || reply.stale) return;
    live.apply(reply);
    app.stepLog.push({ t: performance.now(), n: reply.rows.length });
    app.dirty = true;
    if (live.done) app.playing = false;
    if (!app.playing || live.done) updateStatus(); // "paused" once nothing is in flight
    else if (app.speed === Infinity && app.tab === 'live') requestSteps(live, Number.MAX_SAFE_INTEGER);
  }, (e) => {
    live.inFlight = false;
    if (live !== app.live || e instanceof Cancelled) return;
    live.fail(e.message);
    showRunError(e.message);
    updateStatus();
  });
}

function stepOnce() {
  app.playing = false;
  const live = app.live;
  if (live?.ready && !live.done && !live.inFlight) requestSteps(live, 1);
  updateStatus();
}

/** Frames processed per second over the last second of step replies. */
function updateFps(now) {
  const log = app.stepLog;
  while (log.length && log[0].t < now - 1000) log.shift();
  const el = $('fps');
  if (!app.playing || log.length < 2) {
    // Keep the last measurement (data-fps) and say that it is not running now.
    const last = el.dataset.fps ? ` (last ${Number(el.dataset.fps).toFixed(1)})` : '';
    const state = app.live?.error || app.live?.failure ? 'stopped' : app.live?.done ? 'done' : 'paused';
    setText(el, `${state}${last}`);
    return;
  }
  let frames = 0;
  for (let i = 1; i < log.length; i++) frames += log[i].n;
  const fps = frames / ((log[log.length - 1].t - log[0].t) / 1000);
  setText(el, `${fps.toFixed(1)} frames/s`);
  el.dataset.fps = fps.toFixed(2);
}

// ---- drawing --------------------------------------------------------------------------------

function applyViewPlanes() {
  const preset = VIEW_PRESETS[resolvedViewUp()];
  topView.setPlane(preset.top);
  sideView.setPlane(preset.side);
  $('view-summary').textContent = `showing ${preset.label}`;
}

/** "auto": when the filter starts from the truth its world is the truth's, and the file's
 * `trajectory.up` (a scene's) says which way is up; otherwise the filter's world is its first
 * camera's frame (x right, y down, z forward), where −y is up. */
function resolvedViewUp() {
  if (app.viewUp !== 'auto') return app.viewUp;
  const up = app.source.file.trajectory?.up ?? (isScene(app.source) ? [0, 0, 1] : null);
  if (app.params.initFromTruth && up) {
    const axis = up.map(Math.abs).indexOf(Math.max(...up.map(Math.abs)));
    if (axis === 2 && up[2] > 0) return 'z';
  }
  return '-y';
}

function render({ plots: withPlots = true } = {}) {
  const live = app.live;
  if (!live?.ready || app.tab !== 'live') {
    updateStatus();
    return;
  }
  const e = live.latest;
  drawCameraView($('camera-view'), live.input.camera, e, cameraCaption(live, e));
  const truthPose = e ? live.truthPoseAt(e.frame) : null;
  const data = {
    truthPath: live.truthPath.length ? live.truthPath : null,
    truthIndex: e ? lastIndexAtMost(live.truthPathFrames, e.frame) : -1,
    estimatePath: live.series.path,
    truthPoints: live.truthPoints,
    map: e?.map ?? [],
    retired: live.deleted,
    camera: live.input.camera,
    estimatePose: e ? { position: e.position, rotation: e.rotation } : null,
    truthPose: truthPose ? { position: truthPose.position, rotation: truthPose.rotation } : null,
  };
  topView.draw(data);
  sideView.draw(data);
  if (withPlots) {
    plots.update(live.series);
    plots.setSummary(summaryRows(live.series.summary(), live.hasTruth));
    app.plottedAt = performance.now();
  }
  updateStatus(); // last: the canvases read their size before any text changes the layout
}

function summaryRows(m, withTruth) {
  const f = (v, digits) => (v === null ? '—' : v.toFixed(digits));
  const pct = (v) => (v === null ? '—' : `${Math.round(100 * v)} %`);
  const rows = [
    ['frames', `${m.frames} of ${m.total}`],
    ['reprojection RMS', `${f(m.reprojectionRms, 3)} px`],
    ['mean NIS / dof (1 if consistent)', f(m.meanNisPerDof, 3)],
    ['NIS / dof inside its 95 % band', pct(m.nisInBand)],
  ];
  if (withTruth) {
    rows.push(['position error RMS (raw)', `${f(m.ateRaw, 4)} m`]);
    rows.push(['mean NEES (3 if consistent)', f(m.meanNees, 2)]);
    rows.push(['NEES inside its 95 % band', pct(m.neesInBand)]);
  }
  rows.push(['rejected observations', String(m.rejected)]);
  rows.push(['… by the gate / RANSAC / unpredictable', `${m.rejectedByGate} / ${m.rejectedByRansac} / ${m.unpredictable}`]);
  rows.push(['features in the state / deleted', `${m.featuresInState} / ${m.deleted}`]);
  return rows;
}

function cameraCaption(live, e) {
  if (!e) return ["Robot's-eye view", `${live.input.tracksName} · frame —`];
  const nis = e.nis !== null ? (e.nis / e.nis_dof).toFixed(2) : '—';
  const rms = e.reprojection_rms !== null ? e.reprojection_rms.toFixed(2) : '—';
  const rejected = e.rejected_by_ransac > 0 ? `${e.rejected} (gate ${e.rejected_by_gate}, RANSAC ${e.rejected_by_ransac})` : String(e.rejected);
  return ["Robot's-eye view", `frame ${e.frame} · measured ${e.measured}, rejected ${rejected}, new ${e.initialised} · NIS/dof ${nis} · RMS ${rms} px`];
}

function updateStatus() {
  const el = $('status');
  const live = app.live;
  if (!live || live.failure) {
    setText(el, 'no run');
    el.dataset.state = 'error';
    el.dataset.frames = '0';
    el.dataset.run = String(app.runId);
    updateProgress();
    return;
  }
  let state;
  if (!live.ready) state = 'starting';
  else if (live.error) state = 'error';
  else if (live.done) state = 'done';
  else if (app.playing) state = 'playing';
  else state = live.inFlight ? 'pausing' : 'paused';
  const frame = live.latest ? live.latest.frame : '—';
  const total = live.ready ? live.total : '…';
  setText(el, `${state} · frame ${frame} · ${live.index} of ${total} frames · ${live.latest?.features_in_state ?? 0} features in the state`);
  if (el.title !== el.textContent) el.title = el.textContent; // the whole text, if the row cuts it
  el.dataset.state = state;
  el.dataset.frames = String(live.index);
  el.dataset.total = String(live.total);
  el.dataset.run = String(app.runId);
  el.dataset.ransac = String(live.latest?.rejected_by_ransac ?? 0); // of the frame shown
  setText($('play'), app.playing ? 'Pause' : 'Play');
  if (live.error) {
    const n = live.index;
    showRunError(`The filter stopped: ${live.error}. The ${n} frame${n === 1 ? '' : 's'} before it ${n === 1 ? 'is' : 'are'} shown and can be downloaded (estimate, map, report).`);
  }
  $('dl-truth').disabled = live.ready && !live.hasTruth;
  updateProgress();
}

// ---- the progress box -----------------------------------------------------------------------

/** Sets (or clears, with null) the task the progress box shows. */
function setTask(task) {
  app.task = task;
  updateProgress();
}

/** The progress box: the current task if any, else the filtering of uploaded tracks. */
function updateProgress() {
  const t = app.task;
  if (t) {
    progress.show(t);
    return;
  }
  const live = app.live;
  if (live?.ready && app.source.kind === 'upload' && !live.done) {
    const memory = live.client.memory;
    progress.show({
      phase: 'filtering', done: live.index, total: live.total, memory, cancellable: false,
      label: `filtering ${live.input.tracksName}: frame ${live.index} of ${live.total}${app.playing ? '' : ' (paused)'} · worker memory ${memoryText(memory)}`,
    });
    return;
  }
  progress.show(null);
}

// ---- controls -------------------------------------------------------------------------------

function wireControls() {
  $('play').addEventListener('click', () => {
    if (app.playing) {
      app.playing = false;
    } else {
      if (app.live?.done && !app.live.error) restart(); // at the end: play again from frame 0
      app.playing = true;
    }
    updateStatus();
  });
  $('step').addEventListener('click', stepOnce);
  $('reset').addEventListener('click', restart);
  $('speed').addEventListener('change', () => {
    const v = $('speed').value;
    app.speed = v === 'max' ? Infinity : Number(v);
    app.carry = 0;
  });
  $('view-up').addEventListener('change', () => {
    app.viewUp = $('view-up').value;
    applyViewPlanes();
    updateUrl();
    render();
  });
  $('source').addEventListener('change', () => {
    const v = $('source').value;
    if (v === 'room' || v === 'corridor') setSource(exampleSource(v));
    else if (v === 'scene-file' && app.uploads.scene) setSource(app.uploads.scene);
    else if (v === 'upload' && uploadReady()) setSource(uploadSource());
    app.playing = true;
  });
  $('defaults').addEventListener('click', () => {
    app.params = clone(app.defaults);
    if (!hasTruth(app.source)) app.params.initFromTruth = false;
    panel.render(app.params, app.defaults, { hasTruth: hasTruth(app.source) });
    restart();
  });
  $('params').addEventListener('submit', (ev) => ev.preventDefault());
  window.addEventListener('resize', () => {
    if (app.tab !== 'live') {
      experiments.resize();
      return;
    }
    const live = app.live;
    if (live?.ready) {
      plots.reset(live.firstFrame, live.lastFrame, live.hasTruth);
      render();
    }
  });
}

// ---- uploads --------------------------------------------------------------------------------

function uploadReady() {
  return app.uploads.tracks && app.uploads.config;
}

function uploadSource() {
  const { tracks, config, truth } = app.uploads;
  return { kind: 'upload', key: 'upload', name: tracks.name, tracks, config, truth, file: config.file };
}

/** On a file chosen in `input`, `handle(file)` resolves to the message to show or throws; the
 * message (or the error) goes next to the input, as text. Only the file chosen last writes
 * there: one it replaced (still reading when the next came) stays quiet. */
function onFile(input, handle) {
  let latest = 0;
  input.addEventListener('change', async () => {
    const msg = $(`${input.id}-msg`);
    const file = input.files[0];
    if (!file) return;
    const seq = ++latest;
    input.value = ''; // so that choosing the same file again (after a Cancel, an edit) is a change
    msg.className = 'msg';
    msg.textContent = `reading ${file.name}…`;
    let text;
    let ok = true;
    try {
      text = await handle(file);
    } catch (e) {
      text = e.message;
      ok = false;
    }
    if (seq !== latest) return;
    msg.textContent = text;
    msg.className = ok ? 'msg ok' : 'msg error';
  });
}

/**
 * Loads an upload into a fresh Worker with `request` (parse or simulate), showing its progress;
 * resolves to {client, reply}. Cancel terminates that Worker: nothing else changes. A load
 * already under way is cancelled first.
 */
async function loadInNewWorker(file, phase, request, payload) {
  app.workers.loading?.terminate(`replaced by ${file.name}`);
  const client = new WorkerClient();
  app.workers.loading = client;
  const task = {
    phase, done: 0, total: phase === 'reading' ? file.size : null, cancellable: true, memory: 0,
    label: `${phase} ${file.name}…`,
    cancel: () => client.terminate(`cancelled; the previous run goes on`),
  };
  setTask(task);
  const onProgress = (p) => {
    if (app.task?.cancel !== task.cancel) return;
    setTask({ ...task, done: p.done, memory: p.memory, label: `reading ${file.name}: ${megabytes(p.done, p.total)}, ${p.lines.toLocaleString('en')} lines · worker memory ${memoryText(p.memory)}` });
  };
  try {
    const reply = await client.request(request, payload, { onProgress });
    return { client, reply };
  } catch (e) {
    client.terminate();
    throw e instanceof Cancelled ? new Error(`${file.name}: ${e.message}`) : e;
  } finally {
    if (app.workers.loading === client) app.workers.loading = null;
    if (app.task?.cancel === task.cancel) setTask(null);
  }
}

function wireUploads() {
  onFile($('upload-scene'), async (file) => {
    const name = file.name;
    const text = await readText(file, 'scene');
    const json = parseJson(text, name);
    wasm.parseConfig(text, name); // camera and filter, with the key in the message
    const source = { kind: 'scene-file', key: 'scene-file', name, text, file: json };
    // Simulated in a fresh Worker first: a scene that does not simulate leaves the page as it was.
    const pending = takePending('scene-file', false);
    const params = applyOverrides(defaultsFor(json, { isScene: true, hasTruth: true }), pending.overrides ?? []);
    const { client } = await loadInNewWorker(file, 'simulating', 'simulate', { sceneJson: runInput(source, params).sceneJson, name });
    app.workers.scenes?.terminate('replaced');
    app.workers.scenes = client;
    app.uploads.scene = source;
    enableOption('scene-file', `uploaded scene: ${name}`);
    takePending('scene-file');
    setSource(source, pending);
    app.playing = true;
    return `${name}: scene with camera ${json.camera.width}×${json.camera.height}; simulated and running`;
  });
  onFile($('upload-tracks'), async (file) => {
    // Read in chunks in a fresh Worker, where the tracks stay; never whole into this thread.
    checkSize(file, 'tracks');
    const { client, reply } = await loadInNewWorker(file, 'reading', 'parse', { file, name: file.name });
    app.workers.tracks?.terminate('replaced');
    app.workers.tracks = client;
    app.uploads.tracks = { name: file.name, file, stats: reply.stats };
    startUploadIfReady();
    const s = reply.stats;
    return `${file.name}: ${s.frames} frames (${s.first_frame}…${s.last_frame}), ${s.observations} observations of ${s.features} features; read in ${reply.seconds.toFixed(1)} s`;
  });
  onFile($('upload-config'), async (file) => {
    const name = file.name;
    const text = await readText(file, 'config');
    const json = parseJson(text, name);
    const c = wasm.parseConfig(text, name);
    app.uploads.config = { name, text, file: json };
    startUploadIfReady();
    const distortion = json.camera.distortion?.model ?? 'none';
    return `${name}: camera ${c.camera.width}×${c.camera.height}, fx ${round(c.camera.fx)}, fy ${round(c.camera.fy)}, distortion ${distortion}; ${c.fps} fps`;
  });
  onFile($('upload-truth'), async (file) => {
    const name = file.name;
    const text = await readText(file, 'truth');
    const fps = app.uploads.config ? wasm.parseConfig(app.uploads.config.text, app.uploads.config.name).fps : 30;
    const poses = wasm.parseTruth(text, fps, name);
    app.uploads.truth = { name, text };
    if (app.source.kind === 'upload') setSource(uploadSource(), { keepParams: true });
    else startUploadIfReady();
    return `${name}: ${poses.length} poses (frames ${poses[0]?.frame ?? '—'}…${poses[poses.length - 1]?.frame ?? '—'} at ${fps} fps)`;
  });
  onFile($('upload-filter'), async (file) => {
    const name = file.name;
    const text = await readText(file, 'filter');
    let filter = parseJson(text, name);
    if (typeof filter !== 'object' || filter === null || Array.isArray(filter)) throw new Error(`${name}: expected a JSON object of filter fields`);
    if (Object.keys(filter).length === 1 && filter.filter && typeof filter.filter === 'object') filter = filter.filter; // {"filter": {…}}
    // Validated by the wasm config parser, so that the message names the key.
    wasm.parseConfig(JSON.stringify({ camera: app.source.file.camera, filter }), name);
    app.params = applyFilterFields(app.params, filter);
    panel.render(app.params, app.defaults, { hasTruth: hasTruth(app.source) });
    restart();
    return `${name}: applied ${Object.keys(filter).join(', ') || 'nothing'}`;
  });
}

function startUploadIfReady() {
  if (!uploadReady()) return;
  enableOption('upload', `uploaded tracks: ${app.uploads.tracks.name}`);
  const keep = app.source?.kind === 'upload';
  const pending = takePending('upload');
  setSource(uploadSource(), keep ? { keepParams: true } : pending);
  app.playing = true;
}

/** The parameters of a link made from uploaded files, once, for the upload of that kind
 * (`consume` false: only look). */
function takePending(kind, consume = true) {
  const q = app.pending;
  if (!q || q.source !== kind) return {};
  if (consume) {
    app.pending = null;
    hide($('notice'));
  }
  return { overrides: q.overrides, initFromTruth: q.initFromTruth };
}

function enableOption(value, label) {
  const option = $('source').querySelector(`option[value="${value}"]`);
  option.disabled = false;
  option.textContent = label;
}

function disableOption(value, label) {
  const option = $('source').querySelector(`option[value="${value}"]`);
  option.disabled = true;
  option.textContent = label;
}

// ---- downloads ------------------------------------------------------------------------------

function wireDownloads() {
  const base = () => (app.live?.input.tracksName ?? 'run').replace(/\.[^.]*$/, '');
  const guarded = (fn) => () => {
    const msg = $('download-msg');
    msg.textContent = '';
    msg.className = 'msg';
    const live = app.live;
    if (!live?.ready) return;
    const fail = (e) => {
      if (e instanceof Cancelled) return;
      msg.textContent = e.message;
      msg.className = 'msg error';
    };
    try {
      Promise.resolve(fn(live)).catch(fail);
    } catch (e) {
      fail(e);
    }
  };
  /** A file the Worker makes (it holds the tracks and the run). */
  const fromWorker = async (live, what, name, extra = {}, onProgress) => {
    const { blob } = await live.client.request('export', { what, ...extra }, { onProgress });
    save(name, blob);
  };
  $('dl-tracks').addEventListener('click', guarded((live) => fromWorker(live, 'tracks', live.input.tracksName)));
  $('dl-truth').addEventListener('click', guarded((live) => live.hasTruth && fromWorker(live, 'truth', `${base()}-truth.tum`)));
  $('dl-trajectory').addEventListener('click', guarded((live) => fromWorker(live, 'trajectory', `${base()}-estimate.tum`, { upTo: live.index })));
  $('dl-map').addEventListener('click', guarded((live) => fromWorker(live, 'map', `${base()}-map.txt`)));
  $('dl-report').addEventListener('click', guarded(async (live) => {
    // The whole run again, in the Worker (long for a long file): with progress, and Cancel.
    const task = {
      phase: 'report', done: 0, total: live.total, cancellable: true, memory: live.client.memory,
      label: `computing the report over ${live.total} frames…`,
      cancel: () => resetWorker(live.client, 'the report was cancelled'),
    };
    setTask(task);
    const onProgress = (p) => app.task?.cancel === task.cancel && setTask({ ...task, done: p.done, memory: p.memory, label: `computing the report: ${p.done} of ${p.total} frames` });
    try {
      await fromWorker(live, 'report', `${base()}-report.json`, {}, onProgress);
    } finally {
      if (app.task?.cancel === task.cancel) setTask(null);
    }
  }));
  $('dl-png').addEventListener('click', guarded(async (live) => {
    const e = live.latest;
    const caption = `monoslam · ${app.source.name} · frame ${e ? e.frame : '—'} (${live.index} of ${live.total})`;
    const blob = await composeViews(caption, $('camera-view'), [$('top-view'), $('side-view')]);
    save(`${base()}-views.png`, blob);
  }));
}

// ---- messages -------------------------------------------------------------------------------

function showRunError(message) {
  const el = $('run-error');
  setText(el, message);
  el.hidden = false;
}

function showNotice(message) {
  const el = $('notice');
  el.textContent = message;
  el.hidden = false;
}

/** Sets a text only when it changes, so that an idle page does not lay out every frame. */
function setText(el, text) {
  if (el.textContent !== text) el.textContent = text;
}

function clearCanvas(canvas) {
  canvas.getContext('2d').clearRect(0, 0, canvas.width, canvas.height);
}

function hide(el) {
  el.hidden = true;
}

function round(x) {
  return Math.round(x * 100) / 100;
}
