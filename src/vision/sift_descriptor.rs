//! The SIFT descriptor (Lowe, "Distinctive Image Features from Scale-Invariant Keypoints",
//! IJCV 60(2), 2004, section 6; OpenCV's `calcSIFTDescriptor` in
//! `modules/features2d/src/sift.simd.hpp`); course notes section 4.1, definition 4.1 step 3.
//!
//! Around a keypoint of scale `sigma` (octave pixels) and angle `theta`, a window of 4x4 cells of
//! `3 sigma` each, rotated by `theta`, collects gradient samples (central differences of the
//! keypoint's Gaussian image) weighted by their magnitude and a Gaussian of sigma half the
//! window width (2 cells). Each sample votes into 8 orientation bins of its gradient angle
//! relative to `theta`, spread by trilinear interpolation over the two nearest cells in each
//! direction and the two nearest orientation bins. The 128 values are normalised to unit L2
//! norm, clamped at 0.2 and renormalised (Lowe's illumination normalisation).
//!
//! Layout: `descriptor[(row * 4 + col) * 8 + bin]`, `col` along the keypoint direction
//! `(cos theta, sin theta)`, `row` along `theta + 90 degrees` (towards +y for `theta = 0`); cell
//! `(row, col)` is centred `(col - 1.5, row - 1.5)` cells from the keypoint in that frame, bin
//! `b` on the relative gradient angle `b * 45 degrees`, counted from +x towards +y.
//!
//! Differences from OpenCV: offsets and weights are measured from the sub-pixel keypoint (OpenCV
//! rounds it first); values are f32 with unit norm (OpenCV's are `round(512 v)` saturated to u8).
//!
//! Borders: samples on the image's outermost rows and columns are skipped, as in OpenCV; the
//! rest of the window outside the image contributes nothing.

use super::gray::GrayImage;
use super::keypoint::Keypoint;
use super::scale_space::Octave;

/// Spatial bins per side of the descriptor (Lowe's `d = 4`).
const DESCR_WIDTH: usize = 4;
/// Orientation bins of the descriptor (`n = 8`).
const DESCR_BINS: usize = 8;
/// Descriptor length, `4 * 4 * 8`.
pub const SIFT_DESCRIPTOR_LEN: usize = DESCR_WIDTH * DESCR_WIDTH * DESCR_BINS;
/// Width of one descriptor cell in keypoint sigmas (`SIFT_DESCR_SCL_FCTR`).
const DESCR_CELL_SIGMAS: f32 = 3.0;
/// Clamp of the normalised descriptor entries before renormalising (`SIFT_DESCR_MAG_THR`).
const DESCR_CLAMP: f32 = 0.2;

/// The descriptor of `keypoint` (as [`super::sift::sift_keypoints`] returns it) from the octave it
/// was found in (`keypoint.octave == octave.index`): its Gaussian image `keypoint.layer`. All
/// zeros when that layer is not in the octave, the keypoint lies outside the image or has a
/// non-finite or non-positive sigma, or the patch has no gradient.
pub fn sift_descriptor(octave: &Octave, keypoint: &Keypoint) -> [f32; SIFT_DESCRIPTOR_LEN] {
    let Some(img) = octave.gauss.get(keypoint.layer) else {
        return [0.0; SIFT_DESCRIPTOR_LEN];
    };
    let scale = octave.to_image_scale();
    let p = keypoint.position_px;
    let (x, y, sigma) = (p.x / scale, p.y / scale, keypoint.sigma_px / scale);
    let inside = (0.0..=img.width as f32 - 1.0).contains(&x) && (0.0..=img.height as f32 - 1.0).contains(&y);
    let usable = inside && sigma.is_finite() && sigma > 0.0 && img.width >= 3 && img.height >= 3;
    if !usable {
        return [0.0; SIFT_DESCRIPTOR_LEN];
    }
    describe(img, scale, keypoint)
}

/// The descriptor from Gaussian image `img` of the keypoint's octave (`scale`: octave pixels to
/// original pixels).
fn describe(img: &GrayImage, scale: f32, kp: &Keypoint) -> [f32; SIFT_DESCRIPTOR_LEN] {
    const D: usize = DESCR_WIDTH;
    const N: usize = DESCR_BINS;
    let (px, py, sigma) = (kp.position_px.x / scale, kp.position_px.y / scale, kp.sigma_px / scale);
    let cell = DESCR_CELL_SIGMAS * sigma;
    let (w, h) = (img.width as isize, img.height as isize);
    // The rotated window of (D + 1) cells (one extra for interpolation) fits in this radius.
    let diag = ((w * w + h * h) as f32).sqrt();
    let radius = (cell * std::f32::consts::SQRT_2 * (D as f32 + 1.0) * 0.5)
        .round()
        .min(diag) as isize;
    let (cx, cy) = (px.round() as isize, py.round() as isize);
    let angle = kp.angle_or_upright();
    let (sin_t, cos_t) = angle.sin_cos();
    let (sin_t, cos_t) = (sin_t / cell, cos_t / cell);
    // Gaussian weight of sigma D / 2 cells, separable in the unrotated offsets.
    let inv = -1.0 / (0.5 * (D * D) as f32 * cell * cell);
    let wx: Vec<f32> = (-radius..=radius)
        .map(|j| (((cx + j) as f32 - px).powi(2) * inv).exp())
        .collect();
    let bins_per_rad = N as f32 / std::f32::consts::TAU;
    let mut hist = [0.0f32; (D + 2) * (D + 2) * (N + 2)];
    let half = D as f32 / 2.0 - 0.5;
    for i in -radius..=radius {
        let y = cy + i;
        if y <= 0 || y >= h - 1 {
            continue;
        }
        let oy = y as f32 - py;
        let wy = (oy * oy * inv).exp();
        let (up, row, down) = (img.row(y as usize - 1), img.row(y as usize), img.row(y as usize + 1));
        // Offsets whose rotated coordinates both lie within (D + 1) / 2 cells of the centre.
        let reach = 0.5 * (D as f32 + 1.0);
        let (a0, a1) = slab(cos_t, oy * sin_t, reach);
        let (b0, b1) = slab(-sin_t, oy * cos_t, reach);
        let j_lo = ((a0.max(b0) + px).floor() as isize - cx).max(-radius).max(1 - cx);
        let j_hi = ((a1.min(b1) + px).ceil() as isize - cx).min(radius).min(w - 2 - cx);
        for j in j_lo..=j_hi {
            let wxj = wx[(j + radius) as usize];
            let x = cx + j;
            let ox = x as f32 - px;
            // Bin coordinates plus one (the histogram's guard cells), in (0, D + 1): truncation
            // is floor.
            let rbin = -ox * sin_t + oy * cos_t + half + 1.0;
            let cbin = ox * cos_t + oy * sin_t + half + 1.0;
            if !(rbin > 0.0 && rbin < (D + 1) as f32 && cbin > 0.0 && cbin < (D + 1) as f32) {
                continue;
            }
            let x = x as usize;
            let (dx, dy) = (row[x + 1] - row[x - 1], down[x] - up[x]);
            let mag = (dx * dx + dy * dy).sqrt() * wxj * wy;
            // The relative angle is within (-2 pi, 2 pi): plus N bins it is positive, so
            // truncation is floor; bin N (from o0 = N - 1) is the wrap cell.
            let obin = (fast_atan2(dy, dx) - angle) * bins_per_rad + N as f32;
            // (f32 -> i32 is one instruction; f32 -> usize is several.)
            let (ri, ci, oi) = (rbin as i32, cbin as i32, obin as i32);
            let (fr, fc, fo) = (rbin - ri as f32, cbin - ci as f32, obin - oi as f32);
            let (r0, c0, o0) = (ri as usize, ci as usize, oi as usize % N);
            for (dr, wr) in [(0, 1.0 - fr), (1, fr)] {
                for (dc, wc) in [(0, 1.0 - fc), (1, fc)] {
                    let base = ((r0 + dr) * (D + 2) + c0 + dc) * (N + 2) + o0;
                    let v = mag * wr * wc;
                    hist[base] += v * (1.0 - fo);
                    hist[base + 1] += v * fo;
                }
            }
        }
    }
    let mut descriptor = [0.0f32; SIFT_DESCRIPTOR_LEN];
    for i in 0..D {
        for j in 0..D {
            let base = ((i + 1) * (D + 2) + j + 1) * (N + 2);
            for k in 0..N {
                // Orientation bins N and N + 1 wrap to 0 and 1.
                let wrapped = if k < 2 { hist[base + N + k] } else { 0.0 };
                descriptor[(i * D + j) * N + k] = hist[base + k] + wrapped;
            }
        }
    }
    normalize_sift_descriptor(&mut descriptor);
    descriptor
}

/// The interval of `t` with `|a t + b| < reach` (everything or nothing when `a` is 0; an empty
/// interval has its start after its end).
fn slab(a: f32, b: f32, reach: f32) -> (f32, f32) {
    if a.abs() < 1e-12 {
        return if b.abs() < reach {
            (f32::MIN, f32::MAX)
        } else {
            (1.0, -1.0)
        };
    }
    let (t0, t1) = ((-reach - b) / a, (reach - b) / a);
    (t0.min(t1), t0.max(t1))
}

/// Lowe's normalisation: scale to unit L2 norm, clamp entries at 0.2, rescale to unit L2 norm.
/// The clamp applies before the final rescale, so entries may end above 0.2 (a histogram with
/// one non-zero bin ends as that bin at 1.0). An all-zero (or non-finite) histogram becomes
/// all zeros.
pub fn normalize_sift_descriptor(hist: &mut [f32; SIFT_DESCRIPTOR_LEN]) {
    let norm = hist.iter().map(|v| v * v).sum::<f32>().sqrt();
    if !(norm > f32::MIN_POSITIVE && norm.is_finite()) {
        *hist = [0.0; SIFT_DESCRIPTOR_LEN];
        return;
    }
    let cap = DESCR_CLAMP * norm;
    hist.iter_mut().for_each(|v| *v = v.min(cap));
    let norm = hist.iter().map(|v| v * v).sum::<f32>().sqrt();
    hist.iter_mut().for_each(|v| *v /= norm);
}

/// `atan2(y, x)` in `(-pi, pi]` to about 2e-6 rad (a degree-11 odd minimax polynomial for atan
/// on `[0, 1]`), several times faster than the libm call; `(0, 0)` gives 0.
#[inline]
pub(crate) fn fast_atan2(y: f32, x: f32) -> f32 {
    use std::f32::consts::{FRAC_PI_2, PI};
    let (ax, ay) = (x.abs(), y.abs());
    let (lo, hi) = (ax.min(ay), ax.max(ay));
    if hi.is_nan() || hi == 0.0 {
        return 0.0;
    }
    let a = lo / hi;
    let s = a * a;
    let poly = ((((-0.011_721_2 * s + 0.052_653_32) * s - 0.116_432_87) * s + 0.193_543_46) * s - 0.332_623_47) * s
        + 0.999_977_26;
    // Written as selects, which compile without branches.
    let r = poly * a;
    let r = if ay > ax { FRAC_PI_2 - r } else { r };
    let r = if x < 0.0 { PI - r } else { r };
    if y < 0.0 { -r } else { r }
}

#[cfg(test)]
#[path = "sift_descriptor_tests.rs"]
mod tests;
