//! `monoslam tune`: its output, its filter file, its errors.
#![cfg(not(target_arch = "wasm32"))]

mod common;

use common::cli::{example, monoslam, s, scratch};

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

#[test]
fn tune_prints_the_candidates_and_writes_a_filter_that_run_accepts() {
    let dir = scratch("tune");
    let tracks = dir.join("t.txt");
    let o = monoslam(&["simulate", &example("room"), "--tracks", s(&tracks)]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let out = dir.join("suggested.json");
    let o = monoslam(&["tune", s(&tracks), "--config", &example("room"), "--out", s(&out), "--max-frames", "40"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let stdout = text(&o.stdout);
    for needle in ["runs of up to 40 frames", "NIS/dof", "← chosen", "suggested: σ_a = σ_α = ", "wrote "] {
        assert!(stdout.contains(needle), "`{needle}` missing from\n{stdout}");
    }
    // The printed section is the file, every field of the filter in it.
    let start = stdout.find("{\"filter\"").unwrap();
    let file = std::fs::read_to_string(&out).unwrap();
    assert!(stdout[start..].starts_with(&file), "{stdout}\n{file}");
    let v: serde_json::Value = serde_json::from_str(&file).unwrap();
    let f = v["filter"].as_object().unwrap();
    assert_eq!(f.len(), monoslam::spec::FilterSpec::schema().len());
    assert_eq!(f["linear_accel_std"], f["angular_accel_std"]);
    // The room's own fields are kept: its gate, RANSAC off.
    assert_eq!((f["gate_chi2"].as_f64(), f["ransac"].is_null()), (Some(13.8155), true));
    let o = monoslam(&["run", s(&tracks), "--config", &example("room"), "--filter", s(&out)]);
    assert!(o.status.success(), "{}", text(&o.stderr));
}

#[test]
fn tune_refuses_bad_inputs_with_exit_2() {
    let dir = scratch("tune-bad");
    let (bad, empty) = (dir.join("bad.txt"), dir.join("empty.txt"));
    std::fs::write(&bad, "0 1 0 5\n0 1 1\n").unwrap();
    std::fs::write(&empty, "# nothing\n").unwrap();
    let missing = dir.join("missing.json");
    let room = example("room");
    let cases = [
        (vec!["tune", s(&bad), "--config", &room], format!("{}:2: expected 4 fields", bad.display())),
        (vec!["tune", s(&empty), "--config", &room], format!("{}: the tracks have no observations", empty.display())),
        (vec!["tune", s(&empty), "--config", s(&missing)], format!("{}: cannot read", missing.display())),
        (vec!["tune", s(&empty)], "--config".to_string()),
    ];
    for (args, needle) in cases {
        let o = monoslam(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", text(&o.stderr));
        assert!(text(&o.stderr).contains(&needle), "{args:?}: `{}` lacks `{needle}`", text(&o.stderr));
        assert!(!text(&o.stderr).contains("panicked"), "{}", text(&o.stderr));
    }
}
