// From a data source and a parameter set to the inputs of a run. No DOM.
//
// A source is an example scene, an uploaded scene file (both simulated in the page), or uploaded
// tracks with a config (and optionally the truth). The parameters replace the file's camera
// intrinsics, its noise (scenes) and, as the `filter` overrides, every field of its filter.

let lastSimulation = { json: null, result: null };

/** Simulates a scene JSON text once; the same text again returns the cached result. */
function simulateCached(wasm, json) {
  if (lastSimulation.json !== json) lastSimulation = { json, result: wasm.simulate(json) };
  return lastSimulation.result;
}

/** Whether a source is simulated from a scene. */
export function isScene(source) {
  return source.kind === 'example' || source.kind === 'scene-file';
}

/**
 * The inputs of a run: {tracksText, tracksName, configJson, filterJson, truthTum, truthPoints,
 * initFromTruth, fps, camera}. Throws the wasm's Error (with the file name) for a bad scene.
 */
export function runInput(wasm, source, params) {
  const file = JSON.parse(JSON.stringify(source.file));
  file.camera = { ...file.camera, ...params.camera };
  const filterJson = JSON.stringify(params.filter);
  if (isScene(source)) {
    file.noise = { ...params.noise };
    const json = JSON.stringify(file);
    let sim;
    try {
      sim = simulateCached(wasm, json);
    } catch (e) {
      throw new Error(`${source.name}: ${e.message.replace(/^scene: /, '')}`);
    }
    return {
      tracksText: sim.tracks,
      tracksName: source.name.replace(/\.json$/, '') + '.txt',
      configJson: json,
      filterJson,
      truthTum: sim.truthTum,
      truthPoints: sim.truthPoints,
      initFromTruth: params.initFromTruth,
      fps: params.filter.fps,
      camera: file.camera,
    };
  }
  return {
    tracksText: source.tracks.text,
    tracksName: source.tracks.name,
    configJson: JSON.stringify(file),
    filterJson,
    truthTum: source.truth ? source.truth.text : null,
    truthPoints: null,
    initFromTruth: Boolean(source.truth) && params.initFromTruth,
    fps: params.filter.fps,
    camera: file.camera,
  };
}
