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
mod tests {
    use super::*;
    use crate::image::io::write_png_gray16;

    #[test]
    fn quantize_matches_the_devkit_formula() {
        assert_eq!(quantize_kitti(0.0), 32768);
        assert_eq!(quantize_kitti(-0.0), 32768);
        assert_eq!(quantize_kitti(1.0), 32768 + 64);
        assert_eq!(quantize_kitti(-1.0), 32768 - 64);
        assert_eq!(quantize_kitti(0.5 / 64.0), 32769); // halves round up
        assert_eq!(quantize_kitti(-0.5 / 64.0), 32768);
        assert_eq!(quantize_kitti(0.49 / 64.0), 32768);
        assert_eq!(quantize_kitti(-0.51 / 64.0), 32767);
        assert_eq!(quantize_kitti(512.0 - 1.0 / 64.0), 65535);
        assert_eq!(quantize_kitti(512.0), 65535);
        assert_eq!(quantize_kitti(-512.0), 0);
        assert_eq!(quantize_kitti(-1e6), 0);
        assert_eq!(quantize_kitti(f32::INFINITY), 65535);
        assert_eq!(quantize_kitti(f32::NEG_INFINITY), 0);
        assert_eq!(quantize_kitti(f32::NAN), 32768);
        for q in [0u16, 1, 32767, 32768, 32769, 65534, 65535] {
            assert_eq!(quantize_kitti(dequantize_kitti(q)), q);
        }
    }

    #[test]
    fn kitti_round_trip_is_exact_and_stable() {
        let dir = tempfile::tempdir().unwrap();
        let (p1, p2) = (dir.path().join("a.png"), dir.path().join("b.png"));
        let u = vec![0.0, 1.3, -2.71, 600.0, -600.0, 0.01, f32::NAN, 5.0];
        let v = vec![-0.0, 0.5, 100.125, -511.99, 3.0, f32::INFINITY, 1.0, -5.0];
        let valid = vec![true, true, true, true, true, true, true, false];
        write_kitti_flow(&p1, 4, 2, &u, &v, &valid).unwrap();
        let f = read_kitti_flow(&p1).unwrap();
        assert_eq!((f.width, f.height), (4, 2));
        // Non-finite flow (pixels 5 and 6) is written invalid, as is the pixel marked invalid,
        // and flow beyond the format's range (pixels 3 and 4, |u| = 600 px): not clamped.
        let expect_valid = vec![true, true, true, false, false, false, false, false];
        assert_eq!(f.valid, expect_valid);
        for i in 0..8 {
            if expect_valid[i] {
                assert_eq!(f.u[i], dequantize_kitti(quantize_kitti(u[i])), "u[{i}]");
                assert_eq!(f.v[i], dequantize_kitti(quantize_kitti(v[i])), "v[{i}]");
            } else {
                assert_eq!((f.u[i], f.v[i]), (0.0, 0.0));
            }
        }
        assert_eq!(f.v[2], 100.125); // a multiple of 1/64 is stored exactly
        write_kitti_flow(&p2, f.width, f.height, &f.u, &f.v, &f.valid).unwrap();
        assert_eq!(std::fs::read(&p1).unwrap(), std::fs::read(&p2).unwrap());
    }

    #[test]
    fn flow_beyond_the_range_is_invalid_not_clamped() {
        // The case: a 643.57 px flow used to be stored as 511.98 px, marked valid.
        let lo = -512.0 - 1.0 / 128.0; // rounds to code 0 (halves up)
        let hi = 512.0 - 1.0 / 128.0; // rounds up to code 65536: not storable
        assert_eq!(kitti_code(lo), Some(0));
        assert_eq!(kitti_code(lo - 1e-4), None);
        assert_eq!(kitti_code(hi - 1e-4), Some(65535));
        assert_eq!(kitti_code(hi), None);
        assert_eq!(kitti_code(512.0 - 1.0 / 64.0), Some(65535));
        assert_eq!(kitti_code(f32::NAN), None);
        assert_eq!(kitti_code(1.0), Some(quantize_kitti(1.0)));
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("far.png");
        let u = [643.57, -643.57, 0.0, 0.0, hi - 1e-4, lo];
        let v = [0.0, 0.0, 643.57, -512.5, 0.0, 0.0];
        write_kitti_flow(&path, 6, 1, &u, &v, &[true; 6]).unwrap();
        let img = image::open(&path).unwrap().to_rgb16();
        let blue: Vec<u16> = img.as_raw().chunks(3).map(|p| p[2]).collect();
        assert_eq!(blue, [0, 0, 0, 0, 1, 1]);
        let f = read_kitti_flow(&path).unwrap();
        assert_eq!((f.u[4], f.u[5]), (512.0 - 1.0 / 64.0, -512.0));
    }

    #[test]
    fn kitti_png_holds_the_documented_samples() {
        // Decoded independently of our reader: the image crate's generic path.
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("k.png");
        write_kitti_flow(&path, 2, 1, &[1.0, 9.0], &[-2.0, 9.0], &[true, false]).unwrap();
        let img = image::open(&path).unwrap();
        assert_eq!(img.color(), image::ColorType::Rgb16);
        assert_eq!(img.to_rgb16().as_raw(), &[32768 + 64, 32768 - 128, 1, 0, 0, 0]);
    }

    #[test]
    fn depth_png_round_trip_in_millimetres() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("d.png");
        let z = vec![
            1.0,
            0.0015,
            2.3456,
            65.5349,
            65.5356,
            100.0,
            -1.0,
            0.0,
            f32::INFINITY,
            f32::NAN,
            0.0004,
            0.001,
        ];
        write_depth_mm_png(&path, 6, 2, &z).unwrap();
        let (w, h, mm) = read_depth_mm_png(&path).unwrap();
        assert_eq!((w, h), (6, 2));
        assert_eq!(mm, vec![1000, 2, 2346, 65535, 0, 0, 0, 0, 0, 0, 0, 1]);
        assert_eq!(depth_mm_to_m(1000), 1.0);
        assert_eq!(depth_mm_to_m(2346), 2.346);
        assert!(depth_mm_to_m(0).is_nan());
        assert_eq!(image::open(&path).unwrap().color(), image::ColorType::L16);
    }

    #[test]
    fn gray16_round_trip() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("ids.png");
        let values: Vec<u16> = vec![0, 1, 255, 256, 4095, 65535, 0x1234, 0xfedc];
        write_png_gray16(&path, 2, 4, &values).unwrap();
        assert_eq!(read_png_gray16(&path).unwrap(), (2, 4, values));
    }

    #[test]
    fn wrong_or_broken_files_are_errors() {
        let dir = tempfile::tempdir().unwrap();
        let grey = dir.path().join("grey.png");
        write_png_gray16(&grey, 2, 2, &[1, 2, 3, 4]).unwrap();
        let msg = read_kitti_flow(&grey).unwrap_err().to_string();
        assert!(msg.contains("grey.png") && msg.contains("16-bit RGB"), "{msg}");
        let flow = dir.path().join("flow.png");
        write_kitti_flow(&flow, 2, 2, &[0.0; 4], &[0.0; 4], &[true; 4]).unwrap();
        assert!(read_png_gray16(&flow).unwrap_err().to_string().contains("16-bit grey"));
        let rgb8 = dir.path().join("rgb8.png");
        crate::image::io::write_png_rgb8(&rgb8, 1, 1, &[1, 2, 3]).unwrap();
        assert!(read_kitti_flow(&rgb8).is_err());

        let bytes = std::fs::read(&flow).unwrap();
        let cut = dir.path().join("cut.png");
        let good = read_kitti_flow(&flow).unwrap();
        for len in 0..bytes.len() {
            std::fs::write(&cut, &bytes[..len]).unwrap();
            match read_kitti_flow(&cut) {
                Err(Error::Format { .. }) => {}
                // The decoder does not insist on the final 12-byte IEND chunk; the pixels it
                // returns then are complete (checked against the full file).
                Ok(f) if len >= bytes.len() - 12 => assert_eq!(f, good),
                other => panic!("{len} of {} bytes: {other:?}", bytes.len()),
            }
        }
        std::fs::write(&cut, b"not a png at all").unwrap();
        assert!(read_png_gray16(&cut).unwrap_err().to_string().contains("cut.png"));
        assert!(matches!(
            read_png_gray16(&dir.path().join("none.png")),
            Err(Error::Usage(_))
        ));
    }

    #[test]
    fn writers_reject_bad_sizes() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("x.png");
        assert!(write_kitti_flow(&path, 2, 2, &[0.0; 4], &[0.0; 4], &[true; 3]).is_err());
        assert!(write_kitti_flow(&path, 0, 0, &[], &[], &[]).is_err());
        assert!(write_depth_mm_png(&path, 3, 1, &[1.0; 2]).is_err());
        assert!(!path.exists());
    }
}
