//! Latent SVM training of a part-based model (P. Felzenszwalb, R. Girshick, D. McAllester and
//! D. Ramanan, "Object Detection with Discriminatively Trained Part-Based Models", PAMI 2010,
//! sections 4 and 5; FGMR below), on camsim's Dalal-Triggs block features ([`super::parts`]).
//!
//! **Feature vector** (FGMR eq. 8). For a placement `z` (root level and block, each part's
//! position), `Phi(x, z)` is the concatenation of: the root's window of blocks at `z`; each
//! part's window at its position (at the part level); each part's `(-dx, -dx^2, -dy, -dy^2)`
//! with `(dx, dy)` its displacement from its anchor; and a bias feature `1`. The model's weight
//! vector ([`model_weights`]) is laid out the same way (filters, deformations
//! `(a_x, b_x, a_y, b_y)`, bias), so that `Phi(x, z) . w` is the model's score at `z`
//! ([`PartModel::score_level`]) up to f32 round-off.
//!
//! **Training** ([`train_part_model`]), from a trained root filter: parts initialised from
//! the root ([`init_parts`], FGMR section 5.2), then `rounds` rounds of coordinate descent on
//! the latent SVM objective (FGMR section 4.2): (1) relabel the positives: for each training
//! object, the best-scoring placement among root placements whose window has IoU >= 0.7 with
//! the object's window ([`object_window`]; objects with no such placement are dropped and
//! counted); (2) mine hard negatives: per image the highest-scoring placements whose claimed
//! box has IoU < 0.3 with every object of the category ([`is_negative_window`]), spread by
//! a greedy suppression so they are not all one blob, added to a cache that keeps the
//! hardest `max_negatives` (FGMR section 4.4's data mining, simplified); (3) train the linear
//! SVM on the `Phi` vectors and unpack its weights into the model. The quadratic deformation
//! coefficients are kept `>= 0.01` (FGMR's lower bound, so that the distance transform stays
//! well defined). Mirror images of the training images add positives when `flip` (FGMR train
//! a mirrored component instead; camsim's single root is trained on flipped crops, so its
//! part model sees both too).
//!
//! Images are processed in parallel (rayon) and gathered in order; the SVM is seeded: the
//! result is the same for any thread count.

use std::time::Instant;

use rayon::prelude::*;

use super::crops::{
    CropOptions, LabelledBox, LabelledImage, Split, box_iou, is_negative_window, is_positive_object, object_window,
    split_of,
};
use super::detector::{DetectOptions, WindowScorer, match_detections};
use super::nms::nms;
use super::parts::{PartInitOptions, PartModel, Placement, init_parts, push_window};
use super::pyramid::{HogPyramid, PyramidOptions};
use super::window_model::{CategoryModel, DetectorModel};
use crate::error::{Error, Result};
use crate::learn::platt::PlattScaling;
use crate::learn::svm::{LinearSvm, SvmOptions};
use crate::vision::distance_transform::Deformation;
use crate::vision::hog::HogOptions;
use crate::vision::rgb::RgbImage32;

/// Options of [`train_part_model`].
#[derive(Clone, Debug, PartialEq)]
pub struct LatentOptions {
    /// Latent SVM rounds (relabel, mine, train). Default `3`.
    pub rounds: usize,
    /// Part initialisation. Default [`PartInitOptions::default`] (6 parts for a large root).
    pub init: PartInitOptions,
    /// SVM options; `c` is replaced by the root model's validated `C` when
    /// [`LatentOptions::use_root_c`]. Default [`SvmOptions::default`] with `c = 0.01`.
    pub svm: SvmOptions,
    /// Use the root model's validated `C` (`facts.c`, when positive). Default `true`.
    pub use_root_c: bool,
    /// HOG settings (must be the detector's). Default [`HogOptions::default`].
    pub hog: HogOptions,
    /// Pyramid settings (must be the detector's, `upsample` for the parts). Default
    /// [`PyramidOptions::default`].
    pub pyramid: PyramidOptions,
    /// Which objects make positives ([`is_positive_object`]: visible fraction, height,
    /// truncation) and `max_negative_iou` for negatives. Default [`CropOptions::default`].
    pub crops: CropOptions,
    /// A positive's placement needs a window with IoU at least this with the object's
    /// window. Default `0.7` (FGMR section 4.3).
    pub positive_iou: f64,
    /// Hard negatives mined per image and round. Default `20`.
    pub negatives_per_image: usize,
    /// Mined negatives suppress others whose windows overlap theirs by more than this IoU.
    /// Default `0.5`.
    pub negative_spread_iou: f64,
    /// Negative cache size: the hardest ones are kept. Default `4000`.
    pub max_negatives: usize,
    /// Lower bound of the quadratic deformation coefficients. Default `0.01` (FGMR).
    pub min_quadratic: f32,
    /// Add the images' mirror images as positives. Default `true`.
    pub flip: bool,
    /// Weight the positives' C by negatives / positives each round (liblinear's `-w1`,
    /// class-balanced, as the root model is trained). Default `true`.
    pub balance_classes: bool,
}

impl Default for LatentOptions {
    fn default() -> Self {
        Self {
            rounds: 3,
            init: PartInitOptions::default(),
            svm: SvmOptions {
                c: 0.01,
                ..SvmOptions::default()
            },
            use_root_c: true,
            hog: HogOptions::default(),
            pyramid: PyramidOptions::default(),
            crops: CropOptions::default(),
            positive_iou: 0.7,
            negatives_per_image: 20,
            negative_spread_iou: 0.5,
            max_negatives: 4000,
            min_quadratic: 0.01,
            flip: true,
            balance_classes: true,
        }
    }
}

/// What one latent round did.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct RoundReport {
    /// Positives used (objects with a placement of IoU >= `positive_iou`).
    pub positives: usize,
    /// Objects dropped for want of such a placement.
    pub dropped: usize,
    /// Negatives mined this round.
    pub mined_negatives: usize,
    /// Negatives in the cache the SVM trained on.
    pub negatives: usize,
    /// Seconds of the round.
    pub seconds: f64,
}

/// How [`train_part_model`] went.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct LatentReport {
    /// One entry per round.
    pub rounds: Vec<RoundReport>,
    /// Parts of the model.
    pub parts: usize,
    /// Length of `Phi`.
    pub dims: usize,
    /// Seconds in all.
    pub seconds: f64,
}

/// Length of `Phi(x, z)` for `model` (module doc).
pub fn latent_dims(model: &PartModel) -> usize {
    model.root.len() + model.parts.iter().map(|p| p.filter.len() + 4).sum::<usize>() + 1
}

/// The model's weight vector in `Phi`'s layout: root, part filters, each part's deformation
/// `(a_x, b_x, a_y, b_y)`, bias.
pub fn model_weights(model: &PartModel) -> Vec<f32> {
    let mut w = Vec::with_capacity(latent_dims(model));
    w.extend_from_slice(&model.root.weights);
    for p in &model.parts {
        w.extend_from_slice(&p.filter.weights);
    }
    for p in &model.parts {
        let d = p.deformation;
        w.extend_from_slice(&[d.dx, d.dx2, d.dy, d.dy2]);
    }
    w.push(model.bias);
    w
}

/// Sets the model's filters, deformations and bias from `w` (in [`model_weights`]' layout,
/// `latent_dims(model)` values), with the quadratic coefficients raised to `min_quadratic`.
/// Errors when `w` has the wrong length.
pub fn set_model_weights(model: &mut PartModel, w: &[f32], min_quadratic: f32) -> Result<()> {
    if w.len() != latent_dims(model) {
        return Err(Error::Usage(format!(
            "part model weights: {} values for a model of {}",
            w.len(),
            latent_dims(model)
        )));
    }
    let mut at = model.root.len();
    model.root.weights.copy_from_slice(&w[..at]);
    for p in &mut model.parts {
        let n = p.filter.len();
        p.filter.weights.copy_from_slice(&w[at..at + n]);
        at += n;
    }
    for p in &mut model.parts {
        p.deformation = Deformation {
            dx: w[at],
            dx2: w[at + 1].max(min_quadratic),
            dy: w[at + 2],
            dy2: w[at + 3].max(min_quadratic),
        };
        at += 4;
    }
    model.bias = w[at];
    Ok(())
}

/// `Phi(x, z)` of placement `z` in `pyr` (module doc), `latent_dims(model)` values. Panics when
/// `z` does not come from `model`'s scoring of `pyr` (a window outside its map).
pub fn latent_features(model: &PartModel, pyr: &HogPyramid, z: &Placement) -> Vec<f32> {
    let mut phi = Vec::with_capacity(latent_dims(model));
    let [rw, rh] = model.root_blocks();
    push_window(&pyr.levels[z.level].map, z.root[0], z.root[1], rw, rh, &mut phi);
    let part_level = z.level.saturating_sub(pyr.levels_per_octave);
    for (p, q) in model.parts.iter().zip(&z.parts) {
        push_window(
            &pyr.levels[part_level].map,
            q[0],
            q[1],
            p.filter.w_blocks,
            p.filter.h_blocks,
            &mut phi,
        );
    }
    for (p, q) in model.parts.iter().zip(&z.parts) {
        let dx = q[0] as f32 - (2 * z.root[0]) as f32 - p.anchor[0] as f32;
        let dy = q[1] as f32 - (2 * z.root[1]) as f32 - p.anchor[1] as f32;
        phi.extend_from_slice(&[-dx, -dx * dx, -dy, -dy * dy]);
    }
    phi.push(1.0);
    phi
}

/// The root-only part model of a trained category (no parts; the same filter, bias, window
/// and calibration), the start of [`train_part_model`].
pub fn root_part_model(root: &CategoryModel) -> PartModel {
    PartModel {
        name: root.name.clone(),
        component: root.component,
        shape: root.shape,
        context_fraction: root.context_fraction,
        root: root.root.clone(),
        parts: Vec::new(),
        bias: root.bias,
        platt: root.platt,
    }
}

/// What one image gives a round: positives' and negatives' `Phi` (bias feature dropped) and
/// the count of objects without a placement.
struct ImageHarvest {
    positives: Vec<Vec<f32>>,
    negatives: Vec<(f32, Vec<f32>)>,
    dropped: usize,
}

/// The image mirrored left-right, with its boxes.
fn mirrored(img: &LabelledImage) -> LabelledImage {
    let (w, h) = (img.image.width, img.image.height);
    let image = RgbImage32::from_fn(w, h, |x, y| img.image.get(w - 1 - x, y));
    let objects = img
        .objects
        .iter()
        .map(|o| LabelledBox {
            bbox: [w as f64 - o.bbox[0] - o.bbox[2], o.bbox[1], o.bbox[2], o.bbox[3]],
            ..o.clone()
        })
        .collect();
    LabelledImage {
        key: img.key.clone(),
        image,
        objects,
    }
}

/// Positives (best placement per object) and, unless `positives_only`, hard negatives of one
/// image under the current model.
fn harvest(
    model: &PartModel,
    img: &LabelledImage,
    category: &str,
    opts: &LatentOptions,
    positives_only: bool,
) -> ImageHarvest {
    let pyr = HogPyramid::build(&img.image, &opts.hog, &opts.pyramid);
    let levels = model.score_pyramid(&pyr);
    let [rw, rh] = model.root_blocks();
    let window_px = model.shape.window_px(pyr.cell_px);
    let dims = latent_dims(model) - 1;
    let strip = |mut phi: Vec<f32>| {
        phi.truncate(dims);
        phi
    };
    let mut out = ImageHarvest {
        positives: Vec::new(),
        negatives: Vec::new(),
        dropped: 0,
    };
    for o in img
        .objects
        .iter()
        .filter(|o| o.category == category && is_positive_object(o, &opts.crops))
    {
        let target = object_window(o.bbox, window_px, model.context_fraction);
        let mut best: Option<(f32, usize, usize, usize)> = None;
        for (k, ls) in levels.iter().enumerate() {
            let b0 = pyr.block_to_image_box(ls.level, 0, 0, rw, rh);
            let ratio = (b0[2] * b0[3]) / (target[2] * target[3]);
            // IoU of two boxes is at most min(area ratio, 1 / area ratio).
            if ratio.is_nan() || ratio < opts.positive_iou || ratio * opts.positive_iou > 1.0 {
                continue;
            }
            for by in 0..ls.scores.height {
                for bx in 0..ls.scores.width {
                    let s = ls.scores.data[by * ls.scores.width + bx];
                    if best.is_some_and(|b| s <= b.0) {
                        continue;
                    }
                    if box_iou(pyr.block_to_image_box(ls.level, bx, by, rw, rh), target) >= opts.positive_iou {
                        best = Some((s, k, bx, by));
                    }
                }
            }
        }
        match best {
            Some((_, k, bx, by)) => {
                out.positives
                    .push(strip(latent_features(model, &pyr, &levels[k].placement(bx, by))));
            }
            None => out.dropped += 1,
        }
    }
    if positives_only || opts.negatives_per_image == 0 {
        return out;
    }
    // Candidate negatives: the best-scoring placements, checked against the objects.
    let mut cands: Vec<(f32, usize, usize, usize)> = Vec::new();
    for (k, ls) in levels.iter().enumerate() {
        for by in 0..ls.scores.height {
            for bx in 0..ls.scores.width {
                cands.push((ls.scores.data[by * ls.scores.width + bx], k, bx, by));
            }
        }
    }
    cands.sort_by(|a, b| b.0.total_cmp(&a.0));
    let mut chosen: Vec<[f64; 4]> = Vec::new();
    for (s, k, bx, by) in cands {
        if out.negatives.len() >= opts.negatives_per_image || !s.is_finite() {
            break;
        }
        let window = pyr.block_to_image_box(levels[k].level, bx, by, rw, rh);
        if !is_negative_window(img, category, window, &opts.crops)
            || chosen.iter().any(|c| box_iou(*c, window) > opts.negative_spread_iou)
        {
            continue;
        }
        chosen.push(window);
        out.negatives
            .push((s, strip(latent_features(model, &pyr, &levels[k].placement(bx, by)))));
    }
    out
}

/// Trains a part-based model for `category` from its trained root model `root` on `images`
/// (module doc), then calibrates its scores ([`calibrate_part_model`]) on the same images.
/// Returns the model and a report. Errors when no object of the category has a placement or
/// no negative is found, or the SVM fails.
pub fn train_part_model(
    root: &CategoryModel,
    images: &[LabelledImage],
    category: &str,
    opts: &LatentOptions,
) -> Result<(PartModel, LatentReport)> {
    let start = Instant::now();
    let mut model = root_part_model(root);
    model.name = category.to_string();
    model.parts = init_parts(&model.root, &opts.init);
    let mut svm_opts = opts.svm.clone();
    if opts.use_root_c && root.facts.c > 0.0 && root.facts.c.is_finite() {
        svm_opts.c = root.facts.c;
    }
    let mirrors: Vec<LabelledImage> = if opts.flip {
        images.par_iter().map(mirrored).collect()
    } else {
        Vec::new()
    };
    let dims = latent_dims(&model) - 1;
    let mut report = LatentReport {
        parts: model.parts.len(),
        dims: dims + 1,
        ..LatentReport::default()
    };
    let mut cache: Vec<Vec<f32>> = Vec::new();
    for _round in 0..opts.rounds.max(1) {
        let t = Instant::now();
        let jobs: Vec<(&LabelledImage, bool)> = images
            .iter()
            .map(|i| (i, false))
            .chain(mirrors.iter().map(|i| (i, true)))
            .collect();
        let harvests: Vec<ImageHarvest> = jobs
            .par_iter()
            .map(|(img, positives_only)| harvest(&model, img, category, opts, *positives_only))
            .collect();
        let mut positives = Vec::new();
        let mut dropped = 0;
        let mut mined = 0;
        for h in harvests {
            positives.extend(h.positives);
            dropped += h.dropped;
            mined += h.negatives.len();
            cache.extend(h.negatives.into_iter().map(|(_, phi)| phi));
        }
        if positives.is_empty() {
            return Err(Error::Usage(format!(
                "part model for {category}: no object has a root placement with IoU >= {}",
                opts.positive_iou
            )));
        }
        if cache.is_empty() {
            return Err(Error::Usage(format!(
                "part model for {category}: no negative window found"
            )));
        }
        // Keep the hardest negatives under the current model (stable: ties keep order).
        if cache.len() > opts.max_negatives.max(1) {
            let w = model_weights(&model);
            let mut scored: Vec<(f32, Vec<f32>)> = cache
                .drain(..)
                .map(|phi| (super::filter::dot(&phi, &w[..dims]), phi))
                .collect();
            scored.sort_by(|a, b| b.0.total_cmp(&a.0));
            scored.truncate(opts.max_negatives.max(1));
            cache = scored.into_iter().map(|(_, phi)| phi).collect();
        }
        let n = positives.len() + cache.len();
        let mut x = Vec::with_capacity(n * dims);
        let mut y = Vec::with_capacity(n);
        for p in &positives {
            x.extend_from_slice(p);
            y.push(1i8);
        }
        for q in &cache {
            x.extend_from_slice(q);
            y.push(-1i8);
        }
        if opts.balance_classes {
            svm_opts.positive_weight = cache.len() as f64 / positives.len() as f64;
        }
        let svm = LinearSvm::train(&x, dims, &y, &svm_opts)?;
        let mut w = svm.weights;
        w.push(svm.bias);
        set_model_weights(&mut model, &w, opts.min_quadratic)?;
        report.rounds.push(RoundReport {
            positives: positives.len(),
            dropped,
            mined_negatives: mined,
            negatives: cache.len(),
            seconds: t.elapsed().as_secs_f64(),
        });
    }
    let _ = calibrate_part_model(&mut model, images, &opts.hog, &opts.pyramid, &DetectOptions::default());
    report.seconds = start.elapsed().as_secs_f64();
    Ok((model, report))
}

/// Part models for every category of a trained root detector: each trained by
/// [`train_part_model`] on the **training** split of `images` ([`split_of`] with the root
/// training's `val_fraction` and `seed`, so the same frames) and calibrated on the
/// **validation** split ([`calibrate_part_model`]), as the root models are. `opts.hog` and
/// `opts.pyramid` are replaced by the detector's. Returns the models in the detector's
/// category order with their reports.
pub fn train_part_models(
    images: &[LabelledImage],
    root: &DetectorModel,
    opts: &LatentOptions,
    val_fraction: f64,
    seed: u64,
) -> Result<Vec<(PartModel, LatentReport)>> {
    let opts = LatentOptions {
        hog: root.hog.clone(),
        pyramid: root.pyramid_options(),
        ..opts.clone()
    };
    let (train, val): (Vec<LabelledImage>, Vec<LabelledImage>) = images
        .iter()
        .cloned()
        .partition(|i| split_of(&i.key, val_fraction, seed) == Split::Train);
    let mut out = Vec::with_capacity(root.categories.len());
    for cat in &root.categories {
        let (mut model, mut report) = train_part_model(cat, &train, &cat.name, &opts)?;
        if !val.is_empty() {
            let t = Instant::now();
            calibrate_part_model(&mut model, &val, &opts.hog, &opts.pyramid, &DetectOptions::default());
            report.seconds += t.elapsed().as_secs_f64();
        }
        out.push((model, report));
    }
    Ok(out)
}

/// Fits the model's Platt sigmoid (raw score to probability) on its detections in `images`
/// after NMS: a detection is positive when it matches an object of the category at IoU 0.5
/// ([`match_detections`]), as the root model is calibrated. Returns `(detections, true
/// ones)`; leaves the calibration unchanged when either class is missing.
pub fn calibrate_part_model(
    model: &mut PartModel,
    images: &[LabelledImage],
    hog: &HogOptions,
    pyramid: &PyramidOptions,
    detect: &DetectOptions,
) -> (usize, usize) {
    let per_image: Vec<(Vec<f64>, Vec<bool>)> = images
        .par_iter()
        .map(|img| {
            let pyr = HogPyramid::build(&img.image, hog, pyramid);
            let dets = nms(model.detect(&pyr, detect), detect.nms_iou);
            let (hit, _) = match_detections(&dets, &img.objects, &model.name, 0.5);
            (dets.iter().map(|d| d.raw_score).collect(), hit)
        })
        .collect();
    let scores: Vec<f64> = per_image.iter().flat_map(|p| p.0.iter().copied()).collect();
    let labels: Vec<bool> = per_image.iter().flat_map(|p| p.1.iter().copied()).collect();
    let trues = labels.iter().filter(|&&l| l).count();
    if trues > 0 && trues < labels.len() {
        model.platt = PlattScaling::fit(&scores, &labels);
    }
    (labels.len(), trues)
}

#[cfg(test)]
#[path = "latent_tests.rs"]
mod tests;
