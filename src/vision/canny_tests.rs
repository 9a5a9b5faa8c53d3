//! Tests of [`super`] (Canny), kept in their own file; [`render`] and [`normal_samples`] are
//! shared with the other detectors' tests.

use super::*;

/// Renders `inside` with `ss x ss` samples per pixel (anti-aliased coverage), grey `bg`
/// outside and `fg` inside.
pub(crate) fn render(w: usize, h: usize, ss: usize, bg: f32, fg: f32, inside: impl Fn(f32, f32) -> bool) -> GrayImage {
    GrayImage::from_fn(w, h, |x, y| {
        let mut hits = 0;
        for j in 0..ss {
            for i in 0..ss {
                let sx = x as f32 - 0.5 + (i as f32 + 0.5) / ss as f32;
                let sy = y as f32 - 0.5 + (j as f32 + 0.5) / ss as f32;
                hits += inside(sx, sy) as usize;
            }
        }
        bg + (fg - bg) * hits as f32 / (ss * ss) as f32
    })
}

/// Deterministic standard normal samples (xorshift64* and Box-Muller).
pub(crate) fn normal_samples(n: usize, mut seed: u64) -> Vec<f32> {
    let mut uniform = move || {
        seed ^= seed >> 12;
        seed ^= seed << 25;
        seed ^= seed >> 27;
        ((seed.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    };
    (0..n)
        .map(|_| ((-2.0 * uniform().ln()).sqrt() * (2.0 * std::f64::consts::PI * uniform()).cos()) as f32)
        .collect()
}

fn edge_pixels(edges: &GrayImage) -> Vec<(f32, f32)> {
    (0..edges.height)
        .flat_map(|y| (0..edges.width).map(move |x| (x, y)))
        .filter(|&(x, y)| edges.get(x, y) != 0.0)
        .map(|(x, y)| (x as f32, y as f32))
        .collect()
}

fn has_2x2_block(edges: &GrayImage) -> Option<(usize, usize)> {
    for y in 0..edges.height.saturating_sub(1) {
        for x in 0..edges.width.saturating_sub(1) {
            let e = |dx, dy| edges.get(x + dx, y + dy) != 0.0;
            if e(0, 0) && e(1, 0) && e(0, 1) && e(1, 1) {
                return Some((x, y));
            }
        }
    }
    None
}

fn segment_distance((px, py): (f32, f32), (ax, ay): (f32, f32), (bx, by): (f32, f32)) -> f32 {
    let (dx, dy) = (bx - ax, by - ay);
    let t = (((px - ax) * dx + (py - ay) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
    (px - ax - t * dx).hypot(py - ay - t * dy)
}

#[test]
fn gradient_is_exact_on_ramps_and_zero_on_constants() {
    // A ramp of slopes (0.01, -0.02) grey/px: exact by the kernel normalisation, up to f32
    // rounding (1e-6 on values near 1). The border breaks the ramp, so look inside.
    let ramp = GrayImage::from_fn(40, 30, |x, y| 0.5 + 0.01 * x as f32 - 0.02 * y as f32 + 0.3);
    for sigma in [0.0, 0.7, 1.0, 2.5] {
        let (gx, gy) = gaussian_gradient(&ramp, sigma, Border::Reflect101);
        for (x, y) in [(15, 12), (20, 15), (24, 18)] {
            assert!((gx.get(x, y) - 0.01).abs() < 1e-6, "sigma {sigma}: gx {}", gx.get(x, y));
            assert!((gy.get(x, y) + 0.02).abs() < 1e-6, "sigma {sigma}: gy {}", gy.get(x, y));
        }
    }
    // Constant: exactly zero everywhere (antisymmetric differences of equal values), any border.
    let flat = GrayImage::from_fn(17, 9, |_, _| 0.37);
    for border in [Border::Reflect101, Border::Replicate, Border::Constant(0.37)] {
        let (gx, gy) = gaussian_gradient(&flat, 1.3, border);
        assert!(gx.data.iter().chain(&gy.data).all(|&v| v == 0.0), "{border:?}");
    }
}

#[test]
fn step_edge_peak_is_the_gaussian_derivative_peak_not_sobel_gain() {
    // A vertical step of height 0.5 between pixels 20 and 21 (and one on pixel 20's centre,
    // anti-aliased to 0.5 coverage there). The continuous peak is h / (sqrt(2 pi) sigma);
    // sampling on pixels lowers it by at most ~9 % at sigma 1 (hand sum: 0.365 vs 0.399)
    // and ~2 % at sigma 2, so 10 % and 3 %.
    for (sigma, tolerance) in [(1.0, 0.10), (2.0, 0.03)] {
        for edge_x in [20.5f32, 20.0] {
            let img = render(41, 9, 16, 0.2, 0.7, |x, _| x > edge_x);
            let (gx, gy) = gaussian_gradient(&img, sigma, Border::Reflect101);
            let peak = (0..41).map(|x| gx.get(x, 4)).fold(0.0, f32::max);
            let expected = step_edge_peak(0.5, sigma);
            assert!(
                peak <= expected * 1.001 && peak >= expected * (1.0 - tolerance),
                "sigma {sigma}: {peak} vs {expected}"
            );
            assert!(gy.data.iter().all(|v| v.abs() < 1e-6));
        }
    }
}

#[test]
fn disc_and_square_edges_lie_within_a_pixel_of_the_boundary_one_pixel_thick() {
    let options = CannyOptions::default();
    // Disc: radius 17.3 about (32.4, 31.7), contrast 0.6.
    let (cx, cy, r) = (32.4f32, 31.7f32, 17.3f32);
    let disc = render(64, 64, 8, 0.2, 0.8, |x, y| (x - cx).hypot(y - cy) < r);
    // Square: [12.3, 47.6] x [10.8, 50.2], contrast 0.5.
    let (x0, x1, y0, y1) = (12.3f32, 47.6f32, 10.8f32, 50.2f32);
    let square = render(64, 64, 8, 0.7, 0.2, |x, y| x > x0 && x < x1 && y > y0 && y < y1);
    let corners = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)];
    let square_distance = |p: (f32, f32)| {
        (0..4)
            .map(|i| segment_distance(p, corners[i], corners[(i + 1) % 4]))
            .fold(f32::INFINITY, f32::min)
    };
    let disc_distance = |(x, y): (f32, f32)| ((x - cx).hypot(y - cy) - r).abs();
    let mut disc_boundary: Vec<(f32, f32)> = Vec::new();
    for i in 0..720 {
        let a = i as f32 * std::f32::consts::PI / 360.0;
        disc_boundary.push((cx + r * a.cos(), cy + r * a.sin()));
    }
    let mut square_boundary = Vec::new();
    for i in 0..4 {
        let ((ax, ay), (bx, by)) = (corners[i], corners[(i + 1) % 4]);
        for t in 0..200 {
            let t = t as f32 / 200.0;
            square_boundary.push((ax + t * (bx - ax), ay + t * (by - ay)));
        }
    }
    let check = |img: &GrayImage, distance: &dyn Fn((f32, f32)) -> f32, boundary: &[(f32, f32)]| {
        let edges = canny(img, &options);
        let pixels = edge_pixels(&edges);
        // Precision: NMS keeps the pixel nearest the blurred step's peak, within half a pixel
        // of the boundary along the normal (0.71 px diagonally); the brief's bound is 1 px.
        let worst = pixels.iter().map(|&p| distance(p)).fold(0.0, f32::max);
        assert!(worst <= 1.0, "edge pixel {worst} px from the boundary");
        // Recall: every boundary point has an edge pixel within 1 px (a thin 8-connected
        // curve leaves at most ~0.71 px to the nearest centre), corners included.
        for &b in boundary {
            let nearest = pixels
                .iter()
                .map(|&(x, y)| (x - b.0).hypot(y - b.1))
                .fold(f32::INFINITY, f32::min);
            assert!(nearest <= 1.0, "boundary point {b:?}: nearest edge pixel {nearest} px");
        }
        assert_eq!(has_2x2_block(&edges), None, "edge not one pixel thick");
    };
    check(&disc, &disc_distance, &disc_boundary);
    check(&square, &square_distance, &square_boundary);
    // Along the square's straight sides (2 px or more from a corner, where the blur rounds
    // it) the kept pixel is the one nearest the boundary: within half a pixel.
    let pixels = edge_pixels(&canny(&square, &options));
    let straight: Vec<_> = pixels
        .iter()
        .filter(|&&(x, y)| corners.iter().all(|c| (x - c.0).hypot(y - c.1) >= 2.0))
        .collect();
    assert!(straight.len() > 120, "{} pixels on the sides", straight.len());
    for &&p in &straight {
        assert!(
            square_distance(p) <= 0.5 + 1e-4,
            "{p:?} is {} px off",
            square_distance(p)
        );
    }
}

#[test]
fn hysteresis_keeps_weak_edges_joined_to_strong_ones_and_drops_isolated_ones() {
    // Background 0.2. Bar A (x in 20.5..40.5, full height) has contrast c(y): 0.7 for
    // y < 20 (strong), falling linearly to 0.2 at y = 40 and 0.2 below (weak: peak ~0.075,
    // between the default 0.05 and 0.1); its sides are single unbroken lines, so the weak
    // lower parts connect to the strong upper parts. Bar B (x in 60.5..80.5) has contrast
    // 0.2 everywhere: weak and isolated. (A T-junction would not do: NMS breaks edges at
    // junctions, a known Canny trait.) The vertical contrast ramp in A, 0.025 grey/px, is
    // below the low threshold.
    let contrast = |y: f32| 0.7 - 0.5 * ((y - 20.0) / 20.0).clamp(0.0, 1.0);
    let img = GrayImage::from_fn(100, 64, |x, y| {
        let cover = |a: f32, b: f32| (x as f32 + 0.5 - a).clamp(0.0, 1.0) - (x as f32 + 0.5 - b).clamp(0.0, 1.0);
        0.2 + contrast(y as f32) * cover(20.5, 40.5) + 0.2 * cover(60.5, 80.5)
    });
    let options = CannyOptions::default();
    let soft = canny_soft(&img, &options);
    let edges = canny(&img, &options);
    for (columns, kept) in [(19..23, true), (39..43, true), (59..63, false), (79..83, false)] {
        for y in 42..62 {
            // The weak magnitudes really lie between the thresholds: only connectivity decides.
            let best = columns.clone().map(|x| soft.get(x, y)).fold(0.0, f32::max);
            assert!(
                best > options.low_threshold && best < options.high_threshold,
                "row {y}: weak peak {best}"
            );
            let any = columns.clone().any(|x| edges.get(x, y) != 0.0);
            assert_eq!(any, kept, "row {y}, columns {columns:?}");
        }
    }
    // Strong parts kept; nothing at all survives around B.
    assert!((1..20).all(|y| (19..23).any(|x| edges.get(x, y) != 0.0)));
    assert!((50..92).all(|x| (0..64).all(|y| edges.get(x, y) == 0.0)));
}

#[test]
fn hysteresis_traces_eight_connected_chains_by_hand() {
    // A diagonal chain of weak pixels touching one strong pixel, a weak chain touching
    // nothing, and a weak pixel only 4-adjacent to a zero gap.
    #[rustfmt::skip]
    let soft = GrayImage::from_vec(6, 4, vec![
        0.9, 0.0, 0.0, 0.0, 0.3, 0.3,
        0.0, 0.3, 0.0, 0.0, 0.0, 0.0,
        0.0, 0.0, 0.3, 0.1, 0.0, 0.0,
        0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
    ]);
    let edges = hysteresis(&soft, 0.2, 0.5);
    #[rustfmt::skip]
    let expected = vec![
        1.0, 0.0, 0.0, 0.0, 0.0, 0.0,
        0.0, 1.0, 0.0, 0.0, 0.0, 0.0,
        0.0, 0.0, 1.0, 0.0, 0.0, 0.0,
        0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
    ];
    assert_eq!(edges.data, expected);
    // Swapped thresholds mean the same; a low threshold of 0 does not make zeros edges.
    assert_eq!(hysteresis(&soft, 0.5, 0.2).data, expected);
    assert_eq!(hysteresis(&soft, 0.0, 0.5).data[3 * 6..].iter().sum::<f32>(), 0.0);
}

#[test]
fn canny_is_hysteresis_of_the_soft_map_exactly() {
    // canny() skips the suppression test below the low threshold; the result must be
    // the hysteresis of the full soft map, pixel for pixel, on a noisy disc.
    let noise = normal_samples(80 * 70, 7);
    let img = GrayImage::from_fn(80, 70, |x, y| {
        let d = ((x as f32 - 41.3).powi(2) + (y as f32 - 33.8).powi(2)).sqrt();
        0.3 + 0.4 * (20.5 - d).clamp(0.0, 1.0) + 0.03 * noise[y * 80 + x]
    });
    for (low, high) in [(0.05, 0.1), (0.02, 0.06), (0.1, 0.05)] {
        let options = CannyOptions {
            low_threshold: low,
            high_threshold: high,
            ..Default::default()
        };
        let reference = hysteresis(&canny_soft(&img, &options), low, high);
        assert_eq!(canny(&img, &options).data, reference.data, "thresholds {low}, {high}");
    }
}

#[test]
fn noise_makes_no_false_edges_far_from_a_step() {
    // Step 0.25 -> 0.75 at x = 40.3 on 96 x 96, Gaussian noise sigma 0.02. After the
    // sigma-1 derivative of Gaussian each noise gradient component has std
    // 0.02 * sqrt(sum G^2 * sum D^2) ~ 0.004, so the largest of 9216 noise magnitudes is
    // ~0.017, far below the high threshold 0.1; the step peaks at ~0.19.
    let noise = normal_samples(96 * 96, 0x5eed);
    let img = GrayImage::from_fn(96, 96, |x, y| {
        let coverage = (x as f32 + 0.5 - 40.3).clamp(0.0, 1.0);
        0.25 + 0.5 * coverage + 0.02 * noise[y * 96 + x]
    });
    let edges = canny(&img, &CannyOptions::default());
    let pixels = edge_pixels(&edges);
    let far = pixels.iter().filter(|p| (p.0 - 40.3).abs() > 2.0).count();
    assert_eq!(far, 0, "false edges more than 2 px from the step");
    // And the step itself is found on (nearly) every interior row, within 1 px.
    let rows = (1..95).filter(|&y| (39..=41).any(|x| edges.get(x, y) != 0.0)).count();
    assert!(rows >= 92, "step found on {rows} of 94 rows");
}

#[test]
fn slanted_straight_edges_are_continuous_and_thin() {
    // Steps along y = 20 + x tan(a). Interpolated NMS samples the magnitude a max-norm step
    // (up to 1.41 px) away along the gradient, while two pixels of one column lie only
    // cos(a) apart along it, so from about 20 degrees some columns keep both (a 4-connected
    // staircase, as OpenCV's and scikit-image's Canny give); never a 2x2 block, never a gap,
    // and every pixel within half a pixel diagonal (0.71 px) of the line.
    for (degrees, max_per_column) in [(10.0f32, 1), (20.0, 2), (30.0, 2), (45.0, 2)] {
        let (t, c) = (degrees.to_radians().tan(), degrees.to_radians().cos());
        let img = render(80, 70, 8, 0.2, 0.8, |x, y| y > 20.0 + x * t);
        let edges = canny(&img, &CannyOptions::default());
        let mut previous: Option<Vec<usize>> = None;
        for x in 2..46 {
            let rows: Vec<usize> = (0..70).filter(|&y| edges.get(x, y) != 0.0).collect();
            assert!(
                (1..=max_per_column).contains(&rows.len()),
                "{degrees} deg, column {x}: rows {rows:?}"
            );
            for &y in &rows {
                let off = (y as f32 - 20.0 - x as f32 * t) * c;
                assert!(
                    off.abs() <= 0.5f32.sqrt() + 1e-4,
                    "{degrees} deg: ({x}, {y}) {off} px off"
                );
            }
            if let Some(p) = &previous {
                // 8-connected to the previous column.
                assert!(
                    rows.iter().any(|&y| p.iter().any(|&q| y.abs_diff(q) <= 1)),
                    "{degrees} deg: gap at {x}"
                );
            }
            previous = Some(rows);
        }
        assert_eq!(has_2x2_block(&edges), None, "{degrees} deg");
    }
}

#[test]
fn quantile_thresholds_equal_the_absolute_thresholds_they_select() {
    let img = render(48, 40, 4, 0.3, 0.7, |x, y| (x - 22.0).hypot(y - 19.5) < 11.0);
    let quantiles = CannyOptions {
        low_threshold: 0.8,
        high_threshold: 0.95,
        use_quantiles: true,
        ..Default::default()
    };
    let (gx, gy) = gaussian_gradient(&img, 1.0, Border::Reflect101);
    let mut m: Vec<f32> = gx.data.iter().zip(&gy.data).map(|(a, b)| a.hypot(*b)).collect();
    m.sort_by(f32::total_cmp);
    let at = |q: f32| m[(q * (m.len() - 1) as f32).round() as usize];
    let absolute = CannyOptions {
        low_threshold: at(0.8),
        high_threshold: at(0.95),
        ..Default::default()
    };
    let (a, b) = (canny(&img, &quantiles), canny(&img, &absolute));
    assert_eq!(a, b);
    assert!(a.data.iter().sum::<f32>() > 50.0, "the circle is found");
}

#[test]
fn odd_inputs_give_empty_or_edgeless_results() {
    let options = CannyOptions::default();
    assert_eq!(canny(&GrayImage::new(0, 0), &options).data.len(), 0);
    assert_eq!(canny_soft(&GrayImage::new(0, 7), &options).data.len(), 0);
    assert_eq!(canny(&GrayImage::new(1, 1), &options).data, vec![0.0]);
    assert_eq!(canny(&GrayImage::new(2, 5), &options).data, vec![0.0; 10]);
    let mut nan = render(20, 20, 2, 0.2, 0.8, |x, _| x > 10.0);
    nan.set(10, 10, f32::NAN);
    let edges = canny(&nan, &options);
    assert!(edges.data.iter().all(|&v| v == 0.0 || v == 1.0));
    for sigma in [f32::NAN, f32::INFINITY, -1.0, 1e9] {
        let edges = canny(
            &nan,
            &CannyOptions {
                sigma_px: sigma,
                ..options
            },
        );
        assert_eq!(edges.data.len(), 400, "sigma {sigma}");
    }
    let nan_thresholds = CannyOptions {
        low_threshold: f32::NAN,
        high_threshold: f32::NAN,
        ..options
    };
    assert!(canny(&nan, &nan_thresholds).data.iter().all(|&v| v == 0.0));
    let q = CannyOptions {
        use_quantiles: true,
        low_threshold: f32::NAN,
        ..options
    };
    assert_eq!(canny(&nan, &q).data.len(), 400);
}
