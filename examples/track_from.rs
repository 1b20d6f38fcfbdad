//! Follows another tracker's start points with monoslam's tracker, for the comparison in docs/tracker.md
//! (`scripts/track-compare.py --seeded`): every track of REFERENCE is started at its first
//! position in its first frame and followed as long as the tracker keeps it; written with the
//! reference's ids.
//!
//!     cargo run --release --example track_from -- FRAMES_DIR REFERENCE.txt OUT.txt

use monoslam::spec::TrackerConfig;
use monoslam::tracker::Tracker;
use monoslam::tracks::{Observation, Tracks, parse_tracks, write_tracks};
use std::collections::HashMap;

/// Per frame, the reference tracks that start there: (reference id, position).
type Starts = HashMap<u32, Vec<(u32, (f32, f32))>>;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [dir, reference, out] = args.as_slice() else {
        return Err("usage: track_from FRAMES_DIR REFERENCE.txt OUT.txt".into());
    };
    let reference = parse_tracks(&std::fs::read_to_string(reference)?)?;
    let mut starts: Starts = HashMap::new();
    let mut seen = std::collections::HashSet::new();
    for o in reference.observations() {
        if seen.insert(o.feature) {
            starts.entry(o.frame).or_default().push((o.feature, (o.u as f32, o.v as f32)));
        }
    }
    let mut frames: Vec<_> = std::fs::read_dir(dir)?.map(|e| e.map(|e| e.path())).collect::<Result<_, _>>()?;
    frames.retain(|p| p.extension().is_some_and(|e| e == "jpg" || e == "png"));
    frames.sort();
    let mut tracker: Option<Tracker> = None;
    let mut to_reference: HashMap<u32, u32> = HashMap::new();
    for (k, path) in frames.iter().enumerate() {
        let image = image::open(path)?.into_luma8();
        let t = tracker.get_or_insert_with(|| {
            // Frame-to-frame Lucas-Kanade only, as the OpenCV tracks it is compared with.
            let config = TrackerConfig { affine_dissimilarity: None, ..TrackerConfig::default() };
            Tracker::new(config, image.width(), image.height(), None).expect("a frame size")
        });
        t.track(image.as_raw())?;
        let new = starts.get(&(k as u32)).cloned().unwrap_or_default();
        let ids = t.add_points(&new.iter().map(|(_, p)| *p).collect::<Vec<_>>());
        for ((reference_id, _), id) in new.iter().zip(ids) {
            if let Some(id) = id {
                to_reference.insert(id, *reference_id);
            }
        }
    }
    let t = tracker.ok_or("no frames")?;
    let seeded: Vec<Observation> = t
        .observations()
        .iter()
        .filter_map(|o| to_reference.get(&o.feature).map(|&r| Observation { feature: r, ..*o }))
        .collect();
    std::fs::write(out, write_tracks(&Tracks::new(seeded)?))?;
    Ok(())
}
