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
mod tests {
    use super::*;

    fn impulse(n: usize) -> GrayImage {
        let mut img = GrayImage::new(n, n);
        img.set(n / 2, n / 2, 1.0);
        img
    }

    fn close(a: f32, b: f32, tol: f32) -> bool {
        (a - b).abs() <= tol
    }

    #[test]
    fn sharpen_3x3_by_hand() {
        // Impulse: centre 2 - 1/9 = 17/9, the 8 neighbours -1/9, nothing further out.
        let out = sharpen_3x3(&impulse(5), Border::Constant(0.0));
        for y in 0..5 {
            for x in 0..5 {
                let (dx, dy) = (x as i32 - 2, y as i32 - 2);
                let want = match (dx.abs().max(dy.abs()), dx == 0 && dy == 0) {
                    (0, _) => 17.0 / 9.0,
                    (1, _) => -1.0 / 9.0,
                    _ => 0.0,
                };
                assert!(close(out.get(x, y), want, 1e-6), "({x}, {y}): {}", out.get(x, y));
            }
        }
        // A step 0 | 1 (columns 0..3 dark): at x = 2 the local mean is 1/3, so 2 * 0 - 1/3;
        // at x = 3 it is 2/3, so 2 - 2/3. Differences with the local average are doubled.
        let step = GrayImage::from_fn(6, 3, |x, _| if x < 3 { 0.0 } else { 1.0 });
        let out = sharpen_3x3(&step, Border::Reflect101);
        assert!(close(out.get(2, 1), -1.0 / 3.0, 1e-6) && close(out.get(3, 1), 4.0 / 3.0, 1e-6));
        assert!(close(out.get(0, 1), 0.0, 1e-6) && close(out.get(5, 1), 1.0, 1e-6));
        // A linear ramp equals its local mean: unchanged away from the borders.
        let ramp = GrayImage::from_fn(7, 5, |x, y| 0.1 * x as f32 + 0.05 * y as f32);
        let out = sharpen_3x3(&ramp, Border::Reflect101);
        assert!(close(out.get(3, 2), ramp.get(3, 2), 1e-6));
    }

    #[test]
    fn unsharp_mask_by_hand() {
        let o = UnsharpOptions {
            sigma_px: 1.2,
            amount: 0.7,
            border: Border::Constant(0.0),
        };
        // Impulse centre: 1 + a (1 - g0^2), g0 the 1D kernel's centre weight (the 2D kernel's
        // centre is g0^2); a neighbour at (1, 0): -a g0 g1.
        let radius = crate::vision::filter::gaussian_radius(1.2);
        let g = gaussian_kernel(1.2, radius);
        let (g0, g1) = (g[radius], g[radius + 1]);
        let out = unsharp_mask(&impulse(15), &o);
        assert!(close(out.get(7, 7), 1.0 + 0.7 * (1.0 - g0 * g0), 1e-6));
        assert!(close(out.get(8, 7), -0.7 * g0 * g1, 1e-6));
        // A constant (reflecting border) and amount 0 leave the image unchanged.
        let flat = GrayImage::from_fn(9, 8, |_, _| 0.4);
        let same = unsharp_mask(&flat, &UnsharpOptions::default());
        assert!(same.data.iter().all(|&v| close(v, 0.4, 1e-6)));
        let step = GrayImage::from_fn(20, 4, |x, _| if x < 10 { 0.2 } else { 0.8 });
        let zero = UnsharpOptions {
            amount: 0.0,
            ..Default::default()
        };
        assert_eq!(unsharp_mask(&step, &zero).data, step.data);
        // A step overshoots symmetrically: as far above 0.8 on the bright side as below 0.2 on
        // the dark side (the blur of a step is odd-symmetric about it).
        let out = unsharp_mask(&step, &UnsharpOptions::default());
        let (dark, bright) = (out.get(9, 2), out.get(10, 2));
        assert!(dark < 0.2 - 0.05 && bright > 0.8 + 0.05, "{dark} {bright}");
        assert!(close(0.2 - dark, bright - 0.8, 1e-5));
    }

    #[test]
    fn laplacian_by_hand() {
        let out = laplacian(&impulse(5), Border::Constant(0.0));
        assert_eq!(out.get(2, 2), -4.0);
        assert_eq!(
            (out.get(1, 2), out.get(3, 2), out.get(2, 1), out.get(2, 3)),
            (1.0, 1.0, 1.0, 1.0)
        );
        assert_eq!((out.get(1, 1), out.get(0, 2)), (0.0, 0.0));
        // [[1, 2], [3, 5]], corner (0, 0) with reflect-101: up and down read 3, left and right
        // read 2: 3 + 3 + 2 + 2 - 4 = 6.
        let img = GrayImage::from_vec(2, 2, vec![1.0, 2.0, 3.0, 5.0]);
        assert_eq!(laplacian(&img, Border::Reflect101).get(0, 0), 6.0);
        // Replicate: 1 + 3 + 1 + 2 - 4 = 3.
        assert_eq!(laplacian(&img, Border::Replicate).get(0, 0), 3.0);
        // Second differences of quadratics are exact: x^2 -> 2, x^2 + y^2 -> 4.
        let q = GrayImage::from_fn(9, 9, |x, y| {
            ((x as f32 - 4.0).powi(2) + (y as f32 - 4.0).powi(2)) / 16.0
        });
        assert!(close(laplacian(&q, Border::Reflect101).get(3, 5), 4.0 / 16.0, 1e-6));
    }

    #[test]
    fn log_kernels_have_zero_sum_and_second_moment_two() {
        for sigma in [0.5f32, 1.0, 1.6, 3.0] {
            let (g, d2) = log_kernels(sigma);
            let r = (g.len() / 2) as f32;
            let sum: f32 = d2.iter().sum();
            let moment: f32 = d2.iter().enumerate().map(|(i, d)| (i as f32 - r).powi(2) * d).sum();
            assert!(
                sum.abs() < 1e-6 && close(moment, 2.0, 1e-5),
                "sigma {sigma}: {sum} {moment}"
            );
            assert!(close(g.iter().sum(), 1.0, 1e-6));
            // The centre of G'' is its minimum, about -1 / (sqrt(2 pi) sigma^3).
            let want = -1.0 / ((2.0 * std::f32::consts::PI).sqrt() * sigma.powi(3));
            assert!(
                sigma < 1.0 || close(d2[g.len() / 2], want, 0.05 * want.abs()),
                "sigma {sigma}"
            );
        }
    }

    #[test]
    fn log_of_constants_and_quadratics() {
        for sigma in [1.0f32, 2.0] {
            let o = LogOptions {
                sigma_px: sigma,
                ..Default::default()
            };
            let flat = laplacian_of_gaussian(&GrayImage::from_fn(30, 25, |_, _| 0.6), &o);
            // Zero-sum kernels on a constant: rounding only (~1e-7 per tap).
            assert!(flat.data.iter().all(|v| v.abs() < 1e-6), "sigma {sigma}");
            // f = (x - 30)^2 / 100, LoG = 2 / 100 wherever the kernel (radius 4 sigma) stays
            // inside (the kernels' moments make it exact); values up to 13 in f32 (ulp 1e-6)
            // leave rounding of a few 1e-7 after the zero-sum weights cancel them.
            let (w, h) = (60, 40);
            type Quadratic = fn(f32, f32) -> f32;
            let quad = |fx: Quadratic| GrayImage::from_fn(w, h, |x, y| fx(x as f32 - 30.0, y as f32 - 20.0) / 100.0);
            let r = (4.0 * sigma).ceil() as usize;
            let cases: [(Quadratic, f32); 3] =
                [(|x, _| x * x, 0.02), (|x, y| x * x + y * y, 0.04), (|x, y| x * y, 0.0)];
            for (f, want) in cases {
                let out = laplacian_of_gaussian(&quad(f), &o);
                for y in r..h - r {
                    for x in r..w - r {
                        assert!(
                            close(out.get(x, y), want, 5e-6),
                            "sigma {sigma} ({x}, {y}): {}",
                            out.get(x, y)
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn log_of_a_gaussian_blob_matches_the_continuous_answer() {
        // I = exp(-r^2 / (2 s^2)); G_sigma * I = (s^2 / t) exp(-r^2 / (2 t)), t = s^2 + sigma^2,
        // whose Laplacian at the centre is -2 s^2 / t^2. Sampling and the moment correction of
        // the truncated kernels move it by about 0.25 % at sigma = 2; allow 1 %.
        let s = 3.0f32;
        let blob = GrayImage::from_fn(41, 41, |x, y| {
            let r2 = (x as f32 - 20.0).powi(2) + (y as f32 - 20.0).powi(2);
            (-r2 / (2.0 * s * s)).exp()
        });
        let centre = |sigma: f32, scale_normalised: bool| {
            let o = LogOptions {
                sigma_px: sigma,
                scale_normalised,
                border: Border::Reflect101,
            };
            laplacian_of_gaussian(&blob, &o).get(20, 20)
        };
        let t = s * s + 4.0;
        let want = -2.0 * s * s / (t * t);
        assert!(
            close(centre(2.0, false), want, 0.01 * want.abs()),
            "{} vs {want}",
            centre(2.0, false)
        );
        // Scale selection: sigma^2 LoG is most negative at sigma = s.
        let responses: Vec<f32> = [2.0, 2.5, 3.0, 3.5, 4.0].iter().map(|&g| centre(g, true)).collect();
        let best = (0..5).min_by(|&a, &b| responses[a].total_cmp(&responses[b])).unwrap();
        assert_eq!(best, 2, "{responses:?}");
    }

    #[test]
    fn degenerate_parameters_do_not_panic() {
        let img = GrayImage::from_fn(4, 3, |x, y| (x + y) as f32 / 10.0);
        for sigma in [0.0f32, -1.0, f32::NAN] {
            let o = LogOptions {
                sigma_px: sigma,
                ..Default::default()
            };
            assert_eq!(laplacian_of_gaussian(&img, &o), laplacian(&img, Border::Reflect101));
            let u = UnsharpOptions {
                sigma_px: sigma,
                ..Default::default()
            };
            assert_eq!(unsharp_mask(&img, &u), img);
        }
        let empty = GrayImage::new(0, 0);
        assert!(sharpen_3x3(&empty, Border::Reflect101).data.is_empty());
        assert!(laplacian_of_gaussian(&empty, &LogOptions::default()).data.is_empty());
        // A LoG kernel far wider than a 1 x 1 image reads reflections and stays finite.
        let one = laplacian_of_gaussian(&GrayImage::from_fn(1, 1, |_, _| 0.5), &LogOptions::default());
        assert!(one.data[0].abs() < 1e-6);
    }
}
