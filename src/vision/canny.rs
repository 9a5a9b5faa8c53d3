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

use super::filter::{gaussian_kernel, gaussian_radius};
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
    smooth_columns(image, &smooth, border, scratch);
    diff_rows(
        &Plane {
            width: w,
            height: h,
            data: scratch,
        },
        &deriv,
        inner,
        gx,
    );
    smooth_rows(&Plane::of(image), &smooth, border, scratch);
    diff_columns(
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

/// A borrowed row-major plane (an image or a scratch buffer).
struct Plane<'a> {
    width: usize,
    height: usize,
    data: &'a [f32],
}

impl<'a> Plane<'a> {
    fn of(image: &'a GrayImage) -> Self {
        Self {
            width: image.width,
            height: image.height,
            data: &image.data,
        }
    }

    fn row(&self, y: usize) -> &'a [f32] {
        &self.data[y * self.width..(y + 1) * self.width]
    }

    /// Row `y` (any integer, read through `border`), or `None` where a constant border reads
    /// the constant.
    fn border_row(&self, y: isize, border: Border) -> Option<&'a [f32]> {
        border.index(y, self.height).map(|y| self.row(y))
    }
}

fn constant_of(border: Border) -> f32 {
    match border {
        Border::Constant(c) => c,
        _ => 0.0,
    }
}

/// Vertical symmetric smoothing with the half kernel `half` (centre first) into `out`.
fn smooth_columns(image: &GrayImage, half: &[f32], border: Border, out: &mut [f32]) {
    let (src, c) = (Plane::of(image), constant_of(border));
    out.par_chunks_mut(image.width).enumerate().for_each(|(y, o)| {
        o.iter_mut().zip(src.row(y)).for_each(|(o, v)| *o = half[0] * v);
        let y = y as isize;
        for (k, &g) in half.iter().enumerate().skip(1) {
            let k = k as isize;
            match (src.border_row(y + k, border), src.border_row(y - k, border)) {
                (Some(a), Some(b)) => o
                    .iter_mut()
                    .zip(a.iter().zip(b))
                    .for_each(|(o, (a, b))| *o += g * (a + b)),
                (Some(a), None) | (None, Some(a)) => o.iter_mut().zip(a).for_each(|(o, a)| *o += g * (a + c)),
                (None, None) => o.iter_mut().for_each(|o| *o += g * (c + c)),
            }
        }
    });
}

/// Vertical antisymmetric derivative with the half kernel `deriv` (`D1..Dr`) into `out`.
fn diff_columns(src: &Plane, deriv: &[f32], border: Border, out: &mut [f32]) {
    let c = constant_of(border);
    out.par_chunks_mut(src.width).enumerate().for_each(|(y, o)| {
        o.fill(0.0);
        let y = y as isize;
        for (k, &d) in deriv.iter().enumerate() {
            let k = k as isize + 1;
            match (src.border_row(y + k, border), src.border_row(y - k, border)) {
                (Some(a), Some(b)) => o
                    .iter_mut()
                    .zip(a.iter().zip(b))
                    .for_each(|(o, (a, b))| *o += d * (a - b)),
                (Some(a), None) => o.iter_mut().zip(a).for_each(|(o, a)| *o += d * (a - c)),
                (None, Some(b)) => o.iter_mut().zip(b).for_each(|(o, b)| *o += d * (c - b)),
                (None, None) => {}
            }
        }
    });
}

/// Runs `f(padded_row, out_row)` on every row, the input row padded by `pad` pixels each side
/// through `border`, a buffer reused per worker.
fn with_padded_rows(src: &Plane, pad: usize, border: Border, out: &mut [f32], f: impl Fn(&[f32], &mut [f32]) + Sync) {
    let w = src.width;
    let (pad_i, c) = (pad as isize, constant_of(border));
    let left: Vec<Option<usize>> = (0..pad).map(|i| border.index(i as isize - pad_i, w)).collect();
    let right: Vec<Option<usize>> = (0..pad).map(|i| border.index((w + i) as isize, w)).collect();
    out.par_chunks_mut(w)
        .enumerate()
        .for_each_init(Vec::new, |padded: &mut Vec<f32>, (y, o)| {
            let row = src.row(y);
            padded.clear();
            padded.extend(left.iter().map(|i| i.map_or(c, |i| row[i])));
            padded.extend_from_slice(row);
            padded.extend(right.iter().map(|i| i.map_or(c, |i| row[i])));
            f(padded, o);
        });
}

/// Horizontal symmetric smoothing with the half kernel `half` into `out`.
fn smooth_rows(src: &Plane, half: &[f32], border: Border, out: &mut [f32]) {
    let (w, r) = (src.width, half.len() - 1);
    with_padded_rows(src, r, border, out, |p, o| {
        o.iter_mut().zip(&p[r..r + w]).for_each(|(o, v)| *o = half[0] * v);
        for (k, &g) in half.iter().enumerate().skip(1) {
            let (a, b) = (&p[r + k..r + k + w], &p[r - k..r - k + w]);
            o.iter_mut()
                .zip(a.iter().zip(b))
                .for_each(|(o, (a, b))| *o += g * (a + b));
        }
    })
}

/// Horizontal antisymmetric derivative with the half kernel `deriv` into `out`.
fn diff_rows(src: &Plane, deriv: &[f32], border: Border, out: &mut [f32]) {
    let (w, r) = (src.width, deriv.len());
    with_padded_rows(src, r, border, out, |p, o| {
        o.fill(0.0);
        for (k, &d) in deriv.iter().enumerate() {
            let k = k + 1;
            let (a, b) = (&p[r + k..r + k + w], &p[r - k..r - k + w]);
            o.iter_mut()
                .zip(a.iter().zip(b))
                .for_each(|(o, (a, b))| *o += d * (a - b));
        }
    })
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// Renders `inside` with `ss x ss` samples per pixel (anti-aliased coverage), grey `bg`
    /// outside and `fg` inside.
    pub(crate) fn render(
        w: usize,
        h: usize,
        ss: usize,
        bg: f32,
        fg: f32,
        inside: impl Fn(f32, f32) -> bool,
    ) -> GrayImage {
        GrayImage::from_fn(w, h, |x, y| {
            let mut hits = 0;
            for j in 0..ss {
                for i in 0..ss {
                    let sx = x as f32 - 0.5 + (i as f32 + 0.5) / ss as f32;
                    let sy = y as f32 - 0.5 + (j as f32 + 0.5) / ss as f32;
                    hits += inside(sx, sy) as usize;
                }
            }
            bg + (fg - bg) * hits as f32 / (ss * ss) as f32
        })
    }

    /// Deterministic standard normal samples (xorshift64* and Box-Muller).
    pub(crate) fn normal_samples(n: usize, mut seed: u64) -> Vec<f32> {
        let mut uniform = move || {
            seed ^= seed >> 12;
            seed ^= seed << 25;
            seed ^= seed >> 27;
            ((seed.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 + 0.5) / (1u64 << 53) as f64
        };
        (0..n)
            .map(|_| ((-2.0 * uniform().ln()).sqrt() * (2.0 * std::f64::consts::PI * uniform()).cos()) as f32)
            .collect()
    }

    fn edge_pixels(edges: &GrayImage) -> Vec<(f32, f32)> {
        (0..edges.height)
            .flat_map(|y| (0..edges.width).map(move |x| (x, y)))
            .filter(|&(x, y)| edges.get(x, y) != 0.0)
            .map(|(x, y)| (x as f32, y as f32))
            .collect()
    }

    fn has_2x2_block(edges: &GrayImage) -> Option<(usize, usize)> {
        for y in 0..edges.height.saturating_sub(1) {
            for x in 0..edges.width.saturating_sub(1) {
                let e = |dx, dy| edges.get(x + dx, y + dy) != 0.0;
                if e(0, 0) && e(1, 0) && e(0, 1) && e(1, 1) {
                    return Some((x, y));
                }
            }
        }
        None
    }

    fn segment_distance((px, py): (f32, f32), (ax, ay): (f32, f32), (bx, by): (f32, f32)) -> f32 {
        let (dx, dy) = (bx - ax, by - ay);
        let t = (((px - ax) * dx + (py - ay) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
        (px - ax - t * dx).hypot(py - ay - t * dy)
    }

    #[test]
    fn gradient_is_exact_on_ramps_and_zero_on_constants() {
        // A ramp of slopes (0.01, -0.02) grey/px: exact by the kernel normalisation, up to f32
        // rounding (1e-6 on values near 1). The border breaks the ramp, so look inside.
        let ramp = GrayImage::from_fn(40, 30, |x, y| 0.5 + 0.01 * x as f32 - 0.02 * y as f32 + 0.3);
        for sigma in [0.0, 0.7, 1.0, 2.5] {
            let (gx, gy) = gaussian_gradient(&ramp, sigma, Border::Reflect101);
            for (x, y) in [(15, 12), (20, 15), (24, 18)] {
                assert!((gx.get(x, y) - 0.01).abs() < 1e-6, "sigma {sigma}: gx {}", gx.get(x, y));
                assert!((gy.get(x, y) + 0.02).abs() < 1e-6, "sigma {sigma}: gy {}", gy.get(x, y));
            }
        }
        // Constant: exactly zero everywhere (antisymmetric differences of equal values), any border.
        let flat = GrayImage::from_fn(17, 9, |_, _| 0.37);
        for border in [Border::Reflect101, Border::Replicate, Border::Constant(0.37)] {
            let (gx, gy) = gaussian_gradient(&flat, 1.3, border);
            assert!(gx.data.iter().chain(&gy.data).all(|&v| v == 0.0), "{border:?}");
        }
    }

    #[test]
    fn step_edge_peak_is_the_gaussian_derivative_peak_not_sobel_gain() {
        // A vertical step of height 0.5 between pixels 20 and 21 (and one on pixel 20's centre,
        // anti-aliased to 0.5 coverage there). The continuous peak is h / (sqrt(2 pi) sigma);
        // sampling on pixels lowers it by at most ~9 % at sigma 1 (hand sum: 0.365 vs 0.399)
        // and ~2 % at sigma 2, so 10 % and 3 %.
        for (sigma, tolerance) in [(1.0, 0.10), (2.0, 0.03)] {
            for edge_x in [20.5f32, 20.0] {
                let img = render(41, 9, 16, 0.2, 0.7, |x, _| x > edge_x);
                let (gx, gy) = gaussian_gradient(&img, sigma, Border::Reflect101);
                let peak = (0..41).map(|x| gx.get(x, 4)).fold(0.0, f32::max);
                let expected = step_edge_peak(0.5, sigma);
                assert!(
                    peak <= expected * 1.001 && peak >= expected * (1.0 - tolerance),
                    "sigma {sigma}: {peak} vs {expected}"
                );
                assert!(gy.data.iter().all(|v| v.abs() < 1e-6));
            }
        }
    }

    #[test]
    fn disc_and_square_edges_lie_within_a_pixel_of_the_boundary_one_pixel_thick() {
        let options = CannyOptions::default();
        // Disc: radius 17.3 about (32.4, 31.7), contrast 0.6.
        let (cx, cy, r) = (32.4f32, 31.7f32, 17.3f32);
        let disc = render(64, 64, 8, 0.2, 0.8, |x, y| (x - cx).hypot(y - cy) < r);
        // Square: [12.3, 47.6] x [10.8, 50.2], contrast 0.5.
        let (x0, x1, y0, y1) = (12.3f32, 47.6f32, 10.8f32, 50.2f32);
        let square = render(64, 64, 8, 0.7, 0.2, |x, y| x > x0 && x < x1 && y > y0 && y < y1);
        let corners = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)];
        let square_distance = |p: (f32, f32)| {
            (0..4)
                .map(|i| segment_distance(p, corners[i], corners[(i + 1) % 4]))
                .fold(f32::INFINITY, f32::min)
        };
        let disc_distance = |(x, y): (f32, f32)| ((x - cx).hypot(y - cy) - r).abs();
        let mut disc_boundary: Vec<(f32, f32)> = Vec::new();
        for i in 0..720 {
            let a = i as f32 * std::f32::consts::PI / 360.0;
            disc_boundary.push((cx + r * a.cos(), cy + r * a.sin()));
        }
        let mut square_boundary = Vec::new();
        for i in 0..4 {
            let ((ax, ay), (bx, by)) = (corners[i], corners[(i + 1) % 4]);
            for t in 0..200 {
                let t = t as f32 / 200.0;
                square_boundary.push((ax + t * (bx - ax), ay + t * (by - ay)));
            }
        }
        let check = |img: &GrayImage, distance: &dyn Fn((f32, f32)) -> f32, boundary: &[(f32, f32)]| {
            let edges = canny(img, &options);
            let pixels = edge_pixels(&edges);
            // Precision: NMS keeps the pixel nearest the blurred step's peak, within half a pixel
            // of the boundary along the normal (0.71 px diagonally); the brief's bound is 1 px.
            let worst = pixels.iter().map(|&p| distance(p)).fold(0.0, f32::max);
            assert!(worst <= 1.0, "edge pixel {worst} px from the boundary");
            // Recall: every boundary point has an edge pixel within 1 px (a thin 8-connected
            // curve leaves at most ~0.71 px to the nearest centre), corners included.
            for &b in boundary {
                let nearest = pixels
                    .iter()
                    .map(|&(x, y)| (x - b.0).hypot(y - b.1))
                    .fold(f32::INFINITY, f32::min);
                assert!(nearest <= 1.0, "boundary point {b:?}: nearest edge pixel {nearest} px");
            }
            assert_eq!(has_2x2_block(&edges), None, "edge not one pixel thick");
        };
        check(&disc, &disc_distance, &disc_boundary);
        check(&square, &square_distance, &square_boundary);
        // Along the square's straight sides (2 px or more from a corner, where the blur rounds
        // it) the kept pixel is the one nearest the boundary: within half a pixel.
        let pixels = edge_pixels(&canny(&square, &options));
        let straight: Vec<_> = pixels
            .iter()
            .filter(|&&(x, y)| corners.iter().all(|c| (x - c.0).hypot(y - c.1) >= 2.0))
            .collect();
        assert!(straight.len() > 120, "{} pixels on the sides", straight.len());
        for &&p in &straight {
            assert!(
                square_distance(p) <= 0.5 + 1e-4,
                "{p:?} is {} px off",
                square_distance(p)
            );
        }
    }

    #[test]
    fn hysteresis_keeps_weak_edges_joined_to_strong_ones_and_drops_isolated_ones() {
        // Background 0.2. Bar A (x in 20.5..40.5, full height) has contrast c(y): 0.7 for
        // y < 20 (strong), falling linearly to 0.2 at y = 40 and 0.2 below (weak: peak ~0.075,
        // between the default 0.05 and 0.1); its sides are single unbroken lines, so the weak
        // lower parts connect to the strong upper parts. Bar B (x in 60.5..80.5) has contrast
        // 0.2 everywhere: weak and isolated. (A T-junction would not do: NMS breaks edges at
        // junctions, a known Canny trait.) The vertical contrast ramp in A, 0.025 grey/px, is
        // below the low threshold.
        let contrast = |y: f32| 0.7 - 0.5 * ((y - 20.0) / 20.0).clamp(0.0, 1.0);
        let img = GrayImage::from_fn(100, 64, |x, y| {
            let cover = |a: f32, b: f32| (x as f32 + 0.5 - a).clamp(0.0, 1.0) - (x as f32 + 0.5 - b).clamp(0.0, 1.0);
            0.2 + contrast(y as f32) * cover(20.5, 40.5) + 0.2 * cover(60.5, 80.5)
        });
        let options = CannyOptions::default();
        let soft = canny_soft(&img, &options);
        let edges = canny(&img, &options);
        for (columns, kept) in [(19..23, true), (39..43, true), (59..63, false), (79..83, false)] {
            for y in 42..62 {
                // The weak magnitudes really lie between the thresholds: only connectivity decides.
                let best = columns.clone().map(|x| soft.get(x, y)).fold(0.0, f32::max);
                assert!(
                    best > options.low_threshold && best < options.high_threshold,
                    "row {y}: weak peak {best}"
                );
                let any = columns.clone().any(|x| edges.get(x, y) != 0.0);
                assert_eq!(any, kept, "row {y}, columns {columns:?}");
            }
        }
        // Strong parts kept; nothing at all survives around B.
        assert!((1..20).all(|y| (19..23).any(|x| edges.get(x, y) != 0.0)));
        assert!((50..92).all(|x| (0..64).all(|y| edges.get(x, y) == 0.0)));
    }

    #[test]
    fn hysteresis_traces_eight_connected_chains_by_hand() {
        // A diagonal chain of weak pixels touching one strong pixel, a weak chain touching
        // nothing, and a weak pixel only 4-adjacent to a zero gap.
        #[rustfmt::skip]
        let soft = GrayImage::from_vec(6, 4, vec![
            0.9, 0.0, 0.0, 0.0, 0.3, 0.3,
            0.0, 0.3, 0.0, 0.0, 0.0, 0.0,
            0.0, 0.0, 0.3, 0.1, 0.0, 0.0,
            0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
        ]);
        let edges = hysteresis(&soft, 0.2, 0.5);
        #[rustfmt::skip]
        let expected = vec![
            1.0, 0.0, 0.0, 0.0, 0.0, 0.0,
            0.0, 1.0, 0.0, 0.0, 0.0, 0.0,
            0.0, 0.0, 1.0, 0.0, 0.0, 0.0,
            0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
        ];
        assert_eq!(edges.data, expected);
        // Swapped thresholds mean the same; a low threshold of 0 does not make zeros edges.
        assert_eq!(hysteresis(&soft, 0.5, 0.2).data, expected);
        assert_eq!(hysteresis(&soft, 0.0, 0.5).data[3 * 6..].iter().sum::<f32>(), 0.0);
    }

    #[test]
    fn canny_is_hysteresis_of_the_soft_map_exactly() {
        // canny() skips the suppression test below the low threshold; the result must be
        // the hysteresis of the full soft map, pixel for pixel, on a noisy disc.
        let noise = normal_samples(80 * 70, 7);
        let img = GrayImage::from_fn(80, 70, |x, y| {
            let d = ((x as f32 - 41.3).powi(2) + (y as f32 - 33.8).powi(2)).sqrt();
            0.3 + 0.4 * (20.5 - d).clamp(0.0, 1.0) + 0.03 * noise[y * 80 + x]
        });
        for (low, high) in [(0.05, 0.1), (0.02, 0.06), (0.1, 0.05)] {
            let options = CannyOptions {
                low_threshold: low,
                high_threshold: high,
                ..Default::default()
            };
            let reference = hysteresis(&canny_soft(&img, &options), low, high);
            assert_eq!(canny(&img, &options).data, reference.data, "thresholds {low}, {high}");
        }
    }

    #[test]
    fn noise_makes_no_false_edges_far_from_a_step() {
        // Step 0.25 -> 0.75 at x = 40.3 on 96 x 96, Gaussian noise sigma 0.02. After the
        // sigma-1 derivative of Gaussian each noise gradient component has std
        // 0.02 * sqrt(sum G^2 * sum D^2) ~ 0.004, so the largest of 9216 noise magnitudes is
        // ~0.017, far below the high threshold 0.1; the step peaks at ~0.19.
        let noise = normal_samples(96 * 96, 0x5eed);
        let img = GrayImage::from_fn(96, 96, |x, y| {
            let coverage = (x as f32 + 0.5 - 40.3).clamp(0.0, 1.0);
            0.25 + 0.5 * coverage + 0.02 * noise[y * 96 + x]
        });
        let edges = canny(&img, &CannyOptions::default());
        let pixels = edge_pixels(&edges);
        let far = pixels.iter().filter(|p| (p.0 - 40.3).abs() > 2.0).count();
        assert_eq!(far, 0, "false edges more than 2 px from the step");
        // And the step itself is found on (nearly) every interior row, within 1 px.
        let rows = (1..95).filter(|&y| (39..=41).any(|x| edges.get(x, y) != 0.0)).count();
        assert!(rows >= 92, "step found on {rows} of 94 rows");
    }

    #[test]
    fn slanted_straight_edges_are_continuous_and_thin() {
        // Steps along y = 20 + x tan(a). Interpolated NMS samples the magnitude a max-norm step
        // (up to 1.41 px) away along the gradient, while two pixels of one column lie only
        // cos(a) apart along it, so from about 20 degrees some columns keep both (a 4-connected
        // staircase, as OpenCV's and scikit-image's Canny give); never a 2x2 block, never a gap,
        // and every pixel within half a pixel diagonal (0.71 px) of the line.
        for (degrees, max_per_column) in [(10.0f32, 1), (20.0, 2), (30.0, 2), (45.0, 2)] {
            let (t, c) = (degrees.to_radians().tan(), degrees.to_radians().cos());
            let img = render(80, 70, 8, 0.2, 0.8, |x, y| y > 20.0 + x * t);
            let edges = canny(&img, &CannyOptions::default());
            let mut previous: Option<Vec<usize>> = None;
            for x in 2..46 {
                let rows: Vec<usize> = (0..70).filter(|&y| edges.get(x, y) != 0.0).collect();
                assert!(
                    (1..=max_per_column).contains(&rows.len()),
                    "{degrees} deg, column {x}: rows {rows:?}"
                );
                for &y in &rows {
                    let off = (y as f32 - 20.0 - x as f32 * t) * c;
                    assert!(
                        off.abs() <= 0.5f32.sqrt() + 1e-4,
                        "{degrees} deg: ({x}, {y}) {off} px off"
                    );
                }
                if let Some(p) = &previous {
                    // 8-connected to the previous column.
                    assert!(
                        rows.iter().any(|&y| p.iter().any(|&q| y.abs_diff(q) <= 1)),
                        "{degrees} deg: gap at {x}"
                    );
                }
                previous = Some(rows);
            }
            assert_eq!(has_2x2_block(&edges), None, "{degrees} deg");
        }
    }

    #[test]
    fn quantile_thresholds_equal_the_absolute_thresholds_they_select() {
        let img = render(48, 40, 4, 0.3, 0.7, |x, y| (x - 22.0).hypot(y - 19.5) < 11.0);
        let quantiles = CannyOptions {
            low_threshold: 0.8,
            high_threshold: 0.95,
            use_quantiles: true,
            ..Default::default()
        };
        let (gx, gy) = gaussian_gradient(&img, 1.0, Border::Reflect101);
        let mut m: Vec<f32> = gx.data.iter().zip(&gy.data).map(|(a, b)| a.hypot(*b)).collect();
        m.sort_by(f32::total_cmp);
        let at = |q: f32| m[(q * (m.len() - 1) as f32).round() as usize];
        let absolute = CannyOptions {
            low_threshold: at(0.8),
            high_threshold: at(0.95),
            ..Default::default()
        };
        let (a, b) = (canny(&img, &quantiles), canny(&img, &absolute));
        assert_eq!(a, b);
        assert!(a.data.iter().sum::<f32>() > 50.0, "the circle is found");
    }

    #[test]
    fn odd_inputs_give_empty_or_edgeless_results() {
        let options = CannyOptions::default();
        assert_eq!(canny(&GrayImage::new(0, 0), &options).data.len(), 0);
        assert_eq!(canny_soft(&GrayImage::new(0, 7), &options).data.len(), 0);
        assert_eq!(canny(&GrayImage::new(1, 1), &options).data, vec![0.0]);
        assert_eq!(canny(&GrayImage::new(2, 5), &options).data, vec![0.0; 10]);
        let mut nan = render(20, 20, 2, 0.2, 0.8, |x, _| x > 10.0);
        nan.set(10, 10, f32::NAN);
        let edges = canny(&nan, &options);
        assert!(edges.data.iter().all(|&v| v == 0.0 || v == 1.0));
        for sigma in [f32::NAN, f32::INFINITY, -1.0, 1e9] {
            let edges = canny(
                &nan,
                &CannyOptions {
                    sigma_px: sigma,
                    ..options
                },
            );
            assert_eq!(edges.data.len(), 400, "sigma {sigma}");
        }
        let nan_thresholds = CannyOptions {
            low_threshold: f32::NAN,
            high_threshold: f32::NAN,
            ..options
        };
        assert!(canny(&nan, &nan_thresholds).data.iter().all(|&v| v == 0.0));
        let q = CannyOptions {
            use_quantiles: true,
            low_threshold: f32::NAN,
            ..options
        };
        assert_eq!(canny(&nan, &q).data.len(), 400);
    }
}
