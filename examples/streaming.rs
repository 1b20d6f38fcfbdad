//! Streaming use, as a robot would: each frame's observations go into the filter as they come, and
//! after each step the robot reads the camera's pose and its covariance (docs/streaming.md).
//!
//! ```sh
//! cargo run --release --example streaming                      # the s3 robot's tracks (data/s3)
//! cargo run --release --example streaming -- TRACKS.txt CONFIG.json
//! ```
//!
//! The numbers are those of `monoslam run TRACKS.txt --config CONFIG.json`, frame for frame, to
//! the bit (tests/streaming.rs checks it).

use monoslam::ekf::{Config, Slam};
use monoslam::tracks::parse_tracks;
use std::error::Error;

fn main() -> Result<(), Box<dyn Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (tracks_path, config_path) = match args.as_slice() {
        [] => (
            concat!(env!("CARGO_MANIFEST_DIR"), "/data/s3/tracks.txt").to_string(),
            concat!(env!("CARGO_MANIFEST_DIR"), "/data/s3/camera.json").to_string(),
        ),
        [t, c] => (t.clone(), c.clone()),
        _ => return Err("usage: streaming [TRACKS.txt CONFIG.json]".into()),
    };
    // The camera and the filter's parameters (a config or scene file, as `monoslam run --config`).
    let config = Config::from_json(&std::fs::read_to_string(&config_path)?)?;
    // A robot's tracker hands over each frame's observations as it makes them: the frame number
    // and, for each feature seen, its id and pixel (u, v), distorted, as the camera gives them.
    // Here they come from a track file read up front, one frame at a time.
    let tracks = parse_tracks(&std::fs::read_to_string(&tracks_path)?)?;
    let frames = tracks.frames().map(|f| (f.frame, f.observations.to_vec()));

    let mut slam = Slam::new(config.camera, config.filter);
    let mut last = None;
    for (frame, observations) in frames {
        let estimate = slam.step(frame, &observations)?;
        // The camera now: world_from_camera, its position in metres in the world frame (the one
        // the config's initial pose defines: by default the first camera's), and the covariance
        // of that position (m²).
        let pose = estimate.pose();
        let p_rr = estimate.position_covariance();
        if frame % 60 == 0 {
            let sigma = p_rr.diagonal().map(f64::sqrt);
            let scale = estimate.scale_std.map_or("-".to_string(), |s| format!("{:.1} %", 100.0 * s));
            println!(
                "frame {frame:3}: r = ({:7.3}, {:6.3}, {:6.3}) m, σ = ({:6.3}, {:5.3}, {:5.3}) m, scale σ {scale}, {} measured",
                pose.position.x, pose.position.y, pose.position.z, sigma.x, sigma.y, sigma.z, estimate.measured,
            );
        }
        last = Some(estimate);
    }

    let estimate = last.ok_or("the tracks have no observations")?;
    let pose = estimate.pose();
    let [w, x, y, z] = estimate.rotation;
    println!("\nafter frame {} ({tracks_path}):", estimate.frame);
    println!("  position r (m)              {:.6} {:.6} {:.6}", pose.position.x, pose.position.y, pose.position.z);
    println!("  orientation q [w, x, y, z]  {w:.6} {x:.6} {y:.6} {z:.6}  (world_from_camera)");
    println!("  position covariance (m²):");
    let p_rr = estimate.position_covariance();
    for i in 0..3 {
        println!("    {:12.4e} {:12.4e} {:12.4e}", p_rr[(i, 0)], p_rr[(i, 1)], p_rr[(i, 2)]);
    }
    // The orientation's covariance as a small rotation in the world frame (rad²): the (r, q)
    // covariance through the error's Jacobian at the estimate itself.
    let (_, p_pose) = estimate.orientation_error(pose.world_from_camera);
    let sigma_deg: Vec<String> = (3..6).map(|i| format!("{:.3}", p_pose[(i, i)].sqrt().to_degrees())).collect();
    println!("  orientation σ (°, world x y z)  {}", sigma_deg.join(" "));
    Ok(())
}
