//! Corner detection from the second-moment matrix: Harris & Stephens ("A Combined Corner and
//! Edge Detector", Alvey Vision Conference 1988) and Shi & Tomasi ("Good Features to Track",
//! CVPR 1994), the steps of the course notes (definition 3.6 and section 4):
//!
//! 1. **Derivatives**: derivative-of-Gaussian at `sigma_derivative_px`
//!    ([`gaussian_gradient`]: a Gaussian pre-blur and a derivative in one separable kernel,
//!    exact on ramps, grey levels per pixel; not OpenCV's Sobel, whose gain 8 would scale `M`).
//! 2. **Second-moment matrix** `M = sum_w [Ix^2, IxIy; IxIy, Iy^2]`, the window a normalised
//!    Gaussian of `sigma_window_px` (sum 1, so `M` is a weighted mean in (grey/px)^2, whatever
//!    the window size), applied separably to the three products ([`structure_tensor`]).
//! 3. **Response**: Harris `R = det M - k (trace M)^2` or Shi–Tomasi `R = lambda_min(M)`.
//! 4. **Threshold** `R > max(quality_level * max R, min_response)` (OpenCV
//!    `goodFeaturesToTrack`'s `qualityLevel`).
//! 5. **Non-maximum suppression** in a `(2 r + 1)^2` window, then greedy strongest-first
//!    `min_distance_px` and `max_corners` (as `goodFeaturesToTrack`).
//! 6. **Sub-pixel refinement**: a least-squares 2D quadratic on the 3x3 response around the
//!    maximum, or OpenCV `cornerSubPix`'s gradient-orthogonality iteration on the image (see
//!    [`SubPixel`] for their accuracy).
//!
//! [`eigenvalue_maps`] and [`classify`] give the course notes' flat / edge / corner reading of
//! the eigenvalues (section 4). Positions are camsim pixel coordinates: pixel centres at
//! integers, x right, y down.
//!
//! **Borders**: derivatives read outside through the options' [`Border`] (reflect-101 by
//! default); the window reads the derivative products through the same mode (a constant border
//! has zero gradient, so its products are 0). No corner is reported on the outermost one-pixel
//! frame (as OpenCV).

use glam::Vec2;

use rayon::prelude::*;

use super::filter::{gaussian_kernel, gaussian_radius};
use super::gray::{Border, GrayImage};
use super::keypoint::Keypoint;
use crate::vision::canny::gaussian_gradient;
use crate::vision::corner_subpix::{CornerSubPixOptions, corner_subpix};

/// Which corner score to compute from `M`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CornerScore {
    /// Harris & Stephens: `det M - k trace(M)^2`, in (grey/px)^4. `k = 0.04` is OpenCV's and
    /// the usual value (0.04 to 0.06); `R > 0` exactly where the eigenvalue ratio is below
    /// `((1 - 2k) + sqrt(1 - 4k)) / (2k)` (23 for `k = 0.04`).
    Harris {
        /// The trace weight.
        k: f32,
    },
    /// Shi & Tomasi: the smaller eigenvalue of `M`, in (grey/px)^2.
    ShiTomasi,
}

/// How corner positions are refined below the pixel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SubPixel {
    /// Integer positions of the response maxima.
    None,
    /// The stationary point of a least-squares 2D quadratic fitted to the 3x3 response around
    /// the maximum ([`refine_quadratic`]): cheap, but it finds the response peak, not the
    /// vertex. At the default scales the peak of an L-corner lies ~1.6 px inside the vertex
    /// (Harris's localisation bias, measured on an anti-aliased square); an X-corner's peak is
    /// on the vertex by symmetry but flat-topped, found to 0.15 px mean, 0.31 px worst.
    Quadratic,
    /// OpenCV `cornerSubPix` ([`corner_subpix`]): the point the window's image gradients are
    /// orthogonal to the vectors from, i.e. the intersection of the edges through the corner, up
    /// to the mixed gradients at the tip and the staircase of sharp slanted edges. Measured on
    /// anti-aliased renderings: 0.29 px worst on the L-corners of a square rotated 20 degrees,
    /// 0.03 px mean / 0.05 px worst on checkerboard X-corners.
    GradientOrthogonal(CornerSubPixOptions),
}

/// Options of [`detect_keypoints`] and the response functions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HarrisOptions {
    /// Derivative scale, pixels. Default `1.0`: enough smoothing that the anti-aliased steps of
    /// rendered edges (and sensor noise) do not make spurious second-moment structure.
    pub sigma_derivative_px: f32,
    /// Gaussian window (integration scale), pixels. Default `1.5`: the usual integration to
    /// derivative ratio `sigma_w = sigma_d / 0.7` (Mikolajczyk & Schmid's Harris-Laplace), a
    /// window of about 9 px, similar in extent to OpenCV's `blockSize = 3` plus its Sobel, and
    /// small enough that corners 5 px apart stay separate.
    pub sigma_window_px: f32,
    /// The score. Default Harris with `k = 0.04` (OpenCV).
    pub score: CornerScore,
    /// Corners need `R > quality_level * max R` (OpenCV `qualityLevel`, default `0.01`).
    pub quality_level: f32,
    /// And `R > min_response` (absolute, in the score's units). Default `0`: positive response
    /// only, so a flat image, whose gradient is exactly zero, has no corners.
    pub min_response: f32,
    /// Non-maximum suppression window radius, pixels: a corner is the maximum of its
    /// `(2 r + 1)^2` neighbourhood. Default `1` (OpenCV's 3x3 dilation).
    pub nms_radius_px: usize,
    /// Corners closer than this to a stronger one are dropped, pixels, greedily from the
    /// strongest (OpenCV `minDistance`). Default `5.0`, about the window's `3 sigma_w` radius:
    /// closer maxima share most of their window.
    pub min_distance_px: f32,
    /// Keep at most this many corners, strongest first (OpenCV `maxCorners`); `None`: all.
    pub max_corners: Option<usize>,
    /// Sub-pixel refinement. Default [`SubPixel::GradientOrthogonal`] with
    /// [`CornerSubPixOptions::default`] (OpenCV's sample values), the accurate choice for corners.
    pub subpixel: SubPixel,
    /// What the filters read outside the image. Default reflect-101.
    pub border: Border,
}

impl Default for HarrisOptions {
    fn default() -> Self {
        Self {
            sigma_derivative_px: 1.0,
            sigma_window_px: 1.5,
            score: CornerScore::Harris { k: 0.04 },
            quality_level: 0.01,
            min_response: 0.0,
            nms_radius_px: 1,
            min_distance_px: 5.0,
            max_corners: None,
            subpixel: SubPixel::GradientOrthogonal(CornerSubPixOptions::default()),
            border: Border::Reflect101,
        }
    }
}

/// The three distinct entries of the windowed second-moment matrix per pixel, (grey/px)^2.
#[derive(Clone, Debug, PartialEq)]
pub struct StructureTensor {
    /// `sum_w Ix^2`.
    pub xx: GrayImage,
    /// `sum_w Ix Iy`.
    pub xy: GrayImage,
    /// `sum_w Iy^2`.
    pub yy: GrayImage,
}

/// The course notes' reading of the eigenvalues of `M` (section 4).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PixelClass {
    /// Both eigenvalues small: `E(u, v)` almost constant.
    Flat,
    /// One large, one much smaller: no change along the edge.
    Edge,
    /// Both large and comparable: change in all directions.
    Corner,
}

/// Thresholds of [`classify`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClassifyThresholds {
    /// An eigenvalue is "large" at or above this, (grey/px)^2. Default `1e-4`: at the default
    /// scales a straight step of contrast `h` through the window centre gives
    /// `lambda_max = h^2 / (2 sqrt(pi) sigma_d) / sqrt(2 pi (sigma_w^2 + sigma_d^2 / 2)) = 0.068 h^2`,
    /// so edges of contrast 0.04 (10 grey levels of 255) and more are not flat.
    pub min_eigenvalue: f32,
    /// "Much larger": `lambda_max / lambda_min` above this makes an edge. Default `10` (Harris
    /// with `k = 0.04` is positive up to a ratio of 23).
    pub max_ratio: f32,
}

impl Default for ClassifyThresholds {
    fn default() -> Self {
        Self {
            min_eigenvalue: 1e-4,
            max_ratio: 10.0,
        }
    }
}

/// Classifies by the eigenvalues `l1`, `l2` of `M` (either order): flat if the larger is below
/// `min_eigenvalue`; an edge if the smaller is below it or the ratio exceeds `max_ratio`; else a
/// corner. NaN input reads as flat.
pub fn classify(l1: f32, l2: f32, thresholds: &ClassifyThresholds) -> PixelClass {
    let (big, small) = if l1 >= l2 { (l1, l2) } else { (l2, l1) };
    let t = thresholds.min_eigenvalue;
    if l1.is_nan() || l2.is_nan() || t.is_nan() || big < t {
        PixelClass::Flat
    } else if small < t || big > thresholds.max_ratio * small {
        PixelClass::Edge
    } else {
        PixelClass::Corner
    }
}

/// The windowed second-moment matrix of `image` (module steps 1 and 2), each entry in
/// (grey/px)^2. `sigma_window_px <= 0` or non-finite: no window (the pointwise products).
pub fn structure_tensor(
    image: &GrayImage,
    sigma_derivative_px: f32,
    sigma_window_px: f32,
    border: Border,
) -> StructureTensor {
    let (w, h) = (image.width, image.height);
    let new = || GrayImage::new(w, h);
    let mut t = StructureTensor {
        xx: new(),
        xy: new(),
        yy: new(),
    };
    let (sd, sw) = (sigma_derivative_px, sigma_window_px);
    let rows =
        t.xx.data
            .par_chunks_mut(w.max(1))
            .zip(t.xy.data.par_chunks_mut(w.max(1)));
    let rows = rows.zip(t.yy.data.par_chunks_mut(w.max(1)));
    tensor_rows(image, sd, sw, border, rows, |xx, xy, yy, ((oxx, oxy), oyy)| {
        oxx.copy_from_slice(xx);
        oxy.copy_from_slice(xy);
        oyy.copy_from_slice(yy);
    });
    t
}

/// The eigenvalues `(lambda_max, lambda_min)` of `M` per pixel, (grey/px)^2, in closed form
/// (`lambda_min` clamped at 0: `M` is positive semi-definite up to rounding).
pub fn eigenvalue_maps(image: &GrayImage, options: &HarrisOptions) -> (GrayImage, GrayImage) {
    let (w, h) = (image.width, image.height);
    let (mut big, mut small) = (GrayImage::new(w, h), GrayImage::new(w, h));
    let (sd, sw) = (options.sigma_derivative_px, options.sigma_window_px);
    let rows = big
        .data
        .par_chunks_mut(w.max(1))
        .zip(small.data.par_chunks_mut(w.max(1)));
    tensor_rows(image, sd, sw, options.border, rows, |xx, xy, yy, (ob, os)| {
        for x in 0..xx.len() {
            (ob[x], os[x]) = eigenvalues(xx[x], xy[x], yy[x]);
        }
    });
    (big, small)
}

/// The corner response map `R` of the options' score (module step 3), per pixel.
pub fn corner_response(image: &GrayImage, options: &HarrisOptions) -> GrayImage {
    let mut out = GrayImage::new(image.width, image.height);
    let (sd, sw, score) = (options.sigma_derivative_px, options.sigma_window_px, options.score);
    let rows = out.data.par_chunks_mut(image.width.max(1));
    tensor_rows(image, sd, sw, options.border, rows, |xx, xy, yy, o| {
        for x in 0..xx.len() {
            let (a, b, c) = (xx[x], xy[x], yy[x]);
            o[x] = match score {
                CornerScore::Harris { k } => a * c - b * b - k * (a + c) * (a + c),
                CornerScore::ShiTomasi => eigenvalues(a, b, c).1,
            };
        }
    });
    out
}

/// Detects corners (module steps 1 to 6), strongest first, as single-scale keypoints: the
/// position, `sigma_px` = the window (integration) sigma, no orientation, and the score at the
/// integer maximum as the response. Empty for an empty or flat image, for NaN options, or when
/// no response is positive; NaN pixels never become corners.
pub fn detect_keypoints(image: &GrayImage, options: &HarrisOptions) -> Vec<Keypoint> {
    let (w, h) = (image.width, image.height);
    if w < 3 || h < 3 {
        return Vec::new();
    }
    let response = corner_response(image, options);
    let max = response.data.par_iter().copied().reduce(|| f32::NEG_INFINITY, f32::max);
    let threshold = (options.quality_level * max).max(options.min_response);
    if max.is_nan() || max <= 0.0 || threshold.is_nan() {
        return Vec::new();
    }
    // Candidates: above the threshold and the maximum of their window (ties broken towards the
    // first in raster order, so a plateau gives one candidate).
    let r = options.nms_radius_px.min(w.max(h)) as isize;
    let mut candidates: Vec<(f32, usize)> = (1..h - 1)
        .into_par_iter()
        .flat_map_iter(|y| {
            let response = &response;
            (1..w - 1).filter_map(move |x| {
                let v = response.get(x, y);
                if v.is_nan() || v <= threshold {
                    return None;
                }
                for dy in -r..=r {
                    let ny = y as isize + dy;
                    if ny < 0 || ny >= h as isize {
                        continue;
                    }
                    for dx in -r..=r {
                        let nx = x as isize + dx;
                        if nx < 0 || nx >= w as isize || (dx == 0 && dy == 0) {
                            continue;
                        }
                        let n = response.get(nx as usize, ny as usize);
                        let earlier = (dy, dx) < (0, 0);
                        if n > v || (earlier && n == v) {
                            return None;
                        }
                    }
                }
                Some((v, y * w + x))
            })
        })
        .collect();
    candidates.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    let kept = enforce_min_distance(
        &candidates,
        w,
        h,
        options.min_distance_px,
        options.max_corners.unwrap_or(usize::MAX),
    );
    kept.par_iter()
        .map(|&(response_value, i)| {
            let (x, y) = (i % w, i / w);
            let integer = Vec2::new(x as f32, y as f32);
            let position = match options.subpixel {
                SubPixel::None => integer,
                SubPixel::Quadratic => refine_quadratic(&response, x, y),
                SubPixel::GradientOrthogonal(o) => corner_subpix(image, integer, &o),
            };
            Keypoint::at(position, options.sigma_window_px, response_value)
        })
        .collect()
}

/// The stationary point of the least-squares quadratic `a + b x + c y + d x^2 + e x y + f y^2`
/// fitted to the 3x3 neighbourhood of `(x, y)` in `response`, as a position in pixels. Returns
/// `(x, y)` itself where the neighbourhood leaves the image or the fit has no maximum (not
/// negative definite, or NaN); the offset is clamped to one pixel.
pub fn refine_quadratic(response: &GrayImage, x: usize, y: usize) -> Vec2 {
    let integer = Vec2::new(x as f32, y as f32);
    if x == 0 || y == 0 || x + 1 >= response.width || y + 1 >= response.height {
        return integer;
    }
    let f = |dx: isize, dy: isize| response.get((x as isize + dx) as usize, (y as isize + dy) as usize) as f64;
    let column = |dx| f(dx, -1) + f(dx, 0) + f(dx, 1);
    let row = |dy| f(-1, dy) + f(0, dy) + f(1, dy);
    let b = (column(1) - column(-1)) / 6.0;
    let c = (row(1) - row(-1)) / 6.0;
    let d = (column(1) + column(-1) - 2.0 * column(0)) / 6.0;
    let fy = (row(1) + row(-1) - 2.0 * row(0)) / 6.0;
    let e = (f(1, 1) - f(1, -1) - f(-1, 1) + f(-1, -1)) / 4.0;
    // Gradient zero: [2d e; e 2f] (dx, dy) = -(b, c).
    let det = 4.0 * d * fy - e * e;
    if !(d < 0.0 && det > 0.0) {
        return integer;
    }
    let ox = (-b * 2.0 * fy + c * e) / det;
    let oy = (-c * 2.0 * d + b * e) / det;
    Vec2::new(
        x as f32 + ox.clamp(-1.0, 1.0) as f32,
        y as f32 + oy.clamp(-1.0, 1.0) as f32,
    )
}

/// `(lambda_max, lambda_min)` of `[[a, b], [b, c]]`, `lambda_min` clamped at 0.
#[inline]
fn eigenvalues(a: f32, b: f32, c: f32) -> (f32, f32) {
    let mean = 0.5 * (a + c);
    let root = (0.25 * (a - c) * (a - c) + b * b).sqrt();
    (mean + root, (mean - root).max(0.0))
}

/// Greedy strongest-first minimum distance (candidates sorted strongest first, as raster
/// indices), through a grid of `min_distance`-sized cells: `O(n)` checks.
fn enforce_min_distance(
    candidates: &[(f32, usize)],
    w: usize,
    h: usize,
    min_distance: f32,
    max_corners: usize,
) -> Vec<(f32, usize)> {
    let mut kept = Vec::new();
    if min_distance.is_nan() || min_distance <= 1.0 {
        // Distinct pixels are at least 1 apart: nothing to drop.
        kept.extend(candidates.iter().take(max_corners));
        return kept;
    }
    let cell = min_distance.min(w.max(h) as f32) as f64;
    let (gw, gh) = (
        (w as f64 / cell).ceil() as usize + 1,
        (h as f64 / cell).ceil() as usize + 1,
    );
    let mut grid: Vec<Vec<(usize, usize)>> = vec![Vec::new(); gw * gh];
    let d2 = (min_distance as f64) * (min_distance as f64);
    for &(v, i) in candidates {
        if kept.len() >= max_corners {
            break;
        }
        let (x, y) = (i % w, i / w);
        let (cx, cy) = ((x as f64 / cell) as usize, (y as f64 / cell) as usize);
        let near = (cy.saturating_sub(1)..(cy + 2).min(gh)).any(|gy| {
            (cx.saturating_sub(1)..(cx + 2).min(gw)).any(|gx| {
                grid[gy * gw + gx].iter().any(|&(ox, oy)| {
                    let (dx, dy) = (ox as f64 - x as f64, oy as f64 - y as f64);
                    dx * dx + dy * dy < d2
                })
            })
        });
        if !near {
            grid[cy * gw + cx].push((x, y));
            kept.push((v, i));
        }
    }
    kept
}

/// Streams the windowed tensor of `image` row by row: for each output row calls
/// `f(xx, xy, yy, out)` with the row's three entries and the matching item of `rows` (image row
/// chunks). The window is separable: a vertical pass over the squared-gradient rows, then a
/// horizontal pass on border-padded rows, in per-worker buffers (no image-sized intermediates).
fn tensor_rows<O: Send>(
    image: &GrayImage,
    sigma_derivative_px: f32,
    sigma_window_px: f32,
    border: Border,
    rows: impl IndexedParallelIterator<Item = O>,
    f: impl Fn(&[f32], &[f32], &[f32], O) + Sync,
) {
    let (gx, gy) = gaussian_gradient(image, sigma_derivative_px, border);
    let (w, h) = (gx.width, gx.height);
    if w == 0 || h == 0 {
        return;
    }
    let sigma = if sigma_window_px.is_finite() {
        sigma_window_px.min(w.max(h) as f32)
    } else {
        0.0
    };
    let half: Vec<f32> = if sigma > 0.0 {
        let r = gaussian_radius(sigma);
        gaussian_kernel(sigma, r)[r..].to_vec()
    } else {
        vec![1.0]
    };
    let r = half.len() - 1;
    let pw = w + 2 * r;
    // Padded column sources (None: a constant border, whose products are 0).
    let source: Vec<Option<usize>> = (0..pw).map(|i| border.index(i as isize - r as isize, w)).collect();
    rows.enumerate().for_each_init(
        || vec![0.0f32; 6 * pw],
        |buf, (y, out)| {
            let (vertical, horizontal) = buf.split_at_mut(3 * pw);
            let (vxx, rest) = vertical.split_at_mut(pw);
            let (vxy, vyy) = rest.split_at_mut(pw);
            // Vertical pass into the interior of the padded rows.
            let (ixx, ixy, iyy) = (&mut vxx[r..r + w], &mut vxy[r..r + w], &mut vyy[r..r + w]);
            ixx.fill(0.0);
            ixy.fill(0.0);
            iyy.fill(0.0);
            for k in -(r as isize)..=r as isize {
                let Some(sy) = border.index(y as isize + k, h) else {
                    continue;
                };
                let g = half[k.unsigned_abs()];
                let (ax, ay) = (gx.row(sy), gy.row(sy));
                for x in 0..w {
                    let (dx, dy) = (ax[x], ay[x]);
                    ixx[x] += g * dx * dx;
                    ixy[x] += g * dx * dy;
                    iyy[x] += g * dy * dy;
                }
            }
            // Pad by the border mode (the vertical pass commutes with column reflection).
            for (p, s) in source.iter().enumerate() {
                if p >= r && p < r + w {
                    continue;
                }
                for v in [&mut *vxx, &mut *vxy, &mut *vyy] {
                    v[p] = s.map_or(0.0, |s| v[r + s]);
                }
            }
            // Horizontal pass.
            let (hxx, rest) = horizontal.split_at_mut(pw);
            let (hxy, hyy) = rest.split_at_mut(pw);
            for (src, dst) in [(&*vxx, &mut *hxx), (&*vxy, &mut *hxy), (&*vyy, &mut *hyy)] {
                let dst = &mut dst[..w];
                dst.iter_mut().zip(&src[r..r + w]).for_each(|(d, s)| *d = half[0] * s);
                for (k, &g) in half.iter().enumerate().skip(1) {
                    let (a, b) = (&src[r + k..r + k + w], &src[r - k..r - k + w]);
                    dst.iter_mut()
                        .zip(a.iter().zip(b))
                        .for_each(|(d, (a, b))| *d += g * (a + b));
                }
            }
            f(&hxx[..w], &hxy[..w], &hyy[..w], out);
        },
    );
}

#[cfg(test)]
#[path = "harris_tests.rs"]
mod tests;
