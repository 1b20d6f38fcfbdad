// Streaming use of the npm package `monoslam`, as a robot would use it: the observations of each
// frame are given to a `Runner` as they arrive, and the camera's pose and its covariance are read
// after every frame. At the end the same tracks are run in one batch (`runSlam`) and the two are
// compared: the same numbers, to the bit, at every frame.
//
//   npm install monoslam            (or the tarball of scripts/npm-pack)
//   node streaming.mjs              the built-in room scene, simulated
//   node streaming.mjs TRACKS.txt CONFIG.json [--json]
//
// CONFIG is a config (or scene) file with the camera, e.g. data/s3/camera.json beside
// data/s3/tracks.txt. `--json` prints the result as one JSON object instead of sentences.

import { readFileSync } from 'node:fs';
import { exampleScene, parseTracks, runSlam, simulate, Runner } from 'monoslam';

const args = process.argv.slice(2);
const asJson = args.includes('--json');
const [tracksPath, configPath] = args.filter((a) => a !== '--json');
const config = configPath ? readFileSync(configPath, 'utf8') : exampleScene('room');
const tracks = tracksPath ? readFileSync(tracksPath, 'utf8') : simulate(config).tracks;

// Here the frames come from a track file; on a robot they come from its feature tracker, one
// frame at a time: `[feature, u, v]` (track id, pixel) for each feature seen.
const frames = parseTracks(tracks, tracksPath ?? 'room').frames;

const runner = new Runner(config);
const streamed = [];
for (const { frame, observations } of frames) {
  const { estimate } = runner.step(frame, observations.map(([feature, u, v]) => ({ feature, u, v })));
  // The pose after this frame and its covariance: poseCovariance is the 7×7 of (r, q), row-major;
  // its first 3×3 block is the position's.
  const P = estimate.poseCovariance;
  const positionCovariance = P.slice(0, 3).map((row) => row.slice(0, 3));
  streamed.push({ frame, position: estimate.position, rotation: estimate.rotation, positionCovariance });
  // … a robot would act on the pose here: plan, stop when √P is too large, …
}
runner.free();

// The batch run of the same tracks: the report `monoslam run --report` writes.
const report = runSlam(tracks, config);
const batch = report.per_frame;
const same =
  batch.length === streamed.length &&
  batch.every(
    (b, k) =>
      b.frame === streamed[k].frame &&
      b.position.every((v, i) => v === streamed[k].position[i]) &&
      b.rotation.every((v, i) => v === streamed[k].rotation[i]),
  );

const last = streamed.at(-1);
const sigma = last.positionCovariance.map((row, i) => Math.sqrt(row[i]));
if (asJson) {
  console.log(JSON.stringify({ frames: streamed.length, final: last, batchFinal: batch.at(-1), same }));
} else {
  const f = (v) => v.map((x) => x.toFixed(4)).join(', ');
  console.log(`${streamed.length} frames streamed; after frame ${last.frame}:`);
  console.log(`  position (${f(last.position)}) ± (${f(sigma)}) (1σ)`);
  console.log(`  rotation [w, x, y, z] (${f(last.rotation)})`);
  console.log(`the batch runSlam over the same tracks: ${same ? 'the same poses at every frame, to the bit' : 'DIFFERENT poses'}`);
}
process.exitCode = same ? 0 : 1;
