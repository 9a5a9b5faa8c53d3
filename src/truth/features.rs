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
#[path = "features_tests.rs"]
mod tests;
