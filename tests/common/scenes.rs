//! Scenes written as TOML text in a test, loaded and rendered in memory: the load with its
//! error shown, the colour render (path tracer or the whole frame pipeline) and the truth of
//! frame 0 at the scene's camera.

use camsim::accel::Bvh;
use camsim::film::Film;
use camsim::frame::truth::FrameTruth;
use camsim::frame::{Frame, render_frame};
use camsim::integrator::path::PathTracer;
use camsim::integrator::world::World;
use camsim::scene::{Scene, load_str};
use camsim::truth::labels::SceneFeatures;
use std::path::Path;

/// The scene `text` (TOML, as in a scene file), with relative paths resolved from the
/// crate's root; a load error fails the test and shows the error and the text.
#[track_caller]
pub fn load(text: &str) -> Scene {
    load_str(text, Path::new("<test>"), Path::new(".")).unwrap_or_else(|e| panic!("{e}\n{text}"))
}

/// The path tracer's film of `scene` at `max_depth` bounces (radiance in W sr^-1 m^-2 per
/// channel), without the sensor, at the scene's render settings.
pub fn film(scene: &Scene, max_depth: u32) -> Film {
    let bvh = Bvh::build(&scene.geometry);
    PathTracer::new(scene, &bvh, max_depth).render(&scene.render, &|_| {})
}

/// Frame 0 of `scene` through the frame pipeline (metering, render, optics, sensor).
pub fn frame(scene: &Scene) -> Frame {
    render_frame(scene, &Bvh::build(&scene.geometry), &|_| {})
}

/// The truth of frame 0 of `scene` at its own camera, with the scene's features (keypoints,
/// lines) it was labelled from.
pub fn truth(scene: &Scene) -> (FrameTruth, SceneFeatures) {
    let bvh = Bvh::build(&scene.geometry);
    let world = World::new(scene, &bvh);
    let features = SceneFeatures::new(scene);
    let ft = FrameTruth::render(scene, &world, &features, &scene.camera, 0);
    (ft, features)
}

/// A black Lambertian material named `black` (albedo 0), for objects that only emit: a render
/// at max depth 1 sees their emission and nothing else. Insert it into a `format!` scene text
/// as `{BLACK}`.
pub const BLACK: &str = "[materials.black]\ntype = \"lambertian\"\nalbedo = [0.0, 0.0, 0.0]\n";

/// A 200 m x 200 m quad of luminance `nits` (cd m^-2, as TOML number text), 5 m down -z on
/// the [`BLACK`] material, with nothing else: the uniform wall that fills the view of a
/// camera at the origin looking down -z, for exposure and sensor tests. Insert it at the end
/// of a `format!` scene text (after `[camera]` and `[sensor]`).
pub fn emitting_wall(nits: &str) -> String {
    format!(
        "{BLACK}\n[[object]]\ntype = \"quad\"\nsize = [200.0, 200.0]\ntranslate = [0.0, 0.0, -5.0]\nmaterial = \"black\"\n\
         emission_nits = {nits}\n"
    )
}
