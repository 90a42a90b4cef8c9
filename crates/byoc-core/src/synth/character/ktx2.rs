//! KTX2 / Basis Universal textures (`KHR_texture_basisu`), decoded at load time to RGBA8
//! with the pure-Rust `basisu` transcoder (ETC1S and UASTC, the two codecs the
//! extension allows). Only the base level is decoded: the texture's mip chain is built
//! the same way as for PNG or JPEG images.
//!
//! BYOC keeps base colour texels sRGB-encoded (as glTF stores PNG and JPEG base colour
//! textures), so a KTX2 file whose data format descriptor says its texels are linear is
//! encoded to sRGB after transcoding; one that says sRGB is used as it is.

use super::Texture;

/// The 12 bytes every KTX2 file starts with.
pub const MAGIC: [u8; 12] = [0xAB, b'K', b'T', b'X', b' ', b'2', b'0', 0xBB, b'\r', b'\n', 0x1A, b'\n'];

/// What to tell a user whose KTX2 texture cannot be decoded here.
pub const DECOMPRESS_HINT: &str = "decompress the file's textures with `gltf-transform ktxdecompress in.glb out.glb` (or export it again with PNG, JPEG or WebP textures)";

/// Largest base level decoded (texels): 8192 x 8192, 256 MiB of RGBA8.
const MAX_TEXELS: u64 = 1 << 26;

/// Whether `bytes` is a KTX2 file.
pub fn is_ktx2(bytes: &[u8]) -> bool {
    bytes.starts_with(&MAGIC)
}

/// The transfer function named by the data format descriptor (KTX2 spec §3.10 and the
/// Khronos Data Format spec): 1 linear, 2 sRGB; None when the header or descriptor is
/// cut short.
fn transfer_function(bytes: &[u8]) -> Option<u8> {
    let u32_at = |at: usize| bytes.get(at..at + 4).map(|s| u32::from_le_bytes([s[0], s[1], s[2], s[3]]));
    let dfd = u32_at(48)? as usize;
    // dfdTotalSize (4 bytes), then the basic descriptor block: vendor/type (4),
    // version/size (4), then colorModel, colorPrimaries, transferFunction, flags
    bytes.get(dfd.checked_add(4 + 8 + 2)?).copied()
}

/// sRGB encoding of a linear value in 0..=255 (IEC 61966-2-1).
fn linear_to_srgb(v: u8) -> u8 {
    let l = v as f32 / 255.0;
    let s = if l <= 0.003_130_8 { l * 12.92 } else { 1.055 * l.powf(1.0 / 2.4) - 0.055 };
    (s * 255.0 + 0.5).clamp(0.0, 255.0) as u8
}

/// Decodes the base level of a KTX2 (Basis Universal) texture. Errors say what is wrong
/// with the data; they never panic, whatever the bytes.
pub fn decode(bytes: &[u8]) -> Result<Texture, String> {
    if !is_ktx2(bytes) {
        return Err("not a KTX2 file (its first 12 bytes are not the KTX2 identifier)".into());
    }
    // the transcoder is checked against corrupt input, but it is young: a panic inside
    // it must still become an error about this texture, not end the program
    let decoded = std::panic::catch_unwind(|| transcode(bytes)).unwrap_or_else(|_| Err("the Basis Universal transcoder failed on this data (corrupt texture?)".into()))?;
    let (width, height, mut rgba) = decoded;
    if transfer_function(bytes) == Some(1) {
        let table: Vec<u8> = (0..=255u8).map(linear_to_srgb).collect();
        for px in rgba.chunks_exact_mut(4) {
            for c in &mut px[..3] {
                *c = table[*c as usize];
            }
        }
    }
    Ok(Texture::new(width, height, rgba))
}

/// Checks the header's sizes against the file before the transcoder sees them: it
/// allocates what a level's `uncompressedByteLength` says, so a damaged length would
/// ask for hundreds of gigabytes and abort the process (which no error handling can
/// catch).
fn check_header(bytes: &[u8]) -> Result<(), String> {
    let u32_at = |at: usize| bytes.get(at..at + 4).map(|s| u32::from_le_bytes(s.try_into().expect("4 bytes")) as u64);
    let u64_at = |at: usize| bytes.get(at..at + 8).map(|s| u64::from_le_bytes(s.try_into().expect("8 bytes")));
    let short = || "truncated (its header is cut short)".to_string();
    let (width, height) = (u32_at(20).ok_or_else(short)?, u32_at(24).ok_or_else(short)?);
    let (layers, faces, levels) = (u32_at(32).ok_or_else(short)?.max(1), u32_at(36).ok_or_else(short)?, u32_at(40).ok_or_else(short)?.max(1));
    if width == 0 || height == 0 || width * height > MAX_TEXELS {
        return Err(format!("a {width} x {height} texture is empty or too large to decode (at most {MAX_TEXELS} texels)"));
    }
    if !(faces == 1 || faces == 6) || layers > 64 || levels > 32 {
        return Err(format!("has {layers} layers, {faces} faces and {levels} levels: not a texture image"));
    }
    let images = layers * faces;
    for level in 0..levels {
        let at = 80 + 24 * level as usize;
        let (offset, length, unpacked) = (u64_at(at).ok_or_else(short)?, u64_at(at + 8).ok_or_else(short)?, u64_at(at + 16).ok_or_else(short)?);
        if offset.checked_add(length).is_none_or(|end| end > bytes.len() as u64) {
            return Err(format!("truncated (level {level} runs past the end of the data)"));
        }
        // at most 16 bytes per 4 x 4 block (UASTC; every other Basis codec packs tighter)
        let (w, h) = ((width >> level).max(1), (height >> level).max(1));
        let most = w.div_ceil(4) * h.div_ceil(4) * 16 * images;
        if unpacked > most {
            return Err(format!("corrupt (level {level} claims {unpacked} bytes uncompressed, at most {most} fit its size)"));
        }
    }
    Ok(())
}

fn transcode(bytes: &[u8]) -> Result<(u32, u32, Vec<u8>), String> {
    check_header(bytes)?;
    use basisu::{DecodeFlags, Error as E, TargetFormat, Transcoder};
    let why = |e: E| match e {
        E::InvalidData => "corrupt, or not Basis Universal data (KHR_texture_basisu allows only ETC1S and UASTC KTX2 files)".to_string(),
        E::Truncated => "truncated (an offset or length in it runs past the end of the data)".to_string(),
        E::Unsupported { source, .. } => format!("its {source:?} data cannot be decoded to RGBA8 (HDR textures are not supported)"),
        E::UnsupportedFeature(f) => format!("uses a feature the transcoder does not support: {f}"),
        E::VideoRequiresState => "is a video texture, not a still image".to_string(),
        E::InvalidImageOrLevel => "has no base image level".to_string(),
        other => format!("cannot be decoded ({other:?})"),
    };
    let t = Transcoder::new(bytes).map_err(why)?;
    let (width, height) = t.base_dimensions();
    if width == 0 || height == 0 || width as u64 * height as u64 > MAX_TEXELS {
        return Err(format!("a {width} x {height} texture is empty or too large to decode (at most {MAX_TEXELS} texels)"));
    }
    let rgba = t.transcode(0, TargetFormat::Rgba32, DecodeFlags::NONE).map_err(why)?;
    if rgba.len() != width as usize * height as usize * 4 {
        return Err(format!("decoded {} bytes for a {width} x {height} RGBA8 image", rgba.len()));
    }
    Ok((width, height, rgba))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 16 x 16 test images made with the Basis Universal encoder (tests/data/ktx2/README.md):
    /// red, green, blue and mid-grey quadrants.
    const ETC1S: &[u8] = include_bytes!(concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/data/ktx2/quadrants_etc1s.ktx2"));
    const UASTC: &[u8] = include_bytes!(concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/data/ktx2/quadrants_uastc.ktx2"));
    const UASTC_ZSTD: &[u8] = include_bytes!(concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/data/ktx2/quadrants_uastc_zstd.ktx2"));
    const ETC1S_LINEAR: &[u8] = include_bytes!(concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/data/ktx2/quadrants_etc1s_linear.ktx2"));
    const QUADRANTS: [[u8; 3]; 4] = [[220, 40, 30], [40, 200, 60], [30, 50, 210], [128, 128, 128]];

    /// Mean RGB of a quadrant's inner 4 x 4 texels (top-left, top-right, bottom-left, bottom-right).
    fn quadrant(t: &Texture, q: usize) -> [f32; 3] {
        let (x0, y0) = ((q % 2) * 8 + 2, (q / 2) * 8 + 2);
        let mut sum = [0.0; 3];
        for y in y0..y0 + 4 {
            for x in x0..x0 + 4 {
                for c in 0..3 {
                    sum[c] += t.rgba[(y * 16 + x) * 4 + c] as f32 / 16.0;
                }
            }
        }
        sum
    }

    fn assert_quadrants(t: &Texture, expect: [[u8; 3]; 4], tolerance: f32, what: &str) {
        assert_eq!((t.width, t.height, t.rgba.len()), (16, 16, 16 * 16 * 4), "{what}");
        for (q, e) in expect.iter().enumerate() {
            let got = quadrant(t, q);
            for c in 0..3 {
                assert!((got[c] - e[c] as f32).abs() <= tolerance, "{what}: quadrant {q} is {got:?}, expected about {e:?}");
            }
        }
        assert!(t.rgba.chunks_exact(4).all(|p| p[3] == 255), "{what}: opaque");
    }

    #[test]
    fn etc1s_and_uastc_textures_decode_to_their_colours() {
        assert_quadrants(&decode(ETC1S).unwrap(), QUADRANTS, 12.0, "ETC1S (BasisLZ)");
        assert_quadrants(&decode(UASTC).unwrap(), QUADRANTS, 4.0, "UASTC");
        assert_quadrants(&decode(UASTC_ZSTD).unwrap(), QUADRANTS, 4.0, "UASTC + Zstandard");
        assert!(!decode(ETC1S).unwrap().mips.is_empty(), "the mip chain is built");
    }

    #[test]
    fn linear_ktx2_texels_are_encoded_to_srgb() {
        assert_eq!(transfer_function(ETC1S), Some(2));
        assert_eq!(transfer_function(ETC1S_LINEAR), Some(1));
        let srgb = QUADRANTS.map(|q| q.map(linear_to_srgb));
        assert_eq!(srgb[3], [188; 3], "mid-grey in linear light is sRGB 188");
        assert_quadrants(&decode(ETC1S_LINEAR).unwrap(), srgb, 12.0, "ETC1S, linear");
    }

    #[test]
    fn cut_or_damaged_real_ktx2_files_never_panic() {
        for file in [ETC1S, UASTC, UASTC_ZSTD] {
            for cut in 0..file.len() {
                assert!(decode(&file[..cut]).is_err(), "cut at {cut} of {}", file.len());
            }
            // flipped bytes may still decode (to other texels); they must not panic
            for at in 0..file.len() {
                for bit in [0x01u8, 0x80] {
                    let mut b = file.to_vec();
                    b[at] ^= bit;
                    let _ = decode(&b);
                }
            }
        }
    }

    #[test]
    fn srgb_encoding_of_linear_values() {
        assert_eq!(linear_to_srgb(0), 0);
        assert_eq!(linear_to_srgb(255), 255);
        // linear 0.5 is sRGB 0.735
        assert_eq!(linear_to_srgb(128), 188);
        assert!((1..=255u8).all(|v| linear_to_srgb(v) >= linear_to_srgb(v - 1)), "monotonic");
    }

    #[test]
    fn junk_and_truncated_ktx2_are_errors_not_panics() {
        assert!(decode(b"").is_err());
        assert!(decode(b"\x89PNG\r\n\x1a\n").is_err());
        assert!(decode(&MAGIC).is_err(), "the identifier alone");
        let mut header = MAGIC.to_vec();
        header.resize(200, 0);
        assert!(decode(&header).is_err(), "a zeroed header");
        // a header that claims a huge ETC1S texture whose data is missing
        let mut big = MAGIC.to_vec();
        for v in [0u32, 1, 65536, 65536, 0, 0, 1, 1, 1, 80, 44, 0, 0] {
            big.extend_from_slice(&v.to_le_bytes());
        }
        big.resize(256, 0xff);
        assert!(decode(&big).is_err());
        // random bytes after the identifier, of many lengths
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        for len in (0..600).step_by(7) {
            let mut b = MAGIC.to_vec();
            for _ in 0..len {
                seed ^= seed << 13;
                seed ^= seed >> 7;
                seed ^= seed << 17;
                b.push(seed as u8);
            }
            assert!(decode(&b).is_err(), "{len} random bytes decode to nothing");
        }
    }
}
