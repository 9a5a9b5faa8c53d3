//! Hough transform for lines (Duda & Hart, "Use of the Hough Transformation to Detect Lines
//! and Curves in Pictures", CACM 1972; course notes, section 5.2) in OpenCV `HoughLines`'s
//! convention: `x cos(theta) + y sin(theta) = rho`, origin at the centre of pixel `(0, 0)`,
//! x right, y down, `theta` in `[0, pi)` measured from +x towards +y, `rho` signed (px).
//!
//! Each edge pixel (value above [`HoughOptions::edge_threshold`]) votes, once per theta bin,
//! for `rho = x cos(theta) + y sin(theta)` rounded to the nearest rho bin (weight 1, or its
//! value with [`HoughOptions::weight_by_value`]); with [`hough_lines_oriented`] it votes only
//! in the theta bins within a tolerance of its gradient direction (the notes' "use direction
//! of edge to reduce parameters by 1"). The accumulator may be smoothed (the notes' "vote for
//! neighbours also"), peaks are local maxima over a `(2 r + 1)^2` window above a vote
//! threshold, refined to sub-bin precision, and tagged with the points that voted for them
//! (the notes' "keep tags on the votes"), optionally only those of their heaviest run without
//! a gap over [`HoughOptions::max_gap_px`] (the segment test of OpenCV's `HoughLinesP`).
//!
//! Borders: the image is only read, not filtered. In the accumulator, theta wraps: the cell
//! `(theta - pi, rho)` is `(theta, -rho)`, which smoothing, peak search and refinement use;
//! outside the rho range the accumulator reads 0.

use std::cmp::Ordering;
use std::f32::consts::PI;

use rayon::prelude::*;

use super::filter::{gaussian_kernel, gaussian_radius};
use super::fit::{Line, fit_line_weighted_total_least_squares};
use super::gray::GrayImage;

/// The largest accumulator accepted (2^27 cells, 512 MiB): finer resolutions give no lines.
const MAX_CELLS: usize = 1 << 27;

/// Smoothing of the accumulator before the peak search.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AccumulatorSmoothing {
    /// None (OpenCV `HoughLines`).
    None,
    /// The 3x3 sum (every vote also counts fully in the 8 neighbouring cells).
    Box3,
    /// A Gaussian of standard deviation `sigma_bins` (in bins on both axes), radius
    /// `ceil(3 sigma)`, scaled to centre weight 1.
    Gaussian {
        /// Standard deviation, bins.
        sigma_bins: f32,
    },
}

/// How a peak's position is refined below one bin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PeakRefinement {
    /// The bin centre.
    None,
    /// The vote-weighted centroid of the 3x3 cells around the peak.
    Centroid,
    /// A parabola through the peak and its two neighbours, separately along theta and rho.
    Parabola,
    /// The centroid, then a total-least-squares line through the points it tags, weighted by
    /// their votes ([`fit_line_weighted_total_least_squares`]), re-tagged with the fitted
    /// line: sub-pixel for thin anti-aliased lines.
    LeastSquares,
}

/// Parameters of the line Hough transform.
#[derive(Clone, Debug, PartialEq)]
pub struct HoughOptions {
    /// Rho bin width, px. Default 1 (OpenCV `rho = 1`).
    pub rho_resolution_px: f32,
    /// Theta bin width, radians; rounded so that a whole number of bins spans pi exactly.
    /// Default pi / 180 (OpenCV `theta = CV_PI / 180`).
    pub theta_resolution_rad: f32,
    /// A pixel votes when its value is above this. Default 0 (every non-zero pixel, as
    /// OpenCV's binary edge input).
    pub edge_threshold: f32,
    /// Weight each vote by the pixel's value (e.g. a gradient magnitude) instead of 1.
    /// Default false.
    pub weight_by_value: bool,
    /// For [`hough_lines_oriented`]: a pixel votes for the theta bins within this of its
    /// gradient direction (mod pi). Default pi / 36 (5 degrees).
    pub orientation_tolerance_rad: f32,
    /// Accumulator smoothing. Default [`AccumulatorSmoothing::None`] (OpenCV).
    pub smoothing: AccumulatorSmoothing,
    /// A peak needs at least this many votes (after smoothing, whose kernels have centre
    /// weight 1, so a line of n points keeps at least n); OpenCV's `threshold`. Default 50.
    pub vote_threshold: f32,
    /// Non-maximum suppression: a peak is the strict maximum of the `(2 r + 1)^2` cells around
    /// it (ties go to the lower index). Default 2.
    pub nms_radius_bins: usize,
    /// Sub-bin refinement, on the raw (unsmoothed) votes. Default [`PeakRefinement::Centroid`].
    pub refinement: PeakRefinement,
    /// A point is tagged to a line when its vote at the line's refined angle lands within
    /// `(r + 0.5)` rho bins of the refined rho. Default 1 (so 1.5 px at 1 px bins).
    pub tag_radius_bins: usize,
    /// Each edge point supports at most one line: peaks are taken strongest first and a
    /// weaker one is kept only if its tagged points not already tagged to a stronger line
    /// still weigh at least `vote_threshold`. This removes the "butterfly" side peaks a long
    /// line leaves a few bins away (beyond any small NMS window). A kept line's `points` still
    /// list all its voters, shared ones included. Default true.
    pub exclusive_votes: bool,
    /// Return at most this many lines, strongest first (`None`: all). Default `None`.
    pub max_lines: Option<usize>,
    /// Gap-limited support, px (OpenCV `HoughLinesP`'s `maxLineGap`): when set, a peak's
    /// support is the heaviest run of its tagged points along the line with no gap wider
    /// than this between consecutive points (projected on the line); the line is kept only
    /// when that run weighs at least `vote_threshold` (fresh votes, with `exclusive_votes`),
    /// is refitted to the run (with [`PeakRefinement::LeastSquares`]) and its `points` are the
    /// run's. So scattered collinear texture or noise pixels no longer add up to a line.
    /// Default `None`: every tagged point counts (the classic transform).
    pub max_gap_px: Option<f32>,
}

impl Default for HoughOptions {
    fn default() -> Self {
        Self {
            rho_resolution_px: 1.0,
            theta_resolution_rad: PI / 180.0,
            edge_threshold: 0.0,
            weight_by_value: false,
            orientation_tolerance_rad: PI / 36.0,
            smoothing: AccumulatorSmoothing::None,
            vote_threshold: 50.0,
            nms_radius_bins: 2,
            refinement: PeakRefinement::Centroid,
            tag_radius_bins: 1,
            exclusive_votes: true,
            max_lines: None,
            max_gap_px: None,
        }
    }
}

/// A detected line `x cos(theta_rad) + y sin(theta_rad) = rho_px`.
#[derive(Clone, Debug, PartialEq)]
pub struct HoughLine {
    /// Signed distance from the origin (centre of pixel `(0, 0)`), px.
    pub rho_px: f32,
    /// Normal angle in `[0, pi)`, radians, from +x towards +y.
    pub theta_rad: f32,
    /// The accumulator value at the peak (after smoothing, if any).
    pub votes: f32,
    /// The voters: linear pixel indices `y * width + x` of the edge pixels tagged to this
    /// line (with [`HoughOptions::max_gap_px`], those of its heaviest run), ascending.
    pub points: Vec<u32>,
}

impl HoughLine {
    /// The same line as a [`Line`] (`a = cos theta`, `b = sin theta`, `d = rho`).
    pub fn to_line(&self) -> Line {
        Line::from_normal_angle(self.theta_rad as f64, self.rho_px as f64)
    }
}

/// The vote accumulator: `n_theta` rows of `n_rho` cells. Row `t` is `theta = t *
/// theta_step_rad`; cell `r` is `rho = (r - rho_zero_bin) * rho_step_px`.
#[derive(Clone, Debug, PartialEq)]
pub struct HoughAccumulator {
    /// Number of theta bins (`round(pi / theta_resolution)`).
    pub n_theta: usize,
    /// Number of rho bins (`2 rho_zero_bin + 1`).
    pub n_rho: usize,
    /// Theta bin width, radians (`pi / n_theta`).
    pub theta_step_rad: f32,
    /// Rho bin width, px.
    pub rho_step_px: f32,
    /// The bin of `rho = 0`: `ceil(hypot(width - 1, height - 1) / rho_step)`.
    pub rho_zero_bin: usize,
    /// Votes, `votes[t * n_rho + r]`.
    pub votes: Vec<f32>,
}

impl HoughAccumulator {
    /// The value at extended coordinates `(t, r)`: theta wraps with rho mirrored
    /// (`(t - n_theta, r)` is `(t, 2 rho_zero_bin - r)`), 0 outside the rho range.
    pub fn get(&self, t: isize, r: isize) -> f32 {
        self.canonical(t, r).map_or(0.0, |i| self.votes[i])
    }

    /// The index in `votes` of extended cell `(t, r)`, `None` outside the rho range.
    fn canonical(&self, t: isize, r: isize) -> Option<usize> {
        let (nt, nr) = (self.n_theta as isize, self.n_rho as isize);
        let turns = t.div_euclid(nt);
        let t = t.rem_euclid(nt);
        let r = if turns % 2 == 0 { r } else { nr - 1 - r };
        (0..nr).contains(&r).then(|| (t * nr + r) as usize)
    }
}

/// One voter: position, weight, linear index and, when oriented, the theta bin of its
/// gradient direction.
struct Voters {
    x: Vec<f32>,
    y: Vec<f32>,
    weight: Vec<f32>,
    index: Vec<u32>,
    theta_bin: Vec<isize>,
}

/// Detects lines in an edge map (binary or graded): every pixel above the edge threshold votes
/// in all theta bins. Lines strongest first. Empty for an empty image or invalid resolutions
/// (not positive, or an accumulator over 2^27 cells).
pub fn hough_lines(edges: &GrayImage, options: &HoughOptions) -> Vec<HoughLine> {
    detect(edges, None, options)
}

/// Like [`hough_lines`], but each edge pixel votes only in the theta bins within
/// `orientation_tolerance_rad` of its gradient direction `orientation_rad` (radians,
/// `atan2(gy, gx)` as [`super::filter::magnitude_orientation`] gives, taken mod pi; the line's
/// normal is the gradient). Pixels whose orientation is not finite do not vote. Empty when the
/// two images differ in size.
pub fn hough_lines_oriented(edges: &GrayImage, orientation_rad: &GrayImage, options: &HoughOptions) -> Vec<HoughLine> {
    if orientation_rad.width != edges.width || orientation_rad.height != edges.height {
        return Vec::new();
    }
    detect(edges, Some(orientation_rad), options)
}

/// The (smoothed) accumulator [`hough_lines`] or, with an orientation image,
/// [`hough_lines_oriented`] searches; `None` for an empty image, mismatched sizes,
/// non-positive resolutions or an accumulator over 2^27 cells.
pub fn hough_accumulator(
    edges: &GrayImage,
    orientation_rad: Option<&GrayImage>,
    options: &HoughOptions,
) -> Option<HoughAccumulator> {
    let (acc, _, _) = vote(edges, orientation_rad, options)?;
    Some(smooth(&acc, options.smoothing))
}

fn detect(edges: &GrayImage, orientation: Option<&GrayImage>, options: &HoughOptions) -> Vec<HoughLine> {
    let Some((raw, voters, half_width)) = vote(edges, orientation, options) else {
        return Vec::new();
    };
    let smoothed = smooth(&raw, options.smoothing);
    let max_lines = options.max_lines.unwrap_or(usize::MAX);
    let mut claimed = vec![false; voters.x.len()];
    let mut lines = Vec::new();
    for (t, r, votes) in find_peaks(&smoothed, options) {
        if lines.len() >= max_lines {
            break;
        }
        let (mut theta, mut rho) = refine(&raw, t, r, options.refinement);
        let radius = options.tag_radius_bins;
        let mut tagged = tag(&voters, &raw, theta, rho, half_width, radius);
        if options.refinement == PeakRefinement::LeastSquares
            && let Some(line) = refit(&voters, &tagged)
        {
            (theta, rho) = line;
            tagged = tag(&voters, &raw, theta, rho, half_width, radius);
        }
        if let Some(gap) = options.max_gap_px {
            tagged = heaviest_run(&voters, &tagged, theta, gap);
            if options.refinement == PeakRefinement::LeastSquares
                && let Some(line) = refit(&voters, &tagged)
            {
                (theta, rho) = line;
            }
        }
        if options.exclusive_votes {
            let fresh: f32 = tagged.iter().filter(|&&i| !claimed[i]).map(|&i| voters.weight[i]).sum();
            if fresh < options.vote_threshold {
                continue;
            }
            tagged.iter().for_each(|&i| claimed[i] = true);
        }
        if options.max_gap_px.is_some()
            && tagged.iter().map(|&i| voters.weight[i]).sum::<f32>() < options.vote_threshold
        {
            continue;
        }
        let mut points: Vec<u32> = tagged.iter().map(|&i| voters.index[i]).collect();
        points.sort_unstable();
        lines.push(HoughLine {
            rho_px: rho,
            theta_rad: theta,
            votes,
            points,
        });
    }
    lines
}

/// Builds the raw accumulator; also returns the voters and the orientation half-width in bins
/// (`None` when unoriented).
fn vote(
    edges: &GrayImage,
    orientation: Option<&GrayImage>,
    options: &HoughOptions,
) -> Option<(HoughAccumulator, Voters, Option<isize>)> {
    let (w, h) = (edges.width, edges.height);
    let (rho_step, theta_res) = (options.rho_resolution_px, options.theta_resolution_rad);
    if w == 0 || h == 0 || !(rho_step > 0.0 && theta_res > 0.0 && theta_res <= PI) {
        return None;
    }
    if orientation.is_some_and(|o| o.width != w || o.height != h) {
        return None;
    }
    let n_theta = ((PI / theta_res).round() as usize).max(1);
    let theta_step = PI / n_theta as f32;
    let rho_zero_bin = (((w - 1) as f32).hypot((h - 1) as f32) / rho_step).ceil() as usize;
    let n_rho = 2 * rho_zero_bin + 1;
    if n_theta.saturating_mul(n_rho) > MAX_CELLS {
        return None;
    }
    let mut acc = HoughAccumulator {
        n_theta,
        n_rho,
        theta_step_rad: theta_step,
        rho_step_px: rho_step,
        rho_zero_bin,
        votes: vec![0.0; n_theta * n_rho],
    };
    let mut voters = Voters {
        x: Vec::new(),
        y: Vec::new(),
        weight: Vec::new(),
        index: Vec::new(),
        theta_bin: Vec::new(),
    };
    for (i, &v) in edges.data.iter().enumerate() {
        // Neither a NaN value nor a NaN threshold votes.
        if v.partial_cmp(&options.edge_threshold) != Some(Ordering::Greater) {
            continue;
        }
        let theta_bin = match orientation {
            Some(o) => {
                let phi = o.data[i];
                if !phi.is_finite() {
                    continue;
                }
                (phi.rem_euclid(PI) / theta_step).round() as isize
            }
            None => 0,
        };
        voters.x.push((i % w) as f32);
        voters.y.push((i / w) as f32);
        voters.weight.push(if options.weight_by_value { v } else { 1.0 });
        voters.index.push(i as u32);
        voters.theta_bin.push(theta_bin);
    }
    // Tables of cos / sin over rho_step, so a vote is one multiply-add and a round.
    let cos: Vec<f32> = (0..n_theta).map(|t| (t as f32 * theta_step).cos() / rho_step).collect();
    let sin: Vec<f32> = (0..n_theta).map(|t| (t as f32 * theta_step).sin() / rho_step).collect();
    let offset = rho_zero_bin as f32 + 0.5;
    let last = n_rho - 1;
    let half_width = orientation.map(|_| (options.orientation_tolerance_rad.max(0.0) / theta_step).round() as isize);
    match half_width {
        Some(k) if ((2 * k + 1) as usize) < n_theta => {
            for i in 0..voters.x.len() {
                let (x, y, wgt) = (voters.x[i], voters.y[i], voters.weight[i]);
                for t in voters.theta_bin[i] - k..=voters.theta_bin[i] + k {
                    let t = t.rem_euclid(n_theta as isize) as usize;
                    let r = ((x * cos[t] + y * sin[t] + offset) as usize).min(last);
                    acc.votes[t * n_rho + r] += wgt;
                }
            }
        }
        _ => {
            acc.votes.par_chunks_mut(n_rho).enumerate().for_each(|(t, row)| {
                let (c, s) = (cos[t], sin[t]);
                for ((&x, &y), &wgt) in voters.x.iter().zip(&voters.y).zip(&voters.weight) {
                    // x c + y s + offset >= 0.5 > 0, so the truncation is a floor.
                    let r = ((x * c + y * s + offset) as usize).min(last);
                    row[r] += wgt;
                }
            });
        }
    }
    let half_width = half_width.filter(|&k| ((2 * k + 1) as usize) < n_theta);
    Some((acc, voters, half_width))
}

/// Separable smoothing (kernels with centre weight 1: a vote counts fully in its own cell and
/// partly in its neighbours) with theta wrap-around (rho mirrored) and zeros outside the rho range.
fn smooth(acc: &HoughAccumulator, smoothing: AccumulatorSmoothing) -> HoughAccumulator {
    let kernel = match smoothing {
        AccumulatorSmoothing::Box3 => vec![1.0; 3],
        AccumulatorSmoothing::Gaussian { sigma_bins } if sigma_bins > 0.0 => {
            let k = gaussian_kernel(sigma_bins, gaussian_radius(sigma_bins));
            let centre = k[k.len() / 2];
            k.iter().map(|v| v / centre).collect()
        }
        _ => return acc.clone(),
    };
    let radius = (kernel.len() / 2) as isize;
    let nr = acc.n_rho;
    let mut along_rho = acc.clone();
    along_rho.votes.par_chunks_mut(nr).enumerate().for_each(|(t, row)| {
        let src = &acc.votes[t * nr..(t + 1) * nr];
        for (r, out) in row.iter_mut().enumerate() {
            *out = kernel
                .iter()
                .enumerate()
                .map(|(k, wgt)| {
                    let rr = r as isize + k as isize - radius;
                    if (0..nr as isize).contains(&rr) {
                        wgt * src[rr as usize]
                    } else {
                        0.0
                    }
                })
                .sum();
        }
    });
    let mut out = along_rho.clone();
    out.votes.par_chunks_mut(nr).enumerate().for_each(|(t, row)| {
        for (r, value) in row.iter_mut().enumerate() {
            *value = kernel
                .iter()
                .enumerate()
                .map(|(k, wgt)| wgt * along_rho.get(t as isize + k as isize - radius, r as isize))
                .sum();
        }
    });
    out
}

/// Cells at or above the threshold that are the strict maximum of their window (ties broken
/// by the lower canonical index), strongest first: `(t, r, votes)`.
fn find_peaks(acc: &HoughAccumulator, options: &HoughOptions) -> Vec<(usize, usize, f32)> {
    let nr = acc.n_rho;
    let rad = options.nms_radius_bins as isize;
    let threshold = options.vote_threshold;
    let mut peaks: Vec<(usize, usize, f32)> = acc
        .votes
        .par_chunks(nr)
        .enumerate()
        .flat_map_iter(|(t, row)| {
            row.iter().enumerate().filter_map(move |(r, &v)| {
                if !(v >= threshold && v > 0.0) {
                    return None;
                }
                let me = t * nr + r;
                for dt in -rad..=rad {
                    for dr in -rad..=rad {
                        let Some(j) = acc.canonical(t as isize + dt, r as isize + dr) else {
                            continue;
                        };
                        let u = acc.votes[j];
                        if j != me && (u > v || (u == v && j < me)) {
                            return None;
                        }
                    }
                }
                Some((t, r, v))
            })
        })
        .collect();
    peaks.sort_by(|a, b| b.2.total_cmp(&a.2).then((a.0, a.1).cmp(&(b.0, b.1))));
    peaks
}

/// The refined `(theta, rho)` of the peak at cell `(t, r)`, read from the raw accumulator
/// around its largest cell in the 3x3 neighbourhood of `(t, r)` (smoothing can move a peak by
/// one cell), theta wrapped into `[0, pi)`.
fn refine(acc: &HoughAccumulator, t: usize, r: usize, refinement: PeakRefinement) -> (f32, f32) {
    let (mut ti, mut ri) = (t as isize, r as isize);
    let mut best = acc.get(ti, ri);
    for (a, b) in (-1..=1).flat_map(|a| (-1..=1).map(move |b| (a, b))) {
        let v = acc.get(t as isize + a, r as isize + b);
        if v > best {
            (best, ti, ri) = (v, t as isize + a, r as isize + b);
        }
    }
    let (dt, dr) = match refinement {
        PeakRefinement::None => (0.0, 0.0),
        PeakRefinement::Centroid | PeakRefinement::LeastSquares => {
            let (mut sum, mut st, mut sr) = (0.0, 0.0, 0.0);
            for a in -1..=1 {
                for b in -1..=1 {
                    let v = acc.get(ti + a, ri + b);
                    sum += v;
                    st += v * a as f32;
                    sr += v * b as f32;
                }
            }
            if sum > 0.0 { (st / sum, sr / sum) } else { (0.0, 0.0) }
        }
        PeakRefinement::Parabola => {
            let c = acc.get(ti, ri);
            let vertex = |lo: f32, hi: f32| {
                let denom = lo - 2.0 * c + hi;
                if denom < 0.0 {
                    (0.5 * (lo - hi) / denom).clamp(-0.5, 0.5)
                } else {
                    0.0
                }
            };
            (
                vertex(acc.get(ti - 1, ri), acc.get(ti + 1, ri)),
                vertex(acc.get(ti, ri - 1), acc.get(ti, ri + 1)),
            )
        }
    };
    wrap_theta(
        (ti as f32 + dt) * acc.theta_step_rad,
        (ri as f32 + dr - acc.rho_zero_bin as f32) * acc.rho_step_px,
    )
}

/// `(theta, rho)` with theta brought into `[0, pi)` by one `(theta +- pi, -rho)` step (the
/// callers' angles lie in `[-pi, 2 pi)`).
fn wrap_theta(theta: f32, rho: f32) -> (f32, f32) {
    let (theta, rho) = if theta < 0.0 {
        (theta + PI, -rho)
    } else if theta >= PI {
        (theta - PI, -rho)
    } else {
        (theta, rho)
    };
    (theta.clamp(0.0, PI - f32::EPSILON), rho)
}

/// The weighted total-least-squares line through the voters `tagged`, as the peak's
/// `(theta, rho)` (theta wrapped to [0, pi)), or `None` when they do not fix a line.
fn refit(voters: &Voters, tagged: &[usize]) -> Option<(f32, f32)> {
    let pts: Vec<glam::DVec2> = tagged
        .iter()
        .map(|&i| glam::DVec2::new(voters.x[i] as f64, voters.y[i] as f64))
        .collect();
    let weights: Vec<f64> = tagged.iter().map(|&i| voters.weight[i] as f64).collect();
    let l = fit_line_weighted_total_least_squares(&pts, &weights)?;
    Some(wrap_theta(l.normal_angle_rad() as f32, l.d as f32))
}

/// The heaviest run of `tagged` voters along the line of normal angle `theta`: sorted by
/// their position along the line, split where consecutive positions are more than `gap` px
/// apart; the run of largest total weight (the first on ties). Empty when `tagged` is.
fn heaviest_run(voters: &Voters, tagged: &[usize], theta: f32, gap: f32) -> Vec<usize> {
    let (dx, dy) = (-theta.sin(), theta.cos());
    let mut along: Vec<(f32, usize)> = tagged
        .iter()
        .map(|&i| (voters.x[i] * dx + voters.y[i] * dy, i))
        .collect();
    along.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let (mut best, mut best_w) = (0..0, f32::NEG_INFINITY);
    let mut start = 0;
    let mut w = 0.0f32;
    for k in 0..along.len() {
        if k > start && along[k].0 - along[k - 1].0 > gap {
            start = k;
            w = 0.0;
        }
        w += voters.weight[along[k].1];
        if w > best_w {
            (best, best_w) = (start..k + 1, w);
        }
    }
    along[best].iter().map(|&(_, i)| i).collect()
}

/// The voters (indices into `voters`) whose vote at the refined angle lands within
/// `(radius + 0.5)` rho bins of the refined rho (oriented: only those whose orientation window
/// covers the line's theta bin, widened by the same radius).
fn tag(
    voters: &Voters,
    acc: &HoughAccumulator,
    theta: f32,
    rho: f32,
    half_width: Option<isize>,
    radius: usize,
) -> Vec<usize> {
    let (c, s) = (theta.cos(), theta.sin());
    let reach = (radius as f32 + 0.5) * acc.rho_step_px;
    let line_bin = (theta / acc.theta_step_rad).round() as isize;
    let nt = acc.n_theta as isize;
    (0..voters.x.len())
        .filter(|&i| (voters.x[i] * c + voters.y[i] * s - rho).abs() <= reach)
        .filter(|&i| {
            half_width.is_none_or(|k| {
                let d = (voters.theta_bin[i] - line_bin).rem_euclid(nt);
                d.min(nt - d) <= k + radius as isize
            })
        })
        .collect()
}

#[cfg(test)]
#[path = "hough_tests.rs"]
mod tests;
