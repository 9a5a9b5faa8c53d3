//! Homography induced by a (moving) plane between two pinhole views, and least-squares plane fitting.
//!
//! Derivation (Hartley and Zisserman, "Multiple View Geometry", 2nd ed., §13.1, extended to a plane that
//! moves by an affine map between the frames). A pixel `x_a` (homogeneous, camsim pixel coordinates:
//! centre of the top-left pixel at (0, 0)) of view a back-projects to the ray `X = C_a + λ r` with
//! `r = R_aᵀ K_a⁻¹ x_a`; it meets the plane `n·X = d` at `λ = (d − n·C_a) / (n·r)`. The point moves to
//! `X_b = A X + c` and is seen in view b at `x_b ~ K_b R_b (X_b − C_b)`. Multiplying by `n·r`:
//!
//! `H = K_b R_b [ (A C_a + c − C_b) nᵀ + (d − n·C_a) A ] R_aᵀ K_a⁻¹`,
//!
//! normalised so that `H[2][2] = 1`, or to unit Frobenius norm when `|H[2][2]|` is below `1e-12` of the
//! norm. H is exact for pinhole projection. With lens distortion it maps *undistorted* pixel coordinates
//! (those of the pinhole `K`), so distorted pixels must be undistorted before and re-distorted after.
//! Camera conventions: OpenCV camera frame (x right, y down, z forward), `x_cam = R x_world + t`,
//! camera centre `C = −Rᵀ t`, `K = [[fx, s, cx], [0, fy, cy], [0, 0, 1]]`. H is degenerate (rank 1) when
//! camera a lies in the plane (`d = n·C_a`).

use glam::{DMat3, DVec2, DVec3};

use crate::geometry::Homography;

/// A pinhole view: intrinsics, world-to-camera rotation and camera centre, all in f64.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PinholeView {
    /// Intrinsic matrix `[[fx, s, cx], [0, fy, cy], [0, 0, 1]]` in pixels (glam stores it column-major).
    pub k: DMat3,
    /// World-to-camera rotation `R` of `x_cam = R x_world + t` (OpenCV camera axes).
    pub r: DMat3,
    /// Camera centre `C = −Rᵀ t` in world coordinates (metres).
    pub centre: DVec3,
}

impl PinholeView {
    /// Builds a view from camsim extrinsics `x_cam = R x_world + t`.
    pub fn from_extrinsics(k: DMat3, r: DMat3, t: DVec3) -> Self {
        Self {
            k,
            r,
            centre: -(r.transpose() * t),
        }
    }

    /// Pinhole projection of world point `x` to pixel coordinates; `None` when it is not in front of the
    /// camera (camera-frame z <= 0).
    pub fn project(&self, x: DVec3) -> Option<DVec2> {
        let p = self.k * (self.r * (x - self.centre));
        (p.z > 0.0).then(|| DVec2::new(p.x / p.z, p.y / p.z))
    }
}

/// An affine motion `X_b = linear · X_a + translation` of world points from frame a to frame b
/// (a rigid motion when `linear` is a rotation; rotation times uniform scale is also exact).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AffineMotion {
    /// The matrix `A` (dimensionless).
    pub linear: DMat3,
    /// The translation `c` in metres.
    pub translation: DVec3,
}

impl AffineMotion {
    /// No motion.
    pub const IDENTITY: Self = Self {
        linear: DMat3::IDENTITY,
        translation: DVec3::ZERO,
    };

    /// The motion of an object whose object-to-world transform is `x ↦ L_a x + t_a` at frame a and
    /// `x ↦ L_b x + t_b` at frame b: `A = L_b L_a⁻¹`, `c = t_b − A t_a`. `None` when `L_a` is singular.
    pub fn between(l_a: DMat3, t_a: DVec3, l_b: DMat3, t_b: DVec3) -> Option<Self> {
        let det = l_a.determinant();
        if !(det.abs() > 0.0 && det.is_finite()) {
            return None;
        }
        let linear = l_b * l_a.inverse();
        Some(Self {
            linear,
            translation: t_b - linear * t_a,
        })
    }

    /// Applies the motion to a world point.
    pub fn apply(&self, x: DVec3) -> DVec3 {
        self.linear * x + self.translation
    }
}

/// The homography mapping pixel coordinates of view `a` to those of view `b` for points of the plane
/// `n·X = d` (world coordinates at frame a; `n` unit, `d` in metres) that move by `motion` between the
/// frames, scaled by [`Homography::normalised_or_unit_norm`]. See the module documentation for the
/// formula.
pub fn plane_homography_map(a: &PinholeView, b: &PinholeView, n: DVec3, d: f64, motion: &AffineMotion) -> Homography {
    let m = motion.linear;
    let u = m * a.centre + motion.translation - b.centre;
    let outer = DMat3::from_cols(u * n.x, u * n.y, u * n.z);
    let h = b.k * b.r * (outer + m * (d - n.dot(a.centre))) * a.r.transpose() * a.k.inverse();
    Homography::from_dmat3(h).normalised_or_unit_norm()
}

/// Least-squares plane through `points`: returns `(n, d, max_abs_residual)` with unit normal `n`,
/// offset `d` (so `n·X = d` on the plane, in the units of the points) and the largest `|n·p − d|`.
///
/// The plane passes through the centroid and its normal is the eigenvector of the smallest eigenvalue of
/// the 3x3 covariance matrix (total least squares, i.e. orthogonal distance regression), computed in f64
/// with cyclic Jacobi rotations. Sign convention: the largest-magnitude component of `n` is positive
/// (the first such on ties). Returns `None` for fewer than 3 points, non-finite input, or (nearly)
/// collinear or coincident points, where the second-largest covariance eigenvalue is at most `1e-10`
/// of the largest (a spread ratio of 1e-5) and the normal is not defined.
pub fn fit_plane(points: &[glam::Vec3]) -> Option<(DVec3, f64, f64)> {
    if points.len() < 3 || points.iter().any(|p| !p.is_finite()) {
        return None;
    }
    let pts: Vec<DVec3> = points.iter().map(|p| p.as_dvec3()).collect();
    let centroid = pts.iter().sum::<DVec3>() / pts.len() as f64;
    let mut cov = [[0.0f64; 3]; 3];
    for p in &pts {
        let q = (*p - centroid).to_array();
        for (i, row) in cov.iter_mut().enumerate() {
            for (j, c) in row.iter_mut().enumerate() {
                *c += q[i] * q[j];
            }
        }
    }
    let (values, vectors) = symmetric_eigen(cov);
    let mut order = [0, 1, 2];
    order.sort_by(|&i, &j| values[i].total_cmp(&values[j]));
    if values[order[1]] <= 1e-10 * values[order[2]] {
        return None;
    }
    let mut n = vectors[order[0]].normalize();
    let abs = n.abs();
    let major = if abs.x >= abs.y && abs.x >= abs.z {
        n.x
    } else if abs.y >= abs.z {
        n.y
    } else {
        n.z
    };
    if major < 0.0 {
        n = -n;
    }
    let d = n.dot(centroid);
    let residual = pts.iter().map(|p| (n.dot(*p) - d).abs()).fold(0.0, f64::max);
    Some((n, d, residual))
}

/// Eigen-decomposition of a symmetric 3x3 matrix by cyclic Jacobi rotations (Numerical Recipes §11.1):
/// returns the eigenvalues and the matching unit eigenvectors, in no particular order.
fn symmetric_eigen(mut a: [[f64; 3]; 3]) -> ([f64; 3], [DVec3; 3]) {
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let scale: f64 = a.iter().flatten().map(|x| x * x).sum::<f64>();
    for _sweep in 0..64 {
        let off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
        if off <= 1e-36 * scale {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if a[p][q] == 0.0 {
                continue;
            }
            let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            // a <- Jᵀ a J with J the rotation in the (p, q) plane: J_pp = J_qq = c, J_pq = s, J_qp = −s.
            for row in &mut a {
                let (akp, akq) = (row[p], row[q]);
                row[p] = c * akp - s * akq;
                row[q] = s * akp + c * akq;
            }
            let (rp, rq) = (a[p], a[q]);
            a[p] = std::array::from_fn(|k| c * rp[k] - s * rq[k]);
            a[q] = std::array::from_fn(|k| s * rp[k] + c * rq[k]);
            for row in &mut v {
                let (vp, vq) = (row[p], row[q]);
                row[p] = c * vp - s * vq;
                row[q] = s * vp + c * vq;
            }
        }
    }
    let col = |j: usize| DVec3::new(v[0][j], v[1][j], v[2][j]);
    ([a[0][0], a[1][1], a[2][2]], [col(0), col(1), col(2)])
}

#[cfg(test)]
#[path = "homography_tests.rs"]
mod tests;
