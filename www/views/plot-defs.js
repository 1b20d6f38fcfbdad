// The plots' definitions (plots.js draws them): each plot's id, title, definition (its hint, shown
// under it and to assistive technology) and series, with their colours: Okabe & Ito's palette.

/** The series' colours: Okabe & Ito's palette (told apart with any of the common colour vision
 * deficiencies); within a plot no two series share one. */
export const OKABE_ITO = { orange: '#e69f00', sky: '#56b4e9', green: '#009e73', yellow: '#f0e442', blue: '#0072b2', vermillion: '#d55e00', purple: '#cc79a7', black: '#000000' };
export const BAND_FILL = 'rgba(46, 160, 67, 0.13)';
const BAND_STROKE = 'rgba(46, 160, 67, 0.8)';
/** The truth's scale, 1, on the scale plot (black: apart from both runs' colours). */
const TRUTH_STROKE = OKABE_ITO.black;

/** The plots: `series` name columns of series.js's `Series` (`constant`: a horizontal line at
 * that value instead); `band` names the [high, low] series keys between which the 95 % band is
 * filled. Comparing two runs, a series marked `perRun` is drawn once per run in the run's colour
 * (labelled by the run, or `runLabel(run)`), its bands (`bandFill`) per run too; the others once,
 * from the first run (`firstRun`: named so in the legend, as the NIS band, whose dof is the first
 * run's); `compare: 'first'` plots only the first run (the caption says so); `compareSeries`,
 * when comparing, replaces `series` (fewer lines, per run). `legend: false`: not in the legend
 * (a band's edges). */
export const PLOTS = [
  {
    id: 'plot-error', title: 'Position error (m)', truthOnly: true,
    hint: '|r̂ − r|: the estimated camera position minus the true one, in the world frame, unaligned (as the CLI\'s position_error)',
    series: [{ key: 'positionError', label: 'error', stroke: OKABE_ITO.vermillion, perRun: true }],
  },
  {
    id: 'plot-reprojection', title: 'Reprojection RMS (px)',
    hint: 'RMS over the u and v coordinates of the measured features of z − h(x) after the update',
    series: [{ key: 'reprojectionRms', label: 'RMS', stroke: OKABE_ITO.blue, perRun: true }],
  },
  {
    id: 'plot-nis', title: 'NIS / dof, with its 95 % band',
    hint: 'νᵀS⁻¹ν of the update divided by its n = 2 × measured degrees of freedom; the band is [χ²₀.₀₂₅(n)/n, χ²₀.₉₇₅(n)/n], frame by frame',
    series: [
      { key: 'nisPerDof', label: 'NIS/dof', stroke: OKABE_ITO.blue, perRun: true },
      { key: 'nisLow', label: '2.5 %', stroke: BAND_STROKE, dash: [4, 3], width: 1, firstRun: true },
      { key: 'nisHigh', label: '97.5 %', stroke: BAND_STROKE, dash: [4, 3], width: 1, firstRun: true },
    ],
    band: ['nisHigh', 'nisLow'],
  },
  {
    id: 'plot-nees', title: 'Position NEES (log), with its 95 % band', truthOnly: true, log: true,
    hint: 'eᵀ P_rr⁻¹ e with e = estimated − true position and P_rr the position block of the covariance; band [χ²₀.₀₂₅(3), χ²₀.₉₇₅(3)] = [0.22, 9.35]',
    series: [
      { key: 'nees', label: 'NEES', stroke: OKABE_ITO.vermillion, perRun: true },
      { key: 'neesLow', label: '2.5 %', stroke: BAND_STROKE, dash: [4, 3], width: 1 },
      { key: 'neesHigh', label: '97.5 %', stroke: BAND_STROKE, dash: [4, 3], width: 1 },
    ],
    band: ['neesHigh', 'neesLow'],
  },
  {
    id: 'plot-scale', title: 'Metric scale (estimate ÷ truth), with the filter\'s 2σ', truthOnly: true,
    hint: 'the distance from the start, estimated over true (the report\'s scale; 1: the true scale), and the band the filter claims for it, ±2σ with σ its own scale_std (the σ of that distance over the distance, from P); the truth lies inside the 2σ when the band covers the line at 1',
    series: [
      { key: 'scale', label: 'scale', stroke: OKABE_ITO.blue, perRun: true, runLabel: (run) => `${run} ± 2σ`, bandFill: 'rgba(0, 114, 178, 0.14)' },
      { key: 'scaleLow', label: '−2σ', stroke: 'rgba(0, 114, 178, 0.5)', width: 1, perRun: true, legend: false },
      { key: 'scaleHigh', label: '+2σ', stroke: 'rgba(0, 114, 178, 0.5)', width: 1, perRun: true, legend: false },
      { key: 'one', label: 'truth (1)', stroke: TRUTH_STROKE, dash: [5, 3], width: 1, constant: 1 },
    ],
    band: ['scaleHigh', 'scaleLow'],
    // 0 to 2 at most: near the start the distance is small and its relative σ huge.
    yRange: (min, max) => [Math.max(0, Math.min(min ?? 1, 0.8)), Math.min(Math.max(max ?? 1, 1.2), 2)],
  },
  {
    id: 'plot-sigma', title: 'Position error against its σ (m, log)', truthOnly: true, log: true,
    hint: 'the position error |r̂ − r| (as above), the σ the filter claims for its position, √(tr P_rr) from its covariance, and the error of its distance from the start, |d̂ − d|: the part of the error a wrong scale makes. Where the error runs above σ the NEES (about error² / σ²) leaves its band; where the scale\'s error is most of it, the filter is wrong about the one thing a single camera cannot see',
    series: [
      { key: 'positionError', label: 'error', stroke: OKABE_ITO.vermillion, perRun: true },
      { key: 'positionStd', label: 'σ from P', stroke: OKABE_ITO.blue, perRun: true, dash: [5, 3] },
      { key: 'scaleError', label: 'scale error |d̂ − d|', stroke: OKABE_ITO.green, width: 1 },
    ],
  },
  {
    id: 'plot-features', title: 'Features',
    hint: 'in the state (of which in inverse depth), measured in the update, rejected (by the gate, RANSAC or unpredictable), of which by RANSAC',
    // The counts often coincide (every feature in inverse depth, every one measured; none
    // rejected): the lines are drawn widest first, each on the one under it, so that a line on
    // another shows as a stripe inside it.
    series: [
      { key: 'featuresInState', label: 'in state', stroke: OKABE_ITO.sky, width: 5 },
      { key: 'inverseDepth', label: 'inv. depth', stroke: OKABE_ITO.orange, width: 2.5 },
      { key: 'measured', label: 'measured', stroke: OKABE_ITO.green, width: 1.5 },
      { key: 'rejected', label: 'rejected', stroke: OKABE_ITO.vermillion, width: 4 },
      { key: 'rejectedByRansac', label: 'by RANSAC', stroke: OKABE_ITO.purple, width: 1.5, dash: [4, 3] },
    ],
    // Comparing: the features in the state (solid) and the rejected ones (dashed), per run in its colour.
    compareSeries: [
      { key: 'featuresInState', label: 'in state', width: 2, perRun: true },
      { key: 'rejected', label: 'rejected', width: 1.5, dash: [4, 3], perRun: true },
    ],
  },
];
