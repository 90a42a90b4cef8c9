//! A captured facial performance: ARKit blendshape weights per frame and the head's
//! rotation, read from the morph-weight animation of a glTF head (the way face-capture
//! apps export a take). It is the ground truth of the real-performance benchmark: the
//! weights were measured on a real person, so an adapter that reads the take's frames is
//! scored against what that person's face did.

use std::path::Path;

use glam::Quat;

use crate::face::blendshapes::{arkit_channel, NUM_SCORES};
use crate::error::{Error, Result};

/// Keyframes of a performance, resampled on the morph animation's own key times.
#[derive(Clone, Debug)]
pub struct Performance {
    /// Seconds from the first key.
    pub times: Vec<f32>,
    /// Per frame, the 52 ARKit weights in `blendshapes::NAMES` order (0 where the take
    /// has no such channel).
    pub weights: Vec<[f32; NUM_SCORES]>,
    /// Which of the 52 channels the take records.
    pub recorded: [bool; NUM_SCORES],
    /// Per frame, the head's rotation relative to its first frame.
    pub head: Vec<Quat>,
    /// The node whose mesh the weights drive.
    pub node: usize,
}

impl Performance {
    /// Reads the first morph-weight animation of a glTF/GLB file whose morph targets carry
    /// ARKit names.
    pub fn load(path: &Path) -> Result<Performance> {
        let what = path.display().to_string();
        let plain = crate::synth::character::gltf_plain::read(path)?;
        let (doc, buffers) = (plain.doc, plain.buffers);
        let get = |b: gltf::Buffer| buffers.get(b.index()).map(|d| &d.0[..]);
        let mut found = None;
        'search: for anim in doc.animations() {
            for ch in anim.channels() {
                if ch.target().property() == gltf::animation::Property::MorphTargetWeights {
                    found = Some((anim.index(), ch.index()));
                    break 'search;
                }
            }
        }
        let (ai, ci) = found.ok_or_else(|| Error::invalid(format!("{what}: no morph-weight animation (a captured performance animates its head's blendshapes)")))?;
        let anim = doc.animations().nth(ai).expect("found above");
        let ch = anim.channels().nth(ci).expect("found above");
        let node = ch.target().node();
        let mesh = node.mesh().ok_or_else(|| Error::invalid(format!("{what}: the animated node has no mesh")))?;
        let n_targets = mesh.primitives().next().map(|p| p.morph_targets().len()).unwrap_or(0);
        if n_targets == 0 {
            return Err(Error::invalid(format!("{what}: the animated mesh has no morph targets")));
        }
        let names = crate::synth::character::gltf_io::target_names(&mesh, n_targets);
        let channel: Vec<Option<usize>> = names.iter().map(|n| arkit_channel(n)).collect();
        if channel.iter().flatten().count() < 10 {
            return Err(Error::invalid(format!("{what}: fewer than 10 of its {n_targets} morph targets have ARKit names; a performance must be ARKit-52")));
        }
        let reader = ch.reader(get);
        let times: Vec<f32> = reader.read_inputs().ok_or_else(|| Error::format(&what, "animation without key times"))?.collect();
        let values: Vec<f32> = match reader.read_outputs().ok_or_else(|| Error::format(&what, "animation without values"))? {
            gltf::animation::util::ReadOutputs::MorphTargetWeights(w) => w.into_f32().collect(),
            _ => return Err(Error::format(&what, "morph-weight channel holds other values")),
        };
        let per_key = match ch.sampler().interpolation() {
            gltf::animation::Interpolation::CubicSpline => 3 * n_targets,
            _ => n_targets,
        };
        if times.is_empty() || values.len() != times.len() * per_key || !times.windows(2).all(|w| w[1] >= w[0]) {
            return Err(Error::format(&what, format!("{} key times for {} weight values of {n_targets} targets", times.len(), values.len())));
        }
        let mut recorded = [false; NUM_SCORES];
        for c in channel.iter().flatten() {
            recorded[*c] = true;
        }
        let offset = if per_key == n_targets { 0 } else { n_targets };
        let weights: Vec<[f32; NUM_SCORES]> = values
            .chunks_exact(per_key)
            .map(|key| {
                let mut w = [0.0; NUM_SCORES];
                for (t, c) in channel.iter().enumerate() {
                    if let Some(c) = c {
                        w[*c] = key[offset + t].clamp(0.0, 1.0);
                    }
                }
                w
            })
            .collect();
        if weights.iter().flatten().any(|v| !v.is_finite()) {
            return Err(Error::format(&what, "non-finite weights"));
        }
        let head = head_rotations(&doc, node.index(), &times, get);
        let t0 = times[0];
        Ok(Performance { times: times.iter().map(|t| t - t0).collect(), weights, recorded, head, node: node.index() })
    }

    pub fn len(&self) -> usize {
        self.times.len()
    }

    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }
}

/// The rotation of the nearest animated ancestor of `node` (the head's transform group),
/// sampled at `times` (linear in time, spherical between keys) and made relative to the
/// first frame. Identity when nothing above the mesh rotates.
fn head_rotations<'a>(doc: &'a gltf::Document, node: usize, times: &[f32], get: impl Clone + Fn(gltf::Buffer<'a>) -> Option<&'a [u8]>) -> Vec<Quat> {
    let mut parent = vec![None; doc.nodes().len()];
    for n in doc.nodes() {
        for c in n.children() {
            parent[c.index()] = Some(n.index());
        }
    }
    let mut chain = vec![node];
    while let Some(p) = parent[*chain.last().expect("never empty")] {
        if chain.contains(&p) {
            break;
        }
        chain.push(p);
    }
    // the nearest node up the chain that any animation rotates (capture apps animate the
    // head's transform group in an animation of its own)
    let rotation = chain.iter().find_map(|&n| {
        doc.animations().find_map(|a| a.channels().find(|c| c.target().node().index() == n && c.target().property() == gltf::animation::Property::Rotation))
    });
    let Some(ch) = rotation else { return vec![Quat::IDENTITY; times.len()] };
    let animated = ch.target().node().index();
    // the static rotation of everything above it: turns its local rotations into world ones
    let nodes: Vec<gltf::Node> = doc.nodes().collect();
    let above = chain.iter().skip_while(|&&n| n != animated).skip(1).fold(Quat::IDENTITY, |acc, &n| Quat::from_array(nodes[n].transform().decomposed().1) * acc);
    let reader = ch.reader(get);
    let (Some(keys), Some(gltf::animation::util::ReadOutputs::Rotations(r))) = (reader.read_inputs(), reader.read_outputs()) else {
        return vec![Quat::IDENTITY; times.len()];
    };
    let keys: Vec<f32> = keys.collect();
    let mut quats: Vec<Quat> = r.into_f32().map(|q| Quat::from_array(q).normalize()).collect();
    if ch.sampler().interpolation() == gltf::animation::Interpolation::CubicSpline {
        quats = quats.chunks_exact(3).map(|c| c[1]).collect();
    }
    if keys.len() != quats.len() || keys.is_empty() || quats.iter().any(|q| !q.is_finite()) {
        return vec![Quat::IDENTITY; times.len()];
    }
    let at = |t: f32| -> Quat {
        let i = keys.partition_point(|&k| k <= t);
        if i == 0 {
            return quats[0];
        }
        if i >= keys.len() {
            return quats[keys.len() - 1];
        }
        let (a, b) = (keys[i - 1], keys[i]);
        let f = if b > a { (t - a) / (b - a) } else { 0.0 };
        quats[i - 1].slerp(quats[i], f)
    };
    let first = at(times[0]).inverse();
    times.iter().map(|&t| (above * at(t) * first * above.inverse()).normalize()).collect()
}

/// Scores per-frame predictions (topology order; None where no face was found, which
/// counts as predicting 0) against the take, on the channels it records. Returns the
/// figures and the names of the scored channels.
pub fn score(pred: &[Option<Vec<f32>>], topology: &[String], perf: &Performance) -> Result<(crate::adapter::metrics::Scores, Vec<String>)> {
    if pred.len() != perf.len() {
        return Err(Error::invalid(format!("{} predictions for a take of {} frames", pred.len(), perf.len())));
    }
    let cols: Vec<(usize, usize)> = topology.iter().enumerate().filter_map(|(j, n)| arkit_channel(n).filter(|&k| perf.recorded[k]).map(|k| (j, k))).collect();
    if cols.is_empty() {
        return Err(Error::invalid("none of the topology's blendshapes is a channel the take records"));
    }
    if pred.iter().flatten().any(|p| p.len() != topology.len()) {
        return Err(Error::invalid("a prediction does not have one value per blendshape"));
    }
    let names: Vec<String> = cols.iter().map(|(j, _)| topology[*j].clone()).collect();
    let n = perf.len();
    let y = ndarray::Array2::from_shape_fn((n, cols.len()), |(i, c)| perf.weights[i][cols[c].1]);
    let p = ndarray::Array2::from_shape_fn((n, cols.len()), |(i, c)| pred[i].as_ref().map_or(0.0, |v| v[cols[c].0]));
    let mean = y.mean_axis(ndarray::Axis(0)).ok_or_else(|| Error::invalid("a take without frames"))?;
    Ok((crate::adapter::metrics::score(p.view(), y.view(), mean.view(), &names), names))
}

/// The frames of a performance as the base model reads them, on one character.
pub struct Playback {
    /// Per frame: the expression features (relative to the character's rest pose) and the
    /// head pose (yaw, pitch, roll), None where no face was found.
    pub features: Vec<Option<(Vec<f32>, [f32; 3])>>,
    /// Per frame: MediaPipe's raw blendshape scores (what its own output would be).
    pub raw_scores: Vec<Option<[f32; NUM_SCORES]>>,
    /// What each of the character's blendshapes does to its face (None where its rest
    /// landmarks could not be pinned to the mesh): how its weights are compared with
    /// another character's (`synth::retarget`).
    pub motions: Option<crate::synth::motions::Motions>,
    /// The character at rest turning its head ([`HEAD_TURNS`] frames read as video), as a
    /// performer's head-turn calibration: None where too few of them had a face.
    pub calibration: Option<crate::face::pose_calibration::PoseCalibration>,
    /// Whether `features` have had the calibration taken out ([`Playback::calibrate`]).
    pub calibrated: bool,
}

/// Frames of the head-turn calibration [`play`] reads on the character at rest: a
/// performer's few seconds of looking left, right, up and down and tilting the head.
pub const HEAD_TURNS: usize = 48;

/// The head's angles (yaw, pitch, roll in degrees, as `Augment` draws them) over the
/// head-turn calibration: two yaw sweeps of ±12, four of pitch ±8 and a roll of ±6,
/// out of step so that the three are not read as one.
pub fn head_turn_angles(frames: usize) -> Vec<[f32; 3]> {
    use std::f32::consts::TAU;
    (0..frames)
        .map(|i| {
            let t = i as f32 / frames as f32;
            [12.0 * (TAU * 2.0 * t).sin(), 8.0 * (TAU * 4.0 * t + 1.0).sin(), 6.0 * (TAU * t + 2.0).sin()]
        })
        .collect()
}

/// Version of the folder [`Playback::save`] writes.
pub const PLAYBACK_FORMAT_VERSION: u32 = 1;

impl Playback {
    /// Takes the head-turn calibration out of every frame's features, once: true when they
    /// have it out (now or before), false (and nothing changed) where there is none.
    pub fn calibrate(&mut self) -> Result<bool> {
        let Some(c) = self.calibration.as_ref().filter(|_| !self.calibrated) else { return Ok(self.calibrated) };
        for (x, p) in self.features.iter_mut().flatten() {
            c.correct(x, *p)?;
        }
        self.calibrated = true;
        Ok(true)
    }

    /// Writes what the base model read of the take on one face, with the take's weights,
    /// for analysis outside the program (`tools/adapter_probe.py` scores its what-if
    /// adapters on it): `features.f32` (frames x [`FEATURE_LEN`], zeros where no face was
    /// found), `pose.f32` (frames x 3, degrees), `found.u8`, `weights.f32` (frames x the 52
    /// channels of `blendshapes::NAMES`) and `playback.json` (the format's version, the
    /// take, the face, the channel names, which ones the take records). The folder appears
    /// whole or not at all.
    ///
    /// [`FEATURE_LEN`]: crate::face::features::FEATURE_LEN
    pub fn save(&self, dir: &Path, perf: &Performance, take: &str, face: &str) -> Result<()> {
        use crate::face::features::{FEATURE_LEN, FEATURE_VERSION};
        use crate::util::fsutil::{write_atomic, Staged};
        if self.features.len() != perf.len() {
            return Err(Error::invalid(format!("a playback of {} frames for a take of {}", self.features.len(), perf.len())));
        }
        let mut features = Vec::with_capacity(perf.len() * FEATURE_LEN);
        let mut pose = Vec::with_capacity(perf.len() * 3);
        for f in &self.features {
            match f {
                Some((x, p)) if x.len() == FEATURE_LEN => {
                    features.extend_from_slice(x);
                    pose.extend_from_slice(p);
                }
                Some((x, _)) => return Err(Error::invalid(format!("a frame of {} features, not {FEATURE_LEN}", x.len()))),
                None => {
                    features.extend(std::iter::repeat(0.0).take(FEATURE_LEN));
                    pose.extend([0.0; 3]);
                }
            }
        }
        let bytes = |v: &[f32]| v.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>();
        let weights: Vec<f32> = perf.weights.iter().flatten().copied().collect();
        let names = crate::face::blendshapes::NAMES;
        let meta = serde_json::json!({
            "format_version": PLAYBACK_FORMAT_VERSION,
            "take": take,
            "face": face,
            "frames": perf.len(),
            "feature_version": FEATURE_VERSION,
            "feature_len": FEATURE_LEN,
            "head_turn_calibrated": self.calibrated,
            "channels": names.to_vec(),
            "recorded": names.iter().zip(perf.recorded).filter(|(_, r)| *r).map(|(n, _)| *n).collect::<Vec<_>>(),
        });
        let staged = Staged::new(dir)?;
        write_atomic(&staged.path("features.f32"), &bytes(&features))?;
        write_atomic(&staged.path("pose.f32"), &bytes(&pose))?;
        write_atomic(&staged.path("found.u8"), &self.features.iter().map(|f| f.is_some() as u8).collect::<Vec<_>>())?;
        write_atomic(&staged.path("weights.f32"), &bytes(&weights))?;
        write_atomic(&staged.path("playback.json"), serde_json::to_string_pretty(&meta).map_err(|e| Error::invalid(e.to_string()))?.as_bytes())?;
        staged.commit()
    }
}

/// The character's coefficients for one frame of the take: each blendshape with an ARKit
/// name gets that channel's weight.
pub fn coefficients_on(c: &crate::synth::character::Character, weights: &[f32; NUM_SCORES]) -> Vec<f32> {
    c.blendshapes.iter().map(|b| arkit_channel(&b.name).map_or(0.0, |k| weights[k])).collect()
}

/// Plays the performance on `c` (front view, the take's head rotation), tracks it as video
/// and reads every frame. The neutral is the character's rest pose read from the front:
/// the calibration frame a performer would give. With `save`, every frame is also written
/// there as `NNNN.png` (for a peer to read the same pictures).
pub fn play(c: &crate::synth::character::Character, perf: &Performance, tracker: &mut crate::face::tracker::FaceTracker, size: u32, save: Option<&Path>) -> Result<Playback> {
    use crate::face::features::{Neutral, Reading};
    use crate::synth::render::{Camera, RenderOptions, Renderer};
    let camera = Camera::front_of_face(c, 1.35);
    let mut renderer = Renderer::new();
    let base = RenderOptions { width: size, height: size, ..Default::default() };
    tracker.reset();
    let rest = renderer.render(c, &vec![0.0; c.blendshapes.len()], &camera, &base)?;
    let rest_face = tracker
        .process(&rest.frame())?
        .into_iter()
        .next()
        .ok_or_else(|| Error::invalid(format!("{}: no face found in its rest pose", c.name)))?;
    let neutral = Neutral::calibrated(Reading::from(&rest_face))?;
    let motions = crate::synth::anchors::LandmarkAnchors::pin(c, &camera, &base, &rest_face.landmarks).map(|a| crate::synth::motions::Motions::measure(c, &a)).transpose()?.flatten();
    // the performer's head-turn calibration: the character at rest, turning, as video
    tracker.reset();
    let rest_weights = vec![0.0; c.blendshapes.len()];
    let mut turns = Vec::with_capacity(HEAD_TURNS);
    for [yaw, pitch, roll] in head_turn_angles(HEAD_TURNS) {
        let q = glam::Quat::from_euler(glam::EulerRot::YXZ, yaw.to_radians(), pitch.to_radians(), roll.to_radians());
        let img = renderer.render(c, &rest_weights, &camera, &RenderOptions { head_rotation: q, ..base.clone() })?;
        if let Some(f) = tracker.process(&img.frame())?.into_iter().next() {
            turns.push((neutral.features(Reading::from(&f))?, [f.pose.yaw, f.pose.pitch, f.pose.roll]));
        }
    }
    let calibration = (turns.len() >= HEAD_TURNS / 2).then(|| crate::face::pose_calibration::PoseCalibration::fit(&turns)).transpose()?;
    tracker.reset();
    let mut features = Vec::with_capacity(perf.len());
    let mut raw_scores = Vec::with_capacity(perf.len());
    for (w, q) in perf.weights.iter().zip(&perf.head) {
        let o = RenderOptions { head_rotation: *q, ..base.clone() };
        let img = renderer.render(c, &coefficients_on(c, w), &camera, &o)?;
        if let Some(dir) = save {
            img.save_png(&dir.join(format!("{:04}.png", features.len())))?;
        }
        match tracker.process(&img.frame())?.into_iter().next() {
            Some(f) => {
                features.push(Some((neutral.features(Reading::from(&f))?, [f.pose.yaw, f.pose.pitch, f.pose.roll])));
                raw_scores.push(Some(f.scores));
            }
            None => {
                features.push(None);
                raw_scores.push(None);
            }
        }
    }
    Ok(Playback { features, raw_scores, motions, calibration, calibrated: false })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::face::features::FEATURE_LEN;

    fn take(frames: usize) -> Performance {
        let mut recorded = [true; NUM_SCORES];
        recorded[0] = false;
        let weights = (0..frames).map(|i| std::array::from_fn(|k| if k == 0 { 0.0 } else { (i * NUM_SCORES + k) as f32 / 1000.0 })).collect();
        Performance { times: (0..frames).map(|i| i as f32 / 30.0).collect(), weights, recorded, head: vec![Quat::IDENTITY; frames], node: 0 }
    }

    #[test]
    fn a_saved_playback_holds_every_frame_with_the_takes_weights_and_a_wrong_length_writes_nothing() {
        let root = std::env::temp_dir().join(format!("byoc-playback-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let perf = take(3);
        let frame = |v: f32| Some(((0..FEATURE_LEN).map(|j| v + j as f32).collect::<Vec<f32>>(), [1.0, 2.0, 3.0]));
        let pb = Playback { features: vec![frame(0.5), None, frame(7.0)], raw_scores: vec![None; 3], motions: None, calibration: None, calibrated: false };
        pb.save(&root.join("face"), &perf, "take", "face").unwrap();
        let f32s = |name: &str| std::fs::read(root.join("face").join(name)).unwrap().chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect::<Vec<f32>>();
        let features = f32s("features.f32");
        assert_eq!(features.len(), 3 * FEATURE_LEN);
        assert_eq!((features[1], features[FEATURE_LEN], features[2 * FEATURE_LEN]), (1.5, 0.0, 7.0), "a frame without a face is zeros");
        assert_eq!(f32s("pose.f32"), vec![1.0, 2.0, 3.0, 0.0, 0.0, 0.0, 1.0, 2.0, 3.0]);
        assert_eq!(std::fs::read(root.join("face/found.u8")).unwrap(), vec![1, 0, 1]);
        let weights = f32s("weights.f32");
        assert_eq!(weights.len(), 3 * NUM_SCORES);
        assert_eq!(weights[NUM_SCORES + 5], perf.weights[1][5]);
        let meta: serde_json::Value = serde_json::from_slice(&std::fs::read(root.join("face/playback.json")).unwrap()).unwrap();
        assert_eq!(meta["format_version"], PLAYBACK_FORMAT_VERSION);
        assert_eq!((meta["frames"].as_u64(), meta["feature_len"].as_u64()), (Some(3), Some(FEATURE_LEN as u64)));
        assert_eq!(meta["channels"].as_array().unwrap().len(), NUM_SCORES);
        assert_eq!(meta["recorded"].as_array().unwrap().len(), NUM_SCORES - 1, "the take does not record _neutral");

        let short = Playback { features: vec![frame(0.0)], raw_scores: vec![None], motions: None, calibration: None, calibrated: false };
        assert!(short.save(&root.join("short"), &perf, "take", "short").is_err());
        assert!(!root.join("short").exists(), "nothing written");
        std::fs::remove_dir_all(&root).unwrap();
    }
}
