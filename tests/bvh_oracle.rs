//! The CWBVH (`camsim::accel::Bvh`) against a brute-force oracle: every triangle tested
//! with an f64 Möller–Trumbore, for closest hits, any-hit (occlusion) queries and
//! barycentrics, on random rays over random soups, closed meshes, degenerate-ish layouts
//! and the Cornell box scene.
//!
//! # How ambiguity is handled
//!
//! The BVH intersects in f32 and the oracle in f64, so rays that pass within rounding of a
//! triangle edge, graze a triangle's plane, or start on a surface (t ~ 0) may legitimately
//! get different answers. Rather than avoid every such ray by construction (impossible for
//! random soups), the oracle classifies each triangle the ray crosses:
//!
//! - a *definite* hit: every barycentric > [`EDGE`] (1e-4, so the hit point is farther than
//!   1e-4 in barycentric terms from every edge), the hit is in front of the origin by more than
//!   its t tolerance and more than [`NEAR`] (obvhs culls BVH nodes nearer than 1e-4; see
//!   `hits_nearer_than_1e_4_are_found`), and the ray is not grazing (|cos| >= [`GRAZE`]);
//! - a *marginal* hit: within those margins of being a hit (barycentrics >= -1e-4,
//!   t >= -tolerance) but not definite.
//!
//! A ray is *ambiguous* when some marginal hit lies no farther than the closest definite hit
//! (plus tolerance). Unambiguous rays must agree exactly: hit vs miss, triangle (up to ties
//! within the t tolerance), t, barycentrics, `occluded` and `intersect` with t_max just below
//! and just above the closest t. Ambiguous rays are counted (the count must stay small except
//! in the two sets built to start on surfaces) and get a weaker check: whatever the BVH
//! reports must be a definite or marginal hit of the oracle, at a consistent t, and no
//! definite hit may be skipped (by `intersect` or by `occluded`).
//!
//! Tolerances: t within 1e-5 of max(t, distance to the triangle's farthest vertex) (the
//! magnitude that bounds Möller–Trumbore's f32 rounding), widened for slivers in proportion to
//! their condition number and for rays within 6 degrees of the plane by 0.1 / cos, because
//! an f32 intersector cannot place such planes any better. The long-thin-sliver test
//! needs that widening; every other mesh is well conditioned and gets plain 1e-5.
//!
//! The oracle accepts t in [0, t_max] (inclusive at 0), the contract documented on
//! `Bvh::intersect`; hits at t ~ 0 are marginal anyway, so (0, t_max] vs [0, t_max] only
//! matters for the ambiguous class.

use camsim::accel::Bvh;
use camsim::math::{Quat, Transform, Vec2, Vec3};
use camsim::random::RandomStream;
use camsim::scene::mesh::TriMesh;
use glam::DVec3;
use obvhs::triangle::Triangle as ObvhsTriangle;

/// Barycentric margin around edges: closer than this is "on the edge" (marginal).
const EDGE: f64 = 1e-4;
/// Relative tolerance on t (relative to the larger of t and the distance to the triangle's
/// vertices, which is what bounds the f32 rounding of Möller–Trumbore's t).
const T_REL: f64 = 1e-5;
/// Rays at a smaller |cos| to the triangle's plane are grazing (t is ill-conditioned).
const GRAZE: f64 = 0.02;
/// Hits nearer than this are marginal: obvhs 0.4 clamps node entry distances to >= 1e-4.
const NEAR: f64 = 2e-4;
/// Relative margin of the any-hit t_max below / above the closest t.
const OCC_MARGIN: f64 = 1e-3;

// ---------------------------------------------------------------------------------------
// Random numbers: camsim's stream with a fixed seed per test.

struct Rng(RandomStream);

impl Rng {
    /// The stream of `seed` (the sequence of sequential SplitMix64 started at `seed`).
    fn new(seed: u64) -> Self {
        Rng(RandomStream::seeded(seed))
    }
    fn next_u64(&mut self) -> u64 {
        self.0.next_u64()
    }
    /// Uniform in [0, 1).
    fn f32(&mut self) -> f32 {
        self.0.next_f32()
    }
    fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.f32()
    }
    /// Log-uniform in [lo, hi].
    fn log_range(&mut self, lo: f32, hi: f32) -> f32 {
        (lo.ln() + (hi.ln() - lo.ln()) * self.f32()).exp()
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
    fn coin(&mut self) -> bool {
        self.next_u64() & 1 == 1
    }
    fn in_box(&mut self, lo: Vec3, hi: Vec3) -> Vec3 {
        Vec3::new(self.range(lo.x, hi.x), self.range(lo.y, hi.y), self.range(lo.z, hi.z))
    }
    /// Uniform on the unit sphere.
    fn unit(&mut self) -> Vec3 {
        let z = self.range(-1.0, 1.0);
        let phi = self.range(0.0, std::f32::consts::TAU);
        let r = (1.0 - z * z).max(0.0).sqrt();
        Vec3::new(r * phi.cos(), r * phi.sin(), z).normalize()
    }
    /// A point on triangle `t` with barycentrics away from the edges by at least `margin`.
    fn on_triangle(&mut self, t: &[Vec3; 3], margin: f32) -> Vec3 {
        let (mut a, mut b) = (self.f32(), self.f32());
        if a + b > 1.0 {
            (a, b) = (1.0 - a, 1.0 - b);
        }
        let s = 1.0 - 3.0 * margin;
        let (a, b) = (margin + s * a, margin + s * b);
        (1.0 - a - b) * t[0] + a * t[1] + b * t[2]
    }
}

// ---------------------------------------------------------------------------------------
// The oracle.

fn d(v: Vec3) -> DVec3 {
    v.as_dvec3()
}

/// One triangle the ray crosses (or nearly crosses), from the f64 Möller–Trumbore.
#[derive(Clone, Copy, Debug)]
struct Crossing {
    tri: u32,
    t: f64,
    /// Smallest of the three barycentrics.
    min_bary: f64,
    /// |cos| between the ray and the triangle's normal.
    cos: f64,
    /// Absolute tolerance on t for this triangle.
    tol: f64,
}

impl Crossing {
    fn definite(&self) -> bool {
        self.min_bary > EDGE && self.t > self.tol.max(NEAR) && self.cos >= GRAZE
    }
}

/// `|e1| |e2| / |e1 x e2|` (1 / sin of the angle at vertex 0), at least 1: how much f32
/// rounding of the vertices is amplified in the triangle's normal, hence in its plane.
fn condition(p: &[DVec3; 3]) -> f64 {
    let (e1, e2) = (p[1] - p[0], p[2] - p[0]);
    (e1.length() * e2.length() / e1.cross(e2).length()).max(1.0)
}

/// Relative tolerance for triangle `p`: [`T_REL`], widened for ill-conditioned triangles
/// (slivers, condition > 10) in proportion to their condition, since an f32 intersector
/// cannot place their plane any better.
fn rel_tolerance(p: &[DVec3; 3]) -> f64 {
    T_REL * (condition(p) / 10.0).max(1.0)
}

/// Absolute tolerance on the t of a hit on triangle `p` from `o`: relative to the larger of
/// t and the distance to the farthest vertex, which is what bounds Möller–Trumbore's f32
/// rounding (the brief's "1e-5 relative" for the usual t >= distance to the triangle).
fn t_tolerance(p: &[DVec3; 3], o: DVec3, t: f64) -> f64 {
    let reach = (p[0] - o).length().max((p[1] - o).length()).max((p[2] - o).length());
    rel_tolerance(p) * t.abs().max(reach)
}

/// f64 Möller–Trumbore of one triangle; `None` when parallel or farther than the margins
/// from a hit.
fn cross_triangle(i: usize, p: &[DVec3; 3], o: DVec3, dir: DVec3) -> Option<Crossing> {
    let e1 = p[1] - p[0];
    let e2 = p[2] - p[0];
    let pvec = dir.cross(e2);
    let det = e1.dot(pvec);
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let inv = 1.0 / det;
    let s = o - p[0];
    let b1 = s.dot(pvec) * inv;
    let q = s.cross(e1);
    let b2 = dir.dot(q) * inv;
    let t = e2.dot(q) * inv;
    let min_bary = b1.min(b2).min(1.0 - b1 - b2);
    let n = e1.cross(e2);
    let cos = det.abs() / (n.length() * dir.length());
    // An error in the plane moves t by that error / cos: widen below |cos| = 0.1 (84 deg).
    let tol = t_tolerance(p, o, t) * (0.1 / cos).max(1.0);
    if min_bary < -EDGE || t < -tol {
        return None;
    }
    Some(Crossing {
        tri: i as u32,
        t,
        min_bary,
        cos,
        tol,
    })
}

/// Every crossing of the ray (definite or marginal), by brute force.
fn crossings(tris: &[[DVec3; 3]], o: Vec3, dir: Vec3) -> Vec<Crossing> {
    let (o, dir) = (d(o), d(dir));
    tris.iter()
        .enumerate()
        .filter_map(|(i, p)| cross_triangle(i, p, o, dir))
        .collect()
}

/// The plain brute-force queries: closest definite-or-marginal hit with t in [0, t_max] and
/// "anything in [0, t_max]" (used by the hand-made known-answer tests).
fn oracle_closest(tris: &[[DVec3; 3]], o: Vec3, dir: Vec3, t_max: f64) -> Option<(f64, u32)> {
    crossings(tris, o, dir)
        .into_iter()
        .filter(|c| c.min_bary >= 0.0 && c.t >= 0.0 && c.t <= t_max)
        .min_by(|a, b| a.t.total_cmp(&b.t))
        .map(|c| (c.t, c.tri))
}

// ---------------------------------------------------------------------------------------
// Comparison of the BVH with the oracle over a set of rays.

#[derive(Default, Debug)]
struct Stats {
    rays: usize,
    hits: usize,
    ambiguous: usize,
    /// Ambiguous rays where the BVH's closest hit (or miss) differs from the oracle's nearest
    /// crossing: allowed, counted for information.
    ambiguous_disagreements: usize,
    failures: usize,
    messages: Vec<String>,
}

impl Stats {
    fn fail(&mut self, msg: String) {
        self.failures += 1;
        if self.messages.len() < 12 {
            self.messages.push(msg);
        }
    }
}

fn to_f64(tris: &[[Vec3; 3]]) -> Vec<[DVec3; 3]> {
    tris.iter().map(|t| t.map(d)).collect()
}

fn to_obvhs(tris: &[[Vec3; 3]]) -> Vec<ObvhsTriangle> {
    tris.iter()
        .map(|[a, b, c]| ObvhsTriangle {
            v0: (*a).into(),
            v1: (*b).into(),
            v2: (*c).into(),
        })
        .collect()
}

/// Checks that the reconstructed point `(1-b1-b2) p0 + b1 p1 + b2 p2` is `o + t dir`.
fn check_barycentrics(st: &mut Stats, what: &str, p: &[DVec3; 3], o: Vec3, dir: Vec3, h: &camsim::accel::Hit) {
    let (b1, b2) = (h.barycentrics.x as f64, h.barycentrics.y as f64);
    let q = (1.0 - b1 - b2) * p[0] + b1 * p[1] + b2 * p[2];
    let r = d(o) + h.t as f64 * d(dir);
    // The same scale as the t tolerance: 1e-4 * max(t, distance to the vertices), widened
    // like it for slivers.
    let tol = 10.0 * t_tolerance(p, d(o), h.t as f64);
    if (q - r).length() > tol {
        st.fail(format!(
            "{what}: barycentrics {:?} give {q:?}, ray point {r:?} (tolerance {tol})",
            h.barycentrics
        ));
    }
}

/// Compares closest hit, any hit and barycentrics of `bvh` with the oracle over `rays`.
/// `tris` are the triangles the BVH was built over, in the same order.
fn compare(name: &str, tris: &[[Vec3; 3]], bvh: &Bvh, rays: &[(Vec3, Vec3)]) -> Stats {
    let tris64 = to_f64(tris);
    let mut st = Stats::default();
    for (k, &(o, dir)) in rays.iter().enumerate() {
        st.rays += 1;
        let what = format!("{name} ray {k} o={o:?} d={dir:?}");
        let cs = crossings(&tris64, o, dir);
        let closest_def = cs
            .iter()
            .filter(|c| c.definite())
            .min_by(|a, b| a.t.total_cmp(&b.t))
            .copied();
        let t_def = closest_def.map_or(f64::INFINITY, |c| c.t);
        let ambiguous = cs.iter().any(|c| !c.definite() && c.t <= t_def + c.tol);
        let hit = bvh.intersect(o, dir, f32::INFINITY);
        if hit.is_some() {
            st.hits += 1;
        }
        if let Some(h) = &hit {
            if (h.triangle as usize) < tris.len() {
                let c = cs.iter().find(|c| c.tri == h.triangle);
                if c.is_none_or(|c| c.cos >= GRAZE) {
                    check_barycentrics(&mut st, &what, &tris64[h.triangle as usize], o, dir, h);
                }
            } else {
                st.fail(format!("{what}: triangle index {} out of range", h.triangle));
                continue;
            }
        }

        if !ambiguous {
            match (closest_def, hit) {
                (None, None) => {
                    if bvh.occluded(o, dir, f32::INFINITY) {
                        st.fail(format!("{what}: oracle misses, occluded(inf) is true"));
                    }
                }
                (Some(c), Some(h)) => {
                    // The reported triangle must be a definite hit tied with the closest.
                    match cs.iter().find(|x| x.tri == h.triangle) {
                        Some(x) if x.definite() && (x.t - c.t).abs() <= c.tol.max(x.tol) => {
                            if (h.t as f64 - x.t).abs() > x.tol || (h.t as f64 - c.t).abs() > c.tol.max(x.tol) {
                                st.fail(format!(
                                    "{what}: t {} vs oracle {} (triangle {}, condition {}, cos {})",
                                    h.t,
                                    x.t,
                                    x.tri,
                                    condition(&tris64[x.tri as usize]),
                                    x.cos
                                ));
                            }
                        }
                        other => st.fail(format!(
                            "{what}: BVH hit triangle {} at t {}, oracle's closest is triangle {} at t {} (BVH's triangle: {other:?})",
                            h.triangle, h.t, c.tri, c.t
                        )),
                    }
                    // 1e-3 relative, or twice the t tolerance where that is larger (short
                    // rays to slivers).
                    let margin = (OCC_MARGIN * c.t).max(2.0 * c.tol);
                    let (below, above) = ((c.t - margin) as f32, (c.t + margin) as f32);
                    if bvh.occluded(o, dir, below) {
                        st.fail(format!(
                            "{what}: occluded(t_max = {below}) is true, closest hit at {}",
                            c.t
                        ));
                    }
                    if !bvh.occluded(o, dir, above) {
                        st.fail(format!(
                            "{what}: occluded(t_max = {above}) is false, closest hit at {}",
                            c.t
                        ));
                    }
                    if let Some(h2) = bvh.intersect(o, dir, below) {
                        st.fail(format!(
                            "{what}: intersect(t_max = {below}) hit {h2:?}, closest hit at {}",
                            c.t
                        ));
                    }
                    if bvh.intersect(o, dir, above).is_none() {
                        st.fail(format!(
                            "{what}: intersect(t_max = {above}) missed, closest hit at {}",
                            c.t
                        ));
                    }
                }
                (Some(c), None) => st.fail(format!(
                    "{what}: BVH misses, oracle hits triangle {} at t {}",
                    c.tri, c.t
                )),
                (None, Some(h)) => st.fail(format!("{what}: BVH hits {h:?}, oracle misses")),
            }
        } else {
            st.ambiguous += 1;
            let nearest = cs.iter().filter(|c| c.t >= 0.0).min_by(|a, b| a.t.total_cmp(&b.t));
            match hit {
                Some(h) => {
                    match cs.iter().find(|x| x.tri == h.triangle) {
                        Some(x) => {
                            let tol = x.tol / x.cos.max(1e-6);
                            if (h.t as f64 - x.t).abs() > tol {
                                st.fail(format!(
                                    "{what} (ambiguous): t {} vs oracle {} for triangle {}",
                                    h.t, x.t, x.tri
                                ));
                            }
                        }
                        None => st.fail(format!(
                            "{what} (ambiguous): BVH hit {h:?}, which the oracle says is missed"
                        )),
                    }
                    if let Some(c) = closest_def
                        && h.t as f64 > c.t + c.tol
                    {
                        st.fail(format!(
                            "{what} (ambiguous): BVH hit {h:?} is behind the definite hit {c:?}"
                        ));
                    }
                    if nearest.is_none_or(|n| n.tri != h.triangle) {
                        st.ambiguous_disagreements += 1;
                    }
                }
                None => {
                    if let Some(c) = closest_def {
                        st.fail(format!("{what} (ambiguous): BVH misses the definite hit {c:?}"));
                    }
                    if nearest.is_some() {
                        st.ambiguous_disagreements += 1;
                    }
                }
            }
            if let Some(c) = closest_def {
                let above = (c.t + (OCC_MARGIN * c.t).max(2.0 * c.tol)) as f32;
                if !bvh.occluded(o, dir, above) {
                    st.fail(format!(
                        "{what} (ambiguous): occluded(t_max = {above}) misses the definite hit {c:?}"
                    ));
                }
            }
        }
    }
    st
}

/// Runs [`compare`] and asserts no failure and at most `max_ambiguous` (fraction) ambiguous
/// rays; also requires some hits and some misses unless `need_misses` is false.
fn run(name: &str, tris: &[[Vec3; 3]], rays: &[(Vec3, Vec3)], max_ambiguous: f64, need_misses: bool) -> Stats {
    let bvh = Bvh::from_triangles(&to_obvhs(tris));
    assert_eq!(bvh.len(), tris.len());
    let st = compare(name, tris, &bvh, rays);
    eprintln!(
        "{name}: {} triangles, {} rays, {} hits, {} ambiguous ({} disagreeing), {} failures",
        tris.len(),
        st.rays,
        st.hits,
        st.ambiguous,
        st.ambiguous_disagreements,
        st.failures
    );
    assert!(
        st.failures == 0,
        "{name}: {} failures, first:\n{}",
        st.failures,
        st.messages.join("\n")
    );
    assert!(
        (st.ambiguous as f64) <= max_ambiguous * st.rays as f64,
        "{name}: {} of {} rays ambiguous (limit {max_ambiguous}): the test is losing its teeth",
        st.ambiguous,
        st.rays
    );
    assert!(
        st.hits > st.rays / 10,
        "{name}: only {} hits in {} rays",
        st.hits,
        st.rays
    );
    if need_misses {
        assert!(st.hits < st.rays, "{name}: no misses");
    }
    st
}

fn mesh_triangles(m: &TriMesh) -> Vec<[Vec3; 3]> {
    m.indices.iter().map(|t| t.map(|i| m.positions[i as usize])).collect()
}

fn transform(translate: Vec3, rot_deg: Vec3, scale: Vec3) -> Transform {
    let r = Quat::from_euler(
        glam::EulerRot::ZYX,
        rot_deg.z.to_radians(),
        rot_deg.y.to_radians(),
        rot_deg.x.to_radians(),
    );
    Transform::from_trs(translate, r, scale)
}

/// A ray towards a random point of a random triangle (so most rays hit something), in a
/// random direction, its origin a log-uniform distance in `[near, far]` away.
fn aimed_ray(rng: &mut Rng, tris: &[[Vec3; 3]], near: f32, far: f32) -> (Vec3, Vec3) {
    let i = rng.below(tris.len());
    let target = rng.on_triangle(&tris[i], 0.0);
    let dir = rng.unit();
    (target - dir * rng.log_range(near, far), dir)
}

// ---------------------------------------------------------------------------------------
// (a) Random triangle soup.

#[test]
fn random_soup_in_unit_cube() {
    let mut rng = Rng::new(0x5eed_0001);
    let mut tris = Vec::new();
    for i in 0..2000 {
        let v0 = rng.in_box(Vec3::ZERO, Vec3::ONE);
        // Three quarters small triangles, one quarter spanning much of the cube.
        let size = if i % 4 == 0 { 0.8 } else { rng.log_range(0.01, 0.2) };
        let v1 = (v0 + rng.unit() * size).clamp(Vec3::ZERO, Vec3::ONE);
        let v2 = (v0 + rng.unit() * size).clamp(Vec3::ZERO, Vec3::ONE);
        tris.push([v0, v1, v2]);
    }
    let mut rays = Vec::new();
    for k in 0..10_000 {
        rays.push(match k % 3 {
            // Random origins around and inside the cube, random directions.
            0 => (rng.in_box(Vec3::splat(-0.5), Vec3::splat(1.5)), rng.unit()),
            // Aimed at triangles from outside.
            1 => aimed_ray(&mut rng, &tris, 0.5, 3.0),
            // Aimed at triangles from close by.
            _ => aimed_ray(&mut rng, &tris, 1e-3, 0.1),
        });
    }
    run("soup", &tris, &rays, 0.03, true);
}

#[test]
fn rays_starting_on_soup_triangles() {
    // Origins on a triangle (rounded to f32, so a hair above or below its plane): the self
    // hit at t ~ 0 is marginal, so every ray is ambiguous; the weak check still requires the
    // BVH to report either that self hit or the next definite one, never to skip past it.
    let mut rng = Rng::new(0x5eed_0002);
    let tris: Vec<[Vec3; 3]> = (0..500)
        .map(|_| {
            let v0 = rng.in_box(Vec3::ZERO, Vec3::ONE);
            [v0, v0 + rng.unit() * 0.3, v0 + rng.unit() * 0.3]
        })
        .collect();
    let rays: Vec<(Vec3, Vec3)> = (0..2000)
        .map(|_| {
            let i = rng.below(tris.len());
            (rng.on_triangle(&tris[i], 0.01), rng.unit())
        })
        .collect();
    run("soup, origins on triangles", &tris, &rays, 1.0, true);
}

// ---------------------------------------------------------------------------------------
// (b) Closed meshes from the TriMesh primitives.

#[test]
fn tessellated_sphere_inside_and_outside() {
    let mut rng = Rng::new(0x5eed_0003);
    let centre = Vec3::new(0.3, -0.2, 0.1);
    let m = TriMesh::sphere(1.0, 48, 24).transformed(&transform(centre, Vec3::new(10.0, 20.0, 30.0), Vec3::ONE));
    let tris = mesh_triangles(&m);
    let mut rays = Vec::new();
    for k in 0..10_000 {
        rays.push(if k % 2 == 0 {
            // From inside: every (unambiguous) ray must hit exactly the shell.
            (centre + rng.unit() * rng.range(0.0, 0.9), rng.unit())
        } else {
            // From outside, aimed roughly at the sphere (some miss).
            let o = centre + rng.unit() * rng.range(1.5, 4.0);
            let target = centre + rng.unit() * rng.range(0.0, 1.3);
            (o, (target - o).normalize())
        });
    }
    let st = run("sphere", &tris, &rays, 0.03, true);
    assert!(st.hits >= 5000, "every inside ray must hit: {st:?}");
}

#[test]
fn closed_box_and_cylinder() {
    let mut rng = Rng::new(0x5eed_0004);
    let mut m = TriMesh::cuboid(Vec3::new(1.0, 2.0, 0.5));
    m.append(&TriMesh::cuboid(Vec3::splat(0.7)).transformed(&transform(
        Vec3::new(2.0, 0.0, 0.0),
        Vec3::new(30.0, 45.0, 10.0),
        Vec3::ONE,
    )));
    m.append(&TriMesh::cylinder(0.4, 1.5, 64, true).transformed(&transform(
        Vec3::new(-2.0, 0.5, 0.0),
        Vec3::new(0.0, 0.0, 20.0),
        Vec3::ONE,
    )));
    let tris = mesh_triangles(&m);
    let axes = [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z];
    let mut rays = Vec::new();
    for k in 0..10_000 {
        rays.push(match k % 4 {
            // Inside the axis-aligned box, random and axis-aligned directions.
            0 => (
                rng.in_box(Vec3::new(-0.45, -0.95, -0.2), Vec3::new(0.45, 0.95, 0.2)),
                rng.unit(),
            ),
            1 => (
                rng.in_box(Vec3::new(-0.45, -0.95, -0.2), Vec3::new(0.45, 0.95, 0.2)),
                axes[rng.below(6)],
            ),
            // Inside the cylinder (axis along the rotated y).
            2 => (
                Vec3::new(-2.0, 0.5, 0.0) + rng.unit() * rng.range(0.0, 0.35),
                rng.unit(),
            ),
            // From outside, aimed at triangles.
            _ => aimed_ray(&mut rng, &tris, 0.5, 5.0),
        });
    }
    run("box + cylinder", &tris, &rays, 0.03, false);
}

// ---------------------------------------------------------------------------------------
// (c) Degenerate-ish cases.

#[test]
fn nearly_coplanar_overlapping_triangles() {
    // 300 large triangles covering about the same square, at heights within 1e-3 of each
    // other and tilted by up to ~1e-3: many near-ties (accepted when within the t tolerance).
    let mut rng = Rng::new(0x5eed_0005);
    let tris: Vec<[Vec3; 3]> = (0..300)
        .map(|_| {
            let lower_left = rng.coin();
            let mut corner = |x: f32, y: f32| {
                let jitter = Vec3::new(rng.range(-0.05, 0.05), rng.range(-0.05, 0.05), 0.0);
                Vec3::new(x, y, 0.5 + rng.range(-5e-4, 5e-4)) + jitter
            };
            if lower_left {
                [corner(-0.2, -0.2), corner(1.4, -0.2), corner(-0.2, 1.4)]
            } else {
                [corner(1.2, 1.2), corner(-0.4, 1.2), corner(1.2, -0.4)]
            }
        })
        .collect();
    let mut rays = Vec::new();
    for _ in 0..10_000 {
        let target = rng.in_box(Vec3::new(-0.1, -0.1, 0.5), Vec3::new(1.1, 1.1, 0.5));
        let from_above = rng.coin();
        let mut dir = rng.unit();
        dir.z = -(dir.z.abs().max(0.2)) * if from_above { 1.0 } else { -1.0 };
        let dir = dir.normalize();
        rays.push((target - dir * rng.range(0.1, 2.0), dir));
    }
    run("nearly coplanar", &tris, &rays, 0.05, false);
}

#[test]
fn long_thin_slivers() {
    // Slivers of length ~1 and width 1e-3..1e-2 (aspect 100..1000) in all orientations.
    let mut rng = Rng::new(0x5eed_0006);
    let tris: Vec<[Vec3; 3]> = (0..1000)
        .map(|_| {
            let a = rng.in_box(Vec3::ZERO, Vec3::ONE);
            let along = rng.unit();
            let side = along.any_orthonormal_vector();
            let b = a + along * rng.range(0.5, 1.0);
            let c = a + along * rng.range(0.2, 0.8) + side * rng.log_range(1e-3, 1e-2);
            [a, b, c]
        })
        .collect();
    let rays: Vec<(Vec3, Vec3)> = (0..10_000)
        .map(|k| {
            if k % 5 == 0 {
                (rng.in_box(Vec3::splat(-0.5), Vec3::splat(1.5)), rng.unit())
            } else {
                aimed_ray(&mut rng, &tris, 0.05, 2.0)
            }
        })
        .collect();
    run("slivers", &tris, &rays, 0.05, true);
}

/// Axis-aligned unit-ish squares (two triangles each) on exact binary grid planes.
fn axis_aligned_squares() -> Vec<[Vec3; 3]> {
    let mut tris = Vec::new();
    for axis in 0..3 {
        for k in 0..8 {
            let c = k as f32 * 0.125;
            for (u0, v0) in [(0.0f32, 0.0f32), (0.5, 0.0), (0.0, 0.5), (0.5, 0.5)] {
                if (k + axis) % 2 == 0 && u0 == v0 {
                    continue; // leave holes so some rays pass through
                }
                let p = |u: f32, v: f32| match axis {
                    0 => Vec3::new(c, u, v),
                    1 => Vec3::new(v, c, u),
                    _ => Vec3::new(u, v, c),
                };
                let (u1, v1) = (u0 + 0.5, v0 + 0.5);
                tris.push([p(u0, v0), p(u1, v0), p(u1, v1)]);
                tris.push([p(u0, v0), p(u1, v1), p(u0, v1)]);
            }
        }
    }
    tris
}

/// Directions along an axis with every combination of zero signs (`-Vec3::Z` is
/// `(-0, -0, -1)`), the case obvhs 0.4 mishandles without `accel::positive_zeros`.
fn signed_zero_axis_dirs() -> Vec<Vec3> {
    let mut dirs = Vec::new();
    for axis in 0..3 {
        for sign in [1.0f32, -1.0] {
            for zeros in 0..4 {
                let z0 = if zeros & 1 == 0 { 0.0 } else { -0.0 };
                let z1 = if zeros & 2 == 0 { 0.0 } else { -0.0 };
                dirs.push(match axis {
                    0 => Vec3::new(sign, z0, z1),
                    1 => Vec3::new(z0, sign, z1),
                    _ => Vec3::new(z0, z1, sign),
                });
            }
        }
    }
    dirs
}

#[test]
fn axis_aligned_triangles_and_axis_aligned_rays() {
    let mut rng = Rng::new(0x5eed_0007);
    let tris = axis_aligned_squares();
    let dirs = signed_zero_axis_dirs();
    let mut rays = Vec::new();
    for k in 0..10_000 {
        let o = rng.in_box(Vec3::splat(-0.2), Vec3::splat(1.2));
        let dir = match k % 4 {
            0 | 1 => dirs[rng.below(dirs.len())],
            // Nearly axis-aligned: tiny components (below f32::EPSILON, where obvhs clamps
            // the inverse direction) and small ones.
            2 => {
                let mut v = dirs[rng.below(dirs.len())];
                let i = rng.below(3);
                if v[i] == 0.0 {
                    v[i] = if rng.coin() { 1e-9 } else { -1e-9 };
                }
                v
            }
            _ => {
                let v = dirs[rng.below(dirs.len())];
                (v + Vec3::new(rng.range(-0.05, 0.05), rng.range(-0.05, 0.05), rng.range(-0.05, 0.05))
                    * (Vec3::ONE - v.abs()))
                .normalize()
            }
        };
        rays.push((o, dir));
    }
    run("axis-aligned", &tris, &rays, 0.03, true);
}

#[test]
fn axis_aligned_rays_starting_on_triangle_planes() {
    // Origins exactly on a grid plane (exact in f32): directions in the plane (parallel to
    // the triangles there: det = 0, no hit on them, the ray must find what lies beyond), and
    // directions off the plane (a self hit at exactly t = 0 where the origin is on a square:
    // marginal; where the origin lies on the plane outside every square: unambiguous).
    let mut rng = Rng::new(0x5eed_0008);
    let tris = axis_aligned_squares();
    let dirs = signed_zero_axis_dirs();
    let mut rays = Vec::new();
    for _ in 0..5000 {
        let mut o = rng.in_box(Vec3::splat(-0.2), Vec3::splat(1.2));
        let axis = rng.below(3);
        o[axis] = rng.below(8) as f32 * 0.125;
        rays.push((o, dirs[rng.below(dirs.len())]));
    }
    run("axis-aligned, origins on planes", &tris, &rays, 0.5, true);
}

#[test]
fn huge_and_tiny_triangles_mixed() {
    // Triangles of 2 km (a ground and two walls) with 1 mm .. 1 cm ones floating 0.1 m .. 1 m
    // above the ground, hit from 0.1 m .. 10 m.
    let mut rng = Rng::new(0x5eed_0009);
    let mut tris = vec![
        [
            Vec3::new(-1000.0, 0.0, -1000.0),
            Vec3::new(1000.0, 0.0, -1000.0),
            Vec3::new(0.0, 0.0, 1000.0),
        ],
        [
            Vec3::new(-1000.0, -10.0, -5.0),
            Vec3::new(1000.0, -10.0, -5.0),
            Vec3::new(0.0, 1000.0, -5.0),
        ],
        [
            Vec3::new(5.0, -10.0, -1000.0),
            Vec3::new(5.0, -10.0, 1000.0),
            Vec3::new(5.0, 1000.0, 0.0),
        ],
    ];
    for _ in 0..3000 {
        let a = rng.in_box(Vec3::new(-1.0, 0.1, -1.0), Vec3::new(1.0, 1.0, 1.0));
        let s = rng.log_range(1e-3, 1e-2);
        tris.push([a, a + rng.unit() * s, a + rng.unit() * s]);
    }
    let small = tris[3..].to_vec();
    let rays: Vec<(Vec3, Vec3)> = (0..10_000)
        .map(|k| match k % 3 {
            0 => aimed_ray(&mut rng, &small, 0.1, 10.0),
            1 => (
                rng.in_box(Vec3::new(-3.0, 0.05, -3.0), Vec3::new(3.0, 3.0, 3.0)),
                rng.unit(),
            ),
            _ => (
                rng.in_box(Vec3::new(-100.0, 1.0, -100.0), Vec3::new(4.0, 100.0, 100.0)),
                rng.unit(),
            ),
        })
        .collect();
    run("huge + tiny", &tris, &rays, 0.03, true);
}

// ---------------------------------------------------------------------------------------
// A loaded scene.

#[test]
fn cornell_box_scene() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/cornell.toml");
    let scene = camsim::scene::load(&path).expect("load cornell.toml");
    let g = &scene.geometry;
    let tris: Vec<[Vec3; 3]> = (0..g.triangles.len()).map(|i| g.triangle_positions(i)).collect();
    let bvh = Bvh::build(g);
    assert_eq!(bvh.len(), tris.len());
    let mut rng = Rng::new(0x5eed_000a);
    let mut rays = Vec::new();
    for k in 0..10_000 {
        rays.push(if k % 2 == 0 {
            let cam = &scene.camera;
            let px = Vec2::new(
                rng.range(-0.5, cam.width as f32 - 0.5),
                rng.range(-0.5, cam.height as f32 - 0.5),
            );
            cam.generate_ray(px)
        } else {
            (rng.in_box(Vec3::splat(-0.98), Vec3::splat(0.98)), rng.unit())
        });
    }
    // The scene's own BVH (built from `Geometry`, reporting geometry triangle indices).
    let st = compare("cornell", &tris, &bvh, &rays);
    eprintln!("cornell (Bvh::build): {st:?}");
    assert!(
        st.failures == 0,
        "cornell: {} failures:\n{}",
        st.failures,
        st.messages.join("\n")
    );
    assert!(st.ambiguous <= rays.len() / 20, "cornell: {} ambiguous", st.ambiguous);
    // Every camera ray and every ray from inside the box hits something except those leaving
    // through the open front, and the inner rays mostly stay inside.
    assert!(st.hits > rays.len() / 2, "{st:?}");
}

// ---------------------------------------------------------------------------------------
// Hand-made known answers and regressions.

#[test]
fn empty_bvh_never_hits() {
    let bvh = Bvh::from_triangles(&[]);
    assert!(bvh.is_empty());
    assert!(bvh.intersect(Vec3::ZERO, Vec3::Z, f32::INFINITY).is_none());
    assert!(!bvh.occluded(Vec3::ZERO, Vec3::Z, f32::INFINITY));
}

#[test]
fn negative_zero_directions_hit_a_floor_grid() {
    // A 16 x 16 grid of quads in z = 0 (so the BVH has several levels), hit straight down
    // with every sign pattern of the zero components. obvhs 0.4 alone misses all of these
    // when a zero is negative; `Bvh` must not.
    let mut tris = Vec::new();
    for i in 0..16 {
        for j in 0..16 {
            let (x, y) = (i as f32 / 16.0, j as f32 / 16.0);
            let s = 1.0 / 16.0;
            tris.push([
                Vec3::new(x, y, 0.0),
                Vec3::new(x + s, y, 0.0),
                Vec3::new(x + s, y + s, 0.0),
            ]);
            tris.push([
                Vec3::new(x, y, 0.0),
                Vec3::new(x + s, y + s, 0.0),
                Vec3::new(x, y + s, 0.0),
            ]);
        }
    }
    let bvh = Bvh::from_triangles(&to_obvhs(&tris));
    let tris64 = to_f64(&tris);
    let mut rng = Rng::new(0x5eed_000b);
    for _ in 0..200 {
        let (x, y) = (rng.range(0.01, 0.99), rng.range(0.01, 0.99));
        for (zx, zy) in [(0.0f32, 0.0f32), (-0.0, 0.0), (0.0, -0.0), (-0.0, -0.0)] {
            for (oz, dz) in [(1.0f32, -1.0f32), (-1.0, 1.0)] {
                let (o, dir) = (Vec3::new(x, y, oz), Vec3::new(zx, zy, dz));
                let (t, tri) = oracle_closest(&tris64, o, dir, f64::INFINITY).expect("oracle hits");
                let h = bvh
                    .intersect(o, dir, f32::INFINITY)
                    .unwrap_or_else(|| panic!("BVH misses o={o:?} d={dir:?}"));
                assert!((h.t as f64 - t).abs() < 1e-6, "{h:?} vs t {t}");
                // Points exactly on a diagonal are shared by two triangles.
                let on_diagonal = (x * 16.0).fract() == (y * 16.0).fract();
                assert!(h.triangle == tri || on_diagonal, "{h:?} vs triangle {tri}");
                assert!(bvh.occluded(o, dir, 1.001), "occluded misses o={o:?} d={dir:?}");
                assert!(!bvh.occluded(o, dir, 0.999), "occluded too early o={o:?} d={dir:?}");
            }
        }
    }
    // The same with `-Vec3::Z` itself.
    assert!(
        bvh.intersect(Vec3::new(0.3, 0.4, 2.0), -Vec3::Z, f32::INFINITY)
            .is_some()
    );
    assert!(
        bvh.intersect(Vec3::new(0.3, 0.4, -2.0), Vec3::Z, f32::INFINITY)
            .is_some()
    );
    assert!(bvh.occluded(Vec3::new(0.3, 0.4, 2.0), -Vec3::Z, 3.0));
}

#[test]
fn hits_from_2e_4_on_are_found() {
    // The nearest distance the random tests require (`NEAR`): a flat triangle 2e-4 and 1e-3
    // in front of the origin, for closest hit and for a short occlusion query.
    let tri = [
        Vec3::new(-1.0, -1.0, 0.0),
        Vec3::new(1.0, -1.0, 0.0),
        Vec3::new(0.0, 1.0, 0.0),
    ];
    let bvh = Bvh::from_triangles(&to_obvhs(&[tri]));
    for dist in [2e-4f32, 1e-3] {
        for (o, dir) in [
            (Vec3::new(0.0, 0.0, dist), -Vec3::Z),
            (Vec3::new(0.1, 0.0, -dist), Vec3::Z),
        ] {
            let h = bvh
                .intersect(o, dir, f32::INFINITY)
                .unwrap_or_else(|| panic!("misses at t = {dist}"));
            assert!((h.t - dist).abs() < 1e-9, "{h:?}");
            assert!(bvh.occluded(o, dir, 1.5 * dist), "occluded misses at t = {dist}");
        }
    }
}

#[test]
#[ignore = "obvhs 0.4 culls BVH nodes nearer than t = 1e-4 (cwbvh::node::EPSILON); see bench/README.md"]
fn hits_nearer_than_1e_4_are_found() {
    // obvhs 0.4's CWBVH node test clamps the ray's entry distance to >= 1e-4, so a node (here
    // the flat leaf box of a triangle) that the ray leaves before t = 1e-4 is skipped: a
    // surface 2e-5 in front of the origin is invisible to `intersect` and `occluded`, and a
    // query with t_max < 1e-4 never reports anything.
    let tri = [
        Vec3::new(-1.0, -1.0, 0.0),
        Vec3::new(1.0, -1.0, 0.0),
        Vec3::new(0.0, 1.0, 0.0),
    ];
    let bvh = Bvh::from_triangles(&to_obvhs(&[tri]));
    let o = Vec3::new(0.0, 0.0, 2e-5);
    let h = bvh.intersect(o, -Vec3::Z, f32::INFINITY);
    assert!(h.is_some_and(|h| (h.t - 2e-5).abs() < 1e-9), "{h:?}");
    assert!(bvh.occluded(o, -Vec3::Z, 5e-5));
    assert!(bvh.occluded(o, -Vec3::Z, f32::INFINITY));
}
