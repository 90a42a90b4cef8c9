//! Recording exports: the one route from frames to a clip (`recording`). Frames go
//! through a tracker handle's base model, raw (no neutral, adapter or smoothing of the
//! tracker's own); the recording makes the clip with its neutral and the clip's settings,
//! exactly as `byoc animate` does.

use crate::adapter::byoc_adapter;
use std::ffi::c_char;
use crate::clip::{byoc_clip, byoc_clip_options, byoc_ramp, ramp_arg, settings};
use crate::tracker::byoc_tracker;
use crate::arguments::*;
use crate::frame::{byoc_frame, frame_from};
use crate::boundary::{byoc_status, guard, guard_void, Failure};
use crate::handles::*;
use byoc_core::adapter::Adapter;
use byoc_core::face::features::{Neutral, NeutralChoice, NEUTRAL_LEN};
use byoc_core::anim::recording::Recording;

/// Frames on their way to a clip; the adapter it was made for rides along.
pub struct byoc_recording {
    _opaque: [u8; 0],
}
opaque!(byoc_recording, RecordingState, "recording");

pub struct RecordingState {
    recording: Recording,
    adapter: Adapter,
}

/// The per-coordinate median of the recording's faces (the default of `byoc animate`).
pub const BYOC_CLIP_NEUTRAL_AUTO: u32 = 0;
/// The built-in generic face.
pub const BYOC_CLIP_NEUTRAL_GENERIC: u32 = 1;
/// The face of frame `neutral_frame` (0-based), a calibration frame.
pub const BYOC_CLIP_NEUTRAL_FRAME: u32 = 2;
/// The stored neutral given (`BYOC_NEUTRAL_LEN` values, as `byoc_tracker_get_neutral` gave them).
pub const BYOC_CLIP_NEUTRAL_STORED: u32 = 3;

/// A recording for `adapter`'s clips (a copy of the adapter is kept). `neutral` is a
/// `BYOC_CLIP_NEUTRAL_*`; `neutral_frame` is read for `FRAME`, `stored` / `stored_len` for
/// `STORED` (NULL / 0 otherwise). `options`: the clip's settings (NULL: the defaults,
/// no smoothing). Refuses an adapter of another feature layout ("retrain").
#[no_mangle]
pub extern "C" fn byoc_recording_new(
    adapter: *const byoc_adapter,
    neutral: u32,
    neutral_frame: u32,
    stored: *const f32,
    stored_len: usize,
    options: *const byoc_clip_options,
    out: *mut *mut byoc_recording,
) -> byoc_status {
    guard(|| {
        let out = out_ptr(out, "out")?;
        let adapter = with(adapter, "adapter", |a| Ok(a.clone()))?;
        let settings = settings(options)?;
        let recording = match neutral {
            BYOC_CLIP_NEUTRAL_AUTO => Recording::new(&adapter, NeutralChoice::Auto, settings)?,
            BYOC_CLIP_NEUTRAL_GENERIC => Recording::new(&adapter, NeutralChoice::Generic, settings)?,
            BYOC_CLIP_NEUTRAL_FRAME => Recording::new(&adapter, NeutralChoice::Frame(neutral_frame as usize), settings)?,
            BYOC_CLIP_NEUTRAL_STORED => {
                if stored_len != NEUTRAL_LEN {
                    return Err(Failure::invalid(format!("a stored neutral has {NEUTRAL_LEN} values, got {stored_len}")));
                }
                Recording::with_neutral(&adapter, Neutral::from_values(slice_in(stored, stored_len, "stored")?)?, settings)?
            }
            k => return Err(Failure::invalid(format!("unknown clip neutral {k}"))),
        };
        write_opt(out, register::<byoc_recording>(RecordingState { recording, adapter }));
        Ok(())
    })
}

#[no_mangle]
pub extern "C" fn byoc_recording_free(recording: *mut byoc_recording) {
    guard_void(|| release(recording))
}

/// Tracks `frame`, taken at `time` seconds (not before the previous frame), with
/// `tracker`'s base model and appends it; `found` (may be NULL) gets 1 when it has a face.
/// The tracker's tracking state follows the video; its neutral, adapter and smoothing are
/// not used.
#[no_mangle]
pub extern "C" fn byoc_recording_push(recording: *mut byoc_recording, tracker: *mut byoc_tracker, frame: *const byoc_frame, time: f64, found: *mut u32) -> byoc_status {
    guard(|| {
        let frame = frame_from(frame)?;
        with(recording, "recording", |r| {
            r.recording.check_time(time)?;
            let face = with(tracker, "tracker", |t| Ok(t.track(&frame)?))?;
            r.recording.push(time, face.as_ref().map(Into::into))?;
            write_opt(found, face.is_some() as u32);
            Ok(())
        })
    })
}

/// How many frames were pushed, and how many of them have a face (either may be NULL).
#[no_mangle]
pub extern "C" fn byoc_recording_counts(recording: *const byoc_recording, frames: *mut usize, faces: *mut usize) -> byoc_status {
    guard(|| {
        with(recording, "recording", |r| {
            write_opt(frames, r.recording.len());
            write_opt(faces, r.recording.faces());
            Ok(())
        })
    })
}

/// Makes the clip of the frames pushed (the recording stays usable). `picture` = 1: the
/// recording is one picture, made into a 0 -> peak -> 0 clip shaped by `ramp` (NULL: the
/// default); 0: `ramp` is not read.
#[no_mangle]
pub extern "C" fn byoc_recording_finish(recording: *const byoc_recording, picture: u32, ramp: *const byoc_ramp, out: *mut *mut byoc_clip) -> byoc_status {
    guard(|| {
        let out = out_ptr(out, "out")?;
        let picture = flag(picture, "picture")?;
        let clip = with(recording, "recording", |r| {
            Ok(if picture { r.recording.picture_clip(&r.adapter, ramp_arg(ramp)?)? } else { r.recording.clip(&r.adapter)? })
        })?;
        write_opt(out, register::<byoc_clip>(clip));
        Ok(())
    })
}

/// Maps the clip's estimates through a performer's range (a file saved by
/// `byoc_tracker_range_save` or `byoc range`, for the recording's adapter); `path` NULL
/// clears it. A clip made with a range logs no fine-tuning feedback (its adjustments are
/// of mapped values). A refused file changes nothing.
#[no_mangle]
pub extern "C" fn byoc_recording_set_range(recording: *mut byoc_recording, path: *const c_char) -> byoc_status {
    guard(|| {
        let r = match opt_path_arg(path, "path")? {
            Some(p) => Some(byoc_core::anim::range::Range::load(&p)?),
            None => None,
        };
        with(recording, "recording", |s| Ok(s.recording.set_range(r)?))
    })
}

/// Frames `first` .. `first + count - 1` (0-based, in push order) show the performer with a
/// relaxed face turning their head (left, right, up, down, a tilt; a few seconds): they fit
/// a head-turn calibration taken out of every frame's features, as the adapters' training
/// renders have theirs taken out. `count` 0 clears it. The frames may be pushed later:
/// they are checked when the clip is made, which fails with what is missing when they do
/// not exist or fewer than 8 of them have a face.
#[no_mangle]
pub extern "C" fn byoc_recording_set_head_turns(recording: *mut byoc_recording, first: u32, count: u32) -> byoc_status {
    guard(|| {
        let span = match count {
            0 => None,
            n => Some(first as usize..=(first as usize).saturating_add(n as usize - 1)),
        };
        with(recording, "recording", |s| {
            s.recording.set_head_turns(span);
            Ok(())
        })
    })
}
