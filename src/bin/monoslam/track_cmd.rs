//! `monoslam track`: frames (PNG or JPEG) to a track file, with the library's tracker; `--run`
//! goes on to the filter, as `monoslam run` does.

use crate::io::{Failure, bad_input, read_config};
use crate::output::Outputs;
use crate::run_cmd::RunOutputs;
use monoslam::ekf::Config;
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

pub fn cmd_track(args: &TrackArgs) -> Result<(), Failure> {
    let config: Option<Config> = args.config.map(|c| read_config(c, args.filter)).transpose()?;
    let frames = list_frames(args.images)?;
    if frames.len() > u32::MAX as usize {
        return Err(bad_input("more frames than a track file numbers"));
    }
    let tracker_config = config.as_ref().map_or_else(TrackerConfig::default, |c| c.tracker.clone());
    let start = Instant::now();
    let tty = std::io::stderr().is_terminal();
    let mut last_shown = 0.0f64;
    let mut tracker: Option<(Tracker, &Path)> = None;
    let (mut decode_s, mut track_s) = (0.0, 0.0);
    for (k, path) in frames.iter().enumerate() {
        let t0 = Instant::now();
        let image = decode(path)?;
        let t1 = Instant::now();
        decode_s += (t1 - t0).as_secs_f64();
        let (w, h) = image.dimensions();
        let (t, first) = match &mut tracker {
            Some(t) => t,
            None => {
                let camera = config.as_ref().map(|c| c.camera);
                if let Some(c) = &camera
                    && (c.width, c.height) != (w, h)
                {
                    return Err(bad_input(format!(
                        "{}: a {w}×{h} image, but the camera of {} takes {}×{}",
                        path.display(),
                        args.config.map_or(String::new(), |p| p.display().to_string()),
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
    let tracks = tracker.tracks();
    let mut outputs = Outputs::default();
    outputs.add(Some(args.out), write_tracks(&tracks));
    print_summary(&frames, &tracker, &tracks, decode_s, track_s);
    if !args.run {
        let written = crate::output::commit(outputs)?;
        outln!("wrote {}", written.join(", "));
        return Ok(());
    }
    let config = config.expect("clap requires --config with --run");
    let source = args.out.display().to_string();
    crate::run_cmd::run_and_write(&source, &tracks, &config, outputs, &args.run_outputs)
}

fn print_summary(frames: &[PathBuf], tracker: &Tracker, tracks: &Tracks, decode_s: f64, track_s: f64) {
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
        "  lost                {} by the forward-backward check, {} flat (min eigenvalue), {} out of the image or not converged, {} by the undistorted gate",
        st.lost_forward_backward,
        st.lost_low_texture,
        st.lost_out_or_diverged,
        st.lost_gate
    );
    outln!(
        "  time                tracking {:.1} ms per frame ({:.0} frames/s), decoding {:.1} ms per frame",
        1e3 * track_s / n as f64,
        n as f64 / track_s.max(1e-9),
        1e3 * decode_s / n as f64
    );
}
