//! The wasm bindings in headless Node (`wasm-pack test --node --features wasm-tests`; the host does
//! not build this file): the simulator's bytes and the
//! filter's report agree with the native build, errors arrive as JS `Error`s with the CLI's text,
//! the streaming `Slam` class round-trips, the page's `Runner` gives the golden report's numbers
//! and files and its health (the report's), `sceneFromTrajectory` makes a scene that simulates
//! and names a bad line, and `spread`, `chi2Band` and `filterSchema` are what the page draws and
//! builds from; the `Tracker` gives the native golden tracks of the s3 frames, bit for bit.
#![cfg(target_arch = "wasm32")]

mod common;

use js_sys::Reflect;
use monoslam::wasm::{
    ExperimentJs, RunnerJs, Slam, TrackParser, TrackSet, TrackerJs, builtin_scenes, check_frame_size, chi2_band,
    csv_fields, example_scene, experiment_band, experiment_files, filter_schema, parse_config_js, parse_tracks_js,
    parse_truth_js, run_slam, scene_from_trajectory_js, scene_noise, scene_schema, simulate, spread,
};
use wasm_bindgen::{JsCast, JsValue};
use wasm_bindgen_test::wasm_bindgen_test;

fn field(v: &JsValue, key: &str) -> JsValue {
    Reflect::get(v, &key.into()).unwrap()
}

fn text(v: &JsValue, key: &str) -> String {
    field(v, key).as_string().unwrap_or_else(|| panic!("{key} is not a string"))
}

fn to_json(v: &JsValue) -> serde_json::Value {
    serde_json::from_str(&js_sys::JSON::stringify(v).unwrap().as_string().unwrap()).unwrap()
}

/// The message of a thrown JS `Error`.
fn message(e: wasm_bindgen::JsError) -> String {
    let v: JsValue = e.into();
    let err: js_sys::Error = v.dyn_into().expect("a JS Error");
    err.message().into()
}

#[wasm_bindgen_test]
fn simulate_gives_the_native_bytes() {
    let out = simulate(common::SMALL_SCENE).unwrap();
    assert_eq!(text(&out, "tracks"), common::SMALL_TRACKS);
    assert!(text(&out, "truthTum").starts_with("# timestamp tx ty tz qx qy qz qw"));
    assert!(text(&out, "truthPoints").lines().count() > 30);
}

#[wasm_bindgen_test]
fn run_slam_gives_the_native_report() {
    let sim = simulate(common::RUN_SCENE).unwrap();
    let options = js_sys::Object::new();
    Reflect::set(&options, &"truthPoints".into(), &field(&sim, "truthPoints")).unwrap();
    Reflect::set(&options, &"initFromTruth".into(), &JsValue::TRUE).unwrap();
    let report =
        run_slam(&text(&sim, "tracks"), common::RUN_SCENE, Some(text(&sim, "truthTum")), options.into()).unwrap();
    let golden: serde_json::Value = serde_json::from_str(common::RUN_REPORT).unwrap();
    common::assert_json_close(&to_json(&report), &golden, 1e-9, &["timing"], "report");
    assert!(to_json(&field(&report, "timing"))["total_ms"].as_f64().unwrap() >= 0.0);
}

#[wasm_bindgen_test]
fn errors_are_js_errors_with_the_cli_text() {
    assert_eq!(
        message(parse_tracks_js("0 1 0 5\n0 1 1\n", "tracks.txt").unwrap_err()),
        "tracks.txt:2: expected 4 fields (frame feature dim value), found 3"
    );
    let bad_scene = example_scene("room").unwrap().replace("\"fx\": 500.0", "\"fx\": -5");
    assert_eq!(message(simulate(&bad_scene).unwrap_err()), "scene: camera.fx: must be a positive number, found -5");
    assert!(message(run_slam("0 1 0 1\n0 1 1 1\n", "{}", None, JsValue::UNDEFINED).unwrap_err()).contains("config: "));
    assert!(message(example_scene("attic").unwrap_err()).contains("attic"));
    assert_eq!(
        message(example_scene("attic").unwrap_err()),
        "no example scene called `attic` (there are `room` and `corridor`)"
    );
}

#[wasm_bindgen_test]
fn frame_sizes_are_judged_by_the_library_with_its_words() {
    assert!(check_frame_size(640, 480).is_ok() && check_frame_size(8192, 6000).is_ok());
    assert_eq!(
        message(check_frame_size(100_000, 10).unwrap_err()),
        "a 100000×10 image: at most 8192 pixels wide and tall"
    );
    assert_eq!(message(check_frame_size(8192, 8192).unwrap_err()), "a 8192×8192 image: at most 50 megapixels");
    assert!(message(check_frame_size(0, 480).unwrap_err()).contains("at least one pixel"));
}

#[wasm_bindgen_test]
fn the_builtin_scenes_are_listed_and_each_simulates() {
    let list = to_json(&builtin_scenes().unwrap());
    let names: Vec<&str> = list.as_array().unwrap().iter().map(|s| s["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["room", "corridor"]);
    for entry in list.as_array().unwrap() {
        let name = entry["name"].as_str().unwrap();
        assert!(!entry["description"].as_str().unwrap().is_empty(), "{name}: a description");
        let scene = example_scene(name).unwrap();
        assert!(simulate(&scene).is_ok(), "{name}");
    }
}

#[wasm_bindgen_test]
fn the_slam_class_steps_frame_by_frame() {
    let scene = example_scene("room").unwrap();
    let sim = simulate(&scene).unwrap();
    let options = js_sys::Object::new();
    Reflect::set(&options, &"truthTum".into(), &field(&sim, "truthTum")).unwrap();
    Reflect::set(&options, &"initFromTruth".into(), &JsValue::TRUE).unwrap();
    let mut slam = Slam::new(&scene, options.into()).unwrap();
    let parsed = parse_tracks_js(&text(&sim, "tracks"), "tracks").unwrap();
    let frames: js_sys::Array = field(&parsed, "frames").dyn_into().unwrap();
    let mut last = JsValue::NULL;
    for f in frames.iter().take(40) {
        let frame = field(&f, "frame").as_f64().unwrap() as u32;
        let obs = js_sys::Array::new();
        for o in js_sys::Array::from(&field(&f, "observations")).iter() {
            let o = js_sys::Array::from(&o);
            let x = js_sys::Object::new();
            Reflect::set(&x, &"feature".into(), &o.get(0)).unwrap();
            Reflect::set(&x, &"u".into(), &o.get(1)).unwrap();
            Reflect::set(&x, &"v".into(), &o.get(2)).unwrap();
            obs.push(&x);
        }
        last = slam.step(frame, obs.into()).unwrap();
    }
    let estimate = to_json(&last);
    assert_eq!(estimate["frame"], 39);
    assert!(estimate["measured"].as_u64().unwrap() >= 20);
    assert!(estimate["nis"].is_number() && estimate["map"].as_array().unwrap().len() >= 20);
    let n = slam.dim();
    assert_eq!(slam.state().len(), n);
    let block = slam.covariance_block(0, 0, 3, 3).unwrap();
    assert_eq!(block[1], block[3], "the covariance is symmetric");
    assert!(slam.covariance_block(n - 1, 0, 2, 1).is_err());
    // A frame out of order is an error, and the filter goes on.
    assert!(message(slam.step(5, js_sys::Array::new().into()).unwrap_err()).contains("frames must increase"));
    assert!(slam.step(40, js_sys::Array::new().into()).is_ok());
}

#[wasm_bindgen_test]
fn a_track_file_fed_in_pieces_is_the_whole_file() {
    let text = text(&simulate(common::SMALL_SCENE).unwrap(), "tracks");
    let mut parser = TrackParser::new("small.txt", Some(text.len() as f64));
    for chunk in text.as_bytes().chunks(37) {
        parser.feed(std::str::from_utf8(chunk).unwrap()).unwrap();
    }
    let set = parser.finish().unwrap();
    assert_eq!(set.to_text(), text);
    assert_eq!(set.frame_count(), 6);
    let stats = to_json(&set.stats().unwrap());
    assert_eq!((stats["frames"].as_u64(), stats["firstFrame"].as_u64()), (Some(6), Some(0)), "camelCase counts");
    assert_eq!(to_json(&parse_tracks_js(&text, "small.txt").unwrap())["lastFrame"], stats["lastFrame"]);
    let whole = TrackSet::from_text(&text, "small.txt").unwrap();
    assert_eq!(set.observations(2).unwrap(), whole.observations(2).unwrap());
    let mut bad = TrackParser::new("bad.txt", None);
    bad.feed("0 1 0 5\n0 1").unwrap();
    assert_eq!(message(bad.finish().unwrap_err()), "bad.txt:2: expected 4 fields (frame feature dim value), found 2");
    // Stepping a TrackSet gives what stepping its observations does.
    let scene = common::SMALL_SCENE;
    let mut a = Slam::new(scene, JsValue::UNDEFINED).unwrap();
    let mut b = Slam::new(scene, JsValue::UNDEFINED).unwrap();
    for i in 0..set.frame_count() {
        let via_set = to_json(&a.step_tracks(&set, i).unwrap());
        let flat = set.observations(i).unwrap();
        let obs = js_sys::Array::new();
        for o in flat.chunks(3) {
            let x = js_sys::Object::new();
            Reflect::set(&x, &"feature".into(), &JsValue::from_f64(o[0])).unwrap();
            Reflect::set(&x, &"u".into(), &JsValue::from_f64(o[1])).unwrap();
            Reflect::set(&x, &"v".into(), &JsValue::from_f64(o[2])).unwrap();
            obs.push(&x);
        }
        let via_js = to_json(&b.step(set.frame_number(i).unwrap(), obs.into()).unwrap());
        assert_eq!(via_set, via_js);
    }
}

#[wasm_bindgen_test]
fn an_experiment_gives_the_native_csv() {
    let e = ExperimentJs::new(common::SWEEP_EXPERIMENT, JsValue::UNDEFINED).unwrap();
    let mut csv = e.header() + "\n";
    let mut frames = Vec::new();
    for i in 0..e.run_count() {
        let r = e.run(i).unwrap();
        csv.push_str(&text(&r, "row"));
        csv.push('\n');
        frames.push(text(&r, "framesCsv"));
    }
    assert_eq!(
        common::without_time(&csv),
        common::without_time(common::SWEEP_SUMMARY),
        "same numbers natively and in wasm"
    );
    let band = to_json(&experiment_band(frames[..3].to_vec(), "reprojection_rms").unwrap());
    assert_eq!(band["frames"].as_array().unwrap().len(), band["mean"].as_array().unwrap().len());
    let needs = r#"{"scene": {"file": "x.json"}}"#;
    assert_eq!(experiment_files(needs).unwrap(), ["x.json"]);
    let e = ExperimentJs::new(needs, JsValue::NULL).err().unwrap();
    assert!(message(e).contains("the page needs the file `x.json`"));
    // Given as `{path: text}`, the file is read: here the room scene, inline.
    let files = js_sys::Object::new();
    Reflect::set(&files, &"x.json".into(), &monoslam::experiment::builtin_scene("room").unwrap().into()).unwrap();
    let e = ExperimentJs::new(needs, files.into()).unwrap();
    assert_eq!(e.run_count(), 1);
}

/// `{feature, u, v}` objects of the `index`-th frame of a set, as the page passes them to `step`.
fn observations_of(set: &TrackSet, index: usize) -> JsValue {
    let obs = js_sys::Array::new();
    for o in set.observations(index).unwrap().chunks(3) {
        let x = js_sys::Object::new();
        Reflect::set(&x, &"feature".into(), &JsValue::from_f64(o[0])).unwrap();
        Reflect::set(&x, &"u".into(), &JsValue::from_f64(o[1])).unwrap();
        Reflect::set(&x, &"v".into(), &JsValue::from_f64(o[2])).unwrap();
        obs.push(&x);
    }
    obs.into()
}

fn close(a: &serde_json::Value, b: &serde_json::Value, what: &str) {
    let (x, y) = (a.as_f64().unwrap_or_else(|| panic!("{what}: {a}")), b.as_f64().unwrap());
    assert!((x - y).abs() <= 1e-9 * y.abs().max(1.0), "{what}: {x} vs {y}");
}

#[wasm_bindgen_test]
fn the_runner_steps_the_golden_run_and_writes_its_files() {
    let sim = simulate(common::RUN_SCENE).unwrap();
    let options = js_sys::Object::new();
    Reflect::set(&options, &"truthTum".into(), &field(&sim, "truthTum")).unwrap();
    Reflect::set(&options, &"truthPoints".into(), &field(&sim, "truthPoints")).unwrap();
    Reflect::set(&options, &"initFromTruth".into(), &JsValue::TRUE).unwrap();
    let mut runner = RunnerJs::new(common::RUN_SCENE, options.into()).unwrap();
    let set = TrackSet::from_text(&text(&sim, "tracks"), "tracks.txt").unwrap();
    let golden: serde_json::Value = serde_json::from_str(common::RUN_REPORT).unwrap();
    let lines = golden["per_frame"].as_array().unwrap();
    assert_eq!(set.frame_count(), lines.len());
    for (i, want) in lines.iter().enumerate() {
        // Every other frame through `step` (observations from JS), the rest through `stepTracks`.
        let step = if i % 2 == 0 {
            runner.step_tracks(&set, i).unwrap()
        } else {
            runner.step(set.frame_number(i).unwrap(), observations_of(&set, i)).unwrap()
        };
        let step = to_json(&step);
        let (row, estimate) = (&step["row"], &step["estimate"]);
        assert_eq!(row["frame"], want["frame"]);
        assert_eq!(row["featuresInState"], want["features_in_state"]);
        assert_eq!(row["nisDof"], want["nis_dof"]);
        assert_eq!(estimate["featuresInState"], want["features_in_state"], "the estimate is camelCase");
        assert_eq!(estimate["poseCovariance"].as_array().map(Vec::len), Some(7));
        assert!(step["retired"].is_array());
        for (key, golden_key) in
            [("reprojectionRms", "reprojection_rms"), ("nees", "nees"), ("positionError", "position_error")]
        {
            if want[golden_key].is_null() {
                assert!(row[key].is_null(), "frame {i}: {key}");
            } else {
                close(&row[key], &want[golden_key], &format!("frame {i}: {key}"));
            }
        }
    }
    assert_eq!(runner.frames(), lines.len());
    let summary = to_json(&runner.summary().unwrap());
    let metrics = &golden["metrics"];
    assert_eq!(summary["frames"], metrics["frames"]);
    close(&summary["reprojectionRms"], &metrics["reprojection_rms"], "summary reprojection RMS");
    close(&summary["meanNisPerDof"], &metrics["mean_nis"], "summary mean NIS/dof");
    close(&summary["meanNees"], &metrics["mean_nees"], "summary mean NEES");
    close(&summary["ateRaw"], &metrics["ate_rmse"], "summary raw ATE");
    close(&summary["ateSim3"], &metrics["ate_rmse_sim3"], "summary Sim(3) ATE");
    close(&summary["sim3Scale"], &metrics["sim3_scale"], "summary Sim(3) scale");
    close(&summary["trajectoryLength"], &metrics["trajectory_length"], "summary path length");
    assert_eq!(summary["rejected"], metrics["rejected"]);
    assert!(summary["error"].is_null());
    // The trajectory is a TUM file with one pose per frame, the map an `id x y z` file.
    let tum = runner.trajectory_tum();
    let poses: Vec<Vec<f64>> = tum
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| l.split(' ').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(poses.len(), lines.len());
    assert!(poses.iter().all(|p| p.len() == 8));
    let fps = to_json(&parse_config_js(common::RUN_SCENE, "run-scene.json").unwrap())["fps"].as_f64().unwrap();
    let parsed = js_sys::Array::from(&parse_truth_js(&tum, fps, "estimate.tum").unwrap());
    assert_eq!(parsed.length() as usize, lines.len(), "the trajectory parses as TUM, frame by frame");
    for (p, want) in poses.iter().zip(lines) {
        for k in 0..3 {
            close(&serde_json::json!(p[k + 1]), &want["position"][k], "trajectory position");
        }
    }
    let map = runner.map_text();
    assert_eq!(map.lines().next(), Some("# id x y z (world coordinates)"));
    assert!(map.lines().skip(1).all(|l| l.split(' ').count() == 4));
    assert_eq!(runner.frames_csv().lines().count(), lines.len() + 1, "a header and one line per frame");
}

#[wasm_bindgen_test]
fn spread_chi2_band_and_the_filter_schema() {
    let s = to_json(&spread(vec![3.0, 1.0, 2.0, f64::NAN, f64::INFINITY]).unwrap());
    assert_eq!((s["mean"].as_f64(), s["n"].as_u64()), (Some(2.0), Some(3)), "non-finite values are left out");
    close(&s["low"], &serde_json::json!(1.1), "5 % quantile");
    close(&s["high"], &serde_json::json!(2.9), "95 % quantile");
    assert!(spread(vec![]).unwrap().is_null());
    let band = chi2_band(3).unwrap();
    assert!((band[0] - 0.2158).abs() < 1e-4 && (band[1] - 9.3484).abs() < 1e-4, "{band:?}");
    assert!(message(chi2_band(0).unwrap_err()).contains("dof"));
    let schema = to_json(&filter_schema().unwrap());
    let fields = schema.as_array().unwrap();
    assert_eq!(fields[0]["key"], "fps");
    let ransac = fields.iter().find(|f| f["key"] == "ransac").unwrap();
    // On by default (the library's FilterConfig default): the page's RANSAC switch starts ticked.
    let on = monoslam::ekf::FilterConfig::default().ransac.is_some();
    assert_eq!((ransac["kind"].as_str(), ransac["default"].is_object()), (Some("section"), on));
    // The gate's recovery is a bool of the filter group: the panel shows it as a checkbox.
    let recovery = fields.iter().find(|f| f["key"] == "recovery").unwrap();
    assert_eq!((recovery["kind"].as_str(), recovery["default"].as_bool()), (Some("bool"), Some(true)));
    assert!(ransac["fields"].as_array().unwrap().iter().any(|f| f["key"] == "threshold"));
    let gate = fields.iter().find(|f| f["key"] == "gate_chi2").unwrap();
    assert_eq!(gate["nullable"], "no gate");
}

#[wasm_bindgen_test]
fn the_scene_schema_names_the_keys_scene_noise_gives() {
    let schema = to_json(&scene_schema().unwrap());
    let keys = |group: &str| -> Vec<String> {
        schema[group].as_array().unwrap().iter().map(|f| f["key"].as_str().unwrap().to_string()).collect()
    };
    assert_eq!(keys("camera"), ["width", "height", "fx", "fy", "cx", "cy"]);
    let fx = &schema["camera"][2];
    assert_eq!(
        (fx["kind"].as_str(), fx["min"].as_f64(), fx["minExclusive"].as_bool()),
        (Some("number"), Some(0.0), Some(true))
    );
    let values = to_json(&scene_noise(common::RUN_SCENE, "the scene").unwrap());
    for group in ["noise", "corruption"] {
        let got: Vec<String> = values[group].as_object().unwrap().keys().cloned().collect();
        let mut want = keys(group);
        want.sort();
        let mut got = got;
        got.sort();
        assert_eq!(got, want, "{group}: sceneNoise gives the schema's keys");
    }
    assert_eq!(schema["corruption"][5]["default"].as_f64(), Some(20.0), "the swap distance's default");
}

#[wasm_bindgen_test]
fn csv_fields_reads_the_rows_the_experiment_writes() {
    let json = format!(r#"{{"scene": {}, "grid": {{"noise.pixel_std": [0.5]}}}}"#, common::RUN_SCENE);
    let e = ExperimentJs::new(&json, JsValue::NULL).unwrap();
    let header = csv_fields(&e.header()).unwrap();
    let row = text(&e.run(0).unwrap(), "row");
    let fields = csv_fields(&row).unwrap();
    assert_eq!(fields.len(), header.len(), "{header:?} / {fields:?}");
    assert_eq!((header[0].as_str(), fields[0].as_str()), ("noise.pixel_std", "0.5"));
    assert_eq!(csv_fields(r#""a,b","say ""hi""",,x"#).unwrap(), ["a,b", r#"say "hi""#, "", "x"]);
    assert!(message(csv_fields(r#""open,1"#).unwrap_err()).contains("quote"), "a malformed line is an error");
}

#[wasm_bindgen_test]
fn the_runner_health_is_the_report_health() {
    let sim = simulate(common::RUN_SCENE).unwrap();
    let options = || {
        let o = js_sys::Object::new();
        Reflect::set(&o, &"truthPoints".into(), &field(&sim, "truthPoints")).unwrap();
        Reflect::set(&o, &"initFromTruth".into(), &JsValue::TRUE).unwrap();
        o
    };
    let run_options = options();
    Reflect::set(&run_options, &"truthTum".into(), &field(&sim, "truthTum")).unwrap();
    let mut runner = RunnerJs::new(common::RUN_SCENE, run_options.into()).unwrap();
    let set = TrackSet::from_text(&text(&sim, "tracks"), "tracks.txt").unwrap();
    let empty = to_json(&runner.health().unwrap());
    assert_eq!((empty["trusted"].as_bool(), empty["warnings"].as_array().map(Vec::len)), (Some(true), Some(0)));
    for i in 0..set.frame_count() {
        runner.step_tracks(&set, i).unwrap();
    }
    let health = to_json(&runner.health().unwrap());
    let report = to_json(
        &run_slam(&text(&sim, "tracks"), common::RUN_SCENE, Some(text(&sim, "truthTum")), options().into()).unwrap(),
    );
    assert_eq!(health, report["health"], "Runner.health() is the report's health section");
    for key in ["blind_frames", "rejected_share", "recovery_frames", "trusted", "warnings"] {
        assert!(health.get(key).is_some(), "health has no {key}: {health}");
    }
}

#[wasm_bindgen_test]
fn scene_from_trajectory_makes_a_scene_that_simulates() {
    let tum: String = (0..60)
        .map(|i| {
            let t = f64::from(i) / 30.0;
            format!("{t:.6} {} 0 {} 0 0 0 1\n", 0.2 * t.sin(), 0.3 * t)
        })
        .collect();
    let options = js_sys::Object::new();
    Reflect::set(&options, &"points".into(), &JsValue::from(300)).unwrap();
    let made = scene_from_trajectory_js(&tum, "walk.tum", None, options.into()).unwrap();
    let info = to_json(&made);
    assert_eq!(
        (info["frames"].as_u64(), info["points"].as_u64(), info["irregularSteps"].as_u64()),
        (Some(60), Some(300), Some(0))
    );
    assert!((info["fps"].as_f64().unwrap() - 30.0).abs() < 1e-6, "{info}");
    assert!(info["medianVisible"].as_u64().unwrap() > 0);
    let sim = simulate(&text(&made, "scene")).unwrap();
    assert_eq!(text(&sim, "truthTum").lines().filter(|l| !l.starts_with('#')).count(), 60);
    let camera = r#"{"width": 320, "height": 240, "fx": 250, "fy": 250, "cx": 160, "cy": 120}"#;
    let small = to_json(&scene_from_trajectory_js(&tum, "walk.tum", Some(camera.into()), JsValue::UNDEFINED).unwrap());
    let scene: serde_json::Value = serde_json::from_str(small["scene"].as_str().unwrap()).unwrap();
    assert_eq!(scene["camera"]["width"], 320, "the camera given is the scene's");
    let e = message(
        scene_from_trajectory_js("0 0 0 0 0 0 0 1\n0.1 0 0\n", "bad.tum", None, JsValue::UNDEFINED).unwrap_err(),
    );
    assert!(e.starts_with("bad.tum:2"), "{e}");
}

#[wasm_bindgen_test]
fn the_tracker_gives_the_native_tracks_of_the_s3_frames() {
    let frames = common::s3_gray_frames();
    let (w, h, _) = frames[0];
    let mut t = TrackerJs::new(None, w, h).unwrap();
    let mut rgba = TrackerJs::new(Some(String::new()), w, h).unwrap();
    for (k, (_, _, gray)) in frames.iter().enumerate() {
        let f = t.track(gray).unwrap();
        assert_eq!(field(&f, "frame").as_f64(), Some(k as f64));
        let ids = to_json(&field(&f, "ids"));
        assert_eq!(ids.as_array().unwrap().len(), to_json(&field(&f, "u")).as_array().unwrap().len());
        let bytes: Vec<u8> = gray.iter().flat_map(|&g| [g, g, g, 255]).collect();
        assert_eq!(to_json(&rgba.track_rgba(&bytes).unwrap()), to_json(&f));
    }
    assert_eq!(t.frames(), 12);
    assert!(t.tracks_text() == common::S3_TRACK_GOLDEN, "the wasm tracks differ from the native golden file");
    let e = message(t.track(&[0; 10]).unwrap_err());
    assert_eq!(e, "frame 12: 10 bytes, but a 640×480 grayscale frame has 307200");
    let e = TrackerJs::new(Some(r#"{"window": 4}"#.into()), w, h).err().map(message).unwrap();
    assert!(e.contains("tracker.window"), "{e}");
}

/// The simd128 kernels give the scalar kernels' bits (wasm has no FMA; both sum in the same
/// order), on the full product and on the mirrored triangle, with edge tiles and tiny `k`.
#[wasm_bindgen_test]
fn the_simd128_kernels_give_the_scalar_bits() {
    use monoslam::linalg::{Isa, Operand, Scratch, Shape, sub_abt_with};
    assert_eq!(Isa::detected(), Isa::Simd128, "the wasm tests are built with +simd128 (.cargo/config.toml)");
    let mut state = 0x9E37_79B9_7F4A_7C15u64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    for &(n, k) in &[(1, 1), (5, 2), (16, 3), (37, 20), (101, 58)] {
        let w: Vec<f64> = (0..n * k).map(|_| next()).collect();
        let mut p0: Vec<f64> = (0..n * n).map(|_| next()).collect();
        for j in 0..n {
            for i in 0..j {
                p0[j + i * n] = p0[i + j * n];
            }
        }
        let op = Operand { data: &w, ld: n, rows: n };
        for shape in [Shape::Full, Shape::UpperMirrored] {
            let run = |isa| {
                let mut p = p0.clone();
                sub_abt_with(isa, &mut p, n, op, op, k, shape, &mut Scratch::default());
                p.iter().map(|v| v.to_bits()).collect::<Vec<u64>>()
            };
            assert_eq!(run(Isa::Simd128), run(Isa::Scalar), "n {n} k {k} {shape:?}");
        }
    }
}

// ---- dataset folders, the frame clock and the renderer (the page's Camera source) ---------------

/// `tests/data/rendered/…` files, as the page reads them from a folder.
macro_rules! rendered {
    ($path:literal) => {
        include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/rendered/", $path))
    };
}

/// A JS object of string fields.
fn object(fields: &[(&str, &str)]) -> JsValue {
    let o = js_sys::Object::new();
    for (k, v) in fields {
        Reflect::set(&o, &(*k).into(), &(*v).into()).unwrap();
    }
    o.into()
}

/// The room-tum folder's paths, as a browser's folder picker gives them.
fn room_tum_paths() -> Vec<String> {
    let mut paths: Vec<String> =
        ["rgb.txt", "groundtruth.txt", "camera.json"].iter().map(|f| format!("room-tum/{f}")).collect();
    for line in rendered!("room-tum/rgb.txt").lines().filter(|l| !l.starts_with('#')) {
        paths.push(format!("room-tum/{}", line.split_whitespace().nth(1).unwrap()));
    }
    paths
}

#[wasm_bindgen_test]
fn a_tum_folder_gives_the_cli_s_clock_config_and_truth() {
    use monoslam::wasm::{dataset_from_texts, dataset_plan};
    let paths = room_tum_paths();
    let plan = dataset_plan(paths.clone()).unwrap();
    assert_eq!(
        to_json(&plan),
        serde_json::json!({"layout": "tum", "layoutName": "TUM RGB-D", "folder": "room-tum/", "list": "room-tum/rgb.txt",
            "imageDir": "room-tum/", "calibration": null, "truth": "room-tum/groundtruth.txt", "truthSensor": null,
            "camera": "room-tum/camera.json"})
    );
    let texts = object(&[
        ("list", rendered!("room-tum/rgb.txt")),
        ("truth", rendered!("room-tum/groundtruth.txt")),
        ("camera", rendered!("room-tum/camera.json")),
    ]);
    let d = to_json(&dataset_from_texts(plan.clone(), texts, paths.clone()).unwrap());
    assert_eq!(d["images"].as_array().unwrap().len(), 45);
    // 30 Hz from timestamps written to the µs (the median interval 0.033333 s), as the CLI's.
    let fps = d["fps"].as_f64().unwrap();
    assert!((fps - 30.0).abs() < 1e-3 && d["skipped"] == 0, "{fps} frames/s, {} skipped", d["skipped"]);
    assert_eq!(d["frames"][44], 44);
    // The truth at the images' times is the folder's own truth (the renderer's, at its frames).
    let truth = &d["truth"];
    assert_eq!((truth["file"].as_str(), truth["withPose"].as_u64()), (Some("room-tum/groundtruth.txt"), Some(45)));
    // (To 1e-12: the poses are read, their quaternions normalised, and written again.)
    let rows = |t: &str| monoslam::formats::tum::parse_tum(t).unwrap();
    let (got, want) = (rows(truth["tum"].as_str().unwrap()), rows(rendered!("room-tum/groundtruth.txt")));
    assert_eq!(got.len(), want.len());
    for (a, b) in got.iter().zip(&want) {
        assert_eq!(a.timestamp, b.timestamp);
        assert!(
            (a.pose.position - b.pose.position).norm() < 1e-12
                && a.pose.world_from_camera.angle_to(b.pose.world_from_camera) < 1e-7
        );
    }
    // The config: camera.json with the clock's rate and the truth's first pose.
    let config: serde_json::Value = serde_json::from_str(d["config"].as_str().unwrap()).unwrap();
    assert_eq!(config["filter"]["fps"].as_f64(), Some(fps));
    assert_eq!(config["filter"]["initial_position"], serde_json::json!([-2.0, -1.0, 1.2]));
    assert_eq!(config["filter"]["velocity_std"], 0.01, "the folder's own filter section is kept");
    // An unordered list: the file and the line.
    let bad =
        rendered!("room-tum/rgb.txt").replacen("0.033333 rgb/0.033333.png\n", "", 1) + "0.033333 rgb/0.033333.png\n";
    let texts = object(&[("list", &bad), ("truth", rendered!("room-tum/groundtruth.txt"))]);
    let plan_without_camera = plan.clone();
    Reflect::set(&plan_without_camera, &"camera".into(), &JsValue::NULL).unwrap();
    let e = message(dataset_from_texts(plan_without_camera, texts, paths.clone()).unwrap_err());
    assert!(
        e.starts_with("room-tum/rgb.txt:47: timestamp 0.033333 does not come after the previous line's 1.466667"),
        "{e}"
    );
}

#[wasm_bindgen_test]
fn an_euroc_folder_takes_its_camera_from_sensor_yaml_and_its_truth_through_t_bs() {
    use monoslam::wasm::{dataset_from_texts, dataset_plan};
    let mut paths: Vec<String> =
        ["mav0/cam0/data.csv", "mav0/cam0/sensor.yaml", "mav0/state_groundtruth_estimate0/data.csv"]
            .iter()
            .map(|f| format!("room-euroc/{f}"))
            .collect();
    for line in rendered!("room-euroc/mav0/cam0/data.csv").lines().filter(|l| !l.starts_with('#')) {
        paths.push(format!("room-euroc/mav0/cam0/data/{}", line.split(',').nth(1).unwrap()));
    }
    let plan = dataset_plan(paths.clone()).unwrap();
    assert_eq!(text(&plan, "layout"), "euroc");
    assert!(field(&plan, "camera").is_null());
    let texts = object(&[
        ("list", rendered!("room-euroc/mav0/cam0/data.csv")),
        ("calibration", rendered!("room-euroc/mav0/cam0/sensor.yaml")),
        ("truth", rendered!("room-euroc/mav0/state_groundtruth_estimate0/data.csv")),
    ]);
    let d = to_json(&dataset_from_texts(plan, texts, paths).unwrap());
    assert_eq!(d["configFrom"].as_str(), Some("room-euroc/mav0/cam0/sensor.yaml"));
    assert!((d["fps"].as_f64().unwrap() - 20.0).abs() < 1e-9, "{}", d["fps"]);
    let config: serde_json::Value = serde_json::from_str(d["config"].as_str().unwrap()).unwrap();
    assert_eq!(config["camera"]["distortion"]["model"], "radtan");
    // The body's truth through cam0's T_BS is the camera's path the folder was rendered along.
    let scene = monoslam::scene::Scene::from_json(rendered!("room-euroc.json")).unwrap();
    let truth = monoslam::formats::tum::parse_tum(d["truth"]["tum"].as_str().unwrap()).unwrap();
    assert_eq!(truth.len(), scene.poses.len());
    for (t, p) in truth.iter().zip(&scene.poses) {
        assert!((t.pose.position - p.position).norm() < 1e-9, "{} against {}", t.pose.position, p.position);
    }
}

#[wasm_bindgen_test]
fn the_frame_clock_numbers_a_dropped_image_as_a_gap_in_the_files() {
    use monoslam::wasm::FrameClockJs;
    let clock = FrameClockJs::new(vec![100.0, 100.05, 100.1, 100.2]).unwrap();
    assert_eq!((clock.fps().round(), clock.frames()), (20.0, vec![0, 1, 2, 4]));
    assert_eq!(clock.timestamp_of(4), 100.2);
    assert!(message(FrameClockJs::new(vec![1.0]).err().unwrap()).contains("a frame rate needs at least two"));
    // The tracker's frames 0–3 become the clock's ids; the runner's trajectory is at the images' times.
    let mut tracker = TrackerJs::new(None, 64, 48).unwrap();
    let image: Vec<u8> = (0..64 * 48).map(|i| (((i % 64) * 4) ^ ((i / 64) * 5)) as u8).collect();
    for _ in 0..4 {
        tracker.track(&image).unwrap();
    }
    let frames: std::collections::BTreeSet<u32> = tracker
        .tracks_text_at(&clock)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| l.split(' ').next().unwrap().parse().unwrap())
        .collect();
    assert_eq!(frames.into_iter().collect::<Vec<_>>(), vec![0, 1, 2, 4]);
    let config =
        r#"{"camera": {"width": 64, "height": 48, "fx": 50, "fy": 50, "cx": 32, "cy": 24}, "filter": {"fps": 20}}"#;
    let mut runner = RunnerJs::new(config, JsValue::UNDEFINED).unwrap();
    for f in [0, 1, 2, 4] {
        runner.step(f, js_sys::Array::new().into()).unwrap();
    }
    let times: Vec<String> = runner
        .trajectory_tum_at(&clock)
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| l.split(' ').next().unwrap().to_string())
        .collect();
    assert_eq!(times, ["100", "100.05", "100.1", "100.2"]);
}

#[wasm_bindgen_test]
fn the_scene_renderer_gives_the_scene_s_frames_and_path() {
    use monoslam::wasm::SceneRendererJs;
    let scene_text = rendered!("room-tum.json");
    let r = SceneRendererJs::new(scene_text, "room-tum.json").unwrap();
    assert_eq!((r.width(), r.height(), r.frames(), r.fps()), (256, 192, 45, 30.0));
    let frame = r.frame(3).unwrap();
    assert_eq!(frame.len(), 256 * 192);
    // The library's renderer, as monoslam render draws it (tests/rendered.rs: its PNGs, byte for byte).
    let scene = monoslam::scene::Scene::from_json(scene_text).unwrap();
    let spec: monoslam::scene::SceneSpec = monoslam::json::parse_json(scene_text).unwrap();
    let render = monoslam::render::Render::from_spec(spec.render.as_ref().unwrap()).unwrap();
    assert!(frame == monoslam::render::Renderer::new(&scene, &render).frame(3));
    // Its path: the simulator's truth file of the same scene.
    let rows = |t: &str| t.lines().filter(|l| !l.starts_with('#')).count();
    assert_eq!(rows(&r.truth_tum()), 45);
    assert!(message(r.frame(45).err().unwrap()).contains("the scene has 45 frames"));
    let e = message(SceneRendererJs::new(common::SMALL_SCENE, "small.json").err().unwrap());
    assert_eq!(e, "small.json: no \"render\" section: nothing to draw (see docs/formats.md)");
}
