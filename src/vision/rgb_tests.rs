//! Tests of [`super`] (the colour image and its resampling), kept in their own file.

use super::*;
use crate::random::RandomStream;

fn noise(w: usize, h: usize, seed: u64) -> RgbImage32 {
    let mut r = RandomStream::seeded(seed);
    RgbImage32::from_fn(w, h, |_, _| [r.next_f32(), r.next_f32(), r.next_f32()])
}

#[test]
fn eight_bit_values_are_scaled_by_1_over_255_without_srgb_decoding() {
    let img = RgbImage32::from_rgb8_raw(2, 1, &[0, 51, 255, 128, 1, 2]);
    assert_eq!(img.get(0, 0), [0.0, 0.2, 1.0]);
    assert_eq!(img.get(1, 0), [128.0 / 255.0, 1.0 / 255.0, 2.0 / 255.0]);
    let g = GrayImage::from_vec(1, 1, vec![0.25]);
    assert_eq!(RgbImage32::from_gray(&g).data, vec![[0.25; 3]]);
}

#[test]
fn resize_to_the_same_size_and_an_unscaled_crop_are_the_identity() {
    let img = noise(13, 9, 1);
    assert_eq!(img.resize(13, 9), img);
    // A box over the whole image at its own size samples every pixel centre exactly.
    assert_eq!(img.crop_resized(0.0, 0.0, 13.0, 9.0, 13, 9, false), img);
    // A shifted box of whole pixels: output (u, v) is input (2 + u, 3 + v).
    let crop = img.crop_resized(2.0, 3.0, 4.0, 5.0, 4, 5, false);
    for v in 0..5 {
        for u in 0..4 {
            assert_eq!(crop.get(u, v), img.get(2 + u, 3 + v));
        }
    }
}

#[test]
fn crop_flip_mirrors_and_a_box_past_the_border_replicates_the_edge() {
    let img = noise(8, 6, 2);
    let flipped = img.crop_resized(0.0, 0.0, 8.0, 6.0, 8, 6, true);
    for y in 0..6 {
        for x in 0..8 {
            assert_eq!(flipped.get(x, y), img.get(7 - x, y));
        }
    }
    // Box 5 px left of the image and 3 px into it: the first 5 columns read column 0.
    let crop = img.crop_resized(-5.0, 0.0, 8.0, 6.0, 8, 6, false);
    for y in 0..6 {
        for x in 0..8 {
            assert_eq!(crop.get(x, y), img.get(x.saturating_sub(5), y));
        }
    }
}

#[test]
fn resizing_keeps_a_linear_ramp_and_a_constant() {
    // Gaussian prefiltering (symmetric) and linear interpolation both reproduce a linear
    // function exactly away from the border (the kernel, radius ceil(3 sigma) = 3 input px
    // at a 3x shrink, must not reach the replicated edge): only f32 rounding remains, about
    // 1e-6 on values of order 1 summed over ~14 taps.
    let ramp = RgbImage32::from_fn(96, 60, |x, y| [0.01 * x as f32, 0.015 * y as f32, 0.5]);
    for (w, h) in [(32, 20), (150, 90), (41, 27)] {
        let out = ramp.resize(w, h);
        let (sx, sy) = (96.0 / w as f64, 60.0 / h as f64);
        for v in 0..h {
            for u in 0..w {
                let x = (u as f64 + 0.5) * sx - 0.5;
                let y = (v as f64 + 0.5) * sy - 0.5;
                let margin = 3.0 * sx.max(sy) + 2.0;
                if x < margin || y < margin || x > 95.0 - margin || y > 59.0 - margin {
                    continue;
                }
                let p = out.get(u, v);
                assert!((p[0] as f64 - 0.01 * x).abs() < 1e-5, "{w}x{h} ({u}, {v}) {p:?}");
                assert!((p[1] as f64 - 0.015 * y).abs() < 1e-5, "{w}x{h} ({u}, {v}) {p:?}");
                assert!((p[2] - 0.5).abs() < 1e-6);
            }
        }
    }
}

#[test]
fn shrinking_filters_out_what_the_output_grid_cannot_hold() {
    // White noise (uniform, std 1/sqrt(12) = 0.289) shrunk 4x: plain point sampling would
    // keep that std; the prefilter of sigma (4 - 1) / 2 = 1.5 px keeps
    // sqrt(sum g^2) = 1 / sqrt(4 pi sigma^2) = 0.19 of it, linear interpolation (halfway
    // between pixels at this scale) a little less. So the std must fall below 0.25 x.
    let img = noise(256, 256, 3);
    let small = img.resize(64, 64);
    let std = |im: &RgbImage32| {
        let v: Vec<f64> = im.data.iter().map(|p| p[0] as f64).collect();
        let m = v.iter().sum::<f64>() / v.len() as f64;
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len() as f64).sqrt()
    };
    let ratio = std(&small) / std(&img);
    assert!(ratio < 0.25 && ratio > 0.05, "std ratio {ratio}");
    // The mean is kept (normalised kernels): within 3 standard errors of the input's.
    let mean = |im: &RgbImage32| im.data.iter().map(|p| p[1] as f64).sum::<f64>() / im.data.len() as f64;
    assert!((mean(&small) - mean(&img)).abs() < 0.01);
}

#[test]
fn parallel_and_serial_resampling_agree() {
    // 320 x 240 output takes the rayon path, 40 x 30 the serial one; the same crop computed
    // both ways (one as a resize of the other) must agree to f32 rounding.
    let img = noise(400, 300, 4);
    let big = img.crop_resized(10.0, 20.0, 300.0, 200.0, 300, 200, false);
    let small = img.crop_resized(10.0, 20.0, 30.0, 20.0, 30, 20, false);
    for v in 0..20 {
        for u in 0..30 {
            assert_eq!(big.get(u, v), small.get(u, v));
        }
    }
}

#[test]
fn degenerate_boxes_give_black_images_of_the_output_size() {
    let img = noise(8, 8, 5);
    let out = img.crop_resized(0.0, 0.0, 0.0, 4.0, 5, 6, false);
    assert_eq!((out.width, out.height), (5, 6));
    assert!(out.data.iter().all(|p| *p == [0.0; 3]));
    let out = img.crop_resized(f64::NAN, 0.0, 4.0, 4.0, 3, 3, false);
    assert!(out.data.iter().all(|p| *p == [0.0; 3]));
    assert_eq!(img.resize(0, 3).data.len(), 0);
}
