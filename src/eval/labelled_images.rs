//! The frames of a detection dataset as the detector's training and crop export read them:
//! `image.png` as an [`RgbImage32`] and the visible boxes of `labels.json`'s objects
//! (`truth.exr` is not read), background classes left out.

use std::path::Path;

use super::dataset::{EvalDataset, EvalFrame};
use crate::error::Result;
use crate::frame::bundle::FrameFolder;
use crate::vision::detect::crops::{BACKGROUND_CLASSES, LabelledBox, LabelledImage, coco_box_of_extent};
use crate::vision::rgb::RgbImage32;

/// Reads one frame: `image.png` and the non-background objects of `labels.json` that have a
/// visible box (`truth.exr` is not read).
pub fn read_labelled_image(frame: &EvalFrame) -> Result<LabelledImage> {
    let folder = FrameFolder::new(&frame.dir);
    let image = {
        let im = folder.image()?;
        RgbImage32::from_rgb8_raw(im.width as usize, im.height as usize, &im.rgb)
    };
    let labels = folder.labels()?;
    let objects = labels
        .objects
        .iter()
        .filter(|o| !BACKGROUND_CLASSES.contains(&o.class.as_str()))
        .filter_map(|o| {
            Some(LabelledBox {
                category: o.class.clone(),
                bbox: coco_box_of_extent(o.bbox_visible?),
                visible_fraction: o.visible_fraction,
                truncated: o.truncated,
            })
        })
        .collect();
    Ok(LabelledImage {
        key: frame.key.clone(),
        image,
        objects,
    })
}

/// Reads every frame below `dataset` ([`EvalDataset::open`]), in key order. Holds every
/// image in memory; [`read_labelled_image`] reads one at a time.
pub fn read_labelled_images(dataset: &Path) -> Result<Vec<LabelledImage>> {
    let ds = EvalDataset::open(dataset)?;
    ds.frames.iter().map(read_labelled_image).collect()
}
