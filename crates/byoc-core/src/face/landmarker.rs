//! MediaPipe FaceLandmarker's landmark model (v2): crop a rotated ROI to 256x256, run,
//! and map the 468 face-mesh points and the 10 iris points back into image pixels.
//!
//! It replaced the legacy 468-point model (192x192) and the separate iris model: the
//! blendshape model was trained on this model's points, and fed them it gives
//! FaceLandmarker's own scores (`make bench` prints the gap). The first 468
//! points keep the face mesh's topology, so everything downstream reads them unchanged.

use std::path::Path;

use glam::{Vec2, Vec3};
use ort::session::Session;
use ort::value::TensorRef;

use crate::error::{Error, Result};
use crate::face::frame::Frame;
use crate::onnx::model::{open_session, SessionOptions, TensorSpec};
use crate::face::roi::{Border, Roi};

pub const INPUT_SIZE: usize = 256;
pub const NUM_LANDMARKS: usize = 468;
/// Iris points after the mesh: 468..473 the subject's right eye (centre, then 4 on the
/// rim), 473..478 the left.
pub const NUM_IRIS: usize = 10;
const INPUT: &str = "input_12";
const POINTS: &str = "Identity";
const PRESENCE: &str = "Identity_1";
/// A third head of the model that nothing here reads (listed so the file's tensors are
/// checked in full).
const UNUSED: &str = "Identity_2";

/// Landmarks in image pixels: x right, y down, z depth in the same pixel scale with
/// smaller values closer to the camera (the model's convention).
#[derive(Clone, Debug)]
pub struct Landmarks {
    pub points: Vec<Vec3>,
    /// The 10 iris points, same units as `points`.
    pub iris: [Vec3; NUM_IRIS],
    /// Face-presence probability from the model's second head.
    pub presence: f32,
}

impl Landmarks {
    /// Axis-aligned bounding box in the image.
    pub fn bounds(&self) -> (Vec2, Vec2) {
        let mut lo = Vec2::splat(f32::INFINITY);
        let mut hi = Vec2::splat(f32::NEG_INFINITY);
        for p in &self.points {
            lo = lo.min(p.truncate());
            hi = hi.max(p.truncate());
        }
        (lo, hi)
    }

    /// The ROI for the next video frame (MediaPipe's landmarks-to-ROI rule: bounding
    /// box, eye line 33 -> 263 levelled, square on the long side, 1.5x).
    pub fn next_roi(&self) -> Roi {
        let (lo, hi) = self.bounds();
        Roi::around_box(lo, hi, self.points[33].truncate(), self.points[263].truncate(), 1.5)
    }

    /// Distance between the outer eye corners in the image plane, in pixels.
    pub fn interocular(&self) -> f32 {
        (self.points[33].truncate() - self.points[263].truncate()).length()
    }
}

pub struct FaceLandmarker {
    session: Session,
    input: Vec<f32>,
}

impl FaceLandmarker {
    pub const FILE: &'static str = "face_landmarks_v2.onnx";

    pub fn open(env: &ort::environment::Environment, path: &Path, options: SessionOptions) -> Result<Self> {
        let session = open_session(
            env,
            path,
            &[TensorSpec { name: INPUT, shape: &[1, 256, 256, 3] }],
            &[
                TensorSpec { name: POINTS, shape: &[1, 1, 1, 1434] },
                TensorSpec { name: PRESENCE, shape: &[1, 1, 1, 1] },
                TensorSpec { name: UNUSED, shape: &[1, 1] },
            ],
            options,
        )?;
        Ok(FaceLandmarker { session, input: vec![0.0; INPUT_SIZE * INPUT_SIZE * 3] })
    }

    pub fn run(&mut self, frame: &Frame, roi: &Roi) -> Result<Landmarks> {
        if !(roi.size.is_finite() && roi.size > 1.0 && roi.center.is_finite() && roi.rotation.is_finite()) {
            return Err(Error::invalid(format!("degenerate ROI {roi:?}")));
        }
        roi.crop(frame, INPUT_SIZE, 0.0, 1.0, Border::Replicate, &mut self.input);
        let tensor = TensorRef::from_array_view(([1usize, INPUT_SIZE, INPUT_SIZE, 3], self.input.as_slice()))?;
        let outputs = self.session.run(ort::inputs![INPUT => tensor])?;
        let (_, raw) = outputs[POINTS].try_extract_tensor::<f32>()?;
        let (_, logit) = outputs[PRESENCE].try_extract_tensor::<f32>()?;
        if raw.len() != (NUM_LANDMARKS + NUM_IRIS) * 3 || logit.len() != 1 {
            return Err(Error::Inference("landmark model returned tensors of the wrong size".into()));
        }
        let inv = 1.0 / INPUT_SIZE as f32;
        let zscale = roi.size * inv;
        let mut points: Vec<Vec3> = raw
            .chunks_exact(3)
            .map(|c| {
                let p = roi.to_image(Vec2::new(c[0] * inv, c[1] * inv));
                Vec3::new(p.x, p.y, c[2] * zscale)
            })
            .collect();
        let mut iris = [Vec3::ZERO; NUM_IRIS];
        iris.copy_from_slice(&points[NUM_LANDMARKS..]);
        points.truncate(NUM_LANDMARKS);
        let presence = 1.0 / (1.0 + (-logit[0].clamp(-100.0, 100.0)).exp());
        Ok(Landmarks { points, iris, presence })
    }
}
