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
//! samples come from [`SplitMix64`] seeded by the options. No image is read: no borders.

use super::fit::{Affine2, Homography, Line, fit_affine, fit_homography_dlt, fit_line_total_least_squares};

/// SplitMix64 (Steele, Lea & Flood, "Fast Splittable Pseudorandom Number Generators", OOPSLA
/// 2014): a tiny, fast, deterministic 64-bit generator; std only.
#[derive(Clone, Debug)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A generator whose sequence is fixed by `seed`.
    pub fn new(seed: u64) -> Self {
        Self { state: seed }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)` with 53 random bits.
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform integer in `0..n` (Lemire's multiply-shift, bias below `n / 2^64`); 0 for `n = 0`.
    pub fn below(&mut self, n: usize) -> usize {
        ((self.next_u64() as u128 * n as u128) >> 64) as usize
    }

    /// A standard normal deviate (Box-Muller).
    pub fn normal(&mut self) -> f64 {
        let u = 1.0 - self.next_f64(); // (0, 1]
        let v = self.next_f64();
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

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
    /// Seed of the [`SplitMix64`] that draws the samples. Default 0.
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
    let mut rng = SplitMix64::new(options.seed);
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
fn draw_sample(rng: &mut SplitMix64, n: usize, sample: &mut [usize]) {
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
    /// The point in the source image, `(x, y)` px.
    pub src: (f64, f64),
    /// Its match in the destination image, `(x, y)` px.
    pub dst: (f64, f64),
}

impl Model for Line {
    type Datum = (f64, f64);
    const SAMPLE_SIZE: usize = 2;

    /// The line through the two points.
    fn fit_minimal(data: &[(f64, f64)], sample: &[usize]) -> Option<Self> {
        Line::through(data[sample[0]], data[sample[1]])
    }

    /// Total least squares ([`fit_line_total_least_squares`]).
    fn refit(data: &[(f64, f64)], inliers: &[usize]) -> Option<Self> {
        let pts: Vec<(f64, f64)> = inliers.iter().map(|&i| data[i]).collect();
        fit_line_total_least_squares(&pts)
    }

    /// Perpendicular distance, px.
    fn residual(&self, p: &(f64, f64)) -> f64 {
        self.distance(p.0, p.1)
    }
}

type PointLists = (Vec<(f64, f64)>, Vec<(f64, f64)>);

/// The source and destination points of `data[i]`, `i` in `index`.
fn split(data: &[PointMatch], index: &[usize]) -> PointLists {
    index.iter().map(|&i| (data[i].src, data[i].dst)).unzip()
}

/// Whether three points are collinear within `1e-9` of their spread (relative area).
fn collinear(p: (f64, f64), q: (f64, f64), r: (f64, f64)) -> bool {
    let (ux, uy, vx, vy) = (q.0 - p.0, q.1 - p.1, r.0 - p.0, r.1 - p.1);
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
        let (u, v) = self.apply(m.src.0, m.src.1);
        (u - m.dst.0).hypot(v - m.dst.1)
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
                let t: Vec<(f64, f64)> = (0..4).filter(|&k| k != skip).map(|k| pts[k]).collect();
                if collinear(t[0], t[1], t[2]) {
                    return None;
                }
            }
        }
        fit_homography_dlt(&src, &dst)
    }

    /// Normalised DLT over the inliers ([`fit_homography_dlt`]).
    fn refit(data: &[PointMatch], inliers: &[usize]) -> Option<Self> {
        let (src, dst) = split(data, inliers);
        fit_homography_dlt(&src, &dst)
    }

    /// Forward transfer error `|H src - dst|`, px (one-sided, the error in the destination
    /// image, as OpenCV's `findHomography` scores); infinity where `H src` is not finite.
    fn residual(&self, m: &PointMatch) -> f64 {
        match self.apply(m.src.0, m.src.1) {
            Some((u, v)) => (u - m.dst.0).hypot(v - m.dst.1),
            None => f64::INFINITY,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The test line: normal angle 0.3 rad, 100 px from the origin, through a 640x480 frame.
    fn truth_line() -> Line {
        Line::from_normal_angle(0.3, 100.0)
    }

    /// 200 inliers on `truth_line` (uniform along it across the frame, Gaussian perpendicular
    /// noise `sigma`) then 200 uniform outliers in the frame: 50 % outliers.
    fn line_data(seed: u64, sigma: f64) -> Vec<(f64, f64)> {
        let l = truth_line();
        let mut rng = SplitMix64::new(seed);
        let foot = (l.a * l.d, l.b * l.d);
        let dir = (-l.b, l.a);
        let mut pts = Vec::new();
        while pts.len() < 200 {
            let s = 600.0 * rng.next_f64() - 300.0;
            let e = sigma * rng.normal();
            let p = (foot.0 + s * dir.0 + e * l.a, foot.1 + s * dir.1 + e * l.b);
            if (0.0..640.0).contains(&p.0) && (0.0..480.0).contains(&p.1) {
                pts.push(p);
            }
        }
        for _ in 0..200 {
            pts.push((640.0 * rng.next_f64(), 480.0 * rng.next_f64()));
        }
        pts
    }

    /// Angle between the lines' normals modulo pi (deg) and the offset between them measured
    /// as the distance of the truth's point nearest the frame centre from the estimate (px).
    fn line_error(est: &Line, truth: &Line) -> (f64, f64) {
        let mut dt = (est.normal_angle_rad() - truth.normal_angle_rad()).rem_euclid(std::f64::consts::PI);
        dt = dt.min(std::f64::consts::PI - dt);
        let c = (320.0, 240.0);
        let s = truth.signed_distance(c.0, c.1);
        let on_truth = (c.0 - s * truth.a, c.1 - s * truth.b);
        (dt.to_degrees(), est.distance(on_truth.0, on_truth.1))
    }

    #[test]
    fn required_iterations_is_the_notes_formula() {
        // log(0.01) / log(1 - 0.5^2) = 16.008 -> 17.
        assert_eq!(required_iterations(0.5, 2, 0.99), 17);
        // e = 0.2, s = 2: log(0.01) / log(0.36) = 4.51 -> 5; e = 0.4, s = 4: 33.2 -> 34.
        assert_eq!(required_iterations(0.2, 2, 0.99), 5);
        assert_eq!(required_iterations(0.4, 4, 0.99), 34);
        assert_eq!(required_iterations(0.0, 4, 0.99), 1);
        assert_eq!(required_iterations(1.0, 4, 0.99), usize::MAX);
        assert_eq!(required_iterations(f64::NAN, 4, 0.99), usize::MAX);
    }

    #[test]
    fn line_with_half_outliers_is_recovered() {
        // Inlier noise sigma = 0.3 px, threshold 3 sigma = 0.9 px (P(|n| < 3 sigma) = 0.997:
        // expected recall 0.997). Outliers inside the 1.8 px band: ~ 1.8 * 700 px / (640 *
        // 480) of 200 = 0.8, so precision ~ 0.996. The TLS refit on ~200 inliers spread over
        // ~600 px has angle SD sigma / (sqrt(200) * 173 px) = 1.2e-4 rad = 0.007 deg and offset
        // SD sigma / sqrt(200) = 0.02 px, so the 0.5 deg / 0.5 px bounds are loose by design;
        // the tighter 0.05 deg / 0.1 px checks are ~7 SD.
        let data = line_data(1, 0.3);
        let opts = RansacOptions {
            threshold: 0.9,
            seed: 5,
            ..Default::default()
        };
        let r = ransac::<Line>(&data, &opts).unwrap();
        let (dtheta_deg, offset_px) = line_error(&r.model, &truth_line());
        assert!(dtheta_deg < 0.5 && offset_px < 0.5, "{dtheta_deg} deg, {offset_px} px");
        assert!(dtheta_deg < 0.05 && offset_px < 0.1, "{dtheta_deg} deg, {offset_px} px");
        let true_positive = r.inliers[..200].iter().filter(|&&b| b).count() as f64;
        let precision = true_positive / r.inlier_count as f64;
        let recall = true_positive / 200.0;
        assert!(
            precision >= 0.95 && recall >= 0.95,
            "precision {precision}, recall {recall}"
        );
        // Adaptive stopping: with ~50 % inliers found, N falls to ~17 (e = 0.5, s = 2); at
        // least 45 % found (e <= 0.55) means N <= 21.
        eprintln!(
            "line: {dtheta_deg:.4} deg, {offset_px:.4} px, P {precision:.3} R {recall:.3}, iterations {} N {}",
            r.iterations, r.required_iterations
        );
        assert!(r.required_iterations <= required_iterations(0.55, 2, 0.99), "{r:?}");
        assert!(
            r.iterations >= r.required_iterations && r.iterations < 100,
            "{}",
            r.iterations
        );
    }

    #[test]
    fn line_success_rate_over_seeds_is_at_least_the_confidence() {
        // With N adapted to the best inlier ratio (a lower bound on the true 0.5 once a good
        // sample is seen), each run finds an outlier-free sample with probability >= p = 0.99.
        // Over 100 independent seeds the failures are then Binomial(100, <= 0.01):
        // P(failures >= 5) = 0.0034, so we assert at most 4 failures (>= 96 successes).
        let mut failures = 0;
        for seed in 0..100 {
            let data = line_data(1000 + seed, 0.3);
            let opts = RansacOptions {
                threshold: 0.9,
                seed,
                ..Default::default()
            };
            let ok = ransac::<Line>(&data, &opts).is_some_and(|r| {
                let (dt, off) = line_error(&r.model, &truth_line());
                dt < 0.5 && off < 0.5
            });
            failures += usize::from(!ok);
        }
        eprintln!("line failures {failures} / 100");
        assert!(failures <= 4, "{failures} failures in 100");
    }

    /// 100 matches under `truth_homography`, the first 60 with Gaussian noise sigma on the
    /// destination, the last 40 with random destinations (40 % outliers).
    fn homography_data(seed: u64, sigma: f64) -> Vec<PointMatch> {
        let h = truth_homography();
        let mut rng = SplitMix64::new(seed);
        (0..100)
            .map(|i| {
                let src = (640.0 * rng.next_f64(), 480.0 * rng.next_f64());
                let dst = if i < 60 {
                    let (u, v) = h.apply(src.0, src.1).unwrap();
                    (u + sigma * rng.normal(), v + sigma * rng.normal())
                } else {
                    (700.0 * rng.next_f64() - 30.0, 540.0 * rng.next_f64() - 30.0)
                };
                PointMatch { src, dst }
            })
            .collect()
    }

    fn truth_homography() -> Homography {
        Homography([[0.95, -0.1, 30.0], [0.07, 1.02, -15.0], [1.5e-4, -1.0e-4, 1.0]])
    }

    fn mean_corner_error(h: &Homography) -> f64 {
        let t = truth_homography();
        let corners = [(0.0, 0.0), (639.0, 0.0), (639.0, 479.0), (0.0, 479.0)];
        corners
            .iter()
            .map(|c| {
                let (a, b) = (h.apply(c.0, c.1).unwrap(), t.apply(c.0, c.1).unwrap());
                (a.0 - b.0).hypot(a.1 - b.1)
            })
            .sum::<f64>()
            / 4.0
    }

    #[test]
    fn homography_with_forty_percent_outliers_is_recovered() {
        // sigma = 0.5 px, threshold 3 sigma (2D: P(r < 3 sigma) = 1 - exp(-4.5) = 0.989). The
        // refit on ~60 inliers has RMS error sigma sqrt(8 / 120) = 0.13 px at the data and a
        // little more at the corners (extrapolation from the point spread): 0.5 px is ~3x.
        let data = homography_data(2, 0.5);
        let opts = RansacOptions {
            threshold: 1.5,
            seed: 9,
            ..Default::default()
        };
        let r = ransac::<Homography>(&data, &opts).unwrap();
        let err = mean_corner_error(&r.model);
        assert!(err < 0.5, "mean corner error {err} px");
        let tp = r.inliers[..60].iter().filter(|&&b| b).count();
        eprintln!(
            "homography: corner error {err:.4} px, tp {tp}, inliers {}, iterations {} N {}",
            r.inlier_count, r.iterations, r.required_iterations
        );
        assert!(
            tp >= 57 && r.inlier_count - tp <= 3,
            "{tp} of 60, {} total",
            r.inlier_count
        );
        // Noisy 4-point samples extrapolate, so the best sample undercounts the 60 inliers; at
        // least half found bounds N by 72.
        assert!(r.required_iterations <= required_iterations(0.5, 4, 0.99));
        // Affine on the same data cannot explain the perspective part but is found by the same
        // machinery with a looser threshold; the near-degenerate sample check rejects
        // collinear samples.
        let collinear_sample = [
            PointMatch {
                src: (0.0, 0.0),
                dst: (0.0, 0.0),
            },
            PointMatch {
                src: (1.0, 1.0),
                dst: (1.0, 1.0),
            },
            PointMatch {
                src: (2.0, 2.0),
                dst: (2.0, 2.0),
            },
            PointMatch {
                src: (5.0, 0.0),
                dst: (5.0, 0.0),
            },
        ];
        assert_eq!(Homography::fit_minimal(&collinear_sample, &[0, 1, 2, 3]), None);
    }

    #[test]
    fn homography_success_rate_over_seeds_is_at_least_the_confidence() {
        // As for the line: >= 96 successes of 100 (P = 0.9966 if each succeeds w.p. 0.99).
        let mut failures = 0;
        for seed in 0..100 {
            let data = homography_data(500 + seed, 0.5);
            let opts = RansacOptions {
                threshold: 1.5,
                seed,
                ..Default::default()
            };
            let ok = ransac::<Homography>(&data, &opts).is_some_and(|r| mean_corner_error(&r.model) < 1.0);
            failures += usize::from(!ok);
        }
        eprintln!("homography failures {failures} / 100");
        assert!(failures <= 4, "{failures} failures in 100");
    }

    #[test]
    fn affine_ransac_recovers_an_affine_map() {
        let truth = Affine2([[1.1, -0.2, 15.0], [0.15, 0.95, -8.0]]);
        let mut rng = SplitMix64::new(4);
        let data: Vec<PointMatch> = (0..80)
            .map(|i| {
                let src = (640.0 * rng.next_f64(), 480.0 * rng.next_f64());
                let (u, v) = truth.apply(src.0, src.1);
                let dst = if i < 50 {
                    (u + 0.3 * rng.normal(), v + 0.3 * rng.normal())
                } else {
                    (640.0 * rng.next_f64(), 480.0 * rng.next_f64())
                };
                PointMatch { src, dst }
            })
            .collect();
        let r = ransac::<Affine2>(
            &data,
            &RansacOptions {
                threshold: 1.0,
                ..Default::default()
            },
        )
        .unwrap();
        let (u, v) = r.model.apply(320.0, 240.0);
        let (tu, tv) = truth.apply(320.0, 240.0);
        assert!((u - tu).hypot(v - tv) < 0.3, "{:?}", r.model);
        assert!(r.inliers[..50].iter().filter(|&&b| b).count() >= 48);
    }

    #[test]
    fn odd_input_gives_none() {
        let opts = RansacOptions::default();
        assert!(ransac::<Line>(&[], &opts).is_none());
        assert!(ransac::<Line>(&[(1.0, 1.0)], &opts).is_none());
        // All points identical: every sample is degenerate.
        assert!(ransac::<Line>(&[(1.0, 1.0); 10], &opts).is_none());
        assert!(ransac::<Line>(&[(f64::NAN, 1.0); 10], &opts).is_none());
        let bad = RansacOptions {
            threshold: f64::NAN,
            ..Default::default()
        };
        assert!(ransac::<Line>(&[(0.0, 0.0), (1.0, 1.0)], &bad).is_none());
    }

    #[test]
    fn splitmix_is_deterministic_and_roughly_uniform_and_normal() {
        let mut a = SplitMix64::new(42);
        let mut b = SplitMix64::new(42);
        assert_eq!(a.next_u64(), b.next_u64());
        // Mean of 1e5 uniforms: SD 0.29 / 316 = 9e-4; normal variance SD sqrt(2 / 1e5) = 0.0045.
        let n = 100_000;
        let mean = (0..n).map(|_| a.next_f64()).sum::<f64>() / n as f64;
        let var = (0..n).map(|_| a.normal().powi(2)).sum::<f64>() / n as f64;
        assert!((mean - 0.5).abs() < 0.005 && (var - 1.0).abs() < 0.025, "{mean} {var}");
        assert!((0..1000).all(|_| a.below(7) < 7));
    }
}
