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
/// Each row is copied once into a padded scratch row (`RowPadding`); the kernel then runs as
/// `k.len()` multiply-adds over contiguous slices, which the compiler vectorises.
pub fn correlate_rows(image: &GrayImage, k: &[f32], border: Border) -> GrayImage {
    let (w, h) = (image.width, image.height);
    let mut out = GrayImage::new(w, h);
    if w == 0 || h == 0 {
        return out;
    }
    let pad = RowPadding::new(w, k.len() / 2, border);
    out.data
        .par_chunks_mut(w * ROWS_PER_TASK)
        .zip(image.data.par_chunks(w * ROWS_PER_TASK))
        .for_each_init(Vec::new, |buf, (out_rows, src_rows)| {
            for (o, src) in out_rows.chunks_exact_mut(w).zip(src_rows.chunks_exact(w)) {
                pad.fill(src, buf);
                for (j, &kj) in k.iter().enumerate() {
                    for (o, s) in o.iter_mut().zip(&buf[j..j + w]) {
                        *o += kj * s;
                    }
                }
            }
        });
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

// ---- Half-kernel separable passes (symmetric and antisymmetric 1D kernels) ----
//
// The derivative-of-Gaussian gradient (Canny's) filters with a symmetric smoothing kernel and
// an antisymmetric derivative kernel; summing the mirrored pair before the multiply halves the
// work and keeps the exact antisymmetry of the derivative. Same border handling as the general
// passes above.

/// A borrowed row-major plane (an image or a scratch buffer), the input of the half-kernel
/// passes.
pub(crate) struct Plane<'a> {
    /// Width, pixels.
    pub(crate) width: usize,
    /// Height, pixels.
    pub(crate) height: usize,
    /// `width * height` values, row-major.
    pub(crate) data: &'a [f32],
}

impl<'a> Plane<'a> {
    /// The plane of an image.
    pub(crate) fn of(image: &'a GrayImage) -> Self {
        Self {
            width: image.width,
            height: image.height,
            data: &image.data,
        }
    }

    fn row(&self, y: usize) -> &'a [f32] {
        &self.data[y * self.width..(y + 1) * self.width]
    }

    /// Row `y` (any integer, read through `border`), or `None` where a constant border reads
    /// the constant.
    fn border_row(&self, y: isize, border: Border) -> Option<&'a [f32]> {
        border.index(y, self.height).map(|y| self.row(y))
    }
}

/// How a row of width `w` is padded by `pad` pixels each side through a [`Border`]: the
/// source column of each padding pixel, or `None` for the constant. Shared by every row pass.
struct RowPadding {
    left: Vec<Option<usize>>,
    right: Vec<Option<usize>>,
    constant: f32,
}

impl RowPadding {
    fn new(w: usize, pad: usize, border: Border) -> Self {
        Self {
            left: (0..pad).map(|i| border.index(i as isize - pad as isize, w)).collect(),
            right: (0..pad).map(|i| border.index((w + i) as isize, w)).collect(),
            constant: constant_of(border),
        }
    }

    /// Writes `left padding, row, right padding` into `buf` (cleared first).
    fn fill(&self, row: &[f32], buf: &mut Vec<f32>) {
        let c = self.constant;
        buf.clear();
        buf.extend(self.left.iter().map(|i| i.map_or(c, |i| row[i])));
        buf.extend_from_slice(row);
        buf.extend(self.right.iter().map(|i| i.map_or(c, |i| row[i])));
    }
}

fn constant_of(border: Border) -> f32 {
    match border {
        Border::Constant(c) => c,
        _ => 0.0,
    }
}

/// Column pass of an even (symmetric) kernel given by its half `half = [k0, k1, .., kr]`
/// (`k[-j] = k[j]`): `out[y] = k0 src[y] + sum_j kj (src[y + j] + src[y - j])`, each pair summed
/// before the multiply, reading outside through `border`. Every pixel of `out` is written.
pub(crate) fn correlate_columns_even_into(src: &Plane, half: &[f32], border: Border, out: &mut [f32]) {
    let c = constant_of(border);
    out.par_chunks_mut(src.width).enumerate().for_each(|(y, o)| {
        o.iter_mut().zip(src.row(y)).for_each(|(o, v)| *o = half[0] * v);
        let y = y as isize;
        for (k, &g) in half.iter().enumerate().skip(1) {
            let k = k as isize;
            match (src.border_row(y + k, border), src.border_row(y - k, border)) {
                (Some(a), Some(b)) => o
                    .iter_mut()
                    .zip(a.iter().zip(b))
                    .for_each(|(o, (a, b))| *o += g * (a + b)),
                (Some(a), None) | (None, Some(a)) => o.iter_mut().zip(a).for_each(|(o, a)| *o += g * (a + c)),
                (None, None) => o.iter_mut().for_each(|o| *o += g * (c + c)),
            }
        }
    });
}

/// Column pass of an odd (antisymmetric) kernel given by its half `deriv = [k1, .., kr]`
/// (`k[-j] = -k[j]`, `k0 = 0`): `out[y] = sum_j kj (src[y + j] - src[y - j])`, reading outside
/// through `border`. Every pixel of `out` is written.
pub(crate) fn correlate_columns_odd_into(src: &Plane, deriv: &[f32], border: Border, out: &mut [f32]) {
    let c = constant_of(border);
    out.par_chunks_mut(src.width).enumerate().for_each(|(y, o)| {
        o.fill(0.0);
        let y = y as isize;
        for (k, &d) in deriv.iter().enumerate() {
            let k = k as isize + 1;
            match (src.border_row(y + k, border), src.border_row(y - k, border)) {
                (Some(a), Some(b)) => o
                    .iter_mut()
                    .zip(a.iter().zip(b))
                    .for_each(|(o, (a, b))| *o += d * (a - b)),
                (Some(a), None) => o.iter_mut().zip(a).for_each(|(o, a)| *o += d * (a - c)),
                (None, Some(b)) => o.iter_mut().zip(b).for_each(|(o, b)| *o += d * (c - b)),
                (None, None) => {}
            }
        }
    });
}

/// Runs `f(padded_row, out_row)` on every row, the input row padded by `pad` pixels each side
/// through `border` ([`RowPadding`]), a buffer reused per worker.
fn with_padded_rows(src: &Plane, pad: usize, border: Border, out: &mut [f32], f: impl Fn(&[f32], &mut [f32]) + Sync) {
    let padding = RowPadding::new(src.width, pad, border);
    out.par_chunks_mut(src.width)
        .enumerate()
        .for_each_init(Vec::new, |padded: &mut Vec<f32>, (y, o)| {
            padding.fill(src.row(y), padded);
            f(padded, o);
        });
}

/// Row pass of an even kernel given by its half (see [`correlate_columns_even_into`]).
pub(crate) fn correlate_rows_even_into(src: &Plane, half: &[f32], border: Border, out: &mut [f32]) {
    let (w, r) = (src.width, half.len() - 1);
    with_padded_rows(src, r, border, out, |p, o| {
        o.iter_mut().zip(&p[r..r + w]).for_each(|(o, v)| *o = half[0] * v);
        for (k, &g) in half.iter().enumerate().skip(1) {
            let (a, b) = (&p[r + k..r + k + w], &p[r - k..r - k + w]);
            o.iter_mut()
                .zip(a.iter().zip(b))
                .for_each(|(o, (a, b))| *o += g * (a + b));
        }
    })
}

/// Row pass of an odd kernel given by its half (see [`correlate_columns_odd_into`]).
pub(crate) fn correlate_rows_odd_into(src: &Plane, deriv: &[f32], border: Border, out: &mut [f32]) {
    let (w, r) = (src.width, deriv.len());
    with_padded_rows(src, r, border, out, |p, o| {
        o.fill(0.0);
        for (k, &d) in deriv.iter().enumerate() {
            let k = k + 1;
            let (a, b) = (&p[r + k..r + k + w], &p[r - k..r - k + w]);
            o.iter_mut()
                .zip(a.iter().zip(b))
                .for_each(|(o, (a, b))| *o += d * (a - b));
        }
    })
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
        let padding = RowPadding::new(w, pad, border);
        let mut data = vec![0.0; stride * h];
        data.par_chunks_mut(stride)
            .enumerate()
            .for_each_init(Vec::new, |buf, (y, out)| {
                padding.fill(image.row(y), buf);
                out.copy_from_slice(buf);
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
#[path = "filter_tests.rs"]
mod tests;
