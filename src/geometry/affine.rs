//! The 2-D affine map (OpenCV's 2x3 layout), pixels to pixels in camsim's frame (top-left pixel
//! centre `(0, 0)`, x right, y down).

use glam::DVec2;

use super::Homography;

/// An affine map `x' = m[0][0] x + m[0][1] y + m[0][2]`, `y' = m[1][0] x + m[1][1] y +
/// m[1][2]` (OpenCV's 2x3 affine matrix layout), pixels of image `a` to pixels of image `b`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Affine2(pub [[f64; 3]; 2]);

impl Affine2 {
    /// The identity map.
    pub fn identity() -> Self {
        Self([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    }

    /// The image of `p`, px.
    #[inline]
    pub fn apply(&self, p: DVec2) -> DVec2 {
        let (m, x, y) = (&self.0, p.x, p.y);
        DVec2::new(m[0][0] * x + m[0][1] * y + m[0][2], m[1][0] * x + m[1][1] * y + m[1][2])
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
