//! A compact software rasteriser for characters: perspective camera that frames the face,
//! z-buffer, perspective-correct texturing, Lambert lighting, RGBA8 out. Deterministic:
//! the same inputs give the same bytes.

use glam::{Mat4, Quat, Vec2, Vec3, Vec4};

use crate::character::Character;
use crate::error::{Error, Result};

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
    /// frames the face: the box of the vertices the blendshapes move (or the head node),
    /// with `margin` times its size around it.
    pub fn front_of_face(c: &Character, margin: f32) -> Camera {
        let (lo, hi) = c.face_bounds();
        let centre = (lo + hi) * 0.5;
        let size = (hi - lo).truncate().max_element().max(1e-3) * margin;
        let fov_y = 30f32.to_radians();
        // far enough that the box's front face fills `size` of the view
        let dist = size * 0.5 / (fov_y * 0.5).tan() + (hi.z - centre.z);
        Camera { eye: centre + Vec3::new(0.0, 0.0, dist), target: centre, up: Vec3::Y, fov_y }
    }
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
    pub fn frame(&self) -> crate::frame::Frame<'_> {
        crate::frame::Frame::new(&self.data, self.width, self.height, self.width as usize * 4, crate::frame::PixelFormat::Rgba8, false)
            .expect("render output is consistent")
    }

    pub fn save_png(&self, path: &std::path::Path) -> Result<()> {
        crate::fsutil::write_atomic_with(path, |w| {
            image::ImageEncoder::write_image(image::codecs::png::PngEncoder::new(w), &self.data, self.width, self.height, image::ExtendedColorType::Rgba8)
                .map_err(std::io::Error::other)
        })
    }
}

/// Reusable buffers; one per thread.
#[derive(Default)]
pub struct Renderer {
    depth: Vec<f32>,
}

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
        if o.width == 0 || o.height == 0 || o.width > 8192 || o.height > 8192 {
            return Err(Error::invalid(format!("render size {}x{} (1..=8192)", o.width, o.height)));
        }
        let posed = c.pose(coefficients)?;
        let (w, h) = (o.width as usize, o.height as usize);
        let mut out = Rgba { width: o.width, height: o.height, data: Vec::with_capacity(w * h * 4) };
        for _ in 0..w * h {
            out.data.extend_from_slice(&[o.background[0], o.background[1], o.background[2], 255]);
        }
        self.depth.clear();
        self.depth.resize(w * h, f32::INFINITY);
        let view = Mat4::look_at_rh(camera.eye, camera.target, camera.up);
        let proj = Mat4::perspective_rh(camera.fov_y, o.width as f32 / o.height as f32, 0.01, 100.0);
        let vp = proj * view;
        let pivot = camera.target;
        let light = o.light_dir.normalize_or(Vec3::Z);

        for p in &posed {
            let prim = p.primitive;
            let mat = &c.materials[prim.material];
            let tex = mat.texture.and_then(|t| c.textures.get(t));
            let world: Vec<Vec3> = p.positions.iter().map(|&v| o.head_rotation * (v - pivot) + pivot).collect();
            let normals: Vec<Vec3> = p.normals.iter().map(|&n| (o.head_rotation * n).normalize_or_zero()).collect();
            let screen: Vec<Option<ScreenVertex>> = world
                .iter()
                .map(|&v| {
                    let clip: Vec4 = vp * v.extend(1.0);
                    if clip.w <= 1e-4 {
                        return None;
                    }
                    let inv_w = 1.0 / clip.w;
                    let ndc = clip.truncate() * inv_w;
                    Some(ScreenVertex { x: (ndc.x * 0.5 + 0.5) * w as f32, y: (0.5 - ndc.y * 0.5) * h as f32, inv_w, z: ndc.z })
                })
                .collect();
            for t in prim.indices.chunks_exact(3) {
                let (ia, ib, ic) = (t[0] as usize, t[1] as usize, t[2] as usize);
                let (Some(a), Some(b), Some(cc)) = (&screen[ia], &screen[ib], &screen[ic]) else { continue };
                let area = (b.x - a.x) * (cc.y - a.y) - (b.y - a.y) * (cc.x - a.x);
                if area.abs() < 1e-9 {
                    continue;
                }
                let x0 = a.x.min(b.x).min(cc.x).floor().max(0.0) as usize;
                let x1 = (a.x.max(b.x).max(cc.x).ceil() as usize).min(w);
                let y0 = a.y.min(b.y).min(cc.y).floor().max(0.0) as usize;
                let y1 = (a.y.max(b.y).max(cc.y).ceil() as usize).min(h);
                if x0 >= x1 || y0 >= y1 {
                    continue;
                }
                let inv_area = 1.0 / area;
                // attributes pre-divided by w for perspective-correct interpolation
                let (ua, ub, uc) = (prim.uvs[ia] * a.inv_w, prim.uvs[ib] * b.inv_w, prim.uvs[ic] * cc.inv_w);
                let (na, nb, nc) = (normals[ia] * a.inv_w, normals[ib] * b.inv_w, normals[ic] * cc.inv_w);
                let (ca, cb, ccol) = (Vec4::from(prim.colors[ia]) * a.inv_w, Vec4::from(prim.colors[ib]) * b.inv_w, Vec4::from(prim.colors[ic]) * cc.inv_w);
                for y in y0..y1 {
                    let py = y as f32 + 0.5;
                    for x in x0..x1 {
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
                        self.depth[di] = z;
                        let iw = 1.0 / (l0 * a.inv_w + l1 * b.inv_w + l2 * cc.inv_w);
                        let uv: Vec2 = (ua * l0 + ub * l1 + uc * l2) * iw;
                        let n = ((na * l0 + nb * l1 + nc * l2) * iw).normalize_or(Vec3::Z);
                        let vc = (ca * l0 + cb * l1 + ccol * l2) * iw;
                        let base = match tex {
                            Some(t) => t.sample(uv.x, uv.y),
                            None => [1.0; 3],
                        };
                        let shade = o.ambient + o.diffuse * n.dot(light).abs();
                        let oi = di * 4;
                        for ch in 0..3 {
                            let v = base[ch] * mat.base_color[ch] * vc[ch] * shade;
                            out.data[oi + ch] = (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8;
                        }
                    }
                }
            }
        }
        Ok(out)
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
