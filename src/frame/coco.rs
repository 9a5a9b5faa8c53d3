//! COCO object-detection + keypoint annotation files (Lin et al. 2014, "Microsoft COCO: Common
//! Objects in Context"; the "Data format" of cocodataset.org), with camsim extensions.
//!
//! ## Conventions
//!
//! - **Coordinates**: COCO's continuous image coordinates put the top-left *corner* of the
//!   image at (0, 0), x right, y down, in pixels; pixel (column `i`, row `j`) covers
//!   `[i, i + 1] x [j, j + 1]`. camsim's pixel coordinates put the top-left pixel's *centre* at
//!   (0, 0), so a camsim `(u, v)` is COCO `(u + 0.5, v + 0.5)`.
//! - **Boxes** (`bbox`, `camsim_amodal_bbox`) are `[x, y, w, h]` in COCO coordinates; a mask's
//!   box is `[x_min_col, y_min_row, x_max_col - x_min_col + 1, y_max_row - y_min_row + 1]`
//!   (pycocotools `mask.toBbox`, see [`crate::truth::rle::Rle::bbox`]).
//! - **Masks**: every annotation's `segmentation` is a compressed COCO RLE (`{"size": [h, w],
//!   "counts": "..."}`), with `iscrowd = 0`. pycocotools (`annToMask`, `COCOeval` with
//!   `iouType="segm"`) reads these; COCO's own files use polygons for `iscrowd = 0`, so loaders
//!   that only accept polygons need a bitmask mode (detectron2: `INPUT.MASK_FORMAT=bitmask`).
//! - **Keypoints**: `keypoints` holds `x, y, v` triplets in COCO coordinates; `v = 0` not
//!   labelled or outside the image (written as `0, 0, 0`), `v = 1` labelled but occluded,
//!   `v = 2` visible. `num_keypoints` counts the triplets with `v > 0`. A COCO category has one
//!   keypoint list, so camsim names them `"k0".."k{n-1}"` with `n` the largest keypoint count
//!   among the category's instances, and pads shorter instances with `0, 0, 0`
//!   ([`pad_keypoints_to_categories`]). `skeleton` pairs are 1-based keypoint indices (COCO):
//!   camsim writes the mesh's feature edges that join two of its corners. Categories differ in
//!   their keypoint counts (a box 8, a quad 4, a sphere none), so COCO's keypoint evaluation
//!   runs **per category**: pycocotools `COCOeval(gt, dt, "keypoints")` with
//!   `params.catIds = [id]` and `params.kpt_oks_sigmas` set to the category's
//!   `camsim_kpt_oks_sigmas` (one per keypoint, [`KPT_OKS_SIGMA`]); over all categories at
//!   once, or with COCO's 17 person sigmas, it fails to broadcast. Categories without keypoints
//!   are skipped (and their detections left out of a keypoint results file: `loadRes` needs
//!   at least one keypoint per result).
//! - **Extensions**: fields that COCO does not define carry a `camsim_` prefix on annotations
//!   (images: `sequence`, `frame`, `time_s`, omitted when unset); COCO tools ignore them.
//! - **Files** are compact JSON (no indentation), fields in declaration order, arrays in the
//!   order given: the same [`CocoFile`] always gives the same bytes. Floats are written in their
//!   shortest round-trip form; non-finite floats are refused (JSON has none).

use crate::error::{Error, Result};
use crate::image::io::write_atomic;
use crate::truth::rle::{Rle, masks_by_instance};
use serde::{Deserialize, Serialize};
use std::collections::{HashMap, HashSet};
use std::path::Path;

/// A whole COCO annotation file.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CocoFile {
    /// Dataset description.
    #[serde(default)]
    pub info: CocoInfo,
    /// Licences (COCO's `licenses`); camsim writes an empty list.
    #[serde(default)]
    pub licenses: Vec<CocoLicense>,
    /// One entry per image file.
    pub images: Vec<CocoImage>,
    /// Object classes.
    pub categories: Vec<CocoCategory>,
    /// One entry per visible object instance per image.
    pub annotations: Vec<CocoAnnotation>,
}

/// COCO's `info` block; every field may be missing when read.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct CocoInfo {
    /// Year the dataset was made.
    pub year: u32,
    /// Dataset version.
    pub version: String,
    /// Free-text description.
    pub description: String,
    /// Who made it.
    pub contributor: String,
    /// Where it is published.
    pub url: String,
    /// Creation date, ISO 8601 (`YYYY-MM-DD` or a full timestamp).
    pub date_created: String,
}

/// A COCO licence entry.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct CocoLicense {
    /// Licence id.
    pub id: u32,
    /// Licence name.
    pub name: String,
    /// Licence URL.
    pub url: String,
}

/// A COCO image entry, with camsim's optional sequence fields.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CocoImage {
    /// Image id, unique in the file.
    pub id: u64,
    /// Path of the image relative to the annotation file's folder (e.g. `frame_000000/image.png`).
    pub file_name: String,
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// camsim: name of the sequence the frame belongs to.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sequence: Option<String>,
    /// camsim: 0-based frame index within the sequence.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frame: Option<u32>,
    /// camsim: frame time (exposure start), seconds from the sequence start.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time_s: Option<f64>,
}

/// A COCO category (object class).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CocoCategory {
    /// Category id (camsim: the class id), unique in the file.
    pub id: u32,
    /// Class name.
    pub name: String,
    /// Parent class name (may be empty).
    #[serde(default)]
    pub supercategory: String,
    /// Keypoint names; camsim uses `"k0".."k{n-1}"` ([`keypoint_names`]).
    #[serde(default)]
    pub keypoints: Vec<String>,
    /// Keypoint connections as pairs of 1-based indices into `keypoints` (COCO).
    #[serde(default)]
    pub skeleton: Vec<[u32; 2]>,
    /// camsim: the OKS sigma of each keypoint, to pass as pycocotools'
    /// `params.kpt_oks_sigmas` when evaluating this category (omitted without keypoints).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub camsim_kpt_oks_sigmas: Vec<f64>,
}

/// The OKS sigma camsim gives every keypoint: 0.025, the tightest of COCO's person keypoints
/// (the eyes), as mesh corners are exact. With `k = 2 sigma`, a keypoint `d` pixels off in an
/// object of area `s^2` scores `exp(-d^2 / (2 s^2 k^2))`: 0.5 at `d = 0.059 s` (5.9 px for a
/// 100 x 100 px object).
pub const KPT_OKS_SIGMA: f64 = 0.025;

/// A compressed COCO RLE as stored in JSON.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct RleJson {
    /// `[height, width]`, pixels (COCO order).
    pub size: [u32; 2],
    /// Compressed counts string (pycocotools `rleToString`).
    pub counts: String,
}

impl RleJson {
    /// The JSON form of `rle`.
    pub fn from_rle(rle: &Rle) -> Self {
        Self {
            size: [rle.height, rle.width],
            counts: rle.to_string_counts(),
        }
    }

    /// Decodes the counts string; errors if it is malformed or does not cover `size`.
    pub fn to_rle(&self) -> Result<Rle> {
        Rle::from_string_counts(self.size[0], self.size[1], &self.counts)
    }
}

/// A COCO object annotation (one visible instance in one image) with camsim extensions.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CocoAnnotation {
    /// Annotation id, unique in the file.
    pub id: u64,
    /// The [`CocoImage::id`] it belongs to.
    pub image_id: u64,
    /// The [`CocoCategory::id`] of its class.
    pub category_id: u32,
    /// Box of the visible mask, `[x, y, w, h]` in COCO coordinates (pixels).
    pub bbox: [f64; 4],
    /// Visible mask area, pixels (the mask's pixel count).
    pub area: f64,
    /// COCO crowd flag; camsim always writes 0 (one object per annotation).
    #[serde(default)]
    pub iscrowd: u8,
    /// Visible mask as a compressed RLE of the whole image.
    pub segmentation: RleJson,
    /// `x, y, v` triplets in COCO coordinates (see the module docs); empty when the class has
    /// no keypoints.
    #[serde(default)]
    pub keypoints: Vec<f64>,
    /// Number of keypoints with `v > 0`.
    #[serde(default)]
    pub num_keypoints: u32,
    /// camsim: the instance id of the object in the frame's instance map.
    #[serde(default)]
    pub camsim_instance_id: u32,
    /// camsim: box of the whole projected object, occluded parts included, `[x, y, w, h]` in
    /// COCO coordinates; it may extend past the image.
    #[serde(default)]
    pub camsim_amodal_bbox: [f64; 4],
    /// camsim: visible pixels / amodal (unoccluded) pixels, in `[0, 1]`.
    #[serde(default)]
    pub camsim_visible_fraction: f64,
    /// camsim: every keypoint of the instance as `[u, v, depth_z]` (camsim pixel coordinates,
    /// depth in metres along the optical axis), out-of-image ones included, not padded.
    #[serde(default)]
    pub camsim_keypoints_px: Vec<[f64; 3]>,
}

impl CocoAnnotation {
    /// The decoded segmentation.
    pub fn mask_rle(&self) -> Result<Rle> {
        self.segmentation.to_rle()
    }
}

/// What camsim knows about one object in a frame, input to [`annotations_for_frame`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ObjectLabels {
    /// Its id in the frame's instance map (non-zero).
    pub instance_id: u32,
    /// Its class, written as the annotation's `category_id`.
    pub class_id: u32,
    /// Box of the whole projected object, `[x, y, w, h]` in COCO coordinates, copied verbatim
    /// to `camsim_amodal_bbox` ([`coco_bbox_from_pixel_extents`] converts pixel extents).
    pub amodal_bbox: [f64; 4],
    /// Pixels the object would cover with nothing in front of it (its amodal mask's area).
    pub amodal_area_px: u64,
    /// Keypoints: camsim pixel coordinates `[u, v]`, `depth_z` in metres, and COCO visibility
    /// (0 not labelled / not visible in any sense, 1 occluded, 2 visible; above 2 counts as 2).
    pub keypoints_px: Vec<([f64; 2], f64, u8)>,
}

/// COCO box `[x, y, w, h]` of the inclusive pixel extents `col_min..=col_max`,
/// `row_min..=row_max` (which may lie outside the image, for amodal boxes).
pub fn coco_bbox_from_pixel_extents(col_min: i64, row_min: i64, col_max: i64, row_max: i64) -> [f64; 4] {
    [
        col_min as f64,
        row_min as f64,
        (col_max - col_min + 1) as f64,
        (row_max - row_min + 1) as f64,
    ]
}

/// The keypoint names camsim gives a category with `n` keypoints: `"k0".."k{n-1}"`.
pub fn keypoint_names(n: usize) -> Vec<String> {
    (0..n).map(|i| format!("k{i}")).collect()
}

/// The annotations of one frame, from its row-major instance-id map (`width * height` values,
/// row 0 on top, 0 = background) and the frame's objects.
///
/// One annotation per object of `objects` (in that order) that has at least one visible pixel;
/// objects with no pixel in `instance_id` get **no annotation** (COCO has no notion of an
/// invisible instance), and map ids without an [`ObjectLabels`] are ignored. Annotation ids are
/// `first_annotation_id, first_annotation_id + 1, ...` over the annotations actually emitted.
///
/// For each: the segmentation is the RLE of `instance_id == object.instance_id`; `bbox` is its
/// `toBbox` and `area` its pixel count; `camsim_visible_fraction = area / amodal_area_px`,
/// clamped to at most 1, and 1 when `amodal_area_px` is 0 (unknown); keypoints are converted to
/// COCO coordinates `(u + 0.5, v + 0.5)`, and those with visibility 0 or outside the image
/// (`x` not in `[0, width)` or `y` not in `[0, height)`) are written as `0, 0, 0`. Keypoints are
/// not padded here: call [`pad_keypoints_to_categories`] once the file holds every frame.
///
/// Panics if `instance_id.len() != width * height` (a programming error).
pub fn annotations_for_frame(
    image_id: u64,
    first_annotation_id: u64,
    width: u32,
    height: u32,
    instance_id: &[u32],
    objects: &[ObjectLabels],
) -> Vec<CocoAnnotation> {
    let masks = masks_by_instance(width, height, instance_id);
    let mut out = Vec::new();
    for object in objects {
        let Some(rle) = masks.get(&object.instance_id) else {
            continue;
        };
        let area = rle.area();
        let visible_fraction = if object.amodal_area_px == 0 {
            1.0
        } else {
            (area as f64 / object.amodal_area_px as f64).min(1.0)
        };
        let mut keypoints = Vec::with_capacity(object.keypoints_px.len() * 3);
        for &([u, v], _, visibility) in &object.keypoints_px {
            let (x, y) = (u + 0.5, v + 0.5);
            let inside = x >= 0.0 && x < width as f64 && y >= 0.0 && y < height as f64;
            if visibility == 0 || !inside {
                keypoints.extend([0.0; 3]);
            } else {
                keypoints.extend([x, y, visibility.min(2) as f64]);
            }
        }
        let num_keypoints = keypoints.chunks(3).filter(|k| k[2] > 0.0).count() as u32;
        out.push(CocoAnnotation {
            id: first_annotation_id + out.len() as u64,
            image_id,
            category_id: object.class_id,
            bbox: rle.bbox(),
            area: area as f64,
            iscrowd: 0,
            segmentation: RleJson::from_rle(rle),
            keypoints,
            num_keypoints,
            camsim_instance_id: object.instance_id,
            camsim_amodal_bbox: object.amodal_bbox,
            camsim_visible_fraction: visible_fraction,
            camsim_keypoints_px: object.keypoints_px.iter().map(|&([u, v], z, _)| [u, v, z]).collect(),
        });
    }
    out
}

/// Gives every category as many keypoint names as the most keypoints any of its annotations
/// has (existing names are kept, missing ones become `"k{i}"`), as many OKS sigmas (existing
/// ones kept, missing ones [`KPT_OKS_SIGMA`]), drops skeleton pairs naming a keypoint beyond
/// that count, and pads each annotation's
/// `keypoints` with `0, 0, 0` triplets to its category's count. Annotations whose category is
/// not in the file are left as they are.
pub fn pad_keypoints_to_categories(file: &mut CocoFile) {
    let mut count: HashMap<u32, usize> = file.categories.iter().map(|c| (c.id, c.keypoints.len())).collect();
    for a in &file.annotations {
        if let Some(n) = count.get_mut(&a.category_id) {
            *n = (*n).max(a.keypoints.len().div_ceil(3));
        }
    }
    for c in &mut file.categories {
        let n = count[&c.id];
        let have = c.keypoints.len();
        c.keypoints.extend((have..n).map(|i| format!("k{i}")));
        c.camsim_kpt_oks_sigmas.resize(n, KPT_OKS_SIGMA);
        c.skeleton
            .retain(|&[a, b]| a >= 1 && b >= 1 && a as usize <= n && b as usize <= n);
    }
    for a in &mut file.annotations {
        if let Some(&n) = count.get(&a.category_id) {
            a.keypoints.resize(3 * n, 0.0);
        }
    }
}

/// Writes `file` as compact, deterministic JSON (plus a final newline), atomically.
///
/// Errors if any float is NaN or infinite (JSON cannot hold it), naming the image or
/// annotation, or if the file cannot be written.
pub fn write_coco(path: &Path, file: &CocoFile) -> Result<()> {
    let bad = |what: String| Error::Encode {
        path: path.to_path_buf(),
        message: format!("cannot write COCO file: {what}"),
    };
    for im in &file.images {
        if im.time_s.is_some_and(|t| !t.is_finite()) {
            return Err(bad(format!("image {}: time_s is not finite", im.id)));
        }
    }
    for a in &file.annotations {
        let floats = a.bbox.iter().chain([&a.area, &a.camsim_visible_fraction]);
        let floats = floats.chain(&a.keypoints).chain(&a.camsim_amodal_bbox);
        if !floats
            .chain(a.camsim_keypoints_px.iter().flatten())
            .all(|x| x.is_finite())
        {
            return Err(bad(format!(
                "annotation {}: a coordinate or measure is not finite",
                a.id
            )));
        }
    }
    let mut bytes = serde_json::to_vec(file).map_err(|e| bad(e.to_string()))?;
    bytes.push(b'\n');
    write_atomic(path, &bytes)
}

/// Reads a COCO file written by [`write_coco`] (or any COCO file whose segmentations are
/// compressed RLEs; polygon or uncompressed segmentations are reported as errors).
///
/// JSON and type errors give [`Error::Input`] with the file, line and column; then the file is
/// checked and [`Error::Usage`] names the file, the entry and what is wrong: duplicate image,
/// category or annotation ids, an annotation whose image or category is missing, a
/// segmentation whose size is not its image's `[height, width]` or whose counts are malformed,
/// and `keypoints` that are not whole triplets.
pub fn read_coco(path: &Path) -> Result<CocoFile> {
    let bytes = crate::input::read_bytes(path, "COCO JSON file", crate::input::TEXT_MAX_BYTES)?;
    let file: CocoFile = serde_json::from_slice(&bytes).map_err(|e| json_error(path, &bytes, &e))?;
    check(path, &file)?;
    Ok(file)
}

/// A serde_json error as an [`Error::Input`] at its line and (character) column.
fn json_error(path: &Path, bytes: &[u8], e: &serde_json::Error) -> Error {
    let (line, byte_column) = (e.line(), e.column());
    let text = e.to_string();
    let suffix = format!(" at line {line} column {byte_column}");
    let message = text.strip_suffix(&suffix).unwrap_or(&text).to_string();
    // serde_json counts bytes within the line; Error::Input's column counts characters.
    let line_text = bytes.split(|&b| b == b'\n').nth(line.saturating_sub(1)).unwrap_or(&[]);
    let prefix = &line_text[..byte_column.saturating_sub(1).min(line_text.len())];
    let column = String::from_utf8_lossy(prefix).chars().count() + 1;
    Error::Input {
        file: path.to_path_buf(),
        line: line.max(1),
        column,
        message,
    }
}

/// The consistency checks of [`read_coco`]: an [`Error::Usage`] naming the file, the entry and
/// the problem.
fn check(path: &Path, file: &CocoFile) -> Result<()> {
    let bad = |m: String| Err(Error::Usage(format!("{}: {m}", path.display())));
    let mut sizes: HashMap<u64, [u32; 2]> = HashMap::new();
    for im in &file.images {
        if sizes.insert(im.id, [im.height, im.width]).is_some() {
            return bad(format!("image id {} appears more than once", im.id));
        }
    }
    let mut categories = HashSet::new();
    for c in &file.categories {
        if !categories.insert(c.id) {
            return bad(format!("category id {} appears more than once", c.id));
        }
    }
    let mut ids = HashSet::new();
    for a in &file.annotations {
        let at = format!("annotation {}", a.id);
        if !ids.insert(a.id) {
            return bad(format!("{at}: the id appears more than once"));
        }
        let Some(&size) = sizes.get(&a.image_id) else {
            return bad(format!("{at}: image_id {} is not in \"images\"", a.image_id));
        };
        if !categories.contains(&a.category_id) {
            return bad(format!("{at}: category_id {} is not in \"categories\"", a.category_id));
        }
        if a.segmentation.size != size {
            return bad(format!(
                "{at}: segmentation size {:?} is not image {}'s [height, width] {size:?}",
                a.segmentation.size, a.image_id
            ));
        }
        if let Err(e) = a.segmentation.to_rle() {
            return bad(format!("{at}: segmentation: {e}"));
        }
        if a.keypoints.len() % 3 != 0 {
            return bad(format!(
                "{at}: {} keypoint values are not whole (x, y, v) triplets",
                a.keypoints.len()
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
#[path = "coco_tests.rs"]
mod tests;
