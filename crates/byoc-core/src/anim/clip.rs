//! A clip: one video (or one picture) turned into an editable animation.
//!
//! Per-frame automatic estimates keep their real timestamps. Keyframes are every k-th
//! frame (plus the first and the last, plus the user's); the animation between them is
//! interpolated (linear by default, step or Catmull-Rom on request; head rotation by
//! slerp). The user's adjustments pin values on keyframes and, averaged per blendshape,
//! become a preference that can be applied to every frame. A picture becomes a clip by
//! a 0 -> peak -> 0 ramp.

use std::collections::{BTreeMap, BTreeSet};
use std::sync::Arc;

use glam::{EulerRot, Quat};
use serde::{Deserialize, Serialize};

use crate::adapter::train::FeedbackSample;
use crate::error::{Error, Result};
use crate::anim::smoothing::{Smoother, Smoothing};

pub const DEFAULT_KEY_EVERY: usize = 5;
/// The most frames a clip made from one picture may have (a ramp makes `(rise + hold +
/// fall) * fps + 1`): 100 s at 1000 fps, 55 min at 30 fps. The picture's features are
/// stored once, not per frame, so a frame costs two rows of coefficients (about 0.5 KB
/// for 52 blendshapes: 50 MB at the limit).
pub const MAX_PICTURE_FRAMES: usize = 100_000;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Interpolation {
    Linear,
    Step,
    CatmullRom,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Easing {
    Linear,
    /// Smoothstep: slow in and out.
    Smooth,
}

/// The envelope that turns one picture into a short clip: rise to the peak, hold, fall.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Ramp {
    pub rise: f64,
    pub hold: f64,
    pub fall: f64,
    pub easing: Easing,
    pub fps: f64,
}

impl Default for Ramp {
    fn default() -> Self {
        Ramp { rise: 0.5, hold: 1.0, fall: 0.5, easing: Easing::Smooth, fps: 30.0 }
    }
}

impl Ramp {
    fn validate(&self) -> Result<()> {
        let ok = [self.rise, self.hold, self.fall].iter().all(|d| d.is_finite() && *d >= 0.0)
            && self.rise + self.hold + self.fall > 0.0
            && self.fps.is_finite()
            && (1.0..=1000.0).contains(&self.fps)
            && ((self.rise + self.hold + self.fall) * self.fps).round() + 1.0 <= MAX_PICTURE_FRAMES as f64;
        if ok {
            Ok(())
        } else {
            Err(Error::invalid(format!(
                "ramp needs non-negative durations with a positive sum, fps in [1, 1000] and at most {MAX_PICTURE_FRAMES} frames, got {self:?}"
            )))
        }
    }

    /// Envelope in [0, 1] at time `t`.
    pub fn at(&self, t: f64) -> f32 {
        let x = if t < self.rise {
            t / self.rise
        } else if t <= self.rise + self.hold {
            1.0
        } else {
            1.0 - (t - self.rise - self.hold) / self.fall.max(1e-9)
        };
        let x = x.clamp(0.0, 1.0);
        (match self.easing {
            Easing::Linear => x,
            Easing::Smooth => x * x * (3.0 - 2.0 * x),
        }) as f32
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ClipSettings {
    pub key_every: usize,
    pub interpolation: Interpolation,
    pub smoothing: Smoothing,
}

impl Default for ClipSettings {
    fn default() -> Self {
        ClipSettings { key_every: DEFAULT_KEY_EVERY, interpolation: Interpolation::Linear, smoothing: Smoothing::None }
    }
}

/// What the tracker and adapter made of one frame.
#[derive(Clone, Debug)]
pub struct Estimate {
    pub coefficients: Vec<f32>,
    pub rotation: Quat,
    /// Expression features and pose (yaw, pitch, roll in degrees) that produced the
    /// coefficients: kept so that an adjustment can become a feedback sample.
    pub features: Option<(Vec<f32>, [f32; 3])>,
}

#[derive(Clone, Debug)]
struct Frame {
    time: f64,
    found: bool,
    /// Before smoothing.
    raw: Vec<f32>,
    raw_rotation: Quat,
    /// The automatic estimate (smoothed).
    auto: Vec<f32>,
    rotation: Quat,
    /// Shared: a picture's hold frames all hold the one picture's features.
    features: Option<Arc<(Vec<f32>, [f32; 3])>>,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Adjustment {
    pub value: f32,
    /// `value` minus the automatic estimate at the time of the adjustment.
    pub delta: f32,
}

#[derive(Clone, Debug)]
struct Undo {
    frame: usize,
    blendshape: usize,
    previous: Option<Adjustment>,
    /// The feedback log entry the adjustment made, to retract it on undo.
    feedback_id: Option<u64>,
}

/// What [`Clip::undo`] reverted.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Undone {
    pub frame: usize,
    pub blendshape: usize,
    pub feedback_id: Option<u64>,
}

/// One row of the toolkit's frame diagram.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct DiagramRow {
    pub mean: f32,
    pub key: bool,
    pub adjusted: bool,
}

#[derive(Clone, Debug)]
pub struct Clip {
    names: Vec<String>,
    settings: ClipSettings,
    frames: Vec<Frame>,
    smoother: Smoother,
    user_keys: BTreeSet<usize>,
    removed_keys: BTreeSet<usize>,
    adjustments: BTreeMap<(usize, usize), Adjustment>,
    preference: Option<Vec<f32>>,
    undo: Vec<Undo>,
    ramp: Option<Ramp>,
}

/// `q` normalised, unless it is a unit quaternion to f32 precision already: normalising
/// again would move it by an ulp, so a rotation read back from a results file would not
/// be the one written.
fn unit(q: Quat) -> Quat {
    if (q.length_squared() - 1.0).abs() <= 2e-6 { q } else { q.normalize() }
}

fn check_unit(v: f32, what: &str) -> Result<()> {
    if v.is_finite() && (0.0..=1.0).contains(&v) {
        Ok(())
    } else {
        Err(Error::invalid(format!("{what} must be a number in [0, 1], got {v}")))
    }
}

impl Clip {
    pub fn new(names: Vec<String>, settings: ClipSettings) -> Result<Clip> {
        if names.is_empty() {
            return Err(Error::invalid("a clip needs at least one blendshape"));
        }
        if settings.key_every == 0 {
            return Err(Error::invalid("keyframe interval must be at least 1 frame"));
        }
        let smoother = Smoother::new(settings.smoothing)?;
        Ok(Clip {
            names,
            settings,
            frames: Vec::new(),
            smoother,
            user_keys: BTreeSet::new(),
            removed_keys: BTreeSet::new(),
            adjustments: BTreeMap::new(),
            preference: None,
            undo: Vec::new(),
            ramp: None,
        })
    }

    /// A clip from one picture: `estimate` is the peak, reached after `ramp.rise`, held,
    /// and released; sampled at `ramp.fps`. Frames on the hold keep the picture's
    /// features (so adjusting them gives feedback); the rest are blends. The ramp is its
    /// own smoothing: `settings.smoothing` is not applied, and the clip's settings say
    /// so (smoothing can still be set afterwards).
    pub fn from_image(names: Vec<String>, settings: ClipSettings, estimate: &Estimate, ramp: Ramp) -> Result<Clip> {
        ramp.validate()?;
        let mut clip = Clip::new(names, ClipSettings { smoothing: Smoothing::None, ..settings })?;
        clip.check_estimate(estimate)?;
        let total = ramp.rise + ramp.hold + ramp.fall;
        let n = (total * ramp.fps).round() as usize + 1;
        let features = estimate.features.clone().map(Arc::new);
        for j in 0..n {
            let t = j as f64 / ramp.fps;
            let e = ramp.at(t);
            let at_peak = t >= ramp.rise - 1e-9 && t <= ramp.rise + ramp.hold + 1e-9;
            let frame = Estimate { coefficients: estimate.coefficients.iter().map(|c| c * e).collect(), rotation: Quat::IDENTITY.slerp(estimate.rotation, e), features: None };
            clip.push_shared(t, Some(&frame), if at_peak { features.clone() } else { None })?;
        }
        clip.ramp = Some(ramp);
        Ok(clip)
    }

    fn check_estimate(&self, e: &Estimate) -> Result<()> {
        if e.coefficients.len() != self.names.len() {
            return Err(Error::invalid(format!("{} coefficients for a clip of {} blendshapes", e.coefficients.len(), self.names.len())));
        }
        if let Some(i) = e.coefficients.iter().position(|c| !c.is_finite()) {
            return Err(Error::invalid(format!("coefficient {i} is not a finite number")));
        }
        if !e.rotation.is_finite() || (e.rotation.length() - 1.0).abs() > 1e-3 {
            return Err(Error::invalid("head rotation must be a finite unit quaternion"));
        }
        if let Some((f, p)) = &e.features {
            if f.iter().chain(p).any(|v| !v.is_finite()) {
                return Err(Error::invalid("features and pose must be finite numbers"));
            }
        }
        Ok(())
    }

    /// Appends the next frame. Times must increase; a frame without a face holds the
    /// last estimate (or rest, before the first face).
    pub fn push(&mut self, time: f64, estimate: Option<&Estimate>) -> Result<usize> {
        self.push_shared(time, estimate, estimate.and_then(|e| e.features.clone()).map(Arc::new))
    }

    /// [`Clip::push`] with the frame's features given apart (shared with other frames).
    fn push_shared(&mut self, time: f64, estimate: Option<&Estimate>, features: Option<Arc<(Vec<f32>, [f32; 3])>>) -> Result<usize> {
        if !time.is_finite() {
            return Err(Error::invalid(format!("frame time must be a finite number, got {time}")));
        }
        if let Some(last) = self.frames.last() {
            if time <= last.time {
                return Err(Error::invalid(format!("frame times must increase: {time} after {}", last.time)));
            }
        }
        if let Some(e) = estimate {
            self.check_estimate(e)?;
        }
        let (raw, raw_rotation) = match estimate {
            Some(e) => (e.coefficients.iter().map(|c| c.clamp(0.0, 1.0)).collect(), unit(e.rotation)),
            None => match self.frames.last() {
                Some(f) => (f.raw.clone(), f.raw_rotation),
                None => (vec![0.0; self.names.len()], Quat::IDENTITY),
            },
        };
        let features = if estimate.is_some() { features } else { None };
        let mut auto = raw.clone();
        let mut rotation = raw_rotation;
        self.smoother.apply(time, &mut auto, &mut rotation);
        self.frames.push(Frame { time, found: estimate.is_some(), raw, raw_rotation, auto, rotation, features });
        Ok(self.frames.len() - 1)
    }

    pub fn names(&self) -> &[String] {
        &self.names
    }
    pub fn settings(&self) -> &ClipSettings {
        &self.settings
    }
    pub fn len(&self) -> usize {
        self.frames.len()
    }
    pub fn is_empty(&self) -> bool {
        self.frames.is_empty()
    }
    pub fn ramp(&self) -> Option<Ramp> {
        self.ramp
    }
    pub fn time(&self, frame: usize) -> Result<f64> {
        Ok(self.frame(frame)?.time)
    }
    pub fn found(&self, frame: usize) -> Result<bool> {
        Ok(self.frame(frame)?.found)
    }
    pub fn duration(&self) -> f64 {
        match (self.frames.first(), self.frames.last()) {
            (Some(a), Some(b)) => b.time - a.time,
            _ => 0.0,
        }
    }
    /// Mean frame rate from the timestamps (30 for a single frame).
    pub fn fps(&self) -> f64 {
        if self.frames.len() < 2 {
            30.0
        } else {
            (self.frames.len() - 1) as f64 / self.duration()
        }
    }

    fn frame(&self, i: usize) -> Result<&Frame> {
        self.frames.get(i).ok_or_else(|| Error::invalid(format!("frame {i} is out of range (clip has {} frames)", self.frames.len())))
    }
    fn check_blendshape(&self, b: usize) -> Result<()> {
        if b < self.names.len() {
            Ok(())
        } else {
            Err(Error::invalid(format!("blendshape {b} is out of range ({} blendshapes)", self.names.len())))
        }
    }

    /// The automatic (smoothed) estimate of a frame.
    pub fn auto(&self, frame: usize) -> Result<&[f32]> {
        Ok(&self.frame(frame)?.auto)
    }

    // ---- settings -------------------------------------------------------------------

    pub fn set_interpolation(&mut self, i: Interpolation) {
        self.settings.interpolation = i;
    }

    pub fn set_key_every(&mut self, k: usize) -> Result<()> {
        if k == 0 {
            return Err(Error::invalid("keyframe interval must be at least 1 frame"));
        }
        self.settings.key_every = k;
        Ok(())
    }

    /// Re-smooths every frame from the raw estimates.
    pub fn set_smoothing(&mut self, s: Smoothing) -> Result<()> {
        let mut smoother = Smoother::new(s)?;
        for f in &mut self.frames {
            f.auto.clone_from(&f.raw);
            f.rotation = f.raw_rotation;
            smoother.apply(f.time, &mut f.auto, &mut f.rotation);
        }
        self.smoother = smoother;
        self.settings.smoothing = s;
        Ok(())
    }

    // ---- keyframes ------------------------------------------------------------------

    pub fn is_adjusted(&self, frame: usize) -> bool {
        self.adjustments.range((frame, 0)..(frame + 1, 0)).next().is_some()
    }

    pub fn is_key(&self, frame: usize) -> bool {
        let n = self.frames.len();
        if frame >= n {
            return false;
        }
        frame == 0
            || frame == n - 1
            || self.is_adjusted(frame)
            || self.user_keys.contains(&frame)
            || (frame.is_multiple_of(self.settings.key_every) && !self.removed_keys.contains(&frame))
    }

    pub fn keys(&self) -> Vec<usize> {
        (0..self.frames.len()).filter(|&i| self.is_key(i)).collect()
    }

    pub fn add_key(&mut self, frame: usize) -> Result<()> {
        self.frame(frame)?;
        self.removed_keys.remove(&frame);
        self.user_keys.insert(frame);
        Ok(())
    }

    pub fn remove_key(&mut self, frame: usize) -> Result<()> {
        self.frame(frame)?;
        if frame == 0 || frame == self.frames.len() - 1 {
            return Err(Error::invalid("the first and last frames are always keyframes"));
        }
        if self.is_adjusted(frame) {
            return Err(Error::invalid(format!("frame {frame} has adjustments; undo them before removing its keyframe")));
        }
        self.user_keys.remove(&frame);
        self.removed_keys.insert(frame);
        Ok(())
    }

    // ---- values ---------------------------------------------------------------------

    /// The value a keyframe holds: the user's where adjusted, else auto + preference.
    fn key_values(&self, frame: usize) -> Vec<f32> {
        let f = &self.frames[frame];
        let mut v = f.auto.clone();
        if let Some(p) = &self.preference {
            for (x, d) in v.iter_mut().zip(p) {
                *x = (*x + d).clamp(0.0, 1.0);
            }
        }
        for (&(_, b), a) in self.adjustments.range((frame, 0)..(frame + 1, 0)) {
            v[b] = a.value;
        }
        v
    }

    /// Final coefficients and head rotation at time `t` (clamped to the clip's span).
    pub fn evaluate(&self, t: f64) -> Result<(Vec<f32>, Quat)> {
        if self.frames.is_empty() {
            return Err(Error::invalid("the clip has no frames"));
        }
        if !t.is_finite() {
            return Err(Error::invalid(format!("time must be a finite number, got {t}")));
        }
        let keys = self.keys();
        let times: Vec<f64> = keys.iter().map(|&k| self.frames[k].time).collect();
        // index of the last key at or before t
        let j = times.partition_point(|&kt| kt <= t).saturating_sub(1);
        let k1 = keys[j];
        if j + 1 >= keys.len() || times[j] >= t || self.settings.interpolation == Interpolation::Step {
            return Ok((self.key_values(k1), self.frames[k1].rotation));
        }
        let k2 = keys[j + 1];
        let (t1, t2) = (times[j], times[j + 1]);
        // in f64 and as ratios of time spans (each in [0, 1]), so that no key gap, however
        // large or small, overflows or divides by a zero f32
        let s = ((t - t1) / (t2 - t1)).clamp(0.0, 1.0);
        let (v1, v2) = (self.key_values(k1), self.key_values(k2));
        let rotation = self.frames[k1].rotation.slerp(self.frames[k2].rotation, s as f32);
        let values: Vec<f32> = match self.settings.interpolation {
            Interpolation::Linear | Interpolation::Step => v1.iter().zip(&v2).map(|(a, b)| a + (b - a) * s as f32).collect(),
            Interpolation::CatmullRom => {
                // Cubic Hermite with Catmull-Rom tangents over non-uniform key times,
                // one-sided at the ends; clamped, as coefficients live in [0, 1].
                let (v0, t0) = if j > 0 { (self.key_values(keys[j - 1]), times[j - 1]) } else { (v1.clone(), t1) };
                let (v3, t3) = if j + 2 < keys.len() { (self.key_values(keys[j + 2]), times[j + 2]) } else { (v2.clone(), t2) };
                let h = t2 - t1;
                // the tangents' span ratios h / (t2 - t0) and h / (t3 - t1), both in (0, 1]
                let (r1, r2) = ((h / (t2 - t0)).clamp(0.0, 1.0), (h / (t3 - t1)).clamp(0.0, 1.0));
                let (s2, s3) = (s * s, s * s * s);
                let (h00, h10, h01, h11) = (2.0 * s3 - 3.0 * s2 + 1.0, s3 - 2.0 * s2 + s, -2.0 * s3 + 3.0 * s2, s3 - s2);
                (0..v1.len())
                    .map(|b| {
                        let (p0, p1, p2, p3) = (v0[b] as f64, v1[b] as f64, v2[b] as f64, v3[b] as f64);
                        let (m1, m2) = ((p2 - p0) * r1, (p3 - p1) * r2);
                        (h00 * p1 + h10 * m1 + h01 * p2 + h11 * m2).clamp(0.0, 1.0) as f32
                    })
                    .collect()
            }
        };
        if values.iter().any(|v| !v.is_finite()) || !rotation.is_finite() {
            return Err(Error::invalid(format!("the keys around time {t} are too far apart to interpolate")));
        }
        Ok((values, rotation))
    }

    /// Final coefficients and rotation of one frame.
    pub fn frame_values(&self, frame: usize) -> Result<(Vec<f32>, Quat)> {
        let f = self.frame(frame)?;
        if self.is_key(frame) {
            return Ok((self.key_values(frame), f.rotation));
        }
        self.evaluate(f.time)
    }

    // ---- human in the loop ----------------------------------------------------------

    /// Sets one blendshape on one frame (which becomes a keyframe). Returns the feedback
    /// sample it makes when the frame's features are known.
    pub fn adjust(&mut self, frame: usize, blendshape: usize, value: f32) -> Result<Option<FeedbackSample>> {
        self.frame(frame)?;
        self.check_blendshape(blendshape)?;
        check_unit(value, "adjusted value")?;
        let delta = value - self.frames[frame].auto[blendshape];
        let previous = self.adjustments.insert((frame, blendshape), Adjustment { value, delta });
        self.undo.push(Undo { frame, blendshape, previous, feedback_id: None });
        Ok(self.feedback(frame))
    }

    /// Records which feedback log entry the last adjustment made.
    pub fn set_last_feedback_id(&mut self, id: u64) {
        if let Some(u) = self.undo.last_mut() {
            u.feedback_id = Some(id);
        }
    }

    fn feedback(&self, frame: usize) -> Option<FeedbackSample> {
        let shared = self.frames[frame].features.as_ref()?;
        Some(FeedbackSample {
            features: shared.0.clone(),
            pose: shared.1,
            coefficients: self.key_values(frame),
            adjusted: self.adjustments.range((frame, 0)..(frame + 1, 0)).map(|(&(_, b), _)| b).collect(),
        })
    }

    /// Reverts the last adjustment; None when there is nothing to undo.
    pub fn undo(&mut self) -> Option<Undone> {
        let u = self.undo.pop()?;
        match u.previous {
            Some(a) => self.adjustments.insert((u.frame, u.blendshape), a),
            None => self.adjustments.remove(&(u.frame, u.blendshape)),
        };
        Some(Undone { frame: u.frame, blendshape: u.blendshape, feedback_id: u.feedback_id })
    }

    pub fn adjustments(&self) -> impl Iterator<Item = (usize, usize, Adjustment)> + '_ {
        self.adjustments.iter().map(|(&(f, b), &a)| (f, b, a))
    }

    /// Mean delta per blendshape over the frames where it was adjusted (0 elsewhere).
    pub fn preference(&self) -> Vec<f32> {
        let mut sum = vec![0.0f64; self.names.len()];
        let mut count = vec![0usize; self.names.len()];
        for (&(_, b), a) in &self.adjustments {
            sum[b] += a.delta as f64;
            count[b] += 1;
        }
        sum.iter().zip(&count).map(|(s, &c)| if c == 0 { 0.0 } else { (s / c as f64) as f32 }).collect()
    }

    pub fn apply_preference(&mut self) {
        self.preference = Some(self.preference());
    }
    pub fn clear_preference(&mut self) {
        self.preference = None;
    }
    pub fn applied_preference(&self) -> Option<&[f32]> {
        self.preference.as_deref()
    }

    pub fn diagram(&self) -> Result<Vec<DiagramRow>> {
        (0..self.frames.len())
            .map(|i| {
                let (v, _) = self.frame_values(i)?;
                Ok(DiagramRow { mean: v.iter().sum::<f32>() / v.len() as f32, key: self.is_key(i), adjusted: self.is_adjusted(i) })
            })
            .collect()
    }

    // ---- results file -----------------------------------------------------------------

    pub fn to_results(&self) -> Result<Results> {
        let frames = (0..self.frames.len())
            .map(|i| {
                let f = &self.frames[i];
                let (coefficients, rotation) = self.frame_values(i)?;
                let (y, p, r) = rotation.to_euler(EulerRot::YXZ);
                Ok(ResultFrame {
                    time: f.time,
                    found: f.found,
                    key: self.is_key(i),
                    adjusted: self.is_adjusted(i),
                    coefficients,
                    rotation: rotation.to_array(),
                    yaw_pitch_roll: [y.to_degrees(), p.to_degrees(), r.to_degrees()],
                    raw: f.raw.clone(),
                    raw_rotation: f.raw_rotation.to_array(),
                })
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Results {
            format: RESULTS_FORMAT.into(),
            version: RESULTS_VERSION,
            names: self.names.clone(),
            fps: self.fps(),
            settings: self.settings.clone(),
            ramp: self.ramp,
            user_keys: self.user_keys.iter().copied().collect(),
            removed_keys: self.removed_keys.iter().copied().collect(),
            adjustments: self
                .adjustments
                .iter()
                .map(|(&(frame, b), a)| ResultAdjustment { frame, blendshape: self.names[b].clone(), value: a.value, delta: a.delta })
                .collect(),
            preference: self.preference.clone(),
            frames,
        })
    }

    /// Rebuilds a clip from its results. The file's final coefficients must be what the
    /// clip computes again (they are derived data: edit adjustments, not them).
    pub fn from_results(r: &Results) -> Result<Clip> {
        let bad = |m: String| Error::format("results", m);
        if r.format != RESULTS_FORMAT {
            return Err(bad(format!("not a BYOC results file (format {:?})", r.format)));
        }
        if r.version != RESULTS_VERSION {
            return Err(bad(format!("results version {} is not supported (this build reads {RESULTS_VERSION})", r.version)));
        }
        let mut clip = Clip::new(r.names.clone(), r.settings.clone()).map_err(|e| bad(e.to_string()))?;
        for (i, f) in r.frames.iter().enumerate() {
            let e = Estimate { coefficients: f.raw.clone(), rotation: Quat::from_array(f.raw_rotation), features: None };
            clip.push(f.time, Some(&e)).map_err(|e| bad(format!("frame {i}: {e}")))?;
            clip.frames[i].found = f.found;
        }
        let n = clip.frames.len();
        for &k in r.user_keys.iter().chain(&r.removed_keys) {
            if k >= n {
                return Err(bad(format!("keyframe {k} is out of range ({n} frames)")));
            }
        }
        clip.user_keys = r.user_keys.iter().copied().collect();
        clip.removed_keys = r.removed_keys.iter().copied().collect();
        for a in &r.adjustments {
            let b = r.names.iter().position(|x| *x == a.blendshape).ok_or_else(|| bad(format!("adjustment names unknown blendshape {:?}", a.blendshape)))?;
            if a.frame >= n {
                return Err(bad(format!("adjustment on frame {} is out of range ({n} frames)", a.frame)));
            }
            check_unit(a.value, "adjusted value").map_err(|e| bad(e.to_string()))?;
            if !a.delta.is_finite() {
                return Err(bad(format!("adjustment delta on frame {} is not a number", a.frame)));
            }
            clip.adjustments.insert((a.frame, b), Adjustment { value: a.value, delta: a.delta });
        }
        if let Some(p) = &r.preference {
            if p.len() != r.names.len() || p.iter().any(|v| !v.is_finite()) {
                return Err(bad("preference must hold one finite number per blendshape".into()));
            }
        }
        clip.preference = r.preference.clone();
        clip.ramp = r.ramp;
        for (i, f) in r.frames.iter().enumerate() {
            let (v, _) = clip.frame_values(i)?;
            if v.len() != f.coefficients.len() || v.iter().zip(&f.coefficients).any(|(a, b)| (a - b).abs() > 1e-5) {
                return Err(bad(format!("frame {i}: the coefficients disagree with the estimates and adjustments (edited by hand?)")));
            }
        }
        Ok(clip)
    }

    pub fn to_json(&self) -> Result<String> {
        serde_json::to_string_pretty(&self.to_results()?).map_err(|e| Error::format("results", e.to_string()))
    }

    pub fn from_json(text: &str) -> Result<Clip> {
        let r: Results = serde_json::from_str(text).map_err(|e| Error::format("results", e.to_string()))?;
        Clip::from_results(&r)
    }
}

pub const RESULTS_FORMAT: &str = "byoc-results";
pub const RESULTS_VERSION: u32 = 1;

/// The JSON results file: everything needed to rebuild the clip, and the final values
/// an importer wants (per-frame coefficients by name order, head rotation, fps).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Results {
    pub format: String,
    pub version: u32,
    pub names: Vec<String>,
    pub fps: f64,
    pub settings: ClipSettings,
    pub ramp: Option<Ramp>,
    pub user_keys: Vec<usize>,
    pub removed_keys: Vec<usize>,
    pub adjustments: Vec<ResultAdjustment>,
    pub preference: Option<Vec<f32>>,
    pub frames: Vec<ResultFrame>,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ResultAdjustment {
    pub frame: usize,
    pub blendshape: String,
    pub value: f32,
    pub delta: f32,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ResultFrame {
    pub time: f64,
    pub found: bool,
    pub key: bool,
    pub adjusted: bool,
    /// Final coefficients, in `names` order.
    pub coefficients: Vec<f32>,
    /// Head rotation (x, y, z, w), conventions of `pose`.
    pub rotation: [f32; 4],
    pub yaw_pitch_roll: [f32; 3],
    /// The estimate before smoothing, preference and adjustments.
    pub raw: Vec<f32>,
    pub raw_rotation: [f32; 4],
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(n: usize) -> Vec<String> {
        (0..n).map(|i| format!("b{i}")).collect()
    }

    fn est(v: &[f32]) -> Estimate {
        Estimate { coefficients: v.to_vec(), rotation: Quat::IDENTITY, features: Some((vec![0.5; 4], [0.0; 3])) }
    }

    /// 11 frames at irregular times; b0 ramps 0 -> 1 over the clip.
    fn ramp_clip(settings: ClipSettings) -> Clip {
        let mut c = Clip::new(names(2), settings).unwrap();
        for i in 0..11 {
            let t = i as f64 * 0.1 + if i % 2 == 1 { 0.02 } else { 0.0 };
            c.push(t, Some(&est(&[i as f32 / 10.0, 0.5]))).unwrap();
        }
        c
    }

    #[test]
    fn keys_every_k_plus_ends_and_user_keys() {
        let mut c = ramp_clip(ClipSettings { key_every: 4, ..Default::default() });
        assert_eq!(c.keys(), vec![0, 4, 8, 10]);
        c.add_key(5).unwrap();
        c.remove_key(4).unwrap();
        assert_eq!(c.keys(), vec![0, 5, 8, 10]);
        assert!(c.remove_key(10).is_err());
        assert!(c.add_key(11).is_err());
    }

    #[test]
    fn linear_interpolation_uses_real_time_between_keys() {
        let mut c = ramp_clip(ClipSettings::default());
        // keys 0, 5, 10 hold 0, 0.5, 1.0 at times 0, 0.52, 1.0; set key 5 to 0.2
        c.adjust(5, 0, 0.2).unwrap();
        let (v, _) = c.evaluate(0.26).unwrap();
        assert!((v[0] - 0.1).abs() < 1e-5, "{v:?}");
        // frame 3 (t = 0.32) lies on the segment 0 -> 5
        let (f3, _) = c.frame_values(3).unwrap();
        assert!((f3[0] - 0.2 * 0.32 / 0.52).abs() < 1e-5, "{f3:?}");
        c.set_interpolation(Interpolation::Step);
        assert_eq!(c.evaluate(0.5).unwrap().0[0], 0.0);
    }

    #[test]
    fn catmull_rom_passes_through_keys_and_stays_in_range() {
        let mut c = ramp_clip(ClipSettings { key_every: 2, interpolation: Interpolation::CatmullRom, ..Default::default() });
        c.adjust(4, 0, 1.0).unwrap();
        for i in 0..c.len() {
            let (v, _) = c.frame_values(i).unwrap();
            assert!(v.iter().all(|x| (0.0..=1.0).contains(x)));
        }
        assert_eq!(c.frame_values(4).unwrap().0[0], 1.0);
    }

    #[test]
    fn preference_is_the_mean_delta_and_adjusted_values_stay() {
        let mut c = ramp_clip(ClipSettings::default());
        c.adjust(0, 1, 0.7).unwrap(); // +0.2
        c.adjust(5, 1, 0.9).unwrap(); // +0.4
        assert!((c.preference()[1] - 0.3).abs() < 1e-6);
        c.apply_preference();
        assert_eq!(c.frame_values(0).unwrap().0[1], 0.7);
        assert_eq!(c.frame_values(5).unwrap().0[1], 0.9);
        assert!((c.frame_values(10).unwrap().0[1] - 0.8).abs() < 1e-6);
        assert!((c.frame_values(10).unwrap().0[0] - 1.0).abs() < 1e-6, "clamped, untouched channel");
        c.clear_preference();
        assert!((c.frame_values(10).unwrap().0[1] - 0.5).abs() < 1e-6);
        assert!(c.undo().is_some() && c.undo().is_some() && c.undo().is_none());
        assert!(!c.is_adjusted(0));
    }

    #[test]
    fn adjust_returns_a_feedback_sample_and_refuses_bad_input() {
        let mut c = ramp_clip(ClipSettings::default());
        let s = c.adjust(3, 0, 0.9).unwrap().unwrap();
        assert_eq!(s.adjusted, vec![0]);
        assert_eq!(s.coefficients[0], 0.9);
        assert!(c.is_key(3));
        assert!(c.adjust(11, 0, 0.5).is_err());
        assert!(c.adjust(0, 2, 0.5).is_err());
        assert!(c.adjust(0, 0, f32::NAN).is_err());
        assert!(c.adjust(0, 0, 1.5).is_err());
        assert!(c.push(0.5, None).is_err(), "time going back");
    }

    #[test]
    fn results_round_trip_and_refuse_edits() {
        let mut c = ramp_clip(ClipSettings { smoothing: Smoothing::one_euro(), ..Default::default() });
        c.adjust(2, 0, 0.9).unwrap();
        c.add_key(7).unwrap();
        c.apply_preference();
        let text = c.to_json().unwrap();
        let back = Clip::from_json(&text).unwrap();
        for i in 0..c.len() {
            assert_eq!(c.frame_values(i).unwrap().0, back.frame_values(i).unwrap().0);
        }
        let mut r: Results = serde_json::from_str(&text).unwrap();
        r.frames[3].coefficients[0] += 0.1;
        assert!(Clip::from_results(&r).is_err());
        r.version = 99;
        assert!(Clip::from_results(&r).is_err());
        assert!(Clip::from_json(&text[..text.len() / 2]).is_err());
    }

    #[test]
    fn a_picture_ramps_up_holds_and_returns_to_rest() {
        let ramp = Ramp { rise: 0.5, hold: 1.0, fall: 0.5, easing: Easing::Linear, fps: 10.0 };
        let c = Clip::from_image(names(1), ClipSettings::default(), &est(&[0.8]), ramp).unwrap();
        assert_eq!(c.len(), 21);
        assert_eq!(c.auto(0).unwrap()[0], 0.0);
        assert!((c.auto(10).unwrap()[0] - 0.8).abs() < 1e-6);
        assert_eq!(c.auto(20).unwrap()[0], 0.0);
        assert!((c.evaluate(0.25).unwrap().0[0] - 0.4).abs() < 1e-5);
        assert!(Clip::from_image(names(1), ClipSettings::default(), &est(&[0.8]), Ramp { fps: 0.0, ..ramp }).is_err());
    }

    #[test]
    fn a_smoothed_picture_clip_exports_what_its_import_accepts() {
        let ramp = Ramp { rise: 0.3, hold: 0.4, fall: 0.3, easing: Easing::Smooth, fps: 30.0 };
        for smoothing in [Smoothing::one_euro(), Smoothing::Ema { expression: 0.5, head: 0.5 }] {
            let c = Clip::from_image(names(2), ClipSettings { smoothing, ..Default::default() }, &est(&[0.9, 0.4]), ramp).unwrap();
            let back = Clip::from_json(&c.to_json().unwrap()).unwrap_or_else(|e| panic!("{smoothing:?}: {e}"));
            for i in 0..c.len() {
                assert_eq!(c.frame_values(i).unwrap().0, back.frame_values(i).unwrap().0);
            }
            assert_eq!(back.settings().smoothing, c.settings().smoothing);
        }
    }

    #[test]
    fn catmull_rom_stays_finite_for_extreme_key_gaps() {
        for (scale, at) in [(1e-39, 1.5e-39), (1e39, 1.5e39), (1e-300, 1.5e-300), (1e300, 1.5e300)] {
            let mut c = Clip::new(names(1), ClipSettings { key_every: 1, interpolation: Interpolation::CatmullRom, ..Default::default() }).unwrap();
            for (i, v) in [0.1f32, 0.9, 0.2, 0.8].iter().enumerate() {
                c.push(i as f64 * scale, Some(&est(&[*v]))).unwrap();
            }
            let (v, q) = c.evaluate(at).unwrap();
            assert!(v.iter().all(|x| x.is_finite() && (0.0..=1.0).contains(x)), "gap {scale}: {v:?}");
            assert!(q.is_finite());
            for i in 0..c.len() {
                assert!(c.frame_values(i).unwrap().0.iter().all(|x| x.is_finite()));
            }
        }
    }

    #[test]
    fn head_rotation_survives_a_json_round_trip_bit_for_bit() {
        let mut c = Clip::new(names(1), ClipSettings::default()).unwrap();
        let mut rng = crate::util::rng::Rng::new(5);
        for i in 0..200 {
            let q = Quat::from_euler(EulerRot::YXZ, rng.range(-1.0, 1.0), rng.range(-0.5, 0.5), rng.range(-0.5, 0.5));
            c.push(i as f64 / 30.0, Some(&Estimate { coefficients: vec![0.5], rotation: q, features: None })).unwrap();
        }
        let back = Clip::from_json(&c.to_json().unwrap()).unwrap();
        for i in 0..c.len() {
            let (a, b) = (c.frame_values(i).unwrap().1, back.frame_values(i).unwrap().1);
            assert_eq!(a.to_array().map(f32::to_bits), b.to_array().map(f32::to_bits), "frame {i}: {a} became {b}");
        }
        let (r1, r2) = (c.to_results().unwrap(), back.to_results().unwrap());
        for (f1, f2) in r1.frames.iter().zip(&r2.frames) {
            assert_eq!(f1.raw_rotation, f2.raw_rotation);
            assert_eq!(f1.yaw_pitch_roll, f2.yaw_pitch_roll);
        }
    }

    #[test]
    fn a_picture_clip_is_bounded_and_shares_the_pictures_features() {
        let over = Ramp { rise: 0.0, hold: MAX_PICTURE_FRAMES as f64 / 1000.0, fall: 0.0, easing: Easing::Linear, fps: 1000.0 };
        assert!(over.validate().is_err(), "{} frames accepted", MAX_PICTURE_FRAMES + 1);
        let ramp = Ramp { rise: 0.1, hold: 2.0, fall: 0.1, easing: Easing::Linear, fps: 100.0 };
        let e = Estimate { coefficients: vec![0.5], rotation: Quat::IDENTITY, features: Some((vec![0.25; 1456], [0.0; 3])) };
        let mut c = Clip::from_image(names(1), ClipSettings::default(), &e, ramp).unwrap();
        let with_features: Vec<*const f32> = c.frames.iter().filter_map(|f| f.features.as_ref().map(|x| x.0.as_ptr())).collect();
        assert!(with_features.len() > 150, "{} frames hold the features", with_features.len());
        let distinct: std::collections::BTreeSet<_> = with_features.iter().collect();
        assert_eq!(distinct.len(), 1, "the hold frames copy the picture's features instead of sharing them");
        assert!(c.adjust(100, 0, 0.9).unwrap().is_some(), "a hold frame still gives feedback");
    }
}
