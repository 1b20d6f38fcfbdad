// From a data source and a parameter set to the inputs of a run. No DOM, no wasm: the Worker
// simulates and filters (worker.js); this only composes the texts it is given.
//
// A source is an example scene, an uploaded scene file (both simulated in the Worker), or
// uploaded tracks with a config (and optionally the truth). The parameters replace the file's
// camera intrinsics, its noise and corruption (scenes) and, as the `filter` overrides, every
// field of its filter.

import { filterSection } from './params.js';

/** Whether a source is simulated from a scene. */
export function isScene(source) {
  return source.kind === 'example' || source.kind === 'scene-file';
}

/** Whether a source comes with the truth (scenes always do; uploads when a truth was given). */
export function hasTruth(source) {
  return isScene(source) || Boolean(source.truth);
}

/**
 * The inputs of a run: {sceneJson (scenes only: the scene to simulate, which is also the
 * config), tracksName, configJson, filterJson, truthTum (uploads: the uploaded truth or null;
 * scenes: undefined, the simulation's), truthName, initFromTruth, fps, camera}.
 */
export function runInput(source, params) {
  const file = JSON.parse(JSON.stringify(source.file));
  file.camera = { ...file.camera, ...params.camera };
  const filterJson = JSON.stringify(filterSection(params));
  if (isScene(source)) {
    file.noise = { ...params.noise };
    applyCorruption(file, params.corruption);
    const json = JSON.stringify(file);
    return {
      sceneJson: json,
      tracksName: source.name.replace(/\.json$/, '') + '.txt',
      configJson: json,
      filterJson,
      truthTum: undefined,
      truthName: 'truth',
      initFromTruth: params.initFromTruth,
      fps: params.filter.fps,
      camera: file.camera,
    };
  }
  return {
    tracksName: source.tracks.name,
    configJson: JSON.stringify(file),
    filterJson,
    truthTum: source.truth ? source.truth.text : null,
    truthName: source.truth ? source.truth.name : 'truth',
    initFromTruth: Boolean(source.truth) && params.initFromTruth,
    fps: params.filter.fps,
    camera: file.camera,
  };
}

/** Writes the panel's corruption into a scene file: each kind only when it does something, so
 * that a scene without corruption simulates exactly as its file says. */
function applyCorruption(file, c) {
  delete file.outliers;
  delete file.dropout;
  delete file.track_swaps;
  if (c.outlier_fraction !== 0) file.outliers = { fraction: c.outlier_fraction, seed: c.outlier_seed };
  if (c.dropout_fraction !== 0) file.dropout = { fraction: c.dropout_fraction, seed: c.dropout_seed };
  if (c.swap_count !== 0) file.track_swaps = { count: c.swap_count, max_distance: c.swap_max_distance, seed: c.swap_seed };
}
