//! Fitting models to point sets: lines by least squares and by total least squares, affine
//! transforms by linear least squares. Homographies are fitted by the normalised DLT in
//! [`crate::geometry::Homography::from_dlt`]; the map types ([`Affine2`], [`Homography`]) live
//! in [`crate::geometry`].
//!
//! Follows the course notes, section 4.2 (least squares `y = m x + b` from the normal equations
//! `B = (X^T X)^-1 X^T Y`; total least squares `a x + b y = d`, `a^2 + b^2 = 1`, minimising the
//! squared perpendicular distances) and section 5.3 (affine: six unknowns, two equations per
//! match, at least three matches; homography: eight degrees of freedom, defined up to scale),
//! and Hartley & Zisserman, *Multiple View Geometry in Computer Vision* (2nd ed., 2004),
//! algorithm 4.2 (the normalised DLT) with the rows of their equation 4.3.
//!
//! Points are [`DVec2`] pixels in camsim's frame (pixel centres at integers, x right, y down);
//! all numerics are f64. No image is read, so there are no borders. Degenerate input (too few
//! points, non-finite values, coincident or collinear configurations, a vertical line for
//! `y = m x + b`) gives `None`, never a panic or a meaningless model.

use glam::DVec2;

use crate::geometry::Affine2;
#[cfg(doc)]
use crate::geometry::Homography;
use crate::geometry::linalg::{Normaliser, centroid, mat3_mul};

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
    pub fn through(p: DVec2, q: DVec2) -> Option<Self> {
        let (dx, dy) = (q.x - p.x, q.y - p.y);
        let len = dx.hypot(dy);
        if !(len.is_finite() && len > 0.0 && p.x.is_finite() && p.y.is_finite()) {
            return None;
        }
        let (a, b) = (-dy / len, dx / len);
        Some(Self {
            a,
            b,
            d: a * p.x + b * p.y,
        })
    }

    /// `a x + b y - d`: the signed perpendicular distance of `p = (x, y)` from the line, px,
    /// positive on the side the normal points to.
    #[inline]
    pub fn signed_distance(&self, p: DVec2) -> f64 {
        self.a * p.x + self.b * p.y - self.d
    }

    /// `|a x + b y - d|`: the perpendicular distance of `p = (x, y)` from the line, px (notes,
    /// definition 4.3).
    #[inline]
    pub fn distance(&self, p: DVec2) -> f64 {
        self.signed_distance(p).abs()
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
pub fn fit_line_least_squares(points: &[DVec2]) -> Option<SlopeLine> {
    let DVec2 { x: mean_x, y: mean_y } = centroid(points)?;
    if points.len() < 2 {
        return None;
    }
    let (mut sxx, mut sxy, mut sum_x2) = (0.0, 0.0, 0.0);
    for &DVec2 { x, y } in points {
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
pub fn fit_line_total_least_squares(points: &[DVec2]) -> Option<Line> {
    tls(points, |_| 1.0)
}

/// [`fit_line_total_least_squares`] minimising `sum w_i (a x_i + b y_i - d)^2` (weighted
/// centroid and scatter), e.g. with anti-aliased coverage or gradient magnitude as weights.
/// `None` also when the lengths differ or a weight is negative or not finite, or all are 0.
pub fn fit_line_weighted_total_least_squares(points: &[DVec2], weights: &[f64]) -> Option<Line> {
    if weights.len() != points.len() || weights.iter().any(|w| !(w.is_finite() && *w >= 0.0)) {
        return None;
    }
    tls(points, |i| weights[i])
}

fn tls(points: &[DVec2], weight: impl Fn(usize) -> f64) -> Option<Line> {
    if points.len() < 2 || points.iter().any(|p| !(p.x.is_finite() && p.y.is_finite())) {
        return None;
    }
    let (mut sw, mut sx, mut sy) = (0.0, 0.0, 0.0);
    for (i, &DVec2 { x, y }) in points.iter().enumerate() {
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
    for (i, &DVec2 { x, y }) in points.iter().enumerate() {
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

/// The affine map minimising `sum |A src_i - dst_i|^2` over `n >= 3` correspondences (notes,
/// section 5.3: six unknowns, two linear equations per match). Both point sets are first
/// normalised as in [`Homography::from_dlt`] (centroid 0, mean distance `sqrt 2`) for
/// conditioning, the 6x6 normal equations are solved by Gaussian elimination with partial
/// pivoting, and the result is denormalised (least squares on `dst` is invariant to the
/// similarity normalisations, so this is the same minimiser). `None` if the lengths differ,
/// `n < 3`, a value is not finite or the source points are collinear (singular system).
pub fn fit_affine(src: &[DVec2], dst: &[DVec2]) -> Option<Affine2> {
    if src.len() != dst.len() || src.len() < 3 {
        return None;
    }
    let (ns, nd) = (Normaliser::hartley(src)?, Normaliser::hartley(dst)?);
    let mut normal = [0.0; 36];
    let mut rhs = [0.0; 6];
    for (&p, &q) in src.iter().zip(dst) {
        let (s, d) = (ns.apply(p), nd.apply(q));
        let (x, y, u, v) = (s.x, s.y, d.x, d.y);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::max_abs_diff_f64;
    use crate::random::RandomStream;

    fn pt(x: f64, y: f64) -> DVec2 {
        DVec2::new(x, y)
    }

    #[test]
    fn ls_and_tls_recover_noise_free_lines_and_the_vertical_caveat() {
        let pts: Vec<DVec2> = (0..20)
            .map(|i| pt(i as f64 * 3.0 - 10.0, 0.5 * (i as f64 * 3.0 - 10.0) + 3.0))
            .collect();
        let ls = fit_line_least_squares(&pts).unwrap();
        assert!(
            (ls.slope - 0.5).abs() < 1e-12 && (ls.intercept_px - 3.0).abs() < 1e-12,
            "{ls:?}"
        );
        let tls = fit_line_total_least_squares(&pts).unwrap();
        assert!((tls.a * tls.a + tls.b * tls.b - 1.0).abs() < 1e-12);
        assert!(pts.iter().all(|p| tls.distance(*p) < 1e-12), "{tls:?}");
        // Vertical x = 7: LS has no slope (X^T X singular), TLS is fine.
        let vertical: Vec<DVec2> = (0..10).map(|i| pt(7.0, i as f64)).collect();
        assert_eq!(fit_line_least_squares(&vertical), None);
        let v = fit_line_total_least_squares(&vertical).unwrap();
        assert!(
            (v.a.abs() - 1.0).abs() < 1e-12 && (v.d / v.a - 7.0).abs() < 1e-12,
            "{v:?}"
        );
        // Degenerate: one point, coincident points, NaN, an isotropic square.
        assert_eq!(fit_line_total_least_squares(&[pt(1.0, 2.0)]), None);
        assert_eq!(fit_line_total_least_squares(&[pt(1.0, 2.0), pt(1.0, 2.0)]), None);
        assert_eq!(fit_line_least_squares(&[pt(1.0, 2.0), pt(f64::NAN, 2.0)]), None);
        let square = [pt(0.0, 0.0), pt(1.0, 0.0), pt(0.0, 1.0), pt(1.0, 1.0)];
        assert_eq!(fit_line_total_least_squares(&square), None);
        // Weighted: a vertical anti-aliased stroke at x = 37.3 covers column 37 by 0.7 and
        // column 38 by 0.3; the coverage-weighted fit finds x = 37.3, the unweighted x = 37.5.
        let stroke: Vec<DVec2> = (0..10).flat_map(|y| [pt(37.0, y as f64), pt(38.0, y as f64)]).collect();
        let cover: Vec<f64> = (0..10).flat_map(|_| [0.7, 0.3]).collect();
        let w = fit_line_weighted_total_least_squares(&stroke, &cover).unwrap();
        assert!((w.d / w.a - 37.3).abs() < 1e-12, "{w:?}");
        let u = fit_line_total_least_squares(&stroke).unwrap();
        assert!((u.d / u.a - 37.5).abs() < 1e-12, "{u:?}");
        assert_eq!(fit_line_weighted_total_least_squares(&stroke, &cover[..3]), None);
        assert_eq!(fit_line_weighted_total_least_squares(&stroke, &[0.0; 20]), None);
        // Line::through agrees with the fits.
        let l = Line::through(pt(0.0, 3.0), pt(2.0, 4.0)).unwrap();
        assert!(pts.iter().all(|p| l.distance(*p) < 1e-12));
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
        let mut rng = RandomStream::seeded(7);
        let pts: Vec<DVec2> = (0..n)
            .map(|_| {
                let x = 20.0 * rng.next_f64();
                pt(x + sigma * rng.normal(), m * x + b + sigma * rng.normal())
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
            pt(10.0, 20.0),
            pt(300.0, 40.0),
            pt(120.0, 400.0),
            pt(600.0, 470.0),
            pt(50.0, 300.0),
        ];
        let dst: Vec<DVec2> = src.iter().map(|&p| truth.apply(p)).collect();
        for n in [3, 5] {
            let a = fit_affine(&src[..n], &dst[..n]).unwrap();
            assert!(
                max_abs_diff_f64(a.0.as_flattened(), truth.0.as_flattened()) < 1e-9,
                "{a:?}"
            );
        }
        let inv = truth.inverse().unwrap();
        let back = inv.apply(truth.apply(pt(33.0, 44.0)));
        assert!((back.x - 33.0).abs() < 1e-9 && (back.y - 44.0).abs() < 1e-9);
        // Collinear sources, too few points, mismatched lengths: no map.
        let line = [pt(0.0, 0.0), pt(1.0, 1.0), pt(2.0, 2.0), pt(5.0, 5.0)];
        assert_eq!(fit_affine(&line, &dst[..4]), None);
        assert_eq!(fit_affine(&src[..2], &dst[..2]), None);
        assert_eq!(fit_affine(&src[..3], &dst[..4]), None);
    }
}
