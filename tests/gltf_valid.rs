//! The .glb files we write pass the Khronos glTF validator (pinned in
//! tools/gltf-validator, installed by `make test`): the sample characters, and animated
//! copies of a sample, of a foreign file, of a skinned VRM 0.x character and of a
//! compressed skinned VRoid export from `../shared/characters/`.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use byoc_core::synth::character;
use byoc_core::anim::clip::{Clip, ClipSettings, Estimate};
use byoc_core::anim::export;
use glam::Quat;

fn modules() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(".cache/node/node_modules")
}

/// The pinned validator (`make tools` installs it with node).
fn validator() -> bool {
    common::provided("the glTF validator (`make tools` installs it)", modules().join("gltf-validator").is_dir())
}

fn validate(files: &[PathBuf]) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let modules = modules();
    let out = Command::new("node")
        .arg(root.join("tools/gltf-validator/validate.js"))
        .args(files)
        .env("BYOC_NODE_MODULES", &modules)
        .output()
        .expect("node could not run: `make tools` installs it");
    let report = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "glTF validation failed:\n{report}\n{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(report.lines().count(), files.len());
}

/// A short clip that moves every blendshape of `c` in turn, with a turning head.
fn sweep(c: &character::Character) -> Clip {
    let names = c.topology();
    let mut clip = Clip::new(names.clone(), ClipSettings::default()).unwrap();
    for i in 0..24 {
        let mut v = vec![0.0; names.len()];
        v[i % names.len()] = 0.8;
        let rotation = Quat::from_rotation_y((i as f32 * 2.0).to_radians());
        clip.push(i as f64 / 24.0, Some(&Estimate { coefficients: v, rotation, features: None })).unwrap();
    }
    clip
}

#[test]
fn sample_characters_and_animated_exports_are_valid_gltf() {
    if !validator() || !common::models() {
        return;
    }
    let dir = common::tmp_dir("gltf-valid");
    let mut files: Vec<PathBuf> = std::fs::read_dir(common::sample_characters_dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "glb"))
        .collect();
    files.sort();
    assert!(files.len() >= 6);
    let foreign: Vec<PathBuf> = common::samples_manifest()["characters"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| common::home().join("samples").join(c["file"].as_str().unwrap()))
        .collect();
    // a skinned VRM 0.x made elsewhere (its copy keeps the skin, adds morph animation)
    let godette = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/characters/Godette_vrm_v4.vrm");
    assert!(godette.is_file(), "{} is missing: ../shared/characters beside the checkout", godette.display());
    // a compressed one (meshopt geometry, quantized attributes, WebP textures): its copy
    // is written decoded, since core glTF readers cannot read those
    let vroid = godette.with_file_name("vroid.glb");
    assert!(vroid.is_file(), "{} is missing", vroid.display());
    for (k, src) in [common::sample_character("astronaut_arkit52"), godette, vroid].iter().chain(&foreign).enumerate() {
        let c = character::load(src, None).unwrap();
        let out = dir.join(format!("animated_{k}.glb"));
        let report = export::animated_glb(src, &c, &sweep(&c), &out).unwrap();
        assert!(report.morph_nodes >= 1);
        files.push(out);
    }
    validate(&files);
}

/// A character whose mesh node is named "Head": the export also animates its rotation,
/// composed with the node's rest rotation.
#[test]
fn a_head_node_gets_the_head_rotation() {
    if !validator() {
        return;
    }
    let dir = common::tmp_dir("gltf-head");
    let src = common::sample_character("astronaut_arkit52");
    let bytes = std::fs::read(&src).unwrap();
    let glb = gltf::Glb::from_slice(&bytes).unwrap();
    let mut doc: serde_json::Value = serde_json::from_slice(&glb.json).unwrap();
    doc["nodes"][0]["name"] = "Head".into();
    doc["nodes"][0]["rotation"] = serde_json::json!([0.0, 0.0, 0.258819, 0.965926]);
    let json = serde_json::to_vec(&doc).unwrap();
    let headed = dir.join("headed.glb");
    std::fs::write(&headed, gltf::Glb { header: glb.header, json: json.into(), bin: glb.bin.clone() }.to_vec().unwrap()).unwrap();
    let c = character::load(&headed, None).unwrap();
    let clip = sweep(&c);
    let out = dir.join("animated.glb");
    let report = export::animated_glb(&headed, &c, &clip, &out).unwrap();
    assert_eq!(report.head_node.as_deref(), Some("Head"));
    let (doc, buffers, _) = gltf::import(&out).unwrap();
    let anim = doc.animations().next().unwrap();
    let ch = anim.channels().find(|c| c.target().property() == gltf::animation::Property::Rotation).expect("a rotation channel");
    assert_eq!(ch.target().node().name(), Some("Head"));
    let reader = ch.reader(|b| Some(&buffers[b.index()]));
    let Some(gltf::animation::util::ReadOutputs::Rotations(r)) = reader.read_outputs() else { panic!("no rotations") };
    let rest = Quat::from_xyzw(0.0, 0.0, 0.258819, 0.965926);
    for (i, q) in r.into_f32().enumerate() {
        let want = (clip.frame_values(i).unwrap().1 * rest).normalize();
        assert!(Quat::from_array(q).dot(want).abs() > 0.99999, "frame {i}");
    }
    validate(&[out]);
}
