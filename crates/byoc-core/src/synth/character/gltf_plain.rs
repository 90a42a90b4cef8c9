//! Makes the glTF files people bring plain enough for the `gltf` crate: buffer views
//! compressed with `EXT_meshopt_compression` are decoded (the `meshopt` crate, i.e.
//! meshoptimizer's own decoders and filters), `KHR_mesh_quantization` attributes become
//! floats, every buffer is gathered into one, `EXT_texture_webp` and `KHR_texture_basisu`
//! sources are used, images (PNG, JPEG, WebP) are decoded with the `image` crate and
//! KTX2 / Basis Universal ones with the `basisu` transcoder (see `ktx2`). A KTX2 image
//! that cannot be decoded fails the load with what is wrong and how to decompress it.
//! `KHR_texture_transform` stays in the JSON for the loader to apply; it is only taken
//! off `extensionsRequired`, which the `gltf` crate would otherwise refuse.

use std::path::Path;

use serde_json::{json, Value};

use super::Texture;
use crate::error::{Error, Result};

/// A document ready for the `gltf` crate, its single buffer and its decoded images
/// (None where an image could not be decoded; the material then uses its factor alone).
pub struct Plain {
    pub doc: gltf::Document,
    pub buffers: Vec<gltf::buffer::Data>,
    pub images: Vec<Option<Texture>>,
}

/// Extensions this module removes from the file (their content made plain).
const HANDLED: [&str; 4] = ["EXT_meshopt_compression", "KHR_mesh_quantization", "EXT_texture_webp", "KHR_texture_basisu"];

/// Extensions whose JSON the loader reads itself: kept, but no longer "required".
const READ_BY_LOADER: [&str; 1] = ["KHR_texture_transform"];

/// Texture extensions that name an alternative image source, in order of preference.
const SOURCE_EXTENSIONS: [&str; 2] = ["EXT_texture_webp", "KHR_texture_basisu"];

const GLB_MAGIC: &[u8; 4] = b"glTF";
const CHUNK_JSON: u32 = 0x4E4F_534A;
const CHUNK_BIN: u32 = 0x004E_4942;

fn u32_at(b: &[u8], at: usize) -> Option<u32> {
    b.get(at..at + 4).map(|s| u32::from_le_bytes([s[0], s[1], s[2], s[3]]))
}

/// JSON and the binary chunk of a GLB (or the JSON of a .gltf).
fn split_container(bytes: &[u8], what: &str) -> Result<(Value, Option<Vec<u8>>)> {
    let err = |m: String| Error::format(what, m);
    if bytes.starts_with(GLB_MAGIC) {
        let total = u32_at(bytes, 8).ok_or_else(|| err("truncated GLB header".into()))? as usize;
        if total > bytes.len() {
            return Err(err(format!("GLB says {total} bytes, the file has {} (truncated?)", bytes.len())));
        }
        let (mut at, mut json, mut bin) = (12usize, None, None);
        while at + 8 <= total {
            let len = u32_at(bytes, at).unwrap_or(0) as usize;
            let kind = u32_at(bytes, at + 4).unwrap_or(0);
            let body = bytes.get(at + 8..at + 8 + len).ok_or_else(|| err("a GLB chunk runs past the end of the file".into()))?;
            match kind {
                CHUNK_JSON if json.is_none() => json = Some(serde_json::from_slice::<Value>(body).map_err(|e| err(format!("GLB JSON chunk: {e}")))?),
                CHUNK_BIN if bin.is_none() => bin = Some(body.to_vec()),
                _ => {}
            }
            at += 8 + len;
        }
        Ok((json.ok_or_else(|| err("GLB has no JSON chunk".into()))?, bin))
    } else {
        let json = serde_json::from_slice::<Value>(bytes).map_err(|e| err(format!("not a readable glTF/GLB/VRM file: {e}")))?;
        Ok((json, None))
    }
}

fn percent_decode(s: &str) -> String {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' && i + 2 < b.len() {
            if let Ok(v) = u8::from_str_radix(&s[i + 1..i + 3], 16) {
                out.push(v);
                i += 3;
                continue;
            }
        }
        out.push(b[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// The bytes a `uri` names: a base64 data URI or a file beside the document.
fn uri_bytes(uri: &str, dir: &Path, what: &str) -> Result<Vec<u8>> {
    if let Some(rest) = uri.strip_prefix("data:") {
        let (_, data) = rest.split_once(";base64,").ok_or_else(|| Error::format(what, "a data URI that is not base64"))?;
        return base64::decode(data).map_err(|e| Error::format(what, format!("bad base64 data URI: {e}")));
    }
    let path = dir.join(percent_decode(uri));
    std::fs::read(&path).map_err(|e| Error::format(what, format!("a buffer or image file it refers to is missing: {} ({e})", path.display())))
}

fn get_usize(v: &Value, key: &str) -> Option<usize> {
    v.get(key).and_then(Value::as_u64).map(|x| x as usize)
}

fn pad4(b: &mut Vec<u8>) {
    while b.len() % 4 != 0 {
        b.push(0);
    }
}

/// Decodes one `EXT_meshopt_compression` buffer view into `count * byteStride` bytes.
fn meshopt_decode(ext: &Value, buffers: &[Vec<u8>], what: &str) -> Result<Vec<u8>> {
    let err = |m: String| Error::format(what, format!("EXT_meshopt_compression: {m}"));
    let src_buffer = get_usize(ext, "buffer").ok_or_else(|| err("buffer view has no source buffer".into()))?;
    let offset = get_usize(ext, "byteOffset").unwrap_or(0);
    let length = get_usize(ext, "byteLength").ok_or_else(|| err("no byteLength".into()))?;
    let stride = get_usize(ext, "byteStride").ok_or_else(|| err("no byteStride".into()))?;
    let count = get_usize(ext, "count").ok_or_else(|| err("no count".into()))?;
    let src = buffers.get(src_buffer).and_then(|b| b.get(offset..offset + length)).ok_or_else(|| err("compressed data lies outside its buffer".into()))?;
    let size = count.checked_mul(stride).filter(|&s| s <= 1 << 30).ok_or_else(|| err(format!("{count} x {stride} bytes is too large")))?;
    let mut out = vec![0u8; size];
    let mode = ext.get("mode").and_then(Value::as_str).unwrap_or("ATTRIBUTES");
    // meshoptimizer's decoders check the input and never write past `out`
    let rc = unsafe {
        match mode {
            "ATTRIBUTES" if stride % 4 == 0 && stride <= 256 => meshopt::ffi::meshopt_decodeVertexBuffer(out.as_mut_ptr().cast(), count, stride, src.as_ptr(), src.len()),
            "TRIANGLES" if stride == 2 || stride == 4 => meshopt::ffi::meshopt_decodeIndexBuffer(out.as_mut_ptr().cast(), count, stride, src.as_ptr(), src.len()),
            "INDICES" if stride == 2 || stride == 4 => meshopt::ffi::meshopt_decodeIndexSequence(out.as_mut_ptr().cast(), count, stride, src.as_ptr(), src.len()),
            _ => return Err(err(format!("unsupported mode {mode} with byteStride {stride}"))),
        }
    };
    if rc != 0 {
        return Err(err(format!("compressed {mode} data is corrupt (decoder error {rc})")));
    }
    let filter = ext.get("filter").and_then(Value::as_str).unwrap_or("NONE");
    unsafe {
        match filter {
            "NONE" => {}
            "OCTAHEDRAL" if stride == 4 || stride == 8 => meshopt::ffi::meshopt_decodeFilterOct(out.as_mut_ptr().cast(), count, stride),
            "QUATERNION" if stride == 8 => meshopt::ffi::meshopt_decodeFilterQuat(out.as_mut_ptr().cast(), count, stride),
            "EXPONENTIAL" if stride % 4 == 0 => meshopt::ffi::meshopt_decodeFilterExp(out.as_mut_ptr().cast(), count, stride),
            "COLOR" if stride == 4 || stride == 8 => meshopt::ffi::meshopt_decodeFilterColor(out.as_mut_ptr().cast(), count, stride),
            _ => return Err(err(format!("unsupported filter {filter} with byteStride {stride}"))),
        }
    }
    Ok(out)
}

fn components(t: &str) -> Option<usize> {
    Some(match t {
        "SCALAR" => 1,
        "VEC2" => 2,
        "VEC3" => 3,
        "VEC4" => 4,
        "MAT2" => 4,
        "MAT3" => 9,
        "MAT4" => 16,
        _ => return None,
    })
}

fn component_size(ct: u64) -> Option<usize> {
    Some(match ct {
        5120 | 5121 => 1,
        5122 | 5123 => 2,
        5125 | 5126 => 4,
        _ => return None,
    })
}

/// One component as f32 (normalised integers mapped as glTF specifies).
fn read_component(b: &[u8], ct: u64, normalized: bool) -> f32 {
    match ct {
        5120 => {
            let v = b[0] as i8 as f32;
            if normalized { (v / 127.0).max(-1.0) } else { v }
        }
        5121 => {
            let v = b[0] as f32;
            if normalized { v / 255.0 } else { v }
        }
        5122 => {
            let v = i16::from_le_bytes([b[0], b[1]]) as f32;
            if normalized { (v / 32767.0).max(-1.0) } else { v }
        }
        5123 => {
            let v = u16::from_le_bytes([b[0], b[1]]) as f32;
            if normalized { v / 65535.0 } else { v }
        }
        5125 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f32,
        _ => f32::from_le_bytes([b[0], b[1], b[2], b[3]]),
    }
}

/// The elements of accessor `acc` as f32 (dense: sparse substitutions applied).
fn read_accessor_f32(json: &Value, acc: &Value, bin: &[u8], what: &str) -> Result<(Vec<f32>, usize)> {
    let err = |m: String| Error::format(what, format!("accessor: {m}"));
    let ct = acc.get("componentType").and_then(Value::as_u64).unwrap_or(0);
    let n = components(acc.get("type").and_then(Value::as_str).unwrap_or("")).ok_or_else(|| err("unknown type".into()))?;
    let cs = component_size(ct).ok_or_else(|| err(format!("unknown componentType {ct}")))?;
    let count = get_usize(acc, "count").ok_or_else(|| err("no count".into()))?;
    if count > 1 << 26 {
        return Err(err(format!("{count} elements is too many")));
    }
    let normalized = acc.get("normalized").and_then(Value::as_bool).unwrap_or(false);
    let mut out = vec![0.0f32; count * n];
    let view_bytes = |view: usize| -> Result<(&[u8], Option<usize>)> {
        let v = json["bufferViews"].get(view).ok_or_else(|| err(format!("bufferView {view} does not exist")))?;
        let off = get_usize(v, "byteOffset").unwrap_or(0);
        let len = get_usize(v, "byteLength").unwrap_or(0);
        let b = off.checked_add(len).and_then(|end| bin.get(off..end)).ok_or_else(|| err(format!("bufferView {view} lies outside the buffer")))?;
        Ok((b, get_usize(v, "byteStride")))
    };
    if let Some(view) = get_usize(acc, "bufferView") {
        let (b, stride) = view_bytes(view)?;
        let elem = n * cs;
        let stride = stride.unwrap_or(elem);
        let base = get_usize(acc, "byteOffset").unwrap_or(0);
        if stride < elem || count > 0 && (count - 1).checked_mul(stride).and_then(|x| x.checked_add(base)).and_then(|x| x.checked_add(elem)).is_none_or(|end| end > b.len()) {
            return Err(err("data runs past its buffer view".into()));
        }
        for i in 0..count {
            for k in 0..n {
                let at = base + i * stride + k * cs;
                out[i * n + k] = read_component(&b[at..at + cs], ct, normalized);
            }
        }
    }
    if let Some(sp) = acc.get("sparse") {
        let sc = get_usize(sp, "count").unwrap_or(0);
        let (ib, _) = view_bytes(get_usize(&sp["indices"], "bufferView").ok_or_else(|| err("sparse indices without bufferView".into()))?)?;
        let ict = sp["indices"].get("componentType").and_then(Value::as_u64).unwrap_or(5125);
        let ics = component_size(ict).ok_or_else(|| err("bad sparse index type".into()))?;
        let ioff = get_usize(&sp["indices"], "byteOffset").unwrap_or(0);
        let (vb, _) = view_bytes(get_usize(&sp["values"], "bufferView").ok_or_else(|| err("sparse values without bufferView".into()))?)?;
        let voff = get_usize(&sp["values"], "byteOffset").unwrap_or(0);
        let fits = |off: usize, each: usize, len: usize| sc.checked_mul(each).and_then(|b| b.checked_add(off)).is_some_and(|end| end <= len);
        if sc > count || !fits(ioff, ics, ib.len()) || !fits(voff, n * cs, vb.len()) {
            return Err(err("sparse data runs past its buffer view".into()));
        }
        for s in 0..sc {
            let idx = read_component(&ib[ioff + s * ics..ioff + (s + 1) * ics], ict, false) as usize;
            if idx >= count {
                return Err(err(format!("sparse index {idx} beyond {count} elements")));
            }
            for k in 0..n {
                let at = voff + (s * n + k) * cs;
                out[idx * n + k] = read_component(&vb[at..at + cs], ct, normalized);
            }
        }
    }
    Ok((out, n))
}

const BYTE: u64 = 5121;
const SHORT: u64 = 5123;
const UINT: u64 = 5125;
const FLOAT: u64 = 5126;

/// What the `gltf` crate's readers assume of an accessor and do not check themselves (it
/// reaches `unreachable!()` or slices out of bounds otherwise): every accessor lies within
/// its buffer view and the view within the buffer, and the accessors the loader reads
/// have the types and component types glTF allows for their use.
fn check_accessors(json: &Value, buffer_len: usize, what: &str) -> Result<()> {
    let accessors = json["accessors"].as_array().map_or(&[][..], |a| &a[..]);
    let views = json["bufferViews"].as_array().map_or(&[][..], |v| &v[..]);
    let err = |m: String| Error::format(what, m);
    // the bytes of one view: (offset, length, stride)
    let view = |i: usize, who: &str| -> Result<(usize, usize, Option<usize>)> {
        let v = views.get(i).ok_or_else(|| err(format!("{who}: bufferView {i} does not exist")))?;
        let (off, len) = (get_usize(v, "byteOffset").unwrap_or(0), get_usize(v, "byteLength").unwrap_or(0));
        if off.checked_add(len).is_none_or(|end| end > buffer_len) {
            return Err(err(format!("{who}: bufferView {i} lies outside the buffer")));
        }
        let stride = get_usize(v, "byteStride");
        if stride.is_some_and(|s| !(4..=252).contains(&s)) {
            return Err(err(format!("{who}: bufferView {i} has a byteStride outside 4..=252")));
        }
        Ok((off, len, stride))
    };
    for (i, a) in accessors.iter().enumerate() {
        let who = format!("accessor {i}");
        let ct = a.get("componentType").and_then(Value::as_u64).unwrap_or(0);
        let size = component_size(ct).ok_or_else(|| err(format!("{who}: unknown componentType {ct}")))?;
        let n = components(a.get("type").and_then(Value::as_str).unwrap_or("")).ok_or_else(|| err(format!("{who}: unknown type")))?;
        let count = get_usize(a, "count").ok_or_else(|| err(format!("{who}: no count")))?;
        let elem = n * size;
        if let Some(v) = get_usize(a, "bufferView") {
            let (_, len, stride) = view(v, &who)?;
            let stride = stride.unwrap_or(elem);
            if stride < elem {
                return Err(err(format!("{who}: its elements ({elem} bytes) overlap at byteStride {stride}")));
            }
            let base = get_usize(a, "byteOffset").unwrap_or(0);
            let end = count.checked_sub(1).map_or(Some(0), |last| last.checked_mul(stride).and_then(|x| x.checked_add(base)).and_then(|x| x.checked_add(elem)));
            if end.is_none_or(|end| end > len) {
                return Err(err(format!("{who}: {count} elements run past the end of bufferView {v}")));
            }
        }
        if let Some(sp) = a.get("sparse") {
            let sc = get_usize(sp, "count").unwrap_or(0);
            let ict = sp["indices"].get("componentType").and_then(Value::as_u64).unwrap_or(0);
            if ![BYTE, SHORT, UINT].contains(&ict) || sc > count {
                return Err(err(format!("{who}: sparse indices must be unsigned integers, at most {count} of them")));
            }
            for (part, bytes) in [("indices", component_size(ict).unwrap_or(4)), ("values", elem)] {
                let v = get_usize(&sp[part], "bufferView").ok_or_else(|| err(format!("{who}: sparse {part} without a bufferView")))?;
                let (_, len, _) = view(v, &who)?;
                let off = get_usize(&sp[part], "byteOffset").unwrap_or(0);
                if sc.checked_mul(bytes).and_then(|b| b.checked_add(off)).is_none_or(|end| end > len) {
                    return Err(err(format!("{who}: sparse {part} run past the end of bufferView {v}")));
                }
            }
        }
    }
    // the uses the loader reads: (allowed types, allowed component types)
    let check_use = |index: Option<u64>, who: &str, types: &[&str], cts: &[u64]| -> Result<()> {
        let Some(i) = index else { return Ok(()) };
        let a = accessors.get(i as usize).ok_or_else(|| err(format!("{who}: accessor {i} does not exist")))?;
        let t = a.get("type").and_then(Value::as_str).unwrap_or("");
        let ct = a.get("componentType").and_then(Value::as_u64).unwrap_or(0);
        if !types.contains(&t) || !cts.contains(&ct) {
            return Err(err(format!("{who} (accessor {i}) is {t} of componentType {ct}, which glTF does not allow there")));
        }
        Ok(())
    };
    for (m, mesh) in json["meshes"].as_array().into_iter().flatten().enumerate() {
        for (p, prim) in mesh["primitives"].as_array().into_iter().flatten().enumerate() {
            let who = |what: &str| format!("mesh {m} primitive {p} {what}");
            check_use(prim.get("indices").and_then(Value::as_u64), &who("indices"), &["SCALAR"], &[BYTE, SHORT, UINT])?;
            let attribute = |name: &str, attrs: &Value| -> Result<()> {
                let index = attrs.get(name).and_then(Value::as_u64);
                let who = who(name);
                match name {
                    "POSITION" | "NORMAL" => check_use(index, &who, &["VEC3"], &[FLOAT]),
                    "TANGENT" => check_use(index, &who, &["VEC3", "VEC4"], &[FLOAT]),
                    _ if name.starts_with("TEXCOORD_") => check_use(index, &who, &["VEC2"], &[FLOAT, BYTE, SHORT]),
                    _ if name.starts_with("COLOR_") => check_use(index, &who, &["VEC3", "VEC4"], &[FLOAT, BYTE, SHORT]),
                    _ if name.starts_with("JOINTS_") => check_use(index, &who, &["VEC4"], &[BYTE, SHORT]),
                    _ if name.starts_with("WEIGHTS_") => check_use(index, &who, &["VEC4"], &[FLOAT, BYTE, SHORT]),
                    _ => Ok(()),
                }
            };
            for name in prim["attributes"].as_object().into_iter().flat_map(|o| o.keys()) {
                attribute(name, &prim["attributes"])?;
            }
            for target in prim["targets"].as_array().into_iter().flatten() {
                for name in ["POSITION", "NORMAL", "TANGENT"] {
                    check_use(target.get(name).and_then(Value::as_u64), &who(&format!("morph target {name}")), &["VEC3"], &[FLOAT])?;
                }
            }
        }
    }
    for (k, skin) in json["skins"].as_array().into_iter().flatten().enumerate() {
        check_use(skin.get("inverseBindMatrices").and_then(Value::as_u64), &format!("skin {k} inverseBindMatrices"), &["MAT4"], &[FLOAT])?;
    }
    Ok(())
}

/// Rewrites `json` and returns the single buffer: every buffer gathered, compressed views
/// decoded, quantized vertex attributes converted to floats.
fn make_plain(json: &mut Value, glb_bin: Option<Vec<u8>>, dir: &Path, what: &str) -> Result<Vec<u8>> {
    // 1. the buffers' bytes (a meshopt fallback buffer has none)
    let mut glb_bin = glb_bin;
    let mut raw: Vec<Vec<u8>> = Vec::new();
    for (i, b) in json["buffers"].as_array().cloned().unwrap_or_default().iter().enumerate() {
        let fallback = b.pointer("/extensions/EXT_meshopt_compression/fallback").and_then(Value::as_bool).unwrap_or(false);
        let data = match b.get("uri").and_then(Value::as_str) {
            Some(uri) => uri_bytes(uri, dir, what)?,
            None if i == 0 && glb_bin.is_some() => glb_bin.take().unwrap_or_default(),
            None if fallback => Vec::new(),
            None => return Err(Error::format(what, format!("buffer {i} has no data"))),
        };
        raw.push(data);
    }
    // 2. one buffer: the originals in a row, then the decoded views
    let mut bin = Vec::new();
    let mut base = Vec::new();
    for r in &raw {
        base.push(bin.len());
        bin.extend_from_slice(r);
        pad4(&mut bin);
    }
    let views = json["bufferViews"].as_array().cloned().unwrap_or_default();
    let mut new_views = Vec::with_capacity(views.len());
    for v in views {
        let mut v = v;
        if let Some(ext) = v.pointer("/extensions/EXT_meshopt_compression").cloned() {
            let decoded = meshopt_decode(&ext, &raw, what)?;
            pad4(&mut bin);
            let off = bin.len();
            bin.extend_from_slice(&decoded);
            let mut plain = json!({"buffer": 0, "byteOffset": off, "byteLength": decoded.len()});
            if let Some(s) = v.get("byteStride") {
                plain["byteStride"] = s.clone();
            }
            if let Some(t) = v.get("target") {
                plain["target"] = t.clone();
            }
            v = plain;
        } else {
            let b = get_usize(&v, "buffer").ok_or_else(|| Error::format(what, "a buffer view without a buffer"))?;
            let at = *base.get(b).ok_or_else(|| Error::format(what, format!("buffer view points at buffer {b}, which does not exist")))?;
            v["buffer"] = json!(0);
            v["byteOffset"] = json!(get_usize(&v, "byteOffset").unwrap_or(0) + at);
        }
        new_views.push(v);
    }
    json["bufferViews"] = Value::Array(new_views); // (always written: decoded data may add views below)

    // 3. quantized vertex attributes (and morph target offsets) -> float accessors
    let mut to_float = std::collections::BTreeSet::new();
    for m in json["meshes"].as_array().into_iter().flatten() {
        for p in m["primitives"].as_array().into_iter().flatten() {
            for (name, a) in p["attributes"].as_object().into_iter().flatten() {
                if matches!(name.as_str(), "POSITION" | "NORMAL" | "TANGENT") || name.starts_with("TEXCOORD_") {
                    to_float.extend(a.as_u64());
                }
            }
            for t in p["targets"].as_array().into_iter().flatten() {
                for (_, a) in t.as_object().into_iter().flatten() {
                    to_float.extend(a.as_u64());
                }
            }
        }
    }
    let accessors = json["accessors"].as_array().cloned().unwrap_or_default();
    let mut new_accessors = accessors.clone();
    for &ai in &to_float {
        let Some(acc) = accessors.get(ai as usize) else { continue };
        if acc.get("componentType").and_then(Value::as_u64) == Some(5126) {
            continue;
        }
        let (values, n) = read_accessor_f32(json, acc, &bin, what)?;
        pad4(&mut bin);
        let off = bin.len();
        for v in &values {
            bin.extend_from_slice(&v.to_le_bytes());
        }
        let views = json["bufferViews"].as_array_mut().expect("rewritten above");
        views.push(json!({"buffer": 0, "byteOffset": off, "byteLength": values.len() * 4}));
        let view = views.len() - 1;
        let mut a = json!({"bufferView": view, "componentType": 5126, "count": acc["count"], "type": acc["type"]});
        if let Some(name) = acc.get("name") {
            a["name"] = name.clone();
        }
        if n > 0 && !values.is_empty() {
            let mut lo = vec![f32::INFINITY; n];
            let mut hi = vec![f32::NEG_INFINITY; n];
            for e in values.chunks_exact(n) {
                for k in 0..n {
                    lo[k] = lo[k].min(e[k]);
                    hi[k] = hi[k].max(e[k]);
                }
            }
            a["min"] = json!(lo);
            a["max"] = json!(hi);
        }
        new_accessors[ai as usize] = a;
    }
    if !new_accessors.is_empty() {
        json["accessors"] = Value::Array(new_accessors);
    }
    let obj = json.as_object_mut().expect("checked by the caller");
    if bin.is_empty() {
        obj.remove("buffers");
    } else {
        obj.insert("buffers".into(), json!([{"byteLength": bin.len()}]));
    }
    if obj.get("bufferViews").and_then(Value::as_array).is_some_and(|v| v.is_empty()) {
        obj.remove("bufferViews");
    }
    Ok(bin)
}

/// Decodes image `index`: KTX2 (by its identifier or MIME type) with the Basis Universal
/// transcoder, where a failure is an error; anything else with the `image` crate, where
/// a failure leaves the image out (its materials then use their factor alone).
fn decode_image(bytes: &[u8], mime: Option<&str>, index: usize, what: &str) -> Result<Option<Texture>> {
    if super::ktx2::is_ktx2(bytes) || mime == Some("image/ktx2") {
        return super::ktx2::decode(bytes)
            .map(Some)
            .map_err(|e| Error::format(what, format!("KHR_texture_basisu: image {index} (KTX2) {e}: {}", super::ktx2::DECOMPRESS_HINT)));
    }
    Ok(image::load_from_memory(bytes).ok().map(|img| {
        let img = img.to_rgba8();
        Texture::new(img.width(), img.height(), img.into_raw())
    }))
}

/// Reads a .glb / .gltf / .vrm file and makes it plain.
pub fn read(path: &Path) -> Result<Plain> {
    let (json, bin, images) = plain_parts(path)?;
    let text = serde_json::to_vec(&json).expect("a JSON value serialises");
    let doc = gltf::Gltf::from_slice(&text).map_err(|e| Error::format(path.display().to_string(), format!("not a readable glTF/GLB/VRM file: {e}")))?.document;
    Ok(Plain { doc, buffers: vec![gltf::buffer::Data(bin)], images })
}

/// Whether a file needs this module: it uses one of the extensions made plain here.
pub fn uses_handled_extensions(path: &Path) -> Result<bool> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let (json, _) = split_container(&bytes, &path.display().to_string())?;
    Ok(json["extensionsUsed"].as_array().into_iter().flatten().any(|e| e.as_str().is_some_and(|s| HANDLED.contains(&s))))
}

/// The file as a plain, self-contained glTF (JSON and its one buffer) that core glTF
/// readers and validators accept: geometry decoded to floats, and images this module
/// decodes (WebP, KTX2) stored as PNG. For writing a copy of a compressed file.
pub fn self_contained(path: &Path) -> Result<(Value, Vec<u8>)> {
    let what = path.display().to_string();
    let (mut json, mut bin, images) = plain_parts(path)?;
    for (i, decoded) in images.iter().enumerate() {
        let mime = json["images"][i]["mimeType"].as_str().unwrap_or("").to_string();
        let keeps = matches!(mime.as_str(), "image/png" | "image/jpeg") && json["images"][i].get("bufferView").is_some();
        if keeps {
            continue;
        }
        let Some(t) = decoded else {
            return Err(Error::format(&what, format!("image {i} cannot be decoded, so it cannot be written as PNG")));
        };
        let mut png = Vec::new();
        image::ImageEncoder::write_image(image::codecs::png::PngEncoder::new(&mut png), &t.rgba, t.width, t.height, image::ExtendedColorType::Rgba8)
            .map_err(|e| Error::format(&what, format!("image {i} as PNG: {e}")))?;
        pad4(&mut bin);
        let views = json["bufferViews"].as_array_mut().ok_or_else(|| Error::format(&what, "no bufferViews"))?;
        views.push(json!({"buffer": 0, "byteOffset": bin.len(), "byteLength": png.len()}));
        let view = views.len() - 1;
        bin.extend_from_slice(&png);
        let name = json["images"][i].get("name").cloned();
        json["images"][i] = json!({"bufferView": view, "mimeType": "image/png"});
        if let Some(n) = name {
            json["images"][i]["name"] = n;
        }
    }
    json["buffers"] = json!([{"byteLength": bin.len()}]);
    // glTF forbids empty lists, which taking the decoded extensions off can leave
    if let Some(obj) = json.as_object_mut() {
        obj.retain(|k, v| !(k.starts_with("extensions") && v.as_array().is_some_and(|a| a.is_empty())));
    }
    Ok((json, bin))
}

/// The plain JSON, its one buffer and the decoded images.
fn plain_parts(path: &Path) -> Result<(Value, Vec<u8>, Vec<Option<Texture>>)> {
    let what = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let (mut json, bin) = split_container(&bytes, &what)?;
    if !json.is_object() {
        return Err(Error::format(&what, "not a readable glTF/GLB/VRM file: the JSON is not an object"));
    }
    let dir = path.parent().unwrap_or(Path::new("."));
    let bin = make_plain(&mut json, bin, dir, &what)?;
    // WebP / KTX2 sources: the texture's own source when it has one (a PNG or JPEG
    // fallback), else the first extension's image
    for t in json.get_mut("textures").and_then(Value::as_array_mut).into_iter().flatten() {
        if t.get("source").is_none() {
            if let Some(s) = SOURCE_EXTENSIONS.iter().find_map(|x| t.pointer(&format!("/extensions/{x}/source")).cloned()) {
                t["source"] = s;
            }
        }
        if let Some(e) = t.get_mut("extensions").and_then(Value::as_object_mut) {
            for x in SOURCE_EXTENSIONS {
                e.remove(x);
            }
        }
    }
    for key in ["extensionsRequired", "extensionsUsed"] {
        if let Some(list) = json.get_mut(key).and_then(Value::as_array_mut) {
            list.retain(|e| !e.as_str().is_some_and(|s| HANDLED.contains(&s) || (key == "extensionsRequired" && READ_BY_LOADER.contains(&s))));
        }
    }
    // images, from buffer views or URIs
    let mut images = Vec::new();
    for (index, img) in json["images"].as_array().into_iter().flatten().enumerate() {
        let data = if let Some(v) = get_usize(img, "bufferView") {
            let view = &json["bufferViews"][v];
            let off = get_usize(view, "byteOffset").unwrap_or(0);
            let len = get_usize(view, "byteLength").unwrap_or(0);
            bin.get(off..off + len).map(|b| b.to_vec())
        } else if let Some(uri) = img.get("uri").and_then(Value::as_str) {
            uri_bytes(uri, dir, &what).ok()
        } else {
            None
        };
        images.push(match data {
            Some(bytes) => decode_image(&bytes, img.get("mimeType").and_then(Value::as_str), index, &what)?,
            None => None,
        });
    }
    check_accessors(&json, bin.len(), &what)?;
    Ok((json, bin, images))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantized_components_map_as_gltf_specifies() {
        assert_eq!(read_component(&[127], 5120, true), 1.0);
        assert_eq!(read_component(&[0x80], 5120, true), -1.0);
        assert_eq!(read_component(&[255], 5121, true), 1.0);
        assert_eq!(read_component(&32767i16.to_le_bytes(), 5122, true), 1.0);
        assert_eq!(read_component(&(-32768i16).to_le_bytes(), 5122, true), -1.0);
        assert_eq!(read_component(&65535u16.to_le_bytes(), 5123, true), 1.0);
        assert_eq!(read_component(&(-5i16).to_le_bytes(), 5122, false), -5.0);
        assert_eq!(read_component(&1.5f32.to_le_bytes(), 5126, false), 1.5);
    }

    #[test]
    fn percent_escapes_in_uris() {
        assert_eq!(percent_decode("my%20model.bin"), "my model.bin");
        assert_eq!(percent_decode("100%"), "100%");
        assert_eq!(percent_decode("a%2"), "a%2");
    }

    #[test]
    fn truncated_and_junk_containers_are_errors() {
        assert!(split_container(b"glTF\x02\0\0\0\xff\xff\0\0", "x").is_err());
        assert!(split_container(b"not json", "x").is_err());
        let e = meshopt_decode(&json!({"buffer": 0, "byteLength": 4, "byteStride": 12, "count": 10, "mode": "ATTRIBUTES"}), &[vec![0xa0, 0, 0, 0]], "x");
        assert!(e.is_err(), "corrupt meshopt data is refused");
    }
}
