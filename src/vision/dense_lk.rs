//! Pyramidal dense Lucas-Kanade optical flow: the Lucas-Kanade system of
//! [`crate::vision::lucas_kanade`] (Lucas & Kanade, IJCAI 1981) solved at every pixel with a
//! Gaussian window, coarse to fine as in J.-Y. Bouguet's pyramidal formulation ("Pyramidal
//! Implementation of the Lucas Kanade Feature Tracker", Intel, 2000), with image B warped by
//! the current flow at each iteration (the course notes' section 6, dense form).
//!
//! At every pixel `x` of a level, with `w` the Gaussian window of standard deviation
//! [`DenseLkOptions::window_sigma_px`] (weights summing to 1) and `(Ix, Iy)` the
//! central-difference gradients of A (grey levels per pixel, computed once per level):
//!
//! ```text
//! M(y)  = [Ix^2, Ix Iy; Ix Iy, Iy^2](y),   G(x) = sum_y w(y - x) M(y)   (second moments)
//! It(y) = B(y + d(y)) - A(y)                                            (B warped by d)
//! d(x) <- G(x)^-1 sum_y w(y - x) (M(y) d(y) - [Ix, Iy](y) It(y))
//! ```
//!
//! The last line is the Lucas-Kanade step `d(x) + G^-1 sum w grad (A - B(y + d(x)))` with
//! B's value at `y + d(x)` taken from the warped image, `B(y + d(y))`, corrected to first
//! order for the flow's change across the window, `grad . (d(x) - d(y))`. Without that
//! correction (the plain `d <- d - G^-1 sum w grad It`) the per-pixel flows inside a window
//! do not agree with the window's constant-flow model, and the high spatial frequencies of
//! the error grow from iteration to iteration. For a constant true flow the step is exact
//! to first order whatever the current `d`.
//!
//! Each sum is a whole-image separable Gaussian filter of a product image
//! ([`crate::vision::filter::gaussian_blur`]), so the cost per iteration is a warp and two
//! filters, not a loop over windows. B is warped by the current `d` (bilinear, edges
//! replicated, [`FlowField::warp_back`]) before every iteration. `G` is built from A's
//! gradients once per level (Bouguet's inverse form).
//!
//! **Pyramid**: [`DenseLkOptions::levels`] Gaussian levels ([`gaussian_pyramid`]); the
//! coarsest starts from zero flow, each finer level from the coarser flow upsampled
//! ([`FlowField::upsample_to`]: positions and values doubled). The window sigma is the same
//! in each level's pixels, so it covers twice the level-0 area one level up.
//!
//! **Ill-conditioned pixels** (aperture problem, flat regions): where the smaller eigenvalue
//! of `G` (already a weighted mean, (grey/px)^2, grey levels in `[0, 1]`) is below
//! [`DenseLkOptions::min_eigenvalue`], the pixel gets no update at that level. After the
//! level's iterations it takes the normalised-convolution average of the well-conditioned
//! flow around it (Gaussian weights of sigma `2 * window_sigma_px` on the well-conditioned
//! mask, Knutsson & Westin 1993) where that mask's weighted coverage is at least
//! [`FILL_MIN_COVERAGE`]; otherwise it keeps the flow carried up from the coarser level (zero
//! at the coarsest).
//!
//! Deterministic: every pixel is computed independently (rayon over rows), so results do not
//! depend on the thread count.

use rayon::prelude::*;

use super::filter::{gaussian_blur, gradient_central};
use super::flow_field::FlowField;
use super::gray::{Border, GrayImage};
use super::pyramid::{PyramidOptions, gaussian_pyramid};

/// Least weighted coverage of well-conditioned pixels (the Gaussian-blurred 0/1 mask) for
/// an ill-conditioned pixel to take their average flow: 1 %, so at least a few
/// well-conditioned pixels lie within about two fill sigmas.
pub const FILL_MIN_COVERAGE: f32 = 0.01;

/// Options of [`dense_lucas_kanade`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DenseLkOptions {
    /// Pyramid levels including the full-resolution one. Default `4` (down to 1/8 scale:
    /// motions up to roughly `2^3 * 2 = 16` px converge). `0` is read as 1.
    pub levels: usize,
    /// Standard deviation of the Gaussian window, pixels of each level. Default `3.0` (a
    /// kernel of `2 * 9 + 1 = 19` taps; its weight has the spread of a 10 x 10 box window,
    /// between the 5 x 5 and 15 x 15 windows Bouguet suggests).
    pub window_sigma_px: f32,
    /// Warp-and-solve iterations per level. Default `3`: each is a Gauss-Newton step, and on
    /// a smooth texture the mean error stops changing (to 1e-3 px) after the second.
    pub iterations: usize,
    /// A pixel is ill-conditioned when the smaller eigenvalue of its window's `G` (a weighted
    /// mean of gradient products) is below this, (grey/px)^2. Default `1e-4`, the value of
    /// [`crate::vision::lucas_kanade::LucasKanadeOptions::min_eigenvalue`] (a `0.01` grey/px
    /// ramp along the weakest direction).
    pub min_eigenvalue: f32,
}

impl Default for DenseLkOptions {
    fn default() -> Self {
        Self {
            levels: 4,
            window_sigma_px: 3.0,
            iterations: 3,
            min_eigenvalue: 1e-4,
        }
    }
}

/// The flow and, at full resolution, the conditioning of every pixel.
#[derive(Clone, Debug, PartialEq)]
pub struct DenseLk {
    /// Flow from A to B, pixels ([`FlowField`]'s convention).
    pub flow: FlowField,
    /// The smaller eigenvalue of each level-0 pixel's window matrix `G`, (grey/px)^2.
    pub min_eigenvalue: Vec<f32>,
}

/// Dense pyramidal Lucas-Kanade flow from `a` to `b` (see the module). Images of different
/// sizes, or an empty image, give a zero field of `a`'s size.
pub fn dense_lucas_kanade(a: &GrayImage, b: &GrayImage, options: &DenseLkOptions) -> FlowField {
    dense_lucas_kanade_detailed(a, b, options).flow
}

/// [`dense_lucas_kanade`] with the level-0 minimum eigenvalues.
pub fn dense_lucas_kanade_detailed(a: &GrayImage, b: &GrayImage, options: &DenseLkOptions) -> DenseLk {
    let (w, h) = (a.width, a.height);
    if (w, h) != (b.width, b.height) || a.data.is_empty() {
        return DenseLk {
            flow: FlowField::zeros(w, h),
            min_eigenvalue: vec![0.0; w * h],
        };
    }
    let pyr_opts = PyramidOptions {
        levels: options.levels.max(1),
        border: Border::Reflect101,
    };
    let pa = gaussian_pyramid(a, &pyr_opts);
    let pb = gaussian_pyramid(b, &pyr_opts);
    let coarsest = &pa[pa.len() - 1];
    let mut flow = FlowField::zeros(coarsest.width, coarsest.height);
    let mut eig = Vec::new();
    for level in (0..pa.len()).rev() {
        let (la, lb) = (&pa[level], &pb[level]);
        if (flow.width, flow.height) != (la.width, la.height) {
            flow = flow
                .upsample_to(la.width, la.height)
                .unwrap_or_else(|| FlowField::zeros(la.width, la.height));
        }
        eig = refine_level(la, lb, &mut flow, options);
    }
    DenseLk {
        flow,
        min_eigenvalue: eig,
    }
}

/// The iterations of one level; returns each pixel's smaller eigenvalue of `G`.
fn refine_level(a: &GrayImage, b: &GrayImage, flow: &mut FlowField, options: &DenseLkOptions) -> Vec<f32> {
    let sigma = options.window_sigma_px.max(0.0);
    let blur = |img: GrayImage| gaussian_blur(&img, sigma, Border::Reflect101);
    let (gx, gy) = gradient_central(a, Border::Replicate);
    let product = |p: &GrayImage, q: &GrayImage| {
        GrayImage::from_vec(
            p.width,
            p.height,
            p.data.iter().zip(&q.data).map(|(x, y)| x * y).collect(),
        )
    };
    let (mxx, mxy, myy) = (product(&gx, &gx), product(&gx, &gy), product(&gy, &gy));
    let (gxx, gxy, gyy) = (blur(mxx.clone()), blur(mxy.clone()), blur(myy.clone()));
    // Smaller eigenvalue of [a, b; b, c]: (a + c)/2 - sqrt(((a - c)/2)^2 + b^2).
    let eig: Vec<f32> = (0..gxx.data.len())
        .into_par_iter()
        .map(|i| {
            let (p, q, r) = (gxx.data[i], gxy.data[i], gyy.data[i]);
            0.5 * (p + r) - (0.25 * (p - r) * (p - r) + q * q).sqrt()
        })
        .collect();
    let ok: Vec<bool> = eig.iter().map(|&e| e >= options.min_eigenvalue).collect();
    let (width, height) = (a.width, a.height);
    for _ in 0..options.iterations {
        let warped = flow.warp_back(b);
        // Per pixel y: M(y) d(y) - grad(y) It(y), the window's right-hand side before the sum.
        let mut rx = GrayImage::new(width, height);
        let mut ry = GrayImage::new(width, height);
        rx.data
            .par_chunks_mut(width)
            .zip(ry.data.par_chunks_mut(width))
            .enumerate()
            .for_each(|(y, (ox, oy))| {
                for x in 0..width {
                    let i = y * width + x;
                    let it = warped.data[i] - a.data[i];
                    let (u, v) = (flow.du[i], flow.dv[i]);
                    ox[x] = mxx.data[i] * u + mxy.data[i] * v - gx.data[i] * it;
                    oy[x] = mxy.data[i] * u + myy.data[i] * v - gy.data[i] * it;
                }
            });
        let (sx, sy) = (blur(rx), blur(ry));
        flow.du
            .par_chunks_mut(width)
            .zip(flow.dv.par_chunks_mut(width))
            .enumerate()
            .for_each(|(y, (ru, rv))| {
                for x in 0..width {
                    let i = y * width + x;
                    if !ok[i] {
                        continue;
                    }
                    let (p, q, r) = (gxx.data[i], gxy.data[i], gyy.data[i]);
                    let det = p * r - q * q;
                    if det <= 0.0 || !det.is_finite() {
                        continue;
                    }
                    // d <- G^-1 sum w (M d - grad It).
                    let (u, v) = (sx.data[i], sy.data[i]);
                    ru[x] = (r * u - q * v) / det;
                    rv[x] = (p * v - q * u) / det;
                }
            });
    }
    fill_ill_conditioned(flow, &ok, 2.0 * sigma);
    eig
}

/// Replaces the flow of the pixels not `ok` by the normalised-convolution average of the `ok`
/// pixels' flow (Gaussian of `sigma_px`) where the coverage reaches [`FILL_MIN_COVERAGE`].
fn fill_ill_conditioned(flow: &mut FlowField, ok: &[bool], sigma_px: f32) {
    if ok.iter().all(|&o| o) {
        return;
    }
    let (w, h) = (flow.width, flow.height);
    let mask = GrayImage::from_vec(w, h, ok.iter().map(|&o| if o { 1.0 } else { 0.0 }).collect());
    let masked = |plane: &[f32]| {
        GrayImage::from_vec(
            w,
            h,
            plane.iter().zip(ok).map(|(&p, &o)| if o { p } else { 0.0 }).collect(),
        )
    };
    let coverage = gaussian_blur(&mask, sigma_px, Border::Reflect101);
    let su = gaussian_blur(&masked(&flow.du), sigma_px, Border::Reflect101);
    let sv = gaussian_blur(&masked(&flow.dv), sigma_px, Border::Reflect101);
    for (i, &good) in ok.iter().enumerate() {
        let c = coverage.data[i];
        if !good && c >= FILL_MIN_COVERAGE {
            flow.du[i] = su.data[i] / c;
            flow.dv[i] = sv.data[i] / c;
        }
    }
}

#[cfg(test)]
#[path = "dense_lk_tests.rs"]
pub(crate) mod tests;
