//! `byoc range`: a performer's range (`byoc_core::anim::range`) from a calibration take:
//! pictures or short videos of their relaxed face and of a few named expressions, read by
//! the adapter. `byoc animate --range` and the ABI's trackers apply it.

use std::path::{Path, PathBuf};

use byoc_core::adapter::{file, Adapter};
use byoc_core::anim::range::{RangeBuilder, EXPRESSIONS};
use byoc_core::face::features::{Neutral, NeutralChoice, Reading};
use byoc_core::face::tracker::{FaceTracker, Mode, TrackedFace};
use crate::input::FrameSource;

#[derive(clap::Args)]
#[command(after_help = range_help())]
pub struct Args {
    #[arg(long)]
    adapter: PathBuf,
    /// Pictures, folders or videos of the relaxed face: the neutral the take's features
    /// are relative to, and the range's rest
    #[arg(long, required = true, num_args = 1..)]
    neutral: Vec<PathBuf>,
    /// NAME=PATH: a named expression and a picture, folder or video of it (repeat the
    /// option; see below for the names)
    #[arg(long = "expression", value_name = "NAME=PATH")]
    expressions: Vec<String>,
    /// The weight every expression was made at (1: as far as the performer can)
    #[arg(long, default_value_t = 1.0)]
    weight: f32,
    /// Where to write the range (JSON)
    #[arg(long)]
    out: PathBuf,
}

fn range_help() -> String {
    let mut s = String::from("Expressions (NAME: what to ask the performer for):\n");
    for e in EXPRESSIONS {
        s.push_str(&format!("  {:<10} {}\n", e.name, e.prompt));
    }
    s
}

/// Every face the tracker reads in `path` (pictures taken one by one).
fn faces_in(tracker: &mut FaceTracker, path: &Path) -> crate::Result<Vec<TrackedFace>> {
    let mut faces = Vec::new();
    for f in FrameSource::open(&[path.to_path_buf()], 30.0)? {
        let f = f?;
        tracker.reset();
        if let Some(face) = tracker.process(&f.image.frame())?.into_iter().next() {
            faces.push(face);
        }
    }
    if faces.is_empty() {
        return Err(crate::Error::invalid(format!("{}: no face found", path.display())));
    }
    Ok(faces)
}

fn outputs(adapter: &Adapter, neutral: &Neutral, face: &TrackedFace) -> crate::Result<Vec<f32>> {
    let x = neutral.features(Reading::from(face))?;
    Ok(adapter.predict(&x, [face.pose.yaw, face.pose.pitch, face.pose.roll])?)
}

pub fn run(common: &crate::Common, a: Args) -> crate::Result<()> {
    let adapter = file::load(&a.adapter)?;
    // every argument is checked before any picture is read
    let mut builder = RangeBuilder::new(&adapter.meta.topology)?;
    let taken: Vec<(&str, PathBuf)> = a
        .expressions
        .iter()
        .map(|s| {
            let (name, path) = s.split_once('=').ok_or_else(|| crate::Error::invalid(format!("--expression takes NAME=PATH, got {s:?}")))?;
            byoc_core::anim::range::expression(name)?;
            Ok((name, PathBuf::from(path)))
        })
        .collect::<crate::Result<_>>()?;
    if !(a.weight > 0.0 && a.weight <= 1.0) {
        return Err(crate::Error::invalid(format!("--weight must be in (0, 1], got {}", a.weight)));
    }
    let mut tracker = FaceTracker::open(common.home.as_deref(), common.tracker_options(Mode::Still, 1))?;
    let mut rest_faces = Vec::new();
    for p in &a.neutral {
        rest_faces.extend(faces_in(&mut tracker, p)?);
    }
    let neutral = NeutralChoice::Auto.resolve(rest_faces.iter().map(|f| Some(Reading::from(f))))?;
    for f in &rest_faces {
        builder.add_neutral(&outputs(&adapter, &neutral, f)?)?;
    }
    for (name, path) in &taken {
        for f in faces_in(&mut tracker, path)? {
            builder.add(name, a.weight, &outputs(&adapter, &neutral, &f)?)?;
        }
    }
    let (range, readings) = builder.finish()?;
    range.save(&a.out)?;
    println!("range of {} ({} neutral frames, expressions: {})", adapter.meta.character, rest_faces.len(), if range.expressions.is_empty() { "none".into() } else { range.expressions.join(", ") });
    for r in &readings {
        println!(
            "  {:<20} {:<10} rest {:.2}  strongest {:.2}  gain {:.2}{}",
            r.blendshape,
            r.expression,
            r.rest,
            r.strongest,
            r.gain,
            if r.read { "" } else { "  (not read: the expression barely moved it)" }
        );
    }
    let missing: Vec<&str> = EXPRESSIONS.iter().map(|e| e.name).filter(|n| !range.expressions.iter().any(|x| x == n)).collect();
    if !missing.is_empty() {
        println!("not taken (their blendshapes keep the rest offset alone): {}", missing.join(", "));
    }
    println!("wrote {}", a.out.display());
    Ok(())
}
