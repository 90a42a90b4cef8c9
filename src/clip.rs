//! Clip exports: frames of a video or a picture, keyframes, interpolation, the user's
//! adjustments and preference, the feedback log, and the exports.

use std::path::Path;

use glam::Quat;

use crate::adapter::byoc_adapter;
use crate::tracker::{byoc_face, byoc_smoothing, smoothing_default, smoothing_from, BYOC_SMOOTHING_NONE};
use std::ffi::c_char;

use crate::arguments::*;
use crate::boundary::{byoc_status, guard, guard_void, FfiResult, Failure};
use crate::handles::*;
use crate::BYOC_FEATURE_LEN;
use byoc_core::synth::character;
use byoc_core::anim::clip::{Clip, ClipSettings, Easing, Estimate, Interpolation, Ramp};
use byoc_core::anim::export;
use byoc_core::anim::feedback::FeedbackLog;

/// An editable clip: frames, keyframes, adjustments, preference.
pub struct byoc_clip {
    _opaque: [u8; 0],
}
opaque!(byoc_clip, Clip, "clip");
/// An append-only, fsynced log of the user's adjustments.
pub struct byoc_feedback {
    _opaque: [u8; 0],
}
opaque!(byoc_feedback, FeedbackLog, "feedback log");

pub const BYOC_INTERP_LINEAR: u32 = 0;
pub const BYOC_INTERP_STEP: u32 = 1;
pub const BYOC_INTERP_CATMULL_ROM: u32 = 2;

/// The most frames `byoc_clip_new_from_image` makes: `(rise + hold + fall) * fps + 1`
/// must not exceed it (100 s at 1000 fps, 55 min at 30 fps).
pub const BYOC_MAX_PICTURE_FRAMES: usize = 100_000;
const _: () = assert!(BYOC_MAX_PICTURE_FRAMES == byoc_core::anim::clip::MAX_PICTURE_FRAMES);

pub const BYOC_EASING_LINEAR: u32 = 0;
pub const BYOC_EASING_SMOOTH: u32 = 1;

#[repr(C)]
#[derive(Clone, Copy)]
pub struct byoc_clip_options {
    /// A keyframe every `key_every` frames (5), plus the first, the last and the user's.
    pub key_every: u32,
    /// `BYOC_INTERP_*`
    pub interpolation: u32,
    pub smoothing: byoc_smoothing,
}

/// A picture as a clip: 0 -> peak over `rise` s, held `hold` s, back over `fall` s.
#[repr(C)]
#[derive(Clone, Copy)]
pub struct byoc_ramp {
    pub rise: f64,
    pub hold: f64,
    pub fall: f64,
    /// `BYOC_EASING_*`
    pub easing: u32,
    pub fps: f64,
}

/// One row of the frame diagram.
#[repr(C)]
#[derive(Clone, Copy, Default)]
pub struct byoc_diagram_row {
    /// Mean final coefficient of the frame.
    pub mean: f32,
    pub key: u32,
    pub adjusted: u32,
}

fn interpolation(v: u32) -> FfiResult<Interpolation> {
    match v {
        BYOC_INTERP_LINEAR => Ok(Interpolation::Linear),
        BYOC_INTERP_STEP => Ok(Interpolation::Step),
        BYOC_INTERP_CATMULL_ROM => Ok(Interpolation::CatmullRom),
        k => Err(Failure::invalid(format!("unknown interpolation {k}"))),
    }
}

pub(crate) fn settings(options: *const byoc_clip_options) -> FfiResult<ClipSettings> {
    if options.is_null() {
        return Ok(ClipSettings::default());
    }
    // SAFETY: non-NULL; the caller promises a valid struct.
    let o = unsafe { *options };
    Ok(ClipSettings { key_every: o.key_every as usize, interpolation: interpolation(o.interpolation)?, smoothing: smoothing_from(&o.smoothing)? })
}

/// One frame's result from the caller's buffers, for a clip of `outputs` blendshapes. The
/// lengths are checked before a buffer is read (a lying length never reaches memory).
fn estimate(face: *const byoc_face, coefficients: *const f32, count: usize, features: *const f32, features_len: usize, outputs: usize) -> FfiResult<Option<Estimate>> {
    if face.is_null() {
        return Ok(None);
    }
    // SAFETY: non-NULL; the caller promises a valid struct.
    let f = unsafe { *face };
    if !flag(f.found, "face.found")? {
        return Ok(None);
    }
    if count != outputs {
        return Err(Failure::invalid(format!("{count} coefficients for a clip of {outputs} blendshapes")));
    }
    if features_len != 0 && features_len != BYOC_FEATURE_LEN {
        return Err(Failure::invalid(format!("{features_len} features: give BYOC_FEATURE_LEN ({BYOC_FEATURE_LEN}) or none")));
    }
    let coefficients = slice_in(coefficients, count, "coefficients")?.to_vec();
    let feats = slice_in(features, features_len, "features")?;
    let pose = [f.yaw, f.pitch, f.roll];
    Ok(Some(Estimate {
        coefficients,
        rotation: Quat::from_array(f.rotation),
        features: if feats.is_empty() { None } else { Some((feats.to_vec(), pose)) },
    }))
}

/// A caller's ramp (NULL: the default).
pub(crate) fn ramp_arg(ramp: *const byoc_ramp) -> FfiResult<Ramp> {
    if ramp.is_null() {
        return Ok(Ramp::default());
    }
    // SAFETY: non-NULL; the caller promises a valid struct.
    let r = unsafe { *ramp };
    let easing = match r.easing {
        BYOC_EASING_LINEAR => Easing::Linear,
        BYOC_EASING_SMOOTH => Easing::Smooth,
        k => return Err(Failure::invalid(format!("unknown easing {k}"))),
    };
    Ok(Ramp { rise: r.rise, hold: r.hold, fall: r.fall, easing, fps: r.fps })
}

fn names_of(adapter: *const byoc_adapter) -> FfiResult<Vec<String>> {
    with(adapter, "adapter", |a| Ok(a.meta.topology.clone()))
}

#[no_mangle]
pub extern "C" fn byoc_clip_options_default(out: *mut byoc_clip_options) -> byoc_status {
    guard(|| {
        let out = out_ptr(out, "out")?;
        write_opt(out, byoc_clip_options { key_every: byoc_core::anim::clip::DEFAULT_KEY_EVERY as u32, interpolation: BYOC_INTERP_LINEAR, smoothing: smoothing_default(BYOC_SMOOTHING_NONE) });
        Ok(())
    })
}

#[no_mangle]
pub extern "C" fn byoc_ramp_default(out: *mut byoc_ramp) -> byoc_status {
    guard(|| {
        let out = out_ptr(out, "out")?;
        let r = Ramp::default();
        write_opt(out, byoc_ramp { rise: r.rise, hold: r.hold, fall: r.fall, easing: BYOC_EASING_SMOOTH, fps: r.fps });
        Ok(())
    })
}

/// An empty clip for the adapter's blendshapes; `options` NULL for the defaults.
#[no_mangle]
pub extern "C" fn byoc_clip_new(adapter: *const byoc_adapter, options: *const byoc_clip_options, out: *mut *mut byoc_clip) -> byoc_status {
    guard(|| {
        let out = out_ptr(out, "out")?;
        let clip = Clip::new(names_of(adapter)?, settings(options)?)?;
        write_opt(out, register::<byoc_clip>(clip));
        Ok(())
    })
}

/// A clip from one picture's result (`face`, its `count` = the adapter's outputs
/// coefficients and, optionally, its `BYOC_FEATURE_LEN` features for feedback), shaped
/// by `ramp` (NULL: the default; at most `BYOC_MAX_PICTURE_FRAMES` frames). The ramp is
/// the clip's smoothing: `options->smoothing` is not applied (and the clip says none).
#[no_mangle]
pub extern "C" fn byoc_clip_new_from_image(
    adapter: *const byoc_adapter,
    options: *const byoc_clip_options,
    face: *const byoc_face,
    coefficients: *const f32,
    count: usize,
    features: *const f32,
    features_len: usize,
    ramp: *const byoc_ramp,
    out: *mut *mut byoc_clip,
) -> byoc_status {
    guard(|| {
        let out = out_ptr(out, "out")?;
        let names = names_of(adapter)?;
        let e = estimate(face, coefficients, count, features, features_len, names.len())?.ok_or_else(|| Failure::invalid("the picture's result has no face"))?;
        let clip = Clip::from_image(names, settings(options)?, &e, ramp_arg(ramp)?)?;
        write_opt(out, register::<byoc_clip>(clip));
        Ok(())
    })
}

#[no_mangle]
pub extern "C" fn byoc_clip_free(clip: *mut byoc_clip) {
    guard_void(|| release(clip))
}

/// Appends a frame at `time` seconds (increasing). `face` NULL or not found: the frame
/// holds the last estimate. `count` must be the clip's blendshape count. `features`
/// (NULL / 0, or `BYOC_FEATURE_LEN` values) let adjustments on this frame become
/// feedback samples.
#[no_mangle]
pub extern "C" fn byoc_clip_push(clip: *mut byoc_clip, time: f64, face: *const byoc_face, coefficients: *const f32, count: usize, features: *const f32, features_len: usize) -> byoc_status {
    guard(|| {
        with(clip, "clip", |c| {
            let e = estimate(face, coefficients, count, features, features_len, c.names().len())?;
            c.push(time, e.as_ref())?;
            Ok(())
        })
    })
}

#[no_mangle]
pub extern "C" fn byoc_clip_frame_count(clip: *const byoc_clip, out: *mut usize) -> byoc_status {
    guard(|| {
        let out = out_ptr(out, "out")?;
        with(clip, "clip", |c| {
            write_opt(out, c.len());
            Ok(())
        })
    })
}

#[no_mangle]
pub extern "C" fn byoc_clip_blendshape_count(clip: *const byoc_clip, out: *mut usize) -> byoc_status {
    guard(|| {
        let out = out_ptr(out, "out")?;
        with(clip, "clip", |c| {
            write_opt(out, c.names().len());
            Ok(())
        })
    })
}

#[no_mangle]
pub extern "C" fn byoc_clip_name(clip: *const byoc_clip, index: usize, buf: *mut c_char, len: usize, needed: *mut usize) -> byoc_status {
    guard(|| {
        with(clip, "clip", |c| {
            let n = c.names().get(index).ok_or_else(|| Failure::invalid(format!("blendshape {index} is out of range ({})", c.names().len())))?;
            write_string(n, buf, len, needed)
        })
    })
}

/// Index of a blendshape by name: exact, else case/separator-insensitive.
#[no_mangle]
pub extern "C" fn byoc_clip_blendshape_index(clip: *const byoc_clip, name: *const c_char, out: *mut usize) -> byoc_status {
    guard(|| {
        let out = out_ptr(out, "out")?;
        let name = string_arg(name, "name")?;
        with(clip, "clip", |c| {
            let names = c.names();
            let n = byoc_core::anim::binding::normalize(&name);
            let i = names
                .iter()
                .position(|x| *x == name)
                .or_else(|| names.iter().position(|x| byoc_core::anim::binding::normalize(x) == n))
                .ok_or_else(|| Failure::invalid(format!("no blendshape named {name:?}")))?;
            write_opt(out, i);
            Ok(())
        })
    })
}

/// Time of frame `index`, duration and mean frame rate (any may be NULL).
#[no_mangle]
pub extern "C" fn byoc_clip_timing(clip: *const byoc_clip, index: usize, time: *mut f64, duration: *mut f64, fps: *mut f64) -> byoc_status {
    guard(|| {
        with(clip, "clip", |c| {
            let t = c.time(index)?;
            write_opt(time, t);
            write_opt(duration, c.duration());
            write_opt(fps, c.fps());
            Ok(())
        })
    })
}

/// Writes coefficients and (when asked) the rotation. Every output is checked before
/// anything is written: a refused call leaves all of them as they were.
fn write_values(v: &[f32], q: Quat, out: *mut f32, len: usize, rotation: *mut f32) -> FfiResult {
    if !rotation.is_null() {
        check_slice(rotation, 4, "rotation")?;
    }
    slice_out(out, len, v.len(), "coefficients")?.copy_from_slice(v);
    if !rotation.is_null() {
        slice_out(rotation, 4, 4, "rotation")?.copy_from_slice(&q.to_array());
    }
    Ok(())
}

/// Final coefficients and head rotation (x, y, z, w; may be NULL) at `time` seconds.
#[no_mangle]
pub extern "C" fn byoc_clip_evaluate(clip: *const byoc_clip, time: f64, coefficients: *mut f32, len: usize, rotation: *mut f32) -> byoc_status {
    guard(|| {
        with(clip, "clip", |c| {
            let (v, q) = c.evaluate(time)?;
            write_values(&v, q, coefficients, len, rotation)
        })
    })
}

/// Final coefficients and head rotation of frame `index`.
#[no_mangle]
pub extern "C" fn byoc_clip_frame_values(clip: *const byoc_clip, index: usize, coefficients: *mut f32, len: usize, rotation: *mut f32) -> byoc_status {
    guard(|| {
        with(clip, "clip", |c| {
            let (v, q) = c.frame_values(index)?;
            write_values(&v, q, coefficients, len, rotation)
        })
    })
}

/// The automatic (smoothed) estimate of frame `index`.
#[no_mangle]
pub extern "C" fn byoc_clip_auto_values(clip: *const byoc_clip, index: usize, coefficients: *mut f32, len: usize) -> byoc_status {
    guard(|| {
        with(clip, "clip", |c| {
            let v = c.auto(index)?;
            slice_out(coefficients, len, v.len(), "coefficients")?.copy_from_slice(v);
            Ok(())
        })
    })
}

#[no_mangle]
pub extern "C" fn byoc_clip_set_interpolation(clip: *mut byoc_clip, interp: u32) -> byoc_status {
    guard(|| {
        let i = interpolation(interp)?;
        with(clip, "clip", |c| {
            c.set_interpolation(i);
            Ok(())
        })
    })
}

#[no_mangle]
pub extern "C" fn byoc_clip_set_key_every(clip: *mut byoc_clip, key_every: u32) -> byoc_status {
    guard(|| with(clip, "clip", |c| Ok(c.set_key_every(key_every as usize)?)))
}

/// Re-smooths every frame's automatic estimate with new settings.
#[no_mangle]
pub extern "C" fn byoc_clip_set_smoothing(clip: *mut byoc_clip, smoothing: *const byoc_smoothing) -> byoc_status {
    guard(|| {
        let s = out_ptr(smoothing as *mut byoc_smoothing, "smoothing")?;
        // SAFETY: non-NULL; the caller promises a valid struct.
        let s = smoothing_from(unsafe { &*s })?;
        with(clip, "clip", |c| Ok(c.set_smoothing(s)?))
    })
}

#[no_mangle]
pub extern "C" fn byoc_clip_add_key(clip: *mut byoc_clip, frame: usize) -> byoc_status {
    guard(|| with(clip, "clip", |c| Ok(c.add_key(frame)?)))
}

#[no_mangle]
pub extern "C" fn byoc_clip_remove_key(clip: *mut byoc_clip, frame: usize) -> byoc_status {
    guard(|| with(clip, "clip", |c| Ok(c.remove_key(frame)?)))
}

/// Sets blendshape `blendshape` of frame `frame` to `value` (in [0, 1]); the frame
/// becomes a keyframe. With a feedback log (may be NULL) and known features, the
/// frame's features and adjusted coefficients are appended to it (fsynced) before this
/// returns; `logged` (may be NULL) gets 1 then. If the log write fails, the clip is
/// left as it was.
#[no_mangle]
pub extern "C" fn byoc_clip_adjust(clip: *mut byoc_clip, frame: usize, blendshape: usize, value: f32, log: *mut byoc_feedback, logged: *mut u32) -> byoc_status {
    guard(|| {
        if !log.is_null() {
            check_handle(log, "log")?;
        }
        with(clip, "clip", |c| {
            let wrote = if log.is_null() { byoc_core::anim::feedback::adjust_logged(c, frame, blendshape, value, None)? } else { with(log, "log", |l| Ok(byoc_core::anim::feedback::adjust_logged(c, frame, blendshape, value, Some(l))?))? };
            write_opt(logged, wrote as u32);
            Ok(())
        })
    })
}

/// Reverts the last adjustment; `undone` (may be NULL) gets 0 when there was none.
/// With the feedback log it went to (may be NULL), its sample is retracted there too.
#[no_mangle]
pub extern "C" fn byoc_clip_undo(clip: *mut byoc_clip, log: *mut byoc_feedback, undone: *mut u32) -> byoc_status {
    guard(|| {
        if !log.is_null() {
            check_handle(log, "log")?;
        }
        with(clip, "clip", |c| {
            let u = if log.is_null() { byoc_core::anim::feedback::undo_logged(c, None)? } else { with(log, "log", |l| Ok(byoc_core::anim::feedback::undo_logged(c, Some(l))?))? };
            write_opt(undone, u as u32);
            Ok(())
        })
    })
}

/// The preference: mean adjustment delta per blendshape (0 where never adjusted).
#[no_mangle]
pub extern "C" fn byoc_clip_preference(clip: *const byoc_clip, out: *mut f32, len: usize) -> byoc_status {
    guard(|| {
        with(clip, "clip", |c| {
            let p = c.preference();
            slice_out(out, len, p.len(), "out")?.copy_from_slice(&p);
            Ok(())
        })
    })
}

/// Adds the preference to every frame (clamped to [0, 1]); adjusted values stay.
#[no_mangle]
pub extern "C" fn byoc_clip_apply_preference(clip: *mut byoc_clip) -> byoc_status {
    guard(|| {
        with(clip, "clip", |c| {
            c.apply_preference();
            Ok(())
        })
    })
}

#[no_mangle]
pub extern "C" fn byoc_clip_clear_preference(clip: *mut byoc_clip) -> byoc_status {
    guard(|| {
        with(clip, "clip", |c| {
            c.clear_preference();
            Ok(())
        })
    })
}

/// The frame diagram: one row per frame (`rows` holds at least the frame count).
#[no_mangle]
pub extern "C" fn byoc_clip_diagram(clip: *const byoc_clip, rows: *mut byoc_diagram_row, len: usize) -> byoc_status {
    guard(|| {
        with(clip, "clip", |c| {
            let d = c.diagram()?;
            let o = slice_out(rows, len, d.len(), "rows")?;
            for (dst, r) in o.iter_mut().zip(d) {
                *dst = byoc_diagram_row { mean: r.mean, key: r.key as u32, adjusted: r.adjusted as u32 };
            }
            Ok(())
        })
    })
}

// ---- files ----------------------------------------------------------------------------------

/// JSON results (re-importable with `byoc_clip_import_json`), written atomically.
#[no_mangle]
pub extern "C" fn byoc_clip_export_json(clip: *const byoc_clip, path: *const c_char) -> byoc_status {
    guard(|| {
        let p = path_arg(path, "path")?;
        with(clip, "clip", |c| Ok(export::write_results(c, &p)?))
    })
}

#[no_mangle]
pub extern "C" fn byoc_clip_import_json(path: *const c_char, out: *mut *mut byoc_clip) -> byoc_status {
    guard(|| {
        let out = out_ptr(out, "out")?;
        let clip = export::read_results(&path_arg(path, "path")?)?;
        write_opt(out, register::<byoc_clip>(clip));
        Ok(())
    })
}

/// Live Link Face CSV (ARKit-named clips only).
#[no_mangle]
pub extern "C" fn byoc_clip_export_live_link(clip: *const byoc_clip, path: *const c_char) -> byoc_status {
    guard(|| {
        let p = path_arg(path, "path")?;
        with(clip, "clip", |c| Ok(export::write_live_link_csv(c, &p)?))
    })
}

/// A copy of the character's `.glb` at `out_path` with the clip as a glTF animation.
#[no_mangle]
pub extern "C" fn byoc_clip_export_glb(clip: *const byoc_clip, character_glb: *const c_char, out_path: *const c_char) -> byoc_status {
    guard(|| {
        let src = path_arg(character_glb, "character_glb")?;
        let dst = path_arg(out_path, "out_path")?;
        if same_file(&src, &dst) {
            return Err(Failure::invalid("out_path must differ from the character's file (the export is a copy)"));
        }
        let ch = character::load(&src, None)?;
        with(clip, "clip", |c| {
            export::animated_glb(&src, &ch, c, &dst)?;
            Ok(())
        })
    })
}

fn same_file(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => a == b,
    }
}

/// Opens (or creates) a feedback log for the clip's blendshapes.
#[no_mangle]
pub extern "C" fn byoc_feedback_open(path: *const c_char, clip: *const byoc_clip, out: *mut *mut byoc_feedback) -> byoc_status {
    guard(|| {
        let out = out_ptr(out, "out")?;
        let p = path_arg(path, "path")?;
        let names = with(clip, "clip", |c| Ok(c.names().to_vec()))?;
        let log = FeedbackLog::open(&p, &names)?;
        write_opt(out, register::<byoc_feedback>(log));
        Ok(())
    })
}

#[no_mangle]
pub extern "C" fn byoc_feedback_free(log: *mut byoc_feedback) {
    guard_void(|| release(log))
}
