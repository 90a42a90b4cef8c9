//! Drawing tracking results onto a picture so a person can see that it worked:
//! landmarks, contours and the head's axes.

use glam::{Vec2, Vec3};

use crate::face::frame::RgbImage;
use crate::face::pose::to_camera;
use crate::face::tracker::TrackedFace;

fn put(img: &mut RgbImage, x: i32, y: i32, c: [u8; 3]) {
    if x >= 0 && y >= 0 && (x as u32) < img.width && (y as u32) < img.height {
        let i = (y as usize * img.width as usize + x as usize) * 3;
        img.data[i..i + 3].copy_from_slice(&c);
    }
}

pub fn line(img: &mut RgbImage, a: Vec2, b: Vec2, c: [u8; 3], thickness: i32) {
    let steps = (b - a).abs().max_element().ceil().max(1.0) as i32;
    let r = thickness / 2;
    for s in 0..=steps {
        let p = a + (b - a) * (s as f32 / steps as f32);
        for dy in -r..=r {
            for dx in -r..=r {
                put(img, p.x.round() as i32 + dx, p.y.round() as i32 + dy, c);
            }
        }
    }
}

pub fn dot(img: &mut RgbImage, p: Vec2, radius: i32, c: [u8; 3]) {
    for dy in -radius..=radius {
        for dx in -radius..=radius {
            if dx * dx + dy * dy <= radius * radius {
                put(img, p.x.round() as i32 + dx, p.y.round() as i32 + dy, c);
            }
        }
    }
}

/// Draws every face: contour edges (when given), landmark dots, box, and pose axes
/// (x red, y green, z blue, one inter-ocular distance long).
pub fn draw_faces(img: &mut RgbImage, faces: &[TrackedFace], edges: &[[usize; 2]]) {
    let size = img.width.max(img.height) as f32;
    let thick = (size / 400.0).round().max(1.0) as i32;
    for f in faces {
        let pts = &f.landmarks.points;
        for e in edges {
            line(img, pts[e[0]].truncate(), pts[e[1]].truncate(), [255, 220, 0], thick);
        }
        for p in pts {
            dot(img, p.truncate(), thick.max(1), [0, 255, 128]);
        }
        let (lo, hi) = f.bbox;
        for (a, b) in [(lo, Vec2::new(hi.x, lo.y)), (Vec2::new(hi.x, lo.y), hi), (hi, Vec2::new(lo.x, hi.y)), (Vec2::new(lo.x, hi.y), lo)] {
            line(img, a, b, [255, 255, 255], thick);
        }
        let q = glam::Quat::from_array(f.pose.quaternion);
        let t = to_camera(Vec3::from_array(f.pose.translation));
        let project = |v: Vec3| to_camera(q * v * f.pose.scale + t).truncate();
        let o = project(Vec3::ZERO);
        for (axis, c) in [(Vec3::X, [255, 40, 40]), (Vec3::Y, [40, 255, 40]), (Vec3::Z, [60, 120, 255])] {
            line(img, o, project(axis), c, thick * 2);
        }
    }
}
