//! The scene's triangles as Mitsuba shapes: one group per (instance, material) (split
//! further only where smoothness or emission differ), each written as a binary
//! little-endian PLY with world-space positions, normals for smooth triangles and uvs.
//!
//! Conventions carried over:
//! * winding: Mitsuba's face normal is `(p1 - p0) x (p2 - p0)`, camsim's front face too, so
//!   the vertex order is kept (and a one-sided area emitter emits from camsim's front);
//! * uvs: camsim's (0, 0) is an image's bottom-left, Mitsuba's bitmap puts v = 0 at the top
//!   row, so the PLY holds `(u, 1 - v)`: Mitsuba's convention, and the texture transforms
//!   of [`super::mitsuba_material`] are written for it.

use crate::math::{Transform, Vec2, Vec3};
use crate::scene::Scene;

/// Triangles of one instance that become one Mitsuba shape.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshGroup {
    /// Index into [`Scene::instances`].
    pub instance: u32,
    /// Index into [`Scene::materials`].
    pub material: u32,
    /// Whether vertex normals are interpolated (else Mitsuba's `face_normals`).
    pub smooth: bool,
    /// Emitted radiance (RGB nits) and two-sidedness, when the triangles emit.
    pub emission: Option<(Vec3, bool)>,
    /// Indices into the scene's triangles.
    pub triangles: Vec<u32>,
}

/// An indexed mesh ready to be written as PLY.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PlyMesh {
    /// World-space positions, metres.
    pub positions: Vec<Vec3>,
    /// Unit normals, one per position, or empty (face normals).
    pub normals: Vec<Vec3>,
    /// Mitsuba uvs `(u, 1 - v)`, one per position.
    pub uvs: Vec<Vec2>,
    /// Faces as indices into `positions`.
    pub faces: Vec<[u32; 3]>,
}

/// The scene's triangles grouped into shapes, in instance order; within an instance in the
/// order each (material, smooth, emission) first appears.
pub fn mesh_groups(scene: &Scene) -> Vec<MeshGroup> {
    let mut out = Vec::new();
    for (i, inst) in scene.instances.iter().enumerate() {
        let first = out.len();
        for t in inst.triangles.clone() {
            let tri = &scene.geometry.triangles[t as usize];
            let emission = scene
                .emitters
                .get(tri.emitter as usize)
                .filter(|_| tri.emitter != u32::MAX)
                .map(|e| (e.radiance, e.two_sided));
            let same = |g: &MeshGroup| g.material == tri.material && g.smooth == tri.smooth && g.emission == emission;
            match out[first..].iter().position(same) {
                Some(k) => out[first + k].triangles.push(t),
                None => out.push(MeshGroup {
                    instance: i as u32,
                    material: tri.material,
                    smooth: tri.smooth,
                    emission,
                    triangles: vec![t],
                }),
            }
        }
    }
    out
}

/// The group's triangles as a compact mesh, placed by `transform` (the motion of a moving
/// instance at the exported time; `None` for world-space triangles). `back` builds the
/// back face of a two-sided emitter: reversed winding and normals, moved `offset` metres
/// behind the front face, so that Mitsuba's one-sided area emitters cover both sides.
pub fn build_mesh(scene: &Scene, group: &MeshGroup, transform: Option<&Transform>, back: Option<f32>) -> PlyMesh {
    let g = &scene.geometry;
    let mut remap = std::collections::HashMap::new();
    let mut mesh = PlyMesh::default();
    let mut face_normal_sum: Vec<Vec3> = Vec::new();
    for &t in &group.triangles {
        let tri = &g.triangles[t as usize];
        let mut face = [0u32; 3];
        for (k, &v) in tri.vertices.iter().enumerate() {
            face[k] = *remap.entry(v).or_insert_with(|| {
                let mut p = g.positions[v as usize];
                let mut n = g.normals[v as usize];
                if let Some(tr) = transform {
                    p = tr.point(p);
                    n = tr.normal(n);
                }
                mesh.positions.push(p);
                if group.smooth {
                    mesh.normals.push(n);
                }
                let uv = g.uvs[v as usize];
                mesh.uvs.push(Vec2::new(uv.x, 1.0 - uv.y));
                face_normal_sum.push(Vec3::ZERO);
                mesh.positions.len() as u32 - 1
            });
        }
        let [a, b, c] = face.map(|i| mesh.positions[i as usize]);
        let n = (b - a).cross(c - a);
        for &i in &face {
            face_normal_sum[i as usize] += n;
        }
        mesh.faces.push(face);
    }
    if let Some(offset) = back {
        for (p, s) in mesh.positions.iter_mut().zip(&face_normal_sum) {
            *p -= s.normalize_or_zero() * offset;
        }
        for n in &mut mesh.normals {
            *n = -*n;
        }
        for f in &mut mesh.faces {
            f.swap(1, 2);
        }
    }
    mesh
}

/// The mesh as a binary little-endian PLY: `x y z [nx ny nz] u v` floats per vertex and
/// `vertex_indices` (uchar count, int indices) per face.
pub fn ply_bytes(mesh: &PlyMesh) -> Vec<u8> {
    let smooth = !mesh.normals.is_empty();
    let mut header = format!(
        "ply\nformat binary_little_endian 1.0\ncomment camsim export\nelement vertex {}\n\
         property float x\nproperty float y\nproperty float z\n",
        mesh.positions.len()
    );
    if smooth {
        header.push_str("property float nx\nproperty float ny\nproperty float nz\n");
    }
    header.push_str("property float u\nproperty float v\n");
    header.push_str(&format!(
        "element face {}\nproperty list uchar int vertex_indices\nend_header\n",
        mesh.faces.len()
    ));
    let per_vertex = if smooth { 8 } else { 5 };
    let mut out = Vec::with_capacity(header.len() + mesh.positions.len() * per_vertex * 4 + mesh.faces.len() * 13);
    out.extend_from_slice(header.as_bytes());
    for (i, p) in mesh.positions.iter().enumerate() {
        let mut put = |v: f32| out.extend_from_slice(&v.to_le_bytes());
        put(p.x);
        put(p.y);
        put(p.z);
        if smooth {
            let n = mesh.normals[i];
            put(n.x);
            put(n.y);
            put(n.z);
        }
        put(mesh.uvs[i].x);
        put(mesh.uvs[i].y);
    }
    for f in &mesh.faces {
        out.push(3);
        for &i in f {
            out.extend_from_slice(&(i as i32).to_le_bytes());
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ply_layout_is_header_then_packed_records() {
        let mesh = PlyMesh {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
            normals: vec![],
            uvs: vec![Vec2::ZERO, Vec2::X, Vec2::Y],
            faces: vec![[0, 1, 2]],
        };
        let b = ply_bytes(&mesh);
        let text = String::from_utf8_lossy(&b);
        let end = text.find("end_header\n").unwrap() + "end_header\n".len();
        assert_eq!(b.len() - end, 3 * 5 * 4 + 13);
        assert!(text.contains("element vertex 3") && text.contains("element face 1"));
        assert!(!text[..end].contains("nx"));
    }
}
