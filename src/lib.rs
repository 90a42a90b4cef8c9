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

// What every export shares: status codes, the last error and the panic boundary; the
// handle registry; checked C arguments. None of them imports a handle kind.
mod arguments;
mod boundary;
mod handles;

// Then the frame a host hands over, and one file per handle kind, each importing only
// those before it (adapter <- tracker <- clip <- recording; binding on its own).
pub mod adapter;
pub mod binding;
pub mod clip;
pub mod frame;
pub mod recording;
pub mod tracker;

pub use boundary::{byoc_last_error, byoc_status, panic_inside_boundary};

/// Bumped whenever a signature, a struct layout or a meaning changes.
pub const BYOC_ABI_VERSION: u32 = 13;

/// Values in one frame's expression features (feature layout 4: 1404 landmark offsets,
/// then MediaPipe's 52 blendshape scores).
pub const BYOC_FEATURE_LEN: usize = 1456;
/// Values in a stored neutral face (468 points × xyz, then its 52 blendshape scores).
pub const BYOC_NEUTRAL_LEN: usize = 1456;
/// The layout version of features and stored neutrals: a neutral saved under another one
/// is not a face of this build's (calibrate again).
pub const BYOC_FEATURE_VERSION: u32 = 4;
const _: () = assert!(
    BYOC_FEATURE_LEN == byoc_core::face::features::FEATURE_LEN
        && BYOC_NEUTRAL_LEN == byoc_core::face::features::NEUTRAL_LEN
        && BYOC_FEATURE_VERSION == byoc_core::face::features::FEATURE_VERSION
);

/// The ABI version this library implements; compare with `BYOC_ABI_VERSION`.
#[no_mangle]
pub extern "C" fn byoc_abi_version() -> u32 {
    BYOC_ABI_VERSION
}
