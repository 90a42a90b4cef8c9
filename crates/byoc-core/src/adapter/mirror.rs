//! Mirror images of training samples. A render seen in a mirror is a render of the
//! mirrored character making the mirrored expression, so each sample gives a second one for
//! nothing: in the head frame every landmark offset moves to its mirror partner with x
//! negated, MediaPipe's Left and Right scores swap, yaw and roll change sign, and the
//! labels of left/right pairs swap. The pairs are the dataset's, checked on the character's
//! geometry (`synth::sides`), or by name for datasets made before. The mirror image of a
//! one-sided shape without a partner is a motion this character cannot make, and whether
//! the mirrored sample shows that shape is not known: training leaves its output out on
//! mirrored samples ([`Mirror::mask`]) rather than teach either answer.
//! It shows the adapter twice the faces and both sides of every one-sided expression.

use crate::face::blendshapes::{mirror_channels, NUM_SCORES};
use crate::face::features::{FEATURE_LEN, SHAPE_LEN};
use crate::face::landmarker::NUM_LANDMARKS;
use crate::face::reference::ReferenceFace;

pub struct Mirror {
    /// Per landmark, its mirror partner (itself on the midline). A property of MediaPipe's
    /// mesh, the same for any reference face read against it.
    points: Vec<usize>,
    scores: &'static [usize; NUM_SCORES],
    /// Per output, the output its mirror image drives (None: none does).
    outputs: Vec<Option<usize>>,
}

impl Mirror {
    /// With a dataset's partners (`Manifest::sides`: as recorded, else by name).
    pub fn new(sides: crate::synth::sides::Sides) -> Mirror {
        Mirror { points: ReferenceFace::builtin().mirror.clone(), scores: mirror_channels(), outputs: sides.partners }
    }

    /// Per output, 1 where a mirrored sample's label is known and 0 where it is not (no
    /// blendshape's mirror image is this one); None when every label is known.
    pub fn mask(&self) -> Option<Vec<f32>> {
        let mut known = vec![0.0f32; self.outputs.len()];
        for p in self.outputs.iter().flatten() {
            known[*p] = 1.0;
        }
        known.contains(&0.0).then_some(known)
    }

    /// Mirrors one sample in place: its features (layout 4), head pose (yaw, pitch,
    /// roll) and labels (0 where not known: see [`Mirror::mask`]).
    pub fn apply(&self, features: &mut [f32], pose: &mut [f32], labels: &mut [f32]) {
        debug_assert!(pose.len() == 3 && labels.len() == self.outputs.len());
        self.features(features);
        pose[0] = -pose[0];
        pose[2] = -pose[2];
        let before: Vec<f32> = labels.to_vec();
        labels.fill(0.0);
        for (j, p) in self.outputs.iter().enumerate() {
            if let Some(p) = p {
                labels[*p] = before[j];
            }
        }
    }

    /// Mirrors one sample's features (layout 4) in place.
    pub fn features(&self, features: &mut [f32]) {
        debug_assert!(features.len() == FEATURE_LEN);
        let before: Vec<f32> = features.to_vec();
        for i in 0..NUM_LANDMARKS {
            let m = self.points[i];
            features[3 * i] = -before[3 * m];
            features[3 * i + 1] = before[3 * m + 1];
            features[3 * i + 2] = before[3 * m + 2];
        }
        for k in 0..NUM_SCORES {
            features[SHAPE_LEN + k] = before[SHAPE_LEN + self.scores[k]];
        }
    }

    /// The mirror image of a whole split.
    pub fn split(&self, s: &crate::adapter::train::SplitArrays) -> crate::adapter::train::SplitArrays {
        let mut m = s.clone();
        for ((mut x, mut pose), mut y) in m.x.rows_mut().into_iter().zip(m.pose.rows_mut()).zip(m.y.rows_mut()) {
            self.apply(x.as_slice_mut().expect("contiguous"), pose.as_slice_mut().expect("contiguous"), y.as_slice_mut().expect("contiguous"));
        }
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::face::blendshapes::NAMES;

    #[test]
    fn a_left_wink_mirrors_to_a_right_wink_and_twice_to_itself() {
        let topology: Vec<String> = ["jawOpen", "eyeBlinkLeft", "eyeBlinkRight", "mouthLeft", "mouthRight"].iter().map(|s| s.to_string()).collect();
        let m = Mirror::new(crate::synth::sides::Sides::by_name(&topology));
        let r = ReferenceFace::builtin();
        // the subject's left eye is at +x in the head frame: pick its outermost point
        let left = (0..NUM_LANDMARKS).max_by(|&a, &b| r.points[a][0].total_cmp(&r.points[b][0])).unwrap();
        let mut x = vec![0.0f32; FEATURE_LEN];
        x[3 * left] = 0.01;
        x[3 * left + 1] = -0.02;
        let blink_l = NAMES.iter().position(|n| *n == "eyeBlinkLeft").unwrap();
        let blink_r = NAMES.iter().position(|n| *n == "eyeBlinkRight").unwrap();
        x[SHAPE_LEN + blink_l] = 0.9;
        let (mut pose, mut y) = (vec![10.0f32, -5.0, 3.0], vec![0.2f32, 0.8, 0.0, 0.6, 0.0]);
        let (x0, pose0, y0) = (x.clone(), pose.clone(), y.clone());
        m.apply(&mut x, &mut pose, &mut y);
        let right = r.mirror[left];
        assert_ne!(right, left);
        assert_eq!((x[3 * right], x[3 * right + 1], x[3 * left]), (-0.01, -0.02, 0.0), "the point moved to its partner, x negated");
        assert_eq!((x[SHAPE_LEN + blink_r], x[SHAPE_LEN + blink_l]), (0.9, 0.0), "MediaPipe's blink score changed sides");
        assert_eq!(pose, vec![-10.0, -5.0, -3.0], "yaw and roll change sign, pitch does not");
        assert_eq!(y, vec![0.2, 0.0, 0.8, 0.0, 0.6], "the wink and the mouth's direction changed sides");
        m.apply(&mut x, &mut pose, &mut y);
        assert_eq!((x, pose, y), (x0, pose0, y0), "a mirror twice is no mirror");
    }
}
