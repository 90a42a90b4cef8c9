//! Where the base model's landmarks sit on a character's surface. The landmarks read on
//! the rest render are pinned to the face-mesh vertices under them; posed with a sample's
//! coefficients and head rotation, those vertices say where the landmarks of that sample
//! will be, so the landmark model's region for it (MediaPipe's rule: the landmarks' box,
//! 1.5x, levelled on the eye line) is known before the model runs. A dataset then reads
//! each render once, in the region video tracking would settle on for that held
//! expression, instead of twice (once to find the region, once in it). The prediction is
//! calibrated on the rest pose, where both regions are known.

use glam::Vec2;

use crate::synth::character::{Character, Posed};
use crate::face::landmarker::Landmarks;
use crate::synth::render::{Camera, RenderOptions};
use crate::face::roi::Roi;

/// The outer eye corners MediaPipe's region rule levels on.
const EYE_CORNERS: [usize; 2] = [33, 263];

pub struct LandmarkAnchors {
    /// (primitive, vertex) under each mesh landmark of the rest render.
    vertices: Vec<(usize, usize)>,
    /// What turns the region the pinned vertices give at rest into the one the rest
    /// landmarks give (a vertex is not exactly where the model put its landmark): scale,
    /// shift in the region's own frame and size, turn. Applied to every sample, so the
    /// prediction carries no bias of this character's pinning.
    correction: (f32, Vec2, f32),
}

/// For each landmark (image pixels), the candidate under it: of the candidates (where
/// each projects, and how near the camera it is: larger is nearer) within 2 pixels of the
/// nearest one, the nearest the camera, i.e. the surface the model saw, not the back of
/// the head. None when there is no candidate or a landmark is not finite.
pub fn nearest_visible(candidates: &[(Vec2, f32)], landmarks: &[Vec2]) -> Option<Vec<usize>> {
    if candidates.is_empty() {
        return None;
    }
    landmarks
        .iter()
        .map(|&l| {
            let nearest = candidates.iter().map(|c| c.0.distance_squared(l)).fold(f32::INFINITY, f32::min).sqrt();
            let reach = (nearest + 2.0).powi(2);
            // none in reach only when the landmark is not finite
            let best = candidates.iter().enumerate().filter(|(_, c)| c.0.distance_squared(l) <= reach).max_by(|a, b| a.1 .1.total_cmp(&b.1 .1))?;
            Some(best.0)
        })
        .collect()
}

impl LandmarkAnchors {
    /// Pins `rest` (landmarks read on the rest pose rendered with `camera` and `o`) to the
    /// vertices of the meshes the blendshapes move, by [`nearest_visible`]. None when the
    /// character has no such mesh in view.
    pub fn pin(c: &Character, camera: &Camera, o: &RenderOptions, rest: &Landmarks) -> Option<LandmarkAnchors> {
        let face_meshes = c.face_meshes();
        let mut candidates: Vec<(Vec2, f32)> = Vec::new();
        let mut at: Vec<(usize, usize)> = Vec::new();
        for (pi, p) in c.primitives.iter().enumerate() {
            if !face_meshes.contains(&p.mesh) {
                continue;
            }
            for (vi, &v) in p.positions.iter().enumerate() {
                if let Some(q) = camera.project(v, o) {
                    // nearer the camera (front camera on +z): larger distance along the view
                    let towards = (v - camera.target).dot((camera.eye - camera.target).normalize_or_zero());
                    candidates.push((q, towards));
                    at.push((pi, vi));
                }
            }
        }
        if rest.points.len() <= EYE_CORNERS[1] {
            return None;
        }
        let points: Vec<Vec2> = rest.points.iter().map(|l| l.truncate()).collect();
        let vertices = nearest_visible(&candidates, &points)?.into_iter().map(|k| at[k]).collect();
        let mut anchors = LandmarkAnchors { vertices, correction: (1.0, Vec2::ZERO, 0.0) };
        let pinned = anchors.roi(&c.pose(&vec![0.0; c.blendshapes.len()]).ok()?, camera, o)?;
        let read = rest.next_roi();
        let (sin, cos) = pinned.rotation.sin_cos();
        let d = (read.center - pinned.center) / pinned.size;
        // the shift in the pinned region's frame (x along its eye line)
        let shift = Vec2::new(d.x * cos + d.y * sin, -d.x * sin + d.y * cos);
        let correction = (read.size / pinned.size, shift, read.rotation - pinned.rotation);
        (correction.0.is_finite() && correction.1.is_finite() && correction.2.is_finite()).then_some(())?;
        anchors.correction = correction;
        Some(anchors)
    }

    /// Where the pinned vertices are on the character posed as `posed` (model space, one
    /// per mesh landmark); None when `posed` is not of the character they were pinned on.
    pub fn points(&self, posed: &[Posed]) -> Option<Vec<glam::Vec3>> {
        self.vertices.iter().map(|&(pi, vi)| posed.get(pi).and_then(|p| p.positions.get(vi)).copied()).collect()
    }

    /// The landmark model's region for the character posed as `posed` (`Character::pose`,
    /// the same character) and rendered with `o`, from where its pinned vertices land.
    pub fn roi(&self, posed: &[Posed], camera: &Camera, o: &RenderOptions) -> Option<Roi> {
        let points: Vec<Vec2> = self.vertices.iter().map(|&(pi, vi)| posed.get(pi).and_then(|p| p.positions.get(vi)).and_then(|&v| camera.project(v, o))).collect::<Option<_>>()?;
        let (mut lo, mut hi) = (Vec2::splat(f32::INFINITY), Vec2::splat(f32::NEG_INFINITY));
        for p in &points {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        let mut roi = Roi::around_box(lo, hi, points[EYE_CORNERS[0]], points[EYE_CORNERS[1]], 1.5);
        let (scale, shift, turn) = self.correction;
        let (sin, cos) = roi.rotation.sin_cos();
        roi.center += Vec2::new(shift.x * cos - shift.y * sin, shift.x * sin + shift.y * cos) * roi.size;
        roi.size *= scale;
        roi.rotation += turn;
        (roi.size.is_finite() && roi.size > 4.0 && roi.center.is_finite()).then_some(roi)
    }
}
