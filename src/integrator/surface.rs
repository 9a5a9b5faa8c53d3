//! The surface at a ray hit: position, normals, uv and the object it belongs to, and where
//! rays leaving it start.
//!
//! Ray origins are pushed off the surface along the geometric normal by a bound on the
//! floating-point error of the hit point (the approach of pbrt-v4's `OffsetRayOrigin`), not by
//! a fixed fraction of the distance to the world origin: the offset is [`OFFSET_REL`] (4e-6)
//! times the largest coordinate magnitude of the hit triangle's vertices and the point, so it
//! follows the floating-point spacing of the geometry being hit, and translating a scene
//! changes shading only within f32 precision. A very large triangle gets a large offset
//! everywhere on it (a plane 2 km across: 4 mm), so tessellate big ground planes where contact
//! shadows matter. Shading itself (next-event estimation, BSDFs) always happens at the exact hit
//! point [`SurfaceInteraction::p`]; the offset point is only a ray origin.

use crate::accel::Hit;
pub use crate::math::ray_offset::{OFFSET_REL, offset_point, triangle_offset};
use crate::math::{Vec2, Vec3};
use crate::scene::Scene;

/// Everything shading needs to know about a hit point.
#[derive(Clone, Copy, Debug)]
pub struct SurfaceInteraction {
    /// World position, metres (barycentric interpolation of the vertices).
    pub p: Vec3,
    /// Unit geometric normal, front side by winding (`(p1 - p0) x (p2 - p0)`).
    pub ng: Vec3,
    /// Unit shading normal (interpolated vertex normals, or `ng`), on the same side as `ng`.
    pub ns: Vec3,
    /// Texture coordinates.
    pub uv: Vec2,
    /// Index of the triangle.
    pub triangle: u32,
    /// Distance, metres, by which ray origins are pushed off the surface along `ng`: a bound
    /// on the error of `p` and of the ray-triangle test near it (see [`OFFSET_REL`]).
    pub offset: f32,
}

impl SurfaceInteraction {
    /// Reconstructs the surface of `hit` in `scene`.
    #[inline(always)]
    pub fn new(scene: &Scene, hit: &Hit) -> Self {
        let g = &scene.geometry;
        let tri = &g.triangles[hit.triangle as usize];
        let [i0, i1, i2] = tri.vertices.map(|v| v as usize);
        let (b1, b2) = (hit.barycentrics.x, hit.barycentrics.y);
        let b0 = 1.0 - b1 - b2;
        let (p0, p1, p2) = (g.positions[i0], g.positions[i1], g.positions[i2]);
        let p = p0 * b0 + p1 * b1 + p2 * b2;
        let ng = (p1 - p0).cross(p2 - p0).normalize_or_zero();
        let mut ns = ng;
        if tri.smooth {
            let n = (g.normals[i0] * b0 + g.normals[i1] * b1 + g.normals[i2] * b2).normalize_or_zero();
            if n != Vec3::ZERO {
                ns = if n.dot(ng) < 0.0 { -n } else { n };
            }
        }
        let uv = g.uvs[i0] * b0 + g.uvs[i1] * b1 + g.uvs[i2] * b2;
        Self {
            p,
            ng,
            ns,
            uv,
            triangle: hit.triangle,
            offset: triangle_offset(p0, p1, p2).max(OFFSET_REL * p.abs().max_element()),
        }
    }

    /// The surface of a hit on a moving instance, whose object-space triangle `transform`
    /// places in the world at the ray's time.
    #[inline]
    pub fn new_transformed(scene: &Scene, hit: &Hit, transform: &crate::math::Transform) -> Self {
        let mut si = Self::new(scene, hit);
        let m = transform.matrix;
        // The object-space bound grown by the linear part's largest column, plus the error
        // of transforming (and of carrying rays into object space) at the world magnitude.
        let stretch = m
            .x_axis
            .truncate()
            .length()
            .max(m.y_axis.truncate().length())
            .max(m.z_axis.truncate().length());
        si.p = transform.point(si.p);
        si.offset =
            si.offset * stretch + OFFSET_REL * (si.p.abs().max_element() + m.w_axis.truncate().abs().max_element());
        si.ng = transform.normal(si.ng);
        si.ns = transform.normal(si.ns);
        if si.ns.dot(si.ng) < 0.0 {
            si.ns = -si.ns;
        }
        si
    }

    /// A ray origin just off the surface on the side of `w`, to avoid self-intersection:
    /// `p` offset along the geometric normal by the error bound [`SurfaceInteraction::offset`]
    /// (see [`offset_point`]). Only rays start there; shading uses `p`.
    #[inline]
    pub fn spawn_origin(&self, w: Vec3) -> Vec3 {
        offset_point(self.p, self.ng, self.offset, w)
    }

    /// The shadow ray from this surface to `target` (a point light, or a point on an
    /// emitter already pushed off its own surface): origin [`SurfaceInteraction::spawn_origin`]
    /// on the side of `target`, unit direction and length, metres, shortened by a relative
    /// 1e-4 (pbrt's `ShadowEpsilon`). `None` when `target` is the origin itself.
    #[inline]
    pub fn shadow_ray_to(&self, target: Vec3) -> Option<(Vec3, Vec3, f32)> {
        let o = self.spawn_origin(target - self.p);
        let d = target - o;
        let len = d.length();
        (len > 0.0 && len.is_finite()).then(|| (o, d / len, len * (1.0 - 1e-4)))
    }
}
