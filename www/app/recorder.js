// The video of the run: a canvas that composes the robot's-eye view and the map view (top view)
// side by side, redrawn every animation frame while recording, streamed (canvas.captureStream)
// into a MediaRecorder as WebM; the file is saved when the recording stops. It draws what the
// views have drawn: no metric, nothing judged.

import { save } from '../views/files.js';

/** The video's frame rate (the composing canvas is redrawn each animation frame). */
const FPS = 30;
/** The video's height (px); the views are scaled to it. */
const HEIGHT = 480;

export class Recorder {
  /** `sources()`: the canvases to put side by side ([camera, map]); `name()`: the file's base
   * name; `onState(recording)`: the buttons follow. */
  constructor({ sources, name, onState }) {
    Object.assign(this, { sources, name, onState });
    this.recorder = null;
    this.canvas = null;
    this.raf = 0;
  }

  get recording() {
    return this.recorder !== null;
  }

  /** A WebM type this browser records, or '' (then MediaRecorder's default). */
  static mimeType() {
    if (typeof MediaRecorder === 'undefined') return null;
    for (const t of ['video/webm;codecs=vp9', 'video/webm;codecs=vp8', 'video/webm']) {
      if (MediaRecorder.isTypeSupported(t)) return t;
    }
    return '';
  }

  /** Starts recording; throws when the browser cannot. */
  start() {
    if (this.recording) return;
    const type = Recorder.mimeType();
    if (type === null || !HTMLCanvasElement.prototype.captureStream) throw new Error('this browser cannot record a canvas (no MediaRecorder or captureStream)');
    this.canvas = document.createElement('canvas');
    this.compose();
    const stream = this.canvas.captureStream(FPS);
    const chunks = [];
    const recorder = new MediaRecorder(stream, type ? { mimeType: type, videoBitsPerSecond: 4e6 } : {});
    recorder.ondataavailable = (e) => e.data.size > 0 && chunks.push(e.data);
    this.done = new Promise((resolve) => {
      recorder.onstop = () => {
        const blob = new Blob(chunks, { type: 'video/webm' });
        for (const track of stream.getTracks()) track.stop();
        resolve(blob);
      };
    });
    recorder.start(250);
    this.recorder = recorder;
    const loop = () => {
      this.compose();
      this.raf = requestAnimationFrame(loop);
    };
    this.raf = requestAnimationFrame(loop);
    this.onState(true);
  }

  /** Stops recording and saves the file; resolves to the Blob. */
  async stop() {
    if (!this.recording) return null;
    cancelAnimationFrame(this.raf);
    this.compose();
    const recorder = this.recorder;
    this.recorder = null;
    recorder.stop();
    const blob = await this.done;
    this.onState(false);
    save(`${this.name()}-run.webm`, blob);
    return blob;
  }

  /** Draws the views side by side, each scaled to HEIGHT, on the video's canvas. */
  compose() {
    const views = this.sources().filter((c) => c.width > 0 && c.height > 0);
    const widths = views.map((c) => Math.round((c.width * HEIGHT) / c.height));
    const width = Math.max(2, widths.reduce((a, b) => a + b, 0)) & ~1; // even, as encoders like
    if (this.canvas.width !== width || this.canvas.height !== HEIGHT) {
      this.canvas.width = width;
      this.canvas.height = HEIGHT;
    }
    const ctx = this.canvas.getContext('2d');
    ctx.fillStyle = '#fff';
    ctx.fillRect(0, 0, width, HEIGHT);
    let x = 0;
    views.forEach((c, i) => {
      ctx.drawImage(c, x, 0, widths[i], HEIGHT);
      x += widths[i];
    });
  }
}
