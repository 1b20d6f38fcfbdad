//! The TypeScript names of every object that crosses the bindings, written into the `.d.ts` that
//! wasm-bindgen generates (a `typescript_custom_section`); the exported functions name them with
//! `unchecked_return_type` / `unchecked_param_type`, so that nothing crosses as `any`. Here the
//! shared shapes, the inputs, files and schemas; in `types_run.rs` a step, its trace, the live rows,
//! the health and the report; in `types_tools.rs` the tracker, `tune`, datasets and experiments.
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
"#;
