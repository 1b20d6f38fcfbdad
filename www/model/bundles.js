// The files that come with the page, fetched from its own server (the repository root) when
// chosen, so that nothing needs uploading: the recorded EuRoC motions as scenes to simulate, the
// room to render (the rendered camera), the real s3 tracks, the sample tracks (with their config
// and truth), and two cameras to offer after a track file. Each is named in the source menu and the URL by its key (`?source=s3`).

/** The scenes: a source of kind "example" (simulated like the room) with the fetched text. */
export const SCENES = {
  MH01: { path: 'examples/scenes/motions/MH01.json', label: 'EuRoC MH_01 (a recorded flight in a machine hall)' },
  V101: { path: 'examples/scenes/motions/V101.json', label: 'EuRoC V1_01 (a recorded slow flight in a room)' },
  V102: { path: 'examples/scenes/motions/V102.json', label: 'EuRoC V1_02 (a recorded fast flight in a room)' },
};

/** The rendered cameras: a scene with a "render" section, its frames rendered in the Camera
 * source's Worker (wasm SceneRenderer), tracked and filtered, its path the truth. */
export const RENDERED = {
  'room-rendered': { path: 'www/samples/room-rendered.json', label: 'room, rendered camera: images → tracker → filter' },
};

/** The track sets: loaded into the upload panel's slots as if uploaded (tracks, config, truth).
 * `initFromTruth`: the source's default for "start from the truth" (uploads start from their truth when they have one); `up`: which
 * way is up in the truth's world, for the views' "auto" planes. */
export const TRACK_SETS = {
  s3: {
    label: 's3 robot: real KLT tracks, no truth',
    tracks: 'data/s3/tracks.txt', config: 'data/s3/camera.json', truth: null,
  },
  sample: {
    label: 'sample: the room\'s first 150 frames as tracks, config and truth',
    tracks: 'www/samples/room-150-tracks.txt', config: 'www/samples/room-150-camera.json', truth: 'www/samples/room-150-truth.tum',
    // Started from the truth, whose world has z up: the truth plots compare like with like.
    initFromTruth: true, up: [0, 0, 1],
  },
};

/** The cameras offered after a track file alone. `bare`: the file is a camera object, not a
 * config (it is wrapped as {"camera": …}, the filter's defaults around it). */
export const CAMERAS = [
  { path: 'data/s3/camera.json', label: 's3 camera', bare: false },
  { path: 'examples/scenes/motions/euroc-camera.json', label: 'EuRoC camera', bare: true },
];

/** The sample files, to download (www/samples/README.md says how they were made). */
export const SAMPLES = [
  { path: 'www/samples/room-150-tracks.txt', what: 'track file' },
  { path: 'www/samples/room-150-camera.json', what: 'config' },
  { path: 'www/samples/room-150-truth.tum', what: 'truth (TUM)' },
  { path: 'www/samples/room-150.json', what: 'the scene they were simulated from' },
];

/** The file name of a path. */
export const baseName = (path) => path.slice(path.lastIndexOf('/') + 1);

/** Fetches a file of the page's own server (`path` or URL): a Response, or an Error that says
 * what to do; `what` names it there (the path by default). */
export async function fetchFile(path, what = path) {
  let response;
  try {
    response = await fetch(path);
  } catch (e) {
    throw new Error(`${what} could not be fetched from this page's server (${e.message}); the page must be served from the repository root`);
  }
  if (!response.ok) throw new Error(`${what} could not be fetched from this page's server (HTTP ${response.status}); the page must be served from the repository root`);
  return response;
}

/** The text of a file of the page's own server (see fetchFile). */
export async function fetchText(path, what = path) {
  return (await fetchFile(path, what)).text();
}

/** A bundled file as a File (for the Worker, which reads track files in pieces). */
export async function fetchAsFile(path) {
  const blob = await (await fetchFile(path)).blob();
  return new File([blob], baseName(path), { type: 'text/plain' });
}

/** The source of a bundled scene (`key` of SCENES). */
export async function sceneSource(key) {
  const { path } = SCENES[key];
  const text = await fetchText(path);
  let file;
  try {
    file = JSON.parse(text);
  } catch (e) {
    throw new Error(`${path}: not valid JSON (${e.message})`);
  }
  return { kind: 'example', key, name: baseName(path), text, file, bundled: path };
}
