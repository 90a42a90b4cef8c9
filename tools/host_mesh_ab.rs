//! A character trained through the C ABI the way the Unity wizard trains it (renders handed
//! over one by one, training stepped), twice on the same renders: with the face library's
//! faces of other names read by what the renders show each blendshape does (a host that
//! gives no mesh), then by the motions measured on the mesh the host gives with
//! `byoc_dataset_set_mesh`. Writes `renders.byoc`, `mesh.byoc` and the dataset (`own/`, with
//! the mesh's motions) into OUT; `tools/host_mesh_ab.sh` scores them. The host's renderer
//! here is the library's own, and its mesh what `Character::pose` gives.
//!
//!   cargo run --release --example host_mesh_ab -- CHARACTER.glb NAMES_JSON N OUT
use std::ffi::{c_char, CString};
use std::ptr::{null, null_mut};

use byoc::adapter::*;
use byoc::byoc_status::*;
use byoc::frame::*;
use byoc_core::synth::character::{self, TopologyChoice};
use byoc_core::synth::render::{Camera, RenderOptions, Renderer, Rgba};

fn ok(s: byoc::byoc_status, what: &str) {
    if s != BYOC_OK {
        let mut b = vec![0u8; 4096];
        let n = byoc::byoc_last_error(b.as_mut_ptr() as *mut c_char, b.len());
        eprintln!("host_mesh_ab: {what}: {s:?}: {}", String::from_utf8_lossy(&b[..n.min(b.len()).saturating_sub(1)]));
        std::process::exit(1);
    }
}

fn c(s: &str) -> CString {
    CString::new(s).expect("no NUL in paths and names")
}

fn frame(img: &Rgba) -> byoc_frame {
    byoc_frame { data: img.data.as_ptr(), data_len: img.data.len(), width: img.width, height: img.height, stride: img.width * 4, format: BYOC_PIXEL_RGBA8, bottom_up: 0 }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [path, names, n, out] = args.as_slice() else {
        eprintln!("usage: host_mesh_ab CHARACTER.glb NAMES_JSON N OUT");
        std::process::exit(2);
    };
    let home = std::env::var("BYOC_HOME").expect("BYOC_HOME: the provisioned models (and faces/, the face library)");
    let names: Vec<String> = serde_json::from_str(names).expect("NAMES_JSON: a JSON list of blendshape names");
    let planned: usize = n.parse().expect("N: a number of renders");
    let out = std::path::PathBuf::from(out);
    std::fs::create_dir_all(&out).expect("OUT can be made");
    let ch = character::load_with(std::path::Path::new(path), Some(&TopologyChoice::Names(names.clone()))).expect("the character loads");
    let names = ch.topology();
    let k = names.len();
    let cn: Vec<CString> = names.iter().map(|s| c(s)).collect();
    let ptrs: Vec<*const c_char> = cn.iter().map(|s| s.as_ptr()).collect();

    let mut ds = null_mut();
    ok(byoc_dataset_new(c(&ch.name).as_ptr(), ptrs.as_ptr(), k, planned, 1, c(&home).as_ptr(), null(), &mut ds), "byoc_dataset_new");
    let camera = Camera::front_of_face(&ch, 1.35);
    let o = RenderOptions { width: 256, height: 256, ..Default::default() };
    let mut r = Renderer::new();
    ok(byoc_dataset_set_rest(ds, &frame(&r.render(&ch, &vec![0.0; k], &camera, &o).expect("renders"))), "byoc_dataset_set_rest");
    let start = std::time::Instant::now();
    let mut w = vec![0.0f32; k];
    for i in 0..planned {
        ok(byoc_dataset_sample(ds, i, w.as_mut_ptr(), k), "byoc_dataset_sample");
        ok(byoc_dataset_add(ds, &frame(&r.render(&ch, &w, &camera, &o).expect("renders")), w.as_ptr(), k, null_mut()), "byoc_dataset_add");
    }
    let (mut samples, mut found) = (0, 0);
    ok(byoc_dataset_count(ds, &mut samples, &mut found), "byoc_dataset_count");
    println!("{samples} renders, a face found in {found}, in {:.0} s", start.elapsed().as_secs_f64());
    let mut faces = 0;
    ok(byoc_dataset_add_face_library(ds, c(&format!("{home}/faces")).as_ptr(), &mut faces), "byoc_dataset_add_face_library");
    println!("face library: {faces} faces");

    let train = |tag: &str| {
        let start = std::time::Instant::now();
        let mut opts = unsafe { std::mem::zeroed() };
        ok(byoc_train_options_default(&mut opts), "byoc_train_options_default");
        let mut tr = null_mut();
        ok(byoc_trainer_new(ds, &opts, &mut tr), "byoc_trainer_new");
        let mut p = byoc_train_progress::default();
        while p.done == 0 {
            ok(byoc_trainer_step(tr, 10, &mut p), "byoc_trainer_step");
        }
        let mut a = null_mut();
        ok(byoc_trainer_finish(tr, &mut a), "byoc_trainer_finish");
        byoc_trainer_free(tr);
        ok(byoc_adapter_save(a, c(out.join(format!("{tag}.byoc")).to_str().expect("UTF-8 path")).as_ptr()), "byoc_adapter_save");
        byoc_adapter_free(a);
        println!("{tag}: trained in {:.1} s", start.elapsed().as_secs_f64());
    };
    train("renders");

    // the mesh as a host has it: every vertex of the meshes the blendshapes move, where the
    // camera sees it at rest, and its motion under each blendshape at full weight
    let face = ch.face_meshes();
    let vertices = |w: &[f32]| -> Vec<glam::Vec3> { ch.pose(w).expect("poses").iter().filter(|p| face.contains(&p.primitive.mesh)).flat_map(|p| p.positions.clone()).collect() };
    let rest = vertices(&vec![0.0; k]);
    let forward = (camera.target - camera.eye).normalize();
    let screen: Vec<f32> = rest.iter().flat_map(|v| camera.project(*v, &o).map_or([f32::NAN; 3], |q| [q.x, q.y, (*v - camera.eye).dot(forward)])).collect();
    let mut deltas = Vec::with_capacity(k * rest.len() * 3);
    for j in 0..k {
        let mut w = vec![0.0; k];
        w[j] = 1.0;
        deltas.extend(vertices(&w).iter().zip(&rest).flat_map(|(p, q)| (*p - *q).to_array()));
    }
    let rest_values: Vec<f32> = rest.iter().flat_map(|v| v.to_array()).collect();
    let mut moving = 0;
    ok(byoc_dataset_set_mesh(ds, screen.as_ptr(), rest_values.as_ptr(), rest.len(), deltas.as_ptr(), deltas.len(), 0, &mut moving), "byoc_dataset_set_mesh");
    println!("mesh: {} vertices; {moving} of {k} blendshapes move the face", rest.len());
    ok(byoc_dataset_save(ds, c(out.join("own").to_str().expect("UTF-8 path")).as_ptr()), "byoc_dataset_save");
    train("mesh");
    byoc_dataset_free(ds);
}
