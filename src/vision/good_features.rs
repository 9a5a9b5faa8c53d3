//! Shi-Tomasi "good features to track" (J. Shi and C. Tomasi, "Good Features to Track", CVPR
//! 1994) with OpenCV `goodFeaturesToTrack`'s selection rules, for seeding and re-seeding the
//! KLT tracker ([`crate::vision::klt`]).
//!
//! 1. The Shi-Tomasi response `lambda_min(M)` per pixel, `M` the Gaussian-windowed
//!    second-moment matrix of [`crate::vision::harris`] ((grey/px)^2, derivative-of-Gaussian
//!    gradients at [`GoodFeaturesOptions::sigma_derivative_px`], window
//!    [`GoodFeaturesOptions::sigma_window_px`]: the analogue of OpenCV's `blockSize`).
//! 2. Candidates: pixels at least [`GoodFeaturesOptions::border_margin_px`] from the border,
//!    the strict maximum of their 3 x 3 neighbourhood (ties to the first in raster order),
//!    with `lambda_min > quality_level * max lambda_min` (the maximum over the pixels inside
//!    the margin, OpenCV's `qualityLevel`) and `lambda_min > min_eigenvalue` (absolute).
//! 3. Strongest first (ties in raster order), a candidate is kept when no kept feature and no
//!    point of `exclude` (live tracks when re-seeding) lies closer than
//!    [`GoodFeaturesOptions::min_distance_px`] (OpenCV's `minDistance`), until
//!    [`GoodFeaturesOptions::max_features`] are kept.
//!
//! A window on a straight edge has `lambda_min ~ 0` (the aperture problem: only the motion
//! across the edge is observable) and a flat window `lambda_min = 0`: neither is selected.
//! Positions are integer pixel centres (top-left pixel at `(0, 0)`, x right, y down), as
//! `goodFeaturesToTrack` without `cornerSubPix`.

use glam::Vec2;
use rayon::prelude::*;

use super::gray::{Border, GrayImage};
use super::harris::{CornerScore, HarrisOptions, corner_response};

/// Options of [`good_features_to_track`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GoodFeaturesOptions {
    /// Keep at most this many features (OpenCV `maxCorners`). Default `400`.
    pub max_features: usize,
    /// Relative threshold on `lambda_min`, a fraction of the image's best (OpenCV
    /// `qualityLevel`). Default `0.01` (OpenCV's documented example value).
    pub quality_level: f32,
    /// Absolute threshold on `lambda_min`, (grey/px)^2. Default `1e-5`: one tenth of the
    /// tracker's Lucas-Kanade min-eigenvalue test
    /// ([`crate::vision::lucas_kanade::LucasKanadeOptions::min_eigenvalue`], measured on a
    /// larger box window whose mean dilutes a corner less than this small Gaussian window
    /// concentrates it), so a flat image or one straight edge, whose `lambda_min` is zero up
    /// to rounding, gives no feature even though the relative threshold alone would accept
    /// rounding noise.
    pub min_eigenvalue: f32,
    /// Minimum distance between features, and from every excluded point, pixels (OpenCV
    /// `minDistance`). Default `7.0`: about one 15 x 15 tracking window's half side, so
    /// windows of neighbouring tracks overlap by at most half.
    pub min_distance_px: f32,
    /// Derivative scale, pixels. Default `1.0` ([`HarrisOptions`]'s).
    pub sigma_derivative_px: f32,
    /// Gaussian integration window, pixels (the role of OpenCV's `blockSize`). Default `1.5`
    /// ([`HarrisOptions`]'s: about 9 px across, like `blockSize = 3` with its Sobel).
    pub sigma_window_px: f32,
    /// No feature closer than this to the image border, pixels. Default `8.0`: the tracker's
    /// default 15 x 15 window plus the one pixel its central differences read, so a seed's
    /// window lies inside the image.
    pub border_margin_px: f32,
}

impl Default for GoodFeaturesOptions {
    fn default() -> Self {
        Self {
            max_features: 400,
            quality_level: 0.01,
            min_eigenvalue: 1e-5,
            min_distance_px: 7.0,
            sigma_derivative_px: 1.0,
            sigma_window_px: 1.5,
            border_margin_px: 8.0,
        }
    }
}

/// The Shi-Tomasi features of `image` (module steps 1 to 3), strongest first, at least
/// `min_distance_px` from each other and from every point of `exclude` (pixels). Empty for an
/// image too small for the margin, a flat image, or NaN options; NaN pixels are never chosen.
pub fn good_features_to_track(image: &GrayImage, options: &GoodFeaturesOptions, exclude: &[Vec2]) -> Vec<Vec2> {
    let (w, h) = (image.width, image.height);
    let margin = options.border_margin_px.max(1.0).ceil();
    if !margin.is_finite() || options.max_features == 0 || w as f32 <= 2.0 * margin || h as f32 <= 2.0 * margin {
        return Vec::new();
    }
    let m = margin as usize;
    let harris = HarrisOptions {
        sigma_derivative_px: options.sigma_derivative_px,
        sigma_window_px: options.sigma_window_px,
        score: CornerScore::ShiTomasi,
        border: Border::Reflect101,
        ..Default::default()
    };
    let response = corner_response(image, &harris);
    let max = (m..h - m)
        .into_par_iter()
        .map(|y| {
            response.row(y)[m..w - m]
                .iter()
                .copied()
                .fold(f32::NEG_INFINITY, f32::max)
        })
        .reduce(|| f32::NEG_INFINITY, f32::max);
    let threshold = (options.quality_level * max).max(options.min_eigenvalue).max(0.0);
    if max.is_nan() || threshold.is_nan() || max <= threshold {
        return Vec::new();
    }
    let mut candidates: Vec<(f32, usize)> = (m..h - m)
        .into_par_iter()
        .flat_map_iter(|y| {
            let response = &response;
            (m..w - m).filter_map(move |x| {
                let v = response.get(x, y);
                if v.is_nan() || v <= threshold {
                    return None;
                }
                for dy in -1isize..=1 {
                    for dx in -1isize..=1 {
                        if dx == 0 && dy == 0 {
                            continue;
                        }
                        let n = response.get((x as isize + dx) as usize, (y as isize + dy) as usize);
                        if n > v || ((dy, dx) < (0, 0) && n == v) {
                            return None;
                        }
                    }
                }
                Some((v, y * w + x))
            })
        })
        .collect();
    candidates.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    let mut grid = DistanceGrid::new(w, h, options.min_distance_px);
    for &p in exclude {
        grid.insert(p);
    }
    let mut kept = Vec::new();
    for &(_, i) in &candidates {
        if kept.len() >= options.max_features {
            break;
        }
        let p = Vec2::new((i % w) as f32, (i / w) as f32);
        if !grid.near(p) {
            grid.insert(p);
            kept.push(p);
        }
    }
    kept
}

/// Points bucketed in square cells of side `min_distance_px`, to answer "is any point closer
/// than `min_distance_px`" by looking at the 3 x 3 cells around.
struct DistanceGrid {
    cell_px: f32,
    columns: usize,
    rows: usize,
    cells: Vec<Vec<Vec2>>,
    min_distance_px: f32,
}

impl DistanceGrid {
    fn new(w: usize, h: usize, min_distance_px: f32) -> Self {
        let d = if min_distance_px.is_finite() {
            min_distance_px.max(0.0)
        } else {
            0.0
        };
        let cell_px = d.max(1.0);
        let columns = (w as f32 / cell_px).ceil() as usize + 1;
        let rows = (h as f32 / cell_px).ceil() as usize + 1;
        Self {
            cell_px,
            columns,
            rows,
            cells: vec![Vec::new(); columns * rows],
            min_distance_px: d,
        }
    }

    /// The cell of `p`, clamped to the grid (a point outside the image lands on an edge cell,
    /// which is still correct for the distance test since it is compared exactly).
    fn cell(&self, p: Vec2) -> (usize, usize) {
        let c = |v: f32, n: usize| ((v / self.cell_px).floor().max(0.0) as usize).min(n - 1);
        (c(p.x, self.columns), c(p.y, self.rows))
    }

    fn insert(&mut self, p: Vec2) {
        if p.is_finite() && self.min_distance_px > 0.0 {
            let (cx, cy) = self.cell(p);
            self.cells[cy * self.columns + cx].push(p);
        }
    }

    fn near(&self, p: Vec2) -> bool {
        if self.min_distance_px <= 0.0 {
            return false;
        }
        let (cx, cy) = self.cell(p);
        let d2 = self.min_distance_px * self.min_distance_px;
        for y in cy.saturating_sub(1)..=(cy + 1).min(self.rows - 1) {
            for x in cx.saturating_sub(1)..=(cx + 1).min(self.columns - 1) {
                if self.cells[y * self.columns + x]
                    .iter()
                    .any(|q| q.distance_squared(p) < d2)
                {
                    return true;
                }
            }
        }
        false
    }
}

#[cfg(test)]
#[path = "good_features_tests.rs"]
mod tests;
