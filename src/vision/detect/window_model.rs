//! The root-filter window model of a Dalal-Triggs detector (N. Dalal and B. Triggs, CVPR
//! 2005): per category one linear filter over a window of HOG blocks, a bias, the window's
//! size and context margin, and a Platt sigmoid (J. Platt, 1999) that turns the SVM's raw
//! score into a probability, so that scores of different categories are comparable.
//!
//! **Window size.** A category's window is `w_cells x h_cells` cells (`cell_px` pixels each)
//! whose aspect `w / h` is the median aspect of the training positives' visible boxes and
//! whose area is about [`WindowShape::area_cells`] cells ([`window_shape`]); the filter has
//! `(w_cells - 1) x (h_cells - 1)` blocks. The object fills `1 - 2 context_fraction` of the
//! window along its tighter axis (the crops' [`object_window`](super::crops::object_window)),
//! so the window's object is `(1 - 2 context_fraction) h_cells cell_px` pixels tall at the
//! pyramid level it is found at.

use rayon::prelude::*;
use serde::Serialize;

use super::box_regressor::{BoxRegressor, RegressionFacts};
use super::crops::window_object;
use super::filter::{LinearFilter, correlate};
use super::pyramid::{HogPyramid, PyramidOptions};
use crate::learn::platt::PlattScaling;
use crate::vision::hog::HogOptions;

/// A window size chosen from the data: cells along x and y.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct WindowShape {
    /// Cells along x.
    pub w_cells: usize,
    /// Cells along y.
    pub h_cells: usize,
}

impl WindowShape {
    /// The filter's size in blocks, `[w_cells - block_cells + 1, h_cells - block_cells + 1]`.
    pub fn blocks(&self, block_cells: usize) -> [usize; 2] {
        [
            (self.w_cells + 1).saturating_sub(block_cells),
            (self.h_cells + 1).saturating_sub(block_cells),
        ]
    }

    /// The window in pixels, `[w_cells cell_px, h_cells cell_px]`.
    pub fn window_px(&self, cell_px: usize) -> [usize; 2] {
        [self.w_cells * cell_px, self.h_cells * cell_px]
    }

    /// The area in cells.
    pub fn area_cells(&self) -> usize {
        self.w_cells * self.h_cells
    }
}

/// The window of about `area_cells` cells with aspect `aspect` (w / h): `w = round(sqrt(A
/// aspect))`, `h = round(sqrt(A / aspect))`, each at least `min_cells` (3: a 2x2-block filter
/// at least). A non-finite or non-positive aspect counts as 1.
pub fn window_shape(aspect: f64, area_cells: usize, min_cells: usize) -> WindowShape {
    let aspect = if aspect.is_finite() && aspect > 0.0 {
        aspect
    } else {
        1.0
    };
    let a = area_cells as f64;
    let min_cells = min_cells.max(1);
    WindowShape {
        w_cells: ((a * aspect).sqrt().round() as usize).max(min_cells),
        h_cells: ((a / aspect).sqrt().round() as usize).max(min_cells),
    }
}

/// The median of `values` (the mean of the middle two for an even count; `None` when empty).
/// Non-finite values are ignored.
pub fn median(values: &[f64]) -> Option<f64> {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    Some(if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    })
}

/// The `k - 1` aspect thresholds that split `aspects` (w / h) into `k` groups of about equal
/// count (Felzenszwalb et al. 2010, section 5.1: components initialised by sorting the
/// positives' boxes by aspect and splitting them into equal groups), `k = components`
/// limited so that every group has at least `min_per_component` values (at least one group).
/// A threshold lies midway between the neighbouring sorted values; ties that would leave a
/// group empty merge it with its neighbour. Non-finite values are ignored.
pub fn aspect_thresholds(aspects: &[f64], components: usize, min_per_component: usize) -> Vec<f64> {
    let mut v: Vec<f64> = aspects.iter().copied().filter(|x| x.is_finite()).collect();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    let k = components.min(n / min_per_component.max(1)).max(1);
    let mut out: Vec<f64> = Vec::with_capacity(k - 1);
    for j in 1..k {
        let i = j * n / k;
        let t = 0.5 * (v[i - 1] + v[i]);
        if v[i - 1] < v[i] && out.last().is_none_or(|&last| t > last) {
            out.push(t);
        }
    }
    out
}

/// The aspect range `[lo, hi)` of component `j` of the groups `thresholds` separate (`None`
/// for an open end).
pub fn component_range(thresholds: &[f64], j: usize) -> [Option<f64>; 2] {
    [j.checked_sub(1).map(|i| thresholds[i]), thresholds.get(j).copied()]
}

/// True when `aspect` lies in `range` (`[lo, hi)`, open ends unbounded).
pub fn in_aspect_range(aspect: f64, range: [Option<f64>; 2]) -> bool {
    range[0].is_none_or(|lo| aspect >= lo) && range[1].is_none_or(|hi| aspect < hi)
}

/// What training found for one category (written in the model's metadata and the CLI's
/// summary).
#[derive(Clone, Debug, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct TrainingFacts {
    /// Training positives (crops, flips included).
    pub positives: usize,
    /// Random negatives of the first round.
    pub random_negatives: usize,
    /// Hard negatives in the cache after the last mining round.
    pub hard_negatives: usize,
    /// Median aspect (w / h) of the positives' visible boxes.
    pub median_aspect: f64,
    /// The range of visible-box aspects (w / h) this component was trained on, `[lo, hi)`;
    /// `None` for an open end (both `None` for a category with one component).
    #[serde(default)]
    pub aspect_range: [Option<f64>; 2],
    /// The SVM's `C` chosen on the validation crops.
    pub c: f64,
    /// `(C, validation window accuracy)` of every `C` tried.
    pub c_scores: Vec<(f64, f64)>,
    /// Window accuracy of the final model on the validation crops (positives and random
    /// negatives).
    pub validation_accuracy: f64,
    /// Validation detections the Platt sigmoid was fitted on, and how many were true.
    pub calibration_detections: usize,
    /// True positives among them (IoU >= 0.5 with an object of the category).
    pub calibration_true: usize,
    /// The box regressor's pairs, `lambda` and validation IoU before and after.
    #[serde(default)]
    pub box_regression: RegressionFacts,
    /// Seconds spent training this category (all stages).
    pub train_seconds: f64,
}

/// The name a model's tensors and metadata are stored under: the category for component 0,
/// `<category>.component<k>` for component `k >= 1` (so one-component detectors keep the
/// layout they always had).
pub fn model_key(category: &str, component: usize) -> String {
    if component == 0 {
        category.to_string()
    } else {
        format!("{category}.component{component}")
    }
}

/// One root-filter model: one aspect component of a category (P. Felzenszwalb et al., PAMI
/// 2010, section 4.2: a mixture of models, one per range of aspect ratios, each with its own
/// window; a category's components report the same category and share its NMS).
#[derive(Clone, Debug, PartialEq)]
pub struct CategoryModel {
    /// Category (class name).
    pub name: String,
    /// Which of the category's aspect components this is (0 for the first, in increasing
    /// aspect order).
    pub component: usize,
    /// The window in cells.
    pub shape: WindowShape,
    /// Context margin per side as a fraction of the window (the crops' `context_fraction`).
    pub context_fraction: f64,
    /// The root filter (`shape.blocks()` blocks of the map's block length).
    pub root: LinearFilter,
    /// The SVM's bias: raw score = filter . window + bias.
    pub bias: f32,
    /// Raw score to probability.
    pub platt: PlattScaling,
    /// Refines each detection's box from its window's descriptor (`None`: the window's own
    /// fixed-aspect box is reported).
    pub regressor: Option<BoxRegressor>,
    /// How it was trained.
    pub facts: TrainingFacts,
}

/// A scored window before non-maximum suppression: where it is in the pyramid, its raw score
/// and the object box it claims (COCO, clipped to the image).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Candidate {
    /// Pyramid level.
    pub level: usize,
    /// Top-left block x.
    pub bx: usize,
    /// Top-left block y.
    pub by: usize,
    /// Filter . window + bias.
    pub raw_score: f64,
    /// The object box the window claims ([`window_object`](super::crops::window_object)),
    /// COCO `[x, y, w, h]` clipped to the image.
    pub object_box: [f64; 4],
}

/// Clips a COCO box to the image `[0, width] x [0, height]` (an empty box when outside).
pub fn clip_box(b: [f64; 4], width: usize, height: usize) -> [f64; 4] {
    let x0 = b[0].clamp(0.0, width as f64);
    let y0 = b[1].clamp(0.0, height as f64);
    let x1 = (b[0] + b[2]).clamp(0.0, width as f64);
    let y1 = (b[1] + b[3]).clamp(0.0, height as f64);
    [x0, y0, x1 - x0, y1 - y0]
}

impl CategoryModel {
    /// The name this model is stored under ([`model_key`]).
    pub fn key(&self) -> String {
        model_key(&self.name, self.component)
    }

    /// Every window of the pyramid whose raw score is `> min_raw_score`, in level then row
    /// then column order. Levels run in parallel (rayon) and are gathered in order, so the
    /// result is the same for any thread count.
    pub fn candidates(&self, pyr: &HogPyramid, min_raw_score: f64) -> Vec<Candidate> {
        let window_px = self.shape.window_px(pyr.cell_px);
        let per_level: Vec<Vec<Candidate>> = (0..pyr.levels.len())
            .into_par_iter()
            .map(|level| {
                let scores = correlate(&pyr.levels[level].map, &self.root);
                let mut out = Vec::new();
                for by in 0..scores.height {
                    for bx in 0..scores.width {
                        let raw = scores.get(bx, by) as f64 + self.bias as f64;
                        if raw > min_raw_score {
                            let window = pyr.block_to_image_box(level, bx, by, self.root.w_blocks, self.root.h_blocks);
                            let object = window_object(window, window_px, self.context_fraction);
                            out.push(Candidate {
                                level,
                                bx,
                                by,
                                raw_score: raw,
                                object_box: clip_box(object, pyr.image_width, pyr.image_height),
                            });
                        }
                    }
                }
                out
            })
            .collect();
        per_level.into_iter().flatten().collect()
    }
}

/// A trained detector: the HOG and pyramid settings and one model per category.
#[derive(Clone, Debug, PartialEq)]
pub struct DetectorModel {
    /// HOG settings every map is computed with (`window_px` is unused: windows are per
    /// category).
    pub hog: HogOptions,
    /// Pyramid settings (`min_blocks` is set to the smallest filter when detecting).
    pub pyramid: PyramidOptions,
    /// The categories, in the order they were trained (sorted names).
    pub categories: Vec<CategoryModel>,
}

impl DetectorModel {
    /// The smallest filter `[w, h]` in blocks over the categories (`[1, 1]` for none): the
    /// pyramid's `min_blocks`.
    pub fn min_blocks(&self) -> [usize; 2] {
        let w = self.categories.iter().map(|c| c.root.w_blocks).min().unwrap_or(1);
        let h = self.categories.iter().map(|c| c.root.h_blocks).min().unwrap_or(1);
        [w.max(1), h.max(1)]
    }

    /// The pyramid options detection uses: the model's, down to the smallest filter.
    pub fn pyramid_options(&self) -> PyramidOptions {
        PyramidOptions {
            min_blocks: self.min_blocks(),
            ..self.pyramid
        }
    }
}

#[cfg(test)]
#[path = "window_model_tests.rs"]
mod tests;
