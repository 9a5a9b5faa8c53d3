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
mod tests {
    use super::*;

    fn row(values: &[f32]) -> GrayImage {
        GrayImage::from_vec(values.len(), 1, values.to_vec())
    }

    fn assert_close(got: &[f32], want: &[f32], tol: f32) {
        assert_eq!(got.len(), want.len(), "{got:?} vs {want:?}");
        for (g, w) in got.iter().zip(want) {
            assert!((g - w).abs() <= tol, "{got:?} vs {want:?}");
        }
    }

    #[test]
    fn pyr_down_of_a_constant_is_the_constant() {
        let borders = [
            Border::Reflect101,
            Border::Reflect,
            Border::Replicate,
            Border::Wrap,
            Border::Constant(0.3),
        ];
        for (w, h) in [(1, 1), (2, 1), (7, 5), (8, 6), (13, 1), (1, 9)] {
            for border in borders {
                let out = pyr_down(&GrayImage::from_fn(w, h, |_, _| 0.3), border);
                assert_eq!((out.width, out.height), (w.div_ceil(2), h.div_ceil(2)));
                // Weights summing to 1 on equal values: f32 rounding only.
                assert!(out.data.iter().all(|v| (v - 0.3).abs() < 1e-6), "{w}x{h} {border:?}");
            }
        }
    }

    #[test]
    fn pyr_down_rows_by_hand() {
        // One row: the vertical pass reads the row itself five times (weights sum to 1).
        let down = |v: &[f32]| pyr_down(&row(v), Border::Reflect101).data;
        // Impulse of 16 at x = 4: outputs at x = 0, 2, 4, 6 see it with weights 0, 1, 6, 1.
        assert_close(
            &down(&[0.0, 0.0, 0.0, 0.0, 16.0, 0.0, 0.0, 0.0]),
            &[0.0, 1.0, 6.0, 1.0],
            1e-6,
        );
        // Impulse at x = 1: output 0 reads x = -1 (reflected to 1) and 1 with weight 4 each.
        assert_close(
            &down(&[0.0, 16.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]),
            &[8.0, 4.0, 0.0, 0.0],
            1e-6,
        );
        // Ramp 0..=6 (odd width, 4 outputs): x = 0 reads [2 1 0 1 2] -> 12/16; x = 6 reads
        // [4 5 6 5 4] -> 84/16; inside, a ramp is its own average.
        assert_close(
            &down(&[0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0]),
            &[0.75, 2.0, 4.0, 5.25],
            1e-6,
        );
        // Replicate at the left instead reads [0 0 0 1 2]: (4 * 1 + 2) / 16.
        let rep = pyr_down(&row(&[0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0]), Border::Replicate).data;
        assert_close(&rep[..1], &[6.0 / 16.0], 1e-6);
        // The same filter runs down columns: a transposed row gives the transposed result.
        let column = GrayImage::from_vec(1, 8, vec![0.0, 0.0, 0.0, 0.0, 16.0, 0.0, 0.0, 0.0]);
        assert_close(&pyr_down(&column, Border::Reflect101).data, &[0.0, 1.0, 6.0, 1.0], 1e-6);
    }

    #[test]
    fn pyr_up_by_hand() {
        // [0, 8, 0] -> zeros injected [0 0 8 0 0 0], filtered by [1 4 6 4 1] / 8 with
        // reflect-101 on the 6-long grid: [2, 4, 6, 4, 1, 0]; each of the two rows the same.
        let up = pyr_up(&row(&[0.0, 8.0, 0.0]));
        assert_eq!((up.width, up.height), (6, 2));
        assert_close(up.row(0), &[2.0, 4.0, 6.0, 4.0, 1.0, 0.0], 1e-6);
        assert_close(up.row(1), &[2.0, 4.0, 6.0, 4.0, 1.0, 0.0], 1e-6);
        // To width 5: the 6-wide result cropped (OpenCV's pyrUp with an odd dstsize).
        let odd = pyr_up_to(&row(&[0.0, 8.0, 0.0]), 5, 1).unwrap();
        assert_close(&odd.data, &[2.0, 4.0, 6.0, 4.0, 1.0], 1e-6);
        // At the right end the reflected grid reads [.. 4 0 8 | 0 8]: 8 * 8 / 8 past the last
        // sample, (4 + 7 * 8) / 8 on it (cv2.pyrUp of [1, 2, 4, 8] gives [.., 6, 7.5, 8]).
        let end = pyr_up(&row(&[1.0, 2.0, 4.0, 8.0]));
        assert_close(end.row(0), &[1.25, 1.5, 2.125, 3.0, 4.25, 6.0, 7.5, 8.0], 1e-6);
        // Between samples the filter averages its two neighbours: a ramp is interpolated.
        let ramp = pyr_up(&row(&[0.0, 1.0, 2.0, 3.0]));
        assert_close(&ramp.row(0)[1..6], &[0.5, 1.0, 1.5, 2.0, 2.5], 1e-6);
        // Constants stay constant at every size, borders included.
        for (w, h, ow, oh) in [(1, 1, 1, 1), (1, 1, 2, 2), (3, 2, 6, 4), (3, 2, 5, 3), (4, 1, 7, 2)] {
            let up = pyr_up_to(&GrayImage::from_fn(w, h, |_, _| 0.7), ow, oh).unwrap();
            assert!(up.data.iter().all(|v| (v - 0.7).abs() < 1e-6), "{w}x{h} -> {ow}x{oh}");
        }
        // Sizes that no pyr_down could have come from are refused.
        let img = GrayImage::new(3, 2);
        assert!(pyr_up_to(&img, 7, 4).is_none() && pyr_up_to(&img, 6, 2).is_none());
    }

    #[test]
    fn laplacian_pyramid_reconstructs_the_image() {
        let mut s = 9u64;
        let img = GrayImage::from_fn(37, 23, |_, _| {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (s >> 40) as f32 / (1u64 << 24) as f32
        });
        let options = PyramidOptions {
            levels: 5,
            ..Default::default()
        };
        let pyramid = laplacian_pyramid(&img, &options);
        let sizes: Vec<(usize, usize)> = pyramid.levels.iter().map(|l| (l.width, l.height)).collect();
        assert_eq!(sizes, vec![(37, 23), (19, 12), (10, 6), (5, 3), (3, 2)]);
        let back = pyramid.reconstruct().unwrap();
        // Each level adds back exactly what was subtracted: f32 rounding of values below 2, a
        // few 1e-7 per level.
        let worst = back
            .data
            .iter()
            .zip(&img.data)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f32::max);
        assert!(worst < 1e-5, "worst {worst}");
        // A constant has no detail: every band-pass level is (rounding) zero.
        let flat = laplacian_pyramid(&GrayImage::from_fn(20, 16, |_, _| 0.5), &options);
        for detail in &flat.levels[..flat.levels.len() - 1] {
            assert!(detail.data.iter().all(|v| v.abs() < 1e-6));
        }
        // Building stops at 1 x 1, and a 1-level pyramid is the image itself.
        let tiny = gaussian_pyramid(&GrayImage::new(3, 3), &PyramidOptions { levels: 9, ..options });
        assert_eq!(tiny.len(), 3);
        let one = laplacian_pyramid(&img, &PyramidOptions { levels: 0, ..options });
        assert_eq!(one.levels, vec![img.clone()]);
        assert_eq!(one.reconstruct().unwrap(), img);
    }

    #[test]
    fn low_pass_before_subsampling_prevents_aliasing() {
        // Checkerboard of period 2 px: naive subsampling keeps only the dark squares (mean 0,
        // the true mean 0.5 is lost); the binomial's response at Nyquist is 0, so pyr_down
        // gives exactly the mean everywhere, borders included (reflect-101 keeps the pattern).
        let checker = GrayImage::from_fn(32, 24, |x, y| ((x + y) % 2) as f32);
        let down = pyr_down(&checker, Border::Reflect101);
        assert!(down.data.iter().all(|v| (v - 0.5).abs() < 1e-6));
        let naive = GrayImage::from_fn(16, 12, |x, y| checker.get(2 * x, 2 * y));
        assert!(naive.data.iter().all(|&v| v == 0.0));
        // Stripes just under Nyquist (0.469 cycles/px): naive subsampling folds them into a
        // strong 0.0625 cycles/px beat; pyr_down passes cos^4(pi f) = 9e-5 of the amplitude.
        let f = 15.0 / 32.0;
        let stripes = GrayImage::from_fn(128, 8, |x, _| {
            0.5 + 0.5 * (2.0 * std::f32::consts::PI * f * x as f32).cos()
        });
        let spread = |img: &GrayImage, xs: std::ops::Range<usize>| {
            let values: Vec<f32> = xs.map(|x| img.get(x, img.height / 2)).collect();
            values.iter().cloned().fold(f32::MIN, f32::max) - values.iter().cloned().fold(f32::MAX, f32::min)
        };
        let down = pyr_down(&stripes, Border::Reflect101);
        let naive = GrayImage::from_fn(64, 4, |x, y| stripes.get(2 * x, 2 * y));
        // Away from the borders (where reflection breaks the stripes' phase).
        assert!(spread(&down, 4..60) < 1e-3, "pyr_down spread {}", spread(&down, 4..60));
        assert!(spread(&naive, 4..60) > 0.9, "naive spread {}", spread(&naive, 4..60));
    }

    #[test]
    fn empty_images_give_empty_levels() {
        let empty = GrayImage::new(0, 0);
        assert!(pyr_down(&empty, Border::Reflect101).data.is_empty());
        assert!(pyr_up(&empty).data.is_empty());
        let pyramid = laplacian_pyramid(&empty, &PyramidOptions::default());
        assert!(pyramid.reconstruct().unwrap().data.is_empty());
        assert_eq!(pyr_down(&GrayImage::new(5, 0), Border::Reflect101).width, 3);
    }
}
