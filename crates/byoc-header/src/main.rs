//! Regenerates include/byoc.h: `cargo run -p byoc-header`.

fn main() {
    let root = byoc_header::root();
    let path = root.join("include/byoc.h");
    let header = match byoc_header::generate(&root) {
        Ok(h) => h,
        Err(e) => {
            eprintln!("byoc-header: {e}");
            std::process::exit(1);
        }
    };
    // written whole, then renamed: an interrupted run leaves the old header
    let tmp = path.with_extension("h.tmp");
    if let Err(e) = std::fs::write(&tmp, &header).and_then(|_| std::fs::rename(&tmp, &path)) {
        eprintln!("byoc-header: {}: {e}", path.display());
        std::process::exit(1);
    }
    println!("byoc-header: wrote {} ({} bytes)", path.display(), header.len());
}
