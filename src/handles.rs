//! The handle registry: every handle the library gives out is registered while alive, so
//! a NULL, freed or other-kind pointer is refused instead of dereferenced, a second thread
//! on one handle gets BUSY, and a handle a panic went through is refused after it.

use std::any::Any;
use std::collections::HashMap;
use std::sync::{Arc, Mutex, MutexGuard, TryLockError};

use crate::boundary::{byoc_status::*, FfiResult, Failure};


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
        impl crate::handles::Opaque for $name {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::boundary::{byoc_status, guard};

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

}
