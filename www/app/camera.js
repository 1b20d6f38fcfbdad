// The Camera source: the user's own frames — image files, a video file, or the webcam — decoded
// in the page, tracked in a Worker by the wasm Tracker and filtered there as they come
// (worker.js `cameraStart`, `cameraFrame`; engine.js CameraRun). The robot's-eye view shows each
// frame under its tracks and the filter's predictions. Intrinsics come from an uploaded
// camera.json or, for an uncalibrated camera, from a field-of-view guess, said on screen. Frames
// the Worker could not take in time (a video, the webcam) are skipped and counted; the tracker's
// and the filter's times are shown.

import { $, setText, showRunError, enableSource } from '../views/dom.js';
import { wasm } from '../worker/wasm-loader.js';

/** The horizontal field of view assumed for an uncalibrated camera (degrees). */
export const DEFAULT_FOV_DEG = 60;
/** Frames wider than this (px) are scaled down to it when no camera.json fixes their size (a
 * webcam's HD frames): the tracker's cost grows with the pixels. */
export const MAX_GUESSED_WIDTH = 640;
/** The frames of the s3 drive that come with the page (data/s3/frames/00000.jpg …). */
export const S3_FRAMES = 12;

/** The pinhole intrinsics of a `width` × `height` camera with a horizontal field of view of
 * `fovDeg` degrees: f = (width / 2) / tan(fov / 2), the centre in the middle, no distortion. */
export function intrinsicsFromFov(width, height, fovDeg) {
  const f = width / 2 / Math.tan((fovDeg * Math.PI) / 360);
  return { width, height, fx: f, fy: f, cx: width / 2, cy: height / 2 };
}

/** The frames' size: a camera.json's own (the frames must have its aspect ratio; they are
 * scaled to it), else the frames' scaled to at most MAX_GUESSED_WIDTH wide. Throws a message,
 * the library's (`checkFrameSize`) for frames the tracker does not take. */
export function frameSize(width, height, camera) {
  if (!(width > 0 && height > 0)) throw new Error(`the frames have no size (${width}×${height})`);
  wasm.checkFrameSize(width, height);
  if (camera) {
    if (Math.abs(width / height - camera.width / camera.height) > 0.01) {
      throw new Error(`the frames are ${width}×${height} px, but the camera file is for ${camera.width}×${camera.height} (another aspect ratio)`);
    }
    return { width: camera.width, height: camera.height };
  }
  const scale = Math.min(1, MAX_GUESSED_WIDTH / width);
  return { width: Math.round(width * scale), height: Math.round(height * scale) };
}

export class CameraInput {
  /** `session`: the Session; `playback`: the Playback; `view`: the LiveView (for the frame under
   * the tracks); `onError(message)`. */
  constructor({ session, playback, view, onError }) {
    Object.assign(this, { session, playback, view, onError });
    this.cameraFile = null; // {name, file: the parsed camera.json}
    this.input = null; // {kind: 'images', files} | {kind: 'video', file} | {kind: 'webcam', stream}
    this.video = null; // the <video> that plays a video file or the webcam
    this.gen = 0; // the current feeding loop (a restart begins a new one)
    this.canvas = null;
    this.stats = null;
  }

  wire() {
    $('camera-images').addEventListener('change', (ev) => this.useImages([...ev.target.files]));
    $('camera-video').addEventListener('change', (ev) => ev.target.files[0] && this.useVideo(ev.target.files[0]));
    $('camera-webcam').addEventListener('click', () => this.useWebcam());
    $('camera-stop').addEventListener('click', () => this.stop('stopped'));
    $('camera-config').addEventListener('change', (ev) => ev.target.files[0] && this.useCameraFile(ev.target.files[0]));
    $('camera-fov').addEventListener('change', () => this.input && this.setSource());
    $('camera-sample').addEventListener('click', () => this.useSample());
  }

  /** The bundled frames (data/s3/frames: the first S3_FRAMES of the s3 drive) and their
   * camera.json, fetched from the page's server and used as if chosen. */
  async useSample() {
    try {
      const get = async (name) => {
        const r = await fetch(`data/s3/${name}`);
        if (!r.ok) throw new Error(`data/s3/${name}: HTTP ${r.status}`);
        return new File([await r.blob()], name.split('/').pop());
      };
      const names = Array.from({ length: S3_FRAMES }, (_, i) => `frames/${String(i).padStart(5, '0')}.jpg`);
      const [config, ...frames] = await Promise.all([get('camera.json'), ...names.map(get)]);
      await this.useCameraFile(config, { apply: false });
      await this.useImages(frames);
    } catch (e) {
      this.fail(`the s3 frames: ${e.message}`);
    }
  }

  /** An uploaded camera.json (a config: its camera, and its filter and tracker if it has them). */
  async useCameraFile(file, { apply = true } = {}) {
    const msg = $('camera-config-msg');
    try {
      if (file.size > 1 << 20) throw new Error('larger than 1 MB');
      const parsed = JSON.parse(await file.text());
      const c = parsed?.camera;
      if (!c || !(c.width > 0) || !(c.height > 0) || !(c.fx > 0) || !(c.fy > 0)) throw new Error('no "camera" with width, height, fx, fy, cx, cy');
      this.cameraFile = { name: file.name, file: parsed };
      setText(msg, `${file.name}: ${c.width}×${c.height}, fx ${c.fx.toFixed(1)} px${c.distortion ? `, ${c.distortion.model} distortion` : ''}`);
      msg.dataset.state = 'ok';
      if (apply && this.input) this.setSource();
    } catch (e) {
      this.cameraFile = null;
      setText(msg, `${file.name}: ${e.message}`);
      msg.dataset.state = 'error';
    }
  }

  /** Image files: the frames, in the order of their names (as `monoslam track` takes a folder). */
  async useImages(files) {
    if (!files.length) return;
    this.stopStream();
    // By code unit, as `monoslam track` sorts a folder's names (frame10 before frame2: pad them).
    files.sort((a, b) => (a.name < b.name ? -1 : a.name > b.name ? 1 : 0));
    try {
      const first = await decode(files[0]);
      this.natural = { width: first.width, height: first.height };
      first.close();
      this.input = { kind: 'images', files, label: `${files.length} image${files.length === 1 ? '' : 's'} (${files[0].name} …)` };
      this.setSource();
    } catch (e) {
      this.fail(e.message);
    }
  }

  async useVideo(file) {
    this.stopStream();
    const video = this.videoElement();
    video.srcObject = null;
    video.src = URL.createObjectURL(file);
    video.loop = false;
    try {
      await loaded(video, file.name);
      this.natural = { width: video.videoWidth, height: video.videoHeight };
      this.input = { kind: 'video', file, label: `video ${file.name}` };
      this.setSource();
    } catch (e) {
      this.fail(e.message);
    }
  }

  async useWebcam() {
    if (!navigator.mediaDevices?.getUserMedia) {
      this.fail('this browser gives no camera to a page (navigator.mediaDevices is missing: the page must be served from localhost or https)');
      return;
    }
    this.stopStream();
    try {
      const stream = await navigator.mediaDevices.getUserMedia({ video: { width: { ideal: 640 }, height: { ideal: 480 } }, audio: false });
      const video = this.videoElement();
      video.src = '';
      video.srcObject = stream;
      await loaded(video, 'the webcam');
      await video.play();
      this.natural = { width: video.videoWidth, height: video.videoHeight };
      this.input = { kind: 'webcam', stream, label: 'webcam' };
      $('camera-stop').disabled = false;
      this.setSource();
    } catch (e) {
      this.fail(`the webcam: ${e.name === 'NotAllowedError' ? 'the browser was not allowed to use it' : e.message}`);
    }
  }

  /** The run's source, from the input and the intrinsics (camera.json, else the FOV guess). */
  setSource() {
    const camera = this.cameraFile?.file.camera ?? null;
    let size;
    try {
      size = frameSize(this.natural.width, this.natural.height, camera);
    } catch (e) {
      this.fail(e.message);
      return;
    }
    const fov = Number($('camera-fov').value) || DEFAULT_FOV_DEG;
    const intrinsics = camera ?? intrinsicsFromFov(size.width, size.height, fov);
    const file = { ...(this.cameraFile?.file ?? {}), camera: intrinsics };
    file.filter ??= { fps: 30 };
    const note = camera
      ? `intrinsics from ${this.cameraFile.name} (fx ${camera.fx.toFixed(1)} px)`
      : `intrinsics guessed from a ${fov}° horizontal field of view: f = ${intrinsics.fx.toFixed(1)} px, centre (${intrinsics.cx}, ${intrinsics.cy}), no distortion — upload the camera's camera.json for a calibrated run`;
    const msg = $('camera-msg');
    setText(msg, `${this.input.label}: ${this.natural.width}×${this.natural.height}${size.width !== this.natural.width ? ` scaled to ${size.width}×${size.height}` : ''}; ${note}`);
    msg.dataset.state = 'ok';
    msg.dataset.fx = String(intrinsics.fx);
    msg.dataset.guessed = String(!camera);
    this.size = size;
    enableSource('camera', `camera: ${this.input.label}`);
    this.session.setSource({
      kind: 'camera', key: 'camera', name: this.input.label, file, size,
      tracks: { name: 'camera-tracks.txt' },
    });
    this.playback.play();
  }

  /** The Session started `live` (a camera run): feed it its frames from the first. */
  begin(live) {
    const gen = ++this.gen;
    this.stats = { skipped: 0, fed: 0, trackerMs: 0, filterMs: 0, tracks: 0 };
    this.showStats();
    if (this.input.kind === 'images') this.feedImages(live, gen);
    else this.feedVideo(live, gen);
  }

  /** Whether the loop `gen` for `live` is still the current one. */
  current(live, gen) {
    return gen === this.gen && live === this.session.live;
  }

  async feedImages(live, gen) {
    const { files } = this.input;
    for (let i = 0; i < files.length; i++) {
      while (!this.playback.playing && !this.stepWanted) {
        await nextFrame();
        if (!this.current(live, gen)) return;
      }
      this.stepWanted = false;
      if (!this.current(live, gen)) return;
      let bitmap;
      try {
        bitmap = await decode(files[i]);
        if (bitmap.width !== this.natural.width || bitmap.height !== this.natural.height) {
          bitmap.close();
          throw new Error(`${files[i].name} is ${bitmap.width}×${bitmap.height} px, the first frame ${this.natural.width}×${this.natural.height}: every frame must have the same size`);
        }
      } catch (e) {
        this.fail(e.message);
        if (this.current(live, gen)) await this.end(live);
        return;
      }
      if (!this.current(live, gen)) return;
      await this.send(live, bitmap, i === files.length - 1);
    }
  }

  feedVideo(live, gen) {
    const video = this.video;
    const isFile = this.input.kind === 'video';
    let busy = false;
    const onFrame = async () => {
      if (!this.current(live, gen)) return;
      if (isFile && video.ended) {
        while (busy) await nextFrame();
        if (this.current(live, gen)) await this.end(live);
        return;
      }
      schedule();
      const wanted = this.playback.playing || this.stepWanted;
      if (isFile && !wanted) video.pause();
      if (!wanted) return;
      if (busy) {
        this.stats.skipped += 1;
        this.showStats();
        return;
      }
      this.stepWanted = false;
      busy = true;
      try {
        const bitmap = await createImageBitmap(video);
        if (this.current(live, gen)) await this.send(live, bitmap, false);
      } finally {
        busy = false;
      }
    };
    const schedule = () => {
      if ('requestVideoFrameCallback' in video) video.requestVideoFrameCallback(onFrame);
      else requestAnimationFrame(onFrame);
    };
    if (isFile) {
      video.onended = () => onFrame();
      video.currentTime = 0;
      video.play().catch(() => {});
    }
    schedule();
    // A paused video file plays again with Play.
    const resume = () => {
      if (!this.current(live, gen)) return;
      if (isFile && video.paused && !video.ended && this.playback.playing) {
        video.play().catch(() => {});
        schedule();
      }
      requestAnimationFrame(resume);
    };
    requestAnimationFrame(resume);
  }

  /** Sends a frame (an ImageBitmap, then the view's to draw and close) to the Worker; its reply
   * into the run. */
  async send(live, bitmap, last) {
    const { width, height } = this.size;
    if (!this.canvas || this.canvas.width !== width || this.canvas.height !== height) {
      this.canvas = new OffscreenCanvas(width, height);
      this.ctx = this.canvas.getContext('2d', { willReadFrequently: true });
    }
    this.ctx.drawImage(bitmap, 0, 0, width, height);
    const rgba = this.ctx.getImageData(0, 0, width, height).data.buffer;
    let reply;
    try {
      reply = await live.client.request('cameraFrame', { runId: live.id, rgba, last }, { transfer: [rgba] });
    } catch (e) {
      bitmap.close();
      if (live === this.session.live) this.fail(e.message);
      return;
    }
    if (reply.stale || live !== this.session.live) {
      bitmap.close();
      return;
    }
    if (!reply.latest) bitmap.close(); // the filter stopped: no frame to draw it with
    const s = this.stats;
    s.fed += 1;
    s.trackerMs = reply.trackerMs;
    s.filterMs = reply.filterMs;
    s.tracks = reply.tracks;
    this.showStats();
    // The picture goes under its tracks when the reply is drawn (the view closes the one before);
    // a reply not drawn (the run replaced meanwhile) leaves its bitmap to the garbage collector.
    this.playback.pushedReply(live, reply, reply.latest ? () => this.view.setBackground(reply.latest.frame, bitmap) : undefined);
  }

  /** The source ended (the last image, the video's end, Stop): the run is done. */
  async end(live) {
    try {
      const reply = await live.client.request('cameraEnd', { runId: live.id });
      this.playback.pushedReply(live, reply);
    } catch {
      // the Worker went: nothing to end
    }
  }

  /** The Step button on a camera run: one more frame. */
  stepOnce() {
    this.playback.pause();
    this.stepWanted = true;
  }

  /** Stop: the webcam is released; the run ends with the frames it had. */
  async stop(why) {
    const live = this.session.live;
    this.stopStream();
    if (live?.pushed && this.session.source?.kind === 'camera') {
      this.gen += 1;
      await this.end(live);
    }
    setText($('camera-budget'), `${$('camera-budget').textContent} · ${why}`);
  }

  /** The webcam's stream stopped (another source, Stop). */
  stopStream() {
    if (this.input?.kind === 'webcam') {
      for (const t of this.input.stream.getTracks()) t.stop();
      this.video.srcObject = null;
      $('camera-stop').disabled = true;
    }
    if (this.input?.kind === 'video') this.video.pause();
  }

  /** Another source was chosen: the webcam is let go, no frame is fed any more. */
  leave() {
    this.gen += 1;
    this.stopStream();
    if (this.input?.kind === 'webcam') this.input = null;
  }

  showStats() {
    const s = this.stats;
    const el = $('camera-budget');
    const text = `${s.fed} frames tracked and filtered · ${s.tracks} tracks · tracker ${s.trackerMs.toFixed(1)} ms · filter ${s.filterMs.toFixed(1)} ms a frame · ${s.skipped} frames skipped (the worker was busy)`;
    setText(el, text);
    el.dataset.fed = String(s.fed);
    el.dataset.skipped = String(s.skipped);
    el.dataset.tracks = String(s.tracks);
    el.dataset.trackerMs = s.trackerMs.toFixed(2);
    el.dataset.filterMs = s.filterMs.toFixed(2);
  }

  fail(message) {
    const msg = $('camera-msg');
    setText(msg, message);
    msg.dataset.state = 'error';
    this.onError?.(message);
  }

  videoElement() {
    if (!this.video) {
      this.video = document.createElement('video');
      this.video.muted = true;
      this.video.playsInline = true;
      this.video.setAttribute('aria-hidden', 'true');
    }
    return this.video;
  }
}

/** An image file decoded (an ImageBitmap), or a message naming it. */
async function decode(file) {
  try {
    return await createImageBitmap(file);
  } catch {
    throw new Error(`${file.name}: not an image this browser can decode (PNG, JPEG, WebP, …)`);
  }
}

/** Resolves once `video` knows its size, or rejects naming `what`. */
function loaded(video, what) {
  return new Promise((resolve, reject) => {
    if (video.readyState >= 1 && video.videoWidth > 0) return resolve();
    video.onloadedmetadata = () => (video.videoWidth > 0 ? resolve() : reject(new Error(`${what}: no video picture in it`)));
    video.onerror = () => reject(new Error(`${what}: this browser cannot decode it (${video.error?.message || 'unsupported format'})`));
  });
}

const nextFrame = () => new Promise((r) => requestAnimationFrame(r));
