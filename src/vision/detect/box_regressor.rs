//! The box regressor a trained window model carries (R. Girshick et al., CVPR 2014,
//! appendix C): the deltas between a window's claimed box `p` and its object `g`,
//!
//! `t = ((gx - px) / pw, (gy - py) / ph, ln(gw / pw), ln(gh / ph))` (box centres `x, y`),
//!
//! predicted linearly from the window's HOG descriptor. How it is trained:
//! [`super::box_regression`].

use serde::{Deserialize, Serialize};

use crate::learn::ridge::RidgeRegression;

/// Largest `|dx|`, `|dy|` (in box sizes) and `|ln scale|` a refinement applies: a guard
/// against extrapolation on windows unlike the training pairs.
pub const MAX_DELTA: f64 = 0.5;

/// The deltas `t` (module doc) that move COCO box `p` onto COCO box `g`.
pub fn box_deltas(p: [f64; 4], g: [f64; 4]) -> [f64; 4] {
    let (pcx, pcy) = (p[0] + 0.5 * p[2], p[1] + 0.5 * p[3]);
    let (gcx, gcy) = (g[0] + 0.5 * g[2], g[1] + 0.5 * g[3]);
    [
        (gcx - pcx) / p[2],
        (gcy - pcy) / p[3],
        (g[2] / p[2]).ln(),
        (g[3] / p[3]).ln(),
    ]
}

/// The COCO box that deltas `t` make of `p` (the inverse of [`box_deltas`]); each delta is
/// clamped to `±MAX_DELTA` first.
pub fn apply_deltas(p: [f64; 4], t: [f64; 4]) -> [f64; 4] {
    let t = t.map(|v| {
        if v.is_finite() {
            v.clamp(-MAX_DELTA, MAX_DELTA)
        } else {
            0.0
        }
    });
    let (cx, cy) = (p[0] + 0.5 * p[2] + t[0] * p[2], p[1] + 0.5 * p[3] + t[1] * p[3]);
    let (w, h) = (p[2] * t[2].exp(), p[3] * t[3].exp());
    [cx - 0.5 * w, cy - 0.5 * h, w, h]
}

/// A fitted box regressor: descriptor -> the four deltas.
#[derive(Clone, Debug, PartialEq)]
pub struct BoxRegressor {
    /// The linear map (4 outputs, in [`box_deltas`] order).
    pub ridge: RidgeRegression,
}

impl BoxRegressor {
    /// The refined box of a window whose claimed box is `p` and descriptor `features`.
    pub fn refine(&self, features: &[f32], p: [f64; 4]) -> [f64; 4] {
        let t = self.ridge.predict(features);
        apply_deltas(p, [t[0], t[1], t[2], t[3]])
    }
}

/// What [`fit_box_regressor`](super::box_regression::fit_box_regressor) measured (written in the model's training facts).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RegressionFacts {
    /// Training pairs used.
    pub train_pairs: usize,
    /// Validation pairs.
    pub val_pairs: usize,
    /// The chosen `lambda` (`None`: no regressor beat the unrefined boxes).
    pub lambda: Option<f64>,
    /// Mean IoU of the validation pairs' boxes with their objects, unrefined.
    pub val_iou_before: f64,
    /// The same after refinement with the chosen `lambda` (= before when none was chosen).
    pub val_iou_after: f64,
}
