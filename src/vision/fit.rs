//! Fitting models to point sets: lines by least squares and by total least squares, affine
//! transforms by linear least squares and homographies by the normalised DLT.
//!
//! Follows the course notes, section 4.2 (least squares `y = m x + b` from the normal equations
//! `B = (X^T X)^-1 X^T Y`; total least squares `a x + b y = d`, `a^2 + b^2 = 1`, minimising the
//! squared perpendicular distances) and section 5.3 (affine: six unknowns, two equations per
//! match, at least three matches; homography: eight degrees of freedom, defined up to scale),
//! and Hartley & Zisserman, *Multiple View Geometry in Computer Vision* (2nd ed., 2004),
//! algorithm 4.2 (the normalised DLT) with the rows of their equation 4.3.
//!
//! Points are `(x, y)` pixels in camsim's frame (pixel centres at integers, x right, y down);
//! all numerics are f64. No image is read, so there are no borders. Degenerate input (too few
//! points, non-finite values, coincident or collinear configurations, a vertical line for
//! `y = m x + b`) gives `None`, never a panic or a meaningless model.

/// A line `a x + b y = d` with unit normal `(a, b)` (`a^2 + b^2 = 1`): `d` is the signed
/// distance of the line from the origin (the centre of pixel `(0, 0)`), px, along the normal.
/// With `(a, b) = (cos theta, sin theta)` this is the Hough `(rho, theta)` form.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Line {
    /// x component of the unit normal.
    pub a: f64,
    /// y component of the unit normal.
    pub b: f64,
    /// Signed distance from the origin along the normal, px.
    pub d: f64,
}

impl Line {
    /// The line `x cos(theta) + y sin(theta) = rho_px`: normal angle `theta_rad` measured from
    /// +x towards +y.
    pub fn from_normal_angle(theta_rad: f64, rho_px: f64) -> Self {
        Self {
            a: theta_rad.cos(),
            b: theta_rad.sin(),
            d: rho_px,
        }
    }

    /// The line through two points, or `None` if they coincide or are not finite.
    pub fn through(p: (f64, f64), q: (f64, f64)) -> Option<Self> {
        let (dx, dy) = (q.0 - p.0, q.1 - p.1);
        let len = dx.hypot(dy);
        if !(len.is_finite() && len > 0.0 && p.0.is_finite() && p.1.is_finite()) {
            return None;
        }
        let (a, b) = (-dy / len, dx / len);
        Some(Self {
            a,
            b,
            d: a * p.0 + b * p.1,
        })
    }

    /// `a x + b y - d`: the signed perpendicular distance of `(x, y)` from the line, px,
    /// positive on the side the normal points to.
    #[inline]
    pub fn signed_distance(&self, x: f64, y: f64) -> f64 {
        self.a * x + self.b * y - self.d
    }

    /// `|a x + b y - d|`: the perpendicular distance of `(x, y)` from the line, px (notes,
    /// definition 4.3).
    #[inline]
    pub fn distance(&self, x: f64, y: f64) -> f64 {
        self.signed_distance(x, y).abs()
    }

    /// The normal's angle `atan2(b, a)`, radians in `(-pi, pi]`, from +x towards +y.
    pub fn normal_angle_rad(&self) -> f64 {
        self.b.atan2(self.a)
    }
}

/// A line `y = slope x + intercept_px` (the notes' `y = m x + b`); it cannot be vertical.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlopeLine {
    /// `m`: dy / dx, dimensionless.
    pub slope: f64,
    /// `b`: the y where the line crosses x = 0, px.
    pub intercept_px: f64,
}

/// Least-squares line `y = m x + b` minimising `sum (y_i - m x_i - b)^2` (notes, definition
/// 4.2): the normal equations `(X^T X) B = X^T Y` with rows `X_i = [x_i, 1]`, solved in
/// centred form (`m = S_xy / S_xx`, `b = mean_y - m mean_x`, algebraically the same solution,
/// better conditioned). Only y errors are minimised, so noise in x biases the slope towards 0.
/// `None` for fewer than two points, non-finite input, or (the vertical-line caveat) when the
/// x spread vanishes: `S_xx <= 1e-12 sum x_i^2`, where `X^T X` is singular or nearly so.
pub fn fit_line_least_squares(points: &[(f64, f64)]) -> Option<SlopeLine> {
    let (mean_x, mean_y) = centroid(points)?;
    if points.len() < 2 {
        return None;
    }
    let (mut sxx, mut sxy, mut sum_x2) = (0.0, 0.0, 0.0);
    for &(x, y) in points {
        let (dx, dy) = (x - mean_x, y - mean_y);
        sxx += dx * dx;
        sxy += dx * dy;
        sum_x2 += x * x;
    }
    if sxx <= 1e-12 * sum_x2 {
        return None;
    }
    let slope = sxy / sxx;
    Some(SlopeLine {
        slope,
        intercept_px: mean_y - slope * mean_x,
    })
}

/// Total-least-squares line minimising `sum (a x_i + b y_i - d)^2` with `a^2 + b^2 = 1`
/// (notes, definition 4.3): `(a, b)` is the eigenvector of the smallest eigenvalue of the
/// centred scatter matrix `[[S_xx, S_xy], [S_xy, S_yy]]` (found by one Jacobi rotation, the
/// exact 2x2 eigen-decomposition) and `d = a mean_x + b mean_y`. Unbiased under isotropic noise
/// in both coordinates. `None` for fewer than two points, non-finite input, coincident points
/// or an isotropic scatter (both eigenvalues equal within `1e-12`: no preferred direction).
pub fn fit_line_total_least_squares(points: &[(f64, f64)]) -> Option<Line> {
    tls(points, |_| 1.0)
}

/// [`fit_line_total_least_squares`] minimising `sum w_i (a x_i + b y_i - d)^2` (weighted
/// centroid and scatter), e.g. with anti-aliased coverage or gradient magnitude as weights.
/// `None` also when the lengths differ or a weight is negative or not finite, or all are 0.
pub fn fit_line_weighted_total_least_squares(points: &[(f64, f64)], weights: &[f64]) -> Option<Line> {
    if weights.len() != points.len() || weights.iter().any(|w| !(w.is_finite() && *w >= 0.0)) {
        return None;
    }
    tls(points, |i| weights[i])
}

fn tls(points: &[(f64, f64)], weight: impl Fn(usize) -> f64) -> Option<Line> {
    if points.len() < 2 || points.iter().any(|p| !(p.0.is_finite() && p.1.is_finite())) {
        return None;
    }
    let (mut sw, mut sx, mut sy) = (0.0, 0.0, 0.0);
    for (i, &(x, y)) in points.iter().enumerate() {
        let w = weight(i);
        sw += w;
        sx += w * x;
        sy += w * y;
    }
    if sw <= 0.0 {
        return None;
    }
    let (mean_x, mean_y) = (sx / sw, sy / sw);
    let (mut sxx, mut sxy, mut syy, mut sum_sq) = (0.0, 0.0, 0.0, 0.0);
    for (i, &(x, y)) in points.iter().enumerate() {
        let w = weight(i);
        let (dx, dy) = (x - mean_x, y - mean_y);
        sxx += w * dx * dx;
        sxy += w * dx * dy;
        syy += w * dy * dy;
        sum_sq += w * (x * x + y * y);
    }
    let half_gap = (0.5 * (sxx - syy)).hypot(sxy);
    let largest = 0.5 * (sxx + syy) + half_gap;
    if largest <= 1e-24 * sum_sq || 2.0 * half_gap <= 1e-12 * largest {
        return None;
    }
    // The Jacobi angle that diagonalises the scatter is the major axis; the normal is at 90 deg.
    let major = 0.5 * (2.0 * sxy).atan2(sxx - syy);
    let (a, b) = (-major.sin(), major.cos());
    Some(Line {
        a,
        b,
        d: a * mean_x + b * mean_y,
    })
}

/// An affine map `x' = m[0][0] x + m[0][1] y + m[0][2]`, `y' = m[1][0] x + m[1][1] y +
/// m[1][2]` (OpenCV's 2x3 affine matrix layout), pixels to pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Affine2(pub [[f64; 3]; 2]);

impl Affine2 {
    /// The identity map.
    pub fn identity() -> Self {
        Self([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    }

    /// The image of `(x, y)`, px.
    #[inline]
    pub fn apply(&self, x: f64, y: f64) -> (f64, f64) {
        let m = &self.0;
        (m[0][0] * x + m[0][1] * y + m[0][2], m[1][0] * x + m[1][1] * y + m[1][2])
    }

    /// The inverse map, or `None` if the linear part is singular (|det| below `1e-14` of the
    /// squared entry scale) or not finite.
    pub fn inverse(&self) -> Option<Self> {
        let [[a, b, tx], [c, d, ty]] = self.0;
        let det = a * d - b * c;
        let scale = a.abs().max(b.abs()).max(c.abs()).max(d.abs());
        if !(det.is_finite() && det.abs() > 1e-14 * scale * scale) {
            return None;
        }
        let (ia, ib, ic, id) = (d / det, -b / det, -c / det, a / det);
        Some(Self([[ia, ib, -(ia * tx + ib * ty)], [ic, id, -(ic * tx + id * ty)]]))
    }

    /// The same map as a homography (third row `[0, 0, 1]`).
    pub fn to_homography(&self) -> Homography {
        Homography([self.0[0], self.0[1], [0.0, 0.0, 1.0]])
    }
}

/// The affine map minimising `sum |A src_i - dst_i|^2` over `n >= 3` correspondences (notes,
/// section 5.3: six unknowns, two linear equations per match). Both point sets are first
/// normalised as in [`fit_homography_dlt`] (centroid 0, mean distance `sqrt 2`) for
/// conditioning, the 6x6 normal equations are solved by Gaussian elimination with partial
/// pivoting, and the result is denormalised (least squares on `dst` is invariant to the
/// similarity normalisations, so this is the same minimiser). `None` if the lengths differ,
/// `n < 3`, a value is not finite or the source points are collinear (singular system).
pub fn fit_affine(src: &[(f64, f64)], dst: &[(f64, f64)]) -> Option<Affine2> {
    if src.len() != dst.len() || src.len() < 3 {
        return None;
    }
    let (ns, nd) = (Normaliser::hartley(src)?, Normaliser::hartley(dst)?);
    let mut normal = [0.0; 36];
    let mut rhs = [0.0; 6];
    for (&p, &q) in src.iter().zip(dst) {
        let (x, y) = ns.apply(p);
        let (u, v) = nd.apply(q);
        let row = [x, y, 1.0];
        for (block, target) in [(0, u), (3, v)] {
            for i in 0..3 {
                rhs[block + i] += row[i] * target;
                for j in 0..3 {
                    normal[(block + i) * 6 + block + j] += row[i] * row[j];
                }
            }
        }
    }
    let p = solve6(normal, rhs)?;
    let hat = [[p[0], p[1], p[2]], [p[3], p[4], p[5]], [0.0, 0.0, 1.0]];
    let m = mat3_mul(&mat3_mul(&nd.inverse_matrix(), &hat), &ns.matrix());
    let out = Affine2([m[0], m[1]]);
    out.0.iter().flatten().all(|v| v.is_finite()).then_some(out)
}

/// A plane projective map `[x' w, y' w, w]^T = H [x, y, 1]^T`, row-major, pixels to pixels.
/// Defined up to scale; the fitters return it scaled so that `H[2][2] = 1`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Homography(pub [[f64; 3]; 3]);

impl Homography {
    /// The identity map.
    pub fn identity() -> Self {
        Self([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
    }

    /// The image of `(x, y)`, px, or `None` where it is not finite: the point maps to (or
    /// near, `|w|` below `1e-12` of the row's terms) the line at infinity, or input is NaN.
    #[inline]
    pub fn apply(&self, x: f64, y: f64) -> Option<(f64, f64)> {
        let h = &self.0;
        let w = h[2][0] * x + h[2][1] * y + h[2][2];
        let w_scale = (h[2][0] * x).abs() + (h[2][1] * y).abs() + h[2][2].abs();
        // NaN input falls through to the finiteness check below.
        if w.abs() <= 1e-12 * w_scale {
            return None;
        }
        let u = (h[0][0] * x + h[0][1] * y + h[0][2]) / w;
        let v = (h[1][0] * x + h[1][1] * y + h[1][2]) / w;
        (u.is_finite() && v.is_finite()).then_some((u, v))
    }

    /// The inverse map (adjugate over determinant), scaled to `H[2][2] = 1` when that entry is
    /// not negligible (else to unit Frobenius norm); `None` if `H` is singular (|det| below
    /// `1e-12` of the cubed Frobenius norm) or not finite.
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
        scale_homography(inv)
    }
}

/// The homography mapping `src_i` to `dst_i` by the normalised DLT (Hartley & Zisserman,
/// algorithm 4.2): each point set is translated to centroid 0 and scaled to mean distance
/// `sqrt 2` (similarities `T`, `T'`); each correspondence gives the two rows
/// `[0, 0, 0, -x, -y, -1, y'x, y'y, y']` and `[x, y, 1, 0, 0, 0, -x'x, -x'y, -x']` of `A`
/// (their equation 4.3 with `w = w' = 1`); `h` is the right singular vector of `A` for the
/// smallest singular value (one-sided Jacobi SVD of `A` itself, not of `A^T A`, for accuracy);
/// `H = T'^-1 H_hat T`, scaled to `H[2][2] = 1`. Exact for `n = 4` points in general position,
/// the algebraic least-squares fit for `n > 4`. `None` if the lengths differ, `n < 4`, a value
/// is not finite, the configuration is degenerate (rank of `A` below 8: the second-smallest
/// singular value under `1e-8` of the largest, e.g. three of four points collinear), the fit is
/// a singular matrix, or `H[2][2]` is negligible (it cannot be scaled to 1).
pub fn fit_homography_dlt(src: &[(f64, f64)], dst: &[(f64, f64)]) -> Option<Homography> {
    if src.len() != dst.len() || src.len() < 4 {
        return None;
    }
    let (ns, nd) = (Normaliser::hartley(src)?, Normaliser::hartley(dst)?);
    let rows = 2 * src.len();
    // Column-major: column j of A is a[j * rows .. (j + 1) * rows].
    let mut a = vec![0.0; 9 * rows];
    for (i, (&p, &q)) in src.iter().zip(dst).enumerate() {
        let (x, y) = ns.apply(p);
        let (u, v) = nd.apply(q);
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
    let mut hat = [[0.0; 3]; 3];
    for (k, value) in hat.iter_mut().flatten().enumerate() {
        *value = v[k * 9 + smallest];
    }
    if det3(&hat).abs() <= 1e-10 * frobenius(&hat).powi(3) {
        return None;
    }
    scale_homography(mat3_mul(&mat3_mul(&nd.inverse_matrix(), &hat), &ns.matrix()))
}

/// Scales `h` to `h[2][2] = 1` when that entry is not negligible, `None` otherwise or when an
/// entry is not finite.
fn scale_homography(h: [[f64; 3]; 3]) -> Option<Homography> {
    let norm = frobenius(&h);
    if !(norm.is_finite() && h[2][2].abs() > 1e-12 * norm) {
        return None;
    }
    let s = 1.0 / h[2][2];
    Some(Homography(h.map(|row| row.map(|v| v * s))))
}

/// The mean of the points, `None` if there are none or any coordinate is not finite.
fn centroid(points: &[(f64, f64)]) -> Option<(f64, f64)> {
    if points.is_empty() || points.iter().any(|p| !(p.0.is_finite() && p.1.is_finite())) {
        return None;
    }
    let n = points.len() as f64;
    let (sx, sy) = points.iter().fold((0.0, 0.0), |(a, b), p| (a + p.0, b + p.1));
    Some((sx / n, sy / n))
}

/// Hartley's isotropic normalisation `p -> s (p - c)`: centroid `c` to the origin, mean
/// distance from it `sqrt 2`.
struct Normaliser {
    cx: f64,
    cy: f64,
    s: f64,
}

impl Normaliser {
    /// `None` for no points, non-finite input or all points coincident.
    fn hartley(points: &[(f64, f64)]) -> Option<Self> {
        let (cx, cy) = centroid(points)?;
        let mean = points.iter().map(|p| (p.0 - cx).hypot(p.1 - cy)).sum::<f64>() / points.len() as f64;
        let span = points.iter().map(|p| p.0.abs().max(p.1.abs())).fold(0.0, f64::max);
        (mean > 1e-12 * span && mean > 0.0).then(|| Self {
            cx,
            cy,
            s: std::f64::consts::SQRT_2 / mean,
        })
    }

    fn apply(&self, p: (f64, f64)) -> (f64, f64) {
        (self.s * (p.0 - self.cx), self.s * (p.1 - self.cy))
    }

    fn matrix(&self) -> [[f64; 3]; 3] {
        let s = self.s;
        [[s, 0.0, -s * self.cx], [0.0, s, -s * self.cy], [0.0, 0.0, 1.0]]
    }

    fn inverse_matrix(&self) -> [[f64; 3]; 3] {
        let t = 1.0 / self.s;
        [[t, 0.0, self.cx], [0.0, t, self.cy], [0.0, 0.0, 1.0]]
    }
}

fn mat3_mul(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut out = [[0.0; 3]; 3];
    for (r, row) in out.iter_mut().enumerate() {
        for (c, v) in row.iter_mut().enumerate() {
            *v = (0..3).map(|k| a[r][k] * b[k][c]).sum();
        }
    }
    out
}

fn det3(h: &[[f64; 3]; 3]) -> f64 {
    h[0][0] * (h[1][1] * h[2][2] - h[1][2] * h[2][1]) - h[0][1] * (h[1][0] * h[2][2] - h[1][2] * h[2][0])
        + h[0][2] * (h[1][0] * h[2][1] - h[1][1] * h[2][0])
}

fn frobenius(h: &[[f64; 3]; 3]) -> f64 {
    h.iter().flatten().map(|v| v * v).sum::<f64>().sqrt()
}

/// Solves the 6x6 system `a x = b` (`a` row-major) by Gaussian elimination with partial
/// pivoting; `None` if a pivot falls below `1e-12` of the largest entry (singular) or the
/// answer is not finite.
fn solve6(mut a: [f64; 36], mut b: [f64; 6]) -> Option<[f64; 6]> {
    const N: usize = 6;
    let scale = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for col in 0..N {
        let pivot = (col..N).max_by(|&i, &j| a[i * N + col].abs().total_cmp(&a[j * N + col].abs()))?;
        if a[pivot * N + col].abs() <= 1e-12 * scale {
            return None;
        }
        if pivot != col {
            for k in 0..N {
                a.swap(pivot * N + k, col * N + k);
            }
            b.swap(pivot, col);
        }
        for row in col + 1..N {
            let f = a[row * N + col] / a[col * N + col];
            for k in col..N {
                a[row * N + k] -= f * a[col * N + k];
            }
            b[row] -= f * b[col];
        }
    }
    let mut x = [0.0; 6];
    for row in (0..N).rev() {
        let tail: f64 = (row + 1..N).map(|k| a[row * N + k] * x[k]).sum();
        x[row] = (b[row] - tail) / a[row * N + row];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// One-sided (Hestenes) Jacobi SVD of the `rows x N` matrix stored column-major in `a`:
/// rotates column pairs until all are orthogonal (or negligible: squared norm below `1e-30`
/// of `|A|_F^2`), so `A V = U Sigma`. Returns the singular
/// values (column norms, unsorted) and `V` row-major (`v[i * N + j]` is row i of column j).
/// `a` is overwritten by `U Sigma`.
fn jacobi_svd<const N: usize>(a: &mut [f64], rows: usize) -> ([f64; N], Vec<f64>) {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vision::ransac::SplitMix64;

    fn project(h: &Homography, pts: &[(f64, f64)]) -> Vec<(f64, f64)> {
        pts.iter().map(|p| h.apply(p.0, p.1).unwrap()).collect()
    }

    /// A perspective map of a 640x480 image: mild rotation, shear and keystone.
    fn truth_homography() -> Homography {
        Homography([[0.9, -0.12, 35.0], [0.08, 1.05, -20.0], [2.0e-4, -1.5e-4, 1.0]])
    }

    #[test]
    fn ls_and_tls_recover_noise_free_lines_and_the_vertical_caveat() {
        let pts: Vec<(f64, f64)> = (0..20)
            .map(|i| (i as f64 * 3.0 - 10.0, 0.5 * (i as f64 * 3.0 - 10.0) + 3.0))
            .collect();
        let ls = fit_line_least_squares(&pts).unwrap();
        assert!(
            (ls.slope - 0.5).abs() < 1e-12 && (ls.intercept_px - 3.0).abs() < 1e-12,
            "{ls:?}"
        );
        let tls = fit_line_total_least_squares(&pts).unwrap();
        assert!((tls.a * tls.a + tls.b * tls.b - 1.0).abs() < 1e-12);
        assert!(pts.iter().all(|p| tls.distance(p.0, p.1) < 1e-12), "{tls:?}");
        // Vertical x = 7: LS has no slope (X^T X singular), TLS is fine.
        let vertical: Vec<(f64, f64)> = (0..10).map(|i| (7.0, i as f64)).collect();
        assert_eq!(fit_line_least_squares(&vertical), None);
        let v = fit_line_total_least_squares(&vertical).unwrap();
        assert!(
            (v.a.abs() - 1.0).abs() < 1e-12 && (v.d / v.a - 7.0).abs() < 1e-12,
            "{v:?}"
        );
        // Degenerate: one point, coincident points, NaN, an isotropic square.
        assert_eq!(fit_line_total_least_squares(&[(1.0, 2.0)]), None);
        assert_eq!(fit_line_total_least_squares(&[(1.0, 2.0), (1.0, 2.0)]), None);
        assert_eq!(fit_line_least_squares(&[(1.0, 2.0), (f64::NAN, 2.0)]), None);
        let square = [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)];
        assert_eq!(fit_line_total_least_squares(&square), None);
        // Weighted: a vertical anti-aliased stroke at x = 37.3 covers column 37 by 0.7 and
        // column 38 by 0.3; the coverage-weighted fit finds x = 37.3, the unweighted x = 37.5.
        let stroke: Vec<(f64, f64)> = (0..10).flat_map(|y| [(37.0, y as f64), (38.0, y as f64)]).collect();
        let cover: Vec<f64> = (0..10).flat_map(|_| [0.7, 0.3]).collect();
        let w = fit_line_weighted_total_least_squares(&stroke, &cover).unwrap();
        assert!((w.d / w.a - 37.3).abs() < 1e-12, "{w:?}");
        let u = fit_line_total_least_squares(&stroke).unwrap();
        assert!((u.d / u.a - 37.5).abs() < 1e-12, "{u:?}");
        assert_eq!(fit_line_weighted_total_least_squares(&stroke, &cover[..3]), None);
        assert_eq!(fit_line_weighted_total_least_squares(&stroke, &[0.0; 20]), None);
        // Line::through agrees with the fits.
        let l = Line::through((0.0, 3.0), (2.0, 4.0)).unwrap();
        assert!(pts.iter().all(|p| l.distance(p.0, p.1) < 1e-12));
    }

    #[test]
    fn ls_slope_is_attenuated_by_x_noise_while_tls_is_not() {
        // y = 3 x + 5 (a steep line, 71.6 deg), x uniform on [0, 20] (variance 100/3), noise
        // sigma = 2 px on both coordinates, n = 4000. Errors in variables: the LS slope tends
        // to m var(x) / (var(x) + sigma^2) = 3 * 33.33 / 37.33 = 2.679 (towards 0); TLS with
        // isotropic noise is consistent (-> 3). Standard errors: LS sqrt(sigma^2 (1 + m^2) /
        // (n 37.3)) = 0.016; TLS angle sigma / (sqrt n * 18.3 px spread along the line) =
        // 0.0017 rad, times dm/dangle = 1 + m^2 = 10: 0.017. Bounds of 0.08 are ~5 SE.
        let (m, b, sigma, n) = (3.0, 5.0, 2.0, 4000);
        let mut rng = SplitMix64::new(7);
        let pts: Vec<(f64, f64)> = (0..n)
            .map(|_| {
                let x = 20.0 * rng.next_f64();
                (x + sigma * rng.normal(), m * x + b + sigma * rng.normal())
            })
            .collect();
        let ls = fit_line_least_squares(&pts).unwrap().slope;
        let var_x = 400.0 / 12.0;
        let expected_ls = m * var_x / (var_x + sigma * sigma);
        assert!((ls - expected_ls).abs() < 0.08, "LS slope {ls}, expected {expected_ls}");
        assert!(ls < m - 0.2, "LS must be biased towards 0: {ls}");
        let tls = fit_line_total_least_squares(&pts).unwrap();
        let tls_slope = -tls.a / tls.b;
        assert!((tls_slope - m).abs() < 0.08, "TLS slope {tls_slope}");
    }

    #[test]
    fn affine_is_exact_from_three_and_least_squares_from_many() {
        let truth = Affine2([[1.1, -0.3, 12.0], [0.25, 0.9, -7.5]]);
        let src = [
            (10.0, 20.0),
            (300.0, 40.0),
            (120.0, 400.0),
            (600.0, 470.0),
            (50.0, 300.0),
        ];
        let dst: Vec<(f64, f64)> = src.iter().map(|p| truth.apply(p.0, p.1)).collect();
        for n in [3, 5] {
            let a = fit_affine(&src[..n], &dst[..n]).unwrap();
            for (x, y) in a.0.iter().flatten().zip(truth.0.iter().flatten()) {
                assert!((x - y).abs() < 1e-9, "{a:?}");
            }
        }
        let inv = truth.inverse().unwrap();
        let (u, v) = truth.apply(33.0, 44.0);
        let back = inv.apply(u, v);
        assert!((back.0 - 33.0).abs() < 1e-9 && (back.1 - 44.0).abs() < 1e-9);
        // Collinear sources, too few points, mismatched lengths: no map.
        let line = [(0.0, 0.0), (1.0, 1.0), (2.0, 2.0), (5.0, 5.0)];
        assert_eq!(fit_affine(&line, &dst[..4]), None);
        assert_eq!(fit_affine(&src[..2], &dst[..2]), None);
        assert_eq!(fit_affine(&src[..3], &dst[..4]), None);
    }

    #[test]
    fn dlt_recovers_a_homography_exactly_without_noise() {
        let h = truth_homography();
        let corners = [(0.0, 0.0), (639.0, 0.0), (639.0, 479.0), (0.0, 479.0)];
        let mut rng = SplitMix64::new(3);
        let many: Vec<(f64, f64)> = (0..50)
            .map(|_| (640.0 * rng.next_f64(), 480.0 * rng.next_f64()))
            .collect();
        for src in [&corners[..], &many[..]] {
            let fit = fit_homography_dlt(src, &project(&h, src)).unwrap();
            assert_eq!(fit.0[2][2], 1.0);
            for (a, b) in fit.0.iter().flatten().zip(h.0.iter().flatten()) {
                assert!((a - b).abs() < 1e-9 * b.abs().max(1e-3), "{fit:?}");
            }
        }
        let inv = h.inverse().unwrap();
        let (u, v) = h.apply(100.0, 200.0).unwrap();
        let (x, y) = inv.apply(u, v).unwrap();
        assert!((x - 100.0).abs() < 1e-9 && (y - 200.0).abs() < 1e-9);
        // A point on the vanishing line 2e-4 x - 1.5e-4 y + 1 = 0 has no finite image.
        assert_eq!(h.apply(0.0, 1.0 / 1.5e-4), None);
    }

    #[test]
    fn dlt_error_matches_the_noise_level() {
        // Noise sigma = 0.5 px on the destination points only. For the ML estimate of a model
        // with d = 8 parameters from 2n measurements, Hartley & Zisserman (result 5.2) give an
        // expected RMS residual sigma sqrt(1 - d / 2n) and an RMS estimation error (fit vs
        // truth at the data) sigma sqrt(d / 2n); the normalised DLT is close to ML here.
        let h = truth_homography();
        let sigma = 0.5;
        let mut rng = SplitMix64::new(11);
        let n = 100;
        let src: Vec<(f64, f64)> = (0..n)
            .map(|_| (640.0 * rng.next_f64(), 480.0 * rng.next_f64()))
            .collect();
        let clean = project(&h, &src);
        let noisy: Vec<(f64, f64)> = clean
            .iter()
            .map(|p| (p.0 + sigma * rng.normal(), p.1 + sigma * rng.normal()))
            .collect();
        let fit = fit_homography_dlt(&src, &noisy).unwrap();
        let est = project(&fit, &src);
        let rms = |a: &[(f64, f64)], b: &[(f64, f64)]| {
            (a.iter()
                .zip(b)
                .map(|(p, q)| (p.0 - q.0).powi(2) + (p.1 - q.1).powi(2))
                .sum::<f64>()
                / (2 * a.len()) as f64)
                .sqrt()
        };
        let residual = rms(&est, &noisy);
        let expected = sigma * (1.0 - 8.0 / (2.0 * n as f64)).sqrt();
        // 192 residual dof: the RMS has relative SD 1 / sqrt(2 * 192) = 5 %; 20 % is 4 SD.
        assert!(
            (residual / expected - 1.0).abs() < 0.2,
            "residual {residual} vs {expected}"
        );
        // Given this draw's noise RMS, the residual's mean square loses the noise's projection
        // on the 8-dimensional model tangent (sigma^2 chi2_8 / 2n, mean 8 sigma^2 / 2n, SD
        // 4 sigma^2 / 2n: 1.3 % of the RMS here), so 5 % is ~4 SD.
        let noise = rms(&clean, &noisy);
        let conditional = (noise * noise - 8.0 * sigma * sigma / (2 * n) as f64).sqrt();
        assert!(
            (residual / conditional - 1.0).abs() < 0.05,
            "{residual} vs {conditional}"
        );
        // Error vs truth: sigma sqrt(8 / 200) = 0.1 px expected; sqrt(chi2_8 / 8) < 1.81 with
        // probability 0.999, so 0.2 px = 0.4 sigma bounds it.
        let error = rms(&est, &clean);
        assert!(error < 0.4 * sigma && error > 0.0, "estimation error {error}");
        // Four noisy points: the DLT interpolates them exactly (zero residual, 8 equations, 8
        // unknowns); at the quad's centre the error is ~ the mean of the four corner errors
        // (SD sigma / 2 per axis for a near-affine map), so 3 sigma is > 6 SD.
        let quad = [(50.0, 40.0), (600.0, 60.0), (580.0, 450.0), (30.0, 420.0)];
        let quad_noisy: Vec<(f64, f64)> = project(&h, &quad)
            .iter()
            .map(|p| (p.0 + sigma * rng.normal(), p.1 + sigma * rng.normal()))
            .collect();
        let fit4 = fit_homography_dlt(&quad, &quad_noisy).unwrap();
        assert!(rms(&project(&fit4, &quad), &quad_noisy) < 1e-9);
        let (cx, cy) = fit4.apply(320.0, 240.0).unwrap();
        let (tx, ty) = h.apply(320.0, 240.0).unwrap();
        assert!(
            (cx - tx).hypot(cy - ty) < 3.0 * sigma,
            "centre error {}",
            (cx - tx).hypot(cy - ty)
        );
    }

    #[test]
    fn degenerate_homography_input_gives_none() {
        let h = truth_homography();
        // Three of four source points collinear (their images are collinear too).
        let src = [(0.0, 0.0), (100.0, 100.0), (200.0, 200.0), (300.0, 0.0)];
        assert_eq!(fit_homography_dlt(&src, &project(&h, &src)), None);
        // All points on one line.
        let line: Vec<(f64, f64)> = (0..10).map(|i| (i as f64 * 30.0, 5.0 + i as f64 * 10.0)).collect();
        assert_eq!(fit_homography_dlt(&line, &project(&h, &line)), None);
        // Three points only, coincident points, NaN, mismatched lengths.
        assert_eq!(fit_homography_dlt(&src[..3], &project(&h, &src[..3])), None);
        assert_eq!(fit_homography_dlt(&[(1.0, 1.0); 4], &[(2.0, 2.0); 4]), None);
        let mut bad = src;
        bad[3].0 = f64::NAN;
        assert_eq!(fit_homography_dlt(&bad, &src), None);
        assert_eq!(fit_homography_dlt(&src, &src[..3]), None);
        // A singular matrix has no inverse.
        assert_eq!(
            Homography([[1.0, 2.0, 3.0], [2.0, 4.0, 6.0], [0.0, 0.0, 1.0]]).inverse(),
            None
        );
    }
}
