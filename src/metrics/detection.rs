//! Object-detection scoring: COCO's bounding-box metrics with `COCOeval`'s exact rules, and
//! PASCAL VOC's all-point average precision.
//!
//! [`evaluate`] follows pycocotools' `cocoeval.py` (Lin et al. 2014; the `COCOeval` class of
//! cocodataset/cocoapi, `iouType="bbox"`) step by step, so that its 12 summary numbers agree
//! with pycocotools on the same files (to rounding; `scripts/coco_eval_check.py` checks this):
//!
//! - **IoU** is `maskApi.c`'s `bbIou` on COCO `[x, y, w, h]` boxes (top-left *corner* at
//!   (0, 0), continuous coordinates): intersection / union, and for a crowd truth intersection /
//!   detection area ([`bbox_iou`]). A box's area in the IoU is `w * h`; the area used for the
//!   area ranges is the truth's `area` field (its mask's pixel count) and a detection's `w * h`
//!   (as `loadRes` sets it).
//! - **Per image and category** (`evaluateImg`), for each area range: truths that are crowds,
//!   flagged [`GtObject::ignore`], or whose `area` lies outside the range (both ends inclusive)
//!   are *ignored*; truths are stably sorted non-ignored first; detections are sorted by score,
//!   highest first (stable: ties keep their input order), and cut to the largest `max_dets`. For
//!   each IoU threshold `t`, every detection in turn takes the truth with the highest IoU
//!   `>= min(t, 1 - 1e-10)` that is not already matched (a crowd may be matched many times),
//!   stopping at the first ignored truth once it holds a non-ignored match. A detection matched
//!   to an ignored truth is ignored, as is an unmatched detection outside the area range.
//! - **Accumulation** (`accumulate`), per category, area range and `max_dets`: each image's first
//!   `max_dets` detections are pooled in image-id order and stably sorted by score; cumulative
//!   true and false positives (ignored detections count as neither) give recall `tp / n_gt` and
//!   precision `tp / (tp + fp + 2^-52)`, precision is made non-increasing from the right, and read
//!   at each recall threshold `r` at the first rank whose recall is `>= r` (0 beyond the last
//!   rank). Recall is the final recall. Both are -1 for a category without non-ignored truth.
//! - **Summary** (`summarize`): the mean of the entries that are not -1 (-1 if none), giving
//!   [`CocoSummary`]'s 12 numbers.
//!
//! One pycocotools quirk is not reproduced: it stores a match as the truth's annotation id, so
//! a truth with id 0 can never count as matched. camsim's ids start at 1, as COCO's do.
//!
//! `detection_voc::voc_ap` is PASCAL VOC's all-point AP.

use serde::{Deserialize, Serialize};
use std::cmp::Ordering;
use std::collections::{BTreeSet, HashMap};

pub use super::detection_summary::CocoSummary;

/// One ground-truth object as COCO's evaluation sees it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct GtObject {
    /// The COCO image id it belongs to.
    pub image_id: u64,
    /// Its COCO category id.
    pub category_id: u32,
    /// Box `[x, y, w, h]` in COCO coordinates (top-left corner of the image at (0, 0)), pixels.
    pub bbox: [f64; 4],
    /// COCO's `area`: the visible mask's pixel count; decides the area range.
    pub area: f64,
    /// COCO's crowd flag: ignored, and matched by IoU = intersection / detection area.
    pub iscrowd: bool,
    /// Ignored without being a crowd (COCO's `ignore`; [`crate::metrics::detection_breakdown`]
    /// sets it to score a subset of the truth). pycocotools overwrites the `ignore` key of a
    /// file with `iscrowd`, so `eval::coco_results::truth_objects` sets it to `false`.
    pub ignore: bool,
}

impl GtObject {
    /// Ignored in every area range: a crowd or flagged `ignore`.
    pub fn ignored(&self) -> bool {
        self.iscrowd || self.ignore
    }
}

/// One detection in the COCO results format (`image_id`, `category_id`, `bbox`, `score`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct DetectionResult {
    /// The COCO image id.
    pub image_id: u64,
    /// The COCO category id of the predicted class.
    pub category_id: u32,
    /// Box `[x, y, w, h]` in COCO coordinates, pixels.
    pub bbox: [f64; 4],
    /// Confidence; higher ranks first. Only the order matters to the metrics.
    pub score: f64,
}

/// What [`evaluate`] scores over. The default is `COCOeval`'s bbox parameters (`setDetParams`)
/// with every image and category.
#[derive(Clone, Debug, PartialEq)]
pub struct CocoParams {
    /// IoU thresholds; default 0.50:0.05:0.95, computed as `np.linspace(.5, .95, 10)`.
    pub iou_thresholds: Vec<f64>,
    /// Recall thresholds; default `np.linspace(0, 1, 101)`.
    pub recall_thresholds: Vec<f64>,
    /// Detections kept per image; default `[1, 10, 100]` (sorted by [`evaluate`]).
    pub max_dets: Vec<usize>,
    /// Named truth-area ranges `[min, max]` in pixels (inclusive); default `all` `[0, 1e10]`,
    /// `small` `[0, 32^2]`, `medium` `[32^2, 96^2]`, `large` `[96^2, 1e10]`.
    pub area_ranges: Vec<(String, [f64; 2])>,
    /// Categories scored; empty (the default) = every category id among the truths.
    pub category_ids: Vec<u32>,
    /// Images scored; empty (the default) = every image with a truth or a detection.
    /// Detections or truths on other images are left out.
    pub image_ids: Vec<u64>,
}

impl Default for CocoParams {
    fn default() -> Self {
        Self {
            iou_thresholds: linspace(0.5, 0.95, 10),
            recall_thresholds: linspace(0.0, 1.0, 101),
            max_dets: vec![1, 10, 100],
            area_ranges: vec![
                ("all".into(), [0.0, 1e10]),
                ("small".into(), [0.0, 1024.0]),
                ("medium".into(), [1024.0, 9216.0]),
                ("large".into(), [9216.0, 1e10]),
            ],
            category_ids: Vec::new(),
            image_ids: Vec::new(),
        }
    }
}

/// `num` evenly spaced values from `start` to `stop` inclusive, computed as `numpy.linspace`
/// does (`i * step + start`, the last value exactly `stop`), so thresholds compare equal to
/// pycocotools'.
pub fn linspace(start: f64, stop: f64, num: usize) -> Vec<f64> {
    if num < 2 {
        return vec![start; num];
    }
    let step = (stop - start) / (num - 1) as f64;
    let mut v: Vec<f64> = (0..num).map(|i| i as f64 * step + start).collect();
    v[num - 1] = stop;
    v
}

/// IoU of COCO boxes `[x, y, w, h]` as `maskApi.c`'s `bbIou` computes it: 0 without overlap,
/// intersection / union, or intersection / detection area when `crowd` (the truth is a crowd
/// region, which a detection may cover any part of).
pub fn bbox_iou(det: &[f64; 4], gt: &[f64; 4], crowd: bool) -> f64 {
    let da = det[2] * det[3];
    let ga = gt[2] * gt[3];
    let w = (det[2] + det[0]).min(gt[2] + gt[0]) - det[0].max(gt[0]);
    if w <= 0.0 {
        return 0.0;
    }
    let h = (det[3] + det[1]).min(gt[3] + gt[1]) - det[1].max(gt[1]);
    if h <= 0.0 {
        return 0.0;
    }
    let i = w * h;
    let u = if crowd { da } else { da + ga - i };
    i / u
}

/// Higher score first, NaN last, +0 and -0 equal: `np.argsort(-scores)`'s order.
pub(crate) fn by_score_desc(a: f64, b: f64) -> Ordering {
    match (a.is_nan(), b.is_nan()) {
        (false, false) => b.partial_cmp(&a).unwrap_or(Ordering::Equal),
        (x, y) => x.cmp(&y),
    }
}

/// Which accumulated quantity [`CocoEvaluation::summarize`] averages.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CocoStat {
    /// Interpolated precision over the recall thresholds (AP).
    Precision,
    /// Final recall (AR).
    Recall,
}

/// `COCOeval.eval` after `accumulate`: precision `[T x R x K x A x M]` and recall
/// `[T x K x A x M]` (IoU thresholds, recall thresholds, categories, area ranges, max_dets), -1
/// where a category has no non-ignored truth in an area range.
#[derive(Clone, Debug, PartialEq)]
pub struct CocoEvaluation {
    /// The parameters used, with image and category ids resolved (sorted, unique) and
    /// `max_dets` sorted.
    pub params: CocoParams,
    precision: Vec<f64>,
    recall: Vec<f64>,
}

impl CocoEvaluation {
    fn dims(&self) -> [usize; 5] {
        let p = &self.params;
        [
            p.iou_thresholds.len(),
            p.recall_thresholds.len(),
            p.category_ids.len(),
            p.area_ranges.len(),
            p.max_dets.len(),
        ]
    }

    /// Interpolated precision at IoU index `t`, recall-threshold index `r`, category index `k`
    /// (into `params.category_ids`), area index `a` and max_dets index `m`; -1 for no truth.
    pub fn precision(&self, t: usize, r: usize, k: usize, a: usize, m: usize) -> f64 {
        let [_, nr, nk, na, nm] = self.dims();
        self.precision[(((t * nr + r) * nk + k) * na + a) * nm + m]
    }

    /// Final recall at IoU index `t`, category `k`, area `a`, max_dets `m`; -1 for no truth.
    pub fn recall(&self, t: usize, k: usize, a: usize, m: usize) -> f64 {
        let [_, _, nk, na, nm] = self.dims();
        self.recall[((t * nk + k) * na + a) * nm + m]
    }

    /// pycocotools' `_summarize`: the mean of `stat` over the entries that are not -1 (-1 if
    /// none), at the IoU threshold equal to `iou` (every threshold when `None`), the area range
    /// labelled `area`, the `max_dets` equal to `max_det`, over `category` (index into
    /// `params.category_ids`) or all categories. A threshold, label or max_dets that is not in
    /// the parameters selects nothing and gives -1, as in pycocotools.
    pub fn summarize(
        &self,
        stat: CocoStat,
        iou: Option<f64>,
        area: &str,
        max_det: usize,
        category: Option<usize>,
    ) -> f64 {
        let p = &self.params;
        let [nt, nr, nk, _, _] = self.dims();
        let ts: Vec<usize> = (0..nt)
            .filter(|&t| iou.is_none_or(|v| p.iou_thresholds[t] == v))
            .collect();
        let ks: Vec<usize> = match category {
            Some(k) if k < nk => vec![k],
            Some(_) => Vec::new(),
            None => (0..nk).collect(),
        };
        let (Some(a), Some(m)) = (
            p.area_ranges.iter().position(|(l, _)| l == area),
            p.max_dets.iter().position(|&d| d == max_det),
        ) else {
            return -1.0;
        };
        let (mut sum, mut n) = (0.0, 0usize);
        for &t in &ts {
            for &k in &ks {
                match stat {
                    CocoStat::Precision => {
                        for r in 0..nr {
                            let v = self.precision(t, r, k, a, m);
                            if v > -1.0 {
                                sum += v;
                                n += 1;
                            }
                        }
                    }
                    CocoStat::Recall => {
                        let v = self.recall(t, k, a, m);
                        if v > -1.0 {
                            sum += v;
                            n += 1;
                        }
                    }
                }
            }
        }
        if n == 0 { -1.0 } else { sum / n as f64 }
    }

    fn summary_over(&self, k: Option<usize>) -> CocoSummary {
        use CocoStat::{Precision as P, Recall as R};
        let md = &self.params.max_dets;
        let m = |i: usize| md.get(i).copied().unwrap_or(usize::MAX);
        let s = |stat, iou, area, max_det| self.summarize(stat, iou, area, max_det, k);
        CocoSummary::from_array([
            s(P, None, "all", 100),
            s(P, Some(0.5), "all", m(2)),
            s(P, Some(0.75), "all", m(2)),
            s(P, None, "small", m(2)),
            s(P, None, "medium", m(2)),
            s(P, None, "large", m(2)),
            s(R, None, "all", m(0)),
            s(R, None, "all", m(1)),
            s(R, None, "all", m(2)),
            s(R, None, "small", m(2)),
            s(R, None, "medium", m(2)),
            s(R, None, "large", m(2)),
        ])
    }

    /// `COCOeval.summarize()`'s 12 numbers over every category.
    pub fn summary(&self) -> CocoSummary {
        self.summary_over(None)
    }

    /// The 12 numbers of one category, as pycocotools gives them with `params.catIds = [id]`;
    /// all -1 for a category that was not scored.
    pub fn summary_for(&self, category_id: u32) -> CocoSummary {
        let k = self.params.category_ids.iter().position(|&c| c == category_id);
        self.summary_over(Some(k.unwrap_or(usize::MAX)))
    }

    /// The precision/recall curve at the IoU threshold nearest `iou` (within 1e-9, else
    /// empty), area range `all` (the first), the largest max_dets: `(recall threshold,
    /// interpolated precision)` pairs for one category, or the mean over the categories that
    /// have truth (as the COCO analysis plots). Empty where no category has truth.
    pub fn pr_curve(&self, iou: f64, category_id: Option<u32>) -> Vec<(f64, f64)> {
        let p = &self.params;
        let [_, nr, nk, na, nm] = self.dims();
        let Some(t) = p.iou_thresholds.iter().position(|&v| (v - iou).abs() < 1e-9) else {
            return Vec::new();
        };
        if na == 0 || nm == 0 {
            return Vec::new();
        }
        let a = p.area_ranges.iter().position(|(l, _)| l == "all").unwrap_or(0);
        let ks: Vec<usize> = match category_id {
            Some(c) => p.category_ids.iter().position(|&x| x == c).into_iter().collect(),
            None => (0..nk).collect(),
        };
        let mut out = Vec::new();
        for r in 0..nr {
            let v: Vec<f64> = ks
                .iter()
                .map(|&k| self.precision(t, r, k, a, nm - 1))
                .filter(|&v| v > -1.0)
                .collect();
            if !v.is_empty() {
                out.push((p.recall_thresholds[r], v.iter().sum::<f64>() / v.len() as f64));
            }
        }
        out
    }
}

/// `evaluateImg`'s result for one image, category and area range.
struct ImageEval {
    /// Scores of the kept detections, highest first.
    scores: Vec<f64>,
    /// `[T x D]`: matched at each IoU threshold.
    matched: Vec<bool>,
    /// `[T x D]`: ignored at each IoU threshold.
    ignored: Vec<bool>,
    /// Truths that are not ignored.
    n_gt: usize,
}

/// Scores `dets` against `gts` with `COCOeval`'s rules (see the module docs).
pub fn evaluate(gts: &[GtObject], dets: &[DetectionResult], params: &CocoParams) -> CocoEvaluation {
    let mut p = params.clone();
    p.image_ids = if p.image_ids.is_empty() {
        gts.iter()
            .map(|g| g.image_id)
            .chain(dets.iter().map(|d| d.image_id))
            .collect::<BTreeSet<_>>()
    } else {
        p.image_ids.iter().copied().collect::<BTreeSet<_>>()
    }
    .into_iter()
    .collect();
    p.category_ids = if p.category_ids.is_empty() {
        gts.iter().map(|g| g.category_id).collect::<BTreeSet<_>>()
    } else {
        p.category_ids.iter().copied().collect::<BTreeSet<_>>()
    }
    .into_iter()
    .collect();
    p.max_dets.sort_unstable();
    let image_index: HashMap<u64, usize> = p.image_ids.iter().enumerate().map(|(i, &id)| (id, i)).collect();
    let cat_index: HashMap<u32, usize> = p.category_ids.iter().enumerate().map(|(i, &id)| (id, i)).collect();
    let key = |img: u64, cat: u32| Some((*cat_index.get(&cat)?, *image_index.get(&img)?));
    let mut gt_cells: HashMap<(usize, usize), Vec<&GtObject>> = HashMap::new();
    for g in gts {
        if let Some(k) = key(g.image_id, g.category_id) {
            gt_cells.entry(k).or_default().push(g);
        }
    }
    let mut dt_cells: HashMap<(usize, usize), Vec<&DetectionResult>> = HashMap::new();
    for d in dets {
        if let Some(k) = key(d.image_id, d.category_id) {
            dt_cells.entry(k).or_default().push(d);
        }
    }
    let max_det = p.max_dets.last().copied().unwrap_or(0);
    let (nt, nr, nk, na, nm) = (
        p.iou_thresholds.len(),
        p.recall_thresholds.len(),
        p.category_ids.len(),
        p.area_ranges.len(),
        p.max_dets.len(),
    );
    let mut cells: Vec<(usize, usize)> = gt_cells.keys().chain(dt_cells.keys()).copied().collect();
    cells.sort_unstable();
    cells.dedup();
    // evals[(k, a)] = the images' evaluations in image order.
    let mut evals: Vec<Vec<ImageEval>> = (0..nk * na).map(|_| Vec::new()).collect();
    for &(k, i) in &cells {
        let g = gt_cells.get(&(k, i)).map_or(&[][..], |v| v.as_slice());
        let mut d: Vec<&DetectionResult> = dt_cells.get(&(k, i)).map_or(Vec::new(), |v| v.clone());
        d.sort_by(|a, b| by_score_desc(a.score, b.score));
        d.truncate(max_det);
        let ious: Vec<Vec<f64>> = d
            .iter()
            .map(|dt| g.iter().map(|gt| bbox_iou(&dt.bbox, &gt.bbox, gt.iscrowd)).collect())
            .collect();
        for (a, (_, range)) in p.area_ranges.iter().enumerate() {
            evals[k * na + a].push(evaluate_image(g, &d, &ious, *range, &p.iou_thresholds));
        }
    }
    let mut precision = vec![-1.0; nt * nr * nk * na * nm];
    let mut recall = vec![-1.0; nt * nk * na * nm];
    for k in 0..nk {
        for a in 0..na {
            let e = &evals[k * na + a];
            if e.is_empty() {
                continue;
            }
            let n_gt: usize = e.iter().map(|x| x.n_gt).sum();
            if n_gt == 0 {
                continue;
            }
            for (m, &md) in p.max_dets.iter().enumerate() {
                // (score, image, rank) of each image's first md detections, stably by score.
                let mut pooled: Vec<(f64, usize, usize)> = Vec::new();
                for (ii, x) in e.iter().enumerate() {
                    pooled.extend(x.scores.iter().take(md).enumerate().map(|(j, &s)| (s, ii, j)));
                }
                pooled.sort_by(|x, y| by_score_desc(x.0, y.0));
                for t in 0..nt {
                    let (mut tp, mut fp) = (0.0f64, 0.0f64);
                    let mut rc = Vec::with_capacity(pooled.len());
                    let mut pr = Vec::with_capacity(pooled.len());
                    for &(_, ii, j) in &pooled {
                        let x = &e[ii];
                        let dn = x.scores.len();
                        if !x.ignored[t * dn + j] {
                            if x.matched[t * dn + j] {
                                tp += 1.0;
                            } else {
                                fp += 1.0;
                            }
                        }
                        rc.push(tp / n_gt as f64);
                        pr.push(tp / (fp + tp + f64::EPSILON));
                    }
                    let nd = rc.len();
                    recall[((t * nk + k) * na + a) * nm + m] = if nd > 0 { rc[nd - 1] } else { 0.0 };
                    for i in (1..nd).rev() {
                        if pr[i] > pr[i - 1] {
                            pr[i - 1] = pr[i];
                        }
                    }
                    for (r, &thr) in p.recall_thresholds.iter().enumerate() {
                        let at = rc.partition_point(|&v| v < thr);
                        let v = if at < nd { pr[at] } else { 0.0 };
                        precision[(((t * nr + r) * nk + k) * na + a) * nm + m] = v;
                        if at >= nd {
                            // pycocotools' loop stops at the first index past the end: the
                            // remaining thresholds keep 0.
                            for r2 in r + 1..nr {
                                precision[(((t * nr + r2) * nk + k) * na + a) * nm + m] = 0.0;
                            }
                            break;
                        }
                    }
                }
            }
        }
    }
    CocoEvaluation {
        params: p,
        precision,
        recall,
    }
}

/// `evaluateImg` for one image, category and area range: `dets` sorted and cut, `ious[d][g]`
/// against `gts` in their input order.
fn evaluate_image(
    gts: &[&GtObject],
    dets: &[&DetectionResult],
    ious: &[Vec<f64>],
    range: [f64; 2],
    iou_thresholds: &[f64],
) -> ImageEval {
    let outside = |area: f64| area < range[0] || area > range[1];
    let gt_ignore: Vec<bool> = gts.iter().map(|g| g.ignored() || outside(g.area)).collect();
    // Stable: non-ignored truths first.
    let mut order: Vec<usize> = (0..gts.len()).collect();
    order.sort_by_key(|&g| gt_ignore[g]);
    let (nt, nd, ng) = (iou_thresholds.len(), dets.len(), gts.len());
    let mut matched = vec![false; nt * nd];
    let mut ignored = vec![false; nt * nd];
    for (t, &thr) in iou_thresholds.iter().enumerate() {
        let mut gt_taken = vec![false; ng];
        for d in 0..nd {
            let mut best = thr.min(1.0 - 1e-10);
            let mut m: Option<usize> = None;
            for (gi, &g) in order.iter().enumerate() {
                if gt_taken[gi] && !gts[g].iscrowd {
                    continue;
                }
                if let Some(mg) = m
                    && !gt_ignore[order[mg]]
                    && gt_ignore[g]
                {
                    break;
                }
                if ious[d][g] < best {
                    continue;
                }
                best = ious[d][g];
                m = Some(gi);
            }
            if let Some(gi) = m {
                ignored[t * nd + d] = gt_ignore[order[gi]];
                matched[t * nd + d] = true;
                gt_taken[gi] = true;
            }
        }
    }
    for (d, det) in dets.iter().enumerate() {
        if outside(det.bbox[2] * det.bbox[3]) {
            for t in 0..nt {
                if !matched[t * nd + d] {
                    ignored[t * nd + d] = true;
                }
            }
        }
    }
    ImageEval {
        scores: dets.iter().map(|d| d.score).collect(),
        matched,
        ignored,
        n_gt: gt_ignore.iter().filter(|&&i| !i).count(),
    }
}

#[cfg(test)]
#[path = "detection_tests.rs"]
mod tests;
