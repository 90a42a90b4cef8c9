//! Frames to a clip: the one route from a tracked video, picture sequence or picture to a
//! character's clip. `byoc animate` and `byoc predict`, the C ABI's recording handle and
//! the Unity toolkit all go through it, so the same frames give the same clip whichever
//! front end read them.
//!
//! A recording keeps each frame's tracked face (head-frame shape, blendshape scores,
//! pose) until the clip is made, because the neutral may depend on all of them:
//! - `Auto`: the per-coordinate median of the recording's faces (generic when none);
//! - `Generic`: the built-in reference face, nobody's in particular;
//! - `Frame(k)`: the face of frame `k`, a calibration frame the user picked;
//! - a stored neutral (`Recording::with_neutral`), e.g. one calibrated earlier.
//!
//! Frames where the performer held a relaxed face and turned their head
//! ([`Recording::set_head_turns`]) also fit a head-turn calibration
//! (`face::pose_calibration`), taken out of every frame's features: the adapters are
//! trained on renders read that way, and a turn no longer reads as expression.
//!
//! A clip frame's **raw** values are the adapter's coefficients for that frame's features
//! relative to the neutral, and its head rotation as tracked: nothing smoothed. The clip's
//! own smoothing ([`ClipSettings::smoothing`]) is applied after, when the clip is made;
//! live driving (`live`) smooths as it goes instead.

use glam::{Quat, Vec3};

use crate::adapter::Adapter;
use crate::face::blendshapes::NUM_SCORES;
use crate::anim::clip::{Clip, ClipSettings, Estimate, Ramp};
use crate::anim::range::Range;
use crate::error::{Error, Result};
use crate::face::features::{Neutral, NeutralChoice, Reading, FEATURE_VERSION};
use crate::face::pose::HeadPose;
use crate::face::pose_calibration::PoseCalibration;
use crate::face::reference::ReferenceFace;
use crate::face::tracker::TrackedFace;

/// What a recording keeps of one frame's face.
#[derive(Clone, Debug)]
pub struct RecordedFace {
    pub shape: Vec<Vec3>,
    pub scores: [f32; NUM_SCORES],
    pub pose: HeadPose,
}

impl From<&TrackedFace> for RecordedFace {
    fn from(f: &TrackedFace) -> Self {
        RecordedFace { shape: f.head_shape.clone(), scores: f.scores, pose: f.pose }
    }
}

impl RecordedFace {
    pub(crate) fn reading(&self) -> Reading<'_> {
        Reading { shape: &self.shape, scores: &self.scores }
    }

    /// Its reading and head angles, as a head-turn calibration is fitted on them.
    pub(crate) fn at_rest(&self) -> (Reading<'_>, [f32; 3]) {
        (self.reading(), [self.pose.yaw, self.pose.pitch, self.pose.roll])
    }
}

#[derive(Clone, Debug)]
enum NeutralSetting {
    Choice(NeutralChoice),
    Stored(Box<Neutral>),
}

/// Tracked frames on their way to a clip (see the module's documentation).
#[derive(Clone, Debug)]
pub struct Recording {
    topology: Vec<String>,
    neutral: NeutralSetting,
    settings: ClipSettings,
    frames: Vec<(f64, Option<RecordedFace>)>,
    range: Option<Range>,
    head_turns: Option<std::ops::RangeInclusive<usize>>,
}

impl Recording {
    /// A recording for `adapter`'s clips; refuses an adapter whose features are of another
    /// layout than this build's tracker gives ("retrain").
    pub fn new(adapter: &Adapter, neutral: NeutralChoice, settings: ClipSettings) -> Result<Recording> {
        Self::make(adapter, NeutralSetting::Choice(neutral), settings)
    }

    /// The same with a neutral given (a stored calibration).
    pub fn with_neutral(adapter: &Adapter, neutral: Neutral, settings: ClipSettings) -> Result<Recording> {
        Self::make(adapter, NeutralSetting::Stored(Box::new(neutral)), settings)
    }

    fn make(adapter: &Adapter, neutral: NeutralSetting, settings: ClipSettings) -> Result<Recording> {
        adapter.check_features(FEATURE_VERSION, &ReferenceFace::builtin().fingerprint())?;
        // the settings are checked now, not after a whole video was tracked
        Clip::new(adapter.meta.topology.clone(), settings.clone())?;
        Ok(Recording { topology: adapter.meta.topology.clone(), neutral, settings, frames: Vec::new(), range: None, head_turns: None })
    }

    /// Appends the frame taken at `time` seconds (not before the previous one) and its
    /// face (None: the tracker found none).
    pub fn push(&mut self, time: f64, face: Option<RecordedFace>) -> Result<()> {
        self.check_time(time)?;
        if let Some(f) = &face {
            crate::face::features::check_reading(f.reading())?;
        }
        self.frames.push((time, face));
        Ok(())
    }

    /// Whether a frame at `time` may come next: a finite time, not before the last frame's
    /// (checked before a frame is tracked, so that a refused frame changes nothing).
    pub fn check_time(&self, time: f64) -> Result<()> {
        if !time.is_finite() {
            return Err(Error::invalid(format!("frame time must be a finite number, got {time}")));
        }
        match self.frames.last() {
            Some(&(last, _)) if time < last => Err(Error::invalid(format!("frame times must not go backwards ({time} s after {last} s)"))),
            _ => Ok(()),
        }
    }

    /// Maps every estimate through a performer's range (None: the adapter's outputs as
    /// they are). A clip made with a range carries no features, so its adjustments are
    /// not fine-tuning feedback: the adapter would learn the range's mapping twice.
    pub fn set_range(&mut self, range: Option<Range>) -> Result<()> {
        if let Some(r) = &range {
            r.check_topology(&self.topology)?;
        }
        self.range = range;
        Ok(())
    }

    /// Frames `first..=last` show the performer at rest turning their head: they fit the
    /// head-turn calibration (None: no calibration). Checked when the clip is made, since
    /// the frames may not have been pushed yet.
    pub fn set_head_turns(&mut self, frames: Option<std::ops::RangeInclusive<usize>>) {
        self.head_turns = frames;
    }

    /// The head-turn calibration of the frames [`Recording::set_head_turns`] named, relative
    /// to `neutral`; a clear error when they do not exist or too few of them have a face.
    pub fn head_turn_calibration(&self, neutral: &Neutral) -> Result<Option<PoseCalibration>> {
        let Some(r) = &self.head_turns else { return Ok(None) };
        let (first, last) = (*r.start(), *r.end());
        if first > last || last >= self.frames.len() {
            return Err(Error::invalid(format!("head turns at frames {first}-{last}: the recording has frames 0-{}", self.frames.len().saturating_sub(1))));
        }
        let faces = self.frames[first..=last].iter().filter_map(|(_, f)| f.as_ref()).map(RecordedFace::at_rest);
        PoseCalibration::fit_rest_faces(neutral, faces, &format!("head turns at frames {first}-{last}")).map(Some)
    }

    pub fn len(&self) -> usize {
        self.frames.len()
    }

    pub fn is_empty(&self) -> bool {
        self.frames.is_empty()
    }

    /// How many frames have a face.
    pub fn faces(&self) -> usize {
        self.frames.iter().filter(|(_, f)| f.is_some()).count()
    }

    /// The neutral the clip's features are relative to.
    pub fn neutral(&self) -> Result<Neutral> {
        match &self.neutral {
            NeutralSetting::Stored(n) => Ok((**n).clone()),
            NeutralSetting::Choice(c) => c.resolve(self.frames.iter().map(|(_, f)| f.as_ref().map(RecordedFace::reading))),
        }
    }

    /// Each frame's time and raw estimate (None without a face).
    pub fn estimates(&self, adapter: &Adapter) -> Result<Vec<(f64, Option<Estimate>)>> {
        if adapter.meta.topology != self.topology {
            return Err(Error::invalid("the adapter is not the one this recording was made for"));
        }
        let neutral = self.neutral()?;
        let calibration = self.head_turn_calibration(&neutral)?;
        self.frames
            .iter()
            .map(|(t, face)| {
                let e = match face {
                    Some(f) => {
                        let mut features = neutral.features(f.reading())?;
                        let pose = [f.pose.yaw, f.pose.pitch, f.pose.roll];
                        if let Some(c) = &calibration {
                            c.correct(&mut features, pose)?;
                        }
                        let mut coefficients = adapter.predict(&features, pose)?;
                        let features = match &self.range {
                            Some(r) => {
                                r.apply(&mut coefficients);
                                None
                            }
                            None => Some((features, pose)),
                        };
                        Some(Estimate { coefficients, rotation: Quat::from_array(f.pose.quaternion).normalize(), features })
                    }
                    None => None,
                };
                Ok((*t, e))
            })
            .collect()
    }

    /// The clip of the recorded frames.
    pub fn clip(&self, adapter: &Adapter) -> Result<Clip> {
        if self.frames.is_empty() {
            return Err(Error::invalid("the recording has no frames"));
        }
        let mut clip = Clip::new(self.topology.clone(), self.settings.clone())?;
        for (t, e) in self.estimates(adapter)? {
            clip.push(t, e.as_ref())?;
        }
        Ok(clip)
    }

    /// A single picture's clip: its face as a 0 -> peak -> 0 ramp.
    pub fn picture_clip(&self, adapter: &Adapter, ramp: Ramp) -> Result<Clip> {
        match &self.estimates(adapter)?[..] {
            [(_, Some(e))] => Clip::from_image(self.topology.clone(), self.settings.clone(), e, ramp),
            [(_, None)] => Err(Error::invalid("the picture has no face the tracker can read")),
            frames => Err(Error::invalid(format!("a picture's clip is made from one picture, the recording has {}", frames.len()))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::adapter::train::{TrainConfig, Trainer};
    use crate::adapter::NormalizationKind;
    use crate::synth::dataset::synthetic;
    use crate::face::landmarker::NUM_LANDMARKS;

    fn adapter() -> Adapter {
        let d = synthetic::linear(200, 3, 5);
        let cfg = TrainConfig { hidden: 8, normalization: NormalizationKind::Pca { components: 8, whiten: false }, max_epochs: 3, mediapipe_prior: 0.0, ..TrainConfig::default() };
        let mut t = Trainer::new(&d, cfg).unwrap();
        while !t.step(3).done {}
        t.finish().unwrap()
    }

    /// The generic face with its mouth region moved by `open`.
    fn face(open: f32) -> RecordedFace {
        let n = Neutral::generic();
        let shape = n.points.iter().enumerate().map(|(i, p)| Vec3::new(p[0], p[1] + if i % 7 == 0 { open } else { 0.0 }, p[2])).collect::<Vec<_>>();
        assert_eq!(shape.len(), NUM_LANDMARKS);
        RecordedFace { shape, scores: [0.0; NUM_SCORES], pose: HeadPose { yaw: 0.0, pitch: 0.0, roll: 0.0, quaternion: [0.0, 0.0, 0.0, 1.0], translation: [0.0; 3], scale: 1.0 } }
    }

    #[test]
    fn frames_become_a_clip_of_the_adapter_values_relative_to_the_neutral() {
        let a = adapter();
        let mut r = Recording::new(&a, NeutralChoice::Frame(0), ClipSettings::default()).unwrap();
        r.push(0.0, Some(face(0.0))).unwrap();
        r.push(1.0 / 30.0, None).unwrap();
        r.push(2.0 / 30.0, Some(face(0.05))).unwrap();
        assert_eq!((r.len(), r.faces()), (3, 2));
        let clip = r.clip(&a).unwrap();
        assert_eq!(clip.len(), 3);
        // frame 2 is the adapter's answer for its offsets from frame 0, unsmoothed
        let mut x = Neutral::calibrated(face(0.0).reading()).unwrap().features(face(0.05).reading()).unwrap();
        let want = a.predict(&x, [0.0; 3]).unwrap();
        let (got, _) = clip.frame_values(2).unwrap();
        assert_eq!(got, want);
        assert!(!clip.found(1).unwrap(), "the frame without a face");
        // the neutral is the choice's: the generic face gives other features here
        let mut g = Recording::new(&a, NeutralChoice::Generic, ClipSettings::default()).unwrap();
        g.push(0.0, Some(face(0.05))).unwrap();
        x = Neutral::generic().features(face(0.05).reading()).unwrap();
        assert_eq!(g.estimates(&a).unwrap()[0].1.as_ref().unwrap().coefficients, a.predict(&x, [0.0; 3]).unwrap());
        // a stored neutral is used as given
        let s = Recording::with_neutral(&a, Neutral::calibrated(face(0.05).reading()).unwrap(), ClipSettings::default()).unwrap();
        assert!(s.neutral().unwrap().source == crate::face::features::NeutralSource::Calibrated);
    }

    #[test]
    fn a_range_maps_every_estimate_and_keeps_its_frames_out_of_feedback() {
        let a = adapter();
        let mut r = Recording::new(&a, NeutralChoice::Frame(0), ClipSettings::default()).unwrap();
        r.push(0.0, Some(face(0.0))).unwrap();
        r.push(0.1, Some(face(0.05))).unwrap();
        let plain = r.estimates(&a).unwrap();
        let mut range = Range::identity(&a.meta.topology);
        range.rest[0] = 0.1;
        range.gain[0] = 1.5;
        assert!(r.set_range(Some(Range::identity(&["other".to_string()]))).is_err(), "made for other blendshapes");
        r.set_range(Some(range.clone())).unwrap();
        let mapped = r.estimates(&a).unwrap();
        for (p, m) in plain.iter().zip(&mapped) {
            let (p, m) = (p.1.as_ref().unwrap(), m.1.as_ref().unwrap());
            let mut want = p.coefficients.clone();
            range.apply(&mut want);
            assert_eq!(m.coefficients, want);
            assert!(p.features.is_some() && m.features.is_none());
        }
        r.set_range(None).unwrap();
        assert_eq!(r.estimates(&a).unwrap()[1].1.as_ref().unwrap().coefficients, plain[1].1.as_ref().unwrap().coefficients);
    }

    /// The generic face at rest as a turned head reads it: every point moved by `yaw`
    /// times a small drift (the residue the pose fit leaves), the head at that yaw.
    fn turned(yaw: f32, open: f32) -> RecordedFace {
        let mut f = face(open);
        for p in f.shape.iter_mut() {
            p.x += 0.002 * yaw;
        }
        f.pose.yaw = yaw;
        f
    }

    #[test]
    fn head_turns_at_rest_are_taken_out_of_every_frame() {
        let a = adapter();
        let mut r = Recording::new(&a, NeutralChoice::Frame(0), ClipSettings::default()).unwrap();
        // frames 0-11: the performer at rest, turning; then an expression, turned and not
        for k in 0..12 {
            r.push(k as f64, Some(turned(-12.0 + 2.0 * k as f32, 0.0))).unwrap();
        }
        r.push(12.0, Some(turned(10.0, 0.05))).unwrap();
        r.push(13.0, Some(turned(0.0, 0.05))).unwrap();
        let at = |r: &Recording, i: usize| r.estimates(&a).unwrap()[i].1.as_ref().unwrap().features.clone().unwrap().0;
        // uncalibrated, the turn shows in the features; calibrated, the turned expression
        // reads as the straight one
        let drift = |x: &[f32], y: &[f32]| x.iter().zip(y).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
        assert!(drift(&at(&r, 12), &at(&r, 13)) > 0.015);
        r.set_head_turns(Some(0..=11));
        assert!(drift(&at(&r, 12), &at(&r, 13)) < 1e-3, "{}", drift(&at(&r, 12), &at(&r, 13)));
        // the calibration frames themselves now read as rest
        assert!(at(&r, 3).iter().all(|v| v.abs() < 1e-3));
        // frames that do not exist, or too few with a face, are refused when the clip is made
        r.set_head_turns(Some(10..=20));
        assert!(r.clip(&a).is_err());
        r.set_head_turns(Some(0..=3));
        assert!(r.clip(&a).unwrap_err().to_string().contains("4 of them have a face"));
    }

    #[test]
    fn a_refused_frame_or_setting_changes_nothing() {
        let a = adapter();
        assert!(Recording::new(&a, NeutralChoice::Auto, ClipSettings { key_every: 0, ..ClipSettings::default() }).is_err());
        let mut r = Recording::new(&a, NeutralChoice::Auto, ClipSettings::default()).unwrap();
        assert!(r.clip(&a).is_err(), "no frames");
        r.push(1.0, Some(face(0.0))).unwrap();
        assert!(r.push(0.5, Some(face(0.0))).is_err(), "time going backwards");
        assert!(r.push(f64::NAN, None).is_err());
        let mut bad = face(0.0);
        bad.shape[3].x = f32::NAN;
        assert!(r.push(2.0, Some(bad)).is_err());
        bad = face(0.0);
        bad.shape.pop();
        assert!(r.push(2.0, Some(bad)).is_err());
        assert_eq!(r.len(), 1);
        // a calibration frame without a face, and a picture clip of two frames, are errors
        let mut f = Recording::new(&a, NeutralChoice::Frame(1), ClipSettings::default()).unwrap();
        f.push(0.0, Some(face(0.0))).unwrap();
        f.push(0.1, None).unwrap();
        assert!(f.clip(&a).is_err());
        assert!(r.picture_clip(&a, Ramp::default()).is_ok());
        r.push(2.0, None).unwrap();
        assert!(r.picture_clip(&a, Ramp::default()).is_err());
        // an adapter of other blendshapes is not the recording's
        let mut other = a.clone();
        other.meta.topology.push("extra".into());
        assert!(r.clip(&other).is_err());
        // an adapter of another feature layout is refused up front ("retrain")
        let mut old = a.clone();
        old.meta.feature_version -= 1;
        let e = Recording::new(&old, NeutralChoice::Auto, ClipSettings::default()).unwrap_err();
        assert!(e.to_string().contains("retrain"), "{e}");
    }
}
