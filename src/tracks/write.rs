//! The track file writer.

use super::Tracks;
#[allow(unused_imports)]
use crate::prelude::*;
use core::fmt::Write;

/// The first line of every track file this crate writes.
pub const HEADER: &str = "# frame feature dim value (dim 0 = u, 1 = v; distorted pixels)";

/// Writes tracks as text: a header comment, then `frame feature dim value` lines sorted by frame,
/// feature and dim. Values use the shortest decimal form that parses back to the same `f64`.
///
/// # Example
/// ```
/// use monoslam::tracks::{Observation, Tracks, parse_tracks, write_tracks};
/// let t = Tracks::new(vec![Observation { frame: 0, feature: 3, u: 0.1, v: 250.0 }]).unwrap();
/// let text = write_tracks(&t);
/// assert!(text.ends_with("0 3 0 0.1\n0 3 1 250\n"));
/// assert_eq!(parse_tracks(&text).unwrap(), t);
/// ```
pub fn write_tracks(tracks: &Tracks) -> String {
    let mut out = String::with_capacity(HEADER.len() + 1 + tracks.len() * 40);
    out.push_str(HEADER);
    out.push('\n');
    for o in tracks.observations() {
        // Writing to a String cannot fail.
        let _ = writeln!(out, "{} {} 0 {}", o.frame, o.feature, o.u);
        let _ = writeln!(out, "{} {} 1 {}", o.frame, o.feature, o.v);
    }
    out
}

#[cfg(all(test, not(target_arch = "wasm32")))]
mod tests {
    use super::super::{Observation, Tracks, parse_tracks};
    use super::*;
    use proptest::prelude::*;

    fn finite() -> impl Strategy<Value = f64> {
        prop_oneof![
            -1e4..1e4f64,
            any::<f64>().prop_filter("finite", |v| v.is_finite()),
            Just(0.0),
            Just(-0.0),
            Just(f64::MIN_POSITIVE),
            Just(f64::MAX),
        ]
    }

    proptest! {
        /// write ∘ parse is the identity on tracks, bit for bit.
        #[test]
        fn write_then_parse_is_identity(
            raw in proptest::collection::vec((0u32..50, any::<u32>(), finite(), finite()), 0..200)
        ) {
            let mut seen = std::collections::HashSet::new();
            let obs: Vec<Observation> = raw
                .into_iter()
                .filter(|(f, id, _, _)| seen.insert((*f, *id)))
                .map(|(frame, feature, u, v)| Observation { frame, feature, u, v })
                .collect();
            let tracks = Tracks::new(obs).unwrap();
            let back = parse_tracks(&write_tracks(&tracks)).unwrap();
            prop_assert_eq!(back.len(), tracks.len());
            for (a, b) in back.observations().iter().zip(tracks.observations()) {
                prop_assert_eq!((a.frame, a.feature), (b.frame, b.feature));
                prop_assert_eq!(a.u.to_bits(), b.u.to_bits());
                prop_assert_eq!(a.v.to_bits(), b.v.to_bits());
            }
        }

        /// Parsing never panics on arbitrary text: it returns tracks or a located error.
        #[test]
        fn parse_never_panics(text in "[0-9 ,\\t#\\-.e\\n]{0,200}") {
            let _ = parse_tracks(&text);
        }
    }
}
