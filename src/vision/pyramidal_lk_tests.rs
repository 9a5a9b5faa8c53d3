//! Tests of [`super`] (pyramidal Lucas-Kanade), kept in their own file.

use super::*;
use crate::vision::lucas_kanade::tests::{finite as finite_lk, median, shifted_pair};

/// Smooth random texture: i.i.d. uniform noise in `[-1, 1]` on the integer lattice, blurred
/// by a Gaussian of `sigma_px` evaluated exactly at every pixel centre minus `shift` (so
/// `blurred_noise(.., s)(x) = blurred_noise(.., 0)(x - s)` to f32 rounding, any sub-pixel
/// `s`), mapped by `0.5 + 2 v` and clamped to `[0, 1]`. The clamp is a function of the scene
/// value, so brightness constancy holds exactly between shifted copies. The lattice reaches
/// 64 px beyond every side: `|shift|` up to about `64 - 4 sigma` per axis.
pub(crate) fn blurred_noise(w: usize, h: usize, seed: u64, sigma_px: f32, shift: Vec2) -> GrayImage {
    let v = raw_noise(w, h, seed, sigma_px, shift);
    GrayImage::from_vec(w, h, v.iter().map(|v| (0.5 + 2.0 * v).clamp(0.0, 1.0)).collect())
}

/// A multi-scale version of [`blurred_noise`], closer to natural images' falling spectrum:
/// the sum of three independent blurred noises of sigmas 2, 5 and 12 px, each weighted by its
/// sigma so that they contribute equal contrast (a blurred noise's standard deviation falls as
/// `1 / sigma`), mapped by `0.5 + 0.6 v` (a standard deviation of about 0.17) and clamped.
/// Shifted copies are exact as for [`blurred_noise`] (`|shift|` up to about 16 px per axis
/// keeps every pixel's 4-sigma reach on the lattice).
pub(crate) fn multiscale_noise(w: usize, h: usize, seed: u64, shift: Vec2) -> GrayImage {
    let mut acc = vec![0.0f32; w * h];
    for (k, sigma) in [2.0f32, 5.0, 12.0].into_iter().enumerate() {
        for (a, v) in acc.iter_mut().zip(raw_noise(w, h, seed * 7 + k as u64, sigma, shift)) {
            *a += sigma * v;
        }
    }
    GrayImage::from_vec(w, h, acc.iter().map(|v| (0.5 + 0.6 * v).clamp(0.0, 1.0)).collect())
}

/// The blurred lattice noise of [`blurred_noise`] before its grey mapping.
fn raw_noise(w: usize, h: usize, seed: u64, sigma_px: f32, shift: Vec2) -> Vec<f32> {
    const PAD: i64 = 64;
    let (lw, lh) = (w as i64 + 2 * PAD, h as i64 + 2 * PAD);
    let mut rng = crate::random::RandomStream::seeded(seed);
    let noise: Vec<f32> = (0..lw * lh).map(|_| 2.0 * rng.next_f32() - 1.0).collect();
    let reach = (4.0 * sigma_px).ceil() as i64;
    let norm = 1.0 / (2.0 * std::f32::consts::PI).sqrt() / sigma_px;
    // Taps of a 1D Gaussian centred at `c` (pixel coordinates): (lattice index, weight).
    let taps = |c: f32, n: i64| -> Vec<(usize, f32)> {
        let k0 = c.floor() as i64 - reach;
        (k0..=k0 + 2 * reach + 1)
            .filter(|k| (-PAD..n - PAD).contains(k))
            .map(|k| {
                let d = (c - k as f32) / sigma_px;
                ((k + PAD) as usize, norm * (-0.5 * d * d).exp())
            })
            .collect()
    };
    let xt: Vec<_> = (0..w).map(|x| taps(x as f32 - shift.x, lw)).collect();
    let yt: Vec<_> = (0..h).map(|y| taps(y as f32 - shift.y, lh)).collect();
    // Horizontal pass on every lattice row, then vertical.
    let rows: Vec<Vec<f32>> = (0..lh as usize)
        .map(|j| {
            let row = &noise[j * lw as usize..(j + 1) * lw as usize];
            xt.iter().map(|t| t.iter().map(|&(i, g)| g * row[i]).sum()).collect()
        })
        .collect();
    (0..w * h)
        .map(|i| {
            let (x, y) = (i % w, i / w);
            yt[y].iter().map(|&(j, g)| g * rows[j][x]).sum()
        })
        .collect()
}

/// The 20 px motion, with a sub-pixel part: `|(16.3, -12.2)| = 20.36` px.
const MOTION: Vec2 = Vec2::new(16.3, -12.2);
/// The texture's blur, pixels: correlation length of a few pixels, so single-level LK from
/// zero motion sees an unrelated patch 20 px away.
const SIGMA_PX: f32 = 2.5;
const W: usize = 160;
const H: usize = 120;

/// Query points on a grid whose level-0 windows (half side 7 + 1 for the gradients) stay
/// inside A and, moved by [`MOTION`], inside B; the first column and the last row lie within
/// 10 px of the border, where the coarse levels' windows leave the image.
fn grid_points() -> Vec<Vec2> {
    let mut points = Vec::new();
    for y in (21..=110).step_by(11) {
        for x in (8..=134).step_by(14) {
            points.push(Vec2::new(x as f32 + 0.3, y as f32 + 0.6));
        }
    }
    points
}

/// Every field finite (what [`PointTrack`] promises for a finite query point).
fn finite(t: &PointTrack) -> bool {
    t.position.is_finite() && t.displacement.is_finite() && t.residual.is_finite() && t.min_eigenvalue.is_finite()
}

/// What [`PointTrack`] promises for any query point, finite or not: a zero displacement when
/// nothing was tracked, finite scalars, and `position = point + displacement` (so NaN or
/// infinite exactly where the query point is).
fn consistent(point: Vec2, t: &PointTrack) -> bool {
    let same = |a: f32, b: f32| a == b || (a.is_nan() && b.is_nan());
    let expected = point + t.displacement;
    t.displacement.is_finite()
        && t.residual.is_finite()
        && t.min_eigenvalue.is_finite()
        && same(t.position.x, expected.x)
        && same(t.position.y, expected.y)
}

/// Pixels from every edge, on level 0, that both a point and its match must keep to count as
/// interior for a pyramid of [`PyramidalLkOptions::default`]'s 4 levels: 2 pixels of the
/// coarsest level (20 x 15 pixels here, where the 15 x 15 window spans the whole height).
/// Nearer the border over a third of that level's window lies outside the image and is
/// dropped (see [`crate::vision::lucas_kanade::lucas_kanade_replicated`]), and the estimate
/// the coarse level hands down is no longer reliable.
const INTERIOR_MARGIN_PX: f32 = 16.0;

fn interior(p: Vec2) -> bool {
    let inside = |q: Vec2| {
        q.x >= INTERIOR_MARGIN_PX
            && q.y >= INTERIOR_MARGIN_PX
            && q.x <= W as f32 - 1.0 - INTERIOR_MARGIN_PX
            && q.y <= H as f32 - 1.0 - INTERIOR_MARGIN_PX
    };
    inside(p) && inside(p + MOTION)
}

#[test]
fn pyramidal_lk_recovers_a_twenty_pixel_motion_that_one_level_does_not() {
    // A multi-scale texture (see `multiscale_noise`): natural images keep structure at every
    // scale, which is what a pyramid relies on. A single-scale texture of sigma 2.5 px has a
    // correlation length of about 0.65 px on level 3 (its blur and the pyramid's, about 5.2
    // level-0 px), shorter than the 2.5 px the motion becomes there: no level can start.
    let a = multiscale_noise(W, H, 21, Vec2::ZERO);
    let b = multiscale_noise(W, H, 21, MOTION);
    let points = grid_points();
    // Single level from zero: the 15 x 15 window is 20 px from its match. Only the coarsest
    // component (sigma 12 px) gives a basin that wide, and only where it dominates the window:
    // most points (measured: 10 of 90 found) must end more than 1 px away or unconverged.
    let first = LkImage::new(&a);
    let lk = LucasKanadeOptions::default();
    let mut one_level_found = 0;
    for &p in &points {
        let r = lucas_kanade_from(&first, &b, p, Vec2::ZERO, &lk);
        assert!(finite_lk(&r));
        if r.status == LkStatus::Converged && (r.displacement - MOTION).length() <= 1.0 {
            one_level_found += 1;
        }
    }
    assert!(
        4 * one_level_found < points.len(),
        "one level found {one_level_found} of {}",
        points.len()
    );
    // Pyramidal, 4 levels (the default): the motion is 2.5 px on the top level. Level 0 ends
    // as single-level LK started within a fraction of a pixel, so its accuracy is that of
    // the sub-pixel test (bilinear interpolation's per-window bias, median 0.024 px): the
    // issue's 0.1 px for at least 90 % of the interior points (measured: all 56), a median
    // under 0.05 px (measured: 0.009 px).
    let tracks = track_points(&a, &b, &points, None, &PyramidalLkOptions::default()).unwrap();
    assert_eq!(tracks.len(), points.len());
    let (mut errors, mut found, mut n) = (Vec::new(), 0, 0);
    for (p, t) in points.iter().zip(&tracks) {
        assert!(finite(t));
        assert_eq!(t.position, *p + t.displacement);
        if !interior(*p) {
            continue;
        }
        n += 1;
        let err = if t.status == LkStatus::Converged {
            (t.displacement - MOTION).length()
        } else {
            f32::INFINITY
        };
        if err < 0.1 {
            found += 1;
        }
        errors.push(err);
    }
    let med = median(&mut errors);
    assert!(n >= 50, "{n} interior points");
    assert!(10 * found >= 9 * n, "{found} of {n} interior points within 0.1 px");
    assert!(med < 0.05, "median error {med} px");
}

#[test]
fn sub_pixel_accuracy_stays_that_of_one_level() {
    // A motion one level follows: pyramidal and single-level LK must agree to a few
    // thousandths of a pixel (both end with the same level-0 registration, started from
    // slightly different guesses; the stop rule, |eta| < 0.01 px, bounds the difference).
    let motion = Vec2::new(0.37, -0.61);
    let (a, b) = shifted_pair(motion, 7);
    let first = LkImage::new(&a);
    let options = PyramidalLkOptions::default();
    let mut points = Vec::new();
    for y in (24..=104).step_by(16) {
        for x in (24..=104).step_by(16) {
            points.push(Vec2::new(x as f32, y as f32));
        }
    }
    let tracks = track_points(&a, &b, &points, None, &options).unwrap();
    let (mut pyr_err, mut one_err) = (Vec::new(), Vec::new());
    for (&p, t) in points.iter().zip(&tracks) {
        let r = lucas_kanade_from(&first, &b, p, Vec2::ZERO, &options.lk);
        if r.status != LkStatus::Converged {
            continue;
        }
        assert_eq!(t.status, LkStatus::Converged, "{p}: {t:?}");
        assert!((t.displacement - r.displacement).length() < 0.02, "{p}: {t:?} vs {r:?}");
        pyr_err.push((t.displacement - motion).length());
        one_err.push((r.displacement - motion).length());
    }
    let n = pyr_err.len();
    let (mp, mo) = (median(&mut pyr_err), median(&mut one_err));
    assert!(n >= 18 && mp < 0.05 && (mp - mo).abs() < 0.01, "{mp} vs {mo}");
}

#[test]
fn points_near_the_border_use_the_coarse_levels_and_out_of_image_points_never_panic() {
    let a = multiscale_noise(W, H, 5, Vec2::ZERO);
    let b = multiscale_noise(W, H, 5, MOTION);
    let options = PyramidalLkOptions::default();
    // (8.5, 60.5): inside on level 0 (after the 20 px motion too), but its window leaves
    // every coarser level (x = 1.06 on level 3): the partial windows let all four levels
    // contribute (strict windows would leave only level 0, which cannot follow 20 px). Level
    // 0 then registers a whole window inside both images from within a fraction of a pixel,
    // so the interior's accuracy applies: the 0.1 px (measured: 0.007 px).
    let near = Vec2::new(8.5, 60.5);
    let t = track_points(&a, &b, &[near], None, &options).unwrap()[0];
    assert_eq!((t.status, t.levels_used), (LkStatus::Converged, 4), "{t:?}");
    assert!((t.displacement - MOTION).length() < 0.1, "{t:?}");
    // Level 0 is strict by default: a point whose window leaves A (x = 3), or whose match
    // leaves B (x = 150 + 16.3), is out of image; with the replicated border it is not.
    let edge = [Vec2::new(3.0, 60.0), Vec2::new(150.0, 60.0)];
    for t in track_points(&a, &b, &edge, None, &options).unwrap() {
        assert_eq!(t.status, LkStatus::OutOfImage, "{t:?}");
    }
    let tolerant = PyramidalLkOptions {
        replicate_border_at_level_0: true,
        ..options
    };
    let t = track_points(&a, &b, &edge[..1], None, &tolerant).unwrap()[0];
    // Its level-0 window keeps the 11 of 15 columns inside A, whose matches lie inside B:
    // still within the 0.1 px (measured: about 0.01 px).
    assert_eq!(t.status, LkStatus::Converged, "{t:?}");
    assert!((t.displacement - MOTION).length() < 0.1, "{t:?}");
    // Off the image, not a number, a NaN guess, tiny and empty images: no panic, a zero
    // displacement, finite scalars and `position = point + displacement` (NaN or infinite
    // only where the query point is, as `PointTrack::position` says).
    let bad = [Vec2::new(-50.0, -50.0), Vec2::NAN, Vec2::new(60.0, f32::INFINITY)];
    for (&p, t) in bad.iter().zip(track_points(&a, &b, &bad, None, &options).unwrap()) {
        assert!(t.status == LkStatus::OutOfImage && consistent(p, &t), "{t:?}");
    }
    let p = [Vec2::new(60.0, 60.0)];
    let t = track_points(&a, &b, &p, Some(&[Vec2::NAN]), &options).unwrap()[0];
    assert!(t.status == LkStatus::OutOfImage && finite(&t), "{t:?}");
    let tiny = GrayImage::from_fn(6, 5, |x, y| (x + y) as f32 / 10.0);
    let t = track_points(&tiny, &tiny, &[Vec2::new(2.0, 2.0)], None, &options).unwrap();
    assert!(t[0].status == LkStatus::OutOfImage && finite(&t[0]), "{t:?}");
    let empty = GrayImage::new(0, 0);
    let t = track_points(&empty, &empty, &[Vec2::ZERO], None, &tolerant).unwrap();
    assert_eq!(t[0].status, LkStatus::OutOfImage);
    // Guesses of the wrong length are a usage error.
    assert!(matches!(
        track_points(&a, &b, &p, Some(&[]), &options),
        Err(Error::Usage(_))
    ));
}

#[test]
fn a_guess_reaches_motions_beyond_the_pyramid() {
    // 2 levels follow about 2 x 7 px; with the predicted position within a pixel or two of
    // the truth (a motion model's prediction) they recover 20 px.
    let a = blurred_noise(W, H, 9, SIGMA_PX, Vec2::ZERO);
    let b = blurred_noise(W, H, 9, SIGMA_PX, MOTION);
    let options = PyramidalLkOptions {
        levels: 2,
        ..Default::default()
    };
    let points: Vec<Vec2> = grid_points()
        .into_iter()
        .filter(|p| p.x > 20.0 && p.y < 100.0)
        .collect();
    let guesses: Vec<Vec2> = points.iter().map(|&p| p + MOTION + Vec2::new(1.5, -1.0)).collect();
    let with = track_points(&a, &b, &points, Some(&guesses), &options).unwrap();
    let without = track_points(&a, &b, &points, None, &options).unwrap();
    let ok = |t: &PointTrack| t.status == LkStatus::Converged && (t.displacement - MOTION).length() < 0.2;
    let (nw, nwo) = (
        with.iter().filter(|t| ok(t)).count(),
        without.iter().filter(|t| ok(t)).count(),
    );
    assert_eq!(nw, points.len());
    assert!(2 * nwo < points.len());
}

#[test]
fn prepared_pyramids_give_the_same_tracks_for_any_thread_count() {
    let a = blurred_noise(W, H, 21, SIGMA_PX, Vec2::ZERO);
    let b = blurred_noise(W, H, 21, SIGMA_PX, MOTION);
    let options = PyramidalLkOptions::default();
    let (pa, pb) = (LkPyramid::new(&a, &options), LkPyramid::new(&b, &options));
    assert_eq!(pa.levels.len(), 4);
    assert_eq!(pa.size(), (W, H));
    assert_eq!((pa.levels[3].image.width, pa.levels[3].image.height), (20, 15));
    let points = grid_points();
    let reference = track_points(&a, &b, &points, None, &options).unwrap();
    for threads in [1, 3] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let tracks = pool.install(|| track_points_in(&pa, &pb, &points, None, &options).unwrap());
        assert_eq!(tracks, reference, "{threads} threads");
    }
    // Zero levels is read as one.
    let one = PyramidalLkOptions {
        levels: 0,
        ..Default::default()
    };
    assert_eq!(LkPyramid::new(&a, &one).levels.len(), 1);
}
