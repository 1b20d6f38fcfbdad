//! `monoslam track`: frames (PNG or JPEG) to a track file, with the library's tracker; `--run`
//! goes on to the filter, as `monoslam run` does. A TUM RGB-D or EuRoC ASL folder
//! (`crate::dataset_dir`) gives the frames' times, its calibration and its truth.

use crate::dataset_dir::{Dataset, read_dataset};
use crate::io::{Failure, bad_input, read_config, read_text};
use crate::output::Outputs;
use crate::run_cmd::RunOutputs;
use monoslam::dataset::calibration::{Calibration, parse_calibration};
use monoslam::ekf::Config;
use monoslam::formats::tum::write_tum;
use monoslam::run::RunOptions;
use monoslam::spec::TrackerConfig;
use monoslam::tracker::{self, Tracker};
use monoslam::tracks::{Tracks, write_tracks};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// What `track` reads and writes.
pub struct TrackArgs<'a> {
    pub images: &'a [PathBuf],
    pub out: &'a Path,
    pub config: Option<&'a Path>,
    pub filter: Option<&'a Path>,
    pub run: bool,
    /// Output: a dataset's truth at its frames' timestamps (TUM).
    pub truth_out: Option<&'a Path>,
    /// With --run: start from the dataset's truth (pose and velocities).
    pub init_from_truth: bool,
    pub run_outputs: RunOutputs,
}

/// The extensions taken from a folder (case-insensitive).
const IMAGE_EXTENSIONS: [&str; 3] = ["png", "jpg", "jpeg"];

/// The frames in order: the files of a folder (PNG and JPEG, by name), or the files given.
fn list_frames(images: &[PathBuf]) -> Result<Vec<PathBuf>, Failure> {
    if let [dir] = images
        && dir.is_dir()
    {
        let entries = std::fs::read_dir(dir).map_err(|e| bad_input(format!("{}: cannot read: {e}", dir.display())))?;
        let mut files = Vec::new();
        for entry in entries {
            let path = entry.map_err(|e| bad_input(format!("{}: cannot read: {e}", dir.display())))?.path();
            let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
            if path.is_file() && ext.is_some_and(|e| IMAGE_EXTENSIONS.contains(&e.as_str())) {
                files.push(path);
            }
        }
        if files.is_empty() {
            return Err(bad_input(format!(
                "{}: no PNG or JPEG files (.png, .jpg, .jpeg) in the folder",
                dir.display()
            )));
        }
        files.sort();
        return Ok(files);
    }
    for p in images {
        if p.is_dir() {
            return Err(bad_input(format!("{}: a folder among files: give one folder, or files", p.display())));
        }
    }
    Ok(images.to_vec())
}

/// One frame decoded to grey, after checking its size from the header (so that a huge image is
/// refused before it is decoded).
fn decode(path: &Path) -> Result<image::GrayImage, Failure> {
    let fail = |e: &dyn std::fmt::Display| bad_input(format!("{}: cannot read as PNG or JPEG: {e}", path.display()));
    let open = || {
        image::ImageReader::open(path)
            .map_err(|e| bad_input(format!("{}: cannot read: {e}", path.display())))?
            .with_guessed_format()
            .map_err(|e| bad_input(format!("{}: cannot read: {e}", path.display())))
    };
    let (w, h) = open()?.into_dimensions().map_err(|e| fail(&e))?;
    tracker::check_size(w, h).map_err(|e| bad_input(format!("{}: {e}", path.display())))?;
    let image = open()?.decode().map_err(|e| fail(&e))?;
    Ok(image.into_luma8())
}

/// A config from a YAML calibration: its camera, the default filter and tracker (with `--filter`'s
/// fields over them).
fn config_from_calibration(path: &Path, c: &Calibration, filter: Option<&Path>) -> Result<Config, Failure> {
    let json = format!(r#"{{"camera": {}}}"#, c.camera_json());
    crate::io::config_from_text(&path.display().to_string(), &json, filter)
}

/// `--config`: a JSON config (or scene), or a YAML calibration (`.yaml`, `.yml`).
fn read_any_config(path: &Path, filter: Option<&Path>) -> Result<Config, Failure> {
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    if matches!(ext.as_deref(), Some("yaml" | "yml")) {
        let c = parse_calibration(&read_text(path)?).map_err(|e| bad_input(e.located(&path.display().to_string())))?;
        config_from_calibration(path, &c, filter)
    } else {
        read_config(path, filter)
    }
}

pub fn cmd_track(args: &TrackArgs) -> Result<(), Failure> {
    let dataset = match args.images {
        [dir] if dir.is_dir() => read_dataset(dir)?,
        _ => None,
    };
    if args.truth_out.is_some() && dataset.as_ref().is_none_or(|d| d.folder.truth.is_none()) {
        return Err(bad_input(match &dataset {
            None => "--truth-out needs a dataset folder with a truth (TUM RGB-D: groundtruth.txt; EuRoC: mav0/state_groundtruth_estimate0/data.csv)".to_string(),
            Some(d) => format!("--truth-out: the {} folder {} has no truth", d.folder.plan.layout.name(), d.root.display()),
        }));
    }
    // The camera: --config, else the folder's own (its camera.json, else its calibration).
    let own = dataset.as_ref().and_then(|d| d.folder.config(&d.texts).map(|(file, text)| (d.path(&file), text)));
    let mut config: Option<Config> = match (args.config, &own) {
        (Some(c), _) => Some(read_any_config(c, args.filter)?),
        (None, Some((file, text))) => {
            Some(crate::io::config_from_text(&file.display().to_string(), text, args.filter)?)
        }
        _ => None,
    };
    if args.run && config.is_none() {
        return Err(bad_input(
            "--run needs the camera: --config CONFIG.json (or a YAML calibration), or a dataset folder with its own (camera.json, or EuRoC's cam0/sensor.yaml)",
        ));
    }
    if let (Some(d), Some(c)) = (&dataset, &mut config) {
        // The images' own times set the filter's Δt.
        c.filter.fps = d.folder.clock.fps;
    }
    let frames = match &dataset {
        Some(d) => d.images(),
        None => list_frames(args.images)?,
    };
    if frames.len() > u32::MAX as usize {
        return Err(bad_input("more frames than a track file numbers"));
    }
    let tracker_config = config.as_ref().map_or_else(TrackerConfig::default, |c| c.tracker.clone());
    let start = Instant::now();
    let (tracker, decode_s, track_s) = std::thread::scope(|scope| {
        // Frame k + 1 is decoded on a thread of its own while frame k is tracked; at most two
        // decoded frames wait. When tracking stops (an error), the receiver goes and so does the
        // decoder, at its next frame.
        let (tx, rx) = std::sync::mpsc::sync_channel::<(Result<image::GrayImage, Failure>, f64)>(2);
        let frames_ref = &frames;
        scope.spawn(move || {
            for path in frames_ref {
                let t0 = Instant::now();
                let image = decode(path);
                if tx.send((image, t0.elapsed().as_secs_f64())).is_err() {
                    break;
                }
            }
        });
        track_frames(&frames, rx, config.as_ref(), args.config, &tracker_config, start)
    })?;
    let total_s = start.elapsed().as_secs_f64();
    let tracks = match &dataset {
        Some(d) => d.folder.clock.renumber(&tracker.tracks()).map_err(|e| bad_input(e.to_string()))?,
        None => tracker.tracks(),
    };
    let mut outputs = Outputs::default();
    outputs.add(Some(args.out), write_tracks(&tracks));
    if let Some(d) = &dataset {
        outputs.add(args.truth_out, write_tum(&d.folder.truth_at_images()));
    }
    print_summary(&frames, &tracker, &tracks, decode_s, track_s, total_s);
    if let Some(d) = &dataset {
        print_dataset(d);
    }
    if !args.run {
        let written = crate::output::commit(outputs)?;
        outln!("wrote {}", written.join(", "));
        return Ok(());
    }
    let mut config = config.expect("checked above");
    let source = args.out.display().to_string();
    let truth = dataset.as_ref().and_then(|d| d.folder.run_truth());
    if let Some(t) = &truth {
        // The truth's world is the filter's: its first pose fixes the world frame (the gauge,
        // known exactly in the filter), so that the raw error and the NEES compare like with
        // like; the velocities, which carry the scale, stay the config's (--init-from-truth: the
        // truth's).
        let first = tracks.frame_range().map_or(0, |(f, _)| f);
        match t.poses.get(&first) {
            Some(p) => {
                config.filter.initial_position = p.position;
                config.filter.initial_rotation = p.world_from_camera;
                outln!("  {:<19} the filter starts at the truth's pose of frame {first} (its world frame)", "start");
            }
            None => outln!(
                "  {:<19} the truth has no pose at frame {first}: the filter starts at the config's pose, so only the aligned (SE(3), Sim(3)) errors compare like with like",
                "start"
            ),
        }
    } else if args.init_from_truth {
        return Err(bad_input("--init-from-truth needs a dataset folder with a truth"));
    }
    let options = RunOptions { truth: truth.as_ref(), init_from_truth: args.init_from_truth, ..RunOptions::default() };
    let clock = dataset.as_ref().map(|d| &d.folder.clock);
    crate::run_cmd::run_and_write_with(&source, &tracks, &config, options, clock, outputs, &args.run_outputs)
}

/// What a dataset folder gave: its layout, frame rate, dropped frames and truth.
fn print_dataset(d: &Dataset) {
    let f = &d.folder;
    let c = &f.clock;
    outln!(
        "  {:<19} {} images listed in {}; {:.3} frames/s from their timestamps (the median interval), frames 0–{} ({} skipped)",
        f.plan.layout.name(),
        c.frames.len(),
        d.path(&f.plan.list).display(),
        c.fps,
        c.frames[c.frames.len() - 1],
        f.skipped()
    );
    if let Some((file, _)) = &f.calibration {
        outln!("  {:<19} {}", "calibration", d.path(file).display());
    }
    if let Some((file, poses)) = &f.truth {
        let with = poses.iter().filter(|p| p.is_some()).count();
        outln!(
            "  {:<19} {with} of {} images have a pose from {} (within 20 ms)",
            "truth",
            poses.len(),
            d.path(file).display()
        );
    }
}

/// Tracks the decoded frames as they arrive, in order; returns the tracker and the seconds spent
/// decoding (on the decoder's thread) and tracking.
fn track_frames(
    frames: &[PathBuf],
    decoded: std::sync::mpsc::Receiver<(Result<image::GrayImage, Failure>, f64)>,
    config: Option<&Config>,
    config_path: Option<&Path>,
    tracker_config: &TrackerConfig,
    start: Instant,
) -> Result<(Tracker, f64, f64), Failure> {
    let tty = std::io::stderr().is_terminal();
    let mut last_shown = 0.0f64;
    let mut tracker: Option<(Tracker, &Path)> = None;
    let (mut decode_s, mut track_s) = (0.0, 0.0);
    for (k, path) in frames.iter().enumerate() {
        let (image, seconds) = decoded.recv().expect("the decoder sends every frame until it is dropped");
        let image = image?;
        decode_s += seconds;
        let t1 = Instant::now();
        let (w, h) = image.dimensions();
        let (t, first) = match &mut tracker {
            Some(t) => t,
            None => {
                let camera = config.map(|c| c.camera);
                if let Some(c) = &camera
                    && (c.width, c.height) != (w, h)
                {
                    return Err(bad_input(format!(
                        "{}: a {w}×{h} image, but the camera of {} takes {}×{}",
                        path.display(),
                        config_path.map_or(String::new(), |p| p.display().to_string()),
                        c.width,
                        c.height
                    )));
                }
                let t = Tracker::new(tracker_config.clone(), w, h, camera)
                    .map_err(|e| bad_input(format!("{}: {e}", path.display())))?;
                tracker.insert((t, path.as_path()))
            }
        };
        if t.size() != (w, h) {
            let (fw, fh) = t.size();
            return Err(bad_input(format!(
                "{}: a {w}×{h} image, but the first frame ({}) is {fw}×{fh}: every frame has one size",
                path.display(),
                first.display()
            )));
        }
        t.track(image.as_raw()).map_err(|e| bad_input(format!("{}: {e}", path.display())))?;
        track_s += t1.elapsed().as_secs_f64();
        let elapsed = start.elapsed().as_secs_f64();
        if tty && elapsed > 0.5 && (elapsed - last_shown > 0.1 || k + 1 == frames.len()) {
            last_shown = elapsed;
            err!("\rtracking frame {}/{} ({:.0}%)", k + 1, frames.len(), 100.0 * (k + 1) as f64 / frames.len() as f64);
        }
    }
    if tty && last_shown > 0.0 {
        err!("\r\x1b[K");
    }
    let (tracker, _) = tracker.expect("at least one frame");
    Ok((tracker, decode_s, track_s))
}

fn print_summary(frames: &[PathBuf], tracker: &Tracker, tracks: &Tracks, decode_s: f64, track_s: f64, total_s: f64) {
    let s = tracks.stats();
    let st = tracker.stats();
    let (w, h) = tracker.size();
    let n = frames.len();
    outln!("{} frames of {w}×{h} from {} … {}", n, frames[0].display(), frames[n - 1].display());
    outln!(
        "  tracks              {} features, {} observations; per frame: min {}, median {}, max {}",
        s.features,
        s.observations,
        s.observations_per_frame.min,
        s.observations_per_frame.median,
        s.observations_per_frame.max
    );
    let t = s.track_length;
    outln!("  track length        min {}, median {}, mean {:.1}, max {} frames", t.min, t.median, t.mean, t.max);
    outln!(
        "  lost                {} by the forward-backward check, {} flat (min eigenvalue), {} out of the image or not converged, {} by the undistorted gate, {} by the affine check",
        st.lost_forward_backward,
        st.lost_low_texture,
        st.lost_out_or_diverged,
        st.lost_gate,
        st.lost_dissimilar
    );
    outln!(
        "  time                tracking {:.1} ms per frame ({:.0} frames/s), decoding {:.1} ms per frame alongside; {:.1} ms per frame in all ({:.0} frames/s)",
        1e3 * track_s / n as f64,
        n as f64 / track_s.max(1e-9),
        1e3 * decode_s / n as f64,
        1e3 * total_s / n as f64,
        n as f64 / total_s.max(1e-9)
    );
}
