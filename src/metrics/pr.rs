//! Precision, recall and F-measure from match counts, precision/recall curves and their
//! summaries (best F, average precision), shared by the detector metrics.
//!
//! Counts follow the Berkeley boundary benchmark (Martin, Fowlkes & Malik, PAMI 2004;
//! Arbeláez et al., PAMI 2011, `collect_eval_bdry.m`): precision = matched predictions /
//! predictions, recall = matched truth items / truth items, F = 2PR / (P + R), and every ratio
//! with a zero denominator is 0 (so an empty prediction has precision 0, not 1, and F is 0 when
//! P + R = 0).
//!
//! Curves come in two kinds. A *threshold sweep* ([`OperatingPoint`], [`curve_of`]) has one
//! point per threshold of a soft map (BSDS); its summaries are [`max_f_interpolated`] (BSDS
//! `maxF`) and [`average_precision_bsds`]. A *ranked list* ([`ranked_pr_curve`]) has one point
//! per detection taken in decreasing score order, each flagged as a true or a false positive by
//! the task's matching (PASCAL VOC, COCO); its AP is [`average_precision`] with the
//! interpolation named by [`ApInterpolation`]. No images or borders are involved.

/// Match counts of one comparison (or a sum over several). Predicted and truth sides are kept
/// apart because they differ when one side is matched against several truths (BSDS) or when
/// matching is not one-to-one; with one-to-one matching `matched_pred == matched_truth`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PrCounts {
    /// Predictions matched to a truth item (true positives on the prediction side).
    pub matched_pred: usize,
    /// All predictions.
    pub pred: usize,
    /// Truth items matched to a prediction (true positives on the truth side).
    pub matched_truth: usize,
    /// All truth items.
    pub truth: usize,
}

/// Precision, recall and F-measure, each a fraction in `[0, 1]`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PrScore {
    /// Matched predictions / predictions (0 when there are no predictions).
    pub precision: f64,
    /// Matched truth items / truth items (0 when there is no truth).
    pub recall: f64,
    /// Harmonic mean 2PR / (P + R) (0 when P + R = 0).
    pub f: f64,
}

impl PrCounts {
    /// Precision `matched_pred / pred`, 0 when `pred == 0` (BSDS convention).
    pub fn precision(&self) -> f64 {
        ratio(self.matched_pred, self.pred)
    }

    /// Recall `matched_truth / truth`, 0 when `truth == 0` (BSDS convention).
    pub fn recall(&self) -> f64 {
        ratio(self.matched_truth, self.truth)
    }

    /// F-measure of [`Self::precision`] and [`Self::recall`].
    pub fn f(&self) -> f64 {
        f_measure(self.precision(), self.recall())
    }

    /// Precision, recall and F together.
    pub fn score(&self) -> PrScore {
        let (precision, recall) = (self.precision(), self.recall());
        PrScore {
            precision,
            recall,
            f: f_measure(precision, recall),
        }
    }

    /// Adds `other`'s counts to these (dataset aggregation sums counts, not ratios).
    pub fn add(&mut self, other: &PrCounts) {
        self.matched_pred += other.matched_pred;
        self.pred += other.pred;
        self.matched_truth += other.matched_truth;
        self.truth += other.truth;
    }
}

impl PrScore {
    /// Score from a precision and a recall (F computed by [`f_measure`]).
    pub fn new(precision: f64, recall: f64) -> Self {
        Self {
            precision,
            recall,
            f: f_measure(precision, recall),
        }
    }
}

/// `num / den` as f64, 0 when `den == 0`.
pub fn ratio(num: usize, den: usize) -> f64 {
    if den == 0 { 0.0 } else { num as f64 / den as f64 }
}

/// F-measure `2 P R / (P + R)`; 0 when `P + R` is 0 or not finite.
pub fn f_measure(precision: f64, recall: f64) -> f64 {
    let s = precision + recall;
    if s > 0.0 && s.is_finite() {
        2.0 * precision * recall / s
    } else {
        0.0
    }
}

/// One point of a precision/recall curve.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct OperatingPoint {
    /// Threshold (a fraction of the map's maximum with `normalise_by_max`; 0.5 for binary maps).
    pub threshold: f64,
    /// Precision in `[0, 1]`.
    pub precision: f64,
    /// Recall in `[0, 1]`.
    pub recall: f64,
    /// F-measure in `[0, 1]`.
    pub f: f64,
}

/// BSDS `maxF`: the best F on `curve`, checking its first point and 100 evenly spaced points
/// (both ends included) on each segment between consecutive points, with threshold,
/// precision and recall interpolated linearly. Returns the point, the segment's first index
/// and the weight `d` of the segment's second point (value = `v[lo] (1 - d) + v[lo + 1] d`).
pub fn max_f_interpolated(curve: &[OperatingPoint]) -> (OperatingPoint, usize, f64) {
    let Some(first) = curve.first() else {
        return (OperatingPoint::default(), 0, 0.0);
    };
    let mut best = OperatingPoint {
        f: f_measure(first.precision, first.recall),
        ..*first
    };
    let (mut lo, mut wd) = (0, 0.0);
    for i in 1..curve.len() {
        let (a, b) = (&curve[i - 1], &curve[i]);
        for s in 0..100 {
            let d = s as f64 / 99.0;
            let r = b.recall * d + a.recall * (1.0 - d);
            let p = b.precision * d + a.precision * (1.0 - d);
            let f = f_measure(p, r);
            if f > best.f {
                best = OperatingPoint {
                    threshold: b.threshold * d + a.threshold * (1.0 - d),
                    precision: p,
                    recall: r,
                    f,
                };
                (lo, wd) = (i - 1, d);
            }
        }
    }
    (best, lo, wd)
}

/// BSDS500 average precision: precision interpolated linearly in recall at recall
/// `0, 0.01, .., 1`, 0 outside the curve's recall range, summed and multiplied by 0.01. Points
/// with equal recall are represented by the first one (MATLAB `unique`); fewer than two
/// distinct recalls give 0. Non-finite points are skipped.
pub fn average_precision_bsds(recall: &[f64], precision: &[f64]) -> f64 {
    let mut pts: Vec<(f64, f64, usize)> = recall
        .iter()
        .zip(precision)
        .enumerate()
        .filter(|(_, (r, p))| r.is_finite() && p.is_finite())
        .map(|(k, (&r, &p))| (r, p, k))
        .collect();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.2.cmp(&b.2)));
    pts.dedup_by(|later, earlier| later.0 == earlier.0);
    if pts.len() < 2 {
        return 0.0;
    }
    let (r_min, r_max) = (pts[0].0, pts[pts.len() - 1].0);
    let mut sum = 0.0;
    for k in 0..=100 {
        let r = k as f64 / 100.0;
        if r < r_min || r > r_max {
            continue;
        }
        let j = pts.partition_point(|p| p.0 <= r).clamp(1, pts.len() - 1);
        let (a, b) = (pts[j - 1], pts[j]);
        let w = (r - a.0) / (b.0 - a.0);
        sum += a.1 + (b.1 - a.1) * w;
    }
    sum * 0.01
}

/// Curve points from per-threshold counts (`thresholds[i]` with `counts[i]`; the shorter
/// length wins).
pub fn curve_of(thresholds: &[f64], counts: &[PrCounts]) -> Vec<OperatingPoint> {
    thresholds
        .iter()
        .zip(counts)
        .map(|(&threshold, c)| {
            let s = c.score();
            OperatingPoint {
                threshold,
                precision: s.precision,
                recall: s.recall,
                f: s.f,
            }
        })
        .collect()
}

/// A precision/recall curve over a ranked list of detections: point `k` is the state after the
/// `k + 1` highest-scoring detections.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RankedPrCurve {
    /// Detection scores in decreasing order (ties keep their input order).
    pub scores: Vec<f64>,
    /// Precision `tp_k / (k + 1)` after each detection, in `[0, 1]`.
    pub precision: Vec<f64>,
    /// Recall `tp_k / truth` after each detection, in `[0, 1]` (0 when there is no truth).
    pub recall: Vec<f64>,
    /// Truth items (the recall denominator; COCO leaves out crowd and ignored ones).
    pub truth: usize,
}

/// How [`average_precision`] interpolates a ranked curve. Every method first makes precision
/// monotone: the interpolated precision at recall `r` is the largest precision at any recall
/// `>= r` (the "envelope").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ApInterpolation {
    /// All-point: the exact area under the envelope, summed over the recall steps (PASCAL VOC
    /// 2010 and later, devkit `VOCap`; Everingham et al., IJCV 2015, section 4.2).
    #[default]
    AllPoint,
    /// 101-point: the mean of the envelope at recall `0, 0.01, .., 1`, taken at the first curve
    /// point whose recall is `>= r` and 0 where the curve never reaches `r` (COCO,
    /// `cocoeval.py` `accumulate`, `np.searchsorted(rc, recThrs, side='left')`).
    Coco101,
    /// 11-point: the mean of the envelope at recall `0, 0.1, .., 1` (PASCAL VOC 2007,
    /// Everingham et al., IJCV 2010, section 4.2).
    Voc11,
}

/// The ranked precision/recall curve of detections with `scores` and match flags `is_match`
/// (true positive or false positive, decided by the task's matching) against `truth` truth
/// items. Detections are taken in decreasing score order; ties keep their input order (a
/// stable sort, as COCO's `mergesort`). Non-finite scores rank last (NaN after -inf). The
/// shorter of the two slices sets the number of detections.
pub fn ranked_pr_curve(scores: &[f64], is_match: &[bool], truth: usize) -> RankedPrCurve {
    let n = scores.len().min(is_match.len());
    let mut order: Vec<usize> = (0..n).collect();
    let key = |i: usize| {
        if scores[i].is_nan() {
            f64::NEG_INFINITY
        } else {
            scores[i]
        }
    };
    order.sort_by(|&a, &b| {
        key(b)
            .total_cmp(&key(a))
            .then(scores[a].is_nan().cmp(&scores[b].is_nan()))
    });
    let mut tp = 0usize;
    let mut curve = RankedPrCurve {
        truth,
        ..Default::default()
    };
    for (k, &i) in order.iter().enumerate() {
        tp += usize::from(is_match[i]);
        curve.scores.push(scores[i]);
        curve.precision.push(ratio(tp, k + 1));
        curve.recall.push(ratio(tp, truth));
    }
    curve
}

/// Average precision of a ranked curve with the given interpolation; `None` when there is no
/// truth (AP is undefined: COCO reports -1, the VOC devkit NaN). No detections give 0.
pub fn average_precision(curve: &RankedPrCurve, interpolation: ApInterpolation) -> Option<f64> {
    if curve.truth == 0 {
        return None;
    }
    let (rc, mut pr) = (&curve.recall, curve.precision.clone());
    for i in (0..pr.len().saturating_sub(1)).rev() {
        pr[i] = pr[i].max(pr[i + 1]);
    }
    // The envelope at recall r: the first point with recall >= r (recall never decreases).
    let at = |r: f64| {
        let i = rc.partition_point(|&x| x < r);
        pr.get(i).copied().unwrap_or(0.0)
    };
    Some(match interpolation {
        ApInterpolation::AllPoint => {
            let mut sum = 0.0;
            let mut prev = 0.0;
            for (i, &r) in rc.iter().enumerate() {
                if r != prev {
                    sum += (r - prev) * pr[i];
                    prev = r;
                }
            }
            sum
        }
        // numpy's linspace(0, 1, 101): k * 0.01, the last point exactly 1.
        ApInterpolation::Coco101 => {
            (0..=100)
                .map(|k| at(if k == 100 { 1.0 } else { k as f64 * 0.01 }))
                .sum::<f64>()
                / 101.0
        }
        ApInterpolation::Voc11 => (0..=10).map(|k| at(k as f64 / 10.0)).sum::<f64>() / 11.0,
    })
}

#[cfg(test)]
#[path = "pr_tests.rs"]
mod tests;
