//! The C ABI: a thin layer over the core (which knows nothing of C).
//!
//! Conventions, for every export:
//! - Fallible calls return a [`byoc_status`] (numbers are stable, never reused). On
//!   failure the message is kept per thread; copy it with [`byoc_last_error`].
//! - Handles are opaque. `byoc_x_new(..., byoc_x **out)` writes `*out` only on
//!   success; `byoc_x_free(NULL)` is a no-op, and freeing a handle twice is detected
//!   and ignored (handles are registered while alive, which also catches a freed or
//!   wrong-kind handle passed to any other call).
//! - Every export runs inside a panic boundary: a panic becomes `BYOC_ERR_PANIC` and the
//!   handle it happened in refuses further use (free it). The library installs its own
//!   panic hook (once, on the first call), so that the message of a caught panic goes to
//!   `byoc_last_error`, not to the host's stderr; other panics of a Rust host still reach
//!   the hook it had.
//! - Output buffers belong to the caller and come with their lengths. No Rust `bool`:
//!   flags are `uint32_t` (0 or 1).
//! - Threads: one handle is used by one thread at a time (a second thread gets
//!   `BYOC_ERR_BUSY` rather than a race); different handles work from different threads
//!   at once. Nothing ever calls back into the host: long work is stepped by the caller.

#![allow(non_camel_case_types)]
// Exports are called from C: the pointer contracts are the caller's, documented per
// function and checked (NULL, alignment, registered handles) before any use.
#![allow(clippy::not_unsafe_ptr_arg_deref)]

use std::cell::{Cell, RefCell};
use std::collections::HashMap;
use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;
use std::any::Any;
use std::sync::{Arc, Mutex, MutexGuard, Once, TryLockError};

use crate::error::Error;

pub mod adapter;
pub mod binding;
pub mod clip;
pub mod recording;
pub mod tracker;

/// Bumped whenever a signature, a struct layout or a meaning changes.
pub const BYOC_ABI_VERSION: u32 = 5;

/// Values in one frame's expression features (feature layout 3: 1404 landmark offsets,
/// then MediaPipe's 52 blendshape scores).
pub const BYOC_FEATURE_LEN: usize = 1456;
/// Values in a stored neutral face (468 points × xyz, then its 52 blendshape scores).
pub const BYOC_NEUTRAL_LEN: usize = 1456;
const _: () = assert!(BYOC_FEATURE_LEN == crate::features::FEATURE_LEN && BYOC_NEUTRAL_LEN == crate::features::NEUTRAL_LEN);

/// Pixel formats of byoc_frame.format.
pub const BYOC_PIXEL_RGB8: u32 = 0;
pub const BYOC_PIXEL_RGBA8: u32 = 1;
pub const BYOC_PIXEL_BGRA8: u32 = 2;

#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum byoc_status {
    BYOC_OK = 0,
    /// A required pointer was NULL.
    BYOC_ERR_NULL = 1,
    /// A value out of range, NaN or infinite, a wrong size, an index past the end.
    BYOC_ERR_INVALID_ARGUMENT = 2,
    /// An output buffer is too small; nothing was written except the needed length.
    BYOC_ERR_BUFFER_TOO_SMALL = 3,
    /// A file could not be read or written.
    BYOC_ERR_IO = 4,
    /// A file is corrupt, truncated, of another version or for another topology.
    BYOC_ERR_FORMAT = 5,
    /// ONNX Runtime could not be found or loaded.
    BYOC_ERR_RUNTIME = 6,
    /// A model file is missing or not the expected model.
    BYOC_ERR_MODEL = 7,
    BYOC_ERR_INFERENCE = 8,
    /// An image could not be decoded.
    BYOC_ERR_IMAGE = 9,
    /// An external tool (ffmpeg) is missing or failed.
    BYOC_ERR_TOOL = 10,
    /// An internal error; the handle involved is unusable and should be freed.
    BYOC_ERR_PANIC = 11,
    /// The handle is freed, of another kind, or not a handle at all.
    BYOC_ERR_BAD_HANDLE = 12,
    /// Another thread is using this handle right now.
    BYOC_ERR_BUSY = 13,
    /// The call does not fit the object's state (e.g. a finished trainer).
    BYOC_ERR_STATE = 14,
}

use byoc_status::*;

/// A failed call: the status and its message.
#[derive(Debug)]
pub(crate) struct Failure {
    pub status: byoc_status,
    pub message: String,
}

pub(crate) type FfiResult<T = ()> = std::result::Result<T, Failure>;

impl Failure {
    pub fn new(status: byoc_status, message: impl Into<String>) -> Failure {
        Failure { status, message: message.into() }
    }
    pub fn null(what: &str) -> Failure {
        Failure::new(BYOC_ERR_NULL, format!("{what} is NULL"))
    }
    pub fn invalid(message: impl Into<String>) -> Failure {
        Failure::new(BYOC_ERR_INVALID_ARGUMENT, message)
    }
}

impl From<Error> for Failure {
    fn from(e: Error) -> Failure {
        let status = match &e {
            Error::InvalidArgument(_) => BYOC_ERR_INVALID_ARGUMENT,
            Error::Image { .. } => BYOC_ERR_IMAGE,
            Error::Io { .. } => BYOC_ERR_IO,
            Error::Runtime(_) => BYOC_ERR_RUNTIME,
            Error::Model { .. } => BYOC_ERR_MODEL,
            Error::Inference(_) => BYOC_ERR_INFERENCE,
            Error::Format { .. } => BYOC_ERR_FORMAT,
            Error::Tool { .. } => BYOC_ERR_TOOL,
        };
        Failure::new(status, e.to_string())
    }
}

thread_local! {
    static LAST_ERROR: RefCell<String> = const { RefCell::new(String::new()) };
    /// How many panic boundaries this thread is inside (exports may call exports).
    static IN_GUARD: Cell<u32> = const { Cell::new(0) };
    /// The message and place of a panic caught by a boundary, kept by the panic hook.
    static CAUGHT: RefCell<Option<String>> = const { RefCell::new(None) };
}

/// Installs, once per process, a panic hook that keeps the message of a panic inside an
/// export for `byoc_last_error` instead of printing it on the host's stderr (the Unity
/// Editor log). Panics elsewhere in the host go to the hook that was there before.
fn install_panic_hook() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if IN_GUARD.try_with(|d| d.get() > 0).unwrap_or(false) {
                let message = info.payload_as_str().unwrap_or("unknown panic");
                let place = info.location().map(|l| format!(" (at {}:{})", l.file(), l.line())).unwrap_or_default();
                let _ = CAUGHT.try_with(|c| *c.borrow_mut() = Some(format!("{message}{place}")));
            } else {
                previous(info);
            }
        }));
    });
}

/// Runs `f` inside a panic boundary; a panic becomes its message.
fn catch<R>(f: impl FnOnce() -> R) -> Result<R, String> {
    install_panic_hook();
    IN_GUARD.with(|d| d.set(d.get() + 1));
    let r = catch_unwind(AssertUnwindSafe(f));
    IN_GUARD.with(|d| d.set(d.get() - 1));
    r.map_err(|p| {
        let message = CAUGHT.with(|c| c.borrow_mut().take()).unwrap_or_else(|| panic_message(&*p));
        // the standard library's own messages already say so ("internal error: entered
        // unreachable code")
        if message.starts_with("internal error") { message } else { format!("internal error: {message}") }
    })
}

fn set_last_error(message: String) {
    LAST_ERROR.with(|e| *e.borrow_mut() = message);
}

fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>().map(|s| s.to_string()).or_else(|| p.downcast_ref::<String>().cloned()).unwrap_or_else(|| "unknown panic".into())
}

/// Runs an export's body: errors and panics become a status and the last error.
pub(crate) fn guard(f: impl FnOnce() -> FfiResult) -> byoc_status {
    match catch(f) {
        Ok(Ok(())) => BYOC_OK,
        Ok(Err(e)) => {
            set_last_error(e.message);
            e.status
        }
        Err(message) => {
            set_last_error(message);
            BYOC_ERR_PANIC
        }
    }
}

/// For exports that cannot fail (frees, queries with defaults): swallows panics.
pub(crate) fn guard_void(f: impl FnOnce()) {
    if let Err(message) = catch(f) {
        set_last_error(message);
    }
}

// ---- handles ------------------------------------------------------------------------

/// Addresses of the live handles and their kinds.
/// The live handles: address -> kind and object. A call clones the object's `Arc`
/// under this lock, so a handle freed while another thread is inside a call on it lives
/// until that call returns.
/// cbindgen:ignore
static HANDLES: Mutex<Option<HashMap<usize, Entry>>> = Mutex::new(None);

type Entry = (&'static str, Arc<dyn Any + Send + Sync>);

fn handles() -> MutexGuard<'static, Option<HashMap<usize, Entry>>> {
    HANDLES.lock().unwrap_or_else(|p| p.into_inner())
}

/// A handle's object behind a mutex, so that misuse from two threads is refused.
pub struct Handle<T> {
    inner: Mutex<T>,
}

/// An opaque handle type of the ABI (C sees only `typedef struct byoc_x byoc_x`; the
/// pointer is a registry key, never dereferenced as this type).
pub(crate) trait Opaque: Sized {
    type Inner: Send + 'static;
    const KIND: &'static str;
}

/// Implements `Opaque` for a handle struct written out in full where it is defined
/// (cbindgen reads the struct, not macros).
macro_rules! opaque {
    ($name:ident, $inner:ty, $kind:expr) => {
        impl crate::ffi::Opaque for $name {
            type Inner = $inner;
            const KIND: &'static str = $kind;
        }
    };
}
pub(crate) use opaque;

pub(crate) fn register<W: Opaque>(value: W::Inner) -> *mut W {
    let object: Arc<Handle<W::Inner>> = Arc::new(Handle { inner: Mutex::new(value) });
    let p = Arc::as_ptr(&object) as *mut W;
    handles().get_or_insert_with(HashMap::new).insert(p as usize, (W::KIND, object));
    p
}

fn lookup<W: Opaque>(p: *const W, what: &str) -> FfiResult<Arc<Handle<W::Inner>>> {
    if p.is_null() {
        return Err(Failure::null(what));
    }
    let kind = W::KIND;
    let entry = handles().as_ref().and_then(|h| h.get(&(p as usize)).cloned());
    match entry {
        Some((k, object)) if k == kind => Ok(object.downcast::<Handle<W::Inner>>().expect("kind names the type")),
        Some((k, _)) => Err(Failure::new(BYOC_ERR_BAD_HANDLE, format!("{what} is a {k} handle, not a {kind}"))),
        None => Err(Failure::new(BYOC_ERR_BAD_HANDLE, format!("{what} is not a live {kind} handle (freed already?)"))),
    }
}

pub(crate) fn check_handle<W: Opaque>(p: *const W, what: &str) -> FfiResult {
    lookup(p, what).map(|_| ())
}

/// Locks a handle for the duration of `f`.
pub(crate) fn with<W: Opaque, R>(p: *const W, what: &str, f: impl FnOnce(&mut W::Inner) -> FfiResult<R>) -> FfiResult<R> {
    let h = lookup(p, what)?;
    let mut guard = match h.inner.try_lock() {
        Ok(g) => g,
        Err(TryLockError::WouldBlock) => return Err(Failure::new(BYOC_ERR_BUSY, format!("{what} is in use by another thread"))),
        Err(TryLockError::Poisoned(_)) => {
            return Err(Failure::new(BYOC_ERR_PANIC, format!("{what} is unusable after an internal error; free it")))
        }
    };
    f(&mut guard)
}

/// Frees a handle; NULL, unknown, already-freed and other-kind pointers are ignored.
pub(crate) fn release<W: Opaque>(p: *mut W) {
    if p.is_null() {
        return;
    }
    let removed = {
        let mut h = handles();
        match h.as_mut().and_then(|h| h.get(&(p as usize)).map(|e| e.0)) {
            Some(k) if k == W::KIND => h.as_mut().and_then(|h| h.remove(&(p as usize))),
            _ => None,
        }
    };
    // dropped here, outside the registry lock (a tracker takes a while to drop)
    drop(removed);
}

// ---- arguments ----------------------------------------------------------------------

pub(crate) fn out_ptr<T>(p: *mut T, what: &str) -> FfiResult<*mut T> {
    if p.is_null() {
        Err(Failure::null(what))
    } else {
        Ok(p)
    }
}

/// Writes `*p = v` when `p` is not NULL.
pub(crate) fn write_opt<T>(p: *mut T, v: T) {
    if !p.is_null() {
        // SAFETY: the caller promises a valid, writable pointer when not NULL.
        unsafe { p.write(v) };
    }
}

pub(crate) fn string_arg(p: *const c_char, what: &str) -> FfiResult<String> {
    if p.is_null() {
        return Err(Failure::null(what));
    }
    // SAFETY: the caller promises a NUL-terminated string.
    let s = unsafe { CStr::from_ptr(p) };
    s.to_str().map(|s| s.to_string()).map_err(|_| Failure::invalid(format!("{what} is not valid UTF-8")))
}

pub(crate) fn path_arg(p: *const c_char, what: &str) -> FfiResult<PathBuf> {
    let s = string_arg(p, what)?;
    if s.is_empty() {
        return Err(Failure::invalid(format!("{what} is empty")));
    }
    Ok(PathBuf::from(s))
}

pub(crate) fn opt_path_arg(p: *const c_char, what: &str) -> FfiResult<Option<PathBuf>> {
    if p.is_null() {
        Ok(None)
    } else {
        path_arg(p, what).map(Some)
    }
}

pub(crate) fn strings_arg(p: *const *const c_char, n: usize, what: &str) -> FfiResult<Vec<String>> {
    (0..n)
        .map(|i| {
            if p.is_null() {
                return Err(Failure::null(what));
            }
            // SAFETY: the caller promises `n` readable pointers.
            string_arg(unsafe { *p.add(i) }, &format!("{what}[{i}]"))
        })
        .collect()
}

pub(crate) fn check_slice<T>(p: *const T, n: usize, what: &str) -> FfiResult {
    if p.is_null() {
        return Err(Failure::null(what));
    }
    if !(p as usize).is_multiple_of(std::mem::align_of::<T>()) {
        return Err(Failure::invalid(format!("{what} is not aligned for its element type")));
    }
    if n.checked_mul(std::mem::size_of::<T>()).is_none_or(|b| b > isize::MAX as usize) {
        return Err(Failure::invalid(format!("{what}: length {n} is too large")));
    }
    Ok(())
}

/// A caller's input array (NULL is allowed when `n` is 0).
pub(crate) fn slice_in<'a, T>(p: *const T, n: usize, what: &str) -> FfiResult<&'a [T]> {
    if n == 0 {
        return Ok(&[]);
    }
    check_slice(p, n, what)?;
    // SAFETY: non-NULL, aligned; the caller promises `n` readable elements.
    Ok(unsafe { std::slice::from_raw_parts(p, n) })
}

/// A caller's output array of at least `needed` elements.
pub(crate) fn slice_out<'a, T>(p: *mut T, n: usize, needed: usize, what: &str) -> FfiResult<&'a mut [T]> {
    if n < needed {
        return Err(Failure::new(BYOC_ERR_BUFFER_TOO_SMALL, format!("{what} holds {n} values, {needed} are needed")));
    }
    if needed == 0 {
        return Ok(&mut []);
    }
    check_slice(p, n, what)?;
    // SAFETY: non-NULL, aligned; the caller promises `n` writable elements.
    Ok(unsafe { std::slice::from_raw_parts_mut(p, needed) })
}

/// Copies a string into a caller's buffer, NUL-terminated; `*needed` (if not NULL)
/// gets the size it takes, terminator included.
pub(crate) fn write_string(s: &str, buf: *mut c_char, len: usize, needed: *mut usize) -> FfiResult {
    write_opt(needed, s.len() + 1);
    if buf.is_null() || len < s.len() + 1 {
        return Err(Failure::new(BYOC_ERR_BUFFER_TOO_SMALL, format!("the buffer holds {len} bytes, {} are needed", s.len() + 1)));
    }
    // SAFETY: `buf` has at least `len` >= s.len() + 1 writable bytes.
    unsafe {
        std::ptr::copy_nonoverlapping(s.as_ptr(), buf as *mut u8, s.len());
        *buf.add(s.len()) = 0;
    }
    Ok(())
}

pub(crate) fn flag(v: u32, what: &str) -> FfiResult<bool> {
    match v {
        0 => Ok(false),
        1 => Ok(true),
        _ => Err(Failure::invalid(format!("{what} must be 0 or 1, got {v}"))),
    }
}

// ---- library-wide exports -------------------------------------------------------------

/// The ABI version this library implements; compare with `BYOC_ABI_VERSION`.
#[no_mangle]
pub extern "C" fn byoc_abi_version() -> u32 {
    BYOC_ABI_VERSION
}

/// Copies the calling thread's last error message into `buf` (truncated to `len - 1`
/// bytes, always NUL-terminated when `len > 0`). Returns the size the whole message
/// needs, terminator included (1 when there is none).
#[no_mangle]
pub extern "C" fn byoc_last_error(buf: *mut c_char, len: usize) -> usize {
    catch_unwind(|| {
        LAST_ERROR.with(|e| {
            let e = e.borrow();
            if !buf.is_null() && len > 0 {
                let mut n = e.len().min(len - 1);
                while !e.is_char_boundary(n) {
                    n -= 1;
                }
                // SAFETY: the caller promises `len` writable bytes.
                unsafe {
                    std::ptr::copy_nonoverlapping(e.as_ptr(), buf as *mut u8, n);
                    *buf.add(n) = 0;
                }
            }
            e.len() + 1
        })
    })
    .unwrap_or(1)
}

/// A panic inside the boundary every export runs in, for the ABI's tests: the test
/// export `byoc_debug_panic` (crates/byoc-test-exports) and the Rust tests call it to
/// check that the panic becomes `BYOC_ERR_PANIC` and the last error. Not an export.
#[doc(hidden)]
pub fn panic_inside_boundary(message: &str) -> byoc_status {
    guard(|| panic!("{message}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn last() -> String {
        LAST_ERROR.with(|e| e.borrow().clone())
    }

    pub struct test_counter {
        _opaque: [u8; 0],
    }
    opaque!(test_counter, u32, "counter");
    pub struct test_other {
        _opaque: [u8; 0],
    }
    opaque!(test_other, u32, "other thing");

    fn status_of<R>(r: FfiResult<R>) -> (byoc_status, String) {
        match r {
            Ok(_) => (byoc_status::BYOC_OK, String::new()),
            Err(f) => (f.status, f.message),
        }
    }

    #[test]
    fn a_freed_handle_is_refused_and_a_double_free_is_ignored() {
        let p = register::<test_counter>(7);
        assert_eq!(with(p, "counter", |v| Ok(*v)).unwrap(), 7);
        release(p);
        release(p);
        let (s, m) = status_of(with(p, "counter", |v| Ok(*v)));
        assert_eq!(s, byoc_status::BYOC_ERR_BAD_HANDLE);
        assert!(m.contains("not a live counter handle"), "{m}");
        assert_eq!(status_of(with(std::ptr::null::<test_counter>(), "counter", |v| Ok(*v))).0, byoc_status::BYOC_ERR_NULL);
    }

    #[test]
    fn a_handle_of_another_kind_is_refused_and_survives_the_wrong_free() {
        let p = register::<test_counter>(1);
        let wrong = p as *mut test_other;
        let (s, m) = status_of(with(wrong, "thing", |v| Ok(*v)));
        assert_eq!(s, byoc_status::BYOC_ERR_BAD_HANDLE);
        assert!(m.contains("is a counter handle, not a other thing"), "{m}");
        release(wrong);
        assert_eq!(with(p, "counter", |v| Ok(*v)).unwrap(), 1, "freeing through another kind's free frees nothing");
        release(p);
    }

    #[test]
    fn a_handle_in_use_is_busy_and_one_poisoned_by_a_panic_is_unusable() {
        let p = register::<test_counter>(0);
        let addr = p as usize;
        // while one thread is inside a call on the handle, another gets BUSY
        let (inside_tx, inside_rx) = std::sync::mpsc::channel();
        let (go_tx, go_rx) = std::sync::mpsc::channel::<()>();
        let holder = std::thread::spawn(move || {
            with(addr as *const test_counter, "counter", |v| {
                inside_tx.send(()).unwrap();
                go_rx.recv().unwrap();
                *v += 1;
                Ok(())
            })
            .is_ok()
        });
        inside_rx.recv().unwrap();
        let (s, m) = status_of(with(p, "counter", |v| Ok(*v)));
        assert_eq!(s, byoc_status::BYOC_ERR_BUSY, "{m}");
        go_tx.send(()).unwrap();
        assert!(holder.join().unwrap());
        assert_eq!(with(p, "counter", |v| Ok(*v)).unwrap(), 1);
        // a panic inside a call poisons the handle: later calls fail, the free still frees
        assert_eq!(guard(|| with(p, "counter", |_| -> FfiResult { panic!("inside") })), BYOC_ERR_PANIC);
        let (s, m) = status_of(with(p, "counter", |v| Ok(*v)));
        assert_eq!(s, byoc_status::BYOC_ERR_PANIC);
        assert!(m.contains("unusable"), "{m}");
        release(p);
        assert_eq!(status_of(with(p, "counter", |v| Ok(*v))).0, byoc_status::BYOC_ERR_BAD_HANDLE);
    }

    #[test]
    fn a_panic_message_is_prefixed_once() {
        assert_eq!(guard(|| unreachable!()), BYOC_ERR_PANIC);
        let m = last();
        assert!(m.starts_with("internal error: "), "{m}");
        assert!(!m.contains("internal error: internal error"), "{m}");
        assert_eq!(guard(|| panic!("plain words")), BYOC_ERR_PANIC);
        assert!(last().starts_with("internal error: plain words"), "{}", last());
        guard_void(|| unreachable!("in a free"));
        assert!(!last().contains("internal error: internal error"), "{}", last());
    }
}
