//! Unit tests of [`super`] (the COCO writer and reader), kept apart to keep coco.rs short.

use super::*;

/// An 8 x 6 instance map: instance 3 a 3 x 2 block partly hidden by 5; 5 an L shape; 9 a
/// single pixel in the bottom-right corner.
fn frame() -> (u32, u32, Vec<u32>) {
    let rows = ["00000000", "03330000", "03355500", "00005000", "00005000", "00000009"];
    let ids = rows
        .iter()
        .flat_map(|r| r.chars().map(|c| c.to_digit(10).unwrap()))
        .collect();
    (8, 6, ids)
}

type Keypoints<'a> = &'a [([f64; 2], f64, u8)];

fn object(instance_id: u32, class_id: u32, amodal_bbox: [f64; 4], area: u64, kp: Keypoints) -> ObjectLabels {
    let (amodal_area_px, keypoints_px) = (area, kp.to_vec());
    ObjectLabels {
        instance_id,
        class_id,
        amodal_bbox,
        amodal_area_px,
        keypoints_px,
    }
}

fn objects() -> Vec<ObjectLabels> {
    // Keypoints of 5: inside, outside (x = -0.1), inside (x = 7.9, y = 5.9), not labelled.
    let kp5 = [
        ([4.0, 2.0], 1.5, 2),
        ([-0.6, 3.0], 1.5, 2),
        ([7.4, 5.4], 1.5, 1),
        ([4.0, 4.0], 1.6, 0),
    ];
    vec![
        object(5, 2, [3.0, 2.0, 3.0, 3.0], 5, &kp5),
        object(7, 1, [0.0, 0.0, 1.0, 1.0], 4, &[]), // not in the map: no annotation
        object(
            3,
            1,
            coco_bbox_from_pixel_extents(1, 1, 4, 2),
            8,
            &[([1.0, 1.0], 2.0, 2)],
        ),
        object(9, 1, [7.0, 5.0, 1.0, 1.0], 0, &[]),
    ]
}

/// The test file: header entries parsed from JSON (missing fields take their defaults),
/// then the annotations of [`frame`], padded.
fn file() -> CocoFile {
    let (w, h, ids) = frame();
    let mut file: CocoFile = serde_json::from_str(
        r#"{"info": {"year": 2026, "description": "camsim test"},
            "images": [{"id": 4, "file_name": "frame_000000/image.png", "width": 8, "height": 6,
                        "sequence": "seq", "frame": 0, "time_s": 0.3333333333333333}],
            "categories": [{"id": 1, "name": "box"},
                           {"id": 2, "name": "ell", "supercategory": "shape", "skeleton": [[1, 2]]}],
            "annotations": []}"#,
    )
    .unwrap();
    assert_eq!(file.images[0].time_s, Some(1.0 / 3.0));
    file.annotations = annotations_for_frame(4, 10, w, h, &ids, &objects());
    pad_keypoints_to_categories(&mut file);
    file
}

#[test]
fn annotations_match_the_instance_map() {
    let (w, h, ids) = frame();
    let anns = annotations_for_frame(4, 10, w, h, &ids, &objects());
    assert_eq!(
        anns.iter().map(|a| (a.id, a.camsim_instance_id)).collect::<Vec<_>>(),
        [(10, 5), (11, 3), (12, 9)]
    );
    for a in &anns {
        let mask: Vec<bool> = ids.iter().map(|&i| i == a.camsim_instance_id).collect();
        let rle = a.mask_rle().unwrap();
        assert_eq!(rle.to_mask(), mask);
        assert_eq!(a.segmentation.size, [h, w]);
        assert_eq!(a.area, mask.iter().filter(|&&m| m).count() as f64);
        assert_eq!((a.image_id, a.iscrowd), (4, 0));
    }
    // The boxes are the extents of each id in `frame`'s rows.
    let [ell, block, corner] = &anns[..] else { panic!() };
    assert_eq!((ell.category_id, ell.bbox, ell.area), (2, [3.0, 2.0, 3.0, 3.0], 5.0));
    assert_eq!(ell.camsim_visible_fraction, 1.0);
    assert_eq!(
        ell.keypoints,
        [4.5, 2.5, 2.0, 0.0, 0.0, 0.0, 7.9, 5.9, 1.0, 0.0, 0.0, 0.0]
    );
    assert_eq!(ell.num_keypoints, 2);
    assert_eq!(ell.camsim_keypoints_px[1], [-0.6, 3.0, 1.5]);
    assert_eq!(ell.camsim_keypoints_px.len(), 4);
    assert_eq!(
        (block.bbox, block.area, block.camsim_visible_fraction),
        ([1.0, 1.0, 3.0, 2.0], 5.0, 5.0 / 8.0)
    );
    assert_eq!(block.camsim_amodal_bbox, [1.0, 1.0, 4.0, 2.0]);
    assert_eq!((block.keypoints.clone(), block.num_keypoints), (vec![1.5, 1.5, 2.0], 1));
    assert_eq!(
        (corner.bbox, corner.camsim_visible_fraction),
        ([7.0, 5.0, 1.0, 1.0], 1.0)
    );
    assert!(annotations_for_frame(0, 0, w, h, &vec![0; ids.len()], &objects()).is_empty());
}

#[test]
fn keypoints_are_padded_to_the_category() {
    let f = file();
    assert_eq!(f.categories[0].keypoints, ["k0"]);
    assert_eq!(f.categories[1].keypoints, keypoint_names(4));
    let corner = &f.annotations[2];
    assert_eq!((corner.keypoints.clone(), corner.num_keypoints), (vec![0.0; 3], 0));
    assert_eq!(f.annotations[0].keypoints.len(), 12);
    // One OKS sigma per keypoint, for a per-category keypoint evaluation; skeleton pairs
    // within the count are kept, others dropped.
    assert_eq!(f.categories[0].camsim_kpt_oks_sigmas, [KPT_OKS_SIGMA]);
    assert_eq!(f.categories[1].camsim_kpt_oks_sigmas, [KPT_OKS_SIGMA; 4]);
    assert_eq!(f.categories[1].skeleton, [[1, 2]]);
    let mut g = file();
    g.categories[1].skeleton = vec![[1, 2], [4, 5], [0, 1]];
    pad_keypoints_to_categories(&mut g);
    assert_eq!(g.categories[1].skeleton, [[1, 2]]);
}

#[test]
fn write_read_round_trip_is_exact_and_deterministic() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("annotations.json");
    let f = file();
    write_coco(&path, &f).unwrap();
    let first = std::fs::read(&path).unwrap();
    assert_eq!(read_coco(&path).unwrap(), f);
    write_coco(&path, &f).unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), first);
    let text = String::from_utf8(first).unwrap();
    assert!(text.starts_with(r#"{"info":{"year":2026,"#), "{text}");
    assert!(text.contains(r#""segmentation":{"size":[6,8],"counts":""#), "{text}");
    assert_eq!(text.lines().count(), 1);
}

#[test]
fn read_reports_json_errors_with_file_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.json");
    let text = "{\"images\": [\n  {\"id\": 1, \"file_name\": \"a.png\",\n   \"width\": \"wïde\", \"height\": 2}],\n}";
    std::fs::write(&path, text).unwrap();
    let err = read_coco(&path).unwrap_err();
    let Error::Input { file, line, column, .. } = &err else {
        panic!("{err}")
    };
    // serde_json says byte column 19 (the closing quote; "ï" is two bytes): character 18.
    assert_eq!((file.as_path(), *line, *column), (path.as_path(), 3, 18));
    let msg = err.to_string();
    assert!(
        msg.starts_with(&format!("{}:3:18: invalid type: string \"wïde\"", path.display())),
        "{msg}"
    );
    std::fs::write(&path, "{\"images\": [], \"categories\": []").unwrap();
    let msg = read_coco(&path).unwrap_err().to_string();
    assert!(msg.contains("bad.json:1:") && msg.contains("EOF"), "{msg}");
    let missing = dir.path().join("missing.json");
    assert!(read_coco(&missing).unwrap_err().to_string().contains("missing.json"));
}

#[test]
fn read_reports_inconsistent_files() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("a.json");
    // case!(f => mutation of the test file f, what the error must say after "PATH: ").
    macro_rules! case {
        ($f:ident => $mutate:expr, $what:expr) => {{
            let mut $f = file();
            $mutate;
            std::fs::write(&path, serde_json::to_vec(&$f).unwrap()).unwrap();
            let msg = read_coco(&path).unwrap_err().to_string();
            assert!(msg.starts_with(&format!("{}: {}", path.display(), $what)), "{msg}");
        }};
    }
    case!(f => f.annotations[1].segmentation.counts.push('1'),
          "annotation 11: segmentation: COCO RLE counts string: the counts sum to 50");
    case!(f => f.annotations[0].segmentation.counts.insert(0, '~'),
          "annotation 10: segmentation: COCO RLE counts string: invalid character '~' at byte 0");
    case!(f => f.annotations[2].image_id = 99, "annotation 12: image_id 99 is not in \"images\"");
    case!(f => f.annotations[2].category_id = 7, "annotation 12: category_id 7 is not in \"categories\"");
    case!(f => f.annotations[2].segmentation.size = [8, 6],
          "annotation 12: segmentation size [8, 6] is not image 4's [height, width] [6, 8]");
    case!(f => f.annotations[2].id = 10, "annotation 10: the id appears more than once");
    case!(f => f.annotations[0].keypoints.pop(),
          "annotation 10: 11 keypoint values are not whole (x, y, v) triplets");
    case!(f => f.images.push(f.images[0].clone()), "image id 4 appears more than once");
    case!(f => f.categories.push(f.categories[0].clone()), "category id 1 appears more than once");
}

#[test]
fn write_refuses_non_finite_values() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("a.json");
    let mut f = file();
    f.annotations[1].camsim_keypoints_px[0][2] = f64::INFINITY;
    let msg = write_coco(&path, &f).unwrap_err().to_string();
    assert!(msg.contains("annotation 11") && msg.contains("not finite"), "{msg}");
    let mut f = file();
    f.images[0].time_s = Some(f64::NAN);
    assert!(
        write_coco(&path, &f)
            .unwrap_err()
            .to_string()
            .contains("image 4: time_s")
    );
    assert!(!path.exists());
}
