//! Exports for the ABI's own tests, linked over the unchanged library: the C# interop
//! tests load this as `libbyoc.so` to check the panic boundary from a foreign caller.
//! Release builds of the library do not have them.

use byoc::byoc_status;

/// Panics inside the library's panic boundary: returns `BYOC_ERR_PANIC`, with
/// "byoc_debug_panic was called" as the last error, and the library stays usable.
#[no_mangle]
pub extern "C" fn byoc_debug_panic() -> byoc_status {
    byoc::panic_inside_boundary("byoc_debug_panic was called")
}
