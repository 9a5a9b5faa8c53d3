//! The Canny edge detector (J. Canny, "A Computational Approach to Edge Detection", IEEE PAMI
//! 8(6), 1986), in the four steps of the course notes (definition 3.4):
//!
//! 1. **Derivative of Gaussian.** The image is correlated with sampled analytic
//!    derivative-of-Gaussian kernels, separably: `gx = D(x) ⊗ G(y)`, `gy = G(x) ⊗ D(y)`, where
//!    `G` is the sampled Gaussian of [`gaussian_kernel`] (radius `ceil(3 sigma)`, sum 1) and
//!    `D[k] ∝ k G[k]` scaled so that a unit ramp gives exactly 1 ([`gaussian_gradient`]). So
//!    `gx`, `gy` are the gradient of the blurred image in **grey levels per pixel** (no Sobel
//!    gain of 8), the same quantity a Gaussian blur followed by a derivative would give.
//! 2. **Magnitude and orientation.** `|g| = sqrt(gx^2 + gy^2)` (L2); the orientation
//!    `atan2(gy, gx)` enters through the vector `(gx, gy)` itself (for the maps,
//!    [`magnitude_orientation`](super::filter::magnitude_orientation) of [`gaussian_gradient`]'s
//!    output).
//! 3. **Non-maximum suppression, interpolated** (Canny's original scheme, scikit-image's, not
//!    OpenCV's 4-sector quantisation): a pixel is kept where its magnitude exceeds the
//!    magnitudes one step forwards and backwards along the gradient, each linearly interpolated
//!    between the two 8-neighbours the gradient ray passes between ([`non_maximum_suppression`]).
//! 4. **Hysteresis** ([`hysteresis`]): pixels at or above `high_threshold` start edges, which
//!    grow through 8-connected pixels at or above `low_threshold`.
//!
//! **Threshold scale.** Thresholds apply to the thinned gradient magnitude in grey levels per
//! pixel (the image in `[0, 1]`). An ideal step of height `h` blurred by `sigma` peaks at
//! `h / (sqrt(2 pi) sigma)` ([`step_edge_peak`]): `0.399 h` at the default `sigma = 1`; sampled
//! on pixels (an anti-aliased step) it measures `0.36 h` to `0.40 h`. OpenCV's thresholds are on
//! an 8-bit image's Sobel magnitude (gain 8, no blur): divide them by `8 * 255` to compare.
//!
//! **Borders.** Filtering reads outside through a [`Border`] mode (reflect-101 by default, as
//! OpenCV). The outermost one-pixel frame is never an edge pixel: it has no full neighbourhood
//! to suppress against (scikit-image does the same).

use rayon::prelude::*;

use super::filter::{
    Plane, correlate_columns_even_into, correlate_columns_odd_into, correlate_rows_even_into, correlate_rows_odd_into,
    gaussian_kernel, gaussian_radius,
};
use super::gray::{Border, GrayImage};

/// Options of [`canny`] and [`canny_soft`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CannyOptions {
    /// Standard deviation of the derivative-of-Gaussian, pixels. Default `1.0` (scikit-image's
    /// `canny` default), the finest scale that still tames sensor-level noise: white noise of
    /// std 0.02 leaves gradient noise of std 0.004 grey/px per component, its maximum over a
    /// 640 x 480 image 0.022, a fifth of the default high threshold. Larger values find
    /// coarser edges (course notes, section 3.1). `<= 0` or non-finite: plain central
    /// differences. Values above the image's larger side are clamped to it.
    pub sigma_px: f32,
    /// Hysteresis low threshold, grey levels per pixel (see the module's threshold scale), or a
    /// quantile in `[0, 1]` when `use_quantiles`. Default `0.05`.
    pub low_threshold: f32,
    /// Hysteresis high threshold, same units. Default `0.1`: with the low one, roughly what
    /// OpenCV's customary `Canny(img, 100, 200)` on 8-bit images amounts to in these units
    /// (`200 / (8 * 255) = 0.098`, though OpenCV uses the L1 norm and no blur), at the 2:1 low
    /// to high ratio Canny recommends (2:1 to 3:1). At `sigma = 1` a step of contrast 0.25 or
    /// more starts an edge, one of 0.13 or more continues it. If `low` exceeds `high` the two
    /// are swapped (as OpenCV does).
    pub high_threshold: f32,
    /// When true, both thresholds are quantiles of the (unthinned) gradient magnitude over all
    /// pixels (scikit-image's `use_quantiles`): e.g. `0.8` and `0.9`. Default false.
    pub use_quantiles: bool,
    /// What the filters read outside the image. Default reflect-101 (OpenCV's default).
    pub border: Border,
}

impl Default for CannyOptions {
    fn default() -> Self {
        Self {
            sigma_px: 1.0,
            low_threshold: 0.05,
            high_threshold: 0.1,
            use_quantiles: false,
            border: Border::Reflect101,
        }
    }
}

/// The peak gradient magnitude, grey levels per pixel, of an ideal straight step edge of height
/// `contrast` after a Gaussian blur of `sigma_px`: `contrast / (sqrt(2 pi) sigma)` (the peak of
/// the 1D Gaussian). A guide for choosing thresholds; pixel sampling lowers the measured peak by
/// up to 10 % at `sigma = 1`.
pub fn step_edge_peak(contrast: f32, sigma_px: f32) -> f32 {
    contrast / ((2.0 * std::f32::consts::PI).sqrt() * sigma_px)
}

/// The gradient `(gx, gy)` of `image` blurred by a Gaussian of `sigma_px`, in grey levels per
/// pixel, by separable sampled derivative-of-Gaussian kernels (see the module's step 1): `gx`
/// grows to the right, `gy` downwards. Exact on linear ramps (a unit slope gives 1) and exactly
/// zero on constant images. `sigma_px <= 0` or non-finite gives central differences
/// `(f[x + 1] - f[x - 1]) / 2`; `sigma_px` is clamped to the image's larger side.
pub fn gaussian_gradient(image: &GrayImage, sigma_px: f32, border: Border) -> (GrayImage, GrayImage) {
    let (w, h) = (image.width, image.height);
    let (mut gx, mut gy, mut scratch) = (GrayImage::new(w, h), GrayImage::new(w, h), vec![0.0; w * h]);
    gradient_into(image, sigma_px, border, &mut gx.data, &mut gy.data, &mut scratch);
    (gx, gy)
}

/// Interpolated non-maximum suppression: the gradient magnitude where it is a maximum along the
/// gradient direction, 0 elsewhere (see the module's step 3). `gx`, `gy` must have the same size
/// (panics otherwise: a programming error). Ties along the gradient go to the pixel on the
/// brighter side (kept where `|g| > forward` and `|g| >= backward`), so an edge lying exactly
/// between two pixels stays one pixel thick. NaN magnitudes are suppressed.
pub fn non_maximum_suppression(gx: &GrayImage, gy: &GrayImage) -> GrayImage {
    assert!(gx.width == gy.width && gx.height == gy.height, "gradient sizes differ");
    let mut out = GrayImage::new(gx.width, gx.height);
    let mut magnitude = vec![0.0; gx.data.len()];
    nms_into(gx, gy, &mut magnitude, &mut out.data, 0.0);
    out
}

/// Hysteresis thresholding of a thinned magnitude map (course notes, definition 3.5): 1.0 on
/// pixels 8-connected, through pixels `>= low_threshold`, to a pixel `>= high_threshold`, 0.0
/// elsewhere. Zero (and NaN) pixels are never edges, whatever the thresholds; `low > high` are
/// swapped.
pub fn hysteresis(soft: &GrayImage, low_threshold: f32, high_threshold: f32) -> GrayImage {
    let mut out = GrayImage::new(soft.width, soft.height);
    hysteresis_into(soft, low_threshold, high_threshold, &mut out.data);
    out
}

/// The soft edge map: the thinned (non-maximum-suppressed) gradient magnitude in grey levels per
/// pixel, 0 off the edges, before any threshold; threshold it at several levels for
/// precision/recall sweeps (as the BSDS benchmark does). Empty image: empty result.
pub fn canny_soft(image: &GrayImage, options: &CannyOptions) -> GrayImage {
    canny_parts(image, options, 0.0).0
}

/// Canny edges: a 0/1 image of the same size, 1.0 on edge pixels, 0.0 elsewhere. Edges are one
/// pixel thick (never a 2x2 block); on slanted edges (from about 20 degrees) some steps of the
/// staircase are 4-connected, as in OpenCV's and scikit-image's Canny. For a `&[bool]` mask:
/// `edges.data.iter().map(|&v| v > 0.5)`. Never panics: an empty image gives an empty image;
/// NaN pixels or thresholds give no edges there.
pub fn canny(image: &GrayImage, options: &CannyOptions) -> GrayImage {
    // With absolute thresholds, pixels below the low one can never be edges.
    let min_kept = if options.use_quantiles {
        0.0
    } else {
        let low = options.low_threshold.min(options.high_threshold);
        if low.is_nan() { 0.0 } else { low }
    };
    let (soft, mut magnitude, mut out) = canny_parts(image, options, min_kept);
    let (low, high) = if options.use_quantiles {
        (
            quantile(&mut magnitude, options.low_threshold),
            quantile(&mut magnitude, options.high_threshold),
        )
    } else {
        (options.low_threshold, options.high_threshold)
    };
    hysteresis_into(&soft, low, high, &mut out.data);
    out
}

/// The soft map, the unthinned magnitude and a spare image buffer (four image-sized buffers in
/// all: allocation dominates at this speed). The gradient, its magnitude and the suppressed map; pixels whose magnitude is below
/// `min_kept` are left out of the map (0) without the non-maximum test, which is what a
/// later hysteresis at that low threshold would make of them anyway.
fn canny_parts(image: &GrayImage, options: &CannyOptions, min_kept: f32) -> (GrayImage, Vec<f32>, GrayImage) {
    let (mut gx, mut gy) = (
        GrayImage::new(image.width, image.height),
        GrayImage::new(image.width, image.height),
    );
    let mut scratch = vec![0.0; image.data.len()];
    gradient_into(
        image,
        options.sigma_px,
        options.border,
        &mut gx.data,
        &mut gy.data,
        &mut scratch,
    );
    let mut soft = GrayImage::new(image.width, image.height);
    nms_into(&gx, &gy, &mut scratch, &mut soft.data, min_kept);
    (soft, scratch, gx)
}

fn gradient_into(
    image: &GrayImage,
    sigma_px: f32,
    border: Border,
    gx: &mut [f32],
    gy: &mut [f32],
    scratch: &mut [f32],
) {
    let (w, h) = (image.width, image.height);
    if w == 0 || h == 0 {
        return;
    }
    let sigma = if sigma_px.is_finite() {
        sigma_px.min(w.max(h) as f32)
    } else {
        0.0
    };
    let (smooth, deriv) = derivative_of_gaussian_halves(sigma);
    // Outside, the half-filtered image of a constant border is the smoothed constant.
    let inner = match border {
        Border::Constant(c) => Border::Constant(smooth[1..].iter().fold(c * smooth[0], |s, g| s + g * (c + c))),
        other => other,
    };
    correlate_columns_even_into(&Plane::of(image), &smooth, border, scratch);
    correlate_rows_odd_into(
        &Plane {
            width: w,
            height: h,
            data: scratch,
        },
        &deriv,
        inner,
        gx,
    );
    correlate_rows_even_into(&Plane::of(image), &smooth, border, scratch);
    correlate_columns_odd_into(
        &Plane {
            width: w,
            height: h,
            data: scratch,
        },
        &deriv,
        inner,
        gy,
    );
}

/// Writes the magnitude into `magnitude` and the suppressed map into `out` (every pixel).
fn nms_into(gx: &GrayImage, gy: &GrayImage, magnitude: &mut [f32], out: &mut [f32], min_kept: f32) {
    let (w, h) = (gx.width, gx.height);
    magnitude
        .par_iter_mut()
        .zip(gx.data.par_iter().zip(&gy.data))
        .for_each(|(m, (a, b))| *m = (a * a + b * b).sqrt());
    let magnitude = &*magnitude;
    out.par_chunks_mut(w.max(1)).enumerate().for_each(|(y, row)| {
        row.fill(0.0);
        if y == 0 || y + 1 >= h || w < 3 {
            return;
        }
        let base = y * w;
        let (gx_row, gy_row) = (&gx.data[base..base + w], &gy.data[base..base + w]);
        for x in 1..w - 1 {
            let (dx, dy) = (gx_row[x], gy_row[x]);
            let i = base + x;
            let here = magnitude[i];
            // False for NaN too.
            if !(here > 0.0 && here >= min_kept) {
                continue;
            }
            // The neighbours along the gradient ray: one step to the next column (or row,
            // `major`) and a fraction `t = minor / big` of a step along the other axis
            // (`diagonal`); the comparisons are multiplied through by `big` (no division).
            let step_x: isize = if dx >= 0.0 { 1 } else { -1 };
            let step_y: isize = if dy >= 0.0 { w as isize } else { -(w as isize) };
            let (ax, ay) = (dx.abs(), dy.abs());
            let (major, big, minor) = if ax >= ay { (step_x, ax, ay) } else { (step_y, ay, ax) };
            let diagonal = step_x + step_y;
            let at = |offset: isize| magnitude[(i as isize + offset) as usize];
            let forward = (big - minor) * at(major) + minor * at(diagonal);
            let backward = (big - minor) * at(-major) + minor * at(-diagonal);
            if here * big > forward && here * big >= backward {
                row[x] = here;
            }
        }
    });
}

fn hysteresis_into(soft: &GrayImage, low_threshold: f32, high_threshold: f32, out: &mut [f32]) {
    let (low, high) = if low_threshold > high_threshold {
        (high_threshold, low_threshold)
    } else {
        (low_threshold, high_threshold)
    };
    let (w, h) = (soft.width, soft.height);
    out.fill(0.0);
    let weak = |v: f32| v > 0.0 && v >= low;
    let mut stack: Vec<usize> = Vec::new();
    for start in 0..w * h {
        let v = soft.data[start];
        if !(weak(v) && v >= high) || out[start] != 0.0 {
            continue;
        }
        out[start] = 1.0;
        stack.push(start);
        while let Some(i) = stack.pop() {
            let (x, y) = (i % w, i / w);
            for ny in y.saturating_sub(1)..(y + 2).min(h) {
                for nx in x.saturating_sub(1)..(x + 2).min(w) {
                    let j = ny * w + nx;
                    if out[j] == 0.0 && weak(soft.data[j]) {
                        out[j] = 1.0;
                        stack.push(j);
                    }
                }
            }
        }
    }
}

/// The `q`-quantile (nearest rank, `q` clamped to `[0, 1]`) of `values`, reordering them; NaN
/// for an empty slice or NaN `q`.
fn quantile(values: &mut [f32], q: f32) -> f32 {
    if values.is_empty() || q.is_nan() {
        return f32::NAN;
    }
    let rank = (q.clamp(0.0, 1.0) * (values.len() - 1) as f32).round() as usize;
    *values.select_nth_unstable_by(rank, f32::total_cmp).1
}

/// Half kernels of the derivative of Gaussian: `smooth = [G0, G1, ..., Gr]` (the symmetric
/// Gaussian's centre and right half) and `deriv = [D1, ..., Dr]` with `D[-k] = -D[k]`, scaled so
/// that `sum_k D[k] (f[x + k] - f[x - k])` is exactly the slope of a ramp.
fn derivative_of_gaussian_halves(sigma_px: f32) -> (Vec<f32>, Vec<f32>) {
    if sigma_px.is_nan() || sigma_px <= 0.0 {
        return (vec![1.0], vec![0.5]);
    }
    let r = gaussian_radius(sigma_px);
    let g = gaussian_kernel(sigma_px, r);
    let smooth = g[r..].to_vec();
    // A ramp f = x gives sum_k D[k] 2k = 1, so D[k] = k G[k] / sum_{j=-r..r} j^2 G[j].
    let second_moment: f64 = (1..=r).map(|k| 2.0 * (k * k) as f64 * smooth[k] as f64).sum();
    let deriv = (1..=r)
        .map(|k| (k as f64 * smooth[k] as f64 / second_moment) as f32)
        .collect();
    (smooth, deriv)
}

#[cfg(test)]
#[path = "canny_tests.rs"]
pub(crate) mod tests;
