//! The plane projective map between two images: one type for the fitters (vision's DLT and
//! RANSAC), the truth (a moving plane seen by two cameras) and the metrics (corner error).
//!
//! Convention: `Homography(m)` maps pixel coordinates of image `a` to those of image `b`,
//! `[x' w, y' w, w]^T = m [x, y, 1]^T` with `m` row-major (`m[row][column]`), pixel centres at
//! integers and the top-left pixel's centre at `(0, 0)` (x right, y down). It is defined up to
//! scale; [`Homography::normalised`] scales it to `m[2][2] = 1`, the form the fitters and the
//! truth files use. All numerics are f64.

use glam::{DMat3, DVec2};

use super::linalg::{Mat3, Normaliser, det3, frobenius, jacobi_svd, mat3_mul};

/// A plane projective map `[x' w, y' w, w]^T = H [x, y, 1]^T`, row-major, pixels of image `a`
/// to pixels of image `b` (see the module docs for the pixel convention). Serialised as the
/// row-major 3x3 array (`[[h00, h01, h02], [h10, h11, h12], [h20, h21, h22]]`), the form of
/// `labels.json` and `homography.json`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(transparent)]
pub struct Homography(pub [[f64; 3]; 3]);

impl Default for Homography {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Homography {
    /// The identity map.
    pub const IDENTITY: Self = Self([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);

    /// The identity map.
    pub fn identity() -> Self {
        Self::IDENTITY
    }

    /// The map of a glam matrix (column-major storage, the same mathematical matrix).
    pub fn from_dmat3(m: DMat3) -> Self {
        Self([m.row(0).to_array(), m.row(1).to_array(), m.row(2).to_array()])
    }

    /// The same matrix as a glam `DMat3`.
    pub fn to_dmat3(&self) -> DMat3 {
        DMat3::from_cols_array_2d(&self.0).transpose()
    }

    /// The image of `p` by the plain homogeneous division, px; `None` when `w = 0` exactly or
    /// the result is not finite (the point goes to infinity, or input is NaN).
    #[inline]
    pub fn apply(&self, p: DVec2) -> Option<DVec2> {
        let h = &self.0;
        let q = |r: usize| h[r][0] * p.x + h[r][1] * p.y + h[r][2];
        let w = q(2);
        let out = DVec2::new(q(0) / w, q(1) / w);
        (w != 0.0 && out.x.is_finite() && out.y.is_finite()).then_some(out)
    }

    /// The image of `p`, px, or `None` where it is not finite or lies near the line at
    /// infinity: `|w|` below `1e-12` of the sum of its terms' magnitudes (the fitters' and
    /// RANSAC's guard against points that a near-degenerate estimate flings far away).
    #[inline]
    pub fn apply_guarded(&self, p: DVec2) -> Option<DVec2> {
        let (h, x, y) = (&self.0, p.x, p.y);
        let w = h[2][0] * x + h[2][1] * y + h[2][2];
        let w_scale = (h[2][0] * x).abs() + (h[2][1] * y).abs() + h[2][2].abs();
        // NaN input falls through to the finiteness check below.
        if w.abs() <= 1e-12 * w_scale {
            return None;
        }
        let u = (h[0][0] * x + h[0][1] * y + h[0][2]) / w;
        let v = (h[1][0] * x + h[1][1] * y + h[1][2]) / w;
        (u.is_finite() && v.is_finite()).then_some(DVec2::new(u, v))
    }

    /// The inverse map (adjugate over determinant), scaled by [`Self::normalised`]; `None` if
    /// `H` is singular (|det| below `1e-12` of the cubed Frobenius norm), not finite, or its
    /// inverse cannot be scaled to `H[2][2] = 1`.
    pub fn inverse(&self) -> Option<Self> {
        let h = &self.0;
        let norm = frobenius(h);
        let det = det3(h);
        if !(det.is_finite() && norm > 0.0 && det.abs() > 1e-12 * norm * norm * norm) {
            return None;
        }
        let mut inv = [[0.0; 3]; 3];
        for (r, row) in inv.iter_mut().enumerate() {
            for (c, v) in row.iter_mut().enumerate() {
                // adj(H)[r][c] is the cofactor of H[c][r].
                let (r1, r2) = ((c + 1) % 3, (c + 2) % 3);
                let (c1, c2) = ((r + 1) % 3, (r + 2) % 3);
                *v = (h[r1][c1] * h[r2][c2] - h[r1][c2] * h[r2][c1]) / det;
            }
        }
        Self(inv).normalised()
    }

    /// The same map scaled to `H[2][2] = 1`; `None` when that entry is negligible (`|H[2][2]|`
    /// at most `1e-12` of the Frobenius norm) or an entry is not finite.
    pub fn normalised(&self) -> Option<Self> {
        let h = &self.0;
        let norm = frobenius(h);
        if !(norm.is_finite() && h[2][2].abs() > 1e-12 * norm) {
            return None;
        }
        let s = 1.0 / h[2][2];
        Some(Self(h.map(|row| row.map(|v| v * s))))
    }

    /// [`Self::normalised`], falling back to unit Frobenius norm when `H[2][2]` is negligible
    /// (a plane through the first camera's centre), and to `self` when the norm is 0 or not
    /// finite. The truth's homographies use this form.
    pub fn normalised_or_unit_norm(&self) -> Self {
        if let Some(h) = self.normalised() {
            return h;
        }
        let fro = frobenius(&self.0);
        if fro > 0.0 && fro.is_finite() {
            let s = 1.0 / fro;
            Self(self.0.map(|row| row.map(|v| v * s)))
        } else {
            *self
        }
    }

    /// The homography mapping `src_i` to `dst_i` by the normalised DLT (Hartley & Zisserman,
    /// *Multiple View Geometry*, 2nd ed., algorithm 4.2): each point set is translated to
    /// centroid 0 and scaled to mean distance `sqrt 2` (similarities `T`, `T'`); each
    /// correspondence gives the two rows `[0, 0, 0, -x, -y, -1, y'x, y'y, y']` and
    /// `[x, y, 1, 0, 0, 0, -x'x, -x'y, -x']` of `A` (their equation 4.3 with `w = w' = 1`); `h` is
    /// the right singular vector of `A` for the smallest singular value (one-sided Jacobi SVD
    /// of `A` itself, not of `A^T A`, for accuracy); `H = T'^-1 H_hat T`, scaled to
    /// `H[2][2] = 1`. Exact for `n = 4` points in general position, the algebraic least-squares
    /// fit for `n > 4`. `None` if the lengths differ, `n < 4`, a value is not finite, the
    /// configuration is degenerate (rank of `A` below 8: the second-smallest singular value
    /// under `1e-8` of the largest, e.g. three of four points collinear), the fit is a
    /// singular matrix, or `H[2][2]` is negligible (it cannot be scaled to 1).
    pub fn from_dlt(src: &[DVec2], dst: &[DVec2]) -> Option<Self> {
        if src.len() != dst.len() || src.len() < 4 {
            return None;
        }
        let (ns, nd) = (Normaliser::hartley(src)?, Normaliser::hartley(dst)?);
        let rows = 2 * src.len();
        // Column-major: column j of A is a[j * rows .. (j + 1) * rows].
        let mut a = vec![0.0; 9 * rows];
        for (i, (&p, &q)) in src.iter().zip(dst).enumerate() {
            let (s, d) = (ns.apply(p), nd.apply(q));
            let (x, y, u, v) = (s.x, s.y, d.x, d.y);
            let r1 = [0.0, 0.0, 0.0, -x, -y, -1.0, v * x, v * y, v];
            let r2 = [x, y, 1.0, 0.0, 0.0, 0.0, -u * x, -u * y, -u];
            for j in 0..9 {
                a[j * rows + 2 * i] = r1[j];
                a[j * rows + 2 * i + 1] = r2[j];
            }
        }
        let (sigma, v) = jacobi_svd::<9>(&mut a, rows);
        let mut order: Vec<usize> = (0..9).collect();
        order.sort_by(|&i, &j| sigma[i].total_cmp(&sigma[j]));
        let (smallest, second, largest) = (order[0], order[1], order[8]);
        if sigma[second] <= 1e-8 * sigma[largest] {
            return None;
        }
        let mut hat: Mat3 = [[0.0; 3]; 3];
        for (k, value) in hat.iter_mut().flatten().enumerate() {
            *value = v[k * 9 + smallest];
        }
        if det3(&hat).abs() <= 1e-10 * frobenius(&hat).powi(3) {
            return None;
        }
        Self(mat3_mul(&mat3_mul(&nd.inverse_matrix(), &hat), &ns.matrix())).normalised()
    }
}

#[cfg(test)]
#[path = "homography_tests.rs"]
mod tests;
