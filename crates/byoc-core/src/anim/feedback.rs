//! The feedback log: every adjustment a user makes, as one JSON line (features, pose,
//! the coefficients they wanted, which blendshapes they touched), appended, flushed and
//! fsynced per write so that a crash loses at most the line being written. An undone
//! adjustment is retracted by a later line naming its id, so the log stays append-only.
//! Reading skips a torn last line; damage anywhere else is an error.

use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::adapter::train::{self, FeedbackSample, FinetuneConfig, FinetuneReport};
use crate::adapter::Adapter;
use crate::anim::clip::Clip;
use crate::synth::dataset::Dataset;
use crate::error::{Error, Result};

pub const FEEDBACK_VERSION: u32 = 1;

#[derive(Serialize, Deserialize)]
struct Line {
    version: u32,
    /// Sequence number within the log.
    id: u64,
    /// Blendshape names, so that a log is never applied to another topology.
    names: Vec<String>,
    /// A sample, or the retraction of an earlier one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    sample: Option<FeedbackSample>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    retracts: Option<u64>,
}

/// An open log. Several handles may append to one file (two clips of one character, an
/// editor and a tool): each write takes the file's lock and first reads what the others
/// appended since, so ids stay unique within the file.
pub struct FeedbackLog {
    path: PathBuf,
    file: File,
    names: Vec<String>,
    next_id: u64,
    /// How much of the file this handle has seen (its ids are in `next_id`).
    seen: u64,
}

/// The id of a line, whatever else it holds.
#[derive(Deserialize)]
struct IdOnly {
    id: u64,
}

/// What a log held.
#[derive(Debug)]
pub struct Feedback {
    pub names: Vec<String>,
    pub samples: Vec<FeedbackSample>,
    /// True when the last line was incomplete (a write cut short) and was skipped.
    pub torn_tail: bool,
    /// Samples withdrawn by a later line (not in `samples`).
    pub retracted: usize,
    next_id: u64,
}

impl FeedbackLog {
    /// Opens (creating when absent) a log for a topology. An existing log must be for
    /// the same blendshape names; a torn last line is cut off before appending.
    pub fn open(path: &Path, names: &[String]) -> Result<FeedbackLog> {
        if names.is_empty() {
            return Err(Error::invalid("a feedback log needs at least one blendshape name"));
        }
        let mut next_id = 0;
        if path.exists() {
            let existing = read(path)?;
            next_id = existing.next_id;
            if !existing.names.is_empty() && existing.names != names {
                return Err(Error::format(path.display().to_string(), "the feedback log is for another set of blendshapes"));
            }
            if existing.torn_tail {
                let text = std::fs::read(path).map_err(|e| Error::io(path, e))?;
                let keep = text.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
                let f = OpenOptions::new().write(true).open(path).map_err(|e| Error::io(path, e))?;
                f.set_len(keep as u64).and_then(|_| f.sync_all()).map_err(|e| Error::io(path, e))?;
            }
        } else if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        }
        let file = OpenOptions::new().create(true).append(true).open(path).map_err(|e| Error::io(path, e))?;
        let seen = file.metadata().map_err(|e| Error::io(path, e))?.len();
        Ok(FeedbackLog { path: path.to_path_buf(), file, names: names.to_vec(), next_id, seen })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Appends a sample (durably, before returning); returns its id.
    pub fn append(&mut self, sample: &FeedbackSample) -> Result<u64> {
        sample.check(self.names.len())?;
        self.write(Some(sample.clone()), None)
    }

    /// Withdraws an earlier sample (an undone adjustment).
    pub fn retract(&mut self, id: u64) -> Result<()> {
        self.write(None, Some(id)).map(|_| ())
    }

    /// Reads the ids of lines other handles appended since this one last looked.
    fn catch_up(&mut self) -> std::io::Result<()> {
        let len = self.file.metadata()?.len();
        if len > self.seen {
            let mut f = File::open(&self.path)?;
            f.seek(SeekFrom::Start(self.seen))?;
            let mut tail = Vec::new();
            f.read_to_end(&mut tail)?;
            for line in tail.split(|&b| b == b'\n') {
                // a torn line (a crash mid-write) holds no id to avoid
                if let Ok(l) = serde_json::from_slice::<IdOnly>(line) {
                    self.next_id = self.next_id.max(l.id.saturating_add(1));
                }
            }
        }
        self.seen = len;
        Ok(())
    }

    fn write(&mut self, sample: Option<FeedbackSample>, retracts: Option<u64>) -> Result<u64> {
        let io = |e| Error::io(&self.path, e);
        self.file.lock().map_err(io)?;
        let result = self.write_locked(sample, retracts);
        let unlocked = self.file.unlock();
        let id = result?;
        unlocked.map_err(|e| Error::io(&self.path, e))?;
        Ok(id)
    }

    fn write_locked(&mut self, sample: Option<FeedbackSample>, retracts: Option<u64>) -> Result<u64> {
        self.catch_up().map_err(|e| Error::io(&self.path, e))?;
        if let Some(r) = retracts {
            if r >= self.next_id {
                return Err(Error::invalid(format!("feedback sample {r} is not in this log")));
            }
        }
        let id = self.next_id;
        let mut line = serde_json::to_string(&Line { version: FEEDBACK_VERSION, id, names: self.names.clone(), sample, retracts })
            .map_err(|e| Error::format("feedback", e.to_string()))?;
        line.push('\n');
        self.file.write_all(line.as_bytes()).and_then(|_| self.file.flush()).and_then(|_| self.file.sync_data()).map_err(|e| Error::io(&self.path, e))?;
        self.next_id += 1;
        self.seen = self.file.metadata().map_err(|e| Error::io(&self.path, e))?.len();
        Ok(id)
    }
}

/// An adjustment of `clip` that, with a log, is kept only if its feedback sample reached
/// the log: the clip never holds an adjustment the log lost. Whether a sample was logged
/// (none is when there is no log or the frame has no features).
pub fn adjust_logged(clip: &mut Clip, frame: usize, blendshape: usize, value: f32, log: Option<&mut FeedbackLog>) -> Result<bool> {
    let sample = clip.adjust(frame, blendshape, value)?;
    let (Some(log), Some(sample)) = (log, sample) else { return Ok(false) };
    match log.append(&sample) {
        Ok(id) => {
            clip.set_last_feedback_id(id);
            Ok(true)
        }
        Err(e) => {
            clip.undo();
            Err(e)
        }
    }
}

/// Reverts the clip's last adjustment and, with the log its sample went to, retracts the
/// sample there. Whether there was one to revert.
pub fn undo_logged(clip: &mut Clip, log: Option<&mut FeedbackLog>) -> Result<bool> {
    let undone = clip.undo();
    if let (Some(log), Some(id)) = (log, undone.as_ref().and_then(|u| u.feedback_id)) {
        log.retract(id)?;
    }
    Ok(undone.is_some())
}

/// Reads a log. Lines of another version or topology, or broken lines before the last,
/// are errors: silently dropping a user's corrections is worse than saying so.
pub fn read(path: &Path) -> Result<Feedback> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let what = || path.display().to_string();
    let text = String::from_utf8_lossy(&bytes);
    let complete = text.ends_with('\n');
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Feedback { names: Vec::new(), samples: Vec::new(), torn_tail: false, retracted: 0, next_id: 0 };
    let mut samples: Vec<(u64, FeedbackSample)> = Vec::new();
    let mut retracted = std::collections::BTreeSet::new();
    let mut seen_names = false;
    for (i, l) in lines.iter().enumerate() {
        if l.trim().is_empty() {
            continue;
        }
        let last = i + 1 == lines.len();
        let parsed: Line = match serde_json::from_str(l) {
            Ok(p) => p,
            Err(_) if last && !complete => {
                out.torn_tail = true;
                break;
            }
            Err(e) => return Err(Error::format(what(), format!("line {}: {e}", i + 1))),
        };
        if parsed.version != FEEDBACK_VERSION {
            return Err(Error::format(what(), format!("line {}: feedback version {} (this build reads {FEEDBACK_VERSION})", i + 1, parsed.version)));
        }
        if !seen_names {
            out.names = parsed.names.clone();
            seen_names = true;
        } else if parsed.names != out.names {
            return Err(Error::format(what(), format!("line {}: another set of blendshapes than the lines before", i + 1)));
        }
        out.next_id = out.next_id.max(parsed.id + 1);
        match (parsed.sample, parsed.retracts) {
            (Some(s), None) => {
                s.check(out.names.len()).map_err(|e| Error::format(what(), format!("line {}: {e}", i + 1)))?;
                samples.push((parsed.id, s));
            }
            (None, Some(id)) => {
                retracted.insert(id);
            }
            _ => return Err(Error::format(what(), format!("line {}: neither one sample nor one retraction", i + 1))),
        }
    }
    let before = samples.len();
    out.samples = samples.into_iter().filter(|(id, _)| !retracted.contains(id)).map(|(_, s)| s).collect();
    out.retracted = before - out.samples.len();
    Ok(out)
}

impl Feedback {
    /// Fine-tunes `adapter` on this log's samples (rehearsing on `rehearsal`); refuses a
    /// log of another topology.
    pub fn finetune(&self, adapter: &mut Adapter, rehearsal: Option<&Dataset>, cfg: &FinetuneConfig) -> Result<FinetuneReport> {
        if !self.samples.is_empty() && self.names != adapter.meta.topology {
            return Err(Error::format("feedback log", "the feedback log is for another set of blendshapes than the adapter"));
        }
        train::finetune(adapter, &self.samples, rehearsal, cfg)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(v: f32) -> FeedbackSample {
        FeedbackSample { features: vec![0.1, 0.2], pose: [1.0, 2.0, 3.0], coefficients: vec![v, 0.0], adjusted: vec![0] }
    }

    /// A clip of two blendshapes whose three frames carry features (so adjustments make
    /// feedback samples).
    fn clip_with_features() -> Clip {
        use crate::anim::clip::{ClipSettings, Estimate};
        let mut c = Clip::new(vec!["a".into(), "b".into()], ClipSettings::default()).unwrap();
        for i in 0..3 {
            let e = Estimate { coefficients: vec![0.1 * i as f32, 0.2], rotation: glam::Quat::IDENTITY, features: Some((vec![0.1, 0.2], [0.0; 3])) };
            c.push(i as f64 / 30.0, Some(&e)).unwrap();
        }
        c
    }

    #[test]
    fn an_adjustment_the_log_refuses_is_not_kept_and_undo_retracts_its_sample() {
        let dir = std::env::temp_dir().join(format!("byoc-feedback-tx-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let names = vec!["a".to_string(), "b".to_string()];
        let mut log = FeedbackLog::open(&dir.join("log.jsonl"), &names).unwrap();
        let mut clip = clip_with_features();
        assert!(adjust_logged(&mut clip, 1, 0, 0.9, Some(&mut log)).unwrap());
        assert_eq!(clip.adjustments().count(), 1);
        assert_eq!(read(log.path()).unwrap().samples.len(), 1);
        // without a log: kept, nothing written
        assert!(!adjust_logged(&mut clip, 2, 1, 0.5, None).unwrap());
        assert_eq!((clip.adjustments().count(), read(log.path()).unwrap().samples.len()), (2, 1));
        // a log of another topology refuses the sample: the clip is as it was
        let mut other = FeedbackLog::open(&dir.join("other.jsonl"), &["a".to_string(), "b".to_string(), "c".to_string()]).unwrap();
        let before: Vec<_> = clip.adjustments().collect();
        assert!(adjust_logged(&mut clip, 0, 0, 0.7, Some(&mut other)).is_err());
        assert_eq!(clip.adjustments().map(|(f, b, a)| (f, b, a.value)).collect::<Vec<_>>(), before.iter().map(|(f, b, a)| (*f, *b, a.value)).collect::<Vec<_>>());
        // out-of-range arguments change nothing either
        assert!(adjust_logged(&mut clip, 9, 0, 0.5, Some(&mut log)).is_err());
        assert!(adjust_logged(&mut clip, 0, 0, f32::NAN, Some(&mut log)).is_err());
        assert_eq!(clip.adjustments().count(), 2);
        // undo: the unlogged one first, then the logged one, whose sample is retracted
        assert!(undo_logged(&mut clip, Some(&mut log)).unwrap());
        assert_eq!(read(log.path()).unwrap().retracted, 0);
        assert!(undo_logged(&mut clip, Some(&mut log)).unwrap());
        let r = read(log.path()).unwrap();
        assert_eq!((r.samples.len(), r.retracted), (0, 1));
        assert!(!undo_logged(&mut clip, Some(&mut log)).unwrap(), "nothing left to undo");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn appends_survive_reopen_and_a_torn_tail_is_dropped() {
        let dir = std::env::temp_dir().join(format!("byoc-feedback-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let p = dir.join("log.jsonl");
        let names = vec!["a".to_string(), "b".to_string()];
        let mut log = FeedbackLog::open(&p, &names).unwrap();
        log.append(&sample(0.5)).unwrap();
        log.append(&sample(0.6)).unwrap();
        drop(log);
        // a crash in the middle of the third write
        let mut f = OpenOptions::new().append(true).open(&p).unwrap();
        f.write_all(b"{\"version\":1,\"id\":2,\"names\":[\"a\",").unwrap();
        drop(f);
        let r = read(&p).unwrap();
        assert!(r.torn_tail);
        assert_eq!(r.samples.len(), 2);
        let mut log = FeedbackLog::open(&p, &names).unwrap();
        assert_eq!(log.append(&sample(0.7)).unwrap(), 2);
        let r = read(&p).unwrap();
        assert!(!r.torn_tail);
        assert_eq!(r.samples.iter().map(|s| s.coefficients[0]).collect::<Vec<_>>(), vec![0.5, 0.6, 0.7]);
        log.retract(1).unwrap();
        assert!(log.retract(9).is_err());
        let r = read(&p).unwrap();
        assert_eq!((r.samples.len(), r.retracted), (2, 1));
        assert!(FeedbackLog::open(&p, &["x".to_string()]).is_err(), "another topology");
        assert!(log.append(&FeedbackSample { coefficients: vec![f32::NAN, 0.0], ..sample(0.0) }).is_err());
        // damage in the middle is an error, not silence
        let text = std::fs::read_to_string(&p).unwrap().replacen("\"version\":1", "\"version\":1,,", 1);
        std::fs::write(&p, text).unwrap();
        assert!(read(&p).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn two_handles_on_one_log_never_reuse_an_id() {
        let dir = std::env::temp_dir().join(format!("byoc-feedback-two-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let p = dir.join("log.jsonl");
        let names = vec!["a".to_string(), "b".to_string()];
        let (mut one, mut two) = (FeedbackLog::open(&p, &names).unwrap(), FeedbackLog::open(&p, &names).unwrap());
        let a = one.append(&sample(0.1)).unwrap();
        let b = two.append(&sample(0.2)).unwrap();
        let c = one.append(&sample(0.3)).unwrap();
        assert!(a != b && b != c && a != c, "ids {a}, {b}, {c}");
        // undoing the second handle's adjustment retracts its sample only
        two.retract(b).unwrap();
        let r = read(&p).unwrap();
        assert_eq!(r.samples.iter().map(|s| s.coefficients[0]).collect::<Vec<_>>(), vec![0.1, 0.3]);
        assert_eq!(r.retracted, 1);
        // an id the log never gave out is refused by any handle
        assert!(two.retract(99).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
