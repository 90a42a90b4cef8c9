//! Every export is NULL-safe and panic-safe, and bad values give a status, never a
//! crash: NULL pointers, NaN and infinities, out-of-range indices, small buffers,
//! freed, foreign and doubly freed handles.

mod common;

use std::collections::BTreeSet;
use std::ffi::{c_char, CString};
use std::ptr::{null, null_mut};

use byoc::adapter::*;
use byoc::binding::*;
use byoc::byoc_status::{self, *};
use byoc::clip::*;
use byoc::recording::*;
use byoc::frame::*;
use byoc::tracker::*;
use byoc::*;

fn last_error() -> String {
    let n = byoc_last_error(null_mut(), 0);
    let mut buf = vec![0u8; n];
    byoc_last_error(buf.as_mut_ptr() as *mut c_char, n);
    String::from_utf8_lossy(&buf[..n - 1]).into_owned()
}

fn ok(s: byoc_status) {
    assert_eq!(s, BYOC_OK, "{}", last_error());
}

/// What the test export of crates/byoc-test-exports does: a panic inside an export.
fn byoc_debug_panic() -> byoc_status {
    byoc::panic_inside_boundary("byoc_debug_panic was called")
}

/// Every export of the header, called with NULL for every pointer (and zeros): a
/// status for the fallible ones, nothing at all for the frees. The list is checked
/// against the header, so a new export without an entry here fails this test.
#[test]
fn every_export_survives_null_arguments() {
    let mut called = BTreeSet::new();
    macro_rules! st {
        ($name:ident ( $($arg:expr),* )) => {{
            let s = $name($($arg),*);
            assert_ne!(s, BYOC_OK, "{} accepted NULL arguments", stringify!($name));
            assert!(!last_error().is_empty(), "{} failed without a message", stringify!($name));
            called.insert(stringify!($name).to_string());
        }};
    }
    macro_rules! void {
        ($name:ident ( $($arg:expr),* )) => {{
            $name($($arg),*);
            called.insert(stringify!($name).to_string());
        }};
    }
    // library
    assert_eq!(byoc_abi_version(), BYOC_ABI_VERSION);
    called.insert("byoc_abi_version".into());
    assert!(byoc_last_error(null_mut(), 0) >= 1);
    called.insert("byoc_last_error".into());
    // adapter
    st!(byoc_adapter_load(null(), null_mut()));
    st!(byoc_adapter_save(null(), null()));
    void!(byoc_adapter_free(null_mut()));
    st!(byoc_adapter_output_count(null(), null_mut()));
    st!(byoc_adapter_name(null(), 0, null_mut(), 0, null_mut()));
    st!(byoc_adapter_predict(null(), null(), BYOC_FEATURE_LEN, null(), null_mut(), 52));
    st!(byoc_adapter_get_metrics(null(), null_mut()));
    st!(byoc_adapter_finetune(null_mut(), null(), null(), 0, null_mut()));
    // dataset and training
    st!(byoc_dataset_new(null(), null(), 3, 100, 0, null(), null(), null_mut()));
    void!(byoc_dataset_free(null_mut()));
    st!(byoc_dataset_sample(null(), 0, null_mut(), 3));
    st!(byoc_dataset_set_rest(null_mut(), null()));
    st!(byoc_dataset_add(null_mut(), null(), null(), 3, null_mut()));
    st!(byoc_dataset_count(null(), null_mut(), null_mut()));
    st!(byoc_dataset_save(null(), null()));
    st!(byoc_dataset_add_face_library(null_mut(), null(), null_mut()));
    st!(byoc_dataset_set_mesh(null_mut(), null(), null(), 1, null(), 3, 0, null_mut()));
    st!(byoc_dataset_load(null(), null(), null(), null_mut()));
    st!(byoc_dataset_blendshape_count(null(), null_mut()));
    st!(byoc_dataset_name(null(), 0, null_mut(), 0, null_mut()));
    st!(byoc_dataset_left_out(null(), 0, null_mut(), 0, null_mut()));
    st!(byoc_train_options_default(null_mut()));
    st!(byoc_trainer_new(null(), null(), null_mut()));
    st!(byoc_trainer_step(null_mut(), 1, null_mut()));
    st!(byoc_trainer_finish(null_mut(), null_mut()));
    void!(byoc_trainer_free(null_mut()));
    // binding
    st!(byoc_binding_new(null(), 2, null(), 2, 100.0, 0.8, null_mut()));
    void!(byoc_binding_free(null_mut()));
    st!(byoc_binding_counts(null(), null_mut(), null_mut(), null_mut()));
    st!(byoc_binding_get_entry(null(), 0, null_mut()));
    st!(byoc_binding_unmatched(null(), 0, null_mut(), 4));
    st!(byoc_binding_set_override(null_mut(), 0, 1.0, 0.0, 0.0, 1.0));
    st!(byoc_binding_apply(null(), null(), 2, null_mut(), 2));
    // clip
    st!(byoc_clip_options_default(null_mut()));
    st!(byoc_ramp_default(null_mut()));
    st!(byoc_clip_new(null(), null(), null_mut()));
    st!(byoc_clip_new_from_image(null(), null(), null(), null(), 0, null(), 0, null(), null_mut()));
    void!(byoc_clip_free(null_mut()));
    st!(byoc_clip_push(null_mut(), 0.0, null(), null(), 0, null(), 0));
    st!(byoc_clip_frame_count(null(), null_mut()));
    st!(byoc_clip_blendshape_count(null(), null_mut()));
    st!(byoc_clip_name(null(), 0, null_mut(), 0, null_mut()));
    st!(byoc_clip_blendshape_index(null(), null(), null_mut()));
    st!(byoc_clip_timing(null(), 0, null_mut(), null_mut(), null_mut()));
    st!(byoc_clip_evaluate(null(), 0.0, null_mut(), 0, null_mut()));
    st!(byoc_clip_frame_values(null(), 0, null_mut(), 0, null_mut()));
    st!(byoc_clip_auto_values(null(), 0, null_mut(), 0));
    st!(byoc_clip_set_interpolation(null_mut(), 0));
    st!(byoc_clip_set_key_every(null_mut(), 5));
    st!(byoc_clip_set_smoothing(null_mut(), null()));
    st!(byoc_clip_add_key(null_mut(), 0));
    st!(byoc_clip_remove_key(null_mut(), 0));
    st!(byoc_clip_adjust(null_mut(), 0, 0, 0.5, null_mut(), null_mut()));
    st!(byoc_clip_undo(null_mut(), null_mut(), null_mut()));
    st!(byoc_clip_preference(null(), null_mut(), 0));
    st!(byoc_clip_apply_preference(null_mut()));
    st!(byoc_clip_clear_preference(null_mut()));
    st!(byoc_clip_diagram(null(), null_mut(), 0));
    st!(byoc_clip_export_json(null(), null()));
    st!(byoc_clip_import_json(null(), null_mut()));
    st!(byoc_clip_export_live_link(null(), null()));
    st!(byoc_clip_export_glb(null(), null(), null()));
    st!(byoc_feedback_open(null(), null(), null_mut()));
    void!(byoc_feedback_free(null_mut()));
    // tracker
    st!(byoc_tracker_options_default(null_mut()));
    st!(byoc_tracker_new(null(), null(), null(), null_mut()));
    void!(byoc_tracker_free(null_mut()));
    st!(byoc_tracker_set_adapter(null_mut(), null()));
    st!(byoc_tracker_output_count(null(), null_mut()));
    st!(byoc_tracker_process(null_mut(), null(), 0.0, null_mut(), null_mut(), 0, null_mut(), 0, null_mut(), 0));
    st!(byoc_tracker_calibrate(null_mut()));
    st!(byoc_tracker_reset(null_mut()));
    st!(byoc_tracker_get_neutral(null(), null_mut(), 0, null_mut()));
    st!(byoc_tracker_set_neutral(null_mut(), null(), 0));
    assert!(byoc_range_expression_count() >= 10);
    called.insert("byoc_range_expression_count".into());
    st!(byoc_range_expression(usize::MAX, null_mut(), 0, null_mut(), null_mut(), 0, null_mut()));
    st!(byoc_tracker_range_begin(null_mut()));
    st!(byoc_tracker_range_capture(null_mut(), null(), 1.0));
    st!(byoc_tracker_range_finish(null_mut(), null_mut()));
    st!(byoc_tracker_range_save(null(), null()));
    st!(byoc_tracker_range_load(null_mut(), null()));
    st!(byoc_tracker_range_state(null(), null_mut(), null_mut()));
    st!(byoc_tracker_head_turns_begin(null_mut()));
    st!(byoc_tracker_head_turns_finish(null_mut(), null_mut(), null_mut(), 0));
    st!(byoc_tracker_head_turns_clear(null_mut()));
    st!(byoc_tracker_head_turns_save(null(), null()));
    st!(byoc_tracker_head_turns_load(null_mut(), null()));
    st!(byoc_tracker_head_turns_state(null(), null_mut(), null_mut(), null_mut()));
    // recording
    st!(byoc_recording_new(null(), BYOC_CLIP_NEUTRAL_AUTO, 0, null(), 0, null(), null_mut()));
    void!(byoc_recording_free(null_mut()));
    st!(byoc_recording_push(null_mut(), null_mut(), null(), 0.0, null_mut()));
    st!(byoc_recording_counts(null(), null_mut(), null_mut()));
    st!(byoc_recording_finish(null(), 0, null(), null_mut()));
    st!(byoc_recording_set_range(null_mut(), null()));
    st!(byoc_recording_set_head_turns(null_mut(), 0, 10));

    let header = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/include/byoc.h")).unwrap();
    let mut exported = BTreeSet::new();
    for line in header.lines().map(str::trim_start).filter(|l| !l.starts_with("//") && !l.starts_with('#')) {
        // a declaration: the identifier just before the first parenthesis
        let Some(open) = line.find('(') else { continue };
        let name: String = line[..open].chars().rev().take_while(|c| c.is_alphanumeric() || *c == '_').collect::<Vec<_>>().into_iter().rev().collect();
        if name.starts_with("byoc_") {
            exported.insert(name);
        }
    }
    let missing: Vec<_> = exported.difference(&called).collect();
    assert!(missing.is_empty(), "exports without a NULL check here: {missing:?}");
    assert!(exported.len() > 60, "header parse found only {} exports", exported.len());
}

#[test]
fn a_panic_becomes_a_status_and_the_library_stays_usable() {
    assert_eq!(byoc_debug_panic(), BYOC_ERR_PANIC);
    assert!(last_error().contains("byoc_debug_panic"), "{}", last_error());
    let mut o = unsafe { std::mem::zeroed() };
    ok(byoc_clip_options_default(&mut o));
}

fn names(v: &[&str]) -> (Vec<CString>, Vec<*const c_char>) {
    let c: Vec<CString> = v.iter().map(|s| CString::new(*s).unwrap()).collect();
    let p = c.iter().map(|s| s.as_ptr()).collect();
    (c, p)
}

#[test]
fn bad_values_and_indices_give_a_status() {
    let (_a, src) = names(&["jawOpen", "eyeBlinkLeft"]);
    let (_m, mesh) = names(&["JawOpen", "EyeBlink_L", "Other"]);
    let mut b = null_mut();
    assert_eq!(byoc_binding_new(src.as_ptr(), 2, mesh.as_ptr(), 3, f32::NAN, 0.8, &mut b), BYOC_ERR_INVALID_ARGUMENT);
    assert_eq!(byoc_binding_new(src.as_ptr(), 2, mesh.as_ptr(), 3, 100.0, 2.0, &mut b), BYOC_ERR_INVALID_ARGUMENT);
    assert!(b.is_null());
    ok(byoc_binding_new(src.as_ptr(), 2, mesh.as_ptr(), 3, 100.0, 0.8, &mut b));
    let mut e = byoc_binding_entry::default();
    assert_eq!(byoc_binding_get_entry(b, 2, &mut e), BYOC_ERR_INVALID_ARGUMENT);
    assert!(last_error().contains("out of range"), "{}", last_error());
    assert_eq!(byoc_binding_set_override(b, 0, f32::INFINITY, 0.0, 0.0, 1.0), BYOC_ERR_INVALID_ARGUMENT);
    assert_eq!(byoc_binding_set_override(b, 2, 1.0, 0.0, 0.0, 1.0), BYOC_ERR_INVALID_ARGUMENT, "unbound mesh shape");
    let mut w = [0.0f32; 3];
    assert_eq!(byoc_binding_apply(b, [f32::NAN, 0.0].as_ptr(), 2, w.as_mut_ptr(), 3), BYOC_ERR_INVALID_ARGUMENT);
    assert_eq!(byoc_binding_apply(b, [0.5, 0.0].as_ptr(), 2, w.as_mut_ptr(), 2), BYOC_ERR_BUFFER_TOO_SMALL);
    assert_eq!(byoc_binding_apply(b, [0.5].as_ptr(), 1, w.as_mut_ptr(), 3), BYOC_ERR_INVALID_ARGUMENT);
    assert_eq!(w, [0.0; 3], "nothing written on error");
    ok(byoc_binding_apply(b, [0.5, 0.25].as_ptr(), 2, w.as_mut_ptr(), 3));
    assert_eq!(w, [50.0, 25.0, 0.0]);

    // handles of the wrong kind, freed, or doubly freed
    let as_clip = b as *mut byoc_clip;
    let mut count = 0;
    assert_eq!(byoc_clip_frame_count(as_clip, &mut count), BYOC_ERR_BAD_HANDLE);
    byoc_clip_free(as_clip); // wrong kind: ignored, the binding lives on
    ok(byoc_binding_counts(b, &mut count, null_mut(), null_mut()));
    byoc_binding_free(b);
    byoc_binding_free(b);
    assert_eq!(byoc_binding_counts(b, &mut count, null_mut(), null_mut()), BYOC_ERR_BAD_HANDLE);
    assert_eq!(byoc_binding_counts(0x1234 as *const byoc_binding, &mut count, null_mut(), null_mut()), BYOC_ERR_BAD_HANDLE);
}

#[test]
fn a_clip_refuses_nan_infinity_and_indices_past_the_end() {
    let (_a, src) = names(&["a", "b"]);
    // a clip needs an adapter for its names: import one from results instead
    let dir = common::tmp_dir("abi-safety-clip");
    let results = serde_json::json!({
        "format": "byoc-results", "version": 1, "names": ["a", "b"], "fps": 10.0,
        "settings": {"key_every": 5, "interpolation": "linear", "smoothing": {"kind": "none"}},
        "ramp": null, "user_keys": [], "removed_keys": [], "adjustments": [], "preference": null,
        "frames": (0..3).map(|i| serde_json::json!({"time": i as f64 * 0.1, "found": true, "key": true, "adjusted": false,
            "coefficients": [0.5, 0.5], "rotation": [0.0, 0.0, 0.0, 1.0], "yaw_pitch_roll": [0.0, 0.0, 0.0],
            "raw": [0.5, 0.5], "raw_rotation": [0.0, 0.0, 0.0, 1.0]})).collect::<Vec<_>>()
    });
    let path = dir.join("r.json");
    std::fs::write(&path, results.to_string()).unwrap();
    let cpath = CString::new(path.to_str().unwrap()).unwrap();
    let mut clip = null_mut();
    ok(byoc_clip_import_json(cpath.as_ptr(), &mut clip));
    let face = byoc_face { found: 1, rotation: [0.0, 0.0, 0.0, 1.0], ..Default::default() };
    let bad = [f32::NAN, 0.5];
    assert_eq!(byoc_clip_push(clip, 1.0, &face, bad.as_ptr(), 2, null(), 0), BYOC_ERR_INVALID_ARGUMENT);
    assert_eq!(byoc_clip_push(clip, f64::INFINITY, &face, [0.1, 0.1].as_ptr(), 2, null(), 0), BYOC_ERR_INVALID_ARGUMENT);
    assert_eq!(byoc_clip_push(clip, 0.05, &face, [0.1, 0.1].as_ptr(), 2, null(), 0), BYOC_ERR_INVALID_ARGUMENT, "time going back");
    assert_eq!(byoc_clip_push(clip, 1.0, &face, [0.1].as_ptr(), 1, null(), 0), BYOC_ERR_INVALID_ARGUMENT, "wrong count");
    let tilted = byoc_face { rotation: [f32::NAN, 0.0, 0.0, 1.0], ..face };
    assert_eq!(byoc_clip_push(clip, 1.0, &tilted, [0.1, 0.1].as_ptr(), 2, null(), 0), BYOC_ERR_INVALID_ARGUMENT);
    let mut n = 0;
    ok(byoc_clip_frame_count(clip, &mut n));
    assert_eq!(n, 3, "nothing was added");
    assert_eq!(byoc_clip_adjust(clip, 3, 0, 0.5, null_mut(), null_mut()), BYOC_ERR_INVALID_ARGUMENT);
    assert_eq!(byoc_clip_adjust(clip, 0, 2, 0.5, null_mut(), null_mut()), BYOC_ERR_INVALID_ARGUMENT);
    assert_eq!(byoc_clip_adjust(clip, 0, 0, f32::NAN, null_mut(), null_mut()), BYOC_ERR_INVALID_ARGUMENT);
    assert_eq!(byoc_clip_adjust(clip, 0, 0, -0.1, null_mut(), null_mut()), BYOC_ERR_INVALID_ARGUMENT);
    let mut v = [0.0f32; 2];
    assert_eq!(byoc_clip_evaluate(clip, f64::NAN, v.as_mut_ptr(), 2, null_mut()), BYOC_ERR_INVALID_ARGUMENT);
    assert_eq!(byoc_clip_evaluate(clip, 0.0, v.as_mut_ptr(), 1, null_mut()), BYOC_ERR_BUFFER_TOO_SMALL);
    assert_eq!(byoc_clip_frame_values(clip, 99, v.as_mut_ptr(), 2, null_mut()), BYOC_ERR_INVALID_ARGUMENT);
    assert_eq!(byoc_clip_timing(clip, 99, null_mut(), null_mut(), null_mut()), BYOC_ERR_INVALID_ARGUMENT);
    assert_eq!(byoc_clip_set_interpolation(clip, 7), BYOC_ERR_INVALID_ARGUMENT);
    assert_eq!(byoc_clip_set_key_every(clip, 0), BYOC_ERR_INVALID_ARGUMENT);
    assert_eq!(byoc_clip_remove_key(clip, 0), BYOC_ERR_INVALID_ARGUMENT, "the first frame stays a key");
    let mut s = unsafe { std::mem::zeroed::<byoc_smoothing>() };
    s.kind = BYOC_SMOOTHING_EMA;
    s.ema_expression = 1.5;
    assert_eq!(byoc_clip_set_smoothing(clip, &s), BYOC_ERR_INVALID_ARGUMENT);
    let mut rows = [byoc_diagram_row::default(); 2];
    assert_eq!(byoc_clip_diagram(clip, rows.as_mut_ptr(), 2), BYOC_ERR_BUFFER_TOO_SMALL);
    let mut idx = 0;
    let name = CString::new("B").unwrap();
    ok(byoc_clip_blendshape_index(clip, name.as_ptr(), &mut idx));
    assert_eq!(idx, 1, "names match case-insensitively");
    let mut buf = [0 as c_char; 1];
    let mut needed = 0;
    assert_eq!(byoc_clip_name(clip, 0, buf.as_mut_ptr(), 1, &mut needed), BYOC_ERR_BUFFER_TOO_SMALL);
    assert_eq!(needed, 2);
    // exports refuse what they cannot write, and a corrupt results file is refused
    let csv = CString::new(dir.join("x.csv").to_str().unwrap()).unwrap();
    assert_eq!(byoc_clip_export_live_link(clip, csv.as_ptr()), BYOC_ERR_INVALID_ARGUMENT, "not ARKit names");
    assert!(last_error().contains("52 ARKit"), "{}", last_error());
    std::fs::write(&path, &results.to_string()[..100]).unwrap();
    let mut c2 = null_mut();
    assert_eq!(byoc_clip_import_json(cpath.as_ptr(), &mut c2), BYOC_ERR_FORMAT);
    assert!(c2.is_null());
    let missing = CString::new(dir.join("nope.json").to_str().unwrap()).unwrap();
    assert_eq!(byoc_clip_import_json(missing.as_ptr(), &mut c2), BYOC_ERR_IO);
    assert!(last_error().contains("nope.json"), "{}", last_error());
    let _ = src;
    byoc_clip_free(clip);
    byoc_clip_free(clip);
}

#[test]
fn frames_are_checked_before_any_work() {
    if !common::models() {
        return;
    }
    let home = CString::new(common::home().to_str().unwrap()).unwrap();
    let mut t = null_mut();
    ok(byoc_tracker_new(home.as_ptr(), null(), null(), &mut t));
    let pixels = vec![0u8; 64 * 64 * 4];
    let frame = |w: u32, h: u32, stride: u32, format: u32, bottom_up: u32, len: usize| byoc_frame { data: pixels.as_ptr(), data_len: len, width: w, height: h, stride, format, bottom_up };
    let found = std::cell::Cell::new(9);
    let call = |f: byoc_frame, time: f64| {
        let mut face = byoc_face::default();
        let s = byoc_tracker_process(t, &f, time, &mut face, null_mut(), 0, null_mut(), 0, null_mut(), 0);
        found.set(face.found);
        s
    };
    assert_eq!(call(frame(64, 64, 256, BYOC_PIXEL_RGBA8, 0, pixels.len() - 1), 0.0), BYOC_ERR_INVALID_ARGUMENT, "buffer too short");
    assert_eq!(call(frame(64, 64, 200, BYOC_PIXEL_RGBA8, 0, pixels.len()), 0.0), BYOC_ERR_INVALID_ARGUMENT, "stride below a row");
    assert_eq!(call(frame(0, 64, 256, BYOC_PIXEL_RGBA8, 0, pixels.len()), 0.0), BYOC_ERR_INVALID_ARGUMENT);
    assert_eq!(call(frame(64, 64, 256, 9, 0, pixels.len()), 0.0), BYOC_ERR_INVALID_ARGUMENT, "unknown format");
    assert_eq!(call(frame(64, 64, 256, BYOC_PIXEL_RGBA8, 2, pixels.len()), 0.0), BYOC_ERR_INVALID_ARGUMENT, "flag not 0/1");
    assert_eq!(call(frame(64, 64, 256, BYOC_PIXEL_RGBA8, 0, pixels.len()), f64::NAN), BYOC_ERR_INVALID_ARGUMENT);
    // a picture without a face: found = 0, not an error
    ok(call(frame(64, 64, 256, BYOC_PIXEL_RGBA8, 1, pixels.len()), 1.0));
    assert_eq!(found.get(), 0);
    assert_eq!(call(frame(64, 64, 256, BYOC_PIXEL_RGBA8, 1, pixels.len()), 0.5), BYOC_ERR_INVALID_ARGUMENT, "time going back");
    let mut landmarks = vec![0.0f32; 10];
    let f = frame(64, 64, 256, BYOC_PIXEL_RGBA8, 0, pixels.len());
    let mut face = byoc_face::default();
    assert_eq!(byoc_tracker_process(t, &f, 2.0, &mut face, null_mut(), 0, landmarks.as_mut_ptr(), 10, null_mut(), 0), BYOC_ERR_BUFFER_TOO_SMALL);
    byoc_tracker_free(t);
    // a models folder that is not one
    let bad = CString::new("/nonexistent/byoc").unwrap();
    let mut t2 = null_mut();
    assert_ne!(byoc_tracker_new(bad.as_ptr(), null(), null(), &mut t2), BYOC_OK);
    assert!(t2.is_null());
    assert!(last_error().contains("/nonexistent/byoc"), "{}", last_error());
}

#[test]
fn a_dataset_for_zero_blendshapes_is_refused() {
    let mut d = null_mut();
    let name = CString::new("empty").unwrap();
    assert_eq!(byoc_dataset_new(name.as_ptr(), null(), 0, 100, 1, null(), null(), &mut d), BYOC_ERR_INVALID_ARGUMENT);
    assert!(last_error().contains("no blendshapes"), "{}", last_error());
    assert!(d.is_null());
}

/// The child half of the test below: a caught panic inside an export.
#[test]
fn panic_hook_child() {
    if std::env::var_os("BYOC_PANIC_HOOK_CHILD").is_none() {
        return;
    }
    assert_eq!(byoc_debug_panic(), BYOC_ERR_PANIC);
    assert!(last_error().contains("byoc_debug_panic was called"), "{}", last_error());
    // a panic outside the library still reaches the host's (Rust's default) hook
    let _ = std::panic::catch_unwind(|| panic!("a host panic"));
}

/// The library installs its own panic hook, so that a caught panic reaches
/// `byoc_last_error`, not the host's stderr (the Unity Editor log).
#[test]
fn a_caught_panic_reaches_last_error_not_stderr() {
    let o = std::process::Command::new(std::env::current_exe().unwrap())
        .args(["--exact", "panic_hook_child", "--nocapture", "--test-threads", "1"])
        .env("BYOC_PANIC_HOOK_CHILD", "1")
        .output()
        .unwrap();
    let (out, err) = (String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    assert!(o.status.success() && out.contains("1 passed"), "{out}\n{err}");
    assert!(!err.contains("byoc_debug_panic was called"), "the caught panic was printed:\n{err}");
    assert!(err.contains("a host panic"), "the host's own panics must still be printed:\n{err}");
}
