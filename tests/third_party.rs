//! Characters people bring, from `../shared/characters/` (made outside this project; CI
//! has the folder beside the checkout): a compressed, skinned VRoid export, a VRM 0.x
//! cartoon and a robot with no human face.

mod common;

use std::path::PathBuf;

use byoc_core::synth::character::{self, TopologyChoice};
use byoc_core::synth::dataset::{self, Spec};
use byoc_core::synth::render::{Camera, RenderOptions, Renderer};
use byoc_core::face::tracker::{FaceTracker, Mode, TrackerOptions};

fn shared_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/characters")
}

/// The third-party characters beside the checkout (CI has them).
fn characters_ready() -> bool {
    common::provided("the third-party characters in ../shared/characters beside the checkout", shared_dir().is_dir())
}

fn shared(name: &str) -> PathBuf {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/characters").join(name);
    assert!(p.is_file(), "{} is missing: the third-party characters live in ../shared/characters beside the checkout", p.display());
    p
}

fn tracker(mode: Mode) -> FaceTracker {
    FaceTracker::open(Some(&common::home()), TrackerOptions { mode, ..Default::default() }).unwrap()
}

fn rest_render(c: &character::Character) -> byoc_core::synth::render::Rgba {
    let o = RenderOptions { width: 256, height: 256, ..Default::default() };
    Renderer::new().render(c, &vec![0.0; c.blendshapes.len()], &Camera::front_of_face(c, 1.35), &o).unwrap()
}

/// Mean luminance of the render around some landmarks (0..255).
fn luminance_around(img: &byoc_core::synth::render::Rgba, points: &[glam::Vec3], radius: i32) -> f32 {
    let (mut sum, mut n) = (0.0, 0);
    for p in points {
        for dy in -radius..=radius {
            for dx in -radius..=radius {
                let (x, y) = (p.x as i32 + dx, p.y as i32 + dy);
                if x < 0 || y < 0 || x >= img.width as i32 || y >= img.height as i32 {
                    continue;
                }
                let i = (y as usize * img.width as usize + x as usize) * 4;
                sum += 0.299 * img.data[i] as f32 + 0.587 * img.data[i + 1] as f32 + 0.114 * img.data[i + 2] as f32;
                n += 1;
            }
        }
    }
    sum / n.max(1) as f32
}

/// The VRoid file requires meshopt compression, quantized attributes and WebP textures;
/// its face is skinned (bind pose differs from rest) and its eyes are alpha-blended.
#[test]
fn the_compressed_skinned_vroid_loads_and_shows_its_face() {
    if !characters_ready() || !common::models() {
        return;
    }
    let all = character::load(&shared("vroid.glb"), None).unwrap();
    assert_eq!(all.blendshapes.len(), 124);
    let c = character::load_with(&shared("vroid.glb"), Some(&TopologyChoice::Arkit)).unwrap();
    assert_eq!(c.blendshapes.len(), 52, "{:?}", c.topology());
    assert!(!c.textures.is_empty(), "its WebP textures are decoded");
    let img = rest_render(&c);
    let faces = tracker(Mode::Still).process(&img.frame()).unwrap();
    let f = faces.first().expect("the base model finds the face in the front view (hair drawn over it would hide it)");
    assert!(f.score > 0.9, "presence {}", f.score);
    assert!(f.pose.yaw.abs() < 15.0 && f.pose.pitch.abs() < 20.0, "faces the camera: {:?}", f.pose);
    // the eyes are drawn over the face, not as black boxes: blended layers composite
    let eyes: Vec<glam::Vec3> = [159usize, 145, 386, 374].iter().map(|&i| f.landmarks.points[i]).collect();
    let lum = luminance_around(&img, &eyes, 2);
    assert!(lum > 30.0, "eye region luminance {lum}");
    // blendshapes move the skinned face: eyes 70% closed read as a blink (fully shut
    // anime eyes, a single line, often lose the landmark model: 1-2% of dataset samples)
    let blink: Vec<f32> = c.topology().iter().map(|n| if n.starts_with("eyeBlink") { 0.7 } else { 0.0 }).collect();
    let o = RenderOptions { width: 256, height: 256, ..Default::default() };
    let closed = Renderer::new().render(&c, &blink, &Camera::front_of_face(&c, 1.35), &o).unwrap();
    // as video tracking sees a blink: in the region of the open-eyed face before it
    let g = tracker(Mode::Still).process_in(&closed.frame(), &f.landmarks.next_roi()).unwrap().expect("the closed-eyed face is read");
    // the landmark model sees the lids close (upper 159/386 to lower 145/374, over the
    // eye corners' distance)
    let opening = |f: &byoc_core::face::tracker::TrackedFace| {
        let p = &f.landmarks.points;
        (p[159].distance(p[145]) + p[386].distance(p[374])) / p[33].distance(p[263])
    };
    let (open, shut) = (opening(f), opening(&g));
    assert!(shut < 0.85 * open, "lids: open {open:.3}, blinking {shut:.3}");
}

/// VRM 0.x faces -Z and its face is small in a T-posed body: it is turned and framed.
#[test]
fn the_vrm0_cartoon_faces_the_camera_and_its_head_is_framed() {
    if !characters_ready() || !common::models() {
        return;
    }
    let c = character::load(&shared("Godette_vrm_v4.vrm"), None).unwrap();
    let names = c.topology();
    assert!(names.iter().any(|n| n.eq_ignore_ascii_case("blink")), "the VRM 0.x blend-shape groups are the topology: {names:?}");
    let raw = character::load_with(&shared("Godette_vrm_v4.vrm"), Some(&TopologyChoice::Raw)).unwrap();
    assert!(raw.topology().iter().any(|n| n == "blink_left"), "targetNames on primitives are read: {:?}", raw.topology());
    // the base model reads the front of the head (its back has no face), framed large
    let o = RenderOptions { width: 256, height: 256, ..Default::default() };
    let rest = dataset::read_rest(&c, &mut tracker(Mode::Video), &Camera::front_of_face(&c, 1.35), &o, &Spec::new(10, 1)).unwrap();
    let f = &rest.face;
    eprintln!("Godette rest: detector {}, presence {:?} with {:?}, pose {:?}", rest.detected, rest.presence, rest.fit, f.pose);
    assert!(f.score > 0.5 && f.pose.yaw.abs() < 20.0, "{:?}", f.pose);
    let (lo, hi) = f.bbox;
    assert!((hi - lo).max_element() > 256.0 * 0.3, "the face is framed, not a speck in a body: {:?}", f.bbox);
}

#[test]
fn non_expression_morphs_are_left_out_by_the_suggested_rules() {
    if !characters_ready() {
        return;
    }
    let raw = character::load_with(&shared("Godette_vrm_v4.vrm"), Some(&TopologyChoice::Raw)).unwrap();
    let r = byoc_core::synth::sampling::suggest(&raw.topology());
    for n in ["HideHairBalls", "HdieEarRings", "HideBlush"] {
        assert!(r.left_out.contains_key(n), "{n} is left out: {:?}", r.left_out);
    }
    assert!(!r.left_out.contains_key("blink_left"));
}

/// Datasets of both characters: the landmark model reads nearly every render, and the
/// detector alone finds the face in most (the figure reported beside it). At 10,000
/// samples `byoc dataset` reads 98.9% (VRoid) and 98.2% (Godette); 400 samples bound that
/// to about ±0.7%, hence 97% here.
#[test]
fn datasets_of_third_party_characters_read_their_faces() {
    if !characters_ready() || !common::models() {
        return;
    }
    for (file, topology) in [("vroid.glb", Some(TopologyChoice::Arkit)), ("Godette_vrm_v4.vrm", None)] {
        let c = character::load_with(&shared(file), topology.as_ref()).unwrap();
        let mut spec = Spec::new(400, 3);
        spec.rules.left_out = byoc_core::synth::sampling::suggest(&c.topology()).left_out;
        let d = dataset::generate_with(&c, &mut [tracker(Mode::Video), tracker(Mode::Video)], &spec, |_, _| {}).unwrap();
        let m = &d.manifest;
        eprintln!("{file}: presence {:.3}, detector {:.3}", m.presence_rate, m.detection_rate);
        assert!(m.presence_rate >= 0.97, "{file}: the landmark model read {:.1}% of the renders", m.presence_rate * 100.0);
        assert!(m.detection_rate >= 0.95, "{file}: the detector found {:.1}% of the faces", m.detection_rate * 100.0);
    }
}

/// No human face: refused before any dataset is made, saying what was tried.
#[test]
fn the_robot_is_refused_with_a_clear_message_and_nothing_is_written() {
    if !characters_ready() || !common::models() {
        return;
    }
    let c = character::load(&shared("RobotExpressive.glb"), None).unwrap();
    let err = dataset::generate(&c, &mut tracker(Mode::Video), &Spec::new(50, 1), |_, _| panic!("no sample may be made")).unwrap_err().to_string();
    assert!(err.contains("no face the base model can read") && err.contains("presence") && err.contains("detector"), "{err}");
    let out = common::tmp_dir("robot").join("data");
    let exe = common::byoc_bin();
    let run = std::process::Command::new(exe)
        .args(["--home"])
        .arg(common::home())
        .args(["dataset", "--n", "50", "--character"])
        .arg(shared("RobotExpressive.glb"))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(!run.status.success());
    assert!(String::from_utf8_lossy(&run.stderr).contains("no face the base model can read"));
    assert!(!out.exists(), "no dataset folder is left behind");
}

/// An adapter trained on the VRoid's ARKit subset (`--topology arkit` of its 124
/// blendshapes) drives the VRoid itself: `animate` picks the subset the adapter names,
/// and the animated copy is written. An adapter of another character is refused before
/// anything is written.
#[test]
fn an_adapter_of_a_topology_subset_animates_its_character() {
    if !characters_ready() || !common::models() {
        return;
    }
    let dir = common::tmp_dir("vroid-subset");
    let exe = common::byoc_bin();
    let byoc = |args: &[&std::ffi::OsStr]| std::process::Command::new(&exe).arg("--home").arg(common::home()).args(args).output().unwrap();
    let (vroid, adapter) = (shared("vroid.glb"), dir.join("vroid_arkit.byoc"));
    let trained = byoc(&["adapt".as_ref(), "--n".as_ref(), "120".as_ref(), "--max-epochs".as_ref(), "5".as_ref(), "--topology".as_ref(), "arkit".as_ref(), "--character".as_ref(), vroid.as_os_str(), "--out".as_ref(), adapter.as_os_str()]);
    assert!(trained.status.success(), "{}", String::from_utf8_lossy(&trained.stderr));
    let photo = common::home().join("samples/photos/obama.jpg");
    let animate = |character: &std::path::Path, out: &std::path::Path| {
        byoc(&["animate".as_ref(), "--still".as_ref(), "--neutral".as_ref(), "none".as_ref(), "--adapter".as_ref(), adapter.as_os_str(), "--character".as_ref(), character.as_os_str(), photo.as_os_str(), "--out".as_ref(), out.as_os_str()])
    };
    let out = dir.join("animated");
    let run = animate(&vroid, &out);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    assert!(out.join("animated.glb").is_file() && out.join("results.json").is_file());
    let other = dir.join("other");
    let run = animate(&shared("Godette_vrm_v4.vrm"), &other);
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(!run.status.success() && err.contains("another topology than the adapter"), "{err}");
    assert!(!other.exists(), "nothing is written for a refused adapter");
}

/// A scissored render (what a dataset draws when only the landmark model's region is read)
/// has, inside its box, the pixels of the whole picture, so the region's crop is the same;
/// outside, the background. Regions turned, cut by the picture's edge and wholly outside.
#[test]
fn a_scissored_render_draws_the_region_exactly_as_the_whole_picture() {
    if !characters_ready() {
        return;
    }
    use byoc_core::face::roi::{Border, Roi};
    for (stem, path) in [("astronaut", common::sample_character("astronaut_arkit52")), ("vroid", shared("vroid.glb"))] {
        let c = if stem == "vroid" {
            byoc_core::synth::character::load_with(&path, Some(&byoc_core::synth::character::TopologyChoice::Names(vec!["jawOpen".into(), "eyeBlinkLeft".into()]))).unwrap()
        } else {
            byoc_core::synth::character::load(&path, None).unwrap()
        };
        let camera = Camera::front_of_face(&c, 1.35);
        let mut coefs = vec![0.0; c.blendshapes.len()];
        coefs[0] = 0.7;
        let base = RenderOptions {
            head_rotation: glam::Quat::from_euler(glam::EulerRot::YXZ, 0.2, -0.1, 0.05),
            background: [10, 200, 30],
            ..Default::default()
        };
        let mut r = Renderer::new();
        let whole = r.render(&c, &coefs, &camera, &base).unwrap();
        for roi in [
            Roi { center: glam::Vec2::new(128.0, 120.0), size: 150.0, rotation: 0.3 },
            Roi { center: glam::Vec2::new(20.0, 230.0), size: 90.0, rotation: -0.8 },
            Roi { center: glam::Vec2::new(131.3, 97.6), size: 61.7, rotation: 0.0 },
            Roi { center: glam::Vec2::new(-400.0, 90.0), size: 50.0, rotation: 1.0 },
        ] {
            let bounds = roi.pixel_bounds(2, base.width, base.height);
            let part = r.render(&c, &coefs, &camera, &RenderOptions { scissor: Some(bounds), ..base.clone() }).unwrap();
            let [x0, y0, x1, y1] = bounds.map(|v| v as usize);
            let (mut inside, mut drawn_outside) = (0usize, 0usize);
            for y in 0..256usize {
                for x in 0..256usize {
                    let i = (y * 256 + x) * 4;
                    if (x0..x1).contains(&x) && (y0..y1).contains(&y) {
                        assert_eq!(part.data[i..i + 4], whole.data[i..i + 4], "{stem}: pixel ({x}, {y}) inside {bounds:?}");
                        inside += 1;
                    } else if part.data[i..i + 3] != base.background {
                        drawn_outside += 1;
                    }
                }
            }
            assert!(inside > 0, "{stem}: {bounds:?} is empty");
            assert_eq!(drawn_outside, 0, "{stem}: pixels drawn outside {bounds:?}");
            let (mut a, mut b) = (vec![0.0f32; 192 * 192 * 3], vec![0.0f32; 192 * 192 * 3]);
            roi.crop(&whole.frame(), 192, 0.0, 1.0, Border::Replicate, &mut a);
            roi.crop(&part.frame(), 192, 0.0, 1.0, Border::Replicate, &mut b);
            assert!(a == b, "{stem}: the crop of {roi:?} differs");
        }
    }
}

/// `byoc transfer` reads every character by the first one's blendshape names: the VRoid's
/// ARKit set, stored in another order, joins the sample astronaut's matrix without a
/// `--topology` list, and each cell is scored under the same names.
#[test]
fn transfer_reads_the_vroid_by_the_first_faces_names() {
    if !characters_ready() || !common::models() {
        return;
    }
    let work = common::tmp_dir("transfer-vroid");
    let run = std::process::Command::new(common::byoc_bin())
        .env("BYOC_HOME", common::home())
        .args(["transfer", "--n", "40", "--max-epochs", "2", "--json", "--work"])
        .arg(&work)
        .arg(common::sample_character("astronaut_arkit52"))
        .arg(shared("vroid.glb"))
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let stdout = String::from_utf8_lossy(&run.stdout);
    let v: serde_json::Value = serde_json::from_str(stdout.lines().last().unwrap()).expect("the last line is the JSON summary");
    let names: Vec<&str> = v["characters"].as_array().unwrap().iter().map(|n| n.as_str().unwrap()).collect();
    assert_eq!(names, ["astronaut_arkit52", "vroid"]);
    let matrix = v["matrix"].as_array().unwrap();
    assert_eq!(matrix.len(), 2);
    let per = matrix[1][0]["per_blendshape"].as_object().unwrap();
    assert_eq!(per.len(), 52);
    assert!(per.contains_key("jawOpen") && per.contains_key("eyeBlinkLeft"));
}
