//! The TypeScript names of what a run gives: a step's estimate and measurements, its trace in
//! stages, the live rows and summary, the health and the report (see `types.rs`).

use wasm_bindgen::prelude::*;

#[wasm_bindgen(typescript_custom_section)]
const TYPES: &str = r#"
/** A feature's parametrisation in the state. */
export type Parametrization = 'inverse_depth' | 'xyz';

/** What became of an observation. */
export type MeasurementStatus =
    | 'accepted'
    | 'rejected_by_gate'
    | 'rejected_by_ransac'
    | 'unpredictable'
    | 'initialised'
    | 'ignored';

/** One observation of a frame with its prediction (before the update). */
export interface MeasurementInfo {
    feature: number;
    observed: [number, number];
    predicted: [number, number] | null;
    /** `H P Hᵀ + R`, px², row-major. */
    innovationCovariance: [[number, number], [number, number]] | null;
    chi2: number | null;
    status: MeasurementStatus;
}

/** A feature of the map in XYZ. */
export interface MapPoint {
    id: number;
    kind: Parametrization;
    /** `null` for an inverse-depth feature at or beyond infinity. */
    position: Vec3 | null;
    /** The position's 3×3 covariance. */
    covariance: Matrix3 | null;
    inverseDepth: number | null;
    firstFrame: number;
    lastMeasured: number;
}

/** An inverse-depth feature of the state with its linearity. */
export interface InverseDepthState {
    id: number;
    /** `(x, y, z, θ, φ, ρ)`. */
    y: [number, number, number, number, number, number];
    inverseDepthStd: number;
    linearityIndex: number;
}

/** The filter's estimate after a frame (`Slam.step`, and `Runner.step`'s `estimate`). */
export interface FrameEstimate {
    frame: number;
    /** Camera position r^W. */
    position: Vec3;
    /** Camera orientation q^WC. */
    rotation: Quaternion;
    velocity: Vec3;
    angularVelocity: Vec3;
    /** Covariance of `(r, q)`, 7×7: its first 3×3 block is the position's. */
    poseCovariance: Matrix7;
    /** The filter's relative σ of its metric scale (`null` at the start). */
    scaleStd: number | null;
    featuresInState: number;
    inverseDepthFeatures: number;
    measured: number;
    rejected: number;
    rejectedByGate: number;
    rejectedByRansac: number;
    unpredictable: number;
    initialised: number;
    converted: number;
    deleted: number;
    recoveries: number;
    nis: number | null;
    nisDof: number;
    reprojectionRms: number | null;
    measurements: MeasurementInfo[];
    map: MapPoint[];
    inverseDepthStates: InverseDepthState[];
}

/** A frame's values for plots (`Runner.step`'s `row`). */
export interface LiveRow {
    frame: number;
    position: Vec3;
    reprojectionRms: number | null;
    nisDof: number;
    nisPerDof: number | null;
    nisLow: number | null;
    nisHigh: number | null;
    positionError: number | null;
    nees: number | null;
    neesLow: number;
    neesHigh: number;
    featuresInState: number;
    inverseDepth: number;
    measured: number;
    rejected: number;
    rejectedByGate: number;
    rejectedByRansac: number;
    unpredictable: number;
    deleted: number;
    scale: number | null;
    scaleStd: number | null;
    scaleLow: number | null;
    scaleHigh: number | null;
    positionStd: number;
    scaleError: number | null;
}

/** `Runner.step`: one frame stepped. */
export interface Step {
    estimate: FrameEstimate;
    row: LiveRow;
    /** Features the step deleted, at their estimate before it. */
    retired: MapPoint[];
}

/** The camera between two stages of a step. */
export interface CameraSnapshot {
    position: Vec3;
    rotation: Quaternion;
    velocity: Vec3;
    angularVelocity: Vec3;
    positionCovariance: Matrix3;
    positionStd: Vec3;
}

/** A new feature's initialisation. */
export interface NewFeature {
    feature: number;
    anchor: Vec3;
    direction: Vec3;
    inverseDepth: number;
    inverseDepthStd: number;
    depthInterval: [number, number | null];
}

/** A feature's reprojection after an update. */
export interface Reprojection {
    feature: number;
    pixel: [number, number] | null;
}

/** What a stage of a step decided, by its `stage`. */
export type StageDetail =
    | { stage: 'prediction'; dt: number; before: CameraSnapshot; recoveries: number }
    | { stage: 'predicted'; measurements: MeasurementInfo[] }
    | { stage: 'gate'; threshold: number | null; passed: number[]; rejected: number[] }
    | {
          stage: 'ransac';
          hypotheses: { feature: number; support: number }[];
          best: number | null;
          support: number[];
          thresholdPx: number;
      }
    | { stage: 'update'; features: number[]; nis: number; reprojected: Reprojection[]; dof: number; lowInnovation: boolean }
    | { stage: 'rescue'; rescued: number[]; rejected: number[]; nis: number; reprojected: Reprojection[] }
    | {
          stage: 'map';
          deleted: number[];
          linearity: { feature: number; index: number; converted: boolean }[];
          linearityThreshold: number;
          initialised: NewFeature[];
      };

/** A stage of a traced step: the camera and the map after it, and its decisions. */
export interface TraceStage {
    camera: CameraSnapshot;
    map: MapPoint[];
    detail: StageDetail;
}

/** A step in stages. */
export interface StepTrace {
    frame: number;
    stages: TraceStage[];
}

/** `Runner.stepTracksTraced`: the step and its stages. */
export interface TracedStep extends Step {
    trace: StepTrace;
}

/** A feature of the state and where it sits in it. */
export interface StateFeature {
    id: number;
    kind: Parametrization;
    /** Its first entry in the state vector. */
    offset: number;
    firstFrame: number;
    lastMeasured: number;
}

/** `Runner.stateLayout`: the state's size and its features (the camera's 13 entries first). */
export interface StateLayout {
    dim: number;
    features: StateFeature[];
}

/** `Runner.summary`: the run so far in numbers. */
export interface LiveSummary {
    frames: number;
    reprojectionRms: number | null;
    meanNisPerDof: number | null;
    nisInBand: number | null;
    meanNees: number | null;
    neesInBand: number | null;
    ateRaw: number | null;
    ateSim3: number | null;
    sim3Scale: number | null;
    trajectoryLength: number | null;
    ateSim3OfPath: number | null;
    rejected: number;
    rejectedByGate: number;
    rejectedByRansac: number;
    unpredictable: number;
    featuresInState: number;
    deleted: number;
    error: string | null;
}

/** What a warning is about. */
export type WarningKind =
    | 'blind'
    | 'rejections'
    | 'inconsistent'
    | 'lost'
    | 'overconfident'
    | 'recoveries'
    | 'failed'
    | 'state_limit'
    | 'slow_steps';

/** One warning about a run. */
export interface Warning {
    kind: WarningKind;
    /** The first and last frames it concerns. */
    frames: [number, number];
    message: string;
}

/** Whether a run can be trusted, and why not (the report's `health`; snake_case keys). */
export interface Health {
    blind_frames: number;
    rejected_share: number | null;
    recovery_frames: number;
    trusted: boolean;
    warnings: Warning[];
}

/** `Runner.scaleSoFar`. */
export interface ScaleSoFar {
    scale: number | null;
    scaleStd: number | null;
    in2sigma: number | null;
}

/** One line of the report's `per_frame`. */
export interface FrameReport {
    frame: number;
    position: Vec3;
    rotation: Quaternion;
    features_in_state: number;
    measured: number;
    rejected: number;
    rejected_by_gate: number;
    rejected_by_ransac: number;
    recoveries: number;
    reprojection_rms: number | null;
    nis: number | null;
    nis_dof: number;
    position_error: number | null;
    nees: number | null;
    nees_orientation: number | null;
    nees_pose: number | null;
    scale_std: number | null;
    scale: number | null;
}

/** The report's summary numbers; those that need the truth are `null` without it. */
export interface Metrics {
    frames: number;
    trajectory_length: number | null;
    ate_rmse: number | null;
    ate_rmse_sim3: number | null;
    sim3_scale: number | null;
    map_rmse_sim3: number | null;
    map_points: number;
    reprojection_rms: number | null;
    mean_nis: number | null;
    mean_nees: number | null;
    mean_nees_orientation: number | null;
    mean_nees_pose: number | null;
    scale: number | null;
    scale_std: number | null;
    scale_in_2sigma: number | null;
    settle_frames: number;
    reprojection_rms_settled: number | null;
    mean_nis_settled: number | null;
    mean_nees_settled: number | null;
    rejected: number;
    rejected_by_gate: number;
    rejected_by_ransac: number;
}

/** The run's time, ms. */
export interface Timing {
    total_ms: number;
    step_ms_median: number;
    step_ms_max: number;
}

/** `runSlam`: the report of `monoslam run --report` (the file's snake_case keys). */
export interface Report {
    metrics: Metrics;
    per_frame: FrameReport[];
    timing: Timing;
    /** The numerical failure that ended the run early. */
    error: string | null;
    health: Health;
}
"#;
