//! One route from frames to a clip: the same frames through `byoc animate` and through
//! the C ABI's recording (what the Unity toolkit calls) give the same clip, byte for byte,
//! for each neutral and clip setting.

mod common;

use std::ffi::{c_char, CString};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::ptr::{null, null_mut};

use byoc::adapter::*;
use byoc::byoc_status::{self, *};
use byoc::clip::*;
use byoc::recording::*;
use byoc::frame::*;
use byoc::tracker::*;
use byoc::*;

fn ok(s: byoc_status) {
    if s != BYOC_OK {
        let n = byoc_last_error(null_mut(), 0);
        let mut buf = vec![0u8; n];
        byoc_last_error(buf.as_mut_ptr() as *mut c_char, n);
        panic!("{s:?}: {}", String::from_utf8_lossy(&buf[..n - 1]));
    }
}

fn cpath(p: &Path) -> CString {
    CString::new(p.to_str().unwrap()).unwrap()
}

/// The first `n` frames of the provisioned sample sequence, in a folder of their own.
fn frames(n: usize, dir: &Path) -> Vec<PathBuf> {
    let mut all: Vec<PathBuf> = std::fs::read_dir(common::sequence_dir()).unwrap().map(|e| e.unwrap().path()).collect();
    all.sort();
    std::fs::create_dir_all(dir).unwrap();
    all.iter()
        .take(n)
        .map(|p| {
            let to = dir.join(p.file_name().unwrap());
            std::fs::copy(p, &to).unwrap();
            to
        })
        .collect()
}

struct Setting {
    /// `byoc animate` arguments
    cli: &'static [&'static str],
    neutral: u32,
    neutral_frame: u32,
    options: byoc_clip_options,
    /// `byoc_recording_set_head_turns`'s first frame and count (0: none)
    head_turns: (u32, u32),
}

fn abi_clip(home: &Path, adapter: *const byoc_adapter, frames: &[PathBuf], s: &Setting, out: &Path) {
    let mut o = unsafe { std::mem::zeroed::<byoc_tracker_options>() };
    ok(byoc_tracker_options_default(&mut o));
    let mut tracker = null_mut();
    ok(byoc_tracker_new(cpath(home).as_ptr(), null(), &o, &mut tracker));
    let mut rec = null_mut();
    ok(byoc_recording_new(adapter, s.neutral, s.neutral_frame, null(), 0, &s.options, &mut rec));
    ok(byoc_recording_set_head_turns(rec, s.head_turns.0, s.head_turns.1));
    for (i, p) in frames.iter().enumerate() {
        let img = image::open(p).unwrap().to_rgba8();
        let f = byoc_frame { data: img.as_ptr(), data_len: img.len(), width: img.width(), height: img.height(), stride: img.width() * 4, format: BYOC_PIXEL_RGBA8, bottom_up: 0 };
        let mut found = 9;
        ok(byoc_recording_push(rec, tracker, &f, i as f64 / 30.0, &mut found));
        assert!(found <= 1);
    }
    let (mut n, mut faces) = (0, 0);
    ok(byoc_recording_counts(rec, &mut n, &mut faces));
    assert_eq!(n, frames.len());
    assert!(faces > n / 2, "the sample sequence shows a face: {faces} of {n} frames");
    let mut clip = null_mut();
    ok(byoc_recording_finish(rec, 0, null(), &mut clip));
    ok(byoc_clip_export_json(clip, cpath(out).as_ptr()));
    byoc_clip_free(clip);
    byoc_recording_free(rec);
    byoc_tracker_free(tracker);
}

#[test]
fn the_cli_and_the_abi_make_the_same_clip_from_the_same_frames() {
    let Some(adapter_path) = common::sample_adapter() else { return };
    let home = common::home();
    let dir = common::tmp_dir("clip-route");
    let frames = frames(45, &dir.join("frames"));
    let mut adapter = null_mut();
    ok(byoc_adapter_load(cpath(&adapter_path).as_ptr(), &mut adapter));
    let mut defaults = unsafe { std::mem::zeroed::<byoc_clip_options>() };
    ok(byoc_clip_options_default(&mut defaults));
    let mut one_euro = defaults;
    one_euro.key_every = 3;
    one_euro.interpolation = BYOC_INTERP_CATMULL_ROM;
    one_euro.smoothing.kind = BYOC_SMOOTHING_ONE_EURO;
    let settings = [
        Setting { cli: &[], neutral: BYOC_CLIP_NEUTRAL_AUTO, neutral_frame: 0, options: defaults, head_turns: (0, 0) },
        Setting { cli: &["--neutral", "4", "--smoothing", "one-euro", "--interpolation", "catmull-rom", "--key-every", "3"], neutral: BYOC_CLIP_NEUTRAL_FRAME, neutral_frame: 4, options: one_euro, head_turns: (0, 0) },
        Setting { cli: &["--neutral", "none"], neutral: BYOC_CLIP_NEUTRAL_GENERIC, neutral_frame: 0, options: defaults, head_turns: (0, 0) },
        Setting { cli: &["--neutral", "4", "--head-turns", "10-29"], neutral: BYOC_CLIP_NEUTRAL_FRAME, neutral_frame: 4, options: defaults, head_turns: (10, 20) },
    ];
    for (k, s) in settings.iter().enumerate() {
        let cli_out = dir.join(format!("cli{k}"));
        let run = Command::new(common::byoc_bin())
            .env("BYOC_HOME", &home)
            .args(["animate", "--adapter", adapter_path.to_str().unwrap(), "--character"])
            .arg(common::sample_character("astronaut_arkit52"))
            .args(["--every", "1000"])
            .args(s.cli)
            .arg(dir.join("frames"))
            .arg("--out")
            .arg(&cli_out)
            .output()
            .unwrap();
        assert!(run.status.success(), "byoc animate {:?}: {}", s.cli, String::from_utf8_lossy(&run.stderr));
        let abi_out = dir.join(format!("abi{k}.json"));
        abi_clip(&home, adapter, &frames, s, &abi_out);
        let (a, b) = (std::fs::read_to_string(cli_out.join("results.json")).unwrap(), std::fs::read_to_string(&abi_out).unwrap());
        assert!(a.len() > 1000, "a clip of {} frames", frames.len());
        assert!(a == b, "byoc animate {:?} and the ABI made different clips ({} and {} bytes; files in {})", s.cli, a.len(), b.len(), dir.display());
    }
    // and the neutral changes the clip: the three are not the same clip
    let clips: Vec<String> = (0..settings.len()).map(|k| std::fs::read_to_string(dir.join(format!("abi{k}.json"))).unwrap()).collect();
    assert!(clips[0] != clips[2], "the clip median and the generic neutral gave the same clip");
    // the head turns change it too, and a span the recording does not have fails the clip
    let plain4 = Setting { cli: &[], neutral: BYOC_CLIP_NEUTRAL_FRAME, neutral_frame: 4, options: defaults, head_turns: (0, 0) };
    abi_clip(&home, adapter, &frames, &plain4, &dir.join("plain4.json"));
    assert!(std::fs::read_to_string(dir.join("plain4.json")).unwrap() != clips[3], "the head turns changed nothing");
    let mut rec = null_mut();
    ok(byoc_recording_new(adapter, BYOC_CLIP_NEUTRAL_AUTO, 0, null(), 0, &defaults, &mut rec));
    ok(byoc_recording_set_head_turns(rec, 40, 20));
    let mut clip = null_mut();
    assert_ne!(byoc_recording_finish(rec, 0, null(), &mut clip), BYOC_OK, "head turns on frames never pushed");
    assert!(clip.is_null());
    byoc_recording_free(rec);
    byoc_adapter_free(adapter);
    let _ = std::fs::remove_dir_all(&dir);
}
