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

use rayon::prelude::*;

use super::filter::{gaussian_kernel, gaussian_radius};
use super::gray::{Border, GrayImage};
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

/// Options of [`detect_corners`] and the response functions.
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

/// A detected corner.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Corner {
    /// Column, pixels (sub-pixel; pixel centres at integers).
    pub x: f32,
    /// Row, pixels, y down.
    pub y: f32,
    /// The score at the integer maximum, in the score's units.
    pub response: f32,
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

/// Detects corners (module steps 1 to 6), strongest first. Empty for an empty or flat image,
/// for NaN options, or when no response is positive; NaN pixels never become corners.
pub fn detect_corners(image: &GrayImage, options: &HarrisOptions) -> Vec<Corner> {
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
            let (fx, fy) = match options.subpixel {
                SubPixel::None => (x as f32, y as f32),
                SubPixel::Quadratic => refine_quadratic(&response, x, y),
                SubPixel::GradientOrthogonal(o) => corner_subpix(image, (x as f32, y as f32), &o),
            };
            Corner {
                x: fx,
                y: fy,
                response: response_value,
            }
        })
        .collect()
}

/// The stationary point of the least-squares quadratic `a + b x + c y + d x^2 + e x y + f y^2`
/// fitted to the 3x3 neighbourhood of `(x, y)` in `response`, as a position in pixels. Returns
/// `(x, y)` itself where the neighbourhood leaves the image or the fit has no maximum (not
/// negative definite, or NaN); the offset is clamped to one pixel.
pub fn refine_quadratic(response: &GrayImage, x: usize, y: usize) -> (f32, f32) {
    let integer = (x as f32, y as f32);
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
    (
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
mod tests {
    use super::*;
    use crate::vision::canny::tests::render;

    /// The default options with `f` applied.
    fn options(f: impl FnOnce(&mut HarrisOptions)) -> HarrisOptions {
        let mut o = HarrisOptions::default();
        f(&mut o);
        o
    }

    /// A square of side `side` centred at `(cx, cy)`, rotated by `theta`: the inside test and
    /// the four vertices.
    fn rotated_square(cx: f32, cy: f32, side: f32, theta: f32) -> (impl Fn(f32, f32) -> bool, Vec<(f32, f32)>) {
        let (s, c) = theta.sin_cos();
        let half = side / 2.0;
        let inside = move |x: f32, y: f32| {
            let (dx, dy) = (x - cx, y - cy);
            (dx * c + dy * s).abs() < half && (-dx * s + dy * c).abs() < half
        };
        let vertices = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
            .iter()
            .map(|&(u, v): &(f32, f32)| (cx + half * (u * c - v * s), cy + half * (u * s + v * c)))
            .collect();
        (inside, vertices)
    }

    /// A checkerboard of `cell`-pixel squares rotated by `theta` about `(ox, oy)`, filling the
    /// image, and its X-corners inside `[lo, hi]^2`.
    fn checkerboard(
        size: usize,
        cell: f32,
        ox: f32,
        oy: f32,
        theta: f32,
        lo: f32,
        hi: f32,
    ) -> (GrayImage, Vec<(f32, f32)>) {
        let (s, c) = theta.sin_cos();
        let img = render(size, size, 16, 0.2, 0.8, |x, y| {
            let (dx, dy) = (x - ox, y - oy);
            let (u, v) = (dx * c + dy * s, -dx * s + dy * c);
            ((u / cell).floor() + (v / cell).floor()) as i64 % 2 == 0
        });
        let mut truth = Vec::new();
        for a in -20..=20 {
            for b in -20..=20 {
                let (u, v) = (a as f32 * cell, b as f32 * cell);
                let (x, y) = (ox + u * c - v * s, oy + u * s + v * c);
                if x >= lo && x <= hi && y >= lo && y <= hi {
                    truth.push((x, y));
                }
            }
        }
        (img, truth)
    }

    fn nearest(points: &[(f32, f32)], x: f32, y: f32) -> f32 {
        points
            .iter()
            .map(|p| (p.0 - x).hypot(p.1 - y))
            .fold(f32::INFINITY, f32::min)
    }

    #[test]
    fn rotated_square_corners_are_found_within_half_a_pixel_and_nothing_else() {
        // Side 30 px, rotated 20 degrees, anti-aliased by 16 x 16 supersampling (coverage exact
        // to 1/256). cornerSubPix converges to the point the two edges' gradients are
        // orthogonal to, i.e. the edges' intersection, up to the mixed gradients at the tip and
        // the staircase of sharp rotated edges: measured at most 0.29 px, so 0.5 px holds with
        // margin. The Harris response peak itself lies ~1.6 px inside an L-corner at these
        // scales (Rohr's localisation bias), so the quadratic fit cannot meet 0.5 px: checked
        // below as the documented behaviour.
        let (inside, vertices) = rotated_square(32.3, 31.6, 30.0, 20f32.to_radians());
        let img = render(64, 64, 16, 0.2, 0.8, inside);
        for score in [CornerScore::Harris { k: 0.04 }, CornerScore::ShiTomasi] {
            let corners = detect_corners(&img, &options(|o| o.score = score));
            assert_eq!(corners.len(), 4, "{score:?}: {corners:?}");
            for v in &vertices {
                let d = corners
                    .iter()
                    .map(|c| (c.x - v.0).hypot(c.y - v.1))
                    .fold(f32::INFINITY, f32::min);
                assert!(d < 0.5, "{score:?}: vertex {v:?} missed by {d} px");
            }
            assert!(
                corners.windows(2).all(|p| p[0].response >= p[1].response),
                "strongest first"
            );
        }
        let peaks = detect_corners(&img, &options(|o| o.subpixel = SubPixel::Quadratic));
        assert_eq!(peaks.len(), 4);
        for v in &vertices {
            let p = peaks
                .iter()
                .min_by(|a, b| (a.x - v.0).hypot(a.y - v.1).total_cmp(&(b.x - v.0).hypot(b.y - v.1)))
                .unwrap();
            let (ox, oy) = (p.x - v.0, p.y - v.1);
            let (ix, iy) = (32.3 - v.0, 31.6 - v.1);
            let inward = (ox * ix + oy * iy) / ix.hypot(iy);
            assert!(
                (1.2..2.0).contains(&ox.hypot(oy)) && inward > 0.95 * ox.hypot(oy),
                "response peak offset ({ox}, {oy})"
            );
        }
    }

    #[test]
    fn response_is_invariant_to_a_brightness_offset() {
        // Derivatives cancel the offset; what remains is f32 rounding of the grey levels
        // (~1e-7 relative) through the kernels: far below 1e-4 of the peak response.
        let (inside, _) = rotated_square(30.2, 28.7, 24.0, 0.3);
        let img = render(60, 60, 4, 0.2, 0.6, inside);
        let brighter = img.map(|v| v + 0.25);
        for score in [CornerScore::Harris { k: 0.04 }, CornerScore::ShiTomasi] {
            let o = options(|o| o.score = score);
            let (a, b) = (corner_response(&img, &o), corner_response(&brighter, &o));
            let max = a.data.iter().copied().fold(0.0, f32::max);
            let worst = a
                .data
                .iter()
                .zip(&b.data)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f32::max);
            assert!(worst <= 1e-4 * max, "{score:?}: {worst} vs max {max}");
            let (ca, cb) = (detect_corners(&img, &o), detect_corners(&brighter, &o));
            assert_eq!(ca.len(), 4);
            assert_eq!(ca.len(), cb.len());
            for (p, q) in ca.iter().zip(&cb) {
                assert!((p.x - q.x).abs() < 1e-3 && (p.y - q.y).abs() < 1e-3, "{p:?} vs {q:?}");
            }
        }
    }

    #[test]
    fn response_is_exactly_covariant_under_an_integer_shift() {
        // Two crops of one canvas, offset by (5, 3): every output pixel is computed from the same
        // neighbour values in the same order, so away from the crop borders (8 px: gradient
        // radius 3 plus window radius 5) the responses are bit-identical.
        let (inside, _) = rotated_square(48.4, 47.3, 22.0, 0.5);
        let canvas = render(96, 96, 4, 0.3, 0.7, |x, y| {
            inside(x, y) || (x - 30.0).hypot(y - 62.0) < 6.5
        });
        let crop = |ox: usize, oy: usize| GrayImage::from_fn(64, 64, |x, y| canvas.get(x + ox, y + oy));
        let (dx, dy) = (5, 3);
        let (a, b) = (crop(10, 12), crop(10 + dx, 12 + dy));
        let o = HarrisOptions::default();
        let (ra, rb) = (corner_response(&a, &o), corner_response(&b, &o));
        for y in 8..64 - 8 - dy {
            for x in 8..64 - 8 - dx {
                assert_eq!(ra.get(x + dx, y + dy).to_bits(), rb.get(x, y).to_bits(), "({x}, {y})");
            }
        }
        let (ca, cb) = (detect_corners(&a, &o), detect_corners(&b, &o));
        assert!(ca.len() >= 4, "{ca:?}");
        assert_eq!(ca.len(), cb.len());
        for (p, q) in ca.iter().zip(&cb) {
            assert!(
                (p.x - dx as f32 - q.x).abs() < 1e-4 && (p.y - dy as f32 - q.y).abs() < 1e-4,
                "{p:?} vs {q:?}"
            );
            assert_eq!(p.response, q.response);
        }
    }

    #[test]
    fn response_is_covariant_under_a_rotation_by_90_degrees() {
        // J(u, v) = I(v, h - 1 - u) turns the image by 90 degrees; the derivative kernels and the
        // reflect-101 border are symmetric under it, so only the order of the separable passes
        // changes: rounding, 1e-5 of the peak. Corner positions map likewise (1e-3 px).
        let (inside, _) = rotated_square(27.6, 31.2, 20.0, 0.35);
        let img = render(56, 64, 4, 0.25, 0.75, inside);
        let (w, h) = (img.width, img.height);
        let turned = GrayImage::from_fn(h, w, |u, v| img.get(v, h - 1 - u));
        let o = HarrisOptions::default();
        let (r, rt) = (corner_response(&img, &o), corner_response(&turned, &o));
        let max = r.data.iter().copied().fold(0.0, f32::max);
        for v in 0..w {
            for u in 0..h {
                assert!((rt.get(u, v) - r.get(v, h - 1 - u)).abs() <= 1e-5 * max, "({u}, {v})");
            }
        }
        let (c, ct) = (detect_corners(&img, &o), detect_corners(&turned, &o));
        assert_eq!(c.len(), 4);
        assert_eq!(ct.len(), 4);
        for p in &c {
            let (u, v) = ((h - 1) as f32 - p.y, p.x);
            let d = ct
                .iter()
                .map(|q| (q.x - u).hypot(q.y - v))
                .fold(f32::INFINITY, f32::min);
            assert!(d < 1e-3, "{p:?}: {d} px");
        }
    }

    #[test]
    fn eigenvalues_classify_flat_edge_and_corner_pixels() {
        // An axis-aligned square [15.5, 45.5]^2 of contrast 0.6 on 0.2: its sides pass between
        // pixels 15 and 16 and between 45 and 46.
        let img = render(64, 64, 4, 0.2, 0.8, |x, y| x > 15.5 && x < 45.5 && y > 15.5 && y < 45.5);
        let o = HarrisOptions::default();
        let (big, small) = eigenvalue_maps(&img, &o);
        let t = ClassifyThresholds::default();
        let at = |x: usize, y: usize| classify(big.get(x, y), small.get(x, y), &t);
        assert_eq!(at(30, 30), PixelClass::Flat, "inside");
        assert_eq!(at(5, 58), PixelClass::Flat, "background");
        assert_eq!(at(16, 30), PixelClass::Edge, "left side");
        assert_eq!(at(30, 45), PixelClass::Edge, "bottom side");
        assert_eq!(at(16, 16), PixelClass::Corner, "vertex");
        assert_eq!(at(45, 45), PixelClass::Corner, "vertex");
        // The edge's large eigenvalue is the documented 0.068 h^2 for a step through the window
        // centre (here 0.5 px off it and pixel-sampled: within 10 %); the small one vanishes.
        let predicted = 0.068 * 0.6 * 0.6;
        let on_edge = big.get(16, 30).max(big.get(15, 30));
        assert!((on_edge / predicted - 1.0).abs() < 0.1, "{on_edge} vs {predicted}");
        assert!(small.get(16, 30) < 1e-6 * on_edge.max(1.0));
        // The tensor agrees with its eigenvalues: trace = l1 + l2.
        let tensor = structure_tensor(&img, o.sigma_derivative_px, o.sigma_window_px, o.border);
        for (x, y) in [(16, 16), (16, 30), (30, 30), (20, 17)] {
            let trace = tensor.xx.get(x, y) + tensor.yy.get(x, y);
            assert!((trace - big.get(x, y) - small.get(x, y)).abs() <= 1e-6 * trace.max(1e-6));
        }
    }

    #[test]
    fn classify_by_hand() {
        let t = ClassifyThresholds::default();
        assert_eq!(classify(0.0, 0.0, &t), PixelClass::Flat);
        assert_eq!(classify(5e-5, 5e-5, &t), PixelClass::Flat);
        assert_eq!(classify(1e-2, 1e-5, &t), PixelClass::Edge);
        assert_eq!(classify(1e-5, 1e-2, &t), PixelClass::Edge);
        assert_eq!(classify(2e-2, 1e-3, &t), PixelClass::Edge, "ratio 20 > 10");
        assert_eq!(classify(2e-3, 1e-3, &t), PixelClass::Corner);
        assert_eq!(classify(1e-3, 2e-3, &t), PixelClass::Corner);
        assert_eq!(classify(f32::NAN, 1.0, &t), PixelClass::Flat);
    }

    #[test]
    fn shi_tomasi_and_harris_find_the_same_checkerboard_corners() {
        // A 12 px checkerboard rotated 10 degrees filling 96 x 96. X-corners are point-symmetric,
        // so both scores peak on them and cornerSubPix is unbiased there (measured ~0.03 px;
        // 0.1 allowed). Compared inside [10, 86]^2, away from the mirrored border.
        let (img, truth) = checkerboard(96, 12.0, 47.3, 48.6, 10f32.to_radians(), 10.0, 86.0);
        let inner = |c: &&Corner| c.x >= 10.0 && c.x <= 86.0 && c.y >= 10.0 && c.y <= 86.0;
        let harris: Vec<Corner> = detect_corners(&img, &HarrisOptions::default())
            .iter()
            .filter(inner)
            .copied()
            .collect();
        let shi_options = options(|o| o.score = CornerScore::ShiTomasi);
        let shi: Vec<Corner> = detect_corners(&img, &shi_options)
            .iter()
            .filter(inner)
            .copied()
            .collect();
        assert_eq!(
            harris.len(),
            truth.len(),
            "Harris found {} of {}",
            harris.len(),
            truth.len()
        );
        assert_eq!(
            shi.len(),
            truth.len(),
            "Shi-Tomasi found {} of {}",
            shi.len(),
            truth.len()
        );
        for c in harris.iter().chain(&shi) {
            assert!(
                nearest(&truth, c.x, c.y) < 0.1,
                "{c:?} is {} px from an X-corner",
                nearest(&truth, c.x, c.y)
            );
        }
        let points: Vec<(f32, f32)> = shi.iter().map(|c| (c.x, c.y)).collect();
        for c in &harris {
            assert!(nearest(&points, c.x, c.y) < 0.01, "{c:?} not in the Shi-Tomasi set");
        }
        // The quadratic fit finds the response peak, which an X-corner's symmetry puts on the
        // vertex, but the response there is flat-topped (within 10 % over 3x3 at these scales),
        // so the peak is weakly defined: measured 0.15 px mean, 0.31 px worst; 0.4 allowed.
        let quadratic = detect_corners(&img, &options(|o| o.subpixel = SubPixel::Quadratic));
        let errors: Vec<f32> = quadratic
            .iter()
            .filter(inner)
            .map(|c| nearest(&truth, c.x, c.y))
            .collect();
        assert_eq!(errors.len(), truth.len());
        assert!(errors.iter().all(|&e| e < 0.4), "{errors:?}");
        assert!(errors.iter().sum::<f32>() / (errors.len() as f32) < 0.2, "{errors:?}");
    }

    #[test]
    fn min_distance_and_max_corners_are_greedy_strongest_first() {
        let w = 40;
        let idx = |x: usize, y: usize| y * w + x;
        let candidates = [
            (5.0, idx(10, 10)),
            (4.0, idx(13, 10)),
            (3.0, idx(20, 10)),
            (2.0, idx(20, 14)),
            (1.0, idx(30, 30)),
        ];
        let kept = enforce_min_distance(&candidates, w, 40, 5.0, usize::MAX);
        assert_eq!(kept, vec![(5.0, idx(10, 10)), (3.0, idx(20, 10)), (1.0, idx(30, 30))]);
        assert_eq!(enforce_min_distance(&candidates, w, 40, 5.0, 2).len(), 2);
        assert_eq!(enforce_min_distance(&candidates, w, 40, 0.0, usize::MAX).len(), 5);
        // On the checkerboard (12 px pitch) a 20 px minimum distance keeps corners 20 px apart.
        let (img, _) = checkerboard(72, 12.0, 35.3, 36.1, 0.2, 0.0, 72.0);
        let o = options(|o| {
            o.min_distance_px = 20.0;
            o.subpixel = SubPixel::None;
        });
        let sparse = detect_corners(&img, &o);
        assert!(sparse.len() >= 4);
        for (i, a) in sparse.iter().enumerate() {
            for b in &sparse[i + 1..] {
                assert!((a.x - b.x).hypot(a.y - b.y) >= 20.0, "{a:?} {b:?}");
            }
        }
        let top3 = detect_corners(
            &img,
            &HarrisOptions {
                max_corners: Some(3),
                ..o
            },
        );
        assert_eq!(
            top3.iter().map(|c| c.response).collect::<Vec<_>>(),
            sparse[..3].iter().map(|c| c.response).collect::<Vec<_>>()
        );
    }

    #[test]
    fn quadratic_fit_recovers_a_sampled_quadratic_peak() {
        // An exact quadratic is fitted exactly (least squares on 9 samples of a 6-parameter
        // model with zero residual): the peak at (10.3, 7.8) to rounding.
        let q = GrayImage::from_fn(20, 16, |x, y| {
            let (dx, dy) = (x as f32 - 10.3, y as f32 - 7.8);
            5.0 - dx * dx - 2.0 * dy * dy - 0.5 * dx * dy
        });
        let (x, y) = refine_quadratic(&q, 10, 8);
        assert!((x - 10.3).abs() < 1e-4 && (y - 7.8).abs() < 1e-4, "({x}, {y})");
        // No maximum (a saddle) or the border: the integer position.
        let saddle = GrayImage::from_fn(5, 5, |x, y| (x as f32 - 2.0).powi(2) - (y as f32 - 2.0).powi(2));
        assert_eq!(refine_quadratic(&saddle, 2, 2), (2.0, 2.0));
        assert_eq!(refine_quadratic(&q, 0, 8), (0.0, 8.0));
    }

    #[test]
    fn odd_inputs_give_no_corners_and_no_panics() {
        let o = HarrisOptions::default();
        for (w, h) in [(0, 0), (0, 5), (1, 1), (2, 2), (3, 3)] {
            assert!(detect_corners(&GrayImage::new(w, h), &o).is_empty(), "{w} x {h}");
            assert_eq!(corner_response(&GrayImage::new(w, h), &o).data.len(), w * h);
            assert_eq!(eigenvalue_maps(&GrayImage::new(w, h), &o).0.data.len(), w * h);
        }
        // A flat image has exactly zero gradient: no corners, with any border.
        for border in [Border::Reflect101, Border::Constant(0.6), Border::Wrap] {
            assert!(detect_corners(&GrayImage::from_fn(30, 20, |_, _| 0.6), &HarrisOptions { border, ..o }).is_empty());
        }
        let (inside, _) = rotated_square(20.0, 20.0, 16.0, 0.2);
        let mut img = render(40, 40, 4, 0.2, 0.8, inside);
        img.set(20, 20, f32::NAN);
        let corners = detect_corners(&img, &o);
        assert!(corners.iter().all(|c| c.x.is_finite() && c.y.is_finite()));
        for bad in [
            HarrisOptions {
                quality_level: f32::NAN,
                ..o
            },
            HarrisOptions {
                sigma_window_px: f32::NAN,
                sigma_derivative_px: f32::INFINITY,
                ..o
            },
            HarrisOptions {
                max_corners: Some(0),
                ..o
            },
        ] {
            let _ = detect_corners(&img, &bad);
        }
        assert!(
            detect_corners(
                &img,
                &HarrisOptions {
                    max_corners: Some(0),
                    ..o
                }
            )
            .is_empty()
        );
    }
}
