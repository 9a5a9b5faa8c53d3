//! Small dense linear algebra for the 2-D fitters: Hartley's point normalisation, 3x3 products
//! and determinants on row-major arrays, and a one-sided Jacobi SVD. Crate-internal.

use glam::DVec2;

/// Row-major 3x3 matrix.
pub(crate) type Mat3 = [[f64; 3]; 3];

/// The mean of the points, `None` if there are none or any coordinate is not finite.
pub(crate) fn centroid(points: &[DVec2]) -> Option<DVec2> {
    if points.is_empty() || points.iter().any(|p| !(p.x.is_finite() && p.y.is_finite())) {
        return None;
    }
    let n = points.len() as f64;
    let (sx, sy) = points.iter().fold((0.0, 0.0), |(a, b), p| (a + p.x, b + p.y));
    Some(DVec2::new(sx / n, sy / n))
}

/// Hartley's isotropic normalisation `p -> s (p - c)` (Hartley & Zisserman, *Multiple View
/// Geometry*, 2nd ed., section 4.4.4): centroid `c` to the origin, mean distance from it
/// `sqrt 2`.
pub(crate) struct Normaliser {
    cx: f64,
    cy: f64,
    s: f64,
}

impl Normaliser {
    /// `None` for no points, non-finite input or all points coincident.
    pub(crate) fn hartley(points: &[DVec2]) -> Option<Self> {
        let c = centroid(points)?;
        let (cx, cy) = (c.x, c.y);
        let mean = points.iter().map(|p| (p.x - cx).hypot(p.y - cy)).sum::<f64>() / points.len() as f64;
        let span = points.iter().map(|p| p.x.abs().max(p.y.abs())).fold(0.0, f64::max);
        (mean > 1e-12 * span && mean > 0.0).then(|| Self {
            cx,
            cy,
            s: std::f64::consts::SQRT_2 / mean,
        })
    }

    /// The normalised point `s (p - c)`.
    pub(crate) fn apply(&self, p: DVec2) -> DVec2 {
        DVec2::new(self.s * (p.x - self.cx), self.s * (p.y - self.cy))
    }

    /// The normalisation as a homogeneous matrix `T`.
    pub(crate) fn matrix(&self) -> Mat3 {
        let s = self.s;
        [[s, 0.0, -s * self.cx], [0.0, s, -s * self.cy], [0.0, 0.0, 1.0]]
    }

    /// `T^-1`.
    pub(crate) fn inverse_matrix(&self) -> Mat3 {
        let t = 1.0 / self.s;
        [[t, 0.0, self.cx], [0.0, t, self.cy], [0.0, 0.0, 1.0]]
    }
}

/// `a b`.
pub(crate) fn mat3_mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut out = [[0.0; 3]; 3];
    for (r, row) in out.iter_mut().enumerate() {
        for (c, v) in row.iter_mut().enumerate() {
            *v = (0..3).map(|k| a[r][k] * b[k][c]).sum();
        }
    }
    out
}

/// The determinant (cofactor expansion along the first row).
pub(crate) fn det3(h: &Mat3) -> f64 {
    h[0][0] * (h[1][1] * h[2][2] - h[1][2] * h[2][1]) - h[0][1] * (h[1][0] * h[2][2] - h[1][2] * h[2][0])
        + h[0][2] * (h[1][0] * h[2][1] - h[1][1] * h[2][0])
}

/// The Frobenius norm (entries summed row by row).
pub(crate) fn frobenius(h: &Mat3) -> f64 {
    h.iter().flatten().map(|v| v * v).sum::<f64>().sqrt()
}

/// One-sided (Hestenes) Jacobi SVD of the `rows x N` matrix stored column-major in `a`:
/// rotates column pairs until all are orthogonal (or negligible: squared norm below `1e-30`
/// of `|A|_F^2`), so `A V = U Sigma`. Returns the singular
/// values (column norms, unsorted) and `V` row-major (`v[i * N + j]` is row i of column j).
/// `a` is overwritten by `U Sigma`.
pub(crate) fn jacobi_svd<const N: usize>(a: &mut [f64], rows: usize) -> ([f64; N], Vec<f64>) {
    let mut v = vec![0.0; N * N];
    for i in 0..N {
        v[i * N + i] = 1.0;
    }
    let negligible = 1e-30 * a.iter().map(|x| x * x).sum::<f64>();
    for _sweep in 0..60 {
        let mut rotated = false;
        for p in 0..N - 1 {
            for q in p + 1..N {
                let (cp, cq) = (&a[p * rows..(p + 1) * rows], &a[q * rows..(q + 1) * rows]);
                let (mut alpha, mut beta, mut gamma) = (0.0, 0.0, 0.0);
                for (x, y) in cp.iter().zip(cq) {
                    alpha += x * x;
                    beta += y * y;
                    gamma += x * y;
                }
                // Converged pair, or a column that is already zero to rounding (the null
                // column of a rank-deficient A, whose direction then means nothing).
                if gamma.abs() <= 1e-15 * (alpha * beta).sqrt() || alpha.min(beta) <= negligible {
                    continue;
                }
                rotated = true;
                let zeta = (beta - alpha) / (2.0 * gamma);
                let t = zeta.signum() / (zeta.abs() + (1.0 + zeta * zeta).sqrt());
                let c = 1.0 / (1.0 + t * t).sqrt();
                let s = c * t;
                for i in 0..rows {
                    let (x, y) = (a[p * rows + i], a[q * rows + i]);
                    a[p * rows + i] = c * x - s * y;
                    a[q * rows + i] = s * x + c * y;
                }
                for i in 0..N {
                    let (x, y) = (v[i * N + p], v[i * N + q]);
                    v[i * N + p] = c * x - s * y;
                    v[i * N + q] = s * x + c * y;
                }
            }
        }
        if !rotated {
            break;
        }
    }
    let mut sigma = [0.0; N];
    for (j, s) in sigma.iter_mut().enumerate() {
        *s = a[j * rows..(j + 1) * rows].iter().map(|x| x * x).sum::<f64>().sqrt();
    }
    (sigma, v)
}
