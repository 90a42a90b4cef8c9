//! The header and the cdylib from C and C++: tests/c/abi_smoke.c is compiled with
//! strict warnings as C99 and as C++11, linked to the library this test run built, run,
//! and run again under valgrind (no memory errors, no definite leaks).

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use byoc_core::adapter::{file, train::{TrainConfig, Trainer}};
use byoc_core::synth::dataset::{self, Spec};
use byoc_core::face::frame::RgbImage;
use byoc_core::face::tracker::{FaceTracker, TrackerOptions};

/// Where this test run's cdylib is: `cargo test` builds it beside the test binaries
/// (target/<profile>/deps) with the same features, and does not copy it up a level.
fn lib_dir() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let dir = exe.parent().unwrap().to_path_buf();
    assert!(dir.join("libbyoc.so").is_file(), "{} has no libbyoc.so", dir.display());
    dir
}

/// Inputs of the program: a small adapter, a photo as raw RGB, an output folder.
fn inputs() -> &'static (PathBuf, PathBuf, PathBuf) {
    static I: OnceLock<(PathBuf, PathBuf, PathBuf)> = OnceLock::new();
    I.get_or_init(|| {
        let dir = common::tmp_dir("c-abi");
        let c = byoc_core::synth::character::load(&common::sample_character("astronaut_arkit52"), None).unwrap();
        let mut t = FaceTracker::open(Some(&common::home()), TrackerOptions::default()).unwrap();
        let d = dataset::generate(&c, &mut t, &Spec::new(300, 3), |_, _| {}).unwrap();
        let mut tr = Trainer::new(&d, TrainConfig { max_epochs: 5, ..Default::default() }).unwrap();
        while !tr.step(5).done {}
        let adapter = dir.join("adapter.byoc");
        file::save(&tr.finish().unwrap(), &adapter).unwrap();
        let img = RgbImage::load(&common::photo("obama.jpg")).unwrap();
        let mut raw = Vec::with_capacity(8 + img.data.len());
        raw.extend_from_slice(&img.width.to_le_bytes());
        raw.extend_from_slice(&img.height.to_le_bytes());
        raw.extend_from_slice(&img.data);
        let rgb = dir.join("face.rgb");
        std::fs::write(&rgb, raw).unwrap();
        (adapter, rgb, dir)
    })
}

fn compile(compiler: &str, args: &[&str], out: &Path) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let lib = lib_dir();
    let mut cmd = Command::new(compiler);
    cmd.args(args).args(["-Wall", "-Wextra", "-Werror", "-pedantic", "-g"]);
    cmd.arg("-I").arg(root.join("include")).arg(root.join("tests/c/abi_smoke.c")).arg("-o").arg(out);
    cmd.arg(format!("-L{}", lib.display())).arg("-lbyoc").arg("-lm").arg(format!("-Wl,-rpath,{}", lib.display()));
    let r = cmd.output().unwrap_or_else(|e| panic!("{compiler} could not run ({e}): install a C/C++ compiler (apt-get install build-essential)"));
    assert!(r.status.success(), "{compiler} failed:\n{}", String::from_utf8_lossy(&r.stderr));
}

fn run(prefix: &[&str], exe: &Path) -> std::process::Output {
    let (adapter, rgb, dir) = inputs();
    let home = common::home();
    let mut cmd = Command::new(prefix.first().copied().unwrap_or(exe.to_str().unwrap()));
    if !prefix.is_empty() {
        cmd.args(&prefix[1..]).arg(exe);
    }
    cmd.arg(&home).arg(adapter).arg(rgb).arg(dir);
    // cargo's LD_LIBRARY_PATH may name a libbyoc.so of another build first
    cmd.env("LD_LIBRARY_PATH", lib_dir());
    cmd.output().unwrap_or_else(|e| panic!("could not run {}: {e}", exe.display()))
}

fn check(out: std::process::Output, what: &str) {
    assert!(
        out.status.success(),
        "{what} failed ({}):\n{}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("all checks passed"));
}

#[test]
fn a_c99_program_runs_a_session_and_survives_misuse() {
    if !common::models() {
        return;
    }
    let exe = inputs().2.join("abi_smoke_c");
    compile("cc", &["-std=c99"], &exe);
    check(run(&[], &exe), "the C program");
}

#[test]
fn the_same_program_compiles_and_runs_as_cpp() {
    if !common::models() {
        return;
    }
    let exe = inputs().2.join("abi_smoke_cpp");
    compile("c++", &["-x", "c++", "-std=c++11"], &exe);
    check(run(&[], &exe), "the C++ program");
}

#[test]
fn the_program_runs_clean_under_valgrind() {
    if !common::models() {
        return;
    }
    let exe = inputs().2.join("abi_smoke_vg");
    compile("cc", &["-std=c99"], &exe);
    let supp = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/c/valgrind.supp");
    let supp_arg = format!("--suppressions={}", supp.display());
    let args = ["valgrind", "--error-exitcode=99", "--leak-check=full", "--errors-for-leak-kinds=definite", "--show-leak-kinds=definite", supp_arg.as_str(), "-q"];
    if !common::provided("valgrind (`make test` installs it: apt-get install valgrind)", Command::new("valgrind").arg("--version").output().is_ok()) {
        return;
    }
    check(run(&args, &exe), "the program under valgrind");
}
