//! Binding exports: an adapter's (or clip's) blendshape names onto a mesh's.

use std::ffi::c_char;

use crate::arguments::*;
use crate::boundary::{byoc_status, guard, guard_void, Failure};
use crate::handles::*;
use byoc_core::anim::binding::Binding;

/// Names of an adapter bound to the names of a mesh.
pub struct byoc_binding {
    _opaque: [u8; 0],
}
opaque!(byoc_binding, Binding, "binding");

/// The most names on either side of `byoc_binding_new`.
pub const BYOC_BINDING_MAX_NAMES: usize = 1024;
/// The longest name `byoc_binding_new` accepts, in bytes (UTF-8, terminator excluded).
pub const BYOC_BINDING_MAX_NAME_BYTES: usize = 256;
/// Longer names (once normalised, in characters) bind exactly or by normalised name only.
pub const BYOC_BINDING_MAX_FUZZY_CHARS: usize = 64;
/// The largest magnitude `byoc_binding_new` accepts for `scale` and
/// `byoc_binding_set_override` for `multiplier`, `offset`, `min` and `max`: bound
/// weights then stay within ±1e12, always finite.
pub const BYOC_BINDING_MAX_MAGNITUDE: f32 = 1e6;
const _: () = assert!(
    BYOC_BINDING_MAX_MAGNITUDE == byoc_core::anim::binding::MAX_MAGNITUDE
        && BYOC_BINDING_MAX_NAMES == byoc_core::anim::binding::MAX_NAMES
        && BYOC_BINDING_MAX_NAME_BYTES == byoc_core::anim::binding::MAX_NAME_BYTES
        && BYOC_BINDING_MAX_FUZZY_CHARS == byoc_core::anim::binding::MAX_FUZZY_CHARS
);

pub const BYOC_MATCH_EXACT: u32 = 0;
pub const BYOC_MATCH_NORMALIZED: u32 = 1;
pub const BYOC_MATCH_FUZZY: u32 = 2;

/// One bound mesh blendshape: `weight = clamp(c * multiplier + offset, min, max) * scale`.
#[repr(C)]
#[derive(Clone, Copy, Default)]
pub struct byoc_binding_entry {
    pub mesh_index: u32,
    pub source_index: u32,
    /// `BYOC_MATCH_*`
    pub kind: u32,
    pub similarity: f32,
    pub multiplier: f32,
    pub offset: f32,
    pub min: f32,
    pub max: f32,
}

/// Binds `source_names` (the adapter's, in its output order) to `mesh_names`.
/// `scale`: mesh weight at coefficient 1 (Unity: 100), positive and at most
/// `BYOC_BINDING_MAX_MAGNITUDE`. `threshold`: fuzzy similarity in
/// [0, 1] (0.8 is a good start; 1 disables fuzzy matching). At most
/// `BYOC_BINDING_MAX_NAMES` names per side, each at most `BYOC_BINDING_MAX_NAME_BYTES`
/// bytes: then binding takes well under a second whatever the names.
#[no_mangle]
pub extern "C" fn byoc_binding_new(
    source_names: *const *const c_char,
    source_count: usize,
    mesh_names: *const *const c_char,
    mesh_count: usize,
    scale: f32,
    threshold: f32,
    out: *mut *mut byoc_binding,
) -> byoc_status {
    guard(|| {
        let out = out_ptr(out, "out")?;
        // the counts first: a lying count must not make us read that many pointers
        for (count, what) in [(source_count, "source_count"), (mesh_count, "mesh_count")] {
            if count > BYOC_BINDING_MAX_NAMES {
                return Err(Failure::invalid(format!("{what} is {count}: a binding takes at most {BYOC_BINDING_MAX_NAMES} names per side")));
            }
        }
        let a = strings_arg(source_names, source_count, "source_names")?;
        let m = strings_arg(mesh_names, mesh_count, "mesh_names")?;
        let b = Binding::new(&a, &m, scale, threshold)?;
        write_opt(out, register::<byoc_binding>(b));
        Ok(())
    })
}

#[no_mangle]
pub extern "C" fn byoc_binding_free(binding: *mut byoc_binding) {
    guard_void(|| release(binding))
}

/// Bound entries, unmatched source names, unmatched mesh names (any may be NULL).
#[no_mangle]
pub extern "C" fn byoc_binding_counts(binding: *const byoc_binding, entries: *mut usize, unmatched_source: *mut usize, unmatched_mesh: *mut usize) -> byoc_status {
    guard(|| {
        with(binding, "binding", |b| {
            write_opt(entries, b.entries.len());
            write_opt(unmatched_source, b.unmatched_adapter().len());
            write_opt(unmatched_mesh, b.unmatched_mesh().len());
            Ok(())
        })
    })
}

#[no_mangle]
pub extern "C" fn byoc_binding_get_entry(binding: *const byoc_binding, index: usize, out: *mut byoc_binding_entry) -> byoc_status {
    guard(|| {
        let out = out_ptr(out, "out")?;
        with(binding, "binding", |b| {
            let e = b.entries.get(index).ok_or_else(|| Failure::invalid(format!("entry {index} is out of range ({} entries)", b.entries.len())))?;
            write_opt(
                out,
                byoc_binding_entry {
                    mesh_index: e.mesh_index as u32,
                    source_index: e.adapter_index as u32,
                    kind: e.kind as u32,
                    similarity: e.similarity,
                    multiplier: e.multiplier,
                    offset: e.offset,
                    min: e.min,
                    max: e.max,
                },
            );
            Ok(())
        })
    })
}

/// Indices of the unmatched source names (`which` = 0) or mesh names (`which` = 1);
/// `out` holds at least the count from `byoc_binding_counts`.
#[no_mangle]
pub extern "C" fn byoc_binding_unmatched(binding: *const byoc_binding, which: u32, out: *mut u32, len: usize) -> byoc_status {
    guard(|| {
        with(binding, "binding", |b| {
            let v = match which {
                0 => b.unmatched_adapter(),
                1 => b.unmatched_mesh(),
                k => return Err(Failure::invalid(format!("which must be 0 (source) or 1 (mesh), got {k}"))),
            };
            let o = slice_out(out, len, v.len(), "out")?;
            for (d, s) in o.iter_mut().zip(v) {
                *d = s as u32;
            }
            Ok(())
        })
    })
}

/// Per-binding override of one bound mesh blendshape. All four values must be finite
/// and within ±`BYOC_BINDING_MAX_MAGNITUDE`, and `min` <= `max`.
#[no_mangle]
pub extern "C" fn byoc_binding_set_override(binding: *mut byoc_binding, mesh_index: usize, multiplier: f32, offset: f32, min: f32, max: f32) -> byoc_status {
    guard(|| with(binding, "binding", |b| Ok(b.set_override(mesh_index, multiplier, offset, min, max)?)))
}

/// Mesh weights from coefficients (finite); unbound mesh weights keep their values.
/// A success writes finite weights only.
#[no_mangle]
pub extern "C" fn byoc_binding_apply(binding: *const byoc_binding, coefficients: *const f32, count: usize, weights: *mut f32, weights_len: usize) -> byoc_status {
    guard(|| {
        let c = slice_in(coefficients, count, "coefficients")?;
        with(binding, "binding", |b| {
            let w = slice_out(weights, weights_len, b.mesh_names.len(), "weights")?;
            Ok(b.apply(c, w)?)
        })
    })
}
