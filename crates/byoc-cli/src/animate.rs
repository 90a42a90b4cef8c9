//! `byoc animate`: faces in pictures or video drive a character. A clip (video, image
//! sequence, or a single picture as a 0 -> peak -> 0 ramp) becomes keyframes with
//! interpolation and is exported as JSON results, Live Link Face CSV (ARKit names) and
//! an animated copy of the character's `.glb`; side-by-side previews (input | character)
//! show the final animation. Unrelated pictures (`--still`, several) get one estimate each.

use std::path::PathBuf;

use byoc_core::adapter::file;
use byoc_core::synth::character;
use byoc_core::anim::clip::{ClipSettings, Estimate, Interpolation, Ramp};
use byoc_core::anim::export;
use byoc_core::face::features::NeutralChoice;
use byoc_core::anim::recording::Recording;
use byoc_core::anim::smoothing::Smoothing;
use byoc_core::face::frame::RgbImage;
use byoc_core::util::fsutil::Staged;
use crate::input::FrameSource;
use byoc_core::synth::render::{Camera, RenderOptions, Renderer, Rgba};
use byoc_core::face::tracker::{FaceTracker, Mode};
use glam::Quat;
use serde_json::json;

#[derive(clap::Args)]
pub struct Args {
    #[arg(long)]
    adapter: PathBuf,
    #[arg(long)]
    character: PathBuf,
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
    /// auto (clip median), none (generic) or a frame number
    #[arg(long, default_value = "auto")]
    neutral: NeutralChoice,
    #[arg(long, value_name = "FIRST-LAST", help = crate::input::HEAD_TURNS_HELP)]
    head_turns: Option<crate::input::FrameSpan>,
    /// Unrelated pictures rather than a clip
    #[arg(long)]
    still: bool,
    /// Preview height in pixels
    #[arg(long, default_value_t = 320)]
    size: u32,
    /// Write a preview for every K-th frame
    #[arg(long, default_value_t = 1)]
    every: usize,
    /// A keyframe every K frames (clips)
    #[arg(long, default_value_t = byoc_core::anim::clip::DEFAULT_KEY_EVERY)]
    key_every: usize,
    /// Between keyframes: linear, step or catmull-rom
    #[arg(long, default_value = "linear")]
    interpolation: String,
    /// Per-frame smoothing before keyframing: none, one-euro or ema (the paper's 0.6 / 0.8)
    #[arg(long, default_value = "none")]
    smoothing: String,
    /// A performer's range (`byoc range`) the adapter's outputs are mapped through
    #[arg(long)]
    range: Option<PathBuf>,
    #[arg(long)]
    out: PathBuf,
}

fn parse_interpolation(s: &str) -> crate::Result<Interpolation> {
    match s {
        "linear" => Ok(Interpolation::Linear),
        "step" => Ok(Interpolation::Step),
        "catmull-rom" => Ok(Interpolation::CatmullRom),
        _ => Err(crate::Error::invalid(format!("--interpolation must be linear, step or catmull-rom, got {s:?}"))),
    }
}

fn parse_smoothing(s: &str) -> crate::Result<Smoothing> {
    match s {
        "none" => Ok(Smoothing::None),
        "one-euro" => Ok(Smoothing::one_euro()),
        "ema" => Ok(Smoothing::paper_ema()),
        _ => Err(crate::Error::invalid(format!("--smoothing must be none, one-euro or ema, got {s:?}"))),
    }
}

/// Nearest-neighbour resize of an RGB picture to height `h`, as RGBA.
fn to_height(img: &RgbImage, h: u32) -> Rgba {
    let w = ((img.width as f32 * h as f32 / img.height as f32).round() as u32).max(1);
    let mut data = Vec::with_capacity((w * h * 4) as usize);
    for y in 0..h {
        let sy = ((y as f32 + 0.5) * img.height as f32 / h as f32) as u32;
        for x in 0..w {
            let sx = ((x as f32 + 0.5) * img.width as f32 / w as f32) as u32;
            let i = ((sy.min(img.height - 1) * img.width + sx.min(img.width - 1)) * 3) as usize;
            data.extend_from_slice(&[img.data[i], img.data[i + 1], img.data[i + 2], 255]);
        }
    }
    Rgba { width: w, height: h, data }
}

pub fn side_by_side(a: &Rgba, b: &Rgba) -> Rgba {
    let h = a.height.max(b.height);
    let w = a.width + b.width;
    let mut data = vec![0u8; (w * h * 4) as usize];
    for (img, ox) in [(a, 0), (b, a.width)] {
        for y in 0..img.height {
            let src = (y * img.width * 4) as usize;
            let dst = ((y * w + ox) * 4) as usize;
            data[dst..dst + (img.width * 4) as usize].copy_from_slice(&img.data[src..src + (img.width * 4) as usize]);
        }
    }
    Rgba { width: w, height: h, data }
}

pub fn run(common: &crate::Common, a: Args) -> crate::Result<()> {
    let adapter = file::load(&a.adapter)?;
    let mut c = character::load(&a.character, None)?;
    if c.topology() != adapter.meta.topology {
        // an adapter trained on a subset (`--topology arkit` of a file with several sets)
        // names its blendshapes: the same subset of the character
        let file_default = c.blendshapes.len();
        let picked = c.select_topology(&character::TopologyChoice::Names(adapter.meta.topology.clone()));
        if let Err(e) = picked.and_then(|_| if c.topology() == adapter.meta.topology { Ok(()) } else { Err(byoc_core::Error::invalid("a blendshape binds nothing")) }) {
            return Err(crate::Error::invalid(format!(
                "{} has another topology than the adapter ({file_default} blendshapes, the adapter {}): {e}. Was the adapter trained on another character?",
                c.name,
                adapter.outputs()
            )));
        }
    }
    if a.every == 0 || a.size < 32 {
        return Err(crate::Error::invalid("--every must be >= 1 and --size >= 32"));
    }
    let mode = if a.still { Mode::Still } else { Mode::Video };
    let mut tracker = FaceTracker::open(common.home.as_deref(), common.tracker_options(mode, 1))?;
    let settings = ClipSettings { key_every: a.key_every, interpolation: parse_interpolation(&a.interpolation)?, smoothing: parse_smoothing(&a.smoothing)? };
    // unrelated pictures are not a clip: their times only order them
    let mut recording = Recording::new(&adapter, a.neutral, settings)?;
    recording.set_head_turns(a.head_turns.clone().map(|f| f.0));
    if let Some(p) = &a.range {
        recording.set_range(Some(byoc_core::anim::range::Range::load(p)?))?;
    }
    let mut frames = Vec::new();
    for (i, f) in FrameSource::open(&a.inputs, 30.0)?.enumerate() {
        let f = f?;
        let face = tracker.process(&f.image.frame())?.into_iter().next();
        recording.push(if a.still { i as f64 } else { f.time }, face.as_ref().map(Into::into))?;
        frames.push(f);
    }
    // A clip: the frames of a video or sequence, or one picture as a ramp.
    let clip = if !a.still {
        Some(recording.clip(&adapter)?)
    } else if recording.len() == 1 && recording.faces() == 1 {
        Some(recording.picture_clip(&adapter, Ramp::default())?)
    } else {
        None
    };

    // everything is written beside the output folder first and moved in at the end: a
    // run that fails half-way leaves the folder (and a previous run's results) as it was
    let staged = Staged::new(&a.out)?;
    let camera = Camera::front_of_face(&c, 1.35);
    let mut renderer = Renderer::new();
    let mut written = 0;
    let mut preview = |input: &RgbImage, coefs: &[f32], rotation: Quat, i: usize| -> crate::Result<()> {
        let o = RenderOptions { width: a.size, height: a.size, head_rotation: rotation, ..Default::default() };
        let ch = renderer.render(&c, coefs, &camera, &o)?;
        side_by_side(&to_height(input, a.size), &ch).save_png(&staged.path(&format!("frame_{i:05}.png")))?;
        written += 1;
        Ok(())
    };
    match &clip {
        Some(clip) => {
            for i in (0..clip.len()).step_by(a.every) {
                let (coefs, rotation) = clip.frame_values(i)?;
                let input = &frames[if a.still { 0 } else { i }].image;
                preview(input, &coefs, rotation, i)?;
            }
            export::write_results(clip, &staged.path("results.json"))?;
            let report = export::animated_glb(&a.character, &c, clip, &staged.path("animated.glb"))?;
            let csv_written = export::write_live_link_csv(clip, &staged.path("live_link_face.csv"));
            staged.commit()?;
            let (results, glb, csv) = (a.out.join("results.json"), a.out.join("animated.glb"), a.out.join("live_link_face.csv"));
            let csv_note = match csv_written {
                Ok(()) => format!("{}", csv.display()),
                Err(e) => format!("not written ({e})"),
            };
            let found = (0..clip.len()).filter(|&i| clip.found(i).unwrap_or(false)).count();
            eprintln!(
                "animated {} frames ({} with a face, {} keyframes) onto {}:\n  previews   {} in {}\n  results    {}\n  Live Link  {}\n  glTF       {} ({} morph nodes{})",
                clip.len(),
                found,
                clip.keys().len(),
                c.name,
                written,
                a.out.display(),
                results.display(),
                csv_note,
                glb.display(),
                report.morph_nodes,
                report.head_node.map(|h| format!(", head node {h}")).unwrap_or_default()
            );
        }
        None => {
            let mut lines = Vec::new();
            // unrelated pictures: one estimate each, no clip
            let estimates: Vec<Option<Estimate>> = recording.estimates(&adapter)?.into_iter().map(|(_, e)| e).collect();
            for (i, (f, e)) in frames.iter().zip(&estimates).enumerate() {
                let (coefs, rotation) = e.as_ref().map_or((vec![0.0; c.blendshapes.len()], Quat::IDENTITY), |e| (e.coefficients.clone(), e.rotation));
                let by_name: serde_json::Map<String, serde_json::Value> =
                    adapter.meta.topology.iter().zip(&coefs).map(|(n, v)| (n.clone(), json!((*v as f64 * 1e4).round() / 1e4))).collect();
                lines.push(json!({"frame": i, "source": f.name, "face": e.is_some(), "coefficients": by_name}).to_string());
                if i % a.every == 0 {
                    preview(&f.image, &coefs, rotation, i)?;
                }
            }
            byoc_core::util::fsutil::write_atomic(&staged.path("coefficients.jsonl"), (lines.join("\n") + "\n").as_bytes())?;
            staged.commit()?;
            eprintln!("animated {} pictures onto {} ({} previews, coefficients.jsonl) in {}", frames.len(), c.name, written, a.out.display());
        }
    }
    Ok(())
}
