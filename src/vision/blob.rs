//! Scale-space blob detection: extrema of the scale-normalised Laplacian of Gaussian
//! (Lindeberg, "Feature detection with automatic scale selection", IJCV 30(2), 1998) or of its
//! difference-of-Gaussians approximation (Lowe, "Distinctive image features from scale-invariant
//! keypoints", IJCV 60(2), 2004), course notes section 4.1.
//!
//! - **Scale-normalised LoG**: `L(x, y; sigma) = sigma^2 (Gxx + Gyy) * f`, computed with
//!   separable sampled second-derivative-of-Gaussian kernels (radius `ceil(4 sigma)`, corrected so
//!   the kernel has zero sum and differentiates `x^2 / 2` to exactly 1).
//! - **DoG**: `D(sigma) = (G(sigma sqrt k) - G(sigma / sqrt k)) * f / ln k`, a central difference
//!   in `ln sigma` of the Gaussian scale space. Since `dG / d(ln sigma) = sigma^2 lap G`, this is
//!   the scale-normalised LoG to second order, on the same scale as [`BlobMethod::Log`]. Lowe's
//!   `G(k sigma) - G(sigma) ~ (k - 1) sigma^2 lap G` is the same difference without the constant
//!   factor, labelled with the lower sigma; here it is labelled with the geometric mean of its two
//!   sigmas.
//! - Sigmas form the geometric series `sigma_min * 2^(i / scales_per_octave)`, extended by one
//!   step below `sigma_min` and above `sigma_max` so that blobs whose scale is at either end are
//!   still interior extrema in scale.
//! - A blob is a strict maximum of `|response|` over its 3x3x3 space-scale neighbourhood (ties
//!   broken by scan order, so a plateau gives one blob) above `threshold`. Its position is refined
//!   by a parabola through the three samples along x and along y, its scale by a parabola in
//!   `ln sigma` through the three scales.
//!
//! **Characteristic scale.** For a uniform disc of radius `r` (contrast `c`), the Gaussian-
//! smoothed disc at its centre is `c (1 - exp(-r^2 / (2 sigma^2)))`; by the heat equation
//! `sigma^2 lap u = sigma du/dsigma = -c (r^2 / sigma^2) exp(-r^2 / (2 sigma^2))`, which peaks
//! at `sigma = r / sqrt(2)` with value `-2c / e = -0.736 c`. Hence `radius_px = sigma sqrt(2)`.
//! The DoG at the centre, labelled by the geometric-mean sigma, peaks at
//! `sigma = r sqrt((k - 1/k) / (4 ln k))`: `0.7089 r` for `k = 2^(1/4)` (0.25 % above `r /
//! sqrt 2`), `0.7103 r` for `k = 2^(1/3)`; labelled with the lower sigma as in Lowe it would be
//! `k^(-1/2)` smaller (8 % and 10.5 % below).
//!
//! **Polarity.** A bright blob on a dark background has a negative Laplacian at its centre:
//! `response < 0` is [`Polarity::Bright`], `response > 0` is [`Polarity::Dark`].
//!
//! Borders: the filters read outside through [`BlobOptions::border`] (reflect-101 by default,
//! OpenCV's); extrema are sought only at pixels with all 8 spatial neighbours inside.

use glam::Vec2;
use rayon::prelude::*;

use super::filter::{correlate_separable, gaussian_blur, gaussian_kernel};
use super::gray::{Border, GrayImage};

/// Which scale-normalised blob filter to use.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum BlobMethod {
    /// `sigma^2 (Gxx + Gyy)`, the scale-normalised Laplacian of Gaussian (Lindeberg 1998).
    #[default]
    Log,
    /// The difference of Gaussians `(G(sigma sqrt k) - G(sigma / sqrt k)) / ln k` (Lowe 2004),
    /// `k = 2^(1 / scales_per_octave)`: cheaper, the same response to second order.
    Dog,
}

/// Whether a blob is brighter or darker than its surround.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Polarity {
    /// A bright blob on a darker background (negative Laplacian response).
    Bright,
    /// A dark blob on a brighter background (positive Laplacian response).
    Dark,
}

/// Options of [`detect_blobs`]. Defaults follow scikit-image's `blob_log` (`min_sigma = 1`,
/// `threshold = 0.2` on `[0, 1]` images) with geometric rather than linear sigma spacing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BlobOptions {
    /// The filter. Default [`BlobMethod::Log`].
    pub method: BlobMethod,
    /// Smallest characteristic scale sought, pixels. Default 1.
    pub sigma_min_px: f32,
    /// Largest characteristic scale sought, pixels. Default 32 (5 octaves).
    pub sigma_max_px: f32,
    /// Scales per octave (doubling of sigma), at least 1. Default 4 (`k = 2^(1/4)`).
    pub scales_per_octave: usize,
    /// Least `|response|` of a blob, in grey levels (`[0, 1]` scale): a disc of contrast `c`
    /// responds `0.736 c`. Default 0.2 (scikit-image's `blob_log`).
    pub threshold: f32,
    /// Overlap pruning: a blob whose circle (radius `sigma sqrt 2`) shares more than this
    /// fraction of the smaller circle's area with a stronger blob's is dropped (scikit-image's
    /// `overlap`, default 0.5; it keeps the larger blob, this keeps the stronger). `>= 1`
    /// keeps every extremum.
    pub overlap: f32,
    /// What the filters read outside the image. Default reflect-101.
    pub border: Border,
}

impl Default for BlobOptions {
    fn default() -> Self {
        Self {
            method: BlobMethod::Log,
            sigma_min_px: 1.0,
            sigma_max_px: 32.0,
            scales_per_octave: 4,
            threshold: 0.2,
            overlap: 0.5,
            border: Border::Reflect101,
        }
    }
}

/// A detected blob, in camsim pixel coordinates (pixel centres at integers, x right, y down).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Blob {
    /// Centre, pixels (sub-pixel; pixel centres at integers).
    pub position_px: Vec2,
    /// Characteristic scale: the sigma at which the scale-normalised response peaks, pixels.
    pub sigma_px: f32,
    /// Radius of the disc with that characteristic scale, `sigma_px * sqrt(2)`, pixels.
    pub radius_px: f32,
    /// The scale-normalised response at the refined extremum, grey levels (signed: negative
    /// for bright blobs).
    pub response: f32,
    /// Bright or dark blob (the sign of `response`).
    pub polarity: Polarity,
}

/// The sigmas, pixels, at which [`detect_blobs`] evaluates the filter: `sigma_min *
/// 2^(i / scales_per_octave)` for `i = -1 ..= n + 1`, `n` the last step not above `sigma_max`
/// (capped at 200 scales). Empty for invalid options (non-finite, `sigma_min <= 0`,
/// `sigma_max < sigma_min`, `scales_per_octave == 0`).
pub fn blob_sigmas(options: &BlobOptions) -> Vec<f32> {
    let (lo, hi, spo) = (options.sigma_min_px, options.sigma_max_px, options.scales_per_octave);
    if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && hi >= lo) || spo == 0 {
        return Vec::new();
    }
    let steps = ((spo as f64 * (hi as f64 / lo as f64).log2()) + 1e-6)
        .floor()
        .min(196.0) as i32;
    (-1..=steps + 1)
        .map(|i| (lo as f64 * 2f64.powf(i as f64 / spo as f64)) as f32)
        .collect()
}

/// The scale-normalised Laplacian of Gaussian `sigma^2 (Gxx + Gyy) * image` at `sigma_px`,
/// grey levels, reading outside through `border`. `sigma_px <= 0` (or not finite) gives zeros.
pub fn scale_normalised_log(image: &GrayImage, sigma_px: f32, border: Border) -> GrayImage {
    if !(sigma_px.is_finite() && sigma_px > 0.0) || image.data.is_empty() {
        return GrayImage::new(image.width, image.height);
    }
    let radius = ((4.0 * sigma_px).ceil() as usize).max(1);
    let g = gaussian_kernel(sigma_px, radius);
    let Some(d2) = second_derivative_kernel(&g) else {
        return GrayImage::new(image.width, image.height);
    };
    let lxx = correlate_separable(image, &d2, &g, border);
    let lyy = correlate_separable(image, &g, &d2, border);
    let s2 = sigma_px * sigma_px;
    let data = lxx.data.iter().zip(&lyy.data).map(|(a, b)| s2 * (a + b)).collect();
    GrayImage::from_vec(image.width, image.height, data)
}

/// The second-derivative kernel `a x^2 g + b g` for a normalised sampled Gaussian `g`, with `a`
/// and `b` chosen so the kernel sums to 0 and correlates `x^2 / 2` to 1 (the continuous values
/// are `a = 1 / sigma^4`, `b = -1 / sigma^2`).
fn second_derivative_kernel(g: &[f32]) -> Option<Vec<f32>> {
    let r = (g.len() / 2) as f64;
    let (mut m2, mut m4) = (0.0f64, 0.0f64);
    for (i, &w) in g.iter().enumerate() {
        let x2 = (i as f64 - r).powi(2);
        m2 += w as f64 * x2;
        m4 += w as f64 * x2 * x2;
    }
    let denom = m4 - m2 * m2;
    if denom <= 1e-12 {
        return None;
    }
    let a = 2.0 / denom;
    let b = -a * m2;
    Some(
        g.iter()
            .enumerate()
            .map(|(i, &w)| ((a * (i as f64 - r).powi(2) + b) * w as f64) as f32)
            .collect(),
    )
}

/// The response stack: one scale-normalised image per sigma of [`blob_sigmas`].
fn response_stack(image: &GrayImage, sigmas: &[f32], options: &BlobOptions) -> Vec<GrayImage> {
    match options.method {
        BlobMethod::Log => sigmas
            .iter()
            .map(|&s| scale_normalised_log(image, s, options.border))
            .collect(),
        BlobMethod::Dog => {
            let k = 2f32.powf(1.0 / options.scales_per_octave as f32);
            let inv_ln_k = 1.0 / k.ln();
            // Gaussians half a step below each sigma, and one above the last.
            let half = k.sqrt();
            let mut blurred: Vec<GrayImage> = sigmas
                .iter()
                .map(|&s| gaussian_blur(image, s / half, options.border))
                .collect();
            if let Some(&last) = sigmas.last() {
                blurred.push(gaussian_blur(image, last * half, options.border));
            }
            blurred
                .windows(2)
                .map(|pair| {
                    let data = pair[1]
                        .data
                        .iter()
                        .zip(&pair[0].data)
                        .map(|(hi, lo)| (hi - lo) * inv_ln_k)
                        .collect();
                    GrayImage::from_vec(image.width, image.height, data)
                })
                .collect()
        }
    }
}

/// Detects blobs: strict maxima of `|response|` over the 3x3x3 space-scale neighbourhood with
/// `|response| > threshold`, refined to sub-pixel position and sub-step scale (see the module
/// documentation). Sorted by decreasing `|response|`. Empty for an image smaller than 3x3 or
/// invalid options; NaN pixels never form blobs.
pub fn detect_blobs(image: &GrayImage, options: &BlobOptions) -> Vec<Blob> {
    let sigmas = blob_sigmas(options);
    let (w, h) = (image.width, image.height);
    if sigmas.len() < 3 || w < 3 || h < 3 || image.data.len() != w * h || options.threshold.is_nan() {
        return Vec::new();
    }
    let stack = response_stack(image, &sigmas, options);
    let ln_k = std::f32::consts::LN_2 / options.scales_per_octave as f32;
    let threshold = options.threshold.max(0.0);
    let mut blobs: Vec<Blob> = (1..sigmas.len() - 1)
        .into_par_iter()
        .flat_map_iter(|s| {
            let (below, here, above) = (&stack[s - 1], &stack[s], &stack[s + 1]);
            let mut found = Vec::new();
            for y in 1..h - 1 {
                for x in 1..w - 1 {
                    let v = here.data[y * w + x];
                    // False for NaN.
                    if v.abs() > threshold && is_scale_space_maximum(below, here, above, x, y) {
                        found.push(refine(below, here, above, x, y, sigmas[s], ln_k));
                    }
                }
            }
            found
        })
        .collect();
    blobs.sort_by(|a, b| b.response.abs().total_cmp(&a.response.abs()));
    prune_overlapping(blobs, options.overlap)
}

/// Greedy suppression, strongest first: drops each blob whose circle overlaps a kept one by
/// more than `overlap` of the smaller circle's area.
fn prune_overlapping(blobs: Vec<Blob>, overlap: f32) -> Vec<Blob> {
    if overlap.is_nan() || overlap >= 1.0 {
        return blobs;
    }
    let mut kept: Vec<Blob> = Vec::with_capacity(blobs.len());
    for b in blobs {
        let clash = kept.iter().any(|k| {
            let smaller = std::f32::consts::PI * k.radius_px.min(b.radius_px).powi(2);
            smaller > 0.0 && circle_intersection(k, &b) > overlap * smaller
        });
        if !clash {
            kept.push(b);
        }
    }
    kept
}

/// Area of the intersection of two blobs' circles, square pixels (the lens formula).
fn circle_intersection(a: &Blob, b: &Blob) -> f32 {
    let d = (a.position_px.x - b.position_px.x).hypot(a.position_px.y - b.position_px.y) as f64;
    crate::math::circle_intersection_area(d, a.radius_px as f64, b.radius_px as f64) as f32
}

/// Whether `|here(x, y)|` beats its 26 neighbours: strictly those after it in (scale, y, x)
/// order, at least equal to those before it, so an exact plateau yields one maximum.
fn is_scale_space_maximum(below: &GrayImage, here: &GrayImage, above: &GrayImage, x: usize, y: usize) -> bool {
    let w = here.width;
    let v = here.data[y * w + x].abs();
    for (layer_index, layer) in [below, here, above].into_iter().enumerate() {
        for dy in 0..3 {
            let row = &layer.data[(y + dy - 1) * w..(y + dy) * w];
            for dx in 0..3 {
                let order = (layer_index * 3 + dy) * 3 + dx;
                if order == 13 {
                    continue;
                }
                let n = row[x + dx - 1].abs();
                // NaN neighbours never beat v; a NaN v fails the threshold test upstream.
                if (order < 13 && n > v) || (order > 13 && n >= v) {
                    return false;
                }
            }
        }
    }
    true
}

/// Parabola vertex offset through `(-1, a), (0, b), (1, c)`, clamped to `[-0.5, 0.5]`, and the
/// interpolated value there.
fn parabola_peak(a: f32, b: f32, c: f32) -> (f32, f32) {
    let denom = a - 2.0 * b + c;
    if denom == 0.0 || !denom.is_finite() {
        return (0.0, b);
    }
    let t = (0.5 * (a - c) / denom).clamp(-0.5, 0.5);
    (t, b - 0.25 * (a - c) * t)
}

fn refine(below: &GrayImage, here: &GrayImage, above: &GrayImage, x: usize, y: usize, sigma: f32, ln_k: f32) -> Blob {
    let w = here.width;
    let at = |img: &GrayImage, x: usize, y: usize| img.data[y * w + x];
    let v = at(here, x, y);
    let (dx, _) = parabola_peak(at(here, x - 1, y), v, at(here, x + 1, y));
    let (dy, _) = parabola_peak(at(here, x, y - 1), v, at(here, x, y + 1));
    let (ds, response) = parabola_peak(at(below, x, y), v, at(above, x, y));
    let sigma_px = sigma * (ds * ln_k).exp();
    Blob {
        position_px: Vec2::new(x as f32 + dx, y as f32 + dy),
        sigma_px,
        radius_px: sigma_px * std::f32::consts::SQRT_2,
        response,
        polarity: if response < 0.0 {
            Polarity::Bright
        } else {
            Polarity::Dark
        },
    }
}

#[cfg(test)]
#[path = "blob_tests.rs"]
mod tests;
