//! Finding and loading ONNX Runtime (`libonnxruntime`) at run time, and finding the
//! provisioned model folder (BYOC_HOME).
//!
//! ONNX Runtime is loaded with `ort`'s `load-dynamic`, from an absolute path that we pick
//! ourselves, in this order:
//!   1. a path the caller passes explicitly,
//!   2. the `BYOC_ORT_LIB` environment variable,
//!   3. next to the library (or executable) this code is linked into: found with `dladdr`
//!      on Unix and `GetModuleHandleExW` on Windows; when that path is not a file (Android
//!      with libraries kept inside the APK gives `base.apk!/lib/arm64-v8a/libbyoc.so`), by
//!      name instead, so the platform loader searches the app's own library folder,
//!   4. `lib/` of the model folder (BYOC_HOME, see [`find_home`]).
//! Hosts that know where their plugins are (the Unity package does) pass the path (1).
//! We check the file ourselves before handing it to `ort`, and contain any panic, so a
//! missing or wrong library is an error value, never a crash of the host.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use crate::error::{Error, Result};

pub const ORT_LIB_ENV: &str = "BYOC_ORT_LIB";
pub const HOME_ENV: &str = "BYOC_HOME";

#[cfg(target_os = "windows")]
const ORT_LIB_NAMES: &[&str] = &["onnxruntime.dll"];
#[cfg(target_os = "macos")]
const ORT_LIB_NAMES: &[&str] = &["libonnxruntime.dylib"];
#[cfg(not(any(target_os = "windows", target_os = "macos")))]
const ORT_LIB_NAMES: &[&str] = &["libonnxruntime.so"];

struct Loaded {
    path: PathBuf,
    env: ort::environment::Environment,
}

static RUNTIME: Mutex<Option<Loaded>> = Mutex::new(None);

#[cfg(windows)]
#[path = "runtime_windows.rs"]
mod windows_module;

/// The file of the shared object (or executable) that contains this code, as the platform
/// loader reports it (`dladdr` on Unix, `GetModuleFileNameW` on Windows). It need not be a
/// file: see [`is_loadable_file_path`].
pub fn own_module_path() -> Option<PathBuf> {
    #[cfg(unix)]
    unsafe {
        let mut info: libc::Dl_info = std::mem::zeroed();
        let addr = own_module_path as *const libc::c_void;
        if libc::dladdr(addr, &mut info) != 0 && !info.dli_fname.is_null() {
            let name = std::ffi::CStr::from_ptr(info.dli_fname).to_string_lossy().into_owned();
            return Some(PathBuf::from(name));
        }
    }
    #[cfg(windows)]
    {
        if let Some(p) = windows_module::module_path_of(own_module_path as *const core::ffi::c_void) {
            return Some(p);
        }
    }
    None
}

/// False for loader paths that are not files on disk: Android reports libraries loaded
/// straight from the APK as `.../base.apk!/lib/<abi>/libbyoc.so`.
pub fn is_loadable_file_path(p: &Path) -> bool {
    !p.to_string_lossy().contains("!/") && p.is_file()
}

/// The directory of the shared object (or executable) that contains this function.
pub fn own_dir() -> Option<PathBuf> {
    if let Some(p) = own_module_path().filter(|p| is_loadable_file_path(p)) {
        let p = std::fs::canonicalize(&p).unwrap_or(p);
        return p.parent().map(Path::to_path_buf);
    }
    std::env::current_exe().ok()?.parent().map(Path::to_path_buf)
}

/// Candidate model folders, in resolution order (explicit, env, beside us, provisioned cache).
fn home_candidates(explicit: Option<&Path>) -> Vec<PathBuf> {
    let mut c = Vec::new();
    if let Some(p) = explicit {
        c.push(p.to_path_buf());
        return c; // an explicit choice is never silently replaced by another folder
    }
    if let Some(p) = std::env::var_os(HOME_ENV).filter(|v| !v.is_empty()) {
        c.push(PathBuf::from(p));
        return c;
    }
    if let Some(d) = own_dir() {
        c.push(d.join("byoc"));
        c.push(d.clone());
        // a cargo build tree: target/<profile>/[deps/] -> project root/.cache/byoc
        for a in d.ancestors().skip(1).take(4) {
            c.push(a.join(".cache/byoc"));
        }
    }
    if let Ok(cwd) = std::env::current_dir() {
        for a in cwd.ancestors().take(4) {
            c.push(a.join(".cache/byoc"));
        }
    }
    c
}

/// Finds the provisioned model folder: the first candidate that holds `manifest.json`
/// and `models/`. The error lists every place that was looked at.
pub fn find_home(explicit: Option<&Path>) -> Result<PathBuf> {
    let candidates = home_candidates(explicit);
    for c in &candidates {
        if c.join("models").is_dir() && c.join("manifest.json").is_file() {
            return Ok(c.clone());
        }
    }
    let looked: Vec<String> = candidates.iter().map(|p| p.display().to_string()).collect();
    Err(Error::Model {
        path: candidates.first().cloned().unwrap_or_default(),
        message: format!(
            "no provisioned model folder (models/ + manifest.json) found; run `make models` or set \
             {HOME_ENV}. Looked in: {}",
            looked.join(", ")
        ),
    })
}

/// Where a candidate came from; `ByName` candidates are bare file names for the platform
/// loader's own search (no file check before loading them).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Origin {
    Explicit,
    Env,
    NextToPlugin,
    ByName,
    ModelFolder,
}

impl Origin {
    fn describe(self) -> &'static str {
        match self {
            Origin::Explicit => "explicit path",
            Origin::Env => "BYOC_ORT_LIB",
            Origin::NextToPlugin => "next to the plugin",
            Origin::ByName => "by name, the loader's search path",
            Origin::ModelFolder => "model folder",
        }
    }
}

fn library_candidates(explicit: Option<&Path>, home: Option<&Path>) -> Vec<(PathBuf, Origin)> {
    let env = std::env::var_os(ORT_LIB_ENV).filter(|v| !v.is_empty()).map(PathBuf::from);
    let module = own_module_path();
    let home = home.map(Path::to_path_buf).or_else(|| if explicit.is_none() && env.is_none() { find_home(None).ok() } else { None });
    candidates_from(explicit, env, module.as_deref(), home.as_deref())
}

/// The search order of [`environment`] from its inputs (kept pure for the tests).
fn candidates_from(explicit: Option<&Path>, env: Option<PathBuf>, module: Option<&Path>, home: Option<&Path>) -> Vec<(PathBuf, Origin)> {
    let mut c = Vec::new();
    if let Some(p) = explicit {
        c.push((p.to_path_buf(), Origin::Explicit));
        return c;
    }
    if let Some(p) = env {
        c.push((p, Origin::Env));
        return c;
    }
    match module {
        Some(m) if is_loadable_file_path(m) => {
            let m = std::fs::canonicalize(m).unwrap_or_else(|_| m.to_path_buf());
            if let Some(d) = m.parent() {
                for n in ORT_LIB_NAMES {
                    c.push((d.join(n), Origin::NextToPlugin));
                }
            }
        }
        _ => {
            // inside an APK (or unknown): the library sits in the app's native library
            // folder, which only the loader knows
            for n in ORT_LIB_NAMES {
                c.push((PathBuf::from(n), Origin::ByName));
            }
            if let Some(d) = std::env::current_exe().ok().and_then(|e| e.parent().map(Path::to_path_buf)) {
                for n in ORT_LIB_NAMES {
                    c.push((d.join(n), Origin::NextToPlugin));
                }
            }
        }
    }
    if let Some(h) = home {
        for n in ORT_LIB_NAMES {
            c.push((h.join("lib").join(n), Origin::ModelFolder));
        }
    }
    c
}

/// Rejects files that cannot be a shared library before `dlopen` sees them.
fn check_library_file(path: &Path) -> Result<()> {
    let meta = std::fs::metadata(path)
        .map_err(|e| Error::Runtime(format!("{}: {e}", path.display())))?;
    if !meta.is_file() {
        return Err(Error::Runtime(format!("{} is not a file", path.display())));
    }
    let mut magic = [0u8; 4];
    use std::io::Read;
    std::fs::File::open(path)
        .and_then(|mut f| f.read_exact(&mut magic))
        .map_err(|e| Error::Runtime(format!("{}: cannot read: {e}", path.display())))?;
    let ok = magic == [0x7f, b'E', b'L', b'F']
        || magic[..2] == *b"MZ"
        || matches!(magic, [0xcf, 0xfa, 0xed, 0xfe] | [0xca, 0xfe, 0xba, 0xbe]);
    if !ok {
        return Err(Error::Runtime(format!("{} is not a shared library", path.display())));
    }
    Ok(())
}

fn panic_message(p: Box<dyn std::any::Any + Send>) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// Loads ONNX Runtime once per process and returns its environment. Later calls return
/// the same environment (a process can hold only one); asking for a different library
/// after one is loaded is an error rather than a silent mismatch.
pub fn environment(explicit_lib: Option<&Path>, home: Option<&Path>) -> Result<ort::environment::Environment> {
    let mut guard = RUNTIME.lock().unwrap_or_else(|p| p.into_inner());
    if let Some(l) = guard.as_ref() {
        if let Some(p) = explicit_lib {
            let same = match (std::fs::canonicalize(p), std::fs::canonicalize(&l.path)) {
                (Ok(a), Ok(b)) => a == b,
                _ => p == l.path, // a library loaded by name
            };
            if !same {
                return Err(Error::Runtime(format!(
                    "ONNX Runtime is already loaded from {}; cannot switch to {} in the same process",
                    l.path.display(),
                    p.display()
                )));
            }
        }
        return Ok(l.env.clone());
    }
    let candidates = library_candidates(explicit_lib, home);
    let mut problems = Vec::new();
    for (path, origin) in &candidates {
        let origin_text = origin.describe();
        let path = if *origin == Origin::ByName {
            path.clone()
        } else {
            if !path.exists() {
                problems.push(format!("{} ({origin_text}): not found", path.display()));
                continue;
            }
            let path = std::fs::canonicalize(path).unwrap_or_else(|_| path.clone());
            if let Err(e) = check_library_file(&path) {
                problems.push(format!("{e} ({origin_text})"));
                continue;
            }
            path
        };
        let origin = origin_text;
        let loaded = catch_unwind(AssertUnwindSafe(|| -> std::result::Result<_, String> {
            let builder = ort::init_from(&path).map_err(|e| e.to_string())?;
            builder.with_name("byoc").with_telemetry(false).build().map_err(|e| e.to_string())
        }));
        match loaded {
            Ok(Ok(env)) => {
                *guard = Some(Loaded { path, env: env.clone() });
                return Ok(env);
            }
            Ok(Err(e)) => problems.push(format!("{} ({origin}): {e}", path.display())),
            Err(p) => problems.push(format!("{} ({origin}): panicked: {}", path.display(), panic_message(p))),
        }
    }
    Err(Error::Runtime(format!(
        "could not load ONNX Runtime (run `make models`, or set {ORT_LIB_ENV}): {}",
        problems.join("; ")
    )))
}

/// Where the loaded library came from, if one is loaded.
pub fn loaded_library() -> Option<PathBuf> {
    RUNTIME.lock().unwrap_or_else(|p| p.into_inner()).as_ref().map(|l| l.path.clone())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(c: &[(PathBuf, Origin)]) -> Vec<(String, Origin)> {
        c.iter().map(|(p, o)| (p.display().to_string(), *o)).collect()
    }

    #[test]
    fn explicit_and_env_paths_are_the_only_candidates() {
        let m = Path::new("/nonexistent/libbyoc.so");
        let c = candidates_from(Some(Path::new("/x/ort.so")), Some("/env/ort.so".into()), Some(m), None);
        assert_eq!(names(&c), vec![("/x/ort.so".to_string(), Origin::Explicit)]);
        let c = candidates_from(None, Some("/env/ort.so".into()), Some(m), Some(Path::new("/home")));
        assert_eq!(names(&c), vec![("/env/ort.so".to_string(), Origin::Env)]);
    }

    #[test]
    fn a_plugin_on_disk_looks_next_to_itself_then_in_the_model_folder() {
        let dir = std::env::temp_dir().join(format!("byoc_runtime_test_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let lib = dir.join("libbyoc.so");
        std::fs::write(&lib, b"\x7fELF").unwrap();
        let c = candidates_from(None, None, Some(&lib), Some(Path::new("/models")));
        let dir = std::fs::canonicalize(&dir).unwrap();
        assert_eq!(c[0], (dir.join(ORT_LIB_NAMES[0]), Origin::NextToPlugin));
        assert_eq!(c.last().unwrap(), &(Path::new("/models/lib").join(ORT_LIB_NAMES[0]), Origin::ModelFolder));
        assert!(c.iter().all(|(_, o)| *o != Origin::ByName), "{c:?}");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn a_plugin_inside_an_apk_loads_onnx_runtime_by_name() {
        let apk = Path::new("/data/app/com.example-1/base.apk!/lib/arm64-v8a/libbyoc.so");
        assert!(!is_loadable_file_path(apk));
        let c = candidates_from(None, None, Some(apk), None);
        assert_eq!(names(&c)[0], (ORT_LIB_NAMES[0].to_string(), Origin::ByName));
        // a path that names no file is treated the same way
        let gone = Path::new("/nonexistent/dir/libbyoc.so");
        let c = candidates_from(None, None, Some(gone), None);
        assert_eq!(c[0].1, Origin::ByName);
        assert!(!c.iter().any(|(p, _)| p.starts_with("/nonexistent")), "{c:?}");
    }
}

