//! Feature edges and corners of a triangle mesh: the 3D source of keypoint and line-segment ground truth.
//!
//! A mesh is taken as a triangle soup. Vertices are first welded by position (exactly, or within
//! [`WELD_REL_TOL`] of the mesh's bounding-box diagonal), because exporters duplicate vertices along
//! UV and normal seams. On the welded mesh an edge is a *feature edge* when it is
//!
//! - a boundary edge (exactly one incident triangle),
//! - non-manifold (three or more incident triangles), or
//! - sharp: two incident triangles whose face normals differ by more than
//!   [`FeatureOptions::sharp_angle_deg`]. This is the dihedral-angle test of Blender's "auto smooth"
//!   and of pbrt-style crease detection; inconsistently wound neighbours are detected (both traverse the
//!   shared edge in the same direction) and one normal is flipped first, so winding errors do not create
//!   false creases.
//!
//! A welded vertex is a *corner* when it has three or more incident feature edges, or exactly two that
//! turn by more than [`FeatureOptions::corner_angle_deg`] at it. Vertices with a single feature edge (a
//! crease that fades out inside a smooth surface) are not corners: their position depends on the
//! threshold rather than on the geometry.
//!
//! Consecutive feature edges that are collinear (turn below [`COLLINEAR_SIN`]) through a vertex of
//! exactly two feature edges are merged into one segment, so a subdivided quad still yields four
//! segments. Edges that turn by a small but not negligible angle (the rim of a tessellated cylinder) are
//! kept as separate short segments.
//!
//! Units are those of the positions (camsim: metres, world frame). Degenerate triangles (two welded
//! indices equal, or zero or non-finite area) are ignored.

use std::cmp::Ordering;
use std::collections::HashMap;

use glam::Vec3;

/// Relative welding tolerance: vertices closer than this fraction of the bounding-box diagonal merge.
pub const WELD_REL_TOL: f32 = 1e-6;

/// Sine of the largest turn angle (about 0.0057°) at which two consecutive feature edges count as
/// collinear and are merged into one segment.
pub const COLLINEAR_SIN: f32 = 1e-4;

/// Thresholds of [`mesh_features`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FeatureOptions {
    /// An edge shared by two triangles is sharp when their face normals differ by more than this, in
    /// degrees (default 30°, Blender's auto-smooth default). The test is strict: exactly 30° is smooth.
    pub sharp_angle_deg: f32,
    /// A vertex with exactly two feature edges is a corner when the polyline turns by more than this at
    /// it, in degrees (default 30°; 0° means straight on). Strict like `sharp_angle_deg`.
    pub corner_angle_deg: f32,
}

impl Default for FeatureOptions {
    fn default() -> Self {
        Self {
            sharp_angle_deg: 30.0,
            corner_angle_deg: 30.0,
        }
    }
}

/// Corners and merged feature-edge segments of a mesh, in the units and frame of its positions.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeshFeatures {
    /// Corner positions, sorted lexicographically by (x, y, z).
    pub corners: Vec<Vec3>,
    /// Feature segments `[a, b]` with `a` lexicographically before `b`, the list sorted by (a, b).
    pub edges: Vec<[Vec3; 2]>,
}

/// Finds the corners and feature edges of the triangle soup `positions` / `triangles`.
///
/// Only the positions that `triangles` use take part (welding, its tolerance and the choice of
/// representatives), so the cost is `O(t log t)` in the triangle count `t` however long
/// `positions` is: the truth pass calls this once per object with the whole scene's vertex
/// array, which made a scene of `n` objects cost `O(n^2)` (20,000 quads: minutes).
///
/// Output positions are the first input occurrence of each welded vertex, so they are bit-exact copies
/// of input positions. The result is deterministic (sorted) and independent of triangle order up to the
/// choice of representative among vertices welded together.
///
/// # Panics
/// If a triangle index is out of range of `positions`.
pub fn mesh_features(positions: &[Vec3], triangles: &[[u32; 3]], opts: &FeatureOptions) -> MeshFeatures {
    let (local, triangles) = used_vertices(positions, triangles);
    let (verts, remap) = weld(&local);
    let triangles = &triangles[..];

    // Edge (lo, hi) -> incident triangles as (face normal, traversed lo->hi).
    let mut uses: HashMap<(u32, u32), Vec<(Vec3, bool)>> = HashMap::new();
    for tri in triangles {
        let [i, j, k] = tri.map(|v| remap[v as usize]);
        if i == j || j == k || k == i {
            continue;
        }
        let (a, b, c) = (verts[i as usize], verts[j as usize], verts[k as usize]);
        let cross = (b - a).cross(c - a);
        let len = cross.length();
        if !(len > 0.0 && len.is_finite()) {
            continue;
        }
        let normal = cross / len;
        for (p, q) in [(i, j), (j, k), (k, i)] {
            uses.entry((p.min(q), p.max(q))).or_default().push((normal, p < q));
        }
    }

    let cos_sharp = opts.sharp_angle_deg.to_radians().cos();
    let mut feature: Vec<(u32, u32)> = uses
        .iter()
        .filter(|(_, tris)| match tris.as_slice() {
            [(n0, f0), (n1, f1)] => {
                // Same traversal direction means inconsistent winding: flip one normal.
                let n1 = if f0 == f1 { -*n1 } else { *n1 };
                n0.dot(n1) < cos_sharp
            }
            _ => true, // boundary (1) or non-manifold (3+)
        })
        .map(|(&e, _)| e)
        .collect();
    feature.sort_unstable();

    // Vertex -> incident feature edges (neighbour, edge index).
    let mut adj: HashMap<u32, Vec<(u32, usize)>> = HashMap::new();
    for (e, &(a, b)) in feature.iter().enumerate() {
        adj.entry(a).or_default().push((b, e));
        adj.entry(b).or_default().push((a, e));
    }

    let cos_corner = opts.corner_angle_deg.to_radians().cos();
    let mut is_corner = vec![false; verts.len()];
    let mut pass_through = vec![false; verts.len()];
    for (&v, nbrs) in &adj {
        match nbrs.as_slice() {
            [(n1, _), (n2, _)] => {
                let p = verts[v as usize];
                let d_in = (p - verts[*n1 as usize]).normalize_or_zero();
                let d_out = (verts[*n2 as usize] - p).normalize_or_zero();
                let cos_turn = d_in.dot(d_out);
                if cos_turn < cos_corner {
                    is_corner[v as usize] = true;
                } else if cos_turn > 0.0 && d_in.cross(d_out).length() < COLLINEAR_SIN {
                    pass_through[v as usize] = true;
                }
            }
            [_] => {}
            _ => is_corner[v as usize] = true,
        }
    }

    // Merge chains of collinear edges through pass-through vertices.
    let mut used = vec![false; feature.len()];
    let mut edges = Vec::new();
    for start in 0..feature.len() {
        if used[start] {
            continue;
        }
        used[start] = true;
        let (a, b) = feature[start];
        let mut ends = [a, b];
        for end in &mut ends {
            let mut prev = start;
            while pass_through[*end as usize] {
                let Some(&(next_v, next_e)) = adj[end].iter().find(|&&(_, e)| e != prev) else {
                    break;
                };
                if used[next_e] {
                    break;
                }
                used[next_e] = true;
                prev = next_e;
                *end = next_v;
            }
        }
        let (p, q) = (verts[ends[0] as usize], verts[ends[1] as usize]);
        edges.push(if cmp_vec3(&p, &q) == Ordering::Greater {
            [q, p]
        } else {
            [p, q]
        });
    }
    edges.sort_by(|x, y| cmp_vec3(&x[0], &y[0]).then_with(|| cmp_vec3(&x[1], &y[1])));

    let mut corners: Vec<Vec3> = is_corner
        .iter()
        .zip(&verts)
        .filter(|(c, _)| **c)
        .map(|(_, p)| *p)
        .collect();
    corners.sort_by(cmp_vec3);

    MeshFeatures { corners, edges }
}

/// The positions `triangles` use, in index order, and the triangles re-indexed into them.
///
/// # Panics
/// If a triangle index is out of range of `positions`.
fn used_vertices(positions: &[Vec3], triangles: &[[u32; 3]]) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let mut used: Vec<u32> = triangles.iter().flatten().copied().collect();
    used.sort_unstable();
    used.dedup();
    let local = used.iter().map(|&v| positions[v as usize]).collect();
    let at = |v: u32| used.binary_search(&v).expect("listed above") as u32;
    let tris = triangles.iter().map(|t| t.map(at)).collect();
    (local, tris)
}

/// Lexicographic (x, y, z) total order on positions.
fn cmp_vec3(a: &Vec3, b: &Vec3) -> Ordering {
    a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)).then(a.z.total_cmp(&b.z))
}

/// Welds positions closer than `WELD_REL_TOL` times the bounding-box diagonal (exactly equal positions
/// when the box is degenerate). Returns the welded positions and the input-to-welded index map.
fn weld(positions: &[Vec3]) -> (Vec<Vec3>, Vec<u32>) {
    let finite = positions.iter().filter(|p| p.is_finite());
    let lo = finite.clone().fold(Vec3::INFINITY, |m, p| m.min(*p));
    let hi = finite.fold(Vec3::NEG_INFINITY, |m, p| m.max(*p));
    let tol = if lo.x <= hi.x {
        WELD_REL_TOL * (hi - lo).length()
    } else {
        0.0
    };

    let mut verts: Vec<Vec3> = Vec::new();
    let mut remap = Vec::with_capacity(positions.len());
    if !tol.is_finite() || tol <= 0.0 {
        let mut exact: HashMap<[u32; 3], u32> = HashMap::new();
        for p in positions {
            let key = p.to_array().map(|c| if c == 0.0 { 0 } else { c.to_bits() });
            let id = *exact.entry(key).or_insert_with(|| {
                verts.push(*p);
                verts.len() as u32 - 1
            });
            remap.push(id);
        }
        return (verts, remap);
    }

    // Uniform grid of cell size `tol`: any vertex within `tol` lies in one of the 27 neighbouring cells.
    let mut grid: HashMap<[i64; 3], Vec<u32>> = HashMap::new();
    for p in positions {
        let cell = ((*p - lo) / tol).floor().to_array().map(|c| c as i64);
        let mut found: Option<u32> = None;
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let key = [cell[0] + dx, cell[1] + dy, cell[2] + dz];
                    for &id in grid.get(&key).into_iter().flatten() {
                        if verts[id as usize].distance(*p) <= tol && found.is_none_or(|f| id < f) {
                            found = Some(id);
                        }
                    }
                }
            }
        }
        let id = found.unwrap_or_else(|| {
            verts.push(*p);
            let id = verts.len() as u32 - 1;
            grid.entry(cell).or_default().push(id);
            id
        });
        remap.push(id);
    }
    (verts, remap)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f32::consts::{PI, TAU};

    #[derive(Default)]
    struct Soup {
        pos: Vec<Vec3>,
        tri: Vec<[u32; 3]>,
    }

    impl Soup {
        /// Appends a quad (counter-clockwise p0..p3) with its own four vertices, split along p0-p2.
        fn quad(&mut self, p: [Vec3; 4]) {
            let b = self.pos.len() as u32;
            self.pos.extend_from_slice(&p);
            self.tri.push([b, b + 1, b + 2]);
            self.tri.push([b, b + 2, b + 3]);
        }

        fn triangle(&mut self, p: [Vec3; 3]) {
            let b = self.pos.len() as u32;
            self.pos.extend_from_slice(&p);
            self.tri.push([b, b + 1, b + 2]);
        }

        fn features(&self) -> MeshFeatures {
            mesh_features(&self.pos, &self.tri, &FeatureOptions::default())
        }
    }

    /// Unit cube [0,1]^3 as a soup: 6 faces x 4 own vertices, 2 outward-wound triangles per face.
    fn cube() -> Soup {
        let mut s = Soup::default();
        let e = [Vec3::X, Vec3::Y, Vec3::Z];
        for axis in 0..3 {
            for sign in [-1.0f32, 1.0] {
                let n = e[axis] * sign;
                let (mut u, mut v) = (e[(axis + 1) % 3], e[(axis + 2) % 3]);
                if sign < 0.0 {
                    std::mem::swap(&mut u, &mut v);
                }
                let c = Vec3::splat(0.5) + 0.5 * n;
                s.quad([
                    c - 0.5 * u - 0.5 * v,
                    c + 0.5 * u - 0.5 * v,
                    c + 0.5 * u + 0.5 * v,
                    c - 0.5 * u + 0.5 * v,
                ]);
            }
        }
        s
    }

    #[test]
    fn cube_has_8_corners_and_12_edges() {
        let f = cube().features();
        assert_eq!(f.corners.len(), 8);
        assert_eq!(f.edges.len(), 12);
        for c in &f.corners {
            assert!(c.to_array().iter().all(|&x| x == 0.0 || x == 1.0), "{c}");
        }
        for [a, b] in &f.edges {
            assert_eq!(a.distance(*b), 1.0);
            assert_eq!(cmp_vec3(a, b), Ordering::Less);
        }
        assert_eq!(f.corners[0], Vec3::ZERO);
        assert_eq!(f.edges[0], [Vec3::ZERO, Vec3::Z]);
        assert_eq!(f.edges[11], [Vec3::new(1.0, 1.0, 0.0), Vec3::ONE]);
    }

    #[test]
    fn cube_with_inconsistent_winding_and_jittered_seams() {
        let mut s = cube();
        for t in s.tri.iter_mut().step_by(3) {
            t.swap(1, 2); // flip some triangles
        }
        for (i, p) in s.pos.iter_mut().enumerate() {
            *p += Vec3::splat(if i % 2 == 0 { 3e-7 } else { -2e-7 }); // within 1e-6 * sqrt(3)
        }
        let distinct: std::collections::HashSet<[u32; 3]> =
            s.pos.iter().map(|p| p.to_array().map(f32::to_bits)).collect();
        assert!(distinct.len() > 8, "the jitter must break exact welding");
        let f = s.features();
        assert_eq!((f.corners.len(), f.edges.len()), (8, 12));
    }

    #[test]
    fn cube_with_obtuse_threshold_has_no_features() {
        let s = cube();
        let opts = FeatureOptions {
            sharp_angle_deg: 95.0,
            ..Default::default()
        };
        let f = mesh_features(&s.pos, &s.tri, &opts);
        assert_eq!(f, MeshFeatures::default());
    }

    #[test]
    fn quad_has_4_corners_4_edges_and_no_diagonal() {
        let mut s = Soup::default();
        s.quad([Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y]);
        let f = s.features();
        assert_eq!(f.corners, vec![Vec3::ZERO, Vec3::Y, Vec3::X, Vec3::new(1.0, 1.0, 0.0)]);
        assert_eq!(f.edges.len(), 4);
        assert!(f.edges.iter().all(|[a, b]| a.distance(*b) == 1.0));
    }

    #[test]
    fn subdivided_plane_merges_to_4_segments() {
        let mut s = Soup::default();
        let p = |i: usize, j: usize| Vec3::new(i as f32 * 0.25, 0.0, j as f32 * 0.25);
        for i in 0..4 {
            for j in 0..4 {
                s.quad([p(i, j), p(i, j + 1), p(i + 1, j + 1), p(i + 1, j)]);
            }
        }
        let f = s.features();
        assert_eq!(f.corners, vec![p(0, 0), p(0, 4), p(4, 0), p(4, 4)]);
        assert_eq!(
            f.edges,
            vec![
                [p(0, 0), p(0, 4)],
                [p(0, 0), p(4, 0)],
                [p(0, 4), p(4, 4)],
                [p(4, 0), p(4, 4)]
            ]
        );
    }

    #[test]
    fn uv_sphere_has_no_features() {
        // Naive (nu+1) x (nv+1) grid: duplicated seam and pole vertices, degenerate triangles at the poles.
        let (nu, nv) = (32, 16);
        let mut pos = Vec::new();
        for j in 0..=nv {
            let theta = PI * j as f32 / nv as f32;
            for i in 0..=nu {
                let phi = TAU * (i % nu) as f32 / nu as f32;
                let (st, ct) = theta.sin_cos();
                pos.push(if j == 0 || j == nv {
                    Vec3::new(0.0, ct, 0.0)
                } else {
                    Vec3::new(st * phi.cos(), ct, st * phi.sin())
                });
            }
        }
        let idx = |i: u32, j: u32| j * (nu + 1) + i;
        let mut tri = Vec::new();
        for j in 0..nv {
            for i in 0..nu {
                tri.push([idx(i, j), idx(i + 1, j), idx(i + 1, j + 1)]);
                tri.push([idx(i, j), idx(i + 1, j + 1), idx(i, j + 1)]);
            }
        }
        let f = mesh_features(&pos, &tri, &FeatureOptions::default());
        assert_eq!(f, MeshFeatures::default());
    }

    #[test]
    fn capped_cylinder_has_two_rims_of_64_edges_and_no_corners() {
        let (n, r, h) = (64, 0.5f32, 2.0f32);
        let rim = |i: usize, y: f32| {
            let phi = TAU * (i % n) as f32 / n as f32;
            Vec3::new(r * phi.cos(), y, r * phi.sin())
        };
        let mut s = Soup::default();
        for i in 0..n {
            s.quad([rim(i, 0.0), rim(i, h), rim(i + 1, h), rim(i + 1, 0.0)]);
            s.triangle([Vec3::new(0.0, h, 0.0), rim(i + 1, h), rim(i, h)]);
            s.triangle([Vec3::ZERO, rim(i, 0.0), rim(i + 1, 0.0)]);
        }
        let f = s.features();
        assert!(f.corners.is_empty());
        assert_eq!(f.edges.len(), 128);
        let chord = 2.0 * r * (PI / n as f32).sin();
        for [a, b] in &f.edges {
            assert!((a.distance(*b) - chord).abs() < 1e-5);
            assert_eq!(a.y, b.y);
        }
        assert_eq!(f.edges.iter().filter(|e| e[0].y == h).count(), 64);
    }

    #[test]
    fn tetrahedron_has_4_corners_and_6_edges() {
        let v = [
            Vec3::new(1.0, 1.0, 1.0),
            Vec3::new(1.0, -1.0, -1.0),
            Vec3::new(-1.0, 1.0, -1.0),
            Vec3::new(-1.0, -1.0, 1.0),
        ];
        let tri = [[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]];
        let f = mesh_features(&v, &tri, &FeatureOptions::default());
        assert_eq!(f.corners.len(), 4);
        assert_eq!(f.edges.len(), 6);
        assert!(f.edges.iter().all(|[a, b]| (a.distance(*b) - 8f32.sqrt()).abs() < 1e-6));
    }

    #[test]
    fn non_manifold_fin_edge_is_a_feature() {
        // Three rectangles sharing the edge (0,0,0)-(0,1,0) at 120° apart: that edge has 3 triangles.
        let mut s = Soup::default();
        for k in 0..3 {
            let a = TAU * k as f32 / 3.0;
            let d = Vec3::new(a.cos(), 0.0, a.sin());
            s.quad([Vec3::ZERO, d, d + Vec3::Y, Vec3::Y]);
        }
        let f = s.features();
        assert_eq!(f.corners.len(), 8);
        assert_eq!(f.edges.len(), 10);
        assert!(f.edges.contains(&[Vec3::ZERO, Vec3::Y]));
    }

    #[test]
    fn shallow_fold_is_smooth_and_its_rim_vertex_is_not_a_corner() {
        // Two unit squares folded by 20° along x = 1: the fold is not a feature, and the boundary turns by
        // 20° at the fold's ends, below the corner threshold; at 10° corner threshold they become corners.
        let a = 20f32.to_radians();
        let q = Vec3::new(1.0 + a.cos(), a.sin(), 0.0);
        let mut s = Soup::default();
        s.quad([
            Vec3::ZERO,
            Vec3::X,
            Vec3::new(1.0, 0.0, -1.0),
            Vec3::new(0.0, 0.0, -1.0),
        ]);
        s.quad([Vec3::X, q, q - Vec3::Z, Vec3::new(1.0, 0.0, -1.0)]);
        let f = s.features();
        assert_eq!(f.corners.len(), 4);
        assert_eq!(f.edges.len(), 6);
        let opts = FeatureOptions {
            corner_angle_deg: 10.0,
            ..Default::default()
        };
        assert_eq!(mesh_features(&s.pos, &s.tri, &opts).corners.len(), 6);
    }

    #[test]
    fn empty_and_degenerate_inputs() {
        assert_eq!(
            mesh_features(&[], &[], &FeatureOptions::default()),
            MeshFeatures::default()
        );
        let p = [Vec3::ONE; 3];
        assert_eq!(
            mesh_features(&p, &[[0, 1, 2]], &FeatureOptions::default()),
            MeshFeatures::default()
        );
    }

    /// Issue 12: the truth pass passes the whole scene's vertex array with each object's
    /// triangles. Vertices no triangle uses must not take part: before, far-away vertices of
    /// other objects set the weld tolerance (1e-6 of the whole scene's diagonal, here 20 m)
    /// and welded the 0.15 m quad's corners into one, and every object paid for the whole
    /// array (quadratic in the object count).
    #[test]
    fn only_the_vertices_the_triangles_use_are_welded() {
        let mut s = Soup::default();
        s.quad([
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(0.15, 0.0, 0.0),
            Vec3::new(0.15, 0.15, 0.0),
            Vec3::new(0.0, 0.15, 0.0),
        ]);
        let alone = s.features();
        assert_eq!(alone.corners.len(), 4);
        // Other objects' vertices, 10,000 km away, listed before and after the quad's.
        let far = Vec3::new(1.0e7, 0.0, 0.0);
        let mut pos = vec![far, -far];
        pos.extend_from_slice(&s.pos);
        pos.push(far * 0.5);
        let tris: Vec<[u32; 3]> = s.tri.iter().map(|t| t.map(|v| v + 2)).collect();
        assert_eq!(mesh_features(&pos, &tris, &FeatureOptions::default()), alone);
        let (local, local_tris) = used_vertices(&pos, &tris);
        assert_eq!(local.len(), 4, "only the quad's 4 vertices are looked at");
        assert_eq!(local_tris, s.tri);
    }
}
