//! Tracker exports: frames in, coefficients of the loaded adapter and head pose out.

use crate::adapter::byoc_adapter;
use std::ffi::c_char;

use crate::arguments::*;
use crate::frame::{byoc_frame, frame_from};
use crate::boundary::{byoc_status, guard, guard_void, FfiResult, Failure};
use crate::handles::*;
use byoc_core::face::features::{FEATURE_LEN, NEUTRAL_LEN};
use byoc_core::face::landmarker::NUM_LANDMARKS;
use byoc_core::anim::live::{LiveTracker, LiveOptions, NeutralMode};
use byoc_core::onnx::model::SessionOptions;
use byoc_core::anim::smoothing::Smoothing;
use byoc_core::face::tracker::{Mode, TrackerOptions};

/// The base model plus an adapter, a neutral face and smoothing: live driving.
pub struct byoc_tracker {
    _opaque: [u8; 0],
}
opaque!(byoc_tracker, LiveTracker, "tracker");


pub const BYOC_SMOOTHING_NONE: u32 = 0;
pub const BYOC_SMOOTHING_ONE_EURO: u32 = 1;
pub const BYOC_SMOOTHING_EMA: u32 = 2;

/// Smoothing per channel. One Euro: cutoffs in Hz, beta per unit of speed (defaults
/// 1.0, 0.5, 1.0); EMA: weight of the previous value (the paper's 0.6 and 0.8).
#[repr(C)]
#[derive(Clone, Copy)]
pub struct byoc_smoothing {
    /// `BYOC_SMOOTHING_*`
    pub kind: u32,
    pub min_cutoff: f32,
    pub beta: f32,
    pub d_cutoff: f32,
    pub head_min_cutoff: f32,
    pub head_beta: f32,
    pub ema_expression: f32,
    pub ema_head: f32,
}

pub const BYOC_NEUTRAL_GENERIC: u32 = 0;
pub const BYOC_NEUTRAL_FIRST_FACE: u32 = 1;

/// The most faces a head-turn take keeps (about 20 s at 30 fps; a few seconds do).
pub const BYOC_MAX_HEAD_TURN_FRAMES: usize = 600;
const _: () = assert!(BYOC_MAX_HEAD_TURN_FRAMES == byoc_core::anim::live::MAX_HEAD_TURN_FRAMES);

#[repr(C)]
#[derive(Clone, Copy)]
pub struct byoc_tracker_options {
    /// ONNX Runtime intra-op threads (1-2 on a laptop next to a game engine).
    pub threads: u32,
    /// 1: every frame is an unrelated picture (no tracking between frames).
    pub still: u32,
    pub smoothing: byoc_smoothing,
    /// `BYOC_NEUTRAL_*`
    pub neutral: u32,
}

/// What one frame gave.
#[repr(C)]
#[derive(Clone, Copy, Default)]
pub struct byoc_face {
    pub found: u32,
    /// Face-presence probability.
    pub score: f32,
    /// This frame's head pose in degrees (what the adapter saw).
    pub yaw: f32,
    pub pitch: f32,
    pub roll: f32,
    /// Smoothed head rotation (x, y, z, w); right-handed camera frame. For Unity
    /// negate x and y.
    pub rotation: [f32; 4],
    /// Head position in image pixels (x right, y down) and relative depth.
    pub translation: [f32; 3],
    /// Image pixels per reference unit (one outer inter-ocular distance).
    pub scale: f32,
    /// How many coefficients were written (the adapter's outputs; 0 without one).
    pub coefficient_count: u32,
}

pub(crate) fn smoothing_from(s: &byoc_smoothing) -> FfiResult<Smoothing> {
    let k = match s.kind {
        BYOC_SMOOTHING_NONE => Smoothing::None,
        BYOC_SMOOTHING_ONE_EURO => Smoothing::OneEuro { min_cutoff: s.min_cutoff, beta: s.beta, d_cutoff: s.d_cutoff, head_min_cutoff: s.head_min_cutoff, head_beta: s.head_beta },
        BYOC_SMOOTHING_EMA => Smoothing::Ema { expression: s.ema_expression, head: s.ema_head },
        k => return Err(Failure::invalid(format!("unknown smoothing kind {k}"))),
    };
    k.validate()?;
    Ok(k)
}

pub(crate) fn smoothing_default(kind: u32) -> byoc_smoothing {
    let d = byoc_core::anim::smoothing::ONE_EURO_MIN_CUTOFF;
    byoc_smoothing {
        kind,
        min_cutoff: d,
        beta: byoc_core::anim::smoothing::ONE_EURO_BETA,
        d_cutoff: byoc_core::anim::smoothing::ONE_EURO_D_CUTOFF,
        head_min_cutoff: d,
        head_beta: byoc_core::anim::smoothing::ONE_EURO_BETA,
        ema_expression: byoc_core::anim::smoothing::EMA_EXPRESSION,
        ema_head: byoc_core::anim::smoothing::EMA_HEAD,
    }
}


/// Defaults: 1 thread, video mode, One Euro smoothing, generic neutral.
#[no_mangle]
pub extern "C" fn byoc_tracker_options_default(out: *mut byoc_tracker_options) -> byoc_status {
    guard(|| {
        let out = out_ptr(out, "out")?;
        write_opt(out, byoc_tracker_options { threads: 1, still: 0, smoothing: smoothing_default(BYOC_SMOOTHING_ONE_EURO), neutral: BYOC_NEUTRAL_GENERIC });
        Ok(())
    })
}

/// Opens the base model. `models_dir`: the folder with `models/` and `lib/` (NULL: the
/// documented search, `BYOC_HOME` first); `ort_library`: an explicit ONNX Runtime
/// library (NULL: next to this library, then the models folder's `lib/`);
/// `options`: NULL for the defaults.
#[no_mangle]
pub extern "C" fn byoc_tracker_new(models_dir: *const c_char, ort_library: *const c_char, options: *const byoc_tracker_options, out: *mut *mut byoc_tracker) -> byoc_status {
    guard(|| {
        let out = out_ptr(out, "out")?;
        let home = opt_path_arg(models_dir, "models_dir")?;
        let ort = opt_path_arg(ort_library, "ort_library")?;
        let o = if options.is_null() {
            let mut o = std::mem::MaybeUninit::uninit();
            byoc_tracker_options_default(o.as_mut_ptr());
            // SAFETY: just written.
            unsafe { o.assume_init() }
        } else {
            // SAFETY: non-NULL; the caller promises a valid struct.
            unsafe { *options }
        };
        if o.threads == 0 || o.threads > 64 {
            return Err(Failure::invalid(format!("threads must be 1..=64, got {}", o.threads)));
        }
        let neutral = match o.neutral {
            BYOC_NEUTRAL_GENERIC => NeutralMode::Generic,
            BYOC_NEUTRAL_FIRST_FACE => NeutralMode::FirstFace,
            k => return Err(Failure::invalid(format!("unknown neutral mode {k}"))),
        };
        let options = LiveOptions {
            tracker: TrackerOptions {
                mode: if flag(o.still, "still")? { Mode::Still } else { Mode::Video },
                session: SessionOptions { intra_threads: o.threads as usize, spinning: false },
                ort_library: ort,
                ..Default::default()
            },
            smoothing: smoothing_from(&o.smoothing)?,
            neutral,
        };
        let live = LiveTracker::open(home.as_deref(), options)?;
        write_opt(out, register::<byoc_tracker>(live));
        Ok(())
    })
}

#[no_mangle]
pub extern "C" fn byoc_tracker_free(tracker: *mut byoc_tracker) {
    guard_void(|| release(tracker))
}

/// Loads (a copy of) `adapter` into the tracker, replacing the previous one; NULL
/// unloads. The tracker keeps its state; smoothing restarts.
#[no_mangle]
pub extern "C" fn byoc_tracker_set_adapter(tracker: *mut byoc_tracker, adapter: *const byoc_adapter) -> byoc_status {
    guard(|| {
        let a = if adapter.is_null() { None } else { Some(with(adapter, "adapter", |a| Ok(a.clone()))?) };
        with(tracker, "tracker", |t| Ok(t.set_adapter(a)?))
    })
}

/// How many coefficients `process` writes (the loaded adapter's outputs).
#[no_mangle]
pub extern "C" fn byoc_tracker_output_count(tracker: *const byoc_tracker, out: *mut usize) -> byoc_status {
    guard(|| {
        let out = out_ptr(out, "out")?;
        with(tracker, "tracker", |t| {
            write_opt(out, t.outputs());
            Ok(())
        })
    })
}

/// Processes one frame taken at `time` seconds (must not go backwards). `face` gets
/// the result; when a face is found, `coefficients` (at least the output count) gets
/// the adapter's coefficients, and `landmarks` (468 × xyz image pixels) and `features`
/// (`BYOC_FEATURE_LEN` values) are filled when not NULL. Buffers are checked before any work and
/// left untouched when no face is found.
#[no_mangle]
pub extern "C" fn byoc_tracker_process(
    tracker: *mut byoc_tracker,
    frame: *const byoc_frame,
    time: f64,
    face: *mut byoc_face,
    coefficients: *mut f32,
    coefficients_len: usize,
    landmarks: *mut f32,
    landmarks_len: usize,
    features: *mut f32,
    features_len: usize,
) -> byoc_status {
    guard(|| {
        let face_out = out_ptr(face, "face")?;
        let frame = frame_from(frame)?;
        with(tracker, "tracker", |t| {
            let coefs = slice_out(coefficients, coefficients_len, t.outputs(), "coefficients")?;
            let lms = if landmarks.is_null() { None } else { Some(slice_out(landmarks, landmarks_len, NUM_LANDMARKS * 3, "landmarks")?) };
            let feats = if features.is_null() { None } else { Some(slice_out(features, features_len, FEATURE_LEN, "features")?) };
            let result = t.process(&frame, time)?;
            let mut r = byoc_face::default();
            if let Some(f) = result {
                coefs.copy_from_slice(&f.coefficients);
                if let Some(l) = lms {
                    for (dst, p) in l.chunks_mut(3).zip(&f.landmarks) {
                        dst.copy_from_slice(&p.to_array());
                    }
                }
                if let Some(x) = feats {
                    x.copy_from_slice(&f.features);
                }
                r = byoc_face {
                    found: 1,
                    score: f.score,
                    yaw: f.pose.yaw,
                    pitch: f.pose.pitch,
                    roll: f.pose.roll,
                    rotation: f.rotation.to_array(),
                    translation: f.pose.translation,
                    scale: f.pose.scale,
                    coefficient_count: f.coefficients.len() as u32,
                };
            }
            write_opt(face_out, r);
            Ok(())
        })
    })
}

/// Makes the last face seen the neutral (ask the user to relax first).
#[no_mangle]
pub extern "C" fn byoc_tracker_calibrate(tracker: *mut byoc_tracker) -> byoc_status {
    guard(|| with(tracker, "tracker", |t| Ok(t.calibrate_now()?)))
}

/// Back to the generic (or first-face) neutral and fresh tracking, for a new clip.
#[no_mangle]
pub extern "C" fn byoc_tracker_reset(tracker: *mut byoc_tracker) -> byoc_status {
    guard(|| {
        with(tracker, "tracker", |t| {
            t.reset();
            Ok(())
        })
    })
}

/// Copies the neutral face (`BYOC_NEUTRAL_LEN` values: its 468 points, then its 52
/// blendshape scores) to persist it; `calibrated` (may be NULL)
/// gets 1 when it came from the user's face.
#[no_mangle]
pub extern "C" fn byoc_tracker_get_neutral(tracker: *const byoc_tracker, out: *mut f32, len: usize, calibrated: *mut u32) -> byoc_status {
    guard(|| {
        with(tracker, "tracker", |t| {
            let o = slice_out(out, len, NEUTRAL_LEN, "out")?;
            o.copy_from_slice(&t.neutral().to_values());
            write_opt(calibrated, t.is_calibrated() as u32);
            Ok(())
        })
    })
}

/// Restores a neutral saved with `byoc_tracker_get_neutral`: `BYOC_NEUTRAL_LEN` finite
/// values within ±1000 (a face is about 2 units wide).
#[no_mangle]
pub extern "C" fn byoc_tracker_set_neutral(tracker: *mut byoc_tracker, neutral: *const f32, len: usize) -> byoc_status {
    guard(|| {
        with(tracker, "tracker", |t| {
            if len != NEUTRAL_LEN {
                return Err(Failure::invalid(format!("a neutral face has {NEUTRAL_LEN} values, got {len}")));
            }
            let v = slice_in(neutral, len, "neutral")?;
            Ok(t.set_neutral(v)?)
        })
    })
}

/// How many named expressions a calibration take can have (`byoc_range_expression`).
#[no_mangle]
pub extern "C" fn byoc_range_expression_count() -> usize {
    byoc_core::anim::range::EXPRESSIONS.len()
}

/// Copies expression `index`'s name (what `byoc_tracker_range_capture` takes) and the
/// prompt to show the performer (UTF-8, NUL-terminated). `*_needed` (may be NULL) get the
/// sizes they take; a NULL buffer of length 0 is skipped, so a host can read one of the
/// two, or ask for both sizes.
#[no_mangle]
pub extern "C" fn byoc_range_expression(
    index: usize,
    name: *mut c_char,
    name_len: usize,
    name_needed: *mut usize,
    prompt: *mut c_char,
    prompt_len: usize,
    prompt_needed: *mut usize,
) -> byoc_status {
    guard(|| {
        let all = byoc_core::anim::range::EXPRESSIONS;
        let e = all.get(index).ok_or_else(|| Failure::invalid(format!("expression {index} is out of range ({} expressions)", all.len())))?;
        write_opt(name_needed, e.name.len() + 1);
        write_opt(prompt_needed, e.prompt.len() + 1);
        for (text, buf, len, needed) in [(e.name, name, name_len, name_needed), (e.prompt, prompt, prompt_len, prompt_needed)] {
            if !(buf.is_null() && len == 0) {
                write_string(text, buf, len, needed)?;
            }
        }
        Ok(())
    })
}

/// Starts a calibration take of the performer's range for the loaded adapter (dropping
/// one in progress). Then, for frames of the relaxed face and of named expressions,
/// process the frame and call `byoc_tracker_range_capture`; end with
/// `byoc_tracker_range_finish`.
#[no_mangle]
pub extern "C" fn byoc_tracker_range_begin(tracker: *mut byoc_tracker) -> byoc_status {
    guard(|| with(tracker, "tracker", |t| Ok(t.begin_range()?)))
}

/// Adds the last frame processed (with a face, since the adapter and the neutral were set)
/// to the take: `expression` NULL for the relaxed face (the neutral), else a name of `byoc_range_expression` made at `weight` in (0, 1] (1: as
/// far as the performer can; ignored for the neutral).
#[no_mangle]
pub extern "C" fn byoc_tracker_range_capture(tracker: *mut byoc_tracker, expression: *const c_char, weight: f32) -> byoc_status {
    guard(|| {
        let e = if expression.is_null() { None } else { Some(string_arg(expression, "expression")?) };
        with(tracker, "tracker", |t| Ok(t.capture_range(e.as_deref(), weight)?))
    })
}

/// Ends the take (it needs at least one neutral frame) and maps every coefficient through
/// the range from the next frame on; `unread` (may be NULL) gets how many of the
/// blendshapes the take's expressions name barely moved (their gain is left as it was).
/// On failure the take is kept.
#[no_mangle]
pub extern "C" fn byoc_tracker_range_finish(tracker: *mut byoc_tracker, unread: *mut u32) -> byoc_status {
    guard(|| {
        with(tracker, "tracker", |t| {
            let (_, readings) = t.finish_range()?;
            write_opt(unread, readings.iter().filter(|r| !r.read).count() as u32);
            Ok(())
        })
    })
}

/// Saves the tracker's range as JSON, atomically (`byoc range` and `byoc animate --range`
/// read the same file).
#[no_mangle]
pub extern "C" fn byoc_tracker_range_save(tracker: *const byoc_tracker, path: *const c_char) -> byoc_status {
    guard(|| {
        let p = path_arg(path, "path")?;
        with(tracker, "tracker", |t| {
            let r = t.range().ok_or_else(|| Failure::invalid("the tracker has no range: calibrate one or load one first"))?;
            Ok(r.save(&p)?)
        })
    })
}

/// Loads a range saved before (it must be for the loaded adapter's blendshapes); `path`
/// NULL clears it (coefficients as the adapter gives them). A refused file changes
/// nothing.
#[no_mangle]
pub extern "C" fn byoc_tracker_range_load(tracker: *mut byoc_tracker, path: *const c_char) -> byoc_status {
    guard(|| {
        let r = match opt_path_arg(path, "path")? {
            Some(p) => Some(byoc_core::anim::range::Range::load(&p)?),
            None => None,
        };
        with(tracker, "tracker", |t| Ok(t.set_range(r)?))
    })
}

/// `active` gets 1 when coefficients go through a range, `taking` 1 while a calibration
/// take is in progress (either may be NULL).
#[no_mangle]
pub extern "C" fn byoc_tracker_range_state(tracker: *const byoc_tracker, active: *mut u32, taking: *mut u32) -> byoc_status {
    guard(|| {
        with(tracker, "tracker", |t| {
            write_opt(active, t.range().is_some() as u32);
            write_opt(taking, t.is_taking_range() as u32);
            Ok(())
        })
    })
}

/// Starts a head-turn take (dropping one in progress): from the next frame on, every face
/// `byoc_tracker_process` finds is kept while the performer holds a relaxed face and turns
/// their head (left and right, up and down, a tilt) for a few seconds; end with
/// `byoc_tracker_head_turns_finish`. Frames are read as before until then. What
/// `byoc_recording_set_head_turns` does for a recording.
#[no_mangle]
pub extern "C" fn byoc_tracker_head_turns_begin(tracker: *mut byoc_tracker) -> byoc_status {
    guard(|| {
        with(tracker, "tracker", |t| {
            t.begin_head_turns();
            Ok(())
        })
    })
}

/// Ends the take: its faces fit the head-turn calibration, taken out of every frame's
/// features from the next frame on (and moved along when the neutral changes). `frames` (may
/// be NULL) gets how many faces it was fitted from; `spread` (NULL, or 3 values) the
/// spread (standard deviation, degrees) of yaw, pitch and roll over them: an axis turned
/// by less than about a degree is left uncorrected. It needs at least 8 faces; a refused
/// take is kept, and so is the calibration in use.
#[no_mangle]
pub extern "C" fn byoc_tracker_head_turns_finish(tracker: *mut byoc_tracker, frames: *mut u32, spread: *mut f32, spread_len: usize) -> byoc_status {
    guard(|| {
        let spread = if spread.is_null() { None } else { Some(slice_out(spread, spread_len, 3, "spread")?) };
        with(tracker, "tracker", |t| {
            let c = t.finish_head_turns()?;
            write_opt(frames, c.frames() as u32);
            if let Some(s) = spread {
                s.copy_from_slice(&c.spread());
            }
            Ok(())
        })
    })
}

/// Drops the head-turn calibration and a take in progress.
#[no_mangle]
pub extern "C" fn byoc_tracker_head_turns_clear(tracker: *mut byoc_tracker) -> byoc_status {
    guard(|| {
        with(tracker, "tracker", |t| {
            t.clear_head_turns();
            Ok(())
        })
    })
}

/// Saves the head-turn calibration in use as JSON, atomically. It keeps the performer's face
/// at rest itself, not against the neutral, so it loads against whichever neutral is in use
/// then.
#[no_mangle]
pub extern "C" fn byoc_tracker_head_turns_save(tracker: *const byoc_tracker, path: *const c_char) -> byoc_status {
    guard(|| {
        let p = path_arg(path, "path")?;
        with(tracker, "tracker", |t| Ok(t.save_head_turns(&p)?))
    })
}

/// Uses a head-turn calibration saved before; `path` NULL clears it (as
/// `byoc_tracker_head_turns_clear`). A refused file (damaged, of another feature layout)
/// changes nothing.
#[no_mangle]
pub extern "C" fn byoc_tracker_head_turns_load(tracker: *mut byoc_tracker, path: *const c_char) -> byoc_status {
    guard(|| {
        let p = opt_path_arg(path, "path")?;
        with(tracker, "tracker", |t| match &p {
            Some(p) => Ok(t.load_head_turns(p)?),
            None => {
                t.clear_head_turns();
                Ok(())
            }
        })
    })
}

/// `active` gets 1 when a head-turn calibration is in use, `taking` 1 while a take is in
/// progress, `frames` how many faces that take holds so far (0 without one; it stops
/// growing at `BYOC_MAX_HEAD_TURN_FRAMES`). Any may be NULL.
#[no_mangle]
pub extern "C" fn byoc_tracker_head_turns_state(tracker: *const byoc_tracker, active: *mut u32, taking: *mut u32, frames: *mut u32) -> byoc_status {
    guard(|| {
        with(tracker, "tracker", |t| {
            write_opt(active, t.head_turns().is_some() as u32);
            write_opt(taking, t.head_turn_take_frames().is_some() as u32);
            write_opt(frames, t.head_turn_take_frames().unwrap_or(0) as u32);
            Ok(())
        })
    })
}
