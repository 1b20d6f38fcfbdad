// The live run's Workers (worker.js, through worker-client.js):
// - `scenes` simulates the scenes (examples, an uploaded scene) and runs them;
// - `tracks` holds an uploaded track file (a TrackSet in its wasm memory) and runs it;
// - `camera` tracks and filters the Camera source's frames (made when first needed);
// - `loading` reads a new upload; only when that succeeds does it replace the Worker of its kind,
//   so that Cancel (terminating it) leaves the previous run as it was.

import { WorkerClient, Cancelled } from '../worker/worker-client.js';
import { megabytes, memoryText } from '../views/progress.js';

export class Workers {
  /** `tasks`: the progress box's Tasks (a load shows its progress there, with Cancel). */
  constructor(tasks) {
    this.tasks = tasks;
    this.scenes = new WorkerClient();
    this.tracks = null;
    this.camera = null;
    this.loading = null;
  }

  /** The Worker that runs `source`: the tracks Worker for uploaded tracks, else the scenes one
   * (made afresh if it is gone). */
  clientFor(source) {
    if (source.kind === 'upload') return this.tracks;
    if (source.kind === 'camera') {
      if (!this.camera || this.camera.dead) this.camera = new WorkerClient();
      return this.camera;
    }
    if (!this.scenes || this.scenes.dead) this.scenes = new WorkerClient();
    return this.scenes;
  }

  /**
   * Loads an upload into a fresh Worker with `request` (parse or simulate), showing its progress;
   * resolves to {client, reply}. `then(client, reply)`, if given, makes further requests of that
   * Worker under the same progress box and Cancel, and its result is the reply (a camera path:
   * its scene, then the simulation). Cancel terminates that Worker: nothing else changes. A load
   * already under way is cancelled first. The caller adopts the client (useForScenes,
   * useForTracks).
   */
  async load(file, phase, request, payload, then = null) {
    this.loading?.terminate(`replaced by ${file.name}`);
    const client = new WorkerClient();
    this.loading = client;
    const task = this.tasks.begin({
      phase, done: 0, total: phase === 'reading' ? file.size : null, cancellable: true, memory: 0,
      label: `${phase} ${file.name}…`,
      cancel: () => client.terminate('cancelled; the previous run goes on'),
    });
    const onProgress = (p) => task.update({
      done: p.done, memory: p.memory,
      label: `reading ${file.name}: ${megabytes(p.done, p.total)}, ${p.lines.toLocaleString('en')} lines · worker memory ${memoryText(p.memory)}`,
    });
    try {
      let reply = await client.request(request, payload, { onProgress });
      if (then) reply = await then(client, reply);
      return { client, reply };
    } catch (e) {
      client.terminate();
      throw e instanceof Cancelled ? new Error(`${file.name}: ${e.message}`) : e;
    } finally {
      if (this.loading === client) this.loading = null;
      task.end();
    }
  }

  /** `client` (a loaded scene) becomes the scenes Worker. */
  useForScenes(client) {
    this.scenes?.terminate('replaced');
    this.scenes = client;
  }

  /** `client` (read tracks) becomes the tracks Worker. */
  useForTracks(client) {
    this.tracks?.terminate('replaced');
    this.tracks = client;
  }

  /** Terminates `client`, a Worker that holds a run (Cancel of a long simulation, of a report).
   * Returns which it was: 'tracks' (gone: its tracks must be uploaded again), 'scenes' (a fresh
   * one replaces it) or null. */
  stop(client, why) {
    client.terminate(why);
    if (client === this.tracks) {
      this.tracks = null;
      return 'tracks';
    }
    if (client === this.camera) {
      this.camera = null;
      return 'camera';
    }
    if (client === this.scenes) {
      this.scenes = new WorkerClient();
      return 'scenes';
    }
    return null;
  }
}
