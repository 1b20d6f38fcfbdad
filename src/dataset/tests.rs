use super::calibration::{CalibrationLayout, LensDistortion, parse_calibration};
use super::*;

#[test]
fn tum_image_lists_parse_and_refuse_what_is_wrong() {
    let text = "# color images\n# timestamp filename\n1305031102.175304 rgb/1305031102.175304.png\n\n1305031102.211214 rgb/1305031102.211214.png\n";
    let images = parse_tum_image_list(text).unwrap();
    assert_eq!(images.len(), 2);
    assert_eq!(images[1], TimedImage { timestamp: 1305031102.211214, file: "rgb/1305031102.211214.png".into() });
    let e = parse_tum_image_list("1 a.png\n1 b.png\n").unwrap_err();
    assert_eq!(e.line, 2);
    assert!(e.message.contains("does not come after the previous line's 1"), "{e}");
    let e = parse_tum_image_list("1 a.png extra\n").unwrap_err();
    assert_eq!(e.to_string(), "line 1: expected 2 fields (timestamp filename), found 3");
    let e = parse_tum_image_list("x a.png\n").unwrap_err();
    assert_eq!(e.to_string(), "line 1: timestamp: expected a number, found `x`");
}

#[test]
fn euroc_image_lists_are_in_nanoseconds() {
    let text = "#timestamp [ns],filename\n1403636579763555584,1403636579763555584.png\n1403636579813555456,1403636579813555456.png\n";
    let images = parse_euroc_image_list(text).unwrap();
    assert_eq!(images[0].file, "1403636579763555584.png");
    assert!((images[1].timestamp - images[0].timestamp - 0.049999872).abs() < 1e-6);
    let e = parse_euroc_image_list("#h\n12.5,a.png\n").unwrap_err();
    assert_eq!((e.line, e.message.as_str()), (2, "timestamp: expected whole nanoseconds, found `12.5`"));
    let e = parse_euroc_image_list("2,a.png\n1,b.png\n").unwrap_err();
    assert_eq!(e.line, 2);
    assert!(parse_euroc_image_list("1,\n").unwrap_err().message.contains("empty"));
}

#[test]
fn euroc_groundtruth_takes_position_and_quaternion_w_first() {
    let text = "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], q_RS_z [], v_RS_R_x [m s^-1]\n\
                1403636580838555648,4.688319,-1.786938,0.783338,0.534108,-0.153029,-0.827383,-0.082152,-0.027876\n";
    let poses = parse_euroc_groundtruth(text).unwrap();
    let p = &poses[0];
    assert_eq!(p.pose.position, Vector3::new(4.688319, -1.786938, 0.783338));
    assert!(
        (p.pose.world_from_camera.w - 0.534108 / Quat::new(0.534108, -0.153029, -0.827383, -0.082152).norm()).abs()
            < 1e-12
    );
    let e = parse_euroc_groundtruth("1,0,0,0,2,0,0,0\n").unwrap_err();
    assert!(e.message.contains("norm 2"), "{e}");
    let e = parse_euroc_groundtruth("1,0,0,0\n").unwrap_err();
    assert!(e.message.contains("at least 8 fields"), "{e}");
}

#[test]
fn frames_are_numbered_by_time_and_a_dropped_image_leaves_a_gap() {
    let t: Vec<f64> = [0.0, 1.0, 2.0, 4.0, 5.0].iter().map(|k| 100.0 + k / 30.0 + 0.001).collect();
    let clock = FrameClock::new(&t).unwrap();
    assert!((clock.fps - 30.0).abs() < 1e-6, "{}", clock.fps);
    assert_eq!(clock.frames, [0, 1, 2, 4, 5]);
    assert_eq!(clock.timestamp_of(4), t[3]);
    assert!((clock.timestamp_of(3) - (t[0] + 3.0 / clock.fps)).abs() < 1e-12);
    // Jitter under half a frame keeps consecutive ids.
    let jittered = [0.0, 0.045, 0.1, 0.155, 0.2];
    assert_eq!(FrameClock::new(&jittered).unwrap().frames, [0, 1, 2, 3, 4]);
    let e = FrameClock::new(&[0.0, 0.05, 0.1, 0.11, 0.15]).unwrap_err();
    assert!(matches!(e, ClockError::SameFrame { first: 3, second: 4, .. }), "{e}");
    assert_eq!(FrameClock::new(&[1.0]).unwrap_err(), ClockError::TooFew(1));
    assert!(matches!(FrameClock::new(&[0.0, 1e-9, 2e-9, 1e3]).unwrap_err(), ClockError::TooLong(_)));
}

fn stamped(t: f64, x: f64, angle_z: f64) -> StampedPose {
    StampedPose {
        timestamp: t,
        pose: Pose::new(Vector3::new(x, 0.0, 0.0), Quat::from_rotation_vector(&Vector3::new(0.0, 0.0, angle_z))),
    }
}

#[test]
fn association_interpolates_between_near_poses_and_takes_the_nearest_at_the_ends() {
    let truth = [stamped(1.0, 0.0, 0.0), stamped(1.01, 1.0, 0.2), stamped(1.1, 2.0, 0.4)];
    let got = associate(&[0.99, 1.0, 1.004, 1.05, 1.115, 1.2], &truth, MAX_TRUTH_OFFSET_S);
    // Before the first pose, within 20 ms: the first pose.
    assert_eq!(got[0], Some(truth[0].pose));
    assert_eq!(got[1], Some(truth[0].pose));
    // Between two poses within 20 ms: interpolated, position and rotation angle alike.
    let p = got[2].unwrap();
    assert!((p.position.x - 0.4).abs() < 1e-9, "{}", p.position.x);
    assert!((p.world_from_camera.angle_to(Quat::IDENTITY) - 0.08).abs() < 1e-9);
    // 40 ms from one and 50 ms from the other: no truth.
    assert_eq!(got[3], None);
    // 15 ms after the last pose: the last pose; 100 ms after: none.
    assert_eq!(got[4], Some(truth[2].pose));
    assert_eq!(got[5], None);
}

#[test]
fn a_camera_pose_goes_through_the_sensor_extrinsics() {
    let world_from_body =
        Pose::new(Vector3::new(1.0, 2.0, 3.0), Quat::from_rotation_vector(&Vector3::new(0.0, 0.0, 0.5)));
    let body_from_camera =
        Pose::new(Vector3::new(0.1, 0.0, 0.0), Quat::from_rotation_vector(&Vector3::new(0.3, 0.0, 0.0)));
    let identity = Pose::new(Vector3::zeros(), Quat::IDENTITY);
    let c = camera_pose(&world_from_body, &identity, &body_from_camera);
    // A point on the camera's axis maps through both transforms.
    let p_camera = Vector3::new(0.0, 0.0, 2.0);
    let expected = world_from_body.world_from_camera_point(&body_from_camera.world_from_camera_point(&p_camera));
    assert!((c.world_from_camera_point(&p_camera) - expected).norm() < 1e-12);
    // The sensor's own extrinsics cancel when the sensor is the camera.
    let same = camera_pose(&world_from_body, &body_from_camera, &body_from_camera);
    assert!((same.position - world_from_body.position).norm() < 1e-12);
    assert!(same.world_from_camera.angle_to(world_from_body.world_from_camera) < 1e-12);
    assert!(check_time_order(&[stamped(1.0, 0.0, 0.0), stamped(1.0, 1.0, 0.0)]).unwrap_err().contains("pose 2"));
}

const EUROC: &str = "# General sensor definitions.
sensor_type: camera
comment: VI-Sensor cam0 (MT9M034)

# Sensor extrinsics wrt. the body-frame.
T_BS:
  cols: 4
  rows: 4
  data: [0.0148655429818, -0.999880929698, 0.00414029679422, -0.0216401454975,
         0.999557249008, 0.0149672133247, 0.025715529948, -0.064676986768,
        -0.0257744366974, 0.00375618835797, 0.999660727178, 0.00981073058949,
         0.0, 0.0, 0.0, 1.0]

# Camera specific definitions.
rate_hz: 20
resolution: [752, 480]
camera_model: pinhole
intrinsics: [458.654, 457.296, 367.215, 248.375] #fu, fv, cu, cv
distortion_model: radial-tangential
distortion_coefficients: [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]
";

const EUROC_RADTAN: LensDistortion =
    LensDistortion::RadialTangential { k1: -0.28340811, k2: 0.07395907, p1: 0.00019359, p2: 1.76187114e-05, k3: 0.0 };

#[test]
fn euroc_sensor_yaml_gives_intrinsics_distortion_and_extrinsics() {
    let c = parse_calibration(EUROC).unwrap();
    assert_eq!(c.layout, CalibrationLayout::Euroc);
    assert_eq!((c.width, c.height, c.fx, c.fy, c.cx, c.cy), (752, 480, 458.654, 457.296, 367.215, 248.375));
    assert_eq!(c.distortion, EUROC_RADTAN);
    assert_eq!(c.rate_hz, Some(20.0));
    let t = c.body_from_camera.unwrap();
    assert_eq!(t.position, Vector3::new(-0.0216401454975, -0.064676986768, 0.00981073058949));
    // The camera's z axis (forward) is the body's third column of R: (0.0041, 0.0257, 0.9997).
    let z = t.world_from_camera.rotate(&Vector3::z());
    assert!((z - Vector3::new(0.00414029679422, 0.025715529948, 0.999660727178)).norm() < 1e-6, "{z}");
}

#[test]
fn kalibr_and_opencv_calibrations_give_the_same_camera() {
    let kalibr = "cam0:
  T_cam_imu:
  - [0.0148655429818, 0.999557249008, -0.0257744366974, 0.0652229095355]
  - [-0.999880929698, 0.0149672133247, 0.00375618835797, -0.0207235231429]
  - [0.00414029679422, 0.025715529948, 0.999660727178, -0.00805460264521]
  - [0.0, 0.0, 0.0, 1.0]
  camera_model: pinhole
  distortion_coeffs: [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]
  distortion_model: radtan
  intrinsics: [458.654, 457.296, 367.215, 248.375]
  resolution: [752, 480]
  rostopic: /cam0/image_raw
";
    let opencv = "%YAML:1.0
---
image_width: 752
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 458.654, 0., 367.215, 0., 457.296, 248.375, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -0.28340811, 0.07395907, 0.00019359, 1.76187114e-05, 0. ]
";
    let euroc = parse_calibration(EUROC).unwrap();
    let k = parse_calibration(kalibr).unwrap();
    let o = parse_calibration(opencv).unwrap();
    assert_eq!((k.layout, o.layout), (CalibrationLayout::Kalibr, CalibrationLayout::OpenCv));
    for c in [&k, &o] {
        assert_eq!((c.width, c.height, c.fx, c.fy, c.cx, c.cy), (752, 480, 458.654, 457.296, 367.215, 248.375));
        assert_eq!(c.distortion, EUROC_RADTAN);
    }
    // Kalibr's T_cam_imu is the inverse of EuRoC's T_BS (the two files agree to 0.02 mm).
    let (a, b) = (k.body_from_camera.unwrap(), euroc.body_from_camera.unwrap());
    assert!((a.position - b.position).norm() < 3e-5, "{} {}", a.position, b.position);
    assert!(a.world_from_camera.angle_to(b.world_from_camera) < 1e-6);
    assert_eq!(o.body_from_camera, None);
}

#[test]
fn calibration_errors_name_the_line_and_the_key() {
    let not_yaml = parse_calibration("intrinsics: [1, 2\nresolution: 3\n").unwrap_err();
    assert_eq!(not_yaml.line, Some(2), "{not_yaml}");
    assert!(not_yaml.message.starts_with("not YAML"), "{not_yaml}");
    let other = parse_calibration("name: a recipe\nsteps: [mix, bake]\n").unwrap_err();
    assert!(other.message.starts_with("not a camera calibration"), "{other}");
    assert!(parse_calibration("just text").unwrap_err().message.starts_with("not a camera calibration"));
    let short = EUROC.replace("[458.654, 457.296, 367.215, 248.375]", "[458.654, 457.296]");
    let e = parse_calibration(&short).unwrap_err();
    assert_eq!(e.to_string(), "line 18: intrinsics: expected 4 numbers, found 2");
    assert_eq!(e.located("sensor.yaml"), "sensor.yaml:18: intrinsics: expected 4 numbers, found 2");
    let fisheye = EUROC.replace("radial-tangential", "equidistant");
    assert!(parse_calibration(&fisheye).unwrap_err().message.contains("fisheye (equidistant) model is not supported"));
    let sheared = EUROC.replace("0.999557249008, 0.0149672133247", "0.5, 0.0149672133247");
    assert!(parse_calibration(&sheared).unwrap_err().message.starts_with("T_BS: the upper-left 3×3 is not a rotation"));
    let huge = EUROC.replace("[752, 480]", "[752, 1e9]");
    assert!(parse_calibration(&huge).unwrap_err().message.contains("is not an image side"));
    let word = EUROC.replace("458.654,", "fast,");
    assert_eq!(parse_calibration(&word).unwrap_err().message, "intrinsics[0]: expected a number, found `fast`");
    let skewed = "image_width: 10\nimage_height: 10\ncamera_matrix:\n  data: [1, 0.5, 5, 0, 1, 5, 0, 0, 1]\n";
    assert!(parse_calibration(skewed).unwrap_err().message.contains("no skew"));
}
