//! Shared helpers for the integration tests: the provisioned folder and its samples.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

/// The provisioned folder. `make test` provisions it first; running `cargo test` by hand
/// without it fails here with the fix, rather than skipping silently.
pub fn home() -> PathBuf {
    byoc::runtime::find_home(None).unwrap_or_else(|e| panic!("{e}\n(run `make models` first)"))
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
