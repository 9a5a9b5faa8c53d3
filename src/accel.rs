//! The acceleration structure: one obvhs compressed wide BVH (CWBVH, Ylitie et al. 2017)
//! over every triangle of the scene, with closest-hit and any-hit (shadow) queries.
//!
//! The BVH knows nothing of materials: hits are reported as (triangle index, t,
//! barycentrics) and the integrator maps them to surfaces.

use crate::math::{Vec2, Vec3, Vec3A};
use crate::scene::Geometry;
use glam::UVec2;
use obvhs::BvhBuildParams;
use obvhs::aabb::Aabb;
use obvhs::bvh2::Bvh2;
use obvhs::bvh2::node::Bvh2Node;
use obvhs::bvh2::reinsertion::ReinsertionOptimizer;
use obvhs::cwbvh::CwBvh;
use obvhs::ploc::PlocBuilder;
use obvhs::ray::{Ray, RayHit};
use obvhs::rt_triangle::RtTriangle;
use obvhs::triangle::Triangle as ObvhsTriangle;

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
        Self::build_indices(geometry, index)
    }

    /// Builds the BVH over the triangles `range` of `geometry` (one instance's), in time
    /// proportional to the range, not to the whole geometry; hits report the index in
    /// `geometry`.
    pub fn build_range(geometry: &Geometry, range: std::ops::Range<u32>) -> Self {
        Self::build_indices(geometry, range.collect())
    }

    fn build_indices(geometry: &Geometry, index: Vec<u32>) -> Self {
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
    ///
    /// Any geometry builds in bounded time and depth (see [`build_cwbvh`]): huge or tiny
    /// coordinates, and thousands of coincident triangles, which obvhs's own build turned
    /// into a chain as deep as the triangle count (a stack overflow, and a traversal stack
    /// of 32 that silently drops nodes).
    pub fn from_triangles(tris: &[ObvhsTriangle]) -> Self {
        if tris.is_empty() {
            return Self {
                bvh: CwBvh::default(),
                triangles: Vec::new(),
                original: Vec::new(),
            };
        }
        let bvh = build_cwbvh(tris).0;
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
    /// the origin may be missed. Ray origins are offset from their surface only by a bound on
    /// its rounding error (`SurfaceInteraction::spawn_origin`, 4e-6 of the coordinate
    /// magnitude), so along a concave edge a surface within 0.1 mm of the shading point can
    /// be missed (and, as when origins were offset by 1e-4 (1 + |p|), geometry finer than
    /// 0.1 mm is unreliable); `tests/bvh_oracle.rs` keeps an ignored test that shows it.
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

/// Deepest binary BVH accepted from the PLOC build before [`median_bvh2`] replaces it. The
/// CWBVH collapses about three binary levels into one, and obvhs traverses it with a stack of
/// 32 entries that silently overwrites its last entry when full, so the binary depth must stay
/// well below 3 x 32; 64 also keeps the recursive conversion's stack use small.
pub const MAX_BVH2_DEPTH: usize = 64;

/// How a BVH was built (for tests): the binary depth of the tree converted, and whether the
/// PLOC tree was too deep and the median-split tree replaced it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BuildReport {
    /// Depth of the binary tree converted to the CWBVH (a single leaf has depth 1).
    pub bvh2_depth: usize,
    /// True when [`median_bvh2`] was used.
    pub median_fallback: bool,
}

/// Builds the CWBVH of `tris` (not empty) with obvhs (PLOC, reinsertion, conversion; see
/// [`build_params`]), made robust:
/// - obvhs works on coordinates scaled by a power of two `2^-k` that brings the largest
///   coordinate magnitude to [0.5, 1], so surface areas neither overflow (coordinates of
///   1e30 m gave infinite costs) nor underflow (1e-30 m gave zero costs); the finished
///   nodes are scaled back exactly (origin times `2^k`, exponent plus `k`);
/// - each triangle's box is padded by 1e-5 of its own extent plus 2^-40 of the scene's scale,
///   by a different pseudo-random fraction per side and triangle, so that no two boxes are
///   equal: PLOC merges only mutual nearest neighbours, and with equal costs (coincident
///   triangles, or the overflowed and underflowed costs above) it merged one pair per pass,
///   taking time quadratic in the triangle count and building a chain as deep as it;
/// - a tree deeper than [`MAX_BVH2_DEPTH`] all the same is replaced by [`median_bvh2`]
///   (depth `ceil(log2 n) + 1`).
///
/// Padded boxes still contain their triangles (every rounding is outward), so traversal
/// finds every hit.
pub fn build_cwbvh(tris: &[ObvhsTriangle]) -> (CwBvh, BuildReport) {
    let params = build_params();
    let magnitude = tris
        .iter()
        .flat_map(|t| [t.v0, t.v1, t.v2])
        .map(|v| v.abs().max_element() as f64)
        .filter(|m| m.is_finite())
        .fold(0.0f64, f64::max);
    let k = if magnitude > 0.0 {
        (magnitude.log2().ceil() as i32).clamp(-100, 100)
    } else {
        0
    };
    let scale = 2f64.powi(-k);
    let floor = 2f64.powi(-40);
    let boxes: Vec<Aabb> = tris
        .iter()
        .enumerate()
        .map(|(i, t)| {
            let lo = t.v0.as_dvec3().min(t.v1.as_dvec3()).min(t.v2.as_dvec3()) * scale;
            let hi = t.v0.as_dvec3().max(t.v1.as_dvec3()).max(t.v2.as_dvec3()) * scale;
            let pad = 1e-5 * (hi - lo).max_element() + floor;
            let mut h = crate::random::splitmix64(i as u64);
            let mut jitter = || {
                h = crate::random::splitmix64(h);
                pad * (0.5 + 0.5 * (h >> 11) as f64 / (1u64 << 53) as f64)
            };
            let lo = glam::DVec3::new(lo.x - jitter(), lo.y - jitter(), lo.z - jitter());
            let hi = glam::DVec3::new(hi.x + jitter(), hi.y + jitter(), hi.z + jitter());
            let down = |x: f64| {
                let f = x as f32;
                if f as f64 > x { f.next_down() } else { f }
            };
            let up = |x: f64| {
                let f = x as f32;
                if (f as f64) < x { f.next_up() } else { f }
            };
            Aabb {
                min: Vec3A::new(down(lo.x), down(lo.y), down(lo.z)),
                max: Vec3A::new(up(hi.x), up(hi.y), up(hi.z)),
            }
        })
        .collect();
    let mut bvh2 = PlocBuilder::with_capacity(boxes.len()).build(
        params.ploc_search_distance,
        &boxes,
        (0..boxes.len() as u32).collect(),
        params.sort_precision,
        params.search_depth_threshold,
    );
    ReinsertionOptimizer::default().run(&mut bvh2, params.reinsertion_batch_ratio, None);
    let mut report = BuildReport {
        bvh2_depth: bvh2_depth(&bvh2),
        median_fallback: false,
    };
    if report.bvh2_depth > MAX_BVH2_DEPTH {
        bvh2 = median_bvh2(&boxes);
        report = BuildReport {
            bvh2_depth: bvh2_depth(&bvh2),
            median_fallback: true,
        };
    }
    let mut cwbvh =
        obvhs::cwbvh::bvh2_to_cwbvh::bvh2_to_cwbvh(&bvh2, params.max_prims_per_leaf.clamp(1, 3), true, false);
    // Back to world coordinates: node boxes are p + q 2^(e - 127), q in 0..=255.
    let back = 2f64.powi(k);
    for n in &mut cwbvh.nodes {
        n.p = (n.p.as_dvec3() * back).as_vec3();
        n.e = n.e.map(|e| (e as i32 + k).clamp(1, 254) as u8);
    }
    let b = cwbvh.total_aabb;
    cwbvh.total_aabb = Aabb {
        min: (b.min.as_dvec3() * back).as_vec3a(),
        max: (b.max.as_dvec3() * back).as_vec3a(),
    };
    (cwbvh, report)
}

/// Depth of a binary BVH (a lone leaf: 1), without recursion.
pub fn bvh2_depth(bvh2: &Bvh2) -> usize {
    if bvh2.nodes.is_empty() {
        return 0;
    }
    let (mut deepest, mut stack) = (0, vec![(0usize, 1usize)]);
    while let Some((i, d)) = stack.pop() {
        deepest = deepest.max(d);
        let n = &bvh2.nodes[i];
        if n.prim_count == 0 {
            stack.push((n.first_index as usize, d + 1));
            stack.push((n.first_index as usize + 1, d + 1));
        }
    }
    deepest
}

/// A binary BVH of one primitive per leaf by object-median splits along the widest axis of
/// the centroids, built without recursion: depth `ceil(log2 n) + 1` whatever the boxes.
pub fn median_bvh2(boxes: &[Aabb]) -> Bvh2 {
    let n = boxes.len();
    let mut prims: Vec<u32> = (0..n as u32).collect();
    let centre = |i: u32| boxes[i as usize].center();
    let mut nodes = vec![Bvh2Node::default(); (2 * n).saturating_sub(1)];
    let mut next = 1usize;
    let mut stack = vec![(0usize, 0usize, n)];
    while let Some((node, start, end)) = stack.pop() {
        let mut aabb = Aabb::empty();
        for &p in &prims[start..end] {
            aabb = aabb.union(&boxes[p as usize]);
        }
        if end - start == 1 {
            nodes[node] = Bvh2Node::new(aabb, 1, start as u32);
            continue;
        }
        let mut c = Aabb::empty();
        for &p in &prims[start..end] {
            c.extend(centre(p));
        }
        let d = c.diagonal();
        let axis = if d.x >= d.y && d.x >= d.z {
            0
        } else if d.y >= d.z {
            1
        } else {
            2
        };
        let mid = start + (end - start) / 2;
        prims[start..end].select_nth_unstable_by(mid - start, |&a, &b| centre(a)[axis].total_cmp(&centre(b)[axis]));
        let left = next;
        next += 2;
        nodes[node] = Bvh2Node::new(aabb, 0, left as u32);
        stack.push((left, start, mid));
        stack.push((left + 1, mid, end));
    }
    let depth = (usize::BITS - (n.max(1) - 1).leading_zeros()) as usize + 1;
    Bvh2 {
        nodes,
        primitive_indices: prims,
        children_are_ordered_after_parents: true,
        max_depth: obvhs::bvh2::DEFAULT_MAX_STACK_DEPTH.max(depth + 1),
        ..Bvh2::default()
    }
}

/// `dir` with every -0.0 component turned into +0.0. obvhs 0.4's CWBVH traversal misses
/// every hit for directions with negative-zero components (such as `-Vec3::Z`), which the
/// camera and mirror reflections do produce; adding +0.0 clears the sign bit of zeros only.
#[inline]
pub(crate) fn positive_zeros(dir: Vec3) -> Vec3A {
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
