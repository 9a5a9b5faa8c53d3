//! Middlebury optical flow `.flo` files (Baker et al. 2011, "A Database and Evaluation Methodology
//! for Optical Flow", IJCV 92(1); format as in the benchmark's `flowIO.cpp`).
//!
//! Layout, all little-endian:
//!
//! | bytes        | contents                                                      |
//! |--------------|---------------------------------------------------------------|
//! | 0..4         | tag: f32 `202021.25`, the ASCII bytes `PIEH`                  |
//! | 4..8         | width, i32                                                    |
//! | 8..12        | height, i32                                                   |
//! | 12..         | `width * height` pairs `(u, v)` of f32, row-major, row 0 top  |
//!
//! `u` is the horizontal displacement (pixels, positive to the right) and `v` the vertical
//! displacement (pixels, positive downwards) of each pixel of the first frame.
//!
//! Middlebury's "unknown flow" convention: a pixel whose `|u|` or `|v|` exceeds `1e9` (see
//! [`UNKNOWN_FLOW_THRESHOLD`]) has no known flow. camsim writes a full motion field, so it never
//! writes such values itself; the reader returns every value unchanged, bit for bit, and leaves
//! the convention to the caller (see [`is_unknown_flow`]).

use crate::error::{Error, Result};
use crate::image::io::write_atomic;
use std::path::Path;

/// The `.flo` tag: the f32 `202021.25`, whose little-endian bytes spell `PIEH`.
pub const FLO_TAG: f32 = 202021.25;

/// Largest width or height (pixels) [`decode_flo`] accepts; larger headers are treated as corrupt.
pub const FLO_MAX_DIM: u32 = 1 << 16;

/// Middlebury's threshold: a flow component with magnitude above this (pixels) means "unknown".
pub const UNKNOWN_FLOW_THRESHOLD: f32 = 1e9;

/// Bytes before the flow data: tag, width, height.
const HEADER_BYTES: usize = 12;

/// True if the flow vector `(u, v)` (pixels) is "unknown" under the Middlebury convention:
/// `|u| > 1e9` or `|v| > 1e9`. NaN is not unknown by this rule (the reference code compares
/// magnitudes, and NaN compares false).
pub fn is_unknown_flow(u: f32, v: f32) -> bool {
    u.abs() > UNKNOWN_FLOW_THRESHOLD || v.abs() > UNKNOWN_FLOW_THRESHOLD
}

/// Why flow planes cannot be written as a `.flo` file.
#[derive(Debug, thiserror::Error)]
enum PlaneError {
    /// A side is 0 or above [`FLO_MAX_DIM`].
    #[error("flow size {width}x{height} is outside 1..={FLO_MAX_DIM} pixels per side")]
    Size { width: u32, height: u32 },
    /// A plane does not hold `width * height` values.
    #[error("flow planes hold {u} (u) and {v} (v) values, expected {width}x{height} = {n}")]
    Planes {
        u: usize,
        v: usize,
        width: u32,
        height: u32,
        n: usize,
    },
}

/// Checks `width` and `height` against [`FLO_MAX_DIM`] and the plane lengths against
/// `width * height`.
fn check_planes(width: u32, height: u32, u: &[f32], v: &[f32]) -> std::result::Result<(), PlaneError> {
    if width == 0 || height == 0 || width > FLO_MAX_DIM || height > FLO_MAX_DIM {
        return Err(PlaneError::Size { width, height });
    }
    let n = width as usize * height as usize;
    if u.len() != n || v.len() != n {
        return Err(PlaneError::Planes {
            u: u.len(),
            v: v.len(),
            width,
            height,
            n,
        });
    }
    Ok(())
}

/// Why bytes are not a well-formed Middlebury `.flo` file (see [`decode_flo`]). Displayed as
/// `not a valid .flo file: ...`, without a path ([`read_flo`] adds it).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum FloError {
    /// Fewer bytes than the 12-byte header.
    #[error("not a valid .flo file: {len} bytes, shorter than the 12-byte header")]
    Short {
        /// The number of bytes.
        len: usize,
    },
    /// The first four bytes are not `PIEH`.
    #[error("not a valid .flo file: tag is {text:?} (f32 {tag}), expected \"PIEH\" (f32 202021.25)")]
    Tag {
        /// The four tag bytes, as text (lossy UTF-8).
        text: String,
        /// The tag bytes read as a little-endian f32.
        tag: f32,
    },
    /// A header width or height outside `1..=2^16`.
    #[error("not a valid .flo file: header size {width}x{height} is outside 1..={max} pixels per side")]
    Size {
        /// The header's width.
        width: i32,
        /// The header's height.
        height: i32,
        /// The largest side accepted, [`FLO_MAX_DIM`].
        max: i32,
    },
    /// A length other than `12 + 8 * width * height` bytes.
    #[error("not a valid .flo file: {what}: {len} bytes, a {width}x{height} flow needs {expected}")]
    Length {
        /// `truncated` or `too long`.
        what: &'static str,
        /// The number of bytes.
        len: usize,
        /// The header's width.
        width: i32,
        /// The header's height.
        height: i32,
        /// The number of bytes the header calls for.
        expected: u64,
    },
}

/// Encodes a flow field (pixels; `u` rightwards, `v` downwards; row-major, row 0 at the top) as
/// the bytes of a Middlebury `.flo` file. Every value is stored bit for bit (NaN payloads and
/// negative zero included).
///
/// # Panics
/// If `width` or `height` is 0 or above [`FLO_MAX_DIM`], or `u` or `v` does not hold
/// `width * height` values (a programming error; [`write_flo`] checks and returns an error).
pub fn encode_flo(width: u32, height: u32, u: &[f32], v: &[f32]) -> Vec<u8> {
    if let Err(e) = check_planes(width, height, u, v) {
        panic!("encode_flo: {e}");
    }
    let mut out = Vec::with_capacity(HEADER_BYTES + 8 * u.len());
    out.extend_from_slice(&FLO_TAG.to_le_bytes());
    out.extend_from_slice(&(width as i32).to_le_bytes());
    out.extend_from_slice(&(height as i32).to_le_bytes());
    for (a, b) in u.iter().zip(v) {
        out.extend_from_slice(&a.to_bits().to_le_bytes());
        out.extend_from_slice(&b.to_bits().to_le_bytes());
    }
    out
}

/// Decodes the bytes of a Middlebury `.flo` file into `(width, height, u, v)` (pixels,
/// row-major, row 0 at the top), every value bit for bit.
///
/// Errors ([`FloError`], without a path; [`read_flo`] adds it) on a wrong tag, a width or
/// height outside `1..=2^16`, or a length other than `12 + 8 * width * height` bytes.
pub fn decode_flo(bytes: &[u8]) -> std::result::Result<(u32, u32, Vec<f32>, Vec<f32>), FloError> {
    if bytes.len() < HEADER_BYTES {
        return Err(FloError::Short { len: bytes.len() });
    }
    let word = |i: usize| [bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]];
    let tag = f32::from_le_bytes(word(0));
    if tag != FLO_TAG {
        return Err(FloError::Tag {
            text: String::from_utf8_lossy(&bytes[0..4]).into_owned(),
            tag,
        });
    }
    let w = i32::from_le_bytes(word(4));
    let h = i32::from_le_bytes(word(8));
    let max = FLO_MAX_DIM as i32;
    if w <= 0 || h <= 0 || w > max || h > max {
        return Err(FloError::Size {
            width: w,
            height: h,
            max,
        });
    }
    let n = w as usize * h as usize;
    let expected = HEADER_BYTES as u64 + 8 * n as u64;
    if bytes.len() as u64 != expected {
        let what = if (bytes.len() as u64) < expected {
            "truncated"
        } else {
            "too long"
        };
        return Err(FloError::Length {
            what,
            len: bytes.len(),
            width: w,
            height: h,
            expected,
        });
    }
    let mut u = Vec::with_capacity(n);
    let mut v = Vec::with_capacity(n);
    for pair in bytes[HEADER_BYTES..].chunks_exact(8) {
        u.push(f32::from_bits(u32::from_le_bytes([pair[0], pair[1], pair[2], pair[3]])));
        v.push(f32::from_bits(u32::from_le_bytes([pair[4], pair[5], pair[6], pair[7]])));
    }
    Ok((w as u32, h as u32, u, v))
}

/// Writes a flow field (pixels; `u` rightwards, `v` downwards; row-major, row 0 at the top) as a
/// Middlebury `.flo` file, atomically (see [`write_atomic`]).
///
/// Errors (`Error::Encode`, naming the path) if `width` or `height` is outside `1..=2^16` or the planes do not
/// hold `width * height` values each; `Error::Io` if the file cannot be written.
pub fn write_flo(path: &Path, width: u32, height: u32, u: &[f32], v: &[f32]) -> Result<()> {
    check_planes(width, height, u, v).map_err(|e| Error::Encode {
        path: path.to_path_buf(),
        message: format!("cannot write .flo: {e}"),
    })?;
    write_atomic(path, &encode_flo(width, height, u, v))
}

/// Reads a Middlebury `.flo` file into `(width, height, u, v)` (pixels, row-major, row 0 at the
/// top), every value bit for bit; "unknown" values (`|x| > 1e9`) are returned as stored.
///
/// Errors: `Error::Usage` (exit code 2) for a missing path, a folder, a pipe, a device or a
/// file over [`crate::input::BINARY_MAX_BYTES`]; `Error::Io` if it cannot be read;
/// `Error::Format`, naming the path, if it is not a well-formed `.flo` file (see [`decode_flo`]).
pub fn read_flo(path: &Path) -> Result<(u32, u32, Vec<f32>, Vec<f32>)> {
    let bytes = crate::input::read_bytes(path, ".flo flow file", crate::input::BINARY_MAX_BYTES)?;
    decode_flo(&bytes).map_err(|e| Error::Format {
        path: path.to_path_buf(),
        message: e.to_string(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> (u32, u32, Vec<f32>, Vec<f32>) {
        let u = vec![0.0, -0.0, 1.5, -3.25, f32::MIN_POSITIVE, 1e-45, f32::MAX, 1e10, -7.0];
        let nan_payload = f32::from_bits(0x7fc0_1234);
        let neg_nan = f32::from_bits(0xffa0_0001); // signalling NaN with the sign bit set
        let v = vec![
            nan_payload,
            neg_nan,
            f32::INFINITY,
            f32::NEG_INFINITY,
            -1e-38,
            0.1,
            -0.0,
            2.0,
            1e-40,
        ];
        (3, 3, u, v)
    }

    fn bits(x: &[f32]) -> Vec<u32> {
        x.iter().map(|f| f.to_bits()).collect()
    }

    #[test]
    fn header_is_pieh_and_little_endian() {
        let bytes = encode_flo(2, 1, &[1.0, 2.0], &[3.0, 4.0]);
        assert_eq!(&bytes[0..4], b"PIEH");
        assert_eq!(&bytes[4..8], &[2, 0, 0, 0]);
        assert_eq!(&bytes[8..12], &[1, 0, 0, 0]);
        assert_eq!(&bytes[12..16], &1.0f32.to_le_bytes());
        assert_eq!(&bytes[16..20], &3.0f32.to_le_bytes());
        assert_eq!(bytes.len(), 12 + 2 * 8);
    }

    #[test]
    fn round_trip_is_bit_exact() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("f.flo");
        let (w, h, u, v) = sample();
        write_flo(&path, w, h, &u, &v).unwrap();
        let (w2, h2, u2, v2) = read_flo(&path).unwrap();
        assert_eq!((w2, h2), (w, h));
        assert_eq!(bits(&u2), bits(&u));
        assert_eq!(bits(&v2), bits(&v));
        assert_eq!(std::fs::read(&path).unwrap(), encode_flo(w, h, &u, &v));
    }

    #[test]
    fn unknown_flow_convention() {
        assert!(is_unknown_flow(1e10, 0.0));
        assert!(is_unknown_flow(0.0, -1e10));
        assert!(!is_unknown_flow(1e9, -1e9));
        assert!(!is_unknown_flow(f32::NAN, 0.0));
    }

    #[test]
    fn every_truncation_is_an_error() {
        let (w, h, u, v) = sample();
        let bytes = encode_flo(w, h, &u, &v);
        for len in 0..bytes.len() {
            let e = decode_flo(&bytes[..len]).unwrap_err();
            assert!(matches!(e, FloError::Short { .. } | FloError::Length { .. }), "{e}");
        }
        let mut long = bytes.clone();
        long.push(0);
        assert!(decode_flo(&long).unwrap_err().to_string().contains("too long"));
    }

    #[test]
    fn bad_headers_are_errors() {
        let mut bytes = encode_flo(1, 1, &[0.0], &[0.0]);
        bytes[0] = b'X';
        assert!(decode_flo(&bytes).unwrap_err().to_string().contains("tag"));
        for (w, h) in [(0i32, 1i32), (1, 0), (-1, 1), (1, i32::MIN), (65537, 1), (1, i32::MAX)] {
            let mut b = encode_flo(1, 1, &[0.0], &[0.0]);
            b[4..8].copy_from_slice(&w.to_le_bytes());
            b[8..12].copy_from_slice(&h.to_le_bytes());
            assert!(
                decode_flo(&b).unwrap_err().to_string().contains("header size"),
                "{w}x{h}"
            );
        }
        // The largest accepted size is checked against the length before allocating anything.
        let mut b = encode_flo(1, 1, &[0.0], &[0.0]);
        b[4..8].copy_from_slice(&65536i32.to_le_bytes());
        b[8..12].copy_from_slice(&65536i32.to_le_bytes());
        assert!(decode_flo(&b).unwrap_err().to_string().contains("truncated"));
    }

    #[test]
    fn read_errors_name_the_path() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("short.flo");
        std::fs::write(&path, b"PIEH\x01\x00").unwrap();
        let msg = read_flo(&path).unwrap_err().to_string();
        assert!(msg.contains("short.flo") && msg.contains("header"), "{msg}");
        let missing = dir.path().join("missing.flo");
        let e = read_flo(&missing).unwrap_err();
        assert!(
            matches!(e, Error::Usage(_)) && e.to_string().contains("missing.flo"),
            "{e}"
        );
    }

    #[test]
    fn write_rejects_mismatched_planes() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bad.flo");
        let e = write_flo(&path, 2, 2, &[0.0; 4], &[0.0; 3]).unwrap_err();
        assert!(matches!(e, Error::Encode { .. }), "{e}");
        assert!(write_flo(&path, 0, 2, &[], &[]).is_err());
        assert!(!path.exists());
    }
}
