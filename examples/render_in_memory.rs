//! Render a scene file to in-memory arrays, with no file written, and print its mean
//! luminance.
//!
//! ```text
//! cargo run --release --example render_in_memory [SCENE.toml]
//! ```
//!
//! The steps are the ones `camsim render` takes: load and validate the scene, build the
//! ray-tracing acceleration structure, then render one frame through the camera (metering,
//! the exposure program, the path tracer and the camera equation).

use camsim::accel::Bvh;
use camsim::math::luminance;
use camsim::progress::Silent;
use std::path::PathBuf;

fn main() -> camsim::Result<()> {
    // The scene file: the first argument, or the Cornell box shipped with camsim.
    let path = std::env::args_os()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes/cornell.toml"));
    let mut scene: camsim::Scene = camsim::scene::load(&path)?;

    // Small and quick: 128 x 96 pixels (the lens and the field of view are kept), 16 samples
    // per pixel.
    scene.camera = scene.camera.with_resolution(128, 96);
    scene.render.spp = 16;

    // Render frame 0. The last argument receives the progress (finished pixels; any
    // `Fn(u64)` closure will do, e.g. a progress bar's); `Silent` ignores it.
    let bvh = Bvh::build(&scene.geometry);
    let frame: camsim::Frame = camsim::render_frame(&scene, &bvh, &Silent);

    // `film.radiance` is scene radiance, linear Rec.709 RGB scaled so that luminance is in
    // cd/m² (nits), one value per pixel, row-major with row 0 at the top.
    let film = &frame.film;
    let mean_nits = film.radiance.iter().map(|&p| luminance(p) as f64).sum::<f64>() / film.radiance.len() as f64;
    // `irradiance` is what reaches the sensor plane through the lens, in lux.
    let mean_lux = frame.irradiance.iter().map(|&p| luminance(p) as f64).sum::<f64>() / frame.irradiance.len() as f64;
    let s = frame.imaging.settings;
    println!("{}: {} x {} pixels", path.display(), film.width, film.height);
    println!("mean scene luminance {mean_nits:.3} cd/m², mean sensor-plane illuminance {mean_lux:.3} lux");
    println!("exposure: f/{:.1}, {:.5} s, ISO {:.0}", s.f_number, s.shutter_s, s.iso);
    Ok(())
}
