//! Histograms of oriented gradients (N. Dalal and B. Triggs, "Histograms of Oriented Gradients
//! for Human Detection", CVPR 2005), the features of the window detectors in
//! [`crate::vision::detect`] (course notes, section 7.4).
//!
//! The steps, on an [`RgbImage32`] (values in `[0, 1]`, no gamma step: Dalal & Triggs found
//! square-root compression to change little):
//!
//! 1. **Gradients**: centred `[-1, 0, 1]` differences per colour channel, unnormalised (grey
//!    levels per two pixels), zero on the first and last row (the vertical component) and
//!    column (the horizontal one), as scikit-image's `hog` does; at every pixel the channel of
//!    largest magnitude is kept (the first on a tie).
//! 2. **Cells**: `cell_px` x `cell_px` pixels; only the cells that fit whole are kept (the
//!    right and bottom remainder is dropped, as scikit-image does). Each pixel votes its
//!    gradient magnitude into `orientations` unsigned orientation bins over `[0, 180)` degrees,
//!    orientation `atan2(gy, gx)` with y down (so in image coordinates, as scikit-image's
//!    `atan2(g_row, g_col)`). Histograms are divided by the cell area, `cell_px^2`.
//!    - `interpolate = true` (default; Dalal & Triggs): trilinear voting, linear in
//!      orientation between the two nearest bin centres (bin `i` centred at
//!      `(i + 0.5) * 180 / orientations` degrees, wrapping at 180) and bilinear in space
//!      between the four nearest cell centres (cell `(cx, cy)` centred at pixel
//!      `(cx * cell_px + (cell_px - 1) / 2, ...)`); votes for cells outside the image are lost.
//!      Dalal & Triggs's Gaussian block weighting (sigma = half the block width) is **not**
//!      applied, as in OpenCV's dense use and scikit-image.
//!    - `interpolate = false`: scikit-image's hard binning exactly (`skimage.feature.hog`,
//!      `_hoghistogram.pyx`): pixel `p` goes whole to its own cell and to the bin `i` with
//!      `i * 180 / n <= theta < (i + 1) * 180 / n`, theta = `rad2deg(atan2) % 180` in double
//!      precision, each cell summed in float32 row by row (as skimage's `cell_hog` does), so
//!      that the two agree to float round-off (scripts/hog_check.py).
//! 3. **Blocks**: `block_cells` x `block_cells` cells with a stride of one cell, the block's
//!    cell histograms concatenated in the order (cell row, cell column, orientation) and
//!    normalised by L2-Hys: `v / sqrt(|v|^2 + eps^2)`, clipped at `l2hys_clip`, renormalised
//!    the same way, `eps` = [`L2HYS_EPS`] (scikit-image's `_hog_normalize_block`).
//!
//! Block `(bx, by)` covers cells `bx..bx + block_cells`, `by..by + block_cells`, i.e. pixels
//! `[bx * cell_px, (bx + block_cells) * cell_px)` across. A window of `w_blocks` x `h_blocks`
//! blocks read with [`HogFeatureMap::window`] is in scikit-image's `feature_vector` order,
//! `(n_blocks_row, n_blocks_col, block_row, block_col, orientation)`, that of
//! [`hog_descriptor`] for a crop of the window; the two agree exactly on every block away
//! from the crop's border cells (the crop has no gradient on its outermost pixels and, with
//! interpolation, no votes from the pixels beyond it).

use rayon::prelude::*;

use super::rgb::RgbImage32;
use crate::error::{Error, Result};

/// The `eps` of L2-Hys, `v / sqrt(|v|^2 + eps^2)` (scikit-image's `_hog_normalize_block`).
pub const L2HYS_EPS: f64 = 1e-5;

/// Cells (`cells_x * cells_y`) from which [`HogCells::compute`] splits the image into bands
/// of cell rows over rayon's pool (640 x 480 has 4800); smaller images run on the caller.
const PARALLEL_MIN_CELLS: usize = 1200;

/// The fewest cell rows of a parallel band.
const MIN_BAND_CELL_ROWS: usize = 4;

/// The HOG parameters, Dalal & Triggs's defaults.
#[derive(Clone, Debug, PartialEq)]
pub struct HogOptions {
    /// Cell side, pixels. Default 8.
    pub cell_px: usize,
    /// Block side, cells (blocks move by one cell). Default 2.
    pub block_cells: usize,
    /// Unsigned orientation bins over `[0, 180)` degrees. Default 9.
    pub orientations: usize,
    /// Trilinear voting (Dalal & Triggs) when true (default); scikit-image's hard binning
    /// when false.
    pub interpolate: bool,
    /// L2-Hys clipping level, applied to the L2-normalised block. Default 0.2.
    pub l2hys_clip: f32,
    /// Detection window `[width, height]`, pixels, multiples of `cell_px`. Default `[64, 128]`.
    pub window_px: [usize; 2],
}

impl Default for HogOptions {
    fn default() -> Self {
        Self {
            cell_px: 8,
            block_cells: 2,
            orientations: 9,
            interpolate: true,
            l2hys_clip: 0.2,
            window_px: [64, 128],
        }
    }
}

impl HogOptions {
    /// Checks the options: `cell_px` 1 ... 256, `block_cells` 1 ... 16, `orientations`
    /// 1 ... 180, `l2hys_clip` in `(0, 1]`, and a window of whole cells holding at least one
    /// block. A [`Error::Usage`] names the bad option.
    pub fn validate(&self) -> Result<()> {
        let bad = |m: String| Err(Error::Usage(m));
        if !(1..=256).contains(&self.cell_px) {
            return bad(format!("HOG cell_px {}: expected 1 ... 256", self.cell_px));
        }
        if !(1..=16).contains(&self.block_cells) {
            return bad(format!("HOG block_cells {}: expected 1 ... 16", self.block_cells));
        }
        if !(1..=180).contains(&self.orientations) {
            return bad(format!("HOG orientations {}: expected 1 ... 180", self.orientations));
        }
        if !(self.l2hys_clip > 0.0 && self.l2hys_clip <= 1.0) {
            return bad(format!(
                "HOG l2hys_clip {}: expected a number in (0, 1]",
                self.l2hys_clip
            ));
        }
        let [w, h] = self.window_px;
        let block_px = self.block_cells * self.cell_px;
        if w % self.cell_px != 0 || h % self.cell_px != 0 || w < block_px || h < block_px {
            return bad(format!(
                "HOG window_px {w} x {h}: expected multiples of cell_px {} of at least one block ({block_px} px)",
                self.cell_px
            ));
        }
        Ok(())
    }

    /// Values per block, `block_cells^2 * orientations` (36 by default).
    pub fn block_dims(&self) -> usize {
        self.block_cells * self.block_cells * self.orientations
    }

    /// The window in blocks, `[w_blocks, h_blocks]` (`[7, 15]` for 64 x 128 pixels).
    pub fn window_blocks(&self) -> [usize; 2] {
        let blocks = |px: usize| (px / self.cell_px + 1).saturating_sub(self.block_cells);
        [blocks(self.window_px[0]), blocks(self.window_px[1])]
    }

    /// Length of a window's descriptor (3780 for the defaults: 7 x 15 blocks of 36).
    pub fn window_dims(&self) -> usize {
        let [w, h] = self.window_blocks();
        w * h * self.block_dims()
    }
}

/// The cell histograms of an image (step 2), before block normalisation.
#[derive(Clone, Debug, PartialEq)]
pub struct HogCells {
    /// Whole cells across.
    pub cells_x: usize,
    /// Whole cells down.
    pub cells_y: usize,
    /// Bins per cell.
    pub orientations: usize,
    /// Bin `o` of cell `(cx, cy)` at `data[(cy * cells_x + cx) * orientations + o]`: summed
    /// gradient magnitude (grey levels per two pixels) divided by the cell area.
    pub data: Vec<f32>,
}

impl HogCells {
    /// The cell histograms of `img`. Panics if `opts` fails [`HogOptions::validate`] (a
    /// programming error: validate user input first). An image smaller than a cell has no
    /// cells.
    pub fn compute(img: &RgbImage32, opts: &HogOptions) -> Self {
        if let Err(e) = opts.validate() {
            panic!("HogCells::compute: {e}");
        }
        let c = opts.cell_px;
        let (cells_x, cells_y) = (img.width / c, img.height / c);
        let n = opts.orientations;
        let row_len = cells_x * n;
        let mut data = vec![0.0f32; cells_y * row_len];
        if cells_x == 0 || cells_y == 0 {
            return Self {
                cells_x,
                cells_y,
                orientations: n,
                data,
            };
        }
        let voter = Voter::new(img, opts, cells_x);
        // Bands of cell rows: two per worker (rayon balances them), at least
        // MIN_BAND_CELL_ROWS tall, since each band recomputes the gradients of the half cell
        // beyond either edge. The split does not change a single value: each cell is summed
        // whole in one band, in row order.
        let parallel = cells_x * cells_y >= PARALLEL_MIN_CELLS;
        let band_rows = if parallel {
            cells_y
                .div_ceil(2 * rayon::current_num_threads())
                .max(MIN_BAND_CELL_ROWS)
        } else {
            cells_y
        };
        let band = |(i, out): (usize, &mut [f32])| {
            voter.band(i * band_rows, out.len() / row_len, out);
        };
        if parallel {
            data.par_chunks_mut(band_rows * row_len).enumerate().for_each(band);
        } else {
            data.chunks_mut(band_rows * row_len).enumerate().for_each(band);
        }
        Self {
            cells_x,
            cells_y,
            orientations: n,
            data,
        }
    }

    /// The histogram of cell `(cx, cy)` (panics outside).
    pub fn cell(&self, cx: usize, cy: usize) -> &[f32] {
        let k = (cy * self.cells_x + cx) * self.orientations;
        &self.data[k..k + self.orientations]
    }
}

/// L2-Hys normalised blocks of HOG cells over a whole image: the dense map a sliding-window
/// detector correlates its filters with.
#[derive(Clone, Debug, PartialEq)]
pub struct HogFeatureMap {
    /// Whole cells across.
    pub cells_x: usize,
    /// Whole cells down.
    pub cells_y: usize,
    /// Blocks across, `cells_x - block_cells + 1` (0 when the image is narrower than a block).
    pub blocks_x: usize,
    /// Blocks down.
    pub blocks_y: usize,
    /// Values per block, `block_cells^2 * orientations` (36).
    pub block_dims: usize,
    /// Block `(bx, by)` at `data[(by * blocks_x + bx) * block_dims..][..block_dims]`, in the
    /// order (cell row, cell column, orientation) within the block.
    pub data: Vec<f32>,
}

impl HogFeatureMap {
    /// The HOG blocks of the whole image (see the module documentation). Panics if `opts`
    /// fails [`HogOptions::validate`] (a programming error).
    pub fn compute(img: &RgbImage32, opts: &HogOptions) -> Self {
        Self::from_cells(&HogCells::compute(img, opts), opts)
    }

    /// Normalises the blocks of `cells` (step 3) with `opts.block_cells` and `opts.l2hys_clip`.
    pub fn from_cells(cells: &HogCells, opts: &HogOptions) -> Self {
        let b = opts.block_cells;
        let n = cells.orientations;
        let blocks_x = (cells.cells_x + 1).saturating_sub(b);
        let blocks_y = (cells.cells_y + 1).saturating_sub(b);
        let block_dims = b * b * n;
        // The clip as the decimal it was written as (0.2, not 0.2000000030), as skimage's
        // double-precision `np.minimum(out, 0.2)`.
        let clip: f64 = opts.l2hys_clip.to_string().parse().unwrap_or(opts.l2hys_clip as f64);
        let mut data = vec![0.0f32; blocks_x * blocks_y * block_dims];
        let row = |(by, out): (usize, &mut [f32])| {
            let mut v = vec![0.0f64; block_dims];
            for (bx, dst) in out.chunks_mut(block_dims).enumerate() {
                for cy in 0..b {
                    for cx in 0..b {
                        let src = cells.cell(bx + cx, by + cy);
                        let k = (cy * b + cx) * n;
                        for (d, &s) in v[k..k + n].iter_mut().zip(src) {
                            *d = s as f64;
                        }
                    }
                }
                l2hys(&mut v, clip);
                for (d, &s) in dst.iter_mut().zip(&v) {
                    *d = s as f32;
                }
            }
        };
        if blocks_x * block_dims > 0 {
            if blocks_x * blocks_y >= PARALLEL_MIN_CELLS {
                data.par_chunks_mut(blocks_x * block_dims).enumerate().for_each(row);
            } else {
                data.chunks_mut(blocks_x * block_dims).enumerate().for_each(row);
            }
        }
        Self {
            cells_x: cells.cells_x,
            cells_y: cells.cells_y,
            blocks_x,
            blocks_y,
            block_dims,
            data,
        }
    }

    /// Block `(bx, by)`, `block_dims` values (panics outside the map).
    #[inline]
    pub fn block(&self, bx: usize, by: usize) -> &[f32] {
        assert!(
            bx < self.blocks_x && by < self.blocks_y,
            "HOG block ({bx}, {by}) outside the map"
        );
        let k = (by * self.blocks_x + bx) * self.block_dims;
        &self.data[k..k + self.block_dims]
    }

    /// Whether the window of `w_blocks` x `h_blocks` blocks at block `(bx, by)` lies in the map.
    pub fn contains_window(&self, bx: usize, by: usize, w_blocks: usize, h_blocks: usize) -> bool {
        bx + w_blocks <= self.blocks_x && by + h_blocks <= self.blocks_y
    }

    /// Replaces `out` with the descriptor of the window of `w_blocks` x `h_blocks` blocks whose
    /// top-left block is `(bx, by)`: rows of blocks top to bottom, each row left to right
    /// (scikit-image's `feature_vector` order, `w_blocks * h_blocks * block_dims` values).
    /// Panics if the window leaves the map ([`HogFeatureMap::contains_window`]).
    pub fn window(&self, bx: usize, by: usize, w_blocks: usize, h_blocks: usize, out: &mut Vec<f32>) {
        assert!(
            self.contains_window(bx, by, w_blocks, h_blocks),
            "HOG window {w_blocks} x {h_blocks} at block ({bx}, {by}) outside the {} x {} map",
            self.blocks_x,
            self.blocks_y
        );
        out.clear();
        out.reserve(w_blocks * h_blocks * self.block_dims);
        for y in by..by + h_blocks {
            let k = (y * self.blocks_x + bx) * self.block_dims;
            out.extend_from_slice(&self.data[k..k + w_blocks * self.block_dims]);
        }
    }
}

/// The HOG descriptor of a whole image (a window crop, e.g. 64 x 128 pixels for 3780 values)
/// in scikit-image's `feature_vector` order, `(n_blocks_row, n_blocks_col, block_row,
/// block_col, orientation)`: `skimage.feature.hog(img, orientations, (c, c), (b, b),
/// 'L2-Hys', channel_axis=-1)`. Panics if `opts` fails [`HogOptions::validate`].
pub fn hog_descriptor(img: &RgbImage32, opts: &HogOptions) -> Vec<f32> {
    HogFeatureMap::compute(img, opts).data
}

/// L2-Hys in place: `v / sqrt(|v|^2 + eps^2)`, `min(., clip)`, renormalised.
fn l2hys(v: &mut [f64], clip: f64) {
    let eps2 = L2HYS_EPS * L2HYS_EPS;
    let norm = (v.iter().map(|x| x * x).sum::<f64>() + eps2).sqrt();
    for x in v.iter_mut() {
        *x = (*x / norm).min(clip);
    }
    let norm = (v.iter().map(|x| x * x).sum::<f64>() + eps2).sqrt();
    for x in v.iter_mut() {
        *x /= norm;
    }
}

/// Gradients and votes of one image: everything but the cell histograms themselves.
struct Voter<'a> {
    img: &'a RgbImage32,
    cell_px: usize,
    cells_x: usize,
    n: usize,
    interpolate: bool,
    /// Bin width, degrees (`180 / n` in double, as skimage computes its bin edges).
    bin_deg: f64,
    /// Per image column (interpolated mode): the left cell `cx0` (may be -1) and the weight
    /// of the right one.
    x_cells: Vec<(isize, f32)>,
}

impl<'a> Voter<'a> {
    fn new(img: &'a RgbImage32, opts: &HogOptions, cells_x: usize) -> Self {
        let c = opts.cell_px as f64;
        let x_cells = (0..img.width)
            .map(|x| {
                let p = (x as f64 + 0.5) / c - 0.5;
                let p0 = p.floor();
                (p0 as isize, (p - p0) as f32)
            })
            .collect();
        Self {
            img,
            cell_px: opts.cell_px,
            cells_x,
            n: opts.orientations,
            interpolate: opts.interpolate,
            bin_deg: 180.0 / opts.orientations as f64,
            x_cells,
        }
    }

    /// The selected gradient of every pixel of row `y` into `gx`, `gy` (grey levels per two
    /// pixels, [`select_channel`]); both are resized to the image width.
    fn gradient_row(&self, y: usize, gx: &mut Vec<f32>, gy: &mut Vec<f32>) {
        let (w, h) = (self.img.width, self.img.height);
        gx.clear();
        gx.resize(w, 0.0);
        gy.clear();
        gy.resize(w, 0.0);
        if w == 0 {
            return;
        }
        let mid = self.img.row(y);
        // On the first and last rows the vertical component is zero: differencing the row
        // with itself gives exactly that without a test per pixel.
        let (up, down) = if y > 0 && y + 1 < h {
            (self.img.row(y - 1), self.img.row(y + 1))
        } else {
            (mid, mid)
        };
        let pick = |x: usize, dx: [f32; 3]| {
            let (u, d) = (up[x], down[x]);
            select_channel(dx, [d[0] - u[0], d[1] - u[1], d[2] - u[2]])
        };
        (gx[0], gy[0]) = pick(0, [0.0; 3]);
        if w > 1 {
            (gx[w - 1], gy[w - 1]) = pick(w - 1, [0.0; 3]);
        }
        for x in 1..w.saturating_sub(1) {
            let (l, r) = (mid[x - 1], mid[x + 1]);
            (gx[x], gy[x]) = pick(x, [r[0] - l[0], r[1] - l[1], r[2] - l[2]]);
        }
    }

    /// The histograms of cell rows `r0..r0 + rows` into `out` (`rows * cells_x * n` values).
    fn band(&self, r0: usize, rows: usize, out: &mut [f32]) {
        if self.interpolate {
            self.band_interpolated(r0, rows, out);
        } else {
            self.band_hard(r0, rows, out);
        }
    }

    /// skimage's hard binning: each pixel of a whole cell into its own cell and bin, each
    /// cell summed in float32 in row-major order (skimage's `cell_hog` loop order, so the
    /// float32 sums round identically), then divided by the cell area.
    fn band_hard(&self, r0: usize, rows: usize, out: &mut [f32]) {
        let c = self.cell_px;
        let n = self.n;
        let width_px = self.cells_x * c;
        let (mut gxs, mut gys) = (Vec::new(), Vec::new());
        let (mut mag, mut deg) = (vec![0.0f64; width_px], vec![0.0f32; width_px]);
        for y in r0 * c..(r0 + rows) * c {
            self.gradient_row(y, &mut gxs, &mut gys);
            // Branch-free pass (vectorisable): skimage's double magnitude, the fast angle.
            for (((m, d), &gx), &gy) in mag.iter_mut().zip(deg.iter_mut()).zip(&gxs).zip(&gys) {
                *m = ((gx as f64) * (gx as f64) + (gy as f64) * (gy as f64)).sqrt();
                *d = orientation_deg(gx, gy);
            }
            let hist_row = &mut out[(y / c - r0) * self.cells_x * n..][..self.cells_x * n];
            for x in 0..width_px {
                let m = mag[x];
                if m == 0.0 {
                    continue; // adds 0 to bin 0 in skimage: no change
                }
                let Some(bin) = hard_bin(deg[x], gxs[x], gys[x], self.bin_deg, n) else {
                    continue;
                };
                let slot = &mut hist_row[(x / c) * n + bin];
                *slot = (*slot as f64 + m) as f32;
            }
        }
        let area = (c * c) as f32;
        for v in out.iter_mut() {
            *v /= area;
        }
    }

    /// Dalal & Triggs's trilinear voting into cell rows `r0..r0 + rows`: every pixel row
    /// whose votes reach them (half a cell beyond), votes for other rows discarded.
    fn band_interpolated(&self, r0: usize, rows: usize, out: &mut [f32]) {
        let c = self.cell_px;
        let n = self.n;
        let cx_n = self.cells_x;
        let h = self.img.height;
        // Row accumulator over cells -1 ..= cells_x (padded, so no bounds tests per vote).
        let padded = cx_n + 2;
        let mut acc = vec![0.0f32; padded * n];
        let w = self.img.width;
        let (mut gxs, mut gys) = (Vec::new(), Vec::new());
        let (mut mag, mut pos) = (vec![0.0f32; w], vec![0.0f32; w]);
        // Columns whose right-hand cell exists in the padded accumulator (a prefix: the left
        // cell index never decreases with x); the rest vote only for dropped cells.
        let x_end = self
            .x_cells
            .iter()
            .take_while(|&&(cx0, _)| ((cx0 + 2) as usize) < padded)
            .count();
        let y_lo = (r0 * c).saturating_sub(c);
        let y_hi = ((r0 + rows) * c + c).min(h);
        let inv_bin = (1.0 / self.bin_deg) as f32;
        for y in y_lo..y_hi {
            let p = (y as f64 + 0.5) / c as f64 - 0.5;
            let cy0 = p.floor() as isize;
            let fy = (p - p.floor()) as f32;
            let targets = [(cy0, 1.0 - fy), (cy0 + 1, fy)];
            let in_band = |cy: isize| cy >= r0 as isize && cy < (r0 + rows) as isize;
            if !targets.iter().any(|&(cy, wgt)| in_band(cy) && wgt > 0.0) {
                continue;
            }
            self.gradient_row(y, &mut gxs, &mut gys);
            // Magnitude and orientation position, branch-free (vectorisable). Position between
            // bin centres shifted by one bin to stay positive, so that truncation is the
            // floor: t in [0.5, n + 0.5).
            for (((m, t), &gx), &gy) in mag.iter_mut().zip(pos.iter_mut()).zip(&gxs).zip(&gys) {
                *m = (gx * gx + gy * gy).sqrt();
                *t = orientation_deg(gx, gy) * inv_bin + 0.5;
            }
            acc.fill(0.0);
            for x in 0..x_end {
                let m = mag[x];
                if m == 0.0 {
                    continue;
                }
                let t = pos[x];
                let i = t as usize;
                let fo = t - i as f32;
                let b0 = if i == 0 { n - 1 } else { (i - 1).min(n - 1) };
                let b1 = if i >= n { 0 } else { i };
                let (cx0, fx) = self.x_cells[x];
                // Padded index of cell cx0 (>= -1) is cx0 + 1; k0 + 1 < padded by x_end.
                let k0 = (cx0 + 1) as usize;
                let m0 = m * (1.0 - fx);
                let m1 = m * fx;
                let a0 = &mut acc[k0 * n..];
                a0[b0] += m0 * (1.0 - fo);
                a0[b1] += m0 * fo;
                let a1 = &mut acc[(k0 + 1) * n..];
                a1[b0] += m1 * (1.0 - fo);
                a1[b1] += m1 * fo;
            }
            for (cy, wgt) in targets {
                if !in_band(cy) || wgt == 0.0 {
                    continue;
                }
                let dst = &mut out[(cy as usize - r0) * cx_n * n..][..cx_n * n];
                for (d, &a) in dst.iter_mut().zip(&acc[n..(cx_n + 1) * n]) {
                    *d += wgt * a;
                }
            }
        }
        let area = (c * c) as f32;
        for v in out.iter_mut() {
            *v /= area;
        }
    }
}

/// The gradient of the channel of largest magnitude, the first on a tie, magnitudes compared
/// as numpy's float32 `np.hypot` rounds them (`sqrt(gx^2 + gy^2)` in double, exact squares of
/// float32 components, rounded to float32), so that ties break as skimage's `argmax` does
/// (exact ties are common: `(3, 4)` and `(4, 3)` grey levels in two channels).
#[inline]
fn select_channel(gx: [f32; 3], gy: [f32; 3]) -> (f32, f32) {
    let m = |c: usize| ((gx[c] as f64) * (gx[c] as f64) + (gy[c] as f64) * (gy[c] as f64)).sqrt() as f32;
    let (m0, m1, m2) = (m(0), m(1), m(2));
    let first = m1 > m0;
    let (bx, by, bm) = if first { (gx[1], gy[1], m1) } else { (gx[0], gy[0], m0) };
    if m2 > bm { (gx[2], gy[2]) } else { (bx, by) }
}

/// skimage's orientation bin of gradient `(gx, gy)`: `theta = rad2deg(atan2(gy, gx)) % 180`
/// in double precision, bin `i` where `i * w <= theta < (i + 1) * w`, `w = 180 / n`; `None`
/// when theta rounds to 180 (skimage's loop then counts the pixel in no bin). The fast
/// single-precision angle `approx_deg` ([`orientation_deg`]) decides unless it lies within
/// 0.01 degree of a bin edge (its error is below 1e-3 degree).
#[inline]
fn hard_bin(approx_deg: f32, gx: f32, gy: f32, bin_deg: f64, n: usize) -> Option<usize> {
    let approx = approx_deg as f64;
    let t = approx * (1.0 / bin_deg);
    let b = t as usize; // t >= 0: truncation is the floor
    let margin = 1e-2;
    if b < n && approx - b as f64 * bin_deg > margin && (b + 1) as f64 * bin_deg - approx > margin {
        return Some(b);
    }
    let theta = (gy as f64).atan2(gx as f64).to_degrees().rem_euclid(180.0);
    (0..n).find(|&i| theta >= bin_deg * i as f64 && theta < bin_deg * (i + 1) as f64)
}

/// Unsigned orientation of `(gx, gy)` in degrees, `[0, 180)`, to about 6e-4 degree (1e-5
/// radian: Abramowitz & Stegun's arctangent polynomial 4.4.49; `atan2(gy, gx)` folded by
/// 180 degrees). In the interpolated mode that moves a vote's orientation weights by at most
/// 3e-5 of a 20-degree bin. Written with selects rather than branches (the quadrant of a
/// gradient is unpredictable).
#[inline]
fn orientation_deg(gx: f32, gy: f32) -> f32 {
    // Fold into the upper half plane: (gx, gy) and (-gx, -gy) share an unsigned orientation.
    let flip = gy < 0.0;
    let x = if flip { -gx } else { gx };
    let y = if flip { -gy } else { gy };
    let ax = x.abs();
    let num = ax.min(y);
    let den = ax.max(y);
    // den == 0 only for a zero gradient (callers skip it); guard the division anyway.
    let t = if den > 0.0 { num / den } else { 0.0 }; // [0, 1]
    let t2 = t * t;
    // atan on [0, 1], |error| <= 1e-5 rad (Abramowitz & Stegun 4.4.49).
    let poly = t * (0.999_866 + t2 * (-0.330_299_5 + t2 * (0.180_141 + t2 * (-0.085_133 + t2 * 0.020_835_1))));
    let a = if y > ax {
        std::f32::consts::FRAC_PI_2 - poly
    } else {
        poly
    };
    let a = if x < 0.0 { std::f32::consts::PI - a } else { a };
    let d = a * (180.0 / std::f32::consts::PI);
    if d >= 180.0 { d - 180.0 } else { d }
}

#[cfg(test)]
#[path = "hog_tests.rs"]
mod tests;
