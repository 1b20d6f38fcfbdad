//! What every subcommand shares: the failure and its exit status, and reading inputs (whole
//! texts capped at [`MAX_TEXT_BYTES`], streamed track files, configs with a filter file over
//! them, truths, point lists), each error naming the file.

use monoslam::ekf::Config;
use monoslam::ekf::config::{FilterSpec, parse_filter_spec};
use monoslam::formats::points::{IdPoint, parse_points};
use monoslam::formats::tum::parse_tum;
use monoslam::run::Truth;
use monoslam::tracks::Tracks;
use std::path::Path;

/// An error and the exit status it calls for.
pub struct Failure {
    /// The exit status.
    pub status: u8,
    /// One line for stderr.
    pub message: String,
}

/// Bad input: exit status 2.
pub fn bad_input(message: impl Into<String>) -> Failure {
    Failure { status: 2, message: message.into() }
}

impl From<anyhow::Error> for Failure {
    /// Failures to write outputs: exit status 1.
    fn from(e: anyhow::Error) -> Self {
        Failure { status: 1, message: format!("{e:#}") }
    }
}

/// The largest file read whole (scenes, configs, filters, truths, points, experiments), bytes:
/// track files, which may be larger, are streamed.
pub const MAX_TEXT_BYTES: u64 = 256 << 20;

/// A file read whole, at most [`MAX_TEXT_BYTES`] (so that `/dev/zero` is refused, not read
/// until memory runs out).
pub fn read_text(path: &Path) -> Result<String, Failure> {
    use std::io::Read;
    let cannot = |e: std::io::Error| bad_input(format!("{}: cannot read: {e}", path.display()));
    let file = std::fs::File::open(path).map_err(cannot)?;
    let mut bytes = Vec::new();
    file.take(MAX_TEXT_BYTES + 1).read_to_end(&mut bytes).map_err(cannot)?;
    if bytes.len() as u64 > MAX_TEXT_BYTES {
        return Err(bad_input(format!(
            "{}: larger than {} MB, the most read whole",
            path.display(),
            MAX_TEXT_BYTES >> 20
        )));
    }
    String::from_utf8(bytes).map_err(|_| bad_input(format!("{}: cannot read: not UTF-8 text", path.display())))
}

pub fn read_tracks(path: &Path) -> Result<Tracks, Failure> {
    let file = std::fs::File::open(path).map_err(|e| bad_input(format!("{}: cannot read: {e}", path.display())))?;
    // Streamed: memory holds the observations, not the text.
    let size = file.metadata().map_or(0, |m| m.len() as usize);
    monoslam::tracks::read_tracks_sized(std::io::BufReader::with_capacity(1 << 16, file), size)
        .map_err(|e| bad_input(e.located(&path.display().to_string())))
}

pub fn read_config(path: &Path, filter: Option<&Path>) -> Result<Config, Failure> {
    config_from_text(&path.display().to_string(), &read_text(path)?, filter)
}

/// A config from its JSON text (named `source` in errors) with the filter file's fields over it.
pub fn config_from_text(source: &str, json: &str, filter: Option<&Path>) -> Result<Config, Failure> {
    let overrides = match filter {
        None => FilterSpec::default(),
        Some(f) => parse_filter_spec(&read_text(f)?).map_err(|e| bad_input(format!("{}: {e}", f.display())))?,
    };
    Config::from_json_with(json, &overrides).map_err(|e| {
        // A bad value may come from either file; name both when there are two.
        let source = match filter {
            Some(f) if e.key.starts_with("filter.") => format!("{source} with {}", f.display()),
            _ => source.to_string(),
        };
        bad_input(format!("{source}: {e}"))
    })
}

pub fn read_truth(path: &Path, fps: f64) -> Result<Truth, Failure> {
    let poses = parse_tum(&read_text(path)?).map_err(|e| bad_input(e.located(&path.display().to_string())))?;
    Truth::from_tum(&poses, fps).map_err(|e| bad_input(format!("{}: {e}", path.display())))
}

pub fn read_points(path: &Path) -> Result<Vec<IdPoint>, Failure> {
    parse_points(&read_text(path)?).map_err(|e| bad_input(e.located(&path.display().to_string())))
}
