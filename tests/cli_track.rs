//! `byoc track` end to end: the JSON schema, the neutral modes, overlays.

mod common;

use std::process::Command;

fn track(args: &[&str]) -> Vec<serde_json::Value> {
    let out = Command::new(common::byoc_bin()).env("BYOC_HOME", common::home()).arg("track").args(args).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap().lines().map(|l| serde_json::from_str(l).unwrap()).collect()
}

fn mean_abs(v: &serde_json::Value) -> f64 {
    let a = v.as_array().unwrap();
    a.iter().map(|x| x.as_f64().unwrap().abs()).sum::<f64>() / a.len() as f64
}

#[test]
fn json_lines_have_the_documented_fields() {
    if !common::models() {
        return;
    }
    let p = common::photo("obama2.jpg");
    let lines = track(&["--still", "--neutral", "none", p.to_str().unwrap()]);
    assert_eq!(lines.len(), 1);
    let l = &lines[0];
    assert_eq!(l["frame"], 0);
    assert_eq!(l["time"], 0.0);
    let f = &l["face"];
    assert_eq!(f["landmarks"].as_array().unwrap().len(), 468);
    assert_eq!(f["landmarks"][0].as_array().unwrap().len(), 3);
    assert_eq!(f["features"].as_array().unwrap().len(), byoc_core::face::features::FEATURE_LEN);
    assert_eq!(f["box"].as_array().unwrap().len(), 4);
    let q: Vec<f64> = f["pose"]["quaternion"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    assert!((q.iter().map(|v| v * v).sum::<f64>() - 1.0).abs() < 1e-4, "unit quaternion");
    for k in ["yaw", "pitch", "roll", "scale"] {
        assert!(f["pose"][k].is_number(), "{k}");
    }
    assert_eq!(f["pose"]["translation"].as_array().unwrap().len(), 3);
    for k in ["detect", "landmarks", "total"] {
        assert!(l["ms"][k].as_f64().unwrap() >= 0.0);
    }
}

/// The sequence is one still face under a moving camera: with the clip's own neutral the
/// expression features stay near zero however the head turns in the picture, and well
/// below the generic neutral's (which is somebody else's face).
#[test]
fn auto_neutral_cancels_identity_and_pose() {
    if !common::models() {
        return;
    }
    let seq = common::sequence_dir();
    let frames: Vec<String> = (0..60).step_by(3).map(|i| seq.join(format!("frame_{i:04}.jpg")).to_string_lossy().into_owned()).collect();
    let args = |n: &'static str| -> Vec<String> { ["--neutral", n].iter().map(|s| s.to_string()).chain(frames.iter().cloned()).collect() };
    let run = |n: &'static str| track(&args(n).iter().map(|s| s.as_str()).collect::<Vec<_>>());
    let auto = run("auto");
    let generic = run("none");
    let calibrated = run("0");
    assert_eq!(auto.len(), 20);
    let worst_auto = auto.iter().map(|l| mean_abs(&l["face"]["features"])).fold(0.0, f64::max);
    let best_generic = generic.iter().map(|l| mean_abs(&l["face"]["features"])).fold(f64::MAX, f64::min);
    assert!(worst_auto < 0.008, "auto-neutral features {worst_auto}");
    assert!(worst_auto * 1.5 < best_generic, "auto {worst_auto} vs generic {best_generic}");
    // calibrating on frame 0 makes frame 0 exactly neutral
    assert!(mean_abs(&calibrated[0]["face"]["features"]) < 1e-6);
}

/// The same sequence (a face at rest, the head turning in the picture): frames 0-9 given as
/// head turns take what the turn shows out of frames 10-19, which they were not fitted
/// on; spans that do not exist or hold too few faces are refused with what is needed.
#[test]
fn head_turns_take_the_turn_out_of_the_other_frames() {
    if !common::models() {
        return;
    }
    let seq = common::sequence_dir();
    let frames: Vec<String> = (0..60).step_by(3).map(|i| seq.join(format!("frame_{i:04}.jpg")).to_string_lossy().into_owned()).collect();
    let run = |extra: &[&str]| -> Vec<serde_json::Value> {
        let args: Vec<&str> = ["--neutral", "0"].iter().copied().chain(extra.iter().copied()).chain(frames.iter().map(|s| s.as_str())).collect();
        track(&args)
    };
    let shape_part = |l: &serde_json::Value| serde_json::Value::Array(l["face"]["features"].as_array().unwrap()[..byoc_core::face::features::SHAPE_LEN].to_vec());
    let later = |lines: &[serde_json::Value]| lines[10..].iter().map(|l| mean_abs(&shape_part(l))).sum::<f64>() / 10.0;
    let plain = later(&run(&[]));
    let turned = later(&run(&["--head-turns", "0-9"]));
    eprintln!("frames 10-19: mean |landmark offset| {plain:.5} with frame 0 alone, {turned:.5} with frames 0-9 as head turns");
    // measured 0.0052 and 0.0042 (a photo moved under the camera turns less than a head)
    assert!(turned < 0.9 * plain, "{turned} against {plain}");
    for (span, says) in [("5-2", "the first comes after the last"), ("15-40", "the input has frames 0-19"), ("0-3", "8 are needed"), ("x", "FIRST-LAST")] {
        let out = Command::new(common::byoc_bin()).env("BYOC_HOME", common::home()).args(["track", "--head-turns", span]).args(&frames).output().unwrap();
        assert!(!out.status.success(), "--head-turns {span} was accepted");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(says), "--head-turns {span}: {err}");
    }
}

#[test]
fn neutral_frame_without_a_face_is_an_error_and_overlays_are_written_only_on_success() {
    if !common::models() {
        return;
    }
    let coffee = common::photo("coffee.png");
    let failed = common::tmp_dir("overlay-failed");
    let refused = failed.join("overlay");
    let out = Command::new(common::byoc_bin()).env("BYOC_HOME", common::home()).args(["track", "--neutral", "0", "--overlay"]).arg(&refused).arg(&coffee).output().unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--neutral 0"));
    // the overlays of a failed run are not left behind, nor is their staging folder
    assert_eq!(std::fs::read_dir(&failed).unwrap().count(), 0, "a failed run left files beside its overlay folder");

    let dir = common::tmp_dir("overlay");
    let face = common::photo("astronaut.png");
    track(&["--still", "--overlay", dir.to_str().unwrap(), face.to_str().unwrap(), coffee.to_str().unwrap()]);
    for i in 0..2 {
        let png = byoc_core::face::frame::RgbImage::load(&dir.join(format!("frame_{i:05}.png"))).unwrap();
        assert!(png.width > 0);
    }
    // the overlay differs from the photo where the face is, not elsewhere
    let src = byoc_core::face::frame::RgbImage::load(&face).unwrap();
    let drawn = byoc_core::face::frame::RgbImage::load(&dir.join("frame_00000.png")).unwrap();
    let changed = src.data.iter().zip(&drawn.data).filter(|(a, b)| a != b).count();
    assert!(changed > 1000, "nothing drawn");
    let corner = (0..50 * 3).all(|i| src.data[i] == drawn.data[i]);
    assert!(corner, "drawing outside the face");
}
