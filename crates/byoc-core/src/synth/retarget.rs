//! One face's expression in another character's blendshapes, by what they do to the face.
//!
//! A character's blendshapes are named and cut however its artist liked (VRoid's
//! `Fcl_MTH_A`, a VRM preset `ah`, a custom rig's segments), so another face's ARKit labels
//! cannot be matched to them by name. Both are measured on their meshes ([`Motions`]: each
//! mesh landmark's motion at full weight, in the face frame), and an expression of the
//! first face becomes the weights in [0, 1] that move the second character's landmarks the
//! most like it, using few shapes: each source shape first picks the target shapes that
//! make it (box-constrained least squares with a price on each unit of weight,
//! `min ½|A w - b|² + μ|b|² Σ w_j`), then an expression's weights are fitted on the shapes
//! its active source shapes picked (`min |A w - B y|²`, w in [0, 1]), by coordinate
//! descent. Shapes that move no landmark are never used (nothing could tell
//! whether they were on), and what the character cannot show is left out rather than
//! forced onto the nearest shape.

use glam::Vec3;

use crate::synth::motions::Motions;

/// A shape whose largest landmark motion is below this share of the eye-corner distance
/// shows nothing a reader could see, and is never used.
const VISIBLE: f32 = 0.01;
/// The ridge, as a share of each target shape's own squared size (so a small shape is not
/// shrunk more than a large one): it breaks ties between shapes that move alike.
const RIDGE: f32 = 1e-3;
/// The price of each unit of weight, as a share of the source shape's own squared motion.
/// Without it, least squares piles many small shapes on at full weight for a few percent
/// of the motion (another face's jawOpen became the astronaut's tongueOut, mouthPress and
/// lip segments at 1.0 instead of its own jawOpen): with it, a shape joins only where it
/// earns its weight, and each expression uses the few shapes a person would pick.
const SPARSITY: f32 = 0.02;
const SWEEPS: usize = 100;
const CONVERGED: f32 = 1e-5;

/// The map from one face's blendshapes to another character's.
#[derive(Clone, Debug)]
pub struct Retarget {
    /// Target shapes (k_to).
    k_to: usize,
    k_from: usize,
    /// AᵀA with its diagonal raised by [`RIDGE`] (1 for shapes never used), k_to × k_to,
    /// row-major.
    gram: Vec<f32>,
    /// AᵀB, k_to × k_from.
    cross: Vec<f32>,
    /// Per source shape, which target shapes it is made of (k_from × k_to): chosen for
    /// each source shape alone, with a price on weight, so that a small shape beside a
    /// large one in an expression (a blink with the jaw open) keeps its own.
    picks: Vec<bool>,
    usable: Vec<bool>,
    /// Per source shape, the share of its landmark motion the target reproduces.
    shown: Vec<f32>,
}

impl Retarget {
    /// The map from `from`'s blendshapes to `to`'s (both measured on their own meshes).
    pub fn between(from: &Motions, to: &Motions) -> Retarget {
        let (k_from, k_to) = (from.shapes.len(), to.shapes.len());
        let flat = |m: &Motions| -> Vec<Vec<f32>> { m.shapes.iter().map(|s| s.iter().flat_map(|v| v.to_array()).collect()).collect() };
        let (b, a) = (flat(from), flat(to));
        let usable: Vec<bool> = to.sizes().iter().map(|&s| s >= VISIBLE).collect();
        let dot = |x: &[f32], y: &[f32]| x.iter().zip(y).map(|(p, q)| p * q).sum::<f32>();
        let mut gram = vec![0.0; k_to * k_to];
        for i in 0..k_to {
            for j in i..k_to {
                let g = if usable[i] && usable[j] { dot(&a[i], &a[j]) } else { 0.0 };
                gram[i * k_to + j] = g;
                gram[j * k_to + i] = g;
            }
        }
        for i in 0..k_to {
            gram[i * k_to + i] = if usable[i] { gram[i * k_to + i] * (1.0 + RIDGE) } else { 1.0 };
        }
        let mut cross = vec![0.0; k_to * k_from];
        for i in 0..k_to {
            if usable[i] {
                for f in 0..k_from {
                    cross[i * k_from + f] = dot(&a[i], &b[f]);
                }
            }
        }
        let mut r = Retarget { k_to, k_from, gram, cross, picks: vec![false; k_from * k_to], usable, shown: Vec::new() };
        for f in 0..k_from {
            let mut y = vec![0.0; k_from];
            y[f] = 1.0;
            let (mut w, mut grad) = (vec![0.0f32; k_to], r.start(&y));
            r.descend(&mut w, &mut grad, SPARSITY * dot(&b[f], &b[f]), &r.usable.clone());
            for (j, &x) in w.iter().enumerate() {
                r.picks[f * k_to + j] = x > 0.0;
            }
        }
        r.shown = (0..k_from)
            .map(|f| {
                let mut y = vec![0.0; k_from];
                y[f] = 1.0;
                let w = r.map(&y);
                let made: Vec<f32> = (0..b[f].len()).map(|e| (0..k_to).map(|i| w[i] * a[i][e]).sum::<f32>()).collect();
                let want = dot(&b[f], &b[f]).sqrt();
                let miss = made.iter().zip(&b[f]).map(|(m, t)| (m - t) * (m - t)).sum::<f32>().sqrt();
                if want > 0.0 { (1.0 - miss / want).max(0.0) } else { 0.0 }
            })
            .collect();
        r
    }

    /// The target's weights for the source's coefficients `y` (one per source blendshape).
    pub fn map(&self, y: &[f32]) -> Vec<f32> {
        assert_eq!(y.len(), self.k_from, "one coefficient per source blendshape");
        // the shapes each active source blendshape picked, fitted together without a price
        let free: Vec<bool> = (0..self.k_to).map(|j| (0..self.k_from).any(|f| y[f] > 0.0 && self.picks[f * self.k_to + j])).collect();
        let mut w = vec![0.0f32; self.k_to];
        let mut grad = self.start(y);
        self.descend(&mut w, &mut grad, 0.0, &free);
        w
    }

    /// The gradient of ½wᵀGw - wᵀh at w = 0 for the source coefficients `y`: -h = -AᵀBy.
    fn start(&self, y: &[f32]) -> Vec<f32> {
        (0..self.k_to).map(|i| -(0..self.k_from).map(|f| self.cross[i * self.k_from + f] * y[f]).sum::<f32>()).collect()
    }

    /// Coordinate descent on ½wᵀGw - wᵀh + price·Σw over the shapes `free`, within [0, 1];
    /// `grad` is Gw - h at the start and kept so.
    fn descend(&self, w: &mut [f32], grad: &mut [f32], price: f32, free: &[bool]) {
        let k = self.k_to;
        for _ in 0..SWEEPS {
            let mut moved = 0.0f32;
            for j in (0..k).filter(|&j| free[j]) {
                let g = &self.gram[j * k..(j + 1) * k];
                let next = (w[j] - (grad[j] + price) / g[j]).clamp(0.0, 1.0);
                let d = next - w[j];
                if d != 0.0 {
                    w[j] = next;
                    for (gr, gj) in grad.iter_mut().zip(g) {
                        *gr += gj * d;
                    }
                    moved = moved.max(d.abs());
                }
            }
            if moved < CONVERGED {
                break;
            }
        }
    }

    /// Per source blendshape, the share of its landmark motion the target's shapes make
    /// (1: all of it, 0: none).
    pub fn shown(&self) -> &[f32] {
        &self.shown
    }

    /// How many source blendshapes it reads.
    pub fn sources(&self) -> usize {
        self.k_from
    }

    /// Target shapes that some source shape is made of (the others a mapped expression
    /// never moves).
    pub fn picked(&self) -> Vec<bool> {
        (0..self.k_to).map(|j| (0..self.k_from).any(|f| self.picks[f * self.k_to + j])).collect()
    }

    /// Target shapes that move a landmark visibly (the others are never used).
    pub fn usable(&self) -> &[bool] {
        &self.usable
    }
}

/// How far a character's face is from making another face's expressions: the mean distance
/// (eye-corner units, over every mesh landmark and sample) between where the character's
/// landmarks go under its weights and where the face's went under its own, both motions
/// measured at full weight (morph targets add up, so a sample's motion is the weighted
/// sum). Needs no correspondence of names, so it scores any character on any face.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotionError {
    /// Under the weights read (an adapter's outputs).
    pub read: f64,
    /// At rest (predicting 0): the trivial predictor.
    pub rest: f64,
    /// Under the retargeted weights ([`Retarget::map`] of the face's labels): the
    /// nearest the character's shapes come, by this measure.
    pub retargeted: f64,
}

impl MotionError {
    /// `read` over `rest`: below 1, the character moves more like the face than staying
    /// still does.
    pub fn ratio(&self) -> f64 {
        if self.rest > 0.0 { self.read / self.rest } else { f64::NAN }
    }

    /// Rows of `read` (the character's weights, one per its blendshape) against rows of
    /// `truth` (the face's labels), with the face's motions `from`, the character's `to`
    /// and `map`, [`Retarget::between`] them (made once by the caller, who reads with it too).
    pub fn measure(read: &[Vec<f32>], truth: &[Vec<f32>], from: &Motions, to: &Motions, map: &Retarget) -> MotionError {
        let motion = |m: &Motions, w: &[f32]| -> Vec<Vec3> {
            let mut out = vec![Vec3::ZERO; m.shapes.first().map_or(0, |s| s.len())];
            for (shape, &x) in m.shapes.iter().zip(w) {
                if x != 0.0 {
                    out.iter_mut().zip(shape).for_each(|(o, d)| *o += *d * x);
                }
            }
            out
        };
        let apart = |a: &[Vec3], b: &[Vec3]| a.iter().zip(b).map(|(p, q)| p.distance(*q) as f64).sum::<f64>() / a.len().max(1) as f64;
        let (mut e, n) = (MotionError { read: 0.0, rest: 0.0, retargeted: 0.0 }, read.len().max(1) as f64);
        for (w, y) in read.iter().zip(truth) {
            let want = motion(from, y);
            e.read += apart(&motion(to, w), &want) / n;
            e.rest += want.iter().map(|d| d.length() as f64).sum::<f64>() / want.len().max(1) as f64 / n;
            e.retargeted += apart(&motion(to, &map.map(y)), &want) / n;
        }
        e
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::face::landmarker::NUM_LANDMARKS;

    fn shape(at: &[usize], d: Vec3) -> Vec<Vec3> {
        (0..NUM_LANDMARKS).map(|i| if at.contains(&i) { d } else { Vec3::ZERO }).collect()
    }

    #[test]
    fn an_expression_becomes_the_weights_that_move_the_face_the_same_way() {
        let (jaw, lids, brow) = ([10, 11, 12], [20, 21], [30, 31]);
        let from = Motions {
            shapes: vec![
                shape(&jaw, Vec3::new(0.0, -0.2, 0.0)),
                shape(&lids, Vec3::new(0.0, -0.05, 0.0)),
                shape(&brow, Vec3::new(0.0, 0.05, 0.0)),
            ],
        };
        // the character: a jaw twice as far, lids and jaw in one shape, a hidden toggle, no brow
        let to = Motions {
            shapes: vec![
                shape(&jaw, Vec3::new(0.0, -0.4, 0.0)),
                shape(&lids, Vec3::new(0.0, -0.05, 0.0)),
                shape(&[5], Vec3::new(0.0, 0.0, 0.001)),
                shape(&[10, 11, 12, 20, 21], Vec3::new(0.0, -0.1, 0.0)),
            ],
        };
        let r = Retarget::between(&from, &to);
        assert_eq!(r.usable(), &[true, true, false, true]);
        let close = |a: &[f32], b: &[f32]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 0.02);
        let w = r.map(&[0.5, 0.0, 0.0]);
        assert!(close(&w, &[0.25, 0.0, 0.0, 0.0]), "half a jaw is a quarter of a jaw twice as far: {w:?}");
        let w = r.map(&[1.0, 1.0, 0.0]);
        assert!(w.iter().all(|x| (0.0..=1.0).contains(x)) && w[2] == 0.0, "{w:?}");
        // what it makes, against what was asked
        let made = |w: &[f32], i: usize| (0..4).map(|j| w[j] * to.shapes[j][i].y).sum::<f32>();
        assert!((made(&w, 10) + 0.2).abs() < 0.01 && (made(&w, 20) + 0.05).abs() < 0.01, "{w:?}");
        assert!(r.map(&[0.0, 0.0, 1.0]).iter().all(|&x| x == 0.0), "a brow the character lacks is left out");
        let s = r.shown();
        assert!(s[0] > 0.95 && s[1] > 0.95 && s[2] < 0.05, "{s:?}");
        // a weight is never forced past 1 to reach further than the character goes
        let far = Motions { shapes: vec![shape(&jaw, Vec3::new(0.0, -0.8, 0.0))] };
        let w = Retarget::between(&far, &to).map(&[1.0]);
        assert!((w[0] - 1.0).abs() < 1e-6 && w[3] <= 1.0, "{w:?}");
    }

    #[test]
    fn the_motion_error_scores_weights_by_how_the_face_moves_not_by_name() {
        let from = Motions { shapes: vec![shape(&[10, 11], Vec3::new(0.0, -0.2, 0.0))] };
        let to = Motions { shapes: vec![shape(&[40], Vec3::new(0.0, 0.1, 0.0)), shape(&[10, 11], Vec3::new(0.0, -0.4, 0.0))] };
        let truth = vec![vec![1.0], vec![0.5]];
        let map = Retarget::between(&from, &to);
        let e = MotionError::measure(&[vec![0.0, 0.5], vec![0.0, 0.25]], &truth, &from, &to, &map);
        assert!(e.read < 1e-7 && e.retargeted < 1e-4, "the right shape at the right weight: {e:?}");
        let rest = 2.0 * (0.2 + 0.1) / 2.0 / NUM_LANDMARKS as f64;
        assert!((e.rest - rest).abs() < 1e-6, "{e:?}");
        let wrong = MotionError::measure(&[vec![1.0, 0.0], vec![0.5, 0.0]], &truth, &from, &to, &map);
        assert!(wrong.ratio() > 1.0, "the wrong shape is worse than staying still: {wrong:?}");
        let half = MotionError::measure(&[vec![0.0, 0.25], vec![0.0, 0.125]], &truth, &from, &to, &map);
        assert!((half.ratio() - 0.5).abs() < 1e-4, "{half:?}");
    }
}
