//! SIFT keypoints (Lowe, "Distinctive Image Features from Scale-Invariant Keypoints", IJCV
//! 60(2), 2004), with OpenCV's `SIFT` defaults and constants (`modules/features2d/src/
//! sift.simd.hpp`); course notes section 4.1, definition 4.1. Descriptors are in
//! [`super::sift_descriptor`], the scale space in [`super::scale_space`].
//!
//! Pipeline: the Gaussian scale space (optional x2 upsampling, octaves of `S + 3` images,
//! `sigma0 = 1.6`, input assumed blurred by 0.5 px) and its `S + 2` differences of Gaussians per
//! octave; extrema over the 3x3x3 neighbourhood (`|D| > 0.5 contrast_threshold / S` first);
//! sub-pixel / sub-scale refinement by the 3D quadratic (at most 5 moves); contrast rejection
//! `|D| < contrast_threshold / S` and edge rejection `tr^2 / det >= (r + 1)^2 / r` on the DoG's
//! 2x2 Hessian; orientations from a 36-bin histogram of gradients weighted by magnitude and a
//! Gaussian of `1.5 sigma` (radius `4.5 sigma`), smoothed `[1 4 6 4 1] / 16`, one keypoint per
//! local peak within 0.8 of the highest, refined by a parabola.
//!
//! **Coordinates.** Keypoints are in camsim pixels of the *original* image (pixel centres at
//! integers, x right, y down): octave point `p` is original point `2^o p` exactly, also for the
//! x2 octave `o = -1` (its pixel `(u, v)` is the original point `(u / 2, v / 2)`; see
//! [`super::scale_space`]). OpenCV's upsampled keypoints sit 0.25 px right of and below these.
//!
//! **Angles** are `atan2(gy, gx)` of the dominant gradient, radians in `(-pi, pi]`, measured
//! from +x towards +y (OpenCV's `KeyPoint::angle` is `360 - degrees` of this).
//!
//! **Differences from OpenCV**, all small: the orientation weights are centred on the sub-pixel
//! position (OpenCV: the rounded one). As in OpenCV, exact duplicate keypoints are removed.
//!
//! Borders: blurs reflect-101 (OpenCV's default); extrema are sought at least
//! [`SiftOptions::border_px`] from each octave's edges; gradient samples on an octave's outermost
//! rows and columns are skipped, as in OpenCV.

use rayon::prelude::*;

use glam::Vec2;

use super::gray::GrayImage;
use super::keypoint::Keypoint;
use super::scale_space::{Octave, ScaleSpaceOptions, gaussian_octaves};
use super::sift_descriptor::{SIFT_DESCRIPTOR_LEN, fast_atan2, sift_descriptor};

/// Orientation histogram bins (10 degrees each, `SIFT_ORI_HIST_BINS`).
const ORI_BINS: usize = 36;
/// The orientation window's Gaussian sigma, in keypoint sigmas; its radius is 3 of those.
const ORI_SIGMA_FACTOR: f32 = 1.5;
/// Peaks at least this fraction of the highest give keypoints.
const ORI_PEAK_RATIO: f32 = 0.8;
/// Most refinement moves of an extremum (`SIFT_MAX_INTERP_STEPS`).
const MAX_INTERP_STEPS: usize = 5;

/// Options of [`sift`] / [`sift_keypoints`]; the defaults are OpenCV's `SIFT::create()` (Lowe's
/// values).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SiftOptions {
    /// Upsample the image x2 first (Lowe's section 3.3; OpenCV's `firstOctave = -1`), which
    /// roughly quadruples the keypoints. Default true.
    pub upsample: bool,
    /// Blur of each octave's first image, in that octave's pixels. Default 1.6.
    pub sigma0_px: f32,
    /// Blur the input is assumed to have already, pixels. Default 0.5.
    pub assumed_blur_px: f32,
    /// Scales per octave `S` (`nOctaveLayers`), 1 to 64. Default 3.
    pub scales_per_octave: usize,
    /// Least `|D|` of a refined extremum, grey levels on `[0, 1]`, divided by `S`. Default
    /// 0.04.
    pub contrast_threshold: f32,
    /// Edge rejection ratio `r` of principal curvatures. Default 10.
    pub edge_ratio: f32,
    /// Keep at most this many octaves (0: OpenCV's `round(log2(min(w, h)) - 2)`, plus one when
    /// upsampling). Default 0.
    pub max_octaves: usize,
    /// Keep only the strongest keypoints by `response` (0: all; OpenCV's `nfeatures`).
    /// Default 0.
    pub max_keypoints: usize,
    /// Extrema closer than this to an octave's edge are ignored, octave pixels. Default 5
    /// (`SIFT_IMG_BORDER`).
    pub border_px: usize,
}

impl Default for SiftOptions {
    fn default() -> Self {
        Self {
            upsample: true,
            sigma0_px: 1.6,
            assumed_blur_px: 0.5,
            scales_per_octave: 3,
            contrast_threshold: 0.04,
            edge_ratio: 10.0,
            max_octaves: 0,
            max_keypoints: 0,
            border_px: 5,
        }
    }
}

/// A keypoint with its descriptor.
#[derive(Clone, Debug, PartialEq)]
pub struct SiftFeature {
    /// The keypoint (always oriented: `angle_rad` is `Some`).
    pub keypoint: Keypoint,
    /// 4x4 spatial cells (row-major in the keypoint's rotated frame, rows along the direction
    /// `angle + 90 degrees`) x 8 orientation bins (45 degrees each, relative to the keypoint
    /// angle): non-negative, unit L2 norm (all zeros only for a gradient-free patch).
    pub descriptor: [f32; SIFT_DESCRIPTOR_LEN],
}

impl SiftOptions {
    /// The scale-space part of the options.
    pub fn scale_space(&self) -> ScaleSpaceOptions {
        ScaleSpaceOptions {
            upsample: self.upsample,
            sigma0_px: self.sigma0_px,
            assumed_blur_px: self.assumed_blur_px,
            scales_per_octave: self.scales_per_octave,
            max_octaves: self.max_octaves,
        }
    }

    fn is_valid(&self) -> bool {
        self.contrast_threshold.is_finite() && self.edge_ratio.is_finite() && self.edge_ratio > 0.0
    }
}

/// Detects SIFT keypoints without descriptors, in scan order (octave, layer, row, column), or
/// the `max_keypoints` strongest. Empty for an empty image or invalid options (non-finite or
/// non-positive sigmas or edge ratio, `scales_per_octave` outside 1 to 64).
pub fn sift_keypoints(image: &GrayImage, options: &SiftOptions) -> Vec<Keypoint> {
    if !options.is_valid() {
        return Vec::new();
    }
    detect(&gaussian_octaves(image, &options.scale_space()), options)
}

/// Detects SIFT keypoints (as [`sift_keypoints`]) and computes their descriptors
/// ([`sift_descriptor`]).
pub fn sift(image: &GrayImage, options: &SiftOptions) -> Vec<SiftFeature> {
    if !options.is_valid() {
        return Vec::new();
    }
    let octaves = gaussian_octaves(image, &options.scale_space());
    let Some(first) = octaves.first().map(|o| o.index) else {
        return Vec::new();
    };
    detect(&octaves, options)
        .into_par_iter()
        .map(|keypoint| {
            let descriptor = sift_descriptor(&octaves[(keypoint.octave - first) as usize], &keypoint);
            SiftFeature { keypoint, descriptor }
        })
        .collect()
}

/// Finds, refines and orients the keypoints of every octave.
fn detect(octaves: &[Octave], options: &SiftOptions) -> Vec<Keypoint> {
    let s = options.scales_per_octave;
    let prefilter = 0.5 * options.contrast_threshold / s as f32;
    let border = options.border_px.max(1);
    let mut keypoints = Vec::new();
    for octave in octaves {
        let (w, h) = (octave.dog[0].width, octave.dog[0].height);
        if w <= 2 * border || h <= 2 * border {
            continue;
        }
        let rows: Vec<(usize, usize)> = (1..=s)
            .flat_map(|l| (border..h - border).map(move |r| (l, r)))
            .collect();
        let found: Vec<Keypoint> = rows
            .par_iter()
            .flat_map_iter(|&(layer, r)| {
                let mut out = Vec::new();
                for c in border..w - border {
                    if is_extremum(&octave.dog, layer, r, c, prefilter)
                        && let Some(e) = refine(&octave.dog, layer, r, c, options)
                    {
                        orient(octave, &e, options, &mut out);
                    }
                }
                out
            })
            .collect();
        keypoints.extend(found);
    }
    // Neighbouring candidates (the extremum test is not strict; refinement moves) can converge
    // to the same keypoint: drop exact repeats, keeping the first (OpenCV's
    // `removeDuplicatedSorted`).
    let mut seen = std::collections::HashSet::with_capacity(keypoints.len());
    keypoints.retain(|k| {
        let p = k.position_px;
        seen.insert([p.x, p.y, k.sigma_px, k.angle_or_upright()].map(f32::to_bits))
    });
    if options.max_keypoints > 0 && keypoints.len() > options.max_keypoints {
        keypoints.sort_by(|a, b| b.response.total_cmp(&a.response));
        keypoints.truncate(options.max_keypoints);
    }
    keypoints
}

/// OpenCV's test: `|v| > prefilter` and `v` at least (positive) or at most (negative) each of
/// its 26 neighbours.
#[inline]
fn is_extremum(dog: &[GrayImage], layer: usize, r: usize, c: usize, prefilter: f32) -> bool {
    let w = dog[layer].width;
    let v = dog[layer].data[r * w + c];
    if v.is_nan() || v.abs() <= prefilter {
        return false;
    }
    for img in &dog[layer - 1..=layer + 1] {
        for row in r - 1..=r + 1 {
            let line = &img.data[row * w + c - 1..row * w + c + 2];
            if v > 0.0 {
                if line.iter().any(|&n| n > v) {
                    return false;
                }
            } else if line.iter().any(|&n| n < v) {
                return false;
            }
        }
    }
    true
}

/// A refined extremum in octave coordinates.
struct Extremum {
    layer: usize,
    r: usize,
    c: usize,
    /// Sub-pixel offsets (x, y) and sub-layer offset, each in `(-0.5, 0.5)`.
    xc: f32,
    xr: f32,
    xi: f32,
    contrast: f32,
}

/// Gradient and Hessian of the DoG at `(layer, r, c)` by central differences: `([dx, dy, ds],
/// [[dxx, dxy, dxs], [dxy, dyy, dys], [dxs, dys, dss]])`.
fn derivatives(dog: &[GrayImage], layer: usize, r: usize, c: usize) -> ([f32; 3], [[f32; 3]; 3]) {
    let w = dog[layer].width;
    let at = |l: usize, rr: usize, cc: usize| dog[l].data[rr * w + cc];
    let (p, n) = (layer - 1, layer + 1);
    let v2 = 2.0 * at(layer, r, c);
    let g = [
        0.5 * (at(layer, r, c + 1) - at(layer, r, c - 1)),
        0.5 * (at(layer, r + 1, c) - at(layer, r - 1, c)),
        0.5 * (at(n, r, c) - at(p, r, c)),
    ];
    let dxx = at(layer, r, c + 1) + at(layer, r, c - 1) - v2;
    let dyy = at(layer, r + 1, c) + at(layer, r - 1, c) - v2;
    let dss = at(n, r, c) + at(p, r, c) - v2;
    let dxy =
        0.25 * (at(layer, r + 1, c + 1) - at(layer, r + 1, c - 1) - at(layer, r - 1, c + 1) + at(layer, r - 1, c - 1));
    let dxs = 0.25 * (at(n, r, c + 1) - at(n, r, c - 1) - at(p, r, c + 1) + at(p, r, c - 1));
    let dys = 0.25 * (at(n, r + 1, c) - at(n, r - 1, c) - at(p, r + 1, c) + at(p, r - 1, c));
    (g, [[dxx, dxy, dxs], [dxy, dyy, dys], [dxs, dys, dss]])
}

/// Solves `m x = b` by Cramer's rule; `None` when `m` is (numerically) singular.
fn solve3(m: &[[f32; 3]; 3], b: &[f32; 3]) -> Option<[f32; 3]> {
    let m = m.map(|row| row.map(f64::from));
    let b = b.map(f64::from);
    let det3 = |a: &[[f64; 3]; 3]| {
        a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
            + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0])
    };
    let det = det3(&m);
    let scale = m.iter().flatten().fold(0.0f64, |acc, v| acc.max(v.abs()));
    if det.is_nan() || det.abs() <= 1e-12 * scale.powi(3) {
        return None;
    }
    let mut x = [0.0f32; 3];
    for (col, xc) in x.iter_mut().enumerate() {
        let mut a = m;
        for row in 0..3 {
            a[row][col] = b[row];
        }
        *xc = (det3(&a) / det) as f32;
    }
    Some(x)
}

/// Lowe's section 4 (OpenCV's `adjustLocalExtrema`): move to the quadratic's vertex until the
/// offset is below half a sample in every coordinate, then test contrast and edges.
fn refine(dog: &[GrayImage], layer: usize, r: usize, c: usize, options: &SiftOptions) -> Option<Extremum> {
    let s = options.scales_per_octave;
    let (w, h) = (dog[0].width as isize, dog[0].height as isize);
    let border = options.border_px.max(1) as isize;
    let (mut layer, mut r, mut c) = (layer as isize, r as isize, c as isize);
    let mut converged = None;
    for _ in 0..MAX_INTERP_STEPS {
        let (g, hess) = derivatives(dog, layer as usize, r as usize, c as usize);
        let x = solve3(&hess, &g).unwrap_or([0.0; 3]);
        let (xc, xr, xi) = (-x[0], -x[1], -x[2]);
        if !(xc.is_finite() && xr.is_finite() && xi.is_finite()) {
            return None;
        }
        if xc.abs() < 0.5 && xr.abs() < 0.5 && xi.abs() < 0.5 {
            converged = Some((xc, xr, xi, g, hess));
            break;
        }
        if xc.abs().max(xr.abs()).max(xi.abs()) > (w + h) as f32 {
            return None;
        }
        c += xc.round() as isize;
        r += xr.round() as isize;
        layer += xi.round() as isize;
        if layer < 1 || layer > s as isize || c < border || c >= w - border || r < border || r >= h - border {
            return None;
        }
    }
    let (xc, xr, xi, g, hess) = converged?;
    let value = dog[layer as usize].data[(r * w + c) as usize];
    let contrast = value + 0.5 * (g[0] * xc + g[1] * xr + g[2] * xi);
    if contrast.is_nan() || contrast.abs() * (s as f32) < options.contrast_threshold {
        return None;
    }
    let (dxx, dyy, dxy) = (hess[0][0], hess[1][1], hess[0][1]);
    let (tr, det) = (dxx + dyy, dxx * dyy - dxy * dxy);
    let ratio = options.edge_ratio;
    if !(det > 0.0 && tr * tr * ratio < (ratio + 1.0).powi(2) * det) {
        return None;
    }
    Some(Extremum {
        layer: layer as usize,
        r: r as usize,
        c: c as usize,
        xc,
        xr,
        xi,
        contrast,
    })
}

/// Pushes one keypoint per orientation peak (Lowe's section 5) of the refined extremum `e`.
fn orient(octave: &Octave, e: &Extremum, options: &SiftOptions, out: &mut Vec<Keypoint>) {
    let s = options.scales_per_octave as f32;
    let sigma_octave = options.sigma0_px * 2f32.powf((e.layer as f32 + e.xi) / s);
    let img = &octave.gauss[e.layer];
    let (px, py) = (e.c as f32 + e.xc, e.r as f32 + e.xr);
    let weight_sigma = ORI_SIGMA_FACTOR * sigma_octave;
    let radius = (3.0 * weight_sigma).round() as isize;
    let mut hist = [0.0f32; ORI_BINS];
    let inv_2s2 = -1.0 / (2.0 * weight_sigma * weight_sigma);
    let (w, h) = (img.width as isize, img.height as isize);
    let (cx, cy) = (e.c as isize, e.r as isize);
    let wx: Vec<f32> = (-radius..=radius)
        .map(|j| ((cx + j) as f32 - px).powi(2) * inv_2s2)
        .map(f32::exp)
        .collect();
    let bins_per_rad = ORI_BINS as f32 / std::f32::consts::TAU;
    for i in -radius..=radius {
        let y = cy + i;
        if y <= 0 || y >= h - 1 {
            continue;
        }
        let wy = ((y as f32 - py).powi(2) * inv_2s2).exp();
        let (up, row, down) = (img.row(y as usize - 1), img.row(y as usize), img.row(y as usize + 1));
        for (j, &wxj) in (-radius..=radius).zip(&wx) {
            let x = cx + j;
            if x <= 0 || x >= w - 1 {
                continue;
            }
            let x = x as usize;
            let (dx, dy) = (row[x + 1] - row[x - 1], down[x] - up[x]);
            // Nearest bin: the angle is within half a turn, so + ORI_BINS + 0.5 is positive
            // and truncation rounds.
            let bin = (fast_atan2(dy, dx) * bins_per_rad + ORI_BINS as f32 + 0.5) as i32 as usize % ORI_BINS;
            hist[bin] += wxj * wy * (dx * dx + dy * dy).sqrt();
        }
    }
    // Circular [1 4 6 4 1] / 16 smoothing.
    let n = ORI_BINS;
    let smooth: [f32; ORI_BINS] = std::array::from_fn(|i| {
        let at = |d: isize| hist[(i as isize + d).rem_euclid(n as isize) as usize];
        (at(-2) + at(2)) / 16.0 + (at(-1) + at(1)) * 4.0 / 16.0 + at(0) * 6.0 / 16.0
    });
    let max = smooth.iter().copied().fold(0.0f32, f32::max);
    if max <= 0.0 {
        return;
    }
    let scale = octave.to_image_scale();
    for j in 0..n {
        let (l, c, r) = (smooth[(j + n - 1) % n], smooth[j], smooth[(j + 1) % n]);
        if c > l && c > r && c >= ORI_PEAK_RATIO * max {
            let bin = j as f32 + 0.5 * (l - r) / (l - 2.0 * c + r);
            let mut angle = bin / bins_per_rad;
            if angle > std::f32::consts::PI {
                angle -= std::f32::consts::TAU;
            }
            out.push(Keypoint {
                position_px: Vec2::new(px * scale, py * scale),
                sigma_px: sigma_octave * scale,
                angle_rad: Some(angle),
                response: e.contrast.abs(),
                octave: octave.index,
                layer: e.layer,
            });
        }
    }
}

#[cfg(test)]
#[path = "sift_tests.rs"]
mod tests;
