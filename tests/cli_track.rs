//! `monoslam track` from the command line: the golden tracks of the s3 frames from a folder or
//! from files, `--run` on to the filter, and bad frames refused with status 2, nothing written.
#![cfg(not(target_arch = "wasm32"))]

mod common;

use common::cli::{monoslam, s, scratch, stderr};

/// data/s3/frames: frames 0–11 of the real drive.
fn s3_frames() -> String {
    format!("{}/data/s3/frames", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn track_writes_the_golden_tracks_from_a_folder_or_from_files() {
    let dir = scratch("track-golden");
    let out = dir.join("t.txt");
    let o = monoslam(&["track", &s3_frames(), "--out", s(&out)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let stdout = String::from_utf8(o.stdout).unwrap();
    assert!(stdout.contains("12 frames of 640×480") && stdout.contains("track length"), "{stdout}");
    assert!(std::fs::read_to_string(&out).unwrap() == common::S3_TRACK_GOLDEN, "not the golden tracks");
    // The same frames listed one by one, in order.
    let files: Vec<String> = (0..12).map(|k| format!("{}/{k:05}.jpg", s3_frames())).collect();
    let out2 = dir.join("t2.txt");
    let mut args = vec!["track"];
    args.extend(files.iter().map(String::as_str));
    args.extend(["--out", s(&out2)]);
    let o = monoslam(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&out2).unwrap(), common::S3_TRACK_GOLDEN);
}

#[test]
fn track_run_goes_on_to_the_filter() {
    let dir = scratch("track-run");
    let (out, report) = (dir.join("t.txt"), dir.join("report.json"));
    let camera = format!("{}/data/s3/camera.json", env!("CARGO_MANIFEST_DIR"));
    let o = monoslam(&["track", &s3_frames(), "--config", &camera, "--out", s(&out), "--run", "--report", s(&report)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let stdout = String::from_utf8(o.stdout).unwrap();
    assert!(stdout.contains("reprojection RMS") && stdout.contains("health"), "{stdout}");
    let r: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    assert_eq!(r["metrics"]["frames"], 12);
    assert!(r["metrics"]["reprojection_rms"].as_f64().unwrap() < 1.5, "{}", r["metrics"]);
    // --run needs the camera.
    let o = monoslam(&["track", &s3_frames(), "--out", s(&dir.join("x.txt")), "--run"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

/// A PNG's bytes with its header's width and height replaced (and the header's CRC redone), so
/// that any size can be claimed without the pixels.
fn png_claiming(width: u32, height: u32) -> Vec<u8> {
    let mut bytes = Vec::new();
    image::GrayImage::new(4, 4).write_to(&mut std::io::Cursor::new(&mut bytes), image::ImageFormat::Png).unwrap();
    // Signature (8), length (4), "IHDR" (4), then width and height; the CRC covers "IHDR" + 13 bytes.
    bytes[16..20].copy_from_slice(&width.to_be_bytes());
    bytes[20..24].copy_from_slice(&height.to_be_bytes());
    let crc = crc32(&bytes[12..29]);
    bytes[29..33].copy_from_slice(&crc.to_be_bytes());
    bytes
}

fn crc32(data: &[u8]) -> u32 {
    let mut c = !0u32;
    for &b in data {
        c ^= u32::from(b);
        for _ in 0..8 {
            c = if c & 1 == 1 { 0xEDB8_8320 ^ (c >> 1) } else { c >> 1 };
        }
    }
    !c
}

#[test]
fn track_refuses_bad_frames_with_status_2_and_writes_nothing() {
    let dir = scratch("track-hostile");
    let out = dir.join("t.txt");
    let write_png = |name: &str, w: u32, h: u32| {
        let p = dir.join(name);
        image::GrayImage::from_fn(w, h, |x, y| image::Luma([((x * 7 + y * 13) % 256) as u8])).save(&p).unwrap();
        p
    };
    let empty = dir.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let notes = empty.join("notes.txt");
    std::fs::write(&notes, "not a frame").unwrap();
    let text_as_jpeg = dir.join("text.jpg");
    std::fs::write(&text_as_jpeg, "this is not a JPEG").unwrap();
    let (a, b) = (write_png("a.png", 32, 24), write_png("b.png", 24, 32));
    let huge = dir.join("huge.png");
    std::fs::write(&huge, png_claiming(100_000, 100_000)).unwrap();
    let zero = dir.join("zero.png");
    std::fs::write(&zero, png_claiming(0, 0)).unwrap();
    let camera = format!("{}/data/s3/camera.json", env!("CARGO_MANIFEST_DIR"));
    let missing = dir.join("no-such-folder");
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec![s(&missing)], "no-such-folder: cannot read"),
        (vec![s(&empty)], "no PNG or JPEG files"),
        (vec![s(&text_as_jpeg)], "text.jpg: cannot read as PNG or JPEG"),
        (vec![s(&notes)], "notes.txt: cannot read as PNG or JPEG"),
        (vec![s(&a), s(&b)], "b.png: a 24×32 image, but the first frame"),
        (vec![s(&a), s(&huge)], "huge.png: a 100000×100000 image: at most 8192 pixels wide and tall"),
        (vec![s(&zero)], "zero.png: cannot read as PNG or JPEG"),
        (vec![s(&a), s(&empty)], "a folder among files"),
        (vec![s(&a), "--config", &camera], "a 32×24 image, but the camera"),
    ];
    for (args, expected) in cases {
        let mut all = vec!["track"];
        all.extend(&args);
        all.extend(["--out", s(&out)]);
        let o = monoslam(&all);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(expected), "{args:?}: {}", stderr(&o));
        assert!(!out.exists(), "{args:?}: an output was written");
    }
    // Good small frames pass: the same size, any content.
    let c = write_png("c.png", 32, 24);
    let o = monoslam(&["track", s(&a), s(&c), "--out", s(&out)]);
    assert!(o.status.success(), "{}", stderr(&o));
}
