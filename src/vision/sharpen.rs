//! Sharpening and second-derivative filters: the course's 3x3 sharpening filter, unsharp
//! masking, the 4-neighbour Laplacian and the Laplacian of Gaussian.
//!
//! - **Sharpening** (course notes, section 3.1: "accentuates differences with local average"):
//!   `2 I - B I` with `B` the 3x3 box, i.e. the kernel `2 * identity - ones(3, 3) / 9`
//!   ([`sharpen_3x3`]). **Unsharp masking** generalises it: `I + amount * (I - G_sigma * I)`
//!   ([`unsharp_mask`], scikit-image `unsharp_mask` with `radius = sigma`; the 3x3 filter is the
//!   box version at amount 1). Outputs are not clamped: overshoot beyond `[0, 1]` is the point.
//! - **Laplacian** `d2I/dx2 + d2I/dy2` by the 4-neighbour kernel `[[0, 1, 0], [1, -4, 1],
//!   [0, 1, 0]]` (OpenCV `Laplacian(ksize = 1)`), grey levels per pixel squared.
//! - **Laplacian of Gaussian** (D. Marr and E. Hildreth, "Theory of Edge Detection", Proc. R.
//!   Soc. Lond. B 207, 1980) as the sum of two separable filters, `G'' (x) G (y) + G (x) G'' (y)`
//!   (as `scipy.ndimage.gaussian_laplace`), with kernels sampled to radius `ceil(4 sigma)`
//!   (scipy's `truncate = 4`; the second derivative's tails are heavier than the Gaussian's).
//!   `G` is [`gaussian_kernel`] (sum 1); `G''[k] = (k^2 / sigma^4 - 1 / sigma^2) G[k]`, then
//!   corrected so that it sums to 0 and its second moment `sum k^2 G''[k]` is 2: a constant gives
//!   exactly 0 and `x^2` exactly 2, whatever the truncation.
//!
//! **Borders.** Every filter reads outside through a [`Border`] mode (reflect-101 by default,
//! OpenCV's `BORDER_DEFAULT`).

use super::filter::{Kernel, box_filter, correlate, correlate_separable, gaussian_blur, gaussian_kernel};
use super::gray::{Border, GrayImage};

/// The course's sharpening filter `2 I - box_3x3(I)` (kernel `2 * identity - ones(3, 3) / 9`),
/// grey levels, not clamped.
pub fn sharpen_3x3(image: &GrayImage, border: Border) -> GrayImage {
    let mean = box_filter(image, 1, border);
    combine(image, &mean, |i, m| 2.0 * i - m)
}

/// Parameters of [`unsharp_mask`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UnsharpOptions {
    /// Standard deviation of the Gaussian that makes the blurred mask, pixels. Default 1
    /// (scikit-image `unsharp_mask(radius = 1)`). `<= 0` (or NaN) leaves the image unchanged.
    pub sigma_px: f32,
    /// Gain on the detail `I - G * I`, unitless. Default 1 (scikit-image's default).
    pub amount: f32,
    /// What the blur reads outside the image. Default [`Border::Reflect101`].
    pub border: Border,
}

impl Default for UnsharpOptions {
    fn default() -> Self {
        Self {
            sigma_px: 1.0,
            amount: 1.0,
            border: Border::Reflect101,
        }
    }
}

/// Unsharp masking `I + amount * (I - G_sigma * I)`, grey levels, not clamped.
pub fn unsharp_mask(image: &GrayImage, options: &UnsharpOptions) -> GrayImage {
    if options.sigma_px.is_nan() || options.sigma_px <= 0.0 {
        return image.clone();
    }
    let blurred = gaussian_blur(image, options.sigma_px, options.border);
    let amount = options.amount;
    combine(image, &blurred, |i, b| i + amount * (i - b))
}

/// The 4-neighbour Laplacian `I(x-1, y) + I(x+1, y) + I(x, y-1) + I(x, y+1) - 4 I(x, y)`
/// (OpenCV `Laplacian(ksize = 1)`), grey levels per pixel squared.
pub fn laplacian(image: &GrayImage, border: Border) -> GrayImage {
    let kernel = Kernel::from_rows(&[&[0.0, 1.0, 0.0], &[1.0, -4.0, 1.0], &[0.0, 1.0, 0.0]]);
    correlate(image, &kernel, border)
}

/// Parameters of [`laplacian_of_gaussian`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LogOptions {
    /// Standard deviation of the Gaussian, pixels. Default 1. `<= 0` (or NaN) gives the plain
    /// 4-neighbour [`laplacian`] (the `sigma -> 0` limit).
    pub sigma_px: f32,
    /// Multiply by `sigma^2` (T. Lindeberg's scale normalisation, "Feature Detection with
    /// Automatic Scale Selection", IJCV 30(2), 1998): a blob of standard deviation `s` then gives
    /// its strongest response at `sigma = s`. Default false.
    pub scale_normalised: bool,
    /// What the filter reads outside the image. Default [`Border::Reflect101`].
    pub border: Border,
}

impl Default for LogOptions {
    fn default() -> Self {
        Self {
            sigma_px: 1.0,
            scale_normalised: false,
            border: Border::Reflect101,
        }
    }
}

/// The sampled 1D kernels of the Laplacian of Gaussian for `sigma_px > 0`: the Gaussian (sum 1)
/// and its second derivative (sum 0, second moment `sum k^2 d2[k] = 2`), both at
/// `k = -R..=R` with `R = ceil(4 sigma)`.
pub fn log_kernels(sigma_px: f32) -> (Vec<f32>, Vec<f32>) {
    let radius = ((4.0 * sigma_px).ceil() as usize).max(1);
    let gaussian = gaussian_kernel(sigma_px, radius);
    let s2 = (sigma_px as f64).powi(2);
    let offsets = || (-(radius as isize)..=radius as isize).map(|k| k as f64);
    let raw: Vec<f64> = offsets()
        .zip(&gaussian)
        .map(|(k, &g)| (k * k / (s2 * s2) - 1.0 / s2) * g as f64)
        .collect();
    // Remove the truncation's leftover mean (as a multiple of the Gaussian, which keeps the
    // shape), then fix the second moment to exactly 2.
    let mean: f64 = raw.iter().sum();
    let zero_sum: Vec<f64> = raw.iter().zip(&gaussian).map(|(d, &g)| d - mean * g as f64).collect();
    let moment: f64 = offsets().zip(&zero_sum).map(|(k, d)| k * k * d).sum();
    let second = zero_sum.iter().map(|d| (d * 2.0 / moment) as f32).collect();
    (gaussian, second)
}

/// The Laplacian of the Gaussian-blurred image, `(G'' (x) G (y) + G (x) G'' (y)) * I`, grey
/// levels per pixel squared (times `sigma^2` when scale-normalised). Negative on bright blobs.
pub fn laplacian_of_gaussian(image: &GrayImage, options: &LogOptions) -> GrayImage {
    let sigma = options.sigma_px;
    if !sigma.is_finite() || sigma <= 0.0 {
        return laplacian(image, options.border);
    }
    let (g, d2) = log_kernels(sigma);
    let xx = correlate_separable(image, &d2, &g, options.border);
    let yy = correlate_separable(image, &g, &d2, options.border);
    let scale = if options.scale_normalised { sigma * sigma } else { 1.0 };
    combine(&xx, &yy, |a, b| scale * (a + b))
}

/// `f(a, b)` pixel by pixel (same-size images).
fn combine(a: &GrayImage, b: &GrayImage, f: impl Fn(f32, f32) -> f32) -> GrayImage {
    GrayImage::from_vec(
        a.width,
        a.height,
        a.data.iter().zip(&b.data).map(|(&x, &y)| f(x, y)).collect(),
    )
}

#[cfg(test)]
#[path = "sharpen_tests.rs"]
mod tests;
