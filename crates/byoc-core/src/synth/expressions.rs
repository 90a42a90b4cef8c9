//! Real expressions move many blendshapes at once, in structured ways: a smile raises the
//! cheeks and narrows the eyes, speech opens the jaw with the lips, both sides mostly move
//! together. This module holds that structure for ARKit-named channels as "expression
//! atoms" (a facial action and the channels it moves, with typical weights), written from
//! the ARKit set's own definitions and facial anatomy (which muscles act together), and
//! samples coefficient vectors as random mixes of atoms over a dense low-level base.
//!
//! Channels are matched by `binding::normalize`, so `eyeBlinkLeft`, `EyeBlink_L` and
//! `blendShape1.eyeBlinkLeft` are the same. With `expressions-by-motion`, a character whose
//! blendshapes mostly carry other names (VRoid's `Fcl_MTH_A`, a VRM preset, an artist's own)
//! gets the same structure through its mesh when that is known ([`CompiledAtoms::through_motions`]):
//! each expression is drawn in ARKit's channels, on a reference face, and each channel read
//! as the character's blendshapes by what they do to the face (`synth::retarget`). Without the
//! mesh, channels of other names get none of the atoms and only the sparse part
//! (`Sampler::Expressions` mixes in the sparse sampler for them).

use crate::anim::binding::normalize;
use crate::synth::motions::Motions;
use crate::synth::retarget::Retarget;
use crate::util::rng::Rng;

/// Names may carry the atoms when they cover at least this share of the channels; below
/// it, and with the mesh known, the atoms are read through the mesh instead.
const NAMED_ENOUGH: f32 = 0.5;

/// (atom, [(channel, weight at full intensity)]). `*` stands for both sides: `eyeBlink*`
/// is eyeBlinkLeft and eyeBlinkRight, moved together with a little asymmetry.
const ATOMS: &[(&str, &[(&str, f32)])] = &[
    ("smile", &[("mouthSmile*", 1.0), ("cheekSquint*", 0.5), ("eyeSquint*", 0.3), ("mouthDimple*", 0.2), ("mouthUpperUp*", 0.1)]),
    ("jaw open", &[("jawOpen", 1.0), ("mouthLowerDown*", 0.35), ("mouthUpperUp*", 0.15), ("mouthStretch*", 0.1)]),
    ("viseme aa", &[("jawOpen", 0.6), ("mouthLowerDown*", 0.3), ("mouthStretch*", 0.2)]),
    ("viseme oh", &[("jawOpen", 0.35), ("mouthFunnel", 0.8), ("mouthPucker", 0.3)]),
    ("viseme uu", &[("mouthPucker", 0.9), ("mouthFunnel", 0.35), ("jawOpen", 0.1)]),
    ("viseme ee", &[("mouthStretch*", 0.55), ("jawOpen", 0.2), ("mouthSmile*", 0.2), ("mouthUpperUp*", 0.2)]),
    ("viseme mbp", &[("mouthClose", 0.4), ("mouthPress*", 0.6), ("mouthRollLower", 0.3), ("mouthRollUpper", 0.25)]),
    ("viseme fv", &[("mouthRollLower", 0.7), ("mouthUpperUp*", 0.3), ("jawOpen", 0.1)]),
    ("blink", &[("eyeBlink*", 1.0)]),
    ("surprise", &[("browInnerUp", 0.9), ("browOuterUp*", 0.8), ("eyeWide*", 0.8), ("jawOpen", 0.3)]),
    ("brows up", &[("browInnerUp", 0.7), ("browOuterUp*", 0.6)]),
    ("worry", &[("browInnerUp", 0.8), ("browDown*", 0.15), ("mouthStretch*", 0.2)]),
    ("anger", &[("browDown*", 0.9), ("noseSneer*", 0.45), ("eyeSquint*", 0.4), ("mouthPress*", 0.3), ("mouthFrown*", 0.2)]),
    ("sadness", &[("browInnerUp", 0.6), ("mouthFrown*", 0.8), ("mouthShrugLower", 0.4), ("mouthPress*", 0.15)]),
    ("disgust", &[("noseSneer*", 0.9), ("mouthUpperUp*", 0.7), ("browDown*", 0.4), ("cheekSquint*", 0.3)]),
    ("squint", &[("eyeSquint*", 0.8), ("cheekSquint*", 0.3)]),
    ("look left", &[("eyeLookOutLeft", 0.8), ("eyeLookInRight", 0.8)]),
    ("look right", &[("eyeLookOutRight", 0.8), ("eyeLookInLeft", 0.8)]),
    ("look up", &[("eyeLookUp*", 0.8), ("browOuterUp*", 0.1)]),
    ("look down", &[("eyeLookDown*", 0.8), ("eyeBlink*", 0.25)]),
    ("puff", &[("cheekPuff", 0.9), ("mouthClose", 0.3)]),
    ("mouth left", &[("mouthLeft", 0.8), ("jawLeft", 0.25)]),
    ("mouth right", &[("mouthRight", 0.8), ("jawRight", 0.25)]),
    ("jaw forward", &[("jawForward", 0.7), ("mouthClose", 0.2)]),
    ("lip roll", &[("mouthRollLower", 0.8), ("mouthRollUpper", 0.6), ("mouthPress*", 0.2)]),
    ("shrug", &[("mouthShrugLower", 0.8), ("mouthShrugUpper", 0.5), ("mouthFrown*", 0.3)]),
    ("tongue", &[("tongueOut", 0.8), ("jawOpen", 0.45)]),
];

/// Atoms resolved against one topology: per atom, (left, right) channel indices and weight
/// (left == right for unpaired channels).
#[derive(Clone, Debug, Default)]
pub struct CompiledAtoms {
    atoms: Vec<Vec<(usize, usize, f32)>>,
    /// Channels that no atom moves.
    pub uncovered: Vec<usize>,
    /// For a topology of other names: ARKit's atoms, and the map that reads an expression
    /// of them as this topology's weights. `atoms` is then empty.
    through: Option<std::sync::Arc<Through>>,
}

#[derive(Debug)]
struct Through {
    arkit: CompiledAtoms,
    /// Per ARKit channel, the character's weights that make it alone (`Retarget::map` of
    /// that channel at full weight). An expression is their sum: fitting a whole expression
    /// at once piles several of a character's whole-face presets on at full weight (VRoid's
    /// angry, joyful and open mouths together for one open jaw), which no artist would pose
    /// and which tears such a mesh apart.
    columns: Vec<Vec<f32>>,
}

impl CompiledAtoms {
    pub fn compile(names: &[String]) -> CompiledAtoms {
        let norm: Vec<String> = names.iter().map(|n| normalize(n)).collect();
        let find = |name: &str| norm.iter().position(|n| *n == normalize(name));
        let mut covered = vec![false; names.len()];
        let mut atoms = Vec::new();
        for (_, parts) in ATOMS {
            let mut a = Vec::new();
            for &(ch, w) in parts.iter() {
                let pair = match ch.strip_suffix('*') {
                    Some(stem) => (find(&format!("{stem}Left")), find(&format!("{stem}Right"))),
                    None => (find(ch), find(ch)),
                };
                let (l, r) = match pair {
                    (Some(l), Some(r)) => (l, r),
                    (Some(x), None) | (None, Some(x)) => (x, x),
                    (None, None) => continue,
                };
                covered[l] = true;
                covered[r] = true;
                a.push((l, r, w));
            }
            if !a.is_empty() {
                atoms.push(a);
            }
        }
        let uncovered = (0..names.len()).filter(|&i| !covered[i]).collect();
        CompiledAtoms { atoms, uncovered, through: None }
    }

    /// The atoms of a character whose blendshapes do `motions` (measured on its mesh):
    /// by name when the names cover enough of its channels, else ARKit's atoms read through
    /// what its blendshapes do to the face. Channels no ARKit shape is made of stay
    /// uncovered.
    pub fn through_motions(names: &[String], motions: &Motions) -> CompiledAtoms {
        let named = CompiledAtoms::compile(names);
        let covered = names.len() - named.uncovered.len();
        if covered as f32 >= NAMED_ENOUGH * names.len() as f32 || motions.shapes.len() != names.len() {
            return named;
        }
        let Some((arkit_names, reference)) = crate::synth::character::shapes::arkit_reference_motions() else {
            return named;
        };
        let map = Retarget::between(reference, motions);
        let picked = map.picked();
        if !picked.iter().any(|&p| p) {
            return named;
        }
        let uncovered = (0..names.len()).filter(|&i| !picked[i]).collect();
        let columns = (0..map.sources())
            .map(|f| {
                let mut y = vec![0.0; map.sources()];
                y[f] = 1.0;
                map.map(&y)
            })
            .collect();
        CompiledAtoms { atoms: Vec::new(), uncovered, through: Some(std::sync::Arc::new(Through { arkit: CompiledAtoms::compile(arkit_names), columns })) }
    }

    /// How many atoms this topology has any channel of.
    pub fn len(&self) -> usize {
        self.through.as_ref().map_or(self.atoms.len(), |t| t.arkit.len())
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Whether the atoms reach this topology through its mesh rather than its names.
    pub fn is_through_motions(&self) -> bool {
        self.through.is_some()
    }

    /// One expression: 1-4 atoms at random intensities, both sides mostly together (one
    /// in eight one-sided: a wink, a half smile), over a dense base where each channel is
    /// slightly active with probability `dense` (real faces at rest are rarely all zeros).
    pub fn sample(&self, out: &mut [f32], dense: f32, rng: &mut Rng) {
        if let Some(t) = &self.through {
            let mut y = vec![0.0; t.columns.len()];
            t.arkit.sample(&mut y, dense, rng);
            out.iter_mut().for_each(|o| *o = 0.0);
            for (yf, column) in y.iter().zip(&t.columns).filter(|(yf, _)| **yf > 0.0) {
                for (o, w) in out.iter_mut().zip(column) {
                    *o += yf * w;
                }
            }
            out.iter_mut().for_each(|o| *o = o.clamp(0.0, 1.0));
            return;
        }
        for v in out.iter_mut() {
            if rng.f32() < dense {
                *v = rng.range(0.0, 0.15);
            }
        }
        if self.atoms.is_empty() {
            return;
        }
        let k = 1 + (rng.f32() * rng.f32() * 4.0) as usize; // mostly 1-2 atoms, sometimes 3-4
        for _ in 0..k {
            let atom = &self.atoms[rng.below(self.atoms.len())];
            let intensity = rng.range(0.15, 1.0).sqrt();
            let one_sided = rng.f32() < 0.125;
            let tilt = rng.range(-0.2, 0.2);
            let (left_gain, right_gain) = if one_sided {
                if rng.f32() < 0.5 { (1.0, rng.range(0.0, 0.3)) } else { (rng.range(0.0, 0.3), 1.0) }
            } else {
                (1.0 + tilt, 1.0 - tilt)
            };
            for &(l, r, w) in atom {
                // per channel a little variation of the atom's recipe
                let wv = w * intensity * rng.range(0.8, 1.2);
                if l == r {
                    out[l] += wv;
                } else {
                    out[l] += wv * left_gain;
                    out[r] += wv * right_gain;
                }
            }
        }
        for v in out.iter_mut() {
            *v = v.clamp(0.0, 1.0);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn arkit() -> Vec<String> {
        crate::face::blendshapes::NAMES[1..].iter().map(|s| s.to_string()).chain(["tongueOut".to_string()]).collect()
    }

    #[test]
    fn every_arkit_channel_is_covered() {
        let a = CompiledAtoms::compile(&arkit());
        assert_eq!(a.len(), ATOMS.len());
        let names = arkit();
        let uncovered: Vec<&String> = a.uncovered.iter().map(|&i| &names[i]).collect();
        assert!(uncovered.is_empty(), "no atom moves {uncovered:?}");
    }

    #[test]
    fn names_match_across_spellings_and_foreign_names_are_uncovered() {
        let names: Vec<String> = ["EyeBlink_L", "eye_blink_R", "Face.jawOpen", "HideHair"].iter().map(|s| s.to_string()).collect();
        let a = CompiledAtoms::compile(&names);
        assert_eq!(a.uncovered, vec![3]);
    }

    #[test]
    fn a_topology_of_other_names_gets_the_atoms_through_its_mesh() {
        // ARKit's shapes under names that say nothing, in another order: read through what
        // they do to the face, they should co-activate as the named set does
        let (arkit_names, reference) = crate::synth::character::shapes::arkit_reference_motions().expect("the built-in ARKit set is measured on the reference face");
        let k = arkit_names.len();
        let order: Vec<usize> = (0..k).map(|i| (i * 17 + 5) % k).collect();
        let names: Vec<String> = (0..k).map(|i| format!("shape{i:02}")).collect();
        let motions = Motions { shapes: order.iter().map(|&a| reference.shapes[a].clone()).collect() };
        let at = |n: &str| order.iter().position(|&a| arkit_names[a] == n).unwrap();
        let named = CompiledAtoms::compile(&names);
        assert!(named.is_empty() && !named.is_through_motions());
        let a = CompiledAtoms::through_motions(&names, &motions);
        assert!(a.is_through_motions() && a.len() == ATOMS.len());
        assert!(a.uncovered.len() < k / 4, "{} of {k} channels no ARKit shape is made of", a.uncovered.len());
        let (bl, br, sl, cs) = (at("eyeBlinkLeft"), at("eyeBlinkRight"), at("mouthSmileLeft"), at("cheekSquintLeft"));
        let mut rng = Rng::new(11);
        let n = 2000;
        let (mut active, mut blinks, mut both, mut smiles, mut with_cheek) = (0usize, 0, 0, 0, 0);
        for _ in 0..n {
            let mut v = vec![0.0f32; k];
            a.sample(&mut v, 0.3, &mut rng);
            assert!(v.iter().all(|x| (0.0..=1.0).contains(x)));
            active += v.iter().filter(|x| **x >= 0.1).count();
            if v[bl] >= 0.5 {
                blinks += 1;
                both += (v[br] >= 0.3) as usize;
            }
            if v[sl] >= 0.3 {
                smiles += 1;
                with_cheek += (v[cs] >= 0.1) as usize;
            }
        }
        let per = active as f64 / n as f64;
        assert!((3.0..20.0).contains(&per), "{per} channels >= 0.1 per sample");
        assert!(blinks > 50 && both * 10 > blinks * 7, "both eyes close together: {both}/{blinks}");
        assert!(smiles > 50 && with_cheek * 10 > smiles * 6, "a smile raises the cheek: {with_cheek}/{smiles}");
        // names that cover the channels keep them: the mesh is not needed
        let arkit_order: Vec<String> = order.iter().map(|&a| arkit_names[a].clone()).collect();
        assert!(!CompiledAtoms::through_motions(&arkit_order, &motions).is_through_motions());
    }

    #[test]
    fn samples_are_dense_correlated_and_mostly_symmetric() {
        let names = arkit();
        let a = CompiledAtoms::compile(&names);
        let idx = |n: &str| names.iter().position(|x| x == n).unwrap();
        let (sl, sr, cs) = (idx("mouthSmileLeft"), idx("mouthSmileRight"), idx("cheekSquintLeft"));
        let mut rng = Rng::new(3);
        let n = 4000;
        let mut active = 0usize;
        let (mut both, mut one) = (0, 0);
        let mut smile_with_cheek = 0;
        let mut smiles = 0;
        for _ in 0..n {
            let mut v = vec![0.0f32; names.len()];
            a.sample(&mut v, 0.3, &mut rng);
            assert!(v.iter().all(|x| (0.0..=1.0).contains(x)));
            active += v.iter().filter(|x| **x >= 0.1).count();
            if v[sl] >= 0.3 || v[sr] >= 0.3 {
                if v[sl] >= 0.15 && v[sr] >= 0.15 { both += 1 } else { one += 1 }
            }
            if v[sl] >= 0.3 {
                smiles += 1;
                smile_with_cheek += (v[cs] >= 0.1) as usize;
            }
        }
        let per = active as f64 / n as f64;
        assert!((3.0..20.0).contains(&per), "{per} channels >= 0.1 per sample");
        assert!(both > 4 * one, "left/right together {both}, one-sided {one}");
        assert!(smile_with_cheek * 10 > smiles * 7, "a smile raises the cheek: {smile_with_cheek}/{smiles}");
    }
}
