// The streaming loop of streaming.mjs in TypeScript, on the built-in room scene: every object
// that crosses from the wasm has a named type (tests/npm.test.mjs runs `tsc --noEmit --strict`
// over this file with the package installed).

import init, { exampleScene, parseTracks, runSlam, simulate, Runner } from 'monoslam';
import type { FrameEstimate, Matrix3, Matrix7, Observation, Report, Simulation, Step, Vec3 } from 'monoslam';

/** What the robot keeps of each frame. */
interface Pose {
  frame: number;
  position: Vec3;
  positionCovariance: Matrix3;
}

/** The position's block of a pose covariance. */
function positionBlock(p: Matrix7): Matrix3 {
  return [0, 1, 2].map((i) => [p[i][0], p[i][1], p[i][2]]) as Matrix3;
}

await init(); // needed in a browser; resolves at once in Node
const scene: string = exampleScene('room');
const sim: Simulation = simulate(scene);

const runner = new Runner(scene, { filter: null });
const poses: Pose[] = [];
for (const { frame, observations } of parseTracks(sim.tracks, 'room').frames) {
  const seen: Observation[] = observations.map(([feature, u, v]) => ({ feature, u, v }));
  const step: Step = runner.step(frame, seen);
  const estimate: FrameEstimate = step.estimate;
  poses.push({ frame, position: estimate.position, positionCovariance: positionBlock(estimate.poseCovariance) });
}
runner.free();

const report: Report = runSlam(sim.tracks, scene);
const last = poses[poses.length - 1];
const batch = report.per_frame[report.per_frame.length - 1];
const same = last.frame === batch.frame && last.position.every((v, i) => v === batch.position[i]);
const sigma: number[] = last.positionCovariance.map((row, i) => Math.sqrt(row[i]));
console.log(`frame ${last.frame}: position ${last.position.join(', ')} ± ${sigma.join(', ')}; batch the same: ${same}`);
console.log(`health: ${report.health.trusted ? 'trusted' : 'not trusted'}, ${report.health.warnings.length} warnings`);
