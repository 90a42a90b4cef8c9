//! Windows only: the path of the DLL (or EXE) that contains a given address, so that ONNX
//! Runtime is looked for next to `byoc.dll` rather than next to `Unity.exe`.
//!
//! Written against kernel32 directly (two functions, no crate). It has no `cfg` of its own
//! and uses only `core` and `std` items that exist on every target, so `tools/unity_check.sh`
//! type-checks it on Linux (`rustc --crate-type lib --emit metadata`); it is linked and run
//! on Windows only (onnx/runtime.rs includes it under `cfg(windows)`).

use std::path::PathBuf;

type Hmodule = *mut core::ffi::c_void;

// winbase.h
const GET_MODULE_HANDLE_EX_FLAG_UNCHANGED_REFCOUNT: u32 = 0x0000_0002;
const GET_MODULE_HANDLE_EX_FLAG_FROM_ADDRESS: u32 = 0x0000_0004;
/// The longest path the wide-character API can return (`\\?\` paths).
const MAX_WIDE_PATH: usize = 32_768;

#[link(name = "kernel32")]
extern "system" {
    fn GetModuleHandleExW(flags: u32, module_name: *const u16, module: *mut Hmodule) -> i32;
    fn GetModuleFileNameW(module: Hmodule, filename: *mut u16, size: u32) -> u32;
}

/// The file of the module that contains `addr`, or None. With FROM_ADDRESS the "name"
/// argument is an address inside the module; UNCHANGED_REFCOUNT takes no reference, so
/// there is nothing to free.
pub fn module_path_of(addr: *const core::ffi::c_void) -> Option<PathBuf> {
    let mut module: Hmodule = core::ptr::null_mut();
    let flags = GET_MODULE_HANDLE_EX_FLAG_FROM_ADDRESS | GET_MODULE_HANDLE_EX_FLAG_UNCHANGED_REFCOUNT;
    // SAFETY: `addr` is only compared against module ranges; `module` is a valid out pointer.
    let ok = unsafe { GetModuleHandleExW(flags, addr as *const u16, &mut module) };
    if ok == 0 || module.is_null() {
        return None;
    }
    let mut buf = vec![0u16; 512];
    loop {
        // SAFETY: `buf` holds `buf.len()` u16s; the call writes at most that many.
        let n = unsafe { GetModuleFileNameW(module, buf.as_mut_ptr(), buf.len() as u32) } as usize;
        if n == 0 {
            return None;
        }
        if n < buf.len() {
            buf.truncate(n);
            break;
        }
        // n == size: the name was truncated; try a larger buffer
        if buf.len() >= MAX_WIDE_PATH {
            return None;
        }
        buf.resize((buf.len() * 2).min(MAX_WIDE_PATH), 0);
    }
    // Paths with unpaired surrogates (not valid UTF-16) give None: the caller falls back
    // to the executable's folder and the model folder.
    String::from_utf16(&buf).ok().map(PathBuf::from)
}
