//! Where a detector fails: COCO AP over bins of a per-object attribute that camsim knows from
//! the truth (visible fraction, size, motion blur, defocus, SNR), and the false-positive
//! analysis of Hoiem, Chodpathumwan & Dai ("Diagnosing Error in Object Detectors", ECCV 2012).
//!
//! [`ap_by_bins`] scores each bin with [`crate::metrics::detection::evaluate`] after marking the
//! truths outside the bin `ignore`, which is how COCO scores an area range: a detection matched
//! to an ignored truth is ignored, so detections of objects in other bins cost nothing, but an
//! unmatched detection (a false alarm on the background) stays a false positive in *every* bin.
//! A bin's precision is therefore that of the whole detector's false alarms against the bin's
//! truths: compare bins by their recall and AP side by side, not with another benchmark's AP.
//!
//! [`error_analysis`] follows Hoiem et al. at IoU 0.5: per category, the detections ranked
//! within the top `n` (`n` = the category's counted truths) are each a true positive or one
//! false-positive kind, tested in this order: *duplicate* (IoU >= 0.5 with a truth of its class
//! that a higher-ranked detection already took), *localisation* (0.1 <= IoU < 0.5 with a truth
//! of its class), *confusion* (IoU >= 0.1 with a truth of another class), *background*
//! (otherwise). Hoiem et al. count duplicates as localisation errors; they are kept apart here.

use crate::metrics::detection::{CocoParams, CocoStat, DetectionResult, GtObject, bbox_iou, by_score_desc, evaluate};
use serde::Serialize;
use std::collections::{BTreeMap, BTreeSet, HashMap, HashSet};

/// The COCO scores of one attribute bin.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct BinScore {
    /// Lower edge of the bin (inclusive), in the attribute's unit.
    pub lo: f64,
    /// Upper edge (exclusive, inclusive for the last bin).
    pub hi: f64,
    /// Counted truths (not crowds, not ignored) in the bin, within the scored images and
    /// categories.
    pub count: usize,
    /// COCO AP over IoU 0.50:0.05:0.95 (-1 with no truth in the bin).
    pub ap: f64,
    /// COCO AP at IoU 0.5.
    pub ap50: f64,
    /// Recall at IoU 0.5 with 100 detections per image, averaged over categories (COCO's AR
    /// at one threshold).
    pub recall50: f64,
}

/// COCO AP, AP50 and recall at IoU 0.5 of the truths in each bin `[edges[i], edges[i + 1])`
/// (the last bin includes its upper edge) of `attribute`, a per-truth value such as the visible
/// fraction, `sqrt(area)` in pixels, blur length in pixels, circle of confusion in pixels or
/// SNR. A truth whose attribute is `None` (unknown) is ignored in every bin. `edges` must be
/// increasing; fewer than two edges give no bins. See the module docs for how detections of
/// other bins count.
pub fn ap_by_bins(
    gts: &[GtObject],
    dets: &[DetectionResult],
    attribute: &dyn Fn(&GtObject) -> Option<f64>,
    edges: &[f64],
    params: &CocoParams,
) -> Vec<BinScore> {
    let values: Vec<Option<f64>> = gts.iter().map(attribute).collect();
    let images: HashSet<u64> = params.image_ids.iter().copied().collect();
    let cats: HashSet<u32> = params.category_ids.iter().copied().collect();
    let scored = |g: &GtObject| {
        (images.is_empty() || images.contains(&g.image_id)) && (cats.is_empty() || cats.contains(&g.category_id))
    };
    let n_bins = edges.len().saturating_sub(1);
    (0..n_bins)
        .map(|b| {
            let (lo, hi) = (edges[b], edges[b + 1]);
            let last = b + 1 == n_bins;
            let inside = |v: Option<f64>| v.is_some_and(|v| v >= lo && (v < hi || (last && v <= hi)));
            let binned: Vec<GtObject> = gts
                .iter()
                .zip(&values)
                .map(|(g, &v)| GtObject {
                    ignore: g.ignore || !inside(v),
                    ..g.clone()
                })
                .collect();
            let count = binned.iter().filter(|g| !g.ignored() && scored(g)).count();
            let mut p = params.clone();
            if p.category_ids.is_empty() {
                // Every bin scores the same categories, those of all the truths.
                p.category_ids = gts
                    .iter()
                    .map(|g| g.category_id)
                    .collect::<BTreeSet<_>>()
                    .into_iter()
                    .collect();
            }
            let e = evaluate(&binned, dets, &p);
            let s = e.summary();
            let max_det = e.params.max_dets.last().copied().unwrap_or(100);
            BinScore {
                lo,
                hi,
                count,
                ap: s.ap,
                ap50: s.ap50,
                recall50: e.summarize(CocoStat::Recall, Some(0.5), "all", max_det, None),
            }
        })
        .collect()
}

/// IoU at or above which a detection matches a truth in [`error_analysis`] (Hoiem et al.).
pub const HOIEM_MATCH_IOU: f64 = 0.5;
/// IoU at or above which a detection overlaps a truth enough to be a localisation or confusion
/// error rather than background (Hoiem et al.).
pub const HOIEM_OVERLAP_IOU: f64 = 0.1;

/// Counts of the top-ranked detections by kind, and each false-positive kind's fraction of the
/// false positives (0 when there are none).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct ErrorCounts {
    /// Counted truths (not crowds, not ignored): how many detections were ranked.
    pub truths: usize,
    /// Detections that took a truth of their class at IoU >= 0.5.
    pub true_positive: usize,
    /// A second detection of a truth already taken.
    pub duplicate: usize,
    /// 0.1 <= IoU < 0.5 with a truth of the class.
    pub localisation: usize,
    /// IoU >= 0.1 with a truth of another class.
    pub confusion: usize,
    /// Overlaps no truth enough.
    pub background: usize,
    /// `duplicate / false positives`.
    pub duplicate_fraction: f64,
    /// `localisation / false positives`.
    pub localisation_fraction: f64,
    /// `confusion / false positives`.
    pub confusion_fraction: f64,
    /// `background / false positives`.
    pub background_fraction: f64,
}

impl ErrorCounts {
    /// All false positives.
    pub fn false_positive(&self) -> usize {
        self.duplicate + self.localisation + self.confusion + self.background
    }

    fn with_fractions(mut self) -> Self {
        let n = self.false_positive();
        let f = |c: usize| if n == 0 { 0.0 } else { c as f64 / n as f64 };
        self.duplicate_fraction = f(self.duplicate);
        self.localisation_fraction = f(self.localisation);
        self.confusion_fraction = f(self.confusion);
        self.background_fraction = f(self.background);
        self
    }

    fn add(&mut self, o: &ErrorCounts) {
        self.truths += o.truths;
        self.true_positive += o.true_positive;
        self.duplicate += o.duplicate;
        self.localisation += o.localisation;
        self.confusion += o.confusion;
        self.background += o.background;
    }
}

/// [`error_analysis`]'s result: per category id and summed over categories.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct ErrorBreakdown {
    /// Counts summed over the categories, fractions of the summed false positives.
    pub overall: ErrorCounts,
    /// Per COCO category id.
    pub per_category: BTreeMap<u32, ErrorCounts>,
}

/// Hoiem et al.'s false-positive analysis (see the module docs) over `params`' images and
/// categories (empty = all, as in [`evaluate`]). Truths that are crowds or flagged `ignore`
/// are not counted; a detection whose best same-class match (IoU >= 0.5) is such a truth is
/// skipped and counts as nothing, as COCO ignores it.
pub fn error_analysis(gts: &[GtObject], dets: &[DetectionResult], params: &CocoParams) -> ErrorBreakdown {
    let images: HashSet<u64> = params.image_ids.iter().copied().collect();
    let in_images = |id: u64| images.is_empty() || images.contains(&id);
    let cats: BTreeSet<u32> = if params.category_ids.is_empty() {
        gts.iter().map(|g| g.category_id).collect()
    } else {
        params.category_ids.iter().copied().collect()
    };
    let mut by_image: HashMap<u64, Vec<&GtObject>> = HashMap::new();
    for g in gts
        .iter()
        .filter(|g| in_images(g.image_id) && cats.contains(&g.category_id))
    {
        by_image.entry(g.image_id).or_default().push(g);
    }
    let mut out = ErrorBreakdown::default();
    for &c in &cats {
        let mut counts = ErrorCounts {
            truths: gts
                .iter()
                .filter(|g| g.category_id == c && !g.ignored() && in_images(g.image_id))
                .count(),
            ..ErrorCounts::default()
        };
        let mut ranked: Vec<&DetectionResult> = dets
            .iter()
            .filter(|d| d.category_id == c && in_images(d.image_id))
            .collect();
        ranked.sort_by(|a, b| by_score_desc(a.score, b.score));
        ranked.truncate(counts.truths);
        // Truths taken, by (image, index in by_image[image]).
        let mut taken: HashSet<(u64, usize)> = HashSet::new();
        for d in ranked {
            let truths = by_image.get(&d.image_id).map_or(&[][..], |v| v.as_slice());
            let mut best_free: Option<(usize, f64)> = None;
            let (mut hits_ignored, mut hits_taken) = (false, false);
            let (mut same_max, mut other_max) = (0.0f64, 0.0f64);
            for (i, g) in truths.iter().enumerate() {
                let o = bbox_iou(&d.bbox, &g.bbox, g.iscrowd);
                if g.category_id != c {
                    if !g.iscrowd {
                        other_max = other_max.max(o);
                    }
                    continue;
                }
                if !g.iscrowd {
                    same_max = same_max.max(o);
                }
                if o < HOIEM_MATCH_IOU {
                    continue;
                }
                if g.ignored() {
                    hits_ignored = true;
                } else if taken.contains(&(d.image_id, i)) {
                    hits_taken = true;
                } else if best_free.is_none_or(|(_, b)| o > b) {
                    best_free = Some((i, o));
                }
            }
            if let Some((i, _)) = best_free {
                taken.insert((d.image_id, i));
                counts.true_positive += 1;
            } else if hits_ignored {
                continue;
            } else if hits_taken {
                counts.duplicate += 1;
            } else if same_max >= HOIEM_OVERLAP_IOU {
                counts.localisation += 1;
            } else if other_max >= HOIEM_OVERLAP_IOU {
                counts.confusion += 1;
            } else {
                counts.background += 1;
            }
        }
        out.overall.add(&counts);
        out.per_category.insert(c, counts.with_fractions());
    }
    out.overall = out.overall.with_fractions();
    out
}

#[cfg(test)]
#[path = "detection_breakdown_tests.rs"]
mod tests;
