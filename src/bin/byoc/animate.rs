//! `byoc animate`: faces in pictures or video drive a character; writes side-by-side
//! previews (input | character) and the coefficients per frame.

use std::path::PathBuf;

use byoc::adapter::file;
use byoc::character;
use byoc::features::NeutralChoice;
use byoc::frame::RgbImage;
use byoc::input::FrameSource;
use byoc::render::{Camera, RenderOptions, Renderer, Rgba};
use byoc::tracker::{FaceTracker, Mode};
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
    /// Unrelated pictures rather than a clip
    #[arg(long)]
    still: bool,
    /// Preview height in pixels
    #[arg(long, default_value_t = 320)]
    size: u32,
    /// Write a preview for every K-th frame
    #[arg(long, default_value_t = 1)]
    every: usize,
    #[arg(long)]
    out: PathBuf,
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

pub fn run(common: &crate::Common, a: Args) -> byoc::Result<()> {
    let adapter = file::load(&a.adapter)?;
    let c = character::load(&a.character, None)?;
    if c.topology() != adapter.meta.topology {
        return Err(byoc::Error::invalid(format!("{} has another topology than the adapter ({} vs {} blendshapes)", c.name, c.blendshapes.len(), adapter.outputs())));
    }
    if a.every == 0 || a.size < 32 {
        return Err(byoc::Error::invalid("--every must be >= 1 and --size >= 32"));
    }
    let mode = if a.still { Mode::Still } else { Mode::Video };
    let mut tracker = FaceTracker::open(common.home.as_deref(), common.tracker_options(mode, 1))?;
    let mut frames = Vec::new();
    for f in FrameSource::open(&a.inputs, 30.0)? {
        let f = f?;
        let face = tracker.process(&f.image.frame())?.into_iter().next();
        frames.push((f, face));
    }
    let neutral = a.neutral.resolve(frames.iter().map(|(_, f)| f.as_ref().map(|x| &x.head_shape[..])))?;
    std::fs::create_dir_all(&a.out).map_err(|e| byoc::Error::io(&a.out, e))?;
    let camera = Camera::front_of_face(&c, 1.35);
    let mut renderer = Renderer::new();
    let mut lines = Vec::new();
    let mut written = 0;
    for (i, (f, face)) in frames.iter().enumerate() {
        let (coefs, rotation) = match face {
            Some(t) => (adapter.predict(&neutral.features(&t.head_shape)?, [t.pose.yaw, t.pose.pitch, t.pose.roll])?, Quat::from_array(t.pose.quaternion)),
            None => (vec![0.0; c.blendshapes.len()], Quat::IDENTITY),
        };
        let by_name: serde_json::Map<String, serde_json::Value> = adapter.meta.topology.iter().zip(&coefs).map(|(n, v)| (n.clone(), json!((*v as f64 * 1e4).round() / 1e4))).collect();
        lines.push(json!({"frame": i, "time": f.time, "source": f.name, "face": face.is_some(), "coefficients": by_name}).to_string());
        if i % a.every == 0 {
            let o = RenderOptions { width: a.size, height: a.size, head_rotation: rotation, ..Default::default() };
            let ch = renderer.render(&c, &coefs, &camera, &o)?;
            side_by_side(&to_height(&f.image, a.size), &ch).save_png(&a.out.join(format!("frame_{i:05}.png")))?;
            written += 1;
        }
    }
    byoc::fsutil::write_atomic(&a.out.join("coefficients.jsonl"), (lines.join("\n") + "\n").as_bytes())?;
    eprintln!("animated {} frames onto {} ({} previews, coefficients.jsonl) in {}", frames.len(), c.name, written, a.out.display());
    Ok(())
}
