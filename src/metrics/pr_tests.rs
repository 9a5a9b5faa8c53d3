use super::*;

#[test]
fn counts_to_scores() {
    // 3 of 4 predictions and 3 of 6 truth items: P = 0.75, R = 0.5, F = 0.6 (exact in f64
    // up to rounding, hence 1e-12).
    let c = PrCounts {
        matched_pred: 3,
        pred: 4,
        matched_truth: 3,
        truth: 6,
    };
    let s = c.score();
    assert!((s.precision - 0.75).abs() < 1e-12);
    assert!((s.recall - 0.5).abs() < 1e-12);
    assert!((s.f - 0.6).abs() < 1e-12);
    let empty = PrCounts::default().score();
    assert_eq!((empty.precision, empty.recall, empty.f), (0.0, 0.0, 0.0));
    let mut sum = c;
    sum.add(&c);
    assert_eq!(sum.pred, 8);
    assert_eq!(sum.matched_truth, 6);
}

#[test]
fn ranked_curve_by_hand() {
    // Scores out of order; ranked: 0.9 T, 0.8 F, 0.7 T, 0.6 F, 0.5 T against 4 truth items.
    let scores = [0.7, 0.9, 0.5, 0.8, 0.6];
    let flags = [true, true, true, false, false];
    let c = ranked_pr_curve(&scores, &flags, 4);
    assert_eq!(c.scores, vec![0.9, 0.8, 0.7, 0.6, 0.5]);
    assert_eq!(c.recall, vec![0.25, 0.25, 0.5, 0.5, 0.75]);
    let want = [1.0, 0.5, 2.0 / 3.0, 0.5, 0.6];
    assert!(
        c.precision.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-15),
        "{c:?}"
    );
    // All-point (VOC 2010+): envelope 1 on (0, .25], 2/3 on (.25, .5], .6 on (.5, .75], 0 after:
    // 0.25 + 0.25 * 2/3 + 0.25 * 0.6 = 17/30.
    let ap = average_precision(&c, ApInterpolation::AllPoint).unwrap();
    assert!((ap - 17.0 / 30.0).abs() < 1e-12, "{ap}");
    // COCO 101-point: recall 0..=0.25 (26 points) at 1, 0.26..=0.5 (25) at 2/3, 0.51..=0.75
    // (25) at 0.6, 0.76..=1 (25) at 0: (26 + 50/3 + 15) / 101.
    let ap = average_precision(&c, ApInterpolation::Coco101).unwrap();
    assert!((ap - (26.0 + 50.0 / 3.0 + 15.0) / 101.0).abs() < 1e-12, "{ap}");
    // VOC 2007 11-point: r = 0, .1, .2 at 1; .3, .4, .5 at 2/3; .6, .7 at .6; .8, .9, 1 at 0.
    let ap = average_precision(&c, ApInterpolation::Voc11).unwrap();
    assert!((ap - 6.2 / 11.0).abs() < 1e-12, "{ap}");
}

#[test]
fn ranked_edge_cases() {
    // A perfect detector has AP 1 under every interpolation; no truth has no AP; no detections
    // give 0; ties keep input order; NaN scores rank last.
    let perfect = ranked_pr_curve(&[3.0, 2.0, 1.0], &[true; 3], 3);
    for m in [
        ApInterpolation::AllPoint,
        ApInterpolation::Coco101,
        ApInterpolation::Voc11,
    ] {
        assert!((average_precision(&perfect, m).unwrap() - 1.0).abs() < 1e-12, "{m:?}");
        assert_eq!(average_precision(&ranked_pr_curve(&[1.0], &[false], 0), m), None);
        assert_eq!(average_precision(&ranked_pr_curve(&[], &[], 2), m), Some(0.0));
    }
    let tie = ranked_pr_curve(&[1.0, 1.0], &[false, true], 1);
    assert_eq!(tie.precision, vec![0.0, 0.5]);
    let nan = ranked_pr_curve(&[f64::NAN, f64::NEG_INFINITY, 0.5], &[true, false, false], 1);
    assert!(nan.scores[0] == 0.5 && nan.scores[1] == f64::NEG_INFINITY && nan.scores[2].is_nan());
    // Half the truth found by the top detection only: all-point AP = 0.5.
    let half = ranked_pr_curve(&[2.0, 1.0], &[true, false], 2);
    assert_eq!(average_precision(&half, ApInterpolation::AllPoint), Some(0.5));
}

#[test]
fn threshold_curve_summaries() {
    // maxF on a two-point curve finds the interior optimum; BSDS AP of a flat curve at P = 0.8
    // over recall 0.2..0.6 is 41 recall steps of 0.8 times 0.01.
    let a = OperatingPoint {
        threshold: 0.2,
        precision: 0.5,
        recall: 1.0,
        f: 0.0,
    };
    let b = OperatingPoint {
        threshold: 0.8,
        precision: 1.0,
        recall: 0.5,
        f: 0.0,
    };
    let (best, lo, d) = max_f_interpolated(&[a, b]);
    assert_eq!(lo, 0);
    assert!(
        (d - 50.0 / 99.0).abs() < 1e-12 || (d - 49.0 / 99.0).abs() < 1e-12,
        "{d}"
    );
    assert!(best.f > f_measure(0.5, 1.0) && best.f < 0.76, "{best:?}");
    let recall: Vec<f64> = (2..=6).map(|k| k as f64 / 10.0).collect();
    let ap = average_precision_bsds(&recall, &[0.8; 5]);
    assert!((ap - 41.0 * 0.8 * 0.01).abs() < 1e-12, "{ap}");
    assert_eq!(average_precision_bsds(&[0.5], &[1.0]), 0.0);
    let c = curve_of(
        &[0.5],
        &[PrCounts {
            matched_pred: 1,
            pred: 2,
            matched_truth: 1,
            truth: 4,
        }],
    );
    assert_eq!((c[0].threshold, c[0].precision, c[0].recall), (0.5, 0.5, 0.25));
}
