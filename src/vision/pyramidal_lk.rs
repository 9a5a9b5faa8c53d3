//! Coarse-to-fine pyramidal Lucas-Kanade point tracking (J.-Y. Bouguet, "Pyramidal
//! Implementation of the Lucas Kanade Feature Tracker: Description of the Algorithm", Intel
//! Corporation, 2000), the large-motion step of the course notes' KLT (section 6: "iterate and
//! use coarse-to-fine search to deal with larger movements").
//!
//! Both images become Gaussian pyramids ([`crate::vision::pyramid::gaussian_pyramid`],
//! OpenCV's `pyrDown` levels; level `L` pixel `(x, y)` sits at level-0 pixel `(2^L x, 2^L y)`).
//! A point `u` of A is at `u_L = u / 2^L` on level `L`. From the coarsest level `L_m` with the
//! guess `g_{L_m} = (v - u) / 2^L_m` (`v` the caller's predicted position in B, `u` itself
//! without one), each level registers its window from the guess `g_L`, giving the total
//! `g_L + d_L`, and hands down `g_{L-1} = 2 (g_L + d_L)`; the displacement is `g_0 + d_0`.
//! A motion of `D` pixels is seen as `D / 2^L_m` on the coarsest level, within reach of
//! single-level LK's linearisation.
//!
//! **Borders** (OpenCV `calcOpticalFlowPyrLK`'s behaviour): on the levels above 0 a window
//! may lie partly outside the image: only its samples inside A (for the template) and, at
//! each iteration, inside B are used
//! ([`crate::vision::lucas_kanade::lucas_kanade_replicated`]), so a point near the border,
//! whose window covers `2^L` times more of the scene there, still gets a coarse estimate; a
//! coarse level that fails anyway (ill-conditioned, out of image) adds nothing and hands its
//! guess down; one that does not converge hands down its last estimate. Level 0 follows
//! [`PyramidalLkOptions::replicate_border_at_level_0`]: by default the strict rule of
//! [`crate::vision::lucas_kanade`] (no value outside an image is read, a window leaving the
//! image is [`LkStatus::OutOfImage`]), so the final estimate never rests on invented pixels.
//! The point's status is level 0's.
//!
//! Conventions: pixels, the top-left pixel's centre at `(0, 0)`, x right, y down (DESIGN.md).
//! Points are independent and tracked in parallel (rayon); results do not depend on the
//! thread count.

use glam::Vec2;
use rayon::prelude::*;

use super::gray::{Border, GrayImage};
use super::lucas_kanade::{LkImage, LkStatus, LucasKanadeOptions, lucas_kanade_from, lucas_kanade_replicated};
use super::pyramid::{PyramidOptions, gaussian_pyramid};
use crate::error::{Error, Result};

/// Options of [`track_points`] and [`track_points_in`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PyramidalLkOptions {
    /// Pyramid levels including the full-resolution one (`L_m + 1`). Default `4` (Bouguet's
    /// `L_m = 3`, OpenCV's default `maxLevel = 3`): motions up to about `2^3` times what one
    /// level follows (some 40 px with the default 15 x 15 window). Fewer where the image is
    /// too small to halve; 0 is read as 1.
    pub levels: usize,
    /// The Lucas-Kanade options used on every level (window half size in that level's
    /// pixels, iterations, epsilon in that level's pixels, minimum eigenvalue). Default
    /// [`LucasKanadeOptions::default`] (15 x 15, 30 iterations, 0.01 px, OpenCV's criteria).
    pub lk: LucasKanadeOptions,
    /// What the pyramid's low-pass reads outside each level. Default [`Border::Reflect101`]
    /// (OpenCV's `BORDER_DEFAULT`).
    pub border: Border,
    /// Whether level 0 also accepts a window partly outside an image, using only its samples
    /// inside (OpenCV's behaviour on every level), instead of reporting
    /// [`LkStatus::OutOfImage`]. Default `false`: a track within a half window of the border
    /// ends there ([`crate::vision::klt::KltOptions::default`] sets it, as OpenCV does).
    pub replicate_border_at_level_0: bool,
}

impl Default for PyramidalLkOptions {
    fn default() -> Self {
        Self {
            levels: 4,
            lk: LucasKanadeOptions::default(),
            border: Border::Reflect101,
            replicate_border_at_level_0: false,
        }
    }
}

/// The tracking of one point from A to B.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointTrack {
    /// The point in B, pixels: the query point plus [`PointTrack::displacement`].
    pub position: Vec2,
    /// The displacement from A to B, pixels of level 0 (zero when the query point or its
    /// guess is not finite).
    pub displacement: Vec2,
    /// Level 0's status: [`LkStatus::Converged`] for a usable track.
    pub status: LkStatus,
    /// Updates computed on level 0.
    pub iterations: usize,
    /// Level 0's RMS temporal difference at the final estimate, grey levels (see
    /// [`crate::vision::lucas_kanade::LucasKanadeResult::residual`]).
    pub residual: f32,
    /// Level 0's smaller eigenvalue of `G / N`, (grey/px)^2.
    pub min_eigenvalue: f32,
    /// How many levels contributed a registration (converged or not), level 0 included.
    pub levels_used: usize,
}

/// A Gaussian pyramid prepared for Lucas-Kanade: every level with its gradients. Build one per
/// frame and reuse it for both pairs the frame belongs to.
#[derive(Clone, Debug, PartialEq)]
pub struct LkPyramid {
    /// Level 0 (full resolution) first.
    pub levels: Vec<LkImage>,
}

impl LkPyramid {
    /// The [`gaussian_pyramid`] of `image` with `options.levels` levels (0 read as 1) and
    /// `options.border`, each level's gradients computed (levels in parallel).
    pub fn new(image: &GrayImage, options: &PyramidalLkOptions) -> Self {
        let pyramid = PyramidOptions {
            levels: options.levels.max(1),
            border: options.border,
        };
        let levels = gaussian_pyramid(image, &pyramid).par_iter().map(LkImage::new).collect();
        Self { levels }
    }

    /// Level 0's width and height, pixels (`(0, 0)` for an empty pyramid).
    pub fn size(&self) -> (usize, usize) {
        self.levels.first().map_or((0, 0), |l| (l.image.width, l.image.height))
    }
}

/// Tracks `points` (pixels of `a`) into `b`: [`LkPyramid::new`] of both images, then
/// [`track_points_in`]. `guesses`, when given, are the predicted positions in B (pixels, one
/// per point, OpenCV's `OPTFLOW_USE_INITIAL_FLOW`); without them the search starts at zero
/// motion. A [`crate::error::Error::Usage`] when `guesses` and `points` differ in length.
pub fn track_points(
    a: &GrayImage,
    b: &GrayImage,
    points: &[Vec2],
    guesses: Option<&[Vec2]>,
    options: &PyramidalLkOptions,
) -> Result<Vec<PointTrack>> {
    check_guesses(points, guesses)?;
    let (pa, pb) = rayon::join(|| LkPyramid::new(a, options), || LkPyramid::new(b, options));
    track_points_in(&pa, &pb, points, guesses, options)
}

/// Tracks `points` (pixels of level 0 of `a`) into `b` over the levels both pyramids have (at
/// most `options.levels`), one result per point in order, points in parallel (each
/// independent: the output does not depend on the thread count). `guesses` as in
/// [`track_points`]; `options.levels` and `options.border` do not rebuild the pyramids.
pub fn track_points_in(
    a: &LkPyramid,
    b: &LkPyramid,
    points: &[Vec2],
    guesses: Option<&[Vec2]>,
    options: &PyramidalLkOptions,
) -> Result<Vec<PointTrack>> {
    check_guesses(points, guesses)?;
    Ok(points
        .par_iter()
        .enumerate()
        .map(|(i, &p)| track_point(a, b, p, guesses.map(|g| g[i]), options))
        .collect())
}

fn check_guesses(points: &[Vec2], guesses: Option<&[Vec2]>) -> Result<()> {
    match guesses {
        Some(g) if g.len() != points.len() => Err(Error::Usage(format!(
            "pyramidal Lucas-Kanade: {} guesses for {} points",
            g.len(),
            points.len()
        ))),
        _ => Ok(()),
    }
}

/// Bouguet's coarse-to-fine loop for one point (see the module); `guess` is the predicted
/// position in B, pixels.
pub fn track_point(
    a: &LkPyramid,
    b: &LkPyramid,
    point: Vec2,
    guess: Option<Vec2>,
    options: &PyramidalLkOptions,
) -> PointTrack {
    let levels = a.levels.len().min(b.levels.len()).min(options.levels.max(1));
    let mut track = PointTrack {
        position: point,
        displacement: Vec2::ZERO,
        status: LkStatus::OutOfImage,
        iterations: 0,
        residual: 0.0,
        min_eigenvalue: 0.0,
        levels_used: 0,
    };
    let start = guess.map_or(Vec2::ZERO, |g| g - point);
    if levels == 0 || !point.is_finite() || !start.is_finite() {
        return track;
    }
    let lk = &options.lk;
    let mut guess = start / (1u32 << (levels - 1)) as f32;
    for level in (0..levels).rev() {
        let scale = (1u32 << level) as f32;
        let (la, lb) = (&a.levels[level], &b.levels[level].image);
        let r = if level > 0 || options.replicate_border_at_level_0 {
            lucas_kanade_replicated(la, lb, point / scale, guess, lk)
        } else {
            lucas_kanade_from(la, lb, point / scale, guess, lk)
        };
        let total = match r.status {
            LkStatus::Converged | LkStatus::NotConverged => {
                track.levels_used += 1;
                r.displacement
            }
            LkStatus::IllConditioned | LkStatus::OutOfImage => guess,
        };
        if level == 0 {
            track.displacement = total;
            track.status = r.status;
            track.iterations = r.iterations;
            track.residual = r.residual;
            track.min_eigenvalue = r.min_eigenvalue;
        } else {
            guess = 2.0 * total;
        }
    }
    track.position = point + track.displacement;
    track
}

#[cfg(test)]
#[path = "pyramidal_lk_tests.rs"]
pub(crate) mod tests;
