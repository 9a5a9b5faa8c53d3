//! Boundary (edge map) benchmark in the manner of the Berkeley Segmentation Dataset: Martin,
//! Fowlkes & Malik, "Learning to detect natural image boundaries using local brightness, color,
//! and texture cues" (PAMI 2004) for the pixel correspondence and precision/recall, and
//! Arbeláez, Maire, Fowlkes & Malik, "Contour detection and hierarchical image segmentation"
//! (PAMI 2011; the BSDS500 `bench` code, `evaluation_bdry_image.m`).
//!
//! Per image and threshold: the soft map is thresholded (`value >= t`), thinned to one pixel
//! (MATLAB `bwmorph(.., 'thin', Inf)`, [`super::thin::thin_mask`]) and its pixels are matched
//! one-to-one to truth boundary pixels within `max_dist_frac x diagonal` pixels (Euclidean,
//! distance `<=` the radius). BSDS's `correspondPixels` solves a min-cost assignment with a
//! large outlier cost; here a maximum-cardinality matching ([`super::matching`]) gives the same
//! counts (see there), preferring nearer pairs. Images are not padded: pixels only match inside
//! the image, and thinning treats outside pixels as background.
//!
//! **The truth is thinned too** (when thinning is on). BSDS's human boundaries are thin by
//! construction; camsim's `boundary.any` is a 4-connected staircase, and thinning would remove
//! its corner pixels from any prediction (about 20 % of a typical frame's truth), which could
//! then never be recalled: the truth fed back as a prediction scored F 0.889. With both thinned
//! by the same (idempotent) thinning, a prediction equal to the truth scores F = 1, and every
//! removed truth pixel is an 8-neighbour of a kept one.
//!
//! **Thresholds.** [`soft_edge_eval`] uses `k / (n + 1)` of the map's scale (BSDS);
//! [`soft_edge_eval_at`] takes the thresholds, e.g. the levels of a quantised map from
//! [`level_thresholds`], so that a map with few or small levels (0/1 in an 8-bit PNG, a 16-bit
//! map below 1 % of full scale) is swept over its own operating points instead of scoring 0.
//!
//! Dataset scores (ODS, OIS, AP, per-cause recall) are in [`super::edge_summary`].

use super::error::MetricsError;
use super::matching::{UNMATCHED, match_candidates};
use super::pr::PrCounts;
use super::pr::{OperatingPoint, curve_of, max_f_interpolated};
use super::thin::thin_mask;
use rayon::prelude::*;

/// Options of the boundary benchmark (BSDS500 `boundaryBench` defaults).
#[derive(Clone, Debug, PartialEq)]
pub struct EdgeBenchmarkOptions {
    /// Matching radius as a fraction of the image diagonal `sqrt(W^2 + H^2)` (default 0.0075,
    /// BSDS500's `maxDist`; 6 px at 640x480).
    pub max_dist_frac: f64,
    /// Number of thresholds of a soft map, `t_k = k / (n + 1)` for `k = 1..=n` (default 99,
    /// BSDS's `nthresh`: 0.01, 0.02, .., 0.99).
    pub thresholds: usize,
    /// Divide the soft map by its largest finite value before thresholding (default true), so
    /// thresholds are fractions of the image's maximum. BSDS uses the map as given (a PNG / 255),
    /// which is `false` for a map already in `[0, 1]`.
    pub normalise_by_max: bool,
    /// Thin each thresholded map, and the truth, before matching (default true, BSDS's
    /// `thinpb`; see the module docs for why the truth is thinned too).
    pub thin: bool,
}

impl Default for EdgeBenchmarkOptions {
    fn default() -> Self {
        Self {
            max_dist_frac: 0.0075,
            thresholds: 99,
            normalise_by_max: true,
            thin: true,
        }
    }
}

/// A named subset of the truth boundary (e.g. the depth, normal, instance or albedo layer) whose
/// recall is reported separately; its pixels outside the truth union are ignored.
#[derive(Clone, Copy, Debug)]
pub struct CauseMask<'a> {
    /// Name carried into the results.
    pub name: &'a str,
    /// `width * height` flags, row-major, true on the cause's boundary pixels.
    pub mask: &'a [bool],
}

/// Result of BSDS's `correspondPixels` on one pair of binary maps.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PixelCorrespondence {
    /// Matched / all predicted pixels and matched / all truth pixels.
    pub counts: PrCounts,
    /// Per pixel (row-major): a predicted pixel that is matched.
    pub pred_matched: Vec<bool>,
    /// Per pixel (row-major): a truth pixel that is matched.
    pub truth_matched: Vec<bool>,
}

/// Per-image benchmark counts at every threshold (what BSDS writes to `*_ev1.txt`, plus causes).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EdgeImageEval {
    /// Matching radius used, in pixels.
    pub max_dist_px: f64,
    /// Thresholds, increasing.
    pub thresholds: Vec<f64>,
    /// Counts per threshold (`counts[k]` at `thresholds[k]`).
    pub counts: Vec<PrCounts>,
    /// Names of the cause masks, in the order given.
    pub cause_names: Vec<String>,
    /// Truth pixels of each cause (inside the truth union).
    pub cause_truth_pixels: Vec<usize>,
    /// `cause_matched[k][c]`: truth pixels of cause `c` matched at threshold `k`.
    pub cause_matched: Vec<Vec<usize>>,
    /// This image's best F on its own curve (BSDS's per-image `maxF`, interpolated).
    pub best: OperatingPoint,
    /// Index of the first threshold with the largest F (the one OIS uses).
    pub ois_index: usize,
}

/// Matching radius in pixels for an image: `max_dist_frac * sqrt(width^2 + height^2)`.
pub fn max_dist_px(width: usize, height: usize, max_dist_frac: f64) -> f64 {
    max_dist_frac * ((width as f64).powi(2) + (height as f64).powi(2)).sqrt()
}

/// BSDS `correspondPixels`: one-to-one correspondence between predicted and truth boundary
/// pixels within `max_dist_px` (Euclidean, inclusive). Maps are row-major `width * height`.
/// Returns `None` when a map's length is not `width * height`, the image has `2^32 - 1` or
/// more pixels, or the radius is negative or not finite.
pub fn correspond_pixels(
    pred: &[bool],
    truth: &[bool],
    width: usize,
    height: usize,
    max_dist_px: f64,
) -> Option<PixelCorrespondence> {
    let n = width.checked_mul(height).filter(|&n| n < u32::MAX as usize)?;
    if pred.len() != n || truth.len() != n || !(max_dist_px >= 0.0 && max_dist_px.is_finite()) {
        return None;
    }
    let tr = TruthIndex::new(truth);
    let offsets = disc_offsets(max_dist_px);
    let pred_px: Vec<u32> = (0..n as u32).filter(|&i| pred[i as usize]).collect();
    let (ml, mr) = match_pixels(&pred_px, &tr, width, height, &offsets);
    let mut out = PixelCorrespondence {
        counts: PrCounts::default(),
        pred_matched: vec![false; n],
        truth_matched: vec![false; n],
    };
    for (k, &r) in ml.iter().enumerate() {
        if r != UNMATCHED {
            out.pred_matched[pred_px[k] as usize] = true;
        }
    }
    for (k, &l) in mr.iter().enumerate() {
        if l != UNMATCHED {
            out.truth_matched[tr.pixels[k] as usize] = true;
        }
    }
    let matched = ml.iter().filter(|&&r| r != UNMATCHED).count();
    out.counts = PrCounts {
        matched_pred: matched,
        pred: pred_px.len(),
        matched_truth: matched,
        truth: tr.pixels.len(),
    };
    Some(out)
}

/// Evaluates a soft boundary map (`f32` per pixel, higher = more boundary; 0, negative and
/// non-finite values are never boundary) against a binary truth map at
/// `options.thresholds` thresholds. A pixel is predicted at threshold `t` when
/// `value >= t * max` (`normalise_by_max`) or `value >= t`, and `value > 0`. Thresholds run in
/// parallel. Errors when a map's length is not `width * height`.
pub fn soft_edge_eval(
    map: &[f32],
    truth: &[bool],
    causes: &[CauseMask<'_>],
    width: usize,
    height: usize,
    options: &EdgeBenchmarkOptions,
) -> Result<EdgeImageEval, MetricsError> {
    let n = check_sizes(map.len(), truth, causes, width, height)?;
    let n_thr = options.thresholds.max(1);
    let thresholds: Vec<f64> = (1..=n_thr).map(|k| k as f64 / (n_thr + 1) as f64).collect();
    let max = map.iter().filter(|v| v.is_finite()).fold(0.0f32, |m, &v| m.max(v));
    let scale = if options.normalise_by_max && max > 0.0 {
        max as f64
    } else {
        1.0
    };
    evaluate_with(n, truth, causes, width, height, options, &thresholds, |t, i| {
        let v = map[i];
        v.is_finite() && v > 0.0 && v as f64 >= t * scale
    })
}

/// Like [`soft_edge_eval`] at the given absolute `thresholds` (increasing, in the map's
/// units; `options.thresholds` and `normalise_by_max` are not used): a pixel is predicted at
/// `t` when `value >= t` and `value > 0`. Errors when a map's length is not `width * height`
/// or `thresholds` is empty, not finite or not increasing.
pub fn soft_edge_eval_at(
    map: &[f32],
    truth: &[bool],
    causes: &[CauseMask<'_>],
    width: usize,
    height: usize,
    options: &EdgeBenchmarkOptions,
    thresholds: &[f64],
) -> Result<EdgeImageEval, MetricsError> {
    let n = check_sizes(map.len(), truth, causes, width, height)?;
    if thresholds.is_empty() || !thresholds.iter().all(|t| t.is_finite()) || thresholds.windows(2).any(|w| w[0] >= w[1])
    {
        return Err(MetricsError::Thresholds(thresholds.to_vec()));
    }
    evaluate_with(n, truth, causes, width, height, options, thresholds, |t, i| {
        let v = map[i];
        v.is_finite() && v > 0.0 && v as f64 >= t
    })
}

/// The thresholds that sweep a quantised map over its own levels. `levels` are the distinct
/// positive finite values of the map (over every image of a dataset, any order, duplicates
/// allowed). With at most `n` distinct levels, each level is a threshold (every operating
/// point the map has, a binary map giving one); with more, the `n` thresholds
/// `k / (n + 1) x` the largest level, `k = 1..=n` (BSDS's `k / 100` of full scale for a map
/// that reaches full scale). Empty when there is no positive level.
pub fn level_thresholds(levels: &[f32], n: usize) -> Vec<f64> {
    let mut l: Vec<f64> = levels
        .iter()
        .filter(|v| v.is_finite() && **v > 0.0)
        .map(|&v| v as f64)
        .collect();
    l.sort_by(f64::total_cmp);
    l.dedup();
    let n = n.max(1);
    match l.last() {
        None => Vec::new(),
        Some(_) if l.len() <= n => l,
        Some(&max) => (1..=n).map(|k| k as f64 / (n + 1) as f64 * max).collect(),
    }
}

/// Evaluates a binary boundary map (true = boundary) against a binary truth map: one curve
/// point at threshold 0.5. Errors when a map's length is not `width * height`.
pub fn evaluate_binary_edges(
    map: &[bool],
    truth: &[bool],
    causes: &[CauseMask<'_>],
    width: usize,
    height: usize,
    options: &EdgeBenchmarkOptions,
) -> Result<EdgeImageEval, MetricsError> {
    let n = check_sizes(map.len(), truth, causes, width, height)?;
    evaluate_with(n, truth, causes, width, height, options, &[0.5], |_, i| map[i])
}
/// Checks map sizes; returns `width * height`.
fn check_sizes(
    map_len: usize,
    truth: &[bool],
    causes: &[CauseMask<'_>],
    width: usize,
    height: usize,
) -> Result<usize, MetricsError> {
    let n = width
        .checked_mul(height)
        .filter(|&n| n < u32::MAX as usize)
        .ok_or(MetricsError::ImageTooLarge { width, height })?;
    if map_len != n || truth.len() != n {
        return Err(MetricsError::MapSize {
            map: map_len,
            truth: truth.len(),
            width,
            height,
            expected: n,
        });
    }
    if let Some(c) = causes.iter().find(|c| c.mask.len() != n) {
        return Err(MetricsError::CauseMaskSize {
            name: c.name.to_string(),
            len: c.mask.len(),
            expected: n,
        });
    }
    Ok(n)
}

/// Shared per-image loop: `predicted(t, i)` says whether pixel `i` is boundary at threshold `t`.
#[allow(clippy::too_many_arguments)]
fn evaluate_with(
    n: usize,
    truth: &[bool],
    causes: &[CauseMask<'_>],
    width: usize,
    height: usize,
    options: &EdgeBenchmarkOptions,
    thresholds: &[f64],
    predicted: impl Fn(f64, usize) -> bool + Sync,
) -> Result<EdgeImageEval, MetricsError> {
    let radius = max_dist_px(width, height, options.max_dist_frac);
    if !(radius >= 0.0 && radius.is_finite()) {
        return Err(MetricsError::Radius(radius));
    }
    let thinned_truth;
    let truth = if options.thin {
        let mut t = truth.to_vec();
        thin_mask(&mut t, width, height);
        thinned_truth = t;
        &thinned_truth[..]
    } else {
        truth
    };
    let tr = TruthIndex::new(truth);
    let offsets = disc_offsets(radius);
    let cause_total: Vec<usize> = causes
        .iter()
        .map(|c| tr.pixels.iter().filter(|&&p| c.mask[p as usize]).count())
        .collect();
    let per_threshold: Vec<(PrCounts, Vec<usize>)> = thresholds
        .par_iter()
        .map(|&t| {
            let mut mask: Vec<bool> = (0..n).map(|i| predicted(t, i)).collect();
            if options.thin {
                thin_mask(&mut mask, width, height);
            }
            let pred_px: Vec<u32> = (0..n as u32).filter(|&i| mask[i as usize]).collect();
            let (ml, mr) = match_pixels(&pred_px, &tr, width, height, &offsets);
            let matched = ml.iter().filter(|&&r| r != UNMATCHED).count();
            let mut cm = vec![0usize; causes.len()];
            for (k, &l) in mr.iter().enumerate() {
                if l != UNMATCHED {
                    let p = tr.pixels[k] as usize;
                    for (c, cause) in causes.iter().enumerate() {
                        cm[c] += cause.mask[p] as usize;
                    }
                }
            }
            let counts = PrCounts {
                matched_pred: matched,
                pred: pred_px.len(),
                matched_truth: matched,
                truth: tr.pixels.len(),
            };
            (counts, cm)
        })
        .collect();
    let (counts, cause_matched): (Vec<PrCounts>, Vec<Vec<usize>>) = per_threshold.into_iter().unzip();
    let curve = curve_of(thresholds, &counts);
    let (best, _, _) = max_f_interpolated(&curve);
    let mut ois_index = 0;
    for (k, p) in curve.iter().enumerate() {
        if p.f > curve[ois_index].f {
            ois_index = k;
        }
    }
    Ok(EdgeImageEval {
        max_dist_px: radius,
        thresholds: thresholds.to_vec(),
        counts,
        cause_names: causes.iter().map(|c| c.name.to_string()).collect(),
        cause_truth_pixels: cause_total,
        cause_matched,
        best,
        ois_index,
    })
}

/// Truth boundary pixels and a per-pixel index into them.
struct TruthIndex {
    /// Row-major indices of the truth pixels.
    pixels: Vec<u32>,
    /// Per pixel: index into `pixels`, or `UNMATCHED`.
    id: Vec<u32>,
}

impl TruthIndex {
    fn new(truth: &[bool]) -> Self {
        let mut id = vec![UNMATCHED; truth.len()];
        let mut pixels = Vec::new();
        for (i, &t) in truth.iter().enumerate() {
            if t {
                id[i] = pixels.len() as u32;
                pixels.push(i as u32);
            }
        }
        Self { pixels, id }
    }
}

/// Integer offsets `(dx, dy)` with `dx^2 + dy^2 <= r^2`, by increasing distance (ties by `dy`,
/// then `dx`).
fn disc_offsets(radius_px: f64) -> Vec<(i32, i32)> {
    let ri = radius_px.floor().min(4096.0) as i32;
    let r2 = radius_px * radius_px;
    let mut v: Vec<(i32, i32)> = Vec::new();
    for dy in -ri..=ri {
        for dx in -ri..=ri {
            if (dx * dx + dy * dy) as f64 <= r2 {
                v.push((dx, dy));
            }
        }
    }
    v.sort_by_key(|&(dx, dy)| (dx * dx + dy * dy, dy, dx));
    v
}

/// Matches predicted pixels (row-major indices) to truth pixels within the disc `offsets`.
/// Candidates are generated offset by offset, so globally in increasing distance, which is the
/// order the greedy seed and each pixel's adjacency take; the smaller of the two sets is the
/// one scanned and the matcher's left side. Returns (pred -> truth, truth -> pred).
fn match_pixels(
    pred_px: &[u32],
    tr: &TruthIndex,
    width: usize,
    height: usize,
    offsets: &[(i32, i32)],
) -> (Vec<u32>, Vec<u32>) {
    let mut cands: Vec<(u32, u32)> = Vec::new();
    if pred_px.is_empty() || tr.pixels.is_empty() {
        return (vec![UNMATCHED; pred_px.len()], vec![UNMATCHED; tr.pixels.len()]);
    }
    if pred_px.len() <= tr.pixels.len() {
        scan_disc(pred_px, &tr.id, width, height, offsets, |k, t| cands.push((k, t)));
        let m = match_candidates(pred_px.len(), tr.pixels.len(), &cands);
        (m.left_to_right, m.right_to_left)
    } else {
        // Truth is the smaller side: scan from it and make it Hopcroft-Karp's left side, so
        // the searches start only from the few unmatched truth pixels.
        let mut pred_id = vec![UNMATCHED; tr.id.len()];
        for (k, &p) in pred_px.iter().enumerate() {
            pred_id[p as usize] = k as u32;
        }
        scan_disc(&tr.pixels, &pred_id, width, height, offsets, |t, k| cands.push((t, k)));
        let m = match_candidates(tr.pixels.len(), pred_px.len(), &cands);
        (m.right_to_left, m.left_to_right)
    }
}

/// For each offset in order, for each source pixel `src[k]`, calls `emit(k, id)` where the
/// pixel at that offset is inside the image and has `dst_id != UNMATCHED`.
fn scan_disc(
    src: &[u32],
    dst_id: &[u32],
    width: usize,
    height: usize,
    offsets: &[(i32, i32)],
    mut emit: impl FnMut(u32, u32),
) {
    let (w, h) = (width as i32, height as i32);
    let xy: Vec<(i32, i32)> = src
        .iter()
        .map(|&p| ((p as usize % width) as i32, (p as usize / width) as i32))
        .collect();
    for &(dx, dy) in offsets {
        for (k, &(px, py)) in xy.iter().enumerate() {
            let (x, y) = (px + dx, py + dy);
            if x >= 0 && y >= 0 && x < w && y < h {
                let id = dst_id[y as usize * width + x as usize];
                if id != UNMATCHED {
                    emit(k as u32, id);
                }
            }
        }
    }
}

#[cfg(test)]
#[path = "edges_tests.rs"]
mod tests;
