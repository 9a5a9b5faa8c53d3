use super::*;
use crate::progress::Silent;
use crate::vision::detect::crops::LabelledBox;
use crate::vision::detect::detector::tests::{stretched_targets, target_image};
use crate::vision::detect::detector::{detect, match_detections};

/// `n` one-frame sequences of 128x104 px, each with one or two "target" objects of 28-56 px
/// at random places (not overlapping).
fn target_set(n: usize, seed: u64) -> Vec<LabelledImage> {
    let mut rng = RandomStream::seeded(seed);
    (0..n)
        .map(|i| {
            let count = 1 + rng.below(2);
            let mut boxes: Vec<[f64; 4]> = Vec::new();
            while boxes.len() < count {
                let side = rng.between(28.0, 56.0).round();
                let b = [
                    rng.between(0.0, 128.0 - side).round(),
                    rng.between(0.0, 104.0 - side).round(),
                    side,
                    side,
                ];
                if boxes.iter().all(|o| box_iou(*o, b) == 0.0) {
                    boxes.push(b);
                }
            }
            let targets: Vec<(f64, f64, f64)> = boxes.iter().map(|b| (b[0], b[1], b[2])).collect();
            LabelledImage {
                key: format!("sequence_{i:06}/frame_000000"),
                image: target_image(128, 104, &targets, seed ^ i as u64),
                objects: boxes
                    .iter()
                    .map(|&bbox| LabelledBox {
                        category: "target".into(),
                        bbox,
                        visible_fraction: 1.0,
                        truncated: false,
                    })
                    .collect(),
            }
        })
        .collect()
}

fn quick_options() -> TrainOptions {
    TrainOptions {
        c_grid: vec![0.01, 0.1, 1.0],
        mining_rounds: 1,
        // The small test images (128 x 104) hold 28-56 px targets: a 48-cell window.
        window_area_cells: 48,
        ..Default::default()
    }
}

#[test]
fn a_trained_detector_finds_held_out_targets() {
    let images = target_set(24, 11);
    let model = train_detector(&images, &quick_options(), &Silent).unwrap();
    let cat = &model.categories[0];
    // Square objects: median aspect 1, window 7x7 cells (48-cell area).
    assert_eq!((cat.shape.w_cells, cat.shape.h_cells), (7, 7));
    // Every training-split object (all pass the positive tests) and its mirror image, each
    // with its jittered copies.
    let train_objects: usize = images
        .iter()
        .filter(|i| split_of(&i.key, 0.25, 0) == Split::Train)
        .map(|i| i.objects.len())
        .sum();
    let copies = 1 + quick_options().positive_jitters;
    assert_eq!(cat.facts.positives, 2 * copies * train_objects, "{:?}", cat.facts);
    // One component: every target is square, so no aspect split exists.
    assert_eq!(model.categories.len(), 1);
    assert!(
        cat.platt.a < 0.0,
        "higher raw scores must mean likelier targets: {:?}",
        cat.platt
    );
    // Held-out images of the same distribution. The targets are the easiest possible objects
    // (one fixed pattern on faint noise): every one must be found at IoU 0.5 among the
    // detections, and the best-scoring detections of an image (as many as it has targets)
    // must be targets, bar one miss in the whole set (rank errors at the pyramid's coarsest
    // step are possible on a 17-image training split).
    let test = target_set(8, 99);
    let (mut found, mut total, mut top_hits) = (0, 0, 0);
    for img in &test {
        let dets = detect(&model, &img.image, &DetectOptions::default());
        let (hit, n) = match_detections(&dets, &img.objects, "target", 0.5);
        found += hit.iter().filter(|&&h| h).count();
        total += n;
        let (top, _) = match_detections(&dets[..n.min(dets.len())], &img.objects, "target", 0.5);
        top_hits += top.iter().filter(|&&h| h).count();
    }
    assert_eq!(found, total, "recall {found}/{total}");
    assert!(top_hits + 1 >= total, "top-ranked hits {top_hits}/{total}");
}

#[test]
fn training_is_the_same_for_any_thread_count_and_checks_its_data() {
    let images = target_set(12, 5);
    let opts = TrainOptions {
        c_grid: vec![0.1],
        ..quick_options()
    };
    let run = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
            .install(|| train_detector(&images, &opts, &Silent))
    };
    let mut one = run(1).unwrap();
    let mut four = run(4).unwrap();
    // Everything but the timing is the same.
    for m in one.categories.iter_mut().chain(four.categories.iter_mut()) {
        m.facts.train_seconds = 0.0;
    }
    assert_eq!(one, four);
    // All validation (fraction 1): no training images, a usage error.
    let err = train_detector(
        &images,
        &TrainOptions {
            val_fraction: 1.0,
            ..opts
        },
        &Silent,
    )
    .unwrap_err();
    assert!(matches!(err, Error::Usage(_)), "{err}");
}

#[test]
fn wide_and_tall_objects_get_one_component_each_and_both_are_found() {
    // Half the images hold a 2:1 target, half a 1:2 one: two aspect groups of equal count,
    // so two components, one with a wide window and one with a tall one.
    let set = |n: usize, seed: u64| -> Vec<LabelledImage> {
        let mut rng = RandomStream::seeded(seed);
        (0..n)
            .map(|i| {
                let long = rng.between(56.0, 72.0).round();
                let (w, h) = if i % 2 == 0 {
                    (long, long / 2.0)
                } else {
                    (long / 2.0, long)
                };
                let b = [
                    rng.between(4.0, 140.0 - w).round(),
                    rng.between(4.0, 116.0 - h).round(),
                    w,
                    h,
                ];
                LabelledImage {
                    key: format!("sequence_{i:06}/frame_000000"),
                    image: stretched_targets(144, 120, &[b], seed ^ i as u64),
                    objects: vec![LabelledBox {
                        category: "target".into(),
                        bbox: b,
                        visible_fraction: 1.0,
                        truncated: false,
                    }],
                }
            })
            .collect()
    };
    let opts = TrainOptions {
        min_component_positives: 4,
        ..quick_options()
    };
    let model = train_detector(&set(32, 21), &opts, &Silent).unwrap();
    assert_eq!(model.categories.len(), 2, "two components");
    let (a, b) = (&model.categories[0], &model.categories[1]);
    assert_eq!((a.component, b.component), (0, 1));
    assert!(a.name == "target" && b.name == "target");
    // Component 0 holds the smaller aspects (the tall targets), component 1 the wide ones.
    assert!(
        a.shape.h_cells > a.shape.w_cells && b.shape.w_cells > b.shape.h_cells,
        "{:?} {:?}",
        a.shape,
        b.shape
    );
    let t = a.facts.aspect_range[1].expect("a threshold");
    assert!(t > 0.5 && t < 2.0 && b.facts.aspect_range[0] == Some(t));
    // Held out: every target found at IoU 0.5, whichever its shape.
    let (mut found, mut total) = (0, 0);
    for img in &set(8, 77) {
        let dets = detect(&model, &img.image, &DetectOptions::default());
        let (hit, n) = match_detections(&dets, &img.objects, "target", 0.5);
        found += hit.iter().filter(|&&h| h).count();
        total += n;
    }
    assert_eq!(found, total, "recall {found}/{total}");
}
