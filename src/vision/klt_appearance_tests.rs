//! Tests of [`super`] (the affine appearance check), kept in their own file.

use super::*;
use crate::vision::pyramidal_lk::tests::blurred_noise;

const W: usize = 96;
const H: usize = 96;

fn texture(seed: u64) -> GrayImage {
    blurred_noise(W, H, seed, 2.5, Vec2::ZERO)
}

/// `B(x) = A(p + M^-1 (x - q))`: A's window at `p` appears at `q` under `M` (A bilinear).
fn warped(a: &GrayImage, p: Vec2, q: Vec2, m: Mat2) -> GrayImage {
    let inv = m.inverse();
    GrayImage::from_fn(a.width, a.height, |x, y| {
        let s = p + inv * (Vec2::new(x as f32, y as f32) - q);
        a.sample_bilinear(s.x, s.y)
    })
}

#[test]
fn an_affinely_warped_window_is_registered_and_passes() {
    let a = texture(1);
    let p = Vec2::new(44.3, 47.6);
    let template = Patch::sample(&a, p, 7).unwrap();
    let options = AppearanceOptions::default();
    // The same image: a perfect fit from the identity.
    let same = fit_affine(&template, &LkImage::new(&a), p, Mat2::IDENTITY, &options);
    assert!(same.converged && same.dissimilarity < 1e-5, "{same:?}");
    // Rotated 8 degrees, scaled 1.08, moved (2.3, -1.4), the fit started 0.4 px off with the
    // identity (where Lucas-Kanade's translation would leave it). Tolerances: B is A
    // resampled bilinearly (a smoothing of variance up to 0.125 px^2 against the texture's
    // 6.25 px^2), which leaves NCC above 0.999 and M within 1 % (0.01 per entry).
    let m = Mat2::from_angle(8f32.to_radians()) * 1.08;
    let q = p + Vec2::new(2.3, -1.4);
    let b = LkImage::new(&warped(&a, p, q, m));
    let fit = fit_affine(&template, &b, q + Vec2::new(0.4, -0.3), Mat2::IDENTITY, &options);
    println!(
        "affine fit: {} iterations, 1 - NCC {:.2e}, RMS {:.4}, centre error {:.4} px, M error {:.4}",
        fit.iterations,
        fit.dissimilarity,
        fit.rms_residual,
        fit.center.distance(q),
        (fit.matrix - m)
            .to_cols_array()
            .iter()
            .fold(0.0f32, |acc, v| acc.max(v.abs()))
    );
    assert!(fit.converged && fit.passes(&options), "{fit:?}");
    assert!(fit.dissimilarity < 1e-3, "{fit:?}");
    assert!(fit.center.distance(q) < 0.05, "{fit:?}");
    assert!(
        (fit.matrix - m).to_cols_array().iter().all(|v| v.abs() < 0.01),
        "{fit:?}"
    );
    // Translation alone would not explain it: at the identity the window differs far more.
    let rigid = AppearanceOptions {
        max_iterations: 0,
        ..options
    };
    let unfitted = fit_affine(&template, &b, q, Mat2::IDENTITY, &rigid);
    assert!(
        unfitted.dissimilarity > 20.0 * fit.dissimilarity.max(1e-4),
        "{unfitted:?}"
    );
}

#[test]
fn another_texture_a_flat_window_or_an_occluder_fail() {
    let a = texture(1);
    let p = Vec2::new(48.0, 48.0);
    let template = Patch::sample(&a, p, 7).unwrap();
    let options = AppearanceOptions::default();
    // An unrelated texture: NCC near 0 (a 15 x 15 window of a texture with a correlation
    // length of a few pixels holds some 20 independent samples, so |NCC| below ~0.5).
    let other = fit_affine(&template, &LkImage::new(&texture(2)), p, Mat2::IDENTITY, &options);
    assert!(!other.passes(&options) && other.dissimilarity > 0.5, "{other:?}");
    // A flat window: no variance, dissimilarity 1 exactly, the normal equations singular.
    let flat = GrayImage::from_fn(W, H, |_, _| 0.3);
    let fit = fit_affine(&template, &LkImage::new(&flat), p, Mat2::IDENTITY, &options);
    assert!(
        !fit.converged && fit.dissimilarity == 1.0 && !fit.passes(&options),
        "{fit:?}"
    );
    // A flat dark square over the right half of the window (x > p.x): 1 - NCC about
    // 1 - sqrt(1 - f) for a covered fraction f = 0.47 (7 of 15 columns), 0.27, or more as the
    // grey level differs from the window's mean.
    let occluded = GrayImage::from_fn(W, H, |x, y| {
        if x as f32 > p.x && (y as f32 - p.y).abs() < 20.0 {
            0.05
        } else {
            a.get(x, y)
        }
    });
    let fit = fit_affine(&template, &LkImage::new(&occluded), p, Mat2::IDENTITY, &options);
    println!(
        "half occluded: 1 - NCC {:.3}, det M {:.3}",
        fit.dissimilarity,
        fit.matrix.determinant()
    );
    assert!(!fit.passes(&options), "{fit:?}");
    // Not finite or empty inputs: no panic, a failing check.
    assert!(Patch::sample(&a, Vec2::NAN, 7).is_none());
    assert!(Patch::sample(&GrayImage::new(0, 0), p, 7).is_none());
    let fit = fit_affine(
        &template,
        &LkImage::new(&a),
        Vec2::new(f32::INFINITY, 0.0),
        Mat2::IDENTITY,
        &options,
    );
    assert!(!fit.passes(&options));
}

#[test]
fn ncc_is_one_for_an_affine_grey_change_and_zero_without_variance() {
    let a = [0.1, 0.5, 0.3, 0.9];
    let b = a.map(|v| 0.2 + 0.5 * v);
    assert!((ncc(&a, &b) - 1.0).abs() < 1e-6);
    assert!((ncc(&a, &a.map(|v| 1.0 - v)) + 1.0).abs() < 1e-6);
    assert_eq!(ncc(&a, &[0.4; 4]), 0.0);
    assert_eq!(ncc(&[], &[]), 0.0);
}
