//! Frames as hosts hand them over: a byte buffer with a row stride, a pixel format and
//! an optional bottom-up row order (Unity textures start at the bottom row).
//! Everything downstream samples through [`Frame`], so no copy or flip is ever made.

use std::path::Path;

use crate::error::{Error, Result};

/// Largest side we accept. Bigger frames are almost always a wrong width/height pair.
pub const MAX_SIDE: u32 = 16384;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PixelFormat {
    Rgb8,
    Rgba8,
    Bgra8,
}

impl PixelFormat {
    pub fn bytes_per_pixel(self) -> usize {
        match self {
            PixelFormat::Rgb8 => 3,
            PixelFormat::Rgba8 | PixelFormat::Bgra8 => 4,
        }
    }
}

/// A borrowed, validated view of pixels.
#[derive(Clone, Copy, Debug)]
pub struct Frame<'a> {
    data: &'a [u8],
    width: u32,
    height: u32,
    stride: usize,
    format: PixelFormat,
    bottom_up: bool,
}

impl<'a> Frame<'a> {
    /// Checks sizes up front so sampling never reads out of bounds.
    pub fn new(
        data: &'a [u8],
        width: u32,
        height: u32,
        stride: usize,
        format: PixelFormat,
        bottom_up: bool,
    ) -> Result<Self> {
        if width == 0 || height == 0 {
            return Err(Error::invalid(format!("frame is {width}x{height}: both sides must be > 0")));
        }
        if width > MAX_SIDE || height > MAX_SIDE {
            return Err(Error::invalid(format!(
                "frame is {width}x{height}: sides above {MAX_SIDE} are not supported"
            )));
        }
        let row = width as usize * format.bytes_per_pixel();
        if stride < row {
            return Err(Error::invalid(format!(
                "stride {stride} is smaller than a row of {width} {format:?} pixels ({row} bytes)"
            )));
        }
        let needed = stride * (height as usize - 1) + row;
        if data.len() < needed {
            return Err(Error::invalid(format!(
                "frame buffer has {} bytes, {width}x{height} with stride {stride} needs {needed}",
                data.len()
            )));
        }
        Ok(Frame { data, width, height, stride, format, bottom_up })
    }

    /// A tightly packed, top-down RGB8 frame.
    pub fn rgb(data: &'a [u8], width: u32, height: u32) -> Result<Self> {
        Frame::new(data, width, height, width as usize * 3, PixelFormat::Rgb8, false)
    }

    pub fn width(&self) -> u32 {
        self.width
    }
    pub fn height(&self) -> u32 {
        self.height
    }
    pub fn format(&self) -> PixelFormat {
        self.format
    }

    /// The pixel at (x, y) with y counted from the top of the picture, as RGB.
    #[inline]
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 3] {
        let row = if self.bottom_up { self.height - 1 - y } else { y };
        let i = row as usize * self.stride + x as usize * self.format.bytes_per_pixel();
        let p = &self.data[i..i + 3];
        match self.format {
            PixelFormat::Rgb8 | PixelFormat::Rgba8 => [p[0], p[1], p[2]],
            PixelFormat::Bgra8 => [p[2], p[1], p[0]],
        }
    }

    /// Byte offset of the row `y` counted from the top of the picture.
    #[inline(always)]
    fn row_offset(&self, y: usize) -> usize {
        let row = if self.bottom_up { self.height as usize - 1 - y } else { y };
        row * self.stride
    }

    /// Bilinear sample at continuous pixel coordinates (pixel centres at +0.5), in byte
    /// units, with coordinates outside the picture clamped to the border or `None`.
    #[inline]
    pub fn sample(&self, x: f32, y: f32, clamp: bool) -> Option<[f32; 3]> {
        self.sample_mapped(x, y, clamp, &IDENTITY_LUT)
    }

    /// [`Frame::sample`] with each byte first mapped through `lut`. Interpolation is
    /// linear, so mapping first equals mapping after; a table load is also cheaper than
    /// an int-to-float conversion in this, the inner loop of every crop.
    #[inline(always)]
    pub fn sample_mapped(&self, x: f32, y: f32, clamp: bool, lut: &[f32; 256]) -> Option<[f32; 3]> {
        let fx = x - 0.5;
        let fy = y - 0.5;
        let (wm, hm) = ((self.width - 1) as f32, (self.height - 1) as f32);
        if !clamp && !(fx >= -0.5 && fy >= -0.5 && fx <= wm + 0.5 && fy <= hm + 0.5) {
            return None;
        }
        // NaN coordinates clamp to 0 (max/min return the non-NaN operand)
        let fx = fx.max(0.0).min(wm);
        let fy = fy.max(0.0).min(hm);
        let (x0, y0) = (fx as i32 as usize, fy as i32 as usize);
        let x1 = (x0 + 1).min(self.width as usize - 1);
        let y1 = (y0 + 1).min(self.height as usize - 1);
        let (ax, ay) = (fx - x0 as f32, fy - y0 as f32);
        let bpp = self.format.bytes_per_pixel();
        let (r0, r1) = (self.row_offset(y0), self.row_offset(y1));
        let (i00, i10, i01, i11) = (r0 + x0 * bpp, r0 + x1 * bpp, r1 + x0 * bpp, r1 + x1 * bpp);
        let d = self.data;
        let mut out = [0.0; 3];
        for (c, o) in out.iter_mut().enumerate() {
            let (p00, p10) = (lut[d[i00 + c] as usize], lut[d[i10 + c] as usize]);
            let (p01, p11) = (lut[d[i01 + c] as usize], lut[d[i11 + c] as usize]);
            let top = p00 + (p10 - p00) * ax;
            let bot = p01 + (p11 - p01) * ax;
            *o = top + (bot - top) * ay;
        }
        if self.format == PixelFormat::Bgra8 {
            out.swap(0, 2);
        }
        Some(out)
    }
}

/// Byte value -> the same value as f32.
pub static IDENTITY_LUT: [f32; 256] = {
    let mut t = [0.0; 256];
    let mut i = 0;
    while i < 256 {
        t[i] = i as f32;
        i += 1;
    }
    t
};

/// Byte value v -> lo + v * (hi - lo) / 255.
pub fn range_lut(lo: f32, hi: f32) -> [f32; 256] {
    let mut t = [0.0; 256];
    for (i, v) in t.iter_mut().enumerate() {
        *v = lo + i as f32 * (hi - lo) / 255.0;
    }
    t
}

/// An owned, packed RGB8 picture (decoded files, video frames).
#[derive(Clone, Debug)]
pub struct RgbImage {
    pub width: u32,
    pub height: u32,
    pub data: Vec<u8>,
}

impl RgbImage {
    pub fn frame(&self) -> Frame<'_> {
        Frame::rgb(&self.data, self.width, self.height).expect("RgbImage is always consistent")
    }

    /// Decodes a PNG or JPEG file. Empty, truncated or non-image files give an error.
    pub fn load(path: &Path) -> Result<Self> {
        let name = path.display().to_string();
        let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
        Self::decode(&bytes, &name)
    }

    pub fn decode(bytes: &[u8], name: &str) -> Result<Self> {
        let err = |message: String| Error::Image { path: name.to_string(), message };
        if bytes.is_empty() {
            return Err(err("file is empty".into()));
        }
        let reader = image::ImageReader::new(std::io::Cursor::new(bytes))
            .with_guessed_format()
            .map_err(|e| err(e.to_string()))?;
        if reader.format().is_none() {
            return Err(err("not a PNG or JPEG image".into()));
        }
        let (w, h) = reader.into_dimensions().map_err(|e| err(e.to_string()))?;
        if w == 0 || h == 0 || w > MAX_SIDE || h > MAX_SIDE {
            return Err(err(format!("unsupported dimensions {w}x{h}")));
        }
        let img = image::load_from_memory(bytes).map_err(|e| err(e.to_string()))?.to_rgb8();
        Ok(RgbImage { width: img.width(), height: img.height(), data: img.into_raw() })
    }

    pub fn save_png(&self, path: &Path) -> Result<()> {
        crate::util::fsutil::write_atomic_with(path, |w| {
            let enc = image::codecs::png::PngEncoder::new(w);
            image::ImageEncoder::write_image(
                enc,
                &self.data,
                self.width,
                self.height,
                image::ExtendedColorType::Rgb8,
            )
            .map_err(std::io::Error::other)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_bad_geometry() {
        let buf = vec![0u8; 100];
        assert!(Frame::new(&buf, 0, 1, 3, PixelFormat::Rgb8, false).is_err());
        assert!(Frame::new(&buf, 5, 5, 14, PixelFormat::Rgb8, false).is_err()); // stride < row
        assert!(Frame::new(&buf, 6, 6, 18, PixelFormat::Rgb8, false).is_err()); // buffer short
        assert!(Frame::new(&buf, MAX_SIDE + 1, 1, 100000, PixelFormat::Rgb8, false).is_err());
        assert!(Frame::new(&buf, 5, 5, 15, PixelFormat::Rgb8, false).is_ok());
    }

    #[test]
    fn formats_strides_and_flip_agree() {
        // 2x2 picture: red, green / blue, white; stored RGBA bottom-up with padded rows.
        let top = [[255, 0, 0], [0, 255, 0]];
        let bottom = [[0, 0, 255], [255, 255, 255]];
        let mut rgba = Vec::new();
        for row in [bottom, top] {
            for p in row {
                rgba.extend_from_slice(&[p[0], p[1], p[2], 255]);
            }
            rgba.extend_from_slice(&[9, 9, 9, 9]); // padding
        }
        let f = Frame::new(&rgba, 2, 2, 12, PixelFormat::Rgba8, true).unwrap();
        assert_eq!(f.pixel(0, 0), [255, 0, 0]);
        assert_eq!(f.pixel(1, 1), [255, 255, 255]);
        let mut bgra = rgba.clone();
        for px in bgra.chunks_mut(4) {
            px.swap(0, 2);
        }
        let g = Frame::new(&bgra, 2, 2, 12, PixelFormat::Bgra8, true).unwrap();
        assert_eq!(g.pixel(0, 1), [0, 0, 255]);
        // centre of the picture is the mean of the four pixels
        let c = f.sample(1.0, 1.0, true).unwrap();
        assert!((c[0] - 127.5).abs() < 1e-3 && (c[2] - 127.5).abs() < 1e-3);
        assert!(f.sample(-3.0, 1.0, false).is_none());
    }

    #[test]
    fn decode_rejects_empty_truncated_and_garbage() {
        assert!(RgbImage::decode(&[], "empty").is_err());
        assert!(RgbImage::decode(b"hello world, not an image", "text").is_err());
        let img = RgbImage { width: 4, height: 3, data: vec![7; 36] };
        let mut png = Vec::new();
        image::ImageEncoder::write_image(
            image::codecs::png::PngEncoder::new(&mut png),
            &img.data,
            4,
            3,
            image::ExtendedColorType::Rgb8,
        )
        .unwrap();
        let ok = RgbImage::decode(&png, "ok").unwrap();
        assert_eq!((ok.width, ok.height, ok.data[0]), (4, 3, 7));
        assert!(RgbImage::decode(&png[..png.len() / 2], "truncated").is_err());
    }
}
