//! Linear filters over a HOG block grid and their cross-correlation with a feature map: the
//! inner loop of a sliding-window detector (N. Dalal and B. Triggs, "Histograms of Oriented
//! Gradients for Human Detection", CVPR 2005; P. Felzenszwalb, R. Girshick, D. McAllester and
//! D. Ramanan, "Object Detection with Discriminatively Trained Part-Based Models", PAMI 2010,
//! where the same correlation scores root and part filters).
//!
//! A filter of `w_blocks x h_blocks` blocks of `dims` values (36 for the Dalal-Triggs 2x2-cell
//! block of 9 orientations) is a linear SVM's weight vector over a window descriptor, laid out
//! exactly as [`HogFeatureMap::window`] lays a window out: rows of blocks top to bottom, blocks
//! left to right, each block's `dims` values in the map's order. The score of the window whose
//! top-left block is `(bx, by)` is the dot product of the weights with that window's
//! descriptor (no bias: a model adds its own).
//!
//! A window of `w_blocks x h_blocks` blocks spans `(w_blocks + 1) x (h_blocks + 1)` cells
//! (blocks overlap by one cell), so the 64x128-pixel Dalal-Triggs window is 7x15 blocks.

use rayon::prelude::*;

use crate::vision::hog::HogFeatureMap;

/// A linear filter over a block grid: `h_blocks` rows of `w_blocks` blocks of `dims` weights,
/// in [`HogFeatureMap::window`]'s order (`weights.len() == w_blocks * h_blocks * dims`).
#[derive(Clone, Debug, PartialEq)]
pub struct LinearFilter {
    /// Width in blocks.
    pub w_blocks: usize,
    /// Height in blocks.
    pub h_blocks: usize,
    /// Values per block (the map's `block_dims`, 36 for Dalal-Triggs blocks).
    pub dims: usize,
    /// `h_blocks x w_blocks x dims` weights, row-major.
    pub weights: Vec<f32>,
}

impl LinearFilter {
    /// A filter of zeros.
    pub fn zeros(w_blocks: usize, h_blocks: usize, dims: usize) -> Self {
        Self {
            w_blocks,
            h_blocks,
            dims,
            weights: vec![0.0; w_blocks * h_blocks * dims],
        }
    }

    /// Length of the descriptor the filter scores (`w_blocks * h_blocks * dims`).
    pub fn len(&self) -> usize {
        self.w_blocks * self.h_blocks * self.dims
    }

    /// True for a filter without weights.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The weights of block `(x, y)` of the filter (`dims` values).
    pub fn block(&self, x: usize, y: usize) -> &[f32] {
        let start = (y * self.w_blocks + x) * self.dims;
        &self.weights[start..start + self.dims]
    }

    /// The filter mirrored left-right for a feature map whose blocks are mirrored by
    /// `flip_block` (which maps one block's values to those of its mirror image): the model
    /// of a left-right flipped object. Not needed by the root-only detector, which trains on
    /// flipped crops instead.
    pub fn mirrored(&self, flip_block: impl Fn(&[f32], &mut [f32])) -> Self {
        let mut out = Self::zeros(self.w_blocks, self.h_blocks, self.dims);
        for y in 0..self.h_blocks {
            for x in 0..self.w_blocks {
                let dst = (y * self.w_blocks + (self.w_blocks - 1 - x)) * self.dims;
                flip_block(self.block(x, y), &mut out.weights[dst..dst + self.dims]);
            }
        }
        out
    }
}

/// Scores of a filter at every position where it fits inside a map: `data[y * width + x]` is
/// the score of the window whose top-left block is `(x, y)`. `width = blocks_x - w_blocks + 1`
/// and `height = blocks_y - h_blocks + 1`, both 0 when the filter does not fit.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ScoreMap {
    /// Positions along x (block columns).
    pub width: usize,
    /// Positions along y (block rows).
    pub height: usize,
    /// `height x width` scores, row-major.
    pub data: Vec<f32>,
}

impl ScoreMap {
    /// The score at top-left block `(x, y)`.
    pub fn get(&self, x: usize, y: usize) -> f32 {
        self.data[y * self.width + x]
    }
}

/// Dot product of two equal-length slices, accumulated in eight independent lanes so that the
/// compiler vectorises it (the sum's order is fixed, so results are the same on every run and
/// for any thread count).
#[inline]
pub fn dot(a: &[f32], b: &[f32]) -> f32 {
    debug_assert_eq!(a.len(), b.len());
    let mut acc = [0.0f32; 8];
    let ca = a.chunks_exact(8);
    let cb = b.chunks_exact(8);
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for i in 0..8 {
            acc[i] += x[i] * y[i];
        }
    }
    let mut tail = 0.0f32;
    for (x, y) in ra.iter().zip(rb) {
        tail += x * y;
    }
    ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7])) + tail
}

/// Cross-correlation of `filter` with `map`: the filter's score at every top-left block where
/// it fits (a [`ScoreMap`], empty when it does not fit or `filter.dims != map.block_dims`).
/// Each output is the sum over the filter's rows of one contiguous dot product (a filter row
/// of `w_blocks` blocks is contiguous in the map), parallel over output rows (rayon);
/// deterministic for any thread count.
pub fn correlate(map: &HogFeatureMap, filter: &LinearFilter) -> ScoreMap {
    if filter.dims != map.block_dims
        || filter.w_blocks == 0
        || filter.h_blocks == 0
        || filter.w_blocks > map.blocks_x
        || filter.h_blocks > map.blocks_y
    {
        return ScoreMap::default();
    }
    let width = map.blocks_x - filter.w_blocks + 1;
    let height = map.blocks_y - filter.h_blocks + 1;
    let row_len = filter.w_blocks * filter.dims;
    let map_row = map.blocks_x * map.block_dims;
    let mut data = vec![0.0f32; width * height];
    data.par_chunks_mut(width).enumerate().for_each(|(y, out)| {
        for (fy, weights) in filter.weights.chunks_exact(row_len).enumerate() {
            let row = &map.data[(y + fy) * map_row..(y + fy + 1) * map_row];
            for (x, o) in out.iter_mut().enumerate() {
                let start = x * map.block_dims;
                *o += dot(&row[start..start + row_len], weights);
            }
        }
    });
    ScoreMap { width, height, data }
}

#[cfg(test)]
#[path = "filter_tests.rs"]
mod tests;
