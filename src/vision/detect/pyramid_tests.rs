use super::*;

fn grey(width: usize, height: usize, f: impl Fn(usize, usize) -> f32) -> RgbImage32 {
    let mut data = Vec::with_capacity(width * height);
    for y in 0..height {
        for x in 0..width {
            let v = f(x, y);
            data.push([v, v, v]);
        }
    }
    RgbImage32 { width, height, data }
}

#[test]
fn levels_halve_every_octave_and_stop_below_the_smallest_filter() {
    let img = grey(320, 240, |x, y| ((x / 7 + y / 5) % 2) as f32);
    let hog = HogOptions::default();
    let opts = PyramidOptions {
        min_blocks: [7, 15],
        ..Default::default()
    };
    let pyr = HogPyramid::build(&img, &hog, &opts);
    assert_eq!(pyr.levels_per_octave, 5);
    assert_eq!(pyr.first_native_level(), 5);
    assert_eq!((pyr.levels[0].width, pyr.levels[0].height), (640, 480));
    assert_eq!((pyr.levels[5].width, pyr.levels[5].height), (320, 240));
    for l in 5..pyr.levels.len() {
        let (a, b) = (&pyr.levels[l - 5], &pyr.levels[l]);
        assert!((a.scale / b.scale - 2.0).abs() < 1e-12);
        // Both sizes are rounded from exact products: at most one pixel off twice the size.
        assert!(
            (a.width as i64 - 2 * b.width as i64).abs() <= 1,
            "{} {}",
            a.width,
            b.width
        );
    }
    // The last level still holds a 7x15 filter; the next one would not.
    let last = pyr.levels.last().unwrap();
    assert!(last.map.blocks_x >= 7 && last.map.blocks_y >= 15);
    let next_scale = last.scale / 2f64.powf(0.2);
    let next_h = (240.0 * next_scale).round() as usize;
    assert!(next_h / 8 < 16, "next level would have {} cells", next_h / 8);
    // 15 blocks need 16 cells, 128 px: round(480 * 2^(-l/5)) >= 128 holds up to l = 9 (138 px).
    assert_eq!(pyr.levels.len(), 10);
}

#[test]
fn a_block_maps_back_to_the_image_box_it_covers() {
    let img = grey(200, 100, |_, _| 0.5);
    let hog = HogOptions::default();
    let pyr = HogPyramid::build(
        &img,
        &hog,
        &PyramidOptions {
            upsample: false,
            ..Default::default()
        },
    );
    // Level 0 is the image: block (3, 2) of a 1x1 window covers pixels [24, 40) x [16, 32).
    assert_eq!(pyr.block_to_image_box(0, 3, 2, 1, 1), [24.0, 16.0, 16.0, 16.0]);
    // A 7x15 window (64x128 px) at level 5 (half resolution: 100x50 px) covers twice that.
    assert_eq!((pyr.levels[5].width, pyr.levels[5].height), (100, 50));
    assert_eq!(pyr.block_to_image_box(5, 1, 0, 7, 15), [16.0, 0.0, 128.0, 256.0]);
}

#[test]
fn only_blocks_near_a_square_see_gradient() {
    // A bright square [120, 152) x [60, 92) (corner coordinates) on a black background (exact
    // zeros stay exact through any resampling; L2-Hys renormalisation would blow rounding
    // noise on a grey background up to unit blocks). A block has gradient only if the
    // square's border lies within its support, grown by the spatial interpolation (one cell)
    // and the resampling kernel (3 sigma Gaussian + bilinear: at most 5 image px at the
    // smallest level, 1.5 level px; 3 level px margin): blocks farther away must be exactly
    // flat, and at least one block per level must see the square.
    let img = grey(320, 240, |x, y| {
        if (120..152).contains(&x) && (60..92).contains(&y) {
            0.9
        } else {
            0.0
        }
    });
    let pyr = HogPyramid::build(&img, &HogOptions::default(), &PyramidOptions::default());
    for (l, level) in pyr.levels.iter().enumerate() {
        let map = &level.map;
        let margin = (pyr.cell_px as f64 + 3.0) * pyr.level_to_image(l)[0];
        let mut seen = 0;
        for by in 0..map.blocks_y {
            for bx in 0..map.blocks_x {
                let energy: f32 = map.block(bx, by).iter().map(|v| v * v).sum();
                let b = pyr.block_to_image_box(l, bx, by, 1, 1);
                let near = b[0] - margin < 152.0
                    && b[0] + b[2] + margin > 120.0
                    && b[1] - margin < 92.0
                    && b[1] + b[3] + margin > 60.0;
                if energy > 1e-6 {
                    seen += 1;
                    assert!(near, "level {l}: block ({bx}, {by}) at {b:?} has energy {energy}");
                }
            }
        }
        assert!(seen > 0, "level {l} never sees the square");
    }
}

#[test]
fn an_image_smaller_than_the_filter_has_no_levels() {
    let img = grey(40, 40, |_, _| 0.0);
    let pyr = HogPyramid::build(
        &img,
        &HogOptions::default(),
        &PyramidOptions {
            upsample: false,
            min_blocks: [7, 15],
            ..Default::default()
        },
    );
    assert!(pyr.levels.is_empty());
}
