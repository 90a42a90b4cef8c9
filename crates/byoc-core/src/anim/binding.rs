//! Binding an adapter's blendshape names to a mesh's: exact first, then by normalised
//! name (case and separators ignored, common exporter prefixes stripped, left/right
//! spelled one way), then fuzzy above a threshold. Every mesh blendshape binds to at most
//! one adapter output; one output may drive many mesh blendshapes (face, teeth, lashes).

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// Prefixes that exporters put before blendshape names (compared after lower-casing).
/// A dotted path (`blendShape1.`, `Face.`, `Teeth.`) is dropped before these.
const PREFIXES: &[&str] = &["bs_", "blendshape_", "blend_", "shape_"];

/// Default fuzzy threshold: normalised Damerau-Levenshtein (optimal string alignment)
/// similarity in [0, 1].
pub const FUZZY_THRESHOLD: f32 = 0.8;

/// The most names on either side of a binding.
pub const MAX_NAMES: usize = 1024;
/// The longest name a binding accepts, in bytes (UTF-8).
pub const MAX_NAME_BYTES: usize = 256;
/// Names longer than this once normalised (in characters) bind exactly or by normalised
/// name only, never fuzzily: a fuzzy comparison is then 64 steps of a few word
/// operations, and a whole binding at most MAX_NAMES² x 64 of them (under a second).
pub const MAX_FUZZY_CHARS: usize = 64;
/// The largest magnitude of a binding's weight scale and of an override's multiplier,
/// offset, min and max: weights then stay within ±MAX_MAGNITUDE² (1e12), finite in f32.
pub const MAX_MAGNITUDE: f32 = 1e6;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[repr(u32)]
pub enum MatchKind {
    Exact = 0,
    Normalized = 1,
    Fuzzy = 2,
}

/// How one mesh blendshape is driven: `weight = clamp(coefficient * multiplier + offset,
/// min, max) * scale`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BindingEntry {
    pub mesh_index: usize,
    pub adapter_index: usize,
    pub kind: MatchKind,
    pub similarity: f32,
    pub multiplier: f32,
    pub offset: f32,
    pub min: f32,
    pub max: f32,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Binding {
    pub adapter_names: Vec<String>,
    pub mesh_names: Vec<String>,
    /// Mesh weight for coefficient 1 (Unity's SkinnedMeshRenderer uses 100).
    pub scale: f32,
    pub entries: Vec<BindingEntry>,
}

/// Lower-case, drop any `path.` a DCC tool put before the name, strip a known prefix,
/// keep letters and digits, and spell left/right as l/r.
pub fn normalize(name: &str) -> String {
    let lower = name.trim().to_lowercase();
    let mut s = lower.rsplit('.').next().unwrap_or_default().to_string();
    loop {
        let before = s.len();
        for p in PREFIXES {
            if let Some(rest) = s.strip_prefix(p) {
                s = rest.to_string();
            }
        }
        if s.len() == before {
            break;
        }
    }
    let mut out: String = s.chars().filter(|c| c.is_alphanumeric()).collect();
    for (long, short) in [("left", "l"), ("right", "r")] {
        out = out.replace(long, short);
    }
    out
}

/// A name prepared for bit-parallel comparison: for each character, the positions
/// where it occurs as bits (names of at most 64 characters).
struct Pattern {
    len: usize,
    ascii: [u64; 128],
    other: Vec<(char, u64)>,
}

impl Pattern {
    fn new(a: &[char]) -> Pattern {
        debug_assert!(a.len() <= 64);
        let mut p = Pattern { len: a.len(), ascii: [0; 128], other: Vec::new() };
        for (i, &c) in a.iter().enumerate() {
            let bit = 1u64 << i;
            if (c as u32) < 128 {
                p.ascii[c as usize] |= bit;
            } else if let Some(e) = p.other.iter_mut().find(|e| e.0 == c) {
                e.1 |= bit;
            } else {
                p.other.push((c, bit));
            }
        }
        p
    }

    fn positions(&self, c: char) -> u64 {
        if (c as u32) < 128 { self.ascii[c as usize] } else { self.other.iter().find(|e| e.0 == c).map_or(0, |e| e.1) }
    }
}

/// The optimal-string-alignment distance (insertions, deletions, substitutions and
/// transpositions of neighbours) of a pattern and a text: Myers' bit-vector algorithm with
/// Hyyrö's transposition term, one step of a few word operations per text character
/// (counted in `steps`), so O(len) per pair of names rather than O(len²).
fn osa_distance(p: &Pattern, text: &[char], steps: &mut u64) -> usize {
    let m = p.len;
    if m == 0 {
        return text.len();
    }
    let top = 1u64 << (m - 1);
    let (mut vp, mut vn) = (u64::MAX >> (64 - m), 0u64);
    let (mut d0_prev, mut pm_prev) = (0u64, 0u64);
    let mut score = m;
    for &c in text {
        let pm = p.positions(c);
        let tr = ((!d0_prev & pm) << 1) & pm_prev;
        let x = pm | vn;
        let d0 = ((vp & x).wrapping_add(vp) ^ vp) | x | tr;
        let hp = vn | !(d0 | vp);
        let hn = vp & d0;
        if hp & top != 0 {
            score += 1;
        } else if hn & top != 0 {
            score -= 1;
        }
        let hp = (hp << 1) | 1;
        let hn = hn << 1;
        vp = hn | !(d0 | hp);
        vn = hp & d0;
        d0_prev = d0;
        pm_prev = pm;
    }
    *steps += text.len() as u64;
    score
}

/// Normalised similarity of two names at distance `d`: 1 - d / the longer length.
fn similarity(d: usize, longest: usize) -> f32 {
    if longest == 0 { 1.0 } else { (1.0 - d as f64 / longest as f64) as f32 }
}

/// The best fuzzy match of `m` among `candidates` at or above `threshold` (the last of
/// equally good ones), with its similarity. Candidates longer than [`MAX_FUZZY_CHARS`]
/// are None.
fn best_fuzzy(m: &[char], candidates: &[Option<Pattern>], threshold: f32, steps: &mut u64) -> Option<(usize, f32)> {
    let mut best: Option<(usize, f32)> = None;
    for (ai, a) in candidates.iter().enumerate() {
        let Some(a) = a else { continue };
        let longest = a.len.max(m.len());
        // the length difference alone is that many edits
        if similarity(a.len.abs_diff(m.len()), longest) < threshold {
            continue;
        }
        let s = similarity(osa_distance(a, m, steps), longest);
        if s >= threshold && best.is_none_or(|(_, b)| s >= b) {
            best = Some((ai, s));
        }
    }
    best
}

fn check_names(names: &[String], side: &str) -> Result<()> {
    if names.len() > MAX_NAMES {
        return Err(Error::invalid(format!("{} {side} names: a binding takes at most {MAX_NAMES}", names.len())));
    }
    if let Some(n) = names.iter().find(|n| n.len() > MAX_NAME_BYTES) {
        return Err(Error::invalid(format!("a {side} name of {} bytes ({}...): at most {MAX_NAME_BYTES} bytes", n.len(), n.chars().take(16).collect::<String>())));
    }
    Ok(())
}

impl Binding {
    /// Binds names of at most [`MAX_NAME_BYTES`] each, at most [`MAX_NAMES`] per side.
    pub fn new(adapter_names: &[String], mesh_names: &[String], scale: f32, threshold: f32) -> Result<Binding> {
        Binding::new_counted(adapter_names, mesh_names, scale, threshold).map(|(b, _)| b)
    }

    /// [`Binding::new`], and the steps its fuzzy comparisons took.
    fn new_counted(adapter_names: &[String], mesh_names: &[String], scale: f32, threshold: f32) -> Result<(Binding, u64)> {
        if adapter_names.is_empty() {
            return Err(Error::invalid("binding needs at least one adapter blendshape name"));
        }
        if !(scale.is_finite() && scale > 0.0 && scale <= MAX_MAGNITUDE) {
            return Err(Error::invalid(format!("weight scale must be a positive number of at most {MAX_MAGNITUDE}, got {scale}")));
        }
        if !(threshold.is_finite() && (0.0..=1.0).contains(&threshold)) {
            return Err(Error::invalid(format!("fuzzy threshold must be in [0, 1], got {threshold}")));
        }
        check_names(adapter_names, "source")?;
        check_names(mesh_names, "mesh")?;
        // exact and normalised names by lookup (the first of equal names wins)
        let mut exact = std::collections::HashMap::new();
        for (i, a) in adapter_names.iter().enumerate() {
            exact.entry(a.as_str()).or_insert(i);
        }
        let normalized: Vec<String> = adapter_names.iter().map(|n| normalize(n)).collect();
        let mut by_normalized = std::collections::HashMap::new();
        for (i, a) in normalized.iter().enumerate() {
            by_normalized.entry(a.as_str()).or_insert(i);
        }
        let patterns: Vec<Option<Pattern>> = normalized
            .iter()
            .map(|a| {
                let c: Vec<char> = a.chars().collect();
                (c.len() <= MAX_FUZZY_CHARS).then(|| Pattern::new(&c))
            })
            .collect();
        let mut steps = 0u64;
        let mut entries = Vec::new();
        for (mi, mesh_name) in mesh_names.iter().enumerate() {
            let found = if let Some(&ai) = exact.get(mesh_name.as_str()) {
                Some((ai, MatchKind::Exact, 1.0))
            } else {
                let m = normalize(mesh_name);
                let mc: Vec<char> = m.chars().collect();
                if m.is_empty() {
                    None
                } else if let Some(&ai) = by_normalized.get(m.as_str()) {
                    Some((ai, MatchKind::Normalized, 1.0))
                } else if mc.len() > MAX_FUZZY_CHARS {
                    None
                } else {
                    best_fuzzy(&mc, &patterns, threshold, &mut steps).map(|(ai, s)| (ai, MatchKind::Fuzzy, s))
                }
            };
            if let Some((adapter_index, kind, similarity)) = found {
                entries.push(BindingEntry { mesh_index: mi, adapter_index, kind, similarity, multiplier: 1.0, offset: 0.0, min: 0.0, max: 1.0 });
            }
        }
        Ok((Binding { adapter_names: adapter_names.to_vec(), mesh_names: mesh_names.to_vec(), scale, entries }, steps))
    }

    /// Adapter outputs that drive nothing on this mesh.
    pub fn unmatched_adapter(&self) -> Vec<usize> {
        (0..self.adapter_names.len()).filter(|a| !self.entries.iter().any(|e| e.adapter_index == *a)).collect()
    }

    /// Mesh blendshapes that no adapter output drives (left as they are by `apply`).
    pub fn unmatched_mesh(&self) -> Vec<usize> {
        (0..self.mesh_names.len()).filter(|m| !self.entries.iter().any(|e| e.mesh_index == *m)).collect()
    }

    pub fn entry_for_mesh(&self, mesh_index: usize) -> Option<&BindingEntry> {
        self.entries.iter().find(|e| e.mesh_index == mesh_index)
    }

    /// Per-binding override for one mesh blendshape.
    pub fn set_override(&mut self, mesh_index: usize, multiplier: f32, offset: f32, min: f32, max: f32) -> Result<()> {
        if ![multiplier, offset, min, max].iter().all(|v| v.is_finite() && v.abs() <= MAX_MAGNITUDE) || min > max {
            return Err(Error::invalid(format!(
                "override needs numbers within ±{MAX_MAGNITUDE} and min <= max (got multiplier {multiplier}, offset {offset}, min {min}, max {max})"
            )));
        }
        let name = self.mesh_names.get(mesh_index).cloned();
        let e = self
            .entries
            .iter_mut()
            .find(|e| e.mesh_index == mesh_index)
            .ok_or_else(|| Error::invalid(format!("mesh blendshape {mesh_index} ({}) is not bound", name.unwrap_or_else(|| "out of range".into()))))?;
        e.multiplier = multiplier;
        e.offset = offset;
        e.min = min;
        e.max = max;
        Ok(())
    }

    /// Mesh weights from adapter coefficients; unbound mesh weights keep their values.
    pub fn apply(&self, coefficients: &[f32], weights: &mut [f32]) -> Result<()> {
        if coefficients.len() != self.adapter_names.len() {
            return Err(Error::invalid(format!("{} coefficients for a binding of {} adapter outputs", coefficients.len(), self.adapter_names.len())));
        }
        if weights.len() != self.mesh_names.len() {
            return Err(Error::invalid(format!("{} weights for a mesh of {} blendshapes", weights.len(), self.mesh_names.len())));
        }
        if let Some(i) = coefficients.iter().position(|c| !c.is_finite()) {
            return Err(Error::invalid(format!("coefficient {i} is not a finite number")));
        }
        // computed first, written only when all are finite (a binding deserialised from
        // elsewhere may hold values beyond the limits set_override keeps)
        let mut out = Vec::with_capacity(self.entries.len());
        for e in &self.entries {
            let v = (coefficients[e.adapter_index] as f64 * e.multiplier as f64 + e.offset as f64).max(e.min as f64).min(e.max as f64);
            let w = (v * self.scale as f64) as f32;
            if !w.is_finite() {
                return Err(Error::invalid(format!("mesh blendshape {} ({}): its weight overflows (bound {}..{}, scale {})", e.mesh_index, self.mesh_names[e.mesh_index], e.min, e.max, self.scale)));
            }
            out.push((e.mesh_index, w));
        }
        for (i, w) in out {
            weights[i] = w;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(v: &[&str]) -> Vec<String> {
        v.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn face_cap_style_l_r_suffixes_normalise_to_the_arkit_names() {
        // Face Cap and some exporters write `eyeBlink_L` for ARKit's `eyeBlinkLeft`
        let arkit: Vec<String> = crate::face::blendshapes::NAMES[1..].iter().chain(&["tongueOut"]).map(|n| normalize(n)).collect();
        for (short, long) in [("eyeBlink_L", "eyeBlinkLeft"), ("browDown_R", "browDownRight"), ("mouthSmile_L", "mouthSmileLeft"), ("eyeLookIn_R", "eyeLookInRight"), ("noseSneer_L", "noseSneerLeft")] {
            assert_eq!(normalize(short), normalize(long), "{short}");
            assert!(arkit.contains(&normalize(short)), "{short}");
        }
        // the unsided ones stay distinct from their sided neighbours
        assert_ne!(normalize("mouthLeft"), normalize("mouthSmile_L"));
        assert_ne!(normalize("jawLeft"), normalize("jawRight"));
    }

    #[test]
    fn exact_normalized_and_fuzzy_in_that_order() {
        let adapter = names(&["eyeBlinkLeft", "eyeBlinkRight", "jawOpen", "mouthSmileLeft", "tongueOut"]);
        let mesh = names(&["blendShape1.EyeBlink_L", "Face.eye_blink_right", "jawOpen", "BS_mouthSmilLeft", "Teeth.jawOpen", "hairFlip"]);
        let b = Binding::new(&adapter, &mesh, 100.0, FUZZY_THRESHOLD).unwrap();
        let kinds: Vec<_> = b.entries.iter().map(|e| (e.mesh_index, e.adapter_index, e.kind)).collect();
        assert_eq!(
            kinds,
            vec![(0, 0, MatchKind::Normalized), (1, 1, MatchKind::Normalized), (2, 2, MatchKind::Exact), (3, 3, MatchKind::Fuzzy), (4, 2, MatchKind::Normalized)]
        );
        assert_eq!(b.unmatched_adapter(), vec![4]);
        assert_eq!(b.unmatched_mesh(), vec![5]);
    }

    #[test]
    fn the_bit_parallel_distance_agrees_with_the_full_table() {
        let mut rng = crate::util::rng::Rng::new(9);
        let word = |rng: &mut crate::util::rng::Rng, n: usize| -> String {
            (0..rng.below(n)).map(|_| ['a', 'b', 'c', 'é'][rng.below(4)]).collect()
        };
        let mut steps = 0;
        for i in 0..20000 {
            let n = if i % 10 == 0 { 65 } else { 12 };
            let (a, b) = (word(&mut rng, n), word(&mut rng, n));
            let (ac, bc): (Vec<char>, Vec<char>) = (a.chars().collect(), b.chars().collect());
            assert_eq!(osa_distance(&Pattern::new(&ac), &bc, &mut steps), strsim::osa_distance(&a, &b), "{a:?} {b:?}");
        }
    }

    #[test]
    fn fuzzy_binding_work_is_bounded_by_the_limits() {
        // long names of two letters, all alike: nothing stops a comparison early
        let mut rng = crate::util::rng::Rng::new(3);
        let word = |rng: &mut crate::util::rng::Rng| -> String { (0..MAX_FUZZY_CHARS).map(|_| if rng.below(8) == 0 { 'b' } else { 'a' }).collect() };
        let source: Vec<String> = (0..300).map(|_| word(&mut rng)).collect();
        let mesh: Vec<String> = (0..300).map(|_| word(&mut rng)).collect();
        for threshold in [0.0, FUZZY_THRESHOLD] {
            let (b, steps) = Binding::new_counted(&source, &mesh, 100.0, threshold).unwrap();
            // one step per character of the mesh name per source name: linear in length
            let bound = (source.len() * mesh.len() * MAX_FUZZY_CHARS) as u64;
            assert!(steps <= bound, "{steps} steps, bound {bound}");
            assert!(b.entries.iter().all(|e| e.kind != MatchKind::Fuzzy || e.similarity >= threshold));
        }
        // names too long for fuzzy matching still bind exactly or by normalised name
        let long = "x".repeat(MAX_FUZZY_CHARS + 10);
        let (b, steps) = Binding::new_counted(&[long.clone()], &[long.to_uppercase(), format!("{long}y")], 100.0, 0.0).unwrap();
        assert_eq!(steps, 0);
        assert_eq!(b.entries.len(), 1);
        assert_eq!(b.entries[0].kind, MatchKind::Normalized);
    }

    #[test]
    fn apply_scales_clamps_and_leaves_unbound_weights() {
        let adapter = names(&["a", "b"]);
        let mesh = names(&["A", "B", "zzz"]);
        let mut b = Binding::new(&adapter, &mesh, 100.0, 0.9).unwrap();
        b.set_override(1, 2.0, 0.1, 0.0, 1.0).unwrap();
        let mut w = [0.0, 0.0, 42.0];
        b.apply(&[0.25, 0.6], &mut w).unwrap();
        assert_eq!(w, [25.0, 100.0, 42.0]);
        assert!(b.apply(&[f32::NAN, 0.0], &mut w).is_err());
        assert!(b.apply(&[0.0], &mut w).is_err());
        assert!(b.set_override(2, 1.0, 0.0, 0.0, 1.0).is_err());
        assert!(b.set_override(0, 1.0, 0.0, 1.0, 0.0).is_err());
    }
}
