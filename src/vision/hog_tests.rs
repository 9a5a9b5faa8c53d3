//! Tests of [`super`] (HOG), kept in their own file. The comparison with scikit-image itself
//! is scripts/hog_check.py.

use super::*;
use crate::random::RandomStream;

fn hard() -> HogOptions {
    HogOptions {
        interpolate: false,
        ..Default::default()
    }
}

fn noise(w: usize, h: usize, seed: u64) -> RgbImage32 {
    let mut r = RandomStream::seeded(seed);
    RgbImage32::from_fn(w, h, |_, _| [r.next_f32(), r.next_f32(), r.next_f32()])
}

/// A grey linear ramp `0.5 + k (x cos t + y sin t)`: every interior gradient is
/// `2 k (cos t, sin t)` (centred differences span two pixels), orientation `t` (y down).
fn ramp(w: usize, h: usize, theta_deg: f64, k: f64) -> RgbImage32 {
    let (s, c) = theta_deg.to_radians().sin_cos();
    let cx = w as f64 / 2.0;
    let cy = h as f64 / 2.0;
    RgbImage32::from_fn(w, h, |x, y| {
        let v = (0.5 + k * ((x as f64 - cx) * c + (y as f64 - cy) * s)) as f32;
        [v, v, v]
    })
}

/// The interior cells of a map of `cells_x` x `cells_y`: at least one cell from the border,
/// where the zeroed border gradients and (interpolating) the lost half-cell votes do not reach.
fn interior(cells: &HogCells) -> impl Iterator<Item = (usize, usize)> + '_ {
    (1..cells.cells_y - 1).flat_map(move |cy| (1..cells.cells_x - 1).map(move |cx| (cx, cy)))
}

#[test]
fn one_gradient_direction_fills_the_expected_bin() {
    // Hard binning: bins are [20 i, 20 (i + 1)) degrees, so 50 degrees is bin 2, 130 is 6,
    // 95 is 4, 10 is 0, and -30 (unsigned: 150) is 7. Every interior pixel votes 2 k, and a
    // cell is the mean over its 64 pixels, so the bin holds 2 k. Tolerance: the ramp's f32
    // values (~0.5, rounding 3e-8) perturb each gradient by ~6e-8 of 2 k = 0.02, i.e. 3e-6
    // relative; 1e-4 relative is far above that and far below any misplaced vote (1/64).
    let k = 0.01;
    for (theta, bin) in [(50.0, 2), (130.0, 6), (95.0, 4), (10.0, 0), (-30.0, 7)] {
        let cells = HogCells::compute(&ramp(48, 40, theta, k), &hard());
        for (cx, cy) in interior(&cells) {
            let h = cells.cell(cx, cy);
            for (o, &v) in h.iter().enumerate() {
                let expected = if o == bin { 2.0 * k } else { 0.0 };
                assert!(
                    (v as f64 - expected).abs() < 1e-4 * 2.0 * k,
                    "theta {theta}: cell ({cx}, {cy}) bin {o} = {v}, expected {expected}"
                );
            }
        }
    }
}

#[test]
fn interpolation_splits_a_direction_between_the_two_nearest_bin_centres() {
    // Bin centres at 10, 30, ..., 170 degrees. 55 degrees lies 5 past centre 50 (bin 2) and
    // 15 before 70 (bin 3), so bin 2 gets 0.75 and
    // bin 3 0.25. 175 wraps: 0.75 to bin 8 (170), 0.25 to bin 0 (190 = 10). 5 degrees: 0.75
    // to bin 0, 0.25 to bin 8. 50 is a centre: all in bin 2. Spatially, an interior cell's
    // bilinear weights sum to one cell area (8 per axis over its 16-pixel neighbourhood), so
    // the cell totals 2 k as with hard binning. Tolerance: the arctangent polynomial errs by
    // up to 1e-5 rad = 3e-5 of a 20-degree bin, plus f32 rounding; 2e-4 relative covers it.
    let k = 0.01;
    let cases: [(f64, &[(usize, f64)]); 4] = [
        (55.0, &[(2, 0.75), (3, 0.25)]),
        (175.0, &[(8, 0.75), (0, 0.25)]),
        (5.0, &[(0, 0.75), (8, 0.25)]),
        (50.0, &[(2, 1.0)]),
    ];
    for (theta, split) in cases {
        let cells = HogCells::compute(&ramp(56, 48, theta, k), &HogOptions::default());
        for (cx, cy) in interior(&cells) {
            let h = cells.cell(cx, cy);
            for (o, &v) in h.iter().enumerate() {
                let share = split.iter().find(|s| s.0 == o).map_or(0.0, |s| s.1);
                let expected = share * 2.0 * k;
                assert!(
                    (v as f64 - expected).abs() < 2e-4 * 2.0 * k,
                    "theta {theta}: cell ({cx}, {cy}) bin {o} = {v}, expected {expected}"
                );
            }
        }
    }
}

/// Dalal & Triggs's trilinear voting written out pixel by pixel (f64, exact `atan2`), as the
/// reference for the banded, row-accumulated implementation.
fn naive_trilinear(img: &RgbImage32, opts: &HogOptions) -> Vec<f64> {
    let (w, h, c, n) = (img.width, img.height, opts.cell_px, opts.orientations);
    let (cells_x, cells_y) = (w / c, h / c);
    let mut hist = vec![0.0f64; cells_x * cells_y * n];
    let bin = 180.0 / n as f64;
    for y in 0..h {
        for x in 0..w {
            let mut best = (0.0f64, 0.0f64, -1.0f64);
            for ch in 0..3 {
                let gx = if x > 0 && x + 1 < w {
                    img.get(x + 1, y)[ch] - img.get(x - 1, y)[ch]
                } else {
                    0.0
                };
                let gy = if y > 0 && y + 1 < h {
                    img.get(x, y + 1)[ch] - img.get(x, y - 1)[ch]
                } else {
                    0.0
                };
                let m = (gx as f64).hypot(gy as f64);
                if m > best.2 {
                    best = (gx as f64, gy as f64, m);
                }
            }
            let (gx, gy, m) = best;
            let theta = gy.atan2(gx).to_degrees().rem_euclid(180.0);
            let pos = theta / bin - 0.5;
            let b0 = pos.floor();
            let fo = pos - b0;
            let b0 = (b0 as isize).rem_euclid(n as isize) as usize;
            let b1 = (b0 + 1) % n;
            let px = (x as f64 + 0.5) / c as f64 - 0.5;
            let py = (y as f64 + 0.5) / c as f64 - 0.5;
            let (x0, y0) = (px.floor(), py.floor());
            let (fx, fy) = (px - x0, py - y0);
            for (cx, wx) in [(x0 as isize, 1.0 - fx), (x0 as isize + 1, fx)] {
                for (cy, wy) in [(y0 as isize, 1.0 - fy), (y0 as isize + 1, fy)] {
                    if cx < 0 || cy < 0 || cx >= cells_x as isize || cy >= cells_y as isize {
                        continue;
                    }
                    let k = (cy as usize * cells_x + cx as usize) * n;
                    hist[k + b0] += m * wx * wy * (1.0 - fo);
                    hist[k + b1] += m * wx * wy * fo;
                }
            }
        }
    }
    hist.iter().map(|v| v / (c * c) as f64).collect()
}

#[test]
fn interpolated_votes_match_a_naive_trilinear_reference() {
    // 83 x 61 (a remainder right and below, serial path) and 324 x 259 (1280 cells, split in
    // bands over rayon). Tolerance: the arctangent polynomial moves each vote's orientation
    // weights by <= 3e-5 and f32 sums of ~256 votes round at ~1e-6 relative, so 1e-4 of the
    // largest bin is generous and far below one pixel's vote (~1 / 64 of a cell's total).
    for (w, h, seed) in [(83, 61, 7), (324, 259, 8)] {
        let img = noise(w, h, seed);
        let opts = HogOptions::default();
        let cells = HogCells::compute(&img, &opts);
        let reference = naive_trilinear(&img, &opts);
        assert_eq!(cells.data.len(), reference.len());
        let peak = reference.iter().fold(0.0f64, |a, &b| a.max(b));
        let worst = cells
            .data
            .iter()
            .zip(&reference)
            .map(|(&a, &b)| (a as f64 - b).abs())
            .fold(0.0, f64::max);
        assert!(worst < 1e-4 * peak, "{w}x{h}: max diff {worst} of peak {peak}");
    }
}

#[test]
fn hard_bins_follow_skimage_edges_and_its_180_degree_quirk() {
    let hb = |gx: f32, gy: f32| hard_bin(orientation_deg(gx, gy), gx, gy, 20.0, 9);
    assert_eq!(hb(1.0, 0.0), Some(0)); // 0 degrees
    assert_eq!(hb(-1.0, 0.0), Some(0)); // 180 % 180 = 0
    assert_eq!(hb(-1.0, -0.0), Some(0)); // -180 % 180 = 0
    assert_eq!(hb(0.0, 1.0), Some(4)); // 90
    assert_eq!(hb(0.0, -1.0), Some(4)); // -90 % 180 = 90
    assert_eq!(hb(1.0, 0.37), Some(1)); // 20.3 degrees
    assert_eq!(hb(1.0, 0.36), Some(0)); // 19.8 degrees
    // -1e-15 degrees: numpy's `% 180` rounds 180 - 1e-15 to 180, which skimage's bins
    // [20 i, 20 (i + 1)) never hold: the vote is lost there, and so here.
    assert_eq!(hb(1.0, -1.7e-17), None);
}

#[test]
fn block_normalisation_is_invariant_to_contrast_scaling() {
    // x -> a x + b scales every gradient by a (b cancels in the differences), every cell by
    // a, and L2-Hys divides it out: v / sqrt(|v|^2 + eps^2) depends on a only through
    // (eps / |v|)^2 ~ (1e-5 / 0.1)^2 = 1e-8, and the clip acts after the first
    // normalisation. The remaining difference is f32 rounding of a x + b (~3e-8 on
    // gradients ~0.3) and of the sums: 1e-5 is well above it. Interpolated voting, so a
    // rounding that moves an orientation moves the result continuously.
    let img = noise(64, 48, 11);
    let (a, b) = (0.37f32, 0.41f32);
    let scaled = RgbImage32 {
        data: img
            .data
            .iter()
            .map(|p| [a * p[0] + b, a * p[1] + b, a * p[2] + b])
            .collect(),
        ..img.clone()
    };
    let opts = HogOptions::default();
    let m0 = HogFeatureMap::compute(&img, &opts);
    let m1 = HogFeatureMap::compute(&scaled, &opts);
    let worst = m0
        .data
        .iter()
        .zip(&m1.data)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f32::max);
    assert!(worst < 1e-5, "max diff {worst}");
    // And the features are not trivially constant: L2-Hys blocks have unit norm.
    let norm: f32 = m0.block(2, 2).iter().map(|v| v * v).sum::<f32>().sqrt();
    assert!((norm - 1.0).abs() < 1e-4, "block norm {norm}");
}

#[test]
fn a_constant_image_gives_zeros() {
    let img = RgbImage32::from_fn(40, 32, |_, _| [0.3, 0.6, 0.9]);
    for opts in [HogOptions::default(), hard()] {
        let map = HogFeatureMap::compute(&img, &opts);
        assert_eq!((map.blocks_x, map.blocks_y), (4, 3));
        assert!(map.data.iter().all(|&v| v == 0.0));
    }
}

#[test]
fn a_64_by_128_window_has_3780_dimensions() {
    let opts = HogOptions::default();
    let d = hog_descriptor(&noise(64, 128, 12), &opts);
    assert_eq!(d.len(), 3780);
    assert_eq!(opts.window_dims(), 3780);
    assert_eq!(opts.window_blocks(), [7, 15]);
    let map = HogFeatureMap::compute(&noise(64 + 7, 128 + 5, 13), &opts);
    assert_eq!((map.cells_x, map.cells_y, map.blocks_x, map.blocks_y), (8, 16, 7, 15));
}

#[test]
fn window_equals_the_descriptor_of_a_cell_aligned_crop() {
    // Crop at pixel (16, 24), 64 x 128, of a 112 x 176 image. (a) Texture only 2 px or more
    // inside the crop: the crop's outermost pixels and everything outside have no gradient in
    // either image, so the full map's window and the crop's descriptor are the same sums in
    // the same order: equal to the last bit. (b) Texture everywhere: the crop's border cells
    // differ (no gradient on its outermost pixels; with interpolation, no votes from beyond),
    // but blocks made of interior cells only are again identical.
    let (x0, y0) = (16usize, 24usize);
    let mut r = RandomStream::seeded(14);
    let inside = RgbImage32::from_fn(112, 176, |x, y| {
        let t = (x0 + 2..x0 + 62).contains(&x) && (y0 + 2..y0 + 126).contains(&y);
        if t {
            [r.next_f32(), r.next_f32(), r.next_f32()]
        } else {
            [0.5; 3]
        }
    });
    let everywhere = noise(112, 176, 15);
    for opts in [HogOptions::default(), hard()] {
        let [wb, hb] = opts.window_blocks();
        let (bx, by) = (x0 / 8, y0 / 8);
        for (img, whole) in [(&inside, true), (&everywhere, false)] {
            let map = HogFeatureMap::compute(img, &opts);
            let mut window = Vec::new();
            map.window(bx, by, wb, hb, &mut window);
            let crop = img.crop_resized(x0 as f64, y0 as f64, 64.0, 128.0, 64, 128, false);
            let desc = hog_descriptor(&crop, &opts);
            assert_eq!(window.len(), desc.len());
            let d = opts.block_dims();
            for j in 0..hb {
                for i in 0..wb {
                    let border = i == 0 || j == 0 || i + 1 == wb || j + 1 == hb;
                    if !whole && border {
                        continue;
                    }
                    let k = (j * wb + i) * d;
                    assert_eq!(
                        &window[k..k + d],
                        &desc[k..k + d],
                        "interpolate {}, block ({i}, {j})",
                        opts.interpolate
                    );
                }
            }
            // The window really is block (bx + i, by + j) of the map.
            assert_eq!(&window[..d], map.block(bx, by));
        }
    }
}

#[test]
fn tiny_images_have_no_blocks_and_options_are_validated() {
    let map = HogFeatureMap::compute(&noise(15, 40, 16), &HogOptions::default());
    assert_eq!((map.cells_x, map.blocks_x, map.blocks_y), (1, 0, 4));
    assert!(map.data.is_empty());
    let map = HogFeatureMap::compute(&RgbImage32::new(0, 0), &HogOptions::default());
    assert!(map.data.is_empty());
    for bad in [
        HogOptions {
            cell_px: 0,
            ..Default::default()
        },
        HogOptions {
            orientations: 0,
            ..Default::default()
        },
        HogOptions {
            l2hys_clip: 0.0,
            ..Default::default()
        },
        HogOptions {
            window_px: [60, 128],
            ..Default::default()
        },
    ] {
        assert!(matches!(bad.validate(), Err(Error::Usage(_))), "{bad:?}");
    }
    assert!(HogOptions::default().validate().is_ok());
}
