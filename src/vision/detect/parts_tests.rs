use super::*;
use crate::random::RandomStream;
use crate::vision::detect::pyramid::HogLevel;

/// Block length of the synthetic maps: small, so the brute force stays fast; the scoring code
/// does not depend on it.
const DIMS: usize = 4;

/// A map of `bw x bh` blocks of uniform random values in [-1, 1).
fn random_map(bw: usize, bh: usize, rng: &mut RandomStream) -> HogFeatureMap {
    HogFeatureMap {
        cells_x: bw + 1,
        cells_y: bh + 1,
        blocks_x: bw,
        blocks_y: bh,
        block_dims: DIMS,
        data: (0..bw * bh * DIMS).map(|_| 2.0 * rng.next_f32() - 1.0).collect(),
    }
}

/// A two-level pyramid (one level per octave): level 0 at twice level 1's resolution.
/// `fine` is level 0's size in blocks, `coarse` level 1's.
pub(crate) fn two_level_pyramid(fine: [usize; 2], coarse: [usize; 2], seed: u64) -> HogPyramid {
    let mut rng = RandomStream::seeded(seed);
    let level = |scale: f64, b: [usize; 2], rng: &mut RandomStream| HogLevel {
        scale,
        width: (b[0] + 1) * 8,
        height: (b[1] + 1) * 8,
        map: random_map(b[0], b[1], rng),
    };
    let l0 = level(2.0, fine, &mut rng);
    let l1 = level(1.0, coarse, &mut rng);
    HogPyramid {
        image_width: l1.width,
        image_height: l1.height,
        levels: vec![l0, l1],
        levels_per_octave: 1,
        upsampled: true,
        cell_px: 8,
        block_cells: 2,
    }
}

fn random_filter(w: usize, h: usize, rng: &mut RandomStream) -> LinearFilter {
    LinearFilter {
        w_blocks: w,
        h_blocks: h,
        dims: DIMS,
        weights: (0..w * h * DIMS).map(|_| 2.0 * rng.next_f32() - 1.0).collect(),
    }
}

/// A model with a 2x2 root and two parts with asymmetric costs (non-zero linear terms, so
/// the optimum is not simply at the anchor).
pub(crate) fn test_model(seed: u64) -> PartModel {
    let mut rng = RandomStream::seeded(seed);
    PartModel {
        name: "thing".into(),
        component: 0,
        shape: WindowShape { w_cells: 3, h_cells: 3 },
        context_fraction: 0.125,
        root: random_filter(2, 2, &mut rng),
        parts: vec![
            Part {
                filter: random_filter(3, 2, &mut rng),
                anchor: [1, 0],
                deformation: Deformation {
                    dx: 0.05,
                    dx2: 0.2,
                    dy: -0.1,
                    dy2: 0.15,
                },
            },
            Part {
                filter: random_filter(2, 3, &mut rng),
                anchor: [2, 2],
                deformation: Deformation {
                    dx: -0.2,
                    dx2: 0.05,
                    dy: 0.0,
                    dy2: 0.3,
                },
            },
        ],
        bias: -0.75,
        platt: PlattScaling { a: -1.0, b: 0.0 },
    }
}

/// Brute force of the module doc's score: every part position in the part level's map.
fn brute_force(model: &PartModel, pyr: &HogPyramid, level: usize, bx: usize, by: usize) -> (f64, Vec<[u32; 2]>) {
    let root = correlate(&pyr.levels[level].map, &model.root);
    let mut total = root.get(bx, by) as f64 + model.bias as f64;
    let mut at = Vec::new();
    for part in &model.parts {
        let resp = correlate(&pyr.levels[level - pyr.levels_per_octave].map, &part.filter);
        let px = (2 * bx) as f64 + part.anchor[0] as f64;
        let py = (2 * by) as f64 + part.anchor[1] as f64;
        let mut best = (f64::NEG_INFINITY, [0u32, 0u32]);
        for qy in 0..resp.height {
            for qx in 0..resp.width {
                let v = resp.get(qx, qy) as f64 - part.deformation.cost(qx as f64 - px, qy as f64 - py);
                if v > best.0 {
                    best = (v, [qx as u32, qy as u32]);
                }
            }
        }
        total += best.0;
        at.push(best.1);
    }
    (total, at)
}

#[test]
fn distance_transform_score_equals_brute_force() {
    // Level 1: 7x6 blocks, root 2x2 -> 6x5 placements; anchors up to 2*5 + 2 = 12 along x.
    // Level 0 is 11 blocks wide: part 0 (3 wide) has responses at x 0..=8, so anchors 9..=11
    // lie outside its map and exercise the padded path; part 1 likewise in y.
    let pyr = two_level_pyramid([11, 10], [7, 6], 3);
    let model = test_model(5);
    assert!(model.score_level(&pyr, 0).is_none(), "level 0 has no part level");
    let ls = model.score_level(&pyr, 1).expect("level 1 has placements");
    assert_eq!((ls.scores.width, ls.scores.height), (6, 5));
    let mut max_err = 0.0f64;
    for by in 0..5 {
        for bx in 0..6 {
            let (want, at) = brute_force(&model, &pyr, 1, bx, by);
            let got = ls.placement(bx, by);
            // Each of the four terms is rounded to f32 once (|terms| < ~10): a few f32 ulps.
            assert!(
                (got.score as f64 - want).abs() < 1e-5 * (1.0 + want.abs()),
                "({bx}, {by}): {} vs {want}",
                got.score
            );
            max_err = max_err.max((got.score as f64 - want).abs());
            let at: Vec<[usize; 2]> = at.iter().map(|q| [q[0] as usize, q[1] as usize]).collect();
            assert_eq!(got.parts, at, "part positions at ({bx}, {by})");
        }
    }
    assert!(max_err < 1e-4);
}

#[test]
fn zero_parts_with_stiff_springs_reduce_to_root_plus_bias() {
    // Every anchor inside the part maps (level 0 wide enough), zero part filters and a cost of
    // 1e3 per squared block: the best displacement is d = 0 with part score 0 exactly, so the
    // model's score is the root's response plus the bias, bit for bit.
    let pyr = two_level_pyramid([16, 15], [7, 6], 11);
    let mut model = test_model(13);
    for p in &mut model.parts {
        p.filter.weights.fill(0.0);
        p.deformation = Deformation {
            dx: 0.0,
            dx2: 1e3,
            dy: 0.0,
            dy2: 1e3,
        };
    }
    let ls = model.score_level(&pyr, 1).unwrap();
    let root = correlate(&pyr.levels[1].map, &model.root);
    for by in 0..root.height {
        for bx in 0..root.width {
            let z = ls.placement(bx, by);
            assert_eq!(z.score, root.get(bx, by) + model.bias);
            for (p, q) in model.parts.iter().zip(&z.parts) {
                assert_eq!(*q, [2 * bx + p.anchor[0] as usize, 2 * by + p.anchor[1] as usize]);
            }
        }
    }
}

#[test]
fn interpolated_root_is_twice_the_resolution() {
    // A ramp f(x) = x over root blocks becomes (j - 1) / 2 at part-level block j, clamped to
    // [0, w - 1] at the ends; a 3x2 root becomes 7x5.
    let mut root = LinearFilter::zeros(3, 2, 1);
    for y in 0..2 {
        for x in 0..3 {
            root.weights[y * 3 + x] = x as f32;
        }
    }
    let fine = interpolate_root(&root);
    assert_eq!((fine.w_blocks, fine.h_blocks), (7, 5));
    let want = [0.0, 0.0, 0.5, 1.0, 1.5, 2.0, 2.0];
    for y in 0..5 {
        for (x, w) in want.iter().enumerate() {
            assert_eq!(fine.block(x, y)[0], *w, "block ({x}, {y})");
        }
    }
}

#[test]
fn part_init_covers_the_high_energy_regions() {
    // A 5x7-block root (2x: 11x15) that is zero except two positive blobs of 2x2 root blocks
    // (weight 1) and one stronger negative blob (weight -3). At twice the resolution each
    // positive blob has a 4x4-block core of weight 1 (at (0..4, 0..4) and (7..11, 11..15), see
    // `interpolate_root`) fringed by weights 0.5. With coverage 0.2 and 2 parts the part area
    // is 16.5 blocks: the 4x4 shape holds a whole core (energy 16 x 4 dims), every other
    // candidate less, and negative weights have no positive energy. So the parts must be
    // exactly the two cores, A first (equal energy, A comes first in scan order).
    let d = 4;
    let mut root = LinearFilter::zeros(5, 7, d);
    let mut set = |x0: usize, y0: usize, v: f32| {
        for y in y0..y0 + 2 {
            for x in x0..x0 + 2 {
                root.weights[(y * 5 + x) * d..(y * 5 + x + 1) * d].fill(v);
            }
        }
    };
    set(0, 0, 1.0);
    set(3, 5, 1.0);
    set(0, 4, -3.0);
    let opts = PartInitOptions {
        parts: Some(2),
        coverage: 0.2,
        ..PartInitOptions::default()
    };
    let parts = init_parts(&root, &opts);
    assert_eq!(parts.len(), 2);
    let fine = interpolate_root(&root);
    for (p, anchor) in parts.iter().zip([[0, 0], [7, 11]]) {
        assert_eq!(p.anchor, anchor);
        assert_eq!((p.filter.w_blocks, p.filter.h_blocks), (4, 4));
        assert!(
            p.filter.weights.iter().all(|&v| v == 1.0),
            "the filter is the interpolated core"
        );
        assert_eq!(p.filter.block(0, 0), fine.block(anchor[0] as usize, anchor[1] as usize));
        assert_eq!(
            p.deformation,
            Deformation {
                dx: 0.0,
                dx2: 0.1,
                dy: 0.0,
                dy2: 0.1
            }
        );
    }
}

#[test]
fn part_count_and_size_follow_the_root() {
    // Dalal-Triggs 7x15-block root: 15x31 = 465 blocks at 2x, 6 parts of about 0.8 x 465 / 6
    // = 62 blocks. A 1x1 root (3x3 = 9 blocks at 2x) has room for one part only.
    let mut rng = RandomStream::seeded(1);
    let big = random_filter(7, 15, &mut rng);
    let parts = init_parts(&big, &PartInitOptions::default());
    assert_eq!(parts.len(), 6);
    for p in &parts {
        let area = (p.filter.w_blocks * p.filter.h_blocks) as f64;
        // ph = round(62 / pw): off by at most pw / 2.
        assert!((area - 62.0).abs() <= 0.5 * p.filter.w_blocks as f64, "area {area}");
        assert!(p.anchor[0] >= 0 && p.anchor[0] as usize + p.filter.w_blocks <= 15);
        assert!(p.anchor[1] >= 0 && p.anchor[1] as usize + p.filter.h_blocks <= 31);
    }
    assert_eq!(
        init_parts(&random_filter(1, 1, &mut rng), &PartInitOptions::default()).len(),
        1
    );
}

#[test]
fn detections_are_the_scored_placements() {
    // detect() reports every placement above the threshold, best first, with the raw score
    // of score_level and the calibrated probability of the model's sigmoid.
    let pyr = two_level_pyramid([11, 10], [7, 6], 3);
    let model = test_model(5);
    let opts = DetectOptions {
        min_raw_score: f64::NEG_INFINITY,
        ..DetectOptions::default()
    };
    let dets = model.detect(&pyr, &opts);
    let ls = model.score_level(&pyr, 1).unwrap();
    let best = ls.scores.data.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    assert!(!dets.is_empty() && dets.len() <= 30);
    assert_eq!(dets[0].raw_score, best as f64);
    assert!(dets.windows(2).all(|w| w[0].raw_score >= w[1].raw_score));
    assert_eq!(dets[0].score, model.platt.probability(best as f64));
    assert!(dets.iter().all(|d| d.category == "thing"));
}
