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
//! Dataset scores (ODS, OIS, AP, per-cause recall) are in [`super::edge_summary`].

use super::edge_summary::{OperatingPoint, curve_of, max_f_interpolated};
use super::matching::{UNMATCHED, match_candidates};
use super::pr::PrCounts;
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
    /// Thin each thresholded map before matching (default true, BSDS's `thinpb`).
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
pub fn evaluate_soft_edges(
    map: &[f32],
    truth: &[bool],
    causes: &[CauseMask<'_>],
    width: usize,
    height: usize,
    options: &EdgeBenchmarkOptions,
) -> Result<EdgeImageEval, String> {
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

/// Evaluates a binary boundary map (true = boundary) against a binary truth map: one curve
/// point at threshold 0.5. Errors when a map's length is not `width * height`.
pub fn evaluate_binary_edges(
    map: &[bool],
    truth: &[bool],
    causes: &[CauseMask<'_>],
    width: usize,
    height: usize,
    options: &EdgeBenchmarkOptions,
) -> Result<EdgeImageEval, String> {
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
) -> Result<usize, String> {
    let n = width
        .checked_mul(height)
        .filter(|&n| n < u32::MAX as usize)
        .ok_or_else(|| format!("image size {width}x{height} is too large"))?;
    if map_len != n || truth.len() != n {
        return Err(format!(
            "edge map has {map_len} and truth {} pixels, expected {width}x{height} = {n}",
            truth.len()
        ));
    }
    if let Some(c) = causes.iter().find(|c| c.mask.len() != n) {
        return Err(format!(
            "cause mask '{}' has {} pixels, expected {n}",
            c.name,
            c.mask.len()
        ));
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
) -> Result<EdgeImageEval, String> {
    let radius = max_dist_px(width, height, options.max_dist_frac);
    if !(radius >= 0.0 && radius.is_finite()) {
        return Err(format!("matching radius {radius} px is not valid"));
    }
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
mod tests {
    use super::*;

    fn mask(w: usize, h: usize, px: &[(usize, usize)]) -> Vec<bool> {
        let mut m = vec![false; w * h];
        for &(x, y) in px {
            m[y * w + x] = true;
        }
        m
    }

    #[test]
    fn shifted_line_matches_within_radius_only() {
        let (w, h) = (40, 50);
        let truth: Vec<_> = (5..46).map(|y| (10, y)).collect();
        let t = mask(w, h, &truth);
        // Shifted by 1 px (< 2 px radius): all 41 pixels match.
        let p1 = mask(w, h, &truth.iter().map(|&(x, y)| (x + 1, y)).collect::<Vec<_>>());
        let c = correspond_pixels(&p1, &t, w, h, 2.0).unwrap();
        assert_eq!(
            c.counts,
            PrCounts {
                matched_pred: 41,
                pred: 41,
                matched_truth: 41,
                truth: 41
            }
        );
        assert!(c.truth_matched.iter().zip(&t).all(|(m, t)| m == t));
        // Shifted by 3 px (> 2 px): nothing matches.
        let p3 = mask(w, h, &truth.iter().map(|&(x, y)| (x + 3, y)).collect::<Vec<_>>());
        let c = correspond_pixels(&p3, &t, w, h, 2.0).unwrap();
        assert_eq!((c.counts.matched_pred, c.counts.pred), (0, 41));
        // Exactly at the radius (2 px) counts: BSDS's test is distance <= radius.
        let p2 = mask(w, h, &truth.iter().map(|&(x, y)| (x + 2, y)).collect::<Vec<_>>());
        assert_eq!(correspond_pixels(&p2, &t, w, h, 2.0).unwrap().counts.matched_pred, 41);
    }

    #[test]
    fn one_to_one_and_maximum_cardinality() {
        let (w, h) = (60, 30);
        // Two predictions next to one truth pixel: one match, P = 1/2, R = 1.
        let t = mask(w, h, &[(10, 10)]);
        let p = mask(w, h, &[(10, 10), (11, 10)]);
        let c = correspond_pixels(&p, &t, w, h, 1.5).unwrap();
        assert_eq!(
            c.counts,
            PrCounts {
                matched_pred: 1,
                pred: 2,
                matched_truth: 1,
                truth: 1
            }
        );
        assert!(
            c.pred_matched[10 * w + 10],
            "the nearer (coincident) prediction is chosen"
        );
        // Truth row y = 10, x = 5..=44; prediction shifted by (+1, +1). Nearest-first greedy
        // matches 39 straight-down pairs and strands truth (5,10) and pred (45,11); the maximum
        // matching pairs every pred (x+1, 11) with truth (x, 10) (distance sqrt 2 <= 1.5) via a
        // 79-vertex augmenting path: all 40 must match.
        let truth: Vec<_> = (5..45).map(|x| (x, 10)).collect();
        let t = mask(w, h, &truth);
        let p = mask(w, h, &truth.iter().map(|&(x, y)| (x + 1, y + 1)).collect::<Vec<_>>());
        let c = correspond_pixels(&p, &t, w, h, 1.5).unwrap();
        assert_eq!(c.counts.matched_pred, 40);
        // Bad sizes and radii are errors, not panics.
        assert!(correspond_pixels(&p, &t[1..], w, h, 1.5).is_none());
        assert!(correspond_pixels(&p, &t, w, h, f64::NAN).is_none());
    }
    #[test]
    fn thinning_makes_a_thick_soft_ridge_precise() {
        // A Gaussian ridge (sigma 1.5 px) centred on column 20, full height; truth is column 20.
        // At threshold 0.1 of the max the band is 7 px wide (|dx| <= 3, exp(-9/4.5) = 0.135),
        // so without thinning one-to-one matching gives P = 40/280 = 1/7; thinning leaves a
        // single column, so P = 1. Thinning a band of width 7 also erodes each end of the
        // resulting line by about (7 - 1) / 2 = 3 px (as MATLAB's `thin` does on a rectangle),
        // so R is about 34/40 = 0.85; 0.8 allows one more pixel per end.
        let (w, h) = (40, 40);
        let map: Vec<f32> = (0..w * h)
            .map(|i| {
                let dx = (i % w) as f32 - 20.0;
                (-dx * dx / (2.0 * 1.5 * 1.5)).exp()
            })
            .collect();
        let truth = mask(w, h, &(0..h).map(|y| (20, y)).collect::<Vec<_>>());
        let base = EdgeBenchmarkOptions {
            max_dist_frac: 2.0 / (w as f64 * 2f64.sqrt()),
            ..Default::default()
        };
        let thin = evaluate_soft_edges(&map, &truth, &[], w, h, &base).unwrap();
        let thick =
            evaluate_soft_edges(&map, &truth, &[], w, h, &EdgeBenchmarkOptions { thin: false, ..base }).unwrap();
        let k = 9; // threshold 0.10
        assert!((thin.thresholds[k] - 0.10).abs() < 1e-12);
        assert_eq!(thick.counts[k].pred, 7 * 40);
        assert!(thick.counts[k].precision() < 0.2);
        assert!(thin.counts[k].precision() > 0.99, "{:?}", thin.counts[k]);
        assert!(thin.counts[k].recall() > 0.8, "{:?}", thin.counts[k]);
    }
}
