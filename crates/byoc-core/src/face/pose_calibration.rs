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
//! few seconds of video (`--head-turns`) or a live take (`anim::live`).
//!
//! Features are a face less its neutral, so a calibration fitted against one neutral is
//! the same line against another with the intercept moved by the difference of the two
//! ([`PoseCalibration::rebase`]); a saved one ([`PoseCalibration::save`]) stores the
//! intercept against no neutral at all (the face at rest itself), so that it is read
//! against whichever neutral is in use when it is loaded.

use std::path::Path;

use ndarray::{Array2, Axis};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::face::features::{Neutral, Reading, FEATURE_LEN, FEATURE_VERSION, MAX_FEATURE_MAGNITUDE, SHAPE_LEN};
use crate::face::reference::ReferenceFace;

pub const HEAD_TURNS_FORMAT: &str = "byoc-head-turns";
pub const HEAD_TURNS_VERSION: u32 = 1;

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

    /// Fits one on the faces a performer held at rest while turning their head (each its
    /// reading and head angles), against `neutral`: a recording's named frames, a live take,
    /// `byoc track --head-turns`. `what` names those frames in the error when too few of
    /// them have a face.
    pub fn fit_rest_faces<'a>(neutral: &Neutral, faces: impl IntoIterator<Item = (Reading<'a>, [f32; 3])>, what: &str) -> Result<PoseCalibration> {
        let frames = faces.into_iter().map(|(r, pose)| Ok((neutral.features(r)?, pose))).collect::<Result<Vec<_>>>()?;
        if frames.len() < MIN_FRAMES {
            return Err(Error::invalid(format!("{what}: {} of them have a face, {MIN_FRAMES} are needed (a few seconds of turning the head at rest)", frames.len())));
        }
        PoseCalibration::fit(&frames)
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

    /// The same calibration against `to` instead of `from`, the neutral it was fitted
    /// against (features are a face less its neutral: only the intercept moves).
    pub fn rebase(&mut self, from: &Neutral, to: &Neutral) {
        let (from, to) = (from.points.iter().flatten(), to.points.iter().flatten());
        for ((x, a), b) in self.intercept.iter_mut().zip(from).zip(to) {
            *x += a - b;
        }
    }

    /// Saves it, atomically (a performer's calibration is their work), with its intercept
    /// made absolute by adding back `neutral`, the one it is against.
    pub fn save(&self, neutral: &Neutral, path: &Path) -> Result<()> {
        let rest: Vec<f32> = self.intercept.iter().zip(neutral.points.iter().flatten()).map(|(x, n)| x + n).collect();
        let file = HeadTurnsFile {
            format: HEAD_TURNS_FORMAT.into(),
            version: HEAD_TURNS_VERSION,
            feature_version: FEATURE_VERSION,
            reference: ReferenceFace::builtin().fingerprint(),
            frames: self.frames,
            spread: self.spread,
            rest,
            slopes: self.slopes.to_vec(),
        };
        let text = serde_json::to_string(&file).expect("a calibration serialises");
        crate::util::fsutil::write_atomic(path, text.as_bytes())
    }

    /// A calibration saved with [`PoseCalibration::save`], against `neutral`; a damaged
    /// file or one of another feature layout is refused.
    pub fn load(path: &Path, neutral: &Neutral) -> Result<PoseCalibration> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        let bad = |m: String| Error::format(path.display().to_string(), m);
        let f: HeadTurnsFile = serde_json::from_str(&text).map_err(|e| bad(e.to_string()))?;
        if f.format != HEAD_TURNS_FORMAT {
            return Err(bad(format!("not a BYOC head-turn calibration (format {:?})", f.format)));
        }
        if f.version != HEAD_TURNS_VERSION {
            return Err(bad(format!("head-turn calibration version {} is not supported (this build reads {HEAD_TURNS_VERSION})", f.version)));
        }
        if f.feature_version != FEATURE_VERSION || f.reference != ReferenceFace::builtin().fingerprint() {
            return Err(bad(format!("made for feature layout {} ({}), this build reads {FEATURE_VERSION}: take the head turns again", f.feature_version, f.reference)));
        }
        if f.rest.len() != SHAPE_LEN || f.slopes.len() != 3 || f.slopes.iter().any(|s| s.len() != SHAPE_LEN) {
            return Err(bad(format!("expected {SHAPE_LEN} rest values and 3 × {SHAPE_LEN} slopes")));
        }
        if f.frames < MIN_FRAMES || f.rest.iter().chain(f.slopes.iter().flatten()).chain(&f.spread).any(|v| !v.is_finite() || v.abs() > MAX_FEATURE_MAGNITUDE) || f.spread.iter().any(|&v| v < 0.0) {
            return Err(bad(format!("values must be finite numbers within ±{MAX_FEATURE_MAGNITUDE}, from at least {MIN_FRAMES} frames")));
        }
        let intercept = f.rest.iter().zip(neutral.points.iter().flatten()).map(|(r, n)| r - n).collect();
        let slopes = [0, 1, 2].map(|k| f.slopes[k].clone());
        Ok(PoseCalibration { intercept, slopes, frames: f.frames, spread: f.spread })
    }

    /// The root-mean-square size (landmark units) of what it subtracts at `pose`.
    pub fn size_at(&self, pose: [f32; 3]) -> f32 {
        let mut x = vec![0.0; FEATURE_LEN];
        self.correct(&mut x, pose).expect("a feature vector of the right length");
        (x[..SHAPE_LEN].iter().map(|v| v * v).sum::<f32>() / SHAPE_LEN as f32).sqrt()
    }
}

/// A saved calibration: the face at rest at a straight head (absolute, head-frame
/// coordinates) and the offsets per degree of each angle.
#[derive(Serialize, Deserialize)]
struct HeadTurnsFile {
    format: String,
    version: u32,
    feature_version: u32,
    reference: String,
    frames: usize,
    spread: [f32; 3],
    rest: Vec<f32>,
    slopes: Vec<Vec<f32>>,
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

    /// A neutral whose every coordinate is moved by `by`.
    fn moved(n: &Neutral, by: f32) -> Neutral {
        Neutral { points: n.points.iter().map(|p| p.map(|v| v + by)).collect(), ..n.clone() }
    }

    #[test]
    fn against_another_neutral_it_is_the_fit_on_the_same_faces_against_that_one() {
        let f = frames(30, 0.05, 0.01, 8.0);
        let generic = Neutral::generic();
        let other = moved(&generic, 0.02);
        // the same faces against `other` are 0.02 less on every value
        let against_other: Vec<_> = f.iter().map(|(x, p)| (x.iter().enumerate().map(|(j, v)| if j < SHAPE_LEN { v - 0.02 } else { *v }).collect(), *p)).collect();
        let mut c = C::fit(&f).unwrap();
        c.rebase(&generic, &other);
        let want = C::fit(&against_other).unwrap();
        let close = |a: &[f32], b: &[f32]| a.iter().zip(b).all(|(a, b)| (a - b).abs() < 1e-5);
        assert!(close(&c.intercept, &want.intercept), "intercepts");
        // (the same up to the rounding of the moved values)
        assert!((0..3).all(|k| close(&c.slopes[k], &want.slopes[k])), "slopes");
    }

    #[test]
    fn a_saved_calibration_loads_against_the_neutral_in_use_and_damage_is_refused() {
        let dir = std::env::temp_dir().join(format!("byoc-head-turns-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("me.json");
        let generic = Neutral::generic();
        let other = moved(&generic, -0.01);
        let c = C::fit(&frames(20, 0.05, 0.01, 8.0)).unwrap();
        c.save(&generic, &path).unwrap();
        assert_eq!(C::load(&path, &generic).unwrap().intercept.len(), SHAPE_LEN);
        let same = C::load(&path, &generic).unwrap();
        assert!(same.intercept.iter().zip(&c.intercept).all(|(a, b)| (a - b).abs() < 1e-6) && same.slopes == c.slopes && same.frames == 20);
        let mut rebased = c.clone();
        rebased.rebase(&generic, &other);
        let loaded = C::load(&path, &other).unwrap();
        assert!(loaded.intercept.iter().zip(&rebased.intercept).all(|(a, b)| (a - b).abs() < 1e-6));
        // damaged, of another version, with a NaN, or cut short: refused
        let text = std::fs::read_to_string(&path).unwrap();
        for (what, bad) in [
            ("cut", text[..text.len() / 2].to_string()),
            ("version", text.replacen("\"version\":1", "\"version\":9", 1)),
            ("layout", text.replacen(&format!("\"feature_version\":{FEATURE_VERSION}"), "\"feature_version\":1", 1)),
            ("frames", text.replacen("\"frames\":20", "\"frames\":2", 1)),
            ("format", text.replacen(HEAD_TURNS_FORMAT, "byoc-range", 1)),
        ] {
            assert_ne!(bad, text, "{what}: the damage took");
            std::fs::write(&path, &bad).unwrap();
            assert!(matches!(C::load(&path, &generic), Err(Error::Format { .. })), "{what}");
        }
        assert!(C::load(&dir.join("missing.json"), &generic).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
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
