//! Training crops for window classifiers (Dalal & Triggs, CVPR 2005, section 4): positives cut
//! from the objects' visible boxes, grown to the window's aspect ratio and padded with a
//! context margin, with their mirror images; random negatives that do not overlap an object of
//! the category; the train / validation / test split by sequence; and the `crops.csv` index
//! that `camsim crops` writes and `camsim train --model window-svm` reads.
//!
//! Boxes are COCO `[x, y, w, h]` with the image's top-left *corner* at (0, 0). camsim's labels
//! put the top-left pixel's *centre* at (0, 0), so a visible box `[x_min, y_min, x_max, y_max]`
//! (the extent of the mask's pixel squares) is COCO `[x_min + 0.5, y_min + 0.5, x_max - x_min,
//! y_max - y_min]`, the same box `camsim`'s COCO writer gives the mask (`mask.toBbox`).

use std::path::Path;

use crate::error::{Error, Result};
use crate::random::{RandomStream, mix64};
use crate::vision::rgb::RgbImage32;

/// Classes that are background, never a detection category.
pub const BACKGROUND_CLASSES: [&str; 2] = ["ground", "distractor"];

/// How crops are cut.
#[derive(Clone, Debug, PartialEq)]
pub struct CropOptions {
    /// Window size `[w, h]`, pixels: every crop is resampled to it. Default `[64, 128]`
    /// (Dalal & Triggs' person window).
    pub window_px: [usize; 2],
    /// Context margin on each side, as a fraction of the window's side: the object (grown to
    /// the window's aspect) spans `1 - 2 * context_fraction` of the window. Default `0.125`:
    /// Dalal & Triggs' 64x128 window around a 48x96 person.
    pub context_fraction: f64,
    /// Add each positive's mirror image (left-right flip). Default `true`.
    pub flip: bool,
    /// Random negatives drawn per image and category. Default `10`.
    pub negatives_per_image: usize,
    /// Positives need at least this visible fraction (visible / amodal pixels). Default `0.5`.
    pub min_visible_fraction: f64,
    /// Positives need a visible box at least this tall, pixels; also the smallest negative
    /// window's claimed object height. Default `24`.
    pub min_height_px: f64,
    /// A negative's claimed object box ([`window_object`]) has an IoU below this with every
    /// object of the category (PASCAL VOC's 0.5 test leaves a margin at 0.3). Default `0.3`.
    pub max_negative_iou: f64,
    /// Seed of the negatives' positions and of the split. Default `0`.
    pub seed: u64,
}

impl Default for CropOptions {
    fn default() -> Self {
        Self {
            window_px: [64, 128],
            context_fraction: 0.125,
            flip: true,
            negatives_per_image: 10,
            min_visible_fraction: 0.5,
            min_height_px: 24.0,
            max_negative_iou: 0.3,
            seed: 0,
        }
    }
}

/// One training crop.
#[derive(Clone, Debug)]
pub struct Crop {
    /// The window resampled to `window_px` (mirrored when `flipped`).
    pub image: RgbImage32,
    /// An object of `category` (true) or background (false).
    pub positive: bool,
    /// The category the crop is for.
    pub category: String,
    /// The source frame's key (its path below the dataset, `/`-separated).
    pub source: String,
    /// The window in the source image, COCO `[x, y, w, h]` (may extend past the image: the
    /// crop replicates the border there).
    pub window_box: [f64; 4],
    /// The crop is the window's mirror image.
    pub flipped: bool,
}

/// One object of a labelled image.
#[derive(Clone, Debug, PartialEq)]
pub struct LabelledBox {
    /// Class name.
    pub category: String,
    /// COCO `[x, y, w, h]` of the visible mask (corner origin).
    pub bbox: [f64; 4],
    /// Visible pixels over amodal pixels, `[0, 1]`.
    pub visible_fraction: f64,
    /// The object's projection reaches past the image border.
    pub truncated: bool,
}

/// A frame's image with its objects' boxes.
#[derive(Clone, Debug)]
pub struct LabelledImage {
    /// The frame's key below the dataset root.
    pub key: String,
    /// `image.png`, values in `[0, 1]`.
    pub image: RgbImage32,
    /// The visible objects that are not background (`ground`, `distractor`), label order.
    pub objects: Vec<LabelledBox>,
}

/// Which part of the data a sequence belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Split {
    /// Training data.
    Train,
    /// Validation data (choosing C, thresholds).
    Validation,
    /// Held-out test data (reported accuracy).
    Test,
}

impl Split {
    /// The name `crops.csv` uses: `train`, `val`, `test`.
    pub fn name(self) -> &'static str {
        match self {
            Split::Train => "train",
            Split::Validation => "val",
            Split::Test => "test",
        }
    }

    /// The split named `train`, `val` or `test`.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "train" => Some(Split::Train),
            "val" => Some(Split::Validation),
            "test" => Some(Split::Test),
            _ => None,
        }
    }
}

/// The window `[x, y, w, h]` (COCO) that frames `object_box`: the box grown on its smaller
/// side (relative to the window's aspect `w / h`), centred, to the window's aspect, then
/// divided by `1 - 2 * context_fraction` about its centre so that `context_fraction` of the
/// window is margin on each side.
pub fn object_window(object_box: [f64; 4], window_px: [usize; 2], context_fraction: f64) -> [f64; 4] {
    let [x, y, w, h] = object_box;
    let aspect = window_px[0] as f64 / window_px[1] as f64;
    let (cx, cy) = (x + 0.5 * w, y + 0.5 * h);
    let (gw, gh) = if w < aspect * h {
        (aspect * h, h)
    } else {
        (w, w / aspect)
    };
    let scale = 1.0 / (1.0 - 2.0 * context_fraction);
    let (ww, wh) = (gw * scale, gh * scale);
    [cx - 0.5 * ww, cy - 0.5 * wh, ww, wh]
}

/// The object box `[x, y, w, h]` (COCO) a window claims: the inverse of [`object_window`] for
/// boxes of the window's aspect, i.e. the window shrunk about its centre by
/// `1 - 2 * context_fraction`. This is the box a detection from the window reports.
pub fn window_object(window_box: [f64; 4], window_px: [usize; 2], context_fraction: f64) -> [f64; 4] {
    let _ = window_px; // the window already has the window's aspect
    let [x, y, w, h] = window_box;
    let (cx, cy) = (x + 0.5 * w, y + 0.5 * h);
    let scale = 1.0 - 2.0 * context_fraction;
    let (ow, oh) = (w * scale, h * scale);
    [cx - 0.5 * ow, cy - 0.5 * oh, ow, oh]
}

/// Intersection over union of two COCO boxes `[x, y, w, h]` (0 when both are empty).
pub fn box_iou(a: [f64; 4], b: [f64; 4]) -> f64 {
    let iw = ((a[0] + a[2]).min(b[0] + b[2]) - a[0].max(b[0])).max(0.0);
    let ih = ((a[1] + a[3]).min(b[1] + b[3]) - a[1].max(b[1])).max(0.0);
    let inter = iw * ih;
    let union = a[2] * a[3] + b[2] * b[3] - inter;
    if union > 0.0 { inter / union } else { 0.0 }
}

/// COCO `[x, y, w, h]` of a camsim box `[x_min, y_min, x_max, y_max]` (pixel-centre origin).
pub fn coco_box_of_extent(extent: [f32; 4]) -> [f64; 4] {
    let [x0, y0, x1, y1] = extent.map(f64::from);
    [x0 + 0.5, y0 + 0.5, x1 - x0, y1 - y0]
}

/// The categories that occur in `images`, sorted.
pub fn categories_of(images: &[LabelledImage]) -> Vec<String> {
    let mut out: Vec<String> = images
        .iter()
        .flat_map(|i| i.objects.iter().map(|o| o.category.clone()))
        .collect();
    out.sort();
    out.dedup();
    out
}

/// Cuts `window_box` out of `img` as a crop.
fn cut(
    img: &LabelledImage,
    category: &str,
    window_box: [f64; 4],
    positive: bool,
    flipped: bool,
    opts: &CropOptions,
) -> Crop {
    let [x, y, w, h] = window_box;
    let [ow, oh] = opts.window_px;
    Crop {
        image: img.image.crop_resized(x, y, w, h, ow, oh, flipped),
        positive,
        category: category.to_string(),
        source: img.key.clone(),
        window_box,
        flipped,
    }
}

/// True when `object` makes a positive: visible fraction at least `min_visible_fraction`,
/// visible box at least `min_height_px` tall, not truncated.
pub fn is_positive_object(object: &LabelledBox, opts: &CropOptions) -> bool {
    object.visible_fraction >= opts.min_visible_fraction && object.bbox[3] >= opts.min_height_px && !object.truncated
}

/// The positives of `category` in `img`: one crop per object that passes
/// [`is_positive_object`], its window from [`object_window`], followed by its mirror image
/// when `opts.flip`.
pub fn positive_crops(img: &LabelledImage, category: &str, opts: &CropOptions) -> Vec<Crop> {
    positive_crops_where(img, category, opts, |_| true)
}

/// [`positive_crops`] of the objects `keep` accepts (e.g. one aspect component's).
pub fn positive_crops_where(
    img: &LabelledImage,
    category: &str,
    opts: &CropOptions,
    keep: impl Fn(&LabelledBox) -> bool,
) -> Vec<Crop> {
    let mut out = Vec::new();
    for o in img.objects.iter().filter(|o| o.category == category) {
        if !is_positive_object(o, opts) || !keep(o) {
            continue;
        }
        let wb = object_window(o.bbox, opts.window_px, opts.context_fraction);
        out.push(cut(img, category, wb, true, false, opts));
        if opts.flip {
            out.push(cut(img, category, wb, true, true, opts));
        }
    }
    out
}

/// True when the object box that `window_box` claims ([`window_object`]) has an IoU below
/// `opts.max_negative_iou` with every object of `category` in `img` (whatever its size,
/// occlusion or truncation).
pub fn is_negative_window(img: &LabelledImage, category: &str, window_box: [f64; 4], opts: &CropOptions) -> bool {
    let claimed = window_object(window_box, opts.window_px, opts.context_fraction);
    img.objects
        .iter()
        .filter(|o| o.category == category)
        .all(|o| box_iou(claimed, o.bbox) < opts.max_negative_iou)
}

/// Up to `opts.negatives_per_image` random negative windows of `category` in `img`: windows
/// of the window's aspect inside the image, their claimed object height log-uniform from
/// `opts.min_height_px` to the largest that fits, at uniform positions, kept when
/// [`is_negative_window`] (objects of other categories may appear in them: the classifier
/// must reject those too). Gives up after 50 draws per wanted negative.
pub fn random_negative_crops(
    img: &LabelledImage,
    category: &str,
    opts: &CropOptions,
    rng: &mut RandomStream,
) -> Vec<Crop> {
    let (iw, ih) = (img.image.width as f64, img.image.height as f64);
    let aspect = opts.window_px[0] as f64 / opts.window_px[1] as f64;
    let shrink = 1.0 - 2.0 * opts.context_fraction;
    // The tallest window that fits the image both ways.
    let max_h = ih.min(iw / aspect);
    let min_h = (opts.min_height_px / shrink).min(max_h);
    let mut out = Vec::new();
    if max_h <= 0.0 || opts.negatives_per_image == 0 {
        return out;
    }
    for _ in 0..opts.negatives_per_image * 50 {
        if out.len() == opts.negatives_per_image {
            break;
        }
        let h = (min_h.ln() + rng.next_f64() * (max_h.ln() - min_h.ln())).exp();
        let w = h * aspect;
        let x = rng.next_f64() * (iw - w).max(0.0);
        let y = rng.next_f64() * (ih - h).max(0.0);
        let wb = [x, y, w, h];
        if is_negative_window(img, category, wb, opts) {
            out.push(cut(img, category, wb, false, false, opts));
        }
    }
    out
}

/// 64-bit FNV-1a of `s` (a stable string hash).
fn fnv1a(s: &str) -> u64 {
    s.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// The random stream of the negatives of `category` in frame `key` under `seed`: a pure
/// function of the three, so the negatives do not depend on which frames are processed
/// together or in what order.
pub fn negative_stream(key: &str, category: &str, seed: u64) -> RandomStream {
    RandomStream::from_key(mix64(fnv1a(key) ^ mix64(seed ^ fnv1a(category).rotate_left(17))))
}

/// The sequence a frame key belongs to: its parent folder (`sequence_000001` of
/// `sequence_000001/frame_000000`), or the key itself for a frame in the dataset's root.
pub fn sequence_of(key: &str) -> &str {
    key.rsplit_once('/').map_or(key, |(parent, _)| parent)
}

/// The uniform number in `[0, 1)` a sequence's split is drawn from: a hash of the sequence
/// name and the seed.
fn split_draw(key: &str, seed: u64) -> f64 {
    let h = mix64(fnv1a(sequence_of(key)) ^ mix64(seed));
    (h >> 11) as f64 / (1u64 << 53) as f64
}

/// The split of frame `key`: every frame of a sequence ([`sequence_of`]) gets the same one,
/// [`Split::Validation`] with probability `val_fraction`, else [`Split::Train`] (a hash of
/// the sequence and `seed`, so stable across runs and independent of the other frames).
pub fn split_of(key: &str, val_fraction: f64, seed: u64) -> Split {
    split_of3(key, val_fraction, 0.0, seed)
}

/// Like [`split_of`] with a test split too: [`Split::Validation`] with probability
/// `val_fraction`, [`Split::Test`] with probability `test_fraction`, else [`Split::Train`].
/// A sequence's validation draw is the same as [`split_of`]'s.
pub fn split_of3(key: &str, val_fraction: f64, test_fraction: f64, seed: u64) -> Split {
    let u = split_draw(key, seed);
    if u < val_fraction {
        Split::Validation
    } else if u < val_fraction + test_fraction {
        Split::Test
    } else {
        Split::Train
    }
}

/// One row of `crops.csv`.
#[derive(Clone, Debug, PartialEq)]
pub struct CropRecord {
    /// The crop's PNG, relative to the crops folder (`robot/pos/000001.png`).
    pub file: String,
    /// The category the crop is for.
    pub category: String,
    /// An object (true, `1`) or background (false, `0`).
    pub positive: bool,
    /// Its sequence's split.
    pub split: Split,
    /// The source frame's key.
    pub source: String,
    /// The window in the source image, COCO `[x, y, w, h]`.
    pub window_box: [f64; 4],
    /// The crop is mirrored.
    pub flipped: bool,
}

/// The header of `crops.csv`.
pub const CROPS_CSV_HEADER: &str = "file,category,label,split,source,x,y,w,h,flipped";

/// Quotes a CSV field when it holds a comma, quote or line break (RFC 4180).
fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// The text of `crops.csv` for `records`: [`CROPS_CSV_HEADER`], then one line per record
/// (boxes with Rust's shortest round-trip float formatting, `label` 1/0, `flipped` 1/0).
pub fn crops_csv_text(records: &[CropRecord]) -> String {
    let mut s = String::from(CROPS_CSV_HEADER);
    s.push('\n');
    for r in records {
        let [x, y, w, h] = r.window_box;
        s.push_str(&format!(
            "{},{},{},{},{},{x},{y},{w},{h},{}\n",
            csv_field(&r.file),
            csv_field(&r.category),
            u8::from(r.positive),
            r.split.name(),
            csv_field(&r.source),
            u8::from(r.flipped)
        ));
    }
    s
}

/// Splits one CSV line into fields (RFC 4180 quoting; no line breaks inside fields).
fn csv_split(line: &str) -> Vec<String> {
    let (mut fields, mut cur, mut quoted) = (Vec::new(), String::new(), false);
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '"' if quoted && chars.peek() == Some(&'"') => {
                chars.next();
                cur.push('"');
            }
            '"' => quoted = !quoted,
            ',' if !quoted => fields.push(std::mem::take(&mut cur)),
            _ => cur.push(c),
        }
    }
    fields.push(cur);
    fields
}

/// Parses the text of `crops.csv` (`path` names it in errors, located by line).
pub fn parse_crops_csv(path: &Path, text: &str) -> Result<Vec<CropRecord>> {
    let bad = |line: usize, message: String| Error::Input {
        file: path.to_path_buf(),
        line,
        column: 1,
        message,
    };
    let mut lines = text.lines().enumerate();
    match lines.next() {
        Some((_, h)) if h.trim_end() == CROPS_CSV_HEADER => {}
        _ => return Err(bad(1, format!("expected the header `{CROPS_CSV_HEADER}`"))),
    }
    let mut out = Vec::new();
    for (i, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let n = i + 1;
        let f = csv_split(line.trim_end_matches('\r'));
        if f.len() != 10 {
            return Err(bad(n, format!("{} fields, expected 10 ({CROPS_CSV_HEADER})", f.len())));
        }
        let flag = |s: &str, name: &str| match s {
            "1" => Ok(true),
            "0" => Ok(false),
            _ => Err(bad(n, format!("{name} `{s}`: expected 1 or 0"))),
        };
        let mut window_box = [0.0; 4];
        for (k, v) in window_box.iter_mut().enumerate() {
            *v = f[5 + k]
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| bad(n, format!("`{}`: expected a number for the window box", f[5 + k])))?;
        }
        out.push(CropRecord {
            file: f[0].clone(),
            category: f[1].clone(),
            positive: flag(&f[2], "label")?,
            split: Split::from_name(&f[3])
                .ok_or_else(|| bad(n, format!("split `{}`: expected train, val or test", f[3])))?,
            source: f[4].clone(),
            window_box,
            flipped: flag(&f[9], "flipped")?,
        });
    }
    Ok(out)
}

/// Reads `crops.csv` at `path`.
pub fn read_crops_csv(path: &Path) -> Result<Vec<CropRecord>> {
    let text = crate::input::read_text(path, "camsim crops.csv", crate::input::TEXT_MAX_BYTES)?;
    parse_crops_csv(path, &text)
}

/// Writes `records` as `crops.csv` at `path`, atomically.
pub fn write_crops_csv(path: &Path, records: &[CropRecord]) -> Result<()> {
    crate::image::io::write_atomic(path, crops_csv_text(records).as_bytes())
}

#[cfg(test)]
#[path = "crops_tests.rs"]
mod tests;
