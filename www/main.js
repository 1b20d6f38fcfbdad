// The page: wires the engine (engine.js), the views, the plots and the panel together, and runs
// the animation loop — one filter step per animation frame at speed 1.

import init, * as wasm from '../pkg/monoslam.js';
import { Run } from './engine.js';
import { runInput, isScene } from './inputs.js';
import { defaultsFor, applyOverrides, toQuery, fromQuery, clone } from './params.js';
import { ParamPanel } from './panel.js';
import { drawCameraView } from './camera-view.js';
import { MapView, VIEW_PRESETS } from './map-view.js';
import { Plots } from './plots.js';
import { save, composeViews } from './files.js';

const $ = (id) => document.getElementById(id);

/** The longest a tick may spend stepping at speeds above 1 (ms): beyond it the rest is dropped,
 * never carried over, so the page does not fall behind. */
const STEP_BUDGET_MS = 24;
/** The plots are redrawn at most this often while playing (ms); the views every frame. */
const PLOT_INTERVAL_MS = 100;

const app = {
  source: null, // the data source (see inputs.js)
  defaults: null, // the source's defaults
  params: null, // the current parameters
  run: null, // the current Run
  runId: 0,
  playing: true,
  speed: 1,
  carry: 0, // fractional steps owed at speeds below 1
  viewUp: 'auto',
  pending: null, // parameters of a link made from uploaded files, applied to the next upload
  uploads: { tracks: null, config: null, truth: null },
  truthPath: [], // true positions of the run, in frame order
  truthFrames: [],
  stepTimes: [], // performance.now() of recent steps, for the fps display
  plottedAt: 0, // when the plots were last redrawn
};

const panel = new ParamPanel($('params'), { onChange: onParamChange, onError: showParamError });
const plots = new Plots($('plots'));
const topView = new MapView($('top-view'), 'Top view', true);
const sideView = new MapView($('side-view'), 'Side view', false);

main().catch((e) => showRunError(`the page failed to start: ${e.message}`));

async function main() {
  await init();
  wireControls();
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
  if (notes.length) showNotice(notes.join(' · '));
  requestAnimationFrame(tick);
}

// ---- sources and runs --------------------------------------------------------------------

function exampleSource(name) {
  const text = wasm.exampleScene(name);
  return { kind: 'example', key: name, name: `${name}.json`, text, file: JSON.parse(text) };
}

function hasTruth(source) {
  return isScene(source) || Boolean(source.truth);
}

/**
 * Makes `source` current: its defaults, with `overrides` ([{group, key, value}]) and
 * `initFromTruth` applied, or the current parameters kept (`keepParams`); then re-runs.
 */
function setSource(source, { overrides = [], initFromTruth, keepParams = false } = {}) {
  const defaults = defaultsFor(source.file, { isScene: isScene(source), hasTruth: hasTruth(source) });
  let params = keepParams && app.params ? clone(app.params) : defaults;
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

/** Re-runs from frame 0 with the current source and parameters. */
function restart() {
  app.run?.free();
  app.run = null;
  app.runId += 1;
  app.carry = 0;
  app.stepTimes = [];
  hide($('run-error'));
  hide($('param-error'));
  updateUrl();
  try {
    app.run = new Run(wasm, runInput(wasm, app.source, app.params));
  } catch (e) {
    showRunError(e.message);
    showParamError(e.message); // most often a parameter out of range: say it at the panel too
    for (const id of ['camera-view', 'top-view', 'side-view']) clearCanvas($(id));
    plots.reset(0, 1, false);
    updateStatus();
    return;
  }
  const run = app.run;
  const truthPoses = run.truth ? [...run.truth.values()].sort((a, b) => a.frame - b.frame) : [];
  app.truthFrames = truthPoses.map((p) => p.frame);
  app.truthPath = truthPoses.map((p) => p.position);
  applyViewPlanes();
  plots.reset(run.tracks.first_frame, run.tracks.last_frame, Boolean(run.truth));
  render();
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

/** The query string: the source, the parameters that differ from its defaults, the view. */
function updateUrl() {
  const extra = { view: app.viewUp === 'auto' ? undefined : app.viewUp };
  if (app.source.kind === 'upload') extra.files = [app.source.tracks.name, app.source.config.name, app.source.truth?.name].filter(Boolean).join(',');
  if (app.source.kind === 'scene-file') extra.files = app.source.name;
  const query = toQuery(app.source.kind === 'example' ? app.source.key : app.source.kind, app.params, app.defaults, extra);
  history.replaceState(null, '', `${location.pathname}?${query}`);
}

// ---- the loop -------------------------------------------------------------------------------

function tick(now) {
  requestAnimationFrame(tick);
  const run = app.run;
  if (!app.playing || !run || run.done) {
    updateFps(now);
    return;
  }
  // Steps owed this tick: `speed` of them, with at most one tick's work carried (speeds < 1).
  app.carry = Math.min(app.carry + app.speed, Math.max(app.speed, 1));
  const t0 = performance.now();
  let stepped = 0;
  while (app.carry >= 1 && !run.done) {
    app.carry -= 1;
    if (run.step()) {
      stepped += 1;
      app.stepTimes.push(performance.now());
    }
    if (performance.now() - t0 > STEP_BUDGET_MS) {
      app.carry = 0;
      break;
    }
  }
  if (run.done) app.playing = false;
  if (stepped > 0 || run.done) render({ plots: run.done || now - app.plottedAt >= PLOT_INTERVAL_MS });
  updateFps(now);
}

function stepOnce() {
  app.playing = false;
  if (app.run && !app.run.done) {
    app.run.step();
    render();
  }
}

/** Frames processed per second over the last second of steps. */
function updateFps(now) {
  const times = app.stepTimes;
  while (times.length && times[0] < now - 1000) times.shift();
  const el = $('fps');
  if (!app.playing || times.length < 2) {
    // Keep the last measurement (data-fps) and say that it is not running now.
    const last = el.dataset.fps ? ` (last ${Number(el.dataset.fps).toFixed(1)})` : '';
    setText(el, `${app.run?.done ? 'done' : 'paused'}${last}`);
    return;
  }
  const fps = (times.length - 1) / ((times[times.length - 1] - times[0]) / 1000);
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
  const run = app.run;
  if (!run) {
    updateStatus();
    return;
  }
  const e = run.latest;
  drawCameraView($('camera-view'), run.input.camera, e, cameraCaption(run, e));
  const truthIndex = e ? lastIndexAtMost(app.truthFrames, e.frame) : -1;
  const truthPose = truthIndex >= 0 ? run.truth.get(app.truthFrames[truthIndex]) : null;
  const data = {
    truthPath: app.truthPath.length ? app.truthPath : null,
    truthIndex,
    estimatePath: run.path,
    truthPoints: run.truthPoints,
    map: e?.map ?? [],
    retired: run.retired,
    camera: run.input.camera,
    estimatePose: e ? { position: e.position, rotation: e.rotation } : null,
    truthPose: truthPose ? { position: truthPose.position, rotation: truthPose.rotation } : null,
  };
  topView.draw(data);
  sideView.draw(data);
  if (withPlots) {
    plots.update(run.series);
    plots.setSummary(summaryRows(run.summary()));
    app.plottedAt = performance.now();
  }
  updateStatus(); // last: the canvases read their size before any text changes the layout
}

function summaryRows(m) {
  const f = (v, digits) => (v === null ? '—' : v.toFixed(digits));
  const pct = (v) => (v === null ? '—' : `${Math.round(100 * v)} %`);
  const rows = [
    ['frames', `${m.frames} of ${m.total}`],
    ['reprojection RMS', `${f(m.reprojectionRms, 3)} px`],
    ['mean NIS / dof (1 if consistent)', f(m.meanNisPerDof, 3)],
    ['NIS / dof inside its 95 % band', pct(m.nisInBand)],
  ];
  if (app.run.truth) {
    rows.push(['position error RMS (raw)', `${f(m.ateRaw, 4)} m`]);
    rows.push(['mean NEES (3 if consistent)', f(m.meanNees, 2)]);
    rows.push(['NEES inside its 95 % band', pct(m.neesInBand)]);
  }
  rows.push(['rejected observations', String(m.rejected)]);
  rows.push(['features in the state / deleted', `${m.featuresInState} / ${m.retired}`]);
  return rows;
}

function cameraCaption(run, e) {
  if (!e) return ["Robot's-eye view", `${run.input.tracksName} · frame —`];
  const nis = e.nis !== null ? (e.nis / e.nis_dof).toFixed(2) : '—';
  const rms = e.reprojection_rms !== null ? e.reprojection_rms.toFixed(2) : '—';
  return ["Robot's-eye view", `frame ${e.frame} · measured ${e.measured}, rejected ${e.rejected}, new ${e.initialised} · NIS/dof ${nis} · RMS ${rms} px`];
}

function updateStatus() {
  const el = $('status');
  const run = app.run;
  if (!run) {
    el.textContent = 'no run';
    el.dataset.state = 'error';
    return;
  }
  const state = run.error ? 'error' : run.done ? 'done' : app.playing ? 'playing' : 'paused';
  const frame = run.latest ? run.latest.frame : '—';
  el.textContent = `${state} · frame ${frame} · ${run.index} of ${run.total} frames · ${run.latest?.features_in_state ?? 0} features in the state`;
  el.dataset.state = state;
  el.dataset.frames = String(run.index);
  el.dataset.total = String(run.total);
  el.dataset.run = String(app.runId);
  $('play').textContent = app.playing ? 'Pause' : 'Play';
  if (run.error) showRunError(`frame ${run.tracks.frames[run.index]?.frame}: ${run.error}`);
  $('dl-truth').disabled = !run.input.truthTum;
}

/** Index of the last element of the sorted `values` that is ≤ `x`, or −1. */
function lastIndexAtMost(values, x) {
  let lo = 0;
  let hi = values.length;
  while (lo < hi) {
    const mid = (lo + hi) >> 1;
    if (values[mid] <= x) lo = mid + 1;
    else hi = mid;
  }
  return lo - 1;
}

// ---- controls -------------------------------------------------------------------------------

function wireControls() {
  $('play').addEventListener('click', () => {
    if (app.playing) {
      app.playing = false;
    } else {
      if (app.run?.done && !app.run.error) restart(); // at the end: play again from frame 0
      app.playing = true;
    }
    updateStatus();
  });
  $('step').addEventListener('click', stepOnce);
  $('reset').addEventListener('click', restart);
  $('speed').addEventListener('change', () => {
    app.speed = Number($('speed').value);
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
  });
  $('defaults').addEventListener('click', () => {
    app.params = clone(app.defaults);
    if (!hasTruth(app.source)) app.params.initFromTruth = false;
    panel.render(app.params, app.defaults, { hasTruth: hasTruth(app.source) });
    restart();
  });
  $('params').addEventListener('submit', (ev) => ev.preventDefault());
  window.addEventListener('resize', () => {
    if (app.run) {
      plots.reset(app.run.tracks.first_frame, app.run.tracks.last_frame, Boolean(app.run.truth));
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

/** Reads the file of `input` on change and hands {name, text} to `handle`, which returns the
 * message to show or throws; the message (or the error) goes next to the input as text. */
function onFile(input, handle) {
  input.addEventListener('change', async () => {
    const msg = $(`${input.id}-msg`);
    const file = input.files[0];
    if (!file) return;
    msg.className = 'msg';
    msg.textContent = `reading ${file.name}…`;
    try {
      const text = await file.text();
      msg.textContent = handle({ name: file.name, text });
      msg.classList.add('ok');
    } catch (e) {
      msg.textContent = e.message;
      msg.classList.add('error');
    }
  });
}

function wireUploads() {
  onFile($('upload-scene'), ({ name, text }) => {
    const file = parseJson(text, name);
    wasm.parseConfig(text, name); // camera and filter, with the key in the message
    try {
      wasm.simulate(text);
    } catch (e) {
      throw new Error(`${name}: ${e.message.replace(/^scene: /, '')}`);
    }
    app.uploads.scene = { kind: 'scene-file', key: 'scene-file', name, text, file };
    enableOption('scene-file', `uploaded scene: ${name}`);
    const pending = takePending('scene-file');
    setSource(app.uploads.scene, pending);
    return `${name}: scene with camera ${file.camera.width}×${file.camera.height}; simulated and running`;
  });
  onFile($('upload-tracks'), ({ name, text }) => {
    const t = wasm.parseTracks(text, name);
    app.uploads.tracks = { name, text };
    startUploadIfReady();
    return `${name}: ${t.frames.length} frames (${t.first_frame}…${t.last_frame}), ${t.observations} observations of ${t.features} features`;
  });
  onFile($('upload-config'), ({ name, text }) => {
    const file = parseJson(text, name);
    const c = wasm.parseConfig(text, name);
    app.uploads.config = { name, text, file };
    startUploadIfReady();
    const distortion = file.camera.distortion?.model ?? 'none';
    return `${name}: camera ${c.camera.width}×${c.camera.height}, fx ${round(c.camera.fx)}, fy ${round(c.camera.fy)}, distortion ${distortion}; ${c.fps} fps`;
  });
  onFile($('upload-truth'), ({ name, text }) => {
    const fps = app.uploads.config ? wasm.parseConfig(app.uploads.config.text, app.uploads.config.name).fps : 30;
    const poses = wasm.parseTruth(text, fps, name);
    app.uploads.truth = { name, text };
    if (app.source.kind === 'upload') setSource(uploadSource(), { keepParams: true });
    else startUploadIfReady();
    return `${name}: ${poses.length} poses (frames ${poses[0]?.frame ?? '—'}…${poses[poses.length - 1]?.frame ?? '—'} at ${fps} fps)`;
  });
  onFile($('upload-filter'), ({ name, text }) => {
    const filter = parseJson(text, name);
    if (typeof filter !== 'object' || filter === null || Array.isArray(filter)) throw new Error(`${name}: expected a JSON object of filter fields`);
    // Validated by the wasm config parser, so that the message names the key.
    wasm.parseConfig(JSON.stringify({ camera: app.source.file.camera, filter }), name);
    for (const [key, value] of Object.entries(filter)) app.params.filter[key] = value;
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

/** The parameters of a link made from uploaded files, once, for the upload of that kind. */
function takePending(kind) {
  const q = app.pending;
  if (!q || q.source !== kind) return {};
  app.pending = null;
  hide($('notice'));
  return { overrides: q.overrides, initFromTruth: q.initFromTruth };
}

function enableOption(value, label) {
  const option = $('source').querySelector(`option[value="${value}"]`);
  option.disabled = false;
  option.textContent = label;
}

function parseJson(text, name) {
  try {
    return JSON.parse(text);
  } catch (e) {
    throw new Error(`${name}: not valid JSON: ${e.message}`);
  }
}

// ---- downloads ------------------------------------------------------------------------------

function wireDownloads() {
  const base = () => (app.run?.input.tracksName ?? 'run').replace(/\.[^.]*$/, '');
  const guarded = (fn) => () => {
    const msg = $('download-msg');
    msg.textContent = '';
    if (!app.run) return;
    const fail = (e) => {
      msg.textContent = e.message;
      msg.className = 'msg error';
    };
    try {
      Promise.resolve(fn(app.run)).catch(fail);
    } catch (e) {
      fail(e);
    }
  };
  $('dl-tracks').addEventListener('click', guarded((run) => save(run.input.tracksName, run.input.tracksText)));
  $('dl-truth').addEventListener('click', guarded((run) => run.input.truthTum && save(`${base()}-truth.tum`, run.input.truthTum)));
  $('dl-trajectory').addEventListener('click', guarded((run) => save(`${base()}-estimate.tum`, run.trajectoryTum())));
  $('dl-map').addEventListener('click', guarded((run) => save(`${base()}-map.txt`, run.mapText())));
  $('dl-report').addEventListener('click', guarded((run) => {
    const report = run.report();
    save(`${base()}-report.json`, JSON.stringify(report, null, 2) + '\n', 'application/json');
  }));
  $('dl-png').addEventListener('click', guarded(async (run) => {
    const e = run.latest;
    const caption = `monoslam · ${app.source.name} · frame ${e ? e.frame : '—'} (${run.index} of ${run.total})`;
    const blob = await composeViews(caption, $('camera-view'), [$('top-view'), $('side-view')]);
    save(`${base()}-views.png`, blob);
  }));
}

// ---- messages -------------------------------------------------------------------------------

function showRunError(message) {
  const el = $('run-error');
  el.textContent = message;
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
