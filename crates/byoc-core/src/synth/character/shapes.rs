//! Procedural blendshapes for the sample characters, and their topologies.
//!
//! A blendshape is a smooth displacement field around landmark regions: *anchors* are
//! landmarks with a displacement (zero for pins that hold a region still), and every
//! vertex moves by the kernel-weighted mean of the anchor displacements, faded out away
//! from all anchors. Coordinates are the head frame in inter-ocular units (x towards the
//! subject's left, y up, z out of the face). Motions are written once for the subject's
//! left side and mirrored through the reference face's mirror pairs.

use glam::Vec3;

use crate::face::landmarker::NUM_LANDMARKS;
use crate::face::reference::ReferenceFace;

/// Anchors and kernel radius of one motion.
#[derive(Clone, Debug, Default)]
pub struct Motion {
    pub anchors: Vec<(usize, Vec3)>,
    pub radius: f32,
}

impl Motion {
    fn new(radius: f32) -> Motion {
        Motion { anchors: Vec::new(), radius }
    }
    fn mv(mut self, idx: &[usize], d: Vec3) -> Motion {
        self.anchors.extend(idx.iter().map(|&i| (i, d)));
        self
    }
    fn pin(self, idx: &[usize]) -> Motion {
        self.mv(idx, Vec3::ZERO)
    }
    /// Moves each `from` landmark `frac` of the way to its `to` landmark.
    fn towards(mut self, rest: &[Vec3], pairs: &[(usize, usize)], frac: f32) -> Motion {
        self.anchors.extend(pairs.iter().map(|&(a, b)| (a, (rest[b] - rest[a]) * frac)));
        self
    }
    fn merge(mut self, other: Motion) -> Motion {
        self.anchors.extend(other.anchors);
        self
    }
    /// The same motion on the other side of the face.
    pub fn mirrored(&self) -> Motion {
        let m = &ReferenceFace::builtin().mirror;
        Motion { anchors: self.anchors.iter().map(|&(i, d)| (m[i], d * Vec3::new(-1.0, 1.0, 1.0))).collect(), radius: self.radius }
    }
    /// Adds, as pins, the mirror images of the pinned landmarks.
    fn mirror_pins(mut self) -> Motion {
        let m = &ReferenceFace::builtin().mirror;
        let pins: Vec<usize> = self.anchors.iter().filter(|(_, d)| *d == Vec3::ZERO).map(|(i, _)| m[*i]).collect();
        self.anchors.extend(pins.into_iter().map(|i| (i, Vec3::ZERO)));
        self
    }
    fn scaled(&self, k: f32) -> Motion {
        Motion { anchors: self.anchors.iter().map(|&(i, d)| (i, d * k)).collect(), radius: self.radius }
    }

    /// The displacement field: Gaussian radial basis functions on the anchors, weighted
    /// so that every anchor moves exactly by its displacement (pins stay exactly still)
    /// and the motion fades out with distance from all of them.
    pub fn field(&self, rest: &[Vec3]) -> Field {
        // one anchor per landmark: the first mention wins
        let mut seen = std::collections::HashSet::new();
        let anchors: Vec<(usize, Vec3)> = self.anchors.iter().copied().filter(|(i, _)| seen.insert(*i)).collect();
        let n = anchors.len();
        let inv = 1.0 / (self.radius as f64 * self.radius as f64);
        let k = ndarray::Array2::from_shape_fn((n, n), |(a, b)| (-(rest[anchors[a].0].distance_squared(rest[anchors[b].0]) as f64) * inv).exp());
        let d = ndarray::Array2::from_shape_fn((n, 3), |(a, c)| anchors[a].1[c] as f64);
        // a ridge keeps near-coincident anchors with different motions (the lips of a
        // closed mouth) from blowing the weights up; it trades exactness for smoothness
        let w = crate::util::linalg::cholesky_solve(&k, 2e-2, &d).unwrap_or_else(|| ndarray::Array2::zeros((n, 3)));
        Field {
            centres: anchors.iter().map(|(i, _)| rest[*i]).collect(),
            weights: (0..n).map(|a| Vec3::new(w[[a, 0]] as f32, w[[a, 1]] as f32, w[[a, 2]] as f32)).collect(),
            inv_r2: inv as f32,
            max_len: anchors.iter().map(|(_, d)| d.length()).fold(0.0, f32::max),
            exact: anchors.iter().copied().collect(),
        }
    }
}

/// A motion's displacement field, ready to evaluate.
pub struct Field {
    centres: Vec<Vec3>,
    weights: Vec<Vec3>,
    inv_r2: f32,
    /// No vertex moves further than the furthest-moving anchor (RBF overshoot guard).
    max_len: f32,
    /// Anchor landmark -> its displacement, applied exactly to vertices of that landmark.
    exact: std::collections::HashMap<usize, Vec3>,
}

impl Field {
    /// Displacement of a vertex at rest position `v`. `landmark` names the landmark the
    /// vertex stands for, if any: an anchor's own vertices move exactly as the anchor
    /// does, which keeps the two lips of a closed mouth apart when only one moves.
    pub fn at(&self, v: Vec3, landmark: Option<usize>) -> Vec3 {
        if let Some(d) = landmark.and_then(|i| self.exact.get(&i)) {
            return *d;
        }
        let d: Vec3 = self.centres.iter().zip(&self.weights).map(|(c, w)| *w * (-(c.distance_squared(v)) * self.inv_r2).exp()).sum();
        d.clamp_length_max(self.max_len)
    }
}

// Landmark groups (MediaPipe indices), subject's left side unless named otherwise.
const L_UPPER_LID: [usize; 7] = [398, 384, 385, 386, 387, 388, 466];
const L_LOWER_LID: [usize; 7] = [382, 381, 380, 374, 373, 390, 249];
/// The outer and inner corners of the subject's left eye; the right's are their mirror
/// images (the portrait's eyeballs move with them).
pub const L_EYE_CORNERS: [usize; 2] = [362, 263];
const L_BROW_INNER: [usize; 4] = [336, 296, 285, 295];
const L_BROW_OUTER: [usize; 6] = [334, 293, 300, 282, 283, 276];
const UPPER_LIP_OUTER: [usize; 11] = [61, 185, 40, 39, 37, 0, 267, 269, 270, 409, 291];
const LOWER_LIP_OUTER: [usize; 9] = [146, 91, 181, 84, 17, 314, 405, 321, 375];
const UPPER_LIP_INNER: [usize; 9] = [191, 80, 81, 82, 13, 312, 311, 310, 415];
const LOWER_LIP_INNER: [usize; 9] = [95, 88, 178, 87, 14, 317, 402, 318, 324];
const L_UPPER_LIP: [usize; 7] = [267, 269, 270, 409, 312, 311, 310];
const L_LOWER_LIP: [usize; 6] = [314, 405, 321, 317, 402, 318];
const L_CORNER: [usize; 3] = [291, 308, 415];
const CENTER_LIPS: [usize; 4] = [0, 13, 14, 17];
const NOSE: [usize; 8] = [1, 4, 5, 6, 168, 197, 195, 2];
const FOREHEAD: [usize; 5] = [10, 151, 9, 109, 338];

/// Landmarks whose rest position falls in a box (head frame), for regions like cheeks
/// and jaw where a geometric selection is clearer than a list.
fn region(rest: &[Vec3], x: (f32, f32), y: (f32, f32)) -> Vec<usize> {
    (0..NUM_LANDMARKS).filter(|&i| (x.0..=x.1).contains(&rest[i].x) && (y.0..=y.1).contains(&rest[i].y)).collect()
}

fn all_lips() -> Vec<usize> {
    [&UPPER_LIP_OUTER[..], &LOWER_LIP_OUTER, &UPPER_LIP_INNER, &LOWER_LIP_INNER, &[78, 308]].concat()
}

/// The motion library: named primitive motions, left-side ones with `_l`, their mirror
/// images with `_r`.
pub fn primitive(name: &str, rest: &[Vec3]) -> Option<Motion> {
    if let Some(base) = name.strip_suffix("_r") {
        return primitive(&format!("{base}_l"), rest).map(|m| m.mirrored());
    }
    let v = Vec3::new;
    let l_lids: Vec<usize> = [&L_UPPER_LID[..], &L_LOWER_LID, &L_EYE_CORNERS].concat();
    let l_brow: Vec<usize> = [&L_BROW_INNER[..], &L_BROW_OUTER].concat();
    let lower_jaw = |rest: &[Vec3]| -> Vec<(usize, f32)> {
        // everything below the mouth, weighted by depth below it and nearness to the chin
        let mouth_y = rest[13].y;
        let mut out: Vec<(usize, f32)> = (0..NUM_LANDMARKS)
            .filter(|&i| rest[i].y < mouth_y - 0.1)
            .map(|i| {
                let depth = ((mouth_y - rest[i].y) / 0.45).clamp(0.0, 1.0).sqrt();
                let side = (1.0 - (rest[i].x.abs() - 0.3) / 0.6).clamp(0.15, 1.0);
                (i, depth * side)
            })
            .collect();
        out.extend(LOWER_LIP_OUTER.iter().chain(&LOWER_LIP_INNER).map(|&i| (i, 1.0)));
        out
    };
    let upper_face: Vec<usize> = [&UPPER_LIP_OUTER[1..10], &UPPER_LIP_INNER, &NOSE].concat();
    let cheek_l = region(rest, (0.32, 0.75), (-0.6, -0.2));
    let m = match name {
        // --- eyes ---
        "blink_l" => Motion::new(0.09).towards(rest, &pairs(&L_UPPER_LID, &L_LOWER_LID), 0.95).pin(&L_LOWER_LID).pin(&L_EYE_CORNERS).pin(&l_brow),
        "squint_l" => Motion::new(0.09)
            .towards(rest, &pairs(&L_LOWER_LID, &L_UPPER_LID), 0.35)
            .towards(rest, &pairs(&L_UPPER_LID, &L_LOWER_LID), 0.12)
            .pin(&L_EYE_CORNERS)
            .pin(&l_brow),
        "wide_l" => Motion::new(0.1).mv(&L_UPPER_LID, v(0.0, 0.07, 0.0)).mv(&l_brow, v(0.0, 0.025, 0.0)).pin(&L_LOWER_LID).pin(&L_EYE_CORNERS),
        "look_up_l" => Motion::new(0.08).mv(&L_UPPER_LID, v(0.0, 0.04, 0.0)).mv(&L_LOWER_LID, v(0.0, 0.025, 0.0)).pin(&L_EYE_CORNERS),
        "look_down_l" => Motion::new(0.08).towards(rest, &pairs(&L_UPPER_LID, &L_LOWER_LID), 0.45).mv(&L_LOWER_LID, v(0.0, -0.015, 0.0)).pin(&L_EYE_CORNERS),
        "look_out_l" => Motion::new(0.08).mv(&L_UPPER_LID[1..6], v(0.035, 0.01, 0.0)).mv(&L_LOWER_LID[1..6], v(0.035, -0.005, 0.0)).pin(&L_EYE_CORNERS),
        "look_in_l" => Motion::new(0.08).mv(&L_UPPER_LID[1..6], v(-0.035, -0.005, 0.0)).mv(&L_LOWER_LID[1..6], v(-0.035, 0.01, 0.0)).pin(&L_EYE_CORNERS),
        "lower_lid_down_l" => Motion::new(0.08).mv(&L_LOWER_LID, v(0.0, -0.04, 0.0)).pin(&L_UPPER_LID).pin(&L_EYE_CORNERS),
        // --- brows ---
        "brow_down_l" => Motion::new(0.16).mv(&L_BROW_INNER, v(-0.04, -0.08, 0.0)).mv(&L_BROW_OUTER, v(-0.01, -0.06, 0.0)).pin(&l_lids).pin(&FOREHEAD),
        "brow_outer_up_l" => Motion::new(0.14).mv(&L_BROW_OUTER, v(0.0, 0.1, 0.0)).pin(&L_BROW_INNER[..2]).pin(&l_lids),
        "brow_inner_up_l" => Motion::new(0.14).mv(&L_BROW_INNER, v(0.0, 0.1, 0.0)).pin(&L_BROW_OUTER[2..]).pin(&l_lids),
        "brow_squeeze_l" => Motion::new(0.14).mv(&L_BROW_INNER, v(-0.06, -0.01, 0.0)).pin(&L_BROW_OUTER[2..]).pin(&l_lids).pin(&[168, 6]),
        // --- mouth, one side ---
        "smile_l" => Motion::new(0.14)
            .mv(&L_CORNER, v(0.1, 0.11, -0.03))
            .mv(&[409, 375], v(0.06, 0.07, -0.02))
            .mv(&cheek_l, v(0.01, 0.045, 0.01))
            .pin(&CENTER_LIPS)
            .pin(&NOSE),
        "frown_l" => Motion::new(0.14).mv(&L_CORNER, v(0.015, -0.1, 0.0)).mv(&[375, 321], v(0.01, -0.05, 0.0)).pin(&CENTER_LIPS).pin(&NOSE),
        "dimple_l" => Motion::new(0.12).mv(&L_CORNER, v(0.04, 0.01, -0.08)).pin(&CENTER_LIPS).pin(&NOSE),
        "stretch_l" => Motion::new(0.15).mv(&L_CORNER, v(0.12, -0.045, -0.02)).mv(&[409, 375], v(0.06, -0.02, 0.0)).pin(&CENTER_LIPS).pin(&NOSE),
        "press_l" => Motion::new(0.1).mv(&L_UPPER_LIP, v(0.0, -0.03, -0.01)).mv(&L_LOWER_LIP, v(0.0, 0.03, -0.01)).pin(&L_CORNER[..1]).pin(&NOSE),
        "lower_down_l" => Motion::new(0.12).mv(&L_LOWER_LIP, v(0.0, -0.11, 0.0)).pin(&L_UPPER_LIP).pin(&[291, 61, 0, 13]).pin(&region(rest, (0.0, 0.4), (-1.4, -1.05))),
        "upper_up_l" => Motion::new(0.12).mv(&L_UPPER_LIP, v(0.0, 0.09, 0.01)).pin(&L_LOWER_LIP).pin(&[291, 61, 17, 14]).pin(&NOSE[..4]),
        "cheek_squint_l" => Motion::new(0.16).mv(&cheek_l, v(0.0, 0.07, 0.01)).mv(&L_LOWER_LID, v(0.0, 0.025, 0.0)).pin(&L_UPPER_LID).pin(&L_CORNER).pin(&NOSE),
        "sneer_l" => Motion::new(0.1).mv(&region(rest, (0.08, 0.3), (-0.55, -0.3)), v(0.01, 0.05, 0.0)).mv(&L_UPPER_LIP[..3], v(0.0, 0.03, 0.0)).pin(&NOSE[..3]).pin(&L_LOWER_LIP),
        "nostril_flare_l" => Motion::new(0.08).mv(&region(rest, (0.12, 0.3), (-0.55, -0.35)), v(0.04, 0.0, 0.0)).pin(&NOSE).pin(&L_UPPER_LIP),
        "cheek_out_l" => Motion::new(0.18).mv(&cheek_l, v(0.09, 0.0, 0.05)).mv(&L_CORNER[..1], v(0.025, 0.0, 0.0)).pin(&NOSE).pin(&l_lids),
        "cheek_in_l" => Motion::new(0.18).mv(&cheek_l, v(-0.07, 0.0, -0.05)).pin(&NOSE).pin(&l_lids).pin(&CENTER_LIPS),
        "jaw_side_l" => {
            let mut m = Motion::new(0.25).pin(&upper_face);
            for (i, w) in lower_jaw(rest) {
                m.anchors.push((i, v(0.13 * w, 0.0, 0.0)));
            }
            m
        }
        "corner_up_l" => Motion::new(0.07).mv(&L_CORNER, v(0.0, 0.07, 0.0)).pin(&[409, 375, 270, 321]),
        // --- mouth, both sides ---
        "jaw_open" | "jaw_forward" => {
            let d = if name == "jaw_open" { v(0.0, -0.38, -0.08) } else { v(0.0, 0.0, 0.11) };
            let mut m = Motion::new(0.25).pin(&upper_face).pin(&region(rest, (-1.0, 1.0), (-0.45, 0.2)));
            for (i, w) in lower_jaw(rest) {
                m.anchors.push((i, d * w));
            }
            m.mv(&[61, 291, 78, 308], d * 0.45)
        }
        "mouth_close" => Motion::new(0.1).mv(&UPPER_LIP_INNER, v(0.0, -0.035, 0.0)).mv(&LOWER_LIP_INNER, v(0.0, 0.035, 0.0)).pin(&NOSE),
        "pucker" => Motion::new(0.14)
            .mv(&L_CORNER, v(-0.12, 0.0, 0.06))
            .merge(Motion::new(0.14).mv(&L_CORNER, v(-0.12, 0.0, 0.06)).mirrored())
            .mv(&CENTER_LIPS, v(0.0, 0.0, 0.09))
            .pin(&NOSE),
        "funnel" => Motion::new(0.14)
            .mv(&UPPER_LIP_INNER[3..6], v(0.0, 0.05, 0.08))
            .mv(&LOWER_LIP_INNER[3..6], v(0.0, -0.06, 0.08))
            .mv(&[291, 308], v(-0.07, 0.0, 0.05))
            .mv(&[61, 78], v(0.07, 0.0, 0.05))
            .pin(&NOSE),
        "mouth_side_l" => Motion::new(0.16).mv(&all_lips(), v(0.13, 0.0, 0.0)).pin(&NOSE).pin(&region(rest, (-0.3, 0.3), (-1.4, -1.1))),
        "roll_lower" => Motion::new(0.1).mv(&LOWER_LIP_OUTER, v(0.0, 0.045, -0.07)).mv(&LOWER_LIP_INNER, v(0.0, 0.0, -0.06)).pin(&UPPER_LIP_OUTER).pin(&[152, 175]),
        "roll_upper" => Motion::new(0.1).mv(&UPPER_LIP_OUTER[1..10], v(0.0, -0.04, -0.06)).mv(&UPPER_LIP_INNER, v(0.0, 0.0, -0.05)).pin(&LOWER_LIP_OUTER).pin(&NOSE),
        "shrug_lower" => Motion::new(0.16).mv(&LOWER_LIP_OUTER, v(0.0, 0.06, 0.02)).mv(&region(rest, (-0.25, 0.25), (-1.3, -0.95)), v(0.0, 0.07, 0.02)).pin(&UPPER_LIP_OUTER),
        "shrug_upper" => Motion::new(0.1).mv(&UPPER_LIP_OUTER[2..9], v(0.0, 0.055, 0.01)).pin(&LOWER_LIP_OUTER).pin(&NOSE[..4]),
        "cheek_puff" => primitive("cheek_out_l", rest)?.merge(primitive("cheek_out_r", rest)?),
        "tongue_out" => primitive("jaw_open", rest)?.scaled(0.3).merge(Motion::new(0.1).mv(&LOWER_LIP_OUTER[2..7], v(0.0, -0.06, 0.07))),
        "chin_raise" => Motion::new(0.18).mv(&region(rest, (-0.3, 0.3), (-1.35, -1.0)), v(0.0, 0.08, 0.02)).pin(&LOWER_LIP_INNER).pin(&UPPER_LIP_OUTER),
        "nose_wrinkle" => primitive("sneer_l", rest)?.merge(primitive("sneer_r", rest)?).mv(&[6, 168], v(0.0, -0.03, 0.0)),
        _ => return None,
    };
    Some(m)
}

fn pairs(a: &[usize], b: &[usize]) -> Vec<(usize, usize)> {
    a.iter().copied().zip(b.iter().copied()).collect()
}

/// A blendshape of a sample topology: its name and the primitive motions it mixes.
pub struct ShapeDef {
    pub name: String,
    pub parts: Vec<(String, f32)>,
}

impl ShapeDef {
    /// The blendshape as one displacement field on the face at `rest`: its parts' fields,
    /// weighted. Err: the name of a part no motion is known for.
    pub fn field(&self, rest: &[Vec3]) -> std::result::Result<ShapeField, String> {
        let parts = self.parts.iter().map(|(p, w)| part_motion(p, rest).map(|m| (m.field(rest), *w)).ok_or_else(|| p.clone())).collect::<std::result::Result<_, _>>()?;
        Ok(ShapeField(parts))
    }
}

/// How far a full look turns the iris, in inter-ocular units: an eyeball about 24 mm
/// across turned some 30 degrees sideways or 25 up or down moves the iris 5-6 mm, on a face
/// whose outer eye corners are about 95 mm apart.
const IRIS_TRAVEL: (f32, f32) = (0.062, 0.05);

impl ShapeDef {
    /// Where the blendshape at full weight moves each iris ([subject's right, left]; head
    /// frame, inter-ocular units): only the gaze motions turn the eyes.
    pub fn iris_shift(&self) -> [Vec3; 2] {
        let mut out = [Vec3::ZERO; 2];
        for (part, w) in &self.parts {
            let (base, left) = match (part.strip_suffix("_l"), part.strip_suffix("_r")) {
                (Some(b), _) => (b, true),
                (_, Some(b)) => (b, false),
                _ => continue,
            };
            // the left eye's outward direction is +x, the right's -x
            let out_x = if left { 1.0 } else { -1.0 };
            let d = match base {
                "look_up" => Vec3::new(0.0, IRIS_TRAVEL.1, 0.0),
                "look_down" => Vec3::new(0.0, -IRIS_TRAVEL.1, 0.0),
                "look_out" => Vec3::new(out_x * IRIS_TRAVEL.0, 0.0, 0.0),
                "look_in" => Vec3::new(-out_x * IRIS_TRAVEL.0, 0.0, 0.0),
                _ => continue,
            };
            out[left as usize] += d * *w;
        }
        out
    }
}

/// A blendshape's displacement field ([`ShapeDef::field`]).
pub struct ShapeField(Vec<(Field, f32)>);

impl ShapeField {
    pub fn at(&self, v: Vec3, landmark: Option<usize>) -> Vec3 {
        self.0.iter().map(|(f, w)| f.at(v, landmark) * *w).sum()
    }
}

fn def(name: impl Into<String>, parts: &[(&str, f32)]) -> ShapeDef {
    ShapeDef { name: name.into(), parts: parts.iter().map(|(p, w)| (p.to_string(), *w)).collect() }
}

/// ARKit's 52 blendshapes (names and order as Apple lists them) on the motion library.
fn arkit() -> Vec<ShapeDef> {
    let s = |n: &str, p: &str| def(n, &[(p, 1.0)]);
    vec![
        s("browDownLeft", "brow_down_l"),
        s("browDownRight", "brow_down_r"),
        def("browInnerUp", &[("brow_inner_up_l", 1.0), ("brow_inner_up_r", 1.0)]),
        s("browOuterUpLeft", "brow_outer_up_l"),
        s("browOuterUpRight", "brow_outer_up_r"),
        s("cheekPuff", "cheek_puff"),
        s("cheekSquintLeft", "cheek_squint_l"),
        s("cheekSquintRight", "cheek_squint_r"),
        s("eyeBlinkLeft", "blink_l"),
        s("eyeBlinkRight", "blink_r"),
        s("eyeLookDownLeft", "look_down_l"),
        s("eyeLookDownRight", "look_down_r"),
        s("eyeLookInLeft", "look_in_l"),
        s("eyeLookInRight", "look_in_r"),
        s("eyeLookOutLeft", "look_out_l"),
        s("eyeLookOutRight", "look_out_r"),
        s("eyeLookUpLeft", "look_up_l"),
        s("eyeLookUpRight", "look_up_r"),
        s("eyeSquintLeft", "squint_l"),
        s("eyeSquintRight", "squint_r"),
        s("eyeWideLeft", "wide_l"),
        s("eyeWideRight", "wide_r"),
        s("jawForward", "jaw_forward"),
        s("jawLeft", "jaw_side_l"),
        s("jawOpen", "jaw_open"),
        s("jawRight", "jaw_side_r"),
        s("mouthClose", "mouth_close"),
        s("mouthDimpleLeft", "dimple_l"),
        s("mouthDimpleRight", "dimple_r"),
        s("mouthFrownLeft", "frown_l"),
        s("mouthFrownRight", "frown_r"),
        s("mouthFunnel", "funnel"),
        s("mouthLeft", "mouth_side_l"),
        s("mouthLowerDownLeft", "lower_down_l"),
        s("mouthLowerDownRight", "lower_down_r"),
        s("mouthPressLeft", "press_l"),
        s("mouthPressRight", "press_r"),
        s("mouthPucker", "pucker"),
        s("mouthRight", "mouth_side_r"),
        s("mouthRollLower", "roll_lower"),
        s("mouthRollUpper", "roll_upper"),
        s("mouthShrugLower", "shrug_lower"),
        s("mouthShrugUpper", "shrug_upper"),
        s("mouthSmileLeft", "smile_l"),
        s("mouthSmileRight", "smile_r"),
        s("mouthStretchLeft", "stretch_l"),
        s("mouthStretchRight", "stretch_r"),
        s("mouthUpperUpLeft", "upper_up_l"),
        s("mouthUpperUpRight", "upper_up_r"),
        s("noseSneerLeft", "sneer_l"),
        s("noseSneerRight", "sneer_r"),
        s("tongueOut", "tongue_out"),
    ]
}

/// Local motions for the finer topologies: small regions around single lip, brow and
/// lid landmarks, each moving on its own.
fn local_segments() -> Vec<(String, usize, Vec3, f32)> {
    let mut v = Vec::new();
    for (k, &i) in UPPER_LIP_OUTER[1..10].iter().enumerate() {
        v.push((format!("MTH_UpperLip_Up_{k}"), i, Vec3::new(0.0, 0.05, 0.0), 0.06));
    }
    for (k, &i) in LOWER_LIP_OUTER.iter().enumerate() {
        v.push((format!("MTH_LowerLip_Down_{k}"), i, Vec3::new(0.0, -0.05, 0.0), 0.06));
    }
    for (k, &i) in [70, 63, 105, 66, 107, 336, 296, 334, 293, 300].iter().enumerate() {
        v.push((format!("BRW_Segment_Up_{k}"), i, Vec3::new(0.0, 0.06, 0.0), 0.07));
    }
    for (k, &i) in [160, 159, 158, 385, 386, 387].iter().enumerate() {
        v.push((format!("EYE_UpperLid_Up_{k}"), i, Vec3::new(0.0, 0.035, 0.0), 0.05));
    }
    for (k, &i) in [144, 145, 153, 380, 374, 373].iter().enumerate() {
        v.push((format!("EYE_LowerLid_Down_{k}"), i, Vec3::new(0.0, -0.03, 0.0), 0.05));
    }
    v.push(("MTH_Chin_Dimple".to_string(), 199, Vec3::new(0.0, 0.03, -0.04), 0.1));
    for (k, &i) in [205, 187, 123, 425, 411, 352].iter().enumerate() {
        v.push((format!("CHK_Spot_Out_{k}"), i, Vec3::new(0.0, 0.0, 0.07), 0.09));
    }
    v
}

/// The sample topologies, by name. Each is an ordered list of blendshape names and
/// the motions behind them; names and order differ on purpose.
pub fn topology(name: &str) -> Option<Vec<ShapeDef>> {
    let t = match name {
        // 25, in a compact dotted style
        "simple25" => vec![
            def("mouth.open", &[("jaw_open", 1.0)]),
            def("mouth.smile.L", &[("smile_l", 1.0)]),
            def("mouth.smile.R", &[("smile_r", 1.0)]),
            def("mouth.frown.L", &[("frown_l", 1.0)]),
            def("mouth.frown.R", &[("frown_r", 1.0)]),
            def("mouth.wide", &[("stretch_l", 1.0), ("stretch_r", 1.0)]),
            def("mouth.pucker", &[("pucker", 1.0)]),
            def("mouth.funnel", &[("funnel", 1.0)]),
            def("mouth.shift.L", &[("mouth_side_l", 1.0)]),
            def("mouth.shift.R", &[("mouth_side_r", 1.0)]),
            def("lip.upper.up", &[("upper_up_l", 1.0), ("upper_up_r", 1.0)]),
            def("lip.lower.down", &[("lower_down_l", 1.0), ("lower_down_r", 1.0)]),
            def("lips.press", &[("press_l", 1.0), ("press_r", 1.0)]),
            def("cheeks.puff", &[("cheek_puff", 1.0)]),
            def("eye.close.L", &[("blink_l", 1.0)]),
            def("eye.close.R", &[("blink_r", 1.0)]),
            def("eye.squint.L", &[("squint_l", 1.0)]),
            def("eye.squint.R", &[("squint_r", 1.0)]),
            def("eye.wide.L", &[("wide_l", 1.0)]),
            def("eye.wide.R", &[("wide_r", 1.0)]),
            def("brow.raise.L", &[("brow_outer_up_l", 1.0), ("brow_inner_up_l", 1.0)]),
            def("brow.raise.R", &[("brow_outer_up_r", 1.0), ("brow_inner_up_r", 1.0)]),
            def("brow.lower.L", &[("brow_down_l", 1.0)]),
            def("brow.lower.R", &[("brow_down_r", 1.0)]),
            def("nose.wrinkle", &[("nose_wrinkle", 1.0)]),
        ],
        "arkit52" => arkit(),
        // 66: ARKit names with a Unity FBX-import prefix, plus 14 more motions
        "unity66" => {
            let mut v: Vec<ShapeDef> = arkit().into_iter().map(|d| ShapeDef { name: format!("blendShape1.{}", d.name), parts: d.parts }).collect();
            for (n, p) in [
                ("browSqueezeLeft", "brow_squeeze_l"),
                ("browSqueezeRight", "brow_squeeze_r"),
                ("noseFlareLeft", "nostril_flare_l"),
                ("noseFlareRight", "nostril_flare_r"),
                ("cheekSuckLeft", "cheek_in_l"),
                ("cheekSuckRight", "cheek_in_r"),
                ("cheekPuffLeft", "cheek_out_l"),
                ("cheekPuffRight", "cheek_out_r"),
                ("mouthCornerUpLeft", "corner_up_l"),
                ("mouthCornerUpRight", "corner_up_r"),
                ("eyeLowerLidDownLeft", "lower_lid_down_l"),
                ("eyeLowerLidDownRight", "lower_lid_down_r"),
                ("chinRaise", "chin_raise"),
                ("noseWrinkle", "nose_wrinkle"),
            ] {
                v.push(def(format!("blendShape1.{n}"), &[(p, 1.0)]));
            }
            v
        }
        // 113: VRoid-style names on a mesh called Face, ARKit-like motions in another
        // order plus local segment motions
        "vroid113" => {
            let prefix = "Face.M_F00_000_Fcl_";
            let mut v: Vec<ShapeDef> = Vec::new();
            let mut ark = arkit();
            ark.reverse();
            for d in ark {
                v.push(ShapeDef { name: format!("{prefix}ARK_{}", d.name), parts: d.parts });
            }
            for (n, p) in [
                ("BRW_Squeeze_L", "brow_squeeze_l"),
                ("BRW_Squeeze_R", "brow_squeeze_r"),
                ("NOS_Flare_L", "nostril_flare_l"),
                ("NOS_Flare_R", "nostril_flare_r"),
                ("CHK_Suck_L", "cheek_in_l"),
                ("CHK_Suck_R", "cheek_in_r"),
                ("CHK_Puff_L", "cheek_out_l"),
                ("CHK_Puff_R", "cheek_out_r"),
                ("MTH_CornerUp_L", "corner_up_l"),
                ("MTH_CornerUp_R", "corner_up_r"),
                ("EYE_LowerLid_Down_L", "lower_lid_down_l"),
                ("EYE_LowerLid_Down_R", "lower_lid_down_r"),
                ("MTH_ChinRaise", "chin_raise"),
                ("NOS_Wrinkle", "nose_wrinkle"),
            ] {
                v.push(def(format!("{prefix}{n}"), &[(p, 1.0)]));
            }
            for (n, ..) in local_segments() {
                v.push(def(format!("{prefix}{n}"), &[(&format!("local:{n}"), 1.0)]));
            }
            v
        }
        _ => return None,
    };
    Some(t)
}

pub const SAMPLE_TOPOLOGIES: &[&str] = &["simple25", "arkit52", "unity66", "vroid113"];

/// Resolves a part name to its motion (library primitives and `local:` segments).
/// Half the width of a relaxed adult mouth (corner to corner about 5.5 cm) in
/// inter-ocular units (outer eye corners about 9.5 cm apart).
const RELAXED_MOUTH_HALF_WIDTH: f32 = 0.29;

/// The face of a portrait with its expression taken out: lips closed (the jaw rises to
/// meet the upper lip, which comes down a little), mouth corners lowered to the lip line
/// and drawn in to a relaxed width. Sample characters are made from photos that smile or
/// speak; their rest pose must be neutral, or "0" means a smile for every blendshape. Only
/// moves towards neutral: a closed mouth, and corners already low and narrow, stay.
pub fn neutralize(rest: &[Vec3]) -> Vec<Vec3> {
    let v = Vec3::new;
    let mut m = Motion::new(0.2);
    // each inner lip pair meets: the lower lip rises 70% of its gap, the upper falls 30%
    for (&u, &l) in UPPER_LIP_INNER.iter().zip(&LOWER_LIP_INNER) {
        let gap = (rest[u].y - rest[l].y).max(0.0);
        m.anchors.push((u, v(0.0, -0.3 * gap, 0.0)));
        m.anchors.push((l, v(0.0, 0.7 * gap, 0.0)));
    }
    let gap = (rest[13].y - rest[14].y).max(0.0);
    // the corners: to the lip line, no wider than relaxed (and the same for their inner points)
    let line = (rest[13].y - 0.3 * gap + rest[14].y + 0.7 * gap) * 0.5;
    let centre_x = (rest[13].x + rest[14].x) * 0.5;
    for (outer, inner, side) in [(61usize, 78usize, -1.0f32), (291, 308, 1.0)] {
        let p = rest[outer];
        let half = ((p.x - centre_x) * side).min(RELAXED_MOUTH_HALF_WIDTH);
        let target = v(centre_x + side * half, p.y.min(line), p.z);
        let d = (target - p).clamp_length_max(0.2);
        m.anchors.push((outer, d));
        m.anchors.push((inner, d));
    }
    // the outer lips follow their inner ones, the chin and jaw the lower lip
    m.anchors.extend(UPPER_LIP_OUTER[1..10].iter().map(|&i| (i, v(0.0, -0.3 * gap, 0.0))));
    m.anchors.extend(LOWER_LIP_OUTER.iter().map(|&i| (i, v(0.0, 0.7 * gap, 0.0))));
    let mouth_y = rest[13].y;
    for i in 0..NUM_LANDMARKS {
        let below = mouth_y - rest[i].y;
        if below > 0.25 {
            let w = (1.0 - (rest[i].x.abs() - 0.3) / 0.6).clamp(0.15, 1.0);
            m.anchors.push((i, v(0.0, 0.7 * gap * w, 0.0)));
        }
    }
    let m = m.pin(&NOSE).pin(&FOREHEAD).pin(&[33, 133, 362, 263]).pin(&L_BROW_INNER).pin(&L_BROW_OUTER).mirror_pins();
    let f = m.field(rest);
    rest.iter().enumerate().map(|(i, &p)| p + f.at(p, Some(i))).collect()
}

/// ARKit's blendshapes as the sample characters make them, measured on no particular
/// face: each one's motion at the landmarks of the reference face brought to rest
/// ([`neutralize`]), in the face frame of [`Motions`]. What an expression written in ARKit
/// channels does to a face, for reading it as another character's blendshapes
/// (`synth::expressions`). None only if the built-in set could not be measured (a part
/// without a motion), which the tests rule out: callers then fall back to the names.
pub fn arkit_reference_motions() -> Option<&'static (Vec<String>, crate::synth::motions::Motions)> {
    type Measured = Option<(Vec<String>, crate::synth::motions::Motions)>;
    static M: std::sync::OnceLock<Measured> = std::sync::OnceLock::new();
    M.get_or_init(|| {
        let rest = neutralize(ReferenceFace::builtin().shape());
        let defs = arkit();
        let mut deltas: Vec<Vec<Vec3>> = Vec::with_capacity(defs.len());
        for d in &defs {
            let field = d.field(&rest).ok()?;
            deltas.push((0..NUM_LANDMARKS).map(|i| field.at(rest[i], Some(i))).collect());
        }
        let motions = crate::synth::motions::Motions::from_points(&rest, &deltas)?;
        Some((defs.into_iter().map(|d| d.name).collect(), motions))
    })
    .as_ref()
}

pub fn part_motion(name: &str, rest: &[Vec3]) -> Option<Motion> {
    if let Some(seg) = name.strip_prefix("local:") {
        let (_, i, d, r) = local_segments().into_iter().find(|s| s.0 == seg)?;
        // a local bump that holds its neighbours on the same contour
        let pin_ring: Vec<usize> = (0..NUM_LANDMARKS).filter(|&j| j != i && rest[j].distance(rest[i]) > r * 1.6 && rest[j].distance(rest[i]) < r * 2.6).collect();
        return Some(Motion::new(r).mv(&[i], d).pin(&pin_ring));
    }
    primitive(name, rest)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_the_gaze_shapes_turn_the_eyes_and_each_its_own_eye_its_own_way() {
        let arkit = topology("arkit52").unwrap();
        let shift = |n: &str| arkit.iter().find(|d| d.name == n).unwrap().iris_shift();
        for d in &arkit {
            let moved = d.iris_shift().iter().any(|v| v.length() > 0.0);
            assert_eq!(moved, d.name.starts_with("eyeLook"), "{}", d.name);
        }
        // [subject's right, left]; the subject's left is +x
        assert!(shift("eyeLookOutLeft")[1].x > 0.05 && shift("eyeLookOutLeft")[0] == Vec3::ZERO);
        assert!(shift("eyeLookInRight")[0].x > 0.05 && shift("eyeLookInRight")[1] == Vec3::ZERO);
        assert!(shift("eyeLookOutRight")[0].x < -0.05);
        assert!(shift("eyeLookUpLeft")[1].y > 0.04 && shift("eyeLookDownRight")[0].y < -0.04);
    }

    #[test]
    fn neutralize_closes_an_open_smiling_mouth_and_leaves_the_upper_face() {
        // the reference face is a mean of portraits: lips 0.14 apart, corners raised
        let rest = ReferenceFace::builtin().shape().to_vec();
        assert!(rest[13].y - rest[14].y > 0.1 && rest[61].y > (rest[13].y + rest[14].y) / 2.0);
        let n = neutralize(&rest);
        for (&u, &l) in UPPER_LIP_INNER.iter().zip(&LOWER_LIP_INNER) {
            assert!((n[u].y - n[l].y).abs() < 0.01, "inner lips {u}/{l} still {:.3} apart", n[u].y - n[l].y);
        }
        let line = (n[13].y + n[14].y) / 2.0;
        for c in [61, 291] {
            assert!(n[c].y <= line + 1e-3, "corner {c} above the lip line");
            assert!((n[c].x - n[13].x).abs() <= RELAXED_MOUTH_HALF_WIDTH + 1e-3, "corner {c} wider than relaxed");
        }
        assert!(n[152].y > rest[152].y + 0.05, "the chin rises with the jaw");
        for i in [33, 133, 263, 362, 1, 10, 168] {
            assert!(n[i].distance(rest[i]) < 1e-4, "pinned landmark {i} moved");
        }
        // a neutral face is a fixed point
        let again = neutralize(&n);
        let moved = again.iter().zip(&n).map(|(a, b)| a.distance(*b)).fold(0.0, f32::max);
        assert!(moved < 0.01, "neutralizing a neutral face moved a landmark by {moved}");
    }

    #[test]
    fn every_sample_topology_resolves_and_has_the_advertised_size() {
        let rest = ReferenceFace::builtin().shape().to_vec();
        for (t, n) in [("simple25", 25), ("arkit52", 52), ("unity66", 66), ("vroid113", 113)] {
            let defs = topology(t).unwrap();
            assert_eq!(defs.len(), n, "{t}");
            let mut names: Vec<&str> = defs.iter().map(|d| d.name.as_str()).collect();
            names.sort();
            names.dedup();
            assert_eq!(names.len(), n, "{t} has duplicate names");
            for d in &defs {
                for (p, _) in &d.parts {
                    let m = part_motion(p, &rest).unwrap_or_else(|| panic!("{t}: unknown motion {p}"));
                    let f = m.field(&rest);
                    let moved = (0..NUM_LANDMARKS).map(|i| f.at(rest[i], Some(i)).length()).fold(0.0, f32::max);
                    assert!(moved > 0.02, "{t}: {} moves at most {moved}", d.name);
                }
            }
        }
    }

    #[test]
    fn mirrored_motions_are_mirror_images() {
        let rest = ReferenceFace::builtin().shape().to_vec();
        let l = primitive("smile_l", &rest).unwrap();
        let r = primitive("smile_r", &rest).unwrap();
        let flip = Vec3::new(-1.0, 1.0, 1.0);
        let (a, b) = (291, 61); // left and right mouth corners
        let (fl, fr) = (l.field(&rest), r.field(&rest));
        let dl = fl.at(rest[a], Some(a));
        let dr = fr.at(rest[b], Some(b));
        assert!((dl * flip - dr).length() < 1e-4, "{dl} vs {dr}");
        assert!(dl.x > 0.0 && dl.y > 0.0, "left smile moves the left corner out and up");
        // pins hold: the lip centre barely moves
        assert!(fl.at(rest[0], Some(0)).length() < 1e-6);
        // anchors move exactly by their displacement; positions between follow smoothly
        assert!((dl - Vec3::new(0.1, 0.11, -0.03)).length() < 1e-6, "{dl}");
        let between = fl.at((rest[291] + rest[0]) * 0.5, None);
        assert!(between.length() > 0.0 && between.length() < dl.length());
    }
}
