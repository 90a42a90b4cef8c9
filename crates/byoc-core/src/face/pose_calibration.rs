//! How a face at rest reads as the head turns, so that a turn is not read as expression.
//!
//! The landmark model does not read a turned head exactly as the same face turned, and how
//! far it is off depends on the face. The pose fit removes the rotation, not that residue,
//! so a face at rest turned as a dataset's renders are (up to 12 degrees) shows landmark
//! offsets a third the size of an expression's. An adapter learns its own character's
//! residue (it is trained on it at every pose) and reads another face's as expression
//! (README, "Head-turn calibration").
//!
//! A calibration is fitted from frames of one face held at rest while the head turns:
//! per landmark coordinate, an intercept (what the face at rest reads at a straight head,
//! against its neutral) and a slope per angle, by least squares with a small ridge so
//! that an axis the frames barely turn about gets no slope. [`PoseCalibration::correct`]
//! subtracts it from a frame's landmark offsets; the blendshape scores are left as they
//! are. Datasets fit one on their character's rest renders; a performer's comes from a
//! few seconds of video (`--head-turns`).

use ndarray::{Array2, Axis};

use crate::error::{Error, Result};
use crate::face::features::{FEATURE_LEN, MAX_FEATURE_MAGNITUDE, SHAPE_LEN};

/// The fewest frames a calibration is fitted from.
pub const MIN_FRAMES: usize = 8;
/// The slopes' ridge: as if the frames had also held the head still at this many degrees'
/// spread about each axis, so that an axis turned by less than about this gets no slope.
const RIDGE_DEGREES: f64 = 1.0;
/// The largest head angle (degrees) the calibration extrapolates to: beyond it a frame is
/// corrected as if at this angle, not by an ever larger line.
const MAX_DEGREES: f32 = 30.0;

#[derive(Clone, Debug, PartialEq)]
pub struct PoseCalibration {
    /// [`SHAPE_LEN`] values: the face at rest at a straight head, against its neutral.
    intercept: Vec<f32>,
    /// Per angle (yaw, pitch, roll) [`SHAPE_LEN`] values: the offsets per degree.
    slopes: [Vec<f32>; 3],
    frames: usize,
    /// The spread (standard deviation, degrees) of each angle over the frames.
    spread: [f32; 3],
}

impl PoseCalibration {
    /// Fits a calibration on features (relative to the neutral they will be used with) and
    /// head angles (degrees) of frames of a face at rest.
    pub fn fit(frames: &[(Vec<f32>, [f32; 3])]) -> Result<PoseCalibration> {
        let n = frames.len();
        if n < MIN_FRAMES {
            return Err(Error::invalid(format!("a head-turn calibration needs at least {MIN_FRAMES} frames with a face, got {n}")));
        }
        for (x, p) in frames {
            if x.len() != FEATURE_LEN {
                return Err(Error::invalid(format!("a calibration frame has {} features, expected {FEATURE_LEN}", x.len())));
            }
            if x.iter().chain(p).any(|v| !v.is_finite() || v.abs() > MAX_FEATURE_MAGNITUDE) {
                return Err(Error::invalid(format!("calibration frames must be finite numbers within ±{MAX_FEATURE_MAGNITUDE}")));
            }
        }
        let poses = Array2::from_shape_fn((n, 3), |(i, k)| frames[i].1[k] as f64);
        let values = Array2::from_shape_fn((n, SHAPE_LEN), |(i, j)| frames[i].0[j] as f64);
        let pose_mean = poses.mean_axis(Axis(0)).expect("n >= MIN_FRAMES");
        let value_mean = values.mean_axis(Axis(0)).expect("n >= MIN_FRAMES");
        let pc = &poses - &pose_mean;
        let vc = &values - &value_mean;
        let cov = pc.t().dot(&pc);
        let cross = pc.t().dot(&vc);
        let b = crate::util::linalg::cholesky_solve(&cov, n as f64 * RIDGE_DEGREES * RIDGE_DEGREES, &cross).ok_or_else(|| Error::invalid("the calibration's head angles could not be fitted"))?;
        let intercept: Vec<f32> = (0..SHAPE_LEN).map(|j| (value_mean[j] - (0..3).map(|k| b[[k, j]] * pose_mean[k]).sum::<f64>()) as f32).collect();
        let slopes = [0, 1, 2].map(|k| b.row(k).iter().map(|&v| v as f32).collect::<Vec<f32>>());
        let spread = [0, 1, 2].map(|k| (pc.column(k).dot(&pc.column(k)) / n as f64).sqrt() as f32);
        Ok(PoseCalibration { intercept, slopes, frames: n, spread })
    }

    /// Subtracts from `features` what the face at rest reads at `pose` (degrees).
    pub fn correct(&self, features: &mut [f32], pose: [f32; 3]) -> Result<()> {
        if features.len() != FEATURE_LEN {
            return Err(Error::invalid(format!("{} features, expected {FEATURE_LEN}", features.len())));
        }
        if pose.iter().any(|v| !v.is_finite()) {
            return Err(Error::invalid("head angles must be finite numbers"));
        }
        let p = pose.map(|v| v.clamp(-MAX_DEGREES, MAX_DEGREES));
        for (j, x) in features[..SHAPE_LEN].iter_mut().enumerate() {
            *x -= self.intercept[j] + self.slopes[0][j] * p[0] + self.slopes[1][j] * p[1] + self.slopes[2][j] * p[2];
        }
        Ok(())
    }

    /// The same on a copy.
    pub fn corrected(&self, features: &[f32], pose: [f32; 3]) -> Result<Vec<f32>> {
        let mut x = features.to_vec();
        self.correct(&mut x, pose)?;
        Ok(x)
    }

    /// How many frames it was fitted from.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// The spread (standard deviation, degrees) of yaw, pitch and roll over those frames.
    pub fn spread(&self) -> [f32; 3] {
        self.spread
    }

    /// The root-mean-square size (landmark units) of what it subtracts at `pose`.
    pub fn size_at(&self, pose: [f32; 3]) -> f32 {
        let mut x = vec![0.0; FEATURE_LEN];
        self.correct(&mut x, pose).expect("a feature vector of the right length");
        (x[..SHAPE_LEN].iter().map(|v| v * v).sum::<f32>() / SHAPE_LEN as f32).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use PoseCalibration as C;

    /// A face whose rest reads `a + b * yaw` on every value, plus a little noise.
    fn frames(n: usize, a: f32, b: f32, pitch_spread: f32) -> Vec<(Vec<f32>, [f32; 3])> {
        let mut rng = crate::util::rng::Rng::new(3);
        (0..n)
            .map(|_| {
                let p = [rng.range(-12.0, 12.0), rng.range(-pitch_spread, pitch_spread), 0.0];
                let x = (0..FEATURE_LEN).map(|j| if j < SHAPE_LEN { a + b * p[0] + 0.001 * rng.normal() } else { 0.3 }).collect();
                (x, p)
            })
            .collect()
    }

    #[test]
    fn a_turn_at_rest_is_taken_out_and_an_expression_is_kept() {
        let f = frames(40, 0.05, 0.01, 8.0);
        let c = C::fit(&f).unwrap();
        assert_eq!(c.frames(), 40);
        // the face at rest at any pose, the calibration frames' or new ones, reads ~0
        for yaw in [-15.0f32, 0.0, 7.0, 20.0] {
            let mut x: Vec<f32> = (0..FEATURE_LEN).map(|j| if j < SHAPE_LEN { 0.05 + 0.01 * yaw } else { 0.3 }).collect();
            c.correct(&mut x, [yaw, 3.0, 0.0]).unwrap();
            // (the ridge shrinks a slope by 2% at this spread: 0.004 at 20 degrees, against 0.25 uncorrected)
            assert!(x[..SHAPE_LEN].iter().all(|v| v.abs() < 0.01), "yaw {yaw}: {}", x[0]);
            // the scores are not the calibration's
            assert!(x[SHAPE_LEN..].iter().all(|&v| v == 0.3));
        }
        // an expression on top of the rest keeps its size
        let mut x: Vec<f32> = (0..FEATURE_LEN).map(|j| if j < SHAPE_LEN { 0.05 + 0.01 * 10.0 + if j == 7 { 0.4 } else { 0.0 } } else { 0.0 }).collect();
        c.correct(&mut x, [10.0, 0.0, 0.0]).unwrap();
        assert!((x[7] - 0.4).abs() < 0.005 && x[8].abs() < 0.005, "{} {}", x[7], x[8]);
        assert!((c.size_at([10.0, 0.0, 0.0]) - 0.15).abs() < 0.005);
    }

    #[test]
    fn an_axis_the_head_did_not_turn_about_gets_no_slope() {
        // the frames never turn about roll: whatever a roll does, it is not made up
        let c = C::fit(&frames(40, 0.0, 0.01, 8.0)).unwrap();
        assert!(c.spread()[2] == 0.0 && c.spread()[0] > 5.0);
        assert!(c.slopes[2].iter().all(|v| v.abs() < 1e-6));
        // beyond the clamp the correction stops growing
        assert_eq!(c.size_at([90.0, 0.0, 0.0]), c.size_at([MAX_DEGREES, 0.0, 0.0]));
    }

    #[test]
    fn bad_frames_are_refused() {
        assert!(C::fit(&frames(MIN_FRAMES - 1, 0.0, 0.01, 8.0)).is_err());
        let mut f = frames(20, 0.0, 0.01, 8.0);
        f[3].0[5] = f32::NAN;
        assert!(C::fit(&f).is_err());
        let mut f = frames(20, 0.0, 0.01, 8.0);
        f[2].0.pop();
        assert!(C::fit(&f).is_err());
        let c = C::fit(&frames(20, 0.0, 0.01, 8.0)).unwrap();
        assert!(c.correct(&mut vec![0.0; FEATURE_LEN - 1], [0.0; 3]).is_err());
        assert!(c.correct(&mut vec![0.0; FEATURE_LEN], [f32::NAN, 0.0, 0.0]).is_err());
    }
}
