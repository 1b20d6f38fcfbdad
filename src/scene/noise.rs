//! Random points for scenes, from the seeded generator [`crate::rng::Rng`].

#[allow(unused_imports)]
use crate::prelude::*;
use crate::rng::Rng;
use nalgebra::Vector3;

/// `count` points uniform in the box `[min, max)` from `seed` (x, y, z drawn in that order).
pub fn uniform_points(seed: u64, count: usize, min: &Vector3<f64>, max: &Vector3<f64>) -> Vec<Vector3<f64>> {
    let mut rng = Rng::new(seed);
    let span = max - min;
    (0..count)
        .map(|_| {
            let x = min.x + span.x * rng.uniform();
            let y = min.y + span.y * rng.uniform();
            let z = min.z + span.z * rng.uniform();
            Vector3::new(x, y, z)
        })
        .collect()
}
