//! The KLT tracker's appearance check (J. Shi and C. Tomasi, "Good Features to Track", CVPR
//! 1994, section "monitoring features"; the course notes, section 6): the window of a track
//! in the current frame is registered to the track's FIRST window under an affine warp, and a
//! track whose registered window no longer looks like the first one (occluded, drifted onto
//! another surface) is dropped.
//!
//! **Model**: `T(o) = I(c + M o)` for the window offsets `o` in `[-h, h]^2` (pixels), `T` the
//! first frame's window (bilinear at the track's first position), `I` the current frame,
//! `c` the window centre and `M` a 2 x 2 matrix (rotation, scale, shear): 6 parameters.
//! **Fit**: Gauss-Newton on `sum_o (T(o) - I(c + M o))^2` (the forward-additive Lucas-Kanade
//! of S. Baker and I. Matthews, "Lucas-Kanade 20 Years On", IJCV 2004), Jacobian
//! `[Ix ox, Ix oy, Iy ox, Iy oy, Ix, Iy]` with the current frame's central-difference
//! gradients at the warped positions, from the caller's start (the tracked position and the
//! previous frame's `M`), until the update moves no window corner by more than
//! [`AppearanceOptions::epsilon_px`].
//! **Measure**: the dissimilarity `1 - NCC` between `T` and the registered window (zero
//! for identical windows up to gain and bias, one for uncorrelated ones; a flat window counts
//! as uncorrelated), and also the RMS intensity difference (Shi and Tomasi's residual).
//! Reads outside the current frame replicate its edge pixels.

use glam::{Mat2, Vec2};

use super::gray::GrayImage;
use super::lucas_kanade::LkImage;

/// Options of the appearance check.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AppearanceOptions {
    /// Half the window side `h`, pixels: `(2h + 1)^2` samples. Default `7` (the tracker's
    /// Lucas-Kanade window, 15 x 15).
    pub half_window_px: usize,
    /// Gauss-Newton iterations at most. Default `20`.
    pub max_iterations: usize,
    /// Converged when an update moves no window corner by more than this, pixels. Default
    /// `0.01` (Lucas-Kanade's stop, [`crate::vision::lucas_kanade::LucasKanadeOptions`]).
    pub epsilon_px: f32,
    /// Drop a track whose registered window has `1 - NCC` above this. Default `0.2` (NCC
    /// below 0.8): a textured window under translation, rotation or scale registers to NCC
    /// above 0.99 (measured in the tests), and sensor noise of a tenth of the texture's
    /// standard deviation costs 0.01; a flat occluder over a third of the window, or another
    /// texture, gives 0.2 and more.
    pub max_dissimilarity: f32,
    /// Drop a track whose fitted `M` has a determinant outside `[1 / f, f]` (the window
    /// shrank or grew by more than `sqrt f` per axis since its first frame: the fit has
    /// diverged or the surface is seen too differently). Default `4.0`.
    pub max_area_ratio: f32,
}

impl Default for AppearanceOptions {
    fn default() -> Self {
        Self {
            half_window_px: 7,
            max_iterations: 20,
            epsilon_px: 0.01,
            max_dissimilarity: 0.2,
            max_area_ratio: 4.0,
        }
    }
}

/// A track's first window: `(2h + 1)^2` grey levels, row-major over `o = (i, j)`, `i, j` in
/// `-h..=h`.
#[derive(Clone, Debug, PartialEq)]
pub struct Patch {
    /// Half side `h`, pixels.
    pub half_window_px: usize,
    /// The grey levels.
    pub values: Vec<f32>,
}

impl Patch {
    /// The window of `image` centred on `center` (pixels), bilinear, edge pixels replicated
    /// outside; `None` for an empty image or a non-finite centre.
    pub fn sample(image: &GrayImage, center: Vec2, half_window_px: usize) -> Option<Self> {
        if image.data.is_empty() || !center.is_finite() {
            return None;
        }
        let values = offsets(half_window_px)
            .map(|o| image.sample_bilinear(center.x + o.x, center.y + o.y))
            .collect();
        Some(Self { half_window_px, values })
    }
}

/// The window offsets `(i, j)` in the order of [`Patch::values`].
fn offsets(half: usize) -> impl Iterator<Item = Vec2> {
    let h = half as isize;
    (-h..=h).flat_map(move |j| (-h..=h).map(move |i| Vec2::new(i as f32, j as f32)))
}

/// The outcome of [`fit_affine`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AffineFit {
    /// The fitted window centre in the current frame, pixels.
    pub center: Vec2,
    /// The fitted `M` (current-frame pixels per first-frame pixel).
    pub matrix: Mat2,
    /// `1 - NCC` between the first window and the registered one, in `[0, 2]`; `1` when
    /// either is flat (zero variance).
    pub dissimilarity: f32,
    /// RMS of `T(o) - I(c + M o)` at the fit, grey levels.
    pub rms_residual: f32,
    /// Gauss-Newton updates computed.
    pub iterations: usize,
    /// Whether an update fell below [`AppearanceOptions::epsilon_px`] (otherwise the
    /// iteration budget ran out, or the normal equations were singular or not finite and the
    /// last estimate was kept).
    pub converged: bool,
}

impl AffineFit {
    /// Whether the track passes the check: finite, dissimilarity at most
    /// `max_dissimilarity`, `det M` within `[1 / max_area_ratio, max_area_ratio]`.
    pub fn passes(&self, options: &AppearanceOptions) -> bool {
        let det = self.matrix.determinant();
        let r = options.max_area_ratio;
        self.dissimilarity.is_finite()
            && self.dissimilarity <= options.max_dissimilarity
            && det.is_finite()
            && det * r >= 1.0
            && det <= r
    }
}

/// Registers `template` in `current` (module's fit) from the centre `center` and matrix
/// `matrix` (pixels; the identity for a first check) and measures the dissimilarity. The
/// window size is the template's.
#[allow(clippy::needless_range_loop)] // the 6 x 6 normal equations, symmetrised by index.
pub fn fit_affine(
    template: &Patch,
    current: &LkImage,
    center: Vec2,
    matrix: Mat2,
    options: &AppearanceOptions,
) -> AffineFit {
    let offs: Vec<Vec2> = offsets(template.half_window_px).collect();
    let mut fit = AffineFit {
        center,
        matrix,
        dissimilarity: 1.0,
        rms_residual: 0.0,
        iterations: 0,
        converged: false,
    };
    if current.image.data.is_empty()
        || !center.is_finite()
        || !matrix.is_finite()
        || offs.len() != template.values.len()
    {
        return fit;
    }
    let reach = template.half_window_px as f32;
    for _ in 0..options.max_iterations {
        // Normal equations H p = g of the 6 parameters [m00, m01, m10, m11, cx, cy] (glam's
        // Mat2 is column-major: x_axis = (m00, m10), y_axis = (m01, m11)).
        let mut hess = [[0.0f64; 6]; 6];
        let mut grad = [0.0f64; 6];
        for (o, &t) in offs.iter().zip(&template.values) {
            let q = fit.center + fit.matrix * *o;
            let r = (t - current.image.sample_bilinear(q.x, q.y)) as f64;
            let (ix, iy) = (
                current.gx.sample_bilinear(q.x, q.y) as f64,
                current.gy.sample_bilinear(q.x, q.y) as f64,
            );
            let (ox, oy) = (o.x as f64, o.y as f64);
            let j = [ix * ox, ix * oy, iy * ox, iy * oy, ix, iy];
            for a in 0..6 {
                grad[a] += j[a] * r;
                for b in a..6 {
                    hess[a][b] += j[a] * j[b];
                }
            }
        }
        for a in 0..6 {
            for b in 0..a {
                hess[a][b] = hess[b][a];
            }
        }
        let Some(p) = solve6(hess, grad) else { break };
        fit.iterations += 1;
        let dm = Mat2::from_cols(Vec2::new(p[0] as f32, p[2] as f32), Vec2::new(p[1] as f32, p[3] as f32));
        let dc = Vec2::new(p[4] as f32, p[5] as f32);
        if !(dm.is_finite() && dc.is_finite()) {
            break;
        }
        fit.matrix += dm;
        fit.center += dc;
        // The largest corner move: |dc + dM o| over the corners o = (+-h, +-h).
        let corner_move = [(-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)]
            .iter()
            .map(|&(sx, sy)| (dc + dm * Vec2::new(sx * reach, sy * reach)).length())
            .fold(0.0f32, f32::max);
        if corner_move < options.epsilon_px {
            fit.converged = true;
            break;
        }
    }
    let warped: Vec<f32> = offs
        .iter()
        .map(|o| {
            let q = fit.center + fit.matrix * *o;
            current.image.sample_bilinear(q.x, q.y)
        })
        .collect();
    let n = warped.len().max(1) as f64;
    let sq: f64 = template
        .values
        .iter()
        .zip(&warped)
        .map(|(&t, &v)| ((t - v) as f64).powi(2))
        .sum();
    fit.rms_residual = (sq / n).sqrt() as f32;
    fit.dissimilarity = 1.0 - ncc(&template.values, &warped);
    fit
}

/// Normalised cross-correlation of two equally long sample vectors, in `[-1, 1]`; `0` when
/// either has (almost) no variance: relative variance below `1e-12` grey^2 per sample, far
/// under one 8-bit level's quantisation noise (`1 / (12 * 255^2) = 1.3e-6`).
pub fn ncc(a: &[f32], b: &[f32]) -> f32 {
    let n = a.len().min(b.len());
    if n == 0 {
        return 0.0;
    }
    let mean = |v: &[f32]| v[..n].iter().map(|&x| x as f64).sum::<f64>() / n as f64;
    let (ma, mb) = (mean(a), mean(b));
    let (mut sab, mut saa, mut sbb) = (0.0f64, 0.0f64, 0.0f64);
    for (&x, &y) in a[..n].iter().zip(&b[..n]) {
        let (x, y) = (x as f64 - ma, y as f64 - mb);
        sab += x * y;
        saa += x * x;
        sbb += y * y;
    }
    let floor = 1e-12 * n as f64;
    if saa <= floor || sbb <= floor {
        return 0.0;
    }
    (sab / (saa * sbb).sqrt()).clamp(-1.0, 1.0) as f32
}

/// Solves the 6 x 6 system by Gaussian elimination with partial pivoting; `None` when a pivot
/// is zero or not finite, or relatively below `1e-12` of the largest diagonal entry.
#[allow(clippy::needless_range_loop)] // Gaussian elimination reads two rows by index.
fn solve6(mut m: [[f64; 6]; 6], mut v: [f64; 6]) -> Option<[f64; 6]> {
    let scale = (0..6).map(|i| m[i][i].abs()).fold(0.0f64, f64::max);
    if !(scale.is_finite() && scale > 0.0) {
        return None;
    }
    for col in 0..6 {
        let pivot = (col..6).max_by(|&a, &b| m[a][col].abs().total_cmp(&m[b][col].abs()))?;
        let usable = m[pivot][col].abs() > 1e-12 * scale;
        if !usable {
            return None;
        }
        m.swap(col, pivot);
        v.swap(col, pivot);
        for row in col + 1..6 {
            let f = m[row][col] / m[col][col];
            for k in col..6 {
                m[row][k] -= f * m[col][k];
            }
            v[row] -= f * v[col];
        }
    }
    let mut x = [0.0f64; 6];
    for row in (0..6).rev() {
        let s: f64 = (row + 1..6).map(|k| m[row][k] * x[k]).sum();
        x[row] = (v[row] - s) / m[row][row];
    }
    x.iter().all(|x| x.is_finite()).then_some(x)
}

#[cfg(test)]
#[path = "klt_appearance_tests.rs"]
mod tests;
