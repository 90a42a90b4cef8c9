//! `byoc character ...` and `byoc render`: sample characters, topology, pictures.

use std::path::PathBuf;

use byoc_core::synth::character::{self, gltf_io, portrait, shapes};
use byoc_core::face::frame::RgbImage;
use byoc_core::face::indices::FaceIndices;
use byoc_core::synth::render::{contact_sheet, Camera, RenderOptions, Renderer};
use byoc_core::face::tracker::{FaceTracker, Mode};
use byoc_core::util::fsutil::Staged;

#[derive(clap::Subcommand)]
pub enum Command {
    /// Build a sample character from a frontal portrait
    Make {
        #[arg(long)]
        photo: PathBuf,
        /// One of simple25, arkit52, unity66, vroid113
        #[arg(long)]
        topology: String,
        #[arg(long)]
        out: PathBuf,
        #[arg(long)]
        name: Option<String>,
    },
    /// Build the bundled sample characters and their pictures
    Samples {
        #[arg(long, default_value = "Samples~/Characters")]
        out: PathBuf,
        #[arg(long, default_value = "docs/characters")]
        docs: PathBuf,
    },
    /// Print a character's topology (its blendshapes, in order)
    Info {
        character: PathBuf,
        #[arg(long)]
        topology: Option<character::TopologyChoice>,
    },
    /// How the base model reads each blendshape: MediaPipe's scores at full weight against
    /// the rest pose (is the rest neutral; which channels does each shape move)
    Readings {
        character: PathBuf,
        /// Which blendshapes: arkit | vrm | raw | a JSON list of names | a topology JSON file
        #[arg(long)]
        topology: Option<character::TopologyChoice>,
        /// Weight of each blendshape in its picture
        #[arg(long, default_value_t = 1.0)]
        weight: f32,
        #[arg(long)]
        json: bool,
    },
    /// Contact sheet: one tile per blendshape at full weight
    Sheet {
        character: PathBuf,
        /// Which blendshapes: arkit | vrm | raw | a JSON list of names | a topology JSON file
        #[arg(long)]
        topology: Option<character::TopologyChoice>,
        #[arg(long)]
        out: PathBuf,
        #[arg(long, default_value_t = 160)]
        tile: u32,
    },
}

#[derive(clap::Args)]
pub struct RenderArgs {
    #[arg(long)]
    character: PathBuf,
    /// Which blendshapes: arkit | vrm | raw | a JSON list of names | a topology JSON file
    #[arg(long)]
    topology: Option<character::TopologyChoice>,
    /// Blendshape weights by name, e.g. '{"jawOpen":0.8}'
    #[arg(long, default_value = "{}")]
    weights: String,
    /// Head rotation yaw,pitch,roll in degrees
    #[arg(long, allow_hyphen_values = true)]
    pose: Option<String>,
    #[arg(long, default_value_t = 256)]
    size: u32,
    #[arg(long)]
    out: PathBuf,
}

struct Spec {
    file: &'static str,
    photo: &'static str,
    topology: &'static str,
}

/// The bundled samples: four topologies on one face, and one topology on three faces.
const SAMPLES: &[Spec] = &[
    Spec { file: "astronaut_simple25", photo: "astronaut.png", topology: "simple25" },
    Spec { file: "astronaut_arkit52", photo: "astronaut.png", topology: "arkit52" },
    Spec { file: "astronaut_unity66", photo: "astronaut.png", topology: "unity66" },
    Spec { file: "astronaut_vroid113", photo: "astronaut.png", topology: "vroid113" },
    Spec { file: "obama_arkit52", photo: "obama.jpg", topology: "arkit52" },
    Spec { file: "obama2_arkit52", photo: "obama2.jpg", topology: "arkit52" },
];

fn build(common: &crate::Common, photo: &std::path::Path, topology: &str, name: &str) -> crate::Result<(character::Character, Vec<u8>)> {
    let home = byoc_core::onnx::runtime::find_home(common.home.as_deref())?;
    let indices = FaceIndices::load(&home)?;
    let mut tracker = FaceTracker::open(Some(&home), common.tracker_options(Mode::Still, 1))?;
    let img = RgbImage::load(photo)?;
    let face = tracker.process(&img.frame())?.into_iter().next().ok_or_else(|| crate::Error::invalid(format!("{}: no face found", photo.display())))?;
    Ok(portrait::make(&img, &face, &indices, topology, name)?)
}

/// Writes the character unless `out` already holds the same bytes (making is
/// deterministic), and says whether it wrote: the Makefile remakes the library's faces on
/// every run, and an unchanged face must not look new to what is rendered from it.
fn write_glb(c: &character::Character, jpeg: Vec<u8>, out: &std::path::Path, extras: serde_json::Value) -> crate::Result<bool> {
    let glb = gltf_io::to_glb(c, &[jpeg], None, Some(extras))?;
    Ok(byoc_core::util::fsutil::write_atomic_if_changed(out, &glb)?)
}

pub fn run(common: &crate::Common, cmd: Command) -> crate::Result<()> {
    match cmd {
        Command::Make { photo, topology, out, name } => {
            let name = name.unwrap_or_else(|| out.file_stem().unwrap_or_default().to_string_lossy().into_owned());
            let (c, jpeg) = build(common, &photo, &topology, &name)?;
            let wrote = write_glb(&c, jpeg, &out, serde_json::json!({"byoc": {"topology": topology, "photo": photo.file_name().map(|f| f.to_string_lossy().into_owned())}}))?;
            if wrote {
                eprintln!("wrote {} ({} blendshapes)", out.display(), c.blendshapes.len());
            } else {
                eprintln!("{} is up to date ({} blendshapes)", out.display(), c.blendshapes.len());
            }
        }
        Command::Samples { out, docs } => {
            let home = byoc_core::onnx::runtime::find_home(common.home.as_deref())?;
            let photos = home.join("samples/photos");
            let mut sheets = Vec::new();
            for s in SAMPLES {
                let (c, jpeg) = build(common, &photos.join(s.photo), s.topology, s.file)?;
                let path = out.join(format!("{}.glb", s.file));
                write_glb(&c, jpeg, &path, serde_json::json!({"byoc": {"topology": s.topology, "photo": s.photo}}))?;
                // reload what was written: the pictures show the file, not the builder's memory
                let c = character::load(&path, None)?;
                let sheet = contact_sheet(&c, 128, 10)?;
                let sheet_path = docs.join(format!("{}_sheet.png", s.file));
                sheet.save_png(&sheet_path)?;
                let portrait = Renderer::new().render(&c, &vec![0.0; c.blendshapes.len()], &Camera::front_of_face(&c, 1.35), &RenderOptions { width: 384, height: 384, ..Default::default() })?;
                portrait.save_png(&docs.join(format!("{}.png", s.file)))?;
                eprintln!("wrote {} ({} blendshapes), {}", path.display(), c.blendshapes.len(), sheet_path.display());
                sheets.push((s.file, c.topology()));
            }
            // the topology of each sample, tile order of its sheet
            let mut md = String::from("# Sample characters\n\nMade by `byoc character samples`. Each sheet's first tile is the rest pose, then one tile per blendshape at 1.0, row by row, in this order:\n\n");
            for (f, names) in sheets {
                md.push_str(&format!("## {f}\n\n![{f}]({f}.png)\n\n![{f} sheet]({f}_sheet.png)\n\n{}\n\n", names.iter().enumerate().map(|(i, n)| format!("{}. `{n}`", i + 1)).collect::<Vec<_>>().join("  \n")));
            }
            byoc_core::util::fsutil::write_atomic(&docs.join("README.md"), md.as_bytes())?;
        }
        Command::Info { character: path, topology } => {
            let c = character::load_with(&path, topology.as_ref())?;
            println!("{}: {} blendshapes", c.name, c.blendshapes.len());
            for (i, b) in c.blendshapes.iter().enumerate() {
                println!("{i:4}  {}", b.name);
            }
        }
        Command::Readings { character: path, topology, weight, json } => readings(common, &path, topology.as_ref(), weight, json)?,
        Command::Sheet { character: path, topology, out, tile } => {
            let c = character::load_with(&path, topology.as_ref())?;
            contact_sheet(&c, tile, 10)?.save_png(&out)?;
            eprintln!("wrote {}", out.display());
        }
    }
    let _ = shapes::SAMPLE_TOPOLOGIES;
    Ok(())
}

/// MediaPipe's scores on the rest pose and on each blendshape at `weight`, front view.
fn readings(common: &crate::Common, path: &std::path::Path, topology: Option<&character::TopologyChoice>, weight: f32, json: bool) -> crate::Result<()> {
    use byoc_core::face::blendshapes::NAMES;
    if !(weight.is_finite() && (0.0..=1.0).contains(&weight)) {
        return Err(crate::Error::invalid("--weight takes a value in [0, 1]"));
    }
    let c = character::load_with(path, topology)?;
    let home = byoc_core::onnx::runtime::find_home(common.home.as_deref())?;
    let mut tracker = FaceTracker::open(Some(&home), common.tracker_options(Mode::Still, 1))?;
    let camera = Camera::front_of_face(&c, 1.35);
    let options = RenderOptions { width: 256, height: 256, ..Default::default() };
    let mut renderer = Renderer::new();
    let mut read = |coefs: &[f32]| -> crate::Result<Option<[f32; 52]>> {
        let img = renderer.render(&c, coefs, &camera, &options)?;
        tracker.reset();
        Ok(tracker.process(&img.frame())?.into_iter().next().map(|f| f.scores))
    };
    let zeros = vec![0.0; c.blendshapes.len()];
    let rest = read(&zeros)?.ok_or_else(|| crate::Error::invalid(format!("{}: no face found in the rest pose's front view", c.name)))?;
    let mut shapes = Vec::new();
    for (i, b) in c.blendshapes.iter().enumerate() {
        let mut coefs = zeros.clone();
        coefs[i] = weight;
        let delta: Option<Vec<f32>> = read(&coefs)?.map(|s| s.iter().zip(&rest).map(|(a, b)| a - b).collect());
        shapes.push((b.name.clone(), byoc_core::face::blendshapes::arkit_channel(&b.name), delta));
    }
    let top = |d: &[f32]| -> Vec<(usize, f32)> {
        let mut v: Vec<(usize, f32)> = d.iter().copied().enumerate().filter(|(_, x)| x.abs() >= 0.05).collect();
        v.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()));
        v.truncate(3);
        v
    };
    if json {
        let out = serde_json::json!({
            "character": c.name, "weight": weight,
            "rest": NAMES.iter().zip(&rest).map(|(n, s)| (n.to_string(), serde_json::json!(s))).collect::<serde_json::Map<_, _>>(),
            "blendshapes": shapes.iter().map(|(n, own, d)| serde_json::json!({
                "name": n,
                "own_channel": own.map(|k| NAMES[k]),
                "own_delta": own.zip(d.as_ref()).map(|(k, d)| d[k]),
                "face_found": d.is_some(),
                "delta": d.as_ref().map(|d| NAMES.iter().zip(d).map(|(n, s)| (n.to_string(), serde_json::json!(s))).collect::<serde_json::Map<_, _>>()),
            })).collect::<Vec<_>>(),
        });
        println!("{}", serde_json::to_string_pretty(&out).map_err(|e| crate::Error::invalid(e.to_string()))?);
        return Ok(());
    }
    let rest_top: Vec<String> = {
        let mut v: Vec<(usize, f32)> = rest.iter().copied().enumerate().filter(|(_, s)| *s >= 0.1).collect();
        v.sort_by(|a, b| b.1.total_cmp(&a.1));
        v.iter().map(|(k, s)| format!("{} {s:.2}", NAMES[*k])).collect()
    };
    println!("{}: rest pose reads {}", c.name, if rest_top.is_empty() { "neutral (no score >= 0.1)".to_string() } else { rest_top.join(", ") });
    println!("{:<24} {:>8}  most moved (score change at weight {weight})", "blendshape", "own");
    for (name, own, d) in &shapes {
        match d {
            None => println!("{name:<24} {:>8}  no face found", "-"),
            Some(d) => {
                let own_s = own.map(|k| format!("{:+.2}", d[k])).unwrap_or_else(|| "-".into());
                let moved: Vec<String> = top(d).iter().map(|(k, x)| format!("{} {x:+.2}", NAMES[*k])).collect();
                println!("{name:<24} {own_s:>8}  {}", if moved.is_empty() { "nothing".to_string() } else { moved.join(", ") });
            }
        }
    }
    Ok(())
}

pub fn render(a: RenderArgs) -> crate::Result<()> {
    let c = character::load_with(&a.character, a.topology.as_ref())?;
    let weights: std::collections::BTreeMap<String, f32> =
        serde_json::from_str(&a.weights).map_err(|e| crate::Error::invalid(format!("--weights: {e}")))?;
    let mut coefs = vec![0.0; c.blendshapes.len()];
    for (name, w) in weights {
        let i = c.blendshape_named(&name).ok_or_else(|| crate::Error::invalid(format!("--weights: {} has no blendshape {name} (`byoc character info` lists them)", c.name)))?;
        coefs[i] = w;
    }
    let mut o = RenderOptions { width: a.size, height: a.size, ..Default::default() };
    if let Some(p) = &a.pose {
        let v: Vec<f32> = p.split(',').map(|s| s.trim().parse::<f32>()).collect::<Result<_, _>>().map_err(|_| crate::Error::invalid("--pose takes yaw,pitch,roll in degrees"))?;
        if v.len() != 3 {
            return Err(crate::Error::invalid("--pose takes yaw,pitch,roll in degrees"));
        }
        o.head_rotation = glam::Quat::from_euler(glam::EulerRot::YXZ, v[0].to_radians(), v[1].to_radians(), v[2].to_radians());
    }
    let img = Renderer::new().render(&c, &coefs, &Camera::front_of_face(&c, 1.35), &o)?;
    img.save_png(&a.out)?;
    eprintln!("wrote {}", a.out.display());
    Ok(())
}

#[derive(clap::Args)]
pub struct PerformArgs {
    /// A character with ARKit blendshape names (jawOpen, mouthSmileLeft, ...)
    #[arg(long)]
    character: PathBuf,
    #[arg(long, default_value_t = 150)]
    frames: usize,
    #[arg(long, default_value_t = 320)]
    size: u32,
    #[arg(long)]
    out: PathBuf,
}

/// Keyframes of a short performance: (time 0..1, [(blendshape, weight)]).
const SCRIPT: &[(f32, &[(&str, f32)])] = &[
    (0.0, &[]),
    (0.12, &[("jawOpen", 0.8)]),
    (0.22, &[]),
    (0.34, &[("mouthSmileLeft", 0.9), ("mouthSmileRight", 0.9), ("cheekSquintLeft", 0.4), ("cheekSquintRight", 0.4)]),
    (0.46, &[]),
    (0.54, &[("eyeBlinkLeft", 1.0), ("eyeBlinkRight", 1.0)]),
    (0.6, &[]),
    (0.7, &[("browInnerUp", 0.9), ("browOuterUpLeft", 0.7), ("browOuterUpRight", 0.7), ("eyeWideLeft", 0.6), ("eyeWideRight", 0.6)]),
    (0.8, &[("mouthPucker", 0.9)]),
    (0.9, &[("jawOpen", 0.4), ("mouthFunnel", 0.6)]),
    (1.0, &[]),
];

/// Renders a scripted performance (expressions and a turning head) to numbered PNGs:
/// the demo's input performance when no real video can be shipped.
pub fn perform(a: PerformArgs) -> crate::Result<()> {
    let c = character::load(&a.character, None)?;
    let weights_at = |t: f32| -> crate::Result<Vec<f32>> {
        let k = SCRIPT.windows(2).position(|w| t >= w[0].0 && t <= w[1].0).unwrap_or(SCRIPT.len() - 2);
        let ((t0, a0), (t1, a1)) = (SCRIPT[k], SCRIPT[k + 1]);
        let s = ((t - t0) / (t1 - t0)).clamp(0.0, 1.0);
        let s = s * s * (3.0 - 2.0 * s);
        let mut w = vec![0.0; c.blendshapes.len()];
        for (list, f) in [(a0, 1.0 - s), (a1, s)] {
            for (name, v) in list {
                let i = c.blendshape_named(name).ok_or_else(|| crate::Error::invalid(format!("{} has no blendshape {name} (needs ARKit names)", c.name)))?;
                w[i] += v * f;
            }
        }
        Ok(w)
    };
    let camera = Camera::front_of_face(&c, 1.6);
    let mut r = Renderer::new();
    // staged beside the folder and moved in once every frame is rendered
    let staged = Staged::new(&a.out)?;
    for i in 0..a.frames {
        let t = i as f32 / (a.frames.max(2) - 1) as f32;
        let yaw = 14.0 * (t * std::f32::consts::TAU).sin();
        let pitch = 5.0 * (t * std::f32::consts::TAU * 2.0).sin();
        let o = RenderOptions {
            width: a.size,
            height: a.size,
            head_rotation: glam::Quat::from_euler(glam::EulerRot::YXZ, yaw.to_radians(), pitch.to_radians(), 0.0),
            ..Default::default()
        };
        r.render(&c, &weights_at(t)?, &camera, &o)?.save_png(&staged.path(&format!("frame_{i:04}.png")))?;
    }
    staged.commit()?;
    eprintln!("wrote {} frames of {} performing to {}", a.frames, c.name, a.out.display());
    Ok(())
}
