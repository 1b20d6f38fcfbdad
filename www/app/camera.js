// The Camera source: the user's own frames — image files, a dataset folder (TUM RGB-D, EuRoC ASL,
// or a folder of images: app/dataset-folder.js), a video file, the webcam — decoded in the page,
// or the rendered camera (a scene's frames rendered in the Worker by the wasm `SceneRenderer`);
// each frame tracked in a Worker by the wasm Tracker and filtered there as it comes (worker.js
// `cameraStart`, `cameraFrame`, `renderFrame`; engine.js CameraRun). The robot's-eye view shows
// each frame under its tracks and the filter's predictions. Intrinsics come from a dataset's own
// camera (its camera.json, else EuRoC's sensor.yaml), an uploaded camera.json or, for an
// uncalibrated camera, from a field-of-view guess, said on screen. A dataset's truth (and a
// rendered scene's path) is the run's truth: drawn, and the ATE against it. A video file is taken
// frame by frame (app/video-file.js), none skipped; only the webcam drops the frames that come
// while the Worker is busy, and they are counted. The tracker's and the filter's times are shown.

import { $, setText, enableSource } from '../views/dom.js';
import { wasm } from '../worker/wasm-loader.js';
import { RENDERED, fetchText, baseName } from '../model/bundles.js';
import { folderFromInput, dropped, readFolder } from './dataset-folder.js';
import { VideoFrames, frameByFrame } from './video-file.js';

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

const plural = (n, what) => `${n} ${what}${n === 1 ? '' : 's'}`;

export class CameraInput {
  /** `session`: the Session; `playback`: the Playback; `view`: the LiveView (for the frame under
   * the tracks); `onError(message)`. */
  constructor({ session, playback, view, onError }) {
    Object.assign(this, { session, playback, view, onError });
    this.cameraFile = null; // {name, file: the parsed camera.json}
    // {kind: 'images', files} | {kind: 'dataset', dataset, folder} | {kind: 'video', file} |
    // {kind: 'webcam', stream} | {kind: 'rendered', key, sceneJson, name, truthTum, frames, size}
    this.input = null;
    this.userInput = null; // the last input but the rendered camera (the source menu's "camera")
    this.video = null; // the <video> that plays a video file or the webcam
    this.gen = 0; // the current feeding loop (a restart begins a new one)
    this.canvas = null;
    this.stats = null;
  }

  wire() {
    $('camera-images').addEventListener('change', (ev) => this.useImages([...ev.target.files]));
    $('camera-folder').addEventListener('change', (ev) => ev.target.files.length && this.useFolderList(ev.target.files));
    $('camera-video').addEventListener('change', (ev) => ev.target.files[0] && this.useVideo(ev.target.files[0]));
    $('camera-webcam').addEventListener('click', () => this.useWebcam());
    $('camera-stop').addEventListener('click', () => this.stop('stopped'));
    $('camera-config').addEventListener('change', (ev) => ev.target.files[0] && this.useCameraFile(ev.target.files[0]));
    $('camera-fov').addEventListener('change', () => this.input && this.input.kind !== 'rendered' && this.setSource());
    $('camera-sample').addEventListener('click', () => this.useSample());
    this.wireDrop($('camera-panel'));
  }

  /** A folder (or files) dropped on the panel: a dataset or image folder, image files, a video
   * or a camera.json, each as if chosen with its input. */
  wireDrop(panel) {
    const withFiles = (ev) => [...(ev.dataTransfer?.types ?? [])].includes('Files');
    let depth = 0; // dragenter/dragleave pairs over the panel's children
    panel.addEventListener('dragenter', (ev) => {
      if (!withFiles(ev)) return;
      depth += 1;
      panel.classList.add('dropping');
    });
    panel.addEventListener('dragleave', () => {
      depth = Math.max(0, depth - 1);
      if (!depth) panel.classList.remove('dropping');
    });
    panel.addEventListener('dragover', (ev) => {
      if (!withFiles(ev)) return;
      ev.preventDefault();
      ev.dataTransfer.dropEffect = 'copy';
    });
    panel.addEventListener('drop', async (ev) => {
      ev.preventDefault();
      depth = 0;
      panel.classList.remove('dropping');
      panel.open = true;
      let what;
      try {
        what = await dropped(ev.dataTransfer);
      } catch (e) {
        this.fail(e.message);
        return;
      }
      if (what.folder) return this.useFolder(what.folder);
      const files = what.files;
      const video = files.find((f) => f.type.startsWith('video/'));
      const config = files.find((f) => /\.json$/i.test(f.name));
      const images = files.filter((f) => f.type.startsWith('image/'));
      if (config) await this.useCameraFile(config, { apply: !images.length && !video });
      if (video) return this.useVideo(video);
      if (images.length) return this.useImages(images);
      if (!config) this.fail(`${files.map((f) => f.name).join(', ') || 'nothing'}: drop a dataset folder, a folder of images, image files, a video or a camera.json`);
    });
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
      if (apply && this.input && this.input.kind !== 'rendered') this.setSource();
    } catch (e) {
      this.cameraFile = null;
      setText(msg, `${file.name}: ${e.message}`);
      msg.dataset.state = 'error';
    }
  }

  /** Image files: the frames, in the order of their names (as `monoslam track` takes a folder). */
  async useImages(files) {
    if (!files.length) return;
    // By code unit, as `monoslam track` sorts a folder's names (frame10 before frame2: pad them).
    files.sort((a, b) => (a.name < b.name ? -1 : a.name > b.name ? 1 : 0));
    try {
      const first = await decode(files[0]);
      this.stopStream();
      this.natural = { width: first.width, height: first.height };
      first.close();
      this.input = { kind: 'images', files, label: `${plural(files.length, 'image')} (${files[0].name} …)` };
      this.setSource();
    } catch (e) {
      this.fail(e.message);
    }
  }

  /** The folder picker's files. */
  useFolderList(list) {
    let folder;
    try {
      folder = folderFromInput(list);
    } catch (e) {
      this.fail(e.message);
      return;
    }
    return this.useFolder(folder);
  }

  /**
   * A folder (app/dataset-folder.js): a TUM RGB-D or EuRoC ASL dataset, run with its images in
   * time order, its camera and its truth; or a folder of images. A folder that is neither, or
   * whose files are wrong, leaves the run as it was and says which file (and line).
   */
  async useFolder(folder) {
    const msg = $('camera-msg');
    setText(msg, `reading ${folder.name} (${plural(folder.files.size, 'file')})…`);
    msg.dataset.state = 'busy';
    try {
      const read = await readFolder(wasm, folder);
      if (read.kind === 'images') {
        await this.useImages(read.files);
        return;
      }
      const { dataset } = read;
      const first = await decode(await folder.files.get(dataset.images[0])(), dataset.images[0]);
      this.natural = { width: first.width, height: first.height };
      first.close();
      this.stopStream();
      this.input = { kind: 'dataset', dataset, folder, label: `${dataset.layoutName} folder ${folder.name}` };
      this.setSource();
    } catch (e) {
      this.fail(e.message);
    }
  }

  async useVideo(file) {
    const video = this.videoElement();
    this.stopStream();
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

  /**
   * The rendered camera of the bundled scene `key` (model/bundles.js RENDERED): its frames are
   * rendered in the Worker as the run goes, its path is the truth. `options`: Session.setSource's
   * (a link's parameters); `stillWanted()`: false when another source was chosen while it was
   * fetched.
   */
  async useRendered(key, options = {}, stillWanted = () => true) {
    const { path } = RENDERED[key];
    const sceneJson = await fetchText(path);
    if (!stillWanted()) return; // another source was chosen meanwhile
    const name = baseName(path);
    // This thread's wasm reads the scene (its camera, its path: the truth); the Worker renders.
    const renderer = new wasm.SceneRenderer(sceneJson, name);
    let rendered;
    try {
      rendered = { kind: 'rendered', key, sceneJson, name, truthTum: renderer.truthTum(), frames: renderer.frames, size: { width: renderer.width, height: renderer.height }, label: `${name} rendered` };
    } finally {
      renderer.free();
    }
    this.leave();
    this.input = rendered;
    this.setSource(options);
  }

  /** The source menu's "camera": the last of the user's own inputs again. */
  resume() {
    if (!this.userInput) return;
    this.input = this.userInput;
    this.setSource();
  }

  /** The run's source, from the input and the intrinsics (a dataset's own camera, an uploaded
   * camera.json, else the FOV guess). `options`: Session.setSource's. */
  setSource(options = {}) {
    const input = this.input;
    if (input.kind === 'rendered') {
      this.setRenderedSource(input, options);
      return;
    }
    this.userInput = input;
    const ds = input.kind === 'dataset' ? input.dataset : null;
    const own = ds?.config ? { name: ds.configFrom, file: JSON.parse(ds.config) } : null; // the folder's camera
    const given = own ?? this.cameraFile;
    const camera = given?.file.camera ?? null;
    let size;
    try {
      if (own) {
        // A dataset's images are its camera's (as `monoslam track DIR` takes them).
        if (this.natural.width !== camera.width || this.natural.height !== camera.height) {
          throw new Error(`${ds.images[0]}: a ${this.natural.width}×${this.natural.height} image, but the camera of ${own.name} takes ${camera.width}×${camera.height}`);
        }
        wasm.checkFrameSize(camera.width, camera.height);
        size = { width: camera.width, height: camera.height };
      } else {
        size = frameSize(this.natural.width, this.natural.height, camera);
      }
    } catch (e) {
      this.fail(e.message);
      return;
    }
    const fov = Number($('camera-fov').value) || DEFAULT_FOV_DEG;
    const intrinsics = camera ?? intrinsicsFromFov(size.width, size.height, fov);
    const file = { ...(given?.file ?? {}), camera: intrinsics };
    // A dataset sets the filter's frame rate (its clock's) and its start (the truth's first pose).
    file.filter = ds ? { ...(file.filter ?? {}), ...ds.filter } : (file.filter ?? { fps: 30 });
    const note = camera
      ? `intrinsics from ${given.name} (fx ${camera.fx.toFixed(1)} px${camera.distortion && camera.distortion.model !== 'none' ? `, ${camera.distortion.model} distortion` : ''})`
      : `intrinsics guessed from a ${fov}° horizontal field of view: f = ${intrinsics.fx.toFixed(1)} px, centre (${intrinsics.cx}, ${intrinsics.cy}), no distortion — ${ds ? 'the folder has no camera.json or sensor.yaml: ' : ''}upload the camera's camera.json for a calibrated run`;
    const msg = $('camera-msg');
    const scaled = size.width !== this.natural.width ? ` scaled to ${size.width}×${size.height}` : '';
    setText(msg, `${input.label}: ${ds ? `${datasetNote(ds)}; ` : ''}${this.natural.width}×${this.natural.height}${scaled}; ${note}`);
    msg.dataset.state = 'ok';
    msg.dataset.fx = String(intrinsics.fx);
    msg.dataset.guessed = String(!camera);
    this.size = size;
    enableSource('camera', `camera: ${input.label}`);
    const source = {
      kind: 'camera', key: 'camera', name: input.label, file, size,
      tracks: { name: ds ? `${input.folder.name}.txt` : 'camera-tracks.txt' },
      feed: { count: ds ? ds.images.length : input.kind === 'images' ? input.files.length : null },
    };
    if (ds?.truth) {
      source.truth = { name: ds.truth.file, text: ds.truth.frameTum };
      // The filter starts at the truth's first pose: its world is the truth's, gravity-aligned
      // with z up in EuRoC's and TUM RGB-D's (and the rendered folders').
      Object.assign(source, { startsAtTruth: 'initial_rotation' in ds.filter, up: [0, 0, 1] });
      Object.assign(source.feed, { timestamps: ds.timestamps, truthTum: ds.truth.tum });
    } else if (ds) {
      source.feed.timestamps = ds.timestamps;
    }
    this.session.setSource(source, options);
    this.playback.play();
  }

  /** The rendered camera's source: the scene's own camera and filter, its path the truth, its
   * frames rendered in the Worker. Its key names it in the source menu and the URL. */
  setRenderedSource(input, options) {
    this.size = input.size;
    const file = JSON.parse(input.sceneJson);
    const msg = $('camera-msg');
    const { width, height } = input.size;
    setText(msg, `${input.label}: ${plural(input.frames, 'frame')} of ${width}×${height} rendered in the worker (the library's renderer, as monoslam render), tracked and filtered; its path is the truth; intrinsics from ${input.name} (fx ${file.camera.fx.toFixed(1)} px)`);
    msg.dataset.state = 'ok';
    msg.dataset.fx = String(file.camera.fx);
    msg.dataset.guessed = 'false';
    this.session.setSource({
      kind: 'camera', key: input.key, bundled: true, name: input.label, file, size: input.size, initFromTruth: true,
      tracks: { name: input.name.replace(/\.json$/, '.txt') },
      truth: { name: `${input.name} (its path)`, text: input.truthTum },
      feed: { render: { sceneJson: input.sceneJson, name: input.name } },
    }, options);
    this.playback.play();
  }

  /** The Session started `live` (a camera run): feed it its frames from the first. */
  begin(live) {
    const gen = ++this.gen;
    this.stats = { kind: this.input.kind, skipped: 0, fed: 0, trackerMs: 0, filterMs: 0, renderMs: 0, tracks: 0, replayed: 0 };
    this.showStats();
    const input = this.input;
    if (input.kind === 'images') {
      this.feedFiles(live, gen, input.files.length, async (i) => ({ file: input.files[i], name: input.files[i].name }));
    } else if (input.kind === 'dataset') {
      const { dataset, folder } = input;
      this.feedFiles(live, gen, dataset.images.length, async (i) => ({ file: await folder.files.get(dataset.images[i])(), name: dataset.images[i] }));
    } else if (input.kind === 'rendered') {
      this.feedRendered(live, gen);
    } else if (input.kind === 'video' && frameByFrame(this.video)) {
      this.feedVideoFile(live, gen);
    } else {
      this.feedLive(live, gen);
    }
  }

  /** Whether the loop `gen` for `live` is still the current one. */
  current(live, gen) {
    return gen === this.gen && live === this.session.live;
  }

  /** Waits until the run wants a frame (playing, or Step); false if the loop is no longer current. */
  async wanted(live, gen) {
    while (!this.playback.playing && !this.stepWanted) {
      await nextFrame();
      if (!this.current(live, gen)) return false;
    }
    this.stepWanted = false;
    return this.current(live, gen);
  }

  /** `count` image files, `fileAt(i)` → {file, name}: decoded one ahead of the one tracked. */
  async feedFiles(live, gen, count, fileAt) {
    const decodeAt = async (i) => {
      const { file, name } = await fileAt(i);
      const bitmap = await decode(file, name);
      if (bitmap.width !== this.natural.width || bitmap.height !== this.natural.height) {
        bitmap.close();
        throw new Error(`${name} is ${bitmap.width}×${bitmap.height} px, the first frame ${this.natural.width}×${this.natural.height}: every frame must have the same size`);
      }
      return bitmap;
    };
    let next = decodeAt(0);
    for (let i = 0; i < count; i++) {
      if (!(await this.wanted(live, gen))) {
        next.then((b) => b.close(), () => {});
        return;
      }
      let bitmap;
      try {
        bitmap = await next;
      } catch (e) {
        this.fail(e.message);
        if (this.current(live, gen)) await this.end(live);
        return;
      }
      if (!this.current(live, gen)) {
        bitmap.close();
        return;
      }
      next = i + 1 < count ? decodeAt(i + 1) : null;
      next?.catch(() => {}); // its failure is reported when its turn comes
      await this.send(live, bitmap, i === count - 1);
    }
  }

  /** The rendered camera: each frame asked of the Worker, which renders, tracks and filters it
   * and sends its grey image back for the view. */
  async feedRendered(live, gen) {
    for (;;) {
      if (!(await this.wanted(live, gen))) return;
      let reply;
      try {
        reply = await live.client.request('renderFrame', { runId: live.id });
      } catch (e) {
        if (live === this.session.live) this.fail(e.message);
        return;
      }
      if (reply.stale || live !== this.session.live) return;
      const bitmap = reply.grey && reply.latest ? await greyBitmap(reply.grey, reply.width, reply.height) : null;
      this.count(reply);
      this.playback.pushedReply(live, reply, bitmap ? () => this.view.setBackground(reply.latest.frame, bitmap) : undefined);
      if (reply.done) return;
    }
  }

  /** A video file, frame by frame (app/video-file.js): every frame of the file is tracked. */
  feedVideoFile(live, gen) {
    const frames = new VideoFrames(this.video, {
      take: (bitmap) => (this.current(live, gen) ? this.send(live, bitmap, false) : Promise.resolve(bitmap.close())),
      wanted: () => this.playback.playing || this.stepWanted,
      stepped: () => {
        this.stepWanted = false;
      },
      current: () => this.current(live, gen),
      onEnd: () => this.end(live),
      onFail: (message) => {
        if (!this.current(live, gen)) return;
        this.fail(message);
        this.end(live);
      },
      onStats: () => {
        Object.assign(this.stats, { replayed: frames.replayed, skipped: frames.skipped });
        this.showStats();
      },
    });
    frames.start();
  }

  /** The webcam (or a video where the browser cannot take it frame by frame): the frames it
   * shows, those that come while the Worker is busy skipped and counted. */
  feedLive(live, gen) {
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
    this.count(reply);
    // The picture goes under its tracks when the reply is drawn (the view closes the one before);
    // a reply not drawn (the run replaced meanwhile) leaves its bitmap to the garbage collector.
    this.playback.pushedReply(live, reply, reply.latest ? () => this.view.setBackground(reply.latest.frame, bitmap) : undefined);
  }

  /** A frame's reply in the numbers under the panel. */
  count(reply) {
    const s = this.stats;
    s.fed += 1;
    s.trackerMs = reply.trackerMs;
    s.filterMs = reply.filterMs;
    s.renderMs = reply.renderMs ?? 0;
    s.tracks = reply.tracks;
    this.showStats();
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
    if (this.input?.kind === 'webcam') {
      if (this.userInput === this.input) this.userInput = null;
      this.input = null;
    }
  }

  showStats() {
    const s = this.stats;
    const el = $('camera-budget');
    const parts = [`${s.fed} frames tracked and filtered`, `${s.tracks} tracks`];
    if (s.kind === 'rendered') parts.push(`renderer ${s.renderMs.toFixed(1)} ms`);
    parts.push(`tracker ${s.trackerMs.toFixed(1)} ms`, `filter ${s.filterMs.toFixed(1)} ms a frame`);
    if (s.kind === 'webcam' || (s.kind === 'video' && !frameByFrame(this.video))) {
      parts.push(`${s.skipped} frames skipped (they came while the worker was busy)`);
    } else if (s.kind === 'video') {
      const again = s.replayed ? `; ${s.replayed} time${s.replayed === 1 ? '' : 's'} back to the last frame taken, after the page fell behind` : '';
      parts.push(s.skipped ? `${s.skipped} frames skipped (missed at the slowest rate)${again}` : `every frame of the file, none skipped${again}`);
    }
    setText(el, parts.join(' · '));
    el.dataset.fed = String(s.fed);
    el.dataset.skipped = String(s.skipped);
    el.dataset.replayed = String(s.replayed);
    el.dataset.tracks = String(s.tracks);
    el.dataset.trackerMs = s.trackerMs.toFixed(2);
    el.dataset.filterMs = s.filterMs.toFixed(2);
    el.dataset.renderMs = s.renderMs.toFixed(2);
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

/** What a dataset is, in a few words: its images, rate, dropped frames and truth. */
function datasetNote(ds) {
  const last = ds.frames[ds.frames.length - 1];
  const truth = ds.truth ? `${ds.truth.withPose} of ${ds.images.length} with a pose from ${ds.truth.file} (within 20 ms)` : 'no truth';
  return `${plural(ds.images.length, 'image')} listed in ${ds.list}, ${ds.fps.toFixed(3)} frames/s from their timestamps, frames 0–${last} (${ds.skipped} skipped); ${truth}`;
}

/** An image file decoded (an ImageBitmap), or a message naming it (`name`: its path). */
async function decode(file, name = file.name) {
  try {
    return await createImageBitmap(file);
  } catch {
    throw new Error(`${name}: not an image this browser can decode (PNG, JPEG, WebP, …)`);
  }
}

/** Grey bytes (an ArrayBuffer, `width` × `height`) as an ImageBitmap. */
function greyBitmap(buffer, width, height) {
  const grey = new Uint8Array(buffer);
  const rgba = new Uint8ClampedArray(width * height * 4);
  for (let i = 0, j = 0; i < grey.length; i++, j += 4) {
    rgba[j] = rgba[j + 1] = rgba[j + 2] = grey[i];
    rgba[j + 3] = 255;
  }
  return createImageBitmap(new ImageData(rgba, width, height));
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
