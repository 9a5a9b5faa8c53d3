//! Tests of [`super`] (the median filter), kept in their own file.

use super::*;

/// Deterministic pseudo-random numbers in `[0, 1)` (64-bit LCG, top 24 bits).
fn lcg(seed: u64) -> impl FnMut() -> f32 {
    let mut s = seed;
    move || {
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (s >> 40) as f32 / (1u64 << 24) as f32
    }
}

fn random_8bit(w: usize, h: usize, seed: u64) -> GrayImage {
    let mut rnd = lcg(seed);
    GrayImage::from_fn(w, h, |_, _| ((rnd() * 256.0) as u32).min(255) as f32 / 255.0)
}

fn opts(radius_px: usize, border: Border, method: MedianMethod) -> MedianOptions {
    MedianOptions {
        radius_px,
        border,
        method,
        ..Default::default()
    }
}

#[test]
fn three_by_three_median_removes_a_salt_pixel() {
    let mut img = GrayImage::from_fn(5, 5, |_, _| 0.2);
    img.set(2, 2, 1.0);
    for method in [MedianMethod::Auto, MedianMethod::Histogram] {
        let out = median_filter(&img, &opts(1, Border::Reflect101, method));
        // Every window holds at most one salt value among 9: the median is the background,
        // exactly (the network returns one of the inputs; 0.2 is level 51 of 255).
        assert!(out.data.iter().all(|&v| v == 0.2), "{method:?}: {:?}", out.data);
    }
}

#[test]
fn literal_three_by_three_by_hand_with_two_borders() {
    // [[1, 2, 3], [4, 5, 6], [7, 8, 9]] / 10.
    let img = GrayImage::from_fn(3, 3, |x, y| (1 + x + 3 * y) as f32 / 10.0);
    let tenth = |k: u32| k as f32 / 10.0;
    // Eleven levels make k / 10 exact on the histogram path too.
    for method in [MedianMethod::Sort, MedianMethod::Histogram] {
        let o = MedianOptions {
            bins: 11,
            ..opts(1, Border::Reflect101, method)
        };
        let out = median_filter(&img, &o);
        // Centre: median of 1..9 is 5.
        assert_eq!(out.get(1, 1), tenth(5), "{method:?}");
        // Corner (0, 0), reflect-101 window [[5, 4, 5], [2, 1, 2], [5, 4, 5]]: sorted
        // 1 2 2 4 4 5 5 5 5, median 4.
        assert_eq!(out.get(0, 0), tenth(4), "{method:?}");
        // Replicate window [[1, 1, 2], [1, 1, 2], [4, 4, 5]]: 1 1 1 1 2 2 4 4 5, median 2.
        let rep = median_filter(
            &img,
            &MedianOptions {
                border: Border::Replicate,
                ..o
            },
        );
        assert_eq!(rep.get(0, 0), tenth(2), "{method:?}");
        // Constant 0 window [[0, 0, 0], [0, 1, 2], [0, 4, 5]]: median 0.
        let zero = median_filter(
            &img,
            &MedianOptions {
                border: Border::Constant(0.0),
                ..o
            },
        );
        assert_eq!(zero.get(0, 0), 0.0, "{method:?}");
    }
}

#[test]
fn straight_edges_are_preserved_exactly() {
    // A vertical and a horizontal step: every window centred on one side holds a majority
    // of that side's value, so the median keeps the edge in place to the bit.
    let vertical = GrayImage::from_fn(20, 12, |x, _| if x < 9 { 0.1 } else { 0.9 });
    let horizontal = GrayImage::from_fn(12, 20, |_, y| if y < 11 { 0.3 } else { 0.7 });
    for img in [&vertical, &horizontal] {
        for (r, method) in [
            (1, MedianMethod::Auto),
            (2, MedianMethod::Auto),
            (3, MedianMethod::Sort),
        ] {
            let out = median_filter(img, &opts(r, Border::Reflect101, method));
            assert_eq!(out.data, img.data, "r = {r}");
        }
        // The histogram path returns levels: compare with the quantised input.
        let quantised = img.map(|v| (v * 255.0).round() / 255.0);
        for r in [3, 7] {
            let out = median_filter(img, &opts(r, Border::Reflect101, MedianMethod::Histogram));
            assert_eq!(out.data, quantised.data, "r = {r}");
        }
    }
}

#[test]
fn histogram_path_equals_sorting_on_8_bit_images() {
    let img = random_8bit(61, 47, 7);
    let borders = [
        Border::Reflect101,
        Border::Replicate,
        Border::Wrap,
        Border::Constant(100.0 / 255.0),
    ];
    for r in [1, 2, 3, 7] {
        for border in borders {
            let sorted = median_filter(&img, &opts(r, border, MedianMethod::Sort));
            let hist = median_filter(&img, &opts(r, border, MedianMethod::Histogram));
            // Bit-exact: quantising k / 255 to 256 levels and back is the identity.
            assert_eq!(sorted.data, hist.data, "r = {r}, {border:?}");
        }
    }
    // A window wider than the image (r = 40 on 61 x 47) still agrees.
    let sorted = median_filter(&img, &opts(40, Border::Reflect101, MedianMethod::Sort));
    let auto = median_filter(&img, &opts(40, Border::Reflect101, MedianMethod::Auto));
    assert_eq!(sorted.data, auto.data);
}

#[test]
fn networks_select_the_median_of_every_zero_one_input() {
    // The 0-1 principle: a min/max network selects rank k of every input iff it does of
    // every 0/1 input; the median of 0/1 values is 1 iff more than half are 1.
    // 3x3 through the filter itself: pattern p (9 bits) fills columns 3p..3p + 2 of a
    // 3-row image, and output (3p + 1, 1) reads exactly that block.
    let img = GrayImage::from_fn(3 * 512, 3, |x, y| ((x / 3) >> (3 * y + x % 3) & 1) as f32);
    let out = median_filter(&img, &MedianOptions::default());
    for p in 0..512usize {
        let want = if p.count_ones() > 4 { 1.0 } else { 0.0 };
        assert_eq!(out.get(3 * p + 1, 1), want, "pattern {p:09b}");
    }
    // 5x5: the network alone, bit-sliced, 64 inputs per word: input i sets value v to bit v
    // of i.
    let low_masks = [
        0xAAAA_AAAA_AAAA_AAAAu64,
        0xCCCC_CCCC_CCCC_CCCC,
        0xF0F0_F0F0_F0F0_F0F0,
        0xFF00_FF00_FF00_FF00,
        0xFFFF_0000_FFFF_0000,
        0xFFFF_FFFF_0000_0000,
    ];
    let mut bits = [0u64; 25];
    for word in 0..1usize << 19 {
        for (v, b) in bits.iter_mut().enumerate() {
            *b = if v < 6 {
                low_masks[v]
            } else if (word >> (v - 6)) & 1 == 1 {
                u64::MAX
            } else {
                0
            };
        }
        for &(lo, hi) in &MEDIAN25 {
            let (a, b) = (bits[lo as usize], bits[hi as usize]);
            bits[lo as usize] = a & b;
            bits[hi as usize] = a | b;
        }
        let high_ones = word.count_ones();
        let expected = (0..64u32)
            .filter(|lane| lane.count_ones() + high_ones > 12)
            .fold(0u64, |acc, lane| acc | 1 << lane);
        assert_eq!(bits[12], expected, "word {word}");
    }
}

#[test]
fn networks_equal_a_plain_sort_on_arbitrary_floats() {
    // Values that are not 8-bit levels, negative and above 1: the network path is exact.
    let mut rnd = lcg(3);
    let img = GrayImage::from_fn(70, 9, |_, _| rnd() * 3.0 - 1.0);
    for r in [1usize, 2] {
        let out = median_filter(&img, &opts(r, Border::Reflect101, MedianMethod::Auto));
        for y in 0..img.height {
            for x in 0..img.width {
                let mut window: Vec<f32> = (-(r as isize)..=r as isize)
                    .flat_map(|dy| (-(r as isize)..=r as isize).map(move |dx| (dx, dy)))
                    .map(|(dx, dy)| img.get_border(x as isize + dx, y as isize + dy, Border::Reflect101))
                    .collect();
                window.sort_by(f32::total_cmp);
                assert_eq!(out.get(x, y), window[window.len() / 2], "r = {r} at ({x}, {y})");
            }
        }
    }
}

#[test]
fn histogram_error_is_within_half_a_level() {
    // Continuous values with 64 bins: quantisation is monotone, so the result is the
    // quantised true median, within half a level (0.5 / 63) plus f32 rounding.
    let mut rnd = lcg(11);
    let img = GrayImage::from_fn(40, 30, |_, _| rnd());
    let exact = median_filter(&img, &opts(3, Border::Reflect101, MedianMethod::Sort));
    let coarse = median_filter(
        &img,
        &MedianOptions {
            bins: 64,
            ..opts(3, Border::Reflect101, MedianMethod::Histogram)
        },
    );
    let worst = exact.max_abs_diff(&coarse);
    assert!(worst <= 0.5 / 63.0 + 1e-6, "worst {worst}");
    assert!(worst > 0.1 / 63.0, "the test should exercise quantisation: {worst}");
}

#[test]
fn salt_and_pepper_noise_is_removed() {
    // Flat rectangles (8-bit levels) with 10 % of the pixels set to 0 or 1.
    let clean = GrayImage::from_fn(96, 80, |x, y| {
        let level = if (20..60).contains(&x) && (15..50).contains(&y) {
            200
        } else {
            60
        };
        level as f32 / 255.0 + if x > 70 { 40.0 / 255.0 } else { 0.0 }
    });
    let mut rnd = lcg(5);
    let noisy = GrayImage::from_fn(clean.width, clean.height, |x, y| {
        let (u, v) = (rnd(), clean.get(x, y));
        if u < 0.05 {
            0.0
        } else if u < 0.10 {
            1.0
        } else {
            v
        }
    });
    let bad = |img: &GrayImage| {
        let n = img
            .data
            .iter()
            .zip(&clean.data)
            .filter(|(a, b)| (*a - *b).abs() > 1.5 / 255.0)
            .count();
        n as f32 / img.data.len() as f32
    };
    assert!(bad(&noisy) > 0.08, "noise level {}", bad(&noisy));
    // A flat-region pixel stays wrong only if at least 5 of its 9 window pixels are noisy
    // (probability 9e-4 at 10 %); straight edges are kept, rectangle corners are rounded
    // (a few pixels). So under 1 % must remain wrong; at r = 3 (25 of 49 noisy: ~1e-12)
    // only the rounded corners do.
    let r1 = median_filter(&noisy, &MedianOptions::default());
    assert!(bad(&r1) < 0.01, "r = 1 leaves {}", bad(&r1));
    let r3 = median_filter(&noisy, &opts(3, Border::Reflect101, MedianMethod::Auto));
    assert!(bad(&r3) < 0.01, "r = 3 leaves {}", bad(&r3));
}

#[test]
fn odd_input_does_not_panic() {
    let all = [MedianMethod::Auto, MedianMethod::Sort, MedianMethod::Histogram];
    for method in all {
        for r in [0, 1, 2, 3, 9] {
            let o = opts(r, Border::Reflect101, method);
            assert!(median_filter(&GrayImage::new(0, 0), &o).data.is_empty());
            assert!(median_filter(&GrayImage::new(0, 5), &o).data.is_empty());
            let level = 51.0 / 255.0;
            assert_eq!(
                median_filter(&GrayImage::from_fn(1, 1, |_, _| level), &o).data,
                vec![level]
            );
            for border in [
                Border::Reflect101,
                Border::Reflect,
                Border::Replicate,
                Border::Wrap,
                Border::Constant(2.0),
            ] {
                let mut img = random_8bit(3, 2, 1);
                img.set(1, 1, f32::NAN);
                let out = median_filter(&img, &MedianOptions { border, ..o });
                assert_eq!(out.data.len(), 6);
            }
        }
    }
    // A window far larger than the image reads reflected copies over and over.
    let out = median_filter(&random_8bit(4, 3, 2), &opts(200, Border::Replicate, MedianMethod::Auto));
    assert_eq!(out.data.len(), 12);
}
