//! The scene's geometry at a moment in time: the static BVH, plus one object-space BVH per
//! moving instance, whose rays are carried into object space by the inverse of the
//! instance's keyframed transform at the ray's time (the two-level scheme of pbrt's
//! animated instances). With [`TLAS_MIN_INSTANCES`] or more moving instances, a top-level
//! BVH over boxes that bound each one over all time picks the instances a ray can meet; a
//! linear list of them made every ray visit every moving instance (and the labels, with a
//! visibility ray per keypoint, quadratic in their number). Static objects share one BVH.

use crate::accel::{Bvh, Hit, positive_zeros};
use crate::math::Vec3A;
use crate::math::{Transform, Vec3};
use crate::motion::Keyframes;
use crate::scene::Scene;
use obvhs::aabb::Aabb;
use obvhs::bvh2::Bvh2;
use obvhs::ray::{Ray, RayHit};

/// A moving instance's object-space BVH and motion.
pub struct MovingInstance {
    /// Its triangles in object space.
    pub bvh: Bvh,
    /// Its object-to-world motion.
    pub motion: Keyframes,
}

/// Everything a ray can hit, at any time.
pub struct World<'a> {
    /// The static triangles (world space).
    pub bvh: &'a Bvh,
    /// The moving instances.
    pub moving: Vec<MovingInstance>,
    /// Top-level BVH over the moving instances' all-time bounds (primitive `i` is
    /// `moving[tlas.primitive_indices[i]]`), when there are at least [`TLAS_MIN_INSTANCES`].
    tlas: Option<Bvh2>,
}

/// Moving-instance count from which rays find them through a top-level BVH rather than a
/// linear list.
pub const TLAS_MIN_INSTANCES: usize = 8;

/// A world-space box that holds the instance's triangles `range` (stored in object space) at
/// every time under `motion`: a vertex `p` is at `T(t) + R(t) S(t) p`, with `T` piecewise
/// linear between the keys (held outside them), so within the keys' translations' box grown
/// by the largest key scale times the largest `|p|`.
fn swept_bounds(scene: &Scene, range: std::ops::Range<u32>, motion: &Keyframes) -> Aabb {
    let reach = range
        .flat_map(|i| scene.geometry.triangle_positions(i as usize))
        .map(|p| p.length())
        .fold(0.0f32, f32::max);
    let mut b = Aabb::empty();
    for k in motion.keys() {
        let r = k.scale.abs().max_element() * reach * (1.0 + 1e-5) + 1e-6;
        b.extend(Vec3A::from(k.translate - Vec3::splat(r)));
        b.extend(Vec3A::from(k.translate + Vec3::splat(r)));
    }
    b
}

/// A hit, with the object-to-world transform at the ray's time for a moving instance.
#[derive(Clone, Copy, Debug)]
pub struct WorldHit {
    /// The triangle hit (`t` along the world ray).
    pub hit: Hit,
    /// `Some` for a moving instance: where its object-space triangle was at the ray's time.
    pub transform: Option<Transform>,
}

impl<'a> World<'a> {
    /// The world of `scene` with its static BVH `bvh`; builds the moving instances' BVHs.
    pub fn new(scene: &Scene, bvh: &'a Bvh) -> Self {
        let moving = scene
            .instances
            .iter()
            .filter_map(|inst| {
                let motion = inst.motion.clone()?;
                let bvh = Bvh::build_range(&scene.geometry, inst.triangles.clone());
                Some((MovingInstance { bvh, motion }, inst.triangles.clone()))
            })
            .collect::<Vec<_>>();
        let tlas = (moving.len() >= TLAS_MIN_INSTANCES).then(|| {
            let boxes: Vec<Aabb> = moving
                .iter()
                .map(|(m, range)| swept_bounds(scene, range.clone(), &m.motion))
                .collect();
            crate::accel::median_bvh2(&boxes)
        });
        let moving = moving.into_iter().map(|(m, _)| m).collect();
        Self { bvh, moving, tlas }
    }

    /// Calls `visit(instance)` for the moving instances the ray may meet (all of them without
    /// a top-level BVH); `visit` returns the distance of its hit (`f32::INFINITY` for none),
    /// which shortens the ray for the rest, or `None` to stop.
    #[inline(always)]
    fn each_moving(
        &self,
        origin: Vec3,
        dir: Vec3,
        t_max: f32,
        mut visit: impl FnMut(&MovingInstance, f32) -> Option<f32>,
    ) {
        match &self.tlas {
            None => {
                let mut limit = t_max;
                for m in &self.moving {
                    match visit(m, limit) {
                        Some(t) => limit = limit.min(t),
                        None => return,
                    }
                }
            }
            Some(tlas) => {
                let mut stop = false;
                let ray = Ray::new(Vec3A::from(origin), positive_zeros(dir), 0.0, t_max);
                tlas.ray_traverse(ray, &mut RayHit::none(), |ray, id| {
                    if stop {
                        return f32::INFINITY;
                    }
                    let m = &self.moving[tlas.primitive_indices[id] as usize];
                    match visit(m, ray.tmax) {
                        Some(t) => t,
                        None => {
                            stop = true;
                            f32::INFINITY
                        }
                    }
                });
            }
        }
    }

    /// Closest hit along the unit direction `dir` from `origin` up to `t_max`, at `time_s`.
    #[inline(always)]
    pub fn intersect(&self, origin: Vec3, dir: Vec3, t_max: f32, time_s: f64) -> Option<WorldHit> {
        let mut best = self
            .bvh
            .intersect(origin, dir, t_max)
            .map(|hit| WorldHit { hit, transform: None });
        let limit = best.map_or(t_max, |b| b.hit.t);
        self.each_moving(origin, dir, limit, |m, limit| {
            let t = m.motion.transform(time_s);
            let inv = t.matrix.inverse();
            let (o, d) = (inv.transform_point3(origin), inv.transform_vector3(dir));
            let limit = best.map_or(limit, |b| b.hit.t.min(limit));
            Some(match m.bvh.intersect(o, d, limit) {
                Some(hit) => {
                    best = Some(WorldHit {
                        hit,
                        transform: Some(t),
                    });
                    hit.t
                }
                None => f32::INFINITY,
            })
        });
        best
    }

    /// Calls `visit(triangle)` for every triangle along the ray up to `t_max` at `time_s`,
    /// static and moving, in no particular order.
    #[inline(always)]
    pub fn for_each_hit(&self, origin: Vec3, dir: Vec3, t_max: f32, time_s: f64, mut visit: impl FnMut(u32)) {
        self.bvh.for_each_hit(origin, dir, t_max, |tri, _| visit(tri));
        self.each_moving(origin, dir, t_max, |m, _| {
            let inv = m.motion.transform(time_s).matrix.inverse();
            m.bvh.for_each_hit(
                inv.transform_point3(origin),
                inv.transform_vector3(dir),
                t_max,
                |tri, _| visit(tri),
            );
            Some(f32::INFINITY)
        });
    }

    /// True when anything lies between `origin` and `origin + t_max dir` at `time_s`.
    #[inline(always)]
    pub fn occluded(&self, origin: Vec3, dir: Vec3, t_max: f32, time_s: f64) -> bool {
        if self.bvh.occluded(origin, dir, t_max) {
            return true;
        }
        let mut hit = false;
        self.each_moving(origin, dir, t_max, |m, _| {
            let inv = m.motion.transform(time_s).matrix.inverse();
            hit = m
                .bvh
                .occluded(inv.transform_point3(origin), inv.transform_vector3(dir), t_max);
            if hit { None } else { Some(f32::INFINITY) }
        });
        hit
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    /// 64 quads in a row, each sliding 0.1 m along x over one second.
    fn scene() -> Scene {
        let mut text = String::from(
            "[camera]\nposition = [0.0, 0.0, 10.0]\nlook_at = [0.0, 0.0, 0.0]\nresolution = [8, 8]\nfocal_length_mm = 35.0\n\n[materials.m]\ntype = \"lambertian\"\nalbedo = [0.5, 0.5, 0.5]\n",
        );
        for i in 0..64 {
            let x = i as f32 * 0.5 - 16.0;
            text += &format!(
                "\n[[object]]\ntype = \"quad\"\nsize = [0.3, 0.3]\nmaterial = \"m\"\nkeyframes = [{{ time_s = 0.0, translate = [{x}, 0.0, 0.0], rotate_deg = [0.0, 0.0, 0.0] }}, {{ time_s = 1.0, translate = [{}, 0.0, 0.0], rotate_deg = [0.0, 0.0, 45.0] }}]\n",
                x + 0.1
            );
        }
        crate::scene::load_str(&text, Path::new("<moving>"), Path::new(".")).unwrap()
    }

    /// Issue 12: every ray visited every moving instance. With the top-level BVH a ray that
    /// crosses one quad's path visits only the instances whose all-time bounds it crosses,
    /// and hits agree exactly with the linear list's.
    #[test]
    fn rays_visit_only_the_moving_instances_they_can_meet() {
        let scene = scene();
        let bvh = Bvh::build(&scene.geometry);
        let world = World::new(&scene, &bvh);
        assert_eq!(world.moving.len(), 64);
        assert!(world.tlas.is_some());
        let mut visits = 0;
        world.each_moving(Vec3::new(0.05, 0.0, 5.0), -Vec3::Z, f32::INFINITY, |_, _| {
            visits += 1;
            Some(f32::INFINITY)
        });
        assert!((1..=2).contains(&visits), "{visits} of 64 instances visited");
        let linear = World {
            bvh: &bvh,
            moving: World::new(&scene, &bvh).moving,
            tlas: None,
        };
        let mut hits = 0;
        for k in 0..400 {
            let o = Vec3::new(k as f32 * 0.0837 - 16.5, (k % 7) as f32 * 0.04 - 0.12, 5.0);
            let d = Vec3::new(0.01 * (k % 3) as f32, 0.0, -1.0).normalize();
            let t = (k % 11) as f64 / 10.0;
            let (a, b) = (
                world.intersect(o, d, f32::INFINITY, t),
                linear.intersect(o, d, f32::INFINITY, t),
            );
            assert_eq!(a.map(|h| h.hit), b.map(|h| h.hit), "ray {k}");
            assert_eq!(world.occluded(o, d, 10.0, t), linear.occluded(o, d, 10.0, t), "ray {k}");
            hits += a.is_some() as u32;
        }
        assert!(hits > 100, "{hits} hits");
    }
}
