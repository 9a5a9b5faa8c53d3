//! Lucas-Kanade registration of one window (B. D. Lucas and T. Kanade, "An Iterative Image
//! Registration Technique with an Application to Stereo Vision", IJCAI 1981), in the iterative
//! form of J.-Y. Bouguet ("Pyramidal Implementation of the Lucas Kanade Feature Tracker",
//! Intel, 2000, one level of its algorithm) and the course notes (section 6), with the
//! minimum-eigenvalue test of J. Shi and C. Tomasi ("Good Features to Track", CVPR 1994).
//!
//! Brightness constancy, `A(x) = B(x + d)` for every `x` of a `(2h + 1)^2` window centred on
//! `u`, is solved for the displacement `d` (pixels) by the course's five steps:
//!
//! 1. start at `d = g` (a guess, zero for a single level);
//! 2. compute the update `eta = G^-1 b` from the second-moment matrix of the first frame's
//!    window, `G = sum [Ix^2, Ix Iy; Ix Iy, Iy^2]`, and the mismatch vector
//!    `b = sum dI [Ix, Iy]` with the temporal difference `dI(x) = A(x) - B(x + d)`;
//! 3. shift the window, `d <- d + eta`;
//! 4. recompute `dI` at the new `d`, B sampled bilinearly between pixel centres;
//! 5. repeat 2 to 4 until `|eta| < epsilon_px` or `max_iterations` updates.
//!
//! `G` and the gradients `(Ix, Iy)` are those of A (the template), computed once: the
//! first-order expansion is taken about the template, so `G` does not change between
//! iterations (Bouguet's "inverse" form). Gradients are central differences
//! ([`crate::vision::filter::gradient_central`], grey levels per pixel), sampled bilinearly
//! at the window's (possibly sub-pixel) positions, as are the image values.
//!
//! **Aperture problem**: where the window holds one straight edge (or no structure), `G` is
//! rank-deficient and only the motion across the edge is observable. The window is rejected
//! ([`LkStatus::IllConditioned`]) when the smaller eigenvalue of `G / N` (`N = (2h + 1)^2`
//! pixels), in (grey/px)^2, is below [`LucasKanadeOptions::min_eigenvalue`] (Shi & Tomasi's
//! criterion; OpenCV's `calcOpticalFlowPyrLK` also divides by `N`).
//!
//! **Conventions**: pixels, the top-left pixel's centre at `(0, 0)`, x right, y down
//! (DESIGN.md); a point `u` in A is found at `u + d` in B.
//!
//! **Borders**: no value outside an image is ever read. The window in A, `[u - h, u + h]^2`,
//! must lie in `[1, w - 2] x [1, h - 2]` (its central differences read one pixel further), the
//! window in B, `[u + d - h, u + d + h]^2`, in `[0, w - 1] x [0, h - 1]`; otherwise the result
//! is [`LkStatus::OutOfImage`] (checked before the start and after every update).

use glam::Vec2;

use super::filter::gradient_central;
use super::gray::{Border, GrayImage};

/// Options of [`lucas_kanade`] and [`lucas_kanade_from`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LucasKanadeOptions {
    /// Half the window side `h`, pixels: the window is `(2h + 1)^2` pixels. Default `7`
    /// (a 15 x 15 window, the largest of the sizes Bouguet 2000 suggests, 2 to 7).
    pub half_window_px: usize,
    /// At most this many updates. Default `30` (OpenCV's default criteria).
    pub max_iterations: usize,
    /// Converged when an update `eta` is shorter than this, pixels. Default `0.01` (OpenCV's
    /// default criteria).
    pub epsilon_px: f32,
    /// Reject the window when the smaller eigenvalue of `G / N` is below this, (grey/px)^2,
    /// grey levels in `[0, 1]`. Default `1e-4`: along its weakest direction the window's mean
    /// squared gradient must reach that of a `0.01` grey/px ramp (2.55 8-bit levels per
    /// pixel), the "large eigenvalue" level of [`crate::vision::harris::ClassifyThresholds`].
    /// OpenCV's default `minEigThreshold` is the same number on another scale (Scharr
    /// derivatives of 8-bit levels, times `2^-20`: `(32 * 255)^2 / 2^20 = 63.5` times camsim's
    /// value), so it corresponds to about `1.6e-6` here: this default is stricter.
    pub min_eigenvalue: f32,
}

impl Default for LucasKanadeOptions {
    fn default() -> Self {
        Self {
            half_window_px: 7,
            max_iterations: 30,
            epsilon_px: 0.01,
            min_eigenvalue: 1e-4,
        }
    }
}

/// How a Lucas-Kanade registration ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum LkStatus {
    /// An update was shorter than [`LucasKanadeOptions::epsilon_px`].
    Converged,
    /// The smaller eigenvalue of `G / N` is below [`LucasKanadeOptions::min_eigenvalue`] (the
    /// aperture problem or a flat window): no update was attempted.
    IllConditioned,
    /// The window in A, or in B at the current estimate, leaves the image (see the module's
    /// borders rule), or the point or guess is not finite.
    OutOfImage,
    /// [`LucasKanadeOptions::max_iterations`] updates without convergence, or an update was
    /// not finite (the estimate before it is kept).
    NotConverged,
}

/// The outcome of one Lucas-Kanade registration. All fields are finite for finite inputs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LucasKanadeResult {
    /// The displacement `d`, pixels: the point `u` of A is at `u + d` in B. It includes the
    /// guess; where no update was made (ill-conditioned, out of image at the start) it is
    /// the guess (zero when the point or guess is not finite). With
    /// [`LkStatus::OutOfImage`] after some updates it is the last estimate inside the image.
    pub displacement: Vec2,
    /// How the registration ended.
    pub status: LkStatus,
    /// Updates computed (0 to `max_iterations`).
    pub iterations: usize,
    /// RMS temporal difference `sqrt(mean (A(x) - B(x + d))^2)` over the window at the last
    /// estimate whose window lay in B, grey levels; `0` when B was never sampled.
    pub residual: f32,
    /// The smaller eigenvalue of `G / N`, (grey/px)^2; `0` when the window in A leaves the
    /// image (not measured).
    pub min_eigenvalue: f32,
}

/// The first frame as Lucas-Kanade reads it: the image and its central-difference gradients
/// (grey levels per pixel), computed once and shared by every window and iteration.
#[derive(Clone, Debug, PartialEq)]
pub struct LkImage {
    /// Grey levels.
    pub image: GrayImage,
    /// `dI/dx`, grey levels per pixel ([`gradient_central`]).
    pub gx: GrayImage,
    /// `dI/dy`, grey levels per pixel ([`gradient_central`]).
    pub gy: GrayImage,
}

impl LkImage {
    /// Computes the gradients of `image` (a copy is kept). The border mode of the gradient
    /// filter never matters: windows whose central differences would read outside are
    /// rejected as out of image.
    pub fn new(image: &GrayImage) -> Self {
        let (gx, gy) = gradient_central(image, Border::Replicate);
        Self {
            image: image.clone(),
            gx,
            gy,
        }
    }
}

/// Registers the window of half side `options.half_window_px` centred on `point` (pixels) of
/// `a` in `b`, starting from zero displacement. Computes `a`'s gradients over the whole image
/// first: to register many windows of one image, build an [`LkImage`] once and call
/// [`lucas_kanade_from`].
pub fn lucas_kanade(a: &GrayImage, b: &GrayImage, point: Vec2, options: &LucasKanadeOptions) -> LucasKanadeResult {
    lucas_kanade_from(&LkImage::new(a), b, point, Vec2::ZERO, options)
}

/// Registers the window centred on `point` (pixels) of the first frame `a` in `b`, starting
/// from the displacement `guess` (pixels): the course's five steps (see the module). `b` may
/// differ in size from `a`.
pub fn lucas_kanade_from(
    a: &LkImage,
    b: &GrayImage,
    point: Vec2,
    guess: Vec2,
    options: &LucasKanadeOptions,
) -> LucasKanadeResult {
    let mut result = LucasKanadeResult {
        displacement: guess,
        status: LkStatus::OutOfImage,
        iterations: 0,
        residual: 0.0,
        min_eigenvalue: 0.0,
    };
    if !(point.is_finite() && guess.is_finite()) {
        result.displacement = Vec2::ZERO;
        return result;
    }
    let h = options.half_window_px as f32;
    if !window_inside(point, h, 1.0, &a.image) {
        return result;
    }
    let template = Template::sample(a, point, options.half_window_px);
    result.min_eigenvalue = template.min_eigenvalue() as f32;
    if result.min_eigenvalue.is_nan() || result.min_eigenvalue < options.min_eigenvalue {
        result.status = LkStatus::IllConditioned;
        return result;
    }
    // Step 1: start at the guess.
    let mut d = guess;
    if !window_inside(point + d, h, 0.0, b) {
        return result;
    }
    let mut diff = vec![0.0f32; template.values.len()];
    for _ in 0..options.max_iterations {
        // Steps 4 then 2: the temporal difference at the current estimate (inside B), then
        // the update.
        result.residual = template.difference(b, point + d, &mut diff);
        let eta = template.solve(&diff);
        result.iterations += 1;
        if !eta.is_finite() {
            result.status = LkStatus::NotConverged;
            return result;
        }
        // Step 3: shift the window.
        d += eta;
        if !window_inside(point + d, h, 0.0, b) {
            return result;
        }
        result.displacement = d;
        if eta.length() < options.epsilon_px {
            result.residual = template.difference(b, point + d, &mut diff);
            result.status = LkStatus::Converged;
            return result;
        }
    }
    result.residual = template.difference(b, point + d, &mut diff);
    result.status = LkStatus::NotConverged;
    result
}

/// [`lucas_kanade_from`] under OpenCV `calcOpticalFlowPyrLK`'s border rule instead of the
/// module's strict one: the windows may lie partly outside A or B. The template keeps only
/// the window samples whose central differences lie inside A (the minimum eigenvalue is that
/// of their `G / N`), and each update uses only those of them whose position in B, at the
/// current estimate, lies in `[0, w - 1] x [0, h - 1]` of B (`G` and `b` over those), so no
/// value outside either image enters an update. The result is [`LkStatus::OutOfImage`] only
/// when fewer than a quarter of the window's samples are kept (in A, or in B at an
/// estimate), when the window in B no longer overlaps B (its centre further than `h`
/// outside, checked before the start and after every update), when an image is empty, or
/// when the point or guess is not finite. Everything else (steps, stop rule, min-eigenvalue test, result fields) is that
/// of [`lucas_kanade_from`]. For the coarse levels of a pyramid
/// ([`crate::vision::pyramidal_lk`]), where a window covers `2^L` times more of the scene and
/// a point near the border would otherwise find no level to start from.
pub fn lucas_kanade_replicated(
    a: &LkImage,
    b: &GrayImage,
    point: Vec2,
    guess: Vec2,
    options: &LucasKanadeOptions,
) -> LucasKanadeResult {
    let mut result = LucasKanadeResult {
        displacement: guess,
        status: LkStatus::OutOfImage,
        iterations: 0,
        residual: 0.0,
        min_eigenvalue: 0.0,
    };
    if !(point.is_finite() && guess.is_finite()) {
        result.displacement = Vec2::ZERO;
        return result;
    }
    let h = options.half_window_px as f32;
    if !window_overlaps(point, h, &a.image) || !window_overlaps(point + guess, h, b) {
        return result;
    }
    // Only the window's samples whose gradients lie inside A (replicated values outside have
    // no gradient across the border, which the edge pixels' gradients would contradict);
    // fewer than a quarter of the window is out of image.
    let template = Template::sample_inside(a, point, options.half_window_px);
    let full = (2 * options.half_window_px + 1).pow(2);
    if 4 * template.values.len() < full {
        return result;
    }
    result.min_eigenvalue = template.min_eigenvalue() as f32;
    if result.min_eigenvalue.is_nan() || result.min_eigenvalue < options.min_eigenvalue {
        result.status = LkStatus::IllConditioned;
        return result;
    }
    let mut d = guess;
    let mut diff = vec![0.0f32; template.values.len()];
    let mut keep = vec![true; template.values.len()];
    for _ in 0..options.max_iterations {
        // The samples whose position in B lies inside B: a replicated edge value is not the
        // scene there, and would pull the estimate towards the border.
        let (residual, kept) = template.difference_inside(b, point + d, &mut diff, &mut keep);
        if 4 * kept < full {
            return result;
        }
        result.residual = residual;
        let eta = template.solve_kept(&diff, &keep);
        result.iterations += 1;
        if !eta.is_finite() {
            result.status = LkStatus::NotConverged;
            return result;
        }
        d += eta;
        if !window_overlaps(point + d, h, b) {
            return result;
        }
        result.displacement = d;
        if eta.length() < options.epsilon_px {
            let (residual, kept) = template.difference_inside(b, point + d, &mut diff, &mut keep);
            if kept > 0 {
                result.residual = residual;
            }
            result.status = LkStatus::Converged;
            return result;
        }
    }
    let (residual, kept) = template.difference_inside(b, point + d, &mut diff, &mut keep);
    if kept > 0 {
        result.residual = residual;
    }
    result.status = LkStatus::NotConverged;
    result
}

/// Whether `image` is not empty and the square `[c - h, c + h]^2` overlaps
/// `[0, w - 1] x [0, h - 1]` (pixel centres at integers).
fn window_overlaps(c: Vec2, h: f32, image: &GrayImage) -> bool {
    let (w, ht) = (image.width as f32, image.height as f32);
    image.width > 0 && image.height > 0 && c.x >= -h && c.y >= -h && c.x <= w - 1.0 + h && c.y <= ht - 1.0 + h
}

/// Whether the square `[c - h, c + h]^2` lies in `[margin, w - 1 - margin] x [margin, h - 1 -
/// margin]` of `image` (pixel centres at integers).
fn window_inside(c: Vec2, h: f32, margin: f32, image: &GrayImage) -> bool {
    let (w, ht) = (image.width as f32, image.height as f32);
    c.x - h >= margin && c.y - h >= margin && c.x + h <= w - 1.0 - margin && c.y + h <= ht - 1.0 - margin
}

/// The template window of A: its values and gradients at `u + (i, j)`, `i, j` in `-h..=h`
/// (row-major), and the entries of `G`.
struct Template {
    values: Vec<f32>,
    gx: Vec<f32>,
    gy: Vec<f32>,
    /// Window offsets `(i, j)`, pixels, in the order of the samples.
    offsets: Vec<Vec2>,
    /// `sum Ix^2`, `sum Ix Iy`, `sum Iy^2`.
    g: [f64; 3],
}

impl Template {
    fn sample(a: &LkImage, u: Vec2, half: usize) -> Self {
        let h = half as isize;
        let offsets: Vec<Vec2> = (-h..=h)
            .flat_map(|j| (-h..=h).map(move |i| Vec2::new(i as f32, j as f32)))
            .collect();
        let at = |img: &GrayImage| -> Vec<f32> {
            offsets
                .iter()
                .map(|o| img.sample_bilinear(u.x + o.x, u.y + o.y))
                .collect()
        };
        let (values, gx, gy) = (at(&a.image), at(&a.gx), at(&a.gy));
        let mut g = [0.0f64; 3];
        for (&x, &y) in gx.iter().zip(&gy) {
            let (x, y) = (x as f64, y as f64);
            g[0] += x * x;
            g[1] += x * y;
            g[2] += y * y;
        }
        Self {
            values,
            gx,
            gy,
            offsets,
            g,
        }
    }

    /// [`Template::sample`] keeping only the offsets whose position `u + o` lies in
    /// `[1, w - 2] x [1, h - 2]` of A (central differences inside the image).
    fn sample_inside(a: &LkImage, u: Vec2, half: usize) -> Self {
        let mut t = Self::sample(a, u, half);
        let (w, h) = (a.image.width as f32, a.image.height as f32);
        let keep: Vec<bool> = t
            .offsets
            .iter()
            .map(|o| {
                let q = u + *o;
                q.x >= 1.0 && q.y >= 1.0 && q.x <= w - 2.0 && q.y <= h - 2.0
            })
            .collect();
        let filter = |v: &[f32]| -> Vec<f32> { v.iter().zip(&keep).filter(|(_, k)| **k).map(|(x, _)| *x).collect() };
        t.values = filter(&t.values);
        t.gx = filter(&t.gx);
        t.gy = filter(&t.gy);
        t.offsets = t
            .offsets
            .iter()
            .zip(&keep)
            .filter(|(_, k)| **k)
            .map(|(o, _)| *o)
            .collect();
        let mut g = [0.0f64; 3];
        for (&x, &y) in t.gx.iter().zip(&t.gy) {
            let (x, y) = (x as f64, y as f64);
            g[0] += x * x;
            g[1] += x * y;
            g[2] += y * y;
        }
        t.g = g;
        t
    }

    /// The smaller eigenvalue of `G / N`, (grey/px)^2, clamped at 0 (NaN if `G` is).
    fn min_eigenvalue(&self) -> f64 {
        let n = self.values.len() as f64;
        let [a, b, c] = self.g.map(|v| v / n);
        let mean = 0.5 * (a + c);
        let root = (0.25 * (a - c) * (a - c) + b * b).sqrt();
        (mean - root).max(0.0)
    }

    /// Fills `diff` with `A(u + o) - B(c + o)` (B bilinear) and returns its RMS, grey levels.
    fn difference(&self, b: &GrayImage, c: Vec2, diff: &mut [f32]) -> f32 {
        let mut sum_sq = 0.0f64;
        for ((dst, &value), o) in diff.iter_mut().zip(&self.values).zip(&self.offsets) {
            *dst = value - b.sample_bilinear(c.x + o.x, c.y + o.y);
            sum_sq += (*dst as f64) * (*dst as f64);
        }
        (sum_sq / diff.len().max(1) as f64).sqrt() as f32
    }

    /// [`Template::difference`] over the samples whose position `c + o` lies in
    /// `[0, w - 1] x [0, h - 1]` of B, marked in `keep` (`diff` is 0 elsewhere): the RMS over
    /// those, grey levels (0 when none), and their count.
    fn difference_inside(&self, b: &GrayImage, c: Vec2, diff: &mut [f32], keep: &mut [bool]) -> (f32, usize) {
        let (w, h) = (b.width as f32 - 1.0, b.height as f32 - 1.0);
        let (mut sum_sq, mut n) = (0.0f64, 0usize);
        for (((dst, k), &value), o) in diff
            .iter_mut()
            .zip(keep.iter_mut())
            .zip(&self.values)
            .zip(&self.offsets)
        {
            let q = c + *o;
            *k = q.x >= 0.0 && q.y >= 0.0 && q.x <= w && q.y <= h;
            *dst = if *k { value - b.sample_bilinear(q.x, q.y) } else { 0.0 };
            if *k {
                sum_sq += (*dst as f64) * (*dst as f64);
                n += 1;
            }
        }
        ((sum_sq / n.max(1) as f64).sqrt() as f32, n)
    }

    /// [`Template::solve`] with `G` and `b` over the samples marked in `keep`.
    fn solve_kept(&self, diff: &[f32], keep: &[bool]) -> Vec2 {
        let (mut g, mut bx, mut by) = ([0.0f64; 3], 0.0f64, 0.0f64);
        for (((&d, &x), &y), _) in diff.iter().zip(&self.gx).zip(&self.gy).zip(keep).filter(|(_, k)| **k) {
            let (d, x, y) = (d as f64, x as f64, y as f64);
            g[0] += x * x;
            g[1] += x * y;
            g[2] += y * y;
            bx += d * x;
            by += d * y;
        }
        let [a, b, c] = g;
        let det = a * c - b * b;
        Vec2::new(((c * bx - b * by) / det) as f32, ((a * by - b * bx) / det) as f32)
    }

    /// The update `eta = G^-1 b`, `b = sum dI (Ix, Iy)`, pixels (not finite if `G` is
    /// singular).
    fn solve(&self, diff: &[f32]) -> Vec2 {
        let (mut bx, mut by) = (0.0f64, 0.0f64);
        for ((&d, &x), &y) in diff.iter().zip(&self.gx).zip(&self.gy) {
            bx += d as f64 * x as f64;
            by += d as f64 * y as f64;
        }
        let [a, b, c] = self.g;
        let det = a * c - b * b;
        Vec2::new(((c * bx - b * by) / det) as f32, ((a * by - b * bx) / det) as f32)
    }
}

#[cfg(test)]
#[path = "lucas_kanade_tests.rs"]
pub(crate) mod tests;
