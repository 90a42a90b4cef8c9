//! Characters: triangle meshes with morph targets, materials and textures, in rest pose,
//! and the *topology* that names what can be animated.
//!
//! A character's topology is its ordered list of blendshapes. Each blendshape drives one
//! or more morph targets with a weight (a glTF morph target by name, a VRM expression's
//! binds, or a group from a topology JSON), so names and order are whatever the artist
//! chose.

pub mod gltf_io;
pub mod gltf_plain;
pub mod ktx2;
pub mod portrait;
pub mod shapes;

use glam::{Vec2, Vec3};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

#[derive(Clone, Debug)]
pub struct Texture {
    pub width: u32,
    pub height: u32,
    /// RGBA8, top row first.
    pub rgba: Vec<u8>,
    /// Halved copies (2x2 box filter) down to 1 pixel: a small face on a big texture
    /// atlas samples a level near its screen size, which is both right (no aliasing) and
    /// fast (the texels it reads stay in cache).
    pub mips: Vec<Texture>,
}

impl Texture {
    /// A texture and its mip chain.
    pub fn new(width: u32, height: u32, rgba: Vec<u8>) -> Texture {
        let mut mips: Vec<Texture> = Vec::new();
        let (mut w, mut h) = (width as usize, height as usize);
        while w > 1 || h > 1 {
            let (nw, nh) = ((w / 2).max(1), (h / 2).max(1));
            let from: &[u8] = mips.last().map_or(&rgba, |m| &m.rgba);
            let out = halve(from, (w, h), (nw, nh));
            mips.push(Texture { width: nw as u32, height: nh as u32, rgba: out, mips: Vec::new() });
            (w, h) = (nw, nh);
        }
        Texture { width, height, rgba, mips }
    }

    /// Level `level` of the chain (0: the texture itself; past the end: the smallest).
    pub fn level(&self, level: usize) -> &Texture {
        if level == 0 || self.mips.is_empty() { self } else { &self.mips[(level - 1).min(self.mips.len() - 1)] }
    }

    /// Bilinear sample with wrap-around, (u, v) in glTF convention (v down), RGBA in 0..1.
    #[inline]
    pub fn sample_rgba(&self, u: f32, v: f32) -> glam::Vec4 {
        let (w, h) = (self.width as usize, self.height as usize);
        if w == 0 || h == 0 || self.rgba.len() < w * h * 4 {
            return glam::Vec4::ONE;
        }
        // u - floor(u), not rem_euclid: the sampler runs for every textured pixel and
        // division (float or integer) was most of its cost
        use crate::util::linalg::floor_small;
        let fract = |t: f32| if t.abs() < 1e6 { t - floor_small(t) } else { 0.0 };
        // texel coordinates plus one, in 0.5..=n+0.5 (fract can round up to 1.0): positive,
        // so truncation is floor, and one step of wrap-around on each side suffices
        let (xs, ys) = (fract(u) * w as f32 + 0.5, fract(v) * h as f32 + 0.5);
        // i32: the float conversions of usize cost a branch each
        let (xi, yi) = (xs as i32, ys as i32);
        let (ax, ay) = (xs - xi as f32, ys - yi as f32);
        let (xi, yi) = (xi as usize, yi as usize);
        let (x0, x1) = (if xi == 0 { w - 1 } else { xi - 1 }, if xi >= w { 0 } else { xi });
        let (y0, y1) = (if yi == 0 { h - 1 } else { yi - 1 }, if yi >= h { 0 } else { yi });
        // the four channels of a texel as one vector: the lerps below run on all four at once
        let px = |x: usize, y: usize| {
            let i = (y * w + x) * 4;
            let t: [u8; 4] = self.rgba[i..i + 4].try_into().unwrap_or([0; 4]);
            glam::Vec4::new(t[0] as f32, t[1] as f32, t[2] as f32, t[3] as f32)
        };
        let (p00, p10, p01, p11) = (px(x0, y0), px(x1, y0), px(x0, y1), px(x1, y1));
        let top = p00 + (p10 - p00) * ax;
        let bot = p01 + (p11 - p01) * ax;
        (top + (bot - top) * ay) * (1.0 / 255.0)
    }
}

/// One mip level down: each texel is the rounded mean of the 2x2 block above it (the last
/// row or column counts twice for odd sizes). Row by row: the chain of a 2048-pixel atlas
/// was a noticeable part of loading an avatar.
fn halve(from: &[u8], (w, h): (usize, usize), (nw, nh): (usize, usize)) -> Vec<u8> {
    let mut out = vec![0u8; nw * nh * 4];
    for (y, row) in out.chunks_exact_mut(nw * 4).enumerate() {
        let r0 = &from[(2 * y).min(h - 1) * w * 4..][..w * 4];
        let r1 = &from[(2 * y + 1).min(h - 1) * w * 4..][..w * 4];
        for (x, texel) in row.chunks_exact_mut(4).enumerate() {
            let (a, b) = ((2 * x).min(w - 1) * 4, (2 * x + 1).min(w - 1) * 4);
            for c in 0..4 {
                let sum = r0[a + c] as u32 + r0[b + c] as u32 + r1[a + c] as u32 + r1[b + c] as u32;
                texel[c] = ((sum + 2) / 4) as u8;
            }
        }
    }
    out
}

/// How a material's alpha is used (glTF `alphaMode`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum AlphaMode {
    #[default]
    Opaque,
    /// Drawn where alpha >= the cutoff, not at all elsewhere (cut-out lashes, hair tips).
    Mask(f32),
    /// Composited over what is behind it, after every opaque surface (eye highlights).
    Blend,
}

#[derive(Clone, Debug)]
pub struct Material {
    pub name: String,
    pub base_color: [f32; 4],
    pub texture: Option<usize>,
    pub alpha: AlphaMode,
    /// Flat colour without lighting (KHR_materials_unlit; MToon is drawn this way too).
    pub unlit: bool,
    /// Drawn from behind as well (glTF `doubleSided`); single-sided triangles seen from
    /// behind are culled, as glTF specifies: the back of a head and the inside of a body
    /// cost nothing then.
    pub double_sided: bool,
}

impl Default for Material {
    /// Double-sided: what is built in memory is drawn from both sides; a file's
    /// material says what it wants (glTF's own default is single-sided).
    fn default() -> Self {
        Material { name: String::new(), base_color: [1.0; 4], texture: None, alpha: AlphaMode::Opaque, unlit: false, double_sided: true }
    }
}

/// A morph target as sparse per-vertex offsets (most targets move a small region).
#[derive(Clone, Debug, Default)]
pub struct MorphTarget {
    pub vertices: Vec<u32>,
    pub dpos: Vec<Vec3>,
    pub dnorm: Vec<Vec3>,
}

impl MorphTarget {
    /// From dense offsets, keeping the vertices that move (or whose normal turns).
    pub fn from_dense(dpos: &[Vec3], dnorm: Option<&[Vec3]>) -> MorphTarget {
        let mut t = MorphTarget::default();
        for (i, d) in dpos.iter().enumerate() {
            let n = dnorm.map(|n| n[i]).unwrap_or(Vec3::ZERO);
            if d.length_squared() > 1e-16 || n.length_squared() > 1e-16 {
                t.vertices.push(i as u32);
                t.dpos.push(*d);
                t.dnorm.push(n);
            }
        }
        t
    }
}

/// One drawable piece: a glTF primitive with its mesh's morph targets, in world space.
#[derive(Clone, Debug)]
pub struct Primitive {
    /// Index of the glTF mesh it came from (morph binds refer to meshes).
    pub mesh: usize,
    pub positions: Vec<Vec3>,
    pub normals: Vec<Vec3>,
    pub uvs: Vec<Vec2>,
    /// Linear RGBA per vertex (white when the file has none).
    pub colors: Vec<[f32; 4]>,
    pub indices: Vec<u32>,
    pub material: usize,
    pub targets: Vec<MorphTarget>,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Bind {
    pub mesh: usize,
    pub target: usize,
    pub weight: f32,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Blendshape {
    pub name: String,
    pub binds: Vec<Bind>,
}

#[derive(Clone, Debug)]
pub struct Character {
    pub name: String,
    pub primitives: Vec<Primitive>,
    pub materials: Vec<Material>,
    pub textures: Vec<Texture>,
    /// The topology: animatable blendshapes, in order.
    pub blendshapes: Vec<Blendshape>,
    /// Morph target names per mesh (from `extras.targetNames`, else `morph_<i>`).
    pub target_names: Vec<Vec<String>>,
    /// World position of a head node, when the file has one.
    pub head: Option<Vec3>,
    /// The VRM expressions (1.0) or blend-shape groups (0.x) when the file has them (then
    /// they are also the default topology).
    pub vrm: Option<Vec<Blendshape>>,
}

/// Which of a file's blendshape sets is the topology (`--topology` on the command line).
#[derive(Clone, Debug, PartialEq)]
pub enum TopologyChoice {
    /// The morph targets whose names are ARKit's 52 (in any common spelling).
    Arkit,
    /// The VRM expressions or blend-shape groups.
    Vrm,
    /// Every morph target by name.
    Raw,
    /// These names, from the morph targets or the VRM set.
    Names(Vec<String>),
    /// A topology JSON regrouping morph targets.
    File(std::path::PathBuf),
}

impl std::str::FromStr for TopologyChoice {
    type Err = Error;
    fn from_str(s: &str) -> Result<TopologyChoice> {
        Ok(match s {
            "arkit" => TopologyChoice::Arkit,
            "vrm" => TopologyChoice::Vrm,
            "raw" => TopologyChoice::Raw,
            s if s.trim_start().starts_with('[') => TopologyChoice::Names(
                serde_json::from_str(s).map_err(|e| Error::invalid(format!("--topology as a JSON list of names: {e}")))?,
            ),
            path => TopologyChoice::File(path.into()),
        })
    }
}

/// Geometry after morphing, ready to draw.
pub struct Posed<'a> {
    pub primitive: &'a Primitive,
    pub positions: Vec<Vec3>,
    pub normals: Vec<Vec3>,
}

impl Character {
    pub fn topology(&self) -> Vec<String> {
        self.blendshapes.iter().map(|b| b.name.clone()).collect()
    }

    pub fn blendshape_index(&self, name: &str) -> Option<usize> {
        self.blendshapes.iter().position(|b| b.name == name)
    }

    /// The blendshape a person means by `name`: the one of that exact name, else the only
    /// one whose name is the same under the binding's normalisation (case, a `path.`
    /// prefix, `_L` for `Left`: `mouthSmileLeft` finds a `mouthSmile_L`). None when no
    /// blendshape, or more than one, matches that way.
    pub fn blendshape_named(&self, name: &str) -> Option<usize> {
        if let Some(i) = self.blendshape_index(name) {
            return Some(i);
        }
        let n = crate::anim::binding::normalize(name);
        let mut alike = self.blendshapes.iter().enumerate().filter(|(_, b)| crate::anim::binding::normalize(&b.name) == n).map(|(i, _)| i);
        match (alike.next(), alike.next()) {
            (Some(i), None) => Some(i),
            _ => None,
        }
    }

    /// Checks the invariants every consumer relies on.
    pub fn validate(&self) -> Result<()> {
        let err = |m: String| Error::format(format!("character {}", self.name), m);
        if self.primitives.is_empty() {
            return Err(err("has no triangle mesh".into()));
        }
        if self.blendshapes.is_empty() {
            return Err(err("has no blendshapes (morph targets): nothing to animate".into()));
        }
        for b in &self.blendshapes {
            for bind in &b.binds {
                let ok = self.primitives.iter().any(|p| p.mesh == bind.mesh && bind.target < p.targets.len());
                if !ok || !bind.weight.is_finite() {
                    return Err(err(format!("blendshape {} binds a morph target that does not exist", b.name)));
                }
            }
        }
        for p in &self.primitives {
            let n = p.positions.len();
            if p.normals.len() != n || p.uvs.len() != n || p.colors.len() != n {
                return Err(err("vertex attributes of different lengths".into()));
            }
            if p.indices.iter().any(|&i| i as usize >= n) || p.material >= self.materials.len() {
                return Err(err("index out of range".into()));
            }
            if p.positions.iter().any(|v| !v.is_finite()) {
                return Err(err("non-finite vertex".into()));
            }
            let bad_target = |t: &MorphTarget| {
                t.dpos.len() != t.vertices.len() || t.dnorm.len() != t.vertices.len() || t.vertices.iter().any(|&i| i as usize >= n)
            };
            if p.targets.iter().any(bad_target) {
                return Err(err("morph target offsets out of range of the vertices".into()));
            }
        }
        Ok(())
    }

    /// Per-mesh, per-target weights from blendshape coefficients (one per blendshape).
    pub fn target_weights(&self, coefficients: &[f32]) -> Result<Vec<Vec<f32>>> {
        if coefficients.len() != self.blendshapes.len() {
            return Err(Error::invalid(format!(
                "{} coefficients for a character with {} blendshapes",
                coefficients.len(),
                self.blendshapes.len()
            )));
        }
        if let Some(bad) = coefficients.iter().position(|c| !c.is_finite()) {
            return Err(Error::invalid(format!("coefficient {bad} is not a finite number")));
        }
        let meshes = self.primitives.iter().map(|p| p.mesh).max().map_or(0, |m| m + 1);
        let mut w: Vec<Vec<f32>> = vec![Vec::new(); meshes];
        for p in &self.primitives {
            let len = w[p.mesh].len().max(p.targets.len());
            w[p.mesh].resize(len, 0.0);
        }
        for (b, c) in self.blendshapes.iter().zip(coefficients) {
            for bind in &b.binds {
                w[bind.mesh][bind.target] += c * bind.weight;
            }
        }
        Ok(w)
    }

    /// Applies blendshape coefficients (order of [`Character::topology`]).
    pub fn pose(&self, coefficients: &[f32]) -> Result<Vec<Posed<'_>>> {
        let weights = self.target_weights(coefficients)?;
        Ok(self
            .primitives
            .iter()
            .map(|p| {
                let mut positions = p.positions.clone();
                let mut normals = p.normals.clone();
                for (t, w) in p.targets.iter().zip(&weights[p.mesh]) {
                    if *w == 0.0 {
                        continue;
                    }
                    for ((i, dp), dn) in t.vertices.iter().zip(&t.dpos).zip(&t.dnorm) {
                        positions[*i as usize] += *dp * *w;
                        normals[*i as usize] += *dn * *w;
                    }
                }
                Posed { primitive: p, positions, normals }
            })
            .collect())
    }

    /// Bounding box (min, max) of the vertices that any blendshape moves: the face.
    /// Falls back to the whole character when no vertex moves.
    /// The meshes the blendshapes move (glTF mesh indices).
    pub fn face_meshes(&self) -> std::collections::BTreeSet<usize> {
        self.blendshapes.iter().flat_map(|b| b.binds.iter().map(|x| x.mesh)).collect()
    }

    pub fn face_bounds(&self) -> (Vec3, Vec3) {
        let mut lo = Vec3::splat(f32::INFINITY);
        let mut hi = Vec3::splat(f32::NEG_INFINITY);
        let bound: std::collections::HashSet<(usize, usize)> =
            self.blendshapes.iter().flat_map(|b| b.binds.iter().map(|x| (x.mesh, x.target))).collect();
        for p in &self.primitives {
            for (ti, t) in p.targets.iter().enumerate() {
                if !bound.contains(&(p.mesh, ti)) {
                    continue;
                }
                for (i, d) in t.vertices.iter().zip(&t.dpos) {
                    if d.length_squared() > 1e-12 {
                        lo = lo.min(p.positions[*i as usize]);
                        hi = hi.max(p.positions[*i as usize]);
                    }
                }
            }
        }
        if !lo.is_finite() {
            for p in &self.primitives {
                for v in &p.positions {
                    lo = lo.min(*v);
                    hi = hi.max(*v);
                }
            }
        }
        (lo, hi)
    }

    /// The box to frame for the base model: the head, not only the features that move.
    /// With one mesh (a face mask) that is `face_bounds`. With several (a full avatar):
    /// the meshes whose morph targets are bound (the face mesh, eyes, lashes), unless
    /// they are much larger than the moving region (a single-mesh body); then the moving
    /// region grown by half.
    pub fn head_bounds(&self) -> (Vec3, Vec3) {
        let (lo, hi) = self.face_bounds();
        if self.target_names.len() <= 1 {
            return (lo, hi);
        }
        let bound: std::collections::HashSet<usize> = self.blendshapes.iter().flat_map(|b| b.binds.iter().map(|x| x.mesh)).collect();
        let mut mlo = Vec3::splat(f32::INFINITY);
        let mut mhi = Vec3::splat(f32::NEG_INFINITY);
        for p in self.primitives.iter().filter(|p| bound.contains(&p.mesh)) {
            for v in &p.positions {
                mlo = mlo.min(*v);
                mhi = mhi.max(*v);
            }
        }
        let moved = (hi - lo).max(Vec3::splat(1e-6));
        let mesh = mhi - mlo;
        if mlo.is_finite() && mesh.x <= 2.5 * moved.x && mesh.y <= 2.5 * moved.y {
            (mlo.min(lo), mhi.max(hi))
        } else {
            let (c, half) = ((lo + hi) * 0.5, moved * 0.75);
            (c - half, c + half)
        }
    }

    /// Bounding box of all vertices.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        let mut lo = Vec3::splat(f32::INFINITY);
        let mut hi = Vec3::splat(f32::NEG_INFINITY);
        for p in &self.primitives {
            for v in &p.positions {
                lo = lo.min(*v);
                hi = hi.max(*v);
            }
        }
        (lo, hi)
    }

    /// Picks the topology among the file's sets (see [`TopologyChoice`]).
    pub fn select_topology(&mut self, choice: &TopologyChoice) -> Result<()> {
        let raw = gltf_io::blendshapes_by_target_name(self);
        let picked = match choice {
            TopologyChoice::File(p) => return self.apply_topology(&TopologyFile::load(p)?),
            TopologyChoice::Raw => raw,
            TopologyChoice::Vrm => self.vrm.clone().ok_or_else(|| Error::invalid(format!("{} has no VRM expressions or blend-shape groups", self.name)))?,
            TopologyChoice::Arkit => {
                let arkit: Vec<String> = crate::face::blendshapes::NAMES[1..].iter().chain(&["tongueOut"]).map(|n| crate::anim::binding::normalize(n)).collect();
                let v: Vec<Blendshape> = raw.into_iter().filter(|b| arkit.contains(&crate::anim::binding::normalize(&b.name))).collect();
                if v.is_empty() {
                    return Err(Error::invalid(format!("{} has no morph targets with ARKit names (jawOpen, eyeBlinkLeft, ...)", self.name)));
                }
                v
            }
            TopologyChoice::Names(names) => {
                let pool: Vec<Blendshape> = raw.into_iter().chain(self.vrm.clone().unwrap_or_default()).collect();
                names
                    .iter()
                    .map(|n| pool.iter().find(|b| &b.name == n).cloned().ok_or_else(|| Error::invalid(format!("{} has no blendshape or morph target named {n}", self.name))))
                    .collect::<Result<_>>()?
            }
        };
        self.blendshapes = picked;
        self.blendshapes.retain(|b| !b.binds.is_empty());
        self.validate()
    }

    /// Replaces the topology with groups of morph targets given by name, e.g. to rename
    /// `Face.M_F00_000_Fcl_EYE_Close` to `blink` or to tie two targets to one slider.
    pub fn apply_topology(&mut self, t: &TopologyFile) -> Result<()> {
        if t.format_version != 1 {
            return Err(Error::format("topology", format!("format_version {} (expected 1)", t.format_version)));
        }
        let mut out = Vec::new();
        for g in &t.blendshapes {
            let mut binds = Vec::new();
            for (target, weight) in &g.targets {
                let mut found = false;
                for (mesh, names) in self.target_names.iter().enumerate() {
                    if let Some(ti) = names.iter().position(|n| n == target) {
                        binds.push(Bind { mesh, target: ti, weight: *weight });
                        found = true;
                    }
                }
                if !found {
                    return Err(Error::format("topology", format!("blendshape {}: no morph target named {target}", g.name)));
                }
            }
            out.push(Blendshape { name: g.name.clone(), binds });
        }
        self.blendshapes = out;
        self.validate()
    }
}

/// A topology file: blendshapes as named groups of morph targets with weights.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct TopologyFile {
    pub format_version: u32,
    pub blendshapes: Vec<TopologyGroup>,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct TopologyGroup {
    pub name: String,
    /// Morph target name -> weight.
    pub targets: Vec<(String, f32)>,
}

impl TopologyFile {
    pub fn load(path: &std::path::Path) -> Result<TopologyFile> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        serde_json::from_str(&text).map_err(|e| Error::format(path.display().to_string(), e.to_string()))
    }
}

/// Loads a character from a `.glb`, `.gltf` or `.vrm` file, optionally regrouped by a
/// topology JSON.
pub fn load(path: &std::path::Path, topology: Option<&std::path::Path>) -> Result<Character> {
    load_with(path, topology.map(|t| TopologyChoice::File(t.to_path_buf())).as_ref())
}

/// Loads a character with the topology `choice` (None: the file's default).
pub fn load_with(path: &std::path::Path, choice: Option<&TopologyChoice>) -> Result<Character> {
    let mut c = gltf_io::load(path)?;
    if let Some(t) = choice {
        c.select_topology(t)?;
    }
    c.validate()?;
    Ok(c)
}

#[cfg(test)]
mod tests {
    use super::Texture;
    use glam::Vec4;

    /// 2x1: red, then blue (alpha 255, 0).
    fn two_texels() -> Texture {
        Texture::new(2, 1, vec![255, 0, 0, 255, 0, 0, 255, 0])
    }

    fn close(a: Vec4, b: Vec4) -> bool {
        (a - b).abs().max_element() < 1e-6
    }

    #[test]
    fn texel_centres_read_their_texel_and_edges_wrap_to_the_other_side() {
        let t = two_texels();
        let (red, blue) = (Vec4::new(1.0, 0.0, 0.0, 1.0), Vec4::new(0.0, 0.0, 1.0, 0.0));
        assert!(close(t.sample_rgba(0.25, 0.5), red));
        assert!(close(t.sample_rgba(0.75, 0.5), blue));
        // the left and right edges lie halfway between the last texel and the first
        let half = (red + blue) * 0.5;
        for u in [0.0, 1.0, -1.0, 2.0, 1.0 - 1e-8, -1e-8] {
            assert!(close(t.sample_rgba(u, 0.5), half), "u {u}: {:?}", t.sample_rgba(u, 0.5));
        }
        // whole turns of u change nothing
        assert!(close(t.sample_rgba(3.25, 0.5), red));
        assert!(close(t.sample_rgba(-0.75, 0.5), red));
    }

    #[test]
    fn each_mip_level_is_the_rounded_mean_of_the_blocks_above_it() {
        // 3x2, grey levels 0 10 20 / 30 40 50 (alpha 255): odd width repeats the last column
        let grey: Vec<u8> = [0u8, 10, 20, 30, 40, 50].iter().flat_map(|&g| [g, g, g, 255]).collect();
        let t = Texture::new(3, 2, grey);
        assert_eq!(t.mips.iter().map(|m| (m.width, m.height)).collect::<Vec<_>>(), vec![(1, 1)]);
        // the 2x2 block of the first two columns: (0 + 10 + 30 + 40 + 2) / 4 = 20
        assert_eq!(t.mips[0].rgba, vec![20, 20, 20, 255]);
        let t = Texture::new(4, 1, vec![0, 0, 0, 0, 4, 4, 4, 4, 8, 8, 8, 8, 13, 13, 13, 13]);
        assert_eq!(t.mips.iter().map(|m| (m.width, m.height)).collect::<Vec<_>>(), vec![(2, 1), (1, 1)]);
        assert_eq!(t.mips[0].rgba, vec![2, 2, 2, 2, 11, 11, 11, 11]);
        assert_eq!(t.level(2).rgba, vec![7, 7, 7, 7]);
        assert_eq!(t.level(9).width, 1, "past the end: the smallest");
    }

    #[test]
    fn unusable_coordinates_and_textures_give_a_colour_not_a_panic() {
        let t = two_texels();
        for (u, v) in [(f32::NAN, 0.5), (f32::INFINITY, 0.5), (0.5, f32::NEG_INFINITY), (1e9, -1e9)] {
            assert!(t.sample_rgba(u, v).is_finite(), "({u}, {v})");
        }
        let empty = Texture { width: 4, height: 4, rgba: vec![], mips: vec![] };
        assert_eq!(empty.sample_rgba(0.5, 0.5), Vec4::ONE);
    }
}
