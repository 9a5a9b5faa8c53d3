//! PASCAL VOC's all-point average precision ([`voc_ap`]), as the 2010+ devkit's
//! `VOCevaldet.m` / `VOCap.m` compute it: detections ranked by score over all images, each a
//! true positive if its highest-IoU truth (IoU `>=` the threshold) is not yet taken, the area
//! under the monotone precision envelope. The devkit's IoU adds one pixel to each width and
//! height (inclusive integer corners); this one uses the continuous COCO IoU of [`bbox_iou`]
//! instead, so both metrics see the same boxes the same way.

use super::detection::{DetectionResult, GtObject, bbox_iou, by_score_desc};
use std::collections::HashMap;

/// PASCAL VOC 2010+ all-point average precision (`VOCevaldet.m` and `VOCap.m`) of the
/// detections of `category_id` at IoU `iou_threshold` (VOC: 0.5), over every image.
///
/// Detections are ranked by score (stable); each is compared with the truth of its image and
/// category of highest IoU ([`bbox_iou`], the continuous COCO IoU, not the devkit's +1 pixel
/// widths): a true positive if that IoU is `>= iou_threshold` and the truth is not yet taken,
/// otherwise a false positive. A truth that is a crowd or flagged `ignore` plays VOC's
/// "difficult": it is not counted, and a detection whose best truth it is counts as neither.
/// The AP is the area under the precision envelope (precision made non-increasing from the
/// right, recall 0 to 1). -1 when the category has no counted truth.
pub fn voc_ap(gts: &[GtObject], dets: &[DetectionResult], category_id: u32, iou_threshold: f64) -> f64 {
    let mut by_image: HashMap<u64, Vec<(&GtObject, bool)>> = HashMap::new();
    for g in gts.iter().filter(|g| g.category_id == category_id) {
        by_image.entry(g.image_id).or_default().push((g, false));
    }
    let n_pos = gts
        .iter()
        .filter(|g| g.category_id == category_id && !g.ignored())
        .count();
    if n_pos == 0 {
        return -1.0;
    }
    let mut ranked: Vec<&DetectionResult> = dets.iter().filter(|d| d.category_id == category_id).collect();
    ranked.sort_by(|a, b| by_score_desc(a.score, b.score));
    let (mut tp, mut fp) = (0.0f64, 0.0f64);
    let mut rec = Vec::new();
    let mut prec = Vec::new();
    for d in ranked {
        let mut best: Option<(usize, f64)> = None;
        if let Some(truths) = by_image.get(&d.image_id) {
            for (i, (g, _)) in truths.iter().enumerate() {
                let o = bbox_iou(&d.bbox, &g.bbox, false);
                if best.is_none_or(|(_, b)| o > b) {
                    best = Some((i, o));
                }
            }
        }
        match best {
            Some((i, o)) if o >= iou_threshold => {
                let truths = by_image.get_mut(&d.image_id).expect("looked up above");
                let (g, taken) = &mut truths[i];
                if g.ignored() {
                    continue;
                }
                if *taken {
                    fp += 1.0;
                } else {
                    *taken = true;
                    tp += 1.0;
                }
            }
            _ => fp += 1.0,
        }
        rec.push(tp / n_pos as f64);
        prec.push(tp / (tp + fp));
    }
    let mut mrec = vec![0.0];
    mrec.extend(&rec);
    mrec.push(1.0);
    let mut mpre = vec![0.0];
    mpre.extend(&prec);
    mpre.push(0.0);
    for i in (0..mpre.len() - 1).rev() {
        mpre[i] = mpre[i].max(mpre[i + 1]);
    }
    (1..mrec.len())
        .filter(|&i| mrec[i] != mrec[i - 1])
        .map(|i| (mrec[i] - mrec[i - 1]) * mpre[i])
        .sum()
}
