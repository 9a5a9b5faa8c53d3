//! A sequence's `annotations.json` (COCO, see [`super::coco`]) built from its frames' labels
//! in memory, frame by frame as they are rendered: no file is read back.

use super::coco::{
    CocoCategory, CocoFile, CocoImage, CocoInfo, ObjectLabels, annotations_for_frame, pad_keypoints_to_categories,
    write_coco,
};
use super::names::{ANNOTATIONS_JSON, IMAGE_PNG};
use super::truth::{FrameLabels, FrameTruth};
use crate::error::Result;
use crate::scene::Scene;
use crate::truth::labels::{ObjectTruth, SceneFeatures};
use std::path::{Path, PathBuf};

/// The COCO file of one sequence, frames added in order. Image ids are `k + 1`; categories
/// are the scene's classes (id = class id), each with its keypoint names, skeleton
/// ([`SceneFeatures::skeleton`] of its instance with the most keypoints) and OKS sigmas for a
/// per-category keypoint evaluation. Only the COCO records are kept (one RLE per visible
/// object), not the frames.
#[derive(Clone, Debug)]
pub struct SequenceAnnotations {
    file: CocoFile,
    sequence: String,
}

impl SequenceAnnotations {
    /// An empty file for `scene`, whose images belong to the sequence named `sequence` (the
    /// sequence folder's name); `features` are the scene's ([`SceneFeatures::new`]).
    pub fn new(scene: &Scene, features: &SceneFeatures, sequence: &str) -> Self {
        let file = CocoFile {
            info: CocoInfo {
                // The file name only: the same sequence written to another folder is the same file.
                description: format!(
                    "camsim ground truth of {}",
                    scene
                        .source
                        .file_name()
                        .map(|s| s.to_string_lossy())
                        .unwrap_or_default()
                ),
                version: env!("CARGO_PKG_VERSION").into(),
                ..Default::default()
            },
            categories: scene
                .classes
                .iter()
                .enumerate()
                .map(|(i, name)| CocoCategory {
                    id: i as u32 + 1,
                    name: name.clone(),
                    skeleton: class_skeleton(scene, features, i as u32 + 1),
                    ..Default::default()
                })
                .collect(),
            ..Default::default()
        };
        Self {
            file,
            sequence: sequence.to_string(),
        }
    }

    /// Adds the frame whose truth is `ft`; its image is `{prefix}image.png` relative to the
    /// annotation file (`prefix` is `""` or `"frame_NNNNNN/"`).
    pub fn add(&mut self, prefix: &str, ft: &FrameTruth) {
        self.add_labels(prefix, &ft.labels(), &ft.truth.instance_id());
    }

    /// Adds a frame from its `labels.json` record and its row-major instance-id map
    /// (`image_size` values, 0 = background); the image is `{prefix}image.png`.
    pub fn add_labels(&mut self, prefix: &str, labels: &FrameLabels, instance_id: &[u32]) {
        let [w, h] = labels.image_size;
        let k = labels.frame;
        let image_id = k as u64 + 1;
        self.file.images.push(CocoImage {
            id: image_id,
            file_name: format!("{prefix}{IMAGE_PNG}"),
            width: w,
            height: h,
            sequence: Some(self.sequence.clone()),
            frame: Some(k),
            time_s: Some(labels.time_s),
        });
        let objects: Vec<ObjectLabels> = labels.objects.iter().map(coco_object).collect();
        let first = self.file.annotations.len() as u64 + 1;
        self.file
            .annotations
            .extend(annotations_for_frame(image_id, first, w, h, instance_id, &objects));
    }

    /// The finished file: every category's keypoints padded to its count
    /// ([`pad_keypoints_to_categories`]).
    pub fn into_coco(mut self) -> CocoFile {
        pad_keypoints_to_categories(&mut self.file);
        self.file
    }

    /// Writes the finished file as `annotations.json` in `sequence_dir`; returns its path.
    pub fn write(self, sequence_dir: &Path) -> Result<PathBuf> {
        let path = sequence_dir.join(ANNOTATIONS_JSON);
        write_coco(&path, &self.into_coco())?;
        Ok(path)
    }
}

/// The COCO skeleton of class `class_id`: that of its instance with the most keypoints (the
/// first such in file order), whose count names the category's keypoints.
fn class_skeleton(scene: &Scene, features: &SceneFeatures, class_id: u32) -> Vec<[u32; 2]> {
    let mut best: Option<usize> = None;
    for (i, inst) in scene.instances.iter().enumerate() {
        if inst.class_id == class_id && best.is_none_or(|b| features.keypoints[i].len() > features.keypoints[b].len()) {
            best = Some(i);
        }
    }
    best.map(|i| features.skeleton[i].clone()).unwrap_or_default()
}

/// One object's labels in the COCO writer's terms: boxes from pixel edges to COCO's corner
/// origin (`x = u + 0.5`), visibility 2 visible, 1 in view but occluded, 0 out of view.
fn coco_object(o: &ObjectTruth) -> ObjectLabels {
    let amodal_bbox = o.bbox_amodal.map_or([0.0; 4], |[x0, y0, x1, y1]| {
        [x0 as f64 + 0.5, y0 as f64 + 0.5, (x1 - x0) as f64, (y1 - y0) as f64]
    });
    ObjectLabels {
        instance_id: o.instance_id,
        class_id: o.class_id,
        amodal_bbox,
        amodal_area_px: o.amodal_px,
        keypoints_px: o
            .keypoints
            .iter()
            .map(|kp| {
                let [u, v] = kp.pixel.unwrap_or([-1.0, -1.0]);
                let vis = if kp.visible {
                    2
                } else if kp.in_view {
                    1
                } else {
                    0
                };
                ([u as f64, v as f64], kp.depth_z as f64, vis)
            })
            .collect(),
    }
}
