use super::*;

// Exact small-count ratios; 1e-12 covers pycocotools' 2^-52 in the precision denominator.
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

#[test]
fn bins_score_their_own_truths() {
    // Visible fractions 0.2 (missed), 0.9 (found), and one unknown (ignored everywhere).
    let gts = vec![
        gt(1, 1, [0.0, 0.0, 20.0, 20.0]),
        gt(1, 1, [100.0, 0.0, 20.0, 20.0]),
        gt(1, 1, [200.0, 0.0, 20.0, 20.0]),
    ];
    let visible = |g: &GtObject| match g.bbox[0] as i64 {
        0 => Some(0.2),
        100 => Some(0.9),
        _ => None,
    };
    let dets = vec![
        det(1, 1, [100.0, 0.0, 20.0, 20.0], 0.9),
        // A false alarm on the background above it: it counts in every bin.
        det(1, 1, [400.0, 400.0, 20.0, 20.0], 0.95),
        // A hit on the unknown one: matched to an ignored truth, so ignored.
        det(1, 1, [200.0, 0.0, 20.0, 20.0], 0.99),
    ];
    let bins = ap_by_bins(&gts, &dets, &visible, &[0.0, 0.5, 1.0], &CocoParams::default());
    assert_eq!(bins.len(), 2);
    assert_eq!((bins[0].lo, bins[0].hi, bins[0].count), (0.0, 0.5, 1));
    assert_eq!((bins[0].ap, bins[0].ap50, bins[0].recall50), (0.0, 0.0, 0.0));
    // Bin 2: FP then TP: precision 1/2 at recall 1 for all 101 thresholds, at every IoU.
    assert_eq!(bins[1].count, 1);
    assert!((bins[1].ap50 - 0.5).abs() < TOL, "{:?}", bins[1]);
    assert!((bins[1].ap - 0.5).abs() < TOL);
    assert!((bins[1].recall50 - 1.0).abs() < TOL);
}

#[test]
fn the_last_bin_includes_its_upper_edge() {
    let gts = vec![gt(1, 1, [0.0, 0.0, 20.0, 20.0])];
    let dets = vec![det(1, 1, [0.0, 0.0, 20.0, 20.0], 0.9)];
    let bins = ap_by_bins(&gts, &dets, &|_| Some(1.0), &[0.0, 0.5, 1.0], &CocoParams::default());
    assert_eq!((bins[0].count, bins[1].count), (0, 1));
    assert_eq!(bins[0].ap, -1.0);
    assert!((bins[1].ap - 1.0).abs() < TOL);
}

#[test]
fn error_analysis_of_literal_boxes() {
    // Category 1: five truths far apart; category 2: one truth at x = 400.
    let mut gts: Vec<GtObject> = (0..5).map(|i| gt(1, 1, [80.0 * i as f64, 0.0, 20.0, 20.0])).collect();
    gts.push(gt(1, 2, [400.0, 0.0, 20.0, 20.0]));
    let dets = vec![
        // True positive on truth 0.
        det(1, 1, [0.0, 0.0, 20.0, 20.0], 0.9),
        // Duplicate: IoU 18 * 20 / (2 * 400 - 360) = 0.818 with truth 0, already taken.
        det(1, 1, [2.0, 0.0, 20.0, 20.0], 0.8),
        // Localisation: IoU with truth 1 = 5 * 20 / 700 = 0.143, in [0.1, 0.5).
        det(1, 1, [95.0, 0.0, 20.0, 20.0], 0.7),
        // Confusion: exactly on the category-2 truth.
        det(1, 1, [400.0, 0.0, 20.0, 20.0], 0.6),
        // Background.
        det(1, 1, [0.0, 300.0, 20.0, 20.0], 0.5),
        // Sixth: beyond the top five, not counted even though it would be a hit.
        det(1, 1, [160.0, 0.0, 20.0, 20.0], 0.4),
    ];
    let e = error_analysis(&gts, &dets, &CocoParams::default());
    let c1 = e.per_category[&1];
    assert_eq!(
        (
            c1.truths,
            c1.true_positive,
            c1.duplicate,
            c1.localisation,
            c1.confusion,
            c1.background
        ),
        (5, 1, 1, 1, 1, 1)
    );
    assert_eq!(c1.false_positive(), 4);
    assert_eq!(c1.background_fraction, 0.25);
    let c2 = e.per_category[&2];
    assert_eq!((c2.truths, c2.false_positive(), c2.confusion_fraction), (1, 0, 0.0));
    assert_eq!(
        (e.overall.truths, e.overall.true_positive, e.overall.duplicate),
        (6, 1, 1)
    );
    assert_eq!(e.overall.localisation_fraction, 0.25);
}
