//! Bounding-box regression (R. Girshick, J. Donahue, T. Darrell and J. Malik, CVPR 2014,
//! appendix C; Felzenszwalb et al., PAMI 2010, section 6.1 predict boxes from part positions
//! the same way): a window's fixed-aspect object box `p` is moved towards the object `g` by a
//! ridge regression from the window's HOG descriptor to the deltas
//!
//! `t = ((gx - px) / pw, (gy - py) / ph, ln(gw / pw), ln(gh / ph))` (box centres `x, y`),
//!
//! so that a component whose window has one aspect still reports each object's own width and
//! height and a better-centred box (the detector's windows sit on a grid of 8-px cells and
//! pyramid steps of 2^(1/5)).
//!
//! **Training pairs** ([`regression_samples`]): for every positive object, windows jittered
//! about it (centre shifts and scale changes drawn uniformly, `±max_shift` of the object's
//! size and `±max_log_scale` in log size), framed as the detector frames objects
//! ([`object_window`]); a window whose claimed box has IoU `>= min_iou` with the object
//! (Girshick et al.'s 0.6) gives a pair (descriptor, `t`). Descriptors come from
//! [`window_descriptor`], the same layout the pyramid gives at detection time.
//! **Regularisation**: the ridge `lambda` is chosen on validation pairs by the mean IoU of the
//! refined boxes with their objects; if no `lambda` beats the unrefined boxes the component
//! keeps none ([`fit_box_regressor`]).

use rayon::prelude::*;

use super::box_regressor::{BoxRegressor, RegressionFacts, box_deltas};
use super::crops::{CropOptions, LabelledImage, box_iou, is_positive_object, object_window, window_object};
use super::window_descriptor::window_descriptor;
use super::window_model::{WindowShape, in_aspect_range};
use crate::error::Result;
use crate::learn::ridge::fit_ridge;
use crate::random::{RandomStream, mix64};
use crate::vision::hog::HogOptions;

/// How regression pairs are drawn and the regressor is chosen.
#[derive(Clone, Debug, PartialEq)]
pub struct RegressionOptions {
    /// Jittered windows drawn per positive object (flips not included). Default `8`.
    pub jitters_per_object: usize,
    /// Largest centre shift, in object widths / heights. Default `0.15`.
    pub max_shift: f64,
    /// Largest change of `ln` width and height. Default `0.2`.
    pub max_log_scale: f64,
    /// Fewest IoU of a window's box with its object for a pair. Default `0.6`.
    pub min_iou: f64,
    /// The ridge `lambda` values tried. Default `[1, 10, 100]`.
    pub lambdas: Vec<f64>,
    /// Training pairs kept (evenly spaced when there are more; the dual solve is cubic in
    /// them). Default `1200`.
    pub max_samples: usize,
}

impl Default for RegressionOptions {
    fn default() -> Self {
        Self {
            jitters_per_object: 8,
            max_shift: 0.15,
            max_log_scale: 0.2,
            min_iou: 0.6,
            lambdas: vec![1.0, 10.0, 100.0],
            max_samples: 1200,
        }
    }
}

/// Regression pairs of one component.
#[derive(Clone, Debug, Default)]
pub struct RegressionSamples {
    /// Descriptors, row-major.
    pub features: Vec<f32>,
    /// Per pair, the window's claimed box `p`.
    pub proposals: Vec<[f64; 4]>,
    /// Per pair, the object `g`.
    pub objects: Vec<[f64; 4]>,
}

/// The jittered-window pairs (module doc) of the positives of `category` with an aspect in
/// `range` in `images`, for a window of `shape` with `context_fraction` margins; deterministic
/// from `seed` for any thread count.
#[allow(clippy::too_many_arguments)]
pub fn regression_samples(
    images: &[&LabelledImage],
    category: &str,
    range: [Option<f64>; 2],
    shape: WindowShape,
    crops: &CropOptions,
    hog: &HogOptions,
    opts: &RegressionOptions,
    seed: u64,
) -> RegressionSamples {
    let window_px = shape.window_px(hog.cell_px);
    type Pair = (Vec<f32>, [f64; 4], [f64; 4]);
    let per_image: Vec<Vec<Pair>> = images
        .par_iter()
        .enumerate()
        .map(|(i, img)| {
            let mut rng = RandomStream::seeded(mix64(seed ^ mix64(0xb0c5 ^ i as u64)));
            let mut out = Vec::new();
            for o in img.objects.iter().filter(|o| o.category == category) {
                if !is_positive_object(o, crops) || !in_aspect_range(o.bbox[2] / o.bbox[3], range) {
                    continue;
                }
                let g = o.bbox;
                for _ in 0..opts.jitters_per_object {
                    let mut u = || 2.0 * rng.next_f64() - 1.0;
                    let (sw, sh) = ((u() * opts.max_log_scale).exp(), (u() * opts.max_log_scale).exp());
                    let (w, h) = (g[2] * sw, g[3] * sh);
                    let cx = g[0] + 0.5 * g[2] + u() * opts.max_shift * g[2];
                    let cy = g[1] + 0.5 * g[3] + u() * opts.max_shift * g[3];
                    let window = object_window([cx - 0.5 * w, cy - 0.5 * h, w, h], window_px, crops.context_fraction);
                    let p = window_object(window, window_px, crops.context_fraction);
                    if box_iou(p, g) < opts.min_iou {
                        continue;
                    }
                    if let Some(row) = window_descriptor(&img.image, window, false, shape, hog) {
                        out.push((row, p, g));
                    }
                }
            }
            out
        })
        .collect();
    let mut s = RegressionSamples::default();
    for (row, p, g) in per_image.into_iter().flatten() {
        s.features.extend_from_slice(&row);
        s.proposals.push(p);
        s.objects.push(g);
    }
    s
}

fn mean_iou(s: &RegressionSamples, dims: usize, reg: Option<&BoxRegressor>) -> f64 {
    let n = s.proposals.len();
    if n == 0 {
        return 0.0;
    }
    // Gathered in order, then summed in order: the same total for any thread count.
    let ious: Vec<f64> = (0..n)
        .into_par_iter()
        .map(|i| {
            let p = s.proposals[i];
            let b = match reg {
                Some(r) => r.refine(&s.features[i * dims..(i + 1) * dims], p),
                None => p,
            };
            box_iou(b, s.objects[i])
        })
        .collect();
    ious.iter().sum::<f64>() / n as f64
}

/// Fits a regressor on `train` for every `opts.lambdas` and keeps the one with the best mean
/// validation IoU, if it beats the unrefined boxes; `dims` is the descriptor length. With no
/// training or validation pair there is no regressor.
pub fn fit_box_regressor(
    train: &RegressionSamples,
    val: &RegressionSamples,
    dims: usize,
    opts: &RegressionOptions,
) -> Result<(Option<BoxRegressor>, RegressionFacts)> {
    let n = train.proposals.len();
    let before = mean_iou(val, dims, None);
    let mut facts = RegressionFacts {
        train_pairs: n.min(opts.max_samples),
        val_pairs: val.proposals.len(),
        lambda: None,
        val_iou_before: before,
        val_iou_after: before,
    };
    if n == 0 || val.proposals.is_empty() || dims == 0 {
        facts.train_pairs = 0;
        return Ok((None, facts));
    }
    // Evenly spaced pairs when there are too many.
    let keep: Vec<usize> = if n > opts.max_samples {
        (0..opts.max_samples).map(|k| k * n / opts.max_samples).collect()
    } else {
        (0..n).collect()
    };
    let mut x = Vec::with_capacity(keep.len() * dims);
    let mut y = Vec::with_capacity(keep.len() * 4);
    for &i in &keep {
        x.extend_from_slice(&train.features[i * dims..(i + 1) * dims]);
        y.extend_from_slice(&box_deltas(train.proposals[i], train.objects[i]));
    }
    let mut best: Option<BoxRegressor> = None;
    for &lambda in &opts.lambdas {
        let reg = BoxRegressor {
            ridge: fit_ridge(&x, dims, &y, 4, lambda)?,
        };
        let iou = mean_iou(val, dims, Some(&reg));
        if iou > facts.val_iou_after {
            facts.val_iou_after = iou;
            facts.lambda = Some(lambda);
            best = Some(reg);
        }
    }
    Ok((best, facts))
}

#[cfg(test)]
#[path = "box_regression_tests.rs"]
mod tests;
