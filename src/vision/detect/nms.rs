//! Detections and greedy non-maximum suppression (N. Dalal, "Finding People in Images and
//! Videos", PhD thesis, 2006, compares mean-shift and greedy NMS; P. Felzenszwalb et al., PAMI
//! 2010, section 7, and the PASCAL VOC detectors after them use the greedy rule): sort the
//! detections by score, keep the best, drop every remaining detection of the same category
//! whose IoU with a kept one exceeds the threshold, repeat. Categories never suppress each
//! other (the COCO evaluation scores each category alone).

use super::crops::box_iou;

/// One detection: a category, a COCO box `[x, y, w, h]` (image top-left corner at (0, 0),
/// pixels) and scores.
#[derive(Clone, Debug, PartialEq)]
pub struct Detection {
    /// Category (class name).
    pub category: String,
    /// COCO `[x, y, w, h]`, pixels.
    pub bbox: [f64; 4],
    /// Calibrated score: the probability that the detection is a true positive (Platt
    /// scaling of `raw_score`), comparable across categories.
    pub score: f64,
    /// The model's raw score (SVM decision value).
    pub raw_score: f64,
}

/// Greedy non-maximum suppression of one category's `boxes` by decreasing `scores` (ties: input
/// order): the indices kept, best first. A box is dropped when its IoU with a kept one is
/// `> iou`.
pub fn nms_indices(boxes: &[[f64; 4]], scores: &[f64], iou: f64) -> Vec<usize> {
    let mut order: Vec<usize> = (0..boxes.len()).collect();
    order.sort_by(|&a, &b| scores[b].total_cmp(&scores[a]).then(a.cmp(&b)));
    let mut kept: Vec<usize> = Vec::new();
    for i in order {
        if kept.iter().all(|&k| box_iou(boxes[k], boxes[i]) <= iou) {
            kept.push(i);
        }
    }
    kept
}

/// Greedy non-maximum suppression per category at IoU threshold `iou` (a detection is dropped
/// when its IoU with a better-scoring kept detection of its category is `> iou`). Returns the
/// kept detections by decreasing `score` (ties: by decreasing `raw_score`, then input order,
/// so the result is deterministic). `O(n^2)` in the detections of one category.
pub fn nms(mut dets: Vec<Detection>, iou: f64) -> Vec<Detection> {
    sort_by_score(&mut dets);
    let mut kept: Vec<Detection> = Vec::with_capacity(dets.len().min(256));
    // Indices into `kept` per category, so that a detection is compared with its own kind.
    let mut by_category: Vec<(String, Vec<usize>)> = Vec::new();
    for d in dets {
        let slot = match by_category.iter().position(|(c, _)| *c == d.category) {
            Some(i) => i,
            None => {
                by_category.push((d.category.clone(), Vec::new()));
                by_category.len() - 1
            }
        };
        let list = &mut by_category[slot].1;
        if list.iter().all(|&k| box_iou(kept[k].bbox, d.bbox) <= iou) {
            list.push(kept.len());
            kept.push(d);
        }
    }
    kept
}

/// Sorts by decreasing `score`, then decreasing `raw_score`; stable (input order breaks ties).
pub fn sort_by_score(dets: &mut [Detection]) {
    dets.sort_by(|a, b| b.score.total_cmp(&a.score).then(b.raw_score.total_cmp(&a.raw_score)));
}

#[cfg(test)]
#[path = "nms_tests.rs"]
mod tests;
