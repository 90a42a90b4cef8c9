//! A seeded random-sequence test of the whole C ABI, called the way a host calls it:
//! every export of include/byoc.h, handles of every kind created, used, misused (NULL,
//! freed, of another kind, not a handle at all) and freed, from several threads, some
//! handles shared between them. After every call the oracles:
//!
//! - the status is one of the header's `byoc_status` values, never `BYOC_ERR_PANIC`
//!   (except from the test's deliberate panic), `BYOC_OK` never for a misused handle, never
//!   `BYOC_ERR_BUSY` / `BYOC_ERR_BAD_HANDLE` for a live handle only this thread uses;
//! - on failure every output (`*out`, structs, buffers) is untouched, except the
//!   documented `needed` of a too-small string buffer; `byoc_last_error` is then
//!   non-empty, NUL-terminated UTF-8, truncates on a character boundary and never
//!   writes past the length it is given;
//! - on success float outputs are finite and nothing is written past what the call
//!   documents (the rest of a longer buffer stays as it was);
//! - save -> load -> save (adapters, datasets) and export -> import -> export (clips)
//!   give the same bytes, and the loaded object answers as the original did.
//!
//! Knobs (environment): `BYOC_FUZZ_CALLS` (total, default 120000), `BYOC_FUZZ_SECONDS`
//! (stop after this long instead), `BYOC_FUZZ_THREADS` (default 3), `BYOC_FUZZ_SEED`
//! (thread i runs seed + i), `BYOC_FUZZ_STRICT=1` (no known-bug exemptions),
//! `BYOC_FUZZ_KNOWN_BUGS=id,id|all` (turn single entries of `KNOWN` back on),
//! `BYOC_FUZZ_VERBOSE=1` (print every exempted known failure too), `BYOC_FUZZ_TRACE=1`
//! (print every op: with one thread, the history of a failing call), `BYOC_FUZZ_ADAPTER`
//! (the adapter file to drive; by default the cached sample adapter, or a tiny one
//! trained at the start when that is missing or refused).
//! A failure prints its oracle, seed, op number and the call. Reproduce one with
//! `BYOC_FUZZ_SEED=<seed> BYOC_FUZZ_THREADS=1` (add `BYOC_FUZZ_TRACE=1` for the history):
//! op n of a seed is the same whatever the other threads do (each op draws from its own
//! stream, and calls that derive this thread's handles from shared ones retry on BUSY).

mod common;

use std::collections::{BTreeMap, BTreeSet, HashMap, HashSet};
use std::ffi::{c_char, CString};
use std::mem::{size_of, MaybeUninit};
use std::path::{Path, PathBuf};
use std::ptr::{null, null_mut};
use std::sync::{Mutex, OnceLock};
use std::time::Instant;

use byoc::adapter::*;
use byoc::binding::*;
use byoc::byoc_status::{self, *};
use byoc::clip::*;
use byoc::recording::*;
use byoc::frame::*;
use byoc::tracker::*;
use byoc::*;

// ---- the exports ---------------------------------------------------------------------

/// What the test export of crates/byoc-test-exports does: a panic inside an export, which
/// must become a status while other threads keep calling.
fn byoc_debug_panic() -> byoc_status {
    byoc::panic_inside_boundary("byoc_debug_panic was called")
}

/// Every export the fuzzer calls. `the_fuzzer_knows_every_export` compares this with
/// the header, and the run fails if one of them was never called.
const EXPORTS: &[&str] = &[
    "byoc_abi_version",
    "byoc_last_error",
    "byoc_adapter_load",
    "byoc_adapter_save",
    "byoc_adapter_free",
    "byoc_adapter_output_count",
    "byoc_adapter_name",
    "byoc_adapter_predict",
    "byoc_adapter_get_metrics",
    "byoc_dataset_new",
    "byoc_dataset_free",
    "byoc_dataset_sample",
    "byoc_dataset_set_rest",
    "byoc_dataset_add",
    "byoc_dataset_count",
    "byoc_dataset_load",
    "byoc_dataset_blendshape_count",
    "byoc_dataset_name",
    "byoc_dataset_left_out",
    "byoc_dataset_save",
    "byoc_dataset_add_face_library",
    "byoc_dataset_set_mesh",
    "byoc_train_options_default",
    "byoc_trainer_new",
    "byoc_trainer_step",
    "byoc_trainer_finish",
    "byoc_trainer_free",
    "byoc_adapter_finetune",
    "byoc_binding_new",
    "byoc_binding_free",
    "byoc_binding_counts",
    "byoc_binding_get_entry",
    "byoc_binding_unmatched",
    "byoc_binding_set_override",
    "byoc_binding_apply",
    "byoc_clip_options_default",
    "byoc_ramp_default",
    "byoc_clip_new",
    "byoc_clip_new_from_image",
    "byoc_clip_free",
    "byoc_clip_push",
    "byoc_clip_frame_count",
    "byoc_clip_blendshape_count",
    "byoc_clip_name",
    "byoc_clip_blendshape_index",
    "byoc_clip_timing",
    "byoc_clip_evaluate",
    "byoc_clip_frame_values",
    "byoc_clip_auto_values",
    "byoc_clip_set_interpolation",
    "byoc_clip_set_key_every",
    "byoc_clip_set_smoothing",
    "byoc_clip_add_key",
    "byoc_clip_remove_key",
    "byoc_clip_adjust",
    "byoc_clip_undo",
    "byoc_clip_preference",
    "byoc_clip_apply_preference",
    "byoc_clip_clear_preference",
    "byoc_clip_diagram",
    "byoc_clip_export_json",
    "byoc_clip_import_json",
    "byoc_clip_export_live_link",
    "byoc_clip_export_glb",
    "byoc_feedback_open",
    "byoc_recording_new",
    "byoc_recording_free",
    "byoc_recording_push",
    "byoc_recording_counts",
    "byoc_recording_finish",
    "byoc_feedback_free",
    "byoc_tracker_options_default",
    "byoc_tracker_new",
    "byoc_tracker_free",
    "byoc_tracker_set_adapter",
    "byoc_tracker_output_count",
    "byoc_tracker_process",
    "byoc_tracker_calibrate",
    "byoc_tracker_reset",
    "byoc_tracker_get_neutral",
    "byoc_tracker_set_neutral",
    "byoc_range_expression_count",
    "byoc_range_expression",
    "byoc_tracker_range_begin",
    "byoc_tracker_range_capture",
    "byoc_tracker_range_finish",
    "byoc_tracker_range_save",
    "byoc_tracker_range_load",
    "byoc_tracker_range_state",
    "byoc_recording_set_range",
    "byoc_recording_set_head_turns",
    "byoc_tracker_head_turns_begin",
    "byoc_tracker_head_turns_finish",
    "byoc_tracker_head_turns_clear",
    "byoc_tracker_head_turns_state",
    "byoc_tracker_head_turns_save",
    "byoc_tracker_head_turns_load",
];

fn header() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/include/byoc.h")).expect("include/byoc.h")
}

/// The function names the header declares.
fn header_exports() -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    for line in header().lines().map(str::trim_start).filter(|l| !l.starts_with("//") && !l.starts_with('#')) {
        let Some(open) = line.find('(') else { continue };
        let name: String = line[..open].chars().rev().take_while(|c| c.is_alphanumeric() || *c == '_').collect::<Vec<_>>().into_iter().rev().collect();
        if name.starts_with("byoc_") {
            out.insert(name);
        }
    }
    out
}

/// The values of the header's `enum byoc_status`.
fn header_statuses() -> HashSet<u32> {
    let h = header();
    let start = h.find("enum byoc_status").expect("enum byoc_status in the header");
    let body = &h[start..];
    let body = &body[body.find('{').unwrap() + 1..body.find("};").unwrap()];
    body.lines().filter_map(|l| l.trim().strip_prefix("BYOC_")).filter_map(|l| l.split('=').nth(1)).map(|v| v.trim().trim_end_matches(',').parse().unwrap()).collect()
}

#[test]
fn the_fuzzer_knows_every_export() {
    let header: BTreeSet<String> = header_exports();
    let known: BTreeSet<String> = EXPORTS.iter().map(|s| s.to_string()).collect();
    let missing: Vec<_> = header.difference(&known).collect();
    let stale: Vec<_> = known.difference(&header).collect();
    assert!(missing.is_empty(), "exports the fuzzer does not call (add them to EXPORTS and to an op): {missing:?}");
    assert!(stale.is_empty(), "EXPORTS names functions the header no longer has: {stale:?}");
    assert!(header.len() > 60, "header parse found only {} exports", header.len());
    assert!(header_statuses().len() >= 15, "header parse found {:?}", header_statuses());
}

// ---- known bugs --------------------------------------------------------------------------

/// Oracles that fail (or calls that abort the process) on today's main, each a bug being
/// fixed on another branch. By default a failure that matches an entry is tallied, not
/// failed, and the calls that abort are not made. `BYOC_FUZZ_STRICT=1` turns all of them
/// back on; remove an entry when its fix is merged. Empty since issue 14's fixes and the
/// four bugs this fuzzer found were merged.
struct Known {
    id: &'static str,
    item: &'static str,
    what: &'static str,
}

const KNOWN: &[Known] = &[
    // none: every oracle is on. An entry looks like
    // Known { id: "short-name", item: "issue 14.n", what: "what fails, and how" },
];

// ---- configuration -----------------------------------------------------------------------

struct Config {
    calls: u64,
    seconds: Option<f64>,
    threads: usize,
    seed: u64,
    enabled: HashSet<&'static str>,
    verbose: bool,
    trace: bool,
}

impl Config {
    fn from_env() -> Config {
        let var = |k: &str| std::env::var(k).ok().filter(|v| !v.is_empty());
        let seconds = var("BYOC_FUZZ_SECONDS").map(|v| v.parse::<f64>().expect("BYOC_FUZZ_SECONDS"));
        let calls = var("BYOC_FUZZ_CALLS").map(|v| v.replace('_', "").parse().expect("BYOC_FUZZ_CALLS")).unwrap_or(if seconds.is_some() { u64::MAX } else { 120_000 });
        let threads = var("BYOC_FUZZ_THREADS").map(|v| v.parse().expect("BYOC_FUZZ_THREADS")).unwrap_or(3usize).max(1);
        let seed = var("BYOC_FUZZ_SEED").map(|v| v.parse().expect("BYOC_FUZZ_SEED")).unwrap_or(14_000);
        let strict = var("BYOC_FUZZ_STRICT").is_some_and(|v| v != "0");
        let list = var("BYOC_FUZZ_KNOWN_BUGS").unwrap_or_default();
        let enabled = KNOWN.iter().map(|k| k.id).filter(|id| strict || list == "all" || list.split(',').any(|x| x.trim() == *id)).collect();
        let verbose = var("BYOC_FUZZ_VERBOSE").is_some_and(|v| v != "0");
        let trace = var("BYOC_FUZZ_TRACE").is_some_and(|v| v != "0");
        Config { calls, seconds, threads, seed, enabled, verbose, trace }
    }
}

// ---- a tiny seeded generator -------------------------------------------------------------------

struct Rng(u64);

impl Rng {
    fn new(seed: u64) -> Rng {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ 0xD1B5_4A32_D192_ED03 | 1)
    }
    fn u64(&mut self) -> u64 {
        // xorshift64*
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.u64() % n.max(1) as u64) as usize
    }
    fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }
    fn unit(&mut self) -> f64 {
        (self.u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn f32(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.unit() as f32
    }
    fn pick<T: Copy>(&mut self, v: &[T]) -> T {
        v[self.below(v.len())]
    }
}

/// Floats a host might pass by mistake.
const NASTY_F32: &[f32] = &[f32::NAN, f32::INFINITY, f32::NEG_INFINITY, f32::MAX, -f32::MAX, f32::MIN_POSITIVE, 1e-45, -0.0, 1e30, -1e30, 1e20, 2.0, -1.0];
const NASTY_F64: &[f64] = &[f64::NAN, f64::INFINITY, f64::NEG_INFINITY, f64::MAX, -f64::MAX, 1e300, -1e300, 1e-300, 5e-324, -0.0, 3.5e38, 1e-39];

fn nasty_f32(r: &mut Rng, good: f32) -> f32 {
    if r.chance(0.8) {
        good
    } else {
        r.pick(NASTY_F32)
    }
}

/// A length that is wrong but memory-safe: at most `real` (the buffer's true size), or
/// so large that the ABI's overflow check refuses it before touching memory.
fn lying_len(r: &mut Rng, good: usize, real: usize, elem: usize) -> usize {
    match r.below(10) {
        0 => 0,
        1 => good.saturating_sub(1),
        2 => (good + 1).min(real),
        3 => real,
        4 => isize::MAX as usize / elem + 1,
        5 => usize::MAX,
        _ => good,
    }
}

// ---- sentinel-filled outputs -------------------------------------------------------------------

const SENT: u8 = 0xA5;
const SENT_PTR: usize = 0xA5A5_A5A5_A5A5_A5A5u64 as usize;

/// A caller's buffer, filled with a sentinel; one word longer than asked so that a
/// misaligned view of it stays inside.
struct Buf {
    w: Vec<u32>,
    n: usize,
}

impl Buf {
    fn new(n: usize) -> Buf {
        Buf { w: vec![u32::from_ne_bytes([SENT; 4]); n + 2], n }
    }
    fn f32p(&mut self) -> *mut f32 {
        self.w.as_mut_ptr() as *mut f32
    }
    fn misaligned(&mut self) -> *mut f32 {
        // SAFETY: inside the allocation (one spare word).
        unsafe { (self.w.as_mut_ptr() as *mut u8).add(1) as *mut f32 }
    }
    fn untouched(&self) -> bool {
        self.untouched_from(0)
    }
    /// Nothing written at words `from..` (the spare words included).
    fn untouched_from(&self, from: usize) -> bool {
        self.w.iter().skip(from).all(|&x| x == u32::from_ne_bytes([SENT; 4]))
    }
    fn f32s(&self, k: usize) -> Vec<f32> {
        self.w[..k.min(self.n)].iter().map(|&b| f32::from_bits(b)).collect()
    }
}

/// A struct output filled with the sentinel.
fn sent<T: Copy>() -> T {
    let mut x = MaybeUninit::<T>::uninit();
    // SAFETY: the ABI structs are plain numbers, any bit pattern is a value.
    unsafe {
        std::ptr::write_bytes(x.as_mut_ptr() as *mut u8, SENT, size_of::<T>());
        x.assume_init()
    }
}

fn is_sent<T>(x: &T) -> bool {
    // SAFETY: reads the bytes of a plain struct.
    let b = unsafe { std::slice::from_raw_parts(x as *const T as *const u8, size_of::<T>()) };
    b.iter().all(|&v| v == SENT)
}

fn cs(s: &str) -> CString {
    CString::new(s).unwrap()
}

fn cp(p: &Path) -> CString {
    cs(p.to_str().unwrap())
}

// ---- fixtures (read-only, shared by the threads) ----------------------------------------------

struct Pic {
    data: Vec<u8>,
    w: u32,
    h: u32,
    fmt: u32,
    bpp: u32,
}

impl Pic {
    fn view(&self) -> byoc_frame {
        byoc_frame { data: self.data.as_ptr(), data_len: self.data.len(), width: self.w, height: self.h, stride: self.w * self.bpp, format: self.fmt, bottom_up: 0 }
    }
}

struct Fix {
    statuses: HashSet<u32>,
    home: CString,
    adapter_path: CString,
    adapter_bytes: Vec<u8>,
    names: Vec<String>,
    face: Pic,
    blank: Pic,
    glb: CString,
    glb_bytes: Vec<u8>,
    glb_float_indices: CString,
    dataset_dir: PathBuf,
    dataset_huge_dir: PathBuf,
    tmp: PathBuf,
    shared_save: CString,
}

/// The handles all threads use at once (calls on them may get `BYOC_ERR_BUSY`).
struct Shared {
    adapter: usize,
    clip: usize,
    binding: usize,
    names: usize,
    meshes: usize,
}

fn last_error_text() -> String {
    let n = byoc_last_error(null_mut(), 0);
    let mut buf = vec![0u8; n];
    byoc_last_error(buf.as_mut_ptr() as *mut c_char, n);
    String::from_utf8_lossy(&buf[..n.saturating_sub(1)]).into_owned()
}

fn must(s: byoc_status, what: &str) {
    assert_eq!(s, BYOC_OK, "fixture: {what}: {}", last_error_text());
}

/// A dataset folder of `n` synthetic samples for `names` (small features, labels in
/// [0, 1]), through the core's own writer; `huge` puts one huge finite feature in it.
fn synthetic_dataset(dir: &Path, names: &[String], n: usize, huge: bool) {
    use byoc_core::synth::dataset::{Dataset, Manifest, Spec, FORMAT_VERSION};
    use byoc_core::face::features::{FEATURE_LEN, FEATURE_VERSION};
    let mut r = Rng::new(99);
    let mut features: Vec<f32> = (0..n * FEATURE_LEN).map(|_| r.f32(-0.05, 0.05)).collect();
    if huge {
        // one huge but finite feature (in every sample, so that any rehearsal draws it),
        // among the landmark offsets and among the blendshape scores
        for i in 0..n {
            features[i * FEATURE_LEN + 7] = 3e38;
            features[i * FEATURE_LEN + FEATURE_LEN - 45] = 3e38;
        }
    }
    let coefficients = (0..n * names.len()).map(|_| if r.chance(0.7) { 0.0 } else { r.f32(0.0, 1.0) }).collect();
    let pose = (0..n * 3).map(|_| r.f32(-10.0, 10.0)).collect();
    let spec = Spec::new(n, 5);
    let d = Dataset {
        manifest: Manifest {
            format_version: FORMAT_VERSION,
            character: "synthetic".into(),
            topology: names.to_vec(),
            feature_version: FEATURE_VERSION,
            feature_len: FEATURE_LEN,
            reference: byoc_core::face::reference::ReferenceFace::builtin().fingerprint(),
            spec,
            n,
            detection_rate: 1.0,
            detector_checked: None,
            presence_rate: 1.0,
            seconds: 1.0,
            renders_per_s: n as f64,
            reader_version: byoc_core::synth::dataset::READER_VERSION,
            source: None,
            mirror: None,
            motions: false,
            expressions_by_motion: false,
            rest_turns: 0,
        },
        features,
        coefficients,
        pose,
        found: (0..n).map(|i| i % 7 != 3).collect(),
        motions: None,
    };
    d.save(dir).expect("synthetic dataset");
}

/// The character with its index accessors declared FLOAT (issue 14 item 7).
fn glb_with_float_indices(glb: &[u8]) -> Vec<u8> {
    let json_len = u32::from_le_bytes(glb[12..16].try_into().unwrap()) as usize;
    let mut json: serde_json::Value = serde_json::from_slice(&glb[20..20 + json_len]).unwrap();
    let mut idx = BTreeSet::new();
    for m in json["meshes"].as_array().unwrap() {
        for p in m["primitives"].as_array().unwrap() {
            if let Some(i) = p["indices"].as_u64() {
                idx.insert(i as usize);
            }
        }
    }
    for i in idx {
        json["accessors"][i]["componentType"] = 5126.into();
    }
    let mut text = serde_json::to_vec(&json).unwrap();
    while text.len() % 4 != 0 {
        text.push(b' ');
    }
    let rest = &glb[20 + json_len..];
    let mut out = Vec::new();
    out.extend_from_slice(&glb[..8]);
    out.extend_from_slice(&((12 + 8 + text.len() + rest.len()) as u32).to_le_bytes());
    out.extend_from_slice(&(text.len() as u32).to_le_bytes());
    out.extend_from_slice(&glb[16..20]);
    out.extend_from_slice(&text);
    out.extend_from_slice(rest);
    out
}

/// The adapter file the run drives: `BYOC_FUZZ_ADAPTER` (which must load), else the
/// sample character's cached adapter that `make test` trains; when that one is missing or
/// refused (e.g. its features are of an older layout), a tiny adapter trained here
/// through the ABI on a synthetic dataset of the 52 ARKit names.
fn fuzz_adapter(tmp: &Path) -> PathBuf {
    let loads = |p: &Path| {
        let mut a = null_mut();
        let s = byoc_adapter_load(cp(p).as_ptr(), &mut a);
        byoc_adapter_free(a);
        s == BYOC_OK
    };
    if let Some(p) = std::env::var_os("BYOC_FUZZ_ADAPTER").filter(|p| !p.is_empty()) {
        let p = PathBuf::from(p);
        assert!(loads(&p), "BYOC_FUZZ_ADAPTER={}: {}", p.display(), last_error_text());
        return p;
    }
    let cached = Path::new(env!("CARGO_MANIFEST_DIR")).join(".cache/adapters/astronaut_arkit52.byoc");
    if cached.is_file() && loads(&cached) {
        return cached;
    }
    let why = if cached.is_file() { format!("refused ({})", last_error_text()) } else { "missing".to_string() };
    eprintln!("abi_fuzz: {} {why}: training a tiny adapter instead", cached.display());
    let names: Vec<String> = byoc_core::face::blendshapes::NAMES.iter().map(|s| s.to_string()).collect();
    let dir = tmp.join("fallback_dataset");
    synthetic_dataset(&dir, &names, 20, false);
    let mut d = null_mut();
    must(byoc_dataset_load(cp(&dir).as_ptr(), null(), null(), &mut d), "load the fallback dataset");
    let mut o = sent::<byoc_train_options>();
    must(byoc_train_options_default(&mut o), "train options");
    o.hidden = 16;
    o.max_epochs = 3;
    let mut t = null_mut();
    must(byoc_trainer_new(d, &o, &mut t), "fallback trainer");
    let mut p = sent::<byoc_train_progress>();
    while {
        must(byoc_trainer_step(t, 1, &mut p), "fallback training");
        p.done == 0
    } {}
    let mut a = null_mut();
    must(byoc_trainer_finish(t, &mut a), "fallback adapter");
    let path = tmp.join("fallback.byoc");
    must(byoc_adapter_save(a, cp(&path).as_ptr()), "save the fallback adapter");
    byoc_adapter_free(a);
    byoc_trainer_free(t);
    byoc_dataset_free(d);
    path
}

fn fixtures() -> Fix {
    let tmp = std::env::temp_dir().join(format!("byoc-abi-fuzz-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).unwrap();
    let adapter_path = fuzz_adapter(&tmp);
    // the adapter's names, through the ABI
    let ap = cp(&adapter_path);
    let mut a = null_mut();
    must(byoc_adapter_load(ap.as_ptr(), &mut a), "load the test adapter");
    let mut n = 0;
    must(byoc_adapter_output_count(a, &mut n), "output count");
    let names: Vec<String> = (0..n)
        .map(|i| {
            let mut buf = [0 as c_char; 128];
            must(byoc_adapter_name(a, i, buf.as_mut_ptr(), buf.len(), null_mut()), "name");
            // SAFETY: NUL-terminated by the call.
            unsafe { std::ffi::CStr::from_ptr(buf.as_ptr()) }.to_str().unwrap().to_string()
        })
        .collect();
    byoc_adapter_free(a);
    let photo = image::open(common::photo("obama.jpg")).unwrap().to_rgb8();
    let w = 240;
    let h = (photo.height() as u64 * w as u64 / photo.width() as u64) as u32;
    let small = image::imageops::resize(&photo, w, h, image::imageops::FilterType::Triangle);
    let face = Pic { data: small.into_raw(), w, h, fmt: BYOC_PIXEL_RGB8, bpp: 3 };
    let blank = Pic { data: (0..32 * 32 * 4).map(|i| (i * 7 % 251) as u8).collect(), w: 32, h: 32, fmt: BYOC_PIXEL_RGBA8, bpp: 4 };
    let glb_path = common::sample_character("astronaut_arkit52");
    let glb_bytes = std::fs::read(&glb_path).unwrap();
    let float_path = tmp.join("float_indices.glb");
    std::fs::write(&float_path, glb_with_float_indices(&glb_bytes)).unwrap();
    let dataset_dir = tmp.join("synthetic");
    synthetic_dataset(&dataset_dir, &names, 20, false);
    let dataset_huge_dir = tmp.join("synthetic_huge");
    synthetic_dataset(&dataset_huge_dir, &names, 20, true);
    Fix {
        statuses: header_statuses(),
        home: cp(&common::home()),
        adapter_bytes: std::fs::read(&adapter_path).unwrap(),
        adapter_path: ap,
        names,
        face,
        blank,
        glb: cp(&glb_path),
        glb_bytes,
        glb_float_indices: cp(&float_path),
        dataset_dir,
        dataset_huge_dir,
        shared_save: cp(&tmp.join("shared.byoc")),
        tmp,
    }
}

fn shared_handles(fx: &Fix) -> Shared {
    let mut a = null_mut();
    must(byoc_adapter_load(fx.adapter_path.as_ptr(), &mut a), "shared adapter");
    let mut c = null_mut();
    must(byoc_clip_new(a, null(), &mut c), "shared clip");
    let coefs = vec![0.25f32; fx.names.len()];
    let face = byoc_face { found: 1, rotation: [0.0, 0.0, 0.0, 1.0], ..Default::default() };
    for i in 0..20 {
        must(byoc_clip_push(c, i as f64 / 30.0, &face, coefs.as_ptr(), coefs.len(), null(), 0), "shared clip push");
    }
    let src: Vec<CString> = fx.names.iter().map(|n| cs(n)).collect();
    let mesh: Vec<CString> = fx.names.iter().take(40).map(|n| cs(&n.to_uppercase())).chain([cs("HairFlip")]).collect();
    let sp: Vec<*const c_char> = src.iter().map(|s| s.as_ptr()).collect();
    let mp: Vec<*const c_char> = mesh.iter().map(|s| s.as_ptr()).collect();
    let mut b = null_mut();
    must(byoc_binding_new(sp.as_ptr(), sp.len(), mp.as_ptr(), mp.len(), 100.0, 0.8, &mut b), "shared binding");
    for p in [a as usize, c as usize, b as usize] {
        live().insert(p);
    }
    Shared { adapter: a as usize, clip: c as usize, binding: b as usize, names: fx.names.len(), meshes: mp.len() }
}

/// Addresses of every live handle of every thread: a freed handle's address that a new
/// handle took over is no longer "freed" (the registry cannot tell them apart).
fn live() -> std::sync::MutexGuard<'static, HashSet<usize>> {
    static LIVE: OnceLock<Mutex<HashSet<usize>>> = OnceLock::new();
    LIVE.get_or_init(Default::default).lock().unwrap_or_else(|p| p.into_inner())
}

// ---- the world of one thread -------------------------------------------------------------------

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Kind {
    Adapter,
    Dataset,
    Trainer,
    Binding,
    Clip,
    Feedback,
    Tracker,
    Recording,
}
const KINDS: [Kind; 8] = [Kind::Adapter, Kind::Dataset, Kind::Trainer, Kind::Binding, Kind::Clip, Kind::Feedback, Kind::Tracker, Kind::Recording];

/// What the thread knows of one live handle.
#[derive(Clone, Default)]
struct H {
    p: usize,
    /// adapter / tracker outputs, clip / dataset / feedback blendshapes, binding sources
    n: usize,
    /// binding mesh names, clip frames, dataset samples
    m: usize,
    last_time: f64,
    /// a clip's interpolation
    interp: u32,
    /// an adapter loaded from the real file (its saves always load back)
    pristine: bool,
    /// a dataset whose tracker opens the real models (expensive)
    real_home: bool,
    /// a trainer: stepped at least once / finished / its options' max_epochs, learning rate
    stepped: bool,
    finished: bool,
    max_epochs: u32,
    lr: f32,
    /// a feedback log's path
    path: Option<PathBuf>,
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Role {
    Live,
    Shared,
    Null,
    Freed,
    Wrong,
    Junk,
}

impl Role {
    fn misused(self) -> bool {
        matches!(self, Role::Null | Role::Freed | Role::Wrong | Role::Junk)
    }
}

struct Report {
    calls: u64,
    ops: u64,
    counts: BTreeMap<&'static str, (u64, f64)>,
    known: BTreeMap<&'static str, u64>,
    failures: Vec<String>,
    oracles: BTreeMap<String, u64>,
    seed: u64,
}

struct World<'a> {
    fx: &'a Fix,
    sh: &'a Shared,
    cfg: &'a Config,
    r: Rng,
    seed: u64,
    op: u64,
    calls: u64,
    pools: [Vec<H>; 8],
    dead: [Vec<usize>; 8],
    counts: HashMap<&'static str, (u64, f64)>,
    known: BTreeMap<&'static str, u64>,
    failures: Vec<String>,
    oracles: BTreeMap<String, u64>,
    dir: PathBuf,
    desc: String,
    spent: HashMap<&'static str, u64>,
    junk: Box<[u64; 4]>,
}

/// A call that creates this thread's state from a shared handle: retried while another
/// thread holds the shared one, as a host would, so that the thread's own handles (and
/// so its sequence) never depend on the other threads' timing.
macro_rules! call_retry {
    ($w:expr, $f:ident ( $($a:expr),* $(,)? )) => {{
        let mut tries = 0;
        loop {
            let s = call!($w, $f($($a),*));
            tries += 1;
            if s != BYOC_ERR_BUSY || tries > 100_000 {
                break s;
            }
            std::thread::yield_now();
        }
    }};
}

macro_rules! call {
    ($w:expr, $f:ident ( $($a:expr),* $(,)? )) => {{
        let t0 = Instant::now();
        let r = $f($($a),*);
        $w.count(stringify!($f), t0);
        r
    }};
}

fn kidx(k: Kind) -> usize {
    KINDS.iter().position(|&x| x == k).unwrap()
}

impl<'a> World<'a> {
    fn new(fx: &'a Fix, sh: &'a Shared, cfg: &'a Config, seed: u64, tid: usize) -> World<'a> {
        let dir = fx.tmp.join(format!("t{tid}"));
        std::fs::create_dir_all(&dir).unwrap();
        World {
            fx,
            sh,
            cfg,
            r: Rng::new(seed),
            seed,
            op: 0,
            calls: 0,
            pools: Default::default(),
            dead: Default::default(),
            counts: HashMap::new(),
            known: BTreeMap::new(),
            failures: Vec::new(),
            oracles: BTreeMap::new(),
            dir,
            desc: String::new(),
            spent: HashMap::new(),
            junk: Box::new([0; 4]),
        }
    }

    fn count(&mut self, name: &'static str, t0: Instant) {
        self.calls += 1;
        let e = self.counts.entry(name).or_insert((0, 0.0));
        e.0 += 1;
        e.1 += t0.elapsed().as_secs_f64();
    }

    /// Expensive work (the ONNX models, training, big files) is rationed by call number
    /// only, so that a seed replays the same sequence whatever the run's length.
    fn budget(&mut self, what: &'static str, first: u64, per: u64) -> bool {
        let allowed = first + self.op / per;
        let used = self.spent.entry(what).or_insert(0);
        if *used < allowed {
            *used += 1;
            true
        } else {
            false
        }
    }

    fn enabled(&self, id: &'static str) -> bool {
        self.cfg.enabled.contains(id)
    }

    /// Records a failed oracle, unless a known bug explains it and is not turned on.
    fn fail(&mut self, oracle: &str, known: Option<&'static str>, detail: String) {
        if let Some(id) = known {
            debug_assert!(KNOWN.iter().any(|k| k.id == id), "{id}");
            if !self.enabled(id) {
                *self.known.entry(id).or_insert(0) += 1;
                if self.cfg.verbose {
                    eprintln!("known [{oracle}] ({id}) seed {} op {} call {}: {detail}\n    call: {}", self.seed, self.op, self.calls, self.desc);
                }
                return;
            }
        }
        *self.oracles.entry(oracle.to_string()).or_insert(0) += 1;
        let msg = format!("FAIL [{oracle}] seed {} op {} call {}: {}\n    call: {}", self.seed, self.op, self.calls, detail, self.desc);
        if self.failures.len() < 30 {
            eprintln!("{msg}");
        }
        if self.failures.len() < 200 {
            self.failures.push(msg);
        }
    }

    // ---- handles -----------------------------------------------------------------------

    fn add(&mut self, k: Kind, h: H) {
        if self.cfg.trace {
            eprintln!("trace seed {} op {}: new {k:?} {:#x} from: {}", self.seed, self.op, h.p, self.desc);
        }
        live().insert(h.p);
        self.pools[kidx(k)].push(h);
        // an address a freed handle had is now taken: forget it as "freed"
        let p = self.pools[kidx(k)].last().unwrap().p;
        for d in &mut self.dead {
            d.retain(|&x| x != p);
        }
    }

    fn forget(&mut self, k: Kind, p: usize) {
        if self.cfg.trace {
            eprintln!("trace seed {} op {}: freed {k:?} {p:#x}", self.seed, self.op);
        }
        live().remove(&p);
        self.pools[kidx(k)].retain(|h| h.p != p);
        let d = &mut self.dead[kidx(k)];
        d.push(p);
        if d.len() > 16 {
            d.remove(0);
        }
    }

    fn get(&self, k: Kind, p: usize) -> Option<&H> {
        self.pools[kidx(k)].iter().find(|h| h.p == p)
    }

    fn get_mut(&mut self, k: Kind, p: usize) -> Option<&mut H> {
        self.pools[kidx(k)].iter_mut().find(|h| h.p == p)
    }

    fn shared_of(&self, k: Kind) -> Option<usize> {
        match k {
            Kind::Adapter => Some(self.sh.adapter),
            Kind::Clip => Some(self.sh.clip),
            Kind::Binding => Some(self.sh.binding),
            _ => None,
        }
    }

    /// A handle argument of kind `k`: mostly one of this thread's, sometimes a shared
    /// one, sometimes a misuse.
    fn pick(&mut self, k: Kind, shared_ok: bool) -> (usize, Role) {
        let roll = self.r.below(100);
        let pool = &self.pools[kidx(k)];
        if roll < 72 && !pool.is_empty() {
            let i = self.r.below(pool.len());
            return (pool[i].p, Role::Live);
        }
        if roll < 84 && shared_ok {
            if let Some(p) = self.shared_of(k) {
                return (p, Role::Shared);
            }
        }
        match self.r.below(4) {
            0 => (0, Role::Null),
            1 => {
                let d = &self.dead[kidx(k)];
                if !d.is_empty() {
                    let p = d[self.r.below(d.len())];
                    if !live().contains(&p) {
                        return (p, Role::Freed);
                    }
                }
                (0, Role::Null)
            }
            2 => {
                let others: Vec<usize> = KINDS.iter().filter(|&&o| o != k).flat_map(|&o| self.pools[kidx(o)].iter().map(|h| h.p)).collect();
                if others.is_empty() {
                    (0, Role::Null)
                } else {
                    (others[self.r.below(others.len())], Role::Wrong)
                }
            }
            _ => {
                let choices = [1usize, 0x10, 0xdead_beef, usize::MAX, self.junk.as_ptr() as usize, &self.desc as *const String as usize];
                (self.r.pick(&choices), Role::Junk)
            }
        }
    }

    fn meta(&self, k: Kind, p: usize, role: Role) -> H {
        match role {
            Role::Live => self.get(k, p).cloned().unwrap_or_default(),
            Role::Shared => H { p, n: self.sh.names, m: if k == Kind::Binding { self.sh.meshes } else { 0 }, ..Default::default() },
            _ => H::default(),
        }
    }

    // ---- the generic oracles -----------------------------------------------------------

    /// Checks a status; returns whether it is `BYOC_OK`. `roles`: the handle arguments the
    /// call requires; `panic_known`: a known bug that explains a panic here.
    fn status(&mut self, s: byoc_status, roles: &[Role], panic_known: Option<&'static str>) -> bool {
        let raw = s as u32;
        if self.cfg.trace {
            let e = if s == BYOC_OK { String::new() } else { format!(" ({})", last_error_text()) };
            eprintln!("trace seed {} op {}: -> {s:?}{e} for {}", self.seed, self.op, self.desc.chars().take(160).collect::<String>());
        }
        if !self.fx.statuses.contains(&raw) {
            self.fail("status-in-enum", None, format!("status {raw} is not a value of the header's enum"));
        }
        if s == BYOC_ERR_PANIC {
            let msg = last_error_text();
            self.fail("no-panic", panic_known, format!("BYOC_ERR_PANIC: {msg}"));
        }
        let misused = roles.iter().any(|r| r.misused());
        if misused && s == BYOC_OK {
            self.fail("misuse-refused", None, format!("BYOC_OK with a handle argument {roles:?}"));
        }
        if !misused {
            if s == BYOC_ERR_BAD_HANDLE {
                self.fail("live-handle-accepted", None, format!("BYOC_ERR_BAD_HANDLE for live handles {roles:?}: {}", last_error_text()));
            }
            if s == BYOC_ERR_BUSY && !roles.contains(&Role::Shared) {
                self.fail("busy-only-when-shared", None, format!("BYOC_ERR_BUSY on handles no other thread uses {roles:?}"));
            }
        }
        if s != BYOC_OK {
            self.check_last_error();
        }
        s == BYOC_OK
    }

    /// After a failure: a non-empty, NUL-terminated UTF-8 message; a shorter buffer gets
    /// a prefix cut at a character boundary, and nothing past the length given.
    fn check_last_error(&mut self) {
        let n = call!(self, byoc_last_error(null_mut(), 0));
        if n < 2 {
            self.fail("last-error", None, "empty message after a failure".into());
            return;
        }
        let mut buf = vec![SENT; n + 8];
        let m = call!(self, byoc_last_error(buf.as_mut_ptr() as *mut c_char, n));
        let text = &buf[..n - 1];
        if m != n || buf[n - 1] != 0 || text.contains(&0) || std::str::from_utf8(text).is_err() || buf[n..].iter().any(|&b| b != SENT) {
            self.fail("last-error", None, format!("malformed message (size {n}, then {m}): {:?}", String::from_utf8_lossy(&buf)));
            return;
        }
        if n > 2 && self.r.chance(0.2) {
            let k = 1 + self.r.below(n - 1);
            let mut short = vec![SENT; k + 8];
            let m2 = call!(self, byoc_last_error(short.as_mut_ptr() as *mut c_char, k));
            let end = short.iter().position(|&b| b == 0);
            let ok = m2 == n && end.is_some_and(|e| e < k && text.starts_with(&short[..e]) && std::str::from_utf8(&short[..e]).is_ok() && e + 4 > k.min(n - 1)) && short[k..].iter().all(|&b| b == SENT);
            if !ok {
                self.fail("last-error", None, format!("truncated to {k} of {n}: {:?}", String::from_utf8_lossy(&short)));
            }
        }
    }

    fn finite(&mut self, what: &str, v: &[f32], known: Option<&'static str>) {
        if let Some(i) = v.iter().position(|x| !x.is_finite()) {
            self.fail("finite-on-success", known, format!("{what}[{i}] = {} with BYOC_OK", v[i]));
        }
    }

    fn untouched(&mut self, what: &str, ok: bool) {
        if !ok {
            self.fail("untouched-on-failure", None, format!("{what} was written by a call that failed"));
        }
    }

    fn handle_out<T>(&mut self, ok: bool, out: *mut T, given: bool) -> Option<usize> {
        let p = out as usize;
        if !given {
            return None;
        }
        if ok {
            if p == SENT_PTR || p == 0 {
                self.fail("out-on-success", None, "BYOC_OK but *out not set".into());
                return None;
            }
            Some(p)
        } else {
            self.untouched("*out", p == SENT_PTR);
            None
        }
    }

    // ---- inputs ---------------------------------------------------------------------------

    fn path(&mut self, own: &Path) -> (CString, bool) {
        match self.r.below(14) {
            0 => (cs(""), false),
            1 => (cp(&self.dir), false),
            2 => (cs("/proc/byoc-fuzz/x"), false),
            3 => (cs("/nonexistent-byoc-fuzz/dir/file"), false),
            4 => (CString::new(vec![b'/', b't', b'm', b'p', b'/', 0xff, 0xfe]).unwrap(), false),
            _ => (cp(own), true),
        }
    }

    fn features(&mut self) -> Vec<f32> {
        let mut v: Vec<f32> = (0..BYOC_FEATURE_LEN).map(|_| self.r.f32(-0.05, 0.05)).collect();
        if self.r.chance(0.15) {
            let k = 1 + self.r.below(3);
            for _ in 0..k {
                let i = self.r.below(v.len());
                v[i] = self.r.pick(NASTY_F32);
            }
        }
        v
    }

    fn coefs(&mut self, n: usize) -> Vec<f32> {
        let mut v: Vec<f32> = (0..n).map(|_| if self.r.chance(0.5) { 0.0 } else { self.r.f32(0.0, 1.0) }).collect();
        if n > 0 && self.r.chance(0.1) {
            let i = self.r.below(n);
            v[i] = self.r.pick(NASTY_F32);
        }
        v
    }

    fn smoothing(&mut self) -> byoc_smoothing {
        let mut s: byoc_smoothing = unsafe { std::mem::zeroed() };
        let d = sent::<byoc_smoothing>();
        let _ = d;
        let kind = if self.r.chance(0.05) { 3 + self.r.below(5) as u32 } else { self.r.below(3) as u32 };
        s.kind = kind;
        s.min_cutoff = nasty_f32(&mut self.r, 1.0);
        s.beta = nasty_f32(&mut self.r, 0.5);
        s.d_cutoff = nasty_f32(&mut self.r, 1.0);
        s.head_min_cutoff = nasty_f32(&mut self.r, 1.0);
        s.head_beta = nasty_f32(&mut self.r, 0.5);
        s.ema_expression = nasty_f32(&mut self.r, 0.6);
        s.ema_head = nasty_f32(&mut self.r, 0.8);
        s
    }

    fn clip_options(&mut self) -> Option<byoc_clip_options> {
        if self.r.chance(0.3) {
            return None;
        }
        if self.r.chance(0.3) {
            // the defaults, as a host starts from them
            let null_out = self.r.chance(0.1);
            let mut o = sent::<byoc_clip_options>();
            let s = call!(self, byoc_clip_options_default(if null_out { null_mut() } else { &mut o }));
            if self.status(s, &[], None) {
                let sm = o.smoothing;
                if o.key_every == 0 || o.interpolation > 2 || sm.kind > 2 || ![sm.min_cutoff, sm.beta, sm.d_cutoff, sm.head_min_cutoff, sm.head_beta, sm.ema_expression, sm.ema_head].iter().all(|v| v.is_finite()) {
                    self.fail("defaults", None, "default clip options out of range".into());
                }
                return Some(o);
            }
            self.untouched("clip options", is_sent(&o));
        }
        let key_every = self.r.pick(&[1u32, 2, 5, 5, 5, 10, 0, u32::MAX]);
        let interpolation = if self.r.chance(0.05) { 7 } else { self.r.below(3) as u32 };
        let smoothing = if self.r.chance(0.5) { let mut s = self.smoothing(); s.kind = 0; s } else { self.smoothing() };
        Some(byoc_clip_options { key_every, interpolation, smoothing })
    }

    fn face(&mut self) -> byoc_face {
        let mut f = byoc_face { found: 1, score: 0.9, rotation: [0.0, 0.0, 0.0, 1.0], scale: 50.0, ..Default::default() };
        match self.r.below(12) {
            0 => f.found = 0,
            1 => f.found = 2 + self.r.below(3) as u32,
            2 => f.rotation = [0.0; 4],
            3 => f.rotation[self.r.below(4)] = self.r.pick(NASTY_F32),
            4 => f.yaw = self.r.pick(NASTY_F32),
            5 => {
                let q = [self.r.f32(-1.0, 1.0), self.r.f32(-1.0, 1.0), self.r.f32(-1.0, 1.0), self.r.f32(-1.0, 1.0)];
                f.rotation = q;
            }
            _ => {}
        }
        f
    }

    /// A frame: the face photo, a small blank picture, or one the ABI must refuse. Valid
    /// pictures cost model runs, so they come only when `allow_valid`.
    fn frame(&mut self, allow_face: bool, allow_blank: bool) -> (Option<byoc_frame>, &'static str) {
        let fx = self.fx;
        if allow_face {
            return (Some(fx.face.view()), "face");
        }
        if allow_blank {
            let mut f = fx.blank.view();
            f.bottom_up = self.r.below(2) as u32;
            return (Some(f), "blank");
        }
        let mut f = fx.blank.view();
        let what = match self.r.below(9) {
            0 => return (None, "NULL"),
            1 => {
                f.data_len -= 1 + self.r.below(100);
                "short data"
            }
            2 => {
                f.stride = f.width * 4 - 1;
                "stride below a row"
            }
            3 => {
                f.width = 0;
                "zero width"
            }
            4 => {
                f.format = 3 + self.r.below(100) as u32;
                "unknown format"
            }
            5 => {
                f.bottom_up = 2;
                "bottom_up 2"
            }
            6 => {
                f.data = null();
                "NULL data"
            }
            7 => {
                f.width = u32::MAX;
                f.height = u32::MAX;
                f.stride = u32::MAX;
                "huge dimensions"
            }
            _ => {
                f.data_len = 0;
                "empty"
            }
        };
        (Some(f), what)
    }

    // ---- the ops ---------------------------------------------------------------------------

    fn step(&mut self) {
        self.op += 1;
        // each op draws from its own stream: what a shared handle answered (BUSY, another
        // thread's frames) never shifts the ops after it
        self.r = Rng::new(self.seed.wrapping_mul(0x0100_0000_01B3) ^ self.op.wrapping_mul(0x9E37_79B9_7F4A_7C15));
        // (weight, op)
        type Op<'b> = fn(&mut World<'b>);
        let ops: &[(u32, Op<'a>)] = &[
            (3, World::op_library),
            (3, World::op_adapter_load),
            (2, World::op_adapter_save),
            (3, World::op_free),
            (4, World::op_adapter_queries),
            (8, World::op_adapter_predict),
            (1, World::op_adapter_finetune),
            (3, World::op_dataset_new),
            (2, World::op_dataset_load),
            (6, World::op_dataset_queries),
            (2, World::op_dataset_frames),
            (1, World::op_dataset_save),
            (1, World::op_dataset_face_library),
            (1, World::op_dataset_mesh),
            (3, World::op_trainer),
            (3, World::op_binding_new),
            (8, World::op_binding_queries),
            (4, World::op_clip_new),
            (10, World::op_clip_push),
            (14, World::op_clip_queries),
            (8, World::op_clip_edit),
            (2, World::op_clip_files),
            (2, World::op_feedback),
            (2, World::op_tracker_new),
            (7, World::op_tracker),
            (2, World::op_recording_new),
            (5, World::op_recording),
        ];
        let total: u32 = ops.iter().map(|o| o.0).sum();
        let mut x = self.r.below(total as usize) as u32;
        for (w, f) in ops {
            if x < *w {
                f(self);
                return;
            }
            x -= w;
        }
    }

    fn op_library(&mut self) {
        match self.r.below(12) {
            10 | 11 => {
                let n = call!(self, byoc_range_expression_count());
                let index = if self.r.chance(0.8) { self.r.below(n.max(1)) } else { n + self.r.below(3) };
                let (nl, pl) = (self.r.pick(&[0usize, 1, 4, 16, 64]), self.r.pick(&[0usize, 1, 8, 64, 200]));
                let (mut name, mut prompt) = (vec![SENT; nl + 4], vec![SENT; pl + 4]);
                let (mut nn, mut pn) = (SENT_PTR, SENT_PTR);
                self.desc = format!("byoc_range_expression({index} of {n}, name[{nl}], prompt[{pl}])");
                let s = call!(self, byoc_range_expression(index, name.as_mut_ptr() as *mut c_char, nl, &mut nn, prompt.as_mut_ptr() as *mut c_char, pl, &mut pn));
                if self.status(s, &[], None) {
                    let fits = |b: &[u8], len: usize, need: usize| need <= len && b[need - 1] == 0 && b[len..].iter().all(|&x| x == SENT) && std::str::from_utf8(&b[..need - 1]).is_ok();
                    if index >= n || !fits(&name, nl, nn) || !fits(&prompt, pl, pn) {
                        self.fail("range-expression", None, format!("expression {index} of {n}: sizes {nn} / {pn} in buffers of {nl} / {pl}"));
                    }
                } else if index < n && (nn == SENT_PTR || pn == SENT_PTR) {
                    self.fail("range-expression", None, "the sizes needed were not given".into());
                }
            }
            0..=3 => {
                self.desc = "byoc_abi_version()".into();
                let v = call!(self, byoc_abi_version());
                if !header().contains(&format!("#define BYOC_ABI_VERSION {v}")) {
                    self.fail("abi-version", None, format!("{v} is not the header's version"));
                }
            }
            4..=8 => {
                let len = self.r.pick(&[0usize, 1, 2, 3, 7, 64, 1000]);
                let null_buf = self.r.chance(0.2);
                self.desc = format!("byoc_last_error(buf {}, {len})", if null_buf { "NULL" } else { "sentinel" });
                let mut buf = vec![SENT; len + 8];
                let p = if null_buf { null_mut() } else { buf.as_mut_ptr() as *mut c_char };
                let n = call!(self, byoc_last_error(p, len));
                if n == 0 {
                    self.fail("last-error", None, "size 0".into());
                }
                if null_buf || len == 0 {
                    if buf.iter().any(|&b| b != SENT) {
                        self.fail("last-error", None, "wrote into a buffer it was told is empty or NULL".into());
                    }
                } else {
                    let end = buf.iter().position(|&b| b == 0);
                    let ok = end.is_some_and(|e| e < len && e <= n - 1 && std::str::from_utf8(&buf[..e]).is_ok()) && buf[len..].iter().all(|&b| b == SENT);
                    if !ok {
                        self.fail("last-error", None, format!("malformed: {:?}", String::from_utf8_lossy(&buf)));
                    }
                }
            }
            _ => {
                if self.budget("debug_panic", 2, 10_000) {
                    self.desc = "byoc_debug_panic()".into();
                    let s = call!(self, byoc_debug_panic());
                    if s != BYOC_ERR_PANIC || !last_error_text().contains("byoc_debug_panic") {
                        self.fail("debug-panic", None, format!("{s:?}: {}", last_error_text()));
                    }
                    // the library stays usable
                    let mut o = sent::<byoc_clip_options>();
                    let s = call!(self, byoc_clip_options_default(&mut o));
                    self.status(s, &[], None);
                }
            }
        }
    }

    /// `BYOC_OK` handles go into the pool; at most a few per kind stay alive.
    fn too_many(&self, k: Kind) -> bool {
        self.pools[kidx(k)].len() >= 6
    }

    fn adapter_outputs(&mut self, p: usize) -> usize {
        let mut n = SENT_PTR;
        let s = call!(self, byoc_adapter_output_count(p as *const byoc_adapter, &mut n));
        self.status(s, &[Role::Live], None);
        if n == SENT_PTR {
            0
        } else {
            n
        }
    }

    fn corrupt(&mut self, bytes: &[u8]) -> Vec<u8> {
        let mut b = bytes.to_vec();
        match self.r.below(6) {
            0 => b.truncate(self.r.below(b.len().max(1))),
            1 => {
                for _ in 0..1 + self.r.below(8) {
                    if !b.is_empty() {
                        let i = self.r.below(b.len());
                        b[i] ^= 1 << self.r.below(8);
                    }
                }
            }
            2 => {
                let i = self.r.below(b.len().max(1));
                let junk: Vec<u8> = (0..1 + self.r.below(64)).map(|_| self.r.u64() as u8).collect();
                b.splice(i.min(b.len())..i.min(b.len()), junk);
            }
            3 => b.clear(),
            4 => {
                let i = self.r.below(b.len().max(1)).min(b.len());
                let j = (i + 1 + self.r.below(64)).min(b.len());
                for x in &mut b[i..j] {
                    *x = 0xff;
                }
            }
            _ => {
                // a number in a text file swapped for another
                let text = String::from_utf8_lossy(&b).into_owned();
                let digits: Vec<usize> = text.char_indices().filter(|(_, c)| c.is_ascii_digit()).map(|(i, _)| i).collect();
                if !digits.is_empty() {
                    let i = digits[self.r.below(digits.len())];
                    let repl = self.r.pick(&["-1", "1e999", "null", "NaN", "99999999999999999999", "0", "\"x\""]);
                    let mut t = text.clone();
                    t.replace_range(i..i + 1, repl);
                    b = t.into_bytes();
                }
            }
        }
        b
    }

    fn op_adapter_load(&mut self) {
        let fx = self.fx;
        let which = self.r.below(10);
        let path = match which {
            0..=3 => fx.adapter_path.clone(),
            4 => cp(&self.dir.join(format!("a{}.byoc", self.r.below(3)))),
            5..=7 => {
                let b = self.corrupt(&fx.adapter_bytes);
                let p = self.dir.join("corrupt.byoc");
                std::fs::write(&p, b).unwrap();
                cp(&p)
            }
            _ => self.path(&self.dir.join("missing.byoc")).0,
        };
        let null_path = self.r.chance(0.03);
        let null_out = self.r.chance(0.03);
        let mut out: *mut byoc_adapter = SENT_PTR as *mut _;
        self.desc = format!("byoc_adapter_load({:?}, {})", if null_path { "NULL".into() } else { path.to_string_lossy().into_owned() }, if null_out { "NULL" } else { "&out" });
        let s = call!(self, byoc_adapter_load(if null_path { null() } else { path.as_ptr() }, if null_out { null_mut() } else { &mut out }));
        let ok = self.status(s, &[], None);
        if let Some(p) = self.handle_out(ok, out, !null_out) {
            let n = self.adapter_outputs(p);
            self.add(Kind::Adapter, H { p, n, pristine: which <= 3 && !null_path, ..Default::default() });
            if which >= 5 && which <= 7 {
                // a damaged file the loader accepted must still give finite answers
                self.probe_predict(p);
            }
            if self.too_many(Kind::Adapter) {
                self.free_one(Kind::Adapter);
            }
        }
    }

    fn free_one(&mut self, k: Kind) {
        let pool = &self.pools[kidx(k)];
        if pool.is_empty() {
            return;
        }
        let p = pool[self.r.below(pool.len())].p;
        self.free_raw(k, p);
        self.forget(k, p);
    }

    fn free_raw(&mut self, k: Kind, p: usize) {
        match k {
            Kind::Adapter => call!(self, byoc_adapter_free(p as *mut _)),
            Kind::Dataset => call!(self, byoc_dataset_free(p as *mut _)),
            Kind::Trainer => call!(self, byoc_trainer_free(p as *mut _)),
            Kind::Binding => call!(self, byoc_binding_free(p as *mut _)),
            Kind::Clip => call!(self, byoc_clip_free(p as *mut _)),
            Kind::Feedback => call!(self, byoc_feedback_free(p as *mut _)),
            Kind::Tracker => call!(self, byoc_tracker_free(p as *mut _)),
            Kind::Recording => call!(self, byoc_recording_free(p as *mut _)),
        }
    }

    /// A cheap call on a handle: `BYOC_ERR_BAD_HANDLE` when it is not a live one.
    fn alive(&mut self, k: Kind, p: usize) -> bool {
        let mut n = 0usize;
        let s = match k {
            Kind::Adapter => call!(self, byoc_adapter_output_count(p as *const _, &mut n)),
            Kind::Dataset => call!(self, byoc_dataset_blendshape_count(p as *const _, &mut n)),
            Kind::Trainer => call!(self, byoc_trainer_step(p as *mut _, 0, null_mut())),
            Kind::Binding => call!(self, byoc_binding_counts(p as *const _, &mut n, null_mut(), null_mut())),
            Kind::Clip => call!(self, byoc_clip_frame_count(p as *const _, &mut n)),
            // the log is checked before the (NULL) clip
            Kind::Feedback => call!(self, byoc_clip_undo(null_mut(), p as *mut _, null_mut())),
            Kind::Tracker => call!(self, byoc_tracker_output_count(p as *const _, &mut n)),
            Kind::Recording => call!(self, byoc_recording_counts(p as *const _, &mut n, null_mut())),
        };
        s != BYOC_ERR_BAD_HANDLE
    }

    fn op_free(&mut self) {
        let k = KINDS[self.r.below(KINDS.len())];
        if self.r.chance(0.6) {
            if !self.pools[kidx(k)].is_empty() {
                self.desc = format!("free a live {k:?}");
                self.free_one(k);
            }
            return;
        }
        let (p, role) = self.pick(k, false);
        self.desc = format!("byoc_{k:?}_free({p:#x} {role:?})");
        self.free_raw(k, p);
        match role {
            Role::Live => self.forget(k, p),
            Role::Wrong => {
                // freeing through another kind's free must not free it
                let owner = KINDS.iter().copied().find(|&o| self.get(o, p).is_some());
                if let Some(o) = owner {
                    if !self.alive(o, p) {
                        self.fail("wrong-kind-free-ignored", None, format!("a {o:?} handle died when passed to the {k:?} free"));
                        self.forget(o, p);
                    }
                }
            }
            Role::Freed => {
                // a double free is ignored; and the address is still not a live handle
                if self.alive(k, p) && !live().contains(&p) {
                    self.fail("freed-handle-detected", None, format!("a freed {k:?} handle answers as live"));
                }
            }
            _ => {}
        }
    }

    fn op_adapter_save(&mut self) {
        let fx = self.fx;
        let (a, role) = self.pick(Kind::Adapter, true);
        // every thread saves its copies of the real adapter (whose files always load) to
        // one path: concurrent saves from different handles (item 3)
        let h = self.meta(Kind::Adapter, a, role);
        let pristine = role == Role::Shared || role == Role::Live && h.pristine;
        let shared_path = pristine && self.r.chance(0.4);
        let k = self.r.below(3);
        let (path, own) = if shared_path { (fx.shared_save.clone(), false) } else { self.path(&self.dir.join(format!("a{k}.byoc"))) };
        self.desc = format!("byoc_adapter_save({a:#x} {role:?}, {path:?})");
        let s = call!(self, byoc_adapter_save(a as *const _, path.as_ptr()));
        if shared_path && (s == BYOC_ERR_IO || s == BYOC_ERR_FORMAT) && !role.misused() {
            // two threads saving to one path at once
            let e = last_error_text();
            self.fail("atomic-save", None, format!("{s:?}: {e}"));
            return;
        }
        let ok = self.status(s, &[role], None);
        if ok && shared_path {
            // whatever another thread is doing, the file is an old one or a new one
            let mut b = SENT_PTR as *mut byoc_adapter;
            let s = call!(self, byoc_adapter_load(path.as_ptr(), &mut b));
            if s == BYOC_OK {
                call!(self, byoc_adapter_free(b));
            } else {
                let e = last_error_text();
                self.fail("atomic-save", None, format!("a load of the shared file during saves: {s:?}: {e}"));
            }
        }
        if ok && own && self.r.chance(0.5) {
            self.adapter_roundtrip(a, role, Path::new(path.to_str().unwrap()));
        }
    }

    fn probe(&self) -> Vec<f32> {
        (0..BYOC_FEATURE_LEN).map(|i| ((i * 37 % 101) as f32 - 50.0) * 1e-3).collect()
    }

    /// Predicts on a fixed input; checks finiteness; returns the output bits.
    fn probe_predict(&mut self, a: usize) -> Option<Vec<u32>> {
        let n = self.adapter_outputs(a);
        let x = self.probe();
        let mut out = Buf::new(n);
        let s = call!(self, byoc_adapter_predict(a as *const _, x.as_ptr(), x.len(), null(), out.f32p(), n));
        if s != BYOC_OK {
            if s != BYOC_ERR_BUSY {
                self.fail("predict-probe", None, format!("{s:?}: {}", last_error_text()));
            }
            return None;
        }
        let v = out.f32s(n);
        self.finite("predict(probe)", &v, None);
        Some(v.iter().map(|x| x.to_bits()).collect())
    }

    fn metrics_bits(&mut self, a: usize) -> Option<Vec<u64>> {
        let mut m = byoc_adapter_metrics::default();
        let s = call!(self, byoc_adapter_get_metrics(a as *const _, &mut m));
        if s != BYOC_OK {
            return None;
        }
        // an unknown figure (NaN) is saved as null and reads back as NaN: any NaN is as good
        let bits = |v: &f64| if v.is_nan() { f64::NAN.to_bits() } else { v.to_bits() };
        Some(vec![m.test_mae, m.baseline_mae, m.zero_mae, m.ratio, m.active_mae, m.false_activation, m.mean_r, m.key_r, m.val_mae].iter().map(bits).chain([m.epochs as u64, m.test_samples as u64, m.finetunes as u64]).collect())
    }

    fn adapter_roundtrip(&mut self, a: usize, role: Role, path: &Path) {
        let mut b: *mut byoc_adapter = SENT_PTR as *mut _;
        let cpath = cp(path);
        let s = call!(self, byoc_adapter_load(cpath.as_ptr(), &mut b));
        if s != BYOC_OK {
            let e = last_error_text();
            self.fail("save-load-roundtrip", None, format!("a saved adapter does not load: {s:?}: {e}"));
            return;
        }
        let b = b as usize;
        let path2 = path.with_extension("again.byoc");
        let s = call!(self, byoc_adapter_save(b as *const _, cp(&path2).as_ptr()));
        if self.status(s, &[Role::Live], None) {
            let (x, y) = (std::fs::read(path).unwrap_or_default(), std::fs::read(&path2).unwrap_or_default());
            if x != y {
                self.fail("save-load-roundtrip", None, format!("save(load(file)) differs from the file ({} vs {} bytes)", x.len(), y.len()));
            }
        }
        if role == Role::Live {
            let (p1, p2) = (self.probe_predict(a), self.probe_predict(b));
            if p1.is_some() && p2.is_some() && p1 != p2 {
                self.fail("save-load-roundtrip", None, "the loaded adapter predicts differently".into());
            }
            let (m1, m2) = (self.metrics_bits(a), self.metrics_bits(b));
            if m1 != m2 {
                self.fail("save-load-roundtrip", None, format!("metrics differ after a round trip: {m1:?} vs {m2:?}"));
            }
        }
        call!(self, byoc_adapter_free(b as *mut _));
    }

    fn op_adapter_queries(&mut self) {
        let (a, role) = self.pick(Kind::Adapter, true);
        let h = self.meta(Kind::Adapter, a, role);
        match self.r.below(3) {
            0 => {
                let null_out = self.r.chance(0.1);
                let mut n = SENT_PTR;
                self.desc = format!("byoc_adapter_output_count({a:#x} {role:?}, {})", if null_out { "NULL" } else { "&n" });
                let s = call!(self, byoc_adapter_output_count(a as *const _, if null_out { null_mut() } else { &mut n }));
                if self.status(s, &[role], None) {
                    if !role.misused() && role == Role::Live && n != h.n {
                        self.fail("output-count", None, format!("{n} outputs, {} when created", h.n));
                    }
                } else {
                    self.untouched("*out", n == SENT_PTR);
                }
            }
            1 => {
                let index = if self.r.chance(0.8) { self.r.below(h.n + 2) } else { self.r.pick(&[usize::MAX, 1 << 40]) };
                self.name_call(Kind::Adapter, a, role, index);
            }
            _ => {
                let null_out = self.r.chance(0.1);
                let mut m = sent::<byoc_adapter_metrics>();
                self.desc = format!("byoc_adapter_get_metrics({a:#x} {role:?})");
                let s = call!(self, byoc_adapter_get_metrics(a as *const _, if null_out { null_mut() } else { &mut m }));
                if !self.status(s, &[role], None) {
                    self.untouched("metrics", is_sent(&m));
                }
                // (undefined figures are documented as NaN: no finiteness check here)
            }
        }
    }

    /// byoc_adapter_name / byoc_dataset_name or byoc_dataset_left_out / byoc_clip_name.
    fn name_call(&mut self, k: Kind, p: usize, role: Role, index: usize) {
        let cap = self.r.pick(&[0usize, 1, 4, 8, 64]);
        let len = if self.r.chance(0.2) { self.r.below(cap + 1) } else { cap };
        let null_buf = self.r.chance(0.1);
        let null_needed = self.r.chance(0.3);
        let mut buf = vec![SENT; cap + 8];
        let mut needed = SENT_PTR;
        let bp = if null_buf { null_mut() } else { buf.as_mut_ptr() as *mut c_char };
        let np = if null_needed { null_mut() } else { &mut needed as *mut usize };
        // a dataset's reason for leaving a blendshape out is copied as its name is
        let left_out = k == Kind::Dataset && self.r.chance(0.5);
        let what = if left_out { "left_out" } else { "name" };
        self.desc = format!("byoc_{k:?}_{what}({p:#x} {role:?}, {index}, buf {}, {len}, needed {})", if null_buf { "NULL" } else { "sentinel" }, if null_needed { "NULL" } else { "&n" });
        let s = match k {
            Kind::Adapter => call!(self, byoc_adapter_name(p as *const _, index, bp, len, np)),
            Kind::Dataset if left_out => call!(self, byoc_dataset_left_out(p as *const _, index, bp, len, np)),
            Kind::Dataset => call!(self, byoc_dataset_name(p as *const _, index, bp, len, np)),
            _ => call!(self, byoc_clip_name(p as *const _, index, bp, len, np)),
        };
        let ok = self.status(s, &[role], None);
        if ok {
            let end = buf.iter().position(|&b| b == 0);
            let good = end.is_some_and(|e| e < len && std::str::from_utf8(&buf[..e]).is_ok() && (null_needed || needed == e + 1)) && buf[len..].iter().all(|&b| b == SENT);
            if !good {
                self.fail("name", None, format!("malformed name (needed {needed}): {:?}", String::from_utf8_lossy(&buf)));
            }
        } else {
            self.untouched("name buffer", buf.iter().all(|&b| b == SENT));
            if s == BYOC_ERR_BUFFER_TOO_SMALL {
                if !null_needed && (needed == SENT_PTR || needed <= len && !null_buf) {
                    self.fail("name", None, format!("BUFFER_TOO_SMALL but needed = {needed:#x} for a buffer of {len}"));
                }
            } else {
                self.untouched("*needed", needed == SENT_PTR);
            }
        }
    }

    fn op_adapter_predict(&mut self) {
        let (a, role) = self.pick(Kind::Adapter, true);
        let h = self.meta(Kind::Adapter, a, role);
        let x = self.features();
        let fl = if self.r.chance(0.85) {
            x.len()
        } else {
            // the ABI knows the length it needs and checks it before reading
            lying_len(&mut self.r, x.len(), x.len(), 4)
        };
        let null_x = self.r.chance(0.03);
        let pose: Option<[f32; 3]> = match self.r.below(4) {
            0 => None,
            1 => Some([nasty_f32(&mut self.r, 5.0), nasty_f32(&mut self.r, -3.0), nasty_f32(&mut self.r, 0.5)]),
            _ => Some([self.r.f32(-30.0, 30.0), self.r.f32(-20.0, 20.0), self.r.f32(-10.0, 10.0)]),
        };
        let need = h.n;
        let cap = need + 4;
        let mut out = Buf::new(cap);
        let ol = if self.r.chance(0.85) { need } else { lying_len(&mut self.r, need, cap, 4) };
        let (op, what) = match self.r.below(20) {
            0 => (null_mut(), "NULL"),
            1 => (out.misaligned(), "misaligned"),
            _ => (out.f32p(), "buf"),
        };
        let extreme = x.iter().chain(pose.iter().flatten()).any(|v| v.abs() > 1e30 && v.is_finite());
        self.desc = format!("byoc_adapter_predict({a:#x} {role:?}, features[{fl}]{}{}, pose {pose:?}, out {what}[{ol}])", if null_x { " NULL" } else { "" }, if extreme { " with extreme values" } else { "" });
        let pp = pose.as_ref().map_or(null(), |p| p.as_ptr());
        let s = call!(self, byoc_adapter_predict(a as *const _, if null_x { null() } else { x.as_ptr() }, fl, pp, op, ol));
        if self.status(s, &[role], None) {
            let v = out.f32s(need);
            self.finite("predict out", &v, None);
            if !out.untouched_from(need) {
                self.fail("no-write-past-needed", None, format!("predict wrote past its {need} outputs"));
            }
            // values of a clamping adapter
        } else {
            self.untouched("predict out", out.untouched());
        }
    }

    fn op_adapter_finetune(&mut self) {
        let expensive = self.budget("finetune", 3, 1_500);
        let (a, role) = self.pick(Kind::Adapter, false);
        let logs: Vec<PathBuf> = (0..3).map(|i| self.dir.join(format!("f{i}.jsonl"))).collect();
        let (mut log, _) = if self.r.chance(0.7) { (cp(&logs[self.r.below(3)]), true) } else { self.path(&self.dir.join("nolog.jsonl")) };
        if expensive && role == Role::Live && self.r.chance(0.5) {
            // a log that surely holds samples for this adapter, through the ABI
            if let Some(p) = self.feedback_for(a) {
                log = cp(&p);
            }
        }
        // rehearsal: none, one of ours, or the dataset with one huge feature (item 2)
        let (reh, reh_role) = match self.r.below(4) {
            0 => (0, Role::Live),
            1 => self.pick(Kind::Dataset, false),
            _ => {
                let huge = self.r.chance(0.5);
                let dir = if huge { &self.fx.dataset_huge_dir } else { &self.fx.dataset_dir };
                let mut d: *mut byoc_dataset = SENT_PTR as *mut _;
                let s = call!(self, byoc_dataset_load(cp(dir).as_ptr(), null(), null(), &mut d));
                let ok = self.status(s, &[], None);
                if ok && huge {
                    // beyond MAX_FEATURE_MAGNITUDE: what trained to NaN and broke fine-tunes
                    self.fail("limits", None, "a dataset holding a huge feature loaded".into());
                }
                if ok {
                    self.add(Kind::Dataset, H { p: d as usize, n: self.fx.names.len(), m: 20, ..Default::default() });
                    (d as usize, Role::Live)
                } else {
                    (0, Role::Live)
                }
            }
        };
        let epochs = if expensive { self.r.pick(&[1u32, 2, 3, 0]) } else { 1 };
        let live_adapter = role == Role::Live;
        if !expensive && live_adapter {
            // a real fine-tune only within the budget: spoil the log path instead
            return;
        }
        let before = if live_adapter { self.probe_predict(a) } else { None };
        let null_report = self.r.chance(0.2);
        let mut rep = sent::<byoc_finetune_report>();
        self.desc = format!("byoc_adapter_finetune({a:#x} {role:?}, {log:?}, rehearsal {reh:#x} {reh_role:?}, {epochs})");
        let s = call!(self, byoc_adapter_finetune(a as *mut _, log.as_ptr(), reh as *const _, epochs, if null_report { null_mut() } else { &mut rep }));
        let roles = if reh == 0 { vec![role] } else { vec![role, reh_role] };
        if self.status(s, &roles, None) {
            if !null_report && !rep.final_loss.is_finite() {
                self.fail("finite-on-success", None, format!("finetune report final_loss {}", rep.final_loss));
            }
            if live_adapter {
                self.probe_predict(a);
            }
        } else {
            self.untouched("finetune report", is_sent(&rep));
            if live_adapter && before.is_some() {
                let after = self.probe_predict(a);
                if after.is_some() && after != before {
                    self.fail("failed-call-changes-nothing", None, format!("{s:?} but the adapter predicts differently now"));
                }
            }
        }
    }

    /// A fresh feedback log with two adjustments for adapter `a`'s blendshapes.
    fn feedback_for(&mut self, a: usize) -> Option<PathBuf> {
        let path = self.dir.join("finetune.jsonl");
        let _ = std::fs::remove_file(&path);
        let mut c = null_mut();
        let s = call!(self, byoc_clip_new(a as *const _, null(), &mut c));
        if !self.status(s, &[Role::Live], None) {
            return None;
        }
        let n = self.adapter_outputs(a);
        let face = byoc_face { found: 1, rotation: [0.0, 0.0, 0.0, 1.0], ..Default::default() };
        let coefs = vec![0.2f32; n];
        for i in 0..2 {
            let x = self.features();
            let s = call!(self, byoc_clip_push(c, i as f64 / 30.0, &face, coefs.as_ptr(), n, x.as_ptr(), x.len()));
            self.status(s, &[Role::Live], None);
        }
        let mut log = SENT_PTR as *mut byoc_feedback;
        let s = call!(self, byoc_feedback_open(cp(&path).as_ptr(), c, &mut log));
        if self.status(s, &[Role::Live], None) {
            for f in 0..2 {
                let b = self.r.below(n.max(1));
                let v = self.r.f32(0.0, 1.0);
                let s = call!(self, byoc_clip_adjust(c, f, b, v, log, null_mut()));
                self.status(s, &[Role::Live, Role::Live], None);
            }
            call!(self, byoc_feedback_free(log));
        }
        call!(self, byoc_clip_free(c));
        Some(path)
    }

    // ---- datasets and training ---------------------------------------------------------------

    fn names_arg(&mut self) -> (Vec<CString>, Vec<*const c_char>, usize, &'static str) {
        let fx = self.fx;
        let mut names: Vec<CString> = match self.r.below(5) {
            0 => fx.names.iter().take(1 + self.r.below(8)).map(|n| cs(n)).collect(),
            1 => vec![cs("jawOpen"), cs("jawOpen"), cs("")],
            2 => (0..1 + self.r.below(6)).map(|i| cs(&format!("Ärger_{i}_ß😀"))).collect(),
            _ => fx.names.iter().map(|n| cs(n)).collect(),
        };
        let mut what = "names";
        if self.r.chance(0.05) {
            names.push(CString::new(vec![0xC3, 0x28]).unwrap());
            what = "a non-UTF-8 name";
        }
        let mut ptrs: Vec<*const c_char> = names.iter().map(|n| n.as_ptr()).collect();
        if self.r.chance(0.03) {
            ptrs.push(null());
            what = "a NULL name";
        }
        let count = if self.r.chance(0.1) { self.r.below(ptrs.len() + 1) } else { ptrs.len() };
        (names, ptrs, count, what)
    }

    fn op_dataset_new(&mut self) {
        let (_keep, ptrs, count, what) = self.names_arg();
        let planned = self.r.pick(&[10usize, 10, 20, 100, 0, 9, usize::MAX]);
        let seed = self.r.u64();
        let character = match self.r.below(20) {
            0 => None,
            1 => Some(CString::new(vec![0xff]).unwrap()),
            2 => Some(cs("")),
            _ => Some(cs("fuzz character")),
        };
        // the models folder matters only once a frame arrives: mostly a junk one
        let real_home = self.r.chance(0.3);
        let home = if real_home { Some(self.fx.home.clone()) } else if self.r.chance(0.5) { Some(cs("/nonexistent-byoc-home")) } else { Some(cs("")) };
        let null_names = self.r.chance(0.03);
        let null_out = self.r.chance(0.03);
        let mut out: *mut byoc_dataset = SENT_PTR as *mut _;
        self.desc = format!("byoc_dataset_new({character:?}, {what} x{count}, planned {planned}, seed {seed}, home {home:?})");
        let s = call!(self, byoc_dataset_new(
            character.as_ref().map_or(null(), |c| c.as_ptr()),
            if null_names { null() } else { ptrs.as_ptr() },
            count,
            planned,
            seed,
            home.as_ref().map_or(null(), |c| c.as_ptr()),
            null(),
            if null_out { null_mut() } else { &mut out }
        ));
        let ok = self.status(s, &[], None);
        if let Some(p) = self.handle_out(ok, out, !null_out) {
            self.add(Kind::Dataset, H { p, n: count, m: 0, real_home: home.as_ref().is_some_and(|h| h.as_bytes() == self.fx.home.as_bytes()), ..Default::default() });
            if self.too_many(Kind::Dataset) {
                self.free_one(Kind::Dataset);
            }
        }
    }

    fn op_dataset_load(&mut self) {
        let fx = self.fx;
        let which = self.r.below(10);
        let dir = match which {
            0..=3 => fx.dataset_dir.clone(),
            4 => self.dir.join(format!("d{}", self.r.below(2))),
            5..=7 => {
                // a damaged copy: one of its files mutated
                let d = self.dir.join("corrupt_dataset");
                common::copy_dir(&fx.dataset_dir, &d);
                let file = self.r.pick(&["manifest.json", "manifest.json", "features.f32", "coefficients.f32", "pose.f32", "found.u8"]);
                let b = std::fs::read(fx.dataset_dir.join(file)).unwrap();
                let c = self.corrupt(&b);
                std::fs::write(d.join(file), c).unwrap();
                d
            }
            _ => PathBuf::from(self.path(&self.dir.join("nodataset")).0.to_string_lossy().into_owned()),
        };
        let home = if self.r.chance(0.5) { cs("/nonexistent-byoc-home") } else { self.fx.home.clone() };
        let mut out: *mut byoc_dataset = SENT_PTR as *mut _;
        self.desc = format!("byoc_dataset_load({dir:?}, {home:?})");
        let s = call!(self, byoc_dataset_load(cp(&dir).as_ptr(), home.as_ptr(), null(), &mut out));
        let ok = self.status(s, &[], None);
        if let Some(p) = self.handle_out(ok, out, true) {
            let mut n = SENT_PTR;
            let mut m = SENT_PTR;
            let s = call!(self, byoc_dataset_blendshape_count(p as *const _, &mut n));
            self.status(s, &[Role::Live], None);
            let s = call!(self, byoc_dataset_count(p as *const _, &mut m, null_mut()));
            self.status(s, &[Role::Live], None);
            self.add(Kind::Dataset, H { p, n, m, real_home: home.as_bytes() == self.fx.home.as_bytes(), ..Default::default() });
            if self.too_many(Kind::Dataset) {
                self.free_one(Kind::Dataset);
            }
        }
    }

    fn op_dataset_queries(&mut self) {
        let (d, role) = self.pick(Kind::Dataset, false);
        let h = self.meta(Kind::Dataset, d, role);
        match self.r.below(4) {
            0 => {
                let index = if self.r.chance(0.8) { self.r.below(25) } else { self.r.pick(&[usize::MAX, 1 << 40]) };
                let need = h.n;
                let cap = need + 3;
                let mut out = Buf::new(cap);
                let len = if self.r.chance(0.8) { need } else { lying_len(&mut self.r, need, cap, 4) };
                let mis = self.r.chance(0.05);
                let op = if mis { out.misaligned() } else { out.f32p() };
                self.desc = format!("byoc_dataset_sample({d:#x} {role:?}, {index}, out{}[{len}])", if mis { " misaligned" } else { "" });
                let s = call!(self, byoc_dataset_sample(d as *const _, index, op, len));
                if self.status(s, &[role], None) {
                    let v = out.f32s(need);
                    self.finite("sample", &v, None);
                    if v.iter().any(|x| !(0.0..=1.0).contains(x)) {
                        self.fail("sample-in-range", None, format!("coefficients outside [0, 1]: {v:?}"));
                    }
                    if !out.untouched_from(need) {
                        self.fail("no-write-past-needed", None, "sample wrote past the blendshape count".into());
                    }
                } else {
                    self.untouched("sample out", out.untouched());
                }
            }
            1 => {
                let (mut a, mut b) = (SENT_PTR, SENT_PTR);
                let na = self.r.chance(0.3);
                let nb = self.r.chance(0.3);
                self.desc = format!("byoc_dataset_count({d:#x} {role:?})");
                let s = call!(self, byoc_dataset_count(d as *const _, if na { null_mut() } else { &mut a }, if nb { null_mut() } else { &mut b }));
                if self.status(s, &[role], None) {
                    if !na && !nb && b > a {
                        self.fail("dataset-count", None, format!("{b} found of {a} samples"));
                    }
                    if role == Role::Live && !na && a != h.m {
                        self.fail("dataset-count", None, format!("{a} samples, expected {}", h.m));
                    }
                } else {
                    self.untouched("counts", a == SENT_PTR && b == SENT_PTR);
                }
            }
            2 => {
                let mut n = SENT_PTR;
                self.desc = format!("byoc_dataset_blendshape_count({d:#x} {role:?})");
                let s = call!(self, byoc_dataset_blendshape_count(d as *const _, &mut n));
                if self.status(s, &[role], None) {
                    if role == Role::Live && n != h.n {
                        self.fail("dataset-count", None, format!("{n} blendshapes, expected {}", h.n));
                    }
                } else {
                    self.untouched("*out", n == SENT_PTR);
                }
            }
            _ => {
                let index = self.r.below(h.n + 2);
                self.name_call(Kind::Dataset, d, role, index);
            }
        }
    }

    fn op_dataset_frames(&mut self) {
        let (d, role) = self.pick(Kind::Dataset, false);
        let h = self.meta(Kind::Dataset, d, role);
        // a valid picture opens the models: real ones only within the budget
        // (a junk models folder fails in the tracker's open, which still takes a while)
        let valid = if h.real_home && role == Role::Live { self.budget("dataset-models", 1, 40_000) } else { self.r.chance(0.15) };
        let face = self.r.chance(0.5) || !h.real_home;
        let (frame, what) = if valid { self.frame(face, true) } else { self.frame(false, false) };
        let fp = frame.as_ref().map_or(null(), |f| f as *const byoc_frame);
        if self.r.chance(0.4) {
            self.desc = format!("byoc_dataset_set_rest({d:#x} {role:?}, {what} frame)");
            let s = call!(self, byoc_dataset_set_rest(d as *mut _, fp));
            self.status(s, &[role], None);
        } else {
            let c = self.coefs(h.n);
            let count = if self.r.chance(0.85) { c.len() } else { lying_len(&mut self.r, c.len(), c.len(), 4) };
            let mut found = u32::from_ne_bytes([SENT; 4]);
            let nf = self.r.chance(0.3);
            self.desc = format!("byoc_dataset_add({d:#x} {role:?}, {what} frame, coefficients[{count}] {c:?})");
            let s = call!(self, byoc_dataset_add(d as *mut _, fp, c.as_ptr(), count, if nf { null_mut() } else { &mut found }));
            if self.status(s, &[role], None) {
                if !nf && found > 1 {
                    self.fail("flag", None, format!("found = {found}"));
                }
                if let Some(h) = self.get_mut(Kind::Dataset, d) {
                    h.m += 1;
                }
            } else {
                self.untouched("*found", found == u32::from_ne_bytes([SENT; 4]));
            }
        }
    }

    /// A face library of one entry (the fixture dataset), a dataset folder that is not a
    /// library (no entries), or a bad path.
    fn op_dataset_face_library(&mut self) {
        let (d, role) = self.pick(Kind::Dataset, false);
        let library = self.dir.join("library");
        if !library.join("entry/manifest.json").exists() {
            common::copy_dir(&self.fx.dataset_dir, &library.join("entry"));
        }
        let path = match self.r.below(4) {
            0 | 1 => cp(&library),
            2 => cp(&self.fx.dataset_dir),
            _ => self.path(&self.dir.join("nolibrary")).0,
        };
        let null_out = self.r.chance(0.3);
        let mut faces = SENT_PTR;
        self.desc = format!("byoc_dataset_add_face_library({d:#x} {role:?}, {path:?})");
        let s = call!(self, byoc_dataset_add_face_library(d as *mut _, path.as_ptr(), if null_out { null_mut() } else { &mut faces }));
        if self.status(s, &[role], None) {
            if !null_out && faces > 1 {
                self.fail("count", None, format!("{faces} faces from a library of one"));
            }
        } else {
            self.untouched("*faces", faces == SENT_PTR);
        }
    }

    /// A mesh of a few vertices around where a face would be in the fuzzer's frames, with
    /// lengths that lie and values that are not numbers.
    fn op_dataset_mesh(&mut self) {
        let (d, role) = self.pick(Kind::Dataset, false);
        let h = self.meta(Kind::Dataset, d, role);
        let v = [0usize, 1, 12, 400][self.r.below(4)];
        let mut screen: Vec<f32> = (0..v).flat_map(|_| [self.r.f32(0.0, 256.0), self.r.f32(0.0, 256.0), self.r.f32(1.0, 2.0)]).collect();
        let mut rest: Vec<f32> = (0..3 * v).map(|_| self.r.f32(-1.0, 1.0)).collect();
        let mut deltas: Vec<f32> = (0..3 * v * h.n).map(|_| self.r.f32(-0.1, 0.1)).collect();
        for a in [&mut screen, &mut rest, &mut deltas] {
            if !a.is_empty() && self.r.chance(0.1) {
                let i = self.r.below(a.len());
                a[i] = self.r.pick(NASTY_F32);
            }
        }
        let vertices = if self.r.chance(0.85) { v } else { lying_len(&mut self.r, v, v, 12) };
        let deltas_len = if self.r.chance(0.85) { deltas.len() } else { lying_len(&mut self.r, deltas.len(), deltas.len(), 4) };
        let bottom_up = if self.r.chance(0.9) { self.r.below(2) as u32 } else { 2 + self.r.below(9) as u32 };
        let null_out = self.r.chance(0.3);
        let mut moving = SENT_PTR;
        self.desc = format!("byoc_dataset_set_mesh({d:#x} {role:?}, {vertices} of {v} vertices, deltas[{deltas_len}] of {}, bottom_up {bottom_up})", deltas.len());
        let s = call!(self, byoc_dataset_set_mesh(d as *mut _, screen.as_ptr(), rest.as_ptr(), vertices, deltas.as_ptr(), deltas_len, bottom_up, if null_out { null_mut() } else { &mut moving }));
        if self.status(s, &[role], None) {
            if !null_out && moving > h.n {
                self.fail("count", None, format!("{moving} of {} blendshapes move the face", h.n));
            }
        } else {
            self.untouched("*moving", moving == SENT_PTR);
        }
    }

    fn op_dataset_save(&mut self) {
        let (d, role) = self.pick(Kind::Dataset, false);
        let k = self.r.below(2);
        let (path, own) = self.path(&self.dir.join(format!("d{k}")));
        self.desc = format!("byoc_dataset_save({d:#x} {role:?}, {path:?})");
        let s = call!(self, byoc_dataset_save(d as *const _, path.as_ptr()));
        if self.status(s, &[role], None) && own && role == Role::Live {
            let dir = PathBuf::from(path.to_str().unwrap());
            let mut e: *mut byoc_dataset = SENT_PTR as *mut _;
            let s = call!(self, byoc_dataset_load(path.as_ptr(), null(), null(), &mut e));
            if s != BYOC_OK {
                let e = last_error_text();
                self.fail("save-load-roundtrip", None, format!("a saved dataset does not load: {s:?}: {e}"));
                return;
            }
            let dir2 = self.dir.join("d_again");
            let s = call!(self, byoc_dataset_save(e as *const _, cp(&dir2).as_ptr()));
            if self.status(s, &[Role::Live], None) {
                for f in ["features.f32", "coefficients.f32", "pose.f32", "found.u8"] {
                    if std::fs::read(dir.join(f)).ok() != std::fs::read(dir2.join(f)).ok() {
                        self.fail("save-load-roundtrip", None, format!("{f} differs after save(load(dataset))"));
                    }
                }
                let manifest = |p: &Path| -> Option<serde_json::Value> {
                    let mut v: serde_json::Value = serde_json::from_slice(&std::fs::read(p.join("manifest.json")).ok()?).ok()?;
                    // the build's timing, not the data
                    v.as_object_mut()?.remove("seconds");
                    v.as_object_mut()?.remove("renders_per_s");
                    Some(v)
                };
                let (m1, m2) = (manifest(&dir), manifest(&dir2));
                if m1.is_none() || m1 != m2 {
                    self.fail("save-load-roundtrip", None, "the manifest differs after save(load(dataset))".into());
                }
            }
            call!(self, byoc_dataset_free(e));
        }
    }

    fn op_trainer(&mut self) {
        match self.r.below(5) {
            0 => {
                let null_out = self.r.chance(0.2);
                let mut o = sent::<byoc_train_options>();
                self.desc = "byoc_train_options_default".into();
                let s = call!(self, byoc_train_options_default(if null_out { null_mut() } else { &mut o }));
                if self.status(s, &[], None) {
                    if o.hidden == 0 || o.max_epochs == 0 || !(o.learning_rate.is_finite() && o.learning_rate > 0.0) {
                        self.fail("defaults", None, format!("default options hidden {} epochs {} lr {}", o.hidden, o.max_epochs, o.learning_rate));
                    }
                } else {
                    self.untouched("options", is_sent(&o));
                }
            }
            1 => {
                let (d, role) = self.pick(Kind::Dataset, false);
                let mut hidden = self.r.pick(&[1u32, 2, 4, 8, 16, 0]);
                if self.r.chance(0.15) {
                    // beyond BYOC_MAX_HIDDEN: refused, not allocated (item 6)
                    hidden = self.r.pick(&[u32::MAX, 1 << 28, BYOC_MAX_HIDDEN as u32 + 1]);
                }
                let max_epochs = self.r.pick(&[1u32, 2, 3, 5, 0, u32::MAX]);
                let patience = self.r.pick(&[0u32, 1, 2, 3, u32::MAX]);
                let lr = self.r.pick(&[1e-3f32, 1e-2, 2e-3, 0.0, -1.0, f32::NAN, f32::INFINITY, f32::MAX, 1e-30]);
                let mediapipe_prior = self.r.pick(&[0.5f32, 0.0, 0.75, 1.0, -0.1, 1.5, f32::NAN]);
                let prior_in_loss = self.r.pick(&[0u32, 1, 2, u32::MAX]);
                let mirror = self.r.pick(&[1u32, 0, 2, u32::MAX]);
                let opts = byoc_train_options { hidden, max_epochs, patience, learning_rate: lr, seed: self.r.u64(), mediapipe_prior, prior_in_loss, mirror };
                // NULL options: the defaults (hidden 256) on a tiny dataset
                let null_opts = self.r.chance(0.05);
                let mut out: *mut byoc_trainer = SENT_PTR as *mut _;
                self.desc = format!("byoc_trainer_new({d:#x} {role:?}, hidden {hidden}, epochs {max_epochs}, patience {patience}, lr {lr}, prior {mediapipe_prior} in loss {prior_in_loss}, mirror {mirror}{})", if null_opts { " (NULL options)" } else { "" });
                let s = call!(self, byoc_trainer_new(d as *const _, if null_opts { null() } else { &opts }, &mut out));
                let ok = self.status(s, &[role], None);
                if hidden as usize > BYOC_MAX_HIDDEN && !null_opts && s != BYOC_ERR_INVALID_ARGUMENT && !role.misused() {
                    self.fail("limits", None, format!("a hidden layer of {hidden} (limit {BYOC_MAX_HIDDEN}) gave {s:?}, not BYOC_ERR_INVALID_ARGUMENT"));
                }
                if let Some(p) = self.handle_out(ok, out, true) {
                    let (me, lr) = if null_opts { (120, 2e-3) } else { (max_epochs, lr) };
                    self.add(Kind::Trainer, H { p, max_epochs: me, lr, ..Default::default() });
                    if self.too_many(Kind::Trainer) {
                        self.free_one(Kind::Trainer);
                    }
                }
            }
            2 | 3 => {
                let (t, role) = self.pick(Kind::Trainer, false);
                let h = self.meta(Kind::Trainer, t, role);
                let big = h.max_epochs <= 5 && self.budget("train-to-end", 4, 3_000);
                let epochs = if big { u32::MAX } else { self.r.pick(&[0u32, 1, 1, 2]) };
                let null_out = self.r.chance(0.1);
                let mut p = sent::<byoc_train_progress>();
                self.desc = format!("byoc_trainer_step({t:#x} {role:?}, {epochs})");
                let s = call!(self, byoc_trainer_step(t as *mut _, epochs, if null_out { null_mut() } else { &mut p }));
                if self.status(s, &[role], None) {
                    if let Some(h) = self.get_mut(Kind::Trainer, t) {
                        h.stepped |= epochs > 0;
                    }
                    if !null_out {
                        if p.done > 1 || p.epoch > p.max_epochs {
                            self.fail("progress", None, format!("epoch {} of {}, done {}", p.epoch, p.max_epochs, p.done));
                        }
                        // a sane learning rate trains to finite figures
                        if p.epoch >= 1 && h.lr <= 0.1 && ![p.train_loss, p.val_mae, p.best_val_mae].iter().all(|v| v.is_finite()) {
                            self.fail("finite-on-success", None, format!("progress loss {} val {} best {}", p.train_loss, p.val_mae, p.best_val_mae));
                        }
                    }
                } else {
                    self.untouched("progress", is_sent(&p));
                }
            }
            _ => {
                let (t, role) = self.pick(Kind::Trainer, false);
                let h = self.meta(Kind::Trainer, t, role);
                let null_out = self.r.chance(0.05);
                let mut out: *mut byoc_adapter = SENT_PTR as *mut _;
                self.desc = format!("byoc_trainer_finish({t:#x} {role:?}) stepped {} finished {}", h.stepped, h.finished);
                let s = call!(self, byoc_trainer_finish(t as *mut _, if null_out { null_mut() } else { &mut out }));
                let ok = self.status(s, &[role], None);
                if role == Role::Live && h.finished && ok {
                    self.fail("state", None, "a finished trainer finished again".into());
                }
                if let Some(p) = self.handle_out(ok, out, !null_out) {
                    if let Some(h) = self.get_mut(Kind::Trainer, t) {
                        h.finished = true;
                    }
                    let n = self.adapter_outputs(p);
                    self.add(Kind::Adapter, H { p, n, ..Default::default() });
                    if h.lr <= 0.1 {
                        self.probe_predict(p);
                    }
                    if self.r.chance(0.5) {
                        // a trained adapter saves and loads back (item 1 when never stepped)
                        let path = self.dir.join("trained.byoc");
                        let s = call!(self, byoc_adapter_save(p as *const _, cp(&path).as_ptr()));
                        if self.status(s, &[Role::Live], None) {
                            self.adapter_roundtrip(p, Role::Live, &path);
                        }
                    }
                    if self.too_many(Kind::Adapter) {
                        self.free_one(Kind::Adapter);
                    }
                }
            }
        }
    }

    // ---- bindings ------------------------------------------------------------------------------

    fn op_binding_new(&mut self) {
        let fx = self.fx;
        let src_n = self.r.pick(&[1usize, 3, 10, fx.names.len()]);
        let src: Vec<CString> = fx.names.iter().take(src_n).map(|n| cs(n)).collect();
        let mesh: Vec<CString> = match self.r.below(4) {
            0 => fx.names.iter().map(|n| cs(&format!("blendShape1.{}", n[..1].to_uppercase() + &n[1..]))).collect(),
            1 => (0..self.r.below(5)).map(|i| cs(&format!("mesh_{i}"))).collect(),
            2 => fx.names.iter().take(20).map(|n| cs(&n.replace("Left", "_L"))).chain([cs(""), cs("jawOpen"), cs("JAWOPEN")]).collect(),
            _ => fx.names.iter().rev().take(30).map(|n| cs(n)).collect(),
        };
        let sp: Vec<*const c_char> = src.iter().map(|s| s.as_ptr()).collect();
        let mp: Vec<*const c_char> = mesh.iter().map(|s| s.as_ptr()).collect();
        let scale = nasty_f32(&mut self.r, 100.0);
        let threshold = if self.r.chance(0.8) { self.r.pick(&[0.8f32, 0.0, 1.0, 0.5]) } else { self.r.pick(NASTY_F32) };
        let sc = if self.r.chance(0.9) { sp.len() } else { self.r.below(sp.len() + 1) };
        let mc = if self.r.chance(0.9) { mp.len() } else { self.r.below(mp.len() + 1) };
        let null_src = self.r.chance(0.03);
        let mut out: *mut byoc_binding = SENT_PTR as *mut _;
        self.desc = format!("byoc_binding_new(sources x{sc}{}, meshes x{mc}, scale {scale}, threshold {threshold})", if null_src { " NULL" } else { "" });
        let s = call!(self, byoc_binding_new(if null_src { null() } else { sp.as_ptr() }, sc, mp.as_ptr(), mc, scale, threshold, &mut out));
        let ok = self.status(s, &[], None);
        if ok && !(scale > 0.0 && scale <= BYOC_BINDING_MAX_MAGNITUDE) {
            self.fail("limits", None, format!("a binding of scale {scale} (limit {BYOC_BINDING_MAX_MAGNITUDE}) was made"));
        }
        if let Some(p) = self.handle_out(ok, out, true) {
            self.add(Kind::Binding, H { p, n: sc, m: mc, ..Default::default() });
            if self.too_many(Kind::Binding) {
                self.free_one(Kind::Binding);
            }
        }
    }

    fn op_binding_queries(&mut self) {
        let (b, role) = self.pick(Kind::Binding, true);
        let h = self.meta(Kind::Binding, b, role);
        match self.r.below(5) {
            0 => {
                let (mut e, mut us, mut um) = (SENT_PTR, SENT_PTR, SENT_PTR);
                let nulls = self.r.below(8);
                self.desc = format!("byoc_binding_counts({b:#x} {role:?})");
                let s = call!(self, byoc_binding_counts(b as *const _, if nulls & 1 != 0 { null_mut() } else { &mut e }, if nulls & 2 != 0 { null_mut() } else { &mut us }, if nulls & 4 != 0 { null_mut() } else { &mut um }));
                if self.status(s, &[role], None) {
                    if nulls == 0 && (e > h.m || us > h.n || um > h.m) {
                        self.fail("binding-counts", None, format!("{e} entries, {us} / {um} unmatched of {} x {}", h.n, h.m));
                    }
                } else {
                    self.untouched("counts", e == SENT_PTR && us == SENT_PTR && um == SENT_PTR);
                }
            }
            1 => {
                let index = if self.r.chance(0.9) { self.r.below(h.m + 2) } else { usize::MAX };
                let mut e = sent::<byoc_binding_entry>();
                self.desc = format!("byoc_binding_get_entry({b:#x} {role:?}, {index})");
                let s = call!(self, byoc_binding_get_entry(b as *const _, index, &mut e));
                if self.status(s, &[role], None) {
                    self.finite("entry", &[e.similarity, e.multiplier, e.offset, e.min, e.max], None);
                    if e.kind > 2 || e.mesh_index as usize >= h.m.max(1) && role == Role::Live {
                        self.fail("binding-entry", None, format!("kind {} mesh {} of {}", e.kind, e.mesh_index, h.m));
                    }
                } else {
                    self.untouched("entry", is_sent(&e));
                }
            }
            2 => {
                let which = if self.r.chance(0.9) { self.r.below(2) as u32 } else { 2 + self.r.below(5) as u32 };
                let need = if which == 0 { h.n } else { h.m };
                let cap = need + 2;
                let mut out = Buf::new(cap);
                let len = if self.r.chance(0.5) { cap } else { lying_len(&mut self.r, need, cap, 4) };
                self.desc = format!("byoc_binding_unmatched({b:#x} {role:?}, {which}, out[{len}])");
                let s = call!(self, byoc_binding_unmatched(b as *const _, which, out.w.as_mut_ptr(), len));
                if self.status(s, &[role], None) {
                    // written: as many as are unmatched (at most `need`); they are indices
                    let written = out.w.iter().take_while(|&&x| x != u32::from_ne_bytes([SENT; 4])).count();
                    if out.w[..written].iter().any(|&i| i as usize >= need.max(1)) || !out.untouched_from(need) {
                        self.fail("binding-unmatched", None, format!("indices {:?} for {need} names", &out.w[..written]));
                    }
                } else {
                    self.untouched("unmatched out", out.untouched());
                }
            }
            3 => {
                let mi = if self.r.chance(0.9) { self.r.below(h.m + 2) } else { usize::MAX };
                let (m, o, lo, hi) = (nasty_f32(&mut self.r, 1.0), nasty_f32(&mut self.r, 0.0), nasty_f32(&mut self.r, 0.0), nasty_f32(&mut self.r, 1.0));
                self.desc = format!("byoc_binding_set_override({b:#x} {role:?}, {mi}, {m}, {o}, {lo}, {hi})");
                let s = call!(self, byoc_binding_set_override(b as *mut _, mi, m, o, lo, hi));
                // beyond the documented magnitude (weights could overflow): refused
                let beyond = [m, o, lo, hi].iter().any(|v| !(v.abs() <= BYOC_BINDING_MAX_MAGNITUDE));
                if self.status(s, &[role], None) && beyond {
                    self.fail("limits", None, format!("an override beyond ±{BYOC_BINDING_MAX_MAGNITUDE} was accepted"));
                }
            }
            _ => {
                let c = self.coefs(h.n);
                let count = if self.r.chance(0.85) { c.len() } else { lying_len(&mut self.r, c.len(), c.len(), 4) };
                let need = h.m;
                let cap = need + 3;
                let mut w = Buf::new(cap);
                let len = if self.r.chance(0.85) { need } else { lying_len(&mut self.r, need, cap, 4) };
                let mis = self.r.chance(0.05);
                let wp = if mis { w.misaligned() } else { w.f32p() };
                self.desc = format!("byoc_binding_apply({b:#x} {role:?}, coefficients[{count}] {c:?}, weights{}[{len}])", if mis { " misaligned" } else { "" });
                let s = call!(self, byoc_binding_apply(b as *const _, c.as_ptr(), count, wp, len));
                if self.status(s, &[role], None) {
                    // bound weights are written, the others keep the sentinel
                    let v: Vec<f32> = w.f32s(need).into_iter().filter(|x| x.to_bits() != u32::from_ne_bytes([SENT; 4])).collect();
                    self.finite("weights", &v, None);
                    if !w.untouched_from(need) {
                        self.fail("no-write-past-needed", None, "apply wrote past the mesh's weights".into());
                    }
                } else {
                    self.untouched("weights", w.untouched());
                }
            }
        }
    }

    // ---- clips ---------------------------------------------------------------------------------------

    fn op_clip_new(&mut self) {
        let (a, role) = self.pick(Kind::Adapter, true);
        let h = self.meta(Kind::Adapter, a, role);
        let opts = self.clip_options();
        let op = opts.as_ref().map_or(null(), |o| o as *const byoc_clip_options);
        let mut out: *mut byoc_clip = SENT_PTR as *mut _;
        if self.r.chance(0.6) {
            self.desc = format!("byoc_clip_new({a:#x} {role:?}, {:?})", opts.map(|o| (o.key_every, o.interpolation, o.smoothing.kind, o.smoothing.min_cutoff, o.smoothing.beta, o.smoothing.d_cutoff, o.smoothing.head_min_cutoff, o.smoothing.ema_expression)));
            let s = call_retry!(self, byoc_clip_new(a as *const _, op, &mut out));
            let ok = self.status(s, &[role], None);
            if let Some(p) = self.handle_out(ok, out, true) {
                self.add(Kind::Clip, H { p, n: h.n, m: 0, last_time: f64::NEG_INFINITY, interp: opts.map_or(BYOC_INTERP_LINEAR, |o| o.interpolation), ..Default::default() });
            }
        } else {
            let face = self.face();
            let c = self.coefs(h.n);
            let mut count = if self.r.chance(0.85) { c.len() } else { self.r.below(c.len() + 1) };
            let x = self.features();
            let with_features = self.r.chance(0.5);
            let fl = if !with_features { 0 } else if self.r.chance(0.9) { x.len() } else { self.r.below(x.len() + 1) };
            let mut lying = false;
            if self.r.chance(0.02) {
                count = 1 << 40;
                lying = true;
            }
            let ramp = match self.r.below(4) {
                0 => None,
                1 => {
                    let mut r = sent::<byoc_ramp>();
                    let s = call!(self, byoc_ramp_default(&mut r));
                    if self.status(s, &[], None) {
                        if ![r.rise, r.hold, r.fall, r.fps].iter().all(|v| v.is_finite()) || r.easing > 1 {
                            self.fail("defaults", None, "default ramp".into());
                        }
                    }
                    Some(r)
                }
                _ => {
                    let pick = |r: &mut Rng, good: f64| if r.chance(0.8) { good } else { r.pick(NASTY_F64) };
                    let mut rp = byoc_ramp { rise: pick(&mut self.r, 0.3), hold: pick(&mut self.r, 0.5), fall: pick(&mut self.r, 0.3), easing: if self.r.chance(0.95) { self.r.below(2) as u32 } else { 7 }, fps: pick(&mut self.r, 30.0) };
                    // a ramp of many frames costs memory and time: made up to 5000 frames; up
                    // to twice BYOC_MAX_PICTURE_FRAMES made smaller; beyond, refused (item 12)
                    let frames = (rp.rise + rp.hold + rp.fall) * rp.fps;
                    if frames > 5_000.0 && frames <= 2.0 * BYOC_MAX_PICTURE_FRAMES as f64 {
                        rp.fps = 30.0;
                        rp.rise = 0.3;
                        rp.hold = 0.5;
                        rp.fall = 0.3;
                    }
                    Some(rp)
                }
            };
            let rpp = ramp.as_ref().map_or(null(), |r| r as *const byoc_ramp);
            self.desc = format!(
                "byoc_clip_new_from_image({a:#x} {role:?}, {:?}, face {:?}, coefficients[{count}], features[{fl}], ramp {:?})",
                opts.map(|o| (o.key_every, o.interpolation, o.smoothing.kind)),
                (face.found, face.rotation, face.yaw),
                ramp.map(|r| (r.rise, r.hold, r.fall, r.easing, r.fps))
            );
            let s = call_retry!(self, byoc_clip_new_from_image(a as *const _, op, &face, c.as_ptr(), count, if with_features { x.as_ptr() } else { null() }, fl, rpp, &mut out));
            let ok = self.status(s, &[role], None);
            if ok && lying && face.found == 1 {
                self.fail("limits", None, format!("a coefficient count of {count} was accepted"));
            }
            let huge = ramp.is_some_and(|r| !((r.rise + r.hold + r.fall) * r.fps <= 2.0 * BYOC_MAX_PICTURE_FRAMES as f64) && [r.rise, r.hold, r.fall, r.fps].iter().all(|v| v.is_finite() && *v >= 0.0));
            if ok && huge {
                self.fail("limits", None, format!("a picture clip beyond BYOC_MAX_PICTURE_FRAMES ({BYOC_MAX_PICTURE_FRAMES}) was made"));
            }
            if let Some(p) = self.handle_out(ok, out, true) {
                let mut frames = SENT_PTR;
                let s = call!(self, byoc_clip_frame_count(p as *const _, &mut frames));
                self.status(s, &[Role::Live], None);
                self.add(Kind::Clip, H { p, n: h.n, m: frames, last_time: f64::INFINITY, interp: opts.map_or(BYOC_INTERP_LINEAR, |o| o.interpolation), ..Default::default() });
            }
        }
        if self.too_many(Kind::Clip) {
            self.free_one(Kind::Clip);
        }
    }

    fn op_clip_push(&mut self) {
        let (c, role) = self.pick(Kind::Clip, true);
        let h = self.meta(Kind::Clip, c, role);
        if role == Role::Live && h.m >= 300 {
            return self.op_clip_queries();
        }
        let last = if h.last_time.is_finite() { h.last_time } else { 0.0 };
        let gap = match self.r.below(40) {
            0 => 1e39,
            1 => 1e-39,
            2 => -0.01,
            3 => 0.0,
            4 => f64::NAN,
            5 => f64::INFINITY,
            6 => 1e300,
            _ => 1.0 / 30.0,
        };
        let time = if h.last_time == f64::NEG_INFINITY && self.r.chance(0.5) { 0.0 } else { last + gap };
        let face = if self.r.chance(0.1) { None } else { Some(self.face()) };
        let cf = self.coefs(h.n);
        let mut count = if self.r.chance(0.9) { cf.len() } else { self.r.below(cf.len() + 1) };
        let x = self.features();
        let with_features = self.r.chance(0.4);
        let mut fl = if !with_features { 0 } else if self.r.chance(0.9) { x.len() } else { self.r.below(x.len() + 1) };
        let mut lying = false;
        if self.r.chance(0.02) {
            if self.r.chance(0.5) {
                count = 1 << 40;
            } else {
                fl = 1 << 40;
            }
            lying = true;
        }
        let fp = face.as_ref().map_or(null(), |f| f as *const byoc_face);
        self.desc = format!("byoc_clip_push({c:#x} {role:?}, time {time}, face {:?}, coefficients[{count}] {cf:?}, features[{fl}])", face.map(|f| (f.found, f.rotation, f.yaw)));
        let s = call!(self, byoc_clip_push(c as *mut _, time, fp, cf.as_ptr(), count, if with_features { x.as_ptr() } else { null() }, fl));
        let ok = self.status(s, &[role], None);
        // without a found face the frame holds the last estimate: the buffers are not read
        if ok && lying && face.is_some_and(|f| f.found == 1) {
            self.fail("limits", None, "a lying count or features_len was accepted".into());
        }
        if ok && role == Role::Live {
            if let Some(h) = self.get_mut(Kind::Clip, c) {
                h.m += 1;
                h.last_time = time;
            }
        }
    }

    fn frames_of(&mut self, c: usize) -> usize {
        let mut n = 0;
        let s = call!(self, byoc_clip_frame_count(c as *const _, &mut n));
        if s == BYOC_OK {
            n
        } else {
            0
        }
    }

    fn op_clip_queries(&mut self) {
        let (c, role) = self.pick(Kind::Clip, true);
        let h = self.meta(Kind::Clip, c, role);
        let frames = if role.misused() { 3 } else { self.frames_of(c) };
        match self.r.below(9) {
            0 => {
                let mut n = SENT_PTR;
                let bl = self.r.chance(0.5);
                self.desc = format!("byoc_clip_{}({c:#x} {role:?})", if bl { "blendshape_count" } else { "frame_count" });
                let s = if bl { call!(self, byoc_clip_blendshape_count(c as *const _, &mut n)) } else { call!(self, byoc_clip_frame_count(c as *const _, &mut n)) };
                if self.status(s, &[role], None) {
                    if bl && !role.misused() && n != h.n {
                        self.fail("clip-counts", None, format!("{n} blendshapes, {} expected", h.n));
                    }
                } else {
                    self.untouched("*out", n == SENT_PTR);
                }
            }
            1 => {
                let index = self.r.below(h.n + 2);
                self.name_call(Kind::Clip, c, role, index);
            }
            2 => {
                let fx = self.fx;
                let name = match self.r.below(6) {
                    0 => Some(cs("JAW_OPEN")),
                    1 => Some(cs("no such blendshape")),
                    2 => None,
                    3 => Some(CString::new(vec![0xe2, 0x28, 0xa1]).unwrap()),
                    _ => Some(cs(&fx.names[self.r.below(fx.names.len())])),
                };
                let mut out = SENT_PTR;
                self.desc = format!("byoc_clip_blendshape_index({c:#x} {role:?}, {name:?})");
                let s = call!(self, byoc_clip_blendshape_index(c as *const _, name.as_ref().map_or(null(), |n| n.as_ptr()), &mut out));
                if self.status(s, &[role], None) {
                    if out >= h.n.max(1) && !role.misused() {
                        self.fail("blendshape-index", None, format!("index {out} of {}", h.n));
                    }
                } else {
                    self.untouched("*out", out == SENT_PTR);
                }
            }
            3 => {
                let index = if self.r.chance(0.9) { self.r.below(frames + 2) } else { usize::MAX };
                let (mut t, mut d, mut f) = (f64::from_bits(SENT_PTR as u64), f64::from_bits(SENT_PTR as u64), f64::from_bits(SENT_PTR as u64));
                let nulls = self.r.below(8);
                self.desc = format!("byoc_clip_timing({c:#x} {role:?}, {index})");
                let s = call!(self, byoc_clip_timing(c as *const _, index, if nulls & 1 != 0 { null_mut() } else { &mut t }, if nulls & 2 != 0 { null_mut() } else { &mut d }, if nulls & 4 != 0 { null_mut() } else { &mut f }));
                let sentf = f64::from_bits(SENT_PTR as u64).to_bits();
                if self.status(s, &[role], None) {
                    let vals: Vec<f32> = [(nulls & 1, t), (nulls & 2, d), (nulls & 4, f)].iter().filter(|(n, _)| *n == 0).map(|(_, v)| *v as f32).collect();
                    // (f64 values: checked as f64)
                    for (n, v) in [(nulls & 1, t), (nulls & 2, d), (nulls & 4, f)] {
                        if n == 0 && !v.is_finite() {
                            self.fail("finite-on-success", None, format!("timing value {v}"));
                        }
                    }
                    let _ = vals;
                } else {
                    self.untouched("timing", t.to_bits() == sentf && d.to_bits() == sentf && f.to_bits() == sentf);
                }
            }
            4..=6 => {
                let which = self.r.below(3);
                let need = h.n;
                let cap = need + 3;
                let mut out = Buf::new(cap);
                let len = if self.r.chance(0.85) { need } else { lying_len(&mut self.r, need, cap, 4) };
                let mis = self.r.chance(0.04);
                let outp = if mis { out.misaligned() } else { out.f32p() };
                let mut rot = Buf::new(4);
                let (rp, rwhat) = match self.r.below(8) {
                    0 => (null_mut(), "NULL"),
                    1 => (rot.misaligned(), "misaligned"),
                    _ => (rot.f32p(), "buf"),
                };
                let s;
                if which == 0 {
                    let t = match self.r.below(8) {
                        0 => self.r.pick(NASTY_F64),
                        _ => self.r.unit() * (frames as f64 / 25.0),
                    };
                    self.desc = format!("byoc_clip_evaluate({c:#x} {role:?}, {t}, out{}[{len}], rotation {rwhat})", if mis { " misaligned" } else { "" });
                    s = call!(self, byoc_clip_evaluate(c as *const _, t, outp, len, rp));
                } else {
                    let index = if self.r.chance(0.9) { self.r.below(frames + 2) } else { usize::MAX };
                    if which == 1 {
                        self.desc = format!("byoc_clip_frame_values({c:#x} {role:?}, {index}, out{}[{len}], rotation {rwhat})", if mis { " misaligned" } else { "" });
                        s = call!(self, byoc_clip_frame_values(c as *const _, index, outp, len, rp));
                    } else {
                        self.desc = format!("byoc_clip_auto_values({c:#x} {role:?}, {index}, out{}[{len}])", if mis { " misaligned" } else { "" });
                        s = call!(self, byoc_clip_auto_values(c as *const _, index, outp, len));
                    }
                }
                if self.status(s, &[role], None) {
                    let v = out.f32s(need);
                    self.finite("clip values", &v, None);
                    if !out.untouched_from(need) {
                        self.fail("no-write-past-needed", None, "wrote past the blendshape count".into());
                    }
                    if which < 2 && rwhat == "buf" {
                        let q = rot.f32s(4);
                        self.finite("rotation", &q, None);
                    }
                } else {
                    self.untouched("coefficients", out.untouched());
                    self.untouched("rotation", rot.untouched());
                }
            }
            7 => {
                let need = h.n;
                let cap = need + 3;
                let mut out = Buf::new(cap);
                let len = if self.r.chance(0.85) { need } else { lying_len(&mut self.r, need, cap, 4) };
                self.desc = format!("byoc_clip_preference({c:#x} {role:?}, out[{len}])");
                let s = call!(self, byoc_clip_preference(c as *const _, out.f32p(), len));
                if self.status(s, &[role], None) {
                    let v = out.f32s(need);
                    self.finite("preference", &v, None);
                    if !out.untouched_from(need) {
                        self.fail("no-write-past-needed", None, "preference wrote past the blendshape count".into());
                    }
                } else {
                    self.untouched("preference", out.untouched());
                }
            }
            _ => {
                let need = frames;
                let cap = need + 3;
                let mut rows = vec![sent::<byoc_diagram_row>(); cap];
                let len = if self.r.chance(0.8) { need } else { lying_len(&mut self.r, need, cap, 12) };
                self.desc = format!("byoc_clip_diagram({c:#x} {role:?}, rows[{len}]) of {frames} frames");
                let s = call!(self, byoc_clip_diagram(c as *const _, rows.as_mut_ptr(), len));
                if self.status(s, &[role], None) {
                    // another thread may push to the shared clip meanwhile
                    if role == Role::Live {
                        let bad = rows[..need].iter().any(|r| !r.mean.is_finite() || r.key > 1 || r.adjusted > 1);
                        if bad {
                            self.fail("finite-on-success", None, "diagram row not finite or flags not 0/1".into());
                        }
                        if !rows[need..].iter().all(is_sent) {
                            self.fail("no-write-past-needed", None, "diagram wrote past the frame count".into());
                        }
                    }
                } else {
                    self.untouched("rows", rows.iter().all(is_sent));
                }
            }
        }
    }

    fn op_clip_edit(&mut self) {
        let (c, role) = self.pick(Kind::Clip, true);
        let h = self.meta(Kind::Clip, c, role);
        let frames = if role.misused() { 3 } else { self.frames_of(c) };
        match self.r.below(10) {
            0 => {
                let i = if self.r.chance(0.9) { self.r.below(3) as u32 } else { 3 + self.r.below(100) as u32 };
                self.desc = format!("byoc_clip_set_interpolation({c:#x} {role:?}, {i})");
                let s = call!(self, byoc_clip_set_interpolation(c as *mut _, i));
                if self.status(s, &[role], None) {
                    if let Some(h) = self.get_mut(Kind::Clip, c) {
                        h.interp = i;
                    }
                }
            }
            1 => {
                let k = self.r.pick(&[1u32, 2, 5, 0, u32::MAX]);
                self.desc = format!("byoc_clip_set_key_every({c:#x} {role:?}, {k})");
                let s = call!(self, byoc_clip_set_key_every(c as *mut _, k));
                self.status(s, &[role], None);
            }
            2 => {
                let sm = self.smoothing();
                let null_s = self.r.chance(0.05);
                self.desc = format!("byoc_clip_set_smoothing({c:#x} {role:?}, kind {} {:?})", sm.kind, (sm.min_cutoff, sm.beta, sm.ema_expression));
                let s = call!(self, byoc_clip_set_smoothing(c as *mut _, if null_s { null() } else { &sm }));
                self.status(s, &[role], None);
            }
            3 | 4 => {
                let f = if self.r.chance(0.9) { self.r.below(frames + 2) } else { usize::MAX };
                let add = self.r.chance(0.5);
                self.desc = format!("byoc_clip_{}_key({c:#x} {role:?}, {f})", if add { "add" } else { "remove" });
                let s = if add { call!(self, byoc_clip_add_key(c as *mut _, f)) } else { call!(self, byoc_clip_remove_key(c as *mut _, f)) };
                self.status(s, &[role], None);
            }
            5 | 6 => {
                let f = if self.r.chance(0.9) { self.r.below(frames + 1) } else { usize::MAX };
                let b = if self.r.chance(0.9) { self.r.below(h.n + 1) } else { usize::MAX };
                let v = if self.r.chance(0.85) { self.r.f32(0.0, 1.0) } else { self.r.pick(NASTY_F32) };
                let (log, lrole) = if self.r.chance(0.4) { self.pick(Kind::Feedback, false) } else { (0, Role::Live) };
                let mut logged = u32::from_ne_bytes([SENT; 4]);
                let nl = self.r.chance(0.3);
                self.desc = format!("byoc_clip_adjust({c:#x} {role:?}, frame {f}, blendshape {b}, {v}, log {log:#x} {lrole:?})");
                let s = call!(self, byoc_clip_adjust(c as *mut _, f, b, v, log as *mut _, if nl { null_mut() } else { &mut logged }));
                let roles = if log == 0 { vec![role] } else { vec![role, lrole] };
                if self.status(s, &roles, None) {
                    if !nl && logged > 1 {
                        self.fail("flag", None, format!("logged = {logged}"));
                    }
                } else {
                    self.untouched("*logged", logged == u32::from_ne_bytes([SENT; 4]));
                }
            }
            7 => {
                let (log, lrole) = if self.r.chance(0.4) { self.pick(Kind::Feedback, false) } else { (0, Role::Live) };
                let mut undone = u32::from_ne_bytes([SENT; 4]);
                self.desc = format!("byoc_clip_undo({c:#x} {role:?}, log {log:#x} {lrole:?})");
                let s = call!(self, byoc_clip_undo(c as *mut _, log as *mut _, &mut undone));
                let roles = if log == 0 { vec![role] } else { vec![role, lrole] };
                if self.status(s, &roles, None) {
                    if undone > 1 {
                        self.fail("flag", None, format!("undone = {undone}"));
                    }
                } else {
                    self.untouched("*undone", undone == u32::from_ne_bytes([SENT; 4]));
                }
            }
            8 => {
                self.desc = format!("byoc_clip_apply_preference({c:#x} {role:?})");
                let s = call!(self, byoc_clip_apply_preference(c as *mut _));
                self.status(s, &[role], None);
            }
            _ => {
                self.desc = format!("byoc_clip_clear_preference({c:#x} {role:?})");
                let s = call!(self, byoc_clip_clear_preference(c as *mut _));
                self.status(s, &[role], None);
            }
        }
    }

    fn op_clip_files(&mut self) {
        let (c, role) = self.pick(Kind::Clip, true);
        let h = self.meta(Kind::Clip, c, role);
        match self.r.below(8) {
            0..=3 => {
                let k = self.r.below(2);
                let (path, own) = self.path(&self.dir.join(format!("r{k}.json")));
                self.desc = format!("byoc_clip_export_json({c:#x} {role:?}, {path:?})");
                let s = call!(self, byoc_clip_export_json(c as *const _, path.as_ptr()));
                if self.status(s, &[role], None) && own {
                    self.clip_roundtrip(c, role, &h, Path::new(path.to_str().unwrap()));
                }
            }
            4 | 5 => {
                // damaged copies of a results file, or a file that is not one
                let src = self.dir.join("r0.json");
                let p = self.dir.join("corrupt.json");
                let path = match std::fs::read(&src) {
                    Ok(b) if self.r.chance(0.8) => {
                        let b = self.corrupt(&b);
                        std::fs::write(&p, b).unwrap();
                        cp(&p)
                    }
                    _ => self.path(&self.dir.join("missing.json")).0,
                };
                let mut out: *mut byoc_clip = SENT_PTR as *mut _;
                self.desc = format!("byoc_clip_import_json({path:?})");
                let s = call!(self, byoc_clip_import_json(path.as_ptr(), &mut out));
                let ok = self.status(s, &[], None);
                if let Some(p) = self.handle_out(ok, out, true) {
                    let mut n = 0;
                    call!(self, byoc_clip_blendshape_count(p as *const _, &mut n));
                    let m = self.frames_of(p);
                    // an edited file may hold extreme key gaps, and any interpolation
                    for i in 0..m.min(400) {
                        let mut t = 0.0;
                        call!(self, byoc_clip_timing(p as *const _, i, &mut t, null_mut(), null_mut()));
                    }
                    self.add(Kind::Clip, H { p, n, m, last_time: f64::INFINITY, interp: BYOC_INTERP_CATMULL_ROM, ..Default::default() });
                    if self.too_many(Kind::Clip) {
                        self.free_one(Kind::Clip);
                    }
                }
            }
            6 => {
                let (path, _) = self.path(&self.dir.join("clip.csv"));
                self.desc = format!("byoc_clip_export_live_link({c:#x} {role:?}, {path:?})");
                let s = call!(self, byoc_clip_export_live_link(c as *const _, path.as_ptr()));
                self.status(s, &[role], None);
            }
            _ => {
                let fx = self.fx;
                let real = self.budget("export-glb", 1, 20_000);
                let glb = match self.r.below(4) {
                    0 if real => fx.glb.clone(),
                    // a FLOAT index accessor: an error, not a panic (item 7)
                    1 if real => fx.glb_float_indices.clone(),
                    2 if real => {
                        let b = self.corrupt(&fx.glb_bytes);
                        let p = self.dir.join("corrupt.glb");
                        std::fs::write(&p, b).unwrap();
                        cp(&p)
                    }
                    _ => self.path(&self.dir.join("missing.glb")).0,
                };
                let same = self.r.chance(0.05);
                let out = if same { glb.clone() } else { self.path(&self.dir.join("animated.glb")).0 };
                self.desc = format!("byoc_clip_export_glb({c:#x} {role:?}, {glb:?}, {out:?})");
                let s = call!(self, byoc_clip_export_glb(c as *const _, glb.as_ptr(), out.as_ptr()));
                self.status(s, &[role], None);
            }
        }
    }

    /// export -> import -> export gives the same file; the imported clip answers as the
    /// original (bit for bit) when only this thread uses it.
    fn clip_roundtrip(&mut self, c: usize, role: Role, h: &H, path: &Path) {
        let mut d: *mut byoc_clip = SENT_PTR as *mut _;
        let s = call!(self, byoc_clip_import_json(cp(path).as_ptr(), &mut d));
        if s != BYOC_OK {
            let e = last_error_text();
            self.fail("export-import-roundtrip", None, format!("an exported clip does not import: {s:?}: {e}"));
            return;
        }
        let path2 = path.with_extension("again.json");
        let s = call!(self, byoc_clip_export_json(d as *const _, cp(&path2).as_ptr()));
        if self.status(s, &[Role::Live], None) {
            let (x, y) = (std::fs::read(path).unwrap_or_default(), std::fs::read(&path2).unwrap_or_default());
            if x != y {
                let a: serde_json::Value = serde_json::from_slice(&x).unwrap_or_default();
                let b: serde_json::Value = serde_json::from_slice(&y).unwrap_or_default();
                let mut diffs = Vec::new();
                json_diff("", &a, &b, &mut diffs);
                self.fail("export-import-roundtrip", None, format!("export(import(file)) differs: {:?}", diffs.iter().take(4).collect::<Vec<_>>()));
            }
        }
        if role == Role::Live {
            let frames = self.frames_of(c);
            let n = h.n;
            for i in 0..frames.min(50) {
                let (mut a, mut b) = (Buf::new(n), Buf::new(n));
                let (mut qa, mut qb) = (Buf::new(4), Buf::new(4));
                let s1 = call!(self, byoc_clip_frame_values(c as *const _, i, a.f32p(), n, qa.f32p()));
                let s2 = call!(self, byoc_clip_frame_values(d as *const _, i, b.f32p(), n, qb.f32p()));
                if s1 != s2 || a.w != b.w {
                    self.fail("export-import-roundtrip", None, format!("frame {i}: {s1:?} {:?} vs {s2:?} {:?}", a.f32s(4), b.f32s(4)));
                    break;
                }
                if qa.w != qb.w {
                    self.fail("export-import-roundtrip", None, format!("frame {i} rotation {:?} vs {:?}", qa.f32s(4), qb.f32s(4)));
                    break;
                }
            }
        }
        call!(self, byoc_clip_free(d));
    }

    fn op_feedback(&mut self) {
        if self.r.chance(0.3) {
            if let Some(h) = self.pools[kidx(Kind::Feedback)].first().cloned() {
                self.check_log_ids(h.path.as_ref().unwrap());
            }
            return;
        }
        if self.r.chance(0.3) {
            let (f, role) = self.pick(Kind::Feedback, false);
            self.desc = format!("byoc_feedback_free({f:#x} {role:?})");
            call!(self, byoc_feedback_free(f as *mut _));
            if role == Role::Live {
                self.forget(Kind::Feedback, f);
            }
            return;
        }
        let (c, role) = self.pick(Kind::Clip, true);
        let k = self.r.below(3);
        let own = self.dir.join(format!("f{k}.jsonl"));
        let (path, _) = if self.r.chance(0.85) { (cp(&own), true) } else { self.path(&own) };
        let mut out: *mut byoc_feedback = SENT_PTR as *mut _;
        self.desc = format!("byoc_feedback_open({path:?}, {c:#x} {role:?})");
        let s = call_retry!(self, byoc_feedback_open(path.as_ptr(), c as *const _, &mut out));
        let ok = self.status(s, &[role], None);
        if let Some(p) = self.handle_out(ok, out, true) {
            let pb = PathBuf::from(path.to_str().unwrap_or(""));
            self.add(Kind::Feedback, H { p, path: Some(pb), ..Default::default() });
            if self.too_many(Kind::Feedback) {
                self.free_one(Kind::Feedback);
            }
        }
    }

    /// Sample ids in a log are unique (item 4 when two handles wrote to it).
    fn check_log_ids(&mut self, path: &Path) {
        let Ok(text) = std::fs::read_to_string(path) else { return };
        let mut ids = HashSet::new();
        for line in text.lines() {
            let Ok(v) = serde_json::from_str::<serde_json::Value>(line) else { continue };
            if v.get("sample").is_some_and(|s| !s.is_null()) {
                if let Some(id) = v["id"].as_u64() {
                    if !ids.insert(id) {
                        self.desc = format!("feedback log {path:?}");
                        self.fail("feedback-ids-unique", None, format!("sample id {id} appears twice"));
                        return;
                    }
                }
            }
        }
    }

    // ---- trackers --------------------------------------------------------------------------------

    fn op_tracker_new(&mut self) {
        if self.r.chance(0.3) {
            let mut o = sent::<byoc_tracker_options>();
            let null_out = self.r.chance(0.2);
            self.desc = "byoc_tracker_options_default".into();
            let s = call!(self, byoc_tracker_options_default(if null_out { null_mut() } else { &mut o }));
            if self.status(s, &[], None) {
                self.finite("tracker options", &[o.smoothing.min_cutoff, o.smoothing.beta, o.smoothing.d_cutoff, o.smoothing.ema_expression, o.smoothing.ema_head], None);
            } else {
                self.untouched("options", is_sent(&o));
            }
            return;
        }
        let real = self.pools[kidx(Kind::Tracker)].is_empty() && self.budget("tracker-new", 1, 30_000);
        let mut o = sent::<byoc_tracker_options>();
        call!(self, byoc_tracker_options_default(&mut o));
        let mut bad = false;
        if self.r.chance(0.3) {
            match self.r.below(5) {
                0 => o.threads = self.r.pick(&[0u32, 65, u32::MAX]),
                1 => o.still = 2,
                2 => o.neutral = 2 + self.r.below(9) as u32,
                3 => o.smoothing = self.smoothing(),
                _ => o.still = 1,
            }
            bad = true;
        }
        let null_opts = self.r.chance(0.2);
        let home = if real && !bad { self.fx.home.clone() } else { self.r.pick(&["/nonexistent-byoc-home", ""]).to_string().pipe(|s| cs(&s)) };
        // a bad models folder fails fast; the real one only within the budget
        let home = if real || home.as_bytes().is_empty() || home.as_bytes().starts_with(b"/nonexistent") { home } else { cs("/nonexistent-byoc-home") };
        let ort = if self.r.chance(0.1) && !real { Some(cs("/nonexistent/libonnxruntime.so")) } else { None };
        let mut out: *mut byoc_tracker = SENT_PTR as *mut _;
        self.desc = format!("byoc_tracker_new({home:?}, {ort:?}, options (threads {}, still {}, neutral {}, smoothing {}){})", o.threads, o.still, o.neutral, o.smoothing.kind, if null_opts { " NULL" } else { "" });
        let s = call!(self, byoc_tracker_new(home.as_ptr(), ort.as_ref().map_or(null(), |c| c.as_ptr()), if null_opts { null() } else { &o }, &mut out));
        let ok = self.status(s, &[], None);
        if let Some(p) = self.handle_out(ok, out, true) {
            self.add(Kind::Tracker, H { p, last_time: f64::NEG_INFINITY, ..Default::default() });
            if self.pools[kidx(Kind::Tracker)].len() > 2 {
                self.free_one(Kind::Tracker);
            }
        }
    }

    fn op_tracker(&mut self) {
        let (t, role) = self.pick(Kind::Tracker, false);
        let h = self.meta(Kind::Tracker, t, role);
        match self.r.below(18) {
            16 => {
                // a head-turn take: begin, finish (with a spread buffer of any size), clear
                let s = match self.r.below(4) {
                    0 => {
                        self.desc = format!("byoc_tracker_head_turns_begin({t:#x} {role:?})");
                        call!(self, byoc_tracker_head_turns_begin(t as *mut _))
                    }
                    1 | 2 => {
                        let mut frames = u32::from_ne_bytes([SENT; 4]);
                        let mut spread = [f32::from_ne_bytes([SENT; 4]); 4];
                        let len = self.r.pick(&[0usize, 2, 3, 4]);
                        let null_spread = self.r.chance(0.3);
                        self.desc = format!("byoc_tracker_head_turns_finish({t:#x} {role:?}, spread {}{len})", if null_spread { "NULL " } else { "" });
                        let s = call!(self, byoc_tracker_head_turns_finish(t as *mut _, &mut frames, if null_spread { null_mut() } else { spread.as_mut_ptr() }, len));
                        if s == BYOC_OK {
                            if (frames as usize) < byoc_core::face::pose_calibration::MIN_FRAMES || frames as usize > BYOC_MAX_HEAD_TURN_FRAMES {
                                self.fail("head-turns-finish", None, format!("fitted from {frames} frames"));
                            }
                            if !null_spread && !spread[..3].iter().all(|v| v.is_finite() && *v >= 0.0) {
                                self.fail("head-turns-finish", None, format!("spread {spread:?}"));
                            }
                        } else {
                            self.untouched("head-turns finish", frames == u32::from_ne_bytes([SENT; 4]) && spread.iter().all(|v| v.to_ne_bytes() == [SENT; 4]));
                        }
                        s
                    }
                    _ => match self.r.below(3) {
                        0 => {
                            self.desc = format!("byoc_tracker_head_turns_clear({t:#x} {role:?})");
                            call!(self, byoc_tracker_head_turns_clear(t as *mut _))
                        }
                        1 => {
                            let (path, _) = self.path(&self.dir.join("head-turns.json"));
                            self.desc = format!("byoc_tracker_head_turns_save({t:#x} {role:?}, {path:?})");
                            call!(self, byoc_tracker_head_turns_save(t as *const _, path.as_ptr()))
                        }
                        _ => {
                            let path = self.head_turns_path();
                            self.desc = format!("byoc_tracker_head_turns_load({t:#x} {role:?}, {path:?})");
                            call!(self, byoc_tracker_head_turns_load(t as *mut _, path.as_ref().map_or(null(), |c| c.as_ptr())))
                        }
                    },
                };
                self.status(s, &[role], None);
            }
            17 => {
                let sent = u32::from_ne_bytes([SENT; 4]);
                let (mut active, mut taking, mut frames) = (sent, sent, sent);
                self.desc = format!("byoc_tracker_head_turns_state({t:#x} {role:?})");
                let s = call!(self, byoc_tracker_head_turns_state(t as *const _, &mut active, &mut taking, &mut frames));
                if self.status(s, &[role], None) {
                    if active > 1 || taking > 1 || frames as usize > BYOC_MAX_HEAD_TURN_FRAMES || (taking == 0 && frames != 0) {
                        self.fail("flag", None, format!("active = {active}, taking = {taking}, frames = {frames}"));
                    }
                } else {
                    self.untouched("head-turns state", active == sent && taking == sent && frames == sent);
                }
            }
            12 => {
                // a calibration take: begin, capture (the neutral, an expression, nonsense), finish
                let s = match self.r.below(4) {
                    0 => {
                        self.desc = format!("byoc_tracker_range_begin({t:#x} {role:?})");
                        call!(self, byoc_tracker_range_begin(t as *mut _))
                    }
                    1 | 2 => {
                        let e = if self.r.chance(0.3) { None } else { Some(cs(self.r.pick(&["jawOpen", "smile", "BLINK", "yawn", ""]))) };
                        let w = if self.r.chance(0.8) { self.r.f32(0.1, 1.0) } else { self.r.pick(NASTY_F32) };
                        self.desc = format!("byoc_tracker_range_capture({t:#x} {role:?}, {e:?}, {w})");
                        call!(self, byoc_tracker_range_capture(t as *mut _, e.as_ref().map_or(null(), |c| c.as_ptr()), w))
                    }
                    _ => {
                        let mut unread = u32::from_ne_bytes([SENT; 4]);
                        self.desc = format!("byoc_tracker_range_finish({t:#x} {role:?})");
                        let s = call!(self, byoc_tracker_range_finish(t as *mut _, &mut unread));
                        if s == BYOC_OK && unread as usize > h.n {
                            self.fail("range-finish", None, format!("{unread} unread of {} blendshapes", h.n));
                        }
                        s
                    }
                };
                self.status(s, &[role], None);
            }
            13 => {
                let (mut active, mut taking) = (u32::from_ne_bytes([SENT; 4]), u32::from_ne_bytes([SENT; 4]));
                self.desc = format!("byoc_tracker_range_state({t:#x} {role:?})");
                let s = call!(self, byoc_tracker_range_state(t as *const _, &mut active, &mut taking));
                if self.status(s, &[role], None) {
                    if active > 1 || taking > 1 {
                        self.fail("flag", None, format!("active = {active}, taking = {taking}"));
                    }
                } else {
                    self.untouched("range state", active == u32::from_ne_bytes([SENT; 4]) && taking == u32::from_ne_bytes([SENT; 4]));
                }
            }
            14 => {
                let (path, _) = self.path(&self.dir.join("range.json"));
                self.desc = format!("byoc_tracker_range_save({t:#x} {role:?}, {path:?})");
                let s = call!(self, byoc_tracker_range_save(t as *const _, path.as_ptr()));
                self.status(s, &[role], None);
            }
            15 => {
                let path = self.range_path();
                self.desc = format!("byoc_tracker_range_load({t:#x} {role:?}, {path:?})");
                let s = call!(self, byoc_tracker_range_load(t as *mut _, path.as_ref().map_or(null(), |c| c.as_ptr())));
                self.status(s, &[role], None);
            }
            0 | 1 => {
                let (a, arole) = if self.r.chance(0.15) { (0, Role::Live) } else { self.pick(Kind::Adapter, true) };
                let ah = self.meta(Kind::Adapter, a, arole);
                self.desc = format!("byoc_tracker_set_adapter({t:#x} {role:?}, {a:#x} {arole:?})");
                let s = call_retry!(self, byoc_tracker_set_adapter(t as *mut _, a as *const _));
                let roles = if a == 0 { vec![role] } else { vec![role, arole] };
                if self.status(s, &roles, None) && role == Role::Live {
                    let n = if a == 0 { 0 } else { ah.n };
                    if let Some(h) = self.get_mut(Kind::Tracker, t) {
                        h.n = n;
                    }
                }
            }
            2 => {
                let mut n = SENT_PTR;
                self.desc = format!("byoc_tracker_output_count({t:#x} {role:?})");
                let s = call!(self, byoc_tracker_output_count(t as *const _, &mut n));
                if self.status(s, &[role], None) {
                    if role == Role::Live && n != h.n {
                        self.fail("output-count", None, format!("tracker writes {n} coefficients, its adapter has {}", h.n));
                    }
                } else {
                    self.untouched("*out", n == SENT_PTR);
                }
            }
            3..=6 => self.tracker_process(t, role, &h),
            7 => {
                self.desc = format!("byoc_tracker_calibrate({t:#x} {role:?})");
                let s = call!(self, byoc_tracker_calibrate(t as *mut _));
                self.status(s, &[role], None);
            }
            8 => {
                self.desc = format!("byoc_tracker_reset({t:#x} {role:?})");
                let s = call!(self, byoc_tracker_reset(t as *mut _));
                if self.status(s, &[role], None) {
                    if let Some(h) = self.get_mut(Kind::Tracker, t) {
                        h.last_time = f64::NEG_INFINITY;
                    }
                }
            }
            9 => {
                let need = BYOC_NEUTRAL_LEN;
                let cap = need + 3;
                let mut out = Buf::new(cap);
                let len = if self.r.chance(0.85) { need } else { lying_len(&mut self.r, need, cap, 4) };
                let mut cal = u32::from_ne_bytes([SENT; 4]);
                self.desc = format!("byoc_tracker_get_neutral({t:#x} {role:?}, out[{len}])");
                let s = call!(self, byoc_tracker_get_neutral(t as *const _, out.f32p(), len, &mut cal));
                if self.status(s, &[role], None) {
                    let v = out.f32s(need);
                    self.finite("neutral", &v, None);
                    if cal > 1 || !out.untouched_from(need) {
                        self.fail("neutral", None, format!("calibrated = {cal}, or written past {need}"));
                    }
                } else {
                    self.untouched("neutral", out.untouched() && cal == u32::from_ne_bytes([SENT; 4]));
                }
            }
            _ => {
                // a neutral: the generic one read back, perturbed, or nonsense
                let mut v = vec![0.0f32; BYOC_NEUTRAL_LEN];
                if role == Role::Live {
                    call!(self, byoc_tracker_get_neutral(t as *const _, v.as_mut_ptr(), v.len(), null_mut()));
                }
                let mut extreme = false;
                match self.r.below(5) {
                    0 => {
                        let i = self.r.below(v.len());
                        v[i] = self.r.pick(NASTY_F32);
                        extreme = v[i].abs() > 1e30;
                    }
                    1 => {
                        for x in &mut v {
                            *x += self.r.f32(-0.01, 0.01);
                        }
                    }
                    2 => v.iter_mut().for_each(|x| *x = 0.0),
                    _ => {}
                }
                let len = if self.r.chance(0.85) { v.len() } else { lying_len(&mut self.r, v.len(), v.len(), 4) };
                self.desc = format!("byoc_tracker_set_neutral({t:#x} {role:?}, neutral[{len}]{})", if extreme { " with an extreme value" } else { "" });
                let s = call!(self, byoc_tracker_set_neutral(t as *mut _, v.as_ptr(), len));
                if self.status(s, &[role], None) && extreme {
                    // a neutral beyond MAX_NEUTRAL_MAGNITUDE is refused (item 11)
                    self.fail("limits", None, "an extreme neutral was accepted".into());
                }
            }
        }
    }

    // ---- recordings -------------------------------------------------------------------------------

    fn op_recording_new(&mut self) {
        let (a, role) = self.pick(Kind::Adapter, true);
        let h = self.meta(Kind::Adapter, a, role);
        let neutral = if self.r.chance(0.9) { self.r.below(4) as u32 } else { 4 + self.r.below(100) as u32 };
        let frame = if self.r.chance(0.8) { self.r.below(3) as u32 } else { u32::MAX };
        let mut stored = vec![0.0f32; BYOC_NEUTRAL_LEN];
        if self.r.chance(0.2) {
            let i = self.r.below(stored.len());
            stored[i] = self.r.pick(NASTY_F32);
        }
        let (sp, sl) = match self.r.below(5) {
            0 => (null(), 0),
            1 => (stored.as_ptr(), lying_len(&mut self.r, stored.len(), stored.len(), 4)),
            _ => (stored.as_ptr(), stored.len()),
        };
        let opts = self.clip_options();
        let op = opts.as_ref().map_or(null(), |o| o as *const byoc_clip_options);
        let mut out: *mut byoc_recording = SENT_PTR as *mut _;
        self.desc = format!("byoc_recording_new({a:#x} {role:?}, neutral {neutral}, frame {frame}, stored[{sl}], {:?})", opts.map(|o| (o.key_every, o.interpolation, o.smoothing.kind)));
        let s = call_retry!(self, byoc_recording_new(a as *const _, neutral, frame, sp, sl, op, &mut out));
        let ok = self.status(s, &[role], None);
        if ok && neutral > 3 {
            self.fail("enum-refused", None, format!("clip neutral {neutral} was accepted"));
        }
        if let Some(p) = self.handle_out(ok, out, true) {
            self.add(Kind::Recording, H { p, n: h.n, last_time: f64::NEG_INFINITY, interp: opts.map_or(BYOC_INTERP_LINEAR, |o| o.interpolation), ..Default::default() });
            if self.too_many(Kind::Recording) {
                self.free_one(Kind::Recording);
            }
        }
    }

    /// A range file to load: one a tracker saved, a damaged copy of it, nonsense, or NULL.
    fn range_path(&mut self) -> Option<CString> {
        self.saved_path("range", "byoc-range")
    }

    fn head_turns_path(&mut self) -> Option<CString> {
        self.saved_path("head-turns", "byoc-head-turns")
    }

    /// Where to load a file a tracker saved as `STEM.json` from: that file, a damaged copy
    /// (of a bare header of `format` while none is saved), a missing one, or NULL.
    fn saved_path(&mut self, stem: &str, format: &str) -> Option<CString> {
        let saved = self.dir.join(format!("{stem}.json"));
        match self.r.below(6) {
            0 | 1 => Some(cp(&saved)),
            2 | 3 => {
                let b = self.corrupt(&std::fs::read(&saved).unwrap_or_else(|_| format!("{{\"format\": \"{format}\"}}").into_bytes()));
                let p = self.dir.join(format!("corrupt.{stem}.json"));
                std::fs::write(&p, b).unwrap();
                Some(cp(&p))
            }
            4 => Some(self.path(&self.dir.join(format!("missing.{stem}.json"))).0),
            _ => None,
        }
    }

    fn op_recording(&mut self) {
        let (rec, role) = self.pick(Kind::Recording, false);
        let h = self.meta(Kind::Recording, rec, role);
        match self.r.below(8) {
            7 => {
                let (first, count) = (self.r.below(40) as u32, if self.r.chance(0.3) { 0 } else { self.r.below(30) as u32 });
                let (first, count) = if self.r.chance(0.05) { (u32::MAX, u32::MAX) } else { (first, count) };
                self.desc = format!("byoc_recording_set_head_turns({rec:#x} {role:?}, {first}, {count})");
                let s = call!(self, byoc_recording_set_head_turns(rec as *mut _, first, count));
                self.status(s, &[role], None);
            }
            6 => {
                let path = self.range_path();
                self.desc = format!("byoc_recording_set_range({rec:#x} {role:?}, {path:?})");
                let s = call!(self, byoc_recording_set_range(rec as *mut _, path.as_ref().map_or(null(), |c| c.as_ptr())));
                self.status(s, &[role], None);
            }
            0..=2 => {
                let (t, trole) = self.pick(Kind::Tracker, false);
                let live = role == Role::Live && trole == Role::Live;
                let face_ok = live && self.budget("record-face", 2, 4_000);
                let blank_ok = live && !face_ok && self.budget("record-blank", 4, 1_000);
                let (frame, what) = self.frame(face_ok, blank_ok);
                let last = if h.last_time.is_finite() { h.last_time } else { 0.0 };
                let time = match self.r.below(20) {
                    0 => self.r.pick(NASTY_F64),
                    1 => last - 1.0,
                    _ => last + 1.0 / 30.0,
                };
                let fptr = frame.as_ref().map_or(null(), |f| f as *const byoc_frame);
                let mut found = u32::from_ne_bytes([SENT; 4]);
                self.desc = format!("byoc_recording_push({rec:#x} {role:?}, {t:#x} {trole:?}, {what} frame, time {time})");
                let s = call!(self, byoc_recording_push(rec as *mut _, t as *mut _, fptr, time, &mut found));
                if self.status(s, &[role, trole], None) {
                    if found > 1 {
                        self.fail("flag", None, format!("found = {found}"));
                    }
                    if time < last && h.last_time.is_finite() {
                        self.fail("time-order", None, format!("time {time} accepted after {last}"));
                    }
                    if let Some(h) = self.get_mut(Kind::Recording, rec) {
                        h.last_time = time;
                        h.m += 1;
                    }
                } else {
                    self.untouched("found", found == u32::from_ne_bytes([SENT; 4]));
                }
            }
            3 => {
                let (mut frames, mut faces) = (SENT_PTR, SENT_PTR);
                self.desc = format!("byoc_recording_counts({rec:#x} {role:?})");
                let s = call!(self, byoc_recording_counts(rec as *const _, &mut frames, if self.r.chance(0.2) { null_mut() } else { &mut faces }));
                if self.status(s, &[role], None) {
                    if role == Role::Live && frames != h.m {
                        self.fail("counts", None, format!("{frames} frames, {} pushed", h.m));
                    }
                } else {
                    self.untouched("counts", frames == SENT_PTR && faces == SENT_PTR);
                }
            }
            4 => {
                let picture = if self.r.chance(0.9) { self.r.below(2) as u32 } else { 2 };
                let ramp = if self.r.chance(0.5) { None } else { Some(byoc_ramp { rise: 0.2, hold: 0.2, fall: 0.2, easing: if self.r.chance(0.9) { 1 } else { 9 }, fps: 30.0 }) };
                let rpp = ramp.as_ref().map_or(null(), |r| r as *const byoc_ramp);
                let mut out: *mut byoc_clip = SENT_PTR as *mut _;
                let null_out = self.r.chance(0.05);
                self.desc = format!("byoc_recording_finish({rec:#x} {role:?}, picture {picture}, ramp {:?})", ramp.map(|r| r.easing));
                let s = call!(self, byoc_recording_finish(rec as *const _, picture, rpp, if null_out { null_mut() } else { &mut out }));
                let ok = self.status(s, &[role], None);
                if ok && (picture > 1 || null_out) {
                    self.fail("misuse-refused", None, format!("picture {picture}, NULL out {null_out} accepted"));
                }
                if let Some(p) = self.handle_out(ok, out, !null_out) {
                    let mut frames = SENT_PTR;
                    let s = call!(self, byoc_clip_frame_count(p as *const _, &mut frames));
                    self.status(s, &[Role::Live], None);
                    if picture == 0 && frames != h.m {
                        self.fail("counts", None, format!("a clip of {frames} frames from {} pushed", h.m));
                    }
                    let last_time = if picture == 1 { f64::INFINITY } else { h.last_time };
                    self.add(Kind::Clip, H { p, n: h.n, m: frames, last_time, interp: h.interp, ..Default::default() });
                    if self.too_many(Kind::Clip) {
                        self.free_one(Kind::Clip);
                    }
                }
            }
            _ => {
                self.desc = format!("byoc_recording_free({rec:#x} {role:?})");
                call!(self, byoc_recording_free(rec as *mut _));
                if role == Role::Live {
                    self.forget(Kind::Recording, rec);
                }
            }
        }
    }

    fn tracker_process(&mut self, t: usize, role: Role, h: &H) {
        let live = role == Role::Live;
        let face_ok = live && self.budget("track-face", 2, 4_000);
        let blank_ok = live && !face_ok && self.budget("track-blank", 4, 1_000);
        let (frame, what) = self.frame(face_ok, blank_ok);
        let last = if h.last_time.is_finite() { h.last_time } else { 0.0 };
        let time = match self.r.below(20) {
            0 => self.r.pick(NASTY_F64),
            1 => last - 1.0,
            _ => last + 1.0 / 30.0,
        };
        let need = h.n;
        let cap = need + 3;
        let mut co = Buf::new(cap);
        let cl = if self.r.chance(0.85) { need } else { lying_len(&mut self.r, need, cap, 4) };
        let mut lm = Buf::new(468 * 3);
        let (lp, ll) = match self.r.below(4) {
            0 => (lm.f32p(), 468 * 3),
            1 => (lm.f32p(), self.r.below(468 * 3)),
            _ => (null_mut(), 0),
        };
        let mut fe = Buf::new(BYOC_FEATURE_LEN);
        let (fp, fl) = match self.r.below(4) {
            0 => (fe.f32p(), BYOC_FEATURE_LEN),
            1 => (fe.misaligned(), BYOC_FEATURE_LEN),
            _ => (null_mut(), 0),
        };
        let mut face = sent::<byoc_face>();
        let null_face = self.r.chance(0.03);
        let fptr = frame.as_ref().map_or(null(), |f| f as *const byoc_frame);
        self.desc = format!("byoc_tracker_process({t:#x} {role:?}, {what} frame, time {time}, coefficients[{cl}], landmarks[{ll}], features[{fl}])");
        let s = call!(self, byoc_tracker_process(t as *mut _, fptr, time, if null_face { null_mut() } else { &mut face }, co.f32p(), cl, lp, ll, fp, fl));
        if self.status(s, &[role], None) {
            if live {
                if let Some(h) = self.get_mut(Kind::Tracker, t) {
                    h.last_time = time;
                }
            }
            if face.found == 1 {
                let f = [face.score, face.yaw, face.pitch, face.roll, face.rotation[0], face.rotation[1], face.rotation[2], face.rotation[3], face.translation[0], face.translation[1], face.translation[2], face.scale];
                self.finite("face", &f, None);
                self.finite("coefficients", &co.f32s(need), None);
                if !lp.is_null() {
                    self.finite("landmarks", &lm.f32s(468 * 3), None);
                }
                if !fp.is_null() {
                    self.finite("features", &fe.f32s(BYOC_FEATURE_LEN), None);
                }
                if face.coefficient_count as usize != need || !co.untouched_from(need) {
                    self.fail("no-write-past-needed", None, format!("coefficient_count {} for {need} outputs", face.coefficient_count));
                }
            } else if face.found == 0 {
                if !co.untouched() || !lm.untouched() || !fe.untouched() {
                    self.fail("untouched-when-no-face", None, "buffers written although no face was found".into());
                }
            } else {
                self.fail("flag", None, format!("face.found = {}", face.found));
            }
        } else {
            self.untouched("face / buffers", is_sent(&face) && co.untouched() && lm.untouched() && fe.untouched());
        }
    }

    /// Frees everything this thread still holds.
    fn finish(mut self) -> Report {
        for k in KINDS {
            while let Some(h) = self.pools[kidx(k)].pop() {
                live().remove(&h.p);
                self.free_raw(k, h.p);
            }
        }
        Report { calls: self.calls, ops: self.op, counts: self.counts.into_iter().collect(), known: self.known, failures: self.failures, oracles: self.oracles, seed: self.seed }
    }
}

trait Pipe: Sized {
    fn pipe<R>(self, f: impl FnOnce(Self) -> R) -> R {
        f(self)
    }
}
impl<T> Pipe for T {}

/// The paths where two JSON documents differ; `true` when both are numbers within 1e-6.
fn json_diff(path: &str, a: &serde_json::Value, b: &serde_json::Value, out: &mut Vec<(String, bool)>) {
    use serde_json::Value::*;
    match (a, b) {
        (Object(x), Object(y)) => {
            for (k, v) in x {
                match y.get(k) {
                    Some(w) => json_diff(&format!("{path}.{k}"), v, w, out),
                    None => out.push((format!("{path}.{k}"), false)),
                }
            }
            for k in y.keys().filter(|k| !x.contains_key(*k)) {
                out.push((format!("{path}.{k}"), false));
            }
        }
        (Array(x), Array(y)) if x.len() == y.len() => {
            for (i, (v, w)) in x.iter().zip(y).enumerate() {
                json_diff(&format!("{path}[{i}]"), v, w, out);
            }
        }
        (Number(x), Number(y)) => {
            if x != y {
                let (p, q) = (x.as_f64().unwrap_or(f64::NAN), y.as_f64().unwrap_or(f64::NAN));
                out.push((path.to_string(), (p - q).abs() <= 1e-6));
            }
        }
        _ => {
            if a != b {
                out.push((path.to_string(), false));
            }
        }
    }
}

fn thread_run(fx: &Fix, sh: &Shared, cfg: &Config, tid: usize, per_thread: u64, start: Instant) -> Report {
    let seed = cfg.seed + tid as u64;
    let mut w = World::new(fx, sh, cfg, seed, tid);
    while w.calls < per_thread {
        if let Some(s) = cfg.seconds {
            if w.op % 64 == 0 && start.elapsed().as_secs_f64() >= s {
                break;
            }
        }
        w.step();
        if cfg.trace {
            eprintln!("trace seed {seed} op {} call {}: {}", w.op, w.calls, w.desc);
        }
    }
    w.finish()
}

#[test]
fn random_call_sequences_keep_the_abi_contract() {
    if !common::models() {
        return;
    }
    let cfg = Config::from_env();
    let fx = fixtures();
    let sh = shared_handles(&fx);
    let per_thread = cfg.calls.div_ceil(cfg.threads as u64);
    println!(
        "abi_fuzz: {} threads, seeds {}..={}, {} calls{}; known bugs exempted: {}",
        cfg.threads,
        cfg.seed,
        cfg.seed + cfg.threads as u64 - 1,
        if cfg.calls == u64::MAX { "unlimited".into() } else { cfg.calls.to_string() },
        cfg.seconds.map(|s| format!(", {s} s")).unwrap_or_default(),
        KNOWN.iter().filter(|k| !cfg.enabled.contains(k.id)).map(|k| k.id).collect::<Vec<_>>().join(", ")
    );
    let start = Instant::now();
    let reports: Vec<Report> = std::thread::scope(|s| {
        let hs: Vec<_> = (0..cfg.threads).map(|t| {
            let (fx, sh, cfg) = (&fx, &sh, &cfg);
            s.spawn(move || thread_run(fx, sh, cfg, t, per_thread, start))
        }).collect();
        hs.into_iter().map(|h| h.join().expect("a fuzz thread panicked")).collect()
    });
    let secs = start.elapsed().as_secs_f64();
    // the shared handles go last
    byoc_binding_free(sh.binding as *mut _);
    byoc_clip_free(sh.clip as *mut _);
    byoc_adapter_free(sh.adapter as *mut _);
    let _ = std::fs::remove_dir_all(&fx.tmp);

    let calls: u64 = reports.iter().map(|r| r.calls).sum();
    let ops: u64 = reports.iter().map(|r| r.ops).sum();
    let mut counts: BTreeMap<&str, (u64, f64)> = BTreeMap::new();
    let mut known: BTreeMap<&str, u64> = BTreeMap::new();
    let mut oracles: BTreeMap<String, u64> = BTreeMap::new();
    for r in &reports {
        for (k, v) in &r.counts {
            let e = counts.entry(k).or_insert((0, 0.0));
            e.0 += v.0;
            e.1 += v.1;
        }
        for (k, v) in &r.known {
            *known.entry(k).or_insert(0) += v;
        }
        for (k, v) in &r.oracles {
            *oracles.entry(k.clone()).or_insert(0) += v;
        }
    }
    let summary = format!("abi_fuzz: {calls} calls ({ops} ops) in {secs:.1} s: {:.0} calls/s on {} threads, {} exports called", calls as f64 / secs, cfg.threads, counts.len());
    println!("{summary}");
    // straight to stderr, past the test harness's capture: `make test` shows the figure
    {
        use std::io::Write;
        let least = counts.iter().min_by_key(|(_, (n, _))| *n).map(|(k, (n, _))| format!("{k} {n}")).unwrap_or_default();
        let _ = writeln!(std::io::stderr(), "{summary} (fewest: {least}); known bugs exempted: {:?}", known);
    }
    println!("abi_fuzz: calls per export (and the seconds spent in them, all threads):");
    for (k, (n, t)) in &counts {
        println!("  {n:>9} {t:>8.2} s  {k}");
    }
    for k in KNOWN {
        if let Some(n) = known.get(k.id) {
            println!("abi_fuzz: known bug {} (issue {}): {n} times exempted: {}", k.id, k.item, k.what);
        }
    }
    let failing: Vec<&Report> = reports.iter().filter(|r| !r.failures.is_empty()).collect();
    for r in &failing {
        println!("abi_fuzz: seed {} failed {} oracles; first: {}", r.seed, r.failures.len(), r.failures[0]);
    }
    let uncalled: Vec<&&str> = EXPORTS.iter().filter(|e| !counts.contains_key(**e)).collect();
    assert!(uncalled.is_empty() || cfg.seconds.is_some() && calls < 50_000, "exports never called: {uncalled:?}");
    assert!(
        failing.is_empty(),
        "{} oracle failures {oracles:?}; failing seeds {:?} (reproduce one with BYOC_FUZZ_SEED=<seed> BYOC_FUZZ_THREADS=1 BYOC_FUZZ_TRACE=1)",
        oracles.values().sum::<u64>(),
        failing.iter().map(|r| r.seed).collect::<Vec<_>>()
    );
}
