//! A performer's range: per blendshape, where this person's face puts the adapter's
//! output at rest and at their strongest take of a few named expressions, so that their
//! neutral reads as 0 and their widest jaw, broadest smile or firmest blink reaches the
//! weight they meant. The neutral frame removes the person's identity from the features;
//! this removes what is left of it in the outputs: people (and MediaPipe's reading of
//! them) differ in how far each expression goes.
//!
//! Each output `y` of a blendshape becomes `clamp(gain * (y - rest), 0, 1)`. A blendshape
//! that one of the expressions names gets `gain = weight / (strongest - rest)`, kept within
//! [`MIN_GAIN`, `MAX_GAIN`]; every other one `1 / (1 - rest)`, so it still reaches 1.
//! Blendshapes are matched to the expressions by their ARKit names; a topology without
//! them gets the rest offset alone.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::face::blendshapes::arkit_channel;

/// A gain never goes beyond these: a take that barely moved a blendshape says more about
/// the take than about the person.
pub const MIN_GAIN: f32 = 0.5;
pub const MAX_GAIN: f32 = 2.0;
/// Below this rise over the rest the expression is counted as not read.
pub const MIN_RISE: f32 = 0.05;

/// One expression a performer is asked to make.
#[derive(Clone, Copy, Debug)]
pub struct Expression {
    pub name: &'static str,
    /// What to ask for.
    pub prompt: &'static str,
    /// The ARKit blendshapes it sets.
    pub channels: &'static [&'static str],
}

/// The expressions of a calibration take, in the order to ask for them.
pub const EXPRESSIONS: &[Expression] = &[
    Expression { name: "jawOpen", prompt: "open your mouth as wide as you can", channels: &["jawOpen"] },
    Expression { name: "smile", prompt: "smile as broadly as you can", channels: &["mouthSmileLeft", "mouthSmileRight"] },
    Expression { name: "blink", prompt: "close both eyes", channels: &["eyeBlinkLeft", "eyeBlinkRight"] },
    Expression { name: "browsUp", prompt: "raise your eyebrows", channels: &["browInnerUp", "browOuterUpLeft", "browOuterUpRight"] },
    Expression { name: "browsDown", prompt: "frown: pull your eyebrows down", channels: &["browDownLeft", "browDownRight"] },
    Expression { name: "eyesWide", prompt: "open your eyes wide", channels: &["eyeWideLeft", "eyeWideRight"] },
    Expression { name: "funnel", prompt: "say a long \"oo\" with rounded lips", channels: &["mouthFunnel"] },
    Expression { name: "pucker", prompt: "pucker your lips as for a kiss", channels: &["mouthPucker"] },
    Expression { name: "frown", prompt: "pull the corners of your mouth down", channels: &["mouthFrownLeft", "mouthFrownRight"] },
    Expression { name: "cheekPuff", prompt: "puff out your cheeks", channels: &["cheekPuff"] },
];

pub fn expression(name: &str) -> Result<&'static Expression> {
    EXPRESSIONS.iter().find(|e| e.name.eq_ignore_ascii_case(name)).ok_or_else(|| {
        Error::invalid(format!("unknown expression {name:?} (one of {})", EXPRESSIONS.iter().map(|e| e.name).collect::<Vec<_>>().join(", ")))
    })
}

pub const RANGE_FORMAT: &str = "byoc-range";
pub const RANGE_VERSION: u32 = 1;

/// A performer's range for one topology (see the module's documentation).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Range {
    pub format: String,
    pub version: u32,
    /// The blendshape names, in the adapter's order.
    pub topology: Vec<String>,
    pub rest: Vec<f32>,
    pub gain: Vec<f32>,
    /// The expressions the take had.
    pub expressions: Vec<String>,
}

impl Range {
    /// Outputs as they are.
    pub fn identity(topology: &[String]) -> Range {
        let n = topology.len();
        Range { format: RANGE_FORMAT.into(), version: RANGE_VERSION, topology: topology.to_vec(), rest: vec![0.0; n], gain: vec![1.0; n], expressions: Vec::new() }
    }

    /// Maps one frame's outputs in place.
    pub fn apply(&self, out: &mut [f32]) {
        for ((o, r), g) in out.iter_mut().zip(&self.rest).zip(&self.gain) {
            *o = (g * (*o - r)).clamp(0.0, 1.0);
        }
    }

    /// Refuses a range made for other blendshapes.
    pub fn check_topology(&self, topology: &[String]) -> Result<()> {
        if self.topology != topology {
            return Err(Error::invalid(format!(
                "the range was calibrated for {} blendshapes ({}...), the adapter has {}: calibrate again with this adapter",
                self.topology.len(),
                self.topology.iter().take(3).cloned().collect::<Vec<_>>().join(", "),
                topology.len()
            )));
        }
        Ok(())
    }

    fn validate(&self) -> Result<()> {
        let bad = |m: String| Error::format("range", m);
        if self.format != RANGE_FORMAT {
            return Err(bad(format!("not a BYOC range file (format {:?})", self.format)));
        }
        if self.version != RANGE_VERSION {
            return Err(bad(format!("range version {} is not supported (this build reads {RANGE_VERSION})", self.version)));
        }
        let n = self.topology.len();
        if n == 0 || self.rest.len() != n || self.gain.len() != n {
            return Err(bad(format!("{} names, {} rest values and {} gains", n, self.rest.len(), self.gain.len())));
        }
        if self.rest.iter().any(|r| !(0.0..1.0).contains(r)) || self.gain.iter().any(|g| !g.is_finite() || *g <= 0.0 || *g > 1.0 / (1.0 - MAX_REST)) {
            return Err(bad("a rest value outside [0, 1) or a gain that is not a positive number in range".into()));
        }
        Ok(())
    }

    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a range serialises")
    }

    pub fn from_json(text: &str) -> Result<Range> {
        let r: Range = serde_json::from_str(text).map_err(|e| Error::format("range", e.to_string()))?;
        r.validate()?;
        Ok(r)
    }

    /// Written atomically: a range is a user's work.
    pub fn save(&self, path: &Path) -> Result<()> {
        crate::util::fsutil::write_atomic(path, self.to_json().as_bytes())
    }

    pub fn load(path: &Path) -> Result<Range> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Range::from_json(&text).map_err(|e| match e {
            Error::Format { message, .. } => Error::format(path.display().to_string(), message),
            e => e,
        })
    }
}

/// The rest is capped at this: a relaxed face that reads higher was not quite relaxed, and
/// the blendshape keeps at least half its range (its default gain is then [`MAX_GAIN`]).
pub const MAX_REST: f32 = 0.5;

/// How the take read, per blendshape an expression names.
#[derive(Clone, Debug, PartialEq)]
pub struct ChannelReading {
    pub blendshape: String,
    pub expression: &'static str,
    pub rest: f32,
    pub strongest: f32,
    pub gain: f32,
    /// False where the expression rose less than [`MIN_RISE`] over the rest: the gain is
    /// then left at its default.
    pub read: bool,
}

/// Collects a calibration take: adapter outputs of neutral frames and of frames of named
/// expressions, then [`RangeBuilder::finish`].
#[derive(Clone, Debug)]
pub struct RangeBuilder {
    topology: Vec<String>,
    neutral: Vec<Vec<f32>>,
    /// Per expression taken: its index in [`EXPRESSIONS`], the weight meant, its frames.
    taken: Vec<(usize, f32, Vec<Vec<f32>>)>,
}

impl RangeBuilder {
    pub fn new(topology: &[String]) -> Result<RangeBuilder> {
        if topology.is_empty() {
            return Err(Error::invalid("a range needs an adapter with at least one blendshape"));
        }
        Ok(RangeBuilder { topology: topology.to_vec(), neutral: Vec::new(), taken: Vec::new() })
    }

    fn check(&self, outputs: &[f32]) -> Result<()> {
        if outputs.len() != self.topology.len() {
            return Err(Error::invalid(format!("{} outputs for an adapter of {} blendshapes", outputs.len(), self.topology.len())));
        }
        if outputs.iter().any(|v| !v.is_finite()) {
            return Err(Error::invalid("an output is not a finite number"));
        }
        Ok(())
    }

    /// The outputs of a frame of the relaxed face.
    pub fn add_neutral(&mut self, outputs: &[f32]) -> Result<()> {
        self.check(outputs)?;
        self.neutral.push(outputs.to_vec());
        Ok(())
    }

    /// The outputs of a frame of `expression` (a name of [`EXPRESSIONS`]), made at
    /// `weight` (1: as far as the performer can).
    pub fn add(&mut self, expression: &str, weight: f32, outputs: &[f32]) -> Result<()> {
        let ex = self::expression(expression)?;
        let e = EXPRESSIONS.iter().position(|x| x.name == ex.name).expect("found by name");
        if !(weight > 0.0 && weight <= 1.0) {
            return Err(Error::invalid(format!("an expression's weight must be in (0, 1], got {weight}")));
        }
        self.check(outputs)?;
        match self.taken.iter_mut().find(|(i, _, _)| *i == e) {
            Some((_, w, _)) if *w != weight => return Err(Error::invalid(format!("{} was already taken at weight {w}, not {weight}", ex.name))),
            Some((_, _, frames)) => frames.push(outputs.to_vec()),
            None => self.taken.push((e, weight, vec![outputs.to_vec()])),
        }
        Ok(())
    }

    /// The range, and how each named blendshape read. Needs at least one neutral frame.
    pub fn finish(&self) -> Result<(Range, Vec<ChannelReading>)> {
        if self.neutral.is_empty() {
            return Err(Error::invalid("a range needs at least one frame of the relaxed face (the neutral)"));
        }
        let n = self.topology.len();
        // the rest: the median over the neutral frames, robust to a blink among them
        let rest: Vec<f32> = (0..n)
            .map(|j| {
                let mut v: Vec<f32> = self.neutral.iter().map(|f| f[j]).collect();
                v.sort_by(f32::total_cmp);
                v[v.len() / 2].clamp(0.0, MAX_REST)
            })
            .collect();
        let mut gain: Vec<f32> = rest.iter().map(|r| 1.0 / (1.0 - r)).collect();
        let mut readings = Vec::new();
        for (j, name) in self.topology.iter().enumerate() {
            let Some(k) = arkit_channel(name) else { continue };
            // the strongest frame of the expression that names this blendshape
            for (e, weight, frames) in &self.taken {
                let ex = &EXPRESSIONS[*e];
                if !ex.channels.iter().any(|c| arkit_channel(c) == Some(k)) {
                    continue;
                }
                let strongest = frames.iter().map(|f| f[j]).fold(f32::MIN, f32::max);
                let rise = strongest - rest[j];
                let read = rise >= MIN_RISE;
                if read {
                    gain[j] = (weight / rise).clamp(MIN_GAIN, MAX_GAIN);
                }
                readings.push(ChannelReading { blendshape: name.clone(), expression: ex.name, rest: rest[j], strongest, gain: gain[j], read });
            }
        }
        let expressions: Vec<String> = self.taken.iter().map(|(e, _, _)| EXPRESSIONS[*e].name.to_string()).collect();
        let range = Range { format: RANGE_FORMAT.into(), version: RANGE_VERSION, topology: self.topology.clone(), rest, gain, expressions };
        range.validate()?;
        Ok((range, readings))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(v: &[&str]) -> Vec<String> {
        v.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn a_take_maps_the_rest_to_zero_and_the_strongest_frame_to_its_weight() {
        let t = names(&["jawOpen", "mouthSmileLeft", "mouthSmileRight", "tongueOut_custom"]);
        let mut b = RangeBuilder::new(&t).unwrap();
        // a blink-like outlier among the neutral frames does not move the median
        b.add_neutral(&[0.1, 0.0, 0.02, 0.2]).unwrap();
        b.add_neutral(&[0.1, 0.0, 0.02, 0.2]).unwrap();
        b.add_neutral(&[0.9, 0.9, 0.9, 0.9]).unwrap();
        b.add("jawOpen", 1.0, &[0.4, 0.0, 0.0, 0.2]).unwrap();
        b.add("jawopen", 1.0, &[0.6, 0.0, 0.0, 0.2]).unwrap();
        // the smile barely rose on the left, too much on the right
        b.add("smile", 0.8, &[0.1, 0.03, 0.12, 0.2]).unwrap();
        let (r, readings) = b.finish().unwrap();
        assert_eq!(r.rest, vec![0.1, 0.0, 0.02, 0.2]);
        assert!((r.gain[0] - 2.0).abs() < 1e-6, "1 / (0.6 - 0.1)");
        assert_eq!(r.gain[1], 1.0, "not read: left at 1 / (1 - rest)");
        assert_eq!(r.gain[2], MAX_GAIN, "0.8 / 0.10 is beyond the bound");
        assert!((r.gain[3] - 1.25).abs() < 1e-6, "no expression names it: 1 / (1 - 0.2)");
        assert_eq!(r.expressions, names(&["jawOpen", "smile"]));
        let read: Vec<(&str, bool)> = readings.iter().map(|c| (c.blendshape.as_str(), c.read)).collect();
        assert_eq!(read, vec![("jawOpen", true), ("mouthSmileLeft", false), ("mouthSmileRight", true)]);
        let mut y = [0.6, 0.5, 0.0, 1.0];
        r.apply(&mut y);
        assert!((y[0] - 1.0).abs() < 1e-6 && (y[1] - 0.5).abs() < 1e-6 && y[2] == 0.0 && y[3] == 1.0, "{y:?}");
        let mut rest = [0.1, 0.0, 0.02, 0.2];
        r.apply(&mut rest);
        assert_eq!(rest, [0.0; 4]);
        let mut same = [0.3, 0.4, 0.5, 0.6];
        Range::identity(&t).apply(&mut same);
        assert_eq!(same, [0.3, 0.4, 0.5, 0.6]);
    }

    #[test]
    fn bad_takes_are_refused_and_change_nothing() {
        let t = names(&["jawOpen", "eyeBlinkLeft"]);
        let mut b = RangeBuilder::new(&t).unwrap();
        assert!(RangeBuilder::new(&[]).is_err(), "zero blendshapes");
        b.add("blink", 1.0, &[0.0, 0.7]).unwrap();
        assert!(b.finish().is_err(), "no neutral frame");
        assert!(b.add_neutral(&[0.0]).is_err(), "wrong length");
        assert!(b.add_neutral(&[0.0, f32::NAN]).is_err());
        assert!(b.add("yawn", 1.0, &[0.0, 0.0]).is_err(), "unknown expression");
        assert!(b.add("jawOpen", 0.0, &[0.5, 0.0]).is_err());
        assert!(b.add("jawOpen", f32::NAN, &[0.5, 0.0]).is_err());
        assert!(b.add("blink", 0.5, &[0.0, 0.9]).is_err(), "another weight for an expression already taken");
        b.add_neutral(&[0.0, 0.1]).unwrap();
        let (r, _) = b.finish().unwrap();
        assert_eq!(r.expressions, names(&["blink"]));
        assert!((r.gain[1] - 1.0 / 0.6).abs() < 1e-5, "only the good frames counted");
    }

    #[test]
    fn a_range_file_round_trips_and_a_corrupt_one_is_a_format_error() {
        let t = names(&["jawOpen", "eyeBlinkLeft"]);
        let mut b = RangeBuilder::new(&t).unwrap();
        b.add_neutral(&[0.05, 0.0]).unwrap();
        b.add("jawOpen", 1.0, &[0.55, 0.0]).unwrap();
        let (r, _) = b.finish().unwrap();
        let dir = std::env::temp_dir().join(format!("byoc-range-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("me.range.json");
        r.save(&path).unwrap();
        assert_eq!(Range::load(&path).unwrap(), r);
        assert!(r.check_topology(&t).is_ok());
        assert!(r.check_topology(&names(&["jawOpen"])).is_err());
        let text = r.to_json();
        for bad in [
            text.replace("byoc-range", "byoc-results"),
            text.replace("\"version\": 1", "\"version\": 9"),
            text.replace("2.0", "-2.0"),
            text[..text.len() / 2].to_string(),
        ] {
            assert!(matches!(Range::from_json(&bad), Err(Error::Format { .. })), "{bad}");
        }
        std::fs::write(&path, &text[..10]).unwrap();
        assert!(matches!(Range::load(&path), Err(Error::Format { .. })));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
