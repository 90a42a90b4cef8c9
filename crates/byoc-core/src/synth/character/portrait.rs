//! Characters made from a frontal portrait (the sample characters are made this way): the
//! photo's 468 landmarks become a textured 3D face mesh (pose removed, in the head
//! frame), extended by rings over the hair, ears and neck, with a mouth interior behind
//! the lips, eyes that turn (a socket lined with the eye's white behind each opening, and
//! the photo's iris on a disc in it), and procedural blendshapes from [`super::shapes`]
//! written as morph targets.

use glam::{Vec2, Vec3};

use super::shapes::topology;
use super::{gltf_io::smooth_normals, Bind, Blendshape, Character, Material, MorphTarget, Primitive, Texture};
use crate::error::{Error, Result};
use crate::face::frame::RgbImage;
use crate::face::indices::FaceIndices;
use crate::face::landmarker::NUM_LANDMARKS;
use crate::face::tracker::TrackedFace;

/// Metres per inter-ocular unit: an adult's outer eye corners are about 9.5 cm apart.
pub const METRES_PER_IOD: f32 = 0.095;
pub const TEXTURE_SIZE: u32 = 512;

const INNER_UPPER: [usize; 11] = [78, 191, 80, 81, 82, 13, 312, 311, 310, 415, 308];
const INNER_LOWER: [usize; 9] = [95, 88, 178, 87, 14, 317, 402, 318, 324];

/// Walks the edges of a closed contour into an ordered loop.
fn ordered_loop(edges: &[[usize; 2]]) -> Result<Vec<usize>> {
    let mut adj: std::collections::HashMap<usize, Vec<usize>> = Default::default();
    for e in edges {
        adj.entry(e[0]).or_default().push(e[1]);
        adj.entry(e[1]).or_default().push(e[0]);
    }
    let start = *adj.keys().min().ok_or_else(|| Error::format("face_indices.json", "empty contour"))?;
    let mut out = vec![start];
    let mut prev = usize::MAX;
    let mut cur = start;
    loop {
        let next = adj[&cur].iter().copied().find(|&n| n != prev && (n != start || out.len() > 2));
        match next {
            Some(n) if n == start => break,
            Some(n) => {
                if out.contains(&n) || out.len() > adj.len() {
                    return Err(Error::format("face_indices.json", "face oval is not a simple loop"));
                }
                out.push(n);
                prev = cur;
                cur = n;
            }
            None => return Err(Error::format("face_indices.json", "face oval is not closed")),
        }
    }
    Ok(out)
}

/// Triangles of the landmark mesh: the 3-cliques of its edge graph, without those that
/// span the mouth opening (so the lips can part).
fn face_triangles(edges: &[[usize; 2]]) -> Vec<[usize; 3]> {
    let mut adj = vec![std::collections::BTreeSet::new(); NUM_LANDMARKS];
    for e in edges.iter().filter(|e| e[0] < NUM_LANDMARKS && e[1] < NUM_LANDMARKS && e[0] != e[1]) {
        adj[e[0]].insert(e[1]);
        adj[e[1]].insert(e[0]);
    }
    let upper: std::collections::HashSet<usize> = INNER_UPPER.into_iter().collect();
    let lower: std::collections::HashSet<usize> = INNER_LOWER.into_iter().chain([78, 308]).collect();
    let mut tris = Vec::new();
    for a in 0..NUM_LANDMARKS {
        for &b in adj[a].range(a + 1..) {
            for &c in adj[b].range(b + 1..) {
                if !adj[a].contains(&c) {
                    continue;
                }
                let t = [a, b, c];
                let all_inner = t.iter().all(|i| upper.contains(i) || lower.contains(i));
                let spans = t.iter().any(|i| upper.contains(i) && !lower.contains(i)) && t.iter().any(|i| lower.contains(i) && !upper.contains(i));
                if all_inner && spans {
                    continue;
                }
                tris.push(t);
            }
        }
    }
    tris
}

/// Builds a sample character of topology `topology_name` from `face` (tracked on
/// `photo`). Returns the character and its texture encoded as JPEG.
pub fn make(photo: &RgbImage, face: &TrackedFace, indices: &FaceIndices, topology_name: &str, name: &str) -> Result<(Character, Vec<u8>)> {
    let defs = topology(topology_name).ok_or_else(|| {
        Error::invalid(format!("unknown topology {topology_name} (one of {})", super::shapes::SAMPLE_TOPOLOGIES.join(", ")))
    })?;
    let img_pts: Vec<Vec2> = face.landmarks.points.iter().map(|p| p.truncate()).collect();
    let photo_head: &[Vec3] = &face.head_shape;
    let oval = ordered_loop(&indices.set("face_oval")?.edges)?;
    // Pressed lips: the landmark model then puts the lower inner lip above the upper
    // one, and no mouth opening can be cut between them.
    if photo_head[14].y > photo_head[13].y + 0.005 {
        return Err(Error::invalid(format!(
            "{name}: the lips in this photo are pressed together (inner lip landmarks cross); use a portrait with relaxed lips"
        )));
    }

    // the mesh has the photo's face without its expression; the texture stays the photo's
    let neutral = super::shapes::neutralize(photo_head);
    let head: &[Vec3] = &neutral;

    // texture: a square crop around the face, resampled
    let c_img = oval.iter().map(|&i| img_pts[i]).sum::<Vec2>() / oval.len() as f32;
    let radius = oval.iter().map(|&i| img_pts[i].distance(c_img)).fold(0.0, f32::max);
    let half = radius * 2.3;
    let crop_min = c_img - Vec2::splat(half);
    let frame = photo.frame();
    let n = TEXTURE_SIZE as usize;
    let mut rgb = vec![0u8; n * n * 3];
    for y in 0..n {
        for x in 0..n {
            let p = crop_min + Vec2::new(x as f32 + 0.5, y as f32 + 0.5) * (2.0 * half / n as f32);
            let s = frame.sample(p.x, p.y, true).unwrap_or([0.0; 3]);
            let i = (y * n + x) * 3;
            for c in 0..3 {
                rgb[i + c] = s[c].round().clamp(0.0, 255.0) as u8;
            }
        }
    }
    // the eyes' whites, painted in a corner of the texture no face vertex maps to: the
    // sockets behind the eye openings are lined with it ([`Eye`], below)
    let eyes: Vec<Eye> = ["right_eye", "left_eye"].iter().map(|set| Eye::read(photo, face, indices, set, head)).collect::<Result<_>>()?;
    let white = eyes.iter().fold(Vec3::ZERO, |a, e| a + e.white) / eyes.len() as f32;
    for y in 0..SCLERA_PATCH {
        for x in 0..SCLERA_PATCH {
            let i = (y * n + x) * 3;
            for c in 0..3 {
                rgb[i + c] = white[c].round().clamp(0.0, 255.0) as u8;
            }
        }
    }
    let mut jpeg = Vec::new();
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut jpeg, 90)
        .encode(&rgb, TEXTURE_SIZE, TEXTURE_SIZE, image::ExtendedColorType::Rgb8)
        .map_err(|e| Error::Image { path: "texture".into(), message: e.to_string() })?;
    let decoded = image::load_from_memory(&jpeg).map_err(|e| Error::Image { path: "texture".into(), message: e.to_string() })?.to_rgba8();
    let texture = Texture::new(TEXTURE_SIZE, TEXTURE_SIZE, decoded.into_raw());
    let uv_of = |p: Vec2| ((p - crop_min) / (2.0 * half)).clamp(Vec2::ZERO, Vec2::ONE);

    // face vertices (head frame, inter-ocular units for now) and rings around the face
    let mut pos: Vec<Vec3> = head.to_vec();
    let mut uvs: Vec<Vec2> = img_pts.iter().map(|&p| uv_of(p)).collect();
    let mut tris: Vec<[usize; 3]> = face_triangles(&indices.set("tesselation")?.edges);
    let mut colors: Vec<[f32; 4]> = vec![[1.0; 4]; pos.len()];
    let c_head = oval.iter().map(|&i| head[i]).sum::<Vec3>() / oval.len() as f32;
    let mut prev_ring: Vec<usize> = oval.clone();
    for (scale, back) in [(1.15f32, 0.1f32), (1.4, 0.3), (1.75, 0.55), (2.25, 0.8)] {
        let ring: Vec<usize> = oval
            .iter()
            .map(|&i| {
                let d = head[i] - c_head;
                pos.push(Vec3::new(c_head.x + d.x * scale, c_head.y + d.y * scale, head[i].z - back));
                uvs.push(uv_of(c_img + (img_pts[i] - c_img) * scale));
                colors.push([1.0; 4]);
                pos.len() - 1
            })
            .collect();
        for k in 0..ring.len() {
            let k1 = (k + 1) % ring.len();
            tris.push([prev_ring[k], prev_ring[k1], ring[k]]);
            tris.push([prev_ring[k1], ring[k1], ring[k]]);
        }
        prev_ring = ring;
    }
    let mut face_hints: Vec<Option<usize>> = (0..pos.len()).map(|i| (i < NUM_LANDMARKS).then_some(i)).collect();
    orient_towards_viewer(&pos, &mut tris);
    // The eye openings are holes in the landmark mesh. Behind each, a socket lined with
    // the eye's white (its rim a copy of the lids' vertices, which it moves with; shaded
    // towards the lids), in which the iris disc below turns: a photo has no eyeball, and
    // a gaze that only moved the lids would drag the photo's iris a little with them.
    let sclera_uv = Vec2::splat(SCLERA_PATCH as f32 * 0.5 / n as f32);
    for e in &eyes {
        let first = pos.len();
        for &i in &e.rim {
            pos.push(head[i]);
            uvs.push(sclera_uv);
            colors.push([0.72, 0.72, 0.72, 1.0]);
            face_hints.push(Some(i));
        }
        pos.push(e.socket);
        uvs.push(sclera_uv);
        colors.push([1.0; 4]);
        face_hints.push(None);
        let centre = pos.len() - 1;
        let m = e.rim.len();
        // wound to face the camera as seen from it (the socket's centre lies behind its rim)
        for k in 0..m {
            let t = [first + k, first + (k + 1) % m, centre];
            let (a, b, c) = (pos[t[0]].truncate(), pos[t[1]].truncate(), pos[t[2]].truncate());
            tris.push(if (b - a).perp_dot(c - a) < 0.0 { [t[0], t[2], t[1]] } else { t });
        }
    }

    // mouth interior, behind the lips: the inner lip loop pushed back, a smaller and
    // deeper loop, a centre. Textured with the photo where it lies (so the rest pose
    // shows the photo's own teeth or lips), darkening towards the throat.
    let inner: Vec<usize> = INNER_UPPER.iter().copied().chain(INNER_LOWER.iter().rev().copied()).collect();
    let mut mpos = Vec::new();
    let mut muv = Vec::new();
    let mut mcol = Vec::new();
    let centre = inner.iter().map(|&i| head[i]).sum::<Vec3>() / inner.len() as f32;
    let centre_img = inner.iter().map(|&i| img_pts[i]).sum::<Vec2>() / inner.len() as f32;
    // A closed mouth in the photo has nothing to show inside: paint teeth and a throat.
    let photo_mouth_open = photo_head[13].distance(photo_head[14]) > 0.04;
    for (loop_index, (depth, shrink, shade)) in [(0.04f32, 1.0f32, 1.0f32), (0.14, 0.6, 0.55)].into_iter().enumerate() {
        for (k, &i) in inner.iter().enumerate() {
            let p = centre + (head[i] - centre) * shrink;
            mpos.push(Vec3::new(p.x, p.y, head[i].z - depth));
            muv.push(uv_of(centre_img + (img_pts[i] - centre_img) * shrink));
            mcol.push(match (photo_mouth_open, loop_index, k < INNER_UPPER.len()) {
                (true, _, _) => [shade, shade * 0.85, shade * 0.85, 1.0],
                (false, 0, true) => [0.86, 0.84, 0.78, 1.0],
                (false, 0, false) => [0.55, 0.22, 0.22, 1.0],
                (false, _, _) => [0.28, 0.07, 0.07, 1.0],
            });
        }
    }
    mpos.push(Vec3::new(centre.x, centre.y, centre.z - 0.22));
    muv.push(uv_of(centre_img));
    mcol.push(if photo_mouth_open { [0.3, 0.18, 0.18, 1.0] } else { [0.12, 0.03, 0.03, 1.0] });
    let m = inner.len();
    let mut mtris = Vec::new();
    for k in 0..m {
        let k1 = (k + 1) % m;
        mtris.push([k, k1, m + k]);
        mtris.push([k1, m + k1, m + k]);
        mtris.push([m + k, m + k1, 2 * m]);
    }
    orient_towards_viewer(&mpos, &mut mtris);

    // blendshapes: every vertex of the face and the mouth follows the motion fields (the
    // irises move with their eyes, below); vertices made from a landmark (the mesh's
    // first 468, the mouth interior's loops) carry it
    let rest: Vec<Vec3> = head.to_vec();
    let mouth_hints: Vec<Option<usize>> = (0..mpos.len()).map(|i| inner.get(i % inner.len()).copied().filter(|_| i < 2 * inner.len())).collect();
    let mut face_targets = Vec::new();
    let mut mouth_targets = Vec::new();
    let face_idx: Vec<u32> = tris.iter().flatten().map(|&i| i as u32).collect();
    let mouth_idx: Vec<u32> = mtris.iter().flatten().map(|&i| i as u32).collect();
    let to_m = |v: Vec3| v * METRES_PER_IOD;
    let pos_m: Vec<Vec3> = pos.iter().map(|&p| to_m(p)).collect();
    let mpos_m: Vec<Vec3> = mpos.iter().map(|&p| to_m(p)).collect();
    let n_face = smooth_normals(&pos_m, &face_idx);
    let n_mouth = smooth_normals(&mpos_m, &mouth_idx);
    let (ipos, iuv, iidx) = iris_discs(&eyes, &uv_of);
    let ipos_m: Vec<Vec3> = ipos.iter().map(|&p| to_m(p)).collect();
    let n_iris = smooth_normals(&ipos_m, &iidx);
    let mut iris_targets = Vec::new();
    for d in &defs {
        let shape = d.field(&rest).map_err(|p| Error::invalid(format!("unknown motion {p}")))?;
        // each iris moves with its eye's corners, and turns with the gaze
        let turn = d.iris_shift();
        let dpos: Vec<Vec3> = eyes
            .iter()
            .enumerate()
            .flat_map(|(k, e)| {
                let with_corners = e.corners.iter().map(|&c| shape.at(head[c], Some(c))).sum::<Vec3>() / e.corners.len() as f32;
                std::iter::repeat(to_m(with_corners + turn[k])).take(IRIS_VERTICES)
            })
            .collect();
        // a disc turns without bending: its normals stay
        iris_targets.push(MorphTarget::from_dense(&dpos, Some(&vec![Vec3::ZERO; dpos.len()])));
        let target = |verts: &[Vec3], hints: &[Option<usize>], verts_m: &[Vec3], idx: &[u32], normals: &[Vec3]| {
            let dpos: Vec<Vec3> = verts.iter().zip(hints).map(|(&v, &h)| to_m(shape.at(v, h))).collect();
            let moved: Vec<Vec3> = verts_m.iter().zip(&dpos).map(|(a, b)| *a + *b).collect();
            let dnorm: Vec<Vec3> = smooth_normals(&moved, idx).iter().zip(normals).map(|(a, b)| *a - *b).collect();
            MorphTarget::from_dense(&dpos, Some(&dnorm))
        };
        face_targets.push(target(&pos, &face_hints, &pos_m, &face_idx, &n_face));
        mouth_targets.push(target(&mpos, &mouth_hints, &mpos_m, &mouth_idx, &n_mouth));
    }

    let face_prim = Primitive {
        mesh: 0,
        colors,
        uvs,
        normals: n_face,
        positions: pos_m,
        indices: face_idx,
        material: 0,
        targets: face_targets,
    };
    let mouth_prim = Primitive {
        mesh: 0,
        uvs: muv,
        colors: mcol,
        normals: n_mouth,
        positions: mpos_m,
        indices: mouth_idx,
        material: 1,
        targets: mouth_targets,
    };
    let iris_prim = Primitive {
        mesh: 0,
        colors: vec![[1.0; 4]; ipos_m.len()],
        uvs: iuv,
        normals: n_iris,
        positions: ipos_m,
        indices: iidx,
        material: 0,
        targets: iris_targets,
    };
    let names: Vec<String> = defs.iter().map(|d| d.name.clone()).collect();
    let c = Character {
        name: name.to_string(),
        primitives: vec![face_prim, mouth_prim, iris_prim],
        materials: vec![
            Material { name: "skin".into(), base_color: [1.0; 4], texture: Some(0), ..Default::default() },
            Material { name: "mouth".into(), base_color: [1.0; 4], texture: photo_mouth_open.then_some(0), ..Default::default() },
        ],
        textures: vec![texture],
        blendshapes: names.iter().enumerate().map(|(i, n)| Blendshape { name: n.clone(), binds: vec![Bind { mesh: 0, target: i, weight: 1.0 }] }).collect(),
        target_names: vec![names],
        head: None,
        vrm: None,
    };
    c.validate()?;
    Ok((c, jpeg))
}

/// Side of the texture's corner square that holds the eyes' white.
const SCLERA_PATCH: usize = 12;
/// Vertices of an iris disc: its centre and a rim.
const IRIS_VERTICES: usize = 25;
/// How far the socket's deepest point lies behind its rim, and the iris behind the rim's
/// plane (inter-ocular units): deep enough that the socket never shows in front of the
/// iris, shallow enough that the lids hide the iris where they overlap it.
const SOCKET_DEPTH: f32 = 0.12;
const IRIS_BEHIND_RIM: f32 = 0.004;

/// One eye of the portrait: its opening, its iris (head frame) and the colour of its white.
struct Eye {
    /// The opening's landmarks, in order around it.
    rim: Vec<usize>,
    /// The corner landmarks the eyeball moves with.
    corners: [usize; 2],
    socket: Vec3,
    iris_centre: Vec3,
    iris_radius: f32,
    /// The iris in the photo (pixels): centre and radius.
    iris_img: (Vec2, f32),
    white: Vec3,
}

impl Eye {
    fn read(photo: &RgbImage, face: &TrackedFace, indices: &FaceIndices, set: &str, head: &[Vec3]) -> Result<Eye> {
        let rim = ordered_loop(&indices.set(set)?.edges)?;
        let img: Vec<Vec2> = rim.iter().map(|&i| face.landmarks.points[i].truncate()).collect();
        let c_img = img.iter().sum::<Vec2>() / img.len() as f32;
        // the iris the landmark model found nearest this opening
        let irises = [&face.landmarks.iris[..5], &face.landmarks.iris[5..]];
        let iris = irises.iter().min_by(|a, b| a[0].truncate().distance(c_img).total_cmp(&b[0].truncate().distance(c_img))).expect("two irises");
        let centre_img = iris[0].truncate();
        let radius_img = iris[1..].iter().map(|p| p.truncate().distance(centre_img)).sum::<f32>() / 4.0;
        // photo pixels -> head frame near this eye: the least-squares affine map of its rim
        let map = affine(&img, &rim.iter().map(|&i| head[i]).collect::<Vec<_>>())
            .ok_or_else(|| Error::invalid(format!("the {set} of this portrait is degenerate (its landmarks are collinear)")))?;
        let at = |p: Vec2| map[0] * p.x + map[1] * p.y + map[2];
        let scale = (map[0].truncate().length() + map[1].truncate().length()) * 0.5;
        let rim_centre = rim.iter().map(|&i| head[i]).sum::<Vec3>() / rim.len() as f32;
        let corners = {
            let l = super::shapes::L_EYE_CORNERS;
            let m = &crate::face::reference::ReferenceFace::builtin().mirror;
            if rim.contains(&l[0]) { l } else { [m[l[0]], m[l[1]]] }
        };
        // At rest the eye looks ahead, whatever the photo's gaze: the disc (textured with
        // the photo's iris) sits midway between the corners, at the opening's mean height,
        // so that a weight of 0 is a neutral gaze, as the neutral mouth is (a portrait
        // looking aside would otherwise rest so).
        // (in the head frame, where the pose is removed: the photo's pixels are foreshortened)
        let mid = (head[corners[0]] + head[corners[1]]) / 2.0;
        let iris_centre = Vec3::new(mid.x, rim_centre.y, at(centre_img).z - IRIS_BEHIND_RIM);
        Ok(Eye {
            socket: rim_centre - Vec3::new(0.0, 0.0, SOCKET_DEPTH),
            iris_centre,
            iris_radius: radius_img * scale,
            iris_img: (centre_img, radius_img),
            white: sclera_colour(photo, &img, centre_img, radius_img),
            rim,
            corners,
        })
    }
}

/// The least-squares affine map `[a, b, c]` with `a x + b y + c` ≈ `to` for each `from`.
fn affine(from: &[Vec2], to: &[Vec3]) -> Option<[Vec3; 3]> {
    let mut ata = ndarray::Array2::<f64>::zeros((3, 3));
    let mut atb = ndarray::Array2::<f64>::zeros((3, 3));
    for (p, q) in from.iter().zip(to) {
        let row = [p.x as f64, p.y as f64, 1.0];
        for i in 0..3 {
            for j in 0..3 {
                ata[[i, j]] += row[i] * row[j];
                atb[[i, j]] += row[i] * q[j] as f64;
            }
        }
    }
    let x = crate::util::linalg::cholesky_solve(&ata, 1e-9, &atb)?;
    let v = |i: usize| Vec3::new(x[[i, 0]] as f32, x[[i, 1]] as f32, x[[i, 2]] as f32);
    Some([v(0), v(1), v(2)])
}

/// The colour of an eye's white in the photo: the brighter half of the opening's pixels
/// outside the iris (bytes per channel).
fn sclera_colour(photo: &RgbImage, rim: &[Vec2], iris: Vec2, radius: f32) -> Vec3 {
    let frame = photo.frame();
    let (lo, hi) = rim.iter().fold((Vec2::splat(f32::MAX), Vec2::splat(f32::MIN)), |(a, b), p| (a.min(*p), b.max(*p)));
    let inside = |p: Vec2| {
        let mut odd = false;
        for k in 0..rim.len() {
            let (a, b) = (rim[k], rim[(k + 1) % rim.len()]);
            if (a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x) {
                odd = !odd;
            }
        }
        odd
    };
    let mut px: Vec<Vec3> = Vec::new();
    for y in lo.y.floor() as i32..=hi.y.ceil() as i32 {
        for x in lo.x.floor() as i32..=hi.x.ceil() as i32 {
            let p = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
            if inside(p) && p.distance(iris) > radius * 1.15 {
                if let Some(s) = frame.sample(p.x, p.y, true) {
                    px.push(Vec3::from(s));
                }
            }
        }
    }
    if px.len() < 4 {
        // an opening too narrow to show its white: a shaded off-white
        return Vec3::new(200.0, 190.0, 185.0);
    }
    px.sort_by(|a, b| b.element_sum().total_cmp(&a.element_sum()));
    let half = &px[..px.len().div_ceil(2)];
    half.iter().sum::<Vec3>() / half.len() as f32
}

/// One disc per eye ([`IRIS_VERTICES`] each: centre, then the rim), in the head frame,
/// textured with the photo's iris. Its upper half is the photo's lower half mirrored:
/// the lid usually covers the top of a photo's iris, which would show skin when the
/// eye looks down.
fn iris_discs(eyes: &[Eye], uv_of: &dyn Fn(Vec2) -> Vec2) -> (Vec<Vec3>, Vec<Vec2>, Vec<u32>) {
    let (mut pos, mut uv, mut idx) = (Vec::new(), Vec::new(), Vec::new());
    let rim = IRIS_VERTICES - 1;
    for e in eyes {
        let first = pos.len() as u32;
        pos.push(e.iris_centre);
        uv.push(uv_of(e.iris_img.0));
        for k in 0..rim {
            let a = k as f32 / rim as f32 * std::f32::consts::TAU;
            let (s, c) = a.sin_cos();
            pos.push(e.iris_centre + Vec3::new(c, s, 0.0) * e.iris_radius);
            // image y points down: +|sin| is the photo's lower half
            uv.push(uv_of(e.iris_img.0 + Vec2::new(c, s.abs()) * e.iris_img.1));
        }
        for k in 0..rim as u32 {
            // counter-clockwise seen from +z, the camera
            idx.extend([first, first + 1 + k, first + 1 + (k + 1) % rim as u32]);
        }
    }
    (pos, uv, idx)
}

/// Makes every triangle face +z (the camera) at rest; the mesh is a height field.
fn orient_towards_viewer(pos: &[Vec3], tris: &mut [[usize; 3]]) {
    for t in tris {
        let n = (pos[t[1]] - pos[t[0]]).cross(pos[t[2]] - pos[t[0]]);
        if n.z < 0.0 {
            t.swap(1, 2);
        }
    }
}
