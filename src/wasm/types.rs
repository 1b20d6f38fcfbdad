//! The TypeScript names of every object that crosses the bindings, written into the `.d.ts` that
//! wasm-bindgen generates (a `typescript_custom_section`); the exported functions name them with
//! `unchecked_return_type` / `unchecked_param_type`, so that nothing crosses as `any`.
//!
//! They are written by hand after the Rust types they describe (the `Serialize` structs of
//! `ekf::frame`, `ekf::trace`, `run::runner`, `run::report`, `run::health`, `spec::param`, …, and
//! the bindings' own); `tests/npm.test.mjs` checks them against real values: it calls every
//! binding, writes each value as a TypeScript literal typed by its interface and runs `tsc
//! --strict` over it (a missing, extra or mistyped key fails).

use wasm_bindgen::prelude::*;

#[wasm_bindgen(typescript_custom_section)]
const TYPES: &str = r#"
/** A JSON value: a file format's section, a schema's default. */
export type JsonValue = null | boolean | number | string | JsonValue[] | { [key: string]: JsonValue };
/** A point or vector `[x, y, z]`. */
export type Vec3 = [number, number, number];
/** A unit quaternion `[w, x, y, z]`: world_from_camera for a camera's orientation. */
export type Quaternion = [number, number, number, number];
/** A 3×3 matrix, row-major. */
export type Matrix3 = [Vec3, Vec3, Vec3];
/** A row of a 7×7 matrix. */
export type Row7 = [number, number, number, number, number, number, number];
/** A 7×7 matrix, row-major: the covariance of the pose `(r, q)`. */
export type Matrix7 = [Row7, Row7, Row7, Row7, Row7, Row7, Row7];
/** `onProgress(done, total)` of the long calls. */
export type ProgressCallback = (done: number, total: number) => void;

/** One observation of a frame: a track id and its pixel. */
export interface Observation {
    feature: number;
    u: number;
    v: number;
}

/** Options of `runSlam`, `runSlamTracks` and the `Slam` and `Runner` constructors. */
export interface RunOptions {
    /** `id x y z` text of the true points (the map's error). */
    truthPoints?: string | null;
    /** Start from the truth's first two poses (`--init-from-truth`; needs the truth). */
    initFromTruth?: boolean;
    /** JSON of filter fields that replace the config's (`--filter`). */
    filter?: string | null;
    /** TUM text of the truth (the constructors; `runSlam` takes it as an argument). */
    truthTum?: string | null;
    /** The first frame, for `initFromTruth` in the constructors (default: the truth's first). */
    firstFrame?: number | null;
}

/** What `simulate` gives: the files `monoslam simulate` writes. */
export interface Simulation {
    /** The track file. */
    tracks: string;
    /** The camera's true path, TUM. */
    truthTum: string;
    /** The true points, `id x y z`. */
    truthPoints: string;
}

/** A built-in scene. */
export interface BuiltinScene {
    name: string;
    description: string;
}

/** A frame of `parseTracks`. */
export interface ParsedFrame {
    frame: number;
    /** `[feature, u, v]` triples. */
    observations: [number, number, number][];
}

/** `parseTracks`: the frames and their counts. */
export interface ParsedTracks {
    frames: ParsedFrame[];
    observations: number;
    features: number;
    firstFrame: number;
    lastFrame: number;
}

/** A true pose of `parseTruth`. */
export interface TruthPose {
    frame: number;
    position: Vec3;
    rotation: Quaternion;
}

/** A point of `parsePoints`: `[id, x, y, z]`. */
export type PointRow = [number, number, number, number];

/** A pinhole camera's intrinsics. */
export interface CameraIntrinsics {
    width: number;
    height: number;
    fx: number;
    fy: number;
    cx: number;
    cy: number;
}

/** `parseConfig`: the camera and the parameters the page shows. */
export interface ParsedConfig {
    camera: CameraIntrinsics;
    fps: number;
    pixelStd: number;
    gateChi2: number | null;
}

/** A parameter's kind in a schema. */
export type FieldKind = 'number' | 'int' | 'bool' | 'vec3' | 'quat' | 'choice' | 'section';

/** One parameter of a schema (`filterSchema`, `sceneSchema`, `trackerSchema`). */
export interface FieldSchema {
    /** The JSON key. */
    key: string;
    label: string;
    /** Its unit, `""` for none. */
    unit: string;
    /** One sentence of what it does. */
    hint: string;
    kind: FieldKind;
    /** For a parameter that may be `null`: what `null` means. */
    nullable: string | null;
    default: JsonValue;
    /** The value a `null`-default field offers when switched on. */
    suggest: JsonValue;
    min: number | null;
    max: number | null;
    minExclusive: boolean;
    maxExclusive: boolean;
    /** Shown before "Advanced". */
    basic: boolean;
    /** A section's own fields. */
    fields: FieldSchema[] | null;
    /** The values of a `choice`. */
    choices?: string[];
}

/** `sceneSchema`: the scene's parameter groups. */
export interface SceneSchema {
    camera: FieldSchema[];
    noise: FieldSchema[];
    corruption: FieldSchema[];
}

/** `sceneNoise`: a scene's simulated noise and corruption, every value given. */
export interface SceneNoise {
    noise: { pixel_std: number; seed: number };
    corruption: {
        outlier_fraction: number;
        outlier_seed: number;
        dropout_fraction: number;
        dropout_seed: number;
        swap_count: number;
        swap_max_distance: number;
        swap_seed: number;
    };
}

/** A `"filter"` section, every field given (the file format's snake_case keys; `filterSchema`
 * lists them). */
export type FilterSection = { [key: string]: JsonValue };

/** Options of `sceneFromTrajectory`. */
export interface TrajectorySceneOptions {
    start?: number | null;
    frames?: number | null;
    points?: number | null;
    seed?: number | null;
    pixelStd?: number | null;
}

/** `sceneFromTrajectory`: the scene file and what it holds. */
export interface TrajectoryScene {
    /** The scene file (JSON text). */
    scene: string;
    frames: number;
    fps: number;
    points: number;
    medianVisible: number;
    irregularSteps: number;
}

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

/** `TrackSet.stats`. */
export interface TrackSetStats {
    observations: number;
    features: number;
    frames: number;
    firstFrame: number;
    lastFrame: number;
}

/** `Tracker.track`: a frame's tracks as parallel arrays. */
export interface TrackedFrame {
    frame: number;
    ids: number[];
    u: number[];
    v: number[];
}

/** `Tracker.stats`: the tracker's counts so far. */
export interface TrackerStats {
    frames: number;
    started: number;
    followed: number;
    lostForwardBackward: number;
    lostLowTexture: number;
    lostOutOrDiverged: number;
    lostGate: number;
    lostDissimilar: number;
}

/** Options of `tuneTracks`. */
export interface TuneOptions {
    /** JSON of filter fields that replace the config's. */
    filter?: string | null;
    /** Frames per run (default 600, 0 for all). */
    maxFrames?: number | null;
}

/** A candidate of `tuneTracks`. */
export interface TuneCandidate {
    stage: number;
    accelStd: number;
    pixelStd: number;
    frames: number;
    meanNis: number | null;
    rejectedShare: number;
    blindFrames: number;
    lostFrames: number;
    reprojectionRms: number | null;
    error: string | null;
    admissible: boolean;
    score: number | null;
}

/** `tuneTracks`: the suggestion and every candidate behind it. */
export interface Tuning {
    candidates: TuneCandidate[];
    /** The index of the chosen one in `candidates`. */
    chosen: number;
    expectedNis: number;
    /** Whether the chosen candidate is admissible. */
    admissible: boolean;
    /** The whole suggested `"filter"` section. */
    filter: FilterSection;
}

/** A dataset folder's layout. */
export type DatasetLayout = 'tum' | 'euroc';

/** `datasetPlan`: a dataset folder's files (each a path, or `null`). */
export interface DatasetPlan {
    layout: DatasetLayout;
    layoutName: string;
    folder: string;
    list: string;
    imageDir: string;
    calibration: string | null;
    truth: string | null;
    truthSensor: string | null;
    camera: string | null;
}

/** The texts of a plan's files, for `datasetFromTexts`. */
export interface DatasetTexts {
    list: string;
    calibration?: string | null;
    truth?: string | null;
    truthSensor?: string | null;
    camera?: string | null;
}

/** A dataset's truth. */
export interface DatasetTruth {
    file: string;
    withPose: number;
    /** TUM at the images' timestamps. */
    tum: string;
    /** TUM at `frame / fps`. */
    frameTum: string;
}

/** `datasetFromTexts`: a dataset folder read. */
export interface Dataset {
    layout: DatasetLayout;
    layoutName: string;
    list: string;
    images: string[];
    frames: number[];
    timestamps: number[];
    fps: number;
    skipped: number;
    calibration: string | null;
    /** The run's config file (JSON text). */
    config: string | null;
    configFrom: string | null;
    /** The filter fields the dataset sets. */
    filter: FilterSection;
    truth: DatasetTruth | null;
}

/** `Experiment.run`: one run of a sweep. */
export interface ExperimentRun {
    /** Its summary row (CSV). */
    row: string;
    framesCsv: string;
    id: string;
    point: number;
    seed: number | null;
    diverged: boolean;
}

/** `experimentBand`: the mean and 5–95 % band of a column over runs. */
export interface Band {
    frames: number[];
    mean: number[];
    low: number[];
    high: number[];
}

/** `experimentAneesInBand`. */
export interface AneesInBand {
    runs: number;
    dof: number;
    low: number;
    high: number;
    frames: number;
    inside: number;
    share: number;
}

/** `spread`: mean and 5 % and 95 % quantiles. */
export interface Spread {
    mean: number;
    low: number;
    high: number;
    n: number;
}
"#;
