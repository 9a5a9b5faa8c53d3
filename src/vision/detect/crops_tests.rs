use super::*;

/// A `w` x `h` image whose pixel (x, y) is `[x / w, y / h, 0.5]` (distinct columns, so a
/// mirror image is recognisable).
fn ramp(w: usize, h: usize) -> RgbImage32 {
    let data = (0..h)
        .flat_map(|y| (0..w).map(move |x| [x as f32 / w as f32, y as f32 / h as f32, 0.5]))
        .collect();
    RgbImage32 {
        width: w,
        height: h,
        data,
    }
}

fn object(category: &str, bbox: [f64; 4], visible_fraction: f64, truncated: bool) -> LabelledBox {
    LabelledBox {
        category: category.into(),
        bbox,
        visible_fraction,
        truncated,
    }
}

fn image_with(objects: Vec<LabelledBox>) -> LabelledImage {
    LabelledImage {
        key: "sequence_000000/frame_000000".into(),
        image: ramp(320, 240),
        objects,
    }
}

fn assert_close(a: [f64; 4], b: [f64; 4]) {
    assert!(a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-12), "{a:?} vs {b:?}");
}

#[test]
fn dalal_triggs_person_gets_the_64x128_window() {
    // Dalal & Triggs: a 48x96 person centred in a 64x128 window (16 px margin in total).
    // To rounding (1e-12 px: a few ulps of 128).
    let w = object_window([100.0, 50.0, 48.0, 96.0], [64, 128], 0.125);
    assert_close(w, [92.0, 34.0, 64.0, 128.0]);
    assert_close(window_object(w, [64, 128], 0.125), [100.0, 50.0, 48.0, 96.0]);
}

#[test]
fn object_window_grows_the_smaller_side_to_the_window_aspect() {
    for (bbox, window) in [
        ([10.0, 20.0, 30.0, 90.0], [64, 128]), // too narrow: width grows
        ([10.0, 20.0, 80.0, 40.0], [64, 128]), // too wide: height grows
        ([5.5, 7.25, 33.0, 11.0], [96, 64]),   // a landscape window
    ] {
        let aspect = window[0] as f64 / window[1] as f64;
        let w = object_window(bbox, window, 0.1);
        // The window's aspect, to rounding.
        assert!((w[2] / w[3] - aspect).abs() < 1e-12, "{w:?}");
        // The same centre.
        assert!((w[0] + w[2] / 2.0 - (bbox[0] + bbox[2] / 2.0)).abs() < 1e-12);
        assert!((w[1] + w[3] / 2.0 - (bbox[1] + bbox[3] / 2.0)).abs() < 1e-12);
        // The claimed object box holds the object, touching it on the larger side.
        let o = window_object(w, window, 0.1);
        assert!(o[0] <= bbox[0] + 1e-12 && o[1] <= bbox[1] + 1e-12);
        assert!(o[0] + o[2] >= bbox[0] + bbox[2] - 1e-12 && o[1] + o[3] >= bbox[1] + bbox[3] - 1e-12);
        assert!((o[2] - bbox[2]).abs() < 1e-12 || (o[3] - bbox[3]).abs() < 1e-12);
        // Round trips: window -> object -> window is exact for every window, and object ->
        // window -> object is exact for a box of the window's aspect.
        let back = object_window(o, window, 0.1);
        for k in 0..4 {
            assert!((back[k] - w[k]).abs() < 1e-12, "{back:?} vs {w:?}");
        }
        let again = window_object(back, window, 0.1);
        for k in 0..4 {
            assert!((again[k] - o[k]).abs() < 1e-12, "{again:?} vs {o:?}");
        }
    }
}

#[test]
fn visible_extent_converts_like_the_coco_writer() {
    // A mask over columns 3..=12 and rows 5..=9 has the camsim extent [2.5, 4.5, 12.5, 9.5];
    // the COCO writer's box of the same pixels is [3, 5, 10, 5].
    let coco = coco_box_of_extent([2.5, 4.5, 12.5, 9.5]);
    assert_eq!(coco, [3.0, 5.0, 10.0, 5.0]);
}

#[test]
fn box_iou_of_literal_boxes() {
    // Overlap 1 x 1 of two 2 x 2 boxes: 1 / (4 + 4 - 1).
    assert!((box_iou([0.0, 0.0, 2.0, 2.0], [1.0, 1.0, 2.0, 2.0]) - 1.0 / 7.0).abs() < 1e-15);
    assert_eq!(box_iou([0.0, 0.0, 2.0, 2.0], [2.0, 0.0, 2.0, 2.0]), 0.0);
    assert_eq!(box_iou([3.0, 4.0, 5.0, 6.0], [3.0, 4.0, 5.0, 6.0]), 1.0);
}

#[test]
fn positives_one_per_qualifying_object_and_its_mirror() {
    let opts = CropOptions {
        window_px: [16, 32],
        ..CropOptions::default()
    };
    let img = image_with(vec![
        object("robot", [40.0, 30.0, 30.0, 60.0], 0.9, false),   // kept
        object("robot", [150.0, 30.0, 30.0, 60.0], 0.4, false),  // too occluded
        object("robot", [200.0, 30.0, 30.0, 60.0], 0.9, true),   // truncated
        object("robot", [250.0, 30.0, 12.0, 20.0], 1.0, false),  // 20 px < 24 px tall
        object("robot", [100.0, 100.0, 12.0, 24.0], 0.5, false), // kept: at both limits
        object("crate", [40.0, 130.0, 50.0, 50.0], 1.0, false),  // another category
    ]);
    let plain = positive_crops(
        &img,
        "robot",
        &CropOptions {
            flip: false,
            ..opts.clone()
        },
    );
    assert_eq!(plain.len(), 2);
    let flipped = positive_crops(&img, "robot", &opts);
    assert_eq!(flipped.len(), 4);
    assert_eq!(positive_crops(&img, "crate", &opts).len(), 2);
    assert_eq!(positive_crops(&img, "figure", &opts).len(), 0);
    // Each positive is followed by its mirror: same window, columns reversed.
    for pair in flipped.chunks(2) {
        let (a, b) = (&pair[0], &pair[1]);
        assert!(a.positive && b.positive && !a.flipped && b.flipped);
        assert_eq!(a.window_box, b.window_box);
        assert_eq!((a.image.width, a.image.height), (16, 32));
        for y in 0..32 {
            for x in 0..16 {
                // The same taps in reverse order: equal to f32 rounding of a sum of a few
                // terms of values <= 1.
                let (p, q) = (a.image.data[y * 16 + x], b.image.data[y * 16 + 15 - x]);
                assert!((0..3).all(|c| (p[c] - q[c]).abs() < 1e-6), "{p:?} vs {q:?} at {x},{y}");
            }
        }
    }
    assert_eq!(
        plain[0].window_box,
        object_window([40.0, 30.0, 30.0, 60.0], [16, 32], 0.125)
    );
    assert_eq!(plain[0].source, img.key);
}

#[test]
fn negatives_never_overlap_an_object_of_the_category() {
    let opts = CropOptions {
        window_px: [16, 32],
        negatives_per_image: 200,
        ..CropOptions::default()
    };
    // Objects of every size, the truncated and occluded ones included: a negative must
    // avoid them all.
    let img = image_with(vec![
        object("robot", [40.0, 30.0, 30.0, 60.0], 0.9, false),
        object("robot", [150.0, 80.0, 60.0, 120.0], 0.2, false),
        object("robot", [290.0, 10.0, 30.0, 50.0], 0.9, true),
        object("robot", [100.0, 200.0, 8.0, 16.0], 1.0, false),
        object("crate", [200.0, 20.0, 50.0, 50.0], 1.0, false),
    ]);
    let mut rng = RandomStream::seeded(7);
    let negs = random_negative_crops(&img, "robot", &opts, &mut rng);
    // The objects leave most of the image free: every wanted negative is found.
    assert_eq!(negs.len(), 200);
    let mut crate_overlaps = 0;
    for n in &negs {
        assert!(!n.positive && !n.flipped && n.category == "robot");
        let claimed = window_object(n.window_box, opts.window_px, opts.context_fraction);
        for o in img.objects.iter().filter(|o| o.category == "robot") {
            assert!(
                box_iou(claimed, o.bbox) < 0.3,
                "{:?} overlaps {:?}",
                n.window_box,
                o.bbox
            );
        }
        let [x, y, w, h] = n.window_box;
        // Inside the image, of the window's aspect, at least min_height_px of object.
        assert!(x >= 0.0 && y >= 0.0 && x + w <= 320.0 + 1e-9 && y + h <= 240.0 + 1e-9);
        assert!((w / h - 0.5).abs() < 1e-12);
        assert!(h * 0.75 >= 24.0 - 1e-9);
        assert_eq!((n.image.width, n.image.height), (16, 32));
        if box_iou(claimed, img.objects[4].bbox) >= 0.3 {
            crate_overlaps += 1;
        }
    }
    // Other categories are not avoided (only counted here; they may or may not be hit).
    let _ = crate_overlaps;
    // The draws are a pure function of the stream.
    let again = random_negative_crops(&img, "robot", &opts, &mut RandomStream::seeded(7));
    let boxes = |v: &[Crop]| v.iter().map(|c| c.window_box).collect::<Vec<_>>();
    assert_eq!(boxes(&negs), boxes(&again));
}

#[test]
fn split_is_per_sequence_stable_and_balanced() {
    let n = 4000;
    let (mut val, mut val3, mut test3) = (0usize, 0usize, 0usize);
    for s in 0..n {
        let seq = format!("sequence_{s:06}");
        let a = split_of(&format!("{seq}/frame_000000"), 0.25, 3);
        // Every frame of a sequence lands in the same split, on every call.
        assert_eq!(a, split_of(&format!("{seq}/frame_000007"), 0.25, 3));
        assert_eq!(a, split_of(&format!("{seq}/frame_000000"), 0.25, 3));
        assert_ne!(a, Split::Test);
        let b = split_of3(&format!("{seq}/frame_000000"), 0.25, 0.25, 3);
        // The validation sequences are the same with and without a test split.
        assert_eq!(a == Split::Validation, b == Split::Validation);
        val += usize::from(a == Split::Validation);
        val3 += usize::from(b == Split::Validation);
        test3 += usize::from(b == Split::Test);
    }
    // Binomial(4000, 0.25): standard error sqrt(0.25 * 0.75 / 4000) = 0.0068; allow 4 SE.
    let tol = 4.0 * (0.25f64 * 0.75 / n as f64).sqrt();
    for count in [val, val3, test3] {
        assert!((count as f64 / n as f64 - 0.25).abs() < tol, "{count} of {n}");
    }
    // Another seed gives another assignment (a hash, not the key order): about 3/8 of the
    // sequences change (P(val under one seed, not the other) * 2 = 2 * 0.25 * 0.75).
    let changed = (0..n)
        .filter(|s| {
            let k = format!("sequence_{s:06}/frame_000000");
            split_of(&k, 0.25, 3) != split_of(&k, 0.25, 4)
        })
        .count();
    assert!((changed as f64 / n as f64 - 0.375).abs() < 4.0 * (0.375f64 * 0.625 / n as f64).sqrt());
    // A frame in the dataset's root is its own sequence.
    assert_eq!(sequence_of("frame_000003"), "frame_000003");
    assert_eq!(sequence_of("a/b/frame_000003"), "a/b");
}

#[test]
fn crops_csv_round_trips() {
    let records = vec![
        CropRecord {
            file: "robot/pos/000000.png".into(),
            category: "robot".into(),
            positive: true,
            split: Split::Train,
            source: "sequence_000001/frame_000000".into(),
            window_box: [-3.25, 0.1 + 0.2, 64.0 / 3.0, 1e-7],
            flipped: true,
        },
        CropRecord {
            file: "crate/neg/000001.png".into(),
            category: "crate".into(),
            positive: false,
            split: Split::Test,
            source: "odd, \"quoted\" name/frame_000002".into(),
            window_box: [1.0, 2.0, 3.0, 6.0],
            flipped: false,
        },
        CropRecord {
            file: "crate/neg/000002.png".into(),
            category: "crate".into(),
            positive: false,
            split: Split::Validation,
            source: "s/frame_000003".into(),
            window_box: [0.0, 0.0, 48.5, 97.0],
            flipped: false,
        },
    ];
    let text = crops_csv_text(&records);
    assert!(text.starts_with("file,category,label,split,source,x,y,w,h,flipped\n"));
    assert!(text.contains(",1,train,"));
    let back = parse_crops_csv(Path::new("crops.csv"), &text).unwrap();
    assert_eq!(back, records);
    // A bad row is reported at its line.
    let bad = text.replace(",0,test,", ",2,test,");
    match parse_crops_csv(Path::new("crops.csv"), &bad) {
        Err(Error::Input { line: 3, message, .. }) => assert!(message.contains("label"), "{message}"),
        other => panic!("expected an error at line 3, got {other:?}"),
    }
    assert!(parse_crops_csv(Path::new("crops.csv"), "x,y\n").is_err());
}
