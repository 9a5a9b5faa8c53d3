use super::*;
use crate::vision::detect::box_regressor::{MAX_DELTA, apply_deltas};
use crate::vision::detect::crops::LabelledBox;
use crate::vision::detect::detector::tests::target_image;
use crate::vision::detect::window_model::window_shape;

#[test]
fn deltas_and_their_application_are_inverse() {
    let p = [10.0, 20.0, 40.0, 80.0];
    let g = [14.0, 12.0, 36.0, 96.0];
    let t = box_deltas(p, g);
    // Centres (30, 60) -> (32, 60): dx = 2 / 40; widths 40 -> 36, heights 80 -> 96.
    assert_eq!(t[0], 2.0 / 40.0);
    assert_eq!(t[1], 0.0);
    assert!((t[2] - (0.9f64).ln()).abs() < 1e-15 && (t[3] - (1.2f64).ln()).abs() < 1e-15);
    let back = apply_deltas(p, t);
    for k in 0..4 {
        assert!((back[k] - g[k]).abs() < 1e-12, "{back:?} vs {g:?}");
    }
    // Far-off predictions are clamped: the centre moves at most MAX_DELTA box sizes.
    let far = apply_deltas(p, [10.0, f64::NAN, 10.0, -10.0]);
    assert!((far[0] + 0.5 * far[2] - (30.0 + MAX_DELTA * 40.0)).abs() < 1e-12);
    assert!((far[1] + 0.5 * far[3] - 60.0).abs() < 1e-12, "NaN counts as no move");
    assert!((far[2] - 40.0 * MAX_DELTA.exp()).abs() < 1e-9 && (far[3] - 80.0 * (-MAX_DELTA).exp()).abs() < 1e-9);
}

/// Images with one square target each (the detector tests' pattern) at a random place.
fn square_targets(n: usize, seed: u64) -> Vec<LabelledImage> {
    let mut rng = RandomStream::seeded(seed);
    (0..n)
        .map(|i| {
            let side = rng.between(32.0, 48.0).round();
            let (x, y) = (
                rng.between(8.0, 112.0 - side).round(),
                rng.between(8.0, 96.0 - side).round(),
            );
            LabelledImage {
                key: format!("sequence_{i:06}/frame_000000"),
                image: target_image(128, 104, &[(x, y, side)], seed ^ i as u64),
                objects: vec![LabelledBox {
                    category: "target".into(),
                    bbox: [x, y, side, side],
                    visible_fraction: 1.0,
                    truncated: false,
                }],
            }
        })
        .collect()
}

#[test]
fn pairs_are_near_their_objects_and_deterministic() {
    let images = square_targets(6, 4);
    let refs: Vec<&LabelledImage> = images.iter().collect();
    let hog = HogOptions::default();
    let shape = window_shape(1.0, 48, 3);
    let opts = RegressionOptions::default();
    let crops = CropOptions::default();
    let s = regression_samples(&refs, "target", [None, None], shape, &crops, &hog, &opts, 7);
    let n = s.proposals.len();
    // Most jitters pass the IoU test (shifts up to 0.15 and log scales up to 0.2 give IoU
    // >= 0.6 for most draws), none fails it.
    assert!(n >= 6 * opts.jitters_per_object / 2, "{n} pairs");
    let dims = s.features.len() / n;
    assert_eq!(dims, shape.blocks(2)[0] * shape.blocks(2)[1] * hog.block_dims());
    for (p, g) in s.proposals.iter().zip(&s.objects) {
        assert!(box_iou(*p, *g) >= opts.min_iou);
    }
    let again = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| regression_samples(&refs, "target", [None, None], shape, &crops, &hog, &opts, 7));
    assert_eq!((again.features, again.proposals), (s.features, s.proposals));
    // An aspect range that excludes the squares gives no pair.
    let none = regression_samples(&refs, "target", [Some(1.5), None], shape, &crops, &hog, &opts, 7);
    assert!(none.proposals.is_empty());
}

#[test]
fn a_regressor_trained_on_jittered_windows_moves_held_out_boxes_onto_their_objects() {
    // The target pattern's edges sit at known places in the window, so the descriptor says
    // where the box is off: held-out boxes must end closer to their objects. The IoU of a
    // jittered window with its object averages ~0.75; the fitted map must raise the mean
    // on unseen images by a clear margin (0.05 is ~10 standard errors of the mean over the
    // ~90 held-out pairs, whose IoUs spread ~0.1).
    let hog = HogOptions::default();
    let shape = window_shape(1.0, 48, 3);
    let opts = RegressionOptions::default();
    let crops = CropOptions::default();
    let train = square_targets(30, 1);
    let val = square_targets(12, 2);
    let sample = |imgs: &[LabelledImage], seed| {
        let refs: Vec<&LabelledImage> = imgs.iter().collect();
        regression_samples(&refs, "target", [None, None], shape, &crops, &hog, &opts, seed)
    };
    let (tr, va) = (sample(&train, 3), sample(&val, 4));
    let dims = tr.features.len() / tr.proposals.len();
    let (reg, facts) = fit_box_regressor(&tr, &va, dims, &opts).unwrap();
    assert!(reg.is_some() && facts.lambda.is_some(), "{facts:?}");
    assert!(
        facts.val_iou_after > facts.val_iou_before + 0.05,
        "mean IoU {:.3} -> {:.3}",
        facts.val_iou_before,
        facts.val_iou_after
    );
    // No validation pair: no regressor, IoUs reported as unchanged.
    let (none, f) = fit_box_regressor(&tr, &RegressionSamples::default(), dims, &opts).unwrap();
    assert!(none.is_none() && f.lambda.is_none() && f.val_iou_after == f.val_iou_before);
}
