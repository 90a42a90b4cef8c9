//! `byoc reference`: rebuild the reference face from frontal, neutral photos.

use std::path::PathBuf;

use byoc_core::face::frame::RgbImage;
use byoc_core::face::pose::to_camera;
use byoc_core::face::reference::ReferenceFace;
use byoc_core::face::tracker::{FaceTracker, Mode};

#[derive(clap::Args)]
pub struct Args {
    /// Frontal, neutral face photos
    #[arg(required = true)]
    photos: Vec<PathBuf>,
    #[arg(long, default_value = "crates/byoc-core/assets/reference_face.json")]
    out: PathBuf,
}

pub fn run(common: &crate::Common, a: Args) -> crate::Result<()> {
    let mut tracker = FaceTracker::open(common.home.as_deref(), common.tracker_options(Mode::Still, 1))?;
    let mut shapes = Vec::new();
    let mut names = Vec::new();
    for p in &a.photos {
        let img = RgbImage::load(p)?;
        let faces = tracker.find_landmarks(&img.frame())?;
        let Some(f) = faces.first() else {
            return Err(crate::Error::invalid(format!("{}: no face found", p.display())));
        };
        shapes.push(f.points.iter().map(|&q| to_camera(q)).collect());
        names.push(p.file_name().unwrap_or_default().to_string_lossy().into_owned());
    }
    let mut made_from = vec!["byoc reference".to_string()];
    made_from.extend(names);
    let home = byoc_core::onnx::runtime::find_home(common.home.as_deref())?;
    let edges = byoc_core::face::indices::FaceIndices::load(&home)?.set("tesselation")?.edges.clone();
    let r = ReferenceFace::build(&shapes, &edges, made_from)?;
    let json = serde_json::to_string(&r).expect("reference serialises");
    byoc_core::util::fsutil::write_atomic(&a.out, json.as_bytes())?;
    let pairs = r.mirror.iter().enumerate().filter(|(i, m)| *i != **m).count() / 2;
    eprintln!("wrote {} ({} mirror pairs, fingerprint {})", a.out.display(), pairs, r.fingerprint());
    Ok(())
}
