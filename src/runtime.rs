//! Finding and loading ONNX Runtime (`libonnxruntime`) at run time, and finding the
//! provisioned model folder (BYOC_HOME).
//!
//! ONNX Runtime is loaded with `ort`'s `load-dynamic`, from an absolute path that we pick
//! ourselves, in this order:
//!   1. a path the caller passes explicitly,
//!   2. the `BYOC_ORT_LIB` environment variable,
//!   3. next to the library (or executable) this code is linked into,
//!   4. `lib/` of the model folder (BYOC_HOME, see [`find_home`]).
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

/// The directory of the shared object (or executable) that contains this function.
pub fn own_dir() -> Option<PathBuf> {
    #[cfg(unix)]
    unsafe {
        let mut info: libc::Dl_info = std::mem::zeroed();
        let addr = own_dir as *const libc::c_void;
        if libc::dladdr(addr, &mut info) != 0 && !info.dli_fname.is_null() {
            let name = std::ffi::CStr::from_ptr(info.dli_fname).to_string_lossy().into_owned();
            let p = PathBuf::from(name);
            let p = std::fs::canonicalize(&p).unwrap_or(p);
            return p.parent().map(Path::to_path_buf);
        }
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

fn library_candidates(explicit: Option<&Path>, home: Option<&Path>) -> Vec<(PathBuf, &'static str)> {
    let mut c = Vec::new();
    if let Some(p) = explicit {
        c.push((p.to_path_buf(), "explicit path"));
        return c;
    }
    if let Some(p) = std::env::var_os(ORT_LIB_ENV).filter(|v| !v.is_empty()) {
        c.push((PathBuf::from(p), "BYOC_ORT_LIB"));
        return c;
    }
    if let Some(d) = own_dir() {
        for n in ORT_LIB_NAMES {
            c.push((d.join(n), "next to the plugin"));
        }
    }
    let home = home.map(Path::to_path_buf).or_else(|| find_home(None).ok());
    if let Some(h) = home {
        for n in ORT_LIB_NAMES {
            c.push((h.join("lib").join(n), "model folder"));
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
            let same = std::fs::canonicalize(p).ok() == std::fs::canonicalize(&l.path).ok();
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
        if !path.exists() {
            problems.push(format!("{} ({origin}): not found", path.display()));
            continue;
        }
        let path = std::fs::canonicalize(path).unwrap_or_else(|_| path.clone());
        if let Err(e) = check_library_file(&path) {
            problems.push(format!("{e} ({origin})"));
            continue;
        }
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
