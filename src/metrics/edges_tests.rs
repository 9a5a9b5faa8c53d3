//! Tests of [`super`] (the BSDS boundary benchmark per image), kept in their own file.

use super::*;

fn mask(w: usize, h: usize, px: &[(usize, usize)]) -> Vec<bool> {
    let mut m = vec![false; w * h];
    for &(x, y) in px {
        m[y * w + x] = true;
    }
    m
}

#[test]
fn shifted_line_matches_within_radius_only() {
    let (w, h) = (40, 50);
    let truth: Vec<_> = (5..46).map(|y| (10, y)).collect();
    let t = mask(w, h, &truth);
    // Shifted by 1 px (< 2 px radius): all 41 pixels match.
    let p1 = mask(w, h, &truth.iter().map(|&(x, y)| (x + 1, y)).collect::<Vec<_>>());
    let c = correspond_pixels(&p1, &t, w, h, 2.0).unwrap();
    assert_eq!(
        c.counts,
        PrCounts {
            matched_pred: 41,
            pred: 41,
            matched_truth: 41,
            truth: 41
        }
    );
    assert!(c.truth_matched.iter().zip(&t).all(|(m, t)| m == t));
    // Shifted by 3 px (> 2 px): nothing matches.
    let p3 = mask(w, h, &truth.iter().map(|&(x, y)| (x + 3, y)).collect::<Vec<_>>());
    let c = correspond_pixels(&p3, &t, w, h, 2.0).unwrap();
    assert_eq!((c.counts.matched_pred, c.counts.pred), (0, 41));
    // Exactly at the radius (2 px) counts: BSDS's test is distance <= radius.
    let p2 = mask(w, h, &truth.iter().map(|&(x, y)| (x + 2, y)).collect::<Vec<_>>());
    assert_eq!(correspond_pixels(&p2, &t, w, h, 2.0).unwrap().counts.matched_pred, 41);
}

#[test]
fn one_to_one_and_maximum_cardinality() {
    let (w, h) = (60, 30);
    // Two predictions next to one truth pixel: one match, P = 1/2, R = 1.
    let t = mask(w, h, &[(10, 10)]);
    let p = mask(w, h, &[(10, 10), (11, 10)]);
    let c = correspond_pixels(&p, &t, w, h, 1.5).unwrap();
    assert_eq!(
        c.counts,
        PrCounts {
            matched_pred: 1,
            pred: 2,
            matched_truth: 1,
            truth: 1
        }
    );
    assert!(
        c.pred_matched[10 * w + 10],
        "the nearer (coincident) prediction is chosen"
    );
    // Truth row y = 10, x = 5..=44; prediction shifted by (+1, +1). Nearest-first greedy
    // matches 39 straight-down pairs and strands truth (5,10) and pred (45,11); the maximum
    // matching pairs every pred (x+1, 11) with truth (x, 10) (distance sqrt 2 <= 1.5) via a
    // 79-vertex augmenting path: all 40 must match.
    let truth: Vec<_> = (5..45).map(|x| (x, 10)).collect();
    let t = mask(w, h, &truth);
    let p = mask(w, h, &truth.iter().map(|&(x, y)| (x + 1, y + 1)).collect::<Vec<_>>());
    let c = correspond_pixels(&p, &t, w, h, 1.5).unwrap();
    assert_eq!(c.counts.matched_pred, 40);
    // Bad sizes and radii are errors, not panics.
    assert!(correspond_pixels(&p, &t[1..], w, h, 1.5).is_none());
    assert!(correspond_pixels(&p, &t, w, h, f64::NAN).is_none());
}
/// A 4-connected staircase (a 30 deg edge as a rasteriser draws it) and a 4-connected
/// digital circle: `boundary.any` looks like this.
fn staircase_truth(w: usize, h: usize) -> Vec<bool> {
    let mut px = Vec::new();
    let mut y_prev = 5usize;
    for x in 5..60 {
        let y = 5 + (x - 5) * 577 / 1000; // tan 30 deg
        for yy in y_prev..=y {
            px.push((x, yy)); // fills each step: 4-connected
        }
        y_prev = y;
    }
    let (cx, cy, r) = (40.0f64, 32.0f64, 12.0f64);
    for y in 0..h {
        for x in 0..w {
            let d = ((x as f64 - cx).powi(2) + (y as f64 - cy).powi(2)).sqrt();
            let inside = |dx: f64, dy: f64| ((x as f64 + dx - cx).powi(2) + (y as f64 + dy - cy).powi(2)).sqrt() < r;
            // Inside pixels with a 4-neighbour outside: a 4-connected ring.
            if d < r && (!inside(1.0, 0.0) || !inside(-1.0, 0.0) || !inside(0.0, 1.0) || !inside(0.0, -1.0)) {
                px.push((x, y));
            }
        }
    }
    mask(w, h, &px)
}

#[test]
fn the_truth_as_a_prediction_scores_one() {
    // Thinning removes the corner pixels of the staircase and the ring from the prediction;
    // unless the truth is thinned the same way they can never be recalled (recall was
    // 113 / 147 = 0.769 here, F 0.869). With both thinned, P = R = F = 1 exactly.
    let (w, h) = (64, 64);
    let truth = staircase_truth(w, h);
    let mut thinned = truth.clone();
    thin_mask(&mut thinned, w, h);
    let removed = truth.iter().zip(&thinned).filter(|(a, b)| **a && !**b).count();
    assert!(removed > 10, "the staircase must lose pixels to thinning ({removed})");
    let opts = EdgeBenchmarkOptions::default();
    // What thinning only the prediction gave (the old scoring): corners never recalled.
    let radius = max_dist_px(w, h, opts.max_dist_frac);
    let old = correspond_pixels(&thinned, &truth, w, h, radius).unwrap().counts;
    assert_eq!((old.matched_truth, old.truth), (113, 147), "{old:?}");
    let e = evaluate_binary_edges(&truth, &truth, &[], w, h, &opts).unwrap();
    let c = e.counts[0];
    assert_eq!((c.matched_pred, c.matched_truth), (c.pred, c.truth), "{c:?}");
    assert_eq!(c.truth, truth.len() - truth.iter().filter(|t| !**t).count() - removed);
    let soft: Vec<f32> = truth.iter().map(|&t| if t { 0.7 } else { 0.0 }).collect();
    let e = soft_edge_eval(&soft, &truth, &[], w, h, &opts).unwrap();
    assert!(
        e.counts
            .iter()
            .all(|c| c.matched_pred == c.pred && c.matched_truth == c.truth)
    );
    assert_eq!(e.best.f, 1.0);
    // Without thinning the truth is used as given.
    let raw = evaluate_binary_edges(&truth, &truth, &[], w, h, &EdgeBenchmarkOptions { thin: false, ..opts });
    assert_eq!(raw.unwrap().counts[0].truth, truth.iter().filter(|t| **t).count());
}

#[test]
fn quantised_maps_are_swept_over_their_levels() {
    // A 0/1 map in an 8-bit PNG reads as 1/255: below every k/100 threshold.
    let (w, h) = (64, 64);
    let truth = staircase_truth(w, h);
    let binary: Vec<f32> = truth.iter().map(|&t| if t { 1.0 / 255.0 } else { 0.0 }).collect();
    let opts = EdgeBenchmarkOptions {
        normalise_by_max: false,
        ..Default::default()
    };
    let fixed = soft_edge_eval(&binary, &truth, &[], w, h, &opts).unwrap();
    assert!(fixed.counts.iter().all(|c| c.pred == 0), "k/100 thresholds see nothing");
    let t = level_thresholds(&binary, 99);
    assert_eq!(t, vec![(1.0f32 / 255.0) as f64]);
    let e = soft_edge_eval_at(&binary, &truth, &[], w, h, &opts, &t).unwrap();
    assert_eq!(e.best.f, 1.0);
    // A 16-bit map with 600 levels, all below 655 / 65535: 99 thresholds of its maximum.
    let levels: Vec<f32> = (1..=600).map(|v| v as f32 / 65535.0).collect();
    let t = level_thresholds(&levels, 99);
    assert_eq!(t.len(), 99);
    assert!((t[98] - 0.99 * 600.0 / 65535.0).abs() < 1e-9 && (t[0] - 0.01 * 600.0 / 65535.0).abs() < 1e-9);
    // A few distinct levels: exactly those, increasing; nothing positive: empty.
    assert_eq!(level_thresholds(&[0.5, 0.25, 0.5, 0.0, f32::NAN], 99), vec![0.25, 0.5]);
    assert!(level_thresholds(&[0.0, -1.0], 99).is_empty());
    assert_eq!(
        soft_edge_eval_at(&binary, &truth, &[], w, h, &opts, &[0.5, 0.25]).unwrap_err(),
        MetricsError::Thresholds(vec![0.5, 0.25])
    );
    // The messages the eval reports.
    assert_eq!(
        soft_edge_eval_at(&binary, &truth, &[], w, h, &opts, &[0.5, 0.25])
            .unwrap_err()
            .to_string(),
        "thresholds must be finite and increasing, got [0.5, 0.25]"
    );
    assert_eq!(
        soft_edge_eval(&binary, &truth[1..], &[], w, h, &opts)
            .unwrap_err()
            .to_string(),
        format!(
            "edge map has {} and truth {} pixels, expected {w}x{h} = {}",
            w * h,
            w * h - 1,
            w * h
        )
    );
}

#[test]
fn thinning_makes_a_thick_soft_ridge_precise() {
    // A Gaussian ridge (sigma 1.5 px) centred on column 20, full height; truth is column 20.
    // At threshold 0.1 of the max the band is 7 px wide (|dx| <= 3, exp(-9/4.5) = 0.135),
    // so without thinning one-to-one matching gives P = 40/280 = 1/7; thinning leaves a
    // single column, so P = 1. Thinning a band of width 7 also erodes each end of the
    // resulting line by about (7 - 1) / 2 = 3 px (as MATLAB's `thin` does on a rectangle),
    // so R is about 34/40 = 0.85; 0.8 allows one more pixel per end.
    let (w, h) = (40, 40);
    let map: Vec<f32> = (0..w * h)
        .map(|i| {
            let dx = (i % w) as f32 - 20.0;
            (-dx * dx / (2.0 * 1.5 * 1.5)).exp()
        })
        .collect();
    let truth = mask(w, h, &(0..h).map(|y| (20, y)).collect::<Vec<_>>());
    let base = EdgeBenchmarkOptions {
        max_dist_frac: 2.0 / (w as f64 * 2f64.sqrt()),
        ..Default::default()
    };
    let thin = soft_edge_eval(&map, &truth, &[], w, h, &base).unwrap();
    let thick = soft_edge_eval(&map, &truth, &[], w, h, &EdgeBenchmarkOptions { thin: false, ..base }).unwrap();
    let k = 9; // threshold 0.10
    assert!((thin.thresholds[k] - 0.10).abs() < 1e-12);
    assert_eq!(thick.counts[k].pred, 7 * 40);
    assert!(thick.counts[k].precision() < 0.2);
    assert!(thin.counts[k].precision() > 0.99, "{:?}", thin.counts[k]);
    assert!(thin.counts[k].recall() > 0.8, "{:?}", thin.counts[k]);
}
