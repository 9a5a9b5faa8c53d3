//! Known-answer tests of the triangle mesh primitives and the OBJ / glTF loaders.

use camsim::math::{Quat, Transform, Vec2, Vec3, vec2, vec3};
use camsim::scene::gltf::load_gltf;
use camsim::scene::mesh::TriMesh;
use camsim::scene::obj::load_obj;
use std::f64::consts::PI;
use std::fs;
use std::path::{Path, PathBuf};

fn assets() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/assets")
}

/// A fresh, empty folder under the system temp dir, unique per test and process.
fn scratch_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("camsim_mesh_test_{tag}_{}", std::process::id()));
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).unwrap();
    d
}

/// Writes `dir/name` and returns its path.
fn write(dir: &Path, name: &str, contents: impl AsRef<[u8]>) -> PathBuf {
    let p = dir.join(name);
    fs::write(&p, contents).unwrap();
    p
}

fn assert_close(a: f64, b: f64, rel: f64, what: &str) {
    assert!((a - b).abs() <= rel * b.abs(), "{what}: {a} vs {b}");
}

/// The error names the file.
fn assert_names<T>(r: Result<T, camsim::scene::asset_error::AssetError>, p: &Path) -> String {
    let Err(e) = r else { panic!("{} loaded", p.display()) };
    let e = e.to_string();
    assert!(e.contains(&p.display().to_string()), "{e}");
    e
}

fn tri(m: &TriMesh, t: [u32; 3]) -> [Vec3; 3] {
    t.map(|i| m.positions[i as usize])
}

fn geometric_normal(p: [Vec3; 3]) -> Vec3 {
    (p[1] - p[0]).cross(p[2] - p[0])
}

/// Signed volume enclosed by the triangles (divergence theorem), in f64.
fn volume(m: &TriMesh) -> f64 {
    let det = |p: [Vec3; 3]| p[0].as_dvec3().dot(p[1].as_dvec3().cross(p[2].as_dvec3()));
    m.indices.iter().map(|&t| det(tri(m, t)) / 6.0).sum()
}

fn area(m: &TriMesh) -> f64 {
    m.surface_area() as f64
}

/// Every triangle's geometric normal agrees with the normals of its three vertices.
fn assert_winding(m: &TriMesh, what: &str) {
    assert_eq!(m.normals.len(), m.positions.len(), "{what}: normals");
    for &t in &m.indices {
        let g = geometric_normal(tri(m, t));
        let bad = t.iter().find(|&&i| g.dot(m.normals[i as usize]) <= 0.0);
        assert!(
            bad.is_none(),
            "{what}: triangle {t:?} winding disagrees with its normals"
        );
    }
}

fn assert_invariant(m: &TriMesh) {
    assert!(m.normals.is_empty() || m.normals.len() == m.positions.len());
    assert!(m.uvs.is_empty() || m.uvs.len() == m.positions.len());
    assert!(m.indices.iter().flatten().all(|&i| (i as usize) < m.positions.len()));
}

/// Distance from `p` to the closest vertex.
fn gap(m: &TriMesh, p: Vec3) -> f32 {
    m.positions
        .iter()
        .map(|q| (*q - p).length())
        .fold(f32::INFINITY, f32::min)
}

/// Asserts the uv of the vertex at `p` with normal `n`.
fn assert_uv(m: &TriMesh, p: Vec3, n: Vec3, uv: Vec2) {
    let i = (0..m.positions.len())
        .find(|&i| (m.positions[i] - p).length() < 1e-5 && m.normals[i].dot(n) > 0.999)
        .unwrap_or_else(|| panic!("no vertex at {p} with normal {n}"));
    assert!((m.uvs[i] - uv).length() < 1e-6, "uv at {p}: {}", m.uvs[i]);
}

/// A mesh with positions and triangles only.
fn soup(positions: Vec<Vec3>, indices: Vec<[u32; 3]>) -> TriMesh {
    let (normals, uvs) = (Vec::new(), Vec::new());
    TriMesh {
        positions,
        normals,
        uvs,
        indices,
    }
}

fn face_normals_are(m: &TriMesh, n: Vec3) -> bool {
    let unit = |t| geometric_normal(tri(m, t)).normalize();
    m.indices.iter().all(|&t| unit(t) == n)
}

#[test]
fn quad_and_plane_area_orientation_and_uvs() {
    let q = TriMesh::quad(vec2(2.0, 3.0));
    assert_eq!((q.triangle_count(), q.surface_area()), (2, 6.0));
    assert_eq!(q.bounds(), (vec3(-1.0, -1.5, 0.0), vec3(1.0, 1.5, 0.0)));
    assert_winding(&q, "quad");
    assert!(q.normals.iter().all(|&n| n == Vec3::Z) && face_normals_are(&q, Vec3::Z));
    assert_uv(&q, vec3(-1.0, -1.5, 0.0), Vec3::Z, Vec2::ZERO);
    assert_uv(&q, vec3(1.0, 1.5, 0.0), Vec3::Z, Vec2::ONE);
    assert_uv(&q, vec3(1.0, -1.5, 0.0), Vec3::Z, Vec2::X);

    let p = TriMesh::plane(vec2(4.0, 2.0));
    assert_eq!(p.surface_area(), 8.0);
    assert_eq!(p.bounds(), (vec3(-2.0, 0.0, -1.0), vec3(2.0, 0.0, 1.0)));
    assert_winding(&p, "plane");
    assert!(face_normals_are(&p, Vec3::Y));
    // u along +x, v along -z.
    assert_uv(&p, vec3(-2.0, 0.0, 1.0), Vec3::Y, Vec2::ZERO);
    assert_uv(&p, vec3(2.0, 0.0, 1.0), Vec3::Y, Vec2::X);
    assert_uv(&p, vec3(-2.0, 0.0, -1.0), Vec3::Y, Vec2::Y);
}

#[test]
fn cuboid_area_volume_and_faces() {
    let s = vec3(1.0, 2.0, 3.0);
    let c = TriMesh::cuboid(s);
    assert_eq!((c.positions.len(), c.triangle_count()), (24, 12));
    assert_eq!(c.surface_area(), 2.0 * (1.0 * 2.0 + 2.0 * 3.0 + 3.0 * 1.0));
    assert_eq!(volume(&c), 6.0, "box volume is exact");
    assert_eq!(c.bounds(), (-0.5 * s, 0.5 * s));
    assert_winding(&c, "cuboid");
    for &t in &c.indices {
        let p = tri(&c, t);
        let n = geometric_normal(p).normalize();
        assert!(n.dot(p[0] + p[1] + p[2]) > 0.0, "outward");
        assert!(t.iter().all(|&i| c.normals[i as usize] == n));
    }
    // Front face (+z): (0,0) at bottom-left seen from outside; top face: v along -z.
    assert_uv(&c, vec3(-0.5, -1.0, 1.5), Vec3::Z, Vec2::ZERO);
    assert_uv(&c, vec3(0.5, 1.0, 1.5), Vec3::Z, Vec2::ONE);
    assert_uv(&c, vec3(-0.5, 1.0, 1.5), Vec3::Y, Vec2::ZERO);
    assert_uv(&c, vec3(-0.5, 1.0, -1.5), Vec3::Y, Vec2::Y);
    // Mitsuba's cube: size 2.
    let cube = TriMesh::cuboid(Vec3::splat(2.0));
    assert_eq!(cube.bounds(), (-Vec3::ONE, Vec3::ONE));
}

/// (area, volume) of the polyhedral UV sphere: bands of planar isosceles trapezoids (triangles
/// at the poles) and a stack of regular-polygon frustums.
fn polygonal_sphere(r: f64, n: u32, m: u32) -> (f64, f64) {
    let (n, dphi) = (n as f64, 2.0 * PI / n as f64);
    let ring = |i: u32| {
        let th = -0.5 * PI + PI * i as f64 / m as f64;
        let rad = if i == 0 || i == m { 0.0 } else { r * th.cos() };
        (rad, r * th.sin())
    };
    let (mut area, mut volume) = (0.0, 0.0);
    for i in 0..m {
        let ((r0, y0), (r1, y1)) = (ring(i), ring(i + 1));
        let (a, b) = (2.0 * r0 * (dphi / 2.0).sin(), 2.0 * r1 * (dphi / 2.0).sin());
        let h = (((r1 - r0) * (dphi / 2.0).cos()).powi(2) + (y1 - y0).powi(2)).sqrt();
        area += n * 0.5 * (a + b) * h;
        let polygon = |rad: f64| 0.5 * n * rad * rad * dphi.sin();
        let (p0, p1) = (polygon(r0), polygon(r1));
        volume += (y1 - y0) / 3.0 * (p0 + p1 + (p0 * p1).sqrt());
    }
    (area, volume)
}

#[test]
fn sphere_area_volume_normals_and_orientation() {
    let r = 1.5;
    let s = TriMesh::sphere(r, 96, 48);
    assert_eq!(s.triangle_count(), 2 * 96 * 47);
    let (poly_area, poly_volume) = polygonal_sphere(r as f64, 96, 48);
    assert_close(area(&s), poly_area, 1e-5, "polygon area");
    assert_close(area(&s), 4.0 * PI * (r as f64).powi(2), 2e-3, "sphere area");
    assert_close(volume(&s), poly_volume, 1e-5, "polyhedron volume");
    for (p, n) in s.positions.iter().zip(&s.normals) {
        assert!((*n - p.normalize()).length() <= 1e-6, "normal {n} at {p}");
        assert!((p.length() - r).abs() < 1e-6);
    }
    for &t in &s.indices {
        let p = tri(&s, t);
        assert!(geometric_normal(p).dot(p[0] + p[1] + p[2]) > 0.0, "outward");
    }
    assert_winding(&s, "sphere");
    assert_eq!(s.clone().drop_degenerate(), 0, "pole triangles");
    // uv: u = 0 on the +z meridian, u = 1/4 on +x; v = 1/2 on the equator.
    assert_uv(&s, vec3(r, 0.0, 0.0), Vec3::X, vec2(0.25, 0.5));
    assert_uv(&s, vec3(0.0, 0.0, r), Vec3::Z, vec2(0.0, 0.5));
    let (lo, hi) = s.bounds();
    assert_eq!((lo.y, hi.y), (-r, r));
    // Coarse sphere: the same formulas hold.
    let c = TriMesh::sphere(1.0, 5, 3);
    let (a, v) = polygonal_sphere(1.0, 5, 3);
    assert_close(area(&c), a, 1e-6, "coarse area");
    assert_close(volume(&c), v, 1e-6, "coarse volume");
    assert_winding(&c, "coarse sphere");
}

#[test]
fn disk_area_is_the_inscribed_polygon() {
    for n in [3u32, 7, 64, 500] {
        let d = TriMesh::disk(2.0, n);
        let expected = PI * 4.0 * (n as f64 / (2.0 * PI)) * (2.0 * PI / n as f64).sin();
        assert_close(area(&d), expected, 1e-6, "disk area");
        assert_eq!(d.triangle_count(), n as usize);
        assert_winding(&d, "disk");
        for (p, uv) in d.positions.iter().zip(&d.uvs) {
            assert!((*uv - vec2(p.x / 2.0 * 0.5 + 0.5, p.y / 2.0 * 0.5 + 0.5)).length() < 1e-6);
        }
    }
    assert_close(area(&TriMesh::disk(1.0, 4096)), PI, 1e-5, "fine disk");
}

#[test]
fn cylinder_area_volume_and_orientation() {
    let (r, h, n) = (0.5f64, 2.0f64, 24u32);
    let poly_area = 0.5 * n as f64 * r * r * (2.0 * PI / n as f64).sin();
    let side_area = n as f64 * 2.0 * r * (PI / n as f64).sin() * h;
    let open = TriMesh::cylinder(r as f32, h as f32, n, false);
    assert_eq!(open.triangle_count(), 2 * n as usize);
    assert_close(area(&open), side_area, 1e-6, "side area");
    assert_winding(&open, "open cylinder");
    let c = TriMesh::cylinder(r as f32, h as f32, n, true);
    assert_eq!(c.triangle_count(), 4 * n as usize);
    assert_close(area(&c), side_area + 2.0 * poly_area, 1e-6, "capped area");
    assert_close(volume(&c), poly_area * h, 1e-6, "closed prism volume");
    assert_winding(&c, "capped cylinder");
    for (p, n) in c.positions.iter().zip(&c.normals) {
        let side = vec3(p.x, 0.0, p.z).normalize();
        assert!(n.y != 0.0 || (*n - side).length() < 1e-6, "smooth side");
    }
    assert_eq!(c.bounds(), (vec3(-0.5, -1.0, -0.5), vec3(0.5, 1.0, 0.5)));
}

#[test]
fn transformed_keeps_winding_under_mirroring() {
    let rot = Quat::from_axis_angle(vec3(1.0, 2.0, 3.0).normalize(), 0.7);
    let trs = Transform::from_trs;
    let cases = [
        ("mirror", trs(Vec3::ONE, Quat::IDENTITY, vec3(-1.0, 1.0, 1.0))),
        ("mirror + rotate", trs(Vec3::X, rot, vec3(2.0, -0.5, 1.5))),
        ("rotate + stretch", trs(Vec3::ZERO, rot, vec3(3.0, 1.0, 0.5))),
    ];
    let meshes = [
        TriMesh::cuboid(vec3(1.0, 2.0, 0.5)),
        TriMesh::sphere(1.0, 24, 12),
        TriMesh::cylinder(0.3, 1.0, 16, true),
    ];
    for (what, t) in cases {
        let det = t.matrix.determinant() as f64;
        for m in &meshes {
            let w = m.transformed(&t);
            assert_winding(&w, what);
            // Still outward: the volume is positive and scales by |det|.
            assert_close(volume(&w), volume(m) * det.abs(), 1e-4, what);
            assert_eq!(w.uvs, m.uvs);
            assert!(det < 0.0 || w.indices == m.indices);
        }
    }
    let t = Transform::from_trs(vec3(0.0, 0.0, 5.0), Quat::IDENTITY, Vec3::ONE);
    let moved = TriMesh::quad(Vec2::ONE).transformed(&t);
    assert_eq!(moved.bounds(), (vec3(-0.5, -0.5, 5.0), vec3(0.5, 0.5, 5.0)));
}

#[test]
fn drop_degenerate_removes_exactly_the_bad_triangles() {
    let mut m = TriMesh::cuboid(Vec3::ONE);
    let mut expected = m.indices.clone();
    let b = m.positions.len() as u32;
    let extra = [
        vec3(0.0, 0.0, 0.0),
        vec3(0.25, 0.125, 0.0),
        vec3(0.5, 0.25, 0.0), // collinear with the two before
        vec3(f32::NAN, 0.0, 0.0),
        vec3(0.0, 1e-3, 0.0), // a thin but valid sliver with b and b + 2
    ];
    for p in extra {
        m.positions.push(p);
        m.normals.push(Vec3::Z);
        m.uvs.push(Vec2::ZERO);
    }
    m.indices.push([0, 0, 1]); // duplicate vertex
    m.indices.push([b, b + 1, b + 2]); // collinear
    m.indices.push([b + 3, 1, 2]); // NaN vertex
    m.indices.push([0, 1, 9999]); // out of range
    m.indices.push([b, b + 2, b + 4]); // sliver: kept
    assert_eq!(m.drop_degenerate(), 4);
    expected.push([b, b + 2, b + 4]);
    assert_eq!(m.indices, expected);
    assert_eq!(m.drop_degenerate(), 0);
    assert_invariant(&m);
}

#[test]
fn bounds_area_and_counts_of_empty_and_broken_meshes() {
    let e = TriMesh::default();
    assert_eq!(e.bounds(), (Vec3::ZERO, Vec3::ZERO));
    assert_eq!((e.surface_area(), e.triangle_count()), (0.0, 0));
    // Out-of-range triangles have no area (and do not panic).
    let broken = soup(vec![Vec3::ZERO, Vec3::X], vec![[0, 1, 7]]);
    assert_eq!(broken.surface_area(), 0.0);
}

#[test]
fn append_fills_missing_attributes() {
    let mut a = TriMesh::quad(Vec2::ONE);
    // A triangle with neither normals nor uvs, facing -z.
    let (z, y, x) = (vec3(0.0, 0.0, 1.0), vec3(0.0, 1.0, 1.0), vec3(1.0, 0.0, 1.0));
    let b = soup(vec![z, y, x], vec![[0, 1, 2]]);
    a.append(&b);
    assert_invariant(&a);
    assert_eq!((a.positions.len(), a.triangle_count()), (7, 3));
    assert_eq!(a.indices[2], [4, 5, 6]);
    assert!(a.normals[4..].iter().all(|&n| n == -Vec3::Z));
    assert!(a.uvs[4..].iter().all(|&uv| uv == Vec2::ZERO));
    assert_winding(&a, "appended");
    assert_eq!(a.surface_area(), 1.5);

    // The other way round: the mesh without normals is split flat.
    let mut c = b.clone();
    c.append(&TriMesh::cuboid(Vec3::ONE));
    assert_invariant(&c);
    assert_eq!(c.triangle_count(), 13);
    assert_eq!((c.normals.len(), c.uvs.len()), (27, 27));
    assert_winding(&c, "appended cuboid");
    assert_eq!(c.surface_area(), 6.5);

    let mut d = TriMesh::default();
    d.append(&b);
    assert_eq!(d, b);
}

#[test]
fn obj_crate_loads_objects_materials_and_textures() {
    let shapes = load_obj(&assets().join("crate.obj")).unwrap();
    let names: Vec<&str> = shapes.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, ["crate", "pyramid"]);
    let (c, p) = (&shapes[0].mesh, &shapes[1].mesh);
    assert_eq!((c.triangle_count(), p.triangle_count()), (12, 6));
    assert_eq!((c.positions.len(), c.uvs.len()), (24, 24));
    assert!(p.uvs.is_empty() && p.normals.len() == p.positions.len());
    for s in &shapes {
        assert_invariant(&s.mesh);
        assert_winding(&s.mesh, &s.name);
    }
    assert_close(volume(c), 0.125, 1e-6, "crate volume");
    assert_close(volume(p), 0.3 * 0.3 * 0.3 / 3.0, 1e-5, "pyramid volume");
    assert_eq!(c.bounds(), (vec3(-0.25, 0.0, -0.25), vec3(0.25, 0.5, 0.25)));
    // uv (0,0) at the bottom-left of the front face, (1,1) at its top-right.
    assert_uv(c, vec3(-0.25, 0.0, 0.25), Vec3::Z, Vec2::ZERO);
    assert_uv(c, vec3(0.25, 0.5, 0.25), Vec3::Z, Vec2::ONE);

    let cm = shapes[0].material.as_ref().unwrap();
    assert_eq!((cm.name.as_str(), cm.diffuse), ("crate_wood", Vec3::ONE));
    assert_eq!(cm.emission, None);
    let tex = cm.diffuse_texture.as_ref().unwrap();
    assert!(tex.ends_with("crate_albedo.png") && tex.is_file());
    let pm = shapes[1].material.as_ref().unwrap();
    assert_eq!(pm.name, "pyramid_paint");
    assert_eq!(pm.diffuse_texture, None);
    assert!((pm.diffuse - vec3(0.1, 0.35, 0.75)).length() < 1e-6);
}

#[test]
fn obj_resolves_textures_next_to_the_mtl_and_tolerates_a_missing_mtl() {
    let dir = scratch_dir("obj_mtl");
    fs::create_dir_all(dir.join("mats")).unwrap();
    let v = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";
    let obj = write(
        &dir,
        "lamp.obj",
        format!("mtllib mats/lib.mtl\no lamp\n{v}usemtl glow\nf 1 2 3 4\n"),
    );
    let mtl = "newmtl glow\nKd 0.5 0.25 0.125\nKe 2 3 4\nmap_Kd -s 1 1 1 tex\\glow.png\n";
    write(&dir, "mats/lib.mtl", mtl);
    let shapes = load_obj(&obj).unwrap();
    assert_eq!((shapes.len(), shapes[0].name.as_str()), (1, "lamp"));
    let s = &shapes[0];
    assert_eq!(s.mesh.triangle_count(), 2);
    assert!(s.mesh.normals.is_empty() && s.mesh.uvs.is_empty());
    let m = s.material.as_ref().unwrap();
    assert_eq!(
        (m.diffuse, m.emission),
        (vec3(0.5, 0.25, 0.125), Some(vec3(2.0, 3.0, 4.0)))
    );
    let expected = dir.join("mats").join("tex/glow.png");
    assert_eq!(m.diffuse_texture.as_deref(), Some(expected.as_path()));

    fs::remove_file(dir.join("mats/lib.mtl")).unwrap();
    let shapes = load_obj(&obj).unwrap();
    assert_eq!((shapes.len(), &shapes[0].material), (1, &None));
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn obj_errors_name_the_file() {
    let dir = scratch_dir("obj_err");
    assert_names(load_obj(&dir.join("nope.obj")), &dir.join("nope.obj"));
    let bad = write(&dir, "bad.obj", "v 0 0 0\nv 1 abc 0\nv 0 1 0\nf 1 2 3\n");
    assert_names(load_obj(&bad), &bad);
    let v = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    let bad_index = write(&dir, "bad_index.obj", format!("{v}f 1 2 9\n"));
    assert_names(load_obj(&bad_index), &bad_index);
    let relative = write(&dir, "relative.obj", format!("{v}f -1 -2 -4\n"));
    assert!(assert_names(load_obj(&relative), &relative).contains("line 4"));

    let text = format!("mtllib broken.mtl\n{v}usemtl x\nf 1 2 3\n");
    let obj = write(&dir, "m.obj", text);
    for mtl in ["newmtl x\nKd 1 nope 1\n", "newmtl x\nKd 1 0.5\n"] {
        let mtl = write(&dir, "broken.mtl", mtl);
        let e = assert_names(load_obj(&obj), &mtl);
        assert!(e.contains("m.obj"), "{e}");
    }
    // A single colour value means grey (MTL spec).
    write(&dir, "broken.mtl", "newmtl x\nKd 0.25\n");
    let material = load_obj(&obj).unwrap()[0].material.clone().unwrap();
    assert_eq!(material.diffuse, Vec3::splat(0.25));
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn gltf_robot_hierarchy_materials_and_uvs() {
    let (shapes, warnings) = load_gltf(&assets().join("robot.gltf")).unwrap();
    assert!(warnings.is_empty(), "{warnings:?}");
    let names: Vec<&str> = shapes.iter().map(|s| s.name.as_str()).collect();
    let expected = "body/body_mesh/0 head/head_mesh/0 antenna/antenna_mesh/0 \
        antenna/antenna_mesh/1 arm_left/arm_mesh/0 arm_right/arm_mesh/0 leg_left/leg_mesh/0 \
        leg_right/leg_mesh/0";
    assert_eq!(names.join(" "), expected);
    let counts: Vec<usize> = shapes.iter().map(|s| s.mesh.triangle_count()).collect();
    assert_eq!(counts, [12, 12, 32, 120, 64, 64, 64, 64]);
    let shape = |n: &str| shapes.iter().find(|s| s.name.starts_with(n)).unwrap();
    for s in &shapes {
        assert_invariant(&s.mesh);
        assert_eq!(s.mesh.uvs.len(), s.mesh.positions.len(), "TEXCOORD_0");
        assert_winding(&s.mesh, &s.name);
        assert!(volume(&s.mesh) > 0.0, "{}: closed and outward", s.name);
    }

    // Hand-computed world positions. body: T(0, 0.55, 0); head: T(0, 0.36, 0) Ry(30 deg);
    // antenna: T(0.06, 0.1, 0) Rz(-20 deg); arm_left: T(0.25, 0.2, 0) Rz(10 deg) (a matrix);
    // arm_right: T(-0.25, 0.2, 0) Rz(-10 deg) S(-1, 1, 1).
    let (s30, c30) = 30f32.to_radians().sin_cos();
    let (s20, c20) = 20f32.to_radians().sin_cos();
    let (s10, c10) = 10f32.to_radians().sin_cos();
    let head_to_world = |p: Vec3| vec3(p.x * c30 + p.z * s30, p.y + 0.91, -p.x * s30 + p.z * c30);
    // The stalk's bottom cap centre is the antenna origin; the ball's top pole is at antenna
    // (0, 0.18, 0); the arms' bottom cap centres at arm (0, -0.4, 0).
    let stalk_base = head_to_world(vec3(0.06, 0.1, 0.0));
    let ball_top = head_to_world(vec3(0.18 * s20 + 0.06, 0.18 * c20 + 0.1, 0.0));
    let hand_left = vec3(0.25 + 0.4 * s10, 0.55 + 0.2 - 0.4 * c10, 0.0);
    let hand_right = vec3(-hand_left.x, hand_left.y, 0.0);
    for (name, p) in [
        ("antenna/antenna_mesh/0", stalk_base),
        ("antenna/antenna_mesh/1", ball_top),
        ("arm_left", hand_left),
        ("arm_right", hand_right),
    ] {
        assert!(gap(&shape(name).mesh, p) < 1e-5, "{name}: no vertex at {p}");
    }
    let (left, right) = (volume(&shape("arm_left").mesh), volume(&shape("arm_right").mesh));
    assert_close(right, left, 1e-5, "mirrored arm");
    let mut all = TriMesh::default();
    shapes.iter().for_each(|s| all.append(&s.mesh));
    let (lo, hi) = all.bounds();
    assert!(lo.y.abs() < 1e-6 && hi.y > 1.1 && hi.y < 1.25, "{lo} {hi}");

    // uv v flipped: the body's front face has (0,0) at its bottom-left, (0,1) top-left.
    let body = &shape("body").mesh;
    assert_uv(body, vec3(-0.2, 0.3, 0.125), Vec3::Z, Vec2::ZERO);
    assert_uv(body, vec3(-0.2, 0.8, 0.125), Vec3::Z, Vec2::Y);
    assert_uv(body, vec3(0.2, 0.8, 0.125), Vec3::Z, Vec2::ONE);

    let paint = &shape("body").material;
    assert_eq!((paint.name.as_str(), paint.metallic), ("robot_paint", 0.0));
    assert_eq!(paint.base_color, Vec3::ONE);
    let tex = paint.base_color_texture.as_ref().unwrap();
    assert_eq!((tex.width, tex.height), (128, 128));
    assert_eq!(tex.pixels.len(), 128 * 128);
    // Row 0 is the top of the image: its first pixel is uv (0, 1), the blue corner marker;
    // the last row starts with the red (0, 0) marker.
    assert_eq!(tex.pixels[0], [40, 80, 230, 255]);
    assert_eq!(tex.pixels[127 * 128], [220, 30, 30, 255]);
    let chrome = &shape("arm_left").material;
    assert_eq!((chrome.name.as_str(), chrome.metallic), ("chrome", 1.0));
    assert_eq!(chrome.roughness, 0.3);
    assert!(chrome.base_color_texture.is_none());
    let glow = &shape("antenna/antenna_mesh/1").material;
    assert_eq!(glow.name, "antenna_glow");
    assert_eq!(glow.emissive, vec3(1.0, 0.2, 0.1));
}

/// A glTF with an external buffer: one triangle (no indices, no normals, default material) and
/// one LINES primitive, on a node with translation (1, 2, 3) and scale 2.
const TRI_GLTF: &str = r#"{"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],
 "nodes":[{"name":"n","mesh":0,"translation":[1,2,3],"scale":[2,2,2]}],
 "meshes":[{"name":"m","primitives":[{"attributes":{"POSITION":0}},{"attributes":{"POSITION":0},"mode":1}]}],
 "buffers":[{"uri":"tri.bin","byteLength":36}],"bufferViews":[{"buffer":0,"byteLength":36}],
 "accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}]}"#;

#[test]
fn gltf_skips_non_triangle_primitives_and_reads_external_buffers() {
    let dir = scratch_dir("gltf_lines");
    let floats = [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0];
    let bin: Vec<u8> = floats.iter().flat_map(|f| f.to_le_bytes()).collect();
    let bin_path = write(&dir, "tri.bin", &bin);
    let gltf = write(&dir, "tri.gltf", TRI_GLTF);
    let (shapes, warnings) = load_gltf(&gltf).unwrap();
    assert_eq!((shapes.len(), warnings.len()), (1, 1), "{warnings:?}");
    let w = &warnings[0];
    assert!(w.contains("skipped 1 non-triangle") && w.contains("n/m/1"), "{w}");
    let s = &shapes[0];
    assert_eq!(s.name, "n/m/0");
    let expected = [vec3(1.0, 2.0, 3.0), vec3(3.0, 2.0, 3.0), vec3(1.0, 4.0, 3.0)];
    assert_eq!(s.mesh.positions, expected);
    assert_eq!(s.mesh.indices, [[0, 1, 2]]);
    assert!(s.mesh.normals.is_empty() && s.mesh.uvs.is_empty());
    let m = &s.material;
    assert_eq!((m.name.as_str(), m.metallic), ("default", 1.0));
    assert_eq!(m.roughness, 1.0);

    // The same as a .glb with the buffer in its BIN chunk.
    let mut json = TRI_GLTF.replace(r#""uri":"tri.bin","#, "").into_bytes();
    json.resize(json.len().next_multiple_of(4), b' ');
    let mut glb = b"glTF".to_vec();
    for word in [2, 12 + 8 + json.len() + 8 + bin.len(), json.len()] {
        glb.extend((word as u32).to_le_bytes());
    }
    glb.extend(b"JSON".iter().chain(&json));
    glb.extend((bin.len() as u32).to_le_bytes());
    glb.extend(b"BIN\0".iter().chain(&bin));
    let (glb_shapes, _) = load_gltf(&write(&dir, "tri.glb", glb)).unwrap();
    assert_eq!(glb_shapes, shapes);

    fs::remove_file(bin_path).unwrap();
    let e = assert_names(load_gltf(&gltf), &gltf);
    assert!(
        e.contains("tri.bin") && e.contains("not found"),
        "a missing buffer is named: {e}"
    );
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn gltf_errors_name_the_file() {
    let dir = scratch_dir("gltf_err");
    assert_names(load_gltf(&dir.join("nope.gltf")), &dir.join("nope.gltf"));
    let v = r#"{"asset":{"version":"2.0"}"#;
    let attr = r#""meshes":[{"primitives":[{"attributes":{"POSITION":3}}]}]"#;
    let cases = [
        ("syntax.gltf", format!("{v}, "), "EOF"),
        ("invalid.gltf", format!(r#"{v},"scenes":[{{"nodes":[5]}}]}}"#), "nodes"),
        ("empty.gltf", format!("{v}}}"), "no scene"),
        ("garbage.glb", "glTF\u{2}\0\0\0garbage".to_owned(), "glTF"),
        (
            "uri.gltf",
            format!(r#"{v},"buffers":[{{"uri":"%FF","byteLength":4}}]}}"#),
            "URI",
        ),
        ("attr.gltf", format!("{v},{attr}}}"), "accessor 3"),
    ];
    for (name, text, what) in cases {
        let p = write(&dir, name, text);
        let e = assert_names(load_gltf(&p), &p);
        assert!(e.contains(what), "{e}");
    }
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn flip_turns_a_sphere_inside_out() {
    let mut m = TriMesh::sphere(1.0, 16, 8);
    let before = m.clone();
    m.flip();
    for (k, tri) in m.indices.iter().enumerate() {
        let [a, b, c] = tri.map(|i| m.positions[i as usize]);
        let centroid = (a + b + c) / 3.0;
        assert!((b - a).cross(c - a).dot(centroid) < 0.0, "triangle {k} faces inwards");
        assert_eq!(m.normals[tri[0] as usize], -before.normals[tri[0] as usize]);
    }
    m.flip();
    assert_eq!(m, before, "flipping twice is the identity");
}
