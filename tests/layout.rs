//! The layout's rules, checked on the sources (no models): the core knows nothing of C,
//! of the command line, of terminals or of external tools, and the C ABI's files import
//! each other without a cycle.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The names in a manifest's `[dependencies]` section.
fn dependencies(manifest: &str) -> Vec<String> {
    let mut names = Vec::new();
    let mut inside = false;
    for line in manifest.lines().map(str::trim) {
        if line.starts_with('[') {
            inside = line == "[dependencies]";
        } else if inside && !line.is_empty() && !line.starts_with('#') {
            names.push(line.split(['=', '.', ' ']).next().unwrap().to_string());
        }
    }
    names
}

#[test]
fn the_core_has_no_c_exports_no_command_line_and_no_external_tools() {
    let core = root().join("crates/byoc-core");
    let deps = dependencies(&std::fs::read_to_string(core.join("Cargo.toml")).unwrap());
    assert!(deps.contains(&"ort".to_string()), "the manifest reader found {deps:?}");
    for banned in ["clap", "indicatif", "console", "cbindgen", "byoc", "byoc-cli"] {
        assert!(!deps.iter().any(|d| d == banned), "byoc-core depends on {banned}");
    }
    let mut files = Vec::new();
    rust_files(&core.join("src"), &mut files);
    assert!(files.len() > 30, "only {} core sources found", files.len());
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        for banned in ["#[no_mangle]", "extern \"C\" fn", "cbindgen:", "Command::new", "std::io::stdin", "eprintln!", "println!"] {
            assert!(!text.contains(banned), "{} has `{banned}`: that belongs in the C ABI (src/) or the command line (crates/byoc-cli)", f.display());
        }
    }
}

#[test]
fn the_c_abi_files_import_each_other_without_a_cycle() {
    let mut files = Vec::new();
    rust_files(&root().join("src"), &mut files);
    let modules: BTreeSet<String> = files.iter().map(|f| f.file_stem().unwrap().to_string_lossy().into_owned()).filter(|m| m != "lib").collect();
    let mut imports: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for f in &files {
        let me = f.file_stem().unwrap().to_string_lossy().into_owned();
        let text = std::fs::read_to_string(f).unwrap();
        let uses = imports.entry(me.clone()).or_default();
        for part in text.split("crate::").skip(1) {
            let name: String = part.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
            if modules.contains(&name) && name != me {
                uses.insert(name);
            }
        }
    }
    assert!(imports.get("recording").is_some_and(|u| u.contains("clip")), "the import reader found {imports:?}");
    // depth-first search for a cycle
    fn visit(m: &str, g: &BTreeMap<String, BTreeSet<String>>, path: &mut Vec<String>, done: &mut BTreeSet<String>) {
        if let Some(i) = path.iter().position(|p| p == m) {
            panic!("import cycle: {} -> {m}", path[i..].join(" -> "));
        }
        if done.contains(m) {
            return;
        }
        path.push(m.to_string());
        for n in g.get(m).into_iter().flatten() {
            visit(n, g, path, done);
        }
        path.pop();
        done.insert(m.to_string());
    }
    let mut done = BTreeSet::new();
    for m in imports.keys() {
        visit(m, &imports, &mut Vec::new(), &mut done);
    }
}
