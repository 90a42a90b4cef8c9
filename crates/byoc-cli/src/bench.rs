//! `byoc bench`: our tracker against MediaPipe's own face mesh, in the same run on the
//! same frames: per-stage latency, landmark parity on stills, and the peak memory of
//! `byoc track` over a 1080p clip. Figures are printed, never asserted.

use std::path::{Path, PathBuf};
use std::process::Command;

use byoc_core::face::frame::RgbImage;
use byoc_core::util::stats::{mean, median, quantile};
use byoc_core::face::tracker::{FaceTracker, Mode};
use serde_json::json;

#[derive(clap::Args)]
pub struct Args {
    /// Python of the provisioned venv (with mediapipe 0.10.14)
    #[arg(long, default_value = ".cache/venv/bin/python")]
    python: PathBuf,
    /// The MediaPipe side of the benchmark
    #[arg(long, default_value = "tools/bench_mediapipe.py")]
    mediapipe_script: PathBuf,
    /// Frames to time (default: the sample sequence, 300 frames)
    #[arg(long)]
    frames: Option<PathBuf>,
    /// Clip for the peak-memory run (default: the 1080p sample sequence)
    #[arg(long)]
    clip_1080p: Option<PathBuf>,
    /// Print one JSON object with the figures as the last line
    #[arg(long)]
    json: bool,
}

fn list_frames(dir: &Path) -> crate::Result<Vec<PathBuf>> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| crate::Error::io(dir, e))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| matches!(p.extension().and_then(|e| e.to_str()), Some("jpg" | "png")))
        .collect();
    v.sort_by_cached_key(|p| crate::input::natural_key(&p.to_string_lossy()));
    Ok(v)
}

/// Peak resident memory of a child process, from wait4's rusage (Linux reports KiB).
fn run_peak_rss_mb(cmd: &mut Command) -> crate::Result<(f64, bool)> {
    let child = cmd.spawn().map_err(|e| crate::Error::io("byoc track", e))?;
    let pid = child.id() as libc::pid_t;
    let mut status = 0;
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    let r = unsafe { libc::wait4(pid, &mut status, 0, &mut usage) };
    if r != pid {
        return Err(crate::Error::io("wait4", std::io::Error::last_os_error()));
    }
    let ok = libc::WIFEXITED(status) && libc::WEXITSTATUS(status) == 0;
    Ok((usage.ru_maxrss as f64 / 1024.0, ok))
}

struct Row {
    stage: &'static str,
    ms: Vec<f64>,
}

pub fn run(common: &crate::Common, a: Args) -> crate::Result<()> {
    let home = byoc_core::onnx::runtime::find_home(common.home.as_deref())?;
    let samples = home.join("samples");
    let frames = list_frames(&a.frames.clone().unwrap_or_else(|| samples.join("sequence")))?;
    if frames.len() < 2 {
        return Err(crate::Error::invalid("benchmark needs at least 2 frames"));
    }
    let manifest: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(samples.join("manifest.json")).map_err(|e| crate::Error::io(samples.join("manifest.json"), e))?,
    )
    .map_err(|e| crate::Error::format("samples manifest", e.to_string()))?;
    let stills: Vec<PathBuf> = manifest["photos"]
        .as_array()
        .into_iter()
        .flatten()
        .filter(|p| p["faces"].as_u64() == Some(1))
        .filter_map(|p| p["file"].as_str().map(|f| samples.join(f)))
        .collect();

    // 1. ours, video mode, over the sequence (decoding is outside the clock)
    eprintln!("bench: our tracker on {} frames ...", frames.len());
    let mut tracker = FaceTracker::open(Some(&home), common.tracker_options(Mode::Video, 1))?;
    let (mut det, mut lm, mut bs, mut total) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut found = 0;
    for f in &frames {
        let img = RgbImage::load(f)?;
        let faces = tracker.process(&img.frame())?;
        found += !faces.is_empty() as usize;
        let t = tracker.last_timings();
        det.push(t.detect_ms);
        lm.push(t.landmarks_ms);
        bs.push(t.blendshapes_ms);
        total.push(t.total_ms);
    }
    let detector_runs = det.iter().filter(|v| **v > 0.0).count();

    // 2. MediaPipe on the same frames, and both on the stills
    eprintln!("bench: MediaPipe face_mesh and FaceLandmarker (blendshapes on) on the same frames ...");
    let task = home.join("src").join("face_landmarker.task");
    let out = Command::new(&a.python)
        .arg(&a.mediapipe_script)
        .arg("--task")
        .arg(&task)
        .arg("--frames")
        .args(&frames)
        .arg("--stills")
        .args(&stills)
        .env("TF_CPP_MIN_LOG_LEVEL", "3")
        .output()
        .map_err(|e| crate::Error::Tool { tool: a.python.display().to_string(), message: format!("{e} (run `make models`)") })?;
    if !out.status.success() {
        return Err(crate::Error::Tool {
            tool: "bench_mediapipe.py".into(),
            message: String::from_utf8_lossy(&out.stderr).lines().rev().take(6).collect::<Vec<_>>().join(" | "),
        });
    }
    let mp: serde_json::Value = serde_json::from_slice(&out.stdout).map_err(|e| crate::Error::format("MediaPipe output", e.to_string()))?;
    let mp_ms: Vec<f64> = mp["frames_ms"].as_array().into_iter().flatten().filter_map(|v| v.as_f64()).collect();
    let mpl_ms: Vec<f64> = mp["landmarker_ms"].as_array().into_iter().flatten().filter_map(|v| v.as_f64()).collect();
    let mut score_gaps = Vec::new();

    let mut still_tracker = FaceTracker::open(Some(&home), common.tracker_options(Mode::Still, 1))?;
    let mut parity = Vec::new();
    let mut parity_rows = Vec::new();
    for s in mp["stills"].as_array().into_iter().flatten() {
        let file = PathBuf::from(s["file"].as_str().unwrap_or_default());
        let name = file.file_name().unwrap_or_default().to_string_lossy().into_owned();
        // FaceLandmarker's landmarks (the model we run), else face_mesh's (the legacy one)
        let Some(theirs) = s["landmarker_landmarks"].as_array().or(s["landmarks"].as_array()) else {
            parity_rows.push(json!({"file": name, "error": "MediaPipe found no face"}));
            continue;
        };
        let img = RgbImage::load(&file)?;
        let Some(ours) = still_tracker.process(&img.frame())?.into_iter().next() else {
            parity_rows.push(json!({"file": name, "error": "we found no face"}));
            continue;
        };
        let pt = |i: usize| glam::Vec2::new(theirs[i][0].as_f64().unwrap_or(f64::NAN) as f32, theirs[i][1].as_f64().unwrap_or(f64::NAN) as f32);
        let iod = pt(33).distance(pt(263)) as f64;
        let d: Vec<f64> = (0..468).map(|i| ours.landmarks.points[i].truncate().distance(pt(i)) as f64 / iod).collect();
        let m = mean(&d);
        parity.push(m);
        // our blendshape scores against FaceLandmarker's own
        let scores_mae = s["blendshapes"].as_array().map(|theirs| {
            let gap: Vec<f64> = ours.scores.iter().zip(theirs).skip(1).map(|(o, t)| (*o as f64 - t.as_f64().unwrap_or(f64::NAN)).abs()).collect();
            mean(&gap)
        });
        if let Some(g) = scores_mae {
            score_gaps.push(g);
        }
        parity_rows.push(json!({"file": name, "mean_over_iod": m, "max_over_iod": d.iter().cloned().fold(0.0, f64::max), "scores_mae": scores_mae}));
    }

    // 3. peak memory of `byoc track` over the 1080p clip: as a video when ffmpeg can
    // make one from the 1080p frames, else the folder of frames itself
    let frames_1080p = samples.join("sequence_1080p");
    let video = std::env::temp_dir().join(format!("byoc-bench-{}.mp4", std::process::id()));
    let clip = match &a.clip_1080p {
        Some(c) => c.clone(),
        None => {
            let made = Command::new("ffmpeg")
                .args(["-v", "error", "-y", "-framerate", "30", "-i"])
                .arg(frames_1080p.join("frame_%04d.jpg"))
                .args(["-c:v", "libx264", "-pix_fmt", "yuv420p"])
                .arg(&video)
                .status()
                .map(|s| s.success())
                .unwrap_or(false);
            if made { video.clone() } else { frames_1080p }
        }
    };
    eprintln!("bench: peak memory of `byoc track` on {} ...", clip.display());
    let exe = std::env::current_exe().map_err(|e| crate::Error::io("current_exe", e))?;
    let json_out = std::env::temp_dir().join(format!("byoc-bench-{}.jsonl", std::process::id()));
    let (peak_mb, ok) = run_peak_rss_mb(
        Command::new(exe).arg("--home").arg(&home).arg("track").arg(&clip).arg("--out").arg(&json_out).stderr(std::process::Stdio::null()),
    )?;
    let _ = std::fs::remove_file(&json_out);
    let _ = std::fs::remove_file(&video);
    if !ok {
        return Err(crate::Error::invalid(format!("`byoc track {}` failed", clip.display())));
    }

    // report
    let rows = [
        Row { stage: "ours: detect", ms: det.clone() },
        Row { stage: "ours: landmarks", ms: lm.clone() },
        Row { stage: "ours: blendshapes+pose", ms: bs.clone() },
        Row { stage: "ours: total", ms: total.clone() },
        Row { stage: "MediaPipe face_mesh", ms: mp_ms.clone() },
        Row { stage: "MediaPipe FaceLandmarker+blendshapes", ms: mpl_ms.clone() },
    ];
    println!("per-frame latency over {} frames (ms; our detector ran on {} of them, {} threads/model)", frames.len(), detector_runs, common.threads);
    println!("  {:<38} {:>8} {:>8} {:>8}", "stage", "p50", "p95", "mean");
    for r in &rows {
        println!("  {:<38} {:>8.3} {:>8.3} {:>8.3}", r.stage, median(&r.ms), quantile(&r.ms, 0.95), mean(&r.ms));
    }
    let ratio_p50 = median(&total) / median(&mp_ms);
    let ratio_mean = mean(&total) / mean(&mp_ms);
    let ratio_landmarker = median(&total) / median(&mpl_ms);
    println!("  ratio ours/face_mesh per frame: p50 {:.3}, mean {:.3}", ratio_p50, ratio_mean);
    println!("  ratio ours/FaceLandmarker+blendshapes per frame (the peer with scores): p50 {:.3}, mean {:.3}", ratio_landmarker, mean(&total) / mean(&mpl_ms));
    println!("  faces found: ours {}/{}, face_mesh {}/{}, FaceLandmarker {}/{}", found, frames.len(), mp["frames_found"], mp_ms.len(), mp["landmarker_found"], mpl_ms.len());
    println!("landmark parity on {} stills (mean |ours - FaceLandmarker| / inter-ocular distance, first 468 points):", parity_rows.len());
    for r in &parity_rows {
        match r["mean_over_iod"].as_f64() {
            Some(m) => println!("  {:<20} mean {:.4}  max {:.4}", r["file"].as_str().unwrap_or(""), m, r["max_over_iod"].as_f64().unwrap_or(0.0)),
            None => println!("  {:<20} {}", r["file"].as_str().unwrap_or(""), r["error"].as_str().unwrap_or("")),
        }
    }
    println!("  median {:.4}", median(&parity));
    println!("blendshape scores on the stills, ours vs FaceLandmarker's (mean |difference| over 51 channels): median {:.4}", median(&score_gaps));
    println!("peak memory of `byoc track` over a 1080p clip ({}): {:.1} MB", clip.display(), peak_mb);
    if a.json {
        let stage = |v: &[f64]| json!({"p50": median(v), "p95": quantile(v, 0.95), "mean": mean(v)});
        println!(
            "{}",
            json!({
                "frames": frames.len(),
                "detector_runs": detector_runs,
                "ours_ms": {"detect": stage(&det), "landmarks": stage(&lm), "blendshapes": stage(&bs), "total": stage(&total)},
                "mediapipe_ms": stage(&mp_ms),
                "landmarker_ms": stage(&mpl_ms),
                "ratio_landmarker_p50": ratio_landmarker,
                "scores_mae_median": median(&score_gaps),
                "ratio_p50": ratio_p50,
                "ratio_mean": ratio_mean,
                "parity_median_over_iod": median(&parity),
                "parity": parity_rows,
                "peak_rss_mb_1080p": peak_mb,
                "clip_1080p": clip.display().to_string(),
                "threads": common.threads,
            })
        );
    }
    Ok(())
}
