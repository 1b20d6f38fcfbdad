// One frame's step in stages, as the library traced it (the wasm Runner's `stepTracksTraced`:
// src/ekf/trace.rs): for each stage, what the views draw (an estimate-like object: the camera and
// the map after the stage, and the frame's observations as they stand then) and what the page
// says beside it (the stage's equation with this frame's numbers). Every number is the trace's;
// this file only picks and formats them. No DOM.

/** The stages' titles and what each does, by `detail.stage`. */
export const STAGES = {
  prediction: {
    title: 'prediction',
    what: 'The camera moves by the constant-velocity model over Δt; its covariance grows by the process noise. With the observability-constrained filter (the default) the covariance is then carried onto the directions one camera cannot observe at the predicted mean, which can move a σ either way.',
    equation: 'x⁻ = f(x, Δt):  r⁻ = r + v Δt,  q⁻ = q ⊗ q(ω Δt),  v⁻ = v,  ω⁻ = ω\nP⁻ = F P Fᵀ + G Q Gᵀ',
  },
  predicted: {
    title: 'predicted measurements',
    what: 'Each observed feature of the state is projected from the predicted camera: the cross is h(x⁻), the ellipse 2σ of its innovation covariance S.',
    equation: 'h = h(x⁻),  ν = z − h\nS = H P⁻ Hᵀ + R   (H = ∂h/∂x at x⁻, R = σ² I)',
  },
  gate: {
    title: 'the χ² gate',
    what: 'Each innovation is tested on its own against the χ² gate (2 dof): those outside (red crosses) are left out of the update.',
    equation: 'd² = νᵀ S⁻¹ ν   → rejected if d² > the gate\n(χ² with 2 dof: 5.99 is its 95 % point, 13.8 its 99.9 %)',
  },
  ransac: {
    title: '1-point RANSAC',
    what: 'Hypotheses: the state updated with one random measurement; the one that predicts the most measurements within the threshold wins, and its support are the low-innovation inliers (yellow dots; the others wait, blue).',
    equation: 'x̂ᵢ = x⁻ + Kᵢ νᵢ   (one measurement i)\nsupport(i) = { j : ‖zⱼ − hⱼ(x̂ᵢ)‖ < threshold }\nhypotheses n = ⌈log(1 − p) / log(ε)⌉, ε the outlier share',
  },
  update: {
    title: 'the update',
    what: 'The EKF update with the measurements that passed: the state moves (the crosses go to h(x⁺), nearer their observations) and the covariance shrinks.',
    equation: 'K = P⁻ Hᵀ S⁻¹\nx⁺ = x⁻ + K ν\nP⁺ = P⁻ − K S Kᵀ   (= (I − K H) P⁻)\nNIS = νᵀ S⁻¹ ν',
  },
  low: {
    title: 'the low-innovation update',
    what: 'The EKF update with RANSAC\'s low-innovation inliers only: the state moves, the covariance shrinks; the other measurements are predicted again from it next.',
    equation: 'K = P⁻ H_lᵀ S_l⁻¹,  x⁺ = x⁻ + K ν_l,  P⁺ = P⁻ − K S_l Kᵀ',
  },
  rescue: {
    title: 'the high-innovation rescue',
    what: 'The measurements RANSAC left out are predicted again from the updated state; those now within the gate are rescued (a second update), the rest rejected (orange rings).',
    equation: 'ν_h = z_h − h(x⁺),  d² = ν_hᵀ S_h⁻¹ ν_h < χ² gate → rescued\nx⁺⁺ = x⁺ + K_h ν_h,  P⁺⁺ = P⁺ − K_h S_h K_hᵀ',
  },
  map: {
    title: 'map management',
    what: 'Features unseen too long are deleted; inverse-depth features whose linearity index fell below the threshold become XYZ; new features start as inverse-depth rays from the camera (green squares; their depth interval drawn in the map views).',
    equation: 'L = 4 σ_d |cos α| / d,  σ_d = σ_ρ / ρ²   → XYZ when L < threshold\nnew: y = (r, θ, φ, ρ₀),  p = r + m(θ, φ) / ρ,  ρ ∈ ρ₀ ± 2σ_ρ',
  },
};

/** The key in STAGES of stage `stage` (a trace's stage). */
export function stageKey(stage) {
  const d = stage.detail;
  if (d.stage === 'update') return d.lowInnovation ? 'low' : 'update';
  return d.stage;
}

/** What the views draw at stage `k` of `trace`: an estimate-like object ({frame, position,
 * rotation, map, measurements, …}) whose observations stand as they do after that stage, their
 * innovations (and the ellipses of S) drawn `magnify` times larger about the observation;
 * `final`: the step's estimate (the reply's `latest`); `feature`: the one highlighted. */
export function stageView(trace, k, final, { magnify = 1, feature = null } = {}) {
  const stage = trace.stages[k];
  const key = stageKey(stage);
  const predicted = trace.stages.find((s) => s.detail.stage === 'predicted')?.detail.measurements ?? [];
  const order = trace.stages.slice(0, k + 1).map(stageKey);
  const gate = trace.stages.find((s) => s.detail.stage === 'gate')?.detail;
  const passed = new Set(gate?.passed ?? []);
  const ransac = order.includes('ransac') ? trace.stages.find((s) => s.detail.stage === 'ransac').detail : null;
  const support = new Set(ransac?.support ?? []);
  // The pixels predicted again after the last update so far.
  const moved = new Map();
  for (const s of trace.stages.slice(0, k + 1)) {
    for (const r of s.detail.reprojected ?? []) if (r.pixel) moved.set(r.feature, r.pixel);
  }
  const finalStatus = new Map(final.measurements.map((m) => [m.feature, m.status]));
  const measurements = predicted.map((m) => {
    const withPrediction = m.predicted && m.innovationCovariance;
    let status;
    if (key === 'prediction') status = 'observed';
    else if (!withPrediction) status = key === 'map' ? finalStatus.get(m.feature) ?? m.status : m.status === 'unpredictable' ? 'unpredictable' : 'ignored';
    else if (key === 'predicted') status = 'predicted';
    else if (order.includes('rescue') || key === 'map') status = finalStatus.get(m.feature) ?? m.status;
    else if (ransac) status = support.has(m.feature) ? 'accepted' : passed.has(m.feature) ? 'predicted' : 'rejected_by_gate';
    else status = passed.has(m.feature) ? 'accepted' : 'rejected_by_gate';
    const out = { feature: m.feature, observed: m.observed, status };
    if (withPrediction && key !== 'prediction') {
      const h = moved.get(m.feature) ?? m.predicted;
      out.predicted = magnified(m.observed, h, magnify);
      const s2 = magnify * magnify;
      out.innovationCovariance = m.innovationCovariance.map((row) => row.map((v) => v * s2));
      out.chi2 = m.chi2;
    }
    return out;
  });
  return {
    ...final,
    position: stage.camera.position,
    rotation: stage.camera.rotation,
    map: stage.map,
    measurements,
    highlight: feature,
    rays: key === 'map' ? stage.detail.initialised.map((f) => ray(f)) : [],
  };
}

/** The pixel drawn for prediction `h` of observation `z` with the innovation magnified: z − k ν. */
function magnified(z, h, k) {
  return [z[0] - k * (z[0] - h[0]), z[1] - k * (z[1] - h[1])];
}

/** A new feature's ray over its depth interval (the trace's): {feature, from, to, open}. */
function ray(f) {
  const [near, far] = f.depthInterval;
  // Open beyond (ρ − 2σ ≤ 0): drawn to 4 times the depth of ρ.
  const end = far ?? 4 / f.inverseDepth;
  const at = (d) => f.anchor.map((a, i) => a + d * f.direction[i]);
  return { feature: f.feature, from: at(near), to: at(end), open: far == null };
}

const fmt = (v, digits = 3) => (v == null || !Number.isFinite(v) ? '—' : Number(v).toPrecision(digits));
const vec = (v, digits = 3) => `(${v.map((x) => fmt(x, digits)).join(', ')})`;

/** The features a learner can pick at this frame (those with a prediction), in order. */
export function predictedFeatures(trace) {
  const predicted = trace.stages.find((s) => s.detail.stage === 'predicted')?.detail.measurements ?? [];
  return predicted.filter((m) => m.predicted).map((m) => m.feature);
}

/** What the page says at stage `k`: {key, title, what, equation, numbers: [[label, value]]}, the
 * numbers this frame's (of `feature` where a stage has one per feature). */
export function stageText(trace, k, feature = null) {
  const stage = trace.stages[k];
  const key = stageKey(stage);
  const d = stage.detail;
  const spec = STAGES[key];
  const numbers = [];
  const predicted = trace.stages.find((s) => s.detail.stage === 'predicted')?.detail.measurements ?? [];
  const m = predicted.find((x) => x.feature === feature && x.predicted);
  const sigma = (c) => vec(c.positionStd);
  const before = trace.stages[k - 1]?.camera;
  switch (key) {
    case 'prediction':
      numbers.push(['Δt', `${fmt(d.dt)} s`], ['r before', `${vec(d.before.position)} m`], ['v', `${vec(d.before.velocity)} m/s`],
        ['r⁻ = r + v Δt', `${vec(stage.camera.position)} m`], ['σ of r before', `${sigma(d.before)} m`], ['σ of r after', `${sigma(stage.camera)} m`]);
      if (d.recoveries) numbers.push(['recovery rounds', `${d.recoveries} (Q inflated ×9 each: most predictions fell outside the gate)`]);
      break;
    case 'predicted':
      numbers.push(['predicted', String(predicted.filter((x) => x.predicted).length)], ['not in the state', String(predicted.filter((x) => !x.predicted).length)]);
      if (m) {
        numbers.push([`z (feature ${feature})`, `${vec(m.observed, 5)} px`], ['h(x⁻)', `${vec(m.predicted, 5)} px`],
          ['ν = z − h', `${vec([m.observed[0] - m.predicted[0], m.observed[1] - m.predicted[1]])} px`],
          ['S', `[[${m.innovationCovariance[0].map((v) => fmt(v)).join(', ')}], [${m.innovationCovariance[1].map((v) => fmt(v)).join(', ')}]] px²`]);
      }
      break;
    case 'gate':
      numbers.push(['gate χ²', d.threshold == null ? 'none (every prediction passes)' : fmt(d.threshold, 4)], ['passed', String(d.passed.length)], ['rejected', String(d.rejected.length)]);
      if (m) numbers.push([`d² (feature ${feature})`, `${fmt(m.chi2)} → ${d.rejected.includes(feature) ? 'rejected' : 'passed'}`]);
      break;
    case 'ransac': {
      const best = d.best == null ? null : d.hypotheses[d.best];
      numbers.push(['hypotheses drawn', String(d.hypotheses.length)], ['threshold', `${fmt(d.thresholdPx)} px`],
        ['best', best ? `from feature ${best.feature}: ${best.support} supporting` : '—'], ['low-innovation inliers', String(d.support.length)]);
      break;
    }
    case 'update':
    case 'low':
      numbers.push(['measurements', String(d.features.length)], ['NIS', fmt(d.nis, 4)], ['dof', String(d.dof)], ['NIS / dof', d.dof ? fmt(d.nis / d.dof) : '—']);
      if (before) {
        numbers.push(['camera moved (x⁺ − x⁻)', `${vec(stage.camera.position.map((v, i) => v - before.position[i]))} m`],
          ['σ of r', `${sigma(before)} → ${sigma(stage.camera)} m`]);
      }
      break;
    case 'rescue':
      numbers.push(['rescued', String(d.rescued.length)], ['rejected by RANSAC', String(d.rejected.length)], ['NIS of the rescued', fmt(d.nis, 4)]);
      break;
    case 'map': {
      const converted = d.linearity.filter((l) => l.converted);
      numbers.push(['deleted', d.deleted.length ? `${d.deleted.length} (feature${d.deleted.length > 1 ? 's' : ''} ${d.deleted.join(', ')})` : 'none'],
        ['linearity threshold', fmt(d.linearityThreshold)],
        ['converted to XYZ', converted.length ? converted.map((l) => `${l.feature} (L ${fmt(l.index)})`).join(', ') : 'none'],
        ['new features', String(d.initialised.length)]);
      const l = d.linearity.find((x) => x.feature === feature);
      if (l) numbers.push([`L (feature ${feature})`, `${fmt(l.index)} ${l.converted ? '< threshold: converted' : '≥ threshold: stays inverse depth'}`]);
      const f = d.initialised[0];
      if (f) {
        const [near, far] = f.depthInterval;
        numbers.push([`new feature ${f.feature}: ρ ± σ_ρ`, `${fmt(f.inverseDepth)} ± ${fmt(f.inverseDepthStd)} 1/m`], ['its depth, 95 %', `${fmt(near)} m to ${far == null ? '∞' : `${fmt(far)} m`}`]);
      }
      break;
    }
  }
  return { key, title: spec.title, what: spec.what, equation: spec.equation, numbers };
}
