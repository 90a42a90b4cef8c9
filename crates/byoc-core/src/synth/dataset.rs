//! Training data for a character's adapter, generated automatically: random (rule-
//! constrained) coefficients -> render the character -> base model -> expression
//! features. The coefficients are the labels.
//!
//! On disk a dataset is a folder: `manifest.json` (format version, topology, feature
//! layout, reference fingerprint, sampler, rules, splits, figures) and little-endian
//! binary arrays `features.f32` (n x 1404), `coefficients.f32` (n x N), `pose.f32`
//! (n x 3: tracked yaw, pitch, roll in degrees) and `found.u8` (n). Every file is written
//! atomically and the manifest last, so a folder with a manifest is complete.

use std::path::Path;
use std::time::Instant;

use glam::{EulerRot, Quat, Vec3};
use serde::{Deserialize, Serialize};

use crate::synth::anchors::LandmarkAnchors;
use crate::synth::character::Character;
use crate::error::{Error, Result};
use crate::face::features::{Neutral, FEATURE_LEN, FEATURE_VERSION, MAX_FEATURE_MAGNITUDE};
use crate::face::frame::Frame;
use crate::face::reference::ReferenceFace;
use crate::synth::render::{Camera, Look, RenderOptions, Renderer, Rgba, RoiFit};
use crate::util::rng::Rng;
use crate::synth::sampling::{CompiledRules, Rules, Sampler};
use crate::face::tracker::FaceTracker;

pub const FORMAT_VERSION: u32 = 1;

/// How [`generate`] reads its renders, recorded in the manifest so that a cache of
/// datasets made another way is not reused: 1, twice (from the detector's region, then
/// from the landmarks found there); 2, once, in the region the pinned rest landmarks
/// predict (`anchors`); 3, the same with that prediction calibrated on the rest pose; 4,
/// the same less what the character at rest reads at each head pose ([`REST_TURNS`]).
pub const READER_VERSION: u32 = 4;
/// Renders of the character at rest, turned, lit and framed at random as the samples
/// are, that fit the dataset's head-turn calibration (`face::pose_calibration`): what a
/// turn alone shows of the face is taken out of every sample, as a performer's few
/// seconds of turning at rest take it out of theirs (README, "Head-turn calibration").
pub const REST_TURNS: usize = 32;
/// How a host's renders ([`DatasetBuilder`]) are read: 1 (as [`READER_VERSION`]'s 1)
/// before, 4 from the region the rest pose settled in ([`read_from_rest`]).
pub const HOST_READER_VERSION: u32 = 4;

/// The detector runs on one render in this many (the first, then every this-many-th):
/// its rate is a check that the renders look like faces, not an input of the data (the
/// known region is), so a uniform quarter measures it to within a fraction of a percent
/// and saves its share of the base model's time.
pub const DETECTOR_EVERY: usize = 4;
/// Samples that share one identity warp (and one rest reading of it).
pub const IDENTITY_GROUP: usize = 25;
const READ_TWICE: u32 = 1;

fn read_twice() -> u32 {
    READ_TWICE
}

/// Per-sample variation of the renders, so the adapter does not learn one exact view.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Augment {
    /// Head rotation jitter, degrees (uniform in ±).
    pub yaw: f32,
    pub pitch: f32,
    pub roll: f32,
    /// Light direction jitter (± in x and y of the direction) and ambient (±).
    pub light: f32,
    pub ambient: f32,
    /// Background brightness varies in [0, background].
    pub background: f32,
    /// How far the camera's rendition varies (`render::Look`; 0, the default: every render
    /// as drawn; 1: gamma within e^±0.4, contrast ±35%, brightness ±12%, noise of up to 6
    /// steps, a blur on half the renders). Off by default: measured in the README ("The
    /// camera's look"), it helped adapters trained alone read other faces' renders and did
    /// not help with the face library or on the captured real take. Manifests written
    /// before it: 0.
    #[serde(default)]
    pub look: f32,
}

impl Default for Augment {
    fn default() -> Self {
        Augment { yaw: 12.0, pitch: 8.0, roll: 8.0, light: 0.4, ambient: 0.08, background: 120.0, look: 0.0 }
    }
}

impl Augment {
    pub fn none() -> Augment {
        Augment { yaw: 0.0, pitch: 0.0, roll: 0.0, light: 0.0, ambient: 0.0, background: 0.0, look: 0.0 }
    }

    pub fn options(&self, base: &RenderOptions, rng: &mut Rng) -> RenderOptions {
        let mut o = base.clone();
        let j = |rng: &mut Rng, a: f32| rng.range(-a, a);
        o.head_rotation = Quat::from_euler(EulerRot::YXZ, j(rng, self.yaw).to_radians(), j(rng, self.pitch).to_radians(), j(rng, self.roll).to_radians());
        o.light_dir = (base.light_dir + Vec3::new(j(rng, self.light), j(rng, self.light), 0.0)).normalize();
        o.ambient = (base.ambient + j(rng, self.ambient)).clamp(0.3, 1.0);
        let b = rng.range(0.0, self.background);
        let tint = [rng.range(0.6, 1.0), rng.range(0.6, 1.0), rng.range(0.6, 1.0)];
        if self.background > 0.0 {
            o.background = [(b * tint[0]) as u8, (b * tint[1]) as u8, (b * tint[2]) as u8];
        }
        // drawn last, so that the draws above are the same with or without it
        let a = self.look;
        if a > 0.0 {
            o.look = Some(Look {
                gamma: rng.range(-0.4 * a, 0.4 * a).exp(),
                contrast: 1.0 + rng.range(-0.35 * a, 0.35 * a),
                brightness: rng.range(-0.12 * a, 0.12 * a),
                noise: rng.range(0.0, 6.0 * a),
                blur: rng.f32() < 0.5,
                seed: rng.next_u64(),
            });
        }
        o
    }
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Spec {
    pub n: usize,
    /// Train, validation, test sizes (sum = n), in that order in the arrays.
    pub split: [usize; 3],
    pub seed: u64,
    pub sampler: Sampler,
    pub rules: Rules,
    pub augment: Augment,
    pub size: u32,
    /// Give the landmark model the face's region as the renderer projects it, instead of
    /// what the detector finds (the detector still runs, for its rate): a stylised face
    /// the detector misses can still be read, and the presence score says whether it was.
    #[serde(default)]
    pub known_roi: bool,
    /// Identity augmentation (`identity`): every [`IDENTITY_GROUP`] samples share a random
    /// warp of the head of this strength (0: off), each group relative to its own warped
    /// rest pose.
    #[serde(default)]
    pub identity_warp: f32,
}

impl Spec {
    pub fn new(n: usize, seed: u64) -> Spec {
        let test = n / 10;
        let val = n / 10;
        Spec { n, split: [n - val - test, val, test], seed, sampler: Sampler::default(), rules: Rules::default(), augment: Augment::default(), size: 256, known_roi: true, identity_warp: 0.0 }
    }

    fn validate(&self) -> Result<()> {
        if self.n == 0 || self.split.iter().sum::<usize>() != self.n {
            return Err(Error::invalid(format!("split {:?} must add up to n = {} (> 0)", self.split, self.n)));
        }
        if self.size < 64 || self.size > 2048 {
            return Err(Error::invalid("render size must be 64..=2048"));
        }
        if !(0.0..=2.0).contains(&self.augment.look) {
            return Err(Error::invalid(format!("look variation {} must be within 0..=2", self.augment.look)));
        }
        if !(0.0..=0.5).contains(&self.identity_warp) {
            return Err(Error::invalid(format!("identity warp {} must be within 0..=0.5", self.identity_warp)));
        }
        Ok(())
    }
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Manifest {
    pub format_version: u32,
    pub character: String,
    pub topology: Vec<String>,
    pub feature_version: u32,
    pub feature_len: usize,
    pub reference: String,
    pub spec: Spec,
    pub n: usize,
    /// Share of the checked renders where the detector alone finds the face.
    pub detection_rate: f64,
    /// How many renders the detector checked (one in [`DETECTOR_EVERY`]); absent in
    /// manifests written before: all of them.
    #[serde(default)]
    pub detector_checked: Option<usize>,
    /// Share of samples the landmark model read (presence >= 0.5): the samples used.
    #[serde(default)]
    pub presence_rate: f64,
    pub seconds: f64,
    pub renders_per_s: f64,
    /// See [`READER_VERSION`]; manifests written before it read their renders twice.
    #[serde(default = "read_twice")]
    pub reader_version: u32,
    /// A fingerprint of the character file the renders were made from, where the maker
    /// recorded one (`byoc faces` does, to see that a face was edited since).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub source: Option<String>,
    /// Per blendshape, the blendshape its mirror image drives (null: none does), checked
    /// on the character's geometry (`synth::sides`). Absent in datasets made before, and
    /// where the landmarks could not be pinned to the mesh: by name.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mirror: Option<Vec<Option<usize>>>,
    /// Whether `motions.f32` holds what each blendshape does to the face
    /// (`synth::motions`, measured on the character's geometry): what lets another
    /// character's renders be read under this one's blendshapes (`synth::retarget`).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub motions: bool,
    /// Whether the expressions sampler drew ARKit's expressions read as this character's
    /// blendshapes through its mesh (`synth::expressions`: its names did not say which
    /// shape is which). Absent before, and where they were drawn by name.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub expressions_by_motion: bool,
    /// How many renders of the character at rest, turned and lit as the samples are, fitted
    /// the head-turn calibration taken out of every sample's landmark offsets
    /// (`face::pose_calibration`, [`REST_TURNS`]); 0 in datasets made before it and in a
    /// host's, which are not.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub rest_turns: usize,
}

fn is_zero(n: &usize) -> bool {
    *n == 0
}

impl Manifest {
    /// One line for a person, when `expressions-by-motion` was asked for: which way the
    /// expressions were drawn.
    pub fn expressions_summary(&self) -> Option<&'static str> {
        if !self.spec.sampler.by_motion() {
            return None;
        }
        Some(if self.expressions_by_motion {
            "expressions: drawn as ARKit's and read as these blendshapes by what each does to the face (their names do not say)"
        } else {
            "expressions: drawn by the blendshapes' names (they say which shape is which, or no mesh was measured)"
        })
    }

    /// The mirror partners training uses: as recorded, else by name.
    pub fn sides(&self) -> crate::synth::sides::Sides {
        match &self.mirror {
            Some(p) => crate::synth::sides::Sides { partners: p.clone() },
            None => crate::synth::sides::Sides::by_name(&self.topology),
        }
    }

    /// Whether [`generate`] with `spec` on a character of `topology` would make this
    /// dataset again: same reader, features, spec and topology (a cache's test).
    pub fn made_like(&self, spec: &Spec, topology: &[String]) -> bool {
        let same_spec = serde_json::to_value(&self.spec).ok() == serde_json::to_value(spec).ok();
        self.reader_version == READER_VERSION && self.feature_version == FEATURE_VERSION && same_spec && self.topology == topology
    }
}

#[derive(Clone, Debug)]
pub struct Dataset {
    pub manifest: Manifest,
    pub features: Vec<f32>,
    pub coefficients: Vec<f32>,
    pub pose: Vec<f32>,
    pub found: Vec<bool>,
    /// Each blendshape's landmark motions, when measured (see [`Manifest::motions`]).
    pub motions: Option<crate::synth::motions::Motions>,
}

/// The rows of one split.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Split {
    Train,
    Val,
    Test,
}

impl Dataset {
    pub fn n_outputs(&self) -> usize {
        self.manifest.topology.len()
    }

    pub fn range(&self, split: Split) -> std::ops::Range<usize> {
        let [a, b, c] = self.manifest.spec.split;
        match split {
            Split::Train => 0..a,
            Split::Val => a..a + b,
            Split::Test => a + b..a + b + c,
        }
    }

    /// Indices of a split's samples where the base model found the face.
    pub fn rows(&self, split: Split) -> Vec<usize> {
        self.range(split).filter(|&i| self.found[i]).collect()
    }

    pub fn feature_row(&self, i: usize) -> &[f32] {
        &self.features[i * FEATURE_LEN..(i + 1) * FEATURE_LEN]
    }

    /// Tracked head pose of sample `i`: yaw, pitch, roll in degrees.
    pub fn pose_row(&self, i: usize) -> [f32; 3] {
        [self.pose[i * 3], self.pose[i * 3 + 1], self.pose[i * 3 + 2]]
    }

    pub fn label_row(&self, i: usize) -> &[f32] {
        let n = self.n_outputs();
        &self.coefficients[i * n..(i + 1) * n]
    }

    /// Writes the dataset into `dir`, replacing one that is there. The arrays are written
    /// beside it first and moved in together; the old manifest goes before them and the new
    /// one last, so a save cut short leaves a folder that does not load (no manifest), never
    /// one that loads the old labels against the new features.
    pub fn save(&self, dir: &Path) -> Result<()> {
        use crate::util::fsutil::{write_atomic, Staged};
        let f32s = |v: &[f32]| v.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>();
        let staged = Staged::new(dir)?;
        write_atomic(&staged.path("features.f32"), &f32s(&self.features))?;
        write_atomic(&staged.path("coefficients.f32"), &f32s(&self.coefficients))?;
        write_atomic(&staged.path("pose.f32"), &f32s(&self.pose))?;
        write_atomic(&staged.path("found.u8"), &self.found.iter().map(|&b| b as u8).collect::<Vec<_>>())?;
        if let Some(m) = &self.motions {
            write_atomic(&staged.path("motions.f32"), &f32s(&m.to_values()))?;
        }
        let manifest = dir.join("manifest.json");
        match std::fs::remove_file(&manifest) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(Error::io(&manifest, e)),
            _ => {}
        }
        staged.commit()?;
        // the manifest says whether the motions are there: an older file beside it is not read
        let recorded = Manifest { motions: self.motions.is_some(), ..self.manifest.clone() };
        let json = serde_json::to_vec_pretty(&recorded).expect("manifest serialises");
        write_atomic(&manifest, &json)
    }

    pub fn load(dir: &Path) -> Result<Dataset> {
        let mpath = dir.join("manifest.json");
        let text = std::fs::read_to_string(&mpath).map_err(|e| Error::io(&mpath, e))?;
        let manifest: Manifest = serde_json::from_str(&text).map_err(|e| Error::format(mpath.display().to_string(), e.to_string()))?;
        if manifest.format_version != FORMAT_VERSION {
            return Err(Error::format(mpath.display().to_string(), format!("dataset format_version {} (expected {FORMAT_VERSION})", manifest.format_version)));
        }
        if manifest.feature_version != FEATURE_VERSION || manifest.feature_len != FEATURE_LEN {
            return Err(Error::format(mpath.display().to_string(), format!("features of layout v{} (this build uses v{FEATURE_VERSION})", manifest.feature_version)));
        }
        let n = manifest.n;
        // the splits index the arrays: they must cover exactly the n samples
        let [a, b, c] = manifest.spec.split;
        if a.checked_add(b).and_then(|ab| ab.checked_add(c)) != Some(n) {
            return Err(Error::format(mpath.display().to_string(), format!("split {:?} does not add up to the {n} samples", manifest.spec.split)));
        }
        // the mirror partners index the labels: one per blendshape, each one of them
        if let Some(m) = &manifest.mirror {
            let k = manifest.topology.len();
            if m.len() != k || m.iter().flatten().any(|&p| p >= k) {
                return Err(Error::format(mpath.display().to_string(), format!("mirror partners {m:?} are not one per blendshape ({k}), each one of them")));
            }
        }
        let read_f32 = |name: &str, len: usize| -> Result<Vec<f32>> {
            let p = dir.join(name);
            let b = std::fs::read(&p).map_err(|e| Error::io(&p, e))?;
            if b.len() != len * 4 {
                return Err(Error::format(p.display().to_string(), format!("{} bytes, expected {} (truncated?)", b.len(), len * 4)));
            }
            let v: Vec<f32> = b.chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect();
            if let Some(x) = v.iter().find(|x| !x.is_finite() || x.abs() > MAX_FEATURE_MAGNITUDE) {
                return Err(Error::format(p.display().to_string(), format!("holds {x}: values must be finite and within ±{MAX_FEATURE_MAGNITUDE}")));
            }
            Ok(v)
        };
        let features = read_f32("features.f32", n * FEATURE_LEN)?;
        let coefficients = read_f32("coefficients.f32", n * manifest.topology.len())?;
        let pose = read_f32("pose.f32", n * 3)?;
        let fp = dir.join("found.u8");
        let found_b = std::fs::read(&fp).map_err(|e| Error::io(&fp, e))?;
        if found_b.len() != n {
            return Err(Error::format(fp.display().to_string(), "wrong length (truncated?)"));
        }
        let motions = match manifest.motions {
            true => {
                let k = manifest.topology.len();
                let v = read_f32("motions.f32", k * crate::face::landmarker::NUM_LANDMARKS * 3)?;
                Some(crate::synth::motions::Motions::from_values(&v, k).ok_or_else(|| Error::format(dir.join("motions.f32").display().to_string(), "not one motion per blendshape and landmark"))?)
            }
            false => None,
        };
        Ok(Dataset { manifest, features, coefficients, pose, found: found_b.into_iter().map(|b| b != 0).collect(), motions })
    }
}

/// One dataset from several of one topology (e.g. several characters' renders, for an
/// adapter that has seen many faces): each split is the same split of every part, in
/// order. The manifest is the first part's, with the character named after all of them.
pub fn pooled(parts: &[&Dataset]) -> Result<Dataset> {
    let first = parts.first().ok_or_else(|| Error::invalid("pooling needs at least one dataset"))?;
    if let Some(d) = parts.iter().find(|d| d.manifest.topology != first.manifest.topology || d.manifest.feature_version != first.manifest.feature_version || d.manifest.reference != first.manifest.reference) {
        return Err(Error::invalid(format!("{} and {} differ in topology or features: they cannot be pooled", first.manifest.character, d.manifest.character)));
    }
    let mut m = first.manifest.clone();
    m.character = parts.iter().map(|d| d.manifest.character.as_str()).collect::<Vec<_>>().join("+");
    let mut out = Dataset { manifest: m, features: Vec::new(), coefficients: Vec::new(), pose: Vec::new(), found: Vec::new(), motions: first.motions.clone() };
    let mut split = [0usize; 3];
    for (k, s) in [Split::Train, Split::Val, Split::Test].into_iter().enumerate() {
        for d in parts {
            let r = d.range(s);
            split[k] += r.len();
            out.features.extend_from_slice(&d.features[r.start * FEATURE_LEN..r.end * FEATURE_LEN]);
            let n = d.n_outputs();
            out.coefficients.extend_from_slice(&d.coefficients[r.start * n..r.end * n]);
            out.pose.extend_from_slice(&d.pose[r.start * 3..r.end * 3]);
            out.found.extend_from_slice(&d.found[r.clone()]);
        }
    }
    out.manifest.n = split.iter().sum();
    out.manifest.spec.n = out.manifest.n;
    out.manifest.spec.split = split;
    Ok(out)
}

/// Coefficients and render options of sample `i`: a pure function of the spec, so any
/// sample can be re-rendered exactly.
pub fn sample_inputs(spec: &Spec, rules: &CompiledRules, names: &[String], base: &RenderOptions, i: usize) -> (Vec<f32>, RenderOptions) {
    let mut rng = Rng::for_item(spec.seed, i as u64);
    let mut coefs = spec.sampler.sample_named(names, Some(&rules.atoms), i, spec.n, &mut rng);
    rules.apply(&mut coefs, &mut rng);
    let o = spec.augment.options(base, &mut rng);
    (coefs, o)
}

/// Tracks a picture twice, the second time from the ROI of its own landmarks: the
/// steady state of video tracking on a held expression. Samples are unrelated, so a
/// single pass would crop each from the previous sample's face and add that to the
/// features as noise.
fn settled(tracker: &mut FaceTracker, img: &Rgba) -> Result<Option<crate::face::tracker::TrackedFace>> {
    settled_frame(tracker, &img.frame())
}

/// The same from a known region: the landmark model on it, then again from its own
/// landmarks.
fn settled_in(tracker: &mut FaceTracker, img: &Rgba, roi: &crate::face::roi::Roi) -> Result<Option<crate::face::tracker::TrackedFace>> {
    let frame = img.frame();
    tracker.reset();
    let Some(first) = tracker.landmarks_in(&frame, roi)? else { return Ok(None) };
    let next = first.next_roi();
    match tracker.process_in(&frame, &next)? {
        Some(face) => Ok(Some(face)),
        None => tracker.process_in(&frame, roi),
    }
}

/// One sample read from the render that `render` draws, and, when `check`, whether the
/// detector alone finds the face. With the region the landmarks will settle in
/// (`settled_roi`, from the pinned landmarks): one pass there, on a render of only the
/// pixels that region's crop reads (`render(Some(region))`; the same values as in the whole
/// picture) unless the detector checks this one. Else, or when that reads no face: on the
/// whole picture (`render(None)`), settled from the detector's region, or from the known
/// one (`known`) when given.
fn read_render(
    tracker: &mut FaceTracker,
    render: &mut dyn FnMut(Option<&crate::face::roi::Roi>) -> Result<Rgba>,
    known: Option<&crate::face::roi::Roi>,
    settled_roi: Option<&crate::face::roi::Roi>,
    check: bool,
) -> Result<(Option<crate::face::tracker::TrackedFace>, Option<bool>)> {
    let checked = |found: bool| check.then_some(found);
    let mut whole: Option<Rgba> = None;
    if let (Some(roi), Some(_)) = (settled_roi, known) {
        let mut detected = None;
        let face = if check {
            let img = whole.insert(render(None)?);
            detected = Some(!tracker.detect(&img.frame())?.is_empty());
            tracker.reset();
            tracker.process_in(&img.frame(), roi)?
        } else {
            tracker.reset();
            tracker.process_in(&render(Some(roi))?.frame(), roi)?
        };
        if let Some(face) = face {
            return Ok((Some(face), detected));
        }
    }
    let img = match whole {
        Some(img) => img,
        None => render(None)?,
    };
    let img = &img;
    match known {
        Some(roi) => {
            // the detector's face when it finds one (its region is what MediaPipe uses),
            // else the known region
            let detections = tracker.detect(&img.frame())?;
            let detected = !detections.is_empty();
            let face = match detections.first() {
                Some(d) => settled_in(tracker, img, &d.roi())?,
                None => None,
            };
            Ok((if face.is_some() { face } else { settled_in(tracker, img, roi)? }, checked(detected)))
        }
        None => {
            let face = settled(tracker, img)?;
            let detected = face.is_some();
            Ok((face, checked(detected)))
        }
    }
}

/// A host's sample, read as `byoc dataset` reads its renders: once, in the region the
/// rest pose's settled landmarks give (where a held expression's landmarks settle, for a
/// camera that stays where the rest pose was rendered from). When the face has left that
/// region (the host turned or moved the head, the jaw dropped far), once more in the region
/// of the landmarks found there; when it holds no face, settled from the detector's region.
/// Not from the detector's box first: a stylised face's landmarks settle elsewhere from it
/// than from the rest's region, and what the renders show each blendshape does would no
/// longer match what the library's renders show theirs do.
fn read_from_rest(tracker: &mut FaceTracker, frame: &Frame, rest: &crate::face::roi::Roi) -> Result<Option<crate::face::tracker::TrackedFace>> {
    tracker.reset();
    let Some(first) = tracker.process_in(frame, rest)? else {
        return settled_frame(tracker, frame);
    };
    let next = first.landmarks.next_roi();
    if next.center.distance(rest.center) <= 0.1 * rest.size && (0.9..=1.1).contains(&(next.size / rest.size)) {
        return Ok(Some(first));
    }
    tracker.reset();
    Ok(tracker.process_in(frame, &next)?.or(Some(first)))
}

fn settled_frame(tracker: &mut FaceTracker, frame: &Frame) -> Result<Option<crate::face::tracker::TrackedFace>> {
    // from a fresh state; the first pass only needs landmarks (for the next region)
    tracker.reset();
    if tracker.find_landmarks(frame)?.is_empty() {
        return Ok(None);
    }
    Ok(tracker.process(frame)?.into_iter().next())
}

/// A dataset from renders made elsewhere (the Unity editor renders the character with
/// its own materials): the host asks for each sample's coefficients, renders them and
/// hands the picture back. The first picture must be the rest pose: it is the neutral.
pub struct DatasetBuilder {
    spec: Spec,
    character: String,
    names: Vec<String>,
    rules: CompiledRules,
    neutral: Option<Neutral>,
    features: Vec<f32>,
    coefficients: Vec<f32>,
    pose: Vec<f32>,
    found: Vec<bool>,
    start: Instant,
    /// Where the base model comes from, and the tracker, opened at the first picture (in
    /// still mode: samples never inherit tracking state from a live session).
    models: Option<std::path::PathBuf>,
    ort_library: Option<std::path::PathBuf>,
    tracker: Option<FaceTracker>,
    /// Other faces' datasets in this one's names (e.g. the face library's) that training
    /// adds to the samples; they are not part of the dataset and are not saved with it.
    companions: Vec<Dataset>,
    /// Library faces of other names, read under this dataset's blendshapes when training
    /// starts ([`DatasetBuilder::training_companions`]).
    unmatched: Vec<Dataset>,
    /// The rest render's landmarks (image pixels, top row first) and its height: what the
    /// host's mesh is pinned under ([`DatasetBuilder::set_mesh`]).
    rest_landmarks: Option<(Vec<glam::Vec2>, u32)>,
    /// The region the rest pose's landmarks settled in: where the samples are read.
    rest_roi: Option<crate::face::roi::Roi>,
    /// What each blendshape does to the face, measured on the host's mesh, and the mirror
    /// pairs checked against it (None: by name).
    motions: Option<crate::synth::motions::Motions>,
    mirror: Option<Vec<Option<usize>>>,
}

impl DatasetBuilder {
    /// `planned`: how many samples the host will render (sets the sampler's groups).
    pub fn new(character: &str, names: Vec<String>, planned: usize, seed: u64) -> Result<DatasetBuilder> {
        if names.is_empty() {
            return Err(Error::invalid(format!("{character} has no blendshapes: nothing to train an adapter for")));
        }
        if planned < 10 {
            return Err(Error::invalid(format!("plan at least 10 samples (got {planned})")));
        }
        let mut spec = Spec::new(planned, seed);
        // as `byoc dataset` does without a rules file: a visibility toggle drawn at random
        // (VRoid's `Fcl_EYE_Iris_Hide`) teaches nothing a face does, loses the face in the
        // renders it hides an eye of, and makes what the renders say the other shapes do
        // (by which the face library is read without a mesh) the toggle's too
        spec.rules.left_out = crate::synth::sampling::suggest(&names).left_out;
        let rules = spec.rules.compile(&names)?;
        Ok(DatasetBuilder {
            spec,
            character: character.to_string(),
            names,
            rules,
            neutral: None,
            features: Vec::new(),
            coefficients: Vec::new(),
            pose: Vec::new(),
            found: Vec::new(),
            start: Instant::now(),
            models: None,
            ort_library: None,
            tracker: None,
            companions: Vec::new(),
            unmatched: Vec::new(),
            rest_landmarks: None,
            rest_roi: None,
            motions: None,
            mirror: None,
        })
    }

    /// The models folder and ONNX Runtime library the pictures are read with (None: the
    /// library's search); the tracker opens at the first picture.
    pub fn with_models(self, models: Option<std::path::PathBuf>, ort_library: Option<std::path::PathBuf>) -> DatasetBuilder {
        DatasetBuilder { models, ort_library, tracker: None, ..self }
    }

    fn tracker(&mut self) -> Result<&mut FaceTracker> {
        if self.tracker.is_none() {
            let o = crate::face::tracker::TrackerOptions { mode: crate::face::tracker::Mode::Still, ort_library: self.ort_library.clone(), ..Default::default() };
            self.tracker = Some(FaceTracker::open(self.models.as_deref(), o)?);
        }
        Ok(self.tracker.as_mut().expect("just opened"))
    }

    /// A saved dataset, to rehearse on or to add to (adding needs the rest pose again).
    pub fn from_dataset(d: &Dataset) -> Result<DatasetBuilder> {
        let names = d.manifest.topology.clone();
        if names.is_empty() {
            return Err(Error::invalid(format!("{} has no blendshapes", d.manifest.character)));
        }
        let spec = Spec { n: d.manifest.n.max(10), ..d.manifest.spec.clone() };
        let mut rules = spec.rules.compile(&names)?;
        // samples added to it are drawn as its own were
        if let Some(m) = d.motions.as_ref().filter(|_| spec.sampler.by_motion() && (d.manifest.expressions_by_motion || d.found.is_empty())) {
            rules.read_through(&names, m);
        }
        Ok(DatasetBuilder {
            spec,
            character: d.manifest.character.clone(),
            names,
            rules,
            neutral: None,
            features: d.features.clone(),
            coefficients: d.coefficients.clone(),
            pose: d.pose.clone(),
            found: d.found.clone(),
            start: Instant::now(),
            models: None,
            ort_library: None,
            tracker: None,
            companions: Vec::new(),
            unmatched: Vec::new(),
            rest_landmarks: None,
            rest_roi: None,
            motions: d.motions.clone(),
            mirror: d.manifest.mirror.clone(),
        })
    }

    /// The blendshapes never drawn, with why (`sampling::non_expression`): always 0 in
    /// [`DatasetBuilder::sample`].
    pub fn left_out(&self) -> &std::collections::BTreeMap<String, String> {
        &self.spec.rules.left_out
    }

    pub fn names(&self) -> &[String] {
        &self.names
    }
    pub fn character(&self) -> &str {
        &self.character
    }
    /// Sets the other faces training adds (replacing any set before); each must have
    /// this dataset's blendshape names in its order.
    pub fn set_companions(&mut self, sets: Vec<Dataset>) -> Result<()> {
        if let Some(d) = sets.iter().find(|d| d.manifest.topology != self.names) {
            return Err(Error::invalid(format!("{} does not have {}'s blendshape names in its order", d.manifest.character, self.character)));
        }
        self.companions = sets;
        Ok(())
    }
    pub fn companions(&self) -> &[Dataset] {
        &self.companions
    }
    /// Sets the library faces whose names differ from this dataset's (replacing any set
    /// before): training reads them under its blendshapes by what each does to the face
    /// ([`DatasetBuilder::training_companions`]).
    pub fn set_unmatched(&mut self, sets: Vec<Dataset>) {
        self.unmatched = sets;
    }
    /// The other faces to train `own` (this builder's [`DatasetBuilder::build`]) with:
    /// the companions and the faces of other names read under its blendshapes, together
    /// within the planned number of renders; and the faces that could not be read, with why.
    /// The faces of other names are compared with `own` by the motions measured on its mesh
    /// when the host gave it ([`DatasetBuilder::set_mesh`]), else by what its renders show,
    /// as the base model reads them.
    pub fn training_companions(&self, own: &Dataset) -> (Vec<Dataset>, Vec<String>) {
        if self.unmatched.is_empty() {
            return (self.companions.clone(), Vec::new());
        }
        let basis = if own.motions.is_some() { crate::synth::library::Basis::Mesh } else { crate::synth::library::Basis::Renders };
        let mut l = crate::synth::library::Companions { sets: self.companions.clone(), skipped: Vec::new(), unmatched: self.unmatched.clone() };
        l.add_retargeted(own, self.spec.n, basis);
        (l.sets, l.skipped)
    }
    /// Whether what each blendshape does to the face was measured on the host's mesh.
    pub fn has_mesh(&self) -> bool {
        self.motions.is_some()
    }

    /// The character's geometry, from the host: for each vertex of the meshes its
    /// blendshapes move, where it is in the rest render (`screen`: x, y in that picture's
    /// pixels, y from the top row, or from the bottom one when `bottom_up`; then its
    /// depth, smaller nearer), where it is in the host's model space (`rest`), and its
    /// motion under each blendshape at full weight in that space (`deltas`, blendshape
    /// after blendshape, each `rest.len()` long). The landmarks read on the rest pose are
    /// pinned to the vertices under them (as `byoc dataset` pins a glTF's); what their
    /// motions say each blendshape does to the face is what the library's faces of other
    /// names are read by, and the mirror pairs are checked against it. Returns how many
    /// blendshapes move a pinned vertex. Refused, changing nothing, before the rest pose,
    /// with lengths that do not match, values that are not finite, or vertices that do not
    /// lie under the face the rest render shows.
    pub fn set_mesh(&mut self, screen: &[glam::Vec3], rest: &[glam::Vec3], deltas: &[glam::Vec3], bottom_up: bool) -> Result<usize> {
        let (landmarks, height) = self.rest_landmarks.as_ref().ok_or_else(|| Error::invalid("set the rest pose first: the mesh is pinned under the landmarks read on it"))?;
        let (v, k) = (rest.len(), self.names.len());
        if v == 0 {
            return Err(Error::invalid("the mesh has no vertices"));
        }
        if screen.len() != v || deltas.len() != v * k {
            return Err(Error::invalid(format!("{} screen positions, {v} rest positions and {} deltas: {k} blendshapes of {v} vertices need {v}, {v} and {}", screen.len(), deltas.len(), v * k)));
        }
        if [screen, rest, deltas].iter().any(|a| a.iter().any(|p| !p.is_finite())) {
            return Err(Error::invalid("the mesh's positions and deltas must be finite numbers"));
        }
        let candidates: Vec<(glam::Vec2, f32)> = screen.iter().map(|p| (glam::Vec2::new(p.x, if bottom_up { *height as f32 - p.y } else { p.y }), -p.z)).collect();
        let pinned = crate::synth::anchors::nearest_visible(&candidates, landmarks).ok_or_else(|| Error::invalid("the rest pose's landmarks are not finite"))?;
        // the vertices must lie under the face: a landmark whose nearest vertex is a fifth of
        // the eye-corner distance away is off the mesh (another mesh, or another picture's pixels)
        let eyes = landmarks[33].distance(landmarks[263]);
        let off = landmarks.iter().zip(&pinned).filter(|(l, &p)| candidates[p].0.distance(**l) > 0.2 * eyes).count();
        if off * 2 > landmarks.len() {
            return Err(Error::invalid(format!(
                "{off} of the {} landmarks of the rest pose have no vertex under them: give the screen positions in the rest render's pixels ({} rows; bottom_up when y counts from the bottom row), of the meshes of the face",
                landmarks.len(),
                height
            )));
        }
        let rest_points: Vec<glam::Vec3> = pinned.iter().map(|&p| rest[p]).collect();
        let shape_deltas: Vec<Vec<glam::Vec3>> = (0..k).map(|j| pinned.iter().map(|&p| deltas[j * v + p]).collect()).collect();
        let motions = crate::synth::motions::Motions::from_points(&rest_points, &shape_deltas)
            .ok_or_else(|| Error::invalid("the vertices under the eye corners (or under the chin and the forehead) are one point: the rest positions span no face"))?;
        let moving = motions.sizes().iter().filter(|&&s| s > 1e-3).count();
        self.mirror = Some(crate::synth::sides::Sides::from_motions(&self.names, &motions).partners);
        // with `expressions-by-motion`, samples drawn from here on are expressions read
        // through the mesh, unless some were added already: a dataset's samples are drawn
        // one way (the manifest says which)
        if self.spec.sampler.by_motion() && (self.is_empty() || self.rules.atoms.is_through_motions()) {
            self.rules.read_through(&self.names, &motions);
        }
        self.motions = Some(motions);
        Ok(moving)
    }
    pub fn planned(&self) -> usize {
        self.spec.n
    }
    pub fn len(&self) -> usize {
        self.found.len()
    }
    pub fn is_empty(&self) -> bool {
        self.found.is_empty()
    }
    pub fn found(&self) -> usize {
        self.found.iter().filter(|&&f| f).count()
    }
    pub fn has_rest(&self) -> bool {
        self.neutral.is_some()
    }

    /// The coefficients to render for sample `i` (rule-constrained, reproducible).
    pub fn sample(&self, i: usize) -> Result<Vec<f32>> {
        if i >= self.spec.n {
            return Err(Error::invalid(format!("sample {i} is beyond the {} planned", self.spec.n)));
        }
        let mut rng = Rng::for_item(self.spec.seed, i as u64);
        let mut coefs = self.spec.sampler.sample_named(&self.names, Some(&self.rules.atoms), i, self.spec.n, &mut rng);
        self.rules.apply(&mut coefs, &mut rng);
        Ok(coefs)
    }

    /// The character at rest, straight on: becomes the neutral of every sample.
    pub fn set_rest(&mut self, frame: &Frame) -> Result<()> {
        let character = self.character.clone();
        let tracker = self.tracker()?;
        tracker.reset();
        let no_face = || Error::invalid(format!("the base model finds no face in {character}'s rest pose: not a usable face character (or the camera misses the face)"));
        let face = settled_frame(tracker, frame)?.ok_or_else(no_face)?;
        // the samples are read where these landmarks say the face is, the neutral is this
        // reading: both as `byoc dataset` has them, so that the library's faces and this
        // one are read alike
        let roi = face.landmarks.next_roi();
        let neutral = Neutral::calibrated((&face).into())?;
        self.neutral = Some(neutral);
        self.rest_landmarks = Some((face.landmarks.points.iter().map(|p| p.truncate()).collect(), frame.height()));
        self.rest_roi = Some(roi);
        Ok(())
    }

    /// Adds one rendered sample; returns whether the base model found the face.
    pub fn add(&mut self, frame: &Frame, coefficients: &[f32]) -> Result<bool> {
        if self.neutral.is_none() {
            return Err(Error::invalid("add the rest pose first: it is the neutral of the samples"));
        }
        if coefficients.len() != self.names.len() {
            return Err(Error::invalid(format!("{} coefficients for {} blendshapes", coefficients.len(), self.names.len())));
        }
        if coefficients.iter().any(|c| !c.is_finite() || !(0.0..=1.0).contains(c)) {
            return Err(Error::invalid("sample coefficients must be numbers in [0, 1]"));
        }
        let rest_roi = self.rest_roi.ok_or_else(|| Error::invalid("add the rest pose first: it is the neutral of the samples"))?;
        let face = read_from_rest(self.tracker()?, frame, &rest_roi)?;
        let neutral = self.neutral.as_ref().expect("checked above");
        // everything that can fail before anything is stored
        let read = match face {
            Some(f) => Some((neutral.features((&f).into())?, [f.pose.yaw, f.pose.pitch, f.pose.roll])),
            None => None,
        };
        self.coefficients.extend_from_slice(coefficients);
        match read {
            Some((x, pose)) => {
                self.features.extend(x);
                self.pose.extend(pose);
                self.found.push(true);
            }
            None => {
                self.features.extend(std::iter::repeat_n(0.0, FEATURE_LEN));
                self.pose.extend([0.0; 3]);
                self.found.push(false);
            }
        }
        Ok(self.found.last().copied().unwrap_or(false))
    }

    /// The dataset so far, split 80/10/10 in the order added.
    pub fn build(&self) -> Result<Dataset> {
        let n = self.len();
        if n < 10 {
            return Err(Error::invalid(format!("a dataset needs at least 10 samples, has {n}")));
        }
        let mut spec = self.spec.clone();
        let test = n / 10;
        let val = n / 10;
        spec.n = n;
        spec.split = [n - val - test, val, test];
        let seconds = self.start.elapsed().as_secs_f64();
        Ok(Dataset {
            manifest: Manifest {
                format_version: FORMAT_VERSION,
                character: self.character.clone(),
                topology: self.names.clone(),
                feature_version: FEATURE_VERSION,
                feature_len: FEATURE_LEN,
                reference: ReferenceFace::builtin().fingerprint(),
                spec,
                n,
                detection_rate: self.found() as f64 / n as f64,
                detector_checked: None,
                presence_rate: self.found() as f64 / n as f64,
                seconds,
                renders_per_s: n as f64 / seconds.max(1e-9),
                reader_version: HOST_READER_VERSION,
                source: None,
                mirror: self.mirror.clone(),
                motions: self.motions.is_some(),
                expressions_by_motion: self.rules.atoms.is_through_motions(),
                rest_turns: 0,
            },
            features: self.features.clone(),
            coefficients: self.coefficients.clone(),
            pose: self.pose.clone(),
            found: self.found.clone(),
            motions: self.motions.clone(),
        })
    }
}

/// A character's rest pose as the base model reads it.
pub struct Rest {
    pub face: crate::face::tracker::TrackedFace,
    /// Whether the detector alone found the face.
    pub detected: bool,
    /// The known face region's fit (None when `Spec::known_roi` is off) and the landmark
    /// model's presence in it.
    pub fit: Option<RoiFit>,
    pub presence: Option<f32>,
}

/// Renders the character at rest with `base` and reads its face: the detector's region
/// when it finds one, else the known region (of the candidate fits around the projected
/// face box, the one where the landmark model is surest). A clear error when neither
/// reads a face: what was tried and what the user can do.
pub fn read_rest(c: &Character, tracker: &mut FaceTracker, camera: &Camera, base: &RenderOptions, spec: &Spec) -> Result<Rest> {
    tracker.reset();
    let img = Renderer::new().render(c, &vec![0.0; c.blendshapes.len()], camera, base)?;
    let mut best: Option<(f32, RoiFit)> = None;
    if spec.known_roi {
        for fit in RoiFit::CANDIDATES {
            if let Some(roi) = camera.face_roi(c, base, fit) {
                let p = tracker.presence_in(&img.frame(), &roi)?;
                if best.is_none_or(|(b, _)| p > b + 1e-3) {
                    best = Some((p, fit));
                }
            }
        }
    }
    let fit = best.map(|(_, f)| f);
    let known = fit.and_then(|f| camera.face_roi(c, base, f));
    let (face, detected) = read_render(tracker, &mut |_| Ok(img.clone()), known.as_ref(), None, true)?;
    let detected = detected == Some(true);
    let face = face.ok_or_else(|| {
        let presence = best.map_or("not measured".to_string(), |(p, _)| format!("{p:.2}"));
        Error::invalid(format!(
            "{} has no face the base model can read: on a {}x{} front render of its head the face detector {} and the landmark model's \
             face presence is {presence} (0.5 needed) in the region the renderer projects. No dataset was made. Check the front view \
             (`byoc render --character <its file> --out front.png`): the character must face +Z with a human-like face (eyes, nose, mouth) \
             in view; a face without those (a robot, an animal) cannot be read by this base model.",
            c.name,
            base.width,
            base.height,
            if detected { "found a face" } else { "found nothing" },
        ))
    })?;
    Ok(Rest { face, detected, fit, presence: best.map(|(p, _)| p) })
}

type Identity = (Option<crate::synth::identity::IdentityWarp>, Neutral);

/// One identity warp per group of samples, each read at rest for its own neutral, the
/// groups shared out among the trackers; a warp whose rest the base model cannot read is
/// left out (its group shows the character as it is, against `plain`).
fn read_identities(c: &Character, trackers: &mut [FaceTracker], spec: &Spec, camera: &Camera, base: &RenderOptions, known: Option<&crate::face::roi::Roi>, plain: &Neutral) -> Result<Vec<Identity>> {
    let groups = n_groups(spec.n);
    let workers = trackers.len();
    let read = |t: &mut FaceTracker, g: usize| -> Result<Identity> {
        let w = crate::synth::identity::IdentityWarp::random(c, spec.identity_warp, &mut Rng::for_item(spec.seed ^ 0x1D5E_7717, g as u64));
        let mut posed = c.pose(&vec![0.0; c.blendshapes.len()])?;
        w.apply(&mut posed);
        let img = Renderer::new().render_posed(c, &posed, camera, base)?;
        let (face, _) = read_render(t, &mut |_| Ok(img.clone()), known, None, false)?;
        Ok(match face {
            Some(f) => (Some(w), Neutral::calibrated((&f).into())?),
            None => (None, plain.clone()),
        })
    };
    // worker k reads groups k, k + workers, ...: the result does not depend on how many
    let parts: Vec<Result<Vec<(usize, Identity)>>> = std::thread::scope(|s| {
        let handles: Vec<_> = trackers.iter_mut().enumerate().map(|(k, t)| s.spawn(move || (k..groups).step_by(workers).map(|g| Ok((g, read(t, g)?))).collect())).collect();
        handles.into_iter().map(|h| h.join().unwrap_or_else(|_| Err(Error::invalid("an identity reader stopped")))).collect()
    });
    let mut all: Vec<(usize, Identity)> = Vec::with_capacity(groups);
    for p in parts {
        all.extend(p?);
    }
    all.sort_by_key(|(g, _)| *g);
    Ok(all.into_iter().map(|(_, i)| i).collect())
}

fn n_groups(n: usize) -> usize {
    n.div_ceil(IDENTITY_GROUP)
}

/// Generates a dataset. `progress(done, total)` is called after each sample.
pub fn generate(c: &Character, tracker: &mut FaceTracker, spec: &Spec, progress: impl FnMut(usize, usize)) -> Result<Dataset> {
    generate_with(c, std::slice::from_mut(tracker), spec, progress)
}

/// The same with several trackers, one thread each (each renders its own samples): samples
/// are independent (every one is read from a fresh tracking state), so the dataset does
/// not depend on how many there are, only the time does.
pub fn generate_with(c: &Character, trackers: &mut [FaceTracker], spec: &Spec, mut progress: impl FnMut(usize, usize)) -> Result<Dataset> {
    spec.validate()?;
    c.validate()?;
    if trackers.is_empty() {
        return Err(Error::invalid("a dataset needs at least one tracker"));
    }
    let names = c.topology();
    let mut rules = spec.rules.compile(&names)?;
    let camera = Camera::front_of_face(c, 1.35);
    let base = RenderOptions { width: spec.size, height: spec.size, ..Default::default() };
    let start = Instant::now();

    // the neutral: the character at rest, straight on
    let rest = read_rest(c, &mut trackers[0], &camera, &base, spec)?;
    let fit = rest.fit;
    let known = |o: &RenderOptions| fit.and_then(|f| camera.face_roi(c, o, f));
    let rest_face = rest.face;
    let neutral = Neutral::calibrated((&rest_face).into())?;
    let anchors = fit.and_then(|_| LandmarkAnchors::pin(c, &camera, &base, &rest_face.landmarks));
    let motions = anchors.as_ref().map(|a| crate::synth::motions::Motions::measure(c, a)).transpose()?.flatten();
    let sides = motions.as_ref().map(|m| crate::synth::sides::Sides::from_motions(&names, m));
    if let Some(m) = motions.as_ref().filter(|_| spec.sampler.by_motion()) {
        rules.read_through(&names, m);
    }
    // one warp per group of samples, each read at rest for its own neutral; a warp whose
    // rest the base model cannot read is left out (its group shows the character as it is)
    let identities = if spec.identity_warp > 0.0 { read_identities(c, trackers, spec, &camera, &base, known(&base).as_ref(), &neutral)? } else { Vec::new() };
    // what the character at rest reads at each head pose, taken out of every sample (the
    // warped identities' too: a warp barely changes it); read as the samples are
    let calibration = {
        let t = &mut trackers[0];
        let rest_posed = c.pose(&vec![0.0; names.len()])?;
        let mut renderer = Renderer::new();
        let mut frames = Vec::with_capacity(REST_TURNS);
        for k in 0..REST_TURNS {
            let o = spec.augment.options(&base, &mut Rng::for_item(spec.seed ^ 0x7E57_7042, k as u64));
            let settled = anchors.as_ref().and_then(|a| a.roi(&rest_posed, &camera, &o));
            let mut render = |region: Option<&crate::face::roi::Roi>| {
                let scissor = region.map(|roi| roi.pixel_bounds(2, o.width, o.height));
                renderer.render_posed(c, &rest_posed, &camera, &RenderOptions { scissor, ..o.clone() })
            };
            if let (Some(f), _) = read_render(t, &mut render, known(&o).as_ref(), settled.as_ref(), false)? {
                frames.push((neutral.features((&f).into())?, [f.pose.yaw, f.pose.pitch, f.pose.roll]));
            }
        }
        // a character read at rest too seldom keeps its offsets as they are
        (frames.len() >= REST_TURNS / 2).then(|| crate::face::pose_calibration::PoseCalibration::fit(&frames)).transpose()?
    };

    let n = spec.n;
    let mut features = vec![0.0f32; n * FEATURE_LEN];
    let mut coefficients = vec![0.0f32; n * names.len()];
    let mut pose = vec![0.0f32; n * 3];
    let mut found = vec![false; n];
    let (mut detected, mut checked) = (0usize, 0usize);
    type Read = (usize, Vec<f32>, Option<(Vec<f32>, [f32; 3])>, Option<bool>);
    // each worker renders a sample and reads it, then takes the next index: rendering is
    // as costly as reading for dense avatars, so neither waits on a single thread of the
    // other; a failure stops the others at their next sample
    let next = std::sync::atomic::AtomicUsize::new(0);
    let stop = std::sync::atomic::AtomicBool::new(false);
    std::thread::scope(|s| -> Result<()> {
        let (rules, camera, base, names, known, anchors, neutral, identities, calibration, next, stop) = (&rules, &camera, &base, &names, &known, &anchors, &neutral, &identities, &calibration, &next, &stop);
        let (rtx, rrx) = std::sync::mpsc::channel::<Result<Read>>();
        for t in trackers.iter_mut() {
            let rtx = rtx.clone();
            s.spawn(move || {
                let mut r = Renderer::new();
                loop {
                    let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    if i >= n || stop.load(std::sync::atomic::Ordering::Relaxed) {
                        break;
                    }
                    let read = (|| {
                        let (coefs, o) = sample_inputs(spec, rules, names, base, i);
                        let mut posed = c.pose(&coefs)?;
                        let (warp, neutral) = match identities.get(i / IDENTITY_GROUP) {
                            Some((w, n)) => (w.as_ref(), n),
                            None => (None, neutral),
                        };
                        if let Some(w) = warp {
                            w.apply(&mut posed);
                        }
                        let settled = anchors.as_ref().and_then(|a| a.roi(&posed, camera, &o));
                        let mut render = |region: Option<&crate::face::roi::Roi>| {
                            let scissor = region.map(|roi| roi.pixel_bounds(2, o.width, o.height));
                            r.render_posed(c, &posed, camera, &RenderOptions { scissor, ..o.clone() })
                        };
                        let (face, seen) = read_render(t, &mut render, known(&o).as_ref(), settled.as_ref(), i % DETECTOR_EVERY == 0)?;
                        let f = match face {
                            Some(f) => {
                                let pose = [f.pose.yaw, f.pose.pitch, f.pose.roll];
                                let mut x = neutral.features((&f).into())?;
                                if let Some(cal) = calibration {
                                    cal.correct(&mut x, pose)?;
                                }
                                Some((x, pose))
                            }
                            None => None,
                        };
                        Ok((i, coefs, f, seen))
                    })();
                    let failed = read.is_err();
                    if failed {
                        stop.store(true, std::sync::atomic::Ordering::Relaxed);
                    }
                    if rtx.send(read).is_err() || failed {
                        break;
                    }
                }
            });
        }
        drop(rtx);
        for done in 1..=n {
            let (i, coefs, face, seen) = rrx.recv().map_err(|_| Error::invalid("the base model stopped before the last sample"))??;
            coefficients[i * names.len()..(i + 1) * names.len()].copy_from_slice(&coefs);
            checked += seen.is_some() as usize;
            detected += (seen == Some(true)) as usize;
            if let Some((x, p)) = face {
                features[i * FEATURE_LEN..(i + 1) * FEATURE_LEN].copy_from_slice(&x);
                pose[i * 3..i * 3 + 3].copy_from_slice(&p);
                found[i] = true;
            }
            progress(done, n);
        }
        Ok(())
    })?;
    let seconds = start.elapsed().as_secs_f64();
    let presence_rate = found.iter().filter(|&&f| f).count() as f64 / n as f64;
    let detection_rate = detected as f64 / checked.max(1) as f64;
    Ok(Dataset {
        manifest: Manifest {
            format_version: FORMAT_VERSION,
            character: c.name.clone(),
            topology: names,
            feature_version: FEATURE_VERSION,
            feature_len: FEATURE_LEN,
            reference: ReferenceFace::builtin().fingerprint(),
            spec: spec.clone(),
            n,
            detection_rate,
            detector_checked: Some(checked),
            presence_rate,
            seconds,
            renders_per_s: n as f64 / seconds,
            reader_version: READER_VERSION,
            source: None,
            mirror: sides.map(|s| s.partners),
            motions: motions.is_some(),
            expressions_by_motion: rules.atoms.is_through_motions(),
            rest_turns: calibration.as_ref().map_or(0, |c| c.frames()),
        },
        features,
        coefficients,
        pose,
        found,
        motions,
    })
}

/// Renders per second of the renderer alone over `n` random samples, on `threads`
/// threads (each with its own buffers; samples are independent).
pub fn render_throughput(c: &Character, spec: &Spec, n: usize, threads: usize) -> Result<f64> {
    let names = c.topology();
    let rules = spec.rules.compile(&names)?;
    let camera = Camera::front_of_face(c, 1.35);
    let base = RenderOptions { width: spec.size, height: spec.size, ..Default::default() };
    let threads = threads.clamp(1, 64);
    let t = Instant::now();
    std::thread::scope(|s| -> Result<()> {
        let handles: Vec<_> = (0..threads)
            .map(|k| {
                let (rules, camera, base, names) = (&rules, &camera, &base, &names);
                s.spawn(move || -> Result<()> {
                    let mut r = Renderer::new();
                    for i in (k..n).step_by(threads) {
                        let (coefs, o) = sample_inputs(spec, rules, names, base, i);
                        r.render(c, &coefs, camera, &o)?;
                    }
                    Ok(())
                })
            })
            .collect();
        for h in handles {
            h.join().map_err(|_| Error::invalid("render thread panicked"))??;
        }
        Ok(())
    })?;
    Ok(n as f64 / t.elapsed().as_secs_f64())
}

/// Datasets whose answers are known, for the model-free tests of what trains on datasets.
#[cfg(test)]
pub(crate) mod synthetic {
    use super::*;

    /// `n` samples of `outputs` blendshapes (names `s0`, `s1`, ...) where every label is a
    /// clamped linear function of 6 hidden factors and the features are a fixed random
    /// embedding of the same factors plus a little noise: an adapter can learn it, and
    /// labels are sparse (about half are 0), so predicting 0 is the trivial predictor to beat.
    pub(crate) fn linear(n: usize, outputs: usize, seed: u64) -> Dataset {
        const FACTORS: usize = 6;
        let mut rng = Rng::new(seed);
        let embed: Vec<f32> = (0..FACTORS * FEATURE_LEN).map(|_| rng.normal() * 0.05).collect();
        let mix: Vec<f32> = (0..FACTORS * outputs).map(|_| rng.normal() * 0.4).collect();
        let mut d = Dataset { manifest: manifest(n, outputs), features: Vec::with_capacity(n * FEATURE_LEN), coefficients: Vec::new(), pose: vec![0.0; n * 3], found: vec![true; n], motions: None };
        for _ in 0..n {
            let z: Vec<f32> = (0..FACTORS).map(|_| rng.normal()).collect();
            for j in 0..FEATURE_LEN {
                d.features.push((0..FACTORS).map(|k| z[k] * embed[k * FEATURE_LEN + j]).sum::<f32>() + rng.normal() * 0.002);
            }
            for o in 0..outputs {
                d.coefficients.push((0..FACTORS).map(|k| z[k] * mix[k * outputs + o]).sum::<f32>().clamp(0.0, 1.0));
            }
        }
        d
    }

    /// `n` samples of blendshapes `names`, each drawn half the time at a random weight,
    /// whose landmark offsets are the sum of each blendshape's motion (`moves[j]`: one
    /// landmark and its offset at full weight) at its weight, plus a little noise: renders
    /// whose motions are known.
    pub(crate) fn moving(n: usize, names: &[&str], moves: &[(usize, glam::Vec3)], seed: u64) -> Dataset {
        let k = names.len();
        let mut d = linear(n, k, seed);
        d.manifest.topology = names.iter().map(|s| s.to_string()).collect();
        let mut rng = Rng::new(seed + 1);
        for i in 0..n {
            let w: Vec<f32> = (0..k).map(|_| if rng.f32() < 0.5 { rng.f32() } else { 0.0 }).collect();
            let x = &mut d.features[i * FEATURE_LEN..(i + 1) * FEATURE_LEN];
            x.iter_mut().for_each(|v| *v = rng.normal() * 0.002);
            for (j, &(at, m)) in moves.iter().enumerate() {
                for a in 0..3 {
                    x[at * 3 + a] += w[j] * m[a];
                }
            }
            d.coefficients[i * k..(i + 1) * k].copy_from_slice(&w);
        }
        d
    }

    fn manifest(n: usize, outputs: usize) -> Manifest {
        Manifest {
            format_version: FORMAT_VERSION,
            character: "synthetic".into(),
            topology: (0..outputs).map(|i| format!("s{i}")).collect(),
            feature_version: FEATURE_VERSION,
            feature_len: FEATURE_LEN,
            reference: ReferenceFace::builtin().fingerprint(),
            spec: Spec::new(n, 1),
            n,
            detection_rate: 1.0,
            detector_checked: Some(n),
            presence_rate: 1.0,
            seconds: 0.0,
            renders_per_s: 0.0,
            reader_version: READER_VERSION,
            source: None,
            mirror: None,
            motions: false,
            expressions_by_motion: false,
            rest_turns: 0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The camera's look is drawn after everything else a sample varies, so datasets made
    /// without it keep their draws; its draws stay in the ranges `Augment::look` gives; a
    /// strength outside 0..=2 is refused.
    #[test]
    fn the_look_leaves_the_other_draws_alone_and_stays_in_its_ranges() {
        let base = RenderOptions::default();
        let (with, without) = (Augment { look: 1.0, ..Augment::default() }, Augment::default());
        for i in 0..200 {
            let (a, b) = (with.options(&base, &mut Rng::for_item(9, i)), without.options(&base, &mut Rng::for_item(9, i)));
            assert_eq!((a.head_rotation, a.light_dir, a.ambient, a.background), (b.head_rotation, b.light_dir, b.ambient, b.background));
            assert!(b.look.is_none());
            let l = a.look.expect("a look of strength 1 varies");
            assert!((0.4f32.exp().recip()..=0.4f32.exp()).contains(&l.gamma) && (0.65..=1.35).contains(&l.contrast), "{l:?}");
            assert!((-0.12..=0.12).contains(&l.brightness) && (0.0..=6.0).contains(&l.noise), "{l:?}");
        }
        for bad in [2.5, -0.1, f32::NAN] {
            let spec = Spec { augment: Augment { look: bad, ..Augment::default() }, ..Spec::new(10, 1) };
            assert!(spec.validate().unwrap_err().to_string().contains("look"), "{bad}");
        }
    }

    /// A host's samples never draw a blendshape that is not an expression (a visibility
    /// toggle, a neutral preset), as `byoc dataset`'s do not; the others are drawn, and a
    /// dataset loaded to be added to keeps the rule.
    #[test]
    fn a_hosts_samples_leave_out_what_is_not_an_expression() {
        let names: Vec<String> = ["Fcl_MTH_A", "Fcl_EYE_Iris_Hide", "Fcl_EYE_Close", "Fcl_ALL_Neutral", "HdieEarRings"].iter().map(|s| s.to_string()).collect();
        let b = DatasetBuilder::new("host", names.clone(), 400, 3).unwrap();
        assert_eq!(b.left_out().keys().cloned().collect::<Vec<_>>(), ["Fcl_ALL_Neutral", "Fcl_EYE_Iris_Hide", "HdieEarRings"]);
        let drawn = |b: &DatasetBuilder| -> Vec<usize> {
            let mut count = vec![0; names.len()];
            for i in 0..400 {
                for (c, v) in count.iter_mut().zip(b.sample(i).unwrap()) {
                    *c += (v > 0.0) as usize;
                }
            }
            count
        };
        let count = drawn(&b);
        assert!(count[0] > 0 && count[2] > 0, "{count:?}");
        assert_eq!((count[1], count[3], count[4]), (0, 0, 0), "{count:?}");
        // the rule is recorded and kept by a dataset loaded to be added to
        let mut d = synthetic::moving(400, &["Fcl_MTH_A", "Fcl_EYE_Iris_Hide", "Fcl_EYE_Close", "Fcl_ALL_Neutral", "HdieEarRings"], &[], 2);
        d.manifest.spec.rules = b.spec.rules.clone();
        assert_eq!(drawn(&DatasetBuilder::from_dataset(&d).unwrap())[1], 0);
    }

    /// Saving over a dataset replaces all of it (another size included) and leaves nothing
    /// beside the folder.
    #[test]
    fn a_dataset_saved_over_another_replaces_it_whole() {
        let root = std::env::temp_dir().join(format!("byoc-dataset-save-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let dir = root.join("data");
        let (a, b) = (synthetic::linear(30, 3, 1), synthetic::linear(50, 3, 2));
        a.save(&dir).unwrap();
        b.save(&dir).unwrap();
        let again = Dataset::load(&dir).unwrap();
        assert_eq!((again.manifest.n, &again.features, &again.coefficients), (50, &b.features, &b.coefficients));
        assert_eq!(std::fs::read_dir(&root).unwrap().count(), 1, "no staging folder is left");
        let _ = std::fs::remove_dir_all(&root);
    }

    #[test]
    fn pooled_datasets_keep_each_split_of_every_part() {
        let (a, b) = (synthetic::linear(50, 3, 1), synthetic::linear(30, 3, 2));
        let p = pooled(&[&a, &b]).unwrap();
        assert_eq!(p.manifest.n, 80);
        assert_eq!(p.manifest.spec.split, [40 + 24, 5 + 3, 5 + 3]);
        assert_eq!((p.features.len(), p.coefficients.len(), p.pose.len(), p.found.len()), (80 * FEATURE_LEN, 80 * 3, 80 * 3, 80));
        // the test split is a's test rows, then b's
        let t = p.range(Split::Test).start;
        assert_eq!(p.label_row(t), a.label_row(a.range(Split::Test).start));
        assert_eq!(p.label_row(t + 5), b.label_row(b.range(Split::Test).start));
        assert_eq!(p.feature_row(0), a.feature_row(0));
        assert_eq!(p.manifest.character, "synthetic+synthetic");
        assert!(pooled(&[]).is_err());
        assert!(pooled(&[&a, &synthetic::linear(20, 4, 3)]).is_err(), "another topology");
    }

    /// A host's dataset has renders and no mesh: a library face of other names is read
    /// under its blendshapes by what the renders of both show each blendshape does.
    #[test]
    fn a_hosts_dataset_reads_library_faces_of_other_names_by_its_renders() {
        use glam::Vec3;
        // the character's mouth opens twice as far as the face's jaw; its lid as far
        let own = synthetic::moving(300, &["Mouth_A", "Lid_L"], &[(152, Vec3::new(0.0, -0.4, 0.1)), (386, Vec3::new(0.0, -0.05, 0.0))], 1);
        let mut face = synthetic::moving(300, &["eyeBlinkLeft", "jawOpen"], &[(386, Vec3::new(0.0, -0.05, 0.0)), (152, Vec3::new(0.0, -0.2, 0.05))], 2);
        face.manifest.character = "face".into();
        let mut b = DatasetBuilder::from_dataset(&own).unwrap();
        let data = b.build().unwrap();
        assert!(b.training_companions(&data).0.is_empty());
        b.set_unmatched(vec![face.clone()]);
        let (sets, skipped) = b.training_companions(&data);
        assert!(skipped.is_empty(), "{skipped:?}");
        assert_eq!(sets.len(), 1);
        let r = &sets[0];
        assert_eq!(r.manifest.topology, own.manifest.topology);
        for i in 0..r.manifest.n {
            let (y, w) = (face.label_row(i), r.label_row(i));
            assert!((w[0] - y[1] / 2.0).abs() < 0.02 && (w[1] - y[0]).abs() < 0.02, "row {i}: {y:?} -> {w:?}");
        }
        // a face whose renders show nothing cannot be read, and says so
        let mut blind = face.clone();
        blind.found.iter_mut().for_each(|f| *f = false);
        b.set_unmatched(vec![blind]);
        let (sets, skipped) = b.training_companions(&data);
        assert!(sets.is_empty() && skipped.len() == 1 && skipped[0].contains("face"), "{skipped:?}");
    }

    /// A host that gives its mesh: the rest landmarks are pinned to the vertices in front
    /// under them, what each blendshape does is measured there, and a library face of other
    /// names is read by it.
    #[test]
    fn a_hosts_mesh_is_pinned_under_the_rest_landmarks_and_reads_the_library_by_its_motions() {
        use glam::{Vec2, Vec3};
        let reference: Vec<Vec3> = ReferenceFace::builtin().points.iter().map(|p| Vec3::from_array(*p)).collect();
        let eyes = reference[33].distance(reference[263]);
        let height = 600u32;
        let landmarks: Vec<Vec2> = reference.iter().map(|p| Vec2::new(300.0, 300.0) + Vec2::new(p.x, -p.y) * (200.0 / eyes)).collect();
        let (jaw, lid) = (Vec3::new(0.0, -0.2, 0.05) * eyes, Vec3::new(0.0, -0.05, 0.0) * eyes);
        // every landmark has a vertex in front (distance 1) and one behind it (the back of
        // the head, distance 2, moving far under every blendshape)
        let v = 2 * reference.len();
        let mut screen: Vec<Vec3> = landmarks.iter().map(|l| Vec3::new(l.x, height as f32 - l.y, 1.0)).collect();
        screen.extend(landmarks.iter().map(|l| Vec3::new(l.x + 0.5, height as f32 - l.y, 2.0)));
        let mut rest = reference.clone();
        rest.extend(reference.iter().map(|p| *p - Vec3::Z * eyes));
        let mut deltas = vec![Vec3::splat(eyes); 2 * v];
        for j in 0..2 {
            deltas[j * v..j * v + v / 2].iter_mut().for_each(|d| *d = Vec3::ZERO);
        }
        deltas[152] = 2.0 * jaw; // Mouth_A opens twice as far as the face's jawOpen
        deltas[v + 386] = lid;
        let own = synthetic::moving(300, &["Mouth_A", "Lid_L"], &[(152, Vec3::new(0.0, -0.4, 0.1)), (386, Vec3::new(0.0, -0.05, 0.0))], 1);
        let mut b = DatasetBuilder::from_dataset(&own).unwrap();
        let refused = b.set_mesh(&screen, &rest, &deltas, true).unwrap_err();
        assert!(refused.to_string().contains("rest pose first"), "{refused}");
        b.rest_landmarks = Some((landmarks.clone(), height));
        // bad input is refused and changes nothing
        assert!(b.set_mesh(&screen[1..], &rest, &deltas, true).is_err(), "lengths");
        assert!(b.set_mesh(&screen, &rest, &deltas[1..], true).is_err(), "lengths");
        let mut nan = rest.clone();
        nan[7].y = f32::NAN;
        assert!(b.set_mesh(&screen, &nan, &deltas, true).is_err(), "NaN");
        let elsewhere: Vec<Vec3> = screen.iter().map(|p| *p + Vec3::new(900.0, 0.0, 0.0)).collect();
        let off = b.set_mesh(&elsewhere, &rest, &deltas, true).unwrap_err();
        assert!(off.to_string().contains("no vertex under them"), "{off}");
        assert!(!b.has_mesh() && b.build().unwrap().motions.is_none());
        assert!(!b.build().unwrap().manifest.expressions_by_motion, "without the mesh, by the names");
        let by_name: Vec<Vec<f32>> = (0..200).map(|i| b.sample(i).unwrap()).collect();

        assert_eq!(b.set_mesh(&screen, &rest, &deltas, true).unwrap(), 2, "both blendshapes move a pinned vertex");
        let data = b.build().unwrap();
        let m = data.motions.clone().expect("measured on the mesh");
        assert!(data.manifest.motions && data.manifest.mirror.is_some());
        // the default sampler draws by the names, mesh or not
        assert!(!data.manifest.expressions_by_motion);
        assert_eq!((0..200).map(|i| b.sample(i).unwrap()).collect::<Vec<_>>(), by_name);
        // `expressions-by-motion`, names that say nothing, no sample added yet: expressions
        // are drawn through the mesh from here on, the open mouth with speech and surprise,
        // the lid with blinks
        let by_motion = crate::synth::sampling::Sampler::parse("expressions-by-motion").unwrap();
        let mut added = own.clone();
        added.manifest.spec.sampler = by_motion.clone();
        let mut empty = added.clone();
        (empty.features.clear(), empty.coefficients.clear(), empty.pose.clear(), empty.found.clear());
        let mut fresh = DatasetBuilder::from_dataset(&empty).unwrap();
        fresh.rest_landmarks = Some((landmarks.clone(), height));
        assert_eq!(fresh.set_mesh(&screen, &rest, &deltas, true).unwrap(), 2);
        assert!(fresh.rules.atoms.is_through_motions());
        let through: Vec<Vec<f32>> = (0..200).map(|i| fresh.sample(i).unwrap()).collect();
        assert!(through != by_name && through.iter().flatten().all(|x| (0.0..=1.0).contains(x)));
        assert!(through.iter().filter(|v| v[0] >= 0.1).count() > 20 && through.iter().filter(|v| v[1] >= 0.1).count() > 5, "both shapes drawn");
        // once samples were added, they keep being drawn as those were
        let mut late = DatasetBuilder::from_dataset(&added).unwrap();
        late.rest_landmarks = Some((landmarks.clone(), height));
        late.set_mesh(&screen, &rest, &deltas, true).unwrap();
        assert!(!late.rules.atoms.is_through_motions() && !late.build().unwrap().manifest.expressions_by_motion);
        // saved with the flag, it goes on drawing them so
        let mut saved = empty.clone();
        saved.motions = Some(m.clone());
        saved.manifest.expressions_by_motion = true;
        assert!(DatasetBuilder::from_dataset(&saved).unwrap().rules.atoms.is_through_motions());
        saved.manifest.expressions_by_motion = false;
        saved.found.push(true);
        assert!(!DatasetBuilder::from_dataset(&saved).unwrap().rules.atoms.is_through_motions(), "drawn by the names before");
        let sizes = m.sizes();
        assert!((sizes[0] - 0.4f32.hypot(0.1)).abs() < 1e-4 && (sizes[1] - 0.05).abs() < 1e-4, "the front vertices, in eye-corner distances: {sizes:?}");
        let mut face = synthetic::moving(300, &["eyeBlinkLeft", "jawOpen"], &[(386, Vec3::new(0.0, -0.05, 0.0)), (152, Vec3::new(0.0, -0.2, 0.05))], 2);
        face.manifest.character = "face".into();
        let at = |i: usize, d: Vec3| (0..reference.len()).map(|k| if k == i { d } else { Vec3::ZERO }).collect::<Vec<_>>();
        face.motions = crate::synth::motions::Motions::from_points(&reference, &[at(386, lid), at(152, jaw)]);
        b.set_unmatched(vec![face.clone()]);
        let (sets, skipped) = b.training_companions(&data);
        assert!(skipped.is_empty() && sets.len() == 1, "{skipped:?}");
        for i in 0..face.manifest.n {
            let (y, w) = (face.label_row(i), sets[0].label_row(i));
            assert!((w[0] - y[1] / 2.0).abs() < 0.02 && (w[1] - y[0]).abs() < 0.02, "row {i}: {y:?} -> {w:?}");
        }
        // kept through a save and a load
        let again = DatasetBuilder::from_dataset(&data).unwrap().build().unwrap();
        assert_eq!((again.motions, again.manifest.mirror), (data.motions, data.manifest.mirror));
    }
}
