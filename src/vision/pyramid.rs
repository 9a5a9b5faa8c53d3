//! Gaussian and Laplacian image pyramids (P. Burt and E. Adelson, "The Laplacian Pyramid as a
//! Compact Image Code", IEEE Trans. Communications 31(4), 1983), with OpenCV's `pyrDown` and
//! `pyrUp` conventions.
//!
//! - **Down** ([`pyr_down`]): low-pass, then keep every other pixel (course notes, section 3.1:
//!   filter before subsampling, or frequencies above the new Nyquist limit alias). The filter is
//!   the 5-tap binomial `[1, 4, 6, 4, 1] / 16` along x and y (a Gaussian of sigma about 1);
//!   output pixel `(x, y)` is the filtered input at `(2x, 2y)`, the output size
//!   `((w + 1) / 2, (h + 1) / 2)` (rounded down). Outside the input the [`Border`] mode decides,
//!   reflect-101 by default (OpenCV's `BORDER_DEFAULT`).
//! - **Up** ([`pyr_up`], [`pyr_up_to`]): zeros injected between the samples (input `(x, y)`
//!   goes to `(2x, 2y)`), then the same filter times 4 (`[1, 4, 6, 4, 1] / 8` along each axis),
//!   which interpolates: a constant stays constant. Reflect-101 on the `2w x 2h` upsampled
//!   grid, which is what OpenCV's `pyrUp` computes (its only border); an odd target size is
//!   that result cropped, as OpenCV does.
//! - **Laplacian pyramid** ([`laplacian_pyramid`]): `L_i = G_i - up(G_{i+1})` with the
//!   coarsest Gaussian level kept as the last level; [`LaplacianPyramid::reconstruct`] inverts
//!   it exactly (up to f32 rounding), whatever the filter.
//!
//! Level `i` pixel `(x, y)` sits at level-0 pixel `(2^i x, 2^i y)` (centres on integers).

use rayon::prelude::*;

use super::gray::{Border, GrayImage};

/// The 5-tap binomial low-pass `[1, 4, 6, 4, 1] / 16` of OpenCV's `pyrDown`.
pub const BINOMIAL_5: [f32; 5] = [1.0 / 16.0, 4.0 / 16.0, 6.0 / 16.0, 4.0 / 16.0, 1.0 / 16.0];

/// The taps of a 1D resampling filter at one output position: five (input index, weight) pairs
/// (unused ones weigh 0) and the contribution of a constant border.
#[derive(Clone, Copy)]
struct Taps {
    index: [usize; 5],
    weight: [f32; 5],
    constant: f32,
}

impl Taps {
    #[inline]
    fn apply(&self, src: &[f32]) -> f32 {
        let mut sum = self.constant;
        for (&i, &w) in self.index.iter().zip(&self.weight) {
            sum += w * src[i];
        }
        sum
    }
}

/// Taps of "filter with the binomial, keep even positions" from `n_in` to `(n_in + 1) / 2`.
fn down_taps(n_in: usize, border: Border) -> Vec<Taps> {
    let c = match border {
        Border::Constant(c) => c,
        _ => 0.0,
    };
    (0..n_in.div_ceil(2))
        .map(|o| {
            let mut taps = Taps {
                index: [0; 5],
                weight: [0.0; 5],
                constant: 0.0,
            };
            for (t, &k) in BINOMIAL_5.iter().enumerate() {
                match border.index(2 * o as isize + t as isize - 2, n_in) {
                    Some(i) => {
                        taps.index[t] = i;
                        taps.weight[t] = k;
                    }
                    None => taps.constant += k * c,
                }
            }
            taps
        })
        .collect()
}

/// Taps of "inject zeros, filter with twice the binomial" from `n_in` samples to the first
/// `n_out` positions of the `2 n_in` grid, reflect-101 on that grid (so an odd `n_out` is the
/// even result cropped, as OpenCV's `pyrUp` with an odd `dstsize`). Reflect-101 on an even-long
/// grid maps even (sample) positions to even ones, so a constant stays constant.
fn up_taps(n_in: usize, n_out: usize) -> Vec<Taps> {
    let grid = 2 * n_in;
    (0..n_out)
        .map(|o| {
            let mut taps = Taps {
                index: [0; 5],
                weight: [0.0; 5],
                constant: 0.0,
            };
            for (t, &k) in BINOMIAL_5.iter().enumerate() {
                let j = Border::Reflect101.index(o as isize + t as isize - 2, grid).unwrap_or(0);
                if j.is_multiple_of(2) {
                    taps.index[t] = j / 2;
                    taps.weight[t] = 2.0 * k;
                }
            }
            taps
        })
        .collect()
}

/// Separable resampling: `columns` taps along x (one per output column), then `rows` taps
/// along y (one per output row).
fn resample(image: &GrayImage, columns: &[Taps], rows: &[Taps]) -> GrayImage {
    let (ow, oh) = (columns.len(), rows.len());
    let mut horizontal = vec![0.0f32; ow * image.height];
    horizontal.par_chunks_mut(ow.max(1)).enumerate().for_each(|(y, out)| {
        let src = image.row(y);
        for (o, taps) in out.iter_mut().zip(columns) {
            *o = taps.apply(src);
        }
    });
    let mut out = GrayImage::new(ow, oh);
    out.data
        .par_chunks_mut(ow.max(1))
        .zip(rows)
        .for_each(|(out_row, taps)| {
            out_row.fill(taps.constant);
            for (&i, &w) in taps.index.iter().zip(&taps.weight) {
                if w != 0.0 {
                    let src = &horizontal[i * ow..(i + 1) * ow];
                    for (o, s) in out_row.iter_mut().zip(src) {
                        *o += w * s;
                    }
                }
            }
        });
    out
}

/// One pyramid step down (OpenCV `pyrDown`): binomial low-pass, then the even pixels, size
/// `((w + 1) / 2, (h + 1) / 2)`, grey levels. An empty image gives an empty image.
pub fn pyr_down(image: &GrayImage, border: Border) -> GrayImage {
    if image.data.is_empty() {
        return GrayImage::new(image.width.div_ceil(2), image.height.div_ceil(2));
    }
    resample(image, &down_taps(image.width, border), &down_taps(image.height, border))
}

/// One pyramid step up to `2w x 2h` (OpenCV `pyrUp` with its default size), grey levels.
pub fn pyr_up(image: &GrayImage) -> GrayImage {
    pyr_up_to(image, 2 * image.width, 2 * image.height).unwrap_or_else(|| GrayImage::new(0, 0))
}

/// One pyramid step up to `width x height`, which must round up to the input when halved
/// (`width.div_ceil(2) == w`: `2w` or `2w - 1`, the sizes a [`pyr_down`] could have come
/// from; `2w - 1` is the `2w` result without its last column, as OpenCV's `pyrUp(dstsize)`);
/// `None` otherwise.
pub fn pyr_up_to(image: &GrayImage, width: usize, height: usize) -> Option<GrayImage> {
    if width.div_ceil(2) != image.width || height.div_ceil(2) != image.height {
        return None;
    }
    if image.data.is_empty() {
        return Some(GrayImage::new(width, height));
    }
    Some(resample(
        image,
        &up_taps(image.width, width),
        &up_taps(image.height, height),
    ))
}

/// Parameters of [`gaussian_pyramid`] and [`laplacian_pyramid`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PyramidOptions {
    /// Number of levels including the full-resolution one. Default 4 (down to 1/8 scale).
    /// Building stops early at a 1 x 1 level; 0 is read as 1.
    pub levels: usize,
    /// What [`pyr_down`] reads outside each level. Default [`Border::Reflect101`].
    pub border: Border,
}

impl Default for PyramidOptions {
    fn default() -> Self {
        Self {
            levels: 4,
            border: Border::Reflect101,
        }
    }
}

/// The Gaussian pyramid: level 0 is (a copy of) `image`, level `i + 1` is [`pyr_down`] of
/// level `i`.
pub fn gaussian_pyramid(image: &GrayImage, options: &PyramidOptions) -> Vec<GrayImage> {
    let mut levels = vec![image.clone()];
    while levels.len() < options.levels {
        let last = &levels[levels.len() - 1];
        if last.width <= 1 && last.height <= 1 {
            break;
        }
        let next = pyr_down(last, options.border);
        levels.push(next);
    }
    levels
}

/// A Laplacian pyramid: band-pass details, finest first, then the coarsest Gaussian level.
#[derive(Clone, Debug, PartialEq)]
pub struct LaplacianPyramid {
    /// `levels[i] = G_i - pyr_up(G_{i+1})` for all but the last; the last is the coarsest
    /// Gaussian level `G_n`. Level `i` has the size of Gaussian level `i`.
    pub levels: Vec<GrayImage>,
}

/// The Laplacian pyramid of `image` over [`gaussian_pyramid`] levels.
pub fn laplacian_pyramid(image: &GrayImage, options: &PyramidOptions) -> LaplacianPyramid {
    let gaussian = gaussian_pyramid(image, options);
    let mut levels: Vec<GrayImage> = gaussian
        .par_windows(2)
        .map(|pair| {
            let (fine, coarse) = (&pair[0], &pair[1]);
            let up = pyr_up_to(coarse, fine.width, fine.height).expect("pyramid level sizes");
            subtract(fine, &up)
        })
        .collect();
    levels.push(gaussian[gaussian.len() - 1].clone());
    LaplacianPyramid { levels }
}

impl LaplacianPyramid {
    /// The image back: from the coarsest level, `G_i = L_i + pyr_up(G_{i+1})`. An empty pyramid
    /// gives an empty image; `None` only if the level sizes do not chain (a hand-built pyramid).
    pub fn reconstruct(&self) -> Option<GrayImage> {
        let Some((coarsest, details)) = self.levels.split_last() else {
            return Some(GrayImage::new(0, 0));
        };
        let mut image = coarsest.clone();
        for detail in details.iter().rev() {
            let up = pyr_up_to(&image, detail.width, detail.height)?;
            image = GrayImage::from_vec(
                up.width,
                up.height,
                detail.data.iter().zip(&up.data).map(|(d, u)| d + u).collect(),
            );
        }
        Some(image)
    }
}

fn subtract(a: &GrayImage, b: &GrayImage) -> GrayImage {
    GrayImage::from_vec(
        a.width,
        a.height,
        a.data.iter().zip(&b.data).map(|(x, y)| x - y).collect(),
    )
}

#[cfg(test)]
#[path = "pyramid_tests.rs"]
mod tests;
