//! Tests of [`super`] (dense pyramidal Lucas-Kanade), and the image pairs with known flow that
//! the Horn-Schunck tests share.

use super::*;
use glam::Vec2;

/// Test image width, pixels.
pub(crate) const W: usize = 128;
/// Test image height, pixels.
pub(crate) const H: usize = 96;

/// A smooth random texture as a function of the continuous position (pixels): 40 plane waves
/// of random direction and phase, wavelengths log-uniform in 8 to 32 px (so no energy above a
/// quarter of the sampling rate: bilinear warping and the pyramid's filters see a band-limited
/// signal, like Gaussian-blurred noise), mean 0.5, standard deviation 0.12 grey. Being a
/// function, it can be evaluated at any moved position, so image pairs under any motion are
/// exact, not resampled.
pub(crate) fn texture(seed: u64) -> impl Fn(Vec2) -> f32 + Sync {
    let mut rng = crate::random::RandomStream::seeded(seed);
    let n = 40;
    let waves: Vec<(Vec2, f32)> = (0..n)
        .map(|_| {
            let wavelength = 8.0 * 4f32.powf(rng.next_f32());
            let angle = rng.next_f32() * std::f32::consts::TAU;
            let k = Vec2::new(angle.cos(), angle.sin()) * (std::f32::consts::TAU / wavelength);
            (k, rng.next_f32() * std::f32::consts::TAU)
        })
        .collect();
    let amp = 0.12 * (2.0 / n as f32).sqrt();
    move |p: Vec2| 0.5 + amp * waves.iter().map(|(k, phase)| (k.dot(p) + phase).cos()).sum::<f32>()
}

/// Images `A(p) = f(p)` and `B(q) = f(inverse(q))` of `W x H`, and the true flow
/// `forward(p) - p` at A's pixel centres (`forward` and `inverse` must be inverse maps).
pub(crate) fn pair(
    f: &(impl Fn(Vec2) -> f32 + Sync),
    forward: impl Fn(Vec2) -> Vec2,
    inverse: impl Fn(Vec2) -> Vec2,
) -> (GrayImage, GrayImage, FlowField) {
    let a = GrayImage::from_fn(W, H, |x, y| f(Vec2::new(x as f32, y as f32)));
    let b = GrayImage::from_fn(W, H, |x, y| f(inverse(Vec2::new(x as f32, y as f32))));
    let truth = FlowField::from_fn(W, H, |x, y| {
        let p = Vec2::new(x as f32, y as f32);
        let d = forward(p) - p;
        (d.x, d.y)
    });
    (a, b, truth)
}

/// A pair under the constant translation `m` (pixels).
pub(crate) fn translated(seed: u64, m: Vec2) -> (GrayImage, GrayImage, FlowField) {
    pair(&texture(seed), |p| p + m, |q| q - m)
}

/// The image centre, pixels.
pub(crate) fn centre() -> Vec2 {
    Vec2::new((W - 1) as f32 / 2.0, (H - 1) as f32 / 2.0)
}

/// A pair under a rotation by `angle_rad` (clockwise on screen, y down) about the centre.
pub(crate) fn rotated(seed: u64, angle_rad: f32) -> (GrayImage, GrayImage, FlowField) {
    let c = centre();
    let (r, r_inv) = (Vec2::from_angle(angle_rad), Vec2::from_angle(-angle_rad));
    pair(&texture(seed), |p| c + r.rotate(p - c), |q| c + r_inv.rotate(q - c))
}

/// A pair under a zoom by `scale` about the centre (divergent flow `(scale - 1)(p - c)`).
pub(crate) fn zoomed(seed: u64, scale: f32) -> (GrayImage, GrayImage, FlowField) {
    let c = centre();
    pair(&texture(seed), |p| c + scale * (p - c), |q| c + (q - c) / scale)
}

/// The texture with a flat grey disk (0.5) of radius `r0` about the centre, blended into the
/// texture by a smoothstep out to `r1`; the disk belongs to the moving surface.
pub(crate) fn with_flat_disk(seed: u64, r0: f32, r1: f32) -> impl Fn(Vec2) -> f32 + Sync {
    let f = texture(seed);
    let c = centre();
    move |p: Vec2| {
        let t = ((p.distance(c) - r0) / (r1 - r0)).clamp(0.0, 1.0);
        let t = t * t * (3.0 - 2.0 * t);
        0.5 + (f(p) - 0.5) * t
    }
}

/// Border margin excluded from the error means, pixels: pixels whose window (3 sigma = 9 px
/// at level 0, more at coarse levels) or whose motion reaches outside the image see replicated
/// edges instead of the texture, where no method can know the flow.
pub(crate) const MARGIN: usize = 16;

#[test]
fn sub_pixel_translation_is_recovered() {
    // (1.3, -0.7) px on a band-limited texture: brightness constancy holds exactly, so the
    // only errors are bilinear interpolation of B (wavelengths >= 8 px: below 1 % of the
    // signal) and the window's averaging of it; 0.1 px is the brief's bound, far above both.
    let m = Vec2::new(1.3, -0.7);
    let (a, b, truth) = translated(1, m);
    let flow = dense_lucas_kanade(&a, &b, &DenseLkOptions::default());
    let epe = flow.mean_epe_inside(&truth, MARGIN);
    assert!(epe < 0.1, "mean EPE {epe} px");
}

#[test]
fn six_pixel_motion_needs_the_pyramid() {
    // 6 px exceeds half the shortest wavelengths (8 px): one level locks onto wrong phases,
    // while at 1/8 scale the motion is 0.75 px and the coarse-to-fine chain recovers it.
    let m = Vec2::new(6.0, -4.5);
    let (a, b, truth) = translated(2, m);
    let flow = dense_lucas_kanade(&a, &b, &DenseLkOptions::default());
    let epe = flow.mean_epe_inside(&truth, MARGIN);
    assert!(epe < 0.1, "pyramid: mean EPE {epe} px");
    let single = DenseLkOptions {
        levels: 1,
        ..DenseLkOptions::default()
    };
    let epe1 = dense_lucas_kanade(&a, &b, &single).mean_epe_inside(&truth, MARGIN);
    assert!(epe1 > 1.0, "single level: mean EPE {epe1} px (should fail)");
}

#[test]
fn rotation_and_zoom_are_recovered() {
    // 3 degrees about the centre (up to 3.3 px at the corners) and a 4 % zoom (up to 2.5 px):
    // the flow varies across a window, by at most 0.05 px per px. A symmetric window averages
    // a linear field to its centre value, so the bias is of second order; the bound 0.15 px
    // allows for the non-linear brightness change over the window (rotation turns the
    // gradients by 3 degrees, the zoom stretches them by 4 %).
    let (a, b, truth) = rotated(3, 3f32.to_radians());
    let epe = dense_lucas_kanade(&a, &b, &DenseLkOptions::default()).mean_epe_inside(&truth, MARGIN);
    assert!(epe < 0.15, "rotation: mean EPE {epe} px");
    let (a, b, truth) = zoomed(4, 1.04);
    let epe = dense_lucas_kanade(&a, &b, &DenseLkOptions::default()).mean_epe_inside(&truth, MARGIN);
    assert!(epe < 0.15, "zoom: mean EPE {epe} px");
}

#[test]
fn flat_region_is_ill_conditioned_and_filled_from_around() {
    // A flat disk of radius 16 px (texture from 22 px) moving with the texture: at its centre
    // the 3 px window sees no gradient, so the min-eigenvalue rule applies; its flow comes
    // from the coarser levels (whose windows reach the texture) or the neighbours, both the
    // same translation. The disk's flow is the translation to within 0.25 px (the fill
    // averages flows of the disk's rim, whose windows are only partly textured).
    let m = Vec2::new(1.3, -0.7);
    let f = with_flat_disk(5, 16.0, 22.0);
    let (a, b, truth) = pair(&f, |p| p + m, |q| q - m);
    let opts = DenseLkOptions::default();
    let out = dense_lucas_kanade_detailed(&a, &b, &opts);
    let c = centre();
    let centre_index = c.y.round() as usize * W + c.x.round() as usize;
    assert!(out.min_eigenvalue[centre_index] < opts.min_eigenvalue);
    assert!(out.min_eigenvalue[MARGIN * W + MARGIN] > opts.min_eigenvalue);
    let epe = out.flow.endpoint_errors(&truth);
    let inside: Vec<f32> = (0..W * H)
        .filter(|&i| Vec2::new((i % W) as f32, (i / W) as f32).distance(c) < 12.0)
        .map(|i| epe[i])
        .collect();
    let mean = inside.iter().sum::<f32>() / inside.len() as f32;
    assert!(mean < 0.25, "flat disk: mean EPE {mean} px");
}

#[test]
fn result_is_deterministic_and_sizes_are_checked() {
    let (a, b, _) = translated(6, Vec2::new(0.5, 0.25));
    let opts = DenseLkOptions::default();
    assert_eq!(dense_lucas_kanade(&a, &b, &opts), dense_lucas_kanade(&a, &b, &opts));
    let small = GrayImage::new(10, 10);
    let z = dense_lucas_kanade(&a, &small, &opts);
    assert!(z.du.iter().chain(&z.dv).all(|&v| v == 0.0));
}
