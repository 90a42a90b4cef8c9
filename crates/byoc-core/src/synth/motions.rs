//! What each blendshape does to the face, measured on the character's geometry: the motion
//! of every mesh landmark (the vertices [`LandmarkAnchors`] pinned under the base model's
//! landmarks) at full weight against the rest pose, in a frame of the face itself; or,
//! where there is no geometry (a host's renders), estimated from the renders
//! ([`Motions::from_renders`]).
//!
//! The frame makes motions of different characters comparable, whatever their model space:
//! x runs from the subject's right outer eye corner to the left one, y from the chin up to
//! the forehead (made square to x), z out of the face; the unit is the distance between the
//! outer eye corners. [`crate::synth::sides`] reads left from right in it, and
//! [`crate::synth::retarget`] says which of a character's blendshapes make another face's
//! expression.

use glam::Vec3;

use crate::error::{Error, Result};
use crate::face::landmarker::NUM_LANDMARKS;
use crate::synth::anchors::LandmarkAnchors;
use crate::synth::character::Character;

/// Outer eye corners (subject's right, left), chin and forehead of the mesh landmarks.
const RIGHT_EYE: usize = 33;
const LEFT_EYE: usize = 263;
const CHIN: usize = 152;
const FOREHEAD: usize = 10;

/// Per blendshape, each mesh landmark's motion at full weight, in the face frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Motions {
    /// `shapes[j][i]`: landmark `i` under blendshape `j`.
    pub shapes: Vec<Vec<Vec3>>,
}

impl Motions {
    /// Poses `c` once per blendshape and reads where its pinned vertices go. None when the
    /// pinned rest landmarks span no face frame (eye corners, or chin and forehead, on one
    /// point): then nothing is compared by motion, and sides go by name.
    pub fn measure(c: &Character, anchors: &LandmarkAnchors) -> Result<Option<Motions>> {
        let unpinned = || Error::invalid("the pinned landmark vertices are not on the posed character");
        let n = c.blendshapes.len();
        let rest = anchors.points(&c.pose(&vec![0.0; n])?).ok_or_else(unpinned)?;
        if Frame::of(&rest).is_none() {
            return Ok(None);
        }
        let mut deltas = Vec::with_capacity(n);
        for j in 0..n {
            let mut w = vec![0.0; n];
            w[j] = 1.0;
            let posed = anchors.points(&c.pose(&w)?).ok_or_else(unpinned)?;
            deltas.push(posed.iter().zip(&rest).map(|(p, r)| *p - *r).collect());
        }
        Ok(Motions::from_points(&rest, &deltas))
    }

    /// From the geometry under the mesh landmarks, in any model space (a host's, the
    /// renderer's): `rest[i]` is the surface point under landmark `i` at rest, `deltas[j][i]`
    /// its motion under blendshape `j` at full weight. None when the rest points span no
    /// face frame (eye corners, or chin and forehead, on one point) or are not one per
    /// landmark.
    pub fn from_points(rest: &[Vec3], deltas: &[Vec<Vec3>]) -> Option<Motions> {
        if rest.len() != NUM_LANDMARKS || deltas.iter().any(|d| d.len() != NUM_LANDMARKS) {
            return None;
        }
        let frame = Frame::of(rest)?;
        Some(Motions { shapes: deltas.iter().map(|d| d.iter().map(|v| frame.apply(*v)).collect()).collect() })
    }

    /// What each blendshape does to the face *as the base model reads it*, estimated from
    /// a dataset's renders: the landmark offsets of its training split (head frame, pose
    /// and scale fitted away, reference units) regressed on the coefficients (ridge least
    /// squares, so an expression is read as the sum of its shapes). Needs no mesh, so a
    /// host's renders (the C ABI's datasets) have it too. Not comparable with
    /// [`Motions::measure`]'s: the reader barely sees a lip roll, and reads an open jaw
    /// with a depth the mesh does not have, so compare faces by one kind or the other,
    /// never across.
    /// None with fewer than two found training renders per blendshape, or no coefficient
    /// ever above 0.
    pub fn from_renders(d: &crate::synth::dataset::Dataset) -> Option<Motions> {
        use crate::face::features::SHAPE_LEN;
        let k = d.n_outputs();
        let rows = d.rows(crate::synth::dataset::Split::Train);
        if k == 0 || rows.len() < 2 * k {
            return None;
        }
        let mut gram = ndarray::Array2::<f64>::zeros((k, k));
        let mut cross = ndarray::Array2::<f64>::zeros((k, SHAPE_LEN));
        let mut squares = vec![0.0f64; SHAPE_LEN];
        for &i in &rows {
            let (w, x) = (d.label_row(i), &d.feature_row(i)[..SHAPE_LEN]);
            for (q, &xc) in squares.iter_mut().zip(x) {
                *q += (xc as f64) * (xc as f64);
            }
            for (a, &wa) in w.iter().enumerate().filter(|(_, w)| **w != 0.0) {
                let wa = wa as f64;
                for (b, &wb) in w.iter().enumerate() {
                    gram[[a, b]] += wa * wb as f64;
                }
                for (c, &xc) in cross.row_mut(a).iter_mut().zip(x) {
                    *c += wa * xc as f64;
                }
            }
        }
        let trace: f64 = (0..k).map(|a| gram[[a, a]]).sum();
        if !(trace > 0.0) {
            return None;
        }
        // a small ridge: shapes never drawn get no motion, shapes drawn together split it
        let ridge = 1e-3 * trace / k as f64;
        let e = crate::util::linalg::cholesky_solve(&gram, ridge, &cross)?;
        let inverse = crate::util::linalg::cholesky_solve(&gram, ridge, &ndarray::Array2::eye(k))?;
        // Each landmark coordinate's motion is kept only where it stands clear of the
        // reader's noise (3 standard errors): a shape moves a few landmarks, and the noise
        // of all the others would add to its size and shrink every weight read by it.
        let dof = (rows.len() - k).max(1) as f64;
        let noise: Vec<f64> = (0..SHAPE_LEN).map(|c| ((squares[c] - (0..k).map(|j| e[[j, c]] * cross[[j, c]]).sum::<f64>()).max(0.0) / dof).sqrt()).collect();
        let shapes = (0..k)
            .map(|j| {
                let se = inverse[[j, j]].max(0.0).sqrt();
                let keep = |c: usize| if e[[j, c]].abs() > 3.0 * se * noise[c] { e[[j, c]] as f32 } else { 0.0 };
                (0..SHAPE_LEN / 3).map(|p| Vec3::new(keep(3 * p), keep(3 * p + 1), keep(3 * p + 2))).collect()
            })
            .collect();
        Some(Motions { shapes })
    }

    /// As stored: blendshape after blendshape, each landmark's x, y, z.
    pub fn to_values(&self) -> Vec<f32> {
        self.shapes.iter().flat_map(|m| m.iter().flat_map(|v| v.to_array())).collect()
    }

    /// From [`Motions::to_values`] for `k` blendshapes; None when the length is not
    /// `k` × landmarks × 3 or a value is not finite.
    pub fn from_values(v: &[f32], k: usize) -> Option<Motions> {
        let per = NUM_LANDMARKS * 3;
        if v.len() != k * per || v.iter().any(|x| !x.is_finite()) {
            return None;
        }
        Some(Motions { shapes: v.chunks_exact(per).map(|m| m.chunks_exact(3).map(Vec3::from_slice).collect()).collect() })
    }

    /// The largest landmark motion of each blendshape (eye-corner distances).
    pub fn sizes(&self) -> Vec<f32> {
        self.shapes.iter().map(|m| m.iter().map(|d| d.length()).fold(0.0, f32::max)).collect()
    }
}

/// Model space to the face frame: a rotation and one scale.
struct Frame {
    axes: [Vec3; 3],
    scale: f32,
}

impl Frame {
    fn of(rest: &[Vec3]) -> Option<Frame> {
        let across = *rest.get(LEFT_EYE)? - *rest.get(RIGHT_EYE)?;
        let up = *rest.get(FOREHEAD)? - *rest.get(CHIN)?;
        let x = across.normalize_or_zero();
        let y = (up - up.dot(x) * x).normalize_or_zero();
        let z = x.cross(y);
        let ok = across.length() > 0.0 && x != Vec3::ZERO && y != Vec3::ZERO && across.is_finite();
        ok.then(|| Frame { axes: [x, y, z], scale: 1.0 / across.length() })
    }

    fn apply(&self, d: Vec3) -> Vec3 {
        Vec3::new(self.axes[0].dot(d), self.axes[1].dot(d), self.axes[2].dot(d)) * self.scale
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_face_frame_undoes_the_models_turn_and_size() {
        // a face turned a quarter about y and twice the size: the eye line along -z
        let mut rest = vec![Vec3::ZERO; NUM_LANDMARKS];
        rest[RIGHT_EYE] = Vec3::new(0.0, 0.0, 1.0);
        rest[LEFT_EYE] = Vec3::new(0.0, 0.0, -1.0);
        rest[CHIN] = Vec3::new(0.0, -3.0, 0.0);
        rest[FOREHEAD] = Vec3::new(0.0, 2.0, 0.1);
        let f = Frame::of(&rest).unwrap();
        let d = f.apply(Vec3::new(0.0, 0.0, -1.0));
        assert!((d - Vec3::new(0.5, 0.0, 0.0)).length() < 1e-6, "along the eye line, half its length: {d}");
        let up = f.apply(Vec3::new(0.0, 2.0, 0.0));
        assert!((up - Vec3::new(0.0, 1.0, 0.0)).length() < 1e-6, "{up}");
        assert!(Frame::of(&vec![Vec3::ZERO; NUM_LANDMARKS]).is_none(), "no face: no frame");
        let m = Motions { shapes: vec![vec![Vec3::new(0.1, 0.2, 0.3); NUM_LANDMARKS]; 2] };
        assert_eq!(Motions::from_values(&m.to_values(), 2), Some(m.clone()));
        assert!(Motions::from_values(&m.to_values(), 3).is_none(), "wrong count");
        let mut bad = m.to_values();
        bad[5] = f32::NAN;
        assert!(Motions::from_values(&bad, 2).is_none(), "not finite");
    }

    #[test]
    fn motions_read_from_renders_are_the_shapes_that_sum_to_each_expression() {
        use crate::face::features::SHAPE_LEN;
        let truth = [(152, Vec3::new(0.0, -0.3, 0.1)), (386, Vec3::new(0.0, -0.05, 0.0)), (61, Vec3::new(0.08, 0.02, 0.0))];
        let (n, k) = (400, truth.len());
        let d = crate::synth::dataset::synthetic::moving(n, &["a", "b", "c"], &truth, 2);
        let m = Motions::from_renders(&d).expect("enough renders");
        assert_eq!(m.shapes.len(), k);
        for (j, &(at, want)) in truth.iter().enumerate() {
            assert!((m.shapes[j][at] - want).length() < 0.01, "shape {j} at {at}: {} for {want}", m.shapes[j][at]);
            let elsewhere = m.shapes[j].iter().enumerate().filter(|(i, _)| *i != at).map(|(_, v)| v.length()).fold(0.0, f32::max);
            assert!(elsewhere < 0.01, "shape {j} moves nothing else: {elsewhere}");
        }
        assert_eq!(m.shapes[0].len() * 3, SHAPE_LEN);
        // a shape never drawn moves nothing; too few renders tell nothing
        let mut unused = d.clone();
        (0..n).for_each(|i| unused.coefficients[i * k + 2] = 0.0);
        let u = Motions::from_renders(&unused).unwrap();
        assert!(u.sizes()[2] < 1e-6 && u.sizes()[0] > 0.2, "{:?}", u.sizes());
        let mut few = d.clone();
        few.found.iter_mut().skip(4).for_each(|f| *f = false);
        assert!(Motions::from_renders(&few).is_none());
        let mut blank = d.clone();
        blank.coefficients.iter_mut().for_each(|c| *c = 0.0);
        assert!(Motions::from_renders(&blank).is_none(), "no coefficient above 0");
    }
}
