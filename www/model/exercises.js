// The exercises: goals the page checks from the run's own numbers, each with a hint and an
// answer. An exercise has a starting state (a query string, as a preset's), one or more parts
// (a goal in a sentence and a `check(state)` that compares the library's numbers with
// thresholds: the page computes no metric), a hint, and an answer: the query string (one per
// part) that meets each part and a sentence why. The numbers quoted are what these runs give
// in the page (the runs are deterministic); tests/browser/exercises.test.mjs runs every answer.
//
// `state` is what the page has from the wasm Runner: {runId, source (the source menu's key),
// params (the parameter set, params.js), summary (the Runner's: meanNisPerDof, sim3Scale,
// neesInBand, ateSim3OfPath, reprojectionRms, frames…), health ({trusted, warnings}), done (the
// run played to its end, with its second run if compared), frames, total, compare (the second
// run's {summary, health, overrides: [{group, key, value}]}, or null)}. A part is judged only
// once its run is done. No DOM.

/** The key the progress is kept under in the browser's storage (app/exercises.js). */
export const STORAGE_KEY = 'monoslam.exercises';

const f = (v, digits) => (v == null || !Number.isFinite(v) ? '—' : v.toFixed(digits));
const mark = (ok) => (ok ? '✓' : '✗');
const trusted = (state) => state.health?.trusted === true;
const health = (state) => (state.health ? (state.health.trusted ? 'trusted ✓' : 'NOT TRUSTED ✗') : 'no health yet');

/** A part's verdict: met when every item is; `says` the items joined ("mean NIS/dof 1.066:
 * inside 0.8–1.2 ✓"). */
function verdict(items) {
  return { met: items.every(([ok]) => ok), says: items.map(([ok, text]) => `${text} ${mark(ok)}`).join(' · ') };
}

/** The verdict when the run is not on the exercise's source. */
function otherSource(state, source, what) {
  return state.source === source ? null : { met: false, says: `this run is not on ${what} (it is "${state.source}"): Start sets them` };
}

export const EXERCISES = [
  {
    id: 's3-sigma',
    title: 'Tune R on real tracks',
    start: 'source=s3',
    task: 'On the s3 robot\'s real KLT tracks the filter assumes σ = 1 px of pixel noise, and its mean NIS/dof is 0.32: the innovations are smaller than it expects.',
    parts: [{
      goal: 'Change the measurement σ (R) until the mean NIS/dof over the run is between 0.8 and 1.2.',
      check(state) {
        const other = otherSource(state, 's3', 'the s3 tracks');
        if (other) return other;
        const v = state.summary?.meanNisPerDof;
        return verdict([[v != null && v >= 0.8 && v <= 1.2, `mean NIS/dof ${f(v, 3)} at σ = ${state.params.filter.pixel_std} px: ${v >= 0.8 && v <= 1.2 ? 'inside' : 'outside'} 0.8–1.2`]]);
      },
    }],
    hint: 'Where R dominates S, the NIS goes as 1/σ²: 0.32 at 1 px suggests σ near √0.32 ≈ 0.57 px, and then a little lower (measurement σ is in the basic parameters).',
    answer: {
      steps: ['source=s3&filter.pixel_std=0.35'],
      why: 'σ = 0.35 px gives a mean NIS/dof of 1.066 (0.6 px: 0.567, 0.5: 0.687, 0.45: 0.788, 0.4: 0.878, 0.3: 1.252): the tracks are better than the 1 px the defaults assume. But look at the health: NOT TRUSTED, the filter far overconfident in some windows. Real tracking errors have heavier tails than a Gaussian, so a mean of 1 does not make every stretch consistent; σ = 0.5 px (NIS/dof 0.687) stays trusted — on real data a little caution pays.',
    },
  },
  {
    id: 'fast-q',
    title: 'Lose the fast flight, then rescue it',
    start: 'source=V102',
    task: 'The fast EuRoC flight (V1_02) is trusted with the default process noise σ_a = σ_α = 8: the constant-velocity model allows its jerks.',
    parts: [{
      goal: 'Lower both σ_a and σ_α (the process noise Q) until the health says NOT TRUSTED.',
      check(state) {
        const other = otherSource(state, 'V102', 'the V1_02 flight');
        if (other) return other;
        const { linear_accel_std: a, angular_accel_std: w } = state.params.filter;
        return verdict([[a < 8 && w < 8, `σ_a = ${a}, σ_α = ${w}: ${a < 8 && w < 8 ? 'both below 8' : 'not both below 8'}`], [state.health?.trusted === false, `health ${state.health ? (state.health.trusted ? 'trusted' : 'NOT TRUSTED') : '—'}`]]);
      },
    }, {
      goal: 'Now rescue it: trusted again, with σ_a and σ_α still both below 8 — how little process noise is enough?',
      check(state) {
        const other = otherSource(state, 'V102', 'the V1_02 flight');
        if (other) return other;
        const { linear_accel_std: a, angular_accel_std: w } = state.params.filter;
        return verdict([[a < 8 && w < 8, `σ_a = ${a}, σ_α = ${w}: ${a < 8 && w < 8 ? 'both below 8' : 'not both below 8'}`], [trusted(state), `health ${health(state).replace(/ [✓✗]$/, '')}`]]);
      },
    }],
    hint: 'Halve them both, a run at a time (σ_a and σ_α are in the basic parameters). Once it is lost, come back up by doubling.',
    answer: {
      steps: ['source=V102&filter.linear_accel_std=1&filter.angular_accel_std=1', 'source=V102&filter.linear_accel_std=2&filter.angular_accel_std=2'],
      why: 'At σ_a = σ_α = 1 the predictions miss the flight\'s jerks: the gate rejects the right measurements (4,713 rejected against 39), three stretches go blind and the health says NOT TRUSTED (Sim(3) ATE 1.97 %; at 0.5: 14,184 rejected, 4.37 %). At 2 it is trusted again (736 rejected, the gate\'s recovery inflating Q where it must; Sim(3) ATE 0.05 %), and at 4 only 84 are rejected: Q must cover the motion the model does not, and a little more costs less than too little.',
    },
  },
  {
    id: 'outliers',
    title: 'Rescue the room from outliers',
    start: 'source=room&corruption.outlier_fraction=0.1&filter.gate_chi2=null',
    task: 'One observation in ten is a random pixel, and with neither the χ² gate nor 1-point RANSAC they all go into the update: the filter loses the room (reprojection RMS 135 px, NOT TRUSTED).',
    parts: [{
      goal: 'Make the run trusted again, its path right (Sim(3) ATE under 0.5 % of the path), without touching the outliers (still 10 %).',
      check(state) {
        const other = otherSource(state, 'room', 'the room');
        if (other) return other;
        const fraction = state.params.corruption?.outlier_fraction;
        const ate = state.summary?.ateSim3OfPath;
        return verdict([
          [fraction === 0.1, `outliers ${fraction == null ? '—' : `${Math.round(100 * fraction)} %`}${fraction === 0.1 ? '' : ' (must stay 10 %)'}`],
          [trusted(state), `health ${health(state).replace(/ [✓✗]$/, '')}`],
          [ate != null && ate < 0.005, `Sim(3) ATE ${ate == null ? '—' : `${(100 * ate).toFixed(2)} %`} of the path (under 0.5 %)`],
        ]);
      },
    }],
    hint: 'An outlier lands hundreds of pixels from its prediction. Which of the filter\'s parameters rejects what lands far from its prediction? (RANSAC is another way.)',
    answer: {
      steps: ['source=room&corruption.outlier_fraction=0.1'],
      why: 'The χ² gate back at its default 5.99 rejects them (1,168 observations, Sim(3) ATE 0.11 %, trusted); RANSAC alone does it too (1,786 rejected, 0.15 %), and so does even a loose gate at χ² = 100 (1,152, 0.12 %): a random pixel is so far off that any gate sees it.',
    },
  },
  {
    id: 'noise-free-r',
    title: 'Perfect pixels: can R make NIS/dof 1?',
    start: 'source=room&noise.pixel_std=0',
    task: 'With no pixel noise at all and the filter\'s R still 1 px, the mean NIS/dof is 0.008, not 1. Is a smaller R the cure?',
    parts: [{
      goal: 'Shrink the measurement σ tenfold or more (0.1 px or under) on these noise-free pixels: the page checks that the innovations shrank with it (reprojection RMS under 0.01 px) and whether the NIS/dof is still under 0.05.',
      check(state) {
        const other = otherSource(state, 'room', 'the room');
        if (other) return other;
        const noise = state.params.noise?.pixel_std;
        const r = state.params.filter.pixel_std;
        const rms = state.summary?.reprojectionRms;
        const nis = state.summary?.meanNisPerDof;
        return verdict([
          [noise === 0, `pixel noise ${noise} px${noise === 0 ? '' : ' (must stay 0)'}`],
          [r <= 0.1, `R: σ = ${r} px (0.1 or under)`],
          [rms != null && rms < 0.01, `reprojection RMS ${f(rms, 4)} px (under 0.01)`],
          [nis != null && nis < 0.05, `mean NIS/dof ${f(nis, 3)}: ${nis < 0.05 ? 'still under 0.05' : 'not under 0.05'}`],
        ]);
      },
    }],
    hint: 'The NIS is νᵀS⁻¹ν with S = H P Hᵀ + R. If the filter trusts its measurements more, what happens to its estimate — and to ν?',
    answer: {
      steps: ['source=room&noise.pixel_std=0&filter.pixel_std=0.05'],
      why: 'At R = 0.05 px the reprojection RMS falls to 0.001 px and the mean NIS/dof is 0.007: it stays 0.007–0.008 from R = 1 px down to 0.005 px, and lowering Q too (σ_a = σ_α = 0.1) only brings it to 0.021. With no noise, what is left in the innovations is the filter\'s own approximation (the linearisation, the constant-velocity model), and a filter that trusts its pixels more fits them closer: ν shrinks as √S does. No R makes a noise-free run\'s NIS/dof 1 — the test checks a noise model, and here there is no noise to model.',
    },
  },
  {
    id: 'scale-features',
    title: 'How few features hold the scale?',
    start: 'source=room&filter.max_features=4',
    task: 'One camera cannot observe scale: the map\'s features carry it from frame to frame. With at most 4 features in the state the Sim(3) scale ends at 1.108 (11 % off) and the NEES is in its band on 24 % of frames.',
    parts: [{
      goal: 'With at most 8 features (max features), keep the Sim(3) scale within 5 % of 1 with the NEES inside its band on at least 90 % of frames, trusted. What is the fewest that does it?',
      check(state) {
        const other = otherSource(state, 'room', 'the room');
        if (other) return other;
        const n = state.params.filter.max_features;
        const s = state.summary?.sim3Scale;
        const band = state.summary?.neesInBand;
        return verdict([
          [n != null && n <= 8, `max features ${n ?? 'no cap'} (8 or fewer)`],
          [s != null && Math.abs(s - 1) <= 0.05, `Sim(3) scale ${f(s, 3)} (within 5 % of 1)`],
          [band != null && band >= 0.9, `NEES inside its band on ${band == null ? '—' : `${Math.round(100 * band)} %`} of frames (90 % or more)`],
          [trusted(state), `health ${health(state).replace(/ [✓✗]$/, '')}`],
        ]);
      },
    }],
    hint: 'Go up one at a time from 4 (max features is in the basic parameters), and do not stop at the first scale that looks right: watch the NEES too. One cap on the way is a trap.',
    answer: {
      steps: ['source=room&filter.max_features=7'],
      why: 'Seven features: Sim(3) scale 0.988, NEES 2.07 inside its band on 95 % of frames, and every cap measured from 7 up to the default 100 holds (8: 0.979, 91 %; 15: 0.994; 100: 1.034, 97 %). Below it the answer is not monotone: 5 holds the scale (1.043) but its NEES is in its band on only 87 % of frames, 6 loses the room (scale 0.683, NEES in the thousands, NOT TRUSTED), 3 and 4 are 6 % and 11 % off. Few features constrain the camera weakly, and the scale, which nothing observes, drifts with the errors they leave.',
    },
  },
  {
    id: 'xyz-far',
    title: 'Why does XYZ initialisation fail for far points?',
    start: 'source=corridor&compare=filter.initialization:xyz',
    task: 'The corridor filtered twice on the same tracks: features initialised in inverse depth (blue, the default: trusted, reprojection RMS 0.92 px) and straight in XYZ (orange): NOT TRUSTED, reprojection RMS 36 px, mean NEES 453. Its points reach far down the corridor.',
    parts: [{
      goal: 'Keep the comparison and make the XYZ run trusted too, with a reprojection RMS under 1.1 px, by changing only the depth prior a new feature starts with.',
      check(state) {
        const other = otherSource(state, 'corridor', 'the corridor');
        if (other) return other;
        const xyz = state.compare?.overrides?.some((o) => o.group === 'filter' && o.key === 'initialization' && o.value === 'xyz');
        const first = state.params.filter.initialization;
        if (!xyz || first === 'xyz') return { met: false, says: 'this run does not compare inverse depth with XYZ (compare=filter.initialization:xyz): Start sets it' };
        const c = state.compare;
        const rms = c.summary?.reprojectionRms;
        return verdict([
          [trusted(state), `inverse depth: ${health(state).replace(/ [✓✗]$/, '')}`],
          [c.health?.trusted === true, `XYZ: ${c.health ? (c.health.trusted ? 'trusted' : 'NOT TRUSTED') : '—'}`],
          [rms != null && rms < 1.1, `XYZ reprojection RMS ${f(rms, 3)} px (under 1.1) at σ_ρ = ${state.params.filter.inverse_depth_std} /m`],
        ]);
      },
    }],
    hint: 'A new feature\'s depth is 1/ρ with ρ = ρ₀ ± σ_ρ (0.1 ± 0.5 /m): its 2σ interval passes ρ = 0, a depth out to infinity. A Gaussian in XYZ cannot hold that. What if the prior were more confident? (σ_ρ is in the basic parameters.)',
    answer: {
      steps: ['source=corridor&filter.inverse_depth_std=0.05&compare=filter.initialization:xyz'],
      why: 'With σ_ρ = 0.05 /m the XYZ run is trusted (reprojection RMS 1.003 px; at 0.1: NOT TRUSTED, 1.81 px), and inverse depth hardly changes (0.915 px). But look at its NEES: 67.5, inside its band on 2 % of frames, Sim(3) ATE 0.54 % against 0.05 %, scale 0.875 against 0.999 — the health trusts it, the truth does not. XYZ works only by betting on a depth nobody has measured; inverse depth needs no bet: a Gaussian in ρ holds depths out to infinity, and the measurements narrow it as the camera moves (Civera, Davison & Montiel 2008).',
    },
  },
];

/** The exercise `id`, or undefined. */
export const exerciseById = (id) => EXERCISES.find((e) => e.id === id);

/** Empty progress: none active, none done, no part reached. */
export const emptyProgress = () => ({ active: null, done: [], reached: {} });

/**
 * The progress stored as `text` (STORAGE_KEY's value), read defensively: anything unreadable,
 * unknown ids or bad counts are dropped. {active: id or null, done: [ids], reached: {id: parts
 * reached}}.
 */
export function parseProgress(text) {
  const p = emptyProgress();
  let raw;
  try {
    raw = JSON.parse(text);
  } catch {
    return p;
  }
  if (!raw || typeof raw !== 'object') return p;
  if (typeof raw.active === 'string' && exerciseById(raw.active)) p.active = raw.active;
  if (Array.isArray(raw.done)) p.done = EXERCISES.map((e) => e.id).filter((id) => raw.done.includes(id));
  if (raw.reached && typeof raw.reached === 'object') {
    for (const e of EXERCISES) {
      const n = raw.reached[e.id];
      if (Number.isInteger(n) && n > 0) p.reached[e.id] = Math.min(n, e.parts.length);
    }
  }
  for (const id of p.done) p.reached[id] = exerciseById(id).parts.length;
  return p;
}

/** The progress as stored. */
export const progressText = (p) => JSON.stringify({ active: p.active, done: p.done, reached: p.reached });

/**
 * The exercise `exercise`, `reached` of its parts met, judged on `state`: {part (the index of
 * the part judged, or null when all are reached), ready (the run is done: a part is judged only
 * then), met, says (what the page measured against the goal, or why it waits)}.
 */
export function judge(exercise, reached, state) {
  if (reached >= exercise.parts.length) return { part: null, ready: Boolean(state?.done), met: true, says: 'every part done' };
  if (!state || !state.summary) return { part: reached, ready: false, met: false, says: 'waiting for the run to start' };
  if (!state.done) {
    const total = Number.isFinite(state.total) ? ` of ${state.total}` : '';
    return { part: reached, ready: false, met: false, says: `checked when the run ends (frame ${state.frames}${total})` };
  }
  return { part: reached, ready: true, ...exercise.parts[reached].check(state) };
}
