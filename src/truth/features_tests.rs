//! Tests of [`super`] (mesh feature edges and corners), kept in their own file.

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
    let distinct: std::collections::HashSet<[u32; 3]> = s.pos.iter().map(|p| p.to_array().map(f32::to_bits)).collect();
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
