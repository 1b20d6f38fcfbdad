//! `monoslam tune TRACKS --config C`: the process and measurement noise suggested for a track
//! file without ground truth (`monoslam::run::tune`).

use crate::io::{Failure, bad_input, read_config, read_tracks};
use crate::output::Outputs;
use monoslam::run::SETTLE_FRAMES;
use monoslam::run::tune::{Candidate, TuneOptions, Tuning, tune};
use std::io::IsTerminal;
use std::path::Path;
use std::time::Instant;

/// The arguments of `monoslam tune`.
pub struct TuneArgs<'a> {
    pub tracks: &'a Path,
    pub config: &'a Path,
    pub filter: Option<&'a Path>,
    pub out: Option<&'a Path>,
    /// 0: every frame.
    pub max_frames: usize,
}

pub fn cmd_tune(a: &TuneArgs) -> Result<(), Failure> {
    let config = read_config(a.config, a.filter)?;
    let tracks = read_tracks(a.tracks)?;
    let options = TuneOptions { max_frames: (a.max_frames > 0).then_some(a.max_frames), ..TuneOptions::default() };
    let start = Instant::now();
    let tty = std::io::stderr().is_terminal();
    let mut shown = false;
    let mut progress = |done: usize, total: usize| {
        if tty && start.elapsed().as_secs_f64() > 0.5 {
            shown = true;
            err!("\rrun {done}/{total}");
        }
    };
    let tuning = tune(&tracks, &config, &options, &mut progress)
        .map_err(|e| bad_input(format!("{}: {e}", a.tracks.display())))?;
    if shown {
        err!("\r\x1b[K");
    }
    let text = filter_json(&tuning.filter.to_section());
    if let Some(out) = a.out {
        let mut outputs = Outputs::default();
        outputs.add(Some(out), text.clone());
        outputs.commit()?;
    }
    print_table(a.tracks, &tuning, &options, start.elapsed().as_secs_f64());
    out!("{text}");
    if let Some(out) = a.out {
        outln!("wrote {}", out.display());
    }
    if !tuning.admissible() {
        errln!(
            "monoslam: note: no candidate was admissible (each lost frames or rejected more than {:.0} % of the observations); the least bad is shown",
            100.0 * options.max_rejected_share
        );
    }
    Ok(())
}

/// `{"filter": {…}}`, one field a line.
fn filter_json(section: &serde_json::Value) -> String {
    let fields: Vec<String> = match section.as_object() {
        Some(o) => o.iter().map(|(k, v)| format!("  {}: {v}", serde_json::Value::from(k.as_str()))).collect(),
        None => Vec::new(),
    };
    format!("{{\"filter\": {{\n{}\n}}}}\n", fields.join(",\n"))
}

fn opt(v: Option<f64>, decimals: usize) -> String {
    v.map_or("-".into(), |v| format!("{v:.decimals$}"))
}

fn print_table(tracks: &Path, t: &Tuning, options: &TuneOptions, seconds: f64) {
    let frames = t.candidates.first().map_or(0, |c| c.frames);
    outln!(
        "{}: {} runs of up to {frames} frames from the config's initial state, no truth, {seconds:.1} s",
        tracks.display(),
        t.candidates.len()
    );
    outln!(
        "admissible: no failure, ≤ {:.0} % rejected, no frame lost (none or under half accepted) after the first {SETTLE_FRAMES}; score |ln(NIS/dof ÷ {:.3})|, {:.3} = a consistent filter's mean NIS/dof under this gate",
        100.0 * options.max_rejected_share,
        t.expected_nis,
        t.expected_nis
    );
    outln!("stage   σ_a=σ_α  pixel σ  NIS/dof  rejected  blind  lost  reproj. RMS  score  ");
    for (i, c) in t.candidates.iter().enumerate() {
        outln!("{}", row(c, i == t.chosen));
    }
    let c = t.choice();
    outln!(
        "suggested: σ_a = σ_α = {}, pixel_std = {} (NIS/dof {}, {:.1} % rejected, {} frames lost)",
        c.accel_std,
        c.pixel_std,
        opt(c.mean_nis, 3),
        100.0 * c.rejected_share,
        c.lost_frames
    );
}

fn row(c: &Candidate, chosen: bool) -> String {
    let note = match (&c.error, c.admissible, chosen) {
        (Some(e), _, _) => format!("failed: {e}"),
        (None, _, true) => "← chosen".into(),
        (None, true, false) => String::new(),
        (None, false, false) => "not admissible".into(),
    };
    format!(
        "{:>5}  {:>8}  {:>7}  {:>7}  {:>7.1} %  {:>5}  {:>4}  {:>8} px  {:>5}  {note}",
        c.stage,
        c.accel_std,
        c.pixel_std,
        opt(c.mean_nis, 3),
        100.0 * c.rejected_share,
        c.blind_frames,
        c.lost_frames,
        opt(c.reprojection_rms, 3),
        opt(c.score, 3),
    )
}
