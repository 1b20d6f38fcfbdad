// The upload panel: a scene file (simulated in a fresh Worker first), a camera path (TUM: made
// into a scene there by the wasm, as `monoslam scene --trajectory` does, then simulated like an
// uploaded scene), a track file (read in chunks in a fresh Worker, where it stays), a config, a
// truth, a filter file. Each message goes next to its input, as text, and a line above the track
// inputs says what is still needed (after a track file: a config, with the bundled cameras
// offered). The bundled track sets (model/bundles.js: the s3 tracks, the sample) are loaded into the
// same slots, as if uploaded. A link made from uploaded files waits here (`pending`) for the
// upload of its kind, whose run then gets the link's parameters; the inputs say which files it
// was made from. "Suggest settings" runs the wasm's `monoslam tune` over the uploaded tracks in
// their Worker and applies its suggestion to the panel.

import { $, hide, enableSource, disableSource } from '../views/dom.js';
import { runInput } from '../model/inputs.js';
import { defaultsFor, applyOverrides, FILTER_DEFAULTS } from '../model/params.js';
import { Cancelled } from '../worker/worker-client.js';
import { memoryText } from '../views/progress.js';
import { readText, parseJson, checkSize } from '../views/files.js';
import { TRACK_SETS, CAMERAS, baseName, fetchText, fetchAsFile } from '../model/bundles.js';

export class Uploads {
  /** `wasm`: this thread's module (it checks small uploads); `session`, `workers`, `playback`;
   * `tasks`: the progress box; `onCancel(client, why)`: Cancel of the suggestion (its Worker
   * must go). */
  constructor({ wasm, session, workers, playback, tasks, onCancel }) {
    Object.assign(this, { wasm, session, workers, playback, tasks, onCancel });
    this.tuning = null; // the client of the suggestion under way
    this.files = { tracks: null, config: null, truth: null, scene: null };
    this.pending = null; // the parsed query of a link made from uploaded files (params.js fromQuery)
  }

  /** Whether the uploaded tracks can run (they and a config are in). */
  get ready() {
    return Boolean(this.files.tracks && this.files.config);
  }

  /** The source of the uploaded tracks, config and truth: a bundled track set's key (`bundled`
   * true, so that the URL names it: `?source=s3`) when they are exactly its files, else
   * "upload". */
  source() {
    const { tracks, config, truth } = this.files;
    const key = Object.keys(TRACK_SETS).find((k) => {
      const set = TRACK_SETS[k];
      return tracks.bundled === set.tracks && config.bundled === set.config && (truth?.bundled ?? null) === set.truth;
    });
    const set = TRACK_SETS[key];
    // With a truth the run starts from it, as the bundled sample does: the same files give the
    // same run whether uploaded by hand or by "Run the samples" (the box unticks to start from rest).
    return { kind: 'upload', key: key ?? 'upload', bundled: Boolean(key), initFromTruth: set?.initFromTruth ?? Boolean(truth), up: set?.up, name: tracks.name, tracks, config, truth, file: config.file };
  }

  /** The uploaded scene's source, or null. */
  get scene() {
    return this.files.scene;
  }

  /** The tracks' Worker is gone (Cancel): they must be uploaded again. */
  forgetTracks(why) {
    this.files.tracks = null;
    disableSource('upload', 'uploaded tracks');
    const msg = $('upload-tracks-msg');
    msg.textContent = `${why}: upload the track file again to run it`;
    msg.className = 'msg error';
    this.guide();
  }

  /** The parameters of a link made from uploaded files, once, for the upload of that kind
   * (`consume` false: only look). */
  takePending(kind, consume = true) {
    const q = this.pending;
    if (!q || q.source !== kind) return {};
    if (consume) {
      this.pending = null;
      hide($('notice'));
      this.guide();
    }
    return { overrides: q.overrides, initFromTruth: q.initFromTruth };
  }

  /** "Suggest settings" is on for uploaded tracks only (a hint says so otherwise). */
  updateSuggest() {
    const on = this.session.source?.kind === 'upload' && Boolean(this.workers.tracks) && !this.tuning;
    $('suggest').disabled = !on;
    $('suggest-hint').hidden = this.session.source?.kind === 'upload';
  }

  /** `monoslam tune` over the uploaded tracks, in their Worker, with the panel's filter as the
   * starting point: its progress in the box (Cancel terminates the Worker, as the report's
   * does), then one line, and the suggestion applied to the panel when a candidate passed. */
  async suggest() {
    const { session } = this;
    const source = session.source;
    const client = this.workers.tracks;
    if (source?.kind !== 'upload' || !client || this.tuning) return;
    const msg = $('suggest-msg');
    const input = runInput(source, session.params);
    this.tuning = client;
    this.updateSuggest();
    msg.className = 'msg';
    msg.textContent = `searching for settings for ${source.tracks.name}…`;
    const task = this.tasks.begin({
      phase: 'tuning', done: 0, total: null, cancellable: true, memory: client.memory,
      label: `suggesting settings for ${source.tracks.name}…`,
      cancel: () => this.onCancel(client, 'the suggestion of settings was cancelled'),
    });
    const onProgress = (p) => task.update({
      done: p.done, total: p.total, memory: p.memory,
      label: `suggesting settings for ${source.tracks.name}: filter run ${p.done} of ${p.total} · worker memory ${memoryText(p.memory)}`,
    });
    try {
      const { tuning } = await client.request('tune', { configJson: input.configJson, filterJson: input.filterJson }, { onProgress });
      const c = tuning.candidates[tuning.chosen];
      const nis = c.meanNis == null ? 'no NIS' : `mean NIS/dof ${c.meanNis.toFixed(2)}`;
      const line = `suggested: σ_a = σ_α = ${c.accelStd}, pixel_std = ${c.pixelStd} px (${nis}, ${(100 * c.rejectedShare).toFixed(1)} % rejected)`;
      msg.dataset.admissible = String(tuning.admissible);
      msg.dataset.accelStd = String(c.accelStd);
      msg.dataset.pixelStd = String(c.pixelStd);
      if (!tuning.admissible) {
        msg.textContent = `${line} — no candidate passed; the least bad one is shown, not applied`;
        msg.className = 'msg error';
        return;
      }
      const stale = session.source !== source;
      msg.textContent = `${line} — ${stale ? 'not applied: the source changed meanwhile' : 'applied'}`;
      msg.className = 'msg ok';
      if (stale) return;
      // The suggestion is the panel's filter with these three changed: only they are applied, so
      // that an edit made meanwhile stays.
      const f = tuning.filter;
      session.applyFilter({ linear_accel_std: f.linear_accel_std, angular_accel_std: f.angular_accel_std, pixel_std: f.pixel_std });
      this.playback.play();
    } catch (e) {
      if (e instanceof Cancelled) {
        msg.textContent = 'cancelled';
        msg.className = 'msg';
        return;
      }
      msg.textContent = e.message;
      msg.className = 'msg error';
    } finally {
      this.tuning = null;
      task.end();
      this.updateSuggest();
    }
  }

  wire() {
    const { wasm, session, workers } = this;
    $('suggest').addEventListener('click', () => this.suggest());
    onFile($('upload-scene'), async (file) => {
      const name = file.name;
      const text = await readText(file, 'scene');
      const json = parseJson(text, name);
      wasm.parseConfig(text, name); // camera and filter, with the key in the message
      const source = { kind: 'scene-file', key: 'scene-file', name, text, file: json };
      // Simulated in a fresh Worker first: a scene that does not simulate leaves the page as it was.
      const pending = this.takePending('scene-file', false);
      const params = applyOverrides(defaultsFor(json, { isScene: true, hasTruth: true }), pending.overrides ?? []);
      const { client } = await workers.load(file, 'simulating', 'simulate', { sceneJson: runInput(source, params).sceneJson, name });
      workers.useForScenes(client);
      this.files.scene = source;
      enableSource('scene-file', `uploaded scene: ${name}`);
      this.takePending('scene-file');
      session.setSource(source, pending);
      this.playback.play();
      return `${name}: scene with camera ${json.camera.width}×${json.camera.height}; simulated and running`;
    });
    onFile($('upload-path'), async (file) => {
      const name = file.name;
      const tum = await readText(file, 'camera path');
      // The camera the current run uses (the panel's), or the library's default.
      const current = session.source && session.params ? { ...session.source.file.camera, ...session.params.camera } : null;
      const cameraJson = current ? JSON.stringify(current) : null;
      const sceneName = `${name.replace(/\.(tum|txt)$/i, '')}-scene.json`;
      let source = null;
      const pending = this.takePending('scene-file', false);
      // Made into a scene and simulated in a fresh Worker: a path that does not become a scene
      // leaves the page as it was.
      const { client, reply: made } = await workers.load(file, 'simulating', 'trajectoryScene', { tum, name, cameraJson, options: {} }, async (c, r) => {
        const json = parseJson(r.scene, sceneName);
        source = { kind: 'scene-file', key: 'scene-file', name: sceneName, text: r.scene, file: json, upload: name };
        const params = applyOverrides(defaultsFor(json, { isScene: true, hasTruth: true }), pending.overrides ?? []);
        await c.request('simulate', { sceneJson: runInput(source, params).sceneJson, name: sceneName });
        return r;
      });
      workers.useForScenes(client);
      this.files.scene = source;
      enableSource('scene-file', `uploaded camera path: ${name}`);
      this.takePending('scene-file');
      session.setSource(source, pending);
      this.playback.play();
      const irregular = made.irregularSteps > 0
        ? `; ${made.irregularSteps} irregular time step${made.irregularSteps === 1 ? '' : 's'} (dropped or doubled frames: the scene assumes a constant rate, so the motion jumps there)`
        : '';
      return `${name}: ${made.frames} frames at ${round(made.fps)} fps, ${made.points} points, ${made.medianVisible} seen in the median frame (camera ${current ? `${current.width}×${current.height}, fx ${round(current.fx)}` : 'default'})${irregular}; simulated and running`;
    });
    onFile($('upload-tracks'), async (file) => {
      const text = await this.loadTracks(file);
      this.startIfReady();
      return text;
    });
    onFile($('upload-config'), async (file) => {
      const text = await this.loadConfig(file.name, await readText(file, 'config'));
      this.startIfReady();
      return text;
    });
    onFile($('upload-truth'), async (file) => {
      const text = await this.loadTruth(file.name, await readText(file, 'truth'));
      // A truth just arrived: start from it (the box was off and disabled without one), unless
      // a link made from uploads says otherwise.
      const pending = this.takePending('upload', false);
      if (session.source.kind === 'upload') session.setSource(this.source(), { keepParams: true, initFromTruth: pending.initFromTruth ?? true });
      else this.startIfReady();
      return text;
    });
    for (const [i, camera] of CAMERAS.entries()) {
      $(`use-camera-${i}`).addEventListener('click', () => this.useCamera(camera));
    }
    onFile($('upload-filter'), async (file) => {
      const name = file.name;
      const text = await readText(file, 'filter');
      let filter = parseJson(text, name);
      if (typeof filter !== 'object' || filter === null || Array.isArray(filter)) throw new Error(`${name}: expected a JSON object of filter fields`);
      if (Object.keys(filter).length === 1 && filter.filter && typeof filter.filter === 'object') filter = filter.filter; // {"filter": {…}}
      // Validated by the wasm config parser, so that the message names the key.
      wasm.parseConfig(JSON.stringify({ camera: session.source.file.camera, filter }), name);
      session.applyFilter(filter);
      return `${name}: applied ${Object.keys(filter).join(', ') || 'nothing'}`;
    });
  }

  /** Reads a track file (a File) in a fresh Worker, which becomes the tracks Worker; `bundled`:
   * the path it was fetched from. Resolves to the message for its input. */
  async loadTracks(file, bundled = null) {
    // Read in chunks in a fresh Worker, where the tracks stay; never whole into this thread.
    checkSize(file, 'tracks');
    const { client, reply } = await this.workers.load(file, 'reading', 'parse', { file, name: file.name });
    this.workers.useForTracks(client);
    this.files.tracks = { name: file.name, file, stats: reply.stats, bundled };
    this.guide();
    const s = reply.stats;
    return `${file.name}${bundled ? ` (bundled: ${bundled})` : ''}: ${s.frames} frames (${s.firstFrame}…${s.lastFrame}), ${s.observations} observations of ${s.features} features; read in ${reply.seconds.toFixed(1)} s`;
  }

  /** Takes a config (or scene) file's text; resolves to the message for its input. */
  async loadConfig(name, text, bundled = null) {
    const json = parseJson(text, name);
    const c = this.wasm.parseConfig(text, name);
    this.files.config = { name, text, file: json, bundled };
    this.guide();
    const distortion = json.camera.distortion?.model ?? 'none';
    return `${name}${bundled ? ` (bundled: ${bundled})` : ''}: camera ${c.camera.width}×${c.camera.height}, fx ${round(c.camera.fx)}, fy ${round(c.camera.fy)}, distortion ${distortion}; ${c.fps} fps`;
  }

  /** Takes a truth (TUM) at the config's frame rate; resolves to the message for its input. */
  async loadTruth(name, text, bundled = null) {
    const config = this.files.config;
    const fps = config ? this.wasm.parseConfig(config.text, config.name).fps : FILTER_DEFAULTS.fps;
    const poses = this.wasm.parseTruth(text, fps, name);
    this.files.truth = { name, text, bundled };
    this.guide();
    return `${name}${bundled ? ` (bundled: ${bundled})` : ''}: ${poses.length} poses (frames ${poses[0]?.frame ?? '—'}…${poses[poses.length - 1]?.frame ?? '—'} at ${fps} fps)`;
  }

  /**
   * Loads the bundled track set `key` (bundles.js TRACK_SETS) into the slots, as if its files
   * were uploaded (each message next to its input): the config and truth first, then the tracks
   * in their Worker. Resolves to its source; the caller runs it (with a link's parameters).
   */
  async loadTrackSet(key) {
    const set = TRACK_SETS[key];
    const show = (id, text, ok = true) => {
      const msg = $(`${id}-msg`);
      msg.textContent = text;
      msg.className = ok ? 'msg ok' : 'msg error';
    };
    const [configText, truthText, tracksFile] = await Promise.all([
      fetchText(set.config), set.truth ? fetchText(set.truth) : null, fetchAsFile(set.tracks),
    ]);
    const configMsg = await this.loadConfig(baseName(set.config), configText, set.config);
    show('upload-config', configMsg);
    if (set.truth) show('upload-truth', await this.loadTruth(baseName(set.truth), truthText, set.truth));
    else this.files.truth = null;
    show('upload-tracks', `reading ${tracksFile.name}…`);
    try {
      show('upload-tracks', await this.loadTracks(tracksFile, set.tracks));
    } catch (e) {
      show('upload-tracks', e.message, false);
      throw e;
    }
    return this.source();
  }

  /** A bundled camera (bundles.js CAMERAS) as the config: fetched, wrapped as {"camera": …} when
   * the file is a camera alone, then run with the tracks if they are in. */
  async useCamera(camera) {
    const msg = $('upload-config-msg');
    msg.className = 'msg';
    msg.textContent = `fetching ${camera.path}…`;
    try {
      let text = await fetchText(camera.path);
      if (camera.bare) text = JSON.stringify({ camera: parseJson(text, baseName(camera.path)) });
      msg.textContent = await this.loadConfig(baseName(camera.path), text, camera.path);
      msg.className = 'msg ok';
      this.startIfReady();
    } catch (e) {
      msg.textContent = e.message;
      msg.className = 'msg error';
    }
  }

  /**
   * The line above the track inputs: what the uploaded tracks still need (data-need: "tracks",
   * "config", "both" or "none"), and the bundled cameras, offered once a track file is in (first
   * as the config it still needs, then to try another). A link made from uploaded files names the ones it was made from.
   */
  guide() {
    const { tracks, config, truth } = this.files;
    const el = $('upload-next');
    const expected = this.pending?.source === 'upload' ? linkFiles(this.pending) : null;
    let need;
    let text;
    if (tracks && config) {
      need = 'none';
      text = `Running ${tracks.name} with ${config.name}${truth ? ` and ${truth.name}` : ''}. Optional: ${truth ? '' : 'a truth (TUM) for the error and NEES plots, '}a filter file, or Suggest settings. Another camera:`;
    } else if (tracks) {
      need = 'config';
      text = `${tracks.name} is in. Now a config: the camera intrinsics (JSON: {"camera": {"width", "height", "fx", "fy", "cx", "cy"}}, optionally "distortion" and a "filter" section)${expected?.config ? ` — this link was made with ${expected.config}` : ''}. Upload it below, or use a bundled camera:`;
    } else if (config) {
      need = 'tracks';
      text = `${config.name} is in. Now a track file (one "frame feature dim value" per line, dim 0 = u, 1 = v)${expected?.tracks ? ` — this link was made with ${expected.tracks}` : ''}.`;
    } else {
      need = 'both';
      text = expected
        ? `This link was made from ${describeLinkFiles(expected)}: upload them again below and the link's parameters will be applied.`
        : 'To run your own tracks: a track file and a config (the camera intrinsics); then, optionally, a truth (TUM) and a filter file. No files at hand? Try the samples above.';
    }
    el.textContent = text;
    el.dataset.need = need;
    $('bundled-cameras').hidden = !tracks; // offered once a track file is in (another may be tried after)
  }

  /** A link made from uploaded files (`q`, parsed): kept until that kind of upload comes, and
   * each input says which file the link was made from. */
  expect(q) {
    this.pending = q;
    const files = linkFiles(q);
    const say = (id, name, what) => {
      if (!name) return;
      const msg = $(`${id}-msg`);
      const bundled = CAMERAS.find((c) => baseName(c.path) === name);
      msg.textContent = `this link was made with the ${what} ${name}: upload it again${bundled ? ` (or use the bundled ${bundled.label})` : ''}`;
      msg.className = 'msg expected';
    };
    if (q.source === 'upload') {
      say('upload-tracks', files.tracks, 'track file');
      say('upload-config', files.config, 'config');
      say('upload-truth', files.truth, 'truth');
    } else {
      say(files.path ? 'upload-path' : 'upload-scene', files.path ?? files.scene, files.path ? 'camera path' : 'scene');
    }
    this.guide();
  }

  /** Runs the uploaded tracks once they and a config are in (keeping the parameters when they
   * already run). */
  startIfReady() {
    if (!this.ready) return;
    enableSource('upload', `uploaded tracks: ${this.files.tracks.name}`);
    const keep = this.session.source?.kind === 'upload';
    const pending = this.takePending('upload');
    this.session.setSource(this.source(), keep ? { keepParams: true } : pending);
    this.playback.play();
  }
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

function round(x) {
  return Math.round(x * 100) / 100;
}

/** The files a link made from uploads names (its `files` pair: the track file, the config and
 * the truth, in that order, for uploaded tracks; the scene or the camera path otherwise). */
export function linkFiles(q) {
  const names = (q.extra.files ?? '').split(',').filter(Boolean);
  if (q.source === 'upload') return { tracks: names[0] ?? null, config: names[1] ?? null, truth: names[2] ?? null };
  const name = names[0] ?? null;
  return name && !/\.json$/i.test(name) ? { path: name } : { scene: name };
}

/** "the track file a.txt, the config b.json and the truth c.tum" (or the scene, the camera path). */
export function describeLinkFiles(files) {
  const parts = [
    files.tracks && `the track file ${files.tracks}`, files.config && `the config ${files.config}`, files.truth && `the truth ${files.truth}`,
    files.scene && `the scene file ${files.scene}`, files.path && `the camera path ${files.path}`,
  ].filter(Boolean);
  if (parts.length === 0) return 'uploaded files (their names are not in the link)';
  return parts.length === 1 ? parts[0] : `${parts.slice(0, -1).join(', ')} and ${parts.at(-1)}`;
}
