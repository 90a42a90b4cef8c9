//! Identity augmentation: random smooth warps of a character's head, so that one
//! character's renders show many face shapes (wider, longer, eyes further apart, a fuller
//! mouth) and an adapter trained on them learns expression rather than one face's build.
//!
//! A warp moves each posed vertex by a displacement that depends on where it is in the
//! head's box: an anisotropic scaling about the box's centre plus a few Gaussian bumps,
//! fading to nothing outside the head. It is applied to the posed mesh (after the
//! blendshapes), so an expression is warped with the face it is on.

use glam::{Vec2, Vec3};

use crate::synth::character::{Character, Posed};
use crate::util::rng::Rng;

/// Bumps per warp, and their width in units of the head box's half-size.
const BUMPS: usize = 6;
const BUMP_SIGMA: f32 = 0.4;
/// Where the warp has faded out, in half-sizes of the head box (1 = its edge).
const FADE_START: f32 = 1.0;
const FADE_END: f32 = 1.6;

#[derive(Clone, Debug)]
pub struct IdentityWarp {
    centre: Vec3,
    half: Vec3,
    /// Relative change of the head's width and height.
    scale: Vec2,
    /// (centre in box units, displacement in box units) of each bump.
    bumps: Vec<(Vec2, Vec3)>,
}

impl IdentityWarp {
    /// A random warp of `c`'s head; `strength` is the largest relative change (0.08: up to
    /// 8% wider or narrower, bumps up to half that).
    pub fn random(c: &Character, strength: f32, rng: &mut Rng) -> IdentityWarp {
        let (lo, hi) = c.head_bounds();
        let s = strength.max(0.0);
        let mut u = |k: f32| rng.range(-k, k);
        let scale = Vec2::new(u(s), u(s));
        let bumps = (0..BUMPS).map(|_| (Vec2::new(u(0.8), u(0.8)), Vec3::new(u(s * 0.5), u(s * 0.5), u(s * 0.5)))).collect();
        IdentityWarp { centre: (lo + hi) * 0.5, half: ((hi - lo) * 0.5).max(Vec3::splat(1e-6)), scale, bumps }
    }

    /// The displacement of a point.
    pub fn displacement(&self, p: Vec3) -> Vec3 {
        let u = (p - self.centre) / self.half;
        let r = u.x.abs().max(u.y.abs());
        let fade = ((FADE_END - r) / (FADE_END - FADE_START)).clamp(0.0, 1.0);
        if fade == 0.0 {
            return Vec3::ZERO;
        }
        let mut d = Vec3::new(self.scale.x * u.x, self.scale.y * u.y, 0.0);
        for (c, k) in &self.bumps {
            let q = (Vec2::new(u.x, u.y) - *c).length_squared();
            d += *k * (-q / (2.0 * BUMP_SIGMA * BUMP_SIGMA)).exp();
        }
        d * self.half * fade
    }

    /// Warps a posed mesh in place (normals are left: the change is small and smooth).
    pub fn apply(&self, posed: &mut [Posed]) {
        for p in posed {
            for v in &mut p.positions {
                *v += self.displacement(*v);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn warp(scale: Vec2) -> IdentityWarp {
        IdentityWarp { centre: Vec3::ZERO, half: Vec3::ONE, scale, bumps: Vec::new() }
    }

    #[test]
    fn a_warp_scales_the_head_and_leaves_what_is_far_from_it() {
        let w = warp(Vec2::new(0.1, -0.05));
        assert!((w.displacement(Vec3::new(0.5, 0.0, 0.0)) - Vec3::new(0.05, 0.0, 0.0)).length() < 1e-6);
        assert!((w.displacement(Vec3::new(0.0, 1.0, 0.3)) - Vec3::new(0.0, -0.05, 0.0)).length() < 1e-6);
        assert_eq!(w.displacement(Vec3::ZERO), Vec3::ZERO, "the centre stays");
        assert_eq!(w.displacement(Vec3::new(2.0, 0.0, 0.0)), Vec3::ZERO, "outside the head nothing moves");
        // and it fades continuously in between
        let near = w.displacement(Vec3::new(1.55, 0.0, 0.0)).x;
        assert!(near > 0.0 && near < 0.155 * 0.1);
    }
}
