//! Pictures of optical flow and of its errors.
//!
//! - **Flow** in the Middlebury colour code (S. Baker et al., "A Database and Evaluation
//!   Methodology for Optical Flow", IJCV 92(1), 2011; `colorcode.cpp` of the benchmark, and
//!   Python's `flow_vis`): a 55-hue wheel built from the segments red-yellow 15, yellow-green 6,
//!   green-cyan 4, cyan-blue 11, blue-magenta 13, magenta-red 6. The hue is the direction (in
//!   image coordinates, y down: right red, down orange-yellow, left cyan-blue, up
//!   blue-violet), the saturation the magnitude divided by the normalising maximum (zero
//!   white, the maximum fully saturated, beyond it darkened by 0.75); unknown flow (NaN,
//!   infinite, or Middlebury's `|u|` or `|v|` above `1e9`) black. The per-pixel colour is
//!   [`crate::report::contact_sheet::flow_color`], shared with the contact sheet.
//! - **Endpoint-error maps** on the viridis ramp (S. van der Walt and N. Smith, matplotlib,
//!   2015: perceptually uniform, monotone in lightness, readable in grey and by colour-blind
//!   readers), 0 px dark violet to `max_px` and above yellow; pixels not scored mid grey.
//!
//! Images are RGB8, row-major, row 0 at the top, 3 bytes a pixel; PNGs are written atomically
//! ([`crate::image::io::write_png_rgb8`]).

use std::path::Path;

use crate::error::{Error, Result};
use crate::image::flo::is_unknown_flow;
use crate::image::io::write_png_rgb8;
use crate::report::contact_sheet::flow_color;
use crate::vision::flow_field::FlowField;

/// The colour of pixels an error map does not score: mid grey.
pub const NOT_SCORED_GREY: [u8; 3] = [128, 128, 128];

/// The viridis ramp sampled at 8 evenly spaced points (`viridisLite::viridis(8)`, the
/// matplotlib table's values), from 0 (dark violet) to 1 (yellow).
const VIRIDIS_8: [[u8; 3]; 8] = [
    [0x44, 0x01, 0x54],
    [0x46, 0x33, 0x7e],
    [0x36, 0x5c, 0x8d],
    [0x27, 0x7f, 0x8e],
    [0x1f, 0xa1, 0x87],
    [0x4a, 0xc1, 0x6d],
    [0x9f, 0xda, 0x3a],
    [0xfd, 0xe7, 0x25],
];

/// True if `(u, v)` has no usable flow: not finite, or Middlebury's unknown marker.
fn invalid(u: f32, v: f32) -> bool {
    !(u.is_finite() && v.is_finite()) || is_unknown_flow(u, v)
}

/// The largest magnitude `sqrt(u^2 + v^2)` (pixels) among the valid vectors; `0` if none.
pub fn max_flow_magnitude(du: &[f32], dv: &[f32]) -> f32 {
    du.iter()
        .zip(dv)
        .filter(|(u, v)| !invalid(**u, **v))
        .map(|(u, v)| u.hypot(*v))
        .fold(0.0, f32::max)
}

/// The Middlebury colour code of the flow planes `du`, `dv` (pixels, u right, v down, equal
/// lengths: the shorter one decides), as RGB8 bytes, 3 per pixel. Each vector is divided by
/// `max_magnitude` (pixels; `None`: the largest valid magnitude, as `flow_vis` and
/// `colorcode.cpp` normalise), so that magnitude is fully saturated; a non-positive or
/// non-finite maximum (all-zero flow) shows every valid pixel white. Invalid vectors are black.
pub fn flow_to_rgb(du: &[f32], dv: &[f32], max_magnitude: Option<f32>) -> Vec<u8> {
    let max = max_magnitude.unwrap_or_else(|| max_flow_magnitude(du, dv));
    let scale = if max > 0.0 && max.is_finite() { 1.0 / max } else { 0.0 };
    let mut rgb = Vec::with_capacity(3 * du.len().min(dv.len()));
    for (&u, &v) in du.iter().zip(dv) {
        rgb.extend_from_slice(&if invalid(u, v) {
            [0; 3]
        } else {
            flow_color(u * scale, v * scale)
        });
    }
    rgb
}

/// Writes the colour code of `flow` ([`flow_to_rgb`]) as an RGB PNG, atomically.
pub fn save_flow_png(path: &Path, flow: &FlowField, max_magnitude: Option<f32>) -> Result<()> {
    save_flow_planes_png(path, flow.width, flow.height, &flow.du, &flow.dv, max_magnitude)
}

/// [`save_flow_png`] for bare planes of `width x height` pixels; an `Error::Encode` if a plane
/// does not hold `width * height` values.
pub fn save_flow_planes_png(
    path: &Path,
    width: usize,
    height: usize,
    du: &[f32],
    dv: &[f32],
    max_magnitude: Option<f32>,
) -> Result<()> {
    let n = width * height;
    if du.len() != n || dv.len() != n {
        return Err(Error::Encode {
            path: path.to_path_buf(),
            message: format!(
                "flow planes hold {} and {} values, expected {width}x{height} = {n}",
                du.len(),
                dv.len()
            ),
        });
    }
    write_png_rgb8(path, width as u32, height as u32, &flow_to_rgb(du, dv, max_magnitude))
}

/// The viridis colour of `t` in `[0, 1]` (clamped), linearly interpolated between the 8
/// samples.
pub fn viridis(t: f32) -> [u8; 3] {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let f = t * (VIRIDIS_8.len() - 1) as f32;
    let k = (f.floor() as usize).min(VIRIDIS_8.len() - 2);
    let w = f - k as f32;
    std::array::from_fn(|c| {
        let (a, b) = (VIRIDIS_8[k][c] as f32, VIRIDIS_8[k + 1][c] as f32);
        (a + w * (b - a)).round() as u8
    })
}

/// An endpoint-error map as RGB8 bytes: pixel `i` is `viridis(epe[i] / max_px)` (0 px dark
/// violet, `max_px` and more yellow) where `valid[i]`, [`NOT_SCORED_GREY`] where not valid
/// or where the error is not finite. The shorter of the two slices decides the length; a
/// non-positive `max_px` shows every finite error as the top colour.
pub fn epe_map_rgb(epe: &[f32], valid: &[bool], max_px: f32) -> Vec<u8> {
    let mut rgb = Vec::with_capacity(3 * epe.len().min(valid.len()));
    for (&e, &ok) in epe.iter().zip(valid) {
        rgb.extend_from_slice(&if ok && e.is_finite() {
            viridis(if max_px > 0.0 { e / max_px } else { 1.0 })
        } else {
            NOT_SCORED_GREY
        });
    }
    rgb
}

/// Writes [`epe_map_rgb`] of a `width x height` map as an RGB PNG, atomically; an
/// `Error::Encode` if a slice does not hold `width * height` values.
pub fn save_epe_png(path: &Path, width: usize, height: usize, epe: &[f32], valid: &[bool], max_px: f32) -> Result<()> {
    let n = width * height;
    if epe.len() != n || valid.len() != n {
        return Err(Error::Encode {
            path: path.to_path_buf(),
            message: format!(
                "error map holds {} values and {} flags, expected {width}x{height} = {n}",
                epe.len(),
                valid.len()
            ),
        });
    }
    write_png_rgb8(path, width as u32, height as u32, &epe_map_rgb(epe, valid, max_px))
}

/// The colour-wheel legend, a `side x side` RGB8 image: the pixel at offset `(dx, dy)` from
/// the centre `((side - 1) / 2, (side - 1) / 2)` shows the flow `(dx, dy) / r` with
/// `r = (side - 1) / 2`, so the rim is the normalising maximum and the picture reads like the
/// flow images (right red, down orange-yellow); outside the disk white.
pub fn colour_wheel_rgb(side: usize) -> Vec<u8> {
    let c = (side as f32 - 1.0) / 2.0;
    let r = c.max(0.5);
    let mut rgb = Vec::with_capacity(3 * side * side);
    for y in 0..side {
        for x in 0..side {
            let (u, v) = ((x as f32 - c) / r, (y as f32 - c) / r);
            rgb.extend_from_slice(&if u.hypot(v) <= 1.0 { flow_color(u, v) } else { [255; 3] });
        }
    }
    rgb
}

/// Writes [`colour_wheel_rgb`] as an RGB PNG, atomically.
pub fn save_colour_wheel_png(path: &Path, side: usize) -> Result<()> {
    write_png_rgb8(path, side as u32, side as u32, &colour_wheel_rgb(side))
}

#[cfg(test)]
#[path = "flow_colour_tests.rs"]
mod tests;
