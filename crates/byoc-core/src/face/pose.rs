//! Head pose from landmarks: a similarity fit (rotation, uniform scale, translation) of
//! the reference face onto the observed landmarks, over points that do not move with
//! expression.
//!
//! Frames and signs (documented for every consumer, Unity included):
//! - *Camera frame*: right-handed, x to the image's right, y up, z from the picture
//!   towards the viewer. Landmarks (x right, y down, z away) map to it as (x, -y, -z).
//! - *Head frame*: the reference face's own axes, x from the subject's right eye towards
//!   the left one, y up the midline (chin to forehead), z out of the face.
//! - `rotation` takes head-frame vectors to the camera frame:
//!   R = Ry(yaw) · Rx(pitch) · Rz(roll) (intrinsic Y-X-Z; Unity's Euler order).
//!   yaw > 0: the face turns towards the image's right (the subject's left);
//!   pitch > 0: the face tilts down (chin towards the chest);
//!   roll > 0: the head tilts counter-clockwise as seen in the image.
//!   For Unity (left-handed, z forward) negate the quaternion's x and y:
//!   (x, y, z, w) -> (-x, -y, z, w) mirrors it through the xy plane.
//! - `translation`: where the head frame's origin (centroid of the stable points) lies,
//!   in image pixels (x right, y down) plus its depth in the same pixel scale (z away
//!   from the camera, relative: the landmark model's depth has no absolute origin).
//! - `scale`: image pixels per reference unit (one outer inter-ocular distance).

use glam::{DMat3, DVec3, EulerRot, Quat, Vec3};
use serde::Serialize;

use crate::error::{Error, Result};

#[derive(Clone, Copy, Debug, Serialize)]
pub struct HeadPose {
    pub yaw: f32,
    pub pitch: f32,
    pub roll: f32,
    /// (x, y, z, w), camera frame.
    pub quaternion: [f32; 4],
    pub translation: [f32; 3],
    pub scale: f32,
}

/// A similarity transform `b ≈ s R a + t`.
#[derive(Clone, Copy, Debug)]
pub struct Similarity {
    pub rotation: Quat,
    pub scale: f32,
    pub translation: Vec3,
}

impl Similarity {
    pub fn apply(&self, a: Vec3) -> Vec3 {
        self.rotation * a * self.scale + self.translation
    }
    /// Camera-frame point -> head frame (pose and scale removed).
    pub fn invert_point(&self, b: Vec3) -> Vec3 {
        self.rotation.inverse() * ((b - self.translation) / self.scale)
    }
}

/// Landmark pixels (x right, y down, z away) -> camera frame.
pub fn to_camera(p: Vec3) -> Vec3 {
    Vec3::new(p.x, -p.y, -p.z)
}

/// Least-squares similarity from `a` to `b` over the given indices (Horn's closed form
/// with unit quaternions). Needs three non-collinear points.
pub fn fit_similarity(a: &[Vec3], b: &[Vec3], indices: &[usize]) -> Result<Similarity> {
    if indices.len() < 3 {
        return Err(Error::invalid("pose fit needs at least 3 points"));
    }
    let n = indices.len() as f64;
    let mean = |v: &[Vec3]| indices.iter().map(|&i| v[i].as_dvec3()).sum::<DVec3>() / n;
    let (ma, mb) = (mean(a), mean(b));
    let mut s = DMat3::ZERO; // s.col(j)[i] = Σ a_i b_j
    let mut norm_a = 0.0;
    for &i in indices {
        let (pa, pb) = (a[i].as_dvec3() - ma, b[i].as_dvec3() - mb);
        if !(pa.is_finite() && pb.is_finite()) {
            return Err(Error::invalid("pose fit got a non-finite point"));
        }
        s += DMat3::from_cols(pa * pb.x, pa * pb.y, pa * pb.z);
        norm_a += pa.length_squared();
    }
    if norm_a < 1e-12 {
        return Err(Error::invalid("pose fit points are all the same"));
    }
    let e = |i: usize, j: usize| s.col(j)[i];
    let (sxx, sxy, sxz) = (e(0, 0), e(0, 1), e(0, 2));
    let (syx, syy, syz) = (e(1, 0), e(1, 1), e(1, 2));
    let (szx, szy, szz) = (e(2, 0), e(2, 1), e(2, 2));
    let m = [
        [sxx + syy + szz, syz - szy, szx - sxz, sxy - syx],
        [syz - szy, sxx - syy - szz, sxy + syx, szx + sxz],
        [szx - sxz, sxy + syx, -sxx + syy - szz, syz + szy],
        [sxy - syx, szx + sxz, syz + szy, -sxx - syy + szz],
    ];
    let q = largest_eigenvector(m);
    let rot = glam::DQuat::from_xyzw(q[1], q[2], q[3], q[0]).normalize();
    let mut dot = 0.0;
    for &i in indices {
        let (pa, pb) = (a[i].as_dvec3() - ma, b[i].as_dvec3() - mb);
        dot += pb.dot(rot * pa);
    }
    let scale = dot / norm_a;
    if !(scale > 0.0) {
        return Err(Error::invalid("pose fit found no positive scale"));
    }
    let t = mb - rot * ma * scale;
    Ok(Similarity { rotation: rot.as_quat(), scale: scale as f32, translation: t.as_vec3() })
}

/// Eigenvector of the largest eigenvalue of a symmetric 4x4 matrix (cyclic Jacobi).
fn largest_eigenvector(mut a: [[f64; 4]; 4]) -> [f64; 4] {
    let mut v = [[0.0; 4]; 4];
    for (i, row) in v.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    for _sweep in 0..50 {
        let off: f64 = (0..4).flat_map(|i| (0..4).filter(move |&j| j != i).map(move |j| (i, j))).map(|(i, j)| a[i][j] * a[i][j]).sum();
        if off < 1e-24 {
            break;
        }
        for p in 0..4 {
            for q in p + 1..4 {
                if a[p][q].abs() < 1e-300 {
                    continue;
                }
                let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..4 {
                    let (akp, akq) = (a[k][p], a[k][q]);
                    a[k][p] = c * akp - s * akq;
                    a[k][q] = s * akp + c * akq;
                }
                for k in 0..4 {
                    let (apk, aqk) = (a[p][k], a[q][k]);
                    a[p][k] = c * apk - s * aqk;
                    a[q][k] = s * apk + c * aqk;
                }
                for row in v.iter_mut() {
                    let (vp, vq) = (row[p], row[q]);
                    row[p] = c * vp - s * vq;
                    row[q] = s * vp + c * vq;
                }
            }
        }
    }
    let best = (0..4).max_by(|&i, &j| a[i][i].total_cmp(&a[j][j])).unwrap();
    [v[0][best], v[1][best], v[2][best], v[3][best]]
}

impl HeadPose {
    /// `fit` maps the reference (head frame) into the camera frame.
    pub fn from_fit(fit: &Similarity) -> HeadPose {
        let q = fit.rotation;
        let (yaw, pitch, roll) = q.to_euler(EulerRot::YXZ);
        let t = fit.translation;
        HeadPose {
            yaw: yaw.to_degrees(),
            pitch: pitch.to_degrees(),
            roll: roll.to_degrees(),
            quaternion: q.to_array(),
            // camera frame -> image pixels (y down, z away)
            translation: [t.x, -t.y, -t.z],
            scale: fit.scale,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cloud() -> Vec<Vec3> {
        // deterministic, irregular 3D points
        (0..40)
            .map(|i| {
                let f = i as f32;
                Vec3::new((f * 1.7).sin() * 3.0, (f * 0.9).cos() * 4.0, (f * 2.3).sin() * 1.5 + f * 0.01)
            })
            .collect()
    }

    #[test]
    fn recovers_known_rotation_scale_and_translation() {
        let a = cloud();
        let idx: Vec<usize> = (0..a.len()).collect();
        for (yaw, pitch, roll) in [(0.0f32, 0.0f32, 0.0f32), (30.0, -12.0, 5.0), (-65.0, 40.0, -80.0), (170.0, 10.0, 3.0)] {
            let q = Quat::from_euler(EulerRot::YXZ, yaw.to_radians(), pitch.to_radians(), roll.to_radians());
            let truth = Similarity { rotation: q, scale: 37.5, translation: Vec3::new(320.0, -200.0, 12.0) };
            let b: Vec<Vec3> = a.iter().map(|&p| truth.apply(p)).collect();
            let fit = fit_similarity(&a, &b, &idx).unwrap();
            let pose = HeadPose::from_fit(&fit);
            let angle = fit.rotation.angle_between(q).to_degrees();
            assert!(angle < 0.5, "rotation off by {angle} deg");
            assert!((pose.yaw - yaw).abs() < 0.5 && (pose.pitch - pitch).abs() < 0.5 && (pose.roll - roll).abs() < 0.5,
                "{pose:?} vs {yaw} {pitch} {roll}");
            assert!((fit.scale - 37.5).abs() < 1e-3);
            assert!((fit.translation - truth.translation).length() < 1e-2);
            // removing the pose gives the reference back
            for (pa, pb) in a.iter().zip(&b) {
                assert!((fit.invert_point(*pb) - *pa).length() < 1e-3);
            }
        }
    }

    #[test]
    fn fit_is_robust_to_small_noise_and_rejects_degenerate_input() {
        let a = cloud();
        let idx: Vec<usize> = (0..a.len()).collect();
        let q = Quat::from_euler(EulerRot::YXZ, 0.3, 0.2, -0.1);
        let b: Vec<Vec3> = a.iter().enumerate().map(|(i, &p)| q * p * 2.0 + Vec3::splat(((i * 7) % 5) as f32 * 0.002)).collect();
        let fit = fit_similarity(&a, &b, &idx).unwrap();
        assert!(fit.rotation.angle_between(q).to_degrees() < 0.5);
        let same = vec![Vec3::ONE; 10];
        assert!(fit_similarity(&same, &same, &[0, 1, 2]).is_err());
        assert!(fit_similarity(&a, &b, &[0, 1]).is_err());
        let mut nan = b.clone();
        nan[3] = Vec3::NAN;
        assert!(fit_similarity(&a, &nan, &idx).is_err());
    }

    #[test]
    fn signs_follow_the_documented_convention() {
        // A face turned towards the image's right: its normal (head +z) gains +x.
        let q = Quat::from_euler(EulerRot::YXZ, 20f32.to_radians(), 0.0, 0.0);
        assert!((q * Vec3::Z).x > 0.0);
        // pitch > 0 tilts the face normal down (camera -y)
        let q = Quat::from_euler(EulerRot::YXZ, 0.0, 20f32.to_radians(), 0.0);
        assert!((q * Vec3::Z).y < 0.0);
        // roll > 0 turns head +x (towards its left eye) up in the image: counter-clockwise
        let q = Quat::from_euler(EulerRot::YXZ, 0.0, 0.0, 20f32.to_radians());
        assert!((q * Vec3::X).y > 0.0);
    }
}
