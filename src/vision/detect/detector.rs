//! Sliding-window detection (N. Dalal and B. Triggs, CVPR 2005, section 6.4; P. Felzenszwalb
//! et al., PAMI 2010, section 7): the image's HOG pyramid is built once, every category's
//! model scores every window at every level, windows above a raw-score threshold become
//! object boxes (the window shrunk by its context margin, clipped to the image), greedy
//! non-maximum suppression at IoU 0.5 removes duplicates within each category, and the best
//! 100 detections of the image by calibrated score are kept (COCO's `maxDets`).
//!
//! Models plug in through [`WindowScorer`]: the root-filter [`CategoryModel`] here, the
//! part-based model of [`super`]'s part files later; both see the same pyramid.

use super::crops::window_object;
use super::crops::{LabelledBox, box_iou};
use super::nms::{Detection, nms, nms_indices, sort_by_score};
use super::pyramid::HogPyramid;
use super::window_model::{CategoryModel, DetectorModel, clip_box};
use crate::vision::rgb::RgbImage32;

/// How [`detect`] turns scores into detections.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DetectOptions {
    /// Windows with a raw (SVM) score `<=` this are dropped. Default `-1.0`: the negative
    /// margin, below which the SVM was trained to put background (Felzenszwalb et al.'s
    /// hard-negative threshold), low enough for AP's full recall range.
    pub min_raw_score: f64,
    /// Greedy NMS drops a detection whose IoU with a better one of its category is above
    /// this. Default `0.5` (Felzenszwalb et al. and the PASCAL VOC detectors).
    pub nms_iou: f64,
    /// Detections kept per image after NMS, best calibrated scores first. Default `100`
    /// (COCO's largest `maxDets`).
    pub max_detections: usize,
    /// Windows per category kept before NMS (the best raw scores), bounding NMS's quadratic
    /// cost on cluttered images. Default `3000`.
    pub max_candidates: usize,
    /// After each category's NMS, a detection whose IoU with a better-scoring detection of
    /// *another* category is above this is dropped (one object, one label: the calibrated
    /// probabilities make the categories' scores comparable). Default `0.5`; `1.0` keeps
    /// every category's detections (COCO scores categories independently).
    pub cross_category_iou: f64,
}

impl Default for DetectOptions {
    fn default() -> Self {
        Self {
            min_raw_score: -1.0,
            nms_iou: 0.5,
            max_detections: 100,
            max_candidates: 3000,
            cross_category_iou: 0.5,
        }
    }
}

/// A model that scores windows of a HOG pyramid for one category: returns its detections
/// before non-maximum suppression (raw score above `opts.min_raw_score`, calibrated `score`,
/// COCO boxes clipped to the image), at most `opts.max_candidates`, in a deterministic order.
pub trait WindowScorer: Sync {
    /// The category the model detects.
    fn category(&self) -> &str;
    /// Candidate detections in `pyr` (see the trait doc).
    fn detect(&self, pyr: &HogPyramid, opts: &DetectOptions) -> Vec<Detection>;
}

impl WindowScorer for CategoryModel {
    fn category(&self) -> &str {
        &self.name
    }

    fn detect(&self, pyr: &HogPyramid, opts: &DetectOptions) -> Vec<Detection> {
        let mut candidates = self.candidates(pyr, opts.min_raw_score);
        // Best raw scores first; stable, so equal scores keep pyramid order.
        candidates.sort_by(|a, b| b.raw_score.total_cmp(&a.raw_score));
        candidates.truncate(opts.max_candidates);
        if let Some(reg) = &self.regressor {
            // Box regression after NMS on the windows' own boxes (the refined boxes meet
            // NMS again in `detect_with`): only the survivors pay for the regression.
            let boxes: Vec<[f64; 4]> = candidates.iter().map(|c| c.object_box).collect();
            let scores: Vec<f64> = candidates.iter().map(|c| c.raw_score).collect();
            let kept = nms_indices(&boxes, &scores, opts.nms_iou);
            let window_px = self.shape.window_px(pyr.cell_px);
            let mut row = Vec::new();
            candidates = kept
                .into_iter()
                .map(|i| {
                    let mut c = candidates[i];
                    row.clear();
                    pyr.levels[c.level]
                        .map
                        .window(c.bx, c.by, self.root.w_blocks, self.root.h_blocks, &mut row);
                    let window = pyr.block_to_image_box(c.level, c.bx, c.by, self.root.w_blocks, self.root.h_blocks);
                    let p = window_object(window, window_px, self.context_fraction);
                    c.object_box = clip_box(reg.refine(&row, p), pyr.image_width, pyr.image_height);
                    c
                })
                .collect();
        }
        candidates
            .into_iter()
            .filter(|c| c.object_box[2] > 0.0 && c.object_box[3] > 0.0)
            .map(|c| Detection {
                category: self.name.clone(),
                bbox: c.object_box,
                score: self.platt.probability(c.raw_score),
                raw_score: c.raw_score,
            })
            .collect()
    }
}

/// Detections of `scorers` in one pyramid: each scorer's candidates, greedy NMS per category
/// at `opts.nms_iou` (over all the scorers of a category together: a category's aspect
/// components compete by calibrated score, as in Felzenszwalb et al.'s mixture models), the
/// best `opts.max_detections` by calibrated score (ties: raw score, then scorer order).
/// Deterministic for any thread count.
pub fn detect_with(scorers: &[&dyn WindowScorer], pyr: &HogPyramid, opts: &DetectOptions) -> Vec<Detection> {
    let mut all = Vec::new();
    for s in scorers {
        // Each scorer's own NMS first bounds the joint NMS's input; it keeps what the joint
        // one would (a box suppressed within its scorer is suppressed by the same box).
        all.extend(nms(s.detect(pyr, opts), opts.nms_iou));
    }
    let mut all = nms(all, opts.nms_iou);
    sort_by_score(&mut all);
    if opts.cross_category_iou < 1.0 {
        let mut kept: Vec<Detection> = Vec::with_capacity(all.len());
        for d in all {
            let covered = kept
                .iter()
                .any(|k| k.category != d.category && box_iou(k.bbox, d.bbox) > opts.cross_category_iou);
            if !covered {
                kept.push(d);
            }
        }
        all = kept;
    }
    all.truncate(opts.max_detections);
    all
}

/// Detections of a root-filter model in a pyramid built with its settings.
pub fn detect_in_pyramid(model: &DetectorModel, pyr: &HogPyramid, opts: &DetectOptions) -> Vec<Detection> {
    let scorers: Vec<&dyn WindowScorer> = model.categories.iter().map(|c| c as &dyn WindowScorer).collect();
    detect_with(&scorers, pyr, opts)
}

/// Detections of `model` in `image`: the HOG pyramid once ([`DetectorModel::pyramid_options`]),
/// then [`detect_in_pyramid`]. Boxes are COCO `[x, y, w, h]` in `image`'s pixels.
pub fn detect(model: &DetectorModel, image: &RgbImage32, opts: &DetectOptions) -> Vec<Detection> {
    let pyr = HogPyramid::build(image, &model.hog, &model.pyramid_options());
    detect_in_pyramid(model, &pyr, opts)
}

/// Which detections of `category` are true positives at `iou_threshold` (PASCAL VOC's and
/// COCO's greedy rule): detections in decreasing score order each take the unmatched object
/// of the category with the highest IoU `>= iou_threshold`; a detection without one (or of
/// another category) is false. Returns one flag per detection, in `dets`' order, and the
/// number of objects of the category.
pub fn match_detections(
    dets: &[Detection],
    objects: &[LabelledBox],
    category: &str,
    iou_threshold: f64,
) -> (Vec<bool>, usize) {
    let truth: Vec<[f64; 4]> = objects
        .iter()
        .filter(|o| o.category == category)
        .map(|o| o.bbox)
        .collect();
    let mut order: Vec<usize> = (0..dets.len()).collect();
    order.sort_by(|&a, &b| dets[b].score.total_cmp(&dets[a].score).then(a.cmp(&b)));
    let mut taken = vec![false; truth.len()];
    let mut hit = vec![false; dets.len()];
    for i in order {
        if dets[i].category != category {
            continue;
        }
        let mut best = (iou_threshold, None);
        for (j, t) in truth.iter().enumerate() {
            let v = box_iou(dets[i].bbox, *t);
            if !taken[j] && v >= best.0 {
                best = (v, Some(j));
            }
        }
        if let (_, Some(j)) = best {
            taken[j] = true;
            hit[i] = true;
        }
    }
    (hit, truth.len())
}

#[cfg(test)]
#[path = "detector_tests.rs"]
pub(crate) mod tests;
