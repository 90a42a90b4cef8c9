//! Live driving: frames in, a character's coefficients and head pose out, one frame at a
//! time. Owns the face tracker, the (swappable) adapter, the neutral face, the performer's
//! head-turn calibration and range, and the smoothing; this is what the C ABI's tracker
//! handle is.
//!
//! A head-turn take ([`LiveTracker::begin_head_turns`]) keeps every face read until
//! [`LiveTracker::finish_head_turns`] fits a calibration on them (`face::pose_calibration`),
//! taken out of every frame's features from then on, as `--head-turns` does for a
//! recording. A new neutral moves it along (`PoseCalibration::rebase`) rather than leaving
//! it against the old one; saved, it loads against whichever neutral is in use.

use std::path::Path;

use glam::{EulerRot, Quat, Vec3};

use crate::adapter::Adapter;
use crate::error::{Error, Result};
use crate::face::features::{Neutral, NeutralSource, Reading, FEATURE_VERSION};
use crate::face::frame::Frame;
use crate::face::pose::HeadPose;
use crate::face::reference::ReferenceFace;
use crate::anim::range::{ChannelReading, Range, RangeBuilder};
use crate::anim::smoothing::{Smoother, Smoothing};
use crate::face::tracker::{FaceTracker, TrackedFace, TrackerOptions};
use crate::face::pose_calibration::PoseCalibration;
use crate::anim::recording::RecordedFace;

/// A gap longer than this (seconds, or a lost face) restarts the smoothing.
const SMOOTHING_GAP: f64 = 0.5;
/// The most frames a head-turn take keeps (about 20 s at 30 fps; a few seconds do): later
/// faces are not added, so a take left running does not grow without end.
pub const MAX_HEAD_TURN_FRAMES: usize = 600;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NeutralMode {
    /// The built-in reference face until the user calibrates.
    Generic,
    /// The first face seen becomes the neutral (ask the user to look relaxed).
    FirstFace,
}

#[derive(Clone, Debug)]
pub struct LiveOptions {
    pub tracker: TrackerOptions,
    pub smoothing: Smoothing,
    pub neutral: NeutralMode,
}

impl Default for LiveOptions {
    fn default() -> Self {
        LiveOptions { tracker: TrackerOptions::default(), smoothing: Smoothing::one_euro(), neutral: NeutralMode::Generic }
    }
}

/// One processed frame with a face.
#[derive(Clone, Debug)]
pub struct LiveFace {
    pub score: f32,
    /// Coefficients of the loaded adapter (empty without one), smoothed.
    pub coefficients: Vec<f32>,
    /// Unsmoothed pose of this frame.
    pub pose: HeadPose,
    /// Smoothed head rotation (x, y, z, w), conventions of `pose`.
    pub rotation: Quat,
    pub landmarks: Vec<Vec3>,
    pub features: Vec<f32>,
}

impl LiveFace {
    pub fn yaw_pitch_roll(&self) -> [f32; 3] {
        let (y, p, r) = self.rotation.to_euler(EulerRot::YXZ);
        [y.to_degrees(), p.to_degrees(), r.to_degrees()]
    }
}

pub struct LiveTracker {
    tracker: FaceTracker,
    adapter: Option<Adapter>,
    neutral: Neutral,
    mode: NeutralMode,
    calibrate_next: bool,
    smoother: Smoother,
    last_time: Option<f64>,
    last_face_time: Option<f64>,
    /// The last face read (shape, scores): what `calibrate_now` takes.
    last_shape: Option<(Vec<Vec3>, [f32; crate::face::blendshapes::NUM_SCORES])>,
    /// The performer's range, applied to the adapter's outputs before smoothing.
    range: Option<Range>,
    /// A calibration take in progress, and the last frame's outputs before the range:
    /// what a capture takes.
    range_take: Option<RangeBuilder>,
    last_outputs: Option<Vec<f32>>,
    /// A head-turn take in progress: the faces read since it began.
    head_turn_take: Option<Vec<RecordedFace>>,
    /// The calibration in use, against the neutral in use.
    head_turns: Option<PoseCalibration>,
}

impl LiveTracker {
    pub fn open(home: Option<&Path>, options: LiveOptions) -> Result<LiveTracker> {
        let smoother = Smoother::new(options.smoothing)?;
        let tracker = FaceTracker::open(home, options.tracker)?;
        Ok(LiveTracker {
            tracker,
            adapter: None,
            neutral: Neutral::generic(),
            mode: options.neutral,
            calibrate_next: options.neutral == NeutralMode::FirstFace,
            smoother,
            last_time: None,
            last_face_time: None,
            last_shape: None,
            range: None,
            range_take: None,
            last_outputs: None,
            head_turn_take: None,
            head_turns: None,
        })
    }

    /// Loads or replaces the adapter (the tracker keeps running; smoothing restarts). A
    /// range or calibration take made for other blendshapes is dropped.
    pub fn set_adapter(&mut self, adapter: Option<Adapter>) -> Result<()> {
        if let Some(a) = &adapter {
            a.check_features(FEATURE_VERSION, &ReferenceFace::builtin().fingerprint())?;
        }
        let topology = adapter.as_ref().map(|a| a.meta.topology.clone()).unwrap_or_default();
        if self.range.as_ref().is_some_and(|r| r.check_topology(&topology).is_err()) {
            self.range = None;
        }
        self.range_take = None;
        self.last_outputs = None;
        self.adapter = adapter;
        self.smoother.reset();
        Ok(())
    }

    /// Sets or clears the performer's range (`anim::range`); refused when it was made
    /// for other blendshapes than the adapter's.
    pub fn set_range(&mut self, range: Option<Range>) -> Result<()> {
        if let Some(r) = &range {
            let a = self.adapter.as_ref().ok_or_else(|| Error::invalid("load an adapter before its range"))?;
            r.check_topology(&a.meta.topology)?;
        }
        self.range = range;
        self.smoother.reset();
        Ok(())
    }

    pub fn range(&self) -> Option<&Range> {
        self.range.as_ref()
    }

    pub fn is_taking_range(&self) -> bool {
        self.range_take.is_some()
    }

    /// Starts a calibration take (dropping one in progress): then, for each frame of the
    /// relaxed face or of a named expression, [`LiveTracker::capture_range`], and
    /// [`LiveTracker::finish_range`].
    pub fn begin_range(&mut self) -> Result<()> {
        let a = self.adapter.as_ref().ok_or_else(|| Error::invalid("load an adapter before calibrating its range"))?;
        self.range_take = Some(RangeBuilder::new(&a.meta.topology)?);
        Ok(())
    }

    /// Adds the last frame processed to the take: as the neutral (`expression` None) or as
    /// a frame of a named expression made at `weight`. The frame must have been read with
    /// the current adapter and neutral (calibrating the neutral asks for a new frame).
    pub fn capture_range(&mut self, expression: Option<&str>, weight: f32) -> Result<()> {
        let outputs = self.last_outputs.as_ref().ok_or_else(|| Error::invalid("no face processed since the adapter or the neutral was set: nothing to capture"))?;
        let take = self.range_take.as_mut().ok_or_else(|| Error::invalid("no calibration take begun"))?;
        match expression {
            None => take.add_neutral(outputs),
            Some(e) => take.add(e, weight, outputs),
        }
    }

    /// Ends the take and uses its range; the take is kept when it cannot make one.
    pub fn finish_range(&mut self) -> Result<(Range, Vec<ChannelReading>)> {
        let take = self.range_take.as_ref().ok_or_else(|| Error::invalid("no calibration take begun"))?;
        let (range, readings) = take.finish()?;
        self.range_take = None;
        self.range = Some(range.clone());
        self.smoother.reset();
        Ok((range, readings))
    }

    pub fn adapter(&self) -> Option<&Adapter> {
        self.adapter.as_ref()
    }

    pub fn outputs(&self) -> usize {
        self.adapter.as_ref().map_or(0, |a| a.outputs())
    }

    pub fn neutral(&self) -> &Neutral {
        &self.neutral
    }

    /// Uses the last face seen as the neutral.
    pub fn calibrate_now(&mut self) -> Result<()> {
        let (shape, scores) = self.last_shape.as_ref().ok_or_else(|| Error::invalid("no face seen yet to calibrate the neutral from"))?;
        let neutral = Neutral::calibrated(Reading { shape, scores })?;
        self.use_neutral(neutral);
        Ok(())
    }

    /// Makes `neutral` the one features are relative to, and the head-turn calibration's.
    fn use_neutral(&mut self, neutral: Neutral) {
        if let Some(c) = &mut self.head_turns {
            c.rebase(&self.neutral, &neutral);
        }
        self.neutral = neutral;
        self.last_outputs = None;
        self.smoother.reset();
    }

    /// Sets a stored neutral (`features::NEUTRAL_LEN` values, as [`Neutral::to_values`]
    /// gave them).
    pub fn set_neutral(&mut self, values: &[f32]) -> Result<()> {
        self.use_neutral(Neutral::from_values(values)?);
        self.calibrate_next = false;
        Ok(())
    }

    /// Starts a head-turn take (dropping one in progress): every face read from the next
    /// frame on is kept while the performer holds a relaxed face and turns their head (left
    /// and right, up and down, a tilt) for a few seconds; then
    /// [`LiveTracker::finish_head_turns`]. Frames are read as before until then.
    pub fn begin_head_turns(&mut self) {
        self.head_turn_take = Some(Vec::new());
    }

    /// Ends the take: its faces fit the head-turn calibration, taken out of every frame's
    /// features from the next frame on. A take with too few faces is refused and kept.
    pub fn finish_head_turns(&mut self) -> Result<&PoseCalibration> {
        let faces = self.head_turn_take.as_ref().ok_or_else(|| Error::invalid("no head-turn take begun"))?;
        let calibration = PoseCalibration::fit_rest_faces(&self.neutral, faces.iter().map(RecordedFace::at_rest), "the head-turn take's frames")?;
        self.head_turn_take = None;
        self.last_outputs = None;
        self.smoother.reset();
        Ok(self.head_turns.insert(calibration))
    }

    /// Saves the head-turn calibration in use (atomically; see `PoseCalibration::save`).
    pub fn save_head_turns(&self, path: &Path) -> Result<()> {
        let c = self.head_turns.as_ref().ok_or_else(|| Error::invalid("the tracker has no head-turn calibration: take the head turns or load them first"))?;
        c.save(&self.neutral, path)
    }

    /// Uses a saved head-turn calibration, against the neutral in use (and moved along with
    /// it after). A refused file changes nothing.
    pub fn load_head_turns(&mut self, path: &Path) -> Result<()> {
        let c = PoseCalibration::load(path, &self.neutral)?;
        self.head_turns = Some(c);
        self.last_outputs = None;
        self.smoother.reset();
        Ok(())
    }

    /// Drops the head-turn calibration and a take in progress.
    pub fn clear_head_turns(&mut self) {
        self.head_turn_take = None;
        if self.head_turns.take().is_some() {
            self.last_outputs = None;
            self.smoother.reset();
        }
    }

    /// The head-turn calibration in use, if any.
    pub fn head_turns(&self) -> Option<&PoseCalibration> {
        self.head_turns.as_ref()
    }

    /// How many faces the head-turn take in progress holds (None: no take).
    pub fn head_turn_take_frames(&self) -> Option<usize> {
        self.head_turn_take.as_ref().map(Vec::len)
    }

    /// Back to the mode's starting neutral and a fresh tracking state; calibration takes
    /// in progress are dropped, the range and the head-turn calibration (like the adapter)
    /// stay, the latter moved to that neutral.
    pub fn reset(&mut self) {
        self.range_take = None;
        self.head_turn_take = None;
        self.last_outputs = None;
        self.tracker.reset();
        self.smoother.reset();
        self.use_neutral(Neutral::generic());
        self.calibrate_next = self.mode == NeutralMode::FirstFace;
        self.last_time = None;
        self.last_face_time = None;
        self.last_shape = None;
    }

    pub fn is_calibrated(&self) -> bool {
        self.neutral.source != NeutralSource::Generic
    }

    /// The face in a frame as the tracker reads it, for a [`crate::anim::recording::Recording`]:
    /// no neutral, adapter or smoothing. It shares the tracking state with [`LiveTracker::process`]
    /// (one video at a time), and the face is the one [`LiveTracker::calibrate_now`] would take.
    pub fn track(&mut self, frame: &Frame) -> Result<Option<TrackedFace>> {
        let face = self.tracker.process(frame)?.into_iter().next();
        if let Some(f) = &face {
            self.last_shape = Some((f.head_shape.clone(), f.scores));
        }
        Ok(face)
    }

    /// Processes a frame taken at `time` seconds (any origin; must not go backwards).
    pub fn process(&mut self, frame: &Frame, time: f64) -> Result<Option<LiveFace>> {
        if !time.is_finite() {
            return Err(Error::invalid(format!("timestamp must be a finite number, got {time}")));
        }
        if let Some(last) = self.last_time {
            if time < last {
                return Err(Error::invalid(format!("timestamps must not go backwards ({time} after {last}); reset the tracker for a new clip")));
            }
        }
        let face = self.tracker.process(frame)?.into_iter().next();
        self.last_time = Some(time);
        let Some(face) = face else {
            return Ok(None);
        };
        if self.last_face_time.is_none_or(|t| time - t > SMOOTHING_GAP) {
            self.smoother.reset();
        }
        self.last_face_time = Some(time);
        if self.calibrate_next {
            self.use_neutral(Neutral::calibrated((&face).into())?);
            self.calibrate_next = false;
        }
        let mut features = self.neutral.features((&face).into())?;
        let pose = face.pose;
        if let Some(c) = &self.head_turns {
            c.correct(&mut features, [pose.yaw, pose.pitch, pose.roll])?;
        }
        if let Some(take) = self.head_turn_take.as_mut().filter(|t| t.len() < MAX_HEAD_TURN_FRAMES) {
            take.push(RecordedFace::from(&face));
        }
        let mut coefficients = match &self.adapter {
            Some(a) => a.predict(&features, [pose.yaw, pose.pitch, pose.roll])?,
            None => Vec::new(),
        };
        if self.adapter.is_some() {
            self.last_outputs = Some(coefficients.clone());
        }
        if let Some(r) = &self.range {
            r.apply(&mut coefficients);
        }
        let mut rotation = Quat::from_array(pose.quaternion).normalize();
        self.smoother.apply(time, &mut coefficients, &mut rotation);
        self.last_shape = Some((face.head_shape, face.scores));
        Ok(Some(LiveFace { score: face.score, coefficients, pose, rotation, landmarks: face.landmarks.points, features }))
    }
}
