//! Videos are decoded by ffmpeg frame by frame; without ffmpeg the message says so.

mod common;

use std::process::Command;

fn byoc_cli() -> Command {
    let mut c = Command::new(common::byoc_bin());
    c.env("BYOC_HOME", common::home());
    c
}

fn ffmpeg_available() -> bool {
    Command::new("ffmpeg").arg("-version").output().map(|o| o.status.success()).unwrap_or(false)
}

#[test]
fn without_ffmpeg_a_video_is_a_clear_error() {
    if !common::models() {
        return;
    }
    let dir = common::tmp_dir("noffmpeg");
    let clip = dir.join("clip.mp4");
    std::fs::write(&clip, b"\x00\x00\x00\x18ftypmp42").unwrap();
    let out = byoc_cli().env("PATH", "").arg("track").arg(&clip).output().unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("ffprobe") && err.contains("not found on PATH"), "{err}");
}

/// Runs where ffmpeg is installed (Debian: apt-get install ffmpeg); elsewhere the
/// error above is what a user gets, and this test says it did not run.
#[test]
fn a_video_is_tracked_frame_by_frame_with_its_timestamps() {
    if !common::models() {
        return;
    }
    if !ffmpeg_available() {
        eprintln!("ffmpeg not installed: video decoding not exercised here");
        return;
    }
    let dir = common::tmp_dir("video");
    let clip = dir.join("clip.mp4");
    let st = Command::new("ffmpeg")
        .args(["-v", "error", "-y", "-framerate", "25", "-i"])
        .arg(common::sequence_dir().join("frame_%04d.jpg"))
        .args(["-frames:v", "40", "-c:v", "libx264", "-pix_fmt", "yuv420p"])
        .arg(&clip)
        .status()
        .unwrap();
    assert!(st.success());
    let out = byoc_cli().args(["track", "--neutral", "none"]).arg(&clip).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let lines: Vec<serde_json::Value> = String::from_utf8(out.stdout).unwrap().lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(lines.len(), 40);
    for (i, l) in lines.iter().enumerate() {
        assert!(!l["face"].is_null(), "frame {i} lost the face");
        assert!((l["time"].as_f64().unwrap() - i as f64 / 25.0).abs() < 1e-6);
        assert_eq!(l["source"], format!("clip.mp4#{i}"));
    }
}
