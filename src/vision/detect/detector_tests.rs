use super::*;
use crate::learn::platt::PlattScaling;
use crate::random::RandomStream;
use crate::vision::detect::crops::object_window;
use crate::vision::detect::filter::LinearFilter;
use crate::vision::detect::pyramid::PyramidOptions;
use crate::vision::detect::window_descriptor::crop_descriptor;
use crate::vision::detect::window_model::{TrainingFacts, WindowShape};
use crate::vision::hog::HogOptions;

/// A `width x height` image of faint noise (seeded) with a "target" (a bright square ring
/// with a dark centre cross) of side `side` px whose top-left corner is at `(x0, y0)`.
pub(crate) fn target_image(width: usize, height: usize, targets: &[(f64, f64, f64)], seed: u64) -> RgbImage32 {
    let boxes: Vec<[f64; 4]> = targets.iter().map(|&(x, y, side)| [x, y, side, side]).collect();
    stretched_targets(width, height, &boxes, seed)
}

/// The same pattern stretched to each COCO box `[x, y, w, h]`.
pub(crate) fn stretched_targets(width: usize, height: usize, boxes: &[[f64; 4]], seed: u64) -> RgbImage32 {
    let mut rng = RandomStream::seeded(seed);
    RgbImage32::from_fn(width, height, |x, y| {
        let (px, py) = (x as f64 + 0.5, y as f64 + 0.5);
        let mut v = 0.3 + 0.04 * rng.next_f64();
        for b in boxes {
            let (u, w) = ((px - b[0]) / b[2], (py - b[1]) / b[3]);
            if (0.0..1.0).contains(&u) && (0.0..1.0).contains(&w) {
                let ring = !(0.2..0.8).contains(&u) || !(0.2..0.8).contains(&w);
                let cross = (0.45..0.55).contains(&u) || (0.45..0.55).contains(&w);
                v = if ring {
                    0.9
                } else if cross {
                    0.05
                } else {
                    0.6
                };
            }
        }
        [v as f32; 3]
    })
}

/// A template "detector": the root filter is the zero-mean HOG window of one target crop
/// (a matched filter), bias 0, logistic calibration.
pub(crate) fn template_model() -> DetectorModel {
    let hog = HogOptions::default();
    let shape = WindowShape { w_cells: 7, h_cells: 7 };
    let context = 0.125;
    let img = target_image(120, 120, &[(30.0, 30.0, 42.0)], 1);
    let wb = object_window([30.0, 30.0, 42.0, 42.0], shape.window_px(8), context);
    let crop = img.crop_resized(wb[0], wb[1], wb[2], wb[3], 56, 56, false);
    let mut d = crop_descriptor(&crop, shape, &hog).unwrap();
    let mean = d.iter().sum::<f32>() / d.len() as f32;
    d.iter_mut().for_each(|v| *v -= mean);
    let [w, h] = shape.blocks(2);
    DetectorModel {
        hog,
        pyramid: PyramidOptions::default(),
        categories: vec![CategoryModel {
            name: "target".into(),
            regressor: None,
            component: 0,
            shape,
            context_fraction: context,
            root: LinearFilter {
                w_blocks: w,
                h_blocks: h,
                dims: 36,
                weights: d,
            },
            bias: 0.0,
            platt: PlattScaling::default(),
            facts: TrainingFacts::default(),
        }],
    }
}

#[test]
fn a_matched_filter_finds_targets_of_other_sizes_and_places() {
    // Targets of 30 px (found in the upsampled octave) and 64 px (below the image's
    // resolution); the template was cut at 42 px. The pyramid's step (7 %) and its 8-px block
    // grid bound the localisation error to a fraction of a cell: IoU >= 0.6 leaves margin.
    let model = template_model();
    let truth = [[20.0, 30.0, 30.0, 30.0], [90.0, 40.0, 64.0, 64.0]];
    let img = target_image(200, 140, &[(20.0, 30.0, 30.0), (90.0, 40.0, 64.0)], 7);
    let dets = detect(
        &model,
        &img,
        &DetectOptions {
            min_raw_score: 0.0,
            ..Default::default()
        },
    );
    for t in truth {
        let best = dets.iter().map(|d| box_iou(d.bbox, t)).fold(0.0, f64::max);
        assert!(best >= 0.6, "target {t:?}: best IoU {best}");
    }
    // The two best detections are the targets.
    for d in &dets[..2] {
        assert!(truth.iter().any(|t| box_iou(d.bbox, *t) >= 0.5), "{d:?}");
    }
    // NMS left no two detections overlapping more than 0.5; scores descend; boxes in the image.
    for (i, a) in dets.iter().enumerate() {
        assert!(
            a.bbox[0] >= 0.0 && a.bbox[1] >= 0.0 && a.bbox[0] + a.bbox[2] <= 200.0 && a.bbox[1] + a.bbox[3] <= 140.0
        );
        for b in &dets[i + 1..] {
            assert!(box_iou(a.bbox, b.bbox) <= 0.5);
            assert!(a.score >= b.score);
        }
    }
}

#[test]
fn detections_are_capped_and_the_same_for_any_thread_count() {
    let model = template_model();
    let img = target_image(160, 120, &[(40.0, 40.0, 40.0)], 3);
    let opts = DetectOptions {
        min_raw_score: -10.0,
        max_detections: 7,
        ..Default::default()
    };
    let run = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
            .install(|| detect(&model, &img, &opts))
    };
    let one = run(1);
    assert_eq!(one.len(), 7);
    assert_eq!(one, run(3));
}

#[test]
fn matching_is_greedy_by_score_and_one_to_one() {
    let obj = |c: &str, b: [f64; 4]| LabelledBox {
        category: c.into(),
        bbox: b,
        visible_fraction: 1.0,
        truncated: false,
    };
    let det = |c: &str, b: [f64; 4], s: f64| Detection {
        category: c.into(),
        bbox: b,
        score: s,
        raw_score: s,
    };
    let objects = [
        obj("a", [0.0, 0.0, 10.0, 10.0]),
        obj("a", [50.0, 0.0, 10.0, 10.0]),
        obj("b", [0.0, 0.0, 10.0, 10.0]),
    ];
    let dets = [
        det("a", [1.0, 0.0, 10.0, 10.0], 0.5), // IoU 90/110 = 0.82 with the first: duplicate of the next
        det("a", [0.0, 0.0, 10.0, 10.0], 0.9), // exact: takes the first object
        det("a", [52.0, 0.0, 10.0, 10.0], 0.4), // IoU 80/120 = 0.67 with the second
        det("b", [0.0, 0.0, 10.0, 10.0], 0.8), // other category: not matched for `a`
        det("a", [20.0, 20.0, 10.0, 10.0], 0.7), // nothing there
    ];
    let (hit, n) = match_detections(&dets, &objects, "a", 0.5);
    assert_eq!(n, 2);
    assert_eq!(hit, vec![false, true, true, false, false]);
}
