//! 16-bit PNG ground truth: KITTI 2015 optical flow (Menze & Geiger 2015, "Object Scene Flow for
//! Autonomous Vehicles", CVPR; format as in the KITTI stereo/flow devkit `io_flow.h` and
//! `flow_write.m`), millimetre depth, and 16-bit grey (instance ids).
//!
//! KITTI flow PNG: 16-bit RGB, row-major, row 0 at the top. For a valid pixel
//! `R = u * 64 + 2^15`, `G = v * 64 + 2^15` (flow in pixels, `u` rightwards, `v` downwards;
//! rounded to nearest, so flow is stored in steps of 1/64 px within `[-512, +511.984375]` px)
//! and `B = 1`. An invalid pixel is stored as `(0, 0, 0)`, as the devkit's C++ `writeFlowField`
//! does. A flow component that does not round into `[0, 65535]` (beyond about +/-512 px) cannot
//! be stored: [`write_kitti_flow`] writes that pixel invalid rather than clamped (the devkit
//! clamps and keeps it valid, which stores a wrong flow as if it were true). Reading follows the devkit's `readFlowField`: a pixel is
//! valid iff `B > 0`, and then `u = (R - 2^15) / 64`, `v = (G - 2^15) / 64`; an invalid pixel
//! reads as `u = v = 0`.
//!
//! Millimetre depth PNG: 16-bit grey, `round(z * 1000)` for a depth `z` in metres, `0` meaning
//! "no depth" (the convention of ScanNet, NYU Depth v2 raw and most RGB-D sensor SDKs; note that
//! KITTI's depth benchmark scales by 256 and TUM RGB-D by 5000, so those are *not* this format).

use crate::error::{Error, Result};
use crate::image::io::write_atomic;
use std::path::Path;

/// KITTI flow scale: stored units per pixel of flow.
pub const KITTI_FLOW_SCALE: f32 = 64.0;

/// KITTI flow offset: the stored value of zero flow, `2^15`.
pub const KITTI_FLOW_OFFSET: u16 = 1 << 15;

/// Largest depth (metres) the millimetre PNG can hold: 65535 mm.
pub const DEPTH_MM_MAX_M: f32 = 65.535;

/// A KITTI flow field as read from a PNG: planes of `width * height` values, row-major, row 0 at
/// the top.
#[derive(Clone, Debug, PartialEq)]
pub struct KittiFlow {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// Horizontal flow, pixels (positive rightwards), a multiple of 1/64; 0 where invalid.
    pub u: Vec<f32>,
    /// Vertical flow, pixels (positive downwards), a multiple of 1/64; 0 where invalid.
    pub v: Vec<f32>,
    /// Whether each pixel has flow (the blue channel is nonzero).
    pub valid: Vec<bool>,
}

/// Encodes one flow component `x` (pixels) as KITTI stores it: `round(x * 64 + 2^15)`, halves
/// rounded up, clamped to `[0, 65535]` (so `+inf` gives 65535, `-inf` gives 0). NaN gives
/// `2^15` (zero flow); [`write_kitti_flow`] marks a pixel with non-finite flow invalid instead.
///
/// The C++ devkit truncates instead of rounding; its Matlab `flow_write.m` (`uint16(...)`)
/// rounds to nearest, as here, which halves the worst-case quantisation error to 1/128 px.
pub fn quantize_kitti(x: f32) -> u16 {
    if x.is_nan() {
        return KITTI_FLOW_OFFSET;
    }
    // Exact for every f32 that matters: x * 64 is exact, and the f64 sum keeps all the bits
    // that decide the rounding (tiny |x| cannot land on a half).
    let q = (f64::from(x) * f64::from(KITTI_FLOW_SCALE) + f64::from(KITTI_FLOW_OFFSET) + 0.5).floor();
    q.clamp(0.0, 65535.0) as u16
}

/// The stored value of a flow component `x` (pixels), `round(x * 64 + 2^15)` with halves
/// rounded up, or `None` when that falls outside `[0, 65535]` or `x` is not finite: the flow
/// cannot be stored. Representable: `-512 - 1/128 <= x < 512 - 1/128`, i.e. every `x` that
/// rounds to a multiple of 1/64 in `[-512, 511.984375]` px.
pub fn kitti_code(x: f32) -> Option<u16> {
    if !x.is_finite() {
        return None;
    }
    let q = (f64::from(x) * f64::from(KITTI_FLOW_SCALE) + f64::from(KITTI_FLOW_OFFSET) + 0.5).floor();
    (0.0..=65535.0).contains(&q).then_some(q as u16)
}

/// Decodes a stored KITTI flow component to pixels: `(q - 2^15) / 64` (exact in f32).
pub fn dequantize_kitti(q: u16) -> f32 {
    (f32::from(q) - f32::from(KITTI_FLOW_OFFSET)) / KITTI_FLOW_SCALE
}

/// Checks a PNG size and the lengths of the planes that fill it.
fn check_size(path: &Path, width: u32, height: u32, lens: &[usize]) -> Result<usize> {
    let n = width as usize * height as usize;
    if width == 0 || height == 0 {
        return Err(Error::Encode {
            path: path.to_path_buf(),
            message: format!("cannot write a {width}x{height} PNG (both sides must be at least 1 pixel)"),
        });
    }
    if let Some(len) = lens.iter().find(|&&l| l != n) {
        return Err(Error::Encode {
            path: path.to_path_buf(),
            message: format!("cannot write PNG: a plane holds {len} values, expected {width}x{height} = {n}"),
        });
    }
    Ok(n)
}

/// Encodes 16-bit samples (native-endian, as `image` 0.25 expects) as a PNG and writes it
/// atomically.
fn write_png16(path: &Path, width: u32, height: u32, samples: &[u16], color: image::ExtendedColorType) -> Result<()> {
    let bytes_in: Vec<u8> = samples.iter().flat_map(|v| v.to_ne_bytes()).collect();
    let mut bytes = Vec::new();
    let encoder = image::codecs::png::PngEncoder::new(&mut bytes);
    image::ImageEncoder::write_image(encoder, &bytes_in, width, height, color).map_err(|e| Error::Encode {
        path: path.to_path_buf(),
        message: format!("cannot encode PNG: {e}"),
    })?;
    write_atomic(path, &bytes)
}

/// Reads a PNG file and decodes it, whatever its colour type.
fn read_png(path: &Path) -> Result<image::DynamicImage> {
    let bytes = crate::input::read_bytes(path, "PNG file", crate::input::BINARY_MAX_BYTES)?;
    image::load_from_memory_with_format(&bytes, image::ImageFormat::Png).map_err(|e| Error::Format {
        path: path.to_path_buf(),
        message: format!("cannot decode PNG: {e}"),
    })
}

/// An error for a PNG of the wrong colour type.
fn wrong_type(path: &Path, img: &image::DynamicImage, expected: &str) -> Error {
    Error::Format {
        path: path.to_path_buf(),
        message: format!(
            "PNG is {:?}, expected {expected} (values would not mean what they say if converted)",
            img.color()
        ),
    }
}

/// Writes a flow field (pixels; `u` rightwards, `v` downwards; row-major, row 0 at the top) as a
/// KITTI 2015 flow PNG, atomically (see the module docs for the encoding). A pixel is written
/// valid iff `valid` is true and both components can be stored ([`kitti_code`]: finite, within
/// about `[-512, 512)` px); invalid pixels are `(0, 0, 0)`. So flow beyond the format's range
/// is marked invalid, never clamped into a wrong valid value (the devkit clamps).
///
/// Errors (`Error::Encode`, naming the path) on a zero size or planes that do not hold `width * height` values;
/// `Error::Io` if the file cannot be written.
pub fn write_kitti_flow(path: &Path, width: u32, height: u32, u: &[f32], v: &[f32], valid: &[bool]) -> Result<()> {
    let n = check_size(path, width, height, &[u.len(), v.len(), valid.len()])?;
    let mut rgb = Vec::with_capacity(3 * n);
    for ((&a, &b), &ok) in u.iter().zip(v).zip(valid) {
        match (ok, kitti_code(a), kitti_code(b)) {
            (true, Some(qa), Some(qb)) => rgb.extend_from_slice(&[qa, qb, 1]),
            _ => rgb.extend_from_slice(&[0, 0, 0]),
        }
    }
    write_png16(path, width, height, &rgb, image::ExtendedColorType::Rgb16)
}

/// Reads a KITTI 2015 flow PNG (16-bit RGB; see the module docs). Invalid pixels (`B == 0`) read
/// as `u = v = 0`.
///
/// Errors: `Error::Io` if the file cannot be read; `Error::Format`, naming the path, if it is not
/// a decodable PNG or not 16-bit RGB.
pub fn read_kitti_flow(path: &Path) -> Result<KittiFlow> {
    let img = read_png(path)?;
    let (width, height) = (img.width(), img.height());
    let image::DynamicImage::ImageRgb16(buf) = img else {
        return Err(wrong_type(path, &img, "16-bit RGB (KITTI flow)"));
    };
    let n = width as usize * height as usize;
    let (mut u, mut v, mut valid) = (Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n));
    for px in buf.as_raw().chunks_exact(3) {
        let ok = px[2] > 0;
        u.push(if ok { dequantize_kitti(px[0]) } else { 0.0 });
        v.push(if ok { dequantize_kitti(px[1]) } else { 0.0 });
        valid.push(ok);
    }
    Ok(KittiFlow {
        width,
        height,
        u,
        v,
        valid,
    })
}

/// Encodes a depth `z` (metres) as millimetres: `round(z * 1000)` (halves up), or 0 ("no depth")
/// if `z` is not finite, `z <= 0`, or `z * 1000` rounds above 65535 (`z >= 65.5355` m, as f32:
/// the f32 nearest 65.5355 is just below it and still gives 65535). A positive depth below 0.5 mm
/// also rounds to 0.
pub fn depth_m_to_mm(z: f32) -> u16 {
    if !z.is_finite() || z <= 0.0 {
        return 0;
    }
    let mm = (f64::from(z) * 1000.0 + 0.5).floor();
    if mm > 65535.0 { 0 } else { mm as u16 }
}

/// Decodes stored millimetres to metres: `mm / 1000`, and NaN for 0 ("no depth"; NaN rather than
/// `+inf` because 0 also covers out-of-range depths, so it is "unknown", not "infinitely far").
pub fn depth_mm_to_m(mm: u16) -> f32 {
    if mm == 0 { f32::NAN } else { f32::from(mm) / 1000.0 }
}

/// Writes a depth map (metres, distance along the camera's optical axis, row-major, row 0 at the
/// top) as a 16-bit grey PNG in millimetres, atomically (see [`depth_m_to_mm`]: 0 = no depth).
///
/// Errors (`Error::Encode`, naming the path) on a zero size or a plane that does not hold `width * height`
/// values; `Error::Io` if the file cannot be written.
pub fn write_depth_mm_png(path: &Path, width: u32, height: u32, depth_z_m: &[f32]) -> Result<()> {
    check_size(path, width, height, &[depth_z_m.len()])?;
    let mm: Vec<u16> = depth_z_m.iter().map(|&z| depth_m_to_mm(z)).collect();
    write_png16(path, width, height, &mm, image::ExtendedColorType::L16)
}

/// Reads a millimetre depth PNG as written by [`write_depth_mm_png`]: `(width, height, mm)` with
/// the raw 16-bit values (millimetres, 0 = no depth); convert with [`depth_mm_to_m`].
///
/// Errors as [`read_png_gray16`].
pub fn read_depth_mm_png(path: &Path) -> Result<(u32, u32, Vec<u16>)> {
    read_png_gray16(path)
}

/// Reads a 16-bit greyscale PNG (such as camsim's instance-id maps, written by
/// `io::write_png_gray16`): `(width, height, values)`, row-major, row 0 at the top.
///
/// Errors: `Error::Io` if the file cannot be read; `Error::Format`, naming the path, if it is not
/// a decodable PNG or not 16-bit grey (an 8-bit or colour PNG is refused, not converted).
pub fn read_png_gray16(path: &Path) -> Result<(u32, u32, Vec<u16>)> {
    let img = read_png(path)?;
    let (width, height) = (img.width(), img.height());
    match img {
        image::DynamicImage::ImageLuma16(buf) => Ok((width, height, buf.into_raw())),
        other => Err(wrong_type(path, &other, "16-bit grey")),
    }
}

#[cfg(test)]
#[path = "kitti_tests.rs"]
mod tests;
