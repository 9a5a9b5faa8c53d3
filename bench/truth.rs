//! Ground-truth overhead (criterion): the 16-spp colour render of the crate scene
//! (scenes/crate.toml, a textured OBJ with a point and a spot light) at 320 x 240, alone and
//! followed by the full truth of the frame (`FrameTruth::render`: the truth pass with 4 x 4
//! coverage samples and amodal counts, forward and backward motion fields with their ray
//! tests, per-object labels and boundary maps). The ratio of the two is the overhead; the
//! issue's budget is 1.3x (Mitsuba's AOV integrator costs about 3x). See bench/README.md.

use camsim::accel::Bvh;
use camsim::frame::truth::FrameTruth;
use camsim::integrator::path::PathTracer;
use camsim::integrator::world::World;
use camsim::scene::RenderSettings;
use camsim::truth::labels::SceneFeatures;
use criterion::{Criterion, SamplingMode, criterion_group, criterion_main};
use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

fn truth_overhead(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/crate.toml");
    let mut scene = camsim::scene::load(&path).expect("load scenes/crate.toml");
    scene.camera = scene.camera.with_resolution(320, 240);
    let bvh = Bvh::build(&scene.geometry);
    let settings = RenderSettings {
        spp: 16,
        ..scene.render
    };
    let tracer = PathTracer::new(&scene, &bvh, scene.render.max_depth);
    let world = World::new(&scene, &bvh);
    let features = SceneFeatures::new(&scene);
    let mut g = c.benchmark_group("truth");
    g.sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(8));
    g.bench_function("colour_16spp_320x240", |b| {
        b.iter(|| tracer.render(black_box(&settings), &|_| {}))
    });
    g.bench_function("colour_16spp_plus_truth_320x240", |b| {
        b.iter(|| {
            let film = tracer.render(black_box(&settings), &|_| {});
            let truth = FrameTruth::render(&scene, &world, &features, &scene.camera, 0);
            (film, truth)
        })
    });
    g.bench_function("truth_only_320x240", |b| {
        b.iter(|| FrameTruth::render(&scene, &world, &features, &scene.camera, 0))
    });
    g.finish();
}

criterion_group!(benches, truth_overhead);
criterion_main!(benches);
