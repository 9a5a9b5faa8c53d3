//! Median filter over a `(2r + 1) x (2r + 1)` square window (course notes, definition 3.1: the
//! median of the window, excellent against salt-and-pepper noise and edge preserving).
//!
//! Three paths, chosen by [`MedianMethod`]:
//! - **Min/max networks** for `r = 1` and `r = 2`: for 3x3, columns sorted once and shared by
//!   the three windows over them, then `med3(max of lows, med3 of middles, min of highs)` (the
//!   identity behind A. Paeth's median-of-9, Graphics Gems, 1990); for 5x5, N. Devillard's
//!   99-comparator median-of-25 network. Both run many pixels at a time as vectorised min/max
//!   and are checked on every 0/1 input in the tests (the 0-1 principle). Exact for any f32:
//!   min and max return one of their inputs, so the result is always one of the window's values
//!   (with NaN in the window, an unspecified one of them).
//! - **Selection** (`select_nth_unstable` with `f32::total_cmp`) for larger windows when
//!   [`MedianMethod::Sort`] is asked for: exact for any f32, `O(r^2)` per pixel, a reference.
//! - **Constant-time histograms** (S. Perreault and P. Hébert, "Median Filtering in Constant
//!   Time", IEEE TIP 16(9), 2007) for `r >= 3`: per-column histograms slid down the image, a
//!   window histogram slid along each row, both two-level (16 coarse buckets of 16 levels, 64 of
//!   64 above 256 bins; a bucket's fine counts are brought up to date only when the median falls
//!   in it, as in OpenCV's `medianBlur_8u_O1`). Values are first quantised to `bins` levels,
//!   `q = round(clamp(v, 0, 1) * (bins - 1))`, and the output is `q_median / (bins - 1)`. As
//!   quantisation is monotone, that is the quantised true median: **exact (bit for bit) for
//!   8-bit sources** (`v = k / 255`) with the default 256 bins, and within
//!   `0.5 / (bins - 1)` of the true median for any values in `[0, 1]`. Values outside `[0, 1]`
//!   are clamped first and NaN reads as 0 on this path.
//!
//! **Borders.** The window reads outside the image through a [`Border`] mode, reflect-101 by
//! default (camsim's default everywhere). OpenCV's `medianBlur` replicates the edge pixel
//! instead: pass [`Border::Replicate`] to match it.

use rayon::prelude::*;

use super::gray::{Border, GrayImage};

/// Which median implementation [`median_filter`] runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum MedianMethod {
    /// Sorting networks for `r <= 2`, the quantised constant-time histogram for `r >= 3`.
    #[default]
    Auto,
    /// Exact for any f32 at every radius: networks for `r <= 2`, per-pixel selection above
    /// (`O(r^2)` per pixel; slow for large windows, a reference).
    Sort,
    /// The quantised constant-time histogram at every radius (`r >= 1`).
    Histogram,
}

/// Parameters of [`median_filter`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MedianOptions {
    /// Window radius `r`, pixels: the window is `(2r + 1)^2` pixels. Default 1 (3x3, OpenCV
    /// `medianBlur(ksize = 3)`). 0 returns a copy; radii above 32767 are clamped to it.
    pub radius_px: usize,
    /// What the window reads outside the image. Default [`Border::Reflect101`]; OpenCV's
    /// `medianBlur` is [`Border::Replicate`].
    pub border: Border,
    /// Grey levels of the histogram path, clamped to `[2, 4096]`. Default 256: exact for 8-bit
    /// sources; otherwise the result is within `0.5 / (bins - 1)` of the true median.
    pub bins: usize,
    /// Which implementation to run. Default [`MedianMethod::Auto`].
    pub method: MedianMethod,
}

impl Default for MedianOptions {
    fn default() -> Self {
        Self {
            radius_px: 1,
            border: Border::Reflect101,
            bins: 256,
            method: MedianMethod::Auto,
        }
    }
}

/// The median of the `(2r + 1)^2` window around every pixel, grey levels (same size as
/// `image`; an empty image gives an empty image). See the module documentation for the paths
/// and their exactness.
pub fn median_filter(image: &GrayImage, options: &MedianOptions) -> GrayImage {
    let r = options.radius_px.min(32767);
    if image.data.is_empty() || r == 0 {
        return image.clone();
    }
    let use_histogram = match options.method {
        MedianMethod::Auto => r >= 3,
        MedianMethod::Sort => false,
        MedianMethod::Histogram => true,
    };
    if use_histogram {
        let bins = options.bins.clamp(2, 4096);
        let scale = (bins - 1) as f32;
        let quantise = |v: f32| (v.clamp(0.0, 1.0) * scale).round() as u16;
        let constant = match options.border {
            Border::Constant(c) => quantise(c),
            _ => 0,
        };
        let padded = Padded::new(image, r, options.border, quantise, constant);
        median_histogram(&padded, image.width, image.height, r, bins)
    } else {
        let constant = match options.border {
            Border::Constant(c) => c,
            _ => 0.0,
        };
        let padded = Padded::new(image, r, options.border, |v| v, constant);
        median_sorted(&padded, image.width, image.height, r)
    }
}

/// The image padded by `r` columns on both sides through the border mode, and a map from padded
/// row `j` (image row `j - r`) to a stored row, so any window row is a plain slice.
struct Padded<T> {
    stride: usize,
    data: Vec<T>,
    /// Stored row of padded row `j`, `None` for a constant row.
    rows: Vec<Option<usize>>,
    constant_row: Vec<T>,
}

impl<T: Copy + Send + Sync + Default> Padded<T> {
    fn new(image: &GrayImage, r: usize, border: Border, convert: impl Fn(f32) -> T + Sync, constant: T) -> Self {
        let (w, h) = (image.width, image.height);
        let stride = w + 2 * r;
        let columns: Vec<Option<usize>> = (0..stride).map(|i| border.index(i as isize - r as isize, w)).collect();
        let mut data = vec![T::default(); stride * h];
        data.par_chunks_mut(stride).enumerate().for_each(|(y, out)| {
            let src = image.row(y);
            for (o, &v) in out[r..r + w].iter_mut().zip(src) {
                *o = convert(v);
            }
            for i in (0..r).chain(r + w..stride) {
                out[i] = columns[i].map_or(constant, |c| convert(src[c]));
            }
        });
        let rows = (0..h + 2 * r)
            .map(|j| border.index(j as isize - r as isize, h))
            .collect();
        Self {
            stride,
            data,
            rows,
            constant_row: vec![constant; stride],
        }
    }

    /// Padded row `j` (image row `j - r`), `stride` values.
    #[inline]
    fn row(&self, j: usize) -> &[T] {
        match self.rows[j] {
            Some(y) => &self.data[y * self.stride..(y + 1) * self.stride],
            None => &self.constant_row,
        }
    }
}

/// Devillard's median-of-25 network (N. Devillard, "Fast median search: an ANSI C
/// implementation", 1998). The median ends in slot 12.
#[rustfmt::skip]
const MEDIAN25: [(u8, u8); 99] = [
    (0, 1), (3, 4), (2, 4), (2, 3), (6, 7), (5, 7), (5, 6), (9, 10), (8, 10), (8, 9), (12, 13),
    (11, 13), (11, 12), (15, 16), (14, 16), (14, 15), (18, 19), (17, 19), (17, 18), (21, 22),
    (20, 22), (20, 21), (23, 24), (2, 5), (3, 6), (0, 6), (0, 3), (4, 7), (1, 7), (1, 4), (11, 14),
    (8, 14), (8, 11), (12, 15), (9, 15), (9, 12), (13, 16), (10, 16), (10, 13), (20, 23), (17, 23),
    (17, 20), (21, 24), (18, 24), (18, 21), (19, 22), (8, 17), (9, 18), (0, 18), (0, 9), (10, 19),
    (1, 19), (1, 10), (11, 20), (2, 20), (2, 11), (12, 21), (3, 21), (3, 12), (13, 22), (4, 22),
    (4, 13), (14, 23), (5, 23), (5, 14), (15, 24), (6, 24), (6, 15), (7, 16), (7, 19), (13, 21),
    (15, 23), (7, 13), (7, 15), (1, 9), (3, 11), (5, 17), (11, 17), (9, 17), (4, 10), (6, 12),
    (7, 14), (4, 6), (4, 7), (12, 14), (10, 14), (6, 7), (10, 12), (6, 10), (6, 17), (12, 17),
    (7, 17), (7, 10), (12, 18), (7, 12), (10, 18), (12, 20), (10, 20), (10, 12),
];

/// Pixels a network processes at once (vectorised across them).
const LANES: usize = 64;

/// Runs a comparator network on `slots` (each `LANES` values): lane-wise min into `low`, max
/// into `high`.
#[inline(always)]
fn run_network(slots: &mut [[f32; LANES]], network: &[(u8, u8)]) {
    for &(low, high) in network {
        let (low, high) = (low as usize, high as usize);
        let (a, b) = if low < high {
            let (head, tail) = slots.split_at_mut(high);
            (&mut head[low], &mut tail[0])
        } else {
            let (head, tail) = slots.split_at_mut(low);
            (&mut tail[0], &mut head[high])
        };
        for (u, v) in a.iter_mut().zip(b.iter_mut()) {
            let (x, y) = (*u, *v);
            // A permutation of (x, y) whatever they are (NaN included): min then max.
            *u = lo(x, y);
            *v = hi(y, x);
        }
    }
}

/// Lane-wise minimum, `minps` semantics: always one of the two inputs.
#[inline(always)]
fn lo(a: f32, b: f32) -> f32 {
    if a < b { a } else { b }
}

/// Lane-wise maximum, `maxps` semantics: always one of the two inputs.
#[inline(always)]
fn hi(a: f32, b: f32) -> f32 {
    if a > b { a } else { b }
}

/// The median of three values, always one of them.
#[inline(always)]
fn med3(a: f32, b: f32, c: f32) -> f32 {
    hi(lo(a, b), lo(hi(a, b), c))
}

/// One output row of the 3x3 median by sorted columns: each column triple of the three `rows`
/// (`w + 2` long) is sorted once into (low, middle, high), shared by the three windows over it;
/// a window's median is then `med3(max of lows, med3 of middles, min of highs)` (the identity
/// behind Paeth's median-of-9 network; checked on all 512 0/1 windows in the tests).
#[inline(always)]
fn median3x3_row_portable(rows: &[&[f32]], out_row: &mut [f32]) {
    let w = out_row.len();
    let (mut low, mut mid, mut high) = ([0.0f32; LANES + 2], [0.0f32; LANES + 2], [0.0f32; LANES + 2]);
    for x0 in (0..w).step_by(LANES) {
        let len = LANES.min(w - x0);
        let cols = x0..x0 + len + 2;
        for (i, ((&a, &b), &c)) in rows[0][cols.clone()]
            .iter()
            .zip(&rows[1][cols.clone()])
            .zip(&rows[2][cols])
            .enumerate()
        {
            low[i] = lo(lo(a, b), c);
            mid[i] = med3(a, b, c);
            high[i] = hi(hi(a, b), c);
        }
        for (x, o) in out_row[x0..x0 + len].iter_mut().enumerate() {
            let max_low = hi(hi(low[x], low[x + 1]), low[x + 2]);
            let min_high = lo(lo(high[x], high[x + 1]), high[x + 2]);
            *o = med3(max_low, med3(mid[x], mid[x + 1], mid[x + 2]), min_high);
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx,avx2")]
unsafe fn median3x3_row_avx2(rows: &[&[f32]], out_row: &mut [f32]) {
    median3x3_row_portable(rows, out_row)
}

/// [`median3x3_row_portable`], as an AVX2 copy where the CPU has it (the same results).
fn median3x3_row(rows: &[&[f32]], out_row: &mut [f32]) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has every feature the copy is compiled for.
            return unsafe { median3x3_row_avx2(rows, out_row) };
        }
    }
    median3x3_row_portable(rows, out_row)
}

/// One output row of a network median: windows gathered [`LANES`] pixels at a time from the
/// `rows` (each `w + 2r` long), the network run across them, slot `mid` kept.
#[inline(always)]
fn network_row_portable(rows: &[&[f32]], network: &[(u8, u8)], mid: usize, out_row: &mut [f32]) {
    let n = rows.len();
    let w = out_row.len();
    let mut slots = [[0.0f32; LANES]; 25];
    let slots = &mut slots[..n * n];
    for x0 in (0..w).step_by(LANES) {
        let len = LANES.min(w - x0);
        for (dy, row) in rows.iter().enumerate() {
            for dx in 0..n {
                slots[dy * n + dx][..len].copy_from_slice(&row[x0 + dx..x0 + dx + len]);
            }
        }
        run_network(slots, network);
        out_row[x0..x0 + len].copy_from_slice(&slots[mid][..len]);
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx,avx2")]
unsafe fn network_row_avx2(rows: &[&[f32]], network: &[(u8, u8)], mid: usize, out_row: &mut [f32]) {
    network_row_portable(rows, network, mid, out_row)
}

/// [`network_row_portable`], as an AVX2 copy where the CPU has it (min and max only: the same
/// results).
fn network_row(rows: &[&[f32]], network: &[(u8, u8)], mid: usize, out_row: &mut [f32]) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has every feature the copy is compiled for.
            return unsafe { network_row_avx2(rows, network, mid, out_row) };
        }
    }
    network_row_portable(rows, network, mid, out_row)
}

/// Exact median by networks (`r <= 2`) or selection (`r >= 3`).
fn median_sorted(padded: &Padded<f32>, w: usize, h: usize, r: usize) -> GrayImage {
    let n = 2 * r + 1;
    let mut out = GrayImage::new(w, h);
    out.data.par_chunks_mut(w).enumerate().for_each(|(y, out_row)| {
        let rows: Vec<&[f32]> = (0..n).map(|dy| padded.row(y + dy)).collect();
        if r == 1 {
            median3x3_row(&rows, out_row);
        } else if r == 2 {
            network_row(&rows, &MEDIAN25, 12, out_row);
        } else {
            let mut window = Vec::with_capacity(n * n);
            let mid = n * n / 2;
            for (x, o) in out_row.iter_mut().enumerate() {
                window.clear();
                for row in &rows {
                    window.extend_from_slice(&row[x..x + n]);
                }
                *o = *window.select_nth_unstable_by(mid, f32::total_cmp).1;
            }
        }
    });
    out
}

/// Perreault-Hébert constant-time median of quantised levels `0..bins`, dispatched on the
/// histogram width: `N` coarse buckets of `N` fine levels each, `N^2 >= bins`.
fn median_histogram(padded: &Padded<u16>, w: usize, h: usize, r: usize, bins: usize) -> GrayImage {
    if bins <= 256 {
        median_histogram_n::<16>(padded, w, h, r, bins)
    } else {
        median_histogram_n::<64>(padded, w, h, r, bins)
    }
}

/// The index of the first entry at which the running count `below + hist[0..=i]` exceeds
/// `rank` (or `N - 1`); `below` is advanced past the entries before it.
#[inline(always)]
fn find_rank<const N: usize>(hist: &[u32; N], below: &mut u32, rank: u32) -> usize {
    for (i, &count) in hist.iter().enumerate() {
        if *below + count > rank {
            return i;
        }
        *below += count;
    }
    N - 1
}

/// The constant-time median in horizontal strips processed in parallel (each strip builds its
/// own column histograms).
fn median_histogram_n<const N: usize>(padded: &Padded<u16>, w: usize, h: usize, r: usize, bins: usize) -> GrayImage {
    let n = 2 * r + 1;
    let pw = padded.stride;
    let rank = (n * n / 2) as u32;
    // Divided, not multiplied by the reciprocal, so level k of 256 is bit for bit `k / 255`.
    let levels = (bins - 1) as f32;
    let strip_h = h.div_ceil(2 * rayon::current_num_threads()).max(n).min(h);
    let mut out = GrayImage::new(w, h);
    out.data
        .par_chunks_mut(w * strip_h)
        .enumerate()
        .for_each(|(strip, out_strip)| {
            let y0 = strip * strip_h;
            // Column histograms over padded rows y..=y + 2r: coarse `[col][bucket]`, fine
            // `[bucket * pw + col][level]` (a bucket's levels of consecutive columns are contiguous).
            let mut col_coarse = vec![[0u16; N]; pw];
            let mut col_fine = vec![[0u16; N]; N * pw];
            let update = |col_coarse: &mut [[u16; N]], col_fine: &mut [[u16; N]], row: &[u16], add: bool| {
                for (col, &q) in row.iter().enumerate() {
                    let (k, j) = (q as usize / N, q as usize % N);
                    let c = &mut col_coarse[col][k];
                    let f = &mut col_fine[k * pw + col][j];
                    if add {
                        *c += 1;
                        *f += 1;
                    } else {
                        *c -= 1;
                        *f -= 1;
                    }
                }
            };
            for j in y0..y0 + n {
                update(&mut col_coarse, &mut col_fine, padded.row(j), true);
            }
            let mut kernel_fine = vec![[0u32; N]; N];
            for (dy, out_row) in out_strip.chunks_mut(w).enumerate() {
                let y = y0 + dy;
                if dy > 0 {
                    update(&mut col_coarse, &mut col_fine, padded.row(y - 1), false);
                    update(&mut col_coarse, &mut col_fine, padded.row(y + 2 * r), true);
                }
                let mut kernel_coarse = [0u32; N];
                for column in &col_coarse[..n] {
                    for (kc, &c) in kernel_coarse.iter_mut().zip(column) {
                        *kc += c as u32;
                    }
                }
                // Bucket k's fine histogram covers columns `next_col[k] - n .. next_col[k]`.
                let mut next_col = [0usize; N];
                for (x, o) in out_row.iter_mut().enumerate() {
                    if x > 0 {
                        let (add, sub) = (&col_coarse[x + 2 * r], &col_coarse[x - 1]);
                        for i in 0..N {
                            kernel_coarse[i] = kernel_coarse[i] + add[i] as u32 - sub[i] as u32;
                        }
                    }
                    // The bucket holding the median, then its level.
                    let mut below = 0u32;
                    let k = find_rank(&kernel_coarse, &mut below, rank);
                    let hist = &mut kernel_fine[k];
                    let bucket = &col_fine[k * pw..(k + 1) * pw];
                    if next_col[k] <= x {
                        // Stale by a whole window: rebuild from the window's columns.
                        *hist = [0; N];
                        for column in &bucket[x..x + n] {
                            for i in 0..N {
                                hist[i] += column[i] as u32;
                            }
                        }
                    } else {
                        for c in next_col[k]..x + n {
                            let (add, sub) = (&bucket[c], &bucket[c - n]);
                            for i in 0..N {
                                hist[i] = hist[i] + add[i] as u32 - sub[i] as u32;
                            }
                        }
                    }
                    next_col[k] = x + n;
                    let j = find_rank(hist, &mut below, rank);
                    *o = (k * N + j) as f32 / levels;
                }
            }
        });
    out
}

#[cfg(test)]
#[path = "median_tests.rs"]
mod tests;
