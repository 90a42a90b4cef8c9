//! Frames from the host: a picture in memory (`byoc_frame`) and its pixel formats,
//! checked and turned into the core's frame.

use byoc_core::face::frame::{Frame, PixelFormat};

use crate::arguments::{flag, slice_in};
use crate::boundary::{FfiResult, Failure};

/// Pixel formats of byoc_frame.format.
pub const BYOC_PIXEL_RGB8: u32 = 0;
pub const BYOC_PIXEL_RGBA8: u32 = 1;
pub const BYOC_PIXEL_BGRA8: u32 = 2;

/// A picture in memory. `data_len` bytes at `data`; rows `stride` bytes apart;
/// `bottom_up` = 1 when the first row is the bottom one (Unity textures).
#[repr(C)]
#[derive(Clone, Copy)]
pub struct byoc_frame {
    pub data: *const u8,
    pub data_len: usize,
    pub width: u32,
    pub height: u32,
    pub stride: u32,
    /// `BYOC_PIXEL_*`
    pub format: u32,
    pub bottom_up: u32,
}

pub(crate) fn frame_from<'a>(f: *const byoc_frame) -> FfiResult<Frame<'a>> {
    if f.is_null() {
        return Err(Failure::null("frame"));
    }
    // SAFETY: non-NULL; the caller promises a valid struct.
    let f = unsafe { *f };
    let format = match f.format {
        BYOC_PIXEL_RGB8 => PixelFormat::Rgb8,
        BYOC_PIXEL_RGBA8 => PixelFormat::Rgba8,
        BYOC_PIXEL_BGRA8 => PixelFormat::Bgra8,
        k => return Err(Failure::invalid(format!("unknown pixel format {k}"))),
    };
    let data = slice_in(f.data, f.data_len, "frame data")?;
    if data.is_empty() {
        return Err(Failure::invalid("frame data is empty"));
    }
    Ok(Frame::new(data, f.width, f.height, f.stride as usize, format, flag(f.bottom_up, "bottom_up")?)?)
}
