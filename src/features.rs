//! Expression features: the landmarks in the head's own frame (pose and scale removed by
//! the reference fit), as displacements from a neutral face.
//!
//! Layout version 1 ([`FEATURE_VERSION`]): 468 landmarks × (x, y, z) in landmark order,
//! [`FEATURE_LEN`] = 1404 values, in reference units (one outer inter-ocular distance),
//! head-frame axes as documented in `pose`. Anything trained on features records this
//! version and the reference fingerprint, and refuses features of another layout.

use glam::Vec3;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::landmarker::NUM_LANDMARKS;
use crate::pose::{to_camera, Similarity};
use crate::reference::ReferenceFace;

pub const FEATURE_VERSION: u32 = 1;
pub const FEATURE_LEN: usize = NUM_LANDMARKS * 3;

/// The landmarks (image pixels) in the head frame of `fit`.
pub fn head_shape(image_points: &[Vec3], fit: &Similarity) -> Vec<Vec3> {
    image_points.iter().map(|&p| fit.invert_point(to_camera(p))).collect()
}

/// Where a neutral face came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NeutralSource {
    /// The built-in reference face (nobody's face in particular).
    Generic,
    /// A frame the user picked.
    Calibrated,
    /// The per-coordinate median over a clip.
    Auto,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Neutral {
    pub source: NeutralSource,
    pub points: Vec<[f32; 3]>,
}

impl Neutral {
    pub fn generic() -> Neutral {
        Neutral { source: NeutralSource::Generic, points: ReferenceFace::builtin().points.clone() }
    }

    pub fn calibrated(shape: &[Vec3]) -> Result<Neutral> {
        check_shape(shape)?;
        Ok(Neutral { source: NeutralSource::Calibrated, points: shape.iter().map(|p| p.to_array()).collect() })
    }

    /// Robust baseline over a clip: the median of each coordinate across its frames, so
    /// that expressions held for less than half the clip do not shift it.
    pub fn auto(shapes: &[Vec<Vec3>]) -> Result<Neutral> {
        if shapes.is_empty() {
            return Err(Error::invalid("automatic neutral needs at least one frame with a face"));
        }
        for s in shapes {
            check_shape(s)?;
        }
        let mut column = Vec::with_capacity(shapes.len());
        let mut points = vec![[0.0f32; 3]; NUM_LANDMARKS];
        for (i, p) in points.iter_mut().enumerate() {
            for (c, v) in p.iter_mut().enumerate() {
                column.clear();
                column.extend(shapes.iter().map(|s| s[i][c]));
                *v = median(&mut column);
            }
        }
        Ok(Neutral { source: NeutralSource::Auto, points })
    }

    pub fn features(&self, shape: &[Vec3]) -> Result<Vec<f32>> {
        check_shape(shape)?;
        let mut out = Vec::with_capacity(FEATURE_LEN);
        for (p, n) in shape.iter().zip(&self.points) {
            out.extend_from_slice(&[p.x - n[0], p.y - n[1], p.z - n[2]]);
        }
        Ok(out)
    }
}

/// How a clip's neutral is chosen (`--neutral auto|none|FRAME` on the command line).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NeutralChoice {
    /// The per-coordinate median over the clip's faces (generic when there are none).
    Auto,
    /// The built-in generic neutral.
    Generic,
    /// The face in this frame (0-based): a calibration frame.
    Frame(usize),
}

impl std::str::FromStr for NeutralChoice {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "auto" => Ok(NeutralChoice::Auto),
            "none" => Ok(NeutralChoice::Generic),
            n => n.parse().map(NeutralChoice::Frame).map_err(|_| format!("expected auto, none or a frame number, got `{n}`")),
        }
    }
}

impl NeutralChoice {
    /// The neutral for a clip whose frames have these head shapes (None: no face).
    pub fn resolve<'a>(self, frames: impl IntoIterator<Item = Option<&'a [Vec3]>>) -> Result<Neutral> {
        let frames: Vec<Option<&[Vec3]>> = frames.into_iter().collect();
        match self {
            NeutralChoice::Generic => Ok(Neutral::generic()),
            NeutralChoice::Auto => {
                let shapes: Vec<Vec<Vec3>> = frames.iter().flatten().map(|s| s.to_vec()).collect();
                if shapes.is_empty() { Ok(Neutral::generic()) } else { Neutral::auto(&shapes) }
            }
            NeutralChoice::Frame(n) => match frames.get(n) {
                Some(Some(shape)) => Neutral::calibrated(shape),
                _ => Err(Error::invalid(format!("--neutral {n}: that frame does not exist or has no face"))),
            },
        }
    }
}

fn check_shape(shape: &[Vec3]) -> Result<()> {
    if shape.len() != NUM_LANDMARKS {
        return Err(Error::invalid(format!("face shape has {} points, expected {NUM_LANDMARKS}", shape.len())));
    }
    if shape.iter().any(|p| !p.is_finite()) {
        return Err(Error::invalid("face shape has non-finite points"));
    }
    Ok(())
}

fn median(v: &mut [f32]) -> f32 {
    v.sort_by(f32::total_cmp);
    let n = v.len();
    if n % 2 == 1 { v[n / 2] } else { 0.5 * (v[n / 2 - 1] + v[n / 2]) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{EulerRot, Quat};

    fn shape(offset: f32) -> Vec<Vec3> {
        (0..NUM_LANDMARKS).map(|i| Vec3::new(i as f32 * 0.01, (i % 7) as f32 * 0.1, offset)).collect()
    }

    #[test]
    fn neutral_subtraction_gives_displacements() {
        let n = Neutral::calibrated(&shape(0.0)).unwrap();
        let mut s = shape(0.0);
        s[13].y += 0.25; // one lip point moves up
        let f = n.features(&s).unwrap();
        assert_eq!(f.len(), FEATURE_LEN);
        assert!((f[13 * 3 + 1] - 0.25).abs() < 1e-6);
        assert_eq!(f.iter().filter(|v| v.abs() > 1e-6).count(), 1);
        // the neutral itself has zero features
        assert!(n.features(&shape(0.0)).unwrap().iter().all(|v| *v == 0.0));
    }

    #[test]
    fn auto_neutral_is_robust_to_a_minority_of_expressions() {
        let mut frames = vec![shape(0.0); 7];
        for f in frames.iter_mut().take(3) {
            f[13].y += 0.5; // mouth open in 3 of 7 frames
        }
        let n = Neutral::auto(&frames).unwrap();
        assert_eq!(n.source, NeutralSource::Auto);
        assert!((n.points[13][1] - shape(0.0)[13].y).abs() < 1e-6);
        assert!(Neutral::auto(&[]).is_err());
    }

    #[test]
    fn neutral_choices_resolve() {
        let (a, b) = (shape(0.0), shape(1.0));
        let frames = [Some(&a[..]), None, Some(&b[..])];
        assert_eq!("auto".parse::<NeutralChoice>().unwrap(), NeutralChoice::Auto);
        assert_eq!("none".parse::<NeutralChoice>().unwrap(), NeutralChoice::Generic);
        assert!("x".parse::<NeutralChoice>().is_err());
        let n = "2".parse::<NeutralChoice>().unwrap().resolve(frames).unwrap();
        assert_eq!((n.source, n.points[0][2]), (NeutralSource::Calibrated, 1.0));
        assert!(NeutralChoice::Frame(1).resolve(frames).is_err(), "no face in frame 1");
        assert!(NeutralChoice::Frame(9).resolve(frames).is_err());
        assert_eq!(NeutralChoice::Auto.resolve(frames).unwrap().source, NeutralSource::Auto);
        assert_eq!(NeutralChoice::Auto.resolve([None]).unwrap().source, NeutralSource::Generic);
    }

    #[test]
    fn bad_shapes_are_rejected() {
        let n = Neutral::generic();
        assert!(n.features(&shape(0.0)[..100]).is_err());
        let mut s = shape(0.0);
        s[5].x = f32::NAN;
        assert!(n.features(&s).is_err());
        assert!(Neutral::calibrated(&s).is_err());
    }

    #[test]
    fn features_do_not_depend_on_head_pose() {
        let reference = ReferenceFace::builtin();
        let mut face: Vec<Vec3> = reference.shape().to_vec();
        face[14].y -= 0.1; // an expression
        let mut feats = Vec::new();
        for (yaw, pitch, roll, s) in [(0.0f32, 0.0f32, 0.0f32, 100.0f32), (25.0, -10.0, 8.0, 60.0)] {
            let pose = Similarity {
                rotation: Quat::from_euler(EulerRot::YXZ, yaw.to_radians(), pitch.to_radians(), roll.to_radians()),
                scale: s,
                translation: Vec3::new(300.0, -240.0, 0.0),
            };
            // to image pixels: camera (x, y, z) -> (x, -y, -z)
            let image: Vec<Vec3> = face.iter().map(|&p| to_camera(pose.apply(p))).collect();
            let fit = reference.fit(&image.iter().map(|&p| to_camera(p)).collect::<Vec<_>>()).unwrap();
            feats.push(Neutral::generic().features(&head_shape(&image, &fit)).unwrap());
        }
        let diff = feats[0].iter().zip(&feats[1]).map(|(a, b)| (a - b).abs()).fold(0.0, f32::max);
        assert!(diff < 1e-4, "features changed with pose by {diff}");
        assert!((feats[0][14 * 3 + 1] + 0.1).abs() < 1e-3);
    }
}
