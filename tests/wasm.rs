//! The wasm bindings in headless Node (`wasm-pack test --node`): the simulator's bytes and the
//! filter's report agree with the native build, errors arrive as JS `Error`s with the CLI's text,
//! and the streaming `Slam` class round-trips.
#![cfg(target_arch = "wasm32")]

mod common;

use js_sys::Reflect;
use monoslam::wasm::{
    ExperimentJs, Slam, TrackParser, TrackSet, example_scene, experiment_band, parse_tracks_js, run_slam, simulate,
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
    let e = ExperimentJs::new(common::SWEEP_EXPERIMENT).unwrap();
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
    assert!(
        message(ExperimentJs::new(r#"{"scene": {"file": "x.json"}}"#).err().unwrap()).contains("cannot read `x.json`")
    );
}
