//! Feature tracks: which feature was seen where in which frame, and the track file format.
//!
//! A track file has one observation coordinate per line, `frame feature dim value`, where `dim` 0
//! is `u` (pixels, rightwards) and 1 is `v` (pixels, downwards), as the camera delivers them
//! (distorted). Fields are separated by spaces, tabs or a comma; `#` starts a comment; blank lines
//! are ignored; lines may come in any order. See [`parse`] and [`write`](mod@write).

#[allow(unused_imports)]
use crate::prelude::*;
pub mod parse;
pub mod write;

pub use parse::{TrackError, TrackErrorKind, TrackReader, parse_tracks};
#[cfg(feature = "std")]
pub use parse::{read_tracks, read_tracks_sized};
pub use write::write_tracks;

/// One feature seen in one frame, at a (distorted) pixel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Observation {
    /// Frame number.
    pub frame: u32,
    /// Feature (track) id.
    pub feature: u32,
    /// Pixel x, rightwards from the left edge.
    pub u: f64,
    /// Pixel y, downwards from the top edge.
    pub v: f64,
}

/// Two observations of the same feature in the same frame.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[error("frame {frame} feature {feature} is observed twice")]
pub struct DuplicateObservation {
    /// The frame.
    pub frame: u32,
    /// The feature.
    pub feature: u32,
}

/// All observations of a sequence, sorted by frame and then feature, at most one per
/// (frame, feature). Frames without observations simply have none.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Tracks {
    observations: Vec<Observation>,
}

/// The observations of one frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameObservations<'a> {
    /// Frame number.
    pub frame: u32,
    /// Its observations, sorted by feature id.
    pub observations: &'a [Observation],
}

impl Tracks {
    /// Tracks from observations in any order; fails if a (frame, feature) occurs twice.
    pub fn new(mut observations: Vec<Observation>) -> Result<Self, DuplicateObservation> {
        if !observations.is_sorted_by_key(|o| (o.frame, o.feature)) {
            observations.sort_by_key(|o| (o.frame, o.feature));
        }
        if let Some(w) = observations.windows(2).find(|w| (w[0].frame, w[0].feature) == (w[1].frame, w[1].feature)) {
            return Err(DuplicateObservation { frame: w[0].frame, feature: w[0].feature });
        }
        Ok(Tracks { observations })
    }

    /// All observations, sorted by frame and then feature.
    pub fn observations(&self) -> &[Observation] {
        &self.observations
    }

    /// Number of observations (each is a `u` and a `v`).
    pub fn len(&self) -> usize {
        self.observations.len()
    }

    /// Whether there are no observations at all.
    pub fn is_empty(&self) -> bool {
        self.observations.is_empty()
    }

    /// The first and last frame with an observation.
    pub fn frame_range(&self) -> Option<(u32, u32)> {
        Some((self.observations.first()?.frame, self.observations.last()?.frame))
    }

    /// The frames that have observations, in order, each with its observations.
    pub fn frames(&self) -> impl Iterator<Item = FrameObservations<'_>> {
        self.observations
            .chunk_by(|a, b| a.frame == b.frame)
            .map(|chunk| FrameObservations { frame: chunk[0].frame, observations: chunk })
    }

    /// The observations of one frame (empty if it has none).
    pub fn frame(&self, frame: u32) -> &[Observation] {
        let start = self.observations.partition_point(|o| o.frame < frame);
        let end = self.observations.partition_point(|o| o.frame <= frame);
        &self.observations[start..end]
    }

    /// Counts and track-length statistics.
    pub fn stats(&self) -> TrackStats {
        let mut features: Vec<u32> = self.observations.iter().map(|o| o.feature).collect();
        features.sort_unstable();
        let track_lengths: Vec<usize> = features.chunk_by(|a, b| a == b).map(<[u32]>::len).collect();
        let (first_frame, last_frame) = self.frame_range().unwrap_or((0, 0));
        // Every frame in the range counts, including those without observations; those are
        // counted, not stored, so that sparse frame ids do not allocate per id.
        let per_frame: Vec<usize> = self.frames().map(|f| f.observations.len()).collect();
        let empty_frames = match self.frame_range() {
            None => 0,
            Some(_) => u64::from(last_frame - first_frame) + 1 - per_frame.len() as u64,
        };
        TrackStats {
            observations: self.len(),
            frames_with_observations: self.frames().count(),
            first_frame,
            last_frame,
            features: track_lengths.len(),
            track_length: Summary::of(track_lengths),
            observations_per_frame: Summary::of_with_zeros(per_frame, empty_frames),
        }
    }
}

/// Minimum, median, mean and maximum of a list of counts.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Summary {
    /// Smallest value.
    pub min: usize,
    /// Median (the mean of the two middle values for an even count).
    pub median: f64,
    /// Mean.
    pub mean: f64,
    /// Largest value.
    pub max: usize,
}

impl Summary {
    /// The summary of `values` (all zero when empty).
    pub fn of(values: Vec<usize>) -> Summary {
        Summary::of_with_zeros(values, 0)
    }

    /// The summary of `values` together with `zeros` further values that are 0.
    pub fn of_with_zeros(mut values: Vec<usize>, zeros: u64) -> Summary {
        let n = values.len() as u64 + zeros;
        if n == 0 {
            return Summary::default();
        }
        values.sort_unstable();
        let at = |i: u64| {
            if i < zeros { 0 } else { values[(i - zeros) as usize] }
        };
        let median = if n % 2 == 1 { at(n / 2) as f64 } else { (at(n / 2 - 1) + at(n / 2)) as f64 / 2.0 };
        Summary { min: at(0), median, mean: values.iter().sum::<usize>() as f64 / n as f64, max: at(n - 1) }
    }
}

/// What `monoslam tracks info` prints.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackStats {
    /// Number of observations (u, v pairs).
    pub observations: usize,
    /// Number of frames with at least one observation.
    pub frames_with_observations: usize,
    /// First frame with an observation (0 when there are none).
    pub first_frame: u32,
    /// Last frame with an observation (0 when there are none).
    pub last_frame: u32,
    /// Number of distinct feature ids.
    pub features: usize,
    /// Observations per feature.
    pub track_length: Summary,
    /// Observations per frame, over every frame from the first to the last.
    pub observations_per_frame: Summary,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn obs(frame: u32, feature: u32) -> Observation {
        Observation { frame, feature, u: frame as f64, v: feature as f64 }
    }

    #[test]
    fn tracks_are_sorted_and_grouped_by_frame() {
        let t = Tracks::new(vec![obs(3, 1), obs(0, 2), obs(3, 0), obs(0, 1)]).unwrap();
        let frames: Vec<(u32, Vec<u32>)> =
            t.frames().map(|f| (f.frame, f.observations.iter().map(|o| o.feature).collect())).collect();
        assert_eq!(frames, vec![(0, vec![1, 2]), (3, vec![0, 1])]);
        assert_eq!(t.frame(3).len(), 2);
        assert!(t.frame(1).is_empty());
        assert_eq!(t.frame_range(), Some((0, 3)));
    }

    #[test]
    fn duplicates_are_refused() {
        assert_eq!(Tracks::new(vec![obs(1, 4), obs(1, 4)]), Err(DuplicateObservation { frame: 1, feature: 4 }));
    }

    #[test]
    fn stats_count_tracks_and_empty_frames() {
        let t = Tracks::new(vec![obs(0, 7), obs(1, 7), obs(3, 7), obs(0, 9)]).unwrap();
        let s = t.stats();
        assert_eq!(s.observations, 4);
        assert_eq!(s.features, 2);
        assert_eq!(s.frames_with_observations, 3);
        assert_eq!((s.first_frame, s.last_frame), (0, 3));
        assert_eq!(s.track_length, Summary { min: 1, median: 2.0, mean: 2.0, max: 3 });
        // Frames 0..=3 hold 2, 1, 0, 1 observations.
        assert_eq!(s.observations_per_frame, Summary { min: 0, median: 1.0, mean: 1.0, max: 2 });
    }

    #[test]
    fn sparse_frame_ids_do_not_allocate_per_frame() {
        let t = Tracks::new(vec![obs(0, 1), obs(u32::MAX, 1)]).unwrap();
        let s = t.stats();
        assert_eq!(s.observations_per_frame.min, 0);
        assert_eq!(s.observations_per_frame.max, 1);
        assert_eq!(s.observations_per_frame.median, 0.0);
    }
}
