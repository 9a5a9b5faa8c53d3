//! Tests of [`super`] (Horn-Schunck), on the exact image pairs of the dense-LK tests.

use super::*;
use crate::vision::dense_lk::tests::{MARGIN, W, centre, pair, rotated, translated, with_flat_disk, zoomed};
use crate::vision::dense_lk::{DenseLkOptions, dense_lucas_kanade_detailed};
use glam::Vec2;

#[test]
fn sub_pixel_translation_is_recovered() {
    // A constant flow has zero smoothness cost, and after warping the data term vanishes at
    // the truth too: the truth is the minimiser, up to bilinear interpolation error (< 1 %
    // of the signal for wavelengths >= 8 px) and the unconverged remainder of the Jacobi
    // iteration (changes below 1e-3 px per iteration). Bound 0.1 px, as for dense LK.
    let (a, b, truth) = translated(1, Vec2::new(1.3, -0.7));
    let epe = horn_schunck(&a, &b, &HornSchunckOptions::default()).mean_epe_inside(&truth, MARGIN);
    assert!(epe < 0.1, "mean EPE {epe} px");
}

#[test]
fn six_pixel_motion_needs_the_pyramid() {
    // 6 px is beyond the linearisation's reach at full resolution (wavelengths from 8 px),
    // 0.75 px at 1/8 scale.
    let (a, b, truth) = translated(2, Vec2::new(6.0, -4.5));
    let epe = horn_schunck(&a, &b, &HornSchunckOptions::default()).mean_epe_inside(&truth, MARGIN);
    assert!(epe < 0.1, "pyramid: mean EPE {epe} px");
    let single = HornSchunckOptions {
        levels: 1,
        ..HornSchunckOptions::default()
    };
    let epe1 = horn_schunck(&a, &b, &single).mean_epe_inside(&truth, MARGIN);
    assert!(epe1 > 1.0, "single level: mean EPE {epe1} px (should fail)");
}

#[test]
fn rotation_and_zoom_are_recovered() {
    // Rotation and zoom fields are affine: the paper's discrete Laplacian (u_bar - u) of an
    // affine field is zero, so away from the border (where the replicated edge bends the
    // field) smoothness does not bias the solution. Bound 0.15 px as for dense LK.
    let (a, b, truth) = rotated(3, 3f32.to_radians());
    let epe = horn_schunck(&a, &b, &HornSchunckOptions::default()).mean_epe_inside(&truth, MARGIN);
    assert!(epe < 0.15, "rotation: mean EPE {epe} px");
    let (a, b, truth) = zoomed(4, 1.04);
    let epe = horn_schunck(&a, &b, &HornSchunckOptions::default()).mean_epe_inside(&truth, MARGIN);
    assert!(epe < 0.15, "zoom: mean EPE {epe} px");
}

#[test]
fn flat_region_is_filled_in_by_smoothness() {
    // The flat disk of the dense-LK test: there Ix = Iy = 0, dense LK marks the centre
    // ill-conditioned, and Horn-Schunck's update is the neighbourhood average, so the disk
    // takes the rim's flow, the translation. Bound 0.25 px as for dense LK's fill.
    let m = Vec2::new(1.3, -0.7);
    let f = with_flat_disk(5, 16.0, 22.0);
    let (a, b, truth) = pair(&f, |p| p + m, |q| q - m);
    let lk = dense_lucas_kanade_detailed(&a, &b, &DenseLkOptions::default());
    let c = centre();
    let centre_index = c.y.round() as usize * W + c.x.round() as usize;
    assert!(lk.min_eigenvalue[centre_index] < DenseLkOptions::default().min_eigenvalue);
    let epe = horn_schunck(&a, &b, &HornSchunckOptions::default()).endpoint_errors(&truth);
    let inside: Vec<f32> = (0..epe.len())
        .filter(|&i| Vec2::new((i % W) as f32, (i / W) as f32).distance(c) < 12.0)
        .map(|i| epe[i])
        .collect();
    let mean = inside.iter().sum::<f32>() / inside.len() as f32;
    assert!(mean < 0.25, "flat disk: mean EPE {mean} px");
}

#[test]
fn neighbourhood_average_keeps_affine_fields() {
    // The 1/6, 1/12 weights sum to 1 and are symmetric: an affine field is its own average
    // inside the image.
    let (w, h) = (5, 4);
    let p: Vec<f32> = (0..w * h)
        .map(|i| 0.3 * (i % w) as f32 - 0.7 * (i / w) as f32 + 2.0)
        .collect();
    assert!((average(&p, w, h, 2, 1) - p[w + 2]).abs() < 1e-5);
}

#[test]
fn identical_images_give_zero_flow() {
    let (a, _, _) = translated(7, Vec2::ZERO);
    let f = horn_schunck(&a, &a, &HornSchunckOptions::default());
    assert!(f.max_magnitude() < 1e-6);
}
