//! `camsim crops --dataset DIR --out DIR`: exports training crops for window classifiers
//! (Dalal & Triggs 2005): per category, positives from the objects' visible boxes grown to the
//! window's aspect with a context margin (and their mirror images), random negatives that do
//! not overlap an object of the category, and optionally a trained detector's false positives
//! as hard negatives. Writes `OUT/<category>/{pos,neg}/NNNNNN.png` (8-bit RGB, the window
//! size), `OUT/crops.csv` (the index, [`camsim::vision::detect::crops::CROPS_CSV_HEADER`]) and
//! `OUT/crops.json` (the options). The work lives in [`camsim::vision::detect::crops`].

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use clap::Args;
use rayon::prelude::*;

use super::progress::{ITEMS_TEMPLATE, TerminalBar};
use camsim::error::{Error, Result};
use camsim::eval::dataset::{EvalDataset, EvalFrame};
use camsim::eval::labelled_images::read_labelled_image;
use camsim::frame::bundle::FrameFolder;
use camsim::progress::Progress;
use camsim::vision::detect::crops::{
    BACKGROUND_CLASSES, Crop, CropOptions, CropRecord, LabelledImage, Split, box_iou, negative_stream, object_window,
    positive_crops, random_negative_crops, split_of3, write_crops_csv,
};
use camsim::vision::detect::detector::{DetectOptions, detect};
use camsim::vision::detect::model_io::load_model;
use camsim::vision::detect::window_model::DetectorModel;
use camsim::vision::rgb::RgbImage32;

/// Most random or hard negatives per image and category `camsim crops` writes.
const MAX_CROPS_PER_IMAGE: usize = 10_000;

/// Arguments of `camsim crops`.
#[derive(Debug, Args)]
pub struct CropsArgs {
    /// The dataset: a folder written by `camsim generate` (or `camsim render`).
    #[arg(long)]
    pub dataset: PathBuf,
    /// Output folder (created; files of the same names are replaced).
    #[arg(long)]
    pub out: PathBuf,
    /// A category to export (repeatable; default: every non-background class in the dataset).
    #[arg(long = "category", value_name = "NAME")]
    pub categories: Vec<String>,
    /// Window size WxH, pixels (multiples of 8, at least 16x16: HOG's cells and blocks).
    #[arg(long, default_value = "64x128")]
    pub window: String,
    /// Margin on each side of the object, as a fraction of the window (Dalal-Triggs: 0.125,
    /// a 48x96 person in a 64x128 window).
    #[arg(long, default_value_t = 0.125)]
    pub context_fraction: f64,
    /// Random negatives per image and category (at most 10 000).
    #[arg(long, default_value_t = 10)]
    pub negatives_per_image: usize,
    /// No mirrored positives.
    #[arg(long)]
    pub no_flip: bool,
    /// Positives need at least this visible fraction.
    #[arg(long, default_value_t = 0.5)]
    pub min_visible_fraction: f64,
    /// Positives need a visible box at least this tall, pixels.
    #[arg(long, default_value_t = 24.0)]
    pub min_height_px: f64,
    /// A negative's claimed object box has an IoU below this with every object of the category.
    #[arg(long, default_value_t = 0.3)]
    pub max_negative_iou: f64,
    /// Fraction of the sequences in the validation split.
    #[arg(long, default_value_t = 0.25)]
    pub val_fraction: f64,
    /// Fraction of the sequences in the test split.
    #[arg(long, default_value_t = 0.25)]
    pub test_fraction: f64,
    /// Seed of the negatives and of the split.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Add the false positives of this trained detector (the file `camsim train` wrote) on the
    /// training split's images as negatives.
    #[arg(long, value_name = "MODEL")]
    pub hard_negatives_from: Option<PathBuf>,
    /// At most this many hard negatives per image and category (the highest-scoring).
    #[arg(long, default_value_t = 10)]
    pub hard_negatives_per_image: usize,
    /// Worker threads (default: all cores). Output is identical for any count.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub threads: Option<u32>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// Parses a window size `WxH` (e.g. `64x128`): both multiples of 8 and at least 16.
pub fn parse_window(s: &str) -> Result<[usize; 2]> {
    let bad = || {
        Error::Usage(format!(
            "--window {s}: expected WxH in pixels, multiples of 8 and at least 16 (e.g. 64x128)"
        ))
    };
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let w: usize = w.trim().parse().map_err(|_| bad())?;
    let h: usize = h.trim().parse().map_err(|_| bad())?;
    if w < 16 || h < 16 || !w.is_multiple_of(8) || !h.is_multiple_of(8) || w > 4096 || h > 4096 {
        return Err(bad());
    }
    Ok([w, h])
}

/// The crop options of the arguments, checked.
fn options(args: &CropsArgs) -> Result<CropOptions> {
    let window_px = parse_window(&args.window)?;
    let unit = |name: &str, v: f64, hi_open: bool| {
        let ok = v.is_finite() && v >= 0.0 && if hi_open { v < 1.0 } else { v <= 1.0 };
        if ok {
            Ok(())
        } else {
            Err(Error::Usage(format!(
                "--{name} {v}: expected a number in [0, 1{}",
                if hi_open { ")" } else { "]" }
            )))
        }
    };
    unit("val-fraction", args.val_fraction, true)?;
    unit("test-fraction", args.test_fraction, true)?;
    if args.val_fraction + args.test_fraction >= 1.0 {
        return Err(Error::Usage(format!(
            "--val-fraction {} + --test-fraction {}: must leave sequences for training (sum < 1)",
            args.val_fraction, args.test_fraction
        )));
    }
    unit("min-visible-fraction", args.min_visible_fraction, false)?;
    unit("max-negative-iou", args.max_negative_iou, false)?;
    if !(args.context_fraction.is_finite() && (0.0..0.45).contains(&args.context_fraction)) {
        return Err(Error::Usage(format!(
            "--context-fraction {}: expected a number in [0, 0.45)",
            args.context_fraction
        )));
    }
    // Each crop is a PNG file: a bound keeps a typo from filling the disk.
    for (name, v) in [
        ("negatives-per-image", args.negatives_per_image),
        ("hard-negatives-per-image", args.hard_negatives_per_image),
    ] {
        if v > MAX_CROPS_PER_IMAGE {
            return Err(Error::Usage(format!(
                "--{name} {v}: expected 0 ... {MAX_CROPS_PER_IMAGE}"
            )));
        }
    }
    if !(args.min_height_px.is_finite() && args.min_height_px >= 1.0) {
        return Err(Error::Usage(format!(
            "--min-height-px {}: expected a number >= 1",
            args.min_height_px
        )));
    }
    Ok(CropOptions {
        window_px,
        context_fraction: args.context_fraction,
        flip: !args.no_flip,
        negatives_per_image: args.negatives_per_image,
        min_visible_fraction: args.min_visible_fraction,
        min_height_px: args.min_height_px,
        max_negative_iou: args.max_negative_iou,
        seed: args.seed,
    })
}

/// The non-background classes of every frame's `labels.json`, sorted.
fn dataset_categories(ds: &EvalDataset) -> Result<Vec<String>> {
    let mut out: Vec<String> = Vec::new();
    for f in &ds.frames {
        for o in FrameFolder::new(&f.dir).labels()?.objects {
            if o.bbox_visible.is_some() && !BACKGROUND_CLASSES.contains(&o.class.as_str()) && !out.contains(&o.class) {
                out.push(o.class);
            }
        }
    }
    out.sort();
    Ok(out)
}

/// A crop ready to write: its 8-bit pixels and its row of `crops.csv` (file name still empty).
struct PendingCrop {
    rgb8: Vec<u8>,
    record: CropRecord,
}

/// 8-bit RGB of an image in `[0, 1]` (rounded, clamped).
fn rgb8_of(img: &RgbImage32) -> Vec<u8> {
    img.data
        .iter()
        .flat_map(|p| p.map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8))
        .collect()
}

/// The crops of one frame, for every category.
fn frame_crops(
    frame: &EvalFrame,
    categories: &[String],
    opts: &CropOptions,
    split: Split,
    hard: Option<&HardNegatives>,
) -> Result<Vec<PendingCrop>> {
    let img = read_labelled_image(frame)?;
    let mut crops: Vec<Crop> = Vec::new();
    for c in categories {
        crops.extend(positive_crops(&img, c, opts));
        let mut rng = negative_stream(&img.key, c, opts.seed);
        crops.extend(random_negative_crops(&img, c, opts, &mut rng));
        if let Some(h) = hard
            && split == Split::Train
        {
            crops.extend(h.crops(&img, c, opts)?);
        }
    }
    Ok(crops
        .into_iter()
        .map(|c| PendingCrop {
            rgb8: rgb8_of(&c.image),
            record: CropRecord {
                file: String::new(),
                category: c.category,
                positive: c.positive,
                split,
                source: c.source,
                window_box: c.window_box,
                flipped: c.flipped,
            },
        })
        .collect())
}

/// A trained detector whose false positives become negatives.
struct HardNegatives {
    model: DetectorModel,
    per_image: usize,
}

impl HardNegatives {
    /// The detector at `path` (what `camsim train` wrote).
    fn load(path: &Path, per_image: usize) -> Result<Self> {
        if !path.is_file() {
            return Err(Error::Usage(format!(
                "--hard-negatives-from {}: no such file (a model written by `camsim train`)",
                path.display()
            )));
        }
        Ok(Self {
            model: load_model(path)?,
            per_image,
        })
    }

    /// The detector's false positives of `category` in `img`: its detections (default
    /// [`DetectOptions`]: raw score above the -1 margin, NMS) whose box has an IoU below
    /// `opts.max_negative_iou` with every object of the category, the `per_image` best by raw
    /// score, each cut as the window [`object_window`] puts around its box.
    fn crops(&self, img: &LabelledImage, category: &str, opts: &CropOptions) -> Result<Vec<Crop>> {
        let mut dets: Vec<_> = detect(&self.model, &img.image, &DetectOptions::default())
            .into_iter()
            .filter(|d| d.category == category)
            .filter(|d| {
                img.objects
                    .iter()
                    .filter(|o| o.category == category)
                    .all(|o| box_iou(d.bbox, o.bbox) < opts.max_negative_iou)
            })
            .collect();
        dets.sort_by(|a, b| b.raw_score.total_cmp(&a.raw_score));
        dets.truncate(self.per_image);
        let [ow, oh] = opts.window_px;
        Ok(dets
            .into_iter()
            .map(|d| {
                let wb = object_window(d.bbox, opts.window_px, opts.context_fraction);
                Crop {
                    image: img.image.crop_resized(wb[0], wb[1], wb[2], wb[3], ow, oh, false),
                    positive: false,
                    category: category.to_string(),
                    source: img.key.clone(),
                    window_box: wb,
                    flipped: false,
                }
            })
            .collect())
    }
}

/// Frames handed to the workers at once (bounds the memory held by pending crops).
const FRAMES_PER_BATCH: usize = 64;

/// Runs `camsim crops`.
pub fn run(args: &CropsArgs) -> Result<()> {
    let opts = options(args)?;
    let ds = EvalDataset::open(&args.dataset)?;
    let known = dataset_categories(&ds)?;
    let categories = if args.categories.is_empty() {
        known.clone()
    } else {
        for c in &args.categories {
            if !known.contains(c) {
                return Err(Error::Usage(format!(
                    "--category {c}: no object of that class in {} (its categories: {})",
                    args.dataset.display(),
                    if known.is_empty() {
                        "none".to_string()
                    } else {
                        known.join(", ")
                    }
                )));
            }
        }
        let mut v = args.categories.clone();
        v.dedup();
        v
    };
    if categories.is_empty() {
        return Err(Error::Usage(format!(
            "{}: no object of a detection category (every object is ground or distractor)",
            args.dataset.display()
        )));
    }
    let hard = match &args.hard_negatives_from {
        Some(p) => Some(HardNegatives::load(p, args.hard_negatives_per_image)?),
        None => None,
    };
    for c in &categories {
        for kind in ["pos", "neg"] {
            let dir = args.out.join(c).join(kind);
            std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
        }
    }
    let pool = super::thread_pool(args.threads)?;
    let bar = TerminalBar::new(args.quiet, ITEMS_TEMPLATE);
    bar.start(ds.frames.len() as u64, "crops");
    let mut records: Vec<CropRecord> = Vec::new();
    let mut counters: BTreeMap<(String, bool), usize> = BTreeMap::new();
    for batch in ds.frames.chunks(FRAMES_PER_BATCH) {
        let per_frame: Vec<Vec<PendingCrop>> = pool.install(|| {
            batch
                .par_iter()
                .map(|f| {
                    let split = split_of3(&f.key, args.val_fraction, args.test_fraction, args.seed);
                    let r = frame_crops(f, &categories, &opts, split, hard.as_ref());
                    bar.advance(1);
                    r
                })
                .collect::<Result<_>>()
        })?;
        let mut pending: Vec<PendingCrop> = per_frame.into_iter().flatten().collect();
        for p in &mut pending {
            let r = &mut p.record;
            let n = counters.entry((r.category.clone(), r.positive)).or_insert(0);
            let kind = if r.positive { "pos" } else { "neg" };
            r.file = format!("{}/{kind}/{:06}.png", r.category, *n);
            *n += 1;
        }
        let [w, h] = opts.window_px;
        pool.install(|| {
            pending.par_iter().try_for_each(|p| {
                camsim::image::io::write_png_rgb8(&args.out.join(&p.record.file), w as u32, h as u32, &p.rgb8)
            })
        })?;
        records.extend(pending.into_iter().map(|p| p.record));
    }
    bar.finish();
    let csv = args.out.join("crops.csv");
    write_crops_csv(&csv, &records)?;
    let json = args.out.join("crops.json");
    let summary = serde_json::json!({
        "dataset": args.dataset.display().to_string(),
        "categories": categories,
        "window_px": opts.window_px,
        "context_fraction": opts.context_fraction,
        "flip": opts.flip,
        "negatives_per_image": opts.negatives_per_image,
        "min_visible_fraction": opts.min_visible_fraction,
        "min_height_px": opts.min_height_px,
        "max_negative_iou": opts.max_negative_iou,
        "val_fraction": args.val_fraction,
        "test_fraction": args.test_fraction,
        "seed": opts.seed,
        "hard_negatives_from": args.hard_negatives_from.as_ref().map(|p| p.display().to_string()),
        "frames": ds.frames.len(),
        "crops": records.len(),
    });
    let text = serde_json::to_string_pretty(&summary).map_err(|e| Error::Encode {
        path: json.clone(),
        message: e.to_string(),
    })?;
    camsim::image::io::write_atomic(&json, text.as_bytes())?;
    for c in &categories {
        let count = |pos: bool, s: Split| {
            records
                .iter()
                .filter(|r| &r.category == c && r.positive == pos && r.split == s)
                .count()
        };
        let line = |pos: bool| {
            [Split::Train, Split::Validation, Split::Test]
                .map(|s| format!("{} {}", count(pos, s), s.name()))
                .join(" / ")
        };
        println!("  {c}: positives {}; negatives {}", line(true), line(false));
    }
    println!(
        "camsim crops: {} crops ({}x{}) from {} frames; wrote {}, {} and the PNGs in {}",
        records.len(),
        opts.window_px[0],
        opts.window_px[1],
        ds.frames.len(),
        csv.display(),
        json.file_name()
            .map_or_else(String::new, |n| n.to_string_lossy().into_owned()),
        args.out.display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::parse_window;

    #[test]
    fn window_sizes_parse_and_bad_ones_are_usage_errors() {
        assert_eq!(parse_window("64x128").unwrap(), [64, 128]);
        assert_eq!(parse_window("96X64").unwrap(), [96, 64]);
        for bad in ["64", "64x", "x128", "60x128", "8x16", "64x128x3", "-64x128", "abc"] {
            assert!(parse_window(bad).is_err(), "{bad}");
        }
    }
}
