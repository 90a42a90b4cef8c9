//! The README's "What is in the box" tree says what the repository holds: every path it
//! names is tracked by git, and it names every tracked folder two levels deep, every
//! top-level file and every source file of src/ and crates/*/src/. Needs git, no models.

use std::collections::BTreeSet;
use std::path::Path;
use std::process::Command;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn tracked() -> Vec<String> {
    let out = Command::new("git").arg("-C").arg(root()).args(["ls-files", "-z"]).output().expect("git runs");
    assert!(out.status.success(), "git ls-files: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).expect("UTF-8 paths").split('\0').filter(|p| !p.is_empty()).map(str::to_string).collect()
}

/// The paths the tree names, in full. A line is its paths (relative to the folder on the
/// nearest line above that is indented less), two spaces, then a description; two spaces
/// of indentation per level.
fn tree_paths(readme: &str) -> Vec<String> {
    let section = readme.split("## What is in the box").nth(1).expect("a 'What is in the box' section");
    let block = section.split("```").nth(1).expect("a fenced tree in the section");
    let mut parents: Vec<String> = Vec::new();
    let mut paths = Vec::new();
    for line in block.lines().skip(1).filter(|l| !l.trim().is_empty()) {
        let indent = line.len() - line.trim_start().len();
        assert!(indent % 2 == 0, "odd indentation: {line:?}");
        let level = indent / 2;
        assert!(level <= parents.len(), "indented past its folder: {line:?}");
        parents.truncate(level);
        let names = line.trim_start().split("  ").next().unwrap_or_default();
        let prefix = parents.concat();
        let mut last_dir = None;
        for name in names.split_whitespace() {
            let full = format!("{prefix}{name}");
            if name.ends_with('/') {
                last_dir = Some(name.to_string());
            }
            paths.push(full);
        }
        if let Some(d) = last_dir {
            parents.push(d);
        }
    }
    paths
}

#[test]
fn the_readme_tree_matches_git_ls_files() {
    let files = tracked();
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let named = tree_paths(&readme);
    assert!(named.len() > 20, "the tree names only {} paths", named.len());
    let file_set: BTreeSet<&str> = files.iter().map(String::as_str).collect();
    let stale: Vec<&String> = named.iter().filter(|p| if p.ends_with('/') { !files.iter().any(|f| f.starts_with(p.as_str())) } else { !file_set.contains(p.as_str()) }).collect();
    assert!(stale.is_empty(), "the README's tree names paths git does not track: {stale:?}");
    let mut required = BTreeSet::new();
    for f in &files {
        let parts: Vec<&str> = f.split('/').collect();
        match parts.len() {
            1 => {
                required.insert(f.clone());
            }
            n => {
                required.insert(format!("{}/", parts[0]));
                if n >= 3 {
                    required.insert(format!("{}/{}/", parts[0], parts[1]));
                }
            }
        }
        // every source file of the C ABI (src/) and of the crates beside it
        let source = f.ends_with(".rs") && (f.starts_with("src/") || (f.starts_with("crates/") && parts.get(2) == Some(&"src")));
        if source {
            required.insert(f.clone());
        }
    }
    let named: BTreeSet<String> = named.into_iter().collect();
    let missing: Vec<&String> = required.iter().filter(|r| !named.contains(*r)).collect();
    assert!(missing.is_empty(), "the README's tree leaves out: {missing:?}");
}

#[test]
fn the_tree_reader_follows_indentation() {
    let readme = "## What is in the box\n\n```\na.txt b/  two things\nb/  a folder\n  c.rs d/  inside b\n    e.rs  inside b/d\nf/  top again\n```\n";
    assert_eq!(tree_paths(readme), ["a.txt", "b/", "b/", "b/c.rs", "b/d/", "b/d/e.rs", "f/"]);
}
