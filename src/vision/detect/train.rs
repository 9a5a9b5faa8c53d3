//! Training the root-filter detector (N. Dalal and B. Triggs, CVPR 2005, section 3: a linear
//! SVM on HOG windows, then a retraining on the hard negatives the first detector finds;
//! P. Felzenszwalb et al., PAMI 2010, section 4.5: a cache of hard negatives over several
//! data-mining rounds), with a Platt-calibrated score (J. Platt, 1999) per category.
//!
//! Per category, from the frames of the **training** split ([`split_of`] by sequence):
//!
//! 1. **Components and windows**: the positives' visible boxes are sorted by aspect `w / h`
//!    and split into [`TrainOptions::components`] groups of equal count
//!    ([`aspect_thresholds`]; fewer when a group would hold less than
//!    [`TrainOptions::min_component_positives`] objects), as Felzenszwalb et al. initialise
//!    their mixture models (section 5.1). Each group is a component with its own root filter
//!    and window: aspect = the group's median, area [`TrainOptions::window_area_cells`] cells
//!    ([`window_shape`]). Every later stage runs per component; a component's positives are
//!    its group's objects, its negatives what is far from every object of the category.
//! 2. **Crops**: positives ([`positive_crops_where`]: visible fraction, height and truncation
//!    tests, the context margin, mirror images) and random negatives
//!    ([`random_negative_crops`]) of both splits, each resampled to the window; HOG
//!    descriptors in the detector's own layout ([`HogFeatureMap::window`]).
//! 3. **SVM**: [`select_c`] over [`TrainOptions::c_grid`], trained on the training crops,
//!    scored by window accuracy on the validation crops; positives weighted by
//!    `negatives / positives` (liblinear's `-w1`, class-balanced) unless
//!    [`TrainOptions::positive_weight`] is given.
//! 4. **Hard negatives**, [`TrainOptions::mining_rounds`] times: the detector runs over every
//!    training image; windows scoring above [`TrainOptions::mining_threshold`] whose claimed
//!    object box has IoU `<` [`CropOptions::max_negative_iou`] (0.3) with every object of the
//!    category join the cache (the best [`TrainOptions::hard_negatives_per_image`] per image,
//!    a window at most once, the hardest [`TrainOptions::max_hard_negatives`] kept), and the
//!    SVM is retrained at the chosen C.
//! 5. **Box regression** ([`super::box_regression`]): per component a ridge regression from
//!    the window's descriptor to the object's box, on jittered windows about the training
//!    positives, its `lambda` chosen on the validation positives (none kept when it does not
//!    raise their mean IoU).
//! 6. **Calibration**: on the **validation** images the detector's detections after NMS
//!    (raw score above the detection threshold) are labelled true when they match an object
//!    of the category at IoU `>= 0.5` ([`match_detections`]), and a Platt sigmoid is fitted
//!    to their raw scores. With a single class in that set (or a fit that does not rise with
//!    the score) the sigmoid keeps slope `-1` and takes the smoothed base rate as its offset,
//!    so the ranking survives.
//!
//! Every stage is parallel over images or crops (rayon) and gathered in order, and the SVM
//! is deterministic, so the model is the same for any thread count.

use std::collections::HashSet;
use std::time::Instant;

use rayon::prelude::*;

use super::box_regression::{RegressionOptions, fit_box_regressor, regression_samples};
use super::box_regressor::RegressionFacts;
use super::crops::{
    CropOptions, LabelledImage, Split, box_iou, categories_of, is_positive_object, positive_crops_where,
    random_negative_crops, split_of,
};
use super::detector::{DetectOptions, WindowScorer, match_detections};
use super::filter::LinearFilter;
use super::nms::nms;
use super::pyramid::{HogPyramid, PyramidOptions};
use super::window_descriptor::window_descriptor;
use super::window_model::{
    CategoryModel, DetectorModel, TrainingFacts, WindowShape, aspect_thresholds, component_range, in_aspect_range,
    median, window_shape,
};
use crate::error::{Error, Result};
use crate::learn::platt::PlattScaling;
use crate::learn::svm::{DEFAULT_C_GRID, LinearSvm, SvmOptions, select_c};
use crate::progress::Progress;
use crate::random::{RandomStream, mix64};
use crate::vision::hog::HogOptions;

/// How [`train_detector`] trains.
#[derive(Clone, Debug, PartialEq)]
pub struct TrainOptions {
    /// HOG settings. Default [`HogOptions::default`] (8-px cells, 2x2-cell blocks, 9 bins).
    pub hog: HogOptions,
    /// Pyramid settings (for mining, calibration and the model). Default
    /// [`PyramidOptions::default`]: step 2^(1/5), one upsampled octave.
    pub pyramid: PyramidOptions,
    /// Crop settings; `window_px` is replaced by each category's window. Default
    /// [`CropOptions::default`] (context 1/8, flips, 10 random negatives per image).
    pub crops: CropOptions,
    /// Window area in cells. Default `80`: e.g. 9x9 cells (72x72 px) for a square category,
    /// whose object is 54 px tall, so that the upsampled octave reaches 27-px objects (camsim's
    /// detection sets hold objects 30-160 px tall in 320x240 frames). Chosen on a generated
    /// set (seed 1506: 110 training, 42 test images) that is not the one the check reports:
    /// test AP50 0.221 at 48 cells, 0.249 at 80, 0.233 at 128 (2 mining rounds).
    pub window_area_cells: usize,
    /// Jittered copies of every positive window (flips included): centre shifts and a scale
    /// change, each uniform within `±positive_jitter` of the window's size (in `ln` for the
    /// scale), so the filters see the placements the pyramid's grid gives. Default `2`.
    pub positive_jitters: usize,
    /// Largest jitter, as a fraction of the window. Default `0.05` (about half a cell of an
    /// 80-cell window: the pyramid's grid is one cell and 2^(1/5) in scale).
    pub positive_jitter: f64,
    /// Aspect components per category (root filters, each with its own window). Default `2`:
    /// on the seed-1506 set above test AP50 was 0.283 with 1, 0.319 with 2, 0.308 with 3
    /// components; on another (seed 1601: 160 training, 60 test images, box distractors
    /// left out) 0.353 with 1 and 0.378 with 2, 0.405 with box regression added.
    pub components: usize,
    /// Fewest positive objects (before flips) a component is trained on; a category with
    /// fewer gets fewer components. Default `12`.
    pub min_component_positives: usize,
    /// Fraction of sequences for validation (C, calibration). Default `0.25`.
    pub val_fraction: f64,
    /// Seed of the split and the random negatives. Default `0`.
    pub seed: u64,
    /// The C values tried. Default [`DEFAULT_C_GRID`] (0.001 to 10).
    pub c_grid: Vec<f64>,
    /// SVM settings (`c` and `positive_weight` are set by training). Default liblinear's.
    pub svm: SvmOptions,
    /// Factor on C for the positives; `None`: negatives / positives of each training set.
    pub positive_weight: Option<f64>,
    /// Hard-negative mining rounds. Default `5`: on the set above (80 cells) AP50 rose from
    /// 0.249 with 2 rounds to 0.283 with 5.
    pub mining_rounds: usize,
    /// Windows scoring above this are hard-negative candidates. Default `-1.0` (the margin).
    pub mining_threshold: f64,
    /// Hard negatives taken per training image and category per round (the best). Default `20`.
    pub hard_negatives_per_image: usize,
    /// Hard-negative cache size per category (the hardest are kept). Default `20000`.
    pub max_hard_negatives: usize,
    /// IoU at which a validation detection counts as true for calibration. Default `0.5`.
    pub calibration_iou: f64,
    /// Detection settings for calibration. Default [`DetectOptions::default`].
    pub detect: DetectOptions,
    /// Box regression per component after mining (`None`: the windows' own boxes). Default
    /// [`RegressionOptions::default`].
    pub regression: Option<RegressionOptions>,
}

impl Default for TrainOptions {
    fn default() -> Self {
        Self {
            hog: HogOptions::default(),
            pyramid: PyramidOptions::default(),
            crops: CropOptions::default(),
            window_area_cells: 80,
            components: 2,
            positive_jitters: 2,
            positive_jitter: 0.05,
            min_component_positives: 12,
            val_fraction: 0.25,
            seed: 0,
            c_grid: DEFAULT_C_GRID.to_vec(),
            svm: SvmOptions::default(),
            positive_weight: None,
            mining_rounds: 5,
            mining_threshold: -1.0,
            hard_negatives_per_image: 20,
            max_hard_negatives: 20000,
            calibration_iou: 0.5,
            detect: DetectOptions::default(),
            regression: Some(RegressionOptions::default()),
        }
    }
}

/// Rows and labels for the SVM.
#[derive(Clone, Debug, Default)]
struct Rows {
    x: Vec<f32>,
    y: Vec<i8>,
}

impl Rows {
    fn push(&mut self, row: &[f32], label: i8) {
        self.x.extend_from_slice(row);
        self.y.push(label);
    }
    fn count(&self, label: i8) -> usize {
        self.y.iter().filter(|&&v| v == label).count()
    }
}

/// One component's training state between stages.
struct CategoryState {
    name: String,
    component: usize,
    aspect_range: [Option<f64>; 2],
    shape: WindowShape,
    median_aspect: f64,
    train: Rows,
    val: Rows,
    hard: Vec<(f64, Vec<f32>)>,
    seen: HashSet<(usize, usize, usize, usize)>,
    c: f64,
    c_scores: Vec<(f64, f64)>,
    svm: LinearSvm,
    regression: RegressionFacts,
    seconds: f64,
}

/// Positive (of the objects with an aspect in `range`) and random-negative descriptors of
/// `category` in `images` (in image order).
fn crop_rows(
    images: &[&LabelledImage],
    category: &str,
    range: [Option<f64>; 2],
    shape: WindowShape,
    opts: &TrainOptions,
    salt: u64,
) -> Rows {
    let copts = CropOptions {
        window_px: shape.window_px(opts.hog.cell_px),
        ..opts.crops.clone()
    };
    let per_image: Vec<Vec<(Vec<f32>, i8)>> = images
        .par_iter()
        .enumerate()
        .map(|(i, img)| {
            let mut rng = RandomStream::seeded(mix64(opts.seed ^ mix64(salt ^ mix64(i as u64))));
            let mut crops =
                positive_crops_where(img, category, &copts, |o| in_aspect_range(o.bbox[2] / o.bbox[3], range));
            // Jittered copies of each positive window (its own stream, so the negatives
            // drawn do not depend on the jitter count).
            let mut jrng = RandomStream::seeded(mix64(0x717e ^ opts.seed ^ mix64(salt ^ mix64(i as u64))));
            let mut jittered = Vec::new();
            for c in crops.iter() {
                for _ in 0..opts.positive_jitters {
                    let mut u = || opts.positive_jitter * (2.0 * jrng.next_f64() - 1.0);
                    let [x, y, w, h] = c.window_box;
                    let s = u().exp();
                    let (cx, cy) = (x + 0.5 * w + u() * w, y + 0.5 * h + u() * h);
                    let mut j = c.clone();
                    j.window_box = [cx - 0.5 * w * s, cy - 0.5 * h * s, w * s, h * s];
                    jittered.push(j);
                }
            }
            crops.extend(jittered);
            crops.extend(random_negative_crops(img, category, &copts, &mut rng));
            crops
                .iter()
                .filter_map(|c| {
                    let row = window_descriptor(&img.image, c.window_box, c.flipped, shape, &opts.hog)?;
                    Some((row, if c.positive { 1 } else { -1 }))
                })
                .collect()
        })
        .collect();
    let mut rows = Rows::default();
    for (row, label) in per_image.iter().flatten() {
        rows.push(row, *label);
    }
    rows
}

fn svm_options(opts: &TrainOptions, c: f64, rows: &Rows) -> SvmOptions {
    let (p, n) = (rows.count(1).max(1), rows.count(-1).max(1));
    SvmOptions {
        c,
        positive_weight: opts.positive_weight.unwrap_or(n as f64 / p as f64),
        ..opts.svm.clone()
    }
}

fn model_of(st: &CategoryState, opts: &TrainOptions) -> CategoryModel {
    let [wb, hb] = st.shape.blocks(opts.hog.block_cells);
    CategoryModel {
        name: st.name.clone(),
        component: st.component,
        shape: st.shape,
        context_fraction: opts.crops.context_fraction,
        root: LinearFilter {
            w_blocks: wb,
            h_blocks: hb,
            dims: opts.hog.block_dims(),
            weights: st.svm.weights.clone(),
        },
        bias: st.svm.bias,
        platt: PlattScaling::default(),
        regressor: None,
        facts: TrainingFacts::default(),
    }
}

/// Trains a root-filter detector on the labelled images (every category of
/// [`categories_of`]); `progress` sees one stage per step (`crops`, `mining round k`,
/// `calibration`). Errors ([`Error::Usage`]) when a category has no training positive or the
/// split leaves no training or validation images.
pub fn train_detector(images: &[LabelledImage], opts: &TrainOptions, progress: &dyn Progress) -> Result<DetectorModel> {
    opts.hog.validate()?;
    let (train, val): (Vec<&LabelledImage>, Vec<&LabelledImage>) = images
        .iter()
        .partition(|i| split_of(&i.key, opts.val_fraction, opts.seed) == Split::Train);
    if train.is_empty() || val.is_empty() {
        return Err(Error::Usage(format!(
            "training needs training and validation sequences: {} and {} of {} frames (val fraction {})",
            train.len(),
            val.len(),
            images.len(),
            opts.val_fraction
        )));
    }
    let categories = categories_of(images);
    // The components: per category its aspect groups ([`aspect_thresholds`]).
    let mut units: Vec<(String, usize, [Option<f64>; 2])> = Vec::new();
    for cat in &categories {
        let aspects: Vec<f64> = train
            .iter()
            .flat_map(|i| i.objects.iter())
            .filter(|o| o.category == *cat && is_positive_object(o, &opts.crops))
            .map(|o| o.bbox[2] / o.bbox[3])
            .collect();
        if aspects.is_empty() {
            return Err(Error::Usage(format!("category `{cat}` has no training positive")));
        }
        let thresholds = aspect_thresholds(&aspects, opts.components.max(1), opts.min_component_positives);
        for j in 0..=thresholds.len() {
            units.push((cat.clone(), j, component_range(&thresholds, j)));
        }
    }
    let mut states = Vec::with_capacity(units.len());
    progress.start(units.len() as u64, "crops + SVM");
    for (k, (cat, component, range)) in units.into_iter().enumerate() {
        let t0 = Instant::now();
        let aspects: Vec<f64> = train
            .iter()
            .flat_map(|i| i.objects.iter())
            .filter(|o| o.category == cat && is_positive_object(o, &opts.crops))
            .map(|o| o.bbox[2] / o.bbox[3])
            .filter(|&a| in_aspect_range(a, range))
            .collect();
        let median_aspect =
            median(&aspects).ok_or_else(|| Error::Usage(format!("category `{cat}` has no training positive")))?;
        let shape = window_shape(median_aspect, opts.window_area_cells, 3);
        let train_rows = crop_rows(&train, &cat, range, shape, opts, 2 * k as u64);
        let val_rows = crop_rows(&val, &cat, range, shape, opts, 2 * k as u64 + 1);
        if train_rows.count(1) == 0 || val_rows.y.is_empty() {
            return Err(Error::Usage(format!(
                "category `{cat}`: no training positive or no validation crop"
            )));
        }
        let dims = train_rows.x.len() / train_rows.y.len();
        let svm_opts = svm_options(opts, 1.0, &train_rows);
        let (c, svm, c_scores) = select_c(
            &train_rows.x,
            &train_rows.y,
            &val_rows.x,
            &val_rows.y,
            dims,
            &opts.c_grid,
            &svm_opts,
        )?;
        states.push(CategoryState {
            name: cat,
            component,
            aspect_range: range,
            shape,
            median_aspect,
            train: train_rows,
            val: val_rows,
            hard: Vec::new(),
            seen: HashSet::new(),
            c,
            c_scores,
            svm,
            regression: RegressionFacts::default(),
            seconds: t0.elapsed().as_secs_f64(),
        });
        progress.advance(1);
    }
    progress.finish();

    for round in 0..opts.mining_rounds {
        mine_round(&train, &mut states, opts, round, progress)?;
    }

    let mut models: Vec<CategoryModel> = states.iter().map(|st| model_of(st, opts)).collect();
    if let Some(ropts) = &opts.regression {
        progress.start(states.len() as u64, "box regression");
        for (k, (m, st)) in models.iter_mut().zip(states.iter_mut()).enumerate() {
            let t = Instant::now();
            let seed = mix64(opts.seed ^ mix64(0x7e61 + k as u64));
            let sample = |imgs: &[&LabelledImage], salt: u64| {
                regression_samples(
                    imgs,
                    &st.name,
                    st.aspect_range,
                    st.shape,
                    &opts.crops,
                    &opts.hog,
                    ropts,
                    seed ^ salt,
                )
            };
            let (tr, va) = (sample(&train, 0), sample(&val, 1));
            let (reg, facts) = fit_box_regressor(&tr, &va, m.root.weights.len(), ropts)?;
            m.regressor = reg;
            st.regression = facts;
            st.seconds += t.elapsed().as_secs_f64();
            progress.advance(1);
        }
        progress.finish();
    }
    let calibration = calibrate(&val, &models, opts, progress);
    for ((m, st), (platt, n, t, secs)) in models.iter_mut().zip(&states).zip(calibration) {
        let dims = st.val.x.len() / st.val.y.len().max(1);
        m.platt = platt;
        m.facts = TrainingFacts {
            positives: st.train.count(1),
            random_negatives: st.train.count(-1),
            hard_negatives: st.hard.len(),
            median_aspect: st.median_aspect,
            aspect_range: st.aspect_range,
            c: st.c,
            c_scores: st.c_scores.clone(),
            validation_accuracy: st.svm.accuracy(&st.val.x, dims, &st.val.y),
            calibration_detections: n,
            calibration_true: t,
            box_regression: st.regression.clone(),
            train_seconds: st.seconds + secs,
        };
    }
    Ok(DetectorModel {
        hog: opts.hog.clone(),
        pyramid: opts.pyramid,
        categories: models,
    })
}

/// Pyramid options covering every category's filter.
fn pyramid_for(models: &[CategoryModel], opts: &TrainOptions) -> PyramidOptions {
    let w = models.iter().map(|m| m.root.w_blocks).min().unwrap_or(1);
    let h = models.iter().map(|m| m.root.h_blocks).min().unwrap_or(1);
    PyramidOptions {
        min_blocks: [w, h],
        ..opts.pyramid
    }
}

/// One hard-negative round over the training images for every component, then retraining.
fn mine_round(
    train: &[&LabelledImage],
    states: &mut [CategoryState],
    opts: &TrainOptions,
    round: usize,
    progress: &dyn Progress,
) -> Result<()> {
    let models: Vec<CategoryModel> = states.iter().map(|s| model_of(s, opts)).collect();
    let popts = pyramid_for(&models, opts);
    let t0 = Instant::now();
    progress.start(train.len() as u64, &format!("mining round {}", round + 1));
    // Per image, per category: (score, key, descriptor) of the hardest new negatives.
    type Found = Vec<Vec<(f64, (usize, usize, usize, usize), Vec<f32>)>>;
    let found: Vec<Found> = train
        .par_iter()
        .enumerate()
        .map(|(i, img)| {
            let pyr = HogPyramid::build(&img.image, &opts.hog, &popts);
            let out = models
                .iter()
                .map(|m| {
                    let mut c = m.candidates(&pyr, opts.mining_threshold);
                    c.retain(|c| {
                        img.objects
                            .iter()
                            .filter(|o| o.category == m.name)
                            .all(|o| box_iou(c.object_box, o.bbox) < opts.crops.max_negative_iou)
                    });
                    c.sort_by(|a, b| b.raw_score.total_cmp(&a.raw_score));
                    c.truncate(opts.hard_negatives_per_image);
                    c.iter()
                        .map(|c| {
                            let mut row = Vec::new();
                            pyr.levels[c.level]
                                .map
                                .window(c.bx, c.by, m.root.w_blocks, m.root.h_blocks, &mut row);
                            (c.raw_score, (i, c.level, c.bx, c.by), row)
                        })
                        .collect()
                })
                .collect();
            progress.advance(1);
            out
        })
        .collect();
    progress.finish();
    let share = t0.elapsed().as_secs_f64() / states.len().max(1) as f64;
    for (k, st) in states.iter_mut().enumerate() {
        let t1 = Instant::now();
        for per_image in &found {
            for (score, key, row) in &per_image[k] {
                if st.seen.insert(*key) {
                    st.hard.push((*score, row.clone()));
                }
            }
        }
        st.hard.sort_by(|a, b| b.0.total_cmp(&a.0));
        st.hard.truncate(opts.max_hard_negatives);
        let mut rows = st.train.clone();
        for (_, row) in &st.hard {
            rows.push(row, -1);
        }
        let dims = rows.x.len() / rows.y.len();
        st.svm = LinearSvm::train(&rows.x, dims, &rows.y, &svm_options(opts, st.c, &rows))?;
        st.seconds += share + t1.elapsed().as_secs_f64();
    }
    Ok(())
}

/// Platt sigmoids from the validation images: per category (sigmoid, detections, true ones,
/// seconds).
fn calibrate(
    val: &[&LabelledImage],
    models: &[CategoryModel],
    opts: &TrainOptions,
    progress: &dyn Progress,
) -> Vec<(PlattScaling, usize, usize, f64)> {
    let popts = pyramid_for(models, opts);
    let t0 = Instant::now();
    progress.start(val.len() as u64, "calibration");
    let per_image: Vec<Vec<Vec<(f64, bool)>>> = val
        .par_iter()
        .map(|img| {
            let pyr = HogPyramid::build(&img.image, &opts.hog, &popts);
            let out = models
                .iter()
                .map(|m| {
                    let mut dets = nms(m.detect(&pyr, &opts.detect), opts.detect.nms_iou);
                    dets.truncate(opts.detect.max_detections);
                    let (hit, _) = match_detections(&dets, &img.objects, &m.name, opts.calibration_iou);
                    dets.iter().zip(hit).map(|(d, h)| (d.raw_score, h)).collect()
                })
                .collect();
            progress.advance(1);
            out
        })
        .collect();
    progress.finish();
    let secs = t0.elapsed().as_secs_f64() / models.len().max(1) as f64;
    (0..models.len())
        .map(|k| {
            let pairs: Vec<(f64, bool)> = per_image.iter().flat_map(|p| p[k].iter().copied()).collect();
            let scores: Vec<f64> = pairs.iter().map(|p| p.0).collect();
            let labels: Vec<bool> = pairs.iter().map(|p| p.1).collect();
            let n_true = labels.iter().filter(|&&l| l).count();
            let n = labels.len();
            let base_rate = PlattScaling {
                a: -1.0,
                b: ((n - n_true + 1) as f64 / (n_true + 1) as f64).ln(),
            };
            let platt = if n_true > 0 && n_true < n {
                let fitted = PlattScaling::fit(&scores, &labels);
                // A sigmoid that does not rise with the score would undo the ranking.
                if fitted.a < 0.0 { fitted } else { base_rate }
            } else {
                base_rate
            };
            (platt, n, n_true, secs)
        })
        .collect()
}

#[cfg(test)]
#[path = "train_tests.rs"]
mod tests;
