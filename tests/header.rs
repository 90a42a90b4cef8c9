//! include/byoc.h against the library (that the header is what the sources generate now is
//! checked by crates/byoc-header, which holds cbindgen).

use std::path::Path;

#[test]
fn the_header_declares_the_abi_version_of_the_library() {
    let header = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("include/byoc.h")).unwrap();
    let line = format!("#define BYOC_ABI_VERSION {}", byoc::BYOC_ABI_VERSION);
    assert!(header.contains(&line), "header lacks {line:?}");
    assert_eq!(byoc::byoc_abi_version(), byoc::BYOC_ABI_VERSION);
}
