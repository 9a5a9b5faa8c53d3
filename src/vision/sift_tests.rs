//! Tests of [`super`] (SIFT keypoint detection), kept in their own file.

use super::*;
use crate::vision::scale_space::test_images::{pyr_down, rot90, texture};
use std::f32::consts::{PI, TAU};

fn angle_diff(a: f32, b: f32) -> f32 {
    let d = (a - b).rem_euclid(TAU);
    d.min(TAU - d)
}

/// The fraction of the `eligible` keypoints of `from` that reappear in `to`: a keypoint
/// within `tol_px` of the `map`ped position, scale ratio within 15 %, angle within 10 deg.
fn repeatability(
    from: &[Keypoint],
    to: &[Keypoint],
    map: impl Fn(&Keypoint) -> Keypoint,
    eligible: impl Fn(&Keypoint) -> bool,
    tol_px: f32,
) -> (f32, usize) {
    let candidates: Vec<&Keypoint> = from.iter().filter(|k| eligible(k)).collect();
    let found = candidates
        .iter()
        .filter(|k| {
            let m = map(k);
            to.iter().any(|t| {
                t.position_px.distance(m.position_px) <= tol_px
                    && (t.sigma_px / m.sigma_px - 1.0).abs() <= 0.15
                    && angle_diff(t.angle_or_upright(), m.angle_or_upright()) <= 10f32.to_radians()
            })
        })
        .count();
    (found as f32 / candidates.len().max(1) as f32, candidates.len())
}

#[test]
fn a_gaussian_blob_gives_a_keypoint_at_its_centre_at_the_predicted_scale() {
    // Blob b^2 / (b^2 + s^2) at the centre after blurring by s (b = 3 px, amplitude 0.5);
    // the DoG u(k s) - u(s) peaks at s = b / sqrt(k) with value 0.5 (k - 1) / (k + 1), k =
    // 2^(1/3). SIFT takes the input as already blurred by 0.5 px, and the x2 image's
    // bilinear interpolation adds variance 1/8 px^2, so the pyramid sees b_eff^2 = b^2 -
    // 0.25 (+ 0.125): sigma 2.635 (2.654) px. Measured within 0.5 % of that, |D| within
    // 2.7 %, position within 0.015 px; asserted 2 %, 5 %, 0.1 px.
    let (cx, cy, b) = (40.3f32, 37.6f32, 3.0f32);
    let img = GrayImage::from_fn(81, 81, |x, y| {
        let r2 = (x as f32 - cx).powi(2) + (y as f32 - cy).powi(2);
        0.3 + 0.5 * (-r2 / (2.0 * b * b)).exp()
    });
    let k = 2f32.powf(1.0 / 3.0);
    for upsample in [true, false] {
        let b_eff = (b * b - 0.25 + if upsample { 0.125 } else { 0.0 }).sqrt();
        let kps = sift_keypoints(
            &img,
            &SiftOptions {
                upsample,
                ..Default::default()
            },
        );
        assert!(!kps.is_empty(), "upsample {upsample}");
        // Every keypoint is the blob's (an isotropic blob may give several orientations).
        for kp in &kps {
            assert!(
                kp.position_px.distance(Vec2::new(cx, cy)) < 0.1,
                "upsample {upsample}: {kp:?}"
            );
            assert!(
                (kp.sigma_px / (b_eff / k.sqrt()) - 1.0).abs() < 0.02,
                "upsample {upsample}: {kp:?}"
            );
            assert!(
                (kp.response / (0.5 * (k - 1.0) / (k + 1.0)) - 1.0).abs() < 0.05,
                "{kp:?}"
            );
            assert_eq!((kp.octave, kp.layer), (0, 2), "sigma 2.67 = 1.6 * 2^(2.2 / 3)");
        }
    }
}

#[test]
fn keypoints_are_covariant_under_an_exact_90_degree_rotation() {
    let opts = SiftOptions::default();
    for (n, least) in [(257usize, 0.99f32), (256, 0.85)] {
        let a = texture(n, n, 11, 1500, None, Vec2::ZERO);
        let (ka, kb) = (sift_keypoints(&a, &opts), sift_keypoints(&rot90(&a), &opts));
        let map = |k: &Keypoint| Keypoint {
            position_px: Vec2::new((n - 1) as f32 - k.position_px.y, k.position_px.x),
            angle_rad: Some(k.angle_or_upright() + PI / 2.0),
            ..*k
        };
        let (fraction, count) = repeatability(&ka, &kb, map, |_| true, 1.5);
        // n = 257 = 2^8 + 1: every octave's grid (multiples of 2^o from 0) maps onto itself,
        // so the whole pipeline is equivariant and only float ties may differ: >= 99 %.
        // n = 256: octave o >= 1 grids land on odd pixels, those octaves see a resampled
        // image; measured 94.9 % (n = 257: 100 %), asserted 85 %.
        assert!(count > 150, "n = {n}: only {count} keypoints");
        assert!(fraction >= least, "n = {n}: {fraction} of {count} repeat");
    }
}

#[test]
fn keypoints_are_covariant_under_a_2x_downscale() {
    let opts = SiftOptions::default();
    let big = texture(257, 257, 11, 1500, None, Vec2::ZERO);
    let small = pyr_down(&big);
    let (kb, ks) = (sift_keypoints(&big, &opts), sift_keypoints(&small, &opts));
    let to_small = |k: &Keypoint| Keypoint {
        position_px: k.position_px / 2.0,
        sigma_px: k.sigma_px / 2.0,
        ..*k
    };
    // Only scales the small image can represent: its smallest keypoint sigma is 0.8 * 2^(1/3)
    // small px (octave -1, layer 1), its largest that of its top octave.
    let largest = ks.iter().map(|k| k.sigma_px).fold(0.0, f32::max);
    let eligible = |k: &Keypoint| k.sigma_px / 2.0 >= 0.8 * 2f32.powf(1.0 / 3.0) && k.sigma_px / 2.0 <= largest;
    let (fraction, count) = repeatability(&kb, &ks, to_small, eligible, 1.5);
    // Distances in small-image pixels. The two pyramids are not the same images (the small
    // one is pyrDown's binomial then a bilinear x2, not the full-resolution data), so
    // extrema move: measured 82 % of 174; DoG repeatability at scale 2 on real images is 60-70 %
    // (Mikolajczyk et al. 2005), asserted 65 %.
    assert!(count > 120, "only {count} eligible keypoints");
    assert!(fraction >= 0.65, "{fraction} of {count} repeat");
}

#[test]
fn degenerate_inputs_give_no_keypoints() {
    let opts = SiftOptions::default();
    assert!(sift(&GrayImage::new(0, 0), &opts).is_empty());
    assert!(sift(&GrayImage::new(1, 1), &opts).is_empty());
    assert!(sift(&GrayImage::new(3, 300), &opts).is_empty());
    assert!(sift(&GrayImage::from_fn(64, 64, |_, _| 0.5), &opts).is_empty());
    let mut nan = texture(64, 64, 2, 60, None, Vec2::ZERO);
    nan.data[100] = f32::NAN;
    let _ = sift(&nan, &opts);
    let img = texture(64, 64, 2, 60, None, Vec2::ZERO);
    for bad in [
        SiftOptions { sigma0_px: 0.0, ..opts },
        SiftOptions {
            scales_per_octave: 0,
            ..opts
        },
        SiftOptions {
            assumed_blur_px: f32::NAN,
            ..opts
        },
        SiftOptions {
            edge_ratio: -1.0,
            ..opts
        },
    ] {
        assert!(sift(&img, &bad).is_empty());
    }
    let capped = sift_keypoints(
        &img,
        &SiftOptions {
            max_keypoints: 3,
            ..opts
        },
    );
    let all = sift_keypoints(&img, &opts);
    assert!(all.len() > 3 && capped.len() == 3);
    let strongest = all.iter().map(|k| k.response).fold(0.0, f32::max);
    assert_eq!(capped[0].response, strongest);
}
