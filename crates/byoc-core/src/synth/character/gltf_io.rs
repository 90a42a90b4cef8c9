//! glTF 2.0 / VRM in and out.
//!
//! Reading uses the `gltf` crate on the file made plain by `gltf_plain` (meshopt,
//! quantization, WebP): meshes in their rest pose (node transforms applied; skinned
//! meshes posed by their joints, morph offsets skinned like the vertices they move, as
//! glTF specifies), morph targets (positions, normals), base colour textures and factors
//! (their `texCoord` set and `KHR_texture_transform` applied to the UVs), vertex colours, and the topology from VRM 1.0 expressions (`VRMC_vrm`), VRM 0.x blend
//! shape groups (`VRM.blendShapeMaster`) or, for plain glTF, the morph targets by name.
//! VRM 0.x characters face -Z: they are turned to face +Z like every other glTF.
//! Writing produces a self-contained `.glb` (sparse morph targets, embedded texture)
//! that Blender, three.js and Unity's glTFast open.

use std::collections::BTreeMap;
use std::path::Path;

use glam::{Mat4, Vec2, Vec3};
use serde_json::{json, Value};

use super::{AlphaMode, Bind, Blendshape, Character, Material, MorphTarget, Primitive};
use crate::error::{Error, Result};

/// Morph target names from `mesh.extras.targetNames`, else the first primitive's
/// `extras.targetNames` (where some VRM exporters put them).
pub(crate) fn target_names(mesh: &gltf::Mesh, count: usize) -> Vec<String> {
    let names_in = |extras: &gltf::json::Extras| {
        extras
            .as_ref()
            .and_then(|raw| serde_json::from_str::<Value>(raw.get()).ok())
            .and_then(|v| v.get("targetNames").cloned())
            .and_then(|v| serde_json::from_value::<Vec<String>>(v).ok())
            .filter(|v| v.len() == count)
    };
    names_in(mesh.extras())
        .or_else(|| mesh.primitives().find_map(|p| names_in(p.extras())))
        .unwrap_or_else(|| (0..count).map(|i| format!("morph_{i}")).collect())
}

/// A texture's `KHR_texture_transform`: UVs are scaled, then rotated about the origin,
/// then offset (`T * R * S`). The rotation turns UVs counter-clockwise as seen in UV
/// space, where v points down: `u' = cos u + sin v`, `v' = -sin u + cos v` (the matrix
/// of the extension's own example and of Blender, Babylon.js and the Khronos sample;
/// the GLSL listing in the extension's text has the sign the other way, a known
/// erratum, KhronosGroup/glTF#1563).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UvTransform {
    pub offset: Vec2,
    pub rotation: f32,
    pub scale: Vec2,
    /// Overrides the texture's `texCoord` set.
    pub tex_coord: Option<u32>,
}

impl Default for UvTransform {
    fn default() -> UvTransform {
        UvTransform { offset: Vec2::ZERO, rotation: 0.0, scale: Vec2::ONE, tex_coord: None }
    }
}

impl UvTransform {
    /// From the extension's JSON object (missing or malformed members take their defaults).
    pub fn from_json(v: &Value) -> UvTransform {
        let pair = |key: &str, default: Vec2| {
            v.get(key)
                .and_then(Value::as_array)
                .filter(|a| a.len() == 2)
                .and_then(|a| Some(Vec2::new(a[0].as_f64()? as f32, a[1].as_f64()? as f32)))
                .filter(|p| p.is_finite())
                .unwrap_or(default)
        };
        UvTransform {
            offset: pair("offset", Vec2::ZERO),
            rotation: v.get("rotation").and_then(Value::as_f64).map(|r| r as f32).filter(|r| r.is_finite()).unwrap_or(0.0),
            scale: pair("scale", Vec2::ONE),
            tex_coord: v.get("texCoord").and_then(Value::as_u64).map(|t| t as u32),
        }
    }

    pub fn apply(&self, uv: Vec2) -> Vec2 {
        let s = uv * self.scale;
        let (sin, cos) = self.rotation.sin_cos();
        self.offset + Vec2::new(cos * s.x + sin * s.y, -sin * s.x + cos * s.y)
    }
}

/// The UV set a material's base colour texture samples and the transform it applies.
fn base_color_uvs(m: &gltf::Material) -> (u32, Option<UvTransform>) {
    let Some(info) = m.pbr_metallic_roughness().base_color_texture() else { return (0, None) };
    let transform = info.extension_value("KHR_texture_transform").map(UvTransform::from_json);
    (transform.and_then(|t| t.tex_coord).unwrap_or(info.tex_coord()), transform)
}

/// World matrix of every node of the scene (identity for nodes outside it).
fn world_matrices(doc: &gltf::Document) -> Vec<Mat4> {
    let mut world = vec![Mat4::IDENTITY; doc.nodes().len()];
    let scene = doc.default_scene().or_else(|| doc.scenes().next());
    let mut stack: Vec<(gltf::Node, Mat4)> = match &scene {
        Some(s) => s.nodes().map(|n| (n, Mat4::IDENTITY)).collect(),
        None => doc.nodes().map(|n| (n, Mat4::IDENTITY)).collect(),
    };
    let mut seen = vec![false; world.len()];
    while let Some((node, parent)) = stack.pop() {
        if std::mem::replace(&mut seen[node.index()], true) {
            continue; // a node listed twice (invalid, but seen): keep the first
        }
        let w = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
        world[node.index()] = w;
        for c in node.children() {
            stack.push((c, w));
        }
    }
    world
}

/// The humanoid head bone of a VRM (0.x `humanoid.humanBones[]`, 1.0 `humanBones.head`).
fn vrm_head_node(doc: &gltf::Document) -> Option<usize> {
    if let Some(v) = doc.extension_value("VRMC_vrm") {
        return v.pointer("/humanoid/humanBones/head/node").and_then(Value::as_u64).map(|n| n as usize);
    }
    let bones = doc.extension_value("VRM")?.pointer("/humanoid/humanBones")?.as_array()?;
    bones.iter().find(|b| b["bone"].as_str() == Some("head")).and_then(|b| b["node"].as_u64()).map(|n| n as usize)
}

pub fn load(path: &Path) -> Result<Character> {
    let what = path.display().to_string();
    let plain = super::gltf_plain::read(path)?;
    let (doc, buffers, textures_by_image) = (plain.doc, plain.buffers, plain.images);
    let mut textures = Vec::new();
    let mut texture_slot = BTreeMap::new();
    // VRM 0.x lists each material's shader in `materialProperties`, in material order
    let vrm0_mtoon: Vec<usize> = doc
        .extension_value("VRM")
        .and_then(|v| v.get("materialProperties"))
        .and_then(Value::as_array)
        .map(|props| props.iter().enumerate().filter(|(_, p)| p["shader"].as_str().is_some_and(|s| s.contains("MToon"))).map(|(i, _)| i).collect())
        .unwrap_or_default();
    let mut materials: Vec<Material> = doc
        .materials()
        .map(|m| {
            let pbr = m.pbr_metallic_roughness();
            let texture = pbr.base_color_texture().and_then(|t| {
                let img = t.texture().source().index();
                let tex = textures_by_image.get(img)?.clone()?;
                Some(*texture_slot.entry(img).or_insert_with(|| {
                    textures.push(tex);
                    textures.len() - 1
                }))
            });
            let alpha = match m.alpha_mode() {
                gltf::material::AlphaMode::Opaque => AlphaMode::Opaque,
                gltf::material::AlphaMode::Mask => AlphaMode::Mask(m.alpha_cutoff().unwrap_or(0.5)),
                gltf::material::AlphaMode::Blend => AlphaMode::Blend,
            };
            let unlit = m.extension_value("KHR_materials_unlit").is_some() || m.extension_value("VRMC_materials_mtoon").is_some() || vrm0_mtoon.contains(&m.index().unwrap_or(usize::MAX));
            Material { name: m.name().unwrap_or("material").to_string(), base_color: pbr.base_color_factor(), texture, alpha, unlit, double_sided: m.double_sided() }
        })
        .collect();
    // glTF's default material, added below only if a primitive has none
    let default_material = materials.len();
    let material_uvs: Vec<(u32, Option<UvTransform>)> = doc.materials().map(|m| base_color_uvs(&m)).collect();

    let mut primitives = Vec::new();
    let mut names: Vec<Vec<String>> = vec![Vec::new(); doc.meshes().len()];
    let mut node_mesh = BTreeMap::new();
    let worlds = world_matrices(&doc);
    // the head: the VRM humanoid's head bone, else the first node named like a head
    let head_node = vrm_head_node(&doc)
        .filter(|&n| n < worlds.len())
        .or_else(|| doc.nodes().find(|n| n.name().is_some_and(|s| s.to_ascii_lowercase().ends_with("head"))).map(|n| n.index()));
    let mut head = head_node.map(|n| worlds[n].transform_point3(Vec3::ZERO));
    for node in doc.nodes() {
        let world = worlds[node.index()];
        let Some(mesh) = node.mesh() else { continue };
        node_mesh.insert(node.index(), mesh.index());
        // skinned meshes ignore their node's transform: each joint's world matrix times
        // its inverse bind matrix poses the vertices
        let joints: Option<Vec<Mat4>> = node.skin().map(|skin| {
            let ibm: Vec<Mat4> = skin
                .reader(|b| buffers.get(b.index()).map(|d| &d.0[..]))
                .read_inverse_bind_matrices()
                .map(|it| it.map(|m| Mat4::from_cols_array_2d(&m)).collect())
                .unwrap_or_default();
            skin.joints().enumerate().map(|(k, j)| worlds[j.index()] * ibm.get(k).copied().unwrap_or(Mat4::IDENTITY)).collect()
        });
        for prim in mesh.primitives() {
            if prim.mode() != gltf::mesh::Mode::Triangles {
                continue;
            }
            let reader = prim.reader(|b| buffers.get(b.index()).map(|d| &d.0[..]));
            let Some(pos) = reader.read_positions() else { continue };
            let raw: Vec<Vec3> = pos.map(Vec3::from_array).collect();
            let n = raw.len();
            let skin = match (&joints, reader.read_joints(0), reader.read_weights(0)) {
                (Some(j), Some(js), Some(ws)) => Some(vertex_skin(j, js.into_u16(), ws.into_f32(), n, &what)?),
                _ => None,
            };
            let vertex_matrix = |i: usize| skin.as_ref().map_or(world, |s| s[i]);
            let normal_matrix = |i: usize| vertex_matrix(i).inverse().transpose();
            let positions: Vec<Vec3> = raw.iter().enumerate().map(|(i, p)| vertex_matrix(i).transform_point3(*p)).collect();
            let mut indices: Vec<u32> = match reader.read_indices() {
                Some(i) => i.into_u32().collect(),
                None => (0..n as u32).collect(),
            };
            // a mirroring transform (negative determinant) turns counter-clockwise front
            // faces clockwise: swap two corners so front faces stay counter-clockwise
            for t in indices.chunks_exact_mut(3) {
                if (t[0] as usize) < n && vertex_matrix(t[0] as usize).determinant() < 0.0 {
                    t.swap(1, 2);
                }
            }
            if indices.len() < 3 {
                continue;
            }
            // world normals are unit length, so a morph normal offset is scaled by what
            // normalising took off its vertex's normal (a node scaled by 0.002 makes
            // transformed normals 500 long; unscaled offsets would swamp the unit normal)
            let (normals, normal_scale): (Vec<Vec3>, Vec<f32>) = match reader.read_normals() {
                Some(ns) => ns
                    .enumerate()
                    .map(|(i, v)| {
                        let w = normal_matrix(i.min(n - 1)).transform_vector3(Vec3::from_array(v));
                        let len = w.length();
                        (w.normalize_or_zero(), if len > 1e-20 { 1.0 / len } else { 0.0 })
                    })
                    .unzip(),
                None => {
                    let scale = (0..n).map(|i| normal_matrix(i).determinant().abs().cbrt()).map(|d| if d > 1e-20 { 1.0 / d } else { 0.0 }).collect();
                    (smooth_normals(&positions, &indices), scale)
                }
            };
            let material = prim.material().index().unwrap_or(default_material);
            // the UVs the base colour texture samples, its transform applied once here
            let (uv_set, uv_transform) = material_uvs.get(material).copied().unwrap_or((0, None));
            let uvs: Vec<Vec2> = match reader.read_tex_coords(uv_set).or_else(|| reader.read_tex_coords(0)) {
                Some(t) => t.into_f32().map(|uv| uv_transform.map_or(Vec2::from_array(uv), |x| x.apply(Vec2::from_array(uv)))).collect(),
                None => vec![Vec2::ZERO; n],
            };
            let colors: Vec<[f32; 4]> = match reader.read_colors(0) {
                Some(c) => c.into_rgba_f32().collect(),
                None => vec![[1.0; 4]; n],
            };
            let mut targets: Vec<MorphTarget> = Vec::new();
            for (ti, (p, nrm, _tangent)) in reader.read_morph_targets().enumerate() {
                // morph offsets apply before skinning, so they move with the vertex's matrix
                let dp: Vec<Vec3> = match p {
                    Some(p) => p.enumerate().map(|(i, d)| vertex_matrix(i.min(n - 1)).transform_vector3(Vec3::from_array(d))).collect(),
                    None => vec![Vec3::ZERO; n],
                };
                let dn: Option<Vec<Vec3>> = nrm.map(|it| {
                    it.enumerate().map(|(i, d)| normal_matrix(i.min(n - 1)).transform_vector3(Vec3::from_array(d)) * normal_scale.get(i).copied().unwrap_or(0.0)).collect()
                });
                // glTF requires every morph target accessor to match the vertex count
                if dp.len() != n || dn.as_ref().is_some_and(|d| d.len() != n) {
                    return Err(Error::format(
                        what,
                        format!("mesh {} morph target {ti} has {} position / {} normal offsets for {n} vertices", mesh.index(), dp.len(), dn.as_ref().map_or(n, |d| d.len())),
                    ));
                }
                targets.push(MorphTarget::from_dense(&dp, dn.as_deref()));
            }
            if names[mesh.index()].is_empty() && !targets.is_empty() {
                names[mesh.index()] = target_names(&mesh, targets.len());
            }
            if uvs.len() != n || colors.len() != n || normals.len() != n {
                return Err(Error::format(what, "vertex attributes of different lengths"));
            }
            primitives.push(Primitive { mesh: mesh.index(), positions, normals, uvs, colors, indices, material, targets });
        }
    }
    if primitives.is_empty() {
        return Err(Error::format(what, "has no triangle mesh"));
    }
    if doc.extension_value("VRM").is_some() {
        // VRM 0.x models face -Z: half a turn about Y makes them face +Z
        let turn = |v: Vec3| Vec3::new(-v.x, v.y, -v.z);
        for p in &mut primitives {
            p.positions.iter_mut().chain(p.normals.iter_mut()).for_each(|v| *v = turn(*v));
            for t in &mut p.targets {
                t.dpos.iter_mut().chain(t.dnorm.iter_mut()).for_each(|v| *v = turn(*v));
            }
        }
        head = head.map(turn);
    }
    let stem = path.file_stem().unwrap_or_default().to_string_lossy().into_owned();
    if primitives.iter().any(|p| p.material == default_material) {
        materials.push(Material { name: "default".into(), base_color: [0.8, 0.8, 0.8, 1.0], double_sided: false, ..Default::default() });
    }
    let mut c = Character { name: stem, primitives, materials, textures, blendshapes: Vec::new(), target_names: names, head, vrm: None };
    c.vrm = vrm1_expressions(&doc, &node_mesh).or_else(|| vrm0_groups(&doc)).map(|mut v| {
        v.retain(|b| !b.binds.is_empty());
        v
    });
    c.blendshapes = c.vrm.clone().unwrap_or_else(|| blendshapes_by_target_name(&c));
    c.blendshapes.retain(|b| !b.binds.is_empty());
    c.validate()?;
    Ok(c)
}

/// Plain glTF: one blendshape per distinct morph target name; meshes that share a name
/// (face, teeth, lashes) move together.
pub fn blendshapes_by_target_name(c: &Character) -> Vec<Blendshape> {
    let mut out: Vec<Blendshape> = Vec::new();
    for (mesh, names) in c.target_names.iter().enumerate() {
        for (ti, name) in names.iter().enumerate() {
            let bind = Bind { mesh, target: ti, weight: 1.0 };
            match out.iter_mut().find(|b| &b.name == name) {
                Some(b) => b.binds.push(bind),
                None => out.push(Blendshape { name: name.clone(), binds: vec![bind] }),
            }
        }
    }
    out
}

/// VRM 0.x: `extensions.VRM.blendShapeMaster.blendShapeGroups[].binds[] {mesh, index,
/// weight 0..100}`.
fn vrm0_groups(doc: &gltf::Document) -> Option<Vec<Blendshape>> {
    let groups = doc.extension_value("VRM")?.get("blendShapeMaster")?.get("blendShapeGroups")?.as_array()?;
    Some(
        groups
            .iter()
            .map(|g| {
                let name = g["name"].as_str().filter(|s| !s.is_empty()).or(g["presetName"].as_str()).unwrap_or("unnamed");
                let binds = g["binds"]
                    .as_array()
                    .into_iter()
                    .flatten()
                    .filter_map(|b| {
                        Some(Bind {
                            mesh: b["mesh"].as_u64()? as usize,
                            target: b["index"].as_u64()? as usize,
                            weight: b["weight"].as_f64().unwrap_or(100.0) as f32 / 100.0,
                        })
                    })
                    .collect();
                Blendshape { name: name.to_string(), binds }
            })
            .collect(),
    )
}

/// VRM 1.0: `extensions.VRMC_vrm.expressions.{preset,custom}.<name>.morphTargetBinds[]
/// {node, index, weight 0..1}`.
fn vrm1_expressions(doc: &gltf::Document, node_mesh: &BTreeMap<usize, usize>) -> Option<Vec<Blendshape>> {
    let ex = doc.extension_value("VRMC_vrm")?.get("expressions")?;
    let mut out = Vec::new();
    for kind in ["preset", "custom"] {
        let Some(map) = ex.get(kind).and_then(|v| v.as_object()) else { continue };
        for (name, e) in map {
            let binds = e["morphTargetBinds"]
                .as_array()
                .into_iter()
                .flatten()
                .filter_map(|b| {
                    let node = b["node"].as_u64()? as usize;
                    Some(Bind {
                        mesh: *node_mesh.get(&node)?,
                        target: b["index"].as_u64()? as usize,
                        weight: b["weight"].as_f64().unwrap_or(1.0) as f32,
                    })
                })
                .collect();
            out.push(Blendshape { name: name.clone(), binds });
        }
    }
    Some(out)
}

/// Per-vertex skinning matrix: the weighted sum of the joints' matrices (weights
/// normalised; a vertex with no weight keeps the first joint's).
fn vertex_skin(joints: &[Mat4], js: impl Iterator<Item = [u16; 4]>, ws: impl Iterator<Item = [f32; 4]>, n: usize, what: &str) -> Result<Vec<Mat4>> {
    let mut out = Vec::with_capacity(n);
    for (j, w) in js.zip(ws) {
        let total: f32 = w.iter().filter(|x| x.is_finite() && **x > 0.0).sum();
        let mut m = Mat4::ZERO;
        for k in 0..4 {
            if !(w[k] > 0.0) {
                continue;
            }
            let joint = joints.get(j[k] as usize).ok_or_else(|| Error::format(what, format!("a vertex names joint {} of a skin with {}", j[k], joints.len())))?;
            m += *joint * (w[k] / total);
        }
        out.push(if total > 0.0 { m } else { joints.first().copied().unwrap_or(Mat4::IDENTITY) });
    }
    if out.len() != n {
        return Err(Error::format(what, format!("{} joint weights for {n} vertices", out.len())));
    }
    Ok(out)
}

pub fn smooth_normals(positions: &[Vec3], indices: &[u32]) -> Vec<Vec3> {
    let mut n = vec![Vec3::ZERO; positions.len()];
    for t in indices.chunks_exact(3) {
        let (a, b, c) = (t[0] as usize, t[1] as usize, t[2] as usize);
        let f = (positions[b] - positions[a]).cross(positions[c] - positions[a]);
        n[a] += f;
        n[b] += f;
        n[c] += f;
    }
    n.into_iter().map(|v| v.normalize_or(Vec3::Z)).collect()
}

/// Builds the binary chunk and the accessor/bufferView JSON as data is appended.
struct Bin {
    data: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
    /// A zero-filled view shared as the base of sparse accessors, per element count
    /// (readers such as the `gltf` crate want every accessor to have a buffer view).
    zeros: BTreeMap<usize, usize>,
}

impl Bin {
    fn view(&mut self, bytes: &[u8], target: Option<u32>) -> usize {
        while !self.data.len().is_multiple_of(4) {
            self.data.push(0);
        }
        let mut v = json!({"buffer": 0, "byteOffset": self.data.len(), "byteLength": bytes.len()});
        if let Some(t) = target {
            v["target"] = json!(t);
        }
        self.data.extend_from_slice(bytes);
        self.views.push(v);
        self.views.len() - 1
    }

    fn floats(&mut self, values: &[f32], width: usize, kind: &str, min_max: bool) -> usize {
        let bytes: Vec<u8> = values.iter().flat_map(|f| f.to_le_bytes()).collect();
        let view = self.view(&bytes, Some(34962));
        let mut a = json!({"bufferView": view, "componentType": 5126, "count": values.len() / width, "type": kind});
        if min_max {
            let (lo, hi) = min_max_of(values, width);
            a["min"] = json!(lo);
            a["max"] = json!(hi);
        }
        self.accessors.push(a);
        self.accessors.len() - 1
    }

    /// A VEC3 accessor of `count` elements that is zero except at `vertices`.
    fn sparse_vec3(&mut self, count: usize, vertices: &[u32], values: &[Vec3]) -> usize {
        let flat: Vec<f32> = values.iter().flat_map(|v| v.to_array()).collect();
        let (mut lo, mut hi) = min_max_of(&flat, 3);
        // vertices outside the sparse set keep the zero base
        let untouched = vertices.iter().collect::<std::collections::BTreeSet<_>>().len() < count;
        if untouched {
            for k in 0..3 {
                lo[k] = lo[k].min(0.0);
                hi[k] = hi[k].max(0.0);
            }
        }
        let zero_view = match self.zeros.get(&count) {
            Some(v) => *v,
            None => {
                // shared by many vertex accessors, so it must state its stride
                let v = self.view(&vec![0u8; count * 12], Some(34962));
                self.views[v]["byteStride"] = json!(12);
                self.zeros.insert(count, v);
                v
            }
        };
        let mut a = json!({"bufferView": zero_view, "componentType": 5126, "count": count, "type": "VEC3", "min": lo, "max": hi});
        if !vertices.is_empty() {
            let idx: Vec<u8> = vertices.iter().flat_map(|i| i.to_le_bytes()).collect();
            let iv = self.view(&idx, None);
            let vals: Vec<u8> = flat.iter().flat_map(|f| f.to_le_bytes()).collect();
            let vv = self.view(&vals, None);
            a["sparse"] = json!({"count": vertices.len(), "indices": {"bufferView": iv, "componentType": 5125}, "values": {"bufferView": vv}});
        }
        self.accessors.push(a);
        self.accessors.len() - 1
    }
}

fn min_max_of(values: &[f32], width: usize) -> (Vec<f32>, Vec<f32>) {
    let mut lo = vec![f32::INFINITY; width];
    let mut hi = vec![f32::NEG_INFINITY; width];
    for c in values.chunks_exact(width) {
        for k in 0..width {
            lo[k] = lo[k].min(c[k]);
            hi[k] = hi[k].max(c[k]);
        }
    }
    if values.is_empty() {
        lo.fill(0.0);
        hi.fill(0.0);
    }
    (lo, hi)
}

/// Encodes a character as GLB bytes. One glTF mesh per distinct `Primitive::mesh`, one
/// node per mesh; `extras.targetNames` carries the morph target names; the topology is
/// exactly the morph targets by name. `jpeg_textures` holds the encoded texture images
/// (same order as `c.textures`); `extensions` is merged into the root (e.g. VRM).
pub fn to_glb(c: &Character, jpeg_textures: &[Vec<u8>], extensions: Option<Value>, extras: Option<Value>) -> Result<Vec<u8>> {
    if jpeg_textures.len() != c.textures.len() {
        return Err(Error::invalid("one encoded image per texture is needed"));
    }
    let mut bin = Bin { data: Vec::new(), views: Vec::new(), accessors: Vec::new(), zeros: BTreeMap::new() };
    let mut images = Vec::new();
    for bytes in jpeg_textures {
        let view = bin.view(bytes, None);
        let mime = if bytes.starts_with(&[0x89, b'P']) { "image/png" } else { "image/jpeg" };
        images.push(json!({"bufferView": view, "mimeType": mime}));
    }
    let textures: Vec<Value> = (0..images.len()).map(|i| json!({"source": i, "sampler": 0})).collect();
    let materials: Vec<Value> = c
        .materials
        .iter()
        .map(|m| {
            let mut pbr = json!({"baseColorFactor": m.base_color, "metallicFactor": 0.0, "roughnessFactor": 0.9});
            if let Some(t) = m.texture {
                pbr["baseColorTexture"] = json!({"index": t});
            }
            let mut out = json!({"name": m.name, "pbrMetallicRoughness": pbr, "doubleSided": m.double_sided});
            match m.alpha {
                AlphaMode::Opaque => {}
                AlphaMode::Mask(cutoff) => {
                    out["alphaMode"] = json!("MASK");
                    out["alphaCutoff"] = json!(cutoff);
                }
                AlphaMode::Blend => out["alphaMode"] = json!("BLEND"),
            }
            out
        })
        .collect();
    let mesh_ids: Vec<usize> = {
        let mut v: Vec<usize> = c.primitives.iter().map(|p| p.mesh).collect();
        v.sort();
        v.dedup();
        v
    };
    let mut meshes = Vec::new();
    let mut nodes = Vec::new();
    for (out_index, mesh) in mesh_ids.iter().enumerate() {
        let mut prims = Vec::new();
        let mut ntargets = 0;
        for p in c.primitives.iter().filter(|p| p.mesh == *mesh) {
            let n = p.positions.len();
            let flat = |v: &[Vec3]| v.iter().flat_map(|x| x.to_array()).collect::<Vec<f32>>();
            let pos = bin.floats(&flat(&p.positions), 3, "VEC3", true);
            let nrm = bin.floats(&flat(&p.normals), 3, "VEC3", false);
            let uv = bin.floats(&p.uvs.iter().flat_map(|x| x.to_array()).collect::<Vec<_>>(), 2, "VEC2", false);
            let col = bin.floats(&p.colors.iter().flatten().copied().collect::<Vec<_>>(), 4, "VEC4", false);
            let idx: Vec<u8> = p.indices.iter().flat_map(|i| i.to_le_bytes()).collect();
            let iv = bin.view(&idx, Some(34963));
            bin.accessors.push(json!({"bufferView": iv, "componentType": 5125, "count": p.indices.len(), "type": "SCALAR"}));
            let ia = bin.accessors.len() - 1;
            let targets: Vec<Value> = p
                .targets
                .iter()
                .map(|t| {
                    let tp = bin.sparse_vec3(n, &t.vertices, &t.dpos);
                    let tn = bin.sparse_vec3(n, &t.vertices, &t.dnorm);
                    json!({"POSITION": tp, "NORMAL": tn})
                })
                .collect();
            ntargets = targets.len();
            let mut prim = json!({
                "attributes": {"POSITION": pos, "NORMAL": nrm, "TEXCOORD_0": uv, "COLOR_0": col},
                "indices": ia, "material": p.material, "mode": 4
            });
            if !targets.is_empty() {
                prim["targets"] = Value::Array(targets);
            }
            prims.push(prim);
        }
        let mut m = json!({"name": format!("{}_mesh{}", c.name, out_index), "primitives": prims});
        if ntargets > 0 {
            let names = c.target_names.get(*mesh).cloned().unwrap_or_default();
            m["weights"] = json!(vec![0.0; ntargets]);
            m["extras"] = json!({"targetNames": names});
        }
        meshes.push(m);
        nodes.push(json!({"name": if out_index == 0 { format!("{}_face", c.name) } else { format!("{}_part{out_index}", c.name) }, "mesh": out_index}));
    }
    let node_ids: Vec<usize> = (0..nodes.len()).collect();
    let mut root = json!({
        "asset": {"version": "2.0", "generator": "byoc character make"},
        "scene": 0,
        "scenes": [{"nodes": node_ids}],
        "nodes": nodes,
        "meshes": meshes,
        "materials": materials,
        "accessors": bin.accessors,
        "bufferViews": bin.views,
        "buffers": [{"byteLength": bin.data.len()}],
    });
    if !images.is_empty() {
        root["images"] = Value::Array(images);
        root["textures"] = Value::Array(textures);
        root["samplers"] = json!([{"magFilter": 9729, "minFilter": 9729, "wrapS": 33071, "wrapT": 33071}]);
    }
    if let Some(ext) = extensions {
        root["extensionsUsed"] = json!(ext.as_object().map(|o| o.keys().cloned().collect::<Vec<_>>()).unwrap_or_default());
        root["extensions"] = ext;
    }
    if let Some(x) = extras {
        root["extras"] = x;
    }
    let json_bytes = serde_json::to_vec(&root).expect("glTF JSON serialises");
    let glb = gltf::binary::Glb {
        header: gltf::binary::Header { magic: *b"glTF", version: 2, length: 0 },
        json: std::borrow::Cow::Owned(json_bytes),
        bin: Some(std::borrow::Cow::Owned(bin.data)),
    };
    glb.to_vec().map_err(|e| Error::format("glb", e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: Vec2, b: Vec2) -> bool {
        (a - b).length() < 1e-5
    }

    #[test]
    fn texture_transform_scales_then_rotates_then_offsets() {
        let id = UvTransform::default();
        assert!(close(id.apply(Vec2::new(0.3, 0.7)), Vec2::new(0.3, 0.7)));
        // offset and scale: scale first
        let t = UvTransform { offset: Vec2::new(0.5, 0.25), scale: Vec2::new(0.5, 2.0), ..Default::default() };
        assert!(close(t.apply(Vec2::new(1.0, 1.0)), Vec2::new(1.0, 2.25)));
        // a quarter turn counter-clockwise in v-down UV space: +u goes to -v
        let r = UvTransform { rotation: std::f32::consts::FRAC_PI_2, ..Default::default() };
        assert!(close(r.apply(Vec2::new(1.0, 0.0)), Vec2::new(0.0, -1.0)));
        assert!(close(r.apply(Vec2::new(0.0, 1.0)), Vec2::new(1.0, 0.0)));
        // the extension's example: offset [0, 1], rotation pi/2, scale 0.5 uses the lower
        // left quadrant of the image (u in 0..0.5, v in 0.5..1), turned clockwise
        let ex = UvTransform::from_json(&json!({"offset": [0, 1], "rotation": 1.57079632679, "scale": [0.5, 0.5]}));
        assert!(close(ex.apply(Vec2::new(0.0, 0.0)), Vec2::new(0.0, 1.0)));
        assert!(close(ex.apply(Vec2::new(1.0, 0.0)), Vec2::new(0.0, 0.5)));
        assert!(close(ex.apply(Vec2::new(1.0, 1.0)), Vec2::new(0.5, 0.5)));
        assert!(close(ex.apply(Vec2::new(0.0, 1.0)), Vec2::new(0.5, 1.0)));
        // gltfpack's dequantisation of integer UVs (facecap.glb)
        let q = UvTransform::from_json(&json!({"offset": [0.00724834995, 0.0100790262], "scale": [0.000238723238, 0.000239208952]}));
        assert!(close(q.apply(Vec2::new(2000.0, 4000.0)), Vec2::new(0.00724834995 + 0.477446476, 0.0100790262 + 0.956835808)));
    }

    #[test]
    fn texture_transform_json_defaults_and_tex_coord_override() {
        assert_eq!(UvTransform::from_json(&json!({})), UvTransform::default());
        let t = UvTransform::from_json(&json!({"texCoord": 1, "offset": "junk", "scale": [1, 2, 3], "rotation": null}));
        assert_eq!(t, UvTransform { tex_coord: Some(1), ..Default::default() });
    }
}
