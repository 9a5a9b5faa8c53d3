//! Visible parts of a 3D line segment in an image: line-segment ground truth from mesh feature edges.
//!
//! The segment is sampled in 3D, each sample is tested for (a) projecting at all (`project` returns
//! `None` behind the near plane, which clips the segment there), (b) projecting inside the image
//! rectangle `[-0.5, W - 0.5] x [-0.5, H - 0.5]` (camsim pixel coordinates: the centre of the top-left
//! pixel is (0, 0), u = column, v = row, so this is the outer border of the pixel grid), and (c) the
//! caller's visibility test (a ray cast against the scene). Every change of state between consecutive
//! samples is refined by bisection on the 3D parameter, so the ends of visible runs are located to
//! [`REFINE_TOL_PX`] in the image, and in particular at the image border to that accuracy.
//!
//! Sampling resolves any visible or hidden run longer than about `step_px` in the image; shorter runs
//! between two samples of the same state are missed. With lens distortion a straight 3D edge projects
//! to a curve: the returned 2D segment is the chord between the projections of the visible run's ends,
//! so a straight-segment detector on a distorted image matches it only approximately. Use
//! [`visible_intervals`] and re-project points of the run if the curve itself is needed.

use glam::{Vec2, Vec3};

/// Most samples taken along one segment (before bisection).
pub const MAX_SAMPLES: usize = 4096;

/// Samples of the coarse pre-pass that estimates the projected length, in intervals.
const COARSE_INTERVALS: usize = 32;

/// Bisection stops once the two bracketing points project within this distance, in pixels.
pub const REFINE_TOL_PX: f32 = 1e-4;

/// Hard cap on bisection steps per transition (f32 parameter resolution is exhausted well before).
const MAX_BISECTIONS: usize = 60;

/// Visible runs of `edge` as pairs `[t0, t1]` of its parameter (`point = edge[0] + t (edge[1] - edge[0])`,
/// `0 <= t0 < t1 <= 1`), in order of increasing t. See [`visible_segments`] for the arguments.
///
/// A sample is visible when `project(point)` is `Some(q)` with q finite and inside
/// `[-0.5, width - 0.5] x [-0.5, height - 0.5]`, and `visible(point)` is true (`visible` is called only for
/// points inside the image). The number of samples is chosen so that consecutive samples are at most
/// `step_px` apart in the image, estimated from a 33-point pre-pass (the largest projected gap of the
/// pre-pass sets the density); it is at least 2 and at most [`MAX_SAMPLES`], and the maximum is used when
/// part of the segment does not project (it crosses the near plane) or `step_px` is not positive.
pub fn visible_intervals(
    edge: [Vec3; 2],
    project: impl Fn(Vec3) -> Option<Vec2>,
    visible: impl Fn(Vec3) -> bool,
    width: u32,
    height: u32,
    step_px: f32,
) -> Vec<[f32; 2]> {
    if edge[0] == edge[1] {
        return Vec::new();
    }
    let point = |t: f32| {
        if t >= 1.0 {
            edge[1]
        } else {
            edge[0] + (edge[1] - edge[0]) * t
        }
    };
    let proj = |t: f32| project(point(t)).filter(|q| q.is_finite());
    let (w, h) = (width as f32 - 0.5, height as f32 - 0.5);
    let state = |t: f32| {
        let p = point(t);
        matches!(project(p), Some(q) if q.x >= -0.5 && q.x <= w && q.y >= -0.5 && q.y <= h) && visible(p)
    };

    let n = sample_count(&proj, step_px);
    let ts = |i: usize| if i + 1 == n { 1.0 } else { i as f32 / (n - 1) as f32 };

    // Bisection between a visible parameter and a hidden one; returns the visible end of the bracket.
    let refine = |mut t_in: f32, mut t_out: f32| {
        for _ in 0..MAX_BISECTIONS {
            if let (Some(a), Some(b)) = (proj(t_in), proj(t_out))
                && a.distance(b) < REFINE_TOL_PX
            {
                break;
            }
            let mid = 0.5 * (t_in + t_out);
            if mid == t_in || mid == t_out {
                break;
            }
            if state(mid) {
                t_in = mid;
            } else {
                t_out = mid;
            }
        }
        t_in
    };

    let mut runs = Vec::new();
    let mut start = if state(0.0) { Some(0.0) } else { None };
    for i in 1..n {
        let (t_prev, t) = (ts(i - 1), ts(i));
        let s = state(t);
        match (start, s) {
            (None, true) => start = Some(refine(t, t_prev)),
            (Some(t0), false) => {
                runs.push([t0, refine(t_prev, t)]);
                start = None;
            }
            _ => {}
        }
    }
    if let Some(t0) = start {
        runs.push([t0, 1.0]);
    }
    runs.retain(|[t0, t1]| t1 > t0);
    runs
}

/// Visible parts of the 3D segment `edge` as 2D segments in pixel coordinates (camsim convention: centre
/// of the top-left pixel at (0, 0), u = column, v = row), in order along the edge from `edge[0]`.
///
/// - `project`: the camera's world-to-pixel projection (may include lens distortion); `None` for points
///   that do not project (behind the near plane), which are treated as not visible.
/// - `visible`: the caller's occlusion test for a 3D point of the edge (e.g. a shadow ray to the camera
///   centre that must not hit anything before the point, with a small relative epsilon).
/// - `width`, `height`: image size in pixels; the image rectangle is `[-0.5, W - 0.5] x [-0.5, H - 0.5]`.
/// - `step_px`: the largest image-space gap between samples, in pixels (1 is a good default).
///
/// Each returned segment is `[project(start), project(end)]` of a visible run, so with distortion it is
/// the chord of the projected curve. Runs are resolved as described in [`visible_intervals`]; their
/// ends are accurate to [`REFINE_TOL_PX`] in the image. A zero-length edge gives no segment.
pub fn visible_segments(
    edge: [Vec3; 2],
    project: impl Fn(Vec3) -> Option<Vec2>,
    visible: impl Fn(Vec3) -> bool,
    width: u32,
    height: u32,
    step_px: f32,
) -> Vec<[Vec2; 2]> {
    let point = |t: f32| {
        if t >= 1.0 {
            edge[1]
        } else {
            edge[0] + (edge[1] - edge[0]) * t
        }
    };
    visible_intervals(edge, &project, visible, width, height, step_px)
        .into_iter()
        .filter_map(|[t0, t1]| Some([project(point(t0))?, project(point(t1))?]))
        .collect()
}

/// Number of uniform samples in t so that consecutive samples are at most `step_px` apart in the image.
fn sample_count(proj: &impl Fn(f32) -> Option<Vec2>, step_px: f32) -> usize {
    if step_px.is_nan() || step_px <= 0.0 {
        return MAX_SAMPLES;
    }
    let coarse: Vec<Option<Vec2>> = (0..=COARSE_INTERVALS)
        .map(|i| proj(i as f32 / COARSE_INTERVALS as f32))
        .collect();
    let mut max_gap = 0.0f32;
    for pair in coarse.windows(2) {
        match (pair[0], pair[1]) {
            (Some(a), Some(b)) => max_gap = max_gap.max(a.distance(b)),
            _ => return MAX_SAMPLES,
        }
    }
    let intervals = (max_gap * COARSE_INTERVALS as f32 / step_px).ceil();
    if intervals.is_finite() {
        (intervals as usize + 1).clamp(2, MAX_SAMPLES)
    } else {
        MAX_SAMPLES
    }
}

#[cfg(test)]
#[path = "lines_tests.rs"]
mod tests;
