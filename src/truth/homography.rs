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

/// The homography mapping homogeneous pixel coordinates of view `a` to those of view `b` for points of
/// the plane `n·X = d` (world coordinates at frame a; `n` unit, `d` in metres) that move by `motion`
/// between the frames. See the module documentation for the formula and normalisation.
pub fn plane_homography(a: &PinholeView, b: &PinholeView, n: DVec3, d: f64, motion: &AffineMotion) -> DMat3 {
    let m = motion.linear;
    let u = m * a.centre + motion.translation - b.centre;
    let outer = DMat3::from_cols(u * n.x, u * n.y, u * n.z);
    let h = b.k * b.r * (outer + m * (d - n.dot(a.centre))) * a.r.transpose() * a.k.inverse();
    normalise(h)
}

/// Maps pixel `p` by `h` (homogeneous division); `None` when the result is at infinity or not finite.
pub fn apply(h: &DMat3, p: DVec2) -> Option<DVec2> {
    let q = *h * p.extend(1.0);
    let r = DVec2::new(q.x / q.z, q.y / q.z);
    (q.z != 0.0 && r.is_finite()).then_some(r)
}

/// Scales `h` to `H[2][2] = 1`, or to unit Frobenius norm when `|H[2][2]| <= 1e-12 ‖H‖_F`.
fn normalise(h: DMat3) -> DMat3 {
    let fro = h.to_cols_array().iter().map(|v| v * v).sum::<f64>().sqrt();
    let h22 = h.z_axis.z;
    if h22.abs() > 1e-12 * fro {
        h * (1.0 / h22)
    } else if fro > 0.0 && fro.is_finite() {
        h * (1.0 / fro)
    } else {
        h
    }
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
mod tests {
    use super::*;
    use glam::Vec3;

    /// Deterministic pseudo-random numbers in [-1, 1) (64-bit LCG, Knuth's MMIX constants).
    struct Lcg(u64);

    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        }

        fn vec3(&mut self) -> DVec3 {
            DVec3::new(self.next(), self.next(), self.next())
        }

        fn rotation(&mut self, max_angle: f64) -> DMat3 {
            DMat3::from_axis_angle(self.vec3().normalize(), max_angle * self.next())
        }
    }

    fn intrinsics(fx: f64, fy: f64, cx: f64, cy: f64) -> DMat3 {
        DMat3::from_cols(
            DVec3::new(fx, 0.0, 0.0),
            DVec3::new(0.0, fy, 0.0),
            DVec3::new(cx, cy, 1.0),
        )
    }

    /// World-to-camera rotation looking from `eye` at `target` (OpenCV axes, world +y up).
    fn look_at(eye: DVec3, target: DVec3) -> DMat3 {
        let f = (target - eye).normalize();
        let right = f.cross(DVec3::Y).normalize();
        let down = f.cross(right);
        DMat3::from_cols(right, down, f).transpose()
    }

    fn max_abs_diff(a: &DMat3, b: &DMat3) -> f64 {
        a.to_cols_array()
            .iter()
            .zip(b.to_cols_array())
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    }

    #[test]
    fn maps_moving_plane_points_between_random_views() {
        let mut rng = Lcg(0x5eed);
        for _case in 0..8 {
            let n = rng.vec3().normalize();
            let d = 3.0 * rng.next();
            let (e1, e2) = n.any_orthonormal_pair();
            let p0 = n * d + e1 * rng.next() + e2 * rng.next();
            let scale = 1.0 + 0.2 * rng.next();
            let motion = AffineMotion {
                linear: rng.rotation(0.5) * scale,
                translation: 0.3 * rng.vec3(),
            };
            let c_a = p0 + 4.0 * n + rng.vec3();
            let c_b = motion.apply(p0) + 4.0 * (motion.linear * n).normalize() + rng.vec3();
            let a = PinholeView {
                k: intrinsics(800.0 + 50.0 * rng.next(), 780.0, 319.5, 239.5),
                r: rng.rotation(0.1) * look_at(c_a, p0),
                centre: c_a,
            };
            let b = PinholeView {
                k: intrinsics(600.0, 610.0 + 20.0 * rng.next(), 399.5 + rng.next(), 299.5),
                r: rng.rotation(0.1) * look_at(c_b, motion.apply(p0)),
                centre: c_b,
            };
            let h = plane_homography(&a, &b, n, d, &motion);
            assert!((h.z_axis.z - 1.0).abs() < 1e-15);
            for _pt in 0..6 {
                let x = p0 + e1 * rng.next() + e2 * rng.next();
                assert!((n.dot(x) - d).abs() < 1e-12);
                let xa = a.project(x).expect("in front of a");
                let xb = b.project(motion.apply(x)).expect("in front of b");
                let got = apply(&h, xa).unwrap();
                assert!(got.distance(xb) < 1e-9, "{got} vs {xb}");
            }
        }
    }

    #[test]
    fn identity_when_nothing_moves() {
        let c = DVec3::new(1.0, 2.0, 3.0);
        let view = PinholeView {
            k: intrinsics(500.0, 500.0, 319.5, 239.5),
            r: look_at(c, DVec3::ZERO),
            centre: c,
        };
        let h = plane_homography(&view, &view, DVec3::Y, -0.5, &AffineMotion::IDENTITY);
        assert!(max_abs_diff(&h, &DMat3::IDENTITY) < 1e-12, "{h}");
    }

    #[test]
    fn pure_camera_rotation_is_the_infinite_homography_for_any_plane() {
        let mut rng = Lcg(42);
        let c = DVec3::new(0.5, 1.5, 4.0);
        let a = PinholeView {
            k: intrinsics(700.0, 690.0, 320.0, 240.0),
            r: rng.rotation(1.0),
            centre: c,
        };
        let b = PinholeView {
            k: intrinsics(900.0, 910.0, 300.0, 250.0),
            r: rng.rotation(1.0),
            centre: c,
        };
        let want = normalise(b.k * b.r * a.r.transpose() * a.k.inverse());
        for (n, d) in [(DVec3::Y, 0.0), (DVec3::new(1.0, 2.0, -2.0) / 3.0, 7.0)] {
            let h = plane_homography(&a, &b, n, d, &AffineMotion::IDENTITY);
            assert!(max_abs_diff(&h, &want) < 1e-12, "{h} vs {want}");
        }
    }

    #[test]
    fn from_extrinsics_and_motion_between() {
        let mut rng = Lcg(7);
        let (r, t) = (rng.rotation(2.0), rng.vec3());
        let view = PinholeView::from_extrinsics(DMat3::IDENTITY, r, t);
        assert!((r * view.centre + t).length() < 1e-15);

        let (l_a, t_a, l_b, t_b) = (rng.rotation(2.0) * 1.5, rng.vec3(), rng.rotation(2.0) * 0.7, rng.vec3());
        let m = AffineMotion::between(l_a, t_a, l_b, t_b).unwrap();
        let x = rng.vec3();
        assert!((m.apply(l_a * x + t_a) - (l_b * x + t_b)).length() < 1e-14);
        assert!(AffineMotion::between(DMat3::ZERO, t_a, l_b, t_b).is_none());
    }

    #[test]
    fn apply_and_normalisation_edge_cases() {
        let h = DMat3::from_cols(DVec3::X, DVec3::Y, DVec3::new(0.0, 0.0, 2.0));
        assert_eq!(apply(&h, DVec2::new(4.0, 6.0)), Some(DVec2::new(2.0, 3.0)));
        let at_infinity = DMat3::from_cols(DVec3::new(1.0, 0.0, 1.0), DVec3::Y, DVec3::ZERO);
        assert_eq!(apply(&at_infinity, DVec2::ZERO), None);
        let h = normalise(DMat3::from_cols(
            DVec3::new(3.0, 0.0, 0.0),
            DVec3::new(0.0, 4.0, 0.0),
            DVec3::ZERO,
        ));
        let want = DMat3::from_cols(DVec3::new(0.6, 0.0, 0.0), DVec3::new(0.0, 0.8, 0.0), DVec3::ZERO);
        assert!(max_abs_diff(&h, &want) < 1e-15, "{h}");
    }

    #[test]
    fn fit_plane_recovers_an_exact_plane() {
        // Integer points on x + y + z = 3 (exact in f32), far from the origin in-plane.
        let mut pts = Vec::new();
        for i in -3..=3 {
            for j in -2..=4 {
                let (x, y) = (100.0 + i as f32, -50.0 + j as f32);
                pts.push(Vec3::new(x, y, 3.0 - x - y));
            }
        }
        let (n, d, res) = fit_plane(&pts).unwrap();
        let want = DVec3::ONE / 3f64.sqrt();
        assert!((n - want).length() < 1e-12, "{n}");
        assert!((d - 3f64.sqrt()).abs() < 1e-10, "{d}");
        assert!(res < 1e-10, "{res}");
    }

    #[test]
    fn fit_plane_reports_the_residual_of_non_planar_points() {
        // Two pairs at heights ±0.1 about z = 0: the best plane is z = 0 (normal +z), residual 0.1.
        let pts = [
            Vec3::new(1.0, 0.0, 0.1),
            Vec3::new(-1.0, 0.0, 0.1),
            Vec3::new(0.0, 1.0, -0.1),
            Vec3::new(0.0, -1.0, -0.1),
        ];
        let (n, d, res) = fit_plane(&pts).unwrap();
        assert!((n - DVec3::Z).length() < 1e-12 && d.abs() < 1e-12, "{n} {d}");
        assert!((res - 0.1).abs() < 1e-7, "{res}");
        // A plane with negative-dominant normal is reported with the flipped (positive) normal.
        let pts = [
            Vec3::new(0.0, 0.0, -2.0),
            Vec3::new(1.0, 0.0, -2.0),
            Vec3::new(0.0, 1.0, -2.0),
        ];
        let (n, d, _) = fit_plane(&pts).unwrap();
        assert_eq!((n, d), (DVec3::Z, -2.0));
    }

    #[test]
    fn fit_plane_rejects_degenerate_sets() {
        assert!(fit_plane(&[Vec3::ZERO, Vec3::X]).is_none());
        assert!(fit_plane(&[Vec3::ZERO, Vec3::X, Vec3::X * 2.0, Vec3::X * 5.0]).is_none());
        assert!(fit_plane(&[Vec3::ONE; 5]).is_none());
        assert!(fit_plane(&[Vec3::ZERO, Vec3::X, Vec3::new(0.0, f32::NAN, 0.0)]).is_none());
    }

    #[test]
    fn jacobi_eigenpairs_satisfy_the_definition() {
        let m = [[4.0, 1.0, -2.0], [1.0, 3.0, 0.5], [-2.0, 0.5, 1.0]];
        let (vals, vecs) = symmetric_eigen(m);
        let mat = DMat3::from_cols_array_2d(&m); // symmetric, so layout does not matter
        for (l, v) in vals.iter().zip(vecs) {
            assert!((v.length() - 1.0).abs() < 1e-12);
            assert!((mat * v - v * *l).length() < 1e-12, "{l} {v}");
        }
        assert!((vals.iter().sum::<f64>() - 8.0).abs() < 1e-12);
    }
}
