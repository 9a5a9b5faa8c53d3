//! The scene's geometry at a moment in time: the static BVH, plus one object-space BVH per
//! moving instance, whose rays are carried into object space by the inverse of the
//! instance's keyframed transform at the ray's time (the two-level scheme of pbrt's
//! animated instances, with a linear list of moving instances: fine for tens of them).

use crate::accel::{Bvh, Hit};
use crate::math::{Transform, Vec3};
use crate::motion::Keyframes;
use crate::scene::Scene;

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
                let r = inst.triangles.clone();
                let bvh = Bvh::build_subset(&scene.geometry, |i| r.contains(&(i as u32)));
                Some(MovingInstance { bvh, motion })
            })
            .collect();
        Self { bvh, moving }
    }

    /// Closest hit along the unit direction `dir` from `origin` up to `t_max`, at `time_s`.
    #[inline(always)]
    pub fn intersect(&self, origin: Vec3, dir: Vec3, t_max: f32, time_s: f64) -> Option<WorldHit> {
        let mut best = self
            .bvh
            .intersect(origin, dir, t_max)
            .map(|hit| WorldHit { hit, transform: None });
        for m in &self.moving {
            let t = m.motion.transform(time_s);
            let inv = t.matrix.inverse();
            let (o, d) = (inv.transform_point3(origin), inv.transform_vector3(dir));
            let limit = best.map_or(t_max, |b| b.hit.t);
            if let Some(hit) = m.bvh.intersect(o, d, limit) {
                best = Some(WorldHit {
                    hit,
                    transform: Some(t),
                });
            }
        }
        best
    }

    /// Calls `visit(triangle)` for every triangle along the ray up to `t_max` at `time_s`,
    /// static and moving, in no particular order.
    #[inline(always)]
    pub fn for_each_hit(&self, origin: Vec3, dir: Vec3, t_max: f32, time_s: f64, mut visit: impl FnMut(u32)) {
        self.bvh.for_each_hit(origin, dir, t_max, |tri, _| visit(tri));
        for m in &self.moving {
            let inv = m.motion.transform(time_s).matrix.inverse();
            m.bvh.for_each_hit(
                inv.transform_point3(origin),
                inv.transform_vector3(dir),
                t_max,
                |tri, _| visit(tri),
            );
        }
    }

    /// True when anything lies between `origin` and `origin + t_max dir` at `time_s`.
    #[inline(always)]
    pub fn occluded(&self, origin: Vec3, dir: Vec3, t_max: f32, time_s: f64) -> bool {
        if self.bvh.occluded(origin, dir, t_max) {
            return true;
        }
        self.moving.iter().any(|m| {
            let inv = m.motion.transform(time_s).matrix.inverse();
            m.bvh
                .occluded(inv.transform_point3(origin), inv.transform_vector3(dir), t_max)
        })
    }
}
