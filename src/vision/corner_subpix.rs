//! Sub-pixel corner refinement by gradient orthogonality: OpenCV's `cornerSubPix` (after
//! Förstner & Gülch, "A Fast Operator for Detection and Precise Location of Distinct Points,
//! Corners and Centres of Circular Features", 1987). On the edges through a corner `q` the
//! image gradient at every point `p` is orthogonal to `p - q`, so `q` minimises
//! `sum_p w(p) (g(p) . (p - q))^2`, a 2x2 linear system; it is re-solved about each new estimate.
//!
//! Works for L-corners, X-corners (checkerboards) and T-junctions alike, from a start within the
//! window (e.g. a Harris maximum, which for L-corners lies 1 to 2 px inside the vertex).
//! Accuracy on anti-aliased renderings (measured in the tests): 0.03 px mean on checkerboard
//! X-corners; up to 0.3 px on sharp slanted L-corners, where the mixed gradients at the tip and
//! the staircase of the slanted edges bias the solution.
//!
//! **Borders**: the window samples the image bilinearly with edge pixels replicated outside
//! (OpenCV's `getRectSubPix`).

use glam::Vec2;

use super::gray::GrayImage;

/// Options of [`corner_subpix`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CornerSubPixOptions {
    /// Half the window side, pixels: the window is `(2 h + 1)^2` (OpenCV's `winSize`; default
    /// `5`, OpenCV's sample value, an 11 x 11 window). Capped at 64.
    pub half_window_px: usize,
    /// At most this many iterations (default `40`, OpenCV's sample criteria).
    pub max_iterations: usize,
    /// Stop when an update moves less than this, pixels (default `0.001`).
    pub epsilon_px: f32,
}

impl Default for CornerSubPixOptions {
    fn default() -> Self {
        Self {
            half_window_px: 5,
            max_iterations: 40,
            epsilon_px: 0.001,
        }
    }
}

/// Refines a corner from `start` (pixels, centres at integers): iterates
/// `q <- argmin sum_p w(p) (g(p) . (p - q))^2` over the `(2 h + 1)^2` grid `p = q + (i, j)`,
/// with `g` the central-difference gradient of the image sampled bilinearly on that grid and
/// OpenCV's weights `w = exp(-(i^2 + j^2) / h^2)`, until an update is below `epsilon_px` or
/// `max_iterations` pass. Returns `start` unchanged where the window is flat (singular system),
/// anything is NaN, or the estimate wanders more than `h` away (as OpenCV).
pub fn corner_subpix(image: &GrayImage, start: Vec2, options: &CornerSubPixOptions) -> Vec2 {
    if image.width == 0
        || image.height == 0
        || options.half_window_px == 0
        || !(start.x.is_finite() && start.y.is_finite())
    {
        return start;
    }
    let n = options.half_window_px.min(64) as isize;
    let side = (2 * n + 3) as usize;
    let inv_n2 = 1.0 / (n * n) as f64;
    let weight: Vec<f64> = (-n..=n).map(|i| (-((i * i) as f64) * inv_n2).exp()).collect();
    let mut grid = vec![0.0f64; side * side];
    let (mut qx, mut qy) = (start.x as f64, start.y as f64);
    for _ in 0..options.max_iterations {
        // The image at q + (i, j), i, j in -n-1..=n+1: one fractional offset for the whole grid.
        let (x0, y0) = (qx.floor(), qy.floor());
        let (fx, fy) = (qx - x0, qy - y0);
        let pixel = |x: f64, y: f64| {
            let x = (x as isize).clamp(0, image.width as isize - 1) as usize;
            let y = (y as isize).clamp(0, image.height as isize - 1) as usize;
            image.get(x, y) as f64
        };
        for (jj, row) in grid.chunks_mut(side).enumerate() {
            let y = y0 + jj as f64 - (n + 1) as f64;
            for (ii, v) in row.iter_mut().enumerate() {
                let x = x0 + ii as f64 - (n + 1) as f64;
                let top = pixel(x, y) * (1.0 - fx) + pixel(x + 1.0, y) * fx;
                let bottom = pixel(x, y + 1.0) * (1.0 - fx) + pixel(x + 1.0, y + 1.0) * fx;
                *v = top * (1.0 - fy) + bottom * fy;
            }
        }
        let (mut a, mut b, mut c, mut bx, mut by) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for j in -n..=n {
            for i in -n..=n {
                let at = |di: isize, dj: isize| grid[((j + dj + n + 1) as usize) * side + (i + di + n + 1) as usize];
                let gx = 0.5 * (at(1, 0) - at(-1, 0));
                let gy = 0.5 * (at(0, 1) - at(0, -1));
                let w = weight[(i + n) as usize] * weight[(j + n) as usize];
                let (gxx, gxy, gyy) = (w * gx * gx, w * gx * gy, w * gy * gy);
                let (px, py) = (i as f64, j as f64);
                a += gxx;
                b += gxy;
                c += gyy;
                bx += gxx * px + gxy * py;
                by += gxy * px + gyy * py;
            }
        }
        let det = a * c - b * b;
        if det.is_nan() || det <= 1e-12 * (a + c) * (a + c) {
            return start;
        }
        // The step from q, in the window's coordinates.
        let (dx, dy) = ((c * bx - b * by) / det, (a * by - b * bx) / det);
        if !(dx.is_finite() && dy.is_finite()) {
            return start;
        }
        (qx, qy) = (qx + dx, qy + dy);
        if (qx - start.x as f64).abs().max((qy - start.y as f64).abs()) > n as f64 {
            return start;
        }
        if options.epsilon_px.is_nan() || dx.hypot(dy) < options.epsilon_px as f64 {
            break;
        }
    }
    Vec2::new(qx as f32, qy as f32)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vision::canny::tests::render;
    use glam::vec2;

    fn error(p: Vec2, truth: Vec2) -> f32 {
        p.distance(truth)
    }

    #[test]
    fn converges_to_x_corners_from_two_pixels_away() {
        // A checkerboard X-corner at (20.37, 21.81), edges at 20 and 110 degrees, 16x16
        // supersampled. Point symmetry cancels most bias: measured ~0.03 px; 0.08 allowed.
        let corner = Vec2::new(20.37, 21.81);
        let (s, c) = 20f32.to_radians().sin_cos();
        let img = render(42, 42, 16, 0.2, 0.8, |x, y| {
            let (dx, dy) = (x - corner.x, y - corner.y);
            (dx * c + dy * s > 0.0) == (-dx * s + dy * c > 0.0)
        });
        let o = CornerSubPixOptions::default();
        let mut found = Vec::new();
        for start in [vec2(22.0, 22.0), vec2(19.0, 20.0), vec2(18.5, 23.5), vec2(21.0, 19.9)] {
            let p = corner_subpix(&img, start, &o);
            assert!(error(p, corner) < 0.08, "from {start}: {p}");
            found.push(p);
        }
        // One fixed point, whatever the start.
        assert!(found.iter().all(|&p| error(p, found[0]) < 0.01), "{found:?}");
    }

    #[test]
    fn converges_near_l_corners_within_the_stated_bias() {
        // An axis-aligned square with its top-left vertex at (20.3, 20.6) (measured error 0.16 px),
        // and one rotated 20 degrees (0.29 px worst of its 4 vertices): 0.35 px allowed, from
        // starts 1.5 px inside, where a Harris maximum would be.
        let v0 = Vec2::new(20.3, 20.6);
        let img = render(48, 48, 16, 0.2, 0.8, |x, y| {
            x > v0.x && y > v0.y && x < v0.x + 20.0 && y < v0.y + 20.0
        });
        let o = CornerSubPixOptions::default();
        let p = corner_subpix(&img, vec2(21.4, 21.7), &o);
        assert!(error(p, v0) < 0.35, "{p}");
        let (centre, half, (s, c)) = (Vec2::new(32.3, 31.6), 15.0f32, 20f32.to_radians().sin_cos());
        let img = render(64, 64, 16, 0.2, 0.8, |x, y| {
            let (dx, dy) = (x - centre.x, y - centre.y);
            (dx * c + dy * s).abs() < half && (-dx * s + dy * c).abs() < half
        });
        for (u, v) in [(-1.0f32, -1.0f32), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            let vertex = centre + half * vec2(u * c - v * s, u * s + v * c);
            let to_centre = centre - vertex;
            let start = vertex + 1.5 / to_centre.length() * to_centre;
            let p = corner_subpix(&img, start, &o);
            assert!(error(p, vertex) < 0.35, "vertex {vertex}: {p}");
            assert!(error(p, vertex) < error(start, vertex), "no improvement at {vertex}");
        }
    }

    #[test]
    fn degenerate_windows_and_odd_input_return_the_start() {
        let o = CornerSubPixOptions::default();
        let flat = GrayImage::from_fn(9, 9, |_, _| 0.5);
        assert_eq!(corner_subpix(&flat, vec2(4.0, 4.0), &o), vec2(4.0, 4.0));
        // A straight edge only: singular system (no unique point), so no move along it.
        let edge = GrayImage::from_fn(30, 30, |x, _| if x > 15 { 0.8 } else { 0.2 });
        assert_eq!(corner_subpix(&edge, vec2(15.0, 12.0), &o), vec2(15.0, 12.0));
        assert_eq!(corner_subpix(&GrayImage::new(0, 0), vec2(1.0, 1.0), &o), vec2(1.0, 1.0));
        let nan = corner_subpix(&flat, vec2(f32::NAN, 3.0), &o);
        assert!(nan.x.is_nan() && nan.y == 3.0);
        let zero = CornerSubPixOptions { half_window_px: 0, ..o };
        assert_eq!(corner_subpix(&flat, vec2(2.0, 3.0), &zero), vec2(2.0, 3.0));
        let mut img = flat.clone();
        img.set(4, 4, f32::NAN);
        assert_eq!(corner_subpix(&img, vec2(4.0, 4.0), &o), vec2(4.0, 4.0));
        assert_eq!(corner_subpix(&flat, vec2(1e30, -1e30), &o), vec2(1e30, -1e30));
    }
}
