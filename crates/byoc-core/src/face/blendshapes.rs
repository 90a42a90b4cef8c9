//! MediaPipe FaceLandmarker's blendshape model: x, y of 146 of the 478 landmarks (image
//! pixels; the model normalises position and scale itself) -> 52 ARKit-named scores in
//! [0, 1], `_neutral` first. Trained by its authors on many people, so its scores carry
//! little of one face's identity: the part of the expression code that transfers.

use std::path::Path;

use glam::Vec3;
use ort::session::Session;
use ort::value::TensorRef;

use crate::error::{Error, Result};
use crate::onnx::model::{open_session, SessionOptions, TensorSpec};

pub const NUM_SCORES: usize = 52;

/// The landmarks the model reads, in its input order (indices into the 478-point layout:
/// 468 mesh points, then the 10 iris points). From MediaPipe's face blendshapes graph.
pub const SUBSET: [usize; 146] = [
    0, 1, 4, 5, 6, 7, 8, 10, 13, 14, 17, 21, 33, 37, 39, 40, 46, 52, 53, 54, 55, 58, 61, 63, 65, 66, 67, 70, 78, 80, 81,
    82, 84, 87, 88, 91, 93, 95, 103, 105, 107, 109, 127, 132, 133, 136, 144, 145, 146, 148, 149, 150, 152, 153, 154, 155,
    157, 158, 159, 160, 161, 162, 163, 168, 172, 173, 176, 178, 181, 185, 191, 195, 197, 234, 246, 249, 251, 263, 267,
    269, 270, 276, 282, 283, 284, 285, 288, 291, 293, 295, 296, 297, 300, 308, 310, 311, 312, 314, 317, 318, 321, 323,
    324, 332, 334, 336, 338, 356, 361, 362, 365, 373, 374, 375, 377, 378, 379, 380, 381, 382, 384, 385, 386, 387, 388,
    389, 390, 397, 398, 400, 402, 405, 409, 415, 454, 466, 468, 469, 470, 471, 472, 473, 474, 475, 476, 477,
];

/// The model's outputs in order (ARKit names; `tongueOut` is not among them).
pub const NAMES: [&str; NUM_SCORES] = [
    "_neutral", "browDownLeft", "browDownRight", "browInnerUp", "browOuterUpLeft", "browOuterUpRight", "cheekPuff",
    "cheekSquintLeft", "cheekSquintRight", "eyeBlinkLeft", "eyeBlinkRight", "eyeLookDownLeft", "eyeLookDownRight",
    "eyeLookInLeft", "eyeLookInRight", "eyeLookOutLeft", "eyeLookOutRight", "eyeLookUpLeft", "eyeLookUpRight",
    "eyeSquintLeft", "eyeSquintRight", "eyeWideLeft", "eyeWideRight", "jawForward", "jawLeft", "jawOpen", "jawRight",
    "mouthClose", "mouthDimpleLeft", "mouthDimpleRight", "mouthFrownLeft", "mouthFrownRight", "mouthFunnel", "mouthLeft",
    "mouthLowerDownLeft", "mouthLowerDownRight", "mouthPressLeft", "mouthPressRight", "mouthPucker", "mouthRight",
    "mouthRollLower", "mouthRollUpper", "mouthShrugLower", "mouthShrugUpper", "mouthSmileLeft", "mouthSmileRight",
    "mouthStretchLeft", "mouthStretchRight", "mouthUpperUpLeft", "mouthUpperUpRight", "noseSneerLeft", "noseSneerRight",
];

/// The score a blendshape name stands for, under the name normalisation that bindings
/// and `--topology arkit` use (case, `path.` prefixes, `_L` / `Left`); never `_neutral`.
pub fn arkit_channel(name: &str) -> Option<usize> {
    let n = crate::anim::binding::normalize(name);
    NAMES.iter().skip(1).position(|m| crate::anim::binding::normalize(m) == n).map(|i| i + 1)
}

/// For each score, the index of its other side (`...Left` <-> `...Right`); itself when
/// it has none.
pub fn mirror_channels() -> &'static [usize; NUM_SCORES] {
    static MIRROR: std::sync::OnceLock<[usize; NUM_SCORES]> = std::sync::OnceLock::new();
    MIRROR.get_or_init(|| {
        let mut out = [0; NUM_SCORES];
        for (i, n) in NAMES.iter().enumerate() {
            let other = if let Some(s) = n.strip_suffix("Left") {
                format!("{s}Right")
            } else if let Some(s) = n.strip_suffix("Right") {
                format!("{s}Left")
            } else {
                n.to_string()
            };
            out[i] = NAMES.iter().position(|m| *m == other).unwrap_or(i);
        }
        out
    })
}

const INPUT: &str = "serving_default_input_points:0";
const OUTPUT: &str = "StatefulPartitionedCall:0";

pub struct BlendshapeModel {
    session: Session,
    input: Vec<f32>,
}

impl BlendshapeModel {
    pub const FILE: &'static str = "face_blendshapes.onnx";

    pub fn open(env: &ort::environment::Environment, path: &Path, options: SessionOptions) -> Result<Self> {
        let session = open_session(
            env,
            path,
            &[TensorSpec { name: INPUT, shape: &[1, 146, 2] }],
            &[TensorSpec { name: OUTPUT, shape: &[52] }],
            options,
        )?;
        Ok(BlendshapeModel { session, input: vec![0.0; SUBSET.len() * 2] })
    }

    /// Scores for a face: its 468 landmarks and 10 iris points, image pixels.
    pub fn run(&mut self, points: &[Vec3], iris: &[Vec3]) -> Result<[f32; NUM_SCORES]> {
        let n = crate::face::landmarker::NUM_LANDMARKS;
        if points.len() != n || iris.len() != crate::face::landmarker::NUM_IRIS {
            return Err(Error::invalid("the blendshape model needs 468 landmarks and 10 iris points"));
        }
        for (k, &i) in SUBSET.iter().enumerate() {
            let p = if i < n { points[i] } else { iris[i - n] };
            self.input[2 * k] = p.x;
            self.input[2 * k + 1] = p.y;
        }
        if self.input.iter().any(|v| !v.is_finite()) {
            return Err(Error::invalid("landmarks contain NaN or infinity"));
        }
        let tensor = TensorRef::from_array_view(([1usize, 146, 2], self.input.as_slice()))?;
        let outputs = self.session.run(ort::inputs![INPUT => tensor])?;
        let (_, s) = outputs[OUTPUT].try_extract_tensor::<f32>()?;
        if s.len() != NUM_SCORES {
            return Err(Error::Inference("blendshape model returned a tensor of the wrong size".into()));
        }
        let mut out = [0.0f32; NUM_SCORES];
        for (o, &v) in out.iter_mut().zip(s) {
            *o = if v.is_finite() { v.clamp(0.0, 1.0) } else { 0.0 };
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn capture_app_names_map_to_arkit_channels() {
        let k = |n: &str| arkit_channel(n).map(|i| NAMES[i]);
        assert_eq!(k("eyeBlink_L"), Some("eyeBlinkLeft"));
        assert_eq!(k("mouthSmile_R"), Some("mouthSmileRight"));
        assert_eq!(k("jawOpen"), Some("jawOpen"));
        assert_eq!(k("JAWOPEN"), Some("jawOpen"));
        assert_eq!(k("blendShape1.browInnerUp"), Some("browInnerUp"));
        assert_eq!(k("_neutral"), None);
        assert_eq!(k("tongueOut"), None, "MediaPipe's 52 scores have _neutral, not tongueOut");
        assert_eq!(k("Fcl_EYE_Close"), None);
    }
}
