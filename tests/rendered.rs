//! The whole camera pipeline on the repository's rendered folders (`tests/data/rendered/`):
//! `monoslam render` makes them again byte for byte, and `monoslam track DIR --config
//! DIR/camera.json --out T.txt --truth-out G.tum --run --trajectory E.tum --report R.json` takes
//! the images through the tracker and the filter to an ATE against the folder's own truth.
#![cfg(not(target_arch = "wasm32"))]

mod common;

use common::cli::{monoslam, s, scratch, stderr};
use monoslam::scene::Scene;
use std::path::{Path, PathBuf};

fn rendered(name: &str) -> PathBuf {
    PathBuf::from(format!("{}/tests/data/rendered/{name}", env!("CARGO_MANIFEST_DIR")))
}

/// Every file under `dir`, relative to it, sorted.
fn files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.push(p.strip_prefix(dir).unwrap().to_path_buf());
            }
        }
    }
    out.sort();
    out
}

#[test]
fn the_renderer_makes_the_stored_folders_byte_for_byte() {
    for (name, layout) in [("room-tum", "tum"), ("room-euroc", "euroc")] {
        let dir = scratch(&format!("rendered-{name}"));
        let out = dir.join(name);
        let scene = rendered(&format!("{name}.json"));
        let o = monoslam(&["render", s(&scene), "--out", s(&out), "--layout", layout]);
        assert!(o.status.success(), "{}", stderr(&o));
        let stored = rendered(name);
        let (made, kept) = (files(&out), files(&stored));
        assert_eq!(made, kept, "{name}: the files differ");
        assert!(made.len() > 45, "{name}: {} files", made.len());
        for f in &made {
            assert!(
                std::fs::read(out.join(f)).unwrap() == std::fs::read(stored.join(f)).unwrap(),
                "{name}: {} differs",
                f.display()
            );
        }
        // Rendering into a folder that is not empty is refused, and leaves it as it was.
        let o = monoslam(&["render", s(&scene), "--out", s(&out), "--layout", layout]);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(stderr(&o).contains("exists and is not an empty folder"), "{}", stderr(&o));
        assert_eq!(files(&out), kept);
    }
}

/// The numbers of a TUM file's lines.
fn tum_rows(path: &Path) -> Vec<Vec<f64>> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| l.split_whitespace().map(|v| v.parse().unwrap()).collect())
        .collect()
}

#[test]
fn images_go_through_tracker_truth_and_filter_to_an_ate() {
    for name in ["room-tum", "room-euroc"] {
        let folder = rendered(name);
        let camera = folder.join("camera.json");
        let dir = scratch(&format!("pipeline-{name}"));
        let (t, g, e, r) = (dir.join("T.txt"), dir.join("G.tum"), dir.join("E.tum"), dir.join("R.json"));
        let exact = [
            "track",
            s(&folder),
            "--config",
            s(&camera),
            "--out",
            s(&t),
            "--truth-out",
            s(&g),
            "--run",
            "--trajectory",
            s(&e),
            "--report",
            s(&r),
        ];
        let o = monoslam(&exact);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        // The truth written is the scene's path, at the estimate's timestamps, frame by frame.
        let scene = Scene::from_json(&std::fs::read_to_string(rendered(&format!("{name}.json"))).unwrap()).unwrap();
        let (truth, estimate) = (tum_rows(&g), tum_rows(&e));
        assert_eq!(truth.len(), scene.poses.len(), "{name}");
        for (k, (row, pose)) in truth.iter().zip(&scene.poses).enumerate() {
            assert!((row[0] - k as f64 / scene.fps).abs() < 1e-6, "{name}: frame {k} at {}", row[0]);
            let p = nalgebra::Vector3::new(row[1], row[2], row[3]);
            assert!((p - pose.position).norm() < 1e-9, "{name}: frame {k}: {p} against {}", pose.position);
            let q = monoslam::geometry::Quat::new(row[7], row[4], row[5], row[6]);
            // (1e-7 rad: `angle_to` takes an arc cosine near 1, exact to about 1e-8.)
            assert!(q.angle_to(pose.world_from_camera) < 1e-7, "{name}: frame {k}");
        }
        assert_eq!(estimate.iter().map(|r| r[0]).collect::<Vec<_>>(), truth.iter().map(|r| r[0]).collect::<Vec<_>>());
        let report: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&r).unwrap()).unwrap();
        assert_eq!(report["metrics"]["frames"], 45, "{name}");
        // Started from the truth (the scene's filter knows the velocities to ±0.01), the run from
        // the images is within 1 % of the path (measured: 0.37 % TUM, 0.68 % EuRoC).
        let o = monoslam(&[
            "track",
            s(&folder),
            "--config",
            s(&camera),
            "--out",
            s(&t),
            "--run",
            "--init-from-truth",
            "--report",
            s(&r),
        ]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        let report: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&r).unwrap()).unwrap();
        let m = &report["metrics"];
        let ate = m["ate_rmse_sim3"].as_f64().unwrap() / m["trajectory_length"].as_f64().unwrap();
        assert!(ate < 0.01, "{name}: Sim(3) ATE {:.2} % of the path", 100.0 * ate);
        assert_eq!(report["health"]["trusted"], true, "{name}: {}", report["health"]);
    }
}
