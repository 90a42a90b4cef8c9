//! Frame -> faces: detector, landmark model, head pose and head-frame shape, with
//! MediaPipe-style tracking in video mode (the next ROI comes from this frame's
//! landmarks; the detector runs only when the landmark model loses the face).

use std::path::{Path, PathBuf};
use std::time::Instant;

use glam::{Vec2, Vec3};

use crate::face::blendshapes::{BlendshapeModel, NUM_SCORES};
use crate::face::detector::FaceDetector;
use crate::error::Result;
use crate::face::frame::Frame;
use crate::face::landmarker::{FaceLandmarker, Landmarks};
use crate::onnx::model::SessionOptions;
use crate::face::pose::{to_camera, HeadPose};
use crate::face::reference::ReferenceFace;
use crate::face::roi::Roi;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// Every frame stands alone: the detector always runs.
    Still,
    /// Consecutive frames of one video: track from the previous landmarks.
    Video,
}

#[derive(Clone, Debug)]
pub struct TrackerOptions {
    pub mode: Mode,
    /// How many faces to return; 1 = the largest face. Above 1 (and for stills where
    /// the whole-frame pass finds nothing) the detector also searches tiles for small
    /// faces, which costs about 40 detector runs.
    pub max_faces: usize,
    pub min_detection_score: f32,
    /// Below this face-presence probability a face counts as lost.
    pub min_presence: f32,
    pub session: SessionOptions,
    /// Explicit ONNX Runtime library; None = the documented search order.
    pub ort_library: Option<PathBuf>,
}

impl Default for TrackerOptions {
    fn default() -> Self {
        TrackerOptions {
            mode: Mode::Video,
            max_faces: 1,
            min_detection_score: 0.5,
            min_presence: 0.5,
            session: SessionOptions::default(),
            ort_library: None,
        }
    }
}

#[derive(Clone, Debug)]
pub struct TrackedFace {
    /// Face-presence probability of the landmark model.
    pub score: f32,
    /// Bounding box of the landmarks, image pixels (min, max).
    pub bbox: (Vec2, Vec2),
    pub landmarks: Landmarks,
    pub pose: HeadPose,
    /// The landmarks in the head frame (input of the expression features).
    pub head_shape: Vec<Vec3>,
    /// MediaPipe's blendshape scores for this face (`blendshapes::NAMES` order).
    pub scores: [f32; NUM_SCORES],
}

#[derive(Clone, Copy, Debug, Default)]
pub struct Timings {
    pub detect_ms: f64,
    pub landmarks_ms: f64,
    /// The blendshape model, pose and head-frame shape.
    pub blendshapes_ms: f64,
    pub total_ms: f64,
    pub detector_ran: bool,
}

pub struct FaceTracker {
    detector: FaceDetector,
    landmarker: FaceLandmarker,
    blendshapes: BlendshapeModel,
    options: TrackerOptions,
    tracked: Vec<Roi>,
    last: Timings,
}

impl FaceTracker {
    /// Opens the models of the provisioned folder `home` (None: BYOC_HOME or the cache).
    pub fn open(home: Option<&Path>, options: TrackerOptions) -> Result<Self> {
        if options.max_faces == 0 {
            return Err(crate::Error::invalid("max_faces must be at least 1"));
        }
        let home = crate::onnx::runtime::find_home(home)?;
        let env = crate::onnx::runtime::environment(options.ort_library.as_deref(), Some(&home))?;
        let models = home.join("models");
        let mut detector = FaceDetector::open(&env, &models.join(FaceDetector::FILE), options.session)?;
        detector.min_score = options.min_detection_score;
        let landmarker = FaceLandmarker::open(&env, &models.join(FaceLandmarker::FILE), options.session)?;
        let blendshapes = BlendshapeModel::open(&env, &models.join(BlendshapeModel::FILE), options.session)?;
        Ok(FaceTracker { detector, landmarker, blendshapes, options, tracked: Vec::new(), last: Timings::default() })
    }

    pub fn options(&self) -> &TrackerOptions {
        &self.options
    }

    /// Forgets tracked faces; the next frame runs the detector.
    pub fn reset(&mut self) {
        self.tracked.clear();
    }

    pub fn last_timings(&self) -> Timings {
        self.last
    }

    pub fn process(&mut self, frame: &Frame) -> Result<Vec<TrackedFace>> {
        let start = Instant::now();
        let found = self.find_landmarks(frame)?;
        let reference = ReferenceFace::builtin();
        let mut faces = Vec::with_capacity(found.len());
        let t0 = Instant::now();
        for lm in found {
            faces.push(self.read_face(lm, reference)?);
        }
        self.last.blendshapes_ms = ms(t0);
        self.last.total_ms = ms(start);
        Ok(faces)
    }

    /// Blendshape scores, pose and head-frame shape of landmarks found in a frame.
    fn read_face(&mut self, lm: Landmarks, reference: &ReferenceFace) -> Result<TrackedFace> {
        let scores = self.blendshapes.run(&lm.points, &lm.iris)?;
        let camera: Vec<Vec3> = lm.points.iter().map(|&p| to_camera(p)).collect();
        let fit = reference.fit(&camera)?;
        let head_shape = crate::face::features::head_shape(&lm.points, &fit);
        Ok(TrackedFace { score: lm.presence, bbox: lm.bounds(), pose: HeadPose::from_fit(&fit), head_shape, scores, landmarks: lm })
    }

    /// The face inside a region the caller already knows (a render whose head is where
    /// the renderer put it): the landmark model on that region, without the detector.
    /// None when the model's presence score says it read no face there. In video mode
    /// the next frame is tracked from these landmarks.
    pub fn process_in(&mut self, frame: &Frame, roi: &Roi) -> Result<Option<TrackedFace>> {
        let start = Instant::now();
        let mut t = Timings::default();
        let lm = self.landmarker.run(frame, roi)?;
        t.landmarks_ms = ms(start);
        self.tracked.clear();
        if lm.presence < self.options.min_presence {
            t.total_ms = ms(start);
            self.last = t;
            return Ok(None);
        }
        if self.options.mode == Mode::Video {
            self.tracked.push(lm.next_roi());
        }
        let t0 = Instant::now();
        let face = self.read_face(lm, ReferenceFace::builtin())?;
        t.blendshapes_ms = ms(t0);
        t.total_ms = ms(start);
        self.last = t;
        Ok(Some(face))
    }

    /// The landmark model alone inside `roi`; None below the presence threshold.
    pub fn landmarks_in(&mut self, frame: &Frame, roi: &Roi) -> Result<Option<Landmarks>> {
        let lm = self.landmarker.run(frame, roi)?;
        Ok((lm.presence >= self.options.min_presence).then_some(lm))
    }

    /// The landmark model's face-presence probability inside `roi` (nothing else runs).
    pub fn presence_in(&mut self, frame: &Frame, roi: &Roi) -> Result<f32> {
        Ok(self.landmarker.run(frame, roi)?.presence)
    }

    /// The detector alone on `frame` (whole frame, one pass), largest face first.
    pub fn detect(&mut self, frame: &Frame) -> Result<Vec<crate::face::detector::Detection>> {
        let mut d = self.detector.detect(frame)?;
        d.sort_by(|a, b| b.area().total_cmp(&a.area()));
        Ok(d)
    }

    /// Detector + landmark model only (no pose), largest face first.
    pub fn find_landmarks(&mut self, frame: &Frame) -> Result<Vec<Landmarks>> {
        let start = Instant::now();
        let mut t = Timings::default();
        let mut found: Vec<Landmarks> = Vec::new();
        if self.options.mode == Mode::Video {
            let rois = std::mem::take(&mut self.tracked);
            let t0 = Instant::now();
            for roi in rois {
                let lm = self.landmarker.run(frame, &roi)?;
                if lm.presence >= self.options.min_presence {
                    found.push(lm);
                }
            }
            t.landmarks_ms += ms(t0);
        }
        if found.len() < self.options.max_faces {
            let t0 = Instant::now();
            // Small faces need the tiled search: always when several faces are asked
            // for, and for stills when the whole-frame pass found nothing. Video keeps
            // to the single pass so a lost face never costs a frame 40 detector runs.
            let mut tiled = self.options.max_faces > 1;
            let mut dets = if tiled {
                self.detector.detect_multiscale(frame)?
            } else {
                let d = self.detector.detect(frame)?;
                tiled = d.is_empty() && self.options.mode == Mode::Still;
                if tiled { self.detector.detect_multiscale(frame)? } else { d }
            };
            t.detect_ms = ms(t0);
            t.detector_ran = true;
            // largest first; skip faces already tracked
            dets.sort_by(|a, b| b.area().total_cmp(&a.area()));
            let t0 = Instant::now();
            for d in dets {
                if found.len() >= self.options.max_faces {
                    break;
                }
                let centre = (d.min + d.max) * 0.5;
                if found.iter().any(|f| {
                    let (lo, hi) = f.bounds();
                    centre.cmpge(lo).all() && centre.cmple(hi).all()
                }) {
                    continue;
                }
                let lm = self.landmarker.run(frame, &d.roi())?;
                if lm.presence < self.options.min_presence {
                    continue;
                }
                // The landmark model's presence head says "face" for nearly any face-like
                // crop, and the tiled search looks at ~40 windows: a face it found must
                // also be found again by the detector in the face's own region.
                if tiled && self.detector.best_score_in(frame, &lm.next_roi())? < CONFIRM_SCORE {
                    continue;
                }
                found.push(lm);
            }
            t.landmarks_ms += ms(t0);
        }
        if self.options.mode == Mode::Video {
            self.tracked = found.iter().map(|f| f.next_roi()).collect();
        }
        t.total_ms = ms(start);
        self.last = t;
        Ok(found)
    }
}

/// The detector's score a face from the tiled search needs in its own region. Measured:
/// the faces of the sample photos score 0.89-0.95 there; the group photo's one false
/// find (a glass on the table, landmark presence 0.9999) 0.56.
const CONFIRM_SCORE: f32 = 0.75;

fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1000.0
}
