//! A compact software rasteriser for characters: perspective camera that frames the face,
//! z-buffer, perspective-correct texturing, Lambert lighting, RGBA8 out. Deterministic:
//! the same inputs give the same bytes.

use glam::{Mat4, Quat, Vec2, Vec3, Vec4};

use crate::synth::character::{AlphaMode, Character};
use crate::error::{Error, Result};
use crate::util::linalg::{ceil_small, floor_small};

#[derive(Clone, Copy, Debug)]
pub struct Camera {
    pub eye: Vec3,
    pub target: Vec3,
    pub up: Vec3,
    /// Vertical field of view, radians.
    pub fov_y: f32,
}

impl Camera {
    /// A front camera (looking down -z, glTF's convention for a character's front) that
    /// frames the head (`Character::head_bounds`), with `margin` times its size around
    /// it: whatever the body around it, the dataset sees the head at one size.
    pub fn front_of_face(c: &Character, margin: f32) -> Camera {
        let (lo, hi) = c.head_bounds();
        let centre = (lo + hi) * 0.5;
        let size = (hi - lo).truncate().max_element().max(1e-3) * margin;
        let fov_y = 30f32.to_radians();
        // far enough that the box's front face fills `size` of the view
        let dist = size * 0.5 / (fov_y * 0.5).tan() + (hi.z - centre.z);
        Camera { eye: centre + Vec3::new(0.0, 0.0, dist), target: centre, up: Vec3::Y, fov_y }
    }

    /// Where a world point lands in a picture rendered with `o` (pixels, y down), as the
    /// renderer projects it (head rotation about the camera target included).
    pub fn project(&self, p: Vec3, o: &RenderOptions) -> Option<Vec2> {
        let view = Mat4::look_at_rh(self.eye, self.target, self.up);
        let proj = Mat4::perspective_rh(self.fov_y, o.width as f32 / o.height as f32, 0.01, 100.0);
        let v = o.head_rotation * (p - self.target) + self.target;
        let clip = proj * view * v.extend(1.0);
        if clip.w <= 1e-4 {
            return None;
        }
        let ndc = clip.truncate() / clip.w;
        Some(Vec2::new((ndc.x * 0.5 + 0.5) * o.width as f32, (0.5 - ndc.y * 0.5) * o.height as f32))
    }

    /// The landmark model's region for the face of `c` in a picture rendered with `o`:
    /// the projected box of what the blendshapes move, square, `fit.scale` times its size
    /// (MediaPipe enlarges a detection 1.5 times), moved down the face by `fit.shift` of
    /// its size, turned with the head's roll. What the detector would have to find, known
    /// from the geometry; `RoiFit` is chosen once on the rest pose (`dataset`).
    pub fn face_roi(&self, c: &Character, o: &RenderOptions, fit: RoiFit) -> Option<crate::face::roi::Roi> {
        let (lo, hi) = c.face_bounds();
        let mut min = Vec2::splat(f32::INFINITY);
        let mut max = Vec2::splat(f32::NEG_INFINITY);
        for k in 0..8 {
            let corner = Vec3::new(if k & 1 == 0 { lo.x } else { hi.x }, if k & 2 == 0 { lo.y } else { hi.y }, if k & 4 == 0 { lo.z } else { hi.z });
            let q = self.project(corner, o)?;
            min = min.min(q);
            max = max.max(q);
        }
        let centre = (lo + hi) * 0.5;
        let half = Vec3::new((hi.x - lo.x) * 0.5, 0.0, 0.0);
        let (from, to) = (self.project(centre - half, o)?, self.project(centre + half, o)?);
        let mut roi = crate::face::roi::Roi::around_box(min, max, from, to, fit.scale);
        let side = max - min;
        let down = Vec2::new(-roi.rotation.sin(), roi.rotation.cos());
        roi.center += down * (fit.shift * side.max_element());
        (roi.size.is_finite() && roi.size > 4.0).then_some(roi)
    }
}

/// How the known face region is drawn around the projected face box.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RoiFit {
    pub scale: f32,
    pub shift: f32,
}

impl RoiFit {
    /// The candidates tried on a character's rest pose: MediaPipe's 1.5 first.
    pub const CANDIDATES: [RoiFit; 9] = [
        RoiFit { scale: 1.5, shift: 0.0 },
        RoiFit { scale: 1.8, shift: 0.0 },
        RoiFit { scale: 2.1, shift: 0.0 },
        RoiFit { scale: 1.5, shift: 0.1 },
        RoiFit { scale: 1.8, shift: 0.1 },
        RoiFit { scale: 2.1, shift: 0.1 },
        RoiFit { scale: 1.5, shift: -0.1 },
        RoiFit { scale: 1.8, shift: -0.1 },
        RoiFit { scale: 1.3, shift: 0.0 },
    ];
}

#[derive(Clone, Debug)]
pub struct RenderOptions {
    pub width: u32,
    pub height: u32,
    pub background: [u8; 3],
    /// Direction towards the light (world space).
    pub light_dir: Vec3,
    pub ambient: f32,
    pub diffuse: f32,
    /// Rotation of the head about the camera target (yaw/pitch/roll jitter).
    pub head_rotation: Quat,
    /// Draw only pixels x0..x1, y0..y1 (`[x0, y0, x1, y1]`, ends exclusive); the rest stays
    /// background. Pixels inside come out exactly as in the whole picture (but for a look's
    /// blur, which reads only the region, on its outermost pixels), so a reader that only
    /// looks there (the landmark model's region) can skip the rest. None: all of them.
    pub scissor: Option<[u32; 4]>,
    /// How the picture comes out of a camera (`Look`), applied after drawing; None: as drawn.
    pub look: Option<Look>,
}

/// A camera's rendition of the drawn picture: a blur (a slightly soft lens or focus), a
/// tone curve (exposure, contrast, gamma) and sensor noise. Training renders vary it so
/// that an adapter does not learn how the base model reads one exact picture quality.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Look {
    /// Out = (in^gamma - 0.5) * contrast + 0.5 + brightness, on values in 0..1.
    pub gamma: f32,
    pub contrast: f32,
    pub brightness: f32,
    /// Standard deviation of the noise added to each value, in 0..255 steps.
    pub noise: f32,
    /// A 3x3 binomial blur before the tone curve.
    pub blur: bool,
    /// The noise's seed: the same look gives the same picture.
    pub seed: u64,
}

impl Look {
    /// Applies the look to the pixels of `img` within `x0..x1, y0..y1`.
    fn apply(&self, img: &mut Rgba, (x0, x1, y0, y1): (usize, usize, usize, usize)) {
        let w = img.width as usize;
        if self.blur && x1 > x0 && y1 > y0 {
            // separable [1 2 1] / 4, edges clamped to the region
            let (rw, rh) = (x1 - x0, y1 - y0);
            let mut tmp = vec![0u16; rw * rh * 3];
            for y in 0..rh {
                for x in 0..rw {
                    let at = |xx: usize| &img.data[((y0 + y) * w + x0 + xx) * 4..][..3];
                    let (l, c, r) = (at(x.saturating_sub(1)), at(x), at((x + 1).min(rw - 1)));
                    for ch in 0..3 {
                        tmp[(y * rw + x) * 3 + ch] = l[ch] as u16 + 2 * c[ch] as u16 + r[ch] as u16;
                    }
                }
            }
            for y in 0..rh {
                let (u, d) = (y.saturating_sub(1), (y + 1).min(rh - 1));
                for x in 0..rw {
                    for ch in 0..3 {
                        let v = tmp[(u * rw + x) * 3 + ch] as u32 + 2 * tmp[(y * rw + x) * 3 + ch] as u32 + tmp[(d * rw + x) * 3 + ch] as u32;
                        img.data[((y0 + y) * w + x0 + x) * 4 + ch] = ((v + 8) / 16) as u8;
                    }
                }
            }
        }
        let curve: Vec<f32> = (0..256).map(|v| ((v as f32 / 255.0).powf(self.gamma) - 0.5) * self.contrast * 255.0 + 127.5 + self.brightness * 255.0).collect();
        // noise from a hash of the seed and the pixel, so that a pixel's noise does not
        // depend on which region was drawn; the sum of two uniforms, scaled to the
        // standard deviation asked for
        let spread = self.noise * 6f32.sqrt();
        let two_uniforms = |k: u64| {
            let h = crate::util::rng::Rng::for_item(self.seed, k).next_u64();
            let unit = |bits: u64| (bits & 0xff_ffff) as f32 / (1u64 << 24) as f32;
            unit(h >> 40) + unit(h)
        };
        for y in y0..y1 {
            for x in x0..x1 {
                for ch in 0..3 {
                    let i = (y * w + x) * 4 + ch;
                    let n = if self.noise > 0.0 { (two_uniforms(i as u64) - 1.0) * spread } else { 0.0 };
                    img.data[i] = (curve[img.data[i] as usize] + n).round().clamp(0.0, 255.0) as u8;
                }
            }
        }
    }
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            width: 256,
            height: 256,
            background: [60, 64, 72],
            light_dir: Vec3::new(0.3, 0.4, 1.0).normalize(),
            ambient: 0.72,
            diffuse: 0.35,
            head_rotation: Quat::IDENTITY,
            scissor: None,
            look: None,
        }
    }
}

/// An RGBA8 picture, top row first.
#[derive(Clone, Debug)]
pub struct Rgba {
    pub width: u32,
    pub height: u32,
    pub data: Vec<u8>,
}

impl Rgba {
    pub fn frame(&self) -> crate::face::frame::Frame<'_> {
        crate::face::frame::Frame::new(&self.data, self.width, self.height, self.width as usize * 4, crate::face::frame::PixelFormat::Rgba8, false)
            .expect("render output is consistent")
    }

    pub fn save_png(&self, path: &std::path::Path) -> Result<()> {
        crate::util::fsutil::write_atomic_with(path, |w| {
            image::ImageEncoder::write_image(image::codecs::png::PngEncoder::new(w), &self.data, self.width, self.height, image::ExtendedColorType::Rgba8)
                .map_err(std::io::Error::other)
        })
    }
}

/// Reusable buffers; one per thread.
#[derive(Default)]
pub struct Renderer {
    depth: Vec<f32>,
    tiles: DepthTiles,
    /// The pixels this render draws: x0, x1, y0, y1 (ends exclusive).
    clip: (usize, usize, usize, usize),
}

/// The farthest depth in each 8x8 tile of the z-buffer (infinite while any of its pixels
/// is uncovered), kept lazily: a triangle nearer than none of the tiles under it is
/// hidden and skipped whole. Layered hair (tens of thousands of cards, most behind the
/// face or other hair) costs most of a render without it.
#[derive(Default)]
struct DepthTiles {
    across: usize,
    far: Vec<f32>,
    stale: Vec<bool>,
}

const TILE: usize = 8;

impl DepthTiles {
    fn reset(&mut self, w: usize, h: usize) {
        self.across = w.div_ceil(TILE);
        let n = self.across * h.div_ceil(TILE);
        self.far.clear();
        self.far.resize(n, f32::INFINITY);
        self.stale.clear();
        self.stale.resize(n, false);
    }

    /// Whether anything at depth `z` could show inside pixels x0..x1, y0..y1.
    fn may_show(&mut self, depth: &[f32], (w, h): (usize, usize), (x0, x1, y0, y1): (usize, usize, usize, usize), z: f32) -> bool {
        for ty in y0 / TILE..=(y1 - 1) / TILE {
            for tx in x0 / TILE..=(x1 - 1) / TILE {
                let t = ty * self.across + tx;
                if self.stale[t] {
                    // eight lanes of running maxima, one per column: the compiler turns
                    // the whole scan into a few vector max instructions
                    let mut lanes = [f32::NEG_INFINITY; TILE];
                    let (c0, c1) = (tx * TILE, ((tx + 1) * TILE).min(w));
                    for y in ty * TILE..((ty + 1) * TILE).min(h) {
                        let row = &depth[y * w + c0..y * w + c1];
                        if let Ok(row) = <&[f32; TILE]>::try_from(row) {
                            for i in 0..TILE {
                                lanes[i] = if row[i] > lanes[i] { row[i] } else { lanes[i] };
                            }
                        } else {
                            for (i, &d) in row.iter().enumerate() {
                                lanes[i] = if d > lanes[i] { d } else { lanes[i] };
                            }
                        }
                    }
                    let far = lanes.iter().fold(f32::NEG_INFINITY, |m, &d| if d > m { d } else { m });
                    self.far[t] = far;
                    self.stale[t] = false;
                }
                if z < self.far[t] {
                    return true;
                }
            }
        }
        false
    }

    fn written(&mut self, x: usize, y: usize) {
        self.stale[(y / TILE) * self.across + x / TILE] = true;
    }
}

#[derive(Clone, Copy)]
struct ScreenVertex {
    /// Pixel position and 1/w.
    x: f32,
    y: f32,
    inv_w: f32,
    z: f32,
}

impl Renderer {
    pub fn new() -> Renderer {
        Renderer::default()
    }

    pub fn render(&mut self, c: &Character, coefficients: &[f32], camera: &Camera, o: &RenderOptions) -> Result<Rgba> {
        self.render_posed(c, &c.pose(coefficients)?, camera, o)
    }

    /// The same from the character already posed (`Character::pose`), for a caller that
    /// also needs the posed vertices.
    pub fn render_posed(&mut self, c: &Character, posed: &[crate::synth::character::Posed], camera: &Camera, o: &RenderOptions) -> Result<Rgba> {
        if o.width == 0 || o.height == 0 || o.width > 8192 || o.height > 8192 {
            return Err(Error::invalid(format!("render size {}x{} (1..=8192)", o.width, o.height)));
        }
        let (w, h) = (o.width as usize, o.height as usize);
        let mut out = Rgba { width: o.width, height: o.height, data: Vec::with_capacity(w * h * 4) };
        for _ in 0..w * h {
            out.data.extend_from_slice(&[o.background[0], o.background[1], o.background[2], 255]);
        }
        self.depth.clear();
        self.depth.resize(w * h, f32::INFINITY);
        self.tiles.reset(w, h);
        self.clip = match o.scissor {
            Some([x0, y0, x1, y1]) => ((x0 as usize).min(w), (x1 as usize).min(w), (y0 as usize).min(h), (y1 as usize).min(h)),
            None => (0, w, 0, h),
        };
        if self.clip.0 >= self.clip.1 || self.clip.2 >= self.clip.3 {
            return Err(Error::invalid(format!("scissor {:?} holds no pixel of a {}x{} picture", o.scissor, o.width, o.height)));
        }
        let (cx0, cx1, cy0, cy1) = (self.clip.0 as f32, self.clip.1 as f32, self.clip.2 as f32, self.clip.3 as f32);
        let view = Mat4::look_at_rh(camera.eye, camera.target, camera.up);
        let proj = Mat4::perspective_rh(camera.fov_y, o.width as f32 / o.height as f32, 0.01, 100.0);
        let vp = proj * view;
        let pivot = camera.target;
        let light = o.light_dir.normalize_or(Vec3::Z);

        let prepared: Vec<Prepared> = posed
            .iter()
            .map(|p| {
                let normals: Vec<Vec3> = p.normals.iter().map(|&n| (o.head_rotation * n).normalize_or_zero()).collect();
                let screen: Vec<Option<ScreenVertex>> = p
                    .positions
                    .iter()
                    .map(|&v| {
                        let v = o.head_rotation * (v - pivot) + pivot;
                        let clip: Vec4 = vp * v.extend(1.0);
                        if clip.w <= 1e-4 {
                            return None;
                        }
                        let inv_w = 1.0 / clip.w;
                        let ndc = clip.truncate() * inv_w;
                        Some(ScreenVertex { x: (ndc.x * 0.5 + 0.5) * w as f32, y: (0.5 - ndc.y * 0.5) * h as f32, inv_w, z: ndc.z })
                    })
                    .collect();
                Prepared { primitive: p.primitive, normals, screen }
            })
            .collect();
        let shading = Shading { light, ambient: o.ambient, diffuse: o.diffuse };
        // opaque and cut-out surfaces first, writing depth, near to far (hidden layers of
        // hair then fail the depth test before they are textured); triangles wholly
        // outside the picture are dropped here
        // Each kept triangle's corners are copied out in file order: the draw order below
        // jumps across the mesh, and one record per triangle is one cache miss, not four.
        let mut solid: Vec<Corners> = Vec::new();
        let mut order: Vec<u64> = Vec::new();
        for (pi, p) in prepared.iter().enumerate() {
            let mat = &c.materials[p.primitive.material];
            if mat.alpha == AlphaMode::Blend {
                continue;
            }
            for (ti, t) in p.primitive.indices.chunks_exact(3).enumerate() {
                let Some(k) = Corners::of(p, pi, ti, t) else { continue };
                let [a, b, cc] = &k.v;
                if a.x.max(b.x).max(cc.x) < cx0 || a.y.max(b.y).max(cc.y) < cy0 || a.x.min(b.x).min(cc.x) > cx1 || a.y.min(b.y).min(cc.y) > cy1 {
                    continue;
                }
                if !mat.double_sided && !faces_camera(a, b, cc) {
                    continue;
                }
                order.push(depth_key(a.z.min(b.z).min(cc.z)) << 32 | solid.len() as u64);
                solid.push(k);
            }
        }
        // by depth, then by where the triangle is in the file: the same bytes every time
        order.sort_unstable();
        for &k in &order {
            self.triangle(&mut out, c, &prepared, &solid[(k & u32::MAX as u64) as usize], &shading, false);
        }
        // then blended ones, far to near, over them (depth tested, not written)
        let mut blended: Vec<(f32, Corners)> = Vec::new();
        for (pi, p) in prepared.iter().enumerate() {
            let mat = &c.materials[p.primitive.material];
            if mat.alpha != AlphaMode::Blend {
                continue;
            }
            for (ti, t) in p.primitive.indices.chunks_exact(3).enumerate() {
                let Some(k) = Corners::of(p, pi, ti, t) else { continue };
                let [a, b, cc] = &k.v;
                if !mat.double_sided && !faces_camera(a, b, cc) {
                    continue;
                }
                blended.push((a.z + b.z + cc.z, k));
            }
        }
        blended.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.primitive.cmp(&b.1.primitive)).then(a.1.triangle.cmp(&b.1.triangle)));
        for (_, k) in &blended {
            self.triangle(&mut out, c, &prepared, k, &shading, true);
        }
        if let Some(look) = &o.look {
            look.apply(&mut out, self.clip);
        }
        Ok(out)
    }
}

/// A depth as a key that sorts like it (IEEE bits, sign-folded), in the high half of a
/// u64 whose low half is the triangle's place in the file.
fn depth_key(z: f32) -> u64 {
    let b = z.to_bits();
    (if b >> 31 == 1 { !b } else { b | 1 << 31 }) as u64
}

/// Whether a triangle shows its front: glTF's front faces wind counter-clockwise, which
/// on screen (y down) is a negative signed area.
fn faces_camera(a: &ScreenVertex, b: &ScreenVertex, c: &ScreenVertex) -> bool {
    (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x) < 0.0
}

/// A triangle's screen corners and where it is in the character.
struct Corners {
    v: [ScreenVertex; 3],
    primitive: u32,
    triangle: u32,
}

impl Corners {
    /// None when a corner is behind the eye.
    fn of(p: &Prepared, pi: usize, ti: usize, t: &[u32]) -> Option<Corners> {
        let [Some(a), Some(b), Some(cc)] = [p.screen[t[0] as usize], p.screen[t[1] as usize], p.screen[t[2] as usize]] else { return None };
        Some(Corners { v: [a, b, cc], primitive: pi as u32, triangle: ti as u32 })
    }
}

struct Prepared<'a> {
    primitive: &'a crate::synth::character::Primitive,
    normals: Vec<Vec3>,
    screen: Vec<Option<ScreenVertex>>,
}

#[derive(Clone, Copy)]
struct Setup<'t> {
    tex: Option<&'t crate::synth::character::Texture>,
    uv: [Vec2; 3],
    n: [Vec3; 3],
    col: [Vec4; 3],
}

struct Shading {
    light: Vec3,
    ambient: f32,
    diffuse: f32,
}

impl Renderer {
    /// Rasterises one triangle: perspective-correct attributes, z-buffer, the material's
    /// alpha mode (`blend`: composite over the picture without writing depth).
    fn triangle(&mut self, out: &mut Rgba, c: &Character, prepared: &[Prepared], k: &Corners, s: &Shading, blend: bool) {
        let (w, h) = (out.width as usize, out.height as usize);
        let [a, b, cc] = &k.v;
        let area = (b.x - a.x) * (cc.y - a.y) - (b.y - a.y) * (cc.x - a.x);
        if area.abs() < 1e-9 {
            return;
        }
        // clamped to the drawn pixels first: the inline rounding needs |x| < 2^31
        let (sx0, sx1, sy0, sy1) = self.clip;
        let x0 = floor_small(a.x.min(b.x).min(cc.x).clamp(sx0 as f32, sx1 as f32)) as usize;
        let x1 = (ceil_small(a.x.max(b.x).max(cc.x).clamp(sx0 as f32, sx1 as f32)) as usize).min(sx1);
        let y0 = floor_small(a.y.min(b.y).min(cc.y).clamp(sy0 as f32, sy1 as f32)) as usize;
        let y1 = (ceil_small(a.y.max(b.y).max(cc.y).clamp(sy0 as f32, sy1 as f32)) as usize).min(sy1);
        if x0 >= x1 || y0 >= y1 {
            return;
        }
        if !self.tiles.may_show(&self.depth, (w, h), (x0, x1, y0, y1), a.z.min(b.z).min(cc.z)) {
            return;
        }
        let inv_area = 1.0 / area;
        let p = &prepared[k.primitive as usize];
        let prim = p.primitive;
        let mat = &c.materials[prim.material];
        let tex = mat.texture.and_then(|t| c.textures.get(t));
        let t = &prim.indices[k.triangle as usize * 3..k.triangle as usize * 3 + 3];
        let (ia, ib, ic) = (t[0] as usize, t[1] as usize, t[2] as usize);
        // set up on the first pixel that passes the depth test: most triangles of a dense
        // avatar (hair strands behind hair) never get one
        let setup = || {
            // the mip level whose texels are about the size of this triangle's pixels
            let tex = tex.map(|t| {
                let (du, dv) = (prim.uvs[ib] - prim.uvs[ia], prim.uvs[ic] - prim.uvs[ia]);
                let texels = (du.x * dv.y - du.y * dv.x).abs() * (t.width as f32 * t.height as f32);
                let ratio = (texels / area.abs().max(1e-6)).sqrt();
                t.level(if ratio > 1.0 { ratio.log2().floor() as usize } else { 0 })
            });
            // attributes pre-divided by w for perspective-correct interpolation
            Setup {
                tex,
                uv: [prim.uvs[ia] * a.inv_w, prim.uvs[ib] * b.inv_w, prim.uvs[ic] * cc.inv_w],
                n: [p.normals[ia] * a.inv_w, p.normals[ib] * b.inv_w, p.normals[ic] * cc.inv_w],
                col: [Vec4::from(prim.colors[ia]) * a.inv_w, Vec4::from(prim.colors[ib]) * b.inv_w, Vec4::from(prim.colors[ic]) * cc.inv_w],
            }
        };
        let mut st: Option<Setup> = None;
        // the row's span inside the triangle: each barycentric is linear in px,
        // (k + px d) / area, so its sign bounds px (thin hair cards would otherwise
        // cost their whole bounding box); k is linear in py, and 1/d is per triangle
        let edges = [(b.y - cc.y, b.x * cc.y - b.y * cc.x, cc.x - b.x), (cc.y - a.y, cc.x * a.y - cc.y * a.x, a.x - cc.x)];
        let d = [edges[0].0, edges[1].0, a.y - b.y];
        let side = d.map(|d| d * inv_area);
        let inv_d = d.map(|d| if d != 0.0 { 1.0 / d } else { 0.0 });
        for y in y0..y1 {
            let py = y as f32 + 0.5;
            let k0 = edges[0].1 + py * edges[0].2;
            let k1 = edges[1].1 + py * edges[1].2;
            let (mut lo, mut hi) = (x0 as f32 + 0.5, x1 as f32 - 0.5);
            for (e, k) in [k0, k1, area - k0 - k1].into_iter().enumerate() {
                if side[e] > 0.0 {
                    lo = lo.max(-k * inv_d[e]);
                } else if side[e] < 0.0 {
                    hi = hi.min(-k * inv_d[e]);
                } else if k * inv_area < 0.0 {
                    hi = lo - 1.0;
                }
            }
            if !(hi >= lo) {
                continue;
            }
            // pixel centres x + 0.5 in [lo, hi], with a hair of slack for rounding; the
            // exact test below decides
            let xs = ceil_small((lo - 0.5 - 1e-3).max(x0 as f32)) as usize;
            let xe = (floor_small((hi - 0.5 + 1e-3).min(x1 as f32)) + 1.0).clamp(0.0, x1 as f32) as usize;
            for x in xs..xe.max(xs) {
                let px = x as f32 + 0.5;
                let l0 = ((b.x - px) * (cc.y - py) - (b.y - py) * (cc.x - px)) * inv_area;
                let l1 = ((cc.x - px) * (a.y - py) - (cc.y - py) * (a.x - px)) * inv_area;
                let l2 = 1.0 - l0 - l1;
                if l0 < 0.0 || l1 < 0.0 || l2 < 0.0 {
                    continue;
                }
                let z = l0 * a.z + l1 * b.z + l2 * cc.z;
                let di = y * w + x;
                if z >= self.depth[di] {
                    continue;
                }
                let iw = 1.0 / (l0 * a.inv_w + l1 * b.inv_w + l2 * cc.inv_w);
                let Setup { tex, uv: [ua, ub, uc], n: [na, nb, nc], col: [ca, cb, ccol] } = *st.get_or_insert_with(setup);
                let uv: Vec2 = (ua * l0 + ub * l1 + uc * l2) * iw;
                let vc = (ca * l0 + cb * l1 + ccol * l2) * iw;
                let base = match tex {
                    Some(t) => t.sample_rgba(uv.x, uv.y),
                    None => Vec4::ONE,
                };
                let alpha = (base.w * mat.base_color[3] * vc.w).clamp(0.0, 1.0);
                match mat.alpha {
                    AlphaMode::Mask(cutoff) if alpha < cutoff => continue,
                    AlphaMode::Blend if alpha <= 1.0 / 255.0 => continue,
                    _ => {}
                }
                let shade = if mat.unlit {
                    1.0
                } else {
                    let n = ((na * l0 + nb * l1 + nc * l2) * iw).normalize_or(Vec3::Z);
                    s.ambient + s.diffuse * n.dot(s.light).abs()
                };
                let oi = di * 4;
                let keep = if blend { alpha } else { 1.0 };
                let v = (base * Vec4::from(mat.base_color) * vc * shade).clamp(Vec4::ZERO, Vec4::ONE) * 255.0;
                let dst = Vec4::new(out.data[oi] as f32, out.data[oi + 1] as f32, out.data[oi + 2] as f32, 0.0);
                let mixed = v * keep + dst * (1.0 - keep) + 0.5;
                out.data[oi] = mixed.x as u8;
                out.data[oi + 1] = mixed.y as u8;
                out.data[oi + 2] = mixed.z as u8;
                if !blend {
                    self.depth[di] = z;
                    self.tiles.written(x, y);
                }
            }
        }
    }
}

/// Pastes equally sized pictures into a grid, row by row.
pub fn grid(tiles: &[Rgba], columns: usize, gap: u32, background: [u8; 3]) -> Result<Rgba> {
    let first = tiles.first().ok_or_else(|| Error::invalid("no tiles"))?;
    let (tw, th) = (first.width, first.height);
    if tiles.iter().any(|t| t.width != tw || t.height != th) || columns == 0 {
        return Err(Error::invalid("tiles must share one size"));
    }
    let rows = tiles.len().div_ceil(columns);
    let (w, h) = (columns as u32 * (tw + gap) + gap, rows as u32 * (th + gap) + gap);
    let mut data: Vec<u8> = (0..w * h).flat_map(|_| [background[0], background[1], background[2], 255]).collect();
    for (k, t) in tiles.iter().enumerate() {
        let (ox, oy) = (gap + (k % columns) as u32 * (tw + gap), gap + (k / columns) as u32 * (th + gap));
        for y in 0..th {
            let src = (y * tw * 4) as usize;
            let dst = (((oy + y) * w + ox) * 4) as usize;
            data[dst..dst + (tw * 4) as usize].copy_from_slice(&t.data[src..src + (tw * 4) as usize]);
        }
    }
    Ok(Rgba { width: w, height: h, data })
}

/// One tile per blendshape at full weight (the first tile is the rest pose), so a person
/// can see that every blendshape moves the face.
pub fn contact_sheet(c: &Character, tile: u32, columns: usize) -> Result<Rgba> {
    let camera = Camera::front_of_face(c, 1.35);
    let o = RenderOptions { width: tile, height: tile, ..Default::default() };
    let mut r = Renderer::new();
    let n = c.blendshapes.len();
    let mut tiles = vec![r.render(c, &vec![0.0; n], &camera, &o)?];
    for i in 0..n {
        let mut w = vec![0.0; n];
        w[i] = 1.0;
        tiles.push(r.render(c, &w, &camera, &o)?);
    }
    grid(&tiles, columns, 2, [20, 20, 24])
}
