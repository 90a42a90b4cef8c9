//! A headless session through the exported C functions only, as a host engine would
//! drive them: train an adapter from the host's renders (dataset + stepped training),
//! track a rendered clip of another sample character, build the clip, adjust, apply the
//! preference, export, re-import, and drive a mock mesh that behaves like Unity's
//! SkinnedMeshRenderer (named blendshapes, weights 0-100, names that differ from the
//! adapter's). The host's own rendering uses the library's renderer in place of a GPU.

mod common;

use std::ffi::{c_char, CString};
use std::path::Path;
use std::ptr::{null, null_mut};
use std::sync::OnceLock;

use byoc_core::synth::character::{self, Character};
use byoc::adapter::*;
use byoc::binding::*;
use byoc::byoc_status::{self, *};
use byoc::clip::*;
use byoc::frame::*;
use byoc::tracker::*;
use byoc::*;
use byoc_core::synth::render::{Camera, RenderOptions, Renderer, Rgba};
use glam::Quat;

fn ok(s: byoc_status) {
    if s != BYOC_OK {
        panic!("{s:?}: {}", last_error());
    }
}

fn last_error() -> String {
    let n = byoc_last_error(null_mut(), 0);
    let mut buf = vec![0u8; n];
    byoc_last_error(buf.as_mut_ptr() as *mut c_char, n);
    String::from_utf8_lossy(&buf[..n - 1]).into_owned()
}

fn cstr(s: &str) -> CString {
    CString::new(s).unwrap()
}

fn cpath(p: &Path) -> CString {
    cstr(p.to_str().unwrap())
}

/// A host-side frame view of a render; `bottom_up` flips the rows first, as Unity
/// textures come.
struct HostFrame {
    data: Vec<u8>,
    width: u32,
    height: u32,
    bottom_up: bool,
}

impl HostFrame {
    fn from_render(img: &Rgba, bottom_up: bool) -> HostFrame {
        let row = img.width as usize * 4;
        let data = if bottom_up { img.data.chunks(row).rev().flatten().copied().collect() } else { img.data.clone() };
        HostFrame { data, width: img.width, height: img.height, bottom_up }
    }
    fn view(&self) -> byoc_frame {
        byoc_frame {
            data: self.data.as_ptr(),
            data_len: self.data.len(),
            width: self.width,
            height: self.height,
            stride: self.width * 4,
            format: BYOC_PIXEL_RGBA8,
            bottom_up: self.bottom_up as u32,
        }
    }
}

/// Behaves like a SkinnedMeshRenderer: blendshapes by index, weights 0..100.
struct MockSkinnedMesh {
    names: Vec<String>,
    weights: Vec<f32>,
}

impl MockSkinnedMesh {
    /// Names as an artist's exporter might write them: `blendShape1.` prefixes,
    /// PascalCase, `_L` / `_R` suffixes, plus a shape the adapter knows nothing of.
    fn from_adapter_names(names: &[String]) -> MockSkinnedMesh {
        let mut mesh: Vec<String> = names
            .iter()
            .map(|n| {
                let mut s = n[..1].to_uppercase() + &n[1..];
                if let Some(base) = s.strip_suffix("Left") {
                    s = format!("{base}_L");
                } else if let Some(base) = s.strip_suffix("Right") {
                    s = format!("{base}_R");
                }
                format!("blendShape1.{s}")
            })
            .collect();
        mesh.push("blendShape1.HairFlip".into());
        let n = mesh.len();
        MockSkinnedMesh { names: mesh, weights: vec![0.0; n] }
    }
    fn set_blendshape_weight(&mut self, index: usize, weight: f32) {
        assert!(index < self.weights.len(), "index out of range");
        assert!(weight.is_finite() && (0.0..=100.0).contains(&weight), "weight {weight}");
        self.weights[index] = weight;
    }
}

fn sample_character(stem: &str) -> (std::path::PathBuf, Character) {
    let p = common::sample_character(stem);
    let c = character::load(&p, None).unwrap();
    (p, c)
}

/// Trains an adapter the way the Unity wizard does: the host renders each requested
/// sample and hands the picture back; training is stepped by the host.
fn adapter_through_the_abi(dir: &Path) -> *mut byoc_adapter {
    static TRAINED: OnceLock<std::path::PathBuf> = OnceLock::new();
    let saved = TRAINED.get_or_init(|| {
        let (_, c) = sample_character("astronaut_arkit52");
        let names: Vec<CString> = c.topology().iter().map(|n| cstr(n)).collect();
        let ptrs: Vec<*const c_char> = names.iter().map(|n| n.as_ptr()).collect();
        let home = cpath(&common::home());
        let mut ds = null_mut();
        let planned = 1500;
        ok(byoc_dataset_new(cstr(&c.name).as_ptr(), ptrs.as_ptr(), ptrs.len(), planned, 5, home.as_ptr(), null(), &mut ds));
        let camera = Camera::front_of_face(&c, 1.35);
        let o = RenderOptions { width: 256, height: 256, ..Default::default() };
        let mut r = Renderer::new();
        let rest = HostFrame::from_render(&r.render(&c, &vec![0.0; names.len()], &camera, &o).unwrap(), true);
        // samples before the rest pose are refused
        let mut coefs = vec![0.0f32; names.len()];
        assert_eq!(byoc_dataset_add(ds, &rest.view(), coefs.as_ptr(), coefs.len(), null_mut()), BYOC_ERR_INVALID_ARGUMENT);
        // the mesh is pinned under the rest pose's landmarks: refused before it
        let (screen, rest_points, deltas) = host_mesh(&c, &camera, &o);
        let vertices = rest_points.len() / 3;
        let mut moving = usize::MAX;
        assert_eq!(byoc_dataset_set_mesh(ds, screen.as_ptr(), rest_points.as_ptr(), vertices, deltas.as_ptr(), deltas.len(), 1, &mut moving), BYOC_ERR_INVALID_ARGUMENT);
        ok(byoc_dataset_set_rest(ds, &rest.view()));
        assert_eq!(byoc_dataset_set_mesh(ds, screen.as_ptr(), rest_points.as_ptr(), vertices, deltas.as_ptr(), deltas.len() - 3, 1, &mut moving), BYOC_ERR_INVALID_ARGUMENT);
        assert_eq!(moving, usize::MAX, "nothing written on an error");
        ok(byoc_dataset_set_mesh(ds, screen.as_ptr(), rest_points.as_ptr(), vertices, deltas.as_ptr(), deltas.len(), 1, &mut moving));
        assert!(moving >= names.len() * 3 / 4 && moving <= names.len(), "{moving} of {} blendshapes move the face", names.len());
        for i in 0..planned {
            ok(byoc_dataset_sample(ds, i, coefs.as_mut_ptr(), coefs.len()));
            let img = HostFrame::from_render(&r.render(&c, &coefs, &camera, &o).unwrap(), true);
            ok(byoc_dataset_add(ds, &img.view(), coefs.as_ptr(), coefs.len(), null_mut()));
        }
        let (mut n, mut found) = (0, 0);
        ok(byoc_dataset_count(ds, &mut n, &mut found));
        assert_eq!(n, planned);
        assert!(found as f64 >= 0.98 * planned as f64, "faces found in {found} of {n} renders");

        let mut opts = unsafe { std::mem::zeroed() };
        ok(byoc_train_options_default(&mut opts));
        opts.max_epochs = 40;
        let mut tr = null_mut();
        ok(byoc_trainer_new(ds, &opts, &mut tr));
        let mut p = byoc_train_progress::default();
        // one handle, two threads: the second is told the handle is busy, no race
        struct Shared(*mut byoc_trainer);
        unsafe impl Send for Shared {}
        let shared = Shared(tr);
        let mut saw_busy = false;
        std::thread::scope(|s| {
            let worker = s.spawn(move || {
                let shared = shared;
                let mut q = byoc_train_progress::default();
                step_when_free(shared.0, 10, &mut q)
            });
            while !worker.is_finished() {
                match byoc_trainer_step(tr, 0, &mut p) {
                    BYOC_ERR_BUSY => saw_busy = true,
                    s => assert_eq!(s, BYOC_OK),
                }
            }
            ok(worker.join().unwrap());
        });
        assert!(saw_busy, "a handle in use by one thread must refuse another");
        let mut last_epoch = 0;
        loop {
            ok(byoc_trainer_step(tr, 5, &mut p));
            assert!(p.epoch > last_epoch || p.done == 1);
            last_epoch = p.epoch;
            if p.done == 1 {
                break;
            }
        }
        let mut a = null_mut();
        ok(byoc_trainer_finish(tr, &mut a));
        // freeing a handle while another thread is inside a call on it: the call finishes
        // on a live object, later calls get BAD_HANDLE
        let mut tr2 = null_mut();
        ok(byoc_trainer_new(ds, &opts, &mut tr2));
        let shared = Shared(tr2);
        std::thread::scope(|s| {
            let worker = s.spawn(move || {
                let shared = shared;
                let mut q = byoc_train_progress::default();
                step_when_free(shared.0, 10, &mut q)
            });
            let mut q = byoc_train_progress::default();
            while !worker.is_finished() && byoc_trainer_step(tr2, 0, &mut q) != BYOC_ERR_BUSY {}
            byoc_trainer_free(tr2);
            assert!(matches!(worker.join().unwrap(), BYOC_OK | BYOC_ERR_BAD_HANDLE));
        });
        let mut q = byoc_train_progress::default();
        assert_eq!(byoc_trainer_step(tr2, 1, &mut q), BYOC_ERR_BAD_HANDLE);
        assert_eq!(byoc_trainer_step(tr, 1, &mut p), BYOC_ERR_STATE, "a finished trainer is spent");
        byoc_trainer_free(tr);
        let mut m = byoc_adapter_metrics::default();
        ok(byoc_adapter_get_metrics(a, &mut m));
        assert!(m.ratio < 1.0 && m.test_mae < m.zero_mae.min(m.baseline_mae), "test MAE {} vs zero {} and mean {}", m.test_mae, m.zero_mae, m.baseline_mae);
        let path = std::env::temp_dir().join(format!("byoc-abi-adapter-{}.byoc", std::process::id()));
        ok(byoc_adapter_save(a, cpath(&path).as_ptr()));
        ok(byoc_dataset_save(ds, cpath(&path.with_extension("dataset")).as_ptr()));
        byoc_adapter_free(a);
        byoc_dataset_free(ds);
        // what the mesh says each blendshape does, as the dataset records it
        let saved = byoc_core::synth::dataset::Dataset::load(&path.with_extension("dataset")).unwrap();
        let m = saved.motions.as_ref().expect("measured on the host's mesh");
        let shape = |n: &str| &m.shapes[saved.manifest.topology.iter().position(|t| t == n).unwrap()];
        let (jaw, blink) = (shape("jawOpen"), shape("eyeBlinkLeft"));
        assert!(jaw[152].y < -0.1 && jaw[152].length() > 4.0 * jaw[10].length(), "jawOpen lowers the chin, not the forehead: {} {}", jaw[152], jaw[10]);
        assert!(blink[386].y < -0.02 && blink[159].length() < 0.25 * blink[386].length(), "eyeBlinkLeft lowers the left upper lid, not the right: {} {}", blink[386], blink[159]);
        let mirror = saved.manifest.mirror.as_ref().expect("sides checked against the motions");
        let at = |n: &str| saved.manifest.topology.iter().position(|t| t == n);
        assert_eq!(mirror[at("eyeBlinkLeft").unwrap()], at("eyeBlinkRight"));
        path
    });
    let copy = dir.join("adapter.byoc");
    std::fs::copy(saved, &copy).unwrap();
    common::copy_dir(&saved.with_extension("dataset"), &dir.join("dataset"));
    let mut a = null_mut();
    ok(byoc_adapter_load(cpath(&copy).as_ptr(), &mut a));
    a
}

/// What a host passes to `byoc_dataset_set_mesh`, the way Unity has it: every vertex of
/// the meshes the blendshapes move, at rest, with its screen position (y from the bottom
/// row, as `WorldToScreenPoint` gives it) and depth along the view, and its motion
/// under each blendshape at full weight.
fn host_mesh(c: &Character, camera: &Camera, o: &RenderOptions) -> (Vec<f32>, Vec<f32>, Vec<f32>) {
    let face = c.face_meshes();
    let k = c.blendshapes.len();
    let vertices = |w: &[f32]| -> Vec<glam::Vec3> { c.pose(w).unwrap().iter().filter(|p| face.contains(&p.primitive.mesh)).flat_map(|p| p.positions.clone()).collect() };
    let rest = vertices(&vec![0.0; k]);
    let forward = (camera.target - camera.eye).normalize();
    let mut screen = Vec::with_capacity(rest.len() * 3);
    for v in &rest {
        let q = camera.project(*v, o).unwrap();
        screen.extend([q.x, o.height as f32 - q.y, (*v - camera.eye).dot(forward)]);
    }
    let mut deltas = Vec::with_capacity(k * rest.len() * 3);
    for j in 0..k {
        let mut w = vec![0.0; k];
        w[j] = 1.0;
        deltas.extend(vertices(&w).iter().zip(&rest).flat_map(|(p, r)| (*p - *r).to_array()));
    }
    (screen, rest.iter().flat_map(|v| v.to_array()).collect(), deltas)
}

/// Steps a trainer, retrying while another thread's polling holds it for an instant.
fn step_when_free(tr: *mut byoc_trainer, epochs: u32, p: &mut byoc_train_progress) -> byoc_status {
    loop {
        match byoc_trainer_step(tr, epochs, p) {
            BYOC_ERR_BUSY => std::thread::yield_now(),
            s => return s,
        }
    }
}

fn adapter_names(a: *const byoc_adapter) -> Vec<String> {
    let mut n = 0;
    ok(byoc_adapter_output_count(a, &mut n));
    (0..n)
        .map(|i| {
            let mut needed = 0;
            assert_eq!(byoc_adapter_name(a, i, null_mut(), 0, &mut needed), BYOC_ERR_BUFFER_TOO_SMALL);
            let mut buf = vec![0u8; needed];
            ok(byoc_adapter_name(a, i, buf.as_mut_ptr() as *mut c_char, needed, null_mut()));
            String::from_utf8(buf[..needed - 1].to_vec()).unwrap()
        })
        .collect()
}

/// The input: another sample character performing (rest, jaw open, rest, smile, rest)
/// while its head turns, at an irregular frame rate.
fn performance() -> Vec<(f64, HostFrame)> {
    let (_, c) = sample_character("obama_arkit52");
    let jaw = c.blendshape_index("jawOpen").unwrap();
    let smile = [c.blendshape_index("mouthSmileLeft").unwrap(), c.blendshape_index("mouthSmileRight").unwrap()];
    let camera = Camera::front_of_face(&c, 1.6);
    let mut r = Renderer::new();
    let n = 40;
    (0..n)
        .map(|i| {
            let t = i as f32 / (n - 1) as f32;
            let bump = |a: f32, b: f32| if t > a && t < b { (std::f32::consts::PI * (t - a) / (b - a)).sin() } else { 0.0 };
            let mut w = vec![0.0; c.blendshapes.len()];
            w[jaw] = 0.8 * bump(0.1, 0.45);
            for s in smile {
                w[s] = 0.9 * bump(0.55, 0.9);
            }
            let o = RenderOptions { width: 320, height: 320, head_rotation: Quat::from_rotation_y((10.0 * (t * std::f32::consts::TAU).sin()).to_radians()), ..Default::default() };
            let time = i as f64 / 25.0 + if i % 3 == 1 { 0.007 } else { 0.0 };
            (time, HostFrame::from_render(&r.render(&c, &w, &camera, &o).unwrap(), i % 2 == 0))
        })
        .collect()
}

#[test]
fn a_headless_session_drives_a_mock_mesh_through_the_c_abi() {
    if !common::models() {
        return;
    }
    assert_eq!(byoc_abi_version(), BYOC_ABI_VERSION);
    let dir = common::tmp_dir("abi-session");
    let adapter = adapter_through_the_abi(&dir);
    let names = adapter_names(adapter);
    assert_eq!(names.len(), 52);

    // tracker: the first face (the performer at rest) is the neutral
    let mut opts = unsafe { std::mem::zeroed() };
    ok(byoc_tracker_options_default(&mut opts));
    opts.neutral = BYOC_NEUTRAL_FIRST_FACE;
    opts.smoothing.kind = BYOC_SMOOTHING_NONE;
    let home = cpath(&common::home());
    let mut tracker = null_mut();
    ok(byoc_tracker_new(home.as_ptr(), null(), &opts, &mut tracker));
    let mut count = 99;
    ok(byoc_tracker_output_count(tracker, &mut count));
    assert_eq!(count, 0, "no adapter yet");
    ok(byoc_tracker_set_adapter(tracker, adapter));
    ok(byoc_tracker_output_count(tracker, &mut count));
    assert_eq!(count, 52);

    // the clip, from the processed frames
    let mut clip = null_mut();
    ok(byoc_clip_new(adapter, null(), &mut clip));
    let mut coefs = vec![0.0f32; 52];
    let mut features = vec![0.0f32; BYOC_FEATURE_LEN];
    let frames = performance();
    let jaw = names.iter().position(|n| n == "jawOpen").unwrap();
    let smile = names.iter().position(|n| n == "mouthSmileLeft").unwrap();
    let mut jaw_track = Vec::new();
    for (time, f) in &frames {
        let mut face = byoc_face::default();
        ok(byoc_tracker_process(tracker, &f.view(), *time, &mut face, coefs.as_mut_ptr(), coefs.len(), null_mut(), 0, features.as_mut_ptr(), features.len()));
        assert_eq!(face.found, 1, "face lost at t = {time}");
        assert_eq!(face.coefficient_count, 52);
        let q = Quat::from_array(face.rotation);
        assert!((q.length() - 1.0).abs() < 1e-4);
        assert!(coefs.iter().all(|c| (0.0..=1.0).contains(c)));
        jaw_track.push(coefs[jaw]);
        ok(byoc_clip_push(clip, *time, &face, coefs.as_ptr(), coefs.len(), features.as_ptr(), features.len()));
    }
    // the performance shows: jaw open in the first half, not at rest
    let peak = jaw_track[8..16].iter().cloned().fold(0.0, f32::max);
    assert!(peak > jaw_track[0] + 0.25, "jawOpen peak {peak} vs rest {}: {jaw_track:?}", jaw_track[0]);
    let mut n = 0;
    ok(byoc_clip_frame_count(clip, &mut n));
    assert_eq!(n, frames.len());
    let mut t_last = 0.0;
    ok(byoc_clip_timing(clip, n - 1, &mut t_last, null_mut(), null_mut()));
    assert_eq!(t_last, frames[n - 1].0, "real timestamps, not a fixed rate");

    // the mock mesh and its binding
    let mut mesh = MockSkinnedMesh::from_adapter_names(&names);
    let src: Vec<CString> = names.iter().map(|s| cstr(s)).collect();
    let src_p: Vec<*const c_char> = src.iter().map(|s| s.as_ptr()).collect();
    let dst: Vec<CString> = mesh.names.iter().map(|s| cstr(s)).collect();
    let dst_p: Vec<*const c_char> = dst.iter().map(|s| s.as_ptr()).collect();
    let mut binding = null_mut();
    ok(byoc_binding_new(src_p.as_ptr(), src_p.len(), dst_p.as_ptr(), dst_p.len(), 100.0, 0.8, &mut binding));
    let (mut entries, mut un_src, mut un_mesh) = (0, 0, 0);
    ok(byoc_binding_counts(binding, &mut entries, &mut un_src, &mut un_mesh));
    assert_eq!((entries, un_src, un_mesh), (52, 0, 1), "every adapter name finds its mesh shape; HairFlip stays unbound");
    let mut unbound = [0u32; 1];
    ok(byoc_binding_unmatched(binding, 1, unbound.as_mut_ptr(), 1));
    assert_eq!(mesh.names[unbound[0] as usize], "blendShape1.HairFlip");

    // human in the loop: adjustments go to the clip and to the feedback log
    let log_path = dir.join("feedback.jsonl");
    let mut log = null_mut();
    ok(byoc_feedback_open(cpath(&log_path).as_ptr(), clip, &mut log));
    let mut logged = 0;
    ok(byoc_clip_adjust(clip, 10, jaw, 1.0, log, &mut logged));
    assert_eq!(logged, 1);
    ok(byoc_clip_adjust(clip, 30, smile, 0.2, log, &mut logged));
    ok(byoc_clip_adjust(clip, 12, smile, 0.95, log, &mut logged));
    let mut undone = 0;
    ok(byoc_clip_undo(clip, log, &mut undone));
    assert_eq!(undone, 1);
    let mut pref = vec![0.0f32; 52];
    ok(byoc_clip_preference(clip, pref.as_mut_ptr(), 52));
    let mut auto10 = vec![0.0f32; 52];
    ok(byoc_clip_auto_values(clip, 10, auto10.as_mut_ptr(), 52));
    assert!((pref[jaw] - (1.0 - auto10[jaw])).abs() < 1e-6);
    ok(byoc_clip_apply_preference(clip));
    let mut v = vec![0.0f32; 52];
    ok(byoc_clip_frame_values(clip, 10, v.as_mut_ptr(), 52, null_mut()));
    assert_eq!(v[jaw], 1.0, "adjusted frames keep exactly what the user set");
    ok(byoc_clip_frame_values(clip, 30, v.as_mut_ptr(), 52, null_mut()));
    assert_eq!(v[smile], 0.2);
    let mut auto35 = vec![0.0f32; 52];
    ok(byoc_clip_auto_values(clip, 35, auto35.as_mut_ptr(), 52));
    ok(byoc_clip_frame_values(clip, 35, v.as_mut_ptr(), 52, null_mut()));
    assert!((v[jaw] - (auto35[jaw] + pref[jaw]).clamp(0.0, 1.0)).abs() < 1e-5, "keyframe 35 carries the preference");
    let mut rows = vec![byoc_diagram_row::default(); n];
    ok(byoc_clip_diagram(clip, rows.as_mut_ptr(), n));
    let adjusted: Vec<usize> = rows.iter().enumerate().filter(|(_, r)| r.adjusted == 1).map(|(i, _)| i).collect();
    assert_eq!(adjusted, vec![10, 30]);
    assert!(rows.iter().enumerate().all(|(i, r)| r.key == (i % 5 == 0 || i == n - 1 || i == 10 || i == 30) as u32));

    // exports
    let json = dir.join("results.json");
    ok(byoc_clip_export_json(clip, cpath(&json).as_ptr()));
    let csv = dir.join("take.csv");
    ok(byoc_clip_export_live_link(clip, cpath(&csv).as_ptr()));
    let glb = dir.join("animated.glb");
    let (astronaut, _) = sample_character("astronaut_arkit52");
    ok(byoc_clip_export_glb(clip, cpath(&astronaut).as_ptr(), cpath(&glb).as_ptr()));

    // re-import and drive the mesh: its weights are the exported values × 100
    let mut again = null_mut();
    ok(byoc_clip_import_json(cpath(&json).as_ptr(), &mut again));
    let exported: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let exported_names: Vec<&str> = exported["names"].as_array().unwrap().iter().map(|v| v.as_str().unwrap()).collect();
    assert_eq!(exported_names, names);
    let exported_frames = exported["frames"].as_array().unwrap();
    assert_eq!(exported_frames.len(), n);
    let mut weights = vec![0.0f32; mesh.names.len()];
    for (i, ef) in exported_frames.iter().enumerate() {
        ok(byoc_clip_frame_values(again, i, v.as_mut_ptr(), 52, null_mut()));
        ok(byoc_binding_apply(binding, v.as_ptr(), 52, weights.as_mut_ptr(), weights.len()));
        for (m, w) in weights.iter().enumerate() {
            if m != unbound[0] as usize {
                mesh.set_blendshape_weight(m, *w);
            }
        }
        let values: Vec<f32> = ef["coefficients"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap() as f32).collect();
        for (a, name) in names.iter().enumerate() {
            let m = mesh.names.iter().position(|x| normalize_like_artist(x) == normalize_like_artist(name)).unwrap();
            assert!((mesh.weights[m] - values[a] * 100.0).abs() < 1e-3, "frame {i} {name}: mesh {} vs exported {}", mesh.weights[m], values[a]);
        }
    }
    assert_eq!(mesh.weights[unbound[0] as usize], 0.0, "unbound shapes are left alone");

    // the CSV and the animated .glb are what other tools read
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(&header[..3], ["Timecode", "BlendShapeCount", "EyeBlinkLeft"]);
    assert_eq!(header.len(), 2 + 52 + 9);
    assert_eq!(lines.clone().count(), n);
    let jaw_col = header.iter().position(|h| *h == "JawOpen").unwrap();
    let row10: Vec<&str> = lines.nth(10).unwrap().split(',').collect();
    assert_eq!(row10[jaw_col], "1.000000");
    let (doc, buffers, _) = gltf::import(&glb).unwrap();
    let anim = doc.animations().find(|a| a.name() == Some("byoc")).expect("animation");
    let weights_channel = anim.channels().find(|c| c.target().property() == gltf::animation::Property::MorphTargetWeights).unwrap();
    let reader = weights_channel.reader(|b| Some(&buffers[b.index()]));
    let times: Vec<f32> = reader.read_inputs().unwrap().collect();
    assert_eq!(times.len(), n);
    assert!((times[n - 1] as f64 - frames[n - 1].0).abs() < 1e-5);
    let c2 = character::load(&glb, None).unwrap();
    assert_eq!(c2.topology(), names, "the copy is still the same character");

    // offline HITL: the log holds the two kept adjustments; fine-tuning reads it
    let mut rehearsal = null_mut();
    ok(byoc_dataset_load(cpath(&dir.join("dataset")).as_ptr(), null(), null(), &mut rehearsal));
    let (mut rows, mut rows_found) = (0, 0);
    ok(byoc_dataset_count(rehearsal, &mut rows, &mut rows_found));
    assert_eq!(rows, 1500, "the saved dataset comes back whole");
    let mut nb = 0;
    ok(byoc_dataset_blendshape_count(rehearsal, &mut nb));
    let mut buf = [0 as c_char; 64];
    ok(byoc_dataset_name(rehearsal, jaw, buf.as_mut_ptr(), buf.len(), null_mut()));
    assert_eq!((nb, unsafe { std::ffi::CStr::from_ptr(buf.as_ptr()) }.to_str().unwrap()), (52, "jawOpen"));
    let mut report = byoc_finetune_report::default();
    ok(byoc_adapter_finetune(adapter, cpath(&log_path).as_ptr(), rehearsal, 20, &mut report));
    assert_eq!(report.feedback_samples, 2, "the undone adjustment was retracted");
    assert!(report.rehearsal_samples > 0, "rehearsing on the reloaded dataset");
    byoc_dataset_free(rehearsal);
    let mut m = byoc_adapter_metrics::default();
    ok(byoc_adapter_get_metrics(adapter, &mut m));
    assert_eq!(m.finetunes, 1);

    // swap the adapter without recreating the tracker
    ok(byoc_tracker_set_adapter(tracker, null()));
    ok(byoc_tracker_output_count(tracker, &mut count));
    assert_eq!(count, 0);

    for p in [clip, again] {
        byoc_clip_free(p);
    }
    byoc_feedback_free(log);
    byoc_binding_free(binding);
    byoc_tracker_free(tracker);
    byoc_adapter_free(adapter);
}

/// A tracker with the default options but no smoothing, so that each frame's coefficients
/// are the adapter's for that frame alone.
fn unsmoothed_tracker() -> *mut byoc_tracker {
    let home = cpath(&common::home());
    let mut opts = unsafe { std::mem::zeroed() };
    ok(byoc_tracker_options_default(&mut opts));
    opts.smoothing.kind = BYOC_SMOOTHING_NONE;
    let mut t = null_mut();
    ok(byoc_tracker_new(home.as_ptr(), null(), &opts, &mut t));
    t
}

fn normalize_like_artist(s: &str) -> String {
    byoc_core::anim::binding::normalize(s)
}

#[test]
fn a_persisted_neutral_restores_the_same_coefficients() {
    if !common::models() {
        return;
    }
    let dir = common::tmp_dir("abi-neutral");
    let adapter = adapter_through_the_abi(&dir);
    let frames = performance();
    let a = unsmoothed_tracker();
    ok(byoc_tracker_set_adapter(a, adapter));
    let mut face = byoc_face::default();
    let mut c1 = vec![0.0f32; 52];
    assert_eq!(byoc_tracker_calibrate(a), BYOC_ERR_INVALID_ARGUMENT, "no face seen yet");
    ok(byoc_tracker_process(a, &frames[0].1.view(), 0.0, &mut face, c1.as_mut_ptr(), 52, null_mut(), 0, null_mut(), 0));
    ok(byoc_tracker_calibrate(a));
    let mut neutral = vec![0.0f32; BYOC_NEUTRAL_LEN];
    let mut calibrated = 0;
    ok(byoc_tracker_get_neutral(a, neutral.as_mut_ptr(), neutral.len(), &mut calibrated));
    assert_eq!(calibrated, 1);
    ok(byoc_tracker_process(a, &frames[12].1.view(), 1.0, &mut face, c1.as_mut_ptr(), 52, null_mut(), 0, null_mut(), 0));

    // a new session (another day) restores the neutral and sees the same
    let b = unsmoothed_tracker();
    ok(byoc_tracker_set_adapter(b, adapter));
    ok(byoc_tracker_set_neutral(b, neutral.as_ptr(), neutral.len()));
    let mut c2 = vec![0.0f32; 52];
    // the same tracking history, so that both see the same ROI
    ok(byoc_tracker_process(b, &frames[0].1.view(), 0.0, &mut face, c2.as_mut_ptr(), 52, null_mut(), 0, null_mut(), 0));
    ok(byoc_tracker_process(b, &frames[12].1.view(), 1.0, &mut face, c2.as_mut_ptr(), 52, null_mut(), 0, null_mut(), 0));
    assert_eq!(c1, c2);
    neutral[7] = f32::NAN;
    assert_eq!(byoc_tracker_set_neutral(b, neutral.as_ptr(), neutral.len()), BYOC_ERR_INVALID_ARGUMENT);
    assert_eq!(byoc_tracker_set_neutral(b, neutral.as_ptr(), 10), BYOC_ERR_INVALID_ARGUMENT);
    byoc_tracker_free(a);
    byoc_tracker_free(b);
    byoc_adapter_free(adapter);
}

#[test]
fn different_handles_work_from_different_threads_at_once() {
    if !common::models() {
        return;
    }
    let dir = common::tmp_dir("abi-threads");
    let adapter = adapter_through_the_abi(&dir);
    let frames = performance();
    let home = cpath(&common::home());
    let adapter_file = dir.join("adapter.byoc");
    // each thread its own handles: one handle is used by one thread at a time
    let run = || {
        let mut a = null_mut();
        ok(byoc_adapter_load(cpath(&adapter_file).as_ptr(), &mut a));
        let mut t = null_mut();
        ok(byoc_tracker_new(home.as_ptr(), null(), null(), &mut t));
        ok(byoc_tracker_set_adapter(t, a));
        let mut out = Vec::new();
        let mut c = vec![0.0f32; 52];
        for (time, f) in &frames {
            let mut face = byoc_face::default();
            ok(byoc_tracker_process(t, &f.view(), *time, &mut face, c.as_mut_ptr(), 52, null_mut(), 0, null_mut(), 0));
            out.push(c.clone());
        }
        byoc_tracker_free(t);
        byoc_adapter_free(a);
        out
    };
    let alone = run();
    let (x, y) = std::thread::scope(|s| {
        let h1 = s.spawn(run);
        let h2 = s.spawn(run);
        (h1.join().unwrap(), h2.join().unwrap())
    });
    assert_eq!(x, alone);
    assert_eq!(y, alone);
    byoc_adapter_free(adapter);
}

#[test]
fn a_clip_from_one_picture_ramps_up_and_back() {
    if !common::models() {
        return;
    }
    let dir = common::tmp_dir("abi-picture");
    let adapter = adapter_through_the_abi(&dir);
    let mut face = byoc_face { found: 1, rotation: [0.0, 0.0, 0.0, 1.0], ..Default::default() };
    let peak = vec![0.6f32; 52];
    let mut ramp = unsafe { std::mem::zeroed() };
    ok(byoc_ramp_default(&mut ramp));
    ramp.easing = BYOC_EASING_LINEAR;
    ramp.fps = 10.0;
    let mut clip = null_mut();
    ok(byoc_clip_new_from_image(adapter, null(), &face, peak.as_ptr(), 52, null(), 0, &ramp, &mut clip));
    let mut v = vec![0.0f32; 52];
    ok(byoc_clip_evaluate(clip, 0.0, v.as_mut_ptr(), 52, null_mut()));
    assert_eq!(v[0], 0.0);
    ok(byoc_clip_evaluate(clip, ramp.rise + ramp.hold / 2.0, v.as_mut_ptr(), 52, null_mut()));
    assert!((v[0] - 0.6).abs() < 1e-6);
    ok(byoc_clip_evaluate(clip, 100.0, v.as_mut_ptr(), 52, null_mut()));
    assert_eq!(v[0], 0.0);
    face.found = 0;
    let mut c2 = null_mut();
    assert_eq!(byoc_clip_new_from_image(adapter, null(), &face, peak.as_ptr(), 52, null(), 0, &ramp, &mut c2), BYOC_ERR_INVALID_ARGUMENT);
    assert!(c2.is_null(), "*out untouched on error");
    byoc_clip_free(clip);
    byoc_adapter_free(adapter);
}

/// A performer's range through the ABI: a take of the rest and a jaw-open frame, then the
/// coefficients are the adapter's mapped through it; saved, it restores the same mapping
/// in another tracker; a damaged file changes nothing.
#[test]
fn a_range_calibrated_live_is_saved_restored_and_applied() {
    if !common::models() {
        return;
    }
    let dir = common::tmp_dir("abi-range");
    let adapter = adapter_through_the_abi(&dir);
    let frames = performance();
    let (a, b) = (unsmoothed_tracker(), unsmoothed_tracker());
    let n = adapter_names(adapter).len();
    let state = |t: *const byoc_tracker| {
        let (mut active, mut taking) = (9, 9);
        ok(byoc_tracker_range_state(t, &mut active, &mut taking));
        (active, taking)
    };
    assert_eq!(byoc_tracker_range_begin(a), BYOC_ERR_INVALID_ARGUMENT, "no adapter yet");
    ok(byoc_tracker_set_adapter(a, adapter));
    ok(byoc_tracker_set_adapter(b, adapter));
    assert_eq!(byoc_tracker_range_capture(a, null(), 1.0), BYOC_ERR_INVALID_ARGUMENT, "no take begun");
    ok(byoc_tracker_range_begin(a));
    assert_eq!(state(a), (0, 1));
    assert_eq!(byoc_tracker_range_capture(a, null(), 1.0), BYOC_ERR_INVALID_ARGUMENT, "no face seen yet");
    let mut face = byoc_face::default();
    let (mut ca, mut cb) = (vec![0.0f32; n], vec![0.0f32; n]);
    // the rest (frame 0), and the jaw at its widest (frame 11 of the performance)
    ok(byoc_tracker_process(a, &frames[0].1.view(), 0.0, &mut face, ca.as_mut_ptr(), n, null_mut(), 0, null_mut(), 0));
    ok(byoc_tracker_calibrate(a));
    assert_eq!(byoc_tracker_range_capture(a, null(), 1.0), BYOC_ERR_INVALID_ARGUMENT, "the frame was read with the old neutral");
    ok(byoc_tracker_process(a, &frames[0].1.view(), 0.01, &mut face, ca.as_mut_ptr(), n, null_mut(), 0, null_mut(), 0));
    ok(byoc_tracker_range_capture(a, null(), 1.0));
    ok(byoc_tracker_process(a, &frames[11].1.view(), 0.5, &mut face, ca.as_mut_ptr(), n, null_mut(), 0, null_mut(), 0));
    let jaw_before = ca[adapter_names(adapter).iter().position(|x| x == "jawOpen").unwrap()];
    let yawn = cstr("yawn");
    assert_eq!(byoc_tracker_range_capture(a, yawn.as_ptr(), 1.0), BYOC_ERR_INVALID_ARGUMENT);
    let jaw = cstr("jawOpen");
    assert_eq!(byoc_tracker_range_capture(a, jaw.as_ptr(), f32::NAN), BYOC_ERR_INVALID_ARGUMENT);
    ok(byoc_tracker_range_capture(a, jaw.as_ptr(), 0.8));
    let mut unread = 99;
    ok(byoc_tracker_range_finish(a, &mut unread));
    assert!(unread <= 1, "jawOpen is the one blendshape named");
    assert_eq!(state(a), (1, 0));
    let path = dir.join("me.range.json");
    ok(byoc_tracker_range_save(a, cpath(&path).as_ptr()));
    let range = byoc_core::anim::range::Range::load(&path).unwrap();
    let j = range.topology.iter().position(|x| x == "jawOpen").unwrap();
    assert!((range.gain[j] * (jaw_before - range.rest[j]) - 0.8).abs() < 1e-4 || range.gain[j] == byoc_core::anim::range::MAX_GAIN || range.gain[j] == byoc_core::anim::range::MIN_GAIN);

    // the same frames in a tracker without the range, mapped by hand, are what `a` gives
    ok(byoc_tracker_process(b, &frames[0].1.view(), 0.0, &mut face, cb.as_mut_ptr(), n, null_mut(), 0, null_mut(), 0));
    ok(byoc_tracker_calibrate(b));
    ok(byoc_tracker_process(b, &frames[0].1.view(), 0.01, &mut face, cb.as_mut_ptr(), n, null_mut(), 0, null_mut(), 0));
    ok(byoc_tracker_process(b, &frames[11].1.view(), 0.5, &mut face, cb.as_mut_ptr(), n, null_mut(), 0, null_mut(), 0));
    ok(byoc_tracker_process(a, &frames[20].1.view(), 1.0, &mut face, ca.as_mut_ptr(), n, null_mut(), 0, null_mut(), 0));
    ok(byoc_tracker_process(b, &frames[20].1.view(), 1.0, &mut face, cb.as_mut_ptr(), n, null_mut(), 0, null_mut(), 0));
    let mut want = cb.clone();
    range.apply(&mut want);
    assert_eq!(ca, want);
    // restored from the file, `b` maps the same way; a damaged file changes nothing
    ok(byoc_tracker_range_load(b, cpath(&path).as_ptr()));
    ok(byoc_tracker_process(b, &frames[21].1.view(), 1.1, &mut face, cb.as_mut_ptr(), n, null_mut(), 0, null_mut(), 0));
    ok(byoc_tracker_process(a, &frames[21].1.view(), 1.1, &mut face, ca.as_mut_ptr(), n, null_mut(), 0, null_mut(), 0));
    assert_eq!(ca, cb);
    let bad = dir.join("bad.range.json");
    std::fs::write(&bad, &std::fs::read(&path).unwrap()[..40]).unwrap();
    assert_eq!(byoc_tracker_range_load(b, cpath(&bad).as_ptr()), BYOC_ERR_FORMAT);
    assert_eq!(state(b), (1, 0));
    ok(byoc_tracker_range_load(b, null()));
    assert_eq!(state(b), (0, 0));
    assert_eq!(byoc_tracker_range_save(b, cpath(&dir.join("none.json")).as_ptr()), BYOC_ERR_INVALID_ARGUMENT, "no range to save");

    // the expressions a host shows the performer
    let count = byoc_range_expression_count();
    let (mut need_name, mut need_prompt) = (0, 0);
    ok(byoc_range_expression(0, null_mut(), 0, &mut need_name, null_mut(), 0, &mut need_prompt));
    let mut short = [0u8; 3];
    assert_eq!(byoc_range_expression(0, short.as_mut_ptr() as *mut c_char, 3, null_mut(), null_mut(), 0, null_mut()), BYOC_ERR_BUFFER_TOO_SMALL);
    let (mut name, mut prompt) = (vec![0u8; need_name], vec![0u8; need_prompt]);
    ok(byoc_range_expression(0, name.as_mut_ptr() as *mut c_char, name.len(), null_mut(), prompt.as_mut_ptr() as *mut c_char, prompt.len(), null_mut()));
    assert_eq!(&name[..name.len() - 1], b"jawOpen");
    assert!(prompt.len() > 10);
    assert_eq!(byoc_range_expression(count, name.as_mut_ptr() as *mut c_char, name.len(), null_mut(), prompt.as_mut_ptr() as *mut c_char, prompt.len(), null_mut()), BYOC_ERR_INVALID_ARGUMENT);

    // a recording takes the same file
    let mut rec = null_mut();
    ok(byoc::recording::byoc_recording_new(adapter, byoc::recording::BYOC_CLIP_NEUTRAL_AUTO, 0, null(), 0, null(), &mut rec));
    ok(byoc::recording::byoc_recording_set_range(rec, cpath(&path).as_ptr()));
    assert_eq!(byoc::recording::byoc_recording_set_range(rec, cpath(&bad).as_ptr()), BYOC_ERR_FORMAT);
    ok(byoc::recording::byoc_recording_set_range(rec, null()));
    byoc::recording::byoc_recording_free(rec);
    byoc_tracker_free(a);
    byoc_tracker_free(b);
    byoc_adapter_free(adapter);
}

/// A live head-turn take through the ABI: the performer's relaxed face turned about reads
/// as (almost) no expression once the take is finished, an expression still reads, a new
/// neutral moves the calibration along rather than leaving it against the old one, it is
/// saved and restored against another neutral, and bad calls and files change nothing.
#[test]
fn a_head_turn_take_live_takes_the_turns_out_of_the_features() {
    if !common::models() {
        return;
    }
    let dir = common::tmp_dir("abi-head-turns");
    let adapter = adapter_through_the_abi(&dir);
    let n = adapter_names(adapter).len();
    let (_, c) = sample_character("obama_arkit52");
    let camera = Camera::front_of_face(&c, 1.6);
    let mut r = Renderer::new();
    let jaw = c.blendshape_index("jawOpen").unwrap();
    let render = |r: &mut Renderer, yaw: f32, pitch: f32, open: f32| {
        let mut w = vec![0.0; c.blendshapes.len()];
        w[jaw] = open;
        let o = RenderOptions { width: 320, height: 320, head_rotation: Quat::from_euler(glam::EulerRot::YXZ, yaw.to_radians(), pitch.to_radians(), 0.0), ..Default::default() };
        HostFrame::from_render(&r.render(&c, &w, &camera, &o).unwrap(), false)
    };
    let turns: Vec<HostFrame> = [(-12.0, 0.0), (-8.0, 5.0), (-4.0, -6.0), (0.0, 8.0), (4.0, -8.0), (8.0, 4.0), (12.0, 0.0), (10.0, -4.0), (6.0, 7.0), (-6.0, 3.0), (-10.0, -3.0), (2.0, 0.0)]
        .iter()
        .map(|&(y, p)| render(&mut r, y, p, 0.0))
        .collect();
    let (straight, turned, open) = (render(&mut r, 0.0, 0.0, 0.0), render(&mut r, 9.0, -5.0, 0.0), render(&mut r, 9.0, -5.0, 0.8));

    let state = |t: *const byoc_tracker| {
        let (mut active, mut taking, mut frames) = (9, 9, 9);
        ok(byoc_tracker_head_turns_state(t, &mut active, &mut taking, &mut frames));
        (active, taking, frames)
    };
    let mut time = 0.0;
    // the shape block's size (root mean square) of the features one frame gives
    let mut size = |t: *mut byoc_tracker, f: &HostFrame| {
        let mut face = byoc_face::default();
        let (mut co, mut x) = (vec![0.0f32; n], vec![0.0f32; BYOC_FEATURE_LEN]);
        time += 0.04;
        ok(byoc_tracker_process(t, &f.view(), time, &mut face, co.as_mut_ptr(), n, null_mut(), 0, x.as_mut_ptr(), x.len()));
        assert_eq!(face.found, 1);
        let s = &x[..byoc_core::face::features::SHAPE_LEN];
        (s.iter().map(|v| v * v).sum::<f32>() / s.len() as f32).sqrt()
    };
    let (a, b) = (unsmoothed_tracker(), unsmoothed_tracker());
    for t in [a, b] {
        ok(byoc_tracker_set_adapter(t, adapter));
        size(t, &straight);
        ok(byoc_tracker_calibrate(t));
    }
    assert_eq!(state(a), (0, 0, 0));
    assert_eq!(byoc_tracker_head_turns_finish(a, null_mut(), null_mut(), 0), BYOC_ERR_INVALID_ARGUMENT, "no take begun");
    ok(byoc_tracker_head_turns_begin(a));
    for f in &turns[..5] {
        size(a, f);
    }
    assert_eq!(state(a), (0, 1, 5));
    assert_eq!(byoc_tracker_head_turns_finish(a, null_mut(), null_mut(), 0), BYOC_ERR_INVALID_ARGUMENT, "too few faces");
    assert!(last_error().contains("8 are needed"), "{}", last_error());
    for f in &turns[5..] {
        size(a, f);
    }
    assert_eq!(state(a), (0, 1, 12), "a refused finish keeps the take");
    let (mut frames, mut spread) = (0u32, [0.0f32; 3]);
    assert_eq!(byoc_tracker_head_turns_finish(a, &mut frames, spread.as_mut_ptr(), 2), BYOC_ERR_BUFFER_TOO_SMALL);
    assert_eq!(state(a), (0, 1, 12));
    ok(byoc_tracker_head_turns_finish(a, &mut frames, spread.as_mut_ptr(), 3));
    assert_eq!((frames, state(a)), (12, (1, 0, 0)));
    assert!(spread[0] > 5.0 && spread[1] > 3.0 && spread[2] < 2.0, "yaw, pitch, roll spread {spread:?}");

    // the relaxed face at a new turn: what the turn showed of it is gone, the jaw is not
    let (rest_a, rest_b) = (size(a, &turned), size(b, &turned));
    let (open_a, open_b) = (size(a, &open), size(b, &open));
    assert!(rest_a < 0.5 * rest_b, "a turned rest reads {rest_a} calibrated, {rest_b} not");
    assert!(open_a > 0.7 * open_b && open_a > 3.0 * rest_a, "an open jaw reads {open_a} calibrated, {open_b} not, the rest {rest_a}");
    // a new neutral (here the generic face, by a reset) refits the calibration against it:
    // the turned rest still reads as rest, whereas uncalibrated it reads as everything the
    // performer's face differs from the generic one by
    let path = dir.join("me.head-turns.json");
    ok(byoc_tracker_head_turns_save(a, cpath(&path).as_ptr()));
    ok(byoc_tracker_reset(a));
    ok(byoc_tracker_reset(b));
    assert_eq!(state(a), (1, 0, 0), "a reset keeps the calibration");
    // saved against the performer's neutral, loaded against the generic one, where `a` is now
    let c = unsmoothed_tracker();
    ok(byoc_tracker_set_adapter(c, adapter));
    assert_eq!(byoc_tracker_head_turns_save(c, cpath(&dir.join("none.json")).as_ptr()), BYOC_ERR_INVALID_ARGUMENT, "nothing to save");
    ok(byoc_tracker_head_turns_load(c, cpath(&path).as_ptr()));
    assert_eq!(state(c), (1, 0, 0));
    let (generic_a, generic_b, generic_c) = (size(a, &turned), size(b, &turned), size(c, &turned));
    assert!(generic_a < 0.3 * generic_b, "against the generic neutral: {generic_a} calibrated, {generic_b} not");
    assert!((generic_c - generic_a).abs() < 1e-5, "restored from the file: {generic_c} against {generic_a}");
    let bad = dir.join("bad.head-turns.json");
    std::fs::write(&bad, &std::fs::read(&path).unwrap()[..200]).unwrap();
    ok(byoc_tracker_head_turns_load(b, null()));
    assert_eq!(byoc_tracker_head_turns_load(b, cpath(&bad).as_ptr()), BYOC_ERR_FORMAT);
    assert_eq!(byoc_tracker_head_turns_load(c, cpath(&bad).as_ptr()), BYOC_ERR_FORMAT);
    assert_eq!((state(b), state(c)), ((0, 0, 0), (1, 0, 0)), "a refused file changes nothing");
    ok(byoc_tracker_head_turns_load(c, null()));
    assert_eq!(state(c), (0, 0, 0), "NULL clears");
    byoc_tracker_free(c);
    // clearing it gives the features as they were
    ok(byoc_tracker_head_turns_begin(a));
    ok(byoc_tracker_head_turns_clear(a));
    assert_eq!(state(a), (0, 0, 0));
    let (plain_a, plain_b) = (size(a, &turned), size(b, &turned));
    assert!((plain_a - plain_b).abs() < 0.05 * plain_b, "cleared: {plain_a} against {plain_b}");
    byoc_tracker_free(a);
    byoc_tracker_free(b);
    byoc_adapter_free(adapter);
}
