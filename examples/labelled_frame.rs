//! Render one labelled frame in memory: the colour render and its exact ground truth (depth,
//! instance ids, motion, per-object boxes), and print a few numbers of each.
//!
//! ```text
//! cargo run --release --example labelled_frame
//! ```
//!
//! This is what `camsim render` and `camsim generate` write to a frame folder, kept as
//! arrays instead.

use camsim::accel::Bvh;
use camsim::progress::Silent;
use std::collections::BTreeSet;
use std::path::Path;

fn main() -> camsim::Result<()> {
    // A short labelled sequence: a panning camera, a sliding crate, a box and a rolling ball.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/labelled.toml");
    let mut scene = camsim::scene::load(&path)?;
    scene.camera = scene.camera.with_resolution(160, 120);
    scene.render.spp = 8;

    // Frame k = 1 of the sequence, at t = k / frame_rate seconds.
    let k = 1;
    let bvh = Bvh::build(&scene.geometry);
    // The colour frame (radiance, exposure, sensor) and its truth, traced through the same
    // camera at pixel centres (no noise, no blur): one `PixelTruth` per pixel, the motion
    // fields to frames k + 1 and k - 1, and the per-object labels.
    let camsim::LabelledFrame { frame, truth } = camsim::render_labelled_frame(&scene, &bvh, k, &Silent);
    println!(
        "exposure f/{:.1}, {:.5} s, ISO {:.0}",
        frame.choice.settings.f_number, frame.choice.settings.shutter_s, frame.choice.settings.iso
    );

    // Planar depth along the optical axis, metres (infinite where a pixel sees no surface).
    let depth_z: Vec<f32> = truth.truth.depth_z();
    let seen: Vec<f32> = depth_z.iter().copied().filter(|z| z.is_finite()).collect();
    let (near, far) = seen.iter().fold((f32::MAX, 0.0f32), |(a, b), &z| (a.min(z), b.max(z)));
    println!(
        "{} x {} pixels; depth_z {near:.3} .. {far:.3} m over {} pixels that see a surface",
        truth.truth.width,
        truth.truth.height,
        seen.len()
    );

    // Instance ids per pixel (0: background).
    let ids: BTreeSet<u32> = truth.truth.instance_id().into_iter().collect();
    println!("instance ids in view: {ids:?}");

    // Optical flow to the next frame, pixels (u right, v down).
    let f = &truth.forward;
    let mean_flow = f.du.iter().zip(&f.dv).map(|(u, v)| u.hypot(*v) as f64).sum::<f64>() / f.du.len() as f64;
    println!("mean forward flow {mean_flow:.2} px");

    // Per-object labels: visible box [x_min, y_min, x_max, y_max] in pixels, visible fraction.
    for o in &truth.objects {
        println!(
            "  #{} {:<8} class {:<8} box {:.1?}, {:.0} % visible",
            o.instance_id,
            o.name,
            o.class,
            o.bbox_visible,
            100.0 * o.visible_fraction
        );
    }
    Ok(())
}
