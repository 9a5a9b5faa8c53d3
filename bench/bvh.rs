//! BVH benchmarks (criterion): build throughput on a procedural ~1M-triangle scene and
//! single-threaded traversal throughput for coherent primary rays and incoherent diffuse
//! rays (closest hit and occlusion). See bench/README.md.
//!
//! The scene: a 16 x 16 grid of UV spheres (64 x 32, 3 968 triangles each, radii 0.3 .. 0.6
//! m, 1 m apart, some overlapping) on a ground quad: 1 015 810 triangles.

use camsim::accel::Bvh;
use camsim::math::{Frame, Quat, Transform, Vec2, Vec3, square_to_cosine_hemisphere};
use camsim::random::RandomStream;
use camsim::scene::mesh::TriMesh;
use criterion::{Criterion, SamplingMode, Throughput, criterion_group, criterion_main};
use obvhs::triangle::Triangle;
use std::hint::black_box;
use std::time::Duration;

/// Side of the square grid of primary rays.
const IMAGE: u32 = 256;
/// Rays per traversal iteration (primary: the full IMAGE x IMAGE grid; diffuse: as many).
const RAYS: usize = (IMAGE * IMAGE) as usize;

/// camsim's random stream with a fixed seed: the same scene and rays in every run.
struct Rng(RandomStream);

impl Rng {
    fn new(seed: u64) -> Self {
        Rng(RandomStream::seeded(seed))
    }
    fn next_f32(&mut self) -> f32 {
        self.0.next_f32()
    }
}

/// The ~1M-triangle scene as obvhs triangles.
fn scene_triangles() -> Vec<Triangle> {
    let mut rng = Rng::new(0xb5);
    let sphere = TriMesh::sphere(1.0, 64, 32);
    let mut mesh = TriMesh::plane(Vec2::splat(40.0)).transformed(&Transform::from_trs(
        Vec3::new(8.0, -0.6, 8.0),
        Quat::IDENTITY,
        Vec3::ONE,
    ));
    for i in 0..16 {
        for j in 0..16 {
            let r = 0.3 + 0.3 * rng.next_f32();
            let centre = Vec3::new(i as f32 + 0.5, r - 0.6, j as f32 + 0.5);
            let rot = Quat::from_rotation_y(6.3 * rng.next_f32());
            mesh.append(&sphere.transformed(&Transform::from_trs(centre, rot, Vec3::splat(r))));
        }
    }
    mesh.indices
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| mesh.positions[i as usize]);
            Triangle {
                v0: a.into(),
                v1: b.into(),
                v2: c.into(),
            }
        })
        .collect()
}

/// A pinhole camera's IMAGE x IMAGE rays looking down over the grid (60 degree field of view).
fn primary_rays() -> Vec<(Vec3, Vec3)> {
    let eye = Vec3::new(8.0, 7.0, -4.0);
    let forward = (Vec3::new(8.0, 0.0, 8.0) - eye).normalize();
    let right = forward.cross(Vec3::Y).normalize();
    let up = right.cross(forward);
    let half = (30.0f32).to_radians().tan();
    let mut rays = Vec::with_capacity(RAYS);
    for y in 0..IMAGE {
        for x in 0..IMAGE {
            let u = (2.0 * (x as f32 + 0.5) / IMAGE as f32 - 1.0) * half;
            let v = (1.0 - 2.0 * (y as f32 + 0.5) / IMAGE as f32) * half;
            rays.push((eye, (forward + u * right + v * up).normalize()));
        }
    }
    rays
}

/// RAYS diffuse rays: from the first hits of the primary rays (cycled), offset along the
/// geometric normal towards the camera side, cosine-distributed about that normal.
fn diffuse_rays(bvh: &Bvh, tris: &[Triangle], primary: &[(Vec3, Vec3)]) -> Vec<(Vec3, Vec3)> {
    let mut rng = Rng::new(0xd1f);
    let hits: Vec<(Vec3, Vec3)> = primary
        .iter()
        .filter_map(|&(o, d)| {
            let h = bvh.intersect(o, d, f32::INFINITY)?;
            let t = &tris[h.triangle as usize];
            let ng = Vec3::from((t.v1 - t.v0).cross(t.v2 - t.v0)).normalize();
            let n = if ng.dot(d) < 0.0 { ng } else { -ng };
            Some((o + h.t * d, n))
        })
        .collect();
    assert!(hits.len() > primary.len() / 2, "the camera should see mostly geometry");
    (0..RAYS)
        .map(|i| {
            let (p, n) = hits[i % hits.len()];
            let local = square_to_cosine_hemisphere(Vec2::new(rng.next_f32(), rng.next_f32()));
            (p + n * 1e-3, Frame::from_normal(n).to_world(local).normalize())
        })
        .collect()
}

fn bvh_build(c: &mut Criterion) {
    let tris = scene_triangles();
    let mut g = c.benchmark_group("bvh_build");
    g.sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(10))
        .throughput(Throughput::Elements(tris.len() as u64));
    g.bench_function(format!("from_triangles/{}k_tris", tris.len() / 1000), |b| {
        b.iter(|| Bvh::from_triangles(black_box(&tris)))
    });
    g.finish();
}

fn bvh_traverse(c: &mut Criterion) {
    let tris = scene_triangles();
    let bvh = Bvh::from_triangles(&tris);
    let primary = primary_rays();
    let diffuse = diffuse_rays(&bvh, &tris, &primary);
    let hit = |rays: &[(Vec3, Vec3)]| rays.iter().filter(|&&(o, d)| bvh.occluded(o, d, f32::INFINITY)).count();
    eprintln!(
        "bvh_traverse: {} triangles; {} primary rays ({} hit), {} diffuse rays ({} hit)",
        tris.len(),
        primary.len(),
        hit(&primary),
        diffuse.len(),
        hit(&diffuse)
    );

    let mut g = c.benchmark_group("bvh_traverse");
    g.sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4));
    g.throughput(Throughput::Elements(primary.len() as u64));
    g.bench_function("primary/closest_hit", |b| {
        b.iter(|| closest_hits(&bvh, black_box(&primary)))
    });
    g.throughput(Throughput::Elements(diffuse.len() as u64));
    g.bench_function("diffuse/closest_hit", |b| {
        b.iter(|| closest_hits(&bvh, black_box(&diffuse)))
    });
    g.bench_function("diffuse/occluded", |b| b.iter(|| occluded(&bvh, black_box(&diffuse))));
    g.finish();
}

/// Closest hit of every ray, one thread; returns a checksum so nothing is optimised away.
fn closest_hits(bvh: &Bvh, rays: &[(Vec3, Vec3)]) -> u32 {
    rays.iter()
        .filter_map(|&(o, d)| bvh.intersect(o, d, f32::INFINITY))
        .fold(0, |acc, h| acc ^ h.triangle)
}

/// Any-hit (unbounded t_max) of every ray, one thread; returns the number of occluded rays.
fn occluded(bvh: &Bvh, rays: &[(Vec3, Vec3)]) -> usize {
    rays.iter().filter(|&&(o, d)| bvh.occluded(o, d, f32::INFINITY)).count()
}

criterion_group!(benches, bvh_build, bvh_traverse);
criterion_main!(benches);
