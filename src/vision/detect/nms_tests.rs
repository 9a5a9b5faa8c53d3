use super::*;

fn det(category: &str, bbox: [f64; 4], score: f64) -> Detection {
    Detection {
        category: category.into(),
        bbox,
        score,
        raw_score: score,
    }
}

#[test]
fn overlapping_boxes_keep_the_best_and_distant_ones_survive() {
    // a and b: 10x10 boxes shifted by 2 px: IoU = 80 / 120 = 0.667 > 0.5, b is dropped.
    // c: shifted by 6 px from a: IoU = 40 / 160 = 0.25, kept. d: far away, kept.
    let dets = vec![
        det("robot", [2.0, 0.0, 10.0, 10.0], 0.8),
        det("robot", [0.0, 0.0, 10.0, 10.0], 0.9),
        det("robot", [6.0, 0.0, 10.0, 10.0], 0.7),
        det("robot", [100.0, 100.0, 10.0, 10.0], 0.1),
    ];
    let kept = nms(dets, 0.5);
    let boxes: Vec<[f64; 4]> = kept.iter().map(|d| d.bbox).collect();
    assert_eq!(
        boxes,
        vec![
            [0.0, 0.0, 10.0, 10.0],
            [6.0, 0.0, 10.0, 10.0],
            [100.0, 100.0, 10.0, 10.0]
        ]
    );
}

#[test]
fn suppression_is_greedy_not_transitive() {
    // a (best) suppresses b (IoU 0.667); c overlaps b (IoU 0.667) but a only at 0.25 > not
    // suppressed, because b was dropped before it could suppress anything.
    let dets = vec![
        det("crate", [0.0, 0.0, 10.0, 10.0], 0.9),
        det("crate", [3.0, 0.0, 10.0, 10.0], 0.8),
        det("crate", [6.0, 0.0, 10.0, 10.0], 0.7),
    ];
    let kept = nms(dets, 0.5);
    assert_eq!(kept.len(), 2);
    assert_eq!(kept[1].bbox, [6.0, 0.0, 10.0, 10.0]);
}

#[test]
fn categories_do_not_suppress_each_other_and_the_threshold_is_strict() {
    let dets = vec![
        det("robot", [0.0, 0.0, 10.0, 10.0], 0.9),
        det("crate", [0.0, 0.0, 10.0, 10.0], 0.5),
        // IoU with the robot box exactly 0.5 (10x10 vs 10x20 containing it: 100 / 200): kept,
        // only IoU > threshold suppresses.
        det("robot", [0.0, 0.0, 10.0, 20.0], 0.4),
    ];
    let kept = nms(dets, 0.5);
    assert_eq!(kept.len(), 3);
    assert_eq!(kept.iter().map(|d| d.score).collect::<Vec<_>>(), vec![0.9, 0.5, 0.4]);
    // At a threshold of 0.3 the second robot box goes.
    let dets = kept.clone();
    assert_eq!(nms(dets, 0.3).len(), 2);
}

#[test]
fn identical_boxes_keep_one_and_empty_input_is_fine() {
    let dets = vec![det("figure", [5.0, 5.0, 20.0, 40.0], 0.3); 4];
    assert_eq!(nms(dets, 0.5).len(), 1);
    assert!(nms(Vec::new(), 0.5).is_empty());
}

#[test]
fn index_nms_keeps_the_same_boxes_as_detection_nms() {
    let boxes = [
        [0.0, 0.0, 10.0, 10.0],
        [1.0, 1.0, 10.0, 10.0],
        [30.0, 30.0, 10.0, 10.0],
        [2.0, 0.0, 10.0, 10.0],
    ];
    let scores = [0.5, 0.9, 0.3, 0.9];
    // Best first, ties by input order: 1 (0.9), then 3 (0.9, IoU with 1 = 81/119 > 0.5:
    // dropped), 0 (IoU 81/119 with 1: dropped), 2 (far).
    assert_eq!(nms_indices(&boxes, &scores, 0.5), vec![1, 2]);
    let dets: Vec<Detection> = boxes.iter().zip(scores).map(|(b, s)| det("a", *b, s)).collect();
    let kept: Vec<[f64; 4]> = nms(dets, 0.5).iter().map(|d| d.bbox).collect();
    assert_eq!(kept, vec![boxes[1], boxes[2]]);
    assert!(nms_indices(&[], &[], 0.5).is_empty());
}
