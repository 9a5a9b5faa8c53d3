//! Generalised Hough transform (Ballard, "Generalizing the Hough Transform to Detect
//! Arbitrary Shapes", Pattern Recognition 13(2), 1981; course notes, definition 5.2).
//!
//! An [`RTable`] is built from a template's edge points: each point's gradient direction
//! `atan2(gy, gx)` (radians, from +x towards +y, contrast polarity kept, so `(-pi, pi]`) is
//! quantised into `orientation_bins` bins, and the bin stores the displacement
//! `r = reference - point` (px). Detection takes the edge points of the image (Sobel gradient
//! magnitude above a threshold), looks up the bins of their gradient direction (plus
//! `orientation_spread_bins` neighbours either side) and votes at `point + r` for the
//! reference point, split bilinearly over the four nearest pixels, in one accumulator per
//! (rotation, scale) pair (each displacement rotated by `alpha` and scaled by `s`, the
//! looked-up direction rotated by `-alpha`; translation only by default). The accumulator is
//! Gaussian-smoothed; local maxima whose score (votes relative to the template's votes
//! against itself) reaches a threshold are refined to sub-pixel by a log-parabola (Gaussian)
//! vertex fit along x and y, then suppressed greedily within a radius across all poses.
//!
//! Borders: gradients use Sobel with replicated borders (so the image frame makes no edges);
//! votes that land outside the image are dropped (the reference point must lie inside).

use glam::Vec2;
use rayon::prelude::*;

use super::filter::{gaussian_blur, gaussian_kernel, gaussian_radius, sobel};
use super::gray::{Border, GrayImage};

use std::f32::consts::TAU;

/// Parameters of the generalised Hough transform.
#[derive(Clone, Debug, PartialEq)]
pub struct GhtOptions {
    /// A pixel is an edge point when its Sobel gradient magnitude (unnormalised, 4x a unit
    /// step's height) is above this. Default 0.4 (steps of at least 0.1 grey level).
    pub edge_threshold: f32,
    /// Keep only edge points that are local maxima of the magnitude along the gradient
    /// (Canny's non-maximum suppression, as OpenCV's GHT takes Canny edges): about 3x fewer
    /// votes. Default true.
    pub thin_edges: bool,
    /// Gradient-direction bins over the full turn (clamped to `1..=4096`). Default 64 (5.6
    /// degrees each).
    pub orientation_bins: usize,
    /// An image edge point also looks up this many neighbouring bins on each side, for
    /// tolerance to gradient-direction error. Default 1.
    pub orientation_spread_bins: usize,
    /// Gaussian smoothing of each accumulator plane, px (0: none). Default 1.0.
    pub accumulator_sigma_px: f32,
    /// A detection needs a [`GhtDetection::score`] (votes relative to the template's votes
    /// against itself) at least this. Default 0.4.
    pub min_score: f32,
    /// Detections closer than this (any rotation / scale) are merged into the strongest. Default 8.
    pub nms_radius_px: f32,
    /// At most this many detections, strongest first. Default 10.
    pub max_detections: usize,
    /// Rotations of the template searched, radians (positive from +x towards +y). Default
    /// `[0.0]` (translation only).
    pub rotations_rad: Vec<f32>,
    /// Scales of the template searched. Default `[1.0]`.
    pub scales: Vec<f32>,
}

impl Default for GhtOptions {
    fn default() -> Self {
        Self {
            edge_threshold: 0.4,
            thin_edges: true,
            orientation_bins: 64,
            orientation_spread_bins: 1,
            accumulator_sigma_px: 1.0,
            min_score: 0.4,
            nms_radius_px: 8.0,
            max_detections: 10,
            rotations_rad: vec![0.0],
            scales: vec![1.0],
        }
    }
}

/// Ballard's R-table: for each gradient-direction bin, the displacements from the template's
/// edge points with that direction to its reference point, px.
#[derive(Clone, Debug, PartialEq)]
pub struct RTable {
    /// `bins[b]`: displacements `reference - point`, px, of the points in bin `b`, the bin of
    /// direction `phi` being `round(phi / (2 pi / n)) mod n`.
    pub bins: Vec<Vec<Vec2>>,
}

/// An edge point: its position and gradient direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EdgePoint {
    /// Position, px.
    pub position_px: Vec2,
    /// Gradient direction `atan2(gy, gx)`, radians from +x towards +y.
    pub direction_rad: f32,
}

impl RTable {
    /// The table of `template`'s edge points (Sobel magnitude above
    /// `options.edge_threshold`, replicated borders) relative to `reference_px` (e.g. the
    /// shape's centre, in the template's pixel frame).
    pub fn from_template(template: &GrayImage, reference_px: Vec2, options: &GhtOptions) -> Self {
        let points = edge_points(template, options.edge_threshold, options.thin_edges);
        Self::from_edge_points(&points, reference_px, options.orientation_bins)
    }

    /// The table of edge points relative to `reference_px`, in `orientation_bins` bins
    /// (clamped to `1..=4096`). Non-finite points are skipped. The score's normalisation
    /// assumes the points are pixel centres.
    pub fn from_edge_points(points: &[EdgePoint], reference_px: Vec2, orientation_bins: usize) -> Self {
        let n = orientation_bins.clamp(1, 4096);
        let mut bins = vec![Vec::new(); n];
        for p in points {
            let d = reference_px - p.position_px;
            if d.is_finite() && p.direction_rad.is_finite() {
                bins[bin_of(p.direction_rad, n)].push(d);
            }
        }
        Self { bins }
    }

    /// The number of stored displacements (the template's edge points).
    pub fn len(&self) -> usize {
        self.bins.iter().map(Vec::len).sum()
    }

    /// Whether the table holds no displacement.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// A detected instance of the template.
#[derive(Clone, Debug, PartialEq)]
pub struct GhtDetection {
    /// The reference point, px (sub-pixel).
    pub position_px: Vec2,
    /// The template's rotation, radians (one of `options.rotations_rad`).
    pub rotation_rad: f32,
    /// The template's scale (one of `options.scales`).
    pub scale: f32,
    /// Raw votes (bilinearly split) in the 3x3 pixels around the peak.
    pub votes: f32,
    /// `votes` over the votes the template earns against itself: 1 for a perfect match, about
    /// the visible fraction of the outline when occluded (and about the scale when scaled).
    pub score: f32,
}

/// The bin of direction `phi` (radians) among `n` over the full turn.
fn bin_of(phi: f32, n: usize) -> usize {
    ((phi.rem_euclid(TAU) / TAU * n as f32).round() as usize) % n
}

/// The pixels whose Sobel magnitude is above `threshold` and, with
/// `thin`, a local maximum along the gradient (Canny's non-maximum suppression: the gradient
/// direction quantised to 0, 45, 90 or 135 degrees; greater than the neighbour behind, at
/// least the one ahead).
fn edge_points(image: &GrayImage, threshold: f32, thin: bool) -> Vec<EdgePoint> {
    let (w, h) = (image.width, image.height);
    if w == 0 || h == 0 {
        return Vec::new();
    }
    let (gx, gy) = sobel(image, Border::Replicate);
    let magnitude: Vec<f32> = gx.data.iter().zip(&gy.data).map(|(a, b)| a.hypot(*b)).collect();
    let at = |x: isize, y: isize| {
        if x >= 0 && y >= 0 && (x as usize) < w && (y as usize) < h {
            magnitude[y as usize * w + x as usize]
        } else {
            0.0
        }
    };
    // tan(22.5 deg): the sector boundaries of the quantised direction.
    const TAN_22_5: f32 = 0.414_213_57;
    let rows: Vec<Vec<EdgePoint>> = (0..h)
        .into_par_iter()
        .map(|y| {
            let mut row = Vec::new();
            for x in 0..w {
                let i = y * w + x;
                let m = magnitude[i];
                if m.partial_cmp(&threshold) != Some(std::cmp::Ordering::Greater) {
                    continue;
                }
                let (dx, dy) = (gx.data[i], gy.data[i]);
                if thin {
                    let (sx, sy) = if dy.abs() <= dx.abs() * TAN_22_5 {
                        (1, 0)
                    } else if dx.abs() <= dy.abs() * TAN_22_5 {
                        (0, 1)
                    } else if (dx > 0.0) == (dy > 0.0) {
                        (1, 1)
                    } else {
                        (1, -1)
                    };
                    let (xi, yi) = (x as isize, y as isize);
                    if !(m > at(xi - sx, yi - sy) && m >= at(xi + sx, yi + sy)) {
                        continue;
                    }
                }
                row.push(EdgePoint {
                    position_px: Vec2::new(x as f32, y as f32),
                    direction_rad: dy.atan2(dx),
                });
            }
            row
        })
        .collect();
    rows.concat()
}

/// Finds the template of `table` in `image`: the reference-point positions (and rotation /
/// scale among those listed) whose score reaches `options.min_score`, strongest first. Empty
/// for an empty image or table.
pub fn ght_detect(image: &GrayImage, table: &RTable, options: &GhtOptions) -> Vec<GhtDetection> {
    let (w, h) = (image.width, image.height);
    let n_bins = table.bins.len();
    if w == 0 || h == 0 || table.is_empty() {
        return Vec::new();
    }
    let points = edge_points(image, options.edge_threshold, options.thin_edges);
    let poses: Vec<(f32, f32)> = options
        .rotations_rad
        .iter()
        .flat_map(|&a| options.scales.iter().map(move |&s| (a, s)))
        .filter(|(a, s)| a.is_finite() && s.is_finite() && *s > 0.0)
        .collect();
    let spread = options.orientation_spread_bins.min(n_bins / 2) as isize;
    let lookup = |phi: f32| {
        let centre = bin_of(phi, n_bins) as isize;
        (centre - spread..=centre + spread).flat_map(|b| table.bins[b.rem_euclid(n_bins as isize) as usize].iter())
    };
    let perfect = self_votes(table, &lookup);
    if perfect <= 0.0 {
        return Vec::new();
    }
    let mut candidates: Vec<GhtDetection> = poses
        .par_iter()
        .flat_map_iter(|&(alpha, scale)| {
            let (c, s) = (alpha.cos() * scale, alpha.sin() * scale);
            let mut acc = GrayImage::new(w, h);
            for p in &points {
                let Vec2 { x, y } = p.position_px;
                for d in lookup(p.direction_rad - alpha) {
                    splat(&mut acc, x + c * d.x - s * d.y, y + s * d.x + c * d.y);
                }
            }
            plane_peaks(&acc, options, perfect)
                .into_iter()
                .map(move |(position_px, votes)| GhtDetection {
                    position_px,
                    rotation_rad: alpha,
                    scale,
                    votes,
                    score: votes / perfect,
                })
        })
        .collect();
    candidates.sort_by(|a, b| b.votes.total_cmp(&a.votes));
    let mut kept: Vec<GhtDetection> = Vec::new();
    for d in candidates {
        if kept.len() >= options.max_detections {
            break;
        }
        if kept.iter().all(|k| {
            (k.position_px.x - d.position_px.x).hypot(k.position_px.y - d.position_px.y) >= options.nms_radius_px
        }) {
            kept.push(d);
        }
    }
    kept
}

/// The sub-pixel offset of a peak `c` between neighbours `lo` and `hi`: the vertex of the
/// parabola through their logarithms (exact for a Gaussian peak, as the smoothed votes
/// are), or through the values if one is not positive; clamped to `[-0.5, 0.5]`.
fn peak_offset(lo: f32, c: f32, hi: f32) -> f32 {
    let (l, m, h) = if lo > 0.0 && hi > 0.0 {
        (lo.ln(), c.ln(), hi.ln())
    } else {
        (lo, c, hi)
    };
    let denom = l - 2.0 * m + h;
    if denom < 0.0 {
        (0.5 * (l - h) / denom).clamp(-0.5, 0.5)
    } else {
        0.0
    }
}

/// Adds one vote at `(x, y)` px, split bilinearly over the four nearest pixels (unbiased
/// sub-pixel voting); the parts outside the image are dropped.
fn splat(acc: &mut GrayImage, x: f32, y: f32) {
    let (x0, y0) = (x.floor(), y.floor());
    if !(x0 >= -1.0 && y0 >= -1.0 && x0 < acc.width as f32 && y0 < acc.height as f32) {
        return;
    }
    let (fx, fy) = (x - x0, y - y0);
    let (x0, y0) = (x0 as isize, y0 as isize);
    for (i, j, wgt) in [
        (0, 0, (1.0 - fx) * (1.0 - fy)),
        (1, 0, fx * (1.0 - fy)),
        (0, 1, (1.0 - fx) * fy),
        (1, 1, fx * fy),
    ] {
        let (u, v) = (x0 + i, y0 + j);
        if u >= 0 && v >= 0 && (u as usize) < acc.width && (v as usize) < acc.height {
            let k = v as usize * acc.width + u as usize;
            acc.data[k] += wgt;
        }
    }
}

/// The votes the template earns against itself, counted as a detection counts them (the raw
/// votes in the 3x3 pixels around the pixel nearest the reference point): the score's 1.
/// The template's points are `reference - r` for its displacements `r`; the reference sits at
/// the sub-pixel phase of the displacements (the points are pixel centres).
fn self_votes<'a, I: Iterator<Item = &'a Vec2>>(table: &'a RTable, lookup: &impl Fn(f32) -> I) -> f32 {
    let n = table.bins.len();
    let Some(&Vec2 { x: rx, y: ry }) = table.bins.iter().flatten().next() else {
        return 0.0;
    };
    let (ref_x, ref_y) = (rx.rem_euclid(1.0) + 2.0, ry.rem_euclid(1.0) + 2.0);
    let (cx, cy) = (ref_x.round() as isize, ref_y.round() as isize);
    let mut window = GrayImage::new(5, 5);
    for (b, list) in table.bins.iter().enumerate() {
        let phi = b as f32 * TAU / n as f32;
        for d in list {
            let (px, py) = (ref_x - d.x, ref_y - d.y);
            for e in lookup(phi) {
                splat(&mut window, px + e.x, py + e.y);
            }
        }
    }
    (-1..=1)
        .flat_map(|j| (-1..=1).map(move |i| (i, j)))
        .map(|(i, j)| window.get((cx + i) as usize, (cy + j) as usize))
        .sum()
}

/// Local maxima of one smoothed plane whose raw 3x3 vote sum reaches the score threshold:
/// `(position, votes)`, the position refined by [`peak_offset`] along x and y.
fn plane_peaks(raw: &GrayImage, options: &GhtOptions, perfect: f32) -> Vec<(Vec2, f32)> {
    let (w, h) = (raw.width, raw.height);
    let sigma = options.accumulator_sigma_px;
    let (smooth, corner_weight) = if sigma > 0.0 {
        let k = gaussian_kernel(sigma, gaussian_radius(sigma));
        let k1 = k.get(k.len() / 2 + 1).copied().unwrap_or(0.0);
        (gaussian_blur(raw, sigma, Border::Constant(0.0)), k1 * k1)
    } else {
        (raw.clone(), 0.0)
    };
    let at = |img: &GrayImage, x: isize, y: isize| {
        if x >= 0 && y >= 0 && (x as usize) < w && (y as usize) < h {
            img.get(x as usize, y as usize)
        } else {
            0.0
        }
    };
    let min_votes = options.min_score * perfect;
    // The smoothed value is at least the smallest kernel weight in the 3x3 window (its corner)
    // times the raw 3x3 votes, so smaller values cannot reach `min_votes`.
    let reject_below = corner_weight * min_votes;
    let radius = (options.nms_radius_px.max(1.0).ceil() as isize).min(16);
    let rows: Vec<Vec<(Vec2, f32)>> = (0..h as isize)
        .into_par_iter()
        .map(|y| {
            let mut out = Vec::new();
            for x in 0..w as isize {
                let v = smooth.data[y as usize * w + x as usize];
                // Cheap rejections first: a 3x3 maximum of the smoothed votes, enough raw votes.
                if v <= 0.0
                    || v < reject_below
                    || (-1..=1).any(|j| (-1..=1).any(|i| (i, j) != (0, 0) && at(&smooth, x + i, y + j) > v))
                {
                    continue;
                }
                let votes: f32 = (-1..=1)
                    .flat_map(|j| (-1..=1).map(move |i| at(raw, x + i, y + j)))
                    .sum();
                if votes < min_votes {
                    continue;
                }
                // Strict maximum over the window, ties to the first in raster order.
                let me = y * w as isize + x;
                let is_max = (-radius..=radius).all(|j| {
                    (-radius..=radius).all(|i| {
                        let u = at(&smooth, x + i, y + j);
                        let other = (y + j) * w as isize + x + i;
                        (i == 0 && j == 0) || u < v || (u == v && other > me)
                    })
                });
                if is_max {
                    let ox = peak_offset(at(&smooth, x - 1, y), v, at(&smooth, x + 1, y));
                    let oy = peak_offset(at(&smooth, x, y - 1), v, at(&smooth, x, y + 1));
                    out.push((Vec2::new(x as f32 + ox, y as f32 + oy), votes));
                }
            }
            out
        })
        .collect();
    rows.concat()
}

#[cfg(test)]
#[path = "ghough_tests.rs"]
mod tests;
