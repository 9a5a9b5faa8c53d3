//! The acceleration structure: one obvhs compressed wide BVH (CWBVH, Ylitie et al. 2017)
//! over every triangle of the scene, with closest-hit and any-hit (shadow) queries.
//!
//! The BVH knows nothing of materials: hits are reported as (triangle index, t,
//! barycentrics) and the integrator maps them to surfaces.

use crate::math::{Vec2, Vec3, Vec3A};
use crate::scene::Geometry;
use glam::UVec2;
use obvhs::BvhBuildParams;
use obvhs::cwbvh::CwBvh;
use obvhs::ray::{Ray, RayHit};
use obvhs::rt_triangle::RtTriangle;
use obvhs::triangle::Triangle as ObvhsTriangle;
use std::time::Duration;

/// A ray-triangle hit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Distance along the (unit) ray direction, metres.
    pub t: f32,
    /// Index into [`Geometry::triangles`].
    pub triangle: u32,
    /// Barycentrics `(b1, b2)`: the point is `(1 - b1 - b2) p0 + b1 p1 + b2 p2`.
    pub barycentrics: Vec2,
}

/// A CWBVH over all triangles, with the triangles stored in BVH order for locality.
pub struct Bvh {
    bvh: CwBvh,
    /// Triangles in BVH leaf order.
    triangles: Vec<RtTriangle>,
    /// For each BVH-ordered triangle, its index in the scene's geometry.
    original: Vec<u32>,
}

/// obvhs build parameters: `slow_build` (a wider PLOC search and more reinsertion than
/// `medium_build`) without its pre-split of large triangles (which would list a triangle in
/// several leaves and gained nothing on the Cornell box). It takes 8 % fewer instructions
/// per Cornell-box sample than `medium_build` (callgrind) and builds a million triangles in
/// 0.9 s (medium: 0.7 s) on 2 cores.
fn build_params() -> BvhBuildParams {
    BvhBuildParams {
        pre_split: false,
        ..BvhBuildParams::slow_build()
    }
}

impl Bvh {
    /// Builds the BVH over the static triangles (obvhs PLOC build with reinsertion, see
    /// [`build_params`]); moving instances get their own (see
    /// `integrator::world`).
    pub fn build(geometry: &Geometry) -> Self {
        Self::build_subset(geometry, |i| !geometry.triangles[i].moving)
    }

    /// Builds the BVH over the triangles `i` of `geometry` for which `keep(i)`; hits report
    /// the index in `geometry`.
    pub fn build_subset(geometry: &Geometry, keep: impl Fn(usize) -> bool) -> Self {
        let index: Vec<u32> = (0..geometry.triangles.len())
            .filter(|&i| keep(i))
            .map(|i| i as u32)
            .collect();
        let tris: Vec<ObvhsTriangle> = index
            .iter()
            .map(|&i| {
                let [a, b, c] = geometry.triangle_positions(i as usize);
                ObvhsTriangle {
                    v0: a.into(),
                    v1: b.into(),
                    v2: c.into(),
                }
            })
            .collect();
        let mut bvh = Self::from_triangles(&tris);
        for o in &mut bvh.original {
            *o = index[*o as usize];
        }
        bvh
    }

    /// Builds the BVH over bare triangles (triangle `i` of the input reports index `i`).
    pub fn from_triangles(tris: &[ObvhsTriangle]) -> Self {
        if tris.is_empty() {
            return Self {
                bvh: CwBvh::default(),
                triangles: Vec::new(),
                original: Vec::new(),
            };
        }
        let bvh = obvhs::cwbvh::builder::build_cwbvh_from_tris(tris, build_params(), &mut Duration::default());
        let triangles = bvh
            .primitive_indices
            .iter()
            .map(|&i| RtTriangle::from(&tris[i as usize]))
            .collect();
        let original = bvh.primitive_indices.clone();
        Self {
            bvh,
            triangles,
            original,
        }
    }

    /// Number of triangles.
    pub fn len(&self) -> usize {
        self.triangles.len()
    }

    /// True when the BVH holds no triangle.
    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }

    /// Closest hit with `t` in `[1e-4, t_max)` along the unit direction `dir` from `origin`.
    ///
    /// Limitation: obvhs 0.4 culls BVH nodes the ray leaves before t = 1e-4 (its node test
    /// clamps to a fixed epsilon rather than `ray.tmin`), so surfaces nearer than 0.1 mm to
    /// the origin may be missed. Ray origins are offset from surfaces by at least that much
    /// (`SurfaceInteraction::spawn_origin`), so this only matters for geometry finer than
    /// 0.1 mm; `tests/bvh_oracle.rs` keeps an ignored test that shows it.
    ///
    /// The traversal is obvhs's own (`obvhs::traverse!`, as in `CwBvh::ray_traverse`),
    /// expanded here so that it inlines into the caller, which the path tracer compiles a
    /// second time for AVX2 CPUs.
    #[inline(always)]
    pub fn intersect(&self, origin: Vec3, dir: Vec3, t_max: f32) -> Option<Hit> {
        if self.triangles.is_empty() {
            return None;
        }
        let ray = Ray::new(Vec3A::from(origin), positive_zeros(dir), 0.0, t_max);
        let mut traverse_ray = ray;
        let (mut best_t, mut best_id) = (f32::INFINITY, u32::MAX);
        let mut state = self.bvh.new_traversal(ray.direction);
        let mut node;
        obvhs::traverse!(
            self.bvh,
            node,
            state,
            node.intersect_ray(&traverse_ray, state.oct_inv4),
            {
                let t = self.triangles[state.primitive_id as usize].intersect(&traverse_ray);
                if t < traverse_ray.tmax {
                    best_id = state.primitive_id;
                    best_t = t;
                    traverse_ray.tmax = t;
                }
            }
        );
        if best_t >= t_max {
            return None;
        }
        let tri = &self.triangles[best_id as usize];
        let b = tri.compute_barycentric(&ray);
        Some(Hit {
            t: best_t,
            triangle: self.original[best_id as usize],
            barycentrics: b,
        })
    }

    /// Calls `visit(triangle, t)` for every triangle the ray meets with `t` in
    /// `[1e-4, t_max)`, in no particular order (the ground truth's amodal masks use it).
    #[inline(always)]
    pub fn for_each_hit(&self, origin: Vec3, dir: Vec3, t_max: f32, mut visit: impl FnMut(u32, f32)) {
        if self.triangles.is_empty() {
            return;
        }
        let ray = Ray::new(Vec3A::from(origin), positive_zeros(dir), 0.0, t_max);
        let mut hit = RayHit::none();
        self.bvh.ray_traverse(ray, &mut hit, |r, id| {
            let t = self.triangles[id].intersect(r);
            if t < t_max {
                visit(self.original[id], t);
            }
            // Report no hit, so the ray is not shortened and every triangle is visited.
            f32::INFINITY
        });
    }

    /// True when anything lies on the segment from `origin` along `dir` (unit) between
    /// t = 1e-4 and `t_max` (see [`Bvh::intersect`] for the lower bound).
    #[inline(always)]
    pub fn occluded(&self, origin: Vec3, dir: Vec3, t_max: f32) -> bool {
        if self.triangles.is_empty() {
            return false;
        }
        let ray = Ray::new(Vec3A::from(origin), positive_zeros(dir), 0.0, t_max);
        let mut state = self.bvh.new_traversal(ray.direction);
        let mut node;
        let mut hit = false;
        'outer: {
            obvhs::traverse!(self.bvh, node, state, node.intersect_ray(&ray, state.oct_inv4), {
                if self.triangles[state.primitive_id as usize].intersect(&ray) < ray.tmax {
                    hit = true;
                    break 'outer;
                }
            });
        }
        hit
    }
}

/// `dir` with every -0.0 component turned into +0.0. obvhs 0.4's CWBVH traversal misses
/// every hit for directions with negative-zero components (such as `-Vec3::Z`), which the
/// camera and mirror reflections do produce; adding +0.0 clears the sign bit of zeros only.
#[inline]
fn positive_zeros(dir: Vec3) -> Vec3A {
    Vec3A::from(dir + Vec3::ZERO)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn barycentrics_weight_vertices_one_and_two() {
        let t = ObvhsTriangle {
            v0: Vec3A::new(0.0, 0.0, 0.0),
            v1: Vec3A::new(1.0, 0.0, 0.0),
            v2: Vec3A::new(0.0, 1.0, 0.0),
        };
        let bvh = Bvh::from_triangles(&[t]);
        let hit = bvh
            .intersect(Vec3::new(0.2, 0.3, 1.0), -Vec3::Z, f32::INFINITY)
            .unwrap();
        assert!((hit.t - 1.0).abs() < 1e-6);
        assert!(
            (hit.barycentrics - Vec2::new(0.2, 0.3)).length() < 1e-6,
            "{:?}",
            hit.barycentrics
        );
        // Directions with negative zeros (-Vec3::Z is (-0, -0, -1)) must hit too.
        assert!(bvh.occluded(Vec3::new(0.2, 0.3, 1.0), -Vec3::Z, 2.0));
        let tilted = ObvhsTriangle {
            v1: Vec3A::new(1.0, 0.0, 0.1),
            ..t
        };
        assert!(
            Bvh::from_triangles(&[tilted, t])
                .intersect(Vec3::new(0.2, 0.3, 1.0), -Vec3::Z, f32::INFINITY)
                .is_some()
        );
    }
}
