//! Dataset summary of the boundary benchmark, as the BSDS500 `collect_eval_bdry.m` (Arbeláez,
//! Maire, Fowlkes & Malik, "Contour detection and hierarchical image segmentation", PAMI 2011):
//! per-image counts from [`super::edges`] are summed over images per threshold; ODS is the best
//! F on that summed curve, searched on the straight line between consecutive curve points (100
//! steps, BSDS's `maxF`, so the ODS threshold is interpolated); OIS sums each image's counts at
//! its own best discrete threshold (first maximum of F); AP is BSDS's area: precision
//! interpolated linearly in recall at recall `0, 0.01, .., 1` (0 outside the curve's recall
//! range), summed and multiplied by 0.01, with duplicate recall values represented by their
//! first (lowest-threshold) point as modern MATLAB's `unique` does; a curve with fewer than two
//! distinct recalls (e.g. a binary map) has AP 0. Per-cause recall is reported on the same
//! curve. Pure data: no images or borders.

use super::edges::EdgeImageEval;
use super::error::MetricsError;
pub use super::pr::{OperatingPoint, average_precision_bsds, max_f_interpolated};
use super::pr::{PrCounts, PrScore, curve_of};

/// Recall of one boundary cause over a dataset.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CauseRecall {
    /// Cause name.
    pub name: String,
    /// Truth pixels of the cause, summed over images.
    pub truth_pixels: usize,
    /// Fraction of them matched at the ODS operating point (interpolated between the two
    /// thresholds the ODS point lies between, with the ODS weights).
    pub recall_at_ods: f64,
    /// Fraction matched at each threshold.
    pub recall_curve: Vec<f64>,
}

/// Dataset-level boundary scores.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EdgeBenchmark {
    /// Number of images aggregated.
    pub images: usize,
    /// Optimal dataset scale: best F on the summed curve (BSDS `maxF`, interpolated threshold).
    pub ods: OperatingPoint,
    /// Optimal image scale: counts summed at each image's best threshold.
    pub ois: PrScore,
    /// Average precision, BSDS's 101-point interpolated area (see the module docs).
    pub ap: f64,
    /// The summed precision/recall curve, one point per threshold.
    pub curve: Vec<OperatingPoint>,
    /// Counts summed over images, per threshold.
    pub counts: Vec<PrCounts>,
    /// Recall of each cause (empty when no causes were given).
    pub causes: Vec<CauseRecall>,
}

/// Aggregates per-image evaluations into ODS, OIS, AP, the summed curve and cause recalls.
/// All images must have the same number of thresholds and of causes (errors otherwise); the
/// thresholds and cause names of the first image are reported. No images gives the default.
pub fn edge_benchmark(images: &[EdgeImageEval]) -> Result<EdgeBenchmark, MetricsError> {
    let Some(first) = images.first() else {
        return Ok(EdgeBenchmark::default());
    };
    let (n_thr, n_cause) = (first.thresholds.len(), first.cause_names.len());
    let mut counts = vec![PrCounts::default(); n_thr];
    let mut ois = PrCounts::default();
    let mut cause_matched = vec![vec![0usize; n_cause]; n_thr];
    let mut cause_total = vec![0usize; n_cause];
    for (k, im) in images.iter().enumerate() {
        if im.thresholds.len() != n_thr
            || im.counts.len() != n_thr
            || im.cause_names.len() != n_cause
            || im.cause_truth_pixels.len() != n_cause
            || im.cause_matched.len() != n_thr
        {
            return Err(MetricsError::EdgeShape(k));
        }
        for t in 0..n_thr {
            counts[t].add(&im.counts[t]);
            for (acc, v) in cause_matched[t].iter_mut().zip(&im.cause_matched[t]) {
                *acc += v;
            }
        }
        for (acc, v) in cause_total.iter_mut().zip(&im.cause_truth_pixels) {
            *acc += v;
        }
        if let Some(best) = im.counts.get(im.ois_index) {
            ois.add(best);
        }
    }
    let curve = curve_of(&first.thresholds, &counts);
    let (ods, lo, d) = max_f_interpolated(&curve);
    let recall: Vec<f64> = curve.iter().map(|p| p.recall).collect();
    let precision: Vec<f64> = curve.iter().map(|p| p.precision).collect();
    let causes = (0..n_cause)
        .map(|c| {
            let recall_curve: Vec<f64> = (0..n_thr)
                .map(|t| super::pr::ratio(cause_matched[t][c], cause_total[c]))
                .collect();
            CauseRecall {
                name: first.cause_names[c].clone(),
                truth_pixels: cause_total[c],
                recall_at_ods: lerp_at(&recall_curve, lo, d),
                recall_curve,
            }
        })
        .collect();
    Ok(EdgeBenchmark {
        images: images.len(),
        ods,
        ois: ois.score(),
        ap: average_precision_bsds(&recall, &precision),
        curve,
        counts,
        causes,
    })
}

/// `v[lo] (1 - d) + v[lo + 1] d`, with `v[lo]` alone when `d == 0` or `lo + 1` is out of range.
fn lerp_at(v: &[f64], lo: usize, d: f64) -> f64 {
    match (v.get(lo), v.get(lo + 1)) {
        (Some(&a), Some(&b)) if d != 0.0 => a * (1.0 - d) + b * d,
        (Some(&a), _) => a,
        _ => 0.0,
    }
}

#[cfg(test)]
#[path = "edge_summary_tests.rs"]
mod tests;
