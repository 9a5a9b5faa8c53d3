//! Horn-Schunck optical flow (B. K. P. Horn and B. G. Schunck, "Determining Optical Flow",
//! Artificial Intelligence 17, 1981), the course's global method, coarse to fine with warping.
//!
//! The flow `(u, v)` minimises `sum (Ix u + Iy v + It)^2 + alpha^2 (|grad u|^2 + |grad v|^2)`
//! over the image. Its Euler-Lagrange equations are solved by the paper's iteration (its
//! equation 12, a Jacobi step):
//!
//! ```text
//! u <- u_bar - Ix (Ix u_bar + Iy v_bar + It) / (alpha^2 + Ix^2 + Iy^2)
//! v <- v_bar - Iy (Ix u_bar + Iy v_bar + It) / (alpha^2 + Ix^2 + Iy^2)
//! ```
//!
//! with the paper's neighbourhood average `u_bar`: weight 1/6 on the four edge neighbours and
//! 1/12 on the four diagonal ones (its figure 2), edges replicated (zero normal derivative at
//! the image border, the natural boundary condition).
//!
//! **Derivatives**: central differences `[-1, 0, 1] / 2` (grey levels per pixel) of A and of
//! B, B's sampled at the warped positions `x + u0` (B's gradient images warped, as in Sun,
//! Roth & Black's code, not the gradient of the warped image), averaged; and `It = B_warped - A`; not the paper's 2x2x2 cube average,
//! which estimates them at the cube's centre, half a pixel off the field's pixel centres
//! (a shift that matters once B is warped by a non-constant flow).
//!
//! **Coarse to fine with warping** (as in Brox et al., ECCV 2004, and Sun, Roth & Black, CVPR
//! 2010): on each of [`HornSchunckOptions::levels`] Gaussian-pyramid levels, starting from the
//! coarser flow upsampled ([`FlowField::upsample_to`]), [`HornSchunckOptions::warps`] times:
//! warp B by the current flow `(u0, v0)` (bilinear, [`FlowField::warp_back`]), linearise
//! brightness constancy about it, `Ix (u - u0) + Iy (v - v0) + It = 0`, and run the Jacobi
//! iteration on the total flow `(u, v)` (so smoothness applies to the whole flow, not the
//! increment) with `It` replaced by `It - Ix u0 - Iy v0`. Large motions (several pixels)
//! become sub-pixel at the coarse levels, where the linearisation holds.
//!
//! **Border**: where `x + u0` falls outside B the warped value is B's replicated edge, which
//! does not follow the flow; those pixels get no data term (`u = u_bar`), otherwise every warp
//! pushes their flow further out.
//!
//! **Convergence**: the Jacobi loop of a warp stops when the largest change of `u` or `v`
//! over the image in one iteration is below [`HornSchunckOptions::epsilon_px`], or after
//! [`HornSchunckOptions::max_iterations`].
//!
//! **Textureless regions**: where `Ix = Iy = 0` the update is `u = u_bar`: the flow is filled
//! in from the neighbours (the paper's section 9), which the coarse levels speed up.
//!
//! Deterministic (each Jacobi step reads only the previous iterate; rayon over rows).

use rayon::prelude::*;

use super::filter::gradient_central;
use super::flow_field::FlowField;
use super::gray::{Border, GrayImage};
use super::pyramid::{PyramidOptions, gaussian_pyramid};

/// Options of [`horn_schunck`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HornSchunckOptions {
    /// Smoothness weight `alpha`, grey levels per pixel (grey levels in `[0, 1]`): `alpha^2`
    /// is compared with `Ix^2 + Iy^2`. Default `0.05`: `alpha^2 = 0.0025` is about the mean
    /// squared gradient of a moderately textured image (0.12 grey standard deviation at
    /// ~16 px wavelengths: `(0.12 * 2 pi / 16)^2 = 0.0023`), so data and smoothness weigh
    /// alike on texture and smoothness dominates on weaker gradients. Much smaller values
    /// (0.02) let the data term's noise through and the warps then diverge (outliers of tens
    /// of pixels on the 128 x 96 test textures).
    pub alpha: f32,
    /// Pyramid levels including the full-resolution one. Default `4` (down to 1/8 scale, so
    /// motions of about 8 to 16 px become 1 to 2 px at the coarsest). `0` is read as 1.
    pub levels: usize,
    /// Warps (re-linearisations) per level. Default `3`.
    pub warps: usize,
    /// At most this many Jacobi iterations per warp. Default `200`.
    pub max_iterations: usize,
    /// A warp's iteration stops when no `u` or `v` changed by more than this in one
    /// iteration, pixels of the level. Default `1e-3`.
    pub epsilon_px: f32,
}

impl Default for HornSchunckOptions {
    fn default() -> Self {
        Self {
            alpha: 0.05,
            levels: 4,
            warps: 3,
            max_iterations: 200,
            epsilon_px: 1e-3,
        }
    }
}

/// Horn-Schunck flow from `a` to `b` (see the module). Images of different sizes, or an empty
/// image, give a zero field of `a`'s size.
pub fn horn_schunck(a: &GrayImage, b: &GrayImage, options: &HornSchunckOptions) -> FlowField {
    let (w, h) = (a.width, a.height);
    if (w, h) != (b.width, b.height) || a.data.is_empty() {
        return FlowField::zeros(w, h);
    }
    let pyr_opts = PyramidOptions {
        levels: options.levels.max(1),
        border: Border::Reflect101,
    };
    let pa = gaussian_pyramid(a, &pyr_opts);
    let pb = gaussian_pyramid(b, &pyr_opts);
    let coarsest = &pa[pa.len() - 1];
    let mut flow = FlowField::zeros(coarsest.width, coarsest.height);
    for level in (0..pa.len()).rev() {
        let (la, lb) = (&pa[level], &pb[level]);
        if (flow.width, flow.height) != (la.width, la.height) {
            flow = flow
                .upsample_to(la.width, la.height)
                .unwrap_or_else(|| FlowField::zeros(la.width, la.height));
        }
        for _ in 0..options.warps.max(1) {
            warp_and_solve(la, lb, &mut flow, options);
        }
    }
    flow
}

/// One warp: linearise about the current flow and run the Jacobi iteration.
fn warp_and_solve(a: &GrayImage, b: &GrayImage, flow: &mut FlowField, options: &HornSchunckOptions) {
    let (w, h) = (a.width, a.height);
    let warped = flow.warp_back(b);
    let (ax, ay) = gradient_central(a, Border::Replicate);
    // B's gradient at the warped positions x + u0 (B's gradients warped), not the gradient of
    // the warped image, which carries the factor (1 + grad u0) of the current flow.
    let (gbx, gby) = gradient_central(b, Border::Replicate);
    let (bx, by) = (flow.warp_back(&gbx), flow.warp_back(&gby));
    let n = w * h;
    // Pixels whose warped position falls outside B: the warped value is the replicated edge,
    // which does not move with the flow, so the constraint there is meaningless (and each
    // warp would push the flow further out). They get no data term: u = u_bar.
    let (xmax, ymax) = ((w - 1) as f32, (h - 1) as f32);
    let inside: Vec<bool> = (0..n)
        .map(|i| {
            let (x, y) = ((i % w) as f32 + flow.du[i], (i / w) as f32 + flow.dv[i]);
            (0.0..=xmax).contains(&x) && (0.0..=ymax).contains(&y)
        })
        .collect();
    let keep = |i: usize, value: f32| if inside[i] { value } else { 0.0 };
    let ix: Vec<f32> = (0..n).map(|i| keep(i, 0.5 * (ax.data[i] + bx.data[i]))).collect();
    let iy: Vec<f32> = (0..n).map(|i| keep(i, 0.5 * (ay.data[i] + by.data[i]))).collect();
    // The constant part of the linearised constraint about (u0, v0): It - Ix u0 - Iy v0.
    let c: Vec<f32> = (0..n)
        .map(|i| keep(i, warped.data[i] - a.data[i]) - ix[i] * flow.du[i] - iy[i] * flow.dv[i])
        .collect();
    let a2 = options.alpha * options.alpha;
    let denom: Vec<f32> = (0..n).map(|i| 1.0 / (a2 + ix[i] * ix[i] + iy[i] * iy[i])).collect();
    let (mut u, mut v) = (std::mem::take(&mut flow.du), std::mem::take(&mut flow.dv));
    let (mut nu, mut nv) = (vec![0.0f32; n], vec![0.0f32; n]);
    for _ in 0..options.max_iterations {
        let change = nu
            .par_chunks_mut(w)
            .zip(nv.par_chunks_mut(w))
            .enumerate()
            .map(|(y, (ru, rv))| {
                let mut change = 0.0f32;
                for x in 0..w {
                    let i = y * w + x;
                    let (ub, vb) = (average(&u, w, h, x, y), average(&v, w, h, x, y));
                    let t = (ix[i] * ub + iy[i] * vb + c[i]) * denom[i];
                    ru[x] = ub - ix[i] * t;
                    rv[x] = vb - iy[i] * t;
                    change = change.max((ru[x] - u[i]).abs()).max((rv[x] - v[i]).abs());
                }
                change
            })
            .reduce(|| 0.0, f32::max);
        std::mem::swap(&mut u, &mut nu);
        std::mem::swap(&mut v, &mut nv);
        if change < options.epsilon_px || change.is_nan() {
            break;
        }
    }
    flow.du = u;
    flow.dv = v;
}

/// The paper's neighbourhood average at `(x, y)`: 1/6 of each edge neighbour, 1/12 of each
/// diagonal one, edges replicated.
#[inline]
fn average(p: &[f32], w: usize, h: usize, x: usize, y: usize) -> f32 {
    let (xl, xr) = (x.saturating_sub(1), (x + 1).min(w - 1));
    let (yu, yd) = (y.saturating_sub(1), (y + 1).min(h - 1));
    let at = |xx: usize, yy: usize| p[yy * w + xx];
    (at(xl, y) + at(xr, y) + at(x, yu) + at(x, yd)) / 6.0 + (at(xl, yu) + at(xr, yu) + at(xl, yd) + at(xr, yd)) / 12.0
}

#[cfg(test)]
#[path = "horn_schunck_tests.rs"]
mod tests;
