//! Circular regions (blobs) against truth discs by their overlap, the way region detectors
//! are scored (Mikolajczyk et al., "A comparison of affine region detectors", IJCV 2005: a
//! detection corresponds to a truth region when their overlap error `1 - IoU` is at most a
//! bound, 40 % or 50 %). Overlap, unlike a fixed pixel radius, scales with the region: a blob
//! of radius 20 px 4 px off centre is a good detection, a blob of radius 2 px is not.

use glam::DVec2;

use super::matching::{Matching, match_candidates};
use super::pr::PrCounts;

/// A circle: centre and radius, pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Circle {
    /// Centre, pixels (pixel centre `(0, 0)` at the top-left).
    pub centre_px: DVec2,
    /// Radius, pixels.
    pub radius_px: f64,
}

/// Area of the intersection of two circles, square pixels (exact, the lens formula).
pub fn intersection_area(a: Circle, b: Circle) -> f64 {
    let d = a.centre_px - b.centre_px;
    crate::math::circle_intersection_area(d.x.hypot(d.y), a.radius_px, b.radius_px)
}

/// Intersection over union of two circles, in `[0, 1]` (0 for degenerate circles).
pub fn circle_iou(a: Circle, b: Circle) -> f64 {
    let i = intersection_area(a, b);
    let union = std::f64::consts::PI * (a.radius_px.powi(2) + b.radius_px.powi(2)) - i;
    if union > 0.0 { i / union } else { 0.0 }
}

/// Detections scored against truth circles: counts and the matched pairs.
#[derive(Clone, Debug, Default)]
pub struct RegionScore {
    /// Matched detections and truths (one-to-one).
    pub counts: PrCounts,
    /// The matching, detections on the left.
    pub matching: Matching,
    /// IoU of each matched pair `(detection, truth, iou)`.
    pub pairs: Vec<(usize, usize, f64)>,
}

/// Matches `detections` to `truth` one-to-one where `IoU >= min_iou`, as many as possible,
/// preferring higher IoU (greedy by IoU, completed by augmenting paths).
pub fn score_regions(detections: &[Circle], truth: &[Circle], min_iou: f64) -> RegionScore {
    let mut candidates: Vec<(u32, u32, f64)> = Vec::new();
    for (i, d) in detections.iter().enumerate() {
        for (j, t) in truth.iter().enumerate() {
            let iou = circle_iou(*d, *t);
            if iou >= min_iou && iou > 0.0 {
                candidates.push((i as u32, j as u32, iou));
            }
        }
    }
    candidates.sort_by(|a, b| b.2.total_cmp(&a.2));
    let pairs_only: Vec<(u32, u32)> = candidates.iter().map(|c| (c.0, c.1)).collect();
    let matching = match_candidates(detections.len(), truth.len(), &pairs_only);
    let pairs: Vec<(usize, usize, f64)> = matching
        .left_to_right
        .iter()
        .enumerate()
        .filter(|(_, j)| **j != super::matching::UNMATCHED)
        .map(|(i, &j)| (i, j as usize, circle_iou(detections[i], truth[j as usize])))
        .collect();
    RegionScore {
        counts: PrCounts {
            matched_pred: matching.pairs,
            pred: detections.len(),
            matched_truth: matching.pairs,
            truth: truth.len(),
        },
        matching,
        pairs,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn c(x: f64, y: f64, r: f64) -> Circle {
        Circle {
            centre_px: DVec2::new(x, y),
            radius_px: r,
        }
    }

    #[test]
    fn intersection_of_circles_by_hand() {
        let pi = std::f64::consts::PI;
        assert_eq!(intersection_area(c(0.0, 0.0, 1.0), c(3.0, 0.0, 1.0)), 0.0);
        assert!((intersection_area(c(0.0, 0.0, 2.0), c(0.5, 0.0, 1.0)) - pi).abs() < 1e-12);
        // Two unit circles one radius apart: 2 pi / 3 - sqrt(3) / 2.
        let lens = 2.0 * pi / 3.0 - 3f64.sqrt() / 2.0;
        assert!((intersection_area(c(0.0, 0.0, 1.0), c(1.0, 0.0, 1.0)) - lens).abs() < 1e-12);
        assert!((circle_iou(c(1.0, 1.0, 3.0), c(1.0, 1.0, 3.0)) - 1.0).abs() < 1e-12);
        // Concentric r and 2r: IoU 1/4.
        assert!((circle_iou(c(0.0, 0.0, 1.0), c(0.0, 0.0, 2.0)) - 0.25).abs() < 1e-12);
    }

    #[test]
    fn overlap_scales_with_size_and_matching_is_one_to_one() {
        // 4 px off a radius-20 disc is a match at IoU 0.5; 4 px off a radius-2 disc is not.
        // Lens area 800 acos(0.1) - 2 sqrt(1584) = 1096.9 of 1256.6 each: IoU 0.7745.
        assert!((circle_iou(c(4.0, 0.0, 20.0), c(0.0, 0.0, 20.0)) - 0.7745).abs() < 1e-4);
        assert_eq!(circle_iou(c(4.0, 0.0, 2.0), c(0.0, 0.0, 2.0)), 0.0);
        let truth = [c(0.0, 0.0, 10.0), c(50.0, 0.0, 5.0)];
        let dets = [c(1.0, 0.0, 10.0), c(-1.0, 0.0, 9.0), c(50.0, 30.0, 5.0)];
        let s = score_regions(&dets, &truth, 0.5);
        assert_eq!((s.counts.matched_pred, s.counts.pred, s.counts.truth), (1, 3, 2));
        assert_eq!(s.pairs.len(), 1);
    }
}
