//! MediaPipe's iris model: the 10 iris points (centre + 4 on the rim, per eye) that the
//! blendshape model reads, from a 64x64 crop around each eye.
//!
//! Each eye's crop is a square of 2.3 times its corner-to-corner distance, centred between
//! the corners and turned so the corner line is level. Neither eye is mirrored: measured
//! against MediaPipe FaceLandmarker's own iris points on the sample photos, the unmirrored
//! crops put the points closest (0.8-1.3% of the inter-ocular distance).

use std::path::Path;

use glam::{Vec2, Vec3};
use ort::session::Session;
use ort::value::TensorRef;

use crate::error::{Error, Result};
use crate::frame::Frame;
use crate::model::{open_session, SessionOptions, TensorSpec};
use crate::roi::{Border, Roi};

pub const INPUT_SIZE: usize = 64;
/// Iris points in the 478-point layout: 468..473 the subject's right eye, 473..478 the left.
pub const NUM_IRIS: usize = 10;
/// Eye corners (outer, inner) in image order left -> right: right eye, then left eye.
const EYES: [(usize, usize); 2] = [(33, 133), (362, 263)];
const CROP_SCALE: f32 = 2.3;

pub struct IrisModel {
    session: Session,
    input: Vec<f32>,
}

impl IrisModel {
    pub const FILE: &'static str = "iris_landmark.onnx";

    pub fn open(env: &ort::environment::Environment, path: &Path, options: SessionOptions) -> Result<Self> {
        let session = open_session(
            env,
            path,
            &[TensorSpec { name: "input_1", shape: &[1, 64, 64, 3] }],
            &[
                TensorSpec { name: "output_eyes_contours_and_brows", shape: &[1, 213] },
                TensorSpec { name: "output_iris", shape: &[1, 15] },
            ],
            options,
        )?;
        Ok(IrisModel { session, input: vec![0.0; INPUT_SIZE * INPUT_SIZE * 3] })
    }

    /// The crop of one eye, from its two corners (image pixels).
    pub fn eye_roi(a: Vec2, b: Vec2) -> Roi {
        let d = b - a;
        Roi { center: (a + b) * 0.5, size: d.length() * CROP_SCALE, rotation: d.y.atan2(d.x) }
    }

    /// Iris points of both eyes (image pixels, z in the landmarks' pixel scale) for a face
    /// whose 468 landmarks are `points`.
    pub fn run(&mut self, frame: &Frame, points: &[Vec3]) -> Result<[Vec3; NUM_IRIS]> {
        let mut out = [Vec3::ZERO; NUM_IRIS];
        for (e, &(a, b)) in EYES.iter().enumerate() {
            let (pa, pb) = (points[a].truncate(), points[b].truncate());
            let roi = Self::eye_roi(pa, pb);
            if !(roi.size.is_finite() && roi.size > 1.0 && roi.center.is_finite()) {
                return Err(Error::invalid("degenerate eye region"));
            }
            roi.crop(frame, INPUT_SIZE, 0.0, 1.0, Border::Replicate, &mut self.input);
            let tensor = TensorRef::from_array_view(([1usize, 64, 64, 3], self.input.as_slice()))?;
            let outputs = self.session.run(ort::inputs!["input_1" => tensor])?;
            let (_, iris) = outputs["output_iris"].try_extract_tensor::<f32>()?;
            if iris.len() != 15 {
                return Err(Error::Inference("iris model returned a tensor of the wrong size".into()));
            }
            let inv = 1.0 / INPUT_SIZE as f32;
            for (k, c) in iris.chunks_exact(3).enumerate() {
                let p = roi.to_image(Vec2::new(c[0] * inv, c[1] * inv));
                out[e * 5 + k] = Vec3::new(p.x, p.y, c[2] * roi.size * inv);
            }
        }
        Ok(out)
    }
}
