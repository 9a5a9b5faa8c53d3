//! Tests of [`super`] (Harris and Shi-Tomasi corners), kept in their own file.

use super::*;
use crate::vision::canny::tests::render;

/// The default options with `f` applied.
fn options(f: impl FnOnce(&mut HarrisOptions)) -> HarrisOptions {
    let mut o = HarrisOptions::default();
    f(&mut o);
    o
}

/// A square of side `side` centred at `(cx, cy)`, rotated by `theta`: the inside test and
/// the four vertices.
fn rotated_square(cx: f32, cy: f32, side: f32, theta: f32) -> (impl Fn(f32, f32) -> bool, Vec<Vec2>) {
    let (s, c) = theta.sin_cos();
    let half = side / 2.0;
    let inside = move |x: f32, y: f32| {
        let (dx, dy) = (x - cx, y - cy);
        (dx * c + dy * s).abs() < half && (-dx * s + dy * c).abs() < half
    };
    let vertices = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
        .iter()
        .map(|&(u, v): &(f32, f32)| Vec2::new(cx + half * (u * c - v * s), cy + half * (u * s + v * c)))
        .collect();
    (inside, vertices)
}

/// A checkerboard of `cell`-pixel squares rotated by `theta` about `(ox, oy)`, filling the
/// image, and its X-corners inside `[lo, hi]^2`.
fn checkerboard(size: usize, cell: f32, ox: f32, oy: f32, theta: f32, lo: f32, hi: f32) -> (GrayImage, Vec<Vec2>) {
    let (s, c) = theta.sin_cos();
    let img = render(size, size, 16, 0.2, 0.8, |x, y| {
        let (dx, dy) = (x - ox, y - oy);
        let (u, v) = (dx * c + dy * s, -dx * s + dy * c);
        ((u / cell).floor() + (v / cell).floor()) as i64 % 2 == 0
    });
    let mut truth = Vec::new();
    for a in -20..=20 {
        for b in -20..=20 {
            let (u, v) = (a as f32 * cell, b as f32 * cell);
            let (x, y) = (ox + u * c - v * s, oy + u * s + v * c);
            if x >= lo && x <= hi && y >= lo && y <= hi {
                truth.push(Vec2::new(x, y));
            }
        }
    }
    (img, truth)
}

/// The distance from `q` to the nearest of `points`, pixels.
fn nearest(points: &[Vec2], q: Vec2) -> f32 {
    points.iter().map(|p| p.distance(q)).fold(f32::INFINITY, f32::min)
}

#[test]
fn rotated_square_corners_are_found_within_half_a_pixel_and_nothing_else() {
    // Side 30 px, rotated 20 degrees, anti-aliased by 16 x 16 supersampling (coverage exact
    // to 1/256). cornerSubPix converges to the point the two edges' gradients are
    // orthogonal to, i.e. the edges' intersection, up to the mixed gradients at the tip and
    // the staircase of sharp rotated edges: measured at most 0.29 px, so 0.5 px holds with
    // margin. The Harris response peak itself lies ~1.6 px inside an L-corner at these
    // scales (Rohr's localisation bias), so the quadratic fit cannot meet 0.5 px: checked
    // below as the documented behaviour.
    let (inside, vertices) = rotated_square(32.3, 31.6, 30.0, 20f32.to_radians());
    let img = render(64, 64, 16, 0.2, 0.8, inside);
    for score in [CornerScore::Harris { k: 0.04 }, CornerScore::ShiTomasi] {
        let corners = detect_keypoints(&img, &options(|o| o.score = score));
        assert_eq!(corners.len(), 4, "{score:?}: {corners:?}");
        for v in &vertices {
            let d = corners
                .iter()
                .map(|c| c.position_px.distance(*v))
                .fold(f32::INFINITY, f32::min);
            assert!(d < 0.5, "{score:?}: vertex {v} missed by {d} px");
        }
        assert!(
            corners.windows(2).all(|p| p[0].response >= p[1].response),
            "strongest first"
        );
    }
    let peaks = detect_keypoints(&img, &options(|o| o.subpixel = SubPixel::Quadratic));
    assert_eq!(peaks.len(), 4);
    for v in &vertices {
        let p = peaks
            .iter()
            .min_by(|a, b| a.position_px.distance(*v).total_cmp(&b.position_px.distance(*v)))
            .unwrap();
        let offset = p.position_px - *v;
        let inward = offset.dot((Vec2::new(32.3, 31.6) - *v).normalize());
        assert!(
            (1.2..2.0).contains(&offset.length()) && inward > 0.95 * offset.length(),
            "response peak offset {offset}"
        );
    }
}

#[test]
fn response_is_invariant_to_a_brightness_offset() {
    // Derivatives cancel the offset; what remains is f32 rounding of the grey levels
    // (~1e-7 relative) through the kernels: far below 1e-4 of the peak response.
    let (inside, _) = rotated_square(30.2, 28.7, 24.0, 0.3);
    let img = render(60, 60, 4, 0.2, 0.6, inside);
    let brighter = img.map(|v| v + 0.25);
    for score in [CornerScore::Harris { k: 0.04 }, CornerScore::ShiTomasi] {
        let o = options(|o| o.score = score);
        let (a, b) = (corner_response(&img, &o), corner_response(&brighter, &o));
        let max = a.data.iter().copied().fold(0.0, f32::max);
        let worst = a.max_abs_diff(&b);
        assert!(worst <= 1e-4 * max, "{score:?}: {worst} vs max {max}");
        let (ca, cb) = (detect_keypoints(&img, &o), detect_keypoints(&brighter, &o));
        assert_eq!(ca.len(), 4);
        assert_eq!(ca.len(), cb.len());
        for (p, q) in ca.iter().zip(&cb) {
            assert!(
                (p.position_px.x - q.position_px.x).abs() < 1e-3 && (p.position_px.y - q.position_px.y).abs() < 1e-3,
                "{p:?} vs {q:?}"
            );
        }
    }
}

#[test]
fn response_is_exactly_covariant_under_an_integer_shift() {
    // Two crops of one canvas, offset by (5, 3): every output pixel is computed from the same
    // neighbour values in the same order, so away from the crop borders (8 px: gradient
    // radius 3 plus window radius 5) the responses are bit-identical.
    let (inside, _) = rotated_square(48.4, 47.3, 22.0, 0.5);
    let canvas = render(96, 96, 4, 0.3, 0.7, |x, y| {
        inside(x, y) || (x - 30.0).hypot(y - 62.0) < 6.5
    });
    let crop = |ox: usize, oy: usize| GrayImage::from_fn(64, 64, |x, y| canvas.get(x + ox, y + oy));
    let (dx, dy) = (5, 3);
    let (a, b) = (crop(10, 12), crop(10 + dx, 12 + dy));
    let o = HarrisOptions::default();
    let (ra, rb) = (corner_response(&a, &o), corner_response(&b, &o));
    for y in 8..64 - 8 - dy {
        for x in 8..64 - 8 - dx {
            assert_eq!(ra.get(x + dx, y + dy).to_bits(), rb.get(x, y).to_bits(), "({x}, {y})");
        }
    }
    let (ca, cb) = (detect_keypoints(&a, &o), detect_keypoints(&b, &o));
    assert!(ca.len() >= 4, "{ca:?}");
    assert_eq!(ca.len(), cb.len());
    for (p, q) in ca.iter().zip(&cb) {
        assert!(
            (p.position_px.x - dx as f32 - q.position_px.x).abs() < 1e-4
                && (p.position_px.y - dy as f32 - q.position_px.y).abs() < 1e-4,
            "{p:?} vs {q:?}"
        );
        assert_eq!(p.response, q.response);
    }
}

#[test]
fn response_is_covariant_under_a_rotation_by_90_degrees() {
    // J(u, v) = I(v, h - 1 - u) turns the image by 90 degrees; the derivative kernels and the
    // reflect-101 border are symmetric under it, so only the order of the separable passes
    // changes: rounding, 1e-5 of the peak. Corner positions map likewise (1e-3 px).
    let (inside, _) = rotated_square(27.6, 31.2, 20.0, 0.35);
    let img = render(56, 64, 4, 0.25, 0.75, inside);
    let (w, h) = (img.width, img.height);
    let turned = GrayImage::from_fn(h, w, |u, v| img.get(v, h - 1 - u));
    let o = HarrisOptions::default();
    let (r, rt) = (corner_response(&img, &o), corner_response(&turned, &o));
    let max = r.data.iter().copied().fold(0.0, f32::max);
    for v in 0..w {
        for u in 0..h {
            assert!((rt.get(u, v) - r.get(v, h - 1 - u)).abs() <= 1e-5 * max, "({u}, {v})");
        }
    }
    let (c, ct) = (detect_keypoints(&img, &o), detect_keypoints(&turned, &o));
    assert_eq!(c.len(), 4);
    assert_eq!(ct.len(), 4);
    for p in &c {
        let (u, v) = ((h - 1) as f32 - p.position_px.y, p.position_px.x);
        let d = ct
            .iter()
            .map(|q| (q.position_px.x - u).hypot(q.position_px.y - v))
            .fold(f32::INFINITY, f32::min);
        assert!(d < 1e-3, "{p:?}: {d} px");
    }
}

#[test]
fn eigenvalues_classify_flat_edge_and_corner_pixels() {
    // An axis-aligned square [15.5, 45.5]^2 of contrast 0.6 on 0.2: its sides pass between
    // pixels 15 and 16 and between 45 and 46.
    let img = render(64, 64, 4, 0.2, 0.8, |x, y| x > 15.5 && x < 45.5 && y > 15.5 && y < 45.5);
    let o = HarrisOptions::default();
    let (big, small) = eigenvalue_maps(&img, &o);
    let t = ClassifyThresholds::default();
    let at = |x: usize, y: usize| classify(big.get(x, y), small.get(x, y), &t);
    assert_eq!(at(30, 30), PixelClass::Flat, "inside");
    assert_eq!(at(5, 58), PixelClass::Flat, "background");
    assert_eq!(at(16, 30), PixelClass::Edge, "left side");
    assert_eq!(at(30, 45), PixelClass::Edge, "bottom side");
    assert_eq!(at(16, 16), PixelClass::Corner, "vertex");
    assert_eq!(at(45, 45), PixelClass::Corner, "vertex");
    // The edge's large eigenvalue is the documented 0.068 h^2 for a step through the window
    // centre (here 0.5 px off it and pixel-sampled: within 10 %); the small one vanishes.
    let predicted = 0.068 * 0.6 * 0.6;
    let on_edge = big.get(16, 30).max(big.get(15, 30));
    assert!((on_edge / predicted - 1.0).abs() < 0.1, "{on_edge} vs {predicted}");
    assert!(small.get(16, 30) < 1e-6 * on_edge.max(1.0));
    // The tensor agrees with its eigenvalues: trace = l1 + l2.
    let tensor = structure_tensor(&img, o.sigma_derivative_px, o.sigma_window_px, o.border);
    for (x, y) in [(16, 16), (16, 30), (30, 30), (20, 17)] {
        let trace = tensor.xx.get(x, y) + tensor.yy.get(x, y);
        assert!((trace - big.get(x, y) - small.get(x, y)).abs() <= 1e-6 * trace.max(1e-6));
    }
}

#[test]
fn classify_by_hand() {
    let t = ClassifyThresholds::default();
    assert_eq!(classify(0.0, 0.0, &t), PixelClass::Flat);
    assert_eq!(classify(5e-5, 5e-5, &t), PixelClass::Flat);
    assert_eq!(classify(1e-2, 1e-5, &t), PixelClass::Edge);
    assert_eq!(classify(1e-5, 1e-2, &t), PixelClass::Edge);
    assert_eq!(classify(2e-2, 1e-3, &t), PixelClass::Edge, "ratio 20 > 10");
    assert_eq!(classify(2e-3, 1e-3, &t), PixelClass::Corner);
    assert_eq!(classify(1e-3, 2e-3, &t), PixelClass::Corner);
    assert_eq!(classify(f32::NAN, 1.0, &t), PixelClass::Flat);
}

#[test]
fn shi_tomasi_and_harris_find_the_same_checkerboard_corners() {
    // A 12 px checkerboard rotated 10 degrees filling 96 x 96. X-corners are point-symmetric,
    // so both scores peak on them and cornerSubPix is unbiased there (measured ~0.03 px;
    // 0.1 allowed). Compared inside [10, 86]^2, away from the mirrored border.
    let (img, truth) = checkerboard(96, 12.0, 47.3, 48.6, 10f32.to_radians(), 10.0, 86.0);
    let inner = |c: &&Keypoint| {
        c.position_px.x >= 10.0 && c.position_px.x <= 86.0 && c.position_px.y >= 10.0 && c.position_px.y <= 86.0
    };
    let harris: Vec<Keypoint> = detect_keypoints(&img, &HarrisOptions::default())
        .iter()
        .filter(inner)
        .copied()
        .collect();
    let shi_options = options(|o| o.score = CornerScore::ShiTomasi);
    let shi: Vec<Keypoint> = detect_keypoints(&img, &shi_options)
        .iter()
        .filter(inner)
        .copied()
        .collect();
    assert_eq!(
        harris.len(),
        truth.len(),
        "Harris found {} of {}",
        harris.len(),
        truth.len()
    );
    assert_eq!(
        shi.len(),
        truth.len(),
        "Shi-Tomasi found {} of {}",
        shi.len(),
        truth.len()
    );
    for c in harris.iter().chain(&shi) {
        assert!(
            nearest(&truth, c.position_px) < 0.1,
            "{c:?} is {} px from an X-corner",
            nearest(&truth, c.position_px)
        );
    }
    let points: Vec<Vec2> = shi.iter().map(|c| c.position_px).collect();
    for c in &harris {
        assert!(
            nearest(&points, c.position_px) < 0.01,
            "{c:?} not in the Shi-Tomasi set"
        );
    }
    // The quadratic fit finds the response peak, which an X-corner's symmetry puts on the
    // vertex, but the response there is flat-topped (within 10 % over 3x3 at these scales),
    // so the peak is weakly defined: measured 0.15 px mean, 0.31 px worst; 0.4 allowed.
    let quadratic = detect_keypoints(&img, &options(|o| o.subpixel = SubPixel::Quadratic));
    let errors: Vec<f32> = quadratic
        .iter()
        .filter(inner)
        .map(|c| nearest(&truth, c.position_px))
        .collect();
    assert_eq!(errors.len(), truth.len());
    assert!(errors.iter().all(|&e| e < 0.4), "{errors:?}");
    assert!(errors.iter().sum::<f32>() / (errors.len() as f32) < 0.2, "{errors:?}");
}

#[test]
fn min_distance_and_max_corners_are_greedy_strongest_first() {
    let w = 40;
    let idx = |x: usize, y: usize| y * w + x;
    let candidates = [
        (5.0, idx(10, 10)),
        (4.0, idx(13, 10)),
        (3.0, idx(20, 10)),
        (2.0, idx(20, 14)),
        (1.0, idx(30, 30)),
    ];
    let kept = enforce_min_distance(&candidates, w, 40, 5.0, usize::MAX);
    assert_eq!(kept, vec![(5.0, idx(10, 10)), (3.0, idx(20, 10)), (1.0, idx(30, 30))]);
    assert_eq!(enforce_min_distance(&candidates, w, 40, 5.0, 2).len(), 2);
    assert_eq!(enforce_min_distance(&candidates, w, 40, 0.0, usize::MAX).len(), 5);
    // On the checkerboard (12 px pitch) a 20 px minimum distance keeps corners 20 px apart.
    let (img, _) = checkerboard(72, 12.0, 35.3, 36.1, 0.2, 0.0, 72.0);
    let o = options(|o| {
        o.min_distance_px = 20.0;
        o.subpixel = SubPixel::None;
    });
    let sparse = detect_keypoints(&img, &o);
    assert!(sparse.len() >= 4);
    for (i, a) in sparse.iter().enumerate() {
        for b in &sparse[i + 1..] {
            assert!(
                (a.position_px.x - b.position_px.x).hypot(a.position_px.y - b.position_px.y) >= 20.0,
                "{a:?} {b:?}"
            );
        }
    }
    let top3 = detect_keypoints(
        &img,
        &HarrisOptions {
            max_corners: Some(3),
            ..o
        },
    );
    assert_eq!(
        top3.iter().map(|c| c.response).collect::<Vec<_>>(),
        sparse[..3].iter().map(|c| c.response).collect::<Vec<_>>()
    );
}

#[test]
fn quadratic_fit_recovers_a_sampled_quadratic_peak() {
    // An exact quadratic is fitted exactly (least squares on 9 samples of a 6-parameter
    // model with zero residual): the peak at (10.3, 7.8) to rounding.
    let q = GrayImage::from_fn(20, 16, |x, y| {
        let (dx, dy) = (x as f32 - 10.3, y as f32 - 7.8);
        5.0 - dx * dx - 2.0 * dy * dy - 0.5 * dx * dy
    });
    let Vec2 { x, y } = refine_quadratic(&q, 10, 8);
    assert!((x - 10.3).abs() < 1e-4 && (y - 7.8).abs() < 1e-4, "({x}, {y})");
    // No maximum (a saddle) or the border: the integer position.
    let saddle = GrayImage::from_fn(5, 5, |x, y| (x as f32 - 2.0).powi(2) - (y as f32 - 2.0).powi(2));
    assert_eq!(refine_quadratic(&saddle, 2, 2), Vec2::new(2.0, 2.0));
    assert_eq!(refine_quadratic(&q, 0, 8), Vec2::new(0.0, 8.0));
}

#[test]
fn odd_inputs_give_no_corners_and_no_panics() {
    let o = HarrisOptions::default();
    for (w, h) in [(0, 0), (0, 5), (1, 1), (2, 2), (3, 3)] {
        assert!(detect_keypoints(&GrayImage::new(w, h), &o).is_empty(), "{w} x {h}");
        assert_eq!(corner_response(&GrayImage::new(w, h), &o).data.len(), w * h);
        assert_eq!(eigenvalue_maps(&GrayImage::new(w, h), &o).0.data.len(), w * h);
    }
    // A flat image has exactly zero gradient: no corners, with any border.
    for border in [Border::Reflect101, Border::Constant(0.6), Border::Wrap] {
        assert!(detect_keypoints(&GrayImage::from_fn(30, 20, |_, _| 0.6), &HarrisOptions { border, ..o }).is_empty());
    }
    let (inside, _) = rotated_square(20.0, 20.0, 16.0, 0.2);
    let mut img = render(40, 40, 4, 0.2, 0.8, inside);
    img.set(20, 20, f32::NAN);
    let corners = detect_keypoints(&img, &o);
    assert!(
        corners
            .iter()
            .all(|c| c.position_px.x.is_finite() && c.position_px.y.is_finite())
    );
    for bad in [
        HarrisOptions {
            quality_level: f32::NAN,
            ..o
        },
        HarrisOptions {
            sigma_window_px: f32::NAN,
            sigma_derivative_px: f32::INFINITY,
            ..o
        },
        HarrisOptions {
            max_corners: Some(0),
            ..o
        },
    ] {
        let _ = detect_keypoints(&img, &bad);
    }
    assert!(
        detect_keypoints(
            &img,
            &HarrisOptions {
                max_corners: Some(0),
                ..o
            }
        )
        .is_empty()
    );
}
