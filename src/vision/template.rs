//! Template matching (course notes, section 5.4) with the four similarity measures there,
//! each as OpenCV's `matchTemplate` defines it, and coarse-to-fine search over a Gaussian
//! pyramid.
//!
//! For a template `T` of `w x h` pixels (`n = w h`, mean `m_T`, `T' = T - m_T`) placed with
//! its top-left pixel at `(x, y)` over the window `I` of the image:
//!
//! | [`MatchMethod`] | score | OpenCV |
//! | --- | --- | --- |
//! | `Correlation` (filtering) | `sum T I` | `TM_CCORR` |
//! | `ZeroMeanCorrelation` | `sum T' (I - m_I)` | `TM_CCOEFF` |
//! | `SumSquaredDifference` | `sum (T - I)^2` (lower is better) | `TM_SQDIFF` |
//! | `NormalisedSquaredDifference` | `sum (T - I)^2 / sqrt(sum T^2 sum I^2)` (lower is better) | `TM_SQDIFF_NORMED` |
//! | `NormalisedCorrelation` | `sum T I / sqrt(sum T^2 sum I^2)` | `TM_CCORR_NORMED` |
//! | `ZeroMeanNormalisedCorrelation` (ZNCC) | `sum T' I' / sqrt(sum T'^2 sum I'^2)` | `TM_CCOEFF_NORMED` |
//!
//! ZNCC is invariant to an affine brightness change `I -> a I + b` (`a > 0`); SSD is not.
//!
//! **Cost.** One correlation of the image with `T'` per position (`O(n)`, f32, vectorised along
//! rows, rows in parallel; an AVX2 copy where the CPU has it, same results), everything else
//! from integral images of `I` and `I^2` (f64) in `O(1)`: `sum T I = sum T' I + m_T sum I` and
//! `sum (T - I)^2 = sum T'^2 - 2 sum T' I + sum (I - m_T)^2` (the well-conditioned form).
//!
//! **Layout.** The score map is `(W - w + 1) x (H - h + 1)`, entry `(x, y)` for the template's
//! top-left pixel at image pixel `(x, y)`, as OpenCV's. A template larger than the image (or
//! empty) gives an empty map. [`TemplateMatch`] reports the template's **centre**
//! `(x + (w - 1) / 2, y + (h - 1) / 2)` in image pixel coordinates (pixel centres at integers),
//! refined to sub-pixel by a parabola through the best score and its two neighbours along x
//! and along y (not at the map's edge).
//!
//! **Holes.** A window holding a NaN or infinite pixel scores NaN (the others are unaffected);
//! a non-finite template gives an all-NaN map. NaN never wins [`best_in_score_map`].
//!
//! **Flat windows.** Where a normalised score's denominator vanishes (a flat window or
//! template, variance under `1e-10` per pixel), the score is 0 (1 for the normalised SSD), as
//! OpenCV does; normalised correlations are clamped to `[-1, 1]`.
//!
//! **Coarse to fine** ([`best_match`]): the image and the template are reduced with
//! [`pyr_down`](crate::vision::pyramid::pyr_down) the same number of times, matched everywhere
//! at the coarsest level, and the best position is refined in a `+-search_radius_px` window
//! at each finer level (recentred while the best lies on the window's edge).

use rayon::prelude::*;

use super::gray::{Border, GrayImage};
use crate::vision::pyramid::{PyramidOptions, gaussian_pyramid};

/// The similarity measure of [`match_template`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum MatchMethod {
    /// `sum T I`, plain filtering (`TM_CCORR`). Biased towards bright windows.
    Correlation,
    /// `sum (T - m_T) (I - m_I)`, zero-mean filtering (`TM_CCOEFF`).
    ZeroMeanCorrelation,
    /// `sum (T - I)^2`, lower is better (`TM_SQDIFF`).
    SumSquaredDifference,
    /// `sum (T - I)^2 / sqrt(sum T^2 sum I^2)`, lower is better (`TM_SQDIFF_NORMED`).
    NormalisedSquaredDifference,
    /// `sum T I / sqrt(sum T^2 sum I^2)`, in `[0, 1]` for non-negative images
    /// (`TM_CCORR_NORMED`). Invariant to a gain, not to an offset.
    NormalisedCorrelation,
    /// Zero-mean normalised cross-correlation (ZNCC), in `[-1, 1]`, 1 for a perfect match up to
    /// gain and offset (`TM_CCOEFF_NORMED`). The default.
    #[default]
    ZeroMeanNormalisedCorrelation,
}

impl MatchMethod {
    /// True for the squared differences, whose best score is the smallest.
    pub fn lower_is_better(self) -> bool {
        matches!(self, Self::SumSquaredDifference | Self::NormalisedSquaredDifference)
    }
}

/// Parameters of [`best_match`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TemplateMatchOptions {
    /// The similarity measure. Default ZNCC (`TM_CCOEFF_NORMED`).
    pub method: MatchMethod,
    /// Pyramid levels including full resolution; 1 searches the full-resolution map only.
    /// Default `None`: [`auto_pyramid_levels`] (as many as keep the template at least 8 px on
    /// its shorter side at the top, at most 4).
    pub pyramid_levels: Option<usize>,
    /// Refinement window at each finer level, `+-` pixels around twice the coarser best.
    /// Default 2; 0 is read as 1.
    pub search_radius_px: usize,
    /// What the pyramid's low-pass reads outside the image and the template. Default
    /// [`Border::Reflect101`].
    pub border: Border,
}

impl Default for TemplateMatchOptions {
    fn default() -> Self {
        Self {
            method: MatchMethod::ZeroMeanNormalisedCorrelation,
            pyramid_levels: None,
            search_radius_px: 2,
            border: Border::Reflect101,
        }
    }
}

/// The best placement of a template.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TemplateMatch {
    /// Template centre, image pixels, sub-pixel: `x + (w - 1) / 2 + dx`.
    pub x_px: f32,
    /// Template centre, image pixels, sub-pixel: `y + (h - 1) / 2 + dy`.
    pub y_px: f32,
    /// The best integer position of the template's top-left pixel (the score map's index).
    pub top_left: (usize, usize),
    /// The score at `top_left` (units of the method: grey levels squared for the unnormalised
    /// ones, unitless for the normalised ones).
    pub score: f32,
}

/// Pyramid levels for a `w x h` template: the most (up to 4, counting full resolution) that
/// keep its shorter side at least 8 px at the coarsest level (sizes halve rounding up).
pub fn auto_pyramid_levels(template_w: usize, template_h: usize) -> usize {
    let mut side = template_w.min(template_h);
    let mut levels = 1;
    while levels < 4 && side.div_ceil(2) >= 8 {
        side = side.div_ceil(2);
        levels += 1;
    }
    levels
}

/// The template's statistics and zero-mean copy.
struct TemplateStats {
    w: usize,
    h: usize,
    /// `T - m_T`, row-major.
    zero_mean: Vec<f32>,
    mean: f64,
    /// `sum T'^2` and `sum T^2`.
    sum_sq_zero_mean: f64,
    sum_sq: f64,
}

impl TemplateStats {
    fn new(t: &GrayImage) -> Self {
        let n = t.data.len() as f64;
        let mean = t.data.iter().map(|&v| v as f64).sum::<f64>() / n;
        let zero_mean: Vec<f32> = t.data.iter().map(|&v| (v as f64 - mean) as f32).collect();
        let sum_sq_zero_mean: f64 = zero_mean.iter().map(|&v| (v as f64).powi(2)).sum();
        Self {
            w: t.width,
            h: t.height,
            zero_mean,
            mean,
            sum_sq_zero_mean,
            sum_sq: sum_sq_zero_mean + n * mean * mean,
        }
    }

    /// The score from `sum T' I`, `sum I` and `sum I^2` over the window.
    #[inline]
    fn score(&self, method: MatchMethod, cross: f64, sum: f64, sum_sq: f64) -> f32 {
        let n = (self.w * self.h) as f64;
        // Below this many grey levels squared of variance per pixel, a window is flat.
        let flat = 1e-10 * n;
        let normalised = |num: f64, den_sq: f64, degenerate: f64, clamp: bool| -> f32 {
            if den_sq <= flat * flat || !den_sq.is_finite() {
                return degenerate as f32;
            }
            let r = num / den_sq.sqrt();
            (if clamp { r.clamp(-1.0, 1.0) } else { r }) as f32
        };
        let m = self.mean;
        match method {
            MatchMethod::Correlation => (cross + m * sum) as f32,
            MatchMethod::ZeroMeanCorrelation => cross as f32,
            MatchMethod::SumSquaredDifference => ssd(self, cross, sum, sum_sq) as f32,
            MatchMethod::NormalisedSquaredDifference => {
                normalised(ssd(self, cross, sum, sum_sq), self.sum_sq * sum_sq, 1.0, false)
            }
            MatchMethod::NormalisedCorrelation => normalised(cross + m * sum, self.sum_sq * sum_sq, 0.0, true),
            MatchMethod::ZeroMeanNormalisedCorrelation => {
                let window_var = (sum_sq - sum * sum / n).max(0.0);
                if self.sum_sq_zero_mean <= flat || window_var <= flat {
                    return 0.0;
                }
                normalised(cross, self.sum_sq_zero_mean * window_var, 0.0, true)
            }
        }
    }
}

/// `sum (T - I)^2 = sum T'^2 - 2 sum T' I + sum (I - m_T)^2`, at least 0.
#[inline]
fn ssd(t: &TemplateStats, cross: f64, sum: f64, sum_sq: f64) -> f64 {
    let n = (t.w * t.h) as f64;
    let m = t.mean;
    let window = sum_sq - 2.0 * m * sum + n * m * m;
    (t.sum_sq_zero_mean - 2.0 * cross + window).max(0.0)
}

/// Integral images of `I` and `I^2`, `(W + 1) x (H + 1)`, f64.
struct Integral {
    stride: usize,
    sum: Vec<f64>,
    sum_sq: Vec<f64>,
}

impl Integral {
    fn new(image: &GrayImage) -> Self {
        let stride = image.width + 1;
        let mut sum = vec![0.0; stride * (image.height + 1)];
        let mut sum_sq = vec![0.0; stride * (image.height + 1)];
        for y in 0..image.height {
            let (mut row, mut row_sq) = (0.0f64, 0.0f64);
            for (x, &v) in image.row(y).iter().enumerate() {
                row += v as f64;
                row_sq += (v as f64) * (v as f64);
                let i = (y + 1) * stride + x + 1;
                sum[i] = sum[i - stride] + row;
                sum_sq[i] = sum_sq[i - stride] + row_sq;
            }
        }
        Self { stride, sum, sum_sq }
    }

    /// `(sum I, sum I^2)` over `w x h` pixels from `(x, y)`.
    #[inline]
    fn window(&self, x: usize, y: usize, w: usize, h: usize) -> (f64, f64) {
        let s = self.stride;
        let (a, b, c, d) = (y * s + x, y * s + x + w, (y + h) * s + x, (y + h) * s + x + w);
        (
            self.sum[d] - self.sum[b] - self.sum[c] + self.sum[a],
            self.sum_sq[d] - self.sum_sq[b] - self.sum_sq[c] + self.sum_sq[a],
        )
    }
}

/// Output columns one register block accumulates.
const BLOCK: usize = 32;

/// `out[x] += sum_{ty, tx} t[ty][tx] * rows[ty][x + tx]` for `x in 0..out.len()`: one output
/// row of the valid-mode correlation, in register blocks of [`BLOCK`] columns.
#[inline(always)]
fn correlate_row_portable(rows: &[&[f32]], t: &[f32], tw: usize, out: &mut [f32]) {
    let ow = out.len();
    let full = ow / BLOCK * BLOCK;
    for x0 in (0..full).step_by(BLOCK) {
        let mut acc = [0.0f32; BLOCK];
        for (row, trow) in rows.iter().zip(t.chunks_exact(tw)) {
            for (tx, &weight) in trow.iter().enumerate() {
                let src: &[f32; BLOCK] = row[x0 + tx..x0 + tx + BLOCK].try_into().unwrap();
                for i in 0..BLOCK {
                    acc[i] += weight * src[i];
                }
            }
        }
        out[x0..x0 + BLOCK].copy_from_slice(&acc);
    }
    if full < ow {
        let tail = &mut out[full..];
        tail.fill(0.0);
        for (row, trow) in rows.iter().zip(t.chunks_exact(tw)) {
            for (tx, &weight) in trow.iter().enumerate() {
                for (o, s) in tail.iter_mut().zip(&row[full + tx..]) {
                    *o += weight * s;
                }
            }
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx,avx2")]
unsafe fn correlate_row_avx2(rows: &[&[f32]], t: &[f32], tw: usize, out: &mut [f32]) {
    correlate_row_portable(rows, t, tw, out)
}

/// One output row of the correlation: the AVX2 copy where the CPU has it (separate multiplies
/// and adds, so the same results to the last bit), the portable one otherwise.
fn correlate_row(rows: &[&[f32]], t: &[f32], tw: usize, out: &mut [f32]) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has every feature the copy is compiled for.
            return unsafe { correlate_row_avx2(rows, t, tw, out) };
        }
    }
    correlate_row_portable(rows, t, tw, out)
}

/// The score map of `template` over `image`: `(W - w + 1) x (H - h + 1)`, entry `(x, y)` for
/// the template's top-left pixel at `(x, y)` (OpenCV `matchTemplate`). Empty when the template
/// is empty or larger than the image in either direction.
pub fn match_template(image: &GrayImage, template: &GrayImage, method: MatchMethod) -> GrayImage {
    let (w, h) = (template.width, template.height);
    if w == 0 || h == 0 || w > image.width || h > image.height {
        return GrayImage::new(0, 0);
    }
    let (ow, oh) = (image.width - w + 1, image.height - h + 1);
    if template.data.iter().any(|v| !v.is_finite()) {
        return GrayImage::from_fn(ow, oh, |_, _| f32::NAN);
    }
    let stats = TemplateStats::new(template);
    // Non-finite pixels read as 0 for the sums; the windows that hold one score NaN.
    let holes: Option<Vec<u32>> = image.data.iter().any(|v| !v.is_finite()).then(|| hole_counts(image));
    let clean;
    let image = if holes.is_some() {
        clean = image.map(|v| if v.is_finite() { v } else { 0.0 });
        &clean
    } else {
        image
    };
    let integral = Integral::new(image);
    // `sum T' I = sum T' (I - c)` for any c as `sum T' = 0`: centring the image on its mean
    // keeps the f32 products small.
    let centre = (image.data.iter().map(|&v| v as f64).sum::<f64>() / image.data.len() as f64) as f32;
    let centred = image.map(|v| v - centre);
    let mut out = GrayImage::new(ow, oh);
    out.data.par_chunks_mut(ow).enumerate().for_each(|(y, out_row)| {
        let rows: Vec<&[f32]> = (0..h).map(|ty| centred.row(y + ty)).collect();
        correlate_row(&rows, &stats.zero_mean, w, out_row);
        for (x, o) in out_row.iter_mut().enumerate() {
            let (sum, sum_sq) = integral.window(x, y, w, h);
            *o = stats.score(method, *o as f64, sum, sum_sq);
        }
        if let Some(holes) = &holes {
            let s = integral.stride;
            for (x, o) in out_row.iter_mut().enumerate() {
                let count =
                    holes[(y + h) * s + x + w] + holes[y * s + x] - holes[y * s + x + w] - holes[(y + h) * s + x];
                if count > 0 {
                    *o = f32::NAN;
                }
            }
        }
    });
    out
}

/// Integral image of the count of non-finite pixels, `(W + 1) x (H + 1)`.
fn hole_counts(image: &GrayImage) -> Vec<u32> {
    let stride = image.width + 1;
    let mut count = vec![0u32; stride * (image.height + 1)];
    for y in 0..image.height {
        let mut row = 0;
        for (x, v) in image.row(y).iter().enumerate() {
            row += !v.is_finite() as u32;
            let i = (y + 1) * stride + x + 1;
            count[i] = count[i - stride] + row;
        }
    }
    count
}

/// The best entry of a score map from [`match_template`] (the largest, or the smallest for
/// [`MatchMethod::lower_is_better`]; NaN never wins), with its centre refined to sub-pixel.
/// `None` for an empty or all-NaN map.
pub fn best_in_score_map(
    scores: &GrayImage,
    method: MatchMethod,
    template_w: usize,
    template_h: usize,
) -> Option<TemplateMatch> {
    let sign = if method.lower_is_better() { -1.0 } else { 1.0 };
    let (best, _) = scores.data.iter().enumerate().filter(|(_, v)| !v.is_nan()).fold(
        None,
        |acc: Option<(usize, f32)>, (i, &v)| match acc {
            Some((_, b)) if sign * v <= sign * b => acc,
            _ => Some((i, v)),
        },
    )?;
    let (bx, by) = (best % scores.width, best / scores.width);
    let at = |x: usize, y: usize| sign * scores.get(x, y);
    // Vertex of the parabola through (-1, a), (0, b), (1, c): (a - c) / (2 (a - 2b + c)),
    // used only where b is a strict local maximum (a curvature < 0), so within +-0.5.
    let vertex = |a: f32, b: f32, c: f32| {
        let curvature = a - 2.0 * b + c;
        if curvature < 0.0 && curvature.is_finite() {
            (0.5 * (a - c) / curvature).clamp(-0.5, 0.5)
        } else {
            0.0
        }
    };
    let dx = if bx > 0 && bx + 1 < scores.width {
        vertex(at(bx - 1, by), at(bx, by), at(bx + 1, by))
    } else {
        0.0
    };
    let dy = if by > 0 && by + 1 < scores.height {
        vertex(at(bx, by - 1), at(bx, by), at(bx, by + 1))
    } else {
        0.0
    };
    Some(TemplateMatch {
        x_px: bx as f32 + (template_w as f32 - 1.0) / 2.0 + dx,
        y_px: by as f32 + (template_h as f32 - 1.0) / 2.0 + dy,
        top_left: (bx, by),
        score: scores.get(bx, by),
    })
}

/// Scores for top-left positions `x0..=x1, y0..=y1` only: [`match_template`] on the image crop
/// they read, the match shifted back to image coordinates.
fn best_in_window(
    image: &GrayImage,
    template: &GrayImage,
    method: MatchMethod,
    (x0, y0): (usize, usize),
    (x1, y1): (usize, usize),
) -> Option<TemplateMatch> {
    let (cw, ch) = (x1 - x0 + template.width, y1 - y0 + template.height);
    let crop = GrayImage::from_fn(cw, ch, |x, y| image.get(x0 + x, y0 + y));
    let scores = match_template(&crop, template, method);
    let m = best_in_score_map(&scores, method, template.width, template.height)?;
    Some(TemplateMatch {
        x_px: m.x_px + x0 as f32,
        y_px: m.y_px + y0 as f32,
        top_left: (m.top_left.0 + x0, m.top_left.1 + y0),
        score: m.score,
    })
}

/// The best placement of `template` in `image`, coarse to fine over Gaussian pyramids of both
/// (see the module documentation); with one level, the best of the full score map. `None` when
/// the template is empty or larger than the image, or every score is NaN. The pyramid search
/// finds the full search's answer when the template, reduced, still singles out its place
/// (textured templates of 8 px or more at the top level, as [`auto_pyramid_levels`] keeps).
pub fn best_match(image: &GrayImage, template: &GrayImage, options: &TemplateMatchOptions) -> Option<TemplateMatch> {
    let (w, h) = (template.width, template.height);
    if w == 0 || h == 0 || w > image.width || h > image.height {
        return None;
    }
    let method = options.method;
    let levels = options
        .pyramid_levels
        .unwrap_or_else(|| auto_pyramid_levels(w, h))
        .clamp(1, 16);
    if levels == 1 {
        return best_in_score_map(&match_template(image, template, method), method, w, h);
    }
    let pyramid = PyramidOptions {
        levels,
        border: options.border,
    };
    let images = gaussian_pyramid(image, &pyramid);
    let templates = gaussian_pyramid(template, &pyramid);
    let top = images.len().min(templates.len()) - 1;
    let (tw, th) = (templates[top].width, templates[top].height);
    let mut best = best_in_score_map(&match_template(&images[top], &templates[top], method), method, tw, th)?;
    let radius = options.search_radius_px.max(1);
    for level in (0..top).rev() {
        let (img, tpl) = (&images[level], &templates[level]);
        let (last_x, last_y) = (img.width - tpl.width, img.height - tpl.height);
        let (mut cx, mut cy) = ((2 * best.top_left.0).min(last_x), (2 * best.top_left.1).min(last_y));
        // Recentre while the best lies on the window's edge (not the map's): at most a few
        // steps, as the coarser level was right to within a pixel or so.
        for _ in 0..8 {
            let (x0, y0) = (cx.saturating_sub(radius), cy.saturating_sub(radius));
            let (x1, y1) = ((cx + radius).min(last_x), (cy + radius).min(last_y));
            let Some(found) = best_in_window(img, tpl, method, (x0, y0), (x1, y1)) else {
                // Only NaN scores there (a hole in the image): search the full map instead.
                return best_in_score_map(&match_template(image, template, method), method, w, h);
            };
            best = found;
            let (bx, by) = best.top_left;
            let on_edge =
                (bx == x0 && x0 > 0) || (bx == x1 && x1 < last_x) || (by == y0 && y0 > 0) || (by == y1 && y1 < last_y);
            if !on_edge {
                break;
            }
            (cx, cy) = (bx, by);
        }
    }
    Some(best)
}

#[cfg(test)]
#[path = "template_tests.rs"]
mod tests;
