//! Finding ONNX Runtime: a missing or wrong library is an error value, never a panic,
//! and a failed attempt does not spoil a later good one. (Its own test binary: a process
//! can load ONNX Runtime only once.)

mod common;

use byoc_core::onnx::runtime::environment;

#[test]
fn wrong_libraries_are_errors_and_the_right_one_still_loads() {
    if !common::models() {
        return;
    }
    let dir = common::tmp_dir("ortlib");
    let e = environment(Some(&dir.join("libonnxruntime.so")), None).err().unwrap().to_string();
    assert!(e.contains("not found"), "{e}");

    let text = dir.join("libonnxruntime.so");
    std::fs::write(&text, b"this is not a library").unwrap();
    let e = environment(Some(&text), None).err().unwrap().to_string();
    assert!(e.contains("not a shared library"), "{e}");

    let e = environment(Some(&dir), None).err().unwrap().to_string();
    assert!(e.contains("not a file"), "{e}");

    // a real shared library that is not ONNX Runtime
    let libz = ["/lib/x86_64-linux-gnu/libz.so.1", "/usr/lib/x86_64-linux-gnu/libz.so.1", "/lib64/libz.so.1"]
        .into_iter()
        .find(|p| std::path::Path::new(p).exists());
    if let Some(z) = libz {
        let e = environment(Some(std::path::Path::new(z)), None).err().unwrap().to_string();
        assert!(e.contains("OrtGetApiBase"), "{e}");
    }

    let good = common::home().join("lib/libonnxruntime.so");
    environment(Some(&good), None).expect("the provisioned library loads after failed attempts");
    // once loaded, asking for another library is refused rather than silently ignored
    let e = environment(Some(&text), None).err().unwrap().to_string();
    assert!(e.contains("already loaded"), "{e}");
    assert_eq!(byoc_core::onnx::runtime::loaded_library().unwrap(), std::fs::canonicalize(good).unwrap());
}
