//! Where rays leaving a surface start: the floating-point error bound of a point on a
//! triangle and the point pushed off the surface by it (the approach of pbrt-v4's
//! `OffsetRayOrigin`, Pharr, Jakob and Humphreys, "Physically Based Rendering", 4th ed.,
//! section 6.8.6).
//!
//! The offset is [`OFFSET_REL`] (4e-6) times the largest coordinate magnitude of the hit
//! triangle's vertices and the point, so it follows the floating-point spacing of the geometry
//! being hit, and translating a scene changes shading only within f32 precision. Both the
//! surface interaction of the integrator and the emitter sampling of the lights use it, so it
//! lives below both.

use crate::math::Vec3;

/// Relative size of the ray-origin offset: the offset is this times the largest coordinate
/// magnitude (metres) among the hit triangle's vertices and the hit point. The rounding
/// errors it must cover are about 10 units in the last place of that magnitude (the
/// barycentric interpolation of `p`, rounding the offset point, and the edge vectors and dot
/// products of the ray-triangle test, whose plane distance is computed from the vertices):
/// 10 * 2^-24 = 6e-7; 4e-6 leaves a margin of 7. The offset is 0.4 mm for a triangle
/// 100 m from the world origin and 4 um for one within 1 m of it.
pub const OFFSET_REL: f32 = 4e-6;

/// The error bound [`OFFSET_REL`] `* max|coordinate|` of points on a triangle with vertices
/// `a`, `b`, `c`, metres.
#[inline(always)]
pub fn triangle_offset(a: Vec3, b: Vec3, c: Vec3) -> f32 {
    OFFSET_REL * a.abs().max(b.abs()).max(c.abs()).max_element()
}

/// `p` pushed by `offset` metres along `n` (unit) on the side of `w`, then rounded one float
/// further away from the surface in every coordinate (as pbrt-v4 does), so that rounding the
/// sum cannot pull the point back towards the surface.
#[inline(always)]
pub fn offset_point(p: Vec3, n: Vec3, offset: f32, w: Vec3) -> Vec3 {
    let n = if w.dot(n) >= 0.0 { n } else { -n };
    let mut o = p + n * offset;
    for k in 0..3 {
        if n[k] > 0.0 {
            o[k] = o[k].next_up();
        } else if n[k] < 0.0 {
            o[k] = o[k].next_down();
        }
    }
    o
}
