//! The adapter file (`.byoc`): one self-checking file per adapter.
//!
//! Layout, little-endian:
//! ```text
//! magic "BYOCADPT" | u32 format version | u32 header length | header JSON
//! | tensors as f32 in header order | u64 FNV-1a checksum of everything before it
//! ```
//! The header holds the metadata (topology, feature layout, reference fingerprint,
//! base-model identity, training settings, metrics) and each tensor's name and shape.
//! Loading checks magic, version, lengths, checksum, shapes and finiteness of the
//! weights, and refuses features of another layout; saving is atomic. A figure in the
//! metrics that is unknown (no test sample with a face, no epoch run) is `null` in the
//! header and NaN once loaded: such a file loads like any other.

use std::path::Path;

use ndarray::{Array1, Array2};
use serde::{Deserialize, Serialize};

use super::{Adapter, AdapterMeta, Mlp, Normalizer};
use crate::error::{Error, Result};
use crate::util::hash::fnv1a;
use crate::face::features::{FEATURE_LEN, FEATURE_VERSION};

const MAGIC: &[u8; 8] = b"BYOCADPT";
pub const FORMAT_VERSION: u32 = 1;
/// Files whose MediaPipe prior reaches outputs through terms (`AdapterMeta::prior_terms`):
/// a build that reads only version 1 would ignore them and predict otherwise, so it is
/// told to update instead. Adapters without terms stay version 1.
pub const FORMAT_VERSION_PRIOR_TERMS: u32 = 2;
/// Files with more than one hidden layer (`Mlp::mid`, with or without prior terms): a
/// build that reads only versions 1 and 2 would skip the layers between and, the widths
/// being equal, predict nonsense without a word, so it is told to update instead.
pub const FORMAT_VERSION_DEEP: u32 = 3;

#[derive(Serialize, Deserialize)]
struct Header {
    meta: AdapterMeta,
    activation: super::Activation,
    clamp: bool,
    normalization: super::NormalizationKind,
    pose_scale: f32,
    tensors: Vec<(String, Vec<usize>)>,
}

pub fn to_bytes(a: &Adapter) -> Vec<u8> {
    let mut tensors: Vec<(String, Vec<usize>, Vec<f32>)> = vec![
        ("norm.mean".into(), vec![a.normalizer.mean.len()], a.normalizer.mean.to_vec()),
        ("norm.scale".into(), vec![a.normalizer.scale.len()], a.normalizer.scale.to_vec()),
    ];
    if let Some(p) = &a.normalizer.projection {
        tensors.push(("norm.projection".into(), p.shape().to_vec(), p.iter().copied().collect()));
    }
    let m = &a.mlp;
    tensors.push(("w1".into(), m.w1.shape().to_vec(), m.w1.iter().copied().collect()));
    tensors.push(("b1".into(), vec![m.b1.len()], m.b1.to_vec()));
    for (i, l) in m.mid.iter().enumerate() {
        tensors.push((format!("mid{i}.w"), l.w.shape().to_vec(), l.w.iter().copied().collect()));
        tensors.push((format!("mid{i}.b"), vec![l.b.len()], l.b.to_vec()));
    }
    tensors.push(("w2".into(), m.w2.shape().to_vec(), m.w2.iter().copied().collect()));
    tensors.push(("b2".into(), vec![m.b2.len()], m.b2.to_vec()));
    let header = Header {
        meta: a.meta.clone(),
        activation: m.activation,
        clamp: m.clamp,
        normalization: a.normalizer.kind,
        pose_scale: a.normalizer.pose_scale,
        tensors: tensors.iter().map(|(n, s, _)| (n.clone(), s.clone())).collect(),
    };
    let json = serde_json::to_vec(&header).expect("header serialises");
    let mut out = Vec::new();
    out.extend_from_slice(MAGIC);
    let version = if !m.mid.is_empty() {
        FORMAT_VERSION_DEEP
    } else if a.meta.prior_terms.is_some() {
        FORMAT_VERSION_PRIOR_TERMS
    } else {
        FORMAT_VERSION
    };
    out.extend_from_slice(&version.to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(&json);
    for (_, _, v) in &tensors {
        for x in v {
            out.extend_from_slice(&x.to_le_bytes());
        }
    }
    let sum = fnv1a(&out);
    out.extend_from_slice(&sum.to_le_bytes());
    out
}

pub fn from_bytes(b: &[u8], name: &str) -> Result<Adapter> {
    let err = |m: String| Error::format(format!("adapter {name}"), m);
    if b.len() < 24 || &b[..8] != MAGIC {
        return Err(err("not a BYOC adapter file".into()));
    }
    let version = u32::from_le_bytes(b[8..12].try_into().expect("4 bytes"));
    if !(FORMAT_VERSION..=FORMAT_VERSION_DEEP).contains(&version) {
        return Err(err(format!("file format version {version}, this build reads {FORMAT_VERSION} to {FORMAT_VERSION_DEEP}: a newer build wrote it")));
    }
    let body = &b[..b.len() - 8];
    let sum = u64::from_le_bytes(b[b.len() - 8..].try_into().expect("8 bytes"));
    if fnv1a(body) != sum {
        return Err(err("checksum mismatch: the file is truncated or corrupt".into()));
    }
    let hlen = u32::from_le_bytes(b[12..16].try_into().expect("4 bytes")) as usize;
    if 16 + hlen > body.len() {
        return Err(err("header runs past the end of the file".into()));
    }
    let header: Header = serde_json::from_slice(&body[16..16 + hlen]).map_err(|e| err(format!("header: {e}")))?;
    let mut data = &body[16 + hlen..];
    let mut take = |shape: &[usize]| -> Result<Vec<f32>> {
        let n: usize = shape.iter().product();
        if data.len() < n * 4 {
            return Err(err("tensor data is shorter than the header says".into()));
        }
        let v: Vec<f32> = data[..n * 4].chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect();
        data = &data[n * 4..];
        if v.iter().any(|x| !x.is_finite()) {
            return Err(err("weights contain NaN or infinity".into()));
        }
        Ok(v)
    };
    let mut t = std::collections::HashMap::new();
    for (n, shape) in &header.tensors {
        t.insert(n.clone(), (shape.clone(), take(shape)?));
    }
    if !data.is_empty() {
        return Err(err("trailing bytes after the tensors".into()));
    }
    let get1 = |n: &str| -> Result<Array1<f32>> {
        let (s, v) = t.get(n).ok_or_else(|| err(format!("missing tensor {n}")))?;
        if s.len() != 1 {
            return Err(err(format!("{n} must be a vector")));
        }
        Ok(Array1::from(v.clone()))
    };
    let get2 = |n: &str| -> Result<Array2<f32>> {
        let (s, v) = t.get(n).ok_or_else(|| err(format!("missing tensor {n}")))?;
        if s.len() != 2 {
            return Err(err(format!("{n} must be a matrix")));
        }
        Array2::from_shape_vec((s[0], s[1]), v.clone()).map_err(|e| err(e.to_string()))
    };
    let meta = header.meta;
    if meta.feature_version != FEATURE_VERSION || meta.feature_len != FEATURE_LEN {
        return Err(err(format!(
            "trained on expression features v{} ({} values); this build computes v{FEATURE_VERSION} ({FEATURE_LEN}): retrain the adapter",
            meta.feature_version, meta.feature_len
        )));
    }
    let projection = if t.contains_key("norm.projection") { Some(get2("norm.projection")?) } else { None };
    if !header.pose_scale.is_finite() {
        return Err(err("pose scale is not a number".into()));
    }
    let normalizer = Normalizer { kind: header.normalization, mean: get1("norm.mean")?, projection, scale: get1("norm.scale")?, pose_scale: header.pose_scale, active: Vec::new() };
    let layers = (0..).take_while(|i| t.contains_key(&format!("mid{i}.w"))).count();
    if layers + 1 > super::train::MAX_HIDDEN_LAYERS {
        return Err(err(format!("{} hidden layers, at most {} are read", layers + 1, super::train::MAX_HIDDEN_LAYERS)));
    }
    let mid = (0..layers).map(|i| Ok(super::Dense { w: get2(&format!("mid{i}.w"))?, b: get1(&format!("mid{i}.b"))? })).collect::<Result<Vec<_>>>()?;
    let mlp = Mlp { w1: get2("w1")?, b1: get1("b1")?, mid, w2: get2("w2")?, b2: get1("b2")?, activation: header.activation, clamp: header.clamp };
    // shapes must chain: features -> normalised -> hidden (-> hidden ...) -> outputs
    let k = normalizer.output_len();
    let width = mlp.w1.ncols();
    let mid_ok = mlp.mid.iter().all(|l| l.w.nrows() == width && l.w.ncols() == width && l.b.len() == width);
    let ok = normalizer.mean.len() == FEATURE_LEN
        && normalizer.projection.as_ref().is_none_or(|p| p.nrows() == FEATURE_LEN)
        && (normalizer.projection.is_some() || normalizer.scale.len() == FEATURE_LEN)
        && mlp.w1.nrows() == k
        && mlp.b1.len() == width
        && mid_ok
        && mlp.w2.nrows() == width
        && mlp.b2.len() == mlp.w2.ncols()
        && mlp.b2.len() == meta.topology.len()
        && !meta.topology.is_empty();
    if !ok {
        return Err(err("tensor shapes do not fit together or do not match the topology".into()));
    }
    let prior_ok = |a: f32| (0.0..=1.0).contains(&a);
    if !prior_ok(meta.training.mediapipe_prior)
        || !(meta.prior_weights.is_empty() || meta.prior_weights.len() == meta.topology.len())
        || !meta.prior_weights.iter().all(|&a| prior_ok(a))
    {
        return Err(err("MediaPipe prior weights out of [0, 1] or not one per blendshape".into()));
    }
    if !meta.prior_terms.as_deref().is_none_or(|t| super::valid_prior_terms(t, meta.topology.len())) {
        return Err(err("MediaPipe prior terms are not one list per blendshape of scores that exist, with coefficients in [0, 4]".into()));
    }
    if (version == FORMAT_VERSION_DEEP) != !mlp.mid.is_empty() {
        return Err(err(format!("format version {version} with {} hidden layers", mlp.hidden_layers())));
    }
    if version != FORMAT_VERSION_DEEP && (version == FORMAT_VERSION_PRIOR_TERMS) != meta.prior_terms.is_some() {
        return Err(err(format!("format version {version} with{} prior terms", if meta.prior_terms.is_some() { "" } else { "out" })));
    }
    if meta.training.hidden_layers != mlp.hidden_layers() {
        return Err(err(format!("the header says {} hidden layers, the tensors hold {}", meta.training.hidden_layers, mlp.hidden_layers())));
    }
    let prior_map = super::prior_map(&meta.topology, meta.prior_terms.as_deref());
    Ok(Adapter { meta, normalizer: normalizer.with_active(), mlp, prior_map })
}

pub fn save(a: &Adapter, path: &Path) -> Result<()> {
    crate::util::fsutil::write_atomic(path, &to_bytes(a))
}

pub fn load(path: &Path) -> Result<Adapter> {
    let b = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    from_bytes(&b, &path.display().to_string())
}
