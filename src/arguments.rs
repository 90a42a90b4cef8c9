//! Arguments from C: output pointers, strings and paths, arrays with their lengths,
//! caller buffers and 0/1 flags, each checked before use.

use std::ffi::{c_char, CStr};
use std::path::PathBuf;

use crate::boundary::{byoc_status::*, FfiResult, Failure};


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
