//! A HOG feature pyramid: the image resized by a fixed ratio per level and a
//! [`HogFeatureMap`] computed at each, so that one fixed-size filter finds objects of every
//! size (N. Dalal and B. Triggs, CVPR 2005, section 6.4: scale ratio 1.05; P. Felzenszwalb et
//! al., PAMI 2010, section 3: `lambda` levels per octave, parts at twice the root's resolution).
//!
//! **Levels.** Level `l` is the image resized by `scale_l = s0 * 2^(-l / levels_per_octave)`
//! (level pixels per image pixel), with `s0 = 2` when [`PyramidOptions::upsample`] (one octave
//! above the image, where part filters of a model whose root sits at level `l` are scored at
//! level `l - levels_per_octave`, twice the resolution) and `s0 = 1` otherwise.
//! `levels_per_octave = round(ln 2 / ln scale_step)` (5 for the default step 2^(1/5) ~ 1.149),
//! and the step actually used is `2^(1 / levels_per_octave)`, so that level
//! `l - levels_per_octave` has exactly twice level `l`'s resolution. Levels go down until the
//! map holds fewer blocks than [`PyramidOptions::min_blocks`] (the smallest filter) along
//! either axis; that level is not kept. The level image is `round(W scale) x round(H scale)`
//! pixels, made by [`RgbImage32::resize`] (antialiased bilinear, corners to corners).
//!
//! **Boxes.** Block `(bx, by)` of a map covers level pixels `[c bx, c bx + b c) x [c by, c by +
//! b c)` (`c` = cell size, `b` = block size in cells, 8 and 2 for Dalal-Triggs), so a window of
//! `w x h` blocks at top-left block `(bx, by)` covers `[c bx, c (bx + w + b - 1))` along x. A
//! level pixel's corner coordinate `x_l` maps to the image corner coordinate `x_l W / W_l`
//! (and `y_l H / H_l`), exact for the rounded level size. Boxes are COCO `[x, y, w, h]` with
//! the image's top-left corner at (0, 0).
//!
//! Levels are computed in parallel (rayon); the pyramid is the same for any thread count.

use rayon::prelude::*;

use crate::vision::hog::{HogFeatureMap, HogOptions};
use crate::vision::rgb::RgbImage32;

/// How a [`HogPyramid`] is built.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PyramidOptions {
    /// Resolution ratio between consecutive levels, rounded to `2^(1/n)` for a whole number of
    /// levels per octave `n`. Default `2^(1/5)` ~ 1.149 (inside the 1.05-1.2 of the
    /// literature; Felzenszwalb et al. use 2^(1/10) for training and 2^(1/5) is their fast
    /// setting).
    pub scale_step: f64,
    /// Start one octave above the image (scale 2): parts of a model at twice the root's
    /// resolution, and objects half the root window's size. Default `true`.
    pub upsample: bool,
    /// The smallest filter `[w, h]` in blocks: levels whose map is narrower or shorter are not
    /// computed. Default `[1, 1]`.
    pub min_blocks: [usize; 2],
}

impl Default for PyramidOptions {
    fn default() -> Self {
        Self {
            scale_step: 2f64.powf(0.2),
            upsample: true,
            min_blocks: [1, 1],
        }
    }
}

impl PyramidOptions {
    /// Whole number of levels per octave for [`scale_step`](Self::scale_step) (at least 1).
    pub fn levels_per_octave(&self) -> usize {
        if self.scale_step <= 1.0 || !self.scale_step.is_finite() {
            return 1;
        }
        ((2f64.ln() / self.scale_step.ln()).round() as usize).max(1)
    }
}

/// One level: the map of the image resized by `scale`.
#[derive(Clone, Debug)]
pub struct HogLevel {
    /// Nominal level pixels per image pixel (`s0 2^(-l / levels_per_octave)`).
    pub scale: f64,
    /// Width of the level image in pixels (`round(W scale)`).
    pub width: usize,
    /// Height of the level image in pixels (`round(H scale)`).
    pub height: usize,
    /// The level's HOG blocks.
    pub map: HogFeatureMap,
}

/// HOG maps of an image at geometrically spaced scales, largest first.
#[derive(Clone, Debug)]
pub struct HogPyramid {
    /// Levels, largest scale first.
    pub levels: Vec<HogLevel>,
    /// Levels per octave: level `l - levels_per_octave` has twice level `l`'s resolution.
    pub levels_per_octave: usize,
    /// Whether level 0 is the image upsampled twice (then level `levels_per_octave` is the
    /// image at its own resolution).
    pub upsampled: bool,
    /// Source image width in pixels.
    pub image_width: usize,
    /// Source image height in pixels.
    pub image_height: usize,
    /// HOG cell size in pixels.
    pub cell_px: usize,
    /// HOG block size in cells.
    pub block_cells: usize,
}

/// Blocks along one axis of a map of `px` pixels (cells of `cell_px`, blocks of
/// `block_cells` cells at a stride of one cell).
fn blocks_for(px: usize, hog: &HogOptions) -> usize {
    let cells = px / hog.cell_px.max(1);
    (cells + 1).saturating_sub(hog.block_cells.max(1))
}

impl HogPyramid {
    /// The pyramid of `img`: levels from the largest scale down by the options' step until
    /// the map is smaller than [`PyramidOptions::min_blocks`] (see the module doc).
    pub fn build(img: &RgbImage32, hog: &HogOptions, opts: &PyramidOptions) -> Self {
        let lpo = opts.levels_per_octave();
        let s0 = if opts.upsample { 2.0 } else { 1.0 };
        let min_w = opts.min_blocks[0].max(1);
        let min_h = opts.min_blocks[1].max(1);
        let mut plan = Vec::new();
        for l in 0.. {
            let scale = s0 * 2f64.powf(-(l as f64) / lpo as f64);
            let w = (img.width as f64 * scale).round() as usize;
            let h = (img.height as f64 * scale).round() as usize;
            if w == 0 || h == 0 || blocks_for(w, hog) < min_w || blocks_for(h, hog) < min_h {
                break;
            }
            plan.push((scale, w, h));
        }
        let levels = plan
            .into_par_iter()
            .map(|(scale, width, height)| {
                let map = if width == img.width && height == img.height {
                    HogFeatureMap::compute(img, hog)
                } else {
                    HogFeatureMap::compute(&img.resize(width, height), hog)
                };
                HogLevel {
                    scale,
                    width,
                    height,
                    map,
                }
            })
            .collect();
        Self {
            levels,
            levels_per_octave: lpo,
            upsampled: opts.upsample,
            image_width: img.width,
            image_height: img.height,
            cell_px: hog.cell_px,
            block_cells: hog.block_cells,
        }
    }

    /// The first level at or below the image's own resolution (`levels_per_octave` when
    /// upsampled, else 0): where a part-based model's roots start.
    pub fn first_native_level(&self) -> usize {
        if self.upsampled { self.levels_per_octave } else { 0 }
    }

    /// The COCO `[x, y, w, h]` image box (corner origin) covered by the window of
    /// `w_blocks x h_blocks` blocks whose top-left block is `(bx, by)` at `level`. Panics on a
    /// level index out of range (a programming error, not user input).
    pub fn block_to_image_box(&self, level: usize, bx: usize, by: usize, w_blocks: usize, h_blocks: usize) -> [f64; 4] {
        let lv = &self.levels[level];
        let c = self.cell_px as f64;
        let extra = self.block_cells.saturating_sub(1);
        let sx = self.image_width as f64 / lv.width as f64;
        let sy = self.image_height as f64 / lv.height as f64;
        [
            bx as f64 * c * sx,
            by as f64 * c * sy,
            (w_blocks + extra) as f64 * c * sx,
            (h_blocks + extra) as f64 * c * sy,
        ]
    }

    /// Image pixels per level pixel along x and y at `level` (`W / W_l`, `H / H_l`).
    pub fn level_to_image(&self, level: usize) -> [f64; 2] {
        let lv = &self.levels[level];
        [
            self.image_width as f64 / lv.width as f64,
            self.image_height as f64 / lv.height as f64,
        ]
    }
}

#[cfg(test)]
#[path = "pyramid_tests.rs"]
mod tests;
