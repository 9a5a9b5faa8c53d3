use super::*;
use crate::metrics::detection_voc::voc_ap;

// Precision is tp / (tp + fp + 2^-52) as in pycocotools, so a "1.0" is 1 - 2e-16 and the
// means of 101 * 10 such values carry a few ulps more: 1e-12 is far above that and far below
// any difference one detection more or less would make (>= 1e-3 in these examples).
const TOL: f64 = 1e-12;

fn gt(image_id: u64, category_id: u32, bbox: [f64; 4]) -> GtObject {
    GtObject {
        image_id,
        category_id,
        bbox,
        area: bbox[2] * bbox[3],
        iscrowd: false,
        ignore: false,
    }
}

fn det(image_id: u64, category_id: u32, bbox: [f64; 4], score: f64) -> DetectionResult {
    DetectionResult {
        image_id,
        category_id,
        bbox,
        score,
    }
}

fn close(a: f64, b: f64, what: &str) {
    assert!((a - b).abs() < TOL, "{what}: {a} vs {b}");
}

#[test]
fn thresholds_equal_numpy_linspace() {
    let p = CocoParams::default();
    // The values numpy 2 gives for np.linspace(.5, .95, 10): note 0.8999999999999999.
    let numpy = [0.5, 0.55, 0.6, 0.65, 0.7, 0.75, 0.8, 0.85, 0.8999999999999999, 0.95];
    assert_eq!(p.iou_thresholds, numpy);
    assert_eq!(p.recall_thresholds.len(), 101);
    assert_eq!(p.recall_thresholds[50], 0.5);
    assert_eq!(p.recall_thresholds[51], 0.51);
    assert_eq!(p.recall_thresholds[100], 1.0);
}

#[test]
fn iou_of_literal_boxes() {
    close(
        bbox_iou(&[22.0, 0.0, 10.0, 10.0], &[20.0, 0.0, 10.0, 10.0], false),
        80.0 / 120.0,
        "shifted",
    );
    assert_eq!(bbox_iou(&[0.0, 0.0, 10.0, 10.0], &[10.0, 0.0, 10.0, 10.0], false), 0.0);
    // Crowd: intersection 10 x 10 over the detection's 20 x 20.
    close(
        bbox_iou(&[0.0, 0.0, 20.0, 20.0], &[10.0, 10.0, 100.0, 100.0], true),
        0.25,
        "crowd",
    );
}

/// Two truths, three detections: D1 (0.9) on G1 at IoU 1, D2 (0.8) on nothing, D3 (0.7) on G2
/// at IoU 80 / 120 = 2/3.
///
/// At t <= 0.65 (4 thresholds) the ranks are TP, FP, TP: recall 0.5, 0.5, 1 and precision
/// 1, 1/2, 2/3, made monotone 1, 2/3, 2/3. The 51 recall thresholds 0..0.50 read rank 1 (1.0),
/// the 50 thresholds 0.51..1 read rank 3 (2/3): AP_t = (51 + 50 * 2/3) / 101 = 0.834983.
/// At t >= 0.7 (6 thresholds) D3 is a false positive: recall stays 0.5, AP_t = 51 / 101.
/// AP = (4 * 84.333 + 6 * 51) / 1010 = 0.636964; AP50 = 0.834983, AP75 = 51 / 101 = 0.504950.
/// AR100 = (4 * 1 + 6 * 0.5) / 10 = 0.7; AR1 keeps only D1: 0.5. Every box is 10 x 10 px
/// (area 100): small; medium and large have no truth (-1).
#[test]
fn hand_computed_example() {
    let gts = vec![gt(1, 1, [0.0, 0.0, 10.0, 10.0]), gt(1, 1, [20.0, 0.0, 10.0, 10.0])];
    let dets = vec![
        det(1, 1, [0.0, 0.0, 10.0, 10.0], 0.9),
        det(1, 1, [50.0, 50.0, 10.0, 10.0], 0.8),
        det(1, 1, [22.0, 0.0, 10.0, 10.0], 0.7),
    ];
    let s = evaluate(&gts, &dets, &CocoParams::default()).summary();
    let ap50 = (51.0 + 50.0 * 2.0 / 3.0) / 101.0;
    let ap_low = 51.0 / 101.0;
    close(s.ap50, ap50, "ap50");
    close(s.ap75, ap_low, "ap75");
    close(s.ap, (4.0 * ap50 + 6.0 * ap_low) / 10.0, "ap");
    close(s.ap_small, s.ap, "ap_small");
    assert_eq!(
        (s.ap_medium, s.ap_large, s.ar_medium, s.ar_large),
        (-1.0, -1.0, -1.0, -1.0)
    );
    close(s.ar1, 0.5, "ar1");
    close(s.ar10, 0.7, "ar10");
    close(s.ar100, 0.7, "ar100");
    close(s.ar_small, 0.7, "ar_small");
    close(voc_ap(&gts, &dets, 1, 0.5), 0.5 * 1.0 + 0.5 * 2.0 / 3.0, "voc");
}

#[test]
fn perfect_predictions_score_one() {
    // One truth per image and category so that AR@1 is 1 too; areas in all three ranges.
    let boxes = [
        [5.0, 5.0, 10.0, 10.0],
        [40.0, 40.0, 50.0, 50.0],
        [0.0, 100.0, 120.0, 100.0],
    ];
    let mut gts = Vec::new();
    let mut dets = Vec::new();
    for image in 1..=3u64 {
        for cat in [1u32, 2] {
            let b = boxes[(image as usize + cat as usize) % 3];
            gts.push(gt(image, cat, b));
            dets.push(det(image, cat, b, 0.1 * image as f64 + 0.01 * cat as f64));
        }
    }
    let e = evaluate(&gts, &dets, &CocoParams::default());
    for (name, v) in CocoSummary::NAMES.iter().zip(e.summary().to_array()) {
        close(v, 1.0, name);
    }
    close(e.summary_for(2).ap, 1.0, "category 2");
    assert_eq!(e.summary_for(9).ap, -1.0);
    close(voc_ap(&gts, &dets, 1, 0.5), 1.0, "voc");
    let curve = e.pr_curve(0.5, None);
    assert_eq!(curve.len(), 101);
    assert!(curve.iter().all(|&(_, p)| (p - 1.0).abs() < TOL));
}

#[test]
fn empty_predictions_score_zero() {
    let gts = vec![gt(1, 1, [0.0, 0.0, 10.0, 10.0]), gt(2, 3, [0.0, 0.0, 50.0, 50.0])];
    let s = evaluate(&gts, &[], &CocoParams::default()).summary();
    for (name, v) in CocoSummary::NAMES.iter().zip(s.to_array()) {
        let expect = if name.ends_with("large") { -1.0 } else { 0.0 };
        assert_eq!(v, expect, "{name}");
    }
    assert_eq!(voc_ap(&gts, &[], 1, 0.5), 0.0);
    assert_eq!(voc_ap(&gts, &[], 7, 0.5), -1.0);
}

#[test]
fn a_crowd_absorbs_detections() {
    let mut crowd = gt(1, 1, [0.0, 0.0, 100.0, 100.0]);
    crowd.iscrowd = true;
    let gts = vec![crowd, gt(1, 1, [200.0, 200.0, 10.0, 10.0])];
    // Three detections inside the crowd (crowd IoU = 1) outrank the one true positive.
    let mut dets: Vec<DetectionResult> = (0..3)
        .map(|i| det(1, 1, [10.0 + 20.0 * i as f64, 10.0, 20.0, 20.0], 0.9 - 0.1 * i as f64))
        .collect();
    dets.push(det(1, 1, [200.0, 200.0, 10.0, 10.0], 0.6));
    let s = evaluate(&gts, &dets, &CocoParams::default()).summary();
    close(s.ap, 1.0, "ap with the crowd");
    close(s.ar100, 1.0, "ar100");
    // Without the crowd flag they are three false positives before the hit: precision 1/4
    // at every recall (one matched at IoU >= 0.5? no: 400 / 10000 < 0.5).
    let mut plain = gts.clone();
    plain[0].iscrowd = false;
    let s = evaluate(&plain, &dets, &CocoParams::default()).summary();
    // Recall 0.5 at rank 4 (precision 1/4): thresholds 0..0.5 read 0.25, the rest 0.
    close(s.ap50, 51.0 * 0.25 / 101.0, "ap50 without the crowd");
}

#[test]
fn area_ranges_ignore_truths_and_detections() {
    // A small truth (10 x 10) that nobody finds, a large one (100 x 100) found at 0.9, and a
    // small false alarm at 0.95.
    let gts = vec![gt(1, 1, [0.0, 0.0, 10.0, 10.0]), gt(1, 1, [100.0, 100.0, 100.0, 100.0])];
    let dets = vec![
        det(1, 1, [100.0, 100.0, 100.0, 100.0], 0.9),
        det(1, 1, [300.0, 300.0, 10.0, 10.0], 0.95),
    ];
    let s = evaluate(&gts, &dets, &CocoParams::default()).summary();
    // Large: the small truth and the small unmatched detection are ignored.
    close(s.ap_large, 1.0, "ap_large");
    close(s.ar_large, 1.0, "ar_large");
    // Small: the hit on the large truth is ignored, the false alarm counts, nothing is found.
    assert_eq!((s.ap_small, s.ar_small), (0.0, 0.0));
    assert_eq!(s.ap_medium, -1.0);
    // All: FP then TP, recall 0 then 0.5, precision 1/2 up to recall 0.5 (51 thresholds).
    close(s.ap, 51.0 * 0.5 / 101.0, "ap");
}

#[test]
fn max_dets_truncate_per_image() {
    let gts = vec![gt(1, 1, [0.0, 0.0, 10.0, 10.0])];
    let hit = |s| det(1, 1, [0.0, 0.0, 10.0, 10.0], s);
    let miss = |i: usize| det(1, 1, [100.0 + 20.0 * i as f64, 0.0, 10.0, 10.0], 1.0 + i as f64);
    // A false alarm above the hit: AR@1 0, AR@10 1.
    let s = evaluate(&gts, &[miss(0), hit(0.5)], &CocoParams::default()).summary();
    assert_eq!(s.ar1, 0.0);
    close(s.ar10, 1.0, "ar10");
    // 99 false alarms above the hit: it is the 100th, precision 1/100 at recall 1.
    let mut dets: Vec<DetectionResult> = (0..99).map(miss).collect();
    dets.push(hit(0.5));
    let s = evaluate(&gts, &dets, &CocoParams::default()).summary();
    close(s.ar100, 1.0, "ar100 at the 100th");
    close(s.ap, 0.01, "ap at the 100th");
    // 100 above it: cut.
    dets.push(miss(99));
    let s = evaluate(&gts, &dets, &CocoParams::default()).summary();
    assert_eq!((s.ap, s.ar100), (0.0, 0.0));
}

#[test]
fn ties_keep_input_order_and_iou_half_matches() {
    let gts = vec![gt(1, 1, [0.0, 0.0, 10.0, 20.0])];
    // IoU exactly 100 / 200 = 0.5 matches at t = 0.5 (the test is iou < t).
    let hit = det(1, 1, [0.0, 0.0, 10.0, 10.0], 0.5);
    let miss = det(1, 1, [50.0, 0.0, 10.0, 10.0], 0.5);
    let s = evaluate(&gts, &[miss.clone(), hit.clone()], &CocoParams::default()).summary();
    close(s.ap50, 0.5, "false alarm first");
    let s = evaluate(&gts, &[hit, miss], &CocoParams::default()).summary();
    close(s.ap50, 1.0, "hit first");
    assert_eq!(s.ap75, 0.0);
}

#[test]
fn voc_all_point_ap_with_a_duplicate() {
    // Ranks: TP (G1), duplicate of G1 (FP), FP, TP (G2): recall .5 .5 .5 1, precision
    // 1 .5 .333 .5; envelope 1 .5 .5 .5 -> AP = 0.5 * 1 + 0.5 * 0.5 = 0.75.
    let gts = vec![gt(1, 1, [0.0, 0.0, 10.0, 10.0]), gt(2, 1, [0.0, 0.0, 10.0, 10.0])];
    let dets = vec![
        det(1, 1, [0.0, 0.0, 10.0, 10.0], 0.9),
        det(1, 1, [1.0, 0.0, 10.0, 10.0], 0.8),
        det(2, 1, [60.0, 0.0, 10.0, 10.0], 0.7),
        det(2, 1, [0.0, 1.0, 10.0, 10.0], 0.6),
        det(2, 2, [0.0, 0.0, 10.0, 10.0], 0.99),
    ];
    close(voc_ap(&gts, &dets, 1, 0.5), 0.75, "voc");
}

#[test]
fn a_regular_match_stops_at_the_ignored_truths() {
    // The detection overlaps the truth at IoU 100 / 110 = 0.91 and the crowd at 110 / 110 = 1.
    // Truths are searched non-ignored first and the search stops at the first ignored one once
    // a regular match is held, so it is a true positive (AP 1), not absorbed by the crowd (0).
    let mut crowd = gt(1, 1, [0.0, 0.0, 12.0, 10.0]);
    crowd.iscrowd = true;
    let gts = vec![crowd, gt(1, 1, [0.0, 0.0, 10.0, 10.0])];
    let dets = vec![det(1, 1, [0.0, 0.0, 11.0, 10.0], 0.9)];
    let s = evaluate(&gts, &dets, &CocoParams::default()).summary();
    close(s.ap50, 1.0, "ap50");
    // At IoU 0.95 the regular truth is out of reach and the crowd takes it: ignored, AP 0.
    let e = evaluate(&gts, &dets, &CocoParams::default());
    assert_eq!(e.summarize(CocoStat::Precision, Some(0.95), "all", 100, None), 0.0);
}
