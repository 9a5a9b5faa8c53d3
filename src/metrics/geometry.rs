//! Two-view geometry metrics: homography corner error and accuracy at pixel thresholds
//! (SuperPoint, DeTone, Malisiewicz & Rabinovich, CVPRW 2018, "homography estimation" table:
//! mean distance between the four image corners mapped by the estimated and the true
//! homography, correct when `<= epsilon`, epsilon in {1, 3, 5} px), putative-match precision
//! and recall against a true mapping, RANSAC inlier-mask precision/recall, and success rates
//! over random seeds.
//!
//! Pixel frame: pixel centres at integers, top-left pixel `(0, 0)`, x right, y down. A
//! homography is a [`crate::geometry::Homography`] mapping image A's pixels to image B's
//! (`q = H p`, then divide by `q.z`, [`Homography::apply`]). No image borders are involved
//! except the default corners.

use glam::{DVec2, Vec2};

use super::error::MetricsError;
use super::pr::PrCounts;
use crate::geometry::Homography;

/// The four image corners `(0, 0), (W - 1, 0), (W - 1, H - 1), (0, H - 1)` in pixels (the
/// centres of the corner pixels, as SuperPoint's evaluation uses).
pub fn image_corner_points(width: usize, height: usize) -> [DVec2; 4] {
    let (x1, y1) = (width.saturating_sub(1) as f64, height.saturating_sub(1) as f64);
    [
        DVec2::new(0.0, 0.0),
        DVec2::new(x1, 0.0),
        DVec2::new(x1, y1),
        DVec2::new(0.0, y1),
    ]
}

/// Mean over `corners` of the distance between the corner mapped by `estimated` and by
/// `truth`, pixels. `None` when there are no corners or either homography sends a corner to
/// infinity (a failed estimate).
pub fn corner_error(estimated: &Homography, truth: &Homography, corners: &[DVec2]) -> Option<f64> {
    if corners.is_empty() {
        return None;
    }
    let mut sum = 0.0;
    for &c in corners {
        let (e, t) = (estimated.apply(c)?, truth.apply(c)?);
        sum += (e.x - t.x).hypot(e.y - t.y);
    }
    let mean = sum / corners.len() as f64;
    mean.is_finite().then_some(mean)
}

/// Options of [`homography_accuracy`].
#[derive(Clone, Debug, PartialEq)]
pub struct HomographyAccuracyOptions {
    /// Corner-error thresholds, pixels (default `[1, 3, 5]`, SuperPoint's epsilons).
    pub thresholds_px: Vec<f64>,
}

impl Default for HomographyAccuracyOptions {
    fn default() -> Self {
        Self {
            thresholds_px: vec![1.0, 3.0, 5.0],
        }
    }
}

/// Homography estimation accuracy over image pairs.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HomographyAccuracy {
    /// Pairs evaluated.
    pub pairs: usize,
    /// Pairs whose estimate failed (`None` or non-finite error).
    pub failures: usize,
    /// The thresholds, pixels.
    pub thresholds_px: Vec<f64>,
    /// Per threshold: fraction of all pairs (failures included, as incorrect) with corner error
    /// `<=` the threshold (0 when there are no pairs).
    pub fraction_correct: Vec<f64>,
    /// Mean corner error of the non-failed pairs, pixels (0 when none).
    pub mean_error_px: f64,
    /// Median corner error of the non-failed pairs, pixels (mean of the middle two for an even
    /// count; 0 when none).
    pub median_error_px: f64,
}

/// Summarises per-pair corner errors ([`corner_error`]; `None` = failure).
pub fn homography_accuracy(errors_px: &[Option<f64>], options: &HomographyAccuracyOptions) -> HomographyAccuracy {
    let ok = finite_sorted(errors_px);
    let n = errors_px.len();
    HomographyAccuracy {
        pairs: n,
        failures: n - ok.len(),
        thresholds_px: options.thresholds_px.clone(),
        fraction_correct: options
            .thresholds_px
            .iter()
            .map(|&t| super::pr::ratio(ok.partition_point(|&e| e <= t), n))
            .collect(),
        mean_error_px: mean(&ok),
        median_error_px: median(&ok),
    }
}

/// Options of [`match_precision_recall`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MatchEvalOptions {
    /// A match `(a, b)` is correct when `|map(a) - b| <= eps_px` in image B, pixels (default 3,
    /// the usual HPatches / SuperPoint tolerance).
    pub eps_px: f64,
}

impl Default for MatchEvalOptions {
    fn default() -> Self {
        Self { eps_px: 3.0 }
    }
}

/// Precision and recall of putative matches.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MatchScore {
    /// Distinct putative matches given (a repeated index pair counts once).
    pub matches: usize,
    /// Repeated index pairs left out of `matches` (a duplicated row of `matches.csv`).
    pub duplicates: usize,
    /// Matches whose B point lies within `eps_px` of the true image of the A point.
    pub correct: usize,
    /// A keypoints with a true mapping that have at least one B keypoint within `eps_px` of
    /// their true image (the matches that were possible).
    pub possible: usize,
    /// Distinct A keypoints among the correct matches.
    pub recalled: usize,
    /// `correct / matches` (0 when no matches).
    pub precision: f64,
    /// `recalled / possible` (0 when nothing was possible).
    pub recall: f64,
}

/// Scores putative `matches` (index pairs into `keypoints_a`, `keypoints_b`) against the true
/// mapping `a_to_b` (`None` where the A point is not visible in B). Precision =
/// correct / matches; recall = distinct A keypoints correctly matched / A keypoints that have
/// a B keypoint within `eps_px` of their true image. A match with an out-of-range index or an
/// A point without a true mapping counts as incorrect. Repeated index pairs count once in both
/// (so duplicating correct matches cannot raise precision); `duplicates` says how many were
/// left out.
pub fn match_precision_recall(
    keypoints_a: &[Vec2],
    keypoints_b: &[Vec2],
    matches: &[(usize, usize)],
    a_to_b: impl Fn(Vec2) -> Option<Vec2>,
    options: &MatchEvalOptions,
) -> MatchScore {
    let eps = options.eps_px;
    let mapped: Vec<Option<Vec2>> = keypoints_a
        .iter()
        .map(|&p| a_to_b(p).filter(|q| q.is_finite()))
        .collect();
    let close =
        |q: Vec2, b: Vec2| ((q.x as f64 - b.x as f64).powi(2) + (q.y as f64 - b.y as f64).powi(2)).sqrt() <= eps;
    let mut distinct: Vec<(usize, usize)> = matches.to_vec();
    distinct.sort_unstable();
    distinct.dedup();
    let mut correct = 0;
    let mut hit = vec![false; keypoints_a.len()];
    for &(ia, ib) in &distinct {
        if let (Some(Some(q)), Some(&b)) = (mapped.get(ia), keypoints_b.get(ib))
            && close(*q, b)
        {
            correct += 1;
            hit[ia] = true;
        }
    }
    let valid: Vec<Vec2> = mapped.iter().map(|m| m.unwrap_or(Vec2::NAN)).collect();
    let mut has = vec![false; keypoints_a.len()];
    for (i, _, _) in super::matching::point_candidates(&valid, keypoints_b, eps) {
        has[i as usize] = true;
    }
    let possible = has.iter().filter(|&&v| v).count();
    let recalled = hit.iter().filter(|&&v| v).count();
    MatchScore {
        matches: distinct.len(),
        duplicates: matches.len() - distinct.len(),
        correct,
        possible,
        recalled,
        precision: super::pr::ratio(correct, distinct.len()),
        recall: super::pr::ratio(recalled, possible),
    }
}

/// Precision/recall counts of an estimated inlier mask against the true one: matched = both
/// true; precision = matched / estimated inliers, recall = matched / true inliers. Errors when
/// the masks differ in length.
pub fn inlier_counts(estimated: &[bool], truth: &[bool]) -> Result<PrCounts, MetricsError> {
    if estimated.len() != truth.len() {
        return Err(MetricsError::MaskLength {
            estimated: estimated.len(),
            truth: truth.len(),
        });
    }
    let both = estimated.iter().zip(truth).filter(|(e, t)| **e && **t).count();
    Ok(PrCounts {
        matched_pred: both,
        pred: estimated.iter().filter(|&&e| e).count(),
        matched_truth: both,
        truth: truth.iter().filter(|&&t| t).count(),
    })
}

/// Success of a randomised estimator over seeds.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SeedSummary {
    /// Runs (seeds) evaluated.
    pub runs: usize,
    /// Runs with a model error `<= threshold`.
    pub successes: usize,
    /// Runs without a model (`None` or non-finite error).
    pub failures: usize,
    /// `successes / runs` (0 when no runs).
    pub success_rate: f64,
    /// Mean model error of runs that produced one (0 when none), in the error's unit.
    pub mean_error: f64,
    /// Median model error of runs that produced one (0 when none).
    pub median_error: f64,
    /// Largest model error of runs that produced one (0 when none).
    pub max_error: f64,
}

/// Summarises per-seed model errors (`None` = no model) against a success threshold
/// (success when `error <= threshold`, in the error's unit).
pub fn seed_summary(errors: &[Option<f64>], threshold: f64) -> SeedSummary {
    let ok = finite_sorted(errors);
    let successes = ok.partition_point(|&e| e <= threshold);
    SeedSummary {
        runs: errors.len(),
        successes,
        failures: errors.len() - ok.len(),
        success_rate: super::pr::ratio(successes, errors.len()),
        mean_error: mean(&ok),
        median_error: median(&ok),
        max_error: ok.last().copied().unwrap_or(0.0),
    }
}

/// Finite values of `v`, sorted increasingly.
fn finite_sorted(v: &[Option<f64>]) -> Vec<f64> {
    let mut ok: Vec<f64> = v.iter().flatten().copied().filter(|e| e.is_finite()).collect();
    ok.sort_by(f64::total_cmp);
    ok
}

fn mean(v: &[f64]) -> f64 {
    if v.is_empty() {
        0.0
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}

/// Median of sorted `v` (0 when empty).
fn median(v: &[f64]) -> f64 {
    match v.len() {
        0 => 0.0,
        n if n % 2 == 1 => v[n / 2],
        n => 0.5 * (v[n / 2 - 1] + v[n / 2]),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const I: Homography = Homography::IDENTITY;

    #[test]
    fn translated_homography_corner_error_is_the_translation() {
        // H = translation by (3, 4): every corner moves 5 px, so the mean is 5 (exact in f64
        // up to rounding: 1e-12).
        let t = Homography([[1.0, 0.0, 3.0], [0.0, 1.0, 4.0], [0.0, 0.0, 1.0]]);
        let c = image_corner_points(640, 480);
        assert_eq!(c[2], DVec2::new(639.0, 479.0));
        assert!((corner_error(&t, &I, &c).unwrap() - 5.0).abs() < 1e-12);
        // Scaling H by any factor changes nothing (homogeneous).
        let t2 = Homography(t.0.map(|r| r.map(|v| v * -2.0)));
        assert!((corner_error(&t2, &I, &c).unwrap() - 5.0).abs() < 1e-12);
        // A homography that sends corner (0, 0) to infinity (third row (1, 0, 0) there: w = 0)
        // is a failure; so is a non-finite one.
        let bad = Homography([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]]);
        assert_eq!(corner_error(&bad, &I, &c), None);
        assert_eq!(corner_error(&Homography([[f64::NAN; 3]; 3]), &I, &c), None);
        // Accuracy: errors 0.5, 2, 5, 7 and a failure: <= 1: 1/5, <= 3: 2/5, <= 5: 3/5.
        let errs = [Some(0.5), Some(2.0), Some(5.0), Some(7.0), None];
        let a = homography_accuracy(&errs, &HomographyAccuracyOptions::default());
        assert_eq!(a.fraction_correct, vec![0.2, 0.4, 0.6]);
        assert_eq!((a.pairs, a.failures), (5, 1));
        assert!((a.mean_error_px - 3.625).abs() < 1e-12);
        assert!((a.median_error_px - 3.5).abs() < 1e-12);
    }

    #[test]
    fn match_precision_recall_by_hand() {
        // B = A shifted by (+10, 0). A keypoints 0..3; B keypoints: the true images of A0, A1
        // (A1's off by 2 px, within eps 3), and a stray point. A2's image has no B keypoint
        // within 3 px (nearest is 4 px away), A3 is not visible: possible = {A0, A1}.
        let ka = [(0.0, 0.0), (20.0, 0.0), (40.0, 0.0), (60.0, 0.0)].map(Vec2::from);
        let kb = [(10.0, 0.0), (30.0, 2.0), (54.0, 0.0)].map(Vec2::from);
        let map = |p: Vec2| (p.x < 50.0).then_some(p + Vec2::new(10.0, 0.0));
        // Matches: A0-B0 correct, A1-B1 correct, A2-B2 wrong (4 px), A0-B1 wrong, A3-B2 (no
        // mapping) wrong, A9 out of range wrong: precision 2/6, recall 2/2.
        let m = [(0, 0), (1, 1), (2, 2), (0, 1), (3, 2), (9, 0)];
        let s = match_precision_recall(&ka, &kb, &m, map, &MatchEvalOptions::default());
        assert_eq!((s.matches, s.correct, s.possible, s.recalled), (6, 2, 2, 2));
        assert!((s.precision - 2.0 / 6.0).abs() < 1e-12 && (s.recall - 1.0).abs() < 1e-12);
    }

    #[test]
    fn duplicated_correct_matches_do_not_raise_precision() {
        // The case: 1 correct and 1 wrong match (P = 0.50); the correct row repeated 8
        // more times gave P = 9/10 = 0.90. Repeated pairs count once: P stays 1/2, R 1/1.
        let ka = [(0.0, 0.0), (20.0, 0.0)].map(Vec2::from);
        let kb = [(10.0, 0.0), (60.0, 0.0)].map(Vec2::from);
        let map = |p: Vec2| Some(p + Vec2::new(10.0, 0.0));
        let mut m = vec![(0, 0), (1, 1)];
        let once = match_precision_recall(&ka, &kb, &m, map, &MatchEvalOptions::default());
        m.extend(std::iter::repeat_n((0, 0), 8));
        let s = match_precision_recall(&ka, &kb, &m, map, &MatchEvalOptions::default());
        assert_eq!((s.matches, s.correct, s.duplicates), (2, 1, 8));
        assert_eq!((s.precision, s.recall), (once.precision, once.recall));
        assert_eq!(s.precision, 0.5);
    }

    #[test]
    fn inliers_and_seeds() {
        let est = [true, true, false, true, false];
        let tru = [true, false, false, true, true];
        let c = inlier_counts(&est, &tru).unwrap();
        // Both true at 0 and 3: P = 2/3, R = 2/3.
        assert_eq!(
            c,
            PrCounts {
                matched_pred: 2,
                pred: 3,
                matched_truth: 2,
                truth: 3
            }
        );
        assert_eq!(
            inlier_counts(&est, &tru[1..]),
            Err(MetricsError::MaskLength { estimated: 5, truth: 4 })
        );
        // The message the eval reports.
        assert_eq!(
            inlier_counts(&est, &tru[1..]).unwrap_err().to_string(),
            "inlier masks differ in length: 5 estimated, 4 true"
        );
        let s = seed_summary(&[Some(0.1), Some(0.3), None, Some(2.0), Some(f64::NAN)], 0.5);
        assert_eq!((s.runs, s.successes, s.failures), (5, 2, 2));
        assert!((s.success_rate - 0.4).abs() < 1e-12);
        assert!((s.median_error - 0.3).abs() < 1e-12 && (s.max_error - 2.0).abs() < 1e-12);
        assert_eq!(seed_summary(&[], 1.0), SeedSummary::default());
    }
}
