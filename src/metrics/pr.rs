//! Precision, recall and F-measure from match counts, shared by the detector metrics.
//!
//! Conventions follow the Berkeley boundary benchmark (Martin, Fowlkes & Malik, PAMI 2004;
//! Arbeláez et al., PAMI 2011, `collect_eval_bdry.m`): precision = matched predictions /
//! predictions, recall = matched truth items / truth items, F = 2PR / (P + R), and every ratio
//! with a zero denominator is 0 (so an empty prediction has precision 0, not 1, and F is 0 when
//! P + R = 0). No images or borders are involved.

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_to_scores() {
        // 3 of 4 predictions and 3 of 6 truth items: P = 0.75, R = 0.5, F = 0.6 (exact in f64
        // up to rounding, hence 1e-12).
        let c = PrCounts {
            matched_pred: 3,
            pred: 4,
            matched_truth: 3,
            truth: 6,
        };
        let s = c.score();
        assert!((s.precision - 0.75).abs() < 1e-12);
        assert!((s.recall - 0.5).abs() < 1e-12);
        assert!((s.f - 0.6).abs() < 1e-12);
        let empty = PrCounts::default().score();
        assert_eq!((empty.precision, empty.recall, empty.f), (0.0, 0.0, 0.0));
        let mut sum = c;
        sum.add(&c);
        assert_eq!(sum.pred, 8);
        assert_eq!(sum.matched_truth, 6);
    }
}
