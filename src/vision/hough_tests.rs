//! Tests of [`super`] (the line Hough transform), kept in their own file.

use super::*;
use crate::random::RandomStream;

/// Anti-aliased line of width 1 px: each pixel's coverage of the band
/// `|x cos t + y sin t - rho| < 0.5`, 8x8 supersampled over the pixel's square.
pub(super) fn draw_line(img: &mut GrayImage, rho: f32, theta: f32) {
    let (c, s) = (theta.cos(), theta.sin());
    for y in 0..img.height {
        for x in 0..img.width {
            let mut hits = 0;
            for sy in 0..8 {
                for sx in 0..8 {
                    let px = x as f32 - 0.5 + (sx as f32 + 0.5) / 8.0;
                    let py = y as f32 - 0.5 + (sy as f32 + 0.5) / 8.0;
                    hits += usize::from((px * c + py * s - rho).abs() < 0.5);
                }
            }
            let v = img.get(x, y).max(hits as f32 / 64.0);
            img.set(x, y, v);
        }
    }
}

pub(super) fn binary(img: &GrayImage) -> GrayImage {
    img.map(|v| if v >= 0.5 { 1.0 } else { 0.0 })
}

/// (angle error deg, rho error px) between `(theta, rho)` pairs, equal modulo
/// `(theta + pi, -rho)`.
pub(super) fn error(line: &HoughLine, rho: f32, theta: f32) -> (f32, f32) {
    let (mut t, mut r) = (line.theta_rad, line.rho_px);
    if t - theta > PI / 2.0 {
        (t, r) = (t - PI, -r);
    } else if theta - t > PI / 2.0 {
        (t, r) = (t + PI, -r);
    }
    ((t - theta).abs().to_degrees(), (r - rho).abs())
}

pub(super) const CASES: [(f32, f32); 8] = [
    (37.3, 0.0),
    (60.0, PI / 2.0),
    (80.2, 30.0 * PI / 180.0),
    (-45.7, 120.0 * PI / 180.0),
    (-100.4, 175.0 * PI / 180.0),
    (120.6, 2.0 * PI / 180.0),
    (95.5, 89.3 * PI / 180.0),
    (110.0, 47.0 * PI / 180.0),
];

#[test]
fn lines_at_known_rho_theta_are_recovered() {
    // Bin quantisation alone bounds the error by half a bin (0.5 px, 0.5 deg), inside the
    // 1 px / 1 deg of the task; the centroid keeps within that half bin here (measured
    // worst 0.32 deg, 0.39 px). The least-squares refinement fits the tagged points: on the
    // anti-aliased (coverage-weighted) image it is sub-pixel (measured 0.007 deg, 0.05 px:
    // 0.05 deg / 0.15 px asserted); on the binarised image the pixel centres quantise the
    // line's position by up to 0.5 px (measured 0.3 px).
    for (rho, theta) in CASES {
        let mut img = GrayImage::new(200, 150);
        draw_line(&mut img, rho, theta);
        for refinement in [PeakRefinement::Centroid, PeakRefinement::LeastSquares] {
            for (edges, weighted) in [(binary(&img), false), (img.clone(), true)] {
                let o = HoughOptions {
                    weight_by_value: weighted,
                    refinement,
                    ..Default::default()
                };
                let lines = hough_lines(&edges, &o);
                assert_eq!(lines.len(), 1, "({rho}, {theta}) weighted {weighted}: {lines:?}");
                let (dt, dr) = error(&lines[0], rho, theta);
                let what = format!("({rho}, {theta}) {refinement:?} weighted {weighted}: {dt} deg, {dr} px");
                assert!(dt < 0.5 && dr < 0.5, "{what}");
                if refinement == PeakRefinement::LeastSquares {
                    assert!(dt < 0.05 && dr < if weighted { 0.15 } else { 0.5 }, "{what}");
                }
                assert!((0.0..PI).contains(&lines[0].theta_rad));
            }
        }
    }
}

#[test]
fn smoothing_and_refinement_options_still_recover_the_line() {
    for smoothing in [
        AccumulatorSmoothing::Box3,
        AccumulatorSmoothing::Gaussian { sigma_bins: 1.0 },
    ] {
        for refinement in [
            PeakRefinement::None,
            PeakRefinement::Centroid,
            PeakRefinement::Parabola,
            PeakRefinement::LeastSquares,
        ] {
            let o = HoughOptions {
                smoothing,
                refinement,
                vote_threshold: 30.0,
                ..Default::default()
            };
            for (rho, theta) in CASES {
                let mut img = GrayImage::new(200, 150);
                draw_line(&mut img, rho, theta);
                let lines = hough_lines(&binary(&img), &o);
                assert_eq!(lines.len(), 1, "{smoothing:?} {refinement:?} ({rho}, {theta})");
                let (dt, dr) = error(&lines[0], rho, theta);
                assert!(dt < 1.0 && dr < 1.0, "{smoothing:?} {refinement:?}: {dt} deg, {dr} px");
            }
        }
    }
}

#[test]
fn smoothing_collects_votes_split_across_bins() {
    // 150 points along theta = 60 deg, rho = 70, jittered uniformly by +-1.5 px across the
    // line: the raw votes split over ~3 rho bins (~50 each, < 80), so with a threshold of
    // 80 only the smoothed accumulator (3x3 sum, ~150 at the peak) finds the line.
    let (rho, theta) = (70.0f32, 60.0f32.to_radians());
    let (c, s) = (theta.cos(), theta.sin());
    let mut rng = RandomStream::seeded(8);
    let mut edges = GrayImage::new(200, 150);
    let mut placed = 0;
    while placed < 150 {
        let t = 300.0 * rng.next_f64() as f32 - 150.0;
        let e = 3.0 * rng.next_f64() as f32 - 1.5;
        let (x, y) = (rho * c - t * s + e * c, rho * s + t * c + e * s);
        let (xi, yi) = (x.round(), y.round());
        if (0.0..200.0).contains(&xi) && (0.0..150.0).contains(&yi) && edges.get(xi as usize, yi as usize) == 0.0 {
            edges.set(xi as usize, yi as usize, 1.0);
            placed += 1;
        }
    }
    let raw = HoughOptions {
        vote_threshold: 80.0,
        ..Default::default()
    };
    assert!(hough_lines(&edges, &raw).is_empty());
    let boxed = HoughOptions {
        smoothing: AccumulatorSmoothing::Box3,
        ..raw.clone()
    };
    let lines = hough_lines(&edges, &boxed);
    assert_eq!(lines.len(), 1, "{lines:?}");
    let (dt, dr) = error(&lines[0], rho, theta);
    assert!(dt < 1.0 && dr < 1.0, "{dt} deg, {dr} px");
    // The 3x3 sum keeps every vote 9 times (theta wraps, no vote near the rho ends).
    let a = hough_accumulator(&edges, None, &raw).unwrap();
    let b = hough_accumulator(&edges, None, &boxed).unwrap();
    let (sa, sb): (f32, f32) = (a.votes.iter().sum(), b.votes.iter().sum());
    assert!((sb - 9.0 * sa).abs() < 1e-3 * sb, "{sa} {sb}");
}

#[test]
fn vote_tags_are_exactly_the_points_on_the_line() {
    let (rho, theta) = (80.2, 30.0 * PI / 180.0);
    let mut img = GrayImage::new(200, 150);
    draw_line(&mut img, rho, theta);
    let mut edges = binary(&img);
    let on_line: Vec<u32> = (0..edges.data.len() as u32)
        .filter(|&i| edges.data[i as usize] > 0.0)
        .collect();
    // Clutter at least 3 px from the line (beyond the 1.5 px tag reach).
    let mut rng = RandomStream::seeded(1);
    let mut added = 0;
    while added < 300 {
        let (x, y) = (rng.below(200), rng.below(150));
        if (x as f32 * theta.cos() + y as f32 * theta.sin() - rho).abs() > 3.0 && edges.get(x, y) == 0.0 {
            edges.set(x, y, 1.0);
            added += 1;
        }
    }
    let lines = hough_lines(&edges, &HoughOptions::default());
    assert_eq!(lines.len(), 1, "{lines:?}");
    assert_eq!(lines[0].points, on_line);
}

#[test]
fn two_parallel_lines_are_both_found() {
    let theta = 30.0 * PI / 180.0;
    let mut img = GrayImage::new(200, 150);
    draw_line(&mut img, 60.0, theta);
    draw_line(&mut img, 100.0, theta);
    let lines = hough_lines(&binary(&img), &HoughOptions::default());
    assert_eq!(lines.len(), 2, "{lines:?}");
    for rho in [60.0, 100.0] {
        let best = lines
            .iter()
            .map(|l| error(l, rho, theta))
            .fold((f32::MAX, f32::MAX), |a, b| if b.1 < a.1 { b } else { a });
        assert!(best.0 < 1.0 && best.1 < 1.0, "rho {rho}: {best:?}");
    }
    // A vertical and a horizontal line together (theta = 0 and pi / 2).
    let mut img = GrayImage::new(200, 150);
    draw_line(&mut img, 50.0, 0.0);
    draw_line(&mut img, 70.0, PI / 2.0);
    let lines = hough_lines(&binary(&img), &HoughOptions::default());
    assert_eq!(lines.len(), 2, "{lines:?}");
    assert!(
        lines
            .iter()
            .any(|l| error(l, 50.0, 0.0).0 < 1.0 && error(l, 50.0, 0.0).1 < 1.0)
    );
    assert!(
        lines
            .iter()
            .any(|l| error(l, 70.0, PI / 2.0).0 < 1.0 && error(l, 70.0, PI / 2.0).1 < 1.0)
    );
}

#[test]
fn noise_points_make_no_peak_above_threshold() {
    // 1000 uniform points in 200x150: at any theta they spread over >= 150 rho bins, so a
    // bin expects <= 1000 / 150 = 6.7 votes (more near the middle of the projected
    // distribution, < 10); P(Poisson(10) >= 50) ~ 1e-18 per cell, times 180 x 501 cells:
    // no peak. With a line added, exactly that line comes back.
    let mut rng = RandomStream::seeded(3);
    let mut edges = GrayImage::new(200, 150);
    for _ in 0..1000 {
        edges.set(rng.below(200), rng.below(150), 1.0);
    }
    let opts = HoughOptions::default();
    assert!(hough_lines(&edges, &opts).is_empty());
    let acc = hough_accumulator(&edges, None, &opts).unwrap();
    let max = acc.votes.iter().copied().fold(0.0, f32::max);
    assert!(max < 25.0, "noise peak {max}");
    let mut img = GrayImage::new(200, 150);
    draw_line(&mut img, -45.7, 120.0 * PI / 180.0);
    let with_line = GrayImage::from_vec(
        200,
        150,
        edges
            .data
            .iter()
            .zip(&binary(&img).data)
            .map(|(a, b)| a.max(*b))
            .collect(),
    );
    let lines = hough_lines(&with_line, &opts);
    assert_eq!(lines.len(), 1, "{lines:?}");
    let (dt, dr) = error(&lines[0], -45.7, 120.0 * PI / 180.0);
    assert!(dt < 1.0 && dr < 1.0);
}

#[test]
fn oriented_voting_uses_the_gradient_direction() {
    let (rho, theta) = (80.2, 30.0 * PI / 180.0);
    let mut img = GrayImage::new(200, 150);
    draw_line(&mut img, rho, theta);
    let edges = binary(&img);
    let n_points = edges.data.iter().filter(|&&v| v > 0.0).count() as f32;
    // Gradient along the normal (either sign): the line is found, and each point cast
    // 2 * 5 + 1 = 11 votes instead of 180.
    let along = GrayImage::from_fn(200, 150, |x, _| if x % 2 == 0 { theta } else { theta - PI });
    let opts = HoughOptions::default();
    let lines = hough_lines_oriented(&edges, &along, &opts);
    assert_eq!(lines.len(), 1, "{lines:?}");
    let (dt, dr) = error(&lines[0], rho, theta);
    assert!(dt < 1.0 && dr < 1.0, "{dt} {dr}");
    let acc = hough_accumulator(&edges, Some(&along), &opts).unwrap();
    assert_eq!(acc.votes.iter().sum::<f32>(), 11.0 * n_points);
    // Gradients along the line (inconsistent with it): no line.
    let across = GrayImage::from_fn(200, 150, |_, _| theta + PI / 2.0);
    assert!(hough_lines_oriented(&edges, &across, &opts).is_empty());
    // Near theta = 0 the orientation window wraps to theta ~ pi with rho negated.
    let mut img = GrayImage::new(200, 150);
    draw_line(&mut img, 37.3, 0.0);
    let vertical = GrayImage::from_fn(200, 150, |_, y| if y % 2 == 0 { 0.01 } else { PI - 0.01 });
    let lines = hough_lines_oriented(&binary(&img), &vertical, &opts);
    assert_eq!(lines.len(), 1);
    let (dt, dr) = error(&lines[0], 37.3, 0.0);
    assert!(dt < 1.0 && dr < 1.0, "{dt} {dr}");
    assert_eq!(lines[0].points.len(), n_points_of(&binary(&img)));
}

fn n_points_of(img: &GrayImage) -> usize {
    img.data.iter().filter(|&&v| v > 0.0).count()
}

#[test]
fn odd_input_gives_no_lines() {
    let opts = HoughOptions::default();
    assert!(hough_lines(&GrayImage::new(0, 0), &opts).is_empty());
    assert!(hough_lines(&GrayImage::new(50, 40), &opts).is_empty());
    assert!(hough_lines(&GrayImage::from_fn(50, 40, |_, _| f32::NAN), &opts).is_empty());
    assert!(hough_lines_oriented(&GrayImage::new(50, 40), &GrayImage::new(5, 4), &opts).is_empty());
    let bad = HoughOptions {
        rho_resolution_px: 0.0,
        ..Default::default()
    };
    assert!(hough_lines(&GrayImage::new(50, 40), &bad).is_empty());
    // A single pixel is a valid (tiny) image.
    assert!(hough_lines(&GrayImage::from_fn(1, 1, |_, _| 1.0), &opts).is_empty());
}

#[test]
fn gap_limited_support_ignores_scattered_collinear_points() {
    // A solid 61 px segment on y = 30 and 50 dots 4 px apart on y = 70 (texture-like
    // collinear points): with a 40-vote threshold the classic transform finds both lines;
    // with runs limited to gaps of 2 px the dotted one has no run above one vote.
    let (w, h) = (200, 100);
    let mut img = GrayImage::new(w, h);
    for x in 20..=80 {
        img.set(x, 30, 1.0);
    }
    for k in 0..50 {
        img.set(4 * k, 70, 1.0);
    }
    let base = HoughOptions {
        vote_threshold: 40.0,
        refinement: PeakRefinement::LeastSquares,
        ..Default::default()
    };
    let classic = hough_lines(&img, &base);
    let horizontal = |l: &HoughLine, y: f32| (l.theta_rad - PI / 2.0).abs() < 0.01 && (l.rho_px - y).abs() < 0.5;
    assert!(classic.iter().any(|l| horizontal(l, 30.0)) && classic.iter().any(|l| horizontal(l, 70.0)));
    let gapped = hough_lines(
        &img,
        &HoughOptions {
            max_gap_px: Some(2.0),
            ..base.clone()
        },
    );
    assert_eq!(gapped.len(), 1, "{gapped:?}");
    assert!(horizontal(&gapped[0], 30.0));
    // Its support is the segment's 61 pixels, ascending.
    assert_eq!(
        gapped[0].points,
        (20..=80).map(|x| 30 * w as u32 + x).collect::<Vec<_>>()
    );
    // A gap of 4 px joins the dots again.
    let joined = hough_lines(
        &img,
        &HoughOptions {
            max_gap_px: Some(4.0),
            ..base
        },
    );
    assert!(joined.iter().any(|l| horizontal(l, 70.0)));
}
