// The page's Worker: it owns a wasm instance, one set of tracks (a `TrackSet` in wasm memory: an
// uploaded file read in chunks, or a simulated scene) and the filter run over it, so that neither
// a big upload nor the filter ever blocks the page. The page (worker-client.js) sends requests;
// they are handled one at a time, in order.
//
// | request (page → worker) | reply |
// |---|---|
// | `parse {file, name}` | `progress {phase: 'reading', done, total, lines}` per chunk, then `{stats, lines, seconds}` |
// | `simulate {sceneJson, name}` | `{stats}` (the same text as the last one is not simulated again) |
// | `start {runId, input, compareInput?}` (inputs.js `runInput`) | `{total, firstFrame, lastFrame, truthPoses, truthPoints, compare?}`; `compareInput`: a second run over the same tracks (the page's "compare with", app/session.js), stepped with the first, frame for frame; `compare` its own `start` reply |
// | `trajectoryScene {tum, name, cameraJson, options}` | wasm `sceneFromTrajectory`: `{scene (JSON text), frames, fps, points, medianVisible, irregularSteps}` |
// | `step {runId, count, budgetMs, health?, trace?}` | `{rows, latest, deleted, recoveries, summary, health, index, total, done, error, filterMs, trace?}` (`filterMs`: the time per frame stepped): the Runner's rows (with `scale`, `scaleStd` and the 2σ band `scaleLow`, `scaleHigh`) and summary; with a second run, `compare`: its own reply for the same frames (it is stepped to the first one's frame); `recoveries` the frames among them where the gate's recovery inflated the process noise; `health` the Runner's (the report's `health` section) when due — at most every HEALTH_MS, at the end, or when asked (`health: true`) — else absent; `trace: true` steps one frame with its stages (`trace`, the wasm `stepTracksTraced`'s: src/ekf/trace.rs), for the page's "Next stage" |
// | `cameraStart {runId, input, width, height, feed}` | `{pushed: true, total, firstFrame, …, truthPoses}`: a run on camera frames of that size (the Camera source), which come one at a time; `feed` (engine.js CameraRun): `{count?, timestamps?, truthTum?, render?}` — the frames to come when known (else `total` is null until the source ends), a dataset's image times (its frame ids), the truth to download (a dataset's, at its images' times), a scene to render here (`{sceneJson, name}`: the rendered camera, wasm `SceneRenderer`) |
// | `cameraFrame {runId, rgba, last?}` | a `step` reply for that one frame (tracked by the wasm Tracker, then filtered), with `tracks`, `trackerMs`, `filterMs`; `total` null until the source ends (`last`, or `cameraEnd {runId}`) |
// | `renderFrame {runId}` | the rendered camera's next frame, rendered here, tracked and filtered: a `cameraFrame` reply with `grey` (its bytes, transferred), `width`, `height`, `renderMs`; the last frame of the scene ends the run |
// | `frameAt {runId, frame}` | `{frame, estimate, row, summary, compare?}` (`compare`: the second run's at the same frame): the estimate, row and the run's summary after the last frame at or before `frame` among those kept (every frame of a run up to KEPT_FRAMES, then thinned as the series are: every 2nd, 4th, … frame), for the page's timeline; `{stale: true}` for a run that is no longer current |
// | `featureLife {runId, feature}` | `{life: {feature, frame, kind, y, inverseDepthStd, linearity, position, status, chi2}}`: one feature's columns over the kept frames (its estimates' values; null where it was not in the state or not observed) |
// | `stateNow {runId}` | `{layout, correlations, frame}`: the state's layout (wasm `stateLayout`) and its correlations' magnitudes (wasm `correlations`, a Float32Array n×n, transferred) after the last frame stepped |
// | `tune {configJson, filterJson, maxFrames?}` | wasm `tuneTracks` over the tracks (`monoslam tune`): `progress {phase: 'tuning', done, total}` after each candidate run, then `{tuning}` (`{candidates, chosen, expectedNis, admissible, filter}`) |
// | `export {what, upTo?}`: `tracks`, `truth`, `trajectory`, `map`, `report` | `{blob}`; `report` sends `progress {phase: 'report', done, total}` |
// | `experiment {json, files}` | `{name, description, runCount, pointCount, seeds, parameters, points, pointTexts, seedList, header}` (`pointTexts`: each point's values as the run labels write them): the experiment parsed and every run checked (the wasm `Experiment`); it replaces the previous one |
// | `experimentRun {index}` | `{index, point, row, framesCsv, diverged, ms}`: run `index` of that experiment (`row` is its line of the tidy CSV); a run that throws replies `{index, label, error}` |
// | `experimentLabel {index}` | `{label}`: run `index`'s `param=value, …, seed=s` (the wasm's), for a run whose Worker trapped before it could say |
//
// The Experiments panel (experiment-runner.js) gives each of its Workers (one per core) the
// experiment once, then one run index at a time; any Worker can run any index, in any order.
//
// Every message back carries the request's `id`. A reply has `ok`: true with the fields above, or
// false with `message` (the wasm's Error text, naming the file and line or the key) and `fatal`
// when the wasm trapped (a panic): that instance is unusable and the page replaces this Worker.
// Replies and progress carry `memory`: the bytes of this Worker's wasm memory. A `step` for a
// run that is no longer the current one replies `{stale: true}`. A filter that fails in a step
// is not a failed request: `error` says why, `rows` has the frames before it.

import { init, wasm } from './wasm-loader.js';
import { Run, CameraRun } from './engine.js';
import { Kept } from './kept.js';

/** Bytes read from an uploaded file at a time. */
const CHUNK_BYTES = 4 << 20;
/** The run's health (O(frames) in the wasm) is sent at most this often (ms), as the page redraws
 * its plots, and always at the end of the run. */
const HEALTH_MS = 100;

let exports = null; // the wasm instance's exports (for its memory)
let data = null; // {set: TrackSet, name, file?, sceneJson?, tracksText?, truthTum?, truthPoints?}
let run = null; // {id, run: Run, healthAt: when its health was last sent, kept: Kept, compare: the same for the second run, or null}

/** What steps of a run bring back to the page: their rows, the full estimate of the last one,
 * the features they deleted (id, kind, position and the frame that deleted them: what the views
 * draw), the frames with recoveries; each frame kept for the timeline. */
class Steps {
  /** `slot`: the run (`run`, or `run.compare`) whose steps these are. */
  constructor(slot = run) {
    this.slot = slot;
    this.rows = [];
    this.deleted = [];
    this.recoveries = [];
    this.latest = null;
  }

  add(s, r) {
    this.rows.push(s.row);
    for (const d of s.retired) if (d.position) this.deleted.push({ id: d.id, kind: d.kind, position: d.position, frame: s.estimate.frame });
    if (s.estimate.recoveries > 0) this.recoveries.push(s.estimate.frame);
    this.latest = s.estimate;
    this.slot.kept.push(s.estimate, s.row, () => r.summary());
  }

  /** The reply, with the run's summary after these steps and its health when due (`health`:
   * asked for; at the end; every HEALTH_MS). */
  reply(r, health) {
    const reply = { rows: this.rows, latest: this.latest, deleted: this.deleted, recoveries: this.recoveries, summary: r.summary(), index: r.index, total: Number.isFinite(r.total) ? r.total : null, done: r.done, error: r.error };
    const now = performance.now();
    if (health || r.done || now - this.slot.healthAt >= HEALTH_MS) {
      reply.health = r.health();
      reply.scale = r.scaleSoFar();
      this.slot.healthAt = now;
    }
    return reply;
  }
}

let experiment = null; // a wasm Experiment

const ready = init().then((e) => (exports = e));
let queue = Promise.resolve();

self.onmessage = (event) => {
  const request = event.data;
  queue = queue.then(() => handle(request));
};

const memory = () => exports?.memory.buffer.byteLength ?? 0;

async function handle(request) {
  const { id } = request;
  try {
    await ready;
    const transfer = []; // buffers a handler gives back without copying them
    const reply = await HANDLERS[request.type](request, (progress) => self.postMessage({ id, progress: { ...progress, memory: memory() } }), transfer);
    self.postMessage({ id, ok: true, memory: memory(), ...reply }, transfer);
  } catch (e) {
    // A trap (a Rust panic, memory exhausted) leaves the instance unusable: say so, plainly.
    const fatal = e instanceof WebAssembly.RuntimeError;
    const message = fatal ? `the filter's worker failed (${e.message}; out of memory?) and was stopped` : e?.message ?? String(e);
    self.postMessage({ id, ok: false, fatal, message, memory: memory() });
  }
}

const HANDLERS = {
  /** Reads an uploaded track file in chunks into a TrackSet, reporting progress after each. */
  async parse({ file, name }, progress) {
    clear();
    const t0 = performance.now();
    const parser = new wasm.TrackParser(name, file.size);
    // A streaming decoder: a UTF-8 sequence split between two chunks is decoded whole. Bytes that
    // are not UTF-8 become U+FFFD, which the parser then rejects with the line.
    const decoder = new TextDecoder('utf-8');
    let set;
    try {
      for (let at = 0; at < file.size; at += CHUNK_BYTES) {
        let bytes;
        try {
          bytes = await file.slice(at, at + CHUNK_BYTES).arrayBuffer();
        } catch (e) {
          throw new Error(`${name}: could not be read (${e.name}: ${e.message})`);
        }
        parser.feed(decoder.decode(bytes, { stream: true }));
        progress({ phase: 'reading', done: Math.min(at + CHUNK_BYTES, file.size), total: file.size, lines: parser.linesRead });
      }
      parser.feed(decoder.decode());
      const lines = parser.linesRead;
      set = parser.finish();
      const stats = set.stats();
      if (stats.observations === 0) {
        set.free();
        throw new Error(`${name}: no observations (an empty file, or only comments)`);
      }
      data = { set, name, file };
      return { stats, lines, seconds: (performance.now() - t0) / 1000 };
    } finally {
      parser.free();
    }
  },

  /** Simulates a scene into a TrackSet, keeping its truth for the runs over it. */
  async simulate({ sceneJson, name }) {
    if (data?.sceneJson === sceneJson) return { stats: data.set.stats() };
    clear();
    let sim;
    try {
      sim = wasm.simulate(sceneJson);
    } catch (e) {
      throw new Error(`${name}: ${e.message.replace(/^scene: /, '')}`);
    }
    const tracksName = name.replace(/\.json$/, '') + '.txt';
    const set = wasm.TrackSet.fromText(sim.tracks, tracksName);
    data = { set, name: tracksName, sceneJson, tracksText: sim.tracks, truthTum: sim.truthTum, truthPoints: sim.truthPoints };
    return { stats: set.stats() };
  },

  /** A new filter run over the tracks (the previous one is dropped), and a second one over the
   * same tracks when `compareInput` is given. */
  async start({ runId, input, compareInput }) {
    if (!data) throw new Error('no tracks are loaded');
    dropRun();
    const make = (i) => new Run(wasm, data.set, { ...i, truthTum: i.truthTum === undefined ? data.truthTum ?? null : i.truthTum, truthPoints: data.truthPoints ?? null });
    const slot = (r) => ({ id: runId, run: r, healthAt: -Infinity, kept: new Kept(), compare: null });
    const started = (r) => ({ total: r.total, firstFrame: r.firstFrame, lastFrame: r.lastFrame, truthPoses: r.truthPoses, truthPoints: r.truthPoints });
    const r = make(input);
    run = slot(r);
    const reply = started(r);
    if (compareInput) {
      let c;
      try {
        c = make(compareInput);
      } catch (e) {
        throw new Error(`the run to compare with: ${e.message}`);
      }
      run.compare = slot(c);
      reply.compare = started(c);
    }
    return reply;
  },

  /** Steps up to `count` frames, for at most about `budgetMs`: their rows, the full estimate of
   * the last one (the one the page draws), the features they deleted (id, kind, position and
   * the frame that deleted them: what the views draw), the frames with recoveries, and the run's summary after them
   * (and its health when due). */
  async step({ runId, count, budgetMs, health, trace = false }) {
    if (!run || run.id !== runId) return { stale: true };
    const r = run.run;
    if (r instanceof CameraRun) return new Steps().reply(r, health); // its frames come from the page
    const t0 = performance.now();
    const steps = new Steps();
    let stages = null;
    while (steps.rows.length < (trace ? 1 : count) && !r.done) {
      const s = r.step(trace);
      if (!s) break;
      if (trace) stages = s.trace;
      steps.add(s, r);
      if (performance.now() - t0 > budgetMs) break;
    }
    const reply = steps.reply(r, health);
    if (stages) reply.trace = stages;
    // The second run: stepped to the same frame as the first, so that the page draws both at the
    // same frames; after the first one failed, on alone (as many frames as asked for, or for the
    // time budget).
    const c = run.compare;
    if (c) {
      const more = new Steps(c);
      const target = r.error === null ? r.index : Infinity;
      while (!c.run.done && c.run.index < target && more.rows.length < Math.max(count, steps.rows.length)) {
        if (target === Infinity && performance.now() - t0 > budgetMs) break;
        const s = c.run.step();
        if (!s) break;
        more.add(s, c.run);
      }
      reply.compare = more.reply(c.run, health);
      reply.done = r.done && c.run.done;
    }
    // The filter's time per frame (ms): the Runner's steps and what they sent back, as the page's
    // frame budget shows it (both runs', with a second one).
    if (steps.rows.length) reply.filterMs = (performance.now() - t0) / steps.rows.length;
    return reply;
  },

  /** The Camera source: a new run on frames of `width` × `height` pixels that will come one at
   * a time (`cameraFrame`, or rendered here: `renderFrame`), tracked here and filtered as they
   * come (engine.js CameraRun). */
  async cameraStart({ runId, input, width, height, feed = {} }) {
    clear();
    let renderer = null;
    if (feed.render) renderer = new wasm.SceneRenderer(feed.render.sceneJson, feed.render.name);
    let r;
    try {
      if (renderer && (renderer.width !== width || renderer.height !== height)) {
        throw new Error(`${feed.render.name}: its camera renders ${renderer.width}×${renderer.height} images, but the run's camera is ${width}×${height}`);
      }
      r = new CameraRun(wasm, input, { width, height }, { count: renderer ? renderer.frames : feed.count, timestamps: feed.timestamps });
    } catch (e) {
      renderer?.free();
      throw e;
    }
    r.renderer = renderer;
    r.truthDownload = feed.truthTum ?? null;
    data = { camera: true, name: input.tracksName };
    run = { id: runId, run: r, healthAt: -Infinity, kept: new Kept() };
    // The plots' frames: all of them when their count is known (a dataset's last id), else
    // growing with the frames.
    const known = Number.isFinite(r.total);
    return { pushed: true, total: known ? r.total : null, firstFrame: 0, lastFrame: known ? r.frameOf(r.total - 1) : 0, truthPoses: r.truthPoses, truthPoints: null };
  },

  /** One camera frame (`rgba`: its RGBA bytes): tracked, filtered; the reply of a `step` of one
   * frame, with the frame's tracks and the tracker's and the filter's time (ms). `last`: no
   * frame comes after it. */
  async cameraFrame({ runId, rgba, last = false }) {
    if (!run || run.id !== runId || !(run.run instanceof CameraRun)) return { stale: true };
    const r = run.run;
    const steps = new Steps();
    let timing = { tracks: 0, trackerMs: 0, filterMs: 0 };
    if (!r.done) {
      const { step, ...t } = r.feed(new Uint8Array(rgba));
      timing = t;
      if (step) steps.add(step, r);
    }
    if (last) r.end();
    return { ...steps.reply(r, false), ...timing };
  },

  /** The rendered camera's next frame: rendered (wasm SceneRenderer), tracked, filtered; the
   * frame's grey bytes go back with the reply, for the robot's-eye view. */
  async renderFrame({ runId }, progress, transfer) {
    if (!run || run.id !== runId || !(run.run instanceof CameraRun) || !run.run.renderer) return { stale: true };
    const r = run.run;
    const steps = new Steps();
    let timing = { tracks: 0, trackerMs: 0, filterMs: 0, renderMs: 0 };
    let grey = null;
    if (!r.done) {
      const t0 = performance.now();
      grey = r.renderer.frame(r.index);
      const renderMs = performance.now() - t0;
      const { step, ...t } = r.feedGrey(grey);
      timing = { ...t, renderMs };
      if (step) steps.add(step, r);
    }
    if (grey) transfer.push(grey.buffer);
    return { ...steps.reply(r, false), ...timing, grey: grey?.buffer ?? null, width: r.width, height: r.height };
  },

  /** The Camera source ended (the video's end, the webcam stopped): the run is done. */
  async cameraEnd({ runId }) {
    if (!run || run.id !== runId || !(run.run instanceof CameraRun)) return { stale: true };
    run.run.end();
    return new Steps().reply(run.run, false);
  },

  /** The timeline: a kept frame's estimate and row. */
  async frameAt({ runId, frame }) {
    if (!run || run.id !== runId) return { stale: true };
    const item = run.kept.at(frame);
    if (!item) throw new Error('no frame has been stepped yet');
    return run.compare ? { ...item, compare: run.compare.kept.at(frame) } : item;
  },

  /** Feature `feature`'s life over the frames kept for the timeline (every frame up to
   * KEPT_FRAMES, then thinned): per frame its kind in the state (null: not in it), its
   * inverse-depth parameters (x, y, z, θ, φ, ρ), σ_ρ and linearity index while in inverse depth,
   * its XYZ position, and its observation's fate and χ² (null: not observed); all of them the
   * estimates' (the wasm Runner's). */
  async featureLife({ runId, feature }) {
    if (!run || run.id !== runId) return { stale: true };
    const life = { feature, frame: [], kind: [], y: [], inverseDepthStd: [], linearity: [], position: [], status: [], chi2: [] };
    for (const { frame, estimate } of run.kept.items) {
      const point = estimate.map.find((p) => p.id === feature);
      const depth = estimate.inverseDepthStates.find((d) => d.id === feature);
      const seen = estimate.measurements.find((m) => m.feature === feature);
      if (!point && !seen && !life.frame.length) continue; // before it is first seen
      life.frame.push(frame);
      life.kind.push(point?.kind ?? null);
      life.y.push(depth?.y ?? null);
      life.inverseDepthStd.push(depth?.inverseDepthStd ?? null);
      life.linearity.push(depth?.linearityIndex ?? null);
      life.position.push(point?.position ?? null);
      life.status.push(seen?.status ?? null);
      life.chi2.push(seen?.chi2 ?? null);
    }
    // Cut after its last frame in the state or observed.
    let last = life.frame.length - 1;
    while (last >= 0 && life.kind[last] === null && life.status[last] === null) last -= 1;
    for (const k of Object.keys(life)) if (Array.isArray(life[k])) life[k].length = last + 1;
    return { life };
  },

  /** The state after the last frame stepped: its layout (the wasm Runner's stateLayout: the
   * camera's 13 entries, then each feature's at its offset) and the magnitudes of its
   * covariance's correlations (n×n, row-major, transferred). */
  async stateNow(request, progress, transfer) {
    if (!run || run.id !== request.runId) return { stale: true };
    const runner = run.run.runner;
    const correlations = runner.correlations();
    transfer.push(correlations.buffer);
    return { layout: runner.stateLayout(), correlations, frame: run.kept.items.at(-1)?.frame ?? null };
  },

  /** A scene around an uploaded camera path (TUM), as `monoslam scene --trajectory` makes it:
   * the scene file's text and what was made. Errors name the file and the line. */
  async trajectoryScene({ tum, name, cameraJson, options }) {
    return wasm.sceneFromTrajectory(tum, name, cameraJson, options ?? {});
  },

  /** `monoslam tune` over the tracks held here: the suggested process and measurement noise
   * (the search is the wasm's; nothing of it is computed here). */
  async tune({ configJson, filterJson, maxFrames }, progress) {
    if (!data) throw new Error('no tracks are loaded');
    const options = { filter: filterJson };
    if (maxFrames !== undefined) options.maxFrames = maxFrames;
    const tuning = wasm.tuneTracks(data.set, configJson, options, (done, total) => progress({ phase: 'tuning', done, total }));
    return { tuning };
  },

  /** A download, as a Blob made in here (the page never holds the whole text). */
  async export({ what, upTo }, progress) {
    if (!data) throw new Error('no tracks are loaded');
    const text = (parts) => new Blob(parts, { type: 'text/plain' });
    switch (what) {
      case 'tracks':
        if (data.camera) return { blob: text([run.run.tracksText()]) };
        return { blob: data.file ?? text([data.tracksText]) };
      case 'truth': {
        const tum = run?.run.truthDownload ?? run?.run.input.truthTum ?? data.truthTum;
        if (!tum) throw new Error('this run has no truth');
        return { blob: text([tum]) };
      }
    }
    if (!run) throw new Error('no run');
    switch (what) {
      case 'trajectory':
        return { blob: text([firstPoses(run.run.trajectoryTum(), upTo)]) };
      case 'map':
        return { blob: text([run.run.mapText()]) };
      case 'report': {
        const report = run.run.report((done, total) => progress({ phase: 'report', done, total }));
        return { blob: new Blob([JSON.stringify(report, null, 2), '\n'], { type: 'application/json' }) };
      }
      default:
        throw new Error(`no export called ${what}`);
    }
  },

  /** Parses an experiment file (the wasm checks every run's scene and config). */
  async experiment({ json, files = null }) {
    experiment?.free();
    experiment = null;
    const e = new wasm.Experiment(json, files);
    experiment = e;
    return {
      name: e.name,
      description: e.description,
      runCount: e.runCount,
      pointCount: e.pointCount,
      seeds: e.runCount / e.pointCount,
      parameters: e.parameters(),
      ...pointsAndSeeds(e),
      header: e.header(),
    };
  },

  /** The label of run `index` of the experiment (the wasm's `label`). */
  async experimentLabel({ index }) {
    if (!experiment) throw new Error('no experiment is loaded');
    return { label: experiment.label(index) };
  },

  /** One run of the experiment. Its failure is a result, not a failed request (a trap is). */
  async experimentRun({ index }) {
    if (!experiment) throw new Error('no experiment is loaded');
    const t0 = performance.now();
    try {
      const r = experiment.run(index);
      return { index, point: r.point, row: r.row, framesCsv: r.framesCsv, diverged: r.diverged, ms: performance.now() - t0 };
    } catch (e) {
      if (e instanceof WebAssembly.RuntimeError) throw e;
      let label = `run ${index}`;
      try {
        label = experiment.label(index);
      } catch {
        // an index out of range: its message says so
      }
      return { index, label, error: e?.message ?? String(e) };
    }
  },
};

/** The points and seeds of an experiment, as the wasm `Experiment` made them. */
function pointsAndSeeds(e) {
  return { points: e.points(), pointTexts: e.pointTexts(), seedList: e.seeds() };
}

/** A TUM text cut to its first `n` poses (comment lines kept): the frames the page has shown
 * when a step was still in flight at the click. All of it for `n` undefined. */
function firstPoses(tum, n) {
  if (n === undefined) return tum;
  let at = 0;
  for (let poses = 0; at < tum.length; ) {
    const end = tum.indexOf('\n', at);
    const next = end < 0 ? tum.length : end + 1;
    if (tum[at] !== '#') {
      if (poses === n) break;
      poses += 1;
    }
    at = next;
  }
  return tum.slice(0, at);
}

/** Drops the run (and the second one). */
function dropRun() {
  run?.run.renderer?.free();
  run?.run.free();
  run?.compare?.run.free();
  run = null;
}

/** Drops the runs and the tracks. */
function clear() {
  dropRun();
  data?.set?.free();
  data = null;
}
