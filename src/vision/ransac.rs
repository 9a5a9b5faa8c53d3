//! RANSAC, random sample consensus (Fischler & Bolles, "Random Sample Consensus: A Paradigm
//! for Model Fitting with Applications to Image Analysis and Automated Cartography", CACM
//! 1981), over any [`Model`], with the adaptive number of samples of Hartley & Zisserman,
//! *Multiple View Geometry* (2nd ed.), algorithm 4.5, and the course notes, section 5.1:
//!
//! - draw `s` (the minimal sample size) data uniformly at random without repetition, fit a
//!   model, count the data whose residual is below the threshold `t` (the inliers);
//! - keep the model with most inliers (ties: the smaller sum of inlier residuals);
//! - stop after `N = log(1 - p) / log(1 - (1 - e)^s)` samples, `p` the confidence and `e` the
//!   outlier ratio, updated from the best inlier ratio seen so far (the notes: start from the
//!   worst case and adapt as more inliers are found; here the worst case is `e = 1`, i.e. `N`
//!   starts at `max_iterations`);
//! - refit the model to all inliers and recount, repeating (at most 5 times) while the inlier
//!   set changes without shrinking; a refit that would lose inliers is not taken.
//!
//! Models provided: [`Line`] (`s = 2`, perpendicular distance, total-least-squares refit),
//! [`Affine2`] (`s = 3`) and [`Homography`] (`s = 4`, normalised DLT), the last two on
//! [`PointMatch`]es with the forward transfer error `|T(src) - dst|`, px. Deterministic: the
//! samples come from [`RandomStream::seeded`] with the options' seed. No image is read: no
//! borders.

use glam::DVec2;

use super::fit::{Line, fit_affine, fit_line_total_least_squares};
use crate::geometry::{Affine2, Homography};
use crate::random::RandomStream;

/// A model RANSAC can fit: a minimal-sample fit, a refit to many data and a residual.
pub trait Model: Sized {
    /// One datum (a point, a correspondence).
    type Datum;
    /// `s`: the number of data a minimal sample holds.
    const SAMPLE_SIZE: usize;
    /// The model through the `SAMPLE_SIZE` data `data[i]`, `i` in `sample`; `None` when the
    /// sample is degenerate.
    fn fit_minimal(data: &[Self::Datum], sample: &[usize]) -> Option<Self>;
    /// The least-squares model of the data `data[i]`, `i` in `inliers` (at least
    /// `SAMPLE_SIZE` of them); `None` when they are degenerate.
    fn refit(data: &[Self::Datum], inliers: &[usize]) -> Option<Self>;
    /// The residual of one datum, in the units of [`RansacOptions::threshold`] (non-negative;
    /// NaN or infinity count as outliers).
    fn residual(&self, datum: &Self::Datum) -> f64;
}

/// RANSAC parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct RansacOptions {
    /// `t`: a datum is an inlier when its residual is below this, in the model's residual
    /// unit (px for the provided models). Default 3.0 px (OpenCV `findHomography`'s
    /// `ransacReprojThreshold`); choose about `sqrt(chi2_p(dof)) sigma`, e.g. `1.96 sigma` for a
    /// line's distance (1 dof) or `2.45 sigma` for a 2D transfer error (2 dof) at 95 %.
    pub threshold: f64,
    /// `p`: the probability that at least one sample is outlier-free. Default 0.99 (the notes).
    pub confidence: f64,
    /// Upper bound on the samples drawn. Default 2000 (OpenCV `findHomography`'s `maxIters`).
    pub max_iterations: usize,
    /// Accept a model only with at least this many inliers (the notes' `d`); the minimal
    /// sample size is always required. Default 0.
    pub min_inliers: usize,
    /// Seed of the [`RandomStream::seeded`] stream that draws the samples. Default 0.
    pub seed: u64,
}

impl Default for RansacOptions {
    fn default() -> Self {
        Self {
            threshold: 3.0,
            confidence: 0.99,
            max_iterations: 2000,
            min_inliers: 0,
            seed: 0,
        }
    }
}

/// What [`ransac`] found.
#[derive(Clone, Debug, PartialEq)]
pub struct RansacResult<M> {
    /// The model refitted to its inliers (the minimal-sample model if every refit failed).
    pub model: M,
    /// `inliers[i]`: whether datum `i`'s residual under `model` is below the threshold.
    pub inliers: Vec<bool>,
    /// The number of `true` entries in `inliers`.
    pub inlier_count: usize,
    /// Samples drawn.
    pub iterations: usize,
    /// The final `N` of [`required_iterations`] from the best sample's inlier ratio (capped at
    /// `max_iterations`); the loop stopped once `iterations` reached it (a late better sample
    /// can lower it below the samples already drawn).
    pub required_iterations: usize,
}

/// `N = ceil(log(1 - p) / log(1 - (1 - e)^s))` (notes, section 5.1): the samples of size
/// `sample_size` needed so that with probability `confidence` at least one holds no outlier
/// when a fraction `outlier_ratio` of the data are outliers. At least 1; `usize::MAX` when no
/// finite number suffices (`e = 1` or `p = 1`) or the input is NaN.
pub fn required_iterations(outlier_ratio: f64, sample_size: usize, confidence: f64) -> usize {
    if outlier_ratio.is_nan() || confidence.is_nan() {
        return usize::MAX;
    }
    let clean = (1.0 - outlier_ratio.clamp(0.0, 1.0)).powi(sample_size as i32);
    if clean >= 1.0 || confidence <= 0.0 {
        return 1;
    }
    let n = (1.0 - confidence.min(1.0)).ln() / (1.0 - clean).ln();
    if n.is_finite() {
        (n.ceil() as usize).max(1)
    } else {
        usize::MAX
    }
}

/// Runs RANSAC on `data`. `None` when there are fewer data than the sample size or
/// `max(min_inliers, SAMPLE_SIZE)`, the threshold is not positive, or no sample gave a model
/// with enough inliers.
pub fn ransac<M: Model>(data: &[M::Datum], options: &RansacOptions) -> Option<RansacResult<M>> {
    let s = M::SAMPLE_SIZE;
    let n = data.len();
    let need = options.min_inliers.max(s);
    if s == 0 || n < need || options.threshold.is_nan() || options.threshold <= 0.0 {
        return None;
    }
    let mut rng = RandomStream::seeded(options.seed);
    let mut sample = vec![0usize; s];
    let mut best: Option<(M, usize, f64)> = None;
    let mut required = options.max_iterations;
    let mut iterations = 0;
    while iterations < required {
        iterations += 1;
        draw_sample(&mut rng, n, &mut sample);
        let Some(model) = M::fit_minimal(data, &sample) else {
            continue;
        };
        let (count, cost) = score(&model, data, options.threshold);
        let better = match &best {
            None => count >= need,
            Some((_, c, e)) => count > *c || (count == *c && cost < *e),
        };
        if better {
            let inlier_ratio = count as f64 / n as f64;
            required = required_iterations(1.0 - inlier_ratio, s, options.confidence).min(options.max_iterations);
            best = Some((model, count, cost));
        }
    }
    let (mut model, mut count, _) = best?;
    let mut inliers = inlier_mask(&model, data, options.threshold);
    for _ in 0..5 {
        let index: Vec<usize> = (0..n).filter(|&i| inliers[i]).collect();
        let Some(refined) = M::refit(data, &index) else {
            break;
        };
        let mask = inlier_mask(&refined, data, options.threshold);
        let refined_count = mask.iter().filter(|&&b| b).count();
        if refined_count < count {
            break;
        }
        let grew = refined_count > count || mask != inliers;
        (model, count, inliers) = (refined, refined_count, mask);
        if !grew {
            break;
        }
    }
    Some(RansacResult {
        model,
        inliers,
        inlier_count: count,
        iterations,
        required_iterations: required,
    })
}

/// Fills `sample` with distinct uniform indices in `0..n` (rejection of repeats; `n >= s`).
fn draw_sample(rng: &mut RandomStream, n: usize, sample: &mut [usize]) {
    for k in 0..sample.len() {
        loop {
            let i = rng.below(n);
            if !sample[..k].contains(&i) {
                sample[k] = i;
                break;
            }
        }
    }
}

/// Inlier count and the sum of inlier residuals.
fn score<M: Model>(model: &M, data: &[M::Datum], threshold: f64) -> (usize, f64) {
    data.iter().fold((0, 0.0), |(c, e), d| {
        let r = model.residual(d);
        if r < threshold { (c + 1, e + r) } else { (c, e) }
    })
}

fn inlier_mask<M: Model>(model: &M, data: &[M::Datum], threshold: f64) -> Vec<bool> {
    data.iter().map(|d| model.residual(d) < threshold).collect()
}

/// A correspondence between a source and a destination point, px.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointMatch {
    /// The point in the source image, px.
    pub src: DVec2,
    /// Its match in the destination image, px.
    pub dst: DVec2,
}

impl Model for Line {
    type Datum = DVec2;
    const SAMPLE_SIZE: usize = 2;

    /// The line through the two points.
    fn fit_minimal(data: &[DVec2], sample: &[usize]) -> Option<Self> {
        Line::through(data[sample[0]], data[sample[1]])
    }

    /// Total least squares ([`fit_line_total_least_squares`]).
    fn refit(data: &[DVec2], inliers: &[usize]) -> Option<Self> {
        let pts: Vec<DVec2> = inliers.iter().map(|&i| data[i]).collect();
        fit_line_total_least_squares(&pts)
    }

    /// Perpendicular distance, px.
    fn residual(&self, p: &DVec2) -> f64 {
        self.distance(*p)
    }
}

type PointLists = (Vec<DVec2>, Vec<DVec2>);

/// The source and destination points of `data[i]`, `i` in `index`.
fn split(data: &[PointMatch], index: &[usize]) -> PointLists {
    index.iter().map(|&i| (data[i].src, data[i].dst)).unzip()
}

/// Whether three points are collinear within `1e-9` of their spread (relative area).
fn collinear(p: DVec2, q: DVec2, r: DVec2) -> bool {
    let (ux, uy, vx, vy) = (q.x - p.x, q.y - p.y, r.x - p.x, r.y - p.y);
    let cross = ux * vy - uy * vx;
    cross.is_nan() || cross.abs() <= 1e-9 * (ux * ux + uy * uy + vx * vx + vy * vy)
}

impl Model for Affine2 {
    type Datum = PointMatch;
    const SAMPLE_SIZE: usize = 3;

    /// The exact affine map of three correspondences ([`fit_affine`]).
    fn fit_minimal(data: &[PointMatch], sample: &[usize]) -> Option<Self> {
        let (src, dst) = split(data, sample);
        fit_affine(&src, &dst)
    }

    /// Least squares over the inliers ([`fit_affine`]).
    fn refit(data: &[PointMatch], inliers: &[usize]) -> Option<Self> {
        Self::fit_minimal(data, inliers)
    }

    /// Forward transfer error `|A src - dst|`, px.
    fn residual(&self, m: &PointMatch) -> f64 {
        let q = self.apply(m.src);
        (q.x - m.dst.x).hypot(q.y - m.dst.y)
    }
}

impl Model for Homography {
    type Datum = PointMatch;
    const SAMPLE_SIZE: usize = 4;

    /// The exact homography of four correspondences (normalised DLT), `None` when three of the
    /// four source or destination points are collinear (relative area below `1e-9`), as
    /// OpenCV's `findHomography` rejects such samples.
    fn fit_minimal(data: &[PointMatch], sample: &[usize]) -> Option<Self> {
        let (src, dst) = split(data, sample);
        for pts in [&src, &dst] {
            for skip in 0..4 {
                let t: Vec<DVec2> = (0..4).filter(|&k| k != skip).map(|k| pts[k]).collect();
                if collinear(t[0], t[1], t[2]) {
                    return None;
                }
            }
        }
        Homography::from_dlt(&src, &dst)
    }

    /// Normalised DLT over the inliers ([`Homography::from_dlt`]).
    fn refit(data: &[PointMatch], inliers: &[usize]) -> Option<Self> {
        let (src, dst) = split(data, inliers);
        Homography::from_dlt(&src, &dst)
    }

    /// Forward transfer error `|H src - dst|`, px (one-sided, the error in the destination
    /// image, as OpenCV's `findHomography` scores); infinity where `H src` is not finite.
    fn residual(&self, m: &PointMatch) -> f64 {
        match self.apply_guarded(m.src) {
            Some(q) => (q.x - m.dst.x).hypot(q.y - m.dst.y),
            None => f64::INFINITY,
        }
    }
}

#[cfg(test)]
#[path = "ransac_tests.rs"]
mod tests;
