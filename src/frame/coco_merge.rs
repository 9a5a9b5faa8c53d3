//! One COCO ground-truth file for a whole dataset, merged from its sequences'
//! `annotations.json` files: what `camsim eval detection` scores against and writes as
//! `ground_truth.json`, and what any other detector's COCO results must refer to.
//!
//! ## Ids (stable, so a results file made once stays valid)
//!
//! - **Images**: the dataset's frames in key order (`sequence_000000/frame_000000`, ...) get
//!   ids 1, 2, ...; `file_name` is the frame's key followed by `/image.png`, relative to the
//!   dataset root.
//! - **Categories**: every class name of the dataset except the background classes
//!   ([`BACKGROUND_CLASSES`]: `ground` and `distractor`), sorted by name, get ids 1, 2, ...
//! - **Annotations**: in image order, then in each sequence file's order, ids 1, 2, ...;
//!   background-class objects are left out. Boxes, areas (visible mask pixels), masks and the
//!   `camsim_*` fields are copied; keypoints are dropped (their names differ between
//!   sequences; each sequence's own file keeps them).

use std::collections::{BTreeSet, HashMap};
use std::path::Path;

use super::coco::{CocoCategory, CocoFile, CocoImage, CocoInfo, read_coco};
use super::names::{ANNOTATIONS_JSON, IMAGE_PNG};
use crate::error::{Error, Result};

/// Classes that are scenery, not objects to detect: the generator's ground and its clutter.
pub const BACKGROUND_CLASSES: [&str; 2] = ["ground", "distractor"];

/// A frame as the merge sees it: its key (relative path, `/`-separated) and its sequence's
/// folder key (empty for frames in the dataset root).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MergeFrame {
    /// The frame's key (`sequence_000001/frame_000000`).
    pub key: String,
    /// The key of the folder holding it and its `annotations.json` (`sequence_000001`).
    pub sequence_key: String,
}

/// Merges the `annotations.json` of every sequence below `root` into one file whose image
/// `i + 1` is `frames[i]` (see the module docs for the ids). Errors name the sequence file
/// that is missing or malformed, or a frame its file does not list.
pub fn merge_annotations(root: &Path, frames: &[MergeFrame]) -> Result<CocoFile> {
    let mut by_sequence: HashMap<&str, CocoFile> = HashMap::new();
    for f in frames {
        if !by_sequence.contains_key(f.sequence_key.as_str()) {
            let path = root.join(&f.sequence_key).join(ANNOTATIONS_JSON);
            if !path.is_file() {
                return Err(Error::Dataset {
                    path,
                    message: "missing (every sequence folder of a dataset written with ground truth has one; \
                              re-render the sequence)"
                        .into(),
                });
            }
            by_sequence.insert(f.sequence_key.as_str(), read_coco(&path)?);
        }
    }
    let names: BTreeSet<&str> = by_sequence
        .values()
        .flat_map(|c| c.categories.iter().map(|k| k.name.as_str()))
        .filter(|n| !BACKGROUND_CLASSES.contains(n))
        .collect();
    let category_id: HashMap<&str, u32> = names.iter().enumerate().map(|(i, n)| (*n, i as u32 + 1)).collect();
    let mut out = CocoFile {
        info: CocoInfo {
            description: format!("camsim ground truth of the dataset {}", root.display()),
            version: env!("CARGO_PKG_VERSION").into(),
            ..Default::default()
        },
        categories: names
            .iter()
            .map(|n| CocoCategory {
                id: category_id[n],
                name: n.to_string(),
                ..Default::default()
            })
            .collect(),
        ..Default::default()
    };
    for (i, f) in frames.iter().enumerate() {
        let file = &by_sequence[f.sequence_key.as_str()];
        let frame_dir = f.key.rsplit('/').next().unwrap_or(&f.key);
        let wanted = format!("{frame_dir}/{IMAGE_PNG}");
        let image = file
            .images
            .iter()
            .find(|im| im.file_name == wanted)
            .ok_or_else(|| Error::Dataset {
                path: root.join(&f.sequence_key).join(ANNOTATIONS_JSON),
                message: format!(
                    "no image {wanted} for frame {} (the file and the frame folders disagree; re-render)",
                    f.key
                ),
            })?;
        let image_id = i as u64 + 1;
        out.images.push(CocoImage {
            id: image_id,
            file_name: format!("{}/{IMAGE_PNG}", f.key),
            ..image.clone()
        });
        let local: HashMap<u32, &str> = file.categories.iter().map(|c| (c.id, c.name.as_str())).collect();
        for a in file.annotations.iter().filter(|a| a.image_id == image.id) {
            let Some(&cat) = local.get(&a.category_id).and_then(|n| category_id.get(n)) else {
                continue;
            };
            let mut a = a.clone();
            a.id = out.annotations.len() as u64 + 1;
            a.image_id = image_id;
            a.category_id = cat;
            a.keypoints.clear();
            a.num_keypoints = 0;
            out.annotations.push(a);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::coco::{CocoAnnotation, write_coco};

    fn sequence(categories: &[(u32, &str)], frames: u64, per_frame: &[u32]) -> CocoFile {
        let mut f = CocoFile {
            categories: categories
                .iter()
                .map(|(id, n)| CocoCategory {
                    id: *id,
                    name: n.to_string(),
                    ..Default::default()
                })
                .collect(),
            ..Default::default()
        };
        for k in 0..frames {
            f.images.push(CocoImage {
                id: k + 1,
                file_name: format!("frame_{k:06}/image.png"),
                width: 8,
                height: 6,
                ..Default::default()
            });
            for &c in per_frame {
                f.annotations.push(CocoAnnotation {
                    id: f.annotations.len() as u64 + 1,
                    image_id: k + 1,
                    category_id: c,
                    bbox: [1.0, 1.0, 2.0, 3.0],
                    area: 6.0,
                    // Columns 1..=2, rows 1..=3 of the 8 x 6 image: the box above.
                    segmentation: crate::frame::coco::RleJson::from_rle(&crate::truth::rle::Rle::from_fn(8, 6, |i| {
                        (1..=2).contains(&(i % 8)) && (1..=3).contains(&(i / 8))
                    })),
                    keypoints: vec![1.0, 1.0, 2.0],
                    num_keypoints: 1,
                    ..Default::default()
                });
            }
        }
        f
    }

    #[test]
    fn categories_are_unified_by_name_and_images_numbered_in_key_order() {
        let dir = tempfile::tempdir().unwrap();
        // Two sequences numbering the same classes differently, with ground and a distractor.
        let a = sequence(&[(1, "ground"), (2, "robot"), (3, "crate")], 2, &[1, 2, 3]);
        let b = sequence(
            &[(1, "ground"), (2, "crate"), (3, "distractor"), (4, "figure")],
            1,
            &[2, 3, 4],
        );
        for (name, file) in [("sequence_000000", &a), ("sequence_000001", &b)] {
            std::fs::create_dir_all(dir.path().join(name)).unwrap();
            write_coco(&dir.path().join(name).join(ANNOTATIONS_JSON), file).unwrap();
        }
        let frames: Vec<MergeFrame> = [("sequence_000000", 0), ("sequence_000000", 1), ("sequence_000001", 0)]
            .iter()
            .map(|(s, k)| MergeFrame {
                key: format!("{s}/frame_{k:06}"),
                sequence_key: s.to_string(),
            })
            .collect();
        let m = merge_annotations(dir.path(), &frames).unwrap();
        let names: Vec<(u32, &str)> = m.categories.iter().map(|c| (c.id, c.name.as_str())).collect();
        assert_eq!(names, [(1, "crate"), (2, "figure"), (3, "robot")]);
        let ids: Vec<(u64, &str)> = m.images.iter().map(|i| (i.id, i.file_name.as_str())).collect();
        assert_eq!(
            ids,
            [
                (1, "sequence_000000/frame_000000/image.png"),
                (2, "sequence_000000/frame_000001/image.png"),
                (3, "sequence_000001/frame_000000/image.png")
            ]
        );
        // Frames 1-2: robot (3) and crate (1); frame 3: crate (1) and figure (2).
        let anns: Vec<(u64, u64, u32)> = m
            .annotations
            .iter()
            .map(|a| (a.id, a.image_id, a.category_id))
            .collect();
        assert_eq!(anns, [(1, 1, 3), (2, 1, 1), (3, 2, 3), (4, 2, 1), (5, 3, 1), (6, 3, 2)]);
        assert!(
            m.annotations
                .iter()
                .all(|a| a.keypoints.is_empty() && a.num_keypoints == 0)
        );
    }

    #[test]
    fn a_missing_sequence_file_is_named() {
        let dir = tempfile::tempdir().unwrap();
        let frames = [MergeFrame {
            key: "s/frame_000000".into(),
            sequence_key: "s".into(),
        }];
        let e = merge_annotations(dir.path(), &frames).unwrap_err().to_string();
        assert!(e.contains("annotations.json: missing"), "{e}");
    }
}
