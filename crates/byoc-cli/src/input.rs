//! Where frames come from on the command line: image files, folders of frames (natural
//! sort: frame2 before frame10) and videos (decoded by `ffmpeg` one frame at a time, so
//! memory stays flat whatever the length).

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};

use crate::error::{Error, Result};
use byoc_core::face::frame::RgbImage;

const IMAGE_EXTENSIONS: &[&str] = &["png", "jpg", "jpeg"];
const VIDEO_EXTENSIONS: &[&str] = &["mp4", "mov", "mkv", "avi", "webm", "m4v", "gif"];

pub struct InputFrame {
    pub image: RgbImage,
    /// Seconds from the start of its input.
    pub time: f64,
    /// File name (images) or `video.mp4#123`.
    pub name: String,
}

enum Item {
    Image(PathBuf),
    Video(PathBuf),
}

/// A sequence of frames over several inputs, in order.
pub struct FrameSource {
    items: std::vec::IntoIter<Item>,
    video: Option<VideoReader>,
    image_fps: f64,
    image_index: usize,
}

/// Natural-order comparison key: digit runs compare as numbers.
pub fn natural_key(s: &str) -> Vec<(u8, u64, String)> {
    let mut out = Vec::new();
    let mut chars = s.chars().peekable();
    while let Some(&c) = chars.peek() {
        if c.is_ascii_digit() {
            let mut n = String::new();
            while let Some(&d) = chars.peek().filter(|d| d.is_ascii_digit()) {
                n.push(d);
                chars.next();
            }
            out.push((0, n.parse().unwrap_or(u64::MAX), n));
        } else {
            let mut t = String::new();
            while let Some(&d) = chars.peek().filter(|d| !d.is_ascii_digit()) {
                t.push(d.to_ascii_lowercase());
                chars.next();
            }
            out.push((1, 0, t));
        }
    }
    out
}

fn extension(p: &Path) -> String {
    p.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase()
}

impl FrameSource {
    /// `image_fps` gives image sequences their timestamps.
    pub fn open(inputs: &[PathBuf], image_fps: f64) -> Result<Self> {
        if inputs.is_empty() {
            return Err(Error::invalid("no input given"));
        }
        if !(image_fps > 0.0 && image_fps.is_finite()) {
            return Err(Error::invalid("fps must be a positive number"));
        }
        let mut items = Vec::new();
        for input in inputs {
            let meta = std::fs::metadata(input).map_err(|e| Error::io(input, e))?;
            if meta.is_dir() {
                let mut files: Vec<PathBuf> = std::fs::read_dir(input)
                    .map_err(|e| Error::io(input, e))?
                    .filter_map(|e| e.ok().map(|e| e.path()))
                    .filter(|p| IMAGE_EXTENSIONS.contains(&extension(p).as_str()))
                    .collect();
                if files.is_empty() {
                    return Err(Error::invalid(format!("{}: folder has no PNG or JPEG frames", input.display())));
                }
                files.sort_by_cached_key(|p| natural_key(&p.file_name().unwrap_or_default().to_string_lossy()));
                items.extend(files.into_iter().map(Item::Image));
            } else if VIDEO_EXTENSIONS.contains(&extension(input).as_str()) {
                items.push(Item::Video(input.clone()));
            } else {
                items.push(Item::Image(input.clone()));
            }
        }
        Ok(FrameSource { items: items.into_iter(), video: None, image_fps, image_index: 0 })
    }
}

impl Iterator for FrameSource {
    type Item = Result<InputFrame>;

    fn next(&mut self) -> Option<Self::Item> {
        loop {
            if let Some(v) = self.video.as_mut() {
                match v.next_frame() {
                    Ok(Some(f)) => return Some(Ok(f)),
                    Ok(None) => self.video = None,
                    Err(e) => {
                        self.video = None;
                        return Some(Err(e));
                    }
                }
            }
            match self.items.next()? {
                Item::Image(p) => {
                    let time = self.image_index as f64 / self.image_fps;
                    self.image_index += 1;
                    let name = p.file_name().unwrap_or_default().to_string_lossy().into_owned();
                    return Some(RgbImage::load(&p).map(|image| InputFrame { image, time, name }).map_err(Error::from));
                }
                Item::Video(p) => match VideoReader::open(&p) {
                    Ok(v) => self.video = Some(v),
                    Err(e) => return Some(Err(e)),
                },
            }
        }
    }
}

/// Raw RGB frames piped from `ffmpeg`.
pub struct VideoReader {
    child: Child,
    width: u32,
    height: u32,
    fps: f64,
    index: usize,
    name: String,
}

fn tool_missing(tool: &str) -> Error {
    Error::Tool {
        tool: tool.into(),
        message: format!("`{tool}` is needed to read videos and was not found on PATH (Debian: apt-get install ffmpeg); image files and folders of frames work without it"),
    }
}

impl VideoReader {
    pub fn open(path: &Path) -> Result<Self> {
        let probe = Command::new("ffprobe")
            .args(["-v", "error", "-select_streams", "v:0", "-show_entries", "stream=width,height,avg_frame_rate,r_frame_rate", "-of", "json"])
            .arg(path)
            .output()
            .map_err(|_| tool_missing("ffprobe"))?;
        if !probe.status.success() {
            return Err(Error::Tool {
                tool: "ffprobe".into(),
                message: format!("{}: {}", path.display(), String::from_utf8_lossy(&probe.stderr).trim()),
            });
        }
        let info: serde_json::Value = serde_json::from_slice(&probe.stdout)
            .map_err(|e| Error::format("ffprobe output", e.to_string()))?;
        let s = &info["streams"][0];
        let (width, height) = (s["width"].as_u64().unwrap_or(0) as u32, s["height"].as_u64().unwrap_or(0) as u32);
        if width == 0 || height == 0 {
            return Err(Error::invalid(format!("{}: no video stream", path.display())));
        }
        let rate = |k: &str| -> Option<f64> {
            let v = s[k].as_str()?;
            let (a, b) = v.split_once('/').unwrap_or((v, "1"));
            let r = a.parse::<f64>().ok()? / b.parse::<f64>().ok()?;
            (r.is_finite() && r > 0.0).then_some(r)
        };
        let fps = rate("avg_frame_rate").or_else(|| rate("r_frame_rate")).unwrap_or(30.0);
        let child = Command::new("ffmpeg")
            .args(["-v", "error", "-nostdin", "-i"])
            .arg(path)
            .args(["-map", "0:v:0", "-f", "rawvideo", "-pix_fmt", "rgb24", "pipe:1"])
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .map_err(|_| tool_missing("ffmpeg"))?;
        let name = path.file_name().unwrap_or_default().to_string_lossy().into_owned();
        Ok(VideoReader { child, width, height, fps, index: 0, name })
    }

    pub fn next_frame(&mut self) -> Result<Option<InputFrame>> {
        let len = self.width as usize * self.height as usize * 3;
        let mut data = vec![0u8; len];
        let out = self.child.stdout.as_mut().expect("stdout is piped");
        let mut filled = 0;
        while filled < len {
            match out.read(&mut data[filled..]) {
                Ok(0) => break,
                Ok(n) => filled += n,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(e) => return Err(Error::io(&self.name, e)),
            }
        }
        if filled < len {
            let status = self.child.wait().map_err(|e| Error::io(&self.name, e))?;
            if !status.success() {
                let mut err = String::new();
                if let Some(mut e) = self.child.stderr.take() {
                    let _ = e.read_to_string(&mut err);
                }
                return Err(Error::Tool { tool: "ffmpeg".into(), message: format!("{}: {}", self.name, err.trim()) });
            }
            return Ok(None); // end of stream (a partial last frame is dropped)
        }
        let frame = InputFrame {
            image: RgbImage { width: self.width, height: self.height, data },
            time: self.index as f64 / self.fps,
            name: format!("{}#{}", self.name, self.index),
        };
        self.index += 1;
        Ok(Some(frame))
    }
}

impl Drop for VideoReader {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn natural_order() {
        let mut v = vec!["frame10.png", "frame2.png", "Frame1.png", "frame9b.png"];
        v.sort_by_key(|s| natural_key(s));
        assert_eq!(v, vec!["Frame1.png", "frame2.png", "frame9b.png", "frame10.png"]);
    }
}

/// Frames `A-B` of a clip (both included, 0-based), as `--head-turns` names them.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FrameSpan(pub std::ops::RangeInclusive<usize>);

impl std::str::FromStr for FrameSpan {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        let bad = || format!("expected frames as FIRST-LAST (0-based, both included, e.g. 0-90), got `{s}`");
        let (a, b) = s.split_once('-').ok_or_else(bad)?;
        let (a, b): (usize, usize) = (a.trim().parse().map_err(|_| bad())?, b.trim().parse().map_err(|_| bad())?);
        if a > b {
            return Err(format!("frames {a}-{b}: the first comes after the last"));
        }
        Ok(FrameSpan(a..=b))
    }
}

/// The `--head-turns` help, shared by the commands that read a clip.
pub const HEAD_TURNS_HELP: &str = "Frames FIRST-LAST where the performer holds a relaxed face and turns their head (left, right, up, down, a tilt; a few seconds): \
    what a turn alone shows of their face is taken out of every frame, as the adapters' training renders have it taken out";
