//! Exports of a clip for other tools, all locale-invariant (Rust's number formatting
//! does not follow the system locale):
//! - JSON results ([`write_results`], re-imported by [`read_results`]);
//! - Live Link Face CSV for ARKit-named topologies ([`live_link_csv`]);
//! - a copy of the character's `.glb` with the clip as a glTF animation: morph-target
//!   weights per mesh node, and head rotation when a head node exists ([`animated_glb`]).

use std::path::Path;

use glam::{EulerRot, Quat};
use serde_json::{json, Value};

use crate::anim::binding::{normalize, Binding};
use crate::synth::character::Character;
use crate::anim::clip::Clip;
use crate::error::{Error, Result};
use crate::util::fsutil::write_atomic;

pub fn write_results(clip: &Clip, path: &Path) -> Result<()> {
    write_atomic(path, clip.to_json()?.as_bytes())
}

pub fn read_results(path: &Path) -> Result<Clip> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    Clip::from_json(&text).map_err(|e| match e {
        Error::Format { message, .. } => Error::format(path.display().to_string(), message),
        other => other,
    })
}

/// The 52 ARKit blendshapes in Live Link Face's column order.
pub const LIVE_LINK_NAMES: [&str; 52] = [
    "EyeBlinkLeft", "EyeLookDownLeft", "EyeLookInLeft", "EyeLookOutLeft", "EyeLookUpLeft", "EyeSquintLeft", "EyeWideLeft",
    "EyeBlinkRight", "EyeLookDownRight", "EyeLookInRight", "EyeLookOutRight", "EyeLookUpRight", "EyeSquintRight", "EyeWideRight",
    "JawForward", "JawRight", "JawLeft", "JawOpen", "MouthClose", "MouthFunnel", "MouthPucker", "MouthRight", "MouthLeft",
    "MouthSmileLeft", "MouthSmileRight", "MouthFrownLeft", "MouthFrownRight", "MouthDimpleLeft", "MouthDimpleRight",
    "MouthStretchLeft", "MouthStretchRight", "MouthRollLower", "MouthRollUpper", "MouthShrugLower", "MouthShrugUpper",
    "MouthPressLeft", "MouthPressRight", "MouthLowerDownLeft", "MouthLowerDownRight", "MouthUpperUpLeft", "MouthUpperUpRight",
    "BrowDownLeft", "BrowDownRight", "BrowInnerUp", "BrowOuterUpLeft", "BrowOuterUpRight", "CheekPuff", "CheekSquintLeft",
    "CheekSquintRight", "NoseSneerLeft", "NoseSneerRight", "TongueOut",
];
const LIVE_LINK_HEAD: [&str; 9] = ["HeadYaw", "HeadPitch", "HeadRoll", "LeftEyeYaw", "LeftEyePitch", "LeftEyeRoll", "RightEyeYaw", "RightEyePitch", "RightEyeRoll"];

/// `HH:MM:SS:FF.mmm` at a nominal frame rate: frame within the second, then the
/// sub-frame in thousandths.
pub fn timecode(t: f64, fps: u32) -> String {
    let frames = (t.max(0.0) * fps as f64 * 1000.0).round() / 1000.0;
    let whole = frames.floor() as u64;
    let sub = ((frames - whole as f64) * 1000.0).round() as u64;
    let secs = whole / fps as u64;
    format!("{:02}:{:02}:{:02}:{:02}.{:03}", secs / 3600, secs / 60 % 60, secs % 60, whole % fps as u64, sub.min(999))
}

/// Live Link Face CSV: `Timecode,BlendShapeCount,` the 52 ARKit names, head yaw, pitch,
/// roll (radians, our pose conventions) and six eye angles (written as 0: the base model
/// gives no gaze angles; gaze is in the eyeLook blendshapes). The clip's names must
/// cover all 52 ARKit blendshapes, matched case- and separator-insensitively.
pub fn live_link_csv(clip: &Clip) -> Result<String> {
    let normalized: Vec<String> = clip.names().iter().map(|n| normalize(n)).collect();
    let mut columns = Vec::with_capacity(52);
    let mut missing = Vec::new();
    for name in LIVE_LINK_NAMES {
        match normalized.iter().position(|n| *n == normalize(name)) {
            Some(i) => columns.push(i),
            None => missing.push(name),
        }
    }
    if !missing.is_empty() {
        return Err(Error::invalid(format!("Live Link Face CSV needs the 52 ARKit blendshapes; this clip lacks {}: {}", missing.len(), missing.join(", "))));
    }
    if clip.is_empty() {
        return Err(Error::invalid("the clip has no frames"));
    }
    let fps = clip.fps().round().max(1.0) as u32;
    let mut out = String::from("Timecode,BlendShapeCount,");
    out += &LIVE_LINK_NAMES.join(",");
    out += ",";
    out += &LIVE_LINK_HEAD.join(",");
    out += "\n";
    let t0 = clip.time(0)?;
    for i in 0..clip.len() {
        let (v, q) = clip.frame_values(i)?;
        let (yaw, pitch, roll) = q.to_euler(EulerRot::YXZ);
        let mut row = vec![timecode(clip.time(i)? - t0, fps), (LIVE_LINK_NAMES.len() + LIVE_LINK_HEAD.len()).to_string()];
        row.extend(columns.iter().map(|&c| format!("{:.6}", v[c])));
        row.extend([yaw, pitch, roll].iter().map(|a| format!("{a:.6}")));
        row.extend(std::iter::repeat_n("0.000000".to_string(), 6));
        out += &row.join(",");
        out += "\n";
    }
    Ok(out)
}

pub fn write_live_link_csv(clip: &Clip, path: &Path) -> Result<()> {
    write_atomic(path, live_link_csv(clip)?.as_bytes())
}

/// What [`animated_glb`] animated.
#[derive(Debug, Clone)]
pub struct GlbReport {
    pub morph_nodes: usize,
    pub head_node: Option<String>,
    pub frames: usize,
    /// The character's blendshapes the clip does not drive (held at 0).
    pub undriven: Vec<String>,
}

fn is_head_name(name: &str) -> bool {
    let n = normalize(name);
    n == "head" || n.ends_with("head") && !n.ends_with("forehead") && !n.contains("end")
}

/// A glTF file as JSON plus one binary buffer: a `.glb` as it is; a `.gltf` with its
/// buffers (files or data URIs) merged into one and its image files embedded.
fn self_contained(source: &Path) -> Result<(Value, Vec<u8>)> {
    // compressed geometry and WebP / KTX2 images: written decoded, so that any glTF
    // reader can play the copy
    if crate::synth::character::gltf_plain::uses_handled_extensions(source)? {
        return crate::synth::character::gltf_plain::self_contained(source);
    }
    let bytes = std::fs::read(source).map_err(|e| Error::io(source, e))?;
    let what = || source.display().to_string();
    if bytes.starts_with(b"glTF") {
        let glb = gltf::Glb::from_slice(&bytes).map_err(|e| Error::format(what(), format!("broken binary glTF: {e}")))?;
        let doc: Value = serde_json::from_slice(&glb.json).map_err(|e| Error::format(what(), e.to_string()))?;
        if doc["buffers"].as_array().is_some_and(|b| b.len() > 1 || b.first().is_some_and(|b| b.get("uri").is_some())) {
            return Err(Error::format(what(), "a .glb with external buffers is not supported; re-export it self-contained"));
        }
        return Ok((doc, glb.bin.map(|b| b.into_owned()).unwrap_or_default()));
    }
    let parsed = gltf::Gltf::from_slice(&bytes).map_err(|e| Error::format(what(), format!("not glTF: {e}")))?;
    let base = source.parent().unwrap_or(Path::new("."));
    let buffers = gltf::import_buffers(&parsed.document, Some(base), parsed.blob.clone()).map_err(|e| Error::format(what(), format!("buffers: {e}")))?;
    let mut doc: Value = serde_json::from_slice(&bytes).map_err(|e| Error::format(what(), e.to_string()))?;
    let mut bin = Vec::new();
    let mut offsets = Vec::with_capacity(buffers.len());
    for b in &buffers {
        while !bin.len().is_multiple_of(8) {
            bin.push(0);
        }
        offsets.push(bin.len());
        bin.extend_from_slice(&b.0);
    }
    if let Some(views) = doc["bufferViews"].as_array_mut() {
        for v in views {
            let b = v["buffer"].as_u64().unwrap_or(0) as usize;
            let off = v["byteOffset"].as_u64().unwrap_or(0) as usize + offsets.get(b).copied().unwrap_or(0);
            v["buffer"] = json!(0);
            v["byteOffset"] = json!(off);
        }
    }
    // image files become buffer views (data URIs are valid in a .glb as they are)
    let images = doc["images"].as_array().cloned().unwrap_or_default();
    for (i, img) in images.iter().enumerate() {
        let Some(uri) = img["uri"].as_str().filter(|u| !u.starts_with("data:")) else { continue };
        let path = base.join(uri.replace("%20", " "));
        let data = std::fs::read(&path).map_err(|e| Error::io(&path, e))?;
        let mime = if uri.to_lowercase().ends_with(".png") { "image/png" } else { "image/jpeg" };
        while !bin.len().is_multiple_of(4) {
            bin.push(0);
        }
        if !doc["bufferViews"].is_array() {
            doc["bufferViews"] = json!([]);
        }
        let views = doc["bufferViews"].as_array_mut().expect("set above");
        views.push(json!({"buffer": 0, "byteOffset": bin.len(), "byteLength": data.len()}));
        let view = views.len() - 1;
        bin.extend_from_slice(&data);
        doc["images"][i] = json!({"bufferView": view, "mimeType": mime});
        if let Some(name) = img.get("name") {
            doc["images"][i]["name"] = name.clone();
        }
    }
    doc["buffers"] = json!([{"byteLength": bin.len()}]);
    Ok((doc, bin))
}

/// Writes `out`: the character's glTF (`source`, loaded as `character`; `.glb` or
/// `.gltf`) as a self-contained `.glb` with one more animation, "byoc", holding the
/// clip. Blender, three.js and other glTF viewers play it.
pub fn animated_glb(source: &Path, character: &Character, clip: &Clip, out: &Path) -> Result<GlbReport> {
    if clip.is_empty() {
        return Err(Error::invalid("the clip has no frames"));
    }
    let what = || source.display().to_string();
    let (mut doc, mut bin) = self_contained(source)?;

    // Clip names -> the character's blendshapes (the clip may come from an adapter whose
    // names differ in case or prefixes).
    let topology = character.topology();
    let binding = Binding::new(clip.names(), &topology, 1.0, crate::anim::binding::FUZZY_THRESHOLD)?;
    if binding.entries.is_empty() {
        return Err(Error::invalid(format!("none of the clip's blendshapes matches a blendshape of {}", character.name)));
    }
    let undriven = binding.unmatched_mesh().into_iter().map(|i| topology[i].clone()).collect();

    let t0 = clip.time(0)?;
    let times: Vec<f32> = (0..clip.len()).map(|i| clip.time(i).map(|t| (t - t0) as f32)).collect::<Result<_>>()?;
    let mut per_mesh: Vec<Vec<f32>> = Vec::new();
    let mut rotations: Vec<Quat> = Vec::with_capacity(clip.len());
    for i in 0..clip.len() {
        let (v, q) = clip.frame_values(i)?;
        let mut c = vec![0.0; topology.len()];
        binding.apply(&v, &mut c)?;
        let w = character.target_weights(&c)?;
        if per_mesh.is_empty() {
            per_mesh = vec![Vec::new(); w.len()];
        }
        for (m, ws) in w.into_iter().enumerate() {
            per_mesh[m].extend(ws);
        }
        rotations.push(q);
    }

    let nodes = doc["nodes"].as_array().cloned().unwrap_or_default();
    let mut channels = Vec::new();
    let mut samplers = Vec::new();
    let add_accessor = |doc: &mut Value, bin: &mut Vec<u8>, values: &[f32], kind: &str, min_max: Option<(f32, f32)>| -> usize {
        while !bin.len().is_multiple_of(4) {
            bin.push(0);
        }
        let offset = bin.len();
        for v in values {
            bin.extend_from_slice(&v.to_le_bytes());
        }
        let width = match kind {
            "VEC4" => 4,
            _ => 1,
        };
        let views = doc["bufferViews"].as_array_mut().expect("checked");
        views.push(json!({"buffer": 0, "byteOffset": offset, "byteLength": values.len() * 4}));
        let view = views.len() - 1;
        let mut acc = json!({"bufferView": view, "componentType": 5126, "count": values.len() / width, "type": kind});
        if let Some((lo, hi)) = min_max {
            acc["min"] = json!([lo]);
            acc["max"] = json!([hi]);
        }
        let accessors = doc["accessors"].as_array_mut().expect("checked");
        accessors.push(acc);
        accessors.len() - 1
    };
    for key in ["bufferViews", "accessors", "animations"] {
        if !doc[key].is_array() {
            doc[key] = json!([]);
        }
    }
    if !doc["buffers"].is_array() || doc["buffers"].as_array().is_some_and(|b| b.is_empty()) {
        doc["buffers"] = json!([{"byteLength": 0}]);
    }
    if doc["buffers"][0].get("uri").is_some() {
        return Err(Error::format(what(), "the first buffer is external; animated export needs a self-contained .glb"));
    }
    let last = *times.last().expect("non-empty");
    let input = add_accessor(&mut doc, &mut bin, &times, "SCALAR", Some((0.0, last)));
    let mut morph_nodes = 0;
    for (ni, node) in nodes.iter().enumerate() {
        let Some(mesh) = node["mesh"].as_u64().map(|m| m as usize) else { continue };
        let Some(weights) = per_mesh.get(mesh).filter(|w| !w.is_empty()) else { continue };
        let output = add_accessor(&mut doc, &mut bin, weights, "SCALAR", None);
        samplers.push(json!({"input": input, "output": output, "interpolation": "LINEAR"}));
        channels.push(json!({"sampler": samplers.len() - 1, "target": {"node": ni, "path": "weights"}}));
        morph_nodes += 1;
    }
    let head = nodes.iter().enumerate().find(|(_, n)| n["name"].as_str().is_some_and(is_head_name));
    let head_node = head.map(|(i, n)| {
        let rest = n["rotation"].as_array().and_then(|r| {
            let v: Vec<f32> = r.iter().filter_map(|x| x.as_f64().map(|f| f as f32)).collect();
            (v.len() == 4).then(|| Quat::from_xyzw(v[0], v[1], v[2], v[3]))
        });
        let rest = rest.unwrap_or(Quat::IDENTITY);
        // The pose rotation is in the camera frame, which for a character facing the
        // camera (+z) is the glTF world frame: applied before the node's rest rotation.
        let values: Vec<f32> = rotations.iter().flat_map(|q| (*q * rest).normalize().to_array()).collect();
        let output = add_accessor(&mut doc, &mut bin, &values, "VEC4", None);
        samplers.push(json!({"input": input, "output": output, "interpolation": "LINEAR"}));
        channels.push(json!({"sampler": samplers.len() - 1, "target": {"node": i, "path": "rotation"}}));
        n["name"].as_str().unwrap_or_default().to_string()
    });
    if morph_nodes == 0 {
        return Err(Error::invalid(format!("{} has no node with morph targets to animate", character.name)));
    }
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    doc["buffers"][0]["byteLength"] = json!(bin.len());
    doc["animations"].as_array_mut().expect("set above").push(json!({"name": "byoc", "samplers": samplers, "channels": channels}));
    let json_bytes = serde_json::to_vec(&doc).map_err(|e| Error::format(what(), e.to_string()))?;
    let header = gltf::binary::Header { magic: *b"glTF", version: 2, length: 0 };
    let out_glb = gltf::Glb { header, json: json_bytes.into(), bin: Some(bin.into()) };
    let data = out_glb.to_vec().map_err(|e| Error::format(out.display().to_string(), e.to_string()))?;
    write_atomic(out, &data)?;
    Ok(GlbReport { morph_nodes, head_node, frames: clip.len(), undriven })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn timecodes_count_frames_within_the_second() {
        assert_eq!(timecode(0.0, 30), "00:00:00:00.000");
        assert_eq!(timecode(1.0 + 5.5 / 30.0, 30), "00:00:01:05.500");
        assert_eq!(timecode(3723.0, 30), "01:02:03:00.000");
    }

    #[test]
    fn head_node_names() {
        for n in ["Head", "J_Bip_C_Head", "mixamorig:Head", "head"] {
            assert!(is_head_name(n), "{n}");
        }
        for n in ["HeadTop_End", "Forehead", "Face", "Neck"] {
            assert!(!is_head_name(n), "{n}");
        }
    }
}
