//! Linear filters: correlation and convolution with any kernel, separable filters, box,
//! Gaussian, Sobel and the simple gradient filters, gradient magnitude and orientation.
//!
//! Conventions (the course notes, section 2.1, and OpenCV's `filter2D` / `sepFilter2D`):
//! - **Correlation** `h[y, x] = sum_{k, l} g[k, l] f[y + k, x + l]` with the kernel's centre at
//!   `k = l = 0`; **convolution** flips the kernel: `h[y, x] = sum g[k, l] f[y - k, x - l]`.
//!   OpenCV's `filter2D` correlates.
//! - Kernels have odd sizes and are centred. Outside the image the [`Border`] mode decides,
//!   reflect-101 by default (OpenCV's default).
//! - Gradients: `gx` grows to the right (+x), `gy` grows downwards (+y), so the orientation
//!   `atan2(gy, gx)` is measured from +x towards +y (clockwise on screen), in radians.

use rayon::prelude::*;

use super::gray::{Border, GrayImage};

/// A dense 2D kernel of odd width and height, row-major, centred.
#[derive(Clone, Debug, PartialEq)]
pub struct Kernel {
    /// Width, samples (odd).
    pub width: usize,
    /// Height, samples (odd).
    pub height: usize,
    /// Weights, `data[row * width + column]`, row 0 at the top (`k = -height / 2`).
    pub data: Vec<f32>,
}

impl Kernel {
    /// A kernel from rows of weights (panics if the rows are ragged or a size is even: a
    /// programming error).
    pub fn from_rows(rows: &[&[f32]]) -> Self {
        let height = rows.len();
        let width = rows.first().map_or(0, |r| r.len());
        assert!(height % 2 == 1 && width % 2 == 1, "kernel sizes must be odd");
        assert!(rows.iter().all(|r| r.len() == width), "ragged kernel");
        Self {
            width,
            height,
            data: rows.iter().flat_map(|r| r.iter().copied()).collect(),
        }
    }

    /// The outer product `column ⊗ row`: the 2D kernel of a separable filter.
    pub fn outer(column: &[f32], row: &[f32]) -> Self {
        assert!(column.len() % 2 == 1 && row.len() % 2 == 1, "kernel sizes must be odd");
        Self {
            width: row.len(),
            height: column.len(),
            data: column.iter().flat_map(|c| row.iter().map(move |r| c * r)).collect(),
        }
    }

    /// The kernel rotated by 180 degrees: convolving with `k` is correlating with `k.flipped()`.
    pub fn flipped(&self) -> Self {
        Self {
            width: self.width,
            height: self.height,
            data: self.data.iter().rev().copied().collect(),
        }
    }
}

/// Correlates `image` with `kernel` (OpenCV `filter2D`), reading outside through `border`.
pub fn correlate(image: &GrayImage, kernel: &Kernel, border: Border) -> GrayImage {
    let (w, h) = (image.width, image.height);
    let (rx, ry) = ((kernel.width / 2) as isize, (kernel.height / 2) as isize);
    let mut out = GrayImage::new(w, h);
    if w == 0 || h == 0 {
        return out;
    }
    let padded = PaddedRows::new(image, rx as usize, border);
    out.data.par_chunks_mut(w).enumerate().for_each(|(y, out_row)| {
        for (ky, weights) in kernel.data.chunks(kernel.width).enumerate() {
            let Some(src) = padded.row(y as isize + ky as isize - ry, border) else {
                continue;
            };
            for (kx, &wgt) in weights.iter().enumerate() {
                if wgt == 0.0 {
                    continue;
                }
                for (o, s) in out_row.iter_mut().zip(&src[kx..kx + w]) {
                    *o += wgt * s;
                }
            }
        }
        if let Border::Constant(c) = border {
            // Rows read from outside contribute the constant.
            let outside: f32 = kernel
                .data
                .chunks(kernel.width)
                .enumerate()
                .filter(|(ky, _)| border.index(y as isize + *ky as isize - ry, h).is_none())
                .map(|(_, r)| r.iter().sum::<f32>())
                .sum();
            out_row.iter_mut().for_each(|o| *o += c * outside);
        }
    });
    out
}

/// Convolves `image` with `kernel`: correlation with the flipped kernel.
pub fn convolve(image: &GrayImage, kernel: &Kernel, border: Border) -> GrayImage {
    correlate(image, &kernel.flipped(), border)
}

/// Correlates with the separable kernel `column ⊗ row`: `row` along x first, then `column`
/// along y (OpenCV `sepFilter2D`). Equal to [`correlate`] with [`Kernel::outer`] up to
/// rounding, at `O(n)` instead of `O(n^2)` operations per pixel. Both kernels must have odd
/// lengths (panics otherwise: a programming error).
pub fn correlate_separable(image: &GrayImage, row: &[f32], column: &[f32], border: Border) -> GrayImage {
    assert!(row.len() % 2 == 1 && column.len() % 2 == 1, "kernel sizes must be odd");
    let horizontal = correlate_rows(image, row, border);
    // Outside the image the row pass of a constant `c` is `c * sum(row)`.
    let inner = match border {
        Border::Constant(c) => Border::Constant(c * row.iter().sum::<f32>()),
        other => other,
    };
    correlate_columns(&horizontal, column, inner)
}

/// Rows per rayon task of the separable passes: enough work per task to hide the scheduling.
const ROWS_PER_TASK: usize = 8;

/// Correlates every row with the 1D kernel `k` (centred), reading outside through `border`.
/// Each row is copied once into a padded scratch row; the kernel then runs as `k.len()`
/// multiply-adds over contiguous slices, which the compiler vectorises.
pub fn correlate_rows(image: &GrayImage, k: &[f32], border: Border) -> GrayImage {
    let (w, h) = (image.width, image.height);
    let mut out = GrayImage::new(w, h);
    if w == 0 || h == 0 {
        return out;
    }
    let r = k.len() / 2;
    let constant = if let Border::Constant(c) = border { c } else { 0.0 };
    let left: Vec<Option<usize>> = (0..r).map(|i| border.index(i as isize - r as isize, w)).collect();
    let right: Vec<Option<usize>> = (0..r).map(|i| border.index((w + i) as isize, w)).collect();
    out.data
        .par_chunks_mut(w * ROWS_PER_TASK)
        .zip(image.data.par_chunks(w * ROWS_PER_TASK))
        .for_each_init(
            || vec![0.0f32; w + 2 * r],
            |buf, (out_rows, src_rows)| {
                for (o, src) in out_rows.chunks_exact_mut(w).zip(src_rows.chunks_exact(w)) {
                    buf[r..r + w].copy_from_slice(src);
                    for (i, c) in left.iter().enumerate() {
                        buf[i] = c.map_or(constant, |c| src[c]);
                    }
                    for (i, c) in right.iter().enumerate() {
                        buf[r + w + i] = c.map_or(constant, |c| src[c]);
                    }
                    for (j, &kj) in k.iter().enumerate() {
                        for (o, s) in o.iter_mut().zip(&buf[j..j + w]) {
                            *o += kj * s;
                        }
                    }
                }
            },
        );
    out
}

/// Correlates every column with the 1D kernel `k` (centred), reading outside through
/// `border`: each output row is a weighted sum of whole source rows.
pub fn correlate_columns(image: &GrayImage, k: &[f32], border: Border) -> GrayImage {
    let (w, h) = (image.width, image.height);
    let mut out = GrayImage::new(w, h);
    if w == 0 || h == 0 {
        return out;
    }
    let r = k.len() / 2;
    let constant = if let Border::Constant(c) = border { c } else { 0.0 };
    out.data
        .par_chunks_mut(w * ROWS_PER_TASK)
        .enumerate()
        .for_each(|(task, out_rows)| {
            for (dy, o) in out_rows.chunks_exact_mut(w).enumerate() {
                let y = task * ROWS_PER_TASK + dy;
                let mut outside = 0.0;
                for (j, &kj) in k.iter().enumerate() {
                    match border.index(y as isize + j as isize - r as isize, h) {
                        Some(sy) => {
                            for (o, s) in o.iter_mut().zip(image.row(sy)) {
                                *o += kj * s;
                            }
                        }
                        None => outside += kj * constant,
                    }
                }
                if outside != 0.0 {
                    o.iter_mut().for_each(|v| *v += outside);
                }
            }
        });
    out
}

/// The kernel radius camsim uses for a Gaussian of standard deviation `sigma_px`:
/// `ceil(3 sigma)` (at least 1), which keeps 99.7 % of the mass before normalising.
pub fn gaussian_radius(sigma_px: f32) -> usize {
    ((3.0 * sigma_px).ceil() as usize).max(1)
}

/// The sampled 1D Gaussian `exp(-x^2 / (2 sigma^2))` at `x = -radius..=radius`, normalised to
/// sum 1 (OpenCV `getGaussianKernel` with an explicit sigma).
pub fn gaussian_kernel(sigma_px: f32, radius: usize) -> Vec<f32> {
    let r = radius as isize;
    let two_s2 = 2.0 * (sigma_px as f64).powi(2);
    let raw: Vec<f64> = (-r..=r).map(|x| (-((x * x) as f64) / two_s2).exp()).collect();
    let sum: f64 = raw.iter().sum();
    raw.iter().map(|v| (v / sum) as f32).collect()
}

/// Gaussian blur of standard deviation `sigma_px` with the radius of [`gaussian_radius`]:
/// separable, so the same as the full 2D Gaussian kernel (course notes, definition 2.6).
/// `sigma_px <= 0` returns a copy.
pub fn gaussian_blur(image: &GrayImage, sigma_px: f32, border: Border) -> GrayImage {
    if sigma_px <= 0.0 {
        return image.clone();
    }
    let k = gaussian_kernel(sigma_px, gaussian_radius(sigma_px));
    correlate_separable(image, &k, &k, border)
}

/// The mean over the `(2 radius + 1)^2` window around each pixel (OpenCV `blur`).
pub fn box_filter(image: &GrayImage, radius: usize, border: Border) -> GrayImage {
    let n = 2 * radius + 1;
    let k = vec![1.0 / n as f32; n];
    correlate_separable(image, &k, &k, border)
}

/// Sobel derivatives `(gx, gy)`: correlation with `[[-1, 0, 1], [-2, 0, 2], [-1, 0, 1]]` and
/// its transpose (OpenCV `Sobel(dx = 1)` and `Sobel(dy = 1)` with `ksize = 3`), in grey levels
/// per pixel times 8 (the kernel's unnormalised gain). One pass: per row, the column sums
/// `r0 + 2 r1 + r2` and differences `r2 - r0` of the three source rows, then
/// `gx = s[x + 1] - s[x - 1]` and `gy = d[x - 1] + 2 d[x] + d[x + 1]`.
pub fn sobel(image: &GrayImage, border: Border) -> (GrayImage, GrayImage) {
    let (w, h) = (image.width, image.height);
    let (mut gx, mut gy) = (GrayImage::new(w, h), GrayImage::new(w, h));
    if w == 0 || h == 0 {
        return (gx, gy);
    }
    let constant = if let Border::Constant(c) = border { c } else { 0.0 };
    let constant_row = vec![constant; w];
    let row = |y: isize| border.index(y, h).map_or(&constant_row[..], |y| image.row(y));
    let (left, right) = (border.index(-1, w), border.index(w as isize, w));
    gx.data
        .par_chunks_mut(w * ROWS_PER_TASK)
        .zip(gy.data.par_chunks_mut(w * ROWS_PER_TASK))
        .enumerate()
        .for_each_init(
            || (vec![0.0f32; w + 2], vec![0.0f32; w + 2]),
            |(sum, diff), (task, (gx_rows, gy_rows))| {
                for (dy, (ox, oy)) in gx_rows.chunks_exact_mut(w).zip(gy_rows.chunks_exact_mut(w)).enumerate() {
                    let y = (task * ROWS_PER_TASK + dy) as isize;
                    let (r0, r1, r2) = (row(y - 1), row(y), row(y + 1));
                    for x in 0..w {
                        sum[x + 1] = r0[x] + 2.0 * r1[x] + r2[x];
                        diff[x + 1] = r2[x] - r0[x];
                    }
                    // The padding columns: the same sums of the border-mapped columns.
                    let at = |c: Option<usize>| {
                        c.map_or((4.0 * constant, 0.0), |c| (r0[c] + 2.0 * r1[c] + r2[c], r2[c] - r0[c]))
                    };
                    (sum[0], diff[0]) = at(left);
                    (sum[w + 1], diff[w + 1]) = at(right);
                    for x in 0..w {
                        ox[x] = sum[x + 2] - sum[x];
                        oy[x] = diff[x] + 2.0 * diff[x + 1] + diff[x + 2];
                    }
                }
            },
        );
    (gx, gy)
}

/// The simple central-difference gradient `(gx, gy)`: correlation with `[-1, 0, 1] / 2` along
/// x and along y, in grey levels per pixel.
pub fn gradient_central(image: &GrayImage, border: Border) -> (GrayImage, GrayImage) {
    let gx = correlate_rows(image, &[-0.5, 0.0, 0.5], border);
    let gy = correlate_columns(image, &[-0.5, 0.0, 0.5], border);
    (gx, gy)
}

/// Gradient magnitude `sqrt(gx^2 + gy^2)` and orientation `atan2(gy, gx)` in radians
/// (`(-pi, pi]`, from +x towards +y).
pub fn magnitude_orientation(gx: &GrayImage, gy: &GrayImage) -> (GrayImage, GrayImage) {
    let magnitude = GrayImage::from_vec(
        gx.width,
        gx.height,
        gx.data.iter().zip(&gy.data).map(|(x, y)| x.hypot(*y)).collect(),
    );
    let orientation = GrayImage::from_vec(
        gx.width,
        gx.height,
        gx.data.iter().zip(&gy.data).map(|(x, y)| y.atan2(*x)).collect(),
    );
    (magnitude, orientation)
}

/// The image's rows, each padded by `pad` pixels on both sides through the border mode, so a
/// horizontal kernel reads `row[x .. x + width]` without bounds logic.
struct PaddedRows {
    width: usize,
    height: usize,
    data: Vec<f32>,
}

impl PaddedRows {
    fn new(image: &GrayImage, pad: usize, border: Border) -> Self {
        let (w, h) = (image.width, image.height);
        let stride = w + 2 * pad;
        let columns: Vec<Option<usize>> = (0..stride)
            .map(|i| border.index(i as isize - pad as isize, w))
            .collect();
        let constant = match border {
            Border::Constant(c) => c,
            _ => 0.0,
        };
        let mut data = vec![0.0; stride * h];
        data.par_chunks_mut(stride).enumerate().for_each(|(y, out)| {
            let src = image.row(y);
            for (o, c) in out.iter_mut().zip(&columns) {
                *o = c.map_or(constant, |c| src[c]);
            }
        });
        Self {
            width: stride,
            height: h,
            data,
        }
    }

    /// Padded row `y` (which may lie outside; `None` for a constant border there).
    fn row(&self, y: isize, border: Border) -> Option<&[f32]> {
        border
            .index(y, self.height)
            .map(|y| &self.data[y * self.width..(y + 1) * self.width])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn literal(w: usize, rows: &[f32]) -> GrayImage {
        GrayImage::from_vec(w, rows.len() / w, rows.to_vec())
    }

    #[test]
    fn correlation_and_convolution_of_an_impulse_by_hand() {
        // An impulse correlated with a kernel gives the kernel rotated by 180 degrees;
        // convolved, the kernel itself (the definitions of section 2.1).
        let mut img = GrayImage::new(5, 5);
        img.set(2, 2, 1.0);
        let k = Kernel::from_rows(&[&[1.0, 2.0, 3.0], &[4.0, 5.0, 6.0], &[7.0, 8.0, 9.0]]);
        let c = correlate(&img, &k, Border::Constant(0.0));
        let v = convolve(&img, &k, Border::Constant(0.0));
        for (ky, kx) in (0..3).flat_map(|a| (0..3).map(move |b| (a, b))) {
            assert_eq!(v.get(1 + kx, 1 + ky), k.data[ky * 3 + kx]);
            assert_eq!(c.get(1 + kx, 1 + ky), k.data[(2 - ky) * 3 + (2 - kx)]);
        }
    }

    #[test]
    fn box_filter_of_a_literal_image_with_reflect_101() {
        // Row [0, 3, 6, 9] reflected-101 is [3 | 0 3 6 9 | 6]: 3-tap means [2, 3, 6, 7].
        let img = literal(4, &[0.0, 3.0, 6.0, 9.0]);
        let row = correlate(&img, &Kernel::from_rows(&[&[1.0 / 3.0; 3]]), Border::Reflect101);
        for (a, b) in row.data.iter().zip([2.0, 3.0, 6.0, 7.0]) {
            assert!((a - b).abs() < 1e-6, "{a} vs {b}");
        }
        // A 3x3 box on a 3x3 literal with replicate: the centre is the plain mean.
        let img = literal(3, &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]);
        let b = box_filter(&img, 1, Border::Replicate);
        assert!((b.get(1, 1) - 5.0).abs() < 1e-6);
        // Corner (0, 0) with replicate sees [[1,1,2],[1,1,2],[4,4,5]]: mean 21/9.
        assert!((b.get(0, 0) - 21.0 / 9.0).abs() < 1e-6);
    }

    #[test]
    fn sobel_of_a_ramp_is_eight_times_the_slope() {
        let img = GrayImage::from_fn(6, 5, |x, y| 0.5 * x as f32 + 0.25 * y as f32);
        let (gx, gy) = sobel(&img, Border::Reflect101);
        assert!((gx.get(2, 2) - 4.0).abs() < 1e-5);
        assert!((gy.get(2, 2) - 2.0).abs() < 1e-5);
        let (cx, cy) = gradient_central(&img, Border::Reflect101);
        assert!((cx.get(3, 2) - 0.5).abs() < 1e-6 && (cy.get(3, 2) - 0.25).abs() < 1e-6);
        let (m, o) = magnitude_orientation(&cx, &cy);
        assert!((m.get(3, 2) - 0.5f32.hypot(0.25)).abs() < 1e-6);
        assert!((o.get(3, 2) - 0.25f32.atan2(0.5)).abs() < 1e-6);
    }

    #[test]
    fn separable_gaussian_equals_the_full_2d_gaussian() {
        let img = GrayImage::from_fn(23, 19, |x, y| ((x * 7 + y * 13) % 11) as f32 / 10.0);
        let k = gaussian_kernel(1.7, gaussian_radius(1.7));
        let full = correlate(&img, &Kernel::outer(&k, &k), Border::Reflect101);
        let sep = gaussian_blur(&img, 1.7, Border::Reflect101);
        let worst = full
            .data
            .iter()
            .zip(&sep.data)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f32::max);
        assert!(worst < 1e-5, "separable vs 2D: {worst}");
    }

    #[test]
    fn one_pass_sobel_equals_the_two_kernels_for_every_border_mode() {
        let img = GrayImage::from_fn(7, 5, |x, y| ((x * 5 + y * 3) % 7) as f32 + 0.1 * (x * y) as f32);
        let kx = Kernel::from_rows(&[&[-1.0, 0.0, 1.0], &[-2.0, 0.0, 2.0], &[-1.0, 0.0, 1.0]]);
        let ky = Kernel::from_rows(&[&[-1.0, -2.0, -1.0], &[0.0, 0.0, 0.0], &[1.0, 2.0, 1.0]]);
        for border in [
            Border::Reflect101,
            Border::Reflect,
            Border::Replicate,
            Border::Wrap,
            Border::Constant(0.7),
        ] {
            let (gx, gy) = sobel(&img, border);
            let (ex, ey) = (correlate(&img, &kx, border), correlate(&img, &ky, border));
            for (a, b) in gx.data.iter().zip(&ex.data).chain(gy.data.iter().zip(&ey.data)) {
                assert!((a - b).abs() < 1e-4, "{border:?}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn separable_passes_equal_the_2d_correlation_for_every_border_mode() {
        // An asymmetric kernel wider than the image's height, so the columns read far outside.
        let img = GrayImage::from_fn(9, 4, |x, y| ((x * 5 + y * 3) % 7) as f32 - 2.0);
        let (row, column) = ([0.5, -1.0, 2.0, 0.25, 1.5], [1.0, 0.0, -2.0, 3.0, 0.5, 0.0, 1.0]);
        for border in [
            Border::Reflect101,
            Border::Reflect,
            Border::Replicate,
            Border::Wrap,
            Border::Constant(0.7),
        ] {
            let full = correlate(&img, &Kernel::outer(&column, &row), border);
            let sep = correlate_separable(&img, &row, &column, border);
            for (a, b) in full.data.iter().zip(&sep.data) {
                assert!((a - b).abs() < 1e-4, "{border:?}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn gaussian_of_sigma_twice_is_one_gaussian_of_sigma_sqrt_2() {
        // The course's property (definition 2.6), on an impulse, whose blur is the kernel
        // itself. Both sides use kernels cut at ceil(3 sigma) and renormalised, which drops up
        // to 0.27 % of each axis's mass and reshapes the result by up to 0.33 % of its peak
        // (computed for sigma = 1 ... 3): the bound is 0.5 % of the peak.
        for sigma in [1.0f32, 2.0, 3.0] {
            let mut impulse = GrayImage::new(61, 61);
            impulse.set(30, 30, 1.0);
            let twice = gaussian_blur(
                &gaussian_blur(&impulse, sigma, Border::Constant(0.0)),
                sigma,
                Border::Constant(0.0),
            );
            let once = gaussian_blur(&impulse, sigma * std::f32::consts::SQRT_2, Border::Constant(0.0));
            let peak = once.get(30, 30);
            let worst = twice
                .data
                .iter()
                .zip(&once.data)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f32::max);
            assert!(worst <= 0.005 * peak, "sigma {sigma}: {worst} vs peak {peak}");
            // The variance adds: 2 sigma^2 (less the truncation's 2.7 %) along each axis.
            let var: f32 = (0..61)
                .map(|x| twice.get(x, 30) * (x as f32 - 30.0).powi(2))
                .sum::<f32>()
                / (0..61).map(|x| twice.get(x, 30)).sum::<f32>();
            assert!(
                (var / (2.0 * sigma * sigma) - 1.0).abs() < 0.03,
                "sigma {sigma}: variance {var}"
            );
        }
    }

    #[test]
    fn linear_filters_are_linear_and_shift_invariant() {
        let f1 = GrayImage::from_fn(20, 16, |x, y| ((x * 7 + y * 3) % 11) as f32 / 10.0);
        let f2 = GrayImage::from_fn(20, 16, |x, y| ((x * x + 5 * y) % 13) as f32 / 12.0);
        let k = Kernel::from_rows(&[&[0.5, -1.0, 0.25], &[2.0, 0.0, -0.5], &[0.1, 0.3, 1.0]]);
        let (a, b) = (0.7f32, -1.3f32);
        let combo = GrayImage::from_vec(
            20,
            16,
            f1.data.iter().zip(&f2.data).map(|(p, q)| a * p + b * q).collect(),
        );
        for border in [Border::Reflect101, Border::Wrap, Border::Constant(0.0)] {
            let lhs = correlate(&combo, &k, border);
            let (g1, g2) = (correlate(&f1, &k, border), correlate(&f2, &k, border));
            for ((l, p), q) in lhs.data.iter().zip(&g1.data).zip(&g2.data) {
                assert!((l - (a * p + b * q)).abs() < 1e-5, "{border:?}: linearity");
            }
        }
        // Shift invariance: with a wrapped border, filtering a cyclically shifted image is the
        // shifted filtered image, exactly (the same sums in the same order).
        let shift = |img: &GrayImage, dx: usize, dy: usize| {
            GrayImage::from_fn(img.width, img.height, |x, y| {
                img.get((x + img.width - dx) % img.width, (y + img.height - dy) % img.height)
            })
        };
        for filtered in [
            |i: &GrayImage| gaussian_blur(i, 1.3, Border::Wrap),
            |i: &GrayImage| sobel(i, Border::Wrap).0,
            |i: &GrayImage| box_filter(i, 2, Border::Wrap),
        ] {
            let a = filtered(&shift(&f1, 5, 3));
            let b = shift(&filtered(&f1), 5, 3);
            assert_eq!(a.data, b.data);
        }
        let a = convolve(&shift(&f1, 4, 7), &k, Border::Wrap);
        let b = shift(&convolve(&f1, &k, Border::Wrap), 4, 7);
        assert!(a.data.iter().zip(&b.data).all(|(p, q)| (p - q).abs() < 1e-6));
    }

    #[test]
    fn gaussian_kernel_is_normalised_and_has_the_right_variance() {
        let k = gaussian_kernel(2.0, 12);
        let sum: f32 = k.iter().sum();
        let var: f32 = k.iter().enumerate().map(|(i, w)| w * (i as f32 - 12.0).powi(2)).sum();
        assert!((sum - 1.0).abs() < 1e-6);
        assert!((var - 4.0).abs() < 1e-3, "variance {var}");
    }
}
