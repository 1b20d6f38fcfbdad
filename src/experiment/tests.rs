use super::*;

#[test]
fn scene_and_init_from_truth_parameters_act_on_the_run() {
    let e = parse(
        r#"{"grid": {"scene": ["room", "corridor"], "init_from_truth": [true, false]}, "seeds": [1],
            "set": {"trajectory.frames": null}}"#,
    );
    // `set` paths apply to each point's own scene; `trajectory.frames` null keeps its own.
    let e = e.unwrap();
    let plan = e.plan().unwrap();
    assert_eq!(plan.len(), 4);
    let room: Value = serde_json::from_str(builtin_scene("room").unwrap()).unwrap();
    assert_eq!(e.document(&plan[0]).unwrap()["camera"], room["camera"]);
    assert_ne!(
        e.document(&plan[0]).unwrap()["trajectory"],
        e.document(&plan[2]).unwrap()["trajectory"],
        "room, then corridor"
    );
    assert_eq!(plan.iter().map(|r| r.init_from_truth).collect::<Vec<_>>(), [true, false, true, false]);
    assert!(
        e.document(&plan[0]).unwrap().get("init_from_truth").is_none()
            && e.document(&plan[0]).unwrap().get("scene").is_none()
    );
    assert_ne!(plan[0].id, plan[1].id, "the start mode is part of the run's identity");
    assert_eq!(e.label(&plan[3]), "scene=\"corridor\", init_from_truth=false, seed=1");
    let bad = parse(r#"{"grid": {"scene": ["room"], "init_from_truth": [1]}}"#).unwrap_err();
    assert_eq!(bad.key, "init_from_truth (point 0)");
    let bad = parse(r#"{"grid": {"scene": ["nowhere"]}}"#).unwrap_err();
    assert!(bad.key.starts_with("grid.scene"), "{bad}");
}

#[test]
fn the_ate_percentage_needs_both_and_a_path() {
    assert_eq!(ate_percent(Some(0.05), Some(10.0)), Some(0.5));
    assert_eq!(ate_percent(None, Some(10.0)), None);
    assert_eq!(ate_percent(Some(0.05), Some(0.0)), None);
}

fn no_files(_: &str) -> Result<String, String> {
    Err("no files here".to_string())
}

fn parse(text: &str) -> Result<Experiment, SpecError> {
    Experiment::from_json(text, &mut no_files)
}

#[test]
fn a_grid_is_the_product_and_seeds_multiply_it() {
    let e = parse(r#"{"scene": "room", "seeds": 3, "grid": {"noise.pixel_std": [0, 1], "filter.linear_accel_std": [0.1, 0.3, 1]}}"#).unwrap();
    assert_eq!(e.points.len(), 6);
    let plan = e.plan().unwrap();
    assert_eq!(plan.len(), 18);
    assert_eq!(e.document(&plan[4]).unwrap()["noise"]["pixel_std"], 0);
    assert_eq!(e.document(&plan[4]).unwrap()["filter"]["linear_accel_std"], 0.3);
    assert_eq!(plan[4].seed, Some(1));
    assert_eq!(e.document(&plan[4]).unwrap()["noise"]["seed"], 1);
    // Ids are distinct, and stable.
    let ids: std::collections::HashSet<&str> = plan.iter().map(|r| r.id.as_str()).collect();
    assert_eq!(ids.len(), 18);
    assert_eq!(e.plan().unwrap()[4].id, plan[4].id);
}

#[test]
fn comma_paths_set_several_keys_and_seeds_reach_the_corruption() {
    let e = parse(r#"{"scene": "room", "seeds": [7], "set": {"outliers": {"fraction": 0.1}}, "list": [{"camera.fx,camera.fy": 400}]}"#).unwrap();
    let run = &e.plan().unwrap()[0];
    let doc = e.document(run).unwrap();
    assert_eq!((doc["camera"]["fx"].as_f64(), doc["camera"]["fy"].as_f64()), (Some(400.0), Some(400.0)));
    assert_eq!(doc["outliers"]["seed"], 1007);
    assert_eq!(e.label(run), "camera.fx,camera.fy=400, seed=7");
}

#[test]
fn a_file_that_is_not_an_experiment_is_told_so_in_json_words() {
    for (text, found) in
        [("[1, 2]", "found an array"), ("\"room\"", "found a string"), (" 3", "found a number"), ("null", "found null")]
    {
        let e = parse(text).unwrap_err();
        assert!(e.key.is_empty(), "{text}: {e}");
        assert!(e.message.starts_with("the file is not an experiment: expected a JSON object"), "{text}: {e}");
        assert!(e.message.contains(found) && !e.message.contains("ExperimentSpec"), "{text}: {e}");
    }
    let e = parse(r#"{"scene": "room", "grid": [1]}"#).unwrap_err();
    assert_eq!(e.key, "grid");
    assert!(e.message.contains("invalid type: an array, expected an object"), "{e}");
}

#[test]
fn errors_name_the_key_and_the_run() {
    let cases = [
        (r#"{"scene": "attic"}"#, "scene"),
        (r#"{"scene": "room", "grid": {"noise.pixel_std": []}}"#, "grid.noise.pixel_std"),
        (r#"{"scene": "room", "grid": {"camera.fx": [500, -1]}}"#, "camera.fx"),
        (r#"{"scene": "room", "seeds": 0}"#, "seeds"),
        (r#"{"scene": "room", "seeds": []}"#, "seeds"),
        (r#"{"scene": "room", "seeds": [1, 2, 1]}"#, "seeds"),
        (r#"{"scene": "room", "grid": {"noise.pixel_std": [1, 2, 1]}}"#, "grid"),
        (r#"{"scene": "room", "list": []}"#, "list"),
        (r#"{"scene": "room", "sweep": {}}"#, "sweep"),
        (r#"{"scene": {"file": "room.json"}}"#, "scene.file"),
        (r#"{"tracks": {"file": "t.txt"}}"#, "tracks.file"),
    ];
    for (text, key) in cases {
        let e = parse(text).unwrap_err();
        assert_eq!(e.key, key, "{text}: {e}");
    }
    let e = parse(r#"{"scene": "room", "grid": {"camera.fx": [500, -1]}}"#).unwrap_err();
    assert!(e.message.contains("in run camera.fx=-1"), "{e}");
}

#[test]
fn hostile_grids_and_lists_are_refused_quickly() {
    let numbers = |n: usize| (0..n).map(|i| i.to_string()).collect::<Vec<_>>().join(", ");
    // A large value in a grid is copied into every point: 300 kB × 10⁴ points is refused
    // before the points are made.
    let big = format!("{{{}}}", (0..20_000).map(|i| format!(r#""k{i}": {i}"#)).collect::<Vec<_>>().join(", "));
    let text =
        format!(r#"{{"scene": "room", "grid": {{"outliers": [{big}], "noise.pixel_std": [{}]}}}}"#, numbers(10_000));
    let e = parse(&text).unwrap_err();
    assert_eq!(e.key, "grid");
    assert!(e.message.contains(&format!("more than the limit of {MAX_POINT_BYTES}")), "{e}");
    // Many distinct scenes, many parameters, a large `set`: each is refused at the first bad
    // point, in linear time (each once took minutes).
    let start = std::time::Instant::now();
    let scenes = (0..20_000).map(|i| format!(r#"{{"a": {i}}}"#)).collect::<Vec<_>>().join(", ");
    let e = parse(&format!(r#"{{"scene": "room", "grid": {{"scene": [{scenes}]}}}}"#)).unwrap_err();
    assert!(e.message.contains("(in run scene={\"a\":0}"), "{e}");
    let list = (0..20_000).map(|i| format!(r#"{{"k{i}": 1}}"#)).collect::<Vec<_>>().join(", ");
    assert_eq!(parse(&format!(r#"{{"scene": "room", "list": [{list}]}}"#)).unwrap_err().key, "list[0]");
    let set = (0..20_000).map(|i| format!(r#""x{i}": 1"#)).collect::<Vec<_>>().join(", ");
    let text =
        format!(r#"{{"scene": "room", "set": {{{set}}}, "grid": {{"noise.pixel_std": [{}]}}}}"#, numbers(20_000));
    assert_eq!(parse(&text).unwrap_err().key, "x0");
    assert!(start.elapsed().as_secs_f64() < 10.0, "{:?}", start.elapsed());
}

#[test]
fn runs_give_rows_and_frames_and_numbers_have_six_digits() {
    let e = parse(
        r#"{"scene": "room", "seeds": 1, "set": {"trajectory.frames": 40, "trajectory.keyframes": [
        {"frame": 0, "position": [-2, -1, 1.2], "look_at": [0.8, 0, 0.75]},
        {"frame": 39, "position": [-1.5, -0.6, 1.25], "look_at": [1.0, 0.4, 0.8]}]}}"#,
    )
    .unwrap();
    let plan = e.plan().unwrap();
    let r = e.run(&plan[0], &mut || 0.0).unwrap();
    assert_eq!(r.summary.len(), e.summary_header().split(',').count() - 1, "all columns but the time");
    assert_eq!(r.frames_csv.lines().count(), 41);
    assert!(!r.diverged);
    assert_eq!(num(Some(0.123456789)), "0.123457");
    assert_eq!(num(Some(1234567.0)), "1234570");
    assert_eq!(num(None), "");
    assert_eq!(num(Some(f64::NAN)), "");
}

#[test]
fn the_band_is_mean_and_quantiles_over_runs() {
    let e = parse(
        r#"{"scene": "room", "seeds": 3, "set": {"trajectory.frames": 20, "trajectory.keyframes": [
        {"frame": 0, "position": [-2, -1, 1.2], "look_at": [0.8, 0, 0.75]},
        {"frame": 19, "position": [-1.8, -0.8, 1.2], "look_at": [0.9, 0.2, 0.8]}]}}"#,
    )
    .unwrap();
    let runs: Vec<Vec<FrameReport>> = e
        .plan()
        .unwrap()
        .iter()
        .map(|s| parse_frames_csv(&e.run(s, &mut || 0.0).unwrap().frames_csv).unwrap())
        .collect();
    let refs: Vec<&[FrameReport]> = runs.iter().map(Vec::as_slice).collect();
    let b = band(&refs, &|f| f.reprojection_rms);
    assert!(!b.frames.is_empty());
    for i in 0..b.frames.len() {
        assert!(b.low[i] <= b.mean[i] && b.mean[i] <= b.high[i]);
    }
}

#[test]
fn the_anees_band_and_the_share_of_frames_inside_it() {
    // S = 2: [χ²₀.₀₂₅(6), χ²₀.₉₇₅(6)] / 2 = [1.237 344 / 2, 14.449 375 / 2] (standard tables).
    let (low, high) = anees_band(2);
    assert!((low - 1.237_344 / 2.0).abs() < 1e-5 && (high - 14.449_375 / 2.0).abs() < 1e-5, "{low} {high}");
    assert_eq!(anees_band(20), crate::metrics::chi2::mean_band_95(3.0, 20));
    let row = |frame, nees| FrameReport { nees, ..FrameReport::blank(frame) };
    // Frame 0: mean 3 (inside); 1: 15 (above); 2: a run without NEES (left out); 3: 0.1 (below);
    // 4: exactly the upper end (inside).
    let a = vec![row(0, Some(3.0)), row(1, Some(10.0)), row(2, None), row(3, Some(0.1)), row(4, Some(high))];
    let b = vec![row(0, Some(3.0)), row(1, Some(20.0)), row(2, Some(3.0)), row(3, Some(0.1)), row(4, Some(high))];
    let got = anees_in_band(&[a.clone(), b]).unwrap();
    assert_eq!((got.runs, got.frames, got.inside, got.low, got.high), (2, 4, 2, low, high));
    assert_eq!(got.share, 0.5);
    // One run: the band of a single NEES, [0.216, 9.348].
    let one = anees_in_band(&[&a[..]]).unwrap();
    assert!((one.low - 0.215_795).abs() < 1e-5 && (one.high - 9.348_404).abs() < 1e-5, "{one:?}");
    assert_eq!((one.frames, one.inside), (4, 2), "3 and 7.22 inside; 10 and 0.1 outside");
    let none: [Vec<FrameReport>; 0] = [];
    assert_eq!(anees_in_band(&none), None);
    assert_eq!(anees_in_band(&[vec![row(0, None)]]), None);
    // The pose's NEES (6 dof) of one run: the band [χ²₀.₀₂₅(6), χ²₀.₉₇₅(6)] = [1.237, 14.449]:
    // 3, 10 and 14.4 inside, 0.1 outside.
    let pose = |frame, v| FrameReport { nees_pose: Some(v), ..FrameReport::blank(frame) };
    let runs = [vec![pose(0, 3.0), pose(1, 10.0), pose(2, 0.1), pose(3, 14.4)]];
    let got = anees_in_band_of(&runs, &|f| f.nees_pose, 6).unwrap();
    assert_eq!((got.dof, got.frames, got.inside), (6, 4, 3));
    assert!((got.low - 1.237_344).abs() < 1e-5 && (got.high - 14.449_375).abs() < 1e-5, "{got:?}");
    assert_eq!(anees_in_band_of(&runs, &|f| f.nees, 3), None, "no position NEES in these lines");
}

#[test]
fn the_file_references_are_every_file_the_parser_asks_for() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/experiments");
    for name in ["robustness.json", "s3-real.json", "noise-levels.json"] {
        let text = std::fs::read_to_string(format!("{dir}/{name}")).unwrap();
        let refs = file_references(&text).unwrap();
        let mut asked = Vec::new();
        let mut load = |p: &str| {
            asked.push(p.to_string());
            std::fs::read_to_string(format!("{dir}/{p}")).map_err(|e| e.to_string())
        };
        Experiment::from_json(&text, &mut load).unwrap();
        asked.dedup();
        assert_eq!(refs, asked, "{name}");
    }
    let refs = file_references(r#"{"grid": {"scene": [{"file": "a.json"}, {"file": "a.json"}, "room"]}}"#);
    assert_eq!(refs.unwrap(), ["a.json"]);
    assert!(file_references("{").is_err());
}

#[test]
fn fnv1a_is_the_published_fnv1a_64() {
    // The reference values of the FNV authors' test suite.
    assert_eq!(fnv1a(b""), 0xcbf2_9ce4_8422_2325);
    assert_eq!(fnv1a(b"a"), 0xaf63_dc4c_8601_ec8c);
    assert_eq!(fnv1a(b"foobar"), 0x8594_4171_f739_67e8);
}

#[test]
fn shards_are_parsed_0_based_and_bad_ones_refused() {
    assert_eq!(Shard::parse("0/4"), Ok(Shard { index: 0, count: 4 }));
    assert_eq!(Shard::parse("3/4"), Ok(Shard { index: 3, count: 4 }));
    assert_eq!(Shard::parse("0/1").unwrap().to_string(), "0/1");
    for (text, needle) in [
        ("4/4", "0-based: 0 to 3 for 4 shards"),
        ("0/0", "at least 1"),
        ("1", "expected INDEX/COUNT"),
        ("a/4", "expected INDEX/COUNT"),
        ("-1/4", "expected INDEX/COUNT"),
        ("+1/4", "expected INDEX/COUNT"),
        ("1/4/5", "expected INDEX/COUNT"),
        (" 1/4", "expected INDEX/COUNT"),
        ("0/100001", "at most 100000 shards"),
        ("0/99999999999999999999", "expected INDEX/COUNT"),
    ] {
        let e = Shard::parse(text).unwrap_err();
        assert!(e.contains(needle), "{text}: {e}");
    }
}

#[test]
fn the_shards_cut_a_plan_into_disjoint_slices_of_about_equal_size() {
    let text = include_str!("../../examples/experiments/noise-levels.json");
    let plan = Experiment::from_json(text, &mut |_| Err("no files".into())).unwrap().plan().unwrap();
    assert_eq!(plan.len(), 200);
    for count in [1, 3, 7, 8] {
        let shards: Vec<Shard> = (0..count).map(|index| Shard { index, count }).collect();
        let mut sizes = vec![0usize; count as usize];
        for run in &plan {
            let holders: Vec<&Shard> = shards.iter().filter(|s| s.holds(run)).collect();
            assert_eq!(holders.len(), 1, "run {} is in exactly one of {count} shards", run.id);
            sizes[holders[0].index as usize] += 1;
            assert_eq!(Shard::of(&run.id, count), holders[0].index);
        }
        // 200 runs over `count` shards: each within 50 % of the mean (a binomial's spread is
        // far smaller; a hash that ignored bits of the id would pile runs into few shards).
        let mean = plan.len() as f64 / count as f64;
        assert!(sizes.iter().all(|s| (*s as f64 - mean).abs() <= 0.5 * mean), "{count} shards: {sizes:?}");
    }
    // The assignment is the id's alone: a pinned id and its shards.
    assert_eq!(Shard::of("0000000000000000", 1), 0);
    let h = fnv1a(b"0123456789abcdef");
    assert_eq!(Shard::of("0123456789abcdef", 7), h % 7);
}
