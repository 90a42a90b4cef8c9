//! Shared helpers for the integration tests: the provisioned folder and its samples.
#![allow(dead_code)]

use std::io::Write;
use std::path::{Path, PathBuf};

/// Set by `make test`: a test whose needs are not provisioned fails instead of skipping.
pub const REQUIRE_ENV: &str = "BYOC_REQUIRE_MODELS";

/// Whether a test's need (`what`) is met. When it is not, the test says what it needs and
/// its caller returns without running: `cargo test` on a fresh clone runs the tier that
/// needs no models. With `BYOC_REQUIRE_MODELS=1` (`make test` sets it) an unmet need fails
/// the test with the fix instead, so that CI never passes by skipping.
pub fn provided(what: &str, present: bool) -> bool {
    if present {
        return true;
    }
    if std::env::var_os(REQUIRE_ENV).is_some_and(|v| v == "1") {
        panic!("this test needs {what}, which is missing ({REQUIRE_ENV}=1 makes that a failure)");
    }
    // straight to stderr, past the test harness's capture: the run shows what it skipped
    let _ = writeln!(std::io::stderr(), "skipped: {}: this test needs {what} (`make test` provides it)", std::thread::current().name().unwrap_or("a test"));
    false
}

/// The provisioned models, photos and sequences (`make models`): start a test that needs
/// them with `if !common::models() { return; }`.
pub fn models() -> bool {
    provided("the provisioned models and samples", byoc_core::onnx::runtime::find_home(None).is_ok())
}

/// The adapter `make test` trains for the sample character (`.cache/adapters`), when a test
/// needs it (and the models): `let Some(adapter) = common::sample_adapter() else { return };`.
pub fn sample_adapter() -> Option<PathBuf> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join(".cache/adapters/astronaut_arkit52.byoc");
    (models() && provided(&format!("the sample adapter {} (`make test` trains it)", p.display()), p.is_file())).then_some(p)
}

/// The `byoc` command line (crates/byoc-cli). `cargo test` builds it with this run's
/// profile beside the test binaries' folder (target/<profile>/byoc), because byoc-cli is a
/// default member with integration tests of its own. A run of one test file
/// (`cargo test --test cli_track`) does not rebuild it: `cargo build --release` first.
pub fn byoc_bin() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let bin = exe.parent().and_then(Path::parent).unwrap().join(format!("byoc{}", std::env::consts::EXE_SUFFIX));
    assert!(bin.is_file(), "{} is missing: build the command line first (cargo build --release -p byoc-cli)", bin.display());
    bin
}

/// The provisioned folder; a test that uses it starts with [`models`].
pub fn home() -> PathBuf {
    byoc_core::onnx::runtime::find_home(None).unwrap_or_else(|e| panic!("{e}\n(run `make models` first)"))
}

pub struct Photo {
    pub path: PathBuf,
    pub faces: usize,
    pub name: String,
}

pub fn samples_manifest() -> serde_json::Value {
    let p = home().join("samples/manifest.json");
    let text = std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    serde_json::from_str(&text).unwrap()
}

pub fn photos() -> Vec<Photo> {
    let home = home();
    samples_manifest()["photos"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| Photo {
            path: home.join("samples").join(p["file"].as_str().unwrap()),
            faces: p["faces"].as_u64().unwrap() as usize,
            name: p["file"].as_str().unwrap().to_string(),
        })
        .collect()
}

pub fn photo(name: &str) -> PathBuf {
    let p = home().join("samples/photos").join(name);
    assert!(p.is_file(), "{} missing: run `make models`", p.display());
    p
}

pub fn sequence_dir() -> PathBuf {
    home().join("samples/sequence")
}

pub fn tmp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("byoc-test-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

pub fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        if e.file_type().unwrap().is_file() {
            std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
        }
    }
}

/// The sample characters (`byoc character samples`): `Samples~/Characters`, or the folder
/// in `$BYOC_SAMPLE_CHARACTERS` to run the character tests on another build of them.
pub fn sample_characters_dir() -> PathBuf {
    std::env::var_os("BYOC_SAMPLE_CHARACTERS")
        .filter(|v| !v.is_empty())
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("Samples~/Characters"))
}

/// One sample character by file stem, e.g. `astronaut_arkit52`.
pub fn sample_character(stem: &str) -> PathBuf {
    let p = sample_characters_dir().join(format!("{stem}.glb"));
    assert!(p.is_file(), "{} missing (build it with `byoc character samples`)", p.display());
    p
}
