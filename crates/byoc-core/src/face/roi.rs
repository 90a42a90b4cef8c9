//! Rotated square regions of interest and the affine crop that turns one into a model
//! input tensor.
//!
//! All coordinates are image pixels with y pointing down. A [`Roi`] is a square of side
//! `size` centred at `center` whose own x axis points along `rotation` (radians, measured
//! from the image x axis towards the image y axis, so a face whose eye line runs down to
//! the right has a positive rotation). ROI-normalised coordinates (u, v) in [0, 1]² have
//! (0, 0) at the ROI's top-left corner.

use glam::Vec2;

use crate::face::frame::Frame;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Roi {
    pub center: Vec2,
    pub size: f32,
    pub rotation: f32,
}

/// What the crop writes where the ROI leaves the picture.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Border {
    /// Repeat the edge pixel (what MediaPipe's landmark input uses).
    Replicate,
    /// Write the lowest value of the output range (black, for the detector's letterbox).
    Zero,
}

impl Roi {
    /// The whole frame fitted into a square (letterbox), as the detector sees it.
    pub fn letterbox(width: u32, height: u32) -> Roi {
        Roi {
            center: Vec2::new(width as f32 * 0.5, height as f32 * 0.5),
            size: width.max(height) as f32,
            rotation: 0.0,
        }
    }

    /// A square around an axis-aligned box, enlarged by `scale` and turned so that the
    /// line `from -> to` (two keypoints, e.g. right eye -> left eye) becomes horizontal.
    pub fn around_box(min: Vec2, max: Vec2, from: Vec2, to: Vec2, scale: f32) -> Roi {
        let d = to - from;
        let rotation = d.y.atan2(d.x);
        let side = (max - min).max_element();
        Roi { center: (min + max) * 0.5, size: side * scale, rotation }
    }

    fn axes(&self) -> (Vec2, Vec2) {
        let (s, c) = self.rotation.sin_cos();
        (Vec2::new(c, s) * self.size, Vec2::new(-s, c) * self.size)
    }

    /// ROI-normalised (u, v) -> image pixels.
    pub fn to_image(&self, uv: Vec2) -> Vec2 {
        let (ax, ay) = self.axes();
        self.center + ax * (uv.x - 0.5) + ay * (uv.y - 0.5)
    }

    /// Image pixels -> ROI-normalised (u, v).
    pub fn from_image(&self, p: Vec2) -> Vec2 {
        let (s, c) = self.rotation.sin_cos();
        let d = p - self.center;
        Vec2::new(d.x * c + d.y * s, -d.x * s + d.y * c) / self.size + Vec2::splat(0.5)
    }

    /// The pixels a crop of this region reads in a `width x height` picture, as a render's
    /// scissor (`[x0, y0, x1, y1]`, ends exclusive): the bounding box of the rotated square,
    /// `margin` pixels wider for the bilinear neighbours, within the picture. Where the
    /// region leaves the picture the crop repeats edge pixels, which the box keeps.
    pub fn pixel_bounds(&self, margin: u32, width: u32, height: u32) -> [u32; 4] {
        let corners = [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)].map(|(u, v)| self.to_image(Vec2::new(u, v)));
        let lo = corners.iter().fold(Vec2::splat(f32::INFINITY), |m, c| m.min(*c)) - margin as f32;
        let hi = corners.iter().fold(Vec2::splat(f32::NEG_INFINITY), |m, c| m.max(*c)) + margin as f32;
        let (w, h) = (width as f32, height as f32);
        // a region that is not finite (or an empty picture) reads the whole picture
        if !(lo.is_finite() && hi.is_finite()) || width == 0 || height == 0 {
            return [0, 0, width, height];
        }
        let x0 = lo.x.floor().clamp(0.0, w - 1.0);
        let y0 = lo.y.floor().clamp(0.0, h - 1.0);
        let x1 = hi.x.ceil().clamp(x0 + 1.0, w);
        let y1 = hi.y.ceil().clamp(y0 + 1.0, h);
        [x0 as u32, y0 as u32, x1 as u32, y1 as u32]
    }

    /// Crops the ROI out of `frame` into an `n x n` RGB float tensor (HWC, row-major),
    /// mapping byte values 0..255 linearly onto `lo..hi`, with bilinear sampling.
    pub fn crop(&self, frame: &Frame, n: usize, lo: f32, hi: f32, border: Border, out: &mut [f32]) {
        assert_eq!(out.len(), n * n * 3, "crop output has the wrong length");
        let lut = crate::face::frame::range_lut(lo, hi);
        let (ax, ay) = self.axes();
        let (dx, dy) = (ax / n as f32, ay / n as f32);
        let origin = self.center - (ax + ay) * 0.5 + (dx + dy) * 0.5;
        let clamp = border == Border::Replicate;
        for (row, line) in out.chunks_exact_mut(n * 3).enumerate() {
            let mut p = origin + dy * row as f32;
            for px in line.chunks_exact_mut(3) {
                let v = frame.sample_mapped(p.x, p.y, clamp, &lut).unwrap_or([lo; 3]);
                px.copy_from_slice(&v);
                p += dx;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::face::frame::Frame;

    #[test]
    fn to_image_and_from_image_are_inverse() {
        let roi = Roi { center: Vec2::new(120.0, 80.0), size: 64.0, rotation: 0.7 };
        for uv in [Vec2::new(0.0, 0.0), Vec2::new(0.25, 0.9), Vec2::new(1.0, 0.5)] {
            let back = roi.from_image(roi.to_image(uv));
            assert!((back - uv).length() < 1e-5, "{uv} -> {back}");
        }
        // the ROI's x axis follows its rotation
        let right = roi.to_image(Vec2::new(1.0, 0.5)) - roi.center;
        assert!((right.y.atan2(right.x) - 0.7).abs() < 1e-5);
    }

    #[test]
    fn around_box_levels_the_eye_line() {
        let roi = Roi::around_box(
            Vec2::new(10.0, 10.0),
            Vec2::new(50.0, 30.0),
            Vec2::new(20.0, 20.0),
            Vec2::new(40.0, 40.0),
            1.5,
        );
        assert!((roi.rotation - std::f32::consts::FRAC_PI_4).abs() < 1e-6);
        assert_eq!(roi.size, 60.0);
        assert_eq!(roi.center, Vec2::new(30.0, 20.0));
    }

    /// A picture whose pixel values encode their own coordinates; a crop of it must hold
    /// the coordinates that `to_image` predicts (round trip through the affine map).
    #[test]
    fn crop_samples_where_the_affine_map_says() {
        let (w, h) = (200u32, 150u32);
        let mut data = vec![0u8; (w * h * 3) as usize];
        for y in 0..h {
            for x in 0..w {
                let i = ((y * w + x) * 3) as usize;
                data[i] = x as u8;
                data[i + 1] = y as u8;
            }
        }
        let f = Frame::rgb(&data, w, h).unwrap();
        let roi = Roi { center: Vec2::new(100.0, 75.0), size: 80.0, rotation: -0.4 };
        let n = 16;
        let mut out = vec![0.0; n * n * 3];
        roi.crop(&f, n, 0.0, 255.0, Border::Zero, &mut out);
        for (row, col) in [(0, 0), (5, 11), (15, 15)] {
            let uv = Vec2::new((col as f32 + 0.5) / n as f32, (row as f32 + 0.5) / n as f32);
            let p = roi.to_image(uv);
            let i = (row * n + col) * 3;
            // pixel centres are at +0.5, so value = coordinate - 0.5
            assert!((out[i] - (p.x - 0.5)).abs() < 1e-2, "x {} vs {}", out[i], p.x);
            assert!((out[i + 1] - (p.y - 0.5)).abs() < 1e-2, "y {} vs {}", out[i + 1], p.y);
        }
    }

    #[test]
    fn letterbox_pads_with_the_low_value() {
        let data = vec![255u8; 40 * 10 * 3];
        let f = Frame::rgb(&data, 40, 10).unwrap();
        let mut out = vec![0.0; 8 * 8 * 3];
        Roi::letterbox(40, 10).crop(&f, 8, -1.0, 1.0, Border::Zero, &mut out);
        assert_eq!(out[0], -1.0); // top row is padding
        let mid = (4 * 8 + 4) * 3;
        assert!((out[mid] - 1.0).abs() < 1e-6); // centre is the white picture
    }
}
