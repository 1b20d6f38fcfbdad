// The download buttons: the tracks, the truth, the estimated trajectory, the map and the report
// are made in the run's Worker (by the wasm: the CLI's files, byte for byte); the PNG of the
// views and the plots, and the WebM video of the views (app/recorder.js), here.

import { $ } from '../views/dom.js';
import { save, composeViews } from '../views/files.js';
import { Cancelled } from '../worker/worker-client.js';
import { Recorder } from './recorder.js';

export class Downloads {
  /** `session`: the live run's Session; `tasks`: the progress box; `view`: the LiveView (for the
   * PNG); `onCancel(client, why)`: Cancel of the report (its Worker must go). */
  constructor({ session, tasks, view, onCancel }) {
    Object.assign(this, { session, tasks, view, onCancel });
  }

  /** The truth's button is off for a run without the truth. */
  update(live) {
    if (!live || live.failure) return;
    $('dl-truth').disabled = live.ready && !live.hasTruth;
  }

  wire() {
    const on = (id, fn) => $(id).addEventListener('click', () => this.guarded(fn));
    this.recorder = new Recorder({
      sources: () => [this.view.elements.camera, this.view.elements.top],
      name: () => this.base(),
      onState: (recording) => {
        $('rec-start').disabled = recording;
        $('rec-stop').disabled = !recording;
        $('rec-state').dataset.state = recording ? 'recording' : 'idle';
        $('rec-state').textContent = recording ? '● recording' : '';
      },
    });
    on('rec-start', () => this.recorder.start());
    $('rec-stop').addEventListener('click', () => {
      this.recorder.stop().catch((e) => {
        $('download-msg').textContent = e.message;
        $('download-msg').className = 'msg error';
      });
    });
    on('dl-tracks', (live) => this.fromWorker(live, 'tracks', live.input.tracksName));
    on('dl-truth', (live) => live.hasTruth && this.fromWorker(live, 'truth', `${this.base()}-truth.tum`));
    on('dl-trajectory', (live) => this.fromWorker(live, 'trajectory', `${this.base()}-estimate.tum`, { upTo: live.index }));
    on('dl-map', (live) => this.fromWorker(live, 'map', `${this.base()}-map.txt`));
    on('dl-report', (live) => this.report(live));
    on('dl-png', async (live) => {
      const e = live.latest;
      const caption = `monoslam · ${this.session.source.name} · frame ${e ? e.frame : '—'} (${live.index}${Number.isFinite(live.total) ? ` of ${live.total}` : ''})`;
      const { left, right, below, plots } = this.view.canvases();
      save(`${this.base()}-views.png`, await composeViews(caption, left, right, plots, below));
    });
  }

  /** The files' names: the tracks' without their extension. */
  base() {
    return (this.session.live?.input.tracksName ?? 'run').replace(/\.[^.]*$/, '');
  }

  /** Runs `fn(live)` for a started run; its error goes next to the buttons. */
  guarded(fn) {
    const msg = $('download-msg');
    msg.textContent = '';
    msg.className = 'msg';
    const live = this.session.live;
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
  }

  /** A file the Worker makes (it holds the tracks and the run). */
  async fromWorker(live, what, name, extra = {}, onProgress) {
    const { blob } = await live.client.request('export', { what, ...extra }, { onProgress });
    save(name, blob);
  }

  /** The report: the whole run again, in the Worker (long for a long file), with progress and
   * Cancel. */
  async report(live) {
    const task = this.tasks.begin({
      phase: 'report', done: 0, total: Number.isFinite(live.total) ? live.total : live.index, cancellable: true, memory: live.client.memory,
      label: `computing the report over ${Number.isFinite(live.total) ? live.total : live.index} frames…`,
      cancel: () => this.onCancel(live.client, 'the report was cancelled'),
    });
    const onProgress = (p) => task.update({ done: p.done, memory: p.memory, label: `computing the report: ${p.done} of ${p.total} frames` });
    try {
      await this.fromWorker(live, 'report', `${this.base()}-report.json`, {}, onProgress);
    } finally {
      task.end();
    }
  }
}
