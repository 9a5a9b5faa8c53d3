//! Tests of [`super`] (template matching), kept in their own file.

use super::*;
use crate::vision::filter::gaussian_blur;

const ALL: [MatchMethod; 6] = [
    MatchMethod::Correlation,
    MatchMethod::ZeroMeanCorrelation,
    MatchMethod::SumSquaredDifference,
    MatchMethod::NormalisedSquaredDifference,
    MatchMethod::NormalisedCorrelation,
    MatchMethod::ZeroMeanNormalisedCorrelation,
];

fn lcg(seed: u64) -> impl FnMut() -> f32 {
    let mut s = seed;
    move || {
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (s >> 40) as f32 / (1u64 << 24) as f32
    }
}

/// Blurred noise (sigma 2 px) stretched to `[0.1, 0.9]`: texture at every scale the
/// pyramid keeps.
fn texture(w: usize, h: usize, seed: u64) -> GrayImage {
    let mut rnd = lcg(seed);
    let noise = GrayImage::from_fn(w, h, |_, _| rnd());
    let smooth = gaussian_blur(&noise, 2.0, Border::Reflect101);
    let lo = smooth.data.iter().cloned().fold(f32::MAX, f32::min);
    let hi = smooth.data.iter().cloned().fold(f32::MIN, f32::max);
    smooth.map(|v| 0.1 + 0.8 * (v - lo) / (hi - lo))
}

fn crop(img: &GrayImage, x0: usize, y0: usize, w: usize, h: usize) -> GrayImage {
    GrayImage::from_fn(w, h, |x, y| img.get(x0 + x, y0 + y))
}

fn opts(method: MatchMethod, pyramid_levels: Option<usize>) -> TemplateMatchOptions {
    TemplateMatchOptions {
        method,
        pyramid_levels,
        ..Default::default()
    }
}

const ZNCC: MatchMethod = MatchMethod::ZeroMeanNormalisedCorrelation;
const SSD: MatchMethod = MatchMethod::SumSquaredDifference;

/// OpenCV's formulas evaluated directly in f64.
fn reference(img: &GrayImage, t: &GrayImage, method: MatchMethod, x: usize, y: usize) -> f64 {
    let n = t.data.len() as f64;
    let pairs: Vec<(f64, f64)> = (0..t.height)
        .flat_map(|ty| (0..t.width).map(move |tx| (tx, ty)))
        .map(|(tx, ty)| (t.get(tx, ty) as f64, img.get(x + tx, y + ty) as f64))
        .collect();
    let mt = pairs.iter().map(|p| p.0).sum::<f64>() / n;
    let mi = pairs.iter().map(|p| p.1).sum::<f64>() / n;
    let sum = |f: &dyn Fn(f64, f64) -> f64| pairs.iter().map(|&(a, b)| f(a, b)).sum::<f64>();
    match method {
        MatchMethod::Correlation => sum(&|a, b| a * b),
        MatchMethod::ZeroMeanCorrelation => sum(&|a, b| (a - mt) * (b - mi)),
        MatchMethod::SumSquaredDifference => sum(&|a, b| (a - b).powi(2)),
        MatchMethod::NormalisedSquaredDifference => {
            sum(&|a, b| (a - b).powi(2)) / (sum(&|a, _| a * a) * sum(&|_, b| b * b)).sqrt()
        }
        MatchMethod::NormalisedCorrelation => sum(&|a, b| a * b) / (sum(&|a, _| a * a) * sum(&|_, b| b * b)).sqrt(),
        MatchMethod::ZeroMeanNormalisedCorrelation => {
            sum(&|a, b| (a - mt) * (b - mi)) / (sum(&|a, _| (a - mt).powi(2)) * sum(&|_, b| (b - mi).powi(2))).sqrt()
        }
    }
}

#[test]
fn scores_by_hand_and_against_the_definitions() {
    // Image [[1 2 3 4] [5 6 7 8] [9 10 11 12]] / 10, template [[1 0] [0 1]]: a 3 x 2 map.
    let img = GrayImage::from_fn(4, 3, |x, y| (1 + x + 4 * y) as f32 / 10.0);
    let t = GrayImage::from_vec(2, 2, vec![1.0, 0.0, 0.0, 1.0]);
    let cc = match_template(&img, &t, MatchMethod::Correlation);
    assert_eq!((cc.width, cc.height), (3, 2));
    // (0, 0): I(0, 0) + I(1, 1) = 0.1 + 0.6; (2, 1): I(2, 1) + I(3, 2) = 0.7 + 1.2.
    assert!((cc.get(0, 0) - 0.7).abs() < 1e-6 && (cc.get(2, 1) - 1.9).abs() < 1e-6);
    // SSD at (0, 0): 0.9^2 + 0.2^2 + 0.5^2 + 0.4^2 = 1.26.
    let ssd = match_template(&img, &t, MatchMethod::SumSquaredDifference);
    assert!((ssd.get(0, 0) - 1.26).abs() < 1e-6);
    // Every method at every position of a random case, against the f64 definitions: the
    // f32 correlation of 20 products and the f64 sums agree to ~1e-6.
    let img = texture(23, 17, 4);
    let mut rnd = lcg(8);
    let t = GrayImage::from_fn(5, 4, |_, _| rnd());
    for method in ALL {
        let map = match_template(&img, &t, method);
        assert_eq!((map.width, map.height), (19, 14));
        for y in 0..map.height {
            for x in 0..map.width {
                let want = reference(&img, &t, method, x, y);
                assert!(
                    (map.get(x, y) as f64 - want).abs() < 2e-5 * want.abs().max(1.0),
                    "{method:?} ({x}, {y}): {} vs {want}",
                    map.get(x, y)
                );
            }
        }
    }
}

#[test]
fn finds_an_exact_cut_out() {
    let img = texture(320, 240, 1);
    let t = crop(&img, 101, 57, 24, 20);
    for method in ALL[1..].iter().copied() {
        let m = best_match(&img, &t, &opts(method, Some(1))).unwrap();
        assert_eq!(m.top_left, (101, 57), "{method:?}");
        // Centre (101 + 11.5, 57 + 9.5). An exact copy peaks sharply at the true place; for
        // the squared differences and the normalised scores the parabola through its
        // neighbours stays within 0.02 px of it (measured 0.011). The unnormalised
        // zero-mean correlation grows with the window's contrast, which skews its peak
        // (0.14 px here): only its integer position is meaningful.
        if method != MatchMethod::ZeroMeanCorrelation {
            assert!(
                (m.x_px - 112.5).abs() < 0.02 && (m.y_px - 66.5).abs() < 0.02,
                "{method:?} {m:?}"
            );
        }
    }
    let zncc = best_match(&img, &t, &opts(ZNCC, Some(1))).unwrap();
    assert!((zncc.score - 1.0).abs() < 1e-5, "{}", zncc.score);
    assert!(best_match(&img, &t, &opts(SSD, Some(1))).unwrap().score < 1e-5);
}

#[test]
fn zncc_survives_an_affine_brightness_change_where_ssd_fails() {
    // A dark textured target (levels 0..0.4, mean 0.2) in a black scene; the template is cut
    // from this image, then the scene is seen as I' = 0.5 I + 0.3.
    // At the target SSD pays for the offset: sum (T - 0.5 T - 0.3)^2 = n (0.25 var T +
    // (0.5 * 0.2 - 0.3)^2) = n (0.0033 + 0.04); on black (I' = 0.3) only n (var T + 0.01)
    // = 0.023 n. So SSD's best is in the black; ZNCC, invariant to the change, finds the
    // target with score 1.
    let tex = texture(40, 40, 3);
    let img = GrayImage::from_fn(160, 120, |x, y| {
        if (90..130).contains(&x) && (50..90).contains(&y) {
            (tex.get(x - 90, y - 50) - 0.1) * 0.5
        } else {
            0.0
        }
    });
    let t = crop(&img, 100, 60, 20, 20);
    let seen = img.map(|v| 0.5 * v + 0.3);
    let zncc = best_match(&seen, &t, &opts(ZNCC, Some(1))).unwrap();
    assert_eq!(zncc.top_left, (100, 60));
    assert!((zncc.score - 1.0).abs() < 1e-4, "{}", zncc.score);
    let ssd = best_match(&seen, &t, &opts(SSD, Some(1))).unwrap();
    let (sx, sy) = ssd.top_left;
    assert!(
        sx.abs_diff(100) > 20 || sy.abs_diff(60) > 20,
        "SSD should miss: {ssd:?}"
    );
    // ... and really prefers the wrong place: its score there beats the true position's.
    let map = match_template(&seen, &t, SSD);
    assert!(
        ssd.score < 0.8 * map.get(100, 60),
        "{} vs {}",
        ssd.score,
        map.get(100, 60)
    );
    // The pyramid search agrees with the full one.
    let pyramid = best_match(&seen, &t, &TemplateMatchOptions::default()).unwrap();
    assert_eq!(pyramid.top_left, (100, 60));
}

/// A Gaussian blob of sigma 2.5 px, amplitude 0.8 on 0.1, centred at `(cx, cy)`, each
/// pixel the mean of 4 x 4 samples over its area.
fn blob(w: usize, h: usize, cx: f32, cy: f32) -> GrayImage {
    GrayImage::from_fn(w, h, |x, y| {
        let mut sum = 0.0;
        for sy in 0..4 {
            for sx in 0..4 {
                let px = x as f32 - 0.375 + 0.25 * sx as f32 - cx;
                let py = y as f32 - 0.375 + 0.25 * sy as f32 - cy;
                sum += (-(px * px + py * py) / (2.0 * 2.5 * 2.5)).exp();
            }
        }
        0.1 + 0.8 * sum / 16.0
    })
}

#[test]
fn sub_pixel_position_of_a_shifted_blob() {
    let t = blob(21, 21, 10.0, 10.0);
    for (cx, cy) in [(30.3, 20.0), (30.0, 21.7), (25.6, 18.2)] {
        let img = blob(64, 48, cx, cy);
        for levels in [1, 2] {
            let m = best_match(&img, &t, &opts(ZNCC, Some(levels))).unwrap();
            // The requirement is 0.1 px; a parabola through this smooth peak (about
            // 2.5 sqrt(2) px wide) is biased by 0.004 px (measured), so hold it to 0.02.
            assert!(
                (m.x_px - cx).abs() < 0.02 && (m.y_px - cy).abs() < 0.02,
                "({cx}, {cy}) levels {levels}: {m:?}"
            );
        }
    }
}

#[test]
fn pyramid_search_equals_full_search() {
    let clean = texture(320, 240, 2);
    let mut rnd = lcg(12);
    // Sensor-like noise (sigma ~ 0.01) on the searched image, so no score is exactly 1.
    let noisy = GrayImage::from_vec(320, 240, clean.data.iter().map(|v| v + 0.035 * (rnd() - 0.5)).collect());
    let places = [
        (0, 0),
        (288, 208),
        (1, 207),
        (287, 3),
        (37, 91),
        (150, 120),
        (201, 33),
        (75, 175),
        (243, 141),
    ];
    // Auto levels: 3 for 32 px (32, 16, 8), 2 for 17 px (17, 9), 4 for 64 px.
    for size in [32, 17, 64] {
        for &(x, y) in &places {
            let (x, y) = (x.min(320 - size), y.min(240 - size));
            let t = crop(&clean, x, y, size, size);
            let full = best_match(&noisy, &t, &opts(ZNCC, Some(1))).unwrap();
            for levels in [None, Some(2)] {
                let fast = best_match(&noisy, &t, &opts(ZNCC, levels)).unwrap();
                assert_eq!(full.top_left, (x, y), "size {size}");
                assert_eq!(
                    fast.top_left, full.top_left,
                    "size {size} at ({x}, {y}) levels {levels:?}"
                );
                // Same scores up to the rounding of a differently centred crop.
                assert!((fast.x_px - full.x_px).abs() < 1e-3 && (fast.y_px - full.y_px).abs() < 1e-3);
                assert!((fast.score - full.score).abs() < 1e-5);
            }
        }
    }
}

#[test]
fn pyramid_levels_keep_the_template_at_least_8_px() {
    assert_eq!(auto_pyramid_levels(32, 32), 3); // 32, 16, 8
    assert_eq!(auto_pyramid_levels(64, 100), 4); // 64, 32, 16, 8
    assert_eq!(auto_pyramid_levels(200, 200), 4); // capped
    assert_eq!(auto_pyramid_levels(15, 40), 2); // 15, 8
    assert_eq!(auto_pyramid_levels(14, 40), 1); // 14 -> 7 would be too small
}

#[test]
fn degenerate_inputs_do_not_panic() {
    let img = texture(30, 20, 5);
    let big = GrayImage::new(31, 5);
    for method in ALL {
        assert!(match_template(&img, &big, method).data.is_empty());
        assert!(match_template(&img, &GrayImage::new(0, 0), method).data.is_empty());
        assert!(match_template(&GrayImage::new(0, 0), &img, method).data.is_empty());
        for levels in [Some(1), None, Some(3)] {
            let o = opts(method, levels);
            assert!(best_match(&img, &big, &o).is_none());
            assert!(best_match(&img, &GrayImage::new(3, 0), &o).is_none());
            // Template the size of the image: one position.
            let m = best_match(&img, &img, &o).unwrap();
            assert_eq!(m.top_left, (0, 0));
            assert_eq!((m.x_px, m.y_px), (14.5, 9.5));
        }
    }
    // Flat image or flat template: ZNCC has no denominator, scores 0 (no NaN).
    let flat = GrayImage::from_fn(30, 20, |_, _| 0.5);
    let all_zero = |map: GrayImage| map.data.iter().all(|&v| v == 0.0);
    assert!(all_zero(match_template(&flat, &crop(&img, 3, 3, 8, 8), ZNCC)));
    assert!(all_zero(match_template(&img, &crop(&flat, 0, 0, 8, 8), ZNCC)));
    // NaN in the image: the windows over it score NaN, the others are untouched.
    let mut holed = img.clone();
    holed.set(10, 10, f32::NAN);
    let t = crop(&img, 20, 5, 8, 8);
    let map = match_template(&holed, &t, ZNCC);
    let clean_map = match_template(&img, &t, ZNCC);
    for y in 0..map.height {
        for x in 0..map.width {
            let over_hole = (x..x + 8).contains(&10) && (y..y + 8).contains(&10);
            assert_eq!(map.get(x, y).is_nan(), over_hole, "({x}, {y})");
            assert!(over_hole || (map.get(x, y) - clean_map.get(x, y)).abs() < 1e-5);
        }
    }
    let m = best_match(&holed, &t, &TemplateMatchOptions::default()).unwrap();
    assert_eq!(m.top_left, (20, 5));
    let all_nan = GrayImage::from_fn(10, 10, |_, _| f32::NAN);
    assert!(best_match(&all_nan, &GrayImage::new(3, 3), &opts(ZNCC, Some(1))).is_none());
}
