//! What each blendshape does to the face, measured on the character's geometry: the motion
//! of every mesh landmark (the vertices [`LandmarkAnchors`] pinned under the base model's
//! landmarks) at full weight against the rest pose, in a frame of the face itself.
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
        let Some(frame) = Frame::of(&rest) else { return Ok(None) };
        let mut shapes = Vec::with_capacity(n);
        for j in 0..n {
            let mut w = vec![0.0; n];
            w[j] = 1.0;
            let posed = anchors.points(&c.pose(&w)?).ok_or_else(unpinned)?;
            shapes.push(posed.iter().zip(&rest).map(|(p, r)| frame.apply(*p - *r)).collect());
        }
        Ok(Some(Motions { shapes }))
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
}
