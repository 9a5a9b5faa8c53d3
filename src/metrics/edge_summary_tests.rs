//! Tests of [`super`] (the boundary benchmark dataset summary), kept in their own file.

use super::*;
use crate::metrics::edges::{CauseMask, EdgeBenchmarkOptions, evaluate_binary_edges, soft_edge_eval};

fn mask(w: usize, h: usize, px: &[(usize, usize)]) -> Vec<bool> {
    let mut m = vec![false; w * h];
    for &(x, y) in px {
        m[y * w + x] = true;
    }
    m
}

/// Two-image toy with thresholds 1/3 and 2/3 (no thinning, map used as given), truth pixels
/// 10 px apart, false positives far from truth, radius ~1.5 px (distance-0 matches only
/// matter). Image A: 5 truth, 5 TP + 5 FP at 0.5. Image B: 5 truth, TP at 0.9 (truth 0, 1)
/// and 0.5 (truth 2..4), 35 FP at 0.5.
fn toy() -> (Vec<EdgeImageEval>, EdgeBenchmarkOptions) {
    let (w, h) = (100, 100);
    let opts = EdgeBenchmarkOptions {
        max_dist_frac: 1.5 / (2.0f64).sqrt() / 100.0,
        thresholds: 2,
        normalise_by_max: false,
        thin: false,
    };
    let truth_px: Vec<_> = (0..5).map(|k| (10 + 10 * k, 10)).collect();
    let truth = mask(w, h, &truth_px);
    let cause_a = mask(w, h, &truth_px[..2]);
    let cause_b = mask(w, h, &truth_px[2..]);
    let causes = [
        CauseMask {
            name: "a",
            mask: &cause_a,
        },
        CauseMask {
            name: "b",
            mask: &cause_b,
        },
    ];
    let mut ma = vec![0.0f32; w * h];
    let mut mb = vec![0.0f32; w * h];
    for (k, &(x, y)) in truth_px.iter().enumerate() {
        ma[y * w + x] = 0.5;
        mb[y * w + x] = if k < 2 { 0.9 } else { 0.5 };
    }
    for k in 0..5 {
        ma[60 * w + 10 + k] = 0.5;
    }
    for k in 0..35 {
        mb[60 * w + 10 + k] = 0.5;
    }
    let ea = soft_edge_eval(&ma, &truth, &causes, w, h, &opts).unwrap();
    let eb = soft_edge_eval(&mb, &truth, &causes, w, h, &opts).unwrap();
    (vec![ea, eb], opts)
}

#[test]
fn ods_ois_ap_on_two_image_toy() {
    let (ims, _) = toy();
    assert_eq!(
        ims[0].counts[0],
        PrCounts {
            matched_pred: 5,
            pred: 10,
            matched_truth: 5,
            truth: 5
        }
    );
    assert_eq!(
        ims[0].counts[1],
        PrCounts {
            matched_pred: 0,
            pred: 0,
            matched_truth: 0,
            truth: 5
        }
    );
    assert_eq!(ims[1].counts[0].pred, 40);
    assert_eq!(
        ims[1].counts[1],
        PrCounts {
            matched_pred: 2,
            pred: 2,
            matched_truth: 2,
            truth: 5
        }
    );
    // Per-image best discrete F: A at t1 (F 2/3), B at t2 (P 1, R 0.4, F 0.571 > 0.222).
    assert_eq!((ims[0].ois_index, ims[1].ois_index), (0, 1));
    let b = edge_benchmark(&ims).unwrap();
    // Summed curve: t1 P = 10/50 = 0.2, R = 1; t2 P = 1, R = 0.2.
    assert!((b.curve[0].precision - 0.2).abs() < 1e-12 && (b.curve[0].recall - 1.0).abs() < 1e-12);
    assert!((b.curve[1].precision - 1.0).abs() < 1e-12 && (b.curve[1].recall - 0.2).abs() < 1e-12);
    // ODS: on the segment P = 0.2 + 0.8 d, R = 1 - 0.8 d, F = PR / 0.6 peaks at d = 1/2;
    // BSDS's grid d = k/99 first hits the best at k = 49: P = 0.2 + 0.8 * 49/99,
    // F = P R / 0.6 = 0.599973.. (both discrete points have F = 1/3).
    let d = 49.0 / 99.0;
    let (p, r) = (0.2 + 0.8 * d, 1.0 - 0.8 * d);
    assert!((b.ods.precision - p).abs() < 1e-12, "{:?}", b.ods);
    assert!((b.ods.recall - r).abs() < 1e-12);
    assert!((b.ods.f - p * r / 0.6).abs() < 1e-12);
    assert!((b.ods.threshold - (1.0 / 3.0 + d / 3.0)).abs() < 1e-12);
    // OIS: A's t1 counts (5, 10, 5) + B's t2 counts (2, 2, 5): F = 2*7 / (12 + 10) = 14/22.
    assert!((b.ois.precision - 7.0 / 12.0).abs() < 1e-12);
    assert!((b.ois.recall - 0.7).abs() < 1e-12);
    assert!((b.ois.f - 14.0 / 22.0).abs() < 1e-12);
    // AP: P(R) = 1.2 - R on [0.2, 1], sampled at R = 0.20, 0.21, .., 1.00 (81 samples):
    // 0.01 * (81 * 1.2 - 48.6) = 0.486.
    assert!((b.ap - 0.486).abs() < 1e-12, "ap {}", b.ap);
    // Causes: "a" (truth 0, 1) is all matched at t1 and half (B's two 0.9 pixels of 4) at
    // t2; "b" all at t1, none at t2; at ODS both interpolate with weight d.
    assert_eq!(b.causes[0].truth_pixels, 4);
    assert_eq!(b.causes[1].truth_pixels, 6);
    assert!((b.causes[0].recall_curve[1] - 0.5).abs() < 1e-12);
    assert!((b.causes[0].recall_at_ods - (1.0 - 0.5 * d)).abs() < 1e-12);
    assert!((b.causes[1].recall_at_ods - (1.0 - d)).abs() < 1e-12);
}

#[test]
fn binary_and_degenerate_inputs() {
    let (w, h) = (30, 20);
    let truth = mask(w, h, &(2..28).map(|x| (x, 5)).collect::<Vec<_>>());
    let pred = mask(w, h, &(2..15).map(|x| (x, 6)).collect::<Vec<_>>());
    let opts = EdgeBenchmarkOptions {
        max_dist_frac: 0.05,
        ..Default::default()
    };
    let e = evaluate_binary_edges(&pred, &truth, &[], w, h, &opts).unwrap();
    assert_eq!(e.thresholds, vec![0.5]);
    assert_eq!(
        e.counts[0],
        PrCounts {
            matched_pred: 13,
            pred: 13,
            matched_truth: 13,
            truth: 26
        }
    );
    let b = edge_benchmark(&[e]).unwrap();
    // One point: ODS = that point (P 1, R 0.5, F 2/3); AP of a single recall value is 0.
    assert!((b.ods.f - 2.0 / 3.0).abs() < 1e-12);
    assert_eq!(b.ap, 0.0);
    // Empty / mismatched inputs: errors or zero counts, never panics.
    assert!(evaluate_binary_edges(&pred, &truth[1..], &[], w, h, &opts).is_err());
    let zeros = vec![0.0f32; w * h];
    let e0 = soft_edge_eval(&zeros, &truth, &[], w, h, &opts).unwrap();
    assert!(e0.counts.iter().all(|c| c.pred == 0 && c.matched_pred == 0));
    let empty = soft_edge_eval(&[], &[], &[], 0, 0, &opts).unwrap();
    assert!(empty.counts.iter().all(|c| *c == PrCounts::default()));
    assert_eq!(edge_benchmark(&[]).unwrap(), EdgeBenchmark::default());
}
