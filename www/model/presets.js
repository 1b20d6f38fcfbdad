// The presets: runs to try, each one click (and a link: its query string is the page's state, as
// params.js `toQuery` writes it and `fromQuery` reads it) and one sentence of what it teaches.
// The numbers in the sentences are what these runs give (the room's noise seed 42 and so on:
// the runs are deterministic); the browser test runs each one. No DOM.

import { GROUPS } from './params.js';

export const PRESETS = [
  {
    id: 'noise-free', title: 'Noise-free (Fig. 3)',
    query: 'source=room&noise.pixel_std=0',
    teaches: 'Fig. 3 of the thesis the project grew from ("A library of geometric reconstruction based on recursive filtering for monocular video") with perfect pixels: what is left is the filter\'s own error (5 cm at the end of the 4.8 m path, Sim(3) ATE 0.03 %; the unobservable scale drifts by 1.3 %, and that is nearly all of the 5 cm). Its NIS/dof is 0.008, not 1 (inside its band on 0 % of frames): the filter\'s R is still 1 px, against pixels with no noise at all, so it expects far more noise than there is: its innovations are about a tenth of the σ that S allows them. Its error too is smaller than P says: a mean NEES of 0.83, under a third of the 3 of a consistent filter (inside its band on 99 % of frames, at its low side) — P is more cautious than the error needs.',
  },
  {
    id: 'sigma-1', title: 'σ = 1 px (Fig. 3)',
    query: 'source=room',
    teaches: 'The same room with σ = 1 px (its defaults): the filter fits the noise as it expects (reprojection RMS 0.94 px, NIS/dof 0.98) and its error is within what its P says (mean NEES 1.87, inside the band on 97 % of frames); the noise costs the path\'s shape little (Sim(3) ATE 0.12 % of its length against 0.03 % noise-free), but the scale drifts further (Sim(3) scale 1.034), and that is most of the raw error (13 cm at the end).',
  },
  {
    id: 'fig6', title: 'Q and P at 0.007 (Fig. 6)',
    query: 'source=room&noise.pixel_std=2&filter.pixel_std=2&filter.linear_accel_std=6.3&filter.angular_accel_std=6.3&filter.velocity_std=0.21&filter.angular_velocity_std=0.21',
    teaches: 'Fig. 6 of the same thesis: Civera\'s 0.007 per frame (σ_a = σ_α = 6.3, σ_v = σ_ω = 0.21 at 30 fps) with σ = R = 2 px — the reprojection RMS settles just under the noise (1.86 px, 93 %) within a few frames and stays there. The path is worse than at σ = 1: a position error of 0.21 m RMS against 0.08 m, most of it scale — the Sim(3) scale is 1.070 against 1.034, and after that alignment the error is 0.96 % of the path against 0.12 %. Twice the pixel noise tells the filter less of the motion, and the large process noise lets the scale, which one camera cannot observe, wander further; P knows it (mean NEES 2.15, inside the band on 92 % of frames).',
  },
  {
    id: 'wrong-focal', title: 'Wrong focal length',
    query: 'source=sample&camera.fx=400&camera.fy=400',
    teaches: 'The sample tracks (made with f = 500 px) filtered with f = 400 px: the images hardly complain (reprojection RMS 1.07 px against 0.93) but the path is wrong — position error 69 cm at the end against 6 cm, NEES in the thousands (2,762). Only in the last 30 frames do the innovations grow far enough past what P allows (NIS/dof 1.49, 15 standard deviations) for the health to say NOT TRUSTED: a wrong camera is an error in the model, which no linearization makes honest.',
  },
  {
    id: 'outliers-gate', title: '10 % outliers, gate',
    query: 'source=room&corruption.outlier_fraction=0.1',
    teaches: 'One observation in ten replaced by a random pixel, the χ² gate alone (the room\'s 13.8, RANSAC off): mismatches land far from their predictions, so the gate rejects them (red crosses, 1,168 in all) and the path holds.',
  },
  {
    id: 'outliers-ransac', title: '10 % outliers, RANSAC',
    query: 'source=room&corruption.outlier_fraction=0.1&filter.gate_chi2=null&ransac.enabled=true',
    teaches: 'The same mismatches with no gate and 1-point RANSAC on: RANSAC alone keeps them out (orange rings), choosing the measurements that agree with an update from a single one.',
  },
  {
    id: 'no-gate', title: '10 % outliers, no gate',
    query: 'source=room&corruption.outlier_fraction=0.1&filter.gate_chi2=null',
    teaches: 'The same mismatches with neither the gate nor RANSAC: they go into the update, the filter loses the room within a few frames (reprojection RMS 135 px) and the run is NOT TRUSTED.',
  },
  {
    id: 'fast-motion', title: 'Fast motion (EuRoC)',
    query: 'source=V102',
    teaches: 'A recorded fast flight (EuRoC V1_02, points put around its path): the default process noise σ_a = σ_α = 8 allows its jerks (Sim(3) ATE 0.05 %, 39 observations rejected, all by 1-point RANSAC: the orange rings). Set both to 0.5 and the predictions miss — 14,184 observations rejected (13,061 by the gate), 26 blind frames, recoveries in 316 frames, Sim(3) ATE 4.37 %, NOT TRUSTED.',
  },
  {
    id: 'ekf-vs-oc', title: 'Why is EKF SLAM overconfident? (EKF vs OC-EKF)',
    query: 'source=V102&filter.linearization=standard&compare=filter.linearization:observability_constrained',
    teaches: 'The fast flight filtered twice on the same tracks, the standard EKF (blue) beside the observability-constrained EKF (orange): both paths have the same good shape (Sim(3) ATE 0.09 % and 0.05 %), but the standard EKF, linearised at its latest estimate, gains information along the scale and rotation one camera cannot observe — its mean NEES is 662 (0 % of frames inside the χ² band) and it states its scale 0.769 to ±1.2 %, the truth inside its 2σ on 0 % of frames. The OC-EKF keeps those directions unobservable: mean NEES 1.99 (94 % inside), scale 0.930 ± 36 %, the truth inside its 2σ on 100 % of frames.',
  },
  {
    id: 'inverse-depth-vs-xyz', title: 'Inverse depth vs XYZ (the paper\'s point)',
    query: 'source=corridor&compare=filter.initialization:xyz',
    teaches: 'The corridor, its points far down it, filtered twice on the same tracks: each new feature started as an inverse depth (blue), Civera, Davison & Montiel\'s point, or with the same prior taken straight into a Gaussian in XYZ (orange). Far away a depth is nothing like a Gaussian, its inverse nearly one: the XYZ run\'s points land in the wrong places, some behind the camera (188 observations unpredictable), its path drifts (Sim(3) ATE 1.06 % against 0.05 %, ×21.4; scale 0.610 against 0.991) while it claims to know better — mean NEES 453 against 2.46 (1 % of frames inside the band against 89 %) — and its images complain (reprojection RMS 36.068 px against 0.915 px, NOT TRUSTED).',
  },
  {
    id: 'ransac-vs-none', title: 'RANSAC on/off with outliers',
    query: 'source=room&corruption.outlier_fraction=0.1&filter.gate_chi2=null&compare=ransac.enabled:true',
    teaches: 'One observation in ten a random pixel and no χ² gate, filtered without RANSAC (blue) and with 1-point RANSAC (orange) on the same tracks: without, every mismatch goes into the update and the filter loses the room (reprojection RMS 134.890 px, mean NEES 3650, NOT TRUSTED); with it, RANSAC rejects 1,786 observations and the run is as good as a clean one (reprojection RMS 0.871 px, mean NEES 2.15, Sim(3) ATE 0.15 %).',
  },
  {
    id: 'q-small', title: 'Q too small',
    query: 'source=room&compare=filter.linear_accel_std:0.01;filter.angular_accel_std:0.01',
    teaches: 'The room with its own process noise (σ_a = 0.3, σ_α = 0.1; blue) and with σ_a = σ_α = 0.01 (orange): so small a Q says the camera hardly changes its speed, and the filter believes its motion model over the pixels — it rejects 3,870 observations at the gate, its path\'s shape is 56 times worse (Sim(3) ATE 6.95 % against 0.12 %), and it is sure of it: mean NEES 77,200 against 1.87, the truth inside its scale\'s 2σ on 23 % of frames; the innovations show it too (NIS/dof 1.861 against 0.979, reprojection RMS 1.293 px against 0.940 px, NOT TRUSTED).',
  },
  {
    id: 'q-large', title: 'Q too large',
    query: 'source=room&compare=filter.linear_accel_std:8;filter.angular_accel_std:8',
    teaches: 'The room with its own process noise (σ_a = 0.3, σ_α = 0.1; blue) and with the fast flight\'s σ_a = σ_α = 8 (orange): so large a Q lets each prediction go almost anywhere and the pixels alone hold the path. The images fit as well (reprojection RMS 0.924 px against 0.940 px) and the filter stays honest (mean NEES 5.3, the truth inside its scale\'s 2σ on 100 % of frames), but what one camera cannot observe wanders: the scale 0.819 ± 55 % against 0.967 ± 4.2 %, the raw position error 0.459 m against 0.077 m, the shape\'s Sim(3) ATE 0.28 % against 0.12 %.',
  },
  {
    id: 's3', title: 'Real tracks (s3 robot)',
    query: 'source=s3',
    teaches: 'Real KLT tracks of a robot driving straight along shelves (no truth; the defaults, as in examples/filters/s3.json: R = 1 px and the 95 % gate): the estimated path is a straight line and the reprojection RMS about 0.6 px.',
  },
];

/** A query's pairs that make the run's state, by name: all but the page's view, its tab and the
 * Experiments panel's settings. */
function statePairs(search) {
  return new Map([...new URLSearchParams(search)].filter(([k]) => k !== 'tab' && k !== 'view' && !k.startsWith('exp.')));
}

/** A state this many pairs away from a preset is still that preset changed; further, it is the
 * learner's own. */
export const MAX_CHANGES = 4;

/**
 * The preset the query `search` is, or is nearest to: {preset, changes}, `changes` the pairs in
 * which the state differs from the preset's ([{key, value}] in the query's order, then the
 * preset's pairs it lacks with `value` null: back to the source's default); none for the preset
 * itself. Only a preset of the same source, at most MAX_CHANGES away, the fewest changes first,
 * then the most pairs in common (so that the compare preset without its `compare` is it, not the
 * plain source's preset). Null when none is near.
 */
export function presetMatch(search) {
  const want = statePairs(search);
  let best = null;
  for (const preset of PRESETS) {
    const has = statePairs(preset.query);
    if (has.get('source') !== want.get('source')) continue;
    const changes = [];
    let shared = 0;
    for (const [key, value] of want) {
      if (has.get(key) === value) shared += 1;
      else changes.push({ key, value });
    }
    for (const key of has.keys()) if (!want.has(key)) changes.push({ key, value: null });
    if (!best || changes.length < best.changes.length || (changes.length === best.changes.length && shared > best.shared)) best = { preset, changes, shared };
  }
  return best && best.changes.length <= MAX_CHANGES ? { preset: best.preset, changes: best.changes } : null;
}

/** The preset whose state is the query `search` (the same pairs, in any order), or null. */
export function presetOf(search) {
  const m = presetMatch(search);
  return m && m.changes.length === 0 ? m.preset : null;
}

/** A change of presetMatch's in words, with the parameter's label (the library's, without its
 * parenthesis): "σ_a = 0.5", "χ² gate: no gate", "σ_a back to its default", "compared with
 * linearization = observability_constrained", "without the comparison". */
export function describeChange({ key, value }) {
  if (key === 'compare') return value === null ? 'without the comparison' : `compared with ${value.split(';').map((pair) => pair.replace(/^[^.]*\.([^:]*):(.*)$/, '$1 = $2')).join(', ')}`;
  if (key === 'truth') return value === null ? '"start from the truth" back to its default' : `${value === '1' ? 'started' : 'not started'} from the truth`;
  const dot = key.indexOf('.');
  const field = GROUPS.find((g) => g.group === key.slice(0, dot))?.fields.find((f) => f.key === key.slice(dot + 1));
  const label = field ? field.label.replace(/ \(.*\)$/, '') : key;
  if (value === null) return `${label} back to its default`;
  if (value === 'null' && field?.nullable) return `${label}: ${field.nullable}`;
  return `${label} = ${value}`;
}
