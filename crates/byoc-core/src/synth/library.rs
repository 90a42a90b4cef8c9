//! The face library: renders of other faces, read under ARKit names, that an adapter
//! trains on beside its own character's, so that it has seen more than one face.
//!
//! An adapter trained on one character's renders learns that face's proportions and how
//! the base model happens to read them; a real performer's face is another one. Measured
//! with `make transfer` (seven faces, 10,000 own renders each, every cell leaving its two
//! faces out of the library): other faces 1.01 → 0.94 of the better trivial predictor,
//! key r 0.68 → 0.74, own face 0.87 → 0.88 (README, "The face library").
//!
//! A library is a folder of datasets (`byoc dataset` folders), one per face, each made by
//! [`entry_spec`] with that face's ARKit blendshapes. [`load_for`] gives them to a
//! character whose every blendshape carries an ARKit name, columns in its order.

use std::path::{Path, PathBuf};

use crate::anim::binding::normalize;
use crate::error::{Error, Result};
use crate::util::hash::fnv1a;
use crate::synth::dataset::{Dataset, Spec, Split};
use crate::synth::motions::Motions;
use crate::synth::retarget::Retarget;

/// Renders of each library face, unless told otherwise.
pub const ENTRY_SAMPLES: usize = 2000;
/// The identity warp of the library's renders: each face is seen through many face shapes.
pub const ENTRY_WARP: f32 = 0.2;

/// How the face `name` is rendered for the library (`n` renders): warped, from a seed of its own (a
/// hash of the name, so that faces never share their random expressions, whatever order
/// they are added in).
pub fn entry_spec(name: &str, n: usize) -> Spec {
    let seed = fnv1a(name.as_bytes());
    Spec { identity_warp: ENTRY_WARP, ..Spec::new(n, seed) }
}

/// A fingerprint of a character file's bytes (FNV-1a, hex), recorded in its entry so that
/// `byoc faces` renders a face again once its file has changed. A glTF whose buffers or
/// images are separate files is fingerprinted by its main file only.
pub fn source_fingerprint(path: &Path) -> Result<String> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    Ok(format!("fnv1a64:{:016x}", fnv1a(&bytes)))
}

/// The library faces a character can train with.
#[derive(Debug)]
pub struct Companions {
    /// One dataset per face, columns in the character's topology.
    pub sets: Vec<Dataset>,
    /// Faces left out, and why (another character's face of the same name, or names the
    /// face does not have and no motions to read it by).
    pub skipped: Vec<String>,
    /// Faces that lack the character's names but record what their blendshapes do to the
    /// face: [`Companions::add_retargeted`] reads them under the character's blendshapes once its own
    /// dataset (and so its motions) is made.
    pub unmatched: Vec<Dataset>,
}

/// What a library face and the character are compared by, to read the face's expressions
/// under the character's blendshapes ([`Retarget`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Basis {
    /// Their meshes: each pinned landmark's motion at full weight ([`Motions::measure`]),
    /// what the artist made.
    #[default]
    Mesh,
    /// Their renders as the base model reads them ([`Motions::from_renders`]): what a
    /// reader can see, and the only one a host's renders (the C ABI's datasets) have.
    Renders,
}

impl Basis {
    /// `d`'s motions of this kind (None: not recorded, or too few renders to estimate).
    pub fn motions(self, d: &Dataset) -> Option<Motions> {
        let mut m = match self {
            Basis::Mesh => d.motions.clone(),
            Basis::Renders => Motions::from_renders(d),
        }?;
        // a shape the dataset never draws (not an expression by its name, a visibility
        // toggle that hides an iris) is nothing a face does: no face is read as making it
        for (shape, name) in m.shapes.iter_mut().zip(&d.manifest.topology) {
            if d.manifest.spec.rules.left_out.contains_key(name) {
                shape.iter_mut().for_each(|v| *v = glam::Vec3::ZERO);
            }
        }
        Some(m)
    }
}

impl Companions {
    /// Adds the faces of [`Companions::unmatched`], read under `own`'s blendshapes by what
    /// they do to the face (compared by `basis`), to the faces to train with, all within
    /// `budget` renders. Returns how many were added; faces that cannot be read are listed
    /// in [`Companions::skipped`] with why.
    pub fn add_retargeted(&mut self, own: &Dataset, budget: usize, basis: Basis) -> usize {
        let Some(to) = basis.motions(own) else {
            let why = match basis {
                Basis::Mesh => "the character's landmarks could not be pinned to its mesh, so what its blendshapes do is unknown",
                Basis::Renders => "too few of the character's renders had a face found to tell what its blendshapes do",
            };
            self.skipped.extend(self.unmatched.iter().map(|d| format!("{} (not every blendshape name of the character, and {why})", d.manifest.character)));
            return 0;
        };
        let mut mapped = Vec::new();
        for d in &self.unmatched {
            match basis.motions(d) {
                Some(from) => mapped.push(retarget_with(d, own, &Retarget::between(&from, &to))),
                None => self.skipped.push(format!("{} (too few renders with a face found to tell what its blendshapes do)", d.manifest.character)),
            }
        }
        let added = mapped.len();
        if added > 0 {
            let mut all = std::mem::take(&mut self.sets);
            all.extend(mapped);
            self.sets = select(&all, &[], budget);
        }
        added
    }
}

/// The entries of the library in `dir` (subfolders holding a `manifest.json`), by name.
pub fn entries(dir: &Path) -> Result<Vec<PathBuf>> {
    let list = std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))?;
    let mut out = Vec::new();
    for e in list {
        let p = e.map_err(|e| Error::io(dir, e))?.path();
        if p.join("manifest.json").is_file() {
            out.push(p);
        }
    }
    out.sort();
    Ok(out)
}

/// The library's faces for a character of `topology`, leaving out faces named in
/// `exclude` (the character itself, or a face an evaluation tests on). At most `budget`
/// renders in all are taken, the same share of each face and of each split, so that the
/// library never outweighs a small dataset of the character's own. A corrupt entry, or
/// one made with other features, is an error that names it.
pub fn load_for(dir: &Path, topology: &[String], exclude: &[String], budget: usize) -> Result<Companions> {
    let (mut sets, mut skipped, mut unmatched) = (Vec::new(), Vec::new(), Vec::new());
    for p in entries(dir)? {
        let what = || format!("face library entry {}", p.display());
        let d = Dataset::load(&p).map_err(|e| Error::format(what(), format!("{e} (rebuild the library: `byoc faces`)")))?;
        if d.manifest.reference != crate::face::reference::ReferenceFace::builtin().fingerprint() {
            return Err(Error::format(what(), "read against another reference face (rebuild the library: `byoc faces`)"));
        }
        if exclude.iter().any(|x| *x == d.manifest.character) {
            skipped.push(format!("{} (the same face)", d.manifest.character));
            continue;
        }
        match remap(&d, topology) {
            Some(r) => sets.push(r),
            None if d.motions.is_some() => unmatched.push(d),
            None => skipped.push(format!("{} (not every blendshape name of the character, and no motions to read it by: rebuild the library with `byoc faces`)", d.manifest.character)),
        }
    }
    Ok(Companions { sets: select(&sets, &[], budget), skipped, unmatched })
}

/// Of faces already loaded, those not named in `exclude`, sharing `budget` renders (see
/// [`load_for`]): an evaluation that leaves out different faces per case loads once.
pub fn select(sets: &[Dataset], exclude: &[String], budget: usize) -> Vec<Dataset> {
    let kept: Vec<&Dataset> = sets.iter().filter(|d| !exclude.contains(&d.manifest.character)).collect();
    if kept.is_empty() {
        return Vec::new();
    }
    let each = budget / kept.len();
    kept.into_iter().map(|d| head(d, each)).filter(|d| d.manifest.n > 0).collect()
}

/// `d` with its label columns in the order of `topology`, matched by normalised name;
/// None when one of the names is not among `d`'s.
pub fn remap(d: &Dataset, topology: &[String]) -> Option<Dataset> {
    let theirs: Vec<String> = d.manifest.topology.iter().map(|n| normalize(n)).collect();
    let columns: Vec<usize> = topology.iter().map(|n| theirs.iter().position(|t| *t == normalize(n))).collect::<Option<_>>()?;
    let k = d.n_outputs();
    let mut out = d.clone();
    out.coefficients = (0..d.manifest.n).flat_map(|i| columns.iter().map(move |&c| d.coefficients[i * k + c])).collect();
    out.manifest.topology = topology.to_vec();
    // partners are column indices: into the new order (a partner the topology lacks, none)
    out.manifest.mirror = d.manifest.mirror.as_ref().map(|m| columns.iter().map(|&c| m.get(c).copied().flatten().and_then(|p| columns.iter().position(|&q| q == p))).collect());
    out.motions = d.motions.as_ref().map(|m| Motions { shapes: columns.iter().map(|&c| m.shapes[c].clone()).collect() });
    Some(out)
}

/// `d` read under the blendshapes of `own` (another character's dataset) by what each
/// does to the face (`synth::retarget`), with `map` made [`Retarget::between`] their
/// motions: each label row becomes the weights of `own`'s blendshapes that move its
/// landmarks most like `d`'s face moved.
pub fn retarget_with(d: &Dataset, own: &Dataset, map: &Retarget) -> Dataset {
    let mut out = d.clone();
    out.coefficients = (0..d.manifest.n).flat_map(|i| map.map(d.label_row(i))).collect();
    out.manifest.topology = own.manifest.topology.clone();
    out.manifest.mirror = own.manifest.mirror.clone();
    out.motions = own.motions.clone();
    out
}

/// The MediaPipe prior for `own`'s blendshapes, reached through what they do to the face:
/// MediaPipe's scores are ARKit weights of the face in view, and each ARKit blendshape of
/// the `faces` (library faces of ARKit names that record their motions) becomes the
/// character's shapes that make it ([`Retarget`], each alone), averaged over the faces.
/// An output with an ARKit name of its own keeps that score alone. None when no face has
/// ARKit names and motions, or `own` records no motions.
pub fn prior_terms(faces: &[Dataset], own: &Dataset) -> Option<Vec<crate::adapter::PriorTerms>> {
    use crate::face::blendshapes::{arkit_channel, NUM_SCORES};
    let to = &Basis::Mesh.motions(own)?;
    let faces: Vec<(&Motions, Vec<Option<usize>>)> = faces.iter().filter_map(|d| Some((d.motions.as_ref()?, d.manifest.topology.iter().map(|n| arkit_channel(n)).collect::<Vec<_>>()))).filter(|(_, k)| k.iter().any(Option::is_some)).collect();
    if faces.is_empty() {
        return None;
    }
    let k = own.n_outputs();
    let mut sum = vec![[0.0f32; NUM_SCORES]; k];
    for (from, channels) in &faces {
        let map = Retarget::between(from, to);
        for (f, ch) in channels.iter().enumerate() {
            let Some(score) = *ch else { continue };
            let mut y = vec![0.0; channels.len()];
            y[f] = 1.0;
            for (j, w) in map.map(&y).into_iter().enumerate() {
                sum[j][score] += w / faces.len() as f32;
            }
        }
    }
    let named = crate::adapter::prior_by_name(&own.manifest.topology);
    Some((0..k).map(|j| match named[j] {
        Some(score) => vec![(score, 1.0)],
        // a term under 0.05 moves the output by less than the labels' noise
        None => sum[j].iter().enumerate().filter(|(_, &c)| c >= 0.05).map(|(s, &c)| (s, c)).collect(),
    }).collect())
}

/// The first samples of each split of `d`, about `n` in all (each split keeps its share).
pub fn head(d: &Dataset, n: usize) -> Dataset {
    if n >= d.manifest.n {
        return d.clone();
    }
    let total = d.manifest.n.max(1);
    let k = d.n_outputs();
    let mut out = Dataset { manifest: d.manifest.clone(), features: Vec::new(), coefficients: Vec::new(), pose: Vec::new(), found: Vec::new(), motions: d.motions.clone() };
    let mut split = [0usize; 3];
    for (s, which) in [Split::Train, Split::Val, Split::Test].into_iter().enumerate() {
        let r = d.range(which);
        let take = r.len() * n / total;
        let rows = r.start..r.start + take;
        split[s] = take;
        out.features.extend_from_slice(&d.features[rows.start * crate::face::features::FEATURE_LEN..rows.end * crate::face::features::FEATURE_LEN]);
        out.coefficients.extend_from_slice(&d.coefficients[rows.start * k..rows.end * k]);
        out.pose.extend_from_slice(&d.pose[rows.start * 3..rows.end * 3]);
        out.found.extend_from_slice(&d.found[rows]);
    }
    out.manifest.spec.split = split;
    out.manifest.n = split.iter().sum();
    out.manifest.spec.n = out.manifest.n;
    out
}

/// Saves `d` as the library entry of its character, replacing an older entry of that face.
/// [`Dataset::save`] writes the manifest last, so an interrupted build leaves a folder
/// without one, which [`entries`] does not list.
pub fn save_entry(dir: &Path, d: &Dataset) -> Result<PathBuf> {
    let name = &d.manifest.character;
    if name.is_empty() || name.contains(['/', '\\']) || name.starts_with('.') {
        return Err(Error::invalid(format!("\"{name}\" cannot name a library entry")));
    }
    let out = dir.join(name);
    d.save(&out)?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synth::dataset::synthetic;

    fn named(mut d: Dataset, character: &str, names: &[&str]) -> Dataset {
        d.manifest.character = character.into();
        d.manifest.topology = names.iter().map(|s| s.to_string()).collect();
        d
    }

    fn scratch(tag: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("byoc-library-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        dir
    }

    #[test]
    fn columns_follow_the_characters_names_in_any_spelling_and_order() {
        let d = named(synthetic::linear(20, 3, 1), "face", &["jawOpen", "eyeBlinkLeft", "mouthSmileLeft"]);
        let topology: Vec<String> = ["EyeBlink_L", "jawOpen"].iter().map(|s| s.to_string()).collect();
        let r = remap(&d, &topology).expect("both names are the face's");
        assert_eq!(r.manifest.topology, topology);
        for i in 0..20 {
            assert_eq!(r.label_row(i), &[d.label_row(i)[1], d.label_row(i)[0]]);
        }
        assert_eq!(r.features, d.features);
        assert!(remap(&d, &["tongueOut".to_string()]).is_none(), "a name the face does not have");
    }

    #[test]
    fn a_head_keeps_each_splits_share() {
        let d = synthetic::linear(100, 2, 1);
        let h = head(&d, 50);
        assert_eq!(h.manifest.spec.split, [40, 5, 5]);
        assert_eq!(h.manifest.n, 50);
        assert_eq!(h.label_row(40), d.label_row(80), "the first validation row");
        assert_eq!(h.features.len(), 50 * crate::face::features::FEATURE_LEN);
        assert_eq!(head(&d, 500).manifest.n, 100);
    }

    #[test]
    fn the_library_leaves_out_named_faces_and_stays_within_its_budget() {
        let dir = scratch("load");
        let names = ["jawOpen", "eyeBlinkLeft"];
        for (k, face) in ["a", "b", "c"].iter().enumerate() {
            save_entry(&dir, &named(synthetic::linear(100, 2, k as u64), face, &names)).unwrap();
        }
        // a face of other names is skipped, not an error
        save_entry(&dir, &named(synthetic::linear(100, 2, 9), "d", &["browInnerUp", "cheekPuff"])).unwrap();
        let topology: Vec<String> = names.iter().map(|s| s.to_string()).collect();
        let l = load_for(&dir, &topology, &["b".to_string()], 100).unwrap();
        let got: Vec<&str> = l.sets.iter().map(|d| d.manifest.character.as_str()).collect();
        assert_eq!(got, ["a", "c"]);
        assert_eq!(l.sets.iter().map(|d| d.manifest.n).sum::<usize>(), 100, "the budget, shared");
        assert_eq!(l.skipped.len(), 2, "{:?}", l.skipped);
        // the same choice from faces loaded once
        let all = load_for(&dir, &topology, &[], usize::MAX).unwrap();
        let again = select(&all.sets, &["b".to_string()], 100);
        assert_eq!(again.iter().map(|d| (d.manifest.character.as_str(), d.manifest.n)).collect::<Vec<_>>(), [("a", 50), ("c", 50)]);
        assert!(select(&all.sets, &["a".into(), "b".into(), "c".into()], 100).is_empty());
        // a corrupt entry is an error that names it
        std::fs::write(dir.join("c/features.f32"), b"short").unwrap();
        let e = load_for(&dir, &topology, &[], 100).unwrap_err();
        assert!(matches!(e, Error::Format { .. }), "a corrupt file, not a bad argument: {e:?}");
        let e = e.to_string();
        assert!(e.contains("c") && e.contains("byoc faces"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// Motions where blendshape `j` moves landmark `at[j]` by `d[j]` down.
    fn moving(at: &[usize], d: &[f32]) -> Motions {
        let n = crate::face::landmarker::NUM_LANDMARKS;
        Motions { shapes: at.iter().zip(d).map(|(&i, &d)| (0..n).map(|k| if k == i { glam::Vec3::new(0.0, -d, 0.0) } else { glam::Vec3::ZERO }).collect()).collect() }
    }

    #[test]
    fn a_face_of_other_names_is_read_under_the_characters_blendshapes_by_what_they_do() {
        let dir = scratch("retarget");
        // the face: ARKit names; the character: its own names, in another order, its jaw
        // going twice as far, and a shape no face has
        let mut face = named(synthetic::linear(100, 2, 3), "face", &["jawOpen", "eyeBlinkLeft"]);
        face.motions = Some(moving(&[152, 386], &[0.2, 0.05]));
        save_entry(&dir, &face).unwrap();
        let mut bare = named(synthetic::linear(100, 2, 4), "bare", &["jawOpen", "eyeBlinkLeft"]);
        bare.motions = None;
        save_entry(&dir, &bare).unwrap();
        let mut own = named(synthetic::linear(50, 3, 5), "own", &["Lid_L", "Mouth_A", "Ears"]);
        own.motions = Some(moving(&[386, 152, 234], &[0.05, 0.4, 0.1]));
        let mut l = load_for(&dir, &own.manifest.topology, &[], 100).unwrap();
        assert!(l.sets.is_empty(), "no face has the character's names");
        assert_eq!(l.unmatched.len(), 1, "the face that records its motions waits for the character's");
        assert!(l.skipped.iter().any(|s| s.contains("bare") && s.contains("byoc faces")), "{:?}", l.skipped);
        let mut unmeasured = own.clone();
        unmeasured.motions = None;
        let mut l2 = load_for(&dir, &own.manifest.topology, &[], 100).unwrap();
        assert_eq!(l2.add_retargeted(&unmeasured, 100, Basis::Mesh), 0);
        assert!(l2.sets.is_empty() && l2.skipped.iter().any(|s| s.contains("face") && s.contains("pinned")), "said, not silent: {:?}", l2.skipped);
        assert_eq!(l.add_retargeted(&own, 100, Basis::Mesh), 1);
        let r = &l.sets[0];
        assert_eq!(r.manifest.topology, own.manifest.topology);
        assert_eq!(r.manifest.n, 100);
        for i in 0..100 {
            let (y, w) = (face.label_row(i), r.label_row(i));
            assert!((w[0] - y[1]).abs() < 0.01 && (w[1] - y[0] / 2.0).abs() < 0.01 && w[2] == 0.0, "row {i}: {y:?} -> {w:?}");
        }
        assert_eq!(r.features, face.features, "the renders are the face's");
        // MediaPipe's scores reach the character's blendshapes the same way
        let terms = prior_terms(&l.unmatched, &own).expect("a face of ARKit names with motions");
        let (jaw, blink) = (crate::face::blendshapes::arkit_channel("jawOpen").unwrap(), crate::face::blendshapes::arkit_channel("eyeBlinkLeft").unwrap());
        assert_eq!(terms[0].len(), 1);
        assert!(terms[0][0].0 == blink && (terms[0][0].1 - 1.0).abs() < 0.01, "{terms:?}");
        assert!(terms[1][0].0 == jaw && (terms[1][0].1 - 0.5).abs() < 0.01, "half a jaw that goes twice as far: {terms:?}");
        assert!(terms[2].is_empty(), "no face moves the ears: {terms:?}");
        assert!(prior_terms(&[bare.clone()], &own).is_none(), "a face without motions reaches nothing");
        // a shape the character never draws (a toggle that moves the lid as its blink does)
        // is never what a face is read as making, nor what MediaPipe's scores reach
        let mut toggled = named(synthetic::linear(50, 4, 6), "own", &["Lid_L", "Mouth_A", "Ears", "Iris_Hide"]);
        toggled.motions = Some(moving(&[386, 152, 234, 386], &[0.05, 0.4, 0.1, 0.05]));
        toggled.manifest.spec.rules.left_out = crate::synth::sampling::suggest(&toggled.manifest.topology).left_out;
        assert!(toggled.manifest.spec.rules.left_out.contains_key("Iris_Hide"));
        let mut l3 = load_for(&dir, &toggled.manifest.topology, &[], 100).unwrap();
        assert_eq!(l3.add_retargeted(&toggled, 100, Basis::Mesh), 1);
        for i in 0..100 {
            let (y, w) = (face.label_row(i), l3.sets[0].label_row(i));
            assert!((w[0] - y[1]).abs() < 0.01 && w[3] == 0.0, "row {i}: {y:?} -> {w:?}");
        }
        let terms = prior_terms(&l3.unmatched, &toggled).unwrap();
        assert!(terms[3].is_empty() && terms[0][0].0 == blink, "{terms:?}");
        // saved and loaded, the motions come back; a dataset without them records none
        let again = Dataset::load(&dir.join("face")).unwrap();
        assert_eq!(again.motions, face.motions);
        assert!(Dataset::load(&dir.join("bare")).unwrap().motions.is_none());
        // a truncated motions file is an error that names it
        std::fs::write(dir.join("face/motions.f32"), b"short").unwrap();
        let e = Dataset::load(&dir.join("face")).unwrap_err().to_string();
        assert!(e.contains("motions.f32"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn an_entry_needs_a_name_that_is_a_folder() {
        let dir = scratch("names");
        for bad in ["", "../x", ".hidden"] {
            assert!(save_entry(&dir, &named(synthetic::linear(20, 2, 1), bad, &["a", "b"])).is_err(), "{bad:?}");
        }
        assert!(!dir.exists() || entries(&dir).unwrap().is_empty());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
