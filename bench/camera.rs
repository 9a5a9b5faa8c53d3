//! Camera ray generation benchmark (criterion): the camera of scenes/cornell.toml at
//! 512 x 512; one iteration generates one ray per pixel centre of the 512 x 512 grid, with
//! `Camera::generate_ray` (pinhole, chief rays) and `Camera::sample_ray` through a thin lens
//! (f/2.8 focused at 3.9 m, round aperture and six blades), and both again with Brown-Conrady
//! distortion (undistortion by Newton's method per ray). Single-threaded; throughput in rays.
//! See bench/README.md.

use camsim::camera::distortion::BrownConrady;
use camsim::camera::{ApertureShape, Camera, ThinLens};
use camsim::math::Vec2;
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

const WIDTH: u32 = 512;
const HEIGHT: u32 = 512;

/// The f-number of the thin-lens cases (the frame's exposure setting, passed per ray).
const F_NUMBER: f64 = 2.8;

/// The thin lens of the thin-lens cases: focused on the box (3.9 m away).
fn thin_lens(aperture: ApertureShape) -> ThinLens {
    ThinLens {
        focus_distance_m: 3.9,
        aperture,
    }
}

/// A moderate barrel distortion with a little decentering, as a calibrated 35 mm lens has.
const DISTORTION: BrownConrady = BrownConrady {
    k1: -0.12,
    k2: 0.03,
    k3: 0.0,
    p1: 0.0005,
    p2: -0.0003,
};

/// The pixel centres of the grid and one lens sample in [0, 1)^2 per pixel (the R2
/// low-discrepancy sequence, so that every aperture sector is visited evenly).
fn grid() -> (Vec<Vec2>, Vec<Vec2>) {
    let pixels: Vec<Vec2> = (0..HEIGHT)
        .flat_map(|y| (0..WIDTH).map(move |x| Vec2::new(x as f32, y as f32)))
        .collect();
    // R2: alpha = (1/g, 1/g^2), g the plastic number 1.3247...
    let g = 1.324_717_957_244_746_f64;
    let (a1, a2) = (1.0 / g, 1.0 / (g * g));
    let lens = (0..pixels.len())
        .map(|i| {
            let n = i as f64 + 1.0;
            Vec2::new((0.5 + a1 * n).fract() as f32, (0.5 + a2 * n).fract() as f32)
        })
        .collect();
    (pixels, lens)
}

fn ray_generation(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/cornell.toml");
    let scene = camsim::scene::load(&path).expect("load scenes/cornell.toml");
    let pinhole = scene.camera.with_resolution(WIDTH, HEIGHT);
    let round = pinhole.clone().with_thin_lens(thin_lens(ApertureShape::Round));
    let blades = pinhole.clone().with_thin_lens(thin_lens(ApertureShape::Blades {
        blades: 6,
        rotation_rad: 0.0,
    }));
    let distorted = pinhole
        .clone()
        .with_distortion(DISTORTION)
        .expect("the distortion is invertible over the image");
    let distorted_round = round
        .clone()
        .with_distortion(DISTORTION)
        .expect("the distortion is invertible over the image");
    let (pixels, lens) = grid();

    let mut g = c.benchmark_group("camera_rays");
    g.sample_size(20)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(6))
        .throughput(Throughput::Elements(u64::from(WIDTH * HEIGHT)));
    let chief = |cam: &Camera| {
        for &p in &pixels {
            black_box(cam.generate_ray(black_box(p)));
        }
    };
    let through_lens = |cam: &Camera| {
        for (&p, &u) in pixels.iter().zip(&lens) {
            black_box(cam.sample_ray(black_box(p), black_box(u), black_box(F_NUMBER)));
        }
    };
    g.bench_function("pinhole/generate_ray", |b| b.iter(|| chief(&pinhole)));
    g.bench_function("thin_lens_round/sample_ray", |b| b.iter(|| through_lens(&round)));
    g.bench_function("thin_lens_6_blades/sample_ray", |b| b.iter(|| through_lens(&blades)));
    g.bench_function("distorted_pinhole/generate_ray", |b| b.iter(|| chief(&distorted)));
    g.bench_function("distorted_thin_lens_round/sample_ray", |b| {
        b.iter(|| through_lens(&distorted_round))
    });
    g.finish();
}

criterion_group!(benches, ray_generation);
criterion_main!(benches);
