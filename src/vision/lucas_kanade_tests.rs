//! Tests of [`super`] (Lucas-Kanade for one window), kept in their own file.

use super::*;
use crate::vision::scale_space::test_images::texture;

/// Side of the square test images, pixels.
pub(crate) const SIDE: usize = 128;

/// Two `SIDE x SIDE` crops of one smooth random texture (`test_images::texture`, 2000 blobs
/// on a `(SIDE + 64)^2` canvas) such that `B(x) = A(x - motion)`: A is the canvas at offset
/// `(32, 32)`, B the canvas moved by `fract(motion)` (the texture's `shift`) at offset
/// `(32, 32) - floor(motion)`. Cropping one canvas keeps the texture's `[0.1, 0.9]` scaling
/// common to both images, so brightness constancy holds exactly up to the sub-pixel move of
/// the canvas extremes (a gain change of order 1e-3, a bias of order 1e-3 px on LK).
/// `|floor(motion)|` must be at most 32 per axis.
pub(crate) fn shifted_pair(motion: Vec2, seed: u64) -> (GrayImage, GrayImage) {
    let canvas = SIDE + 64;
    let whole = motion.floor();
    let a_canvas = texture(canvas, canvas, seed, 2000, None, Vec2::ZERO);
    let b_canvas = texture(canvas, canvas, seed, 2000, None, motion - whole);
    let crop = |img: &GrayImage, ox: i64, oy: i64| {
        GrayImage::from_fn(SIDE, SIDE, |x, y| {
            img.get((x as i64 + ox) as usize, (y as i64 + oy) as usize)
        })
    };
    (
        crop(&a_canvas, 32, 32),
        crop(&b_canvas, 32 - whole.x as i64, 32 - whole.y as i64),
    )
}

/// Every numeric field of `r` is finite.
pub(crate) fn finite(r: &LucasKanadeResult) -> bool {
    r.displacement.is_finite() && r.residual.is_finite() && r.min_eigenvalue.is_finite()
}

/// The median of `v` (sorted in place); NaN if empty.
pub(crate) fn median(v: &mut [f32]) -> f32 {
    v.sort_by(f32::total_cmp);
    if v.is_empty() { f32::NAN } else { v[v.len() / 2] }
}

#[test]
fn recovers_a_sub_pixel_translation_within_five_hundredths() {
    // Tolerance. The error is bilinear interpolation's, not the solver's (an integer motion of
    // the same texture is recovered to 0.0012 px): sampling B at fraction f blurs it by
    // (f (1 - f) / 2) times its Laplacian (kernel variance f (1 - f) = 0.23 px^2 at f = 0.37),
    // while A is not blurred. Over a finite window that term correlates with the gradient
    // through boundary terms (sum Ix Ixx = [Ix^2 / 2] at the window's ends), a bias of order
    // (f (1 - f) / 2) / (2h + 1) ~ 0.01 px times the ratio of edge to mean gradient energy,
    // different in each window. Measured on this texture (blob sigmas from 1.5 px): median
    // 0.024 px, worst 0.066 px over a 13 x 13 grid of windows. So the 0.05 px is
    // asserted on the median over the windows, and every accepted window must be within
    // 0.1 px (worst measured 0.066 here, 0.085 on other seeds' Shi-Tomasi corners).
    let motion = Vec2::new(0.37, -0.61);
    let (a, b) = shifted_pair(motion, 7);
    let first = LkImage::new(&a);
    let options = LucasKanadeOptions::default();
    let mut errors = Vec::new();
    for y in (24..=104).step_by(16) {
        for x in (24..=104).step_by(16) {
            let p = Vec2::new(x as f32, y as f32);
            let r = lucas_kanade_from(&first, &b, p, Vec2::ZERO, &options);
            assert!(finite(&r));
            if r.status == LkStatus::IllConditioned {
                continue;
            }
            assert_eq!(r.status, LkStatus::Converged, "{p}: {r:?}");
            let err = (r.displacement - motion).length();
            assert!(
                err < 0.1,
                "{p}: recovered {} for {motion}, error {err} px",
                r.displacement
            );
            errors.push(err);
        }
    }
    let n = errors.len();
    // The 1e-4 (grey/px)^2 threshold rejects about a third of this texture's grid windows.
    assert!(n >= 18, "only {n} of 36 windows accepted");
    let worst = errors.iter().copied().fold(0.0f32, f32::max);
    let mean = errors.iter().sum::<f32>() / n as f32;
    let med = median(&mut errors);
    println!("sub-pixel LK over {n} accepted windows of 36: median {med:.4} px, mean {mean:.4}, worst {worst:.4}");
    assert!(med < 0.05, "median error {med} px");
}

#[test]
fn the_convenience_call_matches_the_prepared_one() {
    let (a, b) = shifted_pair(Vec2::new(0.37, -0.61), 7);
    let p = Vec2::new(64.3, 60.8);
    let o = LucasKanadeOptions::default();
    assert_eq!(
        lucas_kanade(&a, &b, p, &o),
        lucas_kanade_from(&LkImage::new(&a), &b, p, Vec2::ZERO, &o)
    );
}

/// An edge of contrast 0.8 through `(32, 32)` with unit normal `n`, a logistic profile of
/// scale 2 px across it (smooth, so central differences point along `n` up to `O(f''')`).
fn edge(n: Vec2) -> GrayImage {
    GrayImage::from_fn(64, 64, |x, y| {
        let s = n.dot(Vec2::new(x as f32 - 32.0, y as f32 - 32.0));
        0.5 + 0.4 * (s / 2.0).tanh()
    })
}

#[test]
fn the_min_eigenvalue_test_rejects_straight_edges_and_accepts_a_corner() {
    let options = LucasKanadeOptions::default();
    let at = Vec2::new(32.0, 32.0);
    // A vertical step: gy = 0 everywhere, so G has rank 1 and lambda_min = 0 exactly.
    let step = GrayImage::from_fn(64, 64, |x, _| if x < 32 { 0.1 } else { 0.9 });
    let r = lucas_kanade(&step, &step, at, &options);
    assert_eq!(r.status, LkStatus::IllConditioned, "{r:?}");
    assert_eq!(r.min_eigenvalue, 0.0);
    assert_eq!(r.displacement, Vec2::ZERO);
    // A slanted smooth edge (30 degrees): lambda_min is only the O(f''') disagreement of the
    // central differences with the normal, far below the threshold.
    let slanted = edge(Vec2::new(30f32.to_radians().cos(), 30f32.to_radians().sin()));
    let r = lucas_kanade(&slanted, &slanted, at, &options);
    assert_eq!(r.status, LkStatus::IllConditioned, "{r:?}");
    println!("slanted edge: lambda_min {:.3e} (grey/px)^2", r.min_eigenvalue);
    // A flat window: G = 0.
    let flat = GrayImage::from_fn(64, 64, |_, _| 0.5);
    assert_eq!(
        lucas_kanade(&flat, &flat, at, &options).status,
        LkStatus::IllConditioned
    );
    // A corner: two such edges (the quadrant x > 32, y > 32 bright), gradients in both
    // directions, lambda_min of the order of one edge's energy over half the window.
    let corner = GrayImage::from_fn(64, 64, |x, y| {
        let f = |s: f32| 0.5 + 0.5 * (s / 2.0).tanh();
        0.1 + 0.8 * f(x as f32 - 32.0) * f(y as f32 - 32.0)
    });
    let r = lucas_kanade(&corner, &corner, at, &options);
    assert_eq!(r.status, LkStatus::Converged, "{r:?}");
    assert!(r.min_eigenvalue > 10.0 * options.min_eigenvalue, "{r:?}");
    assert!(r.displacement.length() < 1e-4, "{r:?}");
    println!("corner: lambda_min {:.3e} (grey/px)^2", r.min_eigenvalue);
}

#[test]
fn a_window_leaving_the_image_is_out_of_image_without_panics() {
    let (a, b) = shifted_pair(Vec2::new(-3.0, 0.0), 3);
    let first = LkImage::new(&a);
    let o = LucasKanadeOptions::default();
    let h = o.half_window_px as f32;
    let cases = [
        Vec2::new(h, 64.0),        // A's window touches column 0: its gradient would read outside
        Vec2::new(3.0, 3.0),       // well outside
        Vec2::new(-100.0, 5.0),    // off the image
        Vec2::new(64.0, 127.0),    // bottom row
        Vec2::new(f32::NAN, 64.0), // not a number
        Vec2::new(64.0, f32::INFINITY),
    ];
    for p in cases {
        let r = lucas_kanade_from(&first, &b, p, Vec2::ZERO, &o);
        assert_eq!(r.status, LkStatus::OutOfImage, "{p}: {r:?}");
        assert!(finite(&r), "{p}: {r:?}");
    }
    // Inside A (x - h = 1) but the motion of -3 px carries B's window past column 0: found
    // out of image after the first update, the last estimate inside kept.
    let r = lucas_kanade_from(&first, &b, Vec2::new(h + 1.0, 64.0), Vec2::ZERO, &o);
    assert_eq!(r.status, LkStatus::OutOfImage, "{r:?}");
    assert!(finite(&r) && r.iterations >= 1, "{r:?}");
    // A guess that starts outside B, a NaN guess, an image smaller than the window, an empty one.
    let p = Vec2::new(64.0, 64.0);
    let r = lucas_kanade_from(&first, &b, p, Vec2::new(100.0, 0.0), &o);
    assert_eq!((r.status, r.iterations), (LkStatus::OutOfImage, 0));
    let r = lucas_kanade_from(&first, &b, p, Vec2::NAN, &o);
    assert!(r.status == LkStatus::OutOfImage && finite(&r), "{r:?}");
    let tiny = GrayImage::from_fn(9, 9, |x, y| (x * y) as f32 / 64.0);
    let r = lucas_kanade(&tiny, &tiny, Vec2::new(4.0, 4.0), &o);
    assert!(r.status == LkStatus::OutOfImage && finite(&r), "{r:?}");
    let empty = GrayImage::new(0, 0);
    assert_eq!(lucas_kanade(&empty, &empty, p, &o).status, LkStatus::OutOfImage);
}

#[test]
fn a_one_pixel_window_is_ill_conditioned_and_a_zero_iteration_budget_does_not_converge() {
    let (a, b) = shifted_pair(Vec2::new(0.37, -0.61), 7);
    let p = Vec2::new(64.0, 64.0);
    let one_pixel = LucasKanadeOptions {
        half_window_px: 0,
        ..Default::default()
    };
    let r = lucas_kanade(&a, &b, p, &one_pixel);
    assert!(r.status == LkStatus::IllConditioned && finite(&r), "{r:?}");
    let no_iterations = LucasKanadeOptions {
        max_iterations: 0,
        ..Default::default()
    };
    let r = lucas_kanade(&a, &b, p, &no_iterations);
    assert_eq!(
        (r.status, r.iterations, r.displacement),
        (LkStatus::NotConverged, 0, Vec2::ZERO)
    );
    assert!(finite(&r) && r.residual > 0.0, "{r:?}");
}
