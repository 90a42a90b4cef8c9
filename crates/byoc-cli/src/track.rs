//! `byoc track`: frames in, one JSON object per frame out, optional overlay PNGs.

use std::io::Write;
use std::path::PathBuf;

use byoc_core::face::features::NeutralChoice;
use byoc_core::face::frame::RgbImage;
use byoc_core::face::indices::FaceIndices;
use byoc_core::face::pose_calibration::PoseCalibration;
use crate::input::FrameSource;
use byoc_core::face::tracker::{FaceTracker, Mode, Timings, TrackedFace};
use byoc_core::util::fsutil::Staged;
use serde_json::{json, Value};

#[derive(clap::Args)]
pub struct Args {
    /// Images, folders of frames (natural order) or videos (needs ffmpeg)
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
    /// Write JSON lines here instead of standard output
    #[arg(long)]
    out: Option<PathBuf>,
    /// Write a PNG per frame with landmarks and head axes drawn
    #[arg(long)]
    overlay: Option<PathBuf>,
    /// Neutral face for the expression features: auto, none (generic) or a frame number
    #[arg(long, default_value = "auto")]
    neutral: NeutralChoice,
    #[arg(long, value_name = "FIRST-LAST", help = crate::input::HEAD_TURNS_HELP)]
    head_turns: Option<crate::input::FrameSpan>,
    /// Treat frames as unrelated stills (always run the detector)
    #[arg(long)]
    still: bool,
    /// Report up to this many faces per frame ("faces"), not only the largest
    #[arg(long, default_value_t = 1)]
    max_faces: usize,
    /// Timestamps for image inputs
    #[arg(long, default_value_t = 30.0)]
    fps: f64,
}

struct Record {
    frame: usize,
    time: f64,
    source: String,
    faces: Vec<TrackedFace>,
    timings: Timings,
}

fn face_json(f: &TrackedFace, features: Option<Vec<f32>>) -> Value {
    let r = |v: f32| (v as f64 * 1000.0).round() / 1000.0;
    json!({
        "score": r(f.score),
        "box": [r(f.bbox.0.x), r(f.bbox.0.y), r(f.bbox.1.x), r(f.bbox.1.y)],
        "landmarks": f.landmarks.points.iter().map(|p| [r(p.x), r(p.y), r(p.z)]).collect::<Vec<_>>(),
        "pose": {
            "yaw": r(f.pose.yaw), "pitch": r(f.pose.pitch), "roll": r(f.pose.roll),
            "quaternion": f.pose.quaternion,
            "translation": f.pose.translation.map(r),
            "scale": r(f.pose.scale),
        },
        "features": features.map(|v| v.iter().map(|x| (*x as f64 * 1e5).round() / 1e5).collect::<Vec<_>>()),
    })
}

/// The head-turn calibration of frames `span` (their largest faces), against `neutral`.
fn head_turn_calibration(records: &[Record], neutral: &byoc_core::face::features::Neutral, span: &crate::input::FrameSpan) -> crate::Result<PoseCalibration> {
    let (first, last) = (*span.0.start(), *span.0.end());
    let frames = records.get(first..=last).ok_or_else(|| crate::Error::invalid(format!("--head-turns {first}-{last}: the input has frames 0-{}", records.len().saturating_sub(1))))?;
    let faces = frames.iter().filter_map(|r| r.faces.first()).map(|f| (f.into(), [f.pose.yaw, f.pose.pitch, f.pose.roll]));
    Ok(PoseCalibration::fit_rest_faces(neutral, faces, &format!("--head-turns {first}-{last}"))?)
}

pub fn run(common: &crate::Common, a: Args) -> crate::Result<()> {
    let mode = if a.still { Mode::Still } else { Mode::Video };
    let mut tracker = FaceTracker::open(common.home.as_deref(), common.tracker_options(mode, a.max_faces))?;
    let home = byoc_core::onnx::runtime::find_home(common.home.as_deref())?;
    let edges = FaceIndices::load(&home)?.contour_edges();
    let source = FrameSource::open(&a.inputs, a.fps)?;
    // overlays are staged beside their folder and moved in once the run has succeeded
    let overlay = a.overlay.as_deref().map(Staged::new).transpose()?;

    // Pass 1: track every frame (overlays are drawn now, while the picture is in memory).
    let mut records = Vec::new();
    for (i, frame) in source.enumerate() {
        let frame = frame?;
        let faces = tracker.process(&frame.image.frame())?;
        if let Some(staged) = &overlay {
            let mut img: RgbImage = frame.image;
            byoc_core::face::overlay::draw_faces(&mut img, &faces, &edges);
            img.save_png(&staged.path(&format!("frame_{i:05}.png")))?;
        }
        records.push(Record { frame: i, time: frame.time, source: frame.name, faces, timings: tracker.last_timings() });
    }

    // The neutral: needs the whole clip for `auto`, a given frame for calibration.
    let neutral = a.neutral.resolve(records.iter().map(|r| r.faces.first().map(Into::into)))?;
    let calibration = match &a.head_turns {
        Some(span) => Some(head_turn_calibration(&records, &neutral, span)?),
        None => None,
    };

    // Pass 2: write.
    let mut buf = Vec::new();
    let found = records.iter().filter(|r| !r.faces.is_empty()).count();
    for r in &records {
        let mut faces = Vec::new();
        for f in &r.faces {
            let mut x = neutral.features(f.into())?;
            if let Some(c) = &calibration {
                c.correct(&mut x, [f.pose.yaw, f.pose.pitch, f.pose.roll])?;
            }
            faces.push(face_json(f, Some(x)));
        }
        let mut obj = json!({
            "frame": r.frame,
            "time": (r.time * 1e6).round() / 1e6,
            "source": r.source,
            "face": faces.first().cloned().unwrap_or(Value::Null),
            "ms": {
                "detect": (r.timings.detect_ms * 1000.0).round() / 1000.0,
                "landmarks": (r.timings.landmarks_ms * 1000.0).round() / 1000.0,
                "total": (r.timings.total_ms * 1000.0).round() / 1000.0,
            },
        });
        if a.max_faces > 1 {
            obj["faces"] = Value::Array(faces);
        }
        serde_json::to_writer(&mut buf, &obj).expect("JSON serialises");
        buf.push(b'\n');
    }
    if let Some(staged) = overlay {
        staged.commit()?;
    }
    match &a.out {
        Some(p) => byoc_core::util::fsutil::write_atomic(p, &buf)?,
        None => std::io::stdout().write_all(&buf).map_err(|e| crate::Error::io("stdout", e))?,
    }
    eprintln!(
        "tracked {} frames, face found in {} ({:?} neutral{}){}{}",
        records.len(),
        found,
        neutral.source,
        calibration.as_ref().map(|c| format!(", head turns of {} frames", c.frames())).unwrap_or_default(),
        a.out.as_ref().map(|p| format!(", JSON: {}", p.display())).unwrap_or_default(),
        a.overlay.as_ref().map(|p| format!(", overlays: {}", p.display())).unwrap_or_default(),
    );
    Ok(())
}
