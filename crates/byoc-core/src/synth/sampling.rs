//! Random blendshape coefficients for training data: samplers and rules.
//!
//! Rules file (JSON, `format_version` 1), all sections optional:
//! ```json
//! {
//!   "format_version": 1,
//!   "conflicts": [["mouthLeft", "mouthRight"]],
//!   "symmetry": [{"left": "eyeBlinkLeft", "right": "eyeBlinkRight", "tie": 0.5}],
//!   "groups": [{"names": ["eyeBlinkLeft", "eyeWideLeft"], "max_active": 1}],
//!   "ranges": {"jawOpen": [0.0, 0.8]}
//! }
//! ```
//! Applied in this order to each sample: `ranges` map an active value v in [0, 1] to
//! lo + v (hi - lo); `symmetry` copies the left value to the right with probability
//! `tie`; `groups` keep only the `max_active` largest of their names; `conflicts` zero
//! the smaller of each pair (a face cannot look left and right at once).

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::util::rng::Rng;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Sampler {
    /// Every coefficient uniform in [0, max].
    Uniform { max: f32 },
    /// Exactly `k` coefficients active, each uniform in [lo, hi].
    KHot { k: usize, lo: f32, hi: f32 },
    /// The paper code's mix in 10 equal parts: 5 uniform [0, 0.5], 2 uniform [0, 0.7],
    /// then one-hot, two-hot and three-hot with values in [0.3, 1].
    PaperMix,
    /// Layout 1's default: mostly sparse samples (each coefficient active with probability
    /// `mean_active / N`, value uniform in [0, 1]: a handful of blendshapes at once, as
    /// in real expressions, whatever the topology's size), mixed with k-hot samples
    /// (1 to 3 active, [0.2, 1]) that show each blendshape clearly on its own, and rest
    /// poses.
    Sparse { mean_active: f32 },
    /// Real-looking co-activation (`expressions`): mixes of expression atoms (smile, visemes,
    /// blink, surprise, ...) over a dense low-level base where each channel is slightly
    /// active with probability `dense`, for the channels with ARKit-like names; mixed 3:1
    /// with the sparse sampler, which also shows every channel on its own (and is all that
    /// channels of other names get). With `by_motion` (`expressions-by-motion`), a
    /// character whose names mostly say nothing (VRoid's `Fcl_*`) and whose mesh is known
    /// gets the atoms drawn in ARKit's channels and read as its blendshapes by what each
    /// does to the face (`synth::expressions`); measured, it read other faces no better
    /// than by the names (README, "Characters of other names"), so it is not the default.
    Expressions {
        dense: f32,
        #[serde(default, skip_serializing_if = "std::ops::Not::not")]
        by_motion: bool,
    },
}

impl Default for Sampler {
    /// `expressions:0.3`: on the cross-face matrix of the three ARKit sample faces it took
    /// the off-diagonal ratio to the better trivial predictor from 1.44 (sparse) to 1.27
    /// and the own-face ratio from 0.90 to 0.77 (`byoc transfer`, docs/experiments.md).
    fn default() -> Self {
        Sampler::Expressions { dense: 0.3, by_motion: false }
    }
}

impl Sampler {
    pub fn parse(s: &str) -> Result<Sampler> {
        let err = || Error::invalid(format!("sampler `{s}`: use default, paper, uniform:MAX, khot:K:LO:HI, sparse:MEAN_ACTIVE, expressions[:DENSE] or expressions-by-motion[:DENSE]"));
        let parts: Vec<&str> = s.split(':').collect();
        let f = |i: usize| parts.get(i).and_then(|v| v.parse::<f32>().ok()).ok_or_else(err);
        let s = match parts[0] {
            "default" => Sampler::default(),
            "paper" => Sampler::PaperMix,
            "uniform" => Sampler::Uniform { max: f(1)? },
            "sparse" => Sampler::Sparse { mean_active: f(1)? },
            "expressions" | "expressions-by-motion" => Sampler::Expressions { dense: if parts.len() > 1 { f(1)? } else { 0.3 }, by_motion: parts[0] == "expressions-by-motion" },
            "khot" => Sampler::KHot { k: f(1)? as usize, lo: f(2)?, hi: f(3)? },
            _ => return Err(err()),
        };
        s.validate()?;
        Ok(s)
    }

    /// Whether expressions are to be read through the character's mesh where its names do
    /// not say which shape is which (`expressions-by-motion`).
    pub fn by_motion(&self) -> bool {
        matches!(self, Sampler::Expressions { by_motion: true, .. })
    }

    fn validate(&self) -> Result<()> {
        let ok = match *self {
            Sampler::Uniform { max } => (0.0..=1.0).contains(&max),
            Sampler::KHot { k, lo, hi } => k >= 1 && (0.0..=1.0).contains(&lo) && (lo..=1.0).contains(&hi),
            Sampler::PaperMix => true,
            Sampler::Sparse { mean_active } => mean_active > 0.0 && mean_active.is_finite(),
            Sampler::Expressions { dense, .. } => (0.0..=1.0).contains(&dense),
        };
        if ok { Ok(()) } else { Err(Error::invalid(format!("sampler settings out of range: {self:?}"))) }
    }

    /// Coefficients for sample `index` of `total` for a topology with these channel names.
    pub fn sample_named(&self, names: &[String], atoms: Option<&crate::synth::expressions::CompiledAtoms>, index: usize, total: usize, rng: &mut Rng) -> Vec<f32> {
        let Sampler::Expressions { dense, .. } = *self else {
            return self.sample(names.len(), index, total, rng);
        };
        let sparse = Sampler::Sparse { mean_active: 5.0 };
        let compiled;
        let atoms = match atoms {
            Some(a) => a,
            None => {
                compiled = crate::synth::expressions::CompiledAtoms::compile(names);
                &compiled
            }
        };
        if atoms.is_empty() || rng.f32() < 0.25 {
            return sparse.sample(names.len(), index, total, rng);
        }
        let mut v = vec![0.0; names.len()];
        atoms.sample(&mut v, dense, rng);
        // channels no atom moves still appear now and then
        let p = (1.0 / names.len().max(1) as f32).min(1.0) * 2.0;
        for &i in &atoms.uncovered {
            if rng.f32() < p {
                v[i] = rng.f32();
            }
        }
        v
    }

    /// Coefficients for sample `index` of `total` (the paper mix depends on the position).
    /// Samplers that need names (`Expressions`) fall back to the sparse sampler here.
    pub fn sample(&self, n: usize, index: usize, total: usize, rng: &mut Rng) -> Vec<f32> {
        let mut v = vec![0.0; n];
        let khot = |v: &mut [f32], k: usize, lo: f32, hi: f32, rng: &mut Rng| {
            let mut idx: Vec<usize> = (0..v.len()).collect();
            rng.shuffle(&mut idx);
            for &i in idx.iter().take(k.min(v.len())) {
                v[i] = rng.range(lo, hi);
            }
        };
        match *self {
            Sampler::Uniform { max } => v.iter_mut().for_each(|x| *x = rng.range(0.0, max)),
            Sampler::KHot { k, lo, hi } => khot(&mut v, k, lo, hi, rng),
            Sampler::PaperMix => {
                let group = index * 10 / total.max(1);
                match group {
                    0..=4 => v.iter_mut().for_each(|x| *x = rng.range(0.0, 0.5)),
                    5 | 6 => v.iter_mut().for_each(|x| *x = rng.range(0.0, 0.7)),
                    7 => khot(&mut v, 1, 0.3, 1.0, rng),
                    8 => khot(&mut v, 2, 0.3, 1.0, rng),
                    _ => khot(&mut v, 3, 0.3, 1.0, rng),
                }
            }
            Sampler::Expressions { .. } => return Sampler::Sparse { mean_active: 5.0 }.sample(n, index, total, rng),
            Sampler::Sparse { mean_active } => {
                let p_active = (mean_active / n.max(1) as f32).min(1.0);
                let r = rng.f32();
                if r < 0.03 {
                    // rest pose
                } else if r < 0.30 {
                    let k = 1 + rng.below(3);
                    khot(&mut v, k, 0.2, 1.0, rng);
                } else {
                    for x in v.iter_mut() {
                        if rng.f32() < p_active {
                            *x = rng.f32();
                        }
                    }
                }
            }
        }
        v
    }
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Symmetry {
    pub left: String,
    pub right: String,
    #[serde(default = "half")]
    pub tie: f32,
}

fn half() -> f32 {
    0.5
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Group {
    pub names: Vec<String>,
    pub max_active: usize,
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Rules {
    #[serde(default = "one")]
    pub format_version: u32,
    #[serde(default)]
    pub conflicts: Vec<(String, String)>,
    #[serde(default)]
    pub symmetry: Vec<Symmetry>,
    #[serde(default)]
    pub groups: Vec<Group>,
    #[serde(default)]
    pub ranges: BTreeMap<String, (f32, f32)>,
    /// Blendshapes never activated, with why (visibility toggles, neutral presets).
    #[serde(default)]
    pub left_out: BTreeMap<String, String>,
}

fn one() -> u32 {
    1
}

/// Rules resolved against one topology (names -> indices), ready to apply.
#[derive(Clone, Debug, Default)]
pub struct CompiledRules {
    /// The expression atoms of the same topology (for `Sampler::Expressions`).
    pub atoms: crate::synth::expressions::CompiledAtoms,
    conflicts: Vec<(usize, usize)>,
    symmetry: Vec<(usize, usize, f32)>,
    groups: Vec<(Vec<usize>, usize)>,
    ranges: Vec<(usize, f32, f32)>,
    left_out: Vec<usize>,
}

impl Rules {
    pub fn load(path: &std::path::Path) -> Result<Rules> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        let r: Rules = serde_json::from_str(&text).map_err(|e| Error::format(path.display().to_string(), e.to_string()))?;
        if r.format_version != 1 {
            return Err(Error::format(path.display().to_string(), format!("format_version {} (expected 1)", r.format_version)));
        }
        Ok(r)
    }

    /// Resolves names; an unknown name is an error (a typo would silently do nothing).
    pub fn compile(&self, names: &[String]) -> Result<CompiledRules> {
        let idx = |n: &str| names.iter().position(|x| x == n).ok_or_else(|| Error::invalid(format!("rules name {n}, which the topology does not have")));
        let mut c = CompiledRules { atoms: crate::synth::expressions::CompiledAtoms::compile(names), ..Default::default() };
        for (a, b) in &self.conflicts {
            c.conflicts.push((idx(a)?, idx(b)?));
        }
        for s in &self.symmetry {
            if !(0.0..=1.0).contains(&s.tie) {
                return Err(Error::invalid(format!("symmetry tie {} outside [0, 1]", s.tie)));
            }
            c.symmetry.push((idx(&s.left)?, idx(&s.right)?, s.tie));
        }
        for g in &self.groups {
            c.groups.push((g.names.iter().map(|n| idx(n)).collect::<Result<_>>()?, g.max_active));
        }
        for n in self.left_out.keys() {
            c.left_out.push(idx(n)?);
        }
        for (n, (lo, hi)) in &self.ranges {
            if !(0.0 <= *lo && lo <= hi && *hi <= 1.0) {
                return Err(Error::invalid(format!("range of {n} must satisfy 0 <= lo <= hi <= 1")));
            }
            c.ranges.push((idx(n)?, *lo, *hi));
        }
        Ok(c)
    }
}

impl CompiledRules {
    /// Draws expressions through what the character's blendshapes do to its face
    /// (`motions`, measured on its mesh) where its names do not say which are which
    /// ([`crate::synth::expressions::CompiledAtoms::through_motions`]). Left-out shapes
    /// are never what an expression is read as making.
    pub fn read_through(&mut self, names: &[String], motions: &crate::synth::motions::Motions) {
        let mut m = motions.clone();
        for &i in &self.left_out {
            if let Some(s) = m.shapes.get_mut(i) {
                s.iter_mut().for_each(|v| *v = glam::Vec3::ZERO);
            }
        }
        self.atoms = crate::synth::expressions::CompiledAtoms::through_motions(names, &m);
    }

    pub fn apply(&self, v: &mut [f32], rng: &mut Rng) {
        for &(i, lo, hi) in &self.ranges {
            if v[i] > 0.0 {
                v[i] = lo + v[i] * (hi - lo);
            }
        }
        for &(l, r, tie) in &self.symmetry {
            if rng.f32() < tie {
                v[r] = v[l];
            }
        }
        for (names, max) in &self.groups {
            let mut active: Vec<usize> = names.iter().copied().filter(|&i| v[i] > 0.0).collect();
            if active.len() > *max {
                active.sort_by(|&a, &b| v[b].total_cmp(&v[a]));
                for &i in &active[*max..] {
                    v[i] = 0.0;
                }
            }
        }
        for &(a, b) in &self.conflicts {
            if v[a] < v[b] {
                v[a] = 0.0;
            } else {
                v[b] = 0.0;
            }
        }
        for &i in &self.left_out {
            v[i] = 0.0;
        }
    }
}

/// Why a blendshape is not an expression, judged by its name: visibility toggles
/// (`HideHairBalls`, `Fcl_HA_Hide`, a misspelt `HdieEarRings`) and neutral presets
/// (`Fcl_ALL_Neutral`, VRM's `neutral`) would teach an adapter nothing a face does.
pub fn non_expression(name: &str) -> Option<&'static str> {
    let w = words(name);
    let toggle = ["hide", "hidden", "show", "visible", "visibility", "toggle"];
    // a swapped pair of letters ("hdie") is still "hide"; other one-letter edits are not
    // ("wide" is an expression)
    let is_hide_typo = |x: &str| x.len() == 4 && strsim::osa_distance(x, "hide") == 1 && {
        let (mut a, mut b): (Vec<char>, Vec<char>) = (x.chars().collect(), "hide".chars().collect());
        a.sort_unstable();
        b.sort_unstable();
        a == b
    };
    if w.iter().any(|x| toggle.contains(&x.as_str()) || is_hide_typo(x)) {
        return Some("a visibility toggle (it hides or shows a part), not an expression");
    }
    if w.last().is_some_and(|x| x == "neutral") {
        return Some("a neutral preset: it stands for no expression");
    }
    None
}

/// Splits a blendshape name into lower-case words: camelCase, `_`, `.`, `-` and a
/// Unity-style prefix up to the last `.` all separate words.
fn words(name: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut prev_lower = false;
    for ch in name.chars() {
        if ch == '_' || ch == '.' || ch == '-' || ch == ' ' {
            if !cur.is_empty() {
                out.push(std::mem::take(&mut cur));
            }
            prev_lower = false;
            continue;
        }
        if ch.is_uppercase() && prev_lower && !cur.is_empty() {
            out.push(std::mem::take(&mut cur));
        }
        prev_lower = ch.is_lowercase() || ch.is_ascii_digit();
        cur.push(ch.to_ascii_lowercase());
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

const SIDES: [(&str, &str); 2] = [("left", "right"), ("l", "r")];
const OPPOSITES: [(&str, &str); 4] = [("up", "down"), ("in", "out"), ("left", "right"), ("l", "r")];
/// Words after which `left`/`right` is a direction of motion rather than a side.
const DIRECTED: [&str; 9] = ["mouth", "jaw", "tongue", "head", "eyes", "mth", "shift", "side", "move"];

/// Proposes rules from the names alone: symmetric pairs (`…Left`/`…Right`, `_L`/`_R`,
/// `.L`/`.R`) and conflict pairs (`mouthLeft`/`mouthRight`, `…Up…`/`…Down…` on the same side).
pub fn suggest(names: &[String]) -> Rules {
    let w: Vec<Vec<String>> = names.iter().map(|n| words(n)).collect();
    let mut r = Rules { format_version: 1, ..Default::default() };
    for n in names {
        if let Some(why) = non_expression(n) {
            r.left_out.insert(n.clone(), why.to_string());
        }
    }
    for i in 0..names.len() {
        for j in 0..names.len() {
            if i == j || w[i].len() != w[j].len() {
                continue;
            }
            let diff: Vec<usize> = (0..w[i].len()).filter(|&k| w[i][k] != w[j][k]).collect();
            if diff.len() != 1 {
                continue;
            }
            let k = diff[0];
            let (a, b) = (w[i][k].as_str(), w[j][k].as_str());
            // `mouthLeft` (a part, then the side) is a direction; `eyeBlinkLeft` a side
            let before = if k > 0 { w[i][k - 1].as_str() } else { "" };
            let is_direction = k == w[i].len() - 1 && DIRECTED.contains(&before);
            if SIDES.contains(&(a, b)) && !is_direction {
                r.symmetry.push(Symmetry { left: names[i].clone(), right: names[j].clone(), tie: 0.5 });
            } else if OPPOSITES.contains(&(a, b)) {
                r.conflicts.push((names[i].clone(), names[j].clone()));
            }
        }
    }
    r
}

/// Per name, the name its mirror image makes (itself when it has none): names that differ
/// in one word, `left`/`right` or `l`/`r`, pair up whether the word is a side
/// (`eyeBlinkLeft`) or a direction (`mouthLeft`, `jawLeft`): a mirror swaps both. A name
/// that could pair with more than one stays unpaired.
pub fn mirror_partners(names: &[String]) -> Vec<usize> {
    let w: Vec<Vec<String>> = names.iter().map(|n| words(n)).collect();
    let flips = |a: &str, b: &str| SIDES.iter().any(|&(l, r)| (a, b) == (l, r) || (a, b) == (r, l));
    let candidates = |i: usize| -> Vec<usize> {
        (0..names.len())
            .filter(|&j| j != i && w[i].len() == w[j].len())
            .filter(|&j| {
                let diff: Vec<usize> = (0..w[i].len()).filter(|&k| w[i][k] != w[j][k]).collect();
                diff.len() == 1 && flips(&w[i][diff[0]], &w[j][diff[0]])
            })
            .collect()
    };
    let all: Vec<Vec<usize>> = (0..names.len()).map(candidates).collect();
    (0..names.len()).map(|i| match all[i].as_slice() { [j] if all[*j] == [i] => *j, _ => i }).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(v: &[&str]) -> Vec<String> {
        v.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn samplers_follow_their_definitions() {
        let mut rng = Rng::new(5);
        for i in 0..200 {
            let v = Sampler::Uniform { max: 0.5 }.sample(20, i, 200, &mut rng);
            assert!(v.iter().all(|x| (0.0..=0.5).contains(x)));
            let v = Sampler::KHot { k: 3, lo: 0.3, hi: 1.0 }.sample(20, i, 200, &mut rng);
            assert_eq!(v.iter().filter(|x| **x > 0.0).count(), 3);
            assert!(v.iter().filter(|x| **x > 0.0).all(|x| (0.3..=1.0).contains(x)));
        }
        // paper mix: the first half dense in [0, 0.5], the last tenth three-hot
        let first = Sampler::PaperMix.sample(20, 0, 1000, &mut rng);
        assert!(first.iter().all(|x| *x <= 0.5) && first.iter().filter(|x| **x > 0.0).count() > 10);
        let last = Sampler::PaperMix.sample(20, 999, 1000, &mut rng);
        assert_eq!(last.iter().filter(|x| **x > 0.0).count(), 3);
        // layout 1's sampler: sparse on average
        let active: usize = (0..1000).map(|i| Sampler::Sparse { mean_active: 5.0 }.sample(40, i, 1000, &mut rng).iter().filter(|x| **x > 0.0).count()).sum();
        let mean = active as f32 / 1000.0;
        assert!(mean > 3.0 && mean < 5.5, "mean active {mean}");
        assert!(Sampler::parse("uniform:1.5").is_err());
        assert_eq!(Sampler::parse("khot:2:0.3:1").unwrap(), Sampler::KHot { k: 2, lo: 0.3, hi: 1.0 });
        assert_eq!(Sampler::parse("expressions-by-motion:0.2").unwrap(), Sampler::Expressions { dense: 0.2, by_motion: true });
        assert!(!Sampler::default().by_motion() && Sampler::parse("expressions-by-motion").unwrap().by_motion());
        // recorded only when asked for: older manifests read as before
        assert_eq!(serde_json::to_string(&Sampler::default()).unwrap(), r#"{"kind":"expressions","dense":0.3}"#);
        let old: Sampler = serde_json::from_str(r#"{"kind":"expressions","dense":0.3}"#).unwrap();
        assert_eq!(old, Sampler::default());
    }

    #[test]
    fn rules_apply_in_the_documented_order() {
        let n = names(&["a", "b", "c", "d"]);
        let rules = Rules {
            format_version: 1,
            conflicts: vec![("a".into(), "b".into())],
            symmetry: vec![Symmetry { left: "c".into(), right: "d".into(), tie: 1.0 }],
            groups: vec![Group { names: vec!["a".into(), "c".into(), "d".into()], max_active: 2 }],
            ranges: [("a".to_string(), (0.5, 1.0))].into_iter().collect(),
            ..Default::default()
        };
        let c = rules.compile(&n).unwrap();
        let mut v = vec![0.2, 0.55, 0.9, 0.1];
        c.apply(&mut v, &mut Rng::new(0));
        // range: a 0.2 -> 0.6; tie: d = c = 0.9; group keeps the two largest of a, c, d
        // (c and d), zeroing a; conflict a/b: a is 0 already, b stays
        assert_eq!(v, vec![0.0, 0.55, 0.9, 0.9]);
        assert!(Rules { conflicts: vec![("a".into(), "zz".into())], ..Default::default() }.compile(&n).is_err());
    }

    #[test]
    fn non_expressions_are_left_out_with_a_reason() {
        let n = names(&["HideHairBalls", "HdieEarRings", "Fcl_HA_Hide", "Fcl_ALL_Neutral", "neutral", "eyeBlinkLeft", "Fcl_EYE_Close", "hidden_teeth", "mouthShrugUpper", "eyeWideLeft", "browRide"]);
        let r = suggest(&n);
        let out: Vec<&str> = r.left_out.keys().map(|s| s.as_str()).collect();
        assert_eq!(out, ["Fcl_ALL_Neutral", "Fcl_HA_Hide", "HdieEarRings", "HideHairBalls", "hidden_teeth", "neutral"]);
        assert!(r.left_out["HideHairBalls"].contains("visibility"));
        let c = r.compile(&n).unwrap();
        let mut v = vec![1.0; n.len()];
        c.apply(&mut v, &mut Rng::new(1));
        assert_eq!(v.iter().filter(|x| **x == 0.0).count(), 6);
        assert_eq!((v[5], v[6], v[8], v[9], v[10]), (1.0, 1.0, 1.0, 1.0, 1.0), "wide and ride are not hide");
        // every ARKit name is an expression
        let arkit: Vec<String> = crate::face::blendshapes::NAMES[1..].iter().map(|s| s.to_string()).collect();
        assert!(suggest(&arkit).left_out.is_empty(), "{:?}", suggest(&arkit).left_out);
    }

    #[test]
    fn mirror_partners_swap_sides_and_directions_and_leave_the_rest() {
        let n = names(&["eyeBlinkLeft", "eyeBlinkRight", "mouthLeft", "mouthRight", "jawOpen", "Fcl_EYE_Close_L", "Fcl_EYE_Close_R", "brow.raise.L", "brow_raise_L", "brow.raise.R", "eyeLookInLeft", "eyeLookInRight", "cheekPuff"]);
        let p = mirror_partners(&n);
        let at = |a: &str| n.iter().position(|x| x == a).unwrap();
        assert_eq!(p[at("eyeBlinkLeft")], at("eyeBlinkRight"));
        assert_eq!(p[at("mouthRight")], at("mouthLeft"));
        assert_eq!(p[at("Fcl_EYE_Close_L")], at("Fcl_EYE_Close_R"));
        assert_eq!(p[at("eyeLookInRight")], at("eyeLookInLeft"));
        assert_eq!(p[at("jawOpen")], at("jawOpen"));
        assert_eq!(p[at("cheekPuff")], at("cheekPuff"));
        // brow.raise.R could be either of two left names: it stays itself, and so do they
        assert_eq!(p[at("brow.raise.R")], at("brow.raise.R"));
        assert_eq!(p[at("brow.raise.L")], at("brow.raise.L"));
        assert!((0..n.len()).all(|i| p[p[i]] == i), "an involution");
        let arkit: Vec<String> = crate::face::blendshapes::NAMES.iter().map(|s| s.to_string()).collect();
        let q = mirror_partners(&arkit);
        assert_eq!(q.iter().enumerate().filter(|(i, j)| i != *j).count(), 40, "MediaPipe's 52: 20 pairs, 12 names of the midline");
        assert_eq!(&q[..], &crate::face::blendshapes::mirror_channels()[..], "the same pairs as MediaPipe's scores");
    }

    #[test]
    fn suggestions_tell_sides_from_directions() {
        let n = names(&["eyeBlinkLeft", "eyeBlinkRight", "mouthLeft", "mouthRight", "jawLeft", "jawRight", "eyeLookUpLeft", "eyeLookDownLeft", "brow.raise.L", "brow.raise.R", "Fcl_EYE_Close_L", "Fcl_EYE_Close_R", "mouth.shift.L", "mouth.shift.R"]);
        let r = suggest(&n);
        let has_sym = |a: &str, b: &str| r.symmetry.iter().any(|s| s.left == a && s.right == b);
        let has_conflict = |a: &str, b: &str| r.conflicts.iter().any(|c| c.0 == a && c.1 == b);
        assert!(has_sym("eyeBlinkLeft", "eyeBlinkRight"));
        assert!(has_sym("brow.raise.L", "brow.raise.R"));
        assert!(has_sym("Fcl_EYE_Close_L", "Fcl_EYE_Close_R"));
        assert!(has_conflict("mouthLeft", "mouthRight") && has_conflict("jawLeft", "jawRight"));
        assert!(has_conflict("eyeLookUpLeft", "eyeLookDownLeft"));
        assert!(!has_sym("mouthLeft", "mouthRight"));
        assert!(has_conflict("mouth.shift.L", "mouth.shift.R"));
        assert_eq!(words("blendShape1.mouthSmileLeft"), vec!["blend", "shape1", "mouth", "smile", "left"]);
    }
}
