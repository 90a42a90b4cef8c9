//! Bad input gets a clear error and changes nothing: files, frames, model folders.

mod common;

use std::process::Command;

use byoc_core::face::frame::{Frame, PixelFormat, RgbImage};
use byoc_core::face::tracker::{FaceTracker, TrackerOptions};

fn byoc_cli() -> Command {
    let mut c = Command::new(common::byoc_bin());
    c.env("BYOC_HOME", common::home());
    c
}

#[test]
fn empty_truncated_and_non_image_files_are_errors() {
    if !common::models() {
        return;
    }
    let dir = common::tmp_dir("badfiles");
    let good = std::fs::read(common::photo("astronaut.png")).unwrap();
    let cases = [("empty.png", Vec::new()), ("truncated.png", good[..good.len() / 3].to_vec()), ("text.jpg", b"not a picture".to_vec())];
    for (name, bytes) in cases {
        let p = dir.join(name);
        std::fs::write(&p, bytes).unwrap();
        let e = RgbImage::load(&p).unwrap_err().to_string();
        assert!(e.contains(name), "error should name the file: {e}");
        let out = byoc_cli().args(["track", "--still"]).arg(&p).output().unwrap();
        assert!(!out.status.success(), "{name}: CLI succeeded");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("error") && err.contains(name), "{name}: unclear message: {err}");
    }
    let out = byoc_cli().args(["track", "/no/such/file.png"]).output().unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("/no/such/file.png"));
}

#[test]
fn unusable_frames_are_rejected_before_any_model_runs() {
    if !common::models() {
        return;
    }
    let buf = vec![0u8; 64];
    assert!(Frame::new(&buf, 0, 4, 12, PixelFormat::Rgb8, false).is_err());
    assert!(Frame::new(&buf, 4, 0, 12, PixelFormat::Rgb8, false).is_err());
    assert!(Frame::new(&buf, 100_000, 1, 300_000, PixelFormat::Rgb8, false).is_err());
    let e = Frame::new(&buf, 4, 4, 8, PixelFormat::Rgba8, false).unwrap_err().to_string();
    assert!(e.contains("stride"), "{e}");
    let e = Frame::new(&buf[..63], 4, 4, 16, PixelFormat::Rgba8, false).unwrap_err().to_string();
    assert!(e.contains("needs"), "{e}");
}

#[test]
fn a_photo_without_a_face_yields_null_not_an_error() {
    if !common::models() {
        return;
    }
    let out = byoc_cli().args(["track", "--still", "--neutral", "none"]).arg(common::photo("coffee.png")).arg(common::photo("chelsea.png")).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let lines: Vec<serde_json::Value> = String::from_utf8(out.stdout).unwrap().lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(lines.len(), 2);
    for l in &lines {
        assert!(l["face"].is_null(), "{l}");
        assert!(l["ms"]["total"].as_f64().unwrap() >= 0.0);
    }
}

fn home_copy(tag: &str) -> std::path::PathBuf {
    let src = common::home();
    let dst = common::tmp_dir(tag);
    std::fs::copy(src.join("manifest.json"), dst.join("manifest.json")).unwrap();
    common::copy_dir(&src.join("models"), &dst.join("models"));
    dst
}

#[test]
fn missing_corrupt_and_wrong_models_are_clear_errors() {
    if !common::models() {
        return;
    }
    // the copies hold models only; ONNX Runtime comes from the real folder
    let lib = common::home().join("lib/libonnxruntime.so");
    let opts = || TrackerOptions { ort_library: Some(lib.clone()), ..Default::default() };
    let h = home_copy("nomodel");
    std::fs::remove_file(h.join("models/face_landmarks_v2.onnx")).unwrap();
    let e = FaceTracker::open(Some(&h), opts()).err().expect("missing model accepted").to_string();
    assert!(e.contains("face_landmarks_v2.onnx") && e.contains("not found"), "{e}");

    let h = home_copy("corrupt");
    let bytes = std::fs::read(h.join("models/face_landmarks_v2.onnx")).unwrap();
    std::fs::write(h.join("models/face_landmarks_v2.onnx"), &bytes[..bytes.len() / 2]).unwrap();
    let e = FaceTracker::open(Some(&h), opts()).err().expect("truncated model accepted").to_string();
    assert!(e.contains("face_landmarks_v2.onnx") && e.contains("cannot load"), "{e}");

    let h = home_copy("wrongshape");
    std::fs::copy(h.join("models/face_detector.onnx"), h.join("models/face_landmarks_v2.onnx")).unwrap();
    let e = FaceTracker::open(Some(&h), opts()).err().expect("wrong model accepted").to_string();
    assert!(e.contains("wrong input tensors") && e.contains("256"), "{e}");

    let e = FaceTracker::open(Some(std::path::Path::new("/no/such/home")), opts()).err().unwrap().to_string();
    assert!(e.contains("make models") && e.contains("/no/such/home"), "{e}");

    let e = FaceTracker::open(None, TrackerOptions { max_faces: 0, ..opts() }).err().unwrap().to_string();
    assert!(e.contains("max_faces"), "{e}");
}

/// A sweep of prior weights needs a prior mixed in when predicting: adapters trained through
/// the prior learnt one weight, so the two together are refused before anything is rendered.
#[test]
fn a_prior_sweep_of_adapters_trained_through_the_prior_is_refused() {
    let work = common::tmp_dir("prior-sweep").join("work");
    let out = byoc_cli()
        .args(["transfer", "a.glb", "b.glb", "--faces", "faces", "--priors", "0,0.75", "--prior-in-loss", "--work"])
        .arg(&work)
        .output()
        .unwrap();
    assert!(!out.status.success(), "the sweep ran");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--priors") && err.contains("--prior-in-loss"), "unclear message: {err}");
    assert!(!work.exists(), "nothing is written");
}
