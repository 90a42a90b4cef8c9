//! Which blendshape a blendshape's mirror image is, checked on the character's geometry.
//!
//! Training shows each render also as its mirror image (`adapter::mirror`), which swaps the
//! labels of left/right pairs. Names alone (`sampling::mirror_partners`) miss two cases: a
//! one-sided shape named without a side (a "smirk", MMD's ウィンク) would be taught on
//! both sides, and a pair whose names carry no side word would not be paired. Here each
//! blendshape's motion is measured where the base model's landmarks sit on the face (the
//! pinned vertices under the landmarks, [`Motions`]), at full weight against the rest pose.
//!
//! Names the artist paired stand. A shape the names leave unpaired is its own mirror image
//! when it moves both sides of the face about as much; one that moves one side is paired
//! with the one-sided shape whose motion is its mirror image, or with none. The motions are
//! compared by where on the face they act and which way they move on the whole, not
//! landmark by landmark: on a coarse or lopsided mesh the vertex under a landmark and the
//! one under its mirror partner can sit differently within a small motion.

use glam::Vec3;

use crate::face::reference::ReferenceFace;
use crate::synth::motions::Motions;

/// A shape is one-sided when one side of the face moves this much more than the other:
/// (left - right) / (left + right), summed over the landmarks off the midline.
const ONE_SIDED: f32 = 0.5;
/// Two one-sided shapes are each other's mirror image when one acts where the other's
/// mirror image would, within this share of the eye-corner distance, each the other's
/// nearest.
const SAME_PLACE: f32 = 0.15;
/// ... and moves the mirrored way: the cosine of their mean motions, one reflected.
const SAME_WAY: f32 = 0.5;
/// A shape whose largest landmark motion is below this share of the distance between the
/// outer eye corners moves too little to judge: it keeps its name pairing.
const TOO_SMALL: f32 = 0.01;

/// Per blendshape, the blendshape its mirror image drives (None: none does).
#[derive(Clone, Debug, PartialEq)]
pub struct Sides {
    pub partners: Vec<Option<usize>>,
}

impl Sides {
    /// The partners by name alone (datasets made before the geometry was checked).
    pub fn by_name(names: &[String]) -> Sides {
        Sides { partners: crate::synth::sampling::mirror_partners(names).into_iter().map(Some).collect() }
    }

    /// The name pairing of `names`, checked against their motions measured on the character
    /// (`Motions`, in the face frame).
    pub fn from_motions(names: &[String], m: &Motions) -> Sides {
        Sides::check(names, &m.shapes, Vec3::X)
    }

    /// The check itself: `motions[j][i]` is landmark `i`'s motion under blendshape `j`, in
    /// a frame where `across` runs from the subject's right outer eye corner to the left.
    /// Which side of the face each landmark is on, and its mirror partner, are the
    /// reference face's.
    pub fn check(names: &[String], motions: &[Vec<Vec3>], across: Vec3) -> Sides {
        let reference = ReferenceFace::builtin();
        let (mirror, points) = (&reference.mirror, &reference.points);
        let scale = across.length();
        let axis = across.normalize_or_zero();
        // +1 on the subject's left (x > 0 in the head frame), -1 on the right, 0 midline
        let side: Vec<f32> = (0..mirror.len()).map(|i| if mirror[i] == i { 0.0 } else { points[i][0].signum() }).collect();
        struct Measure {
            largest: f32,
            /// (left - right) / (left + right) of the distances moved off the midline
            balance: f32,
            /// where it acts: the reference landmarks weighted by the distance each moves
            place: Vec3,
            /// which way it moves on the whole: its mean motion, in the frame of `across`
            direction: Vec3,
        }
        let measures: Vec<Measure> = motions
            .iter()
            .map(|m| {
                let size: Vec<f32> = m.iter().map(|d| d.length()).collect();
                let total: f32 = size.iter().sum();
                let (l, r) = size.iter().zip(&side).fold((0.0, 0.0), |(l, r), (d, s)| (l + d * s.max(0.0), r + d * (-s).max(0.0)));
                Measure {
                    largest: size.iter().copied().fold(0.0, f32::max),
                    balance: if l + r > 0.0 { (l - r) / (l + r) } else { 0.0 },
                    place: if total > 0.0 { size.iter().zip(points).fold(Vec3::ZERO, |c, (w, p)| c + Vec3::from(*p) * (w / total)) } else { Vec3::ZERO },
                    direction: m.iter().copied().sum::<Vec3>().normalize_or_zero(),
                }
            })
            .collect();
        let by_name = crate::synth::sampling::mirror_partners(names);
        let n = names.len();
        let mut partners: Vec<Option<usize>> = vec![None; n];
        let mut one_sided = Vec::new();
        for (j, m) in measures.iter().enumerate() {
            let judged = scale > 0.0 && m.largest >= TOO_SMALL * scale;
            if by_name[j] != j || !judged || m.balance.abs() < ONE_SIDED {
                partners[j] = Some(by_name[j]);
            } else {
                one_sided.push(j);
            }
        }
        // a one-sided shape's mirror image acts at the mirrored place, on the other side,
        // moving the mirrored way
        let reflect = |d: Vec3| d - 2.0 * d.dot(axis) * axis;
        let nearest = |j: usize| {
            let (mj, there) = (&measures[j], measures[j].place * Vec3::new(-1.0, 1.0, 1.0));
            one_sided
                .iter()
                .copied()
                .filter(|&k| measures[k].balance * mj.balance < 0.0 && reflect(mj.direction).dot(measures[k].direction) >= SAME_WAY)
                .map(|k| (k, there.distance(measures[k].place)))
                .min_by(|a, b| a.1.total_cmp(&b.1))
        };
        for &j in &one_sided {
            if let Some((k, d)) = nearest(j) {
                if d <= SAME_PLACE && nearest(k).map(|b| b.0) == Some(j) {
                    partners[j] = Some(k);
                }
            }
        }
        Sides { partners }
    }

    /// One line for a person: the pairs, and where the geometry overruled the names.
    pub fn summary(&self, names: &[String]) -> String {
        let by_name = Sides::by_name(names).partners;
        let pairs = self.partners.iter().enumerate().filter(|(j, p)| matches!(p, Some(k) if k > j)).count();
        let mut s = format!("mirror images: {pairs} left/right pairs");
        let found: Vec<String> = (0..names.len())
            .filter_map(|j| self.partners[j].filter(|&k| k > j && by_name[j] != Some(k)).map(|k| format!("{}/{}", names[j], names[k])))
            .collect();
        if !found.is_empty() {
            s.push_str(&format!("; paired by their motion, not their names: {}", found.join(", ")));
        }
        let unpaired: Vec<&str> = (0..names.len()).filter(|&j| self.partners[j].is_none()).map(|j| names[j].as_str()).collect();
        if !unpaired.is_empty() {
            s.push_str(&format!("; no partner for the mirror image, so not taught on the other side: {}", unpaired.join(", ")));
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A motion of the reference face: `d` for the landmarks `at` picks, none elsewhere.
    fn motion(at: &dyn Fn([f32; 3]) -> bool, d: Vec3) -> Vec<Vec3> {
        ReferenceFace::builtin().points.iter().map(|p| if at(*p) { d } else { Vec3::ZERO }).collect()
    }

    #[test]
    fn sides_pair_by_name_then_by_where_and_which_way_shapes_move() {
        let v = Vec3::new;
        let lower = |p: [f32; 3]| p[1] < -0.5;
        let left_lower = |p: [f32; 3]| p[0] > 0.2 && p[1] < -0.3;
        let right_lower = |p: [f32; 3]| p[0] < -0.2 && p[1] < -0.3;
        let left_upper = |p: [f32; 3]| p[0] > 0.2 && p[1] > 0.3;
        let shapes: Vec<(&str, Vec<Vec3>)> = vec![
            ("jawOpen", motion(&lower, v(0.0, -0.1, 0.0))),
            ("smirk", motion(&left_upper, v(0.0, 0.05, 0.0))),
            ("grinA", motion(&left_lower, v(0.03, 0.03, 0.0))),
            ("grinB", motion(&right_lower, v(-0.03, 0.03, 0.0))),
            ("droop", motion(&right_lower, v(0.0, -0.03, 0.0))),
            ("mouthLeft", motion(&lower, v(0.05, 0.0, 0.0))),
            ("mouthRight", motion(&lower, v(-0.05, 0.0, 0.0))),
            ("twitch", motion(&left_upper, v(0.0, 0.001, 0.0))),
        ];
        let names: Vec<String> = shapes.iter().map(|s| s.0.to_string()).collect();
        let motions: Vec<Vec<Vec3>> = shapes.into_iter().map(|s| s.1).collect();
        let s = Sides::check(&names, &motions, Vec3::X);
        assert_eq!(
            s.partners,
            vec![Some(0), None, Some(3), Some(2), None, Some(6), Some(5), Some(7)],
            "jawOpen is its own mirror image; the smirk has none; grinA/B are each other's by place and way; \
             droop (where grinA's image acts, the other way) has none; the named pair stands; a twitch too small to judge keeps its name"
        );
        let line = s.summary(&names);
        assert!(line.contains("2 left/right pairs") && line.contains("grinA/grinB") && line.contains("smirk, droop"), "{line}");
        assert_eq!(Sides::by_name(&names).partners, vec![Some(0), Some(1), Some(2), Some(3), Some(4), Some(6), Some(5), Some(7)]);
    }
}
