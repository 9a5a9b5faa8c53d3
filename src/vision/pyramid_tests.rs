//! Tests of [`super`] (Gaussian and Laplacian pyramids), kept in their own file.

use super::*;

fn row(values: &[f32]) -> GrayImage {
    GrayImage::from_vec(values.len(), 1, values.to_vec())
}

fn assert_close(got: &[f32], want: &[f32], tol: f32) {
    assert_eq!(got.len(), want.len(), "{got:?} vs {want:?}");
    for (g, w) in got.iter().zip(want) {
        assert!((g - w).abs() <= tol, "{got:?} vs {want:?}");
    }
}

#[test]
fn pyr_down_of_a_constant_is_the_constant() {
    let borders = [
        Border::Reflect101,
        Border::Reflect,
        Border::Replicate,
        Border::Wrap,
        Border::Constant(0.3),
    ];
    for (w, h) in [(1, 1), (2, 1), (7, 5), (8, 6), (13, 1), (1, 9)] {
        for border in borders {
            let out = pyr_down(&GrayImage::from_fn(w, h, |_, _| 0.3), border);
            assert_eq!((out.width, out.height), (w.div_ceil(2), h.div_ceil(2)));
            // Weights summing to 1 on equal values: f32 rounding only.
            assert!(out.data.iter().all(|v| (v - 0.3).abs() < 1e-6), "{w}x{h} {border:?}");
        }
    }
}

#[test]
fn pyr_down_rows_by_hand() {
    // One row: the vertical pass reads the row itself five times (weights sum to 1).
    let down = |v: &[f32]| pyr_down(&row(v), Border::Reflect101).data;
    // Impulse of 16 at x = 4: outputs at x = 0, 2, 4, 6 see it with weights 0, 1, 6, 1.
    assert_close(
        &down(&[0.0, 0.0, 0.0, 0.0, 16.0, 0.0, 0.0, 0.0]),
        &[0.0, 1.0, 6.0, 1.0],
        1e-6,
    );
    // Impulse at x = 1: output 0 reads x = -1 (reflected to 1) and 1 with weight 4 each.
    assert_close(
        &down(&[0.0, 16.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]),
        &[8.0, 4.0, 0.0, 0.0],
        1e-6,
    );
    // Ramp 0..=6 (odd width, 4 outputs): x = 0 reads [2 1 0 1 2] -> 12/16; x = 6 reads
    // [4 5 6 5 4] -> 84/16; inside, a ramp is its own average.
    assert_close(
        &down(&[0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0]),
        &[0.75, 2.0, 4.0, 5.25],
        1e-6,
    );
    // Replicate at the left instead reads [0 0 0 1 2]: (4 * 1 + 2) / 16.
    let rep = pyr_down(&row(&[0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0]), Border::Replicate).data;
    assert_close(&rep[..1], &[6.0 / 16.0], 1e-6);
    // The same filter runs down columns: a transposed row gives the transposed result.
    let column = GrayImage::from_vec(1, 8, vec![0.0, 0.0, 0.0, 0.0, 16.0, 0.0, 0.0, 0.0]);
    assert_close(&pyr_down(&column, Border::Reflect101).data, &[0.0, 1.0, 6.0, 1.0], 1e-6);
}

#[test]
fn pyr_up_by_hand() {
    // [0, 8, 0] -> zeros injected [0 0 8 0 0 0], filtered by [1 4 6 4 1] / 8 with
    // reflect-101 on the 6-long grid: [2, 4, 6, 4, 1, 0]; each of the two rows the same.
    let up = pyr_up(&row(&[0.0, 8.0, 0.0]));
    assert_eq!((up.width, up.height), (6, 2));
    assert_close(up.row(0), &[2.0, 4.0, 6.0, 4.0, 1.0, 0.0], 1e-6);
    assert_close(up.row(1), &[2.0, 4.0, 6.0, 4.0, 1.0, 0.0], 1e-6);
    // To width 5: the 6-wide result cropped (OpenCV's pyrUp with an odd dstsize).
    let odd = pyr_up_to(&row(&[0.0, 8.0, 0.0]), 5, 1).unwrap();
    assert_close(&odd.data, &[2.0, 4.0, 6.0, 4.0, 1.0], 1e-6);
    // At the right end the reflected grid reads [.. 4 0 8 | 0 8]: 8 * 8 / 8 past the last
    // sample, (4 + 7 * 8) / 8 on it (cv2.pyrUp of [1, 2, 4, 8] gives [.., 6, 7.5, 8]).
    let end = pyr_up(&row(&[1.0, 2.0, 4.0, 8.0]));
    assert_close(end.row(0), &[1.25, 1.5, 2.125, 3.0, 4.25, 6.0, 7.5, 8.0], 1e-6);
    // Between samples the filter averages its two neighbours: a ramp is interpolated.
    let ramp = pyr_up(&row(&[0.0, 1.0, 2.0, 3.0]));
    assert_close(&ramp.row(0)[1..6], &[0.5, 1.0, 1.5, 2.0, 2.5], 1e-6);
    // Constants stay constant at every size, borders included.
    for (w, h, ow, oh) in [(1, 1, 1, 1), (1, 1, 2, 2), (3, 2, 6, 4), (3, 2, 5, 3), (4, 1, 7, 2)] {
        let up = pyr_up_to(&GrayImage::from_fn(w, h, |_, _| 0.7), ow, oh).unwrap();
        assert!(up.data.iter().all(|v| (v - 0.7).abs() < 1e-6), "{w}x{h} -> {ow}x{oh}");
    }
    // Sizes that no pyr_down could have come from are refused.
    let img = GrayImage::new(3, 2);
    assert!(pyr_up_to(&img, 7, 4).is_none() && pyr_up_to(&img, 6, 2).is_none());
}

#[test]
fn laplacian_pyramid_reconstructs_the_image() {
    let mut s = 9u64;
    let img = GrayImage::from_fn(37, 23, |_, _| {
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (s >> 40) as f32 / (1u64 << 24) as f32
    });
    let options = PyramidOptions {
        levels: 5,
        ..Default::default()
    };
    let pyramid = laplacian_pyramid(&img, &options);
    let sizes: Vec<(usize, usize)> = pyramid.levels.iter().map(|l| (l.width, l.height)).collect();
    assert_eq!(sizes, vec![(37, 23), (19, 12), (10, 6), (5, 3), (3, 2)]);
    let back = pyramid.reconstruct().unwrap();
    // Each level adds back exactly what was subtracted: f32 rounding of values below 2, a
    // few 1e-7 per level.
    let worst = back.max_abs_diff(&img);
    assert!(worst < 1e-5, "worst {worst}");
    // A constant has no detail: every band-pass level is (rounding) zero.
    let flat = laplacian_pyramid(&GrayImage::from_fn(20, 16, |_, _| 0.5), &options);
    for detail in &flat.levels[..flat.levels.len() - 1] {
        assert!(detail.data.iter().all(|v| v.abs() < 1e-6));
    }
    // Building stops at 1 x 1, and a 1-level pyramid is the image itself.
    let tiny = gaussian_pyramid(&GrayImage::new(3, 3), &PyramidOptions { levels: 9, ..options });
    assert_eq!(tiny.len(), 3);
    let one = laplacian_pyramid(&img, &PyramidOptions { levels: 0, ..options });
    assert_eq!(one.levels, vec![img.clone()]);
    assert_eq!(one.reconstruct().unwrap(), img);
}

#[test]
fn low_pass_before_subsampling_prevents_aliasing() {
    // Checkerboard of period 2 px: naive subsampling keeps only the dark squares (mean 0,
    // the true mean 0.5 is lost); the binomial's response at Nyquist is 0, so pyr_down
    // gives exactly the mean everywhere, borders included (reflect-101 keeps the pattern).
    let checker = GrayImage::from_fn(32, 24, |x, y| ((x + y) % 2) as f32);
    let down = pyr_down(&checker, Border::Reflect101);
    assert!(down.data.iter().all(|v| (v - 0.5).abs() < 1e-6));
    let naive = GrayImage::from_fn(16, 12, |x, y| checker.get(2 * x, 2 * y));
    assert!(naive.data.iter().all(|&v| v == 0.0));
    // Stripes just under Nyquist (0.469 cycles/px): naive subsampling folds them into a
    // strong 0.0625 cycles/px beat; pyr_down passes cos^4(pi f) = 9e-5 of the amplitude.
    let f = 15.0 / 32.0;
    let stripes = GrayImage::from_fn(128, 8, |x, _| {
        0.5 + 0.5 * (2.0 * std::f32::consts::PI * f * x as f32).cos()
    });
    let spread = |img: &GrayImage, xs: std::ops::Range<usize>| {
        let values: Vec<f32> = xs.map(|x| img.get(x, img.height / 2)).collect();
        values.iter().cloned().fold(f32::MIN, f32::max) - values.iter().cloned().fold(f32::MAX, f32::min)
    };
    let down = pyr_down(&stripes, Border::Reflect101);
    let naive = GrayImage::from_fn(64, 4, |x, y| stripes.get(2 * x, 2 * y));
    // Away from the borders (where reflection breaks the stripes' phase).
    assert!(spread(&down, 4..60) < 1e-3, "pyr_down spread {}", spread(&down, 4..60));
    assert!(spread(&naive, 4..60) > 0.9, "naive spread {}", spread(&naive, 4..60));
}

#[test]
fn empty_images_give_empty_levels() {
    let empty = GrayImage::new(0, 0);
    assert!(pyr_down(&empty, Border::Reflect101).data.is_empty());
    assert!(pyr_up(&empty).data.is_empty());
    let pyramid = laplacian_pyramid(&empty, &PyramidOptions::default());
    assert!(pyramid.reconstruct().unwrap().data.is_empty());
    assert_eq!(pyr_down(&GrayImage::new(5, 0), Border::Reflect101).width, 3);
}
