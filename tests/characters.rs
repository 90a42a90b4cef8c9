//! Characters through the library and the CLI: the bundled samples, a glTF file from
//! another project, VRM 0.x / 1.0 topologies, topology files, and bad files.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use byoc_core::synth::character::{self, gltf_io, Character, TopologyFile};
use byoc_core::synth::render::{Camera, Look, RenderOptions, Renderer, Rgba};
use serde_json::{json, Value};

fn samples() -> Vec<PathBuf> {
    let dir = common::sample_characters_dir();
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e} (build them with `byoc character samples`)", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "glb"))
        .collect();
    v.sort();
    assert_eq!(v.len(), 6, "expected the six sample characters in {}", dir.display());
    v
}

fn sample(stem: &str) -> PathBuf {
    common::sample_character(stem)
}

/// The blendshape count a sample's file name advertises (`astronaut_vroid113` -> 113).
fn advertised_count(path: &Path) -> usize {
    let stem = path.file_stem().unwrap().to_string_lossy();
    let digits: String = stem.chars().rev().take_while(|c| c.is_ascii_digit()).collect::<Vec<_>>().into_iter().rev().collect();
    digits.parse().unwrap_or_else(|_| panic!("{stem}: no blendshape count in the name"))
}

fn foreign_characters() -> Vec<(PathBuf, usize)> {
    let m = common::samples_manifest();
    let list = m["characters"].as_array().expect("samples manifest has no \"characters\": re-run `make models`");
    list.iter()
        .map(|c| (common::home().join("samples").join(c["file"].as_str().unwrap()), c["morph_targets"].as_u64().unwrap() as usize))
        .collect()
}

fn png(t: &character::Texture) -> Vec<u8> {
    let mut out = Vec::new();
    image::ImageEncoder::write_image(image::codecs::png::PngEncoder::new(&mut out), &t.rgba, t.width, t.height, image::ExtendedColorType::Rgba8).unwrap();
    out
}

/// Re-encodes a loaded character as GLB (textures as lossless PNG).
fn glb_of(c: &Character, extensions: Option<Value>) -> Vec<u8> {
    let images: Vec<Vec<u8>> = c.textures.iter().map(png).collect();
    gltf_io::to_glb(c, &images, extensions, None).unwrap()
}

fn write(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

fn render_with(c: &Character, coefs: &[f32], camera: &Camera) -> Rgba {
    Renderer::new().render(c, coefs, camera, &RenderOptions::default()).unwrap()
}

fn render(c: &Character, coefs: &[f32]) -> Rgba {
    render_with(c, coefs, &Camera::front_of_face(c, 1.35))
}

fn one_hot(c: &Character, name: &str, w: f32) -> Vec<f32> {
    let mut v = vec![0.0; c.blendshapes.len()];
    v[c.blendshape_index(name).unwrap_or_else(|| panic!("{}: no blendshape {name}", c.name))] = w;
    v
}

/// Pixels where some channel differs by more than `level`.
fn changed(a: &Rgba, b: &Rgba, level: u8) -> usize {
    assert_eq!((a.width, a.height), (b.width, b.height));
    a.data.chunks_exact(4).zip(b.data.chunks_exact(4)).filter(|(p, q)| (0..3).any(|k| p[k].abs_diff(q[k]) > level)).count()
}

fn not_background(img: &Rgba, bg: [u8; 3]) -> usize {
    img.data.chunks_exact(4).filter(|p| p[..3] != bg).count()
}

/// Coefficients for `plain` (blendshapes = morph targets by name) that give the same
/// per-target weights as `coefs` on `grouped`, summed in the library's order.
fn plain_equivalent(plain: &Character, grouped: &Character, coefs: &[f32]) -> Vec<f32> {
    let mut v = vec![0.0f32; plain.blendshapes.len()];
    for (b, c) in grouped.blendshapes.iter().zip(coefs) {
        for bind in &b.binds {
            let name = &grouped.target_names[bind.mesh][bind.target];
            let i = plain.blendshape_index(name).unwrap();
            v[i] += c * bind.weight;
        }
    }
    v
}

fn load_err(path: &Path) -> String {
    let r = std::panic::catch_unwind(|| character::load(path, None).map(|_| ()));
    match r {
        Ok(Ok(())) => panic!("{} loaded, expected an error", path.display()),
        Ok(Err(e)) => {
            eprintln!("{}: {e}", path.display());
            e.to_string()
        }
        Err(_) => panic!("loading {} panicked", path.display()),
    }
}

#[test]
fn samples_load_validate_and_round_trip_through_glb() {
    let dir = common::tmp_dir("chars-roundtrip");
    for path in samples() {
        let c = character::load(&path, None).unwrap();
        c.validate().unwrap();
        assert_eq!(c.blendshapes.len(), advertised_count(&path), "{}", c.name);
        let names = c.topology();
        let unique: std::collections::BTreeSet<&String> = names.iter().collect();
        assert_eq!(unique.len(), names.len(), "{}: duplicate blendshape names", c.name);
        assert!(!c.textures.is_empty(), "{}: the samples are textured", c.name);

        let copy_path = write(&dir, &format!("{}.glb", c.name), &glb_of(&c, None));
        let d = character::load(&copy_path, None).unwrap();
        assert_eq!(d.topology(), names, "{}", c.name);
        assert_eq!(d.blendshapes, c.blendshapes, "{}: binds changed", c.name);
        assert_eq!(d.target_names, c.target_names, "{}", c.name);
        assert_eq!(d.primitives.len(), c.primitives.len());
        for (p, q) in c.primitives.iter().zip(&d.primitives) {
            assert_eq!(p.positions, q.positions, "{}: positions", c.name);
            assert_eq!(p.indices, q.indices, "{}: triangles", c.name);
            assert_eq!(p.uvs, q.uvs, "{}: uvs", c.name);
            assert_eq!(p.targets.len(), q.targets.len());
            for (s, t) in p.targets.iter().zip(&q.targets) {
                assert_eq!(s.vertices, t.vertices, "{}: morph target support", c.name);
                assert_eq!(s.dpos, t.dpos, "{}: morph target offsets", c.name);
            }
        }
        assert_eq!(d.textures.len(), c.textures.len());
        assert_eq!(d.textures[0].rgba, c.textures[0].rgba, "{}: texture", c.name);

        // same pictures at rest and with a few blendshapes on (camera of each file)
        let n = names.len();
        let mut mix = vec![0.0; n];
        for i in (0..n).step_by(7) {
            mix[i] = 0.35 + 0.6 * ((i % 3) as f32 / 2.0);
        }
        for coefs in [vec![0.0; n], one_hot(&c, &names[n / 2], 1.0), mix] {
            let (a, b) = (render(&c, &coefs), render(&d, &coefs));
            assert!(a.data == b.data, "{}: round trip renders {} different pixels", c.name, changed(&a, &b, 0));
        }
    }
}

/// Every blendshape of every sample must visibly move the face: at 1.0, compared with the
/// same pose without it, at least `MIN_FRACTION` of the pixels of a 256x256 render change
/// by more than 8 levels in the front view or with the head turned 30 degrees either way
/// (motions straight towards the camera, like VRoid's `CHK_Spot_Out_*`, only show from
/// the side). The pose is the rest pose, or for a blendshape that shows nothing there
/// the mouth half open (ARKit's `mouthClose` closes an open mouth; on a closed one it can
/// have nothing to do).
///
/// Measured when this was written (0.02% = 13 pixels): weakest over the three views
/// astronaut_vroid113 `EYE_LowerLid_Down_2`, 26 pixels (0.040%); in the front view alone
/// `CHK_Spot_Out_1/4/5` change no pixel by more than 8 levels, and 61 of the 360
/// blendshapes (the local segments of vroid113, dimples, eye looks) stay under 0.3%.
/// Run with --nocapture for the figures.
#[test]
fn every_blendshape_visibly_moves_the_face() {
    const MIN_FRACTION: f64 = 0.0002;
    let views: Vec<RenderOptions> =
        [0.0f32, 30.0, -30.0].iter().map(|&y| RenderOptions { head_rotation: glam::Quat::from_rotation_y(y.to_radians()), ..Default::default() }).collect();
    let mut weakest: Option<(f64, String)> = None;
    let mut weakest_front: Option<(f64, String)> = None;
    let (mut under_03_front, mut total_shapes) = (0, 0);
    let mut failures = Vec::new();
    let mut needed_open_mouth = Vec::new();
    let mut r = Renderer::new();
    for path in samples() {
        let c = character::load(&path, None).unwrap();
        let camera = Camera::front_of_face(&c, 1.35);
        let n = c.blendshapes.len();
        let jaw = c.blendshapes.iter().position(|b| {
            let l = b.name.to_ascii_lowercase();
            l.ends_with("jawopen") || l.ends_with("mouth.open")
        });
        // fraction of pixels that `name` at 1.0 changes on top of `base`, per view
        let mut effect = |base: &[f32], i: usize| -> Vec<f64> {
            let mut with = base.to_vec();
            with[i] = 1.0;
            views
                .iter()
                .map(|o| {
                    let (a, b) = (r.render(&c, base, &camera, o).unwrap(), r.render(&c, &with, &camera, o).unwrap());
                    changed(&a, &b, 8) as f64 / (a.width * a.height) as f64
                })
                .collect()
        };
        for (i, b) in c.blendshapes.iter().enumerate() {
            let label = format!("{} {}", c.name, b.name);
            let per_view = effect(&vec![0.0; n], i);
            let mut best = per_view.iter().copied().fold(0.0, f64::max);
            if best < MIN_FRACTION {
                if let Some(j) = jaw.filter(|&j| j != i) {
                    let mut open = vec![0.0; n];
                    open[j] = 0.5;
                    best = effect(&open, i).into_iter().fold(0.0, f64::max);
                    needed_open_mouth.push(format!("{label}: {:.3}% from rest, {:.3}% with the mouth open", per_view[0] * 100.0, best * 100.0));
                }
            }
            if best < MIN_FRACTION {
                failures.push(format!("{label}: {:.3}% (front {:.3}%)", best * 100.0, per_view[0] * 100.0));
            }
            if weakest.as_ref().is_none_or(|w| best < w.0) {
                weakest = Some((best, label.clone()));
            }
            if weakest_front.as_ref().is_none_or(|w| per_view[0] < w.0) {
                weakest_front = Some((per_view[0], label));
            }
            under_03_front += (per_view[0] < 0.003) as usize;
            total_shapes += 1;
        }
    }
    let (f, which) = weakest.unwrap();
    let (ff, which_f) = weakest_front.unwrap();
    eprintln!("weakest blendshape over front and +-30 deg: {which}: {:.3}% of pixels change by > 8 levels", f * 100.0);
    eprintln!("weakest in the front view from rest: {which_f}: {:.3}%; {under_03_front} of {total_shapes} under 0.3% in the front view", ff * 100.0);
    eprintln!("shown only with the mouth open: {needed_open_mouth:?}");
    assert!(failures.is_empty(), "blendshapes that barely move the face: {failures:?}");
}

/// No blendshape throws geometry out of the face: at 1.0 no vertex of any primitive moves
/// by more than `MAX_FRACTION` of the face's size (the box of the vertices blendshapes
/// move). This caught a sample whose mouth interior spiked up through the forehead
/// (pressed lips in the photo; `character make` now refuses such photos).
#[test]
fn no_blendshape_throws_vertices_out_of_the_face() {
    const MAX_FRACTION: f32 = 0.6;
    let mut failures = Vec::new();
    let mut largest = (0.0f32, String::new());
    for path in samples() {
        let c = character::load(&path, None).unwrap();
        let (lo, hi) = c.face_bounds();
        let size = (hi - lo).truncate().max_element();
        for b in &c.blendshapes {
            let posed = c.pose(&one_hot(&c, &b.name, 1.0)).unwrap();
            for (k, (moved, p)) in posed.iter().zip(&c.primitives).enumerate() {
                let m = moved.positions.iter().zip(&p.positions).map(|(a, b)| a.distance(*b)).fold(0.0f32, f32::max) / size;
                if m > largest.0 {
                    largest = (m, format!("{} {} (primitive {k})", c.name, b.name));
                }
                if m > MAX_FRACTION {
                    failures.push(format!("{} {} moves a vertex of primitive {k} by {m:.2} x the face size", c.name, b.name));
                }
            }
        }
    }
    eprintln!("largest displacement: {} at {:.3} x the face size", largest.1, largest.0);
    assert!(failures.is_empty(), "{failures:?}");
}

#[test]
fn a_gltf_made_elsewhere_loads_renders_and_morphs() {
    if !common::models() {
        return;
    }
    let foreign = foreign_characters();
    assert!(!foreign.is_empty(), "no foreign characters in the samples manifest");
    for (path, targets) in foreign {
        let c = character::load(&path, None).unwrap();
        // no extras.targetNames in these files: the targets get index names
        let expected: Vec<String> = (0..targets).map(|i| format!("morph_{i}")).collect();
        assert_eq!(c.topology(), expected, "{}", path.display());
        let o = RenderOptions::default();
        let rest = render(&c, &vec![0.0; targets]);
        let covered = not_background(&rest, o.background);
        assert!(covered > rest.data.len() / 4 / 10, "{}: only {covered} pixels are not background", c.name);
        for name in &expected {
            let img = render(&c, &one_hot(&c, name, 1.0));
            let n = changed(&rest, &img, 8);
            eprintln!("{} {name}: {n} pixels change", c.name);
            assert!(n > 200, "{} {name}: the morph target changes only {n} pixels", c.name);
        }
    }
}

#[test]
fn the_morph_cube_moves_where_its_file_says() {
    if !common::models() {
        return;
    }
    // AnimatedMorphCube: node scale 100 and a rotation; target 0 ("thin") moves four
    // vertices by up to 0.0189 in mesh space, i.e. ~1.89 world units after the node.
    let (path, _) = foreign_characters().into_iter().find(|(p, _)| p.ends_with("AnimatedMorphCube.gltf")).expect("AnimatedMorphCube");
    let c = character::load(&path, None).unwrap();
    let (lo, hi) = c.bounds();
    assert!((hi - lo).abs_diff_eq(glam::Vec3::splat(2.0), 1e-3), "cube of side 2 in world units, got {lo} {hi}");
    let posed = c.pose(&[1.0, 0.0]).unwrap();
    let moved = posed[0].positions.iter().zip(&c.primitives[0].positions).map(|(a, b)| a.distance(*b)).fold(0.0f32, f32::max);
    assert!((moved - 1.893).abs() < 0.01, "largest displacement {moved}");
}

fn vrm_source() -> (Character, usize, usize, usize, usize, usize, usize) {
    let c = character::load(&sample("astronaut_arkit52"), None).unwrap();
    let k = |n: &str| c.target_names[0].iter().position(|x| x == n).unwrap();
    let ks = (k("mouthSmileLeft"), k("mouthSmileRight"), k("jawOpen"), k("eyeBlinkLeft"), k("eyeBlinkRight"), k("noseSneerLeft"));
    (c, ks.0, ks.1, ks.2, ks.3, ks.4, ks.5)
}

#[test]
fn vrm0_blend_shape_groups_become_the_topology() {
    let (plain, sl, sr, jaw, bl, _br, _ns) = vrm_source();
    let ext = json!({"VRM": {"blendShapeMaster": {"blendShapeGroups": [
        {"name": "Joy", "presetName": "joy", "binds": [{"mesh": 0, "index": sl, "weight": 100}, {"mesh": 0, "index": sr, "weight": 100}, {"mesh": 0, "index": jaw, "weight": 30}]},
        {"name": "", "presetName": "a", "binds": [{"mesh": 0, "index": jaw, "weight": 60}]},
        {"name": "Blink_L", "presetName": "blink_l", "binds": [{"mesh": 0, "index": bl}]},
        {"name": "Neutral", "presetName": "neutral", "binds": []}
    ]}}});
    // a VRM 0.x model faces -Z: write the source turned that way; loading turns it back
    let mut facing_back = plain.clone();
    let turn = |v: &mut glam::Vec3| *v = glam::Vec3::new(-v.x, v.y, -v.z);
    for p in &mut facing_back.primitives {
        p.positions.iter_mut().chain(p.normals.iter_mut()).for_each(turn);
        for t in &mut p.targets {
            t.dpos.iter_mut().chain(t.dnorm.iter_mut()).for_each(turn);
        }
    }
    let dir = common::tmp_dir("chars-vrm0");
    let path = write(&dir, "vrm0.vrm", &glb_of(&facing_back, Some(ext)));
    let c = character::load(&path, None).unwrap();
    // groups without binds have nothing to animate; an empty name falls back to the preset
    assert_eq!(c.topology(), ["Joy", "a", "Blink_L"]);
    let weights: Vec<Vec<(usize, f32)>> = c.blendshapes.iter().map(|b| b.binds.iter().map(|x| (x.target, x.weight)).collect()).collect();
    assert_eq!(weights, vec![vec![(sl, 1.0), (sr, 1.0), (jaw, 0.3)], vec![(jaw, 0.6)], vec![(bl, 1.0)]]);
    assert!(c.blendshapes.iter().all(|b| b.binds.iter().all(|x| x.mesh == 0)));

    let camera = Camera::front_of_face(&plain, 1.35);
    for coefs in [vec![1.0, 0.0, 0.0], vec![0.0, 1.0, 0.0], vec![0.0, 0.0, 1.0], vec![0.5, 1.0, 0.25]] {
        let a = render_with(&c, &coefs, &camera);
        let b = render_with(&plain, &plain_equivalent(&plain, &c, &coefs), &camera);
        assert!(a.data == b.data, "VRM0 {coefs:?}: {} pixels differ from the bound morph targets", changed(&a, &b, 0));
    }
    assert!(changed(&render_with(&c, &[1.0, 0.0, 0.0], &camera), &render_with(&c, &[0.0; 3], &camera), 8) > 200);
}

#[test]
fn vrm1_expressions_become_the_topology() {
    let (plain, sl, sr, jaw, bl, br, ns) = vrm_source();
    let bind = |i: usize, w: f64| json!({"node": 0, "index": i, "weight": w});
    let ext = json!({"VRMC_vrm": {"specVersion": "1.0", "expressions": {
        "preset": {
            "happy": {"morphTargetBinds": [bind(sl, 1.0), bind(sr, 1.0)]},
            "blink": {"morphTargetBinds": [bind(bl, 1.0), bind(br, 1.0)]},
            "aa": {"morphTargetBinds": [bind(jaw, 0.7)]},
            "neutral": {}
        },
        "custom": {"sneer": {"morphTargetBinds": [bind(ns, 0.5), bind(jaw, 0.1)]}}
    }}});
    let dir = common::tmp_dir("chars-vrm1");
    let path = write(&dir, "vrm1.vrm", &glb_of(&plain, Some(ext)));
    let c = character::load(&path, None).unwrap();
    // presets first, then custom expressions, each in file order; unbound ones dropped
    assert_eq!(c.topology(), ["happy", "blink", "aa", "sneer"]);
    let binds = |n: &str| c.blendshapes[c.blendshape_index(n).unwrap()].binds.iter().map(|x| (x.mesh, x.target, x.weight)).collect::<Vec<_>>();
    assert_eq!(binds("happy"), [(0, sl, 1.0), (0, sr, 1.0)]);
    assert_eq!(binds("blink"), [(0, bl, 1.0), (0, br, 1.0)]);
    assert_eq!(binds("aa"), [(0, jaw, 0.7)]);
    assert_eq!(binds("sneer"), [(0, ns, 0.5), (0, jaw, 0.1)]);

    let camera = Camera::front_of_face(&plain, 1.35);
    let n = c.blendshapes.len();
    let mut cases: Vec<Vec<f32>> = (0..n).map(|i| (0..n).map(|j| if i == j { 1.0 } else { 0.0 }).collect()).collect();
    cases.push(vec![0.4; n]);
    for coefs in cases {
        let a = render_with(&c, &coefs, &camera);
        let b = render_with(&plain, &plain_equivalent(&plain, &c, &coefs), &camera);
        assert!(a.data == b.data, "VRM1 {coefs:?}: {} pixels differ from the bound morph targets", changed(&a, &b, 0));
    }
}

#[test]
fn vrm_binds_to_missing_morph_targets_are_errors() {
    let (plain, ..) = vrm_source();
    let dir = common::tmp_dir("chars-vrm-bad");
    let ext0 = json!({"VRM": {"blendShapeMaster": {"blendShapeGroups": [{"name": "Joy", "binds": [{"mesh": 0, "index": 999, "weight": 100}]}]}}});
    let e = load_err(&write(&dir, "bad0.vrm", &glb_of(&plain, Some(ext0))));
    assert!(e.contains("Joy") && e.contains("does not exist"), "{e}");
    let ext1 = json!({"VRMC_vrm": {"specVersion": "1.0", "expressions": {"preset": {"happy": {"morphTargetBinds": [{"node": 0, "index": 999, "weight": 1.0}]}}}}});
    let e = load_err(&write(&dir, "bad1.vrm", &glb_of(&plain, Some(ext1))));
    assert!(e.contains("happy") && e.contains("does not exist"), "{e}");
}

#[test]
fn a_topology_file_renames_and_groups_morph_targets() {
    let path = sample("astronaut_arkit52");
    let plain = character::load(&path, None).unwrap();
    let dir = common::tmp_dir("chars-topology");
    let topo = json!({"format_version": 1, "blendshapes": [
        {"name": "smile", "targets": [["mouthSmileLeft", 1.0], ["mouthSmileRight", 1.0]]},
        {"name": "open", "targets": [["jawOpen", 0.5]]},
        {"name": "wink", "targets": [["eyeBlinkLeft", 1.0], ["mouthSmileLeft", 0.25]]}
    ]});
    let tp = write(&dir, "topology.json", topo.to_string().as_bytes());
    assert_eq!(TopologyFile::load(&tp).unwrap().blendshapes.len(), 3);
    let c = character::load(&path, Some(&tp)).unwrap();
    assert_eq!(c.topology(), ["smile", "open", "wink"]);
    let k = |n: &str| plain.target_names[0].iter().position(|x| x == n).unwrap();
    assert_eq!(c.blendshapes[1].binds, vec![character::Bind { mesh: 0, target: k("jawOpen"), weight: 0.5 }]);
    let camera = Camera::front_of_face(&plain, 1.35);
    for coefs in [vec![1.0, 0.0, 0.0], vec![0.0, 1.0, 0.0], vec![0.3, 0.9, 1.0]] {
        let a = render_with(&c, &coefs, &camera);
        let b = render_with(&plain, &plain_equivalent(&plain, &c, &coefs), &camera);
        assert!(a.data == b.data, "topology {coefs:?}: {} pixels differ", changed(&a, &b, 0));
    }

    let missing = json!({"format_version": 1, "blendshapes": [
        {"name": "smile", "targets": [["mouthSmileLeft", 1.0]]},
        {"name": "grin", "targets": [["mouthGrinWide", 1.0]]}
    ]});
    let mp = write(&dir, "missing.json", missing.to_string().as_bytes());
    let e = character::load(&path, Some(&mp)).unwrap_err().to_string();
    assert!(e.contains("mouthGrinWide") && e.contains("grin"), "error should name the group and the target: {e}");
    let v2 = write(&dir, "v2.json", json!({"format_version": 2, "blendshapes": []}).to_string().as_bytes());
    let e = character::load(&path, Some(&v2)).unwrap_err().to_string();
    assert!(e.contains("format_version 2"), "{e}");
    let broken = write(&dir, "broken.json", b"{\"format_version\": 1, \"blendshapes\": [");
    let e = character::load(&path, Some(&broken)).unwrap_err().to_string();
    assert!(e.contains("broken.json"), "{e}");
}

/// A minimal glTF (one triangle, one morph target) with an external .bin, where the
/// target's accessors can have other lengths than the mesh: files other tools write
/// can be wrong in ways the `gltf` crate does not check.
fn triangle_gltf(dir: &Path, name: &str, target_pos_count: usize, target_normal_count: Option<usize>) -> PathBuf {
    let mut bin: Vec<u8> = Vec::new();
    let mut views = Vec::new();
    let mut accessors = Vec::new();
    let mut add = |values: &[f32], bin: &mut Vec<u8>, minmax: bool| {
        let off = bin.len();
        bin.extend(values.iter().flat_map(|f| f.to_le_bytes()));
        views.push(json!({"buffer": 0, "byteOffset": off, "byteLength": values.len() * 4}));
        let mut a = json!({"bufferView": views.len() - 1, "componentType": 5126, "count": values.len() / 3, "type": "VEC3"});
        if minmax {
            a["min"] = json!([0.0, 0.0, 0.0]);
            a["max"] = json!([1.0, 1.0, 0.0]);
        }
        accessors.push(a);
        accessors.len() - 1
    };
    let pos = add(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0], &mut bin, true);
    let tp: Vec<f32> = (0..target_pos_count).flat_map(|i| [0.0, 0.0, 0.1 * (i + 1) as f32]).collect();
    let tpa = add(&tp, &mut bin, false);
    let mut target = json!({"POSITION": tpa});
    if let Some(nc) = target_normal_count {
        let tn: Vec<f32> = (0..nc).flat_map(|_| [0.0, 0.1, 0.0]).collect();
        target["NORMAL"] = json!(add(&tn, &mut bin, false));
    }
    let doc = json!({
        "asset": {"version": "2.0", "generator": "byoc tests"},
        "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": pos}, "targets": [target]}]}],
        "accessors": accessors, "bufferViews": views,
        "buffers": [{"uri": format!("{name}.bin"), "byteLength": bin.len()}]
    });
    std::fs::write(dir.join(format!("{name}.bin")), &bin).unwrap();
    write(dir, &format!("{name}.gltf"), doc.to_string().as_bytes())
}

#[test]
fn bad_files_are_clear_errors_never_panics() {
    let dir = common::tmp_dir("chars-bad");
    let good = std::fs::read(sample("astronaut_simple25")).unwrap();

    let e = load_err(&write(&dir, "notes.glb", b"these are my notes, not a model\n"));
    assert!(e.contains("notes.glb") && e.contains("not a readable glTF"), "{e}");
    let e = load_err(&dir.join("missing.glb"));
    assert!(e.contains("missing.glb"), "{e}");
    let e = load_err(&write(&dir, "empty.glb", b""));
    assert!(e.contains("empty.glb") && e.contains("not a readable glTF"), "{e}");
    for cut in [4, 12, 20, 100, good.len() / 3, good.len() / 2, good.len() - 1] {
        let name = format!("truncated_{cut}.glb");
        let e = load_err(&write(&dir, &name, &good[..cut]));
        assert!(e.contains(&name), "truncated at {cut}: {e}");
    }

    // a mesh without morph targets: nothing to animate
    let mut c = character::load(&sample("astronaut_simple25"), None).unwrap();
    for p in &mut c.primitives {
        p.targets.clear();
    }
    c.target_names = vec![Vec::new(); c.target_names.len()];
    c.blendshapes.clear();
    let e = load_err(&write(&dir, "static.glb", &glb_of(&c, None)));
    assert!(e.contains("no blendshapes"), "{e}");

    // triangles pointing past the vertices
    let mut c = character::load(&sample("astronaut_simple25"), None).unwrap();
    let n = c.primitives[0].positions.len() as u32;
    c.primitives[0].indices[5] = n + 10;
    let e = load_err(&write(&dir, "bad_index.glb", &glb_of(&c, None)));
    assert!(e.contains("index out of range"), "{e}");

    // a JSON glTF whose .bin is missing or short
    let ok = triangle_gltf(&dir, "triangle", 3, Some(3));
    let t = character::load(&ok, None).unwrap();
    assert_eq!(t.topology(), ["morph_0"]);
    std::fs::write(dir.join("triangle.bin"), [0u8; 10]).unwrap();
    let e = load_err(&ok);
    assert!(e.contains("triangle.gltf"), "{e}");
    std::fs::remove_file(dir.join("triangle.bin")).unwrap();
    let e = load_err(&ok);
    // the .gltf is there: the message must not claim it is missing
    assert!(e.contains("triangle.gltf") && e.contains("refers to is missing"), "{e}");

    // morph targets with more (or fewer) offsets than the mesh has vertices
    for (name, pc, nc) in [("short_normals", 3, Some(2)), ("long_target", 4, Some(4)), ("short_target", 2, None)] {
        let p = triangle_gltf(&dir, name, pc, nc);
        let e = load_err(&p);
        assert!(e.contains(&format!("{name}.gltf")) && e.contains("morph target"), "{name}: {e}");
    }
}

fn cli() -> Command {
    let mut c = Command::new(common::byoc_bin());
    c.env("BYOC_HOME", common::home());
    c
}

#[test]
fn render_cli_writes_the_library_picture() {
    if !common::models() {
        return;
    }
    let dir = common::tmp_dir("chars-cli");
    let character = sample("astronaut_arkit52");
    let run = |out: &Path, weights: &str| {
        cli().args(["render", "--size", "160", "--weights", weights, "--pose", "10,-5,3", "--character"]).arg(&character).arg("--out").arg(out).output().unwrap()
    };
    let (a, b) = (dir.join("a.png"), dir.join("b.png"));
    let weights = r#"{"jawOpen": 0.8, "eyeBlinkLeft": 1.0}"#;
    for p in [&a, &b] {
        let out = run(p, weights);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    }
    let (ba, bb) = (std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    assert!(ba == bb, "two renders of the same input differ");

    // the PNG is the library's render of the same weights and pose
    let img = image::open(&a).unwrap().to_rgba8();
    let c = character::load(&character, None).unwrap();
    let mut coefs = one_hot(&c, "jawOpen", 0.8);
    coefs[c.blendshape_index("eyeBlinkLeft").unwrap()] = 1.0;
    let o = RenderOptions {
        width: 160,
        height: 160,
        head_rotation: glam::Quat::from_euler(glam::EulerRot::YXZ, 10f32.to_radians(), (-5f32).to_radians(), 3f32.to_radians()),
        ..Default::default()
    };
    let lib = Renderer::new().render(&c, &coefs, &Camera::front_of_face(&c, 1.35), &o).unwrap();
    assert_eq!((img.width(), img.height()), (160, 160));
    assert!(img.as_raw() == &lib.data, "CLI picture differs from the library's");
    let rest = Renderer::new().render(&c, &vec![0.0; c.blendshapes.len()], &Camera::front_of_face(&c, 1.35), &o).unwrap();
    assert!(changed(&lib, &rest, 8) > 100, "the weights did nothing");

    // names as another tool spells them find the same blendshapes
    let spelled = dir.join("spelled.png");
    let out = run(&spelled, r#"{"jawopen": 0.8, "eyeBlink_L": 1.0}"#);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(std::fs::read(&spelled).unwrap() == ba, "the same weights spelled another way draw another picture");

    let out = run(&dir.join("c.png"), r#"{"jawOpen": 0.5, "mouthGrinWide": 1.0}"#);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("mouthGrinWide"), "error should name the unknown blendshape: {err}");
    assert!(!dir.join("c.png").exists(), "no picture on error");
    let out = run(&dir.join("d.png"), "{jawOpen: 1}");
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("--weights"));
}

/// A name finds its blendshape exactly, else under the binding's normalisation when only one
/// blendshape matches that way; two that normalise alike find neither.
#[test]
fn a_blendshape_is_found_by_its_name_or_the_one_spelled_alike() {
    let mut c = character::load(&sample("astronaut_arkit52"), None).unwrap();
    let (smile, smile_r) = (c.blendshape_index("mouthSmileLeft").unwrap(), c.blendshape_index("mouthSmileRight").unwrap());
    c.blendshapes[smile].name = "mouthSmile_L".into();
    assert_eq!(c.blendshape_named("mouthSmileLeft"), Some(smile));
    assert_eq!(c.blendshape_named("mouthSmile_L"), Some(smile));
    assert_eq!(c.blendshape_named("mouthSmileRight"), Some(smile_r));
    assert_eq!(c.blendshape_named("mouthGrinWide"), None);
    c.blendshapes[smile_r].name = "MOUTH_SMILE_LEFT".into();
    assert_eq!(c.blendshape_named("mouthSmileLeft"), None, "two blendshapes spelled alike: neither is guessed");
    assert_eq!(c.blendshape_named("MOUTH_SMILE_LEFT"), Some(smile_r), "an exact name still wins");
}

/// A GLB from JSON and one binary chunk.
fn glb(doc: &Value, bin: &[u8]) -> Vec<u8> {
    let mut json = doc.to_string().into_bytes();
    while json.len() % 4 != 0 {
        json.push(b' ');
    }
    let mut bin = bin.to_vec();
    while bin.len() % 4 != 0 {
        bin.push(0);
    }
    let mut out = Vec::new();
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&((12 + 8 + json.len() + 8 + bin.len()) as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    out
}

/// A unit quad as gltfpack writes one: integer UVs (0..4096, KHR_mesh_quantization)
/// whose dequantisation is the base colour texture's KHR_texture_transform, here also
/// picking the top-right (green) quadrant of a KTX2 (ETC1S) texture of four colours; a
/// node scaled by 0.01 and a morph target that turns the normals.
fn ktx2_quad_glb(ktx2: &[u8]) -> Vec<u8> {
    let mut bin: Vec<u8> = Vec::new();
    let mut views = Vec::new();
    let mut view = |bytes: &[u8], bin: &mut Vec<u8>| {
        while bin.len() % 4 != 0 {
            bin.push(0);
        }
        views.push(json!({"buffer": 0, "byteOffset": bin.len(), "byteLength": bytes.len()}));
        bin.extend_from_slice(bytes);
        views.len() - 1
    };
    let f32s = |v: &[f32]| v.iter().flat_map(|f| f.to_le_bytes()).collect::<Vec<u8>>();
    let pos = view(&f32s(&[-50.0, -50.0, 0.0, 50.0, -50.0, 0.0, -50.0, 50.0, 0.0, 50.0, 50.0, 0.0]), &mut bin);
    let nrm = view(&f32s(&[0.0, 0.0, 1.0].repeat(4)), &mut bin);
    // (u, v) per vertex: v down, so the top edge (y = 50) has v = 0
    let uv = view(&[0u16, 4096, 4096, 4096, 0, 0, 4096, 0].iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>(), &mut bin);
    let idx = view(&[0u16, 1, 2, 2, 1, 3].iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>(), &mut bin);
    let dpos = view(&f32s(&[0.0, 0.0, 10.0].repeat(4)), &mut bin);
    let dnrm = view(&f32s(&[0.0, 0.5, 0.0].repeat(4)), &mut bin);
    let image = view(ktx2, &mut bin);
    let vec3 = |v: usize| json!({"bufferView": v, "componentType": 5126, "count": 4, "type": "VEC3"});
    let doc = json!({
        "asset": {"version": "2.0", "generator": "byoc tests"},
        "extensionsUsed": ["KHR_mesh_quantization", "KHR_texture_basisu", "KHR_texture_transform"],
        "extensionsRequired": ["KHR_mesh_quantization", "KHR_texture_basisu", "KHR_texture_transform"],
        "scene": 0, "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0, "scale": [0.01, 0.01, 0.01]}],
        "meshes": [{"primitives": [{
            "attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "indices": 3, "material": 0,
            "targets": [{"POSITION": 4, "NORMAL": 5}]
        }], "extras": {"targetNames": ["push"]}}],
        "materials": [{"pbrMetallicRoughness": {"metallicFactor": 0.0, "baseColorTexture": {"index": 0, "extensions": {
            "KHR_texture_transform": {"offset": [0.5, 0.0], "scale": [0.5 / 4096.0, 0.5 / 4096.0]}
        }}}}],
        "textures": [{"extensions": {"KHR_texture_basisu": {"source": 0}}}],
        "images": [{"bufferView": image, "mimeType": "image/ktx2"}],
        "accessors": [
            {"bufferView": pos, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-50.0, -50.0, 0.0], "max": [50.0, 50.0, 0.0]},
            vec3(nrm),
            {"bufferView": uv, "componentType": 5123, "count": 4, "type": "VEC2"},
            {"bufferView": idx, "componentType": 5123, "count": 6, "type": "SCALAR"},
            vec3(dpos), vec3(dnrm)
        ],
        "bufferViews": views,
        "buffers": [{"byteLength": bin.len()}]
    });
    glb(&doc, &bin)
}

const QUADRANTS_ETC1S: &[u8] = include_bytes!("data/ktx2/quadrants_etc1s.ktx2");

#[test]
fn ktx2_textures_and_texture_transforms_are_applied() {
    let dir = common::tmp_dir("chars-ktx2");
    let c = character::load(&write(&dir, "quad.glb", &ktx2_quad_glb(QUADRANTS_ETC1S)), None).unwrap();
    assert_eq!(c.textures.len(), 1, "the KTX2 texture is decoded");
    assert_eq!((c.textures[0].width, c.textures[0].height), (16, 16));
    let p = &c.primitives[0];
    // dequantised and moved into the top-right quadrant by the transform
    let near = |a: glam::Vec2, b: [f32; 2]| (a - glam::Vec2::from(b)).length() < 1e-5;
    assert!(near(p.uvs[0], [0.5, 0.5]) && near(p.uvs[1], [1.0, 0.5]) && near(p.uvs[2], [0.5, 0.0]) && near(p.uvs[3], [1.0, 0.0]), "{:?}", p.uvs);
    // a scaled node keeps unit normals, and the morph normal offset keeps its size
    assert!((p.normals[0] - glam::Vec3::Z).length() < 1e-5, "{:?}", p.normals[0]);
    assert!((p.targets[0].dnorm[0] - glam::Vec3::new(0.0, 0.5, 0.0)).length() < 1e-4, "{:?}", p.targets[0].dnorm[0]);
    // drawn green all over (the quadrant the transform picks), at rest and morphed
    for w in [0.0, 1.0] {
        let img = render_with(&c, &[w], &Camera::front_of_face(&c, 1.2));
        let i = ((img.height / 2 * img.width + img.width / 2) * 4) as usize;
        let [r, g, b] = [img.data[i], img.data[i + 1], img.data[i + 2]];
        assert!(g as u32 > 2 * r as u32 && g as u32 > 2 * b as u32 && g > 60, "weight {w}: centre pixel {r} {g} {b} is not the green quadrant");
    }

    // damaged KTX2 data: a clear error naming the extension and the way out, no panic
    let half = &QUADRANTS_ETC1S[..QUADRANTS_ETC1S.len() / 2];
    for (name, bytes) in [("cut_ktx2.glb", half.to_vec()), ("junk_ktx2.glb", b"not a texture".to_vec())] {
        let e = load_err(&write(&dir, name, &ktx2_quad_glb(&bytes)));
        assert!(e.contains(name) && e.contains("KHR_texture_basisu") && e.contains("ktxdecompress"), "{name}: {e}");
    }
}

/// three.js's facecap head (EXT_meshopt_compression, KHR_mesh_quantization,
/// KHR_texture_basisu, KHR_texture_transform; 52 ARKit morph targets named like
/// `eyeBlink_L`). Not ours to commit: provisioning puts it in the samples when it can.
#[test]
fn the_compressed_facecap_head_loads_textured_with_its_52_arkit_shapes() {
    if !common::models() {
        return;
    }
    let path = common::home().join("samples/performance/facecap.glb");
    if !path.is_file() {
        eprintln!("note: {} is absent; skipping the facecap test", path.display());
        return;
    }
    let c = character::load_with(&path, Some(&character::TopologyChoice::Arkit)).unwrap();
    assert_eq!(c.blendshapes.len(), 52, "{:?}", c.topology());
    assert!(c.blendshape_index("eyeBlink_L").is_some());
    assert_eq!(c.textures.len(), 1, "its KTX2 texture is decoded");
    for p in &c.primitives {
        assert!(p.uvs.iter().all(|uv| uv.x > -0.01 && uv.x < 1.01 && uv.y > -0.01 && uv.y < 1.01), "dequantised UVs lie in the texture");
    }
    // the face region of a front view: textured (compared with the same head without
    // its texture, drawn in its shading alone), and a face the base model reads
    let camera = Camera::front_of_face(&c, 1.35);
    let img = render_with(&c, &vec![0.0; 52], &camera);
    let mut bare = c.clone();
    bare.materials.iter_mut().for_each(|m| m.texture = None);
    let flat = render_with(&bare, &vec![0.0; 52], &camera);
    // where both renders hit the head, textured / untextured is the texel seen there
    // (the shading cancels): it must vary (brows, lips, cheeks) and not be white
    let (w, h) = (img.width as usize, img.height as usize);
    let mut texels: Vec<[f64; 3]> = Vec::new();
    for y in h * 3 / 10..h * 7 / 10 {
        for x in w * 3 / 10..w * 7 / 10 {
            let i = (y * w + x) * 4;
            if (0..3).all(|ch| flat.data[i + ch] > 40) {
                texels.push([0, 1, 2].map(|ch| img.data[i + ch] as f64 / flat.data[i + ch] as f64));
            }
        }
    }
    assert!(texels.len() > w * h / 8, "the head fills the middle of the picture");
    let n = texels.len() as f64;
    let mean = [0, 1, 2].map(|ch| texels.iter().map(|t| t[ch]).sum::<f64>() / n);
    let spread = (texels.iter().map(|t| (t[0] - mean[0]).powi(2)).sum::<f64>() / n).sqrt();
    eprintln!("facecap face region: texels seen {mean:.2?} (of white), spread {spread:.3}");
    assert!(mean.iter().all(|m| *m < 0.9), "the face is not textured: {mean:?} of the untextured render");
    assert!(spread > 0.03, "the face texture is flat: spread {spread:.3}");
    let faces = byoc_core::face::tracker::FaceTracker::open(Some(&common::home()), Default::default()).unwrap().process(&img.frame()).unwrap();
    assert!(faces.first().is_some_and(|f| f.score > 0.9), "the base model reads the face: {:?}", faces.first().map(|f| f.score));
}

/// A one-triangle GLB facing +Z (counter-clockwise seen from the front) with a morph
/// target, its winding reversed when `reversed`, its node mirrored in x when `mirrored`.
fn facing_triangle_glb(double_sided: bool, reversed: bool, mirrored: bool) -> Vec<u8> {
    let positions: [f32; 9] = [-1.0, -1.0, 0.0, 1.0, -1.0, 0.0, 0.0, 1.0, 0.0];
    let offsets: [f32; 9] = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.2, 0.0];
    let indices: [u16; 3] = if reversed { [0, 2, 1] } else { [0, 1, 2] };
    let mut bin: Vec<u8> = positions.iter().chain(&offsets).flat_map(|f| f.to_le_bytes()).collect();
    bin.extend(indices.iter().flat_map(|i| i.to_le_bytes()));
    let mut node = json!({"mesh": 0});
    if mirrored {
        node["scale"] = json!([-1.0, 1.0, 1.0]);
    }
    let doc = json!({
        "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [node],
        "materials": [{"doubleSided": double_sided, "pbrMetallicRoughness": {"baseColorFactor": [1.0, 1.0, 1.0, 1.0]}}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 2, "material": 0, "targets": [{"POSITION": 1}]}], "extras": {"targetNames": ["up"]}}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [-1.0, -1.0, 0.0], "max": [1.0, 1.0, 0.0]},
            {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5123, "count": 3, "type": "SCALAR"}
        ],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 36}, {"buffer": 0, "byteOffset": 72, "byteLength": 6}],
        "buffers": [{"byteLength": 78}]
    });
    glb(&doc, &bin)
}

#[test]
fn single_sided_triangles_are_drawn_from_the_front_only_and_mirroring_keeps_their_front() {
    let dir = common::tmp_dir("chars-culling");
    let bg = RenderOptions::default().background;
    let drawn = |double_sided: bool, reversed: bool, mirrored: bool| {
        let name = format!("t{}{}{}.glb", double_sided as u8, reversed as u8, mirrored as u8);
        let c = character::load(&write(&dir, &name, &facing_triangle_glb(double_sided, reversed, mirrored)), None).unwrap();
        not_background(&render(&c, &[0.0]), bg)
    };
    let front = drawn(false, false, false);
    assert!(front > 1000, "a single-sided triangle facing the camera is drawn: {front} pixels");
    assert_eq!(drawn(false, true, false), 0, "a single-sided triangle facing away is culled");
    assert_eq!(drawn(true, true, false), front, "a double-sided one facing away is drawn");
    // a negative-determinant node turns the winding: the file's front stays the front
    let mirrored = drawn(false, false, true);
    assert!(mirrored.abs_diff(front) * 100 < front, "mirrored, facing the camera: {mirrored} pixels, {front} unmirrored");
    assert_eq!(drawn(false, true, true), 0, "mirrored, facing away");
}

/// A scissor with no pixel in the picture is refused, not a panic; one reaching past the
/// picture is cut to it.
#[test]
fn an_empty_or_inverted_scissor_is_an_error() {
    let c = character::load(&common::sample_character("astronaut_arkit52"), None).unwrap();
    let camera = Camera::front_of_face(&c, 1.35);
    let coefs = vec![0.0; c.blendshapes.len()];
    let mut r = Renderer::new();
    for bad in [[200, 0, 100, 50], [0, 0, 0, 256], [10, 10, 200, 10], [300, 300, 400, 400]] {
        let o = RenderOptions { scissor: Some(bad), ..Default::default() };
        let e = r.render(&c, &coefs, &camera, &o).expect_err(&format!("{bad:?}"));
        assert!(e.to_string().contains("scissor"), "{e}");
    }
    let o = RenderOptions { scissor: Some([250, 250, 9999, 9999]), ..Default::default() };
    assert_eq!(r.render(&c, &coefs, &camera, &o).unwrap().width, 256);
}

/// A camera's look (tone curve, noise, blur) changes the picture the same way every time,
/// and the same way in a scissored region as in the whole picture (where a blur reads only
/// the region, one pixel in from its edge); a neutral look is no change.
#[test]
fn a_cameras_look_is_repeatable_and_the_same_in_any_region() {
    let c = character::load(&common::sample_character("astronaut_arkit52"), None).unwrap();
    let camera = Camera::front_of_face(&c, 1.35);
    let coefs = vec![0.0; c.blendshapes.len()];
    let mut r = Renderer::new();
    let mut draw = |look: Option<Look>, scissor: Option<[u32; 4]>| r.render(&c, &coefs, &camera, &RenderOptions { look, scissor, ..Default::default() }).unwrap().data;
    let plain = draw(None, None);
    let neutral = Look { gamma: 1.0, contrast: 1.0, brightness: 0.0, noise: 0.0, blur: false, seed: 3 };
    assert!(draw(Some(neutral), None) == plain, "a neutral look changes nothing");
    let brighter = Look { gamma: 0.8, contrast: 1.2, brightness: 0.05, noise: 4.0, blur: false, seed: 3 };
    let once = draw(Some(brighter), None);
    assert!(draw(Some(brighter), None) == once, "the same look, the same picture");
    assert!(draw(Some(Look { seed: 4, ..brighter }), None) != once, "another seed, other noise");
    let mean = |d: &[u8]| d.chunks(4).map(|p| p[..3].iter().map(|&v| v as f64).sum::<f64>()).sum::<f64>() / (d.len() / 4 * 3) as f64;
    assert!(mean(&once) > mean(&plain) + 5.0, "brighter: {} against {}", mean(&once), mean(&plain));
    let [x0, y0, x1, y1] = [60usize, 50, 190, 200];
    let region = Some([x0 as u32, y0 as u32, x1 as u32, y1 as u32]);
    for look in [brighter, Look { blur: true, ..brighter }] {
        let (whole, part) = (draw(Some(look), None), draw(Some(look), region));
        let edge = usize::from(look.blur);
        for y in y0 + edge..y1 - edge {
            for x in x0 + edge..x1 - edge {
                let i = (y * 256 + x) * 4;
                assert_eq!(part[i..i + 4], whole[i..i + 4], "pixel ({x}, {y}), blur {}", look.blur);
            }
        }
    }
}
