//! BlazeFace short-range face detector: SSD anchors, box and keypoint decoding,
//! weighted non-maximum suppression, and the session that runs it.
//!
//! The model sees the whole frame letterboxed into 128x128 with values in [-1, 1]. It
//! predicts, for each of 896 anchors, a box and six keypoints (right eye, left eye, nose
//! tip, mouth, right ear tragion, left ear tragion, "right/left" being the subject's) as
//! offsets in input pixels, plus a logit.

use std::path::Path;

use glam::Vec2;
use ort::session::Session;
use ort::value::TensorRef;

use crate::error::{Error, Result};
use crate::face::frame::Frame;
use crate::onnx::model::{open_session, SessionOptions, TensorSpec};
use crate::face::roi::{Border, Roi};

pub const INPUT_SIZE: usize = 128;
pub const NUM_ANCHORS: usize = 896;
const NUM_COORDS: usize = 16;
pub const NUM_KEYPOINTS: usize = 6;

/// One detected face in image pixels.
#[derive(Clone, Debug, PartialEq)]
pub struct Detection {
    pub score: f32,
    /// Axis-aligned box: min and max corner.
    pub min: Vec2,
    pub max: Vec2,
    pub keypoints: [Vec2; NUM_KEYPOINTS],
}

impl Detection {
    pub fn area(&self) -> f32 {
        let d = (self.max - self.min).max(Vec2::ZERO);
        d.x * d.y
    }

    fn iou(&self, o: &Detection) -> f32 {
        let lo = self.min.max(o.min);
        let hi = self.max.min(o.max);
        let d = (hi - lo).max(Vec2::ZERO);
        let inter = d.x * d.y;
        let union = self.area() + o.area() - inter;
        if union <= 0.0 { 0.0 } else { inter / union }
    }

    /// The landmark model's ROI: the box made square on its long side, enlarged 1.5x,
    /// turned so the eye line is level (MediaPipe's detection-to-ROI rule).
    pub fn roi(&self) -> Roi {
        Roi::around_box(self.min, self.max, self.keypoints[0], self.keypoints[1], 1.5)
    }
}

/// Anchor centres in normalised input coordinates, in the order the model emits them:
/// stride 8 (16x16 cells, 2 anchors each), then stride 16 (8x8 cells, 6 anchors each:
/// three SSD layers of 2 share that grid).
pub fn anchors() -> Vec<Vec2> {
    let mut out = Vec::with_capacity(NUM_ANCHORS);
    for (stride, per_cell) in [(8usize, 2usize), (16, 6)] {
        let cells = INPUT_SIZE / stride;
        for y in 0..cells {
            for x in 0..cells {
                let c = Vec2::new((x as f32 + 0.5) / cells as f32, (y as f32 + 0.5) / cells as f32);
                out.extend(std::iter::repeat_n(c, per_cell));
            }
        }
    }
    out
}

/// Decodes raw regressors/logits into detections in normalised input coordinates.
/// Anchors have unit size (fixed anchor size), so offsets are simply scaled by 1/128.
pub fn decode(regressors: &[f32], logits: &[f32], anchors: &[Vec2], min_score: f32) -> Vec<Detection> {
    let s = 1.0 / INPUT_SIZE as f32;
    let mut out = Vec::new();
    for (i, a) in anchors.iter().enumerate() {
        let score = sigmoid(logits[i].clamp(-100.0, 100.0));
        if !(score >= min_score) {
            continue;
        }
        let r = &regressors[i * NUM_COORDS..(i + 1) * NUM_COORDS];
        let c = *a + Vec2::new(r[0], r[1]) * s;
        let half = Vec2::new(r[2], r[3]) * s * 0.5;
        let mut keypoints = [Vec2::ZERO; NUM_KEYPOINTS];
        for (k, kp) in keypoints.iter_mut().enumerate() {
            *kp = *a + Vec2::new(r[4 + 2 * k], r[5 + 2 * k]) * s;
        }
        if !(c.is_finite() && half.is_finite()) {
            continue;
        }
        out.push(Detection { score, min: c - half, max: c + half, keypoints });
    }
    out
}

/// Weighted NMS: each cluster of boxes overlapping the best remaining one by more than
/// `iou_threshold` becomes one detection whose box and keypoints are the score-weighted
/// mean of the cluster and whose score is the best one.
pub fn weighted_nms(mut dets: Vec<Detection>, iou_threshold: f32) -> Vec<Detection> {
    dets.sort_by(|a, b| b.score.total_cmp(&a.score));
    let mut out = Vec::new();
    while !dets.is_empty() {
        let best = dets[0].clone();
        let (cluster, rest): (Vec<_>, Vec<_>) = dets.into_iter().partition(|d| best.iou(d) > iou_threshold || *d == best);
        dets = rest;
        let total: f32 = cluster.iter().map(|d| d.score).sum();
        let mut merged = Detection { score: best.score, min: Vec2::ZERO, max: Vec2::ZERO, keypoints: [Vec2::ZERO; NUM_KEYPOINTS] };
        for d in &cluster {
            let w = d.score / total;
            merged.min += d.min * w;
            merged.max += d.max * w;
            for k in 0..NUM_KEYPOINTS {
                merged.keypoints[k] += d.keypoints[k] * w;
            }
        }
        out.push(merged);
    }
    out
}

fn sigmoid(x: f32) -> f32 {
    1.0 / (1.0 + (-x).exp())
}

pub struct FaceDetector {
    session: Session,
    anchors: Vec<Vec2>,
    input: Vec<f32>,
    pub min_score: f32,
    pub iou_threshold: f32,
}

impl FaceDetector {
    pub const FILE: &'static str = "face_detector.onnx";

    pub fn open(env: &ort::environment::Environment, path: &Path, options: SessionOptions) -> Result<Self> {
        let session = open_session(
            env,
            path,
            &[TensorSpec { name: "input", shape: &[1, 128, 128, 3] }],
            &[
                TensorSpec { name: "regressors", shape: &[1, 896, 16] },
                TensorSpec { name: "classificators", shape: &[1, 896, 1] },
            ],
            options,
        )?;
        Ok(FaceDetector {
            session,
            anchors: anchors(),
            input: vec![0.0; INPUT_SIZE * INPUT_SIZE * 3],
            min_score: 0.5,
            iou_threshold: 0.3,
        })
    }

    /// All faces in the frame, best first, in image pixels. The short-range model finds
    /// faces that fill a good part of the frame (a webcam, a portrait).
    pub fn detect(&mut self, frame: &Frame) -> Result<Vec<Detection>> {
        let dets = self.detect_in(frame, &Roi::letterbox(frame.width(), frame.height()))?;
        Ok(weighted_nms(dets, self.iou_threshold))
    }

    /// Also finds small faces (group photos): the whole frame, then overlapping tiles of
    /// 1/2 and 1/4 of its long side, merged by weighted NMS. About 40 detector runs.
    pub fn detect_multiscale(&mut self, frame: &Frame) -> Result<Vec<Detection>> {
        let (w, h) = (frame.width() as f32, frame.height() as f32);
        let mut all = self.detect_in(frame, &Roi::letterbox(frame.width(), frame.height()))?;
        for level in 1..=2 {
            let side = w.max(h) / (1 << level) as f32;
            if side < INPUT_SIZE as f32 {
                break;
            }
            let starts = |len: f32| {
                let n = ((len - side) / (side * 0.5)).ceil().max(0.0) as usize + 1;
                (0..n).map(move |i| if n == 1 { (len - side) * 0.5 } else { (len - side) * i as f32 / (n - 1) as f32 })
            };
            for y in starts(h) {
                for x in starts(w) {
                    let tile = Roi { center: Vec2::new(x + side * 0.5, y + side * 0.5), size: side, rotation: 0.0 };
                    all.extend(self.detect_in(frame, &tile)?);
                }
            }
        }
        Ok(weighted_nms(all, self.iou_threshold))
    }

    /// The best detection score inside one square region (0 when nothing passes the
    /// minimum score).
    pub fn best_score_in(&mut self, frame: &Frame, region: &Roi) -> Result<f32> {
        Ok(self.detect_in(frame, region)?.iter().map(|d| d.score).fold(0.0, f32::max))
    }

    /// Runs the model on one square region (letterboxed or a tile) and returns raw
    /// detections in image pixels, not yet merged.
    fn detect_in(&mut self, frame: &Frame, region: &Roi) -> Result<Vec<Detection>> {
        region.crop(frame, INPUT_SIZE, -1.0, 1.0, Border::Zero, &mut self.input);
        let tensor = TensorRef::from_array_view(([1usize, 128, 128, 3], self.input.as_slice()))?;
        let outputs = self.session.run(ort::inputs!["input" => tensor])?;
        let (_, reg) = outputs["regressors"].try_extract_tensor::<f32>()?;
        let (_, cls) = outputs["classificators"].try_extract_tensor::<f32>()?;
        if reg.len() != NUM_ANCHORS * NUM_COORDS || cls.len() != NUM_ANCHORS {
            return Err(Error::Inference("detector returned tensors of the wrong size".into()));
        }
        // NMS happens in image pixels, after mapping, so tiles can be merged
        Ok(decode(reg, cls, &self.anchors, self.min_score)
            .into_iter()
            .map(|d| {
                let map = |p: Vec2| region.to_image(p);
                let (a, b) = (map(d.min), map(d.max));
                Detection { score: d.score, min: a.min(b), max: a.max(b), keypoints: d.keypoints.map(map) }
            })
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn anchor_layout_matches_the_model() {
        let a = anchors();
        assert_eq!(a.len(), NUM_ANCHORS);
        // first two anchors share the first stride-8 cell
        assert_eq!(a[0], Vec2::new(0.5 / 16.0, 0.5 / 16.0));
        assert_eq!(a[1], a[0]);
        assert_eq!(a[2], Vec2::new(1.5 / 16.0, 0.5 / 16.0));
        // 512 stride-8 anchors, then the 8x8 grid with 6 per cell
        assert_eq!(a[511], Vec2::new(15.5 / 16.0, 15.5 / 16.0));
        assert_eq!(a[512], Vec2::new(0.5 / 8.0, 0.5 / 8.0));
        assert_eq!(a[517], a[512]);
        assert_eq!(a[518], Vec2::new(1.5 / 8.0, 0.5 / 8.0));
        assert_eq!(a[895], Vec2::new(7.5 / 8.0, 7.5 / 8.0));
    }

    #[test]
    fn decodes_boxes_keypoints_and_scores() {
        let a = anchors();
        let mut reg = vec![0.0; NUM_ANCHORS * NUM_COORDS];
        let mut cls = vec![-10.0; NUM_ANCHORS];
        let i = 600;
        cls[i] = 2.0;
        let r = &mut reg[i * 16..(i + 1) * 16];
        r[0] = 6.4; // +0.05 in x
        r[1] = -12.8; // -0.1 in y
        r[2] = 32.0; // width 0.25
        r[3] = 64.0; // height 0.5
        r[4] = 12.8; // right eye at +0.1 x
        r[7] = 25.6; // left eye at +0.2 y
        let d = decode(&reg, &cls, &a, 0.5);
        assert_eq!(d.len(), 1);
        let c = a[i] + Vec2::new(0.05, -0.1);
        assert!(((d[0].min + d[0].max) * 0.5 - c).length() < 1e-6);
        assert!((d[0].max - d[0].min - Vec2::new(0.25, 0.5)).length() < 1e-6);
        assert!((d[0].keypoints[0] - (a[i] + Vec2::new(0.1, 0.0))).length() < 1e-6);
        assert!((d[0].keypoints[1] - (a[i] + Vec2::new(0.0, 0.2))).length() < 1e-6);
        assert!((d[0].score - 1.0 / (1.0 + (-2.0f32).exp())).abs() < 1e-6);
        // NaN logits never pass the threshold
        cls[i] = f32::NAN;
        assert!(decode(&reg, &cls, &a, 0.5).is_empty());
    }

    fn det(score: f32, x: f32, y: f32, s: f32) -> Detection {
        Detection {
            score,
            min: Vec2::new(x, y),
            max: Vec2::new(x + s, y + s),
            keypoints: [Vec2::new(x, y); NUM_KEYPOINTS],
        }
    }

    #[test]
    fn weighted_nms_merges_overlaps_and_keeps_separate_faces() {
        let dets = vec![det(0.6, 0.12, 0.1, 0.2), det(0.9, 0.1, 0.1, 0.2), det(0.8, 0.6, 0.6, 0.2)];
        let out = weighted_nms(dets, 0.3);
        assert_eq!(out.len(), 2);
        assert_eq!(out[0].score, 0.9);
        // weighted mean of x: (0.9*0.1 + 0.6*0.12) / 1.5
        assert!((out[0].min.x - 0.108).abs() < 1e-6);
        assert_eq!(out[1].min, Vec2::new(0.6, 0.6));
        assert!(weighted_nms(vec![], 0.3).is_empty());
    }
}
