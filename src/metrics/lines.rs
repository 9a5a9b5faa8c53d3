//! Infinite-line (Hough) detections against truth line segments.
//!
//! Lines are in Hesse normal form `x cos(theta) + y sin(theta) = rho` in camsim's pixel frame
//! (pixel centres at integers, origin at the centre of the top-left pixel, x right, y down),
//! the convention of OpenCV's `HoughLines`: `theta` in `[0, pi)` radians, `rho` signed, pixels.
//! `(rho, theta)` and `(-rho, theta +- pi)` are the same line; [`normalise_polar`] maps any
//! pair to the canonical range and comparisons align the two lines first, so `theta` near `pi`
//! and near 0 compare correctly. Truth segments that share a supporting line within the merge
//! tolerances are merged into one truth line (collinear pieces of one edge, e.g. split by an
//! occluder), fitted by total least squares to the union of the segments, and only while that
//! fit stays within the tolerances of every merged segment ([`merge_truth_segments`]). Matching is one to
//! one with `|dtheta| <= max_dtheta_deg` and `|drho| <= max_drho_px`: candidates are taken
//! greedily in increasing normalised distance `sqrt((dtheta/tol_theta)^2 + (drho/tol_rho)^2)`,
//! then augmented to maximum cardinality ([`super::matching::match_candidates`]). No image
//! borders are involved.

use glam::DVec2;

use super::matching::{UNMATCHED, match_candidates};
use super::pr::PrCounts;
use std::f64::consts::PI;

/// A line segment between two endpoints, pixels (camsim's pixel frame).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Segment {
    /// First endpoint, px.
    pub a: DVec2,
    /// Second endpoint, px.
    pub b: DVec2,
}

impl Segment {
    /// The segment from `a` to `b`.
    pub fn new(a: DVec2, b: DVec2) -> Self {
        Self { a, b }
    }

    /// Its length `hypot(b - a)`, px.
    pub fn length_px(&self) -> f64 {
        (self.b.x - self.a.x).hypot(self.b.y - self.a.y)
    }

    /// Its endpoints as `[x1, y1, x2, y2]`, px.
    pub fn to_array(&self) -> [f64; 4] {
        [self.a.x, self.a.y, self.b.x, self.b.y]
    }
}

impl From<[f64; 4]> for Segment {
    /// The segment `[x1, y1, x2, y2]`, px.
    fn from([x1, y1, x2, y2]: [f64; 4]) -> Self {
        Self::new(DVec2::new(x1, y1), DVec2::new(x2, y2))
    }
}

/// An infinite line `x cos(theta_rad) + y sin(theta_rad) = rho_px`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PolarLine {
    /// Signed distance of the line from the origin (top-left pixel centre) along its normal,
    /// pixels.
    pub rho_px: f64,
    /// Angle of the normal from +x towards +y (down), radians, in `[0, pi)` once normalised.
    pub theta_rad: f64,
}

impl PolarLine {
    /// The same line with `theta` in `[0, pi)` ([`normalise_polar`]).
    pub fn normalised(self) -> PolarLine {
        let (rho_px, theta_rad) = normalise_polar(self.rho_px, self.theta_rad);
        PolarLine { rho_px, theta_rad }
    }
}

/// Maps `(rho, theta)` to the same line with `theta` in `[0, pi)`, using
/// `(rho, theta) ~ (-rho, theta + pi)`. Non-finite input is returned unchanged.
pub fn normalise_polar(rho_px: f64, theta_rad: f64) -> (f64, f64) {
    if !(rho_px.is_finite() && theta_rad.is_finite()) {
        return (rho_px, theta_rad);
    }
    let (mut r, mut t) = (rho_px, theta_rad.rem_euclid(2.0 * PI));
    if t >= PI {
        t -= PI;
        r = -r;
    }
    if t >= PI {
        // rem_euclid rounded up to 2 pi: the line is theta = 0 with the original rho.
        t = 0.0;
        r = -r;
    }
    (r, t)
}

/// The supporting line of a segment (pixels), normalised. `None` for a zero-length or
/// non-finite segment.
pub fn segment_to_polar(segment: Segment) -> Option<PolarLine> {
    let [x1, y1, x2, y2] = segment.to_array();
    let (dx, dy) = (x2 - x1, y2 - y1);
    let len = dx.hypot(dy);
    if !(len > 0.0 && len.is_finite() && x1.is_finite() && y1.is_finite()) {
        return None;
    }
    let (nx, ny) = (-dy / len, dx / len);
    Some(
        PolarLine {
            rho_px: nx * x1 + ny * y1,
            theta_rad: ny.atan2(nx),
        }
        .normalised(),
    )
}

/// Differences `(|dtheta| radians, |drho| pixels)` between two lines after normalising both
/// and, where their angles differ by more than `pi / 2`, re-expressing `b` as
/// `(-rho, theta -+ pi)`; `|dtheta| <= pi / 2` always.
pub fn polar_difference(a: PolarLine, b: PolarLine) -> (f64, f64) {
    let (a, mut b) = (a.normalised(), b.normalised());
    let d = a.theta_rad - b.theta_rad;
    if d > PI / 2.0 {
        b = PolarLine {
            rho_px: -b.rho_px,
            theta_rad: b.theta_rad + PI,
        };
    } else if d < -PI / 2.0 {
        b = PolarLine {
            rho_px: -b.rho_px,
            theta_rad: b.theta_rad - PI,
        };
    }
    ((a.theta_rad - b.theta_rad).abs(), (a.rho_px - b.rho_px).abs())
}

/// Options of [`evaluate_lines`] and [`merge_truth_segments`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LineMatchOptions {
    /// Largest angle difference of a match, degrees (default 1).
    pub max_dtheta_deg: f64,
    /// Largest rho difference of a match, pixels (default 2).
    pub max_drho_px: f64,
    /// Truth segments whose lines differ by at most this angle are merged, degrees (default 1,
    /// the matching tolerance: lines a detector cannot tell apart).
    pub merge_dtheta_deg: f64,
    /// ... and by at most this rho, pixels (default 2).
    pub merge_drho_px: f64,
}

impl Default for LineMatchOptions {
    fn default() -> Self {
        Self {
            max_dtheta_deg: 1.0,
            max_drho_px: 2.0,
            merge_dtheta_deg: 1.0,
            merge_drho_px: 2.0,
        }
    }
}

/// A truth line: the supporting line of one or more merged truth segments.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TruthLine {
    /// Total-least-squares line through the union of the segments (each a uniform density
    /// along its length), normalised.
    pub line: PolarLine,
    /// Indices of the merged segments in the input.
    pub segments: Vec<usize>,
    /// Total length of the segments, pixels.
    pub length_px: f64,
}

/// Scores of line detections.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LineScore {
    /// Matched / all detections and matched / all truth lines (after merging).
    pub counts: PrCounts,
    /// Matched detections / detections (0 when none).
    pub precision: f64,
    /// Matched truth lines / truth lines (0 when none).
    pub recall: f64,
    /// F-measure.
    pub f: f64,
    /// Mean `|dtheta|` of matched pairs, degrees (0 when none).
    pub mean_dtheta_deg: f64,
    /// Mean `|drho|` of matched pairs, pixels (0 when none).
    pub mean_drho_px: f64,
    /// Matched pairs `(detection index, truth line index)`, by detection index.
    pub pairs: Vec<(usize, usize)>,
    /// The merged truth lines the detections were scored against.
    pub truth_lines: Vec<TruthLine>,
}

/// Merges truth segments `[x1, y1, x2, y2]` that lie on one line and fits one line to each
/// group, so that **every segment's supporting line is within `merge_dtheta_deg` and
/// `merge_drho_px` of its group's fitted line** (with the default tolerances, the matching
/// ones, each segment given back as a detection matches its truth line).
///
/// Segments are taken longest first (ties by index); each joins the nearest existing group
/// (normalised distance as in matching) whose refitted line stays within the tolerances of all
/// its segments, the new one included, or starts a group. A chain of segments each close to
/// the next but drifting overall (an arc drawn as a polyline, edges that converge slowly) is
/// therefore split rather than fitted by one line that matches none of its pieces, which is
/// what merging every close pair transitively did. Zero-length or non-finite segments are
/// dropped. Groups are ordered by their smallest segment index, their segments ascending.
/// `O(n x groups x group size)`.
pub fn merge_truth_segments(segments: &[Segment], options: &LineMatchOptions) -> Vec<TruthLine> {
    let lines: Vec<Option<PolarLine>> = segments.iter().map(|&s| segment_to_polar(s)).collect();
    let tol_t = options.merge_dtheta_deg.to_radians();
    let tol_r = options.merge_drho_px;
    let within = |a: PolarLine, b: PolarLine| {
        let (dt, dr) = polar_difference(a, b);
        dt <= tol_t && dr <= tol_r
    };
    let distance = |a: PolarLine, b: PolarLine| {
        let (dt, dr) = polar_difference(a, b);
        let nt = if tol_t > 0.0 { dt / tol_t } else { 0.0 };
        let nr = if tol_r > 0.0 { dr / tol_r } else { 0.0 };
        nt.hypot(nr)
    };
    let length = |i: usize| segments[i].length_px();
    let mut order: Vec<usize> = (0..segments.len()).filter(|&i| lines[i].is_some()).collect();
    order.sort_by(|&a, &b| length(b).total_cmp(&length(a)).then(a.cmp(&b)));
    let mut groups: Vec<TruthLine> = Vec::new();
    for i in order {
        let Some(li) = lines[i] else { continue };
        let mut candidates: Vec<(f64, usize)> = groups
            .iter()
            .enumerate()
            .filter(|(_, g)| within(g.line, li))
            .map(|(k, g)| (distance(g.line, li), k))
            .collect();
        candidates.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let joined = candidates.into_iter().find_map(|(_, k)| {
            let mut idx = groups[k].segments.clone();
            idx.push(i);
            let refit = fit_segments(segments, idx);
            refit
                .segments
                .iter()
                .all(|&j| lines[j].is_some_and(|lj| within(refit.line, lj)))
                .then_some((k, refit))
        });
        match joined {
            Some((k, refit)) => groups[k] = refit,
            None => groups.push(fit_segments(segments, vec![i])),
        }
    }
    for g in &mut groups {
        g.segments.sort_unstable();
    }
    groups.sort_by_key(|g| g.segments[0]);
    groups
}

/// Total-least-squares line of the union of segments `idx` (mass = length, uniform along each).
fn fit_segments(segments: &[Segment], idx: Vec<usize>) -> TruthLine {
    let (mut m, mut cx, mut cy) = (0.0, 0.0, 0.0);
    for &i in &idx {
        let [x1, y1, x2, y2] = segments[i].to_array();
        let l = (x2 - x1).hypot(y2 - y1);
        m += l;
        cx += l * 0.5 * (x1 + x2);
        cy += l * 0.5 * (y1 + y2);
    }
    (cx, cy) = (cx / m, cy / m);
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    for &i in &idx {
        let [x1, y1, x2, y2] = segments[i].to_array();
        let (dx, dy) = (x2 - x1, y2 - y1);
        let l = dx.hypot(dy);
        let (mx, my) = (0.5 * (x1 + x2) - cx, 0.5 * (y1 + y2) - cy);
        // Second moment of a uniform segment about the centroid: midpoint term + l^2/12 u u^T,
        // times its mass l; with u = d / l that is l (m m^T) + l d d^T / 12.
        sxx += l * (mx * mx + dx * dx / 12.0);
        sxy += l * (mx * my + dx * dy / 12.0);
        syy += l * (my * my + dy * dy / 12.0);
    }
    // Major axis of the scatter is the line direction; the normal is perpendicular.
    let phi = 0.5 * (2.0 * sxy).atan2(sxx - syy);
    let theta = phi + PI / 2.0;
    let rho = cx * theta.cos() + cy * theta.sin();
    let (rho_px, theta_rad) = normalise_polar(rho, theta);
    TruthLine {
        line: PolarLine { rho_px, theta_rad },
        segments: idx,
        length_px: m,
    }
}

/// Scores detected lines against truth segments: merges the segments
/// ([`merge_truth_segments`]), matches detections to truth lines one-to-one within the
/// tolerances (see the module docs) and reports precision, recall, F and the mean angle and
/// rho errors of the matches. Non-finite detections never match (they still count).
pub fn evaluate_lines(detections: &[PolarLine], truth_segments: &[Segment], options: &LineMatchOptions) -> LineScore {
    let truth_lines = merge_truth_segments(truth_segments, options);
    let (tol_t, tol_r) = (options.max_dtheta_deg.to_radians(), options.max_drho_px);
    let mut cands: Vec<(u32, u32, f64)> = Vec::new();
    for (i, &d) in detections.iter().enumerate() {
        for (j, t) in truth_lines.iter().enumerate() {
            let (dt, dr) = polar_difference(d, t.line);
            if dt <= tol_t && dr <= tol_r {
                let nt = if tol_t > 0.0 { dt / tol_t } else { 0.0 };
                let nr = if tol_r > 0.0 { dr / tol_r } else { 0.0 };
                cands.push((i as u32, j as u32, nt.hypot(nr)));
            }
        }
    }
    cands.sort_by(|a, b| a.2.total_cmp(&b.2).then(a.0.cmp(&b.0)).then(a.1.cmp(&b.1)));
    let order: Vec<(u32, u32)> = cands.iter().map(|c| (c.0, c.1)).collect();
    let m = match_candidates(detections.len(), truth_lines.len(), &order);
    let mut pairs = Vec::with_capacity(m.pairs);
    let (mut sum_t, mut sum_r) = (0.0, 0.0);
    for (i, &j) in m.left_to_right.iter().enumerate() {
        if j != UNMATCHED {
            let (dt, dr) = polar_difference(detections[i], truth_lines[j as usize].line);
            sum_t += dt.to_degrees();
            sum_r += dr;
            pairs.push((i, j as usize));
        }
    }
    let counts = PrCounts {
        matched_pred: m.pairs,
        pred: detections.len(),
        matched_truth: m.pairs,
        truth: truth_lines.len(),
    };
    let s = counts.score();
    let n = m.pairs.max(1) as f64;
    LineScore {
        counts,
        precision: s.precision,
        recall: s.recall,
        f: s.f,
        mean_dtheta_deg: sum_t / n,
        mean_drho_px: sum_r / n,
        pairs,
        truth_lines,
    }
}

#[cfg(test)]
#[path = "lines_tests.rs"]
mod tests;
