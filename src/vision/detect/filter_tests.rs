use super::*;
use crate::random::RandomStream;

/// A feature map of uniform random values in [0, 1) (the layout is all that matters here).
fn random_map(blocks_x: usize, blocks_y: usize, dims: usize, seed: u64) -> HogFeatureMap {
    let mut rng = RandomStream::seeded(seed);
    HogFeatureMap {
        cells_x: blocks_x + 1,
        cells_y: blocks_y + 1,
        blocks_x,
        blocks_y,
        block_dims: dims,
        data: (0..blocks_x * blocks_y * dims).map(|_| rng.next_f32()).collect(),
    }
}

fn random_filter(w: usize, h: usize, dims: usize, seed: u64) -> LinearFilter {
    let mut rng = RandomStream::seeded(seed);
    LinearFilter {
        w_blocks: w,
        h_blocks: h,
        dims,
        weights: (0..w * h * dims).map(|_| rng.next_f32() - 0.5).collect(),
    }
}

#[test]
fn correlation_equals_the_dot_product_with_every_window_descriptor() {
    let map = random_map(13, 11, 36, 1);
    let filter = random_filter(4, 6, 36, 2);
    let scores = correlate(&map, &filter);
    assert_eq!((scores.width, scores.height), (10, 6));
    let mut window = Vec::new();
    for y in 0..scores.height {
        for x in 0..scores.width {
            map.window(x, y, 4, 6, &mut window);
            assert_eq!(window.len(), filter.len());
            let expected: f64 = window
                .iter()
                .zip(&filter.weights)
                .map(|(&a, &b)| a as f64 * b as f64)
                .sum();
            // 864 products of magnitude <= 0.5 summed in f32: relative rounding ~ 864 * 6e-8.
            assert!(
                (scores.get(x, y) as f64 - expected).abs() < 1e-4 * (1.0 + expected.abs()),
                "({x}, {y}): {} vs {expected}",
                scores.get(x, y)
            );
        }
    }
}

#[test]
fn a_filter_that_does_not_fit_gives_an_empty_map() {
    let map = random_map(5, 5, 36, 3);
    assert_eq!(correlate(&map, &random_filter(6, 2, 36, 4)).data.len(), 0);
    assert_eq!(correlate(&map, &random_filter(2, 6, 36, 4)).width, 0);
    // Wrong block length: empty rather than a misread.
    assert_eq!(correlate(&map, &random_filter(2, 2, 31, 4)).data.len(), 0);
    // Exactly the map's size: one position.
    let whole = correlate(&map, &random_filter(5, 5, 36, 5));
    assert_eq!((whole.width, whole.height), (1, 1));
}

#[test]
fn correlation_is_the_same_for_any_thread_count() {
    let map = random_map(40, 30, 36, 6);
    let filter = random_filter(7, 15, 36, 7);
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| correlate(&map, &filter));
    let four = rayon::ThreadPoolBuilder::new()
        .num_threads(4)
        .build()
        .unwrap()
        .install(|| correlate(&map, &filter));
    assert_eq!(one, four);
}

#[test]
fn mirroring_twice_is_the_identity_and_moves_blocks_across() {
    let f = random_filter(3, 2, 4, 8);
    let reverse = |src: &[f32], dst: &mut [f32]| {
        for (d, s) in dst.iter_mut().zip(src.iter().rev()) {
            *d = *s;
        }
    };
    let m = f.mirrored(reverse);
    assert_eq!(
        m.block(2, 1),
        f.block(0, 1).iter().rev().copied().collect::<Vec<_>>().as_slice()
    );
    assert_eq!(m.mirrored(reverse), f);
}

#[test]
fn dot_matches_a_plain_sum() {
    let a: Vec<f32> = (0..37).map(|i| i as f32 * 0.25).collect();
    let b: Vec<f32> = (0..37).map(|i| 1.0 - i as f32 * 0.125).collect();
    let plain: f32 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
    // Exact in binary fractions of small magnitude except for reassociation: well inside 1e-3.
    assert!((dot(&a, &b) - plain).abs() < 1e-3);
}
