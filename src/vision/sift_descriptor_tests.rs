//! Tests of [`super`] (the SIFT descriptor), kept in their own file; they run the whole SIFT
//! pipeline ([`crate::vision::sift`]).

use super::*;
use crate::vision::matching::{MatchOptions, match_descriptors, squared_distance};
use crate::vision::scale_space::test_images::{pyr_down, rot90, texture};
use crate::vision::sift::{SiftFeature, SiftOptions, sift};
use glam::Vec2;
use std::f32::consts::{PI, TAU};

fn angle_diff(a: f32, b: f32) -> f32 {
    let d = (a - b).rem_euclid(TAU);
    d.min(TAU - d)
}

fn descriptors(f: &[SiftFeature]) -> Vec<[f32; SIFT_DESCRIPTOR_LEN]> {
    f.iter().map(|f| f.descriptor).collect()
}

/// Ratio-test matches of `q` against `t` and the fraction whose train keypoint lies within
/// `tol_px` of the query keypoint's `map`ped position.
fn precision(q: &[SiftFeature], t: &[SiftFeature], map: impl Fn(&Keypoint) -> (f32, f32), tol_px: f32) -> (f32, usize) {
    let matches = match_descriptors(&descriptors(q), &descriptors(t), &MatchOptions::default());
    let good = matches
        .iter()
        .filter(|m| {
            let (x, y) = map(&q[m.query].keypoint);
            let k = &t[m.train].keypoint;
            (k.position_px.x - x).hypot(k.position_px.y - y) <= tol_px
        })
        .count();
    (good as f32 / matches.len().max(1) as f32, matches.len())
}

#[test]
fn ratio_test_matches_of_rotated_and_downscaled_copies_are_precise() {
    let opts = SiftOptions::default();
    let a = texture(256, 256, 3, 1500, None, Vec2::ZERO);
    let fa = sift(&a, &opts);
    let rotated = sift(&rot90(&a), &opts);
    let small = sift(&pyr_down(&a), &opts);
    // Precision >= 0.9 (the brief); measured 0.995 (217 matches of 226 keypoints) and 0.994
    // (169 of 188). At least half the keypoints
    // matched, so precision is not bought by matching nothing.
    let (p, n) = precision(&fa, &rotated, |k| (255.0 - k.position_px.y, k.position_px.x), 3.0);
    assert!(
        p >= 0.9 && n * 2 >= fa.len(),
        "rotated: precision {p} over {n} of {}",
        fa.len()
    );
    // In small-image pixels; the small image has fewer keypoints (it lacks the finest
    // scales), so count against its own.
    let (p, n) = precision(&small, &fa, |k| (2.0 * k.position_px.x, 2.0 * k.position_px.y), 6.0);
    assert!(
        p >= 0.9 && n * 2 >= small.len(),
        "downscaled: precision {p} over {n} of {}",
        small.len()
    );
}

#[test]
fn ratio_test_rejects_matches_on_a_repeated_pattern() {
    // A texture tiling with period 32 px and the same texture moved by (0.3, 0.6) px: every
    // interior query keypoint has several identical copies in the train image (shifts by
    // 32 are multiples of every octave's grid step up to octave 5), at exactly the same
    // descriptor distance, so distance / second_distance is 1 and the test must reject it.
    // The same construction without the tiling keeps most matches.
    let n = 256;
    let opts = SiftOptions::default();
    let interior = |k: &Keypoint| {
        // The descriptor window reaches 3 sigma * sqrt 2 * 5 / 2 = 10.6 sigma.
        let m = 10.6 * k.sigma_px + 2.0;
        k.position_px.x > m
            && k.position_px.y > m
            && k.position_px.x < n as f32 - 1.0 - m
            && k.position_px.y < n as f32 - 1.0 - m
    };
    for (period, blobs) in [(Some(32.0), 60), (None, 1500)] {
        let q = sift(&texture(n, n, 5, blobs, period, Vec2::ZERO), &opts);
        let t = sift(&texture(n, n, 5, blobs, period, Vec2::new(0.3, 0.6)), &opts);
        let qd: Vec<_> = q
            .iter()
            .filter(|f| interior(&f.keypoint))
            .map(|f| f.descriptor)
            .collect();
        let kept = match_descriptors(&qd, &descriptors(&t), &MatchOptions::default()).len();
        let nearest = match_descriptors(
            &qd,
            &descriptors(&t),
            &MatchOptions {
                ratio: None,
                ..Default::default()
            },
        );
        assert_eq!(nearest.len(), qd.len());
        assert!(qd.len() > 80, "{period:?}: {} interior keypoints", qd.len());
        if period.is_some() {
            assert_eq!(kept, 0, "repeated pattern: {kept} of {} pass the ratio test", qd.len());
        } else {
            // Measured 94 of 107 (and 0 of 429 with the tiling).
            assert!(kept * 2 >= qd.len(), "plain texture: only {kept} of {} pass", qd.len());
        }
    }
}

#[test]
fn descriptors_have_unit_norm_and_are_clamped_before_renormalising() {
    let features = sift(&texture(128, 128, 9, 400, None, Vec2::ZERO), &SiftOptions::default());
    assert!(features.len() > 20);
    let mut above = 0;
    for f in &features {
        let norm = f.descriptor.iter().map(|v| v * v).sum::<f32>().sqrt();
        assert!((norm - 1.0).abs() < 1e-5, "norm {norm}");
        assert!(f.descriptor.iter().all(|v| v.is_finite() && *v >= 0.0));
        let max = f.descriptor.iter().copied().fold(0.0, f32::max);
        above += usize::from(max > 0.2 + 1e-6);
    }
    // Renormalising after the clamp lifts clamped entries above 0.2 (measured maxima
    // ~0.3), so "no entry > 0.2" is false for real descriptors; what holds is below.
    assert!(above > 0, "some descriptor should exceed 0.2 after renormalising");
    // The clamp itself: entries end as min(h, 0.2 |h|) / |min(h, 0.2 |h|)|.
    let mut h = [0.0f32; SIFT_DESCRIPTOR_LEN];
    h[0] = 10.0;
    h[1] = 1.0;
    h[5] = 2.0;
    let norm = (100.0f32 + 1.0 + 4.0).sqrt();
    let cap = 0.2 * norm;
    let clamped_norm = (cap * cap + 1.0 + 4.0).sqrt();
    let mut v = h;
    normalize_sift_descriptor(&mut v);
    assert!((v[0] - cap / clamped_norm).abs() < 1e-6 && (v[5] - 2.0 / clamped_norm).abs() < 1e-6);
    assert!(v[0] > 0.2, "a clamped entry ends above 0.2: {}", v[0]);
    // A single non-zero bin is clamped to 0.2 and rescaled back to 1.
    let mut spike = [0.0f32; SIFT_DESCRIPTOR_LEN];
    spike[7] = 3.0;
    normalize_sift_descriptor(&mut spike);
    assert_eq!(spike[7], 1.0);
    // A flat histogram (entries 1 / sqrt 128 < 0.2) is only normalised.
    let mut flat = [2.0f32; SIFT_DESCRIPTOR_LEN];
    normalize_sift_descriptor(&mut flat);
    assert!(flat.iter().all(|v| (v - 128f32.sqrt().recip()).abs() < 1e-6));
    let mut zero = [0.0f32; SIFT_DESCRIPTOR_LEN];
    normalize_sift_descriptor(&mut zero);
    assert!(zero.iter().all(|v| *v == 0.0));
}

#[test]
fn descriptors_of_a_rotated_copy_are_the_same() {
    // Exact 90-degree rotation of a 2^n + 1 image: the rotated sampling grid is the grid,
    // so each keypoint's descriptor is reproduced up to float rounding (measured distance
    // <= 1.1e-4; unrelated descriptors are ~0.5 to 1.4 apart).
    let n = 129;
    let a = texture(n, n, 21, 500, None, Vec2::ZERO);
    let (fa, fb) = (
        sift(&a, &SiftOptions::default()),
        sift(&rot90(&a), &SiftOptions::default()),
    );
    assert!(fa.len() > 20);
    for f in &fa {
        let (x, y) = ((n - 1) as f32 - f.keypoint.position_px.y, f.keypoint.position_px.x);
        let twin = fb
            .iter()
            .filter(|g| (g.keypoint.position_px.x - x).hypot(g.keypoint.position_px.y - y) < 0.01)
            .map(|g| squared_distance(&f.descriptor, &g.descriptor).sqrt())
            .fold(f32::INFINITY, f32::min);
        assert!(twin < 0.01, "{:?}: nearest twin descriptor at {twin}", f.keypoint);
    }
}

#[test]
fn fast_atan2_is_accurate_to_5e6_rad() {
    let mut worst = 0.0f32;
    for i in 0..3600 {
        let t = i as f32 * TAU / 3600.0 + 0.0001;
        for r in [1e-3f32, 1.0, 250.0] {
            let (y, x) = (r * t.sin(), r * t.cos());
            worst = worst.max(angle_diff(fast_atan2(y, x), y.atan2(x)));
            let f = fast_atan2(y, x);
            assert!(f > -PI - 1e-6 && f <= PI + 1e-6);
        }
    }
    assert!(worst < 5e-6, "{worst}");
    assert_eq!(fast_atan2(0.0, 0.0), 0.0);
    assert!((fast_atan2(0.0, -1.0) - PI).abs() < 1e-6);
}

#[test]
fn odd_keypoints_get_zero_descriptors_without_panicking() {
    let img = texture(64, 64, 4, 120, None, Vec2::ZERO);
    let opts = SiftOptions::default();
    let octaves = crate::vision::scale_space::gaussian_octaves(&img, &opts.scale_space());
    let kp = crate::vision::sift::sift_keypoints(&img, &opts)[0];
    let at = |x: f32, y: f32| Keypoint {
        position_px: glam::Vec2::new(x, y),
        ..kp
    };
    let (x, y) = (kp.position_px.x, kp.position_px.y);
    let octave = &octaves[(kp.octave - octaves[0].index) as usize];
    let good = sift_descriptor(octave, &kp);
    assert!((good.iter().map(|v| v * v).sum::<f32>() - 1.0).abs() < 1e-5);
    for bad in [
        Keypoint { layer: 99, ..kp },
        at(f32::NAN, y),
        at(1e30, y),
        at(x, -3.0),
        Keypoint { sigma_px: 0.0, ..kp },
        Keypoint {
            sigma_px: f32::INFINITY,
            ..kp
        },
    ] {
        assert!(sift_descriptor(octave, &bad).iter().all(|v| *v == 0.0), "{bad:?}");
    }
    // A NaN angle or a huge sigma still returns (finite or zero) values.
    let _ = sift_descriptor(
        octave,
        &Keypoint {
            angle_rad: Some(f32::NAN),
            ..kp
        },
    );
    let _ = sift_descriptor(octave, &Keypoint { sigma_px: 1e6, ..kp });
}
