//! Tests of [`super`] (RANSAC and its models), kept in their own file.

use super::*;

/// The test line: normal angle 0.3 rad, 100 px from the origin, through a 640x480 frame.
fn truth_line() -> Line {
    Line::from_normal_angle(0.3, 100.0)
}

/// 200 inliers on `truth_line` (uniform along it across the frame, Gaussian perpendicular
/// noise `sigma`) then 200 uniform outliers in the frame: 50 % outliers.
fn line_data(seed: u64, sigma: f64) -> Vec<DVec2> {
    let l = truth_line();
    let mut rng = RandomStream::seeded(seed);
    let foot = (l.a * l.d, l.b * l.d);
    let dir = (-l.b, l.a);
    let mut pts = Vec::new();
    while pts.len() < 200 {
        let s = 600.0 * rng.next_f64() - 300.0;
        let e = sigma * rng.normal();
        let p = (foot.0 + s * dir.0 + e * l.a, foot.1 + s * dir.1 + e * l.b);
        if (0.0..640.0).contains(&p.0) && (0.0..480.0).contains(&p.1) {
            pts.push(DVec2::from(p));
        }
    }
    for _ in 0..200 {
        pts.push(DVec2::new(640.0 * rng.next_f64(), 480.0 * rng.next_f64()));
    }
    pts
}

/// Angle between the lines' normals modulo pi (deg) and the offset between them measured
/// as the distance of the truth's point nearest the frame centre from the estimate (px).
fn line_error(est: &Line, truth: &Line) -> (f64, f64) {
    let mut dt = (est.normal_angle_rad() - truth.normal_angle_rad()).rem_euclid(std::f64::consts::PI);
    dt = dt.min(std::f64::consts::PI - dt);
    let c = DVec2::new(320.0, 240.0);
    let s = truth.signed_distance(c);
    let on_truth = DVec2::new(c.x - s * truth.a, c.y - s * truth.b);
    (dt.to_degrees(), est.distance(on_truth))
}

#[test]
fn required_iterations_is_the_notes_formula() {
    // log(0.01) / log(1 - 0.5^2) = 16.008 -> 17.
    assert_eq!(required_iterations(0.5, 2, 0.99), 17);
    // e = 0.2, s = 2: log(0.01) / log(0.36) = 4.51 -> 5; e = 0.4, s = 4: 33.2 -> 34.
    assert_eq!(required_iterations(0.2, 2, 0.99), 5);
    assert_eq!(required_iterations(0.4, 4, 0.99), 34);
    assert_eq!(required_iterations(0.0, 4, 0.99), 1);
    assert_eq!(required_iterations(1.0, 4, 0.99), usize::MAX);
    assert_eq!(required_iterations(f64::NAN, 4, 0.99), usize::MAX);
}

#[test]
fn line_with_half_outliers_is_recovered() {
    // Inlier noise sigma = 0.3 px, threshold 3 sigma = 0.9 px (P(|n| < 3 sigma) = 0.997:
    // expected recall 0.997). Outliers inside the 1.8 px band: ~ 1.8 * 700 px / (640 *
    // 480) of 200 = 0.8, so precision ~ 0.996. The TLS refit on ~200 inliers spread over
    // ~600 px has angle SD sigma / (sqrt(200) * 173 px) = 1.2e-4 rad = 0.007 deg and offset
    // SD sigma / sqrt(200) = 0.02 px, so the 0.5 deg / 0.5 px bounds are loose by design;
    // the tighter 0.05 deg / 0.1 px checks are ~7 SD.
    let data = line_data(1, 0.3);
    let opts = RansacOptions {
        threshold: 0.9,
        seed: 5,
        ..Default::default()
    };
    let r = ransac::<Line>(&data, &opts).unwrap();
    let (dtheta_deg, offset_px) = line_error(&r.model, &truth_line());
    assert!(dtheta_deg < 0.5 && offset_px < 0.5, "{dtheta_deg} deg, {offset_px} px");
    assert!(dtheta_deg < 0.05 && offset_px < 0.1, "{dtheta_deg} deg, {offset_px} px");
    let true_positive = r.inliers[..200].iter().filter(|&&b| b).count() as f64;
    let precision = true_positive / r.inlier_count as f64;
    let recall = true_positive / 200.0;
    assert!(
        precision >= 0.95 && recall >= 0.95,
        "precision {precision}, recall {recall}"
    );
    // Adaptive stopping: with ~50 % inliers found, N falls to ~17 (e = 0.5, s = 2); at
    // least 45 % found (e <= 0.55) means N <= 21.
    eprintln!(
        "line: {dtheta_deg:.4} deg, {offset_px:.4} px, P {precision:.3} R {recall:.3}, iterations {} N {}",
        r.iterations, r.required_iterations
    );
    assert!(r.required_iterations <= required_iterations(0.55, 2, 0.99), "{r:?}");
    assert!(
        r.iterations >= r.required_iterations && r.iterations < 100,
        "{}",
        r.iterations
    );
}

#[test]
fn line_success_rate_over_seeds_is_at_least_the_confidence() {
    // With N adapted to the best inlier ratio (a lower bound on the true 0.5 once a good
    // sample is seen), each run finds an outlier-free sample with probability >= p = 0.99.
    // Over 100 independent seeds the failures are then Binomial(100, <= 0.01):
    // P(failures >= 5) = 0.0034, so we assert at most 4 failures (>= 96 successes).
    let mut failures = 0;
    for seed in 0..100 {
        let data = line_data(1000 + seed, 0.3);
        let opts = RansacOptions {
            threshold: 0.9,
            seed,
            ..Default::default()
        };
        let ok = ransac::<Line>(&data, &opts).is_some_and(|r| {
            let (dt, off) = line_error(&r.model, &truth_line());
            dt < 0.5 && off < 0.5
        });
        failures += usize::from(!ok);
    }
    eprintln!("line failures {failures} / 100");
    assert!(failures <= 4, "{failures} failures in 100");
}

/// 100 matches under `truth_homography`, the first 60 with Gaussian noise sigma on the
/// destination, the last 40 with random destinations (40 % outliers).
fn homography_data(seed: u64, sigma: f64) -> Vec<PointMatch> {
    let h = truth_homography();
    let mut rng = RandomStream::seeded(seed);
    (0..100)
        .map(|i| {
            let src = DVec2::new(640.0 * rng.next_f64(), 480.0 * rng.next_f64());
            let dst = if i < 60 {
                let DVec2 { x: u, y: v } = h.apply_guarded(src).unwrap();
                DVec2::new(u + sigma * rng.normal(), v + sigma * rng.normal())
            } else {
                DVec2::new(700.0 * rng.next_f64() - 30.0, 540.0 * rng.next_f64() - 30.0)
            };
            PointMatch { src, dst }
        })
        .collect()
}

fn truth_homography() -> Homography {
    Homography([[0.95, -0.1, 30.0], [0.07, 1.02, -15.0], [1.5e-4, -1.0e-4, 1.0]])
}

fn mean_corner_error(h: &Homography) -> f64 {
    let t = truth_homography();
    let corners = [(0.0, 0.0), (639.0, 0.0), (639.0, 479.0), (0.0, 479.0)].map(DVec2::from);
    corners
        .iter()
        .map(|&c| {
            let (a, b) = (h.apply_guarded(c).unwrap(), t.apply_guarded(c).unwrap());
            (a.x - b.x).hypot(a.y - b.y)
        })
        .sum::<f64>()
        / 4.0
}

#[test]
fn homography_with_forty_percent_outliers_is_recovered() {
    // sigma = 0.5 px, threshold 3 sigma (2D: P(r < 3 sigma) = 1 - exp(-4.5) = 0.989). The
    // refit on ~60 inliers has RMS error sigma sqrt(8 / 120) = 0.13 px at the data and a
    // little more at the corners (extrapolation from the point spread): 0.5 px is ~3x.
    let data = homography_data(2, 0.5);
    let opts = RansacOptions {
        threshold: 1.5,
        seed: 9,
        ..Default::default()
    };
    let r = ransac::<Homography>(&data, &opts).unwrap();
    let err = mean_corner_error(&r.model);
    assert!(err < 0.5, "mean corner error {err} px");
    let tp = r.inliers[..60].iter().filter(|&&b| b).count();
    eprintln!(
        "homography: corner error {err:.4} px, tp {tp}, inliers {}, iterations {} N {}",
        r.inlier_count, r.iterations, r.required_iterations
    );
    assert!(
        tp >= 57 && r.inlier_count - tp <= 3,
        "{tp} of 60, {} total",
        r.inlier_count
    );
    // Noisy 4-point samples extrapolate, so the best sample undercounts the 60 inliers; at
    // least half found bounds N by 72.
    assert!(r.required_iterations <= required_iterations(0.5, 4, 0.99));
    // Affine on the same data cannot explain the perspective part but is found by the same
    // machinery with a looser threshold; the near-degenerate sample check rejects
    // collinear samples.
    let collinear_sample = [
        PointMatch {
            src: DVec2::new(0.0, 0.0),
            dst: DVec2::new(0.0, 0.0),
        },
        PointMatch {
            src: DVec2::new(1.0, 1.0),
            dst: DVec2::new(1.0, 1.0),
        },
        PointMatch {
            src: DVec2::new(2.0, 2.0),
            dst: DVec2::new(2.0, 2.0),
        },
        PointMatch {
            src: DVec2::new(5.0, 0.0),
            dst: DVec2::new(5.0, 0.0),
        },
    ];
    assert_eq!(Homography::fit_minimal(&collinear_sample, &[0, 1, 2, 3]), None);
}

#[test]
fn homography_success_rate_over_seeds_is_at_least_the_confidence() {
    // As for the line: >= 96 successes of 100 (P = 0.9966 if each succeeds w.p. 0.99).
    let mut failures = 0;
    for seed in 0..100 {
        let data = homography_data(500 + seed, 0.5);
        let opts = RansacOptions {
            threshold: 1.5,
            seed,
            ..Default::default()
        };
        let ok = ransac::<Homography>(&data, &opts).is_some_and(|r| mean_corner_error(&r.model) < 1.0);
        failures += usize::from(!ok);
    }
    eprintln!("homography failures {failures} / 100");
    assert!(failures <= 4, "{failures} failures in 100");
}

#[test]
fn affine_ransac_recovers_an_affine_map() {
    let truth = Affine2([[1.1, -0.2, 15.0], [0.15, 0.95, -8.0]]);
    let mut rng = RandomStream::seeded(4);
    let data: Vec<PointMatch> = (0..80)
        .map(|i| {
            let src = DVec2::new(640.0 * rng.next_f64(), 480.0 * rng.next_f64());
            let DVec2 { x: u, y: v } = truth.apply(src);
            let dst = if i < 50 {
                DVec2::new(u + 0.3 * rng.normal(), v + 0.3 * rng.normal())
            } else {
                DVec2::new(640.0 * rng.next_f64(), 480.0 * rng.next_f64())
            };
            PointMatch { src, dst }
        })
        .collect();
    let r = ransac::<Affine2>(
        &data,
        &RansacOptions {
            threshold: 1.0,
            ..Default::default()
        },
    )
    .unwrap();
    let DVec2 { x: u, y: v } = r.model.apply(DVec2::new(320.0, 240.0));
    let DVec2 { x: tu, y: tv } = truth.apply(DVec2::new(320.0, 240.0));
    assert!((u - tu).hypot(v - tv) < 0.3, "{:?}", r.model);
    assert!(r.inliers[..50].iter().filter(|&&b| b).count() >= 48);
}

#[test]
fn odd_input_gives_none() {
    let opts = RansacOptions::default();
    assert!(ransac::<Line>(&[], &opts).is_none());
    assert!(ransac::<Line>(&[DVec2::ONE], &opts).is_none());
    // All points identical: every sample is degenerate.
    assert!(ransac::<Line>(&[DVec2::ONE; 10], &opts).is_none());
    assert!(ransac::<Line>(&[DVec2::new(f64::NAN, 1.0); 10], &opts).is_none());
    let bad = RansacOptions {
        threshold: f64::NAN,
        ..Default::default()
    };
    assert!(ransac::<Line>(&[DVec2::ZERO, DVec2::ONE], &bad).is_none());
}

#[test]
fn seeded_stream_is_deterministic_and_roughly_uniform_and_normal() {
    let mut a = RandomStream::seeded(42);
    let mut b = RandomStream::seeded(42);
    assert_eq!(a.next_u64(), b.next_u64());
    // Mean of 1e5 uniforms: SD 0.29 / 316 = 9e-4; normal variance SD sqrt(2 / 1e5) = 0.0045.
    let n = 100_000;
    let mean = (0..n).map(|_| a.next_f64()).sum::<f64>() / n as f64;
    let var = (0..n).map(|_| a.normal().powi(2)).sum::<f64>() / n as f64;
    assert!((mean - 0.5).abs() < 0.005 && (var - 1.0).abs() < 0.025, "{mean} {var}");
    assert!((0..1000).all(|_| a.below(7) < 7));
}
