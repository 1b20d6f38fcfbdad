//! The TypeScript names of the tools' objects: track sets, the tracker, `tune`, dataset folders and
//! experiments (see `types.rs`).

use wasm_bindgen::prelude::*;

#[wasm_bindgen(typescript_custom_section)]
const TYPES: &str = r#"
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
