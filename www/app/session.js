// The live run's data: the source (an example scene, an uploaded scene, uploaded tracks, the
// Camera source's frames), its
// defaults, the current parameters, the comparison (compare.js: the filter parameters of a second
// run over the same tracks, or none) and the current run (a LiveRun, with the second run in it) —
// with the only methods that change them. A change of source, parameter or comparison re-runs
// from frame 0 in the source's Worker (both runs in the same one, over the same tracks).

import { runInput, isScene, hasTruth } from '../model/inputs.js';
import { defaultsFor, applyOverrides, applyFilterFields, toQuery, clone } from '../model/params.js';
import { LiveRun } from '../model/live-run.js';
import { formatCompare, runLabels } from '../model/compare.js';
import { Cancelled } from '../worker/worker-client.js';

/** A run that takes longer than this to start (ms; a big simulation, a busy Worker) shows in
 * the progress box, with Cancel. */
const SLOW_MS = 300;

/** The source of a built-in example scene (`room`, `corridor`), from the wasm's text. */
export function exampleSource(wasm, name) {
  const text = wasm.exampleScene(name);
  return { kind: 'example', key: name, name: `${name}.json`, text, file: JSON.parse(text) };
}

export class Session {
  /**
   * `workers`: the Workers; `tasks`: the progress box; `panel`: the ParamPanel; `sourceMenu`:
   * the source <select>. Hooks: `onRestart()` (a new run was made), `onStarted(live)` (it has
   * begun: draw its first, empty frame), `onFailed(live, message)` (it could not start),
   * `onCancel(client, why)` (Cancel of a slow start: the Worker must go).
   */
  constructor({ workers, tasks, panel, sourceMenu, onRestart, onStarted, onFailed, onCancel }) {
    Object.assign(this, { workers, tasks, panel, sourceMenu, onRestart, onStarted, onFailed, onCancel });
    this.source = null;
    this.defaults = null; // the source's defaults
    this.params = null; // the current parameters
    this.live = null; // the current LiveRun
    this.compare = null; // [{group, key, value}]: the second run's parameters (compare.js), or null
    this.runId = 0;
    this.sourceChanges = 0; // how many times the source was set (a fetch under way gives way to a newer one)
  }

  /** The key that names the source in the source menu and the URL: an example's or a bundled
   * source's own key (`room`, `V102`, `s3`), else the kind of upload (`scene-file`, `upload`). */
  get sourceKey() {
    const s = this.source;
    return s.kind === 'example' || s.bundled ? s.key : s.kind;
  }

  get hasTruth() {
    return hasTruth(this.source);
  }

  /**
   * Makes `source` current: its defaults, with `overrides` ([{group, key, value}]) and
   * `initFromTruth` applied, or the current parameters kept (`keepParams`); then re-runs.
   */
  setSource(source, { overrides = [], initFromTruth, keepParams = false, compare } = {}) {
    if (compare !== undefined) this.compare = compare?.length ? compare : null;
    const truth = hasTruth(source);
    const defaults = defaultsFor(source.file, { isScene: isScene(source), hasTruth: truth });
    if (source.initFromTruth && truth) defaults.initFromTruth = true; // a bundled track set's own default
    let params = keepParams && this.params ? keepCommon(this.params, defaults) : defaults;
    params = applyOverrides(params, overrides);
    if (initFromTruth !== undefined) params.initFromTruth = initFromTruth;
    if (!truth) params.initFromTruth = false;
    this.source = source;
    this.sourceChanges += 1;
    this.defaults = defaults;
    this.params = params;
    this.sourceMenu.value = this.sourceKey;
    this.renderPanel();
    this.restart();
  }

  /** A parameter edited in the panel (group "initFromTruth" for the checkbox). */
  setParam(group, key, value) {
    if (group === 'initFromTruth') this.params.initFromTruth = value;
    else this.params[group][key] = value;
    this.panel.mark(this.params, this.defaults);
    this.restart();
  }

  /** Compares with a second run (`overrides`, [{group, key, value}] of filter parameters), or
   * stops comparing (null). */
  setCompare(overrides) {
    this.compare = overrides?.length ? overrides : null;
    this.restart();
  }

  /** The two runs' labels (["standard EKF", "OC-EKF"]), or null when not comparing. */
  get compareLabels() {
    return this.compare ? runLabels(this.params, this.compare) : null;
  }

  /** Whether the current source can be compared (the Camera source's frames come once). */
  get comparable() {
    return this.source?.kind !== 'camera';
  }

  /** Back to the source's defaults. */
  resetParams() {
    this.params = clone(this.defaults);
    if (!this.hasTruth) this.params.initFromTruth = false;
    this.renderPanel();
    this.restart();
  }

  /** The fields of a `"filter"` section (an uploaded filter file) applied. */
  applyFilter(section) {
    this.params = applyFilterFields(this.params, section);
    this.renderPanel();
    this.restart();
  }

  renderPanel() {
    this.panel.render(this.params, this.defaults, { hasTruth: this.hasTruth });
  }

  /** The query string of the source and the parameters that differ from its defaults, with
   * `extra` pairs. */
  query(extra) {
    return toQuery(this.sourceKey, this.params, this.defaults, { ...extra, compare: formatCompare(this.compare) });
  }

  /** Re-runs from frame 0 with the current source and parameters. */
  restart() {
    this.runId += 1;
    const compare = this.compare && this.comparable ? this.compare : null;
    const live = new LiveRun(this.runId, this.workers.clientFor(this.source), runInput(this.source, this.params), {
      compareInput: compare ? runInput(this.source, applyOverrides(this.params, compare)) : null,
      labels: compare ? runLabels(this.params, compare) : null,
    });
    this.live = live;
    this.onRestart();
    this.start(live);
  }

  /** Simulates (scenes) and starts `live` in its Worker. */
  async start(live) {
    const client = live.client;
    const sourceName = this.source.name;
    let task = null; // shown if the start is slow
    const slow = setTimeout(() => {
      if (live !== this.live || live.ready) return;
      const what = live.input.sceneJson ? `the simulation of ${sourceName}` : `the start of the filter on ${live.input.tracksName}`;
      task = this.tasks.begin({ phase: 'starting', label: `${what}…`, cancellable: true, cancel: () => this.onCancel(client, `${what} was cancelled`) });
    }, SLOW_MS);
    try {
      if (!client || client.dead) throw new Error(`the tracks are gone${client?.dead ? ` (${client.dead.message})` : ''}; upload them again`);
      const { sceneJson, camera, ...input } = live.input;
      // The second run: the same tracks (simulated once, above), its own filter parameters.
      let compareInput;
      if (live.compare) {
        compareInput = { ...live.compare.input };
        delete compareInput.sceneJson;
        delete compareInput.camera;
      }
      if (sceneJson) await client.request('simulate', { sceneJson, name: sourceName });
      if (live !== this.live) return;
      // The Camera source's frames come from the page (app/camera.js), tracked in the Worker.
      const started = this.source.kind === 'camera'
        ? await client.request('cameraStart', { runId: live.id, input, ...this.source.size, feed: this.source.feed })
        : await client.request('start', { runId: live.id, input, compareInput });
      if (live !== this.live) return;
      live.begin(started);
      this.onStarted(live);
    } catch (e) {
      if (live !== this.live || e instanceof Cancelled) return;
      live.fail(e.message);
      this.onFailed(live, e.message);
    } finally {
      clearTimeout(slow);
      task?.end();
    }
  }
}

/** The current parameters for a source with `defaults`: the groups that both have. */
function keepCommon(params, defaults) {
  const p = clone(params);
  for (const group of Object.keys(defaults)) if ((p[group] === null) !== (defaults[group] === null)) p[group] = clone(defaults[group]);
  return p;
}
