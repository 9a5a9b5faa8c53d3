//! Tests of [`super`] (linear filters), kept in their own file.

use super::*;

/// Every border mode (the constant one at 0.7).
const ALL_BORDERS: [Border; 5] = [
    Border::Reflect101,
    Border::Reflect,
    Border::Replicate,
    Border::Wrap,
    Border::Constant(0.7),
];

fn literal(w: usize, rows: &[f32]) -> GrayImage {
    GrayImage::from_vec(w, rows.len() / w, rows.to_vec())
}

#[test]
fn correlation_and_convolution_of_an_impulse_by_hand() {
    // An impulse correlated with a kernel gives the kernel rotated by 180 degrees;
    // convolved, the kernel itself (the definitions of section 2.1).
    let mut img = GrayImage::new(5, 5);
    img.set(2, 2, 1.0);
    let k = Kernel::from_rows(&[&[1.0, 2.0, 3.0], &[4.0, 5.0, 6.0], &[7.0, 8.0, 9.0]]);
    let c = correlate(&img, &k, Border::Constant(0.0));
    let v = convolve(&img, &k, Border::Constant(0.0));
    for (ky, kx) in (0..3).flat_map(|a| (0..3).map(move |b| (a, b))) {
        assert_eq!(v.get(1 + kx, 1 + ky), k.data[ky * 3 + kx]);
        assert_eq!(c.get(1 + kx, 1 + ky), k.data[(2 - ky) * 3 + (2 - kx)]);
    }
}

#[test]
fn box_filter_of_a_literal_image_with_reflect_101() {
    // Row [0, 3, 6, 9] reflected-101 is [3 | 0 3 6 9 | 6]: 3-tap means [2, 3, 6, 7].
    let img = literal(4, &[0.0, 3.0, 6.0, 9.0]);
    let row = correlate(&img, &Kernel::from_rows(&[&[1.0 / 3.0; 3]]), Border::Reflect101);
    for (a, b) in row.data.iter().zip([2.0, 3.0, 6.0, 7.0]) {
        assert!((a - b).abs() < 1e-6, "{a} vs {b}");
    }
    // A 3x3 box on a 3x3 literal with replicate: the centre is the plain mean.
    let img = literal(3, &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]);
    let b = box_filter(&img, 1, Border::Replicate);
    assert!((b.get(1, 1) - 5.0).abs() < 1e-6);
    // Corner (0, 0) with replicate sees [[1,1,2],[1,1,2],[4,4,5]]: mean 21/9.
    assert!((b.get(0, 0) - 21.0 / 9.0).abs() < 1e-6);
}

#[test]
fn sobel_of_a_ramp_is_eight_times_the_slope() {
    let img = GrayImage::from_fn(6, 5, |x, y| 0.5 * x as f32 + 0.25 * y as f32);
    let (gx, gy) = sobel(&img, Border::Reflect101);
    assert!((gx.get(2, 2) - 4.0).abs() < 1e-5);
    assert!((gy.get(2, 2) - 2.0).abs() < 1e-5);
    let (cx, cy) = gradient_central(&img, Border::Reflect101);
    assert!((cx.get(3, 2) - 0.5).abs() < 1e-6 && (cy.get(3, 2) - 0.25).abs() < 1e-6);
    let (m, o) = magnitude_orientation(&cx, &cy);
    assert!((m.get(3, 2) - 0.5f32.hypot(0.25)).abs() < 1e-6);
    assert!((o.get(3, 2) - 0.25f32.atan2(0.5)).abs() < 1e-6);
}

#[test]
fn separable_gaussian_equals_the_full_2d_gaussian() {
    let img = GrayImage::from_fn(23, 19, |x, y| ((x * 7 + y * 13) % 11) as f32 / 10.0);
    let k = gaussian_kernel(1.7, gaussian_radius(1.7));
    let full = correlate(&img, &Kernel::outer(&k, &k), Border::Reflect101);
    let sep = gaussian_blur(&img, 1.7, Border::Reflect101);
    let worst = full.max_abs_diff(&sep);
    assert!(worst < 1e-5, "separable vs 2D: {worst}");
}

#[test]
fn one_pass_sobel_equals_the_two_kernels_for_every_border_mode() {
    let img = GrayImage::from_fn(7, 5, |x, y| ((x * 5 + y * 3) % 7) as f32 + 0.1 * (x * y) as f32);
    let kx = Kernel::from_rows(&[&[-1.0, 0.0, 1.0], &[-2.0, 0.0, 2.0], &[-1.0, 0.0, 1.0]]);
    let ky = Kernel::from_rows(&[&[-1.0, -2.0, -1.0], &[0.0, 0.0, 0.0], &[1.0, 2.0, 1.0]]);
    for border in ALL_BORDERS {
        let (gx, gy) = sobel(&img, border);
        let (ex, ey) = (correlate(&img, &kx, border), correlate(&img, &ky, border));
        let (worst_x, worst_y) = (gx.max_abs_diff(&ex), gy.max_abs_diff(&ey));
        assert!(worst_x < 1e-4 && worst_y < 1e-4, "{border:?}: {worst_x}, {worst_y}");
    }
}

#[test]
fn separable_passes_equal_the_2d_correlation_for_every_border_mode() {
    // An asymmetric kernel wider than the image's height, so the columns read far outside.
    let img = GrayImage::from_fn(9, 4, |x, y| ((x * 5 + y * 3) % 7) as f32 - 2.0);
    let (row, column) = ([0.5, -1.0, 2.0, 0.25, 1.5], [1.0, 0.0, -2.0, 3.0, 0.5, 0.0, 1.0]);
    for border in ALL_BORDERS {
        let full = correlate(&img, &Kernel::outer(&column, &row), border);
        let sep = correlate_separable(&img, &row, &column, border);
        let worst = full.max_abs_diff(&sep);
        assert!(worst < 1e-4, "{border:?}: {worst}");
    }
}

#[test]
fn gaussian_of_sigma_twice_is_one_gaussian_of_sigma_sqrt_2() {
    // The course's property (definition 2.6), on an impulse, whose blur is the kernel
    // itself. Both sides use kernels cut at ceil(3 sigma) and renormalised, which drops up
    // to 0.27 % of each axis's mass and reshapes the result by up to 0.33 % of its peak
    // (computed for sigma = 1 ... 3): the bound is 0.5 % of the peak.
    for sigma in [1.0f32, 2.0, 3.0] {
        let mut impulse = GrayImage::new(61, 61);
        impulse.set(30, 30, 1.0);
        let twice = gaussian_blur(
            &gaussian_blur(&impulse, sigma, Border::Constant(0.0)),
            sigma,
            Border::Constant(0.0),
        );
        let once = gaussian_blur(&impulse, sigma * std::f32::consts::SQRT_2, Border::Constant(0.0));
        let peak = once.get(30, 30);
        let worst = twice.max_abs_diff(&once);
        assert!(worst <= 0.005 * peak, "sigma {sigma}: {worst} vs peak {peak}");
        // The variance adds: 2 sigma^2 (less the truncation's 2.7 %) along each axis.
        let var: f32 = (0..61)
            .map(|x| twice.get(x, 30) * (x as f32 - 30.0).powi(2))
            .sum::<f32>()
            / (0..61).map(|x| twice.get(x, 30)).sum::<f32>();
        assert!(
            (var / (2.0 * sigma * sigma) - 1.0).abs() < 0.03,
            "sigma {sigma}: variance {var}"
        );
    }
}

#[test]
fn linear_filters_are_linear_and_shift_invariant() {
    let f1 = GrayImage::from_fn(20, 16, |x, y| ((x * 7 + y * 3) % 11) as f32 / 10.0);
    let f2 = GrayImage::from_fn(20, 16, |x, y| ((x * x + 5 * y) % 13) as f32 / 12.0);
    let k = Kernel::from_rows(&[&[0.5, -1.0, 0.25], &[2.0, 0.0, -0.5], &[0.1, 0.3, 1.0]]);
    let (a, b) = (0.7f32, -1.3f32);
    let combo = GrayImage::from_vec(
        20,
        16,
        f1.data.iter().zip(&f2.data).map(|(p, q)| a * p + b * q).collect(),
    );
    for border in [Border::Reflect101, Border::Wrap, Border::Constant(0.0)] {
        let lhs = correlate(&combo, &k, border);
        let (g1, g2) = (correlate(&f1, &k, border), correlate(&f2, &k, border));
        for ((l, p), q) in lhs.data.iter().zip(&g1.data).zip(&g2.data) {
            assert!((l - (a * p + b * q)).abs() < 1e-5, "{border:?}: linearity");
        }
    }
    // Shift invariance: with a wrapped border, filtering a cyclically shifted image is the
    // shifted filtered image, exactly (the same sums in the same order).
    let shift = |img: &GrayImage, dx: usize, dy: usize| {
        GrayImage::from_fn(img.width, img.height, |x, y| {
            img.get((x + img.width - dx) % img.width, (y + img.height - dy) % img.height)
        })
    };
    for filtered in [
        |i: &GrayImage| gaussian_blur(i, 1.3, Border::Wrap),
        |i: &GrayImage| sobel(i, Border::Wrap).0,
        |i: &GrayImage| box_filter(i, 2, Border::Wrap),
    ] {
        let a = filtered(&shift(&f1, 5, 3));
        let b = shift(&filtered(&f1), 5, 3);
        assert_eq!(a.data, b.data);
    }
    let a = convolve(&shift(&f1, 4, 7), &k, Border::Wrap);
    let b = shift(&convolve(&f1, &k, Border::Wrap), 4, 7);
    assert!(a.max_abs_diff(&b) < 1e-6);
}

#[test]
fn gaussian_kernel_is_normalised_and_has_the_right_variance() {
    let k = gaussian_kernel(2.0, 12);
    let sum: f32 = k.iter().sum();
    let var: f32 = k.iter().enumerate().map(|(i, w)| w * (i as f32 - 12.0).powi(2)).sum();
    assert!((sum - 1.0).abs() < 1e-6);
    assert!((var - 4.0).abs() < 1e-3, "variance {var}");
}
