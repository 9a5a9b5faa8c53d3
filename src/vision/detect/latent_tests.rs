use super::*;
use crate::random::RandomStream;
use crate::vision::detect::parts::tests::{test_model, two_level_pyramid};
use crate::vision::detect::window_model::{TrainingFacts, WindowShape};
use crate::vision::hog::HogFeatureMap;

#[test]
fn latent_vector_dot_weights_equals_the_score() {
    // Phi(x, z) . w against the distance-transform score at every placement z of the level.
    // The score sums f32 dot products (correlate's lanes) and the f64-rounded part terms; the
    // f64 dot product here differs by f32 round-off only: a relative 1e-5 of the sum of
    // |w_i Phi_i| allows ~100 accumulation steps of f32 epsilon (1.2e-7).
    let pyr = two_level_pyramid([11, 10], [7, 6], 3);
    let model = test_model(5);
    let w = model_weights(&model);
    assert_eq!(w.len(), latent_dims(&model));
    assert_eq!(latent_dims(&model), 2 * 2 * 4 + 3 * 2 * 4 + 2 * 3 * 4 + 2 * 4 + 1);
    let ls = model.score_level(&pyr, 1).unwrap();
    for by in 0..ls.scores.height {
        for bx in 0..ls.scores.width {
            let z = ls.placement(bx, by);
            let phi = latent_features(&model, &pyr, &z);
            assert_eq!(phi.len(), w.len());
            let dot: f64 = phi.iter().zip(&w).map(|(a, b)| *a as f64 * *b as f64).sum();
            let scale: f64 = phi.iter().zip(&w).map(|(a, b)| (*a as f64 * *b as f64).abs()).sum();
            assert!(
                (dot - z.score as f64).abs() <= 1e-5 * scale,
                "({bx}, {by}): {dot} vs {}",
                z.score
            );
        }
    }
}

#[test]
fn weights_round_trip_and_quadratic_costs_stay_positive() {
    let mut model = test_model(7);
    let mut w = model_weights(&model);
    let before = model.clone();
    set_model_weights(&mut model, &w, 0.01).unwrap();
    assert_eq!(model, before);
    // A negative quadratic weight is raised to the 0.01 floor; linear ones are free.
    let n = w.len();
    let def0 = n - 1 - 8; // part 0's (a_x, b_x, a_y, b_y)
    w[def0] = -0.5;
    w[def0 + 1] = -2.0;
    w[def0 + 3] = 0.002;
    set_model_weights(&mut model, &w, 0.01).unwrap();
    assert_eq!(
        model.parts[0].deformation,
        Deformation {
            dx: -0.5,
            dx2: 0.01,
            dy: w[def0 + 2],
            dy2: 0.01
        }
    );
    assert!(set_model_weights(&mut model, &w[1..], 0.01).is_err());
}

/// A 176x144 textured grey image with `figure`s: a dark 12x30 torso under a bright 12x12
/// head, inside a 36x48-pixel box whose top-left corner is at each position.
fn scene(positions: &[[usize; 2]], seed: u64) -> LabelledImage {
    let (w, h) = (176, 144);
    let mut rng = RandomStream::seeded(seed);
    let noise: Vec<f32> = (0..w * h).map(|_| 0.1 * rng.next_f32()).collect();
    let image = RgbImage32::from_fn(w, h, |x, y| {
        let mut v = 0.45 + noise[y * w + x];
        for p in positions {
            let (u, t) = (x as i64 - p[0] as i64, y as i64 - p[1] as i64);
            if (12..24).contains(&u) && (2..14).contains(&t) {
                v = 0.95;
            } else if (12..24).contains(&u) && (16..46).contains(&t) {
                v = 0.05;
            }
        }
        [v, v, v]
    });
    let objects = positions
        .iter()
        .map(|p| LabelledBox {
            category: "figure".into(),
            bbox: [p[0] as f64, p[1] as f64, 36.0, 48.0],
            visible_fraction: 1.0,
            truncated: false,
        })
        .collect();
    LabelledImage {
        key: format!("seq_{seed:06}/frame_000000"),
        image,
        objects,
    }
}

/// A root model trained as the window detector would be, by an SVM on the objects' windows
/// against random windows (at the image's own scale, where the 48x64 window frames a 36x48
/// object with the default 1/8 context).
fn root_model(images: &[LabelledImage], hog: &HogOptions) -> CategoryModel {
    let shape = WindowShape { w_cells: 6, h_cells: 8 };
    let [bw, bh] = shape.blocks(2);
    let (mut x, mut y) = (Vec::new(), Vec::new());
    let mut rng = RandomStream::seeded(99);
    let mut win = Vec::new();
    for img in images {
        let map = HogFeatureMap::compute(&img.image, hog);
        for o in &img.objects {
            let wb = object_window(o.bbox, [48, 64], 0.125);
            let (bx, by) = ((wb[0] / 8.0).round() as usize, (wb[1] / 8.0).round() as usize);
            map.window(bx, by, bw, bh, &mut win);
            x.extend_from_slice(&win);
            y.push(1i8);
        }
        for _ in 0..10 {
            let (bx, by) = (rng.below(map.blocks_x - bw + 1), rng.below(map.blocks_y - bh + 1));
            let wb = [bx as f64 * 8.0, by as f64 * 8.0, 48.0, 64.0];
            if img
                .objects
                .iter()
                .all(|o| box_iou(crate::vision::detect::crops::window_object(wb, [48, 64], 0.125), o.bbox) < 0.3)
            {
                map.window(bx, by, bw, bh, &mut win);
                x.extend_from_slice(&win);
                y.push(-1i8);
            }
        }
    }
    let svm = LinearSvm::train(
        &x,
        bw * bh * 36,
        &y,
        &SvmOptions {
            c: 0.1,
            ..SvmOptions::default()
        },
    )
    .unwrap();
    CategoryModel {
        name: "figure".into(),
        regressor: None,
        component: 0,
        shape,
        context_fraction: 0.125,
        root: crate::vision::detect::filter::LinearFilter {
            w_blocks: bw,
            h_blocks: bh,
            dims: 36,
            weights: svm.weights,
        },
        bias: svm.bias,
        platt: PlattScaling { a: -1.0, b: 0.0 },
        facts: TrainingFacts {
            c: 0.1,
            ..TrainingFacts::default()
        },
    }
}

#[test]
fn latent_training_finds_the_objects_and_is_deterministic() {
    // Six training scenes of two figures each, objects at offsets that are not multiples of
    // the 8-pixel cell; one held-out scene. Every object has a root placement of window IoU
    // >= 0.7 (an offset of at most 4 px and one pyramid step of 2^(1/5) give IoU >= 0.7), so
    // none is dropped; the trained model's best detection in the held-out scene is one of
    // its figures (PASCAL's IoU >= 0.5), and two trainings give the same model.
    let hog = HogOptions::default();
    let train: Vec<LabelledImage> = (0..6u64)
        .map(|i| {
            let a = [10 + 13 * i as usize % 40, 20 + 7 * i as usize % 30];
            let b = [100 + 5 * i as usize % 30, 50 + 11 * i as usize % 30];
            scene(&[a, b], i + 1)
        })
        .collect();
    let root = root_model(&train, &hog);
    let opts = LatentOptions {
        rounds: 2,
        flip: false,
        negatives_per_image: 10,
        init: PartInitOptions {
            parts: Some(2),
            ..PartInitOptions::default()
        },
        ..LatentOptions::default()
    };
    let (model, report) = train_part_model(&root, &train, "figure", &opts).unwrap();
    assert_eq!(model.parts.len(), 2);
    assert_eq!(report.rounds.len(), 2);
    for r in &report.rounds {
        assert_eq!((r.positives, r.dropped), (12, 0));
        assert!(r.negatives > 0);
    }
    assert!(
        model
            .parts
            .iter()
            .all(|p| p.deformation.dx2 >= 0.01 && p.deformation.dy2 >= 0.01)
    );
    let (again, _) = train_part_model(&root, &train, "figure", &opts).unwrap();
    assert_eq!(model, again);
    let test = scene(&[[30, 40], [120, 20]], 77);
    let pyr = HogPyramid::build(&test.image, &hog, &opts.pyramid);
    let dets = model.detect(&pyr, &DetectOptions::default());
    assert!(!dets.is_empty());
    let best_iou = test
        .objects
        .iter()
        .map(|o| box_iou(dets[0].bbox, o.bbox))
        .fold(0.0, f64::max);
    assert!(best_iou >= 0.5, "best detection {:?} has IoU {best_iou}", dets[0]);
}
