//! The command line as a user meets it before anything is provisioned: its commands, and
//! clear errors (exit status 1, "byoc: error: ...") for files that are not there or not
//! what they claim to be, with nothing written. The end-to-end runs on the provisioned
//! models and samples are in the repository's tests/ (video, cli_track, clip_route, ...);
//! being here also makes `cargo test` build the `byoc` binary they run.

use std::path::PathBuf;
use std::process::{Command, Output};

fn byoc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_byoc")).args(args).output().unwrap()
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("byoc-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn error_of(o: &Output) -> String {
    assert_eq!(o.status.code(), Some(1), "stdout: {}\nstderr: {}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    let e = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(e.starts_with("byoc: error: "), "{e}");
    e
}

#[test]
fn help_lists_the_pipeline_commands() {
    let o = byoc(&["--help"]);
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    for command in ["track", "dataset", "train", "adapt", "animate", "predict", "character", "perform", "transfer", "faces"] {
        assert!(text.lines().any(|l| l.trim_start().starts_with(command)), "`byoc --help` does not list {command}:\n{text}");
    }
}

#[test]
fn a_missing_or_corrupt_adapter_is_a_clear_error_and_writes_nothing() {
    let dir = tmp("adapter");
    let out = dir.join("eval");
    let missing = dir.join("missing.byoc");
    let e = error_of(&byoc(&["eval", "--adapter", missing.to_str().unwrap(), "--dataset", dir.to_str().unwrap()]));
    assert!(e.contains("missing.byoc"), "the error names the file: {e}");

    let corrupt = dir.join("corrupt.byoc");
    std::fs::write(&corrupt, b"BYOC but not really an adapter").unwrap();
    let o = byoc(&["predict", "--adapter", corrupt.to_str().unwrap(), dir.to_str().unwrap()]);
    let e = error_of(&o);
    assert!(e.contains("corrupt.byoc"), "the error names the file: {e}");
    assert!(o.stdout.is_empty(), "a failed run prints no coefficients");
    let face = dir.join("face.glb");
    std::fs::write(&face, b"glTF").unwrap();
    let e = error_of(&byoc(&["animate", "--adapter", corrupt.to_str().unwrap(), "--character", face.to_str().unwrap(), "--out", out.to_str().unwrap(), dir.to_str().unwrap()]));
    assert!(e.contains("corrupt.byoc"), "the error names the file: {e}");
    assert!(!out.exists(), "a failed run leaves no output folder");
}

#[test]
fn a_character_that_is_not_a_gltf_is_a_clear_error() {
    let dir = tmp("character");
    let fake = dir.join("face.glb");
    std::fs::write(&fake, b"not a glTF file at all").unwrap();
    let out = dir.join("adapter.byoc");
    let e = error_of(&byoc(&["adapt", "--character", fake.to_str().unwrap(), "--out", out.to_str().unwrap()]));
    assert!(e.contains("face.glb"), "the error names the file: {e}");
    assert!(!out.exists());
    let library = dir.join("faces");
    let e = error_of(&byoc(&["faces", "--out", library.to_str().unwrap(), fake.to_str().unwrap()]));
    assert!(e.contains("face.glb"), "the error names the file: {e}");
    assert!(!library.exists(), "nothing is written");
}

/// A prior weight outside [0, 1] is refused before any character is read or any dataset
/// rendered (the characters here do not even exist).
#[test]
fn prior_weights_outside_zero_to_one_are_refused_before_anything_runs() {
    let dir = tmp("priors");
    let work = dir.join("work");
    let (a, b) = (dir.join("a.glb"), dir.join("b.glb"));
    for bad in ["1.5", "-0.25", "nan"] {
        let e = error_of(&byoc(&["transfer", a.to_str().unwrap(), b.to_str().unwrap(), "--faces", dir.to_str().unwrap(), "--priors", &format!("0,{bad}"), "--work", work.to_str().unwrap()]));
        assert!(e.contains("--priors"), "{e}");
        assert!(!work.exists(), "nothing written for {bad}");
    }
}
