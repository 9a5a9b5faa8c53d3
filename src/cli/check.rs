//! `camsim check SCENE`: validate a scene file and summarise it.

use camsim::error::Result;
use camsim::scene::Scene;
use clap::Args;
use std::path::PathBuf;

/// Arguments of `camsim check`.
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// The scene file (TOML).
    pub scene: PathBuf,
}

/// Loads the scene (all validation) and prints the summary.
pub fn run(args: &CheckArgs) -> Result<()> {
    let scene = camsim::scene::load(&args.scene)?;
    print!("{}", summary(&scene));
    Ok(())
}

/// A human-readable summary: objects, triangles, lights, bounds, camera, warnings.
pub fn summary(scene: &Scene) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let (lo, hi) = scene.bounds();
    let cam = &scene.camera;
    let _ = writeln!(s, "scene      {}", scene.source.display());
    let _ = writeln!(
        s,
        "objects    {} ({} classes: {})",
        scene.instances.len(),
        scene.classes.len(),
        scene.classes.join(", ")
    );
    let _ = writeln!(s, "triangles  {}", scene.geometry.triangles.len());
    let _ = writeln!(
        s,
        "lights     {} ({} emitting triangles)",
        scene.lights.len(),
        scene.emitters.len()
    );
    let _ = writeln!(s, "materials  {}", scene.materials.len());
    let _ = writeln!(
        s,
        "bounds     [{:.3}, {:.3}, {:.3}] .. [{:.3}, {:.3}, {:.3}] m",
        lo.x, lo.y, lo.z, hi.x, hi.y, hi.z
    );
    let _ = writeln!(
        s,
        "camera     {}x{} px, f = {:.2} mm, sensor {:.2} x {:.2} mm, pitch {:.2} um, hfov {:.2} deg",
        cam.width,
        cam.height,
        cam.lens.focal_length_mm,
        cam.lens.sensor_width_mm,
        cam.lens.sensor_height_mm,
        cam.pixel_pitch_um(),
        cam.fov_deg(camsim::camera::FovAxis::X)
    );
    if let Some(tl) = &cam.thin_lens {
        // The f-number the mode keeps (clamped to the lens limits), shown in f32 as before.
        let n = match cam.exposure.kept_f_number() {
            None => "f-number chosen by the meter".to_string(),
            Some(n) => format!("f/{}", n as f32),
        };
        let _ = writeln!(
            s,
            "lens       thin lens, {n}, focused at {:.3} m, sensor at s_i = {:.3} mm",
            tl.focus_distance_m,
            cam.sensor_distance_mm()
        );
    }
    let r = &scene.render;
    let _ = writeln!(
        s,
        "render     {} spp, max depth {}, seed {}",
        r.spp, r.max_depth, r.seed
    );
    for w in &scene.warnings {
        let _ = writeln!(s, "warning    {w}");
    }
    s
}
