//! Regression tests for what fuzzing the ABI and corrupting files found (issue 14): a
//! user's work is never lost, bad input never crashes, success means finite numbers,
//! and one call's resources are bounded.

mod common;

use std::ffi::{c_char, CString};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::ptr::{null, null_mut};

use byoc_core::adapter::train::{self, FeedbackSample, FinetuneConfig, TrainConfig};
use byoc_core::adapter::{file, Adapter, NormalizationKind};
use byoc_core::synth::dataset::{Dataset, Manifest, Spec};
use byoc_core::face::features::{FEATURE_LEN, FEATURE_VERSION, SHAPE_LEN};
use byoc::adapter::*;
use byoc::byoc_status::{self, *};
use byoc::clip::*;
use byoc::tracker::*;
use byoc::*;
use byoc_core::util::rng::Rng;

fn last_error() -> String {
    let n = byoc_last_error(null_mut(), 0);
    let mut buf = vec![0u8; n];
    byoc_last_error(buf.as_mut_ptr() as *mut c_char, n);
    String::from_utf8_lossy(&buf[..n - 1]).into_owned()
}

fn ok(s: byoc_status) {
    assert_eq!(s, BYOC_OK, "{}", last_error());
}

fn cstr(p: &Path) -> CString {
    CString::new(p.to_str().unwrap()).unwrap()
}

fn byoc_cli() -> Command {
    let mut c = Command::new(common::byoc_bin());
    c.env("BYOC_HOME", common::home());
    c
}

fn character(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("Samples~/Characters").join(name)
}

const NAMES: [&str; 4] = ["jawOpen", "eyeBlinkLeft", "mouthSmileLeft", "browInnerUp"];

/// A small dataset made of numbers (no renders): the labels are a function of the score
/// block, so an adapter can learn something. `found` says per split whether faces were found.
fn synthetic(n: usize, found_in_test: bool) -> Dataset {
    let mut spec = Spec::new(n, 3);
    spec.split = [n - 2 * (n / 5), n / 5, n / 5];
    let mut rng = Rng::new(11);
    let mut features = vec![0.0f32; n * FEATURE_LEN];
    let mut coefficients = vec![0.0f32; n * NAMES.len()];
    for i in 0..n {
        let row = &mut features[i * FEATURE_LEN..(i + 1) * FEATURE_LEN];
        for v in row.iter_mut() {
            *v = rng.range(-0.05, 0.05);
        }
        for (j, c) in coefficients[i * NAMES.len()..(i + 1) * NAMES.len()].iter_mut().enumerate() {
            *c = rng.f32();
            row[SHAPE_LEN + j] = *c * 0.8;
        }
    }
    let test = spec.split[0] + spec.split[1];
    let found = (0..n).map(|i| found_in_test || i < test).collect();
    let manifest = Manifest {
        format_version: byoc_core::synth::dataset::FORMAT_VERSION,
        character: "synthetic".into(),
        topology: NAMES.iter().map(|s| s.to_string()).collect(),
        feature_version: FEATURE_VERSION,
        feature_len: FEATURE_LEN,
        reference: "synthetic-reference".into(),
        spec,
        n,
        detection_rate: 1.0,
        detector_checked: None,
        presence_rate: 1.0,
        seconds: 0.0,
        renders_per_s: 0.0,
        reader_version: byoc_core::synth::dataset::READER_VERSION,
        source: None,
        mirror: None,
        motions: false,
        expressions_by_motion: false,
        rest_turns: 0,
    };
    Dataset { manifest, features, coefficients, pose: vec![0.0; n * 3], found, motions: None }
}

fn quick() -> TrainConfig {
    TrainConfig { hidden: 16, max_epochs: 3, normalization: NormalizationKind::Pca { components: 8, whiten: false }, ..Default::default() }
}

fn trained(d: &Dataset) -> Adapter {
    let mut t = train::Trainer::new(d, quick()).unwrap();
    while !t.step(1).done {}
    t.finish().unwrap()
}

fn saved_dataset(tag: &str, d: &Dataset) -> PathBuf {
    let dir = common::tmp_dir(tag);
    d.save(&dir.join("data")).unwrap();
    dir.join("data")
}

// ---- 1. a saved adapter always loads ---------------------------------------------------

#[test]
fn an_adapter_finished_before_any_step_saves_and_loads() {
    let d = synthetic(60, true);
    let a = train::Trainer::new(&d, quick()).unwrap().finish().unwrap();
    assert!(!a.meta.metrics.val_mae.is_finite(), "no epoch ran: the validation MAE is unknown");
    let back = file::from_bytes(&file::to_bytes(&a), "finished early").unwrap();
    assert!(back.meta.metrics.val_mae.is_nan(), "unknown stays unknown");
    assert_eq!(back.mlp.w1, a.mlp.w1);
    assert_eq!(back.meta.metrics.test_mae, a.meta.metrics.test_mae);
}

#[test]
fn an_adapter_whose_test_split_found_no_face_saves_and_loads() {
    let d = synthetic(60, false);
    let a = trained(&d);
    assert!(a.meta.metrics.test_mae.is_nan(), "no test sample: the test MAE is unknown");
    let back = file::from_bytes(&file::to_bytes(&a), "no test faces").unwrap();
    assert!(back.meta.metrics.test_mae.is_nan());
    assert_eq!(back.meta.metrics.val_mae, a.meta.metrics.val_mae);
    assert_eq!(back.mlp.w2, a.mlp.w2);
}

#[test]
fn the_abi_trainer_finished_at_once_gives_an_adapter_that_loads_again() {
    let dir = saved_dataset("rel-finish", &synthetic(60, true));
    let mut ds = null_mut();
    ok(byoc_dataset_load(cstr(&dir).as_ptr(), null(), null(), &mut ds));
    let mut o = unsafe { std::mem::zeroed::<byoc_train_options>() };
    ok(byoc_train_options_default(&mut o));
    o.hidden = 8;
    let mut t = null_mut();
    ok(byoc_trainer_new(ds, &o, &mut t));
    let mut a = null_mut();
    ok(byoc_trainer_finish(t, &mut a));
    let path = cstr(&dir.with_file_name("early.byoc"));
    ok(byoc_adapter_save(a, path.as_ptr()));
    let mut b = null_mut();
    ok(byoc_adapter_load(path.as_ptr(), &mut b));
    let mut m = byoc_adapter_metrics::default();
    ok(byoc_adapter_get_metrics(b, &mut m));
    assert!(m.val_mae.is_nan(), "an unknown figure reads as NaN: {}", m.val_mae);
    for h in [a, b] {
        byoc_adapter_free(h);
    }
    byoc_trainer_free(t);
    byoc_dataset_free(ds);
}

#[test]
fn the_abi_trainer_trains_at_the_prior_and_mirror_settings_it_is_given_and_refuses_bad_ones() {
    let dir = saved_dataset("rel-prior", &synthetic(60, true));
    let mut ds = null_mut();
    ok(byoc_dataset_load(cstr(&dir).as_ptr(), null(), null(), &mut ds));
    let mut o = unsafe { std::mem::zeroed::<byoc_train_options>() };
    ok(byoc_train_options_default(&mut o));
    let lib = TrainConfig::default();
    assert_eq!((o.mediapipe_prior, o.prior_in_loss, o.mirror), (lib.mediapipe_prior, lib.prior_in_loss as u32, lib.mirror as u32), "the ABI's defaults are the library's");
    o.hidden = 8;
    o.max_epochs = 2;
    for (prior, flag, mirror, named) in [(f32::NAN, 0, 1, "mediapipe_prior"), (1.5, 0, 1, "mediapipe_prior"), (-0.1, 0, 1, "mediapipe_prior"), (0.5, 2, 1, "prior_in_loss"), (0.5, 0, 2, "mirror")] {
        let mut t = null_mut();
        assert_eq!(byoc_trainer_new(ds, &byoc_train_options { mediapipe_prior: prior, prior_in_loss: flag, mirror, ..o }, &mut t), BYOC_ERR_INVALID_ARGUMENT);
        assert!(last_error().contains(named), "{}", last_error());
        assert!(t.is_null());
    }
    o.mediapipe_prior = 0.75;
    o.prior_in_loss = 1;
    o.mirror = 0;
    let mut t = null_mut();
    ok(byoc_trainer_new(ds, &o, &mut t));
    let mut p = byoc_train_progress::default();
    while {
        ok(byoc_trainer_step(t, 1, &mut p));
        p.done == 0
    } {}
    let mut a = null_mut();
    ok(byoc_trainer_finish(t, &mut a));
    let path = dir.with_file_name("through.byoc");
    ok(byoc_adapter_save(a, cstr(&path).as_ptr()));
    let saved = file::from_bytes(&std::fs::read(&path).unwrap(), "through").unwrap();
    assert_eq!(saved.meta.training.mediapipe_prior, 0.75);
    assert!(saved.meta.training.prior_in_loss, "trained through the prior, as asked");
    assert!(!saved.meta.training.mirror, "and without mirror images, as asked");
    byoc_adapter_free(a);
    byoc_trainer_free(t);
    byoc_dataset_free(ds);
}

#[test]
fn byoc_train_writes_an_adapter_that_loads_even_without_test_faces() {
    if !common::models() {
        return;
    }
    let dir = saved_dataset("rel-train-cli", &synthetic(60, false));
    let out = dir.with_file_name("cli.byoc");
    let o = byoc_cli()
        .args(["train", "--hidden", "8", "--max-epochs", "2", "--normalization", "pcaraw:8", "--dataset"])
        .arg(&dir)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let a = file::load(&out).unwrap_or_else(|e| panic!("byoc train wrote a file it cannot load: {e}"));
    assert!(a.meta.metrics.test_mae.is_nan());
}

// ---- 2. a failed fine-tune changes nothing ------------------------------------------

#[test]
fn a_fine_tune_that_diverges_leaves_the_adapter_exactly_as_it_was() {
    let d = synthetic(60, true);
    let base = trained(&d);
    let before = file::to_bytes(&base);
    // a rehearsal set whose features are huge but finite (offsets and scores alike,
    // whichever block the adapter reads): the forward pass and the gradients overflow
    let mut rehearsal = d.clone();
    for i in 0..rehearsal.manifest.spec.split[0] {
        rehearsal.features[i * FEATURE_LEN..(i + 1) * FEATURE_LEN].fill(f32::MAX);
    }
    let feedback = vec![FeedbackSample { features: d.feature_row(0).to_vec(), pose: [0.0; 3], coefficients: vec![0.5; NAMES.len()], adjusted: vec![0] }];
    let mut a = base.clone();
    let e = train::finetune(&mut a, &feedback, Some(&rehearsal), &FinetuneConfig { epochs: 3, ..Default::default() }).unwrap_err();
    assert!(e.to_string().contains("diverged"), "{e}");
    assert!(a.mlp.is_finite(), "NaN weights left behind");
    assert_eq!(file::to_bytes(&a), before, "the failed fine-tune changed the adapter");
    assert!(a.meta.finetunes.is_empty());
}

#[test]
fn a_dataset_with_absurd_values_is_refused_on_load() {
    let mut d = synthetic(60, true);
    d.features[5 * FEATURE_LEN + SHAPE_LEN] = 1e30;
    let dir = saved_dataset("rel-absurd", &d);
    let e = Dataset::load(&dir).err().expect("refused").to_string();
    assert!(e.contains("features.f32"), "{e}");
}

// ---- 3. saves from several threads are atomic ----------------------------------------

#[test]
fn concurrent_saves_and_loads_of_one_adapter_file_never_tear() {
    let d = synthetic(60, true);
    let a = std::sync::Arc::new(trained(&d));
    let dir = common::tmp_dir("rel-concurrent");
    let path = std::sync::Arc::new(dir.join("shared.byoc"));
    file::save(&a, &path).unwrap();
    let threads: Vec<_> = (0..6)
        .map(|k| {
            let (a, path) = (a.clone(), path.clone());
            std::thread::spawn(move || {
                let mut failures = Vec::new();
                for _ in 0..40 {
                    let r = if k % 2 == 0 { file::save(&a, &path).map(|_| ()) } else { file::load(&path).map(|_| ()) };
                    if let Err(e) = r {
                        failures.push(e.to_string());
                    }
                }
                failures
            })
        })
        .collect();
    let failures: Vec<String> = threads.into_iter().flat_map(|t| t.join().unwrap()).collect();
    assert!(failures.is_empty(), "{} failed saves or loads, e.g. {}", failures.len(), failures[0]);
    let left: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(left.len(), 1, "temporary files left behind: {left:?}");
}

// ---- 6. sizes are checked before allocating ------------------------------------------

#[test]
fn a_huge_hidden_layer_is_refused_not_allocated() {
    if !common::models() {
        return;
    }
    let d = synthetic(60, true);
    let e = train::Trainer::new(&d, TrainConfig { hidden: u32::MAX as usize, ..quick() }).err().expect("refused");
    assert!(e.to_string().contains("hidden"), "{e}");

    let dir = saved_dataset("rel-hidden", &d);
    let mut ds = null_mut();
    ok(byoc_dataset_load(cstr(&dir).as_ptr(), null(), null(), &mut ds));
    let mut o = unsafe { std::mem::zeroed::<byoc_train_options>() };
    ok(byoc_train_options_default(&mut o));
    o.hidden = u32::MAX;
    let mut t = null_mut();
    assert_eq!(byoc_trainer_new(ds, &o, &mut t), BYOC_ERR_INVALID_ARGUMENT);
    assert!(last_error().contains("hidden"), "{}", last_error());
    assert!(t.is_null());
    byoc_dataset_free(ds);

    let out = dir.with_file_name("never.byoc");
    let o = byoc_cli().args(["train", "--hidden", "4294967295", "--dataset"]).arg(&dir).arg("--out").arg(&out).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("hidden"), "{err}");
    let o = byoc_cli().args(["adapt", "--hidden", "4294967295", "--n", "20", "--character"]).arg(character("astronaut_simple25.glb")).arg("--out").arg(&out).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("hidden"), "{err}");
    assert!(!out.exists());
}

// ---- 7. malformed accessors are errors ------------------------------------------------

/// A copy of a sample character with its first index accessor's component type replaced.
fn glb_with_index_type(tag: &str, component_type: u64) -> PathBuf {
    let bytes = std::fs::read(character("astronaut_simple25.glb")).unwrap();
    let json_len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let mut json: serde_json::Value = serde_json::from_slice(&bytes[20..20 + json_len]).unwrap();
    let index = json["meshes"][0]["primitives"][0]["indices"].as_u64().unwrap() as usize;
    json["accessors"][index]["componentType"] = component_type.into();
    let mut text = serde_json::to_vec(&json).unwrap();
    while text.len() % 4 != 0 {
        text.push(b' ');
    }
    let rest = &bytes[20 + json_len..];
    let mut out = Vec::new();
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&((12 + 8 + text.len() + rest.len()) as u32).to_le_bytes());
    out.extend_from_slice(&(text.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&text);
    out.extend_from_slice(rest);
    let p = common::tmp_dir(tag).join("float_indices.glb");
    std::fs::write(&p, out).unwrap();
    p
}

#[test]
fn a_glb_with_float_indices_is_an_error_not_a_panic() {
    if !common::models() {
        return;
    }
    let p = glb_with_index_type("rel-float-index", 5126);
    let e = byoc_core::synth::character::load(&p, None).err().expect("refused").to_string();
    assert!(e.contains("float_indices.glb") && e.contains("indices"), "{e}");
    let o = byoc_cli().args(["character", "info"]).arg(&p).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(!err.contains("panicked"), "{err}");

    // through the ABI: a format error, not an internal one
    let results = serde_json::json!({
        "format": "byoc-results", "version": 1, "names": ["jawOpen"], "fps": 10.0,
        "settings": {"key_every": 5, "interpolation": "linear", "smoothing": {"kind": "none"}},
        "ramp": null, "user_keys": [], "removed_keys": [], "adjustments": [], "preference": null,
        "frames": (0..2).map(|i| serde_json::json!({"time": i as f64 * 0.1, "found": true, "key": true, "adjusted": false,
            "coefficients": [0.5], "rotation": [0.0, 0.0, 0.0, 1.0], "yaw_pitch_roll": [0.0, 0.0, 0.0],
            "raw": [0.5], "raw_rotation": [0.0, 0.0, 0.0, 1.0]})).collect::<Vec<_>>()
    });
    let rp = p.with_file_name("r.json");
    std::fs::write(&rp, results.to_string()).unwrap();
    let mut clip = null_mut();
    ok(byoc_clip_import_json(cstr(&rp).as_ptr(), &mut clip));
    let out = cstr(&p.with_file_name("out.glb"));
    assert_eq!(byoc_clip_export_glb(clip, cstr(&p).as_ptr(), out.as_ptr()), BYOC_ERR_FORMAT, "{}", last_error());
    byoc_clip_free(clip);
}

#[test]
fn an_index_accessor_running_past_its_buffer_view_is_an_error() {
    let bytes = std::fs::read(character("astronaut_simple25.glb")).unwrap();
    let json_len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let mut json: serde_json::Value = serde_json::from_slice(&bytes[20..20 + json_len]).unwrap();
    let index = json["meshes"][0]["primitives"][0]["indices"].as_u64().unwrap() as usize;
    json["accessors"][index]["count"] = 1_000_000_000u64.into();
    let mut text = serde_json::to_vec(&json).unwrap();
    while text.len() % 4 != 0 {
        text.push(b' ');
    }
    let rest = &bytes[20 + json_len..];
    let mut out = Vec::new();
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&((20 + text.len() + rest.len()) as u32).to_le_bytes());
    out.extend_from_slice(&(text.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&text);
    out.extend_from_slice(rest);
    let p = common::tmp_dir("rel-long-index").join("long.glb");
    std::fs::write(&p, out).unwrap();
    let e = byoc_core::synth::character::load(&p, None).err().expect("refused").to_string();
    assert!(e.contains("long.glb"), "{e}");
}

// ---- 8. a dataset's split must fit ----------------------------------------------------

#[test]
fn a_dataset_whose_split_exceeds_n_is_refused_on_load() {
    if !common::models() {
        return;
    }
    let d = synthetic(60, true);
    let dir = saved_dataset("rel-split", &d);
    let ap = dir.with_file_name("a.byoc");
    file::save(&trained(&d), &ap).unwrap();
    let mpath = dir.join("manifest.json");
    let mut m: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&mpath).unwrap()).unwrap();
    m["spec"]["split"] = serde_json::json!([40, 20, 20]);
    std::fs::write(&mpath, m.to_string()).unwrap();
    let e = Dataset::load(&dir).err().expect("refused").to_string();
    assert!(e.contains("split"), "{e}");
    let o = byoc_cli().args(["eval", "--adapter"]).arg(&ap).arg("--dataset").arg(&dir).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("split"), "{err}");
}

// ---- 9. a closed pipe ends the CLI quietly --------------------------------------------

#[cfg(unix)]
#[test]
fn the_cli_exits_quietly_when_its_output_pipe_is_closed() {
    if !common::models() {
        return;
    }
    use std::os::fd::FromRawFd;
    use std::os::unix::process::ExitStatusExt;
    let mut fds = [0i32; 2];
    assert_eq!(unsafe { libc::pipe(fds.as_mut_ptr()) }, 0);
    // the reader is gone before the CLI writes its first line
    unsafe { libc::close(fds[0]) };
    let write_end = unsafe { std::process::Stdio::from_raw_fd(fds[1]) };
    let o = byoc_cli().args(["character", "info"]).arg(character("astronaut_simple25.glb")).stdout(write_end).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert_ne!(o.status.code(), Some(101), "{err}");
    assert!(o.status.success() || o.status.signal() == Some(libc::SIGPIPE), "{:?} {err}", o.status);
}

// ---- 10. handles and counts are checked before any buffer is read -----------------------

#[test]
fn clip_calls_check_the_handle_and_the_count_before_reading_buffers() {
    let face = byoc_face { found: 1, rotation: [0.0, 0.0, 0.0, 1.0], ..Default::default() };
    let two = [0.5f32, 0.5];
    // a lying length with a NULL or freed handle: refused without touching the buffer
    let lie = 1usize << 40;
    assert_eq!(byoc_clip_push(null_mut(), 0.0, &face, two.as_ptr(), lie, null(), 0), BYOC_ERR_NULL);
    assert_eq!(byoc_clip_push(null_mut(), 0.0, &face, two.as_ptr(), 2, two.as_ptr(), lie), BYOC_ERR_NULL);
    assert_eq!(byoc_clip_push(0x1000 as *mut byoc_clip, 0.0, &face, two.as_ptr(), lie, null(), 0), BYOC_ERR_BAD_HANDLE);
    let mut clip = null_mut();
    assert_eq!(byoc_clip_new_from_image(null(), null(), &face, two.as_ptr(), lie, null(), 0, null(), &mut clip), BYOC_ERR_NULL);
    assert_eq!(byoc_clip_new_from_image(null(), null(), &face, two.as_ptr(), 2, two.as_ptr(), lie, null(), &mut clip), BYOC_ERR_NULL);
    assert!(clip.is_null());

    // with a live clip and adapter, a count that is not theirs is refused first
    let d = synthetic(60, true);
    let dir = common::tmp_dir("rel-counts");
    let ap = dir.join("a.byoc");
    file::save(&trained(&d), &ap).unwrap();
    let mut a = null_mut();
    ok(byoc_adapter_load(cstr(&ap).as_ptr(), &mut a));
    ok(byoc_clip_new(a, null(), &mut clip));
    let four = [0.5f32; 4];
    assert_eq!(byoc_clip_push(clip, 0.0, &face, four.as_ptr(), lie, null(), 0), BYOC_ERR_INVALID_ARGUMENT);
    assert_eq!(byoc_clip_push(clip, 0.0, &face, four.as_ptr(), 4, four.as_ptr(), lie), BYOC_ERR_INVALID_ARGUMENT);
    let mut c2 = null_mut();
    assert_eq!(byoc_clip_new_from_image(a, null(), &face, four.as_ptr(), lie, null(), 0, null(), &mut c2), BYOC_ERR_INVALID_ARGUMENT);
    assert_eq!(byoc_clip_new_from_image(a, null(), &face, four.as_ptr(), 4, four.as_ptr(), lie, null(), &mut c2), BYOC_ERR_INVALID_ARGUMENT);
    assert!(c2.is_null());
    ok(byoc_clip_push(clip, 0.0, &face, four.as_ptr(), 4, null(), 0));
    byoc_clip_free(clip);
    byoc_adapter_free(a);
}

// ---- 11. success means finite numbers ---------------------------------------------------

#[test]
fn predicting_from_extreme_features_is_refused_not_nan() {
    let d = synthetic(60, true);
    let a = trained(&d);
    for v in [f32::MAX, -f32::MAX, 1e20] {
        let mut x = d.feature_row(0).to_vec();
        x[SHAPE_LEN] = v;
        match a.predict(&x, [0.0; 3]) {
            Ok(y) => panic!("predicted {y:?} from a feature of {v}"),
            Err(e) => assert!(e.to_string().contains("features"), "{e}"),
        }
    }
    assert!(a.predict(d.feature_row(0), [f32::MAX, 0.0, 0.0]).is_err(), "a pose of FLT_MAX degrees");

    let dir = common::tmp_dir("rel-predict");
    let ap = dir.join("a.byoc");
    file::save(&a, &ap).unwrap();
    let mut h = null_mut();
    ok(byoc_adapter_load(cstr(&ap).as_ptr(), &mut h));
    let x = vec![f32::MAX; FEATURE_LEN];
    let mut out = [7.0f32; 4];
    assert_eq!(byoc_adapter_predict(h, x.as_ptr(), FEATURE_LEN, null(), out.as_mut_ptr(), 4), BYOC_ERR_INVALID_ARGUMENT);
    assert_eq!(out, [7.0; 4], "nothing written on failure");
    ok(byoc_adapter_predict(h, d.feature_row(0).as_ptr(), FEATURE_LEN, null(), out.as_mut_ptr(), 4));
    assert!(out.iter().all(|v| v.is_finite()));
    byoc_adapter_free(h);
}

#[test]
fn a_neutral_of_extreme_values_is_refused_and_coefficients_stay_finite() {
    if !common::models() {
        return;
    }
    let home = cstr(&common::home());
    let mut t = null_mut();
    ok(byoc_tracker_new(home.as_ptr(), null(), null(), &mut t));
    for v in [f32::MAX, 1e6, -1e6] {
        let neutral = vec![v; BYOC_NEUTRAL_LEN];
        assert_eq!(byoc_tracker_set_neutral(t, neutral.as_ptr(), neutral.len()), BYOC_ERR_INVALID_ARGUMENT, "neutral of {v}");
    }
    byoc_tracker_free(t);
    // the largest neutral accepted still gives features an adapter accepts
    let limit = byoc_core::face::features::MAX_NEUTRAL_MAGNITUDE;
    let n = byoc_core::face::features::Neutral::from_values(&vec![limit; BYOC_NEUTRAL_LEN]).unwrap();
    let shape = vec![glam::Vec3::splat(-limit); 468];
    let scores = vec![0.0f32; 52];
    let f = n.features(byoc_core::face::features::Reading { shape: &shape, scores: &scores }).unwrap();
    assert!(f.iter().all(|v| v.abs() <= byoc_core::adapter::MAX_FEATURE_MAGNITUDE), "features of a face and a neutral within their limits exceed the adapter's");
}

// ---- 12. bounded resources ---------------------------------------------------------------

#[test]
fn a_binding_refuses_name_lists_and_names_beyond_its_limits() {
    let long = "a".repeat(byoc_core::anim::binding::MAX_NAME_BYTES + 1);
    let ok_names: Vec<String> = vec!["jawOpen".into()];
    let e = byoc_core::anim::binding::Binding::new(&ok_names, &[long.clone()], 100.0, 0.8).err().expect("refused").to_string();
    assert!(e.contains("bytes"), "{e}");
    let many: Vec<String> = (0..byoc_core::anim::binding::MAX_NAMES + 1).map(|i| format!("n{i}")).collect();
    assert!(byoc_core::anim::binding::Binding::new(&ok_names, &many, 100.0, 0.8).is_err());
    assert!(byoc_core::anim::binding::Binding::new(&many, &ok_names, 100.0, 0.8).is_err());
    // through the ABI the count is checked before a single name is read
    let mut b = null_mut();
    let c = CString::new("x").unwrap();
    let p = [c.as_ptr()];
    assert_eq!(byoc::binding::byoc_binding_new(p.as_ptr(), 1, p.as_ptr(), 1 << 40, 100.0, 0.8, &mut b), BYOC_ERR_INVALID_ARGUMENT);
    assert!(b.is_null());
}

#[test]
fn a_picture_clip_beyond_the_frame_limit_is_refused() {
    let face = byoc_face { found: 1, rotation: [0.0, 0.0, 0.0, 1.0], ..Default::default() };
    let d = synthetic(60, true);
    let dir = common::tmp_dir("rel-picture");
    let ap = dir.join("a.byoc");
    file::save(&trained(&d), &ap).unwrap();
    let mut a = null_mut();
    ok(byoc_adapter_load(cstr(&ap).as_ptr(), &mut a));
    let four = [0.5f32; 4];
    let frames = byoc_core::anim::clip::MAX_PICTURE_FRAMES as f64;
    // one frame more than the limit
    let ramp = byoc_ramp { rise: 0.0, hold: frames / 1000.0, fall: 0.0, easing: BYOC_EASING_LINEAR, fps: 1000.0 };
    let mut clip = null_mut();
    assert_eq!(byoc_clip_new_from_image(a, null(), &face, four.as_ptr(), 4, null(), 0, &ramp, &mut clip), BYOC_ERR_INVALID_ARGUMENT);
    assert!(clip.is_null());
    byoc_adapter_free(a);
}

// ---- found by the ABI fuzzer (tests/abi_fuzz.rs) ---------------------------------------

/// A clip handle on a small synthetic adapter (4 blendshapes) and the adapter.
fn clip_on_synthetic(tag: &str, options: Option<&byoc_clip_options>) -> (*mut byoc_adapter, *mut byoc_clip) {
    let d = synthetic(60, true);
    let ap = common::tmp_dir(tag).join("a.byoc");
    file::save(&trained(&d), &ap).unwrap();
    let mut a = null_mut();
    ok(byoc_adapter_load(cstr(&ap).as_ptr(), &mut a));
    let mut clip = null_mut();
    ok(byoc_clip_new(a, options.map_or(null(), |o| o as *const _), &mut clip));
    (a, clip)
}

#[test]
fn a_refused_rotation_pointer_leaves_the_coefficients_untouched() {
    let (a, clip) = clip_on_synthetic("rel-misaligned", None);
    let face = byoc_face { found: 1, rotation: [0.0, 0.0, 0.0, 1.0], ..Default::default() };
    let four = [0.25f32; 4];
    ok(byoc_clip_push(clip, 0.0, &face, four.as_ptr(), 4, null(), 0));
    ok(byoc_clip_push(clip, 0.1, &face, four.as_ptr(), 4, null(), 0));
    let mut out = [7.0f32; 4];
    let mut rot = [0u32; 5];
    // one byte into the buffer: not aligned for a float
    let misaligned = unsafe { (rot.as_mut_ptr() as *mut u8).add(1) as *mut f32 };
    assert_eq!(byoc_clip_evaluate(clip, 0.05, out.as_mut_ptr(), 4, misaligned), BYOC_ERR_INVALID_ARGUMENT);
    assert_eq!(out, [7.0; 4], "byoc_clip_evaluate wrote coefficients, then refused the rotation");
    assert_eq!(byoc_clip_frame_values(clip, 1, out.as_mut_ptr(), 4, misaligned), BYOC_ERR_INVALID_ARGUMENT);
    assert_eq!(out, [7.0; 4], "byoc_clip_frame_values wrote coefficients, then refused the rotation");
    assert_eq!(rot, [0; 5]);
    // with a good rotation pointer both succeed
    let mut q = [0.0f32; 4];
    ok(byoc_clip_frame_values(clip, 1, out.as_mut_ptr(), 4, q.as_mut_ptr()));
    assert!(out.iter().chain(&q).all(|v| v.is_finite()));
    byoc_clip_free(clip);
    byoc_adapter_free(a);
}

#[test]
fn one_euro_smoothing_stays_finite_over_any_time_step() {
    use byoc_core::anim::smoothing::OneEuro;
    // the settings accept any positive cutoff and any non-negative beta
    for (min_cutoff, beta) in [(1e-45f32, 0.5f32), (1.0, 0.5), (f32::MAX, 0.0), (1.0, f32::MAX), (1e-45, f32::MAX)] {
        for gaps in [[1e-39f64, 1e39, 5e-324, 1e300], [1e-300, 3.5e38, 1e-45, 1e30]] {
            let mut f = OneEuro::new(min_cutoff, beta, 1.0);
            let mut t = 0.0f64;
            let mut last = f.filter(t, 0.0);
            for (k, gap) in gaps.iter().cycle().take(16).enumerate() {
                t += gap;
                let x = [1.0f32, 0.0, f32::MAX, -f32::MAX][k % 4];
                let y = f.filter(t, x);
                assert!(y.is_finite(), "cutoff {min_cutoff}, beta {beta}: {y} after a step of {gap} s to {x}");
                assert!(y >= last.min(x) && y <= last.max(x), "{y} not between the last output {last} and the value {x}");
                last = y;
            }
        }
    }

    // through a clip: every pushed frame's values are finite, and the clip round-trips
    let mut o = unsafe { std::mem::zeroed::<byoc_clip_options>() };
    ok(byoc_clip_options_default(&mut o));
    o.smoothing.kind = BYOC_SMOOTHING_ONE_EURO;
    o.smoothing.min_cutoff = 1e-45;
    o.smoothing.head_min_cutoff = 1e-45;
    let (a, clip) = clip_on_synthetic("rel-one-euro", Some(&o));
    // steps of 1e-39 s, then of ~1e39 s, ~1e300 s and ~1.7e308 s
    for (k, &t) in [0.0f64, 1e-39, 2e-39, 1e39, 1e300, 1.7e308].iter().enumerate() {
        let angle = k as f32 * 0.7;
        let face = byoc_face { found: 1, rotation: [0.0, (angle / 2.0).sin(), 0.0, (angle / 2.0).cos()], ..Default::default() };
        let c = [(k % 2) as f32, 0.5, 1.0 - (k % 2) as f32, 0.0];
        ok(byoc_clip_push(clip, t, &face, c.as_ptr(), 4, null(), 0));
    }
    let mut frames = 0;
    ok(byoc_clip_frame_count(clip, &mut frames));
    for i in 0..frames {
        let (mut v, mut q) = ([0.0f32; 4], [0.0f32; 4]);
        ok(byoc_clip_frame_values(clip, i, v.as_mut_ptr(), 4, q.as_mut_ptr()));
        assert!(v.iter().chain(&q).all(|x| x.is_finite()), "frame {i}: {v:?} {q:?}");
    }
    let path = cstr(&common::tmp_dir("rel-one-euro-json").join("clip.json"));
    ok(byoc_clip_export_json(clip, path.as_ptr()));
    let mut back = null_mut();
    ok(byoc_clip_import_json(path.as_ptr(), &mut back));
    byoc_clip_free(back);
    byoc_clip_free(clip);
    byoc_adapter_free(a);
}

#[test]
fn a_dataset_with_one_huge_finite_feature_is_refused_for_training() {
    let mut d = synthetic(60, true);
    d.features[3 * FEATURE_LEN + SHAPE_LEN] = 1e30;
    let e = train::Trainer::new(&d, quick()).err().expect("training on a feature of 1e30 refused").to_string();
    assert!(e.contains("features"), "{e}");
    // through the ABI such a dataset does not even load
    let dir = saved_dataset("rel-huge-train", &d);
    let mut ds = null_mut();
    assert_eq!(byoc_dataset_load(cstr(&dir).as_ptr(), null(), null(), &mut ds), BYOC_ERR_FORMAT);
    assert!(ds.is_null());
    // the largest accepted value trains to an adapter that predicts finite numbers
    d.features[3 * FEATURE_LEN + SHAPE_LEN] = byoc_core::face::features::MAX_FEATURE_MAGNITUDE;
    let a = trained(&d);
    let y = a.predict(d.feature_row(3), [0.0; 3]).unwrap();
    assert!(y.iter().all(|v| v.is_finite()), "{y:?}");
}

#[test]
fn binding_values_beyond_the_limit_are_refused_and_weights_stay_finite() {
    use byoc::binding::*;
    let jaw = CString::new("jawOpen").unwrap();
    let names = [jaw.as_ptr()];
    let limit = BYOC_BINDING_MAX_MAGNITUDE;
    let mut b = null_mut();
    for scale in [f32::MAX, limit * 2.0] {
        assert_eq!(byoc_binding_new(names.as_ptr(), 1, names.as_ptr(), 1, scale, 0.8, &mut b), BYOC_ERR_INVALID_ARGUMENT, "scale {scale}");
        assert!(b.is_null());
    }
    ok(byoc_binding_new(names.as_ptr(), 1, names.as_ptr(), 1, limit, 0.8, &mut b));
    // finite, but whose products overflow f32
    for (m, o, lo, hi) in [(1.0, 0.0, -f32::MAX, f32::MAX), (f32::MAX, 0.0, 0.0, 1.0), (1.0, 1e30, 0.0, 1.0), (1.0, 0.0, 0.0, limit * 2.0)] {
        assert_eq!(byoc_binding_set_override(b, 0, m, o, lo, hi), BYOC_ERR_INVALID_ARGUMENT, "override {m} {o} {lo} {hi}");
    }
    let mut e = byoc_binding_entry::default();
    ok(byoc_binding_get_entry(b, 0, &mut e));
    assert_eq!((e.multiplier, e.offset, e.min, e.max), (1.0, 0.0, 0.0, 1.0), "a refused override changed the entry");
    // the extremes allowed, with the largest coefficients: finite weights
    ok(byoc_binding_set_override(b, 0, limit, -limit, -limit, limit));
    for c in [f32::MAX, -f32::MAX, 0.0] {
        let mut w = [f32::NAN];
        ok(byoc_binding_apply(b, &c, 1, w.as_mut_ptr(), 1));
        assert!(w[0].is_finite(), "coefficient {c}: weight {}", w[0]);
    }
    byoc_binding_free(b);
}

/// `byoc animate` writes its outputs beside the output folder and moves them in at the end:
/// a run that fails there (here the output path is a file, so the folder cannot be made)
/// leaves that path as it was and no staging folder behind.
#[test]
fn a_failed_animate_changes_nothing_and_leaves_nothing_behind() {
    let Some(adapter) = common::sample_adapter() else { return };
    let dir = common::tmp_dir("animate-staged");
    let animate = |out: &Path| {
        byoc_cli()
            .args(["animate", "--still", "--neutral", "none", "--adapter"])
            .arg(&adapter)
            .arg("--character")
            .arg(common::sample_character("astronaut_arkit52"))
            .arg(common::photo("obama.jpg"))
            .arg("--out")
            .arg(out)
            .output()
            .unwrap()
    };
    let out = dir.join("animated");
    std::fs::write(&out, "a user's file, not a folder").unwrap();
    let run = animate(&out);
    assert!(!run.status.success(), "writing into a file succeeded");
    assert!(String::from_utf8_lossy(&run.stderr).contains("animated"), "{}", String::from_utf8_lossy(&run.stderr));
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "a user's file, not a folder");
    let left: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(left.len(), 1, "only the user's file is left: {left:?}");

    // the same run into a folder: the outputs appear there, and nothing else beside it
    let folder = dir.join("folder");
    let run = animate(&folder);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    for f in ["results.json", "animated.glb", "live_link_face.csv", "frame_00000.png"] {
        assert!(folder.join(f).is_file(), "{f} is missing");
    }
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 2);
}

/// A face library entry that is cut short is a format error through the ABI (the file is
/// bad, not the caller's argument), and the call changes nothing: the count it would
/// have written is left as it was.
#[test]
fn a_corrupt_face_library_entry_is_a_format_error_that_changes_nothing() {
    let own = saved_dataset("rel-library", &synthetic(60, true));
    let mut other = synthetic(40, true);
    other.manifest.character = "other_face".into();
    let library = library_beside(&own, &mut other);

    let mut ds = null_mut();
    ok(byoc_dataset_load(cstr(&own).as_ptr(), null(), null(), &mut ds));
    let mut faces = 0usize;
    ok(byoc_dataset_add_face_library(ds, cstr(&library).as_ptr(), &mut faces));
    assert_eq!(faces, 1);

    std::fs::write(library.join("other_face/features.f32"), b"cut short").unwrap();
    let mut faces = 77usize;
    assert_eq!(byoc_dataset_add_face_library(ds, cstr(&library).as_ptr(), &mut faces), BYOC_ERR_FORMAT, "{}", last_error());
    assert!(last_error().contains("other_face") && last_error().contains("byoc faces"), "{}", last_error());
    assert_eq!(faces, 77, "the count is not written on failure");
    byoc_dataset_free(ds);
}

/// A face library entry `other` beside the dataset folder `own`, read against this build's
/// reference face; the library's folder.
fn library_beside(own: &Path, other: &mut Dataset) -> PathBuf {
    let library = own.with_file_name("faces");
    other.manifest.reference = byoc_core::face::reference::ReferenceFace::builtin().fingerprint();
    byoc_core::synth::library::save_entry(&library, other).unwrap();
    library
}

/// A host's dataset without a mesh (`byoc_dataset_set_mesh` not called) still has a library
/// face of other names added: it is read under the dataset's blendshapes by what the renders
/// of both show each one does, when the trainer starts.
#[test]
fn a_library_face_of_other_names_joins_a_hosts_training() {
    let own = saved_dataset("rel-library-names", &synthetic(60, true));
    let mut other = synthetic(60, true);
    other.manifest.character = "segments_face".into();
    other.manifest.topology = ["Mouth_A", "Lid_L", "Smile_L", "Brow_Up"].iter().map(|s| s.to_string()).collect();
    let n = byoc_core::face::landmarker::NUM_LANDMARKS;
    other.motions = Some(byoc_core::synth::motions::Motions { shapes: vec![vec![glam::Vec3::new(0.0, -0.01, 0.0); n]; 4] });
    let library = library_beside(&own, &mut other);

    let mut ds = null_mut();
    ok(byoc_dataset_load(cstr(&own).as_ptr(), null(), null(), &mut ds));
    let mut faces = 0usize;
    ok(byoc_dataset_add_face_library(ds, cstr(&library).as_ptr(), &mut faces));
    assert_eq!(faces, 1, "the face of other names is not skipped");
    let mut o = unsafe { std::mem::zeroed::<byoc_train_options>() };
    ok(byoc_train_options_default(&mut o));
    o.hidden = 8;
    o.max_epochs = 2;
    let mut t = null_mut();
    ok(byoc_trainer_new(ds, &o, &mut t));
    let mut p = byoc_train_progress::default();
    ok(byoc_trainer_step(t, 2, &mut p));
    let mut a = null_mut();
    ok(byoc_trainer_finish(t, &mut a));
    let mut m = byoc_adapter_metrics::default();
    ok(byoc_adapter_get_metrics(a, &mut m));
    assert!(m.test_mae.is_finite(), "scored on the dataset's own test renders: {}", m.test_mae);
    byoc_adapter_free(a);
    byoc_dataset_free(ds);
}
