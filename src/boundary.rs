//! The boundary every export runs in: status codes, the failure type the exports return
//! inside it, the per-thread last error, and the panic boundary with its hook.

use std::cell::{Cell, RefCell};
use std::ffi::c_char;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::Once;

use byoc_core::error::Error;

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
    /// Not returned by this version: external tools (ffmpeg) are the command line's, not
    /// the library's. Kept so that the numbers after it do not move.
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

