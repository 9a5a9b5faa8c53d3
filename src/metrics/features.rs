//! Point-feature metrics: detection precision/recall against truth points with localisation
//! error statistics, and repeatability between two views (Mikolajczyk et al., "A comparison of
//! affine region detectors", IJCV 2005, in the point form with a pixel tolerance used by
//! HPatches, Balntas et al., CVPR 2017, and SuperPoint, DeTone et al., CVPRW 2018).
//!
//! Points are [`Vec2`]s in pixels, pixel centres at integers, top-left pixel `(0, 0)`, y down.
//! Matching is one-to-one within a radius, maximum cardinality with nearest pairs preferred
//! ([`super::matching::match_points_within`]: greedy by increasing distance, then augmented),
//! so counts are optimal and localisation errors come from near pairs. An image is the
//! rectangle `[-0.5, W - 0.5] x [-0.5, H - 0.5]` (the outer border of its pixels, as camsim's
//! truth uses); there is no other border handling.

use glam::Vec2;

use super::matching::match_points_within;
use super::pr::PrCounts;

/// Options of [`evaluate_points`].
#[derive(Clone, Debug, PartialEq)]
pub struct PointMatchOptions {
    /// Matching radii in pixels, each scored separately (default `[1.5, 3.0]`).
    pub radii_px: Vec<f64>,
    /// Increasing bin edges of the localisation-error histogram in pixels (default
    /// `0, 0.25, .., 3.0`, 12 bins).
    pub histogram_edges_px: Vec<f64>,
}

impl Default for PointMatchOptions {
    fn default() -> Self {
        Self {
            radii_px: vec![1.5, 3.0],
            histogram_edges_px: (0..=12).map(|k| k as f64 * 0.25).collect(),
        }
    }
}

/// Detection scores of predicted against truth points at one matching radius.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PointDetectionScore {
    /// Matching radius, pixels (a pair matches when its distance is `<=` this).
    pub radius_px: f64,
    /// Matched / all predicted points and matched / all truth points.
    pub counts: PrCounts,
    /// Matched predictions / predictions (0 when none).
    pub precision: f64,
    /// Matched truth points / truth points (0 when none).
    pub recall: f64,
    /// F-measure (0 when P + R = 0).
    pub f: f64,
    /// Mean distance of matched pairs, pixels (0 when none matched).
    pub mean_error_px: f64,
    /// Root-mean-square distance of matched pairs, pixels (0 when none matched).
    pub rms_error_px: f64,
    /// Sum of matched distances, pixels (kept so scores can be merged over images).
    pub error_sum_px: f64,
    /// Sum of squared matched distances, square pixels (for merging).
    pub error_sq_sum_px2: f64,
    /// Bin edges of `histogram`, pixels.
    pub histogram_edges_px: Vec<f64>,
    /// Matched distances per bin `[e_i, e_{i+1})`, the last bin closed `[e_{n-1}, e_n]`.
    pub histogram: Vec<usize>,
    /// Matched distances outside all bins (or all of them when the edges are not increasing).
    pub histogram_outside: usize,
}

impl PointDetectionScore {
    /// Adds another image's score at the same radius and bin edges (counts, sums and
    /// histograms add; ratios are recomputed). Histograms of different shapes are not added.
    pub fn merge(&mut self, other: &PointDetectionScore) {
        self.counts.add(&other.counts);
        self.error_sum_px += other.error_sum_px;
        self.error_sq_sum_px2 += other.error_sq_sum_px2;
        if self.histogram.len() == other.histogram.len() {
            for (a, b) in self.histogram.iter_mut().zip(&other.histogram) {
                *a += b;
            }
            self.histogram_outside += other.histogram_outside;
        }
        self.finish();
    }

    /// Recomputes precision, recall, F and error means from the counts and sums.
    fn finish(&mut self) {
        let s = self.counts.score();
        (self.precision, self.recall, self.f) = (s.precision, s.recall, s.f);
        let m = self.counts.matched_pred;
        (self.mean_error_px, self.rms_error_px) = if m == 0 {
            (0.0, 0.0)
        } else {
            (self.error_sum_px / m as f64, (self.error_sq_sum_px2 / m as f64).sqrt())
        };
    }
}

/// Scores `pred` against `truth` points: one-to-one matching within `radius_px` (see the
/// module docs), precision, recall, F, mean and RMS localisation error of matched pairs and
/// their error histogram over `histogram_edges_px`. Non-finite points never match (they still
/// count); a negative or non-finite radius matches nothing.
pub fn score_points(pred: &[Vec2], truth: &[Vec2], radius_px: f64, histogram_edges_px: &[f64]) -> PointDetectionScore {
    let (m, pairs) = match_points_within(pred, truth, radius_px);
    let edges_ok = histogram_edges_px.len() >= 2 && histogram_edges_px.windows(2).all(|w| w[0] < w[1]);
    let mut s = PointDetectionScore {
        radius_px,
        counts: PrCounts {
            matched_pred: m.pairs,
            pred: pred.len(),
            matched_truth: m.pairs,
            truth: truth.len(),
        },
        histogram_edges_px: histogram_edges_px.to_vec(),
        histogram: vec![0; if edges_ok { histogram_edges_px.len() - 1 } else { 0 }],
        ..Default::default()
    };
    for &(_, _, d) in &pairs {
        s.error_sum_px += d;
        s.error_sq_sum_px2 += d * d;
        match histogram_bin(histogram_edges_px, d) {
            Some(b) if edges_ok => s.histogram[b] += 1,
            _ => s.histogram_outside += 1,
        }
    }
    s.finish();
    s
}

/// [`score_points`] at each of `options.radii_px`.
pub fn evaluate_points(pred: &[Vec2], truth: &[Vec2], options: &PointMatchOptions) -> Vec<PointDetectionScore> {
    options
        .radii_px
        .iter()
        .map(|&r| score_points(pred, truth, r, &options.histogram_edges_px))
        .collect()
}

/// Bin of `v` among increasing `edges`: `[e_i, e_{i+1})`, last bin closed; `None` outside.
fn histogram_bin(edges: &[f64], v: f64) -> Option<usize> {
    let n = edges.len();
    if n < 2 || !(v >= edges[0] && v <= edges[n - 1]) {
        return None;
    }
    Some((edges.partition_point(|&e| e <= v) - 1).min(n - 2))
}

/// Options of [`repeatability`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RepeatabilityOptions {
    /// Largest distance in image B between a mapped A point and a B point that still counts as
    /// a correspondence, pixels (default 3, as HPatches' and SuperPoint's `epsilon = 3`).
    pub eps_px: f64,
}

impl Default for RepeatabilityOptions {
    fn default() -> Self {
        Self { eps_px: 3.0 }
    }
}

/// Repeatability of a detector between two views.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Repeatability {
    /// Points of A whose mapping into B exists and falls inside image B.
    pub visible_a: usize,
    /// Points of B whose mapping into A exists and falls inside image A.
    pub visible_b: usize,
    /// One-to-one correspondences between the visible points within `eps_px`.
    pub correspondences: usize,
    /// `correspondences / min(visible_a, visible_b)`, 0 when that minimum is 0.
    pub repeatability: f64,
}

/// Repeatability (Mikolajczyk et al. 2005) of points `a` in image A (`size_a = (W, H)`) and
/// `b` in image B: points are kept when their true mapping into the other image (`a_to_b`,
/// `b_to_a`; `None` where not visible) is finite and inside it; kept A points, mapped into B,
/// are matched one-to-one with kept B points within `eps_px` (distance measured in B only);
/// repeatability = matches / `min(kept A, kept B)`.
pub fn repeatability(
    a: &[Vec2],
    b: &[Vec2],
    size_a: (usize, usize),
    size_b: (usize, usize),
    a_to_b: impl Fn(Vec2) -> Option<Vec2>,
    b_to_a: impl Fn(Vec2) -> Option<Vec2>,
    options: &RepeatabilityOptions,
) -> Repeatability {
    let mapped_a: Vec<Vec2> = a
        .iter()
        .filter_map(|&p| a_to_b(p).filter(|&q| inside(q, size_b)))
        .collect();
    let visible_b: Vec<Vec2> = b
        .iter()
        .copied()
        .filter(|&p| b_to_a(p).is_some_and(|q| inside(q, size_a)))
        .collect();
    let (m, _) = match_points_within(&mapped_a, &visible_b, options.eps_px);
    let den = mapped_a.len().min(visible_b.len());
    Repeatability {
        visible_a: mapped_a.len(),
        visible_b: visible_b.len(),
        correspondences: m.pairs,
        repeatability: if den == 0 { 0.0 } else { m.pairs as f64 / den as f64 },
    }
}

/// Whether `p` is finite and inside `[-0.5, W - 0.5] x [-0.5, H - 0.5]`.
pub fn inside(p: Vec2, size: (usize, usize)) -> bool {
    let (x, y) = (p.x as f64, p.y as f64);
    x >= -0.5 && y >= -0.5 && x <= size.0 as f64 - 0.5 && y <= size.1 as f64 - 0.5
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn detection_counts_errors_and_histogram() {
        let truth = [(10.0, 10.0), (20.0, 20.0), (30.0, 30.0), (40.0, 40.0)].map(Vec2::from);
        // Errors 0.5 (3-4-5 scaled: (0.3, 0.4)), 1.0, 2.0, and one far false positive; the
        // truth at (40, 40) is missed. Two predictions near (10, 10) count once.
        let pred = [(10.3, 10.4), (10.9, 10.0), (21.0, 20.0), (30.0, 32.0), (60.0, 60.0)].map(Vec2::from);
        let edges = [0.0, 0.75, 1.5, 3.0];
        let s = score_points(&pred, &truth, 1.5, &edges);
        // At 1.5 px: (10,10) takes the 0.5 px one, (20,20) the 1.0 px one; (30,32) is 2 px.
        assert_eq!(
            s.counts,
            PrCounts {
                matched_pred: 2,
                pred: 5,
                matched_truth: 2,
                truth: 4
            }
        );
        assert!((s.precision - 0.4).abs() < 1e-12 && (s.recall - 0.5).abs() < 1e-12);
        // f32 inputs: errors exact to ~1e-6 px.
        assert!((s.mean_error_px - 0.75).abs() < 1e-5);
        assert!((s.rms_error_px - (1.25f64 / 2.0).sqrt()).abs() < 1e-5);
        assert_eq!(s.histogram, vec![1, 1, 0]);
        let s3 = score_points(&pred, &truth, 3.0, &edges);
        // At 3 px also (30,30)-(30,32); (10.9,10) has no free truth within 3 px.
        assert_eq!(s3.counts.matched_pred, 3);
        assert_eq!(s3.histogram, vec![1, 1, 1]);
        let mut merged = s.clone();
        merged.merge(&s);
        assert_eq!(merged.counts.pred, 10);
        assert!((merged.mean_error_px - 0.75).abs() < 1e-5);
        // Defaults and degenerate input.
        let v = evaluate_points(&pred, &truth, &PointMatchOptions::default());
        assert_eq!(v.len(), 2);
        assert_eq!(v[1].counts.matched_pred, 3);
        let e = score_points(&[], &[], 1.5, &[]);
        assert_eq!((e.precision, e.recall, e.mean_error_px), (0.0, 0.0, 0.0));
    }

    #[test]
    fn repeatability_by_hand() {
        // B is A shifted by (+5, 0); both images 20x10. A points: (2,2) -> (7,2) in B, B has
        // (7.5, 2) there: a correspondence. (18, 5) -> (23, 5), outside B: dropped. (10, 8) ->
        // (15, 8), no B point within 3 px (B's (15, 2) is 6 px away). B points: (7.5, 2) ->
        // (2.5, 2) in A, kept; (15, 2) -> (10, 2), kept; (1, 1) -> (-4, 1) outside A: dropped.
        // Kept A = 2, kept B = 2, correspondences 1: repeatability 1/2.
        let a = [(2.0, 2.0), (18.0, 5.0), (10.0, 8.0)].map(Vec2::from);
        let b = [(7.5, 2.0), (15.0, 2.0), (1.0, 1.0)].map(Vec2::from);
        let r = repeatability(
            &a,
            &b,
            (20, 10),
            (20, 10),
            |p| Some(p + Vec2::new(5.0, 0.0)),
            |p| Some(p - Vec2::new(5.0, 0.0)),
            &RepeatabilityOptions::default(),
        );
        assert_eq!(
            r,
            Repeatability {
                visible_a: 2,
                visible_b: 2,
                correspondences: 1,
                repeatability: 0.5
            }
        );
        // A mapping that is never visible gives zeros, not NaN.
        let r0 = repeatability(&a, &b, (20, 10), (20, 10), |_| None, |_| None, &Default::default());
        assert_eq!(r0.repeatability, 0.0);
    }
}
