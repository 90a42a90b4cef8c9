//! The reference face: a symmetric, neutral 468-point shape in the head frame, used as
//! the target of the pose fit and as the generic neutral for expression features.
//!
//! It is made by the project (`byoc reference PHOTOS...`) from the landmark model's own
//! output on frontal sample photos: Procrustes mean, mirrored onto a symmetry plane
//! fitted to midline points, oriented with x from the right to the left eye, y the photos'
//! mean camera up within the midline plane, origin at the stable points' centroid,
//! scaled to one outer inter-ocular distance. The result is committed as `crates/byoc-core/assets/reference_face.json` and compiled in, so
//! every build of the library computes the same features.

use glam::Vec3;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::face::landmarker::NUM_LANDMARKS;
use crate::face::pose::{fit_similarity, Similarity};

/// Points that move little with expression: forehead, nose bridge and tip, outer and
/// inner eye corners, temples, cheekbones. Jaw, lips, lids and brows are left out.
pub const STABLE_POINTS: &[usize] = &[
    10, 151, 9, 8, 168, 6, 197, 195, 5, 4, 1, // midline: forehead to nose tip
    109, 67, 103, 338, 297, 332, // upper forehead
    33, 133, 263, 362, // eye corners
    127, 356, 234, 454, 21, 251, 54, 284, // temples / upper face oval
    116, 345, 123, 352, 50, 280, // cheekbones
    48, 278, 115, 344, 217, 437, // nose sides
];

/// Landmarks on the face's midline, used to find its symmetry plane.
pub const MIDLINE_POINTS: &[usize] = &[
    10, 151, 9, 8, 168, 6, 197, 195, 5, 4, 1, 19, 94, 2, 164, 0, 11, 12, 13, 14, 15, 16, 17, 18, 200, 199, 175, 152,
];

pub const RIGHT_EYE_OUTER: usize = 33;
pub const LEFT_EYE_OUTER: usize = 263;
pub const FOREHEAD: usize = 10;
pub const CHIN: usize = 152;

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ReferenceFace {
    pub format_version: u32,
    /// How the shape was made (command, photos), for the record.
    pub made_from: Vec<String>,
    pub points: Vec<[f32; 3]>,
    /// Index of each point's mirror image (itself on the midline).
    pub mirror: Vec<usize>,
    /// `points` as vectors, filled on parse/build.
    #[serde(skip)]
    shape: Vec<Vec3>,
}

static BUILTIN_JSON: &str = include_str!("../../assets/reference_face.json");

impl ReferenceFace {
    pub const FORMAT_VERSION: u32 = 1;

    pub fn builtin() -> &'static ReferenceFace {
        static R: std::sync::OnceLock<ReferenceFace> = std::sync::OnceLock::new();
        R.get_or_init(|| {
            ReferenceFace::parse(BUILTIN_JSON).expect("crates/byoc-core/assets/reference_face.json is valid (checked by tests)")
        })
    }

    pub fn parse(json: &str) -> Result<ReferenceFace> {
        let r: ReferenceFace = serde_json::from_str(json).map_err(|e| Error::format("reference face", e.to_string()))?;
        if r.format_version != Self::FORMAT_VERSION {
            return Err(Error::format("reference face", format!("format_version {} (expected {})", r.format_version, Self::FORMAT_VERSION)));
        }
        if r.points.len() != NUM_LANDMARKS || r.mirror.len() != NUM_LANDMARKS {
            return Err(Error::format("reference face", "needs 468 points and 468 mirror indices"));
        }
        if r.mirror.iter().any(|&m| m >= NUM_LANDMARKS) || r.points.iter().flatten().any(|v| !v.is_finite()) {
            return Err(Error::format("reference face", "mirror index out of range or non-finite point"));
        }
        Ok(r.with_shape())
    }

    fn with_shape(mut self) -> Self {
        self.shape = self.points.iter().map(|p| Vec3::from_array(*p)).collect();
        self
    }

    pub fn shape(&self) -> &[Vec3] {
        &self.shape
    }

    /// A short identity of the shape, recorded by everything trained on its features.
    pub fn fingerprint(&self) -> String {
        // over the rounded coordinates: stable across platforms and serde versions
        let bytes: Vec<u8> = self.points.iter().flatten().flat_map(|v| ((v * 1e5).round() as i64).to_le_bytes()).collect();
        format!("{:016x}", crate::util::hash::fnv1a(&bytes))
    }

    /// Builds the reference from several landmark sets of (roughly) neutral faces, given
    /// in the camera frame.
    /// `edges` is the landmark mesh (MediaPipe's tessellation), used to pair mirror points.
    pub fn build(shapes: &[Vec<Vec3>], edges: &[[usize; 2]], made_from: Vec<String>) -> Result<ReferenceFace> {
        if shapes.is_empty() || shapes.iter().any(|s| s.len() != NUM_LANDMARKS) {
            return Err(Error::invalid("reference needs at least one set of 468 landmarks"));
        }
        // Generalised Procrustes: align all to the running mean, twice.
        let mut mean = shapes[0].clone();
        for _ in 0..3 {
            let mut acc = vec![Vec3::ZERO; NUM_LANDMARKS];
            for s in shapes {
                let fit = fit_similarity(s, &mean, STABLE_POINTS)?;
                for (a, p) in acc.iter_mut().zip(s) {
                    *a += fit.apply(*p);
                }
            }
            mean = acc.into_iter().map(|a| a / shapes.len() as f32).collect();
        }
        // Anatomical frame: x = normal of the midline plane (towards the left eye),
        // y = chin -> forehead within that plane, z = x × y (out of the face).
        let mid: Vec<Vec3> = MIDLINE_POINTS.iter().map(|&i| mean[i]).collect();
        let centroid = mid.iter().copied().sum::<Vec3>() / mid.len() as f32;
        let mut x = plane_normal(&mid, centroid);
        if x.dot(mean[LEFT_EYE_OUTER] - mean[RIGHT_EYE_OUTER]) < 0.0 {
            x = -x;
        }
        // y: the photographs' camera "up" (each photo's up axis carried into the mean's
        // frame), within the midline plane. So pitch 0 is how people hold their heads
        // when photographed frontally, rather than an anatomical line.
        let mut up = Vec3::ZERO;
        for s in shapes {
            up += fit_similarity(s, &mean, STABLE_POINTS)?.rotation * Vec3::Y;
        }
        if up.dot(mean[FOREHEAD] - mean[CHIN]) < 0.0 {
            return Err(Error::invalid("reference photos are upside down"));
        }
        let y = (up - x * up.dot(x)).normalize();
        let z = x.cross(y);
        let to_head = |p: Vec3| {
            let d = p - centroid;
            Vec3::new(d.dot(x), d.dot(y), d.dot(z))
        };
        let local: Vec<Vec3> = mean.iter().map(|&p| to_head(p)).collect();
        let unit = local[RIGHT_EYE_OUTER].distance(local[LEFT_EYE_OUTER]);
        let mirror = mirror_pairs(&local.iter().map(|p| *p / unit).collect::<Vec<_>>(), edges);
        let flip = Vec3::new(-1.0, 1.0, 1.0);
        let mut sym: Vec<Vec3> = (0..NUM_LANDMARKS).map(|i| (local[i] + local[mirror[i]] * flip) * 0.5).collect();
        // origin at the stable centroid, unit outer inter-ocular distance
        let origin = STABLE_POINTS.iter().map(|&i| sym[i]).sum::<Vec3>() / STABLE_POINTS.len() as f32;
        let iod = sym[RIGHT_EYE_OUTER].distance(sym[LEFT_EYE_OUTER]);
        for p in &mut sym {
            *p = (*p - origin) / iod;
        }
        Ok(ReferenceFace {
            format_version: Self::FORMAT_VERSION,
            made_from,
            points: sym.iter().map(|p| p.to_array()).collect(),
            mirror,
            shape: Vec::new(),
        }
        .with_shape())
    }

    /// Fits this reference onto camera-frame landmarks.
    pub fn fit(&self, camera_points: &[Vec3]) -> Result<Similarity> {
        fit_similarity(&self.shape, camera_points, STABLE_POINTS)
    }
}

/// Mirror pairs of a roughly symmetric shape (x = 0 the symmetry plane). A greedy global
/// matching, cheapest first, on the cost |reflect(a) - b| + |reflect(b) - a| plus a
/// penalty for mesh neighbours of `a` whose current partners are not neighbours of `b`;
/// repeated until stable. Geometry alone pairs smiling mouth corners wrongly; the mesh
/// term restores the pairs the topology implies.
fn mirror_pairs(local: &[Vec3], edges: &[[usize; 2]]) -> Vec<usize> {
    let n = local.len();
    let mut adj = vec![std::collections::HashSet::new(); n];
    for e in edges.iter().filter(|e| e[0] < n && e[1] < n) {
        adj[e[0]].insert(e[1]);
        adj[e[1]].insert(e[0]);
    }
    let reflect = |v: Vec3| v * Vec3::new(-1.0, 1.0, 1.0);
    let mut geo = Vec::new();
    for a in 0..n {
        for b in a..n {
            let g = reflect(local[a]).distance(local[b]) + reflect(local[b]).distance(local[a]);
            if g < 0.5 {
                geo.push((g, a, b));
            }
        }
    }
    let mut sigma: Vec<usize> = (0..n).collect();
    let mut first = true;
    for _round in 0..8 {
        let inconsistency = |a: usize, b: usize, sigma: &[usize]| -> f32 {
            let part = |x: usize, y: usize| {
                if adj[x].is_empty() {
                    return 0.0;
                }
                adj[x].iter().filter(|&&k| sigma[k] != y && !adj[y].contains(&sigma[k])).count() as f32 / adj[x].len() as f32
            };
            part(a, b) + part(b, a)
        };
        let mut cands: Vec<(f32, usize, usize)> =
            geo.iter().map(|&(g, a, b)| (if first { g } else { g + 0.3 * inconsistency(a, b, &sigma) }, a, b)).collect();
        cands.sort_by(|x, y| x.0.total_cmp(&y.0));
        let mut next = vec![usize::MAX; n];
        for (_, a, b) in cands {
            if next[a] == usize::MAX && next[b] == usize::MAX {
                next[a] = b;
                next[b] = a;
            }
        }
        for (i, m) in next.iter_mut().enumerate() {
            if *m == usize::MAX {
                *m = i;
            }
        }
        let stable = !first && next == sigma;
        sigma = next;
        first = false;
        if stable {
            break;
        }
    }
    sigma
}

/// Least-squares plane normal through `points` (smallest-variance direction).
fn plane_normal(points: &[Vec3], centroid: Vec3) -> Vec3 {
    let mut c = glam::Mat3::ZERO;
    for p in points {
        let d = *p - centroid;
        c += glam::Mat3::from_cols(d * d.x, d * d.y, d * d.z);
    }
    // inverse power iteration on the covariance: converges to the smallest eigenvector
    let inv = (c + glam::Mat3::IDENTITY * 1e-9 * c.col(0).length().max(1.0)).inverse();
    let mut v = Vec3::new(1.0, 0.1, 0.05).normalize();
    for _ in 0..100 {
        v = (inv * v).normalize();
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtin_reference_is_symmetric_with_anatomical_pairs() {
        let r = ReferenceFace::builtin();
        let p = r.shape();
        for i in 0..NUM_LANDMARKS {
            let m = r.mirror[i];
            assert_eq!(r.mirror[m], i, "mirror is an involution");
            let reflected = p[i] * Vec3::new(-1.0, 1.0, 1.0);
            assert!(reflected.distance(p[m]) < 1e-4, "{i} and {m} are not reflections");
        }
        for (a, b) in [(33, 263), (61, 291), (133, 362), (159, 386), (70, 300), (78, 308)] {
            assert_eq!(r.mirror[a], b);
        }
        for i in MIDLINE_POINTS {
            assert_eq!(r.mirror[*i], *i, "midline point {i}");
        }
        // unit outer inter-ocular distance, face up the +y axis, nose out along +z
        assert!((p[RIGHT_EYE_OUTER].distance(p[LEFT_EYE_OUTER]) - 1.0).abs() < 1e-4);
        assert!(p[FOREHEAD].y > p[CHIN].y && p[1].z > p[RIGHT_EYE_OUTER].z);
        assert!(p[LEFT_EYE_OUTER].x > 0.0);
    }

    #[test]
    fn parse_rejects_bad_files() {
        assert!(ReferenceFace::parse("{}").is_err());
        assert!(ReferenceFace::parse(r#"{"format_version":2,"made_from":[],"points":[],"mirror":[]}"#).is_err());
        assert!(ReferenceFace::parse(r#"{"format_version":1,"made_from":[],"points":[[0,0,0]],"mirror":[0]}"#).is_err());
    }
}
