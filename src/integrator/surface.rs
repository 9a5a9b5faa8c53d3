//! The surface at a ray hit: position, normals, uv and the object it belongs to.

use crate::accel::Hit;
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
        }
    }

    /// The surface of a hit on a moving instance, whose object-space triangle `transform`
    /// places in the world at the ray's time.
    #[inline]
    pub fn new_transformed(scene: &Scene, hit: &Hit, transform: &crate::math::Transform) -> Self {
        let mut si = Self::new(scene, hit);
        si.p = transform.point(si.p);
        si.ng = transform.normal(si.ng);
        si.ns = transform.normal(si.ns);
        if si.ns.dot(si.ng) < 0.0 {
            si.ns = -si.ns;
        }
        si
    }

    /// A ray origin just off the surface on the side of `w`, to avoid self-intersection:
    /// offset along the geometric normal by a relative epsilon of the position's magnitude.
    #[inline]
    pub fn spawn_origin(&self, w: Vec3) -> Vec3 {
        let eps = 1e-4 * (1.0 + self.p.abs().max_element());
        if w.dot(self.ng) >= 0.0 {
            self.p + self.ng * eps
        } else {
            self.p - self.ng * eps
        }
    }
}
